//! The Results pane: for the selected leg and variant, one row per method (converged, Δv at
//! departure / arrival / total, terminal miss, iterations, propagations, time, speed-up over
//! sn and hl); the selected method's v0 and message; and the whole tour per method.
//!
//! Speed-up `×sn` is sn's time over the method's (above 1: faster than sn); a method that did
//! not converge still shows the residual it stopped at, marked as such. Narrow panes drop the
//! departure and arrival Δv columns (the detail lines give them).
//!
//! A leg that starts or ends with a flyby has no burn of its own there (its Δv cell says
//! `flyby`); the detail lines give each flyby at its ends as the selected method's tour takes
//! it (v∞ in and out, turn required and largest, periapsis altitude, Δv; an infeasible one
//! marked `INFEASIBLE`), and the tour below gives its Δv term by term, as `j2lambert run`.

use super::{kms, pane_block, rows_below_header, sci, sig};
use crate::scenario::VariantResult;
use crate::scenario::tour::TourTotal;
use crate::solve::{Leg, Method, Outcome, Solution, Stage, StageRun, StartPoint, Status};
use crate::tui::app::{App, Pane};
use crate::tui::hit::Rows;
use crate::tui::tour::{FlybyState, TourView};
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Cell, Paragraph, Row, Table, TableState, Wrap};

/// The variant label: `N=2 left`.
pub fn variant_label(v: &VariantResult) -> String {
    format!("N={} {}", v.leg.revs, v.leg.branch)
}

fn ratio(reference: Option<f64>, t: f64) -> String {
    match reference {
        Some(r) if t > 0.0 && r.is_finite() => {
            let x = r / t;
            let decimals = if x < 10.0 {
                2
            } else if x < 100.0 {
                1
            } else {
                0
            };
            format!("{x:.decimals$}")
        }
        _ => "—".into(),
    }
}

/// How many columns the Results table has room for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Tier {
    Full,
    Medium,
    Narrow,
}

