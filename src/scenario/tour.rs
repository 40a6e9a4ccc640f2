//! Solving a planned tour: every (revs, branch) variant of each leg by a method, with the
//! manoeuvres it implies.
//!
//! Δv of a converged solution (km/s): departure |v0 - v_departure_orbit|, arrival
//! |v_arrival_orbit - vf|, and their sum. At a moon that is the v-infinity (a launch from,
//! or a rendezvous with, the moon); at a stated orbit, the burn from or into it. A departure
//! from the previous leg's arrival point without an orbit velocity of its own (a Cartesian
//! point) uses the previous leg's solved arrival velocity (its best variant), so the
//! departure Δv is the burn at that point. A Δv that has no orbit to refer to is `None`, and
//! so is the Δv at a flyby end: a flyby's cost belongs to the pair of legs ([`super::flyby`]).
//!
//! A tour's Δv ([`tour_total`]) is its first departure, plus the flybys, plus the stops (the
//! arrival and departure burns where two legs meet at a moon without a flyby), plus its final
//! arrival, each term apart. The variant of each leg is chosen for the whole tour: along a
//! chain of legs joined by flybys, the variants with the smallest sum of leg and flyby Δv
//! (dynamic programming over the chain; a flyby's cost depends on both legs' variants). A leg
//! outside a chain takes its own smallest total Δv (smallest miss when no Δv is defined).
//! Only converged variants are ever chosen: never an impact or a wrong-family arc.

use super::flyby::{Flyby, flyby};
use super::plan::{FlybySite, Plan, PlannedLeg};
use crate::Vector3;
use crate::learn::library::ModelLibrary;
use crate::solve::{Leg, Method, Solution, SolveError, SolveOptions, Status, solve_with_model};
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

    /// Whether a tour may take it: converged, above the surface, in the leg's own family
    /// (an `--allow-impact` arc counts converged but is never usable).
    pub fn usable(&self) -> bool {
        self.solution.as_ref().is_ok_and(|s| {
            s.converged && !s.impact && !matches!(s.status, Status::Impact | Status::WrongFamily)
        })
    }
}

/// How a leg joins its neighbours, and the variant the tour chose (filled by [`solve_tour`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LegLinks {
    /// The flyby the leg ends with.
    pub arrival_flyby: Option<FlybySite>,
    /// Whether it starts from the previous leg's flyby.
    pub departs_by_flyby: bool,
    /// Departure and arrival, TDB s past J2000.
    pub depart_tdb_s: f64,
    pub arrive_tdb_s: f64,
    /// The variant the whole tour takes (None: not chosen yet, or none usable).
    pub chosen: Option<usize>,
}

/// A leg solved by one method.
#[derive(Clone, Debug, PartialEq)]
pub struct LegResult {
    /// Position in [`super::Scenario::legs`].
    pub index: usize,
    pub name: String,
    pub method: Method,
    pub variants: Vec<VariantResult>,
    pub links: LegLinks,
}

impl LegResult {
    /// The tour's choice ([`LegLinks::chosen`]) when [`solve_tour`] made one, else the usable
    /// variant with the smallest total Δv (or miss, when Δv is undefined); never an arc below
    /// the leg's minimum radius, even when `--allow-impact` counts it converged, nor one of
    /// another family.
    pub fn best(&self) -> Option<&VariantResult> {
        if let Some(v) = self.links.chosen.and_then(|k| self.variants.get(k)) {
            return Some(v);
        }
        self.own_best().map(|k| &self.variants[k])
    }

