//! The data of the Fig. 3 view (`j2lambert tui --forms FILE`): the training curves of the
//! eight sample forms, read from the JSON report that `j2lambert forms --train-epochs E
//! --json FILE` writes (see `src/cli/forms.rs`, `report_json`).
//!
//! The part of the report used here:
//!
//! ```json
//! { "body": {"name": "jupiter", ...}, "count": 100000, "used": 99980,
//!   "training": { "forms": [ { "form": "S_v-Car", "best_epoch": 37,
//!       "history": [ {"epoch": 1, "train_mse": 0.41, "validation_mse": 0.38}, ... ] }, ... ] } }
//! ```
//!
//! `body`, `count`, `used`, `best_epoch` and `train_mse` are optional (they only label the
//! chart, or feed the training curves). An MSE
//! that is `null` (the report writes a NaN or infinity so), zero or negative is kept out of
//! the curve: it has no place on a log scale. Anything else that is not as above is an error
//! that says what is missing, and [`load`] adds the file's name.

use serde_json::Value;
use std::path::{Path, PathBuf};

/// One form's curves: (epoch, MSE) points, only finite positive MSEs.
#[derive(Clone, Debug, PartialEq)]
pub struct FormCurves {
    /// The form's name, e.g. `S_dv2-Sph`.
    pub name: String,
    /// Validation MSE per epoch.
    pub validation: Vec<(f64, f64)>,
    /// Training MSE per epoch (the mean over the epoch's minibatches).
    pub train: Vec<(f64, f64)>,
    /// Epochs in the file's history, plotted or not.
    pub epochs: usize,
    /// The epoch of the lowest validation MSE, when the file gives it.
    pub best_epoch: Option<u64>,
}

/// Everything the Fig. 3 view shows.
#[derive(Clone, Debug, PartialEq)]
pub struct Fig3Data {
    /// The central body's name, when the file gives it.
    pub body: Option<String>,
    /// Samples generated (`count`), when the file gives it.
    pub count: Option<u64>,
    /// Samples used by every form (`used`), when the file gives it.
    pub used: Option<u64>,
    /// One entry per form, in the file's order.
    pub forms: Vec<FormCurves>,
}

/// A forms file that cannot be shown: which file, and why.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("cannot show Fig. 3 from {}: {what}", path.display())]
pub struct Fig3Error {
    /// The file.
    pub path: PathBuf,
    /// What is wrong with it.
    pub what: String,
}

/// Reads and parses a forms report.
pub fn load(path: &Path) -> Result<Fig3Data, Fig3Error> {
    let fail = |what: String| Fig3Error {
        path: path.to_path_buf(),
        what,
    };
    let text = std::fs::read_to_string(path).map_err(|e| fail(format!("cannot read it: {e}")))?;
    let json: Value = serde_json::from_str(&text).map_err(|e| {
        fail(format!(
            "it is not JSON ({e}); expected the report of `j2lambert forms --json`"
        ))
    })?;
    Fig3Data::from_json(&json).map_err(fail)
}

impl Fig3Data {
    /// The curves of a parsed forms report; the error says what is missing or malformed.
    pub fn from_json(json: &Value) -> Result<Fig3Data, String> {
        let top = json
            .as_object()
            .ok_or("expected a JSON object (the report of `j2lambert forms --json`)")?;
        let training = match top.get("training") {
            None | Some(Value::Null) => {
                return Err(
                    "it has no training curves (\"training\" is missing or null): \
                            write it with `j2lambert forms --train-epochs E --json FILE`"
                        .into(),
                );
            }
            Some(t) => t,
        };
        let forms = training
            .get("forms")
            .and_then(Value::as_array)
            .ok_or("\"training.forms\" is missing or not a list")?;
        if forms.is_empty() {
            return Err("\"training.forms\" is empty: no curves to show".into());
        }
        let forms = forms
            .iter()
            .enumerate()
            .map(|(k, f)| form_curves(f, &format!("training.forms[{k}]")))
            .collect::<Result<Vec<_>, _>>()?;
        let body = match top.get("body") {
            Some(Value::String(s)) => Some(s.clone()),
            Some(b) => b.get("name").and_then(Value::as_str).map(String::from),
            None => None,
        };
        Ok(Fig3Data {
            body,
            count: top.get("count").and_then(Value::as_u64),
            used: top.get("used").and_then(Value::as_u64),
            forms,
        })
    }

    /// The most epochs of any form.
    pub fn epochs(&self) -> usize {
        self.forms.iter().map(|f| f.epochs).max().unwrap_or(0)
    }
}

fn form_curves(f: &Value, at: &str) -> Result<FormCurves, String> {
    let name = f
        .get("form")
        .and_then(Value::as_str)
        .ok_or_else(|| format!("\"{at}.form\" (the form's name) is missing or not a string"))?;
    let history = f
        .get("history")
        .and_then(Value::as_array)
        .ok_or_else(|| format!("\"{at}.history\" ({name}'s curve) is missing or not a list"))?;
    let mut validation = Vec::new();
    let mut train = Vec::new();
    for (k, h) in history.iter().enumerate() {
        let here = format!("{at}.history[{k}]");
        let epoch = h
            .get("epoch")
            .and_then(Value::as_f64)
            .filter(|e| e.is_finite())
            .ok_or_else(|| format!("\"{here}.epoch\" is missing or not a number"))?;
        if h.get("validation_mse").is_none() {
            return Err(format!("\"{here}.validation_mse\" is missing"));
        }
        if let Some(v) = mse(h, "validation_mse", &here)? {
            validation.push((epoch, v));
        }
        if let Some(v) = mse(h, "train_mse", &here)? {
            train.push((epoch, v));
        }
    }
    Ok(FormCurves {
        name: name.to_string(),
        validation,
        train,
        epochs: history.len(),
        best_epoch: f.get("best_epoch").and_then(Value::as_u64),
    })
}

/// An MSE worth plotting on a log scale: `None` for a missing or null value (how the report
/// writes a NaN) and for one that is not finite and positive; an error for a non-number.
/// (`validation_mse` must be there, if null; `train_mse` may be left out.)
fn mse(h: &Value, key: &str, at: &str) -> Result<Option<f64>, String> {
    match h.get(key) {
        None | Some(Value::Null) => Ok(None),
        Some(Value::Number(n)) => Ok(n.as_f64().filter(|v| v.is_finite() && *v > 0.0)),
        Some(_) => Err(format!("\"{at}.{key}\" is not a number")),
    }
}
