//! `gic reproduce`: the paper's comparison, on both UR5e models (or on the
//! Panda, or an arm from a URDF file: [`run_arm`]), with the exact GIC-2
//! beside the published laws, written as
//! [`comparison::write_outputs`](crate::comparison::write_outputs) writes
//! every comparison.

use crate::args::{ReproduceOpts, SimSettings};
use crate::arm_source::{self, Arm, ForArm};
use crate::comparison::{write_outputs, Job, Outcome};
use crate::failure::Failure;
use crate::format::{self, CONTROLLERS, MODELS, SCENARIOS};
use crate::metrics::Point;
use crate::outdir::Staging;
use crate::plot;
use crate::runs;
use crate::so2;
use gic::control::Posture;
use gic::nalgebra::SVector;
use gic::sim::{paper, simulate_arm, ArmController, ControllerWithPosture, Trajectory};
use rayon::prelude::*;
use std::path::PathBuf;
use std::time::Instant;

#[cfg(test)]
mod tests;

/// Runs every job twice (held torque, continuous control), in parallel,
/// and pairs the results with their jobs in order.
fn execute<F>(jobs: Vec<Job>, run: F) -> Vec<Outcome>
where
    F: Fn(&Job, bool) -> Result<Vec<Point>, String> + Sync,
{
    let mut results: Vec<(usize, bool, Result<Vec<Point>, String>)> = (0..jobs.len())
        .flat_map(|i| [(i, true), (i, false)])
        .collect::<Vec<_>>()
        .into_par_iter()
        .map(|(i, held)| (i, held, run(&jobs[i], held)))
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
    outcomes
}

/// The jobs of the paper's two cases on the named models.
fn paper_jobs(models: &[&str]) -> Vec<Job> {
    SCENARIOS
        .iter()
        .flat_map(|&scenario| {
            models.iter().flat_map(move |&model| {
                CONTROLLERS.iter().map(move |&controller| Job {
                    scenario: scenario.to_string(),
                    model: model.to_string(),
                    controller,
                    moving: scenario == "tracking",
                })
            })
        })
        .collect()
}

/// Runs the reproduction: on both UR5e models (the default, `--robot
/// ur5e`), or on the arm `--robot panda` / `--urdf` names
/// ([`arm_source`]); returns the Markdown table. Every output is written
/// even if a run fails; then the result is [`Failure::Runs`].
pub fn run(opts: &ReproduceOpts) -> Result<String, Failure> {
    match arm_source::source(&opts.arm)? {
        None => {
            arm_source::check_posture_options(opts)?;
            run_ur5e(opts)
        }
        Some(src) => arm_source::dispatch(&src, OnArm(opts))?,
    }
}

/// `gic reproduce` as a command generic in the joint count.
struct OnArm<'a>(&'a ReproduceOpts);

impl ForArm for OnArm<'_> {
    type Output = Result<String, Failure>;
    fn run<const N: usize>(self, arm: &Arm<N>) -> Self::Output {
        run_arm(arm, self.0)
    }
}

/// `gic reproduce` on both UR5e models (REFERENCE §5's start and target).
fn run_ur5e(opts: &ReproduceOpts) -> Result<String, Failure> {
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

    let names: Vec<&str> = MODELS.iter().map(|m| m.name()).collect();
    // Each combination twice (held and continuous): 24 independent runs.
    let outcomes = execute(paper_jobs(&names), |j, held| {
        let cfg = if held { &held_cfg } else { &cont_cfg };
        let model = MODELS
            .iter()
            .copied()
            .find(|m| m.name() == j.model)
            .ok_or_else(|| format!("unknown model {}", j.model))?;
        runs::run_scenario(&j.scenario, model, j.controller, cfg)
    });

    let (table, failed) = write_outputs(&mut out, &header, &outcomes, "", format::LYAPUNOV_PLAIN)?;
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
    crate::failure::check_runs(table, failed, 2 * outcomes.len(), out_dir)
}

/// `[a, b, c]` with four decimals.
fn list(v: &[f64]) -> String {
    let cells: Vec<String> = v.iter().map(|x| format!("{x:.4}")).collect();
    format!("[{}]", cells.join(", "))
}

