//! `fast`: j2lambert's default — a virtual-target iteration from the Keplerian solution whose
//! early iterates are propagated at looser tolerances, with the network's guess, Newton, `hl`
//! and J2 continuation as fallbacks.
//!
//! The Keplerian solution's J2 miss, propagated at [`FIRST_REL_TOL`], seeds the virtual target
//! ([`virtual_target`]): each iterate is one Keplerian solve to an aim point and one propagation
//! at the loosest tolerance its expected miss allows, and the aim moves against the deviation
//! through a Broyden-updated aim Jacobian; the last iterate's propagation is the verification.
//! On 180/360-degree legs the virtual target is skipped ([`plane_swings`], [`full_turn_start`]);
//! near 0/180 degrees the transfer plane is searched ([`plane_newton`]); when the virtual target
//! stalls, [`broyden`] on v0, Newton restarts (best iterate, network guess, Keplerian solution),
//! `hl` and J2 continuation ([`super::continuation`]) take over, each recorded as a stage
//! ([`super::stage`], `Solution::stages`). It starts from the Keplerian solution, not the
//! network's guess: one virtual-target step lands 25x (N = 10) to 260x (N = 0) closer. The
//! stages with their costs, and the measurements behind each constant: `docs/design/fast.md`.

use super::guess::{corrected_start, usable_model};
use super::inexact::{self, error_scale_km, tolerance_for};
pub use super::inexact::{ERROR_GAIN, LOOSEST_REL_TOL};
use super::plane_search::plane_starts;
pub use super::shooting::REMEASURE_BELOW;
use super::shooting::{FD_STEP_KM_S, Iterate, Jacobian, Shooter, Stop, loosened};
use super::stage::compose;
use super::{
    Handover, JacobianKind, Leg, Method, Outcome, Solution, SolveError, SolveOptions, Stage,
    StageRun, StartPoint, Status,
};
use crate::Vector3;
use crate::dynamics::PropagationOptions;
use crate::learn::igg::GuessModel;

/// Largest homotopy fraction of the `hl` fallback (the paper's hl stops at 1): on legs where
/// the virtual target contracts by ~1 % a step, λ > 1 over-relaxes
/// (docs/design/fast.md#hl-over-relaxed).
pub const HL_MAX_FRACTION: f64 = 4.0;
/// Smallest homotopy fraction of the `hl` fallback (the paper's hl goes to 1e-9): no fallback
/// run that converged ever tried one below 5e-3 (docs/design/fast.md#hl-floor).
pub const HL_MIN_FRACTION: f64 = 1e-3;
/// Iteration cap when none is given (Broyden and fallback iterations together).
pub const MAX_ITERATIONS: usize = 2000;
/// Virtual-target iterations before handing over to Broyden.
pub const VT_CAP: usize = 30;
/// A virtual-target iteration that shrinks the miss by less than this hands over to Broyden.
pub const VT_MAX_RATIO: f64 = 0.5;
/// Broyden iterations before falling back to Newton.
pub const BROYDEN_CAP: usize = 40;
/// Newton run cap off 180/360-degree legs: past it Newton wanders (docs/design/fast.md#newton-cap).
pub const NEWTON_RUN_CAP: usize = 40;
/// Steps that reduce the miss by less than half before falling back.
pub const MAX_STALLS: usize = 4;
/// Loose first propagation: the Keplerian miss only seeds a step (docs/design/fast.md#first-tol).
pub const FIRST_REL_TOL: f64 = 1e-9;
/// The virtual target is skipped (for Broyden on v0) when rf's distance from r0's line is
/// below this many times the miss to correct (see [`plane_swings`]).
pub const PLANE_SWING_MARGIN: f64 = 1.0;
/// A 360-degree start is considered below this sine of the transfer angle ...
pub const FULL_TURN_SIN: f64 = 1e-3;
/// ... when the Keplerian solution's angular momentum is below this fraction of the periodic
/// orbit's (a nearly radial arc).
pub const RADIAL_H_RATIO: f64 = 0.2;

/// Plane search first within this many Kepler misses of r0's line (docs/design/fast.md#near-180).
pub const NEAR_DEGENERATE_MARGIN: f64 = 3.0;
/// Planes of [`plane_starts`] Newton is tried from.
pub const PLANE_TRIES: usize = 3;
/// Newton iterations from one searched plane.
pub const PLANE_NEWTON_CAP: usize = 12;

