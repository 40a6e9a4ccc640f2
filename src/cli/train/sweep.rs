//! `j2lambert train --sweep`: the network-size study of Yang et al. 2022, Table 4. Every
//! combination of hidden layers x width x activation is trained on the same dataset (one
//! standardisation) with the same options, hence the same validation split and minibatch
//! order; each run is timed on its own. No model is written.
//!
//! Spec: `--sweep layers=2,3,4 width=20,50,100 activation=relu,tanh`; a key left out takes
//! the value of `--layers`, `--width` or `--activation`. Runs go in the order of Table 4:
//! layers, then width, then activation in the order given.

use crate::learn::LearnError;
use crate::learn::dataset::{Recipe, build_dataset};
use crate::learn::network::{Activation, MlpConfig, train};
use crate::learn::normalize::Standardizer;
use crate::learn::samples::Sample;
use serde::Serialize;
use std::fmt::Write as _;

/// The grid of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepSpec {
    pub layers: Vec<usize>,
    pub widths: Vec<usize>,
    pub activations: Vec<Activation>,
}

impl SweepSpec {
    /// Parses `key=v1,v2,...` items (keys `layers`, `width`, `activation`), each key at most
    /// once; a missing key gets its default.
    pub fn parse(
        items: &[String],
        layers: usize,
        width: usize,
        activation: Activation,
    ) -> anyhow::Result<SweepSpec> {
        let mut spec = SweepSpec {
            layers: vec![layers],
            widths: vec![width],
            activations: vec![activation],
        };
        let mut seen = Vec::new();
        for item in items {
            let (key, values) = item.split_once('=').ok_or_else(|| {
                anyhow::anyhow!(
                    "--sweep {item:?}: expected key=v1,v2 (keys: layers, width, activation)"
                )
            })?;
            let key = key.trim().to_ascii_lowercase();
            if seen.contains(&key) {
                anyhow::bail!("--sweep: {key} given twice");
            }
            let values: Vec<&str> = values
                .split(',')
                .map(str::trim)
                .filter(|v| !v.is_empty())
                .collect();
            if values.is_empty() {
                anyhow::bail!("--sweep {item:?}: no values");
            }
            let sizes = |what: &str| -> anyhow::Result<Vec<usize>> {
                values
                    .iter()
                    .map(|v| {
                        v.parse::<usize>()
                            .map_err(|_| anyhow::anyhow!("--sweep {what}={v}: not a whole number"))
                    })
                    .collect()
            };
            match key.as_str() {
                "layers" => spec.layers = sizes("layers")?,
                "width" | "widths" => spec.widths = sizes("width")?,
                "activation" | "activations" => {
                    spec.activations = values
                        .iter()
                        .map(|v| v.parse::<Activation>().map_err(anyhow::Error::from))
                        .collect::<anyhow::Result<_>>()?
                }
                other => anyhow::bail!(
                    "--sweep: unknown key {other:?} (keys: layers, width, activation)"
                ),
            }
            seen.push(key);
        }
        Ok(spec)
    }

    /// Every (layers, width, activation), in Table 4's order.
    pub fn combinations(&self) -> Vec<(usize, usize, Activation)> {
        let mut out = Vec::new();
        for &l in &self.layers {
            for &w in &self.widths {
                for &a in &self.activations {
                    out.push((l, w, a));
                }
            }
        }
        out
    }
}

/// One run of a sweep.
#[derive(Clone, Debug, Serialize)]
pub struct SweepRow {
    pub hidden_layers: usize,
    pub width: usize,
    pub activation: Activation,
    pub parameters: usize,
    pub epochs: usize,
    /// Validation MSE after the last epoch (the paper's Table 4 column).
    pub final_validation_mse: f64,
    pub best_validation_mse: f64,
    pub best_epoch: usize,
    /// Wall time of the training run, s.
    pub seconds: f64,
}

