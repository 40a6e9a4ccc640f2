//! `j2lambert forms`: the paper's sample-form study (Yang et al. 2022, Sec. III.B) on fresh
//! samples: Table 2 (mean, standard deviation and magnitude-difference coefficient of every
//! variable), Table 3 (the Pearson matrix of each of the eight forms of Eq. 7, outputs as
//! rows) and, with `--train-epochs`, Fig. 3 (the validation MSE per epoch of the same network
//! trained on each form), each with the paper's numbers beside ours where it gives them.
//!
//! Samples: the five-step generator in the paper's Section III box (Table 1: inclination in
//! [0, 1] rad, tof in (0, 1) T, the body's radii) unless the range flags say otherwise. Every
//! form is built from the same samples; a sample that one form cannot use (no mean
//! elements) is left out of all of them. `--json FILE` writes every number (atomically),
//! and with training an SVG chart of the curves beside it (`FILE` with `.svg`, or `--svg`).

mod svg;

use super::parse;
use super::progress::bar;
use super::samples::RangeArgs;
use super::{CmdResult, Outcome};
use crate::body::Body;
use crate::dynamics::PropagationOptions;
use crate::learn::forms::{
    FormSet, PaperForm, Variable, VelocityErrors, build_form_set, paper, variables_matrix,
};
use crate::learn::network::{Activation, MlpConfig, TrainOptions, TrainResult};
use crate::learn::ranges::SampleRanges;
use crate::learn::samples::{Sample, generate_range};
use crate::learn::stats::{ColumnStats, column_stats, pearson_matrix};
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Arguments of `j2lambert forms`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Central body (built-in name).
    #[arg(long, value_parser = parse::body)]
    pub body: Body,
    /// Number of samples to generate (the paper used 100,000).
    #[arg(long, default_value_t = 100_000)]
    pub count: usize,
    /// Seed of the samples.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Train the paper's network (4 x 50 tanh, Adam 1e-3) on every form for this many epochs
    /// and report the validation MSE per epoch (the paper's Fig. 3).
    #[arg(long)]
    pub train_epochs: Option<usize>,
    /// Write every number as JSON to this file (atomically).
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Where to write the SVG chart of the training curves (default: the --json file with
    /// the extension .svg).
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// Leave out samples whose Keplerian velocity error |dv0| exceeds this (km/s); the paper
    /// kept all samples, and so does the default.
    #[arg(long, value_parser = parse::finite)]
    pub max_dv: Option<f64>,
    /// Minibatch size of the training.
    #[arg(long, default_value_t = 1024)]
    pub batch: usize,
    /// Fraction of the samples held out for validation.
    #[arg(long, default_value_t = 0.1)]
    pub validation: f64,
    /// Seed of the training runs (weights, split, batches; the same for every form).
    #[arg(long, default_value_t = 7)]
    pub train_seed: u64,
    /// Threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Range overrides, applied to the paper's Section III box (Table 1).
    #[command(flatten)]
    pub ranges: RangeArgs,
}

/// Table 2 of one variable: our statistics per component.
struct VariableRow {
    var: Variable,
    stats: Vec<ColumnStats>,
}

/// One form's training run.
struct FormRun {
    form: PaperForm,
    result: TrainResult,
    errors: VelocityErrors,
}

