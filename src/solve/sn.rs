//! `sn`: standard Newton shooting from the Keplerian Lambert solution — the baseline of
//! Yang, Li, Feng & Vasile, "Fast solver for J2-perturbed Lambert problem using deep neural
//! network", JGCD 2022, Sec. II.B (their ref. \[23\]).
//!
//! Algorithm: v_0 is the Keplerian Lambert solution of the leg's N, branch and direction
//! ([`crate::kepler::solve_lambert_branch`]); at each iterate the J2 propagation gives the
//! terminal position r_i, the Jacobian `H_i = d r_f / d v_0` comes from forward differences
//! with `δv = 1e-6` km/s in each component (3 extra propagations, Eq. (4)), and
//! `v_{i+1} = v_i + H_i^{-1} (r_f - r_i)` (Eq. (3)), the 3x3 system solved by LU with partial
//! pivoting (nalgebra).
//!
//! Choices (it is the baseline, so it stays plain):
//! - No step control, damping or line search. Cap 2000 iterations (Table 5).
//! - It ends on convergence (miss below the tolerance), at the cap, on a singular Jacobian,
//!   a non-finite step or state, a propagation error, or divergence (miss beyond
//!   [`super::shooting::DIVERGED_FACTOR`] times the larger of the Keplerian miss and |rf|);
//!   see [`super::shooting::Shooter::newton`]. The best iterate is returned. The divergence
//!   stop is not step control: it ends escapes that would "converge" on other solutions, some
//!   through the planet (measured: `docs/design/shooting.md#diverged`).
//! - Cost: 1 + 4 i propagations for i iterations (the verification is the best iterate's own
//!   propagation), plus one Keplerian solve.

use super::shooting::{FD_STEP_KM_S, Jacobian, Shooter};
use super::{JacobianKind, Leg, Method, Solution, SolveError, SolveOptions, Stage, StartPoint};

/// Iteration cap when none is given (Yang et al. 2022, Table 5).
pub const MAX_ITERATIONS: usize = 2000;

/// Solves a validated leg by Newton shooting from its Keplerian solution; prefer
/// [`super::solve`], which validates first.
pub fn solve(leg: &Leg, opts: &SolveOptions) -> Result<Solution, SolveError> {
    let mut sh = Shooter::new(leg, opts);
    let kep = sh.keplerian()?;
    if let Some(stop) = sh.impact.clone() {
        return Ok(sh.finish(Method::Sn, kep.v0, kep.v0, stop));
    }
    sh.begin(Stage::Newton {
        from: StartPoint::Keplerian,
        jacobian: JacobianKind::ForwardDifference,
    });
    let stop = sh.newton(
        kep.v0,
        Jacobian::ForwardDifference {
            dv_km_s: FD_STEP_KM_S,
        },
        opts.cap(Method::Sn),
    );
    Ok(sh.finish(Method::Sn, kep.v0, kep.v0, stop))
}
