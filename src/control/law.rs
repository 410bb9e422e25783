//! The control law (paper eq. control_law) for the three potentials, the
//! Lyapunov function (paper eq. lyapunov) and its predicted rate, for any
//! `SerialArm<N>`, `N ≥ 6`.
//!
//! `N = 6` runs the code it always ran (one LU of the square `J_b`): the
//! generic functions branch on the compile-time constant `N == 6`, so the
//! other branch is not even compiled for it. `N > 6` uses the dynamically
//! consistent inverse and a null-space posture task ([`super::redundant`]).
//! `N < 6` is rejected at compile time (a `const` assertion in every
//! generic method: the task would be under-actuated).

use core::cmp::Ordering;

use nalgebra::{Matrix3, Matrix6, SMatrix, SVector, Vector6};

use super::error::{
    lambda_min, non_finite, symmetrised, ControlError, ControlInput, Gain, GainDefect,
};
use super::lu::Lu6;
use super::potential::{ConfigError, Potential};
use super::redundant::{Consistent, Posture, DEFAULT_NULL_SPACE_DAMPING};
use super::velocity::{acceleration_star, ad_inv};
use crate::lie::se3::Pose;
use crate::lie::so3;
use crate::robot::{JointTrig, SerialArm};

/// The desired motion at one instant: `g_d`, its body twist `V_d` and the
/// twist's time derivative `V̇_d` (both body-frame, `ġ_d = g_d V̂_d`), and
/// a feed-forward wrench `F_ff` (zero unless asked for with
/// [`Desired::with_wrench`]).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Desired {
    /// `g_d`.
    pub pose: Pose,
    /// Body twist `V_d = [v_d; ω_d]`.
    pub velocity: Vector6<f64>,
    /// `V̇_d`.
    pub acceleration: Vector6<f64>,
    /// The feed-forward wrench `F_ff = [f; m]` (N, N·m): what the tool is to
    /// exert on its environment, in the controlled frame's axes (body
    /// frame, force at its origin, translation first). The law adds
    /// `J_bᵀF_ff`; against a surface at rest it presses with `F_ff` on top
    /// of the impedance's `f_G`. Not passive by itself (its power is
    /// `F_ffᵀV`): [`SafeController`](super::SafeController) books it in its
    /// tank. Zero: the plain law, bit for bit.
    pub wrench: Vector6<f64>,
}

impl Desired {
    /// A pose held still: `V_d = V̇_d = 0` (regulation), no feed-forward
    /// wrench.
    pub fn at_rest(pose: Pose) -> Self {
        Self {
            pose,
            velocity: Vector6::zeros(),
            acceleration: Vector6::zeros(),
            wrench: Vector6::zeros(),
        }
    }

    /// A motion `(g_d, V_d, V̇_d)` (body twists) without a feed-forward wrench.
    pub fn moving(pose: Pose, velocity: Vector6<f64>, acceleration: Vector6<f64>) -> Self {
        Self {
            pose,
            velocity,
            acceleration,
            wrench: Vector6::zeros(),
        }
    }

    /// This target with the feed-forward wrench `F_ff = [f; m]` (N, N·m,
    /// body frame; see [`Desired::wrench`]).
    ///
    /// ```
    /// use gic::control::Desired;
    /// use gic::lie::se3::Pose;
    /// use gic::nalgebra::Vector6;
    ///
    /// // Press with 10 N along the tool's z axis.
    /// let d = Desired::at_rest(Pose::identity()).with_wrench(Vector6::new(0.0, 0.0, 10.0, 0.0, 0.0, 0.0));
    /// assert!(d.is_at_rest() && d.wrench.z == 10.0);
    /// ```
    pub fn with_wrench(mut self, wrench: Vector6<f64>) -> Self {
        self.wrench = wrench;
        self
    }

    /// Whether a feed-forward wrench is set (`F_ff ≠ 0`).
    pub fn has_wrench(&self) -> bool {
        self.wrench.iter().any(|x| *x != 0.0)
    }

    /// Whether `V_d = V̇_d = 0` exactly (regulation): then `q̇_r = q̈_r = 0`
    /// and the law needs no `J_b⁻¹`.
    pub fn is_at_rest(&self) -> bool {
        self.velocity
            .iter()
            .chain(self.acceleration.iter())
            .all(|x| *x == 0.0)
    }

    pub(crate) fn is_finite(&self) -> bool {
        self.pose.rotation().matrix().iter().all(|x| x.is_finite())
            && self.pose.translation().iter().all(|x| x.is_finite())
            && self.velocity.iter().all(|x| x.is_finite())
            && self.acceleration.iter().all(|x| x.is_finite())
            && self.wrench.iter().all(|x| x.is_finite())
    }
}

