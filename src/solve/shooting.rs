//! Shared pieces of the shooting solvers: counted J2 propagations and Keplerian Lambert
//! solves, the best-iterate record, the forward-difference and variational Jacobians of the
//! terminal position with respect to v0, the plain Newton loop, and the verification that
//! turns an iteration into a [`Solution`].
//!
//! Sources: the Newton shooting of Yang, Li, Feng & Vasile (JGCD 2022), Sec. II.B, Eqs. (2)–(4):
//! `H_i = d r_f / d v_0` at the i-th iterate, `Δv_i = H_i^{-1} (r_f - r_i)`,
//! `v_{i+1} = v_i + Δv_i`, with `H_i` by forward differences of `δv = 1e-6` km/s in each
//! component (3 extra propagations per iteration); the variational alternative
//! (`dynamics::propagate_with_velocity_partials`, one propagation with 18 extra equations)
//! is offered for methods that want an exact Jacobian.
//!
//! Choices:
//! - A method drives a [`Shooter`]: it asks it for Keplerian solves ([`Shooter::keplerian`],
//!   [`Shooter::lambert`]) and propagations ([`Shooter::evaluate`], [`Shooter::fd_jacobian`],
//!   [`Shooter::evaluate_with_partials`]), which count themselves and keep the best iterate
//!   (smallest miss) seen; it records the residual history itself ([`Shooter::record`]); at
//!   the end [`Shooter::finish`] verifies the best iterate and builds the [`Solution`].
//! - Verification: a propagation of the best iterate's v0 at [`SolveOptions::propagation`].
//!   When the iterate was itself obtained by a plain [`propagate()`] at those very options (the
//!   case of sn and hl), that propagation *is* the verification — the integrator is
//!   deterministic, so propagating the same v0 again would return the same bits — and it is
//!   reused rather than repeated. An iterate from a propagation with partials, or at other
//!   options ([`Shooter::iteration_propagation`], for methods that iterate at a looser
//!   tolerance), is propagated afresh, and that propagation is counted.
//! - The Newton loop ([`Shooter::newton`]) is the paper's, without step control: it ends on
//!   convergence, at the cap, on a singular or non-finite Jacobian or step, on a propagation
//!   error, or when the miss exceeds [`DIVERGED_FACTOR`] times the larger of the starting miss
//!   and |rf| (the iterate has left the region of the problem; such arcs are hyperbolic escapes
//!   or collisions, and going on only burns propagations).

use super::stage::{Note, Outcome, Stage, StageRun, compose};
pub use super::stage::{Stop, TrialFailure};
use super::verify::{Verified, partials_options, verification_options_from, verify};
use super::{Leg, Method, Solution, SolveError, SolveOptions, Status, sig4};
use crate::Vector3;
use crate::dynamics::{
    Propagation, PropagationOptions, State, propagate, propagate_with_velocity_partials,
};
use crate::kepler::{LambertError, LambertSolution, periapsis_in_arc_km};
use nalgebra::Matrix3;
use std::time::Instant;

/// Forward-difference step of the Jacobian, km/s (Yang et al. 2022, Sec. II.B).
pub const FD_STEP_KM_S: f64 = 1e-6;

/// Iterate impact: a dip this many misses below min radius (docs/design/verification.md#margin).
pub const IMPACT_MARGIN: f64 = 4.0;

/// Keplerian periapsis below this x min radius: an impact (docs/design/verification.md#depth).
pub const KEPLER_IMPACT_DEPTH: f64 = 0.5;
/// ... on legs whose transfer angle's sine exceeds this (docs/design/verification.md#depth).
pub const KEPLER_IMPACT_MIN_SIN: f64 = 1e-2;

/// Diverged past this x max(starting miss, |rf|): ends escapes (docs/design/shooting.md#diverged).
pub const DIVERGED_FACTOR: f64 = 100.0;

/// An inexact Newton step that did not halve the miss expects this fraction of it next.
pub const STALLED_RATIO: f64 = 0.01;

/// Re-measure a miss this far below its expectation (measured: docs/design/fast.md#remeasure).
pub const REMEASURE_BELOW: f64 = 0.03;

/// The outcome of a stage that ended with `stop`.
pub fn outcome_of(stop: &Stop) -> Outcome {
    match stop {
        Stop::Converged => Outcome::Converged,
        other => Outcome::Stopped(other.clone()),
    }
}

