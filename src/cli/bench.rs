//! `j2lambert bench`: every method on random legs with known solutions (Yang et al. 2022,
//! Sec. V.B), one table row per revolution count and method, the paper's numbers beside them,
//! and the same rows as JSON (`--json FILE`) or CSV (`--csv FILE`). `--monte-carlo` runs the
//! paper's Fig. 12 instead, `--stress` its Fig. 13 (transfer angles of exactly 180 and 360 deg,
//! [`crate::bench::stress`]).

use super::models::ModelArgs;
use super::output::{check_report_target, print_text};
use super::parse;
use super::{CmdResult, Outcome};
use crate::bench::stress::{self, PAPER_STRESS, StressRow};
use crate::bench::{self, Cases, Config, DEFAULT_SEED, PAPER, Row};
use crate::body::Body;
use crate::learn::ranges::SampleRanges;
use crate::solve::{Method, SolveOptions};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `j2lambert bench`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Central body: --body NAME (default jupiter), or a custom body's --mu, --radius, --j2.
    #[command(flatten)]
    pub body: super::body_args::BodyArgs,
    /// Cases per revolution count [default: 1000; with --stress 100 per revolution count and
    /// angle].
    #[arg(long)]
    pub cases_per_rev: Option<usize>,
    /// Revolution counts: 0..=10, 0..10, 3 or 0,2,5.
    #[arg(long, default_value = "0..=10", value_parser = revs)]
    pub revs: Revs,
    /// Methods, comma-separated (fast, dnn, sn, hl) or all.
    #[arg(long, default_value = "fast,dnn,sn,hl", value_parser = method_list)]
    pub methods: parse::Methods,
    /// Seed of the cases (default differs from the training seeds).
    #[arg(long, default_value_t = DEFAULT_SEED)]
    pub seed: u64,
    /// Threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Which variants of each case to solve: all (both branches for N >= 1, what a user gets)
    /// or truth (the known solution's branch only, the paper's protocol).
    #[arg(long, default_value = "all", value_parser = variants)]
    pub variants: bench::Variants,
    /// Also write the rows, the machine and the paper's numbers as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Also write the rows as CSV (with a header) to this file.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Instead of the per-N table, the paper's Fig. 12: total CPU time of each method for these
    /// many random legs (N uniform in 0..=10), network methods including sample generation and
    /// training time from the model's metadata, e.g. 1000,5000,10000,100000.
    #[arg(long, value_parser = counts)]
    pub monte_carlo: Option<Counts>,
    /// Instead of the per-N table, the paper's stress cases (Fig. 13): transfer angles of
    /// exactly 180 and 360 deg plus N revolutions, the departure orbit's normal supplied, each
    /// leg with a known J2 solution; one row per angle, N and method.
    #[arg(long, conflicts_with = "monte_carlo")]
    pub stress: bool,
    #[command(flatten)]
    pub models: ModelArgs,
}

/// A parsed `--revs` list.
#[derive(Clone, Debug, PartialEq)]
pub struct Revs(pub Vec<u32>);

fn revs(s: &str) -> Result<Revs, String> {
    bench::parse_revs(s).map(Revs)
}

/// A parsed `--monte-carlo` list of leg counts.
#[derive(Clone, Debug, PartialEq)]
pub struct Counts(pub Vec<usize>);

fn variants(s: &str) -> Result<bench::Variants, String> {
    match s.trim().to_ascii_lowercase().as_str() {
        "all" => Ok(bench::Variants::All),
        "truth" => Ok(bench::Variants::Truth),
        _ => Err(format!("expected all or truth, got '{s}'")),
    }
}

fn counts(s: &str) -> Result<Counts, String> {
    let list: Result<Vec<usize>, String> = s
        .split(',')
        .map(|p| match p.trim().parse::<usize>() {
            Ok(n) if n > 0 => Ok(n),
            _ => Err(format!(
                "'{p}' is not a positive leg count (e.g. 1000,5000,10000)"
            )),
        })
        .collect();
    let mut list = list?;
    list.sort_unstable();
    list.dedup();
    Ok(Counts(list))
}

