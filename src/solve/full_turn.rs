//! The scan and Newton runs of a full-turn leg (rf on r0's ray, [`super::resonant`]): the
//! members of the family of period tof / (N + 1) in the normal's plane, propagated under J2
//! over a grid of flight-path angles; Newton from each root of the in-plane miss across the
//! arrival velocity. Source: the return-point scan of `src/bench/stress.rs` (after Yang et al.
//! 2022, Sec. V.C); measurements in docs/design/resonant.md.

use super::shooting::{FD_STEP_KM_S, Jacobian, Shooter, Stop, loosened};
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

/// Newton (forward differences, at the leg's tolerance: the exact Jacobian steps too far on
/// these nearly singular legs) from each start of [`scan_starts`] in turn;
/// `Some(Stop::Converged)` when one converged. The scan's cost counts in the first Newton
/// stage, whose start is the full-turn family.
pub fn solve_from_scan(sh: &mut Shooter, cap: usize) -> Option<Stop> {
    let stage = Stage::Newton {
        from: StartPoint::FullTurn,
        jacobian: JacobianKind::ForwardDifference,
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
        let jac = Jacobian::ForwardDifference {
            dv_km_s: FD_STEP_KM_S,
        };
        let stop = sh.newton(v, jac, run_cap);
        if stop == Stop::Converged {
            return Some(stop);
        }
        sh.end_with(&stop);
    }
    // Still open only when the scan found no root.
    sh.end(Outcome::HandedOver(Handover::NoPlaneConverged));
    None
}
