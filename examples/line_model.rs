//! Study of a second guess model for near-degenerate legs (`dv2-line`, gated by `near_line`):
//! generates a pool of Jupiter samples (seed 2), keeps the family-matched ones the gate picks
//! (0.66 % of draws), trains a 4-hidden-layer tanh network on them, and compares the shipped
//! model and the new one on the gated samples of two validation draws (seeds 20221 and 777).
//!
//! Measured (defaults: 2,000,000 draws, 13,124 gated, 4 x 100, 300 epochs; 6 min 47 s on 2
//! cores): on the 10 gated samples of seed 20221 the mean velocity error is 239 m/s for the
//! shipped model and 482 m/s for the gated one, which is worse on 8 of them; on the 81 of seed
//! 777, 1975 against 2228 m/s (worse on 65). So no second model ships.
//!
//! `cargo run --release --example line_model -- [pool] [epochs] [width] [out-dir]`

use j2lambert::Body;
use j2lambert::Vector3;
use j2lambert::dynamics::PropagationOptions;
use j2lambert::learn::dataset::{Recipe, context, train_guess_model};
use j2lambert::learn::features::{SampleForm, near_line};
use j2lambert::learn::igg::GuessModel;
use j2lambert::learn::library::ModelLibrary;
use j2lambert::learn::network::{MlpConfig, TrainOptions};
use j2lambert::learn::samples::{Sample, generate_range};
use std::time::Instant;

fn err(model: &GuessModel, s: &Sample) -> f64 {
    let corr = model.correction(&context(s)).unwrap_or_else(Vector3::zeros);
    (s.v0 - s.v_d - corr).norm()
}

fn main() {
    let mut args = std::env::args().skip(1);
    let pool: usize = args.next().map_or(2_000_000, |s| s.parse().unwrap());
    let epochs: usize = args.next().map_or(300, |s| s.parse().unwrap());
    let width: usize = args.next().map_or(100, |s| s.parse().unwrap());
    let out = args.next();
    let body = Body::builtin("jupiter").unwrap();
    let lib = ModelLibrary::builtin();
    let main_model = &lib.get("jupiter").unwrap().guess;
    let prop = PropagationOptions::default();
    let t = Instant::now();
    let mut gated = Vec::new();
    let chunk = 50_000;
    for start in (0..pool).step_by(chunk) {
        let n = chunk.min(pool - start);
        let s = generate_range(&body, &main_model.ranges, 2, start as u64, n, &prop).unwrap();
        gated.extend(s.into_iter().filter(|s| near_line(&context(s))));
    }
    eprintln!(
        "pool {pool}: {} gated ({:.2} %) in {:.0} s",
        gated.len(),
        100.0 * gated.len() as f64 / pool as f64,
        t.elapsed().as_secs_f64()
    );
    let recipe = Recipe {
        body: body.clone(),
        ranges: main_model.ranges.clone(),
        form: SampleForm::Dv2Line,
        config: MlpConfig {
            width,
            ..MlpConfig::paper()
        },
        options: TrainOptions {
            epochs,
            seed: 1,
            validation_fraction: 0.1,
            progress: true,
            ..TrainOptions::default()
        },
        max_dv_km_s: 100.0,
        matched_only: true,
        sample_seed: 2,
        sample_seconds: None,
    };
    let t = Instant::now();
    let (line, result) = train_guess_model(&recipe, &gated).unwrap();
    eprintln!(
        "trained in {:.0} s, best epoch {} val {:.4}",
        t.elapsed().as_secs_f64(),
        result.best_epoch,
        result.best_validation_mse
    );
    if let Some(dir) = out {
        line.model
            .save(std::path::Path::new(&dir), "jupiter-line")
            .unwrap();
    }
    for (seed, count) in [(20221u64, 1000usize), (777, 10_000)] {
        let val = generate_range(&body, &main_model.ranges, seed, 0, count, &prop).unwrap();
        let (mut main_sum, mut comb_sum, mut kep_sum) = (0.0, 0.0, 0.0);
        let (mut g_main, mut g_line, mut g_kep, mut g) = (0.0, 0.0, 0.0, 0);
        let mut worse = 0;
        for s in &val {
            let em = err(main_model, s);
            main_sum += em;
            kep_sum += s.dv0().norm();
            if near_line(&context(s)) {
                let el = err(&line, s);
                g += 1;
                g_main += em;
                g_line += el;
                g_kep += s.dv0().norm();
                comb_sum += el;
                if el > em {
                    worse += 1;
                }
            } else {
                comb_sum += em;
            }
        }
        let n = val.len() as f64;
        println!(
            "seed {seed}, {count} samples: kepler mean {:.2} m/s, main {:.2}, main+line {:.2}; \
             {g} gated: kepler {:.1} m/s, main {:.1}, line {:.1} (line worse on {worse})",
            1e3 * kep_sum / n,
            1e3 * main_sum / n,
            1e3 * comb_sum / n,
            1e3 * g_kep / g.max(1) as f64,
            1e3 * g_main / g.max(1) as f64,
            1e3 * g_line / g.max(1) as f64,
        );
    }
}
