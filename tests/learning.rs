//! Integration tests of the learning machinery: training, candle agreement, model files,
//! standardisation and error reporting.

use j2lambert::learn::{
    Activation, LearnError, MlpConfig, MlpWeights, Model, Precision, Standardizer, TrainOptions,
    TrainResult, forward_candle, train,
};
use j2lambert::rng::Rng;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// A temporary directory under the system temp dir, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new(tag: &str) -> Self {
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let dir = std::env::temp_dir().join(format!(
            "j2lambert-learning-{}-{}-{tag}",
            std::process::id(),
            COUNTER.fetch_add(1, Ordering::Relaxed)
        ));
        std::fs::create_dir_all(&dir).unwrap();
        TempDir(dir)
    }
    fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// `n` rows of 10 inputs uniform in [-1, 1] and 3 smooth outputs.
fn synthetic(n: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let mut rng = Rng::new(seed);
    let mut x = Vec::with_capacity(n * 10);
    let mut y = Vec::with_capacity(n * 3);
    for _ in 0..n {
        let r: Vec<f64> = (0..10).map(|_| rng.range(-1.0, 1.0)).collect();
        y.push((r[0] + 0.5 * r[1]).sin() * r[2].cos() + 0.3 * r[3] * r[4]);
        y.push((r[5] - r[6]).cos() + 0.2 * r[7] * r[7]);
        y.push(r[8].sin() * r[9] + 0.1 * r.iter().sum::<f64>());
        x.extend(r);
    }
    (x, y)
}

fn standardised(n: usize, seed: u64) -> (Vec<f64>, Vec<f64>, Standardizer, Standardizer) {
    let (x, y) = synthetic(n, seed);
    let sx = Standardizer::fit(&x, 10).unwrap();
    let sy = Standardizer::fit(&y, 3).unwrap();
    (
        sx.apply_matrix(&x).unwrap(),
        sy.apply_matrix(&y).unwrap(),
        sx,
        sy,
    )
}

fn small_opts(seed: u64) -> TrainOptions {
    TrainOptions {
        epochs: 25,
        batch_size: 64,
        learning_rate: 1e-3,
        validation_fraction: 0.2,
        seed,
        threads: Some(1),
        progress: false,
        patience: None,
    }
}

/// History without the wall times.
fn losses(r: &TrainResult) -> Vec<(usize, f64, f64)> {
    r.history
        .iter()
        .map(|e| (e.epoch, e.train_mse, e.validation_mse))
        .collect()
}

#[test]
fn training_learns_and_is_deterministic() {
    let (x, y, _, _) = standardised(2000, 11);
    let config = MlpConfig::paper();
    let a = train(&config, &x, &y, &small_opts(5)).unwrap();
    assert_eq!(a.history.len(), 25);
    assert_eq!((a.train_count, a.validation_count), (1600, 400));
    let first = a.history[0].validation_mse;
    let last = a.history.last().unwrap().validation_mse;
    assert!(
        last < first / 5.0,
        "validation MSE only fell from {first} to {last}"
    );
    assert!(a.best_validation_mse <= last);
    assert_eq!(
        a.best_validation_mse,
        a.history[a.best_epoch - 1].validation_mse
    );
    a.weights.validate().unwrap();
    assert_eq!(a.weights.config(), config);

    let b = train(&config, &x, &y, &small_opts(5)).unwrap();
    assert_eq!(losses(&a), losses(&b), "same seed, different history");
    assert_eq!(a.weights, b.weights);

    let c = train(&config, &x, &y, &small_opts(6)).unwrap();
    assert_ne!(losses(&a), losses(&c), "different seeds, same history");
}