/// Everything one control step computes, for callers that want more than
/// the torque (simulators, loggers, tests). Joint-space fields have `N`
/// entries, task-space (body-frame) fields six.
///
/// For a redundant arm (`N > 6`), `J_b⁻¹` below reads `J̄ =
/// M⁻¹J_bᵀ(J_bM⁻¹J_bᵀ)⁻¹`, and `det`, `conditioning` are those of the
/// mass-weighted Jacobian (see [`ControlError::IllConditionedJacobian`]).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Step<const N: usize = 6> {
    /// Joint torque `τ` (N·m), including the null-space torque for `N > 6`.
    pub tau: SVector<f64, N>,
    /// Velocity error `e_V = V − V*_d`.
    pub e_v: Vector6<f64>,
    /// Elastic wrench `f_G`.
    pub f_g: Vector6<f64>,
    /// `V*_d = Ad_{g_ed} V_d`.
    pub v_star: Vector6<f64>,
    /// `V̇*_d = Ad_{g_ed} V̇_d − ad_{e_V} V*_d` (zero when the fallback ran).
    pub vdot_star: Vector6<f64>,
    /// Reference joint velocity `q̇_r = J_b⁻¹ V*_d` (zero when the fallback ran).
    pub qd_r: SVector<f64, N>,
    /// Reference joint acceleration `q̈_r = J_b⁻¹(V̇*_d − J̇_b q̇_r)` (zero when the fallback ran).
    pub qdd_r: SVector<f64, N>,
    /// `det J_b` (`N = 6`); `√det(J_bM⁻¹J_bᵀ)` (`N > 6`).
    pub det: f64,
    /// `|det J_b| / (‖J_b‖²_F / 6)³`, the conditioning measure (`N = 6`);
    /// the same of the mass-weighted Jacobian (`N > 6`).
    pub conditioning: f64,
    /// Whether the authors' singularity fallback produced `tau`.
    pub fallback: bool,
}

/// Default for [`Controller::with_conditioning_threshold`].
///
/// The measure `c = |det J_b| / (‖J_b‖²_F / 6)³` costs nothing beyond the LU
/// (its pivots give the determinant) and 36 multiplications. It lies in
/// `[0, 1]` (AM–GM on the squared singular values: `|det J_b| = Πσᵢ ≤
/// (Σσᵢ²/6)³`, equality only for a multiple of an orthogonal matrix), does
/// not change when `J_b` is scaled or rotated, and bounds the 2-norm
/// condition number: `|det J_b| ≤ σ_min σ_max⁵` gives
/// `κ₂(J_b) ≤ σ_max⁶/|det J_b| ≤ ‖J_b‖⁶_F/|det J_b| = 216/c`.
///
/// The default `c ≥ 2.16e−8` guarantees `κ₂ ≤ 1e10`, so the two LU solves
/// for `q̇_r`, `q̈_r` keep a relative accuracy of about `κ₂·u ≈ 1e−6` or
/// better even in the worst case. The bound is pessimistic (on the UR5e by a
/// factor of about 240 to 1e6, median about 700, over random joint states), so in
/// practice the refusal comes at `κ₂` of a few million: for the paper's
/// start pose `q0` with the wrist angle `q₅` moved towards zero, at
/// `|q₅| ≈ 8e−7` rad (`κ₂ ≈ 6e6`).
/// The authors' `|det J_b| < 0.01` fallback, when enabled, takes over long
/// before (their threshold corresponds to `c ≈ 6e−3` there).
pub const DEFAULT_MIN_CONDITIONING: f64 = 2.16e-8;

/// A geometric impedance controller: a [`Potential`] (GIC-1, GIC-2 or
/// GIC-2*) and a damping `K_d`.
///
/// Singularities: the body Jacobian's LU gives `det J_b`; if the measure
/// `|det J_b| / (‖J_b‖²_F / 6)³` (see [`DEFAULT_MIN_CONDITIONING`]) is below
/// the threshold, or not a number, the step returns
/// [`ControlError::IllConditionedJacobian`]. The authors' fallback is an
/// explicit opt-in ([`Controller::with_singularity_fallback`]).
///
/// Any `SerialArm<N>` with `N ≥ 6`: for `N > 6` the task part uses the
/// dynamically consistent inverse and the null space carries a posture task
/// (`*_with_posture`, or damping only, [`DEFAULT_NULL_SPACE_DAMPING`]); see
/// [`Controller::step`] and `proofs-notes/control.md` §12.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Controller {
    potential: Potential,
    kd: Matrix6<f64>,
    min_conditioning: f64,
    fallback_det: Option<f64>,
    null_damping: f64,
}

/// Rejects `N < 6` at compile time.
struct AtLeastSix<const N: usize>;

impl<const N: usize> AtLeastSix<N> {
    const OK: () = assert!(
        N >= 6,
        "gic::control::Controller needs N >= 6 joints (a 6-dimensional task)"
    );
}

/// Finite, symmetric to rounding, and Cholesky-factorable; returns the
/// symmetrised matrix.
pub(crate) fn spd<const N: usize>(
    k: &SMatrix<f64, N, N>,
    gain: Gain,
) -> Result<SMatrix<f64, N, N>, ControlError> {
    let sym = symmetrised(k, gain)?;
    match nalgebra::Cholesky::new(sym) {
        Some(_) => Ok(sym),
        None => Err(ControlError::BadGain {
            gain,
            defect: GainDefect::NotPositive {
                lambda_min: lambda_min(&sym),
                semidefinite: false,
            },
        }),
    }
}

