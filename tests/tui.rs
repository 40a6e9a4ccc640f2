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
use j2lambert::tui::theme::{Palette, Theme};
use j2lambert::tui::worker::{TrajectorySet, WorkerMsg};
use j2lambert::tui::{EventSource, Runner, buffer_text, capture, run_loop, spawn_worker};
use j2lambert::tui::{fig3, fig3_run};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::style::Color;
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
        t.draw(|f| j2lambert::tui::ui::draw(f, &a)).unwrap();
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
    a.update(Event::char('q'));
    assert!(a.should_quit);
}

#[test]
fn picking_a_body_replans_every_leg() {
    let mut a = solved_app();
    a.set_focus(Pane::Bodies);
    a.update(key(KeyCode::Down)); // earth
    a.update(key(KeyCode::Enter));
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
    assert!(text.contains("✓ 4/4"), "{text}");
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
        // The shipped tour's resonant first leg: hl does not converge on it.
        "✓ 3/4",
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

    // An error closes on any key, which does nothing else; Ctrl-C quits from any popup.
    a.popup = Some(Popup::Error {
        title: "t".into(),
        text: "x".into(),
    });
    let effects = a.update(Event::char('r'));
    assert!(effects.is_empty() && a.running.is_none() && a.popup.is_none());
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