/// Draws the pane; returns where the method rows went (None before the leg has results).
pub fn draw(f: &mut Frame, app: &App, area: Rect) -> Option<Rows> {
    let t = &app.theme;
    let slot = app.selected_leg();
    let res = app.selected_results();
    let n_var = app.variant_count();
    let variant = app.variant_sel.min(n_var.saturating_sub(1));
    let vlabel = res
        .and_then(|r| r.by_method.first())
        .and_then(|r| r.variants.get(variant))
        .map(variant_label)
        .or_else(|| {
            slot.and_then(|s| s.planned.as_ref().ok())
                .and_then(|p| p.variants.get(variant))
                .map(|l| format!("N={} {}", l.revs, l.branch))
        })
        .unwrap_or_default();
    let mut title = vec![Span::styled(" Results ", t.title())];
    if let Some(s) = slot {
        title.push(Span::raw(format!("{} ", s.name)));
        if n_var > 0 {
            title.push(Span::styled(
                format!("{vlabel} ({}/{n_var} ←→) ", variant + 1),
                t.dim(),
            ));
        }
    }
    let block = pane_block(app, Pane::Results, Line::from(title));
    let inner = block.inner(area);
    f.render_widget(block, area);

    let methods = app.methods();
    let table_h = methods.len() as u16 + 1;
    // The tour: a title, a header and a row per method, then the selected method's Δv terms
    // (two lines) where there is room.
    let tour_rows = methods.len() as u16 + 2;
    let tour_h = if inner.height >= table_h + 4 + tour_rows + 2 {
        tour_rows + 2
    } else if inner.height >= table_h + 3 + tour_rows {
        tour_rows
    } else {
        0
    };
    let [table_a, detail_a, tour_a] = Layout::vertical([
        Constraint::Length(table_h),
        Constraint::Min(2),
        Constraint::Length(tour_h),
    ])
    .areas(inner);

    let Some(slot) = slot else {
        f.render_widget(
            Paragraph::new(Line::styled("no leg selected", t.dim())),
            inner,
        );
        return None;
    };
    let Some(res) = res else {
        let msg = match &slot.planned {
            Ok(_) => "not solved yet: r solves this leg by every method, R the whole tour",
            Err(_) => "this leg has errors (see the Legs pane): fix it with Enter",
        };
        f.render_widget(
            Paragraph::new(Line::styled(msg, t.dim())).wrap(Wrap { trim: true }),
            inner,
        );
        return None;
    };

    let sol_of =
        |m: Method| -> Option<&VariantResult> { res.get(m).and_then(|r| r.variants.get(variant)) };
    // Speed-ups compare only methods that both converged.
    let secs = |m: Method| {
        sol_of(m)
            .and_then(|v| v.solution.as_ref().ok())
            .filter(|s| s.converged)
            .map(|s| s.seconds)
    };
    let (t_sn, t_hl) = (secs(Method::Sn), secs(Method::Hl));
    let tour = TourView::of(app);
    // A flyby end has no burn of its own: the flyby's Δv is the pair's.
    let dv_cell = |at_flyby: bool, x: Option<f64>| {
        if at_flyby && x.is_none() {
            Cell::from(Span::styled("flyby", t.dim()))
        } else {
            Cell::from(kms(x))
        }
    };
    // Three widths: every column; from 56 cells (the right column of a 100-column terminal)
    // every Δv but without iterations and propagations (the detail line gives them), with
    // shorter headers; below, the total Δv only (the detail line gives departure and arrival).
    let tier = if table_a.width >= 78 {
        Tier::Full
    } else if table_a.width >= 56 {
        Tier::Medium
    } else {
        Tier::Narrow
    };
    let keep = |k: usize| match tier {
        Tier::Full => true,
        Tier::Medium => !(k == 6 || k == 7),
        Tier::Narrow => !(k == 2 || k == 3),
    };
    let pick = |cells: Vec<Cell<'static>>| super::kept(cells, keep);
    let headers = match tier {
        Tier::Full => [
            "method", "conv", "Δv dep", "Δv arr", "Δv tot", "miss km", "iter", "prop", "ms", "×sn",
            "×hl",
        ],
        _ => [
            "meth", "conv", "Δv dep", "Δv arr", "Δv tot", "miss", "it", "prop", "ms", "×sn", "×hl",
        ],
    };
    let header = Row::new(pick(headers.map(Cell::from).to_vec())).style(t.header());
    let ms_digits = if tier == Tier::Medium { 2 } else { 3 };
    let running_leg = app.running.as_ref().is_some_and(|r| !r.bench);
    let rows: Vec<Row> = methods
        .iter()
        .map(|&m| {
            let name = Cell::from(Span::styled(m.to_string(), t.method(m)));
            match sol_of(m) {
                None => Row::new(vec![
                    name,
                    Cell::from(Span::styled(if running_leg { "…" } else { "—" }, t.dim())),
                ]),
                Some(v) => match &v.solution {
                    Err(_) => Row::new(vec![name, Cell::from(Span::styled("error", t.bad()))]),
                    Ok(s) => {
                        let style = match s.status {
                            Status::Converged if s.impact => t.warn(),
                            Status::Converged => t.ok(),
                            _ => t.bad(),
                        };
                        let conv = s.status_word();
                        let miss_style = if s.converged { t.text() } else { t.bad() };
                        let links = res.get(m).map(|r| &r.links);
                        let (dep_fb, arr_fb) = links.map_or((false, false), |l| {
                            (l.departs_by_flyby, l.arrival_flyby.is_some())
                        });
                        Row::new(pick(vec![
                            name,
                            Cell::from(Span::styled(conv, style)),
                            dv_cell(dep_fb && s.converged, v.dv_departure_km_s),
                            dv_cell(arr_fb && s.converged, v.dv_arrival_km_s),
                            Cell::from(kms(v.dv_total_km_s)),
                            Cell::from(Span::styled(sci(s.miss_km), miss_style)),
                            Cell::from(s.iterations.to_string()),
                            Cell::from((s.propagations + s.stm_propagations).to_string()),
                            Cell::from(sig(s.seconds * 1e3, ms_digits)),
                            Cell::from(ratio(t_sn.filter(|_| s.converged), s.seconds)),
                            Cell::from(ratio(t_hl.filter(|_| s.converged), s.seconds)),
                        ]))
                    }
                },
            }
        })
        .collect();
    let widths: Vec<Constraint> = match tier {
        Tier::Full => vec![6, 5, 7, 7, 7, 8, 5, 5, 6, 5, 5],
        Tier::Medium => vec![4, 4, 7, 7, 7, 6, 5, 4, 4],
        Tier::Narrow => vec![6, 4, 7, 7, 4, 4, 6, 4, 4],
    }
    .into_iter()
    .map(Constraint::Length)
    .collect();
    let focused = app.focus == Pane::Results;
    let table = Table::new(rows, widths)
        .header(header)
        .column_spacing(1)
        .row_highlight_style(super::selection_style(t, focused));
    // Scrolled from where the last frame left it, so the list does not jump.
    let mut state = TableState::default()
        .with_offset(app.hits.offset(Pane::Results))
        .with_selected(Some(app.method_sel));
    f.render_stateful_widget(table, table_a, &mut state);
    let rows_hit = rows_below_header(table_a, state.offset(), methods.len());

    let mut lines: Vec<Line> = Vec::new();
    if app.is_stale(slot) {
        lines.push(Line::styled(
            "stale: the leg was edited after this solve (r re-solves)",
            t.warn(),
        ));
    }
    let m = methods[app.method_sel.min(methods.len() - 1)];
    match sol_of(m) {
        Some(v) => match &v.solution {
            Ok(s) => {
                lines.extend(solution_lines(app, s, &v.leg));
                if tier == Tier::Medium {
                    lines.push(Line::raw(format!(
                        "{} iterations, {} propagations",
                        s.iterations,
                        s.propagations + s.stm_propagations
                    )));
                }
                if v.dv_total_km_s.is_some() {
                    // At a flyby end the burn is the flyby's (below).
                    let links = res.get(m).map(|r| &r.links);
                    let end = |flyby: bool, x: Option<f64>| {
                        if flyby && x.is_none() {
                            "flyby".to_string()
                        } else {
                            kms(x)
                        }
                    };
                    lines.push(Line::raw(format!(
                        "Δv departure {} + arrival {} = {} km/s",
                        end(
                            links.is_some_and(|l| l.departs_by_flyby),
                            v.dv_departure_km_s
                        ),
                        end(
                            links.is_some_and(|l| l.arrival_flyby.is_some()),
                            v.dv_arrival_km_s
                        ),
                        kms(v.dv_total_km_s)
                    )));
                }
            }
            Err(e) => lines.push(Line::styled(
                format!("{m}: {}", super::readable(&e.to_string())),
                t.bad(),
            )),
        },
        None => lines.push(Line::styled(format!("{m}: not solved"), t.dim())),
    }
    lines.extend(flyby_lines(app, &tour, app.leg_sel, m));
    lines.push(Line::styled(
        "units: Δv km/s, miss km, time ms; ? explains ×sn ×hl",
        t.dim(),
    ));
    f.render_widget(Paragraph::new(lines).wrap(Wrap { trim: true }), detail_a);

    if tour_h > 0 {
        draw_tour(f, app, &tour, tour_a);
    }
    Some(rows_hit)
}

