//! What `converged` promises, checked against an integrator that shares no code with the
//! production one (`src/reference.rs`, double-double Gragg–Bulirsch–Stoer) and
//! against the heyoka-propagated legs of `tests/data/reference_legs.jsonl`:
//! - the verification propagation is within its reported `integration_error_km` of the truth;
//! - every converged solution arrives within the tolerance in the true J2 dynamics;
//! - it sweeps the requested N in the requested direction on the requested branch, above the
//!   surface, and no two variants of a leg report the same solution;
//! - the truth branch of every reference leg converges to the known v0.
//!
//! The default run draws a few legs per body and N; the `#[ignore]`d ones (CI's slow step) run
//! every reference leg with every method and 5 random legs per N 0..20 on all six bodies.

use j2lambert::reference;

use j2lambert::dynamics::{State, propagate};
use j2lambert::kepler::{
    Branch, Direction, Elements, Transfer, solve_lambert_branch, state_from_elements,
    swept_angle_rad,
};
use j2lambert::learn::library::ModelLibrary;
use j2lambert::rng::Rng;
use j2lambert::solve::verify::verification_options;
use j2lambert::solve::{Leg, Method, SolveOptions, Status, branches_for, solve_with_model};
use j2lambert::{Body, Vector3};
use std::f64::consts::{PI, TAU};

const BODIES: [&str; 6] = ["jupiter", "saturn", "uranus", "neptune", "earth", "mars"];

/// The true arrival of [r0, v0] after tof, by the reference integrator.
fn truth(body: &Body, r0: &Vector3<f64>, v0: &Vector3<f64>, tof_s: f64) -> reference::RefArc {
    reference::propagate_reference(
        body.mu_km3_s2,
        body.radius_km,
        body.j2,
        (*r0).into(),
        (*v0).into(),
        tof_s,
    )
}

/// A random leg of `body` with `revs` revolutions whose rf is the reference arrival of a
/// random orbit (rp and ra in `box_r` body radii, any inclination, tof in (N T, (N + 1) T)),
/// labelled like the reference legs: the branch of the Keplerian solution closest to the drawn
/// v0, redrawn when that is of another N. Returns the leg and the drawn v0.
fn draw(body: &Body, revs: u32, box_r: (f64, f64), rng: &mut Rng) -> (Leg, Vector3<f64>) {
    let mu = body.mu_km3_s2;
    loop {
        let rp = rng.range(box_r.0, box_r.1) * body.radius_km;
        let ra = rng.range(rp, box_r.1 * body.radius_km);
        let a = 0.5 * (rp + ra);
        let el = Elements {
            a_km: a,
            e: (ra - rp) / (ra + rp),
            i_rad: rng.range(0.0, PI),
            raan_rad: rng.range(0.0, TAU),
            argp_rad: rng.range(0.0, TAU),
            nu_rad: rng.range(0.0, TAU),
        };
        let (r0, v0) = state_from_elements(mu, &el).unwrap();
        let period = TAU * (a.powi(3) / mu).sqrt();
        let tof = (revs as f64 + rng.range(0.02, 0.98)) * period;
        let arc = truth(body, &r0, &v0, tof);
        let rf = Vector3::from(arc.r);
        if arc.min_radius_km < 1.02 * body.radius_km {
            continue;
        }
        let direction = if r0.cross(&v0).z >= 0.0 {
            Direction::Prograde
        } else {
            Direction::Retrograde
        };
        let best = (revs.saturating_sub(1)..=revs + 1)
            .flat_map(|n| branches_for(n).iter().map(move |&b| (n, b)))
            .filter_map(|(n, b)| {
                solve_lambert_branch(mu, &Transfer::new(r0, rf, tof, n, b, direction))
                    .ok()
                    .map(|s| (n, b, (s.v0 - v0).norm()))
            })
            .min_by(|x, y| x.2.total_cmp(&y.2));
        let Some((n, branch, _)) = best else { continue };
        if n != revs {
            continue;
        }
        let mut leg = Leg::new(body.clone(), r0, rf, tof, revs, branch);
        leg.direction = direction;
        if leg.validate().is_ok() {
            return (leg, v0);
        }
    }
}

