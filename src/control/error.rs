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
    /// The translational block `K_b` of a block-diagonal `K_ξ`
    /// ([`Potential::lie_algebra`](super::Potential::lie_algebra)): reported
    /// instead of [`Gain::KXi`] when `K_ξ`'s off-diagonal blocks are zero.
    Kb,
    /// The rotational block `K_ψ` of a block-diagonal `K_ξ` (as [`Gain::Kb`]).
    KPsi,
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
            Self::Kb => "K_b",
            Self::KPsi => "K_ψ",
            Self::Kd => "K_d",
            Self::Kn => "K_n",
            Self::Dn => "D_n",
            Self::Qn => "q_n",
        })
    }
}

/// What is wrong with a gain ([`ControlError::BadGain`]), with the
/// measured value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GainDefect {
    /// An entry is NaN or infinite (0-based row and column; for a vector
    /// such as [`Gain::Qn`], `col` is 0).
    NonFinite {
        /// Row, 0-based.
        row: usize,
        /// Column, 0-based.
        col: usize,
        /// The entry.
        value: f64,
    },
    /// `max |K − Kᵀ|` exceeds `tolerance = 1e−12 · max |K|`.
    Asymmetric {
        /// `max_ij |K_ij − K_ji|`.
        deviation: f64,
        /// The allowed deviation.
        tolerance: f64,
    },
    /// The smallest eigenvalue of the (symmetrised) matrix is `≤ 0` for a
    /// gain that must be positive definite, or below `−1e−12 · max |K|`
    /// for one that may be semidefinite.
    NotPositive {
        /// `λ_min`, in the gain's unit.
        lambda_min: f64,
        /// Whether 0 is allowed (a semidefinite gain: `K_n`, `D_n`).
        semidefinite: bool,
    },
    /// A scalar gain is negative or NaN
    /// ([`Controller::with_null_space_damping`](super::Controller::with_null_space_damping)).
    Negative {
        /// The value.
        value: f64,
    },
}

/// Which input of a control step a [`ControlError::NonFiniteInput`] names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ControlInput {
    /// Joint positions `q` (rad).
    Position,
    /// Joint velocities `q̇` (rad/s).
    Velocity,
    /// The desired rotation `R_d` (entry `3·col + row`, column-major).
    DesiredRotation,
    /// The desired position `p_d` (m).
    DesiredPosition,
    /// The desired body twist `V_d` (m/s, rad/s; translation first).
    DesiredVelocity,
    /// Its derivative `V̇_d` (m/s², rad/s²).
    DesiredAcceleration,
    /// The feed-forward wrench `F_ff` (N, N·m; translation first).
    DesiredWrench,
}

impl fmt::Display for ControlInput {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Position => "joint position q",
            Self::Velocity => "joint velocity q̇",
            Self::DesiredRotation => "desired rotation R_d (column-major)",
            Self::DesiredPosition => "desired position p_d",
            Self::DesiredVelocity => "desired twist V_d",
            Self::DesiredAcceleration => "desired twist rate V̇_d",
            Self::DesiredWrench => "feed-forward wrench F_ff",
        })
    }
}

/// Why a controller could not be built or could not produce a torque.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ControlError {
    /// A gain is not finite, not symmetric, or not positive definite
    /// (semidefinite for `K_n`, `D_n`; a negative scalar damping). Carries
    /// the gain as the caller passed it and what it fails, with the
    /// measured value. Fix the gain; no controller is built.
    BadGain {
        /// The offending gain.
        gain: Gain,
        /// What it fails.
        defect: GainDefect,
    },
    /// A joint value, a joint velocity or a field of the desired state is
    /// NaN or infinite: the first such entry. Command the last good torque
    /// or stop (nothing can be computed from a non-finite state).
    NonFiniteInput {
        /// Which input.
        input: ControlInput,
        /// 0-based index of the first bad entry.
        index: usize,
        /// The entry (NaN or ±∞).
        value: f64,
    },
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
    /// The control period (s), finite, > 0 and at most
    /// [`MAX_CONTROL_PERIOD`] (a longer one is almost surely milliseconds
    /// typed as seconds).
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
    /// A joint armature of the arm given to
    /// [`SafeController::new`](super::SafeController::new) (kg·m²): finite
    /// and ≥ 0 (the unchecked
    /// [`SerialArm::with_armature`](crate::robot::SerialArm::with_armature)
    /// takes any value; a negative one makes the arm lighter than its links).
    Armature,
    /// A bound of the force cap (N, N·m), > 0 (`+∞`: no bound).
    MaxWrench,
    /// The impact brake's kinetic energy limit (J), finite and > 0.
    ImpactEnergy,
}

