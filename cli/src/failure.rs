//! Why a command failed, how that is reported (one line per failure on
//! stderr, exit code 2 for usage problems and 1 for the rest), and the
//! helper every command ends with ([`check_runs`]).

use std::path::PathBuf;
use std::process::ExitCode;

/// Why a command failed: usage problems exit 2, the rest 1.
#[derive(Debug)]
pub enum Failure {
    /// Bad arguments or an unusable output folder.
    Usage(String),
    /// A simulation could not be set up.
    Run(String),
    /// Writing an output failed.
    Io(String),
    /// Some runs failed; every output of the others was written to `out`.
    Runs {
        /// One line per failed run, naming it and the failure.
        failed: Vec<String>,
        /// Number of runs attempted.
        total: usize,
        /// Where the outputs went.
        out: PathBuf,
    },
}

/// At most this many failed runs are listed on stderr (the outputs list all).
const MAX_LISTED: usize = 20;

/// Prints `result`'s failure, if any, on stderr; the exit code.
pub fn report(result: Result<(), Failure>) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Usage(e)) => {
            eprintln!("gic: error: {e}");
            ExitCode::from(2)
        }
        Err(Failure::Run(e) | Failure::Io(e)) => {
            eprintln!("gic: error: {e}");
            ExitCode::from(1)
        }
        Err(Failure::Runs { failed, total, out }) => {
            for line in failed.iter().take(MAX_LISTED) {
                eprintln!("gic: error: {line}");
            }
            if failed.len() > MAX_LISTED {
                eprintln!(
                    "gic: error: … and {} more failed runs",
                    failed.len() - MAX_LISTED
                );
            }
            eprintln!(
                "gic: error: {} of {total} runs failed; everything else was written to {}",
                failed.len(),
                out.display()
            );
            ExitCode::from(1)
        }
    }
}

/// `Err(Failure::Runs)` if any run failed, else `Ok(value)`.
pub fn check_runs<T>(
    value: T,
    failed: Vec<String>,
    total: usize,
    out: &std::path::Path,
) -> Result<T, Failure> {
    if failed.is_empty() {
        Ok(value)
    } else {
        Err(Failure::Runs {
            failed,
            total,
            out: out.to_path_buf(),
        })
    }
}
