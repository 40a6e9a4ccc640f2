//! The Legs pane: the scenario's legs with their endpoints, time of flight, revolutions,
//! branch, the flyby a leg ends with (when the scenario has one) and solve status; below, the
//! selected leg's plan or the reason it cannot be solved, its flyby in the selected method's
//! tour, and the problems found when the file was loaded.

use super::{hints, pane_block, rows_below_header, truncate};
use crate::solve::{Solution, Status};
use crate::tui::app::{App, LegResults, LegSlot, Pane};
use crate::tui::hit::Rows;
use crate::tui::keys::Context;
use crate::tui::tour::{FlybyState, TourView};
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::Style;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Cell, Paragraph, Row, Table, TableState, Wrap};

/// What the solved variants of a leg came to, each by its best method: a real solution
/// (converged, above the surface), an arc only through the body, or neither.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct VariantCounts {
    pub converged: usize,
    pub impact: usize,
    pub failed: usize,
}

impl VariantCounts {
    /// Counts the variants of `res` (each as the best any method did on it).
    pub fn of(res: &LegResults) -> VariantCounts {
        let n = res
            .by_method
            .iter()
            .map(|r| r.variants.len())
            .max()
            .unwrap_or(0);
        let mut c = VariantCounts::default();
        for k in 0..n {
            let sols: Vec<&Solution> = res
                .by_method
                .iter()
                .filter_map(|r| r.variants.get(k))
                .filter_map(|v| v.solution.as_ref().ok())
                .collect();
            if sols
                .iter()
                .any(|s| s.status == Status::Converged && !s.impact)
            {
                c.converged += 1;
            } else if sols.iter().any(|s| s.status == Status::Impact || s.impact) {
                c.impact += 1;
            } else {
                c.failed += 1;
            }
        }
        c
    }

    /// `3✓ 1✗ 1⚠`: the tick only with a real solution; zero counts left out.
    pub fn text(&self) -> String {
        let mut parts = Vec::new();
        if self.converged > 0 {
            parts.push(format!("{}✓", self.converged));
        }
        if self.failed > 0 {
            parts.push(format!("{}✗", self.failed));
        }
        if self.impact > 0 {
            parts.push(format!("{}⚠", self.impact));
        }
        if parts.is_empty() {
            return "—".into();
        }
        parts.join(" ")
    }
}

/// The status column of a leg: what is known about its solutions.
pub fn status(app: &App, slot: &LegSlot) -> (String, Style) {
    let t = &app.theme;
    if slot.planned.is_err() {
        return ("✗ error".into(), t.bad());
    }
    let Some(res) = app.results.get(&slot.id) else {
        return ("—".into(), t.dim());
    };
    let c = VariantCounts::of(res);
    let all = c.converged + c.impact + c.failed;
    if app.is_stale(slot) {
        return (format!("stale {}", c.text()), t.warn());
    }
    let style = if c.converged > 0 && c.converged == all {
        t.ok()
    } else if c.converged == 0 {
        t.bad()
    } else {
        t.warn()
    };
    (c.text(), style)
}

/// The moon of the flyby leg `k` ends with, as planned.
pub fn planned_flyby(app: &App, k: usize) -> Option<&str> {
    let p = app.legs.get(k)?.planned.as_ref().ok()?;
    p.arrival_flyby.as_ref().map(|f| f.moon.name.as_str())
}

/// The flyby column of leg `k`: `⤳` a flyby not worked out yet, `⤳✓` feasible, `⤳✗`
/// infeasible in the tour of the Results table's selected method; None without a flyby.
pub fn flyby_mark(app: &App, tour: &TourView, k: usize) -> Option<(&'static str, Style)> {
    planned_flyby(app, k)?;
    let t = &app.theme;
    Some(match tour.flyby_after(app.selected_method(), k) {
        FlybyState::Evaluated(f) if f.flyby.feasible => ("⤳✓", t.ok()),
        FlybyState::Evaluated(_) => ("⤳✗", t.bad()),
        FlybyState::Unsolved | FlybyState::NoVariant => ("⤳", t.dim()),
    })
}

