//! Calendar dates of scenarios: the scenario `epoch` and leg epochs given as dates.
//!
//! A date is ISO 8601 in UTC: `2031-07-04T12:00:00Z`, `2031-07-04T12:00:00.250Z`,
//! `2031-07-04T14:00:00+02:00` (an offset from UTC), `2031-07-04T12:00` or `2031-07-04` (UTC,
//! midnight). The text is checked here, field by field, so that every bad date gets a message
//! that says what is wrong; the calendar and the time scales are hifitime's.
//!
//! Time scale: every time inside the tool is TDB (barycentric dynamical time), seconds past
//! J2000 TDB (2000-01-01T12:00:00 TDB), because the moons' mean elements are given in TT/TDB;
//! hifitime converts UTC to TDB with its leap-second table (TAI - UTC, 37 s since 2017; no leap
//! second is known after that, so a future date is converted as if none were added) plus
//! TT - TAI = 32.184 s plus the periodic TDB - TT term (under 2 ms). Offsets ("3.5 d", seconds)
//! are TDB seconds past the scenario epoch. Dates are printed back in UTC.

use super::duration::Duration;
use hifitime::{Epoch, TimeScale};
use serde::de::{self, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;

/// A calendar date as the file wrote it, and its instant.
#[derive(Clone, Debug, PartialEq)]
pub struct Date {
    /// The text as given (written back verbatim).
    pub text: String,
    /// The instant, TDB seconds past J2000 TDB.
    pub tdb_s: f64,
}

/// Why a date does not parse; each holds the text as given.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum DateError {
    /// Not of the form YYYY-MM-DD[THH:MM[:SS[.fff]]][Z|±HH:MM].
    #[error(
        "'{text}' is not an ISO 8601 UTC date: expected YYYY-MM-DD, optionally followed by \
         THH:MM[:SS[.fff]] and Z or an offset ±HH:MM, e.g. \"2031-07-04T12:00:00Z\" ({why})"
    )]
    Syntax { text: String, why: &'static str },
    /// Well formed, but no such day or time (month 13, 31 April, 25:00).
    #[error("'{text}' is not a calendar date and time: {why}")]
    Calendar { text: String, why: String },
}

/// J2000 TDB as a hifitime epoch.
fn j2000_tdb() -> Epoch {
    Epoch::from_tdb_seconds(0.0)
}

/// The TDB seconds past J2000 of a hifitime epoch (any time scale).
pub fn tdb_seconds(e: Epoch) -> f64 {
    // A difference of hifitime's own TDB counts, so that its choice of origin does not matter.
    e.to_tdb_seconds() - j2000_tdb().to_tdb_seconds()
}

/// The instant `tdb_s` (TDB seconds past J2000) as a UTC date, to the millisecond:
/// `2031-07-04T12:00:00.000Z`.
pub fn utc_text(tdb_s: f64) -> String {
    if !tdb_s.is_finite() || tdb_s.abs() > 1e11 {
        return format!("<{tdb_s} s past J2000 TDB>");
    }
    let e = Epoch::from_tdb_seconds(j2000_tdb().to_tdb_seconds() + tdb_s);
    // Round to the millisecond first, so that 59.9996 s is not printed as 59.999.
    let ms = (e.to_time_scale(TimeScale::UTC).to_utc_seconds() * 1e3).round() / 1e3;
    let rounded = Epoch::from_utc_seconds(ms);
    let (y, mo, d, h, mi, s, ns) = rounded.to_gregorian_utc();
    format!(
        "{y:04}-{mo:02}-{d:02}T{h:02}:{mi:02}:{s:02}.{:03}Z",
        (ns as f64 / 1e6).round() as u32 % 1000
    )
}