    /// Index of the usable variant with the smallest own Δv (or miss).
    fn own_best(&self) -> Option<usize> {
        let key = |v: &VariantResult| {
            v.dv_total_km_s
                .unwrap_or_else(|| v.solution.as_ref().map_or(f64::INFINITY, |s| s.miss_km))
        };
        self.variants
            .iter()
            .enumerate()
            .filter(|(_, v)| v.usable())
            .min_by(|a, b| key(a.1).total_cmp(&key(b.1)))
            .map(|(k, _)| k)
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
            let model = library.guess_for(&leg.body);
            let solution = solve_with_model(leg, method, opts, model);
            // A flyby end has no burn of its own (the flyby's is the pair's).
            let (dep, arr) = match &solution {
                Ok(s) if s.converged => (
                    departure_velocity
                        .filter(|_| !planned.departs_by_flyby)
                        .map(|v| (s.v0 - v).norm()),
                    planned
                        .arrival_velocity
                        .filter(|_| planned.arrival_flyby.is_none())
                        .map(|v| (v - s.vf).norm()),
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
        links: LegLinks {
            arrival_flyby: planned.arrival_flyby.clone(),
            departs_by_flyby: planned.departs_by_flyby,
            depart_tdb_s: planned.depart_tdb_s,
            arrive_tdb_s: planned.arrive_tdb_s,
            chosen: None,
        },
    }
}

/// A 0-based position written as a number from 1.
fn one_based<S: serde::Serializer>(k: &usize, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_u64(*k as u64 + 1)
}

/// A flyby of the chosen tour.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TourFlyby {
    /// The leg it ends (its position in [`super::Scenario::legs`]); the next leg leaves it.
    /// Serialized from 1, as the reports number legs for people.
    #[serde(serialize_with = "one_based")]
    pub after_leg: usize,
    /// Its epoch, TDB s past J2000, and as a UTC date.
    pub tdb_s: f64,
    pub utc: String,
    #[serde(flatten)]
    pub flyby: Flyby,
}

/// Totals of one method over a tour (the `totals` of `run --json`).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TourTotal {
    pub method: Method,
    /// Legs that were planned (bad legs are not counted).
    pub legs: usize,
    /// Legs with a converged variant.
    pub converged_legs: usize,
    /// The tour's Δv, km/s: the sum of the four terms below (undefined ones add nothing).
    pub dv_total_km_s: f64,
    /// The first leg's departure burn (v-infinity at a moon, or from the stated orbit).
    pub dv_first_departure_km_s: Option<f64>,
    /// The flybys' Δv.
    pub dv_flybys_km_s: f64,
    /// Arrival and departure burns where legs meet at a moon without a flyby.
    pub dv_stops_km_s: f64,
    /// The last leg's arrival burn (rendezvous with a moon, or into the stated orbit).
    pub dv_final_arrival_km_s: Option<f64>,
    /// The chosen tour's flybys (both legs converged), in order.
    pub flybys: Vec<TourFlyby>,
    /// Flybys whose turn needs a periapsis below the minimum altitude.
    pub infeasible_flybys: usize,
    /// Flybys with a leg on either side that has no usable variant (not counted in Δv).
    pub incomplete_flybys: usize,
    /// The chosen variant of each leg, in order (None: no usable variant).
    pub chosen: Vec<Option<usize>>,
    /// Seconds spent in the solver, all variants.
    pub seconds: f64,
}

/// The flyby between variant `u`'s arrival and variant `v`'s departure.
fn flyby_between(site: &FlybySite, u: &VariantResult, v: &VariantResult) -> Option<Flyby> {
    let (a, b) = (u.solution.as_ref().ok()?, v.solution.as_ref().ok()?);
    Some(flyby(
        &site.moon,
        &(a.vf - site.moon_velocity),
        &(b.v0 - site.moon_velocity),
    ))
}

/// The Δv a leg's variant adds by itself.
fn own_dv(v: &VariantResult) -> f64 {
    v.dv_departure_km_s.unwrap_or(0.0) + v.dv_arrival_km_s.unwrap_or(0.0)
}

/// Whether leg `b` leaves leg `a`'s flyby.
fn linked(a: &LegResult, b: &LegResult) -> bool {
    a.index + 1 == b.index && a.links.arrival_flyby.is_some() && b.links.departs_by_flyby
}

