//! Rendering: a pure function of the [`App`] state onto a frame, one file per pane or popup.
//!
//! Layouts, by terminal size:
//! - 140x34 and above: every pane (Legs and Bodies on the left, Results and Plots on the right);
//! - 100 columns and above: two columns, the last focused of Bodies / Legs on the left and of
//!   Results / Plots on the right;
//! - below: the focused pane fills the screen; the header's tabs say which it is;
//! - below [`MIN_WIDTH`] x [`MIN_HEIGHT`]: only a message saying so.
//!
//! [`fig3`] draws the separate Fig. 3 view (`j2lambert tui --forms FILE`).

pub mod bodies;
pub mod edit;
pub mod fig3;
pub mod help;
pub mod legs;
pub mod plots;
pub mod prompt;
pub mod results;
pub mod scan;

use super::app::{App, Level, MIN_HEIGHT, MIN_WIDTH, Pane, Popup};
use super::hit::{HitMap, PaneHit, Rows};
use super::keys::{self, Action, Context};
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::Style;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Borders, Clear, Paragraph, Wrap};

/// The items whose position `keep` accepts: narrow panes drop some table columns.
pub(crate) fn kept<T>(items: impl IntoIterator<Item = T>, keep: impl Fn(usize) -> bool) -> Vec<T> {
    items
        .into_iter()
        .enumerate()
        .filter(|(k, _)| keep(*k))
        .map(|(_, x)| x)
        .collect()
}

/// The selection style of a table in a focused or unfocused pane.
pub(crate) fn selection_style(t: &super::theme::Theme, focused: bool) -> Style {
    if focused {
        t.selected()
    } else {
        t.selected_unfocused()
    }
}

/// The area below a table's one-line header, where its rows are drawn.
pub(crate) fn rows_below_header(table: Rect, offset: usize, len: usize) -> Rows {
    Rows {
        area: Rect {
            y: table.y.saturating_add(1).min(table.bottom()),
            height: table.height.saturating_sub(1),
            ..table
        },
        offset,
        len,
    }
}

/// Draws the whole screen; returns where the tabs, panes and table rows went (for the mouse).
pub fn draw(f: &mut Frame, app: &App) -> HitMap {
    let mut hits = HitMap::default();
    let area = f.area();
    if area.width < MIN_WIDTH || area.height < MIN_HEIGHT {
        draw_too_small(f, app, area);
        return hits;
    }
    let [header, main, status] = Layout::vertical([
        Constraint::Length(1),
        Constraint::Min(0),
        Constraint::Length(1),
    ])
    .areas(area);
    hits.tabs = draw_header(f, app, header);
    draw_status(f, app, status);
    if let Some(v) = &app.scan {
        scan::draw(f, app, v, main);
    } else if is_wide(area) {
        let [left, right] =
            Layout::horizontal([Constraint::Percentage(42), Constraint::Percentage(58)])
                .areas(main);
        let [legs_a, bodies_a] =
            Layout::vertical([Constraint::Percentage(55), Constraint::Percentage(45)]).areas(left);
        let [results_a, plots_a] =
            Layout::vertical([Constraint::Percentage(50), Constraint::Percentage(50)]).areas(right);
        for (pane, a) in [
            (Pane::Legs, legs_a),
            (Pane::Bodies, bodies_a),
            (Pane::Results, results_a),
            (Pane::Plots, plots_a),
        ] {
            hits.panes.push(draw_pane(f, app, pane, a));
        }
    } else if main.width >= 100 {
        let [left, right] =
            Layout::horizontal([Constraint::Percentage(42), Constraint::Percentage(58)])
                .areas(main);
        hits.panes.push(draw_pane(f, app, app.left_pane, left));
        hits.panes.push(draw_pane(f, app, app.right_pane, right));
    } else {
        hits.panes.push(draw_pane(f, app, app.focus, main));
    }
    match &app.popup {
        Some(Popup::Help) => help::draw(f, app, area),
        Some(Popup::Prompt(p)) => prompt::draw(f, app, p, area),
        Some(Popup::Edit(form)) => edit::draw(f, app, form, area),
        Some(Popup::Error { title, text }) => draw_error(f, app, title, text, area),
        Some(Popup::Confirm { title, text, .. }) => draw_confirm(f, app, title, text, area),
        None => {}
    }
    hits
}

fn draw_pane(f: &mut Frame, app: &App, pane: Pane, area: Rect) -> PaneHit {
    let rows = match pane {
        Pane::Bodies => bodies::draw(f, app, area),
        Pane::Legs => legs::draw(f, app, area),
        Pane::Results => results::draw(f, app, area),
        Pane::Plots => {
            plots::draw(f, app, area);
            None
        }
    };
    PaneHit { pane, area, rows }
}

