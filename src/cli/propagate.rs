//! `j2lambert propagate`: one J2 propagation of a Cartesian state, optionally with the STM.

use super::output::{fmt_vec, json_vec, print_json, print_text};
use super::parse;
use super::{CliError, CmdResult, Outcome};
use crate::Vector3;
use crate::body::Body;
use crate::dynamics::{PropagationError, PropagationOptions, State, propagate, propagate_with_stm};

/// Arguments of `j2lambert propagate`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Central body (built-in name).
    #[arg(long, value_parser = parse::body)]
    pub body: Body,
    /// Initial position x,y,z (km).
    #[arg(long, value_parser = parse::vec3, allow_hyphen_values = true)]
    pub r0: Vector3<f64>,
    /// Initial velocity x,y,z (km/s).
    #[arg(long, value_parser = parse::vec3, allow_hyphen_values = true)]
    pub v0: Vector3<f64>,
    /// Time of flight (s); negative propagates backward.
    #[arg(long, value_parser = parse::finite, allow_hyphen_values = true)]
    pub tof: f64,
    /// Also propagate the 6x6 state-transition matrix.
    #[arg(long)]
    pub stm: bool,
    /// Relative integration tolerance.
    #[arg(long, default_value_t = PropagationOptions::default().rel_tol, value_parser = parse::finite)]
    pub rel_tol: f64,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &Args) -> CmdResult {
    let opts = PropagationOptions {
        rel_tol: args.rel_tol,
        ..PropagationOptions::default()
    };
    let s0 = State::new(args.r0, args.v0);
    let p = if args.stm {
        propagate_with_stm(&args.body, &s0, args.tof, &opts)
    } else {
        propagate(&args.body, &s0, args.tof, &opts)
    }
    .map_err(class)?;
    if args.json {
        let mut j = serde_json::json!({
            "r": json_vec(&p.state.r),
            "v": json_vec(&p.state.v),
            "steps": p.steps,
            "evaluations": p.evaluations,
            "min_radius_km": p.min_radius_km,
            "impact": p.impact,
        });
        if let Some(stm) = &p.stm {
            let rows: Vec<f64> = (0..6)
                .flat_map(|i| (0..6).map(move |k| stm[(i, k)]))
                .collect();
            j["stm"] = serde_json::json!(rows);
        }
        print_json(&j)?;
        return Ok(Outcome::Success);
    }
    let mut s = format!(
        "body {}  tof {} s  rel_tol {:e}\n",
        args.body.name, args.tof, opts.rel_tol
    );
    s += &format!("r  (km)   {}\n", fmt_vec(&p.state.r, 6));
    s += &format!("v  (km/s) {}\n", fmt_vec(&p.state.v, 9));
    s += &format!(
        "steps {} (rejected {}), derivative evaluations {}\n",
        p.steps, p.rejected_steps, p.evaluations
    );
    s += &format!(
        "minimum radius {:.3} km ({:.4} R)\n",
        p.min_radius_km,
        p.min_radius_km / args.body.radius_km
    );
    if p.impact {
        s += &format!(
            "WARNING: the trajectory passes below the surface of {} (R = {} km)\n",
            args.body.name, args.body.radius_km
        );
    }
    if let Some(stm) = &p.stm {
        s += "state-transition matrix d(r,v)_f / d(r,v)_0:\n";
        for i in 0..6 {
            let row: Vec<String> = (0..6).map(|k| format!("{:>14.6e}", stm[(i, k)])).collect();
            s += &format!("  {}\n", row.join(" "));
        }
    }
    print_text(&s)?;
    Ok(Outcome::Success)
}

/// A state, body or option that is not usable is bad input; an integrator failure is not.
fn class(e: PropagationError) -> CliError {
    match e {
        PropagationError::Integration(_) => CliError::Failed(e.into()),
        _ => CliError::input(e),
    }
}
