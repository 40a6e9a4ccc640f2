//! `j2lambert bench`: the --revs forms, the cases (deterministic, tof in (N T, (N + 1) T),
//! v0 reaching rf), the statistics of a small run, and the command's JSON and CSV files.

use j2lambert::Body;
use j2lambert::bench::{self, BranchKind, Cases, Config, draw_cases, parse_revs};
use j2lambert::cli::thread_pool;
use j2lambert::dynamics::{PropagationOptions, State, propagate};
use j2lambert::learn::ranges::SampleRanges;
use j2lambert::solve::verify::verification_options;
use j2lambert::solve::{Method, SolveOptions};
use std::process::Command;

fn jupiter() -> Body {
    Body::builtin("jupiter").unwrap()
}

#[test]
fn revs_accepts_ranges_single_counts_and_lists() {
    assert_eq!(
        parse_revs("0..=10").unwrap(),
        (0..=10).collect::<Vec<u32>>()
    );
    assert_eq!(parse_revs("0..10").unwrap(), (0..10).collect::<Vec<u32>>());
    assert_eq!(parse_revs("2..=2").unwrap(), vec![2]);
    assert_eq!(parse_revs("3").unwrap(), vec![3]);
    assert_eq!(parse_revs("0,2,5").unwrap(), vec![0, 2, 5]);
    assert_eq!(parse_revs(" 0, 2 ,5 ").unwrap(), vec![0, 2, 5]);
    assert!(parse_revs("a").unwrap_err().contains("'a'"));
    assert!(parse_revs("5..2").unwrap_err().contains("empty"));
    assert!(parse_revs("3..3").unwrap_err().contains("empty"));
    assert!(parse_revs("0,,2").is_err());
    assert!(parse_revs("-1").is_err());
    assert!(parse_revs("1,1").unwrap_err().contains("twice"));
    assert!(parse_revs("").is_err());
}

#[test]
fn cases_are_deterministic_and_known_solutions() {
    let body = jupiter();
    let ranges = SampleRanges::default_for("jupiter");
    let revs = [0, 1, 4];
    let one = thread_pool(Some(1))
        .unwrap()
        .install(|| draw_cases(&body, &ranges, &revs, 3, 77));
    let two = thread_pool(Some(2))
        .unwrap()
        .install(|| draw_cases(&body, &ranges, &revs, 3, 77));
    assert_eq!(one.len(), 9);
    assert_eq!(one, two);
    // A case does not depend on which other revolution counts are drawn.
    let only4 = draw_cases(&body, &ranges, &[4], 3, 77);
    assert_eq!(&one[6..], &only4[..]);
    // Another seed gives other cases.
    let other = draw_cases(&body, &ranges, &revs, 3, 78);
    assert_ne!(one[0].leg.r0, other[0].leg.r0);
    for (i, c) in one.iter().enumerate() {
        let n = revs[i / 3];
        assert_eq!(c.leg.revs, n);
        let periods = c.leg.tof_s / c.period_s;
        assert!(
            periods > n as f64 && periods < n as f64 + 1.0,
            "tof/T = {periods} for N = {n}"
        );
        // rf is the reference integrator's arrival: the production propagator at the
        // verification's settings agrees to well under its bound.
        let opts = verification_options(&c.leg, 1e-3, &PropagationOptions::default());
        let end = propagate(&body, &State::new(c.leg.r0, c.v0_true), c.leg.tof_s, &opts).unwrap();
        let miss = (end.state.r - c.leg.rf).norm();
        assert!(miss < 1e-4, "miss {miss} km");
        assert!(c.leg.validate().is_ok());
        let hz = c.leg.r0.cross(&c.v0_true).z;
        assert_eq!(
            c.leg.direction,
            j2lambert::learn::samples::direction_of(&State::new(c.leg.r0, c.v0_true)),
            "h_z = {hz}"
        );
        let rp = c.leg.r0.norm() / body.radius_km;
        assert!(rp >= ranges.rp_min_r * (1.0 - 1e-9) && rp <= ranges.ra_max_r * (1.0 + 1e-9));
    }
}

