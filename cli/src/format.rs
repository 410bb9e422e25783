//! Text outputs: the Markdown table in the shape of the paper's Table I,
//! `summary.json` (through serde, one record per line), and the per-run CSV.

use super::args::{Law, Model};
use super::metrics::{Metrics, Point, Residual};
use serde::Serialize;
use std::fmt::Write;

/// Scenario names of `reproduce`, in table order.
pub const SCENARIOS: [&str; 2] = ["regulation", "tracking"];
/// Models of `reproduce`, in table order.
pub const MODELS: [Model; 2] = [Model::Ur5eSeo2024, Model::Ur5e];
/// Controllers, in table order.
pub const CONTROLLERS: [Law; 3] = Law::ALL;

/// Column header of a controller, as the paper writes it.
pub fn controller_label(law: Law) -> &'static str {
    match law {
        Law::Gic1 => "GIC-1",
        Law::Gic2 => "GIC-2",
        Law::Gic2Exact => "GIC-2*",
    }
}

/// The result of one (scenario, model, controller) combination.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    /// `"regulation"`, `"tracking"`, or a scenario file's name.
    pub scenario: String,
    /// The robot model's name ([`Model::name`], or another robot's, e.g.
    /// `panda`).
    pub model: String,
    /// The control law.
    pub controller: Law,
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
    (LYAPUNOV_PLAIN, |r| match r.lyapunov_residual.relative {
        Some(x) => sig4(x),
        None => format!(
            "n/a, V(0) = 0 (abs. {} J)",
            sig4(r.lyapunov_residual.absolute)
        ),
    }),
];

/// The Lyapunov row's label for the laws as they are: the residual of the
/// law's own `V` (the paper's).
pub const LYAPUNOV_PLAIN: &str = "Lyapunov residual (continuous)";

/// The Lyapunov row's label for laws wrapped in the safety layer: the
/// residual is of the layer's storage, not the paper's `V`.
pub const LYAPUNOV_SAFETY: &str =
    "Lyapunov residual of the safety layer's V_sat = ½ q̇ₑᵀ M q̇ₑ + cΦ + B (continuous)";

/// One Markdown table per (scenario, model), in the order the pairs first
/// appear in `runs`: rows as in the paper's Table I (plus convergence and
/// the Lyapunov residual), one column per controller in [`CONTROLLERS`] order.
/// The Lyapunov row is labelled `lyapunov` (which function the residual
/// is of: [`LYAPUNOV_PLAIN`], [`LYAPUNOV_SAFETY`]).
pub fn markdown_tables_with(runs: &[RunSummary], lyapunov: &str) -> String {
    let mut out = String::new();
    let mut groups: Vec<(&str, &str)> = Vec::new();
    for r in runs {
        if !groups.contains(&(r.scenario.as_str(), r.model.as_str())) {
            groups.push((r.scenario.as_str(), r.model.as_str()));
        }
    }
    for (scenario, model) in groups {
        let cols: Vec<&RunSummary> = CONTROLLERS
            .iter()
            .filter_map(|c| {
                runs.iter()
                    .find(|r| r.scenario == scenario && r.model == model && r.controller == *c)
            })
            .collect();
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
            let label = if label == LYAPUNOV_PLAIN {
                lyapunov
            } else {
                label
            };
            let _ = write!(out, "| {label} |");
            for c in &cols {
                let _ = write!(out, " {} |", value(c));
            }
            out.push('\n');
        }
        out.push('\n');
    }
    out
}

/// serde_json's formatter for the layout the hand-written writer used (and
/// `summary.json`'s consumers see): a top-level array with one record per
/// line (`[\n  {…},\n  {…}\n]`), `"key": value` pairs separated by `, `,
/// and numbers in Rust's shortest round-trip form (`{:?}`: `6.078e-5`, not
/// serde_json's `0.00006078`). Non-finite numbers are written as `null` by
/// serde_json itself.
#[derive(Debug, Default)]
pub struct RecordLines {
    depth: usize,
}

