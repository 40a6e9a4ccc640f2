//! The solver benchmark behind `j2lambert bench`: random legs with known solutions, solved by
//! each method, with per-method and per-N statistics. Library code only; the command line
//! formats the [`Row`]s.
//!
//! Cases are drawn as in Yang et al. 2022, Sec. V.B: a fresh random orbit inside a model's
//! [`SampleRanges`] (rp, ra, i, RAAN, argp, mean anomaly), tof uniform in (N T, (N + 1) T)
//! with T the orbit's Keplerian period, [r0, v0] propagated under J2 to give rf, so v0 is a
//! solution of the leg. The direction is the sign of h_z; the branch is that of the Keplerian
//! solution (same N) closest to v0. J2 shifts the period, so near the ends of the tof interval
//! the generating arc can lie closer to a neighbouring family (N - 1 or N + 1): such draws are
//! redrawn from the same stream, as are draws whose leg fails [`Leg::validate`].
//!
//! Case `k` of revolution count N in a run seeded with `s` draws from
//! `Rng::stream(s, case_index(N, k))`, so the cases do not depend on the thread count or on
//! which other revolution counts are run.
//!
//! Timing: the cases run in parallel (rayon, in the caller's pool), but one case's methods run
//! one after another on the worker thread that drew it, each solve timed by its own
//! [`Solution::seconds`]. A case's propagation-equivalent is a solve's seconds over the time
//! of one plain J2 propagation of the same leg from the true v0 at the default tolerance, the
//! minimum of [`PROPAGATION_REPEATS`] runs, measured on the same thread just before.
//!
//! [`monte_carlo`] holds the paper's Fig. 12 totals (`bench --monte-carlo`), [`stress`] its
//! Fig. 13 stress cases at exactly 180 and 360 deg (`bench --stress`).

use crate::Vector3;
use crate::body::Body;
use crate::dynamics::{PropagationOptions, State, propagate};
use crate::kepler::{Transfer, solve_lambert_branch};
use crate::learn::igg::GuessModel;
use crate::learn::ranges::SampleRanges;
use crate::learn::samples::{direction_of, draw_orbit};
use crate::rng::Rng;
use crate::solve::{Leg, Method, Solution, SolveOptions, Status, branches_for, solve_with_model};
use std::time::Instant;

/// The default seed of `j2lambert bench` (different from the training seeds).
pub const DEFAULT_SEED: u64 = 5_052_022;

/// Repeats of the reference propagation; its time is their minimum.
pub const PROPAGATION_REPEATS: usize = 3;

/// A leg and the departure velocity that generated it.
#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    pub leg: Leg,
    /// The J2 solution the leg was made from, km/s.
    pub v0_true: Vector3<f64>,
    /// The Keplerian solution of the leg's branch, km/s.
    pub v0_kepler: Vector3<f64>,
    /// Keplerian period of the generating orbit, s.
    pub period_s: f64,
}

/// Draws one case with `revs` revolutions around `body`, the orbit inside `ranges`, from
/// `rng` (redrawing as the module documentation says). The tof range of `ranges` is not
/// used: tof is uniform in (N T, (N + 1) T).
pub fn draw_case(rng: &mut Rng, body: &Body, ranges: &SampleRanges, revs: u32) -> Case {
    draw_case_with(rng, body, ranges, revs, Truth::Production)
}

/// Which propagator gives a case's rf from its drawn orbit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Truth {
    /// DOP853 at the default 1e-12 (fast; off by up to metres after 10 revolutions): the
    /// tests' legs and the Monte Carlo sequence.
    Production,
    /// The independent extended-precision integrator ([`crate::reference`]): the per-N bench,
    /// whose known solutions must not come from the propagator under test.
    Reference,
}

