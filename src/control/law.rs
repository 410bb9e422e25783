//! The control law (paper eq. control_law) for the three potentials, the
//! Lyapunov function (paper eq. lyapunov) and its predicted rate.

use core::cmp::Ordering;

use nalgebra::{Matrix6, SMatrix, Vector6};

use super::error::{ControlError, Gain};
use super::lu::Lu6;
use super::potential::{ConfigError, Potential};
use super::velocity::{acceleration_star, ad_inv};
use crate::lie::se3::Pose;
use crate::lie::so3;
use crate::robot::{JointTrig, SerialArm};

/// The desired motion at one instant: `g_d`, its body twist `V_d` and the
/// twist's time derivative `V̇_d` (both body-frame, `ġ_d = g_d V̂_d`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Desired {
    /// `g_d`.
    pub pose: Pose,
    /// Body twist `V_d = [v_d; ω_d]`.
    pub velocity: Vector6<f64>,
    /// `V̇_d`.
    pub acceleration: Vector6<f64>,
}

impl Desired {
    /// A pose held still: `V_d = V̇_d = 0` (regulation).
    pub fn at_rest(pose: Pose) -> Self {
        Self {
            pose,
            velocity: Vector6::zeros(),
            acceleration: Vector6::zeros(),
        }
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
    }
}

/// Everything one control step computes, for callers that want more than
/// the torque (simulators, loggers, tests).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// Joint torque `τ`.
    pub tau: Vector6<f64>,
    /// Velocity error `e_V = V − V*_d`.
    pub e_v: Vector6<f64>,
    /// Elastic wrench `f_G`.
    pub f_g: Vector6<f64>,
    /// `V*_d = Ad_{g_ed} V_d`.
    pub v_star: Vector6<f64>,
    /// `V̇*_d = Ad_{g_ed} V̇_d − ad_{e_V} V*_d` (zero when the fallback ran).
    pub vdot_star: Vector6<f64>,
    /// Reference joint velocity `q̇_r = J_b⁻¹ V*_d` (zero when the fallback ran).
    pub qd_r: Vector6<f64>,
    /// Reference joint acceleration `q̈_r = J_b⁻¹(V̇*_d − J̇_b q̇_r)` (zero when the fallback ran).
    pub qdd_r: Vector6<f64>,
    /// `det J_b`.
    pub det: f64,
    /// `|det J_b| / (‖J_b‖²_F / 6)³`, the conditioning measure.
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
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Controller {
    potential: Potential,
    kd: Matrix6<f64>,
    min_conditioning: f64,
    fallback_det: Option<f64>,
}

/// Finite, symmetric to rounding, and Cholesky-factorable; returns the
/// symmetrised matrix.
pub(crate) fn spd<const N: usize>(
    k: &SMatrix<f64, N, N>,
    gain: Gain,
) -> Result<SMatrix<f64, N, N>, ControlError> {
    let bad = ControlError::BadGain { gain };
    if !k.iter().all(|x| x.is_finite()) {
        return Err(bad);
    }
    let scale = k.amax();
    if (k - k.transpose()).amax() > 1e-12 * scale {
        return Err(bad);
    }
    let sym = (k + k.transpose()) * 0.5;
    match nalgebra::Cholesky::new(sym) {
        Some(_) => Ok(sym),
        None => Err(bad),
    }
}

pub(crate) fn all_finite6(v: &Vector6<f64>) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// Per-step quantities shared by the torque, the Lyapunov function and the
/// safety layer.
pub(crate) struct Kinematics {
    pub(crate) err: ConfigError,
    pub(crate) e_v: Vector6<f64>,
    pub(crate) v_star: Vector6<f64>,
}

/// One checked kinematic pass: the joint trigonometry, `J_b`, `J̇_b` and the
/// errors, computed once per step.
pub(crate) struct Pass {
    pub(crate) trig: JointTrig<6>,
    pub(crate) jb: Matrix6<f64>,
    pub(crate) jdot: Matrix6<f64>,
    pub(crate) k: Kinematics,
}

