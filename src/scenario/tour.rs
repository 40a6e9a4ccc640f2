//! Solving a planned tour: every (revs, branch) variant of each leg by a method, with the
//! manoeuvres it implies.
//!
//! Δv of a converged solution (km/s): departure |v0 - v_departure_orbit|, arrival
//! |v_arrival_orbit - vf|, and their sum. A departure from the previous leg's arrival point
//! without an orbit velocity of its own (a Cartesian point) uses the previous leg's solved
//! arrival velocity (its best variant), so the departure Δv is the burn at that point. A Δv
//! that has no orbit to refer to is `None`. The best variant of a leg is the converged one
//! with the smallest total Δv (smallest miss when no Δv is defined).

use super::plan::{Plan, PlannedLeg};
use crate::Vector3;
use crate::learn::library::ModelLibrary;
use crate::solve::{Leg, Method, Solution, SolveError, SolveOptions, solve_with_model};
use std::sync::atomic::{AtomicBool, Ordering};

/// One (revs, branch) variant of a leg, solved.
#[derive(Clone, Debug, PartialEq)]
pub struct VariantResult {
    pub leg: Leg,
    pub solution: Result<Solution, SolveError>,
    pub dv_departure_km_s: Option<f64>,
    pub dv_arrival_km_s: Option<f64>,
    /// Sum of the defined Δvs (`None` when neither is).
    pub dv_total_km_s: Option<f64>,
}

impl VariantResult {
    /// Whether the solve ran and converged.
    pub fn converged(&self) -> bool {
        self.solution.as_ref().is_ok_and(|s| s.converged)
    }
}

/// A leg solved by one method.
#[derive(Clone, Debug, PartialEq)]
pub struct LegResult {
    /// Position in [`super::Scenario::legs`].
    pub index: usize,
    pub name: String,
    pub method: Method,
    pub variants: Vec<VariantResult>,
}

impl LegResult {
    /// The converged variant with the smallest total Δv (or miss, when Δv is undefined); never
    /// an arc below the leg's minimum radius, even when `--allow-impact` counts it converged.
    pub fn best(&self) -> Option<&VariantResult> {
        let key = |v: &VariantResult| {
            v.dv_total_km_s
                .unwrap_or_else(|| v.solution.as_ref().map_or(f64::INFINITY, |s| s.miss_km))
        };
        self.variants
            .iter()
            .filter(|v| v.converged() && v.solution.as_ref().is_ok_and(|s| !s.impact))
            .min_by(|a, b| key(a).total_cmp(&key(b)))
    }

    /// Seconds spent solving every variant.
    pub fn seconds(&self) -> f64 {
        self.variants
            .iter()
            .filter_map(|v| v.solution.as_ref().ok())
            .map(|s| s.seconds)
            .sum()
    }
}

/// Solves every variant of `planned` with `method`; `previous` is the same method's result of
/// the leg before (for the departure Δv of a `"previous"` departure).
pub fn solve_leg(
    planned: &PlannedLeg,
    method: Method,
    previous: Option<&LegResult>,
    opts: &SolveOptions,
    library: &ModelLibrary,
) -> LegResult {
    let departure_velocity: Option<Vector3<f64>> = planned.departure_velocity.or_else(|| {
        if !planned.departs_from_previous {
            return None;
        }
        let best = previous?.best()?;
        best.solution.as_ref().ok().map(|s| s.vf)
    });
    let variants = planned
        .variants
        .iter()
        .map(|leg| {
            let model = library.get(&leg.body.name).map(|e| &e.guess);
            let solution = solve_with_model(leg, method, opts, model);
            let (dep, arr) = match &solution {
                Ok(s) if s.converged => (
                    departure_velocity.map(|v| (s.v0 - v).norm()),
                    planned.arrival_velocity.map(|v| (v - s.vf).norm()),
                ),
                _ => (None, None),
            };
            let total = match (dep, arr) {
                (None, None) => None,
                (a, b) => Some(a.unwrap_or(0.0) + b.unwrap_or(0.0)),
            };
            VariantResult {
                leg: leg.clone(),
                solution,
                dv_departure_km_s: dep,
                dv_arrival_km_s: arr,
                dv_total_km_s: total,
            }
        })
        .collect();
    LegResult {
        index: planned.index,
        name: planned.name.clone(),
        method,
        variants,
    }
}

/// Totals of one method over a tour (the `totals` of `run --json`).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TourTotal {
    pub method: Method,
    /// Legs that were planned (bad legs are not counted).
    pub legs: usize,
    /// Legs with a converged variant.
    pub converged_legs: usize,
    /// Sum of the best variants' total Δv, km/s (legs without a Δv add nothing).
    pub dv_total_km_s: f64,
    /// Seconds spent in the solver, all variants.
    pub seconds: f64,
}

/// Totals of `method`'s results.
pub fn tour_total(method: Method, results: &[LegResult]) -> TourTotal {
    let mine: Vec<&LegResult> = results.iter().filter(|r| r.method == method).collect();
    TourTotal {
        method,
        legs: mine.len(),
        converged_legs: mine.iter().filter(|r| r.best().is_some()).count(),
        dv_total_km_s: mine.iter().filter_map(|r| r.best()?.dv_total_km_s).sum(),
        seconds: mine.iter().map(|r| r.seconds()).sum(),
    }
}

/// Solves every planned leg with each of `methods` (`None`: each leg's own method), in leg
/// order, calling `on_result` as each leg finishes. Stops early, between legs, when `cancel`
/// is set; the results so far are returned.
pub fn solve_tour(
    plan: &Plan,
    methods: Option<&[Method]>,
    library: &ModelLibrary,
    cancel: &AtomicBool,
    on_result: &mut dyn FnMut(&LegResult),
) -> Vec<LegResult> {
    let mut results: Vec<LegResult> = Vec::new();
    for planned in plan.legs.iter().flatten() {
        let own = [planned.method];
        for &method in methods.unwrap_or(&own) {
            if cancel.load(Ordering::Relaxed) {
                return results;
            }
            let previous = planned
                .index
                .checked_sub(1)
                .and_then(|p| results.iter().find(|r| r.index == p && r.method == method));
            let r = solve_leg(planned, method, previous, &plan.options, library);
            on_result(&r);
            results.push(r);
        }
    }
    results
}
