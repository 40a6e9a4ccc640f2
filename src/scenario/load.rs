//! Reading scenario files: TOML with spans, so that every error names the file, line, column
//! and field. Each `[[legs]]` table is read on its own, so a bad leg is reported (and kept
//! verbatim for saving) while the others load.

use super::format::{BodySpec, LegSpec, MoonSpec, SolverSpec};
use super::{RejectedLeg, Scenario};
use serde::Deserialize;
use std::fmt;
use std::ops::Range;
use std::path::Path;
use toml::Spanned;
use toml::de::{DeTable, DeValue, ValueDeserializer};

/// A place in a scenario file (1-based line and column).
#[derive(Clone, Debug, PartialEq)]
pub struct Location {
    /// The file path (or another name for the text, such as "<built-in jovian-tour>").
    pub origin: String,
    pub line: usize,
    pub column: usize,
}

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
    /// The field at fault, e.g. `tof`, `departure.moon`, `body` (`-` for the whole table).
    pub field: String,
    pub message: String,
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
}

impl fmt::Display for Issue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(l) = &self.location {
            write!(f, "{}:{}:{}: ", l.origin, l.line, l.column)?;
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
}

/// The top level of a file, without its legs.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Header {
    name: String,
    body: BodySpec,
    #[serde(default)]
    solver: SolverSpec,
    #[serde(default)]
    moons: Vec<MoonSpec>,
}

/// 1-based line and column of byte `offset` in `text`.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[start..].chars().count() + 1)
}

struct Source<'a> {
    text: &'a str,
    origin: &'a str,
}

impl Source<'_> {
    fn location(&self, span: Option<Range<usize>>) -> Option<Location> {
        span.map(|s| {
            let (line, column) = line_column(self.text, s.start);
            Location {
                origin: self.origin.to_string(),
                line,
                column,
            }
        })
    }

    /// An issue from a toml error; the field is the key of `table` whose key or value span
    /// holds the error's span (the table itself when none does).
    fn issue(&self, err: &toml::de::Error, leg: Option<LegRef>, table: Option<&DeTable>) -> Issue {
        let span = err.span();
        let msg = err.message();
        let named = backticked_field(msg);
        // A missing field's span is the table's (or empty): only the message names it.
        let key = if msg.contains("missing field") {
            None
        } else {
            span.as_ref().and_then(|s| {
                table?.iter().find_map(|(k, v)| {
                    let inside = |r: Range<usize>| r.start <= s.start && s.end <= r.end;
                    (inside(k.span()) || inside(v.span())).then(|| k.get_ref().to_string())
                })
            })
        };
        let field = match (key, named) {
            (Some(k), Some(n)) if k != n && msg.contains("unknown field") => format!("{k}.{n}"),
            (Some(k), _) => k,
            (None, Some(n)) => n,
            (None, None) => "-".to_string(),
        };
        Issue {
            leg,
            field,
            message: err.message().trim().to_string(),
            location: self.location(span),
        }
    }
}

/// Where a table whose header ends at `from` ends: at the next line starting with `[`.
fn table_end(text: &str, from: usize) -> usize {
    let mut pos = from.min(text.len());
    while let Some(nl) = text[pos..].find('\n') {
        pos += nl + 1;
        if text[pos..].trim_start_matches([' ', '\t']).starts_with('[') {
            return pos;
        }
    }
    text.len()
}

/// The field a serde message names in backticks ("missing field `tof`").
fn backticked_field(message: &str) -> Option<String> {
    let rest = message.split_once("field `")?.1;
    Some(rest.split_once('`')?.0.to_string())
}

impl Scenario {
    /// Reads a scenario file (see [`Scenario::parse`]).
    pub fn load(path: &Path) -> Result<Loaded, LoadError> {
        let text = std::fs::read_to_string(path).map_err(|error| LoadError::Read {
            path: path.display().to_string(),
            error,
        })?;
        Scenario::parse(&text, &path.display().to_string())
    }

    /// Parses scenario text; `origin` names it in error locations. The top level must be
    /// valid; each leg that is not is reported in [`Loaded::issues`] and kept verbatim in
    /// [`Scenario::rejected`], and the other legs load.
    pub fn parse(text: &str, origin: &str) -> Result<Loaded, LoadError> {
        let src = Source { text, origin };
        let (doc, syntax) = DeTable::parse_recoverable(text);
        let doc_span = doc.span();
        let mut root = doc.into_inner();
        let legs_value = root.remove("legs");
        // An array-of-tables item's span is its `[[legs]]` header; the leg runs to the next
        // line that starts a table.
        let leg_spans: Vec<Range<usize>> = match legs_value.as_ref().map(|v| v.get_ref()) {
            Some(DeValue::Array(a)) => a
                .iter()
                .map(|v| v.span().start..table_end(text, v.span().end))
                .collect(),
            _ => Vec::new(),
        };
        // Syntax errors inside a leg reject that leg; anywhere else they reject the file.
        let mut leg_syntax: Vec<Vec<Issue>> = vec![Vec::new(); leg_spans.len()];
        let mut fatal = Vec::new();
        for err in &syntax {
            let at = err.span().map(|s| s.start);
            let leg = at.and_then(|p| leg_spans.iter().position(|s| s.start <= p && p < s.end));
            let issue = Issue {
                field: "syntax".into(),
                ..src.issue(err, None, None)
            };
            match leg {
                Some(k) => leg_syntax[k].push(issue),
                None => fatal.push(issue),
            }
        }
        if !fatal.is_empty() {
            return Err(LoadError::Invalid(fatal));
        }

        let header_table = root.clone();
        let header = Header::deserialize(toml::de::Deserializer::from(Spanned::new(
            doc_span.clone(),
            root,
        )))
        .map_err(|e| LoadError::Invalid(vec![src.issue(&e, None, Some(&header_table))]))?;

        let mut scenario = Scenario {
            name: header.name,
            body: header.body,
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
                        leg: None,
                        field: "legs".into(),
                        message: "must be an array of tables ([[legs]])".into(),
                        location: src.location(Some(leg_spans_or(&doc_span))),
                    }]));
                }
            },
        };
        for (index, (item, syntax)) in items.into_iter().zip(leg_syntax).enumerate() {
            let table = match item.get_ref() {
                DeValue::Table(t) => Some(t.clone()),
                _ => None,
            };
            let name = table
                .as_ref()
                .and_then(|t| t.get("name"))
                .and_then(|v| match v.get_ref() {
                    DeValue::String(s) => Some(s.to_string()),
                    _ => None,
                })
                .unwrap_or_default();
            let leg_ref = LegRef {
                index,
                name: name.clone(),
            };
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
                    let issue = src.issue(&e, Some(leg_ref), table.as_ref());
                    issues.push(issue.clone());
                    scenario.rejected.push(RejectedLeg { index, raw, issue });
                }
            }
        }
        Ok(Loaded { scenario, issues })
    }
}

fn leg_spans_or(doc: &Range<usize>) -> Range<usize> {
    doc.start..doc.start + 1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_and_column_are_one_based() {
        let t = "a = 1\nbb = 2\n";
        assert_eq!(line_column(t, 0), (1, 1));
        assert_eq!(line_column(t, 6), (2, 1));
        assert_eq!(line_column(t, 9), (2, 4));
    }

    #[test]
    fn backticks_name_the_field() {
        assert_eq!(
            backticked_field("missing field `tof`").as_deref(),
            Some("tof")
        );
        assert_eq!(backticked_field("invalid type"), None);
    }
}
