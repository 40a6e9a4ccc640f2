//! Command-line front end: one file per subcommand, each printing a readable table by default
//! and a JSON contract with `--json`.

/// Returns a [`CliError::Input`] with a formatted message, like `anyhow::bail!` (defined
/// before the subcommand modules, which use it).
macro_rules! bail_input {
    ($($arg:tt)*) => {
        return Err($crate::cli::CliError::Input(::anyhow::anyhow!($($arg)*)))
    };
}

pub mod batch;
pub mod bench;
pub mod bodies;
pub mod body_args;
pub mod check;
pub mod export;
pub mod forms;
pub mod lambert;
pub mod models;
pub mod output;
pub mod parse;
pub mod paths;
pub mod progress;
pub mod propagate;
pub mod run;
pub mod samples;
pub mod scan;
pub mod solve;
pub mod train;
pub mod transfer;
pub mod tui;
pub mod validate;

use clap::{Parser, Subcommand};

/// j2lambert: a fast J2-perturbed Lambert solver for tours around oblate planets.
#[derive(Parser, Debug)]
#[command(name = "j2lambert", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Propagate a Cartesian state under two-body + J2 gravity.
    Propagate(propagate::Args),
    /// Solve the Keplerian Lambert problem: all solutions up to N revolutions.
    Lambert(lambert::Args),
    /// Solve the J2-perturbed Lambert problem for one leg (fast by default; dnn, sn, hl or all).
    Solve(solve::Args),
    /// Solve a JSON-lines file of legs in parallel, one JSON result line per input line.
    Batch(batch::Args),
    /// List the built-in bodies and their constants.
    Bodies(bodies::Args),
    /// Generate training samples (the paper's five-step method; nothing is solved).
    Samples(samples::Args),
    /// Train a guess model (IGG) for one body.
    Train(train::Args),
    /// List the model library: each body's network and where it was loaded from.
    Models(models::Args),
    /// Guess quality of a body's model on fresh samples (Keplerian vs network guess).
    Validate(validate::Args),
    /// The paper's sample-form study: Tables 2-3 and, with --train-epochs, Fig. 3.
    Forms(forms::Args),
    /// Benchmark the solvers on random legs with known solutions (per method and N).
    Bench(bench::Args),
    /// Validate a scenario file without solving (every problem with file, line, leg and field).
    Check(check::Args),
    /// Solve every leg of a scenario and print the Δv, miss, iterations and time per method.
    Run(run::Args),
    /// Porkchop grid of one leg under J2: departure date x tof over N and branches, to CSV,
    /// JSON and an SVG heat map.
    Scan(scan::Args),
    /// Export converged arcs of a scenario as a CCSDS OEM 2.0 file and a CSV ephemeris.
    Export(export::Args),
    /// Print the user scenario and model directories and the model search order.
    Paths(paths::Args),
    /// The terminal UI on a scenario (the default command: `j2lambert` alone opens it); with
    /// --forms FILE, the Fig. 3 training curves of a `forms` report.
    Tui(tui::Args),
}

/// How a command that ran to its end went; see [`CliError`] for one that stopped early.
#[derive(Clone, Debug, PartialEq, Eq)]
#[must_use]
pub enum Outcome {
    /// Everything asked for was done: exit status 0.
    Success,
    /// The work was done and its results written, but part of it failed (a leg that did not
    /// converge or has a problem, a batch line that failed); the text sums it up, e.g.
    /// "2 problem(s) in tour.toml": exit status 1.
    PartlyFailed(String),
}

/// Why a command stopped early, and so its exit status.
#[derive(Debug)]
pub enum CliError {
    /// Bad arguments (beyond what clap checks), or input that cannot be read or parsed:
    /// nothing was done. Exit status 2, as for clap's usage errors.
    Input(anyhow::Error),
    /// The work failed on the way (a propagation, a training run, writing the results):
    /// exit status 1.
    Failed(anyhow::Error),
}

/// What a command returns.
pub type CmdResult = Result<Outcome, CliError>;

/// Exit status of a command that did what it was asked.
pub const EXIT_SUCCESS: u8 = 0;
/// Exit status of work done in part, or of a failure while working.
pub const EXIT_FAILURE: u8 = 1;
/// Exit status of bad arguments or unreadable input (clap's usage errors give it too).
pub const EXIT_USAGE: u8 = 2;

