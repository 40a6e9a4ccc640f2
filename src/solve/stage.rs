//! The stages a solve went through, as data: each method records its stages and starts with
//! their costs and outcomes, and [`Solution::message`](super::Solution::message) is rendered
//! from them (tests, examples and the TUI read these, not the text).

use super::sig4;
use crate::dynamics::PropagationError;
use crate::kepler::{KeplerError, LambertError};
use std::fmt;

/// Why an iteration ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Stop {
    /// The miss went below the tolerance.
    Converged,
    /// The iteration cap was reached.
    CapReached { cap: usize },
    /// The miss grew beyond [`DIVERGED_FACTOR`](super::shooting::DIVERGED_FACTOR) times its scale.
    Diverged { miss_km: f64, limit_km: f64 },
    /// A state, a Jacobian or a step was not finite.
    NonFinite { what: String },
    /// The Jacobian could not be inverted.
    Singular,
    /// A propagation failed.
    Propagation(PropagationError),
    /// hl's homotopy stalled: no fraction of the deviation down to `fraction` reduced the miss
    /// (`failure`: why the last trials failed, when they did).
    HomotopyStalled {
        fraction: f64,
        failure: Option<TrialFailure>,
    },
    /// Damped Newton: no fraction of the Newton step down to `fraction` reduced the miss
    /// (`miss_km`, the last accepted iterate's), or every such trial's propagation failed.
    LineSearchFailed { miss_km: f64, fraction: f64 },
    /// J2 continuation: no stage from the solution at J2 x `lambda` converged with a λ step
    /// down to `step`.
    ContinuationStalled { lambda: f64, step: f64 },
    /// J2 continuation: an iterate of the stage at J2 x `lambda` passed `min_radius_km` from
    /// the centre, below the leg's minimum radius `limit_km` (the family it follows from the
    /// Keplerian solution goes through the body there).
    ContinuationImpact {
        lambda: f64,
        min_radius_km: f64,
        limit_km: f64,
    },
    /// An iterate close to arriving (its miss below its arc's dip under the leg's minimum
    /// radius) passes below that radius: the solution this iteration heads for is an impact.
    Impact {
        min_radius_km: f64,
        limit_km: f64,
        miss_km: f64,
    },
    /// The leg's Keplerian solution passes periapsis deep inside the minimum radius
    /// ([`KEPLER_IMPACT_DEPTH`](super::shooting::KEPLER_IMPACT_DEPTH)): the solvers end there.
    /// No J2 solution near such a start was found above the surface on random legs
    /// (docs/design/verification.md#depth); one far from it can be (docs/design/fast.md#partners).
    KeplerImpact { periapsis_km: f64, limit_km: f64 },
}

impl Stop {
    /// Whether the iteration ended on an impact ([`Stop::Impact`], [`Stop::KeplerImpact`]).
    pub fn is_impact(&self) -> bool {
        matches!(self, Stop::Impact { .. } | Stop::KeplerImpact { .. })
    }

    /// Why an intermediate stage ended, without a verdict on the whole solve (for hand-over
    /// notes such as "... : continued with Broyden").
    pub fn reason(&self) -> String {
        match self {
            Stop::Converged => "met the tolerance".into(),
            Stop::CapReached { cap } => format!("reached its iteration cap ({cap})"),
            Stop::Diverged { miss_km, .. } => format!("diverged (miss {} km)", sig4(*miss_km)),
            Stop::NonFinite { what } => format!("a non-finite {what}"),
            Stop::Singular => "a singular Jacobian".into(),
            Stop::Propagation(e) => format!("a failed propagation ({e})"),
            Stop::HomotopyStalled { fraction, failure } => stalled(*fraction, failure),
            Stop::LineSearchFailed { miss_km, fraction } => line_search(*miss_km, *fraction),
            Stop::ContinuationStalled { lambda, step } => continuation(*lambda, *step),
            Stop::ContinuationImpact {
                lambda,
                min_radius_km,
                limit_km,
            } => continuation_impact(*lambda, *min_radius_km, *limit_km),
            Stop::Impact { min_radius_km, .. } => {
                format!(
                    "an arc through the body (minimum radius {} km)",
                    sig4(*min_radius_km)
                )
            }
            Stop::KeplerImpact { periapsis_km, .. } => format!(
                "a Keplerian solution through the body (periapsis {} km)",
                sig4(*periapsis_km)
            ),
        }
    }

