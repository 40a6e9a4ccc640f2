//! Timing of one J2 propagation of the tour orbit around Jupiter (rp = 5 R_J, ra = 30 R_J,
//! i = 0.5 rad), 1 and 10 revolutions at the default tolerance: plain, with the full STM and
//! with the velocity partials. Run with `cargo bench --bench propagation`; the step counts are
//! printed once before the timings.

use criterion::{Criterion, criterion_group, criterion_main};
use j2lambert::dynamics::{
    PropagationOptions, State, propagate, propagate_with_stm, propagate_with_velocity_partials,
    sample_trajectory,
};
use j2lambert::{Body, Vector3};
use nalgebra::Rotation3;
use std::hint::black_box;
use std::time::Duration;

/// Periapsis state of the orbit rp = 5 R_J, ra = 30 R_J, i = 0.5 rad, RAAN 0.3, argp 0.7.
fn tour_start(body: &Body) -> State {
    let (rp, ra) = (5.0 * body.radius_km, 30.0 * body.radius_km);
    let a = 0.5 * (rp + ra);
    let e = (ra - rp) / (ra + rp);
    let vp = (body.mu_km3_s2 / (a * (1.0 - e * e))).sqrt() * (1.0 + e);
    let rot = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.3)
        * Rotation3::from_axis_angle(&Vector3::x_axis(), 0.5)
        * Rotation3::from_axis_angle(&Vector3::z_axis(), 0.7);
    State::new(
        rot * Vector3::new(rp, 0.0, 0.0),
        rot * Vector3::new(0.0, vp, 0.0),
    )
}

fn bench(c: &mut Criterion) {
    let body = Body::builtin("jupiter").unwrap();
    let s0 = tour_start(&body);
    let period = body.period_s(17.5 * body.radius_km);
    let opts = PropagationOptions::default();
    let mut group = c.benchmark_group("propagation");
    group
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    for nrev in [1u32, 10] {
        let tof = nrev as f64 * period;
        let p = propagate(&body, &s0, tof, &opts).unwrap();
        eprintln!(
            "{nrev} rev: {} steps, {} rejected, {} evaluations",
            p.steps, p.rejected_steps, p.evaluations
        );
        group.bench_function(format!("plain_{nrev}rev"), |b| {
            b.iter(|| propagate(&body, black_box(&s0), black_box(tof), &opts).unwrap())
        });
        group.bench_function(format!("stm_{nrev}rev"), |b| {
            b.iter(|| propagate_with_stm(&body, black_box(&s0), black_box(tof), &opts).unwrap())
        });
        group.bench_function(format!("velocity_partials_{nrev}rev"), |b| {
            b.iter(|| {
                propagate_with_velocity_partials(&body, black_box(&s0), black_box(tof), &opts)
                    .unwrap()
            })
        });
    }
    let tof = 10.0 * period;
    group.bench_function("sample_trajectory_10rev_1000pts", |b| {
        b.iter(|| sample_trajectory(&body, black_box(&s0), black_box(tof), 1000, &opts).unwrap())
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
