//! One batch line, strictly: its JSON object (unknown and repeated keys refused by name),
//! its fields with their types and ranges, and the legs it asks for. Every error names the
//! field and quotes the value (cut short when long), without the line number, which the
//! caller adds.

use crate::Vector3;
use crate::body::Body;
use crate::cli::parse;
use crate::kepler::{Branch, Direction};
use crate::solve::{Leg, branches_for};
use serde::de::{Deserialize, Deserializer, MapAccess, Visitor};
use serde_json::{Map, Value};

/// Largest |r0|, |rf| and |normal| accepted, km: far beyond any orbit around a planet, and
/// low enough that the solvers' squares and products stay finite.
pub const MAX_POSITION_KM: f64 = 1e12;
/// Largest time of flight accepted, s (about 30,000 years), for the same reason.
pub const MAX_TOF_S: f64 = 1e12;
/// The keys a batch line may have.
pub const FIELDS: [&str; 13] = [
    "id",
    "body",
    "mu",
    "radius",
    "j2",
    "r0",
    "rf",
    "tof",
    "revs",
    "branch",
    "prograde",
    "normal",
    "min_radius_km",
];
/// Longest text of a value or key quoted back in an error message.
const SHOWN_CHARS: usize = 120;

/// One parsed input line: the legs to solve (one per branch).
#[derive(Debug)]
pub struct Case {
    pub id: Value,
    pub legs: Vec<Leg>,
}

/// A value or key as quoted in an error message, cut short when long.
fn shown(text: &str) -> String {
    match text.char_indices().nth(SHOWN_CHARS) {
        None => text.to_string(),
        Some((cut, _)) => format!("{}... ({} bytes)", &text[..cut], text.len()),
    }
}

fn shown_value(v: &Value) -> String {
    shown(&v.to_string())
}

fn field<'a>(obj: &'a Map<String, Value>, name: &str) -> Result<&'a Value, String> {
    obj.get(name)
        .filter(|v| !v.is_null())
        .ok_or_else(|| format!("field {name}: missing"))
}

fn vec3(name: &str, v: &Value) -> Result<Vector3<f64>, String> {
    let bad = || {
        format!(
            "field {name}: must be an array of 3 finite numbers, got {}",
            shown_value(v)
        )
    };
    let a = v.as_array().filter(|a| a.len() == 3).ok_or_else(bad)?;
    let mut out = [0.0; 3];
    for (o, x) in out.iter_mut().zip(a) {
        *o = x.as_f64().filter(|x| x.is_finite()).ok_or_else(bad)?;
    }
    let r = Vector3::new(out[0], out[1], out[2]);
    // The norm of finite components may itself overflow to infinity: still out of range.
    if r.norm() > MAX_POSITION_KM {
        return Err(format!(
            "field {name}: out of range: |{name}| must be at most {MAX_POSITION_KM:e} km, got \
             {}",
            shown_value(v)
        ));
    }
    Ok(r)
}

fn number(name: &str, v: &Value) -> Result<f64, String> {
    v.as_f64().filter(|x| x.is_finite()).ok_or_else(|| {
        format!(
            "field {name}: must be a finite number, got {}",
            shown_value(v)
        )
    })
}

/// The key-value pairs of a JSON object in their order, repeated keys included (serde_json's
/// `Map` keeps only the last, which would hide a repeated key).
struct Entries(Vec<(String, Value)>);

impl<'de> Deserialize<'de> for Entries {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct EntriesVisitor;
        impl<'de> Visitor<'de> for EntriesVisitor {
            type Value = Entries;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a JSON object")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Entries, A::Error> {
                let mut entries = Vec::new();
                while let Some(entry) = map.next_entry::<String, Value>()? {
                    entries.push(entry);
                }
                Ok(Entries(entries))
            }
        }
        d.deserialize_map(EntriesVisitor)
    }
}

/// Levenshtein distance, for "did you mean" on an unknown key.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diag = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let next = (diag + usize::from(ca != cb))
                .min(row[j] + 1)
                .min(row[j + 1] + 1);
            diag = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}

