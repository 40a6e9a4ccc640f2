//! `--body NAME`, or `--mu MU --radius R --j2 J2` for a body of one's own: the central body of
//! `solve`, `lambert`, `batch`'s default, `validate` and `bench`. A custom body's legs are
//! seeded by the universal guess model (`j2lambert models` says which model serves which body).

use super::parse;
use super::{BadInput, CliError};
use crate::body::Body;

/// The name a body given by `--mu --radius --j2` goes by.
pub const CUSTOM_NAME: &str = "custom";

/// The central body: a built-in name, or the constants of a custom body.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct BodyArgs {
    /// Central body (built-in name); or give --mu, --radius and --j2 instead.
    #[arg(long, value_parser = parse::body, conflicts_with_all = ["mu", "radius", "j2"])]
    pub body: Option<Body>,
    /// A custom body's gravitational parameter, km^3/s^2 (with --radius and --j2).
    #[arg(long, value_parser = parse::finite, allow_hyphen_values = true,
          requires_all = ["radius", "j2"])]
    pub mu: Option<f64>,
    /// A custom body's equatorial radius, km (with --mu and --j2).
    #[arg(long, value_parser = parse::finite, allow_hyphen_values = true,
          requires_all = ["mu", "j2"])]
    pub radius: Option<f64>,
    /// A custom body's J2, in [0, 0.05] (with --mu and --radius).
    #[arg(long, value_parser = parse::finite, allow_hyphen_values = true,
          requires_all = ["mu", "radius"])]
    pub j2: Option<f64>,
}

impl BodyArgs {
    /// The body the flags name; `default` (a built-in name) when none is given, else an error.
    pub fn resolve(&self, default: Option<&str>) -> Result<Body, CliError> {
        if let Some(b) = &self.body {
            return Ok(b.clone());
        }
        match (self.mu, self.radius, self.j2) {
            (Some(mu), Some(r), Some(j2)) => Body::custom(CUSTOM_NAME, mu, r, j2).bad_input(),
            _ => match default {
                Some(name) => Body::builtin(name).bad_input(),
                None => Err(CliError::input(anyhow::anyhow!(
                    "no body: give --body NAME (one of {}) or a custom body's --mu, --radius \
                     and --j2",
                    Body::builtin_names().join(", ")
                ))),
            },
        }
    }
}
