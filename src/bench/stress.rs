//! The stress cases behind `j2lambert bench --stress` (Yang et al. 2022, Sec. V.C, Fig. 13):
//! legs whose transfer angle is exactly 180 or 360 deg (plus N revolutions), so that r0 and rf
//! are anti-parallel or parallel, the Keplerian transfer plane is undefined, and the leg
//! carries the departure orbit's normal ([`Leg::normal`]).
//!
//! Construction (case k of N at angle A, from its own random stream, see [`stress_index`]):
//! 1. An orbit [r0, v] is drawn in the model's [`SampleRanges`] exactly as the per-N cases are
//!    ([`draw_orbit`]), and tof0 is the Keplerian time for it to sweep A from r0 (true anomaly
//!    nu0 to nu0 + 180 deg, or one period) plus N periods.
//! 2. Under J2 the orbit does not come back onto the line of r0: the arrival is off it by the
//!    J2 drift (a few to thousands of km), partly out of the orbit plane. The in-plane part is
//!    removed by adjusting tof; the out-of-plane part cannot be removed by a small change of
//!    v, because at exactly 180 or 360 deg the two-body arrival does not depend on turning the
//!    orbit plane about r0 (d rf / d v0 is singular there; only J2 acts in that direction).
//!    So the orbit is turned about r0 by an angle phi near 0 at which J2 brings it back onto
//!    the line: a scan outward from phi = 0 in steps of [`SCAN_STEP_DEG`], alternately to
//!    either side, for the first sign change of the out-of-plane arrival component (tof0
//!    kept), then Newton on (tof, phi) from the secant root until the
//!    arrival is within [`KNOWN_MISS_KM`] of the line (the tof derivative is the arrival
//!    velocity, the phi one a forward difference).
//! 3. rf is put exactly on the line of r0 at the arrival's radius (rf = -|r_f| r̂0 at 180 deg,
//!    +|r_f| r̂0 at 360 deg), the leg's normal is the turned orbit's unit angular momentum, its
//!    direction the sign of h_z, and for N >= 1 its branch the Keplerian branch (computed with
//!    the normal) closest to the turned orbit's velocity. That velocity v0_true reaches rf to
//!    within [`KNOWN_MISS_KM`]: every leg has a known J2 solution, as the per-N cases do, so a
//!    method that does not converge has failed on a solvable leg.
//!
//! Why not simply move the J2 arrival of the drawn orbit onto the line and keep the drawn
//! orbit's normal: such a leg has no known solution, and often none near the drawn orbit (the
//! out-of-plane drift needs the plane turned by tens of degrees, see step 2). Newton from the
//! drawn orbit's own velocity (an oracle start) converged on 8 of 18 such legs sampled at
//! 180 deg (N = 0, 1, 5), to solutions 0.1-7 km/s away with planes turned by up to 45 deg.
//! Convergence ratios on such legs would mix the solvers' failures with legs that cannot be
//! solved.
//!
//! What the construction changes in the orbit distribution: only the plane (rp, ra and the
//! position are the drawn ones). The planes where J2 motion returns exactly onto the line
//! cluster near polar and near equatorial (where J2 keeps the motion in its plane): on
//! Jupiter's box 31-45 % of the turned orbits have i within 10 deg of 90 deg (11 % for the
//! drawn, uniform i) and 31-36 % within 20 deg of 0 or 180 deg (22 %), measured on 200 cases
//! per angle at N = 0 and 5. |phi| over the 2200 cases of the default run: median 18 deg, 90 %
//! below 40 deg, at most 49 deg. A model whose inclination box is narrower than [0, pi] may see
//! turned orbits outside it.
//!
//! What to expect at 360 deg: the only Keplerian conic from r0 to a point on the same ray at
//! another radius after a whole number of turns is rectilinear
//! ([`crate::kepler::lambert`]), so the Keplerian start of every method is a radial velocity
//! whose arc falls through the centre, and the first propagation fails (the step size
//! collapses). The legs are solvable (v0_true), the methods are not built to get there: the
//! rows report it as it is. The rare "converged" solutions there are other solutions, 9-19
//! km/s from v0_true, most of them arcs through the planet (the rows' impact ratio).
//!
//! Statistics are those of the per-N rows ([`summarize`]), one set per angle, plus the ratio of
//! cases where the method converged to the case's own solution (|v0 - v0_true| below
//! [`KNOWN_V0_KM_S`]) and the ratio of cases where it converged to an arc through the body.
//! A case's propagation-equivalent reference is one plain J2 propagation from v0_true.

