//! The paper's learning study (Yang et al. 2022, Sec. III and V.A): mean elements, the eight
//! sample forms, their statistics (Eq. 9-10), and the `forms` / `train --sweep` commands.

use j2lambert::Body;
use j2lambert::dynamics::{PropagationOptions, State, sample_trajectory};
use j2lambert::kepler::{
    Elements, MeanAnomalyElements, elements_from_state, mean_elements_from_state,
    state_from_elements,
};
use j2lambert::learn::forms::{PaperForm, Variable, build_form_set, variables_matrix};
use j2lambert::learn::ranges::SampleRanges;
use j2lambert::learn::samples::generate_range;
use j2lambert::learn::stats::{column_stats, magnitude_difference, pearson, pearson_matrix};
use j2lambert::rng::Rng;
use std::process::Command;

/// (spread = max - min) of each of a, e, i over a list of element sets.
fn spreads(sets: &[MeanAnomalyElements]) -> [f64; 3] {
    let mut out = [0.0; 3];
    for (k, o) in out.iter_mut().enumerate() {
        let v: Vec<f64> = sets.iter().map(|s| s.to_array()[k]).collect();
        let lo = v.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        *o = hi - lo;
    }
    out
}

/// Residual RMS of a least-squares line through (t, y).
fn line_residual(t: &[f64], y: &[f64]) -> f64 {
    let n = t.len() as f64;
    let (mt, my) = (t.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = t.iter().zip(y).map(|(a, b)| (a - mt) * (b - my)).sum();
    let sxx: f64 = t.iter().map(|a| (a - mt).powi(2)).sum();
    let slope = sxy / sxx;
    (t.iter()
        .zip(y)
        .map(|(a, b)| (b - my - slope * (a - mt)).powi(2))
        .sum::<f64>()
        / n)
        .sqrt()
}

/// Unwraps an angle sequence (jumps of more than pi are taken as wraps).
fn unwrap(v: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(v.len());
    let mut off = 0.0;
    for (k, &x) in v.iter().enumerate() {
        if k > 0 {
            let d = x + off - out[k - 1];
            if d > std::f64::consts::PI {
                off -= std::f64::consts::TAU;
            } else if d < -std::f64::consts::PI {
                off += std::f64::consts::TAU;
            }
        }
        out.push(x + off);
    }
    out
}

#[test]
fn mean_a_e_i_stay_constant_along_a_j2_trajectory_while_the_osculating_ones_oscillate() {
    let body = Body::builtin("jupiter").unwrap();
    let r = body.radius_km;
    for (rp, ra, inc) in [(5.0, 12.0, 0.5), (6.0, 6.3, 0.9), (5.0, 25.0, 0.1)] {
        let a = 0.5 * (rp + ra) * r;
        let e = (ra - rp) / (ra + rp);
        let el = Elements {
            a_km: a,
            e,
            i_rad: inc,
            raan_rad: 0.3,
            argp_rad: 1.1,
            nu_rad: 0.2,
        };
        let (r0, v0) = state_from_elements(body.mu_km3_s2, &el).unwrap();
        let tof = 10.0 * body.period_s(a);
        let traj = sample_trajectory(
            &body,
            &State::new(r0, v0),
            tof,
            2001,
            &PropagationOptions::default(),
        )
        .unwrap();
        let mut osc = Vec::new();
        let mut mean = Vec::new();
        let mut t = Vec::new();
        for (ti, s) in &traj {
            let o = elements_from_state(body.mu_km3_s2, &s.r, &s.v).unwrap();
            osc.push(MeanAnomalyElements::from_elements(&o).unwrap());
            mean.push(mean_elements_from_state(body.mu_km3_s2, r, body.j2, &s.r, &s.v).unwrap());
            t.push(*ti);
        }
        let (so, sm) = (spreads(&osc), spreads(&mean));
        println!(
            "rp {rp} ra {ra} i {inc}: osculating spread a {:.3e} km e {:.3e} i {:.3e} rad; \
             mean drift a {:.3e} km e {:.3e} i {:.3e} rad",
            so[0], so[1], so[2], sm[0], sm[1], sm[2]
        );
        for k in 0..3 {
            assert!(
                sm[k] * 5.0 < so[k],
                "element {k}: mean drift {} not several times below the osculating spread {}",
                sm[k],
                so[k]
            );
        }
        // The mean node and mean longitude advance linearly (secular J2 rates); the
        // osculating ones carry the short-period wiggle on top. Without Brouwer's
        // e eta^2 B / (4 (1 + eta)) longitude term (missing from Schaub & Junkins' F.11) the
        // mean longitude's residual here is 2e-6 to 5e-5 rad, not 1e-7 to 4e-7.
        for (name, pick) in [
            (
                "raan",
                (|m: &MeanAnomalyElements| m.raan_rad) as fn(&MeanAnomalyElements) -> f64,
            ),
            ("lambda", |m: &MeanAnomalyElements| {
                m.raan_rad + m.argp_rad + m.m_rad
            }),
        ] {
            let ro = line_residual(&t, &unwrap(&osc.iter().map(pick).collect::<Vec<_>>()));
            let rm = line_residual(&t, &unwrap(&mean.iter().map(pick).collect::<Vec<_>>()));
            println!("  {name}: osculating residual {ro:.3e} rad, mean {rm:.3e} rad");
            assert!(rm * 100.0 < ro, "{name}: mean {rm} vs osculating {ro}");
        }
    }
}

#[test]
fn without_j2_mean_elements_are_the_osculating_ones() {
    let body = Body::builtin("jupiter").unwrap().without_j2();
    let el = Elements {
        a_km: 9.0 * body.radius_km,
        e: 0.25,
        i_rad: 0.4,
        raan_rad: 2.0,
        argp_rad: 0.5,
        nu_rad: 3.0,
    };
    let (r, v) = state_from_elements(body.mu_km3_s2, &el).unwrap();
    let mean = mean_elements_from_state(body.mu_km3_s2, body.radius_km, 0.0, &r, &v).unwrap();
    let osc =
        MeanAnomalyElements::from_elements(&elements_from_state(body.mu_km3_s2, &r, &v).unwrap())
            .unwrap();
    assert_eq!(mean, osc);
}

#[test]
fn the_eight_forms_have_the_documented_widths_on_real_samples() {
    let body = Body::builtin("jupiter").unwrap();
    let ranges = SampleRanges::table1_for("jupiter");
    assert_eq!((ranges.inc_max_rad, ranges.tof_max_periods), (1.0, 1.0));
    assert_eq!(
        ranges.rp_min_r,
        SampleRanges::default_for("jupiter").rp_min_r
    );
    let samples =
        generate_range(&body, &ranges, 11, 0, 200, &PropagationOptions::default()).unwrap();
    let set = build_form_set(&body, &samples);
    assert_eq!(set.variables.len() + set.dropped.len(), 200);
    assert!(set.variables.len() >= 195, "{:?}", set.dropped);
    let widths: Vec<usize> = PaperForm::ALL.iter().map(|f| f.inputs()).collect();
    assert_eq!(widths, [7, 7, 13, 7, 7, 10, 10, 10]);
    let n = set.variables.len();
    for f in PaperForm::ALL {
        let (x, y) = f.matrices(&set.variables);
        assert_eq!(x.len(), n * f.inputs(), "{f}");
        assert_eq!(y.len(), n * 3, "{f}");
        assert!(x.iter().chain(&y).all(|v| v.is_finite()), "{f}");
        // Each form's true output decodes back to the true departure velocity.
        for (k, row) in set.variables.iter().enumerate().step_by(37) {
            let v = f.decode_velocity(row, &y[3 * k..3 * k + 3]);
            let v0 = j2lambert::Vector3::from(row.v0_car);
            assert!((v - v0).norm() < 1e-9 * v0.norm(), "{f}: {v:?} vs {v0:?}");
        }
    }
    // The pieces are what the paper says they are, in its units.
    let first = (0..samples.len())
        .find(|i| set.dropped.iter().all(|d| d.index != *i))
        .unwrap();
    let (v, s) = (&set.variables[0], &samples[first]);
    assert!((v.r0_car[0] - s.r0.x / body.radius_km).abs() < 1e-12);
    assert!((v.dv0_sph[0] - s.dv0().norm()).abs() < 1e-15);
    assert!((v.tof_days - s.tof_s / 86400.0).abs() < 1e-12);
    assert!(
        (v.oe0[0] - v.oef[0]).abs() < 1e-3 * v.oe0[0],
        "mean a is conserved"
    );
    // Table 1's box: |r0| within [5, 30] R (rho <= log10 6), inclinations within 1 rad.
    let st = column_stats(&variables_matrix(&[Variable::R0Sph], &set.variables), 3);
    assert!(st[0].rho <= 6f64.log10() + 1e-9 && st[0].mean > 5.0);
    let oe = column_stats(&variables_matrix(&[Variable::Oe0], &set.variables), 6);
    assert!(oe[2].mean > 0.3 && oe[2].mean < 0.7, "{:?}", oe[2]);
}

#[test]
fn pearson_of_synthetic_sets_with_known_correlation() {
    let mut rng = Rng::new(5);
    let n = 20_000;
    let x: Vec<f64> = (0..n).map(|_| rng.range(-1.0, 1.0)).collect();
    let indep: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
    let two_x: Vec<f64> = x.iter().map(|v| 2.0 * v + 3.0).collect();
    let minus_x: Vec<f64> = x.iter().map(|v| -v).collect();
    assert!((pearson(&x, &two_x) - 1.0).abs() < 1e-12);
    assert!((pearson(&x, &minus_x) + 1.0).abs() < 1e-12);
    assert!(pearson(&x, &indep).abs() < 0.03);
    // y = x + noise of the same variance: R = 1/sqrt(2).
    let noisy: Vec<f64> = x.iter().map(|v| v + rng.range(-1.0, 1.0)).collect();
    assert!((pearson(&x, &noisy) - 0.5f64.sqrt()).abs() < 0.02);
    // The matrix: outputs as rows, inputs as columns.
    let inputs: Vec<f64> = x.iter().zip(&indep).flat_map(|(a, b)| [*a, *b]).collect();
    let outputs: Vec<f64> = x
        .iter()
        .zip(&indep)
        .flat_map(|(a, b)| [-3.0 * a, *b, a + 1e-3 * b])
        .collect();
    let m = pearson_matrix(&inputs, 2, &outputs, 3);
    assert_eq!((m.len(), m[0].len()), (3, 2));
    assert!((m[0][0] + 1.0).abs() < 1e-12 && m[0][1].abs() < 0.03);
    assert!(m[1][0].abs() < 0.03 && (m[1][1] - 1.0).abs() < 1e-12);
    assert!(m[2][0] > 0.999);
}

#[test]
fn magnitude_difference_of_known_vectors() {
    // log10(max|X| / min(|X| > 0)): zeros are ignored, signs too.
    assert!((magnitude_difference(&[0.0, -0.001, 5.0, 10.0]) - 4.0).abs() < 1e-12);
    assert!((magnitude_difference(&[5.0, 30.0, 12.0]) - 6f64.log10()).abs() < 1e-15);
    assert_eq!(magnitude_difference(&[2.0, -2.0]), 0.0);
    assert!(magnitude_difference(&[0.0]).is_nan());
    let st = column_stats(&[1.0, -100.0, 3.0, 0.0], 2);
    assert_eq!((st[0].mean, st[0].std), (2.0, 1.0));
    assert!((st[0].rho - 3f64.log10()).abs() < 1e-15);
    assert_eq!((st[1].mean, st[1].std, st[1].rho), (-50.0, 50.0, 0.0));
}

fn j2l(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_j2lambert"))
        .args(args)
        .output()
        .expect("binary runs")
}

fn temp_dir(tag: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("j2l-forms-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn a_tiny_sweep_prints_one_row_per_combination_and_marks_a_best() {
    let dir = temp_dir("sweep");
    let json = dir.join("sweep.json");
    let out = j2l(&[
        "train",
        "--body",
        "earth",
        "--count",
        "300",
        "--sweep",
        "layers=1",
        "width=4,8",
        "activation=tanh",
        "--epochs",
        "3",
        "--threads",
        "1",
        "--out",
        dir.join("models").to_str().unwrap(),
        "--sweep-json",
        json.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows: Vec<&str> = stdout
        .lines()
        .filter(|l| l.trim_start().starts_with("1 "))
        .collect();
    assert_eq!(rows.len(), 2, "{stdout}");
    assert!(rows.iter().any(|l| l.contains(" 4 ")) && rows.iter().any(|l| l.contains(" 8 ")));
    assert_eq!(stdout.matches("<- best").count(), 1, "{stdout}");
    assert!(
        stdout.contains("layers") && stdout.contains("train s"),
        "{stdout}"
    );
    // No model is written by a sweep.
    assert!(!dir.join("models").join("earth.json").exists());
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let r = j["rows"].as_array().unwrap();
    assert_eq!(r.len(), 2);
    assert!(
        r.iter()
            .all(|r| r["epochs"] == 3 && r["seconds"].as_f64().unwrap() >= 0.0)
    );
    let best = j["best"].as_u64().unwrap() as usize;
    let mse = |k: usize| r[k]["final_validation_mse"].as_f64().unwrap();
    assert!(mse(best) <= mse(1 - best));
    // Two runs at a time give the same numbers, in the same order.
    let json2 = dir.join("sweep2.json");
    let out = j2l(&[
        "train",
        "--body",
        "earth",
        "--count",
        "300",
        "--sweep",
        "layers=1",
        "width=4,8",
        "--epochs",
        "3",
        "--threads",
        "2",
        "--sweep-jobs",
        "2",
        "--sweep-json",
        json2.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let j2: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json2).unwrap()).unwrap();
    for k in 0..2 {
        assert_eq!(j2["rows"][k]["width"], r[k]["width"]);
        assert_eq!(
            j2["rows"][k]["final_validation_mse"],
            r[k]["final_validation_mse"]
        );
    }
    // A bad spec is an error naming the key.
    let out = j2l(&["train", "--body", "earth", "--sweep", "depth=2"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("depth"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_tiny_forms_run_writes_the_tables_and_the_training_curves() {
    let dir = temp_dir("cli");
    let json = dir.join("forms.json");
    let out = j2l(&[
        "forms",
        "--body",
        "jupiter",
        "--count",
        "300",
        "--seed",
        "3",
        "--train-epochs",
        "2",
        "--threads",
        "1",
        "--json",
        json.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for want in [
        "Table 2",
        "Table 3",
        "Fig. 3",
        "S_dv2-Sph (10 inputs)",
        "paper mean [14.95",
        "(The paper's Table 1.)",
    ] {
        assert!(stdout.contains(want), "missing {want:?} in\n{stdout}");
    }
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(j["count"], 300);
    assert_eq!(j["ranges"]["inc_max_rad"], 1.0);
    assert_eq!(j["ranges"]["tof_max_periods"], 1.0);
    let t2 = j["table2"].as_array().unwrap();
    assert_eq!(t2.len(), 16);
    assert_eq!(t2[0]["variable"], "r0-Car");
    assert_eq!(t2[0]["ours"]["rho"].as_array().unwrap().len(), 3);
    assert_eq!(t2[6]["paper"]["mean"].as_array().unwrap().len(), 6);
    let t3 = j["table3"].as_array().unwrap();
    let widths: Vec<usize> = t3
        .iter()
        .map(|f| f["pearson"][0].as_array().unwrap().len())
        .collect();
    assert_eq!(widths, [7, 7, 13, 7, 7, 10, 10, 10]);
    assert!(
        t3.iter()
            .all(|f| f["pearson"].as_array().unwrap().len() == 3)
    );
    let forms = j["training"]["forms"].as_array().unwrap();
    assert_eq!(forms.len(), 8);
    assert!(
        forms
            .iter()
            .all(|f| f["history"].as_array().unwrap().len() == 2)
    );
    assert!(
        forms
            .iter()
            .all(|f| f["velocity_error_km_s"]["median_km_s"].as_f64().unwrap() > 0.0)
    );
    let svg = std::fs::read_to_string(dir.join("forms.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.matches("<polyline").count() == 8);
    assert_eq!(j["svg"], dir.join("forms.svg").display().to_string());
    let _ = std::fs::remove_dir_all(&dir);
}
