//! The independent double-double reference integrator (`src/reference.rs`): exact
//! against analytic two-body motion, and against the heyoka-propagated J2 legs of
//! `tests/data/reference_legs.jsonl`.

use j2lambert::reference;

use reference::{kepler_reference, propagate_reference};
use serde_json::Value;
use std::f64::consts::PI;
use std::time::Instant;

/// (name, mu km^3/s^2, R km, J2), as in the legs' README.
const BODIES: [(&str, f64, f64, f64); 4] = [
    ("jupiter", 1.26686534e8, 71492.0, 1.4736e-2),
    ("earth", 3.986004418e5, 6378.137, 1.08262668e-3),
    ("saturn", 3.7931187e7, 60268.0, 1.6298e-2),
    ("mars", 4.282837e4, 3396.19, 1.96045e-3),
];

fn body(name: &str) -> (f64, f64, f64) {
    let &(_, mu, r, j2) = BODIES
        .iter()
        .find(|b| b.0 == name)
        .unwrap_or_else(|| panic!("unknown body {name}"));
    (mu, r, j2)
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Inertial (r, v) and period from periapsis/apoapsis radii (km) and angles (rad).
#[derive(Clone, Copy)]
struct Orbit {
    rp_km: f64,
    ra_km: f64,
    inc: f64,
    raan: f64,
    argp: f64,
    nu: f64,
}

impl Orbit {
    fn state(&self, mu: f64) -> ([f64; 3], [f64; 3], f64) {
        let a = 0.5 * (self.rp_km + self.ra_km);
        let e = (self.ra_km - self.rp_km) / (self.ra_km + self.rp_km);
        let p = a * (1.0 - e * e);
        let (snu, cnu) = self.nu.sin_cos();
        let r = p / (1.0 + e * cnu);
        let k = (mu / p).sqrt();
        let (so, co) = self.raan.sin_cos();
        let (si, ci) = self.inc.sin_cos();
        let (sw, cw) = self.argp.sin_cos();
        let rot = |x: [f64; 2]| {
            let (x1, y1) = (cw * x[0] - sw * x[1], sw * x[0] + cw * x[1]);
            let (y2, z2) = (ci * y1, si * y1);
            [co * x1 - so * y2, so * x1 + co * y2, z2]
        };
        let period_s = 2.0 * PI * (a * a * a / mu).sqrt();
        (
            rot([r * cnu, r * snu]),
            rot([-k * snu, k * (e + cnu)]),
            period_s,
        )
    }

    /// Mean anomaly (rad, in [0, 2 pi)) at the start.
    fn mean_anomaly(&self) -> f64 {
        let e = (self.ra_km - self.rp_km) / (self.ra_km + self.rp_km);
        let ecc_anom = 2.0 * (((1.0 - e) / (1.0 + e)).sqrt() * (0.5 * self.nu).tan()).atan();
        (ecc_anom - e * ecc_anom.sin()).rem_euclid(2.0 * PI)
    }
}

/// The two orbits of the brief (Jupiter 5 x 30 R, Earth 1.05 x 12 R) and a retrograde inclined
/// Earth orbit, each with its body's (mu, R).
fn two_body_cases() -> Vec<(&'static str, f64, f64, Orbit)> {
    let (mu_j, r_j, _) = body("jupiter");
    let (mu_e, r_e, _) = body("earth");
    vec![
        (
            "jupiter 5 x 30 R",
            mu_j,
            r_j,
            Orbit {
                rp_km: 5.0 * r_j,
                ra_km: 30.0 * r_j,
                inc: 0.3,
                raan: 1.0,
                argp: 2.0,
                nu: 0.5,
            },
        ),
        (
            "earth 1.05 x 12 R",
            mu_e,
            r_e,
            Orbit {
                rp_km: 1.05 * r_e,
                ra_km: 12.0 * r_e,
                inc: 0.9,
                raan: 0.3,
                argp: 0.1,
                nu: 2.0,
            },
        ),
        (
            "earth retrograde 1.5 x 8 R, i = 149 deg",
            mu_e,
            r_e,
            Orbit {
                rp_km: 1.5 * r_e,
                ra_km: 8.0 * r_e,
                inc: 2.6,
                raan: 4.0,
                argp: 1.0,
                nu: 3.0,
            },
        ),
    ]
}

#[test]
fn two_body_matches_kepler_over_10_revolutions() {
    for (name, mu, radius, orbit) in two_body_cases() {
        let (r0, v0, period) = orbit.state(mu);
        let tof = 10.3 * period;
        let arc = propagate_reference(mu, radius, 0.0, r0, v0, tof);
        let (rk, vk) = kepler_reference(mu, r0, v0, tof);
        let (dr, dv) = (dist(arc.r, rk), dist(arc.v, vk));
        println!(
            "{name}: |dr| {dr:.2e} km, |dv| {dv:.2e} km/s, {} steps",
            arc.steps
        );
        assert!(dr < 1e-8, "{name}: |dr| = {dr:e} km");
        assert!(dv < 1e-11, "{name}: |dv| = {dv:e} km/s");
    }
}

#[test]
fn min_radius_is_the_periapsis_for_two_body() {
    for (name, mu, radius, orbit) in two_body_cases() {
        // From the case's true anomaly and from just before periapsis (5.9 rad).
        for nu in [orbit.nu, 5.9] {
            let orbit = Orbit { nu, ..orbit };
            let (r0, v0, period) = orbit.state(mu);
            for frac in [0.1, 0.4, 1.0, 3.7] {
                let arc = propagate_reference(mu, radius, 0.0, r0, v0, frac * period);
                let (rk, _) = kepler_reference(mu, r0, v0, frac * period);
                // Periapsis lies on the arc when the mean anomaly passes 2 pi.
                let passes = orbit.mean_anomaly() + frac * 2.0 * PI > 2.0 * PI;
                let r_ends = dist(r0, [0.0; 3]).min(dist(rk, [0.0; 3]));
                let expected = if passes { orbit.rp_km } else { r_ends };
                let rel = arc.min_radius_km / expected - 1.0;
                println!(
                    "{name}, nu0 {nu}, {frac} T: periapsis passed {passes}, min radius {:.6} km, rel {rel:.1e}",
                    arc.min_radius_km
                );
                assert!(rel.abs() < 1e-6, "{name}, nu0 {nu}, {frac} T: rel {rel:e}");
            }
        }
    }
}

/// One shared leg: (r0, v0_true) over tof should land on (rf, vf_true).
struct Leg {
    id: String,
    body: String,
    revs: u64,
    r0: [f64; 3],
    v0: [f64; 3],
    rf: [f64; 3],
    vf: [f64; 3],
    tof_s: f64,
    rp_km: f64,
}

fn vec3(v: &Value) -> [f64; 3] {
    let a = v.as_array().expect("3-vector");
    assert_eq!(a.len(), 3);
    std::array::from_fn(|i| a[i].as_f64().expect("number"))
}

fn legs() -> Vec<Leg> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/reference_legs.jsonl"
    );
    let text = std::fs::read_to_string(path).expect("reference legs");
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let j: Value = serde_json::from_str(l).expect("leg JSON");
            let body = j["body"].as_str().expect("body").to_string();
            let (_, radius, _) = self::body(&body);
            Leg {
                id: j["id"].as_str().expect("id").to_string(),
                revs: j["revs"].as_u64().expect("revs"),
                r0: vec3(&j["r0"]),
                v0: vec3(&j["v0_true"]),
                rf: vec3(&j["rf"]),
                vf: vec3(&j["vf_true"]),
                tof_s: j["tof"].as_f64().expect("tof"),
                rp_km: j["elements"]["rp_R"].as_f64().expect("rp_R") * radius,
                body,
            }
        })
        .collect()
}

