//! Porkchop scans: one leg solved under J2 over a grid of departure epoch × time of flight,
//! for a set of (N, branch) variants per cell.
//!
//! - [`grid`]: the axes as `FROM..TO/STEP` ranges, revolution counts and branches;
//! - [`ScanProblem`]: the leg's ends as sites (a moon, whose state follows the epoch, or a
//!   fixed point), from a scenario leg ([`ScanProblem::from_plan`]) or given directly;
//! - [`solve_cell`] / [`scan`]: one cell, or the whole grid in parallel with a callback per
//!   finished cell and a cancel flag (what a terminal UI can stream from), in grid order.
//!
//! Conventions of a cell (the README's `scan` section):
//! - v∞ (km/s) is relative to an endpoint moon, `None` at a fixed point;
//! - Δv at an end is the burn from / into the end's orbit (|v0 - v_site|, |v_site - vf|);
//!   at a flyby end it is that flyby's Δv ([`crate::scenario::flyby`]) with the neighbouring
//!   leg held at its nominal solution (the tour's chosen variant at the scenario's epochs);
//! - the cell's value is its best variant: the usable one (converged, above the surface, in
//!   its own family) with the smallest total Δv (smallest miss when no Δv is defined); a cell
//!   with no usable variant has none, and its variants' statuses say why.

pub mod grid;

use crate::Vector3;
use crate::body::Body;
use crate::kepler::{Branch, Direction};
use crate::learn::igg::GuessModel;
use crate::learn::library::ModelLibrary;
use crate::scenario::flyby::{Flyby, FlybyMoon, flyby};
use crate::scenario::moons::Moon;
use crate::scenario::plan::Plan;
use crate::scenario::tour::solve_tour;
use crate::scenario::{Endpoint, Scenario};
use crate::solve::{Leg, LegError, Method, SolveOptions, Status, solve_with_model};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

pub use grid::{GridError, MAX_CELLS};

/// One end of a scanned leg.
#[derive(Clone, Debug, PartialEq)]
pub enum Site {
    /// A moon, at the cell's departure or arrival epoch.
    Moon(Box<Moon>),
    /// A fixed point, km, with the velocity of the orbit there (km/s) when known.
    Point {
        r_km: Vector3<f64>,
        v_km_s: Option<Vector3<f64>>,
    },
}

impl Site {
    /// Position and orbit velocity at `tdb_s` (TDB s past J2000).
    pub fn state(&self, tdb_s: f64) -> (Vector3<f64>, Option<Vector3<f64>>) {
        match self {
            Site::Moon(m) => {
                let (r, v) = m.state_at(tdb_s - m.epoch_tdb_s);
                (r, Some(v))
            }
            Site::Point { r_km, v_km_s } => (*r_km, *v_km_s),
        }
    }

    /// The moon's name, or "[x, y, z] km".
    pub fn label(&self) -> String {
        match self {
            Site::Moon(m) => m.name.clone(),
            Site::Point { r_km, .. } => format!("[{}, {}, {}] km", r_km.x, r_km.y, r_km.z),
        }
    }

    fn is_moon(&self) -> bool {
        matches!(self, Site::Moon(_))
    }
}

/// A flyby at one end of the scanned leg, with the other leg's v∞ (km/s, relative to the
/// moon) at its nominal solution; `None` when that leg has no usable solution.
#[derive(Clone, Debug, PartialEq)]
pub struct FlybyEnd {
    pub moon: FlybyMoon,
    pub neighbour_v_inf_km_s: Option<Vector3<f64>>,
}

/// The leg a scan solves at every cell.
#[derive(Clone, Debug, PartialEq)]
pub struct ScanProblem {
    /// For reports: the scenario leg's name, or "FROM to TO".
    pub name: String,
    pub body: Body,
    pub departure: Site,
    pub arrival: Site,
    /// `None`: the sense of the departure orbit when it has a velocity, else prograde.
    pub prograde: Option<bool>,
    /// Plane of 180/360-degree transfers; `None`: the departure orbit's r x v.
    pub normal: Option<Vector3<f64>>,
    pub min_radius_km: Option<f64>,
    /// The leg departs from a flyby (the previous leg arrives by it).
    pub departure_flyby: Option<FlybyEnd>,
    /// The leg ends with a flyby (the next leg departs from it).
    pub arrival_flyby: Option<FlybyEnd>,
    pub method: Method,
    pub options: SolveOptions,
    /// Also solve each variant's Keplerian Lambert problem and its Δv.
    pub kepler: bool,
}

