//! The Fig. 3 view (`j2lambert tui --forms FILE`): the MSE per epoch of every sample form on
//! a log10 y axis labelled in decades (1e-1, 1e-2, ...), a legend of the forms with their
//! last MSE on the right (below the chart when the screen is narrow), the title saying what
//! is plotted, and a footer with the keys. A pure function of the [`Fig3View`].

use super::plots::pow10_label;
use super::{hints_in, sci, truncate};
use crate::tui::fig3_view::{Curve, Fig3View};
use crate::tui::keys::{self, Action, Context};
use ratatui::Frame;
use ratatui::layout::{Alignment, Constraint, Layout, Rect};
use ratatui::style::Style;
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis, Block, Borders, Chart, Dataset, GraphType, Paragraph, Wrap};

/// Below this size only a message is drawn.
pub const MIN_WIDTH: u16 = 40;
/// Below this size only a message is drawn.
pub const MIN_HEIGHT: u16 = 12;

/// Draws the whole screen.
pub fn draw(f: &mut Frame, view: &Fig3View) {
    let area = f.area();
    let t = &view.theme;
    if area.width < MIN_WIDTH || area.height < MIN_HEIGHT {
        let lines = vec![
            Line::styled("terminal too small", t.warn()),
            Line::raw(format!(
                "{}x{}, need {MIN_WIDTH}x{MIN_HEIGHT}",
                area.width, area.height
            )),
            Line::styled("enlarge it, or q to quit", t.dim()),
        ];
        let y = area.y + area.height.saturating_sub(3) / 2;
        let r = Rect::new(area.x, y, area.width, 3.min(area.height));
        f.render_widget(Paragraph::new(lines).alignment(Alignment::Center), r);
        return;
    }
    let [main, footer] = Layout::vertical([Constraint::Min(0), Constraint::Length(1)]).areas(area);
    let block = Block::default()
        .borders(Borders::ALL)
        .border_style(t.border(true))
        .title(Span::styled(
            format!(" {} ", truncate(&title(view), main.width as usize - 4)),
            t.title(),
        ));
    let inner = block.inner(main);
    f.render_widget(block, main);
    let legend = legend_lines(view);
    let legend_w = legend.iter().map(Line::width).max().unwrap_or(0) as u16 + 1;
    let (chart_a, legend_a) = if inner.width >= 3 * legend_w {
        let [c, l] = Layout::horizontal([Constraint::Min(0), Constraint::Length(legend_w)])
            .spacing(1)
            .areas(inner);
        (c, l)
    } else {
        let [c, l] = Layout::vertical([Constraint::Min(0), Constraint::Length(2)]).areas(inner);
        (c, l)
    };
    chart(f, view, chart_a);
    if legend_a.height >= legend.len() as u16 {
        f.render_widget(Paragraph::new(legend), legend_a);
    } else {
        // Narrow: the forms on one wrapped line, without the header and values.
        let spans: Vec<Span> = (0..view.data.forms.len())
            .flat_map(|k| legend_entry(view, k, None))
            .collect();
        f.render_widget(
            Paragraph::new(Line::from(spans)).wrap(Wrap { trim: true }),
            legend_a,
        );
    }
    f.render_widget(Paragraph::new(footer_line(view)), footer);
}

/// "Fig. 3: validation MSE per epoch, 8 forms, jupiter, 100000 samples".
pub fn title(view: &Fig3View) -> String {
    let d = &view.data;
    let mut s = format!(
        "Fig. 3: {} MSE per epoch, {} form{}",
        view.curve.label(),
        d.forms.len(),
        if d.forms.len() == 1 { "" } else { "s" }
    );
    if let Some(b) = &d.body {
        s.push_str(&format!(", {b}"));
    }
    match (d.count, d.used) {
        (Some(c), Some(u)) if u != c => s.push_str(&format!(", {c} samples ({u} used)")),
        (Some(c), _) => s.push_str(&format!(", {c} samples")),
        (None, Some(u)) => s.push_str(&format!(", {u} samples")),
        (None, None) => {}
    }
    s
}

/// `━ S_v-Car` in the form's colour, then its last MSE when `value` is given.
fn legend_entry(view: &Fig3View, k: usize, value: Option<usize>) -> Vec<Span<'static>> {
    let t = &view.theme;
    let colour = Style::new().fg(t.series_color(k));
    let name = &view.data.forms[k].name;
    let mut spans = vec![Span::styled("━ ", colour)];
    match value {
        Some(width) => {
            let last = view.points(k).last().map_or("—".into(), |p| sci(p.1));
            spans.push(Span::raw(format!("{name:<width$} ")));
            spans.push(Span::styled(format!("{last:>7}"), t.dim()));
        }
        None => spans.push(Span::raw(format!("{name}  "))),
    }
    spans
}