pub fn run(args: &Args) -> CmdResult {
    if args.count == 0 {
        bail_input!("--count must be at least 1");
    }
    if args.train_epochs == Some(0) {
        bail_input!("--train-epochs must be at least 1");
    }
    if let Some(p) = &args.json {
        super::output::check_report_target("--json", p)?;
    }
    if let Some(p) = &args.svg {
        super::output::check_report_target("--svg", p)?;
    }
    let ranges = args
        .ranges
        .ranges_from(SampleRanges::table1_for(&args.body.name))?;
    let pool = super::thread_pool(args.threads)?;
    let t0 = std::time::Instant::now();
    let samples = generate(&args.body, &ranges, args.count, args.seed, &pool)?;
    let gen_s = t0.elapsed().as_secs_f64();
    let (kept, cut): (Vec<Sample>, usize) = match args.max_dv {
        Some(m) => {
            let kept: Vec<Sample> = samples
                .into_iter()
                .filter(|s| s.dv0().norm() <= m)
                .collect();
            let cut = args.count - kept.len();
            (kept, cut)
        }
        None => (samples, 0),
    };
    let set = pool.install(|| build_form_set(&args.body, &kept));
    if set.variables.len() < 2 {
        return Err(anyhow::anyhow!(
            "only {} usable samples out of {}; need at least 2",
            set.variables.len(),
            args.count
        )
        .into());
    }
    eprintln!(
        "{} {} samples in {gen_s:.1} s; {} used",
        args.count,
        args.body.name,
        set.variables.len()
    );

    let table2: Vec<VariableRow> = Variable::ALL
        .iter()
        .map(|&var| VariableRow {
            var,
            stats: column_stats(&variables_matrix(&[var], &set.variables), var.width()),
        })
        .collect();
    let table3: Vec<(PaperForm, Vec<Vec<f64>>)> = PaperForm::ALL
        .iter()
        .map(|&f| {
            let (x, y) = f.matrices(&set.variables);
            (f, pearson_matrix(&x, f.inputs(), &y, f.outputs()))
        })
        .collect();

    let mut runs = Vec::new();
    let config = MlpConfig {
        inputs: 1,
        outputs: 3,
        hidden_layers: 4,
        width: 50,
        activation: Activation::Tanh,
    };
    if let Some(epochs) = args.train_epochs {
        let opts = TrainOptions {
            epochs,
            batch_size: args.batch,
            learning_rate: 1e-3,
            validation_fraction: args.validation,
            seed: args.train_seed,
            threads: Some(pool.current_num_threads()),
            progress: false,
            patience: None,
        };
        let pb = bar(PaperForm::ALL.len() as u64, "forms");
        for form in PaperForm::ALL {
            let t = crate::learn::forms::train_form(form, &set.variables, &config, &opts)
                .map_err(super::train::learn_class)?;
            let result = t.result;
            eprintln!(
                "{form}: final validation MSE {:.3e}, best {:.3e} at epoch {}, median velocity \
                 error {:.2} m/s, {:.1} s",
                result.history.last().map_or(f64::NAN, |r| r.validation_mse),
                result.best_validation_mse,
                result.best_epoch,
                t.velocity_errors.median_km_s * 1e3,
                result.seconds
            );
            runs.push(FormRun {
                form,
                result,
                errors: t.velocity_errors,
            });
            pb.inc(1);
        }
        pb.finish_and_clear();
    }

    let mut text = header_text(args, &ranges, &set, cut);
    text.push_str(&table2_text(&table2));
    text.push_str(&table3_text(&table3));
    if !runs.is_empty() {
        text.push_str(&fig3_text(&runs, args.batch));
    }
    let svg_path = match (&args.svg, &args.json) {
        (Some(p), _) => Some(p.clone()),
        (None, Some(j)) => Some(j.with_extension("svg")),
        (None, None) => None,
    };
    let svg_written = match (&svg_path, runs.is_empty()) {
        (Some(p), false) => {
            let series: Vec<(String, Vec<f64>)> = runs
                .iter()
                .map(|r| {
                    (
                        r.form.name().to_string(),
                        r.result.history.iter().map(|h| h.validation_mse).collect(),
                    )
                })
                .collect();
            let chart = svg::line_chart_log_y(
                &format!(
                    "Validation MSE per epoch, {} ({} samples, 4 x 50 tanh, Adam 1e-3)",
                    args.body.name,
                    set.variables.len()
                ),
                "epoch",
                "validation MSE (standardised outputs)",
                &series
                    .iter()
                    .map(|(name, v)| svg::Series {
                        name: name.as_str(),
                        values: v,
                        dash: dash_of(name),
                    })
                    .collect::<Vec<_>>(),
            );
            super::output::write_report("--svg", p, &chart)?;
            writeln!(text, "\nwrote the chart to {}", p.display())?;
            Some(p.clone())
        }
        _ => None,
    };
    if let Some(p) = &args.json {
        let j = report_json(&Report {
            args,
            ranges: &ranges,
            set: &set,
            cut,
            gen_s,
            table2: &table2,
            table3: &table3,
            runs: &runs,
            config: &config,
            svg: svg_written.as_deref(),
        });
        super::output::write_report("--json", p, &format!("{j}\n"))?;
        writeln!(text, "wrote every number to {}", p.display())?;
    }
    super::output::print_text(&text)?;
    Ok(Outcome::Success)
}

