//! Reading scenario files: TOML with spans, so that every error names the file, line, column
//! and field. Each `[[legs]]` table is read on its own, so a bad leg is reported (and kept
//! verbatim for saving) while the others load. The spans of every key and value are kept
//! ([`SourceMap`]) so that the problems found later, by [`Loaded::plan`], point into the file
//! too.

use super::format::{BodySpec, LegSpec, MoonSpec, SolverSpec};
pub use super::source::Location;
use super::source::{SourceMap, join, leg_path, line_column, split_leg};
use super::{RejectedLeg, Scenario};
use serde::Deserialize;
use std::fmt;
use std::path::Path;
use toml::Spanned;
use toml::de::{DeTable, DeValue, ValueDeserializer};

/// Which leg an issue belongs to.
#[derive(Clone, Debug, PartialEq)]
pub struct LegRef {
    /// 0-based position among the file's legs.
    pub index: usize,
    /// Its name (empty when the leg has none).
    pub name: String,
}

/// One problem with a scenario, named by leg and field so that a person can fix it.
#[derive(Clone, Debug, PartialEq)]
pub struct Issue {
    pub leg: Option<LegRef>,
    /// The field at fault, e.g. `tof`, `departure.moon`, `body`, `solver.tolerance_km`,
    /// `moons[1].period` (`-` for the whole table).
    pub field: String,
    pub message: String,
    /// Where in the file (None for a scenario that was not read from text, or was edited).
    pub location: Option<Location>,
}

impl Issue {
    /// An issue of leg `index` (named `name`), without a file location.
    pub fn leg(index: usize, name: &str, field: &str, message: impl Into<String>) -> Issue {
        Issue {
            leg: Some(LegRef {
                index,
                name: name.to_string(),
            }),
            field: field.to_string(),
            message: message.into(),
            location: None,
        }
    }

    /// An issue of the file's top level (body, solver, moons), without a file location.
    pub fn top(field: &str, message: impl Into<String>) -> Issue {
        Issue {
            leg: None,
            field: field.to_string(),
            message: message.into(),
            location: None,
        }
    }
}

impl fmt::Display for Issue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(l) = &self.location {
            write!(f, "{l}: ")?;
        }
        if let Some(leg) = &self.leg {
            if leg.name.is_empty() {
                write!(f, "leg {}: ", leg.index + 1)?;
            } else {
                write!(f, "leg {} '{}': ", leg.index + 1, leg.name)?;
            }
        }
        write!(f, "field {}: {}", self.field, self.message)
    }
}

/// Why a scenario could not be loaded at all (a bad leg is not such a reason).
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    #[error("cannot read scenario {path}: {error}")]
    Read { path: String, error: std::io::Error },
    /// The bytes are not UTF-8 text; `location` is the first byte that is not.
    #[error("{location}: cannot read scenario: it is not valid UTF-8 text (byte 0x{byte:02x})")]
    NotUtf8 { location: Location, byte: u8 },
    /// The file's top level (name, body, solver, moons) is unusable.
    #[error("{}", join_issues(.0))]
    Invalid(Vec<Issue>),
}

fn join_issues(issues: &[Issue]) -> String {
    issues
        .iter()
        .map(|i| i.to_string())
        .collect::<Vec<_>>()
        .join("\n")
}

/// A scenario and the problems found while reading it (legs that did not parse).
#[derive(Clone, Debug, PartialEq)]
pub struct Loaded {
    pub scenario: Scenario,
    pub issues: Vec<Issue>,
    /// Where each key of the text was written.
    pub source: SourceMap,
}

impl Loaded {
    /// `issue` with the file position of its field (of its leg, for a leg's issue), or of the
    /// nearest enclosing table the file gives when the field is not written (a missing tof
    /// points at its leg's `[[legs]]`); an issue that has a location keeps it. The positions
    /// are those of the text as loaded: locate the issues of [`Loaded::scenario`] before it is
    /// edited.
    pub fn locate(&self, mut issue: Issue) -> Issue {
        if issue.location.is_none() {
            // A leg's issue with a scenario-wide setting (a tolerance the leg cannot reach)
            // points at the setting, when the file gives it.
            let path = match &issue.leg {
                Some(_) if issue.field.starts_with("solver.") && self.source.has(&issue.field) => {
                    issue.field.clone()
                }
                Some(l) => leg_path(l.index, &issue.field),
                None if issue.field == "-" => String::new(),
                None => issue.field.clone(),
            };
            issue.location = Some(self.source.locate(&path));
        }
        issue
    }
}

