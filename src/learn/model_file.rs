//! A trained model on disk: `<stem>.safetensors` holds the weights, `<stem>.json` the
//! metadata.
//!
//! Tensors are `f64` (so inference reproduces the saved numbers exactly), named
//! `layer{l}.weight` (shape `[outputs, inputs]`, row-major) and `layer{l}.bias` (shape
//! `[outputs]`) for `l = 0..=hidden_layers`, the last being the linear output layer; `f32`
//! tensors are accepted on load. The JSON is a [`ModelMeta`]: architecture, the input and
//! output standardisers, a training summary, the crate version, and an `extra` object that
//! the caller fills freely (body constants, sample ranges, validation tables...).
//!
//! Loading checks everything it can, so a model that loads can be run without further
//! checks: every tensor present with the shape the architecture implies, no unknown
//! tensor, finite values, standardiser lengths matching inputs and outputs. A missing,
//! truncated or corrupt file gives [`LearnError::ModelFile`] naming the file.

use super::LearnError;
use super::inference::{DenseLayer, MAX_WIDTH, MlpWeights};
use super::network::{MlpConfig, TrainOptions, TrainResult};
use super::normalize::Standardizer;
use safetensors::{Dtype, SafeTensors, tensor::TensorView};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Version of the file layout written by [`Model::save`]; loading refuses other versions.
pub const FORMAT_VERSION: u32 = 1;

/// The largest model file (either of the two) [`Model::load`] reads: a network of the largest
/// shape this crate trains is well under 1 MiB, so a bigger file is not one of its models,
/// and reading it whole could exhaust memory. Checked on the file's length, before reading.
pub const MAX_MODEL_FILE_BYTES: u64 = 64 * 1024 * 1024;

/// How a model was trained (all zeros for a model that was not trained by [`train`](super::train)).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TrainSummary {
    /// Epochs requested.
    pub epochs: usize,
    /// Epochs actually run (fewer after an early stop).
    pub epochs_run: usize,
    /// 1-based epoch whose weights were kept.
    pub best_epoch: usize,
    /// Validation MSE (standardised outputs) of the kept weights.
    pub best_validation_mse: f64,
    /// Train MSE of the kept epoch.
    pub train_mse_at_best: f64,
    /// Rows trained on.
    pub train_count: usize,
    /// Rows held out for validation.
    pub validation_count: usize,
    /// Wall time of the training run.
    pub seconds: f64,
    /// Minibatch size.
    pub batch_size: usize,
    /// Adam learning rate.
    pub learning_rate: f64,
    /// Seed of the run.
    pub seed: u64,
}

/// Everything about a model except its weights; the `<stem>.json` file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelMeta {
    /// [`FORMAT_VERSION`] of the writer.
    pub format_version: u32,
    /// `CARGO_PKG_VERSION` of the j2lambert that wrote the file.
    pub code_version: String,
    /// The network's shape.
    pub architecture: MlpConfig,
    /// Standardiser of the raw inputs (length `architecture.inputs`).
    pub input_norm: Standardizer,
    /// Standardiser of the raw outputs (length `architecture.outputs`).
    pub output_norm: Standardizer,
    /// How the weights were obtained.
    #[serde(default)]
    pub training: TrainSummary,
    /// Free-form fields for the caller: body, sample form, ranges, validation metrics...
    #[serde(default)]
    pub extra: serde_json::Map<String, serde_json::Value>,
}

/// Weights plus metadata: what [`Model::predict`] needs to map raw inputs to raw outputs.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    /// The network.
    pub weights: MlpWeights,
    /// Architecture, standardisers, training summary and caller fields.
    pub meta: ModelMeta,
}

fn file_err(file: &str, message: impl Into<String>) -> LearnError {
    LearnError::ModelFile {
        file: file.to_string(),
        message: message.into(),
    }
}

fn tensor_names(layer: usize) -> (String, String) {
    (format!("layer{layer}.weight"), format!("layer{layer}.bias"))
}

