//! The outputs of a comparison of laws, shared by `gic reproduce` and
//! `gic simulate`: the jobs (scenario, model, law) and their two runs, one
//! CSV per run, `table.md`, `summary.json` and the SVG panels per
//! (scenario, model).

use crate::args::Law;
use crate::failure::Failure;
use crate::format::{self, RunSummary};
use crate::metrics::{self, Point};
use crate::outdir::Staging;
use crate::plot::{self, Legend, Panel, Series, Style};

/// One (scenario, model, controller) combination.
pub struct Job {
    /// Scenario name (table heading and file-name prefix).
    pub scenario: String,
    /// Robot model's name ([`Model::name`](crate::args::Model::name), or another robot's, e.g. `panda`).
    pub model: String,
    /// Control law.
    pub controller: Law,
    /// Whether the target moves (tracking): the xyz legend goes lower right.
    pub moving: bool,
}

/// The two runs of a combination.
pub struct Outcome {
    /// What ran.
    pub job: Job,
    /// Torque held over the hold period.
    pub held: Result<Vec<Point>, String>,
    /// Continuous control, for the Lyapunov residual.
    pub continuous: Result<Vec<Point>, String>,
}

/// A title's note naming the runs that failed and so are not drawn
/// (empty if none did): a plot without their curves says why.
fn failed_note(outcomes: &[&Outcome]) -> String {
    let failed: Vec<&str> = outcomes
        .iter()
        .filter(|o| o.held.is_err())
        .map(|o| format::controller_label(o.job.controller))
        .collect();
    if failed.is_empty() {
        String::new()
    } else {
        format!(" ({} failed: not drawn, see table.md)", failed.join(", "))
    }
}

fn xyz_panels(scenario: &str, model: &str, outcomes: &[&Outcome]) -> Vec<Panel> {
    let moving = outcomes.iter().any(|o| o.job.moving);
    let axes = ["x", "y", "z"];
    (0..3)
        .map(|k| {
            let mut series = Vec::new();
            for o in outcomes {
                if let Ok(pts) = &o.held {
                    series.push(Series::line(
                        format::controller_label(o.job.controller),
                        Style::of_controller(o.job.controller),
                        pts.iter().map(|s| (s.t, s.p[k])).collect(),
                    ));
                }
            }
            if let Some(pts) = outcomes.iter().find_map(|o| o.held.as_ref().ok()) {
                series.push(Series::line(
                    "reference",
                    Style::Reference,
                    pts.iter().map(|s| (s.t, s.p_d[k])).collect(),
                ));
            }
            Panel {
                title: format!(
                    "{scenario}, {model}: {} of the flange{}",
                    axes[k],
                    failed_note(outcomes)
                ),
                x_label: "time t [s]".into(),
                y_label: format!("{} [m]", axes[k]),
                series,
                // Tracking curves rise to the goal: the lower right stays empty.
                legend: if moving {
                    Legend::LowerRight
                } else {
                    Legend::UpperRight
                },
                y_range: None,
            }
        })
        .collect()
}

fn error_panel(
    scenario: &str,
    model: &str,
    outcomes: &[&Outcome],
    what: &str,
    unit: &str,
    f: fn(&Point) -> f64,
) -> Panel {
    Panel {
        title: format!("{scenario}, {model}: {what}{}", failed_note(outcomes)),
        x_label: "time t [s]".into(),
        y_label: format!("{what} {unit}"),
        series: outcomes
            .iter()
            .filter_map(|o| {
                o.held.as_ref().ok().map(|pts| {
                    Series::line(
                        format::controller_label(o.job.controller),
                        Style::of_controller(o.job.controller),
                        pts.iter().map(|s| (s.t, f(s))).collect(),
                    )
                })
            })
            .collect(),
        legend: Legend::default(),
        y_range: None,
    }
}