#[test]
fn a_small_run_gives_a_row_per_method_and_n() {
    let config = Config {
        cases: Cases {
            body: jupiter(),
            ranges: SampleRanges::default_for("jupiter"),
            revs: vec![0, 2],
            cases_per_rev: 3,
            methods: vec![Method::Sn, Method::Hl],
            seed: 5,
            solve: SolveOptions::default(),
        },
        variants: bench::Variants::All,
    };
    let ticks = std::sync::atomic::AtomicUsize::new(0);
    let rows = bench::run(&config, None, &|| {
        ticks.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    });
    assert_eq!(ticks.into_inner(), 6);
    // N = 0 has one branch; N = 2 its truth branch and the other one.
    assert_eq!(rows.len(), 6);
    let keys: Vec<(u32, BranchKind, Method)> = rows
        .iter()
        .map(|r| (r.revs, r.branch_kind, r.method))
        .collect();
    use bench::BranchKind::{Other, Truth};
    assert_eq!(
        keys,
        vec![
            (0, Truth, Method::Sn),
            (0, Truth, Method::Hl),
            (2, Truth, Method::Sn),
            (2, Truth, Method::Hl),
            (2, Other, Method::Sn),
            (2, Other, Method::Hl)
        ]
    );
    for r in &rows {
        assert_eq!(r.cases, 3);
        assert_eq!(r.known_solution_ratio.is_some(), r.branch_kind == Truth);
        if let Some(k) = r.known_solution_ratio {
            assert!(k <= r.convergence_ratio);
        }
        assert!(r.convergence_ratio + r.impact_ratio + r.wrong_family_ratio <= 1.0 + 1e-12);
        assert!((0.0..=1.0).contains(&r.convergence_ratio));
        assert!(r.median_propagation_equivalents > 0.0);
        assert!(r.mean_propagation_equivalents > 0.0);
        assert!(r.mean_seconds > 0.0 && r.median_seconds > 0.0);
        assert!(r.p95_seconds >= r.median_seconds);
        assert!(r.mean_propagations >= 1.0);
        let over_sn = r.time_over_sn.unwrap();
        let over_hl = r.time_over_hl.unwrap();
        match r.method {
            Method::Sn => assert_eq!(over_sn, 1.0),
            Method::Hl => assert_eq!(over_hl, 1.0),
            _ => unreachable!(),
        }
        assert!(over_sn > 0.0 && over_hl > 0.0);
        // On the solves both converged: sn over itself is 1; the pairing needs a converged sn.
        match (r.method, r.time_over_sn_both_converged) {
            (Method::Sn, Some(x)) => assert_eq!(x, 1.0),
            (_, Some(x)) => assert!(x > 0.0 && x.is_finite()),
            (_, None) => assert!(r.convergence_ratio == 0.0 || r.method != Method::Sn),
        }
    }
    // Without sn there is no sn ratio.
    let rows = bench::run(
        &Config {
            cases: Cases {
                methods: vec![Method::Hl],
                revs: vec![0],
                cases_per_rev: 1,
                ..config.cases
            },
            ..config
        },
        None,
        &|| {},
    );
    assert_eq!(rows[0].time_over_sn, None);
    assert_eq!(rows[0].time_over_sn_both_converged, None);
    assert_eq!(rows[0].time_over_hl, Some(1.0));
}

#[test]
fn percentiles_and_medians() {
    let x = [5.0, 1.0, 3.0, 2.0, 4.0];
    assert_eq!(bench::median(&x), 3.0);
    assert_eq!(bench::median(&[1.0, 2.0]), 1.5);
    assert_eq!(bench::percentile(&x, 95.0), 5.0);
    assert_eq!(bench::percentile(&x, 20.0), 1.0);
    assert!(bench::median(&[]).is_nan());
}

fn j2l(args: &[&str], home: &std::path::Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_j2lambert"))
        .args(args)
        .env("J2LAMBERT_HOME", home)
        .output()
        .expect("binary runs")
}

