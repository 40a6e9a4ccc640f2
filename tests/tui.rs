//! The terminal UI, headless: insta snapshots of every screen and error state on ratatui's
//! TestBackend, with injected solution values (no timing or solver output in a snapshot), and
//! the real event loop driven by a scripted key sequence against the real worker.
//!
//! Accept changed snapshots with `INSTA_UPDATE=always cargo test --test tui` (or
//! `cargo insta review`), then check the diff of tests/snapshots/.

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use j2lambert::Vector3;
use j2lambert::bench::Row;
use j2lambert::learn::library::ModelLibrary;
use j2lambert::scenario::{LegResult, Scenario, VariantResult};
use j2lambert::solve::{LegError, Method, Solution, SolveError, Status};
use j2lambert::tui::app::{App, Effect, Level, Pane, PlotKind, Popup, Source};
use j2lambert::tui::event::Event;
use j2lambert::tui::fig3_view::{Curve, Fig3View};
use j2lambert::tui::scan_view::Layer;
use j2lambert::tui::theme::{Palette, Theme};
use j2lambert::tui::worker::{TrajectorySet, WorkerMsg};
use j2lambert::tui::{EventSource, Runner, buffer_text, capture, run_loop, spawn_worker};
use j2lambert::tui::{fig3, fig3_run};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::style::Color;
use ratatui::text::Span;
use std::sync::Arc;
use std::sync::mpsc::{Receiver, channel};
use std::time::Duration;

fn library() -> Arc<ModelLibrary> {
    Arc::new(ModelLibrary::builtin())
}

/// The Jovian tour the TUI tests were written against (legs of 0 to 10 revolutions, a
/// `revs = "all"` leg with many variants), kept as a fixture when the shipped tour became a
/// flyby tour: the layouts it exercises are the TUI's, not the tour's.
const JOVIAN_LEGS: &str = include_str!("data/jovian-legs.toml");

fn jovian() -> j2lambert::scenario::Loaded {
    Scenario::parse(JOVIAN_LEGS, "<built-in scenarios/jovian-tour.toml>").unwrap()
}

fn app() -> App {
    App::new(
        library(),
        Theme::default(),
        jovian(),
        Source::Shipped("jovian-tour".into()),
    )
}

fn key(c: KeyCode) -> Event {
    Event::key(c)
}

fn typed(app: &mut App, text: &str) {
    for c in text.chars() {
        app.update(Event::char(c));
    }
}

fn screen(app: &mut App, w: u16, h: u16) -> String {
    capture(app, w, h)
}

/// A made-up solution of variant `k` by `method`: fixed numbers, so snapshots do not depend
/// on the solvers or the clock.
fn fake_solution(
    method: Method,
    leg: &j2lambert::solve::Leg,
    k: usize,
    converged: bool,
) -> Solution {
    let m = Method::ALL.iter().position(|x| *x == method).unwrap() as f64;
    let iterations = [3, 2, 4, 3][m as usize] + k;
    let miss0 = 2000.0 * (1.0 + k as f64);
    let mut history: Vec<f64> = (0..=iterations)
        .map(|i| miss0 * 10f64.powf(-(i as f64) * (2.5 + 0.5 * m)))
        .collect();
    if !converged {
        history = (0..=iterations).map(|i| miss0 / (1.0 + i as f64)).collect();
    }
    let miss = *history.last().unwrap();
    let kepler_v0 = Vector3::new(7.5, 1.25, 0.01 * (k as f64 + 1.0));
    Solution {
        method,
        branch: leg.branch,
        status: if converged {
            Status::Converged
        } else {
            Status::NotConverged
        },
        converged,
        v0: kepler_v0 + Vector3::new(0.001 * (m + 1.0), -0.002, 0.0005),
        vf: Vector3::new(-3.0, 9.0, 0.1),
        miss_km: miss,
        integration_error_km: 1e-5,
        reached: Some(leg.family()),
        iterations,
        propagations: 2 * iterations + 1,
        verifications: 1,
        stm_propagations: if method == Method::Fast { 1 } else { 0 },
        kepler_solves: iterations,
        seconds: [1.2e-4, 2.9e-4, 3.6e-4, 1.5e-4][m as usize] * (1.0 + leg.revs as f64),
        min_radius_km: 4.0e5,
        impact: false,
        residual_history: history,
        kepler_v0,
        guess_v0: if method.uses_network() {
            kepler_v0 + Vector3::new(0.0008, -0.0019, 0.0004)
        } else {
            kepler_v0
        },
        message: (!converged)
            .then(|| format!("iteration cap of {iterations} reached; best miss {miss:.3e} km")),
        stages: Vec::new(),
        notes: Vec::new(),
    }
}

/// A made-up arc: an ellipse-like curve from r0 towards rf around the origin.
fn fake_arc(r0: &Vector3<f64>, rf: &Vector3<f64>, wobble: f64) -> Vec<[f64; 3]> {
    let (a0, af) = (r0.y.atan2(r0.x), rf.y.atan2(rf.x) + std::f64::consts::TAU);
    let (n0, nf) = (r0.norm(), rf.norm());
    (0..=200)
        .map(|i| {
            let s = i as f64 / 200.0;
            let a = a0 + (af - a0) * s;
            let r = n0 + (nf - n0) * s + wobble * (std::f64::consts::PI * s).sin();
            [r * a.cos(), r * a.sin(), 0.05 * r * (2.0 * a).sin()]
        })
        .collect()
}

/// Injects fake results for every planned leg (the second leg's sn does not converge, the
/// third leg's dnn could not start), fake arcs and a fake benchmark.
fn with_fake_results(app: &mut App) {
    let slots: Vec<_> = app.legs.clone();
    for slot in &slots {
        let Ok(p) = &slot.planned else { continue };
        for &m in Method::ALL {
            let variants = p
                .variants
                .iter()
                .enumerate()
                .map(|(k, leg)| {
                    let solution = if p.index == 2 && m == Method::Dnn && k == 1 {
                        Err(SolveError::Leg(LegError::Invalid {
                            field: "tof",
                            what: "finite and > 0 (s)".into(),
                            value: "NaN".into(),
                        }))
                    } else {
                        Ok(fake_solution(m, leg, k, !(p.index == 1 && m == Method::Sn)))
                    };
                    let ok = solution.as_ref().is_ok_and(|s| s.converged);
                    VariantResult {
                        leg: leg.clone(),
                        solution,
                        dv_departure_km_s: ok.then_some(1.25 + 0.1 * k as f64),
                        dv_arrival_km_s: ok.then_some(2.5 + 0.05 * k as f64),
                        dv_total_km_s: ok.then_some(3.75 + 0.15 * k as f64),
                    }
                })
                .collect();
            app.update(Event::Worker(WorkerMsg::LegMethod {
                job: 0,
                leg_id: slot.id,
                revision: slot.revision,
                result: LegResult {
                    index: p.index,
                    name: p.name.clone(),
                    method: m,
                    variants,
                    links: Default::default(),
                },
            }));
        }
        for (k, leg) in p.variants.iter().enumerate() {
            let set = TrajectorySet {
                body_radius_km: leg.body.radius_km,
                r0: leg.r0,
                rf: leg.rf,
                kepler: fake_arc(&leg.r0, &leg.rf, 60_000.0),
                guess: Some(fake_arc(&leg.r0, &leg.rf, 20_000.0)),
                solution: Some(fake_arc(&leg.r0, &leg.rf, 0.0)),
            };
            app.update(Event::Worker(WorkerMsg::Trajectory {
                job: 0,
                leg_id: slot.id,
                revision: slot.revision,
                variant: k,
                set,
            }));
        }
    }
    let rows: Vec<Row> = (0..=10u32)
        .flat_map(|n| {
            Method::ALL.iter().enumerate().map(move |(k, &m)| Row {
                method: m,
                revs: n,
                branch_kind: j2lambert::bench::BranchKind::Truth,
                cases: 3,
                convergence_ratio: 1.0,
                known_solution_ratio: Some(1.0),
                impact_ratio: 0.0,
                wrong_family_ratio: 0.0,
                impact_time_share: 0.0,
                mean_iterations: [3.0, 4.0, 4.5, 3.0][k] + 0.1 * n as f64 * k as f64,
                mean_propagations: 10.0,
                mean_seconds: [1.0, 2.4, 2.9, 1.2][k] * 1e-4 * (1.0 + n as f64),
                median_seconds: 1e-4,
                p95_seconds: 1e-4,
                seconds_per_iteration: 1e-5,
                median_propagation_equivalents: 4.0,
                mean_propagation_equivalents: 4.0,
                time_over_sn: None,
                time_over_hl: None,
                time_over_sn_both_converged: None,
            })
        })
        .collect();
    app.update(Event::Worker(WorkerMsg::BenchRows { job: 0, rows }));
    app.notice = None;
}

fn solved_app() -> App {
    let mut a = app();
    with_fake_results(&mut a);
    a
}

// ---- snapshots of every screen ---------------------------------------------------------

#[test]
fn snapshot_each_pane_at_80x24() {
    let mut a = solved_app();
    for pane in Pane::ALL {
        a.set_focus(pane);
        insta::assert_snapshot!(
            format!("pane_{}", pane.title().to_lowercase()),
            screen(&mut a, 80, 24)
        );
    }
}

#[test]
fn snapshot_results_of_a_leg_with_a_failed_method() {
    let mut a = solved_app();
    a.leg_sel = 1;
    a.set_focus(Pane::Results);
    a.update(key(KeyCode::Down));
    a.update(key(KeyCode::Down)); // the sn row: not converged
    insta::assert_snapshot!(screen(&mut a, 80, 24));
    // The third leg: 21 variants; the second (N = 1 left) where dnn could not start.
    a.leg_sel = 2;
    a.update(key(KeyCode::Right));
    a.update(key(KeyCode::Up));
    insta::assert_snapshot!("results_dnn_error", screen(&mut a, 80, 24));
}

#[test]
fn snapshot_each_plot() {
    let mut a = solved_app();
    a.set_focus(Pane::Plots);
    for p in PlotKind::ALL {
        a.plot = p;
        insta::assert_snapshot!(format!("plot_{}", p.title()), screen(&mut a, 80, 24));
    }
    let mut fresh = app();
    fresh.set_focus(Pane::Plots);
    fresh.plot = PlotKind::Bench;
    insta::assert_snapshot!("plot_benchmark_not_run", screen(&mut fresh, 80, 24));
}

#[test]
fn snapshot_layouts_by_size() {
    let mut a = solved_app();
    a.set_focus(Pane::Plots);
    a.plot = PlotKind::Trajectory;
    a.set_focus(Pane::Legs);
    insta::assert_snapshot!("wide_160x44", screen(&mut a, 160, 44));
    insta::assert_snapshot!("two_columns_100x30", screen(&mut a, 100, 30));
    insta::assert_snapshot!("minimum_60x20", screen(&mut a, 60, 20));
    insta::assert_snapshot!("too_small_59x20", screen(&mut a, 59, 20));
    insta::assert_snapshot!("too_small_40x10", screen(&mut a, 40, 10));
}

#[test]
fn snapshot_popups() {
    let mut a = solved_app();
    a.update(Event::char('?'));
    insta::assert_snapshot!("help", screen(&mut a, 80, 24));
    a.update(key(KeyCode::Esc));
    assert_eq!(a.popup, None);

    a.update(Event::char('o'));
    typed(&mut a, "tours/saturn.toml");
    insta::assert_snapshot!("open_prompt", screen(&mut a, 80, 24));
    a.update(key(KeyCode::Esc));

    a.update(Event::char('s')); // a shipped scenario: save asks where
    insta::assert_snapshot!("save_as_prompt", screen(&mut a, 80, 24));
    a.update(key(KeyCode::Esc));

    a.update(key(KeyCode::Enter));
    insta::assert_snapshot!("edit_form", screen(&mut a, 80, 24));
}

#[test]
fn snapshot_running_solve_with_spinner_and_progress() {
    let mut a = app();
    a.now = Duration::from_secs(10);
    let effects = a.update(Event::char('R'));
    assert!(matches!(effects.as_slice(), [Effect::Start(..)]));
    a.now = Duration::from_millis(12_400);
    a.ticks = 3;
    a.update(Event::Worker(WorkerMsg::Progress {
        job: 1,
        done: 5,
        total: 16,
        what: "Europa to Io, 2 revolutions by dnn".into(),
    }));
    insta::assert_snapshot!(screen(&mut a, 80, 24));
}

// ---- error states ----------------------------------------------------------------------

#[test]
fn snapshot_bad_field_in_the_edit_form() {
    let mut a = solved_app();
    a.update(key(KeyCode::Enter));
    for _ in 0..4 {
        a.update(key(KeyCode::Down));
    }
    a.update(Event::ctrl('u'));
    typed(&mut a, "3 weeks");
    a.update(key(KeyCode::Enter));
    insta::assert_snapshot!(screen(&mut a, 80, 24));
    a.update(Event::ctrl('s'));
    assert!(
        matches!(a.popup, Some(Popup::Edit(_))),
        "a refused field blocks apply"
    );
    a.update(key(KeyCode::Esc));
    assert_eq!(a.scenario, jovian().scenario, "nothing changed");
}

