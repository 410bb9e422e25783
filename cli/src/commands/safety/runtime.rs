//! `gic safety --runtime`: targets and gains changed at run time (issue
//! 23.2), from the robot's start at rest:
//!
//! - `jump`: at [`JUMP_AT`] the target jumps [`JUMP_POSITION`] m along the
//!   base x axis and [`JUMP_ANGLE`] rad about (1, 1, 1)/√3 (body frame);
//!   [`JUMP_DURATION`] s.
//! - `stiffness`: the tool pressed on a surface [`SURFACE_GAP`] m below it
//!   (normal +z, [`SURFACE_STIFFNESS`] N/m, [`SURFACE_DAMPING`] N·s/m), the
//!   target [`SURFACE_TARGET_DEPTH`] m behind the surface; the translational
//!   stiffness [`SOFT`] N/m, [`STIFF`] N/m from [`STIFF_AT`] s and [`SOFT`]
//!   again from [`SOFT_AGAIN_AT`] s (set with
//!   [`SafeController::set_controller`](gic::control::SafeController::set_controller));
//!   [`STIFFNESS_DURATION`] s.
//! - `stream`: a target stream at [`STREAM_RATE`] Hz, zero-order held,
//!   along [`STREAM_LENGTH`] m of the base y axis over [`STREAM_TIME`] s;
//!   [`STREAM_DURATION`] s.
//!
//! The safe runs call `SafeController::step` once per period (the applied
//! target and gains are its state); the plain and clip laws take the
//! requested target and gains as they come.

use super::setup::{Case, Runtime};
use crate::failure::Failure;
use gic::control::{Controller, Desired, Potential};
use gic::nalgebra::{Matrix3, SVector, Unit, UnitQuaternion, Vector3};
use gic::robot::SerialArm;
use gic::se3::Pose;
use gic::sim::{Trajectory, Wall};

/// The jump's time [s].
pub const JUMP_AT: f64 = 0.5;
/// The jump's translation along the base x axis [m].
pub const JUMP_POSITION: f64 = 0.1;
/// The jump's rotation about (1, 1, 1)/√3 [rad] (30°).
pub const JUMP_ANGLE: f64 = std::f64::consts::PI / 6.0;
/// Length of the jump run [s].
pub const JUMP_DURATION: f64 = 6.0;
/// The soft translational stiffness [N/m].
pub const SOFT: f64 = 100.0;
/// The stiff translational stiffness [N/m].
pub const STIFF: f64 = 1000.0;
/// When the stiffness steps up [s].
pub const STIFF_AT: f64 = 1.0;
/// When it steps back down [s].
pub const SOFT_AGAIN_AT: f64 = 2.5;
/// Length of the stiffness run [s].
pub const STIFFNESS_DURATION: f64 = 4.0;
/// The surface's distance below the tool at the start [m].
pub const SURFACE_GAP: f64 = 0.01;
/// The target's depth behind the surface [m].
pub const SURFACE_TARGET_DEPTH: f64 = 0.02;
/// The surface's stiffness [N/m].
pub const SURFACE_STIFFNESS: f64 = 1e4;
/// The surface's damping [N·s/m].
pub const SURFACE_DAMPING: f64 = 200.0;
/// The stream's rate [Hz].
pub const STREAM_RATE: f64 = 10.0;
/// The stream's length along the base y axis [m].
pub const STREAM_LENGTH: f64 = 0.2;
/// The stream's time [s].
pub const STREAM_TIME: f64 = 2.0;
/// Length of the stream run [s].
pub const STREAM_DURATION: f64 = 6.0;

/// `law` with the translational stiffness `k·I` (N/m): `K_p` of GIC-1, the
/// `K_b` block of GIC-2's and GIC-2*'s `K_ξ`; the rotational stiffness,
/// `K_d` and the null-space damping kept.
///
/// # Errors
/// [`Failure::Run`] if the law refuses the gains.
pub fn with_translational_stiffness(law: &Controller, k: f64) -> Result<Controller, Failure> {
    let kb = Matrix3::identity() * k;
    let set_block = |mut k_xi: gic::nalgebra::Matrix6<f64>| {
        k_xi.fixed_view_mut::<3, 3>(0, 0).copy_from(&kb);
        k_xi
    };
    let potential = match *law.potential() {
        Potential::LieGroup { kr, .. } => Potential::LieGroup { kp: kb, kr },
        Potential::LieAlgebra { k_xi } => Potential::LieAlgebra {
            k_xi: set_block(k_xi),
        },
        Potential::LieAlgebraExact { k_xi } => Potential::LieAlgebraExact {
            k_xi: set_block(k_xi),
        },
    };
    Controller::new(potential, *law.kd())
        .and_then(|c| c.with_null_space_damping(law.null_space_damping()))
        .map_err(|e| Failure::Run(format!("translational stiffness {k} N/m: {e}")))
}

