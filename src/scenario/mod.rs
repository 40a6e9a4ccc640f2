//! Scenario files: an analyst's plan, a central body and a sequence of transfer legs, loaded
//! from TOML, checked, solved and saved back.
//!
//! - [`format`]: what a file holds (serde types); [`duration`]: "3.5 d"-style times;
//! - [`moons`]: the built-in moons (mass, size, mean-element orbits) usable as endpoints and
//!   flyby targets; [`time`]: calendar dates and the TDB time scale;
//! - [`flyby`]: a gravity-assist flyby between two legs (v-infinity matching, turn, Δv);
//! - [`load`]: parsing with file, line, column and field in every error; a bad leg is
//!   reported and kept, the others load; [`source`]: where each key was written, so that
//!   the problems found after parsing point into the file too;
//! - [`save`]: TOML output and the atomic save (temporary file, then rename);
//! - [`plan`]: from a file's legs to solvable [`crate::solve::Leg`]s (positions, epochs,
//!   revolution counts and branches), each physical error naming its leg and field;
//! - [`tour`]: solving planned legs and their departure / arrival / total Δv;
//! - [`edit`]: field-by-field editing of a leg (the TUI's form);
//! - [`shipped`]: the scenarios of `scenarios/`, built into the binary.
//!
//! Epochs inside are TDB seconds past the scenario epoch (`epoch`, a UTC date; J2000 TDB,
//! 2000-01-01T12:00:00 TDB, when the file gives none); leg epochs may be dates.

pub mod duration;
pub mod edit;
pub mod flyby;
pub mod format;
pub mod load;
pub mod moons;
pub mod plan;
pub mod report;
pub mod resolve;
pub mod save;
pub mod shipped;
pub mod source;
pub mod time;
pub mod tour;

pub use duration::{Duration, DurationError};
pub use edit::EditError;
pub use format::{
    BodySpec, BranchChoice, Endpoint, FormatError, LegSpec, MethodName, MoonSpec, Revs, SolverSpec,
};
pub use load::{Issue, LegRef, LoadError, Loaded};
pub use plan::PlannedLeg;
pub use save::SaveError;
pub use source::{Location, SourceMap};
pub use time::{Date, DateError, EpochSpec};
pub use tour::{LegResult, VariantResult, solve_leg};

/// A scenario: a central body, solver defaults, moon overrides and legs, in file order.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    pub name: String,
    pub body: BodySpec,
    /// The scenario epoch (None: J2000 TDB).
    pub epoch: Option<Date>,
    pub solver: SolverSpec,
    pub moons: Vec<MoonSpec>,
    /// The legs that parsed, in file order.
    pub legs: Vec<LegSpec>,
    /// Legs that did not parse, kept verbatim so that saving does not lose them.
    pub rejected: Vec<RejectedLeg>,
}

/// A `[[legs]]` table that did not parse.
#[derive(Clone, Debug, PartialEq)]
pub struct RejectedLeg {
    /// Its 0-based position among the file's `[[legs]]` tables.
    pub index: usize,
    /// The table as written.
    pub raw: toml::Table,
    /// Why it was rejected.
    pub issue: Issue,
}
