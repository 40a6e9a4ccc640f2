//! `check`, `run` and `paths` as a user and a script see them.

use std::process::{Command, Output};

fn j2l(home: &std::path::Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_j2lambert"))
        .args(args)
        .env("J2LAMBERT_HOME", home)
        .output()
        .expect("binary runs")
}

fn text(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).to_string() + &String::from_utf8_lossy(&o.stderr)
}

const BAD: &str = r#"name = "bad"
body = "jupiter"

[[legs]]
name = "good"
departure = { moon = "Io" }
arrival = { moon = "Europa" }
tof = "1.5 d"

[[legs]]
name = "typo"
departure = { moon = "Io" }
arrival = { moon = "Europa" }
tfo = "1.5 d"

[[legs]]
name = "no moon"
departure = { moon = "Titan" }
arrival = { moon = "Europa" }
depart_epoch = 0
tof = "1 d"
"#;

#[test]
fn check_accepts_every_shipped_scenario_by_name() {
    let home = tempfile::tempdir().unwrap();
    for name in [
        "jovian-tour",
        "earth-rendezvous",
        "saturn-titan.toml",
        "stress-180-360",
    ] {
        let out = j2l(home.path(), &["check", name]);
        assert_eq!(out.status.code(), Some(0), "{name}: {}", text(&out));
        assert!(text(&out).contains("no problems"), "{}", text(&out));
    }
}

#[test]
fn check_reports_every_problem_with_its_place_and_fails() {
    let home = tempfile::tempdir().unwrap();
    let path = home.path().join("bad.toml");
    std::fs::write(&path, BAD).unwrap();
    let out = j2l(home.path(), &["check", path.to_str().unwrap()]);
    // Leg problems: the report is printed, and the exit status is 1 (not 2: the file was read).
    assert_eq!(out.status.code(), Some(1));
    let t = text(&out);
    assert!(
        t.contains("bad.toml:14:1: leg 2 'typo': field tfo: unknown field `tfo`"),
        "{t}"
    );
    assert!(
        t.contains("leg 3 'no moon': field departure.moon: jupiter has no moon 'Titan'"),
        "{t}"
    );
    assert!(t.contains("leg 1 'good'"), "{t}");
    assert!(t.contains("2 problem(s)"), "{t}");
    assert!(String::from_utf8_lossy(&out.stderr).contains("error: 2 problem(s) in"));
}

#[test]
fn a_scenario_that_cannot_be_read_or_used_exits_2() {
    let home = tempfile::tempdir().unwrap();
    let write = |name: &str, bytes: &[u8]| {
        let p = home.path().join(name);
        std::fs::write(&p, bytes).unwrap();
        p.to_str().unwrap().to_string()
    };
    // Not UTF-8: the read fails, and the reason is printed.
    let binary = write("binary.toml", &[0xff, 0xfe, 0x00, 0x80]);
    // A syntax error outside the legs, and a top level that is unusable (an unknown body).
    let syntax = write("syntax.toml", b"name = \"s\"\nbody = jupiter\n");
    let pluto = write(
        "pluto.toml",
        BAD.replace("body = \"jupiter\"", "body = \"pluto\"")
            .as_bytes(),
    );
    for (path, want) in [
        (&binary, "valid UTF-8"),
        (&syntax, "syntax.toml:2:"),
        (&pluto, "unknown body 'pluto'"),
        (&"nowhere".to_string(), "no scenario 'nowhere'"),
    ] {
        for cmd in ["check", "run"] {
            let out = j2l(home.path(), &[cmd, path]);
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{cmd} {path}: {err}");
            assert!(
                err.starts_with("error: ") && err.contains(want),
                "{cmd} {path}: {err}"
            );
            assert!(out.stdout.is_empty(), "{cmd} {path}");
        }
    }
    let out = j2l(home.path(), &["check", &binary]);
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("cannot read scenario"),
        "{}",
        text(&out)
    );
}

#[test]
fn run_solves_the_good_legs_writes_json_and_csv_and_fails_for_the_bad_ones() {
    let home = tempfile::tempdir().unwrap();
    let path = home.path().join("bad.toml");
    std::fs::write(&path, BAD).unwrap();
    let json = home.path().join("out.json");
    let csv = home.path().join("out.csv");
    let out = j2l(
        home.path(),
        &[
            "run",
            path.to_str().unwrap(),
            "--method",
            "sn",
            "--json",
            json.to_str().unwrap(),
            "--csv",
            csv.to_str().unwrap(),
        ],
    );
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    assert!(
        String::from_utf8_lossy(&out.stderr)
            .contains("error: 2 leg problem(s); the other legs were solved"),
        "{}",
        text(&out)
    );
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(j["legs"].as_array().unwrap().len(), 1);
    assert_eq!(j["legs"][0]["name"], "good");
    assert_eq!(j["legs"][0]["variants"][0]["converged"], true);
    assert_eq!(j["issues"].as_array().unwrap().len(), 2);
    assert_eq!(j["issues"][0]["line"], 14);
    // Legs numbered from 1, as the table and the CSV number them: "good" is leg 1, the two
    // bad ones 2 and 3.
    assert_eq!(j["legs"][0]["leg"], 1);
    assert_eq!(j["issues"][0]["leg"], 2, "{}", j["issues"]);
    assert_eq!(j["issues"][1]["leg"], 3, "{}", j["issues"]);
    let c = std::fs::read_to_string(&csv).unwrap();
    assert!(c.starts_with("leg,name,method,revs,branch,best,status,converged,depart_utc"));
    assert_eq!(c.lines().count(), 2);
}

