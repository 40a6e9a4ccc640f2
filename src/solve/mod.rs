//! J2-perturbed Lambert solvers: given r0, rf, tof, a revolution count N and a branch, find v0
//! so that [r0, v0] propagated under two-body + J2 gravity for tof arrives at rf.
//!
//! One method per file, all returning the same
//! [`Solution`](crate::solve::Solution) and sharing the pieces of
//! [`shooting`](crate::solve::shooting):
//! - [`leg`](crate::solve::leg): the problem ([`Leg`](crate::solve::Leg)) and its checks
//!   ([`Leg::validate`](crate::solve::Leg::validate), [`LegError`](crate::solve::LegError)).
//! - [`shooting`](crate::solve::shooting): counted propagations and Lambert solves, the
//!   best-iterate record, the forward-difference and variational Jacobians, the plain Newton
//!   loop and the verification that ends every solve.
//! - [`sn`](crate::solve::sn): Newton shooting from the Keplerian solution,
//!   forward-difference Jacobian (Yang et al. 2022, Sec. II.B) — the baseline `sn`.
//! - [`hl`](crate::solve::hl): homotopic perturbed Lambert in virtual-target form (after
//!   Yang, Luo, Zhang & Tang, JGCD 2015) — the baseline `hl`.
//! - [`dnn`](crate::solve::dnn): the paper's method, the network's guess
//!   ([`guess`](crate::solve::guess)) then the Newton of `sn`.
//! - [`fast`](crate::solve::fast): the default, a virtual-target iteration from the Keplerian
//!   solution's own miss with inexact propagations and layered fallbacks: a search of the
//!   transfer plane near 180 degrees ([`plane_search`](crate::solve::plane_search)), Broyden,
//!   Newton, `hl`, and [`continuation`](crate::solve::continuation) in J2; on full-turn legs
//!   (rf on r0's ray: resonant returns, 360-degree legs) first the scan of
//!   [`full_turn`](crate::solve::full_turn) over the family of
//!   [`resonant`](crate::solve::resonant).
//!
//! Adding a method: a `Method` variant, a
//! file with `pub fn solve(leg, opts) -> Result<Solution, SolveError>` that drives a
//! [`Shooter`](crate::solve::shooting::Shooter) — [`Shooter::newton`](crate::solve::shooting::Shooter::newton)
//! from its own starting velocity, then [`Shooter::finish`](crate::solve::shooting::Shooter::finish)
//! with that velocity as `guess_v0` — and an arm in [`solve`](crate::solve::solve()).
//!
//! Contract of every method (see [`solve`](crate::solve::solve())):
//! - `Err` only for a leg that fails [`Leg::validate`](crate::solve::Leg::validate) or a
//!   Keplerian start that cannot be solved; not converging is `Ok` with `converged = false`
//!   and a [`Solution::message`](crate::solve::Solution::message).
//! - `converged` is true only when the verification propagation of the returned `v0`, at the
//!   leg's propagation options
//!   ([`SolveOptions::propagation`](crate::solve::SolveOptions::propagation)), misses rf by
//!   less than [`SolveOptions::tol_km`](crate::solve::SolveOptions::tol_km). The returned
//!   `v0` is the best iterate (smallest miss), not the last one. A propagation error or a
//!   non-finite state inside the iteration ends it (hl instead rejects such a trial).
//! - Counters: `propagations` counts every plain J2 propagation (finite-difference ones and the
//!   verification included), `stm_propagations` those with the STM or velocity partials,
//!   `kepler_solves` every Keplerian Lambert call.

pub mod continuation;
pub mod dnn;
pub mod fast;
pub mod full_turn;
pub mod guess;
pub mod hl;
pub mod inexact;
pub mod leg;
pub mod plane_search;
pub mod report;
pub mod resonant;
pub mod shooting;
pub mod sn;
pub mod stage;
pub mod verify;

pub use leg::{Leg, LegError, MAX_REVS, branches_for};
pub use report::SolutionReport;
pub use stage::{Handover, JacobianKind, Note, Outcome, Stage, StageReport, StageRun, StartPoint};
pub use verify::{Family, Verified};

use crate::Vector3;
use crate::dynamics::PropagationOptions;
use crate::kepler::{Branch, LambertError};
use crate::learn::igg::GuessModel;
use std::fmt;
use std::str::FromStr;

