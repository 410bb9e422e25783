//! `gic contact --case slide` and `--case obstacle` on the UR5e at 500 Hz
//! (issue 24, item 5): plain, clip and safe runs of the three laws, the
//! safe runs with the force cap, the modal damping bound and the impact
//! energy limit. Asserted from `contact_cases.json`:
//! - the slide with the feed-forward wrench presses 10 ± 2 N once in
//!   contact (measured 9.64–10.94 N over every run);
//! - on the obstacle the safe run's peak force is at most 1.1× the plain
//!   law's (measured 0.22–0.32×), its impact no faster, its press below
//!   the plain law's;
//! - the commanded torque rate changes sign on at most 25 % of a joint's
//!   steps in any 0.5 s window, on every slide run and every safe run
//!   (measured ≤ 0.8 %; the plain GIC-1 on the obstacle: 20.4 %, not
//!   asserted: the plain law is not the layer's claim);
//! - every run completes, every force panel is written.
//!
//! The obstacle's claims also on a URDF arm (`tests/data/ur5e_dh.urdf`, its
//! limits, 1 kHz: measured 0.19–0.29×).

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gic-cli-cases-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Runs `gic contact --case CASE` into `dir`; returns the records.
fn run(case: &str, dir: &Path) -> Vec<Value> {
    run_with(case, dir, &[], dir)
}

/// Runs `gic contact --case CASE ARGS` into `dir`, the outputs in
/// `written`; returns the records.
fn run_with(case: &str, dir: &Path, args: &[&str], written: &Path) -> Vec<Value> {
    let out = Command::new(env!("CARGO_BIN_EXE_gic"))
        .args(["contact", "--case", case, "--out", dir.to_str().unwrap()])
        .args(args)
        .output()
        .expect("run gic");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("| case | controller | run |"), "{stdout}");
    // The wall case was not asked for.
    assert!(!written.join("contact.json").exists());
    let md = std::fs::read_to_string(written.join("contact.md")).unwrap();
    assert!(
        md.contains("with_impact_energy(ISO_TS_15066_HAND_ENERGY)"),
        "{md}"
    );
    let json = std::fs::read_to_string(written.join("contact_cases.json")).unwrap();
    let records: Vec<Value> = serde_json::from_str(&json).unwrap();
    for r in &records {
        assert_eq!(r["run"], "completed", "{r}");
    }
    records
}

fn f(r: &Value, key: &str) -> f64 {
    r[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} missing or null: {r}"))
}

fn check_svg(path: &Path) {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(
        text.contains("<svg") && text.len() > 1000,
        "{}",
        path.display()
    );
    assert!(text.contains("polyline") || text.contains("path"));
}

#[test]
fn slide_presses_10_n_with_the_feed_forward_wrench_and_stays_calm() {
    let dir = scratch("slide");
    let records = run("slide", &dir);
    // Two slides × plain, clip, safe × three laws.
    assert_eq!(records.len(), 18);
    let mut with_ff = 0;
    for r in &records {
        let (case, variant) = (r["case"].as_str().unwrap(), r["variant"].as_str().unwrap());
        assert!(["slide", "slide-ff"].contains(&case), "{r}");
        assert_eq!(
            r["options"].as_str().unwrap().is_empty(),
            variant != "safe",
            "{r}"
        );
        let share = f(r, "chatter_share");
        assert!((0.0..=0.25).contains(&share), "chatter: {r}");
        assert!(f(r, "slid") > 0.15, "the tool did not slide: {r}");
        assert!(f(r, "impact_speed") > 0.0, "{r}");
        if case == "slide-ff" {
            with_ff += 1;
            let (lo, hi) = (f(r, "steady_min"), f(r, "steady_max"));
            assert!(lo >= 8.0 && hi <= 12.0, "F_ff 10 N: {lo}..{hi}: {r}");
            assert!((f(r, "steady_mean") - 10.0).abs() <= 1.0, "{r}");
        }
    }
    assert_eq!(with_ff, 9);
    for c in ["slide", "slide-ff"] {
        check_svg(&dir.join(format!("contact_{c}_force.svg")));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The obstacle's claims on `records` (one arm).
fn check_obstacle(records: &[Value]) {
    assert_eq!(records.len(), 9);
    for law in ["gic1", "gic2", "gic2-exact"] {
        let of = |variant: &str| {
            records
                .iter()
                .find(|r| r["controller"] == law && r["variant"] == variant)
                .unwrap_or_else(|| panic!("{law} {variant}"))
        };
        let (plain, safe) = (of("plain"), of("safe"));
        let (fp, fs) = (f(plain, "peak_force"), f(safe, "peak_force"));
        assert!(fp > 10.0 && fs > 10.0, "no impact: {plain} {safe}");
        assert!(fs <= 1.1 * fp, "{law}: safe {fs} N against plain {fp} N");
        // The ratio column is the same figure.
        assert!((f(safe, "peak_over_plain") - fs / fp).abs() <= 1e-12);
        assert!(f(safe, "chatter_share") <= 0.25, "{safe}");
        // The safe run's impact is no faster than the plain law's.
        assert!(
            f(safe, "impact_speed") <= f(plain, "impact_speed"),
            "{plain} {safe}"
        );
        // The force cap (30 N) lowers the press below the plain law's
        // K_p·e = 64.9 N (measured 26.0–33.3 N against 64.8–65.1 N over
        // the last second; the safe GIC-2* still moves there).
        assert!(
            f(safe, "steady_max") <= 0.6 * f(plain, "steady_min"),
            "{plain} {safe}"
        );
        assert!(safe["slid"].is_null(), "{safe}");
    }
}

#[test]
fn safe_hits_the_obstacle_no_harder_than_the_plain_law() {
    let dir = scratch("obstacle");
    check_obstacle(&run("obstacle", &dir));
    check_svg(&dir.join("contact_obstacle_force.svg"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// The same on a URDF arm (the UR5e's DH table as URDF, its limits, 1 kHz;
/// measured 0.19–0.29×).
#[test]
fn safe_hits_the_obstacle_no_harder_on_a_urdf_arm() {
    let dir = scratch("obstacle-urdf");
    let urdf = format!("{}/../tests/data/ur5e_dh.urdf", env!("CARGO_MANIFEST_DIR"));
    let args = [
        "--urdf",
        &urdf,
        "--base",
        "base",
        "--tip",
        "flange",
        "--q0",
        "0.2,-0.5,0.4,0.6,-0.5,0.2",
        "--target-position=-0.5,0.3,0.5",
    ];
    let written = dir.join("ur5e_dh");
    check_obstacle(&run_with("obstacle", &dir, &args, &written));
    check_svg(&written.join("contact_obstacle_force.svg"));
    let _ = std::fs::remove_dir_all(&dir);
}
