//! The Plots pane, one plot at a time (←/→ or p switch, ↑/↓ change the variant):
//! - residual: the terminal miss after each iteration, per method, on a log scale, with the
//!   tolerance;
//! - trajectory: the xy and xz projections of the arcs the worker sampled (Keplerian guess,
//!   network guess and converged J2 solution, each propagated under J2), the body's disk and
//!   the endpoints, at equal scale on both axes;
//! - benchmark: mean iterations and mean time against revolution count per method, from the
//!   small benchmark `b` runs.

use super::{pane_block, sig};
use crate::solve::Method;
use crate::tui::app::{App, BENCH_CASES_PER_REV, Pane, PlotKind};
use crate::tui::worker::TrajectorySet;
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Style};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::canvas::{Canvas, Circle, Points};
use ratatui::widgets::{Axis, Block, Borders, Chart, Dataset, GraphType, Paragraph, Wrap};

pub fn draw(f: &mut Frame, app: &App, area: Rect) {
    let t = &app.theme;
    let mut title = vec![Span::styled(" Plots ", t.title())];
    for p in PlotKind::ALL {
        let label = format!("{} ", p.title());
        title.push(if p == app.plot {
            Span::styled(label, t.selected_unfocused().patch(t.key()))
        } else {
            Span::styled(label, t.dim())
        });
    }
    let block = pane_block(app, Pane::Plots, Line::from(title));
    let inner = block.inner(area);
    f.render_widget(block, area);
    match app.plot {
        PlotKind::Residual => residual(f, app, inner),
        PlotKind::Trajectory => trajectory(f, app, inner),
        PlotKind::Bench => bench(f, app, inner),
    }
}

fn message(f: &mut Frame, app: &App, area: Rect, text: &str) {
    f.render_widget(
        Paragraph::new(Line::styled(text.to_string(), app.theme.dim())).wrap(Wrap { trim: true }),
        area,
    );
}

fn variant(app: &App) -> usize {
    app.variant_sel.min(app.variant_count().saturating_sub(1))
}

/// Decade bounds of a log10 axis and the exponents to label, evenly spaced
/// (the chart spreads its labels evenly) and at most `max_labels` of them.
pub fn decade_ticks(lo: f64, hi: f64, max_labels: usize) -> ([f64; 2], Vec<f64>) {
    let y_lo = lo.floor();
    let y_hi = hi.ceil().max(y_lo + 1.0);
    let steps = (y_hi - y_lo) as usize;
    let every = steps.div_ceil(max_labels.max(2) - 1).max(1);
    let n = steps.div_ceil(every);
    let y_hi = y_lo + (n * every) as f64;
    let ticks = (0..=n).map(|i| y_lo + (i * every) as f64).collect();
    ([y_lo, y_hi], ticks)
}

/// `1e-3` for the decade exponent -3 (log-scale axis ticks).
pub(crate) fn pow10_label(e: f64) -> String {
    format!("1e{}", e as i32)
}

