//! `gic safety`: the safety layer ([`SafeController`]) against the plain
//! law and a clipped baseline, on the robot a user has.
//!
//! **Three laws** for each of GIC-1, GIC-2 and GIC-2* with the paper's gains:
//! - `plain`: the [`Controller`] as it is;
//! - `clip`: the baseline a user would write ([`Clipped`], REFERENCE §9): the
//!   plain law's torque, limited joint by joint on the command the robot is
//!   sent, `u = τ − G(q)`, by ros2_control's `joint_soft_limiter` rule (a
//!   speed brake `−k_v(q̇ − v_soft)` with `v_soft = clamp(−k_p(q − q_soft),
//!   ±v_max)` at soft limits [`CLIP_SOFT_MARGIN`] inside each range), then
//!   clamped to `±τ_limit`;
//! - `safe`: [`SafeController::new`] with the robot's limits and period
//!   (which checks the arm), its tank carried from command to command.
//!
//! **Two robots**, chosen in one place ([`run`]); everything else is
//! generic in the joint count `N`:
//! - `ur5e` (default): the `ur5e` model (official link table + 0.1 kg·m²
//!   armature), [`Limits::ur5e`] (with its ±2π / elbow ±π ranges), 500 Hz
//!   (UR's `direct_torque`); the paper's regulation ([`REGULATION_DURATION`])
//!   and tracking cases and a joint path through the wrist singularity.
//! - `panda`: the embedded example-robot-data URDF, `panda_link0` to
//!   `panda_link8`, + 0.1 kg·m² armature, [`Limits::from_arm`], 1 kHz;
//!   regulation from [`panda_start_and_offset`] with the target rotated by
//!   1, 2 and π − 0.01 rad about (1, 1, 1)/√3, and tracking.
//!
//! **The plant** is the user's robot: it compensates gravity itself (the
//! command is sent as `τ − G(q)` of the controller's model and the robot
//! adds its own gravity: [`GravityCompensation::Declared`]), its actuators
//! clip at the torque limits, and its joint ranges are hard stops
//! (reported). By default it equals the model; `--plant-inertia-scale`,
//! `--plant-joint-damping` and `--payload` (at [`PAYLOAD_OFFSET`] along the
//! flange z axis, not declared to the robot: [`GravityCompensation::Of`]
//! the arm without it) make it differ.
//!
//! **Running.** A torque is computed every period and held; each hold is
//! integrated by Dormand–Prince 5(4) and every command is recorded. A run
//! advances in chunks of [`CHUNK`] seconds, each continuing from the last
//! state (and, for `safe`, the tank's content: [`Resumed`]) along the
//! time-shifted trajectory, so a failure loses at most one chunk of samples
//! (the chunk is replayed one hold at a time up to the failing command). A
//! plain or clip run that the law refuses or that diverges is a result: its
//! kind and time are reported. For the safe runs the layer's [`SafeStep`]
//! is recomputed at every command from the recorded state and tank content (tank
//! level, tank weight, governor), and checked against the recorded torque.
//!
//! **Reported** per run: the settle time ([`settle_time`]), the peak
//! `|τᵢ|/limitᵢ` commanded and applied, the peak `|q̇ᵢ|/limitᵢ`, the range
//! stops, the final errors, and for safe runs the smallest tank level, the
//! share of commands the governor (or a torque limit) cut and the smallest
//! tank weight. The command fails (exit 1) if a safe run stops early or
//! commands a torque beyond a limit ([`verdict`]).

use super::args::{Law, Model, Robot, SafetyOpts, SimSettings};
use super::arm_source::{self, PANDA_BASE, PANDA_START, PANDA_TIP, TARGET_OFFSET};
use super::format::{controller_label, sig4, to_json_lines, CONTROLLERS};
use super::outdir::Staging;
use super::plot::{self, clip_y, Kind, Legend, Panel, Series, Style};
use super::runs;
use super::Failure;
use gic::control::{ControlError, Controller, Desired, Limits, SafeController, SafeStep};
use gic::nalgebra::{Matrix3, SVector, Vector3, Vector6};
use gic::robot::SerialArm;
use gic::sim::{
    paper, simulate_arm_on, ArmController, Divergence, GravityCompensation, JointPath, JointRanges,
    Plant, RangeStop, Sample, SimConfig, SimError, StatefulCommand, Trajectory,
};
use rayon::prelude::*;
use serde::Serialize;
use std::fmt::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Length of one simulator call [s] (see the module docs).
pub const CHUNK: f64 = 0.02;
/// Length of a regulation run [s].
pub const REGULATION_DURATION: f64 = 8.0;
/// Length of a tracking run [s] (the paper's: the 2 s cubic, then the goal held).
pub const TRACKING_DURATION: f64 = paper::DURATION;
/// Duration of the UR5e's wrist-crossing joint path [s]; the run lasts 1 s longer.
pub const WRIST_PATH_DURATION: f64 = 2.0;
/// Settle tolerance on the position error [m].
pub const SETTLE_POSITION: f64 = 5e-3;
/// Settle tolerance on the rotation error angle [rad].
pub const SETTLE_ROTATION: f64 = 0.05;
/// The errors are checked for [`settle_time`] every this many seconds.
pub const SETTLE_SAMPLE: f64 = 0.01;
/// `--payload`: its centre of mass sits this far along the flange z axis [m].
pub const PAYLOAD_OFFSET: f64 = 0.05;
/// `--payload`: its inertia about its centre of mass is that of a uniform
/// sphere of this radius [m] (`⅖ m r²` on each axis).
pub const PAYLOAD_RADIUS: f64 = 0.05;
/// The clip law's soft limits sit this far inside each joint range [rad].
pub const CLIP_SOFT_MARGIN: f64 = 0.1;
/// The clip law's position gain `k_p` [1/s]: the soft speed toward a soft
/// limit is `k_p ×` the distance to it.
pub const CLIP_K_POSITION: f64 = 10.0;
/// The clip law's brake slope is `k_v,i = τ_limit,i / (share · v_limit,i)`:
/// the brake reaches the full torque limit at this share of the speed
/// limit beyond the soft speed.
pub const CLIP_BRAKE_SHARE: f64 = 0.2;
/// The torque and speed plots show a command every this many seconds (every
/// command at 500 Hz, every other one at 1 kHz).
const DENSE_PLOT_PERIOD: f64 = 0.002;
/// The controller whose torques and speeds are plotted.
const PLOTTED: Law = Law::Gic2;

/// How a law's torque reaches the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Variant {
    /// The law as it is.
    Plain,
    /// The law clipped by [`Clipped`].
    Clip,
    /// The law in the safety layer.
    Safe,
}

impl Variant {
    /// Every variant, in table order.
    pub const ALL: [Variant; 3] = [Variant::Plain, Variant::Clip, Variant::Safe];

    /// The name in the outputs.
    pub fn name(self) -> &'static str {
        match self {
            Variant::Plain => "plain",
            Variant::Clip => "clip",
            Variant::Safe => "safe",
        }
    }

    /// The line style in the error plots, and how the legend names it.
    fn style(self) -> (Style, &'static str) {
        match self {
            Variant::Plain => (Style::LawPlain, "plain (wide, light solid)"),
            Variant::Clip => (Style::LawClip, "clip (dashed)"),
            Variant::Safe => (Style::LawSafe, "safe (dotted)"),
        }
    }
}

// ===================================================================== //
// The clip law.
// ===================================================================== //

/// The baseline: the plain law clipped the way a user of ros2_control would
/// (REFERENCE §9). Joint by joint, on `u = τ − G(q)` (the command a robot
/// that compensates gravity itself is sent):
///
/// - soft speeds `v⁻ = clamp(−k_p(q − (lower + m)), ±v_max)` and
///   `v⁺ = clamp(−k_p(q − (upper − m)), ±v_max)` ([`CLIP_K_POSITION`],
///   soft limits [`CLIP_SOFT_MARGIN`] inside the range; `±v_max` without a
///   range);
/// - `u` clamped into `[−k_v(q̇ − v⁻), −k_v(q̇ − v⁺)]`,
///   `k_v = τ_max/(`[`CLIP_BRAKE_SHARE`]` · v_max)`: no push beyond the soft
///   speed, a brake past it;
/// - then the full torque `τ = u + G` clamped to `±τ_max` (ros2 clamps its
///   soft efforts to the effort limit; here the limit is the actuators', on
///   the full torque).
///
/// No energy argument: the law's Lyapunov function and dissipation are
/// recorded as the plain law's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clipped<const N: usize> {
    law: Controller,
    torque: SVector<f64, N>,
    speed: SVector<f64, N>,
    soft: (SVector<f64, N>, SVector<f64, N>),
}

impl<const N: usize> Clipped<N> {
    /// `law` clipped to `limits` (their ranges, if any, give the soft limits).
    pub fn new(law: Controller, limits: &Limits<N>) -> Self {
        let soft = match limits.joint_ranges() {
            Some((lo, hi)) => {
                let mut a = lo.add_scalar(CLIP_SOFT_MARGIN);
                let mut b = hi.add_scalar(-CLIP_SOFT_MARGIN);
                for i in 0..N {
                    // A range narrower than two margins: its midpoint.
                    if a[i] > b[i] {
                        let mid = 0.5 * (lo[i] + hi[i]);
                        (a[i], b[i]) = (mid, mid);
                    }
                }
                (a, b)
            }
            None => (
                SVector::repeat(f64::NEG_INFINITY),
                SVector::repeat(f64::INFINITY),
            ),
        };
        Self {
            law,
            torque: *limits.torque(),
            speed: *limits.joint_speed(),
            soft,
        }
    }

    /// The clipped torque for the plain law's `tau` at `(q, q̇)`, gravity
    /// `gravity` (N·m).
    pub fn clip(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        gravity: &SVector<f64, N>,
        tau: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        SVector::from_fn(|i, _| {
            let (l, v) = (self.torque[i], self.speed[i]);
            let kv = l / (CLIP_BRAKE_SHARE * v);
            // An infinite soft limit gives ∓∞ here, clamped to ∓v.
            let v_lo = (-CLIP_K_POSITION * (q[i] - self.soft.0[i])).clamp(-v, v);
            let v_hi = (-CLIP_K_POSITION * (q[i] - self.soft.1[i])).clamp(-v, v);
            let u_lo = -kv * (qd[i] - v_lo);
            let u_hi = -kv * (qd[i] - v_hi);
            let u = (tau[i] - gravity[i]).clamp(u_lo.min(u_hi), u_hi.max(u_lo));
            (u + gravity[i]).clamp(-l, l)
        })
    }
}