/// `K_ξ` checked as [`spd`]; if it fails and its off-diagonal blocks are
/// zero (a `blkdiag(K_b, K_ψ)`, as [`Potential::lie_algebra`] builds), the
/// failing block is named ([`Gain::Kb`], [`Gain::KPsi`]) with its own
/// defect, so the message names the matrix the caller wrote.
fn spd_k_xi(k: &Matrix6<f64>) -> Result<Matrix6<f64>, ControlError> {
    spd(k, Gain::KXi).map_err(|e| {
        let off_zero = k.fixed_view::<3, 3>(0, 3).iter().all(|x| *x == 0.0)
            && k.fixed_view::<3, 3>(3, 0).iter().all(|x| *x == 0.0);
        if !off_zero {
            return e;
        }
        let kb: nalgebra::Matrix3<f64> = k.fixed_view::<3, 3>(0, 0).into_owned();
        let kpsi: nalgebra::Matrix3<f64> = k.fixed_view::<3, 3>(3, 3).into_owned();
        spd(&kb, Gain::Kb)
            .and_then(|_| spd(&kpsi, Gain::KPsi))
            .err()
            .unwrap_or(e)
    })
}

pub(crate) fn all_finite<const N: usize>(v: &SVector<f64, N>) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// The first non-finite entry of the inputs, in the order `q`, `q̇`, `R_d`,
/// `p_d`, `V_d`, `V̇_d` (called only once one is known to be non-finite).
#[cold]
#[inline(never)]
pub(crate) fn first_non_finite<const N: usize>(
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    desired: &Desired,
) -> ControlError {
    let r =
        nalgebra::SVector::<f64, 9>::from_column_slice(desired.pose.rotation().matrix().as_slice());
    non_finite(q, ControlInput::Position)
        .or_else(|| non_finite(qd, ControlInput::Velocity))
        .or_else(|| non_finite(&r, ControlInput::DesiredRotation))
        .or_else(|| non_finite(desired.pose.translation(), ControlInput::DesiredPosition))
        .or_else(|| non_finite(&desired.velocity, ControlInput::DesiredVelocity))
        .or_else(|| non_finite(&desired.acceleration, ControlInput::DesiredAcceleration))
        .or_else(|| non_finite(&desired.wrench, ControlInput::DesiredWrench))
        .unwrap_or(ControlError::NonFiniteInput {
            input: ControlInput::Position,
            index: 0,
            value: f64::NAN,
        })
}

/// Per-step quantities shared by the torque, the Lyapunov function and the
/// safety layer.
pub(crate) struct Kinematics {
    pub(crate) err: ConfigError,
    pub(crate) e_v: Vector6<f64>,
    pub(crate) v_star: Vector6<f64>,
}

impl Controller {
    /// A controller from a potential and its gains and the damping `K_d`.
    ///
    /// Units (translation first, as every 6-vector): GIC-1's `K_p` in N/m
    /// and `K_R` in N·m (per unit of the dimensionless `Ψ_SO(3)`); GIC-2's
    /// `K_ξ = blkdiag(K_b, K_ψ)` with `K_b` in N/m and `K_ψ` in N·m/rad
    /// (`ξ = [b; ψ]`, `b` in m, `ψ` in rad; an off-diagonal block in N/rad);
    /// `K_d` acts on the velocity error `e_V = [v; ω]`: N·s/m on the
    /// translational block, N·m·s/rad on the rotational one. The paper's
    /// gains are 100 I and `K_d = 50 I`.
    ///
    /// # Errors
    /// Every gain must be finite, symmetric (to `1e−12` relative; it is then
    /// symmetrised) and positive definite, else [`ControlError::BadGain`]
    /// naming the gain ([`Gain::Kb`] / [`Gain::KPsi`] for a block of a
    /// block-diagonal `K_ξ`) and the [`GainDefect`]: the first non-finite
    /// entry, `max |K − Kᵀ|`, or `λ_min`.
    pub fn new(potential: Potential, kd: Matrix6<f64>) -> Result<Self, ControlError> {
        let potential = match potential {
            Potential::LieGroup { kp, kr } => Potential::LieGroup {
                kp: spd(&kp, Gain::Kp)?,
                kr: spd(&kr, Gain::KR)?,
            },
            Potential::LieAlgebra { k_xi } => Potential::LieAlgebra {
                k_xi: spd_k_xi(&k_xi)?,
            },
            Potential::LieAlgebraExact { k_xi } => Potential::LieAlgebraExact {
                k_xi: spd_k_xi(&k_xi)?,
            },
        };
        Ok(Self {
            potential,
            kd: spd(&kd, Gain::Kd)?,
            min_conditioning: DEFAULT_MIN_CONDITIONING,
            fallback_det: None,
            null_damping: DEFAULT_NULL_SPACE_DAMPING,
        })
    }

    /// Replace [`DEFAULT_NULL_SPACE_DAMPING`] (N·m·s/rad): the plain methods
    /// (`step`, `torque`, `lyapunov`, …) of a redundant arm apply the
    /// posture [`Posture::damping`]`(d·I)`; 0 turns the null-space torque
    /// off. No effect for `N = 6`.
    ///
    /// # Errors
    /// [`ControlError::BadGain`] ([`Gain::Dn`], [`GainDefect::Negative`])
    /// for a negative, NaN or infinite `d`.
    pub fn with_null_space_damping(mut self, d: f64) -> Result<Self, ControlError> {
        if !(d.is_finite() && d >= 0.0) {
            return Err(ControlError::BadGain {
                gain: Gain::Dn,
                defect: GainDefect::Negative { value: d },
            });
        }
        self.null_damping = d;
        Ok(self)
    }