/// The axes of a scan.
#[derive(Clone, Debug, PartialEq)]
pub struct ScanGrid {
    /// Departure epochs, TDB s past J2000.
    pub depart_tdb_s: Vec<f64>,
    /// Times of flight, s.
    pub tof_s: Vec<f64>,
    /// (N, branch) of each cell's variants.
    pub variants: Vec<(u32, Branch)>,
}

impl ScanGrid {
    /// Number of cells (epochs × tofs).
    pub fn cells(&self) -> usize {
        self.depart_tdb_s.len() * self.tof_s.len()
    }

    /// Cell `k` in grid order (departure-major): (departure index, tof index).
    pub fn index(&self, k: usize) -> (usize, usize) {
        (k / self.tof_s.len(), k % self.tof_s.len())
    }
}

/// What became of one variant of a cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CellStatus {
    Converged,
    NotConverged,
    /// Arrives through the body (or below the leg's minimum radius).
    Impact,
    /// Arrives on another revolution count, branch or direction.
    WrongFamily,
    /// No transfer of this N fits in the tof (or no Keplerian solution to start from).
    NoTransfer,
    /// The leg cannot be solved at this cell for another reason (the message says which).
    Error,
}

impl CellStatus {
    /// The word of CSV and JSON (`converged`, `not_converged`, ...).
    pub fn key(self) -> &'static str {
        match self {
            CellStatus::Converged => "converged",
            CellStatus::NotConverged => "not_converged",
            CellStatus::Impact => "impact",
            CellStatus::WrongFamily => "wrong_family",
            CellStatus::NoTransfer => "no_transfer",
            CellStatus::Error => "error",
        }
    }
}

impl From<Status> for CellStatus {
    fn from(s: Status) -> Self {
        match s {
            Status::Converged => CellStatus::Converged,
            Status::NotConverged => CellStatus::NotConverged,
            Status::Impact => CellStatus::Impact,
            Status::WrongFamily => CellStatus::WrongFamily,
        }
    }
}

/// The costs of one departure / arrival velocity pair at a cell.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Costs {
    /// Departure velocity, arrival velocity, km/s.
    pub v0_km_s: [f64; 3],
    pub vf_km_s: [f64; 3],
    /// |v0 - v_moon| at a departure moon, km/s.
    pub v_inf_departure_km_s: Option<f64>,
    /// |vf - v_moon| at an arrival moon, km/s.
    pub v_inf_arrival_km_s: Option<f64>,
    /// The burn at departure, or the departure flyby's Δv, km/s.
    pub dv_departure_km_s: Option<f64>,
    /// The burn at arrival, or the arrival flyby's Δv, km/s.
    pub dv_arrival_km_s: Option<f64>,
    /// Sum of the defined Δvs (`None` when neither is), km/s.
    pub dv_total_km_s: Option<f64>,
    /// The flybys at the ends (with the neighbouring legs' nominal v∞).
    pub flyby_departure: Option<Flyby>,
    pub flyby_arrival: Option<Flyby>,
}

/// One (N, branch) variant of a cell.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct CellVariant {
    pub revs: u32,
    pub branch: Branch,
    pub status: CellStatus,
    /// `status == converged`: the solve's verification passed (impacts counted as such
    /// only with `allow_impact`).
    pub converged: bool,
    /// The J2 solution's costs; `None` unless converged (no velocity on a failed variant).
    pub j2: Option<Costs>,
    /// The Keplerian solution's costs (with `ScanProblem::kepler`; `None` when no Keplerian
    /// solution exists).
    pub kepler: Option<Costs>,
    /// J2 total Δv minus the Keplerian one, km/s (both defined).
    pub dv_j2_minus_kepler_km_s: Option<f64>,
    /// Verified miss, km (`None` when nothing was solved).
    pub miss_km: Option<f64>,
    pub iterations: usize,
    /// Wall-clock time of the solve, ms.
    pub time_ms: f64,
    pub message: Option<String>,
}

impl CellVariant {
    /// Converged, above the surface, in its own family: what a cell's value may come from.
    pub fn usable(&self) -> bool {
        self.status == CellStatus::Converged && self.j2.is_some()
    }

    fn key(&self) -> f64 {
        self.j2
            .as_ref()
            .and_then(|c| c.dv_total_km_s)
            .or(self.miss_km)
            .unwrap_or(f64::INFINITY)
    }
}

