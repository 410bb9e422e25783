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
    .map_err(|e| e.to_string())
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
            Err(e) => return (out, Ending::Failed(t0, e.to_string())),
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