    /// The null-space damping of the plain methods (N·m·s/rad).
    pub fn null_space_damping(&self) -> f64 {
        self.null_damping
    }

    /// Opt in to the authors' singularity fallback (REFERENCE §5): when
    /// `|det J_b| < det_threshold` (0.01 in their scripts) the step drops the
    /// feed-forward and applies `τ = G − J_bᵀ(f_G + K_d e_V)`. A NaN or
    /// non-positive threshold never triggers.
    pub fn with_singularity_fallback(mut self, det_threshold: f64) -> Self {
        self.fallback_det = Some(det_threshold);
        self
    }

    /// Replace [`DEFAULT_MIN_CONDITIONING`]: steps with
    /// `|det J_b| / (‖J_b‖²_F / 6)³ < min_conditioning` are refused. A NaN
    /// threshold refuses nothing but exactly singular (or non-finite) Jacobians.
    pub fn with_conditioning_threshold(mut self, min_conditioning: f64) -> Self {
        self.min_conditioning = min_conditioning;
        self
    }

    /// The (symmetrised) potential.
    pub fn potential(&self) -> &Potential {
        &self.potential
    }

    /// The (symmetrised) damping `K_d`.
    pub fn kd(&self) -> &Matrix6<f64> {
        &self.kd
    }

    /// The controller on the segment from `self` to `to` at `t ∈ [0, 1]`:
    /// every stiffness and `K_d` `(1 − t)·self + t·to` (symmetric positive
    /// definite as both ends are; the potentials are linear in their gains,
    /// so its `P` is `(1 − t)P_self + tP_to`), the other settings `to`'s.
    /// `None` when the two potentials are of different kinds. `t = 1` gives
    /// `to` bit for bit.
    pub(crate) fn blend(&self, to: &Controller, t: f64) -> Option<Controller> {
        if t >= 1.0 {
            return Some(*to);
        }
        let mix3 = |a: &Matrix3<f64>, b: &Matrix3<f64>| a * (1.0 - t) + b * t;
        let mix6 = |a: &Matrix6<f64>, b: &Matrix6<f64>| a * (1.0 - t) + b * t;
        let potential = match (self.potential, to.potential) {
            (Potential::LieGroup { kp: a, kr: b }, Potential::LieGroup { kp: c, kr: d }) => {
                Potential::LieGroup {
                    kp: mix3(&a, &c),
                    kr: mix3(&b, &d),
                }
            }
            (Potential::LieAlgebra { k_xi: a }, Potential::LieAlgebra { k_xi: b }) => {
                Potential::LieAlgebra { k_xi: mix6(&a, &b) }
            }
            (Potential::LieAlgebraExact { k_xi: a }, Potential::LieAlgebraExact { k_xi: b }) => {
                Potential::LieAlgebraExact { k_xi: mix6(&a, &b) }
            }
            _ => return None,
        };
        Some(Controller {
            potential,
            kd: mix6(&self.kd, &to.kd),
            ..*to
        })
    }

    /// `P(g, g_d)` of this controller's potential.
    pub fn potential_energy(&self, g: &Pose, g_d: &Pose) -> f64 {
        self.potential.energy(g, g_d)
    }

    /// `f_G(g, g_d)` of this controller's potential.
    pub fn elastic_force(&self, g: &Pose, g_d: &Pose) -> Vector6<f64> {
        self.potential.force(g, g_d)
    }

    fn kinematics<const N: usize>(
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
    ) -> Result<Kinematics, ControlError> {
        Self::check_inputs(q, qd, desired)?;
        let trig = JointTrig::new(q);
        let (g, jb) = arm.kinematics_at(&trig);
        Ok(Self::errors(&g, &jb, qd, desired))
    }

    /// Refuse non-finite joint states or desired motion, and a desired
    /// rotation that the checked constructor would reject.
    #[inline(always)]
    pub(crate) fn check_inputs<const N: usize>(
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
    ) -> Result<(), ControlError> {
        if !(all_finite(q) && all_finite(qd) && desired.is_finite()) {
            return Err(first_non_finite(q, qd, desired));
        }
        so3::rotation_from_matrix(desired.pose.rotation().matrix())
            .map(drop)
            .map_err(ControlError::InvalidTarget)
    }

    pub(crate) fn errors<const N: usize>(
        g: &Pose,
        jb: &SMatrix<f64, 6, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
    ) -> Kinematics {
        let err = ConfigError::new(g, &desired.pose);
        let v_star = ad_inv(&err.r_de, &err.p_de, &desired.velocity);
        let e_v = jb * qd - v_star;
        Kinematics { err, e_v, v_star }
    }

    /// Refuse a zero, NaN or below-threshold conditioning measure.
    fn check_conditioning(&self, conditioning: f64, det: f64) -> Result<(), ControlError> {
        let below = conditioning.partial_cmp(&self.min_conditioning) == Some(Ordering::Less);
        if conditioning > 0.0 && !below {
            Ok(())
        } else {
            Err(ControlError::IllConditionedJacobian {
                conditioning,
                det,
                threshold: self.min_conditioning,
            })
        }
    }

    /// `|det J_b|/(‖J_b‖²_F/6)³` from the LU determinant.
    pub(crate) fn conditioning<const N: usize>(jb: &SMatrix<f64, 6, N>, det: f64) -> f64 {
        let f = jb.norm_squared() / 6.0;
        det.abs() / (f * f * f)
    }

