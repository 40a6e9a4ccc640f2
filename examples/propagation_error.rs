//! Position error of J2 propagations against their relative tolerance, on 200 random Jupiter
//! legs per N (the default bench's, at their true v0): the gain error / (rel_tol x |rf| x
//! (N + 1) / 11), median, 90th percentile and largest, at 1e-12 .. 1e-9 against a 1e-14
//! reference. `fast` sizes its inexact propagations with it (`solve::fast::ERROR_GAIN`).
//!
//! `cargo run --release --example propagation_error`

use j2lambert::Body;
use j2lambert::bench::{DEFAULT_SEED, case_at};
use j2lambert::dynamics::{PropagationOptions, State, propagate};
use j2lambert::learn::ranges::SampleRanges;
fn main() {
    let body = Body::builtin("jupiter").unwrap();
    let ranges = SampleRanges::default_for(&body.name);
    let full = PropagationOptions::default();
    println!("default rel {:e} abs {:e}", full.rel_tol, full.abs_tol);
    for n in [0u32, 1, 2, 5, 10] {
        let mut ratios: Vec<Vec<f64>> = vec![Vec::new(); 4];
        for k in 0..200 {
            let c = case_at(&body, &ranges, n, DEFAULT_SEED, k);
            let s0 = State::new(c.leg.r0, c.v0_true);
            let mut o = full;
            o.rel_tol = 1e-14;
            o.abs_tol = full.abs_tol * 1e-2;
            let reference = propagate(&body, &s0, c.leg.tof_s, &o).unwrap().state.r;
            for (j, rel) in [1e-12, 1e-11, 1e-10, 1e-9].iter().enumerate() {
                let o = PropagationOptions {
                    rel_tol: *rel,
                    abs_tol: full.abs_tol * rel / full.rel_tol,
                    ..full
                };
                let r = propagate(&body, &s0, c.leg.tof_s, &o).unwrap().state.r;
                let scale = c.leg.rf.norm() * (n as f64 + 1.0) / 11.0;
                ratios[j].push((r - reference).norm() / (rel * scale));
            }
        }
        for r in ratios.iter_mut() {
            r.sort_by(|a, b| a.total_cmp(b));
        }
        println!(
            "N={n}: gain (error / (rel_tol * scale)) median / p90 / max at 1e-12, 1e-11, 1e-10, 1e-9:"
        );
        for (j, r) in ratios.iter().enumerate() {
            println!(
                "   {}: {:.2e} {:.2e} {:.2e}",
                ["1e-12", "1e-11", "1e-10", "1e-9"][j],
                r[100],
                r[180],
                r[199]
            );
        }
    }
}
