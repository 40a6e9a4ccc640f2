//! `scan` and `export`: a small scan's cells against individual solves, the statuses of
//! failed cells in the CSV, the SVG's labels, the OEM read back by a reader written here,
//! and the bad-input errors (exit status 2).

use j2lambert::kepler::Branch;
use j2lambert::learn::library::ModelLibrary;
use j2lambert::scan::{CellStatus, ScanGrid, ScanProblem, scan};
use j2lambert::scenario::Scenario;
use j2lambert::solve::{Leg, Method, solve_with_model};
use j2lambert::{Vector3, dynamics};
use std::collections::HashMap;
use std::process::{Command, Output};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// The Jovian tour these tests were written against (its leg 2: Europa to Io, 2 revolutions),
/// kept as a fixture when the shipped tour became a gravity-assist tour.
const FIXTURE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/jovian-legs.toml");

fn j2l(home: &std::path::Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_j2lambert"))
        .args(args)
        .current_dir(home)
        .env("J2LAMBERT_HOME", home)
        .output()
        .expect("binary runs")
}

fn text(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).to_string() + &String::from_utf8_lossy(&o.stderr)
}

fn jovian() -> (Scenario, j2lambert::scenario::plan::Plan) {
    let loaded = Scenario::parse(include_str!("data/jovian-legs.toml"), "jovian-legs").unwrap();
    let plan = loaded.plan().unwrap();
    (loaded.scenario, plan)
}

/// Reads a CSV into rows of header -> value (the csv crate's reader, not the writer's code).
fn read_csv(path: &std::path::Path) -> Vec<HashMap<String, String>> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
    r.records()
        .map(|rec| {
            let rec = rec.unwrap();
            header
                .iter()
                .cloned()
                .zip(rec.iter().map(str::to_string))
                .collect()
        })
        .collect()
}

#[test]
fn a_small_scan_matches_individual_solves() {
    let (sc, plan) = jovian();
    let library = ModelLibrary::builtin();
    // Leg 2: Europa to Io, 2 revolutions, both branches.
    let problem = ScanProblem::from_plan(&sc, &plan, 1, &library).unwrap();
    let p = plan.legs[1].as_ref().unwrap();
    let t0 = p.depart_tdb_s;
    let grid = ScanGrid {
        depart_tdb_s: vec![t0 - 3600.0, t0, t0 + 3600.0],
        tof_s: vec![p.tof_s - 7200.0, p.tof_s, p.tof_s + 7200.0],
        variants: vec![(2, Branch::Left), (2, Branch::Right)],
    };
    let model = library.get("jupiter").map(|e| &e.guess);
    let cells = scan(&problem, &grid, model, &AtomicBool::new(false), &|_| {});
    assert_eq!(cells.len(), 9);
    let europa = plan.moons.iter().find(|m| m.name == "Europa").unwrap();
    let io = plan.moons.iter().find(|m| m.name == "Io").unwrap();
    let mut converged = 0;
    for c in &cells {
        assert_eq!(
            (c.depart_tdb_s, c.tof_s),
            (grid.depart_tdb_s[c.depart_index], grid.tof_s[c.tof_index])
        );
        let (r0, v_europa) = europa.state_at(c.depart_tdb_s - europa.epoch_tdb_s);
        let (rf, v_io) = io.state_at(c.depart_tdb_s + c.tof_s - io.epoch_tdb_s);
        for v in &c.variants {
            let mut leg = Leg::new(plan.body.clone(), r0, rf, c.tof_s, v.revs, v.branch);
            leg.normal = Some(r0.cross(&v_europa));
            let s = solve_with_model(&leg, Method::Fast, &plan.options, model).unwrap();
            assert_eq!(v.converged, s.converged, "{c:?}");
            assert_eq!(v.status, CellStatus::from(s.status));
            assert_eq!(v.miss_km, Some(s.miss_km));
            match &v.j2 {
                Some(j) => {
                    converged += 1;
                    assert_eq!(Vector3::from(j.v0_km_s), s.v0);
                    let vinf = (s.v0 - v_europa).norm();
                    assert!((j.v_inf_departure_km_s.unwrap() - vinf).abs() < 1e-12);
                    let vinf = (s.vf - v_io).norm();
                    assert!((j.v_inf_arrival_km_s.unwrap() - vinf).abs() < 1e-12);
                    assert!(
                        (j.dv_total_km_s.unwrap() - (s.v0 - v_europa).norm() - vinf).abs() < 1e-12
                    );
                }
                None => assert!(!s.converged),
            }
        }
        // The cell's value is its usable variant of least Δv.
        let best = c
            .best_variant()
            .map(|v| v.j2.as_ref().unwrap().dv_total_km_s.unwrap());
        let least = c
            .variants
            .iter()
            .filter(|v| v.usable())
            .map(|v| v.j2.as_ref().unwrap().dv_total_km_s.unwrap())
            .fold(None, |a: Option<f64>, x| Some(a.map_or(x, |a| a.min(x))));
        assert_eq!(best, least);
    }
    assert!(converged >= 9, "{converged} converged variants");
}

