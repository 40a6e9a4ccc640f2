//! Keplerian Lambert problem, all solutions up to N revolutions, after Izzo 2015.
//!
//! Source: D. Izzo, "Revisiting Lambert's problem", Celestial Mechanics and Dynamical Astronomy
//! 121 (2015) 1–15, as implemented in esa/kep3 `src/lambert_problem.cpp` (time of flight in
//! Lagrange / Battin-series / Lancaster form by distance from the parabola, Householder
//! iterations on x, Halley iterations for the minimum time of an N-revolution transfer,
//! Izzo's initial guesses and velocity reconstruction).
//!
//! Conventions. Units km, km/s, s (any consistent set works; `mu` in km^3/s^2).
//! - Solutions come ordered `[0 rev (Single), 1 Left, 1 Right, 2 Left, 2 Right, ...]`, as in
//!   Izzo's paper, kep3 and pykep. `Left` is the solution with the smaller semi-major axis
//!   (shorter period, x nearer -1), `Right` the one with the larger semi-major axis (x nearer
//!   +1). lamberthub's `low_path = True` and Der's "low path" are `Right`.
//! - The transfer plane is the plane of r0 and rf. [`Direction::Prograde`] (the default) means
//!   the transfer's angular momentum has h_z > 0, `Retrograde` h_z < 0: the solver goes the
//!   short way (angle < 180 deg) or the long way round accordingly. When the plane contains
//!   the z axis (r0 x rf has z-component exactly 0), prograde means motion along r0 x rf (the
//!   short way) and retrograde the long way.
//! - Degenerate geometry: when |r̂0 x r̂f| <= 1e-6 (transfer angle within about 1e-6 rad of 0,
//!   180 or 360 deg) the plane of r0 and rf is undefined (or too ill-determined to use), and the
//!   caller must supply `normal_hint`, e.g. the departure orbit's angular momentum r0 x v0;
//!   without one the result is [`LambertError::DegeneratePlane`]. The hint's component
//!   perpendicular to r0 fixes the plane; Direction still fixes the sense (h_z > 0 for
//!   prograde; a hint with zero z-component counts as prograde). r0 and rf in the same direction
//!   make a 360 deg transfer, opposite directions a 180 deg transfer; inside this band rf is
//!   treated as lying exactly on the line of r0, so the arrival point can differ from rf by
//!   up to about 2 |rf| |r̂0 x r̂f| (rounding level for collinear input such as rf = k r0).
//!   At exactly 360 deg the only conics joining r0 and rf (|r0| != |rf|) are rectilinear: the
//!   returned velocities are radial, and the path goes through the centre of attraction.
//!   |r0| = |rf| at 360 deg (zero chord) is [`LambertError::ZeroChord`].
//! - Outside the degenerate band the hint is ignored: the plane comes from r0 x rf and
//!   Direction alone decides the sense.
//! - Convergence: kep3 stops at |dx| < 1e-5 (0 rev) or 1e-8; here the iteration runs until the
//!   non-dimensional time-of-flight residual is at rounding level (|T(x) - T| <= 1e-13 T plus
//!   the rounding of x times dT/dx), each step is kept inside a bracket of the root (bisection
//!   when the Householder step would leave it), and a solve that does not reach the tolerance
//!   returns [`LambertError::NoConvergence`] with its residual instead of a solution.
//! - Accuracy: the chord, the half-angle functions and lambda are computed from unit-vector
//!   sums and differences (no 1 - cos cancellation), so the 180 and 360 deg limits keep full
//!   precision.

use crate::Vector3;
use std::f64::consts::PI;
use std::fmt;
use std::str::FromStr;

/// Largest `max_revs` accepted by [`solve_lambert`].
pub const MAX_REVS_LIMIT: u32 = 1000;
/// |r̂0 x r̂f| at or below which the transfer plane counts as degenerate.
pub const DEGENERATE_SIN: f64 = 1e-6;
/// Iteration cap of one branch solve (Householder steps, with bisection fallback).
const MAX_ITER: u32 = 60;
/// Relative time-of-flight tolerance of a converged solution.
const TOF_RTOL: f64 = 1e-13;

