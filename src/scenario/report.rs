//! The serialized form of a solved leg (`run --json`'s `legs`), built on
//! [`SolutionReport`] so a variant carries the same keys as `solve --json`.

use super::time::utc_text;
use super::tour::{LegResult, VariantResult};
use crate::kepler::Branch;
use crate::solve::{Method, SolutionReport};

/// One variant of a leg: its solution's report and the leg's Δv, or why it could not be solved.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[serde(untagged)]
pub enum VariantReport<'a> {
    Solved {
        revs: u32,
        // Boxed: a report is much larger than the failed variant.
        #[serde(flatten)]
        solution: Box<SolutionReport<'a>>,
        dv_departure_km_s: Option<f64>,
        dv_arrival_km_s: Option<f64>,
        dv_total_km_s: Option<f64>,
    },
    Failed {
        revs: u32,
        branch: Branch,
        error: String,
    },
}

impl<'a> From<&'a VariantResult> for VariantReport<'a> {
    fn from(v: &'a VariantResult) -> Self {
        match &v.solution {
            Ok(s) => VariantReport::Solved {
                revs: v.leg.revs,
                solution: Box::new(SolutionReport::from(s)),
                dv_departure_km_s: v.dv_departure_km_s,
                dv_arrival_km_s: v.dv_arrival_km_s,
                dv_total_km_s: v.dv_total_km_s,
            },
            Err(e) => VariantReport::Failed {
                revs: v.leg.revs,
                branch: v.leg.branch,
                error: e.to_string(),
            },
        }
    }
}

/// A leg solved by one method: its variants and the index of the best one
/// ([`LegResult::best`]).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct LegReport<'a> {
    /// The leg's number, from 1 as `run`'s table and CSV number it.
    pub leg: usize,
    pub name: &'a str,
    pub method: Method,
    /// Departure and arrival as UTC dates.
    pub depart_utc: String,
    pub arrive_utc: String,
    pub variants: Vec<VariantReport<'a>>,
    pub best: Option<usize>,
}

impl<'a> From<&'a LegResult> for LegReport<'a> {
    fn from(r: &'a LegResult) -> Self {
        let best = r
            .best()
            .and_then(|b| r.variants.iter().position(|v| std::ptr::eq(v, b)));
        LegReport {
            leg: r.index + 1,
            name: &r.name,
            method: r.method,
            depart_utc: utc_text(r.links.depart_tdb_s),
            arrive_utc: utc_text(r.links.arrive_tdb_s),
            variants: r.variants.iter().map(VariantReport::from).collect(),
            best,
        }
    }
}