/// Whether all panes fit at once.
pub fn is_wide(area: Rect) -> bool {
    area.width >= 140 && area.height >= 34
}

fn draw_too_small(f: &mut Frame, app: &App, area: Rect) {
    let t = &app.theme;
    let lines = vec![
        Line::styled("j2lambert", t.title()),
        Line::raw(""),
        Line::styled("terminal too small", t.warn()),
        Line::raw(format!("{}x{}", area.width, area.height)),
        Line::raw(format!("need {MIN_WIDTH}x{MIN_HEIGHT}")),
        Line::raw(""),
        Line::styled("enlarge it, or q to quit", t.dim()),
    ];
    let h = (lines.len() as u16).min(area.height);
    let y = area.y + area.height.saturating_sub(h) / 2;
    let r = Rect::new(area.x, y, area.width, h);
    f.render_widget(
        Paragraph::new(lines).alignment(ratatui::layout::Alignment::Center),
        r,
    );
}

/// The header; returns where each pane's tab went.
fn draw_header(f: &mut Frame, app: &App, area: Rect) -> Vec<(Pane, Rect)> {
    let t = &app.theme;
    let mut tabs = Vec::new();
    for (k, p) in Pane::ALL.iter().enumerate() {
        let label = format!(" {} {} ", k + 1, p.title());
        tabs.push(if *p == app.focus {
            Span::styled(label, t.selected())
        } else {
            Span::styled(label, t.dim())
        });
    }
    let tabs_w: u16 = tabs.iter().map(|s| s.width() as u16).sum();
    let [l, r] = Layout::horizontal([Constraint::Min(0), Constraint::Length(tabs_w)]).areas(area);
    let mut left = vec![
        Span::styled(" j2lambert ", t.title()),
        Span::raw(" "),
        Span::styled(
            app.scenario.name.clone(),
            Style::new().add_modifier(ratatui::style::Modifier::BOLD),
        ),
    ];
    if app.dirty {
        left.push(Span::styled("*", t.warn()));
    }
    if let Some(b) = &app.body {
        left.push(Span::raw(format!(" · {}", b.name)));
    }
    let origin = app.origin_label();
    let used: usize = left.iter().map(|s| s.width()).sum();
    let room = (l.width as usize).saturating_sub(used + 3);
    if room >= 12 {
        left.push(Span::styled(
            format!(" · {}", truncate_left(&origin, room)),
            t.dim(),
        ));
    }
    let mut places = Vec::new();
    let mut x = r.x;
    for (p, span) in Pane::ALL.iter().zip(&tabs) {
        let w = (span.width() as u16).min(r.right().saturating_sub(x));
        places.push((*p, Rect::new(x, r.y, w, 1)));
        x += w;
    }
    f.render_widget(Paragraph::new(Line::from(left)), l);
    f.render_widget(Paragraph::new(Line::from(tabs)), r);
    places
}

/// `s` cut to its last `n` characters with a leading ellipsis (for paths).
pub fn truncate_left(s: &str, n: usize) -> String {
    let count = s.chars().count();
    if count <= n {
        s.to_string()
    } else {
        let tail: String = s.chars().skip(count - n.saturating_sub(1)).collect();
        format!("…{tail}")
    }
}

fn draw_status(f: &mut Frame, app: &App, area: Rect) {
    let t = &app.theme;
    let mut right: Vec<Span> = Vec::new();
    if let Some(r) = &app.running {
        let frac = if r.total == 0 {
            0.0
        } else {
            r.done as f64 / r.total as f64
        };
        let cells = 10usize;
        let filled = ((frac * cells as f64).round() as usize).min(cells);
        right.push(Span::styled(format!("{} ", app.spinner()), t.key()));
        right.push(Span::raw(format!("{} ", truncate(&r.what, 28))));
        right.push(Span::styled("█".repeat(filled), t.ok()));
        right.push(Span::styled("░".repeat(cells - filled), t.dim()));
        right.push(Span::raw(format!(
            " {}/{} {:.1}s{} ",
            r.done,
            r.total,
            app.elapsed_s().unwrap_or(0.0),
            if r.cancelling { " cancelling" } else { "" }
        )));
    }
    let right_w: u16 = right.iter().map(|s| s.width() as u16).sum();
    let [l, r] = Layout::horizontal([Constraint::Min(0), Constraint::Length(right_w)]).areas(area);
    let left = match &app.notice {
        Some(n) => {
            let style = match n.level {
                Level::Info => t.ok(),
                Level::Warn => t.warn(),
                Level::Error => t.bad(),
            };
            Line::from(Span::styled(format!(" {}", n.text), style))
        }
        None if app.scan.is_some() => hints(app, Context::Scan),
        None => hints(app, Context::Main),
    };
    f.render_widget(Paragraph::new(left), l);
    f.render_widget(Paragraph::new(Line::from(right)), r);
}

