//! Bad scenario input: every kind of error names the file, line and column, the leg and the
//! field; every table refuses unknown and duplicate keys; and random bytes and random
//! mutations of the shipped scenarios never panic the loader or the planner, each failure an
//! error value with a location.

use j2lambert::rng::Rng;
use j2lambert::scenario::{Issue, LoadError, Loaded, Scenario};
use std::time::Instant;

/// Every problem `check` would report for `bytes`: the load error's, else the rejected legs'
/// and the plan's (the top level's, else each leg's).
fn problems(bytes: &[u8]) -> Vec<Issue> {
    match Scenario::parse_bytes(bytes, "test.toml") {
        Err(LoadError::Invalid(issues)) => issues,
        Err(e @ LoadError::NotUtf8 { .. }) => vec![Issue {
            location: match &e {
                LoadError::NotUtf8 { location, .. } => Some(location.clone()),
                _ => None,
            },
            ..Issue::top("-", e.to_string())
        }],
        Err(e @ LoadError::Read { .. }) => panic!("parsing bytes read a file: {e}"),
        Ok(loaded) => planned_problems(&loaded),
    }
}

fn planned_problems(loaded: &Loaded) -> Vec<Issue> {
    let mut out = loaded.issues.clone();
    match loaded.plan() {
        Err(i) => out.push(i),
        Ok(plan) => out.extend(plan.issues().cloned()),
    }
    out
}

/// "test.toml:LINE:COL" of the text after the `|` of `needle` (all of it without one), found
/// in `text`.
fn place(text: &str, needle: &str) -> String {
    let (before, after) = needle.split_once('|').unwrap_or(("", needle));
    let whole = format!("{before}{after}");
    let at = text
        .find(&whole)
        .unwrap_or_else(|| panic!("{needle:?} not in {text:?}"))
        + before.len();
    let line = text[..at].matches('\n').count() + 1;
    let column = text[..at].rsplit('\n').next().unwrap().chars().count() + 1;
    format!("test.toml:{line}:{column}")
}

const HEAD: &str = "name = \"t\"\nbody = \"jupiter\"\n";
const LEG: &str =
    "[[legs]]\nname = \"a\"\ndeparture = { moon = \"Io\" }\narrival = { moon = \"Europa\" }\n";
const IO_EUROPA: &str = "departure = { moon = \"Io\" }\narrival = { moon = \"Europa\" }\n";

/// A scenario with `top` after the name and body, and one leg `a` from Io to Europa with
/// `leg` lines (give its tof there).
fn one_leg(top: &str, leg: &str) -> String {
    format!("{HEAD}{top}\n{LEG}{leg}\n")
}

/// One kind of error: the text, where it must point (see [`place`]), the leg and field it
/// must name, and a fragment of its message.
struct Case {
    text: String,
    at: &'static str,
    /// "leg 1 'a'" or "" for a top-level error.
    leg: &'static str,
    field: &'static str,
    says: &'static str,
}

fn case(
    text: String,
    at: &'static str,
    leg: &'static str,
    field: &'static str,
    says: &'static str,
) -> Case {
    Case {
        text,
        at,
        leg,
        field,
        says,
    }
}

fn top(top_lines: &str, at: &'static str, field: &'static str, says: &'static str) -> Case {
    case(one_leg(top_lines, "tof = \"1.5 d\""), at, "", field, says)
}

fn leg(leg_lines: &str, at: &'static str, field: &'static str, says: &'static str) -> Case {
    case(one_leg("", leg_lines), at, "leg 1 'a'", field, says)
}

/// A leg of its own (name `a`) with all its lines.
fn leg_alone(lines: &str, at: &'static str, field: &'static str, says: &'static str) -> Case {
    case(
        format!("{HEAD}\n[[legs]]\nname = \"a\"\n{lines}\n"),
        at,
        "leg 1 'a'",
        field,
        says,
    )
}

/// Two legs, `a` and `b`, with all their lines but the name.
fn two_legs(
    first: &str,
    second: &str,
    at: &'static str,
    field: &'static str,
    says: &'static str,
) -> Case {
    case(
        format!("{HEAD}\n[[legs]]\nname = \"a\"\n{first}\n\n[[legs]]\nname = \"b\"\n{second}\n"),
        at,
        "leg 2 'b'",
        field,
        says,
    )
}

