//! The SCENARIO argument of `check`, `run` and `tui`: a file path, else a file of the user
//! scenario directory, else a shipped scenario by name ("jovian-tour").

use super::{Loaded, Scenario, shipped};
use std::path::{Path, PathBuf};

/// Where a scenario came from, so that a save goes back to the right place.
#[derive(Clone, Debug, PartialEq)]
pub enum ScenarioOrigin {
    File(PathBuf),
    /// A scenario built into the binary (scenarios/<stem>.toml).
    Shipped(String),
}

/// Loads `arg` (see the module documentation).
pub fn load_scenario(arg: &str) -> anyhow::Result<(Loaded, ScenarioOrigin)> {
    let direct = Path::new(arg);
    let mut candidates = vec![direct.to_path_buf()];
    if let Some(dir) = crate::paths::user_scenario_dir()
        && direct.is_relative()
    {
        candidates.push(dir.join(arg));
        candidates.push(dir.join(format!("{arg}.toml")));
    }
    if let Some(p) = candidates.iter().find(|p| p.is_file()) {
        return Ok((Scenario::load(p)?, ScenarioOrigin::File(p.clone())));
    }
    if let Some(text) = shipped::find(arg) {
        let stem = arg.strip_suffix(".toml").unwrap_or(arg);
        let loaded = Scenario::parse(text, &shipped::origin(stem))?;
        return Ok((loaded, ScenarioOrigin::Shipped(stem.to_string())));
    }
    let shipped: Vec<&str> = shipped::SHIPPED.iter().map(|s| s.0).collect();
    anyhow::bail!(
        "no scenario '{arg}': not a file{}, and not a shipped scenario ({})",
        crate::paths::user_scenario_dir()
            .map(|d| format!(" here or in {}", d.display()))
            .unwrap_or_default(),
        shipped.join(", ")
    )
}
