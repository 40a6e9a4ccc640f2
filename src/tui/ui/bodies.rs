//! The Bodies pane: every body with its constants and its guess model (form, network,
//! training set, validation error, where it was loaded from), the scenario's body marked.

use super::{pane_block, rows_below_header, sig, truncate};
use crate::tui::app::{App, Pane};
use crate::tui::hit::Rows;
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Cell, Paragraph, Row, Table, TableState, Wrap};

/// Draws the pane; returns where its table's rows went.
pub fn draw(f: &mut Frame, app: &App, area: Rect) -> Option<Rows> {
    let t = &app.theme;
    let title = Line::from(vec![
        Span::styled(" Bodies ", t.title()),
        Span::styled(
            {
                let lib = &app.library;
                let universal = lib.universal().is_some();
                format!(
                    "{} bodies, {} models{} ",
                    app.bodies.len(),
                    lib.entries.len() - usize::from(universal),
                    if universal { " + universal" } else { "" }
                )
            },
            t.dim(),
        ),
    ]);
    let block = pane_block(app, Pane::Bodies, title);
    let inner = block.inner(area);
    f.render_widget(block, area);
    let detail_h = if inner.height >= 14 { 6 } else { 3 };
    let [table_a, detail_a] =
        Layout::vertical([Constraint::Min(3), Constraint::Length(detail_h)]).areas(inner);

    // Narrow panes leave mu and J2 to the detail lines.
    let full = table_a.width >= 76;
    let keep = |k: usize| full || !(k == 2 || k == 4);
    let pick = |cells: Vec<Cell<'static>>| super::kept(cells, keep);
    let header = Row::new(pick(
        [
            "",
            "body",
            "mu km³/s²",
            "R km",
            "J2",
            "model",
            "samples",
            "val MSE",
            "source",
        ]
        .map(Cell::from)
        .to_vec(),
    ))
    .style(t.header());
    let scenario_body = app.body.as_ref().map(|b| b.name.as_str());
    let rows: Vec<Row> = app
        .bodies
        .iter()
        .map(|(b, entry)| {
            let mark = if Some(b.name.as_str()) == scenario_body {
                "●"
            } else {
                " "
            };
            let e = entry.and_then(|k| app.library.entries.get(k));
            let (form, samples, mse, source) = match e {
                Some(e) => {
                    let tr = &e.guess.model.meta.training;
                    (
                        e.guess.form.name().to_string(),
                        (tr.train_count + tr.validation_count).to_string(),
                        format!("{:.3}", tr.best_validation_mse),
                        e.source.to_string(),
                    )
                }
                None => ("none".into(), "—".into(), "—".into(), "—".into()),
            };
            Row::new(pick(vec![
                Cell::from(Span::styled(mark, t.ok())),
                Cell::from(b.name.clone()),
                Cell::from(format!("{:.5e}", b.mu_km3_s2)),
                Cell::from(sig(b.radius_km, 6)),
                Cell::from(format!("{:.4e}", b.j2)),
                Cell::from(form),
                Cell::from(samples),
                Cell::from(mse),
                Cell::from(truncate(&source, 24)),
            ]))
        })
        .collect();
    let widths: Vec<Constraint> = super::kept(
        [
            Constraint::Length(1),
            Constraint::Length(8),
            Constraint::Length(11),
            Constraint::Length(7),
            Constraint::Length(10),
            Constraint::Length(7),
            Constraint::Length(7),
            Constraint::Length(7),
            Constraint::Min(8),
        ],
        keep,
    );
    let focused = app.focus == Pane::Bodies;
    let table = Table::new(rows, widths)
        .header(header)
        .row_highlight_style(super::selection_style(t, focused));
    // Scrolled from where the last frame left it, so the list does not jump.
    let mut state = TableState::default()
        .with_offset(app.hits.offset(Pane::Bodies))
        .with_selected(Some(app.body_sel));
    f.render_stateful_widget(table, table_a, &mut state);

    f.render_widget(
        Paragraph::new(detail(app)).wrap(Wrap { trim: true }),
        detail_a,
    );
    Some(rows_below_header(table_a, state.offset(), app.bodies.len()))
}

fn detail(app: &App) -> Vec<Line<'static>> {
    let t = &app.theme;
    let Some((b, entry)) = app.bodies.get(app.body_sel) else {
        return vec![];
    };
    let mut lines = Vec::new();
    match entry.and_then(|k| app.library.entries.get(k)) {
        Some(e) => {
            let m = &e.guess.model.meta;
            let tr = &m.training;
            let g = &e.guess.ranges;
            lines.push(Line::from(vec![
                Span::styled(format!("{} ", b.name), t.title()),
                Span::raw(format!(
                    "mu {} km³/s², R {} km, J2 {}; network {} ({}), {} epochs (best {}); \
                     MSE train {:.3}, validation {:.3} on {} held-out of {} samples",
                    b.mu_km3_s2,
                    b.radius_km,
                    b.j2,
                    m.architecture,
                    e.guess.form.name(),
                    tr.epochs_run,
                    tr.best_epoch,
                    tr.train_mse_at_best,
                    tr.best_validation_mse,
                    tr.validation_count,
                    tr.train_count + tr.validation_count,
                )),
            ]));
            lines.push(Line::raw(format!(
                "trained on rp {}–{} R, ra ≤ {} R, i {:.0}–{:.0}°, tof ≤ {} T; from {}",
                g.rp_min_r,
                g.rp_max_r,
                g.ra_max_r,
                g.inc_min_rad.to_degrees(),
                g.inc_max_rad.to_degrees(),
                g.tof_max_periods,
                e.source
            )));
        }
        None => {
            lines.push(Line::from(vec![
                Span::styled(format!("{} ", b.name), t.title()),
                Span::raw(format!(
                    "mu {} km³/s², R {} km, J2 {}; ",
                    b.mu_km3_s2, b.radius_km, b.j2
                )),
                Span::styled(
                    "no guess model: fast and dnn start from the Keplerian guess",
                    t.warn(),
                ),
            ]));
        }
    }
    for p in &app.library.problems {
        lines.push(Line::styled(format!("model problem: {p}"), t.bad()));
    }
    lines
}