/// The instant `tdb_s + offset_s` (TDB seconds past J2000, plus an offset added in
/// hifitime's integer nanoseconds so that a large epoch does not round a small step) as a
/// calendar date in `scale` with `decimals` (1 to 9) digits of seconds, no zone letter:
/// `2031-07-04T12:01:09.184000000` (the form of CCSDS message epochs).
pub fn calendar_text(tdb_s: f64, offset_s: f64, scale: TimeScale, decimals: usize) -> String {
    if !(tdb_s + offset_s).is_finite() || (tdb_s + offset_s).abs() > 1e11 {
        return format!("<{} s past J2000 TDB>", tdb_s + offset_s);
    }
    let decimals = decimals.clamp(1, 9);
    let unit = 10i128.pow(9 - decimals as u32);
    let round_to = |ns: i128| (ns + unit / 2).div_euclid(unit) * unit;
    let (days, ns_of_day) = if scale == TimeScale::TDB {
        // TDB has no leap seconds: plain arithmetic from 2000-01-01T12:00:00 TDB, exact to
        // the nanosecond (hifitime's round trip through TAI can be a nanosecond off).
        let ns = round_to((tdb_s * 1e9).round() as i128 + (offset_s * 1e9).round() as i128)
            + 43_200 * 1_000_000_000;
        let day_ns = 86_400 * 1_000_000_000i128;
        (ns.div_euclid(day_ns) as i64, ns.rem_euclid(day_ns))
    } else {
        let e = j2000_tdb()
            + hifitime::Duration::from_seconds(tdb_s)
            + hifitime::Duration::from_seconds(offset_s);
        // Round to the printed digits in the target scale, so that 59.9999996 s is not cut.
        let ns = e.to_duration_in_time_scale(scale).total_nanoseconds();
        let rounded = e + hifitime::Duration::from_total_nanoseconds(round_to(ns) - ns);
        let (y, mo, d, h, mi, s, n) = rounded.to_gregorian(scale);
        return format!(
            "{y:04}-{mo:02}-{d:02}T{h:02}:{mi:02}:{s:02}.{:0decimals$}",
            n as i128 / unit
        );
    };
    let (y, mo, d) = civil_from_days(days + 10_957);
    let secs = ns_of_day / 1_000_000_000;
    format!(
        "{y:04}-{mo:02}-{d:02}T{:02}:{:02}:{:02}.{:0decimals$}",
        secs / 3600,
        secs / 60 % 60,
        secs % 60,
        (ns_of_day % 1_000_000_000) / unit
    )
}

/// The proleptic Gregorian (year, month, day) of `days` past 1970-01-01 (H. Hinnant's
/// `civil_from_days`, chrono-compatible algorithms).
fn civil_from_days(days: i64) -> (i64, u32, u32) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (yoe + era * 400 + i64::from(m <= 2), m, d)
}

/// Reads `n` ASCII digits at the start of `s` (None if there are not `n` of them).
fn digits(s: &str, n: usize) -> Option<(u32, &str)> {
    let head = s.get(..n)?;
    if !head.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    Some((head.parse().ok()?, &s[n..]))
}

/// Expects `c` at the start of `s`.
fn expect(s: &str, c: char) -> Option<&str> {
    s.strip_prefix(c)
}

impl Date {
    /// Whether `text` looks like a date rather than a duration (a four-digit year and a dash):
    /// the loader then reports date errors for it, not duration ones.
    pub fn looks_like_date(text: &str) -> bool {
        let t = text.trim().as_bytes();
        t.len() >= 5 && t[..4].iter().all(u8::is_ascii_digit) && t[4] == b'-'
    }

