//! The scenario file format (TOML, via serde): what a file holds, before any physics.
//! README.md's "Scenario files" section documents it with a complete commented example.
//!
//! Every table denies unknown fields, so a misspelt key is an error that names it. Values
//! keep the form the file gave them (a tof of "3.5 d" is written back as "3.5 d"), so that
//! load, save, load gives the same scenario.

use super::duration::Duration;
use super::time::EpochSpec;
use crate::solve::Method;
use serde::de::{self, MapAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;

/// The central body: a built-in name, or a table with its constants.
#[derive(Clone, Debug, PartialEq)]
pub enum BodySpec {
    Named(String),
    Custom(CustomBody),
}

/// A body that is not in the built-in table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CustomBody {
    pub name: String,
    /// Gravitational parameter, km^3/s^2.
    pub mu: f64,
    /// Equatorial (J2 reference) radius, km.
    pub radius: f64,
    /// Second zonal harmonic.
    pub j2: f64,
}

/// Scenario-wide solver defaults (`[solver]`); every key is optional.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSpec {
    /// Default method of every leg (fast when absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub method: Option<MethodName>,
    /// Convergence tolerance on the terminal miss, km (0.001 when absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerance_km: Option<f64>,
    /// Iteration cap (the method's own when absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_iterations: Option<usize>,
    /// Relative and absolute tolerance of every J2 propagation (1e-12 when absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub propagation_tolerance: Option<f64>,
}

impl SolverSpec {
    pub fn is_default(&self) -> bool {
        *self == SolverSpec::default()
    }
}

/// A moon override or addition (`[[moons]]`): a catalogue moon of the same name keeps the
/// values not given; a new moon needs radius and period (and GM and mean radius to be flown
/// by). The orbit keys (radius_km, period, inclination_deg, raan_deg, phase_deg) describe a
/// circular orbit: giving one for a moon on mean elements puts it on the circle through its
/// position at the scenario epoch, the other orbit keys taken from its elements.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MoonSpec {
    pub name: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius_km: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub period: Option<Duration>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inclination_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub raan_deg: Option<f64>,
    /// Argument of latitude at the scenario epoch, degrees.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phase_deg: Option<f64>,
    /// Gravitational parameter, km^3/s^2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gm_km3_s2: Option<f64>,
    /// Mean radius of the moon itself, km.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mean_radius_km: Option<f64>,
    /// Lowest flyby altitude above the mean radius, km (default 100).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_flyby_altitude_km: Option<f64>,
}

impl MoonSpec {
    /// Whether the table gives a key of the circular orbit.
    pub fn has_orbit_keys(&self) -> bool {
        self.radius_km.is_some()
            || self.period.is_some()
            || self.inclination_deg.is_some()
            || self.raan_deg.is_some()
            || self.phase_deg.is_some()
    }
}

/// One transfer leg (`[[legs]]`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LegSpec {
    pub name: String,
    pub departure: Endpoint,
    pub arrival: Endpoint,
    /// Departure epoch: s past the scenario epoch or a date (default: the previous leg's
    /// arrival epoch, or the scenario epoch for the first leg).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub depart_epoch: Option<EpochSpec>,
    /// Time of flight; give this or `arrive_epoch`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tof: Option<Duration>,
    /// Arrival epoch, s past the scenario epoch or a date; give this or `tof`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub arrive_epoch: Option<EpochSpec>,
    /// Complete revolutions: a count (default 0) or "all" (every feasible N up to `max_revs`).
    #[serde(default, skip_serializing_if = "Revs::is_default")]
    pub revs: Revs,
    /// Upper bound of `revs = "all"` (default 10).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_revs: Option<u32>,
    /// left, right or both (default both; ignored for N = 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub branch: Option<BranchChoice>,
    /// Overrides the scenario's method for this leg.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub method: Option<MethodName>,
    /// Sense of the transfer about +z (default: that of the departure orbit when it has a
    /// velocity, else prograde).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub prograde: Option<bool>,
    /// Transfer-plane normal for 180/360-degree legs (default: the departure orbit's r x v).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub normal: Option<[f64; 3]>,
    /// Smallest radius the arc may pass at, km (default: the body's radius).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_radius_km: Option<f64>,
}

