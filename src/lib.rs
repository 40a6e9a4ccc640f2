//! j2lambert: a fast solver for the J2-perturbed Lambert problem around oblate planets,
//! after Yang, Li, Feng & Vasile, "Fast solver for J2-perturbed Lambert problem using deep
//! neural network", JGCD 2022.
//!
//! Layers, bottom to top (a module imports only from those above it in this list):
//! [`rng`], [`body`] -> [`dynamics`], [`kepler`] -> [`learn`] -> [`solve`] -> [`bench`], [`scenario`] -> [`tui`] -> `cli`
//! ([`paths`] beside them).

/// Atomic file writes (temporary file, then rename).
pub mod atomic_file;
/// The solver benchmark (`j2lambert bench`): random legs with known solutions, per-method and
/// per-N statistics.
pub mod bench;
/// Central bodies (mu, R, J2) and the built-in table.
pub mod body;
/// Command-line front end (clap): one file per subcommand.
pub mod cli;
/// J2 acceleration, DOP853 integration, propagation with the state-transition matrix.
pub mod dynamics;
/// Errors and their causes as one line of text; text cut to a width.
pub mod error_text;
/// Trajectory export of converged arcs: CCSDS OEM 2.0 and CSV ephemerides.
pub mod export;
/// Keplerian Lambert (Izzo 2015), elements, spherical coordinates, Kepler propagation.
pub mod kepler;
/// The neural-network guess generator: standardisation, MLP training (candle), the
/// allocation-free inference pass and model files.
pub mod learn;
/// User directories for models and scenarios.
pub mod paths;
/// An independent extended-precision J2 propagator (double-double Gragg–Bulirsch–Stoer),
/// sharing no code with [`dynamics`]: the truth the bench and the tests check against.
pub mod reference;
/// Seeded, reproducible random numbers.
pub mod rng;
/// Porkchop scans: one leg solved under J2 over a grid of departure epoch x tof.
pub mod scan;
/// Scenario files: tours of legs between positions, orbits and moons; load, check, solve, save.
pub mod scenario;
/// J2-perturbed Lambert solvers (sn, hl) on a common leg / solution / shooting core.
pub mod solve;
/// The terminal UI: panes for bodies, legs, results and plots over a background solver.
pub mod tui;

pub use body::{Body, BodyError};
pub use nalgebra::{Matrix3, Matrix6, Vector3};
