//! Terminal setup and teardown: raw mode and the alternate screen on the way in, both undone on
//! the way out, on an error (the [`TerminalGuard`]'s drop) and on a panic (the hook installed by
//! [`install_panic_hook`]), so a crash never leaves the user's shell in raw mode.

use crossterm::{
    cursor,
    event::{DisableBracketedPaste, EnableBracketedPaste},
    execute,
    terminal::{EnterAlternateScreen, LeaveAlternateScreen, disable_raw_mode, enable_raw_mode},
};
use ratatui::{Terminal, backend::CrosstermBackend};
use std::io::{self, Stdout};

/// The real terminal.
pub type Tty = Terminal<CrosstermBackend<Stdout>>;

/// Restores the terminal when dropped.
pub struct TerminalGuard {
    pub terminal: Tty,
}

impl Drop for TerminalGuard {
    fn drop(&mut self) {
        restore();
        let _ = self.terminal.show_cursor();
    }
}

/// Raw mode, the alternate screen, bracketed paste; the panic hook first.
pub fn setup() -> io::Result<TerminalGuard> {
    install_panic_hook();
    enable_raw_mode()?;
    let mut stdout = io::stdout();
    if let Err(e) = execute!(
        stdout,
        EnterAlternateScreen,
        EnableBracketedPaste,
        cursor::Hide
    ) {
        restore();
        return Err(e);
    }
    match Terminal::new(CrosstermBackend::new(stdout)) {
        Ok(terminal) => Ok(TerminalGuard { terminal }),
        Err(e) => {
            restore();
            Err(e)
        }
    }
}

/// Leaves the alternate screen and raw mode (idempotent; errors are ignored because this also
/// runs while panicking).
pub fn restore() {
    let _ = disable_raw_mode();
    let _ = execute!(
        io::stdout(),
        DisableBracketedPaste,
        LeaveAlternateScreen,
        cursor::Show
    );
}

/// The name of the solver thread, whose panics the UI reports itself (see
/// [`install_panic_hook`]).
pub const WORKER_THREAD: &str = "tui-worker";

/// The message of the last panic on the worker thread, for the UI to show.
pub static WORKER_PANIC: std::sync::Mutex<Option<String>> = std::sync::Mutex::new(None);

/// Chains a hook before the current panic hook that restores the terminal, so the panic
/// message is printed on the normal screen. A panic on the solver thread instead is kept in
/// [`WORKER_PANIC`]: the worker catches it and the UI shows it, and keeps running.
pub fn install_panic_hook() {
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if std::thread::current().name() == Some(WORKER_THREAD) {
            if let Ok(mut slot) = WORKER_PANIC.lock() {
                *slot = Some(info.to_string());
            }
            return;
        }
        restore();
        previous(info);
    }));
}