/// Trains every combination of `spec` on `samples` with the recipe's form, options and
/// outlier cut, `jobs` runs at a time (each on `threads / jobs` threads of the recipe's
/// count, at least one; `jobs = 1` runs them one after another with the recipe's threads).
/// `progress` is told each finished row. The rows come back in the order of
/// [`SweepSpec::combinations`] whatever `jobs` is, and each run's numbers do not depend on it.
pub fn run_sweep(
    recipe: &Recipe,
    samples: &[Sample],
    spec: &SweepSpec,
    jobs: usize,
    progress: impl Fn(&SweepRow) + Sync,
) -> Result<(Vec<SweepRow>, usize), LearnError> {
    use rayon::prelude::*;
    let data = build_dataset(
        recipe.form,
        &recipe.body,
        samples,
        recipe.max_dv_km_s,
        recipe.matched_only,
    );
    if data.rows == 0 {
        return Err(LearnError::EmptyData(format!(
            "no usable samples out of {}",
            samples.len()
        )));
    }
    let xs = Standardizer::fit(&data.x, data.inputs)?.apply_matrix(&data.x)?;
    let ys = Standardizer::fit(&data.y, 3)?.apply_matrix(&data.y)?;
    let jobs = jobs.max(1);
    let mut opts = recipe.options.clone();
    if jobs > 1 {
        let threads = opts.threads.unwrap_or_else(rayon::current_num_threads);
        opts.threads = Some((threads / jobs).max(1));
        opts.progress = false;
    }
    let one = |&(hidden_layers, width, activation): &(usize, usize, Activation)| {
        let config = MlpConfig {
            inputs: data.inputs,
            outputs: 3,
            hidden_layers,
            width,
            activation,
        };
        let r = train(&config, &xs, &ys, &opts)?;
        let row = SweepRow {
            hidden_layers,
            width,
            activation,
            parameters: config.parameter_count(),
            epochs: r.history.len(),
            final_validation_mse: r.history.last().map_or(f64::NAN, |h| h.validation_mse),
            best_validation_mse: r.best_validation_mse,
            best_epoch: r.best_epoch,
            seconds: r.seconds,
        };
        progress(&row);
        Ok(row)
    };
    let combos = spec.combinations();
    let rows = if jobs == 1 {
        combos
            .iter()
            .map(one)
            .collect::<Result<Vec<_>, LearnError>>()?
    } else {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(jobs)
            .build()
            .map_err(|e| LearnError::InvalidOption(format!("thread pool: {e}")))?;
        pool.install(|| {
            combos
                .par_iter()
                .with_max_len(1)
                .map(one)
                .collect::<Result<Vec<_>, LearnError>>()
        })?
    };
    Ok((rows, data.rows))
}

/// The paper's Table 4 (S_dv2-Sph, 200,000 samples, 50,000 epochs, ReLU output layer,
/// TensorFlow on its machine): (hidden layers, width, activation, MSE, training seconds).
const PAPER_TABLE4: [(usize, usize, Activation, f64, f64); 18] = [
    (2, 20, Activation::Relu, 9.423e-05, 762.0),
    (2, 20, Activation::Tanh, 3.286e-05, 839.0),
    (2, 50, Activation::Relu, 1.435e-05, 951.0),
    (2, 50, Activation::Tanh, 1.226e-05, 1084.0),
    (2, 100, Activation::Relu, 9.423e-06, 1210.0),
    (2, 100, Activation::Tanh, 9.163e-06, 1425.0),
    (3, 20, Activation::Relu, 2.423e-06, 1198.0),
    (3, 20, Activation::Tanh, 2.154e-06, 1267.0),
    (3, 50, Activation::Relu, 1.315e-06, 1347.0),
    (3, 50, Activation::Tanh, 1.258e-06, 1523.0),
    (3, 100, Activation::Relu, 5.631e-06, 1746.0),
    (3, 100, Activation::Tanh, 1.226e-06, 1935.0),
    (4, 20, Activation::Relu, 9.423e-06, 1648.0),
    (4, 20, Activation::Tanh, 3.286e-06, 1864.0),
    (4, 50, Activation::Relu, 7.522e-07, 1977.0),
    (4, 50, Activation::Tanh, 4.816e-07, 2186.0),
    (4, 100, Activation::Relu, 6.395e-05, 2361.0),
    (4, 100, Activation::Tanh, 2.861e-05, 2643.0),
];

