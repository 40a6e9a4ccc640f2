//! Verification of a solve: what the arc of the returned v0 really does.
//!
//! One accurate propagation of [r0, v0] (the Runge–Kutta–Nyström pair RKN12(10),
//! [`crate::dynamics::rkn1210`], at a tolerance chosen from the leg) gives the miss, a bound
//! on its own integration error, the arc's minimum radius and the angle it sweeps; from them
//! the family it reached (revolutions, branch, direction) and the solution's [`Status`].
//!
//! Definitions (the README's "what converged means"):
//! - Revolutions: the angle the verified arc sweeps (summed step by step about the
//!   instantaneous angular momentum) is compared with the angle the leg's own Keplerian
//!   solution sweeps ([`crate::kepler::swept_angle_rad`]); both end on rf's direction, so
//!   they differ by whole turns, and the count reached is N plus that difference rounded.
//! - Direction: the sign of h_z = (r0 x v0)_z, which J2 conserves (either, for a polar arc).
//! - Branch (N >= 1): the Keplerian solution of the same N and direction that v0 is closest
//!   to, as the bench and the reference legs label their truths.
//! - Impact: the verified arc's minimum radius below the leg's minimum radius (the body's
//!   radius unless the leg says otherwise).

use super::{Leg, Status};
use crate::Vector3;
use crate::dynamics::rkn1210::propagate_rkn_swept;
use crate::dynamics::{Propagation, PropagationError, PropagationOptions, Scheme, State};
use crate::kepler::{Branch, Direction, Transfer, solve_lambert_branch, swept_angle_rad};
use std::f64::consts::TAU;
use std::fmt;

/// Error-bound gain of RKN12(10): 4x the worst measured ratio (docs/design/verification.md#gain).
pub const ERROR_GAIN: f64 = 10.0;
/// Tightest rel_tol: below it rounding sets the error (docs/design/verification.md#floor).
pub const TIGHTEST_REL_TOL: f64 = 3e-14;
/// Loosest rel_tol, the loosest the gain was measured at (docs/design/verification.md#floor).
pub const LOOSEST_REL_TOL: f64 = 1e-11;
/// The verification aims its integration error at this fraction of the leg's tolerance.
pub const ERROR_SHARE: f64 = 0.1;

/// |h_z| / |h| at or below which an arc is polar, either way (docs/design/verification.md#polar).
pub const POLAR_HZ: f64 = 1e-5;

/// The (revolutions, branch, direction) family of an arc.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Family {
    /// Complete revolutions swept.
    pub revs: u32,
    /// `Single` for 0 revolutions; `None` when that count has no Keplerian pair to compare
    /// with.
    pub branch: Option<Branch>,
    /// Sense of motion (sign of h_z).
    pub direction: Direction,
}

impl fmt::Display for Family {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.branch {
            Some(b) => write!(f, "N = {} {b} {}", self.revs, self.direction),
            None => write!(f, "N = {} {}", self.revs, self.direction),
        }
    }
}

/// The verified arc of one departure velocity.
#[derive(Clone, Debug, PartialEq)]
pub struct Verified {
    /// The accurate propagation.
    pub propagation: Propagation,
    /// |r(tof) - rf|, km.
    pub miss_km: f64,
    /// Bound on the propagation's own position error at tof, km.
    pub integration_error_km: f64,
    /// The family the arc belongs to.
    pub family: Family,
}

impl Verified {
    /// The status of this arc as a solution of `leg` at tolerance `tol_km`.
    pub fn status(&self, leg: &Leg, tol_km: f64, allow_impact: bool) -> Status {
        let arrives = self.miss_km + self.integration_error_km < tol_km;
        if !arrives {
            Status::NotConverged
        } else if !allow_impact && self.propagation.min_radius_km < leg.min_radius() {
            Status::Impact
        } else if self.family != leg.family() {
            Status::WrongFamily
        } else {
            Status::Converged
        }
    }
}