impl<const N: usize> ArmController<N> for Clipped<N> {
    /// [`Controller::torque`], then [`Clipped::clip`] with the model's gravity.
    fn command(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        _previous: Option<&SVector<f64, N>>,
    ) -> Result<SVector<f64, N>, ControlError> {
        let tau = self.law.torque(arm, q, qd, desired)?;
        Ok(self.clip(q, qd, &arm.gravity(q), &tau))
    }

    fn lyapunov(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
    ) -> Result<f64, ControlError> {
        self.law.lyapunov(arm, q, qd, desired)
    }

    fn dissipation_rate(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
    ) -> Result<f64, ControlError> {
        self.law.dissipation_rate(arm, q, qd, desired)
    }
}

// ===================================================================== //
// The robots and their cases.
// ===================================================================== //

/// End of the UR5e's wrist-crossing joint path: from the paper's `q0`
/// (q₅ = −0.5) to q₅ = +0.5, crossing q₅ = 0 at t = 1 s
/// (`tests/sim_safety.rs`).
pub fn wrist_end() -> Vector6<f64> {
    Vector6::new(0.4, -0.7, 0.6, 0.4, 0.5, 0.4)
}

/// The Panda's start (rad, at rest) and its target offset (m, base frame:
/// the target position is the start's flange position plus it):
/// [`PANDA_START`] (the ready pose with joint 5 at −0.5 rad, from which
/// every target is reachable inside the joint ranges) and `gic
/// reproduce`'s offset (0.1, 0.2, −0.1), for every Panda case.
pub fn panda_start_and_offset() -> (SVector<f64, 7>, Vector3<f64>) {
    (
        SVector::from_column_slice(&PANDA_START),
        Vector3::from(TARGET_OFFSET),
    )
}

/// One case of a robot.
pub struct Case {
    /// Name in the outputs and file names.
    pub id: String,
    /// Heading in the report.
    pub title: String,
    /// Short name for plot titles.
    pub short: String,
    /// The desired motion.
    pub trajectory: Box<dyn Trajectory + Send + Sync>,
    /// Simulated time [s], a multiple of [`CHUNK`].
    pub duration: f64,
}

/// A robot as the comparison runs it.
pub struct Setup<const N: usize> {
    /// Name in the outputs (`ur5e`, `panda`).
    pub name: &'static str,
    /// The model, in words, for the report's header.
    pub description: String,
    /// The controllers' model.
    pub model: SerialArm<N>,
    /// Torque, speed and range limits.
    pub limits: Limits<N>,
    /// The plant's joint ranges (hard stops).
    pub ranges: JointRanges<N>,
    /// Control period [s].
    pub period: f64,
    /// Where the interface's period comes from, for the header.
    pub interface: &'static str,
    /// Start of every case, at rest.
    pub q0: SVector<f64, N>,
    /// The cases, in table order.
    pub cases: Vec<Case>,
}

fn regulation_title(angle: &str, duration: f64) -> String {
    format!("regulation (target rotated by {angle} rad about (1,1,1)/√3, {duration} s)")
}

/// The UR5e: the `ur5e` model, UR's limits, 500 Hz; the paper's cases and
/// the wrist crossing.
pub fn ur5e() -> Result<Setup<6>, Failure> {
    let model = runs::arm(Model::Ur5e);
    let limits = Limits::ur5e();
    let (lo, hi) = limits
        .joint_ranges()
        .ok_or_else(|| Failure::Run("Limits::ur5e() has no joint ranges".into()))?;
    let ranges = JointRanges::stops(*lo, *hi);
    let wrist = JointPath::new(&model, paper::q0(), wrist_end(), WRIST_PATH_DURATION)
        .map_err(|e| Failure::Run(format!("wrist-crossing path: {e}")))?;
    let cases = vec![
        Case {
            id: "regulation".into(),
            title: format!(
                "regulation (the paper's: rotation error π − 0.01, {REGULATION_DURATION} s)"
            ),
            short: "regulation".into(),
            trajectory: Box::new(paper::regulation(&model)),
            duration: REGULATION_DURATION,
        },
        Case {
            id: "tracking".into(),
            title: format!("tracking (the paper's 2 s cubic, {TRACKING_DURATION} s)"),
            short: "tracking".into(),
            trajectory: Box::new(paper::tracking_trajectory(&model)),
            duration: TRACKING_DURATION,
        },
        Case {
            id: "wrist-crossing".into(),
            title: format!(
                "wrist crossing (joint path q0 → (0.4, −0.7, 0.6, 0.4, 0.5, 0.4) over {} s, q5 = 0 at t = 1 s; {} s)",
                WRIST_PATH_DURATION,
                WRIST_PATH_DURATION + 1.0
            ),
            short: "wrist crossing".into(),
            trajectory: Box::new(wrist),
            duration: WRIST_PATH_DURATION + 1.0,
        },
    ];
    Ok(Setup {
        name: "ur5e",
        description: format!(
            "UR5e, the `ur5e` model (official link table + {} kg·m² armature per joint), from the paper's q0",
            runs::ARMATURE
        ),
        model,
        limits,
        ranges,
        period: 0.002,
        interface: "UR's direct_torque rate",
        q0: paper::q0(),
        cases,
    })
}

/// The Panda: the embedded URDF + armature, its URDF limits, 1 kHz;
/// regulation at three target rotations, and tracking.
pub fn panda() -> Result<Setup<7>, Failure> {
    let xml = arm_source::PANDA_URDF;
    let arm = SerialArm::<7>::from_urdf(xml, PANDA_BASE, PANDA_TIP)
        .map_err(|e| Failure::Run(format!("panda URDF: {e}")))?;
    let limits =
        Limits::from_arm(&arm).map_err(|e| Failure::Run(format!("panda URDF limits: {e}")))?;
    let ranges = JointRanges::of_arm(&arm)
        .ok_or_else(|| Failure::Run("panda URDF: no joint limits".into()))?;
    let model = arm.with_armature(&SVector::repeat(runs::ARMATURE));
    let (q0, offset) = panda_start_and_offset();
    let base = paper::Case::with_offset(&model, q0, offset);
    let mut cases = Vec::new();
    for (id, label, angle) in [
        ("regulation-1rad", "1", 1.0),
        ("regulation-2rad", "2", 2.0),
        (
            "regulation-pi",
            "π − 0.01",
            std::f64::consts::PI - paper::ROTATION_EPSILON,
        ),
    ] {
        cases.push(Case {
            id: id.into(),
            title: regulation_title(label, REGULATION_DURATION),
            short: format!("regulation {label} rad"),
            trajectory: Box::new(base.with_rotation_angle(angle).regulation(&model)),
            duration: REGULATION_DURATION,
        });
    }
    cases.push(Case {
        id: "tracking".into(),
        title: format!("tracking (2 s cubic to the π − 0.01 rad target, {TRACKING_DURATION} s)"),
        short: "tracking".into(),
        trajectory: Box::new(base.tracking(&model)),
        duration: TRACKING_DURATION,
    });
    Ok(Setup {
        name: "panda",
        description: format!(
            "Franka Panda, example-robot-data URDF {PANDA_BASE} to {PANDA_TIP} + {} kg·m² armature per joint, \
             from the ready pose with joint 5 at −0.5 rad, q0 = (0, −π/4, 0, −3π/4, −0.5, π/2, π/4), target position FK(q0) + ({}, {}, {}) m",
            runs::ARMATURE,
            offset.x,
            offset.y,
            offset.z
        ),
        model,
        limits,
        ranges,
        period: 0.001,
        interface: "libfranka's 1 kHz",
        q0,
        cases,
    })
}

// ===================================================================== //
// Running a law in chunks.
// ===================================================================== //

/// `inner` seen from `t0`: `desired(t) = inner.desired(t0 + t)`.
struct Shifted<'a> {
    inner: &'a dyn Trajectory,
    t0: f64,
}

impl Trajectory for Shifted<'_> {
    fn desired(&self, t: f64) -> Desired {
        self.inner.desired(self.t0 + t)
    }
}

/// A law resumed from a given internal state (the safe law's tank content at the
/// end of the previous chunk), so that chunking does not refill its tank.
struct Resumed<'a, const N: usize> {
    law: &'a dyn ArmController<N>,
    state: Option<f64>,
}

impl<const N: usize> ArmController<N> for Resumed<'_, N> {
    fn command(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        previous: Option<&SVector<f64, N>>,
    ) -> Result<SVector<f64, N>, ControlError> {
        self.law.command(arm, q, qd, desired, previous)
    }

    fn lyapunov(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
    ) -> Result<f64, ControlError> {
        self.law.lyapunov(arm, q, qd, desired)
    }

    fn dissipation_rate(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
    ) -> Result<f64, ControlError> {
        self.law.dissipation_rate(arm, q, qd, desired)
    }

    /// The carried state, for a law that has one.
    fn initial_state(&self) -> Option<f64> {
        self.law.initial_state().map(|x| self.state.unwrap_or(x))
    }

    fn command_with_state(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        previous: Option<&SVector<f64, N>>,
        x: f64,
    ) -> Result<StatefulCommand<N>, ControlError> {
        self.law
            .command_with_state(arm, q, qd, desired, previous, x)
    }

    fn lyapunov_with_state(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        x: f64,
    ) -> Result<f64, ControlError> {
        self.law.lyapunov_with_state(arm, q, qd, desired, x)
    }

    fn dissipation_with_state(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        x: f64,
    ) -> Result<f64, ControlError> {
        self.law.dissipation_with_state(arm, q, qd, desired, x)
    }
}

