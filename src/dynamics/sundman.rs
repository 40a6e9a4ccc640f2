//! Propagation under point-mass plus J2 gravity with the Sundman time transformation
//! `dt = (r / r0)^alpha ds`, by DOP853 in the new independent variable `s`.
//!
//! Source: K. F. Sundman, "Mémoire sur le problème des trois corps", Acta Math. 36 (1912);
//! the generalised form `dt = c r^alpha ds` and its use with Runge–Kutta step control as in
//! Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.9 (regularisation of the two-body problem).
//!
//! Why: in physical time a Runge–Kutta method spends most of its steps near periapsis and its
//! along-track error grows with the periapsis passages; in `s` the steps spread evenly in
//! (generalised) anomaly, which at the tight tolerances of a verification takes fewer steps
//! for a smaller error on eccentric arcs (measured in `examples/verification_accuracy.rs`,
//! logged in `docs/design/verification.md`).
//!
//! Choices:
//! - The integrated state is `[r, v, t]`; the error norm covers all seven components, since an
//!   error in `t` is an along-track position error `v dt`.
//! - Ending at `t = tof`: the integration in `s` stops at the first accepted step that would
//!   pass `tof`, that step is discarded, and the rest (less than one step) is integrated in
//!   physical time at the same tolerances, tried first as one step of that length, so the end
//!   time is exact and no interpolation enters the final state.
//! - Forward arcs only; a negative or zero `tof` is propagated in physical time.

use super::dop853::{DenseOutput, Dop853Options, StepObserver, integrate, integrate_from_step};
use super::j2::J2Gravity;
use super::propagate::{
    MinRadius, Propagation, PropagationError, PropagationOptions, State, dop_options, state_rhs,
};
use crate::body::Body;
use nalgebra::Vector3;

/// Exponent of `dt/ds` ~ `r^alpha`: 1 halves 3/2's worst error (docs/design/verification.md#alpha).
pub const SUNDMAN_ALPHA: f64 = 1.0;

/// Propagates `s0` for `tof_s` seconds with the Sundman transformation (see the module
/// documentation); the same contract as [`super::propagate()`].
pub fn propagate_sundman(
    body: &Body,
    s0: &State,
    tof_s: f64,
    opts: &PropagationOptions,
) -> Result<Propagation, PropagationError> {
    propagate_sundman_alpha(body, s0, tof_s, opts, SUNDMAN_ALPHA)
}

/// [`propagate_sundman`] with an explicit exponent `alpha` (for measurements).
pub fn propagate_sundman_alpha(
    body: &Body,
    s0: &State,
    tof_s: f64,
    opts: &PropagationOptions,
    alpha: f64,
) -> Result<Propagation, PropagationError> {
    propagate_swept(body, s0, tof_s, opts, alpha).map(|(p, _)| p)
}

/// [`propagate_sundman`] that also returns the angle the arc sweeps about the body's centre,
/// rad: the sum over the steps of the angle from one step's position to the next, positive in
/// the sense of the motion (about the angular momentum r x v at the step's start). Divided by
/// 2 pi it counts the revolutions made.
pub fn propagate_sundman_swept(
    body: &Body,
    s0: &State,
    tof_s: f64,
    opts: &PropagationOptions,
) -> Result<(Propagation, f64), PropagationError> {
    propagate_swept(body, s0, tof_s, opts, SUNDMAN_ALPHA)
}

