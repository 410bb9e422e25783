//! `gic contact`: the UR5e tool pushed into a 1e5 N/m wall, safe at 500 Hz,
//! with a continuous companion run for the port identity. The outputs are
//! complete and sane (peak force positive and finite, the port residual at
//! rounding level for GIC-1 and GIC-2*, every SVG non-empty) and the
//! command-line contract holds (help, exit 2 with one line on a bad flag).

use serde_json::Value;
use std::path::PathBuf;
use std::process::{Command, Output};

fn gic(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gic"))
        .args(args)
        .output()
        .expect("run gic")
}

fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gic-cli-contact-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn contact_writes_sane_outputs() {
    let dir = scratch("run");
    let out = gic(&["contact", "--case", "wall", "--out", dir.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stdout}\n{stderr}");
    assert_eq!(out.status.code(), Some(0));

    let md = std::fs::read_to_string(dir.join("contact.md")).unwrap();
    assert!(md.contains("| controller |"), "{md}");
    for label in ["GIC-1", "GIC-2", "GIC-2*"] {
        assert!(md.contains(&format!("| {label} | completed |")), "{md}");
    }
    assert!(stdout.contains("peak contact force [N]"), "{stdout}");

    let json: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("contact.json")).unwrap()).unwrap();
    let records = json.as_array().expect("an array of records");
    let names: Vec<&str> = records
        .iter()
        .map(|r| r["controller"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["gic1", "gic2", "gic2-exact"]);
    for r in records {
        let name = r["controller"].as_str().unwrap();
        let f = r["peak_contact_force"]
            .as_f64()
            .expect("peak_contact_force");
        assert!(f.is_finite() && f > 0.0, "{name}: {f}");
        // Below the force of the target's whole distance on the wall.
        assert!(f < 1e5 * 0.7, "{name}: {f}");
        let res = r["port_residual"].as_f64().expect("port_residual");
        assert!(res.is_finite() && res >= 0.0, "{name}: {res}");
        if name != "gic2" {
            assert!(res <= 1e-9, "{name}: port residual {res:e}");
        }
        // The tool ends pressed into the wall, and the wall is hit.
        assert!(r["first_contact_time"].as_f64().is_some(), "{name}");
        let pen = r["final_penetration"].as_f64().unwrap();
        assert!(pen > 0.0 && pen < 0.01, "{name}: {pen}");
        assert!(r["passivity_margin"].as_f64().unwrap() >= 0.0, "{name}");
    }
    // The published GIC-2 misses the identity by its extra term.
    assert!(records[1]["port_residual"].as_f64().unwrap() > 1e-6);

    for svg in [
        "contact_force.svg",
        "contact_penetration.svg",
        "contact_lyapunov.svg",
    ] {
        let text = std::fs::read_to_string(dir.join(svg)).unwrap();
        assert!(text.len() > 1000 && text.contains("<svg"), "{svg}");
        assert!(text.contains("polyline") || text.contains("path"), "{svg}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn contact_help_and_usage_errors() {
    let out = gic(&["contact", "--help"]);
    assert_eq!(out.status.code(), Some(0));
    let help = String::from_utf8_lossy(&out.stdout);
    assert!(help.contains("Usage: gic contact"), "{help}");
    assert!(help.contains("--out"), "{help}");
    assert!(help.contains("contact.json"), "{help}");

    for bad in [
        &["contact", "--period", "0.001"][..],
        &["contact", "--out"][..],
        &["contact", "now"][..],
    ] {
        let out = gic(bad);
        assert_eq!(out.status.code(), Some(2), "{bad:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.lines().count(), 1, "{bad:?}: {err}");
        assert!(err.starts_with("gic: error: "), "{err}");
        assert!(out.stdout.is_empty());
    }
}

/// `gic contact --robot panda` and `--urdf`: the same wall on a 7-joint
/// and on a URDF 6-joint arm, safe at 1 kHz with the URDF's limits; every
/// safe run completes, presses into the wall, and stays passive at the
/// port; the port identity closes to rounding for GIC-1 and GIC-2*.
#[test]
fn contact_runs_on_the_panda_and_a_urdf_arm() {
    let d = scratch("any-arm");
    let urdf = format!("{}/../tests/data/ur5e_dh.urdf", env!("CARGO_MANIFEST_DIR"));
    let runs: [(&[&str], &str); 2] = [
        (&["--robot", "panda"], "panda"),
        (
            &[
                "--urdf",
                &urdf,
                "--base",
                "base",
                "--tip",
                "flange",
                "--q0",
                "0.2,-0.5,0.4,0.6,-0.5,0.2",
                "--target-position=-0.5,0.3,0.5",
            ],
            "ur5e_dh",
        ),
    ];
    for (args, name) in runs {
        let mut all = vec!["contact", "--case", "wall", "--out", d.to_str().unwrap()];
        all.extend_from_slice(args);
        let out = gic(&all);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let json = std::fs::read_to_string(d.join(name).join("contact.json")).unwrap();
        let records: Vec<serde_json::Value> = serde_json::from_str(&json).unwrap();
        assert_eq!(records.len(), 3);
        for r in &records {
            assert_eq!(r["safe_run"], "completed", "{name}: {r}");
            assert!(
                r["peak_contact_force"].as_f64().unwrap() > 0.0,
                "{name}: {r}"
            );
            assert!(
                r["passivity_margin"].as_f64().unwrap() >= 0.0,
                "{name}: {r}"
            );
            let residual = r["port_residual"].as_f64().unwrap();
            if r["controller"] != "gic2" {
                assert!(residual < 1e-10, "{name}: {r}");
            }
        }
        for f in [
            "contact_force.svg",
            "contact_penetration.svg",
            "contact_lyapunov.svg",
        ] {
            assert!(d.join(name).join(f).exists(), "{name}: {f}");
        }
    }
    // A UR5e with --q0 is refused (it runs REFERENCE §5's start).
    let out = gic(&[
        "contact",
        "--q0",
        "0,0,0,0,0,0",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&d);
}

/// `gic sweep --matched`: the extra study writes `sweep_matched.md` with
/// GIC-1 at GIC-2's static stiffness, and leaves the sweep's own outputs
/// unchanged.
#[test]
fn sweep_matched_adds_a_study_and_keeps_the_sweep() {
    let plain = scratch("sweep-plain");
    let matched = scratch("sweep-matched");
    let common = ["--n", "4", "--duration", "2"];
    let run = |dir: &PathBuf, extra: &[&str]| {
        let mut args = vec!["sweep", "--out", dir.to_str().unwrap()];
        args.extend_from_slice(&common);
        args.extend_from_slice(extra);
        let out = gic(&args);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        out
    };
    run(&plain, &[]);
    let out = run(&matched, &["--matched"]);
    assert!(!plain.join("sweep_matched.md").exists());
    for f in ["sweep_summary.md", "sweep.csv"] {
        assert_eq!(
            std::fs::read(plain.join(f)).unwrap(),
            std::fs::read(matched.join(f)).unwrap(),
            "{f}"
        );
    }
    let md = std::fs::read_to_string(matched.join("sweep_matched.md")).unwrap();
    assert!(
        md.contains("GIC-2's K_static at the goal is diag(100, 100, 100, 100, 100, 100)"),
        "{md}"
    );
    assert!(
        md.contains("K_p = diag(100, 100, 100), K_R = diag(50, 50, 50)"),
        "{md}"
    );
    assert!(
        md.contains("realizing diag(100, 100, 100, 100, 100, 100)"),
        "{md}"
    );
    assert!(md.contains("| GIC-1 (matched to GIC-2) |"), "{md}");
    assert!(String::from_utf8_lossy(&out.stdout).contains("GIC-1 (matched to GIC-2)"));
    let _ = std::fs::remove_dir_all(&plain);
    let _ = std::fs::remove_dir_all(&matched);
}
