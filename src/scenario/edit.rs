//! Field-by-field editing of a leg, for forms (the TUI): each field's value is shown and typed
//! as its TOML text (`{ moon = "Europa" }`, `"3.5 d"`, `2`), and a bare word or phrase is taken
//! as a string, so `3.5 d`, `previous`, `left` and `all` need no quotes. An empty text clears an
//! optional field. A bad value is refused with a message; the leg is unchanged.

use super::duration::Duration;
use super::format::{Endpoint, LegSpec, MethodName, Revs};
use crate::body::Body;
use serde::de::DeserializeOwned;
use serde::de::IntoDeserializer;
use serde::de::value::{Error as ValueError, StrDeserializer};

/// Why a field cannot be shown or set; the leg is unchanged.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum EditError {
    /// Not one of [`LegSpec::FIELDS`].
    #[error("unknown leg field '{field}'; fields: {}", LegSpec::FIELDS.join(", "))]
    UnknownField { field: String },
    /// A field that must have a value was given none.
    #[error("{field}: must not be empty")]
    Empty { field: &'static str },
    /// The text is not a value of the field. `reason` is the TOML or serde message (for the
    /// field's own types, the [`super::DurationError`] or [`super::FormatError`] text): serde
    /// passes errors on as text, so there is no error value to keep as a source.
    #[error("{field}: {reason}")]
    BadValue {
        field: String,
        text: String,
        reason: String,
    },
}

impl LegSpec {
    /// The editable fields, in form order.
    pub const FIELDS: &'static [&'static str] = &[
        "name",
        "departure",
        "arrival",
        "depart_epoch",
        "tof",
        "arrive_epoch",
        "revs",
        "max_revs",
        "branch",
        "method",
        "prograde",
        "normal",
    ];

    /// A valid new leg around `body`: between two points 10 and 12 body radii out, a quarter
    /// turn apart, in about a quarter of a 12-radius orbit's period.
    pub fn example(name: &str, body: &Body) -> LegSpec {
        let r = body.radius_km;
        LegSpec {
            name: name.to_string(),
            departure: Endpoint::Position {
                position: [10.0 * r, 0.0, 0.0],
                velocity: None,
            },
            arrival: Endpoint::Position {
                position: [0.0, 12.0 * r, 0.0],
                velocity: None,
            },
            depart_epoch: None,
            tof: Some(Duration::seconds((0.3 * body.period_s(12.0 * r)).round())),
            arrive_epoch: None,
            revs: Revs::Count(0),
            max_revs: None,
            branch: None,
            method: None,
            prograde: None,
            normal: None,
            min_radius_km: None,
        }
    }

    /// The field's value as TOML text (empty for an unset optional field).
    pub fn field_text(&self, field: &str) -> Result<String, EditError> {
        fn text<T: serde::Serialize>(v: &T) -> String {
            toml::Value::try_from(v).map_or_else(|e| format!("<{e}>"), |v| v.to_string())
        }
        fn opt<T: serde::Serialize>(v: &Option<T>) -> String {
            v.as_ref().map_or_else(String::new, text)
        }
        Ok(match field {
            "name" => self.name.clone(),
            "departure" => text(&self.departure),
            "arrival" => text(&self.arrival),
            "depart_epoch" => opt(&self.depart_epoch),
            "tof" => opt(&self.tof),
            "arrive_epoch" => opt(&self.arrive_epoch),
            "revs" => text(&self.revs),
            "max_revs" => opt(&self.max_revs),
            "branch" => opt(&self.branch),
            "method" => opt(&self.method),
            "prograde" => opt(&self.prograde),
            "normal" => opt(&self.normal),
            _ => return Err(unknown(field)),
        })
    }

    /// Sets a field from its text (see the module documentation).
    pub fn set_field(&mut self, field: &str, text: &str) -> Result<(), EditError> {
        let t = text.trim();
        let blank = t.is_empty();
        match field {
            "name" => {
                if blank {
                    return Err(EditError::Empty { field: "name" });
                }
                self.name = t.to_string();
            }
            "departure" => self.departure = value(field, t)?,
            "arrival" => self.arrival = value(field, t)?,
            "depart_epoch" => self.depart_epoch = optional(field, t)?,
            "tof" => self.tof = optional::<Duration>(field, t)?,
            "arrive_epoch" => self.arrive_epoch = optional(field, t)?,
            "revs" => {
                self.revs = if blank {
                    Revs::Count(0)
                } else {
                    value(field, t)?
                }
            }
            "max_revs" => self.max_revs = optional(field, t)?,
            "branch" => self.branch = optional(field, t)?,
            "method" => self.method = optional::<MethodName>(field, t)?,
            "prograde" => self.prograde = optional(field, t)?,
            "normal" => self.normal = optional(field, t)?,
            _ => return Err(unknown(field)),
        }
        Ok(())
    }
}

