//! Inexact propagation: the relative tolerance at which an iterate whose miss is expected to be
//! large may be propagated, so that its error stays about a tenth of that miss (a residual
//! evaluated only as accurately as the next step needs). `fast`'s virtual target, Broyden and
//! Newton runs, its `hl` fallback and J2 continuation size their propagations with it; the
//! measurements behind the constants: `docs/design/fast.md#error-gain`.

use super::Leg;
use super::shooting::loosened;
use crate::dynamics::PropagationOptions;

/// Loosest relative tolerance used for an iterate.
pub const LOOSEST_REL_TOL: f64 = 1e-7;
/// Position error over rel_tol x |rf| (N + 1) / 11, taken high (docs/design/fast.md#error-gain).
pub const ERROR_GAIN: f64 = 1e4;

/// The length that [`ERROR_GAIN`] x rel_tol multiplies to give a propagation's position error:
/// |rf| scaled by the arc's length in revolutions (the error grows about linearly with it;
/// [`ERROR_GAIN`] is for up to 11 revolutions, the longest N = 10 leg).
pub fn error_scale_km(leg: &Leg) -> f64 {
    leg.rf.norm() * (leg.revs as f64 + 1.0) / 11.0
}

/// `full` loosened to the relative tolerance whose expected error is a tenth of
/// `expected_miss_km` (never looser than [`LOOSEST_REL_TOL`], never tighter than `full`).
pub fn tolerance_for(
    full: &PropagationOptions,
    expected_miss_km: f64,
    scale_km: f64,
) -> PropagationOptions {
    let rel = (0.1 * expected_miss_km / (ERROR_GAIN * scale_km)).min(LOOSEST_REL_TOL);
    if rel.is_nan() {
        return loosened(full, LOOSEST_REL_TOL);
    }
    loosened(full, rel)
}

/// [`tolerance_for`] on `leg` as a function of the expected miss in km: what
/// [`super::shooting::Shooter::newton_with`] and [`super::hl::solve_inexact`] take.
pub fn settings(leg: &Leg, full: &PropagationOptions) -> impl Fn(f64) -> PropagationOptions {
    let full = *full;
    let scale = error_scale_km(leg);
    move |expected_km| tolerance_for(&full, expected_km, scale)
}
