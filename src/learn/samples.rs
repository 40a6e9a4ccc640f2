//! The paper's five-step sample generator (Yang et al. 2022, Sec. III.B): nothing is solved.
//!
//! 1. draw an initial orbit (rp, ra, i, RAAN, argp, M) and a tof inside [`SampleRanges`];
//! 2. propagate [r0, v0] under J2 for tof -> rf;
//! 3. solve the Keplerian Lambert problem r0 -> rf in tof (every feasible N, both branches) and
//!    keep the solution closest to v0: that is v_d, with its N and branch;
//! 4. propagate [r0, v_d] under J2 -> r_fd;
//! 5. dv0 = v0 - v_d and drf = rf - r_fd.
//!
//! Sample `i` of a run seeded with `s` uses its own random stream `Rng::stream(s, i)`, so a run
//! is identical for any thread count. A draw whose Lambert step fails (it can, e.g. when the
//! transfer angle is within 1e-6 rad of 0 or 180 deg) is redrawn from the same stream.

use super::ranges::{SampleRanges, universal_body};
use crate::Vector3;
use crate::body::Body;
use crate::dynamics::{PropagationError, PropagationOptions, State, propagate};
use crate::kepler::{
    Branch, Direction, Elements, mean_to_true_anomaly, propagate_kepler, solve_lambert,
    state_from_elements,
};
use crate::rng::Rng;

/// One training sample. Units km, km/s, s.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// True departure state (the drawn orbit).
    pub r0: Vector3<f64>,
    pub v0: Vector3<f64>,
    /// True arrival state after `tof_s` under J2.
    pub rf: Vector3<f64>,
    pub vf: Vector3<f64>,
    /// Time of flight, s.
    pub tof_s: f64,
    /// Keplerian Lambert velocity closest to v0, and its revolution count and branch.
    pub v_d: Vector3<f64>,
    pub revs: u32,
    pub branch: Branch,
    /// Arrival position of [r0, v_d] propagated under J2.
    pub r_fd: Vector3<f64>,
    /// Keplerian period of the drawn orbit, s.
    pub period_s: f64,
    /// J2 of the dynamics the sample was drawn in: the body's, or in a universal set
    /// ([`SampleRanges::j2`]) the sample's own.
    pub j2: f64,
}

impl Sample {
    /// The velocity correction dv0 = v0 - v_d (km/s): the network's target.
    pub fn dv0(&self) -> Vector3<f64> {
        self.v0 - self.v_d
    }

    /// The Keplerian guess's terminal miss under J2, drf = rf - r_fd (km).
    pub fn drf(&self) -> Vector3<f64> {
        self.rf - self.r_fd
    }
}

/// The Keplerian family (N, branch) of the drawn orbit itself: that of the two-body Lambert
/// solution from r0 to where [r0, v0] arrives after tof without J2, which reproduces v0.
/// `None` when it cannot be identified (no solution within 1e-6 |v0| of v0).
///
/// Where it differs from the sample's (N, branch), v_d belongs to another family than the
/// drawn orbit: mostly, J2 moved rf so that the drawn orbit's own family has no Keplerian
/// solution to it (an N-revolution orbit whose tof lies just below the Keplerian minimum for N
/// revolutions), or, near 180 degrees, a wrong Keplerian plane put another family's solution
/// closest. v_d then continues, under J2, to another J2 solution of the same leg than v0, km/s
/// from it, and dv0 is the distance between two solutions rather than a correction of v_d
/// (models/README.md, "What decides the means").
pub fn drawn_family(body: &Body, s: &Sample) -> Option<(u32, Branch)> {
    let mu = body.mu_km3_s2;
    let (r_kepler, _) = propagate_kepler(mu, &s.r0, &s.v0, s.tof_s).ok()?;
    let s0 = State::new(s.r0, s.v0);
    let h = s.r0.cross(&s.v0);
    let max_revs = (s.tof_s / s.period_s).floor() as u32 + 1;
    let set = solve_lambert(
        mu,
        &s.r0,
        &r_kepler,
        s.tof_s,
        max_revs,
        direction_of(&s0),
        Some(&h),
    )
    .ok()?;
    set.solutions
        .iter()
        .min_by(|a, b| (a.v0 - s.v0).norm().total_cmp(&(b.v0 - s.v0).norm()))
        .filter(|b| (b.v0 - s.v0).norm() < 1e-6 * s.v0.norm())
        .map(|b| (b.revs, b.branch))
}

/// Whether v_d is of the drawn orbit's own Keplerian family ([`drawn_family`]); `false` also
/// when that family cannot be identified.
pub fn family_matched(body: &Body, s: &Sample) -> bool {
    drawn_family(body, s) == Some((s.revs, s.branch))
}

