//! The universal guess model (`any`, form `dv2-any`): body-free samples, the library's choice
//! of model, custom bodies on the command line and in batch lines, and their bad input.

use j2lambert::Body;
use j2lambert::dynamics::{PropagationOptions, State, propagate};
use j2lambert::learn::dataset::context;
use j2lambert::learn::features::{SampleForm, encode_inputs, encode_outputs};
use j2lambert::learn::library::{ChoiceReason, ModelLibrary};
use j2lambert::learn::ranges::{SampleRanges, universal_body};
use j2lambert::learn::samples::{Sample, generate_range, sample_at};
use j2lambert::learn::validate::compare_models;
use std::process::{Command, Output};

fn j2l(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_j2lambert"))
        .args(args)
        .output()
        .expect("binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `s` (of `a`) in `b`'s units: lengths by R_b / R_a, velocities by the ratio of sqrt(mu/R),
/// times by the ratio of sqrt(R^3/mu).
fn scaled(s: &Sample, a: &Body, b: &Body) -> Sample {
    let l = b.radius_km / a.radius_km;
    let v = (b.mu_km3_s2 / b.radius_km).sqrt() / (a.mu_km3_s2 / a.radius_km).sqrt();
    let t = l / v;
    Sample {
        r0: s.r0 * l,
        v0: s.v0 * v,
        rf: s.rf * l,
        vf: s.vf * v,
        tof_s: s.tof_s * t,
        v_d: s.v_d * v,
        r_fd: s.r_fd * l,
        period_s: s.period_s * t,
        ..s.clone()
    }
}

fn encoded(body: &Body, s: &Sample) -> Vec<f64> {
    let form = SampleForm::Dv2Any;
    let mut x = vec![0.0; form.inputs()];
    let ctx = context(s);
    encode_inputs(form, body, &ctx, &mut x);
    x.extend(encode_outputs(form, body, &ctx, &s.dv0()));
    x
}

/// Every column within `rel` (the linearised correction, columns 11..14, comes from the
/// closed-form two-body sensitivity, so it scales to rounding like the others; with central
/// differences it needed 1e-7).
fn close(a: &[f64], b: &[f64], rel: f64) -> Result<(), String> {
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        if (x - y).abs() > rel * (1.0 + x.abs().max(y.abs())) {
            return Err(format!("column {k}: {x} vs {y}"));
        }
    }
    Ok(())
}

#[test]
fn a_leg_scaled_between_bodies_of_one_j2_is_the_same_nondimensional_sample() {
    let a = Body::builtin("jupiter").unwrap();
    // Pluto-sized and Earth-sized bodies with Jupiter's J2.
    let bodies = [
        Body::custom("p", 869.6, 1188.3, a.j2).unwrap(),
        Body::custom("e", 3.986e5, 6378.0, a.j2).unwrap(),
    ];
    let ranges = SampleRanges::default_for("jupiter");
    let opts = PropagationOptions::default();
    for i in 0..12 {
        let s = sample_at(&a, &ranges, (0.0, 6.0), 5, i, &opts).unwrap();
        for b in &bodies {
            // The same leg in b's units encodes the same, to rounding
            let t = scaled(&s, &a, b);
            // (1e-10: drf = rf - r_fd cancels |r| ~ 1e5 km down to km, keeping rounding.)
            close(&encoded(&a, &s), &encoded(b, &t), 1e-10).unwrap_or_else(|e| panic!("{i}: {e}"));
            // And it is a leg of b: the scaled state arrives where the scaled sample says,
            // to the propagation's tolerance (not to rounding: the step sizes differ).
            let end = propagate(b, &State::new(t.r0, t.v0), t.tof_s, &opts).unwrap();
            let miss = (end.state.r - t.rf).norm() / b.radius_km;
            assert!(miss < 1e-7, "{i}: {miss:e} R");
            // The generator draws in R units, so b's own sample of this index is this leg.
            let own = sample_at(b, &ranges, (0.0, 6.0), 5, i, &opts).unwrap();
            close(&encoded(&a, &s), &encoded(b, &own), 1e-6)
                .unwrap_or_else(|e| panic!("{i}, {}: {e}", b.name));
        }
    }
}

#[test]
fn a_universal_set_draws_j2_per_sample_and_keeps_it_in_the_file() {
    let ranges = SampleRanges::universal();
    assert_eq!(ranges.j2, Some([0.0, 0.02]));
    assert_eq!(ranges.tof_max_periods, 21.0);
    let opts = PropagationOptions::default();
    let body = universal_body(0.0);
    let s = generate_range(&body, &ranges, 3, 0, 40, &opts).unwrap();
    let j2: Vec<f64> = s.iter().map(|s| s.j2).collect();
    assert!(j2.iter().all(|j| (0.0..=0.02).contains(j)));
    assert!(j2.windows(2).any(|w| w[0] != w[1]), "{j2:?}");
    // Each sample's arrival is in its own J2: propagating with another J2 misses.
    let k = 7;
    let own = universal_body(s[k].j2);
    let end = propagate(&own, &State::new(s[k].r0, s[k].v0), s[k].tof_s, &opts).unwrap();
    assert!((end.state.r - s[k].rf).norm() < 1e-3);
    let other = universal_body(s[k].j2 * 0.5 + 1e-3);
    let end = propagate(&other, &State::new(s[k].r0, s[k].v0), s[k].tof_s, &opts).unwrap();
    assert!((end.state.r - s[k].rf).norm() > 1.0);
    // The file keeps each sample's J2.
    let dir = std::env::temp_dir().join(format!("j2l-universal-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("any.bin");
    let header = j2lambert::learn::sample_file::SampleHeader {
        body: body.clone(),
        ranges: ranges.clone(),
        seed: 3,
        count: s.len(),
        rel_tol: opts.rel_tol,
        columns: j2lambert::learn::sample_file::COLUMNS
            .iter()
            .map(|c| c.to_string())
            .collect(),
        code_version: "test".into(),
    };
    let mut w = j2lambert::learn::sample_file::SampleWriter::create(&path, &header).unwrap();
    w.write(&s).unwrap();
    w.finish().unwrap();
    let (_, back) = j2lambert::learn::sample_file::read_samples(&path).unwrap();
    assert_eq!(back, s);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_library_serves_built_in_bodies_their_own_model_and_custom_bodies_the_universal_one() {
    let lib = ModelLibrary::builtin();
    let u = lib.universal().expect("the universal model is built in");
    assert!(u.guess.is_universal());
    assert_eq!(u.guess.form, SampleForm::Dv2Any);
    assert_eq!(u.guess.j2_range(), Some([0.0, 0.02]));
    // The universal model's metadata names the bodies it was measured better for.
    let preferred = ["earth", "mars", "saturn", "uranus"];
    for b in Body::all_builtin() {
        let c = lib.choose(&b).unwrap();
        if preferred.contains(&b.name.as_str()) {
            assert_eq!(
                (c.entry.name.as_str(), c.reason),
                ("any", ChoiceReason::MeasuredBetter)
            );
        } else {
            assert_eq!(
                (c.entry.name.as_str(), c.reason),
                (b.name.as_str(), ChoiceReason::OwnModel)
            );
        }
    }
    let pluto = Body::custom("pluto", 869.6, 1188.3, 5e-3).unwrap();
    let c = lib.choose(&pluto).unwrap();
    assert_eq!(
        (c.entry.name.as_str(), c.reason),
        ("any", ChoiceReason::NoOwnModel)
    );
    // A body named like a built-in one but with other constants gets the universal model.
    let odd = Body {
        j2: 1e-3,
        ..Body::builtin("saturn").unwrap()
    };
    let c = lib.choose(&odd).unwrap();
    assert_eq!(c.reason, ChoiceReason::OwnModelOtherConstants);
}

/// The shipped universal model on fresh samples of two bodies it was not trained for (its
/// samples are in Jupiter's units with J2 drawn per sample): at least 20x below the Keplerian
/// guess's median velocity error, at every N of a small draw.
#[test]
fn the_universal_model_guesses_for_custom_bodies() {
    let lib = ModelLibrary::builtin();
    let u = &lib.universal().unwrap().guess;
    let opts = PropagationOptions::default();
    for body in [
        Body::custom("pluto", 869.6, 1188.3, 5e-3).unwrap(),
        Body::custom("big-earth", 3.986e5, 6378.0, 1.5e-2).unwrap(),
    ] {
        let ranges = SampleRanges::default_for(&body.name);
        let s = generate_range(&body, &ranges, 20221, 0, 300, &opts).unwrap();
        let (rows, left_out) = compare_models(&[u], &body, &s, &opts);
        assert!(left_out < 5, "{}: {left_out}", body.name);
        let all = &rows[0];
        assert!(all.revs.is_none() && all.count > 290);
        let factor = all.kepler.dv_median_km_s / all.models[0].dv_median_km_s;
        assert!(factor > 20.0, "{}: {factor}", body.name);
    }
}

#[test]
fn a_universal_model_needs_its_j2_range_in_the_metadata() {
    let lib = ModelLibrary::builtin();
    let mut m = lib.universal().unwrap().guess.model.clone();
    let ranges = m.meta.extra.get_mut("ranges").unwrap();
    ranges.as_object_mut().unwrap().remove("j2");
    let e = j2lambert::learn::igg::GuessModel::from_model(m, "any.json").unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains("any.json") && text.contains("J2 range"),
        "{text}"
    );
}

#[test]
fn a_leg_outside_the_universal_box_starts_from_the_keplerian_guess_and_says_why() {
    // J2 = 0.04 is a valid body but above the trained 0..0.02.
    let out = j2l(&[
        "solve",
        "--mu",
        "3.986e5",
        "--radius",
        "6378",
        "--j2",
        "0.04",
        "--r0",
        "30000,0,0",
        "--rf",
        "0,32000,1000",
        "--tof",
        "20000",
        "--revs",
        "0",
        "--method",
        "dnn",
        "--json",
    ]);
    let j: serde_json::Value =
        serde_json::from_slice(&out.stdout).unwrap_or_else(|_| panic!("{}", stderr(&out)));
    let text = j.to_string();
    assert!(
        text.contains("outside the universal network") && text.contains("0.02"),
        "{text}"
    );
}

#[test]
fn custom_bodies_on_the_command_line_and_their_bad_input() {
    let leg = [
        "--r0",
        "30000,0,0",
        "--rf",
        "0,32000,1000",
        "--tof",
        "20000",
        "--revs",
        "0",
    ];
    let run = |body: &[&str]| {
        let mut a = vec!["solve"];
        a.extend_from_slice(body);
        a.extend_from_slice(&leg);
        a.push("--json");
        j2l(&a)
    };
    let ok = run(&["--mu", "3.986e5", "--radius", "6378", "--j2", "0.0015"]);
    assert!(ok.status.success(), "{}", stderr(&ok));
    let j: serde_json::Value = serde_json::from_slice(&ok.stdout).unwrap();
    assert!(j.to_string().contains("\"converged\":true"), "{j}");
    for (args, want) in [
        (
            vec!["--mu", "-1", "--radius", "6378", "--j2", "0.001"],
            "mu",
        ),
        (
            vec!["--mu", "3.986e5", "--radius", "0", "--j2", "0.001"],
            "radius",
        ),
        (
            vec!["--mu", "3.986e5", "--radius", "6378", "--j2", "-0.001"],
            "j2",
        ),
        (
            vec!["--mu", "3.986e5", "--radius", "6378", "--j2", "0.06"],
            "0.06",
        ),
        (
            vec!["--mu", "3.986e5", "--radius", "6378", "--j2", "nan"],
            "j2",
        ),
        (vec!["--mu", "3.986e5", "--radius", "6378"], "--j2"),
        (
            vec![
                "--body", "earth", "--mu", "3.986e5", "--radius", "6378", "--j2", "0.001",
            ],
            "--mu",
        ),
        (vec![], "--body"),
    ] {
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(want), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn batch_lines_may_carry_a_custom_body() {
    let input = [
        r#"{"id": 1, "mu": 869.6, "radius": 1188.3, "j2": 0.005, "r0": [5000, 0, 0], "rf": [0, 5200, 100], "tof": 20000, "revs": 0}"#,
        r#"{"id": 2, "body": "pluto", "mu": 869.6, "radius": 1188.3, "j2": 0.005, "r0": [5000, 0, 0], "rf": [0, 5200, 100], "tof": 20000, "revs": 0}"#,
        r#"{"id": 3, "mu": 869.6, "radius": 1188.3, "r0": [5000, 0, 0], "rf": [0, 5200, 100], "tof": 20000, "revs": 0}"#,
        r#"{"id": 4, "body": "jupiter", "mu": 869.6, "radius": 1188.3, "j2": 0.005, "r0": [5000, 0, 0], "rf": [0, 5200, 100], "tof": 20000, "revs": 0}"#,
        r#"{"id": 5, "mu": 869.6, "radius": 1188.3, "j2": 0.5, "r0": [5000, 0, 0], "rf": [0, 5200, 100], "tof": 20000, "revs": 0}"#,
    ]
    .join("\n");
    let mut child = Command::new(env!("CARGO_BIN_EXE_j2lambert"))
        .args(["batch", "--method", "dnn"])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    use std::io::Write;
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    let lines: Vec<serde_json::Value> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 5);
    for l in &lines[..2] {
        let s = &l["solutions"][0];
        assert_eq!(s["converged"], true, "{l}");
    }
    let err = |k: usize| lines[k]["error"].as_str().unwrap_or_default().to_string();
    assert!(err(2).contains("field j2: missing"), "{}", err(2));
    assert!(
        err(3).contains("field body") && err(3).contains("built-in"),
        "{}",
        err(3)
    );
    assert!(
        err(4).contains("field j2") && err(4).contains("0.5"),
        "{}",
        err(4)
    );
}

#[test]
fn models_says_which_model_serves_which_body() {
    let out = j2l(&["models", "--json"]);
    let j: serde_json::Value =
        serde_json::from_slice(&out.stdout).unwrap_or_else(|_| panic!("{}", stderr(&out)));
    let serving = j["serving"].as_array().unwrap();
    assert_eq!(serving.len(), 7);
    assert_eq!(serving[0]["body"], "jupiter");
    assert_eq!(serving[0]["reason"], "own_model");
    assert_eq!(serving[6]["body"], "a custom body");
    assert_eq!(serving[6]["model"], "any");
    assert_eq!(serving[6]["reason"], "no_own_model");
    let text = String::from_utf8(j2l(&["models"]).stdout).unwrap();
    assert!(
        text.contains("a custom body") && text.contains("universal model"),
        "{text}"
    );
}

#[test]
fn validate_compares_the_universal_model_for_a_custom_body() {
    // `validate` for a custom body compares the universal model with the Keplerian guess.
    let out = j2l(&[
        "validate", "--mu", "869.6", "--radius", "1188.3", "--j2", "0.005", "--count", "40",
        "--json",
    ]);
    let j: serde_json::Value =
        serde_json::from_slice(&out.stdout).unwrap_or_else(|_| panic!("{}", stderr(&out)));
    assert_eq!(j["models"].as_array().unwrap().len(), 1);
    assert_eq!(j["models"][0]["universal"], true);
    assert_eq!(j["serving"]["reason"], "no_own_model");
    let rows = j["comparison"]["rows"].as_array().unwrap();
    assert!(rows[0]["count"].as_u64().unwrap() >= 38);
}
