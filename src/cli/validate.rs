//! `j2lambert validate`: guess quality of a body's model on fresh samples (the paper's Figs. 7
//! and 8 statistics), for the Keplerian guess and the network-corrected guess.

use super::models::ModelArgs;
use super::output::{print_json, print_text};
use super::parse;
use super::{CliError, CmdResult, Outcome};
use crate::body::Body;
use crate::dynamics::PropagationOptions;
use crate::learn::samples::generate_range;
use crate::learn::validate::{ValidationRow, validate_model};

/// Arguments of `j2lambert validate`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Central body (built-in name).
    #[arg(long, value_parser = parse::body)]
    pub body: Body,
    /// Number of fresh samples.
    #[arg(long, default_value_t = 1000)]
    pub count: usize,
    /// Seed of the fresh samples (use one the model was not trained on).
    #[arg(long, default_value_t = 20221)]
    pub seed: u64,
    /// Threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Print JSON instead of tables.
    #[arg(long)]
    pub json: bool,
    /// Print a Markdown table (for models/README.md).
    #[arg(long)]
    pub markdown: bool,
    #[command(flatten)]
    pub models: ModelArgs,
}

pub fn run(args: &Args) -> CmdResult {
    let lib = args.models.library();
    let entry = lib.get(&args.body.name).ok_or_else(|| {
        CliError::Input(anyhow::anyhow!(
            "no model for body '{}' (library has: {})",
            args.body.name,
            lib.entries
                .iter()
                .map(|e| e.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ))
    })?;
    let model = &entry.guess;
    if !model.matches_body(&args.body) {
        bail_input!(
            "model {} was trained for different constants than body {}",
            entry.source,
            args.body.name
        );
    }
    let pool = super::thread_pool(args.threads)?;
    let opts = PropagationOptions::default();
    let samples = pool
        .install(|| generate_range(&args.body, &model.ranges, args.seed, 0, args.count, &opts))?;
    let (rows, failed) = pool.install(|| validate_model(model, &samples, &opts));
    if args.json {
        print_json(&serde_json::json!({
            "body": args.body.name, "model": entry.source.to_string(), "count": args.count,
            "seed": args.seed, "no_guess": failed, "rows": rows,
        }))?;
        return Ok(Outcome::Success);
    }
    let mut s = format!(
        "{} model ({}), {} fresh samples, seed {}{}\n",
        args.body.name,
        entry.source,
        args.count,
        args.seed,
        if failed > 0 {
            format!(", {failed} whose guess could not be propagated")
        } else {
            String::new()
        }
    );
    s += &table(&rows, args.markdown);
    print_text(&s)?;
    Ok(Outcome::Success)
}

/// The validation table: per revolution count, velocity error and terminal miss of the
/// Keplerian and network guesses (m/s and km), and the network's spherical MAE.
pub fn table(rows: &[ValidationRow], markdown: bool) -> String {
    let head = [
        "revs",
        "n",
        "kep dv med",
        "kep dv mean",
        "kep miss med",
        "dnn dv med",
        "dnn dv mean",
        "dnn dv max",
        "dnn miss med",
        "dnn miss mean",
        "MAE mag km/s",
        "MAE az rad",
        "MAE el rad",
    ];
    let mut lines = Vec::new();
    let cells = |r: &ValidationRow| {
        vec![
            match (r.revs, r.family_matched_only) {
                (_, true) => "matched".to_string(),
                (None, false) => "all".to_string(),
                (Some(n), false) => n.to_string(),
            },
            r.count.to_string(),
            format!("{:.2}", 1e3 * r.kepler.dv_norm.median),
            format!("{:.2}", 1e3 * r.kepler.dv_norm.mean),
            format!("{:.0}", r.kepler.miss_km.median),
            format!("{:.3}", 1e3 * r.network.dv_norm.median),
            format!("{:.2}", 1e3 * r.network.dv_norm.mean),
            format!("{:.1}", 1e3 * r.network.dv_norm.max),
            format!("{:.1}", r.network.miss_km.median),
            format!("{:.0}", r.network.miss_km.mean),
            format!("{:.2e}", r.mae_spherical[0]),
            format!("{:.2e}", r.mae_spherical[1]),
            format!("{:.2e}", r.mae_spherical[2]),
        ]
    };
    if markdown {
        lines.push(format!("| {} |", head.join(" | ")));
        lines.push(format!("|{}", "---|".repeat(head.len())));
        for r in rows {
            lines.push(format!("| {} |", cells(r).join(" | ")));
        }
    } else {
        let w = 13;
        lines.push(
            head.iter()
                .map(|h| format!("{h:>w$}"))
                .collect::<Vec<_>>()
                .join(" "),
        );
        for r in rows {
            lines.push(
                cells(r)
                    .iter()
                    .map(|c| format!("{c:>w$}"))
                    .collect::<Vec<_>>()
                    .join(" "),
            );
        }
        lines.push(
            "velocity errors in m/s, misses in km; 'matched': only the samples whose v_d is of \
             the drawn orbit's own Keplerian family"
                .to_string(),
        );
    }
    lines.join("\n") + "\n"
}
