//! Full-turn legs — rf on r0's ray: a resonant return to a moon after whole periods, or the
//! exact-360-degree stress legs — whose Keplerian transfer has no unique conic. Source: the
//! two-body fact that a return to r0 after tof with N + 1 turns is an orbit of period
//! tof / (N + 1) through r0 (a one-parameter family of flight-path angles per plane), and the
//! scan for the J2 return onto r0's line of `src/bench/stress.rs` (after Yang et al. 2022,
//! Sec. V.C); docs/design/resonant.md has the measurements.
//!
//! Choices (docs/design/resonant.md):
//! - A leg is a full turn when rf lies on r0's ray within [`DEGENERATE_SIN`] (the band where
//!   the Lambert solver needs the leg's normal). Its revolutions follow the 360-degree
//!   convention of [`crate::kepler::lambert`]: the arc sweeps revs + 1 whole turns, so a k:M
//!   resonance (k moon periods, M spacecraft turns) with rf back on r0's ray is revs = M - 1.
//!   A near-resonant leg whose rf lies off the ray (a moon on precessing mean elements) is an
//!   ordinary small-angle leg; its right branch is the tangential member below.
//! - The plane is the leg's normal's (it names the plane, as for every degenerate leg); the
//!   speed is the one of period tof / (N + 1) at |r0|. Which flight-path angle: J2 picks, not
//!   the data — under J2 only isolated members come back onto r0's ray, so the solver scans the
//!   angle for the sign changes of the in-plane miss across the arrival velocity and starts
//!   Newton from each root ([`scan_starts`]). The tangential member (departure at an apsis, where
//!   the apsidal drift leaves the return radius unchanged to first order) is the Keplerian
//!   reference of a zero-chord leg ([`kepler_member`]).
//! - Family ([`family`]): revolutions from the swept angle against (revs + 1) whole turns;
//!   direction from h_z; the branch, undefined there (the Keplerian pair at exactly 360 degrees
//!   is two radial lines, or one tangential member at zero chord), is reported as the leg's.

use super::shooting::{Jacobian, Shooter, Stop, loosened};
use super::verify::{Family, POLAR_HZ};
use super::{Leg, LegError};
use crate::Vector3;
use crate::kepler::{Branch, DEGENERATE_SIN, Direction, LambertSolution};
use std::f64::consts::TAU;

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

/// Whether rf lies on r0's ray (a full turn, see the module documentation).
pub fn on_ray(leg: &Leg) -> bool {
    let (a, b) = (leg.r0.normalize(), leg.rf.normalize());
    a.dot(&b) > 0.0 && a.cross(&b).norm() <= DEGENERATE_SIN
}

/// The period of the leg's family, s: tof over its revs + 1 turns.
pub fn period_s(leg: &Leg) -> f64 {
    leg.tof_s / (leg.revs as f64 + 1.0)
}

/// The speed at |r0| of an orbit of the family's period, km/s; `None` when that orbit cannot
/// reach |r0| (its apoapsis, at most 2a, below it).
pub fn speed_km_s(leg: &Leg) -> Option<f64> {
    let mu = leg.body.mu_km3_s2;
    let a = (mu * (period_s(leg) / TAU).powi(2)).cbrt();
    let v2 = mu * (2.0 / leg.r0.norm() - 1.0 / a);
    (v2 > 0.0 && v2.is_finite()).then(|| v2.sqrt())
}

/// Checks a full-turn leg's family: a bound orbit of the family's period through r0.
pub fn validate(leg: &Leg) -> Result<(), LegError> {
    match speed_km_s(leg) {
        Some(_) => Ok(()),
        None => Err(LegError::Invalid {
            field: "tof",
            what: format!(
                "long enough for an orbit of period tof / (revs + 1) to reach |r0| = {} km \
                 (a full-turn leg returns to r0's ray)",
                leg.r0.norm()
            ),
            value: leg.tof_s.to_string(),
        }),
    }
}

/// The unit normal of the transfer plane, oriented by the leg's direction (h_z > 0 prograde).
fn plane_normal(leg: &Leg) -> Option<Vector3<f64>> {
    let r_hat = leg.r0.normalize();
    let n = leg.normal?;
    let n = (n - r_hat * n.dot(&r_hat)).try_normalize(0.0)?;
    let flip = match leg.direction {
        Direction::Prograde => n.z < 0.0,
        Direction::Retrograde => n.z > 0.0,
    };
    Some(if flip { -n } else { n })
}

