//! Every integration test of the `gic` binary, as modules of one test
//! binary: one link instead of one per file. Each file keeps its own path
//! and its own scratch-folder prefix; run one file's tests with
//! `cargo test --release -p gic-cli --test all <file stem>::`.

#[path = "cli_args.rs"]
mod cli_args;
#[path = "cli_contact.rs"]
mod cli_contact;
#[path = "cli_contact_cases.rs"]
mod cli_contact_cases;
#[path = "cli_reproduce.rs"]
mod cli_reproduce;
#[path = "cli_robot.rs"]
mod cli_robot;
#[path = "cli_safety.rs"]
mod cli_safety;
#[path = "cli_sensitivity.rs"]
mod cli_sensitivity;
#[path = "cli_simulate.rs"]
mod cli_simulate;
#[path = "cli_svg.rs"]
mod cli_svg;