/// The legend column: a header, then one line per form with its last MSE.
fn legend_lines(view: &Fig3View) -> Vec<Line<'static>> {
    let t = &view.theme;
    let width = view
        .data
        .forms
        .iter()
        .map(|f| f.name.chars().count())
        .max()
        .unwrap_or(0)
        .max(4);
    let mut lines = vec![Line::styled(
        format!("  {:<width$} {:>7}", "form", "last"),
        t.header(),
    )];
    lines
        .extend((0..view.data.forms.len()).map(|k| Line::from(legend_entry(view, k, Some(width)))));
    lines
}

fn chart(f: &mut Frame, view: &Fig3View, area: Rect) {
    let t = &view.theme;
    let series: Vec<(usize, Vec<(f64, f64)>)> = (0..view.data.forms.len())
        .map(|k| {
            let pts = view
                .points(k)
                .iter()
                // The data holds only plottable points; a view built by hand may not.
                .filter(|(e, m)| e.is_finite() && m.is_finite() && *m > 0.0)
                .map(|&(e, m)| (e, m.log10()))
                .collect();
            (k, pts)
        })
        .filter(|(_, p): &(usize, Vec<(f64, f64)>)| !p.is_empty())
        .collect();
    if series.is_empty() {
        let text = format!(
            "no finite positive {} MSE in this file: nothing to plot on a log scale{}",
            view.curve.label(),
            if view.curve == Curve::Train {
                " (t shows the validation curves)"
            } else {
                ""
            }
        );
        f.render_widget(
            Paragraph::new(Line::styled(text, t.dim())).wrap(Wrap { trim: true }),
            area,
        );
        return;
    }
    let all = || series.iter().flat_map(|(_, p)| p.iter());
    let (x_lo, x_hi) = all().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
        (lo.min(p.0), hi.max(p.0))
    });
    let x_hi = x_hi.max(x_lo + 1.0);
    let (y_lo, y_hi) = all().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
        (lo.min(p.1), hi.max(p.1))
    });
    // Rows for labels: the graph is the area less the x labels and title; one label per
    // two rows at most.
    let max_labels = (area.height.saturating_sub(3) as usize / 2).max(2);
    let (y_bounds, ticks) = super::plots::decade_ticks(y_lo, y_hi, max_labels);
    let datasets: Vec<Dataset> = series
        .iter()
        .map(|(k, pts)| {
            Dataset::default()
                .marker(Marker::Braille)
                .graph_type(GraphType::Line)
                .style(Style::new().fg(t.series_color(*k)))
                .data(pts)
        })
        .collect();
    let x_mid = ((x_lo + x_hi) / 2.0).round();
    let mut x_labels = vec![Span::raw(format!("{x_lo}"))];
    if x_mid > x_lo && x_mid < x_hi {
        x_labels.push(Span::raw(format!("{x_mid}")));
    }
    x_labels.push(Span::raw(format!("{x_hi}")));
    let chart = Chart::new(datasets)
        .x_axis(
            Axis::default()
                .title("epoch")
                .style(t.dim())
                .bounds([x_lo, x_hi])
                .labels(x_labels),
        )
        .y_axis(
            Axis::default()
                .title(format!("{} MSE", view.curve.label()))
                .style(t.dim())
                .bounds(y_bounds)
                .labels(ticks.into_iter().map(|e| Span::raw(pow10_label(e)))),
        )
        .legend_position(None);
    f.render_widget(chart, area);
}

fn footer_line(view: &Fig3View) -> Line<'static> {
    let t = &view.theme;
    let other = format!("{} curves", view.curve.toggled().label());
    // The toggle's hint names the curves it switches to.
    let items = keys::hints(Context::Fig3, false).into_iter().map(|h| {
        let text = match h.action {
            Action::ToggleCurve => other.clone(),
            _ => h.text.to_string(),
        };
        (h.keys, text)
    });
    let mut line = hints_in(t, items);
    let skipped: usize = (0..view.data.forms.len())
        .map(|k| {
            view.data.forms[k]
                .epochs
                .saturating_sub(view.points(k).len())
        })
        .sum();
    if skipped > 0 {
        line.push_span(Span::styled(
            format!("{skipped} epochs not plotted (MSE not finite and > 0)"),
            t.warn(),
        ));
    }
    line
}
