//! The Scan view: the leg's porkchop grid as a heat map of characters (two per cell: the
//! value's bin digit on its colour, `··` not converged, `xx` impact, `--` no transfer,
//! blank not solved yet), tof up the side in days, departure along the bottom in UTC dates,
//! a legend with the scale in km/s, and the cursor cell's numbers. Without colour the
//! digits and characters carry it all; the cursor is reversed.

use super::super::app::App;
use super::super::scan_view::{BINS, Mark, ScanView};
use super::fixed;
use crate::scenario::time::utc_text;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Borders, Paragraph};

/// Width of the tof labels on the left.
const LABEL_W: usize = 8;

/// A colour from blue (low) through green and yellow to red (high), for bin `b`.
fn bin_rgb(b: usize) -> (u8, u8, u8) {
    let x = b as f64 / (BINS - 1).max(1) as f64;
    let stops = [
        (0.0, (40.0, 60.0, 200.0)),
        (0.33, (40.0, 170.0, 90.0)),
        (0.66, (230.0, 210.0, 50.0)),
        (1.0, (210.0, 50.0, 40.0)),
    ];
    let k = stops.iter().rposition(|s| s.0 <= x).unwrap_or(0).min(2);
    let (x0, c0) = stops[k];
    let (x1, c1) = stops[k + 1];
    let u = ((x - x0) / (x1 - x0)).clamp(0.0, 1.0);
    let mix = |a: f64, b: f64| (a + (b - a) * u).round() as u8;
    (mix(c0.0, c1.0), mix(c0.1, c1.1), mix(c0.2, c1.2))
}

fn bin_ansi(b: usize) -> Color {
    [
        Color::Blue,
        Color::Blue,
        Color::Cyan,
        Color::Green,
        Color::Green,
        Color::LightGreen,
        Color::Yellow,
        Color::LightYellow,
        Color::LightRed,
        Color::Red,
    ][b.min(9)]
}

fn mark_style(app: &App, m: Mark) -> Style {
    let t = &app.theme;
    match m {
        Mark::Value(b) => {
            let bg = t.color(bin_rgb(b), bin_ansi(b));
            if bg == Color::Reset {
                Style::new()
            } else {
                Style::new().bg(bg).fg(Color::Black)
            }
        }
        Mark::Impact => t.bad(),
        Mark::NotConverged | Mark::NoTransfer | Mark::Pending => t.dim(),
    }
}

/// `MM-DDThh:mm` of a UTC date.
fn short_date(tdb_s: f64) -> String {
    let s = utc_text(tdb_s);
    s.get(5..16).unwrap_or(&s).to_string()
}

