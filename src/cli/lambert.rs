//! `j2lambert lambert`: every Keplerian (two-body) Lambert solution up to N revolutions.

use super::output::{fmt_vec, json_vec, print_json, print_text};
use super::{CliError, CmdResult, Outcome};
use crate::kepler::{LambertError, solve_lambert};

/// Arguments of `j2lambert lambert`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub transfer: super::transfer::TransferArgs,
    /// Largest revolution count to solve for.
    #[arg(long, default_value_t = 0)]
    pub max_revs: u32,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &Args) -> CmdResult {
    let t = &args.transfer;
    let direction = t.direction();
    let body = t.body.resolve(None)?;
    let set = solve_lambert(
        body.mu_km3_s2,
        &t.r0,
        &t.rf,
        t.tof,
        args.max_revs,
        direction,
        t.normal.as_ref(),
    )
    .map_err(|e| match e {
        // The solver's failure; every other error is about the arguments.
        LambertError::NoConvergence { .. } => CliError::Failed(e.into()),
        _ => CliError::input(e),
    })?;
    if args.json {
        let sols: Vec<_> = set
            .solutions
            .iter()
            .map(|s| {
                serde_json::json!({
                    "revs": s.revs,
                    "branch": s.branch.to_string(),
                    "v0": json_vec(&s.v0),
                    "vf": json_vec(&s.vf),
                })
            })
            .collect();
        let inf: Vec<_> = set
            .infeasible
            .iter()
            .map(|i| serde_json::json!({"revs": i.revs, "min_tof_s": i.min_tof_s}))
            .collect();
        print_json(&serde_json::json!({"solutions": sols, "infeasible": inf}))?;
        return Ok(Outcome::Success);
    }
    let mut s = format!(
        "{:>4} {:<6} {:<42} {:<42}\n",
        "revs", "branch", "v0 (km/s)", "vf (km/s)"
    );
    for sol in &set.solutions {
        s += &format!(
            "{:>4} {:<6} {:<42} {:<42}\n",
            sol.revs,
            sol.branch.to_string(),
            fmt_vec(&sol.v0, 9),
            fmt_vec(&sol.vf, 9)
        );
    }
    for i in &set.infeasible {
        s += &format!(
            "{:>4} no solution: tof {} s is shorter than this revolution count's minimum {:.3} s\n",
            i.revs, t.tof, i.min_tof_s
        );
    }
    print_text(&s)?;
    Ok(Outcome::Success)
}
