//! The transfer plane of a near-0/180-degree leg under J2, from first-order secular theory.
//!
//! When rf lies near r0's line, span(r0, rf) (the Keplerian plane) is set by rf's small offset
//! δ from that line, and J2 moves the arrival point out of the departure plane by about as
//! much: the true plane can be tens of degrees away. To first order, J2 turns the orbit plane
//! about z at the classical secular nodal rate dΩ/dt = -3/2 n J2 (R/p)^2 cos i, and the in-plane shape
//! of a transfer whose end lies on r0's line does not depend on the plane. So the arrival point
//! u_f = ±|rf| L1 (L1 = r0/|r0|) of the plane with normal n is displaced by ΔΩ z × u_f,
//! ΔΩ = dΩ/dt tof, and the plane reaches rf when that displacement's part along n equals rf's:
//!
//! δ · n = ΔΩ (z × u_f) · n.
//!
//! In the frame L1, L3 = the unit part of z normal to L1, L2 = L3 × L1, with n = cos ψ L2 +
//! sin ψ L3 (so cos i = sin ψ z3 and (z × L1) · n = z3 cos ψ, z3 = z · L3), this is
//!
//! δ2 cos ψ + δ3 sin ψ = B sin ψ cos ψ,  B = ±|rf| z3^2 (-3/2 n J2 (R/p)^2 tof),
//!
//! the sign that of r0 · rf, n and p those of the Keplerian transfer. Prograde planes have
//! sin ψ > 0. When |δ| is much larger than |B| the root is the Keplerian plane, turned by about
//! B/(2|δ|) rad; when |δ| is smaller, the equation can have three roots of one sense, each a
//! J2 solution (the leg is then ambiguous: which one a leg means, its data do not say). They
//! lie near the polar planes and the least inclined plane through r0, and the one nearest the
//! least inclined plane is taken: the middle one, so a wrong pick is off by the least (the
//! root nearest the Keplerian plane, tried first, picked outer roots km/s away). Measured below.
//! Measured on 37 near-line samples of six validation draws
//! (`cargo run --release --example j2_plane_accuracy`): the plane taken lies within 2.9 degrees
//! of the drawn orbit's on 35 (median 0.19), where the Keplerian plane is off by up to 52.

use super::lambert::{Direction, LambertSolution, Transfer, solve_lambert_branch};
use crate::Vector3;
use std::f64::consts::{PI, TAU};

/// A leg is treated as near its line when rf's distance from r0's line is below this many times
/// the amplitude |B|/2 of the J2 out-of-plane displacement.
pub const NEAR_LINE_FACTOR: f64 = 10.0;
/// Planes scanned for sign changes of the plane equation over ψ ∈ [0, 2π).
const SCAN: usize = 720;

/// The body constants the estimate needs: mu km^3/s^2, equatorial radius km, J2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct J2Constants {
    pub mu_km3_s2: f64,
    pub radius_km: f64,
    pub j2: f64,
}

/// The frame (L1, L2, L3) of r0's line and the spin axis z.
pub fn line_frame(r0: &Vector3<f64>) -> [Vector3<f64>; 3] {
    let l1 = r0.normalize();
    let l3 = (Vector3::z() - l1 * l1.z)
        .try_normalize(1e-9)
        .unwrap_or_else(|| (Vector3::x() - l1 * l1.x).normalize());
    [l1, l3.cross(&l1), l3]
}

/// The leg's Keplerian solution moved into the first-order J2 plane, when rf lies within
/// [`NEAR_LINE_FACTOR`] J2 out-of-plane amplitudes of r0's line; `None` otherwise, or when the
/// plane equation has no root of the leg's sense or the in-plane Lambert problem fails.
/// `kepler` is the leg's Keplerian solution (N, branch, direction), whose orbit gives p and n.
/// The transfer's normal is not used: the plane is the J2 one.
pub fn j2_plane_solution(
    c: &J2Constants,
    t: &Transfer,
    kepler: &Vector3<f64>,
) -> Option<LambertSolution> {
    let (r0, rf) = (&t.r0, &t.rf);
    let Transfer {
        tof_s,
        revs,
        branch,
        direction,
        ..
    } = *t;
    let [l1, l2, l3] = line_frame(r0);
    let (d2, d3) = (rf.dot(&l2), rf.dot(&l3));
    let h = r0.cross(kepler);
    let p = h.norm_squared() / c.mu_km3_s2;
    let energy = 0.5 * kepler.norm_squared() - c.mu_km3_s2 / r0.norm();
    if !(energy < 0.0 && p > 0.0) {
        return None;
    }
    let a = -c.mu_km3_s2 / (2.0 * energy);
    let n_mean = (c.mu_km3_s2 / (a * a * a)).sqrt();
    let node_per_cos_i = -1.5 * n_mean * c.j2 * (c.radius_km / p).powi(2) * tof_s;
    let z3 = Vector3::z().dot(&l3);
    let b = l1.dot(rf).signum() * rf.norm() * z3 * z3 * node_per_cos_i;
    if !(b.is_finite() && d2.hypot(d3) < NEAR_LINE_FACTOR * 0.5 * b.abs()) {
        return None;
    }
    let f = |psi: f64| {
        let (s, co) = psi.sin_cos();
        d2 * co + d3 * s - b * s * co
    };
    let prograde = direction == Direction::Prograde;
    // The least inclined plane through r0 of the leg's sense.
    let flat = if prograde { 0.5 * PI } else { 1.5 * PI };
    let gap = |psi: f64| ((psi - flat + PI).rem_euclid(TAU) - PI).abs();
    let mut best: Option<f64> = None;
    for j in 0..SCAN {
        let (mut lo, mut hi) = (
            TAU * j as f64 / SCAN as f64,
            TAU * (j + 1) as f64 / SCAN as f64,
        );
        let (mut flo, fhi) = (f(lo), f(hi));
        if flo.signum() == fhi.signum() {
            continue;
        }
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            let fm = f(mid);
            if fm.signum() == flo.signum() {
                (lo, flo) = (mid, fm);
            } else {
                hi = mid;
            }
        }
        let root = 0.5 * (lo + hi);
        if (root.sin() > 0.0) != prograde {
            continue;
        }
        if best.is_none_or(|b| gap(root) < gap(b)) {
            best = Some(root);
        }
    }
    let psi = best?;
    let n = l2 * psi.cos() + l3 * psi.sin();
    let target = rf - n * rf.dot(&n);
    solve_lambert_branch(
        c.mu_km3_s2,
        &Transfer::new(*r0, target, tof_s, revs, branch, direction).with_normal(Some(n)),
    )
    .ok()
}
