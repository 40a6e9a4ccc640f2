//! The Fig. 3 view's state and its update function (`j2lambert tui --forms FILE`): which
//! curves are shown and whether to quit. No I/O and no drawing: [`super::ui::fig3`] renders
//! it, [`super::fig3_run`] feeds it events.

use super::event::Event;
use super::fig3::Fig3Data;
use super::keys::{self, Action, Context};
use super::theme::Theme;

/// Which MSE the chart plots.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Curve {
    /// Validation MSE after each epoch (the paper's Fig. 3).
    Validation,
    /// Training MSE, the mean over each epoch's minibatches.
    Train,
}

impl Curve {
    /// How the title and footer name it.
    pub fn label(self) -> &'static str {
        match self {
            Curve::Validation => "validation",
            Curve::Train => "training",
        }
    }

    /// The other one.
    pub fn toggled(self) -> Curve {
        match self {
            Curve::Validation => Curve::Train,
            Curve::Train => Curve::Validation,
        }
    }
}

/// The state of the Fig. 3 view.
#[derive(Clone, Debug)]
pub struct Fig3View {
    /// The curves, as read from the file.
    pub data: Fig3Data,
    /// The styles.
    pub theme: Theme,
    /// The curves on the chart.
    pub curve: Curve,
    /// Set by `q`, `Esc` or Ctrl-C.
    pub should_quit: bool,
}

impl Fig3View {
    /// The view of `data`, on the validation curves.
    pub fn new(data: Fig3Data, theme: Theme) -> Fig3View {
        Fig3View {
            data,
            theme,
            curve: Curve::Validation,
            should_quit: false,
        }
    }

    /// The (epoch, MSE) points of form `k` for the curves shown.
    pub fn points(&self, k: usize) -> &[(f64, f64)] {
        let f = &self.data.forms[k];
        match self.curve {
            Curve::Validation => &f.validation,
            Curve::Train => &f.train,
        }
    }

    /// Applies one event: `q`, `Esc` or Ctrl-C quit, `t` toggles training / validation;
    /// everything else (resizes included: the next draw fits the new size) changes nothing.
    pub fn update(&mut self, event: &Event) {
        let Event::Key(k) = event else { return };
        match keys::lookup(&[Context::Anywhere, Context::Fig3], k) {
            Some(Action::Quit | Action::ForceQuit) => self.should_quit = true,
            Some(Action::ToggleCurve) => self.curve = self.curve.toggled(),
            _ => {}
        }
    }
}