/// [`draw_case`] with rf from `truth`.
pub fn draw_case_with(
    rng: &mut Rng,
    body: &Body,
    ranges: &SampleRanges,
    revs: u32,
    truth: Truth,
) -> Case {
    let opts = PropagationOptions::default();
    loop {
        let (s0, period_s) = draw_orbit(body, ranges, rng);
        let tof_s = (revs as f64 + rng.open01()) * period_s;
        let rf = match truth {
            Truth::Production => match propagate(body, &s0, tof_s, &opts) {
                Ok(p) => p.state.r,
                Err(_) => continue,
            },
            Truth::Reference => Vector3::from(
                crate::reference::propagate_reference(
                    body.mu_km3_s2,
                    body.radius_km,
                    body.j2,
                    s0.r.into(),
                    s0.v.into(),
                    tof_s,
                )
                .r,
            ),
        };
        let (r0, v0) = (s0.r, s0.v);
        let direction = direction_of(&s0);
        let best = (revs.saturating_sub(1)..=revs + 1)
            .flat_map(|n| branches_for(n).iter().map(move |&b| (n, b)))
            .filter_map(|(n, b)| {
                solve_lambert_branch(
                    body.mu_km3_s2,
                    &Transfer::new(r0, rf, tof_s, n, b, direction),
                )
                .ok()
                .map(|s| (n, b, s.v0))
            })
            .min_by(|x, y| (x.2 - v0).norm().total_cmp(&(y.2 - v0).norm()));
        let Some((n_best, branch, v0_kepler)) = best else {
            continue;
        };
        if n_best != revs {
            continue;
        }
        let leg = Leg {
            body: body.clone(),
            r0,
            rf,
            tof_s,
            revs,
            branch,
            direction,
            normal: None,
            min_radius_km: None,
        };
        if leg.validate().is_err() {
            continue;
        }
        return Case {
            leg,
            v0_true: v0,
            v0_kepler,
            period_s,
        };
    }
}

pub mod monte_carlo;
pub mod stress;

/// The stream index of leg `i` of the Monte Carlo sequence (apart from every per-N case).
pub fn case_mc(i: usize) -> u64 {
    (u64::MAX << 40) | i as u64
}

/// The stream index of case `k` of revolution count `revs`.
pub fn case_index(revs: u32, k: usize) -> u64 {
    ((revs as u64) << 32) | k as u64
}

/// Case `k` of revolution count `revs` of the run seeded with `seed`, its rf from the
/// reference integrator.
pub fn case_at(body: &Body, ranges: &SampleRanges, revs: u32, seed: u64, k: usize) -> Case {
    draw_case_with(
        &mut Rng::stream(seed, case_index(revs, k)),
        body,
        ranges,
        revs,
        Truth::Reference,
    )
}

/// `per_rev` cases for each revolution count of `revs`, in order (N by N), drawn in parallel
/// in the current rayon pool.
pub fn draw_cases(
    body: &Body,
    ranges: &SampleRanges,
    revs: &[u32],
    per_rev: usize,
    seed: u64,
) -> Vec<Case> {
    use rayon::prelude::*;
    let jobs: Vec<(u32, usize)> = revs
        .iter()
        .flat_map(|&n| (0..per_rev).map(move |k| (n, k)))
        .collect();
    jobs.into_par_iter()
        .map(|(n, k)| case_at(body, ranges, n, seed, k))
        .collect()
}

/// Parses a list of revolution counts: `0..=10`, `0..10`, `3` or `0,2,5` (no duplicates,
/// each at most [`crate::solve::MAX_REVS`]).
pub fn parse_revs(s: &str) -> Result<Vec<u32>, String> {
    let t = s.trim();
    let num = |x: &str| {
        x.trim()
            .parse::<u32>()
            .map_err(|_| format!("'{}' is not a revolution count (0, 1, 2, ...)", x.trim()))
    };
    let list: Vec<u32> = if let Some((a, b)) = t.split_once("..") {
        let (inclusive, b) = match b.strip_prefix('=') {
            Some(b) => (true, b),
            None => (false, b),
        };
        let (lo, hi) = (num(a)?, num(b)?);
        let hi = if inclusive {
            Some(hi)
        } else {
            hi.checked_sub(1)
        };
        match hi {
            Some(hi) if hi >= lo => (lo..=hi).collect(),
            _ => return Err(format!("the range '{t}' is empty")),
        }
    } else {
        t.split(',').map(num).collect::<Result<_, _>>()?
    };
    for (i, n) in list.iter().enumerate() {
        if list[..i].contains(n) {
            return Err(format!("{n} is listed twice"));
        }
        if *n > crate::solve::MAX_REVS {
            return Err(format!(
                "{n} is above the limit of {} revolutions",
                crate::solve::MAX_REVS
            ));
        }
    }
    Ok(list)
}

/// One method's outcome on one case.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    pub method: Method,
    /// The solution's `converged` (verified) flag; false when the solve could not start.
    pub converged: bool,
    pub iterations: usize,
    /// Plain plus STM propagations.
    pub propagations: usize,
    /// Wall-clock seconds of the solve.
    pub seconds: f64,
    /// The verified miss of the returned v0, km (infinite when the solve could not start).
    pub miss_km: f64,
    /// |v0 - v0_true| of the returned v0, km/s (infinite when the solve could not start): near
    /// 0 when the method found the case's own solution, not another one.
    pub v0_error_km_s: f64,
    /// Whether the returned v0's arc passes below the body's reference radius.
    pub impact: bool,
    /// Which branch of the case this solve was of.
    pub kind: BranchKind,
    /// The solution's status (`NotConverged` when the solve could not start).
    pub status: Status,
}

