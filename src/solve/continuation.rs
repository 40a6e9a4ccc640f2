//! J2 continuation: the oblateness homotopy that `fast` falls back to when every other
//! correction failed. The leg is solved with J2 scaled by λ, from λ = 0 (where the Keplerian
//! solution is exact) to λ = 1, each stage by Newton from the previous stage's solution with
//! the Jacobian propagated as velocity partials (2-3x cheaper here than forward differences);
//! a stage that fails is retried with half the λ step, a stage that succeeds lets the next step
//! grow by half, and a stage whose iterate heads through the body ends the continuation.
//!
//! It is slow (tens of Newton iterations) but follows the solution family continuously, so it
//! converges on legs whose J2 solution lies km/s away from the Keplerian one, where `sn`,
//! `hl` and the virtual-target iteration fail (measured: 2 of 5500 random Jupiter legs;
//! `DETAIL=1 cargo run --release --example fast_cost` lists such legs). It may end on a J2
//! solution other than the one a start near it would reach; every solution is verified like
//! any other.

use super::shooting::{FD_STEP_KM_S, Jacobian, Shooter, Stop};
use super::{Leg, Method, Outcome, Solution, SolveOptions, Stage, StageRun};
use crate::Vector3;
use std::time::Instant;

/// First λ step.
pub const FIRST_STEP: f64 = 0.25;
/// Largest λ step.
pub const MAX_STEP: f64 = 0.5;
/// Smallest λ step before giving up.
pub const MIN_STEP: f64 = 1e-3;
/// Newton iterations per stage.
pub const STAGE_CAP: usize = 12;
/// Tolerance of the stages before the last, km (at least the leg's): their solutions only
/// start the next stage, whose first miss is the λ step's J2 effect (km to thousands of km).
pub const STAGE_TOL_KM: f64 = 1.0;

/// Counts of the stages before the last.
#[derive(Default)]
struct Spent {
    propagations: usize,
    stm_propagations: usize,
    iterations: usize,
    history: Vec<f64>,
}

impl Spent {
    /// The continuation's stage when it ended unconverged with `stop`.
    fn stopped(&self, stop: Stop) -> Box<StageRun> {
        Box::new(StageRun {
            stage: Stage::Continuation,
            iterations: self.iterations,
            propagations: self.propagations,
            stm_propagations: self.stm_propagations,
            kepler_solves: 0,
            outcome: Outcome::Stopped(stop),
        })
    }
}

/// Continues from the Keplerian solution `kepler_v0` of `leg` up to full J2. `Err` with the
/// continuation's stage (its counts, and why it ended: [`Stop::ContinuationStalled`] when a
/// stage fails at the smallest step, [`Stop::ContinuationImpact`] when a stage's iterate heads
/// through the body, [`Stop::CapReached`] when the iteration cap `cap` is spent).
pub fn solve(
    leg: &Leg,
    opts: &SolveOptions,
    kepler_v0: Vector3<f64>,
    cap: usize,
) -> Result<Solution, Box<StageRun>> {
    let started = Instant::now();
    let fd = Jacobian::ForwardDifference {
        dv_km_s: FD_STEP_KM_S,
    };
    let mut spent = Spent::default();
    let (mut lambda, mut step, mut v) = (0.0f64, FIRST_STEP, kepler_v0);
    let stage_opts = SolveOptions {
        tol_km: opts.tol_km.max(STAGE_TOL_KM),
        ..*opts
    };
    // Iterates are propagated at the tolerance their expected miss needs (fast's inexact
    // Newton); the first of a stage expects what the previous stage's first met.
    let mut first_miss_km = f64::INFINITY;
    // J2 does not enter the tolerance model: one for every stage.
    let settings = super::inexact::settings(leg, &opts.propagation);
    loop {
        let next = (lambda + step).min(1.0);
        let mut staged = leg.clone();
        staged.body.j2 = leg.body.j2 * next;
        let last = next >= 1.0;
        let mut sh = Shooter::new(&staged, if last { opts } else { &stage_opts });
        sh.unverified = !last;
        let stage_cap = STAGE_CAP.min(cap.saturating_sub(spent.iterations));
        if stage_cap == 0 {
            return Err(spent.stopped(Stop::CapReached { cap }));
        }
        let inexact = Some((
            &settings as &dyn Fn(f64) -> crate::dynamics::PropagationOptions,
            first_miss_km,
        ));
        let stop = sh.newton_with(v, Jacobian::VelocityPartials, stage_cap, inexact);
        if let Some(&m) = sh.history.first() {
            first_miss_km = m;
        }
        spent.propagations += sh.propagations;
        spent.stm_propagations += sh.stm_propagations;
        spent.iterations += sh.iterations;
        spent.history.extend(&sh.history);
        let best = sh.best().map(|b| b.v0);
        if let (Stop::Converged, Some(best)) = (&stop, best) {
            v = best;
            lambda = next;
            step = (1.5 * step).min(MAX_STEP);
            if lambda >= 1.0 {
                break;
            }
        } else if let Stop::Impact {
            min_radius_km,
            limit_km,
            ..
        } = stop
        {
            // Smaller λ steps follow the same family below the surface: on the six-body bench
            // no run was rescued after a stage's impact (docs/design/fast.md#continuation-impact).
            return Err(spent.stopped(Stop::ContinuationImpact {
                lambda: next,
                min_radius_km,
                limit_km,
            }));
        } else {
            step *= 0.5;
            if step < MIN_STEP {
                return Err(spent.stopped(Stop::ContinuationStalled { lambda, step }));
            }
        }
    }
    // The last stage was the leg itself: one more propagation verifies its solution.
    let mut sh = Shooter::new(leg, opts);
    let stop = sh.newton(v, fd, 0);
    let stop_of_last = stop.clone();
    let mut sol = sh.finish(Method::Fast, kepler_v0, kepler_v0, stop);
    sol.propagations += spent.propagations;
    sol.stm_propagations += spent.stm_propagations;
    sol.iterations += spent.iterations;
    let mut history = spent.history;
    history.extend(&sol.residual_history);
    sol.residual_history = history;
    sol.seconds = started.elapsed().as_secs_f64();
    sol.stages = vec![StageRun {
        stage: Stage::Continuation,
        iterations: sol.iterations,
        propagations: sol.propagations,
        stm_propagations: sol.stm_propagations,
        kepler_solves: sol.kepler_solves,
        outcome: if sol.converged {
            Outcome::Converged
        } else {
            Outcome::Stopped(stop_of_last)
        },
    }];
    Ok(sol)
}
