//! Keplerian (two-body) tools: Izzo's multi-revolution Lambert solver, classical elements,
//! spherical coordinates and universal-variable propagation.
//!
//! One algorithm per file, each with its source and conventions in its header:
//! - [`kepler_propagate`](crate::kepler::kepler_propagate): universal variables with f and g
//!   (the test oracle of the J2 propagator, and the sample generator's Keplerian leg).
//!
//! Units everywhere: km, km/s, s, rad; `mu` in km^3/s^2.

pub mod kepler_propagate;

pub use kepler_propagate::{KeplerError, propagate_kepler, stumpff};