    /// One control step (paper eq. control_law), with all intermediate terms.
    ///
    /// `T̃ = M̃ V̇*_d + C̃ V*_d + G̃ − f_G − K_d e_V`, `τ = J_bᵀ T̃`, computed
    /// without forming `M̃`, `C̃`: `q̇_r = J_b⁻¹ V*_d`,
    /// `q̈_r = J_b⁻¹(V̇*_d − J̇_b q̇_r)` (one LU of `J_b`), then
    /// `τ = M q̈_r + C(q, q̇) q̇_r + G − J_bᵀ(f_G + K_d e_V)` in one recursive
    /// pass. Allocates nothing.
    ///
    /// Regulation (`V_d = V̇_d = 0`, [`Desired::is_at_rest`]) needs no
    /// `J_b⁻¹`: `q̇_r = q̈_r = 0` and the step is never refused for
    /// conditioning, even at an exactly singular `J_b`.
    ///
    /// **Redundant arms (`N > 6`).** `J_b⁻¹` becomes the dynamically
    /// consistent inverse `J̄ = M⁻¹J_bᵀΛ`, `Λ = (J_bM⁻¹J_bᵀ)⁻¹` (REFERENCE
    /// §8; Cholesky of `M` and of `J_bM⁻¹J_bᵀ`, fixed-size), and the
    /// null-space torque of the default posture task
    /// [`Posture::damping`]`(d·I)` ([`Controller::with_null_space_damping`])
    /// is added: `τ = M q̈_r + C q̇_r + G − J_bᵀ(f_G + K_d e_V) + (I −
    /// J_bᵀJ̄ᵀ)τ₀`, `τ₀ = −d q̇`. The projector needs `Λ` in regulation too,
    /// so a step that projects a non-zero `τ₀` is refused
    /// ([`ControlError::IllConditionedJacobian`]) below the conditioning
    /// threshold of the mass-weighted Jacobian; with `d = 0` regulation is
    /// never refused. The authors' fallback, when enabled, compares
    /// Yoshikawa's manipulability `√det(J_bJ_bᵀ)` (`= |det J_b|` for `N = 6`)
    /// with its threshold and then applies no null-space torque.
    /// See [`Controller::step_with_posture`] for a posture stiffness.
    ///
    /// Errors: [`ControlError::NonFiniteInput`], [`ControlError::InvalidTarget`],
    /// [`ControlError::IllConditionedJacobian`] (moving targets only, unless
    /// the fallback ran; for `N > 6` also when projecting), [`ControlError::NonFiniteTorque`]. Never returns a
    /// NaN torque. On an error, command the passive law
    /// `G − J_bᵀ(f_G + K_d e_V)` of [`SafeController`](super::SafeController),
    /// which never refuses a finite state.
    pub fn step<const N: usize>(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
    ) -> Result<Step<N>, ControlError> {
        self.step_impl(arm, q, qd, desired, None)
    }

    /// [`Controller::step`] with a null-space posture task: for `N > 6`
    /// the added joint torque is `(I − J_bᵀJ̄ᵀ)τ₀`,
    /// `τ₀ = −K_n(q − q_n) − D_n q̇`, which the task does not see
    /// (`J_bM⁻¹(I − J_bᵀJ̄ᵀ) = 0`: the operational-space acceleration is the
    /// same with and without it). For `N = 6` the null space is empty and
    /// `posture` is ignored: the result is bit for bit [`Controller::step`].
    ///
    /// Errors as [`Controller::step`].
    pub fn step_with_posture<const N: usize>(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        posture: &Posture<N>,
    ) -> Result<Step<N>, ControlError> {
        self.step_impl(arm, q, qd, desired, Some(posture))
    }

    #[inline(always)]
    fn step_impl<const N: usize>(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        posture: Option<&Posture<N>>,
    ) -> Result<Step<N>, ControlError> {
        let () = AtLeastSix::<N>::OK;
        // One set of joint sines/cosines and one kinematic pass for g, J_b, J̇_b
        // (written out rather than through `pass`: the struct move costs a copy).
        Self::check_inputs(q, qd, desired)?;
        let trig = JointTrig::new(q);
        let (g, jb, jdot) = arm.kinematics_and_derivative_at(&trig, qd);
        let k = Self::errors(&g, &jb, qd, desired);
        let f_g = self.potential.force_de(&k.err);
        let mut elastic = f_g + self.kd * k.e_v;
        // τ = … − J_bᵀ(f_G + K_d e_V) + J_bᵀF_ff.
        if desired.has_wrench() {
            elastic -= desired.wrench;
        }
        if N != 6 {
            return self.redundant_step(arm, &trig, q, qd, desired, &jb, &jdot, &k, f_g, posture);
        }
        let lu = Lu6::new(&jb);
        let det = lu.determinant();
        let conditioning = Self::conditioning(&jb, det);
        let mut out = Step {
            tau: SVector::zeros(),
            e_v: k.e_v,
            f_g,
            v_star: k.v_star,
            vdot_star: Vector6::zeros(),
            qd_r: SVector::zeros(),
            qdd_r: SVector::zeros(),
            det,
            conditioning,
            fallback: false,
        };
        if let Some(threshold) = self.fallback_det {
            if det.abs() < threshold {
                out.tau = arm.gravity_at(&trig) - jb.tr_mul(&elastic);
                out.fallback = true;
                return finite(out);
            }
        }
        if !desired.is_at_rest() {
            self.check_conditioning(conditioning, det)?;
            let qd_r = lu.solve(&k.v_star);
            let vdot_star = acceleration_star(&k.err, &k.e_v, &k.v_star, &desired.acceleration);
            out.qdd_r = lu.solve(&(vdot_star - jdot * qd_r));
            out.vdot_star = vdot_star;
            out.qd_r = qd_r;
        }
        out.tau =
            arm.inverse_dynamics_ref_at(&trig, qd, &out.qd_r, &out.qdd_r) - jb.tr_mul(&elastic);
        finite(out)
    }

