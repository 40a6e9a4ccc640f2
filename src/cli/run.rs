//! `j2lambert run SCENARIO`: solves every leg of a scenario (each leg's method, one method, or
//! all four) and prints, per leg, method and (revs, branch): convergence, Δv, terminal miss,
//! iterations and time, then the tour per method: its Δv term by term (first departure,
//! flybys, stops, final arrival) and each flyby (v-infinity in and out, turn required and
//! largest, periapsis altitude, Δv; an infeasible one marked), and the totals with speed-ups
//! over sn and hl. Dates are UTC.
//! `--json FILE` / `--csv FILE` write every number (atomically). Legs with problems are
//! reported and the others solved; the exit status is 1 when a leg had a problem or has no
//! converged solution (for a method), 2 when the file cannot be read or its top level is
//! unusable.

use super::output::print_text;
use super::parse;
use super::{BadInput, CliError, CmdResult, Outcome};
use crate::scenario::plan::Plan;
use crate::scenario::report::LegReport;
use crate::scenario::resolve::load_scenario;
use crate::scenario::time::utc_text;
use crate::scenario::tour::{TourTotal, solve_tour, tour_total};
use crate::scenario::{Endpoint, Issue, LegResult, Scenario};
use crate::solve::{Method, Status};
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

/// Arguments of `j2lambert run`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A scenario file, a file of the user scenario directory, or a shipped scenario name.
    pub scenario: String,
    /// fast, dnn, sn, hl, or all (default: each leg's method from the file).
    #[arg(long, value_parser = parse::methods)]
    pub method: Option<parse::Methods>,
    /// Write every number as JSON to FILE.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write one CSV row per leg, method and variant to FILE.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    #[command(flatten)]
    pub models: super::models::ModelArgs,
}

pub fn run(args: &Args) -> CmdResult {
    for (flag, path) in [("--json", &args.json), ("--csv", &args.csv)] {
        if let Some(p) = path {
            super::output::check_report_target(flag, p)?;
        }
    }
    let (loaded, _) = load_scenario(&args.scenario).bad_input()?;
    let sc = &loaded.scenario;
    let plan = loaded
        .plan()
        .map_err(|i| CliError::input(anyhow::anyhow!("{i}")))?;
    let library = args.models.library();
    let methods: Option<Vec<Method>> = args.method.as_ref().map(|m| m.0.clone());
    let results = solve_tour(
        &plan,
        methods.as_deref(),
        &library,
        &AtomicBool::new(false),
        &mut |_| {},
    );
    let mut issues: Vec<&Issue> = loaded.issues.iter().collect();
    issues.extend(plan.issues());
    let mut used: Vec<Method> = Vec::new();
    for r in &results {
        if !used.contains(&r.method) {
            used.push(r.method);
        }
    }
    let totals: Vec<TourTotal> = used.iter().map(|&m| tour_total(m, &results)).collect();

    let warnings: Vec<&Issue> = plan.warnings().collect();
    let mut s = format!(
        "scenario '{}' around {}, epoch {}{}\n",
        sc.name,
        plan.body.name,
        utc_text(plan.epoch_tdb_s),
        if sc.epoch.is_none() {
            " (J2000 TDB: the file gives no epoch)"
        } else {
            ""
        }
    );
    let name_w = name_width(&plan, &results, super::output::text_width());
    s += &dates(&plan, name_w);
    s += &table(&results, name_w);
    for t in &totals {
        s += &tour_text(t);
    }
    s += &totals_table(&totals);
    for w in &warnings {
        s += &format!("warning: {w}\n");
    }
    for i in &issues {
        s += &format!("problem: {i}\n");
    }
    print_text(&s)?;
    if let Some(p) = &args.json {
        let j = report_json(
            &sc.name,
            &plan,
            &results,
            &totals,
            &Notes {
                issues: &issues,
                warnings: &warnings,
            },
        );
        super::output::write_report("--json", p, &format!("{j}\n"))?;
    }
    if let Some(p) = &args.csv {
        super::output::write_report("--csv", p, &report_csv(sc, &plan, &results, &totals)?)?;
    }
    let unsolved = results.iter().filter(|r| r.best().is_none()).count();
    Ok(match (issues.len(), unsolved) {
        (0, 0) => Outcome::Success,
        (problems, 0) => Outcome::PartlyFailed(format!(
            "{problems} leg problem(s); the other legs were solved"
        )),
        (0, unsolved) => Outcome::PartlyFailed(format!(
            "{unsolved} leg solve(s) without a converged solution; the other legs were solved"
        )),
        (problems, unsolved) => Outcome::PartlyFailed(format!(
            "{problems} leg problem(s) and {unsolved} leg solve(s) without a converged \
             solution; the other legs were solved"
        )),
    })
}