impl Controller {
    /// A controller from a potential and its gains and the damping `K_d`.
    ///
    /// Every gain must be finite, symmetric (to `1e−12` relative; it is then
    /// symmetrised) and positive definite, else [`ControlError::BadGain`].
    pub fn new(potential: Potential, kd: Matrix6<f64>) -> Result<Self, ControlError> {
        let potential = match potential {
            Potential::LieGroup { kp, kr } => Potential::LieGroup {
                kp: spd(&kp, Gain::Kp)?,
                kr: spd(&kr, Gain::KR)?,
            },
            Potential::LieAlgebra { k_xi } => Potential::LieAlgebra {
                k_xi: spd(&k_xi, Gain::KXi)?,
            },
            Potential::LieAlgebraExact { k_xi } => Potential::LieAlgebraExact {
                k_xi: spd(&k_xi, Gain::KXi)?,
            },
        };
        Ok(Self {
            potential,
            kd: spd(&kd, Gain::Kd)?,
            min_conditioning: DEFAULT_MIN_CONDITIONING,
            fallback_det: None,
        })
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

    /// `P(g, g_d)` of this controller's potential.
    pub fn potential_energy(&self, g: &Pose, g_d: &Pose) -> f64 {
        self.potential.energy(g, g_d)
    }

    /// `f_G(g, g_d)` of this controller's potential.
    pub fn elastic_force(&self, g: &Pose, g_d: &Pose) -> Vector6<f64> {
        self.potential.force(g, g_d)
    }

    fn kinematics(
        arm: &SerialArm<6>,
        q: &Vector6<f64>,
        qd: &Vector6<f64>,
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
    pub(crate) fn check_inputs(
        q: &Vector6<f64>,
        qd: &Vector6<f64>,
        desired: &Desired,
    ) -> Result<(), ControlError> {
        if !(all_finite6(q) && all_finite6(qd) && desired.is_finite()) {
            return Err(ControlError::NonFiniteInput);
        }
        so3::rotation_from_matrix(desired.pose.rotation().matrix())
            .map(drop)
            .map_err(ControlError::InvalidTarget)
    }

    /// Checked inputs, then one kinematic pass for `g`, `J_b`, `J̇_b` and the errors.
    // Inlined: returning the ~0.8 kB struct by value otherwise costs a copy.
    #[inline(always)]
    pub(crate) fn pass(
        arm: &SerialArm<6>,
        q: &Vector6<f64>,
        qd: &Vector6<f64>,
        desired: &Desired,
    ) -> Result<Pass, ControlError> {
        Self::check_inputs(q, qd, desired)?;
        let trig = JointTrig::new(q);
        let (g, jb, jdot) = arm.kinematics_and_derivative_at(&trig, qd);
        let k = Self::errors(&g, &jb, qd, desired);
        Ok(Pass { trig, jb, jdot, k })
    }

    pub(crate) fn errors(
        g: &Pose,
        jb: &Matrix6<f64>,
        qd: &Vector6<f64>,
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
    pub(crate) fn conditioning(jb: &Matrix6<f64>, det: f64) -> f64 {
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
    /// Errors: [`ControlError::NonFiniteInput`], [`ControlError::InvalidTarget`],
    /// [`ControlError::IllConditionedJacobian`] (moving targets only, unless
    /// the fallback ran), [`ControlError::NonFiniteTorque`]. Never returns a
    /// NaN torque. On an error, command the passive law
    /// `G − J_bᵀ(f_G + K_d e_V)` of [`SafeController`](super::SafeController),
    /// which never refuses a finite state.
    pub fn step(
        &self,
        arm: &SerialArm<6>,
        q: &Vector6<f64>,
        qd: &Vector6<f64>,
        desired: &Desired,
    ) -> Result<Step, ControlError> {
        // One set of joint sines/cosines and one kinematic pass for g, J_b, J̇_b
        // (written out rather than through `pass`: the struct move costs a copy).
        Self::check_inputs(q, qd, desired)?;
        let trig = JointTrig::new(q);
        let (g, jb, jdot) = arm.kinematics_and_derivative_at(&trig, qd);
        let k = Self::errors(&g, &jb, qd, desired);
        let f_g = self.potential.force_de(&k.err);
        let elastic = f_g + self.kd * k.e_v;
        let lu = Lu6::new(&jb);
        let det = lu.determinant();
        let conditioning = Self::conditioning(&jb, det);
        let mut out = Step {
            tau: Vector6::zeros(),
            e_v: k.e_v,
            f_g,
            v_star: k.v_star,
            vdot_star: Vector6::zeros(),
            qd_r: Vector6::zeros(),
            qdd_r: Vector6::zeros(),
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

    /// The joint torque of [`Controller::step`] (paper eq. control_law).
    pub fn torque(
        &self,
        arm: &SerialArm<6>,
        q: &Vector6<f64>,
        qd: &Vector6<f64>,
        desired: &Desired,
    ) -> Result<Vector6<f64>, ControlError> {
        self.step(arm, q, qd, desired).map(|s| s.tau)
    }

    /// The Lyapunov function `V = ½ e_Vᵀ M̃ e_V + P` (paper eqs. lyapunov,
    /// kinetic_energy), its kinetic part evaluated as the equal
    /// `½ q̇_eᵀ M q̇_e`, `q̇_e = J_b⁻¹ e_V = q̇ − q̇_r`.
    ///
    /// Errors as [`Controller::step`] (the fallback does not apply: `M̃`
    /// needs `J_b⁻¹`). In regulation `q̇_e = q̇` and no solve is needed, so
    /// it is never refused for conditioning.
    pub fn lyapunov(
        &self,
        arm: &SerialArm<6>,
        q: &Vector6<f64>,
        qd: &Vector6<f64>,
        desired: &Desired,
    ) -> Result<f64, ControlError> {
        let (kinetic, k) = self.kinetic_and_errors(arm, q, qd, desired)?;
        finite_value(kinetic + self.potential.energy_de(&k.err))
    }

    /// `½ e_Vᵀ M̃ e_V = ½ q̇_eᵀ M q̇_e` (J), the kinetic part of
    /// [`Controller::lyapunov`]; errors as there.
    pub(crate) fn kinetic_energy(
        &self,
        arm: &SerialArm<6>,
        q: &Vector6<f64>,
        qd: &Vector6<f64>,
        desired: &Desired,
    ) -> Result<f64, ControlError> {
        self.kinetic_and_errors(arm, q, qd, desired).map(|(t, _)| t)
    }

    fn kinetic_and_errors(
        &self,
        arm: &SerialArm<6>,
        q: &Vector6<f64>,
        qd: &Vector6<f64>,
        desired: &Desired,
    ) -> Result<(f64, Kinematics), ControlError> {
        // One set of joint sines/cosines for J_b and the kinetic energy, and
        // the potential from the configuration error already formed.
        Self::check_inputs(q, qd, desired)?;
        let trig = JointTrig::new(q);
        let (g, jb) = arm.kinematics_at(&trig);
        let k = Self::errors(&g, &jb, qd, desired);
        let qd_e = if desired.is_at_rest() {
            *qd
        } else {
            let lu = Lu6::new(&jb);
            let det = lu.determinant();
            self.check_conditioning(Self::conditioning(&jb, det), det)?;
            lu.solve(&k.e_v)
        };
        Ok((arm.kinetic_energy_at(&trig, &qd_e), k))
    }

    /// `e_Vᵀ K_d e_V`: the closed loop's predicted `V̇ = −e_Vᵀ K_d e_V`
    /// (paper eq. dissipative). Needs no solve, so it works at singularities.
    ///
    /// Errors: [`ControlError::NonFiniteInput`]; [`ControlError::NonFiniteTorque`]
    /// if finite but huge inputs overflow (never an `Ok` that is not finite).
    pub fn dissipation_rate(
        &self,
        arm: &SerialArm<6>,
        q: &Vector6<f64>,
        qd: &Vector6<f64>,
        desired: &Desired,
    ) -> Result<f64, ControlError> {
        let k = Self::kinematics(arm, q, qd, desired)?;
        finite_value(k.e_v.dot(&(self.kd * k.e_v)))
    }

    /// The exact `V̇` of the closed loop under continuous control (no external
    /// torque, no fallback): `Ṗ − f_Gᵀ e_V − e_Vᵀ K_d e_V`. Equal to
    /// `−e_Vᵀ K_d e_V` for GIC-1 and GIC-2*; for GIC-2 it carries the extra
    /// `ξᵀK_ξ(𝓑_ξ − I) e_V` of its inexact gradient.
    ///
    /// Errors as [`Controller::dissipation_rate`].
    pub fn lyapunov_rate(
        &self,
        arm: &SerialArm<6>,
        q: &Vector6<f64>,
        qd: &Vector6<f64>,
        desired: &Desired,
    ) -> Result<f64, ControlError> {
        let k = Self::kinematics(arm, q, qd, desired)?;
        let f_g = self.potential.force_de(&k.err);
        let p_dot = self.potential.rate_de(&k.err, &k.e_v);
        finite_value(p_dot - f_g.dot(&k.e_v) - k.e_v.dot(&(self.kd * k.e_v)))
    }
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

fn finite(s: Step) -> Result<Step, ControlError> {
    if all_finite6(&s.tau) {
        Ok(s)
    } else {
        Err(ControlError::NonFiniteTorque)
    }
}