fn unknown_key(key: &str) -> String {
    let quoted = shown(&Value::from(key).to_string());
    // Only short keys are compared: a long one is no typo of a field name.
    let close = FIELDS
        .iter()
        .filter(|_| key.len() <= 32)
        .map(|f| (edit_distance(key, f), f))
        .filter(|(d, _)| *d <= 2)
        .min();
    let hint = close.map_or(String::new(), |(_, f)| format!(" (did you mean {f}?)"));
    format!(
        "unknown field {quoted}{hint}; a batch line has the fields {}",
        FIELDS.join(", ")
    )
}

/// The line's object, with unknown and repeated keys refused by name; the error comes with
/// the line's id when it has one (its first), so that even such a line can be told by id.
fn strict_object(text: &str) -> Result<Map<String, Value>, (Value, String)> {
    let entries = match serde_json::from_str::<Entries>(text) {
        Ok(Entries(e)) => e,
        Err(e) if e.classify() == serde_json::error::Category::Data => {
            // Valid JSON, but not an object: say what it is.
            let what = match serde_json::from_str::<Value>(text) {
                Ok(v) => format!("expected a JSON object, got {}", shown_value(&v)),
                Err(e) => format!("expected a JSON object: {e}"),
            };
            return Err((Value::Null, what));
        }
        Err(e) => {
            // serde_json's message ends with " at line 1 column C"; within one line, the
            // column is what matters.
            let msg = e.to_string();
            let what = msg
                .rsplit_once(" at line ")
                .map_or(msg.as_str(), |(head, _)| head);
            let what = format!("not valid JSON at column {}: {what}", e.column());
            return Err((Value::Null, what));
        }
    };
    let id = entries
        .iter()
        .find(|(k, _)| k == "id")
        .map_or(Value::Null, |(_, v)| v.clone());
    let mut obj = Map::new();
    for (key, value) in entries {
        if !FIELDS.contains(&key.as_str()) {
            return Err((id, unknown_key(&key)));
        }
        if obj.contains_key(&key) {
            let what = format!("field {key}: given twice (a key may appear once in a line)");
            return Err((id, what));
        }
        obj.insert(key, value);
    }
    Ok(obj)
}

/// Parses one line into its legs; the error is worded without the line number and comes with
/// the line's id when it was read (null otherwise).
pub fn parse_line(line: &[u8]) -> Result<Case, (Value, String)> {
    let text = std::str::from_utf8(line).map_err(|e| {
        (
            Value::Null,
            format!(
                "not valid UTF-8 at byte column {} (a batch line is UTF-8 JSON)",
                e.valid_up_to() + 1
            ),
        )
    })?;
    parse_case(text)
}

/// The line's body: `"body"` a built-in name, or `"mu"`, `"radius"` and `"j2"` together for a
/// custom body (named by `"body"` when given, which must then not be a built-in name).
fn line_body(obj: &Map<String, Value>) -> Result<Body, String> {
    let name = match obj.get("body").filter(|v| !v.is_null()) {
        Some(v) => Some(
            v.as_str()
                .ok_or_else(|| format!("field body: must be a string, got {}", shown_value(v)))?,
        ),
        None => None,
    };
    let given: Vec<&str> = ["mu", "radius", "j2"]
        .into_iter()
        .filter(|k| obj.get(*k).is_some_and(|v| !v.is_null()))
        .collect();
    if given.is_empty() {
        let Some(n) = name else {
            return Err(
                "field body: missing (a built-in name, or give mu, radius and j2 for \
                        a custom body)"
                    .into(),
            );
        };
        return Body::builtin(n).map_err(|e| format!("field body: {}", shown(&e.to_string())));
    }
    if let Some(missing) = ["mu", "radius", "j2"]
        .into_iter()
        .find(|k| !given.contains(k))
    {
        return Err(format!(
            "field {missing}: missing (a custom body needs mu, radius and j2; the line has {})",
            given.join(", ")
        ));
    }
    if let Some(n) = name
        && Body::builtin(n).is_ok()
    {
        return Err(format!(
            "field body: '{}' is a built-in body; a line with mu, radius and j2 defines its own \
             body, so give it another name or leave body out",
            shown(n)
        ));
    }
    let mu = number("mu", field(obj, "mu")?)?;
    let radius = number("radius", field(obj, "radius")?)?;
    let j2 = number("j2", field(obj, "j2")?)?;
    let name = name.unwrap_or(crate::cli::body_args::CUSTOM_NAME);
    Body::custom(name, mu, radius, j2).map_err(|e| match e {
        crate::body::BodyError::Invalid {
            field, what, value, ..
        } => format!("field {field}: must be {what}, got {value}"),
        e => e.to_string(),
    })
}

