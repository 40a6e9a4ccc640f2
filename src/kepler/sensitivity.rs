//! Two-body sensitivity of the arrival position to the departure velocity, d r_f / d v0
//! (the upper-right 3x3 block of the Keplerian state-transition matrix), in closed form from
//! one universal-variable solve (Battin, *An Introduction to the Mathematics and Methods of
//! Astrodynamics*, rev. ed. 1999, sec. 9.7).
//!
//! One Kepler solve and a few outer products: about a fifth of the six solves that central
//! differences took, and accurate to rounding instead of about 1e-7. Central differences stay
//! as the fallback for the near-collision hyperbolas that one solve cannot resolve, and as the
//! tests' check.

use super::kepler_propagate::{
    KeplerError, SPLIT_NOISE, check_dt, check_mu, check_vec, kepler_step, propagate_kepler, stumpff,
};
use nalgebra::{Matrix3, Vector3};

/// d r_f / d v0 of the two-body arc [r0, v0] over `dt_s` (s), in s (km per km/s).
///
/// Battin's eq. (9.84): with Lagrange's F, G and the universal functions U_n of the whole
/// arc's universal anomaly chi (whole revolutions included, which is where the secular growth
/// comes from),
/// `R = (r0/mu)(1 - F)[(r - r0) v0^T - (v - v0) r0^T] + (C/mu) v v0^T + G I`,
/// `C = (3 U5 - chi U4 - sqrt(mu) t U2) / sqrt(mu)`.
pub fn position_velocity_sensitivity(
    mu: f64,
    r0: &Vector3<f64>,
    v0: &Vector3<f64>,
    dt_s: f64,
) -> Result<Matrix3<f64>, KeplerError> {
    check_mu(mu)?;
    check_vec("r0", r0, true)?;
    check_vec("v0", v0, false)?;
    check_dt(dt_s)?;
    let step = match kepler_step(mu, r0, v0, dt_s) {
        Ok(s) if s.noise <= SPLIT_NOISE && s.chi.is_finite() => s,
        _ => return central_differences(mu, r0, v0, dt_s),
    };
    let (chi, alpha) = (step.chi, step.alpha);
    let psi = alpha * chi * chi;
    let (c2, c3) = stumpff(psi);
    let (c4, c5) = stumpff45(psi, c2, c3);
    let chi2 = chi * chi;
    let u2 = chi2 * c2;
    let u4 = chi2 * chi2 * c4;
    let u5 = chi2 * chi2 * chi * c5;
    let sqmu = mu.sqrt();
    let r0n = r0.norm();
    let f = 1.0 - u2 / r0n;
    let g = dt_s - chi2 * chi * c3 / sqmu;
    let c = (3.0 * u5 - chi * u4 - sqmu * dt_s * u2) / sqmu;
    let (r, v) = (step.r, step.v);
    let m = ((r - r0) * v0.transpose() - (v - v0) * r0.transpose()) * (r0n / mu * (1.0 - f))
        + v * v0.transpose() * (c / mu)
        + Matrix3::identity() * g;
    if m.iter().all(|x| x.is_finite()) {
        Ok(m)
    } else {
        central_differences(mu, r0, v0, dt_s)
    }
}

/// Stumpff's c4 = (1/2 - c2)/psi and c5 = (1/6 - c3)/psi, by their series where that
/// difference would cancel.
fn stumpff45(psi: f64, c2: f64, c3: f64) -> (f64, f64) {
    if psi.abs() < 1.0 {
        // c4 = sum (-psi)^k/(2k+4)!, c5 = sum (-psi)^k/(2k+5)!; 12 terms reach 1/29!.
        let (mut t4, mut t5) = (1.0 / 24.0, 1.0 / 120.0);
        let (mut c4, mut c5) = (t4, t5);
        for k in 1..12 {
            let k = k as f64;
            t4 *= -psi / ((2.0 * k + 3.0) * (2.0 * k + 4.0));
            t5 *= -psi / ((2.0 * k + 4.0) * (2.0 * k + 5.0));
            c4 += t4;
            c5 += t5;
        }
        (c4, c5)
    } else {
        ((0.5 - c2) / psi, (1.0 / 6.0 - c3) / psi)
    }
}

