//! `gic safety`: on a plant that compensates gravity, clips at the torque
//! limits and has hard range stops, every run wrapped in the safety layer
//! completes with every commanded torque within the limits and every speed
//! within 1.2× its limit (the wrist crossing included), the clip baseline
//! commands within the limits, the plain laws ask beyond them (GIC-2
//! regulation: 4.9× on wrist 1 at t = 0) and the plain wrist crossing
//! fails; the Panda runs; an undeclared payload sags the arm by `m g / K_p`;
//! the outputs are complete and consistent (table and JSON), stale outputs
//! are removed, and the command-line contract holds (help, exit 2 with one
//! line for bad options).

use serde_json::Value;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const UR5E_CASES: [&str; 3] = ["regulation", "tracking", "wrist-crossing"];
const PANDA_CASES: [&str; 4] = [
    "regulation-1rad",
    "regulation-2rad",
    "regulation-pi",
    "tracking",
];
const CONTROLLERS: [(&str, &str); 3] = [
    ("gic1", "GIC-1"),
    ("gic2", "GIC-2"),
    ("gic2-exact", "GIC-2*"),
];
const LAWS: [&str; 3] = ["plain", "clip", "safe"];
const SVG_KINDS: [&str; 4] = ["errors", "torque", "speed", "weights"];

fn gic(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gic"))
        .args(args)
        .output()
        .expect("run gic")
}

fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gic-cli-safety-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Runs `gic safety ARGS --out DIR`; asserts exit 0; returns stdout.
fn run_ok(args: &[&str], dir: &Path) -> String {
    let mut all = vec!["safety", "--out", dir.to_str().unwrap()];
    all.extend_from_slice(args);
    let out = gic(&all);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{all:?}: stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn cells(line: &str) -> Vec<String> {
    line.trim_matches('|')
        .split('|')
        .map(|c| c.trim().to_string())
        .collect()
}

/// The table rows (one per controller) under the heading that starts with
/// `heading`.
fn case_rows(md: &str, heading: &str) -> Vec<Vec<String>> {
    let start = md
        .find(&format!("### {heading}"))
        .unwrap_or_else(|| panic!("no heading {heading}\n{md}"));
    md[start..]
        .lines()
        .skip(1)
        .skip_while(|l| !l.starts_with('|'))
        .take_while(|l| l.starts_with('|'))
        .skip(2) // header and alignment rows
        .map(cells)
        .collect()
}

/// A `plain / clip / safe` cell, split.
fn split3(cell: &str) -> [String; 3] {
    let parts: Vec<String> = cell.split(" / ").map(str::to_string).collect();
    parts
        .try_into()
        .unwrap_or_else(|p| panic!("not three values: {cell:?} ({p:?})"))
}

fn record<'a>(all: &'a [Value], case: &str, controller: &str, law: &str) -> &'a Value {
    all.iter()
        .find(|r| r["case"] == case && r["controller"] == controller && r["law"] == law)
        .unwrap_or_else(|| panic!("no record {case}/{controller}/{law}"))
}

fn num(r: &Value, key: &str) -> f64 {
    r[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} is not a number in {r}"))
}

fn records(dir: &Path) -> Vec<Value> {
    let text = std::fs::read_to_string(dir.join("safety.json")).unwrap();
    let json: Value = serde_json::from_str(&text).expect("safety.json is valid JSON");
    json.as_array().expect("an array").clone()
}

/// The settle cell the table shows for a record.
fn settle_cell(r: &Value) -> String {
    if r["completed"] == false {
        format!("failed at {:.3}", num(r, "failure_time"))
    } else if r["settle_time"].is_null() {
        "never".into()
    } else {
        format!("{:.2}", num(r, "settle_time"))
    }
}

