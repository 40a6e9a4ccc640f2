//! Where the scenario on screen came from (so that `s` saves to the right place), shared by
//! the app state and the events that report an opened file.

use std::path::PathBuf;

/// Where the scenario came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Source {
    /// A file.
    File(PathBuf),
    /// A scenario built into the binary (scenarios/<stem>.toml); saving asks for a path.
    Shipped(String),
}
