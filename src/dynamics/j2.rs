//! Point-mass plus J2 gravity: acceleration, its analytic gradient and the potential energy.
//!
//! Source: the zonal-harmonic expansion of the gravity potential truncated at degree 2,
//! e.g. Vallado, *Fundamentals of Astrodynamics and Applications*, 4th ed., §8.6.1 (eq. 8-30
//! ff.) and Montenbruck & Gill, *Satellite Orbits*, §3.2. It is also Eq. (1) of Yang et al.
//! (2022).
//!
//! Conventions: body-centred inertial frame with z along the spin axis (the J2 field is
//! axially symmetric, so it has no dependence on the body's rotation angle); position in km,
//! velocity in km/s, acceleration in km/s^2, potential energy per unit mass in km^2/s^2,
//! gradient in 1/s^2. `R` is the reference (equatorial) radius J2 goes with.
//!
//! With `s = z/r` (sine of the geocentric latitude) and `P2(s) = (3 s^2 - 1)/2`, the
//! gravitational potential energy per unit mass is
//!
//! ```text
//! U(r) = -mu/r [1 - J2 (R/r)^2 P2(s)]
//!      = -mu/r + mu J2 R^2 / (2 r^3) (3 z^2/r^2 - 1)
//! ```
//!
//! and the acceleration is `a = -grad U`:
//!
//! ```text
//! a_x = -mu x / r^3 [1 + 3/2 J2 (R/r)^2 (1 - 5 z^2/r^2)]
//! a_y = -mu y / r^3 [1 + 3/2 J2 (R/r)^2 (1 - 5 z^2/r^2)]
//! a_z = -mu z / r^3 [1 + 3/2 J2 (R/r)^2 (3 - 5 z^2/r^2)]
//! ```
//!
//! so the conserved specific energy is `E = v^2/2 + U(r)`; note the sign of the J2 term:
//! `+ mu J2 R^2/(2 r^3) (3 z^2/r^2 - 1)` (checked against `a = -grad U` by the unit tests
//! below). Writing `C = 3/2 mu J2 R^2`, the acceleration is
//! `a = -mu r/r^3 - C [(1/r^5 - 5 z^2/r^7) r + (2 z/r^5) e_z]`, which the gradient below
//! differentiates term by term; the gradient is symmetric (it is minus the Hessian of `U`).

use crate::body::Body;
use nalgebra::{Matrix3, Vector3};

/// The gravity field of one body: point mass plus the J2 zonal term. Cheap to copy; build it
/// once per propagation with [`J2Gravity::new`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct J2Gravity {
    /// Gravitational parameter, km^3/s^2.
    pub mu_km3_s2: f64,
    /// Reference radius of J2, km.
    pub radius_km: f64,
    /// Second zonal harmonic (dimensionless).
    pub j2: f64,
    /// `3/2 mu J2 R^2`, km^5/s^2 (cached).
    c_j2: f64,
}

impl J2Gravity {
    /// The field of `body`.
    pub fn new(body: &Body) -> Self {
        Self::from_constants(body.mu_km3_s2, body.radius_km, body.j2)
    }

    /// The field for explicit constants: mu in km^3/s^2, radius in km, J2 dimensionless.
    pub fn from_constants(mu_km3_s2: f64, radius_km: f64, j2: f64) -> Self {
        J2Gravity {
            mu_km3_s2,
            radius_km,
            j2,
            c_j2: 1.5 * mu_km3_s2 * j2 * radius_km * radius_km,
        }
    }

