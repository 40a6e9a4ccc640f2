//! `j2lambert batch`: solves a JSON-lines file of legs in parallel and prints one JSON line per
//! input line, in input order.
//!
//! Input line: `{"id": "c1", "body": "jupiter", "r0": [x, y, z], "rf": [x, y, z], "tof": s,
//! "revs": N}` with optional `"branch": "left" | "right" | "both" | "single"` (default: both
//! for N >= 1), `"prograde": true | false` (default true) and `"normal": [x, y, z]`; other keys
//! are ignored. Output line: `{"id": .., "method": .., "solutions": [{"branch", "converged",
//! "v0", "vf", "miss_km", "iterations", "propagations", "stm_propagations", "seconds",
//! "kepler_v0", "guess_v0", "message"}, ...]}`, one solution per branch; a line that cannot be
//! solved (not JSON, a missing or malformed field, an unknown body, an invalid leg, a failed
//! Keplerian start) gives `{"id": .. or null, "error": "line N: ..."}` and the batch goes on.
//! Numbers are printed by serde_json (shortest round-trip form, full precision). Only unusable
//! arguments and an unreadable input file end the command early (exit status 2); otherwise
//! every line is written, and the exit status is 1 when a line failed or has a solution that
//! did not converge.
//!
//! Cases run on a rayon pool (`--threads`, default: all cores); results stream out in input
//! order as soon as every earlier line is done. A progress bar is drawn on stderr only when
//! stderr is a terminal.

use super::output::print_text;
use super::parse;
use super::{BadInput, CmdResult, Outcome};
use crate::Vector3;
use crate::body::Body;
use crate::kepler::{Branch, Direction};
use crate::learn::library::ModelLibrary;
use crate::solve::{Leg, Method, SolveOptions, branches_for, solve_with_model};
use anyhow::Context;
use rayon::prelude::*;
use serde_json::{Map, Value, json};
use std::collections::BTreeMap;
use std::io::{IsTerminal, Read};
use std::sync::mpsc;

/// Arguments of `j2lambert batch`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// JSON-lines file of legs (`-` for standard input).
    #[arg(long)]
    pub input: String,
    /// Method (one of them).
    #[arg(long)]
    pub method: Method,
    /// Convergence tolerance on the terminal miss (km).
    #[arg(long, default_value_t = SolveOptions::default().tol_km, value_parser = parse::positive)]
    pub tol_km: f64,
    /// Iteration cap (default: the method's).
    #[arg(long)]
    pub max_iterations: Option<usize>,
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Count arcs through the body (below a line's minimum radius) as converged.
    #[arg(long)]
    pub allow_impact: bool,
    #[command(flatten)]
    pub models: super::models::ModelArgs,
}

/// One parsed input line: the legs to solve (one per branch).
struct Case {
    id: Value,
    legs: Vec<Leg>,
}

fn field<'a>(obj: &'a Map<String, Value>, name: &str) -> Result<&'a Value, String> {
    obj.get(name)
        .filter(|v| !v.is_null())
        .ok_or_else(|| format!("field {name}: missing"))
}

fn vec3(name: &str, v: &Value) -> Result<Vector3<f64>, String> {
    let bad = || format!("field {name}: must be an array of 3 finite numbers, got {v}");
    let a = v.as_array().filter(|a| a.len() == 3).ok_or_else(bad)?;
    let mut out = [0.0; 3];
    for (o, x) in out.iter_mut().zip(a) {
        *o = x.as_f64().filter(|x| x.is_finite()).ok_or_else(bad)?;
    }
    Ok(Vector3::new(out[0], out[1], out[2]))
}

fn number(name: &str, v: &Value) -> Result<f64, String> {
    v.as_f64()
        .filter(|x| x.is_finite())
        .ok_or_else(|| format!("field {name}: must be a finite number, got {v}"))
}

