//! `j2lambert train`: fit a guess model for one body (the paper's 4 x 50 tanh network by default).
//! Without `--samples` it first generates them, so `j2lambert train --body B` is the whole recipe.

use super::parse;
use super::samples::{RangeArgs, write_samples};
use crate::body::Body;
use crate::learn::dataset::{DEFAULT_MAX_DV_KM_S, Recipe, train_guess_model};
use crate::learn::features::SampleForm;
use crate::learn::network::{Activation, MlpConfig, TrainOptions};
use crate::learn::sample_file::read_samples;
use std::path::PathBuf;

/// Arguments of `j2lambert train`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Central body (built-in name).
    #[arg(long, value_parser = parse::body)]
    pub body: Body,
    /// Sample file from `j2lambert samples`; generated when absent.
    #[arg(long)]
    pub samples: Option<PathBuf>,
    /// Samples to generate when --samples is absent (default: 200000 for Jupiter, 100000 otherwise).
    #[arg(long)]
    pub count: Option<usize>,
    /// Output directory; writes <body>.safetensors and <body>.json.
    #[arg(long, default_value = "models")]
    pub out: PathBuf,
    /// Sample form: dv2-lin (ours, the default), dv2-rtn, or the paper's dv2-sph.
    #[arg(long, default_value = "dv2-lin")]
    pub form: SampleForm,
    /// Hidden layers.
    #[arg(long, default_value_t = 4)]
    pub layers: usize,
    /// Neurons per hidden layer.
    #[arg(long, default_value_t = 50)]
    pub width: usize,
    /// Hidden-layer activation (tanh or relu).
    #[arg(long, default_value = "tanh")]
    pub activation: Activation,
    /// Training epochs.
    #[arg(long, default_value_t = 200)]
    pub epochs: usize,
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
    /// Seed of the training run (weights, split, batches); samples use --sample-seed.
    #[arg(long, default_value_t = 7)]
    pub seed: u64,
    /// Seed of generated samples.
    #[arg(long, default_value_t = 1)]
    pub sample_seed: u64,
    /// Threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    #[command(flatten)]
    pub ranges: RangeArgs,
}

pub fn run(args: &Args) -> anyhow::Result<()> {
    let pool = super::thread_pool(args.threads)?;
    let t0 = std::time::Instant::now();
    let (samples, ranges, sample_seed, sample_seconds) = match &args.samples {
        Some(path) => {
            let (header, samples) = read_samples(path)?;
            if header.body != args.body {
                anyhow::bail!(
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
            let count = args.count.unwrap_or(if args.body.name == "jupiter" {
                200_000
            } else {
                100_000
            });
            std::fs::create_dir_all(&args.out)?;
            let path = args.out.join(format!("{}-samples.bin", args.body.name));
            write_samples(&args.body, &ranges, count, args.sample_seed, &path, &pool)?;
            let (_, samples) = read_samples(&path)?;
            std::fs::remove_file(&path)?;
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
        form: args.form,
        config: MlpConfig {
            inputs: args.form.inputs(),
            outputs: 3,
            hidden_layers: args.layers,
            width: args.width,
            activation: args.activation,
        },
        options: TrainOptions {
            epochs: args.epochs,
            batch_size: args.batch,
            learning_rate: args.lr,
            validation_fraction: args.validation,
            seed: args.seed,
            threads: Some(pool.current_num_threads()),
            progress: std::io::IsTerminal::is_terminal(&std::io::stderr()),
            patience: args.patience,
        },
        max_dv_km_s: args.max_dv,
        sample_seed,
        sample_seconds,
    };
    let (guess, result) = train_guess_model(&recipe, &samples)?;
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
    Ok(())
}
