//! Two-body sensitivity of the arrival position to the departure velocity, d r_f / d v0
//! (the upper-right 3x3 block of the Keplerian state-transition matrix), by central
//! differences of the universal-variable propagation [`propagate_kepler`].
//!
//! Central differences of an analytic propagation cost six Kepler solves (a few
//! microseconds) and are accurate to about 1e-7 relative with the step used here, ample for
//! an approximate Jacobian or a linearised correction.

use super::kepler_propagate::{KeplerError, propagate_kepler};
use nalgebra::{Matrix3, Vector3};

/// d r_f / d v0 of the two-body arc [r0, v0] over `dt_s` (s), in s (km per km/s).
pub fn position_velocity_sensitivity(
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
