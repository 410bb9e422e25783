//! `gic reproduce` at the paper's settings (5 s, 1 ms hold, Dormand–Prince
//! at rtol 1e-10): the qualitative results of the comparison, the shape of
//! every output, and the Lyapunov claims that motivate GIC-2*.

use serde_json::Value;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

const KEYS: [&str; 12] = [
    "scenario",
    "model",
    "controller",
    "rms_x",
    "rms_y",
    "rms_z",
    "rms_psi_so3",
    "rms_psi_se3",
    "final_position_error",
    "final_rotation_error",
    "convergence_time",
    "lyapunov_residual",
];

fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gic-cli-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn record<'a>(all: &'a [Value], scenario: &str, model: &str, controller: &str) -> &'a Value {
    all.iter()
        .find(|r| r["scenario"] == scenario && r["model"] == model && r["controller"] == controller)
        .unwrap_or_else(|| panic!("no record {scenario}/{model}/{controller}"))
}

fn num(r: &Value, key: &str) -> f64 {
    r[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} is not a number in {r}"))
}

fn assert_no_staging_left(dir: &Path) {
    for e in std::fs::read_dir(dir).unwrap() {
        let name = e.unwrap().file_name().into_string().unwrap();
        assert!(
            !name.starts_with(".gic-partial"),
            "staging folder {name} left behind"
        );
    }
}

