//! The scan's heat map as SVG (plotters, SVG backend only): one rectangle per cell coloured by
//! the quantity (viridis), contour lines of it (marching squares over the cell centres), a
//! colour bar with its units; the date axis in UTC calendar dates, tof in days. A cell
//! without a value is drawn as what it is: grey with diagonal hatching for an impact, plain
//! grey for not converged / wrong family, light grey with a cross for no transfer or error,
//! white for a cell not solved (an interrupted scan).

use crate::scan::{Cell, CellStatus, Quantity, ScanGrid};
use crate::scenario::time::utc_text;
use plotters::prelude::*;

const DAY_S: f64 = 86_400.0;
const IMPACT_GREY: RGBColor = RGBColor(150, 150, 150);
const FAILED_GREY: RGBColor = RGBColor(190, 190, 190);
const NO_TRANSFER_GREY: RGBColor = RGBColor(228, 228, 228);
/// Contour levels drawn between the smallest and largest value.
const CONTOURS: usize = 8;

/// The heat map of `quantity` over `cells` (in grid order or not), as SVG text.
/// Values above `max` (default: the 90th percentile of the cells' values, so that the few
/// ridges where a transfer nearly fails do not flatten the valleys) take the top colour.
pub fn heat_map(
    title: &str,
    grid: &ScanGrid,
    cells: &[Cell],
    quantity: Quantity,
    max: Option<f64>,
) -> anyhow::Result<String> {
    let (nd, nt) = (grid.depart_tdb_s.len(), grid.tof_s.len());
    let mut value = vec![vec![None; nt]; nd];
    let mut status: Vec<Vec<Option<Option<CellStatus>>>> = vec![vec![None; nt]; nd];
    for c in cells {
        value[c.depart_index][c.tof_index] = quantity.of(c);
        status[c.depart_index][c.tof_index] = Some(c.failure());
    }
    let mut finite: Vec<f64> = value.iter().flatten().flatten().copied().collect();
    finite.sort_by(f64::total_cmp);
    let lo = finite.first().copied().unwrap_or(0.0);
    let p90 = finite.get(finite.len() * 9 / 10).copied().unwrap_or(lo);
    let hi = max.unwrap_or(p90);
    // A flat or empty map still needs a colour range.
    let (lo, hi) = if hi > lo {
        (lo, hi)
    } else {
        (lo - 0.5, lo + 0.5)
    };
    // Cell edges: halfway between centres, half a step beyond the ends.
    let edges = |c: &[f64]| -> Vec<f64> {
        let step = if c.len() > 1 { c[1] - c[0] } else { 1.0 };
        let mut e = vec![c[0] - step / 2.0];
        e.extend(c.windows(2).map(|w| (w[0] + w[1]) / 2.0));
        e.push(c[c.len() - 1] + step / 2.0);
        e
    };
    let tof_d: Vec<f64> = grid.tof_s.iter().map(|t| t / DAY_S).collect();
    // Departure axis in days past the first departure (labels print the dates).
    let t0 = grid.depart_tdb_s[0];
    let dep_d: Vec<f64> = grid.depart_tdb_s.iter().map(|t| (t - t0) / DAY_S).collect();
    let (xe, ye) = (edges(&dep_d), edges(&tof_d));

    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1000, 680)).into_drawing_area();
        root.fill(&WHITE)?;
        let (top, strip) = root.split_vertically(640);
        let (main, bar) = top.split_horizontally(860);
        let mut chart = ChartBuilder::on(&main)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(70)
            .y_label_area_size(60)
            .build_cartesian_2d(xe[0]..xe[nd], ye[0]..ye[nt])?;
        let date = |d: &f64| utc_text(t0 + d * DAY_S)[..16].replace('T', " ");
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(6)
            .y_labels(8)
            .x_label_formatter(&date)
            .x_desc("departure date (UTC)")
            .y_desc("time of flight, days")
            .draw()?;
        for i in 0..nd {
            for j in 0..nt {
                let rect = [(xe[i], ye[j]), (xe[i + 1], ye[j + 1])];
                match (value[i][j], status[i][j]) {
                    (Some(v), _) => {
                        let c = ViridisRGB.get_color_normalized(v.min(hi), lo, hi);
                        chart.draw_series([Rectangle::new(rect, c.filled())])?;
                    }
                    (None, None) => {}
                    (None, Some(s)) => draw_failed(&mut chart, rect, s)?,
                }
            }
        }
        for k in 1..=CONTOURS {
            let level = lo + (hi - lo) * k as f64 / (CONTOURS + 1) as f64;
            for seg in contour(&dep_d, &tof_d, &value, level) {
                chart.draw_series(LineSeries::new(seg, BLACK.stroke_width(1)))?;
            }
        }
        // The legend of the cells without a value.
        let legend: [(&str, RGBColor); 3] = [
            ("impact (hatched)", IMPACT_GREY),
            ("not converged / wrong family", FAILED_GREY),
            ("no transfer / error (crossed)", NO_TRANSFER_GREY),
        ];
        for (k, (text, colour)) in legend.iter().enumerate() {
            let x = 80 + 260 * k as i32;
            strip.draw(&Rectangle::new([(x, 10), (x + 12, 22)], colour.filled()))?;
            strip.draw(&Text::new(*text, (x + 18, 10), ("sans-serif", 12)))?;
        }
        if finite.last().is_some_and(|&top| top > hi) {
            let note = format!("cells above {hi:.4} drawn in the top colour");
            strip.draw(&Text::new(note, (80, 28), ("sans-serif", 12)))?;
        }
        colour_bar(&bar, quantity, lo, hi, finite.is_empty())?;
        root.present()?;
    }
    Ok(svg)
}

