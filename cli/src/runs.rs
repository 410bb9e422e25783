//! The simulations behind the subcommands: models, controllers, scenarios,
//! and the reduction of a recording to report points.

use super::args::{Law, Model, SimSettings};
use super::metrics::Point;
use gic::control::Controller;
use gic::nalgebra::{Vector3, Vector6};
use gic::robot::SerialArm;
use gic::se3::Pose;
use gic::sim::{
    paper, simulate_arm, simulate_arm_on, ControlTiming, Divergence, Integrator, Plant, Recording,
    SimConfig, SimError, Trajectory,
};
use gic::so3;

/// Armature added to every joint of the official UR5e for the `ur5e` model
/// [kg·m²] (REFERENCE §3).
pub const ARMATURE: f64 = 0.1;

/// Recording (metric) period [s]: Table I samples every 10 ms.
pub const SAMPLE_PERIOD: f64 = 0.01;

/// The arm of a model: `ur5e-seo2024` (the authors' parameters), `ur5e`
/// (official links + armature) or `ur5e-bare` (official links only, used by
/// the sensitivity study).
pub fn arm(model: Model) -> SerialArm<6> {
    match model {
        Model::Ur5eSeo2024 => SerialArm::ur5e_seo2024(),
        Model::Ur5eBare => SerialArm::ur5e(),
        Model::Ur5e => SerialArm::ur5e().with_armature(&Vector6::repeat(ARMATURE)),
    }
}

/// The paper's controller of a law, with the paper's gains.
pub fn controller(law: Law) -> Result<Controller, String> {
    let all = paper::controllers().map_err(|e| format!("paper controllers: {e}"))?;
    all.iter()
        .find(|(n, _)| *n == law.name())
        .map(|(_, c)| *c)
        .ok_or_else(|| format!("unknown controller {law}"))
}

/// Describes the integrator and timing of a run for the output header.
pub fn describe(settings: &SimSettings) -> String {
    format!(
        "integrator: adaptive Dormand–Prince 5(4), rtol {:e}, atol {:e}, restarted at every hold interval; \
         torque: zero-order hold, period {} ms; metrics every {} ms",
        settings.rtol,
        settings.atol,
        settings.period * 1e3,
        SAMPLE_PERIOD * 1e3
    )
}

/// A sim configuration: hold (`Some(period)`) or continuous control (`None`).
pub fn config(
    settings: &SimSettings,
    hold: Option<f64>,
    duration: f64,
    sample_period: f64,
) -> SimConfig {
    SimConfig {
        duration,
        integrator: Integrator::DormandPrince {
            rtol: settings.rtol,
            atol: settings.atol,
        },
        timing: match hold {
            Some(period) => ControlTiming::ZeroOrderHold { period },
            None => ControlTiming::Continuous,
        },
        sample_period,
    }
}

/// Report points of a recording.
pub fn points<const N: usize>(rec: &Recording<N>) -> Vec<Point> {
    rec.samples
        .iter()
        .map(|s| {
            let p = s.pose.translation();
            let p_d = s.desired.translation();
            Point {
                t: s.t,
                q: s.q.iter().copied().collect(),
                tau: s.tau.iter().copied().collect(),
                qd: s.qd.iter().copied().collect(),
                p: [p.x, p.y, p.z],
                p_d: [p_d.x, p_d.y, p_d.z],
                psi_so3: s.psi_so3,
                psi_se3: s.psi_se3,
                rotation_error: s.rotation_error_angle,
                position_error: s.position_error.norm(),
                lyapunov: s.lyapunov,
                dissipated: s.dissipated,
            }
        })
        .collect()
}

/// The desired motion of a paper scenario (`regulation` or `tracking`).
pub fn scenario(name: &str, arm: &SerialArm<6>) -> Box<dyn Trajectory> {
    match name {
        "tracking" => Box::new(paper::tracking_trajectory(arm)),
        _ => Box::new(paper::regulation(arm)),
    }
}

/// Regulation to the paper's target position with the rotation error
/// `R_d = Rot(axis, θ₀) R₀` (base-frame axis, as in the paper's setup).
pub fn regulation_to(arm: &SerialArm<6>, theta0: f64, axis: [f64; 3]) -> Box<dyn Trajectory> {
    let r0 = *arm.forward_kinematics(&paper::q0()).rotation();
    let target = paper::regulation_target(arm);
    let rot = so3::exp(&(Vector3::from(axis) * theta0));
    Box::new(gic::sim::ConstantPose::new(Pose::new(
        rot * r0,
        *target.translation(),
    )))
}

/// Runs `controller` on `model` along `trajectory` from the paper's start.
pub fn run(
    model: Model,
    controller: &dyn gic::sim::ArmController,
    trajectory: &dyn Trajectory,
    config: &SimConfig,
) -> Result<Vec<Point>, String> {
    let arm = arm(model);
    simulate_arm(
        &arm,
        controller,
        trajectory,
        &paper::q0(),
        &Vector6::zeros(),
        config,
    )
    .map(|rec| points(&rec))
    .map_err(|e| sim_error(&e))
}

