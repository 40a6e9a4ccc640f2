//! Shared output helpers: JSON printing and number formatting for tables.

use crate::Vector3;
use std::io::Write;

/// A vector as a JSON array (serde_json writes f64 in shortest round-trip form).
pub fn json_vec(v: &Vector3<f64>) -> serde_json::Value {
    serde_json::json!([v.x, v.y, v.z])
}

/// Prints a JSON value on stdout, one line; a closed pipe is not an error.
pub fn print_json(value: &serde_json::Value) -> anyhow::Result<()> {
    print_text(&format!("{value}\n"))
}

/// Prints text on stdout; a closed pipe (e.g. `| head`) ends output quietly.
pub fn print_text(text: &str) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => Ok(r?),
    }
}

/// The width text output may use: the terminal's when stdout is one, else `COLUMNS` when set
/// to a number, else 80.
pub fn text_width() -> usize {
    use std::io::IsTerminal;
    if std::io::stdout().is_terminal()
        && let Ok((w, _)) = crossterm::terminal::size()
        && w > 0
    {
        return w as usize;
    }
    std::env::var("COLUMNS")
        .ok()
        .and_then(|c| c.trim().parse::<usize>().ok())
        .filter(|&w| w > 0)
        .unwrap_or(80)
}

pub use crate::error_text::ellipsis;

/// `[x, y, z]` with a fixed number of decimals, for human-readable tables.
pub fn fmt_vec(v: &Vector3<f64>, decimals: usize) -> String {
    format!("[{:.d$}, {:.d$}, {:.d$}]", v.x, v.y, v.z, d = decimals)
}

/// Writes a report file named by a command-line flag (`--json FILE`, `--csv FILE`, ...)
/// safely (see [`crate::atomic_file`]); the error names the flag and the path.
pub fn write_report(flag: &str, path: &std::path::Path, text: &str) -> anyhow::Result<()> {
    crate::atomic_file::write_atomic(path, text.as_bytes()).map_err(|e| report_error(flag, &e))
}

/// Refuses, before any work, a report target that [`write_report`] would refuse (a directory,
/// a FIFO or device, a missing directory): bad input, exit status 2.
pub fn check_report_target(flag: &str, path: &std::path::Path) -> Result<(), super::CliError> {
    crate::atomic_file::check_target(path)
        .map_err(|e| super::CliError::input(report_error(flag, &e)))
}

fn report_error(flag: &str, e: &crate::atomic_file::WriteError) -> anyhow::Error {
    anyhow::anyhow!("{flag} {}: cannot write the file: {e}", e.path().display())
}
