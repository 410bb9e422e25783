use core::fmt;

use crate::control::ControlError;
use crate::robot::RobotError;

/// Why a simulation stopped early or could not start.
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
    /// The controller refused the state (e.g. an ill-conditioned `J_b`).
    Control(ControlError),
    /// The arm model refused the state (forward dynamics).
    Robot(RobotError),
}

impl From<ControlError> for SimError {
    fn from(e: ControlError) -> Self {
        Self::Control(e)
    }
}

impl From<RobotError> for SimError {
    fn from(e: RobotError) -> Self {
        Self::Robot(e)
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
            Self::Control(e) => write!(f, "controller: {e}"),
            Self::Robot(e) => write!(f, "arm model: {e}"),
        }
    }
}

impl std::error::Error for SimError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Control(e) => Some(e),
            Self::Robot(e) => Some(e),
            _ => None,
        }
    }
}