/// Why a run stopped before its end.
#[derive(Debug, Clone, PartialEq)]
pub struct Stop {
    /// Machine-readable kind (`ill_conditioned_jacobian`, `diverged_joint_speed`, …).
    pub kind: &'static str,
    /// Simulated time of the failure [s].
    pub t: f64,
    /// What the simulator or controller reported (without its time).
    pub detail: String,
    /// For a divergence: the joint (0-based) and the value (rad/s or N·m)
    /// that crossed the simulator's bound.
    pub crossing: Option<(usize, f64)>,
}

impl Stop {
    /// The kind in words.
    fn words(&self) -> &'static str {
        match self.kind {
            "ill_conditioned_jacobian" => "controller refused: J_b ill-conditioned",
            "controller_error" => "controller refused the state",
            "diverged_joint_speed" => "diverged: joint speed past the simulator's bound",
            "diverged_torque" => "diverged: command past the simulator's torque bound",
            "robot_error" => "arm model refused the state",
            "step_size_too_small" => "integrator step below its floor",
            "max_steps_exceeded" => "integrator step budget used up",
            "non_finite" => "state became NaN or infinite",
            "joint_range" => "a joint left its range",
            _ => "invalid configuration",
        }
    }
}

/// The failure of a chunk that started at `t0`.
fn stop(t0: f64, e: &SimError) -> Stop {
    let (kind, detail) = match e {
        SimError::Control {
            error: error @ ControlError::IllConditionedJacobian { .. },
            ..
        } => ("ill_conditioned_jacobian", error.to_string()),
        SimError::Control { error, .. } => ("controller_error", error.to_string()),
        SimError::Diverged {
            quantity,
            joint,
            value,
            bound,
            ..
        } => {
            let (kind, what, unit) = match quantity {
                Divergence::JointSpeed => ("diverged_joint_speed", "speed", "rad/s"),
                Divergence::Torque => ("diverged_torque", "commanded torque", "N·m"),
            };
            (
                kind,
                format!(
                    "J{} {what} {} {unit} beyond the bound {} {unit}",
                    joint + 1,
                    sig4(*value),
                    sig4(*bound)
                ),
            )
        }
        SimError::Robot { error, .. } => ("robot_error", error.to_string()),
        SimError::StepSizeTooSmall { h, .. } => (
            "step_size_too_small",
            format!("step size {h:e} below the minimum"),
        ),
        SimError::MaxStepsExceeded { steps, .. } => {
            ("max_steps_exceeded", format!("more than {steps} steps"))
        }
        SimError::NonFinite { .. } => ("non_finite", "NaN or infinity in the state".into()),
        SimError::InvalidConfig(why) => ("invalid_config", (*why).to_string()),
        SimError::JointRange { .. } => ("joint_range", e.to_string()),
    };
    let crossing = match e {
        SimError::Diverged { joint, value, .. } => Some((*joint, *value)),
        _ => None,
    };
    Stop {
        kind,
        t: t0 + e.time().unwrap_or(0.0),
        detail,
        crossing,
    }
}

/// The samples of a run (one per command), its range stops, and why it
/// stopped early if it did.
struct Trace<const N: usize> {
    samples: Vec<Sample<N>>,
    range_stops: Vec<RangeStop>,
    stop: Option<Stop>,
}

/// Where a run stands between chunks: the state and the law's internal state.
#[derive(Clone, Copy)]
struct At<const N: usize> {
    q: SVector<f64, N>,
    qd: SVector<f64, N>,
    x: Option<f64>,
}

/// Everything a run needs besides its law and case.
struct Bench<'a, const N: usize> {
    setup: &'a Setup<N>,
    plant: Plant<'a, N>,
    settings: SimSettings,
    laws: [Controller; 3],
    safe: [SafeController<N>; 3],
}

fn index(law: Law) -> usize {
    Law::ALL.iter().position(|l| *l == law).unwrap_or(0)
}

impl<const N: usize> Bench<'_, N> {
    /// Runs `law` from the setup's `q0` at rest for `duration` seconds in
    /// chunks of [`CHUNK`]; a chunk that fails is run again one hold at a
    /// time, so the samples up to the failing command are kept.
    fn simulate(
        &self,
        law: &dyn ArmController<N>,
        trajectory: &dyn Trajectory,
        duration: f64,
    ) -> Trace<N> {
        let period = self.setup.period;
        let chunk_cfg = runs::config(&self.settings, Some(period), CHUNK, period);
        let hold_cfg = runs::config(&self.settings, Some(period), period, period);
        let per_chunk = (CHUNK / period).round() as usize;
        let n_chunks = (duration / CHUNK).round().max(1.0) as usize;
        let mut trace = Trace {
            samples: Vec::with_capacity(n_chunks * per_chunk + 1),
            range_stops: Vec::new(),
            stop: None,
        };
        let mut at = At {
            q: self.setup.q0,
            qd: SVector::zeros(),
            x: None,
        };
        for k in 0..n_chunks {
            let t0 = k as f64 * CHUNK;
            if let Err(e) = self.advance(law, trajectory, t0, &chunk_cfg, &mut at, &mut trace) {
                // Replay the chunk hold by hold from its start: same states,
                // same commands, up to the one that failed.
                let mut replay = at;
                for j in 0..per_chunk {
                    let tj = t0 + j as f64 * period;
                    if let Err(e) =
                        self.advance(law, trajectory, tj, &hold_cfg, &mut replay, &mut trace)
                    {
                        trace.stop = Some(stop(tj, &e));
                        return trace;
                    }
                }
                // The replay got through (a marginal failure that the
                // restarted step-size hint avoided): report the original.
                trace.stop = Some(stop(t0, &e));
                return trace;
            }
        }
        trace
    }

    /// One simulator call from `at` at absolute time `t0`; appends its
    /// samples (all but the first after the first call, which repeats the
    /// previous call's last) and range stops, and moves `at` to the end.
    fn advance(
        &self,
        law: &dyn ArmController<N>,
        trajectory: &dyn Trajectory,
        t0: f64,
        cfg: &SimConfig,
        at: &mut At<N>,
        trace: &mut Trace<N>,
    ) -> Result<(), SimError> {
        let shifted = Shifted {
            inner: trajectory,
            t0,
        };
        let resumed = Resumed { law, state: at.x };
        let rec = simulate_arm_on(
            &self.plant,
            &self.setup.model,
            &resumed,
            &shifted,
            &at.q,
            &at.qd,
            cfg,
        )?;
        let offset = trace.samples.last().map_or(0.0, |s| s.dissipated);
        let skip = usize::from(!trace.samples.is_empty());
        for mut s in rec.samples.into_iter().skip(skip) {
            s.t += t0;
            s.dissipated += offset;
            trace.samples.push(s);
        }
        for mut r in rec.range_stops {
            r.t += t0;
            trace.range_stops.push(r);
        }
        if let Some(last) = trace.samples.last() {
            *at = At {
                q: last.q,
                qd: last.qd,
                x: last.internal_state,
            };
        }
        Ok(())
    }

    /// One run, reduced to its report row and plot data.
    fn execute(&self, job: Job) -> Outcome {
        let case = &self.setup.cases[job.case];
        let law = self.laws[index(job.controller)];
        let traj: &dyn Trajectory = case.trajectory.as_ref();
        let clipped = Clipped::new(law, &self.setup.limits);
        let safe = &self.safe[index(job.controller)];
        let runner: &dyn ArmController<N> = match job.variant {
            Variant::Plain => &law,
            Variant::Clip => &clipped,
            Variant::Safe => safe,
        };
        let trace = self.simulate(runner, traj, case.duration);
        let mut steps = Vec::new();
        let mut inconsistent = 0;
        if job.variant == Variant::Safe {
            steps.reserve(trace.samples.len());
            for s in &trace.samples {
                let d = traj.desired(s.t);
                match safe.evaluate(&self.setup.model, &s.q, &s.qd, &d, None, s.internal_state) {
                    Ok(step) => {
                        if step.tau != s.tau {
                            inconsistent += 1;
                        }
                        steps.push(step);
                    }
                    Err(_) => inconsistent += 1,
                }
            }
        }
        let row = summarize(self, &job, &trace, &steps, inconsistent);
        let every = (SETTLE_SAMPLE / self.setup.period).round().max(1.0) as usize;
        let coarse = trace
            .samples
            .iter()
            .enumerate()
            .step_by(every)
            .map(|(i, s)| Coarse {
                t: s.t,
                rotation_error: s.rotation_error_angle,
                position_error: s.position_error.norm(),
                tank: steps
                    .get(i)
                    .map(|st| (st.tank, st.tank_weight, st.feedforward_weight)),
            })
            .collect();
        let (torque, speed) = (self.setup.limits.torque(), self.setup.limits.joint_speed());
        let stride = (DENSE_PLOT_PERIOD / self.setup.period).round().max(1.0) as usize;
        let joints = if job.controller == PLOTTED {
            trace
                .samples
                .iter()
                .step_by(stride)
                .map(|s| Dense {
                    t: s.t,
                    tau: (0..N).map(|i| s.tau[i] / torque[i]).collect(),
                    qd: (0..N).map(|i| s.qd[i] / speed[i]).collect(),
                })
                .collect()
        } else {
            Vec::new()
        };
        Outcome {
            job,
            row,
            coarse,
            joints,
        }
    }
}

/// One run to do.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Job {
    /// Index into the setup's cases.
    case: usize,
    controller: Law,
    variant: Variant,
}

/// A sample every [`SETTLE_SAMPLE`] for the plots.
struct Coarse {
    t: f64,
    rotation_error: f64,
    position_error: f64,
    /// Safe runs: tank level [J], tank weight, feed-forward weight.
    tank: Option<(f64, f64, f64)>,
}

/// A command of a [`PLOTTED`] run every [`DENSE_PLOT_PERIOD`]: `τᵢ/limitᵢ`
/// and `q̇ᵢ/limitᵢ`.
struct Dense {
    t: f64,
    tau: Vec<f64>,
    qd: Vec<f64>,
}

/// A run reduced: its row and what the plots need.
struct Outcome {
    job: Job,
    row: Row,
    coarse: Vec<Coarse>,
    joints: Vec<Dense>,
}

// ===================================================================== //
// Reduction.
// ===================================================================== //