/// Parses one line into its legs; the error is worded without the line number.
fn parse_case(text: &str) -> Result<Case, (Value, String)> {
    if text.trim().is_empty() {
        return Err((Value::Null, "empty line (no case)".into()));
    }
    let v: Value = serde_json::from_str(text).map_err(|e| {
        // serde_json's message ends with " at line 1 column C"; within one line, the column
        // is what matters.
        let msg = e.to_string();
        let what = msg
            .rsplit_once(" at line ")
            .map_or(msg.as_str(), |(head, _)| head);
        (
            Value::Null,
            format!("not valid JSON at column {}: {what}", e.column()),
        )
    })?;
    let Some(obj) = v.as_object() else {
        return Err((Value::Null, format!("expected a JSON object, got {v}")));
    };
    let id = obj.get("id").cloned().unwrap_or(Value::Null);
    let fail = |e: String| (id.clone(), e);
    let body_name = field(obj, "body").map_err(fail)?;
    let body = body_name
        .as_str()
        .ok_or_else(|| format!("field body: must be a string, got {body_name}"))
        .and_then(|n| Body::builtin(n).map_err(|e| format!("field body: {e}")))
        .map_err(fail)?;
    let r0 = field(obj, "r0").and_then(|v| vec3("r0", v)).map_err(fail)?;
    let rf = field(obj, "rf").and_then(|v| vec3("rf", v)).map_err(fail)?;
    let tof_s = field(obj, "tof")
        .and_then(|v| number("tof", v))
        .map_err(fail)?;
    let revs_v = field(obj, "revs").map_err(fail)?;
    let revs = revs_v
        .as_u64()
        .and_then(|n| u32::try_from(n).ok())
        .ok_or_else(|| format!("field revs: must be a non-negative integer, got {revs_v}"))
        .map_err(fail)?;
    let branches: Vec<Branch> = match obj.get("branch").filter(|v| !v.is_null()) {
        None => branches_for(revs).to_vec(),
        Some(b) => match b.as_str().map(parse::branches) {
            Some(Ok(parse::BranchChoice::Both)) => branches_for(revs).to_vec(),
            Some(Ok(parse::BranchChoice::One(b))) => vec![b],
            Some(Err(e)) => return Err(fail(format!("field branch: {e}"))),
            None => return Err(fail(format!("field branch: must be a string, got {b}"))),
        },
    };
    let direction = match obj.get("prograde").filter(|v| !v.is_null()) {
        None => Direction::Prograde,
        Some(Value::Bool(true)) => Direction::Prograde,
        Some(Value::Bool(false)) => Direction::Retrograde,
        Some(p) => {
            return Err(fail(format!(
                "field prograde: must be true or false, got {p}"
            )));
        }
    };
    let normal = match obj.get("normal").filter(|v| !v.is_null()) {
        None => None,
        Some(n) => Some(vec3("normal", n).map_err(fail)?),
    };
    let min_radius_km = match obj.get("min_radius_km").filter(|v| !v.is_null()) {
        None => None,
        Some(m) => Some(number("min_radius_km", m).map_err(fail)?),
    };
    let legs: Vec<Leg> = branches
        .into_iter()
        .map(|branch| Leg {
            body: body.clone(),
            r0,
            rf,
            tof_s,
            revs,
            branch,
            direction,
            normal,
            min_radius_km,
        })
        .collect();
    for leg in &legs {
        leg.validate().map_err(|e| fail(e.to_string()))?;
    }
    Ok(Case { id, legs })
}

/// How a line went.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum LineStatus {
    /// Every solution converged.
    Solved,
    /// Solved, but a solution did not converge.
    NotConverged,
    /// An error line.
    Failed,
}

