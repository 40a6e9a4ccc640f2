//! The network's architecture (layer sizes and activation), without candle: the inference
//! pass ([`super::inference`]) and the model files read it, training
//! ([`super::network`]) builds candle layers from it.

use super::LearnError;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// The widest layer the allocation-free forward pass supports (inputs, hidden width and
/// outputs alike). The two scratch buffers take `2 * MAX_WIDTH * 8` = 4 KiB of stack.
pub const MAX_WIDTH: usize = 256;

/// Hidden-layer activation. The output layer is always linear.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Activation {
    /// Hyperbolic tangent (the paper's choice).
    Tanh,
    /// Rectified linear unit, `max(x, 0)`.
    Relu,
}

impl fmt::Display for Activation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Activation::Tanh => "tanh",
            Activation::Relu => "relu",
        })
    }
}

impl FromStr for Activation {
    type Err = LearnError;
    fn from_str(s: &str) -> Result<Self, LearnError> {
        match s.trim().to_ascii_lowercase().as_str() {
            "tanh" => Ok(Activation::Tanh),
            "relu" => Ok(Activation::Relu),
            _ => Err(LearnError::UnknownActivation(s.to_string())),
        }
    }
}

/// The most hidden layers a configuration may declare (a guard against corrupt files).
const MAX_HIDDEN_LAYERS: usize = 1024;

/// A multilayer perceptron: `inputs -> width (x hidden_layers, activation) -> outputs`.
/// The output layer is linear: the network predicts standardised targets, which may take
/// any sign and size.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct MlpConfig {
    /// Number of input features.
    pub inputs: usize,
    /// Number of outputs.
    pub outputs: usize,
    /// Number of hidden layers (0 gives a linear model).
    pub hidden_layers: usize,
    /// Neurons per hidden layer (ignored when `hidden_layers` is 0).
    pub width: usize,
    /// Hidden-layer activation.
    pub activation: Activation,
}

impl fmt::Display for MlpConfig {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.inputs)?;
        for _ in 0..self.hidden_layers {
            write!(f, "-{}", self.width)?;
        }
        write!(f, "-{} {}", self.outputs, self.activation)
    }
}

impl MlpConfig {
    /// The paper's network: 10 inputs, 4 hidden tanh layers of 50, 3 outputs.
    pub fn paper() -> Self {
        MlpConfig {
            inputs: 10,
            outputs: 3,
            hidden_layers: 4,
            width: 50,
            activation: Activation::Tanh,
        }
    }

    /// Checks the sizes: inputs, outputs and (with hidden layers) width in 1..=[`MAX_WIDTH`].
    pub fn validate(&self) -> Result<(), LearnError> {
        let check = |name: &str, v: usize| {
            if v == 0 || v > MAX_WIDTH {
                Err(LearnError::InvalidConfig(format!(
                    "{name} = {v}, must be between 1 and {MAX_WIDTH}"
                )))
            } else {
                Ok(())
            }
        };
        check("inputs", self.inputs)?;
        check("outputs", self.outputs)?;
        if self.hidden_layers > MAX_HIDDEN_LAYERS {
            return Err(LearnError::InvalidConfig(format!(
                "hidden_layers = {}, at most {MAX_HIDDEN_LAYERS}",
                self.hidden_layers
            )));
        }
        if self.hidden_layers > 0 {
            check("width", self.width)?;
        }
        Ok(())
    }

    /// `(inputs, outputs)` of each dense layer, hidden layers first.
    pub fn layer_dims(&self) -> Vec<(usize, usize)> {
        let mut dims = Vec::with_capacity(self.hidden_layers + 1);
        let mut prev = self.inputs;
        for _ in 0..self.hidden_layers {
            dims.push((prev, self.width));
            prev = self.width;
        }
        dims.push((prev, self.outputs));
        dims
    }

    /// Number of trainable parameters (weights and biases).
    pub fn parameter_count(&self) -> usize {
        self.layer_dims().iter().map(|(i, o)| (i + 1) * o).sum()
    }
}
