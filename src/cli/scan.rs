//! `j2lambert scan`: a porkchop grid of one leg solved under J2 (departure epoch × tof, over
//! a set of N and branches), with a CSV and a JSON of every cell, an SVG heat map of a chosen
//! quantity, and a text summary of the best cells. The leg is a scenario's (`SCENARIO --leg
//! K`) or given by its ends (`--body B --from MOON|--r0 x,y,z --to MOON|--rf x,y,z`).
//! Ctrl-C stops the scan between cells and writes what was solved (exit status 1).

pub mod svg;

use super::output::{check_report_target, print_text, write_report};
use super::{BadInput, CliError, CmdResult, Outcome};
use crate::scan::grid::{self, MAX_CELLS};
use crate::scan::{Cell, CellStatus, Costs, Quantity, ScanGrid, ScanProblem, Site, scan};
use crate::scenario::moons::{Moon, builtin_moons_at};
use crate::scenario::resolve::load_scenario;
use crate::scenario::time::utc_text;
use crate::solve::{Method, SolveOptions};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// Arguments of `j2lambert scan`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A scenario (file, user scenario or shipped name); give --leg with it.
    pub scenario: Option<String>,
    /// The scenario's leg to scan, numbered from 1 as `run` shows them.
    #[arg(long)]
    pub leg: Option<usize>,
    /// Without a scenario: the central body.
    #[arg(long)]
    pub body: Option<String>,
    /// Without a scenario: the departure moon.
    #[arg(long, conflicts_with = "r0")]
    pub from: Option<String>,
    /// Without a scenario: the departure point, km (no orbit velocity: no departure Δv).
    #[arg(long, value_parser = super::parse::vec3, allow_hyphen_values = true)]
    pub r0: Option<crate::Vector3<f64>>,
    /// Without a scenario: the arrival moon.
    #[arg(long, conflicts_with = "rf")]
    pub to: Option<String>,
    /// Without a scenario: the arrival point, km.
    #[arg(long, value_parser = super::parse::vec3, allow_hyphen_values = true)]
    pub rf: Option<crate::Vector3<f64>>,
    /// Departure epochs FROM..TO/STEP: UTC dates (2031-07-01T00:00:00Z) or offsets past the
    /// scenario epoch (J2000 TDB without a scenario), e.g. 0d..10d/6h; or one epoch.
    #[arg(long, allow_hyphen_values = true)]
    pub depart: String,
    /// Times of flight FROM..TO/STEP, e.g. 3d..8d/2h; or one tof.
    #[arg(long)]
    pub tof: String,
    /// Revolution counts: 0..=3, 0..3, 2 or 0,2,5 (default: the leg's own; 0 without a
    /// scenario).
    #[arg(long)]
    pub revs: Option<String>,
    /// Branches of N >= 1: left, right, left,right or both.
    #[arg(long, default_value = "both")]
    pub branches: String,
    /// fast (default: the leg's method), dnn, sn or hl.
    #[arg(long)]
    pub method: Option<String>,
    /// Also solve every cell's Keplerian Lambert problem: its Δv and J2's difference from it.
    #[arg(long)]
    pub kepler: bool,
    /// Write one row per cell and variant to FILE.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Write every cell and variant as JSON to FILE.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write a heat map of --quantity to FILE (SVG).
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// With --kepler: write a heat map of J2's Δv minus the Keplerian Δv to FILE (SVG).
    #[arg(long)]
    pub svg_diff: Option<PathBuf>,
    /// The heat map's quantity: dv, dv_dep, dv_arr, vinf_dep, vinf_arr, mismatch_dep,
    /// mismatch_arr (a flyby end's |v∞ in| − |v∞ out|), dv_kepler, dv_diff, miss, time.
    #[arg(long, default_value = "dv")]
    pub quantity: String,
    /// Top of the heat maps' colour scale (default: the 90th percentile of the values);
    /// cells above it take the top colour.
    #[arg(long)]
    pub colour_max: Option<f64>,
    /// The summary's number of best cells.
    #[arg(long, default_value_t = 10)]
    pub top: usize,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Allow a grid above 1,000,000 cells.
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub models: super::models::ModelArgs,
}

/// A scan ready to run, with the labels of its reports.
struct Setup {
    problem: ScanProblem,
    grid: ScanGrid,
    /// 1-based leg number of a scenario leg.
    leg: Option<usize>,
    scenario: Option<String>,
}

fn bad(e: impl std::fmt::Display) -> CliError {
    CliError::input(anyhow::anyhow!("{e}"))
}