/// The paper's (MSE, training seconds) for a grid point of its Table 4, if it has one.
pub fn paper_table4(layers: usize, width: usize, activation: Activation) -> Option<(f64, f64)> {
    PAPER_TABLE4
        .iter()
        .find(|p| p.0 == layers && p.1 == width && p.2 == activation)
        .map(|p| (p.3, p.4))
}

/// Index of the row with the lowest final validation MSE.
pub fn best_row(rows: &[SweepRow]) -> Option<usize> {
    rows.iter()
        .enumerate()
        .filter(|(_, r)| r.final_validation_mse.is_finite())
        .min_by(|a, b| {
            a.1.final_validation_mse
                .total_cmp(&b.1.final_validation_mse)
        })
        .map(|(i, _)| i)
}

/// The sweep as Table 4: one line per run, the best marked, with the paper's MSE and time
/// where its Table 4 has the grid point (from its own form, budget and machine, so only the
/// ordering compares, not the numbers).
pub fn table(rows: &[SweepRow]) -> String {
    let best = best_row(rows);
    let mut s = format!(
        "{:>6} {:>6} {:>10} {:>10} {:>7} {:>14} {:>14} {:>6} {:>10}   {:>10} {:>8}\n",
        "layers",
        "width",
        "activation",
        "parameters",
        "epochs",
        "final val MSE",
        "best val MSE",
        "@epoch",
        "train s",
        "paper MSE",
        "paper s"
    );
    for (i, r) in rows.iter().enumerate() {
        let paper = match paper_table4(r.hidden_layers, r.width, r.activation) {
            Some((m, t)) => format!("{m:>10.3e} {t:>8.0}"),
            None => format!("{:>10} {:>8}", "-", "-"),
        };
        let _ = writeln!(
            s,
            "{:>6} {:>6} {:>10} {:>10} {:>7} {:>14.4e} {:>14.4e} {:>6} {:>10.1}   {paper}{}",
            r.hidden_layers,
            r.width,
            r.activation.to_string(),
            r.parameters,
            r.epochs,
            r.final_validation_mse,
            r.best_validation_mse,
            r.best_epoch,
            r.seconds,
            if Some(i) == best { "  <- best" } else { "" }
        );
    }
    let total: f64 = rows.iter().map(|r| r.seconds).sum();
    let _ = writeln!(
        s,
        "{} runs, {total:.1} s of training in all. paper: Yang et al. 2022 Table 4 (S_dv2-Sph, \
         200,000 samples, 50,000 epochs, ReLU output layer, TensorFlow; best 4 x 50 tanh).",
        rows.len()
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spec_parsing() {
        let items: Vec<String> = ["layers=2,3", "activation=relu, tanh"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        let s = SweepSpec::parse(&items, 4, 50, Activation::Tanh).unwrap();
        assert_eq!(s.layers, vec![2, 3]);
        assert_eq!(s.widths, vec![50]);
        assert_eq!(s.activations, vec![Activation::Relu, Activation::Tanh]);
        assert_eq!(s.combinations().len(), 4);
        assert_eq!(s.combinations()[1], (2, 50, Activation::Tanh));
        for bad in ["depth=2", "layers", "layers=x", "activation=gelu", "width="] {
            assert!(
                SweepSpec::parse(&[bad.to_string()], 4, 50, Activation::Tanh).is_err(),
                "{bad}"
            );
        }
        let twice = ["width=2".to_string(), "width=3".to_string()];
        assert!(SweepSpec::parse(&twice, 4, 50, Activation::Tanh).is_err());
        assert_eq!(
            paper_table4(4, 50, Activation::Tanh),
            Some((4.816e-7, 2186.0))
        );
        assert_eq!(paper_table4(1, 50, Activation::Tanh), None);
    }
}