/// The top level of a file, without its legs.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Header {
    name: String,
    body: BodySpec,
    #[serde(default)]
    epoch: Option<super::time::Date>,
    #[serde(default)]
    solver: SolverSpec,
    #[serde(default)]
    moons: Vec<MoonSpec>,
}

/// An issue from a TOML or serde error met while reading leg `leg` (None: the top level).
/// The field is the innermost key whose key or value holds the error's span, relative to the
/// leg; for a missing field, the table's path and the field the message names.
fn toml_issue(map: &SourceMap, err: &toml::de::Error, leg: Option<LegRef>) -> Issue {
    let span = err.span();
    let message = err.message().trim().to_string();
    let path = span.as_ref().map_or("", |s| map.path_at(s));
    let relative = match &leg {
        Some(l) => match split_leg(path) {
            Some((k, f)) if k == l.index => f,
            _ => "",
        },
        None => path,
    };
    let named = backticked_field(&message);
    let field = match named {
        Some(n) if message.contains("missing field") => join(relative, &n),
        _ if !relative.is_empty() => relative.to_string(),
        Some(n) => n,
        None => "-".to_string(),
    };
    // Without a span (none is known to come without one), the table being read.
    let location = match &span {
        Some(s) => map.location(s.start),
        None => map.locate(
            &leg.as_ref()
                .map_or(String::new(), |l| leg_path(l.index, "-")),
        ),
    };
    Issue {
        leg,
        field,
        message,
        location: Some(location),
    }
}

/// A syntax error as an issue, and the leg it is in (None: outside the legs). The field is
/// the key that holds it, else `syntax`; a duplicate key is named, with where it was first
/// given.
fn syntax_issue(map: &SourceMap, err: &toml::de::Error) -> (Option<usize>, Issue) {
    let span = err.span();
    let at = span.as_ref().map_or("", |s| map.path_at(s));
    let mut message = err.message().trim().to_string();
    let mut path = at.to_string();
    if message == "duplicate key"
        && let Some(s) = &span
    {
        let key = map.text_of(s).trim().trim_matches(['"', '\'']);
        // The duplicate itself is not kept: `at` is the table that holds it, or (a table
        // header given twice) the first table itself.
        let mut table = Some(at);
        let mut first = join(at, key);
        while let Some(t) = table {
            first = join(t, key);
            if map.has(&first) {
                break;
            }
            table = super::source::parent(t);
        }
        if !map.has(&first) {
            first = join(at, key);
        }
        // A repeated `[table]` header: the parser keeps the second one's span only.
        let earlier = if map.line_at(s.start).trim_start().starts_with('[') {
            map.same_line_before(s.start)
        } else {
            map.key_location(&first)
        };
        let here = map.location(s.start);
        message = match earlier.filter(|l| *l != here) {
            Some(l) => format!(
                "duplicate key `{key}`: it is already given at line {}, column {}",
                l.line, l.column
            ),
            None => format!("duplicate key `{key}`"),
        };
        path = first;
    }
    let (leg, field) = match split_leg(&path) {
        Some((k, f)) => (Some(k), f.to_string()),
        None => (None, path),
    };
    let issue = Issue {
        leg: None,
        field: if field.is_empty() {
            "syntax".to_string()
        } else {
            field
        },
        message,
        location: Some(map.location(span.map_or(0, |s| s.start))),
    };
    (leg, issue)
}

/// The field a serde message names in backticks ("missing field `tof`").
fn backticked_field(message: &str) -> Option<String> {
    let rest = message.split_once("field `")?.1;
    Some(rest.split_once('`')?.0.to_string())
}

impl Scenario {
    /// Reads a scenario file (see [`Scenario::parse`]).
    pub fn load(path: &Path) -> Result<Loaded, LoadError> {
        let bytes = std::fs::read(path).map_err(|error| LoadError::Read {
            path: path.display().to_string(),
            error,
        })?;
        Scenario::parse_bytes(&bytes, &path.display().to_string())
    }

    /// Parses scenario bytes, which must be UTF-8 text (see [`Scenario::parse`]).
    pub fn parse_bytes(bytes: &[u8], origin: &str) -> Result<Loaded, LoadError> {
        match std::str::from_utf8(bytes) {
            Ok(text) => Scenario::parse(text, origin),
            Err(e) => {
                // The bytes before the first bad one are valid UTF-8, by definition.
                let prefix = std::str::from_utf8(&bytes[..e.valid_up_to()]).unwrap_or_default();
                let (line, column) = line_column(prefix, prefix.len());
                Err(LoadError::NotUtf8 {
                    location: Location {
                        origin: origin.to_string(),
                        line,
                        column,
                    },
                    byte: bytes.get(e.valid_up_to()).copied().unwrap_or_default(),
                })
            }
        }
    }