#[test]
fn snapshot_unsolvable_edit_then_applied_anyway() {
    let mut a = solved_app();
    a.update(key(KeyCode::Enter));
    a.update(key(KeyCode::Down)); // departure
    a.update(Event::ctrl('u'));
    typed(&mut a, "{ moon = \"Titan\" }"); // parses, but Jupiter has no Titan
    a.update(Event::ctrl('s'));
    insta::assert_snapshot!("edit_plan_error", screen(&mut a, 80, 24));
    a.update(Event::ctrl('s'));
    assert_eq!(a.popup, None);
    assert!(a.dirty);
    assert!(a.legs[0].planned.is_err());
    assert!(a.legs[1].planned.is_err(), "the next leg departs from it");
    // The old results are kept, marked stale.
    assert!(a.is_stale(&a.legs[0].clone()));
    assert_eq!(a.results[&a.legs[0].id].by_method.len(), 4);
    insta::assert_snapshot!("legs_with_errors", screen(&mut a, 80, 24));
    a.set_focus(Pane::Results);
    insta::assert_snapshot!("results_stale", screen(&mut a, 80, 24));
    a.update(Event::char('r'));
    assert_eq!(a.notice.as_ref().unwrap().level, Level::Error);
    assert!(a.running.is_none(), "a leg with errors is not solved");
}

#[test]
fn snapshot_file_that_fails_to_open_changes_nothing() {
    let mut a = solved_app();
    let before = a.results.clone();
    let bad = "name = \"x\"\nbody = \"jupiter\"\n[[legs]]\nname = 3\n[solver]\ncolour = 1\n";
    let err = Scenario::parse(bad, "tours/bad.toml")
        .unwrap_err()
        .to_string();
    a.update(Event::Opened("tours/bad.toml".into(), Err(err)));
    insta::assert_snapshot!(screen(&mut a, 80, 24));
    a.update(Event::char('z'));
    assert!(
        matches!(a.popup, Some(Popup::Error { .. })),
        "z does nothing"
    );
    a.update(key(KeyCode::Esc));
    assert_eq!(a.popup, None);
    assert_eq!(a.scenario, jovian().scenario);
    assert_eq!(a.results, before, "nothing solved is lost");
}

#[test]
fn snapshot_scenario_with_a_rejected_leg() {
    let text = JOVIAN_LEGS.replacen("tof = \"6.6 d\"", "tof = \"6.6 fortnights\"", 1);
    let loaded = Scenario::parse(&text, "tours/jovian-typo.toml").unwrap();
    assert_eq!(loaded.issues.len(), 1);
    let mut a = App::new(
        library(),
        Theme::default(),
        loaded,
        Source::File("tours/jovian-typo.toml".into()),
    );
    a.leg_sel = 1;
    insta::assert_snapshot!(screen(&mut a, 80, 24));
}

#[test]
fn snapshot_save_error() {
    let mut a = solved_app();
    a.update(Event::Saved(
        "/read-only/jovian.toml".into(),
        Err("cannot write scenario /read-only/jovian.toml: Permission denied (os error 13)".into()),
    ));
    insta::assert_snapshot!(screen(&mut a, 80, 24));
}

// ---- colours ---------------------------------------------------------------------------

fn colours(theme: Theme) -> Vec<Color> {
    let mut a = solved_app();
    a.theme = theme;
    let mut out = Vec::new();
    for (pane, plot) in [
        (Pane::Legs, PlotKind::Residual),
        (Pane::Plots, PlotKind::Trajectory),
        (Pane::Plots, PlotKind::Bench),
    ] {
        a.set_focus(pane);
        a.plot = plot;
        let mut t = Terminal::new(TestBackend::new(160, 44)).unwrap();
        t.draw(|f| {
            j2lambert::tui::ui::draw(f, &a);
        })
        .unwrap();
        for c in t.backend().buffer().content() {
            out.push(c.fg);
            out.push(c.bg);
        }
    }
    out
}

#[test]
fn no_color_draws_without_colours_and_ansi_without_rgb() {
    let mono = colours(Theme {
        palette: Palette::Mono,
    });
    assert!(
        mono.iter().all(|c| *c == Color::Reset),
        "NO_COLOR: no colour at all"
    );
    let ansi = colours(Theme {
        palette: Palette::Ansi,
    });
    assert!(ansi.iter().any(|c| *c != Color::Reset));
    assert!(
        !ansi
            .iter()
            .any(|c| matches!(c, Color::Rgb(..) | Color::Indexed(_)))
    );
    let rgb = colours(Theme {
        palette: Palette::TrueColor,
    });
    assert!(rgb.iter().any(|c| matches!(c, Color::Rgb(..))));
}

// ---- legs: add, duplicate, delete, reorder; body ---------------------------------------

#[test]
fn results_follow_their_leg_through_reorder_duplicate_and_delete() {
    let mut a = solved_app();
    let ids: Vec<u64> = a.legs.iter().map(|l| l.id).collect();
    a.leg_sel = 3;
    a.update(Event::char('K')); // move the last leg up
    assert_eq!(a.leg_sel, 2);
    assert_eq!(a.legs[2].id, ids[3]);
    assert_eq!(
        a.scenario.legs[2].name,
        "Callisto to Ganymede, 10 revolutions"
    );
    assert!(a.results.contains_key(&ids[3]) && a.results.contains_key(&ids[2]));
    assert!(
        a.is_stale(&a.legs[2].clone()),
        "a moved leg departs from another point"
    );
    a.update(Event::char('J'));
    assert_eq!(a.legs[3].id, ids[3]);

    a.leg_sel = 0;
    a.update(Event::char('d'));
    assert_eq!(a.legs.len(), 5);
    assert_eq!(a.leg_sel, 1);
    assert_eq!(a.scenario.legs[1].name, "Ganymede to Europa copy");
    assert!(
        !a.results.contains_key(&a.legs[1].id),
        "a copy has no results yet"
    );

    a.update(Event::char('x'));
    assert_eq!(a.legs.len(), 5, "x once only asks");
    assert_eq!(a.notice.as_ref().unwrap().level, Level::Warn);
    a.update(Event::char('x'));
    assert_eq!(a.legs.len(), 4);
    assert_eq!(
        a.legs.iter().map(|l| l.id).collect::<Vec<_>>(),
        ids,
        "back to the original legs"
    );

    a.leg_sel = 3;
    a.update(Event::char('a'));
    assert_eq!(a.legs.len(), 5);
    assert_eq!(a.scenario.legs[4].name, "new leg");
    assert!(a.legs[4].planned.is_ok(), "{:?}", a.legs[4].planned);
    assert!(a.dirty);
    a.update(Event::char('q'));
    assert!(!a.should_quit, "unsaved changes: q asks first");
    assert!(matches!(a.popup, Some(Popup::Confirm { .. })));
    a.update(Event::char('y'));
    assert!(a.should_quit);
}

#[test]
fn picking_a_body_replans_every_leg() {
    let mut a = solved_app();
    a.set_focus(Pane::Bodies);
    a.update(key(KeyCode::Down)); // earth
    a.update(key(KeyCode::Enter));
    assert_eq!(a.body.as_ref().unwrap().name, "jupiter", "Enter only asks");
    assert!(matches!(a.popup, Some(Popup::Confirm { .. })));
    a.update(Event::char('y'));
    assert_eq!(a.body.as_ref().unwrap().name, "earth");
    assert!(
        a.legs.iter().all(|l| l.planned.is_err()),
        "Jupiter's moons are not Earth's"
    );
    assert_eq!(a.results.len(), 4, "results are kept (stale)");
    insta::assert_snapshot!(screen(&mut a, 80, 24));
}

// ---- the event loop, end to end --------------------------------------------------------

/// A scripted user: keys and resizes in order; `Wait` lets the real worker's messages through
/// until no job runs.
enum Step {
    Ev(Event),
    Wait,
}

struct Script {
    steps: std::collections::VecDeque<Step>,
    worker: Receiver<Event>,
}

impl EventSource for Script {
    fn next_event(&mut self, app: &App) -> Option<Event> {
        loop {
            match self.steps.front()? {
                Step::Wait if app.running.is_none() => {
                    self.steps.pop_front();
                }
                Step::Wait => {
                    return self.worker.recv_timeout(Duration::from_secs(120)).ok();
                }
                Step::Ev(_) => {
                    let Some(Step::Ev(e)) = self.steps.pop_front() else {
                        unreachable!()
                    };
                    return Some(e);
                }
            }
        }
    }
}

fn keys(s: &str) -> Vec<Step> {
    s.chars().map(|c| Step::Ev(Event::char(c))).collect()
}

#[test]
fn event_loop_open_edit_solve_cancel_resize_save_quit() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("tour.toml");
    std::fs::write(&path, JOVIAN_LEGS).unwrap();

    let lib = library();
    let (tx, rx) = channel();
    let mut worker = spawn_worker(lib.clone(), tx);
    let mut a = App::new(
        lib,
        Theme::default(),
        jovian(),
        Source::Shipped("jovian-tour".into()),
    );
    let mut term = Terminal::new(TestBackend::new(80, 24)).unwrap();

    let ctrl = |c| {
        Step::Ev(Event::Key(KeyEvent::new(
            KeyCode::Char(c),
            KeyModifiers::CONTROL,
        )))
    };
    let k = |c| Step::Ev(Event::key(c));
    let mut steps: Vec<Step> = vec![Step::Ev(Event::char('o')), ctrl('u')];
    steps.extend(keys(path.to_str().unwrap()));
    steps.push(k(KeyCode::Enter)); // open
    steps.push(k(KeyCode::Enter)); // edit leg 1
    steps.extend((0..4).map(|_| k(KeyCode::Down))); // tof
    steps.push(ctrl('u'));
    steps.extend(keys("3 d"));
    steps.push(ctrl('s')); // apply
    steps.push(Step::Ev(Event::char('r'))); // solve leg 1
    steps.push(Step::Wait);
    steps.push(Step::Ev(Event::char('R'))); // the tour ...
    steps.push(k(KeyCode::Esc)); // ... cancelled at once
    steps.push(Step::Wait);
    steps.push(Step::Ev(Event::Resize(100, 30)));
    steps.push(Step::Ev(Event::Resize(50, 16)));
    steps.push(Step::Ev(Event::Resize(80, 24)));
    steps.push(Step::Ev(Event::char('s'))); // save back to the file
    steps.push(Step::Ev(Event::char('q')));
    let mut script = Script {
        steps: steps.into(),
        worker: rx,
    };

    let clock = || Duration::from_secs(1);
    run_loop(
        &mut term,
        &mut a,
        &mut script,
        &mut Runner {
            worker: &mut worker,
        },
        &clock,
    )
    .unwrap();

    assert!(a.should_quit);
    assert_eq!(a.source, Source::File(path.clone()));
    assert!(!a.dirty, "saved");
    assert_eq!(
        a.scenario.legs[0].tof.as_ref().unwrap().seconds,
        3.0 * 86400.0
    );
    // Leg 1 solved by every method, converged, with its Δv and arcs; kept through the
    // cancelled tour.
    let r = &a.results[&a.legs[0].id];
    assert_eq!(r.by_method.len(), 4);
    assert!(!a.is_stale(&a.legs[0].clone()));
    for m in &r.by_method {
        let v = &m.variants[0];
        assert!(v.converged(), "{:?}", v.solution);
        assert!(v.dv_total_km_s.unwrap() > 0.0);
    }
    assert!(r.trajectories.contains_key(&0));
    assert!(a.running.is_none());
    assert_eq!(a.size, (80, 24));
    // The saved file loads back with the edit.
    let back = Scenario::load(&path).unwrap();
    assert_eq!(back.scenario, a.scenario);

    // The last frame drawn before quitting: the Legs pane after the save.
    let text = buffer_text(term.backend().buffer());
    assert!(text.contains("Legs"), "{text}");
    assert!(text.contains("saved"), "{text}");
    assert!(text.contains("1✓"), "one variant, converged: {text}");
}

#[test]
fn event_loop_cancel_keeps_what_was_solved_and_resize_redraws() {
    let lib = library();
    let (tx, rx) = channel();
    let mut worker = spawn_worker(lib.clone(), tx);
    let mut a = App::new(
        lib,
        Theme::default(),
        jovian(),
        Source::Shipped("jovian-tour".into()),
    );
    let mut term = Terminal::new(TestBackend::new(80, 24)).unwrap();
    let mut script = Script {
        steps: vec![
            Step::Ev(Event::char('R')),
            Step::Ev(Event::key(KeyCode::Esc)),
            Step::Wait,
            Step::Ev(Event::Resize(50, 16)),
        ]
        .into(),
        worker: rx,
    };
    let clock = || Duration::from_secs(1);
    run_loop(
        &mut term,
        &mut a,
        &mut script,
        &mut Runner {
            worker: &mut worker,
        },
        &clock,
    )
    .unwrap();
    let n = a.legs.len() * Method::ALL.len();
    let done: usize = a.results.values().map(|r| r.by_method.len()).sum();
    assert!(done < n, "cancelled before the end ({done} of {n})");
    let notice = a.notice.clone().unwrap();
    assert!(notice.text.contains("cancelled"), "{notice:?}");
    assert_eq!(term.backend().buffer().area.width, 50);
    let text = buffer_text(term.backend().buffer());
    assert!(text.contains("terminal too small"), "{text}");
}

