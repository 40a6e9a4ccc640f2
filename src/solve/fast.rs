//! `fast`: j2lambert's default — the network's guess (the same IGG as `dnn`), corrected by a
//! virtual-target iteration whose early iterates are propagated at looser tolerances.
//!
//! Stages (costs in plain-propagation equivalents, PE: the time of one J2 propagation of the
//! leg at the leg's tolerance; measured with `examples/solver_stats.rs`, see the README):
//! 1. The Keplerian solution is propagated once at [`GUESS_REL_TOL`] (~0.3 PE) to give the
//!    network its input, the miss drf; the network needs drf to ~1 %, not to a metre.
//! 2. Virtual target ([`virtual_target`]), as in `hl` but with the full step: the aim point
//!    starts at the two-body arrival of the guess (so its Keplerian solution is the guess), each
//!    iterate costs one Keplerian solve and one propagation, and the aim moves against the
//!    deviation through an aim Jacobian that starts as the identity and is refined by Broyden's
//!    update. It contracts the miss ~100–300x per iteration on the paper's Jupiter legs, so
//!    from the network's ~10–1000 km two or three iterations reach a metre.
//! 3. Inexact propagation: an iterate whose miss will be hundreds of km does not need a 1e-12
//!    propagation. Each one's relative tolerance is chosen so that its expected error (about
//!    [`ERROR_GAIN`] x rel_tol x |rf| x (N + 1) / 11) is a tenth of the miss expected there (DOP853's cost falls
//!    as tol^(-1/8): 1e-8 costs ~0.3 PE); a miss far below the expectation is re-measured
//!    tighter, and only the last iterate is propagated at the leg's tolerance — that
//!    propagation is also the verification.
//! 4. Safeguards: when the virtual target stops contracting by [`VT_MAX_RATIO`] or its aim
//!    point has no Keplerian solution, a Broyden iteration on v0 takes over from the best
//!    iterate, its Jacobian propagated once as velocity partials ([`broyden`]); after
//!    [`MAX_STALLS`] poor steps, a singular Jacobian or [`BROYDEN_CAP`] iterations, the solve
//!    falls back to forward-difference Newton at the leg's tolerance (the `dnn` correction).
//!    If even that fails, `hl`'s damped homotopy runs from the Keplerian solution. Each
//!    hand-over is said in the message.
//!
//! Without a model for the leg's body it starts from the Keplerian guess and says so.

use super::guess::{network_start, with_note};
use super::shooting::{FD_STEP_KM_S, Iterate, Jacobian, Shooter, Stop};
use super::{Leg, Method, Solution, SolveError, SolveOptions};
use crate::Vector3;
use crate::dynamics::PropagationOptions;
use crate::learn::igg::GuessModel;

/// Iteration cap when none is given (Broyden and fallback iterations together).
pub const MAX_ITERATIONS: usize = 2000;
/// Virtual-target iterations before handing over to Broyden.
pub const VT_CAP: usize = 30;
/// A virtual-target iteration that shrinks the miss by less than this hands over to Broyden.
pub const VT_MAX_RATIO: f64 = 0.5;
/// Broyden iterations before falling back to finite-difference Newton.
pub const BROYDEN_CAP: usize = 40;
/// Steps that reduce the miss by less than half before falling back.
pub const MAX_STALLS: usize = 4;
/// Relative tolerance of the propagation of the Keplerian guess that feeds the network.
pub const GUESS_REL_TOL: f64 = 1e-8;
/// The network guess's miss is expected to be this fraction of the Keplerian one (measured
/// medians: 0.03–0.12 of it at N = 0–9; `j2lambert validate`).
pub const FIRST_EXPECTED_FRACTION: f64 = 0.05;
/// Loosest relative tolerance used for an iterate.
pub const LOOSEST_REL_TOL: f64 = 1e-7;
/// Position error of a propagation over its rel_tol and |rf| (measured: 1.3e-3 km at 1e-12 on
/// a 10-revolution Jupiter orbit with a = 7.1e5 km, i.e. ~1.8e3; 1e3 is the typical value).
pub const ERROR_GAIN: f64 = 1e4;

