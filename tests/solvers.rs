//! The J2-perturbed Lambert solvers (sn, hl): known truths recovered on random Jupiter legs,
//! the two-body limit, leg validation, non-convergence reporting and the counters.

#[path = "support/cases.rs"]
mod cases;

use j2lambert::dynamics::{PropagationOptions, State, propagate, propagate_with_velocity_partials};
use j2lambert::kepler::{Branch, Direction, Transfer, min_tof_s, solve_lambert_branch};
use j2lambert::learn::library::ModelLibrary;
use j2lambert::solve::shooting::Stop;
use j2lambert::solve::verify::verification_options;
use j2lambert::solve::{
    JacobianKind, Leg, LegError, Method, Outcome, Solution, SolveError, SolveOptions, Stage,
    StageRun, StartPoint, Status, hl, shooting, solve, solve_with_model,
};
use j2lambert::{Body, Matrix3, Vector3};

fn jupiter() -> Body {
    Body::builtin("jupiter").unwrap()
}

/// Re-propagation of a solution's v0 at the verification's settings (the default tolerance):
/// the miss and the arrival velocity it must report. (The check against an integrator that
/// shares no code with this one is `tests/verification.rs`.)
fn repropagate(leg: &Leg, v0: &Vector3<f64>) -> (f64, Vector3<f64>) {
    let opts = verification_options(leg, SolveOptions::default().tol_km, &Default::default());
    let p = propagate(&leg.body, &State::new(leg.r0, *v0), leg.tof_s, &opts).unwrap();
    ((p.state.r - leg.rf).norm(), p.state.v)
}

/// `‖H^{-1}‖_2` at v0 (H = d rf / d v0 by the variational equations): how far a v0 can be
/// from the exact solution per km of miss, s^-1... i.e. (km/s) per km.
fn inverse_gain(leg: &Leg, v0: &Vector3<f64>) -> f64 {
    let (_, block) = propagate_with_velocity_partials(
        &leg.body,
        &State::new(leg.r0, *v0),
        leg.tof_s,
        &PropagationOptions::default(),
    )
    .unwrap();
    let h: Matrix3<f64> = block.fixed_view::<3, 3>(0, 0).into_owned();
    let sv = h.singular_values();
    1.0 / sv.min()
}

/// Checks the invariants every solution of a method must satisfy, whatever its outcome.
fn check_invariants(leg: &Leg, s: &Solution, opts: &SolveOptions) {
    check_outcome(leg, s, opts);
    check_stages(s);
}

/// The invariants of any solution, also one built from a hand-driven [`shooting::Shooter`].
fn check_outcome(leg: &Leg, s: &Solution, opts: &SolveOptions) {
    let (miss, vf) = repropagate(leg, &s.v0);
    assert!(
        (miss - s.miss_km).abs() <= 1e-9 * (1.0 + miss),
        "{} reported miss {} but v0 re-propagates to {miss}",
        s.method,
        s.miss_km
    );
    assert!((vf - s.vf).norm() <= 1e-9, "vf differs from re-propagation");
    assert_eq!(s.converged, s.status == Status::Converged);
    if s.converged {
        assert!(s.miss_km + s.integration_error_km < opts.tol_km);
        assert_eq!(s.reached, Some(leg.family()), "{:?}", s.message);
        assert!(!s.impact);
    }
    if s.converged {
        // A converged solution carries a message only to warn (a missing or out-of-range
        // network) or to tell fast's hand-overs between its stages.
        assert_eq!(
            s.message.is_some(),
            !s.notes.is_empty() || s.stages.len() > 1,
            "{:?} {:?}",
            s.message,
            s.stages
        );
        let last = s.stages.last().expect("a converged solve ran a stage");
        assert_eq!(last.outcome, Outcome::Converged, "{:?}", s.stages);
    } else {
        assert!(s.message.is_some());
    }
    assert_eq!(s.branch, leg.branch);
    // One entry per iterate; the last iteration has none when its step could not be
    // propagated (and that ended the solve).
    let n = s.residual_history.len();
    if s.method == Method::Fast {
        // fast records re-measurements and its fallback's restart as entries of their own,
        // and its early entries come from loose propagations (not the verified miss).
        assert!(
            n >= s.iterations.min(1),
            "{n} entries for {} iterations",
            s.iterations
        );
        return check_counters(s);
    }
    assert!(
        n == s.iterations + 1 || (n == s.iterations && !s.converged),
        "{n} entries for {} iterations",
        s.iterations
    );
    let best = s
        .residual_history
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    // The history holds the iteration's own measurements; the returned miss is the accurate
    // verification's, which differs from them by the iteration's integration error at most
    // (1e4 x rel_tol x |rf| x (N + 1), fast's ERROR_GAIN model, at the default 1e-12).
    let iteration_error = 1e4 * 1e-12 * leg.rf.norm() * (leg.revs as f64 + 1.0);
    assert!(
        (best - s.miss_km).abs() <= 1e-9 * (1.0 + best) + iteration_error,
        "returned miss {} is not the best of the history {best}",
        s.miss_km
    );
    check_counters(s);
}

