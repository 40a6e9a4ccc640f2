//! Trained weights and the hand-written `f64` forward pass used at solve time.
//!
//! The pass is a plain loop over dense layers with no heap allocation: activations live in
//! two stack buffers of [`MAX_WIDTH`] values each, so no layer (inputs, hidden width or
//! outputs) may be wider than that; [`MlpConfig::validate`] and [`MlpWeights::validate`]
//! enforce it. For the paper's 10-50x4-3 network one call takes 2–4 µs on the CI VM (`cargo bench
//! --bench inference`).

use super::LearnError;
pub use super::architecture::MAX_WIDTH;
use super::architecture::{Activation, MlpConfig};
use crate::rng::Rng;

/// One dense (fully connected) layer: `y = W x + b`.
#[derive(Clone, Debug, PartialEq)]
pub struct DenseLayer {
    /// Number of inputs (columns of `w`).
    pub inputs: usize,
    /// Number of outputs (rows of `w`, length of `b`).
    pub outputs: usize,
    /// Weights, `outputs x inputs`, row-major: `w[o * inputs + i]`.
    pub w: Vec<f64>,
    /// Biases, `outputs` long.
    pub b: Vec<f64>,
}

/// The weights of a multilayer perceptron: hidden layers use `activation`, the last layer
/// is linear.
#[derive(Clone, Debug, PartialEq)]
pub struct MlpWeights {
    /// Activation of every hidden layer.
    pub activation: Activation,
    /// Hidden layers then the (linear) output layer.
    pub layers: Vec<DenseLayer>,
}

/// Hyperbolic tangent, accurate to a few ulp (Cephes' `tanh`: a rational approximation
/// below 0.625, `1 - 2 / (exp(2|x|) + 1)` above, exactly +-1 beyond 22), about three times
/// faster than glibc's `tanh`, which dominated the forward pass.
#[inline]
pub fn tanh(x: f64) -> f64 {
    const P: [f64; 3] = [
        -9.643_991_794_250_523e-1,
        -9.928_772_310_019_186e1,
        -1.614_687_684_417_079_5e3,
    ];
    const Q: [f64; 3] = [
        1.128_116_784_916_329_3e2,
        2.235_488_390_601_004_5e3,
        4.844_063_053_251_255e3,
    ];
    let z = x.abs();
    if z > 22.0 {
        1.0f64.copysign(x)
    } else if z >= 0.625 {
        let t = 1.0 - 2.0 / ((2.0 * z).exp() + 1.0);
        t.copysign(x)
    } else if z == 0.0 {
        x
    } else {
        let s = x * x;
        let p = (P[0] * s + P[1]) * s + P[2];
        let q = ((s + Q[0]) * s + Q[1]) * s + Q[2];
        x + x * s * (p / q)
    }
}

/// Dot product with four independent accumulators (lets the compiler use packed
/// arithmetic; the summation order, hence the result, is fixed by the code, not the CPU).
#[inline(always)]
fn dot(w: &[f64], x: &[f64]) -> f64 {
    let wc = w.chunks_exact(4);
    let xc = x.chunks_exact(4);
    let (wr, xr) = (wc.remainder(), xc.remainder());
    let mut acc = [0.0f64; 4];
    for (a, b) in wc.zip(xc) {
        acc[0] += a[0] * b[0];
        acc[1] += a[1] * b[1];
        acc[2] += a[2] * b[2];
        acc[3] += a[3] * b[3];
    }
    let mut s = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    for (a, b) in wr.iter().zip(xr) {
        s += a * b;
    }
    s
}

/// `out = W x + b` for a row-major `W` of `out.len()` rows of `x.len()` columns.
#[inline(always)]
fn matvec(w: &[f64], b: &[f64], x: &[f64], out: &mut [f64]) {
    for ((o, row), bi) in out.iter_mut().zip(w.chunks_exact(x.len())).zip(b) {
        *o = bi + dot(row, x);
    }
}

/// [`matvec`] with the CPU's 256-bit vectors where it has them (AVX), else `matvec` itself.
#[inline]
fn matvec_dispatch(w: &[f64], b: &[f64], x: &[f64], out: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx") {
            // SAFETY: the CPU has AVX (checked just above).
            unsafe { matvec_avx(w, b, x, out) };
            return;
        }
    }
    matvec(w, b, x, out)
}