use super::{Case, CaseResult, Cases, PAPER, Row, run_case, summarize};
use crate::Vector3;
use crate::body::Body;
use crate::dynamics::{PropagationOptions, State, propagate};
use crate::kepler::{
    Branch, Transfer, elements_from_state, solve_lambert_branch, true_to_mean_anomaly,
};
use crate::learn::igg::GuessModel;
use crate::learn::ranges::SampleRanges;
use crate::learn::samples::{direction_of, draw_orbit};
use crate::rng::Rng;
use crate::solve::{Leg, Method, branches_for};
use nalgebra::{Matrix2, Vector2};
use std::f64::consts::{PI, TAU};

/// Cases per revolution count and angle of `bench --stress` unless `--cases-per-rev` is given
/// (the paper's 100 Monte Carlo tests per revolution and case).
pub const DEFAULT_CASES_PER_REV: usize = 100;
/// Step of the scan for the plane turn, deg.
pub const SCAN_STEP_DEG: f64 = 15.0;
/// The known solution's arrival is at most this far from the line of r0 (and from rf), km.
pub const KNOWN_MISS_KM: f64 = 1e-5;
/// A converged v0 within this of v0_true counts as the case's own solution, km/s. At these
/// angles d rf / d v0 is nearly singular, so the same solution, met to the tolerance, can lie
/// up to ~1 m/s from v0_true (measured at N = 10); the other solutions the methods found lay
/// 12 km/s and more away.
pub const KNOWN_V0_KM_S: f64 = 0.1;
/// Newton iterations of step 2 before the draw is given up and redrawn.
const TURN_NEWTON_CAP: usize = 30;
/// Forward-difference step in the plane turn, rad.
const TURN_FD_RAD: f64 = 1e-6;

/// The two stress transfer angles.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum StressAngle {
    /// r0 and rf anti-parallel: half a turn plus N revolutions.
    Deg180,
    /// r0 and rf parallel: a whole turn plus N revolutions.
    Deg360,
}

impl StressAngle {
    /// Both angles, in display order.
    pub const ALL: [StressAngle; 2] = [StressAngle::Deg180, StressAngle::Deg360];

    /// The angle in degrees (the `angle_deg` of a row).
    pub fn degrees(self) -> u32 {
        match self {
            StressAngle::Deg180 => 180,
            StressAngle::Deg360 => 360,
        }
    }

    /// +1 when rf lies along r0, -1 when opposite.
    fn side(self) -> f64 {
        match self {
            StressAngle::Deg180 => -1.0,
            StressAngle::Deg360 => 1.0,
        }
    }

    fn code(self) -> u64 {
        match self {
            StressAngle::Deg180 => 1,
            StressAngle::Deg360 => 2,
        }
    }
}

/// One stress leg with its known solution.
#[derive(Clone, Debug, PartialEq)]
pub struct StressCase {
    pub angle: StressAngle,
    /// The leg (with its normal), the known solution v0_true, the Keplerian solution of the
    /// leg's branch and the orbit's Keplerian period.
    pub case: Case,
    /// The turn of the drawn orbit's plane about r0, rad (step 2 of the module documentation).
    pub turn_rad: f64,
    /// tof minus the Keplerian tof0 of the drawn orbit, s.
    pub tof_shift_s: f64,
}

/// The stream index of case `k` of revolution count `revs` at `angle`: apart from the per-N
/// cases ([`super::case_index`], top bits 0) and the Monte Carlo legs ([`super::case_mc`], top
/// 24 bits set).
pub fn stress_index(angle: StressAngle, revs: u32, k: usize) -> u64 {
    (0xA5u64 << 56) | (angle.code() << 48) | (((revs as u64) & 0xFFFF) << 32) | (k as u64)
}

/// Rotation of `v` about the unit vector `u` by `phi` (Rodrigues).
fn turned(v: &Vector3<f64>, u: &Vector3<f64>, phi: f64) -> Vector3<f64> {
    let (s, c) = phi.sin_cos();
    v * c + u.cross(v) * s + u * (u.dot(v) * (1.0 - c))
}

/// Draws one stress case (see the module documentation), redrawing from the same stream when
/// a step fails (no plane turn found, Newton not converged, leg not valid).
pub fn draw_stress_case(
    rng: &mut Rng,
    body: &Body,
    ranges: &SampleRanges,
    angle: StressAngle,
    revs: u32,
) -> StressCase {
    loop {
        if let Some(c) = try_stress_case(rng, body, ranges, angle, revs) {
            return c;
        }
    }
}