#[test]
fn reproduce_at_paper_settings() {
    let dir = scratch("reproduce");
    let start = Instant::now();
    let out = Command::new(env!("CARGO_BIN_EXE_gic"))
        .args(["reproduce", "--out", dir.to_str().unwrap()])
        .output()
        .unwrap();
    let elapsed = start.elapsed().as_secs_f64();
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    // Issue 5: the whole command in under 30 s (typically ~3 s on 2 cores).
    assert!(elapsed < 30.0, "took {elapsed} s");
    assert!(
        stdout.contains("Dormand–Prince 5(4), rtol 1e-10, atol 1e-12"),
        "{stdout}"
    );
    assert!(stdout.contains("zero-order hold, period 1 ms"));

    // summary.json: 12 records with exactly the keys, byte for byte
    // the committed snapshot (existing consumers parse it).
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let snapshot = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/results/summary.json"),
    )
    .unwrap();
    assert_eq!(
        text, snapshot,
        "summary.json differs from docs/results/summary.json"
    );
    let json: Value = serde_json::from_str(&text).expect("summary.json is valid JSON");
    let all = json.as_array().expect("an array");
    assert_eq!(all.len(), 12);
    let want: BTreeSet<&str> = KEYS.into_iter().collect();
    let mut combos = BTreeSet::new();
    for r in all {
        let keys: BTreeSet<&str> = r.as_object().unwrap().keys().map(String::as_str).collect();
        assert_eq!(keys, want, "{r}");
        combos.insert((
            r["scenario"].as_str().unwrap().to_string(),
            r["model"].as_str().unwrap().to_string(),
            r["controller"].as_str().unwrap().to_string(),
        ));
        for k in &KEYS[3..10] {
            assert!(num(r, k) >= 0.0, "{k} in {r}");
        }
        let ct = &r["convergence_time"];
        assert!(ct.is_null() || ct.as_f64().is_some_and(|t| (0.0..=5.0).contains(&t)));
    }
    assert_eq!(combos.len(), 12, "every scenario × model × controller once");

    for model in ["ur5e-seo2024", "ur5e"] {
        // Regulation from π − 0.01: the Lie-algebra potential keeps the rotation
        // error function far lower than the Lie-group one (the paper's claim).
        let g1 = record(all, "regulation", model, "gic1");
        let g2 = record(all, "regulation", model, "gic2");
        let g2x = record(all, "regulation", model, "gic2-exact");
        assert!(num(g2, "rms_psi_so3") < num(g1, "rms_psi_so3"), "{model}");
        assert!(num(g2x, "rms_psi_so3") < num(g1, "rms_psi_so3"), "{model}");
        assert!(
            num(g2, "convergence_time") < num(g1, "convergence_time"),
            "{model}"
        );
        // Continuous control: V̇ = −e_VᵀK_d e_V holds to integrator accuracy for
        // GIC-1 and GIC-2*, and visibly fails for the published GIC-2
        // (REFERENCE §2: its f_G2 is not the gradient of P₂).
        assert!(num(g1, "lyapunov_residual") < 1e-12, "{model}: {g1}");
        assert!(num(g2x, "lyapunov_residual") < 1e-12, "{model}: {g2x}");
        assert!(num(g2, "lyapunov_residual") > 1e-3, "{model}: {g2}");

        // Tracking the smooth cubic: every controller ends within 1 mm and 1e-3 rad.
        for c in ["gic1", "gic2", "gic2-exact"] {
            let r = record(all, "tracking", model, c);
            assert!(num(r, "final_position_error") < 1e-3, "{r}");
            assert!(num(r, "final_rotation_error") < 1e-3, "{r}");
            // Starts on the trajectory: V(0) = 0, no relative residual.
            assert!(r["lyapunov_residual"].is_null(), "{r}");
        }
    }

    // The table: printed and saved, in the shape of the paper's Table I.
    let table = std::fs::read_to_string(dir.join("table.md")).unwrap();
    for t in [&table, &stdout] {
        for s in ["regulation", "tracking"] {
            for m in ["ur5e-seo2024", "ur5e"] {
                assert!(t.contains(&format!("### {s}, model {m}\n")), "{s} {m}");
            }
        }
        assert_eq!(
            t.matches("| RMS values | GIC-1 | GIC-2 | GIC-2* |").count(),
            4
        );
        for row in [
            "RMS(x − x_d)",
            "RMS(y − y_d)",
            "RMS(z − z_d)",
            "RMS(Ψ_SO(3))",
            "RMS(Ψ_SE(3))",
            "convergence time",
            "Lyapunov residual",
        ] {
            assert_eq!(t.matches(&format!("| {row}")).count(), 4, "{row}");
        }
    }

    // CSV: one per run, samples every 10 ms from 0 to 5 s.
    for s in ["regulation", "tracking"] {
        for m in ["ur5e-seo2024", "ur5e"] {
            for c in ["gic1", "gic2", "gic2-exact"] {
                let csv = std::fs::read_to_string(dir.join(format!("{s}_{m}_{c}.csv"))).unwrap();
                let mut lines = csv.lines();
                let header: Vec<&str> = lines.next().unwrap().split(',').collect();
                assert_eq!(header[0], "t");
                for col in [
                    "q1",
                    "x",
                    "x_d",
                    "rotation_error",
                    "psi_se3",
                    "V",
                    "tau6",
                    "qd6",
                ] {
                    assert!(header.contains(&col), "{col}");
                }
                let rows: Vec<Vec<f64>> = lines
                    .map(|l| l.split(',').map(|x| x.parse::<f64>().unwrap()).collect())
                    .collect();
                assert_eq!(rows.len(), 501);
                assert!(rows.iter().all(|r| r.len() == header.len()));
                assert!((rows[500][0] - 5.0).abs() < 1e-9 && rows[1][0] > 0.0099);
            }
        }
    }

    // Plots: every SVG written (3 per scenario × model, and so2), each
    // non-empty, SVG, with the controllers' legend and labelled axes.
    let svgs: BTreeSet<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.ends_with(".svg"))
        .collect();
    let mut want: BTreeSet<String> = ["so2.svg".to_string()].into_iter().collect();
    for s in ["regulation", "tracking"] {
        for m in ["ur5e-seo2024", "ur5e"] {
            for kind in ["xyz", "psi_se3", "rotation_error"] {
                want.insert(format!("{s}_{m}_{kind}.svg"));
            }
        }
    }
    assert_eq!(svgs, want);
    for name in &svgs {
        let svg = std::fs::read_to_string(dir.join(name)).unwrap();
        assert!(!svg.is_empty(), "{name}");
        assert!(
            svg.starts_with("<svg") || svg.starts_with("<?xml"),
            "{name}"
        );
        assert!(svg.trim_end().ends_with("</svg>"), "{name}");
        assert!(svg.contains("GIC-1") && svg.contains("GIC-2"), "{name}");
        assert!(svg.contains("[s]") || svg.contains("[rad]"), "{name}");
    }
    assert_no_staging_left(&dir);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn sweep_is_deterministic_and_complete() {
    let run = |tag: &str| {
        let dir = scratch(tag);
        let out = Command::new(env!("CARGO_BIN_EXE_gic"))
            .args([
                "sweep",
                "--n",
                "4",
                "--duration",
                "5",
                "--seed",
                "7",
                "--out",
                dir.to_str().unwrap(),
            ])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let stdout = String::from_utf8(out.stdout).unwrap();
        let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
        let svg = std::fs::read_to_string(dir.join("sweep.svg")).unwrap();
        assert!(svg.contains("initial rotation error θ₀ [rad]"));
        // Each run a point (4 runs × 2 criteria × 3 controllers), with the
        // median and interquartile band per θ₀ bin, one panel per controller.
        assert!(svg.matches("<circle").count() >= 24, "{svg}");
        assert_eq!(svg.matches(">\ninterquartile range per bin\n<").count(), 6);
        assert_eq!(svg.matches(">\nmedian per bin (10 bins)\n<").count(), 6);
        for c in ["GIC-1", "GIC-2", "GIC-2*"] {
            assert_eq!(
                svg.matches(&format!(">\n{c}, ur5e-seo2024: rotation"))
                    .count(),
                2,
                "{c}"
            );
        }
        assert!(dir.join("sweep_summary.md").exists());
        assert_no_staging_left(&dir);
        std::fs::remove_dir_all(&dir).unwrap();
        (stdout, csv)
    };
    let (stdout, csv) = run("sweep-a");
    let (_, again) = run("sweep-b");
    assert_eq!(csv, again, "same seed, same sweep");
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 12, "4 errors × 3 controllers");
    // θ₀ at the midpoints π(i + ½)/4, each controller once per θ₀.
    for (i, r) in rows.iter().enumerate() {
        let f: Vec<&str> = r.split(',').collect();
        let theta: f64 = f[1].parse().unwrap();
        let want = std::f64::consts::PI * ((i / 3) as f64 + 0.5) / 4.0;
        assert!((theta - want).abs() < 1e-15);
        let axis: Vec<f64> = f[2..5].iter().map(|x| x.parse().unwrap()).collect();
        assert!(((axis[0].powi(2) + axis[1].powi(2) + axis[2].powi(2)).sqrt() - 1.0).abs() < 1e-12);
        assert_eq!(f[5], ["gic1", "gic2", "gic2-exact"][i % 3]);
    }
    for band in ["0–π/4", "3π/4–π"] {
        for c in ["GIC-1", "GIC-2", "GIC-2*"] {
            // Two tables (full criterion, rotation alone), each with every controller × band.
            assert_eq!(
                stdout.matches(&format!("| {c} | {band} | 1 |")).count(),
                2,
                "{c} {band}\n{stdout}"
            );
        }
    }
}