/// Writes one CSV per held run, `table.md` (`header`, then the tables,
/// then `footer`), `summary.json` and three SVGs per (scenario, model)
/// into `out`. Returns the tables and `footer` (with a note listing failed
/// runs, if any) and one line per failed run.
pub fn write_outputs(
    out: &mut Staging,
    header: &str,
    outcomes: &[Outcome],
    footer: &str,
    lyapunov: &str,
) -> Result<(String, Vec<String>), Failure> {
    let mut failed = Vec::new();
    let mut summaries = Vec::new();
    for o in outcomes {
        let name = format!("{}_{}_{}", o.job.scenario, o.job.model, o.job.controller);
        let m = match &o.held {
            Ok(pts) => {
                crate::outdir::write(out, &format!("{name}.csv"), format::run_csv(pts).as_bytes())?;
                metrics::metrics(pts)
            }
            Err(e) => {
                failed.push(format!("{name}: the held-torque run failed: {e}"));
                metrics::metrics(&[])
            }
        };
        let residual = match &o.continuous {
            Ok(pts) => metrics::lyapunov_residual(pts),
            Err(e) => {
                failed.push(format!("{name}: the continuous-control run failed: {e}"));
                metrics::lyapunov_residual(&[])
            }
        };
        summaries.push(RunSummary {
            scenario: o.job.scenario.clone(),
            model: o.job.model.clone(),
            controller: o.job.controller,
            metrics: m,
            lyapunov_residual: residual,
        });
    }

    let mut table = format::markdown_tables_with(&summaries, lyapunov);
    table.push_str(footer);
    if !failed.is_empty() {
        table.push_str("Failed runs (their cells are NaN, null in summary.json):\n\n");
        for f in &failed {
            table.push_str(&format!("- {f}\n"));
        }
        table.push('\n');
    }
    let table_md = format!("{header}\n{table}");
    crate::outdir::write(out, "table.md", table_md.as_bytes())?;
    crate::outdir::write(
        out,
        "summary.json",
        format::summary_json(&summaries).as_bytes(),
    )?;

    let mut groups: Vec<(&str, &str)> = Vec::new();
    for o in outcomes {
        let key = (o.job.scenario.as_str(), o.job.model.as_str());
        if !groups.contains(&key) {
            groups.push(key);
        }
    }
    for (scenario, model) in groups {
        let group: Vec<&Outcome> = outcomes
            .iter()
            .filter(|o| o.job.scenario == scenario && o.job.model == model)
            .collect();
        let stem = format!("{scenario}_{model}");
        let path = out.path(&format!("{stem}_xyz.svg"));
        plot::write_svg(&path, &xyz_panels(scenario, model, &group), 1, (900, 280))
            .map_err(Failure::Io)?;
        let psi = error_panel(scenario, model, &group, "Ψ_SE(3)", "[–]", |s| s.psi_se3);
        let path = out.path(&format!("{stem}_psi_se3.svg"));
        plot::write_svg(&path, &[psi], 1, (900, 380)).map_err(Failure::Io)?;
        let rot = error_panel(scenario, model, &group, "rotation error", "[rad]", |s| {
            s.rotation_error
        });
        let path = out.path(&format!("{stem}_rotation_error.svg"));
        plot::write_svg(&path, &[rot], 1, (900, 380)).map_err(Failure::Io)?;
    }
    Ok((table, failed))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A plot whose runs failed names them in its title (issue 26: a UR10's
    /// tracking SVGs were empty with no word).
    #[test]
    fn failed_runs_are_named_on_their_plots() {
        let job = |controller| Job {
            scenario: "tracking".into(),
            model: "ur10".into(),
            controller,
            moving: true,
        };
        let point = Point {
            t: 0.0,
            q: vec![0.0; 6],
            tau: vec![0.0; 6],
            qd: vec![0.0; 6],
            p: [0.1, 0.2, 0.3],
            p_d: [0.1, 0.2, 0.3],
            psi_so3: 0.0,
            psi_se3: 0.0,
            rotation_error: 0.0,
            position_error: 0.0,
            lyapunov: 0.0,
            dissipated: 0.0,
        };
        let ok = Outcome {
            job: job(Law::Gic1),
            held: Ok(vec![point]),
            continuous: Err("x".into()),
        };
        let bad = |law| Outcome {
            job: job(law),
            held: Err("diverged".into()),
            continuous: Err("x".into()),
        };
        let (b2, b3) = (bad(Law::Gic2), bad(Law::Gic2Exact));
        for (group, note) in [
            (vec![&ok], None),
            (
                vec![&ok, &b2],
                Some(" (GIC-2 failed: not drawn, see table.md)"),
            ),
            (
                vec![&b2, &b3],
                Some(" (GIC-2, GIC-2* failed: not drawn, see table.md)"),
            ),
        ] {
            let mut titles: Vec<String> = xyz_panels("tracking", "ur10", &group)
                .into_iter()
                .map(|p| p.title)
                .collect();
            titles.push(error_panel("tracking", "ur10", &group, "Ψ", "[–]", |s| s.psi_se3).title);
            assert_eq!(titles.len(), 4);
            for t in titles {
                match note {
                    Some(n) => assert!(t.ends_with(n), "{t}"),
                    None => assert!(!t.contains("failed"), "{t}"),
                }
            }
        }
    }
}