#[test]
fn checkpoint_is_the_best_epoch_and_early_stop_works() {
    // Targets independent of the inputs: validation stops improving quickly.
    let mut rng = Rng::new(99);
    let x: Vec<f64> = (0..400 * 10).map(|_| rng.normal()).collect();
    let y: Vec<f64> = (0..400 * 3).map(|_| rng.normal()).collect();
    let config = MlpConfig {
        width: 32,
        hidden_layers: 2,
        activation: Activation::Relu,
        ..MlpConfig::paper()
    };
    let opts = TrainOptions {
        epochs: 300,
        batch_size: 32,
        patience: Some(3),
        ..small_opts(1)
    };
    let r = train(&config, &x, &y, &opts).unwrap();
    assert!(r.history.len() < 300, "no early stop");
    assert_eq!(r.history.len(), r.best_epoch + 3);
    let min = r
        .history
        .iter()
        .map(|e| e.validation_mse)
        .fold(f64::INFINITY, f64::min);
    assert_eq!(r.best_validation_mse, min);
    // The returned weights reproduce the recorded validation loss (f32 vs f64 evaluation).
    let val_rows = &r.validation_rows;
    assert_eq!(val_rows.len(), r.validation_count);
    let mut sorted = val_rows.clone();
    sorted.sort_unstable();
    sorted.dedup();
    assert!(sorted.len() == val_rows.len() && sorted.last() < Some(&400));
    let mut sq = 0.0;
    let mut out = [0.0; 3];
    for &i in val_rows {
        r.weights.forward(&x[i * 10..i * 10 + 10], &mut out);
        sq += out
            .iter()
            .zip(&y[i * 3..i * 3 + 3])
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>();
    }
    let mse = sq / (val_rows.len() * 3) as f64;
    assert!(
        (mse - r.best_validation_mse).abs() < 1e-4 * mse,
        "{mse} vs {}",
        r.best_validation_mse
    );
}

fn random_weights(config: &MlpConfig, seed: u64) -> MlpWeights {
    let mut rng = Rng::new(seed);
    let mut w = MlpWeights::init(config, &mut rng).unwrap();
    for layer in &mut w.layers {
        layer.b.iter_mut().for_each(|b| *b = rng.range(-0.5, 0.5));
    }
    w
}

#[test]
fn hand_written_forward_equals_candle() {
    for act in [Activation::Tanh, Activation::Relu] {
        let config = MlpConfig {
            activation: act,
            ..MlpConfig::paper()
        };
        let w = random_weights(&config, 17);
        let mut rng = Rng::new(18);
        let x: Vec<f64> = (0..64 * 10).map(|_| 2.0 * rng.normal()).collect();
        let c64 = forward_candle(&w, &x, Precision::F64).unwrap();
        let c32 = forward_candle(&w, &x, Precision::F32).unwrap();
        assert_eq!(c64.len(), 64 * 3);
        let mut out = [0.0; 3];
        for (r, row) in x.chunks_exact(10).enumerate() {
            w.forward(row, &mut out);
            for k in 0..3 {
                let (a, b, c) = (out[k], c64[r * 3 + k], c32[r * 3 + k]);
                let scale = a.abs().max(1.0);
                assert!(
                    (a - b).abs() <= 1e-12 * scale,
                    "{act} f64 row {r}: {a} vs {b}"
                );
                assert!(
                    (a - c).abs() <= 1e-5 * scale,
                    "{act} f32 row {r}: {a} vs {c}"
                );
            }
        }
    }
}

fn sample_model() -> Model {
    let config = MlpConfig::paper();
    let (x, y) = synthetic(300, 3);
    let mut model = Model::new(
        random_weights(&config, 21),
        Standardizer::fit(&x, 10).unwrap(),
        Standardizer::fit(&y, 3).unwrap(),
    )
    .unwrap();
    model.meta.extra.insert(
        "body".into(),
        serde_json::json!({"name": "Earth", "j2": 1.08263e-3}),
    );
    model
}

fn message(e: LearnError) -> String {
    e.to_string()
}

