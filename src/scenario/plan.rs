//! From a scenario's legs to solvable [`Leg`]s: the body, the moons, each endpoint's position
//! (and orbit velocity) at its epoch, the revolution counts and branches. Every physical
//! error names its leg and field; a bad leg never stops the others (a leg that departs from a
//! bad leg's arrival fails with a message that says so).
//!
//! Conventions:
//! - a leg departs at `depart_epoch`, by default the previous leg's arrival epoch (the
//!   scenario epoch for the first), and arrives `tof` later (or at `arrive_epoch`); epochs are
//!   offsets (TDB s) from the scenario epoch or dates;
//! - `arrival = { flyby = "Europa" }` ends a leg with a flyby: the next leg departs from it
//!   (`"previous"` or `{ flyby = "Europa" }`) at the same epoch, and the flyby's Δv replaces
//!   the arrival and departure burns at the moon ([`super::flyby`]);
//! - `departure = "previous"` is the previous leg's arrival point; when that was a moon the
//!   departure is the moon at the departure epoch (which may be later: a stay at the moon);
//! - the direction is `prograde` when given, else that of the departure orbit (sign of
//!   (r0 x v)_z) when the departure has a velocity, else prograde;
//! - the transfer-plane normal (used only for 180/360-degree legs) is `normal` when given,
//!   else the departure orbit's r0 x v.
//!
//! Planning also refuses what would fail in every method for a reason known before solving,
//! so that what `check` accepts does not fail in `run` for it: settings outside the ranges
//! below, a leg whose Keplerian Lambert problem has no solution to start from, a tolerance at
//! or below the verification's error floor on a leg. [`Loaded::plan`] places each issue in
//! the file.

use super::Scenario;
use super::flyby::FlybyMoon;
use super::format::{BodySpec, BranchChoice, ElementsSpec, Endpoint, LegSpec, Revs};
use super::load::{Issue, Loaded};
use super::moons::{
    CircularOrbit, DEFAULT_MIN_FLYBY_ALTITUDE_KM, Moon, MoonOrbit, VALIDITY_YEARS, builtin_moons_at,
};
use super::time::utc_text;
use crate::Vector3;
use crate::body::{Body, BodyError};
use crate::dynamics::PropagationOptions;
use crate::kepler::elements::{Elements, from_rp_ra, mean_to_true_anomaly, state_from_elements};
use crate::kepler::{Branch, Direction, LambertError, min_tof_s};
use crate::solve::MAX_REVS;
use crate::solve::verify::error_floor_km;
use crate::solve::{Leg, LegError, Method, SolveOptions};
use std::f64::consts::TAU;

/// Upper bound of `revs = "all"` when `max_revs` is not given.
pub const DEFAULT_MAX_REVS: u32 = 10;

/// `solver.tolerance_km`, km: from 1 mm (below it the verification's own error bound is larger
/// on all but the smallest orbits; each leg is also checked against its own bound) to 1000 km
/// (beyond, a "converged" arc is no transfer to the target).
pub const TOLERANCE_KM_RANGE: (f64, f64) = (1e-6, 1e3);
/// `solver.propagation_tolerance`: the tolerances the solvers' iterations are tested at, from
/// the tightest useful one in double precision (below it rounding sets the error and steps
/// collapse) to the loosest whose sensitivities still lead the iterations to the solution.
pub const PROPAGATION_TOLERANCE_RANGE: (f64, f64) = (1e-15, 1e-6);
/// Most `solver.max_iterations`: a cap far above any method's own (sn 2000, hl 10000) that
/// still ends a leg that does not converge in minutes.
pub const MAX_ITERATIONS_LIMIT: usize = 1_000_000;
/// Largest |epoch|, s (about 317 years): up to it the rounding of a moon's phase (rate times
/// epoch) moves it by a few cm at most (Io: 2e-5 km), and by more and more beyond.
pub const MAX_EPOCH_S: f64 = 1e10;
/// A moon's period must be within this factor of the circular two-body period at its radius:
/// its positions and velocities are a circular orbit's.
pub const MOON_PERIOD_FACTOR: f64 = 2.0;

