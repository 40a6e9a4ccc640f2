//! The 360-degree stress legs (`j2lambert bench --stress`) that `fast` does not converge on to
//! the known solution, with the known solution's flight-path angle and speed against the
//! family of period tof / (N + 1), and the roots the full-turn scan starts Newton from.
//!
//! `cargo run --release --example stress_newton -- [BODY] [N] [CASES] [SEED]` (default
//! jupiter, N = 8, 40 cases, the bench's seed).

use j2lambert::Body;
use j2lambert::bench::DEFAULT_SEED;
use j2lambert::bench::stress::{KNOWN_V0_KM_S, StressAngle, stress_case_at};
use j2lambert::learn::library::ModelLibrary;
use j2lambert::learn::ranges::SampleRanges;
use j2lambert::solve::shooting::Shooter;
use j2lambert::solve::{Method, SolveOptions, full_turn, resonant, solve_with_model};

fn main() {
    let arg = |i: usize| std::env::args().nth(i);
    let body = Body::builtin(arg(1).as_deref().unwrap_or("jupiter")).expect("a built-in body");
    let n: u32 = arg(2).map_or(8, |s| s.parse().expect("N"));
    let per: usize = arg(3).map_or(40, |s| s.parse().expect("cases"));
    let seed: u64 = arg(4).map_or(DEFAULT_SEED, |s| s.parse().expect("seed"));
    let lib = ModelLibrary::builtin();
    let model = lib.guess_for(&body);
    // The bench's box: the body's own model's, or its default one.
    let ranges = model
        .filter(|m| !m.is_universal())
        .map(|m| m.ranges.clone())
        .unwrap_or_else(|| SampleRanges::default_for(&body.name));
    let opts = SolveOptions::default();
    let mut known = 0;
    for k in 0..per {
        let c = stress_case_at(&body, &ranges, StressAngle::Deg360, n, seed, k);
        let leg = &c.case.leg;
        let s = solve_with_model(leg, Method::Fast, &opts, model).expect("a valid leg");
        let v_true = c.case.v0_true;
        if s.converged && (s.v0 - v_true).norm() < KNOWN_V0_KM_S {
            known += 1;
            continue;
        }
        // Flight-path angle in the leg's plane: atan2(radial, tangential).
        let r_hat = leg.r0.normalize();
        let t_hat = leg
            .normal
            .expect("stress legs carry a normal")
            .cross(&r_hat);
        let gamma = |v: &j2lambert::Vector3<f64>| v.dot(&r_hat).atan2(v.dot(&t_hat)).to_degrees();
        let v_family = resonant::speed_km_s(body.mu_km3_s2, &leg.transfer()).unwrap_or(f64::NAN);
        let mut sh = Shooter::new(leg, &opts);
        let roots: Vec<String> = full_turn::scan_starts(&mut sh)
            .iter()
            .map(|v| format!("{:.2}", gamma(v)))
            .collect();
        println!(
            "k={k}: known gamma {:.2} deg, speed / family's {:.6}; scan roots [{}] deg; \
             |v0 - v0_true| {:.3} km/s; {}",
            gamma(&v_true),
            v_true.norm() / v_family,
            roots.join(", "),
            (s.v0 - v_true).norm(),
            s.message.unwrap_or_default()
        );
    }
    println!("{} N = {n}: known solution on {known} of {per}", body.name);
}
