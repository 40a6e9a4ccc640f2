//! The axes of a scan: departure epochs and times of flight as `FROM..TO/STEP` ranges, the
//! revolution counts and the branches.
//!
//! Syntax: `FROM..TO/STEP` (both ends included when the step lands on TO, else the last value
//! is the last step before it) or a single value. Departure ends are UTC dates
//! (`2031-07-01T00:00:00Z`) or offsets past the scenario epoch (`3 d`); tof ends and every
//! step are durations (`6h`, `3.5 d`, `90 min`, seconds). Each error names the flag and the
//! value as given.

use crate::kepler::Branch;
use crate::scenario::{Duration, EpochSpec};

/// Most cells of a grid without `--force`: a million cells of one variant take about an hour
/// on two cores at a few ms each.
pub const MAX_CELLS: usize = 1_000_000;

/// A bad axis, naming the flag and the value as given.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{flag} '{value}': {why}")]
pub struct GridError {
    pub flag: String,
    pub value: String,
    pub why: String,
}

fn err(flag: &str, value: &str, why: impl Into<String>) -> GridError {
    GridError {
        flag: flag.to_string(),
        value: value.to_string(),
        why: why.into(),
    }
}

/// The texts of `FROM..TO/STEP`: FROM, and TO and STEP when given.
type RangeText<'a> = (&'a str, Option<(&'a str, &'a str)>);

/// Splits `FROM..TO/STEP` into its texts (`TO` and `STEP` absent for a single value).
fn split_range<'a>(flag: &str, text: &'a str) -> Result<RangeText<'a>, GridError> {
    let t = text.trim();
    let Some((from, rest)) = t.split_once("..") else {
        if t.contains('/') {
            return Err(err(flag, text, "a step needs a range: FROM..TO/STEP"));
        }
        return Ok((t, None));
    };
    let Some((to, step)) = rest.rsplit_once('/') else {
        return Err(err(
            flag,
            text,
            "a range needs a step: FROM..TO/STEP, e.g. 3d..8d/2h",
        ));
    };
    Ok((from.trim(), Some((to.trim(), step.trim()))))
}

/// The values `from, from + step, ...` up to `to` (within a millionth of a step, so that
/// rounding does not drop the end the user wrote).
fn values(flag: &str, text: &str, from: f64, to: f64, step: f64) -> Result<Vec<f64>, GridError> {
    if !(step.is_finite() && step > 0.0) {
        return Err(err(
            flag,
            text,
            format!("the step must be > 0 s, got {step} s"),
        ));
    }
    if to < from {
        return Err(err(
            flag,
            text,
            "the range ends before it starts (TO is earlier than FROM)",
        ));
    }
    let n = ((to - from) / step + 1e-6).floor();
    if n >= MAX_CELLS as f64 {
        return Err(err(
            flag,
            text,
            format!(
                "{} values: more than the {MAX_CELLS} a grid may have",
                n + 1.0
            ),
        ));
    }
    Ok((0..=n as usize).map(|k| from + k as f64 * step).collect())
}

fn duration(flag: &str, text: &str, part: &str) -> Result<f64, GridError> {
    let d = Duration::parse(part).map_err(|e| err(flag, text, e.to_string()))?;
    if !d.seconds.is_finite() {
        return Err(err(flag, text, format!("'{part}' is not a finite time")));
    }
    Ok(d.seconds)
}

/// Departure epochs, TDB s past J2000: each end a date or an offset past `epoch_tdb_s`.
pub fn parse_departures(flag: &str, text: &str, epoch_tdb_s: f64) -> Result<Vec<f64>, GridError> {
    let (from, rest) = split_range(flag, text)?;
    let epoch = |part: &str| -> Result<f64, GridError> {
        let e = EpochSpec::parse(part).map_err(|why| err(flag, text, why))?;
        let t = epoch_tdb_s + e.offset_s(epoch_tdb_s);
        if !t.is_finite() {
            return Err(err(flag, text, format!("'{part}' is not a finite epoch")));
        }
        Ok(t)
    };
    let a = epoch(from)?;
    match rest {
        None => Ok(vec![a]),
        Some((to, step)) => {
            let b = epoch(to)?;
            values(flag, text, a, b, duration(flag, text, step)?)
        }
    }
}

