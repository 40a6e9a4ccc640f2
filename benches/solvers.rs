//! Timing of the J2-perturbed Lambert solvers on the legs of `examples/solver_stats.rs`:
//! 20 random Jupiter legs per revolution count N = 0, 2, 5, 10 (seed 2022, drawn as in
//! `tests/support/cases.rs`). Each benchmark solves (or propagates) all 20 legs of one N, so
//! a time divided by 20 is the mean per leg, and `sn/N` / `propagate/N` is the solver's cost
//! in propagation-equivalents. `propagate/N` is one plain J2 propagation of each leg's
//! generating state. Run with `cargo bench --bench solvers`; the convergence counts are
//! printed once before the timings.

#[path = "../tests/support/cases.rs"]
mod cases;

use criterion::{Criterion, criterion_group, criterion_main};
use j2lambert::Body;
use j2lambert::dynamics::{PropagationOptions, State, propagate};
use j2lambert::solve::{Method, SolveOptions, solve};
use std::hint::black_box;
use std::time::Duration;

fn bench(c: &mut Criterion) {
    let body = Body::builtin("jupiter").unwrap();
    let opts = SolveOptions::default();
    let popts = PropagationOptions::default();
    let mut group = c.benchmark_group("solvers");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    for revs in [0u32, 2, 5, 10] {
        let legs = cases::draw_many(2022, &body, revs, 20);
        for method in Method::ALL.iter().copied() {
            let converged = legs
                .iter()
                .filter(|c| solve(&c.leg, method, &opts).unwrap().converged)
                .count();
            eprintln!("{method} N={revs}: {converged}/20 converged");
            group.bench_function(format!("{method}/{revs}"), |b| {
                b.iter(|| {
                    for c in &legs {
                        black_box(solve(black_box(&c.leg), method, &opts).unwrap());
                    }
                })
            });
        }
        group.bench_function(format!("propagate/{revs}"), |b| {
            b.iter(|| {
                for c in &legs {
                    let s0 = State::new(c.leg.r0, c.v0_true);
                    black_box(propagate(&body, black_box(&s0), c.leg.tof_s, &popts).unwrap());
                }
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
