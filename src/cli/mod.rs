//! Command-line front end: one file per subcommand, each printing a readable table by default
//! and a JSON contract with `--json`.

pub mod batch;
pub mod bench;
pub mod bodies;
pub mod check;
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
pub mod scenario_arg;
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
    /// Solve the J2-perturbed Lambert problem for one leg (sn, hl or all methods).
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
    /// Print the user scenario and model directories and the model search order.
    Paths(paths::Args),
    /// The terminal UI on a scenario (the default command: `j2lambert` alone opens it); with
    /// --forms FILE, the Fig. 3 training curves of a `forms` report.
    Tui(tui::Args),
}

/// Runs a parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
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
            Ok(())
        }
    }
}

/// A rayon pool of `threads` workers (all cores when `None`).
pub fn thread_pool(threads: Option<usize>) -> anyhow::Result<rayon::ThreadPool> {
    if threads == Some(0) {
        anyhow::bail!("--threads must be at least 1, got 0");
    }
    Ok(rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()?)
}
