//! The command line as a user and a script see it: JSON contracts, tables, and bad input.

use std::process::{Command, Output};

fn j2l(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_j2lambert"))
        .args(args)
        .output()
        .expect("binary runs")
}

fn json(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is JSON")
}

fn vec3(v: &serde_json::Value) -> [f64; 3] {
    let a = v.as_array().expect("array");
    assert_eq!(a.len(), 3);
    [
        a[0].as_f64().unwrap(),
        a[1].as_f64().unwrap(),
        a[2].as_f64().unwrap(),
    ]
}

#[test]
fn bodies_json_lists_the_table() {
    let j = json(&j2l(&["bodies", "--json"]));
    let bodies = j["bodies"].as_array().unwrap();
    assert_eq!(bodies.len(), 6);
    assert_eq!(bodies[0]["name"], "jupiter");
    assert_eq!(bodies[0]["mu_km3_s2"].as_f64(), Some(1.26686534e8));
    let text = String::from_utf8(j2l(&["bodies"]).stdout).unwrap();
    assert!(text.contains("neptune") && text.contains("J2"));
}

#[test]
fn propagate_json_round_trips_forward_and_back() {
    let fwd = json(&j2l(&[
        "propagate",
        "--body",
        "jupiter",
        "--r0",
        "400000,-100000,50000",
        "--v0",
        "-3,16,2",
        "--tof",
        "86400",
        "--json",
    ]));
    let r = vec3(&fwd["r"]);
    let v = vec3(&fwd["v"]);
    assert!(fwd["steps"].as_u64().unwrap() > 10);
    assert!(fwd.get("stm").is_none());
    let r_s = format!("{},{},{}", r[0], r[1], r[2]);
    let v_s = format!("{},{},{}", v[0], v[1], v[2]);
    let back = json(&j2l(&[
        "propagate",
        "--body",
        "jupiter",
        "--r0",
        &r_s,
        "--v0",
        &v_s,
        "--tof",
        "-86400",
        "--json",
    ]));
    let r0 = vec3(&back["r"]);
    let d = ((r0[0] - 4e5).powi(2) + (r0[1] + 1e5).powi(2) + (r0[2] - 5e4).powi(2)).sqrt();
    assert!(d < 1e-6, "returned {d} km from the start");
}