fn propagate_swept(
    body: &Body,
    s0: &State,
    tof_s: f64,
    opts: &PropagationOptions,
    alpha: f64,
) -> Result<(Propagation, f64), PropagationError> {
    super::propagate::validate(body, s0, tof_s, opts)?;
    let physical = PropagationOptions {
        scheme: super::propagate::Scheme::Dop853,
        ..*opts
    };
    let opts = &physical;
    if tof_s <= 0.0 {
        let p = super::propagate::propagate_physical(body, s0, tof_s, opts)?;
        let swept = -step_angle(&s0.r, &s0.v, &p.state.r);
        return Ok((p, swept));
    }
    let g = J2Gravity::new(body);
    let r_ref = s0.r.norm();
    let inv_ref = 1.0 / r_ref;
    // powf costs as much as the rest of the right-hand side: the usual exponents by hand.
    let dt_ds = move |rn: f64| {
        let x = rn * inv_ref;
        if alpha == 1.0 {
            x
        } else if alpha == 1.5 {
            x * x.sqrt()
        } else {
            x.powf(alpha)
        }
    };
    let rhs = |_s: f64, y: &[f64; 7], dy: &mut [f64; 7]| {
        let r = Vector3::new(y[0], y[1], y[2]);
        let k = dt_ds(r.norm());
        let a = g.acceleration(&r);
        dy[0] = k * y[3];
        dy[1] = k * y[4];
        dy[2] = k * y[5];
        dy[3] = k * a[0];
        dy[4] = k * a[1];
        dy[5] = k * a[2];
        dy[6] = k;
    };
    let dop = Dop853Options {
        rel_tol: opts.rel_tol,
        abs_tol: opts.abs_tol,
        max_steps: opts.max_steps,
        error_components: 7,
    };
    let mut y = [0.0; 7];
    y[..6].copy_from_slice(&s0.to_array());
    let mut watch = EndAt {
        min: MinRadius::new(&y, tof_s),
        tof_s,
        before: None,
        swept_rad: 0.0,
    };
    let (mut steps, mut rejected, mut evaluations) = (0, 0, 0);
    // s runs like time at r0; a span of tof keeps DOP853's step limits in scale, and the loop
    // goes on when an arc that stays inside r0 needs more.
    let mut s = 0.0;
    loop {
        let mut dop_left = dop;
        dop_left.max_steps = opts.max_steps.saturating_sub(steps + rejected).max(1);
        let sol = integrate(rhs, s, &y, s + tof_s, &dop_left, &mut watch)?;
        steps += sol.stats.steps;
        rejected += sol.stats.rejected_steps;
        evaluations += sol.stats.evaluations;
        if let Some(b) = watch.before {
            y = b;
            break;
        }
        s = sol.t;
        y = sol.y;
    }
    // The rest, shorter than the step just discarded, in physical time: tried as one step.
    let rest = tof_s - y[6];
    let mut y6 = [0.0; 6];
    y6.copy_from_slice(&y[..6]);
    let mid = State::from_array(&y6);
    let mut tail_watch = MinRadius::new(&y6, rest);
    let tail = integrate_from_step(
        |_t: f64, y: &[f64; 6], dy: &mut [f64; 6]| state_rhs(&g, y, dy),
        0.0,
        &y6,
        rest,
        &dop_options(opts),
        &mut tail_watch,
        Some(rest),
    )?;
    let end = State::from_array(&tail.y);
    let min_radius_km = watch.min.min_r.min(tail_watch.min_r).min(end.r.norm());
    let swept_rad = watch.swept_rad + step_angle(&mid.r, &mid.v, &end.r);
    let p = Propagation {
        state: end,
        steps: steps + tail.stats.steps,
        rejected_steps: rejected + tail.stats.rejected_steps,
        evaluations: evaluations + tail.stats.evaluations,
        min_radius_km,
        impact: min_radius_km < body.radius_km,
        stm: None,
    };
    Ok((p, swept_rad))
}

/// The angle from `r_old` to `r_new` about the angular momentum `r_old x v_old`, in
/// (-pi, pi]: one step of an arc turns far less than half a revolution.
pub(crate) fn step_angle(r_old: &Vector3<f64>, v_old: &Vector3<f64>, r_new: &Vector3<f64>) -> f64 {
    let c = r_old.cross(r_new);
    let h = r_old.cross(v_old);
    let sin = c.norm().copysign(c.dot(&h));
    sin.atan2(r_old.dot(r_new))
}

/// Stops the integration in `s` before the step that passes `tof_s`, keeping the state
/// before it, and tracks the minimum radius of the steps kept.
struct EndAt {
    min: MinRadius,
    tof_s: f64,
    before: Option<[f64; 7]>,
    swept_rad: f64,
}

impl StepObserver<7> for EndAt {
    #[inline(always)]
    fn accepted(&mut self, s_old: f64, y_old: &[f64; 7], s_new: f64, y_new: &[f64; 7]) -> bool {
        if y_new[6] >= self.tof_s {
            self.before = Some(*y_old);
            return false;
        }
        let at = |y: &[f64; 7], o: usize| Vector3::new(y[o], y[o + 1], y[o + 2]);
        self.swept_rad += step_angle(&at(y_old, 0), &at(y_old, 3), &at(y_new, 0));
        self.min.accepted(s_old, y_old, s_new, y_new)
    }

    fn dense(&mut self, dense: &DenseOutput<7>) {
        self.min.dense(dense);
    }

    #[inline(always)]
    fn stop(&mut self) -> bool {
        self.before.is_some()
    }
}