// ---- the binary ------------------------------------------------------------------------

#[test]
fn capture_command_prints_the_main_screen_after_solving_the_first_leg() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_j2lambert"))
        .args(["tui", "--capture", "100x30"])
        .env("J2LAMBERT_HOME", tempfile::tempdir().unwrap().path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text.lines().count(), 30);
    assert!(text.lines().all(|l| l.chars().count() <= 100));
    for want in [
        "Legs",
        "Results",
        "Ganymede 2:1 resona",
        "fast",
        "hl",
        "1✓",
        "Whole tour",
    ] {
        assert!(text.contains(want), "{want} missing:\n{text}");
    }
}

#[test]
fn without_a_terminal_the_default_command_prints_help_and_tui_says_why() {
    let bin = env!("CARGO_BIN_EXE_j2lambert");
    let out = std::process::Command::new(bin).output().unwrap();
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("Usage"));
    let out = std::process::Command::new(bin).arg("tui").output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("needs a terminal"));
    let out = std::process::Command::new(bin)
        .args(["tui", "--capture", "100by30"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("WIDTHxHEIGHT"));
}

#[test]
fn a_solver_failure_is_shown_and_the_app_goes_on() {
    let mut a = solved_app();
    let before = a.results.clone();
    a.update(Event::char('r'));
    a.update(Event::Worker(WorkerMsg::Failed {
        job: 1,
        message: "panicked at src/solve/sn.rs:1:1:\nindex out of bounds".into(),
    }));
    a.update(Event::Worker(WorkerMsg::Finished {
        job: 1,
        cancelled: true,
        seconds: 0.25,
    }));
    assert!(a.running.is_none());
    assert!(a.redraw_all);
    assert_eq!(a.results, before);
    insta::assert_snapshot!(screen(&mut a, 80, 24));
}

// ---- the Fig. 3 view (`tui --forms FILE`) ----------------------------------------------

/// A small forms report as `j2lambert forms --train-epochs 6 --json` writes it: three forms,
/// six epochs, validation MSEs from 0.8 down to 2e-5; S_dv1-Sph has a NaN (written as null)
/// at epoch 3 and a zero at epoch 5, which a log plot cannot show.
fn forms_json() -> serde_json::Value {
    let curve = |start: f64, ratio: f64, holes: &[usize]| -> Vec<serde_json::Value> {
        (1..=6)
            .map(|e| {
                let v = start * ratio.powi(e - 1);
                let val = if holes.contains(&(e as usize)) {
                    if e == 3 {
                        serde_json::Value::Null
                    } else {
                        serde_json::json!(0.0)
                    }
                } else {
                    serde_json::json!(v)
                };
                serde_json::json!({"epoch": e, "train_mse": v * 1.2, "validation_mse": val})
            })
            .collect()
    };
    serde_json::json!({
        "body": {"name": "jupiter", "radius_km": 71492.0},
        "count": 500,
        "used": 500,
        "training": {
            "batch": 64,
            "forms": [
                {"form": "S_v-Car", "best_epoch": 6, "history": curve(0.8, 0.5, &[])},
                {"form": "S_dv1-Sph", "best_epoch": 6, "history": curve(0.05, 0.3, &[3, 5])},
                {"form": "S_dv2-Sph", "best_epoch": 6, "history": curve(0.01, 0.2, &[])},
            ],
        },
    })
}

fn write_forms(dir: &tempfile::TempDir, name: &str, text: &str) -> std::path::PathBuf {
    let path = dir.path().join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn fig3_file_gives_one_series_per_form_without_the_unplottable_points() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_forms(&dir, "forms.json", &forms_json().to_string());
    let d = fig3::load(&path).unwrap();
    assert_eq!(d.body.as_deref(), Some("jupiter"));
    assert_eq!((d.count, d.used), (Some(500), Some(500)));
    let names: Vec<&str> = d.forms.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["S_v-Car", "S_dv1-Sph", "S_dv2-Sph"]);
    assert_eq!(d.epochs(), 6);
    assert_eq!(d.forms[0].validation.len(), 6);
    assert_eq!(d.forms[0].validation[0], (1.0, 0.8));
    assert_eq!(d.forms[0].validation[5], (6.0, 0.8 * 0.5f64.powi(5)));
    // Epochs 3 (null) and 5 (zero) are left out of the log plot; the training curve is whole.
    let epochs: Vec<f64> = d.forms[1].validation.iter().map(|p| p.0).collect();
    assert_eq!(epochs, [1.0, 2.0, 4.0, 6.0]);
    assert_eq!(d.forms[1].train.len(), 6);
    assert_eq!(d.forms[2].best_epoch, Some(6));
}

#[test]
fn fig3_bad_files_are_errors_that_name_the_file_and_say_what_is_missing() {
    let dir = tempfile::tempdir().unwrap();
    let mut no_training = forms_json();
    no_training["training"] = serde_json::Value::Null;
    let mut no_history = forms_json();
    no_history["training"]["forms"][1]
        .as_object_mut()
        .unwrap()
        .remove("history");
    let mut text_mse = forms_json();
    text_mse["training"]["forms"][0]["history"][2]["validation_mse"] = "small".into();
    let cases = [
        (
            "untrained.json",
            no_training.to_string(),
            "no training curves",
        ),
        (
            "nohistory.json",
            no_history.to_string(),
            "training.forms[1].history",
        ),
        (
            "text.json",
            text_mse.to_string(),
            "validation_mse\" is not a number",
        ),
        ("garbage.json", "this is { not json".into(), "not JSON"),
        ("list.json", "[1, 2]".into(), "expected a JSON object"),
        (
            "empty.json",
            r#"{"training": {"forms": []}}"#.into(),
            "empty",
        ),
    ];
    for (name, text, want) in cases {
        let path = write_forms(&dir, name, &text);
        let e = fig3::load(&path).unwrap_err().to_string();
        assert!(e.contains(&path.display().to_string()), "{name}: {e}");
        assert!(e.contains(want), "{name}: want {want:?} in {e}");
    }
    let missing = dir.path().join("missing.json");
    let e = fig3::load(&missing).unwrap_err().to_string();
    assert!(
        e.contains(&missing.display().to_string()) && e.contains("cannot read"),
        "{e}"
    );
}

#[test]
fn fig3_decade_ticks_are_evenly_spaced_and_cover_the_data() {
    use j2lambert::tui::ui::plots::decade_ticks;
    // 2e-5 .. 0.8: decades -5 ..= 0, every decade labelled when there is room.
    let (b, t) = decade_ticks(2e-5f64.log10(), 0.8f64.log10(), 10);
    assert_eq!(b, [-5.0, 0.0]);
    assert_eq!(t, [-5.0, -4.0, -3.0, -2.0, -1.0, 0.0]);
    // Little room: every other decade, the top bound moved up to keep the spacing even.
    let (b, t) = decade_ticks(-5.3, -0.2, 3);
    assert_eq!(b, [-6.0, 0.0]);
    assert_eq!(t, [-6.0, -3.0, 0.0]);
    // One value: one decade around it.
    let (b, t) = decade_ticks(-2.5, -2.5, 5);
    assert_eq!((b, t), ([-3.0, -2.0], vec![-3.0, -2.0]));
}

#[test]
fn fig3_event_loop_toggles_the_curves_resizes_and_quits() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_forms(&dir, "forms.json", &forms_json().to_string());
    let mut view = Fig3View::new(fig3::load(&path).unwrap(), Theme::default());
    let mut term = Terminal::new(TestBackend::new(100, 30)).unwrap();
    let text = |term: &Terminal<TestBackend>| buffer_text(term.backend().buffer());
    fig3_run::run_loop(&mut term, &mut view, [Event::char('x')]).unwrap();
    assert!(!view.should_quit);
    assert!(text(&term).contains("Fig. 3: validation MSE per epoch"));
    fig3_run::run_loop(
        &mut term,
        &mut view,
        [Event::char('t'), Event::Resize(70, 20), Event::Tick],
    )
    .unwrap();
    assert_eq!(view.curve, Curve::Train);
    assert_eq!(term.backend().buffer().area.width, 70);
    let t = text(&term);
    assert!(t.contains("Fig. 3: training MSE per epoch"), "{t}");
    assert!(t.contains("t validation curves"), "{t}");
    assert_eq!(t.lines().count(), 20);
    fig3_run::run_loop(
        &mut term,
        &mut view,
        [Event::key(KeyCode::Esc), Event::char('t')],
    )
    .unwrap();
    assert!(view.should_quit);
    assert_eq!(view.curve, Curve::Train, "nothing is read after the quit");
    let mut view = Fig3View::new(view.data, Theme::default());
    view.update(&Event::char('q'));
    assert!(view.should_quit);
}

#[test]
fn fig3_capture_at_100x30() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_forms(&dir, "forms.json", &forms_json().to_string());
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_j2lambert"))
        .args([
            "tui",
            "--forms",
            path.to_str().unwrap(),
            "--capture",
            "100x30",
        ])
        .env("J2LAMBERT_HOME", dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text.lines().count(), 30);
    assert!(text.lines().all(|l| l.chars().count() <= 100));
    for want in [
        "Fig. 3: validation MSE per epoch, 3 forms, jupiter, 500 samples",
        "S_v-Car",
        "S_dv1-Sph",
        "S_dv2-Sph",
        "1e0",
        "1e-5",
        "epoch",
        "q/Esc",
        "2 epochs not plotted",
    ] {
        assert!(text.contains(want), "{want} missing:\n{text}");
    }
    insta::assert_snapshot!(text);
}

#[test]
fn fig3_narrow_and_tiny_screens_still_draw() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_forms(&dir, "forms.json", &forms_json().to_string());
    let view = Fig3View::new(fig3::load(&path).unwrap(), Theme::default());
    let narrow = fig3_run::capture(&view, 44, 14);
    assert!(
        narrow.contains("S_dv2-Sph") && narrow.contains("epoch"),
        "{narrow}"
    );
    let tiny = fig3_run::capture(&view, 20, 5);
    assert!(tiny.contains("too small"), "{tiny}");
    let mut all_nan = forms_json();
    for f in all_nan["training"]["forms"].as_array_mut().unwrap() {
        for h in f["history"].as_array_mut().unwrap() {
            h["validation_mse"] = serde_json::Value::Null;
        }
    }
    let d = fig3::Fig3Data::from_json(&all_nan).unwrap();
    let empty = fig3_run::capture(&Fig3View::new(d, Theme::default()), 80, 24);
    assert!(
        empty.contains("no finite positive validation MSE"),
        "{empty}"
    );
    // Data built by hand, not read from a file, may hold what a log plot cannot show.
    let mut odd = fig3::Fig3Data::from_json(&forms_json()).unwrap();
    odd.forms[0].validation = vec![
        (1.0, 0.0),
        (2.0, -1.0),
        (3.0, f64::NAN),
        (4.0, f64::INFINITY),
        (f64::NAN, 0.5),
        (5.0, 2e-3),
    ];
    odd.forms.truncate(1);
    let shown = fig3_run::capture(&Fig3View::new(odd, Theme::default()), 80, 24);
    assert!(shown.contains("1e-3") && shown.contains("1e-2"), "{shown}");
}

// ---- the key table ---------------------------------------------------------------------

#[test]
fn the_readme_key_table_is_the_key_table() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md"))
        .expect("README.md");
    let table = j2lambert::tui::keys::markdown_table();
    let whole = readme.find(&table).is_some_and(|at| {
        // The whole table, with no stale row before or after it.
        readme[..at].ends_with("\n\n") && !readme[at + table.len()..].starts_with('|')
    });
    assert!(
        whole,
        "README.md's key table (its TUI section) must be the one src/tui/keys.rs renders:\n\n{table}"
    );
}

