//! Classical osculating orbital elements <-> Cartesian state, and anomaly conversions.
//!
//! Source: Vallado, *Fundamentals of Astrodynamics and Applications*, 4th ed. (2013),
//! Algorithms 9 (RV2COE) and 10 (COE2RV), §2.2 (Kepler's equation); the singular-case
//! conventions are Vallado's "special cases", restated with one rule for every angle.
//!
//! Conventions (units km, km/s, rad; `mu` in km^3/s^2):
//! - `a_km` > 0 for ellipses, < 0 for hyperbolas; parabolic (zero energy) and rectilinear
//!   (zero angular momentum) states have no classical elements and are errors.
//! - `i_rad` in [0, pi]; `raan_rad`, `argp_rad` in [0, 2 pi); `nu_rad` in [0, 2 pi) for ellipses
//!   and in (-pi, pi) for hyperbolas.
//! - Every in-plane angle is measured in the plane of the orbit, in the sense of motion (about the
//!   angular momentum h): from the ascending node to periapsis (argp), from periapsis to the
//!   position (nu).
//! - Equatorial orbits (sin i < 1e-11, prograde or retrograde): the node is undefined; then
//!   raan = 0 and the x axis plays the node, so argp is the longitude of periapsis (measured in
//!   the sense of motion) and argp + nu the true longitude.
//! - Circular orbits (e < 1e-11): periapsis is undefined; then argp = 0 and nu is the argument
//!   of latitude (angle from the node, or from the x axis if also equatorial: the true longitude).
//!
//! These conventions make [`state_from_elements`] an exact inverse of [`elements_from_state`],
//! with no NaN in the singular cases.
//!
//! Anomalies: for ellipses E (eccentric) and M (mean) with M = E - e sin E; for hyperbolas the
//! hyperbolic anomaly H with M = e sinh H - H. Elliptic conversions keep the revolution: a true
//! anomaly nu + 2 pi k maps to M + 2 pi k, and back.

use super::kepler_propagate::{KeplerError, check_mu, check_vec, fmt_vec};
use crate::Vector3;
use std::f64::consts::{PI, TAU};

/// Below this eccentricity an orbit is treated as circular.
pub const CIRCULAR_E: f64 = 1e-11;
/// Below this sin(i) an orbit is treated as equatorial.
pub const EQUATORIAL_SIN_I: f64 = 1e-11;

/// Classical osculating elements. See the module documentation for conventions.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Elements {
    /// Semi-major axis, km (negative for hyperbolas).
    pub a_km: f64,
    /// Eccentricity.
    pub e: f64,
    /// Inclination, rad, in [0, pi].
    pub i_rad: f64,
    /// Right ascension of the ascending node, rad.
    pub raan_rad: f64,
    /// Argument of periapsis, rad.
    pub argp_rad: f64,
    /// True anomaly, rad.
    pub nu_rad: f64,
}

impl Elements {
    /// Semi-latus rectum a (1 - e^2), km.
    pub fn p_km(&self) -> f64 {
        self.a_km * (1.0 - self.e * self.e)
    }

    /// Mean motion sqrt(mu / |a|^3), rad/s.
    pub fn mean_motion(&self, mu: f64) -> f64 {
        (mu / self.a_km.abs().powi(3)).sqrt()
    }

    /// Period 2 pi sqrt(a^3/mu), s (infinite for hyperbolas).
    pub fn period_s(&self, mu: f64) -> f64 {
        if self.e < 1.0 && self.a_km > 0.0 {
            TAU / self.mean_motion(mu)
        } else {
            f64::INFINITY
        }
    }
}

/// (a, e) of an ellipse with periapsis radius `rp` and apoapsis radius `ra` (0 < rp <= ra).
pub fn from_rp_ra(rp: f64, ra: f64) -> (f64, f64) {
    ((rp + ra) / 2.0, (ra - rp) / (ra + rp))
}

/// `x` wrapped into [0, 2 pi).
pub(crate) fn wrap_tau(x: f64) -> f64 {
    let y = x.rem_euclid(TAU);
    if y >= TAU { 0.0 } else { y }
}

/// `x` wrapped into (-pi, pi].
pub(crate) fn wrap_pi(x: f64) -> f64 {
    let y = wrap_tau(x);
    if y > PI { y - TAU } else { y }
}

/// Angle from `a` to `b` about the unit normal `h`, in [0, 2 pi).
fn angle_about(a: &Vector3<f64>, b: &Vector3<f64>, h: &Vector3<f64>) -> f64 {
    wrap_tau(h.dot(&a.cross(b)).atan2(a.dot(b)))
}

