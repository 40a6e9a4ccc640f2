//! First-order J2 mean <-> osculating classical elements: Brouwer's short-period terms in
//! Lyddane's non-singular form.
//!
//! Sources:
//! - D. Brouwer, "Solution of the problem of artificial satellite theory without drag",
//!   Astron. J. 64 (1959) 378-397: the first-order short-period corrections of a, e, I and
//!   of the Delaunay angles l = M, g = argp, h = RAAN.
//! - R. H. Lyddane, "Small eccentricities or inclinations in the Brouwer theory of the
//!   artificial satellite", Astron. J. 68 (1963) 555-558: the corrections recombined in
//!   (e cos M, e sin M), (sin(I/2) cos h, sin(I/2) sin h) and l + g + h, so that nothing is
//!   divided by e or sin I.
//! - H. Schaub & J. L. Junkins, *Analytical Mechanics of Space Systems*, 4th ed., Appendix F
//!   (Eqs. F.1-F.22), which states that algorithm. We use F.7, F.9, F.10, F.12 and F.13
//!   without their long-period terms, and F.14-F.22 as written. F.11 (the correction of
//!   M + argp + RAAN) lacks one short-period part of Brouwer's delta l + delta g: the 1/e
//!   parts of the two do not cancel but leave `gamma2' e eta^2 / (4 (1 + eta)) * B`, where
//!   `e delta l = -gamma2' eta^3 B / 4` (F.12); we add it. (Orekit's Brouwer-Lyddane propagator
//!   carries the same term as `e (e delta l) (t8 - 1) / eta^3` with t8 - 1 = eta^2/(1 + eta).)
//!   Without it the mean argument of periapsis of an eccentric orbit keeps a once-per-orbit
//!   oscillation of order J2 e (R/a)^2: along 10 Jupiter revolutions (tests/forms.rs) the mean
//!   longitude's deviation from a straight line is 3.5e-7 rad with the term, 4.0e-5 without
//!   (osculating: 2.5e-4).
//!
//! What "mean" means here: the elements with the first-order *short-period* terms (those that
//! depend on the mean anomaly) removed, i.e. averaged over one orbit (Kozai's and Brouwer's
//! first step). Brouwer's long-period terms (period of argp, amplitude of order J2 e (R/a)^2,
//! with the factor 1 / (1 - 5 cos^2 I) that is singular at the critical inclination) are left
//! in: over the tens of revolutions of a Lambert arc they change by a small fraction of the
//! short-period amplitude. To first order in J2 the mean a is then constant and the mean e
//! and I vary only by those slow long-period terms, while RAAN, argp and M drift secularly.
//!
//! The map mean -> osculating ([`mean_to_osculating`]) is explicit. The inverse
//! ([`osculating_to_mean`]) starts from the same formulas with J2 -> -J2 (Schaub & Junkins'
//! first-order inverse) and then iterates `mean += osc - map(mean)` in equinoctial variables
//! (a, e cos(argp + RAAN), e sin(argp + RAAN), sin(I/2) cos RAAN, sin(I/2) sin RAAN,
//! M + argp + RAAN) until the map reproduces the given osculating elements to rounding; the
//! map's derivative is 1 + O(J2 (R/a)^2), so a few iterations suffice.
//!
//! Conventions: units km and rad; `i_rad` in [0, pi]; RAAN, argp and M wrapped to [0, 2 pi);
//! equatorial and circular orbits follow [`super::elements`] (RAAN = 0, argp = 0). Only
//! elliptic orbits (0 <= e < 1, a > 0) have mean elements; the theory is first order in
//! J2 (R/a)^2 / (1 - e^2)^2 and degrades as e -> 1.

use super::elements::{Elements, elements_from_state, mean_to_true_anomaly, true_to_mean_anomaly};
use super::kepler_propagate::KeplerError;
use crate::Vector3;

/// Classical elements with the mean anomaly in place of the true anomaly: the element set of
/// Brouwer's theory. Holds either osculating or mean values. Units km, rad.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MeanAnomalyElements {
    /// Semi-major axis, km (> 0).
    pub a_km: f64,
    /// Eccentricity, in [0, 1).
    pub e: f64,
    /// Inclination, rad, in [0, pi].
    pub i_rad: f64,
    /// Right ascension of the ascending node, rad, in [0, 2 pi).
    pub raan_rad: f64,
    /// Argument of periapsis, rad, in [0, 2 pi).
    pub argp_rad: f64,
    /// Mean anomaly, rad, in [0, 2 pi).
    pub m_rad: f64,
}