/// Which solution of an N-revolution Lambert problem (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Branch {
    /// The single 0-revolution solution.
    Single,
    /// N >= 1, smaller semi-major axis (shorter period).
    Left,
    /// N >= 1, larger semi-major axis (longer period).
    Right,
}

impl fmt::Display for Branch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Branch::Single => "single",
            Branch::Left => "left",
            Branch::Right => "right",
        })
    }
}

impl FromStr for Branch {
    type Err = LambertError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "single" => Ok(Branch::Single),
            "left" => Ok(Branch::Left),
            "right" => Ok(Branch::Right),
            _ => Err(LambertError::Invalid {
                field: "branch",
                what: "one of single, left, right",
                value: s.to_string(),
            }),
        }
    }
}

/// Sense of the transfer: prograde has angular momentum h_z > 0 (default), retrograde h_z < 0.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    #[default]
    Prograde,
    Retrograde,
}

impl fmt::Display for Direction {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Direction::Prograde => "prograde",
            Direction::Retrograde => "retrograde",
        })
    }
}

impl FromStr for Direction {
    type Err = LambertError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "prograde" => Ok(Direction::Prograde),
            "retrograde" => Ok(Direction::Retrograde),
            _ => Err(LambertError::Invalid {
                field: "direction",
                what: "one of prograde, retrograde",
                value: s.to_string(),
            }),
        }
    }
}

/// One solution of the Lambert problem.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LambertSolution {
    /// Number of complete revolutions N.
    pub revs: u32,
    /// Which of the N-revolution solutions.
    pub branch: Branch,
    /// Departure velocity at r0, km/s.
    pub v0: Vector3<f64>,
    /// Arrival velocity at rf, km/s.
    pub vf: Vector3<f64>,
    /// Izzo's x variable of the solution (x < 1 ellipse, x = 1 parabola, x > 1 hyperbola).
    pub x: f64,
    /// Time-of-flight evaluations the solve took.
    pub iterations: u32,
}

/// A revolution count with no solution for the given time of flight.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct InfeasibleRevs {
    /// The revolution count.
    pub revs: u32,
    /// The smallest time of flight for which it has solutions, s.
    pub min_tof_s: f64,
}

/// All solutions up to a requested revolution count.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LambertSet {
    /// Ordered `[0 single, 1 left, 1 right, 2 left, 2 right, ...]`.
    pub solutions: Vec<LambertSolution>,
    /// The revolution counts up to the requested maximum that have no solution, ascending.
    pub infeasible: Vec<InfeasibleRevs>,
}

impl LambertSet {
    /// The solution with `revs` revolutions on `branch`, if it was found.
    pub fn get(&self, revs: u32, branch: Branch) -> Option<&LambertSolution> {
        self.solutions
            .iter()
            .find(|s| s.revs == revs && s.branch == branch)
    }
}

/// Errors of the Lambert solver. Input errors name the field and its value.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LambertError {
    #[error("lambert: {field} must be {what}, got {value}")]
    Invalid {
        field: &'static str,
        what: &'static str,
        value: String,
    },
    #[error(
        "lambert: r0 and rf are (anti-)parallel (transfer angle {angle_deg} deg, within 1e-6 rad \
         of 0, 180 or 360 deg), so they do not define a transfer plane; supply a normal hint, \
         e.g. the departure orbit's angular momentum r0 x v0"
    )]
    DegeneratePlane { angle_deg: f64 },
    #[error(
        "lambert: r0 and rf coincide (chord {chord_km:e} km): a transfer back to the same point \
         (360 deg between equal radii) has no unique solution"
    )]
    ZeroChord { chord_km: f64 },
    #[error(
        "lambert: no {revs}-revolution solution: the time of flight must be at least {min_tof_s} s"
    )]
    Infeasible { revs: u32, min_tof_s: f64 },
    #[error(
        "lambert: the {revs}-revolution {branch} solution did not converge after {iterations} \
         iterations (relative time-of-flight residual {residual:e})"
    )]
    NoConvergence {
        revs: u32,
        branch: Branch,
        iterations: u32,
        residual: f64,
    },
}

