//! Command-line front end: one file per subcommand, each printing a readable table by default
//! and a JSON contract with `--json`.

pub mod bodies;
pub mod lambert;
pub mod output;
pub mod parse;
pub mod propagate;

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
    /// List the built-in bodies and their constants.
    Bodies(bodies::Args),
}

/// Runs a parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Some(Command::Propagate(a)) => propagate::run(&a),
        Some(Command::Lambert(a)) => lambert::run(&a),
        Some(Command::Bodies(a)) => bodies::run(&a),
        None => {
            use clap::CommandFactory;
            Cli::command().print_help()?;
            println!();
            Ok(())
        }
    }
}