/// Solves a validated leg; prefer [`super::solve_with_model`], which validates first.
pub fn solve(
    leg: &Leg,
    opts: &SolveOptions,
    model: Option<&GuessModel>,
) -> Result<Solution, SolveError> {
    let mut sh = Shooter::new(leg, opts);
    let kep = sh.keplerian()?;
    let guess_prop = loosened(&opts.propagation, GUESS_REL_TOL);
    let start = match network_start(&mut sh, kep.v0, model, guess_prop) {
        Ok(s) => s,
        Err(stop) => return Ok(sh.finish(Method::Fast, kep.v0, kep.v0, stop)),
    };
    let kepler_miss = sh.best().map_or(f64::INFINITY, |b| b.miss_km);
    let first_expected = if start.v0 != kep.v0 {
        FIRST_EXPECTED_FRACTION * kepler_miss
    } else {
        kepler_miss
    };
    let cap = opts.cap(Method::Fast);
    let (stop, fallback) = match virtual_target(&mut sh, start.v0, first_expected, cap) {
        Ok(stop) => (stop, None),
        Err(why) => {
            let (from, expected) = sh
                .best()
                .map_or((start.v0, first_expected), |b| (b.v0, b.miss_km));
            let (stop, note) = broyden(&mut sh, from, expected, cap, kep.v0);
            let note = with_note(Some(format!("{why}: continued with Broyden")), note);
            (stop, note)
        }
    };
    let mut sol = sh.finish(Method::Fast, kep.v0, start.v0, stop);
    sol.message = with_note(sol.message, start.note);
    sol.message = with_note(sol.message, fallback);
    if !sol.converged {
        return Ok(fall_back_to_hl(leg, opts, sol));
    }
    Ok(sol)
}

/// Last resort when every full-step correction failed (measured: 3 of 800 random Jupiter legs
/// at N = 5–10, all with Keplerian misses of 4e4–2e6 km, where `sn` fails too): the damped
/// homotopy of `hl`, whose small first steps survive such starts. The result keeps fast's
/// counts and time added to hl's, and says so; if hl fails as well, fast's own best is kept.
fn fall_back_to_hl(leg: &Leg, opts: &SolveOptions, failed: Solution) -> Solution {
    let Ok(h) = super::hl::solve(leg, opts) else {
        return failed;
    };
    if !h.converged {
        return failed;
    }
    let mut residual_history = failed.residual_history;
    residual_history.extend(&h.residual_history);
    Solution {
        method: Method::Fast,
        iterations: failed.iterations + h.iterations,
        propagations: failed.propagations + h.propagations,
        stm_propagations: failed.stm_propagations + h.stm_propagations,
        kepler_solves: failed.kepler_solves + h.kepler_solves,
        seconds: failed.seconds + h.seconds,
        residual_history,
        guess_v0: failed.guess_v0,
        message: with_note(
            h.message.clone(),
            Some(format!(
                "fast's corrections stopped at {} km: fell back to hl from the Keplerian solution",
                failed.miss_km
            )),
        ),
        ..h
    }
}

/// The leg's propagation options with the relative (and, in proportion, absolute) tolerance
/// raised to `rel_tol` when that is looser.
fn loosened(full: &PropagationOptions, rel_tol: f64) -> PropagationOptions {
    let rel = rel_tol.max(full.rel_tol);
    PropagationOptions {
        rel_tol: rel,
        abs_tol: full.abs_tol * rel / full.rel_tol,
        ..*full
    }
}

/// The length that [`ERROR_GAIN`] x rel_tol multiplies to give a propagation's position error:
/// |rf| scaled by the arc's length in revolutions (the error grows about linearly with it;
/// [`ERROR_GAIN`] is for up to 11 revolutions, the longest N = 10 leg).
fn error_scale_km(leg: &Leg) -> f64 {
    leg.rf.norm() * (leg.revs as f64 + 1.0) / 11.0
}