fn unknown(field: &str) -> EditError {
    EditError::UnknownField {
        field: field.to_string(),
    }
}

fn optional<T: DeserializeOwned>(field: &str, text: &str) -> Result<Option<T>, EditError> {
    if text.is_empty() {
        Ok(None)
    } else {
        value(field, text).map(Some)
    }
}

/// Parses `text` as a TOML value of type `T`, or else as a bare string.
fn value<T: DeserializeOwned>(field: &str, text: &str) -> Result<T, EditError> {
    let as_toml = toml::de::ValueDeserializer::parse(text)
        .map_err(|e| e.message().to_string())
        .and_then(|d| T::deserialize(d).map_err(|e| e.message().to_string()));
    match as_toml {
        Ok(v) => Ok(v),
        Err(toml_err) => {
            let d: StrDeserializer<ValueError> = text.into_deserializer();
            T::deserialize(d).map_err(|str_err| {
                let looks_like_toml =
                    text.starts_with(['{', '[', '"']) || text.parse::<f64>().is_ok();
                let reason = if looks_like_toml {
                    toml_err
                } else {
                    str_err.to_string()
                };
                EditError::BadValue {
                    field: field.to_string(),
                    text: text.to_string(),
                    reason: reason.trim().to_string(),
                }
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    fn leg() -> LegSpec {
        LegSpec::example("t", &Body::builtin("jupiter").unwrap())
    }

    #[test]
    fn every_field_round_trips_through_its_text() {
        let mut l = leg();
        l.set_field("departure", "{ moon = \"Io\" }").unwrap();
        l.set_field("tof", "3.5 d").unwrap();
        l.set_field("revs", "all").unwrap();
        l.set_field("max_revs", "4").unwrap();
        l.set_field("branch", "left").unwrap();
        l.set_field("method", "sn").unwrap();
        l.set_field("prograde", "false").unwrap();
        l.set_field("normal", "[0, 0, 1]").unwrap();
        for f in LegSpec::FIELDS {
            let text = l.field_text(f).unwrap();
            let mut m = l.clone();
            m.set_field(f, &text)
                .unwrap_or_else(|e| panic!("{f} = {text}: {e}"));
            assert_eq!(m, l, "{f} = {text}");
        }
        assert_eq!(l.tof.as_ref().unwrap().seconds, 3.5 * 86400.0);
        assert_eq!(l.departure, Endpoint::Moon("Io".into()));
    }

    #[test]
    fn bad_values_are_refused_and_leave_the_leg_unchanged() {
        let mut l = leg();
        let before = l.clone();
        for (f, t) in [
            ("tof", "3 weeks"),
            ("revs", "-1"),
            ("branch", "middle"),
            ("method", "magic"),
            ("departure", "Europa"),
            ("departure", "{ moon = \"Io\", position = [1, 2, 3] }"),
            ("normal", "[1, 2]"),
            ("name", "  "),
            ("colour", "red"),
        ] {
            let e = l.set_field(f, t).unwrap_err().to_string();
            assert!(
                e.starts_with(&format!("{f}: ")) || e.contains(&format!("'{f}'")),
                "{e}"
            );
            assert_eq!(l, before, "{f} = {t}");
        }
        let e = l.set_field("method", "magic").unwrap_err();
        assert!(
            matches!(&e, EditError::BadValue { field, text, .. } if field == "method" && text == "magic"),
            "{e:?}"
        );
        assert!(e.to_string().contains("known methods"), "{e}");
        assert_eq!(
            l.set_field("name", " ").unwrap_err(),
            EditError::Empty { field: "name" }
        );
        assert_eq!(
            l.field_text("colour").unwrap_err(),
            EditError::UnknownField {
                field: "colour".into()
            }
        );
    }

    #[test]
    fn blank_clears_an_optional_field() {
        let mut l = leg();
        l.set_field("tof", "").unwrap();
        assert_eq!(l.tof, None);
        let _ = Endpoint::deserialize(toml::de::ValueDeserializer::parse("\"previous\"").unwrap())
            .unwrap();
    }
}