/// A case's branch: the one its known solution is on, or the other of its N (which a user
/// who asks for both branches also gets solved, with no known solution to compare).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum BranchKind {
    Truth,
    Other,
}

/// Which variants of each case the bench solves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Variants {
    /// Every variant a user gets: both branches for N >= 1 (the default).
    #[default]
    All,
    /// Only the branch of the known solution (the paper's protocol).
    Truth,
}

/// A converged solution within this of the known v0 found the case's own solution, km/s.
pub const KNOWN_V0_KM_S: f64 = 1e-5;

impl Outcome {
    fn from_solution(s: &Solution, v0_true: &Vector3<f64>, kind: BranchKind) -> Outcome {
        Outcome {
            method: s.method,
            converged: s.converged,
            iterations: s.iterations,
            propagations: s.propagations + s.stm_propagations,
            seconds: s.seconds,
            miss_km: s.miss_km,
            v0_error_km_s: (s.v0 - v0_true).norm(),
            impact: s.impact,
            kind,
            status: s.status,
        }
    }
}

/// Every method's outcome on one case, and the reference propagation time.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseResult {
    pub revs: u32,
    /// Seconds of one plain J2 propagation of the leg from the true v0.
    pub propagation_seconds: f64,
    pub outcomes: Vec<Outcome>,
}

/// Times the reference propagation, then solves `case` with each method in turn on this
/// thread.
pub fn run_case(
    case: &Case,
    methods: &[Method],
    opts: &SolveOptions,
    model: Option<&GuessModel>,
) -> CaseResult {
    run_case_variants(case, methods, opts, model, Variants::Truth)
}

/// [`run_case`] over `variants`: with [`Variants::All`], each method also solves the other
/// branch of an N >= 1 case, right after the truth branch.
pub fn run_case_variants(
    case: &Case,
    methods: &[Method],
    opts: &SolveOptions,
    model: Option<&GuessModel>,
    variants: Variants,
) -> CaseResult {
    let s0 = State::new(case.leg.r0, case.v0_true);
    let popts = PropagationOptions::default();
    let mut propagation_seconds = f64::INFINITY;
    for _ in 0..PROPAGATION_REPEATS {
        let t = Instant::now();
        let p = propagate(&case.leg.body, &s0, case.leg.tof_s, &popts);
        let dt = t.elapsed().as_secs_f64();
        std::hint::black_box(&p);
        propagation_seconds = propagation_seconds.min(dt);
    }
    let mut legs = vec![(case.leg.clone(), BranchKind::Truth)];
    if variants == Variants::All {
        for &b in branches_for(case.leg.revs) {
            if b != case.leg.branch {
                let other = Leg {
                    branch: b,
                    ..case.leg.clone()
                };
                legs.push((other, BranchKind::Other));
            }
        }
    }
    let outcomes = methods
        .iter()
        .flat_map(|&m| legs.iter().map(move |(leg, kind)| (m, leg, *kind)))
        .map(|(m, leg, kind)| {
            let t = Instant::now();
            match solve_with_model(leg, m, opts, model) {
                Ok(s) => Outcome::from_solution(&s, &case.v0_true, kind),
                Err(_) => Outcome {
                    method: m,
                    converged: false,
                    iterations: 0,
                    propagations: 0,
                    seconds: t.elapsed().as_secs_f64(),
                    miss_km: f64::INFINITY,
                    v0_error_km_s: f64::INFINITY,
                    impact: false,
                    kind,
                    status: Status::NotConverged,
                },
            }
        })
        .collect();
    CaseResult {
        revs: case.leg.revs,
        propagation_seconds,
        outcomes,
    }
}