/// A leg ready to solve: one [`Leg`] per revolution count and branch.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannedLeg {
    /// Position in [`Scenario::legs`].
    pub index: usize,
    pub name: String,
    /// The leg's method, else the scenario's, else fast.
    pub method: Method,
    /// s past the scenario epoch.
    pub depart_epoch_s: f64,
    pub arrive_epoch_s: f64,
    pub tof_s: f64,
    /// Departure and arrival positions, km.
    pub r0: Vector3<f64>,
    pub rf: Vector3<f64>,
    /// Velocity of the orbit at the departure point (moon, elements, or given), km/s.
    pub departure_velocity: Option<Vector3<f64>>,
    /// Velocity of the orbit at the arrival point, km/s.
    pub arrival_velocity: Option<Vector3<f64>>,
    /// Whether the departure is the previous leg's arrival (whose solved arrival velocity then
    /// gives the departure Δv when the point has no orbit velocity of its own).
    pub departs_from_previous: bool,
    /// The moon the leg arrives at (by a rendezvous or a flyby), if any.
    pub arrival_moon: Option<String>,
    /// The flyby the leg ends with, if it does.
    pub arrival_flyby: Option<FlybySite>,
    /// Whether the leg starts where the previous one's flyby ends (no departure burn of its
    /// own: the flyby's Δv joins the two).
    pub departs_by_flyby: bool,
    /// Departure and arrival, TDB s past J2000 (for dates).
    pub depart_tdb_s: f64,
    pub arrive_tdb_s: f64,
    /// Warnings that do not stop the leg (an epoch far from a moon's elements' epoch).
    pub warnings: Vec<Issue>,
    /// One leg per (revs, branch), in order of N then branch.
    pub variants: Vec<Leg>,
    /// Revolution counts of `revs = "all"` that the tof does not allow: (N, minimum tof s).
    pub infeasible: Vec<(u32, f64)>,
}

/// Departure and arrival epochs closer than this meet at a flyby, s: what rounding leaves of
/// two dates written the same.
pub const EPOCH_MEET_S: f64 = 1e-3;

/// Where a leg ends with a flyby: the moon and its velocity at the flyby epoch.
#[derive(Clone, Debug, PartialEq)]
pub struct FlybySite {
    pub moon: FlybyMoon,
    /// The moon's velocity, km/s (body frame).
    pub moon_velocity: Vector3<f64>,
}

/// A scenario resolved against its body: what [`super::tour`] solves.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    pub body: Body,
    /// The scenario epoch, TDB s past J2000.
    pub epoch_tdb_s: f64,
    pub moons: Vec<Moon>,
    pub options: SolveOptions,
    /// One entry per leg of [`Scenario::legs`], in order.
    pub legs: Vec<Result<PlannedLeg, Issue>>,
}

impl Plan {
    /// The issues of the legs that could not be planned.
    pub fn issues(&self) -> impl Iterator<Item = &Issue> {
        self.legs.iter().filter_map(|l| l.as_ref().err())
    }

    /// The warnings of the legs that were planned.
    pub fn warnings(&self) -> impl Iterator<Item = &Issue> {
        self.legs
            .iter()
            .filter_map(|l| l.as_ref().ok())
            .flat_map(|l| l.warnings.iter())
    }
}

impl Loaded {
    /// [`Scenario::plan`] of the scenario as loaded, with the file position of every issue.
    pub fn plan(&self) -> Result<Plan, Issue> {
        let mut plan = self.scenario.plan().map_err(|i| self.locate(i))?;
        for leg in &mut plan.legs {
            match leg {
                Err(i) => *i = self.locate(i.clone()),
                Ok(p) => {
                    for w in &mut p.warnings {
                        *w = self.locate(w.clone());
                    }
                }
            }
        }
        Ok(plan)
    }
}

/// `x` as a range check's message: "must be in [lo, hi] unit, got x".
fn out_of_range(lo: f64, hi: f64, unit: &str, x: f64) -> String {
    format!(
        "must be in [{}, {}]{unit}, got {}",
        num(lo),
        num(hi),
        num(x)
    )
}

/// A number as short as it can be read back: 1e300 rather than 301 digits, 5 rather than 5.0.
fn num(x: f64) -> String {
    let s = format!("{x:?}");
    s.strip_suffix(".0")
        .map_or_else(|| s.clone(), str::to_string)
}

impl Scenario {
    /// The central body of the scenario.
    pub fn resolve_body(&self) -> Result<Body, Issue> {
        let body = match &self.body {
            BodySpec::Named(n) => Body::builtin(n),
            BodySpec::Custom(c) => Body::custom(&c.name, c.mu, c.radius, c.j2),
        };
        let body = body.map_err(|e| {
            let field = match &e {
                BodyError::Invalid { field, .. } => format!("body.{field}"),
                BodyError::Unknown { .. } => "body".to_string(),
            };
            Issue::top(&field, e.to_string())
        })?;
        Ok(body)
    }

    /// The scenario epoch, TDB s past J2000 (J2000 when the file gives none).
    pub fn epoch_tdb_s(&self) -> f64 {
        self.epoch.as_ref().map_or(0.0, |d| d.tdb_s)
    }