/// The stages each method runs, and their costs within the solution's.
fn check_stages(s: &Solution) {
    let sum = |f: fn(&StageRun) -> usize| s.stages.iter().map(f).sum::<usize>();
    assert!(sum(|r| r.iterations) <= s.iterations, "{:?}", s.stages);
    assert!(sum(|r| r.propagations) <= s.propagations, "{:?}", s.stages);
    assert!(sum(|r| r.stm_propagations) <= s.stm_propagations);
    assert!(sum(|r| r.kepler_solves) <= s.kepler_solves);
    let stages: Vec<Stage> = s.stages.iter().map(|r| r.stage).collect();
    let fd = JacobianKind::ForwardDifference;
    match s.method {
        _ if s.stages.is_empty() => assert_eq!(s.status, Status::Impact, "no stage ran"),
        Method::Sn => assert_eq!(
            stages,
            [Stage::Newton {
                from: StartPoint::Keplerian,
                jacobian: fd
            }]
        ),
        Method::Dnn => assert!(
            matches!(
                stages[..],
                [Stage::Newton {
                    from: StartPoint::Network | StartPoint::Keplerian,
                    jacobian: JacobianKind::ForwardDifference
                }]
            ),
            "{stages:?}"
        ),
        Method::Hl => assert_eq!(stages, [Stage::Homotopy]),
        Method::Fast => {
            assert!(
                matches!(stages[0], Stage::VirtualTarget { .. }),
                "{stages:?}"
            );
            // Every stage but the last handed over (or, the plane search, passed its planes on).
            for r in &s.stages[..s.stages.len() - 1] {
                assert!(!r.outcome.converged(), "{:?}", s.stages);
            }
        }
    }
}

/// The per-method propagation and Keplerian-solve counts, and the timing.
fn check_counters(s: &Solution) {
    if !s.method.uses_network() {
        assert_eq!(s.guess_v0, s.kepler_v0);
    }
    match s.method {
        Method::Sn => {
            // The paper's 4 i + 1, and the accurate verifications.
            assert!(s.verifications >= 1);
            assert_eq!(s.propagations, 1 + 4 * s.iterations + s.verifications);
            assert_eq!(s.kepler_solves, 1);
        }
        Method::Hl => {
            assert_eq!(s.kepler_solves, 1 + s.iterations);
            assert!(s.verifications >= 1);
            assert!(s.propagations <= 1 + s.iterations + s.verifications);
        }
        Method::Dnn => {
            // The Keplerian miss for the network, then the paper's 4 i + 1 (or sn's count
            // when there is no network).
            let with_net = s.guess_v0 != s.kepler_v0;
            assert!(s.verifications >= 1);
            assert_eq!(
                s.propagations,
                1 + with_net as usize + 4 * s.iterations + s.verifications
            );
            assert_eq!(s.kepler_solves, 1);
        }
        Method::Fast => {
            // One Keplerian start and at most one solve per virtual-target iteration (and
            // hl's own start when it falls back to hl); at most one propagation with partials
            // per iteration (Broyden's first, its Newton fallback's, continuation's).
            assert!(s.kepler_solves >= 1 && s.kepler_solves <= 2 + s.iterations);
            assert!(s.stm_propagations <= 1 + s.iterations);
        }
    }
    if s.method != Method::Fast {
        assert_eq!(s.stm_propagations, 0);
    }
    assert!(s.seconds > 0.0 && s.seconds.is_finite());
}

/// Whether the leg's time of flight is within 1e-4 (relative) of its N-revolution minimum.
fn near_fold(leg: &Leg) -> bool {
    leg.revs > 0
        && leg.tof_s
            < (1.0 + 1e-4)
                * min_tof_s(
                    leg.body.mu_km3_s2,
                    &leg.r0,
                    &leg.rf,
                    leg.revs,
                    leg.direction,
                    None,
                )
                .unwrap()
}

#[derive(Default, Debug)]
struct Tally {
    cases: usize,
    converged: usize,
    /// Converged to the generating v0 within 1e-6 km/s.
    truth: usize,
    /// Converged to the generating v0, but only within the miss's reach ‖H^-1‖ miss > 1e-6.
    truth_ill_conditioned: usize,
    /// Converged to another solution of the same leg.
    other: usize,
    /// ... of which the Keplerian start was already more than 1 km/s from the truth (the
    /// start lies on another solution's side, e.g. a transfer angle near 180 deg).
    other_far_start: usize,
    iterations: usize,
    /// Not converged on a leg within 1e-4 (relative) of the N-revolution minimum time of
    /// flight, where the Left and Right Keplerian solutions merge (hl's known failure mode:
    /// the aim point it needs lies beyond the fold, where the N-revolution Keplerian problem
    /// is infeasible).
    failed_near_fold: usize,
}

