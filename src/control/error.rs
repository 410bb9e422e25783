use core::fmt;

/// Which gain matrix a [`ControlError::BadGain`] refers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Gain {
    /// Translational stiffness `K_p` of the Lie-group potential `P₁`.
    Kp,
    /// Rotational stiffness `K_R` of the Lie-group potential `P₁`.
    KR,
    /// Stiffness `K_ξ` of the Lie-algebra potential `P₂`.
    KXi,
    /// Damping `K_d`.
    Kd,
}

impl fmt::Display for Gain {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Kp => "K_p",
            Self::KR => "K_R",
            Self::KXi => "K_ξ",
            Self::Kd => "K_d",
        })
    }
}

/// Why a controller could not be built or could not produce a torque.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ControlError {
    /// A gain is not symmetric positive definite (or has a non-finite entry).
    BadGain {
        /// The offending gain.
        gain: Gain,
    },
    /// A joint value, a joint velocity or a field of the desired state is
    /// NaN or infinite.
    NonFiniteInput,
    /// The body Jacobian is singular or too badly conditioned to solve with.
    ///
    /// `conditioning = |det J_b| / (‖J_b‖²_F / 6)³ ∈ [0, 1]` is the measure
    /// compared against `threshold`; the 2-norm condition number obeys
    /// `κ₂(J_b) ≤ 216 / conditioning` (see [`Controller`](super::Controller)).
    IllConditionedJacobian {
        /// The measured `|det J_b| / (‖J_b‖²_F / 6)³` (may be 0 or NaN).
        conditioning: f64,
        /// The measured `det J_b`.
        det: f64,
        /// The threshold it fell below.
        threshold: f64,
    },
    /// All inputs were finite but the torque overflowed (velocities or gains
    /// of absurd size). Also returned by `lyapunov`, `dissipation_rate` and
    /// `lyapunov_rate` when their value overflows.
    NonFiniteTorque,
}

impl fmt::Display for ControlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BadGain { gain } => {
                write!(f, "gain {gain} is not a finite symmetric positive definite matrix")
            }
            Self::NonFiniteInput => write!(f, "an input (q, q̇ or the desired state) is NaN or infinite"),
            Self::IllConditionedJacobian {
                conditioning,
                det,
                threshold,
            } => write!(
                f,
                "body Jacobian too ill-conditioned: |det J_b|/(‖J_b‖²_F/6)³ = {conditioning:e} < {threshold:e} (det J_b = {det:e})"
            ),
            Self::NonFiniteTorque => write!(f, "the computed torque is not finite"),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for ControlError {}
