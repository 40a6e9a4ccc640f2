//! Random J2-perturbed Lambert legs with known solutions, drawn like the samples of Yang et
//! al. 2022 (Table 1 ranges, Sec. V.A extensions): rp in [5, 30] R, ra in [rp, 30] R,
//! i in [0, pi], RAAN, argp and mean anomaly uniform in [0, 2 pi); tof uniform in
//! (N T, (N + 1) T) with T the Keplerian period; [r0, v0] propagated under J2 gives rf, so v0
//! is a solution of the leg. Prograde or retrograde from the sign of h_z; for N >= 1 the
//! branch is the one whose Keplerian solution is closest to v0.
//!
//! The drawing itself is [`j2lambert::bench::draw_case`] (the one implementation, also behind
//! `j2lambert bench`), here with Jupiter's box of Table 1 whatever the body.
//!
//! Shared by `tests/solvers.rs`, `benches/solvers.rs` and `examples/solver_stats.rs`
//! (included with `#[path]`).

#![allow(dead_code)]

use j2lambert::Body;
use j2lambert::bench::draw_case;
use j2lambert::learn::ranges::SampleRanges;
use j2lambert::rng::Rng;

/// A leg and the departure velocity that generated it.
pub use j2lambert::bench::Case;

/// Draws one case with `revs` revolutions around `body` from `rng` (redrawing the rare
/// draws whose Keplerian problem is infeasible or degenerate, or whose generating arc lies
/// closer to the N - 1 or N + 1 family).
pub fn draw(rng: &mut Rng, body: &Body, revs: u32) -> Case {
    draw_case(rng, body, &SampleRanges::default_for("jupiter"), revs)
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
