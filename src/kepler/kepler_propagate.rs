//! Two-body propagation in universal variables with Lagrange's f and g functions.
//!
//! Source: Vallado, *Fundamentals of Astrodynamics and Applications*, 4th ed. (2013), §2.3 and
//! Algorithm 8 (KEPLER); Bate, Mueller & White, *Fundamentals of Astrodynamics* (1971), ch. 4.
//! The universal Kepler equation is solved with the Laguerre–Conway iteration (Conway, "An
//! improved algorithm due to Laguerre for the solution of Kepler's equation", Celestial
//! Mechanics 39, 1986), which converges from poor starting values for every conic.
//!
//! Conventions: units km, km/s, s; `mu` in km^3/s^2 (any consistent units work). Elliptic,
//! parabolic, hyperbolic and rectilinear (zero angular momentum) motion is handled, forward and
//! backward in time. For ellipses the time step is first reduced modulo the period to
//! [-P/2, P/2], so that long propagations (many revolutions) keep full precision in the
//! universal anomaly; the iteration stops when the Laguerre correction falls below 1e-14 of the
//! anomaly (the iteration converges at least quadratically, so the error left is at rounding
//! level) or when the residual of the universal Kepler equation is at the rounding level of its
//! terms. On inbound hyperbolic arcs that pass close to the focus those terms grow like
//! exp(sqrt(-psi)) and cancel; a step whose rounding noise exceeds 1e-12 of its target is then
//! halved (recursively, up to 2^12 sub-steps), which removes the cancellation. Stumpff functions use
//! half-angle forms and a series for |psi| < 1, so there is no cancellation near psi = 0.

use crate::Vector3;

/// Errors from the Keplerian tools (propagation and orbital elements).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum KeplerError {
    /// An input is out of its domain; names the field and shows the value.
    #[error("{field} must be {what}, got {value}")]
    Invalid {
        field: &'static str,
        what: &'static str,
        value: String,
    },
    /// The state has no representation in the requested form (e.g. parabolic elements).
    #[error("{0}")]
    Unrepresentable(String),
    /// The universal Kepler equation did not converge (should not happen for finite input).
    #[error(
        "Kepler propagation did not converge after {iterations} iterations \
         (relative residual {residual:e})"
    )]
    NoConvergence { iterations: u32, residual: f64 },
}

pub(crate) fn fmt_vec(v: &Vector3<f64>) -> String {
    format!("[{}, {}, {}]", v.x, v.y, v.z)
}

pub(crate) fn check_mu(mu: f64) -> Result<(), KeplerError> {
    if mu.is_finite() && mu > 0.0 {
        Ok(())
    } else {
        Err(KeplerError::Invalid {
            field: "mu",
            what: "finite and positive (km^3/s^2)",
            value: mu.to_string(),
        })
    }
}

pub(crate) fn check_vec(
    field: &'static str,
    v: &Vector3<f64>,
    nonzero: bool,
) -> Result<(), KeplerError> {
    let finite = v.iter().all(|c| c.is_finite());
    if !finite {
        return Err(KeplerError::Invalid {
            field,
            what: "finite",
            value: fmt_vec(v),
        });
    }
    if nonzero && v.norm() == 0.0 {
        return Err(KeplerError::Invalid {
            field,
            what: "non-zero",
            value: fmt_vec(v),
        });
    }
    Ok(())
}

/// Stumpff functions (c2, c3) of `psi` = alpha chi^2:
/// c2 = (1 - cos sqrt psi)/psi, c3 = (sqrt psi - sin sqrt psi)/sqrt psi^3, continued to psi <= 0.
pub fn stumpff(psi: f64) -> (f64, f64) {
    if psi.abs() < 1.0 {
        // c2 = sum (-psi)^k/(2k+2)!, c3 = sum (-psi)^k/(2k+3)!; 12 terms reach 1/27! ~ 1e-28.
        let mut t2 = 0.5;
        let mut t3 = 1.0 / 6.0;
        let mut c2 = t2;
        let mut c3 = t3;
        for k in 1..12 {
            let k = k as f64;
            t2 *= -psi / ((2.0 * k + 1.0) * (2.0 * k + 2.0));
            t3 *= -psi / ((2.0 * k + 2.0) * (2.0 * k + 3.0));
            c2 += t2;
            c3 += t3;
        }
        (c2, c3)
    } else if psi > 0.0 {
        let s = psi.sqrt();
        let h = (0.5 * s).sin();
        (2.0 * h * h / psi, (s - s.sin()) / (psi * s))
    } else {
        let s = (-psi).sqrt();
        let h = (0.5 * s).sinh();
        (2.0 * h * h / (-psi), (s.sinh() - s) / (-psi * s))
    }
}