/// Solid for Cartesian forms, dashed for spherical, dotted for mean elements.
fn dash_of(name: &str) -> Option<&'static str> {
    if name.ends_with("Sph") {
        Some("7 3")
    } else if name.ends_with("OEm") {
        Some("2 3")
    } else {
        None
    }
}

fn generate(
    body: &Body,
    ranges: &SampleRanges,
    count: usize,
    seed: u64,
    pool: &rayon::ThreadPool,
) -> anyhow::Result<Vec<Sample>> {
    let opts = PropagationOptions::default();
    let pb = bar(count as u64, "samples");
    const CHUNK: usize = 2048;
    let mut out = Vec::with_capacity(count);
    while out.len() < count {
        let n = CHUNK.min(count - out.len());
        let start = out.len() as u64;
        out.extend(pool.install(|| generate_range(body, ranges, seed, start, n, &opts))?);
        pb.set_position(out.len() as u64);
    }
    pb.finish_and_clear();
    Ok(out)
}

/// A number with about 4 significant digits, in a fixed or exponent form by size.
fn g(x: f64) -> String {
    if !x.is_finite() {
        return "-".into();
    }
    let a = x.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-3..1e5).contains(&a) {
        format!("{x:.3e}")
    } else {
        let decimals = (3 - a.log10().floor() as i32).clamp(0, 6) as usize;
        format!("{x:.decimals$}")
    }
}

fn list(v: &[f64]) -> String {
    format!(
        "[{}]",
        v.iter().map(|&x| g(x)).collect::<Vec<_>>().join(", ")
    )
}

fn header_text(args: &Args, r: &SampleRanges, set: &FormSet, cut: usize) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Sample forms (Yang et al. 2022, Sec. III.B): {}, {} samples (seed {}), {} used{}",
        args.body.name,
        args.count,
        args.seed,
        set.variables.len(),
        if cut > 0 || !set.dropped.is_empty() {
            format!(
                " ({} with |dv0| > --max-dv, {} without mean elements)",
                cut,
                set.dropped.len()
            )
        } else {
            String::new()
        }
    );
    let _ = writeln!(
        s,
        "Ranges: rp {}-{} R, ra up to {} R, inclination {}-{} rad, tof ({}, {}) T; RAAN, argp, M \
         uniform in [0, 2 pi).{}",
        r.rp_min_r,
        r.rp_max_r,
        r.ra_max_r,
        r.inc_min_rad,
        r.inc_max_rad,
        r.tof_min_periods,
        r.tof_max_periods,
        if *r == SampleRanges::table1_for(&args.body.name) {
            " (The paper's Table 1.)"
        } else {
            " (Table 1 with overrides.)"
        }
    );
    let _ = writeln!(
        s,
        "Units: positions and a in R = {} km, velocities km/s, drf km, tof days, angles rad \
         (azimuth in (-pi, pi]); oe = mean [a, e, i, RAAN, argp, M].",
        args.body.radius_km
    );
    s
}

fn table2_text(rows: &[VariableRow]) -> String {
    let mut s = String::from(
        "\nTable 2: per variable, mean, standard deviation and magnitude-difference coefficient \
         rho = log10(max|X| / min(|X| > 0)); `paper` rows are the paper's Table 2 (Jupiter).\n",
    );
    for row in rows {
        let ours: [Vec<f64>; 3] = [
            row.stats.iter().map(|c| c.mean).collect(),
            row.stats.iter().map(|c| c.std).collect(),
            row.stats.iter().map(|c| c.rho).collect(),
        ];
        let p = paper::table2(row.var);
        let _ = writeln!(
            s,
            "{:<8} {}\n  ours  mean {}  std {}  rho {}\n  paper mean {}  std {}  rho {}",
            row.var.name(),
            row.var.units(),
            list(&ours[0]),
            list(&ours[1]),
            list(&ours[2]),
            list(p[0]),
            list(p[1]),
            list(p[2])
        );
    }
    s
}