#[test]
fn a_cancelled_scan_keeps_the_cells_it_solved() {
    let (sc, plan) = jovian();
    let library = ModelLibrary::builtin();
    let problem = ScanProblem::from_plan(&sc, &plan, 0, &library).unwrap();
    let t0 = plan.legs[0].as_ref().unwrap().depart_tdb_s;
    let grid = ScanGrid {
        depart_tdb_s: (0..10).map(|k| t0 + 3600.0 * k as f64).collect(),
        tof_s: (0..10).map(|k| 2.0e5 + 3600.0 * k as f64).collect(),
        variants: vec![(0, Branch::Single)],
    };
    let cancel = AtomicBool::new(false);
    let done = AtomicUsize::new(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let cells = pool.install(|| {
        scan(&problem, &grid, None, &cancel, &|_| {
            if done.fetch_add(1, Ordering::Relaxed) == 4 {
                cancel.store(true, Ordering::Relaxed);
            }
        })
    });
    assert_eq!(cells.len(), 5);
    assert!(
        cells
            .windows(2)
            .all(|w| (w[0].depart_index, w[0].tof_index) < (w[1].depart_index, w[1].tof_index))
    );
}

#[test]
fn failed_cells_are_shown_by_status_in_the_csv() {
    let home = tempfile::tempdir().unwrap();
    let csv_path = home.path().join("scan.csv");
    let json_path = home.path().join("scan.json");
    // Earth leg 2: the N = 1 right and N = 2 arcs pass through the Earth; at the shortest
    // tofs no 2-revolution transfer fits.
    let out = j2l(
        home.path(),
        &[
            "scan",
            "earth-rendezvous",
            "--leg",
            "2",
            "--depart",
            "0 min..20 min/10 min",
            "--tof",
            "1.5h..3.6h/1.05h",
            "--revs",
            "0..=2",
            "--csv",
            csv_path.to_str().unwrap(),
            "--json",
            json_path.to_str().unwrap(),
        ],
    );
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    let rows = read_csv(&csv_path);
    assert_eq!(rows.len(), 3 * 3 * 5, "rows: cells x variants");
    let mut seen: HashMap<String, usize> = HashMap::new();
    for r in &rows {
        *seen.entry(r["status"].clone()).or_default() += 1;
        assert_eq!(r["leg"], "2");
        assert_eq!(r["name"], "Phasing rendezvous, up to 2 revolutions");
        if r["status"] != "converged" {
            // No velocity, no Δv and never the cell's value on a failed row.
            for k in [
                "v0_x_km_s",
                "vf_z_km_s",
                "dv_total_km_s",
                "v_inf_departure_km_s",
            ] {
                assert_eq!(r[k], "", "{k} on {r:?}");
            }
            assert_eq!(r["best"], "false");
        } else {
            assert!(r["v0_x_km_s"].parse::<f64>().is_ok());
            assert!(r["dv_total_km_s"].parse::<f64>().unwrap() > 0.0);
        }
        assert!(r["time_ms"].parse::<f64>().is_ok());
    }
    assert!(seen.get("impact").copied().unwrap_or(0) > 0, "{seen:?}");
    assert!(
        seen.get("no_transfer").copied().unwrap_or(0) > 0,
        "{seen:?}"
    );
    assert!(seen.get("converged").copied().unwrap_or(0) > 0, "{seen:?}");
    // One best row per cell that has a converged variant.
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json_path).unwrap()).unwrap();
    let with_value = j["cells"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| !c["best"].is_null())
        .count();
    assert_eq!(
        rows.iter().filter(|r| r["best"] == "true").count(),
        with_value
    );
    assert_eq!(j["cells_solved"], 9);
    assert_eq!(j["interrupted"], false);
}