#[test]
fn recovers_known_truths_on_random_jupiter_legs() {
    let body = jupiter();
    let opts = SolveOptions::default();
    let per_n = 8;
    let lib = ModelLibrary::builtin();
    let model = lib.get("jupiter").map(|e| &e.guess);
    assert!(model.is_some(), "the Jupiter model is built in");
    let mut tallies = [
        Tally::default(),
        Tally::default(),
        Tally::default(),
        Tally::default(),
    ];
    for revs in 0..=10u32 {
        for case in cases::draw_many(7, &body, revs, per_n) {
            let methods = [Method::Sn, Method::Hl, Method::Dnn, Method::Fast];
            for (k, method) in methods.into_iter().enumerate() {
                let s = solve_with_model(&case.leg, method, &opts, model).unwrap();
                check_invariants(&case.leg, &s, &opts);
                assert_eq!(s.kepler_v0, case.v0_kepler);
                let t = &mut tallies[k];
                t.cases += 1;
                if !s.converged && near_fold(&case.leg) {
                    t.failed_near_fold += 1;
                }
                if !s.converged {
                    eprintln!(
                        "{method} N={revs} {}: {}",
                        case.leg.branch,
                        s.message.as_deref().unwrap_or("")
                    );
                    continue;
                }
                t.converged += 1;
                t.iterations += s.iterations;
                let dv = (s.v0 - case.v0_true).norm();
                let reach = 2.0 * inverse_gain(&case.leg, &case.v0_true) * s.miss_km;
                if dv <= 1e-6 {
                    t.truth += 1;
                } else if dv <= reach {
                    t.truth_ill_conditioned += 1;
                } else {
                    t.other += 1;
                    if (case.v0_kepler - case.v0_true).norm() > 1.0 {
                        t.other_far_start += 1;
                    }
                    eprintln!(
                        "{method} N={revs} {}: converged to another solution, |v0 - truth| = \
                         {dv:.3e} km/s (Keplerian start {:.3e} km/s from the truth)",
                        case.leg.branch,
                        (case.v0_kepler - case.v0_true).norm()
                    );
                }
            }
        }
    }
    let [sn, hl, dnn, fast] = &tallies;
    eprintln!("sn: {sn:?}\nhl: {hl:?}\ndnn: {dnn:?}\nfast: {fast:?}");
    // The network-seeded methods converge everywhere (the paper's claim for dnn; fast falls
    // back to dnn's correction when its own stalls), mostly to the generating solution.
    assert_eq!(fast.converged, fast.cases, "fast: {fast:?}");
    assert_eq!(
        dnn.converged + dnn.failed_near_fold,
        dnn.cases,
        "dnn: {dnn:?}"
    );
    assert!(
        fast.other <= 3 && dnn.other <= 3,
        "dnn {dnn:?}, fast {fast:?}"
    );
    eprintln!(
        "sn convergence ratio {:.3}, hl {:.3}",
        sn.converged as f64 / sn.cases as f64,
        hl.converged as f64 / hl.cases as f64
    );
    assert_eq!(
        hl.converged + hl.failed_near_fold,
        hl.cases,
        "hl must converge on every case away from the fold"
    );
    assert!(hl.failed_near_fold <= 1);
    // Another solution is acceptable only rarely: near the fold the Left / Right labels of the
    // generating arc and of the solution the Keplerian start leads to can differ, and a
    // Keplerian start far from the truth (transfer angle near 180 deg) leads elsewhere.
    assert!(hl.other <= 2 && sn.other <= 3, "sn {sn:?}, hl {hl:?}");
    assert!(hl.truth + hl.truth_ill_conditioned + hl.other + hl.failed_near_fold == hl.cases);
    assert!(
        sn.converged * 10 >= sn.cases * 9,
        "sn converged on only {} of {}",
        sn.converged,
        sn.cases
    );
}

