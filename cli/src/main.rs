//! `gic`: reproduce the comparison of geometric impedance controllers of
//! Seo et al. (ACC 2024) on two UR5e models, and run scenarios from a file.
//! See `gic --help`.
//!
//! This crate (`gic-cli`) is the binary and its support code: argument
//! parsing, metrics, text, JSON and SVG outputs, and the runs behind each
//! subcommand. The library `gic` depends on nothing here.
#![forbid(unsafe_code)]
// Units are written in brackets (`[s]`, `[rad]`, `[m]`) throughout these
// docs, as in the tables; they are not links.
#![allow(rustdoc::broken_intra_doc_links)]

mod args;
mod arm_source;
mod contact;
mod format;
mod metrics;
mod outdir;
mod plot;
mod reproduce;
mod runs;
mod safety;
mod scenario;
mod sensitivity;
mod simulate;
mod so2;
mod sweep;
mod sweep_stats;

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

fn main() -> ExitCode {
    use args::{Command, Parsed};
    let cmd = match args::parse(std::env::args().skip(1)) {
        Ok(Parsed::Run(c)) => c,
        Ok(Parsed::Print(text)) => {
            print!("{text}");
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            eprintln!("gic: error: {e}");
            return ExitCode::from(2);
        }
    };
    let result = match cmd {
        Command::Reproduce(o) => reproduce::run(&o).map(drop),
        Command::Sweep(o) => sweep::run(&o).map(drop),
        Command::Sensitivity(o) => sensitivity::run(&o).map(drop),
        Command::Safety(o) => safety::run(&o).map(drop),
        Command::Contact(o) => contact::run(&o).map(drop),
        Command::Simulate(o) => simulate::run(&o).map(drop),
    };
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
fn check_runs<T>(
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

/// Writes a staged file; on failure nothing under the final names changes.
fn write(out: &mut outdir::Staging, name: &str, contents: &[u8]) -> Result<(), Failure> {
    out.write(name, contents).map_err(|e| {
        Failure::Io(format!(
            "cannot write {}: {e}; no output files were replaced",
            out.final_path(name).display()
        ))
    })
}
