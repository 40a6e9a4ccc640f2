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
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--r0") && err.contains("three"), "{err}");

    let out = j2l(&["bodies", "--json", "--nope"]);
    assert!(!out.status.success());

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
    assert!(!out.status.success() && err.contains("r0"), "{err}");

    let out = j2l(&[
        "lambert", "--body", "earth", "--r0", "7000,0,0", "--rf", "8000,0,0", "--tof", "3000",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("normal"), "{err}");

    let out = j2l(&[
        "lambert", "--body", "earth", "--r0", "7000,0,0", "--rf", "0,8000,0", "--tof", "-5",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("tof"), "{err}");
}