fn residual(f: &mut Frame, app: &App, area: Rect) {
    let t = &app.theme;
    let Some(res) = app.selected_results() else {
        message(f, app, area, "no results for this leg yet: r solves it");
        return;
    };
    let v = variant(app);
    let tol = app.solve_opts.tol_km;
    let mut series: Vec<(Method, Vec<(f64, f64)>)> = Vec::new();
    for r in &res.by_method {
        let Some(Ok(s)) = r.variants.get(v).map(|x| x.solution.as_ref()) else {
            continue;
        };
        let pts: Vec<(f64, f64)> = s
            .residual_history
            .iter()
            .enumerate()
            .filter(|(_, m)| m.is_finite() && **m > 0.0)
            .map(|(k, m)| (k as f64, m.log10()))
            .collect();
        if !pts.is_empty() {
            series.push((r.method, pts));
        }
    }
    if series.is_empty() {
        message(f, app, area, "no residual history for this variant");
        return;
    }
    let x_max = series
        .iter()
        .flat_map(|(_, p)| p.iter().map(|q| q.0))
        .fold(1.0, f64::max);
    let ys = series.iter().flat_map(|(_, p)| p.iter().map(|q| q.1));
    let (mut y_min, mut y_max) = ys.fold((tol.log10(), tol.log10()), |(lo, hi), y| {
        (lo.min(y), hi.max(y))
    });
    let ([y_lo, y_hi], ticks) = decade_ticks(y_min, y_max, 5);
    (y_min, y_max) = (y_lo, y_hi);
    let (tol_marker, tol_symbol) = t.tolerance_marker();
    // Without colour the tolerance is spaced points of its own glyph, not a line.
    let tol_line: Vec<(f64, f64)> = if t.is_mono() {
        (0..=24)
            .map(|k| (x_max * k as f64 / 24.0, tol.log10()))
            .collect()
    } else {
        vec![(0.0, tol.log10()), (x_max, tol.log10())]
    };
    let mut datasets: Vec<Dataset> = series
        .iter()
        .map(|(m, pts)| {
            Dataset::default()
                .marker(t.method_marker(*m))
                .graph_type(GraphType::Line)
                .style(Style::new().fg(t.method_color(*m)))
                .data(pts)
        })
        .collect();
    datasets.push(
        Dataset::default()
            .marker(tol_marker)
            .graph_type(if t.is_mono() {
                GraphType::Scatter
            } else {
                GraphType::Line
            })
            .style(t.dim())
            .data(&tol_line),
    );
    let y_labels: Vec<Span> = ticks.iter().map(|&e| Span::raw(pow10_label(e))).collect();
    let x_labels = vec![
        Span::raw("0"),
        Span::raw(format!("{}", (x_max / 2.0).round())),
        Span::raw(format!("{x_max}")),
    ];
    let chart = Chart::new(datasets)
        .x_axis(
            Axis::default()
                .title("iteration")
                .style(t.dim())
                .bounds([0.0, x_max])
                .labels(x_labels),
        )
        .y_axis(
            Axis::default()
                .title("miss km")
                .style(t.dim())
                .bounds([y_min, y_max])
                .labels(y_labels),
        )
        .legend_position(None);
    let [chart_a, legend_a] =
        Layout::vertical([Constraint::Min(3), Constraint::Length(1)]).areas(area);
    f.render_widget(chart, chart_a);
    let mut legend = legend_line(app, &series.iter().map(|(m, _)| *m).collect::<Vec<_>>());
    legend.push(Span::styled(
        format!("{tol_symbol} tolerance {} km", sig(tol, 2)),
        t.dim(),
    ));
    f.render_widget(Paragraph::new(Line::from(legend)), legend_a);
}

/// `━ fast  ━ dnn ...` in the methods' colours.
fn legend_line(app: &App, methods: &[Method]) -> Vec<Span<'static>> {
    let t = &app.theme;
    let mut spans = Vec::new();
    for &m in methods {
        spans.push(Span::styled(
            format!("{} ", t.method_symbol(m)),
            Style::new().fg(t.method_color(m)),
        ));
        spans.push(Span::styled(format!("{m}  "), t.method(m)));
    }
    spans
}

/// Bounds that give equal data units per braille dot on both axes (a cell is 2x4 dots and
/// about twice as tall as wide), centred on the body.
fn square_bounds(area: Rect, half_extent: f64) -> ([f64; 2], [f64; 2]) {
    let dots_x = (area.width.max(1) as f64) * 2.0;
    let dots_y = (area.height.max(1) as f64) * 4.0;
    let (hx, hy) = if dots_x >= dots_y {
        (half_extent * dots_x / dots_y, half_extent)
    } else {
        (half_extent, half_extent * dots_y / dots_x)
    };
    ([-hx, hx], [-hy, hy])
}

fn disk(radius: f64, x_bounds: [f64; 2], area: Rect) -> Vec<(f64, f64)> {
    let step = (x_bounds[1] - x_bounds[0]) / (area.width.max(1) as f64 * 2.0);
    let n = (radius / step).ceil() as i64;
    let mut pts = Vec::new();
    for i in -n..=n {
        for j in -2 * n..=2 * n {
            let (x, y) = (i as f64 * step, j as f64 * step * 0.5);
            if x * x + y * y <= radius * radius {
                pts.push((x, y));
            }
        }
    }
    pts
}

