//! `gic sensitivity`: the sampled-loop stability limit predicted from
//! `h* = 2/λ_max(M⁻¹J_bᵀK_dJ_b)` must match the one found by simulation, the
//! official link table without armature must diverge under the paper's 1 ms
//! hold, and the published model must diverge at 2 ms but not at 0.5 ms.

use std::process::Command;

fn cells(line: &str) -> Vec<String> {
    line.trim_matches('|')
        .split('|')
        .map(|c| c.trim().to_string())
        .collect()
}

#[test]
fn stability_limit_and_sensitivity() {
    let dir = std::env::temp_dir().join(format!("gic-cli-sensitivity-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = Command::new(env!("CARGO_BIN_EXE_gic"))
        .args(["sensitivity", "--out", dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let md = std::fs::read_to_string(dir.join("sensitivity.md")).unwrap();
    assert_eq!(
        String::from_utf8(out.stdout)
            .unwrap()
            .matches(md.as_str())
            .count(),
        1
    );

    let row = |first: &str| -> Vec<String> {
        let line = md
            .lines()
            .find(|l| l.starts_with(&format!("| {first} |")))
            .unwrap_or_else(|| panic!("no row {first}\n{md}"));
        cells(line)
    };
    // 1. Without armature the 1 ms loop blows up; with 0.1 kg·m² it does not.
    assert!(
        row("ur5e without armature")[1].starts_with("diverged"),
        "{md}"
    );
    assert!(
        row("ur5e + 0.1 kg·m² armature")[1].starts_with("bounded"),
        "{md}"
    );

    // 2. Predicted and measured limits agree (bisection resolves ~0.1 %), and
    //    the paper's 1 ms is inside the limit only for the two usable models.
    for (model, lo, hi) in [
        ("ur5e-bare", 0.005, 0.02),
        ("ur5e", 1.5, 4.0),
        ("ur5e-seo2024", 1.0, 2.0),
    ] {
        let r = row(model);
        let predicted: f64 = r[2].parse().unwrap();
        let measured: f64 = r[4].parse().unwrap();
        assert!(
            (measured / predicted - 1.0).abs() < 0.02,
            "{model}: {predicted} vs {measured} ms"
        );
        assert!((lo..hi).contains(&predicted), "{model}: {predicted} ms");
        // Wrist-3 scalar bound 2 M₆₆/K_d is an upper bound on the limit.
        let wrist: f64 = r[1].parse().unwrap();
        assert!(predicted <= wrist * 1.0001, "{model}");
    }

    // 3. Hold period: 2 ms is past the published model's 1.35 ms limit.
    let rows3: Vec<Vec<String>> = md
        .lines()
        .filter(|l| l.starts_with("| hold ") || l.starts_with("| continuous"))
        .map(cells)
        .collect();
    assert_eq!(rows3.len(), 21);
    for r in &rows3 {
        let diverged = r[2].starts_with("diverged");
        assert_eq!(diverged, r[0] == "hold 2 ms", "{r:?}");
        if !diverged {
            // Every stable setting keeps GIC-2 far ahead of GIC-1 near π.
            let rms: f64 = r[2].parse().unwrap();
            match r[1].as_str() {
                "GIC-1" => assert!(rms > 2.0, "{r:?}"),
                _ => assert!(rms < 1.0, "{r:?}"),
            }
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