/// The variants of a chain of flyby-linked legs with the smallest sum of leg and flyby Δv
/// (Viterbi over the chain: each leg's usable variants are its states, a flyby's Δv the cost of
/// a transition).
fn choose_chain(chain: &[&LegResult]) -> Vec<Option<usize>> {
    // cost[k][j]: the cheapest tour to variant j of leg k; back[k][j]: its predecessor.
    let mut cost: Vec<Vec<Option<f64>>> = Vec::with_capacity(chain.len());
    let mut back: Vec<Vec<Option<usize>>> = Vec::with_capacity(chain.len());
    for (k, leg) in chain.iter().enumerate() {
        let mut ck = Vec::with_capacity(leg.variants.len());
        let mut bk = Vec::with_capacity(leg.variants.len());
        for v in &leg.variants {
            if !v.usable() {
                ck.push(None);
                bk.push(None);
                continue;
            }
            let mut best: Option<(f64, Option<usize>)> = None;
            if k == 0 {
                best = Some((own_dv(v), None));
            } else if let Some(site) = &chain[k - 1].links.arrival_flyby {
                for (i, u) in chain[k - 1].variants.iter().enumerate() {
                    let (Some(c), Some(f)) = (cost[k - 1][i], flyby_between(site, u, v)) else {
                        continue;
                    };
                    let total = c + f.dv_km_s + own_dv(v);
                    if best.is_none_or(|b| total < b.0) {
                        best = Some((total, Some(i)));
                    }
                }
            }
            ck.push(best.map(|b| b.0));
            bk.push(best.and_then(|b| b.1));
        }
        cost.push(ck);
        back.push(bk);
    }
    let mut out = vec![None; chain.len()];
    let last = chain.len() - 1;
    let mut at = cost[last]
        .iter()
        .enumerate()
        .filter_map(|(j, c)| c.map(|c| (j, c)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(j, _)| j);
    for k in (0..=last).rev() {
        out[k] = at;
        at = at.and_then(|j| back[k][j]);
    }
    out
}

/// The variant each of `mine` (one method's results, in leg order) takes in the tour.
fn choose(mine: &[&LegResult]) -> Vec<Option<usize>> {
    let mut out = Vec::with_capacity(mine.len());
    let mut start = 0;
    while start < mine.len() {
        let mut end = start + 1;
        while end < mine.len() && linked(mine[end - 1], mine[end]) {
            end += 1;
        }
        let chain = &mine[start..end];
        let picked = choose_chain(chain);
        // A chain that a leg without usable variants breaks: each part on its own.
        if picked.iter().all(Option::is_some) || chain.len() == 1 {
            out.extend(picked);
        } else {
            let mut k = 0;
            while k < chain.len() {
                let mut j = k + 1;
                while j < chain.len()
                    && chain[j - 1].own_best().is_some()
                    && chain[j].own_best().is_some()
                {
                    j += 1;
                }
                out.extend(choose_chain(&chain[k..j]));
                k = j;
            }
        }
        start = end;
    }
    out
}

/// Totals of `method`'s results.
pub fn tour_total(method: Method, results: &[LegResult]) -> TourTotal {
    let mine: Vec<&LegResult> = results.iter().filter(|r| r.method == method).collect();
    let chosen = choose(&mine);
    let pick = |k: usize| chosen[k].map(|j| &mine[k].variants[j]);
    let mut total = TourTotal {
        method,
        legs: mine.len(),
        converged_legs: chosen.iter().filter(|c| c.is_some()).count(),
        dv_total_km_s: 0.0,
        dv_first_departure_km_s: None,
        dv_flybys_km_s: 0.0,
        dv_stops_km_s: 0.0,
        dv_final_arrival_km_s: None,
        flybys: Vec::new(),
        infeasible_flybys: 0,
        incomplete_flybys: 0,
        chosen: chosen.clone(),
        seconds: mine.iter().map(|r| r.seconds()).sum(),
    };
    let last = mine.len().saturating_sub(1);
    for k in 0..mine.len() {
        if let Some(v) = pick(k) {
            if let Some(d) = v.dv_departure_km_s {
                if k == 0 {
                    total.dv_first_departure_km_s = Some(d);
                } else {
                    total.dv_stops_km_s += d;
                }
            }
            if let Some(a) = v.dv_arrival_km_s {
                if k == last {
                    total.dv_final_arrival_km_s = Some(a);
                } else {
                    total.dv_stops_km_s += a;
                }
            }
        }
        if k + 1 < mine.len() && linked(mine[k], mine[k + 1]) {
            let site = mine[k].links.arrival_flyby.as_ref();
            match (site, pick(k), pick(k + 1)) {
                (Some(site), Some(u), Some(v)) => {
                    if let Some(f) = flyby_between(site, u, v) {
                        total.dv_flybys_km_s += f.dv_km_s;
                        total.infeasible_flybys += usize::from(!f.feasible);
                        total.flybys.push(TourFlyby {
                            after_leg: mine[k].index,
                            tdb_s: mine[k].links.arrive_tdb_s,
                            utc: super::time::utc_text(mine[k].links.arrive_tdb_s),
                            flyby: f,
                        });
                    }
                }
                _ => total.incomplete_flybys += 1,
            }
        }
    }
    total.dv_total_km_s = total.dv_first_departure_km_s.unwrap_or(0.0)
        + total.dv_flybys_km_s
        + total.dv_stops_km_s
        + total.dv_final_arrival_km_s.unwrap_or(0.0);
    total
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
    choose_for_tour(&mut results);
    results
}

/// Marks in each result the variant the whole tour takes ([`LegLinks::chosen`]), per method.
pub fn choose_for_tour(results: &mut [LegResult]) {
    let mut methods: Vec<Method> = Vec::new();
    for r in results.iter() {
        if !methods.contains(&r.method) {
            methods.push(r.method);
        }
    }
    for m in methods {
        let chosen = tour_total(m, results).chosen;
        for (r, c) in results.iter_mut().filter(|r| r.method == m).zip(chosen) {
            r.links.chosen = c;
        }
    }
}
