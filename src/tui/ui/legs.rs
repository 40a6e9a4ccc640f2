//! The Legs pane: the scenario's legs with their endpoints, time of flight, revolutions,
//! branch and solve status; below, the selected leg's plan or the reason it cannot be solved,
//! and the problems found when the file was loaded.

use super::{hints, pane_block, truncate};
use crate::solve::Method;
use crate::tui::app::{App, LegSlot, Pane};
use crate::tui::keys::Context;
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::Style;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Cell, Paragraph, Row, Table, TableState, Wrap};

/// The status column of a leg: what is known about its solutions.
pub fn status(app: &App, slot: &LegSlot) -> (String, Style) {
    let t = &app.theme;
    if slot.planned.is_err() {
        return ("✗ error".into(), t.bad());
    }
    let Some(res) = app.results.get(&slot.id) else {
        return ("—".into(), t.dim());
    };
    let solved = res.by_method.len();
    let converged = res
        .by_method
        .iter()
        .filter(|r| {
            !r.variants.is_empty()
                && r.variants
                    .iter()
                    .any(|v| v.solution.as_ref().is_ok_and(|s| s.converged))
        })
        .count();
    if app.is_stale(slot) {
        return (format!("stale {converged}/{solved}"), t.warn());
    }
    let style = if converged == Method::ALL.len() {
        t.ok()
    } else if converged == 0 {
        t.bad()
    } else {
        t.warn()
    };
    (format!("✓ {converged}/{solved}"), style)
}

pub fn draw(f: &mut Frame, app: &App, area: Rect) {
    let t = &app.theme;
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
        let keep = |k: usize| (route || k != 2) && (tof || k != 3);
        let header = Row::new(super::kept(
            ["#", "leg", "from → to", "tof", "revs", "status"].map(Cell::from),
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
                let cells = vec![
                    Cell::from(format!("{}", k + 1)),
                    Cell::from(Span::styled(slot.name.clone(), name_style)),
                    Cell::from(format!("{} → {}", s.departure, s.arrival)),
                    Cell::from(s.tof.clone()),
                    Cell::from(s.revs.clone()),
                    Cell::from(Span::styled(st, style)),
                ];
                Row::new(super::kept(cells, keep))
            })
            .collect();
        let widths: Vec<Constraint> = super::kept(
            [
                Constraint::Length(2),
                Constraint::Fill(3),
                Constraint::Fill(2),
                Constraint::Length(8),
                Constraint::Length(7),
                Constraint::Length(9),
            ],
            keep,
        );
        let focused = app.focus == Pane::Legs;
        let table = Table::new(rows, widths)
            .header(header)
            .row_highlight_style(super::selection_style(t, focused));
        let mut state = TableState::default().with_selected(Some(app.leg_sel));
        f.render_stateful_widget(table, table_a, &mut state);
    }

    f.render_widget(
        Paragraph::new(detail(app)).wrap(Wrap { trim: true }),
        detail_a,
    );
    f.render_widget(
        Paragraph::new(hints(app, Context::Pane(Pane::Legs))),
        hint_a,
    );
}

fn detail(app: &App) -> Vec<Line<'static>> {
    let t = &app.theme;
    let mut lines = Vec::new();
    if let Some(issue) = &app.scenario_issue {
        lines.push(Line::styled(format!("scenario: {issue}"), t.bad()));
    }
    if let Some(slot) = app.selected_leg() {
        match &slot.planned {
            Ok(p) => {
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