    /// Acceleration at position `r` (km), km/s^2. Not finite at `r = 0`.
    #[inline(always)]
    pub fn acceleration(&self, r: &Vector3<f64>) -> Vector3<f64> {
        let (x, y, z) = (r[0], r[1], r[2]);
        let r2 = x * x + y * y + z * z;
        // sqrt and division side by side rather than chained: the RK stages are a serial
        // dependency chain, so the latency of this function is what the integrator pays.
        let inv_r2 = 1.0 / r2;
        let inv_r = r2.sqrt() * inv_r2;
        let inv_r3 = inv_r * inv_r2;
        let inv_r5 = inv_r3 * inv_r2;
        let z2_r2 = z * z * inv_r2;
        // a = -mu r / r^3 - C [(1 - 5 z^2/r^2)/r^5 r + 2 z / r^5 e_z]
        let common = -self.mu_km3_s2 * inv_r3 - self.c_j2 * inv_r5 * (1.0 - 5.0 * z2_r2);
        Vector3::new(
            common * x,
            common * y,
            common * z - 2.0 * self.c_j2 * inv_r5 * z,
        )
    }

    /// Acceleration (km/s^2) and its gradient `da/dr` (1/s^2, symmetric), sharing the work.
    #[inline(always)]
    pub fn acceleration_and_gradient(&self, r: &Vector3<f64>) -> (Vector3<f64>, Matrix3<f64>) {
        let (x, y, z) = (r[0], r[1], r[2]);
        let mu = self.mu_km3_s2;
        let c = self.c_j2;
        let r2 = x * x + y * y + z * z;
        let inv_r2 = 1.0 / r2;
        let inv_r = r2.sqrt() * inv_r2;
        let inv_r3 = inv_r * inv_r2;
        let inv_r5 = inv_r3 * inv_r2;
        let inv_r7 = inv_r5 * inv_r2;
        let z2_r2 = z * z * inv_r2;

        // g = 1/r^5 - 5 z^2/r^7, the scalar multiplying r in the J2 term.
        let g = inv_r5 * (1.0 - 5.0 * z2_r2);
        let common = -mu * inv_r3 - c * g;
        let acc = Vector3::new(common * x, common * y, common * z - 2.0 * c * inv_r5 * z);

        // G_ij = -mu (d_ij/r^3 - 3 r_i r_j/r^5)
        //        - C [ g d_ij + r_i r_j (-5/r^7 + 35 z^2/r^9)
        //              - 10 z/r^7 (r_i d_jz + r_j d_iz) + 2/r^5 d_iz d_jz ]
        let diag = -mu * inv_r3 - c * g;
        let rr = 3.0 * mu * inv_r5 - c * inv_r7 * (-5.0 + 35.0 * z2_r2);
        let cross = 10.0 * c * inv_r7 * z; // coefficient of (r_i d_jz + r_j d_iz)
        let zz = -2.0 * c * inv_r5;

        let gxx = diag + rr * x * x;
        let gyy = diag + rr * y * y;
        let gxy = rr * x * y;
        let gxz = rr * x * z + cross * x;
        let gyz = rr * y * z + cross * y;
        let gzz = diag + rr * z * z + 2.0 * cross * z + zz;
        let grad = Matrix3::new(gxx, gxy, gxz, gxy, gyy, gyz, gxz, gyz, gzz);
        (acc, grad)
    }

    /// Gradient `da/dr` of the acceleration at `r` (km), 1/s^2; `grad[(i, j)] = d a_i / d r_j`.
    pub fn gradient(&self, r: &Vector3<f64>) -> Matrix3<f64> {
        self.acceleration_and_gradient(r).1
    }

    /// Potential energy per unit mass `U(r) = -mu/r + mu J2 R^2/(2 r^3) (3 z^2/r^2 - 1)`,
    /// km^2/s^2, so that the acceleration is `-grad U`.
    pub fn potential(&self, r: &Vector3<f64>) -> f64 {
        let rn = r.norm();
        let s = r[2] / rn;
        let p2 = 0.5 * (3.0 * s * s - 1.0);
        let rr = self.radius_km / rn;
        -self.mu_km3_s2 / rn * (1.0 - self.j2 * rr * rr * p2)
    }

