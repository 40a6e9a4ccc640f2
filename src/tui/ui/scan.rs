//! The Scan view: the leg's porkchop grid as a heat map, tof up the side in days, departure
//! along the bottom in UTC dates, a legend with the scale and the quantity's unit, and the
//! cursor cell's numbers (J2, Keplerian and their difference).
//!
//! In colour each terminal cell holds two grid rows as a half block (`▀`, foreground the
//! upper cell, background the lower), so a row of text shows two tofs; a pair of cells with no
//! value between them shows its character instead (`x` impact, `·` not converged, `-` no
//! transfer, `~` no value of this quantity). Without colour (`NO_COLOR`) colour cannot carry
//! the values, so the map is one grid row per text row in characters: the value's bin digit
//! 0-9 and the same marks, two per cell; the cursor is reversed.

use super::super::app::App;
use super::super::scan_view::{BINS, Layer, Mark, ScanView};
use super::super::theme::Palette;
use super::fixed;
use crate::scenario::time::utc_text;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Borders, Paragraph};

/// Width of the tof labels on the left.
const LABEL_W: usize = 8;

/// Rows of text around the map: the status line above; the date axis, the legend and three
/// lines of the cursor cell below.
const FIXED_ROWS: usize = 6;

/// A colour from blue (low) through green and yellow to red (high), at `x` in 0-1.
fn ramp_rgb(x: f64) -> (u8, u8, u8) {
    let x = x.clamp(0.0, 1.0);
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

/// The colour of a mark in a half block (`Reset`, the terminal's own, when not solved yet).
/// Truecolor shades values continuously; 16 colours by bin.
fn mark_color(app: &App, m: Mark) -> Color {
    let t = &app.theme;
    match m {
        Mark::Pending => Color::Reset,
        Mark::Value(b, x) => t.color(ramp_rgb(x), bin_ansi(b)),
        Mark::Undefined => t.color((120, 120, 130), Color::Gray),
        // Magenta, not red: red is the top of the value ramp.
        Mark::Impact => t.color((210, 70, 210), Color::Magenta),
        Mark::NotConverged => t.color((80, 80, 90), Color::DarkGray),
        Mark::NoTransfer => t.color((30, 30, 36), Color::Black),
    }
}

/// The style of a mark drawn as its character (the legend, a pair with no value, `NO_COLOR`).
fn glyph_style(app: &App, m: Mark) -> Style {
    let t = &app.theme;
    match m {
        Mark::Value(..) if app.theme.palette == Palette::Mono => Style::new(),
        Mark::Value(..) => Style::new().fg(mark_color(app, m)),
        Mark::Impact if app.theme.palette == Palette::Mono => Style::new(),
        Mark::Impact => Style::new().fg(mark_color(app, m)),
        Mark::Pending | Mark::Undefined | Mark::NotConverged | Mark::NoTransfer => t.dim(),
    }
}

/// Which of two marks with no value a text cell shows as its character.
fn priority(m: Mark) -> u8 {
    match m {
        Mark::Impact => 4,
        Mark::NotConverged => 3,
        Mark::NoTransfer => 2,
        Mark::Undefined => 1,
        Mark::Pending | Mark::Value(..) => 0,
    }
}

/// A half-block text cell: `upper` over `lower` (None below the last tof); `cursor` marks the
/// cursor's cell in it.
fn half_cell(app: &App, upper: Mark, lower: Option<Mark>, cursor: Option<Mark>) -> Span<'static> {
    let lower_m = lower.unwrap_or(Mark::Pending);
    if let Some(c) = cursor {
        // The cursor's own colour behind a bold +, in black or white, whichever shows.
        let bg = mark_color(app, c);
        let fg = match c {
            Mark::Value(_, x) if (0.25..0.8).contains(&x) => Color::Black,
            _ => Color::White,
        };
        return Span::styled("+", Style::new().fg(fg).bg(bg).add_modifier(Modifier::BOLD));
    }
    let is_value = |m: Mark| matches!(m, Mark::Value(..));
    if !is_value(upper) && !is_value(lower_m) {
        let m = if priority(lower_m) > priority(upper) {
            lower_m
        } else {
            upper
        };
        return Span::styled(m.glyph().to_string(), glyph_style(app, m));
    }
    if upper == Mark::Pending {
        return Span::styled("▄", Style::new().fg(mark_color(app, lower_m)));
    }
    Span::styled(
        "▀",
        Style::new()
            .fg(mark_color(app, upper))
            .bg(mark_color(app, lower_m)),
    )
}

