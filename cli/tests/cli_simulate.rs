//! `gic simulate SCENARIO.toml`: the shipped `paper_regulation.toml`
//! reproduces `reproduce`'s regulation tables exactly (and, with its
//! trajectory switched on, the tracking tables); an invalid file exits 2
//! with one line naming the field and the line and writes nothing; a run
//! that fails makes the command exit 1 after writing the others; the safety
//! layer and a joint path run from a file.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn gic(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gic"))
        .args(args)
        .output()
        .expect("run gic")
}

fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gic-cli-simulate-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn example() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/scenarios/paper_regulation.toml")
}

/// The `### {scenario}, …` sections of a table.md, up to the next scenario.
fn sections(table: &str, scenario: &str) -> String {
    let mut out = String::new();
    let mut on = false;
    for line in table.lines() {
        if line.starts_with("### ") {
            on = line.starts_with(&format!("### {scenario}, "));
        } else if line.starts_with("Failed runs") {
            on = false;
        }
        if on {
            out.push_str(line);
            out.push('\n');
        }
    }
    out
}

fn records(dir: &Path, scenario: &str) -> Vec<String> {
    std::fs::read_to_string(dir.join("summary.json"))
        .unwrap()
        .lines()
        .filter(|l| l.contains(&format!("\"scenario\": \"{scenario}\"")))
        .map(|l| l.trim_end_matches(',').to_string())
        .collect()
}

