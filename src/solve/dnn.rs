//! `dnn`: the method of Yang, Li, Feng & Vasile, JGCD 2022, Sec. IV — the intelligent guess
//! generator (the body's network applied to the leg's Keplerian solution and its J2 miss,
//! [`super::guess`]) followed by the same forward-difference Newton shooting as `sn`
//! (δv = 1e-6 km/s, no step control, cap 2000).
//!
//! Cost: 2 + 4 i propagations for i iterations (the paper's 4 i + 2), one Keplerian solve and
//! one network evaluation. Without a model for the leg's body it starts from the Keplerian
//! guess, which makes it `sn`, and says so in the message.

use super::guess::network_start;
use super::shooting::{FD_STEP_KM_S, Jacobian, Shooter};
use super::{JacobianKind, Leg, Method, Solution, SolveError, SolveOptions, Stage, StartPoint};
use crate::learn::igg::GuessModel;

/// Iteration cap when none is given (Yang et al. 2022, Table 5).
pub const MAX_ITERATIONS: usize = 2000;

/// Solves a validated leg; prefer [`super::solve_with_model`], which validates first.
pub fn solve(
    leg: &Leg,
    opts: &SolveOptions,
    model: Option<&GuessModel>,
) -> Result<Solution, SolveError> {
    let mut sh = Shooter::new(leg, opts);
    let kep = sh.keplerian()?;
    if let Some(stop) = sh.impact.clone() {
        return Ok(sh.finish(Method::Dnn, kep.v0, kep.v0, stop));
    }
    let newton_from = |from| Stage::Newton {
        from,
        jacobian: JacobianKind::ForwardDifference,
    };
    sh.begin(newton_from(StartPoint::Network));
    let start = match network_start(&mut sh, kep.v0, model, opts.propagation) {
        Ok(s) => s,
        Err(stop) => return Ok(sh.finish(Method::Dnn, kep.v0, kep.v0, stop)),
    };
    if start.v0 == kep.v0 {
        sh.restage(newton_from(StartPoint::Keplerian));
    }
    sh.notes.extend(start.note);
    let stop = sh.newton(
        start.v0,
        Jacobian::ForwardDifference {
            dv_km_s: FD_STEP_KM_S,
        },
        opts.cap(Method::Dnn),
    );
    Ok(sh.finish(Method::Dnn, kep.v0, start.v0, stop))
}
