//! A small catalogue of moons on circular orbits, used as tour endpoints.
//!
//! Each moon moves uniformly on a circle of radius `radius_km` with period `period_s`, in a
//! plane inclined by `inclination_rad` to the body's equator (the frame's xy plane) with its
//! ascending node at `raan_rad`; `phase_rad` is its argument of latitude at the scenario
//! epoch. An inclination above 90 degrees is a retrograde orbit (Triton). The speed is
//! 2 pi radius / period, so the catalogue's (observed) period is kept even where J2 and the
//! other moons make it differ from the two-body one.
//!
//! Radii and sidereal periods: NASA/JPL planetary satellite mean elements (ssd.jpl.nasa.gov,
//! rounded); inclinations to the planet's equator (Laplace plane where that is what is
//! tabulated). The Moon's inclination to Earth's equator varies between 18.3 and 28.6 degrees
//! over 18.6 years; the catalogue takes the obliquity, 23.44 degrees. Phases at the epoch are
//! arbitrary defaults (spread so that the shipped tours have sensible geometry); a scenario
//! overrides any of these numbers, or adds moons, in its `[[moons]]` tables.

use crate::Vector3;
use std::f64::consts::TAU;

/// A moon on a circular orbit about its body.
#[derive(Clone, Debug, PartialEq)]
pub struct Moon {
    /// Name, capitalised as usual ("Europa").
    pub name: String,
    /// The lower-case name of the body it orbits.
    pub body: String,
    /// Orbit radius, km.
    pub radius_km: f64,
    /// Sidereal period, s.
    pub period_s: f64,
    /// Inclination to the body's equator, rad (> pi/2: retrograde).
    pub inclination_rad: f64,
    /// Right ascension of the ascending node, rad.
    pub raan_rad: f64,
    /// Argument of latitude at the scenario epoch, rad.
    pub phase_rad: f64,
}

const DAY: f64 = 86400.0;

/// (body, name, radius km, period d, inclination deg, phase deg).
const CATALOGUE: [(&str, &str, f64, f64, f64, f64); 11] = [
    ("jupiter", "Io", 421_700.0, 1.769_138, 0.05, 200.0),
    ("jupiter", "Europa", 671_034.0, 3.551_181, 0.47, 90.0),
    ("jupiter", "Ganymede", 1_070_412.0, 7.154_553, 0.20, 0.0),
    ("jupiter", "Callisto", 1_882_709.0, 16.689_018, 0.19, 300.0),
    ("saturn", "Enceladus", 237_948.0, 1.370_218, 0.02, 0.0),
    ("saturn", "Rhea", 527_108.0, 4.518_212, 0.35, 120.0),
    ("saturn", "Titan", 1_221_870.0, 15.945_421, 0.35, 240.0),
    ("earth", "Moon", 384_400.0, 27.321_661, 23.44, 0.0),
    ("mars", "Phobos", 9_376.0, 0.318_910, 1.09, 0.0),
    ("mars", "Deimos", 23_463.2, 1.262_441, 0.93, 180.0),
    ("neptune", "Triton", 354_759.0, 5.876_854, 156.885, 0.0),
];

/// The built-in moons of `body` (lower-case name), in catalogue order.
pub fn builtin_moons(body: &str) -> Vec<Moon> {
    CATALOGUE
        .iter()
        .filter(|m| m.0 == body)
        .map(|&(b, name, r, p, i, ph)| Moon {
            name: name.to_string(),
            body: b.to_string(),
            radius_km: r,
            period_s: p * DAY,
            inclination_rad: i.to_radians(),
            raan_rad: 0.0,
            phase_rad: ph.to_radians(),
        })
        .collect()
}

impl Moon {
    /// Position (km) and velocity (km/s) at `epoch_s` seconds past the scenario epoch, in the
    /// body's equatorial inertial frame.
    pub fn state_at(&self, epoch_s: f64) -> (Vector3<f64>, Vector3<f64>) {
        let n = TAU / self.period_s;
        let u = self.phase_rad + n * epoch_s;
        let (su, cu) = u.sin_cos();
        let (so, co) = self.raan_rad.sin_cos();
        let (si, ci) = self.inclination_rad.sin_cos();
        // In-plane unit vectors: node direction p and its 90-degree advance q.
        let p = Vector3::new(co, so, 0.0);
        let q = Vector3::new(-so * ci, co * ci, si);
        let r = self.radius_km * (cu * p + su * q);
        let v = self.radius_km * n * (-su * p + cu * q);
        (r, v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circular_motion_has_constant_radius_speed_and_period() {
        for body in ["jupiter", "saturn", "earth", "mars", "neptune"] {
            for m in builtin_moons(body) {
                let (r0, v0) = m.state_at(0.0);
                let (r1, v1) = m.state_at(0.37 * m.period_s);
                let (r2, _) = m.state_at(m.period_s);
                assert!((r0.norm() - m.radius_km).abs() < 1e-6 * m.radius_km);
                assert!((r1.norm() - m.radius_km).abs() < 1e-6 * m.radius_km);
                assert!((v0.norm() - v1.norm()).abs() < 1e-12);
                assert!(r0.dot(&v0).abs() < 1e-6 * m.radius_km * v0.norm());
                assert!((r2 - r0).norm() < 1e-6 * m.radius_km, "{}", m.name);
            }
        }
    }

    #[test]
    fn triton_is_retrograde_and_the_others_prograde() {
        let triton = &builtin_moons("neptune")[0];
        let (r, v) = triton.state_at(100.0);
        assert!(r.cross(&v).z < 0.0);
        let europa = builtin_moons("jupiter")
            .into_iter()
            .find(|m| m.name == "Europa")
            .unwrap();
        let (r, v) = europa.state_at(100.0);
        assert!(r.cross(&v).z > 0.0);
    }

    #[test]
    fn the_speed_is_close_to_the_two_body_circular_speed() {
        // A sanity check of the catalogue's radii and periods against Jupiter's mu.
        let mu = crate::Body::builtin("jupiter").unwrap().mu_km3_s2;
        for m in builtin_moons("jupiter") {
            let (r, v) = m.state_at(0.0);
            let circular = (mu / r.norm()).sqrt();
            assert!((v.norm() / circular - 1.0).abs() < 0.01, "{}", m.name);
        }
    }
}
