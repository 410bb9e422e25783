use core::fmt;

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
        }
    }
}

impl std::error::Error for SimError {}