/// `YYYY-MM-DD hh:mm` of a UTC date, or `MM-DD hh:mm` without the year.
fn date_label(tdb_s: f64, year: bool) -> String {
    let s = utc_text(tdb_s).replace('T', " ");
    let from = if year { 0 } else { 5 };
    s.get(from..16).unwrap_or(&s).to_string()
}

/// Draws the Scan view into `area`.
pub fn draw(f: &mut Frame, app: &App, v: &ScanView, area: Rect) {
    let t = &app.theme;
    let title = format!(
        " Scan: {} — {}, {} ",
        v.leg_name,
        v.quantity_label(),
        v.layer.name()
    );
    let block = Block::default()
        .borders(Borders::ALL)
        .border_style(t.border(true))
        .title(Span::styled(title, t.title()));
    let inner = block.inner(area);
    f.render_widget(block, area);
    let mono = t.palette == Palette::Mono;
    let (nd, nt) = (v.grid.depart_tdb_s.len(), v.grid.tof_s.len());
    if nd == 0 || nt == 0 {
        f.render_widget(Paragraph::new("the grid has no cells"), inner);
        return;
    }
    let range = v.range();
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
        "{} of {} cells, {}; N/branch {}; layer {}",
        v.solved(),
        nd * nt,
        state,
        variants.join(","),
        v.layer.name()
    ))));

    // Grid rows per text row, and text columns per departure (two when they fit).
    let per = if mono { 1 } else { 2 };
    let width = inner.width as usize;
    let cw = if mono || LABEL_W + 2 * nd <= width {
        2
    } else {
        1
    };
    let avail = (inner.height as usize).saturating_sub(FIXED_ROWS).max(1);
    let needed = nt.div_ceil(per);
    let shown = needed.min(avail);
    // Text rows from the top hold tofs from the largest; scroll so the cursor's row shows.
    let cursor_row = (nt - 1 - v.cursor.1) / per;
    let first = cursor_row.saturating_sub(shown - 1).min(needed - shown);
    let cols = nd.min((width.saturating_sub(LABEL_W) / cw).max(1));
    let first_col = v.cursor.0.saturating_sub(cols - 1).min(nd - cols);
    for r in first..first + shown {
        let j_up = nt - 1 - r * per;
        let j_lo = (per == 2 && j_up > 0).then(|| j_up - 1);
        // Every other row is labelled (with its upper tof), and the last; ▸ marks the cursor's.
        let label = if (r - first) % 2 == 0 || r + 1 == first + shown {
            format!("{}d", fixed(v.grid.tof_s[j_up] / 86400.0, 2))
        } else {
            String::new()
        };
        let marker = if r == cursor_row { "▸" } else { " " };
        let mut spans = vec![Span::styled(
            format!("{label:>w$}{marker}", w = LABEL_W - 1),
            t.dim(),
        )];
        for i in first_col..first_col + cols {
            let up = v.mark(i, j_up, range);
            if mono {
                let mut style = glyph_style(app, up);
                if (i, j_up) == v.cursor {
                    style = style.add_modifier(Modifier::REVERSED | Modifier::BOLD);
                }
                let g = up.glyph().to_string().repeat(cw);
                spans.push(Span::styled(g, style));
                continue;
            }
            let lo = j_lo.map(|j| v.mark(i, j, range));
            let cursor = if i == v.cursor.0 && v.cursor.1 == j_up {
                Some(up)
            } else if i == v.cursor.0 && j_lo == Some(v.cursor.1) {
                lo
            } else {
                None
            };
            let cell = half_cell(app, up, lo, cursor);
            for _ in 0..cw {
                spans.push(cell.clone());
            }
        }
        lines.push(Line::from(spans));
    }

    // The date axis: the first departure shown with its year, the middle and the last.
    let mut axis = vec![' '; LABEL_W + cw * cols + 16];
    let mut put = |col: usize, text: &str| {
        for (k, c) in text.chars().enumerate() {
            if let Some(slot) = axis.get_mut(col + k) {
                *slot = c;
            }
        }
    };
    put(0, "dep UTC");
    let last = first_col + cols - 1;
    let first_text = date_label(v.grid.depart_tdb_s[first_col], true);
    put(LABEL_W, &first_text);
    let short = date_label(v.grid.depart_tdb_s[last], false);
    let end = LABEL_W + cw * cols;
    if cw * cols >= first_text.len() + short.len() + 2 {
        put(end.saturating_sub(short.len()), &short);
    }
    if cw * cols >= first_text.len() + 2 * short.len() + 6 {
        let mid = first_col + cols / 2;
        let text = date_label(v.grid.depart_tdb_s[mid], false);
        put(
            (LABEL_W + cw * (mid - first_col)).saturating_sub(text.len() / 2),
            &text,
        );
    }
    let axis: String = axis.into_iter().collect();
    lines.push(Line::from(Span::styled(
        axis.trim_end().to_string(),
        t.dim(),
    )));

    // The legend: the quantity and its unit, the scale from low to high, the other marks.
    let mut legend: Vec<Span> = vec![Span::raw(format!("{}  ", v.quantity_label()))];
    match range {
        Some((lo, hi)) => {
            legend.push(Span::raw(format!("{} ", fixed(lo, 3))));
            for b in 0..BINS {
                let x = (b as f64 + 0.5) / BINS as f64;
                let m = Mark::Value(b, x);
                let symbol = if mono {
                    m.glyph().to_string()
                } else {
                    "█".into()
                };
                legend.push(Span::styled(symbol, glyph_style(app, m)));
            }
            legend.push(Span::raw(format!(" {}", fixed(hi, 3))));
        }
        None => legend.push(Span::raw("no value yet")),
    }
    let n = if mono { 2 } else { 1 };
    for (m, what) in [
        (Mark::Impact, "impact"),
        (Mark::NotConverged, "no conv."),
        (Mark::NoTransfer, "none"),
    ] {
        legend.push(Span::raw("  "));
        legend.push(Span::styled(
            m.glyph().to_string().repeat(n),
            glyph_style(app, m),
        ));
        legend.push(Span::styled(format!(" {what}"), t.dim()));
    }
    lines.push(Line::from(legend));
    lines.extend(cell_lines(v, width));
    f.render_widget(Paragraph::new(lines), inner);
}

