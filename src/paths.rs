//! User paths (via `directories`): the user's model and scenario directories.
//! `J2LAMBERT_HOME`, when set, replaces the platform data directory (tests use a temporary one).

use std::path::PathBuf;

/// The base of j2lambert's user data: `$J2LAMBERT_HOME`, or the platform data directory.
pub fn user_data_dir() -> Option<PathBuf> {
    if let Some(home) = std::env::var_os("J2LAMBERT_HOME") {
        return Some(PathBuf::from(home));
    }
    directories::ProjectDirs::from("", "", "j2lambert").map(|d| d.data_dir().to_path_buf())
}

/// Where user-trained models live (searched after `--models`, before the built-in ones).
pub fn user_model_dir() -> Option<PathBuf> {
    user_data_dir().map(|d| d.join("models"))
}

/// Where user scenarios live.
pub fn user_scenario_dir() -> Option<PathBuf> {
    user_data_dir().map(|d| d.join("scenarios"))
}