/// Draws the pane; returns where its table's rows went.
pub fn draw(f: &mut Frame, app: &App, area: Rect) -> Option<Rows> {
    let t = &app.theme;
    let tour = TourView::of(app);
    let bad = app.legs.iter().filter(|l| l.planned.is_err()).count();
    let mut title = vec![
        Span::styled(" Legs ", t.title()),
        Span::styled(format!("{} ", app.legs.len()), t.dim()),
    ];
    if bad > 0 {
        title.push(Span::styled(format!("{bad} with errors "), t.bad()));
    }
    let rejected = app.scenario.rejected.len();
    if rejected > 0 {
        title.push(Span::styled(
            format!("{rejected} not readable (kept for saving) "),
            t.bad(),
        ));
    }
    let block = pane_block(app, Pane::Legs, Line::from(title));
    let inner = block.inner(area);
    f.render_widget(block, area);
    let detail_h = if inner.height >= 16 { 6 } else { 4 };
    let [table_a, detail_a, hint_a] = Layout::vertical([
        Constraint::Min(3),
        Constraint::Length(detail_h),
        Constraint::Length(1),
    ])
    .areas(inner);

    let mut rows_hit = None;
    if app.legs.is_empty() {
        f.render_widget(
            Paragraph::new(Line::styled(
                "no legs: press a to add one, o to open a scenario",
                t.dim(),
            )),
            table_a,
        );
    } else {
        // A narrow pane leaves the endpoints and then the tof to the detail lines.
        let route = table_a.width >= 60;
        let tof = table_a.width >= 50;
        // The flyby column only in a scenario with flybys.
        let flybys = (0..app.legs.len()).any(|k| planned_flyby(app, k).is_some());
        let keep = |k: usize| (route || k != 2) && (tof || k != 3) && (flybys || k != 5);
        let header = Row::new(super::kept(
            ["#", "leg", "from → to", "tof", "revs", "fb", "status"].map(Cell::from),
            keep,
        ))
        .style(t.header());
        let rows: Vec<Row> = app
            .legs
            .iter()
            .enumerate()
            .map(|(k, slot)| {
                let (st, style) = status(app, slot);
                let s = &slot.summary;
                let name_style = if slot.planned.is_err() {
                    t.bad()
                } else {
                    t.text()
                };
                let fb = flyby_mark(app, &tour, k)
                    .map_or_else(|| Cell::from(""), |(m, st)| Cell::from(Span::styled(m, st)));
                let cells = vec![
                    Cell::from(format!("{}", k + 1)),
                    Cell::from(Span::styled(slot.name.clone(), name_style)),
                    Cell::from(format!("{} → {}", s.departure, s.arrival)),
                    Cell::from(s.tof.clone()),
                    Cell::from(s.revs.clone()),
                    fb,
                    Cell::from(Span::styled(st, style)),
                ];
                Row::new(super::kept(cells, keep))
            })
            .collect();
        // The name takes what it needs of the room the fixed columns leave, the route the rest
        // (at most what it needs too; a wide pane leaves the remainder after the status).
        let width_of = |s: &str| Span::raw(s).width() as u16;
        let status_w = app
            .legs
            .iter()
            .map(|l| width_of(&status(app, l).0))
            .max()
            .unwrap_or(0)
            .clamp(6, 16);
        let name_need = app
            .legs
            .iter()
            .map(|l| width_of(&l.name))
            .max()
            .unwrap_or(3);
        let route_need = app
            .legs
            .iter()
            .map(|l| width_of(&format!("{} → {}", l.summary.departure, l.summary.arrival)))
            .max()
            .unwrap_or(9);
        let fixed: u16 = 2 + if tof { 8 } else { 0 } + 7 + if flybys { 3 } else { 0 } + status_w;
        let columns = if route { 6 } else { 5 } - u16::from(!tof) + u16::from(flybys);
        let room = table_a.width.saturating_sub(fixed + columns - 1);
        let (name_w, route_w) = if route {
            let route_min = route_need.min(room * 2 / 5).max(9);
            let name_w = name_need.min(room.saturating_sub(route_min));
            (name_w, route_need.min(room.saturating_sub(name_w)))
        } else {
            (name_need.min(room), 0)
        };
        let widths: Vec<Constraint> = super::kept(
            [
                Constraint::Length(2),
                Constraint::Length(name_w.max(3)),
                Constraint::Length(route_w),
                Constraint::Length(8),
                Constraint::Length(7),
                Constraint::Length(3),
                Constraint::Length(status_w),
            ],
            keep,
        );
        let focused = app.focus == Pane::Legs;
        let table = Table::new(rows, widths)
            .header(header)
            .row_highlight_style(super::selection_style(t, focused));
        // Scrolled from where the last frame left it, so the list does not jump.
        let mut state = TableState::default()
            .with_offset(app.hits.offset(Pane::Legs))
            .with_selected(Some(app.leg_sel));
        f.render_stateful_widget(table, table_a, &mut state);
        rows_hit = Some(rows_below_header(table_a, state.offset(), app.legs.len()));
    }

    f.render_widget(
        Paragraph::new(detail(app, &tour)).wrap(Wrap { trim: true }),
        detail_a,
    );
    f.render_widget(
        Paragraph::new(hints(app, Context::Pane(Pane::Legs))),
        hint_a,
    );
    rows_hit
}