/// First virtual-target step's miss ratio per revolution (measured: docs/design/fast.md#vt-ratio).
pub const VT_RATIO_PER_REV: f64 = 5e-4;

/// Solves a validated leg; prefer [`super::solve_with_model`], which validates first.
pub fn solve(
    leg: &Leg,
    opts: &SolveOptions,
    model: Option<&GuessModel>,
) -> Result<Solution, SolveError> {
    let mut sh = Shooter::new(leg, opts);
    let kep = sh.keplerian()?;
    if let Some(stop) = sh.impact.clone() {
        return Ok(sh.finish(Method::Fast, kep.v0, kep.v0, stop));
    }
    // rf on r0's ray: Newton from the J2 return points of the full-turn family first.
    if super::resonant::on_ray(&leg.transfer())
        && let Some(stop) = super::full_turn::solve_from_scan(&mut sh, opts.cap(Method::Fast))
    {
        return Ok(sh.finish(Method::Fast, kep.v0, kep.v0, stop));
    }
    let full_turn = full_turn_start(leg, &kep.v0);
    sh.begin(Stage::VirtualTarget {
        from: if full_turn.is_some() {
            StartPoint::FullTurn
        } else {
            StartPoint::Keplerian
        },
    });
    sh.iteration_propagation = loosened(&opts.propagation, FIRST_REL_TOL);
    let mut first = sh.evaluate(full_turn.unwrap_or(kep.v0));
    // A miss not far above this propagation's own error (J2 = 0, or a tiny J2 effect) says
    // little: measure it again at the tolerance it calls for.
    let scale = error_scale_km(leg);
    if let Ok(it) = &first
        && it.miss_km < 10.0 * ERROR_GAIN * FIRST_REL_TOL * scale
    {
        first = remeasure(&mut sh, &it.clone(), scale);
    }
    let first = match first {
        Ok(it) => it,
        Err(stop) => return Ok(sh.finish(Method::Fast, kep.v0, kep.v0, stop)),
    };
    sh.record(first.miss_km);
    let degenerate = full_turn.is_some() || plane_swings(leg, first.miss_km);
    let cap = opts.cap(Method::Fast);
    let vt = if full_turn.is_some() {
        Err(Handover::FullTurn)
    } else if plane_swings(leg, first.miss_km) {
        Err(Handover::PlaneSwings)
    } else {
        virtual_target(&mut sh, first.clone(), cap)
    };
    let stop = match vt {
        Ok(stop) => stop,
        Err(why) => {
            sh.end(Outcome::HandedOver(why));
            // With a normal the leg names its plane (an exactly 180/360-degree leg needs one):
            // searching other planes would solve another leg.
            let search =
                full_turn.is_none() && leg.normal.is_none() && near_degenerate(leg, first.miss_km);
            match search.then(|| plane_newton(&mut sh, cap)).flatten() {
                Some(stop) => stop,
                None => broyden_chain(&mut sh, model, &kep.v0, &first, full_turn, cap),
            }
        }
    };
    let sol = sh.finish(Method::Fast, kep.v0, kep.v0, stop);
    // An impact seen by the iteration gets one more road, hl's (one seen from the Keplerian
    // solution returned above, before any propagation).
    if !sol.converged {
        return Ok(fall_back_to_hl(leg, opts, sol, degenerate));
    }
    Ok(sol)
}

