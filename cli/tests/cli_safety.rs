//! `gic safety`: at UR's 500 Hz with the UR5e limits, every run wrapped in
//! the safety layer completes with every commanded torque within the limits
//! (the wrist crossing included), while the plain laws exceed them (GIC-2
//! regulation: 4.9× on wrist 1 at t = 0, measured) and the plain wrist
//! crossing fails; the outputs are complete and the command-line contract
//! holds (help, exit 2 on a bad flag).

use serde_json::Value;
use std::collections::BTreeSet;
use std::path::PathBuf;
use std::process::{Command, Output};
use std::time::Instant;

const CASES: [&str; 3] = ["regulation", "tracking", "wrist-crossing"];
const CONTROLLERS: [(&str, &str); 3] = [
    ("gic1", "GIC-1"),
    ("gic2", "GIC-2"),
    ("gic2-exact", "GIC-2*"),
];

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

fn cells(line: &str) -> Vec<String> {
    line.trim_matches('|')
        .split('|')
        .map(|c| c.trim().to_string())
        .collect()
}

/// The table rows of one case: `(controller label, law) → cells`.
fn case_rows(md: &str, case: &str) -> Vec<Vec<String>> {
    let heading = match case {
        "regulation" => "### regulation",
        "tracking" => "### tracking",
        _ => "### wrist crossing",
    };
    let start = md
        .find(heading)
        .unwrap_or_else(|| panic!("no {heading}\n{md}"));
    md[start..]
        .lines()
        .skip(1)
        .skip_while(|l| !l.starts_with('|'))
        .take_while(|l| l.starts_with('|'))
        .skip(2) // header and alignment rows
        .map(cells)
        .collect()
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

#[test]
fn safe_runs_stay_within_the_limits_and_plain_runs_do_not() {
    let dir = scratch("run");
    let start = Instant::now();
    let out = gic(&["safety", "--out", dir.to_str().unwrap()]);
    let elapsed = start.elapsed().as_secs_f64();
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    // Measured ~1 s on 2 cores; the brief allows 1–2 minutes.
    assert!(elapsed < 120.0, "took {elapsed} s");

    // The table: saved, and printed.
    let md = std::fs::read_to_string(dir.join("safety.md")).unwrap();
    let table = &md[md.find("### ").unwrap()..];
    assert!(stdout.contains(table), "the printed report holds the table");
    assert!(md.contains("rtol 1e-10, atol 1e-12"));
    assert!(md.contains("torque computed every 2 ms"));
    for case in CASES {
        let rows = case_rows(&md, case);
        assert_eq!(rows.len(), 6, "{case}: 3 controllers × plain/safe");
        for (_, label) in CONTROLLERS {
            for law in ["plain", "safe"] {
                let r = rows
                    .iter()
                    .find(|r| r[0] == label && r[1] == law)
                    .unwrap_or_else(|| panic!("{case}: no row {label} {law}"));
                assert_eq!(r.len(), 14, "{r:?}");
                if law == "safe" {
                    // Every safe run completes with every command within the limits.
                    assert_eq!(r[2], "completed", "{case} {label}: {r:?}");
                    let peak: f64 = r[3].parse().unwrap();
                    assert!(peak <= 1.0, "{case} {label} safe: peak τ/τ_max {peak}");
                    assert_eq!(r[13], format!("0/{}", r[12].split('/').nth(1).unwrap()));
                    let min_w: f64 = r[10].parse().unwrap();
                    assert!((0.0..=1.0).contains(&min_w), "{r:?}");
                } else {
                    assert_eq!(r[10], "–", "{r:?}");
                }
            }
        }
    }
    // The plain GIC-2 regulation asks 4.9× the wrist-1 limit at t = 0.
    let reg = case_rows(&md, "regulation");
    let plain_gic2 = reg
        .iter()
        .find(|r| r[0] == "GIC-2" && r[1] == "plain")
        .unwrap();
    let ratio: f64 = plain_gic2[3].parse().unwrap();
    assert!(ratio > 4.0 && ratio < 6.0, "{plain_gic2:?}");
    assert!(plain_gic2[4].starts_with("J4"), "{plain_gic2:?}");
    // The plain wrist crossing fails near t = 1 s; the layer's completes.
    for r in case_rows(&md, "wrist crossing") {
        if r[1] == "plain" {
            assert!(r[2].starts_with("**failed** at"), "{r:?}");
        } else {
            assert_eq!(r[2], "completed", "{r:?}");
        }
    }

    // safety.json: the same numbers.
    let text = std::fs::read_to_string(dir.join("safety.json")).unwrap();
    let json: Value = serde_json::from_str(&text).expect("safety.json is valid JSON");
    let all = json.as_array().expect("an array");
    assert_eq!(all.len(), 18);
    for case in CASES {
        for (c, _) in CONTROLLERS {
            let safe = record(all, case, c, "safe");
            assert_eq!(safe["completed"], true, "{safe}");
            assert!(num(safe, "peak_torque_ratio") <= 1.0, "{safe}");
            assert_eq!(safe["clamped_steps"], 0, "{safe}");
            assert!(num(safe, "min_damping_scale") > 0.0, "{safe}");
            let plain = record(all, case, c, "plain");
            assert!(plain["min_feedforward_weight"].is_null(), "{plain}");
            if case == "wrist-crossing" {
                // The plain law's command explodes as q5 crosses 0 (J_b⁻¹ in
                // the feed-forward): past the simulator's 1e5 N·m bound.
                assert_eq!(plain["completed"], false, "{plain}");
                assert!(plain["failure_kind"].is_string(), "{plain}");
                let t = num(plain, "failure_time");
                assert!((0.9..=1.1).contains(&t), "{plain}");
                assert!(num(plain, "peak_torque_ratio") > 1.0, "{plain}");
                // The layer's feed-forward weight fades to 0 at the crossing.
                assert_eq!(num(safe, "min_feedforward_weight"), 0.0, "{safe}");
                assert!(num(safe, "final_position_error") < 1e-2, "{safe}");
            }
        }
    }
    let plain_gic2 = record(all, "regulation", "gic2", "plain");
    assert!(num(plain_gic2, "peak_torque_ratio") > 1.0, "{plain_gic2}");
    assert_eq!(plain_gic2["peak_torque_joint"], 4, "{plain_gic2}");
    // Regulation needs no feed-forward: the layer keeps w = 1.
    for (c, _) in CONTROLLERS {
        let r = record(all, "regulation", c, "safe");
        assert_eq!(num(r, "min_feedforward_weight"), 1.0, "{r}");
    }

    // Every SVG written: non-empty, SVG, with labelled axes.
    let svgs: BTreeSet<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.ends_with(".svg"))
        .collect();
    let want: BTreeSet<String> = CASES
        .iter()
        .flat_map(|c| ["torque", "speed", "weights"].map(|k| format!("safety_{c}_{k}.svg")))
        .collect();
    assert_eq!(svgs, want);
    for name in &svgs {
        let svg = std::fs::read_to_string(dir.join(name)).unwrap();
        assert!(!svg.is_empty(), "{name}");
        assert!(
            svg.starts_with("<svg") || svg.starts_with("<?xml"),
            "{name}"
        );
        assert!(svg.trim_end().ends_with("</svg>"), "{name}");
        assert!(svg.contains("time t [s]"), "{name}");
        if name.ends_with("_torque.svg") {
            assert!(
                svg.contains("limit ±150 N·m") && svg.contains("limit ±28 N·m"),
                "{name}"
            );
        }
        if name.ends_with("_speed.svg") {
            assert!(svg.contains("limit ±π rad/s"), "{name}");
        }
    }
    let staging = std::fs::read_dir(&dir)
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
        assert!(text.contains("--out <DIR>"), "{text}");
    }
    let main = gic(&["--help"]);
    assert!(String::from_utf8_lossy(&main.stdout).contains("\n  safety "));

    let d = scratch("usage");
    for (args, needle) in [
        (vec!["safety", "--bogus"], "unknown option '--bogus'"),
        (
            vec!["safety", "--period", "0.001"],
            "unknown option '--period'",
        ),
        (vec!["safety", "--out"], "'--out' needs a value"),
        (vec!["safety", "extra"], "unexpected argument 'extra'"),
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