/// The flybys at the ends of leg `k` as `m`'s tour takes them: the one it departs from, the
/// one it ends with. An infeasible one is marked `INFEASIBLE` in words and in colour.
pub fn flyby_lines(app: &App, tour: &TourView, k: usize, m: Method) -> Vec<Line<'static>> {
    let t = &app.theme;
    let departs = app
        .legs
        .get(k)
        .and_then(|s| s.planned.as_ref().ok())
        .is_some_and(|p| p.departs_by_flyby);
    let mut sites = Vec::new();
    if departs && k > 0 {
        sites.push(("departure", k - 1));
    }
    sites.push(("arrival", k));
    let mut lines = Vec::new();
    for (end, after) in sites {
        let Some(moon) = super::legs::planned_flyby(app, after) else {
            continue;
        };
        let head = format!("flyby of {moon} at {end} ({m})");
        match tour.flyby_after(m, after) {
            FlybyState::Evaluated(f) => {
                let g = &f.flyby;
                let (mark, style) = if g.feasible {
                    ("✓ feasible", t.ok())
                } else {
                    ("✗ INFEASIBLE", t.bad())
                };
                lines.push(Line::from(vec![
                    Span::styled(format!("{head} "), t.title()),
                    Span::styled(mark, style),
                ]));
                let alt = g
                    .periapsis_altitude_km
                    .map_or_else(|| "∞".to_string(), |a| super::fixed(a, 1));
                lines.push(Line::raw(format!(
                    "v∞ in {} out {} km/s · turn {}° of max {}° · periapsis alt {alt} km · \
                     Δv {} km/s",
                    super::fixed(g.v_inf_in_km_s, 4),
                    super::fixed(g.v_inf_out_km_s, 4),
                    super::fixed(g.turn_required_deg, 3),
                    super::fixed(g.turn_max_deg, 3),
                    super::fixed(g.dv_km_s, 4),
                )));
                if !g.feasible {
                    lines.push(Line::styled(
                        format!(
                            "INFEASIBLE: the turn needs a periapsis below the minimum altitude; \
                             Δv includes {} km/s to turn v∞",
                            super::fixed(g.dv_extra_turn_km_s, 4)
                        ),
                        t.bad(),
                    ));
                }
            }
            FlybyState::Unsolved => lines.push(Line::styled(
                format!(
                    "{head}: not worked out until {m} has solved both legs (R solves the tour)"
                ),
                t.dim(),
            )),
            FlybyState::NoVariant => lines.push(Line::styled(
                format!("{head}: not worked out: a leg beside it has no converged {m} variant"),
                t.warn(),
            )),
        }
    }
    // Which variant the flybys are with, when the leg has several.
    if !lines.is_empty()
        && app.variant_count() > 1
        && let Some(v) = tour.chosen(m, k)
    {
        lines.insert(
            0,
            Line::styled(
                format!("{m}'s tour takes {} of this leg", variant_label(v)),
                t.dim(),
            ),
        );
    }
    lines
}