/// Decodes a little-endian f64 or f32 tensor of the expected shape.
fn read_tensor(
    st: &SafeTensors<'_>,
    name: &str,
    shape: &[usize],
    file: &str,
) -> Result<Vec<f64>, LearnError> {
    let t = st
        .tensor(name)
        .map_err(|e| file_err(file, format!("tensor {name}: {e}")))?;
    if t.shape() != shape {
        return Err(file_err(
            file,
            format!(
                "tensor {name} has shape {:?} but the architecture needs {shape:?}",
                t.shape()
            ),
        ));
    }
    let values: Vec<f64> = match t.dtype() {
        Dtype::F64 => t
            .data()
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]))
            .collect(),
        Dtype::F32 => t
            .data()
            .chunks_exact(4)
            .map(|c| f64::from(f32::from_le_bytes([c[0], c[1], c[2], c[3]])))
            .collect(),
        other => {
            return Err(file_err(
                file,
                format!("tensor {name} has dtype {other:?}; expected F64 or F32"),
            ));
        }
    };
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(file_err(
            file,
            format!(
                "tensor {name}: non-finite value {} at flat index {i}",
                values[i]
            ),
        ));
    }
    Ok(values)
}

impl ModelMeta {
    /// Metadata for a model of `architecture` with the given standardisers, an empty
    /// training summary and no extra fields.
    pub fn new(
        architecture: MlpConfig,
        input_norm: Standardizer,
        output_norm: Standardizer,
    ) -> Self {
        ModelMeta {
            format_version: FORMAT_VERSION,
            code_version: env!("CARGO_PKG_VERSION").to_string(),
            architecture,
            input_norm,
            output_norm,
            training: TrainSummary::default(),
            extra: serde_json::Map::new(),
        }
    }
}

impl Model {
    /// A model from weights and standardisers (validated).
    pub fn new(
        weights: MlpWeights,
        input_norm: Standardizer,
        output_norm: Standardizer,
    ) -> Result<Self, LearnError> {
        let meta = ModelMeta::new(weights.config(), input_norm, output_norm);
        let model = Model { weights, meta };
        model.validate()?;
        Ok(model)
    }

    /// A model from a training run: its best weights, the standardisers the training data
    /// went through, and a training summary taken from `result` and `opts`.
    pub fn from_training(
        result: &TrainResult,
        opts: &TrainOptions,
        input_norm: Standardizer,
        output_norm: Standardizer,
    ) -> Result<Self, LearnError> {
        let mut model = Model::new(result.weights.clone(), input_norm, output_norm)?;
        model.meta.training = TrainSummary {
            epochs: opts.epochs,
            epochs_run: result.history.len(),
            best_epoch: result.best_epoch,
            best_validation_mse: result.best_validation_mse,
            train_mse_at_best: result
                .history
                .iter()
                .find(|r| r.epoch == result.best_epoch)
                .map_or(0.0, |r| r.train_mse),
            train_count: result.train_count,
            validation_count: result.validation_count,
            seconds: result.seconds,
            batch_size: opts.batch_size,
            learning_rate: opts.learning_rate,
            seed: opts.seed,
        };
        Ok(model)
    }

    /// Checks the weights, that they match `meta.architecture`, and the standardisers.
    pub fn validate(&self) -> Result<(), LearnError> {
        self.weights.validate()?;
        let arch = &self.meta.architecture;
        arch.validate()?;
        let got = self.weights.config();
        if got.layer_dims() != arch.layer_dims() || got.activation != arch.activation {
            return Err(LearnError::InvalidModel(format!(
                "weights are {got} but the metadata says {arch}"
            )));
        }
        for (what, norm, n) in [
            ("input", &self.meta.input_norm, arch.inputs),
            ("output", &self.meta.output_norm, arch.outputs),
        ] {
            norm.validate()?;
            if norm.len() != n {
                return Err(LearnError::InvalidModel(format!(
                    "{what} standardizer has {} columns but the network has {n} {what}s",
                    norm.len()
                )));
            }
        }
        Ok(())
    }

    /// Number of raw inputs.
    pub fn inputs(&self) -> usize {
        self.weights.inputs()
    }

    /// Number of raw outputs.
    pub fn outputs(&self) -> usize {
        self.weights.outputs()
    }