/// The law's gains phases for `case`: `(from [s], law)`, the first from 0.
///
/// # Errors
/// As [`with_translational_stiffness`].
pub fn phases(case: &Case, law: &Controller) -> Result<Vec<(f64, Controller)>, Failure> {
    match case.runtime.as_ref().filter(|r| !r.stiffness.is_empty()) {
        None => Ok(vec![(0.0, *law)]),
        Some(r) => r
            .stiffness
            .iter()
            .map(|(t, k)| with_translational_stiffness(law, *k).map(|c| (*t, c)))
            .collect(),
    }
}

/// A target at rest that is `before` until `at`, then `after`.
struct Jump {
    before: Pose,
    after: Pose,
    at: f64,
}

impl Trajectory for Jump {
    fn desired(&self, t: f64) -> Desired {
        // The period's rounding: a command at k·h ≥ at − 1e-9 sees the jump.
        Desired::at_rest(if t < self.at - 1e-9 {
            self.before
        } else {
            self.after
        })
    }
}

/// The [`STREAM_RATE`] stream along base y, held between samples.
struct Stream {
    start: Pose,
}

impl Trajectory for Stream {
    fn desired(&self, t: f64) -> Desired {
        let held = (t * STREAM_RATE + 1e-9).floor() / STREAM_RATE;
        let s = (held / STREAM_TIME).clamp(0.0, 1.0);
        Desired::at_rest(Pose::new(
            *self.start.rotation(),
            self.start.translation() + Vector3::new(0.0, STREAM_LENGTH * s, 0.0),
        ))
    }
}

/// The three run-time cases from `q0` at rest on `model`.
///
/// # Errors
/// [`Failure::Run`] if the surface cannot be built.
pub fn cases<const N: usize>(
    model: &SerialArm<N>,
    q0: &SVector<f64, N>,
) -> Result<Vec<Case>, Failure> {
    let start = model.forward_kinematics(q0);
    let p = *start.translation();
    let axis = Unit::new_normalize(Vector3::new(1.0, 1.0, 1.0));
    let turn = UnitQuaternion::from_axis_angle(&axis, JUMP_ANGLE).to_rotation_matrix();
    let goal = Pose::new(
        *start.rotation() * turn,
        p + Vector3::new(JUMP_POSITION, 0.0, 0.0),
    );
    let z = Vector3::z();
    let wall = Wall::new(p - z * SURFACE_GAP, z, SURFACE_STIFFNESS, SURFACE_DAMPING)
        .map_err(|e| Failure::Run(format!("the stiffness case's surface: {e}")))?;
    let pressed = Pose::new(
        *start.rotation(),
        p - z * (SURFACE_GAP + SURFACE_TARGET_DEPTH),
    );
    Ok(vec![
        Case {
            id: "jump".into(),
            title: format!(
                "target jump ({} cm along x and 30° about (1,1,1)/√3 at t = {JUMP_AT} s, {JUMP_DURATION} s)",
                JUMP_POSITION * 100.0
            ),
            short: "target jump".into(),
            trajectory: Box::new(Jump {
                before: start,
                after: goal,
                at: JUMP_AT,
            }),
            duration: JUMP_DURATION,
            runtime: Some(Runtime {
                stiffness: Vec::new(),
                wall: None,
                last_request: JUMP_AT,
            }),
        },
        Case {
            id: "stiffness".into(),
            title: format!(
                "stiffness step {SOFT} → {STIFF} N/m at t = {STIFF_AT} s and back at {SOFT_AGAIN_AT} s, pressing on a surface \
                 {} cm below the tool ({SURFACE_STIFFNESS:e} N/m), the target {} cm behind it ({STIFFNESS_DURATION} s)",
                SURFACE_GAP * 100.0,
                SURFACE_TARGET_DEPTH * 100.0
            ),
            short: "stiffness step".into(),
            trajectory: Box::new(Jump {
                before: pressed,
                after: pressed,
                at: 0.0,
            }),
            duration: STIFFNESS_DURATION,
            runtime: Some(Runtime {
                stiffness: vec![(0.0, SOFT), (STIFF_AT, STIFF), (SOFT_AGAIN_AT, SOFT)],
                wall: Some(wall),
                last_request: SOFT_AGAIN_AT,
            }),
        },
        Case {
            id: "stream".into(),
            title: format!(
                "{STREAM_RATE} Hz target stream, zero-order held, {} cm along y over {STREAM_TIME} s ({STREAM_DURATION} s)",
                STREAM_LENGTH * 100.0
            ),
            short: "10 Hz stream".into(),
            trajectory: Box::new(Stream { start }),
            duration: STREAM_DURATION,
            runtime: Some(Runtime {
                stiffness: Vec::new(),
                wall: None,
                last_request: STREAM_TIME,
            }),
        },
    ])
}
