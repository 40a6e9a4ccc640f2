//! Everything the app reacts to, on one channel: key presses, mouse clicks and wheel turns and
//! resizes from the input thread,
//! results from the worker, and ticks that animate the spinner; plus the results of file
//! operations, which the run loop feeds back directly.

use super::source::Source;
use super::worker::WorkerMsg;
use crate::scenario::Loaded;
use crossterm::event::{
    KeyCode, KeyEvent, KeyEventKind, KeyModifiers, MouseButton, MouseEvent, MouseEventKind,
};
use std::path::PathBuf;
use std::sync::mpsc::Sender;
use std::time::Duration;

/// One event for [`super::app::App::update`].
#[derive(Debug)]
pub enum Event {
    /// A key press.
    Key(KeyEvent),
    /// A left click or a wheel turn (the input thread passes on no other mouse events).
    Mouse(MouseEvent),
    /// Pasted text (bracketed paste), typed into the field being edited.
    Paste(String),
    /// The terminal's new size (columns, rows).
    Resize(u16, u16),
    /// Animation tick.
    Tick,
    /// A message from the solver worker.
    Worker(WorkerMsg),
    /// The result of opening the scenario the text names (the error as text).
    Opened(String, Result<(Box<Loaded>, Source), String>),
    /// The result of saving the scenario.
    Saved(PathBuf, Result<(), String>),
    /// A save that was not made: a file is there already.
    WouldReplace(PathBuf),
    /// The file names the prompt text `text` can complete to.
    Completed {
        text: String,
        candidates: Vec<String>,
    },
}

impl Event {
    /// A plain key press.
    pub fn key(code: KeyCode) -> Event {
        Event::Key(KeyEvent::new(code, KeyModifiers::NONE))
    }

    /// A character key press (shifted characters come as their upper-case letter).
    pub fn char(c: char) -> Event {
        Event::key(KeyCode::Char(c))
    }

    /// Ctrl + a character.
    pub fn ctrl(c: char) -> Event {
        Event::Key(KeyEvent::new(KeyCode::Char(c), KeyModifiers::CONTROL))
    }

    /// A left click at (`column`, `row`), 0-based from the top left.
    pub fn click(column: u16, row: u16) -> Event {
        Event::mouse(MouseEventKind::Down(MouseButton::Left), column, row)
    }

    /// One notch of the wheel at (`column`, `row`), towards the user (`down`) or away.
    pub fn wheel(down: bool, column: u16, row: u16) -> Event {
        let kind = if down {
            MouseEventKind::ScrollDown
        } else {
            MouseEventKind::ScrollUp
        };
        Event::mouse(kind, column, row)
    }

    fn mouse(kind: MouseEventKind, column: u16, row: u16) -> Event {
        Event::Mouse(MouseEvent {
            kind,
            column,
            row,
            modifiers: KeyModifiers::NONE,
        })
    }
}

/// Whether the app acts on this mouse event: a left press or a vertical wheel turn (moves,
/// drags, releases and other buttons would only flood the channel).
pub fn wanted(m: &MouseEvent) -> bool {
    matches!(
        m.kind,
        MouseEventKind::Down(MouseButton::Left)
            | MouseEventKind::ScrollUp
            | MouseEventKind::ScrollDown
    )
}

/// How often ticks come: under 100 ms, so that a running job is drawn at least 10 times a
/// second even when the worker has nothing to report (the spinner and the elapsed time move).
pub const TICK: Duration = Duration::from_millis(80);

/// Starts the input thread (blocking crossterm reads) and the tick thread, both sending to
/// `tx`. They end when the receiver is dropped (the next send fails).
pub fn spawn_input_and_ticks(tx: Sender<Event>) {
    let input_tx = tx.clone();
    std::thread::Builder::new()
        .name("tui-input".into())
        .spawn(move || {
            loop {
                let ev = match crossterm::event::read() {
                    Ok(crossterm::event::Event::Key(k)) if k.kind != KeyEventKind::Release => {
                        Event::Key(k)
                    }
                    Ok(crossterm::event::Event::Mouse(m)) if wanted(&m) => Event::Mouse(m),
                    Ok(crossterm::event::Event::Resize(w, h)) => Event::Resize(w, h),
                    Ok(crossterm::event::Event::Paste(s)) => Event::Paste(s),
                    Ok(_) => continue,
                    Err(_) => break,
                };
                if input_tx.send(ev).is_err() {
                    break;
                }
            }
        })
        .expect("spawn the input thread");
    spawn_ticks(tx);
}

/// Starts the tick thread alone, sending [`Event::Tick`] every [`TICK`] to `tx` until the
/// receiver is dropped.
pub fn spawn_ticks(tx: Sender<Event>) {
    std::thread::Builder::new()
        .name("tui-tick".into())
        .spawn(move || {
            // On a schedule, not a sleep after each send, so a loaded machine does not slow it.
            let mut next = std::time::Instant::now();
            loop {
                next += TICK;
                std::thread::sleep(next.saturating_duration_since(std::time::Instant::now()));
                if tx.send(Event::Tick).is_err() {
                    break;
                }
            }
        })
        .expect("spawn the tick thread");
}