/// A solution method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// The default: virtual target from the Keplerian miss with inexact propagations and
    /// fallbacks ([`fast`]).
    Fast,
    /// The paper's method: network guess, forward-difference Newton ([`dnn`]).
    Dnn,
    /// Newton shooting from the Keplerian solution, forward-difference Jacobian ([`sn`]).
    Sn,
    /// Homotopic perturbed Lambert, virtual-target form ([`hl`]).
    Hl,
}

impl Method {
    /// Every method, in display order.
    pub const ALL: &'static [Method] = &[Method::Fast, Method::Dnn, Method::Sn, Method::Hl];

    /// Whether the method starts from a network guess (and so wants a model).
    pub fn uses_network(self) -> bool {
        matches!(self, Method::Fast | Method::Dnn)
    }

    /// The method's iteration cap when [`SolveOptions::max_iterations`] is `None`
    /// (Yang et al. 2022, Table 5).
    pub fn default_max_iterations(self) -> usize {
        match self {
            Method::Fast => fast::MAX_ITERATIONS,
            Method::Dnn => dnn::MAX_ITERATIONS,
            Method::Sn => sn::MAX_ITERATIONS,
            Method::Hl => hl::MAX_ITERATIONS,
        }
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Method::Fast => "fast",
            Method::Dnn => "dnn",
            Method::Sn => "sn",
            Method::Hl => "hl",
        })
    }
}

/// A method name that names no method; the message lists the known ones.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error(
    "unknown method '{given}'; known methods: {}",
    Method::ALL.iter().map(|m| m.to_string()).collect::<Vec<_>>().join(", ")
)]
pub struct UnknownMethod {
    /// The name as given.
    pub given: String,
}

impl FromStr for Method {
    type Err = UnknownMethod;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let key = s.trim().to_ascii_lowercase();
        Method::ALL
            .iter()
            .copied()
            .find(|m| m.to_string() == key)
            .ok_or_else(|| UnknownMethod {
                given: s.to_string(),
            })
    }
}

/// Tolerance, iteration cap and propagation settings of a solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolveOptions {
    /// Converged when the verification propagation misses rf by less than this, km
    /// (default 0.001 km, Yang et al. 2022, Table 5).
    pub tol_km: f64,
    /// Iteration cap; `None` takes the method's (sn 2000, hl 10000).
    pub max_iterations: Option<usize>,
    /// Integration settings of the iterations' propagations (the verification chooses its
    /// own, [`verify::verification_options`]).
    pub propagation: PropagationOptions,
    /// Count an arc that passes below the leg's minimum radius as converged (`--allow-impact`).
    pub allow_impact: bool,
}

impl Default for SolveOptions {
    fn default() -> Self {
        SolveOptions {
            tol_km: 1e-3,
            max_iterations: None,
            propagation: PropagationOptions::default(),
            allow_impact: false,
        }
    }
}

impl SolveOptions {
    /// The iteration cap that applies to `method`.
    pub fn cap(&self, method: Method) -> usize {
        self.max_iterations
            .unwrap_or_else(|| method.default_max_iterations())
    }
}

/// What a solve's verified arc is, as a solution of its leg.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Arrives within the tolerance (miss plus integration error) in the requested family,
    /// above the leg's minimum radius.
    Converged,
    /// The verified miss plus its integration error is not below the tolerance.
    NotConverged,
    /// Arrives, but the arc passes below the leg's minimum radius.
    Impact,
    /// Arrives, but with another revolution count, branch or direction than the leg's.
    WrongFamily,
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Status::Converged => "converged",
            Status::NotConverged => "not converged",
            Status::Impact => "impact",
            Status::WrongFamily => "wrong family",
        })
    }
}

/// `x` with 4 significant figures (scientific notation outside 1e-3..1e7), for messages.
pub fn sig4(x: f64) -> String {
    if !x.is_finite() || x == 0.0 {
        return format!("{x}");
    }
    let mag = x.abs().log10().floor();
    if !(-3.0..7.0).contains(&mag) {
        return format!("{x:.3e}");
    }
    let decimals = (3.0 - mag).max(0.0) as usize;
    format!("{x:.decimals$}")
}