/// A peak over the samples: ratio, joint (0-based) and time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    /// `maxᵢ |xᵢ| / limitᵢ`.
    pub ratio: f64,
    /// Joint of the peak, 0-based.
    pub joint: usize,
    /// Time of the peak [s].
    pub t: f64,
}

/// Largest `|x(s)ᵢ| / limitᵢ` over the samples and joints (NaN-aware: a NaN
/// entry is the peak).
fn peak<const N: usize>(
    samples: &[Sample<N>],
    limit: &SVector<f64, N>,
    x: impl Fn(&Sample<N>) -> SVector<f64, N>,
) -> Option<Peak> {
    let mut best: Option<Peak> = None;
    for s in samples {
        let v = x(s);
        for i in 0..N {
            let r = v[i].abs() / limit[i];
            let better = match best {
                None => true,
                Some(b) => r > b.ratio || (r.is_nan() && !b.ratio.is_nan()),
            };
            if better {
                best = Some(Peak {
                    ratio: r,
                    joint: i,
                    t: s.t,
                });
            }
        }
    }
    best
}

/// The number of contacts with a hard stop in `stops` (in time order, seen
/// at interval boundaries `period` apart): a joint stopped at consecutive
/// boundaries is one contact.
pub fn contacts(stops: &[RangeStop], period: f64) -> usize {
    let mut last: Vec<(usize, f64)> = Vec::new();
    let mut count = 0;
    for s in stops {
        match last.iter_mut().find(|(j, _)| *j == s.joint) {
            Some((_, t)) => {
                if s.t - *t > 1.5 * period {
                    count += 1;
                }
                *t = s.t;
            }
            None => {
                count += 1;
                last.push((s.joint, s.t));
            }
        }
    }
    count
}

/// The settle time: the first of the samples taken every `every` commands
/// (from t = 0) from which the position error stays within
/// [`SETTLE_POSITION`] and the rotation error within [`SETTLE_ROTATION`] to
/// the end; `None` ("never") if the last one is outside, or there are none.
pub fn settle_time<const N: usize>(samples: &[Sample<N>], every: usize) -> Option<f64> {
    let checked: Vec<&Sample<N>> = samples.iter().step_by(every.max(1)).collect();
    let inside = |s: &Sample<N>| {
        s.position_error.norm() <= SETTLE_POSITION && s.rotation_error_angle <= SETTLE_ROTATION
    };
    let first = match checked.iter().rposition(|s| !inside(s)) {
        Some(last_outside) => last_outside + 1,
        None => 0,
    };
    checked.get(first).map(|s| s.t)
}

/// One row of the report: one run.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Case id.
    pub case: String,
    /// Controller.
    pub controller: Law,
    /// Plain, clip or safe.
    pub variant: Variant,
    /// Why the run stopped early, if it did.
    pub stop: Option<Stop>,
    /// Recorded samples (commands).
    pub samples: usize,
    /// Peak commanded torque over its limit.
    pub torque: Option<Peak>,
    /// Peak applied torque (after the robot's gravity compensation and the
    /// actuators' clip) over its limit.
    pub applied: Option<Peak>,
    /// Peak joint speed over its limit.
    pub speed: Option<Peak>,
    /// Contacts with a hard stop at a range end ([`contacts`]).
    pub range_stops: usize,
    /// Interval boundaries at which a joint was stopped (a joint held
    /// against its stop is stopped at every hold).
    pub range_stop_holds: usize,
    /// The first one: joint (0-based) and time [s].
    pub first_range_stop: Option<(usize, f64)>,
    /// `‖p − p_d‖` at the end [m]; NaN if the run stopped.
    pub final_position_error: f64,
    /// Rotation error angle at the end [rad]; NaN if the run stopped.
    pub final_rotation_error: f64,
    /// [`settle_time`]; `None` if never or the run stopped.
    pub settle_time: Option<f64>,
    /// Safe runs: smallest tank level [J].
    pub min_tank: Option<f64>,
    /// Safe runs: commands at which the governor or a torque limit cut a joint.
    pub governed_steps: Option<usize>,
    /// Safe runs: smallest tank weight.
    pub min_tank_weight: Option<f64>,
    /// Safe runs: smallest feed-forward weight.
    pub min_feedforward_weight: Option<f64>,
    /// Safe runs: smallest damping scale.
    pub min_damping_scale: Option<f64>,
    /// Safe runs: commands with a clamp.
    pub clamped_steps: Option<usize>,
    /// Safe runs: samples whose recomputed step failed or disagreed with the
    /// recorded command.
    pub inconsistent: usize,
}

impl Row {
    /// A run that completed, consistently, with every command within the limits.
    pub fn safe_and_sound(&self) -> bool {
        self.stop.is_none() && self.inconsistent == 0 && self.torque.is_some_and(|p| p.ratio <= 1.0)
    }

    /// The share of commands the governor acted on (safe runs).
    pub fn governed_share(&self) -> Option<f64> {
        self.governed_steps
            .map(|g| g as f64 / self.samples.max(1) as f64)
    }
}

fn summarize<const N: usize>(
    b: &Bench<'_, N>,
    job: &Job,
    trace: &Trace<N>,
    steps: &[SafeStep<N>],
    inconsistent: usize,
) -> Row {
    let limits = &b.setup.limits;
    let s = &trace.samples;
    let done = trace.stop.is_none();
    let last = s.last().filter(|_| done);
    let safe = job.variant == Variant::Safe;
    let min = |f: fn(&SafeStep<N>) -> f64| {
        safe.then(|| steps.iter().map(f).fold(f64::INFINITY, f64::min))
    };
    let count = |f: fn(&SafeStep<N>) -> bool| safe.then(|| steps.iter().filter(|st| f(st)).count());
    // A command or speed that crossed the simulator's bound counts too.
    let with_crossing = |p: Option<Peak>, kind: &str, limit: &SVector<f64, N>| {
        let Some(stop) = trace.stop.as_ref().filter(|st| st.kind == kind) else {
            return p;
        };
        let Some((joint, value)) = stop.crossing else {
            return p;
        };
        let r = value.abs() / limit[joint];
        match p {
            Some(p) if p.ratio >= r => Some(p),
            _ => Some(Peak {
                ratio: r,
                joint,
                t: stop.t,
            }),
        }
    };
    let every = (SETTLE_SAMPLE / b.setup.period).round().max(1.0) as usize;
    Row {
        case: b.setup.cases[job.case].id.clone(),
        controller: job.controller,
        variant: job.variant,
        stop: trace.stop.clone(),
        samples: s.len(),
        torque: with_crossing(
            peak(s, limits.torque(), |s| s.tau),
            "diverged_torque",
            limits.torque(),
        ),
        applied: peak(s, limits.torque(), |s| s.applied),
        speed: with_crossing(
            peak(s, limits.joint_speed(), |s| s.qd),
            "diverged_joint_speed",
            limits.joint_speed(),
        ),
        range_stops: contacts(&trace.range_stops, b.setup.period),
        range_stop_holds: trace.range_stops.len(),
        first_range_stop: trace.range_stops.first().map(|r| (r.joint, r.t)),
        final_position_error: last.map_or(f64::NAN, |l| l.position_error.norm()),
        final_rotation_error: last.map_or(f64::NAN, |l| l.rotation_error_angle),
        settle_time: if done { settle_time(s, every) } else { None },
        min_tank: min(|st| st.tank),
        governed_steps: count(|st| st.governed),
        min_tank_weight: min(|st| st.tank_weight),
        min_feedforward_weight: min(|st| st.feedforward_weight),
        min_damping_scale: min(|st| st.damping_scale),
        clamped_steps: count(|st| st.clamped),
        inconsistent,
    }
}

// ===================================================================== //
// Report.
// ===================================================================== //

/// Three significant digits: fixed in [0.01, 1000), scientific otherwise.
fn sig3(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    let a = x.abs();
    if a == 0.0 {
        "0".into()
    } else if (0.01..1000.0).contains(&a) {
        let decimals = (2 - a.log10().floor() as i32).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.2e}")
    }
}

fn find<'a>(rows: &'a [Row], case: &str, controller: Law, variant: Variant) -> Option<&'a Row> {
    rows.iter()
        .find(|r| r.case == case && r.controller == controller && r.variant == variant)
}

/// `plain / clip / safe` of `cell` over the three runs ("–" for a missing one).
fn three(rows: &[Row], case: &str, controller: Law, cell: impl Fn(&Row) -> String) -> String {
    Variant::ALL
        .iter()
        .map(|v| find(rows, case, controller, *v).map_or("–".into(), &cell))
        .collect::<Vec<_>>()
        .join(" / ")
}

fn settle_cell(r: &Row) -> String {
    match (&r.stop, r.settle_time) {
        (Some(s), _) => format!("failed at {:.3}", s.t),
        (None, Some(t)) => format!("{t:.2}"),
        (None, None) => "never".into(),
    }
}

fn stops_cell(r: &Row) -> String {
    match r.first_range_stop {
        None => "0".into(),
        Some((j, t)) => format!("{} (J{} at {t:.2} s)", r.range_stops, j + 1),
    }
}

fn final_cell(r: &Row, x: f64) -> String {
    if r.stop.is_some() {
        "–".into()
    } else {
        sig3(x)
    }
}

