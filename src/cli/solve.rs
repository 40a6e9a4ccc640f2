//! `j2lambert solve`: one J2-perturbed Lambert leg, by one or every method, on one or both
//! branches. An invalid leg is bad input (exit status 2); a solution that did not converge is
//! printed and makes the exit status 1.

use super::output::{fmt_vec, print_json, print_text};
use super::parse;
use super::{CliError, CmdResult, Outcome};
use crate::kepler::Branch;
use crate::solve::{
    Leg, Solution, SolutionReport, SolveError, SolveOptions, branches_for, solve_with_model,
};

/// Arguments of `j2lambert solve`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub transfer: super::transfer::TransferArgs,
    /// Complete revolutions N.
    #[arg(long)]
    pub revs: u32,
    /// Keplerian branch to start from: left, right or both (N >= 1; default both), single
    /// (N = 0, the default there).
    #[arg(long, value_parser = parse::branches)]
    pub branch: Option<parse::BranchChoice>,
    /// Method: fast (the default), dnn, sn, hl, or all.
    #[arg(long, default_value = "fast", value_parser = parse::methods)]
    pub method: parse::Methods,
    /// Convergence tolerance on the terminal miss (km).
    #[arg(long, default_value_t = SolveOptions::default().tol_km, value_parser = parse::positive)]
    pub tol_km: f64,
    /// Iteration cap (default: the method's, sn 2000, hl 10000).
    #[arg(long)]
    pub max_iterations: Option<usize>,
    /// Smallest radius the arc may pass at, km (default: the body's radius); an arc below it
    /// is an impact, not a solution.
    #[arg(long)]
    pub min_radius_km: Option<f64>,
    /// Count arcs through the body (below the minimum radius) as converged.
    #[arg(long)]
    pub allow_impact: bool,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub models: super::models::ModelArgs,
}

/// The JSON of one solution (the `solve --json` contract, [`SolutionReport`]).
pub fn solution_json(s: &Solution) -> serde_json::Value {
    serde_json::to_value(SolutionReport::from(s)).expect("a solution report serializes")
}

pub fn run(args: &Args) -> CmdResult {
    let t = &args.transfer;
    let direction = t.direction();
    let branches: Vec<Branch> = match args.branch {
        None | Some(parse::BranchChoice::Both) => branches_for(args.revs).to_vec(),
        Some(parse::BranchChoice::One(b)) => vec![b],
    };
    let opts = SolveOptions {
        tol_km: args.tol_km,
        max_iterations: args.max_iterations,
        allow_impact: args.allow_impact,
        ..SolveOptions::default()
    };
    let lib = if args.method.0.iter().any(|m| m.uses_network()) {
        args.models.library()
    } else {
        Default::default()
    };
    let body = t.body.resolve(None)?;
    let model = lib.guess_for(&body);
    let mut solutions = Vec::new();
    for &branch in &branches {
        let leg = Leg {
            body: body.clone(),
            r0: t.r0,
            rf: t.rf,
            tof_s: t.tof,
            revs: args.revs,
            branch,
            direction,
            normal: t.normal,
            min_radius_km: args.min_radius_km,
        };
        for &method in &args.method.0 {
            solutions.push(solve_with_model(&leg, method, &opts, model).map_err(class)?);
        }
    }
    if args.json {
        let sols: Vec<_> = solutions.iter().map(solution_json).collect();
        print_json(&serde_json::json!({ "solutions": sols }))?;
        return Ok(outcome(&solutions));
    }
    let mut s = format!(
        "body {}  N {}  tof {} s  {}  tolerance {} km\n",
        body.name, args.revs, t.tof, direction, opts.tol_km
    );
    s += &format!(
        "{:<6} {:<6} {:<9} {:<45} {:>12} {:>10} {:>12} {:>10}\n",
        "method",
        "branch",
        "converged",
        "v0 (km/s)",
        "miss (km)",
        "iterations",
        "propagations",
        "time (s)"
    );
    for sol in &solutions {
        s += &format!(
            "{:<6} {:<6} {:<9} {:<45} {:>12.3e} {:>10} {:>12} {:>10.4}\n",
            sol.method.to_string(),
            sol.branch.to_string(),
            if sol.converged { "yes" } else { "no" },
            fmt_vec(&sol.v0, 9),
            sol.miss_km,
            sol.iterations,
            sol.propagations + sol.stm_propagations,
            sol.seconds
        );
    }
    for sol in &solutions {
        if let Some(m) = &sol.message {
            s += &format!("{} {}: {m}\n", sol.method, sol.branch);
        }
    }
    print_text(&s)?;
    Ok(outcome(&solutions))
}

/// An invalid leg is bad input; a Keplerian start that failed (or any other reason a solve
/// could not start) is a failed solve.
pub fn class(e: SolveError) -> CliError {
    match e {
        SolveError::Leg(_) => CliError::input(e),
        _ => CliError::Failed(e.into()),
    }
}

fn outcome(solutions: &[Solution]) -> Outcome {
    let failed = solutions.iter().filter(|s| !s.converged).count();
    if failed == 0 {
        Outcome::Success
    } else {
        Outcome::PartlyFailed(format!(
            "{failed} of {} solution(s) did not converge",
            solutions.len()
        ))
    }
}