    /// Words for a [`Solution::message`]; `best_miss_km` is the best miss reached.
    pub fn describe(&self, best_miss_km: f64, tol_km: f64) -> String {
        let (best_miss_km, tol_km) = (sig4(best_miss_km), sig4(tol_km));
        match self {
            Stop::Converged => format!(
                "the iteration met the tolerance ({tol_km} km), best miss {best_miss_km} km"
            ),
            Stop::CapReached { cap } => format!(
                "not converged: reached the iteration cap ({cap}) with residual {best_miss_km} km \
                 (tolerance {tol_km} km)"
            ),
            Stop::Diverged { miss_km, limit_km } => format!(
                "diverged: the miss grew to {} km (limit {} km); best miss {best_miss_km} km",
                sig4(*miss_km),
                sig4(*limit_km)
            ),
            Stop::NonFinite { what } => {
                format!("not converged: non-finite {what}; best miss {best_miss_km} km")
            }
            Stop::Singular => {
                format!("not converged: singular Jacobian d rf / d v0; best miss {best_miss_km} km")
            }
            Stop::Propagation(e) => {
                format!("not converged: {e}; best miss {best_miss_km} km")
            }
            Stop::HomotopyStalled { fraction, failure } => format!(
                "not converged: {}; best miss {best_miss_km} km",
                stalled(*fraction, failure)
            ),
            Stop::LineSearchFailed { miss_km, fraction } => format!(
                "not converged: {}; best miss {best_miss_km} km",
                line_search(*miss_km, *fraction)
            ),
            Stop::ContinuationStalled { lambda, step } => format!(
                "not converged: {}; best miss {best_miss_km} km",
                continuation(*lambda, *step)
            ),
            Stop::ContinuationImpact {
                lambda,
                min_radius_km,
                limit_km,
            } => format!(
                "not converged: {}; best miss {best_miss_km} km",
                continuation_impact(*lambda, *min_radius_km, *limit_km)
            ),
            Stop::Impact {
                min_radius_km,
                limit_km,
                miss_km,
            } => format!(
                "impact: an iterate {} km from rf passes {} km from the centre, below the \
                 minimum radius {} km: the solution it heads for goes through the body",
                sig4(*miss_km),
                sig4(*min_radius_km),
                sig4(*limit_km)
            ),
            Stop::KeplerImpact {
                periapsis_km,
                limit_km,
            } => format!(
                "impact: the leg's Keplerian solution passes periapsis {} km from the centre, \
                 deep below the minimum radius {} km: the J2 arcs of this family near it go \
                 through the body (none was searched for farther from it)",
                sig4(*periapsis_km),
                sig4(*limit_km)
            ),
        }
    }
}

fn continuation(lambda: f64, step: f64) -> String {
    format!(
        "J2 continuation stalled at {} of J2 (no stage converged with a step down to {})",
        sig4(lambda),
        sig4(step)
    )
}

fn continuation_impact(lambda: f64, min_radius_km: f64, limit_km: f64) -> String {
    format!(
        "J2 continuation headed through the body at {} of J2 (an iterate passes {} km from \
         the centre, below the minimum radius {} km)",
        sig4(lambda),
        sig4(min_radius_km),
        sig4(limit_km)
    )
}

fn line_search(miss_km: f64, fraction: f64) -> String {
    format!(
        "no step down to {} of Newton's reduced the miss of {} km",
        sig4(fraction),
        sig4(miss_km)
    )
}