fn opt(x: Option<f64>, prec: usize) -> String {
    x.map_or_else(|| "-".into(), |v| format!("{v:.prec$}"))
}

/// Width of the leg table's columns other than the name, separators included.
const TABLE_WIDTH_BUT_NAME: usize = 87;

/// The narrowest the name column gets: names are cut to it when the terminal is too narrow
/// for the table at all (it is wider than 80 columns already).
const MIN_NAME_W: usize = 34;

/// The width of the name column on a `width`-column terminal: the longest leg name when the
/// table fits with it, else what fits, but never under [`MIN_NAME_W`].
fn name_width(plan: &Plan, results: &[LegResult], width: usize) -> usize {
    let longest = results
        .iter()
        .map(|r| r.name.chars().count())
        .chain(plan.legs.iter().flatten().map(|p| p.name.chars().count()))
        .max()
        .unwrap_or(0);
    longest
        .min(width.saturating_sub(TABLE_WIDTH_BUT_NAME))
        .max(MIN_NAME_W)
}

fn table(results: &[LegResult], name_w: usize) -> String {
    let mut s = format!(
        "{:<3} {:<name_w$} {:<6} {:>3} {:<6} {:<4} {:>8} {:>8} {:>8} {:>10} {:>5} {:>5} {:>9}\n",
        "leg",
        "name",
        "method",
        "N",
        "branch",
        "conv",
        "dv dep",
        "dv arr",
        "dv tot",
        "miss km",
        "iter",
        "prop",
        "time ms"
    );
    for r in results {
        let best = r.best().map(|b| (b.leg.revs, b.leg.branch));
        for v in &r.variants {
            let mark = if best == Some((v.leg.revs, v.leg.branch)) && r.variants.len() > 1 {
                "*"
            } else {
                ""
            };
            let name = super::output::ellipsis(&r.name, name_w);
            match &v.solution {
                Ok(sol) => {
                    s += &format!(
                        "{:<3} {:<name_w$} {:<6} {:>3} {:<6} {:<4} {:>8} {:>8} {:>8} {:>10.2e} {:>5} {:>5} {:>9.3}\n",
                        r.index + 1,
                        name,
                        r.method.to_string(),
                        v.leg.revs,
                        format!("{}{mark}", v.leg.branch),
                        sol.status_word(),
                        opt(v.dv_departure_km_s, 3),
                        opt(v.dv_arrival_km_s, 3),
                        opt(v.dv_total_km_s, 3),
                        sol.miss_km,
                        sol.iterations,
                        sol.propagations + sol.stm_propagations,
                        sol.seconds * 1e3
                    );
                    if !sol.converged
                        && let Some(m) = &sol.message
                    {
                        s += &format!("      {m}\n");
                    }
                }
                Err(e) => {
                    s += &format!(
                        "{:<3} {:<name_w$} {:<6} {:>3} {:<6} error: {e}\n",
                        r.index + 1,
                        name,
                        r.method.to_string(),
                        v.leg.revs,
                        v.leg.branch.to_string()
                    );
                }
            }
        }
    }
    s += "(dv in km/s, \"-\" at a flyby end, whose dv is the flyby's; * marks the variant the \
          tour takes (lowest dv over each chain of flybys); \
          conv: yes, NO, imp = arrives through the body, fam = arrives on another revolution \
          count, branch or direction, imp! = through the body but counted with --allow-impact)\n";
    s
}

