//! The network architecture and its training with candle on the CPU.
//!
//! Training runs in `f32` (about twice as fast as `f64` on the CPU, and ample for a network
//! whose outputs seed a Newton-type shooting iteration); the best checkpoint is copied out
//! as `f64` [`MlpWeights`] for the exact, allocation-free inference pass. The hidden tanh is
//! a custom candle op (`tanh_f32`, a few ulp from the true tanh) because libm's `tanhf`
//! took half of the training time.
//!
//! Determinism: candle's own random initialisation cannot be seeded, so the weights are
//! drawn from the crate's [`Rng`] ([`MlpWeights::init`]), and the validation split and the
//! minibatch order come from it too. candle's CPU kernels (gemm, element-wise ops,
//! reductions) do not depend on thread scheduling, so the same seed, data and options give
//! an identical [`TrainResult::history`].
//!
//! Threads: with [`TrainOptions::threads`] set, the whole run executes inside a dedicated
//! rayon pool of that many threads (`ThreadPool::install`). candle 0.9's CPU backend does
//! its parallel work (the gemm matrix products) through rayon's *current* pool, and so does
//! the tanh op on large tensors, so the pool bounds them; candle's other element-wise ops
//! run on the calling thread. gemm splits a product into as many tasks as
//! `RAYON_NUM_THREADS` or the number of cores says; the pool runs those tasks on at most
//! `threads` threads. (Measured: `threads: Some(1)` keeps the process at 100 % of one core,
//! `Some(2)` lets it use more.)

pub use super::architecture::{Activation, MlpConfig};
use super::inference::MlpWeights;
use super::{LearnError, check_finite};
use crate::rng::Rng;
use candle_core::{DType, Device, Tensor, Var};
use candle_nn::{AdamW, Linear, Module, Optimizer, ParamsAdamW};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// How to train. [`Default`] gives the paper-like settings: 100 epochs, batch 1024,
/// learning rate 1e-3, 10 % validation, seed 0, all cores, no progress bar, no early stop.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainOptions {
    /// Maximum number of passes over the training rows (positive).
    pub epochs: usize,
    /// Rows per minibatch (positive; the last batch of an epoch may be smaller).
    pub batch_size: usize,
    /// Adam step size (positive, finite).
    pub learning_rate: f64,
    /// Fraction of the rows held out for validation, in (0, 1); at least one row must land
    /// on each side.
    pub validation_fraction: f64,
    /// Seed of the split, the initial weights and the minibatch order.
    pub seed: u64,
    /// Compute threads; `None` uses candle's default (rayon's global pool).
    pub threads: Option<usize>,
    /// Show an indicatif progress bar on stderr.
    pub progress: bool,
    /// Stop after this many epochs without a validation improvement; `None` never stops
    /// early.
    pub patience: Option<usize>,
}

impl Default for TrainOptions {
    fn default() -> Self {
        TrainOptions {
            epochs: 100,
            batch_size: 1024,
            learning_rate: 1e-3,
            validation_fraction: 0.1,
            seed: 0,
            threads: None,
            progress: false,
            patience: None,
        }
    }
}

/// One epoch of training.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpochRecord {
    /// 1-based epoch number.
    pub epoch: usize,
    /// Mean squared error over the epoch's minibatches (row-weighted mean of the batch
    /// losses, taken while the weights were moving), over all outputs.
    pub train_mse: f64,
    /// Mean squared error on the validation rows after the epoch, over all outputs.
    pub validation_mse: f64,
    /// Wall time of the epoch including validation.
    pub seconds: f64,
}

/// What [`train`] returns.
#[derive(Clone, Debug)]
pub struct TrainResult {
    /// The weights at the epoch with the lowest validation MSE, as `f64`.
    pub weights: MlpWeights,
    /// 1-based epoch of `weights`.
    pub best_epoch: usize,
    /// Validation MSE of `weights` (as measured in `f32` during training).
    pub best_validation_mse: f64,
    /// Every epoch run (fewer than `epochs` after an early stop).
    pub history: Vec<EpochRecord>,
    /// Wall time of the whole run.
    pub seconds: f64,
    /// Rows trained on.
    pub train_count: usize,
    /// Rows held out for validation.
    pub validation_count: usize,
    /// Indices (into the rows of `x` and `y`) of the validation rows, in split order: lets
    /// the caller evaluate its own metrics on exactly the held-out samples.
    pub validation_rows: Vec<usize>,
}