/// Why one draw did not give a sample.
#[derive(Debug, thiserror::Error)]
pub enum SampleError {
    #[error("propagation: {0}")]
    Propagation(#[from] PropagationError),
    #[error("keplerian lambert: {0}")]
    Lambert(String),
    #[error("no Keplerian Lambert solution for the drawn case")]
    NoSolution,
    #[error("gave up after {redraws} redraws for sample {index}; last failure: {last}")]
    TooManyRedraws {
        redraws: usize,
        index: u64,
        last: String,
    },
}

/// Draws an initial orbit in `ranges` and returns its state and Keplerian period (s).
pub fn draw_orbit(body: &Body, ranges: &SampleRanges, rng: &mut Rng) -> (State, f64) {
    let r = body.radius_km;
    let rp = rng.range(ranges.rp_min_r, ranges.rp_max_r) * r;
    let ra = rng.range(rp / r, ranges.ra_max_r) * r;
    let a = 0.5 * (rp + ra);
    let e = (ra - rp) / (ra + rp);
    let i = rng.range(ranges.inc_min_rad, ranges.inc_max_rad);
    let raan = rng.range(0.0, std::f64::consts::TAU);
    let argp = rng.range(0.0, std::f64::consts::TAU);
    let m = rng.range(0.0, std::f64::consts::TAU);
    let nu = mean_to_true_anomaly(m, e).expect("0 <= e < 1 by construction");
    let el = Elements {
        a_km: a,
        e,
        i_rad: i,
        raan_rad: raan,
        argp_rad: argp,
        nu_rad: nu,
    };
    let (rv, vv) = state_from_elements(body.mu_km3_s2, &el).expect("drawn elements are elliptic");
    (State::new(rv, vv), body.period_s(a))
}

/// Direction of motion of a state about +z (h_z > 0 is prograde).
pub fn direction_of(s: &State) -> Direction {
    if s.r.cross(&s.v).z >= 0.0 {
        Direction::Prograde
    } else {
        Direction::Retrograde
    }
}

/// Steps 2–5 for a given departure state and tof: the sample, or why there is none.
pub fn sample_from_state(
    body: &Body,
    s0: &State,
    tof_s: f64,
    period_s: f64,
    opts: &PropagationOptions,
) -> Result<Sample, SampleError> {
    let end = propagate(body, s0, tof_s, opts)?;
    let rf = end.state.r;
    let h = s0.r.cross(&s0.v);
    let max_revs = (tof_s / period_s).floor() as u32 + 1;
    let set = solve_lambert(
        body.mu_km3_s2,
        &s0.r,
        &rf,
        tof_s,
        max_revs,
        direction_of(s0),
        Some(&h),
    )
    .map_err(|e| SampleError::Lambert(e.to_string()))?;
    let best = set
        .solutions
        .iter()
        .min_by(|a, b| {
            let da = (a.v0 - s0.v).norm();
            let db = (b.v0 - s0.v).norm();
            da.total_cmp(&db)
        })
        .ok_or(SampleError::NoSolution)?;
    let guess = propagate(body, &State::new(s0.r, best.v0), tof_s, opts)?;
    Ok(Sample {
        r0: s0.r,
        v0: s0.v,
        rf,
        vf: end.state.v,
        tof_s,
        v_d: best.v0,
        revs: best.revs,
        branch: best.branch,
        r_fd: guess.state.r,
        period_s,
        j2: body.j2,
    })
}

/// Sample number `index` of the run seeded with `seed`, with tof drawn uniformly in
/// (tof_lo, tof_hi) periods of the drawn orbit. With a universal box (`ranges.j2` set) the
/// sample draws its J2 first and `body` is not used.
pub fn sample_at(
    body: &Body,
    ranges: &SampleRanges,
    tof_periods: (f64, f64),
    seed: u64,
    index: u64,
    opts: &PropagationOptions,
) -> Result<Sample, SampleError> {
    const MAX_REDRAWS: usize = 64;
    let mut rng = Rng::stream(seed, index);
    let mut last = String::new();
    for _ in 0..MAX_REDRAWS {
        // A universal set draws each sample's J2 (and is in the body's units: see
        // `universal_body`).
        let drawn;
        let body = match ranges.j2 {
            Some([lo, hi]) => {
                drawn = universal_body(rng.range(lo, hi));
                &drawn
            }
            None => body,
        };
        let (s0, period) = draw_orbit(body, ranges, &mut rng);
        let u = rng.open01();
        let tof = (tof_periods.0 + (tof_periods.1 - tof_periods.0) * u) * period;
        match sample_from_state(body, &s0, tof, period, opts) {
            Ok(s) => return Ok(s),
            Err(e) => last = e.to_string(),
        }
    }
    Err(SampleError::TooManyRedraws {
        redraws: MAX_REDRAWS,
        index,
        last,
    })
}

/// Generates samples `start..start + count` of a run in parallel (rayon), in index order.
pub fn generate_range(
    body: &Body,
    ranges: &SampleRanges,
    seed: u64,
    start: u64,
    count: usize,
    opts: &PropagationOptions,
) -> Result<Vec<Sample>, SampleError> {
    use rayon::prelude::*;
    let tof = (ranges.tof_min_periods, ranges.tof_max_periods);
    (start..start + count as u64)
        .into_par_iter()
        .map(|i| sample_at(body, ranges, tof, seed, i, opts))
        .collect()
}