fn moon_named(body: &str, name: &str, flag: &str) -> Result<Moon, CliError> {
    let moons = builtin_moons_at(body, 0.0);
    moons
        .iter()
        .find(|m| m.name.eq_ignore_ascii_case(name.trim()))
        .cloned()
        .ok_or_else(|| {
            let known: Vec<&str> = moons.iter().map(|m| m.name.as_str()).collect();
            bad(format!(
                "{flag} '{name}': {body} has no such moon; its moons: {}",
                if known.is_empty() {
                    "none".to_string()
                } else {
                    known.join(", ")
                }
            ))
        })
}

fn setup(args: &Args) -> Result<Setup, CliError> {
    let library = args.models.library();
    let (mut problem, epoch_tdb_s, default_revs, leg, scenario) = match &args.scenario {
        Some(s) => {
            for (flag, given) in [
                ("--body", args.body.is_some()),
                ("--from", args.from.is_some()),
                ("--to", args.to.is_some()),
                ("--r0", args.r0.is_some()),
                ("--rf", args.rf.is_some()),
            ] {
                if given {
                    return Err(bad(format!(
                        "{flag}: give a scenario and --leg, or the leg's ends, not both"
                    )));
                }
            }
            let Some(k) = args.leg else {
                return Err(bad("--leg K: which leg of the scenario to scan (from 1)"));
            };
            let (loaded, _) = load_scenario(s).bad_input()?;
            let plan = loaded.plan().map_err(bad)?;
            let n = plan.legs.len();
            if k == 0 || k > n {
                return Err(bad(format!(
                    "--leg {k}: the scenario has {n} leg(s), numbered 1 to {n}"
                )));
            }
            let problem = ScanProblem::from_plan(&loaded.scenario, &plan, k - 1, &library)
                .map_err(|e| bad(format!("--leg {k}: {e}")))?;
            let mut revs: Vec<u32> = plan.legs[k - 1]
                .as_ref()
                .map(|p| p.variants.iter().map(|l| l.revs).collect())
                .unwrap_or_default();
            revs.dedup();
            (problem, plan.epoch_tdb_s, revs, Some(k), Some(s.clone()))
        }
        None => {
            if args.leg.is_some() {
                return Err(bad("--leg needs a scenario"));
            }
            let Some(body_name) = &args.body else {
                return Err(bad(
                    "give a scenario and --leg K, or --body with --from/--r0 and --to/--rf",
                ));
            };
            let body = super::parse::body(body_name).map_err(|e| bad(format!("--body: {e}")))?;
            let site = |moon: &Option<String>,
                        r: &Option<crate::Vector3<f64>>,
                        flags: [&str; 2]| match (moon, r) {
                (Some(m), _) => {
                    moon_named(&body.name, m, flags[0]).map(|m| Site::Moon(Box::new(m)))
                }
                (None, Some(r)) => Ok(Site::Point {
                    r_km: *r,
                    v_km_s: None,
                }),
                (None, None) => Err(bad(format!("give {} MOON or {} x,y,z", flags[0], flags[1]))),
            };
            let departure = site(&args.from, &args.r0, ["--from", "--r0"])?;
            let arrival = site(&args.to, &args.rf, ["--to", "--rf"])?;
            let problem = ScanProblem {
                name: format!("{} to {}", departure.label(), arrival.label()),
                body,
                departure,
                arrival,
                prograde: None,
                normal: None,
                min_radius_km: None,
                departure_flyby: None,
                arrival_flyby: None,
                method: Method::Fast,
                options: SolveOptions::default(),
                kepler: false,
            };
            (problem, 0.0, vec![0], None, None)
        }
    };
    if let Some(m) = &args.method {
        problem.method = m
            .parse::<Method>()
            .map_err(|e| bad(format!("--method: {e}")))?;
    }
    problem.kepler = args.kepler;
    let depart = grid::parse_departures("--depart", &args.depart, epoch_tdb_s).map_err(bad)?;
    let tof = grid::parse_tofs("--tof", &args.tof).map_err(bad)?;
    let revs = match &args.revs {
        Some(r) => grid::parse_revs("--revs", r).map_err(bad)?,
        None => default_revs,
    };
    let branches = grid::parse_branches("--branches", &args.branches).map_err(bad)?;
    let grid = ScanGrid {
        depart_tdb_s: depart,
        tof_s: tof,
        variants: grid::variants(&revs, &branches),
    };
    let cells = grid.depart_tdb_s.len().saturating_mul(grid.tof_s.len());
    if cells > MAX_CELLS && !args.force {
        return Err(bad(format!(
            "--depart '{}' x --tof '{}': {} x {} = {cells} cells, more than {MAX_CELLS}; \
             give --force to scan them anyway",
            args.depart,
            args.tof,
            grid.depart_tdb_s.len(),
            grid.tof_s.len()
        )));
    }
    Ok(Setup {
        problem,
        grid,
        leg,
        scenario,
    })
}