/// The member of the family at flight-path angle `gamma_rad` in the normal's plane.
pub fn member(leg: &Leg, gamma_rad: f64) -> Option<Vector3<f64>> {
    let n = plane_normal(leg)?;
    let v = speed_km_s(leg)?;
    let r_hat = leg.r0.normalize();
    let t_hat = n.cross(&r_hat);
    let (s, c) = gamma_rad.sin_cos();
    Some((t_hat * c + r_hat * s) * v)
}

/// The Keplerian reference of a zero-chord leg (rf = r0): the tangential member, which comes
/// back to r0 with its own velocity.
pub fn kepler_member(leg: &Leg) -> Option<LambertSolution> {
    let v0 = member(leg, 0.0)?;
    Some(LambertSolution {
        revs: leg.revs,
        branch: leg.branch,
        v0,
        vf: v0,
        x: f64::NAN,
        iterations: 0,
    })
}

/// The family of the arc from [r0, v0] on a full-turn leg that sweeps `swept_rad` (see the
/// module documentation).
pub fn family(leg: &Leg, v0: &Vector3<f64>, swept_rad: f64) -> Family {
    let h = leg.r0.cross(v0);
    let direction = if h.z.abs() <= POLAR_HZ * h.norm() {
        leg.direction
    } else if h.z > 0.0 {
        Direction::Prograde
    } else {
        Direction::Retrograde
    };
    let turns = (swept_rad / TAU).round() - 1.0;
    let revs = turns.max(0.0) as u32;
    let branch = if revs == 0 {
        Branch::Single
    } else if revs == leg.revs {
        leg.branch
    } else {
        // Another count: undefined as well; Left, so that the leg's own never matches by chance.
        if leg.branch == Branch::Left {
            Branch::Right
        } else {
            Branch::Left
        }
    };
    Family {
        revs,
        branch: Some(branch),
        direction,
    }
}

/// The scan's starts: the members at the roots of the in-plane miss across the arrival
/// velocity (secant between sign changes over the scanned flight-path angles), smallest
/// out-of-plane miss first, at most [`ROOT_TRIES`]. Propagations are counted by `sh`.
pub fn scan_starts(sh: &mut Shooter) -> Vec<Vector3<f64>> {
    let leg = sh.leg;
    let saved = sh.iteration_propagation;
    sh.iteration_propagation = loosened(&sh.opts.propagation, SCAN_REL_TOL);
    let max = SCAN_MAX_GAMMA_DEG.to_radians();
    let mut samples: Vec<(f64, f64, f64)> = Vec::with_capacity(SCAN_GAMMAS);
    for k in 0..SCAN_GAMMAS {
        let g = -max + 2.0 * max * (k as f64 + 0.5) / SCAN_GAMMAS as f64;
        let Some(v) = member(leg, g) else { break };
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
            let t = f0 / (f0 - f1);
            (g0 + (g1 - g0) * t, o0 + (o1 - o0) * t)
        })
        .collect();
    roots.sort_by(|a, b| a.1.total_cmp(&b.1));
    roots.truncate(ROOT_TRIES);
    roots.iter().filter_map(|r| member(leg, r.0)).collect()
}

/// Newton (forward differences, at the leg's tolerance: the exact Jacobian steps too far on
/// these nearly singular legs) from each start of [`scan_starts`] in turn;
/// `Some(Stop::Converged)` when one converged. The scan's cost counts in the first Newton
/// stage, whose start is the full-turn family.
pub fn solve_from_scan(sh: &mut Shooter, cap: usize) -> Option<Stop> {
    use super::{JacobianKind, Stage, StartPoint};
    sh.begin(Stage::Newton {
        from: StartPoint::FullTurn,
        jacobian: JacobianKind::ForwardDifference,
    });
    let starts = scan_starts(sh);
    sh.iteration_propagation = sh.opts.propagation;
    for (k, v) in starts.into_iter().enumerate() {
        if sh.iterations >= cap {
            break;
        }
        if k > 0 {
            sh.begin(Stage::Newton {
                from: StartPoint::FullTurn,
                jacobian: JacobianKind::ForwardDifference,
            });
        }
        let run_cap = (sh.iterations + ROOT_NEWTON_CAP).min(cap);
        let jac = Jacobian::ForwardDifference {
            dv_km_s: super::shooting::FD_STEP_KM_S,
        };
        let stop = sh.newton(v, jac, run_cap);
        if stop == Stop::Converged {
            return Some(stop);
        }
        sh.end_with(&stop);
    }
    // Still open only when the scan found no root.
    sh.end(super::Outcome::HandedOver(
        super::Handover::NoPlaneConverged,
    ));
    None
}