/// The tour's Δv term by term, as `j2lambert run` writes it.
pub fn terms_text(x: &TourTotal) -> String {
    format!(
        "tour {}: first departure {} + flybys {} + stops {} + final arrival {} = {} km/s",
        x.method,
        kms(x.dv_first_departure_km_s),
        super::fixed(x.dv_flybys_km_s, 4),
        super::fixed(x.dv_stops_km_s, 4),
        kms(x.dv_final_arrival_km_s),
        super::fixed(x.dv_total_km_s, 4)
    )
}

/// The cause of an arc through the body, first and in body radii: "the arc falls into
/// jupiter: closest approach r = 0.31 R (22 160 km), below the leg's minimum of 1 R".
pub fn impact_line(s: &Solution, leg: &Leg) -> Option<String> {
    let r = leg.body.radius_km;
    let passes_below = s.status == Status::Impact || s.impact;
    if !passes_below || !s.min_radius_km.is_finite() || r <= 0.0 {
        return None;
    }
    Some(format!(
        "the arc falls into {}: closest approach r = {} R ({} km), below the leg's minimum \
         of {} R",
        leg.body.name,
        sig(s.min_radius_km / r, 3),
        sig(s.min_radius_km, 4),
        sig(leg.min_radius() / r, 3)
    ))
}

