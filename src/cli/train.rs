//! `j2lambert train`: fit a guess model for one body (the paper's 4 x 50 tanh network by default).
//! Without `--samples` it first generates them, so `j2lambert train --body B` is the whole recipe.
//! With `--sweep` it trains a grid of network shapes instead and prints the paper's Table 4
//! (see [`sweep`]).

mod sweep;

use super::parse;
use super::samples::{RangeArgs, write_samples};
use super::{BadInput, CliError, CmdResult, Outcome};
use crate::body::Body;
use crate::learn::LearnError;
use crate::learn::dataset::{DEFAULT_MAX_DV_KM_S, Recipe, train_guess_model};
use crate::learn::features::SampleForm;
use crate::learn::network::{Activation, MlpConfig, TrainOptions};
use crate::learn::sample_file::read_samples;
use std::path::PathBuf;

/// Arguments of `j2lambert train`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Central body (built-in name), or `any`: the universal set, J2 drawn per sample.
    #[arg(long, value_parser = parse::sample_body)]
    pub body: Body,
    /// Sample file from `j2lambert samples`; generated when absent.
    #[arg(long)]
    pub samples: Option<PathBuf>,
    /// Samples to generate when --samples is absent (default: 200000 for Jupiter, 600000 for
    /// any, 100000 otherwise).
    #[arg(long)]
    pub count: Option<usize>,
    /// Output directory; writes <body>.safetensors and <body>.json.
    #[arg(long, default_value = "models")]
    pub out: PathBuf,
    /// Sample form: dv2-lin (ours, the default; dv2-any for --body any), dv2-rtn, or the
    /// paper's dv2-sph.
    #[arg(long)]
    pub form: Option<SampleForm>,
    /// Hidden layers.
    #[arg(long, default_value_t = 4)]
    pub layers: usize,
    /// Neurons per hidden layer.
    #[arg(long, default_value_t = 50)]
    pub width: usize,
    /// Hidden-layer activation (tanh or relu).
    #[arg(long, default_value = "tanh")]
    pub activation: Activation,
    /// Training epochs (default: 200, 400 for any; with --sweep, 100 per run, so that the paper's 18-run
    /// Table 4 sweep on Jupiter's default 200,000 samples takes about half an hour on 2 cores).
    #[arg(long)]
    pub epochs: Option<usize>,
    /// Minibatch size.
    #[arg(long, default_value_t = 1024)]
    pub batch: usize,
    /// Adam learning rate.
    #[arg(long, default_value_t = 1e-3)]
    pub lr: f64,
    /// Fraction of samples held out for validation.
    #[arg(long, default_value_t = 0.1)]
    pub validation: f64,
    /// Stop after this many epochs without a better validation loss.
    #[arg(long)]
    pub patience: Option<usize>,
    /// Samples with a Keplerian velocity error above this are not trained on (km/s).
    #[arg(long, default_value_t = DEFAULT_MAX_DV_KM_S)]
    pub max_dv: f64,
    /// Train only on samples whose v_d is of the drawn orbit's own Keplerian family (the
    /// others, where J2 leaves that family without a Keplerian solution, label v_d with
    /// another J2 solution of the leg than its own).
    #[arg(long)]
    pub matched_only: bool,
    /// Seed of the training run (weights, split, batches); samples use --sample-seed.
    #[arg(long, default_value_t = 7)]
    pub seed: u64,
    /// Seed of generated samples.
    #[arg(long, default_value_t = 1)]
    pub sample_seed: u64,
    /// Threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Train every combination of network shapes instead of one model, e.g.
    /// `--sweep layers=2,3,4 width=20,50,100 activation=relu,tanh` (the paper's Table 4), and
    /// print hidden layers, width, activation, validation MSE and training time per run; no
    /// model is written. Keys left out take --layers, --width, --activation.
    #[arg(long, num_args = 1.., value_name = "KEY=V1,V2")]
    pub sweep: Vec<String>,
    /// With --sweep: also write the table as JSON to this file (atomically).
    #[arg(long, requires = "sweep")]
    pub sweep_json: Option<PathBuf>,
    /// With --sweep: train this many runs at a time, sharing --threads between them (each
    /// run's times then include the others' competition for memory and cache).
    #[arg(long, default_value_t = 1, requires = "sweep")]
    pub sweep_jobs: usize,
    #[command(flatten)]
    pub ranges: RangeArgs,
}