/// Statistics of one method at one revolution count and branch kind (the `bench --json` row
/// contract). Ratios are `None` when the reference method was not run.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Row {
    pub method: Method,
    pub revs: u32,
    /// `truth` (the known solution's branch) or `other`.
    pub branch_kind: BranchKind,
    pub cases: usize,
    /// Converged (verified, in the family, above the surface) / cases.
    pub convergence_ratio: f64,
    /// Converged within [`KNOWN_V0_KM_S`] of the known v0 / cases (`truth` rows only).
    pub known_solution_ratio: Option<f64>,
    /// Solves that ended as impacts (status `impact`) / cases.
    pub impact_ratio: f64,
    /// Solves that arrived on another family (status `wrong_family`) / cases.
    pub wrong_family_ratio: f64,
    /// Share of the row's solve time spent on solves that ended as impacts.
    pub impact_time_share: f64,
    pub mean_iterations: f64,
    pub mean_propagations: f64,
    pub mean_seconds: f64,
    pub median_seconds: f64,
    pub p95_seconds: f64,
    pub seconds_per_iteration: f64,
    pub median_propagation_equivalents: f64,
    pub mean_propagation_equivalents: f64,
    pub time_over_sn: Option<f64>,
    pub time_over_hl: Option<f64>,
    /// On the solves that both this method and `sn` converged (same case, same branch): this
    /// method's summed time over sn's; `None` without sn or without such a solve.
    pub time_over_sn_both_converged: Option<f64>,
}

/// The arithmetic mean; NaN when empty.
pub fn mean(x: &[f64]) -> f64 {
    if x.is_empty() {
        return f64::NAN;
    }
    x.iter().sum::<f64>() / x.len() as f64
}

/// The median (mean of the two middle values for an even count); NaN when empty.
pub fn median(x: &[f64]) -> f64 {
    if x.is_empty() {
        return f64::NAN;
    }
    let mut y = x.to_vec();
    y.sort_by(f64::total_cmp);
    let n = y.len();
    if n % 2 == 1 {
        y[n / 2]
    } else {
        0.5 * (y[n / 2 - 1] + y[n / 2])
    }
}

/// The nearest-rank percentile `p` in (0, 100]; NaN when empty.
pub fn percentile(x: &[f64], p: f64) -> f64 {
    if x.is_empty() {
        return f64::NAN;
    }
    let mut y = x.to_vec();
    y.sort_by(f64::total_cmp);
    let rank = ((p / 100.0) * y.len() as f64).ceil() as usize;
    y[rank.clamp(1, y.len()) - 1]
}

/// One row per revolution count (in `revs` order) and method (in `methods` order).
pub fn summarize(results: &[CaseResult], revs: &[u32], methods: &[Method]) -> Vec<Row> {
    let mut rows = Vec::new();
    for &n in revs {
        let at_n: Vec<&CaseResult> = results.iter().filter(|r| r.revs == n).collect();
        for kind in [BranchKind::Truth, BranchKind::Other] {
            let first = rows.len();
            for &m in methods {
                let mut secs = Vec::new();
                let mut iters = Vec::new();
                let mut props = Vec::new();
                let mut pe = Vec::new();
                let mut converged = 0usize;
                let (mut known, mut impacts, mut families) = (0usize, 0usize, 0usize);
                let mut impact_secs = 0.0;
                // Summed seconds of this method and of sn on the solves both converged.
                let mut both = (0.0, 0.0, 0usize);
                for r in &at_n {
                    let sn = r
                        .outcomes
                        .iter()
                        .find(|o| o.method == Method::Sn && o.kind == kind && o.converged);
                    for o in r
                        .outcomes
                        .iter()
                        .filter(|o| o.method == m && o.kind == kind)
                    {
                        if let Some(sn) = sn.filter(|_| o.converged) {
                            both = (both.0 + o.seconds, both.1 + sn.seconds, both.2 + 1);
                        }
                        secs.push(o.seconds);
                        iters.push(o.iterations as f64);
                        props.push(o.propagations as f64);
                        pe.push(o.seconds / r.propagation_seconds);
                        converged += o.converged as usize;
                        known += (o.converged && o.v0_error_km_s < KNOWN_V0_KM_S) as usize;
                        if o.status == Status::Impact {
                            impacts += 1;
                            impact_secs += o.seconds;
                        }
                        families += (o.status == Status::WrongFamily) as usize;
                    }
                }
                let cases = secs.len();
                if cases == 0 {
                    continue;
                }
                let ratio = |k: usize| k as f64 / cases as f64;
                let mean_seconds = mean(&secs);
                let mean_iterations = mean(&iters);
                rows.push(Row {
                    method: m,
                    revs: n,
                    branch_kind: kind,
                    cases,
                    convergence_ratio: ratio(converged),
                    known_solution_ratio: (kind == BranchKind::Truth).then(|| ratio(known)),
                    impact_ratio: ratio(impacts),
                    wrong_family_ratio: ratio(families),
                    impact_time_share: impact_secs / secs.iter().sum::<f64>(),
                    mean_iterations,
                    mean_propagations: mean(&props),
                    mean_seconds,
                    median_seconds: median(&secs),
                    p95_seconds: percentile(&secs, 95.0),
                    seconds_per_iteration: if mean_iterations > 0.0 {
                        mean_seconds / mean_iterations
                    } else {
                        f64::NAN
                    },
                    median_propagation_equivalents: median(&pe),
                    mean_propagation_equivalents: mean(&pe),
                    time_over_sn: None,
                    time_over_hl: None,
                    time_over_sn_both_converged: (both.2 > 0).then(|| both.0 / both.1),
                });
            }
            let reference = |m: Method| {
                rows[first..]
                    .iter()
                    .find(|r| r.method == m)
                    .map(|r| r.mean_seconds)
            };
            let (sn, hl) = (reference(Method::Sn), reference(Method::Hl));
            for r in &mut rows[first..] {
                r.time_over_sn = sn.map(|t| r.mean_seconds / t);
                r.time_over_hl = hl.map(|t| r.mean_seconds / t);
            }
        }
    }
    rows
}

