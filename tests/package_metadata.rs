//! The declared MSRV is honoured: both packages declare `rust-version`
//! 1.89, and every package in the resolved dependency graph (normal, build
//! and dev dependencies, as locked in `Cargo.lock`) declares a
//! `rust-version` of at most 1.89, or none. (1.85 was declared before this
//! check existed; nalgebra 0.35.0 and its `wide`/`safe_arch` need 1.89.) Only one toolchain exists on
//! the machines this project runs on (no `cargo +1.89`), so this checks the
//! declarations through `cargo metadata`, not by building with 1.89; the
//! workspace's resolver 3 keeps new dependencies within the MSRV.

use serde_json::Value;
use std::process::Command;

const MSRV: (u64, u64) = (1, 89);

fn version(v: &str) -> (u64, u64) {
    let mut it = v.split('.').map(|x| x.parse::<u64>().unwrap_or(0));
    (it.next().unwrap_or(0), it.next().unwrap_or(0))
}

#[test]
fn declared_rust_version_is_honoured_by_every_dependency() {
    let out = Command::new(env!("CARGO"))
        .args(["metadata", "--format-version", "1", "--locked"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run cargo metadata");
    assert!(
        out.status.success(),
        "cargo metadata: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let meta: Value = serde_json::from_slice(&out.stdout).unwrap();
    let packages = meta["packages"].as_array().unwrap();
    for name in ["gic", "gic-cli"] {
        let p = packages
            .iter()
            .find(|p| p["name"] == name)
            .unwrap_or_else(|| panic!("no package {name}"));
        assert_eq!(p["rust_version"], "1.89", "{name}");
    }
    let mut checked = 0;
    let mut too_new = Vec::new();
    for p in packages {
        if let Some(rv) = p["rust_version"].as_str() {
            checked += 1;
            if version(rv) > MSRV {
                too_new.push(format!("{} {} needs {rv}", p["name"], p["version"]));
            }
        }
    }
    assert!(
        checked > 20,
        "only {checked} packages declare a rust-version"
    );
    assert!(too_new.is_empty(), "above the MSRV 1.89: {too_new:?}");
}

/// With `autotests = false`, a test file that no target names never runs:
/// every `tests/*.rs` is a module of `tests/all.rs` or a `[[test]]` of its
/// own in `Cargo.toml`.
#[test]
fn every_test_file_is_compiled() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests");
    let all = std::fs::read_to_string(format!("{dir}/all.rs")).unwrap();
    let manifest =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/Cargo.toml")).unwrap();
    let mut files = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let (Some(stem), Some("rs")) = (
            path.file_stem().and_then(|s| s.to_str()),
            path.extension().and_then(|s| s.to_str()),
        ) else {
            continue;
        };
        if stem == "all" {
            continue;
        }
        files += 1;
        let module = format!("#[path = \"{stem}.rs\"]\nmod {stem};");
        let target = format!("path = \"tests/{stem}.rs\"");
        assert!(
            all.contains(&module) || manifest.contains(&target),
            "tests/{stem}.rs is in neither tests/all.rs nor a [[test]] of Cargo.toml"
        );
    }
    assert!(files > 40, "only {files} test files found");
}