#[test]
fn two_body_limit_returns_the_keplerian_solution() {
    let body = jupiter().without_j2();
    let opts = SolveOptions::default();
    let mut worst = 0.0f64;
    for revs in [0u32, 1, 3, 10] {
        for case in cases::draw_many(11, &body, revs, 4) {
            let kep = solve_lambert_branch(
                body.mu_km3_s2,
                &Transfer::new(
                    case.leg.r0,
                    case.leg.rf,
                    case.leg.tof_s,
                    revs,
                    case.leg.branch,
                    case.leg.direction,
                ),
            )
            .unwrap();
            for method in Method::ALL.iter().copied() {
                let s = solve(&case.leg, method, &opts).unwrap();
                check_invariants(&case.leg, &s, &opts);
                assert!(s.converged, "{method} N={revs}: {:?}", s.message);
                // fast's first iterates are propagated loosely, so it may re-measure the exact
                // Keplerian velocity at tighter tolerances before it verifies it.
                let cap = if method == Method::Fast { 4 } else { 1 };
                assert!(s.iterations <= cap, "{method} N={revs}: {}", s.iterations);
                let d = (s.v0 - kep.v0).norm();
                worst = worst.max(d);
                // fast may stop at another velocity within the tolerance (its last step came
                // from a loose propagation): a metre at arrival is ~1e-9 km/s at departure.
                let bound = if method == Method::Fast { 1e-8 } else { 1e-9 };
                assert!(d <= bound, "{method} N={revs}: |v0 - Kepler| = {d:e}");
                // The generating velocity is the same solution (to the integrator's accuracy).
                assert!((s.v0 - case.v0_true).norm() <= 1e-8);
            }
        }
    }
    eprintln!("two-body limit: largest |v0 - Keplerian v0| {worst:e} km/s");
}

fn good_leg() -> Leg {
    let body = jupiter();
    let r = body.radius_km;
    Leg::new(
        body,
        Vector3::new(10.0 * r, 0.0, 0.0),
        Vector3::new(-3.0 * r, 12.0 * r, 2.0 * r),
        3.0 * 86400.0,
        0,
        Branch::Single,
    )
}

fn leg_error(leg: &Leg) -> String {
    let e = leg.validate().unwrap_err();
    let via_solve = solve(leg, Method::Sn, &SolveOptions::default()).unwrap_err();
    assert_eq!(via_solve, SolveError::Leg(e.clone()));
    e.to_string()
}

#[test]
fn bad_legs_are_rejected_naming_the_field_and_value() {
    assert!(good_leg().validate().is_ok());
    let r = jupiter().radius_km;

    let mut l = good_leg();
    l.r0.y = f64::NAN;
    let e = leg_error(&l);
    assert!(e.contains("field r0") && e.contains("NaN"), "{e}");

    let mut l = good_leg();
    l.r0 = Vector3::new(0.5 * r, 0.0, 0.0);
    let e = leg_error(&l);
    assert!(e.contains("field r0") && e.contains("35746"), "{e}");

    let mut l = good_leg();
    l.rf = Vector3::new(0.0, 0.0, r);
    let e = leg_error(&l);
    assert!(e.contains("field rf") && e.contains("71492"), "{e}");

    for tof in [-5.0, 0.0, f64::INFINITY, f64::NAN] {
        let mut l = good_leg();
        l.tof_s = tof;
        let e = leg_error(&l);
        assert!(
            e.contains("field tof") && e.contains(&tof.to_string()),
            "{e}"
        );
    }

    let mut l = good_leg();
    l.branch = Branch::Left;
    let e = leg_error(&l);
    assert!(e.contains("field branch") && e.contains("left"), "{e}");
    let mut l = good_leg();
    l.revs = 2;
    l.tof_s = 1e8;
    let e = leg_error(&l);
    assert!(e.contains("field branch") && e.contains("single"), "{e}");

    let mut l = good_leg();
    l.normal = Some(Vector3::zeros());
    let e = leg_error(&l);
    assert!(e.contains("field normal"), "{e}");

    // Infeasible N: the error names N and the minimum time of flight for it.
    let mut l = good_leg();
    l.revs = 10;
    l.branch = Branch::Right;
    let min = min_tof_s(
        l.body.mu_km3_s2,
        &l.r0,
        &l.rf,
        10,
        Direction::Prograde,
        None,
    )
    .unwrap();
    let err = l.validate().unwrap_err();
    match &err {
        LegError::Infeasible {
            revs, min_tof_s, ..
        } => {
            assert_eq!(*revs, 10);
            assert_eq!(*min_tof_s, min);
        }
        other => panic!("expected Infeasible, got {other:?}"),
    }
    let e = err.to_string();
    assert!(
        e.contains("field revs") && e.contains("10-revolution") && e.contains(&min.to_string()),
        "{e}"
    );
    // Just above the minimum it is feasible.
    l.tof_s = min * 1.001;
    assert!(l.validate().is_ok());
}