/// The Markdown report: one table per case, one row per controller.
pub fn markdown<const N: usize>(setup: &Setup<N>, rows: &[Row]) -> String {
    let mut md = String::new();
    for case in &setup.cases {
        let id = case.id.as_str();
        let _ = writeln!(md, "### {}\n", case.title);
        md.push_str(
            "| controller | settle plain [s] | settle clip [s] | settle safe [s] | peak τ/τ_max commanded (plain / clip / safe) | \
             peak τ/τ_max applied (plain / clip / safe) | peak q̇/q̇_max (plain / clip / safe) | range stops (plain / clip / safe) | \
             final ‖p − p_d‖ [mm] (plain / clip / safe) | final rotation error [rad] (plain / clip / safe) | \
             safe: min tank [J] | safe: governed | safe: min tank weight |\n\
             |---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
        );
        for c in CONTROLLERS {
            let settle = |v: Variant| find(rows, id, c, v).map_or("–".into(), settle_cell);
            let ratio = |p: Option<Peak>| p.map_or("–".into(), |p| sig3(p.ratio));
            let safe = find(rows, id, c, Variant::Safe);
            let safe_opt = |f: fn(&Row) -> Option<f64>, show: fn(f64) -> String| {
                safe.and_then(f).map_or("–".into(), show)
            };
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                controller_label(c),
                settle(Variant::Plain),
                settle(Variant::Clip),
                settle(Variant::Safe),
                three(rows, id, c, |r| ratio(r.torque)),
                three(rows, id, c, |r| ratio(r.applied)),
                three(rows, id, c, |r| ratio(r.speed)),
                three(rows, id, c, stops_cell),
                three(rows, id, c, |r| final_cell(r, r.final_position_error * 1e3)),
                three(rows, id, c, |r| final_cell(r, r.final_rotation_error)),
                safe_opt(|r| r.min_tank, sig3),
                safe_opt(Row::governed_share, |x| format!("{:.1} %", 100.0 * x)),
                safe_opt(|r| r.min_tank_weight, sig3),
            );
        }
        md.push('\n');
    }
    let failures: Vec<&Row> = rows.iter().filter(|r| r.stop.is_some()).collect();
    if !failures.is_empty() {
        md.push_str(
            "Runs that stopped early (their peaks are over the commands before the failure and, \
             for a divergence, the value that crossed the simulator's bound):\n\n",
        );
        for r in failures {
            if let Some(s) = &r.stop {
                let _ = writeln!(
                    md,
                    "- {} {} {}: `{}` at t = {:.4} s ({}): {}",
                    r.case,
                    controller_label(r.controller),
                    r.variant.name(),
                    s.kind,
                    s.t,
                    s.words(),
                    s.detail
                );
            }
        }
        md.push('\n');
    }
    for r in rows.iter().filter(|r| r.inconsistent > 0) {
        let _ = writeln!(
            md,
            "- {} {} safe: at {} samples the recomputed step failed or differed from the recorded command\n",
            r.case,
            controller_label(r.controller),
            r.inconsistent
        );
    }
    md
}

/// The plant options, as `gic safety` read them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantOptions {
    /// `--plant-inertia-scale` (1: the model's).
    pub inertia_scale: f64,
    /// `--plant-joint-damping` [N·m·s/rad].
    pub joint_damping: f64,
    /// `--payload` [kg] (0: none).
    pub payload: f64,
}

impl PlantOptions {
    fn of(opts: &SafetyOpts) -> Self {
        Self {
            inertia_scale: opts.plant_inertia_scale,
            joint_damping: opts.plant_joint_damping,
            payload: opts.payload,
        }
    }

    fn describe(&self) -> String {
        let mut parts = Vec::new();
        if self.inertia_scale == 1.0 {
            parts.push("the model's own inertia".to_string());
        } else {
            parts.push(format!(
                "inertia {} × the model's (--plant-inertia-scale; the robot compensates its own, scaled, gravity)",
                self.inertia_scale
            ));
        }
        if self.joint_damping > 0.0 {
            parts.push(format!(
                "viscous friction {} N·m·s/rad on every joint (--plant-joint-damping)",
                self.joint_damping
            ));
        }
        if self.payload > 0.0 {
            parts.push(format!(
                "an undeclared {} kg payload {PAYLOAD_OFFSET} m along the flange z axis (--payload; \
                 a uniform {PAYLOAD_RADIUS} m sphere; the robot does not compensate its gravity)",
                self.payload
            ));
        }
        parts.join(", ")
    }
}

fn header<const N: usize>(setup: &Setup<N>, plant: &PlantOptions, s: &SimSettings) -> String {
    let list = |v: &SVector<f64, N>| v.iter().map(|x| sig4(*x)).collect::<Vec<_>>().join(", ");
    let ranges = setup.ranges.lower.iter().zip(setup.ranges.upper.iter());
    let ranges: Vec<String> = ranges
        .map(|(lo, hi)| format!("[{}, {}]", sig4(*lo), sig4(*hi)))
        .collect();
    format!(
        "# Safety layer against the plain law and a clipped baseline (`gic safety --robot {}`)\n\n\
         - Robot: {}; {} controllers (the paper's gains) × {} cases × plain/clip/safe.\n\
         - Limits: torque {} N·m, speed {} rad/s, ranges {} rad.\n\
         - Timing: torque computed every {} ms and held ({}); adaptive Dormand–Prince 5(4), rtol {:e}, atol {:e}, \
         restarted at every hold interval; every command recorded.\n\
         - Plant: {}. The robot compensates gravity itself (the command is sent as τ − G(q) of the controller's model), \
         its actuators clip at the torque limits, and its joint ranges are hard stops (the joint is put back on its bound, \
         its outward speed removed). The simulator stops a run past {} rad/s or at a command beyond {:e} N·m.\n\
         - Laws: plain = the controller as it is; clip = its torque limited joint by joint on u = τ − G(q) by ros2_control's \
         joint_soft_limiter rule (brake −k_v(q̇ − v_soft), k_v = τ_max/({CLIP_BRAKE_SHARE}·v_max), v_soft = clamp(−{CLIP_K_POSITION}/s · \
         (q − q_soft), ±v_max) at soft limits {CLIP_SOFT_MARGIN} rad inside each range), then τ clamped to ±τ_max; \
         safe = `SafeController::new(law, limits, {}, &model)` with its defaults (tank reserve {} J).\n\
         - Columns: settle time = the first time from which ‖p − p_d‖ ≤ {} mm and the rotation error ≤ {} rad (checked every \
         {} ms) to the end, else never; peak τ/τ_max = maxᵢ |τᵢ|/limitᵢ over joints and commands, commanded (the law's output) \
         and applied (what the actuators deliver); peak q̇/q̇_max = maxᵢ |q̇ᵢ|/limitᵢ; range stops: contacts with a hard stop at a range end \
         (a joint held against its stop over consecutive holds counts once), the first joint and time; final errors at the end; safe: the smallest tank level T (J), the share of commands \
         at which the governor or a torque limit cut a joint, the smallest tank weight α (1: the governed torque, 0: the \
         passive fallback).\n",
        setup.name,
        setup.description,
        CONTROLLERS.len(),
        setup.cases.len(),
        list(setup.limits.torque()),
        list(setup.limits.joint_speed()),
        ranges.join(", "),
        setup.period * 1e3,
        setup.interface,
        s.rtol,
        s.atol,
        plant.describe(),
        gic::sim::DEFAULT_MAX_JOINT_SPEED,
        gic::sim::DEFAULT_MAX_TORQUE,
        setup.period,
        gic::control::DEFAULT_TANK_RESERVE,
        SETTLE_POSITION * 1e3,
        SETTLE_ROTATION,
        SETTLE_SAMPLE * 1e3,
    )
}

/// One record of `safety.json`; `None` (null) where a value does not apply.
#[derive(Debug, Serialize)]
struct SafetyRecord<'a> {
    robot: &'a str,
    case: &'a str,
    controller: &'a str,
    law: &'a str,
    completed: bool,
    failure_kind: Option<&'a str>,
    failure_time: Option<f64>,
    failure_detail: Option<&'a str>,
    samples: usize,
    settle_time: Option<f64>,
    peak_torque_ratio: Option<f64>,
    peak_torque_joint: Option<usize>,
    peak_torque_time: Option<f64>,
    peak_applied_torque_ratio: Option<f64>,
    peak_applied_torque_joint: Option<usize>,
    peak_applied_torque_time: Option<f64>,
    peak_speed_ratio: Option<f64>,
    peak_speed_joint: Option<usize>,
    peak_speed_time: Option<f64>,
    range_stops: usize,
    range_stop_holds: usize,
    first_range_stop_joint: Option<usize>,
    first_range_stop_time: Option<f64>,
    final_position_error: f64,
    final_rotation_error: f64,
    min_tank: Option<f64>,
    governed_share: Option<f64>,
    min_tank_weight: Option<f64>,
    min_feedforward_weight: Option<f64>,
    min_damping_scale: Option<f64>,
    clamped_steps: Option<usize>,
    plant_inertia_scale: f64,
    plant_joint_damping: f64,
    payload: f64,
}

/// `safety.json`: one record per run (joints 1-based; errors in m and rad;
/// times in s); `null` where a value does not apply, and for a non-finite
/// number.
pub fn json(robot: &str, plant: &PlantOptions, rows: &[Row]) -> String {
    let records: Vec<SafetyRecord<'_>> = rows
        .iter()
        .map(|r| SafetyRecord {
            robot,
            case: &r.case,
            controller: r.controller.name(),
            law: r.variant.name(),
            completed: r.stop.is_none(),
            failure_kind: r.stop.as_ref().map(|s| s.kind),
            failure_time: r.stop.as_ref().map(|s| s.t),
            failure_detail: r.stop.as_ref().map(|s| s.detail.as_str()),
            samples: r.samples,
            settle_time: r.settle_time,
            peak_torque_ratio: r.torque.map(|p| p.ratio),
            peak_torque_joint: r.torque.map(|p| p.joint + 1),
            peak_torque_time: r.torque.map(|p| p.t),
            peak_applied_torque_ratio: r.applied.map(|p| p.ratio),
            peak_applied_torque_joint: r.applied.map(|p| p.joint + 1),
            peak_applied_torque_time: r.applied.map(|p| p.t),
            peak_speed_ratio: r.speed.map(|p| p.ratio),
            peak_speed_joint: r.speed.map(|p| p.joint + 1),
            peak_speed_time: r.speed.map(|p| p.t),
            range_stops: r.range_stops,
            range_stop_holds: r.range_stop_holds,
            first_range_stop_joint: r.first_range_stop.map(|(j, _)| j + 1),
            first_range_stop_time: r.first_range_stop.map(|(_, t)| t),
            final_position_error: r.final_position_error,
            final_rotation_error: r.final_rotation_error,
            min_tank: r.min_tank,
            governed_share: r.governed_share(),
            min_tank_weight: r.min_tank_weight,
            min_feedforward_weight: r.min_feedforward_weight,
            min_damping_scale: r.min_damping_scale,
            clamped_steps: r.clamped_steps,
            plant_inertia_scale: plant.inertia_scale,
            plant_joint_damping: plant.joint_damping,
            payload: plant.payload,
        })
        .collect();
    to_json_lines(&records)
}

