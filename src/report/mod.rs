//! Binary-only support for `gic` (std): argument parsing, metrics, text and
//! SVG outputs, and the runs behind `reproduce`, `sweep`, `sensitivity` and
//! `safety`.
//! Nothing here is part of the library or its `no_std` core.

pub mod args;
pub mod format;
pub mod metrics;
pub mod outdir;
pub mod plot;
pub mod prng;
pub mod reproduce;
pub mod runs;
pub mod safety;
pub mod sensitivity;
pub mod so2;
pub mod sweep;
pub mod sweep_stats;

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
}

/// Parses `args` (without the program name), runs the command, and maps
/// every failure to one line on stderr and an exit code.
pub fn main_with(args: impl IntoIterator<Item = String>) -> ExitCode {
    let cmd = match args::parse(args) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("gic: error: {e}");
            return ExitCode::from(2);
        }
    };
    let result = match cmd {
        args::Command::Help(text) => {
            print!("{text}");
            return ExitCode::SUCCESS;
        }
        args::Command::Reproduce(o) => reproduce::run(&o).map(drop),
        args::Command::Sweep(o) => sweep::run(&o).map(drop),
        args::Command::Sensitivity(o) => sensitivity::run(&o).map(drop),
        args::Command::Safety(o) => safety::run(&o).map(drop),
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
