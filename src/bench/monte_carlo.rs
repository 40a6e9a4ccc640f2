//! The paper's Fig. 12 (Yang et al. 2022, Sec. V.C): the total CPU time of each method for K
//! random legs with N uniform in 0..=10, the network methods including the one-off cost of
//! sample generation and training (taken from the model's metadata), and the break-even count
//! from which they win.
//!
//! One sequence of legs is drawn and solved once; the totals for every requested K are the
//! sums over its first K legs, so K = 1000 is a prefix of K = 5000 and so on.

use super::{case_mc, draw_case};
use crate::body::Body;
use crate::learn::igg::GuessModel;
use crate::learn::ranges::SampleRanges;
use crate::rng::Rng;
use crate::solve::{Method, SolveOptions, solve_with_model};
use std::time::Instant;

/// Largest revolution count drawn (N is uniform in 0..=MAX_REVS).
pub const MAX_REVS: u32 = 10;

/// One method's totals at one leg count.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct McRow {
    pub method: Method,
    pub legs: usize,
    /// Legs whose solution was verified converged.
    pub converged: usize,
    /// Sum of the solve times, s.
    pub solve_seconds: f64,
    /// One-off cost charged to the method: sample generation plus training for the network
    /// methods (0 for sn and hl), s.
    pub fixed_seconds: f64,
    pub total_seconds: f64,
}

/// The one-off cost of a network method: the model's training time plus its sample generation
/// time when recorded; `None` for methods without a network or when no model is used.
pub fn fixed_cost_seconds(method: Method, model: Option<&GuessModel>) -> Option<f64> {
    if !method.uses_network() {
        return Some(0.0);
    }
    let m = model?;
    let generation = m
        .model
        .meta
        .extra
        .get("samples")
        .and_then(|s| s.get("generation_seconds"))
        .and_then(|v| v.as_f64());
    Some(m.model.meta.training.seconds + generation?)
}

/// What a Monte Carlo study solves: `counts` legs of `body` drawn in `ranges` from `seed`,
/// with each of `methods` at `solve`'s settings (the network methods with `model`).
#[derive(Clone, Copy)]
pub struct Study<'a> {
    pub body: &'a Body,
    pub ranges: &'a SampleRanges,
    pub counts: &'a [usize],
    pub methods: &'a [Method],
    pub seed: u64,
    pub solve: &'a SolveOptions,
    pub model: Option<&'a GuessModel>,
}

/// Solves the first `max(counts)` legs of the sequence seeded with `seed` with every method
/// (in parallel over legs in the current rayon pool) and returns one row per count and method.
/// `tick` is called once per finished leg. A method whose fixed cost is unknown is charged 0.
pub fn monte_carlo(study: &Study, tick: &(dyn Fn() + Sync)) -> Vec<McRow> {
    use rayon::prelude::*;
    let Study {
        body,
        ranges,
        counts,
        methods,
        seed,
        solve,
        model,
    } = *study;
    let max = counts.iter().copied().max().unwrap_or(0);
    let per_leg: Vec<Vec<(bool, f64)>> = (0..max)
        .into_par_iter()
        .map(|i| {
            let mut rng = Rng::stream(seed, case_mc(i));
            let revs = rng.below(MAX_REVS as u64 + 1) as u32;
            let case = draw_case(&mut rng, body, ranges, revs);
            let out = methods
                .iter()
                .map(|&m| {
                    let t = Instant::now();
                    let ok = solve_with_model(&case.leg, m, solve, model)
                        .map(|s| s.converged)
                        .unwrap_or(false);
                    (ok, t.elapsed().as_secs_f64())
                })
                .collect();
            tick();
            out
        })
        .collect();
    let mut rows = Vec::new();
    for &k in counts {
        for (j, &m) in methods.iter().enumerate() {
            let legs = &per_leg[..k];
            let solve_seconds: f64 = legs.iter().map(|l| l[j].1).sum();
            let fixed_seconds = fixed_cost_seconds(m, model).unwrap_or(0.0);
            rows.push(McRow {
                method: m,
                legs: k,
                converged: legs.iter().filter(|l| l[j].0).count(),
                solve_seconds,
                fixed_seconds,
                total_seconds: solve_seconds + fixed_seconds,
            });
        }
    }
    rows
}

/// The leg count from which `method`'s total falls below `reference`'s, from their mean
/// seconds per leg at the largest count and `method`'s fixed cost; `None` if it never does.
pub fn break_even(rows: &[McRow], method: Method, reference: Method) -> Option<f64> {
    let largest = rows.iter().map(|r| r.legs).max()?;
    let get = |m| rows.iter().find(|r| r.method == m && r.legs == largest);
    let (a, b) = (get(method)?, get(reference)?);
    let per_leg_gain = (b.solve_seconds - a.solve_seconds) / largest as f64;
    let extra_fixed = a.fixed_seconds - b.fixed_seconds;
    (per_leg_gain > 0.0).then(|| (extra_fixed / per_leg_gain).max(0.0))
}