    /// The body's catalogue moons with this scenario's overrides and additions.
    pub fn resolve_moons(&self, body: &Body) -> Result<Vec<Moon>, Issue> {
        let epoch_tdb_s = self.epoch_tdb_s();
        let mut moons = builtin_moons_at(&body.name, epoch_tdb_s);
        for (k, spec) in self.moons.iter().enumerate() {
            let field = |f: &str| format!("moons[{k}].{f}");
            let fail = |f: &str, why: String| {
                Err(Issue::top(
                    &field(f),
                    format!("moon '{}': {why}", spec.name),
                ))
            };
            // A second table for a moon would silently override the first.
            if let Some(j) = self.moons[..k]
                .iter()
                .position(|o| o.name.trim().eq_ignore_ascii_case(spec.name.trim()))
            {
                return fail(
                    "name",
                    format!("given again (first in moons[{j}]); merge the two tables"),
                );
            }
            let existing = moons
                .iter()
                .position(|m| m.name.eq_ignore_ascii_case(&spec.name));
            let mut m = match existing {
                Some(k) => moons[k].clone(),
                None => {
                    let (Some(r), Some(p)) = (spec.radius_km, &spec.period) else {
                        return Err(Issue::top(
                            &field("radius_km"),
                            format!(
                                "'{}' is not a built-in moon of {}, so it needs radius_km and period",
                                spec.name, body.name
                            ),
                        ));
                    };
                    Moon {
                        name: spec.name.clone(),
                        body: body.name.clone(),
                        gm_km3_s2: None,
                        mean_radius_km: None,
                        min_flyby_altitude_km: DEFAULT_MIN_FLYBY_ALTITUDE_KM,
                        orbit: MoonOrbit::Circular(CircularOrbit {
                            radius_km: r,
                            period_s: p.seconds,
                            inclination_rad: 0.0,
                            raan_rad: 0.0,
                            phase_rad: 0.0,
                        }),
                        epoch_tdb_s,
                    }
                }
            };
            // Circular keys for a moon on mean elements: the circle through where its
            // elements put it at the scenario epoch.
            if spec.has_orbit_keys()
                && let MoonOrbit::MeanElements(el) = &m.orbit
            {
                let (r, v) = el.state_at_tdb(epoch_tdb_s);
                m.orbit = MoonOrbit::Circular(CircularOrbit::through(
                    &r,
                    &v,
                    el.a_km,
                    TAU / el.mean_motion_rad_s,
                ));
            }
            if let MoonOrbit::Circular(c) = &mut m.orbit {
                if let Some(r) = spec.radius_km {
                    c.radius_km = r;
                }
                if let Some(p) = &spec.period {
                    c.period_s = p.seconds;
                }
                if let Some(i) = spec.inclination_deg {
                    c.inclination_rad = i.to_radians();
                }
                if let Some(o) = spec.raan_deg {
                    c.raan_rad = o.to_radians();
                }
                if let Some(ph) = spec.phase_deg {
                    c.phase_rad = ph.to_radians();
                }
            }
            if let Some(gm) = spec.gm_km3_s2 {
                if !(gm.is_finite() && gm > 0.0) {
                    return fail("gm_km3_s2", format!("must be finite and > 0, got {gm}"));
                }
                m.gm_km3_s2 = Some(gm);
            }
            if let Some(r) = spec.mean_radius_km {
                if !(r.is_finite() && r > 0.0) {
                    return fail(
                        "mean_radius_km",
                        format!("must be finite and > 0 km, got {r}"),
                    );
                }
                m.mean_radius_km = Some(r);
            }
            if let Some(h) = spec.min_flyby_altitude_km {
                if !(h.is_finite() && h >= 0.0) {
                    return fail(
                        "min_flyby_altitude_km",
                        format!("must be finite and >= 0 km (above the moon's surface), got {h}"),
                    );
                }
                m.min_flyby_altitude_km = h;
            }
            if let MoonOrbit::Circular(c) = &m.orbit {
                if !(c.radius_km.is_finite() && c.radius_km > body.radius_km) {
                    return fail(
                        "radius_km",
                        format!(
                            "must be finite and above the body's radius {} km, got {}",
                            body.radius_km, c.radius_km
                        ),
                    );
                }
                if !(c.period_s.is_finite() && c.period_s > 0.0) {
                    return fail(
                        "period",
                        format!("must be finite and > 0 s, got {}", c.period_s),
                    );
                }
                let circular = body.period_s(c.radius_km);
                let ratio = c.period_s / circular;
                if !(1.0 / MOON_PERIOD_FACTOR..=MOON_PERIOD_FACTOR).contains(&ratio) {
                    // Blame the value the table gives (a radius override can make the catalogue
                    // period wrong).
                    let f = if spec.period.is_some() || spec.radius_km.is_none() {
                        "period"
                    } else {
                        "radius_km"
                    };
                    return fail(
                        f,
                        format!(
                            "the period {} s must be within a factor {MOON_PERIOD_FACTOR} of a \
                             circular orbit's at its radius {} km ({} s), the orbit it moves on",
                            num(c.period_s),
                            num(c.radius_km),
                            num(circular.round())
                        ),
                    );
                }
                for (f, v) in [
                    ("inclination_deg", c.inclination_rad),
                    ("raan_deg", c.raan_rad),
                    ("phase_deg", c.phase_rad),
                ] {
                    if !v.is_finite() {
                        return fail(f, format!("must be finite, got {v}"));
                    }
                }
            }
            match existing {
                Some(k) => moons[k] = m,
                None => moons.push(m),
            }
        }
        Ok(moons)
    }