/// Newton (exact Jacobian, at the leg's tolerance) from each plane of [`plane_starts`] in
/// turn, at most [`PLANE_TRIES`] of them, [`PLANE_NEWTON_CAP`] iterations each;
/// `Some(Stop::Converged)` when one converged (its stage left open for the finish).
fn plane_newton(sh: &mut Shooter, cap: usize) -> Option<Stop> {
    sh.begin(Stage::PlaneSearch { planes: 0 });
    let starts = plane_starts(sh);
    sh.restage(Stage::PlaneSearch {
        planes: starts.len(),
    });
    sh.end(Outcome::Done);
    sh.iteration_propagation = sh.opts.propagation;
    let settings = inexact::settings(sh.leg, &sh.opts.propagation);
    for (k, start) in starts.iter().take(PLANE_TRIES).enumerate() {
        if sh.iterations >= cap {
            break;
        }
        let run_cap = (sh.iterations + PLANE_NEWTON_CAP).min(cap);
        sh.begin(Stage::Newton {
            from: StartPoint::Plane {
                index: k + 1,
                psi_deg: start.psi_rad.to_degrees(),
            },
            jacobian: JacobianKind::VelocityPartials,
        });
        let inexact = Some((
            &settings as &dyn Fn(f64) -> PropagationOptions,
            start.miss_km,
        ));
        let stop = sh.newton_with(start.v0, Jacobian::VelocityPartials, run_cap, inexact);
        if stop == Stop::Converged {
            return Some(stop);
        }
        sh.end_with(&stop);
    }
    None
}

/// The fallbacks after the virtual target: Broyden on v0 from the best iterate, then Newton
/// from the best, the network's guess and the Keplerian solution ([`broyden`], [`fall_back`]).
fn broyden_chain(
    sh: &mut Shooter,
    model: Option<&GuessModel>,
    kepler_v0: &Vector3<f64>,
    first: &Iterate,
    full_turn: Option<Vector3<f64>>,
    cap: usize,
) -> Stop {
    let leg = sh.leg;
    let (from, expected, point) = sh
        .best()
        .map_or((*kepler_v0, first.miss_km, StartPoint::Keplerian), |b| {
            (b.v0, b.miss_km, StartPoint::Best)
        });
    let network = network_fallback(leg, model, *kepler_v0, first);
    // Degenerate geometry makes Newton converge slowly (a nearly singular Jacobian): let its
    // runs take the whole cap there.
    let degenerate = full_turn.is_some() || plane_swings(leg, first.miss_km);
    let restarts = Restarts {
        kepler_v0: *kepler_v0,
        kepler_miss_km: first.miss_km,
        network,
        run_cap: if degenerate { cap } else { NEWTON_RUN_CAP },
        // Near-singular there, the exact Jacobian steps too far; forward differences (sn's)
        // converge.
        jacobian: if degenerate {
            Jacobian::ForwardDifference {
                dv_km_s: FD_STEP_KM_S,
            }
        } else {
            Jacobian::VelocityPartials
        },
    };
    sh.begin(Stage::Broyden { from: point });
    broyden(sh, (from, point), expected, cap, restarts)
}

/// The network's guess from the Keplerian iterate's miss (no extra propagation), as a
/// fallback start; `None` without a usable model.
fn network_fallback(
    leg: &Leg,
    model: Option<&GuessModel>,
    v_d: Vector3<f64>,
    kepler: &Iterate,
) -> Option<Vector3<f64>> {
    let model = usable_model(leg, model).ok()?;
    let start = corrected_start(leg, model, v_d, -kepler.deviation);
    (start.v0 != v_d).then_some(start.v0)
}

/// For a leg whose rf lies on r0's ray, where the only Keplerian transfer between different
/// radii after whole turns is (nearly) a radial line: the orbits through r0 with period
/// tof / (N + 1) in the plane of the leg's normal, one per flight-path angle of `angles_deg`
/// (they all return to r0 under two-body motion; J2 picks among them). `None` for other legs,
/// or when no bound orbit has that period at r0.
fn full_turn_starts(leg: &Leg, angles_deg: &[f64]) -> Option<Vec<Vector3<f64>>> {
    if sin_transfer(leg) >= FULL_TURN_SIN || leg.r0.dot(&leg.rf) <= 0.0 {
        return None;
    }
    let n = leg
        .normal
        .unwrap_or_else(|| leg.r0.cross(&leg.rf))
        .try_normalize(0.0)?;
    let mu = leg.body.mu_km3_s2;
    let period = leg.tof_s / (leg.revs as f64 + 1.0);
    let a = (mu * (period / std::f64::consts::TAU).powi(2)).cbrt();
    let r = leg.r0.norm();
    let v2 = mu * (2.0 / r - 1.0 / a);
    if v2 <= 0.0 {
        return None;
    }
    let sense = match leg.direction {
        crate::kepler::Direction::Prograde => n.z.signum(),
        crate::kepler::Direction::Retrograde => -n.z.signum(),
    };
    let n = if sense < 0.0 { -n } else { n };
    let r_hat = leg.r0 / r;
    let t = n.cross(&r_hat).try_normalize(0.0)?;
    Some(
        angles_deg
            .iter()
            .map(|g: &f64| {
                let (sg, cg) = g.to_radians().sin_cos();
                (t * cg + r_hat * sg) * v2.sqrt()
            })
            .collect(),
    )
}