/// `full` with its relative (and, in proportion, absolute) tolerance raised to `rel_tol` when
/// that is looser: the settings of an inexact propagation.
pub fn loosened(full: &PropagationOptions, rel_tol: f64) -> PropagationOptions {
    let rel = rel_tol.max(full.rel_tol);
    PropagationOptions {
        rel_tol: rel,
        abs_tol: full.abs_tol * rel / full.rel_tol,
        ..*full
    }
}

/// How the Newton loop gets `H = d r_f / d v_0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Jacobian {
    /// Forward differences with this step in each velocity component, km/s: 3 extra plain
    /// propagations per iteration.
    ForwardDifference { dv_km_s: f64 },
    /// Variational equations: each iterate is one propagation with velocity partials.
    VelocityPartials,
}

/// One propagated velocity.
#[derive(Clone, Debug, PartialEq)]
pub struct Iterate {
    /// Departure velocity, km/s.
    pub v0: Vector3<f64>,
    /// Its J2 propagation over the leg's time of flight.
    pub propagation: Propagation,
    /// `r(tof) - rf`, km.
    pub deviation: Vector3<f64>,
    /// `|deviation|`, km.
    pub miss_km: f64,
    /// The accurate verification of this velocity, when it was verified
    /// ([`Shooter::evaluate_verified`]); its propagation is then `propagation`.
    pub verified: Option<Box<Verified>>,
}

impl Iterate {
    /// Whether this iterate is verified and arrives within `tol_km` counting its integration
    /// error.
    pub fn meets(&self, tol_km: f64) -> bool {
        self.verified
            .as_ref()
            .is_some_and(|v| v.miss_km + v.integration_error_km < tol_km)
    }

    /// Whether iterating on from this iterate is over: `None` when it is not verified, `true`
    /// when it meets the tolerance or its integration error bound alone takes half of it or
    /// more (more iterations cannot shrink the bound), `false` when a further step may still
    /// bring the miss down to what the bound leaves.
    pub fn settled(&self, tol_km: f64) -> Option<bool> {
        let v = self.verified.as_ref()?;
        Some(self.meets(tol_km) || v.integration_error_km >= 0.5 * tol_km)
    }
}

/// Counters of a [`Shooter`] at the start of a stage.
#[derive(Clone, Copy, Debug, Default)]
struct Counts {
    iterations: usize,
    propagations: usize,
    stm_propagations: usize,
    kepler_solves: usize,
}

/// Counted propagations and Lambert solves on one leg, with the best iterate seen.
#[derive(Debug)]
pub struct Shooter<'a> {
    /// The leg (validated by the caller).
    pub leg: &'a Leg,
    /// Tolerance, cap and verification propagation settings.
    pub opts: &'a SolveOptions,
    /// Propagation settings inside the iteration (default: `opts.propagation`).
    pub iteration_propagation: PropagationOptions,
    /// Settings of the accurate verification propagation ([`verification_options_from`]).
    pub verification: PropagationOptions,
    /// The leg's Keplerian solution, solved once for the verification's settings and
    /// [`Shooter::keplerian`].
    kepler: Result<LambertSolution, LambertError>,
    /// Plain J2 propagations so far.
    pub propagations: usize,
    /// Propagations with partials so far.
    pub stm_propagations: usize,
    /// Keplerian Lambert solves so far.
    pub kepler_solves: usize,
    /// Accurate verification propagations so far (also counted in `propagations`).
    pub verifications: usize,
    /// Iterations so far (the methods advance it).
    pub iterations: usize,
    /// Residual history (the methods record it).
    pub history: Vec<f64>,
    /// Set when an iterate showed that the solution it heads for goes through the body
    /// ([`Stop::Impact`]; the iteration that saw it ends, and fast goes on to its next start)
    /// or the Keplerian solution does ([`Stop::KeplerImpact`]; every method ends there).
    pub impact: Option<Stop>,
    /// Warnings about the start (no usable network, ...), for the solution.
    pub notes: Vec<Note>,
    /// The stages ended so far ([`Shooter::begin`], [`Shooter::end`]).
    pub stages: Vec<StageRun>,
    /// When set, an iterate within the tolerance in the iteration's own propagation ends the
    /// iteration unverified (the intermediate stages of J2 continuation, whose solutions only
    /// start the next stage).
    pub unverified: bool,
    open: Option<(Stage, Counts)>,
    best: Option<Iterate>,
    started: Instant,
}