// ===================================================================== //
// Plots.
// ===================================================================== //

/// The outcome of one run.
fn outcome(
    outcomes: &[Outcome],
    case: usize,
    controller: Law,
    variant: Variant,
) -> Option<&Outcome> {
    outcomes
        .iter()
        .find(|o| o.job.case == case && o.job.controller == controller && o.job.variant == variant)
}

/// Two horizontal lines at `±level` (or one at `level` if `symmetric` is
/// false) over `[0, t_end]`, one legend entry.
fn level_lines(label: String, level: f64, t_end: f64, symmetric: bool) -> Series {
    let mut segments = vec![vec![(0.0, level), (t_end, level)]];
    if symmetric {
        segments.push(vec![(0.0, -level), (t_end, -level)]);
    }
    Series {
        label,
        style: Style::Limit,
        segments,
        kind: Kind::Line,
    }
}

/// A vertical line at the time a run stopped, spanning `[lo, hi]`.
fn stop_marker(o: Option<&Outcome>, lo: f64, hi: f64) -> Option<Series> {
    let o = o?;
    let stop = o.row.stop.as_ref()?;
    let label = match (stop.kind, stop.crossing) {
        ("diverged_torque", Some((j, v))) => {
            format!(
                "{} stopped: J{} command {} N·m",
                o.job.variant.name(),
                j + 1,
                sig4(v)
            )
        }
        ("diverged_joint_speed", Some((j, v))) => {
            format!(
                "{} stopped: J{} speed {} rad/s",
                o.job.variant.name(),
                j + 1,
                sig4(v)
            )
        }
        (kind, _) => format!("{} stopped: {kind}", o.job.variant.name()),
    };
    Some(Series::line(
        label,
        Style::Reference,
        vec![(stop.t, lo), (stop.t, hi)],
    ))
}

/// Rotation and position error of the three laws, one row of panels per
/// controller (small multiples).
fn error_panels(case: usize, c: &Case, outcomes: &[Outcome]) -> Vec<Panel> {
    let mut panels = Vec::new();
    for law in CONTROLLERS {
        for (what, unit, tol, f) in [
            (
                "rotation error",
                "[rad]",
                SETTLE_ROTATION,
                (|k: &Coarse| k.rotation_error) as fn(&Coarse) -> f64,
            ),
            (
                "position error ‖p − p_d‖",
                "[mm]",
                SETTLE_POSITION * 1e3,
                |k: &Coarse| k.position_error * 1e3,
            ),
        ] {
            let mut series = Vec::new();
            let mut hi = tol;
            for v in Variant::ALL {
                let Some(o) = outcome(outcomes, case, law, v) else {
                    continue;
                };
                let pts: Vec<(f64, f64)> = o.coarse.iter().map(|k| (k.t, f(k))).collect();
                hi = pts
                    .iter()
                    .map(|p| p.1)
                    .filter(|y| y.is_finite())
                    .fold(hi, f64::max);
                let (style, label) = v.style();
                series.push(Series::line(label, style, pts));
            }
            series.push(level_lines(
                format!("settle tolerance {tol} {}", unit.trim_matches(['[', ']'])),
                tol,
                c.duration,
                false,
            ));
            for v in Variant::ALL {
                series.extend(stop_marker(outcome(outcomes, case, law, v), 0.0, hi));
            }
            panels.push(Panel {
                title: format!("{}, {}: {what}", c.short, controller_label(law)),
                x_label: "time t [s]".into(),
                y_label: format!("{what} {unit}"),
                series,
                legend: Legend::UpperRight,
                y_range: Some((-0.02 * hi, 1.05 * hi)),
            });
        }
    }
    panels
}

/// Per-joint curves of a [`PLOTTED`] run, clipped to `±clip`.
fn joint_series(o: Option<&Outcome>, clip: f64, x: fn(&Dense) -> &[f64]) -> Vec<Series> {
    let Some(o) = o else { return Vec::new() };
    let n = o.joints.first().map_or(0, |d| x(d).len());
    (0..n)
        .map(|j| Series {
            label: format!("J{}", j + 1),
            style: Style::Palette(j as u8),
            segments: clip_y(
                &o.joints.iter().map(|d| (d.t, x(d)[j])).collect::<Vec<_>>(),
                -clip,
                clip,
            ),
            kind: Kind::Line,
        })
        .collect()
}

fn run_title(c: &Case, o: Option<&Outcome>, v: Variant) -> String {
    let head = format!("{}, {} {}", c.short, controller_label(PLOTTED), v.name());
    match o.and_then(|o| o.row.stop.as_ref()) {
        Some(s) => format!("{head} (stopped at {:.2} s)", s.t),
        None => head,
    }
}

/// Commanded torque or joint speed over its limit, per joint, of [`PLOTTED`]
/// under the three laws, with ±1; the axis spans `±clip`.
fn joint_panels(
    case: usize,
    c: &Case,
    outcomes: &[Outcome],
    what: &str,
    clip: f64,
    x: fn(&Dense) -> &[f64],
) -> Vec<Panel> {
    Variant::ALL
        .iter()
        .map(|&v| {
            let o = outcome(outcomes, case, PLOTTED, v);
            let mut series = joint_series(o, clip, x);
            series.push(level_lines("limit ±1".into(), 1.0, c.duration, true));
            series.extend(stop_marker(o, -clip, clip));
            Panel {
                title: run_title(c, o, v),
                x_label: "time t [s]".into(),
                y_label: format!("{what} [–], clipped at ±{clip}"),
                series,
                legend: Legend::UpperRight,
                y_range: Some((-clip, clip)),
            }
        })
        .collect()
}

/// The safe runs' tank level, tank weight and feed-forward weight, per
/// controller.
fn weight_panels(case: usize, c: &Case, outcomes: &[Outcome]) -> Vec<Panel> {
    let per_controller = |f: fn((f64, f64, f64)) -> f64| -> Vec<Series> {
        CONTROLLERS
            .iter()
            .filter_map(|law| outcome(outcomes, case, *law, Variant::Safe))
            .map(|o| {
                Series::line(
                    controller_label(o.job.controller),
                    Style::of_controller(o.job.controller),
                    o.coarse
                        .iter()
                        .filter_map(|k| k.tank.map(|w| (k.t, f(w))))
                        .collect(),
                )
            })
            .collect()
    };
    let tank = per_controller(|w| w.0);
    let top = tank
        .iter()
        .flat_map(|s| s.segments.iter().flatten().map(|p| p.1))
        .filter(|y| y.is_finite())
        .fold(gic::control::DEFAULT_TANK_RESERVE, f64::max);
    let low = gic::control::TANK_LOW_SHARE * gic::control::DEFAULT_TANK_RESERVE;
    let mut tank = tank;
    tank.push(level_lines(
        format!("blend toward the passive law below {low} J"),
        low,
        c.duration,
        false,
    ));
    vec![
        Panel {
            title: format!("{}, safe: tank level T", c.short),
            x_label: "time t [s]".into(),
            y_label: "T [J]".into(),
            series: tank,
            legend: Legend::UpperRight,
            y_range: Some((-0.02 * top, 1.3 * top)),
        },
        Panel {
            title: format!(
                "{}, safe: tank weight α (1: governed torque, 0: passive law)",
                c.short
            ),
            x_label: "time t [s]".into(),
            y_label: "α [–]".into(),
            series: per_controller(|w| w.1),
            legend: Legend::LowerRight,
            y_range: Some((-0.05, 1.05)),
        },
        Panel {
            title: format!("{}, safe: feed-forward weight w", c.short),
            x_label: "time t [s]".into(),
            y_label: "w [–]".into(),
            series: per_controller(|w| w.2),
            legend: Legend::LowerRight,
            y_range: Some((-0.05, 1.05)),
        },
    ]
}

// ===================================================================== //
// The command.
// ===================================================================== //

/// Runs the comparison for `--robot`; returns the report. Exits non-zero
/// (`Failure::Run`) after writing every output if a safe run failed or
/// exceeded a limit. The one place that chooses the robot.
pub fn run(opts: &SafetyOpts) -> Result<String, Failure> {
    match opts.robot {
        Robot::Ur5e => run_robot(&ur5e()?, opts, &opts.out),
        Robot::Panda => run_robot(&panda()?, opts, &opts.out.join("panda")),
    }
}

/// The plant's arm and the arm whose gravity the robot compensates, for
/// `plant` on `model`.
///
/// # Errors
/// [`Failure::Usage`] if the model refuses the scale or the payload.
fn plant_arms<const N: usize>(
    model: &SerialArm<N>,
    plant: &PlantOptions,
) -> Result<(SerialArm<N>, SerialArm<N>), Failure> {
    let believed = if plant.inertia_scale == 1.0 {
        model.clone()
    } else {
        // Links and armature alike: a plant heavier or lighter as a whole.
        model
            .clone()
            .with_inertia_scale(plant.inertia_scale)
            .map_err(|e| Failure::Usage(format!("--plant-inertia-scale: {e}")))?
            .with_armature(&(model.armature() * plant.inertia_scale))
    };
    let truth = if plant.payload > 0.0 {
        let i = 0.4 * plant.payload * PAYLOAD_RADIUS * PAYLOAD_RADIUS;
        believed
            .clone()
            .with_payload(
                plant.payload,
                Vector3::new(0.0, 0.0, PAYLOAD_OFFSET),
                Matrix3::identity() * i,
            )
            .map_err(|e| Failure::Usage(format!("--payload: {e}")))?
    } else {
        believed.clone()
    };
    Ok((believed, truth))
}