/// Each planned leg's departure and arrival dates.
fn dates(plan: &Plan, name_w: usize) -> String {
    let mut s = String::new();
    for p in plan.legs.iter().flatten() {
        let name = super::output::ellipsis(&p.name, name_w);
        s += &format!(
            "{:<3} {:<name_w$} departs {}  arrives {}{}\n",
            p.index + 1,
            name,
            utc_text(p.depart_tdb_s),
            utc_text(p.arrive_tdb_s),
            p.arrival_flyby
                .as_ref()
                .map_or_else(String::new, |f| format!("  (flyby of {})", f.moon.name))
        );
    }
    s
}

/// One method's tour: the Δv terms and the flybys.
fn tour_text(t: &TourTotal) -> String {
    let mut s = format!(
        "\ntour {}: first departure {} + flybys {:.4} + stops {:.4} + final arrival {} = {:.4} km/s\n",
        t.method,
        opt(t.dv_first_departure_km_s, 4),
        t.dv_flybys_km_s,
        t.dv_stops_km_s,
        opt(t.dv_final_arrival_km_s, 4),
        t.dv_total_km_s
    );
    if t.flybys.is_empty() && t.incomplete_flybys == 0 {
        return s;
    }
    s += &format!(
        "{:<5} {:<10} {:<24} {:>8} {:>8} {:>9} {:>9} {:>10} {:>8}\n",
        "after",
        "moon",
        "date (UTC)",
        "vinf in",
        "vinf out",
        "turn req",
        "turn max",
        "alt km",
        "dv"
    );
    for f in &t.flybys {
        let g = &f.flyby;
        s += &format!(
            "{:<5} {:<10} {:<24} {:>8.4} {:>8.4} {:>9.3} {:>9.3} {:>10} {:>8.4}{}\n",
            f.after_leg + 1,
            g.moon,
            f.utc,
            g.v_inf_in_km_s,
            g.v_inf_out_km_s,
            g.turn_required_deg,
            g.turn_max_deg,
            g.periapsis_altitude_km
                .map_or_else(|| "inf".to_string(), |a| format!("{a:.1}")),
            g.dv_km_s,
            if g.feasible {
                String::new()
            } else {
                format!(
                    "  INFEASIBLE: the turn needs a periapsis below the minimum altitude; dv \
                     includes {:.4} km/s to turn v-infinity",
                    g.dv_extra_turn_km_s
                )
            }
        );
    }
    if t.incomplete_flybys > 0 {
        s += &format!(
            "({} flyby(s) not evaluated: a leg beside it has no converged variant)\n",
            t.incomplete_flybys
        );
    }
    s += "(vinf in km/s relative to the moon, turn in deg, alt: the periapsis altitude that \
          gives the required turn, dv km/s: a periapsis burn matching |vinf in| to |vinf out|, \
          plus the turn beyond the largest when infeasible)\n";
    s
}

fn totals_table(totals: &[TourTotal]) -> String {
    let time_of = |m: Method| totals.iter().find(|t| t.method == m).map(|t| t.seconds);
    let (sn, hl) = (time_of(Method::Sn), time_of(Method::Hl));
    let mut s = format!(
        "\n{:<6} {:>10} {:>12} {:>10} {:>8} {:>8}\n",
        "method", "converged", "dv total", "time ms", "vs sn", "vs hl"
    );
    for t in totals {
        let ratio = |base: Option<f64>| {
            base.map_or_else(|| "-".into(), |b| format!("{:.2}x", b / t.seconds))
        };
        s += &format!(
            "{:<6} {:>10} {:>12} {:>10.3} {:>8} {:>8}\n",
            t.method.to_string(),
            format!("{}/{}", t.converged_legs, t.legs),
            if t.converged_legs == 0 {
                "-".to_string()
            } else {
                format!("{:.4}", t.dv_total_km_s)
            },
            t.seconds * 1e3,
            ratio(sn),
            ratio(hl)
        );
    }
    s
}

