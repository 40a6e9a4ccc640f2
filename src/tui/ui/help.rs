//! The help popup: every key, from the key table's sections.

use super::centered;
use crate::tui::app::App;
use crate::tui::keys;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Borders, Clear, Paragraph};

pub fn draw(f: &mut Frame, app: &App, area: Rect) {
    let t = &app.theme;
    let mut lines = Vec::new();
    for group in keys::Group::ALL {
        lines.push(Line::styled(group.title(), t.title()));
        for e in keys::group(group) {
            lines.push(Line::from(vec![
                Span::styled(format!("  {:<18}", keys::plain(e.keys)), t.key()),
                Span::raw(keys::plain(e.help)),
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