fn trajectory(f: &mut Frame, app: &App, area: Rect) {
    let t = &app.theme;
    let v = variant(app);
    let Some(set) = app.selected_results().and_then(|r| r.trajectories.get(&v)) else {
        message(
            f,
            app,
            area,
            if app.selected_results().is_some() {
                "no trajectory for this variant (the solve could not start)"
            } else {
                "no trajectory yet: r solves this leg"
            },
        );
        return;
    };
    let [plots_a, legend_a] =
        Layout::vertical([Constraint::Min(4), Constraint::Length(1)]).areas(area);
    let [xy_a, xz_a] =
        Layout::horizontal([Constraint::Percentage(50), Constraint::Percentage(50)]).areas(plots_a);
    let extent = [Some(&set.kepler), set.guess.as_ref(), set.solution.as_ref()]
        .into_iter()
        .flatten()
        .flat_map(|pts| {
            pts.iter()
                .map(|p| p[0].abs().max(p[1].abs()).max(p[2].abs()))
        })
        .fold(set.body_radius_km, f64::max)
        * 1.08;
    projection(f, app, set, xy_a, 1, "xy", extent);
    projection(f, app, set, xz_a, 2, "xz", extent);
    let [kepler_s, guess_s, solution_s] = arc_symbols(t);
    let mut legend = vec![
        Span::styled("● ", Style::new().fg(t.endpoint_color())),
        Span::raw("r0  "),
        Span::styled("◆ ", Style::new().fg(t.endpoint_color())),
        Span::raw("rf  "),
        Span::styled(format!("{kepler_s} "), Style::new().fg(t.kepler_color())),
        Span::raw("Kepler guess  "),
    ];
    if set.guess.is_some() {
        legend.push(Span::styled(
            format!("{guess_s} "),
            Style::new().fg(t.guess_color()),
        ));
        legend.push(Span::raw("DNN guess  "));
    }
    if set.solution.is_some() {
        legend.push(Span::styled(
            format!("{solution_s} "),
            Style::new().fg(t.solution_color()),
        ));
        legend.push(Span::raw("J2 solution"));
    } else {
        legend.push(Span::styled("no converged solution", t.bad()));
    }
    f.render_widget(Paragraph::new(Line::from(legend)), legend_a);
}

/// The legend samples of the Kepler guess, DNN guess and J2 solution arcs: lines in colour;
/// without colour the guesses are drawn as spaced glyphs of their own.
fn arc_symbols(t: &crate::tui::theme::Theme) -> [&'static str; 3] {
    if t.is_mono() {
        ["·", "+", "⠶"]
    } else {
        ["━", "━", "━"]
    }
}

/// `-3.2 R` (and ` / -2.3e5 km` when `with_km`) for a tick at `km`.
fn tick_label(km: f64, radius_km: f64, with_km: bool) -> String {
    let r = super::no_negative_zero(sig(km / radius_km, 2));
    if with_km {
        format!("{r} R / {} km", super::no_negative_zero(sig(km, 2)))
    } else {
        format!("{r} R")
    }
}

