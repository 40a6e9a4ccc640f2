//! Writing scenarios: TOML with one `key = value` line per field (endpoints as inline
//! tables), and a save that never leaves a truncated file: the text goes to a temporary file
//! in the same directory, which is then renamed over the old one.
//!
//! Comments of a loaded file are not kept (the TOML is rebuilt from the scenario).

use super::{LegSpec, Scenario};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Why a save failed; the old file, if any, is untouched.
#[derive(Debug, thiserror::Error)]
pub enum SaveError {
    #[error("cannot write scenario {path}: {error}")]
    Io {
        path: PathBuf,
        error: crate::atomic_file::WriteError,
    },
    #[error("cannot write scenario field {field}: {error}")]
    Serialize { field: String, error: String },
}

/// `key = value` lines of a serialisable struct, values inline.
fn key_values<T: Serialize>(what: &str, value: &T) -> Result<String, SaveError> {
    let table = toml::Table::try_from(value).map_err(|e| SaveError::Serialize {
        field: what.to_string(),
        error: e.to_string(),
    })?;
    let mut s = String::new();
    for (k, v) in &table {
        s += &format!("{} = {}\n", key(k), v);
    }
    Ok(s)
}

/// A bare key when TOML allows it, else a quoted one.
fn key(k: &str) -> String {
    if !k.is_empty()
        && k.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    {
        k.to_string()
    } else {
        toml::Value::String(k.to_string()).to_string()
    }
}

impl Scenario {
    /// The scenario as TOML text; [`Scenario::parse`] of it gives the same scenario.
    pub fn to_toml(&self) -> Result<String, SaveError> {
        let mut s = String::new();
        s += &format!("name = {}\n", toml::Value::String(self.name.clone()));
        s += &format!(
            "body = {}\n",
            toml::Value::try_from(&self.body).map_err(|e| SaveError::Serialize {
                field: "body".into(),
                error: e.to_string(),
            })?
        );
        if let Some(e) = &self.epoch {
            s += &format!("epoch = {}\n", toml::Value::String(e.text.clone()));
        }
        if !self.solver.is_default() {
            s += "\n[solver]\n";
            s += &key_values("solver", &self.solver)?;
        }
        for m in &self.moons {
            s += "\n[[moons]]\n";
            s += &key_values("moons", m)?;
        }
        let total = self.legs.len() + self.rejected.len();
        let mut valid = self.legs.iter();
        for index in 0..total {
            s += "\n[[legs]]\n";
            match self.rejected.iter().find(|r| r.index == index) {
                Some(r) => s += &key_values("legs", &r.raw)?,
                None => {
                    if let Some(leg) = valid.next() {
                        s += &leg_text(leg)?;
                    }
                }
            }
        }
        Ok(s)
    }

    /// Saves to `path` safely (see [`crate::atomic_file`]: a temporary file beside it, then a
    /// rename; a directory, FIFO or device is refused, a symbolic link written through).
    pub fn save(&self, path: &Path) -> Result<(), SaveError> {
        let text = self.to_toml()?;
        write_atomic(path, text.as_bytes())
    }
}

fn leg_text(leg: &LegSpec) -> Result<String, SaveError> {
    key_values(&format!("legs '{}'", leg.name), leg)
}

/// Writes `bytes` to `path` safely (see [`crate::atomic_file`]).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), SaveError> {
    crate::atomic_file::write_atomic(path, bytes).map_err(|error| SaveError::Io {
        path: path.to_path_buf(),
        error,
    })
}
