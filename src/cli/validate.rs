//! `j2lambert validate`: guess quality on fresh samples of a body (the paper's Figs. 7 and 8
//! statistics) for the Keplerian guess, the body's own model and the universal model, each
//! table apart, then side by side per N on the same samples.

use super::body_args::BodyArgs;
use super::models::ModelArgs;
use super::output::{print_json, print_text};
use super::samples::RangeArgs;
use super::{CmdResult, Outcome};
use crate::dynamics::PropagationOptions;
use crate::learn::library::LibraryEntry;
use crate::learn::ranges::SampleRanges;
use crate::learn::samples::generate_range;
use crate::learn::validate::{Comparison, ValidationRow, validate_models};

/// Arguments of `j2lambert validate`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub body: BodyArgs,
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
    /// The sampling box: the body's own model's (or its default box), with these overrides;
    /// e.g. `--tof-max-periods 21` for N up to 20.
    #[command(flatten)]
    pub ranges: RangeArgs,
    #[command(flatten)]
    pub models: ModelArgs,
}

pub fn run(args: &Args) -> CmdResult {
    let body = args.body.resolve(None)?;
    let lib = args.models.library();
    let own = lib
        .get(&body.name)
        .filter(|e| !e.guess.is_universal() && e.guess.matches_body(&body));
    let universal = lib.universal();
    if own.is_none() && universal.is_none() {
        bail_input!(
            "no model serves body '{}': it has no model of its own with its constants and the \
             library has no universal model (library has: {})",
            body.name,
            lib.entries
                .iter()
                .map(|e| e.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    let base = own
        .map(|e| e.guess.ranges.clone())
        .unwrap_or_else(|| SampleRanges::default_for(&body.name));
    let ranges = args.ranges.ranges_from(base)?;
    let pool = super::thread_pool(args.threads)?;
    let opts = PropagationOptions::default();
    let samples =
        pool.install(|| generate_range(&body, &ranges, args.seed, 0, args.count, &opts))?;
    let entries: Vec<_> = own.into_iter().chain(universal).collect();
    let chosen = lib.choose(&body);
    let models: Vec<_> = entries.iter().map(|e| &e.guess).collect();
    let (rows, comparison, left_out) =
        pool.install(|| validate_models(&models, &body, &samples, &opts));
    let reports: Vec<_> = entries
        .iter()
        .zip(rows)
        .map(|(e, (rows, failed))| (e, rows, failed))
        .collect();
    let label = |e: &LibraryEntry| {
        if e.guess.is_universal() {
            "universal".to_string()
        } else {
            format!("{} model", e.name)
        }
    };
    if args.json {
        print_json(&serde_json::json!({
            "body": body, "count": args.count, "seed": args.seed, "ranges": ranges,
            "serving": chosen.as_ref().map(|c| serde_json::json!({
                "model": c.entry.name, "reason": c.reason, "why": c.reason.to_string(),
            })),
            "models": reports.iter().map(|(e, rows, failed)| serde_json::json!({
                "name": e.name, "universal": e.guess.is_universal(),
                "source": e.source.to_string(), "no_guess": failed, "rows": rows,
            })).collect::<Vec<_>>(),
            "comparison": {
                "models": entries.iter().map(|e| e.name.clone()).collect::<Vec<_>>(),
                "left_out": left_out,
                "rows": comparison,
            },
        }))?;
        return Ok(Outcome::Success);
    }
    let mut s = String::new();
    for (e, rows, failed) in &reports {
        s += &format!(
            "{} ({}) on {} fresh samples of {}, seed {}{}\n",
            label(e),
            e.source,
            args.count,
            body.name,
            args.seed,
            if *failed > 0 {
                format!(", {failed} whose guess could not be propagated")
            } else {
                String::new()
            }
        );
        s += &table(rows, args.markdown);
        s += "\n";
    }
    let names: Vec<String> = entries.iter().map(|e| label(e)).collect();
    s += &format!(
        "Compared on the same samples ({left_out} left out){}:\n",
        match &chosen {
            Some(c) => format!("; {} is served by {}", body.name, c.reason),
            None => String::new(),
        }
    );
    s += &comparison_table(&comparison, &names, args.markdown);
    print_text(&s)?;
    Ok(Outcome::Success)
}

/// Per N: each guess's median velocity error, its improvement over the Keplerian guess's
/// median, and the same for the mean over the family-matched samples; m/s.
pub fn comparison_table(rows: &[Comparison], names: &[String], markdown: bool) -> String {
    let mut head = vec![
        "revs".to_string(),
        "n".into(),
        "kep dv med".into(),
        "kep mean m.".into(),
        "kep miss".into(),
    ];
    for n in names {
        head.push(format!("{n} med"));
        head.push("x kep".into());
        head.push(format!("{n} mean m."));
        head.push("x kep".into());
        head.push(format!("{n} miss"));
    }
    // With two models (own, then universal): the universal one's improvement factors as a
    // share of the own model's.
    let shares = names.len() == 2;
    if shares {
        head.push("share med".into());
        head.push("share mean".into());
    }
    let ratio = |a: f64, b: f64| {
        if b > 0.0 {
            format!("{:.1}", a / b)
        } else {
            "-".into()
        }
    };
    let body: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            let mut c = vec![
                match (r.revs, r.up_to) {
                    (Some(n), _) => n.to_string(),
                    (None, Some(m)) => format!("0-{m}"),
                    (None, None) => "all".to_string(),
                },
                r.count.to_string(),
                format!("{:.3}", 1e3 * r.kepler.dv_median_km_s),
                format!("{:.2}", 1e3 * r.kepler.dv_mean_matched_km_s),
                format!("{:.0}", r.kepler.miss_median_km),
            ];
            for m in &r.models {
                c.push(format!("{:.4}", 1e3 * m.dv_median_km_s));
                c.push(ratio(r.kepler.dv_median_km_s, m.dv_median_km_s));
                c.push(format!("{:.3}", 1e3 * m.dv_mean_matched_km_s));
                c.push(ratio(r.kepler.dv_mean_matched_km_s, m.dv_mean_matched_km_s));
                c.push(format!("{:.1}", m.miss_median_km));
            }
            if shares {
                // (kep / any) / (kep / own) = own / any.
                let (own, any) = (&r.models[0], &r.models[1]);
                c.push(ratio(own.dv_median_km_s, any.dv_median_km_s));
                c.push(ratio(own.dv_mean_matched_km_s, any.dv_mean_matched_km_s));
            }
            c
        })
        .collect();
    let mut lines = Vec::new();
    if markdown {
        lines.push(format!("| {} |", head.join(" | ")));
        lines.push(format!("|{}", "---|".repeat(head.len())));
        for r in &body {
            lines.push(format!("| {} |", r.join(" | ")));
        }
    } else {
        let w: Vec<usize> = (0..head.len())
            .map(|k| {
                body.iter()
                    .map(|r| r[k].len())
                    .chain([head[k].len()])
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        let line = |r: &[String]| {
            r.iter()
                .zip(&w)
                .map(|(c, w)| format!("{c:>w$}"))
                .collect::<Vec<_>>()
                .join("  ")
        };
        lines.push(line(&head));
        for r in &body {
            lines.push(line(r));
        }
        lines.push(
            "velocity errors in m/s; 'x kep': the Keplerian guess's error over the model's; \
             'mean m.': mean over the family-matched samples; 'miss': median terminal miss, km; \
             'share': the second model's 'x kep' over the first's"
                .to_string(),
        );
    }
    lines.join("\n") + "\n"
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
