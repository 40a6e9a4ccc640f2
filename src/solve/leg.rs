//! A J2-perturbed Lambert leg — the two-point boundary-value problem one solve answers — and
//! its checks.
//!
//! Source: the problem statement of Yang, Li, Feng & Vasile (JGCD 2022), Sec. II: find v0 so
//! that [r0, v0] propagated for tof under two-body + J2 gravity arrives at rf, with N complete
//! revolutions on a given branch of the Keplerian problem.
//!
//! Choices:
//! - The leg names its Keplerian family by (revs, branch, direction), the conventions of
//!   [`crate::kepler::lambert`]: `Single` iff revs = 0; `Left` is the smaller semi-major axis;
//!   prograde means h_z > 0. The J2 solution found is the one the iteration reaches from that
//!   Keplerian solution; J2 does not change h_z (the field is axisymmetric), so the sense of
//!   motion is kept.
//! - [`Leg::validate`] rejects everything a solver cannot start from, naming the field and the
//!   value: non-finite positions or positions at or inside the body's reference radius, a time
//!   of flight that is not finite and positive, a branch that does not match the revolution
//!   count, a normal that is not usable, a revolution count beyond the time of flight (with the
//!   minimum time of flight of that count, from [`crate::kepler::min_tof_s`]) and a transfer
//!   plane left undefined by (anti-)parallel r0 and rf with no normal to fix it. Field names
//!   are those of the command line and of batch lines: `r0`, `rf`, `tof`, `revs`, `branch`,
//!   `normal`.
//! - The arc itself is not checked against the body here: a trajectory that dips below the
//!   surface is a property of the solution ([`super::Solution::impact`]).

use crate::Vector3;
use crate::body::Body;
use crate::kepler::{
    Branch, DEGENERATE_SIN, Direction, LambertError, LambertSolution, Transfer, min_tof_s,
    solve_lambert_branch,
};

/// Most complete revolutions a leg may ask for (Galilean tours use legs of more than 10).
pub const MAX_REVS: u32 = 20;

/// One J2-perturbed Lambert problem: from `r0` to `rf` in `tof_s` around `body`.
#[derive(Clone, Debug, PartialEq)]
pub struct Leg {
    /// The central body (mu, R, J2).
    pub body: Body,
    /// Departure position, km.
    pub r0: Vector3<f64>,
    /// Arrival position, km.
    pub rf: Vector3<f64>,
    /// Time of flight, s.
    pub tof_s: f64,
    /// Complete revolutions N of the Keplerian family the solve starts from.
    pub revs: u32,
    /// `Single` iff `revs == 0`, else `Left` or `Right`.
    pub branch: Branch,
    /// Sense of motion (prograde: h_z > 0).
    pub direction: Direction,
    /// Departure-orbit normal (e.g. r0 x v0 of the orbit one leaves), needed only when r0 and
    /// rf are (anti-)parallel and so do not fix the transfer plane.
    pub normal: Option<Vector3<f64>>,
    /// Smallest radius the arc may pass at, km; `None`: the body's radius. An arc below it is
    /// an impact, not a solution.
    pub min_radius_km: Option<f64>,
}

/// Why a leg cannot be solved. Each variant names the field at fault.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LegError {
    /// A field's value is not usable.
    #[error("field {field}: must be {what}, got {value}")]
    Invalid {
        field: &'static str,
        what: String,
        value: String,
    },
    /// No N-revolution transfer fits in the time of flight.
    #[error(
        "field revs: no {revs}-revolution transfer fits in tof = {tof_s} s; the minimum time of \
         flight for {revs} revolutions between these positions is {min_tof_s} s"
    )]
    Infeasible {
        revs: u32,
        tof_s: f64,
        min_tof_s: f64,
    },
    /// r0 and rf are (anti-)parallel and no normal was given.
    #[error(
        "field rf: r0 and rf are (anti-)parallel (transfer angle {angle_deg} deg), so they do not \
         fix the transfer plane; give the departure orbit's normal, e.g. r0 x v0 \
         (--normal x,y,z on the command line, \"normal\": [x, y, z] in a batch line)"
    )]
    DegeneratePlane { angle_deg: f64 },
    /// The Keplerian geometry check failed for another reason (e.g. coincident positions).
    #[error("field {field}: {error}")]
    Kepler {
        field: &'static str,
        error: LambertError,
    },
}