/// The cases a benchmark draws and how each is solved (the per-N bench and the stress cases).
#[derive(Clone, Debug)]
pub struct Cases {
    pub body: Body,
    /// The orbit box (a model's ranges, or [`SampleRanges::default_for`] the body).
    pub ranges: SampleRanges,
    pub revs: Vec<u32>,
    pub cases_per_rev: usize,
    pub methods: Vec<Method>,
    pub seed: u64,
    pub solve: SolveOptions,
}

/// What the per-N bench runs: its cases, and which variants of each are solved.
#[derive(Clone, Debug)]
pub struct Config {
    pub cases: Cases,
    /// Both branches (the default) or the known solution's only.
    pub variants: Variants,
}

/// Draws the cases and runs every method on each, in parallel over cases in the current rayon
/// pool; `tick` is called once per finished case (from any thread).
pub fn run(config: &Config, model: Option<&GuessModel>, tick: &(dyn Fn() + Sync)) -> Vec<Row> {
    use rayon::prelude::*;
    let variants = config.variants;
    let config = &config.cases;
    let jobs: Vec<(u32, usize)> = config
        .revs
        .iter()
        .flat_map(|&n| (0..config.cases_per_rev).map(move |k| (n, k)))
        .collect();
    let results: Vec<CaseResult> = jobs
        .into_par_iter()
        .map(|(n, k)| {
            let case = case_at(&config.body, &config.ranges, n, config.seed, k);
            let r = run_case_variants(&case, &config.methods, &config.solve, model, variants);
            tick();
            r
        })
        .collect();
    summarize(&results, &config.revs, &config.methods)
}

/// The numbers Yang et al. 2022 report (MATLAB on an i7 at 4.2 GHz, Jupiter), for comparison
/// only: they were measured on another machine and language.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct PaperNumbers {
    pub source: &'static str,
    pub body: &'static str,
    /// Mean seconds per solve at 0 revolutions.
    pub sn_seconds_0rev: f64,
    pub dnn_seconds_0rev: f64,
    pub hl_seconds_0rev: f64,
    /// Seconds per iteration.
    pub sn_seconds_per_iteration: f64,
    pub dnn_seconds_per_iteration: f64,
    pub hl_seconds_per_iteration: f64,
    /// DNN's seconds per solve stay below this at 10 revolutions ...
    pub dnn_seconds_10rev_below: f64,
    /// ... growing about this much per revolution.
    pub dnn_seconds_growth_per_rev: f64,
    pub convergence: &'static str,
    /// Stress cases at 0 revolutions (transfer angles near 180 and 360 deg), seconds.
    pub stress_180deg_seconds: f64,
    pub stress_360deg_seconds: f64,
}

/// Yang et al. 2022's numbers.
pub const PAPER: PaperNumbers = PaperNumbers {
    source: "Yang et al. 2022 (MATLAB, i7 4.2 GHz)",
    body: "jupiter",
    sn_seconds_0rev: 0.051,
    dnn_seconds_0rev: 0.027,
    hl_seconds_0rev: 0.329,
    sn_seconds_per_iteration: 0.0082,
    dnn_seconds_per_iteration: 0.0078,
    hl_seconds_per_iteration: 0.0018,
    dnn_seconds_10rev_below: 0.5,
    dnn_seconds_growth_per_rev: 0.047,
    convergence: "SN's convergence ratio falls with N while DNN and HL converge in every case",
    stress_180deg_seconds: 0.024,
    stress_360deg_seconds: 0.029,
};