    /// Raw input -> standardise -> network -> un-standardise -> raw output. Allocation-free.
    ///
    /// # Panics
    /// If `raw_input.len() != inputs()` or `out.len() != outputs()`.
    pub fn predict(&self, raw_input: &[f64], out: &mut [f64]) {
        let n = self.meta.input_norm.len();
        let mut z = [0.0f64; MAX_WIDTH];
        self.meta.input_norm.apply(raw_input, &mut z[..n]);
        self.weights.forward(&z[..n], out);
        self.meta.output_norm.invert_in_place(out);
    }

    /// [`predict`](Self::predict) over a row-major batch; returns the row-major outputs.
    pub fn predict_batch(&self, raw_inputs: &[f64]) -> Result<Vec<f64>, LearnError> {
        let (ni, no) = (self.inputs(), self.outputs());
        if !raw_inputs.len().is_multiple_of(ni) {
            return Err(LearnError::LengthMismatch {
                what: format!("prediction batch of {ni} columns"),
                expected: raw_inputs.len().div_ceil(ni) * ni,
                got: raw_inputs.len(),
            });
        }
        let mut out = vec![0.0; raw_inputs.len() / ni * no];
        for (x, o) in raw_inputs.chunks_exact(ni).zip(out.chunks_exact_mut(no)) {
            self.predict(x, o);
        }
        Ok(out)
    }

