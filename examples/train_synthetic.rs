//! Times training on a synthetic smooth function (the learning machinery alone, no physics).
//!
//! `cargo run --release --example train_synthetic -- [rows] [epochs] [threads] [batch] [width]`
//! (defaults: 200000 rows, 3 epochs, 2 threads, batch 1024, width 50) trains a 10-width x4-3
//! tanh network (the paper's at width 50) and prints each epoch's losses and wall time.

use j2lambert::learn::{MlpConfig, Standardizer, TrainOptions, train};
use j2lambert::rng::Rng;

fn arg(i: usize, default: usize) -> usize {
    std::env::args()
        .nth(i)
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

fn main() -> anyhow::Result<()> {
    let (rows, epochs, threads, batch) = (arg(1, 200_000), arg(2, 3), arg(3, 2), arg(4, 1024));
    let width = arg(5, 50);
    let mut rng = Rng::new(1);
    let mut x = Vec::with_capacity(rows * 10);
    let mut y = Vec::with_capacity(rows * 3);
    for _ in 0..rows {
        let r: Vec<f64> = (0..10).map(|_| rng.range(-1.0, 1.0)).collect();
        y.push((r[0] + 0.5 * r[1]).sin() * r[2].cos() + 0.3 * r[3] * r[4]);
        y.push((r[5] - r[6]).cos() + 0.2 * r[7] * r[7]);
        y.push(r[8].sin() * r[9] + 0.1 * r.iter().sum::<f64>());
        x.extend(r);
    }
    let x = Standardizer::fit(&x, 10)?.apply_matrix(&x)?;
    let y = Standardizer::fit(&y, 3)?.apply_matrix(&y)?;
    let opts = TrainOptions {
        epochs,
        batch_size: batch,
        threads: Some(threads),
        progress: true,
        ..TrainOptions::default()
    };
    let config = MlpConfig {
        width,
        ..MlpConfig::paper()
    };
    let r = train(&config, &x, &y, &opts)?;
    println!(
        "{config}: {} train / {} validation rows, batch {batch}, {threads} threads",
        r.train_count, r.validation_count
    );
    for e in &r.history {
        println!(
            "epoch {:3}  train {:.4e}  validation {:.4e}  {:.3} s",
            e.epoch, e.train_mse, e.validation_mse, e.seconds
        );
    }
    println!(
        "total {:.3} s, best epoch {} (validation {:.4e})",
        r.seconds, r.best_epoch, r.best_validation_mse
    );
    Ok(())
}