/// Draws the Scan view into `area`.
pub fn draw(f: &mut Frame, app: &App, v: &ScanView, area: Rect) {
    let t = &app.theme;
    let title = format!(" Scan: {} ({}) ", v.leg_name, v.quantity.label());
    let block = Block::default()
        .borders(Borders::ALL)
        .border_style(t.border(true))
        .title(Span::styled(title, t.title()));
    let inner = block.inner(area);
    f.render_widget(block, area);
    let (nd, nt) = (v.grid.depart_tdb_s.len(), v.grid.tof_s.len());
    let mut lines: Vec<Line> = Vec::new();
    let state = if let Some(e) = &v.error {
        format!("cannot scan: {e}")
    } else if v.job.is_some() {
        "running".into()
    } else if v.cancelled {
        "stopped (kept)".into()
    } else {
        "done".into()
    };
    let variants: Vec<String> = v
        .grid
        .variants
        .iter()
        .map(|(n, b)| format!("{n}{}", &b.to_string()[..1].to_uppercase()))
        .collect();
    lines.push(Line::from(Span::raw(format!(
        "{} of {} cells, {}; N/branch {}",
        v.solved(),
        nd * nt,
        state,
        variants.join(",")
    ))));
    // Rows: the status line above, the date axis, the legend and two lines of the cell below.
    let avail = (inner.height as usize).saturating_sub(5).max(1);
    let shown = nt.min(avail);
    // Rows from the top are tofs from the largest; scroll so the cursor's row shows.
    let top_row = nt - 1 - v.cursor.1; // row of the cursor counted from the top
    let first = top_row.saturating_sub(shown - 1).min(nt - shown);
    let max_cols = (inner.width as usize).saturating_sub(LABEL_W + 1) / 2;
    let cols = nd.min(max_cols.max(1));
    let first_col = v.cursor.0.saturating_sub(cols - 1).min(nd - cols);
    for r in first..first + shown {
        let j = nt - 1 - r;
        let mut spans = vec![Span::styled(
            format!(
                "{:>w$}d ",
                fixed(v.grid.tof_s[j] / 86400.0, 2),
                w = LABEL_W - 2
            ),
            t.dim(),
        )];
        for i in first_col..first_col + cols {
            let m = v.mark(i, j);
            let mut style = mark_style(app, m);
            if (i, j) == v.cursor {
                style = style.add_modifier(Modifier::REVERSED | Modifier::BOLD);
            }
            spans.push(Span::styled(m.glyph(), style));
        }
        lines.push(Line::from(spans));
    }
    // The date axis: first, middle and last departure shown.
    let width = LABEL_W + 2 * cols;
    let mut axis = vec![' '; width + 12];
    let mut put = |col: usize, text: &str| {
        for (k, c) in text.chars().enumerate() {
            if let Some(slot) = axis.get_mut(col + k) {
                *slot = c;
            }
        }
    };
    let last = first_col + cols - 1;
    put(LABEL_W, &short_date(v.grid.depart_tdb_s[first_col]));
    if cols >= 18 {
        let mid = first_col + cols / 2;
        put(
            LABEL_W + 2 * (mid - first_col),
            &short_date(v.grid.depart_tdb_s[mid]),
        );
    }
    if cols >= 8 {
        let text = short_date(v.grid.depart_tdb_s[last]);
        put((LABEL_W + 2 * cols).saturating_sub(text.len()), &text);
    }
    let axis: String = axis.into_iter().collect();
    lines.push(Line::from(Span::styled(
        format!("{} UTC departure", axis.trim_end()),
        t.dim(),
    )));
    // The legend.
    let mut legend: Vec<Span> = vec![Span::raw("scale ")];
    match v.range() {
        Some((lo, hi)) => {
            legend.push(Span::raw(format!("{} ", fixed(lo, 3))));
            for b in 0..BINS {
                let m = Mark::Value(b);
                legend.push(Span::styled(format!("{b}"), mark_style(app, m)));
            }
            legend.push(Span::raw(format!(" {} km/s", fixed(hi, 3))));
        }
        None => legend.push(Span::raw("no value yet")),
    }
    legend.push(Span::styled("  ·· no conv. xx impact -- none", t.dim()));
    lines.push(Line::from(legend));
    lines.extend(cell_lines(v));
    f.render_widget(Paragraph::new(lines), inner);
}

fn km_s(x: Option<f64>) -> String {
    x.map_or_else(|| "-".into(), |v| fixed(v, 3))
}

/// The cursor cell's numbers, two lines.
fn cell_lines(v: &ScanView) -> Vec<Line<'static>> {
    let (i, j) = v.cursor;
    let depart = v.grid.depart_tdb_s[i];
    let tof_d = v.grid.tof_s[j] / 86400.0;
    let head = format!(
        "{}  tof {} d",
        utc_text(depart)
            .get(..16)
            .unwrap_or_default()
            .replace('T', " "),
        fixed(tof_d, 3)
    );
    let Some(c) = v.cursor_cell() else {
        return vec![
            Line::from(format!("{head}  not solved yet")),
            Line::from(""),
        ];
    };
    match c.best_variant() {
        Some(b) => {
            let j2 = b.j2.clone().unwrap_or_default();
            vec![
                Line::from(format!("{head}  N{} {}  converged", b.revs, b.branch)),
                Line::from(format!(
                    "Δv {} (dep {}, arr {})  v∞ dep {} arr {} km/s",
                    km_s(j2.dv_total_km_s),
                    km_s(j2.dv_departure_km_s),
                    km_s(j2.dv_arrival_km_s),
                    km_s(j2.v_inf_departure_km_s),
                    km_s(j2.v_inf_arrival_km_s),
                )),
            ]
        }
        None => {
            let status = c.failure().map_or("error", |s| s.key());
            let why = c
                .variants
                .iter()
                .find_map(|x| x.message.clone())
                .unwrap_or_default();
            vec![
                Line::from(format!("{head}  {}", status.replace('_', " "))),
                Line::from(super::truncate(&why, 76)),
            ]
        }
    }
}