/// Why a homotopy trial failed.
#[derive(Clone, Debug, PartialEq)]
pub enum TrialFailure {
    /// Its propagation failed.
    Propagation(PropagationError),
    /// Moving the aim point made the Keplerian problem unsolvable.
    Kepler(LambertError),
}

impl std::fmt::Display for TrialFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TrialFailure::Propagation(e) => write!(f, "the trial's propagation failed: {e}"),
            TrialFailure::Kepler(e) => write!(
                f,
                "moving the aim point made the Keplerian problem unsolvable: {e}"
            ),
        }
    }
}

fn stalled(fraction: f64, failure: &Option<TrialFailure>) -> String {
    match failure {
        Some(e) => {
            format!(
                "homotopy stalled: every trial down to a fraction {} failed ({e})",
                sig4(fraction)
            )
        }
        None => format!(
            "homotopy stalled: no fraction of the deviation down to {} reduces the miss",
            sig4(fraction)
        ),
    }
}

/// Where an iteration started from.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StartPoint {
    /// The leg's Keplerian Lambert solution.
    Keplerian,
    /// The network's guess (the IGG correction of the Keplerian solution's miss).
    Network,
    /// The best iterate of the stages before.
    Best,
    /// The last iterate of the stage before.
    Latest,
    /// For rf on r0's ray: the orbit of period tof / (N + 1) tangential at r0.
    FullTurn,
    /// A transfer plane found by the plane search: its index among the planes found (1-based)
    /// and its angle from the reference plane, deg.
    Plane { index: usize, psi_deg: f64 },
}

impl fmt::Display for StartPoint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StartPoint::Keplerian => f.write_str("the Keplerian solution"),
            StartPoint::Network => f.write_str("the network's guess"),
            StartPoint::Best => f.write_str("the best iterate"),
            StartPoint::Latest => f.write_str("the latest iterate"),
            StartPoint::FullTurn => f.write_str("the full-turn orbit"),
            StartPoint::Plane { index, psi_deg } => write!(
                f,
                "searched plane {index} ({psi_deg:.1} deg from the reference plane)"
            ),
        }
    }
}

/// The Jacobian of a Newton stage.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum JacobianKind {
    /// Forward differences (three extra propagations per iteration).
    ForwardDifference,
    /// Velocity partials propagated with the state.
    VelocityPartials,
}

/// One kind of stage.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
#[serde(tag = "stage", rename_all = "snake_case")]
pub enum Stage {
    /// fast's full-step virtual target from the Keplerian solution (or the full-turn orbit).
    VirtualTarget { from: StartPoint },
    /// fast's search of the transfer plane near 180 degrees; `planes` found.
    PlaneSearch { planes: usize },
    /// fast's Broyden iteration on v0.
    Broyden { from: StartPoint },
    /// Newton shooting at the leg's tolerance.
    Newton {
        from: StartPoint,
        jacobian: JacobianKind,
    },
    /// hl's damped virtual-target homotopy from the Keplerian solution.
    Homotopy,
    /// Continuation in J2 from the Keplerian solution.
    Continuation,
}

impl fmt::Display for Stage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Stage::VirtualTarget {
                from: StartPoint::Keplerian,
            } => f.write_str("virtual target"),
            Stage::VirtualTarget { from } => write!(f, "virtual target from {from}"),
            Stage::PlaneSearch { planes } => write!(
                f,
                "transfer-plane search ({planes} planes with no out-of-plane miss)"
            ),
            Stage::Broyden { from } => write!(f, "Broyden from {from}"),
            Stage::Newton { from, .. } => write!(f, "Newton from {from}"),
            Stage::Homotopy => f.write_str("hl's homotopy from the Keplerian solution"),
            Stage::Continuation => f.write_str("J2 continuation from the Keplerian solution"),
        }
    }
}

/// Why a stage ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// Its iterate met the tolerance (verified).
    Converged,
    /// It did its part and passed its result on (the plane search's planes).
    Done,
    /// The iteration stopped ([`Stop`]: cap, divergence, singular Jacobian, failed
    /// propagation, impact, ...).
    Stopped(Stop),
    /// fast handed over to its next stage.
    HandedOver(Handover),
}