fn fmt_vec(v: &Vector3<f64>) -> String {
    format!("[{}, {}, {}]", v.x, v.y, v.z)
}

fn check_vec(field: &'static str, v: &Vector3<f64>) -> Result<f64, LambertError> {
    let n = v.norm();
    if !v.iter().all(|c| c.is_finite()) || !n.is_finite() {
        return Err(LambertError::Invalid {
            field,
            what: "finite",
            value: fmt_vec(v),
        });
    }
    if n == 0.0 {
        return Err(LambertError::Invalid {
            field,
            what: "non-zero",
            value: fmt_vec(v),
        });
    }
    Ok(n)
}

/// The normalised geometry of one (r0, rf, direction) problem; times are non-dimensional,
/// T = tof sqrt(2 mu / s^3).
struct Geometry {
    lambda: f64,
    /// T(x = 0) of the 0-revolution family.
    t00: f64,
    /// sqrt(2 mu / s^3), 1/s.
    tscale: f64,
    r0n: f64,
    rfn: f64,
    ir0: Vector3<f64>,
    irf: Vector3<f64>,
    it0: Vector3<f64>,
    itf: Vector3<f64>,
    gamma: f64,
    rho: f64,
    sigma: f64,
}

enum Feasibility {
    /// Solutions exist; `Some(x_m)` when the minimum-time x was computed.
    Yes(Option<f64>),
    /// No solution; the minimum non-dimensional time of flight.
    No(f64),
}

impl Geometry {
    fn new(
        mu: f64,
        r0: &Vector3<f64>,
        rf: &Vector3<f64>,
        direction: Direction,
        normal_hint: Option<&Vector3<f64>>,
    ) -> Result<Self, LambertError> {
        if !(mu.is_finite() && mu > 0.0) {
            return Err(LambertError::Invalid {
                field: "mu",
                what: "finite and positive (km^3/s^2)",
                value: mu.to_string(),
            });
        }
        let r0n = check_vec("r0", r0)?;
        let rfn = check_vec("rf", rf)?;
        if let Some(h) = normal_hint {
            check_vec("normal_hint", h)?;
        }
        let ir0 = r0 / r0n;
        let irf = rf / rfn;
        let c = (rf - r0).norm();
        let s = 0.5 * (r0n + rfn + c);
        if !c.is_finite() {
            return Err(LambertError::Invalid {
                field: "rf",
                what: "such that |rf - r0| is finite",
                value: fmt_vec(rf),
            });
        }
        if c <= 1e-12 * s {
            return Err(LambertError::ZeroChord { chord_km: c });
        }
        let cross = ir0.cross(&irf);
        let sin_t = cross.norm();
        let cos_t = ir0.dot(&irf);
        let retro = direction == Direction::Retrograde;
        let (h_m, long_way) = if sin_t > DEGENERATE_SIN {
            let n = cross / sin_t;
            if (n.z < 0.0) != retro {
                (-n, true)
            } else {
                (n, false)
            }
        } else {
            let Some(hint) = normal_hint else {
                return Err(LambertError::DegeneratePlane {
                    angle_deg: sin_t.atan2(cos_t).to_degrees(),
                });
            };
            let hp = hint - ir0 * hint.dot(&ir0);
            let hpn = hp.norm();
            if hpn <= 1e-10 * hint.norm() {
                return Err(LambertError::Invalid {
                    field: "normal_hint",
                    what: "not parallel to r0 (it must fix the transfer plane)",
                    value: fmt_vec(hint),
                });
            }
            let n = hp / hpn;
            let h_m = if (n.z < 0.0) != retro { -n } else { n };
            // Same direction: 360 deg (long way); opposite: 180 deg (lambda = 0 limit).
            (h_m, cos_t > 0.0)
        };
        let sq = (r0n * rfn).sqrt();
        // lambda^2 = 1 - c/s = r0 rf cos^2(theta/2) / s^2, |cos(theta/2)| = |r̂0 + r̂f| / 2.
        let mut lambda = (sq * 0.5 * (ir0 + irf).norm() / s).min(1.0);
        if long_way {
            lambda = -lambda;
        }
        let rho = ((r0n - rfn) / c).clamp(-1.0, 1.0);
        // sigma = sqrt(1 - rho^2) = 2 sqrt(r0 rf) |sin(theta/2)| / c, |sin(theta/2)| = |r̂0 - r̂f|/2.
        let sigma = (sq * (ir0 - irf).norm() / c).min(1.0);
        let it0 = h_m.cross(&ir0).normalize();
        let itf = h_m.cross(&irf).normalize();
        let t00 = lambda.acos() + lambda * (1.0 - lambda * lambda).sqrt();
        Ok(Geometry {
            lambda,
            t00,
            tscale: (2.0 * mu / (s * s * s)).sqrt(),
            r0n,
            rfn,
            ir0,
            irf,
            it0,
            itf,
            gamma: (mu * s / 2.0).sqrt(),
            rho,
            sigma,
        })
    }