impl serde_json::ser::Formatter for RecordLines {
    fn begin_array<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.depth += 1;
        w.write_all(b"[")
    }
    fn end_array<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.depth -= 1;
        w.write_all(if self.depth == 0 { b"\n]" } else { b"]" })
    }
    fn begin_array_value<W: ?Sized + std::io::Write>(
        &mut self,
        w: &mut W,
        first: bool,
    ) -> std::io::Result<()> {
        match (self.depth, first) {
            (1, true) => w.write_all(b"\n  "),
            (1, false) => w.write_all(b",\n  "),
            (_, true) => Ok(()),
            (_, false) => w.write_all(b", "),
        }
    }
    fn begin_object<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.depth += 1;
        w.write_all(b"{")
    }
    fn end_object<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.depth -= 1;
        w.write_all(b"}")
    }
    fn begin_object_key<W: ?Sized + std::io::Write>(
        &mut self,
        w: &mut W,
        first: bool,
    ) -> std::io::Result<()> {
        if first {
            Ok(())
        } else {
            w.write_all(b", ")
        }
    }
    fn begin_object_value<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        w.write_all(b": ")
    }
    fn write_f64<W: ?Sized + std::io::Write>(
        &mut self,
        w: &mut W,
        value: f64,
    ) -> std::io::Result<()> {
        // Debug formatting round-trips and is valid JSON for finite values
        // (serde_json passes only those here).
        write!(w, "{value:?}")
    }
}

/// `value` as JSON in the [`RecordLines`] layout, with a final newline.
pub fn to_json_lines<T: Serialize + ?Sized>(value: &T) -> String {
    let mut buf = Vec::new();
    let mut ser = serde_json::Serializer::with_formatter(&mut buf, RecordLines::default());
    // Serializing plain records into memory cannot fail (no maps with
    // non-string keys, no I/O).
    if value.serialize(&mut ser).is_err() {
        return "null\n".into();
    }
    buf.push(b'\n');
    String::from_utf8(buf).unwrap_or_default()
}

/// One record of `summary.json`: exactly the keys of issue 5, in this order.
#[derive(Debug, Serialize)]
struct SummaryRecord<'a> {
    scenario: &'a str,
    model: &'a str,
    controller: &'a str,
    rms_x: f64,
    rms_y: f64,
    rms_z: f64,
    rms_psi_so3: f64,
    rms_psi_se3: f64,
    final_position_error: f64,
    final_rotation_error: f64,
    convergence_time: Option<f64>,
    lyapunov_residual: Option<f64>,
}

/// `summary.json`: an array of records with exactly the keys of issue 5.
/// Non-finite numbers (a diverged run) are written as `null`.
pub fn summary_json(runs: &[RunSummary]) -> String {
    let records: Vec<SummaryRecord<'_>> = runs
        .iter()
        .map(|r| {
            let m = &r.metrics;
            SummaryRecord {
                scenario: &r.scenario,
                model: &r.model,
                controller: r.controller.name(),
                rms_x: m.rms_x,
                rms_y: m.rms_y,
                rms_z: m.rms_z,
                rms_psi_so3: m.rms_psi_so3,
                rms_psi_se3: m.rms_psi_se3,
                final_position_error: m.final_position_error,
                final_rotation_error: m.final_rotation_error,
                convergence_time: m.convergence_time,
                lyapunov_residual: r.lyapunov_residual.relative,
            }
        })
        .collect();
    to_json_lines(&records)
}

/// Header of the per-run CSV of a six-joint arm, as it always was
/// ([`csv_header`] must give it).
#[cfg(test)]
pub const CSV_HEADER: &str = "t,q1,q2,q3,q4,q5,q6,x,y,z,x_d,y_d,z_d,rotation_error,psi_so3,psi_se3,V,tau1,tau2,tau3,tau4,tau5,tau6,qd1,qd2,qd3,qd4,qd5,qd6";

/// Header of the per-run CSV of an arm of `joints` joints.
pub fn csv_header(joints: usize) -> String {
    let q: Vec<String> = (1..=joints).map(|j| format!("q{j}")).collect();
    let tau: Vec<String> = (1..=joints).map(|j| format!("tau{j}")).collect();
    let qd: Vec<String> = (1..=joints).map(|j| format!("qd{j}")).collect();
    format!(
        "t,{},x,y,z,x_d,y_d,z_d,rotation_error,psi_so3,psi_se3,V,{},{}",
        q.join(","),
        tau.join(","),
        qd.join(",")
    )
}