/// Floating-point precision of a candle evaluation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Precision {
    /// Single precision (what training uses).
    F32,
    /// Double precision (matches [`MlpWeights::forward`] to rounding).
    F64,
}

impl Precision {
    fn dtype(self) -> DType {
        match self {
            Precision::F32 => DType::F32,
            Precision::F64 => DType::F64,
        }
    }
}

/// The same network as candle layers, for batch evaluation and for checking the
/// hand-written pass against candle.
pub struct CandleMlp {
    layers: Vec<Linear>,
    activation: Activation,
    inputs: usize,
    outputs: usize,
    dtype: DType,
}

fn tensor_from_f64(v: &[f64], shape: &[usize], dtype: DType) -> candle_core::Result<Tensor> {
    match dtype {
        DType::F64 => Tensor::from_slice(v, shape, &Device::Cpu),
        _ => {
            let v: Vec<f32> = v.iter().map(|&x| x as f32).collect();
            Tensor::from_vec(v, shape, &Device::Cpu)
        }
    }
}

/// Single-precision tanh, accurate to a few ulp (Cephes' `tanhf`): an odd polynomial below
/// 0.625, `1 - 2 / (exp(2|x|) + 1)` above, exactly +-1 beyond 9. libm's `tanhf` took half
/// of the training time.
#[inline]
pub(crate) fn tanh_f32(x: f32) -> f32 {
    let z = x.abs();
    if z > 9.0 {
        1.0f32.copysign(x)
    } else if z >= 0.625 {
        (1.0 - 2.0 / ((2.0 * z).exp() + 1.0)).copysign(x)
    } else if z == 0.0 {
        x
    } else {
        let s = x * x;
        let p = (((-5.704_988_7e-3 * s + 2.063_909e-2) * s - 5.373_971_6e-2) * s + 1.333_144_2e-1)
            * s
            - 3.333_328e-1;
        x + p * s * x
    }
}

/// Elements per rayon task in [`FastTanh`]; smaller arrays stay on the calling thread.
const TANH_CHUNK: usize = 16 * 1024;

fn map_tanh<T: Copy + Send + Sync + Default>(v: &[T], f: fn(T) -> T) -> Vec<T> {
    use rayon::prelude::*;
    let mut out = vec![T::default(); v.len()];
    if v.len() <= TANH_CHUNK {
        out.iter_mut().zip(v).for_each(|(o, &x)| *o = f(x));
    } else {
        out.par_chunks_mut(TANH_CHUNK)
            .zip(v.par_chunks(TANH_CHUNK))
            .for_each(|(o, x)| o.iter_mut().zip(x).for_each(|(o, &x)| *o = f(x)));
    }
    out
}

/// tanh as a candle custom op: [`tanh_f32`] / [`inference::tanh`](super::inference::tanh)
/// element-wise (in the current rayon pool for large tensors), gradient `1 - tanh^2` from the
/// saved result. Used by training; [`CandleMlp`] keeps candle's own tanh as an independent
/// reference.
struct FastTanh;

impl candle_core::CustomOp1 for FastTanh {
    fn name(&self) -> &'static str {
        "j2lambert-tanh"
    }

    fn cpu_fwd(
        &self,
        storage: &candle_core::CpuStorage,
        layout: &candle_core::Layout,
    ) -> candle_core::Result<(candle_core::CpuStorage, candle_core::Shape)> {
        use candle_core::CpuStorage;
        let (start, end) = layout
            .contiguous_offsets()
            .ok_or_else(|| candle_core::Error::Msg("tanh: non-contiguous input".into()))?;
        let out = match storage {
            CpuStorage::F32(v) => CpuStorage::F32(map_tanh(&v[start..end], tanh_f32)),
            CpuStorage::F64(v) => CpuStorage::F64(map_tanh(&v[start..end], super::inference::tanh)),
            _ => return Err(candle_core::Error::Msg("tanh: f32 or f64 only".into())),
        };
        Ok((out, layout.shape().clone()))
    }

    fn bwd(
        &self,
        _arg: &Tensor,
        res: &Tensor,
        grad_res: &Tensor,
    ) -> candle_core::Result<Option<Tensor>> {
        Ok(Some(grad_res.mul(&res.sqr()?.affine(-1.0, 1.0)?)?))
    }
}

/// Which tanh a candle forward pass uses.
#[derive(Clone, Copy)]
enum TanhImpl {
    /// candle's (libm) tanh.
    Candle,
    /// [`FastTanh`].
    Fast,
}