impl Outcome {
    pub fn converged(&self) -> bool {
        matches!(self, Outcome::Converged)
    }
}

impl fmt::Display for Outcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Outcome::Converged => f.write_str("converged"),
            Outcome::Done => f.write_str("done"),
            Outcome::Stopped(stop) => f.write_str(&stop.reason()),
            Outcome::HandedOver(h) => h.fmt(f),
        }
    }
}

/// Why fast left a stage for the next.
#[derive(Clone, Debug, PartialEq)]
pub enum Handover {
    /// rf lies on r0's ray (360 degrees), where the Keplerian solution is a radial line.
    FullTurn,
    /// r0 and rf are nearly (anti-)parallel, where the virtual target swings the plane.
    PlaneSwings,
    /// A virtual-target step left `ratio` of the miss before it, more than `limit`.
    Contracted { ratio: f64, limit: f64 },
    /// The virtual target ran its iteration cap.
    VirtualTargetCap { iterations: usize },
    /// The start had no two-body arrival (the aim point's first position).
    NoTwoBodyArrival { error: KeplerError },
    /// The moved aim point has no Keplerian solution.
    AimInfeasible { error: LambertError },
    /// A virtual-target iterate could not be measured.
    IterateFailed(Stop),
    /// Newton from no searched plane converged.
    NoPlaneConverged,
    /// Broyden's first propagation failed.
    FirstPropagationFailed,
    /// Broyden reached its iteration cap.
    BroydenCap,
    /// Broyden reduced the miss by less than half too many times.
    SlowProgress,
    /// Broyden's Jacobian could not be inverted.
    SingularJacobian,
    /// Broyden's step was not finite.
    NonFiniteStep,
    /// A Broyden iterate headed for an arc through the body.
    HeadedThroughBody,
}

impl fmt::Display for Handover {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Handover::FullTurn => f.write_str(
                "skipped: rf lies on r0's ray (a 360-degree transfer, whose Keplerian solution \
                 is a radial line)",
            ),
            Handover::PlaneSwings => f.write_str(
                "skipped: r0 and rf are nearly (anti-)parallel, where the virtual target swings \
                 the transfer plane",
            ),
            Handover::Contracted { ratio, limit } => write!(
                f,
                "a step left {ratio:.2} of the miss before it (more than {limit})"
            ),
            Handover::VirtualTargetCap { iterations } => {
                write!(f, "{iterations} iterations without converging")
            }
            Handover::NoTwoBodyArrival { error } => {
                write!(f, "no two-body arrival for the start ({error})")
            }
            Handover::AimInfeasible {
                error: LambertError::Infeasible { revs, min_tof_s },
            } => write!(
                f,
                "the moved aim point has no {revs}-revolution Keplerian solution (it needs a time \
                 of flight of at least {} s)",
                sig4(*min_tof_s)
            ),
            Handover::AimInfeasible { error } => {
                write!(f, "the moved aim point has no Keplerian solution ({error})")
            }
            Handover::IterateFailed(stop) => write!(f, "an iterate ended in {}", stop.reason()),
            Handover::NoPlaneConverged => f.write_str("Newton converged from no searched plane"),
            Handover::FirstPropagationFailed => f.write_str("the first propagation failed"),
            Handover::BroydenCap => f.write_str("Broyden iteration cap"),
            Handover::SlowProgress => f.write_str("slow progress"),
            Handover::SingularJacobian => f.write_str("singular Broyden Jacobian"),
            Handover::NonFiniteStep => f.write_str("non-finite Broyden step"),
            Handover::HeadedThroughBody => f.write_str("an iterate headed through the body"),
        }
    }
}

/// One stage as it ran: its kind, what it cost and how it ended.
#[derive(Clone, Debug, PartialEq)]
pub struct StageRun {
    pub stage: Stage,
    /// Iterations made in the stage.
    pub iterations: usize,
    /// Plain J2 propagations in the stage (verifications included).
    pub propagations: usize,
    /// Propagations with the STM or velocity partials in the stage.
    pub stm_propagations: usize,
    /// Keplerian Lambert solves in the stage.
    pub kepler_solves: usize,
    pub outcome: Outcome,
}