impl MeanAnomalyElements {
    /// `[a km, e, i, RAAN, argp, M]`, the paper's `oe` (Yang et al. 2022, Sec. III.A).
    pub fn to_array(&self) -> [f64; 6] {
        [
            self.a_km,
            self.e,
            self.i_rad,
            self.raan_rad,
            self.argp_rad,
            self.m_rad,
        ]
    }

    /// From classical elements with the true anomaly (elliptic orbits only).
    pub fn from_elements(el: &Elements) -> Result<Self, KeplerError> {
        check_elliptic(el.a_km, el.e)?;
        Ok(MeanAnomalyElements {
            a_km: el.a_km,
            e: el.e,
            i_rad: el.i_rad,
            raan_rad: wrap_tau(el.raan_rad),
            argp_rad: wrap_tau(el.argp_rad),
            m_rad: wrap_tau(true_to_mean_anomaly(el.nu_rad, el.e)?),
        })
    }

    /// Back to classical elements with the true anomaly in [0, 2 pi).
    pub fn to_elements(&self) -> Result<Elements, KeplerError> {
        check_elliptic(self.a_km, self.e)?;
        Ok(Elements {
            a_km: self.a_km,
            e: self.e,
            i_rad: self.i_rad,
            raan_rad: self.raan_rad,
            argp_rad: self.argp_rad,
            nu_rad: wrap_tau(mean_to_true_anomaly(self.m_rad, self.e)?),
        })
    }

    /// Equinoctial form, regular at e = 0 and I = 0 (the iteration variables).
    fn equinoctial(&self) -> [f64; 6] {
        let lp = self.raan_rad + self.argp_rad;
        let s = (0.5 * self.i_rad).sin();
        [
            self.a_km,
            self.e * lp.cos(),
            self.e * lp.sin(),
            s * self.raan_rad.cos(),
            s * self.raan_rad.sin(),
            self.m_rad + lp,
        ]
    }

    fn from_equinoctial(q: &[f64; 6]) -> Self {
        let lp = q[2].atan2(q[1]);
        let raan = q[4].atan2(q[3]);
        MeanAnomalyElements {
            a_km: q[0],
            e: q[1].hypot(q[2]),
            i_rad: 2.0 * q[3].hypot(q[4]).min(1.0).asin(),
            raan_rad: wrap_tau(raan),
            argp_rad: wrap_tau(lp - raan),
            m_rad: wrap_tau(q[5] - lp),
        }
    }
}

use super::elements::{wrap_pi, wrap_tau};

fn check_elliptic(a: f64, e: f64) -> Result<(), KeplerError> {
    if a.is_finite() && a > 0.0 && e.is_finite() && (0.0..1.0).contains(&e) {
        Ok(())
    } else {
        Err(KeplerError::Unrepresentable(format!(
            "mean elements need an elliptic orbit (a > 0, 0 <= e < 1); got a = {a} km, e = {e}"
        )))
    }
}

fn check_field(radius_km: f64, j2: f64) -> Result<(), KeplerError> {
    if !(radius_km.is_finite() && radius_km > 0.0) {
        return Err(KeplerError::Invalid {
            field: "radius_km",
            what: "finite and positive",
            value: radius_km.to_string(),
        });
    }
    if !j2.is_finite() {
        return Err(KeplerError::Invalid {
            field: "j2",
            what: "finite",
            value: j2.to_string(),
        });
    }
    Ok(())
}