fn solution_lines(app: &App, s: &Solution, leg: &Leg) -> Vec<Line<'static>> {
    let t = &app.theme;
    let mut lines = vec![Line::from(vec![
        Span::styled(format!("{} ", s.method), t.method(s.method)),
        Span::raw(format!(
            "v0 = ({:.6}, {:.6}, {:.6}) km/s, |v0 - v_kepler| = {} km/s",
            s.v0.x,
            s.v0.y,
            s.v0.z,
            sig((s.v0 - s.kepler_v0).norm(), 3)
        )),
    ])];
    let impact = impact_line(s, leg);
    if let Some(cause) = &impact {
        lines.push(Line::styled(cause.clone(), t.bad()));
    }
    if s.status == Status::NotConverged {
        lines.push(Line::styled(
            format!("stopped at a miss of {} km", sci(s.miss_km)),
            t.bad(),
        ));
    }
    if s.converged {
        // A converged solve's message is its notes and hand-over chain: both from the data.
        for note in &s.notes {
            lines.push(Line::styled(note.to_string(), t.warn()));
        }
        if s.stages.len() > 1 {
            lines.push(Line::styled(stage_chain(&s.stages), t.dim()));
        }
    } else if let Some(msg) = &s.message {
        lines.push(Line::styled(super::readable(msg), t.bad()));
    }
    lines
}

/// The stages of a solve on one line, e.g. "stages: VT ✗ → Broyden ✗ → Newton (best) ✓ · 12
/// it, 20 prop".
pub fn stage_chain(stages: &[StageRun]) -> String {
    let names: Vec<String> = stages
        .iter()
        .map(|r| {
            let name = match r.stage {
                Stage::VirtualTarget {
                    from: StartPoint::FullTurn,
                } => "VT (full turn)".to_string(),
                Stage::VirtualTarget { .. } => "VT".into(),
                Stage::PlaneSearch { planes } => format!("plane search ({planes})"),
                Stage::Broyden { .. } => "Broyden".into(),
                Stage::Newton { from, .. } => format!("Newton ({})", start_label(from)),
                Stage::Homotopy => "hl".into(),
                Stage::Continuation => "J2 continuation".into(),
            };
            let mark = match r.outcome {
                Outcome::Converged => "✓",
                Outcome::Done => "·",
                Outcome::Stopped(_) | Outcome::HandedOver(_) => "✗",
            };
            format!("{name} {mark}")
        })
        .collect();
    let iterations: usize = stages.iter().map(|r| r.iterations).sum();
    let propagations: usize = stages
        .iter()
        .map(|r| r.propagations + r.stm_propagations)
        .sum();
    format!(
        "stages: {} · {iterations} it, {propagations} prop",
        names.join(" → ")
    )
}

fn start_label(p: StartPoint) -> &'static str {
    match p {
        StartPoint::Keplerian => "Kepler",
        StartPoint::Network => "network",
        StartPoint::Best => "best",
        StartPoint::Latest => "latest",
        StartPoint::FullTurn => "full turn",
        StartPoint::Plane { .. } => "plane",
    }
}

