//! Actuator and joint limits: the plain data the safety layer enforces.

use nalgebra::{SVector, Vector6};

use crate::control::error::{ControlError, LimitField};
use crate::robot::SerialArm;

/// Per-joint limits of an `N`-joint arm (6 by default): torque (N·m), joint
/// speed (rad/s), optionally torque rate (N·m/s) and joint position ranges
/// (rad). Torque, speed and rate values finite and > 0.
///
/// ```
/// use gic::control::Limits;
/// use gic::nalgebra::{SVector, Vector6};
///
/// let ur5e = Limits::ur5e();
/// assert_eq!(ur5e.torque()[3], 28.0);
/// // ±2π on every joint, ±π on the elbow (UR's joint_limits.yaml).
/// let (lower, upper) = ur5e.joint_ranges().unwrap();
/// assert_eq!((lower[2], upper[2]), (-std::f64::consts::PI, std::f64::consts::PI));
/// // A torque-rate limit as Franka's controllers use (1000 N·m/s), off by default.
/// let limited = ur5e.with_torque_rate(Vector6::repeat(1000.0))?;
/// assert_eq!(limited.torque_rate(), Some(&Vector6::repeat(1000.0)));
/// assert!(Limits::new(Vector6::repeat(10.0), Vector6::repeat(-1.0)).is_err());
/// # Ok::<(), gic::control::ControlError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Limits<const N: usize = 6> {
    torque: SVector<f64, N>,
    joint_speed: SVector<f64, N>,
    torque_rate: Option<SVector<f64, N>>,
    ranges: Option<(SVector<f64, N>, SVector<f64, N>)>,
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
    /// applied symmetrically (`|τ_i| ≤ torque_i`, `|q̇_i| ≤ joint_speed_i`);
    /// no torque-rate limit and no position ranges.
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
            ranges: None,
        })
    }

    /// The limits of a URDF arm ([`SerialArm::limit_arrays`]): its joints'
    /// `effort` (N·m) and `velocity` (rad/s), and its `lower`/`upper`
    /// position bounds (rad) as the joint ranges (a continuous joint has
    /// none: `±∞`).
    ///
    /// ```
    /// use gic::control::Limits;
    /// use gic::robot::SerialArm;
    ///
    /// let xml = include_str!("../../../tests/data/panda.urdf");
    /// let panda = SerialArm::<7>::from_urdf(xml, "panda_link0", "panda_link8")?;
    /// let limits = Limits::from_arm(&panda)?;
    /// assert_eq!(limits.torque()[4], 12.0);
    /// assert_eq!(limits.joint_ranges().unwrap().0[5], -0.0175);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    ///
    /// # Errors
    /// [`ControlError::BadLimit`] (`Torque`) for an arm without URDF limits
    /// (value NaN), and as [`Limits::new`] and
    /// [`Limits::with_joint_ranges`] for the values it carries (a missing
    /// effort or velocity is `+∞`, refused).
    pub fn from_arm(arm: &SerialArm<N>) -> Result<Self, ControlError> {
        let (lower, upper, velocity, effort) =
            arm.limit_arrays().ok_or(ControlError::BadLimit {
                what: LimitField::Torque,
                joint: None,
                value: f64::NAN,
            })?;
        Self::new(SVector::from(effort), SVector::from(velocity))?
            .with_joint_ranges(SVector::from(lower), SVector::from(upper))
    }

    /// Add a per-joint torque-rate limit (N·m/s): between two consecutive
    /// [`SafeController::step`](super::SafeController::step) calls the torque
    /// moves by at most `rate_i · period`, from the layer's stated initial
    /// torque at the first step ([`InitialTorque`](super::InitialTorque)).
    ///
    /// # Errors
    /// [`ControlError::BadLimit`] for an entry that is not finite and > 0.
    pub fn with_torque_rate(mut self, rate: SVector<f64, N>) -> Result<Self, ControlError> {
        self.torque_rate = Some(positive(&rate, LimitField::TorqueRate)?);
        Ok(self)
    }

    /// Add joint position ranges (rad): `lower_i < upper_i`, `±∞` for a
    /// joint without one (a continuous joint). The layer keeps each joint
    /// inside its range ([`SafeController`](super::SafeController)'s
    /// barrier and governor).
    ///
    /// # Errors
    /// [`ControlError::BadLimit`] (`JointRange`) naming the first joint whose
    /// `lower` is NaN or not below its `upper` (the value is `lower`).
    pub fn with_joint_ranges(
        mut self,
        lower: SVector<f64, N>,
        upper: SVector<f64, N>,
    ) -> Result<Self, ControlError> {
        // NaN compares as not below.
        if let Some(j) =
            (0..N).find(|&j| lower[j].partial_cmp(&upper[j]) != Some(core::cmp::Ordering::Less))
        {
            return Err(ControlError::BadLimit {
                what: LimitField::JointRange,
                joint: Some(j),
                value: lower[j],
            });
        }
        self.ranges = Some((lower, upper));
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

    /// Joint position ranges `(lower, upper)` (rad), if set.
    pub fn joint_ranges(&self) -> Option<(&SVector<f64, N>, &SVector<f64, N>)> {
        self.ranges.as_ref().map(|(l, u)| (l, u))
    }
}

