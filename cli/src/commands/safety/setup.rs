//! `gic safety`'s settings, the three variants of a law, and the robots
//! with their cases.

use crate::args::{Law, Model};
use crate::arm_source::{self, Arm, PANDA_BASE, PANDA_START, PANDA_TIP, TARGET_OFFSET};
use crate::failure::Failure;
use crate::runs;
use gic::control::Limits;
use gic::nalgebra::{SVector, Vector3, Vector6};
use gic::robot::SerialArm;
use gic::sim::{paper, JointPath, JointRanges, Trajectory, Wall};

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
/// The torque and speed plots show a command every this many seconds (every
/// command at 500 Hz, every other one at 1 kHz).
pub(super) const DENSE_PLOT_PERIOD: f64 = 0.002;
/// The controller whose torques and speeds are plotted.
pub(super) const PLOTTED: Law = Law::Gic2;

pub use crate::variant::Variant;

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
    /// A run-time case (`--runtime`): its gain changes and surface.
    pub runtime: Option<Runtime>,
}

/// What a run-time case (`--runtime`, `runtime.rs`) changes besides its
/// target.
#[derive(Debug, Clone, PartialEq)]
pub struct Runtime {
    /// The translational stiffness [N/m] from each time [s] on, in time
    /// order (empty: the law's own gains throughout).
    pub stiffness: Vec<(f64, f64)>,
    /// The surface the tool presses on.
    pub wall: Option<Wall>,
    /// When the last change is requested [s].
    pub last_request: f64,
}

/// A robot as the comparison runs it.
pub struct Setup<const N: usize> {
    /// Name in the outputs (`ur5e`, `panda`, a URDF file's stem).
    pub name: String,
    /// The options that choose it, for the report's title (`--robot ur5e`).
    pub option: String,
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

pub(super) fn regulation_title(angle: &str, duration: f64) -> String {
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
            runtime: None,
        },
        Case {
            id: "tracking".into(),
            title: format!("tracking (the paper's 2 s cubic, {TRACKING_DURATION} s)"),
            short: "tracking".into(),
            trajectory: Box::new(paper::tracking_trajectory(&model)),
            duration: TRACKING_DURATION,
            runtime: None,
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
            runtime: None,
        },
    ];
    Ok(Setup {
        name: "ur5e".into(),
        option: "--robot ur5e".into(),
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
    let cases = arm_cases(&base, &model);
    Ok(Setup {
        name: "panda".into(),
        option: "--robot panda".into(),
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

/// The cases of an arm other than the UR5e, from `base`'s start to its
/// target position: regulation with the target rotated by 1, 2 and π − 0.01
/// rad about (1,1,1)/√3 ([`REGULATION_DURATION`] each), and tracking.
fn arm_cases<const N: usize>(base: &paper::Case<N>, model: &SerialArm<N>) -> Vec<Case> {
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
            trajectory: Box::new(base.with_rotation_angle(angle).regulation(model)),
            duration: REGULATION_DURATION,
            runtime: None,
        });
    }
    cases.push(Case {
        id: "tracking".into(),
        title: format!("tracking (2 s cubic to the π − 0.01 rad target, {TRACKING_DURATION} s)"),
        short: "tracking".into(),
        trajectory: Box::new(base.tracking(model)),
        duration: TRACKING_DURATION,
        runtime: None,
    });
    cases
}

/// Numbers as `(a, b, c)`.
fn tuple(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| format!("{x}")).collect();
    format!("({})", parts.join(", "))
}

/// A URDF arm (`--urdf`, or the Panda with `--q0`, `--target-position` or
/// `--armature`): its URDF's limits and ranges ([`Limits::from_arm`]) and
/// `armature` (default [`runs::ARMATURE`]) on every joint, 1 kHz, the
/// Panda's cases from `arm`'s start to its target position.
///
/// # Errors
/// [`Failure::Usage`] naming the file if its limits are unusable (a
/// missing `effort` or `velocity`, say) or it gives no joint ranges.
pub fn of_arm<const N: usize>(
    arm: &Arm<N>,
    option: String,
    armature: Option<f64>,
) -> Result<Setup<N>, Failure> {
    let limits = Limits::from_arm(&arm.arm)
        .map_err(|e| Failure::Usage(format!("{}: its URDF limits: {e}", arm.origin)))?;
    let ranges = JointRanges::of_arm(&arm.arm).ok_or_else(|| {
        Failure::Usage(format!(
            "{}: the chain's joints carry no <limit lower upper>, which gic safety needs",
            arm.origin
        ))
    })?;
    let a = armature.unwrap_or(runs::ARMATURE);
    let model = arm.arm.clone().with_armature(&SVector::repeat(a));
    let q0 = arm.case.q0;
    let target = arm.case.target_position;
    Ok(Setup {
        name: arm.name.clone(),
        option,
        description: format!(
            "{}, {N} joints + {a} kg·m² armature per joint, from q0 = {} rad, target position {} m",
            arm.origin,
            tuple(q0.as_slice()),
            tuple(target.as_slice()),
        ),
        cases: arm_cases(&arm.case, &model),
        model,
        limits,
        ranges,
        period: 0.001,
        interface: "a 1 kHz torque interface",
        q0,
    })
}