/// Where a leg starts or ends.
#[derive(Clone, Debug, PartialEq)]
pub enum Endpoint {
    /// The previous leg's arrival ("previous"; departures only).
    Previous,
    /// A Cartesian position, km, optionally with the velocity of the orbit there, km/s.
    Position {
        position: [f64; 3],
        velocity: Option<[f64; 3]>,
    },
    /// Classical elements of the orbit the spacecraft is on, at the endpoint's epoch.
    Elements(ElementsSpec),
    /// A moon of the body, at the endpoint's epoch.
    Moon(String),
    /// A flyby of a moon: the position of `Moon`, and the arrival and the next leg's
    /// departure meet there at one epoch; `min_altitude_km` overrides the moon's lowest
    /// flyby altitude.
    Flyby {
        moon: String,
        min_altitude_km: Option<f64>,
    },
}

impl Endpoint {
    /// The moon of a moon or flyby endpoint.
    pub fn moon_name(&self) -> Option<&str> {
        match self {
            Endpoint::Moon(m) | Endpoint::Flyby { moon: m, .. } => Some(m),
            _ => None,
        }
    }
}

/// Classical orbital elements; angles in degrees. The size and shape are `a` and `e`, or
/// `rp` and `ra`; the anomaly is `nu` (true) or `m` (mean), 0 when neither is given.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ElementsSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub a: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub e: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rp: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ra: Option<f64>,
    #[serde(default)]
    pub i: f64,
    #[serde(default)]
    pub raan: f64,
    #[serde(default)]
    pub argp: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nu: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub m: Option<f64>,
}

/// Revolution count of a leg.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Revs {
    Count(u32),
    /// Every N from 0 to `max_revs` that the tof allows.
    All,
}

impl Default for Revs {
    fn default() -> Self {
        Revs::Count(0)
    }
}

impl Revs {
    pub fn is_default(&self) -> bool {
        *self == Revs::Count(0)
    }
}

/// Which Keplerian branch(es) of an N >= 1 leg to solve from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BranchChoice {
    Left,
    Right,
    Both,
}

/// Why a value of a scenario file does not parse, with the value as given. Only the serde
/// message of these reaches the loader, which adds the file, line, leg and field.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum FormatError {
    /// An endpoint table that is not exactly one kind of endpoint; `given` lists the kinds it
    /// holds (empty: none).
    #[error(
        "an endpoint is exactly one of: \"previous\", {{ position = [x, y, z] }} (km, with an \
         optional velocity), {{ moon = \"Name\" }}, {{ flyby = \"Name\" }} (with an optional \
         min_altitude_km), or elements {{ a, e (or rp, ra), i, raan, argp, nu (or m) }}; got {}",
        if .given.is_empty() { "none of them".to_string() } else { .given.join(" and ") }
    )]
    EndpointKind { given: Vec<&'static str> },
    /// A velocity without a position.
    #[error("velocity is only allowed together with position")]
    VelocityWithoutPosition,
    /// A minimum altitude without a flyby.
    #[error("min_altitude_km is only allowed together with flyby")]
    AltitudeWithoutFlyby,
    /// A string endpoint other than "previous".
    #[error(
        "expected \"previous\" or a table, got the string '{given}' (a moon is written \
         {{ moon = \"{given}\" }})"
    )]
    EndpointString { given: String },
    /// A revolution count below 0.
    #[error("revs must be 0 or more, got {given}")]
    NegativeRevs { given: i64 },
    /// A revolution count above `u32::MAX`.
    #[error("revs must be at most {}, got {given}", u32::MAX)]
    TooManyRevs { given: u64 },
    /// A revs string other than "all".
    #[error("revs must be a count or \"all\", got '{given}'")]
    RevsWord { given: String },
    /// A branch other than left, right or both.
    #[error("branch must be left, right or both, got '{given}'")]
    UnknownBranch { given: String },
}

