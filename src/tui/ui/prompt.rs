//! The path prompt of open (`o`) and save as (`S`).

use super::centered;
use crate::tui::app::{App, Prompt, PromptKind};
use crate::tui::keys::{self, Action, Context};
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::Modifier;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Borders, Clear, Paragraph};

pub fn draw(f: &mut Frame, app: &App, p: &Prompt, area: Rect) {
    let t = &app.theme;
    let title = match p.kind {
        PromptKind::Open => " Open scenario ",
        PromptKind::SaveAs => " Save scenario as ",
    };
    let r = centered(area, 70, 6);
    f.render_widget(Clear, r);
    let (before, at, after) = p.input.split();
    let mut lines = vec![
        Line::from(vec![
            Span::styled(before, t.input()),
            Span::styled(at, t.input().add_modifier(Modifier::REVERSED)),
            Span::styled(after, t.input()),
        ]),
        Line::raw(""),
    ];
    let note = match (p.kind, app.dirty) {
        (PromptKind::Open, true) => "unsaved changes to this scenario will be lost; ",
        _ => "",
    };
    let verb = if p.kind == PromptKind::Open {
        "opens"
    } else {
        "saves"
    };
    lines.push(Line::styled(
        format!(
            "{note}{} {verb}, {} cancels",
            keys::key_name(Context::Prompt, Action::Submit),
            keys::key_name(Context::Prompt, Action::ClosePopup)
        ),
        t.dim(),
    ));
    let block = Block::default()
        .borders(Borders::ALL)
        .border_style(t.border(true))
        .title(Span::styled(title, t.title()));
    f.render_widget(Paragraph::new(lines).block(block), r);
}
