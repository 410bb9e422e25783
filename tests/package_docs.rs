//! Claim: every example a user may paste compiles in a crate that depends
//! on `gic` alone. Doctests compile against `gic` (and so would pass with a
//! `use nalgebra::…` line, since the library itself depends on nalgebra);
//! in a dependent crate that line fails with E0432. So every rustdoc
//! example (`///`, `//!` lines in `src/`), every Rust block of the README
//! and every example program names nalgebra as `gic::nalgebra`.

use std::path::{Path, PathBuf};

/// `(line number, line)` of each line of `text` that names `nalgebra::`
/// other than as `gic::nalgebra::`; with `docs_only`, only doc-comment lines.
fn bare_nalgebra(text: &str, docs_only: bool) -> Vec<(usize, String)> {
    text.lines()
        .enumerate()
        .filter(|(_, l)| {
            let t = l.trim_start();
            !docs_only || t.starts_with("///") || t.starts_with("//!")
        })
        .filter(|(_, l)| {
            l.match_indices("nalgebra::")
                .any(|(i, _)| !l[..i].ends_with("gic::"))
        })
        .map(|(i, l)| (i + 1, l.to_string()))
        .collect()
}

/// The lines inside the README's ```rust blocks (other lines blanked, so
/// line numbers stay the file's).
fn rust_blocks(md: &str) -> String {
    let mut inside = false;
    let mut out = String::new();
    for l in md.lines() {
        let fence = l.trim_start().starts_with("```");
        if fence {
            inside = !inside && l.trim_start().trim_start_matches('`').starts_with("rust");
        }
        out.push_str(if inside && !fence { l } else { "" });
        out.push('\n');
    }
    out
}

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

#[test]
fn the_checker_finds_a_bare_nalgebra_line() {
    let text = "/// ```\n/// use nalgebra::Vector6;\n/// use gic::nalgebra::Matrix6;\n/// ```\nuse nalgebra::Vector3;\n";
    assert_eq!(
        bare_nalgebra(text, true),
        vec![(2, "/// use nalgebra::Vector6;".to_string())]
    );
    assert_eq!(bare_nalgebra(text, false).len(), 2);
    let md = "text use nalgebra::X\n```rust\nuse nalgebra::Y;\n```\n```sh\nnalgebra::Z\n```\n";
    assert_eq!(bare_nalgebra(&rust_blocks(md), false).len(), 1);
}

#[test]
fn every_user_facing_example_uses_gic_nalgebra() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut bad = Vec::new();
    let mut sources = Vec::new();
    files(&root.join("src"), &mut sources);
    assert!(sources.len() > 20, "found {} sources", sources.len());
    let mut examples = Vec::new();
    files(&root.join("examples"), &mut examples);
    assert!(examples.len() >= 4);
    for (paths, docs_only) in [(sources, true), (examples, false)] {
        for p in paths {
            let text = std::fs::read_to_string(&p).unwrap();
            for (n, l) in bare_nalgebra(&text, docs_only) {
                bad.push(format!("{}:{n}: {}", p.display(), l.trim()));
            }
        }
    }
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    for (n, l) in bare_nalgebra(&rust_blocks(&readme), false) {
        bad.push(format!("README.md:{n}: {}", l.trim()));
    }
    assert!(
        bad.is_empty(),
        "use gic::nalgebra in examples a user copies:\n{}",
        bad.join("\n")
    );
}