/// The line of key hints of `context` from the key table, as they are while a job runs or
/// not.
pub fn hints(app: &App, context: Context) -> Line<'static> {
    let items = keys::hints(context, app.running.is_some());
    hints_in(
        &app.theme,
        items.into_iter().map(|h| (h.keys, h.text.to_string())),
    )
}

/// A line of (keys, what they do) hints in theme `t` (for views without an [`App`]).
pub fn hints_in(
    t: &super::theme::Theme,
    items: impl IntoIterator<Item = (String, String)>,
) -> Line<'static> {
    let mut spans = vec![Span::raw(" ")];
    for (k, what) in items {
        spans.push(Span::styled(k, t.key()));
        spans.push(Span::styled(format!(" {what}  "), t.dim()));
    }
    Line::from(spans)
}

/// The bordered block of a pane, bright when focused.
pub fn pane_block<'a>(app: &App, pane: Pane, title: Line<'a>) -> Block<'a> {
    let focused = app.focus == pane;
    Block::default()
        .borders(Borders::ALL)
        .border_style(app.theme.border(focused))
        .title(title)
}

/// A centred rectangle of at most `w` x `h` inside `area`.
pub fn centered(area: Rect, w: u16, h: u16) -> Rect {
    let w = w.min(area.width);
    let h = h.min(area.height);
    Rect::new(
        area.x + (area.width - w) / 2,
        area.y + (area.height - h) / 2,
        w,
        h,
    )
}

fn draw_error(f: &mut Frame, app: &App, title: &str, text: &str, area: Rect) {
    let t = &app.theme;
    let r = centered(area, 72, 12);
    f.render_widget(Clear, r);
    let block = Block::default()
        .borders(Borders::ALL)
        .border_style(t.bad())
        .title(Span::styled(format!(" {title} "), t.bad()));
    let mut lines: Vec<Line> = text.lines().map(|l| Line::raw(l.to_string())).collect();
    lines.push(Line::raw(""));
    lines.push(Line::styled(
        format!(
            "{} closes this (other keys do nothing)",
            keys_of(Context::ErrorPopup, Action::ClosePopup)
        ),
        t.dim(),
    ));
    f.render_widget(
        Paragraph::new(lines)
            .block(block)
            .wrap(Wrap { trim: false }),
        r,
    );
}

/// Every key of `action` in `context`, `Esc or Enter`.
fn keys_of(context: Context, action: Action) -> String {
    let names: Vec<String> = keys::bindings()
        .filter(|b| b.context == context && b.action == action)
        .flat_map(|b| b.keys.iter().map(|k| k.name()))
        .collect();
    names.join(" or ")
}

fn draw_confirm(f: &mut Frame, app: &App, title: &str, text: &str, area: Rect) {
    let t = &app.theme;
    let r = centered(area, 64, 10);
    f.render_widget(Clear, r);
    let block = Block::default()
        .borders(Borders::ALL)
        .border_style(t.warn())
        .title(Span::styled(format!(" {title} "), t.warn()));
    let mut lines: Vec<Line> = text.lines().map(|l| Line::raw(l.to_string())).collect();
    lines.push(Line::raw(""));
    lines.push(Line::from(vec![
        Span::styled(keys_of(Context::ConfirmPopup, Action::Yes), t.key()),
        Span::styled(" yes   ", t.dim()),
        Span::styled(keys_of(Context::ConfirmPopup, Action::No), t.key()),
        Span::styled(" no   (other keys do nothing)", t.dim()),
    ]));
    f.render_widget(
        Paragraph::new(lines)
            .block(block)
            .wrap(Wrap { trim: false }),
        r,
    );
}

/// `s` cut to `n` characters with an ellipsis.
pub use crate::error_text::ellipsis as truncate;

/// A number in engineering-friendly scientific form: `1.2e-3`, `inf`.
pub fn sci(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x.is_infinite() {
        "inf".into()
    } else if x == 0.0 {
        "0".into()
    } else {
        format!("{x:.1e}")
    }
}