/// The start of a 360-degree leg whose Keplerian solution `kepler_v0` is nearly radial (its
/// angular momentum below [`RADIAL_H_RATIO`] of the periodic orbit's): the tangential
/// candidate of [`full_turn_starts`]. (Starting instead from the candidate with the smallest
/// miss converged less often: 67/36/32/25/20 % of the stress legs at N = 0/1/2/5/10 against
/// 84/53/54/44/30 %.)
fn full_turn_start(leg: &Leg, kepler_v0: &Vector3<f64>) -> Option<Vector3<f64>> {
    let v = full_turn_starts(leg, &[0.0])?.into_iter().next()?;
    let radial = leg.r0.cross(kepler_v0).norm() < RADIAL_H_RATIO * leg.r0.cross(&v).norm();
    radial.then_some(v)
}

/// Sine of the angle between r0 and rf.
fn sin_transfer(leg: &Leg) -> f64 {
    leg.r0.normalize().cross(&leg.rf.normalize()).norm()
}

/// Whether rf is so close to r0's line (its distance from it below [`PLANE_SWING_MARGIN`]
/// times the miss to correct) that moving the aim point by the miss swings the Keplerian
/// plane, so the virtual target cannot contract.
fn plane_swings(leg: &Leg, miss_km: f64) -> bool {
    sin_transfer(leg) * leg.rf.norm() < PLANE_SWING_MARGIN * miss_km
}

/// Whether rf is within [`NEAR_DEGENERATE_MARGIN`] times the miss of r0's line.
fn near_degenerate(leg: &Leg, miss_km: f64) -> bool {
    sin_transfer(leg) * leg.rf.norm() < NEAR_DEGENERATE_MARGIN * miss_km
}

/// The expected miss ratio of the first virtual-target step on `leg`.
fn vt_ratio_prior(leg: &Leg) -> f64 {
    VT_RATIO_PER_REV * (leg.revs as f64 + 1.0)
}