    /// Parses an ISO 8601 UTC date (see the module documentation).
    pub fn parse(text: &str) -> Result<Date, DateError> {
        let t = text.trim();
        let syntax = |why| DateError::Syntax {
            text: text.to_string(),
            why,
        };
        let (year, rest) = digits(t, 4).ok_or(syntax("the year must be four digits"))?;
        let rest = expect(rest, '-').ok_or(syntax("a dash must follow the year"))?;
        let (month, rest) = digits(rest, 2).ok_or(syntax("the month must be two digits"))?;
        let rest = expect(rest, '-').ok_or(syntax("a dash must follow the month"))?;
        let (day, mut rest) = digits(rest, 2).ok_or(syntax("the day must be two digits"))?;
        let (mut hour, mut minute, mut second, mut nanos) = (0, 0, 0, 0u32);
        if let Some(r) = rest.strip_prefix(['T', 't', ' ']) {
            let (h, r) = digits(r, 2).ok_or(syntax("the hour must be two digits"))?;
            let r = expect(r, ':').ok_or(syntax("a colon must follow the hour"))?;
            let (m, mut r) = digits(r, 2).ok_or(syntax("the minutes must be two digits"))?;
            (hour, minute) = (h, m);
            if let Some(r2) = r.strip_prefix(':') {
                let (s, mut r3) = digits(r2, 2).ok_or(syntax("the seconds must be two digits"))?;
                second = s;
                if let Some(frac) = r3.strip_prefix('.') {
                    let n = frac.bytes().take_while(u8::is_ascii_digit).count();
                    if n == 0 || n > 9 {
                        return Err(syntax("a fraction of a second needs 1 to 9 digits"));
                    }
                    let f: u32 = frac[..n].parse().map_err(|_| syntax("bad fraction"))?;
                    nanos = f * 10u32.pow(9 - n as u32);
                    r3 = &frac[n..];
                }
                r = r3;
            }
            rest = r;
        }
        // The zone: Z, an offset, or nothing (UTC).
        let offset_min: i64 = match rest {
            "" | "Z" | "z" => 0,
            r if r.starts_with(['+', '-']) => {
                let sign = if r.starts_with('-') { -1 } else { 1 };
                let (oh, r) =
                    digits(&r[1..], 2).ok_or(syntax("an offset is ±HH:MM, two-digit hours"))?;
                let r = expect(r, ':').ok_or(syntax("an offset is ±HH:MM"))?;
                let (om, r) = digits(r, 2).ok_or(syntax("an offset is ±HH:MM"))?;
                if !r.is_empty() {
                    return Err(syntax("text after the offset"));
                }
                if oh > 23 || om > 59 {
                    return Err(DateError::Calendar {
                        text: text.to_string(),
                        why: format!("the offset {oh:02}:{om:02} is not a time of day"),
                    });
                }
                sign * (oh as i64 * 60 + om as i64)
            }
            _ => return Err(syntax("unexpected text after the date or time")),
        };
        let epoch = Epoch::maybe_from_gregorian(
            year as i32,
            month as u8,
            day as u8,
            hour as u8,
            minute as u8,
            second as u8,
            nanos,
            TimeScale::UTC,
        )
        .map_err(|_| DateError::Calendar {
            text: text.to_string(),
            why: format!(
                "no such day or time (year {year}, month {month}, day {day}, \
                 {hour:02}:{minute:02}:{second:02})"
            ),
        })?;
        // hifitime accepts hour 24; ISO 8601's 24:00 is only the end of a day, so refuse it.
        if hour > 23 {
            return Err(DateError::Calendar {
                text: text.to_string(),
                why: format!("hour {hour} is not a time of day (00 to 23)"),
            });
        }
        // 12:00+02:00 is 10:00 UTC.
        let utc_s = epoch.to_utc_seconds() - offset_min as f64 * 60.0;
        Ok(Date {
            text: t.to_string(),
            tdb_s: tdb_seconds(Epoch::from_utc_seconds(utc_s)),
        })
    }

    /// The instant `tdb_s` as a date (printed in UTC).
    pub fn from_tdb_s(tdb_s: f64) -> Date {
        Date {
            text: utc_text(tdb_s),
            tdb_s,
        }
    }
}

impl fmt::Display for Date {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)
    }
}

/// The instant of a TT date, TDB seconds past J2000 (the mean elements' epochs are TT).
pub fn tt_date_tdb_s(year: i32, month: u8, day: u8, hour: u8) -> f64 {
    Epoch::maybe_from_gregorian(year, month, day, hour, 0, 0, 0, TimeScale::TT)
        .map(tdb_seconds)
        .unwrap_or(f64::NAN)
}

/// A leg epoch as a file gives it: an offset from the scenario epoch (seconds or "3.5 d")
/// or a calendar date.
#[derive(Clone, Debug, PartialEq)]
pub enum EpochSpec {
    Offset(Duration),
    Date(Date),
}