fn fmt_vec(v: &Vector3<f64>) -> String {
    format!("[{}, {}, {}]", v.x, v.y, v.z)
}

/// The Keplerian branches of an N-revolution problem: `[Single]` for 0, `[Left, Right]` else.
pub fn branches_for(revs: u32) -> &'static [Branch] {
    if revs == 0 {
        &[Branch::Single]
    } else {
        &[Branch::Left, Branch::Right]
    }
}

impl Leg {
    /// A prograde leg without a normal.
    pub fn new(
        body: Body,
        r0: Vector3<f64>,
        rf: Vector3<f64>,
        tof_s: f64,
        revs: u32,
        branch: Branch,
    ) -> Self {
        Leg {
            body,
            r0,
            rf,
            tof_s,
            revs,
            branch,
            direction: Direction::Prograde,
            normal: None,
            min_radius_km: None,
        }
    }

    /// The smallest radius the arc may pass at, km (the body's radius unless the leg says).
    pub fn min_radius(&self) -> f64 {
        self.min_radius_km.unwrap_or(self.body.radius_km)
    }

    /// The family (revolutions, branch, direction) the leg asks for.
    pub fn family(&self) -> super::Family {
        super::Family {
            revs: self.revs,
            branch: Some(self.branch),
            direction: self.direction,
        }
    }

    /// Checks that a solver can start from this leg (see the module documentation).
    pub fn validate(&self) -> Result<(), LegError> {
        let invalid = |field, what: &str, value: String| {
            Err(LegError::Invalid {
                field,
                what: what.to_string(),
                value,
            })
        };
        let b = &self.body;
        if !(b.mu_km3_s2.is_finite() && b.mu_km3_s2 > 0.0) {
            return invalid(
                "body",
                "a body with finite, positive mu (km^3/s^2)",
                b.mu_km3_s2.to_string(),
            );
        }
        if !(b.radius_km.is_finite() && b.radius_km > 0.0) {
            return invalid(
                "body",
                "a body with finite, positive radius (km)",
                b.radius_km.to_string(),
            );
        }
        if !b.j2.is_finite() {
            return invalid("body", "a body with finite J2", b.j2.to_string());
        }
        for (field, r) in [("r0", &self.r0), ("rf", &self.rf)] {
            if !r.iter().all(|c| c.is_finite()) {
                return invalid(field, "three finite numbers (km)", fmt_vec(r));
            }
            let n = r.norm();
            if n <= b.radius_km {
                return invalid(
                    field,
                    &format!(
                        "outside {} (|r| > R = {} km)",
                        if b.name.is_empty() {
                            "the body"
                        } else {
                            &b.name
                        },
                        b.radius_km
                    ),
                    format!("{} (|r| = {n} km)", fmt_vec(r)),
                );
            }
        }
        if !(self.tof_s.is_finite() && self.tof_s > 0.0) {
            return invalid("tof", "finite and > 0 (s)", self.tof_s.to_string());
        }
        if self.revs > MAX_REVS {
            return invalid(
                "revs",
                &format!("at most {MAX_REVS}"),
                self.revs.to_string(),
            );
        }
        if let Some(m) = self.min_radius_km {
            let lowest = self.r0.norm().min(self.rf.norm());
            if !(m.is_finite() && m >= 0.0 && m < lowest) {
                return invalid(
                    "min_radius_km",
                    &format!(
                        "finite, >= 0 and below the lower of |r0| and |rf| ({lowest} km), which \
                         the arc passes by"
                    ),
                    m.to_string(),
                );
            }
        }
        if (self.revs == 0) != (self.branch == Branch::Single) {
            let what = if self.revs == 0 {
                "single for 0 revolutions"
            } else {
                "left or right for N >= 1 revolutions"
            };
            return invalid(
                "branch",
                what,
                format!("{} (revs = {})", self.branch, self.revs),
            );
        }
        if let Some(n) = &self.normal
            && (!n.iter().all(|c| c.is_finite()) || n.norm() == 0.0)
        {
            return invalid("normal", "three finite numbers, not all 0", fmt_vec(n));
        }
        let sin_t = (self.r0.normalize()).cross(&self.rf.normalize()).norm();
        if sin_t <= DEGENERATE_SIN && self.normal.is_none() {
            return Err(LegError::DegeneratePlane {
                angle_deg: sin_t.atan2(self.r0.dot(&self.rf)).to_degrees(),
            });
        }
        let min_tof = match min_tof_s(
            b.mu_km3_s2,
            &self.r0,
            &self.rf,
            self.revs,
            self.direction,
            self.normal.as_ref(),
        ) {
            // Back to r0 itself (a resonant return): the family of period tof / (N + 1).
            Err(LambertError::ZeroChord { .. }) if super::resonant::on_ray(&self.transfer()) => {
                if super::resonant::speed_km_s(b.mu_km3_s2, &self.transfer()).is_none() {
                    return invalid(
                        "tof",
                        &format!(
                            "long enough for an orbit of period tof / (revs + 1) to reach |r0| = \
                             {} km (rf = r0: a return after whole turns)",
                            self.r0.norm()
                        ),
                        self.tof_s.to_string(),
                    );
                }
                return Ok(());
            }
            r => r.map_err(|e| self.lambert_error(e))?,
        };
        if min_tof > self.tof_s {
            return Err(LegError::Infeasible {
                revs: self.revs,
                tof_s: self.tof_s,
                min_tof_s: min_tof,
            });
        }
        Ok(())
    }

