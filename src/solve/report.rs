//! The one serialized form of a [`Solution`] (the JSON of `solve --json`, `batch` and
//! `run --json`), so every command writes the same keys.

use super::stage::{Note, StageReport};
use super::{Family, Method, Solution, Status};
use crate::Vector3;
use crate::kepler::Branch;

/// A [`Solution`] as written out: vectors as `[x, y, z]`, non-finite numbers as `null`.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SolutionReport<'a> {
    pub method: Method,
    pub branch: Branch,
    pub converged: bool,
    pub status: Status,
    /// km/s.
    pub v0: [f64; 3],
    /// km/s.
    pub vf: [f64; 3],
    pub miss_km: f64,
    pub integration_error_km: f64,
    pub reached: Option<Family>,
    pub iterations: usize,
    pub propagations: usize,
    pub verifications: usize,
    pub stm_propagations: usize,
    pub kepler_solves: usize,
    pub seconds: f64,
    pub min_radius_km: f64,
    pub impact: bool,
    /// km/s.
    pub kepler_v0: [f64; 3],
    /// km/s.
    pub guess_v0: [f64; 3],
    pub residual_history: &'a [f64],
    pub message: Option<&'a str>,
    pub stages: Vec<StageReport>,
    pub notes: &'a [Note],
}

fn xyz(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

impl<'a> From<&'a Solution> for SolutionReport<'a> {
    fn from(s: &'a Solution) -> Self {
        SolutionReport {
            method: s.method,
            branch: s.branch,
            converged: s.converged,
            status: s.status,
            v0: xyz(&s.v0),
            vf: xyz(&s.vf),
            miss_km: s.miss_km,
            integration_error_km: s.integration_error_km,
            reached: s.reached,
            iterations: s.iterations,
            propagations: s.propagations,
            verifications: s.verifications,
            stm_propagations: s.stm_propagations,
            kepler_solves: s.kepler_solves,
            seconds: s.seconds,
            min_radius_km: s.min_radius_km,
            impact: s.impact,
            kepler_v0: xyz(&s.kepler_v0),
            guess_v0: xyz(&s.guess_v0),
            residual_history: &s.residual_history,
            message: s.message.as_deref(),
            stages: s.stages.iter().map(StageReport::from).collect(),
            notes: &s.notes,
        }
    }
}