/// Checks every run of `cases` against the limits, the table against the
/// JSON, and the SVGs; returns the records.
fn check_outputs(dir: &Path, robot: &str, cases: &[&str], stdout: &str) -> Vec<Value> {
    let md = std::fs::read_to_string(dir.join("safety.md")).unwrap();
    let table = &md[md.find("### ").unwrap()..];
    assert!(stdout.contains(table), "the printed report holds the table");
    assert!(
        md.contains(&format!("(`gic safety --robot {robot}")),
        "{md}"
    );
    assert!(md.contains("rtol 1e-10, atol 1e-12"));

    let all = records(dir);
    assert_eq!(all.len(), cases.len() * 9, "every run is a record");
    // With --torque-rate the table has one more column.
    let rated = all.iter().all(|r| r["torque_rate"].is_number());
    assert!(rated || all.iter().all(|r| r["torque_rate"].is_null()));
    for r in &all {
        assert_eq!(r["robot"], robot, "{r}");
        let law = r["law"].as_str().unwrap();
        // The actuators clip: whatever was commanded, the applied torque is within the limits.
        assert!(num(r, "peak_applied_torque_ratio") <= 1.0 + 1e-12, "{r}");
        match law {
            "safe" => {
                assert_eq!(r["completed"], true, "{r}");
                assert!(num(r, "peak_torque_ratio") <= 1.0, "{r}");
                assert!(num(r, "peak_speed_ratio") <= 1.2, "{r}");
                assert!(num(r, "min_tank") >= 0.0, "{r}");
                let share = num(r, "governed_share");
                assert!((0.0..=1.0).contains(&share), "{r}");
                let w = num(r, "min_tank_weight");
                assert!((0.0..=1.0).contains(&w), "{r}");
                assert_eq!(r["clamped_steps"], 0, "{r}");
            }
            "clip" => {
                assert!(num(r, "peak_torque_ratio") <= 1.0, "{r}");
                assert!(r["min_tank"].is_null(), "{r}");
                assert!(r["governed_share"].is_null(), "{r}");
            }
            "plain" => assert!(r["min_tank_weight"].is_null(), "{r}"),
            other => panic!("law {other}"),
        }
        if r["completed"] == true {
            assert!(num(r, "final_position_error") >= 0.0, "{r}");
            let t = r["settle_time"].as_f64();
            assert!(t.is_none_or(|t| t >= 0.0), "{r}");
        }
        // Contacts with a stop are at most the holds at which a joint was stopped.
        let (contacts, holds) = (&r["range_stops"], &r["range_stop_holds"]);
        assert!(contacts.as_u64().unwrap() <= holds.as_u64().unwrap(), "{r}");
        assert_eq!(contacts == 0, r["first_range_stop_joint"].is_null(), "{r}");
    }

    // The table: one row per controller, the three laws side by side, the
    // same numbers as the JSON.
    let headings: Vec<&str> = md.lines().filter(|l| l.starts_with("### ")).collect();
    assert_eq!(headings.len(), cases.len(), "{headings:?}");
    for (case, heading) in cases.iter().zip(&headings) {
        let rows = case_rows(&md, &heading[4..]);
        assert_eq!(rows.len(), 3, "{case}: one row per controller");
        for ((c, label), row) in CONTROLLERS.iter().zip(&rows) {
            assert_eq!(row.len(), 13 + usize::from(rated), "{row:?}");
            assert_eq!(&row[0], label);
            let peaks = split3(&row[4]);
            let speeds = split3(&row[6]);
            for (k, law) in LAWS.iter().enumerate() {
                let r = record(&all, case, c, law);
                assert_eq!(row[1 + k], settle_cell(r), "{case} {label} {law}: {row:?}");
                let peak: f64 = peaks[k].parse().unwrap();
                let want = num(r, "peak_torque_ratio");
                assert!((peak - want).abs() <= 5e-3 * want, "{peaks:?} vs {r}");
                let speed: f64 = speeds[k].parse().unwrap();
                let want = num(r, "peak_speed_ratio");
                assert!((speed - want).abs() <= 5e-3 * want, "{speeds:?} vs {r}");
                if rated {
                    let step: f64 = split3(&row[13])[k].parse().unwrap();
                    let want = num(r, "peak_command_step_ratio");
                    assert!((step - want).abs() <= 1e-4, "{row:?} vs {r}");
                }
            }
            let min_tank: f64 = row[10].parse().unwrap();
            assert!(min_tank >= 0.0, "{row:?}");
            assert!(row[11].ends_with(" %"), "{row:?}");
        }
    }

    // Every SVG written: SVG, labelled axes; the error plots name the three
    // laws' line styles and the tolerance.
    let svgs: BTreeSet<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.ends_with(".svg"))
        .collect();
    let want: BTreeSet<String> = cases
        .iter()
        .flat_map(|c| SVG_KINDS.map(|k| format!("safety_{c}_{k}.svg")))
        .collect();
    assert_eq!(svgs, want);
    for name in &svgs {
        let svg = std::fs::read_to_string(dir.join(name)).unwrap();
        assert!(
            svg.starts_with("<svg") || svg.starts_with("<?xml"),
            "{name}"
        );
        assert!(svg.trim_end().ends_with("</svg>"), "{name}");
        assert!(svg.contains("time t [s]"), "{name}");
        if name.ends_with("_errors.svg") {
            for label in [
                "plain (wide, light solid)",
                "clip (dashed)",
                "safe (dotted)",
                "settle tolerance 0.05 rad",
                "settle tolerance 5 mm",
            ] {
                assert!(svg.contains(label), "{name}: {label}");
            }
        }
        if name.ends_with("_weights.svg") {
            assert!(svg.contains("tank level T"), "{name}");
            assert!(svg.contains("tank weight α"), "{name}");
        }
        if name.ends_with("_torque.svg") || name.ends_with("_speed.svg") {
            assert!(svg.contains("limit ±1"), "{name}");
        }
    }
    let staging = std::fs::read_dir(dir)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .starts_with(".gic-partial")
        })
        .count();
    assert_eq!(staging, 0, "staging folder left behind");
    all
}