impl fmt::Display for LimitField {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Torque => "torque limit (N·m, finite, > 0)",
            Self::JointSpeed => "joint-speed limit (rad/s, finite, > 0)",
            Self::TorqueRate => "torque-rate limit (N·m/s, finite, > 0)",
            Self::Period => "control period (s, finite, > 0 and at most 0.1 s)",
            Self::Saturation => "saturation energy or elastic wrench bound (finite, > 0)",
            Self::StiffnessScale => "stiffness scale (in (0, 1])",
            Self::SamplingMargin => "sampled-loop margin (in (0, 2))",
            Self::Blend => "feed-forward blend thresholds (0 < off < on ≤ 1)",
            Self::JointRange => "joint range (rad, lower < upper; the value is lower)",
            Self::TankReserve => "energy tank reserve (J, finite, > 0)",
            Self::Armature => "joint armature (kg·m², finite, ≥ 0; a negative one makes the arm lighter than its links)",
            Self::MaxWrench => "force cap (N or N·m, > 0)",
            Self::ImpactEnergy => "impact kinetic energy limit (J, finite, > 0)",
        })
    }
}

impl fmt::Display for ControlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BadGain {
                gain: Gain::Qn,
                defect: GainDefect::NonFinite { row, value, .. },
            } => write!(
                f,
                "posture q_n entry {row} (0-based) is {value} (rad): every entry must be finite"
            ),
            Self::BadGain { gain, defect } => match defect {
                GainDefect::NonFinite { row, col, value } => write!(
                    f,
                    "gain {gain} entry ({row}, {col}) (0-based row, column) is {value}: every entry must be finite"
                ),
                GainDefect::Asymmetric {
                    deviation,
                    tolerance,
                } => write!(
                    f,
                    "gain {gain} is not symmetric: max |K − Kᵀ| = {deviation:e} > {tolerance:e} (1e-12 · max |K|)"
                ),
                GainDefect::NotPositive {
                    lambda_min,
                    semidefinite: true,
                } => write!(
                    f,
                    "gain {gain} is not positive semidefinite: λ_min = {lambda_min:e} < 0 (needs ≥ 0)"
                ),
                GainDefect::NotPositive { lambda_min, .. } => write!(
                    f,
                    "gain {gain} is not positive definite: λ_min = {lambda_min:e} (needs > 0)"
                ),
                GainDefect::Negative { value } => write!(
                    f,
                    "gain {gain} = {value} N·m·s/rad is negative or NaN (needs finite and ≥ 0)"
                ),
            },
            Self::NonFiniteInput {
                input,
                index,
                value,
            } => write!(
                f,
                "{input} entry {index} (0-based) is {value}: every input must be finite"
            ),
            Self::InvalidTarget(e) => write!(f, "desired rotation rejected: {e}"),
            Self::BadLimit {
                what: LimitField::Period,
                value,
                ..
            } => period_message(f, *value),
            Self::BadLimit {
                what: what @ (LimitField::Torque | LimitField::JointSpeed),
                joint: Some(j),
                value,
            } if *value == f64::INFINITY => {
                let attribute = if *what == LimitField::Torque {
                    "effort"
                } else {
                    "velocity"
                };
                write!(
                    f,
                    "bad {what} at joint index {j} (0-based): inf, as a URDF <limit> without `{attribute}` (or a joint without <limit>) loads: give `{attribute}` in the file, or the limits to Limits::new"
                )
            }
            Self::BadLimit {
                what: LimitField::Torque,
                joint: None,
                ..
            } => write!(
                f,
                "the arm has no joint limits (it was not loaded from a URDF file): give them to Limits::new"
            ),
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

