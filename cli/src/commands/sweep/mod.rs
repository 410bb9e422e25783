//! `gic sweep`: convergence time against the initial rotation error.

use crate::args::{Law, SweepOpts};
use crate::failure::Failure;
use crate::format::{controller_label, CONTROLLERS};
use crate::metrics::{convergence_time, POS_TOL, ROT_TOL};
use crate::outdir::Staging;
use crate::plot::{self, Legend, Panel, Series, Style};
use crate::runs;
use stats::{SweepCase, BINS};
mod stats;

use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use std::fmt::Write;
use std::io::IsTerminal;
use std::time::Instant;

/// (convergence time, rotation-only convergence time), or why the run failed.
type RunResult = Result<(Option<f64>, Option<f64>), String>;

struct Row {
    case: SweepCase,
    controller: Law,
    /// (convergence time, rotation-only convergence time).
    result: RunResult,
}

/// Runs the sweep; returns the printed summary.
pub fn run(opts: &SweepOpts) -> Result<String, Failure> {
    let start = Instant::now();
    let out_dir = &opts.out.out;
    let mut out = Staging::new(out_dir).map_err(Failure::Usage)?;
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
        .map(|c| runs::controller(*c).map(|k| (*c, k)))
        .collect::<Result<_, _>>()
        .map_err(Failure::Run)?;
    let cases = stats::cases(opts.n, opts.seed);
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
    let model = opts.model;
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
                controller: *name,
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
    crate::outdir::write(&mut out, "sweep.csv", csv.as_bytes())?;

    // (controller, θ₀, time) for either criterion; a failed run counts as never.
    let pick = |rot: bool| -> Vec<(Law, f64, Option<f64>)> {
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
    let criteria = [false, true].map(|rot| (rot, pick(rot)));
    let mut panels = Vec::new();
    for c in CONTROLLERS {
        for (rot, data) in &criteria {
            panels.push(sweep_panel(c, *rot, data, opts));
        }
    }
    let path = out.path("sweep.svg");
    plot::write_svg(&path, &panels, 2, (640, 380)).map_err(Failure::Io)?;

    let failed = rows.iter().filter(|r| r.result.is_err()).count();
    let mut summary = format!(
        "Convergence time (rotation error < {ROT_TOL} rad and position error < {} mm from then on):\n\n",
        POS_TOL * 1e3
    );
    summary.push_str(&stats::summary_table(
        &CONTROLLERS,
        &pick(false),
        opts.duration,
    ));
    let _ = writeln!(
        summary,
        "\nRotation alone (rotation error < {ROT_TOL} rad from then on):\n"
    );
    summary.push_str(&stats::summary_table(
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
    crate::outdir::write(
        &mut out,
        "sweep_summary.md",
        format!("{header}\n{summary}").as_bytes(),
    )?;
    let mut matched_failures = Vec::new();
    let mut matched_report = String::new();
    if opts.matched {
        let (report, failures) = matched_study(opts, &cases, &cfg, &rows)?;
        crate::outdir::write(
            &mut out,
            "sweep_matched.md",
            format!("{header}\n{report}").as_bytes(),
        )?;
        matched_report = report;
        matched_failures = failures;
    }
    let files = out.commit().map_err(Failure::Io)?;
    print!("\n{summary}");
    if opts.matched {
        print!("\n{matched_report}");
    }
    println!(
        "wrote {} files to {} in {:.1} s",
        files.len(),
        out_dir.display(),
        start.elapsed().as_secs_f64()
    );
    let total = rows.len() + if opts.matched { cases.len() } else { 0 };
    let failures: Vec<String> = rows
        .iter()
        .filter_map(|r| {
            r.result.as_ref().err().map(|e| {
                format!(
                    "sweep run {} (θ₀ = {:.4} rad, {}): {e}",
                    r.case.index, r.case.theta0, r.controller
                )
            })
        })
        .chain(matched_failures)
        .collect();
    crate::failure::check_runs(summary, failures, total, out_dir)
}

/// GIC-1 at the gains that give it GIC-2's static stiffness at the goal
/// (`match_lie_group` of GIC-2's `K_static`: with the paper's 100 I gains,
/// `blkdiag(100 I, 100 I)`, so `K_p = 100 I`, `K_R = 50 I`), same damping,
/// on the same cases; returns the Markdown comparison with the equal-gain
/// runs of `rows`, and one line per failed matched run.
fn matched_study(
    opts: &SweepOpts,
    cases: &[SweepCase],
    cfg: &gic::sim::SimConfig,
    rows: &[Row],
) -> Result<(String, Vec<String>), Failure> {
    use gic::control::{match_lie_group, Controller, Potential};
    let gic1 = runs::controller(Law::Gic1).map_err(Failure::Run)?;
    let gic2 = runs::controller(Law::Gic2).map_err(Failure::Run)?;
    let k_star = gic2.static_stiffness();
    let (kp, kr) = match_lie_group(&k_star).map_err(|e| Failure::Run(e.to_string()))?;
    let matched = Controller::new(Potential::lie_group(kp, kr), *gic1.kd())
        .map_err(|e| Failure::Run(format!("matched GIC-1: {e}")))?;
    let realized = matched.static_stiffness();
    let arm = runs::arm(opts.model);
    let results: Vec<(f64, RunResult)> = cases
        .par_iter()
        .map(|case| {
            let traj = runs::regulation_to(&arm, case.theta0, case.axis);
            let r = runs::run(opts.model, &matched, traj.as_ref(), cfg).map(|pts| {
                (
                    convergence_time(&pts, ROT_TOL, POS_TOL),
                    convergence_time(&pts, ROT_TOL, f64::INFINITY),
                )
            });
            (case.theta0, r)
        })
        .collect();
    let diag = |m: &gic::nalgebra::Matrix6<f64>| {
        (0..6)
            .map(|i| format!("{}", m[(i, i)]))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut md = format!(
        "Matched static stiffness: GIC-2's K_static at the goal is diag({}) (body frame, translation first); \
         GIC-1 at the paper's gains has diag({}). GIC-1 (matched) uses K_p = diag({}, {}, {}), K_R = diag({}, {}, {}) \
         (`match_lie_group`), K_d unchanged, realizing diag({}) (off-diagonal max {:e}).\n",
        diag(&k_star),
        diag(&gic1.static_stiffness()),
        kp[(0, 0)],
        kp[(1, 1)],
        kp[(2, 2)],
        kr[(0, 0)],
        kr[(1, 1)],
        kr[(2, 2)],
        diag(&realized),
        (realized - gic::nalgebra::Matrix6::from_diagonal(&realized.diagonal())).amax(),
    );
    let time = |law: Law, rot: bool, lo: f64, hi: f64| -> Vec<Option<f64>> {
        rows.iter()
            .filter(|r| r.controller == law && r.case.theta0 >= lo && r.case.theta0 < hi)
            .map(|r| {
                r.result
                    .as_ref()
                    .ok()
                    .and_then(|(f, o)| if rot { *o } else { *f })
            })
            .collect()
    };
    let matched_time = |rot: bool, lo: f64, hi: f64| -> Vec<Option<f64>> {
        results
            .iter()
            .filter(|(th, _)| *th >= lo && *th < hi)
            .map(|(_, r)| r.as_ref().ok().and_then(|(f, o)| if rot { *o } else { *f }))
            .collect()
    };
    let cell = |times: &[Option<f64>]| match stats::median_worst(times) {
        Some((m, w)) => format!(
            "{} / {} ({}/{})",
            stats::show(m),
            stats::show(w),
            times.iter().filter(|t| t.is_some()).count(),
            times.len()
        ),
        None => "–".into(),
    };
    for rot in [false, true] {
        let _ = writeln!(
            md,
            "\n{} — median / worst convergence time [s] (converged/runs within {} s):\n",
            if rot {
                format!("Rotation alone (rotation error < {ROT_TOL} rad from then on)")
            } else {
                format!(
                    "Rotation error < {ROT_TOL} rad and position error < {} mm from then on",
                    POS_TOL * 1e3
                )
            },
            opts.duration
        );
        md.push_str(
            "| θ₀ band [rad] | GIC-1 (paper gains) | GIC-1 (matched to GIC-2) | GIC-2 | GIC-2* |\n|---|---:|---:|---:|---:|\n",
        );
        for (lo, hi, name) in stats::BANDS {
            let _ = writeln!(
                md,
                "| {name} | {} | {} | {} | {} |",
                cell(&time(Law::Gic1, rot, lo, hi)),
                cell(&matched_time(rot, lo, hi)),
                cell(&time(Law::Gic2, rot, lo, hi)),
                cell(&time(Law::Gic2Exact, rot, lo, hi)),
            );
        }
    }
    let failures = results
        .iter()
        .zip(cases)
        .filter_map(|((_, r), case)| {
            r.as_ref().err().map(|e| {
                format!(
                    "sweep run {} (θ₀ = {:.4} rad, gic1 matched): {e}",
                    case.index, case.theta0
                )
            })
        })
        .collect();
    Ok((md, failures))
}

/// One panel of the sweep picture: every run of `law` as a point (θ₀,
/// convergence time; a run that never converged on the line at the
/// duration), and per θ₀ bin the median (a step) and the interquartile band.
fn sweep_panel(law: Law, rot: bool, data: &[(Law, f64, Option<f64>)], opts: &SweepOpts) -> Panel {
    let top = opts.duration;
    let mine: Vec<(f64, Option<f64>)> = data
        .iter()
        .filter(|d| d.0 == law)
        .map(|d| (d.1, d.2))
        .collect();
    let never = mine.iter().filter(|d| d.1.is_none()).count();
    let at = |t: Option<f64>| t.map_or(top, |t| t.min(top));
    let mut series = Vec::new();
    let mut medians = Vec::new();
    let mut labelled = false;
    for (lo, hi) in stats::bins() {
        let times: Vec<Option<f64>> = mine
            .iter()
            .filter(|(th, _)| *th >= lo && *th < hi)
            .map(|d| d.1)
            .collect();
        let Some([q1, median, q3]) = stats::quartiles(&times) else {
            continue;
        };
        series.push(Series::band(
            if labelled {
                ""
            } else {
                "interquartile range per bin"
            },
            Style::of_controller(law),
            vec![(lo, at(q1)), (hi, at(q1))],
            vec![(lo, at(q3)), (hi, at(q3))],
        ));
        labelled = true;
        medians.push(vec![(lo, at(median)), (hi, at(median))]);
    }
    series.push(Series::points(
        format!("runs (N = {}, {never} never converged)", mine.len()),
        Style::of_controller(law),
        mine.iter().map(|(th, t)| (*th, at(*t))).collect(),
    ));
    series.push(Series::broken(
        format!("median per bin ({BINS} bins)"),
        Style::Statistic,
        medians,
    ));
    series.push(Series::line(
        format!("never (within {top} s)"),
        Style::Limit,
        vec![(0.0, top), (std::f64::consts::PI, top)],
    ));
    let criterion = if rot {
        format!("rotation < {ROT_TOL} rad (alone)")
    } else {
        format!(
            "rotation < {ROT_TOL} rad and position < {} mm",
            POS_TOL * 1e3
        )
    };
    Panel {
        title: format!("{}, {}: {criterion}", controller_label(law), opts.model),
        x_label: "initial rotation error θ₀ [rad]".into(),
        y_label: "convergence time [s]".into(),
        series,
        legend: Legend::UpperLeft,
        // Room above the "never" line for the legend.
        y_range: Some((0.0, top * 1.5)),
    }
}
