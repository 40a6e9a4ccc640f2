//! Central bodies: gravitational parameter, equatorial (J2 reference) radius and J2.
//!
//! Units: mu in km^3/s^2, radius in km; J2 is dimensionless and always goes with its
//! reference radius. Constants are the NASA fact-sheet set used by Yang et al. (2022) for
//! Jupiter (see ../shared/reference.md).

use serde::{Deserialize, Serialize};

/// A central body whose gravity is modelled as a point mass plus the J2 zonal term.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Body {
    /// Lower-case name, e.g. `jupiter`.
    pub name: String,
    /// Gravitational parameter, km^3/s^2.
    pub mu_km3_s2: f64,
    /// Equatorial radius that J2 is referenced to, km.
    pub radius_km: f64,
    /// Second zonal harmonic (dimensionless, >= 0).
    pub j2: f64,
}

/// Errors from looking up or defining a body.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum BodyError {
    #[error("unknown body '{name}'; known bodies: {known}")]
    Unknown { name: String, known: String },
    #[error("body '{name}': {field} must be {what}, got {value}")]
    Invalid {
        name: String,
        field: &'static str,
        what: &'static str,
        value: f64,
    },
}

/// The largest J2 a body may have.
pub const MAX_J2: f64 = 0.05;

/// The built-in table: (name, mu km^3/s^2, R km, J2).
const BUILTIN: [(&str, f64, f64, f64); 6] = [
    ("jupiter", 1.26686534e8, 71492.0, 1.4736e-2),
    ("earth", 3.986004418e5, 6378.137, 1.08262668e-3),
    ("mars", 4.282837e4, 3396.19, 1.96045e-3),
    ("saturn", 3.7931187e7, 60268.0, 1.6298e-2),
    ("uranus", 5.793939e6, 25559.0, 3.34343e-3),
    ("neptune", 6.836529e6, 24764.0, 3.411e-3),
];

impl Body {
    /// Looks a built-in body up by name, case-insensitively.
    pub fn builtin(name: &str) -> Result<Body, BodyError> {
        let key = name.trim().to_ascii_lowercase();
        BUILTIN
            .iter()
            .find(|b| b.0 == key)
            .map(|&(n, mu, r, j2)| Body {
                name: n.to_string(),
                mu_km3_s2: mu,
                radius_km: r,
                j2,
            })
            .ok_or_else(|| BodyError::Unknown {
                name: name.to_string(),
                known: Self::builtin_names().join(", "),
            })
    }

    /// Names of the built-in bodies, in table order.
    pub fn builtin_names() -> Vec<&'static str> {
        BUILTIN.iter().map(|b| b.0).collect()
    }

    /// Every built-in body, in table order.
    pub fn all_builtin() -> Vec<Body> {
        Self::builtin_names()
            .into_iter()
            .map(|n| Self::builtin(n).expect("table entry"))
            .collect()
    }

    /// A user-defined body; mu and radius must be finite and positive, J2 in [0, [`MAX_J2`]].
    pub fn custom(name: &str, mu_km3_s2: f64, radius_km: f64, j2: f64) -> Result<Body, BodyError> {
        let invalid = |field, what, value| BodyError::Invalid {
            name: name.to_string(),
            field,
            what,
            value,
        };
        if !(mu_km3_s2.is_finite() && mu_km3_s2 > 0.0) {
            return Err(invalid("mu", "finite and positive (km^3/s^2)", mu_km3_s2));
        }
        if !(radius_km.is_finite() && radius_km > 0.0) {
            return Err(invalid("radius", "finite and positive (km)", radius_km));
        }
        // No planet comes near 0.05 (Saturn's 0.0163 is the largest; all the mass on the
        // equator's rim would give 0.5): above it the value is a slip, not a body.
        if !(j2.is_finite() && (0.0..=MAX_J2).contains(&j2)) {
            return Err(invalid("j2", "finite and in [0, 0.05]", j2));
        }
        Ok(Body {
            name: name.to_ascii_lowercase(),
            mu_km3_s2,
            radius_km,
            j2,
        })
    }

    /// Keplerian period of an orbit with semi-major axis `a_km`, s.
    pub fn period_s(&self, a_km: f64) -> f64 {
        std::f64::consts::TAU * (a_km.powi(3) / self.mu_km3_s2).sqrt()
    }

    /// The same body with J2 switched off (two-body dynamics), for oracles and tests.
    pub fn without_j2(&self) -> Body {
        Body {
            j2: 0.0,
            ..self.clone()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lookup_is_case_insensitive_and_exact() {
        let j = Body::builtin("JuPiTeR").unwrap();
        assert_eq!(j.mu_km3_s2, 1.26686534e8);
        assert_eq!(j.radius_km, 71492.0);
        assert_eq!(j.j2, 1.4736e-2);
        assert_eq!(Body::all_builtin().len(), 6);
    }

    #[test]
    fn unknown_body_lists_known_ones() {
        let e = Body::builtin("pluto").unwrap_err().to_string();
        assert!(
            e.contains("pluto") && e.contains("jupiter") && e.contains("neptune"),
            "{e}"
        );
    }

    #[test]
    fn custom_body_validates_each_field() {
        assert!(Body::custom("x", 1.0, 1.0, 0.0).is_ok());
        let e = Body::custom("x", -1.0, 1.0, 0.0).unwrap_err().to_string();
        assert!(e.contains("mu") && e.contains("-1"), "{e}");
        let e = Body::custom("x", 1.0, f64::NAN, 0.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("radius") && e.contains("NaN"), "{e}");
        let e = Body::custom("x", 1.0, 1.0, -1e-3).unwrap_err().to_string();
        assert!(e.contains("j2"), "{e}");
    }
}
