//! How close the first-order J2 plane (`src/kepler/j2_plane.rs`) comes to the drawn orbit's
//! plane: on the family-matched samples of `j2lambert validate`'s draws (Jupiter, 1000 samples
//! per seed) whose Keplerian guess is off by more than 0.5 km/s and for which the plane step
//! applies, the angle of the Keplerian plane and of the J2 plane from the drawn orbit's, and the
//! velocity error of the Keplerian solution and of its J2-plane version.
//!
//! `cargo run --release --example j2_plane_accuracy -- [seed,seed,..]`

use j2lambert::Body;
use j2lambert::Vector3;
use j2lambert::dynamics::{PropagationOptions, State};
use j2lambert::kepler::Transfer;
use j2lambert::learn::dataset::DEFAULT_MAX_DV_KM_S;
use j2lambert::learn::igg::prior_velocity;
use j2lambert::learn::ranges::SampleRanges;
use j2lambert::learn::samples::{direction_of, family_matched, generate_range};

fn angle_deg(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.normalize()
        .dot(&b.normalize())
        .clamp(-1.0, 1.0)
        .acos()
        .to_degrees()
}

fn main() {
    let seeds: Vec<u64> = std::env::args().nth(1).map_or_else(
        || vec![20221, 101, 102, 103, 107, 108],
        |s| s.split(',').map(|x| x.parse().unwrap()).collect(),
    );
    let body = Body::builtin("jupiter").unwrap();
    let ranges = SampleRanges::default_for("jupiter");
    let prop = PropagationOptions::default();
    let (mut worst_plane, mut worst_kepler, mut n) = (0.0f64, 0.0f64, 0);
    for seed in seeds {
        for (k, s) in generate_range(&body, &ranges, seed, 0, 1000, &prop)
            .unwrap()
            .iter()
            .enumerate()
        {
            if s.dv0().norm() <= DEFAULT_MAX_DV_KM_S || !family_matched(&body, s) {
                continue;
            }
            let direction = direction_of(&State::new(s.r0, s.v0));
            let prior = prior_velocity(
                &body,
                &Transfer::new(s.r0, s.rf, s.tof_s, s.revs, s.branch, direction),
                &s.v_d,
            );
            if prior == s.v_d {
                continue;
            }
            let n_true = s.r0.cross(&s.v0);
            let (kep, j2) = (
                angle_deg(&s.r0.cross(&s.v_d), &n_true),
                angle_deg(&s.r0.cross(&prior), &n_true),
            );
            println!(
                "seed {seed} draw {k}: plane off by {kep:.2} deg (Keplerian), {j2:.2} deg (J2); \
                 velocity error {:.3} / {:.3} km/s",
                s.dv0().norm(),
                (prior - s.v0).norm()
            );
            worst_plane = worst_plane.max(j2);
            worst_kepler = worst_kepler.max(kep);
            n += 1;
        }
    }
    println!(
        "{n} samples: the J2 plane is off by at most {worst_plane:.2} deg, the Keplerian one by \
         up to {worst_kepler:.2} deg"
    );
}