impl<'a> Shooter<'a> {
    /// Starts the clock on a solve of `leg`.
    pub fn new(leg: &'a Leg, opts: &'a SolveOptions) -> Self {
        let kepler = leg.lambert_to(&leg.rf);
        let kepler_v0 = kepler.as_ref().ok().map(|k| k.v0);
        Shooter {
            leg,
            opts,
            iteration_propagation: opts.propagation,
            verification: verification_options_from(
                leg,
                opts.tol_km,
                &opts.propagation,
                kepler_v0.as_ref(),
            ),
            kepler,
            propagations: 0,
            verifications: 0,
            stm_propagations: 0,
            kepler_solves: 0,
            iterations: 0,
            history: Vec::new(),
            impact: None,
            notes: Vec::new(),
            stages: Vec::new(),
            unverified: false,
            open: None,
            best: None,
            started: Instant::now(),
        }
    }

    fn counts(&self) -> Counts {
        Counts {
            iterations: self.iterations,
            propagations: self.propagations,
            stm_propagations: self.stm_propagations,
            kepler_solves: self.kepler_solves,
        }
    }

    /// Opens a stage: what is counted from now until [`Shooter::end`] is its cost. A stage
    /// still open is ended first as [`Outcome::Done`].
    pub fn begin(&mut self, stage: Stage) {
        if self.open.is_some() {
            self.end(Outcome::Done);
        }
        self.open = Some((stage, self.counts()));
    }

    /// Renames the open stage (when its start is known only after its first propagation).
    pub fn restage(&mut self, stage: Stage) {
        if let Some((s, _)) = &mut self.open {
            *s = stage;
        }
    }

    /// Ends the open stage with `outcome` (nothing when none is open).
    pub fn end(&mut self, outcome: Outcome) {
        let Some((stage, at)) = self.open.take() else {
            return;
        };
        let now = self.counts();
        self.stages.push(StageRun {
            stage,
            iterations: now.iterations - at.iterations,
            propagations: now.propagations - at.propagations,
            stm_propagations: now.stm_propagations - at.stm_propagations,
            kepler_solves: now.kepler_solves - at.kepler_solves,
            outcome,
        });
    }

    /// Ends the open stage with the outcome of `stop`.
    pub fn end_with(&mut self, stop: &Stop) {
        self.end(outcome_of(stop));
    }

    /// Sine of the leg's transfer angle.
    fn sin_transfer(&self) -> f64 {
        let leg = self.leg;
        leg.r0.normalize().cross(&leg.rf.normalize()).norm()
    }

    /// The best iterate so far.
    pub fn best(&self) -> Option<&Iterate> {
        self.best.as_ref()
    }

    /// The leg's Keplerian Lambert solution (to rf), counted. When its arc dives below
    /// [`KEPLER_IMPACT_DEPTH`] of the leg's minimum radius, records [`Stop::KeplerImpact`] in
    /// [`Shooter::impact`]: the methods end there.
    pub fn keplerian(&mut self) -> Result<LambertSolution, SolveError> {
        self.kepler_solves += 1;
        let kep = self.kepler.clone().map_err(|e| match e {
            LambertError::NoConvergence { .. } => SolveError::Kepler(e),
            other => SolveError::Leg(self.leg.lambert_error(other)),
        })?;
        let leg = self.leg;
        let limit = leg.min_radius();
        // Near 0/180/360 degrees the Keplerian solution can be a degenerate, nearly radial
        // line that no J2 solution follows (fast starts elsewhere there): no verdict from it.
        if !self.opts.allow_impact
            && self.sin_transfer() > KEPLER_IMPACT_MIN_SIN
            && let Some(rp) = periapsis_in_arc_km(leg.body.mu_km3_s2, &leg.r0, &kep.v0, leg.tof_s)
            && rp < KEPLER_IMPACT_DEPTH * limit
        {
            self.impact = Some(Stop::KeplerImpact {
                periapsis_km: rp,
                limit_km: limit,
            });
        }
        Ok(kep)
    }