#[test]
fn keys_cycle_panes_and_plots_move_and_delete_legs_and_close_popups() {
    let mut a = app();
    assert_eq!(a.focus, Pane::Legs);
    let focus = |a: &mut App, ev: KeyCode| {
        (0..5)
            .map(|_| {
                a.update(key(ev));
                a.focus
            })
            .collect::<Vec<_>>()
    };
    use Pane::{Bodies, Legs, Plots, Results};
    assert_eq!(
        focus(&mut a, KeyCode::Tab),
        [Results, Plots, Bodies, Legs, Results]
    );
    assert_eq!(
        focus(&mut a, KeyCode::BackTab),
        [Legs, Bodies, Plots, Results, Legs]
    );
    for (c, p) in ['1', '2', '3', '4'].into_iter().zip(Pane::ALL) {
        a.update(Event::char(c));
        assert_eq!(a.focus, p);
    }

    // Plots: → l p forward, ← h back, wrapping; ↑↓ step the variant.
    assert_eq!(a.focus, Plots);
    let mut plots = Vec::new();
    for ev in [
        key(KeyCode::Right),
        Event::char('p'),
        Event::char('l'),
        key(KeyCode::Left),
        Event::char('h'),
    ] {
        a.update(ev);
        plots.push(a.plot);
    }
    use PlotKind::{Bench, Residual, Trajectory};
    assert_eq!(plots, [Trajectory, Bench, Residual, Bench, Trajectory]);
    a.leg_sel = 2; // every revolution count: many variants
    let n = a.variant_count();
    assert!(n > 2, "{n}");
    a.update(key(KeyCode::Down));
    assert_eq!(a.variant_sel, 1);
    a.update(Event::char('k'));
    a.update(Event::char('k'));
    assert_eq!(a.variant_sel, n - 1);

    // Legs: Shift-↑ / Shift-↓ move the leg; in Results Shift-↑ is a plain ↑.
    a.update(Event::char('2'));
    a.leg_sel = 1;
    let name = a.legs[1].name.clone();
    let shifted = |c| Event::Key(KeyEvent::new(c, KeyModifiers::SHIFT));
    a.update(shifted(KeyCode::Up));
    assert_eq!((a.leg_sel, a.legs[0].name.as_str()), (0, name.as_str()));
    a.update(shifted(KeyCode::Down));
    assert_eq!((a.leg_sel, a.legs[1].name.as_str()), (1, name.as_str()));
    a.update(Event::char('3'));
    a.method_sel = 2;
    a.update(shifted(KeyCode::Up));
    assert_eq!(a.method_sel, 1);
    assert_eq!(a.legs[1].name, name);

    // x then Delete deletes; a key in between disarms the x.
    a.update(Event::char('2'));
    let n = a.legs.len();
    a.update(Event::char('x'));
    a.update(key(KeyCode::Delete));
    assert_eq!(a.legs.len(), n - 1);
    a.update(Event::char('x'));
    a.update(Event::char('j'));
    a.update(Event::char('x'));
    assert_eq!(a.legs.len(), n - 1);
    a.update(key(KeyCode::Esc));

    // The help closes on Esc, ?, q and Enter, and other keys do nothing while it is open.
    for k in [
        KeyCode::Esc,
        KeyCode::Char('?'),
        KeyCode::Char('q'),
        KeyCode::Enter,
    ] {
        a.update(Event::char('?'));
        assert_eq!(a.popup, Some(Popup::Help));
        a.update(key(k));
        assert_eq!(a.popup, None, "{k:?}");
    }
    assert!(!a.should_quit);
    a.update(Event::char('?'));
    let effects = a.update(Event::char('r'));
    assert!(effects.is_empty() && a.running.is_none());
    assert_eq!(a.popup, Some(Popup::Help));
    a.update(key(KeyCode::Esc));

    // An error closes on Esc or Enter only; other keys do nothing (the popup stays);
    // Ctrl-C quits from any popup when nothing is unsaved.
    a.popup = Some(Popup::Error {
        title: "t".into(),
        text: "x".into(),
    });
    let effects = a.update(Event::char('r'));
    assert!(effects.is_empty() && a.running.is_none());
    assert!(matches!(a.popup, Some(Popup::Error { .. })));
    a.update(key(KeyCode::Enter));
    assert!(a.popup.is_none());
    a.dirty = false;
    a.update(Event::char('o'));
    let effects = a.update(Event::ctrl('c'));
    assert!(a.should_quit && matches!(effects[..], [Effect::Cancel, Effect::Quit]));
}

/// The Results pane's conv column says what the verified arc is, in `run`'s words.
#[test]
fn results_say_impact_and_wrong_family_in_the_conv_column() {
    let mut a = solved_app();
    a.leg_sel = 0;
    let id = a.legs[0].id;
    let res = a.results.get_mut(&id).unwrap();
    for (r, status) in res
        .by_method
        .iter_mut()
        .zip([Status::Impact, Status::WrongFamily])
    {
        let s = r.variants[0].solution.as_mut().unwrap();
        s.status = status;
        s.converged = false;
    }
    a.set_focus(Pane::Results);
    let text = screen(&mut a, 100, 30);
    let row = |m: &str| {
        text.lines()
            .find(|l| l.contains(&format!("│{m} ")))
            .unwrap_or_else(|| panic!("no {m} row in\n{text}"))
            .to_string()
    };
    assert!(row("fast").contains(" imp "), "{text}");
    assert!(row("dnn").contains(" fam "), "{text}");
    assert!(row("sn").contains(" yes "), "{text}");
}

// ---- keys that must not destroy or swallow -------------------------------------------

#[test]
fn an_error_popup_takes_only_its_own_keys_and_passes_nothing_through() {
    let mut a = solved_app();
    let before = (a.scenario.clone(), a.results.clone());
    a.update(Event::Opened(
        "tours/missing.toml".into(),
        Err("no scenario 'tours/missing.toml'".into()),
    ));
    for c in [
        'a', 's', 'r', 'R', 'x', 'x', 'd', 'q', 'b', 'u', 'n', 'o', ' ',
    ] {
        let effects = a.update(Event::char(c));
        assert!(effects.is_empty(), "{c}: {effects:?}");
        assert!(
            matches!(a.popup, Some(Popup::Error { .. })),
            "{c} closed it"
        );
    }
    a.update(key(KeyCode::Tab));
    a.update(key(KeyCode::Down));
    assert!(matches!(a.popup, Some(Popup::Error { .. })));
    assert!(!a.dirty && a.running.is_none() && !a.should_quit);
    assert_eq!((a.scenario.clone(), a.results.clone()), before);
    // Its own key closes it and does nothing else; the next key is a command again.
    let effects = a.update(key(KeyCode::Enter));
    assert!(effects.is_empty() && a.popup.is_none());
    assert_eq!(a.scenario, before.0, "Enter did not edit a leg");
    a.update(Event::char('a'));
    assert_eq!(a.legs.len(), 5);
}

#[test]
fn ctrl_c_with_unsaved_changes_asks_like_q() {
    let mut a = app();
    let effects = a.update(Event::ctrl('c'));
    assert!(a.should_quit, "nothing unsaved: quits at once");
    assert!(matches!(effects[..], [Effect::Cancel, Effect::Quit]));

    let mut a = app();
    a.update(Event::char('a'));
    assert!(a.dirty);
    for no in [Event::char('n'), key(KeyCode::Esc)] {
        let effects = a.update(Event::ctrl('c'));
        assert!(effects.is_empty() && !a.should_quit);
        assert!(matches!(a.popup, Some(Popup::Confirm { .. })));
        a.update(Event::char('r')); // not its key: nothing
        assert!(a.running.is_none() && a.popup.is_some());
        a.update(no);
        assert!(!a.should_quit && a.popup.is_none());
    }
    // From inside another popup too; a second Ctrl-C answers yes.
    a.update(key(KeyCode::Enter)); // the edit form
    a.update(Event::ctrl('c'));
    assert!(matches!(a.popup, Some(Popup::Confirm { .. })) && !a.should_quit);
    let effects = a.update(Event::ctrl('c'));
    assert!(a.should_quit && matches!(effects[..], [Effect::Cancel, Effect::Quit]));
    let mut b = app();
    b.update(Event::char('a'));
    b.update(Event::char('q'));
    b.update(Event::char('y'));
    assert!(b.should_quit);
}

#[test]
fn switching_the_body_asks_first_and_undo_switches_back() {
    let mut a = solved_app();
    a.set_focus(Pane::Bodies);
    a.update(key(KeyCode::Down));
    a.update(key(KeyCode::Enter));
    let Some(Popup::Confirm { title, .. }) = &a.popup else {
        panic!("{:?}", a.popup)
    };
    assert!(title.contains("earth"), "{title}");
    a.update(key(KeyCode::Esc));
    assert_eq!(a.body.as_ref().unwrap().name, "jupiter");
    assert!(!a.dirty);
    a.update(key(KeyCode::Enter));
    a.update(Event::char('y'));
    assert_eq!(a.body.as_ref().unwrap().name, "earth");
    a.update(Event::char('u'));
    assert_eq!(a.body.as_ref().unwrap().name, "jupiter");
    assert!(a.legs.iter().all(|l| l.planned.is_ok()));
    assert!(!a.dirty, "back to the file as loaded");
    assert!(
        a.legs.iter().all(|l| !a.is_stale(l)),
        "the old results fit the old body again"
    );
}

#[test]
fn undo_and_redo_every_edit_a_hundred_deep() {
    let mut a = solved_app();
    let original = a.scenario.clone();
    let ids: Vec<u64> = a.legs.iter().map(|l| l.id).collect();
    // Delete leg 2 (and its results), then undo: it is back, with its id and results.
    a.leg_sel = 1;
    a.update(Event::char('x'));
    a.update(Event::char('x'));
    assert_eq!(a.legs.len(), 3);
    a.update(Event::char('u'));
    assert_eq!(a.legs.len(), 4);
    assert_eq!(a.scenario, original);
    assert_eq!(a.legs.iter().map(|l| l.id).collect::<Vec<_>>(), ids);
    assert!(a.results.contains_key(&ids[1]));
    assert!(a.legs.iter().all(|l| !a.is_stale(l)));
    assert!(!a.dirty);
    a.update(Event::ctrl('r'));
    assert_eq!(a.legs.len(), 3);
    assert!(a.dirty);
    a.update(Event::char('u'));

    // Rename, edit, move, add: each undone in turn.
    a.update(Event::char('n'));
    a.update(Event::ctrl('u'));
    typed(&mut a, "Renamed tour");
    a.update(key(KeyCode::Enter));
    assert_eq!(a.scenario.name, "Renamed tour");
    a.leg_sel = 0;
    a.update(key(KeyCode::Enter));
    for _ in 0..4 {
        a.update(key(KeyCode::Down));
    }
    a.update(Event::ctrl('u'));
    typed(&mut a, "3 d");
    a.update(Event::ctrl('s'));
    assert_eq!(
        a.scenario.legs[0].tof.as_ref().unwrap().seconds,
        3.0 * 86400.0
    );
    a.update(Event::char('J'));
    a.update(Event::char('d'));
    assert_eq!(a.legs.len(), 5);
    for _ in 0..4 {
        a.update(Event::char('u'));
    }
    assert_eq!(a.scenario, original);
    assert!(!a.dirty);
    a.update(Event::char('u'));
    assert_eq!(a.notice.as_ref().unwrap().text, "nothing to undo");

    // 120 edits, all undone.
    for _ in 0..120 {
        a.update(Event::char('a'));
    }
    assert_eq!(a.legs.len(), 124);
    for _ in 0..120 {
        a.update(Event::char('u'));
    }
    assert_eq!(a.scenario, original);
    assert_eq!(a.legs.iter().map(|l| l.id).collect::<Vec<_>>(), ids);
}

/// Runs `steps` through the real run loop and runner (file effects and all).
fn drive(a: &mut App, steps: Vec<Step>) -> Terminal<TestBackend> {
    let (tx, rx) = channel();
    let mut worker = spawn_worker(library(), tx);
    let mut term = Terminal::new(TestBackend::new(100, 30)).unwrap();
    let mut script = Script {
        steps: steps.into(),
        worker: rx,
    };
    run_loop(
        &mut term,
        a,
        &mut script,
        &mut Runner {
            worker: &mut worker,
        },
        &|| Duration::from_secs(1),
    )
    .unwrap();
    term
}

fn ev(e: Event) -> Step {
    Step::Ev(e)
}

#[test]
fn open_accepts_a_shipped_name_and_tab_completes_it() {
    let mut a = app();
    let mut steps = vec![ev(Event::char('o')), ev(Event::ctrl('u'))];
    steps.extend(keys("saturn-ti"));
    steps.push(ev(key(KeyCode::Tab)));
    let term = drive(&mut a, steps);
    let Some(Popup::Prompt(p)) = &a.popup else {
        panic!("{:?}", a.popup)
    };
    assert_eq!(
        p.input.text, "saturn-titan",
        "Tab completed the shipped name"
    );
    assert!(buffer_text(term.backend().buffer()).contains("Tab completes"));
    drive(&mut a, vec![ev(key(KeyCode::Enter))]);
    assert_eq!(a.popup, None, "{:?}", a.notice);
    assert_eq!(a.source, Source::Shipped("saturn-titan".into()));
    assert_eq!(a.body.as_ref().unwrap().name, "saturn");

    // A path that is not there: an error that names it; nothing changes.
    let before = a.scenario.clone();
    let mut steps = vec![ev(Event::char('o')), ev(Event::ctrl('u'))];
    steps.extend(keys("no/such/tour.toml"));
    steps.push(ev(key(KeyCode::Enter)));
    drive(&mut a, steps);
    let Some(Popup::Error { title, text }) = &a.popup else {
        panic!("{:?}", a.popup)
    };
    assert!(title.contains("no/such/tour.toml"), "{title}");
    assert!(
        text.contains("saturn-titan"),
        "lists the shipped names: {text}"
    );
    assert_eq!(a.scenario, before);
}