/// [`matvec`] in AVX, four rows at a time: one 4-lane accumulator per row holds exactly
/// [`dot`]'s four partial sums, and the lanes are then added in `dot`'s order, with no fused
/// multiply-add, so the result is the same bit for bit (a test checks it). Four rows in flight
/// keep the adders busy; one row at a time waited on their latency. About 1.8x faster than
/// `matvec` on the 50-wide layers (measured on the CI VM's EPYC).
///
/// # Safety
/// The CPU must have AVX.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn matvec_avx(w: &[f64], b: &[f64], x: &[f64], out: &mut [f64]) {
    use std::arch::x86_64::{
        __m256d, _mm256_add_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_setzero_pd, _mm256_storeu_pd,
    };
    let (n, m) = (x.len(), out.len());
    assert!(w.len() >= m * n && b.len() >= m, "matvec_avx: shapes");
    let full = n - n % 4;
    let lanes = |v: __m256d| {
        let mut t = [0.0f64; 4];
        // SAFETY: `t` has room for four f64.
        unsafe { _mm256_storeu_pd(t.as_mut_ptr(), v) };
        (t[0] + t[1]) + (t[2] + t[3])
    };
    let tail = |r: usize, s: f64| {
        let row = &w[r * n..(r + 1) * n];
        row[full..]
            .iter()
            .zip(&x[full..])
            .fold(s, |s, (wi, xi)| s + wi * xi)
    };
    let (wp, xp) = (w.as_ptr(), x.as_ptr());
    let groups = m / 4;
    for g in 0..groups {
        let r = 4 * g;
        let mut a = [_mm256_setzero_pd(); 4];
        for c in (0..full).step_by(4) {
            // SAFETY: c + 4 <= full <= n, and row r + k < m ends within w (asserted above).
            unsafe {
                let xv = _mm256_loadu_pd(xp.add(c));
                for (k, ak) in a.iter_mut().enumerate() {
                    let wv = _mm256_loadu_pd(wp.add((r + k) * n + c));
                    *ak = _mm256_add_pd(*ak, _mm256_mul_pd(wv, xv));
                }
            }
        }
        for (k, ak) in a.into_iter().enumerate() {
            out[r + k] = b[r + k] + tail(r + k, lanes(ak));
        }
    }
    for r in 4 * groups..m {
        out[r] = b[r] + dot(&w[r * n..(r + 1) * n], x);
    }
}

impl MlpWeights {
    /// Fresh weights for `config`, drawn from `rng`: Glorot/Xavier uniform
    /// (`U(-a, a)`, `a = sqrt(6 / (fan_in + fan_out))`) for tanh hidden layers and for the
    /// linear output layer, He uniform (`a = sqrt(6 / fan_in)`) for ReLU hidden layers;
    /// biases 0. Values are drawn layer by layer, row-major, so a seed fixes them exactly.
    pub fn init(config: &MlpConfig, rng: &mut Rng) -> Result<Self, LearnError> {
        config.validate()?;
        let dims = config.layer_dims();
        let last = dims.len() - 1;
        let layers = dims
            .iter()
            .enumerate()
            .map(|(l, &(inputs, outputs))| {
                let limit = if l < last && config.activation == Activation::Relu {
                    (6.0 / inputs as f64).sqrt()
                } else {
                    (6.0 / (inputs + outputs) as f64).sqrt()
                };
                DenseLayer {
                    inputs,
                    outputs,
                    w: (0..inputs * outputs)
                        .map(|_| rng.range(-limit, limit))
                        .collect(),
                    b: vec![0.0; outputs],
                }
            })
            .collect();
        Ok(MlpWeights {
            activation: config.activation,
            layers,
        })
    }

    /// Number of inputs (0 for weights without layers).
    pub fn inputs(&self) -> usize {
        self.layers.first().map_or(0, |l| l.inputs)
    }

    /// Number of outputs (0 for weights without layers).
    pub fn outputs(&self) -> usize {
        self.layers.last().map_or(0, |l| l.outputs)
    }

    /// The architecture these weights have (width 0 when there is no hidden layer).
    pub fn config(&self) -> MlpConfig {
        MlpConfig {
            inputs: self.inputs(),
            outputs: self.outputs(),
            hidden_layers: self.layers.len().saturating_sub(1),
            width: if self.layers.len() > 1 {
                self.layers[0].outputs
            } else {
                0
            },
            activation: self.activation,
        }
    }

