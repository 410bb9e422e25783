//! Text outputs: the Markdown table in the shape of the paper's Table I, the
//! hand-written `summary.json`, and the per-run CSV.

use super::metrics::{Metrics, Point, Residual};
use std::fmt::Write;

/// Scenario names, in table order.
pub const SCENARIOS: [&str; 2] = ["regulation", "tracking"];
/// Model names, in table order.
pub const MODELS: [&str; 2] = ["ur5e-seo2024", "ur5e"];
/// Controller names, in table order.
pub const CONTROLLERS: [&str; 3] = ["gic1", "gic2", "gic2-exact"];

/// Column header of a controller, as the paper writes it.
pub fn controller_label(name: &str) -> &'static str {
    match name {
        "gic1" => "GIC-1",
        "gic2" => "GIC-2",
        _ => "GIC-2*",
    }
}

/// The result of one (scenario, model, controller) combination.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    /// `"regulation"` or `"tracking"`.
    pub scenario: &'static str,
    /// `"ur5e-seo2024"` or `"ur5e"`.
    pub model: &'static str,
    /// `"gic1"`, `"gic2"` or `"gic2-exact"`.
    pub controller: &'static str,
    /// Metrics of the sampled-control run.
    pub metrics: Metrics,
    /// Lyapunov residual of the companion continuous-control run.
    pub lyapunov_residual: Residual,
}

/// Four significant digits, fixed notation in [1e-3, 1e4), scientific otherwise.
pub fn sig4(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    let a = x.abs();
    if a == 0.0 {
        "0".into()
    } else if (1e-3..1e4).contains(&a) {
        let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.3e}")
    }
}