/// The line of the flyby that ends leg `k`, in the selected method's tour: feasible or
/// INFEASIBLE (the text says so without colour), and its Δv; the numbers are in Results.
fn flyby_line(app: &App, tour: &TourView, k: usize) -> Option<Line<'static>> {
    let moon = planned_flyby(app, k)?.to_string();
    let t = &app.theme;
    let m = app.selected_method();
    let head = format!("ends with a flyby of {moon}: ");
    let dv = |f: &crate::scenario::tour::TourFlyby| {
        format!(" ({m}, Δv {} km/s)", super::fixed(f.flyby.dv_km_s, 4))
    };
    let spans = match tour.flyby_after(m, k) {
        FlybyState::Evaluated(f) if f.flyby.feasible => vec![
            Span::styled("⤳✓ ", t.ok()),
            Span::raw(head),
            Span::styled("feasible", t.ok()),
            Span::raw(dv(f)),
        ],
        FlybyState::Evaluated(f) => vec![
            Span::styled("⤳✗ ", t.bad()),
            Span::raw(head),
            Span::styled("INFEASIBLE", t.bad()),
            Span::raw(dv(f)),
        ],
        FlybyState::Unsolved => vec![
            Span::styled("⤳ ", t.dim()),
            Span::raw(head),
            Span::styled(
                format!("not worked out until {m} solves both legs"),
                t.dim(),
            ),
        ],
        FlybyState::NoVariant => vec![
            Span::styled("⤳ ", t.warn()),
            Span::raw(head),
            Span::styled(
                format!("not worked out: a leg beside it has no converged {m} variant"),
                t.warn(),
            ),
        ],
    };
    Some(Line::from(spans))
}

fn detail(app: &App, tour: &TourView) -> Vec<Line<'static>> {
    let t = &app.theme;
    let mut lines = Vec::new();
    if let Some(issue) = &app.scenario_issue {
        lines.push(Line::styled(format!("scenario: {issue}"), t.bad()));
    }
    if let Some(slot) = app.selected_leg() {
        match &slot.planned {
            Ok(p) => {
                // The flyby first: the plan's line is long.
                lines.extend(flyby_line(app, tour, app.leg_sel));
                let n = p.variants.len();
                let s = &slot.summary;
                lines.push(Line::from(vec![
                    Span::styled(format!("{} ", slot.name), t.title()),
                    Span::raw(format!(
                        "{} → {}: departs t = {:.0} s, arrives t = {:.0} s (tof {}, {:.0} s); \
                         {n} variant{} (revs x branch); method {}",
                        s.departure,
                        s.arrival,
                        p.depart_epoch_s,
                        p.arrive_epoch_s,
                        s.tof,
                        p.tof_s,
                        if n == 1 { "" } else { "s" },
                        p.method
                    )),
                ]));
                if let Some((first, min_tof)) = p.infeasible.first() {
                    let ns: Vec<String> = p.infeasible.iter().map(|(n, _)| n.to_string()).collect();
                    lines.push(Line::styled(
                        format!(
                            "N = {} left out: the tof is too short (N = {first} needs ≥ {min_tof:.0} s)",
                            ns.join(", ")
                        ),
                        t.warn(),
                    ));
                }
                if app.is_stale(slot) {
                    lines.push(Line::styled(
                        "edited since it was solved: results shown are stale (r re-solves)",
                        t.warn(),
                    ));
                }
            }
            Err(e) => lines.push(Line::styled(e.clone(), t.bad())),
        }
    }
    for issue in app.load_issues.iter().take(4) {
        lines.push(Line::styled(truncate(issue, 200), t.warn()));
    }
    if app.load_issues.len() > 4 {
        lines.push(Line::styled(
            format!("… and {} more problems", app.load_issues.len() - 4),
            t.warn(),
        ));
    }
    lines
}
