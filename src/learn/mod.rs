//! The "intelligent guess generator": a small multilayer perceptron that maps standardised
//! input features to a standardised correction, after Yang, Li, Feng & Vasile, "Fast solver
//! for J2-perturbed Lambert problem using deep neural network", JGCD 2022.
//!
//! The orbit-aware parts: [`samples`](crate::learn::samples) (the paper's five-step generator),
//! [`ranges`](crate::learn::ranges) (each body's sampling box), [`sample_file`](crate::learn::sample_file)
//! (binary/CSV sample files), [`features`](crate::learn::features) (sample forms) and
//! [`forms`](crate::learn::forms) (the paper's eight sample forms of Eq. 7, for its study of
//! them, with [`stats`](crate::learn::stats): Eq. 9-10). The rest is
//! generic learning machinery that takes plain row-major `f64` matrices:
//!
//! - [`normalize`]: per-column standardisation ([`Standardizer`]), fitted on the training set
//!   and stored with the model.
//! - [`network`]: the architecture ([`MlpConfig`]) and [`train`], which fits the network with
//!   candle on the CPU (f32, Adam, MSE, minibatches, held-out validation, best-epoch
//!   checkpoint), deterministically from a seed.
//! - [`inference`]: the trained weights ([`MlpWeights`]) and a hand-written, allocation-free
//!   `f64` forward pass for the solver's hot loop.
//! - [`model_file`]: a [`Model`] (weights + [`ModelMeta`]) saved as `<stem>.safetensors`
//!   (the tensors, `f64`) beside `<stem>.json` (architecture, standardisers, training summary
//!   and free-form fields for the caller), loaded from files or from `include_bytes!` data.
//!
//! Typical flow: fit a [`Standardizer`] on the raw inputs and one on the raw targets,
//! standardise both, [`train`], wrap the result with [`Model::from_training`], fill
//! [`ModelMeta::extra`], [`Model::save`]; at run time [`Model::load_from_bytes`] and
//! [`Model::predict`] on raw inputs.
//!
//! [`normalize`]: crate::learn::normalize
//! [`network`]: crate::learn::network
//! [`inference`]: crate::learn::inference
//! [`model_file`]: crate::learn::model_file
//! [`Standardizer`]: crate::learn::Standardizer
//! [`MlpConfig`]: crate::learn::MlpConfig
//! [`MlpWeights`]: crate::learn::MlpWeights
//! [`train`]: crate::learn::train
//! [`Model`]: crate::learn::Model
//! [`ModelMeta`]: crate::learn::ModelMeta
//! [`Model::from_training`]: crate::learn::Model::from_training
//! [`ModelMeta::extra`]: crate::learn::ModelMeta::extra
//! [`Model::save`]: crate::learn::Model::save
//! [`Model::load_from_bytes`]: crate::learn::Model::load_from_bytes
//! [`Model::predict`]: crate::learn::Model::predict

pub mod architecture;
pub mod dataset;
pub mod features;
pub mod forms;
pub mod igg;
pub mod inference;
pub mod library;
pub mod model_file;
pub mod network;
pub mod normalize;
pub mod ranges;
pub mod sample_file;
pub mod samples;
pub mod stats;
pub mod validate;

pub use inference::{DenseLayer, MAX_WIDTH, MlpWeights};
pub use model_file::{FORMAT_VERSION, Model, ModelMeta, TrainSummary};
pub use network::{
    Activation, CandleMlp, EpochRecord, MlpConfig, Precision, TrainOptions, TrainResult,
    forward_candle, train,
};
pub use normalize::Standardizer;

/// Everything that can go wrong in this module. Training, loading and fitting report errors
/// through this type; none of them panics on bad data.
#[derive(Debug, thiserror::Error)]
pub enum LearnError {
    /// No rows were given.
    #[error("empty data: {0}")]
    EmptyData(String),
    /// A slice length does not match the declared dimensions.
    #[error("length mismatch: {what}: expected {expected}, got {got}")]
    LengthMismatch {
        /// Which array.
        what: String,
        /// The length the dimensions require.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// A NaN or infinite value in the data.
    #[error("non-finite value {value} in {what} at row {row}, column {col}")]
    NonFinite {
        /// Which array.
        what: String,
        /// Zero-based row.
        row: usize,
        /// Zero-based column.
        col: usize,
        /// The offending value.
        value: f64,
    },
    /// An architecture that cannot be built or run (zero sizes, wider than [`MAX_WIDTH`]).
    #[error("invalid network configuration: {0}")]
    InvalidConfig(String),
    /// A training option out of range.
    #[error("invalid training option: {0}")]
    InvalidOption(String),
    /// Weights or standardisers that are inconsistent with each other.
    #[error("inconsistent model: {0}")]
    InvalidModel(String),
    /// The loss became NaN or infinite (usually a learning rate too large).
    #[error(
        "training diverged at epoch {epoch} (train MSE {train_mse}, validation MSE \
         {validation_mse}); lower the learning rate"
    )]
    Diverged {
        /// 1-based epoch.
        epoch: usize,
        /// Train MSE of that epoch.
        train_mse: f64,
        /// Validation MSE of that epoch.
        validation_mse: f64,
    },
    /// A string that names no activation.
    #[error("unknown activation {0:?} (expected \"tanh\" or \"relu\")")]
    UnknownActivation(String),
    /// An error inside candle.
    #[error("candle: {0}")]
    Candle(#[from] candle_core::Error),
    /// A model file that is missing, unreadable, truncated, corrupt or inconsistent.
    #[error("model file {file}: {message}")]
    ModelFile {
        /// The file (path or name given for errors).
        file: String,
        /// What is wrong with it.
        message: String,
    },
}

/// Checks that every value of a row-major matrix is finite; names the first bad cell.
pub(crate) fn check_finite(what: &str, data: &[f64], ncols: usize) -> Result<(), LearnError> {
    match data.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(LearnError::NonFinite {
            what: what.to_string(),
            row: i / ncols.max(1),
            col: i % ncols.max(1),
            value: data[i],
        }),
    }
}