fn run_ok(args: &[&str]) -> String {
    let out = gic(args);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn paper_regulation_file_reproduces_the_regulation_tables() {
    let rep = scratch("reproduce");
    let sim = scratch("regulation");
    let trk = scratch("tracking");
    run_ok(&["reproduce", "--out", rep.to_str().unwrap()]);
    let stdout = run_ok(&[
        "simulate",
        example().to_str().unwrap(),
        "--out",
        sim.to_str().unwrap(),
    ]);
    let reproduced = std::fs::read_to_string(rep.join("table.md")).unwrap();
    let simulated = std::fs::read_to_string(sim.join("table.md")).unwrap();
    let want = sections(&reproduced, "regulation");
    assert_eq!(
        want.matches("| RMS values | GIC-1 | GIC-2 | GIC-2* |")
            .count(),
        2
    );
    assert_eq!(sections(&simulated, "regulation"), want);
    assert!(stdout.contains(&want), "the tables are printed too");
    assert!(!simulated.contains("### tracking"));
    assert_eq!(records(&sim, "regulation"), records(&rep, "regulation"));
    assert_eq!(records(&sim, "regulation").len(), 6);
    for m in ["ur5e-seo2024", "ur5e"] {
        for c in ["gic1", "gic2", "gic2-exact"] {
            let name = format!("regulation_{m}_{c}.csv");
            assert_eq!(
                std::fs::read(sim.join(&name)).unwrap(),
                std::fs::read(rep.join(&name)).unwrap(),
                "{name}"
            );
        }
        for kind in ["xyz", "psi_se3", "rotation_error"] {
            assert!(sim.join(format!("regulation_{m}_{kind}.svg")).exists());
        }
    }

    // The same file with its documented trajectory switched on is the
    // paper's tracking case.
    let text = std::fs::read_to_string(example())
        .unwrap()
        .replace("name = \"regulation\"", "name = \"tracking\"")
        .replace(
            "# [trajectory]\n# kind = \"cubic\"\n# duration = 2.0",
            "[trajectory]\nkind = \"cubic\"\nduration = 2.0",
        );
    assert!(
        text.contains("\n[trajectory]\n"),
        "the example documents the trajectory"
    );
    std::fs::create_dir_all(&trk).unwrap();
    let file = trk.join("tracking.toml");
    std::fs::write(&file, text).unwrap();
    let out = trk.join("out");
    run_ok(&[
        "simulate",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let simulated = std::fs::read_to_string(out.join("table.md")).unwrap();
    assert_eq!(
        sections(&simulated, "tracking"),
        sections(&reproduced, "tracking")
    );
    assert_eq!(records(&out, "tracking"), records(&rep, "tracking"));
    for d in [rep, sim, trk] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

const VALID: &str = "name = \"t\"\nrobot = \"ur5e\"\ncontrollers = \"gic2\"\n\
    [simulation]\nduration = 0.05\n\
    [target]\nposition = [-0.5, 0.3, 0.5]\nrotation = { axis = [0, 0, 1], angle = 0.5 }\n";

#[test]
fn invalid_files_exit_2_naming_field_and_line_and_write_nothing() {
    let d = scratch("invalid");
    std::fs::create_dir_all(&d).unwrap();
    let cases = [
        (
            "robot = \"ur5e\"",
            "robot = \"kuka\"",
            "line 2: robot: unknown robot 'kuka'",
        ),
        (
            "angle = 0.5 }",
            "angle = 0.5, quaternion = [1, 0, 0, 0] }",
            "line 8: target.rotation:",
        ),
        (
            "rotation = { axis = [0, 0, 1], angle = 0.5 }",
            "rotation = { quaternion = [0.9, 0, 0, 0] }",
            "line 8: target.rotation: the quaternion [w, x, y, z] has norm 0.9",
        ),
        (
            "duration = 0.05",
            "duration = 0.05\nhold_period = 0.003",
            "line 6: simulation: hold_period: must divide 0.01",
        ),
        (
            "position = [-0.5, 0.3, 0.5]",
            "position = [-0.5, 0.3]",
            "line 7: target.position:",
        ),
        (
            "controllers = \"gic2\"",
            "controllers = \"gic2\"\ngains = { kd = [1, 1, 1, 1, 1, -1] }",
            "line 4: gains: gain K_d is not positive definite: λ_min = -1e0 (needs > 0)",
        ),
        (
            "controllers = \"gic2\"",
            "controllers = \"gic2\"\ngains = { kb = [[1, 2, 0], [0, 1, 0], [0, 0, 1]] }",
            "line 4: gains: gain K_b is not symmetric",
        ),
        (
            "robot = \"ur5e\"",
            "robot = \"panda\"\nq0 = [0, 0, 0, 0, 0, 0]",
            "line 3: q0: has 6 values; robot panda has 7 joints",
        ),
        (
            "robot = \"ur5e\"",
            "robot = { urdf = \"missing.urdf\", base = \"a\", tip = \"b\" }",
            "line 2: robot: cannot read URDF",
        ),
        (
            "[simulation]",
            "[plant]\njoint_ranges = \"robot\"\n[simulation]",
            "line 5: plant.joint_ranges: \"robot\": robot ur5e has no URDF joint ranges",
        ),
        (
            "name = \"t\"",
            "name = \"t\"\nspeed = 3",
            "line 2: speed: unknown field `speed`",
        ),
        ("name = \"t\"", "name = 't", "line 1"),
    ];
    for (from, to, needle) in cases {
        let text = VALID.replace(from, to);
        assert_ne!(text, VALID, "{from}");
        let file = d.join("bad.toml");
        std::fs::write(&file, &text).unwrap();
        let out_dir = d.join("out");
        let out = gic(&[
            "simulate",
            file.to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{to}: {err}");
        assert!(out.stdout.is_empty(), "{to}");
        assert_eq!(err.lines().count(), 1, "{to}: {err}");
        assert!(err.starts_with("gic: error: scenario "), "{err}");
        assert!(err.contains(needle), "{to}: {err} lacks {needle}");
        assert!(!out_dir.exists(), "{to}: output folder created");
    }
    std::fs::remove_dir_all(&d).unwrap();
}

/// `ur5e-bare` (no armature) diverges within 5 ms under the 1 ms hold: the
/// command exits 1, names the run, and writes the other robot's run.
#[test]
fn a_diverging_run_exits_1_after_writing_the_rest() {
    let d = scratch("diverging");
    std::fs::create_dir_all(&d).unwrap();
    let file = d.join("bare.toml");
    std::fs::write(
        &file,
        VALID.replace("robot = \"ur5e\"", "robot = [\"ur5e-bare\", \"ur5e\"]"),
    )
    .unwrap();
    let out_dir = d.join("out");
    let out = gic(&[
        "simulate",
        file.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    let lines: Vec<&str> = err.lines().collect();
    assert!(
        lines[0].starts_with(
            "gic: error: t_ur5e-bare_gic2: the held-torque run failed: diverged at t = 0.00"
        ),
        "{err}"
    );
    assert!(lines.last().unwrap().contains("runs failed"), "{err}");
    assert!(!err.contains("t_ur5e_gic2"), "{err}");
    let json: Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("summary.json")).unwrap())
            .unwrap();
    let all = json.as_array().unwrap();
    assert_eq!(all.len(), 2);
    assert!(all[0]["rms_x"].is_null() && all[0]["model"] == "ur5e-bare");
    assert!(all[1]["rms_x"].as_f64().is_some() && all[1]["model"] == "ur5e");
    assert!(!out_dir.join("t_ur5e-bare_gic2.csv").exists());
    assert!(out_dir.join("t_ur5e_gic2.csv").exists());
    let table = std::fs::read_to_string(out_dir.join("table.md")).unwrap();
    assert!(
        table.contains("- t_ur5e-bare_gic2: the held-torque run failed"),
        "{table}"
    );
    std::fs::remove_dir_all(&d).unwrap();
}

/// The safety layer and a joint path through the wrist singularity (q5 = 0
/// at t = 1 s), every law, from a file: the runs complete within the limits.
#[test]
fn safety_layer_and_joint_path_from_a_file() {
    let d = scratch("safety");
    std::fs::create_dir_all(&d).unwrap();
    let file = d.join("wrist.toml");
    std::fs::write(
        &file,
        "name = \"wrist\"\nrobot = \"ur5e\"\ncontrollers = [\"gic1\", \"gic2\", \"gic2-exact\"]\n\
         [trajectory]\nkind = \"joint-path\"\nend = [0.4, -0.7, 0.6, 0.4, 0.5, 0.4]\nduration = 2.0\n\
         [simulation]\nduration = 2.5\nhold_period = 0.002\n\
         [safety]\ntorque = [150, 150, 150, 28, 28, 28]\n\
         speed = [3.141592653589793, 3.141592653589793, 3.141592653589793, 3.141592653589793, 3.141592653589793, 3.141592653589793]\n\
         for_arm = true\n",
    )
    .unwrap();
    let out_dir = d.join("out");
    let stdout = run_ok(&[
        "simulate",
        file.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(
        stdout.contains("safety layer: SafeController::new(law, limits"),
        "{stdout}"
    );
    // The Lyapunov row names the function it measures: the layer's own.
    let table = std::fs::read_to_string(out_dir.join("table.md")).unwrap();
    assert!(
        table.contains("| Lyapunov residual of the safety layer's V_sat")
            && !table.contains("| Lyapunov residual (continuous) |")
            && table.contains("of the safety layer's own storage V_sat"),
        "{table}"
    );
    for c in ["gic1", "gic2", "gic2-exact"] {
        let csv = std::fs::read_to_string(out_dir.join(format!("wrist_ur5e_{c}.csv"))).unwrap();
        let mut lines = csv.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let tau = header.iter().position(|h| *h == "tau1").unwrap();
        let limits = [150.0, 150.0, 150.0, 28.0, 28.0, 28.0];
        let rows: Vec<Vec<f64>> = lines
            .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
            .collect();
        assert_eq!(rows.len(), 251);
        for r in &rows {
            for j in 0..6 {
                assert!(
                    r[tau + j].abs() <= limits[j],
                    "{c}: τ{} = {}",
                    j + 1,
                    r[tau + j]
                );
            }
        }
    }
    std::fs::remove_dir_all(&d).unwrap();
}

/// The shipped Panda scenario (an undeclared payload, the robot's own
/// gravity compensation, clipping and ranges, the safety layer at 1 kHz)
/// and a URDF UR5e run from files; a second run into the same folder
/// leaves none of the first's files behind.
#[test]
fn panda_and_urdf_robots_run_from_files_and_leave_no_stale_files() {
    let d = scratch("any-arm");
    let panda =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/scenarios/panda_payload.toml");
    let out_dir = d.join("out");
    let out = out_dir.to_str().unwrap();
    let stdout = run_ok(&["simulate", panda.to_str().unwrap(), "--out", out]);
    assert!(
        stdout.contains("### panda-payload, model panda"),
        "{stdout}"
    );
    assert!(stdout.contains("payload 1 kg"), "{stdout}");
    let csv = std::fs::read_to_string(out_dir.join("panda-payload_panda_gic1.csv")).unwrap();
    assert!(csv.lines().next().unwrap().ends_with(",qd7"));
    let urdf = format!("{}/../tests/data/ur5e_dh.urdf", env!("CARGO_MANIFEST_DIR"));
    let text = VALID
        .replace(
            "robot = \"ur5e\"",
            &format!("robot = {{ urdf = \"{urdf}\", base = \"base\", tip = \"flange\" }}\nq0 = [0.2, -0.5, 0.4, 0.6, -0.5, 0.2]"),
        )
        .replace("name = \"t\"", "name = \"u\"");
    let file = d.join("urdf.toml");
    std::fs::write(&file, text).unwrap();
    let stdout = run_ok(&["simulate", file.to_str().unwrap(), "--out", out]);
    assert!(stdout.contains("### u, model ur5e_dh"), "{stdout}");
    assert!(out_dir.join("u_ur5e_dh_gic2.csv").exists());
    assert!(
        !out_dir.join("panda-payload_panda_gic1.csv").exists(),
        "stale file"
    );
    let _ = std::fs::remove_dir_all(&d);
}