/// The message of a refused control period, with a hint that fits the
/// value: NaN, ±∞, 0 and negatives get the plain rule; a period above
/// [`MAX_CONTROL_PERIOD`] is taken for milliseconds typed as seconds
/// (`v/1000` s, while that is within the bound) or for a rate in hertz
/// (`1/v` s, for `v ≥ 10`), and the period meant is suggested.
fn period_message(f: &mut fmt::Formatter<'_>, value: f64) -> fmt::Result {
    if value.is_nan() || value <= 0.0 || value.is_infinite() {
        return write!(
            f,
            "bad control period: {value} s (it must be finite and > 0, e.g. 0.001 for 1 kHz)"
        );
    }
    write!(
        f,
        "bad control period: {value} s (it must be at most {MAX_CONTROL_PERIOD} s)"
    )?;
    let ms = value / 1000.0;
    let hz = 1.0 / value;
    match (ms <= MAX_CONTROL_PERIOD, value >= 10.0) {
        (true, true) => write!(
            f,
            "; did you mean {ms} s ({value} ms) or {hz} s ({value} Hz)?"
        ),
        (true, false) => write!(f, "; did you mean {ms} s ({value} ms)?"),
        (false, _) => write!(f, "; did you mean {hz} s ({value} Hz)?"),
    }
}

/// Longest control period [`SafeController::new`](super::SafeController::new)
/// accepts (s): 10 Hz. Far slower than any torque loop (500 Hz to 1 kHz);
/// a period of `1000` is milliseconds typed as seconds.
pub const MAX_CONTROL_PERIOD: f64 = 0.1;

/// The first non-finite entry of `v` as a [`ControlError::NonFiniteInput`].
#[cold]
pub(crate) fn non_finite<const N: usize>(
    v: &nalgebra::SVector<f64, N>,
    input: ControlInput,
) -> Option<ControlError> {
    v.iter()
        .position(|x| !x.is_finite())
        .map(|index| ControlError::NonFiniteInput {
            input,
            index,
            value: v[index],
        })
}

/// The smallest eigenvalue of the symmetric `k` (for the error message):
/// cyclic Jacobi rotations until the off-diagonal part is below `1e−15`
/// of the norm (at most 50 sweeps; generic in `N`, where nalgebra's
/// `SymmetricEigen` needs a type-level dimension).
#[cold]
pub(crate) fn lambda_min<const N: usize>(k: &SMatrix<f64, N, N>) -> f64 {
    let mut a = (k + k.transpose()) * 0.5;
    let scale = a.norm();
    if !scale.is_finite() {
        return f64::NAN;
    }
    for _ in 0..50 {
        let mut off = 0.0;
        for p in 0..N {
            for q in 0..N {
                if q > p {
                    off += a[(p, q)] * a[(p, q)];
                }
            }
        }
        if libm::sqrt(off) <= 1e-15 * scale {
            break;
        }
        for p in 0..N {
            for q in 0..N {
                let apq = a[(p, q)];
                if q <= p || apq == 0.0 {
                    continue;
                }
                let theta = (a[(q, q)] - a[(p, p)]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + libm::sqrt(theta * theta + 1.0));
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / libm::sqrt(t * t + 1.0);
                let s = t * c;
                for r in 0..N {
                    let (arp, arq) = (a[(r, p)], a[(r, q)]);
                    a[(r, p)] = c * arp - s * arq;
                    a[(r, q)] = s * arp + c * arq;
                }
                for r in 0..N {
                    let (apr, aqr) = (a[(p, r)], a[(q, r)]);
                    a[(p, r)] = c * apr - s * aqr;
                    a[(q, r)] = s * apr + c * aqr;
                }
            }
        }
    }
    (0..N).map(|i| a[(i, i)]).fold(f64::INFINITY, f64::min)
}

/// Finite and symmetric to rounding (`1e−12` relative); returns the
/// symmetrised matrix, or [`ControlError::BadGain`] naming `gain`. The
/// common first check of every gain matrix (positive definite for the
/// controller's gains, semidefinite for the posture's).
pub(crate) fn symmetrised<const N: usize>(
    k: &SMatrix<f64, N, N>,
    gain: Gain,
) -> Result<SMatrix<f64, N, N>, ControlError> {
    if let Some(i) = k.iter().position(|x| !x.is_finite()) {
        return Err(ControlError::BadGain {
            gain,
            defect: GainDefect::NonFinite {
                row: i % N,
                col: i / N,
                value: k[i],
            },
        });
    }
    let deviation = (k - k.transpose()).amax();
    let tolerance = 1e-12 * k.amax();
    if deviation > tolerance {
        return Err(ControlError::BadGain {
            gain,
            defect: GainDefect::Asymmetric {
                deviation,
                tolerance,
            },
        });
    }
    Ok((k + k.transpose()) * 0.5)
}