/// Samples `train --body any` generates when --count is not given (the shipped model's).
pub const UNIVERSAL_COUNT: usize = 600_000;
/// Epochs of `train --body any` when --epochs is not given (the shipped model's: at 200 its
/// validation loss was still falling).
pub const UNIVERSAL_EPOCHS: usize = 400;

/// Epochs of one training run when --epochs is not given.
pub const EPOCHS: usize = 200;
/// Epochs of each run of a --sweep when --epochs is not given.
pub const SWEEP_EPOCHS: usize = 100;

/// A training option or network shape that is not usable is bad input; anything else that
/// goes wrong in training (divergence, candle, a model file) is a failure.
pub fn learn_class(e: LearnError) -> CliError {
    match e {
        LearnError::InvalidConfig(_)
        | LearnError::InvalidOption(_)
        | LearnError::UnknownActivation(_) => CliError::input(e),
        _ => CliError::Failed(e.into()),
    }
}

pub fn run(args: &Args) -> CmdResult {
    if let Some(p) = &args.sweep_json {
        super::output::check_report_target("--sweep-json", p)?;
    }
    let spec = if args.sweep.is_empty() {
        None
    } else {
        if args.sweep_jobs == 0 {
            bail_input!("--sweep-jobs must be at least 1");
        }
        Some(
            sweep::SweepSpec::parse(&args.sweep, args.layers, args.width, args.activation)
                .bad_input()?,
        )
    };
    let universal = args.body.name == crate::learn::ranges::UNIVERSAL;
    let form = args.form.unwrap_or(if universal {
        SampleForm::Dv2Any
    } else {
        SampleForm::Dv2Lin
    });
    if form.is_universal() != universal {
        bail_input!(
            "--form {form} with --body {}: the universal form dv2-any goes with --body any, and \
             --body any with it",
            args.body.name
        );
    }
    let pool = super::thread_pool(args.threads)?;
    let t0 = std::time::Instant::now();
    let (samples, ranges, sample_seed, sample_seconds) = match &args.samples {
        Some(path) => {
            let (header, samples) = read_samples(path).bad_input()?;
            if header.body != args.body {
                bail_input!(
                    "{}: samples are for body '{}', not '{}'",
                    path.display(),
                    header.body.name,
                    args.body.name
                );
            }
            (samples, header.ranges, header.seed, None)
        }
        None => {
            let ranges = args.ranges.ranges(&args.body)?;
            let count = args.count.unwrap_or(match args.body.name.as_str() {
                "jupiter" => 200_000,
                crate::learn::ranges::UNIVERSAL => UNIVERSAL_COUNT,
                _ => 100_000,
            });
            // A sweep writes no model: keep its temporary sample file out of --out.
            let dir = if spec.is_some() {
                std::env::temp_dir()
            } else {
                args.out.clone()
            };
            std::fs::create_dir_all(&dir)?;
            // A fresh directory of our own (removed on drop): a guessable name in a shared
            // temporary directory could be a planted link, which the write would follow.
            let scratch = tempfile::Builder::new()
                .prefix(".j2lambert-samples-")
                .tempdir_in(&dir)?;
            let path = scratch
                .path()
                .join(format!("{}-samples.bin", args.body.name));
            write_samples(&args.body, &ranges, count, args.sample_seed, &path, &pool)?;
            let (_, samples) = read_samples(&path)?;
            scratch.close()?;
            (
                samples,
                ranges,
                args.sample_seed,
                Some(t0.elapsed().as_secs_f64()),
            )
        }
    };
    eprintln!("{} samples of {}", samples.len(), args.body.name);
    let recipe = Recipe {
        body: args.body.clone(),
        ranges,
        form,
        config: MlpConfig {
            inputs: form.inputs(),
            outputs: 3,
            hidden_layers: args.layers,
            width: args.width,
            activation: args.activation,
        },
        options: TrainOptions {
            epochs: args.epochs.unwrap_or(if spec.is_some() {
                SWEEP_EPOCHS
            } else if universal {
                UNIVERSAL_EPOCHS
            } else {
                EPOCHS
            }),
            batch_size: args.batch,
            learning_rate: args.lr,
            validation_fraction: args.validation,
            seed: args.seed,
            threads: Some(pool.current_num_threads()),
            progress: std::io::IsTerminal::is_terminal(&std::io::stderr()),
            patience: args.patience,
        },
        max_dv_km_s: args.max_dv,
        matched_only: args.matched_only,
        sample_seed,
        sample_seconds,
    };
    if let Some(spec) = &spec {
        return run_sweep(args, &recipe, &samples, spec);
    }
    let (guess, result) = train_guess_model(&recipe, &samples).map_err(learn_class)?;
    let (st, js) = guess.model.save(&args.out, &args.body.name)?;
    for r in result
        .history
        .iter()
        .filter(|r| r.epoch == 1 || r.epoch % 25 == 0 || r.epoch == result.history.len())
    {
        eprintln!(
            "epoch {:>5}  train MSE {:.4e}  validation MSE {:.4e}",
            r.epoch, r.train_mse, r.validation_mse
        );
    }
    eprintln!(
        "best epoch {} (validation MSE {:.4e}); training {:.1} s; wrote {} and {}",
        result.best_epoch,
        result.best_validation_mse,
        result.seconds,
        st.display(),
        js.display()
    );
    Ok(Outcome::Success)
}

