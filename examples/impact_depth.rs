//! How far below the surface can a leg's Keplerian solution dive while a J2 solution of the
//! same family still clears it? For random legs of the six bodies (the bench's draw, both
//! branches, N 1..20), the Keplerian solution's lowest radius in its arc over the minimum
//! radius, against what `fast` finally reports; per band of that ratio: legs converged above
//! the surface, impacts, others, and fast's share of time on them; the converged legs whose
//! Keplerian arc dips below the minimum radius, with their stage chains; and the largest
//! |r_min(J2 solution) - r_min(Kepler)| / R seen on converged legs. (Legs whose Keplerian arc
//! dives below `KEPLER_IMPACT_DEPTH` are impacts without a propagation: set that constant to 0
//! to see whether any of them has a solution above the surface.)
//!
//! `cargo run --release --example impact_depth -- [per-N] [body,body,..]`

use j2lambert::Body;
use j2lambert::bench::{DEFAULT_SEED, case_at};
use j2lambert::kepler::periapsis_in_arc_km;
use j2lambert::learn::library::ModelLibrary;
use j2lambert::learn::ranges::SampleRanges;
use j2lambert::solve::{Leg, Method, SolveOptions, Status, branches_for, solve_with_model};

fn main() {
    let per: usize = std::env::args().nth(1).map_or(40, |s| s.parse().unwrap());
    let bodies: Vec<String> = std::env::args().nth(2).map_or(
        ["jupiter", "saturn", "uranus", "neptune", "earth", "mars"]
            .map(String::from)
            .to_vec(),
        |s| s.split(',').map(String::from).collect(),
    );
    let lib = ModelLibrary::builtin();
    let opts = SolveOptions::default();
    let edges = [
        0.5,
        0.7,
        0.8,
        0.9,
        0.95,
        1.0,
        1.05,
        1.1,
        1.2,
        1.5,
        f64::INFINITY,
    ];
    // band -> (converged, impact, other, fast seconds)
    let mut bands = vec![(0usize, 0usize, 0usize, 0.0f64); edges.len()];
    let mut worst_shift = 0.0f64;
    let mut lowest_converged = f64::INFINITY;
    for name in &bodies {
        let body = Body::builtin(name).unwrap();
        let model = lib.get(name).map(|e| &e.guess);
        let ranges = SampleRanges::default_for(name);
        for n in 1..=20u32 {
            for k in 0..per {
                let c = case_at(&body, &ranges, n, DEFAULT_SEED, k);
                for &b in branches_for(n) {
                    let leg = Leg {
                        branch: b,
                        ..c.leg.clone()
                    };
                    let Ok(kep) = leg.lambert_to(&leg.rf) else {
                        continue;
                    };
                    let Some(rp) = periapsis_in_arc_km(body.mu_km3_s2, &leg.r0, &kep.v0, leg.tof_s)
                    else {
                        continue;
                    };
                    let ratio = rp / leg.min_radius();
                    let Ok(s) = solve_with_model(&leg, Method::Fast, &opts, model) else {
                        continue;
                    };
                    let i = edges
                        .iter()
                        .position(|&e| ratio < e)
                        .unwrap_or(edges.len() - 1);
                    let band = &mut bands[i];
                    band.3 += s.seconds;
                    match s.status {
                        Status::Converged => {
                            band.0 += 1;
                            if ratio < 1.0 {
                                let chain: Vec<String> = s
                                    .stages
                                    .iter()
                                    .map(|r| format!("{:?}", r.stage).chars().take(14).collect())
                                    .collect();
                                println!(
                                    "converged below: {name} N={n} #{k} {b}: {ratio:.3}, {:.1} ms, {}",
                                    s.seconds * 1e3,
                                    chain.join(" > ")
                                );
                            }
                            let r_kep = rp.min(leg.r0.norm()).min(leg.rf.norm());
                            worst_shift =
                                worst_shift.max((s.min_radius_km - r_kep).abs() / body.radius_km);
                            if ratio < lowest_converged {
                                lowest_converged = ratio;
                                println!(
                                    "lowest so far: {name} N={n} #{k} {b}: Kepler r_min {ratio:.3} of min radius, J2 solution's {:.3}",
                                    s.min_radius_km / leg.min_radius()
                                );
                            }
                        }
                        Status::Impact => band.1 += 1,
                        _ => band.2 += 1,
                    }
                }
            }
        }
    }
    let total: f64 = bands.iter().map(|b| b.3).sum();
    println!("Kepler r_min / min radius   converged  impact  other   share of fast's time");
    let mut lo = 0.0;
    for (e, b) in edges.iter().zip(&bands) {
        println!(
            "[{lo:.2}, {e:.2})  {:>9} {:>7} {:>6}   {:.3}",
            b.0,
            b.1,
            b.2,
            b.3 / total
        );
        lo = *e;
    }
    println!("largest |r_min(J2 solution) - r_min(Kepler)| on converged legs: {worst_shift:.3} R");
}