/// Osculating elements of the state (`r` km, `v` km/s) under `mu`.
pub fn elements_from_state(
    mu: f64,
    r: &Vector3<f64>,
    v: &Vector3<f64>,
) -> Result<Elements, KeplerError> {
    check_mu(mu)?;
    check_vec("r", r, true)?;
    check_vec("v", v, false)?;
    let rn = r.norm();
    let h = r.cross(v);
    let hn = h.norm();
    if hn <= 1e-14 * rn * v.norm() || hn == 0.0 {
        return Err(KeplerError::Unrepresentable(format!(
            "rectilinear state (r = {} km, v = {} km/s, zero angular momentum) has no \
             classical elements",
            fmt_vec(r),
            fmt_vec(v)
        )));
    }
    let alpha = 2.0 / rn - v.norm_squared() / mu;
    let a = 1.0 / alpha;
    if !a.is_finite() {
        return Err(KeplerError::Unrepresentable(
            "parabolic state (zero energy) has no finite semi-major axis".into(),
        ));
    }
    let hh = h / hn;
    let e_vec = (r * (v.norm_squared() - mu / rn) - v * r.dot(v)) / mu;
    let e = e_vec.norm();
    let i = hh.x.hypot(hh.y).atan2(hh.z);
    let node = Vector3::new(-hh.y, hh.x, 0.0);
    let nn = node.norm();
    let (raan, n_hat) = if nn > EQUATORIAL_SIN_I {
        let n_hat = node / nn;
        (wrap_tau(n_hat.y.atan2(n_hat.x)), n_hat)
    } else {
        (0.0, Vector3::x())
    };
    let (argp, mut nu) = if e > CIRCULAR_E {
        let e_hat = e_vec / e;
        (
            angle_about(&n_hat, &e_hat, &hh),
            angle_about(&e_hat, r, &hh),
        )
    } else {
        (0.0, angle_about(&n_hat, r, &hh))
    };
    if e > 1.0 {
        nu = wrap_pi(nu);
    }
    Ok(Elements {
        a_km: a,
        e,
        i_rad: i,
        raan_rad: raan,
        argp_rad: argp,
        nu_rad: nu,
    })
}

/// Cartesian state (r km, v km/s) of the elements under `mu`.
///
/// Errors: non-finite fields, e < 0, e = 1 (parabolic: use a state), a of the wrong sign for
/// the eccentricity, or a hyperbolic true anomaly beyond the asymptotes.
pub fn state_from_elements(
    mu: f64,
    el: &Elements,
) -> Result<(Vector3<f64>, Vector3<f64>), KeplerError> {
    check_mu(mu)?;
    let fields = [
        ("a_km", el.a_km),
        ("e", el.e),
        ("i_rad", el.i_rad),
        ("raan_rad", el.raan_rad),
        ("argp_rad", el.argp_rad),
        ("nu_rad", el.nu_rad),
    ];
    for (field, value) in fields {
        if !value.is_finite() {
            return Err(KeplerError::Invalid {
                field,
                what: "finite",
                value: value.to_string(),
            });
        }
    }
    if el.e < 0.0 || el.e == 1.0 {
        return Err(KeplerError::Invalid {
            field: "e",
            what: ">= 0 and != 1",
            value: el.e.to_string(),
        });
    }
    if (el.e < 1.0) != (el.a_km > 0.0) {
        return Err(KeplerError::Invalid {
            field: "a_km",
            what: "positive for e < 1 and negative for e > 1",
            value: el.a_km.to_string(),
        });
    }
    let p = el.p_km();
    let (snu, cnu) = el.nu_rad.sin_cos();
    let denom = 1.0 + el.e * cnu;
    if denom <= 0.0 {
        return Err(KeplerError::Invalid {
            field: "nu_rad",
            what: "inside the hyperbola's asymptotes (1 + e cos nu > 0)",
            value: el.nu_rad.to_string(),
        });
    }
    let rn = p / denom;
    let vs = (mu / p).sqrt();
    let (r_p, r_q) = (rn * cnu, rn * snu);
    let (v_p, v_q) = (-vs * snu, vs * (el.e + cnu));
    let (so, co) = el.raan_rad.sin_cos();
    let (sw, cw) = el.argp_rad.sin_cos();
    let (si, ci) = el.i_rad.sin_cos();
    let pv = Vector3::new(co * cw - so * sw * ci, so * cw + co * sw * ci, sw * si);
    let qv = Vector3::new(-co * sw - so * cw * ci, -so * sw + co * cw * ci, cw * si);
    Ok((pv * r_p + qv * r_q, pv * v_p + qv * v_q))
}

fn check_e(e: f64) -> Result<(), KeplerError> {
    if e.is_finite() && e >= 0.0 && e != 1.0 {
        Ok(())
    } else {
        Err(KeplerError::Invalid {
            field: "e",
            what: "finite, >= 0 and != 1",
            value: e.to_string(),
        })
    }
}

fn check_angle(field: &'static str, x: f64) -> Result<(), KeplerError> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(KeplerError::Invalid {
            field,
            what: "finite",
            value: x.to_string(),
        })
    }
}

/// Splits x into (x0, k) with x = x0 + 2 pi k and x0 in [-pi, pi].
fn split_rev(x: f64) -> (f64, f64) {
    let k = (x / TAU).round();
    (x - TAU * k, k)
}