/// The header of a run on another arm: what it is, where it starts, where
/// it goes, and the timing.
pub fn arm_header<const N: usize>(
    robot: &Arm<N>,
    settings: &SimSettings,
    posture: Option<&Posture<N>>,
) -> String {
    let p0 = robot.arm.forward_kinematics(&robot.case.q0);
    let null = arm_source::null_space_line(posture)
        .map(|l| format!("{l}\n"))
        .unwrap_or_default();
    format!(
        "gic reproduce: {} scenarios × robot {} ({N} joints, {}) × {} controllers, {} s each\n\
         start q0 = {} rad at rest (flange at {} m); target: position p_d = {} m, \
         rotation Rot((1,1,1)/√3, π − {}) · R0 (R0 = FK(q0).R, base-frame axis); tracking: the {} s cubic\n{}{}\n\
         Lyapunov residual: companion run of each combination with continuous control (same integrator)\n",
        SCENARIOS.len(),
        robot.name,
        robot.origin,
        CONTROLLERS.len(),
        paper::DURATION,
        list(robot.case.q0.as_slice()),
        list(p0.translation().as_slice()),
        list(robot.case.target_position.as_slice()),
        paper::ROTATION_EPSILON,
        paper::TRAJECTORY_DURATION,
        null,
        runs::describe(settings)
    )
}

/// The folder a robot's outputs go to: `<--out>/<robot name>` (so the UR5e
/// files in `<--out>` stay as they are).
pub fn arm_out_dir<const N: usize>(robot: &Arm<N>, opts: &ReproduceOpts) -> PathBuf {
    opts.out.out.join(&robot.name)
}

/// The paper's two cases on `robot` (its [`paper::Case`]) with the three
/// laws and the paper's gains: the same tables, `summary.json`, CSVs and
/// plots as for the UR5e, in [`arm_out_dir`], the model named after the
/// robot.
pub fn run_arm<const N: usize>(robot: &Arm<N>, opts: &ReproduceOpts) -> Result<String, Failure> {
    let start = Instant::now();
    let posture = arm_source::posture(opts, &robot.case.q0)?;
    let out_dir = arm_out_dir(robot, opts);
    let mut out = Staging::new(&out_dir).map_err(Failure::Usage)?;
    let header = arm_header(robot, &opts.sim, posture.as_ref());
    print!("{header}");
    let outcomes = arm_outcomes(robot, &opts.sim, posture.as_ref());
    let mut footer = if N > 6 {
        null_space_table(&robot.name, &outcomes, &robot.case.q0)
    } else {
        String::new()
    };
    if let Some((_, _, speed, effort)) = robot.arm.limit_arrays() {
        footer.push_str(&limits_table(&robot.name, &outcomes, &effort, &speed));
    }
    let (table, failed) = write_outputs(
        &mut out,
        &header,
        &outcomes,
        &footer,
        format::LYAPUNOV_PLAIN,
    )?;
    let files = out.commit().map_err(Failure::Io)?;
    print!("\n{table}");
    println!(
        "wrote {} files to {} in {:.1} s",
        files.len(),
        out_dir.display(),
        start.elapsed().as_secs_f64()
    );
    crate::failure::check_runs(table, failed, 2 * outcomes.len(), &out_dir)
}

/// The largest `|xᵢ|/limitᵢ` over the points and joints, with its joint
/// (1-based) and time; `None` without points.
fn peak_ratio(
    points: &[Point],
    value: fn(&Point) -> &[f64],
    limit: &[f64],
) -> Option<(f64, usize, f64)> {
    let mut best: Option<(f64, usize, f64)> = None;
    for p in points {
        for (j, (x, l)) in value(p).iter().zip(limit).enumerate() {
            let r = x.abs() / l;
            if best.is_none_or(|b| r > b.0) {
                best = Some((r, j + 1, p.t));
            }
        }
    }
    best
}