/// A method name in a file (fast, dnn, sn, hl).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MethodName(pub Method);

// ---- serde for the enums above: strings and tables, with errors that say what is allowed.

impl Serialize for BodySpec {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            BodySpec::Named(n) => s.serialize_str(n),
            BodySpec::Custom(c) => c.serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for BodySpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = BodySpec;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a body name (\"jupiter\") or a table {name, mu, radius, j2}")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<BodySpec, E> {
                Ok(BodySpec::Named(v.to_string()))
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<BodySpec, A::Error> {
                CustomBody::deserialize(de::value::MapAccessDeserializer::new(map))
                    .map(BodySpec::Custom)
            }
        }
        d.deserialize_any(V)
    }
}

/// The table form of an endpoint, before it is told apart.
#[derive(Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct EndpointTable {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    position: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    velocity: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    moon: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    flyby: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    min_altitude_km: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    a: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    e: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    rp: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    ra: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    i: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    raan: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    argp: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    nu: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    m: Option<f64>,
}

impl EndpointTable {
    fn into_endpoint(self) -> Result<Endpoint, FormatError> {
        let elements = [
            self.a, self.e, self.rp, self.ra, self.i, self.raan, self.argp,
        ]
        .iter()
        .chain([self.nu, self.m].iter())
        .any(Option::is_some);
        let kinds: Vec<&'static str> = [
            (self.position.is_some(), "position"),
            (self.moon.is_some(), "moon"),
            (self.flyby.is_some(), "flyby"),
            (elements, "orbital elements"),
        ]
        .iter()
        .filter(|k| k.0)
        .map(|k| k.1)
        .collect();
        if kinds.len() != 1 {
            return Err(FormatError::EndpointKind { given: kinds });
        }
        if self.velocity.is_some() && self.position.is_none() {
            return Err(FormatError::VelocityWithoutPosition);
        }
        if self.min_altitude_km.is_some() && self.flyby.is_none() {
            return Err(FormatError::AltitudeWithoutFlyby);
        }
        if let Some(moon) = self.flyby {
            return Ok(Endpoint::Flyby {
                moon,
                min_altitude_km: self.min_altitude_km,
            });
        }
        if let Some(position) = self.position {
            return Ok(Endpoint::Position {
                position,
                velocity: self.velocity,
            });
        }
        if let Some(moon) = self.moon {
            return Ok(Endpoint::Moon(moon));
        }
        Ok(Endpoint::Elements(ElementsSpec {
            a: self.a,
            e: self.e,
            rp: self.rp,
            ra: self.ra,
            i: self.i.unwrap_or(0.0),
            raan: self.raan.unwrap_or(0.0),
            argp: self.argp.unwrap_or(0.0),
            nu: self.nu,
            m: self.m,
        }))
    }
}

impl Serialize for Endpoint {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let t = match self {
            Endpoint::Previous => return s.serialize_str("previous"),
            Endpoint::Position { position, velocity } => EndpointTable {
                position: Some(*position),
                velocity: *velocity,
                ..Default::default()
            },
            Endpoint::Moon(m) => EndpointTable {
                moon: Some(m.clone()),
                ..Default::default()
            },
            Endpoint::Flyby {
                moon,
                min_altitude_km,
            } => EndpointTable {
                flyby: Some(moon.clone()),
                min_altitude_km: *min_altitude_km,
                ..Default::default()
            },
            Endpoint::Elements(e) => EndpointTable {
                a: e.a,
                e: e.e,
                rp: e.rp,
                ra: e.ra,
                i: Some(e.i),
                raan: Some(e.raan),
                argp: Some(e.argp),
                nu: e.nu,
                m: e.m,
                ..Default::default()
            },
        };
        t.serialize(s)
    }
}