fn issue_json(i: &Issue) -> serde_json::Value {
    serde_json::json!({
        "leg": i.leg.as_ref().map(|l| l.index + 1),
        "leg_name": i.leg.as_ref().map(|l| l.name.clone()),
        "field": i.field,
        "message": i.message,
        "file": i.location.as_ref().map(|l| l.origin.clone()),
        "line": i.location.as_ref().map(|l| l.line),
        "column": i.location.as_ref().map(|l| l.column),
        "text": i.to_string(),
    })
}

/// The problems and the warnings of a run.
struct Notes<'a> {
    issues: &'a [&'a Issue],
    warnings: &'a [&'a Issue],
}

fn report_json(
    name: &str,
    plan: &Plan,
    results: &[LegResult],
    totals: &[TourTotal],
    notes: &Notes,
) -> serde_json::Value {
    let legs: Vec<LegReport> = results.iter().map(LegReport::from).collect();
    let issues: Vec<_> = notes.issues.iter().map(|i| issue_json(i)).collect();
    let warnings: Vec<_> = notes.warnings.iter().map(|i| issue_json(i)).collect();
    serde_json::json!({
        "scenario": name,
        "body": plan.body.name,
        "epoch_utc": utc_text(plan.epoch_tdb_s),
        "epoch_tdb_s": plan.epoch_tdb_s,
        "legs": legs,
        "totals": totals,
        "issues": issues,
        "warnings": warnings,
    })
}

/// The status as its JSON word (`converged`, `not_converged`, `impact`, `wrong_family`).
fn status_key(s: Status) -> String {
    serde_json::to_value(s)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}

/// The flyby columns of the CSV: after the variant the tour takes, for a leg that ends with a
/// flyby (empty elsewhere).
fn flyby_columns(totals: &[TourTotal], r: &LegResult, k: usize) -> Vec<String> {
    let f = totals
        .iter()
        .find(|t| t.method == r.method)
        .filter(|_| r.links.chosen == Some(k))
        .and_then(|t| t.flybys.iter().find(|f| f.after_leg == r.index));
    match f {
        None => vec![String::new(); 9],
        Some(f) => {
            let g = &f.flyby;
            vec![
                g.moon.clone(),
                f.utc.clone(),
                g.v_inf_in_km_s.to_string(),
                g.v_inf_out_km_s.to_string(),
                g.turn_required_deg.to_string(),
                g.turn_max_deg.to_string(),
                g.periapsis_altitude_km
                    .map_or_else(String::new, |a| a.to_string()),
                g.dv_km_s.to_string(),
                g.feasible.to_string(),
            ]
        }
    }
}

/// The CSV header of `run --csv`: one row per leg, method and variant. Legs are numbered
/// from 1 as in the table; velocities only on converged rows.
pub const CSV_HEADER: &[&str] = &[
    "leg",
    "name",
    "method",
    "revs",
    "branch",
    "best",
    "status",
    "converged",
    "depart_utc",
    "arrive_utc",
    "tof_s",
    "from",
    "to",
    "r0_x_km",
    "r0_y_km",
    "r0_z_km",
    "rf_x_km",
    "rf_y_km",
    "rf_z_km",
    "v0_x_km_s",
    "v0_y_km_s",
    "v0_z_km_s",
    "vf_x_km_s",
    "vf_y_km_s",
    "vf_z_km_s",
    "dv_departure_km_s",
    "dv_arrival_km_s",
    "dv_total_km_s",
    "miss_km",
    "integration_error_km",
    "min_radius_km",
    "iterations",
    "propagations",
    "time_ms",
    "message",
    "flyby_moon",
    "flyby_utc",
    "v_inf_in_km_s",
    "v_inf_out_km_s",
    "turn_required_deg",
    "turn_max_deg",
    "periapsis_altitude_km",
    "flyby_dv_km_s",
    "flyby_feasible",
];