/// Loose tolerances must still integrate: the starting-step heuristic once
/// fell below `h_min` from rest, and every run failed at t = 0 with rtol ≥ 1e-2.
#[test]
fn reproduce_with_loose_tolerance_runs_every_case() {
    let dir = scratch("loose");
    let out = Command::new(env!("CARGO_BIN_EXE_gic"))
        .args([
            "reproduce",
            "--rtol",
            "1e-1",
            "--out",
            dir.to_str().unwrap(),
        ])
        .output()
        .expect("run gic");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let all: Vec<Value> = serde_json::from_str::<Value>(&text)
        .unwrap()
        .as_array()
        .unwrap()
        .clone();
    assert_eq!(all.len(), 12);
    for r in &all {
        for key in ["rms_x", "rms_psi_so3", "final_position_error"] {
            assert!(num(r, key).is_finite(), "{key} in {r}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A failed run makes `reproduce` exit 1 after writing everything else,
/// naming each failure on stderr: at a 2 ms hold the published model is past
/// its 1.35 ms stability limit and its six runs diverge; the UR5e with
/// armature (limit 2.07 ms) completes.
#[test]
fn reproduce_exits_1_naming_each_failed_run() {
    let dir = scratch("diverging");
    let out = Command::new(env!("CARGO_BIN_EXE_gic"))
        .args([
            "reproduce",
            "--period",
            "0.002",
            "--out",
            dir.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 7, "{err}");
    for s in ["regulation", "tracking"] {
        for c in ["gic1", "gic2", "gic2-exact"] {
            let name =
                format!("gic: error: {s}_ur5e-seo2024_{c}: the held-torque run failed: diverged");
            assert_eq!(
                lines.iter().filter(|l| l.starts_with(&name)).count(),
                1,
                "{name}\n{err}"
            );
        }
    }
    assert!(lines[6].contains("6 of 24 runs failed"), "{err}");
    // Everything that succeeded was written.
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let all: Vec<Value> = serde_json::from_str::<Value>(&text)
        .unwrap()
        .as_array()
        .unwrap()
        .clone();
    assert_eq!(all.len(), 12);
    for r in &all {
        let failed = r["model"] == "ur5e-seo2024";
        assert_eq!(r["rms_x"].is_null(), failed, "{r}");
        let csv = dir.join(format!(
            "{}_{}_{}.csv",
            r["scenario"].as_str().unwrap(),
            r["model"].as_str().unwrap(),
            r["controller"].as_str().unwrap()
        ));
        assert_eq!(csv.exists(), !failed, "{}", csv.display());
    }
    let table = std::fs::read_to_string(dir.join("table.md")).unwrap();
    assert!(table.contains("Failed runs"), "{table}");
    assert!(dir.join("so2.svg").exists());
    assert_no_staging_left(&dir);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A sweep whose simulations fail exits 1 after writing its outputs.
#[test]
fn sweep_exits_1_when_a_simulation_fails() {
    let dir = scratch("sweep-bare");
    let out = Command::new(env!("CARGO_BIN_EXE_gic"))
        .args([
            "sweep",
            "--n",
            "2",
            "--duration",
            "0.1",
            "--model",
            "ur5e-bare",
            "--out",
            dir.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert_eq!(err.matches("gic: error: sweep run ").count(), 6, "{err}");
    assert!(err.contains("6 of 6 runs failed"), "{err}");
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    assert_eq!(csv.matches(",failed: diverged").count(), 6, "{csv}");
    assert!(dir.join("sweep.svg").exists() && dir.join("sweep_summary.md").exists());
    assert_no_staging_left(&dir);
    std::fs::remove_dir_all(&dir).unwrap();
}