    /// The two files' contents: safetensors bytes and pretty JSON text.
    pub fn to_bytes(&self) -> Result<(Vec<u8>, String), LearnError> {
        self.validate()?;
        let bytes: Vec<(String, Vec<usize>, Vec<u8>)> = self
            .weights
            .layers
            .iter()
            .enumerate()
            .flat_map(|(l, layer)| {
                let (wn, bn) = tensor_names(l);
                let le = |v: &[f64]| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
                [
                    (wn, vec![layer.outputs, layer.inputs], le(&layer.w)),
                    (bn, vec![layer.outputs], le(&layer.b)),
                ]
            })
            .collect();
        let views = bytes
            .iter()
            .map(|(name, shape, data)| {
                TensorView::new(Dtype::F64, shape.clone(), data).map(|v| (name.clone(), v))
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| LearnError::InvalidModel(format!("safetensors view: {e}")))?;
        let header = HashMap::from([
            ("format".to_string(), "j2lambert-mlp".to_string()),
            ("format_version".to_string(), FORMAT_VERSION.to_string()),
        ]);
        let st = safetensors::serialize(views, Some(header))
            .map_err(|e| LearnError::InvalidModel(format!("safetensors serialisation: {e}")))?;
        let json = serde_json::to_string_pretty(&self.meta)
            .map_err(|e| LearnError::InvalidModel(format!("JSON serialisation: {e}")))?;
        Ok((st, json + "\n"))
    }

    /// Writes `dir/<stem>.safetensors` and `dir/<stem>.json` (creating `dir` if needed).
    /// Each file is written safely ([`crate::atomic_file`]: a temporary file synced, then
    /// renamed over the target), so a reader never sees a half-written file; both targets are
    /// checked first, so a refused one leaves the other untouched too. Returns the two paths.
    pub fn save(&self, dir: &Path, stem: &str) -> Result<(PathBuf, PathBuf), LearnError> {
        let (st, json) = self.to_bytes()?;
        let st_path = dir.join(format!("{stem}.safetensors"));
        let json_path = dir.join(format!("{stem}.json"));
        std::fs::create_dir_all(dir)
            .map_err(|e| file_err(&dir.display().to_string(), format!("create directory: {e}")))?;
        for p in [&st_path, &json_path] {
            crate::atomic_file::check_target(p)
                .map_err(|e| file_err(&p.display().to_string(), format!("write: {e}")))?;
        }
        write_atomic(&st_path, &st)?;
        write_atomic(&json_path, json.as_bytes())?;
        Ok((st_path, json_path))
    }

    /// Loads a model from its two files; errors name the file at fault.
    pub fn load(safetensors_path: &Path, json_path: &Path) -> Result<Self, LearnError> {
        let st_name = safetensors_path.display().to_string();
        let json_name = json_path.display().to_string();
        let st = read_limited(safetensors_path, &st_name)?;
        let json = read_limited(json_path, &json_name)?;
        Self::parse(&st, &st_name, &json, &json_name)
    }

    /// Loads a model from the two files' bytes (e.g. `include_bytes!`); errors name
    /// `<name>.safetensors` or `<name>.json`.
    pub fn load_from_bytes(
        safetensors_bytes: &[u8],
        json_bytes: &[u8],
        name_for_errors: &str,
    ) -> Result<Self, LearnError> {
        Self::parse(
            safetensors_bytes,
            &format!("{name_for_errors}.safetensors"),
            json_bytes,
            &format!("{name_for_errors}.json"),
        )
    }

    fn parse(st: &[u8], st_name: &str, json: &[u8], json_name: &str) -> Result<Self, LearnError> {
        let meta: ModelMeta = serde_json::from_slice(json)
            .map_err(|e| file_err(json_name, format!("invalid model metadata JSON: {e}")))?;
        if meta.format_version != FORMAT_VERSION {
            return Err(file_err(
                json_name,
                format!(
                    "format_version {} is not supported (this build reads {FORMAT_VERSION})",
                    meta.format_version
                ),
            ));
        }
        let arch = meta.architecture;
        arch.validate()
            .map_err(|e| file_err(json_name, format!("architecture: {e}")))?;
        let tensors = SafeTensors::deserialize(st)
            .map_err(|e| file_err(st_name, format!("invalid safetensors data: {e}")))?;
        let dims = arch.layer_dims();
        let ctx = |e: LearnError| match e {
            LearnError::ModelFile { file, message } => LearnError::ModelFile {
                file,
                message: format!("{message} (architecture {arch} from {json_name})"),
            },
            other => other,
        };
        let mut layers = Vec::with_capacity(dims.len());
        for (l, &(inputs, outputs)) in dims.iter().enumerate() {
            let (wn, bn) = tensor_names(l);
            let w = read_tensor(&tensors, &wn, &[outputs, inputs], st_name).map_err(ctx)?;
            let b = read_tensor(&tensors, &bn, &[outputs], st_name).map_err(ctx)?;
            layers.push(DenseLayer {
                inputs,
                outputs,
                w,
                b,
            });
        }
        if tensors.len() != 2 * dims.len() {
            let mut unknown: Vec<&str> = tensors
                .names()
                .into_iter()
                .filter(|n| {
                    !(0..dims.len()).any(|l| {
                        let (wn, bn) = tensor_names(l);
                        *n == wn || *n == bn
                    })
                })
                .collect();
            unknown.sort_unstable();
            return Err(ctx(file_err(
                st_name,
                format!("unexpected tensors {unknown:?}"),
            )));
        }
        let model = Model {
            weights: MlpWeights {
                activation: arch.activation,
                layers,
            },
            meta,
        };
        model
            .validate()
            .map_err(|e| file_err(json_name, e.to_string()))?;
        Ok(model)
    }
}

/// Reads a model file of at most [`MAX_MODEL_FILE_BYTES`]; a larger one, or one that is not
/// a regular file (a FIFO would block the read), is refused before it is read.
fn read_limited(path: &Path, name: &str) -> Result<Vec<u8>, LearnError> {
    use std::io::Read;
    let too_big = |len: u64| {
        file_err(
            name,
            format!(
                "{len} bytes, more than a model file may have ({MAX_MODEL_FILE_BYTES} bytes, \
                 64 MiB)"
            ),
        )
    };
    let meta = std::fs::metadata(path).map_err(|e| file_err(name, e.to_string()))?;
    if !meta.is_file() {
        return Err(file_err(name, "not a regular file"));
    }
    if meta.len() > MAX_MODEL_FILE_BYTES {
        return Err(too_big(meta.len()));
    }
    // Read one byte past the limit at most: the file may have grown since the check.
    let mut data = Vec::with_capacity(meta.len() as usize);
    std::fs::File::open(path)
        .and_then(|f| f.take(MAX_MODEL_FILE_BYTES + 1).read_to_end(&mut data))
        .map_err(|e| file_err(name, e.to_string()))?;
    if data.len() as u64 > MAX_MODEL_FILE_BYTES {
        return Err(too_big(data.len() as u64));
    }
    Ok(data)
}

/// Writes `data` to `path` safely (see [`crate::atomic_file`]).
fn write_atomic(path: &Path, data: &[u8]) -> Result<(), LearnError> {
    crate::atomic_file::write_atomic(path, data)
        .map_err(|e| file_err(&path.display().to_string(), format!("write: {e}")))
}