    /// Solver settings of the scenario's `[solver]` table.
    pub fn solve_options(&self) -> Result<SolveOptions, Issue> {
        let mut opts = SolveOptions::default();
        if let Some(t) = self.solver.tolerance_km {
            let (lo, hi) = TOLERANCE_KM_RANGE;
            if !(lo..=hi).contains(&t) {
                return Err(Issue::top(
                    "solver.tolerance_km",
                    out_of_range(lo, hi, " km", t),
                ));
            }
            opts.tol_km = t;
        }
        if let Some(n) = self.solver.max_iterations {
            if !(1..=MAX_ITERATIONS_LIMIT).contains(&n) {
                return Err(Issue::top(
                    "solver.max_iterations",
                    format!("must be in [1, {MAX_ITERATIONS_LIMIT}], got {n}"),
                ));
            }
            opts.max_iterations = Some(n);
        }
        if let Some(t) = self.solver.propagation_tolerance {
            let (lo, hi) = PROPAGATION_TOLERANCE_RANGE;
            if !(lo..=hi).contains(&t) {
                return Err(Issue::top(
                    "solver.propagation_tolerance",
                    out_of_range(lo, hi, "", t),
                ));
            }
            opts.propagation = PropagationOptions {
                rel_tol: t,
                abs_tol: t,
                ..PropagationOptions::default()
            };
        }
        Ok(opts)
    }

    /// Resolves the body, moons, solver settings and every leg.
    pub fn plan(&self) -> Result<Plan, Issue> {
        let body = self.resolve_body()?;
        let moons = self.resolve_moons(&body)?;
        let options = self.solve_options()?;
        let default_method = self.solver.method.map_or(Method::Fast, |m| m.0);
        let times = self.leg_times();
        let mut legs: Vec<Result<PlannedLeg, Issue>> = Vec::with_capacity(self.legs.len());
        for (k, spec) in self.legs.iter().enumerate() {
            let ctx = LegContext {
                body: &body,
                moons: &moons,
                tol_km: options.tol_km,
                epoch_tdb_s: self.epoch_tdb_s(),
                spec,
                index: k,
                file_index: self.file_index(k),
                times: times[k].clone(),
                previous: if k == 0 {
                    None
                } else {
                    Some((&legs[k - 1], self.file_index(k - 1)))
                },
                default_method,
            };
            let planned = ctx.plan();
            legs.push(planned);
        }
        Ok(Plan {
            body,
            epoch_tdb_s: self.epoch_tdb_s(),
            moons,
            options,
            legs,
        })
    }

    /// Each leg's departure epoch and tof, s. They chain (a leg departs by default at the
    /// previous leg's arrival epoch) whether or not the legs are physically valid, so that
    /// one bad endpoint does not hide the problems of the legs after it.
    fn leg_times(&self) -> Vec<Result<(f64, f64), Issue>> {
        let mut out: Vec<Result<(f64, f64), Issue>> = Vec::with_capacity(self.legs.len());
        let epoch = self.epoch_tdb_s();
        for (k, spec) in self.legs.iter().enumerate() {
            let fi = self.file_index(k);
            let issue = |field: &str, m: String| Issue::leg(fi, &spec.name, field, m);
            let depart = match spec.depart_epoch.as_ref().map(|d| d.offset_s(epoch)) {
                Some(d) if d.abs() <= MAX_EPOCH_S => Ok(d),
                Some(d) => Err(issue("depart_epoch", epoch_range(d))),
                None if fi == 0 => Ok(0.0),
                None if k > 0 && self.file_index(k - 1) + 1 == fi => match &out[k - 1] {
                    Ok((d, t)) => Ok(d + t),
                    Err(_) => Err(issue(
                        "depart_epoch",
                        format!(
                            "leg {fi}'s arrival epoch, this leg's default departure epoch, is unknown \
                             (its times have a problem); give depart_epoch"
                        ),
                    )),
                },
                None => Err(issue(
                    "depart_epoch",
                    format!(
                        "leg {fi} could not be read, so its arrival epoch, this leg's default \
                         departure epoch, is unknown; give depart_epoch"
                    ),
                )),
            };
            let times = depart.and_then(|d| {
                let tof = match (&spec.tof, &spec.arrive_epoch) {
                    (Some(_), Some(_)) => {
                        return Err(issue("tof", "give tof or arrive_epoch, not both".into()));
                    }
                    (None, None) => {
                        return Err(issue(
                            "tof",
                            "missing: give tof (\"3.5 d\", seconds) or arrive_epoch".into(),
                        ));
                    }
                    (Some(t), None) => t.seconds,
                    (None, Some(a)) => a.offset_s(epoch) - d,
                };
                if !(tof.is_finite() && tof > 0.0) {
                    let field = if spec.tof.is_some() {
                        "tof"
                    } else {
                        "arrive_epoch"
                    };
                    return Err(issue(
                        field,
                        format!(
                            "the time of flight must be finite and > 0 s, got {} s",
                            num(tof)
                        ),
                    ));
                }
                let arrive = d + tof;
                if arrive.abs() > MAX_EPOCH_S {
                    let field = if spec.arrive_epoch.is_some() {
                        "arrive_epoch"
                    } else {
                        "tof"
                    };
                    return Err(issue(
                        field,
                        format!("the arrival epoch {}", epoch_range(arrive)),
                    ));
                }
                Ok((d, tof))
            });
            out.push(times);
        }
        out
    }