/// The simulator's error in the command line's words: joints numbered from
/// 1 (`J1` … `J7`), as in every table and plot, where the library's
/// [`SimError`] gives the 0-based index.
pub fn sim_error(e: &SimError) -> String {
    match *e {
        SimError::Diverged {
            t,
            quantity,
            joint,
            value,
            bound,
        } => {
            let (what, unit) = match quantity {
                Divergence::JointSpeed => ("speed", "rad/s"),
                Divergence::Torque => ("commanded torque", "N·m"),
            };
            format!(
                "diverged at t = {t}: J{} {what} {value:e} {unit} exceeds the bound {bound:e} {unit}",
                joint + 1
            )
        }
        SimError::JointRange {
            t,
            joint,
            position,
            lower,
            upper,
        } => format!(
            "J{} at {position} rad left its range [{lower}, {upper}] rad at t = {t} s",
            joint + 1
        ),
        _ => e.to_string(),
    }
}

/// Runs a paper scenario.
pub fn run_scenario(
    scenario_name: &str,
    model: Model,
    law: Law,
    config: &SimConfig,
) -> Result<Vec<Point>, String> {
    let c = controller(law)?;
    let traj = scenario(scenario_name, &arm(model));
    run(model, &c, traj.as_ref(), config)
}

/// How a chunked run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Ending {
    /// Ran to the end.
    Completed,
    /// Joint speed exceeded the bound at this time [s].
    Diverged(f64),
    /// The simulator stopped within the chunk starting at this time.
    Failed(f64, String),
}

/// Runs a time-invariant case (constant desired pose) in chunks of `chunk`
/// seconds under a zero-order hold of `settings.period`, continuing each
/// chunk from the last state and stopping early once a joint speed exceeds
/// `max_speed` [rad/s]: the plant's speed bound is `max_speed` (no torque
/// bound), and the simulator's [`SimError::Diverged`] becomes
/// [`Ending::Diverged`] with its time. Because the integrator restarts at
/// every hold interval anyway and the chunk length is a multiple of the hold
/// period, chunking does not change the trajectory beyond rounding (the
/// adaptive step hint restarts at each chunk).
#[allow(clippy::too_many_arguments)]
pub fn run_held_until(
    arm: &SerialArm<6>,
    controller: &Controller,
    trajectory: &dyn Trajectory,
    q0: &Vector6<f64>,
    qd0: &Vector6<f64>,
    settings: &SimSettings,
    duration: f64,
    sample_period: f64,
    chunk: f64,
    max_speed: f64,
) -> (Vec<Point>, Ending) {
    let cfg = SimConfig {
        duration: chunk,
        ..config(settings, Some(settings.period), chunk, sample_period)
    };
    let plant = Plant {
        max_joint_speed: max_speed,
        max_torque: f64::INFINITY,
        ..Plant::new(arm)
    };
    let n_chunks = (duration / chunk).round().max(1.0) as usize;
    let (mut q, mut qd) = (*q0, *qd0);
    let mut out: Vec<Point> = Vec::new();
    for k in 0..n_chunks {
        let t0 = k as f64 * chunk;
        let rec = match simulate_arm_on(&plant, arm, controller, trajectory, &q, &qd, &cfg) {
            Ok(r) => r,
            Err(SimError::Diverged {
                t,
                quantity: Divergence::JointSpeed,
                ..
            }) => return (out, Ending::Diverged(t0 + t)),
            Err(e) => return (out, Ending::Failed(t0, sim_error(&e))),
        };
        let offset = out.last().map_or(0.0, |p| p.dissipated);
        let skip = usize::from(k > 0); // first sample repeats the previous chunk's last
        for (s, mut p) in rec.samples.iter().zip(points(&rec)).skip(skip) {
            p.t = t0 + s.t;
            p.dissipated += offset;
            out.push(p);
        }
        match rec.samples.last() {
            Some(last) => {
                q = last.q;
                qd = last.qd;
            }
            None => return (out, Ending::Failed(t0, "empty recording".into())),
        }
    }
    (out, Ending::Completed)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Joints are numbered from 1 in the command line's failure lines, as
    /// in its tables: the library's message with `joint k` read as `J{k+1}`.
    #[test]
    fn failure_lines_number_joints_from_one() {
        let cases = [
            (
                SimError::Diverged {
                    t: 1.069,
                    quantity: Divergence::Torque,
                    joint: 0,
                    value: 2.09e5,
                    bound: 1e5,
                },
                "diverged at t = 1.069: J1 commanded torque 2.09e5 N·m exceeds the bound 1e5 N·m",
                Some(0),
            ),
            (
                SimError::Diverged {
                    t: 0.5,
                    quantity: Divergence::JointSpeed,
                    joint: 6,
                    value: 51.0,
                    bound: 50.0,
                },
                "diverged at t = 0.5: J7 speed 5.1e1 rad/s exceeds the bound 5e1 rad/s",
                Some(6),
            ),
            (
                SimError::JointRange {
                    t: 2.0,
                    joint: 2,
                    position: 3.2,
                    lower: -3.0,
                    upper: 3.0,
                },
                "J3 at 3.2 rad left its range [-3, 3] rad at t = 2 s",
                Some(2),
            ),
            (SimError::StepSizeTooSmall { t: 0.25, h: 1e-15 }, "", None),
        ];
        for (e, want, joint) in cases {
            let got = sim_error(&e);
            let lib = e.to_string();
            match joint {
                Some(k) => {
                    assert_eq!(got, want);
                    assert_eq!(
                        got,
                        lib.replacen(&format!("joint {k}"), &format!("J{}", k + 1), 1)
                    );
                }
                None => assert_eq!(got, lib),
            }
        }
    }
}