#[test]
fn save_load_round_trip_is_bit_identical() {
    let dir = TempDir::new("roundtrip");
    let model = sample_model();
    let (st, js) = model.save(dir.path(), "guess").unwrap();
    assert_eq!(st, dir.path().join("guess.safetensors"));
    assert_eq!(js, dir.path().join("guess.json"));
    let loaded = Model::load(&st, &js).unwrap();
    assert_eq!(loaded, model);
    assert_eq!(loaded.meta.code_version, env!("CARGO_PKG_VERSION"));
    assert_eq!(loaded.meta.extra["body"]["name"], "Earth");
    let from_bytes = Model::load_from_bytes(
        &std::fs::read(&st).unwrap(),
        &std::fs::read(&js).unwrap(),
        "guess",
    )
    .unwrap();
    assert_eq!(from_bytes, model);
    let (x, _) = synthetic(50, 4);
    let (mut a, mut b) = ([0.0; 3], [0.0; 3]);
    for row in x.chunks_exact(10) {
        model.predict(row, &mut a);
        loaded.predict(row, &mut b);
        assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits));
    }
    let batch = loaded.predict_batch(&x).unwrap();
    model.predict(&x[490..], &mut a);
    assert_eq!(&batch[147..], &a);
    // No temporary files left behind.
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
}

#[test]
fn trained_model_round_trip() {
    let (x, y, sx, sy) = standardised(500, 8);
    let opts = TrainOptions {
        epochs: 3,
        ..small_opts(2)
    };
    let config = MlpConfig {
        hidden_layers: 2,
        width: 16,
        ..MlpConfig::paper()
    };
    let r = train(&config, &x, &y, &opts).unwrap();
    let model = Model::from_training(&r, &opts, sx, sy).unwrap();
    assert_eq!(model.meta.training.best_epoch, r.best_epoch);
    assert_eq!(model.meta.training.train_count, 400);
    let dir = TempDir::new("trained");
    let (st, js) = model.save(dir.path(), "m").unwrap();
    assert_eq!(Model::load(&st, &js).unwrap(), model);
}

#[test]
fn broken_model_files_give_clear_errors() {
    let dir = TempDir::new("broken");
    let model = sample_model();
    let (st, js) = model.save(dir.path(), "guess").unwrap();
    let st_bytes = std::fs::read(&st).unwrap();
    let js_text = std::fs::read_to_string(&js).unwrap();

    // Truncated safetensors.
    let cut = dir.path().join("cut.safetensors");
    std::fs::write(&cut, &st_bytes[..st_bytes.len() / 2]).unwrap();
    let e = message(Model::load(&cut, &js).unwrap_err());
    assert!(e.contains("cut.safetensors"), "{e}");
    let e = message(Model::load_from_bytes(&st_bytes[..5], js_text.as_bytes(), "emb").unwrap_err());
    assert!(e.contains("emb.safetensors"), "{e}");

    // Corrupt JSON.
    let bad = dir.path().join("bad.json");
    std::fs::write(&bad, &js_text[..js_text.len() / 2]).unwrap();
    let e = message(Model::load(&st, &bad).unwrap_err());
    assert!(e.contains("bad.json") && e.contains("JSON"), "{e}");

    // Width edited in the JSON: the tensors no longer fit.
    let mut v: serde_json::Value = serde_json::from_str(&js_text).unwrap();
    v["architecture"]["width"] = serde_json::json!(51);
    let wide = dir.path().join("wide.json");
    std::fs::write(&wide, serde_json::to_string(&v).unwrap()).unwrap();
    let e = message(Model::load(&st, &wide).unwrap_err());
    assert!(
        e.contains("guess.safetensors") && e.contains("wide.json") && e.contains("shape"),
        "{e}"
    );

    // Standardizer of the wrong length.
    let mut v: serde_json::Value = serde_json::from_str(&js_text).unwrap();
    v["input_norm"]["mean"].as_array_mut().unwrap().pop();
    let short = dir.path().join("short.json");
    std::fs::write(&short, serde_json::to_string(&v).unwrap()).unwrap();
    let e = message(Model::load(&st, &short).unwrap_err());
    assert!(
        e.contains("short.json") && e.contains("standardizer"),
        "{e}"
    );

    // Missing file.
    let missing = dir.path().join("missing.safetensors");
    let e = message(Model::load(&missing, &js).unwrap_err());
    assert!(e.contains("missing.safetensors"), "{e}");
    let e = message(Model::load(&st, &dir.path().join("nope.json")).unwrap_err());
    assert!(e.contains("nope.json"), "{e}");

    // A JSON that is valid but from an unknown format version.
    let mut v: serde_json::Value = serde_json::from_str(&js_text).unwrap();
    v["format_version"] = serde_json::json!(99);
    let e =
        message(Model::load_from_bytes(&st_bytes, v.to_string().as_bytes(), "future").unwrap_err());
    assert!(e.contains("future.json") && e.contains("99"), "{e}");
}