#[test]
fn the_svg_heat_map_has_its_axes_and_colour_bar() {
    let home = tempfile::tempdir().unwrap();
    let svg = home.path().join("map.svg");
    let diff = home.path().join("diff.svg");
    let out = j2l(
        home.path(),
        &[
            "scan",
            FIXTURE,
            "--leg",
            "1",
            "--depart",
            "2031-07-01T00:00:00Z..2031-07-03T00:00:00Z/12h",
            "--tof",
            "2d..3.5d/12h",
            "--kepler",
            "--svg",
            svg.to_str().unwrap(),
            "--svg-diff",
            diff.to_str().unwrap(),
            "--quantity",
            "vinf_arr",
        ],
    );
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    let t = text(&out);
    assert!(
        t.contains("best 10 cells by vinf_arr") && t.contains("2031-07-0"),
        "{t}"
    );
    let s = std::fs::read_to_string(&svg).unwrap();
    assert!(s.starts_with("<svg"), "{}", &s[..100]);
    for label in [
        "departure date (UTC)",
        "time of flight, days",
        "v∞ at arrival, km/s",
        "2031-07-01 00:00",
        "impact (hatched)",
    ] {
        assert!(s.contains(label), "{label} missing");
    }
    let d = std::fs::read_to_string(&diff).unwrap();
    assert!(d.contains("Δv J2 − Keplerian, km/s"));
}

/// An OEM epoch `YYYY-MM-DDThh:mm:ss.fff...` as seconds past 2000-01-01T00:00:00 of its
/// own time scale (days from the civil calendar, no leap seconds: the file says TDB).
fn epoch_s(t: &str) -> f64 {
    let (date, time) = t.split_once('T').unwrap();
    let d: Vec<i64> = date.split('-').map(|x| x.parse().unwrap()).collect();
    let (y, m, day) = (d[0], d[1], d[2]);
    let (y2, m2) = if m <= 2 { (y - 1, m + 9) } else { (y, m - 3) };
    let days = 365 * y2 + y2 / 4 - y2 / 100 + y2 / 400 + (153 * m2 + 2) / 5 + day - 730_426;
    let hms: Vec<f64> = time.split(':').map(|x| x.parse().unwrap()).collect();
    days as f64 * 86400.0 + hms[0] * 3600.0 + hms[1] * 60.0 + hms[2]
}

struct Segment {
    meta: HashMap<String, String>,
    states: Vec<(f64, [f64; 6])>,
}

/// A minimal OEM 2.0 KVN reader: header keys, then META_START..META_STOP blocks each followed
/// by data lines (epoch and six numbers); COMMENT lines and blank lines skipped.
fn read_oem(text: &str) -> (HashMap<String, String>, Vec<Segment>) {
    let mut header = HashMap::new();
    let mut segments: Vec<Segment> = Vec::new();
    let mut in_meta = false;
    for line in text.lines().map(str::trim) {
        if line.is_empty() || line.starts_with("COMMENT") {
            continue;
        }
        if line == "META_START" {
            in_meta = true;
            segments.push(Segment {
                meta: HashMap::new(),
                states: Vec::new(),
            });
            continue;
        }
        if line == "META_STOP" {
            in_meta = false;
            continue;
        }
        if let Some((k, v)) = line.split_once('=') {
            let (k, v) = (k.trim().to_string(), v.trim().to_string());
            match segments.last_mut() {
                Some(s) if in_meta => s.meta.insert(k, v),
                None => header.insert(k, v),
                Some(_) => panic!("a keyword in the data section: {line}"),
            };
            continue;
        }
        let f: Vec<&str> = line.split_whitespace().collect();
        assert_eq!(f.len(), 7, "data line {line}");
        let mut x = [0.0; 6];
        for (k, v) in f[1..].iter().enumerate() {
            x[k] = v.parse().unwrap();
        }
        segments
            .last_mut()
            .expect("data after META")
            .states
            .push((epoch_s(f[0]), x));
    }
    (header, segments)
}

