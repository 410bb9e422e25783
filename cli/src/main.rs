//! `gic`: reproduce the comparison of geometric impedance controllers of
//! Seo et al. (ACC 2024) on two UR5e models, and run scenarios from a file.
//! See `gic --help`.
//!
//! This crate (`gic-cli`) is the binary and its support code. Its layers,
//! each importing only those below it (`tests/package_layers.rs` checks):
//! - this file: parses the command line and dispatches; imported by nothing;
//! - [`commands`]: one module per subcommand;
//! - the plumbing the commands share: [`args`] (the command line),
//!   [`arm_source`] (which arm), [`scenario`] (scenario files), [`runs`] and
//!   [`metrics`] (simulating and measuring), [`comparison`] (a comparison's
//!   outputs), [`variant`] (plain, clip or safe), [`format`] and [`plot`]
//!   (tables, JSON, SVG), [`outdir`] (output folders) and [`failure`] (exit
//!   codes).
//!
//! The library `gic` depends on nothing here.
#![forbid(unsafe_code)]
// Units are written in brackets (`[s]`, `[rad]`, `[m]`) throughout these
// docs, as in the tables; they are not links.
#![allow(rustdoc::broken_intra_doc_links)]

mod args;
mod arm_source;
mod commands;
mod comparison;
mod failure;
mod format;
mod metrics;
mod outdir;
mod plot;
mod runs;
mod scenario;
mod so2;
mod variant;

use std::process::ExitCode;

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
        Command::Reproduce(o) => commands::reproduce::run(&o).map(drop),
        Command::Sweep(o) => commands::sweep::run(&o).map(drop),
        Command::Sensitivity(o) => commands::sensitivity::run(&o).map(drop),
        Command::Safety(o) => commands::safety::run(&o).map(drop),
        Command::Contact(o) => commands::contact::run(&o).map(drop),
        Command::Simulate(o) => commands::simulate::run(&o).map(drop),
    };
    failure::report(result)
}