/// Brouwer's first-order short-period J2 map in Lyddane's form, evaluated at `el`:
/// with `sign = 1` it takes mean elements to osculating ones; with `sign = -1` it is the
/// first-order inverse (osculating to approximately mean). `radius_km` is J2's reference
/// radius. The caller guarantees an elliptic `el` and a valid field.
fn short_period_map(radius_km: f64, j2: f64, el: &MeanAnomalyElements, sign: f64) -> [f64; 6] {
    let MeanAnomalyElements {
        a_km: a,
        e,
        i_rad: inc,
        raan_rad: raan,
        argp_rad: w,
        m_rad: m,
    } = *el;
    // Schaub & Junkins F.1-F.6.
    let g2 = sign * 0.5 * j2 * (radius_km / a).powi(2);
    let eta2 = 1.0 - e * e;
    let eta = eta2.sqrt();
    let eta3 = eta2 * eta;
    let eta6 = eta3 * eta3;
    let g2p = g2 / (eta2 * eta2);
    let f = mean_to_true_anomaly(m, e).unwrap_or(m);
    let (sf, cf) = f.sin_cos();
    let a_r = (1.0 + e * cf) / eta2;
    let a_r3 = a_r * a_r * a_r;
    let (si, ci) = inc.sin_cos();
    let c2 = ci * ci;
    let (w1f, w2f, w3f) = (2.0 * w + f, 2.0 * w + 2.0 * f, 2.0 * w + 3.0 * f);
    let (s1, c1) = w1f.sin_cos();
    let (s2, c2f) = w2f.sin_cos();
    let (s3, c3) = w3f.sin_cos();

    // F.7: semi-major axis.
    let da = a * g2 * ((3.0 * c2 - 1.0) * (a_r3 - 1.0 / eta3) + 3.0 * (1.0 - c2) * a_r3 * c2f);
    // F.9 without its long-period part (F.8): eccentricity.
    let poly = 3.0 * cf + 3.0 * e * cf * cf + e * e * cf * cf * cf;
    let de = 0.5
        * eta2
        * (g2
            * ((3.0 * c2 - 1.0) / eta6 * (e * eta + e / (1.0 + eta) + poly)
                + 3.0 * (1.0 - c2) / eta6 * (e + poly) * c2f)
            - g2p * (1.0 - c2) * (3.0 * c1 + c3));
    // F.10 without its long-period part: inclination.
    let di = 0.5 * g2p * ci * si * (3.0 * c2f + 3.0 * e * c1 + e * c3);
    // The equation of the centre plus e sin f, and the sum of sines shared by F.11 and F.13.
    let w17 = wrap_pi(f - m) + e * sf;
    let w21 = 3.0 * s2 + 3.0 * e * s1 + e * s3;
    // F.12 without its long-period part: e * delta M = -gamma2' eta^3 B / 4.
    let ae2 = (a_r * eta).powi(2);
    let b = 2.0 * (3.0 * c2 - 1.0) * (ae2 + a_r + 1.0) * sf
        + 3.0 * (1.0 - c2) * ((-ae2 - a_r + 1.0) * s1 + (ae2 + a_r + 1.0 / 3.0) * s3);
    let e_dm = -0.25 * g2p * eta3 * b;
    // F.13 without its long-period part: RAAN.
    let draan = -0.5 * g2p * ci * (6.0 * w17 - w21);
    // F.11 without its long-period parts, plus Brouwer's e eta^2 B / (4 (1 + eta)) term:
    // the correction of M + argp + RAAN.
    let dz = 0.25 * g2p * (-6.0 * (1.0 - 5.0 * c2) * w17 + (3.0 - 5.0 * c2) * w21)
        + draan
        + 0.25 * g2p * e * eta2 / (1.0 + eta) * b;

    // F.14-F.22: recombination, regular at e = 0 and I = 0.
    let (sm, cm) = m.sin_cos();
    let d1 = (e + de) * sm + e_dm * cm;
    let d2 = (e + de) * cm - e_dm * sm;
    let (sh, ch) = (0.5 * inc).sin_cos();
    let (so, co) = raan.sin_cos();
    let d3 = (sh + ch * di / 2.0) * so + sh * draan * co;
    let d4 = (sh + ch * di / 2.0) * co - sh * draan * so;
    let m_p = d1.atan2(d2);
    let raan_p = d3.atan2(d4);
    let z = m + w + raan + dz;
    // Osculating (or mean) equinoctial elements.
    let e_p = d1.hypot(d2);
    let lp = z - m_p;
    let sin_half_i = d3.hypot(d4);
    [
        a + da,
        e_p * lp.cos(),
        e_p * lp.sin(),
        sin_half_i * raan_p.cos(),
        sin_half_i * raan_p.sin(),
        z,
    ]
}

/// The osculating elements of the mean elements `mean` under J2 (`radius_km` its reference
/// radius), to first order: Brouwer's short-period terms, see the module documentation.
/// With `j2 = 0` this is the identity.
pub fn mean_to_osculating(
    radius_km: f64,
    j2: f64,
    mean: &MeanAnomalyElements,
) -> Result<MeanAnomalyElements, KeplerError> {
    check_field(radius_km, j2)?;
    check_elliptic(mean.a_km, mean.e)?;
    let osc = MeanAnomalyElements::from_equinoctial(&short_period_map(radius_km, j2, mean, 1.0));
    check_elliptic(osc.a_km, osc.e)?;
    Ok(osc)
}

/// Most fixed-point iterations of [`osculating_to_mean`].
const MAX_ITERATIONS: usize = 50;