fn run_sweep(
    args: &Args,
    recipe: &Recipe,
    samples: &[crate::learn::samples::Sample],
    spec: &sweep::SweepSpec,
) -> CmdResult {
    let n = spec.combinations().len();
    eprintln!(
        "sweep: {n} runs of {} epochs on the {} form",
        recipe.options.epochs, recipe.form
    );
    let done = std::sync::atomic::AtomicUsize::new(0);
    let (rows, used) = sweep::run_sweep(recipe, samples, spec, args.sweep_jobs, |r| {
        let k = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        eprintln!(
            "[{k}/{n}] {} x {} {}: final validation MSE {:.4e}, {:.1} s",
            r.hidden_layers, r.width, r.activation, r.final_validation_mse, r.seconds
        );
    })
    .map_err(learn_class)?;
    let mut text = format!(
        "Network sweep (Yang et al. 2022, Table 4): {} form, {used} of {} samples used, {} \
         epochs each, batch {}, Adam lr {}, {} % validation (the same split for every run), \
         {} run(s) at a time on {} thread(s)\n",
        recipe.form,
        samples.len(),
        recipe.options.epochs,
        recipe.options.batch_size,
        recipe.options.learning_rate,
        recipe.options.validation_fraction * 100.0,
        args.sweep_jobs,
        recipe.options.threads.unwrap_or(1)
    );
    text.push_str(&sweep::table(&rows));
    if let Some(p) = &args.sweep_json {
        let j = serde_json::json!({
            "body": recipe.body,
            "form": recipe.form,
            "samples": samples.len(),
            "used": used,
            "options": recipe.options,
            "jobs": args.sweep_jobs,
            "best": sweep::best_row(&rows),
            "rows": rows.iter().map(|r| {
                let paper = sweep::paper_table4(r.hidden_layers, r.width, r.activation);
                let mut v = serde_json::to_value(r).expect("row serialises");
                v["paper_mse"] = serde_json::json!(paper.map(|p| p.0));
                v["paper_seconds"] = serde_json::json!(paper.map(|p| p.1));
                v
            }).collect::<Vec<_>>(),
        });
        super::output::write_report("--sweep-json", p, &format!("{j}\n"))?;
        text.push_str(&format!("wrote {}\n", p.display()));
    }
    super::output::print_text(&text)?;
    Ok(Outcome::Success)
}
