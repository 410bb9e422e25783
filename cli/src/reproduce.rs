//! `gic reproduce`: the paper's comparison, on both models, with the exact
//! GIC-2 beside the published laws; and the outputs it shares with
//! `gic simulate` ([`write_outputs`]).

use super::args::{Law, Model, ReproduceOpts};
use super::format::{self, RunSummary, CONTROLLERS, MODELS, SCENARIOS};
use super::metrics::{self, Point};
use super::outdir::Staging;
use super::plot::{self, Legend, Panel, Series, Style};
use super::runs;
use super::so2;
use super::Failure;
use gic::sim::paper;
use rayon::prelude::*;
use std::time::Instant;

/// One (scenario, model, controller) combination.
pub struct Job {
    /// Scenario name (table heading and file-name prefix).
    pub scenario: String,
    /// Robot model.
    pub model: Model,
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

fn xyz_panels(scenario: &str, model: Model, outcomes: &[&Outcome]) -> Vec<Panel> {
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
                title: format!("{scenario}, {model}: {} of the flange", axes[k]),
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
    model: Model,
    outcomes: &[&Outcome],
    what: &str,
    unit: &str,
    f: fn(&Point) -> f64,
) -> Panel {
    Panel {
        title: format!("{scenario}, {model}: {what}"),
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

/// Writes one CSV per held run, `table.md` (`header`, then the tables),
/// `summary.json` and three SVGs per (scenario, model) into `out`. Returns
/// the tables (with a note listing failed runs, if any) and one line per
/// failed run.
pub fn write_outputs(
    out: &mut Staging,
    header: &str,
    outcomes: &[Outcome],
) -> Result<(String, Vec<String>), Failure> {
    let mut failed = Vec::new();
    let mut summaries = Vec::new();
    for o in outcomes {
        let name = format!("{}_{}_{}", o.job.scenario, o.job.model, o.job.controller);
        let m = match &o.held {
            Ok(pts) => {
                super::write(out, &format!("{name}.csv"), format::run_csv(pts).as_bytes())?;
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
            model: o.job.model,
            controller: o.job.controller,
            metrics: m,
            lyapunov_residual: residual,
        });
    }

    let mut table = format::markdown_tables(&summaries);
    if !failed.is_empty() {
        table.push_str("Failed runs (their cells are NaN, null in summary.json):\n\n");
        for f in &failed {
            table.push_str(&format!("- {f}\n"));
        }
        table.push('\n');
    }
    let table_md = format!("{header}\n{table}");
    super::write(out, "table.md", table_md.as_bytes())?;
    super::write(
        out,
        "summary.json",
        format::summary_json(&summaries).as_bytes(),
    )?;

    let mut groups: Vec<(&str, Model)> = Vec::new();
    for o in outcomes {
        if !groups.contains(&(o.job.scenario.as_str(), o.job.model)) {
            groups.push((o.job.scenario.as_str(), o.job.model));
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

/// Runs the reproduction; returns the Markdown table. Every output is
/// written even if a run fails; then the result is [`Failure::Runs`].
pub fn run(opts: &ReproduceOpts) -> Result<String, Failure> {
    let start = Instant::now();
    let out_dir = &opts.out.out;
    let mut out = Staging::new(out_dir).map_err(Failure::Usage)?;
    let s = &opts.sim;
    let held_cfg = runs::config(s, Some(s.period), paper::DURATION, runs::SAMPLE_PERIOD);
    let cont_cfg = runs::config(s, None, paper::DURATION, runs::SAMPLE_PERIOD);
    let header = format!(
        "gic reproduce: {} scenarios × {} models × {} controllers, {} s each\n{}\n\
         Lyapunov residual: companion run of each combination with continuous control (same integrator)\n",
        SCENARIOS.len(),
        MODELS.len(),
        CONTROLLERS.len(),
        paper::DURATION,
        runs::describe(s)
    );
    print!("{header}");

    let jobs: Vec<Job> = SCENARIOS
        .iter()
        .flat_map(|&scenario| {
            MODELS.iter().flat_map(move |&model| {
                CONTROLLERS.iter().map(move |&controller| Job {
                    scenario: scenario.to_string(),
                    model,
                    controller,
                    moving: scenario == "tracking",
                })
            })
        })
        .collect();
    // Each combination twice (held and continuous): 24 independent runs.
    let mut results: Vec<(usize, bool, Result<Vec<Point>, String>)> = jobs
        .iter()
        .enumerate()
        .flat_map(|(i, _)| [(i, true), (i, false)])
        .collect::<Vec<_>>()
        .into_par_iter()
        .map(|(i, held)| {
            let j = &jobs[i];
            let cfg = if held { &held_cfg } else { &cont_cfg };
            (
                i,
                held,
                runs::run_scenario(&j.scenario, j.model, j.controller, cfg),
            )
        })
        .collect();
    results.sort_by_key(|r| (r.0, !r.1));
    let mut outcomes = Vec::new();
    let mut it = results.into_iter();
    for job in jobs {
        let held = it
            .next()
            .map(|r| r.2)
            .unwrap_or_else(|| Err("missing".into()));
        let continuous = it
            .next()
            .map(|r| r.2)
            .unwrap_or_else(|| Err("missing".into()));
        outcomes.push(Outcome {
            job,
            held,
            continuous,
        });
    }

    let (table, failed) = write_outputs(&mut out, &header, &outcomes)?;
    let path = out.path("so2.svg");
    plot::write_svg(&path, &so2::panels(721), 2, (560, 400)).map_err(Failure::Io)?;

    let files = out.commit().map_err(Failure::Io)?;
    print!("\n{table}");
    println!(
        "wrote {} files to {} in {:.1} s",
        files.len(),
        out_dir.display(),
        start.elapsed().as_secs_f64()
    );
    super::check_runs(table, failed, 2 * outcomes.len(), out_dir)
}