/// Table rows: label and accessor.
type Row = (&'static str, fn(&RunSummary) -> String);

const ROWS: [Row; 9] = [
    ("RMS(x − x_d) [m]", |r| sig4(r.metrics.rms_x)),
    ("RMS(y − y_d) [m]", |r| sig4(r.metrics.rms_y)),
    ("RMS(z − z_d) [m]", |r| sig4(r.metrics.rms_z)),
    ("RMS(Ψ_SO(3))", |r| sig4(r.metrics.rms_psi_so3)),
    ("RMS(Ψ_SE(3))", |r| sig4(r.metrics.rms_psi_se3)),
    ("final ‖p − p_d‖ [m]", |r| {
        sig4(r.metrics.final_position_error)
    }),
    ("final rotation error [rad]", |r| {
        sig4(r.metrics.final_rotation_error)
    }),
    ("convergence time [s]", |r| {
        match r.metrics.convergence_time {
            Some(t) => format!("{t:.2}"),
            None => "never".into(),
        }
    }),
    ("Lyapunov residual (continuous)", |r| {
        match r.lyapunov_residual.relative {
            Some(x) => sig4(x),
            None => format!(
                "n/a, V(0) = 0 (abs. {} J)",
                sig4(r.lyapunov_residual.absolute)
            ),
        }
    }),
];

/// One Markdown table per (scenario, model): rows as in the paper's Table I
/// (plus convergence and the Lyapunov residual), one column per controller.
/// Combinations absent from `runs` are skipped.
pub fn markdown_tables(runs: &[RunSummary]) -> String {
    let mut out = String::new();
    for scenario in SCENARIOS {
        for model in MODELS {
            let cols: Vec<&RunSummary> = CONTROLLERS
                .iter()
                .filter_map(|c| {
                    runs.iter()
                        .find(|r| r.scenario == scenario && r.model == model && r.controller == *c)
                })
                .collect();
            if cols.is_empty() {
                continue;
            }
            let _ = writeln!(out, "### {scenario}, model {model}\n");
            out.push_str("| RMS values |");
            for c in &cols {
                let _ = write!(out, " {} |", controller_label(c.controller));
            }
            out.push_str("\n|---|");
            for _ in &cols {
                out.push_str("---:|");
            }
            out.push('\n');
            for (label, value) in ROWS {
                let _ = write!(out, "| {label} |");
                for c in &cols {
                    let _ = write!(out, " {} |", value(c));
                }
                out.push('\n');
            }
            out.push('\n');
        }
    }
    out
}

/// A JSON number; `null` for a non-finite value.
pub fn json_number(x: f64) -> String {
    if x.is_finite() {
        // Debug formatting round-trips and is valid JSON for finite values.
        format!("{x:?}")
    } else {
        "null".into()
    }
}

/// A JSON string literal, escaped.
pub fn json_string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for ch in s.chars() {
        match ch {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// `summary.json`: an array of records with exactly the keys of issue 5.
/// Non-finite numbers (a diverged run) are written as `null`.
pub fn summary_json(runs: &[RunSummary]) -> String {
    let mut out = String::from("[\n");
    for (i, r) in runs.iter().enumerate() {
        let m = &r.metrics;
        let fields: [(&str, String); 12] = [
            ("scenario", json_string(r.scenario)),
            ("model", json_string(r.model)),
            ("controller", json_string(r.controller)),
            ("rms_x", json_number(m.rms_x)),
            ("rms_y", json_number(m.rms_y)),
            ("rms_z", json_number(m.rms_z)),
            ("rms_psi_so3", json_number(m.rms_psi_so3)),
            ("rms_psi_se3", json_number(m.rms_psi_se3)),
            ("final_position_error", json_number(m.final_position_error)),
            ("final_rotation_error", json_number(m.final_rotation_error)),
            (
                "convergence_time",
                m.convergence_time.map_or("null".into(), json_number),
            ),
            (
                "lyapunov_residual",
                r.lyapunov_residual
                    .relative
                    .map_or("null".into(), json_number),
            ),
        ];
        out.push_str("  {");
        for (j, (k, v)) in fields.iter().enumerate() {
            let sep = if j == 0 { "" } else { ", " };
            let _ = write!(out, "{sep}{}: {v}", json_string(k));
        }
        out.push('}');
        out.push_str(if i + 1 < runs.len() { ",\n" } else { "\n" });
    }
    out.push_str("]\n");
    out
}

/// Header of the per-run CSV.
pub const CSV_HEADER: &str = "t,q1,q2,q3,q4,q5,q6,x,y,z,x_d,y_d,z_d,rotation_error,psi_so3,psi_se3,V,tau1,tau2,tau3,tau4,tau5,tau6";

/// Per-run CSV: time, joints, position and desired position, rotation error
/// angle, both error functions, the Lyapunov function and the torques.
pub fn run_csv(points: &[Point]) -> String {
    let mut out = String::with_capacity(points.len() * 400);
    out.push_str(CSV_HEADER);
    out.push('\n');
    for s in points {
        let mut cells: Vec<f64> = Vec::with_capacity(23);
        cells.push(s.t);
        cells.extend_from_slice(&s.q);
        cells.extend_from_slice(&s.p);
        cells.extend_from_slice(&s.p_d);
        cells.extend_from_slice(&[s.rotation_error, s.psi_so3, s.psi_se3, s.lyapunov]);
        cells.extend_from_slice(&s.tau);
        for (i, c) in cells.iter().enumerate() {
            if i > 0 {
                out.push(',');
            }
            let _ = write!(out, "{c:?}");
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn summary(scenario: &'static str, controller: &'static str, conv: Option<f64>) -> RunSummary {
        RunSummary {
            scenario,
            model: "ur5e",
            controller,
            metrics: Metrics {
                rms_x: 0.125,
                rms_y: 1e-7,
                rms_z: f64::NAN,
                rms_psi_so3: 2.5,
                rms_psi_se3: 12345.6,
                final_position_error: 0.0,
                final_rotation_error: 3e-12,
                convergence_time: conv,
            },
            lyapunov_residual: Residual {
                absolute: 2.0,
                relative: if scenario == "tracking" {
                    None
                } else {
                    Some(0.5)
                },
            },
        }
    }

    #[test]
    fn sig4_formats() {
        assert_eq!(sig4(0.125), "0.1250");
        assert_eq!(sig4(4.56789), "4.568");
        assert_eq!(sig4(-12.3456), "-12.35");
        assert_eq!(sig4(0.0012345), "0.001234");
        assert_eq!(sig4(1e-7), "1.000e-7");
        assert_eq!(sig4(12345.6), "1.235e4");
        assert_eq!(sig4(0.0), "0");
    }

    #[test]
    fn tables_have_paper_rows_and_controller_columns() {
        let runs = [
            summary("regulation", "gic1", Some(1.5)),
            summary("regulation", "gic2", None),
            summary("regulation", "gic2-exact", Some(0.25)),
        ];
        let t = markdown_tables(&runs);
        assert!(t.starts_with("### regulation, model ur5e\n"));
        assert!(t.contains("| RMS values | GIC-1 | GIC-2 | GIC-2* |"));
        assert!(t.contains("| RMS(x − x_d) [m] | 0.1250 | 0.1250 | 0.1250 |"));
        assert!(t.contains("| convergence time [s] | 1.50 | never | 0.25 |"));
        assert!(!t.contains("tracking"));
        assert_eq!(t.lines().filter(|l| l.starts_with('|')).count(), 11);
    }

    #[test]
    fn json_has_exact_keys_and_nulls() {
        let j = summary_json(&[
            summary("regulation", "gic1", None),
            summary("tracking", "gic2", Some(2.0)),
        ]);
        assert!(j.contains("\"convergence_time\": null"));
        assert!(j.contains("\"convergence_time\": 2.0"));
        assert!(j.contains("\"rms_z\": null"));
        assert!(j.contains("\"rms_y\": 1e-7"));
        assert!(j.contains("\"lyapunov_residual\": 0.5}"));
        assert!(j.contains("\"lyapunov_residual\": null}"));
        assert_eq!(j.matches("\"scenario\"").count(), 2);
        assert_eq!(json_string("a\"b\\c\n"), "\"a\\\"b\\\\c\\u000a\"");
    }

    #[test]
    fn csv_rows_have_header_width() {
        let p = Point {
            t: 0.01,
            q: [1.0; 6],
            tau: [2.0; 6],
            p: [0.1, 0.2, 0.3],
            p_d: [0.0; 3],
            psi_so3: 1.0,
            psi_se3: 2.0,
            rotation_error: 0.5,
            position_error: 0.3,
            lyapunov: 7.0,
            dissipated: 0.0,
        };
        let c = run_csv(&[p, p]);
        let width = CSV_HEADER.split(',').count();
        assert_eq!(width, 23);
        for line in c.lines() {
            assert_eq!(line.split(',').count(), width);
        }
        assert_eq!(c.lines().count(), 3);
        assert!(c.lines().nth(1).unwrap().starts_with("0.01,1.0,"));
    }
}