#[test]
fn tab_completes_file_names_and_lists_the_choices() {
    let dir = tempfile::tempdir().unwrap();
    for n in ["tour-one.toml", "tour-two.toml", "notes.txt"] {
        std::fs::write(dir.path().join(n), JOVIAN_LEGS).unwrap();
    }
    let base = dir.path().display().to_string();
    let mut a = app();
    let mut steps = vec![ev(Event::char('o')), ev(Event::ctrl('u'))];
    steps.extend(keys(&format!("{base}/t")));
    steps.push(ev(key(KeyCode::Tab)));
    let term = drive(&mut a, steps);
    let Some(Popup::Prompt(p)) = &a.popup else {
        panic!()
    };
    assert_eq!(p.input.text, format!("{base}/tour-"));
    assert_eq!(p.candidates.len(), 2);
    let text = buffer_text(term.backend().buffer());
    assert!(text.contains("tour-two.toml"), "{text}");
    let mut steps = keys("o");
    steps.push(ev(key(KeyCode::Tab)));
    steps.push(ev(key(KeyCode::Enter)));
    drive(&mut a, steps);
    assert_eq!(a.source, Source::File(dir.path().join("tour-one.toml")));
}

#[test]
fn saving_over_the_default_tour_or_another_file_asks_first() {
    let home = tempfile::tempdir().unwrap();
    let user = home.path().join("scenarios");
    let mut a = app();
    a.user_scenario_dir = Some(user.clone());
    a.update(Event::char('a'));
    // s on a shipped scenario suggests the user directory's jovian-tour.toml: asks.
    let term = drive(&mut a, vec![ev(Event::char('s')), ev(key(KeyCode::Enter))]);
    let Some(Popup::Confirm { text, .. }) = &a.popup else {
        panic!("{:?}", a.popup)
    };
    assert!(text.contains("opens at start"), "{text}");
    assert!(buffer_text(term.backend().buffer()).contains("y or Enter yes"));
    drive(&mut a, vec![ev(Event::char('n'))]);
    assert!(!user.join("jovian-tour.toml").exists(), "n: nothing saved");
    assert!(a.dirty);
    drive(
        &mut a,
        vec![
            ev(Event::char('s')),
            ev(key(KeyCode::Enter)),
            ev(Event::char('y')),
        ],
    );
    assert!(user.join("jovian-tour.toml").exists());
    assert!(!a.dirty);
    // Save as over a file the scenario did not come from: asks; the file is untouched on n.
    let other = home.path().join("mine.toml");
    std::fs::write(&other, "precious").unwrap();
    let mut steps = vec![ev(Event::char('S')), ev(Event::ctrl('u'))];
    steps.extend(keys(other.to_str().unwrap()));
    steps.push(ev(key(KeyCode::Enter)));
    steps.push(ev(Event::char('n')));
    drive(&mut a, steps);
    assert_eq!(std::fs::read_to_string(&other).unwrap(), "precious");
    assert_eq!(a.source, Source::File(user.join("jovian-tour.toml")));
}

// ---- styles: what text snapshots cannot see -------------------------------------------

/// Rows `rows` of a frame of `a` at `w` x `h`, each row's text followed by its styled runs
/// (cells of one style next to each other, default-styled cells left out):
/// `  3..40 fg=White bg=Blue +BOLD`.
fn styled_rows(a: &App, w: u16, h: u16, rows: std::ops::Range<u16>) -> String {
    use ratatui::style::Style;
    let mut t = Terminal::new(TestBackend::new(w, h)).unwrap();
    t.draw(|f| {
        j2lambert::tui::ui::draw(f, a);
    })
    .unwrap();
    let buf = t.backend().buffer().clone();
    let text = buffer_text(&buf);
    let lines: Vec<&str> = text.lines().collect();
    let mut out = String::new();
    for y in rows {
        out.push_str(&format!("{:>2}|{}\n", y, lines[y as usize]));
        let mut x = 0;
        while x < w {
            let style = buf[(x, y)].style();
            let start = x;
            while x < w && buf[(x, y)].style() == style {
                x += 1;
            }
            if style == Style::default() {
                continue;
            }
            let mut d = String::new();
            if let Some(c) = style.fg.filter(|c| *c != Color::Reset) {
                d += &format!(" fg={c:?}");
            }
            if let Some(c) = style.bg.filter(|c| *c != Color::Reset) {
                d += &format!(" bg={c:?}");
            }
            if !style.add_modifier.is_empty() {
                d += &format!(" +{:?}", style.add_modifier);
            }
            if !d.is_empty() {
                out.push_str(&format!("    {start}..{x}{d}\n"));
            }
        }
    }
    out
}

#[test]
fn style_snapshot_of_the_selected_row() {
    let mut a = solved_app();
    a.leg_sel = 1;
    let s = styled_rows(&a, 80, 24, 1..7);
    // The selected row (y = 4) is highlighted, and only it.
    let runs_of = |y: &str| -> String {
        s.lines()
            .skip_while(|l| !l.starts_with(y))
            .skip(1)
            .take_while(|l| !l.contains('|') || l.starts_with("    "))
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert!(
        runs_of(" 4|").contains("1..79 fg=White bg=Blue +BOLD"),
        "{s}"
    );
    for y in [" 3|", " 5|", " 6|"] {
        assert!(!runs_of(y).contains("bg="), "{y}: {s}");
    }
    insta::assert_snapshot!("style_selected_row", s);
    // Unfocused, the selection is bold only; without colour it is reversed.
    a.set_focus(Pane::Results);
    a.set_focus(Pane::Legs);
    a.theme = Theme {
        palette: Palette::Mono,
    };
    let mono = styled_rows(&a, 80, 24, 4..5);
    assert!(mono.contains("REVERSED"), "{mono}");
}

#[test]
fn style_snapshot_of_an_error_popup() {
    let mut a = solved_app();
    a.update(Event::Opened(
        "tours/bad.toml".into(),
        Err("tours/bad.toml: line 4: expected a string".into()),
    ));
    let s = styled_rows(&a, 80, 24, 6..18);
    assert!(
        s.contains("fg=LightRed"),
        "the popup's border and title are red: {s}"
    );
    insta::assert_snapshot!("style_error_popup", s);
}

#[test]
fn style_snapshot_of_the_residual_plot() {
    let mut a = solved_app();
    a.set_focus(Pane::Plots);
    a.plot = PlotKind::Residual;
    let s = styled_rows(&a, 80, 24, 1..23);
    for c in ["Green", "Yellow", "LightBlue", "Magenta"] {
        assert!(s.contains(&format!("fg={c}")), "a {c} method line: {s}");
    }
    insta::assert_snapshot!("style_residual_plot", s);
}

#[test]
fn no_color_residual_plot_tells_the_methods_apart_by_glyph() {
    let mut a = solved_app();
    a.theme = Theme {
        palette: Palette::Mono,
    };
    a.set_focus(Pane::Plots);
    a.plot = PlotKind::Residual;
    let text = screen(&mut a, 100, 30);
    for legend in ["⠶ fast", "• dnn", "█ sn", "▄ hl", "▘▘ tolerance"] {
        assert!(text.contains(legend), "{legend} missing:\n{text}");
    }
    let plot: String = text.lines().skip(2).take(24).collect();
    for glyph in ['•', '█', '▄'] {
        assert!(plot.contains(glyph), "{glyph} not drawn:\n{text}");
    }
    assert!(
        plot.chars().any(|c| ('\u{2801}'..='\u{28ff}').contains(&c)),
        "fast in Braille:\n{text}"
    );
    a.plot = PlotKind::Trajectory;
    let text = screen(&mut a, 100, 30);
    assert!(
        text.contains("· Kepler guess") && text.contains("+ DNN guess"),
        "{text}"
    );
}

#[test]
fn legs_status_counts_variants_and_ticks_only_real_solutions() {
    let mut a = solved_app();
    let set = |a: &mut App, leg: usize, variant: usize, status: Status, impact: bool| {
        let id = a.legs[leg].id;
        for r in &mut a.results.get_mut(&id).unwrap().by_method {
            if let Some(Ok(s)) = r.variants.get_mut(variant).map(|v| v.solution.as_mut()) {
                s.status = status;
                s.converged = status == Status::Converged;
                s.impact = impact;
            }
        }
    };
    // Leg 1: its only variant passes through Jupiter for every method.
    set(&mut a, 0, 0, Status::Impact, true);
    // Leg 3: variant 0 fails everywhere, variant 1 only impacts.
    set(&mut a, 2, 0, Status::NotConverged, false);
    set(&mut a, 2, 1, Status::Impact, true);
    let row = |text: &str, n: &str| {
        text.lines()
            .find(|l| l.starts_with(&format!("│{n}  ")))
            .unwrap()
            .to_string()
    };
    let text = screen(&mut a, 80, 24);
    assert!(row(&text, "1").contains(" 1⚠"), "{text}");
    assert!(
        !row(&text, "1").contains('✓'),
        "no tick through the planet: {text}"
    );
    assert!(row(&text, "3").contains("7✓ 1✗ 1⚠"), "{text}");
    assert!(row(&text, "2").contains("2✓"), "{text}");
}

// ---- flybys ----------------------------------------------------------------------------

/// Three legs joined by two flybys (Callisto, then Ganymede at 200 km at least), then a
/// rendezvous with Europa.
const FLYBY_TOUR: &str = include_str!("data/flyby-tour.toml");

fn flyby_app() -> App {
    App::new(
        library(),
        Theme::default(),
        Scenario::parse(FLYBY_TOUR, "flybys.toml").unwrap(),
        Source::File("flybys.toml".into()),
    )
}

/// v∞ of `v` km/s turned by `deg` degrees from +x in the xy plane.
fn vinf(v: f64, deg: f64) -> Vector3<f64> {
    let d = deg.to_radians();
    Vector3::new(v * d.cos(), v * d.sin(), 0.0)
}

/// Fake results for the flyby tour whose v∞ are set by hand: at Callisto 5 km/s in, 5.1 out,
/// turned by `turn_callisto` degrees; at Ganymede 5 in, 5 out, turned by `turn_ganymede`.
/// With Callisto's μ = 7179.3 km³/s², r_p = 2410.3 + 100 km, δmax ≈ 11.7°; with Ganymede's
/// μ = 9887.8, r_p = 2631.2 + 200 km, δmax ≈ 14.1°. Burns of their own only at the tour's ends,
/// as the library gives them (a flyby end has none).
fn with_flyby_results(app: &mut App, turn_callisto: f64, turn_ganymede: f64) {
    let slots: Vec<_> = app.legs.clone();
    let plans: Vec<_> = slots.iter().map(|s| s.planned.clone().unwrap()).collect();
    let moon_v = |k: usize| plans[k].arrival_flyby.as_ref().unwrap().moon_velocity;
    let v0 = [
        Vector3::new(7.5, 1.25, 0.01),
        moon_v(0) + vinf(5.1, turn_callisto),
        moon_v(1) + vinf(5.0, turn_ganymede),
    ];
    let vf = [
        moon_v(0) + vinf(5.0, 0.0),
        moon_v(1) + vinf(5.0, 0.0),
        Vector3::new(-3.0, 9.0, 0.1),
    ];
    for (k, (slot, p)) in slots.iter().zip(&plans).enumerate() {
        for &m in Method::ALL {
            let variants = p
                .variants
                .iter()
                .enumerate()
                .map(|(j, leg)| {
                    let mut s = fake_solution(m, leg, j, true);
                    s.v0 = v0[k];
                    s.vf = vf[k];
                    let dep = (!p.departs_by_flyby).then_some(1.25);
                    let arr = p.arrival_flyby.is_none().then_some(2.5);
                    VariantResult {
                        leg: leg.clone(),
                        solution: Ok(s),
                        dv_departure_km_s: dep,
                        dv_arrival_km_s: arr,
                        dv_total_km_s: Some(dep.unwrap_or(0.0) + arr.unwrap_or(0.0))
                            .filter(|_| dep.is_some() || arr.is_some()),
                    }
                })
                .collect();
            app.update(Event::Worker(WorkerMsg::LegMethod {
                job: 0,
                leg_id: slot.id,
                revision: slot.revision,
                result: LegResult {
                    index: p.index,
                    name: p.name.clone(),
                    method: m,
                    variants,
                    links: j2lambert::scenario::tour::LegLinks {
                        arrival_flyby: p.arrival_flyby.clone(),
                        departs_by_flyby: p.departs_by_flyby,
                        depart_tdb_s: p.depart_tdb_s,
                        arrive_tdb_s: p.arrive_tdb_s,
                        chosen: None,
                    },
                },
            }));
        }
    }
    app.notice = None;
}

/// The text of the left (0) or right (1) column of a two-column screen, its lines joined by
/// spaces (so a wrapped sentence reads whole).
fn column(text: &str, side: usize) -> String {
    text.lines()
        .filter_map(|l| l.split("││").nth(side))
        .map(|c| c.trim_matches('│').trim())
        .collect::<Vec<_>>()
        .join(" ")
}

/// The line of `text` that holds `needle`.
fn line_with<'a>(text: &'a str, needle: &str) -> &'a str {
    text.lines()
        .find(|l| l.contains(needle))
        .unwrap_or_else(|| panic!("no line with {needle:?}:\n{text}"))
}