fn mlp_forward(
    layers: &[Linear],
    act: Activation,
    x: &Tensor,
    tanh: TanhImpl,
) -> candle_core::Result<Tensor> {
    let mut h = x.clone();
    let last = layers.len() - 1;
    for (l, layer) in layers.iter().enumerate() {
        h = layer.forward(&h)?;
        if l < last {
            h = match (act, tanh) {
                (Activation::Tanh, TanhImpl::Candle) => h.tanh()?,
                (Activation::Tanh, TanhImpl::Fast) => h.contiguous()?.apply_op1(FastTanh)?,
                (Activation::Relu, _) => h.relu()?,
            };
        }
    }
    Ok(h)
}

impl CandleMlp {
    /// Copies `weights` into candle tensors of the given precision.
    pub fn new(weights: &MlpWeights, precision: Precision) -> Result<Self, LearnError> {
        weights.validate()?;
        let dtype = precision.dtype();
        let layers = weights
            .layers
            .iter()
            .map(|l| {
                Ok(Linear::new(
                    tensor_from_f64(&l.w, &[l.outputs, l.inputs], dtype)?,
                    Some(tensor_from_f64(&l.b, &[l.outputs], dtype)?),
                ))
            })
            .collect::<candle_core::Result<Vec<_>>>()?;
        Ok(CandleMlp {
            layers,
            activation: weights.activation,
            inputs: weights.inputs(),
            outputs: weights.outputs(),
            dtype,
        })
    }

    /// Evaluates a row-major batch (`x.len()` a positive multiple of the input count);
    /// returns the row-major outputs.
    pub fn forward(&self, x: &[f64]) -> Result<Vec<f64>, LearnError> {
        if x.is_empty() || !x.len().is_multiple_of(self.inputs) {
            return Err(LearnError::LengthMismatch {
                what: format!("candle input batch of {} columns", self.inputs),
                expected: x.len().div_ceil(self.inputs).max(1) * self.inputs,
                got: x.len(),
            });
        }
        let rows = x.len() / self.inputs;
        let xt = tensor_from_f64(x, &[rows, self.inputs], self.dtype)?;
        let y = mlp_forward(&self.layers, self.activation, &xt, TanhImpl::Candle)?;
        let y = y.to_dtype(DType::F64)?.flatten_all()?.to_vec1::<f64>()?;
        debug_assert_eq!(y.len(), rows * self.outputs);
        Ok(y)
    }
}

/// Evaluates `weights` with candle on a row-major batch `x`; see [`CandleMlp`].
pub fn forward_candle(
    weights: &MlpWeights,
    x: &[f64],
    precision: Precision,
) -> Result<Vec<f64>, LearnError> {
    CandleMlp::new(weights, precision)?.forward(x)
}

fn check_options(opts: &TrainOptions) -> Result<(), LearnError> {
    let bad = |m: String| Err(LearnError::InvalidOption(m));
    if opts.epochs == 0 {
        return bad("epochs must be positive".into());
    }
    if opts.batch_size == 0 {
        return bad("batch_size must be positive".into());
    }
    if !(opts.learning_rate.is_finite() && opts.learning_rate > 0.0) {
        return bad(format!(
            "learning_rate = {}, must be positive and finite",
            opts.learning_rate
        ));
    }
    if !(opts.validation_fraction > 0.0 && opts.validation_fraction < 1.0) {
        return bad(format!(
            "validation_fraction = {}, must be in (0, 1)",
            opts.validation_fraction
        ));
    }
    if opts.threads == Some(0) {
        return bad("threads must be positive".into());
    }
    if opts.patience == Some(0) {
        return bad("patience must be positive (or None)".into());
    }
    Ok(())
}

