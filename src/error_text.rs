//! Errors as one line of text, for the CLI's and the TUI's messages, and text cut to a width.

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

/// `s` cut to `n` characters, its last one an ellipsis when it was longer (the CLI's tables
/// and the TUI's panes).
pub fn ellipsis(s: &str, n: usize) -> String {
    if s.chars().count() <= n {
        s.to_string()
    } else {
        let mut out: String = s.chars().take(n.saturating_sub(1)).collect();
        out.push('…');
        out
    }
}