#[test]
fn run_all_methods_reports_totals_and_speed_ups() {
    let home = tempfile::tempdir().unwrap();
    let json = home.path().join("out.json");
    let out = j2l(
        home.path(),
        &[
            "run",
            "earth-rendezvous",
            "--method",
            "all",
            "--json",
            json.to_str().unwrap(),
        ],
    );
    assert!(out.status.success(), "{}", text(&out));
    let t = text(&out);
    assert!(t.contains("vs sn") && t.contains("vs hl"), "{t}");
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let totals = j["totals"].as_array().unwrap();
    let methods: Vec<&str> = totals
        .iter()
        .map(|t| t["method"].as_str().unwrap())
        .collect();
    assert_eq!(methods, ["fast", "dnn", "sn", "hl"]);
    for t in totals {
        assert_eq!(t["converged_legs"], 3, "{t}");
        assert!(t["dv_total_km_s"].as_f64().unwrap() > 0.0);
    }
    // Leg 2's right-branch and N = 2 arcs pass through the Earth: shown as impacts, never a
    // leg's best.
    let mut impacts = 0;
    for leg in j["legs"].as_array().unwrap() {
        let variants = leg["variants"].as_array().unwrap();
        let best = &variants[leg["best"].as_u64().unwrap() as usize];
        assert_eq!(best["status"], "converged", "{best}");
        for v in variants.iter().filter(|v| v["status"] == "impact") {
            assert!(v["min_radius_km"].as_f64().unwrap() < 6378.137, "{v}");
            assert_eq!(v["converged"], false);
            impacts += 1;
        }
    }
    assert!(impacts >= 3, "{impacts}");
    assert!(t.contains(" imp "), "{t}");
    // 3 legs x 4 methods.
    assert_eq!(j["legs"].as_array().unwrap().len(), 12);
}

#[test]
fn paths_and_user_scenarios_follow_j2lambert_home() {
    let home = tempfile::tempdir().unwrap();
    let out = j2l(home.path(), &["paths", "--json"]);
    assert!(out.status.success());
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let root = home.path().display().to_string();
    assert_eq!(j["user_scenarios"], format!("{root}/scenarios"));
    assert_eq!(j["user_models"], format!("{root}/models"));
    assert_eq!(j["model_search_order"][0], "--models DIR");
    assert_eq!(j["model_search_order"][2], "built-in");
    // A scenario in the user directory is found by name.
    std::fs::create_dir_all(home.path().join("scenarios")).unwrap();
    std::fs::write(
        home.path().join("scenarios/mine.toml"),
        BAD.split("\n[[legs]]\nname = \"typo\"").next().unwrap(),
    )
    .unwrap();
    let out = j2l(home.path(), &["check", "mine"]);
    assert!(out.status.success(), "{}", text(&out));
    let out = j2l(home.path(), &["check", "nowhere"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out).contains("no scenario 'nowhere'"),
        "{}",
        text(&out)
    );
}

