//! Bounded work on the control path, as a property of the source: every
//! loop in `src/lie`, `src/robot` and `src/control` runs over a fixed-size
//! array or a range bounded by a const generic (`N`), a literal, or the
//! index of an enclosing such loop. The one exception is the reference
//! series `se3::bernoulli_series` (trip count `min(terms, 101)`), which no
//! control step calls. No `loop`, and the one `while` is the fixed-length
//! Horner evaluation of the series coefficients.
//!
//! The matching "no allocation in a control step" check is
//! `tests/control_alloc.rs::control_step_allocates_nothing` (a counting
//! global allocator around `torque`, `step` and `lyapunov` for all three
//! controllers, including error and fallback paths); it is not duplicated
//! here, only required to exist.

use std::path::{Path, PathBuf};

fn sources() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let path = e.unwrap().path();
            if path.is_dir() {
                walk(&path, out);
            } else {
                out.push(path);
            }
        }
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut out = Vec::new();
    for dir in ["lie", "robot", "control"] {
        walk(&root.join(dir), &mut out);
    }
    // The URDF loader (feature `urdf`) runs once, at model construction,
    // not in a control step: it allocates and walks the file's elements.
    out.retain(|p| !p.ends_with("robot/urdf.rs"));
    out.sort();
    out
}

/// Identifiers allowed in a `for` loop's iterator expression: fixed-size
/// containers, const bounds, outer fixed-loop indices and adapters.
const ALLOWED: &[&str] = &[
    "N",
    // The bisection of `safety::change` (a const).
    "SHARE_STEPS",
    // `safety::modal`'s unit test: six sorted rates (fixed arrays).
    "full",
    "after",
    // The column of `Lu6::eliminate::<K>`, a const generic like `N`.
    "K",
    "k",
    "i",
    "j",
    "self",
    "geom",
    "links",
    "arm",
    "a",
    "row",
    "rest",
    "y",
    "iter",
    "iter_mut",
    "enumerate",
    "rev",
    "skip",
    "take",
    "zip",
    "m1",
    "m2",
    "m3",
];

fn identifiers(s: &str) -> Vec<String> {
    s.split(|c: char| !(c.is_alphanumeric() || c == '_'))
        .filter(|w| !w.is_empty() && !w.chars().next().unwrap().is_ascii_digit())
        .map(str::to_owned)
        .collect()
}

#[test]
fn control_path_loops_have_fixed_trip_counts() {
    let mut loops = 0;
    let mut exceptions = Vec::new();
    for path in sources() {
        let text = std::fs::read_to_string(&path).unwrap();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        for (n, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap().trim();
            assert!(!code.contains("loop {"), "{name}:{}: `loop`", n + 1);
            if code.starts_with("while ") || code.contains(" while ") {
                assert!(
                    name == "series.rs" && code == "while j > 0 {",
                    "{name}:{}: unexpected `while`: {code}",
                    n + 1
                );
                exceptions.push(format!("{name}: {code}"));
            }
            if let Some(rest) = code.strip_prefix("for ") {
                loops += 1;
                let iter = rest.split_once(" in ").map(|x| x.1).unwrap_or("");
                let bad: Vec<_> = identifiers(iter)
                    .into_iter()
                    .filter(|w| !ALLOWED.contains(&w.as_str()))
                    .collect();
                if !bad.is_empty() {
                    exceptions.push(format!("{name}: {code}"));
                    assert!(
                        name == "se3.rs" && code == "for n in 0..terms.min(101) {",
                        "{name}:{}: data-dependent loop bound {bad:?}: {code}",
                        n + 1
                    );
                }
            }
        }
    }
    assert!(
        loops >= 20,
        "only {loops} loops found: is the scan reading the sources?"
    );
    assert_eq!(exceptions.len(), 2, "{exceptions:?}");
}

/// The Horner loop's trip count is `(N − 1)/2` for the const coefficient
/// count `N` of each series: `horner<const N: usize>` with `[f64; N]`.
#[test]
fn series_loop_is_const_generic() {
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("src/lie/series.rs"))
            .unwrap();
    assert!(text.contains("fn horner<const N: usize>(c: &[f64; N], t: f64) -> f64"));
    assert!(text.contains("let mut j = (N - 1) / 2;"));
}

/// The allocation test the guarantees rely on exists and exercises the
/// control step under a counting global allocator.
#[test]
fn allocation_test_exists() {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/control_alloc.rs"),
    )
    .unwrap();
    assert!(text.contains("#[global_allocator]"));
    assert!(text.contains("fn control_step_allocates_nothing()"));
    assert!(text.contains(".torque("));
}

/// `unsafe` is forbidden crate-wide, the crate is `no_std` without the
/// `std` feature, and the core's only `std::` items (the `Error` impls) are
/// behind `#[cfg(feature = "std")]`; it names no heap type (`Vec`, `Box`,
/// `String`, `vec!`). The no_std build itself is `.ci/run`'s
/// `cargo build --no-default-features` step.
#[test]
fn unsafe_forbidden_and_core_is_no_std() {
    let lib =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("src/lib.rs")).unwrap();
    assert!(lib.contains("#![forbid(unsafe_code)]"));
    // The binary (package gic-cli in cli/; not part of the published library crate).
    if let Ok(main) =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("cli/src/main.rs"))
    {
        assert!(main.contains("#![forbid(unsafe_code)]"));
    }
    assert!(lib.contains("#![cfg_attr(not(feature = \"std\"), no_std)]"));
    let mut std_items = 0;
    for path in sources() {
        let text = std::fs::read_to_string(&path).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        for (n, line) in lines.iter().enumerate() {
            let code = line.split("//").next().unwrap();
            for heap in ["Vec<", "vec!", "Box<", "String", "alloc::"] {
                assert!(!code.contains(heap), "{}:{}: {heap}", path.display(), n + 1);
            }
            if code.contains("std::") {
                std_items += 1;
                assert!(
                    n > 0 && lines[n - 1].trim() == "#[cfg(feature = \"std\")]",
                    "{}:{}: `std::` not gated by the std feature",
                    path.display(),
                    n + 1
                );
            }
        }
    }
    assert_eq!(std_items, 5, "the five Error impls");
}

/// Every `file::test` that GUARANTEES.md cites exists: `tests/file.rs` (or
/// the command line's `cli/tests/file.rs`) defines `fn test` (a bare
/// `::test` refers to the last file named).
#[test]
fn guarantees_md_cites_existing_tests() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let md = std::fs::read_to_string(root.join("GUARANTEES.md")).unwrap();
    let mut file: Option<(String, std::path::PathBuf)> = None;
    let mut cited = 0;
    for (i, span) in md.split('`').enumerate() {
        if i % 2 == 0 || !span.contains("::") || span.contains(' ') {
            continue;
        }
        let (head, test) = span.split_once("::").unwrap();
        let test = test.trim_end_matches("::*").trim_end_matches('*');
        if !head.is_empty() {
            let Some(path) = ["tests", "cli/tests"]
                .iter()
                .map(|d| root.join(d).join(format!("{head}.rs")))
                .find(|p| p.exists())
            else {
                continue; // a library path such as `so3::log`
            };
            file = Some((head.to_owned(), path));
        }
        let Some((f, path)) = &file else { continue };
        let text = std::fs::read_to_string(path).unwrap();
        if !test.is_empty() {
            assert!(
                text.contains(&format!("fn {test}(")),
                "GUARANTEES.md cites {f}::{test}, which does not exist"
            );
        }
        cited += 1;
    }
    assert!(cited >= 80, "only {cited} citations found");
}
