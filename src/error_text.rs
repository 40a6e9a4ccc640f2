//! Errors as one line of text, for the CLI's and the TUI's messages.

/// An error and its causes on one line, `error: cause: cause` (anyhow's `{:#}` form), where a
/// cause whose text the line already holds is left out: some errors repeat their source's
/// message in their own.
pub fn error_chain(e: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if line.is_empty() {
            line = text;
        } else if !line.contains(&text) {
            line += ": ";
            line += &text;
        }
    }
    line
}
