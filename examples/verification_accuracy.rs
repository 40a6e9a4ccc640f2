//! How accurate, and how costly, is a propagation at a given tolerance? Every leg of
//! `../shared/reference-legs/` (arrivals from an independent extended-accuracy Taylor
//! integrator) is propagated from its true v0 in physical time (DOP853) and with the Sundman
//! transformation at several tolerances; per body and N band: median and worst position error
//! at tof (m), mean steps, mean time per propagation, and the largest error over
//! rel_tol x scale x (N + 1), with the scale the larger end radius (K end) or the orbit's
//! apoapsis (K apo): the gain of an error bound.
//!
//! `cargo run --release --example verification_accuracy [-- DIR]`

use j2lambert::dynamics::rkn1210::propagate_rkn_swept;
use j2lambert::dynamics::sundman::propagate_sundman_alpha;
use j2lambert::dynamics::{PropagationOptions, State, propagate};
use j2lambert::{Body, Vector3};
use std::time::Instant;

/// The scheme marker of RKN12(10) in place of a Sundman exponent.
const RKN: f64 = -1.0;

fn vec3(v: &serde_json::Value) -> Vector3<f64> {
    Vector3::new(
        v[0].as_f64().unwrap(),
        v[1].as_f64().unwrap(),
        v[2].as_f64().unwrap(),
    )
}

fn main() {
    let dir = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "../shared/reference-legs".into());
    // Scheme: (label, None = DOP853 in time, Some(alpha) = Sundman DOP853, Some(RKN) =
    // RKN12(10) in time; tolerance).
    let only: Option<String> = std::env::var("SCHEMES").ok();
    let rkn: Vec<(String, Option<f64>, f64)> = [1e-11, 1e-12, 3e-13, 1e-13, 3e-14, 1e-14, 3e-15]
        .iter()
        .map(|&t: &f64| (format!("rkn12 {t:.0e}"), Some(RKN), t))
        .collect();
    let schemes: Vec<(String, Option<f64>, f64)> = [1e-12, 1e-13, 1e-14, 1e-15]
        .iter()
        .flat_map(|&t: &f64| {
            [
                (format!("time {t:.0e}"), None, t),
                (format!("sundman 1.0 {t:.0e}"), Some(1.0), t),
                (format!("sundman 1.5 {t:.0e}"), Some(1.5), t),
                (
                    format!("time 3e-{:.0}", -t.log10() + 1.0),
                    None,
                    3.0 * t / 10.0,
                ),
                (
                    format!("sundman 1.0 3e-{:.0}", -t.log10() + 1.0),
                    Some(1.0),
                    3.0 * t / 10.0,
                ),
            ]
        })
        .chain(rkn)
        .filter(|(label, _, _)| only.as_ref().is_none_or(|o| label.starts_with(o.as_str())))
        .collect();
    for name in ["jupiter", "saturn", "earth", "mars"] {
        let Ok(text) = std::fs::read_to_string(format!("{dir}/{name}.jsonl")) else {
            eprintln!("no {dir}/{name}.jsonl");
            continue;
        };
        let body = Body::builtin(name).unwrap();
        let mut legs: Vec<serde_json::Value> = text
            .lines()
            .filter(|l| !l.trim().is_empty())
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        // TRUTH=reference: the arrivals of this repository's double-double reference
        // integrator instead of the files' (whose own error is up to 6e-6 km), to see an
        // integrator's error below that.
        if std::env::var("TRUTH").is_ok_and(|t| t == "reference") {
            for leg in &mut legs {
                let arc = j2lambert::reference::propagate_reference(
                    body.mu_km3_s2,
                    body.radius_km,
                    body.j2,
                    vec3(&leg["r0"]).into(),
                    vec3(&leg["v0_true"]).into(),
                    leg["tof"].as_f64().unwrap(),
                );
                leg["rf"] = serde_json::json!(arc.r);
            }
        }
        let bands: &[(u64, u64)] = &[(0, 3), (4, 7), (8, 10), (11, 15), (16, 20)];
        println!("\n{name}: {} legs", legs.len());
        println!(
            "{:<22} {:>7} {:>5} {:>11} {:>11} {:>8} {:>9} {:>8} {:>8}",
            "scheme", "N", "legs", "median m", "max m", "steps", "us/prop", "K end", "K apo"
        );
        for (label, alpha, tol) in &schemes {
            let opts = PropagationOptions {
                rel_tol: *tol,
                abs_tol: *tol,
                ..Default::default()
            };
            for &(lo, hi) in bands {
                let mut errs = Vec::new();
                let mut ratios_a = Vec::new();
                let mut ratios_b = Vec::new();
                let mut steps = 0usize;
                let mut secs = 0.0;
                for leg in legs.iter().filter(|l| {
                    let n = l["revs"].as_u64().unwrap();
                    n >= lo && n <= hi
                }) {
                    let s0 = State::new(vec3(&leg["r0"]), vec3(&leg["v0_true"]));
                    let tof = leg["tof"].as_f64().unwrap();
                    let t = Instant::now();
                    let p = match alpha {
                        Some(a) if *a == RKN => {
                            propagate_rkn_swept(&body, &s0, tof, &opts).map(|(p, _)| p)
                        }
                        None => propagate(&body, &s0, tof, &opts),
                        Some(a) => propagate_sundman_alpha(&body, &s0, tof, &opts, *a),
                    }
                    .unwrap();
                    secs += t.elapsed().as_secs_f64();
                    steps += p.steps;
                    let err_km = (p.state.r - vec3(&leg["rf"])).norm();
                    errs.push(err_km * 1e3);
                    // Error scales: the larger end radius, or the orbit's apoapsis, times the
                    // arc's revolutions + 1.
                    let turns = leg["revs"].as_f64().unwrap() + 1.0;
                    let r_end = s0.r.norm().max(vec3(&leg["rf"]).norm());
                    let mu = body.mu_km3_s2;
                    let inv_a = 2.0 / s0.r.norm() - s0.v.norm_squared() / mu;
                    let h = s0.r.cross(&s0.v);
                    let e = (s0.v.cross(&h) / mu - s0.r / s0.r.norm()).norm();
                    let r_apo = if inv_a > 0.0 {
                        (1.0 + e) / inv_a
                    } else {
                        r_end
                    };
                    ratios_a.push(err_km / (tol * r_end * turns));
                    ratios_b.push(err_km / (tol * r_apo.max(r_end) * turns));
                }
                if errs.is_empty() {
                    continue;
                }
                errs.sort_by(f64::total_cmp);
                ratios_a.sort_by(f64::total_cmp);
                ratios_b.sort_by(f64::total_cmp);
                let n = errs.len();
                println!(
                    "{:<22} {:>7} {:>5} {:>11.2e} {:>11.2e} {:>8.0} {:>9.0} {:>8.1} {:>8.1}",
                    label,
                    format!("{lo}-{hi}"),
                    n,
                    errs[n / 2],
                    errs[n - 1],
                    steps as f64 / n as f64,
                    secs / n as f64 * 1e6,
                    ratios_a[n - 1],
                    ratios_b[n - 1]
                );
            }
        }
    }
}