    fn nondim_tof(&self, tof_s: f64) -> Result<f64, LambertError> {
        let t = tof_s * self.tscale;
        if !(tof_s.is_finite() && tof_s > 0.0 && t.is_finite() && t > 0.0) {
            return Err(LambertError::Invalid {
                field: "tof_s",
                what: "finite and positive (s)",
                value: tof_s.to_string(),
            });
        }
        Ok(t)
    }

    /// Non-dimensional time of flight T(x) of the N-revolution family.
    fn tof(&self, x: f64, n: u32) -> f64 {
        let lambda = self.lambda;
        let dist = (x - 1.0).abs();
        if dist < 0.2 && dist > 0.01 {
            return self.tof_lagrange(x, n);
        }
        let k = lambda * lambda;
        let e = x * x - 1.0;
        let rho = e.abs();
        let z = (1.0 + k * e).sqrt();
        if dist <= 0.01 {
            // Battin's series near the parabola.
            let eta = z - lambda * x;
            let s1 = 0.5 * (1.0 - lambda - x * eta);
            let q = 4.0 / 3.0 * hypergeometric_f(s1);
            let mut t = (eta * eta * eta * q + 4.0 * lambda * eta) / 2.0;
            if n > 0 {
                t += n as f64 * PI / (rho * rho.sqrt());
            }
            t
        } else {
            // Lancaster's form.
            let y = rho.sqrt();
            let g = x * z - lambda * e;
            let d = if e < 0.0 {
                // acos(g) as atan2(sqrt(1 - g^2), g), with 1 - g^2 = -e (z - lambda x)^2
                // exactly: acos loses half the digits near g = +-1 (here: lambda near -1, the
                // 360 deg limit between almost equal radii), atan2 does not. z - lambda x =
                // (1 - lambda^2) / (z + lambda x) where the difference would cancel.
                let zlx = if lambda * x > 0.0 {
                    (1.0 - k) / (z + lambda * x)
                } else {
                    z - lambda * x
                };
                n as f64 * PI + (y * zlx).atan2(g)
            } else {
                let f = y * (z - lambda * x);
                (f + g).ln()
            };
            (x - lambda * z - d / y) / e
        }
    }

    /// Lagrange's form of T(x).
    fn tof_lagrange(&self, x: f64, n: u32) -> f64 {
        let lambda = self.lambda;
        let a = 1.0 / (1.0 - x * x);
        if a > 0.0 {
            let alfa = 2.0 * x.acos();
            let mut beta = 2.0 * (lambda * lambda / a).sqrt().min(1.0).asin();
            if lambda < 0.0 {
                beta = -beta;
            }
            a * a.sqrt() * ((alfa - alfa.sin()) - (beta - beta.sin()) + 2.0 * PI * n as f64) / 2.0
        } else {
            let alfa = 2.0 * x.acosh();
            let mut beta = 2.0 * (-lambda * lambda / a).sqrt().asinh();
            if lambda < 0.0 {
                beta = -beta;
            }
            -a * (-a).sqrt() * ((beta - beta.sinh()) - (alfa - alfa.sinh())) / 2.0
        }
    }