#[test]
fn flybys_before_solving_are_marked_in_legs_and_wait_in_results() {
    let mut a = flyby_app();
    a.set_focus(Pane::Results);
    a.set_focus(Pane::Legs);
    let text = screen(&mut a, 100, 30);
    // The flyby column: legs 1 and 2 end with one, leg 3 does not.
    assert!(line_with(&text, "│1  ").contains('⤳'), "{text}");
    assert!(line_with(&text, "│2  ").contains('⤳'), "{text}");
    assert!(!line_with(&text, "│3  ").contains('⤳'), "{text}");
    assert!(
        column(&text, 0).contains("⤳ ends with a flyby of Callisto: not worked out until fast"),
        "{text}"
    );
    insta::assert_snapshot!("flyby_unsolved_100x30", text);
}

#[test]
fn a_feasible_and_an_infeasible_flyby_in_legs_and_results() {
    let mut a = flyby_app();
    with_flyby_results(&mut a, 5.0, 60.0);
    a.set_focus(Pane::Results);
    a.set_focus(Pane::Legs);
    a.leg_sel = 1;
    let text = screen(&mut a, 100, 30);
    // Legs: leg 1's flyby feasible, leg 2's not, leg 3 has none.
    assert!(line_with(&text, "│1  ").contains("⤳✓"), "{text}");
    assert!(line_with(&text, "│2  ").contains("⤳✗"), "{text}");
    assert!(!line_with(&text, "│3  ").contains('⤳'), "{text}");
    // Results of leg 2: the Callisto flyby it departs from and the Ganymede flyby it ends
    // with, with the library's numbers (v∞ as set, turns, altitude, Δv).
    let joined = column(&text, 1);
    assert!(
        joined.contains("flyby of Callisto at departure (fast) ✓ feasible"),
        "{joined}"
    );
    assert!(
        joined.contains("flyby of Ganymede at arrival (fast) ✗ INFEASIBLE"),
        "{joined}"
    );
    assert!(
        column(&text, 0).contains("⤳✗ ends with a flyby of Ganymede: INFEASIBLE (fast, Δv"),
        "{text}"
    );
    assert!(joined.contains("v∞ in 5.0000 out 5.1000 km/s"), "{joined}");
    assert!(joined.contains("turn 60.000° of max"), "{joined}");
    assert!(
        joined.contains("INFEASIBLE: the turn needs a periapsis below the minimum altitude"),
        "{joined}"
    );
    // No burn of its own at either end.
    assert!(
        line_with(&text, "│fast yes ").contains("flyby   flyby"),
        "{text}"
    );
    insta::assert_snapshot!("flyby_feasible_and_infeasible_100x30", text);

    // The numbers are the library's: the tour of the same results.
    let tour = j2lambert::tui::tour::TourView::of(&a);
    let fast = tour.total(Method::Fast).unwrap();
    assert_eq!(fast.flybys.len(), 2);
    assert_eq!(fast.infeasible_flybys, 1);
    let g = &fast.flybys[1].flyby;
    assert!(!g.feasible && fast.flybys[0].flyby.feasible);
    assert!(
        joined.contains(&format!(
            "turn 60.000° of max {:.3}° · periapsis alt {:.1} km · Δv {:.4} km/s",
            g.turn_max_deg,
            g.periapsis_altitude_km.unwrap(),
            g.dv_km_s
        )),
        "{joined}"
    );
    // The tour's Δv term by term, as `run` writes it, and the flybys counted.
    let terms = format!(
        "tour fast: first departure 1.2500 + flybys {:.4} + stops 0.0000 + final arrival 2.5000 = {:.4} km/s",
        fast.dv_flybys_km_s, fast.dv_total_km_s
    );
    assert!(joined.contains(&terms), "{terms}\n{joined}");
    assert!(line_with(&text, "│fast   3/3").contains("2 1✗"), "{text}");
    // Leg 1: its own burn at departure, the flyby's at arrival.
    a.leg_sel = 0;
    let text = screen(&mut a, 100, 30);
    assert!(
        column(&text, 1).contains("Δv departure 1.2500 + arrival flyby = 1.2500 km/s"),
        "{text}"
    );
    assert!(
        column(&text, 1).contains("flyby of Callisto at arrival (fast) ✓ feasible"),
        "{text}"
    );
}

#[test]
fn an_infeasible_flyby_is_red_in_colour_and_still_marked_without_colour() {
    let mut a = flyby_app();
    with_flyby_results(&mut a, 5.0, 60.0);
    a.set_focus(Pane::Results);
    a.set_focus(Pane::Legs);
    a.leg_sel = 1;
    let s = styled_rows(&a, 100, 30, 1..29);
    // The INFEASIBLE mark's cells are red (bold); the feasible one's green.
    let y = s
        .lines()
        .find(|l| l.contains("at arrival (fast) ✗ INFEASIBLE"))
        .unwrap()
        .split('|')
        .next()
        .unwrap()
        .trim()
        .to_string();
    let runs: Vec<&str> = s
        .lines()
        .skip_while(|l| !l.starts_with(&format!("{y:>2}|")))
        .skip(1)
        .take_while(|l| l.starts_with("    "))
        .collect();
    assert!(
        runs.iter().any(|r| r.contains("fg=LightRed +BOLD")),
        "{y}: {runs:?}\n{s}"
    );
    insta::assert_snapshot!("style_flybys", s);

    // NO_COLOR: no colour anywhere, and the words and marks say it all.
    a.theme = Theme {
        palette: Palette::Mono,
    };
    let mono = styled_rows(&a, 100, 30, 1..29);
    assert!(!mono.contains("fg="), "{mono}");
    let text = screen(&mut a, 100, 30);
    assert!(line_with(&text, "│2  ").contains("⤳✗"), "{text}");
    assert!(text.contains("✗ INFEASIBLE"), "{text}");
    assert!(
        column(&text, 0).contains("⤳✗ ends with a flyby of Ganymede: INFEASIBLE"),
        "{text}"
    );
    assert!(text.contains("✓ feasible"), "{text}");
    insta::assert_snapshot!("flyby_no_color_100x30", text);
}

#[test]
fn flybys_at_80x24_fit_the_results_pane() {
    let mut a = flyby_app();
    with_flyby_results(&mut a, 5.0, 60.0);
    a.leg_sel = 1;
    a.set_focus(Pane::Results);
    let text = screen(&mut a, 80, 24);
    assert!(text.contains("✗ INFEASIBLE"), "{text}");
    assert!(text.contains("tour fast: first departure"), "{text}");
    insta::assert_snapshot!("flyby_results_80x24", text);
}

/// The real worker on the flyby tour: what the Results pane shows is what the library's
/// `solve_tour` and `tour_total` give for the same scenario.
#[test]
fn solved_for_real_the_flybys_shown_are_the_librarys() {
    use j2lambert::scenario::tour::{solve_tour, tour_total};
    let mut a = flyby_app();
    let term = drive(
        &mut a,
        vec![
            ev(Event::char('R')),
            Step::Wait,
            ev(Event::char('j')),
            ev(Event::char('3')),
        ],
    );
    let text = buffer_text(term.backend().buffer());
    let plan = a.scenario.plan().unwrap();
    let cancel = std::sync::atomic::AtomicBool::new(false);
    let results = solve_tour(
        &plan,
        Some(&[Method::Fast]),
        &library(),
        &cancel,
        &mut |_| {},
    );
    let total = tour_total(Method::Fast, &results);
    assert_eq!(total.flybys.len(), 2, "{total:?}");
    let joined = column(&text, 1);
    for f in &total.flybys[..] {
        let g = &f.flyby;
        let numbers = format!(
            "v∞ in {:.4} out {:.4} km/s · turn {:.3}° of max {:.3}°",
            g.v_inf_in_km_s, g.v_inf_out_km_s, g.turn_required_deg, g.turn_max_deg
        );
        assert!(joined.contains(&numbers), "{numbers}\n{text}");
        let mark = if g.feasible {
            "✓ feasible"
        } else {
            "✗ INFEASIBLE"
        };
        assert!(
            joined.contains(&format!("flyby of {} at ", g.moon)) && joined.contains(mark),
            "{text}"
        );
    }
    assert!(
        joined.contains(&format!("flybys {:.4} + stops", total.dv_flybys_km_s)),
        "{text}"
    );
}

// ---- mouse -----------------------------------------------------------------------------

/// The (column, row) of the first cell of `needle` on the screen.
fn at(text: &str, needle: &str) -> (u16, u16) {
    for (y, l) in text.lines().enumerate() {
        if let Some(i) = l.find(needle) {
            let x = Span::raw(&l[..i]).width();
            return (x as u16, y as u16);
        }
    }
    panic!("{needle:?} not on screen:\n{text}");
}

#[test]
fn a_click_on_a_row_selects_it_and_a_click_on_a_pane_focuses_it() {
    let mut a = solved_app();
    a.set_focus(Pane::Results);
    let text = screen(&mut a, 100, 30);
    // A click on leg 3's row: Legs gets the focus and leg 3 the selection.
    let (x, y) = at(&text, "3  Io to Callisto");
    a.update(Event::click(x + 4, y));
    assert_eq!((a.focus, a.leg_sel), (Pane::Legs, 2));
    // The row drawn highlighted is the one clicked.
    let s = styled_rows(&a, 100, 30, y..y + 1);
    assert!(s.contains("bg=Blue"), "{s}");
    // A click on the Results pane's sn row focuses Results and selects sn.
    let text = screen(&mut a, 100, 30);
    let (x, y) = at(&text, "sn   ");
    a.update(Event::click(x, y));
    assert_eq!((a.focus, a.method_sel), (Pane::Results, 2));
    // A click on the table's header, or on the detail lines, only focuses.
    let text = screen(&mut a, 100, 30);
    let (x, y) = at(&text, "#  leg");
    a.update(Event::click(x, y));
    assert_eq!((a.focus, a.leg_sel), (Pane::Legs, 2));
    // A click on a header tab focuses its pane (the right column shows it).
    let text = screen(&mut a, 100, 30);
    let (x, y) = at(&text, "4 Plots");
    a.update(Event::click(x + 1, y));
    assert_eq!((a.focus, a.right_pane), (Pane::Plots, Pane::Plots));
    // Nothing happens on the status line, or outside any pane.
    screen(&mut a, 100, 30);
    a.update(Event::click(5, 29));
    assert_eq!((a.focus, a.leg_sel), (Pane::Plots, 2));
    let after = screen(&mut a, 100, 30);
    assert!(after.contains("4 Plots"));
}

#[test]
fn the_wheel_moves_the_selection_of_the_pane_under_it() {
    let mut a = solved_app();
    a.set_focus(Pane::Results);
    let text = screen(&mut a, 100, 30);
    // Over Legs, while Results has the focus: the leg selection moves, the focus stays.
    let (x, y) = at(&text, "1  Ganymede");
    for _ in 0..2 {
        a.update(Event::wheel(true, x, y));
    }
    assert_eq!((a.focus, a.leg_sel), (Pane::Results, 2));
    a.update(Event::wheel(false, x, y + 10));
    assert_eq!(a.leg_sel, 1);
    // Over Results: the method row.
    let (x, y) = at(&text, "fast ");
    a.update(Event::wheel(true, x, y));
    assert_eq!(a.method_sel, 1);
    // At the ends it stops.
    for _ in 0..10 {
        a.update(Event::wheel(true, x, y));
    }
    assert_eq!(a.method_sel, Method::ALL.len() - 1);
}

#[test]
fn a_click_hits_the_row_drawn_in_a_scrolled_list() {
    let mut a = solved_app();
    a.leg_sel = 3;
    for _ in 0..16 {
        a.update(Event::char('a'));
    }
    assert_eq!(a.legs.len(), 20);
    let text = screen(&mut a, 80, 24);
    let rows = a.hits.pane_at(2, 3).unwrap().rows.unwrap();
    assert!(rows.offset > 0, "the list scrolled: {rows:?}\n{text}");
    // The first row drawn is leg `offset + 1`; a click on it selects that leg.
    let (x, y) = at(&text, &format!("│{}  ", rows.offset + 1));
    assert_eq!(y, rows.area.y, "{text}");
    a.update(Event::click(x + 4, y));
    assert_eq!(a.leg_sel, rows.offset);
    // The list does not jump: the row clicked stays under the pointer.
    let after = screen(&mut a, 80, 24);
    assert_eq!(
        at(&after, &format!("│{}  ", rows.offset + 1)).1,
        y,
        "{after}"
    );
    // A click below the last row (on the detail lines) selects nothing.
    a.update(Event::click(x + 4, rows.area.bottom()));
    assert_eq!(a.leg_sel, rows.offset);
    // The wheel moves one row at a time, scrolling the list.
    a.update(Event::wheel(false, x, y));
    assert_eq!(a.leg_sel, rows.offset - 1);
    screen(&mut a, 80, 24);
    let again = a.hits.pane_at(2, 3).unwrap().rows.unwrap();
    assert_eq!(
        again.offset,
        rows.offset - 1,
        "scrolled up with the selection"
    );
}

