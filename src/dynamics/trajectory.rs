//! Trajectory sampling for plots: states at evenly spaced times along one propagation.
//!
//! Method: a single DOP853 integration over the whole arc (the same step sequence as
//! [`super::propagate()`]), with the samples inside each step taken from the step's
//! 7th-order dense output (Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.6; CONTD8 of
//! `dop853.f`). Dense output costs 3 extra evaluations per step that holds a sample and does
//! not change the steps, so the last sample is exactly [`super::propagate()`]'s final
//! state and the interpolated ones are accurate to about the integration tolerance.
//!
//! Conventions: times in seconds from the start (`0` to `tof_s`, negative when backward);
//! states in km and km/s in the body-centred inertial frame.

use super::dop853::{DenseOutput, StepObserver, integrate};
use super::j2::J2Gravity;
use super::propagate::{
    PropagationError, PropagationOptions, State, dop_options, state_rhs, validate,
};
use crate::body::Body;

/// `n_points >= 2` states at the times `tof_s * k / (n_points - 1)`, `k = 0 .. n_points - 1`:
/// the first is `s0` itself, the last the propagated final state.
pub fn sample_trajectory(
    body: &Body,
    s0: &State,
    tof_s: f64,
    n_points: usize,
    opts: &PropagationOptions,
) -> Result<Vec<(f64, State)>, PropagationError> {
    validate(body, s0, tof_s, opts)?;
    if n_points < 2 {
        return Err(PropagationError::InvalidInput {
            field: "n_points".into(),
            value: n_points as f64,
            why: "need at least 2 points (both ends of the arc)",
        });
    }
    let denom = (n_points - 1) as f64;
    let time_of = |k: usize| tof_s * (k as f64 / denom);
    let mut samples = Vec::with_capacity(n_points);
    samples.push((0.0, *s0));
    if tof_s == 0.0 {
        samples.extend((1..n_points).map(|k| (time_of(k), *s0)));
        return Ok(samples);
    }

    sample_along(body, s0, tof_s, opts, samples, n_points, time_of)
}

/// States at `times` (s from the start, increasing, the first 0 and the last `tof_s > 0`)
/// from one integration, like [`sample_trajectory`]: the first is `s0`, the last the
/// propagated final state, the others from the dense output (exports at a uniform step).
pub fn sample_trajectory_at(
    body: &Body,
    s0: &State,
    tof_s: f64,
    times: &[f64],
    opts: &PropagationOptions,
) -> Result<Vec<(f64, State)>, PropagationError> {
    validate(body, s0, tof_s, opts)?;
    let ordered = times.windows(2).all(|w| w[1] > w[0]);
    if times.len() < 2
        || times[0] != 0.0
        || times[times.len() - 1] != tof_s
        || !ordered
        || tof_s <= 0.0
    {
        return Err(PropagationError::InvalidInput {
            field: "times".into(),
            value: times.len() as f64,
            why: "need increasing times from 0 to tof_s > 0",
        });
    }
    sample_along(
        body,
        s0,
        tof_s,
        opts,
        vec![(0.0, *s0)],
        times.len(),
        |k: usize| times[k],
    )
}

/// One integration of `s0` over `tof_s` (non-zero) that appends the states at `time_of(k)`,
/// `k = samples.len() .. count - 1`, to `samples` from the dense output, and the final state at
/// `tof_s` last.
fn sample_along(
    body: &Body,
    s0: &State,
    tof_s: f64,
    opts: &PropagationOptions,
    samples: Vec<(f64, State)>,
    count: usize,
    time_of: impl Fn(usize) -> f64,
) -> Result<Vec<(f64, State)>, PropagationError> {
    let g = J2Gravity::new(body);
    let rhs = |_t: f64, y: &[f64; 6], dy: &mut [f64; 6]| state_rhs(&g, y, dy);
    let mut sampler = Sampler {
        next: samples.len(),
        samples,
        last: count - 1,
        dir: tof_s.signum(),
        time_of,
    };
    let sol = integrate(
        rhs,
        0.0,
        &s0.to_array(),
        tof_s,
        &dop_options(opts),
        &mut sampler,
    )?;
    let mut samples = sampler.samples;
    // Interior times never reach tof_s, but guard against rounding all the same.
    while samples.len() < count - 1 {
        samples.push(((sampler.time_of)(samples.len()), State::from_array(&sol.y)));
    }
    samples.push((tof_s, State::from_array(&sol.y)));
    Ok(samples)
}

/// Collects the interior samples from the dense output of the steps that contain them.
struct Sampler<T: Fn(usize) -> f64> {
    samples: Vec<(f64, State)>,
    /// Index of the next sample to take.
    next: usize,
    /// Index of the final sample (taken from the integrator's end state).
    last: usize,
    dir: f64,
    time_of: T,
}

impl<T: Fn(usize) -> f64> StepObserver<6> for Sampler<T> {
    fn accepted(&mut self, _t_old: f64, _y_old: &[f64; 6], t_new: f64, _y_new: &[f64; 6]) -> bool {
        self.next < self.last && ((self.time_of)(self.next) - t_new) * self.dir <= 0.0
    }

    fn dense(&mut self, dense: &DenseOutput<6>) {
        let t_new = dense.t_end();
        while self.next < self.last {
            let t = (self.time_of)(self.next);
            if (t - t_new) * self.dir > 0.0 {
                break;
            }
            self.samples.push((t, State::from_array(&dense.eval(t))));
            self.next += 1;
        }
    }
}
