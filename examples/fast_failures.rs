//! The hard legs of the default bench for `fast`: every case (seed 5052022, N = 0..10,
//! `per-N` cases each, default 500) that `fast` fails or takes more than 2 ms on,
//! with what `sn` and `hl` do on it and fast's message (its hand-overs).
//!
//! `cargo run --release --example fast_failures -- [per-N]`

use j2lambert::Body;
use j2lambert::bench::{DEFAULT_SEED, case_at};
use j2lambert::learn::library::ModelLibrary;
use j2lambert::learn::ranges::SampleRanges;
use j2lambert::solve::{Method, SolveOptions, solve_with_model};
fn main() {
    let per: usize = std::env::args().nth(1).map_or(500, |s| s.parse().unwrap());
    let body = Body::builtin("jupiter").unwrap();
    let lib = ModelLibrary::builtin();
    let model = &lib.get("jupiter").unwrap().guess;
    let ranges = SampleRanges::default_for(&body.name);
    let opts = SolveOptions::default();
    for revs in 0..=10u32 {
        for k in 0..per {
            let c = case_at(&body, &ranges, revs, DEFAULT_SEED, k);
            let s = solve_with_model(&c.leg, Method::Fast, &opts, Some(model)).unwrap();
            if !s.converged || s.seconds > 2e-3 {
                let sn = solve_with_model(&c.leg, Method::Sn, &opts, None).unwrap();
                let hl = solve_with_model(&c.leg, Method::Hl, &opts, None).unwrap();
                println!(
                    "N={revs} k={k} conv={} it={} miss={:.3e} kepmiss_dv={:.3e} sn={} hl={} msg={:?}",
                    s.converged,
                    s.iterations,
                    s.miss_km,
                    (c.v0_kepler - c.v0_true).norm(),
                    sn.converged,
                    hl.converged,
                    s.message
                );
            }
        }
    }
}