pub fn run(args: &Args) -> CmdResult {
    for (flag, path) in [
        ("--csv", &args.csv),
        ("--json", &args.json),
        ("--svg", &args.svg),
        ("--svg-diff", &args.svg_diff),
    ] {
        if let Some(p) = path {
            check_report_target(flag, p)?;
        }
    }
    let quantity = Quantity::parse(&args.quantity).map_err(|e| bad(format!("--quantity: {e}")))?;
    if quantity.needs_kepler() && !args.kepler {
        return Err(bad(format!(
            "--quantity {}: needs --kepler (the Keplerian solutions)",
            quantity.name()
        )));
    }
    if args.svg_diff.is_some() && !args.kepler {
        return Err(bad("--svg-diff: needs --kepler (the Keplerian solutions)"));
    }
    let pool = super::thread_pool(args.threads)?;
    let s = setup(args)?;
    let library = args.models.library();
    let model = library.guess_for(&s.problem.body);

    // Ctrl-C stops the scan between cells; what was solved is still written.
    let cancel = Arc::new(AtomicBool::new(false));
    #[cfg(unix)]
    let _ = signal_hook::flag::register(signal_hook::consts::SIGINT, Arc::clone(&cancel));
    let bar = super::progress::bar(s.grid.cells() as u64, "scan");
    let start = Instant::now();
    let cells = pool.install(|| scan(&s.problem, &s.grid, model, &cancel, &|_| bar.inc(1)));
    bar.finish_and_clear();
    let seconds = start.elapsed().as_secs_f64();
    let interrupted = cells.len() < s.grid.cells();

    print_text(&summary(&s, &cells, quantity, args.top, seconds))?;
    let title = format!(
        "{}: {} ({}{})",
        s.problem.body.name,
        s.problem.name,
        quantity.label(),
        if interrupted { ", interrupted" } else { "" }
    );
    if let Some(p) = &args.csv {
        write_report("--csv", p, &cells_csv(&s, &cells)?)?;
    }
    if let Some(p) = &args.json {
        let j = cells_json(&s, &cells, seconds, interrupted);
        write_report("--json", p, &format!("{j}\n"))?;
    }
    if let Some(p) = &args.svg {
        write_report(
            "--svg",
            p,
            &svg::heat_map(&title, &s.grid, &cells, quantity, args.colour_max)?,
        )?;
    }
    if let Some(p) = &args.svg_diff {
        let title = format!(
            "{}: {} ({})",
            s.problem.body.name,
            s.problem.name,
            Quantity::DvDiff.label()
        );
        write_report(
            "--svg-diff",
            p,
            &svg::heat_map(&title, &s.grid, &cells, Quantity::DvDiff, None)?,
        )?;
    }
    let without = cells.iter().filter(|c| c.best.is_none()).count();
    Ok(if interrupted {
        Outcome::PartlyFailed(format!(
            "interrupted: {} of {} cells solved (written)",
            cells.len(),
            s.grid.cells()
        ))
    } else if without == cells.len() {
        Outcome::PartlyFailed(format!(
            "no cell of {} has a converged variant",
            cells.len()
        ))
    } else {
        Outcome::Success
    })
}

fn opt(x: Option<f64>, prec: usize) -> String {
    x.map_or_else(|| "-".into(), |v| format!("{v:.prec$}"))
}

fn site_label(s: &Site) -> String {
    s.label()
}