    /// A Keplerian Lambert solution from r0 to `target` with the leg's N, branch, direction
    /// and normal, counted.
    pub fn lambert(&mut self, target: &Vector3<f64>) -> Result<LambertSolution, LambertError> {
        self.kepler_solves += 1;
        self.leg.lambert_to(target)
    }

    /// A Keplerian Lambert solution from r0 to `target` in the plane of `normal` (which must be
    /// normal to r0 and, unless `target` is on r0's line, to `target`), with the leg's N,
    /// branch and direction, counted.
    pub fn lambert_in_plane(
        &mut self,
        target: &Vector3<f64>,
        normal: &Vector3<f64>,
    ) -> Result<LambertSolution, LambertError> {
        self.kepler_solves += 1;
        let leg = self.leg;
        crate::kepler::solve_lambert_branch(
            leg.body.mu_km3_s2,
            &leg.transfer_to(target).with_normal(Some(*normal)),
        )
    }

    /// Appends the current iterate's miss to the residual history.
    pub fn record(&mut self, miss_km: f64) {
        self.history.push(miss_km);
    }

    fn deviation(&self, p: &Propagation) -> Result<(Vector3<f64>, f64), Stop> {
        let s = &p.state;
        if !(s.r.iter().chain(s.v.iter()).all(|c| c.is_finite())) {
            return Err(Stop::NonFinite {
                what: "terminal state".into(),
            });
        }
        let d = s.r - self.leg.rf;
        Ok((d, d.norm()))
    }

    /// Whether `it` shows a clear impact: its arc dips below the leg's minimum radius by more
    /// than [`IMPACT_MARGIN`] times its miss. Records it.
    fn impact_in(&mut self, it: &Iterate) -> Result<(), Stop> {
        let min_r = it.propagation.min_radius_km;
        let below = min_r + IMPACT_MARGIN * it.miss_km < self.leg.min_radius();
        // Near 0/180/360 degrees the iterates wander far from the solution's plane on the way
        // (a random Saturn N = 15 leg at 180 degrees was given up on an iterate 2627 km from rf
        // whose solution clears the surface).
        if self.opts.allow_impact || !below || self.sin_transfer() <= KEPLER_IMPACT_MIN_SIN {
            return Ok(());
        }
        let stop = Stop::Impact {
            min_radius_km: min_r,
            limit_km: self.leg.min_radius(),
            miss_km: it.miss_km,
        };
        self.impact = Some(stop.clone());
        Err(stop)
    }

    fn consider(&mut self, it: &Iterate) {
        let better = self.best.as_ref().is_none_or(|b| {
            if b.meets(self.opts.tol_km) {
                return false;
            }
            it.miss_km < b.miss_km || (it.verified.is_some() && it.v0 == b.v0)
        });
        if better {
            self.best = Some(it.clone());
        }
    }

    fn plain(&mut self, v0: &Vector3<f64>) -> Result<Propagation, Stop> {
        if !v0.iter().all(|c| c.is_finite()) {
            return Err(Stop::NonFinite {
                what: "departure velocity".into(),
            });
        }
        self.propagations += 1;
        let s0 = State::new(self.leg.r0, *v0);
        propagate(
            &self.leg.body,
            &s0,
            self.leg.tof_s,
            &self.iteration_propagation,
        )
        .map_err(Stop::Propagation)
    }

    /// Propagates `v0` (counted) and returns it as an iterate; keeps it if it is the best.
    pub fn evaluate(&mut self, v0: Vector3<f64>) -> Result<Iterate, Stop> {
        let propagation = self.plain(&v0)?;
        let (deviation, miss_km) = self.deviation(&propagation)?;
        let it = Iterate {
            v0,
            propagation,
            deviation,
            miss_km,
            verified: None,
        };
        self.consider(&it);
        self.impact_in(&it)?;
        Ok(it)
    }

    /// Verifies `v0` accurately ([`verify`], counted as a propagation) and returns it as an
    /// iterate whose deviation is the accurate one; keeps it if it is the best.
    pub fn evaluate_verified(&mut self, v0: Vector3<f64>) -> Result<Iterate, Stop> {
        if !v0.iter().all(|c| c.is_finite()) {
            return Err(Stop::NonFinite {
                what: "departure velocity".into(),
            });
        }
        self.propagations += 1;
        self.verifications += 1;
        let v = verify(self.leg, &v0, &self.verification).map_err(Stop::Propagation)?;
        let (deviation, miss_km) = self.deviation(&v.propagation)?;
        let it = Iterate {
            v0,
            propagation: v.propagation.clone(),
            deviation,
            miss_km,
            verified: Some(Box::new(v)),
        };
        self.consider(&it);
        self.impact_in(&it)?;
        Ok(it)
    }