/// One cell: a departure epoch and a tof, every variant solved.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Cell {
    pub depart_index: usize,
    pub tof_index: usize,
    pub depart_tdb_s: f64,
    pub tof_s: f64,
    pub variants: Vec<CellVariant>,
    /// Index in `variants` of the cell's value (see the module documentation).
    pub best: Option<usize>,
}

impl Cell {
    /// The best variant, if any is usable.
    pub fn best_variant(&self) -> Option<&CellVariant> {
        self.best.map(|k| &self.variants[k])
    }

    /// Wall-clock time of all the cell's solves, ms.
    pub fn time_ms(&self) -> f64 {
        self.variants.iter().map(|v| v.time_ms).sum()
    }

    /// What the cell shows when it has no value: `impact` when a variant arrived through the
    /// body and none is usable, else the "best" failure in the order wrong family, not
    /// converged, no transfer, error.
    pub fn failure(&self) -> Option<CellStatus> {
        if self.best.is_some() {
            return None;
        }
        [
            CellStatus::Impact,
            CellStatus::WrongFamily,
            CellStatus::NotConverged,
            CellStatus::NoTransfer,
            CellStatus::Error,
        ]
        .into_iter()
        .find(|s| self.variants.iter().any(|v| v.status == *s))
        .or(Some(CellStatus::Error))
    }
}

/// The quantity a heat map shows, from a cell's best variant.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    Dv,
    DvDeparture,
    DvArrival,
    VinfDeparture,
    VinfArrival,
    /// |v∞ in| − |v∞ out| of the flyby at the leg's departure / arrival.
    MismatchDeparture,
    MismatchArrival,
    DvKepler,
    DvDiff,
    Miss,
    Time,
}

impl Quantity {
    /// Every quantity with its command-line name.
    pub const ALL: &'static [(&'static str, Quantity)] = &[
        ("dv", Quantity::Dv),
        ("dv_dep", Quantity::DvDeparture),
        ("dv_arr", Quantity::DvArrival),
        ("vinf_dep", Quantity::VinfDeparture),
        ("vinf_arr", Quantity::VinfArrival),
        ("mismatch_dep", Quantity::MismatchDeparture),
        ("mismatch_arr", Quantity::MismatchArrival),
        ("dv_kepler", Quantity::DvKepler),
        ("dv_diff", Quantity::DvDiff),
        ("miss", Quantity::Miss),
        ("time", Quantity::Time),
    ];

    /// Parses a command-line name.
    pub fn parse(s: &str) -> Result<Quantity, String> {
        let key = s.trim().to_ascii_lowercase();
        Self::ALL
            .iter()
            .find(|(n, _)| *n == key)
            .map(|(_, q)| *q)
            .ok_or_else(|| {
                let names: Vec<&str> = Self::ALL.iter().map(|(n, _)| *n).collect();
                format!("unknown quantity '{s}'; known: {}", names.join(", "))
            })
    }

    /// The command-line name.
    pub fn name(self) -> &'static str {
        Self::ALL
            .iter()
            .find(|(_, q)| *q == self)
            .map_or("", |(n, _)| n)
    }

    /// A label with units, for a colour bar.
    pub fn label(self) -> &'static str {
        match self {
            Quantity::Dv => "total Δv, km/s",
            Quantity::DvDeparture => "departure Δv, km/s",
            Quantity::DvArrival => "arrival Δv, km/s",
            Quantity::VinfDeparture => "v∞ at departure, km/s",
            Quantity::VinfArrival => "v∞ at arrival, km/s",
            Quantity::MismatchDeparture => "departure flyby |v∞ in| − |v∞ out|, km/s",
            Quantity::MismatchArrival => "arrival flyby |v∞ in| − |v∞ out|, km/s",
            Quantity::DvKepler => "Keplerian total Δv, km/s",
            Quantity::DvDiff => "Δv J2 − Keplerian, km/s",
            Quantity::Miss => "verified miss, km",
            Quantity::Time => "solve time, ms",
        }
    }

    /// Whether it needs the Keplerian solutions (`--kepler`).
    pub fn needs_kepler(self) -> bool {
        matches!(self, Quantity::DvKepler | Quantity::DvDiff)
    }

    /// The value of a cell (its best variant's); `None` when the cell has no usable variant
    /// or the quantity is undefined there.
    pub fn of(self, cell: &Cell) -> Option<f64> {
        if self == Quantity::Time {
            return Some(cell.time_ms());
        }
        let v = cell.best_variant()?;
        let kep = v.kepler.as_ref();
        match self {
            Quantity::DvKepler => kep?.dv_total_km_s,
            Quantity::DvDiff => v.dv_j2_minus_kepler_km_s,
            Quantity::Miss => v.miss_km,
            q => q.of_costs(v.j2.as_ref()?),
        }
    }

    /// The value in one solution's costs (J2 or Keplerian); `None` for the quantities that
    /// are not a cost of one solution (`dv_kepler`, `dv_diff`, `miss`, `time`) or undefined
    /// there (v∞ at a fixed point, a mismatch without a flyby).
    pub fn of_costs(self, c: &Costs) -> Option<f64> {
        let mismatch = |f: &Option<Flyby>| f.as_ref().map(|f| f.v_inf_in_km_s - f.v_inf_out_km_s);
        match self {
            Quantity::Dv => c.dv_total_km_s,
            Quantity::DvDeparture => c.dv_departure_km_s,
            Quantity::DvArrival => c.dv_arrival_km_s,
            Quantity::VinfDeparture => c.v_inf_departure_km_s,
            Quantity::VinfArrival => c.v_inf_arrival_km_s,
            Quantity::MismatchDeparture => mismatch(&c.flyby_departure),
            Quantity::MismatchArrival => mismatch(&c.flyby_arrival),
            Quantity::DvKepler | Quantity::DvDiff | Quantity::Miss | Quantity::Time => None,
        }
    }

    /// The Keplerian solution's value at a cell: the cell's best variant (same N and branch
    /// as its J2 value) solved as a Keplerian Lambert problem (needs `ScanProblem::kepler`).
    pub fn kepler_of(self, cell: &Cell) -> Option<f64> {
        self.of_costs(cell.best_variant()?.kepler.as_ref()?)
    }

    /// J2 minus Keplerian of the cell's best variant (`dv_j2_minus_kepler_km_s` for `dv`).
    pub fn j2_minus_kepler(self, cell: &Cell) -> Option<f64> {
        Some(self.of(cell)? - self.kepler_of(cell)?)
    }
}

