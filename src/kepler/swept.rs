//! The angle a two-body arc sweeps about the central body in a given time, counting whole
//! revolutions: what a Keplerian Lambert solution's revolution count and transfer angle add
//! up to.
//!
//! Source: Kepler's equation in the eccentric anomaly E and the identity
//! `nu = E + 2 atan(beta sin E / (1 - beta cos E))`, `beta = e / (1 + sqrt(1 - e^2))`
//! (e.g. Battin, *An Introduction to the Mathematics and Methods of Astrodynamics*, §4.2),
//! which keeps the true anomaly continuous as E runs past whole turns.

use super::elements::mean_to_eccentric_anomaly;
use super::kepler_propagate::propagate_kepler;
use nalgebra::Vector3;
use std::f64::consts::TAU;

/// The angle, rad, that the two-body arc from [r0, v0] sweeps in `tof_s` (> 0), positive in
/// the sense of the motion: 2 pi N plus the transfer angle for an arc of N whole revolutions.
/// `None` for a state that has no usable orbit (zero angular momentum, non-finite input).
pub fn swept_angle_rad(mu: f64, r0: &Vector3<f64>, v0: &Vector3<f64>, tof_s: f64) -> Option<f64> {
    let r = r0.norm();
    let h = r0.cross(v0);
    if !(r > 0.0 && h.norm() > 0.0 && tof_s.is_finite() && mu > 0.0) {
        return None;
    }
    let inv_a = 2.0 / r - v0.norm_squared() / mu;
    let e_vec = v0.cross(&h) / mu - r0 / r;
    let e = e_vec.norm();
    if inv_a <= 0.0 || e >= 1.0 {
        // Unbound: less than one turn; the angle to the end point in the sense of h.
        let (rf, _) = propagate_kepler(mu, r0, v0, tof_s).ok()?;
        let c = r0.cross(&rf);
        let ang = c.norm().copysign(c.dot(&h)).atan2(r0.dot(&rf));
        return Some(ang.rem_euclid(TAU));
    }
    let a = 1.0 / inv_a;
    let n = (mu * inv_a.powi(3)).sqrt();
    if e < 1e-12 {
        return Some(n * tof_s);
    }
    let cos_e = (1.0 - r * inv_a) / e;
    let sin_e = r0.dot(v0) / (e * (mu * a).sqrt());
    let e0 = sin_e.atan2(cos_e);
    let m0 = e0 - e * e0.sin();
    let e1 = mean_to_eccentric_anomaly(m0 + n * tof_s, e).ok()?;
    let beta = e / (1.0 + (1.0 - e * e).sqrt());
    let nu = |ea: f64| ea + 2.0 * (beta * ea.sin()).atan2(1.0 - beta * ea.cos());
    Some(nu(e1) - nu(e0))
}

/// The periapsis radius, km, of the two-body orbit [r0, v0] when the arc of `tof_s` passes
/// its periapsis (every arc of a whole turn or more does); `None` when it does not, or the
/// state has no usable orbit.
pub fn periapsis_in_arc_km(
    mu: f64,
    r0: &Vector3<f64>,
    v0: &Vector3<f64>,
    tof_s: f64,
) -> Option<f64> {
    let r = r0.norm();
    let h = r0.cross(v0);
    let e_vec = v0.cross(&h) / mu - r0 / r;
    let e = e_vec.norm();
    let p = h.norm_squared() / mu;
    let rp = p / (1.0 + e);
    if !(rp.is_finite() && e > 1e-12) {
        return None;
    }
    // True anomaly of r0, in the sense of the motion.
    let c = e_vec.cross(r0);
    let nu0 = c.norm().copysign(c.dot(&h)).atan2(e_vec.dot(r0));
    let swept = swept_angle_rad(mu, r0, v0, tof_s)?;
    let passes = if e < 1.0 {
        nu0.rem_euclid(TAU) + swept >= TAU
    } else {
        nu0 < 0.0 && nu0 + swept > 0.0
    };
    passes.then_some(rp)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn whole_periods_sweep_whole_turns_and_half_a_period_from_periapsis_sweeps_pi() {
        let mu = 398600.4418;
        let (rp, ra) = (7000.0, 30000.0);
        let a: f64 = 0.5 * (rp + ra);
        let period = TAU * (a.powi(3) / mu).sqrt();
        let vp = (mu * (2.0 / rp - 1.0 / a)).sqrt();
        let r0 = Vector3::new(rp, 0.0, 0.0);
        let v0 = Vector3::new(0.0, vp, 0.0);
        let three = swept_angle_rad(mu, &r0, &v0, 3.0 * period).unwrap();
        assert!((three - 3.0 * TAU).abs() < 1e-9, "{three}");
        let half = swept_angle_rad(mu, &r0, &v0, 2.5 * period).unwrap();
        assert!((half - 2.5 * TAU).abs() < 1e-9, "{half}");
        // Retrograde motion sweeps the same positive angle.
        let back = swept_angle_rad(mu, &r0, &(-v0), 1.25 * period).unwrap();
        let fwd = swept_angle_rad(mu, &r0, &v0, 1.25 * period).unwrap();
        assert!((back - fwd).abs() < 1e-9 && fwd > TAU && fwd < 2.0 * TAU);
        // From an arbitrary point: the angle between the end points, plus the turns.
        let v1 = Vector3::new(-0.8, 0.3 * vp, 0.4);
        let t = 2.3 * period;
        let sw = swept_angle_rad(mu, &r0, &v1, t).unwrap();
        let (rf, _) = propagate_kepler(mu, &r0, &v1, t).unwrap();
        let h = r0.cross(&v1);
        let c = r0.cross(&rf);
        let ang = c
            .norm()
            .copysign(c.dot(&h))
            .atan2(r0.dot(&rf))
            .rem_euclid(TAU);
        let turns = ((sw - ang) / TAU).round();
        assert!((sw - ang - turns * TAU).abs() < 1e-9, "{sw} {ang}");
    }

    #[test]
    fn an_arc_passes_periapsis_when_it_crosses_it() {
        let mu = 398600.4418;
        let (rp, ra) = (7000.0, 30000.0);
        let a: f64 = 0.5 * (rp + ra);
        let period = TAU * (a.powi(3) / mu).sqrt();
        let va = (mu * (2.0 / ra - 1.0 / a)).sqrt();
        // From apoapsis: half a period ends at periapsis, 0.4 of one does not reach it.
        let r0 = Vector3::new(-ra, 0.0, 0.0);
        let v0 = Vector3::new(0.0, -va, 0.0);
        let at = periapsis_in_arc_km(mu, &r0, &v0, 0.55 * period).unwrap();
        assert!((at - rp).abs() < 1e-6 * rp, "{at}");
        assert_eq!(periapsis_in_arc_km(mu, &r0, &v0, 0.4 * period), None);
        assert!(periapsis_in_arc_km(mu, &r0, &v0, 1.2 * period).is_some());
    }
}