/// Last resort when every full-step correction failed (measured: 3 of 800 random Jupiter legs
/// at N = 5–10, all with Keplerian misses of 4e4–2e6 km, where `sn` fails too): the damped
/// homotopy of `hl`, whose small first steps survive such starts, then, if hl fails too, the
/// J2 continuation of [`super::continuation`] (2 of 5500 legs of the default bench). The
/// result keeps fast's counts and time added to the fallback's, and says so; if both fail,
/// fast's own best is kept.
fn fall_back_to_hl(leg: &Leg, opts: &SolveOptions, failed: Solution, degenerate: bool) -> Solution {
    // The fallbacks' time counts in the result even when they fail.
    let started = std::time::Instant::now();
    let spent = |mut s: Solution| {
        s.seconds += started.elapsed().as_secs_f64();
        s
    };
    let settings = inexact::settings(leg, &opts.propagation);
    let schedule = super::hl::Schedule {
        max: HL_MAX_FRACTION,
        min: HL_MIN_FRACTION,
        ..super::hl::Schedule::default()
    };
    // The iteration cap is fast's, fallbacks included.
    let left = opts.cap(Method::Fast).saturating_sub(failed.iterations);
    if left == 0 {
        return failed;
    }
    let hl_opts = SolveOptions {
        max_iterations: Some(left.min(opts.cap(Method::Hl))),
        ..*opts
    };
    let hl = super::hl::solve_inexact(leg, &hl_opts, &schedule, Some(&settings)).ok();
    let hl_impact = hl.as_ref().is_some_and(|h| h.status == Status::Impact);
    // A fallback that fails still shows in the result: its stage, counts and time.
    let mut failed = failed;
    if let Some(h) = hl.as_ref().filter(|h| !h.converged) {
        tried(&mut failed, &Tried::from(h), &h.stages);
    }
    let h = match hl.filter(|h| h.converged) {
        Some(h) => h,
        // After fast's own roads headed through the body, hl still runs (it found a Mars
        // N = 7 reference leg's solution above the surface), and J2 continuation only near
        // 180/360 degrees (where it found a random Saturn N = 15 leg's; elsewhere it cost fast
        // 1-2x sn's time on the bench's other branches for nothing found). After fast arrived
        // on another family, no continuation either: it rescued none of 160 such solves on a
        // six-body bench, and skipping it cut a porkchop scan's solve time by 23 %
        // (docs/design/fast.md#continuation-after-wrong-family).
        None if hl_impact
            || (failed.status == Status::Impact && !degenerate)
            || failed.status == Status::WrongFamily =>
        {
            return spent(failed);
        }
        None => {
            let cap = opts.cap(Method::Fast).saturating_sub(failed.iterations);
            match super::continuation::solve(leg, opts, failed.kepler_v0, cap) {
                Ok(c) if c.converged => c,
                Ok(c) => {
                    tried(&mut failed, &Tried::from(&c), &c.stages);
                    return spent(failed);
                }
                Err(stage) => {
                    tried(&mut failed, &Tried::from(&*stage), &[*stage]);
                    return spent(failed);
                }
            }
        }
    };
    let mut residual_history = failed.residual_history;
    residual_history.extend(&h.residual_history);
    let mut stages = failed.stages;
    stages.extend(h.stages.iter().cloned());
    let mut notes = failed.notes;
    notes.extend(h.notes.iter().cloned());
    Solution {
        method: Method::Fast,
        iterations: failed.iterations + h.iterations,
        propagations: failed.propagations + h.propagations,
        verifications: failed.verifications + h.verifications,
        stm_propagations: failed.stm_propagations + h.stm_propagations,
        kepler_solves: failed.kepler_solves + h.kepler_solves,
        seconds: failed.seconds + h.seconds,
        residual_history,
        guess_v0: failed.guess_v0,
        message: compose(None, &notes, &stages),
        stages,
        notes,
        ..h
    }
}

/// The counts of a fallback that did not converge.
struct Tried {
    iterations: usize,
    propagations: usize,
    verifications: usize,
    stm_propagations: usize,
    kepler_solves: usize,
}

impl From<&Solution> for Tried {
    fn from(s: &Solution) -> Self {
        Tried {
            iterations: s.iterations,
            propagations: s.propagations,
            verifications: s.verifications,
            stm_propagations: s.stm_propagations,
            kepler_solves: s.kepler_solves,
        }
    }
}

impl From<&StageRun> for Tried {
    fn from(s: &StageRun) -> Self {
        Tried {
            iterations: s.iterations,
            propagations: s.propagations,
            verifications: 0,
            stm_propagations: s.stm_propagations,
            kepler_solves: s.kepler_solves,
        }
    }
}

/// Adds a fallback that did not converge (its counts and stages) to `failed`, whose v0 and
/// verdict stand, and renders the message's stage chain again.
fn tried(failed: &mut Solution, counts: &Tried, stages: &[StageRun]) {
    let old_chain = super::stage::chain(&failed.stages);
    failed.stages.extend(stages.iter().cloned());
    failed.iterations += counts.iterations;
    failed.propagations += counts.propagations;
    failed.verifications += counts.verifications;
    failed.stm_propagations += counts.stm_propagations;
    failed.kepler_solves += counts.kepler_solves;
    let head = match (&failed.message, &old_chain) {
        (Some(m), Some(c)) => m.strip_suffix(c.as_str()).map(|h| h.trim_end_matches("; ")),
        (Some(m), None) => Some(m.as_str()),
        (None, _) => None,
    };
    let head = head.filter(|h| !h.is_empty()).map(str::to_string);
    let chain = super::stage::chain(&failed.stages);
    failed.message = match (head, chain) {
        (Some(h), Some(c)) => Some(format!("{h}; {c}")),
        (h, c) => h.or(c),
    };
}