    /// Checks that the layers chain, match an [`MlpConfig`] (equal hidden widths, all within
    /// [`MAX_WIDTH`]), that every array has its declared length and every value is finite.
    pub fn validate(&self) -> Result<(), LearnError> {
        if self.layers.is_empty() {
            return Err(LearnError::InvalidModel("network has no layers".into()));
        }
        let config = self.config();
        config.validate()?;
        for (l, (layer, (inputs, outputs))) in
            self.layers.iter().zip(config.layer_dims()).enumerate()
        {
            if layer.inputs != inputs || layer.outputs != outputs {
                return Err(LearnError::InvalidModel(format!(
                    "layer {l} is {}x{} but the architecture {config} needs {outputs}x{inputs}",
                    layer.outputs, layer.inputs
                )));
            }
            if layer.w.len() != inputs * outputs || layer.b.len() != outputs {
                return Err(LearnError::InvalidModel(format!(
                    "layer {l}: {} weights and {} biases for a {outputs}x{inputs} layer",
                    layer.w.len(),
                    layer.b.len()
                )));
            }
            if let Some(i) = layer.w.iter().position(|v| !v.is_finite()) {
                return Err(LearnError::InvalidModel(format!(
                    "layer {l}: non-finite weight {} at row {}, column {}",
                    layer.w[i],
                    i / inputs,
                    i % inputs
                )));
            }
            if let Some(i) = layer.b.iter().position(|v| !v.is_finite()) {
                return Err(LearnError::InvalidModel(format!(
                    "layer {l}: non-finite bias {} at {i}",
                    layer.b[i]
                )));
            }
        }
        Ok(())
    }