/// d r_f / d v0 by central differences of [`propagate_kepler`] (six solves; about 1e-7
/// relative).
pub fn central_differences(
    mu: f64,
    r0: &Vector3<f64>,
    v0: &Vector3<f64>,
    dt_s: f64,
) -> Result<Matrix3<f64>, KeplerError> {
    let h = 1e-7 * v0.norm().max(1e-3);
    let mut m = Matrix3::zeros();
    for j in 0..3 {
        let mut dv = Vector3::zeros();
        dv[j] = h;
        let (rp, _) = propagate_kepler(mu, r0, &(v0 + dv), dt_s)?;
        let (rm, _) = propagate_kepler(mu, r0, &(v0 - dv), dt_s)?;
        m.set_column(j, &((rp - rm) / (2.0 * h)));
    }
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    /// Random arcs (ellipses of 0 to 20 revolutions, hyperbolas, near-parabolas, backward
    /// steps): the closed form agrees with central differences to their own accuracy.
    #[test]
    fn closed_form_matches_central_differences() {
        let mu = 1.266_865_34e8;
        let mut rng = Rng::new(11);
        let mut worst: f64 = 0.0;
        let mut checked = 0;
        let unit = |rng: &mut Rng| {
            Vector3::new(
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            )
            .normalize()
        };
        for case in 0..600 {
            let r = rng.range(7.5e4, 2.0e6);
            let r0 = unit(&mut rng) * r;
            let vesc = (2.0 * mu / r).sqrt();
            // Speeds from deep ellipses through parabolic to hyperbolic.
            let speed = vesc
                * match case % 4 {
                    0 => rng.range(0.3, 0.95),
                    1 => rng.range(0.98, 1.02),
                    2 => rng.range(1.05, 2.0),
                    _ => rng.range(0.5, 0.8),
                };
            let v0 = unit(&mut rng) * speed;
            let alpha = 2.0 / r - speed * speed / mu;
            let period = if alpha > 0.0 {
                std::f64::consts::TAU / (mu.sqrt() * alpha.powf(1.5))
            } else {
                1.0e6
            };
            let dt = period
                * rng.range(0.01, if case % 4 == 3 { 20.0 } else { 2.0 })
                * if case % 7 == 0 { -1.0 } else { 1.0 };
            let Ok(fd) = central_differences(mu, &r0, &v0, dt) else {
                continue;
            };
            let m = position_velocity_sensitivity(mu, &r0, &v0, dt).unwrap();
            let err = (m - fd).norm() / fd.norm();
            worst = worst.max(err);
            checked += 1;
            assert!(err < 1e-5, "case {case}: {err:e}\n{m}\n{fd}");
        }
        eprintln!("closed form vs central differences: {checked} arcs, worst {worst:.2e}");
        assert!(checked > 550 && worst > 0.0, "{checked} arcs checked");
    }

    #[test]
    fn bad_input_is_named() {
        let r0 = Vector3::new(7000.0, 0.0, 0.0);
        let v0 = Vector3::new(0.0, 7.5, 0.0);
        for (mu, r0, dt, field) in [
            (-1.0, r0, 10.0, "mu"),
            (398600.0, Vector3::zeros(), 10.0, "r0"),
            (398600.0, r0, f64::NAN, "dt_s"),
        ] {
            let e = position_velocity_sensitivity(mu, &r0, &v0, dt).unwrap_err();
            assert!(e.to_string().contains(field), "{e}");
        }
    }

    #[test]
    fn short_arcs_move_like_free_flight_and_long_ones_are_consistent() {
        let mu = 398600.4418;
        let r0 = Vector3::new(7000.0, 100.0, -300.0);
        let v0 = Vector3::new(0.1, 7.4, 1.0);
        // Over a very short time, r_f ~ r0 + v0 t: the sensitivity is t times identity.
        let m = position_velocity_sensitivity(mu, &r0, &v0, 1.0).unwrap();
        assert!((m - Matrix3::identity()).norm() < 1e-4, "{m}");
        // A finite velocity change agrees with the linearisation to second order.
        let dt = 20000.0;
        let m = position_velocity_sensitivity(mu, &r0, &v0, dt).unwrap();
        let dv = Vector3::new(1e-5, -2e-5, 1.5e-5);
        let (a, _) = propagate_kepler(mu, &r0, &(v0 + dv), dt).unwrap();
        let (b, _) = propagate_kepler(mu, &r0, &v0, dt).unwrap();
        let lin = m * dv;
        assert!(
            ((a - b) - lin).norm() < 1e-3 * lin.norm(),
            "{} vs {}",
            a - b,
            lin
        );
    }
}