#[test]
fn the_oem_of_the_tour_reads_back_and_its_ends_are_the_legs() {
    let home = tempfile::tempdir().unwrap();
    let oem = home.path().join("tour.oem");
    let eph = home.path().join("tour.csv");
    let run_csv = home.path().join("run.csv");
    let out = j2l(
        home.path(),
        &["run", "jovian-tour", "--csv", run_csv.to_str().unwrap()],
    );
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    let out = j2l(
        home.path(),
        &[
            "export",
            "jovian-tour",
            "--tour",
            "--oem",
            oem.to_str().unwrap(),
            "--csv",
            eph.to_str().unwrap(),
            "--step",
            "30 min",
        ],
    );
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    let (header, segments) = read_oem(&std::fs::read_to_string(&oem).unwrap());
    assert_eq!(header["CCSDS_OEM_VERS"], "2.0");
    assert_eq!(header["ORIGINATOR"], "j2lambert");
    assert!(header["CREATION_DATE"].starts_with("20"));
    assert_eq!(segments.len(), 4);
    let best: Vec<HashMap<String, String>> = read_csv(&run_csv)
        .into_iter()
        .filter(|r| r["best"] == "true")
        .collect();
    assert_eq!(best.len(), 4);
    let to_icrf = j2lambert::scenario::moons::body_to_icrf("jupiter").unwrap();
    let body = j2lambert::Body::builtin("jupiter").unwrap();
    let vec = |r: &HashMap<String, String>, k: &str| {
        Vector3::new(
            r[&format!("{k}_x_km{}", if k.starts_with('v') { "_s" } else { "" })]
                .parse()
                .unwrap(),
            r[&format!("{k}_y_km{}", if k.starts_with('v') { "_s" } else { "" })]
                .parse()
                .unwrap(),
            r[&format!("{k}_z_km{}", if k.starts_with('v') { "_s" } else { "" })]
                .parse()
                .unwrap(),
        )
    };
    for (seg, leg) in segments.iter().zip(&best) {
        for k in [
            "OBJECT_NAME",
            "OBJECT_ID",
            "CENTER_NAME",
            "REF_FRAME",
            "TIME_SYSTEM",
            "START_TIME",
            "STOP_TIME",
        ] {
            assert!(seg.meta.contains_key(k), "{k}");
        }
        assert_eq!(seg.meta["CENTER_NAME"], "JUPITER");
        assert_eq!(seg.meta["REF_FRAME"], "ICRF");
        assert_eq!(seg.meta["TIME_SYSTEM"], "TDB");
        let (first, last) = (&seg.states[0], &seg.states[seg.states.len() - 1]);
        assert_eq!(first.0, epoch_s(&seg.meta["START_TIME"]));
        assert_eq!(last.0, epoch_s(&seg.meta["STOP_TIME"]));
        // A uniform 30-minute step, the last interval ending at the arrival.
        for w in seg.states[..seg.states.len() - 1].windows(2) {
            assert!((w[1].0 - w[0].0 - 1800.0).abs() < 1e-6);
        }
        let tof: f64 = leg["tof_s"].parse().unwrap();
        assert!((last.0 - first.0 - tof).abs() < 1e-6);
        let (r0, rf, v0) = (vec(leg, "r0"), vec(leg, "rf"), vec(leg, "v0"));
        let state = |s: &(f64, [f64; 6])| {
            (
                to_icrf.transpose() * Vector3::new(s.1[0], s.1[1], s.1[2]),
                to_icrf.transpose() * Vector3::new(s.1[3], s.1[4], s.1[5]),
            )
        };
        let (r_first, v_first) = state(first);
        let (r_last, _) = state(last);
        assert!((r_first - r0).norm() < 1e-5, "{}", (r_first - r0).norm());
        assert!((v_first - v0).norm() < 1e-8);
        assert!(
            (r_last - rf).norm() < 1e-3,
            "arrival {} km from rf",
            (r_last - rf).norm()
        );
        // A state in the middle against a propagation of its own from the ends' r0, v0.
        let mid = &seg.states[seg.states.len() / 2];
        let opts = dynamics::PropagationOptions {
            rel_tol: 1e-13,
            abs_tol: 1e-13,
            ..Default::default()
        };
        let p = dynamics::propagate(&body, &dynamics::State::new(r0, v0), mid.0 - first.0, &opts)
            .unwrap();
        let (r_mid, _) = state(mid);
        assert!(
            (r_mid - p.state.r).norm() < 1e-5,
            "{}",
            (r_mid - p.state.r).norm()
        );
        // The round trip: every state read back is the solver's arc (the export's own sampling
        // of the verified v0) to 1e-6 km and 1e-9 km/s (the file prints 1e-7 km, 1e-10 km/s).
        let times = j2lambert::export::sample_times(tof, 1800.0).unwrap();
        assert_eq!(times.len(), seg.states.len());
        let arc_opts = dynamics::PropagationOptions {
            rel_tol: j2lambert::export::EXPORT_TOLERANCE,
            abs_tol: j2lambert::export::EXPORT_TOLERANCE,
            ..Default::default()
        };
        let arc = dynamics::sample_trajectory_at(
            &body,
            &dynamics::State::new(r0, v0),
            tof,
            &times,
            &arc_opts,
        )
        .unwrap();
        for (read, (_, want)) in seg.states.iter().zip(&arc) {
            let (r, v) = state(read);
            assert!(
                (r - want.r).norm() < 1e-6,
                "state off by {} km",
                (r - want.r).norm()
            );
            assert!(
                (v - want.v).norm() < 1e-9,
                "velocity off by {} km/s",
                (v - want.v).norm()
            );
        }
    }
    // The CSV ephemeris: the same states in the body frame, with UTC dates.
    let rows = read_csv(&eph);
    assert_eq!(
        rows.len(),
        segments.iter().map(|s| s.states.len()).sum::<usize>()
    );
    assert!(rows[0]["epoch_utc"].ends_with('Z'));
    let r = Vector3::new(
        rows[0]["x_km"].parse().unwrap(),
        rows[0]["y_km"].parse().unwrap(),
        rows[0]["z_km"].parse::<f64>().unwrap(),
    );
    assert!((r - vec(&best[0], "r0")).norm() < 1e-9);
}

