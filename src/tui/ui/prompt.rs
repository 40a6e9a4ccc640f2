//! The path prompt of open (`o`) and save as (`S`).

use super::centered;
use crate::tui::app::{App, Prompt, PromptKind};
use crate::tui::keys::{self, Action, Context};
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::Modifier;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Borders, Clear, Paragraph, Wrap};

pub fn draw(f: &mut Frame, app: &App, p: &Prompt, area: Rect) {
    let t = &app.theme;
    let title = match p.kind {
        PromptKind::Open => {
            " Open scenario: a path, a file of the user directory or a shipped name "
        }
        PromptKind::SaveAs => " Save scenario as ",
        PromptKind::Rename => " Rename the scenario ",
    };
    let shown = p.candidates.len().min(6);
    let more = p.candidates.len() > shown;
    let r = centered(area, 76, 6 + shown as u16 + u16::from(more));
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
    for c in p.candidates.iter().take(shown) {
        lines.insert(lines.len() - 1, Line::styled(format!("  {c}"), t.dim()));
    }
    if more {
        lines.insert(
            lines.len() - 1,
            Line::styled(
                format!("  … {} more: type on", p.candidates.len() - shown),
                t.dim(),
            ),
        );
    }
    let note = match (p.kind, app.dirty) {
        (PromptKind::Open, true) => "unsaved changes to this scenario will be lost; ",
        _ => "",
    };
    let verb = match p.kind {
        PromptKind::Open => "opens",
        PromptKind::SaveAs => "saves",
        PromptKind::Rename => "renames (u undoes)",
    };
    let tab = if p.kind == PromptKind::Rename {
        String::new()
    } else {
        format!(
            ", {} completes",
            keys::key_name(Context::Prompt, Action::Complete)
        )
    };
    lines.push(Line::styled(
        format!(
            "{note}{} {verb}, {} cancels{tab}",
            keys::key_name(Context::Prompt, Action::Submit),
            keys::key_name(Context::Prompt, Action::ClosePopup)
        ),
        t.dim(),
    ));
    let block = Block::default()
        .borders(Borders::ALL)
        .border_style(t.border(true))
        .title(Span::styled(title, t.title()));
    f.render_widget(
        Paragraph::new(lines)
            .block(block)
            .wrap(Wrap { trim: false }),
        r,
    );
}