    /// The end of an iteration loop's step, if it is one: `Converged` when `cur` meets the
    /// tolerance and its verification confirms it ([`Shooter::confirm`]), the verification's
    /// stop if it fails, `CapReached` at `cap` iterations; `None` to go on.
    pub fn done(&mut self, cur: &mut Iterate, cap: usize) -> Option<Stop> {
        if cur.miss_km < self.opts.tol_km {
            if self.unverified {
                return Some(Stop::Converged);
            }
            match self.confirm(cur) {
                Ok(true) => return Some(Stop::Converged),
                Ok(false) => {}
                Err(stop) => return Some(stop),
            }
        }
        (self.iterations >= cap).then_some(Stop::CapReached { cap })
    }

    /// For an iterate that meets the tolerance in the iteration's own propagation: verifies
    /// it (unless it is already verified) and replaces it by the verified iterate. `true` when
    /// that ends the iteration ([`Iterate::settled`]). When it does not (the iteration's
    /// propagation was not accurate enough), the rest of the iteration propagates at the
    /// verification's settings.
    pub fn confirm(&mut self, cur: &mut Iterate) -> Result<bool, Stop> {
        if cur.verified.is_none() {
            *cur = self.evaluate_verified(cur.v0)?;
            // The history's entry for this iterate becomes its accurate miss.
            if let Some(last) = self.history.last_mut() {
                *last = cur.miss_km;
            }
        }
        let ok = cur.settled(self.opts.tol_km) == Some(true);
        if !ok {
            self.iteration_propagation = self.verification;
        }
        Ok(ok)
    }

    /// Propagates `v0` with the velocity partials (counted) and returns the iterate with
    /// `H = d r_f / d v_0`; keeps it if it is the best.
    pub fn evaluate_with_partials(
        &mut self,
        v0: Vector3<f64>,
    ) -> Result<(Iterate, Matrix3<f64>), Stop> {
        if !v0.iter().all(|c| c.is_finite()) {
            return Err(Stop::NonFinite {
                what: "departure velocity".into(),
            });
        }
        self.stm_propagations += 1;
        let s0 = State::new(self.leg.r0, v0);
        let (propagation, block) = propagate_with_velocity_partials(
            &self.leg.body,
            &s0,
            self.leg.tof_s,
            &partials_options(&self.iteration_propagation),
        )
        .map_err(Stop::Propagation)?;
        let (deviation, miss_km) = self.deviation(&propagation)?;
        let h = block.fixed_view::<3, 3>(0, 0).into_owned();
        let it = Iterate {
            v0,
            propagation,
            deviation,
            miss_km,
            verified: None,
        };
        self.consider(&it);
        self.impact_in(&it)?;
        Ok((it, h))
    }

    /// `H = d r_f / d v_0` at `at` by forward differences of `dv_km_s` (3 counted propagations).
    pub fn fd_jacobian(&mut self, at: &Iterate, dv_km_s: f64) -> Result<Matrix3<f64>, Stop> {
        let mut h = Matrix3::zeros();
        for j in 0..3 {
            let mut v = at.v0;
            v[j] += dv_km_s;
            let p = self.plain(&v)?;
            let col = (p.state.r - at.propagation.state.r) / dv_km_s;
            if !col.iter().all(|c| c.is_finite()) {
                return Err(Stop::NonFinite {
                    what: "Jacobian column".into(),
                });
            }
            h.set_column(j, &col);
        }
        Ok(h)
    }

    /// The plain Newton loop of Yang et al. 2022, Eq. (3), from `v_start`, at most `cap`
    /// iterations: records the residual history (starting with `v_start`'s miss) and returns
    /// why it stopped.
    pub fn newton(&mut self, v_start: Vector3<f64>, jacobian: Jacobian, cap: usize) -> Stop {
        self.newton_with(v_start, jacobian, cap, None)
    }