/// Parses comma-separated method names, or `all`.
fn method_list(s: &str) -> Result<parse::Methods, String> {
    if s.trim().eq_ignore_ascii_case("all") {
        return Ok(parse::Methods(Method::ALL.to_vec()));
    }
    let mut list: Vec<Method> = Vec::new();
    for part in s.split(',') {
        let m = part.parse::<Method>().map_err(|e| e.to_string())?;
        if list.contains(&m) {
            return Err(format!("method '{m}' is listed twice"));
        }
        list.push(m);
    }
    Ok(parse::Methods(list))
}

/// Cores and CPU model of this machine.
pub fn machine_json() -> serde_json::Value {
    serde_json::json!({
        "cores": cores(),
        "cpu": cpu_model(),
        "date": utc_now(),
    })
}

fn cores() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}

/// The first "model name" line of /proc/cpuinfo, if readable.
fn cpu_model() -> Option<String> {
    let text = std::fs::read_to_string("/proc/cpuinfo").ok()?;
    text.lines()
        .find(|l| l.starts_with("model name"))
        .and_then(|l| l.split_once(':'))
        .map(|(_, v)| v.trim().to_string())
}

/// The current UTC time as `YYYY-MM-DDTHH:MM:SSZ` (civil-from-days, Hinnant's algorithm).
fn utc_now() -> Option<String> {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .ok()?
        .as_secs() as i64;
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + (m <= 2) as i64;
    Some(format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    ))
}

/// The `bench --json` document: machine, paper and rows.
pub fn report_json(rows: &[Row]) -> serde_json::Value {
    serde_json::json!({
        "machine": machine_json(),
        "paper": PAPER,
        "rows": rows,
    })
}