/// Per method over the whole tour, by the library's `tour_total` (as `j2lambert run`
/// reports it): legs with a converged variant, the tour's Δv (the sum of first departure,
/// flybys, stops and final arrival, the selected method's terms on the line below), its
/// flybys (infeasible ones counted `✗`) in a scenario with flybys, and the solver time of
/// every variant.
fn draw_tour(f: &mut Frame, app: &App, tour: &TourView, area: Rect) {
    let t = &app.theme;
    let totals = &tour.totals;
    let flybys = (0..app.legs.len()).any(|k| super::legs::planned_flyby(app, k).is_some());
    // Speed-ups compare only methods that converged on every leg they solved.
    let all_converged = |x: &TourTotal| x.legs > 0 && x.converged_legs == x.legs;
    let time_of = |m: Method| {
        totals
            .iter()
            .find(|x| x.method == m && all_converged(x))
            .map(|x| x.seconds)
    };
    let (t_sn, t_hl) = (time_of(Method::Sn), time_of(Method::Hl));
    let keep = |k: usize| flybys || k != 3;
    let header = Row::new(super::kept(
        [
            "tour",
            "legs conv",
            "Σ Δv km/s",
            "flyby",
            "Σ ms",
            "×sn",
            "×hl",
        ]
        .map(Cell::from),
        keep,
    ))
    .style(t.header());
    let body: Vec<Row> = totals
        .iter()
        .map(|x| {
            let name = Cell::from(Span::styled(x.method.to_string(), t.method(x.method)));
            if x.legs == 0 {
                return Row::new(vec![name, Cell::from(Span::styled("—", t.dim()))]);
            }
            let conv_style = if x.converged_legs == x.legs {
                t.ok()
            } else {
                t.bad()
            };
            // Flybys worked out, with the infeasible ones (and those not worked out) apart.
            let n = x.flybys.len();
            let fb = match (x.infeasible_flybys, x.incomplete_flybys) {
                (0, 0) => Cell::from(n.to_string()),
                (0, q) => Cell::from(Span::styled(format!("{n} {q}?"), t.warn())),
                (k, _) => Cell::from(Span::styled(format!("{n} {k}✗"), t.bad())),
            };
            Row::new(super::kept(
                vec![
                    name,
                    Cell::from(Span::styled(
                        format!("{}/{}", x.converged_legs, x.legs),
                        conv_style,
                    )),
                    // A sum over no converged leg is no Δv.
                    if x.converged_legs == 0 {
                        Cell::from(Span::styled("—", t.dim()))
                    } else {
                        Cell::from(super::fixed(x.dv_total_km_s, 4))
                    },
                    fb,
                    Cell::from(sig(x.seconds * 1e3, 3)),
                    Cell::from(ratio(t_sn.filter(|_| all_converged(x)), x.seconds)),
                    Cell::from(ratio(t_hl.filter(|_| all_converged(x)), x.seconds)),
                ],
                keep,
            ))
        })
        .collect();
    let terms_h = area.height.saturating_sub(totals.len() as u16 + 2);
    let [title_a, table_a, terms_a] = Layout::vertical([
        Constraint::Length(1),
        Constraint::Length(totals.len() as u16 + 1),
        Constraint::Length(terms_h),
    ])
    .areas(area);
    let solved = app
        .legs
        .iter()
        .filter(|s| app.results.contains_key(&s.id))
        .count();
    f.render_widget(
        Paragraph::new(Line::styled(
            format!(
                "Whole tour: {solved} of {} legs have results",
                app.legs.len()
            ),
            t.title(),
        )),
        title_a,
    );
    let widths = super::kept(
        [
            Constraint::Length(6),
            Constraint::Length(9),
            Constraint::Length(10),
            Constraint::Length(7),
            Constraint::Length(8),
            Constraint::Length(5),
            Constraint::Length(5),
        ],
        keep,
    );
    f.render_widget(Table::new(body, widths).header(header), table_a);
    if terms_h > 0
        && let Some(x) = tour.total(app.selected_method()).filter(|x| x.legs > 0)
    {
        f.render_widget(
            Paragraph::new(Line::raw(terms_text(x))).wrap(Wrap { trim: true }),
            terms_a,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::{Handover, JacobianKind};

    fn run(stage: Stage, outcome: Outcome, iterations: usize) -> StageRun {
        StageRun {
            stage,
            iterations,
            propagations: iterations + 1,
            stm_propagations: 0,
            kepler_solves: iterations,
            outcome,
        }
    }

    #[test]
    fn the_stage_chain_is_read_from_the_stages() {
        let stages = [
            run(
                Stage::VirtualTarget {
                    from: StartPoint::Keplerian,
                },
                Outcome::HandedOver(Handover::Contracted {
                    ratio: 0.7,
                    limit: 0.5,
                }),
                1,
            ),
            run(
                Stage::Newton {
                    from: StartPoint::Best,
                    jacobian: JacobianKind::VelocityPartials,
                },
                Outcome::Converged,
                3,
            ),
        ];
        assert_eq!(
            stage_chain(&stages),
            "stages: VT ✗ → Newton (best) ✓ · 4 it, 6 prop"
        );
    }
}
