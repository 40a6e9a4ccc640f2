//! Keplerian (two-body) tools: Izzo's multi-revolution Lambert solver, classical elements,
//! spherical coordinates and universal-variable propagation.
//!
//! One algorithm per file, each with its source and conventions in its header:
//! - [`lambert`](crate::kepler::lambert): Izzo 2015, all solutions up to N revolutions,
//!   ordered `[0, 1 left, 1 right, 2 left, ...]`; Left = smaller semi-major axis.
//! - [`kepler_propagate`](crate::kepler::kepler_propagate): universal variables with f and g
//!   (the test oracle of the J2 propagator, and the sample generator's Keplerian leg).
//! - [`elements`](crate::kepler::elements): osculating elements <-> Cartesian, anomalies.
//! - [`spherical`](crate::kepler::spherical): (magnitude, azimuth, elevation) of a vector.
//! - [`mean_elements`](crate::kepler::mean_elements): first-order J2 mean <-> osculating
//!   elements (Brouwer's short-period terms in Lyddane's form).
//! - [`swept`](crate::kepler::swept): the angle a two-body arc sweeps, whole turns included.
//! - [`j2_plane`](crate::kepler::j2_plane): the first-order secular J2 transfer plane of a leg
//!   whose rf lies near r0's line.
//!
//! Units everywhere: km, km/s, s, rad; `mu` in km^3/s^2.

pub mod elements;
pub mod j2_plane;
pub mod kepler_propagate;
pub mod lambert;
pub mod mean_elements;
pub mod sensitivity;
pub mod spherical;
pub mod swept;

pub use elements::{
    CIRCULAR_E, EQUATORIAL_SIN_I, Elements, eccentric_to_mean_anomaly, eccentric_to_true_anomaly,
    elements_from_state, from_rp_ra, mean_to_eccentric_anomaly, mean_to_true_anomaly,
    state_from_elements, true_to_eccentric_anomaly, true_to_mean_anomaly,
};
pub use kepler_propagate::{KeplerError, propagate_kepler, stumpff};
pub use lambert::{
    Branch, DEGENERATE_SIN, Direction, InfeasibleRevs, LambertError, LambertSet, LambertSolution,
    MAX_REVS_LIMIT, Transfer, min_tof_s, solve_lambert, solve_lambert_branch,
};
pub use mean_elements::{
    MeanAnomalyElements, mean_elements_from_state, mean_to_osculating, osculating_to_mean,
};
pub use sensitivity::position_velocity_sensitivity;
pub use spherical::{from_spherical, to_spherical};
pub use swept::{periapsis_in_arc_km, swept_angle_rad};