fn try_stress_case(
    rng: &mut Rng,
    body: &Body,
    ranges: &SampleRanges,
    angle: StressAngle,
    revs: u32,
) -> Option<StressCase> {
    let opts = PropagationOptions::default();
    let (s0, period_s) = draw_orbit(body, ranges, rng);
    let el = elements_from_state(body.mu_km3_s2, &s0.r, &s0.v).ok()?;
    let sweep_s = match angle {
        StressAngle::Deg180 => {
            let m0 = true_to_mean_anomaly(el.nu_rad, el.e).ok()?;
            let m1 = true_to_mean_anomaly(el.nu_rad + PI, el.e).ok()?;
            (m1 - m0).rem_euclid(TAU) / TAU * period_s
        }
        StressAngle::Deg360 => period_s,
    };
    let tof0 = sweep_s + revs as f64 * period_s;
    let r0 = s0.r;
    let u = r0 / r0.norm();
    let h0 = r0.cross(&s0.v);
    let n0 = h0 / h0.norm();
    let t0 = n0.cross(&u);
    let arrival = |phi: f64, tof: f64| {
        propagate(body, &State::new(r0, turned(&s0.v, &u, phi)), tof, &opts)
            .ok()
            .filter(|p| {
                p.state
                    .r
                    .iter()
                    .chain(p.state.v.iter())
                    .all(|c| c.is_finite())
            })
    };
    // The out-of-plane arrival component of the orbit turned by phi, at tof0.
    let out_of_plane = |phi: f64| arrival(phi, tof0).map(|p| p.state.r.dot(&turned(&n0, &u, phi)));

    // Scan outward from the drawn plane for a sign change; start Newton at the secant root.
    let step = SCAN_STEP_DEG.to_radians();
    let g0 = out_of_plane(0.0)?;
    let mut last = [g0, g0];
    let mut phi_start = None;
    'scan: for k in 1..=(PI / step).ceil() as i32 {
        for (i, sign) in [1.0, -1.0].into_iter().enumerate() {
            let phi = sign * k as f64 * step;
            let g = out_of_plane(phi)?;
            if (g > 0.0) != (last[i] > 0.0) {
                let a = phi - sign * step;
                phi_start = Some(a + (phi - a) * last[i] / (last[i] - g));
                break 'scan;
            }
            last[i] = g;
        }
    }
    let phi_start = phi_start?;

    // Newton on (tof, phi): the arrival's two components across the line of r0 vanish.
    let across = |r: &Vector3<f64>| Vector2::new(r.dot(&t0), r.dot(&n0));
    let (mut tof, mut phi) = (tof0, phi_start);
    let mut known = None;
    for _ in 0..TURN_NEWTON_CAP {
        let p = arrival(phi, tof)?;
        let e = across(&p.state.r);
        if e.norm() < KNOWN_MISS_KM && p.state.r.dot(&u) * angle.side() > 0.0 {
            known = Some(p.state.r);
            break;
        }
        let ph = arrival(phi + TURN_FD_RAD, tof)?;
        let jac =
            Matrix2::from_columns(&[across(&p.state.v), (across(&ph.state.r) - e) / TURN_FD_RAD]);
        let d = jac.lu().solve(&(-e))?;
        if !d.iter().all(|c| c.is_finite()) {
            return None;
        }
        tof += d[0].clamp(-0.05 * period_s, 0.05 * period_s);
        phi += d[1].clamp(-step, step);
    }
    let r_end = known?;

    let v0_true = turned(&s0.v, &u, phi);
    let rf = u * (angle.side() * r_end.norm());
    let h = r0.cross(&v0_true);
    let normal = h / h.norm();
    let direction = direction_of(&State::new(r0, v0_true));
    let (branch, v0_kepler) = branches_for(revs)
        .iter()
        .filter_map(|&b| {
            solve_lambert_branch(
                body.mu_km3_s2,
                &Transfer::new(r0, rf, tof, revs, b, direction).with_normal(Some(normal)),
            )
            .ok()
            .map(|s| (b, s.v0))
        })
        .min_by(|x, y| (x.1 - v0_true).norm().total_cmp(&(y.1 - v0_true).norm()))?;
    debug_assert!(revs != 0 || branch == Branch::Single);
    let leg = Leg {
        body: body.clone(),
        r0,
        rf,
        tof_s: tof,
        revs,
        branch,
        direction,
        normal: Some(normal),
        min_radius_km: None,
    };
    leg.validate().ok()?;
    Some(StressCase {
        angle,
        case: Case {
            leg,
            v0_true,
            v0_kepler,
            period_s,
        },
        turn_rad: phi,
        tof_shift_s: tof - tof0,
    })
}