/// `x` with `sig` significant digits, plain notation for 1e-3 <= |x| < 1e6.
pub fn sig(x: f64, sig: usize) -> String {
    if !x.is_finite() {
        return sci(x);
    }
    if x == 0.0 {
        return "0".into();
    }
    let mag = x.abs().log10().floor() as i32;
    if !(-3..6).contains(&mag) {
        return format!("{:.*e}", sig.saturating_sub(1), x);
    }
    let decimals = (sig as i32 - 1 - mag).max(0) as usize;
    format!("{x:.decimals$}")
}

/// A velocity in km/s with 4 decimals, or a dash.
pub fn kms(x: Option<f64>) -> String {
    match x {
        Some(v) if v.is_finite() => fixed(v, 4),
        _ => "—".into(),
    }
}

/// A solver message as people read it: every number with more than 4 significant figures
/// rounded to 4 (`3.3865508200682383e-8` → `3.387e-8`, `1363738.9113251243` → `1.364e6`),
/// and a leading "not converged: " dropped, once or repeated (the conv column says it).
pub fn readable(msg: &str) -> String {
    let mut text = msg.trim();
    while let Some(rest) = text.strip_prefix("not converged: ") {
        text = rest;
    }
    let mut out = String::with_capacity(text.len());
    let chars: Vec<char> = text.chars().collect();
    let mut i = 0;
    while i < chars.len() {
        let starts_number = chars[i].is_ascii_digit()
            && (i == 0 || !(chars[i - 1].is_alphanumeric() || chars[i - 1] == '_'));
        if !starts_number {
            out.push(chars[i]);
            i += 1;
            continue;
        }
        let mut j = i;
        while j < chars.len() && chars[j].is_ascii_digit() {
            j += 1;
        }
        if j + 1 < chars.len() && chars[j] == '.' && chars[j + 1].is_ascii_digit() {
            j += 1;
            while j < chars.len() && chars[j].is_ascii_digit() {
                j += 1;
            }
        }
        if j + 1 < chars.len() && (chars[j] == 'e' || chars[j] == 'E') {
            let mut k = j + 1;
            if k < chars.len() && (chars[k] == '-' || chars[k] == '+') {
                k += 1;
            }
            if k < chars.len() && chars[k].is_ascii_digit() {
                while k < chars.len() && chars[k].is_ascii_digit() {
                    k += 1;
                }
                j = k;
            }
        }
        let token: String = chars[i..j].iter().collect();
        let digits = token
            .split(['e', 'E'])
            .next()
            .unwrap_or("")
            .chars()
            .filter(char::is_ascii_digit)
            .collect::<String>();
        let significant = digits.trim_start_matches('0').len();
        let is_float = token.contains(['.', 'e', 'E']);
        match token.parse::<f64>() {
            Ok(x) if is_float && significant > 4 => out.push_str(&round4(x)),
            _ => out.push_str(&token),
        }
        i = j;
    }
    out
}

/// 4 significant figures: plain from 1e-3 to 1e5, else `1.364e6`.
fn round4(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let mag = x.abs().log10().floor() as i32;
    if !(-3..5).contains(&mag) {
        let s = format!("{x:.3e}");
        return s;
    }
    let decimals = (3 - mag).max(0) as usize;
    let s = format!("{x:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// `x` with `decimals` decimals, never `-0.0000`.
pub fn fixed(x: f64, decimals: usize) -> String {
    no_negative_zero(format!("{x:.decimals$}"))
}

/// A formatted number without the minus of a value that rounds to zero (`-0.00` → `0.00`).
pub fn no_negative_zero(s: String) -> String {
    match s.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| matches!(c, '0' | '.')) => rest.to_string(),
        _ => s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_are_rounded_and_lose_doubled_prefixes() {
        let raw = "not converged: not converged: step size collapsed to 3.3865508200682383e-8 \
                   at t = 9035.999364948493 (minimum 3.456e-8); singular or stiff problem; best \
                   miss 1363738.9113251243 km after 12 iterations";
        assert_eq!(
            readable(raw),
            "step size collapsed to 3.387e-8 at t = 9036 (minimum 3.456e-8); singular or stiff \
             problem; best miss 1.364e6 km after 12 iterations"
        );
        assert_eq!(
            readable("cap (2000) with residual 0.00123456 km"),
            "cap (2000) with residual 0.001235 km"
        );
        assert_eq!(readable("S_dv1-Sph and r2 = 1.5"), "S_dv1-Sph and r2 = 1.5");
    }

    #[test]
    fn no_negative_zeros() {
        assert_eq!(fixed(-0.0, 4), "0.0000");
        assert_eq!(fixed(-0.00001, 4), "0.0000");
        assert_eq!(fixed(-1.5, 1), "-1.5");
        assert_eq!(kms(Some(-0.0)), "0.0000");
    }
}
