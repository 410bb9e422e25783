use core::fmt;

use nalgebra::SMatrix;

use crate::lie::GeometryError;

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
    /// Null-space posture stiffness `K_n` of a [`Posture`](super::Posture)
    /// (must be symmetric positive semidefinite).
    Kn,
    /// Null-space damping `D_n` of a [`Posture`](super::Posture) (must be
    /// symmetric positive semidefinite).
    Dn,
    /// The posture `q_n` of a [`Posture`](super::Posture) (must be finite).
    Qn,
}

impl fmt::Display for Gain {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Kp => "K_p",
            Self::KR => "K_R",
            Self::KXi => "K_ξ",
            Self::Kd => "K_d",
            Self::Kn => "K_n",
            Self::Dn => "D_n",
            Self::Qn => "q_n",
        })
    }
}

/// Why a controller could not be built or could not produce a torque.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ControlError {
    /// A gain is not symmetric positive definite (or has a non-finite entry).
    /// Fix the gain; no controller is built.
    BadGain {
        /// The offending gain.
        gain: Gain,
    },
    /// A joint value, a joint velocity or a field of the desired state is
    /// NaN or infinite. Command the last good torque or stop (nothing can be
    /// computed from a non-finite state).
    NonFiniteInput,
    /// The desired rotation is not a rotation within the checked
    /// constructors' tolerance (`‖R_dᵀR_d − I‖_F ≤`
    /// [`ORTHOGONALITY_TOLERANCE`](crate::so3::ORTHOGONALITY_TOLERANCE),
    /// `det R_d > 0`). It is rejected, not used: build the target with
    /// [`so3::rotation_from_matrix`](crate::so3::rotation_from_matrix) or
    /// [`so3::project_to_rotation`](crate::so3::project_to_rotation), and hold
    /// the previous target meanwhile.
    InvalidTarget(GeometryError),
    /// A limit of [`Limits`](super::Limits) or a setting of
    /// [`SafeController`](super::SafeController) is out of range. Carries
    /// the setting, the joint (0-based, `None` for a scalar setting) and the
    /// value. Fix the configuration; nothing is commanded.
    BadLimit {
        /// Which setting.
        what: LimitField,
        /// Joint index, 0-based, for per-joint limits.
        joint: Option<usize>,
        /// The rejected value.
        value: f64,
    },
    /// The body Jacobian is singular or too badly conditioned to solve with
    /// (moving targets only: regulation needs no solve). Command the passive
    /// law `G − J_bᵀ(f_G + K_d e_V)` instead — [`SafeController`](super::SafeController)
    /// blends to it smoothly and never returns this error.
    ///
    /// `conditioning = |det J_b| / (‖J_b‖²_F / 6)³ ∈ [0, 1]` is the measure
    /// compared against `threshold`; the 2-norm condition number obeys
    /// `κ₂(J_b) ≤ 216 / conditioning` (see [`Controller`](super::Controller)).
    ///
    /// For a redundant arm (`N > 6`) the same measure is taken of the
    /// mass-weighted Jacobian `J_w = J_b L⁻ᵀ` (`M = LLᵀ`):
    /// `det = √det(J_bM⁻¹J_bᵀ)`, `conditioning = det / (tr(J_bM⁻¹J_bᵀ)/6)³`,
    /// `κ₂(J_w) ≤ 216 / conditioning`; a `J_bM⁻¹J_bᵀ` that fails its
    /// Cholesky factorisation reports `conditioning = det = 0`. For `N > 6`
    /// this error is also returned in regulation whenever a null-space
    /// torque is to be projected (it needs `(J_bM⁻¹J_bᵀ)⁻¹`).
    IllConditionedJacobian {
        /// The measured `|det J_b| / (‖J_b‖²_F / 6)³` (may be 0 or NaN).
        conditioning: f64,
        /// The measured `det J_b`.
        det: f64,
        /// The threshold it fell below.
        threshold: f64,
    },
    /// The arm is too light for the control period: somewhere in the
    /// workspace the sampled loop would have to cut `K_d` to
    /// `damping_scale` of itself (below
    /// [`MIN_DAMPING_SCALE`](super::MIN_DAMPING_SCALE)), too little to stop
    /// the arm's swing. `joint` is the joint whose speed one period of full
    /// torque changes most, relative to its limit. Fix the model or the
    /// loop: add at least `armature` (kg·m²) on every joint (the motors'
    /// rotor inertia reflected through the gears, which a bare link table
    /// leaves out), or run at a period of at most `period` (s). Returned by
    /// [`SafeController::new`](super::SafeController::new).
    ArmTooLight {
        /// The lightest joint for its torque, 0-based.
        joint: usize,
        /// The smallest damping scale over the workspace.
        damping_scale: f64,
        /// Armature (kg·m²) on every joint that would make the arm usable.
        armature: f64,
        /// The longest period (s) at which the arm is usable as it is.
        period: f64,
    },
    /// All inputs were finite but the torque overflowed (velocities or gains
    /// of absurd size). Also returned by `lyapunov`, `dissipation_rate` and
    /// `lyapunov_rate` when their value overflows. Stop the arm; the
    /// [`SafeController`](super::SafeController) instead returns a torque
    /// within the limits for every finite state.
    NonFiniteTorque,
}

