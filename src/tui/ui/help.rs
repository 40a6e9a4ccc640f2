//! The help popup: every key.

use super::centered;
use crate::tui::app::App;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Borders, Clear, Paragraph};

/// (key, what it does), grouped; shown by `?` and documented in the README.
pub const KEYS: &[(&str, &[(&str, &str)])] = &[
    (
        "anywhere",
        &[
            ("?", "this help (Esc or ? closes it)"),
            ("Tab / S-Tab, 1-4", "next / previous pane, or pane 1-4"),
            ("↑↓ / jk", "move the selection"),
            ("←→ / hl", "variant (revs x branch); plot in Plots"),
            ("r / R", "solve the selected leg / the whole tour"),
            ("Esc", "cancel the running solve; close a popup"),
            ("s / S / o", "save / save as / open a scenario"),
            ("b", "benchmark: iterations and time vs N"),
            ("q, Ctrl-C", "quit (q twice with unsaved changes)"),
        ],
    ),
    (
        "Legs and Bodies",
        &[
            ("Enter", "edit the leg / make it the scenario's body"),
            ("a / d", "add a leg / duplicate the selected one"),
            ("x", "delete the selected leg (press twice)"),
            ("K / J", "move the leg up / down"),
            ("in the form", "↑↓ field, Enter check, Ctrl-S apply"),
        ],
    ),
];

pub fn draw(f: &mut Frame, app: &App, area: Rect) {
    let t = &app.theme;
    let mut lines = Vec::new();
    for (group, keys) in KEYS {
        lines.push(Line::styled(group.to_string(), t.title()));
        for (k, what) in *keys {
            lines.push(Line::from(vec![
                Span::styled(format!("  {k:<18}"), t.key()),
                Span::raw(what.to_string()),
            ]));
        }
    }
    let h = lines.len() as u16 + 2;
    if h > area.height {
        lines.truncate(area.height.saturating_sub(3) as usize);
        lines.push(Line::styled(
            "… (a taller terminal shows every key)",
            t.dim(),
        ));
    }
    let h = h.min(area.height);
    let r = centered(area, 64, h);
    f.render_widget(Clear, r);
    let block = Block::default()
        .borders(Borders::ALL)
        .border_style(t.border(true))
        .title(Span::styled(" Keys ", t.title()));
    f.render_widget(Paragraph::new(lines).block(block), r);
}