#[test]
fn ur5e_safe_and_clip_runs_stay_within_the_limits_and_plain_runs_do_not() {
    let dir = scratch("ur5e");
    // Outputs of an earlier run under names this one does not write, and a
    // file that is not the command's.
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("safety_regulation_old.svg"), b"old").unwrap();
    std::fs::write(dir.join("notes.txt"), b"mine").unwrap();
    let stdout = run_ok(&[], &dir);
    assert!(!dir.join("safety_regulation_old.svg").exists());
    assert_eq!(std::fs::read(dir.join("notes.txt")).unwrap(), b"mine");
    assert!(stdout.contains("removed 1 older safety* files"), "{stdout}");
    let md = std::fs::read_to_string(dir.join("safety.md")).unwrap();
    assert!(md.contains("torque computed every 2 ms"));
    let all = check_outputs(&dir, "ur5e", &UR5E_CASES, &stdout);

    // The plain GIC-2 regulation asks 4.9× the wrist-1 limit at t = 0; the
    // actuators deliver at most the limit.
    let plain = record(&all, "regulation", "gic2", "plain");
    let ratio = num(plain, "peak_torque_ratio");
    assert!(ratio > 4.0 && ratio < 6.0, "{plain}");
    assert_eq!(plain["peak_torque_joint"], 4, "{plain}");
    assert_eq!(num(plain, "peak_torque_time"), 0.0, "{plain}");
    assert!(num(plain, "peak_applied_torque_ratio") <= 1.0, "{plain}");
    // The regulation runs settle; the layer needs no feed-forward there.
    for (c, _) in CONTROLLERS {
        let safe = record(&all, "regulation", c, "safe");
        assert!(num(safe, "settle_time") < 8.0, "{safe}");
        assert_eq!(num(safe, "min_feedforward_weight"), 1.0, "{safe}");
    }
    // Through the wrist singularity the plain law's command explodes (J_b⁻¹
    // in the feed-forward) near t = 1 s; the layer fades the feed-forward
    // out, completes and settles on the path's end.
    for (c, _) in CONTROLLERS {
        let plain = record(&all, "wrist-crossing", c, "plain");
        assert_eq!(plain["completed"], false, "{plain}");
        assert_eq!(plain["failure_kind"], "diverged_torque", "{plain}");
        let t = num(plain, "failure_time");
        assert!((0.9..=1.1).contains(&t), "{plain}");
        let safe = record(&all, "wrist-crossing", c, "safe");
        assert_eq!(num(safe, "min_feedforward_weight"), 0.0, "{safe}");
        assert!(num(safe, "final_position_error") < 5e-3, "{safe}");
        assert!(safe["settle_time"].is_number(), "{safe}");
    }
    let rows = case_rows(&md, "wrist crossing");
    assert!(
        rows.iter().all(|r| r[1].starts_with("failed at 1.0")),
        "{rows:?}"
    );
    assert!(md.contains("wrist-crossing GIC-2 plain: `diverged_torque`"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn panda_runs_and_writes_its_files() {
    let dir = scratch("panda");
    let stdout = run_ok(&["--robot", "panda"], &dir);
    // Its own folder: nothing of the Panda's beside it.
    let top: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(top, ["panda"], "{top:?}");
    let panda = dir.join("panda");
    let md = std::fs::read_to_string(panda.join("safety.md")).unwrap();
    assert!(md.contains("torque computed every 1 ms"), "{md}");
    assert!(md.contains("Franka Panda"), "{md}");
    let all = check_outputs(&panda, "panda", &PANDA_CASES, &stdout);
    // The Panda's limits are its URDF's: 87 N·m on J1–J4, 12 on J5–J7.
    assert!(md.contains("torque 87.00, 87.00, 87.00, 87.00, 12.00, 12.00, 12.00 N·m"));
    // The plain law asks beyond them somewhere; the layer never does.
    assert!(all
        .iter()
        .any(|r| r["law"] == "plain" && num(r, "peak_torque_ratio") > 1.0));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--torque-rate 1000` (Franka's limit; issue 23): on the UR5e (500 Hz)
/// and the Panda (1 kHz) every safe run completes with every joint speed
/// within its limit (measured: UR5e 0.977, regulation; Panda 0.956,
/// regulation π − 0.01 rad), no command step `Δ(τ − G)` beyond `rate ×
/// period` (measured 1.0000: the limit rides at the bound), and settles
/// (issue 17: within 5 mm and 0.05 rad; measured UR5e ≤ 4.07 s, Panda ≤
/// 3.27 s); the plain law, which knows no rate, steps beyond it (UR5e GIC-2
/// regulation: 93× at t = 0).
#[test]
fn a_torque_rate_limit_keeps_every_safe_run_within_the_speed_and_rate_limits() {
    for (robot, cases, sub) in [
        ("ur5e", &UR5E_CASES[..], None),
        ("panda", &PANDA_CASES[..], Some("panda")),
    ] {
        let dir = scratch(&format!("rate-{robot}"));
        let stdout = run_ok(&["--robot", robot, "--torque-rate", "1000"], &dir);
        let out = sub.map_or(dir.clone(), |s| dir.join(s));
        let md = std::fs::read_to_string(out.join("safety.md")).unwrap();
        assert!(
            md.contains(&format!(
                "(`gic safety --robot {robot} --torque-rate 1000`)"
            )),
            "{md}"
        );
        assert!(md.contains("torque rate 1000, 1000"), "{md}");
        assert!(md.contains("peak Δ(τ − G)/(r·h)"), "{md}");
        let all = check_outputs(&out, robot, cases, &stdout);
        let period = if robot == "ur5e" { 0.002 } else { 0.001 };
        for r in &all {
            assert_eq!(num(r, "torque_rate"), 1000.0, "{r}");
            // The ratio is the step over r·h.
            let (step, ratio) = (
                num(r, "peak_command_step"),
                num(r, "peak_command_step_ratio"),
            );
            assert!(
                (step / (1000.0 * period) - ratio).abs() <= 1e-9 * ratio.max(1.0),
                "{r}"
            );
            if r["law"] != "safe" {
                continue;
            }
            assert!(num(r, "peak_speed_ratio") <= 1.0, "{robot}: {r}");
            assert!(ratio <= 1.0 + 1e-9, "{robot}: {r}");
            assert!(
                num(r, "settle_time") < num(r, "samples") * period,
                "{robot}: {r}"
            );
        }
        if robot == "ur5e" {
            let plain = record(&all, "regulation", "gic2", "plain");
            assert!(num(plain, "peak_command_step_ratio") > 10.0, "{plain}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

/// `--runtime --torque-rate 1000` (issue 23.2) on the UR5e: the target
/// jump, the stiffness step on a surface and the 10 Hz stream run as the
/// other cases (tables, JSON, SVGs); every safe run completes within the
/// speed limits ×1.05 (measured 0.55) and the rate (Δ(τ − G) ≤ r·h; the
/// plain law's jump steps 95 N·m), the storage identity closes across every
/// change to 1e−9 (measured 1.8e−16), the applied target and gains reach
/// the requested ones within 0.5 s of the last request (measured 0.262 s,
/// the jump; the stiffness and the stream at once), the jump and the stream
/// settle within 1.5 s of the plain law (measured +1.16 s and +0.07 s), and
/// back at 100 N/m the tool presses 2 N (the target 2 cm behind the
/// surface; measured 1.98 N).
#[test]
fn runtime_cases_pay_every_change_and_reach_it() {
    let dir = scratch("runtime");
    let stdout = run_ok(&["--runtime", "--torque-rate", "1000"], &dir);
    let out = dir.join("runtime");
    let md = std::fs::read_to_string(out.join("safety.md")).unwrap();
    assert!(
        md.contains("(`gic safety --robot ur5e --torque-rate 1000 --runtime`)"),
        "{md}"
    );
    assert!(md.contains("## Run-time changes"), "{md}");
    let all = check_outputs(&out, "ur5e", &["jump", "stiffness", "stream"], &stdout);
    for r in &all {
        let case = r["case"].as_str().unwrap();
        let last = num(r, "last_request");
        assert_eq!(
            last,
            [0.5, 2.5, 2.0][["jump", "stiffness", "stream"]
                .iter()
                .position(|c| *c == case)
                .unwrap()]
        );
        if case == "stiffness" {
            assert!((num(r, "final_force") - 2.0).abs() < 0.1, "{r}");
        } else {
            assert!(r["final_force"].is_null(), "{r}");
        }
        if r["law"] != "safe" {
            assert!(r["change_paid"].is_null(), "{r}");
            continue;
        }
        assert!(num(r, "peak_speed_ratio") <= 1.05, "{r}");
        assert!(num(r, "peak_command_step_ratio") <= 1.0 + 1e-9, "{r}");
        assert!(num(r, "change_closure") <= 1e-9, "{r}");
        assert!(num(r, "change_applied_after") <= 0.5, "{r}");
        assert!(num(r, "change_paid") > 0.0, "{r}");
        if case != "stiffness" {
            let plain = record(&all, case, r["controller"].as_str().unwrap(), "plain");
            assert!(
                num(r, "settle_time") <= num(plain, "settle_time") + 1.5,
                "{r} against {plain}"
            );
        }
    }
    // The jump costs GIC-1 about ½·K_p·(0.1 m)² plus the turn's share; the
    // plain law's first command steps far beyond the rate.
    let jump = record(&all, "jump", "gic1", "safe");
    assert!((10.0..25.0).contains(&num(jump, "change_paid")), "{jump}");
    let plain = record(&all, "jump", "gic1", "plain");
    assert!(num(plain, "peak_command_step") > 10.0, "{plain}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--urdf` (issue 26): the Panda's URDF file from the embedded Panda's
/// start gives the embedded Panda's runs record for record (an independent
/// path: the embedded setup builds its arm, limits and cases itself), and a
/// UR10 file runs with the options it was given.
#[test]
fn a_urdf_arm_runs_the_comparison() {
    let dir = scratch("urdf");
    let data = format!("{}/../tests/data", env!("CARGO_MANIFEST_DIR"));
    let (embedded, file) = (dir.join("embedded"), dir.join("file"));
    run_ok(&["--robot", "panda"], &embedded);
    let panda = format!("{data}/panda.urdf");
    let q0 = "--q0=0,-0.7853981633974483,0,-2.356194490192345,-0.5,1.5707963267948966,0.7853981633974483";
    let stdout = run_ok(
        &[
            "--urdf",
            &panda,
            "--base",
            "panda_link0",
            "--tip",
            "panda_link8",
            q0,
        ],
        &file,
    );
    let md = std::fs::read_to_string(file.join("panda/safety.md")).unwrap();
    assert!(stdout.contains(&md[md.find("### ").unwrap()..]));
    assert!(
        md.contains(&format!(
            "(`gic safety --urdf {panda} --base panda_link0 --tip panda_link8`)"
        )),
        "{md}"
    );
    let (a, b) = (
        records(&embedded.join("panda")),
        records(&file.join("panda")),
    );
    assert_eq!(a.len(), PANDA_CASES.len() * 9);
    assert_eq!(a, b, "the URDF file's runs are the embedded Panda's");

    let ur10 = format!("{data}/ur10_robot.urdf");
    let stdout = run_ok(
        &[
            "--urdf",
            &ur10,
            "--base",
            "base_link",
            "--tip",
            "tool0",
            "--q0=0,-1.2,1.2,-1.5,-1.5,0",
            "--target-position=0.9,0.3,0.5",
            "--armature",
            "0.2",
        ],
        &file,
    );
    let out = file.join("ur10_robot");
    let md = std::fs::read_to_string(out.join("safety.md")).unwrap();
    assert!(stdout.contains("wrote 18 files"), "{stdout}");
    for needle in [
        "6 joints + 0.2 kg·m² armature per joint",
        "from q0 = (0, -1.2, 1.2, -1.5, -1.5, 0) rad, target position (0.9, 0.3, 0.5) m",
        // The UR10's URDF limits, not the UR5e's.
        "torque 330.0, 330.0, 150.0, 54.00, 54.00, 54.00 N·m",
        "torque computed every 1 ms",
    ] {
        assert!(md.contains(needle), "{needle}: {md}");
    }
    let all = records(&out);
    assert_eq!(all.len(), PANDA_CASES.len() * 9);
    for r in all.iter().filter(|r| r["law"] == "safe") {
        assert_eq!(r["completed"], true, "{r}");
        assert!(num(r, "peak_torque_ratio") <= 1.0, "{r}");
        assert!(num(r, "min_tank") >= 0.0, "{r}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_undeclared_payload_sags_the_arm_by_its_weight_over_the_stiffness() {
    let dir = scratch("payload");
    let stdout = run_ok(
        &[
            "--payload",
            "1",
            "--plant-joint-damping",
            "0.5",
            "--plant-inertia-scale",
            "1.2",
        ],
        &dir,
    );
    assert!(stdout.contains("an undeclared 1 kg payload"), "{stdout}");
    assert!(stdout.contains("inertia 1.2 × the model's"), "{stdout}");
    assert!(
        stdout.contains("viscous friction 0.5 N·m·s/rad"),
        "{stdout}"
    );
    let all = records(&dir);
    for r in &all {
        assert_eq!(
            (
                num(r, "payload"),
                num(r, "plant_joint_damping"),
                num(r, "plant_inertia_scale")
            ),
            (1.0, 0.5, 1.2),
            "{r}"
        );
        if r["law"] == "safe" {
            assert_eq!(r["completed"], true, "{r}");
            assert!(num(r, "peak_torque_ratio") <= 1.0, "{r}");
        }
    }
    // At rest the GIC-1 spring K_p = 100 N/m carries the payload's weight
    // the robot does not compensate: ‖p − p_d‖ = m g / K_p = 98.1 mm.
    for law in LAWS {
        let r = record(&all, "regulation", "gic1", law);
        let sag = num(r, "final_position_error");
        assert!((sag - 9.81 / 100.0).abs() < 1e-3, "{law}: {sag} m: {r}");
        assert!(r["settle_time"].is_null(), "{r}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn help_and_usage_errors() {
    for args in [
        &["safety", "--help"][..],
        &["help", "safety"],
        &["safety", "-h"],
    ] {
        let out = gic(args);
        assert_eq!(out.status.code(), Some(0), "{args:?}");
        assert!(out.stderr.is_empty());
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(text.contains("Usage: gic safety"), "{args:?}: {text}");
        for flag in [
            "--out <DIR>",
            "--robot <ROBOT>",
            "--plant-inertia-scale <K>",
            "--plant-joint-damping <B>",
            "--payload <KG>",
            "--urdf <FILE>",
            "--armature <KG_M2>",
            "--torque-rate <R>",
            "--runtime",
            "[default: results/safety]",
        ] {
            assert!(text.contains(flag), "{flag}: {text}");
        }
    }
    let main = gic(&["--help"]);
    assert!(String::from_utf8_lossy(&main.stdout).contains("\n  safety "));

    let d = scratch("usage");
    let out_dir = d.join("never");
    let out_arg = out_dir.to_str().unwrap();
    for (args, needle) in [
        (vec!["safety", "--bogus"], "unknown option '--bogus'"),
        (
            vec!["safety", "--out", out_arg, "--armature", "0.1"],
            "--armature applies to --robot panda and --urdf",
        ),
        (
            vec![
                "safety", "--out", out_arg, "--robot", "panda", "--q0", "0,0",
            ],
            "--q0",
        ),
        (
            vec!["safety", "--period", "0.001"],
            "unknown option '--period'",
        ),
        (vec!["safety", "--out"], "'--out' needs a value"),
        (vec!["safety", "extra"], "unexpected argument 'extra'"),
        (
            vec!["safety", "--robot", "kuka"],
            "invalid value 'kuka' for '--robot'",
        ),
        (
            vec!["safety", "--out", out_arg, "--plant-inertia-scale", "0"],
            "invalid value '0' for '--plant-inertia-scale'",
        ),
        (
            vec!["safety", "--out", out_arg, "--plant-inertia-scale", "nan"],
            "invalid value 'nan' for '--plant-inertia-scale'",
        ),
        (
            vec!["safety", "--out", out_arg, "--torque-rate", "nan"],
            "invalid value 'nan' for '--torque-rate': expected a torque rate in N m/s, finite and > 0",
        ),
        (
            vec!["safety", "--out", out_arg, "--torque-rate", "0"],
            "invalid value '0' for '--torque-rate'",
        ),
        (
            vec!["safety", "--out", out_arg, "--torque-rate=-1000"],
            "invalid value '-1000' for '--torque-rate'",
        ),
        (
            vec!["safety", "--out", out_arg, "--plant-joint-damping", "-1"],
            "invalid value '-1' for '--plant-joint-damping'",
        ),
        (
            vec!["safety", "--out", out_arg, "--payload", "-0.5"],
            "invalid value '-0.5' for '--payload'",
        ),
        (
            vec!["safety", "--out", out_arg, "--payload", "inf"],
            "invalid value 'inf' for '--payload'",
        ),
        (
            vec!["safety", "--out", out_arg, "--payload"],
            "'--payload' needs a value",
        ),
    ] {
        let out = gic(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(out.stdout.is_empty(), "{args:?}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(
            err.starts_with("gic: error: ") && err.contains(needle),
            "{err}"
        );
    }
    assert!(!out_dir.exists(), "a usage error writes nothing");
    // An output path under a regular file: exit 2, nothing written.
    std::fs::create_dir_all(&d).unwrap();
    let file = d.join("a-file");
    std::fs::write(&file, b"x").unwrap();
    let out = gic(&["safety", "--out", file.join("sub").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot create output folder"));
    assert_eq!(std::fs::read(&file).unwrap(), b"x");
    // --help runs nothing.
    let out = gic(&["safety", "--out", d.join("r").to_str().unwrap(), "--help"]);
    assert_eq!(out.status.code(), Some(0));
    assert!(!d.join("r").exists());
    std::fs::remove_dir_all(&d).unwrap();
}
