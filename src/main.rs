//! The `j2lambert` binary: parses the command line and dispatches.

use clap::Parser;

#[derive(Parser)]
#[command(
    name = "j2lambert",
    version,
    about = "Fast J2-perturbed Lambert solver"
)]
struct Cli {}

fn main() {
    let _ = Cli::parse();
    println!("j2lambert: run `j2lambert --help` for commands");
}