    /// First three derivatives of T with respect to x, given T(x).
    fn dtdx(&self, x: f64, t: f64) -> (f64, f64, f64) {
        let l2 = self.lambda * self.lambda;
        let l3 = l2 * self.lambda;
        let umx2 = 1.0 - x * x;
        let y = (1.0 - l2 * umx2).sqrt();
        let y2 = y * y;
        let y3 = y2 * y;
        let d1 = (3.0 * t * x - 2.0 + 2.0 * l3 * x / y) / umx2;
        let d2 = (3.0 * t + 5.0 * x * d1 + 2.0 * (1.0 - l2) * l3 / y3) / umx2;
        let d3 = (7.0 * x * d2 + 8.0 * d1 - 6.0 * (1.0 - l2) * l2 * l3 * x / (y3 * y2)) / umx2;
        (d1, d2, d3)
    }

    /// x and T at the minimum time of flight of the N-revolution family (N >= 1): Halley
    /// iterations on dT/dx = 0 from x = 0, kept inside (-1, 1) by bisection on the sign of dT/dx.
    fn min_time(&self, n: u32) -> (f64, f64) {
        let (mut lo, mut hi) = (-1.0_f64, 1.0_f64);
        let mut x = 0.0;
        for _ in 0..MAX_ITER {
            let t = self.tof(x, n);
            let (d1, d2, d3) = self.dtdx(x, t);
            if d1 == 0.0 {
                break;
            }
            if d1 < 0.0 {
                lo = x;
            } else {
                hi = x;
            }
            let mut xn = x - d1 * d2 / (d2 * d2 - d1 * d3 / 2.0);
            if !(xn > lo && xn < hi) {
                xn = 0.5 * (lo + hi);
            }
            let done = (xn - x).abs() < 1e-13 || hi - lo < 1e-15;
            x = xn;
            if done {
                break;
            }
        }
        (x, self.tof(x, n))
    }

    fn feasibility(&self, t: f64, n: u32) -> Feasibility {
        if n == 0 || t >= self.t00 + n as f64 * PI {
            return Feasibility::Yes(None);
        }
        let (xm, tm) = self.min_time(n);
        if t < tm {
            Feasibility::No(tm)
        } else {
            Feasibility::Yes(Some(xm))
        }
    }

