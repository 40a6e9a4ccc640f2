//! `j2lambert tui [SCENARIO]` (and `j2lambert` alone): the terminal UI; `j2lambert tui
//! --forms FILE`: the Fig. 3 training curves of a `j2lambert forms` report.

use super::{BadInput, CmdResult, Outcome};
use crate::scenario::resolve::{ScenarioOrigin, load_scenario};
use crate::scenario::{Scenario, shipped};
use crate::tui::app::Source;
use std::sync::Arc;

/// Arguments of `j2lambert tui`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Scenario to open: a file, a file of the user scenario directory, or a shipped scenario
    /// by name (default: jovian-tour).
    pub scenario: Option<String>,
    /// Print one frame of the main screen (WIDTHxHEIGHT, e.g. 100x30) after solving the first
    /// leg (with --forms: of the Fig. 3 chart), instead of starting the interactive UI.
    #[arg(long, value_name = "WxH", value_parser = parse_size)]
    pub capture: Option<(u16, u16)>,
    /// Instead of a scenario, chart the validation MSE per epoch of every sample form (the
    /// paper's Fig. 3) from the JSON report of `j2lambert forms --train-epochs E --json FILE`.
    #[arg(long, value_name = "FILE", conflicts_with = "scenario")]
    pub forms: Option<std::path::PathBuf>,
    #[command(flatten)]
    pub models: super::models::ModelArgs,
}

impl Default for Args {
    fn default() -> Self {
        Args {
            scenario: None,
            capture: None,
            forms: None,
            models: super::models::ModelArgs { models: None },
        }
    }
}

fn parse_size(s: &str) -> Result<(u16, u16), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected WIDTHxHEIGHT such as 100x30, got '{s}'"))?;
    let num = |t: &str| {
        t.trim()
            .parse::<u16>()
            .ok()
            .filter(|n| (1..=1000).contains(n))
            .ok_or_else(|| format!("'{t}' is not a size from 1 to 1000"))
    };
    Ok((num(w)?, num(h)?))
}

pub fn run(args: &Args) -> CmdResult {
    if let Some(path) = &args.forms {
        return run_fig3(path, args.capture);
    }
    let name = args.scenario.as_deref().unwrap_or(shipped::SHIPPED[0].0);
    let library = Arc::new(args.models.library());
    let source = |o: ScenarioOrigin| match o {
        ScenarioOrigin::File(p) => Source::File(p),
        ScenarioOrigin::Shipped(s) => Source::Shipped(s),
    };
    if let Some((w, h)) = args.capture {
        let (loaded, origin) = load_scenario(name).bad_input()?;
        print!(
            "{}",
            crate::tui::capture_after_solving(library, loaded, source(origin), w, h)
        );
        return Ok(Outcome::Success);
    }
    if !std::io::IsTerminal::is_terminal(&std::io::stdout()) {
        bail_input!("the TUI needs a terminal (stdout is not one); see j2lambert --help");
    }
    if let Some(why) = no_screen_ui(std::env::var("TERM").ok().as_deref()) {
        bail_input!("{why}");
    }
    // A scenario that fails to load opens the default one, with the error in a popup.
    let (loaded, origin, error) = match load_scenario(name) {
        Ok((l, o)) => (l, o, None),
        Err(e) => {
            let stem = shipped::SHIPPED[0].0;
            let l = Scenario::parse(shipped::DEFAULT, &shipped::origin(stem))?;
            let title = format!("Cannot open {name}");
            (
                l,
                ScenarioOrigin::Shipped(stem.into()),
                Some((title, super::error_chain(&e))),
            )
        }
    };
    crate::tui::run(library, loaded, source(origin), error)?;
    Ok(Outcome::Success)
}

/// Why a terminal named `term` (the TERM variable) cannot show the full-screen UI, if it
/// cannot: `dumb`, or no TERM at all (no cursor addressing to rely on). One line that points
/// at the commands that work without it.
pub fn no_screen_ui(term: Option<&str>) -> Option<String> {
    let term = term.map(str::trim).unwrap_or("");
    if !(term.is_empty() || term == "dumb") {
        return None;
    }
    let shown = if term.is_empty() { "unset" } else { term };
    Some(format!(
        "this terminal (TERM={shown}) has no cursor addressing for the full-screen UI; use the \
         commands instead: j2lambert run SCENARIO, check SCENARIO, solve, batch \
         (j2lambert --help lists them all), or tui --capture WxH for one frame as text"
    ))
}

/// `j2lambert tui --forms FILE [--capture WxH]`: the file is read first, so a bad one is an
/// error naming it whether or not there is a terminal.
fn run_fig3(path: &std::path::Path, capture: Option<(u16, u16)>) -> CmdResult {
    let data = crate::tui::fig3::load(path).bad_input()?;
    if let Some((w, h)) = capture {
        let view = crate::tui::fig3_view::Fig3View::new(data, crate::tui::theme::Theme::from_env());
        print!("{}", crate::tui::fig3_run::capture(&view, w, h));
        return Ok(Outcome::Success);
    }
    if !std::io::IsTerminal::is_terminal(&std::io::stdout()) {
        bail_input!("the TUI needs a terminal (stdout is not one); --capture WxH prints a frame");
    }
    if let Some(why) = no_screen_ui(std::env::var("TERM").ok().as_deref()) {
        bail_input!("{why}");
    }
    crate::tui::fig3_run::run(data)?;
    Ok(Outcome::Success)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dumb_or_missing_terminals_get_a_line_naming_the_commands() {
        for term in [Some("dumb"), Some(""), None, Some(" dumb ")] {
            let why = no_screen_ui(term).unwrap_or_else(|| panic!("{term:?}"));
            assert!(why.contains("j2lambert run SCENARIO"), "{why}");
            assert!(!why.contains('\n'));
        }
        for term in ["xterm-256color", "screen", "tmux-256color", "linux"] {
            assert_eq!(no_screen_ui(Some(term)), None, "{term}");
        }
    }
}
