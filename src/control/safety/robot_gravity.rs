//! Which gravity the robot adds to the command it is sent, and so what the
//! layer sends ([`SafeStep::command`](super::SafeStep::command)) and what its
//! torque-rate limit bounds (REFERENCE §7: UR's `direct_torque` and
//! libfranka both add gravity themselves).

/// The gravity the robot itself adds to the command it receives.
///
/// - UR `direct_torque` (PolyScope 5.23 / 10.10 on): the controller adds the
///   gravity of the arm and of the payload set on the pendant (or by
///   `set_target_payload`): [`RobotGravity::ArmAndPayload`] when the
///   model's payload is the one set on the robot, [`RobotGravity::Arm`]
///   when the robot was told no payload.
/// - libfranka (`τ_d`, gravity excluded): the robot adds its links' gravity
///   and that of the load given to `setLoad`: [`RobotGravity::ArmAndPayload`]
///   if the model's payload was also given to `setLoad`, else
///   [`RobotGravity::Arm`].
/// - A joint-torque interface without gravity compensation, or a simulator
///   without it: [`RobotGravity::None`].
///
/// ```
/// use gic::control::{Controller, Desired, Limits, Potential, RobotGravity, SafeController};
/// use gic::robot::SerialArm;
/// use gic::nalgebra::{Matrix3, Matrix6, Vector3, Vector6};
///
/// let arm = SerialArm::ur5e()
///     .with_armature(&Vector6::repeat(0.1))
///     .with_payload(1.0, Vector3::new(0.0, 0.0, 0.05), Matrix3::identity() * 1e-3)?;
/// let k = Matrix3::identity() * 100.0;
/// let law = Controller::new(Potential::lie_algebra(k, k), Matrix6::identity() * 50.0)?;
/// let mut safe = SafeController::new(law, Limits::ur5e(), 0.002, &arm)?
///     .with_robot_gravity(RobotGravity::Arm);
/// let q = Vector6::new(0.2, -0.5, 0.4, 0.6, -0.5, 0.2);
/// let step = safe.step(&arm, &q, &Vector6::zeros(), &Desired::at_rest(arm.forward_kinematics(&q)))?;
/// // A robot that holds only its links is sent the payload's gravity too.
/// assert_eq!(step.command(RobotGravity::Arm), step.tau - step.arm_gravity);
/// assert_eq!(step.command(RobotGravity::ArmAndPayload), step.gravity_compensated());
/// assert_eq!(step.command(RobotGravity::None), step.tau);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RobotGravity {
    /// The robot adds the gravity of its own links only (MuJoCo's
    /// `gravcomp`, a robot not told of the payload): send `τ − G_arm(q)`,
    /// so the payload's gravity is in the command.
    Arm,
    /// The robot adds the gravity of its links and of the payload it was
    /// told of, the model's: send `τ − G(q)`. The default, as
    /// [`SafeStep::gravity_compensated`](super::SafeStep::gravity_compensated).
    #[default]
    ArmAndPayload,
    /// The robot adds nothing: send `τ`.
    None,
}