/// Why a scenario leg cannot be scanned.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct ProblemError(pub String);

fn xyz(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

impl ScanProblem {
    /// The leg `k` (0-based) of a planned scenario as a scan problem: its sites, direction,
    /// normal, minimum radius, method and solver settings. A flyby end takes the
    /// neighbouring leg's v∞ from the tour solved at the scenario's own epochs.
    pub fn from_plan(
        scenario: &Scenario,
        plan: &Plan,
        k: usize,
        library: &ModelLibrary,
    ) -> Result<ScanProblem, ProblemError> {
        let n = plan.legs.len();
        let planned = match plan.legs.get(k) {
            None => {
                return Err(ProblemError(format!(
                    "the scenario has {n} leg(s), numbered 1 to {n}"
                )));
            }
            Some(Err(issue)) => {
                return Err(ProblemError(format!(
                    "leg {} has a problem, fix it first: {issue}",
                    k + 1
                )));
            }
            Some(Ok(p)) => p,
        };
        let spec = &scenario.legs[k];
        let moon = |name: &str| -> Result<Moon, ProblemError> {
            plan.moons
                .iter()
                .find(|m| m.name.eq_ignore_ascii_case(name.trim()))
                .cloned()
                .ok_or_else(|| ProblemError(format!("{} has no moon '{name}'", plan.body.name)))
        };
        let previous = k
            .checked_sub(1)
            .and_then(|p| plan.legs.get(p))
            .and_then(|l| l.as_ref().ok());
        let departure = match &spec.departure {
            Endpoint::Moon(m) | Endpoint::Flyby { moon: m, .. } => Site::Moon(Box::new(moon(m)?)),
            Endpoint::Previous => match previous.and_then(|p| p.arrival_moon.as_deref()) {
                Some(m) => Site::Moon(Box::new(moon(m)?)),
                None => Site::Point {
                    r_km: planned.r0,
                    v_km_s: planned.departure_velocity,
                },
            },
            _ => Site::Point {
                r_km: planned.r0,
                v_km_s: planned.departure_velocity,
            },
        };
        let arrival = match &planned.arrival_moon {
            Some(m) => Site::Moon(Box::new(moon(m)?)),
            None => Site::Point {
                r_km: planned.rf,
                v_km_s: planned.arrival_velocity,
            },
        };
        let has_flyby = planned.departs_by_flyby || planned.arrival_flyby.is_some();
        let tour = if has_flyby {
            solve_tour(plan, None, library, &AtomicBool::new(false), &mut |_| {})
        } else {
            Vec::new()
        };
        let chosen = |index: usize| {
            tour.iter()
                .find(|r| r.index == index)
                .and_then(|r| r.best())
                .and_then(|v| v.solution.as_ref().ok())
        };
        let departure_flyby = match (planned.departs_by_flyby, previous) {
            (true, Some(prev)) => prev.arrival_flyby.as_ref().map(|site| FlybyEnd {
                moon: site.moon.clone(),
                neighbour_v_inf_km_s: chosen(prev.index).map(|s| s.vf - site.moon_velocity),
            }),
            _ => None,
        };
        let next = plan.legs.get(k + 1).and_then(|l| l.as_ref().ok());
        let arrival_flyby = planned.arrival_flyby.as_ref().map(|site| FlybyEnd {
            moon: site.moon.clone(),
            neighbour_v_inf_km_s: next
                .filter(|n| n.departs_by_flyby)
                .and_then(|n| chosen(n.index))
                .map(|s| s.v0 - site.moon_velocity),
        });
        Ok(ScanProblem {
            name: planned.name.clone(),
            body: plan.body.clone(),
            departure,
            arrival,
            prograde: spec.prograde,
            normal: spec.normal.map(Vector3::from),
            min_radius_km: spec.min_radius_km,
            departure_flyby,
            arrival_flyby,
            method: planned.method,
            options: plan.options,
            kepler: false,
        })
    }

    /// The leg of one variant at one cell, with the sites' orbit velocities.
    pub fn leg_at(
        &self,
        depart_tdb_s: f64,
        tof_s: f64,
        revs: u32,
        branch: Branch,
    ) -> (Leg, Option<Vector3<f64>>, Option<Vector3<f64>>) {
        let (r0, v_dep) = self.departure.state(depart_tdb_s);
        let (rf, v_arr) = self.arrival.state(depart_tdb_s + tof_s);
        let direction = match (self.prograde, v_dep) {
            (Some(true), _) => Direction::Prograde,
            (Some(false), _) => Direction::Retrograde,
            (None, Some(v)) if r0.cross(&v).z < 0.0 => Direction::Retrograde,
            _ => Direction::Prograde,
        };
        let normal = self
            .normal
            .or_else(|| v_dep.map(|v| r0.cross(&v)).filter(|n| n.norm() > 0.0));
        let leg = Leg {
            body: self.body.clone(),
            r0,
            rf,
            tof_s,
            revs,
            branch,
            direction,
            normal,
            min_radius_km: self.min_radius_km,
        };
        (leg, v_dep, v_arr)
    }

    /// The costs of a velocity pair at a cell (see the module documentation).
    fn costs(
        &self,
        v0: &Vector3<f64>,
        vf: &Vector3<f64>,
        v_dep: Option<Vector3<f64>>,
        v_arr: Option<Vector3<f64>>,
    ) -> Costs {
        let v_inf_dep = v_dep.filter(|_| self.departure.is_moon()).map(|v| v0 - v);
        let v_inf_arr = v_arr.filter(|_| self.arrival.is_moon()).map(|v| vf - v);
        let flyby_departure = self.departure_flyby.as_ref().and_then(|f| {
            let inf_in = f.neighbour_v_inf_km_s?;
            Some(flyby(&f.moon, &inf_in, &v_inf_dep?))
        });
        let flyby_arrival = self.arrival_flyby.as_ref().and_then(|f| {
            let inf_out = f.neighbour_v_inf_km_s?;
            Some(flyby(&f.moon, &v_inf_arr?, &inf_out))
        });
        let dep = match &self.departure_flyby {
            Some(_) => flyby_departure.as_ref().map(|f| f.dv_km_s),
            None => v_dep.map(|v| (v0 - v).norm()),
        };
        let arr = match &self.arrival_flyby {
            Some(_) => flyby_arrival.as_ref().map(|f| f.dv_km_s),
            None => v_arr.map(|v| (v - vf).norm()),
        };
        Costs {
            v0_km_s: xyz(v0),
            vf_km_s: xyz(vf),
            v_inf_departure_km_s: v_inf_dep.map(|v| v.norm()),
            v_inf_arrival_km_s: v_inf_arr.map(|v| v.norm()),
            dv_departure_km_s: dep,
            dv_arrival_km_s: arr,
            dv_total_km_s: match (dep, arr) {
                (None, None) => None,
                (a, b) => Some(a.unwrap_or(0.0) + b.unwrap_or(0.0)),
            },
            flyby_departure,
            flyby_arrival,
        }
    }
}

/// Solves one variant of one cell.
fn solve_variant(
    problem: &ScanProblem,
    depart_tdb_s: f64,
    tof_s: f64,
    (revs, branch): (u32, Branch),
    model: Option<&GuessModel>,
) -> CellVariant {
    let (leg, v_dep, v_arr) = problem.leg_at(depart_tdb_s, tof_s, revs, branch);
    let mut out = CellVariant {
        revs,
        branch,
        status: CellStatus::Error,
        converged: false,
        j2: None,
        kepler: None,
        dv_j2_minus_kepler_km_s: None,
        miss_km: None,
        iterations: 0,
        time_ms: 0.0,
        message: None,
    };
    if let Err(e) = leg.validate() {
        out.status = match e {
            LegError::Infeasible { .. } => CellStatus::NoTransfer,
            _ => CellStatus::Error,
        };
        out.message = Some(e.to_string());
        return out;
    }
    if problem.kepler
        && let Ok(k) = leg.lambert_to(&leg.rf)
    {
        out.kepler = Some(problem.costs(&k.v0, &k.vf, v_dep, v_arr));
    }
    let start = Instant::now();
    let solved = solve_with_model(&leg, problem.method, &problem.options, model);
    out.time_ms = start.elapsed().as_secs_f64() * 1e3;
    match solved {
        Err(e) => {
            out.status = CellStatus::NoTransfer;
            out.message = Some(e.to_string());
        }
        Ok(s) => {
            out.status = s.status.into();
            // An arc through the body counted converged (allow_impact) is still an impact here.
            if s.impact && out.status == CellStatus::Converged {
                out.status = CellStatus::Impact;
            }
            out.converged = s.converged;
            out.miss_km = Some(s.miss_km);
            out.iterations = s.iterations;
            out.message = s.message.clone();
            if s.converged {
                out.j2 = Some(problem.costs(&s.v0, &s.vf, v_dep, v_arr));
            }
        }
    }
    out.dv_j2_minus_kepler_km_s = match (&out.j2, &out.kepler) {
        (Some(j), Some(k)) => j.dv_total_km_s.zip(k.dv_total_km_s).map(|(a, b)| a - b),
        _ => None,
    };
    out
}

/// Solves every variant of cell `k` (grid order) of `grid`.
pub fn solve_cell(
    problem: &ScanProblem,
    grid: &ScanGrid,
    k: usize,
    model: Option<&GuessModel>,
) -> Cell {
    let never = AtomicBool::new(false);
    solve_cell_unless(problem, grid, k, model, &never).expect("not cancelled")
}

/// [`solve_cell`], given up (`None`) when `cancel` is set between two variants: a cell of many
/// (N, branch) variants can take a good part of a second, too long for a cancel to wait.
fn solve_cell_unless(
    problem: &ScanProblem,
    grid: &ScanGrid,
    k: usize,
    model: Option<&GuessModel>,
    cancel: &AtomicBool,
) -> Option<Cell> {
    let (i, j) = grid.index(k);
    let (depart_tdb_s, tof_s) = (grid.depart_tdb_s[i], grid.tof_s[j]);
    let mut variants: Vec<CellVariant> = Vec::with_capacity(grid.variants.len());
    for &v in &grid.variants {
        if cancel.load(Ordering::Relaxed) {
            return None;
        }
        variants.push(solve_variant(problem, depart_tdb_s, tof_s, v, model));
    }
    let best = variants
        .iter()
        .enumerate()
        .filter(|(_, v)| v.usable())
        .min_by(|a, b| a.1.key().total_cmp(&b.1.key()))
        .map(|(k, _)| k);
    Some(Cell {
        depart_index: i,
        tof_index: j,
        depart_tdb_s,
        tof_s,
        variants,
        best,
    })
}

/// Solves every cell of `grid` in parallel (rayon's current pool), calling `on_cell` as each
/// finishes (from the worker threads, in any order). Cells not finished when `cancel` is set
/// are skipped (a cell is given up between two of its variants); the cells solved are
/// returned in grid order.
pub fn scan(
    problem: &ScanProblem,
    grid: &ScanGrid,
    model: Option<&GuessModel>,
    cancel: &AtomicBool,
    on_cell: &(dyn Fn(&Cell) + Sync),
) -> Vec<Cell> {
    (0..grid.cells())
        .into_par_iter()
        .filter_map(|k| {
            let cell = solve_cell_unless(problem, grid, k, model, cancel)?;
            on_cell(&cell);
            Some(cell)
        })
        .collect()
}
