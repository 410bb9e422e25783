//! `gic reproduce --robot panda` and `--urdf`: the paper's cases on another
//! arm, in their own folder, and one-line usage errors.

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
    let d = std::env::temp_dir().join(format!("gic-cli-robot-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn panda_urdf() -> String {
    format!("{}/../tests/data/panda.urdf", env!("CARGO_MANIFEST_DIR"))
}

/// The Panda's default start (`arm_source::PANDA_START`).
const START: &str =
    "0,-0.7853981633974483,0,-2.356194490192345,-0.5,1.5707963267948966,0.7853981633974483";

/// Exit code 2, nothing on stdout, one stderr line containing `needle`.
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
fn robot_option_usage_errors_are_one_line() {
    assert_usage_error(
        &["reproduce", "--robot", "kuka"],
        "invalid value 'kuka' for '--robot': expected one of ur5e, panda",
    );
    assert_usage_error(
        &["reproduce", "--q0", "1,2,3,4,5,6"],
        "--q0 and --target-position apply to --robot panda and --urdf",
    );
    assert_usage_error(
        &["reproduce", "--robot", "ur5e", "--target-position", "0,0,1"],
        "--q0 and --target-position apply to",
    );
    assert_usage_error(
        &["reproduce", "--urdf", "arm.urdf", "--base", "b"],
        "missing argument",
    );
    assert_usage_error(
        &["reproduce", "--robot", "panda", "--q0", "0,x"],
        "invalid value '0,x' for '--q0'",
    );
    assert_usage_error(
        &[
            "reproduce",
            "--robot",
            "panda",
            "--target-position",
            "1,2,3,4",
        ],
        "expected x,y,z (3 numbers) [m], got 4",
    );
    let dir = scratch("missing");
    let missing = dir.join("no.urdf");
    let missing = missing.to_str().unwrap();
    assert_usage_error(
        &[
            "reproduce",
            "--urdf",
            missing,
            "--base",
            "a",
            "--tip",
            "b",
            "--q0",
            "0",
        ],
        "cannot read URDF",
    );
}

fn summary(dir: &std::path::Path) -> Vec<Value> {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    serde_json::from_str::<Value>(&text)
        .unwrap()
        .as_array()
        .unwrap()
        .clone()
}

#[test]
fn panda_runs_both_cases_into_its_own_folder() {
    let dir = scratch("panda");
    let out = gic(&[
        "reproduce",
        "--robot",
        "panda",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    // Nothing of the UR5e's in DIR itself.
    assert!(!dir.join("summary.json").exists());
    let panda = dir.join("panda");
    let records = summary(&panda);
    assert_eq!(records.len(), 6);
    for r in &records {
        assert_eq!(r["model"], "panda", "{r}");
        assert!(
            r["convergence_time"].as_f64().is_some(),
            "did not converge: {r}"
        );
        assert!(r["final_position_error"].as_f64().unwrap() < 1e-3, "{r}");
        assert!(r["final_rotation_error"].as_f64().unwrap() < 1e-2, "{r}");
        // Regulation: V(0) > 0, so the relative residual is defined; at
        // rounding for GIC-1 and GIC-2*, visibly not for the published GIC-2.
        if r["scenario"] == "regulation" {
            let res = r["lyapunov_residual"].as_f64().unwrap();
            if r["controller"] == "gic2" {
                assert!(res > 1e-4, "Lyapunov residual {res:e}: {r}");
            } else {
                assert!(res < 1e-8, "Lyapunov residual {res:e}: {r}");
            }
        }
    }
    let csv = std::fs::read_to_string(panda.join("regulation_panda_gic1.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(
        header.contains(",q7,") && header.contains(",tau7,qd1,") && header.ends_with(",qd7"),
        "{header}"
    );
    for f in [
        "table.md",
        "regulation_panda_xyz.svg",
        "tracking_panda_psi_se3.svg",
    ] {
        assert!(panda.join(f).exists(), "{f}");
    }
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("robot panda (7 joints"), "{stdout}");
}

#[test]
fn the_panda_urdf_file_gives_the_embedded_panda() {
    let a = scratch("panda-a");
    let b = scratch("panda-b");
    assert!(gic(&[
        "reproduce",
        "--robot",
        "panda",
        "--out",
        a.to_str().unwrap()
    ])
    .status
    .success());
    let out = gic(&[
        "reproduce",
        "--urdf",
        &panda_urdf(),
        "--base",
        "panda_link0",
        "--tip",
        "panda_link8",
        "--q0",
        START,
        "--out",
        b.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // File stem `panda`: the same folder name and model name, the same bytes.
    assert_eq!(
        std::fs::read(a.join("panda/summary.json")).unwrap(),
        std::fs::read(b.join("panda/summary.json")).unwrap()
    );
}

#[test]
fn urdf_errors_are_one_line_usage_errors() {
    let urdf = panda_urdf();
    assert_usage_error(
        &[
            "reproduce",
            "--urdf",
            &urdf,
            "--base",
            "panda_link0",
            "--tip",
            "panda_link5",
            "--q0",
            "0,0,0,0,0",
        ],
        "has 5 moving joints; gic runs arms of 6 or 7",
    );
    assert_usage_error(
        &[
            "reproduce",
            "--urdf",
            &urdf,
            "--base",
            "panda_link0",
            "--tip",
            "no_such_link",
            "--q0",
            START,
        ],
        "no_such_link",
    );
    assert_usage_error(
        &["reproduce", "--robot", "panda", "--q0", "0,0,0"],
        "--q0 has 3 values; the arm has 7 joints",
    );
    assert_usage_error(
        &[
            "reproduce",
            "--urdf",
            &urdf,
            "--base",
            "panda_link0",
            "--tip",
            "panda_link8",
            "--q0",
            "0,0,0,0,0,0",
        ],
        "--q0 has 6 values; the arm has 7 joints",
    );
}

/// The UR5e link table of REFERENCE §3 written as a URDF
/// (`tests/data/ur5e_dh.urdf`, `base` to `flange`) through the generic
/// path, from the paper's start to its target, gives the `ur5e` model's
/// table: every number of its `summary.json` records to 1e−10 relative
/// (or 1e−15 absolute; measured: 4.1e−12 relative, on a final position
/// error)
/// (the loader's arm agrees with `SerialArm::ur5e()` to ~1e−15, not to the
/// bit, so the closed loop is not bit-identical).
#[test]
fn a_urdf_ur5e_reproduces_the_ur5e_table() {
    let a = scratch("ur5e-urdf");
    let b = scratch("ur5e-builtin");
    let urdf = format!("{}/../tests/data/ur5e_dh.urdf", env!("CARGO_MANIFEST_DIR"));
    let out = gic(&[
        "reproduce",
        "--urdf",
        &urdf,
        "--base",
        "base",
        "--tip",
        "flange",
        "--q0",
        "0.2,-0.5,0.4,0.6,-0.5,0.2",
        "--target-position",
        "-0.5,0.3,0.5",
        "--out",
        a.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(gic(&["reproduce", "--out", b.to_str().unwrap()])
        .status
        .success());
    let got = summary(&a.join("ur5e_dh"));
    let want = summary(&b);
    assert_eq!(got.len(), 6);
    for r in &got {
        assert_eq!(r["model"], "ur5e_dh");
        let w = want
            .iter()
            .find(|w| {
                w["model"] == "ur5e"
                    && w["scenario"] == r["scenario"]
                    && w["controller"] == r["controller"]
            })
            .unwrap();
        for (key, value) in r.as_object().unwrap() {
            if let (Some(x), Some(y)) = (value.as_f64(), w[key].as_f64()) {
                // Relative 1e−10, or 1e−15 absolute for the near-zero final
                // errors; the residuals (measured 2.7e−15 apart) to 1e−13
                // (rounding there is relative to the start's scale, not to
                // the number).
                let tol = if key == "lyapunov_residual" {
                    1e-13
                } else {
                    1e-10 * y.abs() + 1e-15
                };
                assert!((x - y).abs() <= tol, "{key}: {x:e} vs {y:e} in {r}");
            } else {
                assert!(
                    key == "model" || value == &w[key],
                    "{key}: {value} vs {}",
                    w[key]
                );
            }
        }
    }
}

/// `--posture-stiffness` / `--posture-damping` need a null space: the
/// UR5e (default or named) and a 6-joint URDF arm refuse them with one
/// line and write nothing; negative, NaN and infinite values are refused
/// by the parser.
#[test]
fn posture_options_are_refused_without_a_null_space_and_for_bad_values() {
    let dir = scratch("posture-refused");
    let out = dir.to_str().unwrap();
    let needle = "--posture-stiffness and --posture-damping apply to arms of more than 6 joints";
    assert_usage_error(
        &["reproduce", "--posture-stiffness", "10", "--out", out],
        needle,
    );
    assert_usage_error(
        &[
            "reproduce",
            "--robot",
            "ur5e",
            "--posture-damping",
            "1",
            "--out",
            out,
        ],
        needle,
    );
    let ur5e = format!("{}/../tests/data/ur5e_dh.urdf", env!("CARGO_MANIFEST_DIR"));
    assert_usage_error(
        &[
            "reproduce",
            "--urdf",
            &ur5e,
            "--base",
            "base",
            "--tip",
            "flange",
            "--q0",
            "0.2,-0.5,0.4,0.6,-0.5,0.2",
            "--posture-stiffness",
            "10",
            "--out",
            out,
        ],
        needle,
    );
    assert!(!dir.exists(), "a refused run wrote {}", dir.display());
    for (flag, value) in [
        ("--posture-stiffness", "-1"),
        ("--posture-stiffness", "NaN"),
        ("--posture-damping", "-0.5"),
        ("--posture-damping", "inf"),
        ("--posture-damping", "x"),
    ] {
        assert_usage_error(
            &["reproduce", "--robot", "panda", flag, value, "--out", out],
            &format!("invalid value '{value}' for '{flag}': expected a finite number ≥ 0"),
        );
    }
    assert!(!dir.exists());
}

/// The cells of the row `label` of the joint-space table in `table.md`.
fn joint_row(table: &str, label: &str) -> Vec<f64> {
    let line = table
        .lines()
        .find(|l| l.starts_with(&format!("| {label} |")))
        .unwrap_or_else(|| panic!("no row {label} in {table}"));
    line.split('|')
        .skip(2)
        .filter(|c| !c.trim().is_empty())
        .map(|c| c.trim().parse::<f64>().unwrap())
        .collect()
}

/// The Panda with a posture task (`--posture-stiffness 10
/// --posture-damping 2`, `q_n = q0`): the header names the law, every run
/// converges, the extended Lyapunov identity is at rounding for GIC-1 and
/// GIC-2*, and the arm ends closer to `q0` than with damping only (the
/// joint-space table); `--posture-damping` alone is damping only.
#[test]
fn panda_posture_task_runs_and_names_its_null_space_law() {
    let plain = scratch("posture-plain");
    let with = scratch("posture-with");
    let damped = scratch("posture-damped");
    let run = |dir: &PathBuf, extra: &[&str]| -> String {
        let mut args = vec![
            "reproduce",
            "--robot",
            "panda",
            "--out",
            dir.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let out = gic(&args);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8_lossy(&out.stdout).into_owned()
    };
    let a = run(&plain, &[]);
    assert!(
        a.contains("null space: damping only, τ₀ = −D_n q̇ with D_n = 1 I N·m·s/rad (the control module's default), no posture stiffness"),
        "{a}"
    );
    let b = run(
        &with,
        &["--posture-stiffness", "10", "--posture-damping", "2"],
    );
    assert!(
        b.contains("null space: posture task τ₀ = −K_n(q − q_n) − D_n q̇ with K_n = 10 I N·m/rad, D_n = 2 I N·m·s/rad, q_n = q0"),
        "{b}"
    );
    let c = run(&damped, &["--posture-damping", "3"]);
    assert!(
        c.contains(
            "null space: damping only, τ₀ = −D_n q̇ with D_n = 3 I N·m·s/rad (--posture-damping)"
        ),
        "{c}"
    );
    for r in summary(&with.join("panda")) {
        assert!(
            r["convergence_time"].as_f64().is_some(),
            "did not converge: {r}"
        );
        if r["scenario"] == "regulation" && r["controller"] != "gic2" {
            let res = r["lyapunov_residual"].as_f64().unwrap();
            assert!(res < 1e-8, "Lyapunov residual {res:e}: {r}");
        }
    }
    let table = |d: &PathBuf| std::fs::read_to_string(d.join("panda/table.md")).unwrap();
    let (ta, tb) = (table(&plain), table(&with));
    assert!(ta.contains("### joint space, robot panda"), "{ta}");
    for label in ["regulation: final", "tracking: final"] {
        let (ra, rb) = (joint_row(&ta, label), joint_row(&tb, label));
        assert_eq!((ra.len(), rb.len()), (3, 3), "{label}");
        for (x, y) in rb.iter().zip(&ra) {
            assert!(
                x < y,
                "{label}: ‖q − q0‖ {x} with the posture task, {y} without"
            );
        }
    }
    // The damping-only runs differ from the default's (D_n = 3 I, not 1 I).
    assert_ne!(
        std::fs::read(plain.join("panda/summary.json")).unwrap(),
        std::fs::read(damped.join("panda/summary.json")).unwrap()
    );
    for d in [plain, with, damped] {
        let _ = std::fs::remove_dir_all(d);
    }
}