fn median(mut x: Vec<f64>) -> f64 {
    x.sort_by(f64::total_cmp);
    x[x.len() / 2]
}

/// One propagated leg's deviation from the heyoka arrival.
struct Row<'a> {
    leg: &'a Leg,
    dr_km: f64,
    dv_kms: f64,
    secs: f64,
}

fn print_stats(label: &str, rows: &[&Row]) {
    if rows.is_empty() {
        return;
    }
    let dr: Vec<f64> = rows.iter().map(|r| r.dr_km).collect();
    let dv: Vec<f64> = rows.iter().map(|r| r.dv_kms).collect();
    let slowest = rows.iter().map(|r| r.secs).fold(0.0, f64::max);
    println!(
        "{label:<10} {:>3} legs  |dr| max {:.2e} median {:.2e} km  |dv| max {:.2e} median {:.2e} km/s  slowest {slowest:.3} s",
        rows.len(),
        dr.iter().copied().fold(0.0, f64::max),
        median(dr),
        dv.iter().copied().fold(0.0, f64::max),
        median(dv)
    );
}

/// Propagates every `stride`-th leg, prints max/median deviations per body and per N band, and
/// checks the 1 cm / 1e-9 km/s agreement (the heyoka arrivals are good to ~1e-6 km).
fn check_legs(stride: usize) {
    let legs = legs();
    assert_eq!(legs.len(), 540);
    let mut rows = Vec::new();
    for leg in legs.iter().step_by(stride) {
        let (mu, radius, j2) = body(&leg.body);
        let start = Instant::now();
        let arc = propagate_reference(mu, radius, j2, leg.r0, leg.v0, leg.tof_s);
        let secs = start.elapsed().as_secs_f64();
        // J2 moves periapsis by far less than 1 %.
        let lowest = leg.rp_km.min(dist(leg.r0, [0.0; 3]));
        assert!(
            arc.min_radius_km > 0.99 * lowest && arc.min_radius_km > radius,
            "{}: min radius {} km, rp {} km",
            leg.id,
            arc.min_radius_km,
            leg.rp_km
        );
        rows.push(Row {
            leg,
            dr_km: dist(arc.r, leg.rf),
            dv_kms: dist(arc.v, leg.vf),
            secs,
        });
    }
    for (name, ..) in BODIES {
        let of_body: Vec<&Row> = rows.iter().filter(|r| r.leg.body == name).collect();
        print_stats(name, &of_body);
        for (lo, hi) in [(0, 4), (5, 9), (10, 14), (15, 20)] {
            let band: Vec<&Row> = of_body
                .iter()
                .copied()
                .filter(|r| (lo..=hi).contains(&r.leg.revs))
                .collect();
            print_stats(&format!("  N {lo}-{hi}"), &band);
        }
    }
    let mut worst: Vec<&Row> = rows.iter().collect();
    worst.sort_by(|a, b| b.dr_km.total_cmp(&a.dr_km));
    for r in worst.iter().take(5) {
        let (_, radius, _) = body(&r.leg.body);
        println!(
            "worst: {} N {} rp {:.2} R  |dr| {:.2e} km  |dv| {:.2e} km/s",
            r.leg.id,
            r.leg.revs,
            r.leg.rp_km / radius,
            r.dr_km,
            r.dv_kms
        );
    }
    for r in &rows {
        assert!(r.dr_km < 1e-5, "{}: |dr| = {:e} km", r.leg.id, r.dr_km);
        assert!(r.dv_kms < 1e-9, "{}: |dv| = {:e} km/s", r.leg.id, r.dv_kms);
    }
}

#[test]
fn matches_a_sample_of_the_reference_legs() {
    check_legs(5);
}

#[test]
#[ignore = "slow: all 540 reference legs"]
fn matches_all_reference_legs() {
    check_legs(1);
}