impl EpochSpec {
    /// TDB seconds past the scenario epoch `epoch_tdb_s`.
    pub fn offset_s(&self, epoch_tdb_s: f64) -> f64 {
        match self {
            EpochSpec::Offset(d) => d.seconds,
            EpochSpec::Date(d) => d.tdb_s - epoch_tdb_s,
        }
    }

    /// Parses a date (text that starts like one) or a duration.
    pub fn parse(text: &str) -> Result<EpochSpec, String> {
        if Date::looks_like_date(text) {
            Date::parse(text)
                .map(EpochSpec::Date)
                .map_err(|e| e.to_string())
        } else {
            Duration::parse(text)
                .map(EpochSpec::Offset)
                .map_err(|e| format!("{e}, or a date such as \"2031-07-04T12:00:00Z\""))
        }
    }
}

impl From<Duration> for EpochSpec {
    fn from(d: Duration) -> Self {
        EpochSpec::Offset(d)
    }
}

impl fmt::Display for EpochSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EpochSpec::Offset(d) => d.fmt(f),
            EpochSpec::Date(d) => d.fmt(f),
        }
    }
}

impl Serialize for EpochSpec {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            EpochSpec::Offset(d) => d.serialize(s),
            EpochSpec::Date(d) => s.serialize_str(&d.text),
        }
    }
}

impl<'de> Deserialize<'de> for EpochSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = EpochSpec;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(
                    "a number of seconds, a string such as \"3.5 d\", or a date string such as \
                     \"2031-07-04T12:00:00Z\"",
                )
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<EpochSpec, E> {
                Ok(EpochSpec::Offset(Duration::seconds(v)))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<EpochSpec, E> {
                Ok(EpochSpec::Offset(Duration::seconds(v as f64)))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<EpochSpec, E> {
                Ok(EpochSpec::Offset(Duration::seconds(v as f64)))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<EpochSpec, E> {
                EpochSpec::parse(v).map_err(E::custom)
            }
        }
        d.deserialize_any(V)
    }
}

impl Serialize for Date {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.text)
    }
}

