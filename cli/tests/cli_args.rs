//! The `gic` binary's command-line contract: help per subcommand and
//! `--version`, and one line on stderr with exit code 2 for every usage
//! mistake, naming the bad argument.

use std::path::PathBuf;
use std::process::{Command, Output};

fn gic(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gic"))
        .args(args)
        .output()
        .expect("run gic")
}

fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gic-cli-args-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Exit code 2, nothing on stdout, exactly one stderr line containing `needle`.
fn assert_usage_error(args: &[&str], needle: &str) {
    let out = gic(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: stderr {err}");
    assert!(out.stdout.is_empty(), "{args:?} printed to stdout");
    assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
    assert!(err.starts_with("gic: error: "), "{err}");
    assert!(err.contains(needle), "{args:?}: {err} lacks {needle}");
}

#[test]
fn bad_arguments_exit_2_with_one_line() {
    assert_usage_error(&["reproduce", "--bogus"], "unknown option '--bogus'");
    assert_usage_error(
        &["reproduce", "--period", "fast"],
        "invalid value 'fast' for '--period'",
    );
    assert_usage_error(&["reproduce", "--period", "0.003"], "must divide 0.01");
    assert_usage_error(
        &["reproduce", "--rtol", "0"],
        "invalid value '0' for '--rtol'",
    );
    assert_usage_error(&["reproduce", "--out"], "'--out' needs a value");
    assert_usage_error(&["sweep", "--n", "many"], "invalid value 'many' for '--n'");
    assert_usage_error(&["sweep", "--seed", "-1"], "'--seed'");
    assert_usage_error(&["sweep", "--model", "kuka"], "'--model'");
    assert_usage_error(&["sweep", "stray"], "unexpected argument 'stray'");
    assert_usage_error(&["sensitivity", "--n", "3"], "unknown option '--n'");
    assert_usage_error(&["frobnicate"], "unknown command 'frobnicate'");
    assert_usage_error(&["sweep", "--duration", "0.015"], "multiple of 0.01 s");
    assert_usage_error(
        &["help", "sweep", "--bogus"],
        "unexpected argument '--bogus'",
    );
    assert_usage_error(&["--verbose"], "unexpected option '--verbose'");
    assert_usage_error(
        &["sweep", "--seed", "-1"],
        "invalid value '-1' for '--seed'",
    );
    assert_usage_error(
        &["sweep", "--model", "kuka"],
        "expected one of ur5e-seo2024, ur5e, ur5e-bare",
    );
    assert_usage_error(&["simulate"], "missing argument <SCENARIO.toml>");
    assert_usage_error(
        &["simulate", "/nonexistent/scenario.toml"],
        "cannot read scenario /nonexistent/scenario.toml",
    );
}

#[test]
fn unwritable_output_folder_exits_2_and_writes_nothing() {
    let d = scratch("unwritable");
    let file = d.join("a-file");
    std::fs::write(&file, b"x").unwrap();
    // A folder cannot be created under a regular file, not even by root.
    let under = file.join("results");
    for cmd in ["reproduce", "sweep", "sensitivity"] {
        assert_usage_error(
            &[cmd, "--out", under.to_str().unwrap()],
            "cannot create output folder",
        );
    }
    assert_usage_error(
        &["reproduce", "--out", file.to_str().unwrap()],
        "is not a folder",
    );
    assert_eq!(std::fs::read(&file).unwrap(), b"x");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn help_for_each_subcommand() {
    for (args, needle) in [
        (&["--help"][..], "Commands:"),
        (&[][..], "Commands:"),
        (&["help", "sweep"][..], "--seed <SEED>"),
        (&["reproduce", "--help"][..], "--period <SEC>"),
        (&["sweep", "-h"][..], "--n <N>"),
        (&["sensitivity", "--help"][..], "stability limit"),
        (&["simulate", "--help"][..], "SCENARIO.toml"),
        (&["--version"][..], "gic 0.1.0"),
    ] {
        let out = gic(args);
        assert_eq!(out.status.code(), Some(0), "{args:?}");
        assert!(out.stderr.is_empty());
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(text.contains(needle), "{args:?}: {text}");
    }
    // --help wins even after other flags, and runs nothing.
    let d = scratch("help");
    let out = gic(&[
        "reproduce",
        "--out",
        d.join("r").to_str().unwrap(),
        "--help",
    ]);
    assert_eq!(out.status.code(), Some(0));
    assert!(!d.join("r").exists());
    std::fs::remove_dir_all(&d).unwrap();
}