fn projection(
    f: &mut Frame,
    app: &App,
    set: &TrajectorySet,
    area: Rect,
    axis2: usize,
    name: &str,
    extent: f64,
) {
    let t = &app.theme;
    let pick = |p: &[f64; 3]| (p[0], p[axis2]);
    let arcs: Vec<(Color, Vec<(f64, f64)>)> = [
        Some((t.kepler_color(), &set.kepler)),
        set.guess.as_ref().map(|g| (t.guess_color(), g)),
        set.solution.as_ref().map(|s| (t.solution_color(), s)),
    ]
    .into_iter()
    .flatten()
    .map(|(c, pts)| (c, pts.iter().map(pick).collect()))
    .collect();
    let [plot_a, ticks_a] =
        Layout::vertical([Constraint::Min(2), Constraint::Length(1)]).areas(area);
    // The vertical axis's ticks in a column of their own, left of the canvas, when there is room.
    let y_w: u16 = if plot_a.width >= 30 { 6 } else { 0 };
    let [y_ticks_a, canvas_a] =
        Layout::horizontal([Constraint::Length(y_w), Constraint::Min(1)]).areas(plot_a);
    let ticks_a = Rect {
        x: ticks_a.x + y_w,
        width: ticks_a.width.saturating_sub(y_w),
        ..ticks_a
    };
    let mut title = format!(
        "{name}: {} ±{} R",
        &name[1..],
        sig(extent / set.body_radius_km, 3)
    );
    let km = format!(" (R = {} km)", sig(set.body_radius_km, 4));
    if title.chars().count() + km.chars().count() < canvas_a.width as usize {
        title.push_str(&km);
    }
    let block = Block::default()
        .borders(Borders::NONE)
        .title(Line::styled(title, t.dim()));
    let inner = block.inner(canvas_a);
    let (xb, yb) = square_bounds(inner, extent);
    // The x axis under the plot: its ends and its middle, in body radii (and km with room).
    let with_km = ticks_a.width >= 44;
    let (lo, hi) = (
        tick_label(xb[0], set.body_radius_km, with_km),
        tick_label(xb[1], set.body_radius_km, with_km),
    );
    // One column short of the pane, so the two projections' ticks do not run together.
    let w = (ticks_a.width as usize).saturating_sub(1);
    let mid = format!("{} = 0", &name[..1]);
    let gap = w.saturating_sub(lo.chars().count() + hi.chars().count() + mid.chars().count());
    let ticks = format!(
        "{lo}{:l$}{mid}{:r$}{hi}",
        "",
        "",
        l = gap / 2,
        r = gap - gap / 2
    );
    f.render_widget(
        Paragraph::new(Line::styled(super::truncate(&ticks, w), t.dim())),
        ticks_a,
    );
    if y_w > 0 && inner.height >= 3 {
        // Top, middle and bottom of the vertical axis, in body radii, on the canvas's rows.
        let y_name = &name[1..];
        let top = tick_label(yb[1], set.body_radius_km, false);
        let bottom = tick_label(yb[0], set.body_radius_km, false);
        let mut lines = vec![Line::raw(""); (inner.y - plot_a.y) as usize];
        lines.push(Line::styled(
            super::truncate(&top, y_w as usize - 1),
            t.dim(),
        ));
        let mid_rows = inner.height as usize - 2;
        for k in 0..mid_rows {
            let text = if k == (mid_rows.saturating_sub(1)) / 2 {
                format!("{y_name}=0")
            } else {
                String::new()
            };
            lines.push(Line::styled(text, t.dim()));
        }
        lines.push(Line::styled(
            super::truncate(&bottom, y_w as usize - 1),
            t.dim(),
        ));
        f.render_widget(Paragraph::new(lines), y_ticks_a);
    }
    let body = disk(set.body_radius_km, xb, inner);
    let r0 = [set.r0.x, set.r0.y, set.r0.z];
    let rf = [set.rf.x, set.rf.y, set.rf.z];
    let (p0, pf) = (pick(&r0), pick(&rf));
    let body_color = t.body_color();
    let end_color = t.endpoint_color();
    let mono = t.is_mono();
    let [kepler_s, guess_s, _] = arc_symbols(t);
    let arc_glyphs: Vec<Option<&'static str>> = [
        Some(kepler_s),
        set.guess.as_ref().map(|_| guess_s),
        set.solution.as_ref().map(|_| ""),
    ]
    .into_iter()
    .flatten()
    .map(|g| (mono && !g.is_empty()).then_some(g))
    .collect();
    let canvas = Canvas::default()
        .block(block)
        .marker(Marker::Braille)
        .x_bounds(xb)
        .y_bounds(yb)
        .paint(move |ctx| {
            for (k, (c, pts)) in arcs.iter().enumerate() {
                // Without colour the guesses are spaced glyphs, the solution a line.
                let glyph = arc_glyphs.get(k).copied().flatten();
                match glyph {
                    Some(g) => {
                        for p in pts.iter().step_by((pts.len() / 40).max(1)) {
                            ctx.print(p.0, p.1, Span::styled(g, Style::new().fg(*c)));
                        }
                    }
                    None => ctx.draw(&Points::new(pts, *c)),
                }
                ctx.layer();
            }
            // The body on top: it hides the part of an arc behind it.
            ctx.draw(&Points::new(&body, body_color));
            ctx.draw(&Circle::new(0.0, 0.0, set.body_radius_km, body_color));
            ctx.layer();
            ctx.print(p0.0, p0.1, Span::styled("●", Style::new().fg(end_color)));
            ctx.print(pf.0, pf.1, Span::styled("◆", Style::new().fg(end_color)));
        });
    f.render_widget(canvas, canvas_a);
}