/// Scale of a propagation's position error on `leg` from [r0, v0]: the largest of |r0|, |rf|
/// and the orbit's apoapsis, times the arc's length in revolutions, times
/// [`eccentricity_factor`] of that radius over the arc's lowest one (`min_radius_km`, or the
/// orbit's periapsis when the arc is not known yet).
fn error_scale_km(leg: &Leg, v0: Option<&Vector3<f64>>, min_radius_km: Option<f64>) -> f64 {
    let ends = leg.r0.norm().max(leg.rf.norm());
    let (apo, peri) = v0.map_or((0.0, ends), |v| {
        let mu = leg.body.mu_km3_s2;
        let r = leg.r0.norm();
        let inv_a = 2.0 / r - v.norm_squared() / mu;
        let e = (v.cross(&leg.r0.cross(v)) / mu - leg.r0 / r).norm();
        if inv_a > 0.0 && e < 1.0 {
            ((1.0 + e) / inv_a, (1.0 - e) / inv_a)
        } else {
            (0.0, ends)
        }
    });
    let high = ends.max(apo);
    let low = min_radius_km.unwrap_or(peri).min(high);
    high * (leg.revs as f64 + 1.0) * eccentricity_factor(high, low)
}

/// How much faster the error grows on arcs that dive deeper than the reference legs' (whose
/// highest-to-lowest radius ratio is at most 5.9 for Jupiter, e <= 0.71, and 11.5 for Earth,
/// where the gain was measured): sqrt(high / low), the ratio of the speeds at the two radii
/// on an orbit with those apsides, over its value at e = 0.71, and never below 1. Random legs
/// with e = 0.91-0.95 exceeded the bound without it by 1.2-1.9x (`tests/verification.rs`, the
/// slow run). An arc that never gets low (a radial up-and-down arc) is not penalised.
pub fn eccentricity_factor(high_km: f64, low_km: f64) -> f64 {
    let ratio = if low_km > 0.0 { high_km / low_km } else { 1e12 };
    (ratio.sqrt() / ECCENTRICITY_REF).max(1.0)
}

/// sqrt((1 + e) / (1 - e)) at e = 0.71, the most eccentric Jupiter reference leg.
const ECCENTRICITY_REF: f64 = 2.4272;

/// The verification's tolerances for `leg` at `tol_km`: the loosest whose error bound is
/// [`ERROR_SHARE`] of the tolerance on the leg's Keplerian arc, within [`TIGHTEST_REL_TOL`]
/// and [`LOOSEST_REL_TOL`]; `base` gives the step limit.
pub fn verification_options(
    leg: &Leg,
    tol_km: f64,
    base: &PropagationOptions,
) -> PropagationOptions {
    let kepler = leg.lambert_to(&leg.rf).ok().map(|k| k.v0);
    verification_options_from(leg, tol_km, base, kepler.as_ref())
}

/// [`verification_options`] from the leg's Keplerian solution `kepler_v0`, already solved.
pub fn verification_options_from(
    leg: &Leg,
    tol_km: f64,
    base: &PropagationOptions,
    kepler_v0: Option<&Vector3<f64>>,
) -> PropagationOptions {
    let scale = error_scale_km(leg, kepler_v0, None);
    let rel =
        (ERROR_SHARE * tol_km / (ERROR_GAIN * scale)).clamp(TIGHTEST_REL_TOL, LOOSEST_REL_TOL);
    let rel = if rel.is_nan() { TIGHTEST_REL_TOL } else { rel };
    PropagationOptions {
        rel_tol: rel,
        abs_tol: rel,
        scheme: Scheme::Rkn1210,
        ..*base
    }
}

/// Error-bound gain of DOP853 in physical time on the same scale: the reference legs' worst
/// errors at 1e-14 are 2.7x Sundman DOP853's, whose gain was 400 (docs/design/verification.md#gain).
pub const DOP853_ERROR_GAIN: f64 = 1100.0;
/// DOP853's tightest useful rel_tol: below it rounding sets the error (docs/design/verification.md#floor).
pub const DOP853_TIGHTEST_REL_TOL: f64 = 3e-15;

/// The settings of a propagation with partials (always DOP853 in physical time) when the
/// iteration propagates at `iteration`: as given, unless that is an RKN12(10) setting (an
/// iteration that goes on at the verification's accuracy, [`super::shooting::Shooter::confirm`]),
/// which becomes the DOP853 tolerance of the same error bound.
pub fn partials_options(iteration: &PropagationOptions) -> PropagationOptions {
    if iteration.scheme != Scheme::Rkn1210 {
        return *iteration;
    }
    let rel = (iteration.rel_tol * ERROR_GAIN / DOP853_ERROR_GAIN).max(DOP853_TIGHTEST_REL_TOL);
    PropagationOptions {
        rel_tol: rel,
        abs_tol: rel,
        scheme: Scheme::Dop853,
        ..*iteration
    }
}