/// The outcome of one solve, converged or not.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// The method that produced it.
    pub method: Method,
    /// The leg's branch.
    pub branch: Branch,
    /// What the verified arc is ([`Status`]).
    pub status: Status,
    /// `status == Status::Converged`: the accurate verification arrives within the tolerance
    /// counting its integration error, in the leg's family, above its minimum radius.
    pub converged: bool,
    /// Best iterate: departure velocity, km/s.
    pub v0: Vector3<f64>,
    /// Arrival velocity of `v0`'s verification propagation, km/s.
    pub vf: Vector3<f64>,
    /// |r(tof) - rf| of `v0`'s verification propagation, km (infinite if it failed).
    pub miss_km: f64,
    /// Bound on the verification propagation's own position error at tof, km (NaN when it
    /// failed).
    pub integration_error_km: f64,
    /// The family (revolutions, branch, direction) the verified arc belongs to.
    pub reached: Option<Family>,
    /// Iterations made (corrections tried; 0 when the starting velocity already meets the
    /// tolerance).
    pub iterations: usize,
    /// Plain J2 propagations, finite-difference and verification ones included.
    pub propagations: usize,
    /// Accurate verification propagations among them (one, or more when an iterate that met
    /// the tolerance in the iteration's propagation did not verified).
    pub verifications: usize,
    /// Propagations with the STM or the velocity partials.
    pub stm_propagations: usize,
    /// Keplerian Lambert solves.
    pub kepler_solves: usize,
    /// Wall-clock time of the solve, s.
    pub seconds: f64,
    /// Smallest radius along `v0`'s verification arc, km (for an impact found from the
    /// Keplerian solution alone, that solution's periapsis; NaN when nothing was propagated).
    pub min_radius_km: f64,
    /// Whether that arc passes below the leg's minimum radius ([`Leg::min_radius`]).
    pub impact: bool,
    /// Terminal miss of the current iterate after each iteration, km, starting with the
    /// starting velocity's (so `iterations + 1` entries when every step was propagated).
    pub residual_history: Vec<f64>,
    /// The Keplerian Lambert solution of the leg (same N, branch and direction), km/s.
    pub kepler_v0: Vector3<f64>,
    /// The velocity the iteration started from, km/s (the Keplerian one for sn and hl).
    pub guess_v0: Vector3<f64>,
    /// Why it did not converge (iteration cap with the residual, divergence, non-finite state,
    /// propagation failure, homotopy stalled by infeasible Keplerian problems, ...); for a
    /// converged solution, `None` unless the arc passes below the surface (a warning).
    pub message: Option<String>,
    /// The stages the solve went through, in order, with their costs and outcomes (the
    /// message's hand-over chain is rendered from them).
    pub stages: Vec<StageRun>,
    /// Warnings about the start (why the network did not seed it).
    pub notes: Vec<Note>,
}

impl Solution {
    /// The status in a table's few letters: `yes`, `NO`, `imp` (arrives through the body),
    /// `fam` (arrives in another family), `imp!` (through the body, counted as converged
    /// with `allow_impact`).
    pub fn status_word(&self) -> &'static str {
        match self.status {
            Status::Converged if self.impact => "imp!",
            Status::Converged => "yes",
            Status::NotConverged => "NO",
            Status::Impact => "imp",
            Status::WrongFamily => "fam",
        }
    }
}

/// Why a solve could not start.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SolveError {
    /// The leg failed [`Leg::validate`].
    #[error("invalid leg: {0}")]
    Leg(LegError),
    /// The Keplerian Lambert problem of the leg has no solution the solver could find.
    #[error("the Keplerian start failed: {0}")]
    Kepler(LambertError),
}

// Written out rather than `#[from]`, which would also make the inner error the `source` and
// print its message twice in an error chain.
impl From<LegError> for SolveError {
    fn from(e: LegError) -> Self {
        SolveError::Leg(e)
    }
}

impl From<LambertError> for SolveError {
    fn from(e: LambertError) -> Self {
        SolveError::Kepler(e)
    }
}

/// Solves `leg` with `method` (see the module documentation for the contract), without a
/// network: `dnn` then starts from the Keplerian guess and says so, and `fast` loses only its
/// network restart.
pub fn solve(leg: &Leg, method: Method, opts: &SolveOptions) -> Result<Solution, SolveError> {
    solve_with_model(leg, method, opts, None)
}

/// Solves `leg` with `method`; `dnn` starts from `model`'s guess and `fast` uses it as a Newton
/// restart (the model of the leg's body, e.g. from
/// [`crate::learn::library::ModelLibrary::get`]).
pub fn solve_with_model(
    leg: &Leg,
    method: Method,
    opts: &SolveOptions,
    model: Option<&GuessModel>,
) -> Result<Solution, SolveError> {
    leg.validate()?;
    match method {
        Method::Fast => fast::solve(leg, opts, model),
        Method::Dnn => dnn::solve(leg, opts, model),
        Method::Sn => sn::solve(leg, opts),
        Method::Hl => hl::solve(leg, opts),
    }
}