fn parse_case(text: &str) -> Result<Case, (Value, String)> {
    if text.trim().is_empty() {
        return Err((Value::Null, "empty line (no case)".into()));
    }
    let obj = strict_object(text)?;
    let obj = &obj;
    let id = obj.get("id").cloned().unwrap_or(Value::Null);
    let fail = |e: String| (id.clone(), e);
    let body = line_body(obj).map_err(fail)?;
    let r0 = field(obj, "r0").and_then(|v| vec3("r0", v)).map_err(fail)?;
    let rf = field(obj, "rf").and_then(|v| vec3("rf", v)).map_err(fail)?;
    let tof_s = field(obj, "tof")
        .and_then(|v| number("tof", v))
        .map_err(fail)?;
    if tof_s > MAX_TOF_S {
        return Err(fail(format!(
            "field tof: out of range: must be at most {MAX_TOF_S:e} s, got {tof_s}"
        )));
    }
    let revs_v = field(obj, "revs").map_err(fail)?;
    let revs = revs_v
        .as_u64()
        .and_then(|n| u32::try_from(n).ok())
        .ok_or_else(|| {
            format!(
                "field revs: must be a non-negative integer, got {}",
                shown_value(revs_v)
            )
        })
        .map_err(fail)?;
    let branches: Vec<Branch> = match obj.get("branch").filter(|v| !v.is_null()) {
        None => branches_for(revs).to_vec(),
        Some(b) => match b.as_str().map(parse::branches) {
            Some(Ok(parse::BranchChoice::Both)) => branches_for(revs).to_vec(),
            Some(Ok(parse::BranchChoice::One(b))) => vec![b],
            Some(Err(e)) => return Err(fail(format!("field branch: {}", shown(&e)))),
            None => {
                return Err(fail(format!(
                    "field branch: must be a string, got {}",
                    shown_value(b)
                )));
            }
        },
    };
    let direction = match obj.get("prograde").filter(|v| !v.is_null()) {
        None => Direction::Prograde,
        Some(Value::Bool(true)) => Direction::Prograde,
        Some(Value::Bool(false)) => Direction::Retrograde,
        Some(p) => {
            return Err(fail(format!(
                "field prograde: must be true or false, got {}",
                shown_value(p)
            )));
        }
    };
    let normal = match obj.get("normal").filter(|v| !v.is_null()) {
        None => None,
        Some(n) => Some(vec3("normal", n).map_err(fail)?),
    };
    let min_radius_km = match obj.get("min_radius_km").filter(|v| !v.is_null()) {
        None => None,
        Some(m) => Some(number("min_radius_km", m).map_err(fail)?),
    };
    let legs: Vec<Leg> = branches
        .into_iter()
        .map(|branch| Leg {
            body: body.clone(),
            r0,
            rf,
            tof_s,
            revs,
            branch,
            direction,
            normal,
            min_radius_km,
        })
        .collect();
    for leg in &legs {
        leg.validate().map_err(|e| fail(e.to_string()))?;
    }
    Ok(Case { id, legs })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_keys_get_a_suggestion_only_when_close() {
        assert!(unknown_key("prograd").contains("did you mean prograde?"));
        assert!(!unknown_key("velocity").contains("did you mean"));
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert!(shown(&"x".repeat(1000)).ends_with("... (1000 bytes)"));
    }
}