    /// Position among the file's `[[legs]]` tables of `legs[k]` (rejected legs count).
    pub fn file_index(&self, k: usize) -> usize {
        let mut valid = 0;
        for index in 0.. {
            if self.rejected.iter().any(|r| r.index == index) {
                continue;
            }
            if valid == k {
                return index;
            }
            valid += 1;
        }
        unreachable!()
    }
}

/// Why epoch `t` (s) is refused.
fn epoch_range(t: f64) -> String {
    format!(
        "must be finite and within ±{MAX_EPOCH_S:e} s (about 317 years) of the scenario epoch, \
         where the moons' positions keep their precision, got {} s",
        num(t)
    )
}

struct LegContext<'a> {
    body: &'a Body,
    moons: &'a [Moon],
    /// The scenario's convergence tolerance, km.
    tol_km: f64,
    /// The scenario epoch, TDB s past J2000.
    epoch_tdb_s: f64,
    spec: &'a LegSpec,
    index: usize,
    file_index: usize,
    /// (departure epoch, tof), s.
    times: Result<(f64, f64), Issue>,
    previous: Option<(&'a Result<PlannedLeg, Issue>, usize)>,
    default_method: Method,
}

/// A position and the velocity of the orbit there, if known.
type Point = (Vector3<f64>, Option<Vector3<f64>>);

