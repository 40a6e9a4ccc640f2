//! The bench's truth-branch legs that `fast` does not converge on, for one body and seed:
//! the leg's geometry, the known solution's family as the verification reads it, and fast's
//! message.
//!
//! `cargo run --release --example truth_failures -- BODY SEED PER_N [REVS]`

use j2lambert::Body;
use j2lambert::bench::case_at;
use j2lambert::learn::library::ModelLibrary;
use j2lambert::learn::ranges::SampleRanges;
use j2lambert::solve::{Method, SolveOptions, solve_with_model};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let body = Body::builtin(args.get(1).map_or("jupiter", |s| s)).unwrap();
    let seed: u64 = args.get(2).map_or(7, |s| s.parse().unwrap());
    let per: usize = args.get(3).map_or(100, |s| s.parse().unwrap());
    let revs: Vec<u32> = args.get(4).map_or((0..=20).collect(), |s| {
        s.split(',').map(|x| x.parse().unwrap()).collect()
    });
    let lib = ModelLibrary::builtin();
    let model = lib.guess_for(&body);
    let ranges = SampleRanges::default_for(&body.name);
    let opts = SolveOptions::default();
    for &n in &revs {
        for k in 0..per {
            let c = case_at(&body, &ranges, n, seed, k);
            let s = solve_with_model(&c.leg, Method::Fast, &opts, model).unwrap();
            if s.converged {
                continue;
            }
            let sin = c.leg.r0.normalize().cross(&c.leg.rf.normalize()).norm();
            let h = c.leg.r0.cross(&c.v0_true);
            println!(
                "{} N={n} k={k} {:?} {:?}: sin {sin:.2e}, h_z/|h| {:.3e}, tof/T {:.4}, \
                 v0 error {:.3e} km/s; {}",
                body.name,
                c.leg.branch,
                c.leg.direction,
                h.z / h.norm(),
                c.leg.tof_s / c.period_s,
                (s.v0 - c.v0_true).norm(),
                s.message
                    .unwrap_or_default()
                    .chars()
                    .take(300)
                    .collect::<String>()
            );
        }
    }
}