fn bench(f: &mut Frame, app: &App, area: Rect) {
    let t = &app.theme;
    let rows = &app.bench_rows;
    if rows.is_empty() {
        let body = app
            .body
            .as_ref()
            .map_or("the scenario's body", |b| b.name.as_str());
        let text = if app.running.as_ref().is_some_and(|r| r.bench) {
            "benchmark running…".to_string()
        } else {
            format!(
                "no benchmark yet: b runs {BENCH_CASES_PER_REV} random {body} legs per N = 0..10 \
                 by every method (a few seconds), for iterations and time against N"
            )
        };
        message(f, app, area, &text);
        return;
    }
    let [head_a, charts_a] =
        Layout::vertical([Constraint::Length(1), Constraint::Min(3)]).areas(area);
    let cases = rows.first().map_or(0, |r| r.cases);
    let mut head = legend_line(app, Method::ALL);
    head.push(Span::styled(
        format!(
            "{cases} random legs per N, seed {}; means per solve (b reruns)",
            crate::bench::DEFAULT_SEED
        ),
        t.dim(),
    ));
    f.render_widget(Paragraph::new(Line::from(head)), head_a);
    let [it_a, time_a] =
        Layout::horizontal([Constraint::Percentage(50), Constraint::Percentage(50)])
            .areas(charts_a);
    let n_max = rows.iter().map(|r| r.revs).max().unwrap_or(1).max(1) as f64;
    let series = |value: &dyn Fn(&crate::bench::Row) -> f64| -> Vec<(Method, Vec<(f64, f64)>)> {
        Method::ALL
            .iter()
            .map(|&m| {
                (
                    m,
                    rows.iter()
                        .filter(|r| r.method == m && value(r).is_finite())
                        .map(|r| (r.revs as f64, value(r)))
                        .collect(),
                )
            })
            .collect()
    };
    let iters = series(&|r| r.mean_iterations);
    let ms = series(&|r| r.mean_seconds * 1e3);
    chart(f, app, it_a, &iters, n_max, "iterations");
    chart(f, app, time_a, &ms, n_max, "ms");
}

fn chart(
    f: &mut Frame,
    app: &App,
    area: Rect,
    series: &[(Method, Vec<(f64, f64)>)],
    n_max: f64,
    y_title: &str,
) {
    let t = &app.theme;
    let y_max = series
        .iter()
        .flat_map(|(_, p)| p.iter().map(|q| q.1))
        .fold(0.0, f64::max)
        .max(1e-9)
        * 1.1;
    let datasets: Vec<Dataset> = series
        .iter()
        .filter(|(_, p)| !p.is_empty())
        .map(|(m, p)| {
            Dataset::default()
                .marker(t.method_marker(*m))
                .graph_type(GraphType::Line)
                .style(Style::new().fg(t.method_color(*m)))
                .data(p)
        })
        .collect();
    let chart = Chart::new(datasets)
        .x_axis(
            Axis::default()
                .title("N")
                .style(t.dim())
                .bounds([0.0, n_max])
                .labels(vec![
                    Span::raw("0"),
                    Span::raw(format!("{}", (n_max / 2.0).round())),
                    Span::raw(format!("{n_max}")),
                ]),
        )
        .y_axis(
            Axis::default()
                .title(y_title.to_string())
                .style(t.dim())
                .bounds([0.0, y_max])
                .labels(vec![
                    Span::raw("0"),
                    Span::raw(sig(y_max / 2.0, 2)),
                    Span::raw(sig(y_max, 2)),
                ]),
        )
        .legend_position(None);
    f.render_widget(chart, area);
}