    /// Parses scenario text; `origin` names it in error locations. The top level must be
    /// valid; each leg that is not is reported in [`Loaded::issues`] and kept verbatim in
    /// [`Scenario::rejected`], and the other legs load.
    pub fn parse(text: &str, origin: &str) -> Result<Loaded, LoadError> {
        let (doc, syntax) = DeTable::parse_recoverable(text);
        let source = SourceMap::new(text, origin, doc.get_ref());
        // The whole text is the top-level table's span (the parser gives it none), so that a
        // missing top-level field is at no key's place.
        let doc_span = 0..text.len();
        let mut root = doc.into_inner();
        let legs_value = root.remove("legs");
        let leg_count = match legs_value.as_ref().map(|v| v.get_ref()) {
            Some(DeValue::Array(a)) => a.len(),
            _ => 0,
        };
        // Syntax errors inside a leg reject that leg; anywhere else they reject the file.
        let mut leg_syntax: Vec<Vec<Issue>> = vec![Vec::new(); leg_count];
        let mut fatal = Vec::new();
        for err in &syntax {
            match syntax_issue(&source, err) {
                (Some(k), issue) if k < leg_count => leg_syntax[k].push(issue),
                (_, issue) => fatal.push(issue),
            }
        }
        if !fatal.is_empty() {
            return Err(LoadError::Invalid(fatal));
        }

        let header =
            Header::deserialize(toml::de::Deserializer::from(Spanned::new(doc_span, root)))
                .map_err(|e| LoadError::Invalid(vec![toml_issue(&source, &e, None)]))?;

        let mut scenario = Scenario {
            name: header.name,
            body: header.body,
            epoch: header.epoch,
            solver: header.solver,
            moons: header.moons,
            legs: Vec::new(),
            rejected: Vec::new(),
        };
        let mut issues = Vec::new();
        let items = match legs_value {
            None => Vec::new(),
            Some(v) => match v.into_inner() {
                DeValue::Array(a) => a.into_iter().collect::<Vec<_>>(),
                _ => {
                    return Err(LoadError::Invalid(vec![Issue {
                        location: Some(source.locate("legs")),
                        ..Issue::top("legs", "must be an array of tables ([[legs]])")
                    }]));
                }
            },
        };
        for (index, (item, syntax)) in items.into_iter().zip(leg_syntax).enumerate() {
            let name = match item.get_ref() {
                DeValue::Table(t) => t.get("name").and_then(|v| match v.get_ref() {
                    DeValue::String(s) => Some(s.to_string()),
                    _ => None,
                }),
                _ => None,
            }
            .unwrap_or_default();
            let leg_ref = LegRef { index, name };
            let raw =
                toml::Table::deserialize(ValueDeserializer::from(item.clone())).unwrap_or_default();
            if let Some(first) = syntax.into_iter().next() {
                let issue = Issue {
                    leg: Some(leg_ref),
                    ..first
                };
                issues.push(issue.clone());
                scenario.rejected.push(RejectedLeg { index, raw, issue });
                continue;
            }
            match LegSpec::deserialize(ValueDeserializer::from(item)) {
                Ok(leg) => scenario.legs.push(leg),
                Err(e) => {
                    let issue = toml_issue(&source, &e, Some(leg_ref));
                    issues.push(issue.clone());
                    scenario.rejected.push(RejectedLeg { index, raw, issue });
                }
            }
        }
        Ok(Loaded {
            scenario,
            issues,
            source,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn backticks_name_the_field() {
        assert_eq!(
            backticked_field("missing field `tof`").as_deref(),
            Some("tof")
        );
        assert_eq!(backticked_field("invalid type"), None);
    }

    #[test]
    fn bytes_that_are_not_utf8_are_located() {
        let e = Scenario::parse_bytes(b"name = \"t\"\nbody = \"\xffx\"\n", "t.toml").unwrap_err();
        assert!(
            e.to_string()
                .starts_with("t.toml:2:9: cannot read scenario: it is not valid UTF-8"),
            "{e}"
        );
        assert!(matches!(e, LoadError::NotUtf8 { byte: 0xff, .. }));
    }
}