/// Trains an MLP of architecture `config` on `x` (row-major, `n x config.inputs`) and `y`
/// (`n x config.outputs`), both already standardised (see
/// [`Standardizer`](super::Standardizer)).
///
/// A seeded shuffle of the rows holds out `validation_fraction` of them (rounded, at least
/// one row on each side). Each epoch shuffles the training rows, runs Adam (learning rate
/// `learning_rate`, betas 0.9/0.999, eps 1e-8, no weight decay) on the MSE of each
/// minibatch, then measures the validation MSE; the weights of the best validation epoch
/// are returned. Errors (never panics) on empty or mis-sized data, a non-finite value or one
/// beyond the `f32` range (naming its row and column), bad options, or a loss that turns
/// non-finite ([`LearnError::Diverged`]).
pub fn train(
    config: &MlpConfig,
    x: &[f64],
    y: &[f64],
    opts: &TrainOptions,
) -> Result<TrainResult, LearnError> {
    config.validate()?;
    check_options(opts)?;
    if x.is_empty() || y.is_empty() {
        return Err(LearnError::EmptyData("no training rows".into()));
    }
    if !x.len().is_multiple_of(config.inputs) {
        return Err(LearnError::LengthMismatch {
            what: format!("x ({} inputs per row)", config.inputs),
            expected: x.len().div_ceil(config.inputs) * config.inputs,
            got: x.len(),
        });
    }
    let n = x.len() / config.inputs;
    if y.len() != n * config.outputs {
        return Err(LearnError::LengthMismatch {
            what: format!("y ({n} rows of x times {} outputs per row)", config.outputs),
            expected: n * config.outputs,
            got: y.len(),
        });
    }
    check_finite("x", x, config.inputs)?;
    check_finite("y", y, config.outputs)?;
    check_f32_range("x", x, config.inputs)?;
    check_f32_range("y", y, config.outputs)?;
    let n_val = (n as f64 * opts.validation_fraction).round() as usize;
    if n_val == 0 || n_val >= n {
        return Err(LearnError::InvalidOption(format!(
            "{n} rows with validation_fraction {} leave {n_val} for validation and {} for \
             training; both need at least one",
            opts.validation_fraction,
            n - n_val.min(n)
        )));
    }
    match opts.threads {
        None => train_inner(config, x, y, n, n_val, opts),
        Some(t) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .thread_name(|i| format!("j2l-train-{i}"))
                .build()
                .map_err(|e| LearnError::InvalidOption(format!("thread pool: {e}")))?;
            pool.install(|| train_inner(config, x, y, n, n_val, opts))
        }
    }
}

/// Training runs in f32: a value beyond `f32::MAX` would silently become infinite.
fn check_f32_range(what: &str, data: &[f64], ncols: usize) -> Result<(), LearnError> {
    match data.iter().position(|v| v.abs() > f64::from(f32::MAX)) {
        None => Ok(()),
        Some(i) => Err(LearnError::NonFinite {
            what: format!("{what} (as f32 for training)"),
            row: i / ncols,
            col: i % ncols,
            value: data[i],
        }),
    }
}

/// Gathers rows `idx` of a row-major f64 matrix into an f32 buffer.
fn gather(src: &[f64], ncols: usize, idx: &[usize], dst: &mut Vec<f32>) {
    dst.clear();
    for &i in idx {
        dst.extend(src[i * ncols..(i + 1) * ncols].iter().map(|&v| v as f32));
    }
}

/// Copies the candle parameters out as f64 weights.
fn extract(vars: &[(Var, Var)], template: &MlpWeights) -> Result<MlpWeights, LearnError> {
    let mut out = template.clone();
    for (layer, (w, b)) in out.layers.iter_mut().zip(vars) {
        let wv = w.as_tensor().flatten_all()?.to_vec1::<f32>()?;
        let bv = b.as_tensor().to_vec1::<f32>()?;
        layer.w = wv.into_iter().map(f64::from).collect();
        layer.b = bv.into_iter().map(f64::from).collect();
    }
    Ok(out)
}

/// Rows per chunk when evaluating the validation set.
const EVAL_CHUNK: usize = 8192;

