//! `j2lambert export SCENARIO --leg K|--tour`: the converged arcs (the tour's chosen variant,
//! or `--variant`) as a CCSDS OEM 2.0 KVN file and / or a CSV ephemeris, at a uniform step
//! (see [`crate::export`] for the frame and time system). A leg without a converged variant
//! is reported and left out (exit status 1); the files hold the others.

use super::output::{check_report_target, print_text, write_report};
use super::{BadInput, CliError, CmdResult, Outcome};
use crate::export::{ExportArc, OemObject, arc_states, ephemeris_csv, oem_text, sample_times};
use crate::kepler::Branch;
use crate::scenario::Duration;
use crate::scenario::resolve::load_scenario;
use crate::scenario::time::utc_text;
use crate::scenario::tour::{LegResult, VariantResult, solve_tour};
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

/// Arguments of `j2lambert export`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A scenario file, a file of the user scenario directory, or a shipped scenario name.
    pub scenario: String,
    /// The leg to export, numbered from 1 as `run` shows them.
    #[arg(long, conflicts_with = "tour", required_unless_present = "tour")]
    pub leg: Option<usize>,
    /// Export every leg's arc (the variants the tour takes).
    #[arg(long)]
    pub tour: bool,
    /// With --leg: the variant, N and branch, e.g. 0, 2L, 3R (default: the tour's choice).
    #[arg(long, requires = "leg")]
    pub variant: Option<String>,
    /// Write a CCSDS OEM 2.0 (KVN) file.
    #[arg(long)]
    pub oem: Option<PathBuf>,
    /// Write a CSV ephemeris (UTC epoch, x, y, z km, vx, vy, vz km/s).
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Time between states, e.g. 60s, 10 min (the last interval ends at the arrival).
    #[arg(long, default_value = "60s")]
    pub step: String,
    /// OBJECT_NAME of the OEM (default: the scenario's name).
    #[arg(long)]
    pub object_name: Option<String>,
    /// OBJECT_ID of the OEM.
    #[arg(long, default_value = "UNKNOWN")]
    pub object_id: String,
    #[command(flatten)]
    pub models: super::models::ModelArgs,
}

fn bad(e: impl std::fmt::Display) -> CliError {
    CliError::input(anyhow::anyhow!("{e}"))
}

/// `2L` / `3r` / `0` as (N, branch).
fn parse_variant(s: &str) -> Result<(u32, Branch), CliError> {
    let t = s.trim();
    let (digits, branch) = match t.char_indices().last() {
        Some((k, c)) if c.is_ascii_alphabetic() => (&t[..k], Some(c.to_ascii_uppercase())),
        _ => (t, None),
    };
    let why = || {
        bad(format!(
            "--variant '{s}': give N and, for N >= 1, the branch: 0, 2L, 3R"
        ))
    };
    let n: u32 = digits.parse().map_err(|_| why())?;
    let b = match (n, branch) {
        (0, None | Some('S')) => Branch::Single,
        (n, Some('L')) if n > 0 => Branch::Left,
        (n, Some('R')) if n > 0 => Branch::Right,
        _ => return Err(why()),
    };
    Ok((n, b))
}