/// Solves one input line into its output line (without the newline).
fn process(
    line_no: usize,
    text: &str,
    method: Method,
    opts: &SolveOptions,
    lib: &ModelLibrary,
) -> (String, LineStatus) {
    let error = |id: Value, e: String| json!({"id": id, "error": format!("line {line_no}: {e}")});
    let (out, status) = match parse_case(text) {
        Err((id, e)) => (error(id, e), LineStatus::Failed),
        Ok(case) => {
            let mut sols = Vec::with_capacity(case.legs.len());
            let mut failed = None;
            let mut converged = true;
            for leg in &case.legs {
                let model = lib.get(&leg.body.name).map(|e| &e.guess);
                match solve_with_model(leg, method, opts, model) {
                    Ok(s) => {
                        converged &= s.converged;
                        // The solve contract without what the line already says (method) or
                        // what would bloat a results file (the residual history).
                        let mut j = super::solve::solution_json(&s);
                        if let Some(o) = j.as_object_mut() {
                            o.remove("method");
                            o.remove("residual_history");
                        }
                        sols.push(j);
                    }
                    Err(e) => {
                        failed = Some(format!("branch {}: {e}", leg.branch));
                        break;
                    }
                }
            }
            match failed {
                Some(e) => (error(case.id, e), LineStatus::Failed),
                None => (
                    json!({"id": case.id, "method": method.to_string(), "solutions": sols}),
                    if converged {
                        LineStatus::Solved
                    } else {
                        LineStatus::NotConverged
                    },
                ),
            }
        }
    };
    (out.to_string(), status)
}

fn read_input(path: &str) -> anyhow::Result<String> {
    if path == "-" {
        let mut s = String::new();
        std::io::stdin()
            .read_to_string(&mut s)
            .context("cannot read the input from standard input")?;
        return Ok(s);
    }
    std::fs::read_to_string(path).with_context(|| format!("cannot read input file '{path}'"))
}

pub fn run(args: &Args) -> CmdResult {
    let text = read_input(&args.input).bad_input()?;
    let lines: Vec<&str> = text.lines().collect();
    let opts = SolveOptions {
        tol_km: args.tol_km,
        max_iterations: args.max_iterations,
        allow_impact: args.allow_impact,
        ..SolveOptions::default()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.unwrap_or(0))
        .build()
        .context("cannot start the worker threads")?;
    let progress = if std::io::stderr().is_terminal() {
        let bar = indicatif::ProgressBar::new(lines.len() as u64);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} legs, {elapsed} elapsed, eta {eta}",
        ) {
            bar.set_style(style);
        }
        bar
    } else {
        indicatif::ProgressBar::hidden()
    };
    let method = args.method;
    let lib = if method.uses_network() {
        args.models.library()
    } else {
        ModelLibrary::default()
    };
    let lib = &lib;
    let (tx, rx) = mpsc::channel::<(usize, (String, LineStatus))>();
    let mut write_result = Ok(());
    let (mut failed, mut not_converged) = (0, 0);
    std::thread::scope(|scope| {
        let lines = &lines;
        let opts = &opts;
        scope.spawn(move || {
            pool.install(|| {
                lines
                    .par_iter()
                    .enumerate()
                    .for_each_with(tx, |tx, (i, text)| {
                        // A closed receiver means output failed; the remaining work is moot.
                        let _ = tx.send((i, process(i + 1, text, method, opts, lib)));
                    });
            });
        });
        // Print in input order as results arrive.
        let mut pending = BTreeMap::new();
        let mut next = 0;
        for (i, (line, status)) in rx {
            progress.inc(1);
            match status {
                LineStatus::Solved => {}
                LineStatus::NotConverged => not_converged += 1,
                LineStatus::Failed => failed += 1,
            }
            pending.insert(i, line);
            let mut chunk = String::new();
            while let Some(line) = pending.remove(&next) {
                chunk += &line;
                chunk.push('\n');
                next += 1;
            }
            if !chunk.is_empty()
                && let Err(e) = print_text(&chunk)
            {
                write_result = Err(e);
                break;
            }
        }
    });
    progress.finish_and_clear();
    write_result?;
    Ok(if failed + not_converged == 0 {
        Outcome::Success
    } else {
        Outcome::PartlyFailed(format!(
            "{} of {} line(s) not solved: {failed} failed, {not_converged} did not converge",
            failed + not_converged,
            lines.len()
        ))
    })
}