fn temp_dir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("j2lambert-bench-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn cli_writes_json_and_csv() {
    let dir = temp_dir("cli");
    let home = dir.join("home");
    std::fs::create_dir_all(&home).unwrap();
    let (jf, cf) = (dir.join("out.json"), dir.join("out.csv"));
    let out = j2l(
        &[
            "bench",
            "--cases-per-rev",
            "2",
            "--revs",
            "0,1",
            "--methods",
            "sn,hl",
            "--json",
            jf.to_str().unwrap(),
            "--csv",
            cf.to_str().unwrap(),
        ],
        &home,
    );
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("Yang et al. 2022 (MATLAB, i7 4.2 GHz)"));
    assert!(text.contains("median s") && text.contains(" hl "));

    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&jf).unwrap()).unwrap();
    assert!(j["machine"]["cores"].as_u64().unwrap() >= 1);
    assert!(j["machine"].get("cpu").is_some());
    assert_eq!(j["paper"]["sn_seconds_0rev"].as_f64(), Some(0.051));
    assert_eq!(j["paper"]["hl_seconds_0rev"].as_f64(), Some(0.329));
    let rows = j["rows"].as_array().unwrap();
    // N = 0: truth; N = 1: truth and the other branch; two methods each.
    assert_eq!(rows.len(), 6);
    let keys = [
        "method",
        "revs",
        "branch_kind",
        "cases",
        "convergence_ratio",
        "known_solution_ratio",
        "impact_ratio",
        "wrong_family_ratio",
        "impact_time_share",
        "mean_iterations",
        "mean_propagations",
        "mean_seconds",
        "median_seconds",
        "p95_seconds",
        "seconds_per_iteration",
        "median_propagation_equivalents",
        "mean_propagation_equivalents",
        "time_over_sn",
        "time_over_hl",
        "time_over_sn_both_converged",
    ];
    for r in rows {
        for k in keys {
            assert!(r.get(k).is_some(), "row lacks {k}: {r}");
        }
        assert_eq!(r["cases"].as_u64(), Some(2));
        assert!(["sn", "hl"].contains(&r["method"].as_str().unwrap()));
    }
    assert_eq!(rows[0]["method"], "sn");
    assert_eq!(rows[0]["revs"], 0);
    assert_eq!(rows[0]["time_over_sn"].as_f64(), Some(1.0));

    let csv = std::fs::read_to_string(&cf).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 1 + rows.len());
    assert_eq!(lines[0].split(',').collect::<Vec<_>>(), keys);
    assert!(lines[1].starts_with("sn,0,truth,2,"));
    assert!(lines.iter().all(|l| l.split(',').count() == keys.len()));
    // No temporary files left beside the outputs.
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.contains(".tmp")), "{names:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn cli_errors_name_the_flag_and_value() {
    let dir = temp_dir("err");
    let err = |args: &[&str]| {
        let out = j2l(args, &dir);
        // Bad arguments: exit status 2, whether clap or the command finds them.
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        String::from_utf8(out.stderr).unwrap()
    };
    let e = err(&["bench", "--methods", "sn,xx"]);
    assert!(e.contains("--methods") && e.contains("xx"), "{e}");
    let e = err(&["bench", "--revs", "5..2"]);
    assert!(e.contains("--revs") && e.contains("5..2"), "{e}");
    let missing = dir.join("no-such-folder").join("out.json");
    let e = err(&[
        "bench",
        "--cases-per-rev",
        "1",
        "--revs",
        "0",
        "--json",
        missing.to_str().unwrap(),
    ]);
    assert!(e.contains("--json") && e.contains("no-such-folder"), "{e}");
    let e = err(&["bench", "--cases-per-rev", "0"]);
    assert!(e.contains("--cases-per-rev"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn monte_carlo_totals_are_prefix_sums_with_the_fixed_cost_added() {
    use j2lambert::bench::monte_carlo::{Study, break_even, fixed_cost_seconds, monte_carlo};
    let body = Body::builtin("jupiter").unwrap();
    let lib = j2lambert::learn::library::ModelLibrary::builtin();
    let model = lib.get("jupiter").map(|e| &e.guess);
    let ranges = model.unwrap().ranges.clone();
    let methods = [Method::Fast, Method::Sn];
    let study = Study {
        body: &body,
        ranges: &ranges,
        counts: &[3, 6],
        methods: &methods,
        seed: 9,
        solve: &SolveOptions::default(),
        model,
    };
    let rows = monte_carlo(&study, &|| {});
    assert_eq!(rows.len(), 4);
    let get = |m, k| rows.iter().find(|r| r.method == m && r.legs == k).unwrap();
    for m in methods {
        assert!(get(m, 6).solve_seconds >= get(m, 3).solve_seconds);
        assert!(get(m, 6).converged >= get(m, 3).converged && get(m, 6).converged <= 6);
        let r = get(m, 6);
        assert!((r.total_seconds - r.solve_seconds - r.fixed_seconds).abs() < 1e-12);
    }
    assert_eq!(get(Method::Sn, 6).fixed_seconds, 0.0);
    let fixed = fixed_cost_seconds(Method::Fast, model).expect("the shipped model records both");
    assert!(fixed > 0.0 && get(Method::Fast, 3).fixed_seconds == fixed);
    // A method is never "breaking even" with itself.
    assert_eq!(break_even(&rows, Method::Sn, Method::Sn), None);
}

#[test]
fn stress_legs_lie_exactly_at_180_and_360_deg_with_known_solutions() {
    use j2lambert::bench::stress::{KNOWN_MISS_KM, StressAngle, stress_case_at};
    let body = jupiter();
    let ranges = SampleRanges::default_for("jupiter");
    for angle in StressAngle::ALL {
        for n in [0, 1] {
            for k in 0..3 {
                let s = stress_case_at(&body, &ranges, angle, n, 11, k);
                // Deterministic, and apart from the per-N cases of the same (N, k).
                assert_eq!(s, stress_case_at(&body, &ranges, angle, n, 11, k));
                assert_ne!(
                    s.case.leg.r0,
                    bench::case_at(&body, &ranges, n, 11, k).leg.r0
                );
                let leg = &s.case.leg;
                assert_eq!(s.angle, angle);
                assert_eq!(leg.revs, n);
                assert!(leg.validate().is_ok());
                let theta = leg.r0.cross(&leg.rf).norm().atan2(leg.r0.dot(&leg.rf));
                let want = match angle {
                    StressAngle::Deg180 => std::f64::consts::PI,
                    StressAngle::Deg360 => 0.0,
                };
                assert!(
                    (theta - want).abs() < 1e-9,
                    "{angle:?} N {n} k {k}: angle {theta} rad"
                );
                // The normal is the known solution's unit angular momentum.
                let normal = leg.normal.expect("stress legs carry the normal");
                let h = leg.r0.cross(&s.case.v0_true);
                assert!((normal - h / h.norm()).norm() < 1e-12);
                // tof: half a turn or a whole turn beyond N periods (J2 shifts it a little).
                let periods = leg.tof_s / s.case.period_s - n as f64;
                assert!(periods > 0.0 && periods < 1.1, "tof / T - N = {periods}");
                if angle == StressAngle::Deg360 {
                    assert!((periods - 1.0).abs() < 0.05, "tof / T - N = {periods}");
                }
                let end = propagate(
                    &body,
                    &State::new(leg.r0, s.case.v0_true),
                    leg.tof_s,
                    &PropagationOptions::default(),
                )
                .unwrap();
                let miss = (end.state.r - leg.rf).norm();
                assert!(
                    miss < 10.0 * KNOWN_MISS_KM,
                    "known solution misses by {miss} km"
                );
            }
        }
    }
}

#[test]
fn a_small_stress_run_gives_a_row_per_angle_n_and_method() {
    use j2lambert::bench::Cases;
    use j2lambert::bench::stress::{StressAngle, run_cases, summarize_stress};
    let lib = j2lambert::learn::library::ModelLibrary::builtin();
    let model = lib.get("jupiter").map(|e| &e.guess);
    let config = Cases {
        body: jupiter(),
        ranges: model.unwrap().ranges.clone(),
        revs: vec![0, 1],
        cases_per_rev: 3,
        methods: Method::ALL.to_vec(),
        seed: 3,
        solve: SolveOptions::default(),
    };
    let ticks = std::sync::atomic::AtomicUsize::new(0);
    let results = run_cases(&config, model, &|| {
        ticks.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    });
    assert_eq!(ticks.into_inner(), 12);
    assert_eq!(results.len(), 12);
    for r in &results {
        for o in &r.result.outcomes {
            if o.converged {
                assert!(
                    o.miss_km < config.solve.tol_km,
                    "{:?} {} converged with miss {} km",
                    r.angle,
                    o.method,
                    o.miss_km
                );
            }
        }
    }
    let rows = summarize_stress(&results, &config.revs, &config.methods);
    assert_eq!(rows.len(), 2 * 2 * 4);
    let mut i = 0;
    for angle in StressAngle::ALL {
        for n in [0, 1] {
            for &m in Method::ALL {
                let r = &rows[i];
                i += 1;
                assert_eq!(
                    (r.angle_deg, r.row.revs, r.row.method),
                    (angle.degrees(), n, m)
                );
                assert_eq!(r.row.cases, 3);
                assert!((0.0..=1.0).contains(&r.row.convergence_ratio));
                assert!(r.known_solution_ratio <= r.row.convergence_ratio);
                assert!(r.impact_ratio <= r.row.convergence_ratio);
                assert!(r.row.mean_seconds > 0.0 && r.row.median_propagation_equivalents > 0.0);
                assert!(r.row.mean_propagations >= 1.0);
            }
        }
    }
    // sn converges on every 180 deg leg of this run (the known solution is near its start).
    for r in rows
        .iter()
        .filter(|r| r.angle_deg == 180 && r.row.method == Method::Sn)
    {
        assert_eq!(r.row.convergence_ratio, 1.0, "{r:?}");
        assert_eq!(r.known_solution_ratio, 1.0, "{r:?}");
    }
}

#[test]
fn cli_stress_writes_stress_rows_to_json_and_csv() {
    use j2lambert::cli::bench::STRESS_CSV_COLUMNS;
    let dir = temp_dir("stress");
    let home = dir.join("home");
    std::fs::create_dir_all(&home).unwrap();
    let (jf, cf) = (dir.join("s.json"), dir.join("s.csv"));
    let out = j2l(
        &[
            "bench",
            "--stress",
            "--cases-per-rev",
            "2",
            "--revs",
            "0,1",
            "--methods",
            "sn,hl",
            "--json",
            jf.to_str().unwrap(),
            "--csv",
            cf.to_str().unwrap(),
        ],
        &home,
    );
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("the paper's DNN (not measured here)"),
        "{text}"
    );
    assert!(
        text.contains("0.024 s") && text.contains("0.029 s"),
        "{text}"
    );
    assert!(text.contains("angle") && text.contains("known"), "{text}");

    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&jf).unwrap()).unwrap();
    assert!(
        j.get("rows").is_none(),
        "the per-N rows are not run with --stress"
    );
    assert_eq!(
        j["paper_stress"]["seconds_180deg_0rev"].as_f64(),
        Some(0.024)
    );
    assert_eq!(
        j["paper_stress"]["seconds_360deg_0rev"].as_f64(),
        Some(0.029)
    );
    assert_eq!(j["stress"]["cases_per_rev"].as_u64(), Some(2));
    let rows = j["stress_rows"].as_array().unwrap();
    assert_eq!(rows.len(), 2 * 2 * 2);
    for r in rows {
        for k in STRESS_CSV_COLUMNS {
            assert!(r.get(*k).is_some(), "stress row lacks {k}: {r}");
        }
        assert!([180, 360].contains(&r["angle_deg"].as_u64().unwrap()));
        assert_eq!(r["cases"].as_u64(), Some(2));
    }
    let angles: Vec<u64> = rows
        .iter()
        .map(|r| r["angle_deg"].as_u64().unwrap())
        .collect();
    assert_eq!(angles, [180, 180, 180, 180, 360, 360, 360, 360]);

    let csv = std::fs::read_to_string(&cf).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 1 + rows.len());
    assert_eq!(lines[0].split(',').collect::<Vec<_>>(), STRESS_CSV_COLUMNS);
    assert!(lines[1].starts_with("180,sn,0,2,"));
    assert!(
        lines
            .iter()
            .all(|l| l.split(',').count() == STRESS_CSV_COLUMNS.len())
    );

    // --stress and --monte-carlo do not go together.
    let out = j2l(&["bench", "--stress", "--monte-carlo", "10"], &home);
    assert!(!out.status.success());
    let e = String::from_utf8(out.stderr).unwrap();
    assert!(e.contains("--stress") && e.contains("--monte-carlo"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `time_over_sn_both_converged` pairs each solve with sn's on the same case and branch and
/// counts only the pairs both converged; `time_over_sn` is over every solve.
#[test]
fn the_both_converged_ratio_pairs_solves_of_the_same_case() {
    use j2lambert::bench::{BranchKind, CaseResult, Outcome, summarize};
    use j2lambert::solve::Status;
    let outcome = |method, converged, seconds| Outcome {
        method,
        converged,
        iterations: 3,
        propagations: 4,
        seconds,
        miss_km: if converged { 1e-4 } else { 10.0 },
        v0_error_km_s: 0.0,
        impact: false,
        kind: BranchKind::Truth,
        status: if converged {
            Status::Converged
        } else {
            Status::NotConverged
        },
    };
    let case = |fast: (bool, f64), sn: (bool, f64)| CaseResult {
        revs: 1,
        propagation_seconds: 0.5,
        outcomes: vec![
            outcome(Method::Fast, fast.0, fast.1),
            outcome(Method::Sn, sn.0, sn.1),
        ],
    };
    let results = [
        case((true, 1.0), (true, 4.0)),
        // sn failed here: not a pair.
        case((true, 10.0), (false, 8.0)),
        // fast failed here: not a pair either.
        case((false, 7.0), (true, 2.0)),
    ];
    let rows = summarize(&results, &[1], &[Method::Fast, Method::Sn]);
    let fast = rows.iter().find(|r| r.method == Method::Fast).unwrap();
    let sn = rows.iter().find(|r| r.method == Method::Sn).unwrap();
    assert_eq!(fast.time_over_sn_both_converged, Some(0.25));
    assert_eq!(sn.time_over_sn_both_converged, Some(1.0));
    assert!((fast.time_over_sn.unwrap() - 18.0 / 14.0).abs() < 1e-12);
}
