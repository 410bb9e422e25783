//! Actuator and joint limits: the plain data the safety layer enforces.

use nalgebra::{SVector, Vector6};

use crate::control::error::{ControlError, LimitField};

/// Per-joint limits of an `N`-joint arm (6 by default): torque (N·m), joint
/// speed (rad/s) and, optionally, torque rate (N·m/s). Every value finite
/// and > 0.
///
/// ```
/// use gic::control::Limits;
/// use gic::nalgebra::{SVector, Vector6};
///
/// let ur5e = Limits::ur5e();
/// assert_eq!(ur5e.torque()[3], 28.0);
/// // A torque-rate limit as Franka's controllers use (1000 N·m/s), off by default.
/// let limited = ur5e.with_torque_rate(Vector6::repeat(1000.0))?;
/// assert_eq!(limited.torque_rate(), Some(&Vector6::repeat(1000.0)));
/// assert!(Limits::new(Vector6::repeat(10.0), Vector6::repeat(-1.0)).is_err());
/// # Ok::<(), gic::control::ControlError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits<const N: usize = 6> {
    torque: SVector<f64, N>,
    joint_speed: SVector<f64, N>,
    torque_rate: Option<SVector<f64, N>>,
}

/// The first entry that is not finite and > 0, as a [`ControlError::BadLimit`].
fn positive<const N: usize>(
    v: &SVector<f64, N>,
    what: LimitField,
) -> Result<SVector<f64, N>, ControlError> {
    match v.iter().position(|x| !(x.is_finite() && *x > 0.0)) {
        Some(joint) => Err(ControlError::BadLimit {
            what,
            joint: Some(joint),
            value: v[joint],
        }),
        None => Ok(*v),
    }
}

impl<const N: usize> Limits<N> {
    /// Limits from per-joint torque (N·m) and joint-speed (rad/s) bounds,
    /// applied symmetrically (`|τ_i| ≤ torque_i`, `|q̇_i| ≤ joint_speed_i`).
    ///
    /// # Errors
    /// [`ControlError::BadLimit`] naming the first entry that is not finite
    /// and > 0.
    pub fn new(
        torque: SVector<f64, N>,
        joint_speed: SVector<f64, N>,
    ) -> Result<Self, ControlError> {
        Ok(Self {
            torque: positive(&torque, LimitField::Torque)?,
            joint_speed: positive(&joint_speed, LimitField::JointSpeed)?,
            torque_rate: None,
        })
    }

    /// Add a per-joint torque-rate limit (N·m/s): between two consecutive
    /// [`SafeController::step`](super::SafeController::step) calls the torque
    /// moves by at most `rate_i · period`.
    ///
    /// # Errors
    /// [`ControlError::BadLimit`] for an entry that is not finite and > 0.
    pub fn with_torque_rate(mut self, rate: SVector<f64, N>) -> Result<Self, ControlError> {
        self.torque_rate = Some(positive(&rate, LimitField::TorqueRate)?);
        Ok(self)
    }

    /// Torque limits (N·m).
    pub fn torque(&self) -> &SVector<f64, N> {
        &self.torque
    }

    /// Joint-speed limits (rad/s).
    pub fn joint_speed(&self) -> &SVector<f64, N> {
        &self.joint_speed
    }

    /// Torque-rate limits (N·m/s), if set.
    pub fn torque_rate(&self) -> Option<&SVector<f64, N>> {
        self.torque_rate.as_ref()
    }
}

impl Limits<6> {
    /// The UR5e's published limits (REFERENCE §7): torque 150, 150, 150, 28,
    /// 28, 28 N·m (base, shoulder, elbow, wrists 1–3) and π rad/s (180°/s)
    /// on every joint. No torque-rate limit.
    pub fn ur5e() -> Self {
        Self {
            torque: Vector6::new(150.0, 150.0, 150.0, 28.0, 28.0, 28.0),
            joint_speed: Vector6::repeat(core::f64::consts::PI),
            torque_rate: None,
        }
    }
}
