//! The `j2lambert` binary: parses the command line, dispatches, and turns the outcome into the
//! exit status: 0 done, 1 done in part or failed while working, 2 bad arguments or unreadable
//! input (see README.md, "Commands").

use clap::Parser;
use j2lambert::cli::{Cli, Outcome, error_chain, run};
use std::process::ExitCode;

fn main() -> ExitCode {
    let code = match run(Cli::parse()) {
        Ok(outcome) => {
            if let Outcome::PartlyFailed(summary) = &outcome {
                eprintln!("error: {summary}");
            }
            outcome.exit_code()
        }
        Err(e) => {
            eprintln!("error: {}", error_chain(e.error()));
            e.exit_code()
        }
    };
    ExitCode::from(code)
}