/// The mean elements whose first-order short-period map ([`mean_to_osculating`]) gives the
/// osculating elements `osc`, to about 1e-13 relative (a) and 1e-13 (the other equinoctial
/// variables). With `j2 = 0` they equal `osc`. Errors for non-elliptic input, or when the
/// iteration fails to converge (e close to 1, where the first-order theory breaks down).
pub fn osculating_to_mean(
    radius_km: f64,
    j2: f64,
    osc: &MeanAnomalyElements,
) -> Result<MeanAnomalyElements, KeplerError> {
    check_field(radius_km, j2)?;
    check_elliptic(osc.a_km, osc.e)?;
    if j2 == 0.0 {
        return Ok(*osc);
    }
    let target = osc.equinoctial();
    let mut mean =
        MeanAnomalyElements::from_equinoctial(&short_period_map(radius_km, j2, osc, -1.0));
    for _ in 0..MAX_ITERATIONS {
        check_elliptic(mean.a_km, mean.e)?;
        let back = short_period_map(radius_km, j2, &mean, 1.0);
        let mut q = mean.equinoctial();
        let mut worst: f64 = 0.0;
        for k in 0..6 {
            let mut d = target[k] - back[k];
            if k == 5 {
                d = wrap_pi(d);
            }
            let scale = if k == 0 { target[0] } else { 1.0 };
            worst = worst.max((d / scale).abs());
            q[k] += d;
        }
        mean = MeanAnomalyElements::from_equinoctial(&q);
        if worst <= 1e-13 {
            check_elliptic(mean.a_km, mean.e)?;
            return Ok(mean);
        }
    }
    Err(KeplerError::Unrepresentable(format!(
        "mean elements did not converge in {MAX_ITERATIONS} iterations (a = {} km, e = {}); \
         the first-order J2 theory does not hold for this orbit",
        osc.a_km, osc.e
    )))
}

/// Mean elements of the Cartesian state (`r` km, `v` km/s) under `mu` (km^3/s^2) and J2
/// (`radius_km` its reference radius): the osculating elements of the state, then
/// [`osculating_to_mean`]. Errors for states that are not elliptic.
pub fn mean_elements_from_state(
    mu: f64,
    radius_km: f64,
    j2: f64,
    r: &Vector3<f64>,
    v: &Vector3<f64>,
) -> Result<MeanAnomalyElements, KeplerError> {
    let osc = MeanAnomalyElements::from_elements(&elements_from_state(mu, r, v)?)?;
    osculating_to_mean(radius_km, j2, &osc)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    const RJ: f64 = 71492.0;
    const J2: f64 = 1.4736e-2;

    fn sample() -> MeanAnomalyElements {
        MeanAnomalyElements {
            a_km: 8.0 * RJ,
            e: 0.3,
            i_rad: 0.6,
            raan_rad: 1.0,
            argp_rad: 2.0,
            m_rad: 0.4,
        }
    }

    #[test]
    fn inverse_reproduces_the_osculating_elements() {
        let mean = sample();
        let osc = mean_to_osculating(RJ, J2, &mean).unwrap();
        // The short-period terms move a by hundreds of km here.
        assert!((osc.a_km - mean.a_km).abs() > 10.0, "{osc:?}");
        let back = osculating_to_mean(RJ, J2, &osc).unwrap();
        let (p, q) = (back.equinoctial(), mean.equinoctial());
        assert!((p[0] - q[0]).abs() < 1e-9 * q[0]);
        for k in 1..6 {
            assert!(
                wrap_pi(p[k] - q[k]).abs() < 1e-11,
                "{k}: {back:?} vs {mean:?}"
            );
        }
    }

    #[test]
    fn circular_and_equatorial_orbits_stay_finite() {
        for (e, i) in [(0.0, 0.0), (0.0, 0.7), (0.2, 0.0), (1e-9, 1e-9), (0.1, PI)] {
            let osc = MeanAnomalyElements {
                e,
                i_rad: i,
                ..sample()
            };
            let mean = osculating_to_mean(RJ, J2, &osc).unwrap();
            assert!(mean.to_array().iter().all(|x| x.is_finite()), "{mean:?}");
        }
    }

    #[test]
    fn no_j2_is_the_identity_and_bad_input_is_an_error() {
        let osc = sample();
        assert_eq!(osculating_to_mean(RJ, 0.0, &osc).unwrap(), osc);
        let m = mean_to_osculating(RJ, 0.0, &osc).unwrap();
        for (x, y) in m.to_array().iter().zip(osc.to_array()) {
            assert!((x - y).abs() <= 1e-12 * y.abs().max(1.0));
        }
        let hyper = MeanAnomalyElements {
            a_km: -1e6,
            e: 1.5,
            ..osc
        };
        assert!(osculating_to_mean(RJ, J2, &hyper).is_err());
        assert!(osculating_to_mean(-1.0, J2, &osc).is_err());
    }
}