impl<'de> Deserialize<'de> for Endpoint {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Endpoint;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(
                    "\"previous\" or a table with position, moon, flyby or orbital elements",
                )
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Endpoint, E> {
                if v.trim().eq_ignore_ascii_case("previous") {
                    Ok(Endpoint::Previous)
                } else {
                    Err(E::custom(FormatError::EndpointString {
                        given: v.to_string(),
                    }))
                }
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Endpoint, A::Error> {
                EndpointTable::deserialize(de::value::MapAccessDeserializer::new(map))?
                    .into_endpoint()
                    .map_err(de::Error::custom)
            }
        }
        d.deserialize_any(V)
    }
}

impl Serialize for Revs {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Revs::Count(n) => s.serialize_u32(*n),
            Revs::All => s.serialize_str("all"),
        }
    }
}

impl<'de> Deserialize<'de> for Revs {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Revs;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a revolution count (0, 1, 2, ...) or \"all\"")
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Revs, E> {
                match u64::try_from(v) {
                    Ok(n) => self.visit_u64(n),
                    Err(_) => Err(E::custom(FormatError::NegativeRevs { given: v })),
                }
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Revs, E> {
                u32::try_from(v)
                    .map(Revs::Count)
                    .map_err(|_| E::custom(FormatError::TooManyRevs { given: v }))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Revs, E> {
                if v.trim().eq_ignore_ascii_case("all") {
                    Ok(Revs::All)
                } else {
                    Err(E::custom(FormatError::RevsWord {
                        given: v.to_string(),
                    }))
                }
            }
        }
        d.deserialize_any(V)
    }
}

impl fmt::Display for BranchChoice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            BranchChoice::Left => "left",
            BranchChoice::Right => "right",
            BranchChoice::Both => "both",
        })
    }
}

impl std::str::FromStr for BranchChoice {
    type Err = FormatError;
    fn from_str(s: &str) -> Result<Self, FormatError> {
        match s.trim().to_ascii_lowercase().as_str() {
            "left" => Ok(BranchChoice::Left),
            "right" => Ok(BranchChoice::Right),
            "both" => Ok(BranchChoice::Both),
            _ => Err(FormatError::UnknownBranch {
                given: s.to_string(),
            }),
        }
    }
}

impl Serialize for BranchChoice {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for BranchChoice {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map_err(de::Error::custom)
    }
}

impl Serialize for MethodName {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(&self.0)
    }
}

impl<'de> Deserialize<'de> for MethodName {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map(MethodName).map_err(de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const P: &str = "\"previous\"";

    /// The message of a leg with `departure` and `extra` lines that does not parse.
    fn leg_error(departure: &str, extra: &str) -> String {
        let text = format!(
            "name = \"l\"\ndeparture = {departure}\narrival = {{ moon = \"Io\" }}\n{extra}"
        );
        toml::from_str::<LegSpec>(&text)
            .unwrap_err()
            .message()
            .to_string()
    }

    #[test]
    fn bad_values_name_the_value() {
        assert_eq!(
            "middle".parse::<BranchChoice>(),
            Err(FormatError::UnknownBranch {
                given: "middle".into()
            })
        );
        assert!(leg_error(P, "revs = -2").contains("revs must be 0 or more, got -2"));
        assert!(leg_error(P, "revs = 5000000000").contains("revs must be at most 4294967295"));
        assert!(leg_error(P, "revs = \"many\"").contains("got 'many'"));
        assert!(leg_error(P, "branch = \"up\"").contains("got 'up'"));
        assert!(leg_error(P, "method = \"magic\"").contains("unknown method 'magic'"));
        let both = leg_error("{ moon = \"Io\", a = 1e6 }", "");
        assert!(both.contains("got moon and orbital elements"), "{both}");
        assert_eq!(
            EndpointTable::default().into_endpoint(),
            Err(FormatError::EndpointKind { given: vec![] })
        );
        let v = EndpointTable {
            velocity: Some([0.0, 1.0, 0.0]),
            moon: Some("Io".into()),
            ..Default::default()
        };
        assert_eq!(v.into_endpoint(), Err(FormatError::VelocityWithoutPosition));
    }
}