fn cases() -> Vec<Case> {
    let custom =
        |m: &str| format!("name = \"t\"\nbody = {{ name = \"x\", {m} }}\n\n{LEG}tof = \"1 d\"\n");
    let solver = |line: &str| format!("[solver]\n{line}");
    let moon = |lines: &str| format!("[[moons]]\n{lines}");
    let pos = "departure = { position = [500000.0, 0.0, 0.0] }\narrival = { position = [0.0, 600000.0, 0.0] }\n";
    vec![
        // ---- the top level, as read
        case(
            "name = \"t\"\nbody = jupiter\n".into(),
            "jupiter",
            "",
            "body",
            "string values must be quoted",
        ),
        case(
            format!("{HEAD}body = \"saturn\"\n"),
            "body = \"saturn\"",
            "",
            "body",
            "duplicate key `body`: it is already given at line 2, column 1",
        ),
        top(
            &solver("tolerance_km = 0.01\ntolerance_km = 0.02"),
            "tolerance_km = 0.02",
            "solver.tolerance_km",
            "duplicate key `tolerance_km`: it is already given at line 4, column 1",
        ),
        top("colour = 1", "colour", "colour", "unknown field `colour`"),
        top(
            &solver("colour = 1"),
            "colour",
            "solver.colour",
            "unknown field `colour`",
        ),
        top(
            &moon("name = \"Io\"\ncolour = 1"),
            "colour",
            "moons[0].colour",
            "unknown field `colour`",
        ),
        case(
            custom("mu = 1e8, radius = 7e4, j2 = 0.01, colour = 1"),
            "colour",
            "",
            "body.colour",
            "unknown field `colour`",
        ),
        case(
            format!("body = \"jupiter\"\n\n{LEG}tof = \"1 d\"\n"),
            "",
            "",
            "name",
            "missing field `name`",
        ),
        case(
            format!("name = \"t\"\n\n{LEG}tof = \"1 d\"\n"),
            "",
            "",
            "body",
            "missing field `body`",
        ),
        case(
            custom("radius = 7e4, j2 = 0.01"),
            "{ name",
            "",
            "body.mu",
            "missing field `mu`",
        ),
        case(
            "name = \"t\"\nbody = 3\n".into(),
            "3",
            "",
            "body",
            "a body name",
        ),
        top(
            &solver("max_iterations = -1"),
            "-1",
            "solver.max_iterations",
            "invalid value",
        ),
        top(
            &solver("method = \"magic\""),
            "\"magic\"",
            "solver.method",
            "unknown method 'magic'",
        ),
        top("moons = 3", "3", "moons", "invalid type"),
        case(
            format!("{HEAD}legs = 3\n"),
            "3",
            "",
            "legs",
            "array of tables",
        ),
        top(
            &moon("radius_km = 1e6"),
            "[[moons]]",
            "moons[0].name",
            "missing field `name`",
        ),
        top(
            &moon("name = \"Io\"\nperiod = \"3 weeks\""),
            "\"3 weeks\"",
            "moons[0].period",
            "unknown time unit 'weeks'",
        ),
        // ---- the top level, as planned
        case(
            "name = \"t\"\nbody = \"pluto\"\n".into(),
            "\"pluto\"",
            "",
            "body",
            "unknown body 'pluto'; known bodies: jupiter",
        ),
        case(
            custom("mu = -1.0, radius = 7e4, j2 = 0.01"),
            "-1.0",
            "",
            "body.mu",
            "mu must be finite and positive",
        ),
        case(
            custom("mu = 1e8, radius = 0.0, j2 = 0.01"),
            "0.0, j2",
            "",
            "body.radius",
            "radius must be finite and positive",
        ),
        case(
            custom("mu = 1e8, radius = 7e4, j2 = 0.9"),
            "0.9",
            "",
            "body.j2",
            "j2 must be finite and in [0, 0.05], got 0.9",
        ),
        top(
            &moon("name = \"Dione\"\nperiod = \"2.7 d\""),
            "[[moons]]",
            "moons[0].radius_km",
            "'Dione' is not a built-in moon of jupiter, so it needs radius_km and period",
        ),
        top(
            &moon("name = \"Io\"\nradius_km = 1000.0"),
            "1000.0",
            "moons[0].radius_km",
            "moon 'Io': must be finite and above the body's radius 71492 km, got 1000",
        ),
        top(
            &moon("name = \"Io\"\nperiod = -1"),
            "-1",
            "moons[0].period",
            "must be finite and > 0 s, got -1",
        ),
        top(
            &moon("name = \"Io\"\nperiod = \"30 d\""),
            "\"30 d\"",
            "moons[0].period",
            "the period 2592000 s must be within a factor 2 of a circular orbit's",
        ),
        top(
            &moon("name = \"Io\"\nphase_deg = nan"),
            "nan",
            "moons[0].phase_deg",
            "must be finite, got NaN",
        ),
        top(
            &format!(
                "{}\n{}",
                moon("name = \"Io\"\nphase_deg = 1.0"),
                moon("name = \"io\"")
            ),
            "name = |\"io\"",
            "moons[1].name",
            "moon 'io': given again (first in moons[0]); merge the two tables",
        ),
        top(
            &solver("tolerance_km = 0.0"),
            "0.0",
            "solver.tolerance_km",
            "must be in [1e-6, 1000] km, got 0",
        ),
        top(
            &solver("max_iterations = 0"),
            "0",
            "solver.max_iterations",
            "must be in [1, 1000000], got 0",
        ),
        top(
            &solver("max_iterations = 10000000"),
            "10000000",
            "solver.max_iterations",
            "must be in [1, 1000000], got 10000000",
        ),
        top(
            &solver("propagation_tolerance = 1e-300"),
            "1e-300",
            "solver.propagation_tolerance",
            "must be in [1e-15, 1e-6], got 1e-300",
        ),
        // ---- a leg, as read
        leg("tfo = \"1 d\"", "tfo", "tfo", "unknown field `tfo`"),
        leg(
            "tof = 3.5 d",
            "3.5 d",
            "tof",
            "string values must be quoted",
        ),
        leg(
            "tof = \"1 d\"\ntof = \"2 d\"",
            "tof = \"2 d\"",
            "tof",
            "duplicate key `tof`: it is already given at line 8, column 1",
        ),
        leg_alone(
            "departure = { moon = \"Io\", moon = \"Io\" }\narrival = { moon = \"Europa\" }\ntof = 1",
            "\"Io\", |moon",
            "departure.moon",
            "duplicate key `moon`",
        ),
        leg_alone(
            "departure = { moon = \"Io\", colour = \"red\" }\narrival = { moon = \"Europa\" }\ntof = 1",
            "colour",
            "departure.colour",
            "unknown field `colour`",
        ),
        leg_alone(
            "departure = { a = 5e5, e = 0.1, colour = 1 }\narrival = { moon = \"Europa\" }\ntof = 1",
            "colour",
            "departure.colour",
            "unknown field `colour`",
        ),
        case(
            format!(
                "{HEAD}\n[[legs]]\ndeparture = {{ moon = \"Io\" }}\narrival = {{ moon = \"Europa\" }}\ntof = 1\n"
            ),
            "[[legs]]",
            "leg 1",
            "name",
            "missing field `name`",
        ),
        leg_alone(
            "arrival = { moon = \"Europa\" }\ntof = 1",
            "[[legs]]",
            "departure",
            "missing field `departure`",
        ),
        leg_alone(
            "departure = \"Io\"\narrival = { moon = \"Europa\" }\ntof = 1",
            "\"Io\"",
            "departure",
            "a moon is written { moon = \"Io\" }",
        ),
        leg_alone(
            "departure = {}\narrival = { moon = \"Europa\" }\ntof = 1",
            "{}",
            "departure",
            "got none of them",
        ),
        leg_alone(
            "departure = { moon = \"Io\", a = 1e6 }\narrival = { moon = \"Europa\" }\ntof = 1",
            "{ moon = \"Io\", a",
            "departure",
            "got moon and orbital elements",
        ),
        leg_alone(
            "departure = { moon = \"Io\", velocity = [1.0, 0.0, 0.0] }\narrival = { moon = \"Europa\" }\ntof = 1",
            "{ moon = \"Io\", v",
            "departure",
            "velocity is only allowed together with position",
        ),
        leg(
            "tof = 1\nrevs = -2",
            "-2",
            "revs",
            "revs must be 0 or more, got -2",
        ),
        leg(
            "tof = 1\nrevs = 5000000000",
            "5000000000",
            "revs",
            "revs must be at most 4294967295",
        ),
        leg("tof = 1\nrevs = \"many\"", "\"many\"", "revs", "got 'many'"),
        leg("tof = 1\nbranch = \"up\"", "\"up\"", "branch", "got 'up'"),
        leg(
            "tof = 1\nmethod = \"magic\"",
            "\"magic\"",
            "method",
            "unknown method 'magic'",
        ),
        leg(
            "tof = \"3 weeks\"",
            "\"3 weeks\"",
            "tof",
            "unknown time unit 'weeks'",
        ),
        leg("tof = \"soon\"", "\"soon\"", "tof", "got 'soon'"),
        leg(
            "tof = \"1e308 d\"",
            "\"1e308 d\"",
            "tof",
            "is not a finite time",
        ),
        leg(
            "tof = 1\nprograde = \"yes\"",
            "\"yes\"",
            "prograde",
            "invalid type",
        ),
        leg(
            "tof = 1\nnormal = [1.0, 2.0]",
            "[1.0, 2.0]",
            "normal",
            "invalid length 2",
        ),
        leg(
            "tof = 1\nnormal = [1.0, \"x\", 3.0]",
            "\"x\"",
            "normal[1]",
            "invalid type",
        ),
        leg("tof = 1\nmax_revs = -1", "-1", "max_revs", "invalid value"),
        leg(
            "tof = 1\nmin_radius_km = \"low\"",
            "\"low\"",
            "min_radius_km",
            "invalid type",
        ),
        case(
            format!("{HEAD}legs = [1]\n"),
            "1]",
            "leg 1",
            "-",
            "invalid type",
        ),
        // ---- a leg, as planned
        leg(
            "tof = 1\ndepart_epoch = inf",
            "inf",
            "depart_epoch",
            "got inf s",
        ),
        leg(
            "tof = 1\ndepart_epoch = 2e10",
            "2e10",
            "depart_epoch",
            "must be finite and within ±1e10 s",
        ),
        leg(
            "tof = 2e10",
            "2e10",
            "tof",
            "the arrival epoch must be finite and within ±1e10 s",
        ),
        leg(
            "tof = 1\narrive_epoch = 2",
            "tof = |1",
            "tof",
            "give tof or arrive_epoch, not both",
        ),
        leg("", "[[legs]]", "tof", "missing: give tof"),
        leg(
            "tof = -5",
            "-5",
            "tof",
            "the time of flight must be finite and > 0 s, got -5 s",
        ),
        leg(
            "depart_epoch = 100\narrive_epoch = 50",
            "50",
            "arrive_epoch",
            "the time of flight must be finite and > 0 s, got -50 s",
        ),
        leg(
            "tof = 1e-300",
            "1e-300",
            "tof",
            "the Keplerian Lambert problem of this leg (N = 0, single) has no solution",
        ),
        leg_alone(
            "departure = \"previous\"\narrival = { moon = \"Europa\" }\ntof = 1",
            "\"previous\"",
            "departure",
            "the first leg has no previous leg",
        ),
        leg_alone(
            "departure = { moon = \"Io\" }\narrival = \"previous\"\ntof = \"1 d\"",
            "\"previous\"",
            "arrival",
            "\"previous\" is only allowed as a departure",
        ),
        two_legs(
            &format!("{IO_EUROPA}tof = -5"),
            "departure = \"previous\"\narrival = { moon = \"Io\" }\ntof = \"1 d\"",
            "[[legs]]\nname = \"b\"",
            "depart_epoch",
            "leg 1's arrival epoch, this leg's default departure epoch, is unknown",
        ),
        two_legs(
            &format!("{IO_EUROPA}tfo = 1"),
            "departure = { moon = \"Io\" }\narrival = { moon = \"Europa\" }\ntof = \"1 d\"",
            "[[legs]]\nname = \"b\"",
            "depart_epoch",
            "leg 1 could not be read",
        ),
        two_legs(
            &format!("{IO_EUROPA}tfo = 1"),
            "departure = \"previous\"\narrival = { moon = \"Io\" }\ndepart_epoch = 0\ntof = \"1 d\"",
            "departure = |\"previous\"",
            "departure",
            "the previous leg (leg 1) could not be read",
        ),
        two_legs(
            "departure = { moon = \"Io\" }\narrival = { moon = \"Titan\" }\ntof = \"1 d\"",
            "departure = \"previous\"\narrival = { moon = \"Io\" }\ndepart_epoch = 0\ntof = \"1 d\"",
            "departure = |\"previous\"",
            "departure",
            "the previous leg (leg 1) has a problem",
        ),
        two_legs(
            &format!("{IO_EUROPA}tof = \"1 d\""),
            "departure = \"previous\"\narrival = { moon = \"Io\" }\ndepart_epoch = 3600\ntof = \"1 d\"",
            "3600",
            "depart_epoch",
            "3600 s is before the previous leg's arrival at Europa (86400 s)",
        ),
        case(
            format!(
                "{HEAD}\n[[legs]]\nname = \"a\"\n{pos}tof = \"1 d\"\n\n[[legs]]\nname = \"b\"\n\
                 departure = \"previous\"\narrival = {{ moon = \"Io\" }}\ndepart_epoch = 90000\ntof = \"1 d\"\n"
            ),
            "90000",
            "leg 2 'b'",
            "depart_epoch",
            "must leave at its arrival epoch 86400 s",
        ),
        leg_alone(
            "departure = { moon = \"Titan\" }\narrival = { moon = \"Europa\" }\ntof = \"1 d\"",
            "\"Titan\"",
            "departure.moon",
            "jupiter has no moon 'Titan'; its moons: Io, Europa, Ganymede, Callisto",
        ),
        leg_alone(
            "departure = { position = [nan, 0.0, 0.0] }\narrival = { moon = \"Europa\" }\ntof = \"1 d\"",
            "[nan",
            "departure.position",
            "must be three finite numbers (km)",
        ),
        leg_alone(
            "departure = { position = [5e5, 0.0, 0.0], velocity = [inf, 0.0, 0.0] }\narrival = { moon = \"Europa\" }\ntof = \"1 d\"",
            "[inf",
            "departure.velocity",
            "must be three finite numbers (km/s)",
        ),
        leg_alone(
            "departure = { position = [1000.0, 0.0, 0.0] }\narrival = { moon = \"Europa\" }\ntof = \"1 d\"",
            "[1000.0",
            "departure.position",
            "is inside jupiter",
        ),
        leg_alone(
            "departure = { a = 1000.0, e = 0.0 }\narrival = { moon = \"Europa\" }\ntof = \"1 d\"",
            "{ a = 1000.0",
            "departure",
            "is inside jupiter",
        ),
        leg_alone(
            "departure = { rp = 5e5, ra = 1e5 }\narrival = { moon = \"Europa\" }\ntof = \"1 d\"",
            "5e5",
            "departure.rp",
            "need 0 < rp <= ra (km), got rp = 500000, ra = 100000",
        ),
        leg_alone(
            "departure = { a = 5e5 }\narrival = { moon = \"Europa\" }\ntof = \"1 d\"",
            "5e5",
            "departure.a",
            "give the orbit's size and shape as a and e, or as rp and ra",
        ),
        leg_alone(
            "departure = { a = -5e5, e = 0.1 }\narrival = { moon = \"Europa\" }\ntof = \"1 d\"",
            "-5e5",
            "departure.a",
            "must be finite and > 0 km, got -500000",
        ),
        leg_alone(
            "departure = { a = 5e5, e = 1.5 }\narrival = { moon = \"Europa\" }\ntof = \"1 d\"",
            "1.5",
            "departure.e",
            "must be in [0, 1) (closed orbits), got 1.5",
        ),
        leg_alone(
            "departure = { a = 5e5, e = 0.1, nu = 1.0, m = 1.0 }\narrival = { moon = \"Europa\" }\ntof = \"1 d\"",
            "nu = |1.0",
            "departure.nu",
            "give the true anomaly nu or the mean anomaly m, not both",
        ),
        leg_alone(
            "departure = { a = 5e5, e = 0.1, m = inf }\narrival = { moon = \"Europa\" }\ntof = \"1 d\"",
            "inf",
            "departure.m",
            "",
        ),
        leg_alone(
            "departure = { a = 5e5, e = 0.1, i = nan }\narrival = { moon = \"Europa\" }\ntof = \"1 d\"",
            "{ a = 5e5",
            "departure",
            "",
        ),
        leg(
            "tof = \"1 d\"\nmin_radius_km = -1.0",
            "-1.0",
            "min_radius_km",
            "got -1",
        ),
        leg(
            "tof = \"1 d\"\nrevs = 21",
            "21",
            "revs",
            "must be at most 20, got 21",
        ),
        leg(
            "tof = \"1 d\"\nnormal = [0.0, 0.0, 0.0]",
            "[0.0, 0.0, 0.0]",
            "normal",
            "not all 0",
        ),
        leg_alone(
            "departure = { position = [5e5, 0.0, 0.0] }\narrival = { position = [-6e5, 0.0, 0.0] }\ntof = \"1 d\"",
            "[[legs]]",
            "normal",
            "do not fix the transfer plane",
        ),
        leg(
            "tof = \"1 d\"\nrevs = 3",
            "3",
            "revs",
            "no 3-revolution transfer fits",
        ),
        leg(
            "tof = \"1 d\"\nrevs = \"all\"\nmax_revs = 21",
            "21",
            "max_revs",
            "must be at most 20, got 21",
        ),
        case(
            format!(
                "{HEAD}[solver]\ntolerance_km = 1e-6\n\n[[legs]]\nname = \"a\"\n\
                 departure = {{ position = [1e8, 0.0, 0.0] }}\narrival = {{ position = [0.0, 1.1e8, 0.0] }}\ntof = \"100 d\"\n"
            ),
            "1e-6",
            "leg 1 'a'",
            "solver.tolerance_km",
            "1e-6 km is below what a solution of this leg (N = 0, single) can be verified to",
        ),
    ]
}