/// The error bound of a verification of [r0, v0] over `leg` at `opts` whose arc's lowest
/// radius is `min_radius_km`, km.
pub fn error_bound_km(
    leg: &Leg,
    v0: &Vector3<f64>,
    min_radius_km: f64,
    opts: &PropagationOptions,
) -> f64 {
    let scale = error_scale_km(leg, Some(v0), Some(min_radius_km));
    ERROR_GAIN * opts.rel_tol.max(TIGHTEST_REL_TOL) * scale
}

/// The smallest [`error_bound_km`] of any verification over `leg`: at the tightest tolerance,
/// on an arc that rises no higher than its ends and dives no deeper (scale factors at their
/// minimum). A tolerance at or below it is one no solution of the leg can be verified to.
pub fn error_floor_km(leg: &Leg) -> f64 {
    // Without an orbit the scale is max(|r0|, |rf|) x (N + 1), its depth factor 1.
    ERROR_GAIN * TIGHTEST_REL_TOL * error_scale_km(leg, None, None)
}

/// Propagates `v0` accurately over `leg` and classifies the arc.
pub fn verify(
    leg: &Leg,
    v0: &Vector3<f64>,
    opts: &PropagationOptions,
) -> Result<Verified, PropagationError> {
    let (p, swept) = propagate_rkn_swept(&leg.body, &State::new(leg.r0, *v0), leg.tof_s, opts)?;
    let d = p.state.r - leg.rf;
    let miss_km = if d.norm().is_finite() {
        d.norm()
    } else {
        f64::INFINITY
    };
    let family = family_of(leg, v0, swept);
    Ok(Verified {
        integration_error_km: error_bound_km(leg, v0, p.min_radius_km, opts),
        miss_km,
        family,
        propagation: p,
    })
}

/// The family of the arc from [r0, v0] over `leg` that sweeps `swept_rad` (see the module
/// documentation).
pub fn family_of(leg: &Leg, v0: &Vector3<f64>, swept_rad: f64) -> Family {
    // A polar arc (h_z ~ 0, which J2 keeps) goes either way.
    let h = leg.r0.cross(v0);
    let direction = if h.z.abs() <= POLAR_HZ * h.norm() {
        leg.direction
    } else if h.z > 0.0 {
        Direction::Prograde
    } else {
        Direction::Retrograde
    };
    // rf on r0's ray: revs + 1 whole turns, and no Keplerian pair to tell the branch (two
    // radial lines, or one tangential member at zero chord): the leg's own on its count.
    if super::resonant::on_ray(&leg.transfer()) {
        let revs = super::resonant::revs_of(swept_rad);
        let branch = match revs {
            0 => Branch::Single,
            n if n == leg.revs => leg.branch,
            _ => Branch::Left,
        };
        return Family {
            revs,
            branch: Some(branch),
            direction,
        };
    }
    let mu = leg.body.mu_km3_s2;
    let kepler = |revs: u32, branch: Branch| {
        solve_lambert_branch(
            mu,
            &Transfer::new(leg.r0, leg.rf, leg.tof_s, revs, branch, direction)
                .with_normal(leg.normal),
        )
        .ok()
    };
    // The angle the requested family's Keplerian solution sweeps (its own direction); when it
    // has none, whole turns of the transfer angle.
    let own = kepler(leg.revs, leg.branch);
    let reference = own
        .as_ref()
        .and_then(|k| swept_angle_rad(mu, &leg.r0, &k.v0, leg.tof_s))
        .unwrap_or(leg.revs as f64 * TAU);
    let turns = ((swept_rad - reference) / TAU).round();
    let revs = (leg.revs as f64 + turns).max(0.0) as u32;
    let branch = if revs == 0 {
        Some(Branch::Single)
    } else {
        let pair = |b: Branch| match &own {
            Some(k) if revs == leg.revs && b == leg.branch => Some(*k),
            _ => kepler(revs, b),
        };
        let left = pair(Branch::Left);
        let right = pair(Branch::Right);
        match (left, right) {
            (Some(l), Some(r)) => Some(if (v0 - l.v0).norm() <= (v0 - r.v0).norm() {
                Branch::Left
            } else {
                Branch::Right
            }),
            _ => None,
        }
    };
    Family {
        revs,
        branch,
        direction,
    }
}
