//! The Fig. 3 view's run loop, generic over the backend and the events so tests drive it
//! headless; [`run`] on the real terminal (raw mode and the alternate screen undone by
//! [`super::terminal`] on exit, error and panic) and [`capture`] for a text screenshot.

use super::event::{self, Event};
use super::fig3::Fig3Data;
use super::fig3_view::Fig3View;
use super::theme::Theme;
use super::{Resize, buffer_text, terminal, ui};
use ratatui::Terminal;
use ratatui::backend::{Backend, TestBackend};
use std::sync::mpsc::channel;

/// Draws, then handles `events` until the view quits or they run out. A resize is passed to
/// the backend (a test one needs telling) and the screen is cleared and redrawn; ticks and
/// anything else that changes nothing are not redrawn.
pub fn run_loop<B>(
    terminal: &mut Terminal<B>,
    view: &mut Fig3View,
    events: impl IntoIterator<Item = Event>,
) -> anyhow::Result<()>
where
    B: Backend + Resize,
    B::Error: std::error::Error + Send + Sync + 'static,
{
    draw(terminal, view)?;
    for ev in events {
        match &ev {
            Event::Resize(w, h) => {
                let _screen = terminal::screen_lock();
                terminal.backend_mut().resize_to(*w, *h);
                terminal.autoresize()?;
                terminal.clear()?;
            }
            Event::Key(_) => {}
            _ => continue,
        }
        view.update(&ev);
        if view.should_quit {
            break;
        }
        draw(terminal, view)?;
    }
    Ok(())
}

/// One frame, holding the screen (see [`terminal::screen_lock`]).
fn draw<B>(terminal: &mut Terminal<B>, view: &Fig3View) -> anyhow::Result<()>
where
    B: Backend,
    B::Error: std::error::Error + Send + Sync + 'static,
{
    let _screen = terminal::screen_lock();
    terminal.draw(|f| ui::fig3::draw(f, view))?;
    Ok(())
}

/// The text of one frame of the view at `width` x `height` (trailing spaces trimmed), as
/// `j2lambert tui --forms FILE --capture WxH` prints it.
pub fn capture(view: &Fig3View, width: u16, height: u16) -> String {
    let mut terminal = Terminal::new(TestBackend::new(width, height)).expect("test backend");
    terminal
        .draw(|f| ui::fig3::draw(f, view))
        .expect("draw to a test backend");
    buffer_text(terminal.backend().buffer())
}

/// Shows `data` on the real terminal until the user quits.
pub fn run(data: Fig3Data) -> anyhow::Result<()> {
    let mut view = Fig3View::new(data, Theme::from_env());
    let mut guard = terminal::setup()?;
    let (tx, rx) = channel();
    event::spawn_input_and_ticks(tx);
    run_loop(&mut guard.terminal, &mut view, rx)
}