#[test]
fn every_kind_of_error_names_the_file_line_column_leg_and_field() {
    let cases = cases();
    let mut failures = Vec::new();
    for c in &cases {
        let found = problems(c.text.as_bytes());
        let texts: Vec<String> = found.iter().map(|i| i.to_string()).collect();
        let leg = if c.leg.is_empty() {
            String::new()
        } else {
            format!("{}: ", c.leg)
        };
        let want = format!("{}: {leg}field {}: ", place(&c.text, c.at), c.field);
        let hit = texts
            .iter()
            .any(|t| t.starts_with(&want) && t.contains(c.says));
        // Every problem, this one or another, has a place in the file.
        let unplaced = found.iter().any(|i| i.location.is_none())
            || texts.iter().any(|t| !t.starts_with("test.toml:"));
        if !hit || unplaced {
            failures.push(format!(
                "want {want}...{:?}\n  got {texts:#?}\n  in {:?}",
                c.says, c.text
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} cases:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
    // Text that is not UTF-8 is placed at its first bad byte.
    let bad = Scenario::parse_bytes(b"name = \"t\"\nbody = \"jupi\xffter\"\n", "test.toml");
    let bad = bad.unwrap_err().to_string();
    assert!(
        bad.starts_with("test.toml:2:13: cannot read scenario: it is not valid UTF-8"),
        "{bad}"
    );
}

#[test]
fn every_table_refuses_unknown_keys() {
    let with = |text: String, want: &str| {
        let texts: Vec<String> = problems(text.as_bytes())
            .iter()
            .map(|i| i.to_string())
            .collect();
        assert!(
            texts
                .iter()
                .any(|t| t.contains(want) && t.contains("unknown field `zz`")),
            "{want}: {texts:?} in {text}"
        );
    };
    let leg = |departure: &str| {
        format!(
            "{HEAD}\n[[legs]]\nname = \"a\"\ndeparture = {departure}\narrival = {{ moon = \"Io\" }}\ntof = 1\n"
        )
    };
    with(format!("{HEAD}zz = 1\n"), "field zz:");
    with(format!("{HEAD}[solver]\nzz = 1\n"), "field solver.zz:");
    with(
        format!("{HEAD}[[moons]]\nname = \"Io\"\nzz = 1\n"),
        "field moons[0].zz:",
    );
    with(
        "name = \"t\"\nbody = { name = \"x\", mu = 1.0, radius = 1.0, j2 = 0.0, zz = 1 }\n".into(),
        "field body.zz:",
    );
    with(
        format!("{}zz = 1\n", leg("{ moon = \"Europa\" }")),
        "leg 1 'a': field zz:",
    );
    for departure in [
        "{ moon = \"Europa\", zz = 1 }",
        "{ position = [5e5, 0.0, 0.0], zz = 1 }",
        "{ a = 5e5, e = 0.1, zz = 1 }",
    ] {
        with(leg(departure), "leg 1 'a': field departure.zz:");
    }
    // A sub-table written under its own header is a table like the others.
    with(
        format!(
            "{HEAD}\n[[legs]]\nname = \"a\"\narrival = {{ moon = \"Io\" }}\ntof = 1\n[legs.departure]\nmoon = \"Europa\"\nzz = 1\n"
        ),
        "test.toml:10:1: leg 1 'a': field departure.zz:",
    );
}

#[test]
fn duplicate_keys_are_named_with_both_places_in_every_table() {
    for (text, want) in [
        (
            format!("{HEAD}name = \"u\"\n"),
            "test.toml:3:1: field name: duplicate key `name`: it is already given at line 1, column 1",
        ),
        (
            format!("{HEAD}[solver]\nmethod = \"sn\"\nmethod = \"hl\"\n"),
            "test.toml:5:1: field solver.method: duplicate key `method`: it is already given at line 4",
        ),
        (
            format!("{HEAD}[solver]\n[solver]\n"),
            "test.toml:4:2: field solver: duplicate key `solver`: it is already given at line 3",
        ),
        (
            format!("{HEAD}[[moons]]\nname = \"Io\"\nname = \"Europa\"\n"),
            "test.toml:5:1: field moons[0].name: duplicate key `name`: it is already given at line 4",
        ),
        (
            format!("{HEAD}\n{LEG}tof = 1\nname = \"b\"\n"),
            "test.toml:9:1: leg 1 'a': field name: duplicate key `name`: it is already given at line 5",
        ),
        (
            format!(
                "{HEAD}\n[[legs]]\nname = \"a\"\ndeparture = {{ a = 5e5, e = 0.1, e = 0.2 }}\narrival = {{ moon = \"Io\" }}\ntof = 1\n"
            ),
            "test.toml:6:33: leg 1 'a': field departure.e: duplicate key `e`: it is already given at line 6, column 24",
        ),
    ] {
        let texts: Vec<String> = problems(text.as_bytes())
            .iter()
            .map(|i| i.to_string())
            .collect();
        assert!(
            texts.iter().any(|t| t.starts_with(want)),
            "{want}\n{texts:?}"
        );
    }
}

// ---- fuzzing

/// Tokens that TOML and the scenario format treat specially.
const TOKENS: &[&str] = &[
    "=",
    "[",
    "]",
    "{",
    "}",
    ",",
    "\"",
    "'",
    "\"\"\"",
    "#",
    "\n",
    ".",
    "[[legs]]",
    "[solver]",
    "[[moons]]",
    "[legs.departure]",
    "nan",
    "inf",
    "-inf",
    "-1",
    "0",
    "1e300",
    "1e-300",
    "-0.0",
    "4294967296",
    "99999999999999999999",
    "\"previous\"",
    "\"all\"",
    "\"3.5 d\"",
    "\"1e308 d\"",
    "true",
    "{ moon = \"Io\" }",
    "{ position = [nan, 1, 2] }",
    "{ a = 1e6, e = 0.99999 }",
    "tof",
    "revs",
    "max_revs",
    "departure",
    "arrival",
    "depart_epoch",
    "arrive_epoch",
    "name",
    "body",
    "moons",
    "legs",
    "solver",
    "normal",
    "branch",
    "method",
    "min_radius_km",
    "tolerance_km",
    "propagation_tolerance",
    "max_iterations",
    "radius_km",
    "period",
    "é",
    "\u{0}",
    "\r\n",
    "\\u0000",
    "1979-05-27T07:32:00Z",
];

fn mutate(rng: &mut Rng, bytes: &mut Vec<u8>) {
    let len = bytes.len() as u64;
    let at = |rng: &mut Rng| rng.below(len + 1) as usize;
    match rng.below(7) {
        0 if len > 0 => {
            let a = at(rng).min(bytes.len() - 1);
            let n = (1 + rng.below(16) as usize).min(bytes.len() - a);
            bytes.drain(a..a + n);
        }
        1 => {
            let a = at(rng);
            let t = TOKENS[rng.below(TOKENS.len() as u64) as usize];
            bytes.splice(a..a, t.bytes());
        }
        2 => {
            let a = at(rng);
            let n = 1 + rng.below(8);
            let junk: Vec<u8> = (0..n).map(|_| rng.below(256) as u8).collect();
            bytes.splice(a..a, junk);
        }
        3 => {
            // Swap two lines, or repeat one.
            let mut lines: Vec<Vec<u8>> =
                bytes.split(|&b| b == b'\n').map(<[u8]>::to_vec).collect();
            let i = rng.below(lines.len() as u64) as usize;
            let j = rng.below(lines.len() as u64) as usize;
            if rng.below(2) == 0 {
                lines.swap(i, j);
            } else {
                let l = lines[i].clone();
                lines.insert(j, l);
            }
            *bytes = lines.join(&b'\n');
        }
        4 if len > 0 => {
            // Replace a run of digits (a number) with a token.
            let a = at(rng).min(bytes.len() - 1);
            if let Some(s) = bytes[a..].iter().position(u8::is_ascii_digit) {
                let s = a + s;
                let e = bytes[s..]
                    .iter()
                    .position(|b| !(b.is_ascii_digit() || *b == b'.' || *b == b'e'))
                    .map_or(bytes.len(), |k| s + k);
                let t = TOKENS[rng.below(TOKENS.len() as u64) as usize];
                bytes.splice(s..e, t.bytes());
            }
        }
        5 => bytes.truncate(at(rng)),
        _ if len > 0 => {
            let a = at(rng).min(bytes.len() - 1);
            bytes[a] = rng.below(128) as u8;
        }
        _ => {}
    }
}

/// The loader and the planner on `bytes`: no panic, and every problem an error value placed
/// in the text (a line and column that exist).
fn check_input(bytes: &[u8]) -> Result<(), String> {
    let found = std::panic::catch_unwind(|| problems(bytes)).map_err(|_| "panicked".to_string())?;
    let lines = bytes.split(|&b| b == b'\n').count();
    for i in &found {
        let Some(l) = &i.location else {
            return Err(format!("no location: {i}"));
        };
        if l.origin != "test.toml" || l.line == 0 || l.line > lines || l.column == 0 {
            return Err(format!("location outside the text ({lines} lines): {i}"));
        }
        if i.field.is_empty() || i.message.is_empty() {
            return Err(format!("no field or message: {i:?}"));
        }
    }
    Ok(())
}

#[test]
fn random_bytes_and_mutated_scenarios_never_panic_and_every_error_is_placed() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut seeds: Vec<Vec<u8>> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| std::fs::read(p).unwrap())
        .collect();
    seeds.sort();
    assert!(seeds.len() >= 4, "{}", dir.display());
    let start = Instant::now();
    let mut rng = Rng::new(0x5eed_f00d);
    let (mut inputs, mut failed, mut loaded) = (0, Vec::new(), 0);
    for k in 0..10_000u64 {
        let bytes = if k % 10 == 0 {
            // Random bytes: mostly printable, sometimes anything.
            let n = rng.below(300) as usize;
            let wide = rng.below(2) == 0;
            (0..n)
                .map(|_| {
                    if wide {
                        rng.below(256) as u8
                    } else {
                        32 + rng.below(95) as u8
                    }
                })
                .collect()
        } else {
            let mut b = seeds[rng.below(seeds.len() as u64) as usize].clone();
            for _ in 0..1 + rng.below(4) {
                mutate(&mut rng, &mut b);
            }
            b
        };
        inputs += 1;
        if Scenario::parse_bytes(&bytes, "test.toml").is_ok() {
            loaded += 1;
        }
        if let Err(why) = check_input(&bytes) {
            failed.push(format!(
                "{why}\n  input: {:?}",
                String::from_utf8_lossy(&bytes)
            ));
        }
    }
    let took = start.elapsed();
    assert!(
        failed.is_empty(),
        "{} of {inputs} inputs:\n{}",
        failed.len(),
        failed[..failed.len().min(5)].join("\n")
    );
    // The mutations must leave some inputs loadable (else the planner is not exercised).
    assert!(
        loaded > inputs / 10,
        "only {loaded} of {inputs} inputs loaded"
    );
    assert!(took.as_secs_f64() < 30.0, "{inputs} inputs took {took:?}");
    eprintln!("{inputs} inputs ({loaded} loaded) in {took:?}");
}