/// The peak commanded torque and joint speed of each held run over the
/// URDF's `<limit effort velocity>` (the plain laws are not limited; `gic
/// safety` shows what the safety layer makes of the same commands).
pub fn limits_table(robot: &str, outcomes: &[Outcome], effort: &[f64], speed: &[f64]) -> String {
    let mut out = format!(
        "### limits, robot {robot}\n\n\
         The plain laws are not limited: peak commanded |τᵢ|/τ_max,i and |q̇ᵢ|/q̇_max,i of each held run over the URDF's \
         <limit effort velocity> (joint, time); above 1 a real arm would clip or fault.\n\n| peak over the limit |"
    );
    for c in CONTROLLERS {
        out.push_str(&format!(" {} |", format::controller_label(c)));
    }
    out.push_str("\n|---|");
    for _ in CONTROLLERS {
        out.push_str("---:|");
    }
    out.push('\n');
    type Row<'a> = (&'a str, fn(&Point) -> &[f64], &'a [f64]);
    let rows: [Row<'_>; 2] = [
        ("τ/τ_max", |p| &p.tau, effort),
        ("q̇/q̇_max", |p| &p.qd, speed),
    ];
    for scenario in SCENARIOS {
        for (what, value, limit) in rows {
            out.push_str(&format!("| {scenario}: {what} |"));
            for c in CONTROLLERS {
                let cell = outcomes
                    .iter()
                    .find(|o| o.job.scenario == scenario && o.job.controller == c)
                    .and_then(|o| o.held.as_ref().ok())
                    .and_then(|pts| peak_ratio(pts, value, limit))
                    .map_or("n/a".into(), |(r, j, t)| {
                        format!("{} (joint {j}, t = {t:.2} s)", format::sig4(r))
                    });
                out.push_str(&format!(" {cell} |"));
            }
            out.push('\n');
        }
    }
    out.push('\n');
    out
}

/// The joint-space table of a redundant arm's runs: the final `‖q − q0‖`
/// (rad) of each held run (NaN for a failed run), and its largest value
/// along the run; `q0` is the start and, with a posture task, `q_n`.
pub fn null_space_table<const N: usize>(
    robot: &str,
    outcomes: &[Outcome],
    q0: &SVector<f64, N>,
) -> String {
    let distance = |p: &Point| -> f64 {
        p.q.iter()
            .zip(q0.iter())
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            .sqrt()
    };
    let mut out = format!("### joint space, robot {robot}\n\n| ‖q − q0‖ [rad] |");
    for c in CONTROLLERS {
        out.push_str(&format!(" {} |", format::controller_label(c)));
    }
    out.push_str("\n|---|");
    for _ in CONTROLLERS {
        out.push_str("---:|");
    }
    out.push('\n');
    for scenario in SCENARIOS {
        for (what, last) in [("final", true), ("largest", false)] {
            out.push_str(&format!("| {scenario}: {what} |"));
            for c in CONTROLLERS {
                let value = outcomes
                    .iter()
                    .find(|o| o.job.scenario == scenario && o.job.controller == c)
                    .and_then(|o| o.held.as_ref().ok())
                    .filter(|pts| !pts.is_empty())
                    .map(|pts| {
                        if last {
                            pts.last().map(distance).unwrap_or(f64::NAN)
                        } else {
                            pts.iter().map(distance).fold(0.0, f64::max)
                        }
                    })
                    .unwrap_or(f64::NAN);
                out.push_str(&format!(" {} |", format::sig4(value)));
            }
            out.push('\n');
        }
    }
    out.push('\n');
    out
}

/// The runs of [`run_arm`]: each (case, law) held and continuous; with
/// `posture`, each law runs as [`ControllerWithPosture`] (torque, Lyapunov
/// function and dissipation with the posture task), else as the plain
/// [`Controller`](gic::control::Controller).
pub fn arm_outcomes<const N: usize>(
    robot: &Arm<N>,
    settings: &SimSettings,
    posture: Option<&Posture<N>>,
) -> Vec<Outcome> {
    let held_cfg = runs::config(
        settings,
        Some(settings.period),
        paper::DURATION,
        runs::SAMPLE_PERIOD,
    );
    let cont_cfg = runs::config(settings, None, paper::DURATION, runs::SAMPLE_PERIOD);
    execute(paper_jobs(&[robot.name.as_str()]), |j, held| {
        let cfg = if held { &held_cfg } else { &cont_cfg };
        let plain = runs::controller(j.controller)?;
        let with_posture = posture.map(|p| ControllerWithPosture::new(plain, *p));
        let law: &dyn ArmController<N> = match &with_posture {
            Some(w) => w,
            None => &plain,
        };
        let case = &robot.case;
        let traj: Box<dyn Trajectory> = if j.moving {
            Box::new(case.tracking(&robot.arm))
        } else {
            Box::new(case.regulation(&robot.arm))
        };
        simulate_arm(
            &robot.arm,
            law,
            traj.as_ref(),
            &case.q0,
            &SVector::zeros(),
            cfg,
        )
        .map(|rec| runs::points(&rec))
        .map_err(|e| runs::sim_error(&e))
    })
}