/// The virtual-target iteration (as in `hl`, with the full step, λ = 1) seeded by the network:
/// the aim point starts at the two-body arrival of `v_start` (so its Keplerian solution is the
/// guess itself), each iterate is propagated at the tolerance its expected miss needs, and the
/// aim moves against the deviation. Ok(Converged) when verified at the leg's tolerance; Err(why)
/// to hand over to [`broyden`] when the miss stops contracting or the aim becomes infeasible.
fn virtual_target(sh: &mut Shooter, first: Iterate, cap: usize) -> Result<Stop, Handover> {
    let leg = sh.leg;
    let full = sh.opts.propagation;
    let tol_km = sh.opts.tol_km;
    let scale = error_scale_km(leg);
    let (mut aim, _) =
        crate::kepler::propagate_kepler(leg.body.mu_km3_s2, &leg.r0, &first.v0, leg.tof_s)
            .map_err(|error| Handover::NoTwoBodyArrival { error })?;
    let mut v = first.v0;
    let mut expected = first.miss_km;
    let mut last_miss = f64::INFINITY;
    // d r_end / d aim starts as the identity (the plain virtual-target step) and learns the J2
    // part by Broyden's update from each (aim, deviation) pair.
    let mut jac = crate::Matrix3::identity();
    let mut last: Option<(Vector3<f64>, Vector3<f64>)> = None;
    let mut pending = Some(first);
    for _ in 0..VT_CAP {
        let it = match pending.take() {
            Some(it) => it,
            None => {
                sh.iteration_propagation = tolerance_for(&full, expected, scale);
                let at_full = sh.iteration_propagation == full;
                let mut it = measure(sh, v).map_err(Handover::IterateFailed)?;
                if it.miss_km < REMEASURE_BELOW * expected && !at_full {
                    it = remeasure(sh, &it, scale).map_err(Handover::IterateFailed)?;
                }
                sh.record(it.miss_km);
                it
            }
        };
        match it.settled(tol_km) {
            Some(true) => return Ok(Stop::Converged),
            // Verified, but the miss is still above what the bound leaves: step on from the
            // accurate deviation.
            Some(false) => {}
            None if it.miss_km < tol_km => {
                expected = 0.0;
                continue;
            }
            None => {}
        }
        if sh.iterations >= cap {
            return Ok(Stop::CapReached { cap });
        }
        let ratio = it.miss_km / last_miss;
        if ratio > VT_MAX_RATIO {
            return Err(Handover::Contracted {
                ratio,
                limit: VT_MAX_RATIO,
            });
        }
        if let Some((prev_aim, prev_dev)) = last {
            let da = aim - prev_aim;
            let n2 = da.norm_squared();
            if n2 > 0.0 {
                jac += (it.deviation - prev_dev - jac * da) * da.transpose() / n2;
            }
        }
        last = Some((aim, it.deviation));
        let step = jac
            .lu()
            .solve(&(-it.deviation))
            .filter(|s| s.iter().all(|c| c.is_finite()))
            .unwrap_or(-it.deviation);
        aim += step;
        v = sh
            .lambert(&aim)
            .map_err(|error| Handover::AimInfeasible { error })?
            .v0;
        let ratio = if last_miss.is_finite() {
            ratio.max(1e-3)
        } else {
            vt_ratio_prior(leg)
        };
        expected = (ratio * it.miss_km).max(0.1 * tol_km);
        last_miss = it.miss_km;
        sh.iterations += 1;
    }
    Err(Handover::VirtualTargetCap { iterations: VT_CAP })
}