type Chart<'a, 'b> = ChartContext<
    'a,
    SVGBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// A cell without a value: its grey, and a hatch (impact) or a cross (no transfer / error).
fn draw_failed(
    chart: &mut Chart,
    rect: [(f64, f64); 2],
    s: Option<CellStatus>,
) -> anyhow::Result<()> {
    let [(x0, y0), (x1, y1)] = rect;
    let (fill, mark) = match s {
        Some(CellStatus::Impact) => (IMPACT_GREY, 1),
        Some(CellStatus::NoTransfer | CellStatus::Error) => (NO_TRANSFER_GREY, 2),
        _ => (FAILED_GREY, 0),
    };
    chart.draw_series([Rectangle::new(rect, fill.filled())])?;
    let line = |a: (f64, f64), b: (f64, f64)| PathElement::new(vec![a, b], BLACK.mix(0.5));
    match mark {
        1 => {
            let (dx, dy) = ((x1 - x0) / 3.0, (y1 - y0) / 3.0);
            let hatch = [
                line((x0, y0 + dy), (x0 + 2.0 * dx, y1)),
                line((x0, y0), (x1, y1)),
                line((x0 + dx, y0), (x1, y0 + 2.0 * dy)),
            ];
            chart.draw_series(hatch)?;
        }
        2 => {
            chart.draw_series([line((x0, y0), (x1, y1)), line((x0, y1), (x1, y0))])?;
        }
        _ => {}
    }
    Ok(())
}

/// The vertical colour bar of the quantity, labelled with its units.
fn colour_bar(
    area: &DrawingArea<SVGBackend, plotters::coord::Shift>,
    q: Quantity,
    lo: f64,
    hi: f64,
    empty: bool,
) -> anyhow::Result<()> {
    let mut chart = ChartBuilder::on(area)
        .margin_top(40)
        .margin_bottom(80)
        .margin_right(10)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..1.0, lo..hi)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(8)
        .y_desc(q.label())
        .draw()?;
    if !empty {
        let n = 100;
        chart.draw_series((0..n).map(|k| {
            let a = lo + (hi - lo) * k as f64 / n as f64;
            let b = lo + (hi - lo) * (k + 1) as f64 / n as f64;
            Rectangle::new(
                [(0.0, a), (1.0, b)],
                ViridisRGB
                    .get_color_normalized((a + b) / 2.0, lo, hi)
                    .filled(),
            )
        }))?;
    }
    Ok(())
}

/// Contour segments of `level` over the grid of cell-centre values (marching squares; a
/// square with a missing corner has no contour, so the lines stop at failed cells).
fn contour(x: &[f64], y: &[f64], v: &[Vec<Option<f64>>], level: f64) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    for i in 0..x.len().saturating_sub(1) {
        for j in 0..y.len().saturating_sub(1) {
            let corners = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            let vals: Option<Vec<f64>> = corners.iter().map(|&(a, b)| v[a][b]).collect();
            let Some(vals) = vals else { continue };
            // The crossing point on each edge whose ends are on opposite sides of the level.
            let mut pts = Vec::new();
            for e in 0..4 {
                let (p, q) = (corners[e], corners[(e + 1) % 4]);
                let (a, b) = (vals[e], vals[(e + 1) % 4]);
                if (a < level) != (b < level) {
                    let t = (level - a) / (b - a);
                    pts.push((
                        x[p.0] + t * (x[q.0] - x[p.0]),
                        y[p.1] + t * (y[q.1] - y[p.1]),
                    ));
                }
            }
            // Two crossings: one segment; four (a saddle): two, pairing neighbouring edges.
            for pair in pts.chunks(2) {
                if pair.len() == 2 {
                    out.push(vec![pair[0], pair[1]]);
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_contour_crosses_between_the_values_it_separates() {
        let v = vec![vec![Some(0.0), Some(0.0)], vec![Some(2.0), Some(2.0)]];
        let segs = contour(&[0.0, 1.0], &[0.0, 1.0], &v, 1.0);
        assert_eq!(segs.len(), 1);
        for p in &segs[0] {
            assert!((p.0 - 0.5).abs() < 1e-12, "{p:?}");
        }
        let gap = vec![vec![Some(0.0), None], vec![Some(2.0), Some(2.0)]];
        assert!(contour(&[0.0, 1.0], &[0.0, 1.0], &gap, 1.0).is_empty());
    }
}