    /// [`Shooter::newton`], with each iterate propagated at the settings `inexact` gives for
    /// the miss expected there (a loose propagation where the miss will be large), when given:
    /// `(settings for an expected miss in km, the start's expected miss in km)`. An iterate whose
    /// miss falls far below its expectation is measured again at the settings its own miss
    /// calls for, so each step is taken from a deviation accurate to about a tenth.
    pub fn newton_with(
        &mut self,
        v_start: Vector3<f64>,
        jacobian: Jacobian,
        cap: usize,
        inexact: Option<(&dyn Fn(f64) -> PropagationOptions, f64)>,
    ) -> Stop {
        let plain_step =
            |sh: &mut Self, v: Vector3<f64>| -> Result<(Iterate, Option<Matrix3<f64>>), Stop> {
                match jacobian {
                    Jacobian::ForwardDifference { .. } => Ok((sh.evaluate(v)?, None)),
                    Jacobian::VelocityPartials => {
                        let (it, h) = sh.evaluate_with_partials(v)?;
                        Ok((it, Some(h)))
                    }
                }
            };
        // Once the verification took over the iteration's settings ([`Shooter::confirm`]),
        // they stay.
        let step = |sh: &mut Self, v: Vector3<f64>, expected_km: f64| {
            let Some((settings, _)) = inexact else {
                return plain_step(sh, v);
            };
            if sh.iteration_propagation == sh.verification {
                return plain_step(sh, v);
            }
            sh.iteration_propagation = settings(expected_km);
            let first = plain_step(sh, v)?;
            if first.0.miss_km < REMEASURE_BELOW * expected_km {
                let again = settings(first.0.miss_km);
                if again != sh.iteration_propagation {
                    sh.iteration_propagation = again;
                    return plain_step(sh, v);
                }
            }
            Ok(first)
        };
        let mut expected_km = inexact.map_or(f64::INFINITY, |(_, e)| e);
        let (mut cur, mut h_cur) = match step(self, v_start, expected_km) {
            Ok(x) => x,
            Err(stop) => return stop,
        };
        self.record(cur.miss_km);
        let limit_km = DIVERGED_FACTOR * cur.miss_km.max(self.leg.rf.norm());
        let mut last_miss_km = f64::INFINITY;
        loop {
            if let Some(stop) = self.done(&mut cur, cap) {
                return stop;
            }
            let h = match (jacobian, h_cur) {
                (Jacobian::ForwardDifference { dv_km_s }, _) => {
                    match self.fd_jacobian(&cur, dv_km_s) {
                        Ok(h) => h,
                        Err(stop) => return stop,
                    }
                }
                (Jacobian::VelocityPartials, Some(h)) => h,
                (Jacobian::VelocityPartials, None) => return Stop::Singular,
            };
            let Some(dv) = h.lu().solve(&(-cur.deviation)) else {
                return Stop::Singular;
            };
            if !dv.iter().all(|c| c.is_finite()) {
                return Stop::NonFinite {
                    what: "Newton step".into(),
                };
            }
            self.iterations += 1;
            // Newton's contraction so far (a quadratic one, once near, is faster: the
            // remeasurement catches it).
            let ratio = if last_miss_km.is_finite() {
                (cur.miss_km / last_miss_km).clamp(1e-3, 1.0)
            } else {
                0.02
            };
            // A step that did not halve the miss may have met the propagation's own error
            // (its model is not an upper bound on every arc): the next is measured tighter.
            let ratio = if ratio > 0.5 { STALLED_RATIO } else { ratio };
            expected_km = (ratio * cur.miss_km).max(0.1 * self.opts.tol_km);
            last_miss_km = cur.miss_km;
            (cur, h_cur) = match step(self, cur.v0 + dv, expected_km) {
                Ok(x) => x,
                Err(stop) => return stop,
            };
            self.record(cur.miss_km);
            if cur.miss_km > limit_km {
                return Stop::Diverged {
                    miss_km: cur.miss_km,
                    limit_km,
                };
            }
        }
    }