impl<'de> Deserialize<'de> for Date {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Date;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("an ISO 8601 UTC date string such as \"2031-07-04T12:00:00Z\"")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Date, E> {
                Date::parse(v).map_err(E::custom)
            }
        }
        d.deserialize_any(V)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tdb_calendar_text_is_exact() {
        assert_eq!(
            calendar_text(0.0, 241_920.0, TimeScale::TDB, 9),
            "2000-01-04T07:12:00.000000000"
        );
        assert_eq!(
            calendar_text(-43_200.0, 0.25, TimeScale::TDB, 3),
            "2000-01-01T00:00:00.250"
        );
        assert_eq!(
            calendar_text(-86_400.0 * 366.0, 0.0, TimeScale::TDB, 1),
            "1998-12-31T12:00:00.0"
        );
        // Against hifitime's own calendar, to the microsecond.
        let d = Date::parse("2031-07-04T12:00:00Z").unwrap();
        let utc = calendar_text(d.tdb_s, 0.0, TimeScale::UTC, 6);
        assert_eq!(utc, "2031-07-04T12:00:00.000000");
        let tdb = calendar_text(d.tdb_s, 0.0, TimeScale::TDB, 3);
        let hifi = Epoch::from_tdb_seconds(j2000_tdb().to_tdb_seconds() + d.tdb_s)
            .to_gregorian(TimeScale::TDB);
        assert_eq!(
            &tdb[..19],
            &format!(
                "{:04}-{:02}-{:02}T{:02}:{:02}:{:02}",
                hifi.0, hifi.1, hifi.2, hifi.3, hifi.4, hifi.5
            )
        );
    }

    #[test]
    fn a_utc_date_is_tdb_seconds_past_j2000() {
        // J2000 TDB is 2000-01-01T11:58:55.816 UTC (TDB - UTC = 32 leap seconds + 32.184 s,
        // minus TDB - TT of about -0.00001 s on that day).
        let j2000 = Date::parse("2000-01-01T11:58:55.816Z").unwrap();
        assert!(j2000.tdb_s.abs() < 2e-3, "{}", j2000.tdb_s);
        // 2031-07-04T12:00:00Z is 11507 days after 2000-01-01T12:00 UTC; in TDB it reads
        // 12:00:00 + TDB - UTC = 37 s (the leap seconds to 2017; none known after) + 32.184 s
        // (+-1.7 ms), and J2000 TDB is 12:00:00 TDB.
        let d = Date::parse("2031-07-04T12:00:00Z").unwrap();
        let expected = 11_507.0 * 86_400.0 + 37.0 + 32.184;
        assert!(
            (d.tdb_s - expected).abs() < 2e-3,
            "{} vs {expected}",
            d.tdb_s
        );
        // The same instant written with an offset, without seconds, and a bare date.
        assert_eq!(
            Date::parse("2031-07-04T14:00:00+02:00").unwrap().tdb_s,
            d.tdb_s
        );
        assert_eq!(Date::parse("2031-07-04T12:00").unwrap().tdb_s, d.tdb_s);
        let midnight = Date::parse("2031-07-04").unwrap();
        // 12 h of UTC, plus what TDB - TT's 1.7 ms yearly term moves in half a day (~1e-5 s).
        assert!((d.tdb_s - midnight.tdb_s - 43_200.0).abs() < 1e-4);
        let frac = Date::parse("2031-07-04T12:00:00.25Z").unwrap();
        assert!((frac.tdb_s - d.tdb_s - 0.25).abs() < 1e-6);
    }

    #[test]
    fn dates_print_back_in_utc() {
        let d = Date::parse("2031-07-04T12:00:00Z").unwrap();
        assert_eq!(utc_text(d.tdb_s), "2031-07-04T12:00:00.000Z");
        assert_eq!(
            utc_text(d.tdb_s + 2.5 * 86_400.0),
            "2031-07-07T00:00:00.000Z"
        );
        assert_eq!(utc_text(f64::NAN), "<NaN s past J2000 TDB>");
    }

    #[test]
    fn bad_dates_say_what_is_wrong() {
        for (text, part) in [
            ("2031-13-04T12:00:00Z", "no such day"),
            ("2031-02-30", "no such day"),
            ("2031-07-04T25:00:00Z", "no such day"),
            ("2031-07-04T24:00:00Z", "hour 24"),
            ("2031-07-04T12:61:00Z", "no such day"),
            ("31-07-04", "four digits"),
            ("2031/07/04", "dash"),
            ("2031-7-4", "two digits"),
            ("2031-07-04T12", "colon"),
            ("2031-07-04T12:00:00 UTC", "unexpected text"),
            ("2031-07-04T12:00:00.Z", "1 to 9 digits"),
            ("2031-07-04T12:00:00+5", "offset"),
            ("2031-07-04T12:00:00+25:00", "offset 25:00"),
            ("", "four digits"),
            ("2031-07-04T12:00:00Zjunk", "unexpected text"),
        ] {
            let e = Date::parse(text).unwrap_err().to_string();
            assert!(e.contains(part), "{text}: {e}");
            assert!(e.contains(&format!("'{text}'")), "{e}");
        }
        assert!(Date::looks_like_date("2031-07-04"));
        assert!(!Date::looks_like_date("3.5 d"));
        assert!(!Date::looks_like_date("1e5"));
    }

    #[test]
    fn tt_dates_differ_from_tdb_by_under_2_ms() {
        // 2000-01-01T12:00 TT is J2000 TT, within 2 ms of J2000 TDB.
        assert!(tt_date_tdb_s(2000, 1, 1, 12).abs() < 2e-3);
        // 1997-01-16T00:00 TT: JD 2450464.5, 1080.5 days before J2000.
        let s = tt_date_tdb_s(1997, 1, 16, 0);
        assert!((s + 1080.5 * 86_400.0).abs() < 2e-3, "{s}");
    }
}