    /// The `N > 6` step: `J̄` for the task, `(I − J_bᵀJ̄ᵀ)τ₀` in the null space.
    // Inlined (the `N = 6` instances never contain it): returning `Step<N>`
    // from a separate function costs a copy of ~0.4 kB.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn redundant_step<const N: usize>(
        &self,
        arm: &SerialArm<N>,
        trig: &JointTrig<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        jb: &SMatrix<f64, 6, N>,
        jdot: &SMatrix<f64, 6, N>,
        k: &Kinematics,
        f_g: Vector6<f64>,
        posture: Option<&Posture<N>>,
    ) -> Result<Step<N>, ControlError> {
        let mut elastic = f_g + self.kd * k.e_v;
        if desired.has_wrench() {
            elastic -= desired.wrench;
        }
        let c =
            Consistent::new(&arm.mass_matrix_at(trig), jb).ok_or(ControlError::NonFiniteTorque)?;
        let mut out = Step {
            tau: SVector::zeros(),
            e_v: k.e_v,
            f_g,
            v_star: k.v_star,
            vdot_star: Vector6::zeros(),
            qd_r: SVector::zeros(),
            qdd_r: SVector::zeros(),
            det: c.det,
            conditioning: c.conditioning,
            fallback: false,
        };
        if let Some(threshold) = self.fallback_det {
            if manipulability(jb) < threshold {
                out.tau = arm.gravity_at(trig) - jb.tr_mul(&elastic);
                out.fallback = true;
                return finite(out);
            }
        }
        let tau0 = self.null_torque(q, qd, posture);
        let project = tau0.iter().any(|x| *x != 0.0);
        let moving = !desired.is_at_rest();
        if moving || project {
            self.check_conditioning(c.conditioning, c.det)?;
        }
        // The Λ solves for V* and for the projection are independent: one
        // interleaved pass (`(I − J_bᵀJ̄ᵀ)τ₀ = τ₀ − J_bᵀΛ(M⁻¹J_bᵀ)ᵀτ₀`).
        let zero = Vector6::zeros();
        let (lam_v, lam_t) = c.lambda_pair(
            if moving { &k.v_star } else { &zero },
            &if project { c.minv_jt_tr(&tau0) } else { zero },
        );
        if moving {
            let qd_r = c.minv_jt(&lam_v);
            let vdot_star = acceleration_star(&k.err, &k.e_v, &k.v_star, &desired.acceleration);
            out.qdd_r = c.jbar(&(vdot_star - jdot * qd_r));
            out.vdot_star = vdot_star;
            out.qd_r = qd_r;
        }
        out.tau =
            arm.inverse_dynamics_ref_at(trig, qd, &out.qd_r, &out.qdd_r) - jb.tr_mul(&elastic);
        if project {
            out.tau += tau0 - jb.tr_mul(&lam_t);
        }
        finite(out)
    }

    /// `τ₀` of `posture`, or of the default damping `−d q̇`.
    #[inline(always)]
    fn null_torque<const N: usize>(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        posture: Option<&Posture<N>>,
    ) -> SVector<f64, N> {
        match posture {
            Some(p) => p.torque(q, qd),
            None => -(qd * self.null_damping),
        }
    }

    /// The joint torque of [`Controller::step`] (paper eq. control_law).
    pub fn torque<const N: usize>(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
    ) -> Result<SVector<f64, N>, ControlError> {
        self.step(arm, q, qd, desired).map(|s| s.tau)
    }

    /// The joint torque of [`Controller::step_with_posture`].
    pub fn torque_with_posture<const N: usize>(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        posture: &Posture<N>,
    ) -> Result<SVector<f64, N>, ControlError> {
        self.step_with_posture(arm, q, qd, desired, posture)
            .map(|s| s.tau)
    }

    /// The Lyapunov function `V = ½ e_Vᵀ M̃ e_V + P` (paper eqs. lyapunov,
    /// kinetic_energy), its kinetic part evaluated as the equal
    /// `½ q̇_eᵀ M q̇_e`, `q̇_e = J_b⁻¹ e_V = q̇ − q̇_r`.
    ///
    /// For `N > 6`: `W = ½ q̇_eᵀ M q̇_e + P` with `q̇_e = q̇ − q̇_r`,
    /// `q̇_r = J̄ V*_d` (the default posture has no stiffness, hence no
    /// energy; see [`Controller::lyapunov_with_posture`]).
    ///
    /// Errors as [`Controller::step`] (the fallback does not apply: `M̃`
    /// needs `J_b⁻¹`). In regulation `q̇_e = q̇` and no solve is needed, so
    /// it is never refused for conditioning.
    pub fn lyapunov<const N: usize>(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
    ) -> Result<f64, ControlError> {
        let (kinetic, k) = self.kinetic_and_errors(arm, q, qd, desired)?;
        finite_value(kinetic + self.potential.energy_de(&k.err))
    }

    /// The extended Lyapunov function of a redundant arm with a posture
    /// task (`proofs-notes/control.md` §12):
    /// `W = ½ q̇_eᵀ M q̇_e + P + ½(q − q_n)ᵀK_n(q − q_n)` (J),
    /// `q̇_e = q̇ − J̄ V*_d`. For `N = 6` the posture is ignored and this is
    /// [`Controller::lyapunov`].
    ///
    /// Errors as [`Controller::lyapunov`].
    pub fn lyapunov_with_posture<const N: usize>(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        posture: &Posture<N>,
    ) -> Result<f64, ControlError> {
        let (kinetic, k) = self.kinetic_and_errors(arm, q, qd, desired)?;
        let null = if N == 6 { 0.0 } else { posture.energy(q) };
        finite_value(kinetic + self.potential.energy_de(&k.err) + null)
    }

    /// `½ e_Vᵀ M̃ e_V = ½ q̇_eᵀ M q̇_e` (J), the kinetic part of
    /// [`Controller::lyapunov`]; errors as there.
    pub(crate) fn kinetic_energy<const N: usize>(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
    ) -> Result<f64, ControlError> {
        self.kinetic_and_errors(arm, q, qd, desired).map(|(t, _)| t)
    }

    fn kinetic_and_errors<const N: usize>(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
    ) -> Result<(f64, Kinematics), ControlError> {
        let () = AtLeastSix::<N>::OK;
        // One set of joint sines/cosines for J_b and the kinetic energy, and
        // the potential from the configuration error already formed.
        Self::check_inputs(q, qd, desired)?;
        let trig = JointTrig::new(q);
        let (g, jb) = arm.kinematics_at(&trig);
        let k = Self::errors(&g, &jb, qd, desired);
        let qd_e = if desired.is_at_rest() {
            *qd
        } else if N == 6 {
            let lu = Lu6::new(&jb);
            let det = lu.determinant();
            self.check_conditioning(Self::conditioning(&jb, det), det)?;
            lu.solve(&k.e_v)
        } else {
            let c = Consistent::new(&arm.mass_matrix_at(&trig), &jb)
                .ok_or(ControlError::NonFiniteTorque)?;
            self.check_conditioning(c.conditioning, c.det)?;
            qd - c.jbar(&k.v_star)
        };
        Ok((arm.kinetic_energy_at(&trig, &qd_e), k))
    }

    /// `e_Vᵀ K_d e_V`: the closed loop's predicted `V̇ = −e_Vᵀ K_d e_V`
    /// (paper eq. dissipative). Needs no solve, so it works at singularities.
    ///
    /// For `N > 6` it is `−Ẇ` of the extended balance
    /// (`proofs-notes/control.md` §12) with the default posture
    /// `τ₀ = −d q̇`: `e_VᵀK_d e_V − νᵀτ₀ − νᵀ(Ṁ q̇_r − J̇_bᵀΛV*_d)`,
    /// `ν = (I − J̄J_b) q̇`; see [`Controller::dissipation_rate_with_posture`].
    ///
    /// Errors: [`ControlError::NonFiniteInput`]; [`ControlError::NonFiniteTorque`]
    /// if finite but huge inputs overflow (never an `Ok` that is not finite);
    /// for `N > 6`, [`ControlError::IllConditionedJacobian`] when `ν` or
    /// `q̇_r` is needed and `J_bM⁻¹J_bᵀ` is below the threshold.
    pub fn dissipation_rate<const N: usize>(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
    ) -> Result<f64, ControlError> {
        let () = AtLeastSix::<N>::OK;
        if N == 6 {
            let k = Self::kinematics(arm, q, qd, desired)?;
            return finite_value(k.e_v.dot(&(self.kd * k.e_v)));
        }
        self.redundant_dissipation(arm, q, qd, desired, None)
            .and_then(|(_, d)| finite_value(d))
    }

    /// The power the closed loop dissipates, `−Ẇ` of the extended Lyapunov
    /// function ([`Controller::lyapunov_with_posture`]) under continuous
    /// control, without the published GIC-2's potential defect:
    ///
    /// `e_VᵀK_d e_V − νᵀτ₀ − q̇ᵀK_n(q − q_n) − νᵀ(Ṁ q̇_r − J̇_bᵀΛV*_d)` (W),
    ///
    /// `ν = (I − J̄J_b) q̇` the self-motion velocity, `τ₀ = −K_n(q − q_n) −
    /// D_n q̇`, `Ṁ = C + Cᵀ`; the last term is zero in regulation
    /// (`V*_d = 0`). So `W(t) − W(0) + ∫ dissipation = 0` for GIC-1 and
    /// GIC-2* (`proofs-notes/control.md` §12). Its sign is not guaranteed:
    /// `νᵀD_nq̇ ≥ 0` for `D_n ∝ M` (then `νᵀMq̇ = νᵀMν`), not for a general
    /// `D_n`; `(J̄J_b q̇)ᵀK_n(q − q_n)` has no sign. For `N = 6` the posture
    /// is ignored and this is [`Controller::dissipation_rate`].
    ///
    /// Errors as [`Controller::dissipation_rate`].
    pub fn dissipation_rate_with_posture<const N: usize>(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        posture: &Posture<N>,
    ) -> Result<f64, ControlError> {
        if N == 6 {
            return self.dissipation_rate(arm, q, qd, desired);
        }
        self.redundant_dissipation(arm, q, qd, desired, Some(posture))
            .and_then(|(_, d)| finite_value(d))
    }

    /// `(errors, dissipation)` of [`Controller::dissipation_rate_with_posture`], `N > 6`.
    fn redundant_dissipation<const N: usize>(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        posture: Option<&Posture<N>>,
    ) -> Result<(Kinematics, f64), ControlError> {
        Self::check_inputs(q, qd, desired)?;
        let trig = JointTrig::new(q);
        let (g, jb, jdot) = arm.kinematics_and_derivative_at(&trig, qd);
        let k = Self::errors(&g, &jb, qd, desired);
        let mut d = k.e_v.dot(&(self.kd * k.e_v));
        let tau0 = self.null_torque(q, qd, posture);
        if let Some(p) = posture {
            d -= qd.dot(&(p.k_n() * (q - p.q_n())));
        }
        let moving = !desired.is_at_rest();
        if moving || tau0.iter().any(|x| *x != 0.0) {
            let c = Consistent::new(&arm.mass_matrix_at(&trig), &jb)
                .ok_or(ControlError::NonFiniteTorque)?;
            self.check_conditioning(c.conditioning, c.det)?;
            let nu = c.self_motion(&jb, qd);
            d -= nu.dot(&tau0);
            if moving {
                let y = c.lambda(&k.v_star);
                let qd_r = c.jbar(&k.v_star);
                let cm = arm.coriolis_matrix_at(&trig, qd);
                let mdot_qd_r = cm * qd_r + cm.tr_mul(&qd_r);
                d -= nu.dot(&(mdot_qd_r - jdot.tr_mul(&y)));
            }
        }
        Ok((k, d))
    }

    /// The exact `V̇` of the closed loop under continuous control (no external
    /// torque, no fallback): `Ṗ − f_Gᵀ e_V − e_Vᵀ K_d e_V`. Equal to
    /// `−e_Vᵀ K_d e_V` for GIC-1 and GIC-2*; for GIC-2 it carries the extra
    /// `ξᵀK_ξ(𝓑_ξ − I) e_V` of its inexact gradient.
    ///
    /// For `N > 6`: `Ẇ = (Ṗ − f_Gᵀe_V) −` [`Controller::dissipation_rate`]
    /// (default posture), exact in regulation and tracking.
    ///
    /// Errors as [`Controller::dissipation_rate`].
    pub fn lyapunov_rate<const N: usize>(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
    ) -> Result<f64, ControlError> {
        self.lyapunov_rate_impl(arm, q, qd, desired, None)
    }

    /// `Ẇ` of [`Controller::lyapunov_with_posture`] under continuous control:
    /// `(Ṗ − f_Gᵀe_V) −` [`Controller::dissipation_rate_with_posture`]; for
    /// `N = 6` [`Controller::lyapunov_rate`].
    ///
    /// Errors as [`Controller::dissipation_rate`].
    pub fn lyapunov_rate_with_posture<const N: usize>(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        posture: &Posture<N>,
    ) -> Result<f64, ControlError> {
        self.lyapunov_rate_impl(arm, q, qd, desired, Some(posture))
    }

    fn lyapunov_rate_impl<const N: usize>(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        posture: Option<&Posture<N>>,
    ) -> Result<f64, ControlError> {
        let () = AtLeastSix::<N>::OK;
        if N == 6 {
            let k = Self::kinematics(arm, q, qd, desired)?;
            let f_g = self.potential.force_de(&k.err);
            let p_dot = self.potential.rate_de(&k.err, &k.e_v);
            return finite_value(p_dot - f_g.dot(&k.e_v) - k.e_v.dot(&(self.kd * k.e_v)));
        }
        let (k, d) = self.redundant_dissipation(arm, q, qd, desired, posture)?;
        let f_g = self.potential.force_de(&k.err);
        let p_dot = self.potential.rate_de(&k.err, &k.e_v);
        finite_value(p_dot - f_g.dot(&k.e_v) - d)
    }
}

/// Yoshikawa's manipulability `√det(J_bJ_bᵀ)` (`|det J_b|` for `N = 6`).
pub(crate) fn manipulability<const N: usize>(jb: &SMatrix<f64, 6, N>) -> f64 {
    let jjt: Matrix6<f64> = jb * jb.transpose();
    libm::sqrt(Lu6::new(&jjt).determinant().abs())
}

/// `Ok(v)` if finite; finite inputs that overflow give
/// [`ControlError::NonFiniteTorque`], as in [`Controller::lyapunov`].
fn finite_value(v: f64) -> Result<f64, ControlError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(ControlError::NonFiniteTorque)
    }
}

fn finite<const N: usize>(s: Step<N>) -> Result<Step<N>, ControlError> {
    if all_finite(&s.tau) {
        Ok(s)
    } else {
        Err(ControlError::NonFiniteTorque)
    }
}