    /// Verifies the best iterate (unless it already is) and builds the solution; `stop` is
    /// why the iteration ended. `guess_v0` is reported as `v0` (with an infinite miss) when no
    /// iterate was propagated.
    pub fn finish(
        mut self,
        method: Method,
        kepler_v0: Vector3<f64>,
        guess_v0: Vector3<f64>,
        stop: Stop,
    ) -> Solution {
        self.end_with(&stop);
        let tol = self.opts.tol_km;
        let best = self.best.take();
        let verified: Result<(Vector3<f64>, Verified), (Vector3<f64>, Stop)> = match best {
            Some(Iterate {
                v0,
                verified: Some(v),
                ..
            }) => Ok((v0, *v)),
            Some(b) => {
                self.propagations += 1;
                self.verifications += 1;
                verify(self.leg, &b.v0, &self.verification)
                    .map(|v| (b.v0, v))
                    .map_err(|e| (b.v0, Stop::Propagation(e)))
            }
            None => Err((guess_v0, stop.clone())),
        };
        let leg = self.leg;
        let verdict: Option<String>;
        let mut sol = Solution {
            method,
            branch: leg.branch,
            status: Status::NotConverged,
            converged: false,
            v0: guess_v0,
            vf: Vector3::from_element(f64::NAN),
            miss_km: f64::INFINITY,
            integration_error_km: f64::NAN,
            reached: None,
            iterations: self.iterations,
            propagations: self.propagations,
            verifications: self.verifications,
            stm_propagations: self.stm_propagations,
            kepler_solves: self.kepler_solves,
            seconds: 0.0,
            min_radius_km: f64::NAN,
            impact: false,
            residual_history: std::mem::take(&mut self.history),
            kepler_v0,
            guess_v0,
            message: None,
            stages: std::mem::take(&mut self.stages),
            notes: std::mem::take(&mut self.notes),
        };
        match verified {
            Ok((v0, v)) => {
                let mut status = v.status(leg, tol, self.opts.allow_impact);
                // Every road that came close headed through the body.
                let impact_seen = stop.is_impact() || self.impact.is_some();
                if status == Status::NotConverged && impact_seen {
                    status = Status::Impact;
                }
                let min_r = v.propagation.min_radius_km;
                verdict = match status {
                    Status::Converged => None,
                    Status::NotConverged if stop == Stop::Converged => Some(format!(
                        "not converged: the iteration met the tolerance, but the accurate \
                         verification misses by {} km (integration error up to {} km; \
                         tolerance {} km)",
                        sig4(v.miss_km),
                        sig4(v.integration_error_km),
                        sig4(tol)
                    )),
                    Status::NotConverged => Some(stop.describe(v.miss_km, tol)),
                    Status::Impact if v.miss_km >= tol => {
                        let why = if stop.is_impact() {
                            &stop
                        } else {
                            self.impact.as_ref().unwrap_or(&stop)
                        };
                        Some(why.describe(v.miss_km, tol))
                    }
                    Status::Impact => Some(format!(
                        "impact: the arc passes {} km from the centre of {}, below the minimum \
                         radius {} km (it arrives within {} km of rf)",
                        sig4(min_r),
                        leg.body.name,
                        sig4(leg.min_radius()),
                        sig4(v.miss_km)
                    )),
                    Status::WrongFamily => Some(format!(
                        "wrong family: the arc arrives (miss {} km) but on {}, not the requested \
                         {}",
                        sig4(v.miss_km),
                        v.family,
                        leg.family()
                    )),
                };
                sol.status = status;
                sol.converged = status == Status::Converged;
                sol.v0 = v0;
                sol.vf = v.propagation.state.v;
                sol.miss_km = v.miss_km;
                sol.integration_error_km = v.integration_error_km;
                sol.reached = Some(v.family);
                sol.min_radius_km = min_r;
                sol.impact = min_r < leg.min_radius();
            }
            Err((v0, why)) => {
                if why.is_impact() {
                    sol.status = Status::Impact;
                    sol.impact = true;
                }
                if let Stop::KeplerImpact { periapsis_km, .. } = why {
                    sol.min_radius_km = periapsis_km;
                }
                sol.v0 = v0;
                verdict = Some(format!(
                    "{} (no verified iterate)",
                    why.describe(f64::INFINITY, tol)
                ));
            }
        }
        sol.message = compose(verdict, &sol.notes, &sol.stages);
        sol.propagations = self.propagations;
        sol.verifications = self.verifications;
        sol.seconds = self.started.elapsed().as_secs_f64();
        sol
    }
}