fn matrix_rows(s: &mut String, label: &str, names: &[&str], m: &[Vec<f64>]) {
    for (o, row) in m.iter().enumerate() {
        let _ = write!(s, "  {:<6}{:<8}", if o == 0 { label } else { "" }, names[o]);
        for v in row {
            if v.is_finite() {
                let _ = write!(s, "{v:>8.3}");
            } else {
                let _ = write!(s, "{:>8}", "-");
            }
        }
        s.push('\n');
    }
}

fn row_max_abs(m: &[Vec<f64>]) -> Vec<f64> {
    m.iter()
        .map(|r| {
            r.iter()
                .filter(|v| v.is_finite())
                .fold(0.0f64, |a, v| a.max(v.abs()))
        })
        .collect()
}

fn table3_text(forms: &[(PaperForm, Vec<Vec<f64>>)]) -> String {
    let mut s = String::from(
        "\nTable 3: Pearson correlation of every output (rows) with every input (columns); \
         `paper` rows are the paper's Table 3.\n",
    );
    for (f, m) in forms {
        let names = f.input_names();
        let outs = f.output_names();
        let _ = write!(s, "{} ({} inputs)\n  {:<14}", f, f.inputs(), "");
        for n in &names {
            let _ = write!(s, "{n:>8}");
        }
        s.push('\n');
        matrix_rows(&mut s, "ours", &outs, m);
        let p: Vec<Vec<f64>> = paper::table3(*f).iter().map(|r| r.to_vec()).collect();
        matrix_rows(&mut s, "paper", &outs, &p);
        let _ = writeln!(
            s,
            "  largest |R| per output: ours {}, paper {}",
            list(&row_max_abs(m)),
            list(&row_max_abs(&p))
        );
    }
    s
}

fn final_mse(r: &TrainResult) -> f64 {
    r.history.last().map_or(f64::NAN, |h| h.validation_mse)
}

fn fig3_text(runs: &[FormRun], batch: usize) -> String {
    let epochs = runs
        .iter()
        .map(|r| r.result.history.len())
        .max()
        .unwrap_or(0);
    let mut s = format!(
        "\nFig. 3: validation MSE per epoch (standardised outputs; 4 x 50 tanh, linear output, \
         Adam 1e-3, batch {}; {} training / {} validation rows, the same split for every form). \
         The paper gives this as a figure only; its text: the dv forms reach far lower MSE \
         than the v forms, S_dv1-Sph an order of magnitude above S_dv2-Sph, spherical below \
         Cartesian, S_dv2-Sph best.\n{:>6}",
        batch,
        runs.first().map_or(0, |r| r.result.train_count),
        runs.first().map_or(0, |r| r.result.validation_count),
        "epoch"
    );
    for r in runs {
        let _ = write!(s, "{:>11}", r.form.name());
    }
    s.push('\n');
    let every = if epochs <= 40 { 1 } else { epochs.div_ceil(20) };
    for e in 1..=epochs {
        if e != 1 && e != epochs && e % every != 0 {
            continue;
        }
        let _ = write!(s, "{e:>6}");
        for r in runs {
            match r.result.history.get(e - 1) {
                Some(h) => {
                    let _ = write!(s, "{:>11.3e}", h.validation_mse);
                }
                None => {
                    let _ = write!(s, "{:>11}", "-");
                }
            }
        }
        s.push('\n');
    }
    let mut order: Vec<&FormRun> = runs.iter().collect();
    order.sort_by(|a, b| final_mse(&a.result).total_cmp(&final_mse(&b.result)));
    s.push_str(
        "\nRanked by final validation MSE; |v0 err| is the departure-velocity error of the \
         best-epoch network on the validation rows, m/s (the Keplerian guess alone: median \
         ",
    );
    let _ = writeln!(
        s,
        "{:.2} m/s):",
        runs.first()
            .map_or(f64::NAN, |r| r.errors.keplerian_median_km_s * 1e3)
    );
    let _ = writeln!(
        s,
        "{:>4}  {:<10} {:>12} {:>12} {:>6} {:>12} {:>12} {:>12} {:>9}",
        "rank", "form", "final MSE", "best MSE", "@epoch", "|v0 err| med", "mean", "p90", "seconds"
    );
    for (k, r) in order.iter().enumerate() {
        let _ = writeln!(
            s,
            "{:>4}  {:<10} {:>12.3e} {:>12.3e} {:>6} {:>12.2} {:>12.2} {:>12.2} {:>9.1}",
            k + 1,
            r.form.name(),
            final_mse(&r.result),
            r.result.best_validation_mse,
            r.result.best_epoch,
            r.errors.median_km_s * 1e3,
            r.errors.mean_km_s * 1e3,
            r.errors.p90_km_s * 1e3,
            r.result.seconds
        );
    }
    s
}

