//! `j2lambert check SCENARIO`: validates a scenario without solving: every leg's endpoints,
//! epochs, revolution counts and branches, and every problem with its file position, leg and
//! field. The exit status is 1 when a leg has a problem, 2 when the file cannot be read or its
//! top level (name, body, solver, moons) is unusable.

use super::output::print_text;
use super::{BadInput, CliError, CmdResult, Outcome};
use crate::scenario::plan::Plan;
use crate::scenario::resolve::load_scenario;
use crate::scenario::time::utc_text;

/// Arguments of `j2lambert check`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A scenario file, a file of the user scenario directory, or a shipped scenario name.
    pub scenario: String,
}

pub fn run(args: &Args) -> CmdResult {
    let (loaded, _) = load_scenario(&args.scenario).bad_input()?;
    let sc = &loaded.scenario;
    let plan = loaded
        .plan()
        .map_err(|i| CliError::input(anyhow::anyhow!("{i}")))?;
    let mut s = describe(sc.name.as_str(), &plan);
    for w in plan.warnings() {
        s += &format!("warning: {w}\n");
    }
    for i in &loaded.issues {
        s += &format!("rejected: {i}\n");
    }
    let problems = loaded.issues.len() + plan.issues().count();
    if problems == 0 {
        s += &format!("ok: {} legs, no problems\n", plan.legs.len());
        print_text(&s)?;
        Ok(Outcome::Success)
    } else {
        print_text(&s)?;
        Ok(Outcome::PartlyFailed(format!(
            "{problems} problem(s) in {}",
            args.scenario
        )))
    }
}

/// One line per planned leg: epochs, radii and the (revs, branch) variants.
pub fn describe(name: &str, plan: &Plan) -> String {
    let b = &plan.body;
    let mut s = format!(
        "scenario '{name}': body {} (mu {} km^3/s^2, R {} km, J2 {})\n",
        b.name, b.mu_km3_s2, b.radius_km, b.j2
    );
    s += &format!("epoch {} (UTC)\n", utc_text(plan.epoch_tdb_s));
    for m in &plan.moons {
        s += &format!(
            "moon {}: GM {} km^3/s^2, radius {} km, lowest flyby {} km; {}\n",
            m.name,
            m.gm_km3_s2
                .map_or_else(|| "?".to_string(), |g| g.to_string()),
            m.mean_radius_km
                .map_or_else(|| "?".to_string(), |r| r.to_string()),
            m.min_flyby_altitude_km,
            m.model()
        );
    }
    for (k, leg) in plan.legs.iter().enumerate() {
        match leg {
            Ok(p) => {
                let variants: Vec<String> = p
                    .variants
                    .iter()
                    .map(|v| format!("{}{}", v.revs, &v.branch.to_string()[..1]))
                    .collect();
                s += &format!(
                    "leg {} '{}': {} ; depart {} ({:.0} s), tof {:.0} s, |r0| {:.0} km, |rf| {:.0} km, {}; variants {}",
                    k + 1,
                    p.name,
                    p.method,
                    utc_text(p.depart_tdb_s),
                    p.depart_epoch_s,
                    p.tof_s,
                    p.r0.norm(),
                    p.rf.norm(),
                    p.variants[0].direction,
                    variants.join(" ")
                );
                if !p.infeasible.is_empty() {
                    let n: Vec<String> = p.infeasible.iter().map(|(n, _)| n.to_string()).collect();
                    s += &format!(" (N = {} do not fit)", n.join(", "));
                }
                s += "\n";
            }
            Err(i) => s += &format!("problem: {i}\n"),
        }
    }
    s
}