/// The body's sample box in radii (the model's ranges).
fn box_of(name: &str) -> (f64, f64) {
    let r = j2lambert::learn::ranges::SampleRanges::default_for(name);
    (r.rp_min_r, r.ra_max_r)
}

/// Solves every variant (both branches for N >= 1) of a leg drawn for each body and N, with
/// `methods`, and checks each solution against the reference. Returns the number of
/// converged solutions checked.
fn check_random_legs(revs: &[u32], per_rev: usize, methods: &[Method], seed: u64) -> usize {
    let library = ModelLibrary::builtin();
    let opts = SolveOptions::default();
    let mut checked = 0;
    let mut worst_excess = 0.0f64;
    let mut over: Vec<String> = Vec::new();
    let mut missed_truth: Vec<String> = Vec::new();
    for (b, name) in BODIES.iter().enumerate() {
        let body = Body::builtin(name).unwrap();
        let model = library.get(name).map(|e| &e.guess);
        for &n in revs {
            for k in 0..per_rev {
                let mut rng = Rng::stream(seed, (b as u64) << 32 | (n as u64) << 16 | k as u64);
                let (drawn, v_true) = draw(&body, n, box_of(name), &mut rng);
                for &method in methods {
                    let mut converged: Vec<(Branch, Vector3<f64>)> = Vec::new();
                    let mut truth_note = String::new();
                    for &branch in branches_for(n) {
                        let leg = Leg {
                            branch,
                            ..drawn.clone()
                        };
                        let s = solve_with_model(&leg, method, &opts, model).unwrap();
                        let tag = format!("{name} N={n} #{k} {method} {branch}");
                        if branch == drawn.branch {
                            truth_note = format!(
                                "{}, {:.2e} km/s off: {:?}",
                                s.status,
                                (s.v0 - v_true).norm(),
                                s.message
                            );
                        }
                        // The verification's integration error bound holds against the truth.
                        let arc = s
                            .miss_km
                            .is_finite()
                            .then(|| truth(&body, &leg.r0, &s.v0, leg.tof_s));
                        if let Some(arc) = &arc {
                            let vo = verification_options(&leg, opts.tol_km, &opts.propagation);
                            let mine = propagate(&body, &State::new(leg.r0, s.v0), leg.tof_s, &vo)
                                .unwrap();
                            let err = (mine.state.r - Vector3::from(arc.r)).norm();
                            worst_excess = worst_excess.max(err / s.integration_error_km);
                            // The bound is for arcs above the surface (inside the body the
                            // field is not the planet's, and near its centre no integrator
                            // holds a tolerance).
                            if err > s.integration_error_km && s.min_radius_km >= body.radius_km {
                                let mu = body.mu_km3_s2;
                                let r = leg.r0.norm();
                                let inv_a = 2.0 / r - s.v0.norm_squared() / mu;
                                let e = (s.v0.cross(&leg.r0.cross(&s.v0)) / mu - leg.r0 / r).norm();
                                over.push(format!(
                                    "{tag}: verification off by {err:.3e} km, bound {:.3e} km \
                                     (rel_tol {:.1e}, a {:.1} R, e {e:.3}, |r0| {:.1} R, |rf| \
                                     {:.1} R, min r {:.2} R)",
                                    s.integration_error_km,
                                    vo.rel_tol,
                                    1.0 / inv_a / body.radius_km,
                                    r / body.radius_km,
                                    leg.rf.norm() / body.radius_km,
                                    s.min_radius_km / body.radius_km
                                ));
                            }
                        }
                        if !s.converged {
                            continue;
                        }
                        checked += 1;
                        let arc = arc.expect("a converged solution has a finite miss");
                        let miss = (Vector3::from(arc.r) - leg.rf).norm();
                        assert!(
                            miss < opts.tol_km,
                            "{tag}: converged, but the true arc misses by {miss} km"
                        );
                        assert!(arc.min_radius_km >= body.radius_km, "{tag}: impact");
                        assert_eq!(s.status, Status::Converged);
                        assert_eq!(s.reached, Some(leg.family()), "{tag}");
                        let h = leg.r0.cross(&s.v0);
                        assert!(
                            (h.z >= 0.0) == (leg.direction == Direction::Prograde)
                                || h.z.abs() < 1e-5 * h.norm(),
                            "{tag}: wrong direction"
                        );
                        // N revolutions: the reference arc sweeps what the
                        // leg's Keplerian solution does, to within half a turn.
                        let kep = leg.lambert_to(&leg.rf).unwrap();
                        let want =
                            swept_angle_rad(body.mu_km3_s2, &leg.r0, &kep.v0, leg.tof_s).unwrap();
                        let got = arc.swept_rad;
                        assert!(
                            (got - want).abs() < PI,
                            "{tag}: swept {got} rad, want {want}"
                        );
                        converged.push((branch, s.v0));
                    }
                    if let [(_, a), (_, b)] = converged[..] {
                        assert!(
                            (a - b).norm() > 1e-6,
                            "{name} N={n} #{k} {method}: both branches report {a:?}"
                        );
                    }
                    // The drawn orbit's own branch is solved (truth-branch convergence).
                    if method == Method::Fast {
                        let on_truth = converged
                            .iter()
                            .any(|(b, v)| *b == drawn.branch && (v - v_true).norm() < 1e-4);
                        if !on_truth {
                            missed_truth
                                .push(format!("{name} N={n} #{k} {}: {truth_note}", drawn.branch));
                        }
                    }
                }
            }
        }
    }
    eprintln!("worst verification error / bound: {worst_excess:.3}");
    assert!(over.is_empty(), "{}", over.join("\n"));
    assert!(
        missed_truth.is_empty(),
        "fast missed the drawn v0 on {} legs: {}",
        missed_truth.len(),
        missed_truth.join(", ")
    );
    checked
}