#[test]
fn check_refuses_what_run_would_fail_on_and_run_fails_the_same_way() {
    let home = tempfile::tempdir().unwrap();
    let good = "name = \"t\"\nbody = \"earth\"\n[solver]\nSETTING\n\n[[legs]]\nname = \"l\"\n\
                departure = { a = 6778.0, e = 0.0005, i = 51.6, nu = 0.0 }\n\
                arrival = { a = 7378.0, e = 0.0, i = 51.6, nu = 170.0 }\ntof = \"50 min\"\n";
    // Settings out of range: the top level is unusable (exit 2), the same text from both.
    for (setting, want) in [
        (
            "propagation_tolerance = 1e-300",
            "t.toml:4:25: field solver.propagation_tolerance: must be in [1e-15, 1e-6], got 1e-300",
        ),
        (
            "tolerance_km = 1e-300",
            "t.toml:4:16: field solver.tolerance_km: must be in [1e-6, 1000] km, got 1e-300",
        ),
        (
            "max_iterations = 100000000000",
            "t.toml:4:18: field solver.max_iterations: must be in [1, 1000000], got 100000000000",
        ),
    ] {
        let path = home.path().join("t.toml");
        std::fs::write(&path, good.replace("SETTING", setting)).unwrap();
        for cmd in ["check", "run"] {
            // The run stops before solving: no method or model matters.
            let out = j2l(home.path(), &[cmd, path.to_str().unwrap()]);
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(
                out.status.code(),
                Some(2),
                "{cmd} {setting}: {}",
                text(&out)
            );
            assert!(err.contains(want), "{cmd} {setting}: {err}");
        }
    }
    // A leg whose Keplerian problem has no solution: a leg problem (exit 1) in both.
    let path = home.path().join("t.toml");
    std::fs::write(
        &path,
        good.replace("SETTING", "").replace("\"50 min\"", "1e-300"),
    )
    .unwrap();
    for cmd in ["check", "run"] {
        let out = j2l(home.path(), &[cmd, path.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(1), "{cmd}: {}", text(&out));
        assert!(
            text(&out).contains(
                "t.toml:10:7: leg 1 'l': field tof: the Keplerian Lambert problem of this leg"
            ),
            "{cmd}: {}",
            text(&out)
        );
    }
}

/// The tour the scenario and TUI tests share: three legs, flybys after legs 1 and 2.
const FLYBY_TOUR: &str = include_str!("data/flyby-tour.toml");

#[test]
fn run_json_numbers_legs_and_flybys_from_one() {
    let home = tempfile::tempdir().unwrap();
    let path = home.path().join("tour.toml");
    std::fs::write(&path, FLYBY_TOUR).unwrap();
    let json = home.path().join("out.json");
    let out = j2l(
        home.path(),
        &[
            "run",
            path.to_str().unwrap(),
            "--method",
            "sn",
            "--json",
            json.to_str().unwrap(),
        ],
    );
    assert!(out.status.success(), "{}", text(&out));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let legs: Vec<u64> = j["legs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["leg"].as_u64().unwrap())
        .collect();
    assert_eq!(legs, [1, 2, 3]);
    let flybys = j["totals"][0]["flybys"].as_array().unwrap();
    let after: Vec<u64> = flybys
        .iter()
        .map(|f| f["after_leg"].as_u64().unwrap())
        .collect();
    assert_eq!(after, [1, 2], "the flybys end legs 1 and 2");
    // The same numbers as the text table's "after" column.
    let t = text(&out);
    for (k, f) in flybys.iter().enumerate() {
        let moon = f["moon"].as_str().unwrap();
        assert!(
            t.lines()
                .any(|l| l.starts_with(&format!("{:<5} {moon}", after[k]))),
            "{t}"
        );
    }
}

/// The leg names of the TUI fixture, one of them 38 characters long.
const JOVIAN_LEGS: &str = include_str!("data/jovian-legs.toml");

#[test]
fn run_table_shows_whole_leg_names_when_the_terminal_is_wide_enough() {
    let home = tempfile::tempdir().unwrap();
    let path = home.path().join("legs.toml");
    std::fs::write(&path, JOVIAN_LEGS).unwrap();
    let long = "Io to Callisto, every revolution count";
    let run_at = |columns: &str| {
        let out = Command::new(env!("CARGO_BIN_EXE_j2lambert"))
            .args(["run", path.to_str().unwrap(), "--method", "sn"])
            .env("J2LAMBERT_HOME", home.path())
            .env("COLUMNS", columns)
            .output()
            .expect("binary runs");
        // 1: leg 4 (10 revolutions) has no converged sn solution; the table is printed.
        assert!(matches!(out.status.code(), Some(0 | 1)), "{}", text(&out));
        String::from_utf8_lossy(&out.stdout).to_string()
    };
    // Wide: the whole name in the dates and in every row of the table, the columns aligned.
    let wide = run_at("200");
    let rows: Vec<&str> = wide.lines().filter(|l| l.starts_with("3   ")).collect();
    assert!(rows.len() >= 2, "{wide}");
    for r in &rows {
        assert!(r.contains(long), "{r}");
        assert!(!r.contains('…'), "{r}");
    }
    let header = wide.lines().find(|l| l.starts_with("leg name")).unwrap();
    let row = wide
        .lines()
        .skip_while(|l| !l.starts_with("leg name"))
        .find(|l| l.starts_with("1   Ganymede"))
        .unwrap();
    assert_eq!(header.find("method"), row.find("sn "), "{header}\n{row}");
    assert_eq!(header.find("method"), Some(4 + long.len() + 1));
    // 80 columns (the fallback without a terminal): cut, with an ellipsis, to the old width.
    let narrow = run_at("80");
    assert!(!narrow.contains(long), "{narrow}");
    let cut = "Io to Callisto, every revolution …";
    assert_eq!(cut.chars().count(), 34);
    assert!(narrow.contains(cut), "{narrow}");
    // Unreadable COLUMNS: the same as no terminal.
    assert_eq!(run_at("wide").lines().count(), narrow.lines().count());
    assert!(run_at("wide").contains(cut));
}
