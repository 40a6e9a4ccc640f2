//! Sample ranges: the box of initial orbits and times of flight a model is trained on.
//!
//! Radii are in multiples of the body's equatorial radius R; angles in rad; tof in multiples
//! of the initial orbit's Keplerian period T = 2 pi sqrt(a^3 / mu).
//! Jupiter's are the paper's (Yang et al. 2022, Sec. V.A): rp in [5, 30] R, ra in [rp, 30] R,
//! i in [0, pi], tof in (0, 10 T). The other bodies' defaults are ours: from just above the
//! atmosphere or ring system out past the main moons, chosen so a transfer never grazes the body.

use serde::{Deserialize, Serialize};

/// The sampling box of one model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SampleRanges {
    /// Periapsis radius bounds, in body radii.
    pub rp_min_r: f64,
    pub rp_max_r: f64,
    /// Upper bound of the apoapsis radius, in body radii (lower bound is the drawn rp).
    pub ra_max_r: f64,
    /// Inclination bounds, rad.
    pub inc_min_rad: f64,
    pub inc_max_rad: f64,
    /// Time-of-flight bounds, in periods of the initial orbit.
    pub tof_min_periods: f64,
    pub tof_max_periods: f64,
    /// J2 bounds of a universal box, whose every sample draws its own J2 (the box is then in
    /// the body's units, see [`UNIVERSAL`]); `None` for one body's box.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub j2: Option<[f64; 2]>,
}

/// The name a universal sample set and model go by (`--body any`).
pub const UNIVERSAL: &str = "any";

/// The body a universal sample is drawn and propagated for: Jupiter's mu and R (as units
/// only: in the body's units every scale gives the same samples) with the sample's own J2.
pub fn universal_body(j2: f64) -> crate::body::Body {
    crate::body::Body {
        name: UNIVERSAL.to_string(),
        j2,
        ..crate::body::Body::builtin("jupiter").expect("jupiter is built in")
    }
}

use crate::body::MAX_J2;

/// Errors in a user-given range.
#[derive(Debug, thiserror::Error, PartialEq)]
#[error("sample range {field} = {value}: {why}")]
pub struct RangeError {
    pub field: &'static str,
    pub value: f64,
    pub why: &'static str,
}

impl SampleRanges {
    /// The default box for a built-in body name (unknown names get Jupiter's shape of box).
    pub fn default_for(body_name: &str) -> SampleRanges {
        if body_name == UNIVERSAL {
            return Self::universal();
        }
        let (lo, hi) = match body_name {
            "jupiter" => (5.0, 30.0),
            "earth" => (1.05, 12.0),
            "mars" => (1.1, 12.0),
            "saturn" => (2.5, 25.0),
            "uranus" => (2.0, 25.0),
            "neptune" => (2.0, 20.0),
            _ => (5.0, 30.0),
        };
        SampleRanges {
            rp_min_r: lo,
            rp_max_r: hi,
            ra_max_r: hi,
            inc_min_rad: 0.0,
            inc_max_rad: std::f64::consts::PI,
            tof_min_periods: 0.0,
            tof_max_periods: 10.0,
            j2: None,
        }
    }

    /// The universal box: every built-in body's box (rp from Earth's 1.05 R to Jupiter's 30 R,
    /// ra up to 30 R), J2 from 0 to 0.02 (the six bodies have 1.1e-3 to 1.6e-2), and tof up to
    /// 21 periods, so that N runs from 0 to 20.
    pub fn universal() -> SampleRanges {
        SampleRanges {
            rp_min_r: 1.05,
            rp_max_r: 30.0,
            ra_max_r: 30.0,
            inc_min_rad: 0.0,
            inc_max_rad: std::f64::consts::PI,
            tof_min_periods: 0.0,
            tof_max_periods: 21.0,
            j2: Some([0.0, 0.02]),
        }
    }

    /// The paper's Section III box (Yang et al. 2022, Table 1), used for its sample-form study
    /// (Tables 2-3, Fig. 3): the body's radii (Jupiter: rp in [5, 30] R, ra in [rp, 30] R),
    /// inclination in [0, 1] rad, tof in (0, 1) T. The defaults ([`Self::default_for`]) are
    /// the wider Section V.A box the shipped models are trained on.
    pub fn table1_for(body_name: &str) -> SampleRanges {
        SampleRanges {
            inc_min_rad: 0.0,
            inc_max_rad: 1.0,
            tof_min_periods: 0.0,
            tof_max_periods: 1.0,
            ..Self::default_for(body_name)
        }
    }

    /// Checks that the box is non-empty and physical.
    pub fn validate(&self) -> Result<(), RangeError> {
        let err = |field, value, why| Err(RangeError { field, value, why });
        for (f, v) in [
            ("rp_min_r", self.rp_min_r),
            ("rp_max_r", self.rp_max_r),
            ("ra_max_r", self.ra_max_r),
            ("inc_min_rad", self.inc_min_rad),
            ("inc_max_rad", self.inc_max_rad),
            ("tof_min_periods", self.tof_min_periods),
            ("tof_max_periods", self.tof_max_periods),
        ] {
            if !v.is_finite() {
                return err(f, v, "must be finite");
            }
        }
        if self.rp_min_r <= 1.0 {
            return err(
                "rp_min_r",
                self.rp_min_r,
                "must be above the surface (> 1 R)",
            );
        }
        if self.rp_max_r < self.rp_min_r {
            return err("rp_max_r", self.rp_max_r, "must be >= rp_min_r");
        }
        if self.ra_max_r < self.rp_max_r {
            return err("ra_max_r", self.ra_max_r, "must be >= rp_max_r");
        }
        if self.inc_min_rad < 0.0 || self.inc_max_rad > std::f64::consts::PI {
            return err("inc", self.inc_max_rad, "inclinations must lie in [0, pi]");
        }
        if self.inc_max_rad < self.inc_min_rad {
            return err("inc_max_rad", self.inc_max_rad, "must be >= inc_min_rad");
        }
        if let Some([lo, hi]) = self.j2 {
            if !(lo.is_finite() && lo >= 0.0) {
                return err("j2_min", lo, "must be finite and >= 0");
            }
            if !(hi.is_finite() && hi >= lo && hi <= MAX_J2) {
                return err("j2_max", hi, "must be finite, >= j2_min and <= 0.05");
            }
        }
        if self.tof_min_periods < 0.0 || self.tof_max_periods <= self.tof_min_periods {
            return err(
                "tof_max_periods",
                self.tof_max_periods,
                "need 0 <= tof_min_periods < tof_max_periods",
            );
        }
        Ok(())
    }
}