    /// Finds x with T(x) = t on the given branch; `xm` is the minimum-time x if known.
    fn solve_x(
        &self,
        t: f64,
        n: u32,
        branch: Branch,
        xm: Option<f64>,
    ) -> Result<(f64, u32), LambertError> {
        let lambda = self.lambda;
        let (mut lo, mut hi, x0) = if n == 0 {
            let t1 = 2.0 / 3.0 * (1.0 - lambda * lambda * lambda);
            let x0 = if t >= self.t00 {
                -(t - self.t00) / (t - self.t00 + 4.0)
            } else if t <= t1 {
                t1 * (t1 - t) / (0.4 * (1.0 - lambda.powi(5)) * t) + 1.0
            } else {
                (t / self.t00).powf(std::f64::consts::LN_2 / (t1 / self.t00).ln()) - 1.0
            };
            (-1.0, f64::INFINITY, x0)
        } else {
            let nf = n as f64;
            if branch == Branch::Left {
                let tmp = ((nf * PI + PI) / (8.0 * t)).powf(2.0 / 3.0);
                (-1.0, xm.unwrap_or(0.0), (tmp - 1.0) / (tmp + 1.0))
            } else {
                let tmp = (8.0 * t / (nf * PI)).powf(2.0 / 3.0);
                (xm.unwrap_or(0.0), 1.0, (tmp - 1.0) / (tmp + 1.0))
            }
        };
        let increasing = branch == Branch::Right;
        let mut x = if x0 > lo && x0 < hi {
            x0
        } else if hi.is_finite() {
            0.5 * (lo + hi)
        } else {
            lo.max(0.0) + 1.0
        };
        let mut residual = f64::INFINITY;
        let mut iterations = 0;
        for it in 1..=MAX_ITER {
            iterations = it;
            let tx = self.tof(x, n);
            let f = tx - t;
            let (d1, d2, d3) = self.dtdx(x, tx);
            residual = (f / t).abs();
            let slope = if d1.is_finite() { d1.abs() } else { 0.0 };
            let tol = TOF_RTOL * t + 8.0 * f64::EPSILON * slope * (1.0 + x.abs());
            if f.abs() <= tol {
                return Ok((x, it));
            }
            if (f > 0.0) != increasing {
                lo = x;
            } else {
                hi = x;
            }
            let d1sq = d1 * d1;
            let mut xn = x - f * (d1sq - f * d2 / 2.0) / (d1 * (d1sq - f * d2) + d3 * f * f / 6.0);
            if !(xn > lo && xn < hi) {
                xn = if hi.is_finite() {
                    0.5 * (lo + hi)
                } else {
                    2.0 * x.abs().max(lo.abs()) + 1.0
                };
            }
            if (xn - x).abs() <= 4.0 * f64::EPSILON * x.abs().max(1.0) {
                // No representable progress: accept only a near-rounding residual.
                if residual <= 1e-11 {
                    return Ok((xn, it));
                }
                break;
            }
            x = xn;
        }
        Err(LambertError::NoConvergence {
            revs: n,
            branch,
            iterations,
            residual,
        })
    }

    fn solution(&self, x: f64, revs: u32, branch: Branch, iterations: u32) -> LambertSolution {
        let lambda = self.lambda;
        let y = (1.0 - lambda * lambda + lambda * lambda * x * x).sqrt();
        let (ly, g) = (lambda * y, self.gamma);
        let vr0 = g * ((ly - x) - self.rho * (ly + x)) / self.r0n;
        let vrf = -g * ((ly - x) + self.rho * (ly + x)) / self.rfn;
        // y + lambda x cancels when lambda x < 0 and |x| is large; (y + lx)(y - lx) = 1 - l^2.
        let ylx = if lambda * x < 0.0 {
            (1.0 - lambda * lambda) / (y - lambda * x)
        } else {
            y + lambda * x
        };
        let vt = g * self.sigma * ylx;
        LambertSolution {
            revs,
            branch,
            v0: self.ir0 * vr0 + self.it0 * (vt / self.r0n),
            vf: self.irf * vrf + self.itf * (vt / self.rfn),
            x,
            iterations,
        }
    }
}

/// Gauss's hypergeometric 2F1(3, 1; 5/2; z) for Battin's series, to rounding level.
fn hypergeometric_f(z: f64) -> f64 {
    let mut sj = 1.0;
    let mut cj = 1.0;
    for j in 0..200 {
        let jf = j as f64;
        cj *= (3.0 + jf) * (1.0 + jf) / (2.5 + jf) * z / (jf + 1.0);
        sj += cj;
        if cj.abs() <= f64::EPSILON * 0.25 * sj.abs() {
            break;
        }
    }
    sj
}

