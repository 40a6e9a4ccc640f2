//! The arguments every transfer command shares (`lambert`, `solve`): body, endpoints, time of
//! flight, sense of motion and the plane hint.

use super::parse;
use crate::Vector3;
use crate::kepler::Direction;

/// Body, endpoints, time of flight, direction and plane hint of one transfer.
#[derive(clap::Args, Debug, Clone)]
pub struct TransferArgs {
    #[command(flatten)]
    pub body: super::body_args::BodyArgs,
    /// Departure position x,y,z (km).
    #[arg(long, value_parser = parse::vec3, allow_hyphen_values = true)]
    pub r0: Vector3<f64>,
    /// Arrival position x,y,z (km).
    #[arg(long, value_parser = parse::vec3, allow_hyphen_values = true)]
    pub rf: Vector3<f64>,
    /// Time of flight (s).
    #[arg(long, value_parser = parse::finite, allow_hyphen_values = true)]
    pub tof: f64,
    /// Retrograde transfer (h_z < 0) instead of prograde.
    #[arg(long)]
    pub retrograde: bool,
    /// Orbit-normal hint x,y,z (e.g. the departure orbit's angular momentum), needed when the
    /// transfer angle is 0, 180 or 360 deg.
    #[arg(long, value_parser = parse::vec3, allow_hyphen_values = true)]
    pub normal: Option<Vector3<f64>>,
}

impl TransferArgs {
    /// Prograde unless `--retrograde`.
    pub fn direction(&self) -> Direction {
        if self.retrograde {
            Direction::Retrograde
        } else {
            Direction::Prograde
        }
    }
}
