//! Geometric impedance control on SE(3): the error functions, potentials and
//! elastic forces of GIC-1 (Lie group) and GIC-2 (Lie algebra, as published
//! and with the exact gradient, GIC-2*), the velocity error and its
//! feed-forward derivative, the control law and the Lyapunov function.
//!
//! Notation follows the paper: `g_de = g_d⁻¹ g`, `g_ed = g_de⁻¹`,
//! `ξ_de = log(g_de) = [b; ψ]`, body twists `V = [v; ω]`,
//! `e_V = V − Ad_{g_ed} V_d`. Derivations and the test behind each claim are
//! in `proofs-notes/control.md`.
//!
//! ```
//! use gic::control::{Controller, Desired, Potential};
//! use gic::robot::SerialArm;
//! use gic::nalgebra::{Matrix3, Matrix6, Vector6};
//!
//! let arm = SerialArm::ur5e();
//! let k = Matrix3::identity() * 100.0;
//! let gic1 = Controller::new(Potential::lie_group(k, k), Matrix6::identity() * 50.0)?;
//! let q = Vector6::new(0.2, -0.5, 0.4, 0.6, -0.5, 0.2);
//! let target = Desired::at_rest(arm.forward_kinematics(&Vector6::new(0.3, -0.6, 0.5, 0.5, -0.6, 0.1)));
//! let tau = gic1.torque(&arm, &q, &Vector6::zeros(), &target)?;
//! // At rest the Lyapunov function is the potential alone.
//! let v = gic1.lyapunov(&arm, &q, &Vector6::zeros(), &target)?;
//! let p = gic1.potential_energy(&arm.forward_kinematics(&q), &target.pose);
//! assert!(tau.iter().all(|t| t.is_finite()) && (v - p).abs() <= 1e-12 * p);
//! # Ok::<(), gic::control::ControlError>(())
//! ```

mod error;
mod gains;
mod law;
mod lu;
mod potential;
mod redundant;
pub mod safety;
mod stiffness;
mod velocity;

pub use error::{ControlError, ControlInput, Gain, GainDefect, LimitField, MAX_CONTROL_PERIOD};
pub use gains::{scaled_paper_gains, ScaledGains, PAPER_DAMPING, PAPER_STIFFNESS};
pub use law::{Controller, Desired, Step, DEFAULT_MIN_CONDITIONING};
pub use potential::{f_g1, f_g2, f_g2_exact, p_1, p_2, psi_1, psi_2, psi_so3, Potential};
pub use redundant::{dynamically_consistent_inverse, Posture, DEFAULT_NULL_SPACE_DAMPING};
pub use safety::{
    conditioning, sampled_stability_limit, InitialTorque, Limits, RobotGravity, SafeController,
    SafeStep, BARRIER_SHARE, BARRIER_WIDTH, DEFAULT_BLEND_OFF, DEFAULT_BLEND_ON,
    DEFAULT_ELASTIC_SHARE, DEFAULT_SAMPLING_MARGIN, DEFAULT_TANK_RESERVE, GOVERNOR_GAIN,
    GOVERNOR_RANGE_MARGIN, GOVERNOR_SPEED_SHARE, IMPACT_BRAKE_SHARE, ISO_TS_15066_HAND_ENERGY,
    MIN_DAMPING_SCALE, MODAL_TARGET_SHARE, NULL_SPACE_SHARE, RANGE_DAMPING_SHARE,
    RATE_BRAKE_INERTIA_SHARE, SPEED_GUARD_ONSET, SPEED_GUARD_SHARE, TANK_LOW_SHARE, TANK_TOP_SHARE,
};
pub use stiffness::{
    match_lie_algebra, match_lie_group, match_stiffness, MatchedGains, StiffnessError,
    STIFFNESS_TOLERANCE,
};
pub use velocity::{desired_acceleration_star, desired_velocity_star, velocity_error};