/// All solutions with up to `max_revs` complete revolutions (at most [`MAX_REVS_LIMIT`]).
///
/// `mu` km^3/s^2, `r0`/`rf` km, `tof_s` s. The 0-revolution solution always exists; each
/// N-revolution count either has its Left and Right solutions in `solutions` or is listed in
/// `infeasible` with its minimum time of flight. `normal_hint` is used only when r0 and rf are
/// (anti-)parallel (see the module documentation). Errors: invalid input (naming the field),
/// [`LambertError::DegeneratePlane`], [`LambertError::ZeroChord`],
/// [`LambertError::NoConvergence`] (if any branch fails; never a wrong solution).
pub fn solve_lambert(
    mu: f64,
    r0: &Vector3<f64>,
    rf: &Vector3<f64>,
    tof_s: f64,
    max_revs: u32,
    direction: Direction,
    normal_hint: Option<&Vector3<f64>>,
) -> Result<LambertSet, LambertError> {
    if max_revs > MAX_REVS_LIMIT {
        return Err(LambertError::Invalid {
            field: "max_revs",
            what: "at most 1000",
            value: max_revs.to_string(),
        });
    }
    let geo = Geometry::new(mu, r0, rf, direction, normal_hint)?;
    let t = geo.nondim_tof(tof_s)?;
    let n_geo = (t / PI).floor().min(max_revs as f64) as usize;
    let mut set = LambertSet {
        solutions: Vec::with_capacity(1 + 2 * n_geo),
        infeasible: Vec::new(),
    };
    let (x, it) = geo.solve_x(t, 0, Branch::Single, None)?;
    set.solutions.push(geo.solution(x, 0, Branch::Single, it));
    let mut feasible = true;
    for n in 1..=max_revs {
        let feas = if feasible {
            geo.feasibility(t, n)
        } else {
            Feasibility::No(geo.min_time(n).1)
        };
        match feas {
            Feasibility::Yes(xm) => {
                for branch in [Branch::Left, Branch::Right] {
                    let (x, it) = geo.solve_x(t, n, branch, xm)?;
                    set.solutions.push(geo.solution(x, n, branch, it));
                }
            }
            Feasibility::No(tm) => {
                feasible = false;
                set.infeasible.push(InfeasibleRevs {
                    revs: n,
                    min_tof_s: tm / geo.tscale,
                });
            }
        }
    }
    Ok(set)
}

/// The geometry of one Lambert problem (the central body's mu aside): from r0 to rf in
/// `tof_s` with `revs` revolutions on `branch`, in `direction`, in `normal`'s plane when given.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transfer {
    /// Departure position, km.
    pub r0: Vector3<f64>,
    /// Arrival position, km.
    pub rf: Vector3<f64>,
    /// Time of flight, s.
    pub tof_s: f64,
    pub revs: u32,
    pub branch: Branch,
    pub direction: Direction,
    /// Transfer-plane normal: it fixes the plane of 180/360-degree transfers and the sense
    /// of others (`None`: from r0 x rf and `direction`).
    pub normal: Option<Vector3<f64>>,
}

impl Transfer {
    /// The transfer in the plane r0 x rf (no normal).
    pub fn new(
        r0: Vector3<f64>,
        rf: Vector3<f64>,
        tof_s: f64,
        revs: u32,
        branch: Branch,
        direction: Direction,
    ) -> Self {
        Transfer {
            r0,
            rf,
            tof_s,
            revs,
            branch,
            direction,
            normal: None,
        }
    }

    /// The same transfer with a plane normal.
    pub fn with_normal(self, normal: Option<Vector3<f64>>) -> Self {
        Transfer { normal, ..self }
    }
}

/// One solution: `revs` revolutions on `branch` (`Single` for 0, `Left`/`Right` for N >= 1).
/// Cheaper than [`solve_lambert`] when only one is needed. Returns
/// [`LambertError::Infeasible`] with the minimum time of flight when N revolutions cannot be
/// made in `tof_s`; other errors as [`solve_lambert`].
pub fn solve_lambert_branch(mu: f64, t: &Transfer) -> Result<LambertSolution, LambertError> {
    let Transfer {
        r0,
        rf,
        tof_s,
        revs,
        branch,
        direction,
        normal,
    } = t;
    let (tof_s, revs, branch) = (*tof_s, *revs, *branch);
    let normal_hint = normal.as_ref();
    if (revs == 0) != (branch == Branch::Single) {
        return Err(LambertError::Invalid {
            field: "branch",
            what: if revs == 0 {
                "single for 0 revolutions"
            } else {
                "left or right for N >= 1 revolutions"
            },
            value: branch.to_string(),
        });
    }
    let geo = Geometry::new(mu, r0, rf, *direction, normal_hint)?;
    let t = geo.nondim_tof(tof_s)?;
    match geo.feasibility(t, revs) {
        Feasibility::Yes(xm) => {
            let (x, it) = geo.solve_x(t, revs, branch, xm)?;
            Ok(geo.solution(x, revs, branch, it))
        }
        Feasibility::No(tm) => Err(LambertError::Infeasible {
            revs,
            min_tof_s: tm / geo.tscale,
        }),
    }
}