fn stats_json(stats: &[ColumnStats]) -> Value {
    json!({
        "mean": stats.iter().map(|c| c.mean).collect::<Vec<_>>(),
        "std": stats.iter().map(|c| c.std).collect::<Vec<_>>(),
        "rho": stats.iter().map(|c| c.rho).collect::<Vec<_>>(),
    })
}

/// Everything `forms --json` writes.
struct Report<'a> {
    args: &'a Args,
    ranges: &'a SampleRanges,
    set: &'a FormSet,
    /// Rows of the set used for the statistics.
    cut: usize,
    /// Sample generation time, s.
    gen_s: f64,
    table2: &'a [VariableRow],
    table3: &'a [(PaperForm, Vec<Vec<f64>>)],
    runs: &'a [FormRun],
    config: &'a MlpConfig,
    svg: Option<&'a Path>,
}

fn report_json(report: &Report) -> Value {
    let Report {
        args,
        ranges,
        set,
        cut,
        gen_s,
        table2,
        table3,
        runs,
        config,
        svg,
    } = *report;
    let t2: Vec<Value> = table2
        .iter()
        .map(|r| {
            let p = paper::table2(r.var);
            json!({
                "variable": r.var.name(),
                "components": r.var.components(),
                "units": r.var.units(),
                "ours": stats_json(&r.stats),
                "paper": {"mean": p[0], "std": p[1], "rho": p[2]},
            })
        })
        .collect();
    let t3: Vec<Value> = table3
        .iter()
        .map(|(f, m)| {
            json!({
                "form": f.name(),
                "inputs": f.input_names(),
                "outputs": f.output_names(),
                "pearson": m,
                "paper": paper::table3(*f),
            })
        })
        .collect();
    let training = if runs.is_empty() {
        Value::Null
    } else {
        json!({
            "network": {
                "hidden_layers": config.hidden_layers,
                "width": config.width,
                "activation": config.activation,
                "output": "linear",
            },
            "optimizer": "adam",
            "learning_rate": 1e-3,
            "batch": args.batch,
            "validation_fraction": args.validation,
            "seed": args.train_seed,
            "standardisation": "z-score of every input and output column",
            "forms": runs.iter().map(|r| json!({
                "form": r.form.name(),
                "inputs": r.form.inputs(),
                "final_validation_mse": final_mse(&r.result),
                "best_validation_mse": r.result.best_validation_mse,
                "best_epoch": r.result.best_epoch,
                "velocity_error_km_s": r.errors,
                "seconds": r.result.seconds,
                "train_rows": r.result.train_count,
                "validation_rows": r.result.validation_count,
                "history": r.result.history.iter().map(|h| json!({
                    "epoch": h.epoch,
                    "train_mse": h.train_mse,
                    "validation_mse": h.validation_mse,
                })).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
        })
    };
    json!({
        "body": args.body,
        "ranges": ranges,
        "ranges_are_table1": *ranges == SampleRanges::table1_for(&args.body.name),
        "seed": args.seed,
        "count": args.count,
        "used": set.variables.len(),
        "left_out_max_dv": cut,
        "max_dv_km_s": args.max_dv,
        "left_out_no_mean_elements": set.dropped.len(),
        "generation_seconds": gen_s,
        "units": {
            "length": format!("R = {} km (positions, a); drf in km", args.body.radius_km),
            "velocity": "km/s",
            "tof": "day",
            "angle": "rad; azimuth in (-pi, pi], elevation in [-pi/2, pi/2], RAAN/argp/M in [0, 2pi)",
        },
        "table2": t2,
        "table3": t3,
        "training": training,
        "svg": svg.map(|p| p.display().to_string()),
    })
}