#[test]
fn degenerate_plane_needs_a_normal_and_is_solvable_with_one() {
    let body = jupiter();
    let r = body.radius_km;
    let opts = SolveOptions::default();
    let rf = Vector3::new(-15.0 * r, 0.0, 0.0);
    // 180 deg transfers (rf = -k r0). (At 360 deg, rf = k r0, the only conics are
    // rectilinear, through the centre.) In the equator J2 keeps the arc in the plane; in a
    // plane tilted about the line of r0 it does not, and the out-of-plane sensitivity at
    // 180 deg is small, which makes the problem ill-conditioned.
    let equator = Vector3::z();
    let tilt = 0.4f64;
    let tilted = Vector3::new(0.0, -tilt.sin(), tilt.cos());
    for (normal, tof, revs, branch, hl_must_converge) in [
        (equator, 4.0 * 86400.0, 0, Branch::Single, true),
        (equator, 30.0 * 86400.0, 2, Branch::Left, true),
        (equator, 30.0 * 86400.0, 2, Branch::Right, true),
        (tilted, 4.0 * 86400.0, 0, Branch::Single, false),
    ] {
        let mut leg = Leg::new(
            body.clone(),
            Vector3::new(10.0 * r, 0.0, 0.0),
            rf,
            tof,
            revs,
            branch,
        );
        let e = leg.validate().unwrap_err();
        assert!(matches!(e, LegError::DegeneratePlane { .. }), "{e:?}");
        let msg = e.to_string();
        assert!(msg.contains("normal") && msg.contains("parallel"), "{msg}");
        leg.normal = Some(normal);
        leg.validate().unwrap();
        for method in Method::ALL.iter().copied() {
            let s = solve(&leg, method, &opts).unwrap();
            check_invariants(&leg, &s, &opts);
            eprintln!(
                "{method} N={revs} {branch} normal {normal:?}: converged {} in {} iterations, \
                 miss {} km {:?}",
                s.converged, s.iterations, s.miss_km, s.message
            );
            // hl's virtual target is ill-conditioned at 180 deg out of the equator (the aim
            // point's plane through r0 is fixed by its small offset from the line of r0): it
            // may stall there, but then it must say so.
            if method == Method::Sn || hl_must_converge {
                assert!(s.converged, "{method}: {:?}", s.message);
            } else {
                let stalled = matches!(
                    s.stages.last().map(|r| &r.outcome),
                    Some(Outcome::Stopped(Stop::HomotopyStalled { .. }))
                );
                assert!(s.converged || stalled, "{:?}", s.stages);
            }
        }
    }
}

/// A hard case: an N = 10 leg whose Keplerian start misses by more than 5000 km.
fn hard_case() -> cases::Case {
    (0..)
        .map(|k| cases::draw_many(3 + k, &jupiter(), 10, 1).remove(0))
        .find(|c| repropagate(&c.leg, &c.v0_kepler).0 > 5000.0)
        .unwrap()
}

#[test]
fn iteration_cap_reports_non_convergence_with_the_residual() {
    let case = hard_case();
    let opts = SolveOptions {
        max_iterations: Some(1),
        ..SolveOptions::default()
    };
    for method in Method::ALL.iter().copied() {
        let s = solve(&case.leg, method, &opts).unwrap();
        check_invariants(&case.leg, &s, &opts);
        assert!(!s.converged);
        assert_eq!(s.iterations, 1);
        let last = &s.stages.last().unwrap().outcome;
        assert_eq!(
            *last,
            Outcome::Stopped(Stop::CapReached { cap: 1 }),
            "{method}"
        );
        // Cause first, with the residual.
        let msg = s.message.clone().unwrap();
        let verdict = format!(
            "not converged: reached the iteration cap (1) with residual {} km",
            j2lambert::solve::sig4(s.miss_km)
        );
        assert!(msg.starts_with(&verdict), "{method}: {msg}");
        let (miss, _) = repropagate(&case.leg, &s.v0);
        assert_eq!(miss, s.miss_km);
    }
    // The defaults converge on it.
    for method in Method::ALL.iter().copied() {
        let s = solve(&case.leg, method, &SolveOptions::default()).unwrap();
        assert!(s.converged, "{method}: {:?}", s.message);
    }
}

#[test]
fn the_best_iterate_is_returned_not_the_last() {
    // An sn iteration whose first Newton step overshoots: with a cap of 1 the Keplerian start
    // must come back.
    let opts = SolveOptions {
        max_iterations: Some(1),
        ..SolveOptions::default()
    };
    let found = (0..400u64).find_map(|k| {
        let case = cases::draw_many(100 + k, &jupiter(), 10, 1).remove(0);
        let s = solve(&case.leg, Method::Sn, &opts).unwrap();
        (s.residual_history[1] > s.residual_history[0]).then_some((case, s))
    });
    let (case, s) = found.expect("an overshooting first step among 400 N = 10 legs");
    check_invariants(&case.leg, &s, &opts);
    assert_eq!(s.v0, s.kepler_v0);
    // The start's miss, as the accurate verification measures it.
    let (miss, _) = repropagate(&case.leg, &s.kepler_v0);
    assert_eq!(s.miss_km, miss);
    assert!((s.miss_km - s.residual_history[0]).abs() < 1e-3 * s.miss_km);
}