#[test]
fn standardizer_round_trip_and_constant_column() {
    let mut rng = Rng::new(5);
    let data: Vec<f64> = (0..1000)
        .flat_map(|_| [7.0e3 + 50.0 * rng.normal(), 2.5, -1e-6 * rng.uniform()])
        .collect();
    let s = Standardizer::fit(&data, 3).unwrap();
    assert_eq!((s.mean[1], s.std[1]), (2.5, 1.0));
    let z = s.apply_matrix(&data).unwrap();
    for col in [0, 2] {
        let m: f64 = z.iter().skip(col).step_by(3).sum::<f64>() / 1000.0;
        let v: f64 = z.iter().skip(col).step_by(3).map(|x| x * x).sum::<f64>() / 1000.0;
        assert!(
            m.abs() < 1e-9 && (v - 1.0).abs() < 1e-9,
            "col {col}: {m} {v}"
        );
    }
    assert!(z.iter().skip(1).step_by(3).all(|&v| v == 0.0));
    let back = s.invert_matrix(&z).unwrap();
    for (a, b) in back.iter().zip(&data) {
        assert!((a - b).abs() <= 1e-12 * b.abs().max(1e-6), "{a} vs {b}");
    }
    let rows: Vec<Vec<f64>> = data.chunks(3).map(<[f64]>::to_vec).collect();
    assert_eq!(Standardizer::fit_rows(&rows).unwrap(), s);
}

#[test]
fn training_data_errors() {
    let config = MlpConfig::paper();
    let (mut x, y, _, _) = standardised(100, 1);
    let opts = small_opts(0);

    match train(&config, &x[..995], &y, &opts) {
        Err(LearnError::LengthMismatch { .. }) => {}
        other => panic!("ragged x: {other:?}"),
    }
    match train(&config, &x, &y[..297], &opts) {
        Err(e @ LearnError::LengthMismatch { .. }) => assert!(e.to_string().contains("y")),
        other => panic!("short y: {other:?}"),
    }
    assert!(matches!(
        train(&config, &[], &[], &opts),
        Err(LearnError::EmptyData(_))
    ));

    x[7 * 10 + 3] = f64::NAN;
    match train(&config, &x, &y, &opts) {
        Err(e @ LearnError::NonFinite { row: 7, col: 3, .. }) => {
            let m = e.to_string();
            assert!(
                m.contains("row 7") && m.contains("column 3") && m.contains("x"),
                "{m}"
            );
        }
        other => panic!("NaN: {other:?}"),
    }
    x[7 * 10 + 3] = 0.0;
    let mut y2 = y.clone();
    y2[3 * 3 + 2] = f64::INFINITY;
    assert!(matches!(
        train(&config, &x, &y2, &opts),
        Err(LearnError::NonFinite { row: 3, col: 2, .. })
    ));
    assert!(matches!(
        train(&MlpConfig { width: 0, ..config }, &x, &y, &opts),
        Err(LearnError::InvalidConfig(_))
    ));
}

#[test]
fn non_finite_loss_is_reported_not_panicked() {
    // Targets finite in f32 whose squares overflow f32: the first loss is infinite.
    let (x, mut y, _, _) = standardised(200, 2);
    y.iter_mut().for_each(|v| *v *= 1e30);
    let opts = TrainOptions {
        epochs: 5,
        ..small_opts(0)
    };
    match train(&MlpConfig::paper(), &x, &y, &opts) {
        Err(LearnError::Diverged { epoch: 1, .. }) => {}
        other => panic!("{other:?}"),
    }
    // Values finite in f64 but not representable in f32 are rejected up front.
    y[5] = 1e300;
    match train(&MlpConfig::paper(), &x, &y, &opts) {
        Err(LearnError::NonFinite { row: 1, col: 2, .. }) => {}
        other => panic!("{other:?}"),
    }
}