/// The text summary: the grid, the cells by outcome, and the best cells by the quantity.
fn summary(s: &Setup, cells: &[Cell], q: Quantity, top: usize, seconds: f64) -> String {
    let g = &s.grid;
    let mut out = format!(
        "scan of {}{} around {}: {} to {}, method {}\n",
        s.leg.map_or_else(String::new, |k| format!("leg {k} ")),
        s.problem.name,
        s.problem.body.name,
        site_label(&s.problem.departure),
        site_label(&s.problem.arrival),
        s.problem.method
    );
    out += &format!(
        "grid: {} departures {} .. {} x {} tofs {:.4} .. {:.4} d, variants {} = {} cells, {} solves\n",
        g.depart_tdb_s.len(),
        utc_text(g.depart_tdb_s[0]),
        utc_text(*g.depart_tdb_s.last().unwrap_or(&g.depart_tdb_s[0])),
        g.tof_s.len(),
        g.tof_s[0] / 86400.0,
        g.tof_s.last().unwrap_or(&g.tof_s[0]) / 86400.0,
        g.variants
            .iter()
            .map(|(n, b)| format!("{n}{}", &b.to_string()[..1].to_uppercase()))
            .collect::<Vec<_>>()
            .join(","),
        g.cells(),
        g.cells() * g.variants.len()
    );
    let count = |st: Option<CellStatus>| cells.iter().filter(|c| c.failure() == st).count();
    out += &format!(
        "solved {} of {} cells in {seconds:.2} s: {} with a converged variant, {} impact, {} \
         wrong family, {} not converged, {} no transfer, {} error\n",
        cells.len(),
        g.cells(),
        count(None),
        count(Some(CellStatus::Impact)),
        count(Some(CellStatus::WrongFamily)),
        count(Some(CellStatus::NotConverged)),
        count(Some(CellStatus::NoTransfer)),
        count(Some(CellStatus::Error)),
    );
    let mut ranked: Vec<(&Cell, f64)> = cells
        .iter()
        .filter_map(|c| q.of(c).filter(|_| c.best.is_some()).map(|v| (c, v)))
        .collect();
    ranked.sort_by(|a, b| a.1.total_cmp(&b.1));
    if ranked.is_empty() {
        out += "no cell has a value of the quantity\n";
        return out;
    }
    out += &format!(
        "\nbest {} cells by {} ({}):\n",
        top.min(ranked.len()),
        q.name(),
        q.label()
    );
    out += &format!(
        "{:<24} {:>9} {:>3} {:<6} {:>8} {:>8} {:>8} {:>8} {:>9} {:>8}{}\n",
        "depart (UTC)",
        "tof d",
        "N",
        "branch",
        "dv dep",
        "dv arr",
        "dv tot",
        "vinf dep",
        "vinf arr",
        "miss km",
        if s.problem.kepler {
            format!(" {:>9} {:>9}", "dv kepler", "J2 - kep")
        } else {
            String::new()
        }
    );
    for (c, _) in ranked.iter().take(top) {
        let v = c.best_variant().expect("ranked cells have a best variant");
        let j = v.j2.clone().unwrap_or_default();
        out += &format!(
            "{:<24} {:>9.4} {:>3} {:<6} {:>8} {:>8} {:>8} {:>8} {:>9} {:>8.1e}{}\n",
            utc_text(c.depart_tdb_s),
            c.tof_s / 86400.0,
            v.revs,
            v.branch.to_string(),
            opt(j.dv_departure_km_s, 4),
            opt(j.dv_arrival_km_s, 4),
            opt(j.dv_total_km_s, 4),
            opt(j.v_inf_departure_km_s, 4),
            opt(j.v_inf_arrival_km_s, 4),
            v.miss_km.unwrap_or(f64::NAN),
            if s.problem.kepler {
                format!(
                    " {:>9} {:>9}",
                    opt(v.kepler.as_ref().and_then(|k| k.dv_total_km_s), 4),
                    opt(v.dv_j2_minus_kepler_km_s, 4)
                )
            } else {
                String::new()
            }
        );
    }
    out += "(km/s; v-infinity relative to the endpoint moons; at a flyby end dv is the flyby's, \
            with the neighbouring leg at its nominal solution)\n";
    out
}

/// The CSV header of `scan --csv` (one row per cell and variant).
pub const CSV_HEADER: &[&str] = &[
    "leg",
    "name",
    "method",
    "depart_utc",
    "arrive_utc",
    "depart_tdb_s",
    "tof_s",
    "tof_d",
    "from",
    "to",
    "revs",
    "branch",
    "best",
    "status",
    "converged",
    "v0_x_km_s",
    "v0_y_km_s",
    "v0_z_km_s",
    "vf_x_km_s",
    "vf_y_km_s",
    "vf_z_km_s",
    "v_inf_departure_km_s",
    "v_inf_arrival_km_s",
    "dv_departure_km_s",
    "dv_arrival_km_s",
    "dv_total_km_s",
    "flyby_departure_v_inf_mismatch_km_s",
    "flyby_departure_feasible",
    "flyby_arrival_v_inf_mismatch_km_s",
    "flyby_arrival_feasible",
    "miss_km",
    "iterations",
    "time_ms",
    "kepler_dv_total_km_s",
    "dv_j2_minus_kepler_km_s",
    "message",
];