#[test]
fn with_a_popup_open_the_mouse_does_nothing_but_scroll_the_help() {
    let mut a = solved_app();
    let text = screen(&mut a, 100, 30);
    let (x, y) = at(&text, "3  Io to Callisto");
    a.update(Event::Opened(
        "bad.toml".into(),
        Err("bad.toml: line 1: expected a string".into()),
    ));
    screen(&mut a, 100, 30);
    a.update(Event::click(x, y));
    a.update(Event::wheel(true, x, y));
    assert!(matches!(a.popup, Some(Popup::Error { .. })));
    assert_eq!(a.leg_sel, 0);
    a.update(key(KeyCode::Esc));
    a.update(Event::char('?'));
    screen(&mut a, 100, 30);
    a.update(Event::wheel(true, x, y));
    a.update(Event::wheel(true, x, y));
    assert_eq!(a.help_scroll, 2);
    a.update(Event::click(x, y));
    assert!(matches!(a.popup, Some(Popup::Help)));
    assert_eq!(a.leg_sel, 0);
}

#[test]
fn the_run_loop_resolves_clicks_against_the_frame_it_drew() {
    let mut a = solved_app();
    // At 100x30 the Legs rows start on screen row 3 (header, border, table header).
    let term = drive(
        &mut a,
        vec![ev(Event::click(3, 4)), ev(Event::click(60, 10))],
    );
    assert_eq!(a.leg_sel, 1);
    assert_eq!(a.focus, Pane::Results);
    let text = buffer_text(term.backend().buffer());
    assert!(text.contains("Results Europa to Io"), "{text}");
}

/// The Scan view on a 4x4 grid: `g` opens it and starts the scan, the real job's cells
/// (run here on the test's thread) fill the map, the cursor moves and shows its cell, Enter
/// takes the cell's epoch and tof into the leg (undoable), Esc stops a running scan and keeps
/// its cells, a second Esc closes the view.
#[test]
fn scan_view_streams_cells_moves_takes_and_cancels() {
    use j2lambert::tui::worker::{Job, run_job};
    use std::sync::atomic::AtomicBool;
    let mut app = app();
    app.scan_size = (4, 4);
    let tof_before = app.scenario.legs[0].tof.clone();
    let effects = app.update(Event::char('g'));
    let (id, job) = effects
        .into_iter()
        .find_map(|e| match e {
            Effect::Start(id, job) => Some((id, job)),
            _ => None,
        })
        .expect("g starts a job");
    assert!(matches!(*job, Job::Scan { .. }));
    let view = app.scan.as_ref().expect("the Scan view is open");
    assert_eq!(view.cells.len(), 16);
    assert_eq!(view.solved(), 0);
    let blank = screen(&mut app, 80, 24);
    assert!(blank.contains("0 of 16 cells, running"), "{blank}");

    // The real worker job, its messages fed back as the run loop would.
    let (tx, rx) = channel();
    let cancel = AtomicBool::new(false);
    let lib = library();
    let cancelled = run_job(id, &job, &cancel, &lib, &|m| tx.send(m).is_ok());
    assert!(!cancelled);
    drop(tx);
    let msgs: Vec<WorkerMsg> = rx.iter().collect();
    let cells = msgs
        .iter()
        .filter(|m| matches!(m, WorkerMsg::ScanCell { .. }))
        .count();
    assert_eq!(cells, 16, "every cell streamed");
    // Half of them first: the map fills in as they stream.
    let mut msgs = msgs.into_iter();
    for m in msgs.by_ref().take(8) {
        app.update(Event::Worker(m));
    }
    let part = app.scan.as_ref().unwrap().solved();
    assert!((1..16).contains(&part), "{part}");
    for m in msgs {
        app.update(Event::Worker(m));
    }
    app.update(Event::Worker(WorkerMsg::Finished {
        job: id,
        cancelled: false,
        seconds: 0.5,
    }));
    let view = app.scan.as_ref().unwrap();
    assert_eq!(view.solved(), 16);
    assert!(view.job.is_none());
    assert!(app.running.is_none());
    let text = screen(&mut app, 80, 24);
    assert!(text.contains("16 of 16 cells, done"), "{text}");
    assert!(text.contains("dep UTC 1999-12-31 11:58"), "{text}");
    assert!(text.contains("total Δv, km/s"), "{text}");
    assert!(text.contains("tof "), "{text}");
    insta::assert_snapshot!("scan_view_4x4_80x24", text);
    // The worker solved the Keplerian problem of every cell beside the J2 one.
    let view = app.scan.as_ref().unwrap();
    let with_value: Vec<_> = view
        .cells
        .iter()
        .flatten()
        .filter(|c| c.best.is_some())
        .collect();
    assert!(!with_value.is_empty());
    for c in with_value {
        let (j2, kep) = (
            view.value_in(Layer::J2, c).unwrap(),
            view.value_in(Layer::Kepler, c).expect("a Keplerian value"),
        );
        assert!((view.value_in(Layer::Diff, c).unwrap() - (j2 - kep)).abs() < 1e-12);
    }

    // The cursor starts at the centre (2, 2); ↑ is a longer tof, ← an earlier departure.
    assert_eq!(app.scan.as_ref().unwrap().cursor, (2, 2));
    app.update(key(KeyCode::Up));
    app.update(key(KeyCode::Left));
    app.update(key(KeyCode::Left));
    app.update(key(KeyCode::Left)); // stops at the edge
    let view = app.scan.as_ref().unwrap();
    assert_eq!(view.cursor, (0, 3));
    let (want_depart, want_tof) = (view.grid.depart_tdb_s[0], view.grid.tof_s[3]);

    // Enter takes the cell into the leg (an undoable edit) and closes the view.
    let effects = app.update(key(KeyCode::Enter));
    assert!(
        effects.is_empty(),
        "the scan had finished: nothing to cancel"
    );
    assert!(app.scan.is_none());
    let leg = &app.scenario.legs[0];
    assert_eq!(leg.tof.as_ref().map(|d| d.seconds), Some(want_tof));
    assert!(leg.arrive_epoch.is_none());
    let planned = app.legs[0].planned.as_ref().expect("still plannable");
    assert!((planned.depart_tdb_s - want_depart).abs() < 1e-6);
    assert!((planned.tof_s - want_tof).abs() < 1e-9);
    assert!(app.dirty);
    app.update(Event::char('u'));
    assert_eq!(app.scenario.legs[0].tof, tof_before, "u undoes the take");

    // Esc while it runs: cancel, keep the cells; a second Esc closes.
    let effects = app.update(Event::char('g'));
    let id = effects
        .iter()
        .find_map(|e| match e {
            Effect::Start(id, _) => Some(*id),
            _ => None,
        })
        .expect("a second scan starts");
    let first_cell = cells_of(&app, id);
    app.update(Event::Worker(first_cell));
    let effects = app.update(key(KeyCode::Esc));
    assert!(effects.iter().any(|e| matches!(e, Effect::Cancel)));
    assert!(app.scan.is_some(), "the first Esc only stops the scan");
    app.update(Event::Worker(WorkerMsg::Finished {
        job: id,
        cancelled: true,
        seconds: 0.1,
    }));
    let view = app.scan.as_ref().unwrap();
    assert!(view.cancelled && view.job.is_none());
    assert_eq!(view.solved(), 1, "what was solved is kept");
    let text = screen(&mut app, 80, 24);
    assert!(text.contains("1 of 16 cells, stopped (kept)"), "{text}");
    app.update(key(KeyCode::Esc));
    assert!(app.scan.is_none(), "the second Esc closes the view");
}

/// One solved cell of the open scan (its first), as the worker would send it.
fn cells_of(app: &App, job: u64) -> WorkerMsg {
    let v = app.scan.as_ref().unwrap();
    let scenario = app.scenario.clone();
    let plan = scenario.plan().unwrap();
    let problem =
        j2lambert::scan::ScanProblem::from_plan(&scenario, &plan, 0, &ModelLibrary::builtin())
            .unwrap();
    let cell = j2lambert::scan::solve_cell(&problem, &v.grid, 0, None);
    WorkerMsg::ScanCell {
        job,
        cell: Box::new(cell),
    }
}

// ---- the Scan view's map, quantities and layers ---------------------------------------

/// Costs with total Δv `dv` (departure a third of it), v∞ equal to the burns.
fn costs(dv: f64) -> j2lambert::scan::Costs {
    j2lambert::scan::Costs {
        v_inf_departure_km_s: Some(dv / 3.0),
        v_inf_arrival_km_s: Some(2.0 * dv / 3.0),
        dv_departure_km_s: Some(dv / 3.0),
        dv_arrival_km_s: Some(2.0 * dv / 3.0),
        dv_total_km_s: Some(dv),
        ..Default::default()
    }
}

/// Made-up cells for the whole grid of the open Scan view: a bowl of Δv (5 km/s at the
/// centre), the Keplerian Δv 0.01 km/s per departure below it, an impact on every 11th
/// diagonal, a non-converged cell on every 13th, no transfer along the shortest tof's every
/// fourth departure. No solver: the snapshots do not depend on one.
fn fake_scan_cells(app: &mut App) {
    use j2lambert::kepler::Branch;
    use j2lambert::scan::{Cell, CellStatus, CellVariant};
    let job = app.scan.as_ref().unwrap().job.unwrap();
    let grid = app.scan.as_ref().unwrap().grid.clone();
    let (nd, nt) = (grid.depart_tdb_s.len(), grid.tof_s.len());
    for i in 0..nd {
        for j in 0..nt {
            let status = if (i + j) % 11 == 0 {
                CellStatus::Impact
            } else if (3 * i + j) % 13 == 0 {
                CellStatus::NotConverged
            } else if j == 0 && i % 4 == 0 {
                CellStatus::NoTransfer
            } else {
                CellStatus::Converged
            };
            let x = (i as f64 - nd as f64 / 2.0) / nd as f64;
            let y = (j as f64 - nt as f64 / 2.0) / nt as f64;
            let dv = 5.0 + 20.0 * (x * x + y * y);
            let ok = status == CellStatus::Converged;
            let variant = CellVariant {
                revs: 0,
                branch: Branch::Single,
                status,
                converged: ok,
                j2: ok.then(|| costs(dv)),
                kepler: Some(costs(dv - 0.01 * i as f64)),
                dv_j2_minus_kepler_km_s: ok.then_some(0.01 * i as f64),
                miss_km: ok.then_some(1e-5),
                iterations: 3,
                time_ms: 1.0,
                message: (!ok).then(|| format!("made up: {}", status.key())),
            };
            let cell = Cell {
                depart_index: i,
                tof_index: j,
                depart_tdb_s: grid.depart_tdb_s[i],
                tof_s: grid.tof_s[j],
                variants: vec![variant],
                best: ok.then_some(0),
            };
            app.update(Event::Worker(WorkerMsg::ScanCell {
                job,
                cell: Box::new(cell),
            }));
        }
    }
    app.update(Event::Worker(WorkerMsg::Finished {
        job,
        cancelled: false,
        seconds: 2.0,
    }));
}

/// The app with leg 1's Scan view open on the default grid, every cell made up.
fn fake_scan_app(theme: Theme) -> App {
    let mut a = app();
    a.theme = theme;
    a.update(Event::char('g'));
    assert_eq!(
        a.scan.as_ref().unwrap().cells.len(),
        32 * 24,
        "the default grid"
    );
    fake_scan_cells(&mut a);
    a
}

/// The 16 ANSI colours of the map, as the ramp and the marks use them.
fn map_colour(m: j2lambert::tui::scan_view::Mark) -> Color {
    use j2lambert::tui::scan_view::Mark;
    match m {
        Mark::Pending => Color::Reset,
        Mark::Value(b, _) => [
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
        ][b],
        Mark::Undefined => Color::Gray,
        Mark::Impact => Color::Magenta,
        Mark::NotConverged => Color::DarkGray,
        Mark::NoTransfer => Color::Black,
    }
}