#[test]
fn hl_schedule_and_counters() {
    let case = hard_case();
    let opts = SolveOptions::default();
    let s = solve(&case.leg, Method::Hl, &opts).unwrap();
    check_invariants(&case.leg, &s, &opts);
    assert!(s.converged);
    // The accepted iterate's miss never grows.
    for w in s.residual_history.windows(2) {
        assert!(w[1] <= w[0], "{:?}", s.residual_history);
    }
    // A fixed small fraction (no growth) still converges, in more iterations.
    let slow = hl::Schedule {
        initial: 0.05,
        first_shift: f64::INFINITY,
        grow: 1.0,
        ..hl::Schedule::default()
    };
    let t = hl::solve_with(&case.leg, &opts, &slow).unwrap();
    check_invariants(&case.leg, &t, &opts);
    assert!(t.converged && t.iterations > s.iterations);
    assert!((t.v0 - s.v0).norm() < 1e-5);
}

#[test]
fn method_names_round_trip_and_options_default_to_the_paper() {
    for m in Method::ALL {
        assert_eq!(m.to_string().parse::<Method>().unwrap(), *m);
        assert_eq!(serde_json::to_string(m).unwrap(), format!("\"{m}\""));
    }
    assert_eq!("HL".parse::<Method>().unwrap(), Method::Hl);
    let e = "newton".parse::<Method>().unwrap_err();
    assert_eq!(e.given, "newton");
    let e = e.to_string();
    assert!(
        e.contains("'newton'") && e.contains("known methods: fast"),
        "{e}"
    );
    let o = SolveOptions::default();
    assert_eq!(o.tol_km, 1e-3);
    assert_eq!(o.cap(Method::Sn), 2000);
    assert_eq!(o.cap(Method::Hl), 10000);
    assert_eq!(shooting::FD_STEP_KM_S, 1e-6);
}

#[test]
fn shooter_pieces_for_other_methods_verify_afresh() {
    // A method that iterates with the variational Jacobian (one propagation with partials
    // per iteration) must have its best iterate verified by a separate plain propagation.
    let case = hard_case();
    let opts = SolveOptions::default();
    let reference = solve(&case.leg, Method::Sn, &opts).unwrap();
    let mut sh = shooting::Shooter::new(&case.leg, &opts);
    let kep = sh.keplerian().unwrap();
    let stop = sh.newton(kep.v0, shooting::Jacobian::VelocityPartials, 50);
    assert_eq!(stop, shooting::Stop::Converged);
    let s = sh.finish(Method::Sn, kep.v0, kep.v0, stop);
    assert!(s.converged, "{:?}", s.message);
    assert!(s.verifications >= 1);
    assert_eq!(
        s.propagations, s.verifications,
        "only verifications are plain"
    );
    assert_eq!(s.stm_propagations, s.iterations + 1);
    assert_eq!(repropagate(&case.leg, &s.v0).0, s.miss_km);
    assert!((s.v0 - reference.v0).norm() < 1e-6);

    // Iterating at a looser tolerance: the verification runs at the leg's own.
    let mut sh = shooting::Shooter::new(&case.leg, &opts);
    sh.iteration_propagation = PropagationOptions {
        rel_tol: 1e-9,
        abs_tol: 1e-9,
        ..PropagationOptions::default()
    };
    let kep = sh.keplerian().unwrap();
    let stop = sh.newton(
        kep.v0,
        shooting::Jacobian::ForwardDifference {
            dv_km_s: shooting::FD_STEP_KM_S,
        },
        50,
    );
    let s = sh.finish(Method::Sn, kep.v0, kep.v0, stop);
    assert_eq!(s.propagations, 1 + 4 * s.iterations + s.verifications);
    assert_eq!(repropagate(&case.leg, &s.v0).0, s.miss_km);
    assert_eq!(
        s.converged,
        s.miss_km + s.integration_error_km < opts.tol_km
    );
}