/// `dt_s` must be finite.
pub(crate) fn check_dt(dt_s: f64) -> Result<(), KeplerError> {
    if dt_s.is_finite() {
        Ok(())
    } else {
        Err(KeplerError::Invalid {
            field: "dt_s",
            what: "finite (s)",
            value: dt_s.to_string(),
        })
    }
}

const MAX_ITER: u32 = 200;
/// A step whose universal Kepler equation carries rounding noise above this fraction of its
/// target (cancelling terms) is split in two.
pub(crate) const SPLIT_NOISE: f64 = 1e-12;
/// Noise level still accepted when splitting is exhausted.
const ACCEPT_NOISE: f64 = 1e-8;
/// Maximum halving depth (at most 2^12 sub-steps).
const MAX_DEPTH: u32 = 12;

/// Propagates the two-body state (`r0` km, `v0` km/s) by `dt_s` seconds (negative: backward)
/// under gravitational parameter `mu` (km^3/s^2); returns (r, v) at t0 + dt.
///
/// Errors name the offending field: `mu` must be finite and positive, `r0` finite and non-zero,
/// `v0` finite, `dt_s` finite. [`KeplerError::NoConvergence`] is returned rather than an
/// inaccurate state when the universal Kepler equation cannot be solved to ~1e-8 even after
/// splitting the step (only for extreme near-collision hyperbolas, whose terms cancel).
pub fn propagate_kepler(
    mu: f64,
    r0: &Vector3<f64>,
    v0: &Vector3<f64>,
    dt_s: f64,
) -> Result<(Vector3<f64>, Vector3<f64>), KeplerError> {
    check_mu(mu)?;
    check_vec("r0", r0, true)?;
    check_vec("v0", v0, false)?;
    check_dt(dt_s)?;
    propagate_split(mu, r0, v0, dt_s, 0)
}

/// One step, halved recursively while the single-step solve is noise-limited: the cancelling
/// terms grow like exp(sqrt(-psi)) on inbound hyperbolic arcs, so shorter steps remove them.
fn propagate_split(
    mu: f64,
    r0: &Vector3<f64>,
    v0: &Vector3<f64>,
    dt: f64,
    depth: u32,
) -> Result<(Vector3<f64>, Vector3<f64>), KeplerError> {
    match kepler_step(mu, r0, v0, dt) {
        Ok(s) if s.noise <= SPLIT_NOISE || depth >= MAX_DEPTH => Ok((s.r, s.v)),
        Err(e) if depth >= MAX_DEPTH => Err(e),
        _ => {
            let (r1, v1) = propagate_split(mu, r0, v0, 0.5 * dt, depth + 1)?;
            propagate_split(mu, &r1, &v1, dt - 0.5 * dt, depth + 1)
        }
    }
}

/// One solve of the universal Kepler equation.
#[derive(Clone, Copy, Debug)]
pub(crate) struct KeplerStep {
    pub r: Vector3<f64>,
    pub v: Vector3<f64>,
    /// Relative rounding noise of the Kepler equation at the root (above [`SPLIT_NOISE`],
    /// [`propagate_kepler`] splits the step).
    pub noise: f64,
    /// The universal anomaly over the whole step, km^0.5, including the whole periods that
    /// the solve itself removes.
    pub chi: f64,
    /// 1/a, 1/km.
    pub alpha: f64,
}