/// A warning about a solve's start that is not a stage: why the network did not seed it.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(tag = "note", rename_all = "snake_case")]
pub enum Note {
    /// No model for the leg's body.
    NoNetwork { body: String },
    /// The model was trained for other constants.
    NetworkForOtherBody { model: String, body: String },
    /// The leg lies outside the model's training ranges.
    OutsideTraining { model: String },
    /// The leg lies outside the universal model's training box (`why` names the quantity,
    /// its value and the range), so the solve started from the Keplerian guess.
    OutsideUniversal { why: String },
    /// The network's output was not usable.
    NoUsableGuess,
}

impl fmt::Display for Note {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Note::NoNetwork { body } => write!(
                f,
                "no network for body {body}: started from the Keplerian guess"
            ),
            Note::NetworkForOtherBody { model, body } => write!(
                f,
                "the {model} network was trained for other constants than body {body}: started \
                 from the Keplerian guess"
            ),
            Note::OutsideTraining { model } => write!(
                f,
                "the leg lies outside the {model} network's training ranges: its guess may be \
                 poor"
            ),
            Note::OutsideUniversal { why } => write!(
                f,
                "the leg lies outside the universal network's training box ({why}): started \
                 from the Keplerian guess"
            ),
            Note::NoUsableGuess => {
                f.write_str("the network gave no usable guess: started from the Keplerian guess")
            }
        }
    }
}

/// The hand-over chain of a solve that went through more than one stage, e.g. "stages: virtual
/// target: a step left 0.73 of the miss before it (more than 0.5) (1 iteration, 2
/// propagations); then Broyden from the best iterate: converged (2 iterations, 3
/// propagations)"; `None` for a single stage.
pub fn chain(stages: &[StageRun]) -> Option<String> {
    if stages.len() < 2 {
        return None;
    }
    let parts: Vec<String> = stages
        .iter()
        .map(|s| {
            format!(
                "{}: {} ({}, {})",
                s.stage,
                s.outcome,
                count(s.iterations, "iteration"),
                count(s.propagations + s.stm_propagations, "propagation")
            )
        })
        .collect();
    Some(format!("stages: {}", parts.join("; then ")))
}

fn count(n: usize, what: &str) -> String {
    if n == 1 {
        format!("1 {what}")
    } else {
        format!("{n} {what}s")
    }
}

/// A solution's message: the verdict (cause first), then the notes, then the hand-over chain;
/// `None` when there is nothing to say.
pub fn compose(verdict: Option<String>, notes: &[Note], stages: &[StageRun]) -> Option<String> {
    let parts: Vec<String> = verdict
        .into_iter()
        .chain(notes.iter().map(|n| n.to_string()))
        .chain(chain(stages))
        .collect();
    (!parts.is_empty()).then(|| parts.join("; "))
}

/// Serializable view of a [`StageRun`]: its outcome as a kind (`converged`, `done`,
/// `stopped`, `handed_over`) and the reason in words.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct StageReport {
    #[serde(flatten)]
    pub stage: Stage,
    pub iterations: usize,
    pub propagations: usize,
    pub stm_propagations: usize,
    pub kepler_solves: usize,
    pub outcome: &'static str,
    pub reason: String,
}

impl From<&StageRun> for StageReport {
    fn from(s: &StageRun) -> Self {
        StageReport {
            stage: s.stage,
            iterations: s.iterations,
            propagations: s.propagations,
            stm_propagations: s.stm_propagations,
            kepler_solves: s.kepler_solves,
            outcome: match s.outcome {
                Outcome::Converged => "converged",
                Outcome::Done => "done",
                Outcome::Stopped(_) => "stopped",
                Outcome::HandedOver(_) => "handed_over",
            },
            reason: s.outcome.to_string(),
        }
    }
}