/// Eccentric anomaly E (ellipse) or hyperbolic anomaly H (hyperbola) of the true anomaly.
pub fn true_to_eccentric_anomaly(nu: f64, e: f64) -> Result<f64, KeplerError> {
    check_e(e)?;
    check_angle("nu", nu)?;
    if e < 1.0 {
        let (nu0, k) = split_rev(nu);
        let (s, c) = nu0.sin_cos();
        let e0 = ((1.0 - e * e).sqrt() * s).atan2(e + c);
        Ok(e0 + TAU * k)
    } else {
        let nu0 = wrap_pi(nu);
        let (s, c) = nu0.sin_cos();
        let den = 1.0 + e * c;
        if den <= 0.0 {
            return Err(KeplerError::Invalid {
                field: "nu",
                what: "inside the hyperbola's asymptotes (1 + e cos nu > 0)",
                value: nu.to_string(),
            });
        }
        Ok(((e * e - 1.0).sqrt() * s / den).asinh())
    }
}

/// True anomaly of the eccentric (ellipse) or hyperbolic (hyperbola) anomaly.
pub fn eccentric_to_true_anomaly(ea: f64, e: f64) -> Result<f64, KeplerError> {
    check_e(e)?;
    check_angle("eccentric anomaly", ea)?;
    if e < 1.0 {
        let (e0, k) = split_rev(ea);
        let (s, c) = e0.sin_cos();
        Ok(((1.0 - e * e).sqrt() * s).atan2(c - e) + TAU * k)
    } else {
        Ok(((e * e - 1.0).sqrt() * ea.sinh()).atan2(e - ea.cosh()))
    }
}

/// Mean anomaly of the eccentric (M = E - e sin E) or hyperbolic (M = e sinh H - H) anomaly.
pub fn eccentric_to_mean_anomaly(ea: f64, e: f64) -> Result<f64, KeplerError> {
    check_e(e)?;
    check_angle("eccentric anomaly", ea)?;
    Ok(if e < 1.0 {
        ea - e * ea.sin()
    } else {
        e * ea.sinh() - ea
    })
}

/// Solves Kepler's equation for the eccentric (e < 1) or hyperbolic (e > 1) anomaly, to
/// rounding level, with Newton steps safeguarded by bisection in a bracket that always holds
/// the root.
pub fn mean_to_eccentric_anomaly(m: f64, e: f64) -> Result<f64, KeplerError> {
    check_e(e)?;
    check_angle("mean anomaly", m)?;
    if e < 1.0 {
        let (m0, k) = split_rev(m);
        let (sgn, ma) = (m0.signum(), m0.abs());
        // E - M = e sin E in [0, e] for M in [0, pi].
        let (mut lo, mut hi) = (ma, (ma + e).min(PI));
        let mut x = (ma + e * ma.sin() * (1.0 + e * ma.cos())).clamp(lo, hi);
        for _ in 0..100 {
            let f = x - e * x.sin() - ma;
            if f == 0.0 {
                break;
            }
            if f > 0.0 {
                hi = x;
            } else {
                lo = x;
            }
            let mut xn = x - f / (1.0 - e * x.cos());
            if !(xn > lo && xn < hi) {
                xn = 0.5 * (lo + hi);
            }
            let done = (xn - x).abs() <= 4.0 * f64::EPSILON * x.abs().max(1e-300);
            x = xn;
            if done || hi - lo <= 2.0 * f64::EPSILON * hi {
                break;
            }
        }
        Ok(sgn * x + TAU * k)
    } else {
        let (sgn, ma) = (m.signum(), m.abs());
        // e sinh H - H = M with (e - 1) sinh H <= M <= e sinh H for H >= 0.
        let (mut lo, mut hi) = ((ma / e).asinh(), (ma / (e - 1.0)).asinh());
        let mut x = (2.0 * ma / e + 1.8).ln().clamp(lo, hi);
        for _ in 0..200 {
            let f = e * x.sinh() - x - ma;
            if f == 0.0 {
                break;
            }
            if f > 0.0 {
                hi = x;
            } else {
                lo = x;
            }
            let mut xn = x - f / (e * x.cosh() - 1.0);
            if !(xn > lo && xn < hi) {
                xn = 0.5 * (lo + hi);
            }
            let done = (xn - x).abs() <= 4.0 * f64::EPSILON * x.abs().max(1e-300);
            x = xn;
            if done || hi - lo <= 2.0 * f64::EPSILON * hi {
                break;
            }
        }
        Ok(sgn * x)
    }
}

/// True anomaly of the mean anomaly (elliptic or hyperbolic, per `e`).
pub fn mean_to_true_anomaly(m: f64, e: f64) -> Result<f64, KeplerError> {
    eccentric_to_true_anomaly(mean_to_eccentric_anomaly(m, e)?, e)
}

/// Mean anomaly of the true anomaly (elliptic or hyperbolic, per `e`).
pub fn true_to_mean_anomaly(nu: f64, e: f64) -> Result<f64, KeplerError> {
    eccentric_to_mean_anomaly(true_to_eccentric_anomaly(nu, e)?, e)
}