/// Broyden iteration from `v_start` (in the open Broyden stage); returns why the solve's
/// iteration stopped, after the Newton fallbacks when it handed over to them.
fn broyden(
    sh: &mut Shooter,
    (v_start, start_point): (Vector3<f64>, StartPoint),
    first_expected_km: f64,
    cap: usize,
    restarts: Restarts,
) -> Stop {
    let full = sh.opts.propagation;
    let tol_km = sh.opts.tol_km;
    let scale = error_scale_km(sh.leg);
    // The first iterate carries the velocity partials: an exact J2 Jacobian for ~2 PE at full
    // tolerance, much less at the loose tolerance a first iterate needs.
    sh.iteration_propagation = tolerance_for(&full, first_expected_km, scale);
    let (mut first, mut jac) = match sh.evaluate_with_partials(v_start) {
        Ok(x) => x,
        Err(_) => {
            let why = Handover::FirstPropagationFailed;
            return fall_back(sh, (v_start, start_point), cap, why, &restarts);
        }
    };
    if first.miss_km < 0.3 * first_expected_km {
        match remeasure(sh, &first, scale) {
            Ok(it) => first = it,
            Err(_) => {
                let why = Handover::FirstPropagationFailed;
                return fall_back(sh, (v_start, start_point), cap, why, &restarts);
            }
        }
    }
    sh.record(first.miss_km);
    let mut cur = first;
    let mut prev: Option<Iterate> = None;
    let mut last_step = Vector3::zeros();
    let mut stalls = 0;
    let mut expected;
    loop {
        if cur.settled(tol_km) == Some(true) {
            return Stop::Converged;
        }
        if sh.iterations >= cap {
            return Stop::CapReached { cap };
        }
        let latest = (cur.v0, StartPoint::Latest);
        if sh.iterations >= BROYDEN_CAP.min(cap) {
            return fall_back(sh, latest, cap, Handover::BroydenCap, &restarts);
        }
        let mut v = if cur.miss_km < tol_km && cur.verified.is_none() {
            // Met the tolerance at a loose propagation: verify at the leg's tolerance.
            sh.iteration_propagation = full;
            expected = 0.0;
            cur.v0
        } else {
            let moved = prev.as_ref().filter(|p| p.v0 != cur.v0);
            if let Some(p) = moved {
                let dv = cur.v0 - p.v0;
                jac +=
                    (cur.deviation - p.deviation - jac * dv) * dv.transpose() / dv.norm_squared();
                if cur.miss_km > 0.5 * p.miss_km {
                    stalls += 1;
                    if stalls > MAX_STALLS {
                        let best = best_or(sh, latest);
                        return fall_back(sh, best, cap, Handover::SlowProgress, &restarts);
                    }
                }
            }
            let worse = moved.filter(|p| cur.miss_km > p.miss_km).cloned();
            if let Some(p) = worse {
                // Worse than before: halve the step from the previous iterate.
                last_step *= 0.5;
                expected = p.miss_km;
                sh.iteration_propagation = tolerance_for(&full, expected, scale);
                cur = p;
                cur.v0 + last_step
            } else {
                let Some(step) = jac.lu().solve(&(-cur.deviation)) else {
                    return fall_back(sh, latest, cap, Handover::SingularJacobian, &restarts);
                };
                if !step.iter().all(|c| c.is_finite()) {
                    return fall_back(sh, latest, cap, Handover::NonFiniteStep, &restarts);
                }
                let ratio = prev
                    .as_ref()
                    .map_or(0.02, |p| (cur.miss_km / p.miss_km).clamp(1e-3, 1.0));
                expected = (ratio * cur.miss_km).max(0.1 * tol_km);
                sh.iteration_propagation = tolerance_for(&full, expected, scale);
                last_step = step;
                cur.v0 + step
            }
        };
        sh.iterations += 1;
        let it = loop {
            let measured = measure(sh, v).and_then(|it| {
                if it.miss_km < 0.3 * expected && sh.iteration_propagation != full {
                    remeasure(sh, &it, scale)
                } else {
                    Ok(it)
                }
            });
            match measured {
                Ok(it) => break it,
                // Heading for an arc through the body: the next start, not a smaller step.
                Err(Stop::Impact { .. }) => {
                    let best = best_or(sh, (cur.v0, StartPoint::Latest));
                    let why = Handover::HeadedThroughBody;
                    return fall_back(sh, best, cap, why, &restarts);
                }
                // A failed trial (e.g. an arc through the centre): back off towards cur.
                Err(stop) if stalls >= MAX_STALLS => return stop,
                Err(_) => {
                    stalls += 1;
                    last_step *= 0.5;
                    v = cur.v0 + last_step;
                }
            }
        };
        sh.record(it.miss_km);
        prev = Some(std::mem::replace(&mut cur, it));
    }
}

/// The best iterate's velocity, or `otherwise` when there is none.
fn best_or(sh: &Shooter, otherwise: (Vector3<f64>, StartPoint)) -> (Vector3<f64>, StartPoint) {
    sh.best().map_or(otherwise, |b| (b.v0, StartPoint::Best))
}