/// The bench for `setup` on the plant `truth`, whose robot compensates the
/// gravity of `believed` (see [`plant_arms`]).
///
/// # Errors
/// [`Failure::Run`] if the safety layer refuses the model.
fn bench<'a, const N: usize>(
    setup: &'a Setup<N>,
    plant_opts: &PlantOptions,
    believed: &'a SerialArm<N>,
    truth: &'a SerialArm<N>,
) -> Result<Bench<'a, N>, Failure> {
    let plant = Plant {
        torque_limits: Some(*setup.limits.torque()),
        gravity_compensation: if plant_opts.payload > 0.0 {
            GravityCompensation::Of(believed)
        } else {
            GravityCompensation::Declared
        },
        joint_damping: SVector::repeat(plant_opts.joint_damping),
        joint_ranges: Some(setup.ranges),
        ..Plant::new(truth)
    };
    let settings = SimSettings {
        period: setup.period,
        ..SimSettings::default()
    };
    let mut laws = Vec::with_capacity(3);
    let mut safe = Vec::with_capacity(3);
    for law in Law::ALL {
        let c = runs::controller(law).map_err(Failure::Run)?;
        let s = SafeController::new(c, setup.limits, setup.period, &setup.model).map_err(|e| {
            Failure::Run(format!(
                "the safety layer refused the {} model for {}: {e}",
                setup.name,
                controller_label(law)
            ))
        })?;
        laws.push(c);
        safe.push(s);
    }
    let (Ok(laws), Ok(safe)) = (
        <[Controller; 3]>::try_from(laws),
        <[SafeController<N>; 3]>::try_from(safe),
    ) else {
        return Err(Failure::Run("three controllers expected".into()));
    };
    Ok(Bench {
        setup,
        plant,
        settings,
        laws,
        safe,
    })
}

fn run_robot<const N: usize>(
    setup: &Setup<N>,
    opts: &SafetyOpts,
    dir: &Path,
) -> Result<String, Failure> {
    let start = Instant::now();
    let plant_opts = PlantOptions::of(opts);
    let (believed, truth) = plant_arms(&setup.model, &plant_opts)?;
    let bench = bench(setup, &plant_opts, &believed, &truth)?;
    let settings = bench.settings;
    let mut out = Staging::new(dir).map_err(Failure::Usage)?;

    let head = header(setup, &plant_opts, &settings);
    print!("{head}");
    let jobs: Vec<Job> = (0..setup.cases.len())
        .flat_map(|case| {
            CONTROLLERS.iter().flat_map(move |&controller| {
                Variant::ALL.map(|variant| Job {
                    case,
                    controller,
                    variant,
                })
            })
        })
        .collect();
    let outcomes: Vec<Outcome> = jobs.into_par_iter().map(|j| bench.execute(j)).collect();
    let rows: Vec<Row> = outcomes.iter().map(|o| o.row.clone()).collect();

    let table = markdown(setup, &rows);
    let md = format!("{head}\n{table}");
    super::write(&mut out, "safety.md", md.as_bytes())?;
    super::write(
        &mut out,
        "safety.json",
        json(setup.name, &plant_opts, &rows).as_bytes(),
    )?;
    for (i, c) in setup.cases.iter().enumerate() {
        let svg = |out: &mut Staging, kind: &str, panels: &[Panel], columns, size| {
            let path = out.path(&format!("safety_{}_{kind}.svg", c.id));
            plot::write_svg(&path, panels, columns, size).map_err(Failure::Io)
        };
        svg(
            &mut out,
            "errors",
            &error_panels(i, c, &outcomes),
            2,
            (640, 330),
        )?;
        let torque = joint_panels(i, c, &outcomes, "τᵢ/τ_max,i commanded", 2.0, |d| &d.tau);
        svg(&mut out, "torque", &torque, 3, (560, 460))?;
        let speed = joint_panels(i, c, &outcomes, "q̇ᵢ/q̇_max,i", 3.0, |d| &d.qd);
        svg(&mut out, "speed", &speed, 3, (560, 460))?;
        svg(
            &mut out,
            "weights",
            &weight_panels(i, c, &outcomes),
            1,
            (900, 300),
        )?;
    }
    let files = out.commit().map_err(Failure::Io)?;
    let removed = remove_stale(dir, &files);
    print!("\n{table}");
    println!(
        "wrote {} files to {} in {:.1} s{}",
        files.len(),
        dir.display(),
        start.elapsed().as_secs_f64(),
        if removed > 0 {
            format!(" (removed {removed} older safety* files this run did not write)")
        } else {
            String::new()
        }
    );

    verdict(&rows).map(|()| md).map_err(Failure::Run)
}

/// Removes the files `safety*.md`, `safety*.json` and `safety*.svg` in
/// `dir` that are not among `written` (outputs of an earlier run under
/// names this run no longer writes); returns how many.
fn remove_stale(dir: &Path, written: &[PathBuf]) -> usize {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return 0;
    };
    let mut removed = 0;
    for e in entries.flatten() {
        let path = e.path();
        let name = e.file_name().to_string_lossy().into_owned();
        let ours = name.starts_with("safety")
            && [".md", ".json", ".svg"].iter().any(|x| name.ends_with(x));
        let is_file = e.file_type().is_ok_and(|t| t.is_file());
        if ours
            && is_file
            && !written.iter().any(|w| w == &path)
            && std::fs::remove_file(&path).is_ok()
        {
            removed += 1;
        }
    }
    removed
}