/// A leg of the default bench 0.26 deg from 180 deg (N = 7), where the Keplerian plane is far
/// from the true one (|v_kepler - v_true| = 0.64 km/s): Newton from the Keplerian solution
/// does not converge, from the plane search's first start it does, and `fast` takes that
/// route.
#[test]
fn plane_search_starts_newton_on_a_near_180_degree_leg() {
    use j2lambert::bench::{DEFAULT_SEED, case_at};
    use j2lambert::learn::ranges::SampleRanges;
    use j2lambert::solve::plane_search::{ROOT_TOLERANCE, plane_starts};
    let body = jupiter();
    let c = case_at(
        &body,
        &SampleRanges::default_for("jupiter"),
        7,
        DEFAULT_SEED,
        547,
    );
    let leg = &c.leg;
    let sin = leg.r0.normalize().cross(&leg.rf.normalize()).norm();
    assert!(sin < 1e-2, "not a near-180-degree leg: sin {sin}");
    assert!((c.v0_kepler - c.v0_true).norm() > 0.3);
    let opts = SolveOptions::default();
    let cap = 12;

    let mut from_kepler = shooting::Shooter::new(leg, &opts);
    let stop = from_kepler.newton(c.v0_kepler, shooting::Jacobian::VelocityPartials, cap);
    assert_ne!(stop, shooting::Stop::Converged);

    let mut sh = shooting::Shooter::new(leg, &opts);
    let starts = plane_starts(&mut sh);
    assert!(!starts.is_empty());
    assert!(starts.windows(2).all(|w| w[0].miss_km <= w[1].miss_km));
    assert_eq!(
        sh.iteration_propagation, opts.propagation,
        "tolerance restored"
    );
    assert!(sh.propagations >= j2lambert::solve::plane_search::SCAN_PLANES - 1);
    // Each start lies in the plane through r0 it names, and its arrival has (nearly) no
    // out-of-plane miss.
    for s in &starts {
        let p = propagate(
            &leg.body,
            &State::new(leg.r0, s.v0),
            leg.tof_s,
            &opts.propagation,
        )
        .unwrap();
        let n = p.state.r.cross(&p.state.v).normalize();
        let oop = (p.state.r - leg.rf).dot(&n).abs();
        assert!(
            oop < (10.0 * ROOT_TOLERANCE * s.miss_km).max(10.0),
            "{oop} km"
        );
    }
    let searched = sh.iterations;
    sh.begin(Stage::Newton {
        from: StartPoint::Plane {
            index: 1,
            psi_deg: starts[0].psi_rad.to_degrees(),
        },
        jacobian: JacobianKind::VelocityPartials,
    });
    let stop = sh.newton(
        starts[0].v0,
        shooting::Jacobian::VelocityPartials,
        sh.iterations + cap,
    );
    assert_eq!(stop, shooting::Stop::Converged);
    let s = sh.finish(Method::Fast, c.v0_kepler, starts[0].v0, stop);
    assert!(s.converged);
    assert_eq!(s.stages.len(), 1);
    assert_eq!(s.stages[0].outcome, Outcome::Converged);
    assert_eq!(s.stages[0].iterations, s.iterations - searched);
    check_outcome(leg, &s, &opts);

    let lib = ModelLibrary::builtin();
    let model = lib.get("jupiter").map(|m| &m.guess);
    let fast = solve_with_model(leg, Method::Fast, &opts, model).unwrap();
    check_invariants(leg, &fast, &opts);
    assert!(fast.converged);
    assert!(
        fast.stages
            .iter()
            .any(|r| matches!(r.stage, Stage::PlaneSearch { planes } if planes > 0)),
        "{:?}",
        fast.stages
    );
    assert!(
        matches!(
            fast.stages.last().unwrap().stage,
            Stage::Newton {
                from: StartPoint::Plane { .. },
                ..
            }
        ),
        "{:?}",
        fast.stages
    );
    assert!(fast.iterations < 40, "{} iterations", fast.iterations);
}

/// The other branch (the one the leg was not drawn on) of case `k` of the default Jupiter bench
/// at N = `revs`.
fn other_branch_of_bench_leg(revs: u32, k: usize) -> Leg {
    use j2lambert::bench::{DEFAULT_SEED, case_at};
    use j2lambert::learn::ranges::SampleRanges;
    let c = case_at(
        &jupiter(),
        &SampleRanges::default_for("jupiter"),
        revs,
        DEFAULT_SEED,
        k,
    );
    let branch = if c.leg.branch == Branch::Left {
        Branch::Right
    } else {
        Branch::Left
    };
    Leg { branch, ..c.leg }
}

/// A fallback that fails still shows in the solution: on an other-branch leg of the default
/// bench (Jupiter, N = 11, case 43) with no solution fast finds, hl's homotopy and J2
/// continuation both run and fail, and each is a stage of the result whose counts are in the
/// solution's and whose reason is in its message. (If fast one day solves this leg, pick
/// another whose continuation stalls, as in the test below.)
#[test]
fn failed_fallbacks_are_stages_of_the_result() {
    let leg = other_branch_of_bench_leg(11, 43);
    let opts = SolveOptions::default();
    let s = solve(&leg, Method::Fast, &opts).unwrap();
    check_invariants(&leg, &s, &opts);
    assert_eq!(s.status, Status::NotConverged, "{:?}", s.message);
    let n = s.stages.len();
    assert!(n >= 3, "{:?}", s.stages);
    let (hl, cont) = (&s.stages[n - 2], &s.stages[n - 1]);
    assert_eq!(hl.stage, Stage::Homotopy);
    assert!(
        matches!(hl.outcome, Outcome::Stopped(_)),
        "{:?}",
        hl.outcome
    );
    assert!(hl.iterations > 0 && hl.propagations > 0);
    assert_eq!(cont.stage, Stage::Continuation);
    assert!(
        matches!(
            cont.outcome,
            Outcome::Stopped(shooting::Stop::ContinuationStalled { .. })
        ),
        "{:?}",
        cont.outcome
    );
    assert!(cont.stm_propagations > 0);
    // Every iteration of the solve belongs to a stage.
    let staged: usize = s.stages.iter().map(|r| r.iterations).sum();
    assert_eq!(staged, s.iterations, "{:?}", s.stages);
    let msg = s.message.unwrap();
    assert!(msg.contains("hl's homotopy"), "{msg}");
    assert!(msg.contains("J2 continuation stalled at"), "{msg}");
}