impl LegContext<'_> {
    fn issue(&self, field: &str, message: impl Into<String>) -> Issue {
        Issue::leg(self.file_index, &self.spec.name, field, message)
    }

    fn previous(&self, field: &str) -> Result<&PlannedLeg, Issue> {
        match self.previous {
            // The first leg that loaded is not the file's first when those before it did not.
            None if self.file_index > 0 => Err(self.issue(
                field,
                format!(
                    "the previous leg (leg {}) could not be read",
                    self.file_index
                ),
            )),
            None => Err(self.issue(field, "the first leg has no previous leg")),
            Some((_, fi)) if fi + 1 != self.file_index => Err(self.issue(
                field,
                format!(
                    "the previous leg (leg {}) could not be read",
                    self.file_index
                ),
            )),
            Some((Err(_), fi)) => Err(self.issue(
                field,
                format!(
                    "the previous leg (leg {}) has a problem; fix it first",
                    fi + 1
                ),
            )),
            Some((Ok(p), _)) => Ok(p),
        }
    }

    fn plan(&self) -> Result<PlannedLeg, Issue> {
        let spec = self.spec;
        let (depart_epoch_s, tof_s) = self.times.clone()?;
        let arrive_epoch_s = depart_epoch_s + tof_s;

        let departs_from_previous =
            matches!(spec.departure, Endpoint::Previous | Endpoint::Flyby { .. });
        let mut departs_by_flyby = false;
        let mut warnings = Vec::new();
        let (r0, v_dep) = if departs_from_previous {
            let flyby_field = matches!(spec.departure, Endpoint::Flyby { .. });
            let prev = self.previous(if flyby_field {
                "departure.flyby"
            } else {
                "departure"
            })?;
            if let Endpoint::Flyby {
                moon,
                min_altitude_km,
            } = &spec.departure
            {
                let m = self.moon(moon, "departure.flyby")?;
                if prev.arrival_flyby.as_ref().map(|f| f.moon.name.as_str()) != Some(&m.name) {
                    return Err(self.issue(
                        "departure.flyby",
                        format!(
                            "a flyby departure continues the previous leg's flyby: that leg must \
                             arrive with {{ flyby = \"{}\" }}",
                            m.name
                        ),
                    ));
                }
                if min_altitude_km.is_some() {
                    return Err(self.issue(
                        "departure.min_altitude_km",
                        "give the flyby's min_altitude_km on the previous leg's arrival",
                    ));
                }
            }
            departs_by_flyby = prev.arrival_flyby.is_some();
            match &prev.arrival_moon {
                Some(name) if departs_by_flyby => {
                    // A flyby has no stay: both legs meet at the moon at one epoch.
                    if (depart_epoch_s - prev.arrive_epoch_s).abs() > EPOCH_MEET_S {
                        return Err(self.issue(
                            "depart_epoch",
                            format!(
                                "the flyby of {name} joins two legs at one epoch: the previous \
                                 leg arrives at {} ({} s past the scenario epoch), this one \
                                 departs at {} ({} s); drop depart_epoch or make them meet",
                                utc_text(self.epoch_tdb_s + prev.arrive_epoch_s),
                                num(prev.arrive_epoch_s),
                                utc_text(self.epoch_tdb_s + depart_epoch_s),
                                num(depart_epoch_s)
                            ),
                        ));
                    }
                    (prev.rf, prev.arrival_velocity)
                }
                Some(name) => {
                    if depart_epoch_s < prev.arrive_epoch_s {
                        return Err(self.issue(
                            "depart_epoch",
                            format!(
                                "{depart_epoch_s} s is before the previous leg's arrival at {name} ({} s)",
                                prev.arrive_epoch_s
                            ),
                        ));
                    }
                    let m = self.moon(name, "departure.moon")?;
                    self.validity(m, depart_epoch_s, "departure", &mut warnings);
                    let (r, v) = m.state_at(depart_epoch_s);
                    (r, Some(v))
                }
                None => {
                    if depart_epoch_s != prev.arrive_epoch_s {
                        return Err(self.issue(
                            "depart_epoch",
                            format!(
                                "a departure from the previous arrival point must leave at its arrival epoch {} s (only a moon can be waited at), got {depart_epoch_s} s",
                                prev.arrive_epoch_s
                            ),
                        ));
                    }
                    (prev.rf, prev.arrival_velocity)
                }
            }
        } else {
            if let Some((Ok(prev), fi)) = self.previous
                && fi + 1 == self.file_index
                && let Some(f) = &prev.arrival_flyby
            {
                return Err(self.issue(
                    "departure",
                    format!(
                        "the previous leg ends with a flyby of {}: this leg departs from it, as \
                         \"previous\" or {{ flyby = \"{}\" }}",
                        f.moon.name, f.moon.name
                    ),
                ));
            }
            self.point(&spec.departure, "departure", depart_epoch_s, &mut warnings)?
        };
        if spec.arrival == Endpoint::Previous {
            return Err(self.issue("arrival", "\"previous\" is only allowed as a departure"));
        }
        let (rf, v_arr) = self.point(&spec.arrival, "arrival", arrive_epoch_s, &mut warnings)?;
        let arrival_moon = match &spec.arrival {
            Endpoint::Moon(m) => Some(self.moon(m, "arrival.moon")?.name.clone()),
            Endpoint::Flyby { moon, .. } => Some(self.moon(moon, "arrival.flyby")?.name.clone()),
            _ => None,
        };
        let arrival_flyby = match &spec.arrival {
            Endpoint::Flyby {
                moon,
                min_altitude_km,
            } => Some(FlybySite {
                moon: self.flyby_moon(moon, *min_altitude_km)?,
                moon_velocity: v_arr.unwrap_or_default(),
            }),
            _ => None,
        };

        let direction = match (spec.prograde, v_dep) {
            (Some(true), _) => Direction::Prograde,
            (Some(false), _) => Direction::Retrograde,
            (None, Some(v)) if r0.cross(&v).z < 0.0 => Direction::Retrograde,
            _ => Direction::Prograde,
        };
        let normal = match (spec.normal, v_dep) {
            (Some(n), _) => Some(Vector3::from(n)),
            (None, Some(v)) => Some(r0.cross(&v)).filter(|n| n.norm() > 0.0),
            _ => None,
        };
        let min_radius_km = spec.min_radius_km;
        let leg_for = |revs: u32, branch: Branch| Leg {
            body: self.body.clone(),
            r0,
            rf,
            tof_s,
            revs,
            branch,
            direction,
            normal,
            min_radius_km,
        };
        let branches = |revs: u32| -> Vec<Branch> {
            if revs == 0 {
                return vec![Branch::Single];
            }
            match spec.branch.unwrap_or(BranchChoice::Both) {
                BranchChoice::Left => vec![Branch::Left],
                BranchChoice::Right => vec![Branch::Right],
                BranchChoice::Both => vec![Branch::Left, Branch::Right],
            }
        };
        let mut variants = Vec::new();
        let mut infeasible = Vec::new();
        match spec.revs {
            Revs::Count(n) => {
                for b in branches(n) {
                    let leg = leg_for(n, b);
                    leg.validate().map_err(|e| self.leg_error(e))?;
                    variants.push(leg);
                }
            }
            Revs::All => {
                let max = spec.max_revs.unwrap_or(DEFAULT_MAX_REVS);
                if max > MAX_REVS {
                    return Err(
                        self.issue("max_revs", format!("must be at most {MAX_REVS}, got {max}"))
                    );
                }
                for n in 0..=max {
                    let probe = leg_for(n, branches(n)[0]);
                    match probe.validate() {
                        Ok(()) => variants.extend(branches(n).into_iter().map(|b| leg_for(n, b))),
                        Err(LegError::Infeasible { min_tof_s, .. }) => {
                            infeasible.push((n, min_tof_s))
                        }
                        Err(e) => return Err(self.leg_error(e)),
                    }
                }
                if variants.is_empty() {
                    let min0 =
                        min_tof_s(self.body.mu_km3_s2, &r0, &rf, 0, direction, normal.as_ref())
                            .unwrap_or(f64::NAN);
                    return Err(self.issue(
                        "tof",
                        format!("no revolution count 0..={max} fits in {tof_s} s (the 0-revolution minimum is {min0} s)"),
                    ));
                }
            }
        }
        self.solvable(&variants)?;
        Ok(PlannedLeg {
            index: self.index,
            name: spec.name.clone(),
            method: spec.method.map_or(self.default_method, |m| m.0),
            depart_epoch_s,
            arrive_epoch_s,
            tof_s,
            r0,
            rf,
            departure_velocity: v_dep,
            arrival_velocity: v_arr,
            departs_from_previous,
            arrival_moon,
            arrival_flyby,
            departs_by_flyby,
            depart_tdb_s: self.epoch_tdb_s + depart_epoch_s,
            arrive_tdb_s: self.epoch_tdb_s + arrive_epoch_s,
            warnings,
            variants,
            infeasible,
        })
    }

    /// Ok when at least one variant can be solved (as `run` counts a leg solved when one of
    /// its variants is), else the first variant's reason: no Keplerian solution to start
    /// from, or a tolerance below the verification's own error bound on the leg, which every
    /// method would fail on.
    fn solvable(&self, variants: &[Leg]) -> Result<(), Issue> {
        let mut first = None;
        for leg in variants {
            match self.solvable_variant(leg) {
                Ok(()) => return Ok(()),
                Err(i) => {
                    first.get_or_insert(i);
                }
            }
        }
        first.map_or(Ok(()), Err)
    }

    fn solvable_variant(&self, leg: &Leg) -> Result<(), Issue> {
        leg.lambert_to(&leg.rf).map_err(|e| match e {
            LambertError::NoConvergence { .. } => self.issue(
                "tof",
                format!(
                    "the Keplerian Lambert problem of this leg (N = {}, {}) has no solution for \
                     the solvers to start from: {e}",
                    leg.revs, leg.branch
                ),
            ),
            other => self.leg_error(leg.lambert_error(other)),
        })?;
        // Every verification's error bound is at least this floor (whatever the arc), so
        // that a tolerance at or below it fails in every method.
        let floor = error_floor_km(leg);
        if self.tol_km <= floor {
            return Err(self.issue(
                "solver.tolerance_km",
                format!(
                    "{} km is below what a solution of this leg (N = {}, {}) can be verified to: \
                     the verification's own error bound is at least {floor:.2e} km on it; give \
                     a larger tolerance",
                    num(self.tol_km),
                    leg.revs,
                    leg.branch
                ),
            ));
        }
        Ok(())
    }

    /// A [`LegError`] with the scenario's field names.
    fn leg_error(&self, e: LegError) -> Issue {
        let field = match &e {
            LegError::Invalid { field, .. } | LegError::Kepler { field, .. } => match *field {
                "r0" => "departure",
                "rf" => "arrival",
                "tof" | "tof_s" => "tof",
                f => f,
            },
            LegError::Infeasible { .. } => "revs",
            LegError::DegeneratePlane { .. } => "normal",
        };
        // The solver's text names its own field ("field rf: ..."): the issue names the
        // scenario's instead.
        let message = e.to_string();
        let message = message
            .strip_prefix("field ")
            .and_then(|m| m.split_once(": "))
            .map_or_else(|| message.clone(), |(_, m)| m.to_string());
        self.issue(field, message)
    }

    /// A warning when a moon on mean elements is used further than their validity from their
    /// epoch.
    fn validity(&self, m: &Moon, epoch_s: f64, field: &str, warnings: &mut Vec<Issue>) {
        if let MoonOrbit::MeanElements(el) = &m.orbit {
            let years = el.years_from_epoch(self.epoch_tdb_s + epoch_s);
            if years.abs() > VALIDITY_YEARS {
                warnings.push(self.issue(
                    field,
                    format!(
                        "{} at {} is {:.0} years from its mean elements' epoch ({}); they are \
                         trusted to {VALIDITY_YEARS} years (the tables state no span), so its \
                         position is only indicative",
                        m.name,
                        utc_text(self.epoch_tdb_s + epoch_s),
                        years.abs(),
                        el.source
                    ),
                ));
            }
        }
    }

    /// The moon of an arrival flyby, with its mass, size and lowest altitude.
    fn flyby_moon(&self, name: &str, min_altitude_km: Option<f64>) -> Result<FlybyMoon, Issue> {
        let m = self.moon(name, "arrival.flyby")?;
        let (Some(gm), Some(radius)) = (m.gm_km3_s2, m.mean_radius_km) else {
            return Err(self.issue(
                "arrival.flyby",
                format!(
                    "a flyby needs the moon's mass and size: give gm_km3_s2 and mean_radius_km \
                     for {} in its [[moons]] table",
                    m.name
                ),
            ));
        };
        let min_altitude_km = min_altitude_km.unwrap_or(m.min_flyby_altitude_km);
        if !(min_altitude_km.is_finite() && min_altitude_km >= 0.0) {
            return Err(self.issue(
                "arrival.min_altitude_km",
                format!(
                    "must be finite and >= 0 km (above {}'s surface), got {}",
                    m.name,
                    num(min_altitude_km)
                ),
            ));
        }
        Ok(FlybyMoon {
            name: m.name.clone(),
            gm_km3_s2: gm,
            mean_radius_km: radius,
            min_altitude_km,
        })
    }

    fn moon(&self, name: &str, field: &str) -> Result<&Moon, Issue> {
        self.moons
            .iter()
            .find(|m| m.name.eq_ignore_ascii_case(name.trim()))
            .ok_or_else(|| {
                let known: Vec<&str> = self.moons.iter().map(|m| m.name.as_str()).collect();
                self.issue(
                    field,
                    format!(
                        "{} has no moon '{name}'; its moons: {}",
                        self.body.name,
                        if known.is_empty() {
                            "none (add one in [[moons]])".to_string()
                        } else {
                            known.join(", ")
                        }
                    ),
                )
            })
    }

    /// The position (and orbit velocity) of an endpoint at `epoch_s`.
    fn point(
        &self,
        e: &Endpoint,
        field: &str,
        epoch_s: f64,
        warnings: &mut Vec<Issue>,
    ) -> Result<Point, Issue> {
        let (r, v) = match e {
            Endpoint::Previous => unreachable!("handled by the caller"),
            Endpoint::Moon(name) | Endpoint::Flyby { moon: name, .. } => {
                let sub = if matches!(e, Endpoint::Moon(_)) {
                    "moon"
                } else {
                    "flyby"
                };
                let m = self.moon(name, &format!("{field}.{sub}"))?;
                self.validity(m, epoch_s, field, warnings);
                let (r, v) = m.state_at(epoch_s);
                (r, Some(v))
            }
            Endpoint::Position { position, velocity } => {
                let r = Vector3::from(*position);
                if !r.iter().all(|c| c.is_finite()) {
                    return Err(self.issue(
                        &format!("{field}.position"),
                        format!("must be three finite numbers (km), got {position:?}"),
                    ));
                }
                if let Some(v) = velocity
                    && !v.iter().all(|c| c.is_finite())
                {
                    return Err(self.issue(
                        &format!("{field}.velocity"),
                        format!("must be three finite numbers (km/s), got {v:?}"),
                    ));
                }
                (r, velocity.map(Vector3::from))
            }
            Endpoint::Elements(el) => {
                let (r, v) = self.elements_state(el, field)?;
                (r, Some(v))
            }
        };
        let n = r.norm();
        if n <= self.body.radius_km {
            let sub = match e {
                Endpoint::Position { .. } => format!("{field}.position"),
                Endpoint::Moon(_) => format!("{field}.moon"),
                Endpoint::Flyby { .. } => format!("{field}.flyby"),
                _ => field.to_string(),
            };
            return Err(self.issue(
                &sub,
                format!(
                    "the point [{}, {}, {}] km is inside {} (|r| = {n} km <= R = {} km)",
                    r.x, r.y, r.z, self.body.name, self.body.radius_km
                ),
            ));
        }
        Ok((r, v))
    }

    fn elements_state(
        &self,
        el: &ElementsSpec,
        field: &str,
    ) -> Result<(Vector3<f64>, Vector3<f64>), Issue> {
        let f = |k: &str| format!("{field}.{k}");
        let (a, e) = match (el.a, el.e, el.rp, el.ra) {
            (Some(a), Some(e), None, None) => (a, e),
            (None, None, Some(rp), Some(ra)) => {
                if !(rp.is_finite() && ra.is_finite() && rp > 0.0 && ra >= rp) {
                    return Err(self.issue(
                        &f("rp"),
                        format!("need 0 < rp <= ra (km), got rp = {rp}, ra = {ra}"),
                    ));
                }
                from_rp_ra(rp, ra)
            }
            _ => {
                return Err(self.issue(
                    &f("a"),
                    "give the orbit's size and shape as a and e, or as rp and ra (km)",
                ));
            }
        };
        if !(a.is_finite() && a > 0.0) {
            return Err(self.issue(&f("a"), format!("must be finite and > 0 km, got {a}")));
        }
        if !(e.is_finite() && (0.0..1.0).contains(&e)) {
            return Err(self.issue(
                &f("e"),
                format!("must be in [0, 1) (closed orbits), got {e}"),
            ));
        }
        let nu = match (el.nu, el.m) {
            (Some(_), Some(_)) => {
                return Err(self.issue(
                    &f("nu"),
                    "give the true anomaly nu or the mean anomaly m, not both",
                ));
            }
            (Some(nu), None) => nu.to_radians(),
            (None, Some(m)) => mean_to_true_anomaly(m.to_radians(), e)
                .map_err(|err| self.issue(&f("m"), err.to_string()))?,
            (None, None) => 0.0,
        };
        let elements = Elements {
            a_km: a,
            e,
            i_rad: el.i.to_radians(),
            raan_rad: el.raan.to_radians(),
            argp_rad: el.argp.to_radians(),
            nu_rad: nu,
        };
        state_from_elements(self.body.mu_km3_s2, &elements)
            .map_err(|err| self.issue(field, err.to_string()))
    }
}