impl CliError {
    /// A [`CliError::Input`].
    pub fn input(e: impl Into<anyhow::Error>) -> CliError {
        CliError::Input(e.into())
    }

    /// The process exit status this error gives.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Input(_) => EXIT_USAGE,
            CliError::Failed(_) => EXIT_FAILURE,
        }
    }

    /// The error with its causes.
    pub fn error(&self) -> &anyhow::Error {
        match self {
            CliError::Input(e) | CliError::Failed(e) => e,
        }
    }
}

/// Any other error is a failure while working ([`CliError::Failed`]); input errors are
/// marked as such with [`CliError::input`], [`BadInput::bad_input`] or `bail_input!`.
impl<E: Into<anyhow::Error>> From<E> for CliError {
    fn from(e: E) -> Self {
        CliError::Failed(e.into())
    }
}

/// Marks the error of a result as bad input ([`CliError::Input`], exit status 2).
pub trait BadInput<T> {
    fn bad_input(self) -> Result<T, CliError>;
}

impl<T, E: Into<anyhow::Error>> BadInput<T> for Result<T, E> {
    fn bad_input(self) -> Result<T, CliError> {
        self.map_err(CliError::input)
    }
}

impl Outcome {
    /// The process exit status.
    pub fn exit_code(&self) -> u8 {
        match self {
            Outcome::Success => EXIT_SUCCESS,
            Outcome::PartlyFailed(_) => EXIT_FAILURE,
        }
    }
}

pub use crate::error_text::error_chain;

/// Runs a parsed command line.
pub fn run(cli: Cli) -> CmdResult {
    match cli.command {
        Some(Command::Propagate(a)) => propagate::run(&a),
        Some(Command::Lambert(a)) => lambert::run(&a),
        Some(Command::Solve(a)) => solve::run(&a),
        Some(Command::Batch(a)) => batch::run(&a),
        Some(Command::Bodies(a)) => bodies::run(&a),
        Some(Command::Samples(a)) => samples::run(&a),
        Some(Command::Train(a)) => train::run(&a),
        Some(Command::Models(a)) => models::run(&a),
        Some(Command::Validate(a)) => validate::run(&a),
        Some(Command::Forms(a)) => forms::run(&a),
        Some(Command::Bench(a)) => bench::run(&a),
        Some(Command::Check(a)) => check::run(&a),
        Some(Command::Run(a)) => run::run(&a),
        Some(Command::Scan(a)) => scan::run(&a),
        Some(Command::Export(a)) => export::run(&a),
        Some(Command::Paths(a)) => paths::run(&a),
        Some(Command::Tui(a)) => tui::run(&a),
        // The TUI on the default scenario; the help when stdout is not a terminal.
        None if std::io::IsTerminal::is_terminal(&std::io::stdout()) => {
            tui::run(&tui::Args::default())
        }
        None => {
            use clap::CommandFactory;
            Cli::command().print_help()?;
            println!();
            Ok(Outcome::Success)
        }
    }
}

/// A rayon pool of `threads` workers (all cores when `None`); 0 is bad input.
pub fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool, CliError> {
    if threads == Some(0) {
        bail_input!("--threads must be at least 1, got 0");
    }
    Ok(rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, thiserror::Error)]
    #[error("outer: {0}")]
    struct Repeats(#[source] std::io::Error);

    #[test]
    fn the_chain_is_one_line_without_repeats() {
        let io = || std::io::Error::new(std::io::ErrorKind::NotFound, "no such file");
        let e = anyhow::Error::new(io()).context("cannot read input file 'x'");
        assert_eq!(error_chain(&e), "cannot read input file 'x': no such file");
        let e = anyhow::Error::new(Repeats(io())).context("top");
        assert_eq!(error_chain(&e), "top: outer: no such file");
    }

    #[test]
    fn errors_carry_their_exit_class() {
        let bad: Result<(), std::io::Error> = Err(std::io::Error::other("x"));
        assert_eq!(bad.bad_input().unwrap_err().exit_code(), EXIT_USAGE);
        let failed: CliError = anyhow::anyhow!("x").into();
        assert_eq!(failed.exit_code(), EXIT_FAILURE);
        assert_eq!(thread_pool(Some(0)).unwrap_err().exit_code(), EXIT_USAGE);
        assert_eq!(
            Outcome::PartlyFailed("1 leg".into()).exit_code(),
            EXIT_FAILURE
        );
        assert_eq!(Outcome::Success.exit_code(), EXIT_SUCCESS);
    }
}
