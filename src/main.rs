//! `gic`: reproduce the comparison of geometric impedance controllers of
//! Seo et al. (ACC 2024) on two UR5e models. See `gic --help`.
#![forbid(unsafe_code)]

mod report;

use std::process::ExitCode;

fn main() -> ExitCode {
    match report::args::parse(std::env::args().skip(1)) {
        Ok(report::args::Command::Help(text)) => {
            print!("{text}");
            ExitCode::SUCCESS
        }
        Ok(_) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("gic: error: {e}");
            ExitCode::from(2)
        }
    }
}