pub fn run(args: &Args) -> CmdResult {
    if args.oem.is_none() && args.csv.is_none() {
        return Err(bad("give --oem FILE and / or --csv FILE"));
    }
    for (flag, path) in [("--oem", &args.oem), ("--csv", &args.csv)] {
        if let Some(p) = path {
            check_report_target(flag, p)?;
        }
    }
    let step_s = Duration::parse(&args.step)
        .map_err(|e| bad(format!("--step '{}': {e}", args.step)))?
        .seconds;
    if !(step_s.is_finite() && step_s > 0.0) {
        return Err(bad(format!("--step '{}': must be > 0 s", args.step)));
    }
    let variant = args.variant.as_deref().map(parse_variant).transpose()?;
    let (loaded, _) = load_scenario(&args.scenario).bad_input()?;
    let plan = loaded.plan().map_err(bad)?;
    let n = plan.legs.len();
    if let Some(k) = args.leg
        && (k == 0 || k > n)
    {
        return Err(bad(format!(
            "--leg {k}: the scenario has {n} leg(s), numbered 1 to {n}"
        )));
    }
    if let Some(k) = args.leg
        && let Err(issue) = &plan.legs[k - 1]
    {
        return Err(bad(format!("--leg {k}: the leg has a problem: {issue}")));
    }
    // Too fine a step for a leg is refused before solving.
    for p in plan.legs.iter().flatten() {
        if args.tour || args.leg == Some(p.index + 1) {
            sample_times(p.tof_s, step_s)
                .map_err(|e| bad(format!("--step '{}': {e}", args.step)))?;
        }
    }
    let library = args.models.library();
    let results = solve_tour(&plan, None, &library, &AtomicBool::new(false), &mut |_| {});
    let wanted: Vec<&LegResult> = results
        .iter()
        .filter(|r| args.tour || args.leg == Some(r.index + 1))
        .collect();
    let mut arcs = Vec::new();
    let mut missing = Vec::new();
    for r in &wanted {
        let chosen: Option<&VariantResult> = match variant {
            Some((revs, branch)) => {
                let v = r
                    .variants
                    .iter()
                    .find(|v| v.leg.revs == revs && v.leg.branch == branch);
                let Some(v) = v else {
                    let have: Vec<String> = r
                        .variants
                        .iter()
                        .map(|v| format!("{}{}", v.leg.revs, branch_letter(v.leg.branch)))
                        .collect();
                    return Err(bad(format!(
                        "--variant {}: leg {} has the variants {}",
                        args.variant.as_deref().unwrap_or_default(),
                        r.index + 1,
                        have.join(", ")
                    )));
                };
                Some(v).filter(|v| v.usable())
            }
            None => r.best(),
        };
        let Some(v) = chosen else {
            missing.push(r.index + 1);
            continue;
        };
        let sol = v
            .solution
            .as_ref()
            .expect("usable variants have a solution");
        let states = arc_states(&v.leg.body, &v.leg.r0, &sol.v0, v.leg.tof_s, step_s)?;
        arcs.push(ExportArc {
            leg: r.index + 1,
            name: r.name.clone(),
            revs: v.leg.revs,
            branch: v.leg.branch,
            depart_tdb_s: r.links.depart_tdb_s,
            r0_km: v.leg.r0,
            rf_km: v.leg.rf,
            miss_km: sol.miss_km,
            states,
        });
    }
    let mut text = String::new();
    for a in &arcs {
        let end = a.states[a.states.len() - 1].1.r;
        text += &format!(
            "leg {} '{}' N = {} {}: {} states from {} to {} UTC, arrival {:.3e} km from rf\n",
            a.leg,
            a.name,
            a.revs,
            a.branch,
            a.states.len(),
            utc_text(a.depart_tdb_s),
            utc_text(a.depart_tdb_s + a.states[a.states.len() - 1].0),
            (end - a.rf_km).norm()
        );
    }
    for k in &missing {
        text += &format!("leg {k}: no converged variant to export (left out)\n");
    }
    print_text(&text)?;
    if arcs.is_empty() {
        return Ok(Outcome::PartlyFailed(
            "no converged arc to export; no file written".into(),
        ));
    }
    if let Some(p) = &args.oem {
        let object = OemObject {
            object_name: args
                .object_name
                .clone()
                .unwrap_or_else(|| loaded.scenario.name.clone()),
            object_id: args.object_id.clone(),
            scenario: loaded.scenario.name.clone(),
        };
        let now = hifitime::Epoch::now()
            .map(crate::scenario::time::tdb_seconds)
            .unwrap_or(f64::NAN);
        let created = crate::scenario::time::calendar_text(now, 0.0, hifitime::TimeScale::UTC, 3);
        write_report("--oem", p, &oem_text(&plan.body, &object, &arcs, &created))?;
    }
    if let Some(p) = &args.csv {
        write_report("--csv", p, &ephemeris_csv(&arcs)?)?;
    }
    Ok(if missing.is_empty() {
        Outcome::Success
    } else {
        Outcome::PartlyFailed(format!(
            "{} leg(s) without a converged variant left out",
            missing.len()
        ))
    })
}

fn branch_letter(b: Branch) -> &'static str {
    match b {
        Branch::Single => "",
        Branch::Left => "L",
        Branch::Right => "R",
    }
}
