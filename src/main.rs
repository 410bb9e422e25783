//! `gic`: reproduce the comparison of geometric impedance controllers of
//! Seo et al. (ACC 2024) on two UR5e models. See `gic --help`.
//!
//! Binary only (feature `cli`); the library and its `no_std` core do not
//! depend on anything here.
#![forbid(unsafe_code)]

mod report;

fn main() -> std::process::ExitCode {
    report::main_with(std::env::args().skip(1))
}
