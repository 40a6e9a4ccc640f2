//! Plane search: Newton starts for legs whose transfer angle is near 0 or 180 degrees (mod
//! 360), where r0 and rf hardly fix the transfer plane.
//!
//! There the Keplerian plane, span(r0, rf), is set by rf's small offset from r0's line, and J2
//! moves rf by about as much: the true orbit's plane may lie tens of degrees away, and its
//! departure velocity km/s from the Keplerian one (measured: 0.2–7 km/s on the legs of the
//! default bench where `sn` and `hl` fail or crawl). From the Keplerian solution a Newton
//! step, whose Jacobian is nearly singular out of the plane, flies off, and the virtual
//! target swings the plane with every move of its aim point.
//!
//! The search instead takes the plane as the unknown. Each plane through r0 is one rotation
//! ψ ∈ [0, π) of a reference normal n₀ (the leg's normal when given, else r0 × rf) about r0;
//! in it, the Keplerian solution to rf's projection (a transfer in that plane, by the leg's
//! revolutions, branch and sense) is propagated under J2, and its miss split into the part
//! normal to the arriving orbit's plane, o(ψ), and the rest. The in-plane part is what Newton
//! corrects well; the out-of-plane part is what it cannot. So the search scans [`SCAN_PLANES`]
//! planes at a loose tolerance, refines each sign change of o by the secant method, and
//! returns the planes where o vanishes, smallest miss first: from there Newton (exact
//! Jacobian) converges in a few iterations where it diverged from the Keplerian solution
//! (`tests/solvers.rs`, `plane_search_starts_newton_on_a_near_180_degree_leg`; on the default
//! bench the legs `fast` solves this way take 21–29 iterations in all, the scan included:
//! `cargo run --release --example fast_cost`).
//!
//! A sign change across a plane where the projected transfer becomes exactly 0 or 180 degrees
//! (the sense of the Keplerian transfer flips there) is a jump, not a root: the secant does
//! not bring |o| down there and the candidate is dropped ([`ROOT_TOLERANCE`]).

use super::shooting::{Shooter, loosened};
use crate::Vector3;

/// Planes scanned over ψ ∈ [0, π).
pub const SCAN_PLANES: usize = 12;
/// Relative tolerance of the scan's propagations (their misses are thousands of km).
pub const SCAN_REL_TOL: f64 = 1e-8;
/// Secant steps refining one sign change of the out-of-plane miss.
pub const SECANT_STEPS: usize = 6;
/// A refined plane counts as a root when its out-of-plane miss is below this fraction of its
/// miss (or 1 km).
pub const ROOT_TOLERANCE: f64 = 1e-3;

/// A plane where the out-of-plane miss vanishes: its Keplerian velocity and J2 miss.
#[derive(Clone, Debug, PartialEq)]
pub struct PlaneStart {
    /// Departure velocity, km/s (inertial).
    pub v0: Vector3<f64>,
    /// Rotation of the plane from the reference normal about r0, rad.
    pub psi_rad: f64,
    /// Its terminal miss under J2, km.
    pub miss_km: f64,
}

/// One scanned plane: its out-of-plane miss, total miss and velocity.
type Sample = (f64, f64, Vector3<f64>);

/// The planes through r0 where the J2 miss has no out-of-plane part, smallest miss first
/// (empty when none is found). Every propagation and Keplerian solve is counted on `sh` (each
/// plane as one iteration); `sh`'s iteration tolerance is restored.
pub fn plane_starts(sh: &mut Shooter) -> Vec<PlaneStart> {
    let leg = sh.leg;
    let r_hat = leg.r0.normalize();
    let reference = leg.normal.unwrap_or_else(|| leg.r0.cross(&leg.rf));
    let Some(n0) = (reference - r_hat * reference.dot(&r_hat)).try_normalize(0.0) else {
        return Vec::new();
    };
    let b = r_hat.cross(&n0);
    let saved = sh.iteration_propagation;
    sh.iteration_propagation = loosened(&sh.opts.propagation, SCAN_REL_TOL);
    let mut sample = |sh: &mut Shooter, psi: f64| -> Option<Sample> {
        let (s, c) = psi.sin_cos();
        let n = n0 * c + b * s;
        let target = leg.rf - n * leg.rf.dot(&n);
        sh.iterations += 1;
        let v0 = sh.lambert_in_plane(&target, &n).ok()?.v0;
        let it = sh.evaluate(v0).ok()?;
        sh.record(it.miss_km);
        let end = &it.propagation.state;
        let arriving_normal = end.r.cross(&end.v).try_normalize(0.0)?;
        Some((it.deviation.dot(&arriving_normal), it.miss_km, v0))
    };
    let psis: Vec<f64> = (0..SCAN_PLANES)
        .map(|j| std::f64::consts::PI * j as f64 / SCAN_PLANES as f64)
        .collect();
    let scanned: Vec<Option<Sample>> = psis.iter().map(|&p| sample(sh, p)).collect();
    let mut roots = Vec::new();
    for j in 0..SCAN_PLANES {
        let k = (j + 1) % SCAN_PLANES;
        // ψ + π is the same plane as ψ: the last interval wraps to the first plane.
        let (p0, p1) = (
            psis[j],
            if k == 0 {
                std::f64::consts::PI
            } else {
                psis[k]
            },
        );
        let (Some(a), Some(c)) = (scanned[j], scanned[k]) else {
            continue;
        };
        if a.0.signum() == c.0.signum() {
            continue;
        }
        if let Some(root) = secant(sh, &mut sample, (p0, a), (p1, c)) {
            roots.push(root);
        }
    }
    sh.iteration_propagation = saved;
    roots.sort_by(|x, y| x.miss_km.total_cmp(&y.miss_km));
    roots
}

/// Refines a sign change of the out-of-plane miss between two scanned planes.
fn secant(
    sh: &mut Shooter,
    sample: &mut impl FnMut(&mut Shooter, f64) -> Option<Sample>,
    (mut x0, a): (f64, Sample),
    (mut x1, c): (f64, Sample),
) -> Option<PlaneStart> {
    let (mut f0, mut f1) = (a.0, c.0);
    let mut best = if a.0.abs() < c.0.abs() {
        (x0, a)
    } else {
        (x1, c)
    };
    for _ in 0..SECANT_STEPS {
        let root = |s: &Sample| s.0.abs() < (ROOT_TOLERANCE * s.1).max(1.0);
        if root(&best.1) {
            break;
        }
        let x = x1 - f1 * (x1 - x0) / (f1 - f0);
        if !x.is_finite() {
            break;
        }
        let s = sample(sh, x)?;
        (x0, f0, x1, f1) = (x1, f1, x, s.0);
        if s.0.abs() < best.1.0.abs() {
            best = (x, s);
        }
    }
    let (psi, (o, miss, v0)) = best;
    (o.abs() < (ROOT_TOLERANCE * miss).max(1.0)).then_some(PlaneStart {
        v0,
        psi_rad: psi,
        miss_km: miss,
    })
}