/// Propagates `v` at the iteration's settings; at the leg's own (the expected miss is below
/// what a loose propagation can measure) that propagation is the accurate verification.
fn measure(sh: &mut Shooter, v: Vector3<f64>) -> Result<Iterate, Stop> {
    if sh.iteration_propagation == sh.opts.propagation {
        sh.evaluate_verified(v)
    } else {
        sh.evaluate(v)
    }
}

/// Propagates `it`'s velocity again at the tolerance its (smaller than expected) miss calls
/// for: a miss well below the one the tolerance was chosen for may be mostly propagation error.
fn remeasure(sh: &mut Shooter, it: &Iterate, scale: f64) -> Result<Iterate, Stop> {
    sh.iteration_propagation = tolerance_for(&sh.opts.propagation, it.miss_km, scale);
    measure(sh, it.v0)
}

/// Where [`fall_back`] restarts when Newton from the best iterate fails.
struct Restarts {
    kepler_v0: Vector3<f64>,
    /// The Keplerian solution's J2 miss, km: the expected miss of a start whose own is not
    /// known.
    kepler_miss_km: f64,
    /// The network's guess, when the leg's body has a model.
    network: Option<Vector3<f64>>,
    /// Iterations of one Newton run.
    run_cap: usize,
    /// The Newton runs' Jacobian.
    jacobian: Jacobian,
}

/// Newton at the leg's tolerance from `from`, with the exact (velocity-partials) Jacobian on
/// ordinary legs and forward differences on degenerate ones.
/// If that fails too, it restarts from the network's guess (when there is a model), then
/// from the Keplerian solution (`sn`'s start, with the exact Jacobian).
fn fall_back(
    sh: &mut Shooter,
    (from, point): (Vector3<f64>, StartPoint),
    cap: usize,
    why: Handover,
    restarts: &Restarts,
) -> Stop {
    sh.end(Outcome::HandedOver(why));
    sh.iteration_propagation = sh.opts.propagation;
    // On ordinary legs the exact Jacobian costs ~1.8 propagations per iteration against
    // forward differences' 4 (measured on the default bench: fast's mean time 0.27-0.37 of
    // sn's instead of 0.28-0.40).
    let jacobian = restarts.jacobian;
    let newton = |from| Stage::Newton {
        from,
        jacobian: match jacobian {
            Jacobian::ForwardDifference { .. } => JacobianKind::ForwardDifference,
            Jacobian::VelocityPartials => JacobianKind::VelocityPartials,
        },
    };
    // Each Newton run gets a bounded share of the cap: one that has not converged in
    // NEWTON_RUN_CAP iterations is wandering, and the next start (or hl) does better.
    let run_cap = |sh: &Shooter| (sh.iterations + restarts.run_cap).min(cap);
    // With the exact Jacobian, iterates far from the solution are propagated loosely (the
    // forward differences' columns need the leg's tolerance).
    let settings = inexact::settings(sh.leg, &sh.opts.propagation);
    let run = |sh: &mut Shooter, v: Vector3<f64>, expected_km: f64| {
        let cap = run_cap(sh);
        let inexact = (jacobian == Jacobian::VelocityPartials)
            .then_some((&settings as &dyn Fn(f64) -> PropagationOptions, expected_km));
        let stop = sh.newton_with(v, jacobian, cap, inexact);
        sh.iteration_propagation = sh.opts.propagation;
        stop
    };
    let from_miss = sh.best().map_or(restarts.kepler_miss_km, |b| b.miss_km);
    sh.begin(newton(point));
    let mut stop = run(sh, from, from_miss);
    let starts = [
        (restarts.network, StartPoint::Network),
        (Some(restarts.kepler_v0), StartPoint::Keplerian),
    ];
    for (start, point) in starts {
        let Some(start) = start else { continue };
        // A run that headed through the body ends the restarts (hl still runs): on the six-body
        // bench the restarts after one rescued no solve (docs/design/fast.md#inexact-fallbacks).
        if stop == Stop::Converged || start == from || sh.iterations >= cap || stop.is_impact() {
            break;
        }
        sh.end_with(&stop);
        sh.begin(newton(point));
        stop = run(sh, start, restarts.kepler_miss_km);
    }
    stop
}