/// The moon names of a leg's ends (empty for a point or an orbit).
fn end_names(sc: &Scenario, plan: &Plan, k: usize) -> (String, String) {
    let Some(Ok(p)) = plan.legs.get(k) else {
        return (String::new(), String::new());
    };
    let from = match sc.legs.get(k).map(|l| &l.departure) {
        Some(Endpoint::Moon(m) | Endpoint::Flyby { moon: m, .. }) => m.clone(),
        Some(Endpoint::Previous) => k
            .checked_sub(1)
            .and_then(|j| plan.legs.get(j))
            .and_then(|l| l.as_ref().ok())
            .and_then(|l| l.arrival_moon.clone())
            .unwrap_or_default(),
        _ => String::new(),
    };
    (from, p.arrival_moon.clone().unwrap_or_default())
}

fn report_csv(
    sc: &Scenario,
    plan: &Plan,
    results: &[LegResult],
    totals: &[TourTotal],
) -> anyhow::Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(CSV_HEADER)?;
    let f = |x: Option<f64>| x.map_or_else(String::new, |v| v.to_string());
    for r in results {
        let (from, to) = end_names(sc, plan, r.index);
        let best = r.best().map(|b| (b.leg.revs, b.leg.branch));
        for (k, v) in r.variants.iter().enumerate() {
            let sol = v.solution.as_ref().ok();
            let conv = sol.filter(|s| s.converged);
            let vel = |pick: fn(&crate::solve::Solution) -> crate::Vector3<f64>, i: usize| {
                f(conv.map(|s| pick(s)[i]))
            };
            let mut row: Vec<String> = vec![
                (r.index + 1).to_string(),
                r.name.clone(),
                r.method.to_string(),
                v.leg.revs.to_string(),
                v.leg.branch.to_string(),
                (best == Some((v.leg.revs, v.leg.branch))).to_string(),
                sol.map_or_else(|| "error".to_string(), |s| status_key(s.status)),
                v.converged().to_string(),
                utc_text(r.links.depart_tdb_s),
                utc_text(r.links.arrive_tdb_s),
                v.leg.tof_s.to_string(),
                from.clone(),
                to.clone(),
                v.leg.r0.x.to_string(),
                v.leg.r0.y.to_string(),
                v.leg.r0.z.to_string(),
                v.leg.rf.x.to_string(),
                v.leg.rf.y.to_string(),
                v.leg.rf.z.to_string(),
                vel(|s| s.v0, 0),
                vel(|s| s.v0, 1),
                vel(|s| s.v0, 2),
                vel(|s| s.vf, 0),
                vel(|s| s.vf, 1),
                vel(|s| s.vf, 2),
                f(v.dv_departure_km_s),
                f(v.dv_arrival_km_s),
                f(v.dv_total_km_s),
                f(sol.map(|s| s.miss_km)),
                f(sol.map(|s| s.integration_error_km)),
                f(sol.map(|s| s.min_radius_km)),
                sol.map_or_else(String::new, |s| s.iterations.to_string()),
                sol.map_or_else(String::new, |s| {
                    (s.propagations + s.stm_propagations).to_string()
                }),
                f(sol.map(|s| s.seconds * 1e3)),
                match &v.solution {
                    Ok(s) => s.message.clone().unwrap_or_default(),
                    Err(e) => e.to_string(),
                },
            ];
            row.extend(flyby_columns(totals, r, k));
            w.write_record(&row)?;
        }
    }
    Ok(String::from_utf8(w.into_inner()?)?)
}
