//! The `j2lambert` binary: parses the command line and dispatches.

use clap::Parser;
use j2lambert::cli::{Cli, run};

fn main() {
    if let Err(e) = run(Cli::parse()) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