#[test]
fn propagate_stm_prints_36_numbers_with_identity_like_start() {
    let j = json(&j2l(&[
        "propagate",
        "--body",
        "earth",
        "--r0",
        "7000,0,0",
        "--v0",
        "0,7.5,1",
        "--tof",
        "1e-9",
        "--stm",
        "--json",
    ]));
    let stm: Vec<f64> = j["stm"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(stm.len(), 36);
    for i in 0..6 {
        assert!(
            (stm[7 * i] - 1.0).abs() < 1e-6,
            "diagonal {i}: {}",
            stm[7 * i]
        );
    }
}

#[test]
fn lambert_json_matches_vallado_example_5_7() {
    let j = json(&j2l(&[
        "lambert",
        "--body",
        "earth",
        "--r0",
        "15945.34,0,0",
        "--rf",
        "12214.83899,10249.46731,0",
        "--tof",
        "4560",
        "--json",
    ]));
    let sols = j["solutions"].as_array().unwrap();
    assert_eq!(sols.len(), 1);
    assert_eq!(sols[0]["branch"], "single");
    assert_eq!(sols[0]["revs"], 0);
    let v0 = vec3(&sols[0]["v0"]);
    for (a, b) in v0.iter().zip([2.058913, 2.915965, 0.0]) {
        assert!((a - b).abs() < 1e-5, "{v0:?}");
    }
}

#[test]
fn lambert_reports_infeasible_revolutions_without_failing() {
    let out = j2l(&[
        "lambert",
        "--body",
        "earth",
        "--r0",
        "22592.145603,-1599.915239,-19783.950506",
        "--rf",
        "1922.067697,4054.157051,-8925.727465",
        "--tof",
        "18000",
        "--max-revs",
        "1",
        "--json",
    ]);
    let j = json(&out);
    assert_eq!(j["solutions"].as_array().unwrap().len(), 1);
    assert_eq!(j["infeasible"][0]["revs"], 1);
    assert!(j["infeasible"][0]["min_tof_s"].as_f64().unwrap() > 18000.0);
}

#[test]
fn bad_input_is_a_clear_error_naming_the_field() {
    let out = j2l(&[
        "propagate",
        "--body",
        "jupiter",
        "--r0",
        "1,2",
        "--v0",
        "0,1,0",
        "--tof",
        "1",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--r0") && err.contains("three"), "{err}");

    let out = j2l(&["bodies", "--json", "--nope"]);
    assert_eq!(out.status.code(), Some(2));

    let out = j2l(&[
        "propagate",
        "--body",
        "vulcan",
        "--r0",
        "1,2,3",
        "--v0",
        "0,1,0",
        "--tof",
        "1",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("jupiter"), "{err}");

    let out = j2l(&[
        "propagate",
        "--body",
        "earth",
        "--r0",
        "0,0,0",
        "--v0",
        "0,1,0",
        "--tof",
        "1",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.code() == Some(2) && err.contains("r0"), "{err}");

    let out = j2l(&[
        "lambert", "--body", "earth", "--r0", "7000,0,0", "--rf", "8000,0,0", "--tof", "3000",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.code() == Some(2) && err.contains("normal"),
        "{err}"
    );

    let out = j2l(&[
        "lambert", "--body", "earth", "--r0", "7000,0,0", "--rf", "0,8000,0", "--tof", "-5",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.code() == Some(2) && err.contains("tof"), "{err}");
}

const R0: &str = "700000,100000,20000";
const RF: &str = "-500000,900000,-60000";

#[test]
fn solve_json_has_the_contract_shape() {
    let j = json(&j2l(&[
        "solve", "--body", "jupiter", "--r0", R0, "--rf", RF, "--tof", "500000", "--revs", "0",
        "--method", "all", "--json",
    ]));
    let sols = j["solutions"].as_array().unwrap();
    assert_eq!(sols.len(), 4, "fast, dnn, sn and hl");
    for (s, method) in sols.iter().zip(["fast", "dnn", "sn", "hl"]) {
        assert_eq!(s["method"], method);
        assert_eq!(s["branch"], "single");
        assert_eq!(s["converged"], true);
        for key in ["v0", "vf", "kepler_v0", "guess_v0"] {
            vec3(&s[key]);
        }
        assert!(s["miss_km"].as_f64().unwrap() < 1e-3);
        for key in ["iterations", "propagations", "stm_propagations"] {
            assert!(s[key].is_u64(), "{key}: {}", s[key]);
        }
        assert!(s["seconds"].as_f64().unwrap() > 0.0);
        let hist = s["residual_history"].as_array().unwrap();
        if method != "fast" {
            assert_eq!(hist.len() as u64, s["iterations"].as_u64().unwrap() + 1);
        }
        // A converged solution's message only carries notes (the network methods may note
        // that the leg is outside their training box) or fast's hand-overs.
        let stages = s["stages"].as_array().unwrap();
        let notes = s["notes"].as_array().unwrap();
        assert_eq!(
            s["message"].is_null(),
            notes.is_empty() && stages.len() <= 1,
            "{s}"
        );
        assert_eq!(stages.last().unwrap()["outcome"], "converged", "{s}");
        for stage in stages {
            assert!(
                stage["stage"].is_string() && stage["iterations"].is_u64(),
                "{stage}"
            );
        }
    }
    for s in sols {
        let v = vec3(&s["v0"]);
        let v_sn = vec3(&sols[2]["v0"]);
        for k in 0..3 {
            assert!(
                (v[k] - v_sn[k]).abs() < 1e-6,
                "{} vs sn: {v:?} {v_sn:?}",
                s["method"]
            );
        }
    }
    let v_sn = vec3(&sols[2]["v0"]);
    let v_hl = vec3(&sols[3]["v0"]);
    for k in 0..3 {
        assert!((v_sn[k] - v_hl[k]).abs() < 1e-6, "{v_sn:?} vs {v_hl:?}");
    }

    // N >= 1 without --branch: both branches; one method.
    let j = json(&j2l(&[
        "solve", "--body", "jupiter", "--r0", R0, "--rf", RF, "--tof", "5000000", "--revs", "2",
        "--method", "sn", "--json",
    ]));
    let sols = j["solutions"].as_array().unwrap();
    let branches: Vec<&str> = sols.iter().map(|s| s["branch"].as_str().unwrap()).collect();
    assert_eq!(branches, ["left", "right"]);
    assert!(sols.iter().all(|s| s["method"] == "sn"));

    // The table names the methods and says whether they converged.
    let out = j2l(&[
        "solve", "--body", "jupiter", "--r0", R0, "--rf", RF, "--tof", "5000000", "--revs", "2",
        "--branch", "right", "--method", "all",
    ]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(out.status.success());
    assert!(
        text.contains("fast")
            && text.contains("dnn")
            && text.contains("sn")
            && text.contains("hl")
            && text.contains("right")
            && text.contains("yes"),
        "{text}"
    );
    assert!(!text.contains("left"), "{text}");
}

#[test]
fn solve_reports_invalid_legs_and_non_convergence() {
    let out = j2l(&[
        "solve", "--body", "jupiter", "--r0", R0, "--rf", RF, "--tof", "-5", "--revs", "0",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("field tof") && err.contains("-5"), "{err}");

    let out = j2l(&[
        "solve", "--body", "jupiter", "--r0", R0, "--rf", RF, "--tof", "500000", "--revs", "5",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("5-revolution") && err.contains("minimum"),
        "{err}"
    );

    let out = j2l(&[
        "solve",
        "--body",
        "jupiter",
        "--r0",
        "700000,0,0",
        "--rf",
        "-500000,0,0",
        "--tof",
        "500000",
        "--revs",
        "0",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--normal"), "{err}");
    let j = json(&j2l(&[
        "solve",
        "--body",
        "jupiter",
        "--r0",
        "700000,0,0",
        "--rf",
        "-500000,0,0",
        "--tof",
        "500000",
        "--revs",
        "0",
        "--normal",
        "0,0,1",
        "--method",
        "sn",
        "--json",
    ]));
    assert_eq!(j["solutions"][0]["converged"], true);

    // A cap of one iteration: not converged, said so, the JSON written, exit 1.
    let out = j2l(&[
        "solve",
        "--body",
        "jupiter",
        "--r0",
        R0,
        "--rf",
        RF,
        "--tof",
        "500000",
        "--revs",
        "0",
        "--max-iterations",
        "1",
        "--tol-km",
        "1e-9",
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("1 of 1 solution(s) did not converge"), "{err}");
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON");
    for s in j["solutions"].as_array().unwrap() {
        assert_eq!(s["converged"], false);
        let last = s["stages"].as_array().unwrap().last().unwrap().clone();
        assert_eq!(last["outcome"], "stopped", "{s}");
        let cause = s["message"].as_str().unwrap();
        assert!(
            cause.starts_with("not converged: reached the iteration cap (1)"),
            "{cause}"
        );
    }

    let out = j2l(&[
        "solve", "--body", "jupiter", "--r0", R0, "--rf", RF, "--tof", "500000", "--revs", "0",
        "--method", "newton",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("unknown method 'newton'; known methods: fast"),
        "{err}"
    );
}

#[test]
fn samples_train_models_validate_round_trip_through_the_cli() {
    let dir = std::env::temp_dir().join(format!("j2l-cli-train-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let home = dir.join("home");
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_j2lambert"))
            .args(args)
            .env("J2LAMBERT_HOME", &home)
            .output()
            .expect("binary runs")
    };
    let samples = dir.join("s.bin");
    let out = run(&[
        "samples",
        "--body",
        "earth",
        "--count",
        "300",
        "--seed",
        "4",
        "--out",
        samples.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let models = dir.join("models");
    let out = run(&[
        "train",
        "--body",
        "earth",
        "--samples",
        samples.to_str().unwrap(),
        "--epochs",
        "3",
        "--layers",
        "1",
        "--width",
        "8",
        "--threads",
        "1",
        "--out",
        models.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(models.join("earth.safetensors").exists() && models.join("earth.json").exists());
    // A sample file of another body is refused, naming both.
    let out = run(&[
        "train",
        "--body",
        "mars",
        "--samples",
        samples.to_str().unwrap(),
        "--epochs",
        "1",
        "--out",
        models.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("earth") && err.contains("mars"),
        "{err}"
    );

    let j = json(&run(&[
        "models",
        "--json",
        "--models",
        models.to_str().unwrap(),
    ]));
    let earth = j["models"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["name"] == "earth")
        .expect("earth listed")
        .clone();
    assert!(
        earth["source"]
            .as_str()
            .unwrap()
            .contains("earth.safetensors")
    );
    assert_eq!(earth["architecture"]["width"], 8);

    let j = json(&run(&[
        "validate",
        "--body",
        "earth",
        "--count",
        "30",
        "--models",
        models.to_str().unwrap(),
        "--json",
    ]));
    // The body's own model first (the trained one), then the universal model.
    let own = &j["models"][0];
    assert_eq!(own["name"], "earth");
    assert!(
        own["source"]
            .as_str()
            .unwrap()
            .contains("earth.safetensors")
    );
    assert_eq!(j["serving"]["reason"], "own_model");
    let rows = own["rows"].as_array().unwrap();
    assert!(rows[0]["revs"].is_null() && rows[0]["count"].as_u64().unwrap() > 0);
    assert!(rows[0]["kepler"]["miss_km"]["median"].as_f64().unwrap() > 0.0);
    // The second row: the family-matched samples only, a subset of the first.
    assert_eq!(rows[1]["family_matched_only"], true);
    assert!(rows[1]["revs"].is_null());
    assert!(rows[1]["count"].as_u64().unwrap() <= rows[0]["count"].as_u64().unwrap());
    assert!(rows[2..].iter().all(|r| r["family_matched_only"] == false));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn tui_forms_with_a_bad_file_fails_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let untrained = dir.path().join("untrained.json");
    std::fs::write(
        &untrained,
        r#"{"body": {"name": "jupiter"}, "count": 10, "training": null}"#,
    )
    .unwrap();
    let garbage = dir.path().join("garbage.json");
    std::fs::write(&garbage, "not json at all").unwrap();
    let missing = dir.path().join("missing.json");
    for (path, want) in [
        (&untrained, "no training curves"),
        (&garbage, "not JSON"),
        (&missing, "cannot read"),
    ] {
        let out = j2l(&[
            "tui",
            "--forms",
            path.to_str().unwrap(),
            "--capture",
            "80x24",
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{}: {err}", path.display());
        assert!(
            err.contains(&path.display().to_string()) && err.contains(want),
            "want {want:?} and the file in: {err}"
        );
        assert!(!err.contains("panicked"), "{err}");
        assert!(out.stdout.is_empty());
    }
    // Without --capture and without a terminal, the file is still checked first.
    let out = j2l(&["tui", "--forms", untrained.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("no training curves"),
        "{err}"
    );
    // A scenario and --forms do not mix.
    let out = j2l(&["tui", "jovian-tour", "--forms", untrained.to_str().unwrap()]);
    assert!(!out.status.success());
}
