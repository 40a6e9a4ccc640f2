//! Terminal setup and teardown: raw mode, the alternate screen, bracketed paste and mouse
//! capture on the way in, all undone on
//! the way out, on an error (the [`TerminalGuard`]'s drop), on a panic (the hook installed by
//! [`install_panic_hook`]) and on SIGTERM, SIGHUP, SIGINT or SIGQUIT (the thread started by
//! [`install_signal_handlers`]), so neither a crash nor a `kill` leaves the user's shell in raw
//! mode.

use crossterm::{
    cursor,
    event::{DisableBracketedPaste, DisableMouseCapture, EnableBracketedPaste, EnableMouseCapture},
    execute,
    terminal::{EnterAlternateScreen, LeaveAlternateScreen, disable_raw_mode, enable_raw_mode},
};
use ratatui::{Terminal, backend::CrosstermBackend};
use std::io::{self, Stdout, Write};
use std::sync::{Mutex, MutexGuard, PoisonError};
use std::time::{Duration, Instant};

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

/// Raw mode, the alternate screen, bracketed paste, mouse capture; the panic hook and the
/// signal handlers first.
pub fn setup() -> io::Result<TerminalGuard> {
    install_panic_hook();
    install_signal_handlers()?;
    enable_raw_mode()?;
    let mut stdout = io::stdout();
    if let Err(e) = execute!(
        stdout,
        EnterAlternateScreen,
        EnableBracketedPaste,
        EnableMouseCapture,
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
    let _ = restore_screen(&mut io::stdout());
}

/// Writes what undoes [`setup`]'s screen changes: mouse capture and bracketed paste off, the
/// normal screen back, the cursor shown.
pub fn restore_screen(out: &mut impl Write) -> io::Result<()> {
    execute!(
        out,
        DisableMouseCapture,
        DisableBracketedPaste,
        LeaveAlternateScreen,
        cursor::Show
    )
}

/// Held while a frame is drawn, and by the signal thread while it restores, so that no frame
/// is half-written over the restored screen.
static SCREEN: Mutex<()> = Mutex::new(());

/// Takes the screen for one frame (a panic while drawing leaves the lock usable).
pub fn screen_lock() -> MutexGuard<'static, ()> {
    SCREEN.lock().unwrap_or_else(PoisonError::into_inner)
}

/// The signals that end the UI from outside: `kill`, a closed terminal window, Ctrl-C or
/// Ctrl-\ sent to the process (in raw mode the keys themselves arrive as key presses).
#[cfg(unix)]
pub const TERMINATING_SIGNALS: [i32; 4] = [
    signal_hook::consts::SIGTERM,
    signal_hook::consts::SIGHUP,
    signal_hook::consts::SIGINT,
    signal_hook::consts::SIGQUIT,
];

/// Starts, once per process, a thread that waits for one of [`TERMINATING_SIGNALS`], restores
/// the terminal, and then ends the process as the signal would have (so the shell still
/// reports "Terminated", status 128 + the signal number).
#[cfg(unix)]
pub fn install_signal_handlers() -> io::Result<()> {
    use std::sync::atomic::{AtomicBool, Ordering};
    static STARTED: AtomicBool = AtomicBool::new(false);
    if STARTED.swap(true, Ordering::SeqCst) {
        return Ok(());
    }
    let mut signals = signal_hook::iterator::Signals::new(TERMINATING_SIGNALS)?;
    std::thread::Builder::new()
        .name("tui-signals".into())
        .spawn(move || {
            if let Some(signal) = signals.forever().next() {
                // A frame being drawn finishes first; a drawing stuck on a stopped terminal
                // (Ctrl-S) must not keep the signal from ending the process.
                let _screen = screen_lock_within(Duration::from_millis(500));
                restore();
                let _ = signal_hook::low_level::emulate_default_handler(signal);
                std::process::exit(128 + signal);
            }
        })?;
    Ok(())
}

#[cfg(not(unix))]
pub fn install_signal_handlers() -> io::Result<()> {
    Ok(())
}

/// [`screen_lock`], or None after `wait`.
fn screen_lock_within(wait: Duration) -> Option<MutexGuard<'static, ()>> {
    let deadline = Instant::now() + wait;
    loop {
        match SCREEN.try_lock() {
            Ok(g) => return Some(g),
            Err(std::sync::TryLockError::Poisoned(p)) => return Some(p.into_inner()),
            Err(std::sync::TryLockError::WouldBlock) if Instant::now() < deadline => {
                std::thread::sleep(Duration::from_millis(5));
            }
            Err(std::sync::TryLockError::WouldBlock) => return None,
        }
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// What the signal thread, the guard and the panic hook write: the escape sequences that
    /// leave the alternate screen, show the cursor, end bracketed paste and give the mouse back
    /// to the terminal (clicks and the wheel select and scroll in the shell again).
    #[test]
    fn restoring_leaves_the_alternate_screen_and_shows_the_cursor() {
        let mut out = Vec::new();
        restore_screen(&mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        for (what, seq) in [
            ("leave the alternate screen", "\x1b[?1049l"),
            ("show the cursor", "\x1b[?25h"),
            ("end bracketed paste", "\x1b[?2004l"),
            ("stop reporting clicks", "\x1b[?1000l"),
            ("stop reporting drags", "\x1b[?1002l"),
            ("stop reporting motion", "\x1b[?1003l"),
            ("stop SGR mouse coordinates", "\x1b[?1006l"),
        ] {
            assert!(text.contains(seq), "{what}: {text:?}");
        }
    }

    #[test]
    fn a_held_screen_lock_delays_the_signal_thread_only_so_long() {
        let held = screen_lock();
        let t0 = Instant::now();
        assert!(screen_lock_within(Duration::from_millis(50)).is_none());
        assert!(t0.elapsed() >= Duration::from_millis(50));
        drop(held);
        assert!(screen_lock_within(Duration::from_millis(50)).is_some());
    }
}
