//! Homotopic perturbed Lambert in virtual-target form (Yang, Luo, Zhang & Tang, JGCD 2015).
//!
//! `hl` is the HL baseline of Yang et al. 2022, Sec. V.B (their ref. \[15\]: "Homotopic
//! perturbed Lambert algorithm for long-duration rendezvous optimization", JGCD 38(11), 2015):
//! each iteration solves the Keplerian problem to an aim point and propagates the result under
//! J2, and the aim point moves by a fraction λ of the terminal deviation:
//!
//! ```text
//! aim_0 = rf;  v_k = Lambert(r0, aim_k, tof, N, branch);  r_k = J2-propagate(r0, v_k, tof)
//! aim_{k+1} = aim_k - λ_k (r_k - rf)
//! ```
//!
//! Schedule ([`Schedule::default`]): λ_0 = min(1, 0.01 |rf| / miss_0); a trial that reduces
//! the miss is accepted and λ grows x1.5 (at most 1); one that does not, or whose Keplerian
//! problem or propagation fails, is undone and λ halves; the iteration stops at the tolerance,
//! at the cap, on a non-finite state, or as stalled when λ falls below 1e-9. Why this schedule,
//! its measurement and the known failure modes: `docs/design/hl.md`.
//!
//! Counting: every trial is one iteration and one Keplerian solve; a solvable trial is one
//! propagation. The residual history records the accepted iterate's miss after each iteration
//! (so it is non-increasing). The returned v0 is the accepted iterate's (the best one). The
//! solution keeps the leg's branch.

use super::shooting::{Iterate, Shooter, Stop, TrialFailure};
use super::{Leg, Method, Solution, SolveError, SolveOptions, Stage};
use crate::dynamics::PropagationOptions;

/// Iteration cap when none is given (Yang et al. 2022, Table 5).
pub const MAX_ITERATIONS: usize = 10_000;

/// The homotopy-fraction schedule (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Schedule {
    /// Largest λ of the first trial.
    pub initial: f64,
    /// The first trial moves the aim point by at most this fraction of |rf|:
    /// λ_0 = min(initial, first_shift * |rf| / miss_0).
    pub first_shift: f64,
    /// Factor applied to λ after an accepted trial.
    pub grow: f64,
    /// Factor applied to λ after a rejected or infeasible trial.
    pub shrink: f64,
    /// Largest λ.
    pub max: f64,
    /// The iteration stops as stalled when λ falls below this.
    pub min: f64,
}

impl Default for Schedule {
    fn default() -> Self {
        Schedule {
            initial: 1.0,
            first_shift: 0.01,
            grow: 1.5,
            shrink: 0.5,
            max: 1.0,
            min: 1e-9,
        }
    }
}

/// Solves a validated leg with the default schedule; prefer [`super::solve`].
pub fn solve(leg: &Leg, opts: &SolveOptions) -> Result<Solution, SolveError> {
    solve_with(leg, opts, &Schedule::default())
}

/// Solves a validated leg with the given schedule.
pub fn solve_with(
    leg: &Leg,
    opts: &SolveOptions,
    schedule: &Schedule,
) -> Result<Solution, SolveError> {
    solve_inexact(leg, opts, schedule, None)
}

/// [`solve_with`], with each trial propagated at the settings `inexact` gives for the current
/// miss in km (looser while it is large) when given: `fast`'s fallback. The paper's `hl`
/// propagates every trial at the leg's settings.
pub fn solve_inexact(
    leg: &Leg,
    opts: &SolveOptions,
    schedule: &Schedule,
    inexact: Option<&dyn Fn(f64) -> PropagationOptions>,
) -> Result<Solution, SolveError> {
    let mut sh = Shooter::new(leg, opts);
    let kep = sh.keplerian()?;
    if let Some(stop) = sh.impact.clone() {
        return Ok(sh.finish(Method::Hl, kep.v0, kep.v0, stop));
    }
    sh.begin(Stage::Homotopy);
    if let Some(settings) = inexact {
        sh.iteration_propagation = settings(f64::INFINITY);
    }
    let stop = match sh.evaluate(kep.v0) {
        Ok(start) => {
            sh.record(start.miss_km);
            iterate(&mut sh, start, opts.cap(Method::Hl), schedule, inexact)
        }
        Err(stop) => stop,
    };
    Ok(sh.finish(Method::Hl, kep.v0, kep.v0, stop))
}

fn iterate(
    sh: &mut Shooter,
    start: Iterate,
    cap: usize,
    schedule: &Schedule,
    inexact: Option<&dyn Fn(f64) -> PropagationOptions>,
) -> Stop {
    let mut cur = start;
    let mut aim = sh.leg.rf;
    let mut lambda = (schedule.first_shift * sh.leg.rf.norm() / cur.miss_km)
        .min(schedule.initial)
        .min(schedule.max);
    let mut last_failure: Option<TrialFailure> = None;
    loop {
        if let Some(stop) = sh.done(&mut cur, cap) {
            return stop;
        }
        sh.iterations += 1;
        let trial_aim = aim - cur.deviation * lambda;
        // A trial is compared with the current miss: its error must be well below it (once
        // the verification took over the settings, they stay).
        if let Some(settings) = inexact
            && sh.iteration_propagation != sh.verification
        {
            sh.iteration_propagation = settings(cur.miss_km);
        }
        let outcome = match sh.lambert(&trial_aim) {
            Ok(sol) => match sh.evaluate(sol.v0) {
                Ok(trial) if trial.miss_km < cur.miss_km => {
                    aim = trial_aim;
                    cur = trial;
                    Trial::Accepted
                }
                Ok(_) => Trial::Rejected,
                Err(Stop::Propagation(e)) => Trial::Failed(TrialFailure::Propagation(e)),
                Err(stop) => return stop,
            },
            Err(e) => Trial::Failed(TrialFailure::Kepler(e)),
        };
        match outcome {
            Trial::Accepted => lambda = (lambda * schedule.grow).min(schedule.max),
            Trial::Rejected => {
                lambda *= schedule.shrink;
                last_failure = None;
            }
            Trial::Failed(why) => {
                lambda *= schedule.shrink;
                last_failure = Some(why);
            }
        }
        sh.record(cur.miss_km);
        if lambda < schedule.min {
            return Stop::HomotopyStalled {
                fraction: lambda,
                failure: last_failure,
            };
        }
    }
}

/// What became of one trial.
enum Trial {
    /// It reduced the miss and is the new iterate.
    Accepted,
    /// It was propagated but did not reduce the miss.
    Rejected,
    /// Its Keplerian problem had no solution, or its propagation failed: why.
    Failed(TrialFailure),
}
