//! `gic sweep`: convergence time against the initial rotation error.

use super::args::SweepOpts;
use super::format::{controller_label, CONTROLLERS};
use super::metrics::{convergence_time, POS_TOL, ROT_TOL};
use super::outdir::Staging;
use super::plot::{self, Legend, Panel, Series, Style};
use super::runs;
use super::sweep_stats::{self, SweepCase};
use super::Failure;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use std::fmt::Write;
use std::io::IsTerminal;
use std::time::Instant;

struct Row {
    case: SweepCase,
    controller: &'static str,
    /// (convergence time, rotation-only convergence time).
    result: Result<(Option<f64>, Option<f64>), String>,
}

/// Runs the sweep; returns the printed summary.
pub fn run(opts: &SweepOpts) -> Result<String, Failure> {
    let start = Instant::now();
    let mut out = Staging::new(&opts.out).map_err(Failure::Usage)?;
    let cfg = runs::config(
        &opts.sim,
        Some(opts.sim.period),
        opts.duration,
        runs::SAMPLE_PERIOD,
    );
    let header = format!(
        "gic sweep: {} initial rotation errors θ₀ in (0, π) about random axes (seed {}), model {}, \
         target position of the paper, {} s per run\n{}\n",
        opts.n,
        opts.seed,
        opts.model,
        opts.duration,
        runs::describe(&opts.sim)
    );
    print!("{header}");
    let controllers: Vec<_> = CONTROLLERS
        .iter()
        .map(|c| runs::controller(c).map(|k| (*c, k)))
        .collect::<Result<_, _>>()
        .map_err(Failure::Run)?;
    let cases = sweep_stats::cases(opts.n, opts.seed);
    let jobs: Vec<(SweepCase, usize)> = cases
        .iter()
        .flat_map(|c| (0..controllers.len()).map(move |k| (*c, k)))
        .collect();
    let bar = if std::io::stderr().is_terminal() {
        let b = ProgressBar::new(jobs.len() as u64);
        if let Ok(style) = ProgressStyle::with_template(
            "{bar:40} {pos}/{len} runs, {elapsed} elapsed, ~{eta} left",
        ) {
            b.set_style(style);
        }
        b
    } else {
        ProgressBar::hidden()
    };
    let model = opts.model.as_str();
    let arm = runs::arm(model);
    let rows: Vec<Row> = jobs
        .par_iter()
        .map(|(case, k)| {
            let (name, ctrl) = &controllers[*k];
            let traj = runs::regulation_to(&arm, case.theta0, case.axis);
            let result = runs::run(model, ctrl, traj.as_ref(), &cfg).map(|pts| {
                (
                    convergence_time(&pts, ROT_TOL, POS_TOL),
                    convergence_time(&pts, ROT_TOL, f64::INFINITY),
                )
            });
            bar.inc(1);
            Row {
                case: *case,
                controller: name,
                result,
            }
        })
        .collect();
    bar.finish_and_clear();

    let mut csv = String::from(
        "index,theta0,axis_x,axis_y,axis_z,controller,convergence_time,rotation_convergence_time,status\n",
    );
    let show = |t: Option<f64>| t.map_or(String::new(), |t| format!("{t:?}"));
    for r in &rows {
        let (full, rot, status) = match &r.result {
            Ok((full, rot)) => (
                show(*full),
                show(*rot),
                if full.is_some() {
                    "converged"
                } else {
                    "not converged"
                }
                .to_string(),
            ),
            Err(e) => (
                String::new(),
                String::new(),
                format!("failed: {}", e.replace(',', ";")),
            ),
        };
        let a = r.case.axis;
        let _ = writeln!(
            csv,
            "{},{:?},{:?},{:?},{:?},{},{full},{rot},{status}",
            r.case.index, r.case.theta0, a[0], a[1], a[2], r.controller
        );
    }
    super::write(&mut out, "sweep.csv", csv.as_bytes())?;

    // (controller, θ₀, time) for either criterion; a failed run counts as never.
    let pick = |rot: bool| -> Vec<(&str, f64, Option<f64>)> {
        rows.iter()
            .map(|r| {
                let t = r
                    .result
                    .as_ref()
                    .ok()
                    .and_then(|(f, o)| if rot { *o } else { *f });
                (r.controller, r.case.theta0, t)
            })
            .collect()
    };
    let panel = |rot: bool| {
        let data = pick(rot);
        let series = CONTROLLERS
            .iter()
            .map(|c| {
                // Break the curve where a run did not converge within the duration.
                let mut segments = vec![Vec::new()];
                for (_, th, t) in data.iter().filter(|d| d.0 == *c) {
                    match t {
                        Some(t) => segments.last_mut().map_or((), |s| s.push((*th, *t))),
                        None => segments.push(Vec::new()),
                    }
                }
                segments.retain(|s| !s.is_empty());
                Series {
                    label: controller_label(c).into(),
                    style: Style::of_controller(c),
                    segments,
                }
            })
            .collect();
        Panel {
            title: if rot {
                format!(
                    "Rotation alone (error < {ROT_TOL} rad from then on), {model}, N = {}",
                    opts.n
                )
            } else {
                format!(
                    "Rotation < {ROT_TOL} rad and position < {} mm from then on, {model}, N = {}",
                    POS_TOL * 1e3,
                    opts.n
                )
            },
            x_label: "initial rotation error θ₀ [rad]".into(),
            y_label: "convergence time [s]".into(),
            series,
            legend: Legend::UpperLeft,
            y_range: None,
        }
    };
    let path = out.path("sweep.svg");
    plot::write_svg(&path, &[panel(false), panel(true)], 1, (900, 420)).map_err(Failure::Io)?;

    let failed = rows.iter().filter(|r| r.result.is_err()).count();
    let mut summary = format!(
        "Convergence time (rotation error < {ROT_TOL} rad and position error < {} mm from then on):\n\n",
        POS_TOL * 1e3
    );
    summary.push_str(&sweep_stats::summary_table(
        &CONTROLLERS,
        &pick(false),
        opts.duration,
    ));
    let _ = writeln!(
        summary,
        "\nRotation alone (rotation error < {ROT_TOL} rad from then on):\n"
    );
    summary.push_str(&sweep_stats::summary_table(
        &CONTROLLERS,
        &pick(true),
        opts.duration,
    ));
    let _ = writeln!(
        summary,
        "\n'never' = not within {} s.{}",
        opts.duration,
        if failed > 0 {
            format!(
                " {failed} runs stopped with a simulation error (see sweep.csv), counted as never."
            )
        } else {
            String::new()
        }
    );
    super::write(
        &mut out,
        "sweep_summary.md",
        format!("{header}\n{summary}").as_bytes(),
    )?;
    let files = out.commit().map_err(Failure::Io)?;
    print!("\n{summary}");
    println!(
        "wrote {} files to {} in {:.1} s",
        files.len(),
        opts.out.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(summary)
}
