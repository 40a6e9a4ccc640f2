//! The legs of the default bench (seed 5052022) that `dnn` fails on, with their geometry
//! (transfer-angle sine, rf's distance from r0's line over the Keplerian miss), the Keplerian
//! and network guesses' velocity errors, and whether `sn` converges.
//!
//! `cargo run --release --example dnn_failures -- [per-N]`

use j2lambert::Body;
use j2lambert::bench::{DEFAULT_SEED, case_at};
use j2lambert::learn::library::ModelLibrary;
use j2lambert::learn::ranges::SampleRanges;
use j2lambert::solve::{Method, SolveOptions, solve_with_model};

fn main() {
    let per: usize = std::env::args().nth(1).map_or(1000, |s| s.parse().unwrap());
    let body = Body::builtin("jupiter").unwrap();
    let lib = ModelLibrary::builtin();
    let model = &lib.get("jupiter").unwrap().guess;
    let ranges = SampleRanges::default_for(&body.name);
    let opts = SolveOptions::default();
    for revs in 0..=10u32 {
        let mut failed = 0;
        for k in 0..per {
            let c = case_at(&body, &ranges, revs, DEFAULT_SEED, k);
            let s = solve_with_model(&c.leg, Method::Dnn, &opts, Some(model)).unwrap();
            if s.converged {
                continue;
            }
            failed += 1;
            let sn = solve_with_model(&c.leg, Method::Sn, &opts, None).unwrap();
            let sin = c.leg.r0.normalize().cross(&c.leg.rf.normalize()).norm();
            let first = s.residual_history.first().copied().unwrap_or(f64::NAN);
            println!(
                "N={revs} k={k}: sin {sin:.1e}, rf off r0's line / guess miss {:.2}, kepler dv {:.3} km/s, \
                 net dv {:.3} km/s, sn {}; {}",
                sin * c.leg.rf.norm() / first,
                (c.v0_kepler - c.v0_true).norm(),
                (s.guess_v0 - c.v0_true).norm(),
                sn.converged,
                s.message
                    .unwrap_or_default()
                    .chars()
                    .take(90)
                    .collect::<String>()
            );
        }
        println!("N={revs}: dnn failed {failed} of {per}");
    }
}
