//! The scan and Newton runs of a full-turn leg (rf on r0's ray, [`super::resonant`]): the
//! members of the family of period tof / (N + 1) in the normal's plane, propagated under J2
//! over a grid of flight-path angles; Newton from each root of the in-plane miss across the
//! arrival velocity. Source: the return-point scan of `src/bench/stress.rs` (after Yang et al.
//! 2022, Sec. V.C); measurements in docs/design/resonant.md.

use super::shooting::{Shooter, Stop, loosened};
use super::{Handover, JacobianKind, Outcome, Stage, StartPoint, resonant};
use crate::Vector3;

/// Flight-path angles scanned, evenly in (-[`SCAN_MAX_GAMMA_DEG`], +[`SCAN_MAX_GAMMA_DEG`]).
pub const SCAN_GAMMAS: usize = 36;
/// Largest flight-path angle scanned, deg: steeper members dive through most bodies.
pub const SCAN_MAX_GAMMA_DEG: f64 = 80.0;
/// Relative tolerance of the scan's propagations (only signs and a secant are read from them).
pub const SCAN_REL_TOL: f64 = 1e-9;
/// Roots Newton is started from, smallest out-of-plane miss first.
pub const ROOT_TRIES: usize = 4;
/// Newton iterations from one root.
pub const ROOT_NEWTON_CAP: usize = 25;
/// Step halvings of the damped Newton before a root's run is given up.
pub const MAX_HALVINGS: usize = 8;
/// Largest damped-Newton step, over the speed.
pub const MAX_STEP: f64 = 0.05;

/// The scan's starts: the members at the roots of the in-plane miss across the arrival
/// velocity (secant between sign changes over the scanned flight-path angles), smallest
/// out-of-plane miss first, at most [`ROOT_TRIES`]. Propagations are counted by `sh`.
pub fn scan_starts(sh: &mut Shooter) -> Vec<Vector3<f64>> {
    let leg = sh.leg;
    let (mu, t) = (leg.body.mu_km3_s2, leg.transfer());
    let saved = sh.iteration_propagation;
    sh.iteration_propagation = loosened(&sh.opts.propagation, SCAN_REL_TOL);
    let max = SCAN_MAX_GAMMA_DEG.to_radians();
    let mut samples: Vec<(f64, f64, f64)> = Vec::with_capacity(SCAN_GAMMAS);
    for k in 0..SCAN_GAMMAS {
        let g = -max + 2.0 * max * (k as f64 + 0.5) / SCAN_GAMMAS as f64;
        let Some(v) = resonant::member(mu, &t, g) else {
            break;
        };
        // Arcs through the body or escapes are no roots; the scan only skips them.
        let Ok(it) = sh.evaluate(v) else { continue };
        let s = &it.propagation.state;
        let n_arr = s.r.cross(&s.v).normalize();
        let across = n_arr.cross(&s.v.normalize());
        samples.push((g, it.deviation.dot(&across), it.deviation.dot(&n_arr).abs()));
    }
    sh.iteration_propagation = saved;
    let mut roots: Vec<(f64, f64)> = samples
        .windows(2)
        .filter(|w| (w[0].1 > 0.0) != (w[1].1 > 0.0))
        .map(|w| {
            let (g0, f0, o0) = w[0];
            let (g1, f1, o1) = w[1];
            let s = f0 / (f0 - f1);
            (g0 + (g1 - g0) * s, o0 + (o1 - o0) * s)
        })
        .collect();
    roots.sort_by(|a, b| a.1.total_cmp(&b.1));
    roots.truncate(ROOT_TRIES);
    roots
        .iter()
        .filter_map(|r| resonant::member(mu, &t, r.0))
        .collect()
}