/// Times of flight, s (each > 0).
pub fn parse_tofs(flag: &str, text: &str) -> Result<Vec<f64>, GridError> {
    let (from, rest) = split_range(flag, text)?;
    let a = duration(flag, text, from)?;
    if a <= 0.0 {
        return Err(err(
            flag,
            text,
            format!("a time of flight must be > 0 s, got {a} s"),
        ));
    }
    match rest {
        None => Ok(vec![a]),
        Some((to, step)) => {
            let b = duration(flag, text, to)?;
            values(flag, text, a, b, duration(flag, text, step)?)
        }
    }
}

/// Revolution counts: `0..=3`, `0..3`, `2` or `0,2,5`.
pub fn parse_revs(flag: &str, text: &str) -> Result<Vec<u32>, GridError> {
    crate::bench::parse_revs(text).map_err(|why| err(flag, text, why))
}

/// Branches of the N >= 1 variants: `left`, `right`, `left,right` or `both`.
pub fn parse_branches(flag: &str, text: &str) -> Result<Vec<Branch>, GridError> {
    if text.trim().eq_ignore_ascii_case("both") {
        return Ok(vec![Branch::Left, Branch::Right]);
    }
    let mut out = Vec::new();
    for part in text.split(',') {
        let b = match part.trim().to_ascii_lowercase().as_str() {
            "left" => Branch::Left,
            "right" => Branch::Right,
            other => {
                return Err(err(
                    flag,
                    text,
                    format!("'{other}' is not a branch: give left, right, left,right or both"),
                ));
            }
        };
        if out.contains(&b) {
            return Err(err(flag, text, format!("{b} is listed twice")));
        }
        out.push(b);
    }
    Ok(out)
}

/// The (N, branch) variants of a scan: `Single` for N = 0, each of `branches` above.
pub fn variants(revs: &[u32], branches: &[Branch]) -> Vec<(u32, Branch)> {
    let mut out = Vec::new();
    for &n in revs {
        if n == 0 {
            out.push((0, Branch::Single));
        } else {
            out.extend(branches.iter().map(|&b| (n, b)));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_include_the_end_they_name() {
        let t = parse_tofs("--tof", "3d..8d/2h").unwrap();
        assert_eq!(t.len(), 61);
        assert_eq!(t[0], 3.0 * 86400.0);
        assert!((t[60] - 8.0 * 86400.0).abs() < 1e-6);
        assert_eq!(parse_tofs("--tof", "1 d..2 d/10 h").unwrap().len(), 3);
        assert_eq!(parse_tofs("--tof", "5000").unwrap(), vec![5000.0]);
    }

    #[test]
    fn departures_take_dates_and_offsets() {
        let d = parse_departures(
            "--depart",
            "2031-07-01T00:00:00Z..2031-07-10T00:00:00Z/6h",
            0.0,
        )
        .unwrap();
        assert_eq!(d.len(), 37);
        assert!((d[36] - d[0] - 9.0 * 86400.0).abs() < 1e-6);
        let o = parse_departures("--depart", "0d..1d/12h", 100.0).unwrap();
        assert_eq!(o, vec![100.0, 100.0 + 43200.0, 100.0 + 86400.0]);
    }

    #[test]
    fn bad_axes_name_the_flag_and_value() {
        for (text, why) in [
            ("3d..8d/0h", "step must be > 0"),
            ("3d..8d/-2h", "step must be > 0"),
            ("8d..3d/2h", "ends before it starts"),
            ("3d..8d", "needs a step"),
            ("3d/2h", "needs a range"),
            ("0d..1d/1h", "must be > 0 s"),
            ("3x..8d/2h", "unknown time unit"),
            ("0.001s..1e9s/0.001s", "more than the"),
        ] {
            let e = parse_tofs("--tof", text).unwrap_err();
            let s = e.to_string();
            assert!(s.starts_with(&format!("--tof '{text}'")), "{s}");
            assert!(s.contains(why), "{text}: {s}");
        }
        let e = parse_departures("--depart", "2031-13-01..2031-14-01/1d", 0.0).unwrap_err();
        assert!(e.to_string().contains("--depart"), "{e}");
        assert!(parse_revs("--revs", "0..=30").is_err());
        assert!(parse_revs("--revs", "3..1").is_err());
        assert!(parse_branches("--branches", "left,up").is_err());
        assert!(parse_branches("--branches", "left,left").is_err());
        assert_eq!(
            variants(&[0, 2], &parse_branches("--branches", "both").unwrap()),
            vec![(0, Branch::Single), (2, Branch::Left), (2, Branch::Right)]
        );
    }
}
