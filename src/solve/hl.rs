//! `hl`: homotopic perturbed Lambert, virtual-target form — the HL baseline of Yang et al.
//! 2022, Sec. V.B (their ref. \[15\]: Yang, Luo, Zhang & Tang, "Homotopic perturbed Lambert
//! algorithm for long-duration rendezvous optimization", JGCD 38(11), 2015).
//!
//! The 2015 paper was not available; what is known (../shared/reference.md, "The HL
//! baseline") is that the homotopy parameter acts on the deviation of the terminal position,
//! the cap is 10000 iterations, and one HL iteration costs one Keplerian solve and one
//! perturbed propagation. This is the virtual-target iteration (Zhang et al. 2009; `prtlambertT.m`
//! of BraudeMechInd4-0/BackwardIntPerturbedLambert) made homotopic by moving the aim point only
//! by a fraction λ of the deviation:
//!
//! ```text
//! aim_0 = rf;  v_k = Lambert(r0, aim_k, tof, N, branch);  r_k = J2-propagate(r0, v_k, tof)
//! aim_{k+1} = aim_k - λ_k (r_k - rf)
//! ```
//!
//! Schedule ([`Schedule::default`]):
//! - λ_0 = min(1, 0.01 |rf| / miss_0): the first move of the aim point is at most 1 % of |rf|
//!   (so a huge Keplerian miss is not thrown back at full length), and a small one is
//!   corrected in full (λ_0 = 1, the plain virtual-target step: the two-body limit converges
//!   in one iteration);
//! - a trial that reduces the miss is accepted and λ <- min(1, 1.5 λ);
//! - a trial that does not, whose N-revolution Keplerian problem is infeasible (N revolutions
//!   no longer fit in tof to the moved aim point) or otherwise unsolvable, or whose
//!   propagation fails, is undone (aim point and iterate kept) and λ <- λ / 2;
//! - the iteration stops at the tolerance, at the cap, on a non-finite state, or as stalled
//!   when λ falls below 1e-9 (no fraction of the deviation reduces the miss: -deviation is not
//!   a descent direction there).
//!
//! Why: near the solution the aim error obeys e_{k+1} = (I - λ J) e_k with J = d r_end / d aim,
//! the identity plus the J2 sensitivity, which grows with N; the iteration contracts for λ
//! below about 2 / (largest eigenvalue of J) and converges at best at the rate 1 - λ. Growing
//! λ after each success and halving it after each failure keeps it near the largest useful
//! value without knowing J. Measured with `examples/solver_stats.rs` (400 random Jupiter legs
//! per N, seed 2022; converged / mean iterations):
//!
//! | schedule                         | N = 0       | N = 5       | N = 10      | N = 20      |
//! |----------------------------------|-------------|-------------|-------------|-------------|
//! | **default** (λ_0 as above, x1.5) | 400 / 1.9   | 399 / 3.8   | 400 / 4.5   | 399 / 6.2   |
//! | λ_0 = 1, x1.5                    | 400 / 1.9   | 399 / 3.7   | 400 / 4.3   | 398 / 6.0   |
//! | λ_0 = 1, x2                      | 400 / 1.9   | 399 / 3.7   | 400 / 4.5   | 398 / 6.0   |
//! | λ_0 = 0.25, x1.5                 | 400 / 5.5   | 399 / 6.9   | 400 / 7.4   | 399 / 8.7   |
//! | λ_0 = 0.1, x1.5                  | 400 / 7.6   | 399 / 9.0   | 400 / 9.5   | 399 / 10.8  |
//!
//! A small fixed λ_0 buys nothing but iterations (the first rejections are cheap anyway); the
//! cap of the first move at 1 % of |rf| kept one N = 20 leg that λ_0 = 1 lost. Iterations grow
//! slowly with N (the J2 sensitivity of the aim point), far more slowly than the HL of Yang et
//! al. 2022 (Fig. 10), whose implementation details are unknown: do not read this HL's
//! iteration counts as theirs.
//!
//! Known failure modes (all measured failures are of these kinds): (1) legs whose time of
//! flight is within about 1e-4 of the N-revolution minimum, where the Left and Right Keplerian
//! solutions merge (the fold): the aim point the J2 solution needs lies where the N-revolution
//! Keplerian problem is infeasible, or on the other branch's side of the fold, and the
//! iteration stalls at the boundary (crossing the fold onto the other branch, with the boundary
//! point found by bisection or by projection along the gradient of the minimum time, was tried
//! and did not make these legs converge); (2) transfer angles near 180 deg (mod 360) out of the
//! equator, where the plane of r0 and the aim point is fixed by the aim's tiny offset from the
//! line of r0, so the Keplerian velocity is ill-conditioned in the aim point; (3) N >= 20-30
//! with large deviations (stalls). sn solves most of these.
//!
//! Counting: every trial is one iteration and one Keplerian solve; a solvable trial is one
//! propagation. The residual history records the accepted iterate's miss after each iteration
//! (so it is non-increasing). The returned v0 is the accepted iterate's (the best one). The
//! solution keeps the leg's branch.

use super::shooting::{Iterate, Shooter, Stop, TrialFailure};
use super::{Leg, Method, Solution, SolveError, SolveOptions, Stage};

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
    let mut sh = Shooter::new(leg, opts);
    let kep = sh.keplerian()?;
    if let Some(stop) = sh.impact.clone() {
        return Ok(sh.finish(Method::Hl, kep.v0, kep.v0, stop));
    }
    sh.begin(Stage::Homotopy);
    let stop = match sh.evaluate(kep.v0) {
        Ok(start) => {
            sh.record(start.miss_km);
            iterate(&mut sh, start, opts.cap(Method::Hl), schedule)
        }
        Err(stop) => stop,
    };
    Ok(sh.finish(Method::Hl, kep.v0, kep.v0, stop))
}

fn iterate(sh: &mut Shooter, start: Iterate, cap: usize, schedule: &Schedule) -> Stop {
    let tol = sh.opts.tol_km;
    let mut cur = start;
    let mut aim = sh.leg.rf;
    let mut lambda = (schedule.first_shift * sh.leg.rf.norm() / cur.miss_km)
        .min(schedule.initial)
        .min(schedule.max);
    let mut last_failure: Option<TrialFailure> = None;
    loop {
        if cur.miss_km < tol {
            match sh.confirm(&mut cur) {
                Ok(true) => return Stop::Converged,
                Ok(false) => {}
                Err(stop) => return stop,
            }
        }
        if sh.iterations >= cap {
            return Stop::CapReached { cap };
        }
        sh.iterations += 1;
        let trial_aim = aim - cur.deviation * lambda;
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