/// Minimum time of flight (s) of an N-revolution transfer from r0 to rf; 0 for N = 0 (fast
/// hyperbolic transfers have no lower bound). Same geometry rules and errors as
/// [`solve_lambert`].
pub fn min_tof_s(
    mu: f64,
    r0: &Vector3<f64>,
    rf: &Vector3<f64>,
    revs: u32,
    direction: Direction,
    normal_hint: Option<&Vector3<f64>>,
) -> Result<f64, LambertError> {
    let geo = Geometry::new(mu, r0, rf, direction, normal_hint)?;
    if revs == 0 {
        return Ok(0.0);
    }
    Ok(geo.min_time(revs).1 / geo.tscale)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn branch_and_direction_round_trip_through_strings() {
        for b in [Branch::Single, Branch::Left, Branch::Right] {
            assert_eq!(b.to_string().parse::<Branch>().unwrap(), b);
            let j = serde_json::to_string(&b).unwrap();
            assert_eq!(j, format!("\"{b}\""));
        }
        for d in [Direction::Prograde, Direction::Retrograde] {
            assert_eq!(d.to_string().parse::<Direction>().unwrap(), d);
        }
        assert!(
            "up".parse::<Branch>()
                .unwrap_err()
                .to_string()
                .contains("up")
        );
        assert_eq!(Direction::default(), Direction::Prograde);
    }

    #[test]
    fn lancaster_keeps_its_digits_near_lambda_minus_one() {
        // 360 deg between radii 0.4 km apart (lambda = -1 + 1.1e-7): Lancaster's form, used
        // away from x = 1, must agree with Lagrange's to rounding where Lagrange's is well
        // conditioned (lambda^2 (1 - x^2) away from 1, so not near x = 0); with acos it was
        // off by 4e-11.
        let r0 = Vector3::new(-244843.01497374475, -1770179.8383982861, 968382.8022865165);
        let rf = Vector3::new(-244843.06915342162, -1770180.2301095696, 968383.0165734845);
        let hint = Vector3::new(-0.0653128405844143, -0.471939969565024, -0.8792081084599704);
        let g = Geometry::new(1.26686534e8, &r0, &rf, Direction::Retrograde, Some(&hint)).unwrap();
        assert!(g.lambda < -0.9999998);
        for x in [-0.9, -0.7070856457120391, -0.5, 0.5, 0.75] {
            for n in [0, 1, 3] {
                let (a, b) = (g.tof(x, n), g.tof_lagrange(x, n));
                assert!((a - b).abs() <= 4e-15 * b, "x {x} n {n}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn time_of_flight_forms_agree_at_their_seams() {
        let r0 = Vector3::new(1.0, 0.0, 0.0);
        let rf = Vector3::new(-0.3, 1.2, 0.1);
        for dir in [Direction::Prograde, Direction::Retrograde] {
            let g = Geometry::new(1.0, &r0, &rf, dir, None).unwrap();
            for n in [0, 2] {
                for &x in &[0.8, 0.99, 1.01, 1.2] {
                    if n > 0 && x > 1.0 {
                        continue;
                    }
                    for dx in [-1e-9, 1e-9] {
                        let a = g.tof(x + dx, n);
                        let b = g.tof_lagrange(x + dx, n);
                        assert!((a - b).abs() <= 1e-12 * a.abs(), "x {x} n {n}: {a} vs {b}");
                    }
                }
            }
        }
    }
}