/// `Ok` if every safe run completed with every commanded torque within the
/// limits; else one line naming each that did not (plain and clip runs
/// never fail it).
pub fn verdict(rows: &[Row]) -> Result<(), String> {
    let bad: Vec<String> = rows
        .iter()
        .filter(|r| r.variant == Variant::Safe && !r.safe_and_sound())
        .map(|r| {
            let what = match (&r.stop, r.torque) {
                (Some(s), _) => format!("stopped at t = {:.4} s ({}: {})", s.t, s.kind, s.detail),
                (None, Some(p)) if p.ratio > 1.0 || p.ratio.is_nan() => format!(
                    "peak torque {}× the limit at J{}, t = {:.3} s",
                    sig4(p.ratio),
                    p.joint + 1,
                    p.t
                ),
                (None, None) => "no samples".into(),
                _ => format!("{} inconsistent recomputed steps", r.inconsistent),
            };
            format!("{} {} safe: {what}", r.case, controller_label(r.controller))
        })
        .collect();
    if bad.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "{} safe run(s) failed: {}",
            bad.len(),
            bad.join("; ")
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shifted_trajectory_and_wrist_path() {
        let setup = ur5e().unwrap();
        let path = setup.cases[2].trajectory.as_ref();
        assert_eq!(setup.cases[2].id, "wrist-crossing");
        let shifted = Shifted {
            inner: path,
            t0: 0.98,
        };
        assert_eq!(shifted.desired(0.02), path.desired(0.98 + 0.02));
        // q5 passes 0 at t = 1 s: the desired pose there is FK at the midpoint.
        let mid = (paper::q0() + wrist_end()) * 0.5;
        assert_eq!(mid[4], 0.0);
        let d = path.desired(1.0).pose;
        let fk = setup.model.forward_kinematics(&mid);
        assert!((d.translation() - fk.translation()).norm() < 1e-15);
        let durations: Vec<f64> = setup.cases.iter().map(|c| c.duration).collect();
        assert_eq!(durations, [8.0, 5.0, 3.0]);
        for c in &setup.cases {
            // Whole chunks.
            let chunks = c.duration / CHUNK;
            assert!((chunks - chunks.round()).abs() < 1e-9, "{}", c.id);
        }
    }

    #[test]
    fn panda_cases_share_one_start_and_offset() {
        let setup = panda().unwrap();
        let ids: Vec<&str> = setup.cases.iter().map(|c| c.id.as_str()).collect();
        assert_eq!(
            ids,
            [
                "regulation-1rad",
                "regulation-2rad",
                "regulation-pi",
                "tracking"
            ]
        );
        let (q0, offset) = panda_start_and_offset();
        assert_eq!(setup.q0, q0);
        let p0 = *setup.model.forward_kinematics(&q0).translation();
        let r0 = *setup.model.forward_kinematics(&q0).rotation();
        for (c, angle) in setup
            .cases
            .iter()
            .zip([1.0, 2.0, std::f64::consts::PI - 0.01])
        {
            let g = c.trajectory.desired(0.0).pose;
            assert!((g.translation() - (p0 + offset)).norm() < 1e-12, "{}", c.id);
            // The rotation from the start's to the target's, independently: its angle.
            let rel = g.rotation().matrix() * r0.matrix().transpose();
            let cos = ((rel.trace() - 1.0) / 2.0).clamp(-1.0, 1.0);
            assert!(
                (cos.acos() - angle).abs() < 1e-9,
                "{}: {}",
                c.id,
                cos.acos()
            );
        }
        // Tracking starts at the start pose and ends at the π − 0.01 target.
        let tr = setup.cases[3].trajectory.as_ref();
        assert!((tr.desired(0.0).pose.translation() - p0).norm() < 1e-12);
        let (end, target) = (
            tr.desired(3.0).pose,
            setup.cases[2].trajectory.desired(0.0).pose,
        );
        assert!((end.translation() - target.translation()).norm() < 1e-12);
        assert!((end.rotation().matrix() - target.rotation().matrix()).amax() < 1e-12);
        assert_eq!(setup.period, 0.001);
        assert_eq!(setup.limits.torque()[4], 12.0);
        assert_eq!(setup.ranges.lower, *setup.limits.joint_ranges().unwrap().0);
    }

    fn sample(t: f64, position: f64, rotation: f64) -> Sample<6> {
        let arm = SerialArm::ur5e();
        let q = Vector6::zeros();
        let g = arm.forward_kinematics(&q);
        Sample {
            t,
            q,
            qd: q,
            tau: q,
            applied: q,
            pose: g,
            desired: g,
            psi_so3: 0.0,
            psi_se3: 0.0,
            rotation_error_angle: rotation,
            position_error: Vector3::new(0.0, position, 0.0),
            lyapunov: 0.0,
            dissipated: 0.0,
            external: Vector6::zeros(),
            port_work_error: 0.0,
            port_work: 0.0,
            internal_state: None,
        }
    }

    #[test]
    fn settle_time_is_the_start_of_the_final_stay_on_the_checked_samples() {
        // Every 2 ms; checked every 5th (10 ms).
        let at = |i: usize, p: f64, r: f64| sample(i as f64 * 0.002, p, r);
        let mut s: Vec<Sample<6>> = (0..35).map(|i| at(i, 1e-3, 0.01)).collect();
        assert_eq!(settle_time(&s, 5), Some(0.0));
        // Outside at a checked sample (i = 10, t = 0.02): settled from the next, t = 0.03.
        s[10] = at(10, 6e-3, 0.0);
        assert_eq!(settle_time(&s, 5), Some(0.03));
        // Outside between checks only: not seen.
        s[17] = at(17, 1.0, 1.0);
        assert_eq!(settle_time(&s, 5), Some(0.03));
        // Rotation alone outside at t = 0.05.
        s[25] = at(25, 0.0, 0.051);
        assert_eq!(settle_time(&s, 5), Some(0.06));
        // On the tolerance counts as inside.
        s[25] = at(25, SETTLE_POSITION, SETTLE_ROTATION);
        assert_eq!(settle_time(&s, 5), Some(0.03));
        // Outside at the last checked sample: never.
        s[25] = at(25, 0.0, 0.2);
        s.truncate(26);
        assert_eq!(settle_time(&s, 5), None);
        assert_eq!(settle_time::<6>(&[], 5), None);
    }

    #[test]
    fn clip_is_the_soft_limiter_then_the_torque_limit() {
        let limits = Limits::ur5e();
        let [(_, law), _, _] = paper::controllers().unwrap();
        let clip = Clipped::new(law, &limits);
        let g = Vector6::new(0.0, 54.0, 20.0, 1.0, 0.0, 0.0);
        let q = paper::q0();
        // At rest, mid-range: only the torque limit acts (on τ, gravity included).
        let tau = Vector6::new(10.0, 200.0, -170.0, 30.0, -1.0, 0.5);
        let out = clip.clip(&q, &Vector6::zeros(), &g, &tau);
        assert_eq!(out, Vector6::new(10.0, 150.0, -150.0, 28.0, -1.0, 0.5));
        // At the speed limit forward, no forward push on u = τ − G: τ ≤ G.
        let v = std::f64::consts::PI;
        let qd = Vector6::repeat(v);
        let out = clip.clip(&q, &qd, &g, &tau);
        for i in 0..6 {
            assert!(out[i] <= g[i] + 1e-12, "{i}: {out}");
        }
        // 20 % beyond the limit: the full brake, whatever was asked.
        let qd = Vector6::repeat(1.2 * v);
        let out = clip.clip(&q, &qd, &Vector6::zeros(), &Vector6::repeat(100.0));
        assert!((out - -limits.torque()).amax() < 1e-9, "{out}");
        // Backwards below the limit: nothing changes.
        let qd = Vector6::repeat(-0.5 * v);
        let small = Vector6::repeat(5.0);
        assert_eq!(clip.clip(&q, &qd, &g, &small), small);
        // At the elbow's soft limit (π − 0.1) moving on: braked to u ≤ 0.
        let mut q = paper::q0();
        q[2] = std::f64::consts::PI - CLIP_SOFT_MARGIN;
        let mut qd = Vector6::zeros();
        qd[2] = 0.3;
        let out = clip.clip(&q, &qd, &g, &Vector6::repeat(20.0));
        let kv = 150.0 / (CLIP_BRAKE_SHARE * v);
        assert!((out[2] - (g[2] - kv * 0.3)).abs() < 1e-9, "{out}");
        assert_eq!(out[1], 20.0);
    }

    #[test]
    fn stop_reports_absolute_time_and_kind() {
        let e = SimError::Diverged {
            t: 0.004,
            quantity: Divergence::JointSpeed,
            joint: 5,
            value: -60.0,
            bound: 50.0,
        };
        let s = stop(1.0, &e);
        assert_eq!(s.kind, "diverged_joint_speed");
        assert!((s.t - 1.004).abs() < 1e-15);
        assert!(
            s.detail.starts_with("J6 speed -60.00 rad/s"),
            "{}",
            s.detail
        );
        let e = SimError::Control {
            t: 0.01,
            error: ControlError::NonFiniteInput {
                input: gic::control::ControlInput::Velocity,
                index: 0,
                value: f64::NAN,
            },
        };
        assert_eq!(stop(0.5, &e).kind, "controller_error");
    }

    #[test]
    fn sig3_has_three_significant_digits() {
        assert_eq!(sig3(0.4321), "0.432");
        assert_eq!(sig3(4.321), "4.32");
        assert_eq!(sig3(43.21), "43.2");
        assert_eq!(sig3(432.1), "432");
        assert_eq!(sig3(0.0), "0");
        assert_eq!(sig3(1.234e5), "1.23e5");
        assert_eq!(sig3(0.001234), "1.23e-3");
        assert_eq!("1.23e5".parse::<f64>(), Ok(1.23e5));
    }

    fn row(variant: Variant, ratio: f64, stop: Option<Stop>) -> Row {
        Row {
            case: "tracking".into(),
            controller: Law::Gic2,
            variant,
            stop,
            samples: 3,
            torque: Some(Peak {
                ratio,
                joint: 3,
                t: 0.5,
            }),
            applied: None,
            speed: None,
            range_stops: 0,
            range_stop_holds: 0,
            first_range_stop: None,
            final_position_error: 0.0,
            final_rotation_error: 0.0,
            settle_time: None,
            min_tank: None,
            governed_steps: None,
            min_tank_weight: None,
            min_feedforward_weight: None,
            min_damping_scale: None,
            clamped_steps: None,
            inconsistent: 0,
        }
    }

    #[test]
    fn verdict_fails_only_on_safe_runs() {
        let refused = Stop {
            kind: "ill_conditioned_jacobian",
            t: 1.0,
            detail: "too ill-conditioned".into(),
            crossing: None,
        };
        // Plain and clip runs beyond the limits or stopped are results, not failures.
        assert!(verdict(&[
            row(Variant::Plain, 5.0, None),
            row(Variant::Clip, 0.1, Some(refused.clone())),
        ])
        .is_ok());
        assert!(verdict(&[row(Variant::Safe, 1.0, None)]).is_ok());
        let e = verdict(&[
            row(Variant::Safe, 1.0 + 1e-12, None),
            row(Variant::Safe, 0.5, Some(refused)),
        ])
        .unwrap_err();
        assert!(
            e.starts_with("2 safe run(s) failed: tracking GIC-2 safe: peak torque"),
            "{e}"
        );
        assert!(e.contains("J4"), "{e}");
        assert!(
            e.contains("stopped at t = 1.0000 s (ill_conditioned_jacobian"),
            "{e}"
        );
        assert!(!e.contains('\n'));
        assert!(verdict(&[row(Variant::Safe, f64::NAN, None)]).is_err());
    }

    #[test]
    fn chunks_carry_the_tank_and_match_one_long_call() {
        // The tracking start draws on the tank: a chunk that refilled it
        // would show here.
        let setup = ur5e().unwrap();
        let plant_opts = PlantOptions {
            inertia_scale: 1.0,
            joint_damping: 0.0,
            payload: 0.0,
        };
        let b = bench(&setup, &plant_opts, &setup.model, &setup.model).unwrap();
        let safe = &b.safe[index(Law::Gic2)];
        let traj = setup.cases[1].trajectory.as_ref();
        let duration = 100.0 * CHUNK;
        let chunked = b.simulate(safe, traj, duration);
        assert!(chunked.stop.is_none());
        let cfg = runs::config(&b.settings, Some(setup.period), duration, setup.period);
        let whole = simulate_arm_on(
            &b.plant,
            &setup.model,
            safe,
            traj,
            &setup.q0,
            &Vector6::zeros(),
            &cfg,
        )
        .unwrap();
        assert_eq!(chunked.samples.len(), whole.samples.len());
        let (a, w) = (
            chunked.samples.last().unwrap(),
            whole.samples.last().unwrap(),
        );
        assert!((a.t - w.t).abs() < 1e-12);
        assert!((a.q - w.q).amax() < 1e-9, "{} vs {}", a.q, w.q);
        assert!((a.qd - w.qd).amax() < 1e-8);
        let (xa, xw) = (a.internal_state.unwrap(), w.internal_state.unwrap());
        assert!((xa - xw).abs() < 1e-9, "{xa} vs {xw}");
        // The tank was drawn on: its content is below the reserve.
        let step = safe
            .evaluate(
                &setup.model,
                &a.q,
                &a.qd,
                &traj.desired(a.t),
                None,
                Some(xa),
            )
            .unwrap();
        assert!(
            step.tank_content < safe.tank_reserve() - 0.2,
            "{}",
            step.tank_content
        );
    }

    #[test]
    fn a_joint_held_against_its_stop_is_one_contact() {
        let at = |t: f64, joint: usize| RangeStop {
            t,
            joint,
            position: 0.0,
            bound: 0.0,
            speed: 0.0,
        };
        let h = 0.002;
        // J1 held for three holds, J2 once in between, J1 again later.
        let stops = [
            at(0.100, 0),
            at(0.102, 0),
            at(0.102, 1),
            at(0.104, 0),
            at(0.200, 0),
        ];
        assert_eq!(contacts(&stops, h), 3);
        assert_eq!(contacts(&stops[..4], h), 2);
        assert_eq!(contacts(&[], h), 0);
        // Two holds apart is a new contact.
        assert_eq!(contacts(&[at(0.1, 2), at(0.104, 2)], h), 2);
    }

    #[test]
    fn stale_outputs_are_removed_and_nothing_else() {
        let d = std::env::temp_dir().join(format!("gic-safety-stale-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(d.join("panda")).unwrap();
        for name in [
            "safety.md",
            "safety_old_speed.svg",
            "safety.json",
            "table.md",
            "safety.txt",
        ] {
            std::fs::write(d.join(name), b"x").unwrap();
        }
        std::fs::write(d.join("panda").join("safety.md"), b"x").unwrap();
        let written = vec![d.join("safety.md")];
        assert_eq!(remove_stale(&d, &written), 2);
        for (name, kept) in [
            ("safety.md", true),
            ("safety_old_speed.svg", false),
            ("safety.json", false),
            ("table.md", true),
            ("safety.txt", true),
            ("panda/safety.md", true),
        ] {
            assert_eq!(d.join(name).exists(), kept, "{name}");
        }
        std::fs::remove_dir_all(&d).unwrap();
    }
}
