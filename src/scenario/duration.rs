//! Durations and epochs in scenario files: a number of seconds, or a string with a unit
//! ("3.5 d", "12 h", "90 min", "45 s"). The text is kept so that a saved file says what the
//! analyst wrote.

use serde::de::{self, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;

/// A time span (tof) or an epoch (seconds past the scenario epoch), s.
#[derive(Clone, Debug, PartialEq)]
pub struct Duration {
    /// The value in seconds.
    pub seconds: f64,
    /// What the file said when it was a string with a unit (written back verbatim).
    pub text: Option<String>,
}

/// Why a time text does not parse; each variant holds the text as given (the caller names
/// the field: the loader's [`super::Issue`], the form's [`super::edit::EditError`]).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum DurationError {
    /// The text does not start with a number.
    #[error("expected a number of seconds or a number with a unit (s, min, h, d), got '{text}'")]
    NotANumber {
        text: String,
        #[source]
        source: std::num::ParseFloatError,
    },
    /// A unit that is not one of [`UNITS`].
    #[error("unknown time unit '{unit}' in '{text}'; use s, min, h or d")]
    UnknownUnit { unit: String, text: String },
    /// The number times the unit is not finite.
    #[error("'{text}' is not a finite time")]
    NotFinite { text: String },
}

/// Units accepted after a number, with their length in seconds.
const UNITS: [(&str, f64); 11] = [
    ("s", 1.0),
    ("sec", 1.0),
    ("seconds", 1.0),
    ("min", 60.0),
    ("minutes", 60.0),
    ("h", 3600.0),
    ("hr", 3600.0),
    ("hours", 3600.0),
    ("d", 86400.0),
    ("day", 86400.0),
    ("days", 86400.0),
];

impl Duration {
    /// A plain number of seconds.
    pub fn seconds(seconds: f64) -> Self {
        Duration {
            seconds,
            text: None,
        }
    }

    /// Parses "3.5 d", "12h", "3600" (seconds) and the like.
    pub fn parse(text: &str) -> Result<Self, DurationError> {
        let t = text.trim();
        let split = t
            .find(|c: char| c.is_ascii_alphabetic() && c != 'e' && c != 'E')
            .unwrap_or(t.len());
        let (num, unit) = t.split_at(split);
        let value: f64 = num
            .trim()
            .parse()
            .map_err(|source| DurationError::NotANumber {
                text: text.to_string(),
                source,
            })?;
        let unit = unit.trim().to_ascii_lowercase();
        let scale = if unit.is_empty() {
            1.0
        } else {
            UNITS
                .iter()
                .find(|(u, _)| *u == unit)
                .map(|(_, s)| *s)
                .ok_or_else(|| DurationError::UnknownUnit {
                    unit: unit.clone(),
                    text: text.to_string(),
                })?
        };
        let seconds = value * scale;
        if !seconds.is_finite() {
            return Err(DurationError::NotFinite {
                text: text.to_string(),
            });
        }
        Ok(Duration {
            seconds,
            text: Some(t.to_string()),
        })
    }
}

impl fmt::Display for Duration {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.text {
            Some(t) => f.write_str(t),
            None => write!(f, "{} s", self.seconds),
        }
    }
}

impl Serialize for Duration {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match &self.text {
            Some(t) => s.serialize_str(t),
            None => s.serialize_f64(self.seconds),
        }
    }
}

impl<'de> Deserialize<'de> for Duration {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Duration;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number of seconds or a string such as \"3.5 d\", \"12 h\"")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Duration, E> {
                Ok(Duration::seconds(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Duration, E> {
                Ok(Duration::seconds(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Duration, E> {
                Ok(Duration::seconds(v as f64))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Duration, E> {
                Duration::parse(v).map_err(E::custom)
            }
        }
        d.deserialize_any(V)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_scale_to_seconds() {
        assert_eq!(Duration::parse("3.5 d").unwrap().seconds, 3.5 * 86400.0);
        assert_eq!(Duration::parse("12h").unwrap().seconds, 43200.0);
        assert_eq!(Duration::parse("90 min").unwrap().seconds, 5400.0);
        assert_eq!(Duration::parse("1e3 s").unwrap().seconds, 1000.0);
        assert_eq!(Duration::parse("2500").unwrap().seconds, 2500.0);
    }

    #[test]
    fn bad_text_names_what_is_wrong() {
        assert_eq!(
            Duration::parse("3 weeks").unwrap_err(),
            DurationError::UnknownUnit {
                unit: "weeks".into(),
                text: "3 weeks".into()
            }
        );
        assert!(
            Duration::parse("3 weeks")
                .unwrap_err()
                .to_string()
                .contains("unknown time unit 'weeks'")
        );
        let e = Duration::parse("soon").unwrap_err();
        assert!(matches!(&e, DurationError::NotANumber { text, .. } if text == "soon"));
        assert!(e.to_string().contains("'soon'"), "{e}");
        assert!(std::error::Error::source(&e).is_some());
        assert!(matches!(
            Duration::parse("1e308 d"),
            Err(DurationError::NotFinite { .. })
        ));
        assert!(Duration::parse("2 rev").is_err());
    }
}