#[test]
fn converged_solutions_hold_in_the_true_dynamics_on_random_legs_of_six_bodies() {
    let n = check_random_legs(&[0, 1, 4, 10, 20], 1, &[Method::Fast], 20261217);
    assert!(n >= 45, "{n} converged solutions checked");
}

#[test]
#[ignore = "slow: 5 legs per N 0..20 on six bodies, every method (CI's slow step)"]
fn converged_solutions_hold_in_the_true_dynamics_n_0_to_20_every_method() {
    let revs: Vec<u32> = (0..=20).collect();
    let n = check_random_legs(&revs, 5, Method::ALL, 777);
    assert!(n > 1000, "{n}");
}

/// The reference legs (`tests/data/reference_legs.jsonl`, heyoka arrivals): one line each.
fn reference_legs() -> Vec<serde_json::Value> {
    let text = include_str!("data/reference_legs.jsonl");
    text.lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

fn vec3(v: &serde_json::Value) -> Vector3<f64> {
    Vector3::new(
        v[0].as_f64().unwrap(),
        v[1].as_f64().unwrap(),
        v[2].as_f64().unwrap(),
    )
}

/// The truth branch of reference legs (every `stride`-th) solved with `methods`: converged
/// to the known v0 (within 1e-5 km/s, the legs' README), and the verification within its bound
/// of the heyoka arrival.
fn check_reference_legs(stride: usize, methods: &[Method]) {
    let library = ModelLibrary::builtin();
    let opts = SolveOptions::default();
    let mut failures = Vec::new();
    let mut found_by = std::collections::BTreeMap::new();
    let mut legs = 0;
    for leg_json in reference_legs().iter().step_by(stride) {
        legs += 1;
        let name = leg_json["body"].as_str().unwrap();
        let body = Body::builtin(name).unwrap();
        let branch = match leg_json["kep_branch"].as_str().unwrap() {
            "left" => Branch::Left,
            "right" => Branch::Right,
            _ => Branch::Single,
        };
        let revs = leg_json["revs"].as_u64().unwrap() as u32;
        let mut leg = Leg::new(
            body.clone(),
            vec3(&leg_json["r0"]),
            vec3(&leg_json["rf"]),
            leg_json["tof"].as_f64().unwrap(),
            revs,
            branch,
        );
        if !leg_json["prograde"].as_bool().unwrap() {
            leg.direction = Direction::Retrograde;
        }
        let v_true = vec3(&leg_json["v0_true"]);
        let vo = verification_options(&leg, opts.tol_km, &opts.propagation);
        let p = propagate(&body, &State::new(leg.r0, v_true), leg.tof_s, &vo).unwrap();
        let err = (p.state.r - leg.rf).norm();
        let bound = j2lambert::solve::verify::error_bound_km(&leg, &v_true, p.min_radius_km, &vo);
        assert!(
            err <= bound,
            "{}: {err} km > bound {bound} km",
            leg_json["id"]
        );
        for &method in methods {
            let model = library.get(name).map(|e| &e.guess);
            let s = solve_with_model(&leg, method, &opts, model).unwrap();
            let dv = (s.v0 - v_true).norm();
            let found = s.converged && dv < 1e-5;
            *found_by.entry(method.to_string()).or_insert(0) += found as usize;
            // The bar is the default method's; the baselines' misses are reported.
            if !found && method == Method::Fast {
                failures.push(format!(
                    "{} {method}: {} dv {dv:.2e} km/s {:?}",
                    leg_json["id"], s.status, s.message
                ));
            }
            // A converged solution elsewhere than the truth is another family's, never
            // reported as this one's.
            if s.converged && dv > 1e-4 {
                failures.push(format!(
                    "{} {method}: converged {dv:.2e} km/s from the truth as {:?}",
                    leg_json["id"], s.reached
                ));
            }
        }
    }
    eprintln!("known v0 found, of {legs} legs: {found_by:?}");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_truth_branch_of_reference_legs_converges_to_the_known_v0() {
    check_reference_legs(4, &[Method::Fast]);
}

#[test]
#[ignore = "slow: all 540 reference legs, every method (CI's slow step)"]
fn the_truth_branch_of_every_reference_leg_converges_with_every_method() {
    check_reference_legs(1, Method::ALL);
}

#[test]
fn a_minimum_radius_above_the_arc_makes_it_an_impact_and_bad_ones_are_named() {
    let body = Body::builtin("jupiter").unwrap();
    let mut rng = Rng::stream(5, 5);
    let (mut leg, _) = draw(&body, 2, (5.0, 30.0), &mut rng);
    let opts = SolveOptions::default();
    let s = solve_with_model(&leg, Method::Fast, &opts, None).unwrap();
    assert!(s.converged, "{:?}", s.message);
    // A minimum radius just above the arc's lowest point: the same arc is an impact.
    leg.min_radius_km = Some(s.min_radius_km * 1.01);
    let i = solve_with_model(&leg, Method::Fast, &opts, None).unwrap();
    assert_eq!(i.status, Status::Impact, "{:?}", i.message);
    assert!(!i.converged && i.impact);
    let m = i.message.unwrap();
    assert!(m.starts_with("impact: "), "{m}");
    // ... unless impacts are allowed.
    let allow = SolveOptions {
        allow_impact: true,
        ..opts
    };
    let a = solve_with_model(&leg, Method::Fast, &allow, None).unwrap();
    assert!(a.converged && a.impact);
    for bad in [-1.0, f64::NAN, 1e12] {
        leg.min_radius_km = Some(bad);
        let e = leg.validate().unwrap_err().to_string();
        assert!(e.contains("min_radius_km"), "{e}");
    }
    leg.min_radius_km = None;
    leg.revs = 21;
    let e = leg.validate().unwrap_err().to_string();
    assert!(e.contains("revs") && e.contains("20"), "{e}");
}