fn num(x: Option<f64>) -> String {
    x.map_or_else(|| "-".into(), |v| fixed(v, 3))
}

/// The cursor cell's numbers, three lines: where it is and its variant; the shown quantity in
/// J2, Keplerian and J2 − Keplerian; its Δv and v∞.
fn cell_lines(v: &ScanView, width: usize) -> Vec<Line<'static>> {
    let (i, j) = v.cursor;
    let head = format!(
        "{} UTC  tof {} d",
        date_label(v.grid.depart_tdb_s[i], true),
        fixed(v.grid.tof_s[j] / 86400.0, 3)
    );
    let Some(c) = v.cursor_cell() else {
        return vec![
            Line::from(format!("{head}  not solved yet")),
            Line::from(""),
            Line::from(""),
        ];
    };
    match c.best_variant() {
        Some(b) => {
            let j2 = b.j2.clone().unwrap_or_default();
            let name = v.quantity_label().trim_end_matches(", km/s");
            let sign = |x: Option<f64>| match x {
                Some(d) if d > 0.0 => format!("+{}", fixed(d, 3)),
                other => num(other),
            };
            vec![
                Line::from(format!("{head}  N{} {}  converged", b.revs, b.branch)),
                Line::from(super::truncate(
                    &format!(
                        "{name}: J2 {}  Kep. {}  J2−Kep. {} km/s",
                        num(v.value_in(Layer::J2, c)),
                        num(v.value_in(Layer::Kepler, c)),
                        sign(v.value_in(Layer::Diff, c)),
                    ),
                    width,
                )),
                Line::from(format!(
                    "Δv {} (dep {}, arr {})  v∞ dep {} arr {} km/s",
                    num(j2.dv_total_km_s),
                    num(j2.dv_departure_km_s),
                    num(j2.dv_arrival_km_s),
                    num(j2.v_inf_departure_km_s),
                    num(j2.v_inf_arrival_km_s),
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
                Line::from(super::truncate(&why, width)),
                Line::from(""),
            ]
        }
    }
}