/// J2 continuation ends at the first stage whose iterate heads through the body, instead of
/// halving its λ step towards the same family below the surface: on the other branch of a
/// default-bench leg (Jupiter, N = 4, case 69) its first stage, at a quarter of J2, heads into
/// Jupiter, and the continuation stops there, saying where. (If fast one day solves this leg,
/// pick another: a temporary loop over `bench::case_at` that prints the solves whose last
/// stage is `ContinuationImpact` finds them.)
#[test]
fn continuation_stops_where_its_family_heads_through_the_body() {
    let leg = other_branch_of_bench_leg(4, 69);
    let opts = SolveOptions::default();
    let s = solve(&leg, Method::Fast, &opts).unwrap();
    check_invariants(&leg, &s, &opts);
    assert!(!s.converged, "{:?}", s.message);
    let cont = s.stages.last().unwrap();
    assert_eq!(cont.stage, Stage::Continuation, "{:?}", s.stages);
    let Outcome::Stopped(shooting::Stop::ContinuationImpact {
        lambda,
        min_radius_km,
        limit_km,
    }) = cont.outcome
    else {
        panic!("{:?}", cont.outcome);
    };
    assert!(lambda > 0.0 && lambda <= 1.0, "{lambda}");
    assert_eq!(limit_km, leg.min_radius());
    assert!(min_radius_km < limit_km, "{min_radius_km} {limit_km}");
    // At most one stage's Newton run: no halved steps after the impact.
    assert!(
        cont.iterations <= j2lambert::solve::continuation::STAGE_CAP,
        "{cont:?}"
    );
    let msg = s.message.unwrap();
    assert!(
        msg.contains("J2 continuation headed through the body at"),
        "{msg}"
    );
}

/// A hand-over's words round like the rest of a solver's message (4 significant figures): the
/// virtual target's aim point moved where no N-revolution transfer fits.
#[test]
fn an_infeasible_aim_point_reads_in_four_figures() {
    let h = j2lambert::solve::Handover::AimInfeasible {
        error: j2lambert::kepler::LambertError::Infeasible {
            revs: 18,
            min_tof_s: 11_699_100.227_139_598,
        },
    };
    let text = h.to_string();
    assert!(
        text.contains("no 18-revolution Keplerian solution"),
        "{text}"
    );
    assert!(text.contains("at least 1.170e7 s"), "{text}");
    assert!(!text.contains("11699100"), "{text}");
}

/// A Keplerian impact is a verdict on the arcs near the Keplerian solution, and its message
/// claims no more: on the other branch of a default-bench leg (Jupiter, N = 10, case 64) the
/// Keplerian solution passes 11,960 km from the centre, so every method returns `impact` at
/// once, yet the family has a J2 solution above the surface 3.7 km/s away. Its v0 below was
/// found by `cargo run --release --example partner_branch` (following the drawn solution through
/// the tof fold; regenerate it there if `bench::case_at` changes), and both the accurate
/// verification and the independent reference integrator confirm it.
#[test]
fn a_keplerian_impact_claims_only_the_arcs_near_it() {
    let leg = other_branch_of_bench_leg(10, 64);
    let opts = SolveOptions::default();
    let s = solve(&leg, Method::Fast, &opts).unwrap();
    assert_eq!(s.status, Status::Impact, "{:?}", s.message);
    let msg = s.message.clone().unwrap();
    assert!(msg.contains("near it go through the body"), "{msg}");
    assert!(!msg.contains("no arc of this family clears"), "{msg}");
    let v = Vector3::new(
        -1.024_048_800_473_189_6e1,
        1.563_052_355_478_644_6,
        -4.437_044_028_061_235,
    );
    let vo = verification_options(&leg, opts.tol_km, &opts.propagation);
    let ver = j2lambert::solve::verify::verify(&leg, &v, &vo).unwrap();
    assert_eq!(ver.family, leg.family());
    assert!(
        ver.propagation.min_radius_km > leg.min_radius(),
        "{}",
        ver.propagation.min_radius_km
    );
    assert!(ver.miss_km < 0.01, "{}", ver.miss_km);
    let b = &leg.body;
    let arc = j2lambert::reference::propagate_reference(
        b.mu_km3_s2,
        b.radius_km,
        b.j2,
        leg.r0.into(),
        v.into(),
        leg.tof_s,
    );
    let miss_km = (Vector3::from(arc.r) - leg.rf).norm();
    assert!(miss_km < 0.01, "{miss_km}");
    assert!(
        arc.min_radius_km > leg.min_radius(),
        "{}",
        arc.min_radius_km
    );
}
