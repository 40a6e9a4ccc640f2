//! The leg edit form: one line per field (its TOML text), the error of a refused field in
//! place under it, [apply], and why the edited leg cannot be solved when the plan says so.

use super::centered;
use crate::tui::app::App;
use crate::tui::form::EditForm;
use crate::tui::keys::{self, Context};
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::Modifier;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Borders, Clear, Paragraph, Wrap};

pub fn draw(f: &mut Frame, app: &App, form: &EditForm, area: Rect) {
    let t = &app.theme;
    let width = area.width.saturating_sub(4).min(96);
    let label_w = 14usize;
    let mut lines: Vec<Line> = Vec::new();
    let mut sel_line = 0;
    for (k, field) in form.fields.iter().enumerate() {
        let selected = k == form.sel;
        if selected {
            sel_line = lines.len();
        }
        let label_style = if field.error.is_some() {
            t.bad()
        } else if selected {
            t.key()
        } else {
            t.dim()
        };
        let mark = if field.input.text != field.original {
            "*"
        } else {
            " "
        };
        let mut spans = vec![Span::styled(
            format!("{mark}{:<w$}", field.name, w = label_w - 1),
            label_style,
        )];
        if selected {
            let (before, at, after) = field.input.split();
            spans.push(Span::styled(before, t.input()));
            spans.push(Span::styled(at, t.input().add_modifier(Modifier::REVERSED)));
            spans.push(Span::styled(after, t.input()));
        } else if field.input.text.is_empty() {
            spans.push(Span::styled("(default)", t.dim()));
        } else {
            spans.push(Span::raw(field.input.text.clone()));
        }
        lines.push(Line::from(spans));
        if let Some(e) = &field.error {
            let room = (width as usize).saturating_sub(label_w + 4).max(10);
            for (k, part) in wrap(e, room).into_iter().enumerate() {
                let mark = if k == 0 { "↳ " } else { "  " };
                lines.push(Line::styled(
                    format!("{:w$}{mark}{part}", "", w = label_w),
                    t.bad(),
                ));
            }
        }
    }
    let apply_sel = form.sel == form.apply_row();
    if apply_sel {
        sel_line = lines.len();
    }
    lines.push(Line::from(vec![
        Span::raw(format!("{:w$}", "", w = label_w)),
        Span::styled(
            if form.plan_error.is_some() {
                "[ apply anyway ]"
            } else {
                "[ apply ]"
            },
            if apply_sel { t.selected() } else { t.key() },
        ),
    ]));

    let mut footer: Vec<Line> = Vec::new();
    if let Some(e) = &form.plan_error {
        footer.push(Line::styled(
            format!("this leg cannot be solved as edited: {e}"),
            t.bad(),
        ));
        footer.push(Line::styled(
            "fix it, or apply again to keep it anyway (it will show as an error)",
            t.warn(),
        ));
    }
    // The form's own keys, flush left and without a trailing gap so they wrap tidily.
    let items = keys::hints(Context::Form, false);
    let last = items.len().saturating_sub(1);
    let mut spans = Vec::new();
    for (k, h) in items.into_iter().enumerate() {
        let gap = if k == last { "" } else { "  " };
        spans.push(Span::styled(h.keys, t.key()));
        spans.push(Span::styled(format!(" {}{gap}", h.text), t.dim()));
    }
    footer.push(Line::from(spans));
    let footer_h = footer
        .iter()
        .map(|l| {
            (l.width() as u16)
                .div_ceil(width.saturating_sub(2).max(1))
                .max(1)
        })
        .sum::<u16>();
    let want_h = lines.len() as u16 + footer_h + 3;
    let r = centered(area, width, want_h.min(area.height));
    f.render_widget(Clear, r);
    let block = Block::default()
        .borders(Borders::ALL)
        .border_style(t.border(true))
        .title(Span::styled(
            format!(" Edit leg: {} ", form.original.name),
            t.title(),
        ));
    let inner = block.inner(r);
    f.render_widget(block, r);
    let [fields_a, _, footer_a] = Layout::vertical([
        Constraint::Min(1),
        Constraint::Length(1),
        Constraint::Length(footer_h),
    ])
    .areas(inner);
    // Scroll so the selected line stays visible.
    let h = fields_a.height as usize;
    let skip = if sel_line >= h { sel_line + 1 - h } else { 0 };
    let visible: Vec<Line> = lines.into_iter().skip(skip).take(h).collect();
    f.render_widget(Paragraph::new(visible), fields_a);
    f.render_widget(Paragraph::new(footer).wrap(Wrap { trim: true }), footer_a);
}

/// `text` in lines of at most `width` characters, broken at spaces where possible.
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split(' ') {
        let (n, w) = (line.chars().count(), word.chars().count());
        if n > 0 && n + 1 + w > width {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
        while line.chars().count() > width {
            let head: String = line.chars().take(width).collect();
            line = line.chars().skip(width).collect();
            lines.push(head);
        }
    }
    if !line.is_empty() || lines.is_empty() {
        lines.push(line);
    }
    lines
}

#[cfg(test)]
mod tests {
    #[test]
    fn wrap_breaks_at_spaces_and_splits_long_words() {
        assert_eq!(super::wrap("ab cd ef", 5), vec!["ab cd", "ef"]);
        assert_eq!(super::wrap("abcdefgh", 3), vec!["abc", "def", "gh"]);
        assert_eq!(super::wrap("", 3), vec![""]);
    }
}
