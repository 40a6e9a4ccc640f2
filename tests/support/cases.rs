//! Random J2-perturbed Lambert legs with known solutions, drawn like the samples of Yang et
//! al. 2022 (Table 1 ranges, Sec. V.A extensions): rp in [5, 30] R, ra in [rp, 30] R,
//! i in [0, pi], RAAN, argp and mean anomaly uniform in [0, 2 pi); tof uniform in
//! (N T, (N + 1) T) with T the Keplerian period; [r0, v0] propagated under J2 gives rf, so v0
//! is a solution of the leg. Prograde or retrograde from the sign of h_z; for N >= 1 the
//! branch is the one whose Keplerian solution is closest to v0.
//!
//! Shared by `tests/solvers.rs`, `benches/solvers.rs` and `examples/solver_stats.rs`
//! (included with `#[path]`).

#![allow(dead_code)]

use j2lambert::dynamics::{PropagationOptions, State, propagate};
use j2lambert::kepler::{
    Direction, Elements, from_rp_ra, mean_to_true_anomaly, solve_lambert_branch,
    state_from_elements,
};
use j2lambert::rng::Rng;
use j2lambert::solve::{Leg, branches_for};
use j2lambert::{Body, Vector3};
use std::f64::consts::{PI, TAU};

/// A leg and the departure velocity that generated it.
#[derive(Clone, Debug)]
pub struct Case {
    pub leg: Leg,
    /// The J2 solution the leg was made from, km/s.
    pub v0_true: Vector3<f64>,
    /// The Keplerian solution of the leg's branch, km/s.
    pub v0_kepler: Vector3<f64>,
    /// Keplerian period of the generating orbit, s.
    pub period_s: f64,
}

/// Draws one case with `revs` revolutions around `body` from `rng` (redrawing the rare
/// draws whose Keplerian problem is infeasible or degenerate).
pub fn draw(rng: &mut Rng, body: &Body, revs: u32) -> Case {
    let r_body = body.radius_km;
    loop {
        let rp = rng.range(5.0, 30.0) * r_body;
        let ra = rng.range(rp / r_body, 30.0) * r_body;
        let (a, e) = from_rp_ra(rp, ra);
        let el = Elements {
            a_km: a,
            e,
            i_rad: rng.range(0.0, PI),
            raan_rad: rng.range(0.0, TAU),
            argp_rad: rng.range(0.0, TAU),
            nu_rad: mean_to_true_anomaly(rng.range(0.0, TAU), e).unwrap(),
        };
        let (r0, v0) = state_from_elements(body.mu_km3_s2, &el).unwrap();
        let period_s = body.period_s(a);
        let tof_s = (revs as f64 + rng.open01()) * period_s;
        let p = propagate(
            body,
            &State::new(r0, v0),
            tof_s,
            &PropagationOptions::default(),
        )
        .unwrap();
        let rf = p.state.r;
        let direction = if r0.cross(&v0).z >= 0.0 {
            Direction::Prograde
        } else {
            Direction::Retrograde
        };
        // The Keplerian solution closest to v0 among N - 1, N and N + 1 revolutions: J2 shifts
        // the period, so near the ends of the tof interval the generating arc can belong to
        // a neighbouring family; such draws are redrawn, the leg's N being fixed.
        let best = (revs.saturating_sub(1)..=revs + 1)
            .flat_map(|n| branches_for(n).iter().map(move |&b| (n, b)))
            .filter_map(|(n, b)| {
                solve_lambert_branch(body.mu_km3_s2, &r0, &rf, tof_s, n, b, direction, None)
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

/// `count` cases with `revs` revolutions, reproducible from `seed`.
pub fn draw_many(seed: u64, body: &Body, revs: u32, count: usize) -> Vec<Case> {
    (0..count)
        .map(|k| {
            let mut rng = Rng::stream(seed, 1000 * revs as u64 + k as u64);
            draw(&mut rng, body, revs)
        })
        .collect()
}