/// Damped Newton on the sphere of constant speed ([`damped_newton`]) from each start of
/// [`scan_starts`] in turn; `Some(Stop::Converged)` when one converged. The scan's cost counts
/// in the first Newton stage, whose start is the full-turn family.
pub fn solve_from_scan(sh: &mut Shooter, cap: usize) -> Option<Stop> {
    let stage = Stage::Newton {
        from: StartPoint::FullTurn,
        jacobian: JacobianKind::VelocityPartials,
    };
    sh.begin(stage);
    let starts = scan_starts(sh);
    sh.iteration_propagation = sh.opts.propagation;
    for (k, v) in starts.into_iter().enumerate() {
        if sh.iterations >= cap {
            break;
        }
        if k > 0 {
            sh.begin(stage);
        }
        let run_cap = (sh.iterations + ROOT_NEWTON_CAP).min(cap);
        let stop = damped_newton(sh, v, run_cap);
        if stop == Stop::Converged {
            return Some(stop);
        }
        sh.end_with(&stop);
    }
    // Still open only when the scan found no root.
    sh.end(Outcome::HandedOver(Handover::NoPlaneConverged));
    None
}

/// Damped Newton from `v_start` at the leg's tolerance, its Jacobian propagated as velocity
/// partials, its steps taken on the sphere of constant speed ([`on_sphere`]) and halved until
/// they reduce the miss (at most [`MAX_HALVINGS`] times; a failed propagation counts as no
/// reduction). Near the full-turn family d rf / d v0 is nearly singular: a straight step of
/// 0.03 km/s along the family changes the speed by its square over 2|v| and the period with
/// it, which on a 9-turn Jupiter stress leg moved the arrival 2,851 km where the step was to
/// remove 1.9 km (the miss along the chord grew as its square). Every trial is one iteration.
fn damped_newton(sh: &mut Shooter, v_start: Vector3<f64>, cap: usize) -> Stop {
    let (mut cur, mut h) = match sh.evaluate_with_partials(v_start) {
        Ok(x) => x,
        Err(stop) => return stop,
    };
    sh.record(cur.miss_km);
    loop {
        if let Some(stop) = sh.done(&mut cur, cap) {
            return stop;
        }
        let Some(dv) = h.lu().solve(&(-cur.deviation)) else {
            return Stop::Singular;
        };
        if !dv.iter().all(|c| c.is_finite()) {
            return Stop::NonFinite {
                what: "Newton step".into(),
            };
        }
        // Steps stay near the start's member: the other roots get their own runs, and a long
        // step can flip the plane onto a retrograde solution.
        let mut fraction = (MAX_STEP * cur.v0.norm() / dv.norm()).min(1.0);
        let mut accepted = None;
        for _ in 0..=MAX_HALVINGS {
            if sh.iterations >= cap {
                return Stop::CapReached { cap };
            }
            sh.iterations += 1;
            match sh.evaluate_with_partials(on_sphere(&cur.v0, &(dv * fraction))) {
                Ok(x) if x.0.miss_km < cur.miss_km => {
                    accepted = Some(x);
                    break;
                }
                Err(stop) if stop.is_impact() => return stop,
                _ => fraction *= 0.5,
            }
        }
        let Some((it, h_next)) = accepted else {
            return Stop::LineSearchFailed {
                miss_km: cur.miss_km,
                fraction: fraction * 2.0,
            };
        };
        (cur, h) = (it, h_next);
        sh.record(cur.miss_km);
    }
}

/// `v` moved by the linear step `dv` in speed and direction apart: the speed changes by dv's
/// component along v, the direction turns by the rest over |v| (an arc on the sphere of
/// constant speed, where a full turn's family lies, instead of the chord that leaves it).
fn on_sphere(v: &Vector3<f64>, dv: &Vector3<f64>) -> Vector3<f64> {
    let s = v.norm();
    let u = v / s;
    let ds = dv.dot(&u);
    let p = dv - u * ds;
    let p_norm = p.norm();
    if p_norm == 0.0 {
        return u * (s + ds);
    }
    let theta = p_norm / s;
    (u * theta.cos() + p / p_norm * theta.sin()) * (s + ds)
}