    /// Specific orbital energy `v^2/2 + U(r)`, km^2/s^2 (conserved by the J2 dynamics).
    pub fn energy(&self, r: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
        0.5 * v.norm_squared() + self.potential(r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    fn jupiter() -> J2Gravity {
        J2Gravity::new(&Body::builtin("jupiter").unwrap())
    }

    /// Random positions between 1.1 and 40 radii, in all directions (including near the poles).
    fn random_positions(n: usize, seed: u64) -> Vec<Vector3<f64>> {
        let g = jupiter();
        let mut rng = Rng::new(seed);
        let mut out = vec![
            Vector3::new(0.0, 0.0, 3.0 * g.radius_km),
            Vector3::new(2.0 * g.radius_km, 0.0, 0.0),
        ];
        while out.len() < n {
            let d = Vector3::new(rng.normal(), rng.normal(), rng.normal()).normalize();
            out.push(d * rng.range(1.1, 40.0) * g.radius_km);
        }
        out
    }

    #[test]
    fn gradient_matches_central_differences_of_acceleration() {
        let g = jupiter();
        for r in random_positions(50, 11) {
            let grad = g.gradient(&r);
            let h = 1e-4 * r.norm();
            let mut fd = Matrix3::zeros();
            for j in 0..3 {
                let mut e = Vector3::zeros();
                e[j] = h;
                let col = (g.acceleration(&(r + e)) - g.acceleration(&(r - e))) / (2.0 * h);
                fd.set_column(j, &col);
            }
            let err = (grad - fd).norm() / grad.norm();
            assert!(err < 1e-7, "r = {r:?}: relative gradient error {err:e}");
            assert!((grad - grad.transpose()).norm() <= 1e-15 * grad.norm());
        }
    }

    #[test]
    fn acceleration_is_minus_gradient_of_potential() {
        let g = jupiter();
        for r in random_positions(50, 12) {
            let a = g.acceleration(&r);
            let h = 1e-5 * r.norm();
            let mut fd = Vector3::zeros();
            for j in 0..3 {
                let mut e = Vector3::zeros();
                e[j] = h;
                fd[j] = -(g.potential(&(r + e)) - g.potential(&(r - e))) / (2.0 * h);
            }
            let err = (a - fd).norm() / a.norm();
            assert!(err < 1e-8, "r = {r:?}: relative error {err:e}");
        }
    }

    #[test]
    fn acceleration_matches_textbook_component_form_and_shared_path() {
        let g = jupiter();
        let (mu, rr, j2) = (g.mu_km3_s2, g.radius_km, g.j2);
        for r in random_positions(20, 13) {
            let rn = r.norm();
            let k = 1.5 * j2 * (rr / rn).powi(2);
            let z2 = (r[2] / rn).powi(2);
            let f = -mu / rn.powi(3);
            let want = Vector3::new(
                f * r[0] * (1.0 + k * (1.0 - 5.0 * z2)),
                f * r[1] * (1.0 + k * (1.0 - 5.0 * z2)),
                f * r[2] * (1.0 + k * (3.0 - 5.0 * z2)),
            );
            let a = g.acceleration(&r);
            assert!(
                (a - want).norm() <= 1e-14 * want.norm(),
                "{a:?} vs {want:?}"
            );
            let (a2, _) = g.acceleration_and_gradient(&r);
            assert!((a - a2).norm() <= 1e-15 * a.norm());
        }
    }

    #[test]
    fn j2_flattening_signs() {
        // On the equator J2 pulls harder than the point mass; over the pole it pulls less.
        let g = jupiter();
        let pm = J2Gravity::from_constants(g.mu_km3_s2, g.radius_km, 0.0);
        let eq = Vector3::new(2.0 * g.radius_km, 0.0, 0.0);
        let pole = Vector3::new(0.0, 0.0, 2.0 * g.radius_km);
        assert!(g.acceleration(&eq).norm() > pm.acceleration(&eq).norm());
        assert!(g.acceleration(&pole).norm() < pm.acceleration(&pole).norm());
        assert!(g.potential(&eq) < pm.potential(&eq));
        assert!(g.potential(&pole) > pm.potential(&pole));
    }
}