#[test]
fn bad_input_is_a_named_error_with_exit_status_2() {
    let home = tempfile::tempdir().unwrap();
    let missing = home.path().join("no/such/dir/x.svg");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec![
                "scan",
                FIXTURE,
                "--leg",
                "1",
                "--depart",
                "0d",
                "--tof",
                "3d..8d/0h",
            ],
            "--tof '3d..8d/0h'",
        ),
        (
            vec![
                "scan",
                FIXTURE,
                "--leg",
                "1",
                "--depart",
                "0d",
                "--tof",
                "8d..3d/1h",
            ],
            "ends before it starts",
        ),
        (
            vec![
                "scan",
                FIXTURE,
                "--leg",
                "1",
                "--depart",
                "2031-02-30..2031-03-02/1d",
                "--tof",
                "3d",
            ],
            "--depart",
        ),
        (
            vec![
                "scan", FIXTURE, "--leg", "0", "--depart", "0d", "--tof", "3d",
            ],
            "--leg 0",
        ),
        (
            vec![
                "scan", FIXTURE, "--leg", "9", "--depart", "0d", "--tof", "3d",
            ],
            "numbered 1 to 4",
        ),
        (
            vec!["scan", FIXTURE, "--depart", "0d", "--tof", "3d"],
            "--leg K",
        ),
        (
            vec![
                "scan",
                FIXTURE,
                "--leg",
                "1",
                "--depart",
                "0d",
                "--tof",
                "3d",
                "--quantity",
                "nope",
            ],
            "--quantity",
        ),
        (
            vec![
                "scan",
                FIXTURE,
                "--leg",
                "1",
                "--depart",
                "0d",
                "--tof",
                "3d",
                "--quantity",
                "dv_diff",
            ],
            "needs --kepler",
        ),
        (
            vec![
                "scan", FIXTURE, "--leg", "1", "--depart", "0d", "--tof", "3d", "--revs", "0..=40",
            ],
            "--revs",
        ),
        (
            vec![
                "scan",
                FIXTURE,
                "--leg",
                "1",
                "--depart",
                "0d",
                "--tof",
                "3d",
                "--branches",
                "up",
            ],
            "--branches",
        ),
        (
            vec![
                "scan",
                FIXTURE,
                "--leg",
                "1",
                "--depart",
                "0d..1000d/1h",
                "--tof",
                "1d..2d/1min",
            ],
            "--force",
        ),
        (
            vec![
                "scan", "--body", "jupiter", "--from", "Titan", "--to", "Io", "--depart", "0d",
                "--tof", "3d",
            ],
            "--from 'Titan'",
        ),
        (vec!["scan", "--depart", "0d", "--tof", "3d"], "--body"),
        (
            vec![
                "scan",
                FIXTURE,
                "--leg",
                "1",
                "--depart",
                "0d",
                "--tof",
                "3d",
                "--svg",
                missing.to_str().unwrap(),
            ],
            "--svg",
        ),
        (
            vec![
                "export", FIXTURE, "--leg", "1", "--oem", "x.oem", "--step", "0s",
            ],
            "--step",
        ),
        (
            vec!["export", FIXTURE, "--leg", "7", "--oem", "x.oem"],
            "--leg 7",
        ),
        (
            vec![
                "export",
                FIXTURE,
                "--leg",
                "2",
                "--variant",
                "2X",
                "--oem",
                "x.oem",
            ],
            "--variant",
        ),
        (
            vec![
                "export",
                FIXTURE,
                "--leg",
                "2",
                "--variant",
                "5L",
                "--oem",
                "x.oem",
            ],
            "2L, 2R",
        ),
        (vec!["export", FIXTURE, "--leg", "1"], "--oem"),
        (
            vec![
                "export",
                FIXTURE,
                "--tour",
                "--oem",
                missing.to_str().unwrap(),
            ],
            "--oem",
        ),
    ];
    for (args, want) in cases {
        let out = j2l(home.path(), &args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", text(&out));
        assert!(
            err.starts_with("error: ") && err.contains(want),
            "{args:?}: {err}"
        );
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
    assert!(!home.path().join("x.oem").exists());
}

/// The quantities the TUI's Scan view cycles, read from a real scan of a leg that ends with a
/// flyby, with the Keplerian solutions: the flyby's v∞ mismatch, the Keplerian value of the
/// same variant and the difference agree with the cell's own numbers.
#[test]
fn flyby_mismatch_and_keplerian_quantities_come_from_the_cells() {
    use j2lambert::scan::Quantity;
    let loaded = Scenario::parse(include_str!("data/flyby-tour.toml"), "flyby-tour").unwrap();
    let plan = loaded.plan().unwrap();
    let library = ModelLibrary::builtin();
    let mut problem = ScanProblem::from_plan(&loaded.scenario, &plan, 0, &library).unwrap();
    problem.kepler = true;
    let p = plan.legs[0].as_ref().unwrap();
    let grid = ScanGrid {
        depart_tdb_s: vec![p.depart_tdb_s, p.depart_tdb_s + 3600.0],
        tof_s: vec![p.tof_s, p.tof_s * 1.02],
        variants: vec![(p.variants[0].revs, p.variants[0].branch)],
    };
    let cells = scan(&problem, &grid, None, &AtomicBool::new(false), &|_| {});
    assert_eq!(cells.len(), 4);
    let mut checked = 0;
    for c in cells.iter().filter(|c| c.best.is_some()) {
        let v = c.best_variant().unwrap();
        let fb =
            v.j2.as_ref()
                .unwrap()
                .flyby_arrival
                .as_ref()
                .expect("a flyby");
        let mismatch = Quantity::MismatchArrival.of(c).unwrap();
        assert_eq!(mismatch, fb.v_inf_in_km_s - fb.v_inf_out_km_s);
        assert_eq!(
            Quantity::MismatchDeparture.of(c),
            None,
            "no flyby at departure"
        );
        // At a flyby end the Δv is the flyby's.
        assert_eq!(Quantity::DvArrival.of(c), Some(fb.dv_km_s));
        let kep = Quantity::Dv.kepler_of(c).unwrap();
        assert_eq!(kep, v.kepler.as_ref().unwrap().dv_total_km_s.unwrap());
        let diff = Quantity::Dv.j2_minus_kepler(c).unwrap();
        assert!((diff - v.dv_j2_minus_kepler_km_s.unwrap()).abs() < 1e-12);
        assert!(Quantity::MismatchArrival.kepler_of(c).is_some());
        checked += 1;
    }
    assert!(checked > 0, "no cell converged");
    assert_eq!(
        Quantity::parse("mismatch_arr"),
        Ok(Quantity::MismatchArrival)
    );
}