/// The CSV columns, in order (the JSON row keys).
pub const CSV_COLUMNS: &[&str] = &[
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

/// The rows as CSV with a header; missing or non-finite numbers are empty fields.
pub fn report_csv(rows: &[Row]) -> String {
    csv(CSV_COLUMNS, rows)
}

/// `columns` of each row's JSON form, with a header.
fn csv<T: serde::Serialize>(columns: &[&str], rows: &[T]) -> String {
    let mut s = columns.join(",") + "\n";
    for r in rows {
        let v = serde_json::to_value(r).expect("a row serialises");
        let fields: Vec<String> = columns
            .iter()
            .map(|k| match &v[*k] {
                serde_json::Value::String(x) => x.clone(),
                serde_json::Value::Null => String::new(),
                x => x.to_string(),
            })
            .collect();
        s += &fields.join(",");
        s.push('\n');
    }
    s
}

/// The statistics columns shared by the per-N and the stress tables, from iterations to /hl.
fn row_stats(r: &Row) -> String {
    [
        fmt_num(r.mean_iterations, 8, 1),
        fmt_num(r.mean_propagations, 8, 1),
        fmt_sci(r.mean_seconds, 10),
        fmt_sci(r.median_seconds, 10),
        fmt_sci(r.p95_seconds, 10),
        fmt_sci(r.seconds_per_iteration, 10),
        fmt_num(r.median_propagation_equivalents, 8, 1),
        fmt_num(r.mean_propagation_equivalents, 8, 1),
        fmt_num(r.time_over_sn.unwrap_or(f64::NAN), 8, 3),
        fmt_num(r.time_over_hl.unwrap_or(f64::NAN), 8, 3),
    ]
    .join(" ")
}

fn fmt_num(x: f64, width: usize, prec: usize) -> String {
    if x.is_finite() {
        format!("{x:>width$.prec$}")
    } else {
        format!("{:>width$}", "-")
    }
}

fn fmt_sci(x: f64, width: usize) -> String {
    if x.is_finite() {
        format!("{x:>width$.3e}")
    } else {
        format!("{:>width$}", "-")
    }
}

/// The aligned table of rows.
pub fn table(rows: &[Row]) -> String {
    let mut s = format!(
        "{:>3} {:<6} {:<5} {:>6} {:>6} {:>6} {:>6} {:>6} {:>8} {:>8} {:>10} {:>10} {:>10} {:>10} {:>8} {:>8} {:>8} {:>8} {:>8}\n",
        "N",
        "method",
        "kind",
        "cases",
        "conv",
        "known",
        "impact",
        "family",
        "iter",
        "props",
        "mean s",
        "median s",
        "p95 s",
        "s/iter",
        "PE med",
        "PE mean",
        "/sn",
        "/hl",
        "/sn conv"
    );
    for r in rows {
        s += &format!(
            "{:>3} {:<6} {:<5} {:>6} {} {} {} {} {} {}\n",
            r.revs,
            r.method.to_string(),
            match r.branch_kind {
                bench::BranchKind::Truth => "truth",
                bench::BranchKind::Other => "other",
            },
            r.cases,
            fmt_num(r.convergence_ratio, 6, 3),
            fmt_num(r.known_solution_ratio.unwrap_or(f64::NAN), 6, 3),
            fmt_num(r.impact_ratio, 6, 3),
            fmt_num(r.wrong_family_ratio, 6, 3),
            row_stats(r),
            fmt_num(r.time_over_sn_both_converged.unwrap_or(f64::NAN), 8, 3),
        );
    }
    s
}

/// The paper's numbers, as a paragraph set apart from ours.
pub fn paper_text() -> String {
    let p = &PAPER;
    format!(
        "The paper's numbers (not measured here) — {}, Jupiter: 0 revolutions SN {} s, DNN {} s, \
         HL {} s per solve; per iteration SN {} s, DNN {} s, HL {} s; DNN under {} s at 10 \
         revolutions, growing about {} s per revolution; {}; stress cases {} s (180 deg) and \
         {} s (360 deg) at 0 revolutions.\n",
        p.source,
        p.sn_seconds_0rev,
        p.dnn_seconds_0rev,
        p.hl_seconds_0rev,
        p.sn_seconds_per_iteration,
        p.dnn_seconds_per_iteration,
        p.hl_seconds_per_iteration,
        p.dnn_seconds_10rev_below,
        p.dnn_seconds_growth_per_rev,
        p.convergence,
        p.stress_180deg_seconds,
        p.stress_360deg_seconds
    )
}

pub fn run(args: &Args) -> CmdResult {
    if args.cases_per_rev == Some(0) {
        bail_input!("--cases-per-rev must be at least 1, got 0");
    }
    if let Some(p) = &args.json {
        check_report_target("--json", p)?;
    }
    if let Some(p) = &args.csv {
        check_report_target("--csv", p)?;
    }
    let pool = super::thread_pool(args.threads)?;
    let body = &args.body.resolve(Some("jupiter"))?;
    let lib = args.models.library();
    let entry = lib.choose(body).map(|c| c.entry);
    let model = entry.map(|e| &e.guess);
    // The universal model's box is every body's; a body's legs come from its own default box.
    let ranges = model
        .filter(|m| !m.is_universal())
        .map(|m| m.ranges.clone())
        .unwrap_or_else(|| SampleRanges::default_for(&body.name));
    if let Some(c) = &args.monte_carlo {
        return run_monte_carlo(args, body, &c.0, &pool, model, &ranges, entry.is_some());
    }
    let model_line = match entry {
        Some(e) if e.guess.is_universal() => format!(
            "model {} ({}, the universal one); orbits in {}'s default ranges\n",
            e.name, e.source, body.name
        ),
        Some(e) => format!(
            "model {} ({}); orbits in its sample ranges\n",
            e.name, e.source
        ),
        None => format!(
            "no model for {}: fast and dnn start from the Keplerian guess; orbits in the \
             default ranges\n",
            body.name
        ),
    };
    if args.stress {
        return run_stress(args, body, &pool, model, ranges, &model_line);
    }
    let config = Config {
        cases: Cases {
            body: body.clone(),
            ranges,
            revs: args.revs.0.clone(),
            cases_per_rev: args.cases_per_rev.unwrap_or(1000),
            methods: args.methods.0.clone(),
            seed: args.seed,
            solve: SolveOptions::default(),
        },
        variants: args.variants,
    };
    let total = (config.cases.revs.len() * config.cases.cases_per_rev) as u64;
    let pb = super::progress::bar(total, "bench");
    let start = Instant::now();
    let rows = pool.install(|| bench::run(&config, model, &|| pb.inc(1)));
    pb.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();

    let mut s = format!(
        "body {}  {} cases per N  seed {}  tolerance {} km  threads {}  wall {:.2} s\n",
        body.name,
        config.cases.cases_per_rev,
        config.cases.seed,
        config.cases.solve.tol_km,
        pool.current_num_threads(),
        wall
    );
    s += &model_line;
    s += &machine_line();
    s += "conv: converged (verified) / cases; PE: solve time over one plain J2 propagation of \
          the leg; /sn, /hl: mean time over that method's at the same N; /sn conv: time over \
          sn's on the solves both converged\n\n";
    s += &table(&rows);
    s += "\n";
    s += &paper_text();
    print_text(&s)?;
    if let Some(p) = &args.json {
        super::output::write_report("--json", p, &format!("{}\n", report_json(&rows)))?;
    }
    if let Some(p) = &args.csv {
        super::output::write_report("--csv", p, &report_csv(&rows))?;
    }
    Ok(Outcome::Success)
}

fn machine_line() -> String {
    format!(
        "machine: {} cores, {}\n",
        cores(),
        cpu_model().unwrap_or_else(|| "CPU model unknown".to_string())
    )
}

/// The stress CSV columns, in order (the JSON keys of a stress row).
pub const STRESS_CSV_COLUMNS: &[&str] = &[
    "angle_deg",
    "method",
    "revs",
    "cases",
    "convergence_ratio",
    "known_solution_ratio",
    "impact_ratio",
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
];

/// The `bench --stress --json` document: machine, the paper's numbers (all of them, and its
/// stress statement), the run's settings and the stress rows.
pub fn stress_json(rows: &[StressRow], cases_per_rev: usize, seed: u64) -> serde_json::Value {
    serde_json::json!({
        "machine": machine_json(),
        "paper": PAPER,
        "paper_stress": PAPER_STRESS,
        "stress": {
            "cases_per_rev": cases_per_rev,
            "seed": seed,
            "known_v0_km_s": stress::KNOWN_V0_KM_S,
            "known_miss_km": stress::KNOWN_MISS_KM,
        },
        "stress_rows": rows,
    })
}

/// The stress rows as CSV with a header (empty fields for `null`).
pub fn stress_csv(rows: &[StressRow]) -> String {
    csv(STRESS_CSV_COLUMNS, rows)
}

/// The aligned table of stress rows.
pub fn stress_table(rows: &[StressRow]) -> String {
    let mut s = format!(
        "{:>5} {:>3} {:<6} {:>6} {:>6} {:>6} {:>6} {:>8} {:>8} {:>10} {:>10} {:>10} {:>10} {:>8} \
         {:>8} {:>8} {:>8}\n",
        "angle",
        "N",
        "method",
        "cases",
        "conv",
        "known",
        "impact",
        "iter",
        "props",
        "mean s",
        "median s",
        "p95 s",
        "s/iter",
        "PE med",
        "PE mean",
        "/sn",
        "/hl"
    );
    for sr in rows {
        let r = &sr.row;
        s += &format!(
            "{:>5} {:>3} {:<6} {:>6} {} {} {} {}\n",
            sr.angle_deg,
            r.revs,
            r.method.to_string(),
            r.cases,
            fmt_num(r.convergence_ratio, 6, 3),
            fmt_num(sr.known_solution_ratio, 6, 3),
            fmt_num(sr.impact_ratio, 6, 3),
            row_stats(r),
        );
    }
    s
}

/// The paper's stress numbers beside ours at 0 revolutions, labelled apart.
pub fn stress_paper_text(rows: &[StressRow]) -> String {
    let p = &PAPER_STRESS;
    let cell = |angle: u32, m: Method| {
        rows.iter()
            .find(|r| r.angle_deg == angle && r.row.revs == 0 && r.row.method == m)
            .map(|r| {
                format!(
                    "{} s, conv {}",
                    fmt_sci(r.row.mean_seconds, 9).trim(),
                    fmt_num(r.row.convergence_ratio, 5, 3).trim()
                )
            })
    };
    let mut s = format!(
        "0 revolutions, mean seconds per solve and convergence ratio:\n{:<36} {:<24} {:<24}\n",
        "", "180 deg", "360 deg"
    );
    s += &format!(
        "{:<36} {:<24} {:<24}\n",
        format!(
            "the paper's {} (not measured here)",
            p.method.to_uppercase()
        ),
        format!("{} s, all converge", p.seconds_180deg_0rev),
        format!("{} s, all converge", p.seconds_360deg_0rev),
    );
    let mut methods: Vec<Method> = Vec::new();
    for r in rows {
        if !methods.contains(&r.row.method) {
            methods.push(r.row.method);
        }
    }
    for m in methods {
        if let (Some(a), Some(b)) = (cell(180, m), cell(360, m)) {
            s += &format!("{:<36} {a:<24} {b:<24}\n", format!("ours: {m}"));
        }
    }
    s += &format!(
        "\nThe paper's stress cases (not measured here) — {}, {}, {} method, {} tests per N and \
         angle: {} s (180 deg) and {} s (360 deg) at 0 revolutions; {}; {}.\n",
        p.source,
        p.body,
        p.method.to_uppercase(),
        p.cases_per_rev,
        p.seconds_180deg_0rev,
        p.seconds_360deg_0rev,
        p.convergence,
        p.trend
    );
    s
}

/// `bench --stress`: the stress table, the paper's stress numbers and, with `--json`/`--csv`,
/// the stress rows.
fn run_stress(
    args: &Args,
    body: &Body,
    pool: &rayon::ThreadPool,
    model: Option<&crate::learn::igg::GuessModel>,
    ranges: SampleRanges,
    model_line: &str,
) -> CmdResult {
    let config = Cases {
        body: body.clone(),
        ranges,
        revs: args.revs.0.clone(),
        cases_per_rev: args.cases_per_rev.unwrap_or(stress::DEFAULT_CASES_PER_REV),
        methods: args.methods.0.clone(),
        seed: args.seed,
        solve: SolveOptions::default(),
    };
    let total = (stress::StressAngle::ALL.len() * config.revs.len() * config.cases_per_rev) as u64;
    let pb = super::progress::bar(total, "stress");
    let start = Instant::now();
    let rows = pool.install(|| stress::run(&config, model, &|| pb.inc(1)));
    pb.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();

    let mut s = format!(
        "body {}  stress cases: transfer angle exactly 180 and 360 deg + N revolutions, normal \
         supplied  {} cases per N and angle  seed {}  tolerance {} km  threads {}  wall {:.2} s\n",
        body.name,
        config.cases_per_rev,
        config.seed,
        config.solve.tol_km,
        pool.current_num_threads(),
        wall
    );
    s += model_line;
    s += &machine_line();
    s += &format!(
        "each leg has a known J2 solution v0_true (a drawn orbit turned about r0 until J2 \
         brings it exactly onto the line of r0). conv: converged (verified) / cases; known: \
         converged to v0_true (within {} km/s) / cases; impact: converged to an arc through \
         the body / cases; PE: solve time over one plain J2 propagation of the leg from \
         v0_true; /sn, /hl: mean time over that method's at the same angle and N. At 360 deg \
         the Keplerian start is rectilinear (the only conic between two radii on one ray).\n\n",
        stress::KNOWN_V0_KM_S
    );
    s += &stress_table(&rows);
    s += "\n";
    s += &stress_paper_text(&rows);
    print_text(&s)?;
    if let Some(p) = &args.json {
        super::output::write_report(
            "--json",
            p,
            &format!(
                "{}\n",
                stress_json(&rows, config.cases_per_rev, config.seed)
            ),
        )?;
    }
    if let Some(p) = &args.csv {
        super::output::write_report("--csv", p, &stress_csv(&rows))?;
    }
    Ok(Outcome::Success)
}

/// `bench --monte-carlo`: the totals table, the break-even counts and, with `--json`, the rows.
fn run_monte_carlo(
    args: &Args,
    body: &Body,
    counts: &[usize],
    pool: &rayon::ThreadPool,
    model: Option<&crate::learn::igg::GuessModel>,
    ranges: &SampleRanges,
    has_model: bool,
) -> CmdResult {
    use crate::bench::monte_carlo::{MAX_REVS, Study, break_even, fixed_cost_seconds, monte_carlo};
    let methods = &args.methods.0;
    let max = counts.iter().copied().max().unwrap_or(0);
    let pb = super::progress::bar(max as u64, "monte carlo");
    let start = Instant::now();
    let rows = pool.install(|| {
        let study = Study {
            body,
            ranges,
            counts,
            methods,
            seed: args.seed,
            solve: &SolveOptions::default(),
            model,
        };
        monte_carlo(&study, &|| pb.inc(1))
    });
    pb.finish_and_clear();
    let mut s = format!(
        "body {}  Monte Carlo: N uniform in 0..={MAX_REVS}, seed {}, {} threads, wall {:.1} s\n",
        body.name,
        args.seed,
        pool.current_num_threads(),
        start.elapsed().as_secs_f64()
    );
    if !has_model {
        s += "no model: fast and dnn start from the Keplerian guess and carry no fixed cost\n";
    }
    for &m in methods {
        if m.uses_network() && has_model && fixed_cost_seconds(m, model).is_none() {
            s += &format!(
                "{m}: the model records no sample-generation time; only its training time is \
                 charged\n"
            );
        }
    }
    s += "total = solve time summed over the legs + one-off cost (network methods: sample \
          generation + training, from the model's metadata), CPU seconds\n\n";
    s += &format!(
        "{:>8} {:<6} {:>10} {:>12} {:>10} {:>12}\n",
        "legs", "method", "converged", "solve s", "fixed s", "total s"
    );
    for r in &rows {
        s += &format!(
            "{:>8} {:<6} {:>10} {:>12.2} {:>10.1} {:>12.2}\n",
            r.legs,
            r.method.to_string(),
            r.converged,
            r.solve_seconds,
            r.fixed_seconds,
            r.total_seconds
        );
    }
    s += "\n";
    for &m in methods.iter().filter(|m| m.uses_network()) {
        for reference in [Method::Sn, Method::Hl] {
            if !methods.contains(&reference) {
                continue;
            }
            s += &match break_even(&rows, m, reference) {
                Some(k) => format!("{m} breaks even with {reference} from about {k:.0} legs\n"),
                None => format!("{m} does not break even with {reference} at these counts\n"),
            };
        }
    }
    s += "\nThe paper (Fig. 12): the DNN method beats SN and HL from 5000 legs on, sample \
          generation and training included (not measured here).\n";
    print_text(&s)?;
    if let Some(p) = &args.json {
        let j = serde_json::json!({
            "machine": {"cores": cores(), "cpu": cpu_model()},
            "monte_carlo": rows,
        });
        super::output::write_report("--json", p, &format!("{j}\n"))?;
    }
    Ok(Outcome::Success)
}