/// Solves the universal Kepler equation once over the whole step.
pub(crate) fn kepler_step(
    mu: f64,
    r0: &Vector3<f64>,
    v0: &Vector3<f64>,
    dt_s: f64,
) -> Result<KeplerStep, KeplerError> {
    let unmoved = |alpha| KeplerStep {
        r: *r0,
        v: *v0,
        noise: 0.0,
        chi: 0.0,
        alpha,
    };
    if dt_s == 0.0 {
        return Ok(unmoved(2.0 / r0.norm() - v0.norm_squared() / mu));
    }
    let sqmu = mu.sqrt();
    let r0n = r0.norm();
    let v2 = v0.norm_squared();
    let alpha = 2.0 / r0n - v2 / mu; // 1/a
    let sigma0 = r0.dot(v0) / sqmu;
    let one_m_ar0 = 1.0 - alpha * r0n;

    // Reduce the time step modulo the period for ellipses.
    let mut dt = dt_s;
    let mut periods = 0.0;
    if alpha > 0.0 {
        let period = std::f64::consts::TAU / (sqmu * alpha * alpha.sqrt());
        if period.is_finite() && dt.abs() > 0.5 * period {
            periods = (dt / period).round();
            dt -= period * periods;
        }
    }
    let target = sqmu * dt;
    if target == 0.0 {
        let mut s = unmoved(alpha);
        s.chi = periods * std::f64::consts::TAU / alpha.sqrt();
        return Ok(s);
    }

    // Initial guess (Vallado, Algorithm 8).
    let mut chi = if alpha * r0n > 1e-6 {
        target * alpha
    } else if alpha * r0n < -1e-6 {
        let a = 1.0 / alpha;
        let sgn = dt.signum();
        let arg =
            -2.0 * mu * alpha * dt / (r0.dot(v0) + sgn * (-mu * a).sqrt() * (1.0 - r0n * alpha));
        sgn * (-a).sqrt() * arg.ln()
    } else {
        target / r0n
    };

    // F(chi) increases with chi (F' = r >= 0) and F(0) = -target, so the root lies in
    // (0, inf) for dt > 0 and (-inf, 0) for dt < 0; the bracket shrinks as F is evaluated, and
    // a step that leaves it (or overflows) is replaced by bisection.
    let (mut lo, mut hi) = if dt > 0.0 {
        (0.0, f64::INFINITY)
    } else {
        (f64::NEG_INFINITY, 0.0)
    };
    if !(chi > lo && chi < hi) {
        chi = target / r0n;
    }
    let mut converged = false;
    let mut iterations = 0;
    let mut residual = f64::INFINITY;
    let mut noise_ratio = f64::INFINITY;
    let (mut c2, mut c3) = (0.5, 1.0 / 6.0);
    let mut psi = 0.0;
    for it in 1..=MAX_ITER {
        iterations = it;
        psi = alpha * chi * chi;
        (c2, c3) = stumpff(psi);
        let chi2 = chi * chi;
        let (t1, t2, t3) = (sigma0 * chi2 * c2, one_m_ar0 * chi2 * chi * c3, r0n * chi);
        let f = t1 + t2 + t3 - target;
        let fp = chi2 * c2 + sigma0 * chi * (1.0 - psi * c3) + r0n * (1.0 - psi * c2);
        let fpp = sigma0 * (1.0 - psi * c2) + one_m_ar0 * chi * (1.0 - psi * c3);
        residual = f.abs() / target.abs();
        // Rounding level of F. Huge cancelling terms (noise not far below the target) mean an
        // arc this formulation cannot resolve in one step (a near-collision hyperbola) or a
        // chi far from the root: no convergence is accepted there.
        let noise = 4.0 * f64::EPSILON * (t1.abs() + t2.abs() + t3.abs() + target.abs());
        noise_ratio = noise / target.abs();
        let meaningful = noise_ratio <= ACCEPT_NOISE;
        // At the rounding level no step can improve chi.
        if meaningful && f.abs() <= noise {
            converged = true;
            break;
        }
        if f > 0.0 || (!f.is_finite() && chi > 0.0) {
            hi = chi;
        } else {
            lo = chi;
        }
        // Laguerre–Conway step, n = 5.
        let n = 5.0;
        let disc = ((n - 1.0) * (n - 1.0) * fp * fp - n * (n - 1.0) * f * fpp)
            .abs()
            .sqrt();
        let den = fp + fp.signum() * disc;
        let mut delta = n * f / den;
        if !delta.is_finite() {
            delta = f / fp;
        }
        let mut next = chi - delta;
        if !(next > lo && next < hi) {
            next = if lo.is_finite() && hi.is_finite() {
                0.5 * (lo + hi)
            } else if hi.is_finite() {
                2.0 * hi.min(-f64::MIN_POSITIVE)
            } else {
                2.0 * lo.max(f64::MIN_POSITIVE)
            };
        }
        let step = next - chi;
        chi = next;
        // A converging step (|F| ~ r |step| is then far below the target); the residual bound
        // rejects a "small step" that only reflects rounding noise in F at a wrong chi.
        if meaningful && step.abs() <= 1e-14 * chi.abs() && f.abs() <= 1e-8 * target.abs() {
            psi = alpha * chi * chi;
            (c2, c3) = stumpff(psi);
            converged = true;
            break;
        }
    }
    if !converged || !chi.is_finite() {
        return Err(KeplerError::NoConvergence {
            iterations,
            residual,
        });
    }

    let chi2 = chi * chi;
    let f = 1.0 - chi2 * c2 / r0n;
    let g = dt - chi2 * chi * c3 / sqmu;
    let r = r0 * f + v0 * g;
    let rn = r.norm();
    let fdot = sqmu * chi * (psi * c3 - 1.0) / (rn * r0n);
    let gdot = 1.0 - chi2 * c2 / rn;
    let v = r0 * fdot + v0 * gdot;
    if r.iter().chain(v.iter()).any(|c| !c.is_finite()) {
        return Err(KeplerError::NoConvergence {
            iterations,
            residual,
        });
    }
    Ok(KeplerStep {
        r,
        v,
        noise: noise_ratio,
        chi: if periods == 0.0 {
            chi
        } else {
            chi + periods * std::f64::consts::TAU / alpha.sqrt()
        },
        alpha,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stumpff_branches_meet() {
        for &p in &[1.0 - 1e-12, -1.0 + 1e-12] {
            let (a2, a3) = stumpff(p);
            let (b2, b3) = stumpff(if p > 0.0 { 1.0 + 1e-12 } else { -1.0 - 1e-12 });
            assert!((a2 - b2).abs() < 1e-13 && (a3 - b3).abs() < 1e-13);
        }
        assert_eq!(stumpff(0.0), (0.5, 1.0 / 6.0));
    }

    #[test]
    fn circular_quarter_orbit() {
        let r0 = Vector3::new(1.0, 0.0, 0.0);
        let v0 = Vector3::new(0.0, 1.0, 0.0);
        let (r, v) = propagate_kepler(1.0, &r0, &v0, std::f64::consts::FRAC_PI_2).unwrap();
        assert!((r - Vector3::new(0.0, 1.0, 0.0)).norm() < 1e-15);
        assert!((v - Vector3::new(-1.0, 0.0, 0.0)).norm() < 1e-15);
    }

    #[test]
    fn bad_input_names_field() {
        let r = Vector3::new(1.0, 0.0, 0.0);
        let e = propagate_kepler(1.0, &Vector3::zeros(), &r, 1.0).unwrap_err();
        assert!(e.to_string().contains("r0"), "{e}");
        let e = propagate_kepler(1.0, &r, &Vector3::new(f64::NAN, 0.0, 0.0), 1.0).unwrap_err();
        assert!(e.to_string().contains("v0"), "{e}");
        let e = propagate_kepler(0.0, &r, &r, 1.0).unwrap_err();
        assert!(e.to_string().contains("mu"), "{e}");
        let e = propagate_kepler(1.0, &r, &r, f64::INFINITY).unwrap_err();
        assert!(
            e.to_string().contains("dt_s") && e.to_string().contains("inf"),
            "{e}"
        );
    }
}