fn num(x: Option<f64>) -> String {
    x.map_or_else(String::new, |v| v.to_string())
}

fn cells_csv(s: &Setup, cells: &[Cell]) -> anyhow::Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(CSV_HEADER)?;
    let (from, to) = (s.problem.departure.label(), s.problem.arrival.label());
    for c in cells {
        for (k, v) in c.variants.iter().enumerate() {
            let j: Option<&Costs> = v.j2.as_ref();
            let jv = |f: fn(&Costs) -> Option<f64>| num(j.and_then(f));
            let vec = |f: fn(&Costs) -> [f64; 3], i: usize| num(j.map(|c| f(c)[i]));
            let mismatch = |f: Option<&crate::scenario::flyby::Flyby>| {
                num(f.map(|f| f.v_inf_in_km_s - f.v_inf_out_km_s))
            };
            let feasible = |f: Option<&crate::scenario::flyby::Flyby>| {
                f.map_or_else(String::new, |f| f.feasible.to_string())
            };
            let row: Vec<String> = vec![
                s.leg.map_or_else(String::new, |l| l.to_string()),
                s.problem.name.clone(),
                s.problem.method.to_string(),
                utc_text(c.depart_tdb_s),
                utc_text(c.depart_tdb_s + c.tof_s),
                c.depart_tdb_s.to_string(),
                c.tof_s.to_string(),
                (c.tof_s / 86400.0).to_string(),
                from.clone(),
                to.clone(),
                v.revs.to_string(),
                v.branch.to_string(),
                (c.best == Some(k)).to_string(),
                v.status.key().to_string(),
                v.converged.to_string(),
                vec(|c| c.v0_km_s, 0),
                vec(|c| c.v0_km_s, 1),
                vec(|c| c.v0_km_s, 2),
                vec(|c| c.vf_km_s, 0),
                vec(|c| c.vf_km_s, 1),
                vec(|c| c.vf_km_s, 2),
                jv(|c| c.v_inf_departure_km_s),
                jv(|c| c.v_inf_arrival_km_s),
                jv(|c| c.dv_departure_km_s),
                jv(|c| c.dv_arrival_km_s),
                jv(|c| c.dv_total_km_s),
                mismatch(j.and_then(|c| c.flyby_departure.as_ref())),
                feasible(j.and_then(|c| c.flyby_departure.as_ref())),
                mismatch(j.and_then(|c| c.flyby_arrival.as_ref())),
                feasible(j.and_then(|c| c.flyby_arrival.as_ref())),
                num(v.miss_km),
                v.iterations.to_string(),
                v.time_ms.to_string(),
                num(v.kepler.as_ref().and_then(|k| k.dv_total_km_s)),
                num(v.dv_j2_minus_kepler_km_s),
                v.message.clone().unwrap_or_default(),
            ];
            w.write_record(&row)?;
        }
    }
    Ok(String::from_utf8(w.into_inner()?)?)
}

fn cells_json(s: &Setup, cells: &[Cell], seconds: f64, interrupted: bool) -> serde_json::Value {
    let g = &s.grid;
    let cells_j: Vec<serde_json::Value> = cells
        .iter()
        .map(|c| {
            serde_json::json!({
                "depart_index": c.depart_index,
                "tof_index": c.tof_index,
                "depart_utc": utc_text(c.depart_tdb_s),
                "arrive_utc": utc_text(c.depart_tdb_s + c.tof_s),
                "depart_tdb_s": c.depart_tdb_s,
                "tof_s": c.tof_s,
                "best": c.best,
                "failure": c.failure().map(|f| f.key()),
                "time_ms": c.time_ms(),
                "variants": c.variants,
            })
        })
        .collect();
    serde_json::json!({
        "scenario": s.scenario,
        "leg": s.leg,
        "name": s.problem.name,
        "body": s.problem.body.name,
        "method": s.problem.method,
        "from": s.problem.departure.label(),
        "to": s.problem.arrival.label(),
        "kepler": s.problem.kepler,
        "depart_utc": g.depart_tdb_s.iter().map(|t| utc_text(*t)).collect::<Vec<_>>(),
        "depart_tdb_s": g.depart_tdb_s,
        "tof_s": g.tof_s,
        "variants": g.variants.iter().map(|(n, b)| serde_json::json!({"revs": n, "branch": b})).collect::<Vec<_>>(),
        "cells_total": g.cells(),
        "cells_solved": cells.len(),
        "interrupted": interrupted,
        "seconds": seconds,
        "cells": cells_j,
    })
}
