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
//!   Newton from each root ([`super::full_turn`]). The tangential member (departure at an apsis, where
//!   the apsidal drift leaves the return radius unchanged to first order) is the Keplerian
//!   reference of a zero-chord leg ([`kepler_member`]).
//! - Family ([`super::verify::family_of`]): revolutions from the swept angle against (revs + 1) whole turns;
//!   direction from h_z; the branch, undefined there (the Keplerian pair at exactly 360 degrees
//!   is two radial lines, or one tangential member at zero chord), is reported as the leg's.

use crate::Vector3;
use crate::kepler::{DEGENERATE_SIN, Direction, LambertSolution, Transfer};
use std::f64::consts::TAU;

/// Whether rf lies on r0's ray (a full turn, see the module documentation).
pub fn on_ray(t: &Transfer) -> bool {
    let (a, b) = (t.r0.normalize(), t.rf.normalize());
    a.dot(&b) > 0.0 && a.cross(&b).norm() <= DEGENERATE_SIN
}

/// The period of the transfer's family, s: tof over its revs + 1 turns.
pub fn period_s(t: &Transfer) -> f64 {
    t.tof_s / (t.revs as f64 + 1.0)
}

/// The speed at |r0| of an orbit of the family's period around `mu`, km/s; `None` when that
/// orbit cannot reach |r0| (its apoapsis, at most 2a, below it).
pub fn speed_km_s(mu: f64, t: &Transfer) -> Option<f64> {
    let a = (mu * (period_s(t) / TAU).powi(2)).cbrt();
    let v2 = mu * (2.0 / t.r0.norm() - 1.0 / a);
    (v2 > 0.0 && v2.is_finite()).then(|| v2.sqrt())
}

/// The unit normal of the transfer plane, oriented by the direction (h_z > 0 prograde).
fn plane_normal(t: &Transfer) -> Option<Vector3<f64>> {
    let r_hat = t.r0.normalize();
    let n = t.normal?;
    let n = (n - r_hat * n.dot(&r_hat)).try_normalize(0.0)?;
    let flip = match t.direction {
        Direction::Prograde => n.z < 0.0,
        Direction::Retrograde => n.z > 0.0,
    };
    Some(if flip { -n } else { n })
}

/// The member of the family at flight-path angle `gamma_rad` in the normal's plane.
pub fn member(mu: f64, t: &Transfer, gamma_rad: f64) -> Option<Vector3<f64>> {
    let n = plane_normal(t)?;
    let v = speed_km_s(mu, t)?;
    let r_hat = t.r0.normalize();
    let t_hat = n.cross(&r_hat);
    let (s, c) = gamma_rad.sin_cos();
    Some((t_hat * c + r_hat * s) * v)
}

/// The Keplerian reference of a zero-chord transfer (rf = r0): the tangential member, which
/// comes back to r0 with its own velocity.
pub fn kepler_member(mu: f64, t: &Transfer) -> Option<LambertSolution> {
    let v0 = member(mu, t, 0.0)?;
    Some(LambertSolution {
        revs: t.revs,
        branch: t.branch,
        v0,
        vf: v0,
        x: f64::NAN,
        iterations: 0,
    })
}

/// The revolutions of an arc on a full-turn transfer that sweeps `swept_rad`: whole turns
/// less the one the transfer angle is.
pub fn revs_of(swept_rad: f64) -> u32 {
    ((swept_rad / TAU).round() - 1.0).max(0.0) as u32
}