/// Relative tolerance whose expected error is a tenth of `expected_miss_km`.
fn tolerance_for(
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

/// The virtual-target iteration (as in `hl`, with the full step, λ = 1) seeded by the network:
/// the aim point starts at the two-body arrival of `v_start` (so its Keplerian solution is the
/// guess itself), each iterate is propagated at the tolerance its expected miss needs, and the
/// aim moves against the deviation. Ok(Converged) when verified at the leg's tolerance; Err(why)
/// to hand over to [`broyden`] when the miss stops contracting or the aim becomes infeasible.
fn virtual_target(
    sh: &mut Shooter,
    v_start: Vector3<f64>,
    first_expected_km: f64,
    cap: usize,
) -> Result<Stop, String> {
    let leg = sh.leg;
    let full = sh.opts.propagation;
    let tol_km = sh.opts.tol_km;
    let scale = error_scale_km(leg);
    let (mut aim, _) =
        crate::kepler::propagate_kepler(leg.body.mu_km3_s2, &leg.r0, &v_start, leg.tof_s)
            .map_err(|e| format!("no two-body arrival for the guess ({e})"))?;
    let mut v = v_start;
    let mut expected = first_expected_km;
    let mut last_miss = f64::INFINITY;
    // d r_end / d aim starts as the identity (the plain virtual-target step) and learns the J2
    // part by Broyden's update from each (aim, deviation) pair.
    let mut jac = crate::Matrix3::identity();
    let mut last: Option<(Vector3<f64>, Vector3<f64>)> = None;
    for _ in 0..VT_CAP {
        sh.iteration_propagation = tolerance_for(&full, expected, scale);
        let at_full = sh.iteration_propagation == full;
        let mut it = sh
            .evaluate(v)
            .map_err(|s| s.describe(f64::INFINITY, tol_km))?;
        if it.miss_km < 0.3 * expected && !at_full {
            it = remeasure(sh, &it, scale).map_err(|s| s.describe(f64::INFINITY, tol_km))?;
        }
        sh.record(it.miss_km);
        let at_full = sh.iteration_propagation == full;
        if it.miss_km < tol_km {
            if at_full {
                return Ok(Stop::Converged);
            }
            expected = 0.0;
            continue;
        }
        if sh.iterations >= cap {
            return Ok(Stop::CapReached { cap });
        }
        let ratio = it.miss_km / last_miss;
        if ratio > VT_MAX_RATIO {
            return Err(format!(
                "the virtual-target iteration contracted only by {ratio:.2}"
            ));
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
            .map_err(|e| format!("the moved aim point has no Keplerian solution ({e})"))?
            .v0;
        let ratio = if last_miss.is_finite() {
            ratio.max(1e-3)
        } else {
            0.05
        };
        expected = (ratio * it.miss_km).max(0.1 * tol_km);
        last_miss = it.miss_km;
        sh.iterations += 1;
    }
    Err(format!("{VT_CAP} virtual-target iterations"))
}

/// Broyden iteration from `v_start`; returns why it stopped and, if it fell back to
/// finite-difference Newton, a note saying so.
fn broyden(
    sh: &mut Shooter,
    v_start: Vector3<f64>,
    first_expected_km: f64,
    cap: usize,
    kepler_v0: Vector3<f64>,
) -> (Stop, Option<String>) {
    let full = sh.opts.propagation;
    let tol_km = sh.opts.tol_km;
    let scale = error_scale_km(sh.leg);
    // The first iterate carries the velocity partials: an exact J2 Jacobian for ~2 PE at full
    // tolerance, much less at the loose tolerance a first iterate needs.
    sh.iteration_propagation = tolerance_for(&full, first_expected_km, scale);
    let (mut first, mut jac) = match sh.evaluate_with_partials(v_start) {
        Ok(x) => x,
        Err(_) => return fall_back(sh, v_start, cap, "the first propagation failed", kepler_v0),
    };
    if first.miss_km < 0.3 * first_expected_km {
        match remeasure(sh, &first, scale) {
            Ok(it) => first = it,
            Err(_) => {
                return fall_back(sh, v_start, cap, "the first propagation failed", kepler_v0);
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
        let at_full = sh.iteration_propagation == full;
        if cur.miss_km < tol_km && at_full {
            return (Stop::Converged, None);
        }
        if sh.iterations >= cap {
            return (Stop::CapReached { cap }, None);
        }
        if sh.iterations >= BROYDEN_CAP.min(cap) {
            return fall_back(sh, cur.v0, cap, "Broyden iteration cap", kepler_v0);
        }
        let mut v = if cur.miss_km < tol_km {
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
                        let best = sh.best().map_or(cur.v0, |b| b.v0);
                        return fall_back(sh, best, cap, "slow Broyden progress", kepler_v0);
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
                    return fall_back(sh, cur.v0, cap, "singular Broyden Jacobian", kepler_v0);
                };
                if !step.iter().all(|c| c.is_finite()) {
                    return fall_back(sh, cur.v0, cap, "non-finite Broyden step", kepler_v0);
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
            let measured = sh.evaluate(v).and_then(|it| {
                if it.miss_km < 0.3 * expected && sh.iteration_propagation != full {
                    remeasure(sh, &it, scale)
                } else {
                    Ok(it)
                }
            });
            match measured {
                Ok(it) => break it,
                // A failed trial (e.g. an arc through the centre): back off towards cur.
                Err(stop) if stalls >= MAX_STALLS => return (stop, None),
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

/// Propagates `it`'s velocity again at the tolerance its (smaller than expected) miss calls
/// for: a miss well below the one the tolerance was chosen for may be mostly propagation error.
fn remeasure(sh: &mut Shooter, it: &Iterate, scale: f64) -> Result<Iterate, Stop> {
    sh.iteration_propagation = tolerance_for(&sh.opts.propagation, it.miss_km, scale);
    sh.evaluate(it.v0)
}

/// Forward-difference Newton at the leg's tolerance from `from` (the `dnn` correction).
/// If that fails too, it restarts once from the Keplerian solution (which is then `sn`), so
/// `fast` converges wherever `sn` does.
fn fall_back(
    sh: &mut Shooter,
    from: Vector3<f64>,
    cap: usize,
    why: &str,
    kepler_v0: Vector3<f64>,
) -> (Stop, Option<String>) {
    sh.iteration_propagation = sh.opts.propagation;
    let after = sh.iterations;
    let fd = Jacobian::ForwardDifference {
        dv_km_s: FD_STEP_KM_S,
    };
    let mut stop = sh.newton(from, fd, cap);
    let mut note =
        format!("{why}: fell back to finite-difference Newton after {after} Broyden iterations");
    if stop != Stop::Converged && from != kepler_v0 && sh.iterations < cap {
        stop = sh.newton(kepler_v0, fd, cap);
        note += " and restarted it from the Keplerian solution";
    }
    (stop, Some(note))
}