/// Case `k` of revolution count `revs` at `angle` of the run seeded with `seed`.
pub fn stress_case_at(
    body: &Body,
    ranges: &SampleRanges,
    angle: StressAngle,
    revs: u32,
    seed: u64,
    k: usize,
) -> StressCase {
    draw_stress_case(
        &mut Rng::stream(seed, stress_index(angle, revs, k)),
        body,
        ranges,
        angle,
        revs,
    )
}

/// One stress row: the per-N statistics of one method at one angle and revolution count, and
/// two ratios over the cases (the `stress_rows` of `bench --stress --json`).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct StressRow {
    pub angle_deg: u32,
    #[serde(flatten)]
    pub row: Row,
    /// Cases where the method converged to the case's own solution (|v0 - v0_true| below
    /// [`KNOWN_V0_KM_S`]), over cases.
    pub known_solution_ratio: f64,
    /// Cases where the method converged to an arc that passes below the body's radius, over
    /// cases.
    pub impact_ratio: f64,
}

/// One stress case's outcomes.
#[derive(Clone, Debug, PartialEq)]
pub struct StressResult {
    pub angle: StressAngle,
    pub result: CaseResult,
}

/// Draws every stress case (both angles, each N) and solves it with every method, in
/// parallel over cases in the current rayon pool; `tick` is called once per finished case.
/// Results come in order: angle, then N, then case.
pub fn run_cases(
    config: &Cases,
    model: Option<&GuessModel>,
    tick: &(dyn Fn() + Sync),
) -> Vec<StressResult> {
    use rayon::prelude::*;
    let jobs: Vec<(StressAngle, u32, usize)> = StressAngle::ALL
        .iter()
        .flat_map(|&a| {
            config
                .revs
                .iter()
                .flat_map(move |&n| (0..config.cases_per_rev).map(move |k| (a, n, k)))
        })
        .collect();
    jobs.into_par_iter()
        .map(|(a, n, k)| {
            let c = stress_case_at(&config.body, &config.ranges, a, n, config.seed, k);
            let result = run_case(&c.case, &config.methods, &config.solve, model);
            tick();
            StressResult { angle: a, result }
        })
        .collect()
}

/// One row per angle, revolution count (in `revs` order) and method (in `methods` order).
pub fn summarize_stress(
    results: &[StressResult],
    revs: &[u32],
    methods: &[Method],
) -> Vec<StressRow> {
    let mut rows = Vec::new();
    for angle in StressAngle::ALL {
        let at: Vec<CaseResult> = results
            .iter()
            .filter(|r| r.angle == angle)
            .map(|r| r.result.clone())
            .collect();
        for row in summarize(&at, revs, methods) {
            let outcomes: Vec<_> = at
                .iter()
                .filter(|r| r.revs == row.revs)
                .flat_map(|r| r.outcomes.iter().filter(|o| o.method == row.method))
                .collect();
            let ratio = |count: usize| {
                if outcomes.is_empty() {
                    f64::NAN
                } else {
                    count as f64 / outcomes.len() as f64
                }
            };
            let known = outcomes
                .iter()
                .filter(|o| o.converged && o.v0_error_km_s < KNOWN_V0_KM_S)
                .count();
            let impact = outcomes.iter().filter(|o| o.converged && o.impact).count();
            rows.push(StressRow {
                angle_deg: angle.degrees(),
                known_solution_ratio: ratio(known),
                impact_ratio: ratio(impact),
                row,
            });
        }
    }
    rows
}

/// Runs the stress cases and summarises them.
pub fn run(config: &Cases, model: Option<&GuessModel>, tick: &(dyn Fn() + Sync)) -> Vec<StressRow> {
    summarize_stress(
        &run_cases(config, model, tick),
        &config.revs,
        &config.methods,
    )
}

/// The paper's stress-case numbers (Yang et al. 2022, Sec. V.C and Fig. 13), for comparison
/// only: measured with their DNN method in MATLAB on another machine.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct PaperStress {
    pub source: &'static str,
    pub body: &'static str,
    pub method: &'static str,
    pub cases_per_rev: usize,
    /// Mean seconds per solve at 0 revolutions.
    pub seconds_180deg_0rev: f64,
    pub seconds_360deg_0rev: f64,
    pub convergence: &'static str,
    pub trend: &'static str,
}

/// Yang et al. 2022's stress numbers.
pub const PAPER_STRESS: PaperStress = PaperStress {
    source: PAPER.source,
    body: PAPER.body,
    method: "dnn",
    cases_per_rev: 100,
    seconds_180deg_0rev: PAPER.stress_180deg_seconds,
    seconds_360deg_0rev: PAPER.stress_360deg_seconds,
    convergence: "all converge",
    trend: "the mean time grows with N as in their Fig. 11; 360 deg costs a little more than \
            180 deg (a longer time of flight per revolution)",
};