    /// Evaluates the network on one input row, writing `outputs()` values to `out`.
    /// Allocation-free; the weights are assumed valid ([`validate`](Self::validate), which
    /// training and loading guarantee).
    ///
    /// # Panics
    /// If `x.len() != inputs()` or `out.len() != outputs()`, or on weights that fail
    /// [`validate`](Self::validate).
    pub fn forward(&self, x: &[f64], out: &mut [f64]) {
        assert_eq!(x.len(), self.inputs(), "MlpWeights::forward: input length");
        assert_eq!(
            out.len(),
            self.outputs(),
            "MlpWeights::forward: output length"
        );
        let mut bufs = [[0.0f64; MAX_WIDTH]; 2];
        let n = self.layers.len();
        for (l, layer) in self.layers.iter().enumerate() {
            let (lo, hi) = bufs.split_at_mut(1);
            let (src, dst) = if l % 2 == 0 {
                (&hi[0], &mut lo[0])
            } else {
                (&lo[0], &mut hi[0])
            };
            let input: &[f64] = if l == 0 { x } else { &src[..layer.inputs] };
            let w = &layer.w[..layer.inputs * layer.outputs];
            let b = &layer.b[..layer.outputs];
            if l + 1 == n {
                matvec_dispatch(w, b, input, out);
            } else {
                let dst = &mut dst[..layer.outputs];
                matvec_dispatch(w, b, input, dst);
                match self.activation {
                    Activation::Tanh => dst.iter_mut().for_each(|v| *v = tanh(*v)),
                    Activation::Relu => dst.iter_mut().for_each(|v| *v = v.max(0.0)),
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg(activation: Activation) -> MlpConfig {
        MlpConfig {
            inputs: 3,
            outputs: 2,
            hidden_layers: 2,
            width: 5,
            activation,
        }
    }

    #[test]
    fn forward_matches_naive_loops() {
        for act in [Activation::Tanh, Activation::Relu] {
            let mut w = MlpWeights::init(&cfg(act), &mut Rng::new(1)).unwrap();
            for layer in &mut w.layers {
                layer
                    .b
                    .iter_mut()
                    .enumerate()
                    .for_each(|(i, b)| *b = 0.1 * i as f64);
            }
            w.validate().unwrap();
            let x = [0.3, -1.2, 2.0];
            let mut h = x.to_vec();
            for (l, layer) in w.layers.iter().enumerate() {
                let mut next = vec![0.0; layer.outputs];
                for (o, v) in next.iter_mut().enumerate() {
                    let mut s = layer.b[o];
                    for (i, hi) in h.iter().enumerate() {
                        s += layer.w[o * layer.inputs + i] * hi;
                    }
                    *v = if l + 1 == w.layers.len() {
                        s
                    } else {
                        match act {
                            Activation::Tanh => tanh(s),
                            Activation::Relu => s.max(0.0),
                        }
                    };
                }
                h = next;
            }
            let mut out = [0.0; 2];
            w.forward(&x, &mut out);
            for (a, b) in out.iter().zip(&h) {
                assert!((a - b).abs() <= 1e-14 * b.abs().max(1.0), "{a} vs {b}");
            }
        }
    }

    #[test]
    fn the_vector_matvec_is_bitwise_the_row_by_row_one() {
        let mut rng = Rng::new(9);
        for (rows, cols) in [
            (50, 10),
            (50, 50),
            (3, 50),
            (7, 15),
            (1, 3),
            (6, 4),
            (50, 14),
        ] {
            let w: Vec<f64> = (0..rows * cols).map(|_| rng.range(-1.0, 1.0)).collect();
            let b: Vec<f64> = (0..rows).map(|_| rng.range(-1.0, 1.0)).collect();
            let x: Vec<f64> = (0..cols).map(|_| rng.range(-3.0, 3.0)).collect();
            let expect: Vec<f64> = w
                .chunks_exact(cols)
                .zip(&b)
                .map(|(row, bi)| bi + dot(row, &x))
                .collect();
            let mut got = vec![0.0; rows];
            matvec_dispatch(&w, &b, &x, &mut got);
            assert_eq!(got, expect, "{rows}x{cols}, dispatched");
        }
    }

    #[test]
    fn tanh_matches_std() {
        let mut worst: f64 = 0.0;
        let mut check = |x: f64| {
            let (a, b) = (tanh(x), x.tanh());
            let rel = if b == 0.0 {
                a.abs()
            } else {
                ((a - b) / b).abs()
            };
            worst = worst.max(rel);
        };
        for i in -400_000..=400_000 {
            check(i as f64 * 6.0e-5);
        }
        for e in -320..3 {
            check(10f64.powi(e));
            check(-1.7 * 10f64.powi(e));
        }
        for x in [0.625, 0.624_999_999_999, 21.99, 22.0, 22.01, 40.0, 800.0] {
            check(x);
            check(-x);
        }
        assert!(worst < 1e-15, "worst relative error {worst:e}");
        assert_eq!(tanh(f64::INFINITY), 1.0);
        assert_eq!(tanh(f64::NEG_INFINITY), -1.0);
        assert!(tanh(f64::NAN).is_nan());
        assert!(tanh(-0.0).is_sign_negative() && tanh(-0.0) == 0.0);
    }

    #[test]
    fn no_hidden_layer_is_linear() {
        let c = MlpConfig {
            hidden_layers: 0,
            width: 0,
            ..cfg(Activation::Tanh)
        };
        let w = MlpWeights::init(&c, &mut Rng::new(2)).unwrap();
        assert_eq!(w.config(), c);
        let mut out = [0.0; 2];
        w.forward(&[1.0, 0.0, 0.0], &mut out);
        assert_eq!(out, [w.layers[0].w[0], w.layers[0].w[3]]);
    }

    #[test]
    fn init_limits_and_config_round_trip() {
        let c = cfg(Activation::Relu);
        let w = MlpWeights::init(&c, &mut Rng::new(3)).unwrap();
        assert_eq!(w.config(), c);
        let he = (6.0f64 / 3.0).sqrt();
        assert!(w.layers[0].w.iter().all(|v| v.abs() <= he));
        let glorot = (6.0f64 / 7.0).sqrt();
        assert!(w.layers[2].w.iter().all(|v| v.abs() <= glorot));
        assert!(w.layers.iter().all(|l| l.b.iter().all(|&b| b == 0.0)));
    }

    #[test]
    fn validate_catches_bad_weights() {
        let mut w = MlpWeights::init(&cfg(Activation::Tanh), &mut Rng::new(4)).unwrap();
        w.layers[1].w[3] = f64::NAN;
        assert!(w.validate().is_err());
        let mut w = MlpWeights::init(&cfg(Activation::Tanh), &mut Rng::new(4)).unwrap();
        w.layers[1].b.pop();
        assert!(w.validate().is_err());
        let mut w = MlpWeights::init(&cfg(Activation::Tanh), &mut Rng::new(4)).unwrap();
        w.layers[1].inputs = 4;
        assert!(w.validate().is_err());
        assert!(
            MlpWeights {
                activation: Activation::Tanh,
                layers: vec![]
            }
            .validate()
            .is_err()
        );
    }
}