/// Which setting a [`ControlError::BadLimit`] refers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LimitField {
    /// A joint torque limit (N·m), finite and > 0.
    Torque,
    /// A joint-speed limit (rad/s), finite and > 0.
    JointSpeed,
    /// A torque-rate limit (N·m/s), finite and > 0.
    TorqueRate,
    /// The control period (s), finite and > 0.
    Period,
    /// The saturation energy `P₀` (J) or elastic wrench bound, finite and > 0.
    Saturation,
    /// The constant stiffness scale, in `(0, 1]`.
    StiffnessScale,
    /// The sampled-loop margin, in `(0, 2)`.
    SamplingMargin,
    /// The feed-forward blend thresholds, `0 < c_off < c_on ≤ 1`.
    Blend,
    /// A joint position range (rad): `lower < upper`, NaN refused.
    JointRange,
    /// The energy tank's reserve (J), finite and > 0.
    TankReserve,
}

impl fmt::Display for LimitField {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Torque => "torque limit (N·m, finite, > 0)",
            Self::JointSpeed => "joint-speed limit (rad/s, finite, > 0)",
            Self::TorqueRate => "torque-rate limit (N·m/s, finite, > 0)",
            Self::Period => "control period (s, finite, > 0)",
            Self::Saturation => "saturation energy or elastic wrench bound (finite, > 0)",
            Self::StiffnessScale => "stiffness scale (in (0, 1])",
            Self::SamplingMargin => "sampled-loop margin (in (0, 2))",
            Self::Blend => "feed-forward blend thresholds (0 < off < on ≤ 1)",
            Self::JointRange => "joint range (rad, lower < upper; the value is lower)",
            Self::TankReserve => "energy tank reserve (J, finite, > 0)",
        })
    }
}

impl fmt::Display for ControlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BadGain { gain: Gain::Qn } => write!(f, "posture q_n has a NaN or infinite entry"),
            Self::BadGain {
                gain: gain @ (Gain::Kn | Gain::Dn),
            } => write!(
                f,
                "gain {gain} is not a finite symmetric positive semidefinite matrix"
            ),
            Self::BadGain { gain } => {
                write!(f, "gain {gain} is not a finite symmetric positive definite matrix")
            }
            Self::NonFiniteInput => write!(f, "an input (q, q̇ or the desired state) is NaN or infinite"),
            Self::InvalidTarget(e) => write!(f, "desired rotation rejected: {e}"),
            Self::BadLimit { what, joint, value } => match joint {
                Some(j) => write!(f, "bad {what} at joint index {j} (0-based): {value}"),
                None => write!(f, "bad {what}: {value}"),
            },
            Self::IllConditionedJacobian {
                conditioning,
                det,
                threshold,
            } => write!(
                f,
                "body Jacobian too ill-conditioned: |det J_b|/(‖J_b‖²_F/6)³ = {conditioning:e} < {threshold:e} (det J_b = {det:e})"
            ),
            Self::ArmTooLight {
                joint,
                damping_scale,
                armature,
                period,
            } => write!(
                f,
                "the arm is too light for this control period: the sampled loop would cut K_d to {damping_scale:.3} of itself somewhere in the workspace (joint {joint}, 0-based, is the lightest for its torque); add armature of at least {armature:.3e} kg·m² on every joint, or use a control period of at most {period:.3e} s"
            ),
            Self::NonFiniteTorque => write!(f, "the computed torque is not finite"),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for ControlError {}

/// Finite and symmetric to rounding (`1e−12` relative); returns the
/// symmetrised matrix, or [`ControlError::BadGain`] naming `gain`. The
/// common first check of every gain matrix (positive definite for the
/// controller's gains, semidefinite for the posture's).
pub(crate) fn symmetrised<const N: usize>(
    k: &SMatrix<f64, N, N>,
    gain: Gain,
) -> Result<SMatrix<f64, N, N>, ControlError> {
    let bad = ControlError::BadGain { gain };
    if !k.iter().all(|x| x.is_finite()) {
        return Err(bad);
    }
    if (k - k.transpose()).amax() > 1e-12 * k.amax() {
        return Err(bad);
    }
    Ok((k + k.transpose()) * 0.5)
}