impl Limits<6> {
    /// The UR5e's published limits (REFERENCE §7): torque 150, 150, 150, 28,
    /// 28, 28 N·m (base, shoulder, elbow, wrists 1–3), π rad/s (180°/s) on
    /// every joint, and the position ranges of UR's `joint_limits.yaml`:
    /// ±2π on every joint but the elbow, ±π there. No torque-rate limit.
    pub fn ur5e() -> Self {
        let two_pi = 2.0 * core::f64::consts::PI;
        let pi = core::f64::consts::PI;
        Self {
            torque: Vector6::new(150.0, 150.0, 150.0, 28.0, 28.0, 28.0),
            joint_speed: Vector6::repeat(pi),
            torque_rate: None,
            ranges: Some((
                Vector6::new(-two_pi, -two_pi, -pi, -two_pi, -two_pi, -two_pi),
                Vector6::new(two_pi, two_pi, pi, two_pi, two_pi, two_pi),
            )),
        }
    }

    /// The UR10e's published limits (UR's "max joint torques" article for
    /// the e-Series and its technical specification, as carried by UR's ROS 2
    /// description `config/ur10e/joint_limits.yaml`): torque 330, 330, 150,
    /// 56, 56, 56 N·m (base, shoulder, elbow, wrists 1–3), 120°/s (2π/3
    /// rad/s) on the base and shoulder and 180°/s (π rad/s) on the others,
    /// and the position ranges ±2π, the elbow ±π. UR publishes no
    /// torque-rate limit.
    ///
    /// ```
    /// use gic::control::Limits;
    /// let ur10e = Limits::ur10e();
    /// assert_eq!(ur10e.torque()[0], 330.0);
    /// assert!((ur10e.joint_speed()[1] - 120f64.to_radians()).abs() < 1e-15);
    /// assert!(ur10e.torque_rate().is_none());
    /// ```
    pub fn ur10e() -> Self {
        let two_pi = 2.0 * core::f64::consts::PI;
        let pi = core::f64::consts::PI;
        let slow = 2.0 * pi / 3.0;
        Self {
            torque: Vector6::new(330.0, 330.0, 150.0, 56.0, 56.0, 56.0),
            joint_speed: Vector6::new(slow, slow, pi, pi, pi, pi),
            torque_rate: None,
            ranges: Some((
                Vector6::new(-two_pi, -two_pi, -pi, -two_pi, -two_pi, -two_pi),
                Vector6::new(two_pi, two_pi, pi, two_pi, two_pi, two_pi),
            )),
        }
    }
}

impl Limits<7> {
    /// Franka Emika Panda's published limits (Franka's control-parameter
    /// documentation and libfranka's `rate_limiting.h`, REFERENCE §7): torque
    /// 87, 87, 87, 87, 12, 12, 12 N·m, joint speed 2.175 (joints 1–4) and
    /// 2.61 (joints 5–7) rad/s, torque rate 1000 N·m/s (libfranka aborts a
    /// torque command that changes faster), and the position ranges of the
    /// documentation (the same as `franka_description`'s URDF). The rate
    /// bounds the command libfranka is sent, `τ_d = τ − G`
    /// ([`RobotGravity::ArmAndPayload`](super::RobotGravity::ArmAndPayload),
    /// the default; [`RobotGravity::Arm`](super::RobotGravity::Arm) when the
    /// payload was not given to `setLoad`).
    ///
    /// ```
    /// use gic::control::Limits;
    /// let panda = Limits::franka_panda();
    /// assert_eq!(panda.torque()[4], 12.0);
    /// assert_eq!(panda.torque_rate().unwrap()[0], 1000.0);
    /// assert_eq!(panda.joint_ranges().unwrap().1[3], -0.0698);
    /// ```
    pub fn franka_panda() -> Self {
        let s = |v: [f64; 7]| SVector::<f64, 7>::from(v);
        Self {
            torque: s([87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0]),
            joint_speed: s([2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61]),
            torque_rate: Some(SVector::repeat(1000.0)),
            ranges: Some((
                s([
                    -2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973,
                ]),
                s([2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973]),
            )),
        }
    }
}
