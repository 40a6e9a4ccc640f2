//! `j2lambert bodies`: the built-in body table.

use super::output::{print_json, print_text};
use super::{CmdResult, Outcome};
use crate::body::Body;

/// Arguments of `j2lambert bodies`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &Args) -> CmdResult {
    let bodies = Body::all_builtin();
    if args.json {
        print_json(&serde_json::json!({ "bodies": bodies }))?;
        return Ok(Outcome::Success);
    }
    let mut s = format!(
        "{:<8} {:>16} {:>12} {:>12}\n",
        "body", "mu (km^3/s^2)", "R (km)", "J2"
    );
    for b in &bodies {
        s += &format!(
            "{:<8} {:>16.9e} {:>12.3} {:>12.6e}\n",
            b.name, b.mu_km3_s2, b.radius_km, b.j2
        );
    }
    print_text(&s)?;
    Ok(Outcome::Success)
}
