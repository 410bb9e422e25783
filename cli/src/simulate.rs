//! `gic simulate SCENARIO.toml`: one scenario from a file, on each of its
//! robots with each of its controllers, written as `gic reproduce` writes
//! its runs ([`reproduce::write_outputs`]).
//!
//! The file is read and checked completely before the output folder is
//! touched: an invalid file leaves nothing behind.

use super::args::{Law, Model, SimulateOpts};
use super::metrics::Point;
use super::outdir::Staging;
use super::reproduce::{self, Job, Outcome};
use super::runs;
use super::scenario::{self, Frame, Scenario, Trajectory as Motion};
use super::Failure;
use gic::control::SafeController;
use gic::robot::SerialArm;
use gic::se3::Pose;
use gic::sim::{simulate_arm, ArmController, ConstantPose, JointPath, PaperCubic, Trajectory};
use rayon::prelude::*;
use std::time::Instant;

/// The desired motion of `sc` on `arm`.
pub fn trajectory(sc: &Scenario, arm: &SerialArm<6>) -> Result<Box<dyn Trajectory>, String> {
    let start = arm.forward_kinematics(&sc.q0.0);
    let target = sc.target.map(|t| {
        let r = match t.rotation.relative_to {
            Frame::Base => t.rotation.rotation,
            Frame::Start => t.rotation.rotation * start.rotation(),
        };
        Pose::new(r, t.position.0)
    });
    match (sc.trajectory, target) {
        (Some(Motion::JointPath { end, duration }), _) => {
            JointPath::new(arm, sc.q0.0, end, duration)
                .map(|p| Box::new(p) as Box<dyn Trajectory>)
                .map_err(|e| format!("joint path: {e}"))
        }
        (Some(Motion::Cubic { duration }), Some(goal)) => PaperCubic::new(start, goal, duration)
            .map(|c| Box::new(c) as Box<dyn Trajectory>)
            .map_err(|e| format!("cubic: {e}")),
        (None, Some(goal)) => Ok(Box::new(ConstantPose::new(goal))),
        (_, None) => Err("no target".into()),
    }
}

/// The law of `sc` for `law` on `arm`: the plain controller, or wrapped in
/// the safety layer.
pub fn controller(
    sc: &Scenario,
    law: Law,
    arm: &SerialArm<6>,
) -> Result<Box<dyn ArmController + Send + Sync>, String> {
    let plain = sc.gains.controller(law);
    let Some(safety) = sc.safety else {
        return Ok(Box::new(plain));
    };
    let period = sc.simulation.hold_period;
    let safe = if safety.for_arm {
        SafeController::new(plain, safety.limits, period, arm)
    } else {
        SafeController::new_unchecked(plain, safety.limits, period)
    };
    safe.map(|s| Box::new(s) as Box<dyn ArmController + Send + Sync>)
        .map_err(|e| format!("safety layer: {e}"))
}

/// One run of `sc` (held torque, or continuous control for the residual).
fn run_one(sc: &Scenario, model: Model, law: Law, held: bool) -> Result<Vec<Point>, String> {
    let arm = runs::arm(model);
    let law_impl = controller(sc, law, &arm)?;
    let traj = trajectory(sc, &arm)?;
    let s = sc.settings();
    let cfg = runs::config(
        &s,
        held.then_some(s.period),
        sc.simulation.duration,
        runs::SAMPLE_PERIOD,
    );
    simulate_arm(
        &arm,
        law_impl.as_ref(),
        traj.as_ref(),
        &sc.q0.0,
        &sc.qd0.0,
        &cfg,
    )
    .map(|rec| runs::points(&rec))
    .map_err(|e| e.to_string())
}

/// Runs the scenario file; returns the tables. Every output is written even
/// if a run fails; then the result is [`Failure::Runs`].
pub fn run(opts: &SimulateOpts) -> Result<String, Failure> {
    let start = Instant::now();
    let path = &opts.scenario;
    let text = std::fs::read_to_string(path)
        .map_err(|e| Failure::Usage(format!("cannot read scenario {}: {e}", path.display())))?;
    let sc = scenario::parse(&text)
        .map_err(|e| Failure::Usage(format!("scenario {}: {e}", path.display())))?;
    let out_dir = &opts.out.out;
    let mut out = Staging::new(out_dir).map_err(Failure::Usage)?;

    let robots: Vec<&str> = sc.robot.0.iter().map(|m| m.name()).collect();
    let laws: Vec<&str> = sc.controllers.0.iter().map(|l| l.name()).collect();
    let safety = match &sc.safety {
        None => "no safety layer".to_string(),
        Some(s) => format!(
            "safety layer: SafeController::{}, torque limits {:?} N·m, speed limits {:?} rad/s",
            if s.for_arm {
                format!("new(law, limits, {} s, &arm)", sc.simulation.hold_period)
            } else {
                format!(
                    "new_unchecked(law, limits, {} s)",
                    sc.simulation.hold_period
                )
            },
            s.limits.torque().as_slice(),
            s.limits.joint_speed().as_slice()
        ),
    };
    let header = format!(
        "gic simulate {}: scenario {}, robots {}, controllers {}, {} s each\n{}\n{safety}\n\
         Lyapunov residual: companion run of each combination with continuous control (same integrator)\n",
        path.display(),
        sc.name.0,
        robots.join(", "),
        laws.join(", "),
        sc.simulation.duration,
        runs::describe(&sc.settings()),
    );
    print!("{header}");

    let pairs: Vec<(Model, Law)> = sc
        .robot
        .0
        .iter()
        .flat_map(|&model| {
            sc.controllers
                .0
                .iter()
                .map(move |&controller| (model, controller))
        })
        .collect();
    let jobs: Vec<Job> = pairs
        .iter()
        .map(|&(model, controller)| Job {
            scenario: sc.name.0.clone(),
            model: model.name().to_string(),
            controller,
            moving: sc.trajectory.is_some(),
        })
        .collect();
    let mut results: Vec<(usize, bool, Result<Vec<Point>, String>)> = (0..jobs.len())
        .flat_map(|i| [(i, true), (i, false)])
        .collect::<Vec<_>>()
        .into_par_iter()
        .map(|(i, held)| (i, held, run_one(&sc, pairs[i].0, pairs[i].1, held)))
        .collect();
    results.sort_by_key(|r| (r.0, !r.1));
    let mut it = results.into_iter();
    let outcomes: Vec<Outcome> = jobs
        .into_iter()
        .map(|job| {
            let mut next = || it.next().map_or_else(|| Err("missing".into()), |r| r.2);
            let held = next();
            let continuous = next();
            Outcome {
                job,
                held,
                continuous,
            }
        })
        .collect();

    let (table, failed) = reproduce::write_outputs(&mut out, &header, &outcomes, "")?;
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