    /// The leg's transfer geometry (r0 to rf), for the Keplerian layer.
    pub fn transfer(&self) -> Transfer {
        self.transfer_to(&self.rf)
    }

    /// The leg's transfer with `target` in place of rf.
    pub fn transfer_to(&self, target: &Vector3<f64>) -> Transfer {
        Transfer {
            r0: self.r0,
            rf: *target,
            tof_s: self.tof_s,
            revs: self.revs,
            branch: self.branch,
            direction: self.direction,
            normal: self.normal,
        }
    }

    /// The Keplerian Lambert solution to `target` with this leg's revolutions, branch,
    /// direction and normal.
    /// At zero chord on a full-turn leg (a return to r0 itself) it is the tangential member of
    /// the family of period tof / (N + 1) ([`super::resonant::kepler_member`]).
    pub fn lambert_to(&self, target: &Vector3<f64>) -> Result<LambertSolution, LambertError> {
        match solve_lambert_branch(self.body.mu_km3_s2, &self.transfer_to(target)) {
            Err(e @ LambertError::ZeroChord { .. })
                if super::resonant::on_ray(&self.transfer()) =>
            {
                super::resonant::kepler_member(self.body.mu_km3_s2, &self.transfer_to(target))
                    .ok_or(e)
            }
            r => r,
        }
    }

    /// A Lambert-solver error on this leg, as a [`LegError`] naming the field.
    pub fn lambert_error(&self, e: LambertError) -> LegError {
        match e {
            LambertError::DegeneratePlane { angle_deg } => LegError::DegeneratePlane { angle_deg },
            LambertError::Infeasible { revs, min_tof_s } => LegError::Infeasible {
                revs,
                tof_s: self.tof_s,
                min_tof_s,
            },
            LambertError::Invalid { field, .. } => {
                let field = match field {
                    "normal_hint" => "normal",
                    "tof_s" => "tof",
                    "r0" => "r0",
                    "rf" => "rf",
                    "branch" => "branch",
                    "max_revs" | "revs" => "revs",
                    _ => "leg",
                };
                LegError::Kepler { field, error: e }
            }
            LambertError::ZeroChord { .. } => LegError::Kepler {
                field: "rf",
                error: e,
            },
            LambertError::NoConvergence { .. } => LegError::Kepler {
                field: "leg",
                error: e,
            },
        }
    }
}
