use core::fmt;

use crate::control::ControlError;
use crate::robot::RobotError;

/// Which bound of a [`Plant`](super::Plant) a diverging run crossed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Divergence {
    /// A joint speed `|q̇ⱼ|` above [`Plant::max_joint_speed`](super::Plant::max_joint_speed) (rad/s).
    JointSpeed,
    /// A commanded torque `|τⱼ|` above [`Plant::max_torque`](super::Plant::max_torque) (N·m).
    Torque,
}

/// Why a simulation stopped early or could not start.
///
/// Every variant except [`SimError::InvalidConfig`] carries the simulated
/// time `t` (s) at which the run failed ([`SimError::time`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SimError {
    /// A configuration value is out of range; the text says which.
    InvalidConfig(&'static str),
    /// The adaptive integrator wanted a step below its floor at time `t`.
    StepSizeTooSmall {
        /// Time reached.
        t: f64,
        /// The step size that was refused.
        h: f64,
    },
    /// The adaptive integrator used its step budget at time `t`.
    MaxStepsExceeded {
        /// Time reached.
        t: f64,
        /// The budget.
        steps: usize,
    },
    /// A fixed-step integration produced NaN or infinity at time `t`.
    NonFinite {
        /// Time of the bad value.
        t: f64,
    },
    /// The controller refused the state at time `t` (e.g. an
    /// ill-conditioned `J_b`).
    Control {
        /// Time of the refused evaluation (an interval start, a sample, or an
        /// integrator stage).
        t: f64,
        /// What the controller reported.
        error: ControlError,
    },
    /// The arm model refused the state at time `t` (forward dynamics or the
    /// gravity passes of the plant's compensation).
    Robot {
        /// Time of the refused evaluation.
        t: f64,
        /// What the model reported.
        error: RobotError,
    },
    /// The run blew up: at time `t` joint `joint` (0-based) had a speed or a
    /// commanded torque above the plant's bound, or a non-finite one.
    Diverged {
        /// First time the bound was seen exceeded (an interval boundary, a
        /// recorded sample or an integrator stage), s.
        t: f64,
        /// Which bound.
        quantity: Divergence,
        /// The joint (0-based) with the largest magnitude (the first
        /// non-finite entry, if any).
        joint: usize,
        /// Its signed value (rad/s or N·m); `|value| > bound` or non-finite.
        value: f64,
        /// The bound it exceeded.
        bound: f64,
    },
    /// Joint `joint` (0-based) was past an end of its range at time `t`, on
    /// a plant whose ranges fail the run
    /// ([`AtRange::Fail`](super::AtRange::Fail)).
    JointRange {
        /// The interval boundary at which it was seen (s).
        t: f64,
        /// The joint, 0-based.
        joint: usize,
        /// Its position (rad).
        position: f64,
        /// Its range (rad).
        lower: f64,
        /// Its range (rad).
        upper: f64,
    },
}

impl SimError {
    /// The simulated time (s) at which the run failed; `None` only for
    /// [`SimError::InvalidConfig`], which is raised before time starts.
    pub fn time(&self) -> Option<f64> {
        match *self {
            Self::InvalidConfig(_) => None,
            Self::StepSizeTooSmall { t, .. }
            | Self::MaxStepsExceeded { t, .. }
            | Self::NonFinite { t }
            | Self::Control { t, .. }
            | Self::Robot { t, .. }
            | Self::Diverged { t, .. }
            | Self::JointRange { t, .. } => Some(t),
        }
    }
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::InvalidConfig(why) => write!(f, "invalid simulation configuration: {why}"),
            Self::StepSizeTooSmall { t, h } => {
                write!(f, "step size {h:e} below the minimum at t = {t}")
            }
            Self::MaxStepsExceeded { t, steps } => {
                write!(f, "more than {steps} integrator steps, stopped at t = {t}")
            }
            Self::NonFinite { t } => write!(f, "state became NaN or infinite at t = {t}"),
            Self::Control { t, error } => write!(f, "controller at t = {t}: {error}"),
            Self::Robot { t, error } => write!(f, "arm model at t = {t}: {error}"),
            Self::Diverged {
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
                write!(
                    f,
                    "diverged at t = {t}: joint {joint} {what} {value:e} {unit} exceeds the bound {bound:e} {unit}"
                )
            }
            Self::JointRange {
                t,
                joint,
                position,
                lower,
                upper,
            } => write!(
                f,
                "joint {joint} at {position} rad left its range [{lower}, {upper}] rad at t = {t} s"
            ),
        }
    }
}

impl std::error::Error for SimError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Control { error, .. } => Some(error),
            Self::Robot { error, .. } => Some(error),
            _ => None,
        }
    }
}