/// Per-run CSV: time [s], joints [rad], position and desired position [m],
/// rotation error angle [rad], both error functions, the Lyapunov function
/// [J], the commanded torques `tau1…` [N·m] and the joint velocities
/// `qd1…` [rad/s].
pub fn run_csv(points: &[Point]) -> String {
    let mut out = String::with_capacity(points.len() * 400);
    out.push_str(&csv_header(points.first().map_or(6, |p| p.q.len())));
    out.push('\n');
    for s in points {
        let mut cells: Vec<f64> = Vec::with_capacity(11 + 2 * s.q.len());
        cells.push(s.t);
        cells.extend_from_slice(&s.q);
        cells.extend_from_slice(&s.p);
        cells.extend_from_slice(&s.p_d);
        cells.extend_from_slice(&[s.rotation_error, s.psi_so3, s.psi_se3, s.lyapunov]);
        cells.extend_from_slice(&s.tau);
        cells.extend_from_slice(&s.qd);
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

    fn summary(scenario: &str, controller: Law, conv: Option<f64>) -> RunSummary {
        RunSummary {
            scenario: scenario.into(),
            model: Model::Ur5e.name().into(),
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
            summary("regulation", Law::Gic1, Some(1.5)),
            summary("regulation", Law::Gic2, None),
            summary("regulation", Law::Gic2Exact, Some(0.25)),
        ];
        let t = markdown_tables_with(&runs, LYAPUNOV_PLAIN);
        // Under the safety layer the row names the layer's function instead.
        let safe = markdown_tables_with(&runs, LYAPUNOV_SAFETY);
        assert_eq!(safe, t.replace(LYAPUNOV_PLAIN, LYAPUNOV_SAFETY));
        assert!(t.contains(&format!("| {LYAPUNOV_PLAIN} |")), "{t}");
        assert!(
            !safe.contains(LYAPUNOV_PLAIN) && safe.contains("V_sat"),
            "{safe}"
        );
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
            summary("regulation", Law::Gic1, None),
            summary("tracking", Law::Gic2, Some(2.0)),
        ]);
        assert!(j.contains("\"convergence_time\": null"));
        assert!(j.contains("\"convergence_time\": 2.0"));
        assert!(j.contains("\"rms_z\": null"));
        assert!(j.contains("\"rms_y\": 1e-7"));
        assert!(j.contains("\"lyapunov_residual\": 0.5}"));
        assert!(j.contains("\"lyapunov_residual\": null}"));
        assert_eq!(j.matches("\"scenario\"").count(), 2);
        // The layout of the hand-written writer it replaced, byte for byte.
        let line = j.lines().nth(1).unwrap();
        assert_eq!(
            line,
            "  {\"scenario\": \"regulation\", \"model\": \"ur5e\", \"controller\": \"gic1\", \"rms_x\": 0.125, \
             \"rms_y\": 1e-7, \"rms_z\": null, \"rms_psi_so3\": 2.5, \"rms_psi_se3\": 12345.6, \
             \"final_position_error\": 0.0, \"final_rotation_error\": 3e-12, \"convergence_time\": null, \
             \"lyapunov_residual\": 0.5},"
        );
        assert!(j.starts_with("[\n  {") && j.ends_with("}\n]\n"), "{j}");
        assert_eq!(summary_json(&[]), "[\n]\n");
        // Rust's shortest form where serde_json's own would differ.
        assert_eq!(
            to_json_lines(&[6.078407033754995e-5]),
            "[\n  6.078407033754995e-5\n]\n"
        );
    }

    #[test]
    fn csv_rows_have_header_width() {
        let p = Point {
            t: 0.01,
            q: vec![1.0; 6],
            tau: vec![2.0; 6],
            qd: vec![3.0; 6],
            p: [0.1, 0.2, 0.3],
            p_d: [0.0; 3],
            psi_so3: 1.0,
            psi_se3: 2.0,
            rotation_error: 0.5,
            position_error: 0.3,
            lyapunov: 7.0,
            dissipated: 0.0,
        };
        let c = run_csv(&[p.clone(), p.clone()]);
        let width = CSV_HEADER.split(',').count();
        assert_eq!(width, 29);
        assert_eq!(c.lines().next(), Some(CSV_HEADER));
        for line in c.lines() {
            assert_eq!(line.split(',').count(), width);
        }
        assert_eq!(c.lines().count(), 3);
        assert!(c.lines().nth(1).unwrap().starts_with("0.01,1.0,"));
        // Seven joints: seven q and seven τ columns.
        let p7 = Point {
            q: vec![1.0; 7],
            tau: vec![2.0; 7],
            qd: vec![3.0; 7],
            ..p
        };
        let c = run_csv(&[p7]);
        let header = c.lines().next().unwrap();
        assert_eq!(header, csv_header(7));
        assert!(header.contains(",q7,x,") && header.contains(",tau6,tau7,qd1,"));
        assert!(header.ends_with(",qd7"));
        assert_eq!(c.lines().nth(1).unwrap().split(',').count(), 32);
    }
}