fn train_inner(
    config: &MlpConfig,
    x: &[f64],
    y: &[f64],
    n: usize,
    n_val: usize,
    opts: &TrainOptions,
) -> Result<TrainResult, LearnError> {
    let start = Instant::now();
    let (ni, no) = (config.inputs, config.outputs);
    let dev = Device::Cpu;

    let mut rows: Vec<usize> = (0..n).collect();
    Rng::stream(opts.seed, 0).shuffle(&mut rows);
    let (val_rows, train_rows) = rows.split_at(n_val);
    let n_train = train_rows.len();

    let mut buf = Vec::new();
    gather(x, ni, val_rows, &mut buf);
    let val_x = Tensor::from_slice(&buf, (n_val, ni), &dev)?;
    gather(y, no, val_rows, &mut buf);
    let val_y = Tensor::from_slice(&buf, (n_val, no), &dev)?;

    let init = MlpWeights::init(config, &mut Rng::stream(opts.seed, 1))?;
    let vars = init
        .layers
        .iter()
        .map(|l| {
            let w: Vec<f32> = l.w.iter().map(|&v| v as f32).collect();
            let b: Vec<f32> = l.b.iter().map(|&v| v as f32).collect();
            Ok((
                Var::from_tensor(&Tensor::from_vec(w, (l.outputs, l.inputs), &dev)?)?,
                Var::from_tensor(&Tensor::from_vec(b, l.outputs, &dev)?)?,
            ))
        })
        .collect::<candle_core::Result<Vec<_>>>()?;
    let layers: Vec<Linear> = vars
        .iter()
        .map(|(w, b)| Linear::new(w.as_tensor().clone(), Some(b.as_tensor().clone())))
        .collect();
    let params = ParamsAdamW {
        lr: opts.learning_rate,
        beta1: 0.9,
        beta2: 0.999,
        eps: 1e-8,
        weight_decay: 0.0,
    };
    let mut opt = AdamW::new(
        vars.iter()
            .flat_map(|(w, b)| [w.clone(), b.clone()])
            .collect(),
        params,
    )?;

    let bar = if opts.progress {
        let bar = indicatif::ProgressBar::with_draw_target(
            Some(opts.epochs as u64),
            indicatif::ProgressDrawTarget::stderr(),
        );
        let style = indicatif::ProgressStyle::with_template(
            "epoch {pos}/{len} [{bar:20}] {elapsed} {wide_msg}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        .progress_chars("=> ");
        bar.set_style(style);
        bar.set_message(format!(
            "{config}: {n_train} train, {n_val} validation rows"
        ));
        Some(bar)
    } else {
        None
    };

    let mut shuffle_rng = Rng::stream(opts.seed, 2);
    let mut order: Vec<usize> = train_rows.to_vec();
    let (mut bx, mut by) = (Vec::new(), Vec::new());
    let mut history = Vec::with_capacity(opts.epochs);
    let mut best: Option<(usize, f64, MlpWeights)> = None;

    for epoch in 1..=opts.epochs {
        let t0 = Instant::now();
        shuffle_rng.shuffle(&mut order);
        let mut sum = 0.0;
        for batch in order.chunks(opts.batch_size) {
            gather(x, ni, batch, &mut bx);
            gather(y, no, batch, &mut by);
            let xt = Tensor::from_slice(&bx, (batch.len(), ni), &dev)?;
            let yt = Tensor::from_slice(&by, (batch.len(), no), &dev)?;
            let pred = mlp_forward(&layers, config.activation, &xt, TanhImpl::Fast)?;
            let loss = candle_nn::loss::mse(&pred, &yt)?;
            opt.backward_step(&loss)?;
            sum += f64::from(loss.to_scalar::<f32>()?) * batch.len() as f64;
        }
        let train_mse = sum / n_train as f64;

        let mut sq = 0.0;
        for start_row in (0..n_val).step_by(EVAL_CHUNK) {
            let len = EVAL_CHUNK.min(n_val - start_row);
            let pred = mlp_forward(
                &layers,
                config.activation,
                &val_x.narrow(0, start_row, len)?,
                TanhImpl::Fast,
            )?;
            let d = (pred - val_y.narrow(0, start_row, len)?)?;
            sq += f64::from(d.sqr()?.sum_all()?.to_scalar::<f32>()?);
        }
        let validation_mse = sq / (n_val * no) as f64;
        if !train_mse.is_finite() || !validation_mse.is_finite() {
            if let Some(b) = &bar {
                b.abandon();
            }
            return Err(LearnError::Diverged {
                epoch,
                train_mse,
                validation_mse,
            });
        }
        history.push(EpochRecord {
            epoch,
            train_mse,
            validation_mse,
            seconds: t0.elapsed().as_secs_f64(),
        });
        if best.as_ref().is_none_or(|(_, v, _)| validation_mse < *v) {
            best = Some((epoch, validation_mse, extract(&vars, &init)?));
        }
        let best_epoch = best.as_ref().map_or(epoch, |b| b.0);
        if let Some(b) = &bar {
            b.set_message(format!(
                "train {train_mse:.3e}  val {validation_mse:.3e}  best {:.3e} @ {best_epoch}",
                best.as_ref().map_or(validation_mse, |b| b.1)
            ));
            b.inc(1);
        }
        if opts.patience.is_some_and(|p| epoch - best_epoch >= p) {
            break;
        }
    }
    if let Some(b) = &bar {
        b.finish();
    }
    let (best_epoch, best_validation_mse, weights) =
        best.ok_or_else(|| LearnError::InvalidOption("no epoch was run".into()))?;
    Ok(TrainResult {
        weights,
        best_epoch,
        best_validation_mse,
        history,
        seconds: start.elapsed().as_secs_f64(),
        train_count: n_train,
        validation_count: n_val,
        validation_rows: val_rows.to_vec(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learn::MAX_WIDTH;

    #[test]
    fn tanh_f32_matches_f64() {
        let mut worst: f64 = 0.0;
        for i in -200_000..=200_000 {
            let x = i as f32 * 6.0e-5;
            let (a, b) = (f64::from(tanh_f32(x)), f64::from(x).tanh());
            if b != 0.0 {
                worst = worst.max(((a - b) / b).abs());
            }
        }
        for e in -40..2 {
            let x = 10f32.powi(e);
            let rel = (f64::from(tanh_f32(x)) / f64::from(x).tanh() - 1.0).abs();
            worst = worst.max(rel);
        }
        assert!(
            worst < 4.0 * f64::from(f32::EPSILON),
            "worst relative error {worst:e}"
        );
        assert_eq!(tanh_f32(f32::INFINITY), 1.0);
        assert_eq!(tanh_f32(-30.0), -1.0);
        assert!(tanh_f32(f32::NAN).is_nan());
    }

    #[test]
    fn fast_tanh_op_value_and_gradient() {
        let v: Vec<f32> = (0..40_000).map(|i| (i as f32 - 20_000.0) * 3e-4).collect();
        let x = Var::from_vec(v.clone(), (200, 200), &Device::Cpu).unwrap();
        let y = x.as_tensor().apply_op1(FastTanh).unwrap();
        let reference = x.as_tensor().tanh().unwrap();
        let diff = (&y - &reference).unwrap().abs().unwrap().max_all().unwrap();
        assert!(diff.to_scalar::<f32>().unwrap() < 1e-6);
        let grads = y.sum_all().unwrap().backward().unwrap();
        let g = grads.get(x.as_tensor()).unwrap().flatten_all().unwrap();
        let g = g.to_vec1::<f32>().unwrap();
        for (gi, xi) in g.iter().zip(&v).step_by(97) {
            let t = f64::from(*xi).tanh();
            assert!((f64::from(*gi) - (1.0 - t * t)).abs() < 1e-6);
        }
    }

    #[test]
    fn activation_strings() {
        assert_eq!("TANH".parse::<Activation>().unwrap(), Activation::Tanh);
        assert_eq!(" relu".parse::<Activation>().unwrap(), Activation::Relu);
        assert!("sigmoid".parse::<Activation>().is_err());
        assert_eq!(Activation::Relu.to_string(), "relu");
        assert_eq!(
            serde_json::to_string(&Activation::Tanh).unwrap(),
            "\"tanh\""
        );
    }

    #[test]
    fn config_dims_and_display() {
        let c = MlpConfig::paper();
        assert_eq!(c.to_string(), "10-50-50-50-50-3 tanh");
        assert_eq!(c.layer_dims().len(), 5);
        assert_eq!(c.parameter_count(), 11 * 50 + 3 * 51 * 50 + 51 * 3);
        assert!(MlpConfig { width: 0, ..c }.validate().is_err());
        assert!(
            MlpConfig {
                width: MAX_WIDTH + 1,
                ..c
            }
            .validate()
            .is_err()
        );
        assert!(MlpConfig { inputs: 0, ..c }.validate().is_err());
    }

    #[test]
    fn option_errors() {
        let c = MlpConfig {
            inputs: 1,
            outputs: 1,
            hidden_layers: 1,
            width: 4,
            activation: Activation::Tanh,
        };
        let x = [0.0, 1.0, 2.0, 3.0];
        for opts in [
            TrainOptions {
                epochs: 0,
                ..Default::default()
            },
            TrainOptions {
                batch_size: 0,
                ..Default::default()
            },
            TrainOptions {
                validation_fraction: 0.0,
                ..Default::default()
            },
            TrainOptions {
                threads: Some(0),
                ..Default::default()
            },
            TrainOptions {
                learning_rate: f64::NAN,
                ..Default::default()
            },
        ] {
            assert!(matches!(
                train(&c, &x, &x, &opts),
                Err(LearnError::InvalidOption(_))
            ));
        }
        // 4 rows, 10 % validation rounds to 0 rows.
        assert!(train(&c, &x, &x, &TrainOptions::default()).is_err());
    }
}