/// The half-block map at 80x24: 24 tofs in 12 rows, 32 departures two columns each; every
/// `▀` has the upper cell's colour in front and the lower one's behind; the axes in dates and
/// days, the legend with the quantity's unit.
#[test]
fn scan_view_half_block_map_at_80x24() {
    use j2lambert::tui::scan_view::Mark;
    let a = fake_scan_app(Theme::default());
    let mut t = Terminal::new(TestBackend::new(80, 24)).unwrap();
    t.draw(|f| {
        j2lambert::tui::ui::draw(f, &a);
    })
    .unwrap();
    let buf = t.backend().buffer().clone();
    let text = buffer_text(&buf);
    insta::assert_snapshot!("scan_view_half_blocks_80x24", text);
    let v = a.scan.as_ref().unwrap();
    let range = v.range();
    let (lo, hi) = range.unwrap();
    assert_eq!(lo, 5.0, "the bowl's bottom, at the cursor");
    assert!(hi > 12.0 && hi <= 15.0, "{hi}");
    // The map: text rows 3..15 (under the header, the border and the status line), columns
    // 9.. (after the border and the 8 of the tof labels).
    let (mut blocks, mut glyphs) = (0, 0);
    for r in 0..12u16 {
        for i in 0..32usize {
            let (j_up, j_lo) = (23 - 2 * r as usize, 22 - 2 * r as usize);
            let (up, lo) = (v.mark(i, j_up, range), v.mark(i, j_lo, range));
            for dx in 0..2u16 {
                let c = &buf[(9 + 2 * i as u16 + dx, 3 + r)];
                if (i, j_up) == v.cursor || (i, j_lo) == v.cursor {
                    assert_eq!(c.symbol(), "+", "the cursor");
                    continue;
                }
                let values = matches!(up, Mark::Value(..)) || matches!(lo, Mark::Value(..));
                if values {
                    assert_eq!(c.symbol(), "▀", "row {r} departure {i}");
                    assert_eq!(c.fg, map_colour(up), "row {r} departure {i}: {up:?}");
                    assert_eq!(c.bg, map_colour(lo), "row {r} departure {i}: {lo:?}");
                    blocks += 1;
                } else {
                    // No value in either half: the character of the mark that matters most.
                    assert!(["x", "·", "-"].contains(&c.symbol()), "{}", c.symbol());
                    glyphs += 1;
                }
            }
        }
    }
    // 12 rows of 32 departures, two columns each: all but the cursor and the few pairs of
    // failures are half blocks.
    assert!(blocks > 700 && glyphs > 0, "{blocks} {glyphs}");
    let lines: Vec<&str> = text.lines().collect();
    // tof in days up the side (the top row's upper tof is the longest), dates along the bottom.
    let tof_top = v.grid.tof_s[23] / 86400.0;
    assert!(
        lines[3].starts_with(&format!("│{:>6.2}d", tof_top)),
        "{}",
        lines[3]
    );
    assert!(
        lines[15].starts_with("│dep UTC 1999-12-31 11:58"),
        "{}",
        lines[15]
    );
    let mid = j2lambert::scenario::time::utc_text(v.grid.depart_tdb_s[16]).replace('T', " ");
    assert!(
        lines[15].contains(&mid[5..16]),
        "the middle date: {}",
        lines[15]
    );
    assert!(
        lines[16].contains(&format!("total Δv, km/s  5.000 ██████████ {hi:.3}")),
        "{}",
        lines[16]
    );
}

/// Without colour the values are in the characters: the bin digits 0-9 (two per cell), `··`
/// not converged, `xx` impact, `--` no transfer; one grid row per text row, scrolled to the
/// cursor; no colour anywhere.
#[test]
fn scan_view_no_color_tells_levels_and_failures_apart_by_character() {
    let a = fake_scan_app(Theme {
        palette: Palette::Mono,
    });
    let mut t = Terminal::new(TestBackend::new(80, 24)).unwrap();
    t.draw(|f| {
        j2lambert::tui::ui::draw(f, &a);
    })
    .unwrap();
    let buf = t.backend().buffer().clone();
    let text = buffer_text(&buf);
    insta::assert_snapshot!("scan_view_no_color_80x24", text);
    let map: String = text
        .lines()
        .skip(3)
        .take(14)
        .map(|l| l.chars().skip(9).collect::<String>())
        .collect();
    let digits: std::collections::BTreeSet<char> =
        map.chars().filter(|c| c.is_ascii_digit()).collect();
    assert!(digits.len() >= 6, "distinct levels: {digits:?}\n{text}");
    for mark in ["xx", "··"] {
        assert!(map.contains(mark), "{mark}\n{text}");
    }
    assert!(!map.contains('▀'), "{text}");
    for c in buf.content() {
        assert!(c.fg == Color::Reset && c.bg == Color::Reset, "{c:?}");
    }
    // 24 tofs in 14 rows: the map scrolls with the cursor, down to the shortest tof's row,
    // whose no-transfer cells are --.
    let mut a = a;
    for _ in 0..12 {
        a.update(key(KeyCode::Down));
    }
    let low = screen(&mut a, 80, 24);
    let rows: Vec<&str> = low.lines().skip(3).take(14).collect();
    let tof0 = format!("{:>6.2}d", a.scan.as_ref().unwrap().grid.tof_s[0] / 86400.0);
    assert!(rows[13].contains(&tof0) && rows[13].contains("--"), "{low}");
    assert!(!low.contains("4.20d"), "the top row scrolled off: {low}");
    // The legend says what each character is.
    assert!(text.contains("0123456789"), "{text}");
    assert!(text.contains("xx impact  ·· no conv.  -- none"), "{text}");
}

/// `v` / `V` cycle the quantity through what the cells carry (a flyby end's Δv is the
/// flyby's, and its v∞ mismatch is one more); the title, the legend and the cell line name it
/// with its unit. `c` cycles the layer J2 → Keplerian → J2 − Keplerian; the cell line shows
/// all three.
#[test]
fn scan_view_keys_cycle_the_quantity_and_the_keplerian_layer() {
    use j2lambert::scan::Quantity;
    let mut a = fake_scan_app(Theme::default());
    let names: Vec<&str> = (0..6)
        .map(|_| {
            let q = a.scan.as_ref().unwrap().quantity_label();
            a.update(Event::char('v'));
            q
        })
        .collect();
    assert_eq!(
        names,
        [
            "total Δv, km/s",
            "departure Δv, km/s",
            "arrival Δv, km/s",
            "v∞ at departure, km/s",
            "v∞ at arrival, km/s",
            "total Δv, km/s",
        ]
    );
    assert_eq!(a.scan.as_ref().unwrap().quantity, Quantity::DvDeparture);
    a.update(Event::char('V'));
    a.update(Event::char('V'));
    assert_eq!(a.scan.as_ref().unwrap().quantity, Quantity::VinfArrival);
    let text = screen(&mut a, 80, 24);
    assert!(
        text.contains("Scan: Ganymede to Europa — v∞ at arrival, km/s, J2"),
        "{text}"
    );
    assert!(text.contains("v∞ at arrival, km/s  3.333"), "{text}");
    // The cursor cell (16, 12): Δv 5, Keplerian 0.16 km/s lower; v∞ at arrival 2/3 of each.
    assert!(
        text.contains("v∞ at arrival: J2 3.333  Kep. 3.227  J2−Kep. +0.107 km/s"),
        "{text}"
    );
    a.update(Event::char('v')); // back to total Δv
    let cycle: Vec<Layer> = (0..3)
        .map(|_| {
            a.update(Event::char('c'));
            a.scan.as_ref().unwrap().layer
        })
        .collect();
    assert_eq!(cycle, [Layer::Kepler, Layer::Diff, Layer::J2]);
    a.update(Event::char('c'));
    let kep = screen(&mut a, 80, 24);
    assert!(kep.contains("total Δv, km/s, Keplerian"), "{kep}");
    // The Keplerian map's own scale: the lowest value is lower than J2's 5 km/s.
    let v = a.scan.as_ref().unwrap();
    let (lo, _) = v.range().unwrap();
    assert!(lo < 5.0 - 0.1, "{lo}");
    a.update(Event::char('c'));
    let diff = screen(&mut a, 80, 24);
    assert!(diff.contains("total Δv, km/s, J2 − Keplerian"), "{diff}");
    // J2 − Keplerian is 0.01 km/s per departure: 0 to 0.31 over the 32.
    assert!(
        diff.contains("total Δv, km/s  0.000 ██████████ 0.310"),
        "{diff}"
    );
    assert!(
        diff.contains("total Δv: J2 5.000  Kep. 4.840  J2−Kep. +0.160 km/s"),
        "{diff}"
    );

    // A leg that ends with a flyby: its arrival Δv is the flyby's, its mismatch a quantity.
    let mut f = flyby_app();
    f.update(Event::char('g'));
    let v = f.scan.as_mut().unwrap();
    assert!(v.arrival_flyby && !v.departure_flyby);
    assert_eq!(v.quantities().last(), Some(&Quantity::MismatchArrival));
    v.cycle_quantity(2);
    assert_eq!(v.quantity_label(), "arrival flyby Δv, km/s");
    v.cycle_quantity(-3);
    assert_eq!(
        v.quantity_label(),
        "arrival flyby |v∞ in| − |v∞ out|, km/s",
        "V from the first goes round to the last"
    );
    // The help lists the keys, from the key table.
    let help: Vec<String> = j2lambert::tui::ui::help::lines(&f)
        .iter()
        .map(|l| l.to_string())
        .collect();
    assert!(
        help.iter()
            .any(|l| l.contains("in the scan: v / V, c") && l.contains("Keplerian")),
        "{help:?}"
    );
}

/// Enter keeps the form the file gave the epochs: a date where the leg's departure was one
/// (or the scenario's epoch is one and the leg gave none), an offset where it was an offset;
/// an arrival given as a date stays a date.
#[test]
fn scan_view_enter_keeps_dates_as_dates() {
    use j2lambert::scenario::time::{EpochSpec, utc_text};
    let text = r#"name = "dated"
body = "jupiter"
epoch = "2031-07-01T00:00:00Z"

[[legs]]
name = "dated departure"
departure = { moon = "Ganymede" }
arrival = { moon = "Europa" }
depart_epoch = "2031-07-02T00:00:00Z"
tof = "3 d"

[[legs]]
name = "no departure epoch, arrival by date"
departure = "previous"
arrival = { moon = "Io" }
arrive_epoch = "2031-07-09T00:00:00Z"

[[legs]]
name = "offset departure"
departure = "previous"
arrival = { moon = "Europa" }
depart_epoch = "9 d"
tof = "2 d"
"#;
    let mut a = App::new(
        library(),
        Theme::default(),
        Scenario::parse(text, "dated.toml").unwrap(),
        Source::File("dated.toml".into()),
    );
    let take = |a: &mut App, leg: usize| -> (f64, f64) {
        a.leg_sel = leg;
        a.update(Event::char('g'));
        let v = a
            .scan
            .as_ref()
            .unwrap_or_else(|| panic!("the Scan view opens: {:?}", a.notice));
        let job = v.job;
        // A later departure and a longer tof: each leg still starts after the one before.
        a.update(key(KeyCode::Right));
        a.update(key(KeyCode::Up));
        let v = a.scan.as_ref().unwrap();
        let want = (v.grid.depart_tdb_s[v.cursor.0], v.grid.tof_s[v.cursor.1]);
        a.update(key(KeyCode::Enter));
        if let Some(job) = job {
            a.update(Event::Worker(WorkerMsg::Finished {
                job,
                cancelled: true,
                seconds: 0.1,
            }));
        }
        assert!(a.scan.is_none());
        want
    };
    let (depart, tof) = take(&mut a, 0);
    let leg = &a.scenario.legs[0];
    match &leg.depart_epoch {
        Some(EpochSpec::Date(d)) => {
            assert_eq!(d.text, utc_text(depart));
            assert!(
                d.text.ends_with('Z') && d.text.starts_with("2031-07-0"),
                "{}",
                d.text
            );
        }
        other => panic!("a date, not {other:?}"),
    }
    assert_eq!(leg.tof.as_ref().map(|d| d.seconds), Some(tof));
    let planned = a.legs[0].planned.as_ref().unwrap();
    assert!((planned.depart_tdb_s - depart).abs() < 1e-6);

    let (depart, tof) = take(&mut a, 1);
    let leg = &a.scenario.legs[1];
    assert!(
        matches!(&leg.depart_epoch, Some(EpochSpec::Date(_))),
        "the scenario epoch is a date: {:?}",
        leg.depart_epoch
    );
    match &leg.arrive_epoch {
        Some(EpochSpec::Date(d)) => assert_eq!(d.text, utc_text(depart + tof)),
        other => panic!("the arrival stays a date, not {other:?}"),
    }
    assert!(leg.tof.is_none());
    let planned = a.legs[1].planned.as_ref().expect("leg 2 plans");
    assert!((planned.tof_s - tof).abs() < 1e-6);

    let (depart, _) = take(&mut a, 2);
    match &a.scenario.legs[2].depart_epoch {
        Some(EpochSpec::Offset(d)) => {
            let epoch = a.scenario.epoch.as_ref().unwrap().tdb_s;
            assert!((d.seconds - (depart - epoch)).abs() < 1e-6, "{d:?}");
        }
        other => panic!("an offset stays an offset, not {other:?}"),
    }
    // Saved, the dates are ISO 8601 UTC text, and they load back to the same instants.
    let saved = a.scenario.to_toml().unwrap();
    assert!(
        saved.contains(&format!(
            "depart_epoch = \"{}\"",
            utc_text(depart_of(&a, 0))
        )),
        "{saved}"
    );
    let back = Scenario::parse(&saved, "back.toml").unwrap();
    let plan = back.scenario.plan().unwrap();
    for k in 0..3 {
        let p = plan.legs[k].as_ref().unwrap();
        assert!((p.depart_tdb_s - depart_of(&a, k)).abs() < 1e-3, "leg {k}");
    }
    // Undo takes each edit back.
    for _ in 0..3 {
        a.update(Event::char('u'));
    }
    assert_eq!(
        a.scenario,
        Scenario::parse(text, "dated.toml").unwrap().scenario
    );
}

fn depart_of(a: &App, k: usize) -> f64 {
    a.legs[k].planned.as_ref().unwrap().depart_tdb_s
}
