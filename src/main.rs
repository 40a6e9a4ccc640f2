//! The `j2lambert` binary: parses the command line, dispatches, and turns the outcome into the
//! exit status: 0 done, 1 done in part or failed while working, 2 bad arguments or unreadable
//! input (see README.md, "Commands").

use clap::Parser;
use j2lambert::cli::{Cli, Outcome, error_chain, run};
use std::process::ExitCode;

fn main() -> ExitCode {
    catch_file_size_limit();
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

/// Past a file-size limit (`ulimit -f`) the kernel sends SIGXFSZ, whose default action kills
/// the process mid-write and leaves its temporary file behind. Caught, the write fails with
/// "File too large" instead: the error is reported, the temporary file removed, the old file
/// kept. (A caught signal is reset by exec, so child processes are unaffected.)
fn catch_file_size_limit() {
    #[cfg(unix)]
    {
        let flag = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let _ = signal_hook::flag::register(signal_hook::consts::SIGXFSZ, flag);
    }
}
