//! Criterion benchmarks of the Keplerian Lambert solver (Jupiter geometry): one 0-revolution
//! solve, all solutions up to N = 5, and one N = 5 branch.
//!
//! Run: `cargo bench --bench lambert`.

use criterion::{Criterion, criterion_group, criterion_main};
use j2lambert::Vector3;
use j2lambert::kepler::{
    Branch, Direction, Elements, Transfer, propagate_kepler, solve_lambert, solve_lambert_branch,
    state_from_elements,
};
use std::hint::black_box;

const MU: f64 = 1.26686534e8;
const RJ: f64 = 71492.0;

/// (r0, rf, tof) of an orbit from 8 to 25 Jupiter radii flown for `revs` periods plus 0.4.
fn case(revs: u32) -> (Vector3<f64>, Vector3<f64>, f64) {
    let (rp, ra) = (8.0 * RJ, 25.0 * RJ);
    let el = Elements {
        a_km: 0.5 * (rp + ra),
        e: (ra - rp) / (ra + rp),
        i_rad: 0.4,
        raan_rad: 1.1,
        argp_rad: 2.3,
        nu_rad: 0.7,
    };
    let (r0, v0) = state_from_elements(MU, &el).unwrap();
    let tof = (revs as f64 + 0.4) * el.period_s(MU);
    let (rf, _) = propagate_kepler(MU, &r0, &v0, tof).unwrap();
    (r0, rf, tof)
}

fn bench_lambert(c: &mut Criterion) {
    let pro = Direction::Prograde;
    let (r0, rf, tof) = case(0);
    c.bench_function("lambert 0 rev (solve_lambert, max_revs 0)", |b| {
        b.iter(|| {
            solve_lambert(
                MU,
                black_box(&r0),
                black_box(&rf),
                black_box(tof),
                0,
                pro,
                None,
            )
        })
    });
    let (r0, rf, tof) = case(5);
    c.bench_function(
        "lambert N=5 all 11 solutions (solve_lambert, max_revs 5)",
        |b| {
            b.iter(|| {
                solve_lambert(
                    MU,
                    black_box(&r0),
                    black_box(&rf),
                    black_box(tof),
                    5,
                    pro,
                    None,
                )
            })
        },
    );
    for branch in [Branch::Left, Branch::Right] {
        c.bench_function(
            &format!("lambert N=5 {branch} (solve_lambert_branch)"),
            |b| {
                b.iter(|| {
                    solve_lambert_branch(
                        MU,
                        &Transfer::new(*black_box(&r0), *black_box(&rf), tof, 5, branch, pro),
                    )
                })
            },
        );
    }
}

criterion_group!(benches, bench_lambert);
criterion_main!(benches);
