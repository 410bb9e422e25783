//! The safety layer: a [`SafeController`] wraps a [`Controller`] and keeps
//! every torque within the actuator limits, crosses singularities smoothly,
//! keeps the sampled loop stable, and returns a torque for every finite
//! state.
//!
//! Any arm with `N ≥ 6` joints: joint-space pieces (limits, speed guard,
//! `M`'s Cholesky, the damping-rate bound) are `N`-sized, task-space pieces
//! 6; for `N > 6` see [`SafeController`] and `proofs-notes/safety.md` §7.
//!
//! One step, in order (each stage reported in [`SafeStep`]):
//!
//! 1. **Elastic wrench** from the saturated potential
//!    `c(φ_t(P_t) + φ_r(P_r))`, translation and rotation saturated apart
//!    (`φ(P) = P` up to `P₀`, `2√(P₀P) − P₀` beyond): the nominal `f_G`
//!    near the goal, a bounded pull beyond; always the exact gradient of one
//!    fixed potential (GIC-1, GIC-2*).
//! 2. **Feed-forward weight** `w`: 1 in regulation (`V_d = V̇_d = 0`, no
//!    `J_b⁻¹` needed, never refused); otherwise a C¹ fade to 0 as the
//!    dimensionless [`conditioning`] drops from [`DEFAULT_BLEND_ON`] to
//!    [`DEFAULT_BLEND_OFF`], times a C¹ fade as the reference joint speed
//!    `q̇_r` nears the speed limit. With `w = 0` the law is the passive
//!    `τ = G − J_bᵀ(f_G + K_d e_V)`.
//! 3. **Damping**: the joint-speed guard (a passive joint torque `−ψ(q̇)`,
//!    C² in `q̇`, from [`SPEED_GUARD_ONSET`] of each limit) and the scale
//!    `s ∈ (0, 1]` of `K_d`, chosen so that
//!    `period · λ_max(M⁻¹(s J_bᵀK_dJ_b + diag ψ')) ≤ margin`
//!    (default [`DEFAULT_SAMPLING_MARGIN`] = 1, the bound for a loop with a
//!    one-sample delay; 2 is the zero-order-hold stability limit).
//! 4. **Torque limits**: the damping and feed-forward torques are scaled
//!    down together, by the largest factor that fits (continuous in the
//!    state); the elastic and gravity torques are never scaled. Only if
//!    they alone exceed a limit is the torque clamped (flagged
//!    [`SafeStep::clamped`]).
//! 5. **Torque rate** (optional, [`Limits::with_torque_rate`]): the change
//!    from the previous step is bounded, then the torque limits re-applied.
//!
//! For an arm whose sampled loop cannot be stabilised by damping alone (a
//! light link at a long period), [`SafeController::for_arm`] also fixes a
//! constant stiffness scale; [`SafeStep::stiffness_margin`] reports the check.
//!
//! Stages 1–4 keep the energy argument exact: in regulation,
//! `V_sat = ½q̇ᵀMq̇ + c(φ_t(P_t) + φ_r(P_r))` obeys `V̇_sat = −SafeStep::dissipation ≤ 0`
//! under continuous control (`proofs-notes/safety.md` §5); clamping and
//! the rate limit are the only stages outside it, and both are flagged.
//!
//! ```
//! use gic::control::{Controller, Desired, Limits, Potential, SafeController};
//! use gic::robot::SerialArm;
//! use gic::nalgebra::{Matrix3, Matrix6, Vector6};
//!
//! let arm = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
//! let k = Matrix3::identity() * 100.0;
//! let gic2 = Controller::new(Potential::lie_algebra(k, k), Matrix6::identity() * 50.0)?;
//! // UR's direct_torque interface runs at 500 Hz.
//! let mut safe = SafeController::new(gic2, Limits::ur5e(), 0.002)?;
//! // Exactly singular wrist (q5 = 0), half a turn from the target: still a torque.
//! let q = Vector6::new(0.2, -0.5, 0.4, 0.6, 0.0, 0.2);
//! let target = Desired::at_rest(arm.forward_kinematics(&Vector6::new(0.2, -0.5, 0.4, 0.6, -0.5, 3.3)));
//! let step = safe.step(&arm, &q, &Vector6::repeat(4.0), &target)?;
//! assert!(step.tau.iter().zip(Limits::ur5e().torque().iter()).all(|(t, l)| t.abs() <= *l));
//! // What a robot that compensates gravity itself (UR direct_torque) expects:
//! let command = step.gravity_compensated();
//! assert_eq!(command, step.tau - step.gravity);
//! # Ok::<(), gic::control::ControlError>(())
//! ```

mod elastic;
mod limits;
mod sampled;
mod saturation;
mod singularity;
mod speed;

use nalgebra::{SMatrix, SVector, Vector6};

use super::error::{ControlError, LimitField};
use super::law::{manipulability, Controller, Desired, Pass};
use super::lu::Lu6;
use super::redundant::Consistent;
use super::velocity::acceleration_star;
use crate::lie::se3::Pose;
use crate::robot::SerialArm;

pub use limits::Limits;
pub use sampled::sampled_stability_limit;
pub use singularity::{conditioning, DEFAULT_BLEND_OFF, DEFAULT_BLEND_ON};
pub use speed::SPEED_GUARD_ONSET;

/// Default sampled-loop margin: `period · λ_max(M⁻¹D) ≤ 1` for the applied
/// joint-space damping `D`. Half the zero-order-hold limit of 2, which is
/// also the limit with a one-sample delay, and leaves room for a plant
/// whose inertia is up to 2× lighter than the model.
pub const DEFAULT_SAMPLING_MARGIN: f64 = 1.0;

/// Share of the sampled-loop margin that the joint-speed guard may use; the
/// rest is left to `K_d`.
pub const SPEED_GUARD_SHARE: f64 = 0.5;

/// Default elastic wrench bound, as a fraction of the smallest torque limit:
/// for GIC-1 and GIC-2 the elastic force is at most `0.75 · minᵢ τ_limit,i`
/// newtons and the elastic moment at most as many newton-metres (21 for the
/// UR5e). A wrist joint, whose Jacobian column is a unit rotation with a
/// lever of about 0.1 m, then sees at most about 21 + 0.1·21 ≈ 23 N·m of its
/// 28 N·m from the elastic wrench.
pub const DEFAULT_ELASTIC_SHARE: f64 = 0.75;

/// Share of the sampled-loop margin the null-space damping of a redundant
/// arm may use (`N > 6`): its rate `period·d·tr(M⁻¹) ≥ period·λ_max(M⁻¹·d(I
/// − J_bᵀJ̄ᵀ))` is capped at this share by lowering `d`; the rest is left
/// to the speed guard and `K_d`.
pub const NULL_SPACE_SHARE: f64 = 0.25;

/// What one safe step commanded, and why. Joint-space fields have `N`
/// entries (6 by default), task-space fields six.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct SafeStep<const N: usize = 6> {
    /// The full joint torque `τ` (N·m), `|τᵢ| ≤ limitᵢ`.
    pub tau: SVector<f64, N>,
    /// The model's gravity torque `G(q)` (N·m).
    pub gravity: SVector<f64, N>,
    /// Weight of the feed-forward `M q̈_r + C q̇_r`: 1 nominal, 0 the passive
    /// law. Includes the singularity blend, the reference-speed fade and any
    /// torque-limit scaling.
    pub feedforward_weight: f64,
    /// Scale of `K_d` actually applied: 1 means the full `K_d`.
    pub damping_scale: f64,
    /// Whether the torque limits acted (feed-forward or damping scaled down,
    /// or a clamp), or the torque-rate limit acted.
    pub saturated: bool,
    /// Whether a joint had to be clamped because its gravity and elastic
    /// torque alone exceeded the limit, or the elastic wrench overflowed and
    /// was dropped. Outside the energy argument.
    pub clamped: bool,
    /// Whether the torque-rate limit acted.
    pub rate_limited: bool,
    /// The smaller of `φ_t'(P_t)`, `φ_r'(P_r)`, in `(0, 1]`: 1 while both
    /// parts are inside the quadratic region of the saturated potential
    /// (then `f_g` is the nominal `f_G` bit for bit), smaller where a part's
    /// pull is bounded. 0 only where an overflowed wrench was dropped.
    pub elastic_scale: f64,
    /// The dimensionless [`conditioning`] of `J_b` (0 at a singularity).
    pub conditioning: f64,
    /// The singularity part of the feed-forward weight, before speed fade
    /// and torque limits (1 in regulation).
    pub singularity_weight: f64,
    /// The speed guard's joint torque actually applied (N·m): `−ψᵢ(q̇ᵢ)`,
    /// zero while `|q̇ᵢ| ≤` [`SPEED_GUARD_ONSET`]`·limitᵢ`, opposing `q̇ᵢ`.
    pub guard_torque: SVector<f64, N>,
    /// `period · u`, `u ≥ λ_max(M⁻¹D)` for the applied incremental damping
    /// `D = sJ_bᵀK_dJ_b + diag(ψᵢ')`: below the margin by construction; the
    /// loop is stable below 2.
    pub sampled_rate: f64,
    /// Velocity error `e_V = V − V*_d` (body frame).
    pub e_v: Vector6<f64>,
    /// The applied elastic wrench `c φ'(P) f_G` (body frame; N, N·m).
    pub f_g: Vector6<f64>,
    /// The saturated potential `c(φ_t(P_t) + φ_r(P_r))` (J).
    pub potential: f64,
    /// Power dissipated by the applied damping (W):
    /// `e_Vᵀ(s K_d)e_V + Σᵢ q̇ᵢψᵢ(q̇ᵢ)`; in regulation `V̇_sat = −dissipation`.
    /// For `N > 6` it also includes `−q̇ᵀτ_null`, the power of the applied
    /// null-space torque (not sign-definite, `proofs-notes/control.md` §12).
    pub dissipation: f64,
    /// `s_applied·λ_min(K_d) / (c·κ·period/2)`: the sampled loop's stiffness
    /// check. The Jury condition `β > α/2` of a spring-damper mode reads
    /// `s·d > c·k·period/2`; above 1 it holds for the stiffest mode `κ`
    /// with the weakest damping `λ_min(K_d)` (`proofs-notes/safety.md` §4).
    /// [`SafeController::for_arm`] fixes `c` so that it stays ≥ 2.
    pub stiffness_margin: f64,
}

impl<const N: usize> SafeStep<N> {
    /// `τ − G(q)`: the command for a robot that compensates gravity itself,
    /// such as UR's `direct_torque` interface (REFERENCE §7).
    pub fn gravity_compensated(&self) -> SVector<f64, N> {
        self.tau - self.gravity
    }

    /// Whether no limit, blend or damping adjustment acted: then `tau` is
    /// bit for bit [`Controller::torque`].
    pub fn is_nominal(&self) -> bool {
        self.feedforward_weight == 1.0
            && self.damping_scale == 1.0
            && !self.saturated
            && self.elastic_scale == 1.0
            && self.guard_torque == SVector::<f64, N>::zeros()
    }
}

/// A [`Controller`] with actuator limits, a smooth singularity blend, a
/// joint-speed guard and a sampled-loop damping bound (see the
/// [module docs](self) for the order of the stages), for an `N`-joint arm
/// (`N ≥ 6`, 6 by default; `N` comes from the [`Limits`]).
///
/// **Redundant arms (`N > 6`).** The feed-forward uses the dynamically
/// consistent inverse `J̄` ([`Controller::step`]); the conditioning of the
/// blend is [`conditioning`] with Yoshikawa's `√det(J_bJ_bᵀ)` for `det`
/// (the same measure as for `N = 6`); the controller's null-space damping
/// `τ₀ = −d q̇` ([`Controller::with_null_space_damping`]) is applied as
/// `(I − J_bᵀJ̄ᵀ)τ₀`, weighted by the singularity blend (in regulation too:
/// the projector needs `(J_bM⁻¹J_bᵀ)⁻¹`), with `d` capped so that its
/// sampled-loop rate stays within [`NULL_SPACE_SHARE`] of the margin, and
/// scaled together with the feed-forward by the torque-limit stage. A
/// posture stiffness (`Posture`) is not supported by the layer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SafeController<const N: usize = 6> {
    controller: Controller,
    limits: Limits<N>,
    period: f64,
    kd_factor: sampled::KdFactor,
    saturation: elastic::Saturation,
    stiffness_scale: f64,
    margin: f64,
    /// `κ`, the potential's stiffness bound, and `λ_min(K_d)`.
    stiffness: f64,
    kd_min: f64,
    blend_off: f64,
    blend_on: f64,
    previous: Option<SVector<f64, N>>,
}

/// Rejects `N < 6` at compile time.
struct AtLeastSix<const N: usize>;

impl<const N: usize> AtLeastSix<N> {
    const OK: () = assert!(
        N >= 6,
        "gic::control::SafeController needs N >= 6 joints (a 6-dimensional task)"
    );
}

fn bad(what: LimitField, value: f64) -> ControlError {
    ControlError::BadLimit {
        what,
        joint: None,
        value,
    }
}

/// The arm's characteristic length (m) for the conditioning measure, or 1
/// if it is not a positive finite number.
#[inline(always)]
fn length_scale<const N: usize>(arm: &SerialArm<N>) -> f64 {
    let length = arm.characteristic_length();
    if length.is_finite() && length > 0.0 {
        length
    } else {
        1.0
    }
}

/// What a stage sequence decided: the torque before the rate limit (N·m),
/// the gravity torque, the feed-forward weight `w` and the torque-limit
/// stage's scales, the damping scale `s`, the blend's inputs and outputs,
/// the speed guard, the sampled-loop bound and the null-space power (W).
struct Outcome<const N: usize> {
    tau: SVector<f64, N>,
    gravity: SVector<f64, N>,
    w: f64,
    ff_scale: f64,
    s: f64,
    d_scale: f64,
    clamped: bool,
    cond: f64,
    sing_w: f64,
    guard: SVector<f64, N>,
    rate_bound: f64,
    null_power: f64,
}

impl<const N: usize> SafeController<N> {
    /// # Construction
    ///
    /// A safety layer around `controller` for a loop of period `period_s`
    /// (s; 0.002 for UR's 500 Hz, 0.001 for 1 kHz), with the defaults:
    /// elastic wrench bound [`DEFAULT_ELASTIC_SHARE`] of the smallest torque
    /// limit, stiffness scale 1, margin [`DEFAULT_SAMPLING_MARGIN`], blend
    /// [`DEFAULT_BLEND_OFF`]–[`DEFAULT_BLEND_ON`].
    ///
    /// # Errors
    /// [`ControlError::BadLimit`] (`Period`) unless `period_s` is finite,
    /// positive and at most [`MAX_CONTROL_PERIOD`](super::MAX_CONTROL_PERIOD)
    /// (0.1 s: a period of 1000 is milliseconds typed as seconds).
    pub fn new(
        controller: Controller,
        limits: Limits<N>,
        period_s: f64,
    ) -> Result<Self, ControlError> {
        let () = AtLeastSix::<N>::OK;
        if !(period_s.is_finite() && period_s > 0.0 && period_s <= super::MAX_CONTROL_PERIOD) {
            return Err(bad(LimitField::Period, period_s));
        }
        // K_d was checked positive definite by Controller::new.
        let kd_factor = sampled::KdFactor::new(controller.kd()).ok_or(ControlError::BadGain {
            gain: super::Gain::Kd,
            defect: super::GainDefect::NotPositive {
                lambda_min: super::error::lambda_min(controller.kd()),
                semidefinite: false,
            },
        })?;
        let bound = DEFAULT_ELASTIC_SHARE * limits.torque().min();
        Ok(Self {
            saturation: elastic::Saturation::for_bound(controller.potential(), bound),
            controller,
            limits,
            period: period_s,
            kd_factor,
            stiffness: elastic::stiffness_bound(controller.potential()),
            kd_min: nalgebra::SymmetricEigen::new(*controller.kd())
                .eigenvalues
                .min(),
            stiffness_scale: 1.0,
            margin: DEFAULT_SAMPLING_MARGIN,
            blend_off: DEFAULT_BLEND_OFF,
            blend_on: DEFAULT_BLEND_ON,
            previous: None,
        })
    }

    /// Bound the elastic wrench of GIC-1 and GIC-2: its force part within
    /// `bound` (N) and its moment part within `bound` (N·m), each from its
    /// own part of the potential, saturated at `P₀ = bound²/(2κ_part)`; a
    /// coupled `K_ξ` is saturated as a whole, `‖f_sat‖ ≤ bound`
    /// ([`Self::saturation_energy`]). GIC-2*'s wrench carries an extra
    /// `‖𝓑_ξ‖`. `f64::INFINITY` turns the saturation off.
    ///
    /// # Errors
    /// [`ControlError::BadLimit`] (`Saturation`) unless `bound > 0` (NaN rejected).
    pub fn with_elastic_bound(mut self, bound: f64) -> Result<Self, ControlError> {
        if bound.is_nan() || bound <= 0.0 {
            return Err(bad(LimitField::Saturation, bound));
        }
        self.saturation = elastic::Saturation::for_bound(self.controller.potential(), bound);
        Ok(self)
    }

    /// Scale the potential's stiffness by the constant `c ∈ (0, 1]`: for a
    /// loop whose period is too long for the stiffness itself
    /// (`period² λ_max(M⁻¹K) ≳ 2·margin`, where no damping stabilises it).
    /// The potential is then `c` times the saturated one, still one fixed
    /// potential.
    ///
    /// # Errors
    /// [`ControlError::BadLimit`] (`StiffnessScale`) outside `(0, 1]`.
    pub fn with_stiffness_scale(mut self, c: f64) -> Result<Self, ControlError> {
        if !(c > 0.0 && c <= 1.0) {
            return Err(bad(LimitField::StiffnessScale, c));
        }
        self.stiffness_scale = c;
        Ok(self)
    }

    /// Replace [`DEFAULT_SAMPLING_MARGIN`].
    ///
    /// # Errors
    /// [`ControlError::BadLimit`] (`SamplingMargin`) outside `(0, 2)`.
    pub fn with_sampling_margin(mut self, margin: f64) -> Result<Self, ControlError> {
        if !(margin > 0.0 && margin < 2.0) {
            return Err(bad(LimitField::SamplingMargin, margin));
        }
        self.margin = margin;
        Ok(self)
    }

    /// Replace the feed-forward blend thresholds of [`conditioning`]: weight 0
    /// at or below `off`, 1 at or above `on`.
    ///
    /// # Errors
    /// [`ControlError::BadLimit`] (`Blend`) unless `0 < off < on ≤ 1`.
    pub fn with_blend(mut self, off: f64, on: f64) -> Result<Self, ControlError> {
        if !(off > 0.0 && off < on && on <= 1.0) {
            return Err(bad(LimitField::Blend, if off > 0.0 { on } else { off }));
        }
        self.blend_off = off;
        self.blend_on = on;
        Ok(self)
    }

    /// # Accessors
    ///
    /// The wrapped controller.
    pub fn controller(&self) -> &Controller {
        &self.controller
    }

    /// The limits.
    pub fn limits(&self) -> &Limits<N> {
        &self.limits
    }

    /// The control period (s).
    pub fn period(&self) -> f64 {
        self.period
    }

    /// The saturation energy (J): while the potential is below it, the
    /// layer leaves it (and the elastic wrench) unmodified. Where the
    /// potential separates it is the smaller of the translational and
    /// rotational parts' `P₀`; each part is saturated only beyond its own.
    pub fn saturation_energy(&self) -> f64 {
        self.saturation.energy()
    }

    /// The constant stiffness scale `c`.
    pub fn stiffness_scale(&self) -> f64 {
        self.stiffness_scale
    }

    /// [`SafeController::new`] with the stiffness scale fixed for `arm`:
    /// the smallest damping scale the sampled-loop bound can choose,
    /// `s_min`, is found over a grid of 5⁵ configurations (`q₂ … q₆` each in
    /// `{−π, −π/2, 0, π/2, 3π/4}`, with the speed guard's share taken), and
    /// `c = min(1, s_min·λ_min(K_d)/(κ·period))` keeps the Jury condition of
    /// the stiffest mode with a factor 2 ([`SafeStep::stiffness_margin`]
    /// ≥ 2 wherever the damping is not reduced by the torque limits). With
    /// the paper's gains, `c = 1` on `ur5e` with armature and on
    /// `ur5e-seo2024` at 1, 2 and 4 ms; on the bare link table (wrist 3:
    /// 2.6e−4 kg·m²) `c` = 0.64 (GIC-1) and 1 (GIC-2, GIC-2*) at 1 ms, 0.16
    /// and 0.32 at 2 ms, 0.040 and 0.080 at 4 ms. Costs about 1.5 ms, once.
    ///
    /// For `N > 6` the same 3125 configurations set `q₂ … q₆`, and each
    /// further joint `k` (0-based) takes the grid value `(i + k) mod 5` of
    /// configuration `i`: a sample of the `5^{N−1}` grid, not all of it.
    ///
    /// # Errors
    /// As [`SafeController::new`].
    pub fn for_arm(
        controller: Controller,
        limits: Limits<N>,
        period_s: f64,
        arm: &SerialArm<N>,
    ) -> Result<Self, ControlError> {
        let mut safe = Self::new(controller, limits, period_s)?;
        let values = [
            -core::f64::consts::PI,
            -core::f64::consts::FRAC_PI_2,
            0.0,
            core::f64::consts::FRAC_PI_2,
            0.75 * core::f64::consts::PI,
        ];
        let room = safe.margin * (1.0 - SPEED_GUARD_SHARE);
        let mut s_min: f64 = 1.0;
        for i in 0..3125 {
            let mut q = SVector::<f64, N>::zeros();
            let mut code = i;
            for k in 1..N {
                if k < 6 {
                    q[k] = values[code % 5];
                    code /= 5;
                } else {
                    q[k] = values[(i + k) % 5];
                }
            }
            let trig = crate::robot::JointTrig::new(&q);
            let (_, jb) = arm.kinematics_at(&trig);
            if let Some(chol) = sampled::JointCholesky::new(&arm.mass_matrix_at(&trig)) {
                let u = period_s * sampled::damping_rate_bound(&chol, &jb, &safe.kd_factor);
                if u > room {
                    s_min = s_min.min(room / u);
                }
            }
        }
        let c = s_min * safe.kd_min / (safe.stiffness * period_s);
        if c < 1.0 {
            safe.stiffness_scale = c;
        }
        Ok(safe)
    }

    /// Forget the previous torque (the torque-rate limit starts afresh).
    pub fn reset(&mut self) {
        self.previous = None;
    }

    /// # Evaluation
    ///
    /// One step of the layer at `(q, q̇)` (rad, rad/s) for `desired`; keeps the
    /// torque for the next step's rate limit. See [`Self::evaluate`].
    ///
    /// # Errors
    /// As [`Self::evaluate`].
    pub fn step(
        &mut self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
    ) -> Result<SafeStep<N>, ControlError> {
        let out = self.evaluate(arm, q, qd, desired, self.previous.as_ref())?;
        self.previous = Some(out.tau);
        Ok(out)
    }

    /// The step without state: `previous` is the torque commanded one period
    /// earlier (for the torque-rate limit; `None` at the first step).
    /// Allocates nothing.
    ///
    /// Total on finite input: for every finite `q`, `q̇` and desired state
    /// (singular configurations, speeds past the limits, far targets) the
    /// result is `Ok` with a finite `tau` within the limits.
    ///
    /// # Errors
    /// - [`ControlError::NonFiniteInput`]: a NaN or infinite input. Nothing
    ///   can be computed; command the previous torque for at most one more
    ///   period, then stop the arm (UR: leave `direct_torque`).
    /// - [`ControlError::InvalidTarget`]: the desired rotation is not
    ///   orthogonal within the checked constructors' tolerance. Keep the
    ///   previous target and build the new one with a checked constructor.
    pub fn evaluate(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        previous: Option<&SVector<f64, N>>,
    ) -> Result<SafeStep<N>, ControlError> {
        if N != 6 {
            return self.evaluate_redundant(arm, q, qd, desired, previous);
        }
        // The kinematic pass written out (as in `Controller::step`): moving
        // the generic `Pass` struct costs copies.
        Controller::check_inputs(q, qd, desired)?;
        let trig = crate::robot::JointTrig::new(q);
        let (g, jb, jdot) = arm.kinematics_and_derivative_at(&trig, qd);
        let k = Controller::errors(&g, &jb, qd, desired);
        let (p, f_nominal, xi) = self.controller.potential().energy_and_force_de(&k.err);
        let el = self.saturation.apply(
            self.controller.potential(),
            &k.err,
            &xi,
            p,
            &f_nominal,
            self.stiffness_scale,
        );

        // Feed-forward: none needed in regulation; else blended on conditioning.
        let lu = Lu6::new(&jb);
        let length = length_scale(arm);
        let cond = conditioning(&jb, lu.determinant(), length);
        let mut qd_r = SVector::<f64, N>::zeros();
        let mut qdd_r = SVector::<f64, N>::zeros();
        let (sing_w, w) = self.feedforward(cond, desired, &k, &jdot, &mut qd_r, &mut qdd_r, |x| {
            lu.solve(x)
        });
        if w == 0.0 {
            qd_r = SVector::zeros();
            qdd_r = SVector::zeros();
        }

        // Damping: speed guard first, K_d scaled into the rest of the margin.
        let m = arm.mass_matrix_at(&trig);
        let (s, guard, rate_bound) = self.damping(&m, &jb, qd);

        let damp_task = (self.controller.kd() * k.e_v) * s;
        let id = if w == 1.0 {
            arm.inverse_dynamics_ref_at(&trig, qd, &qd_r, &qdd_r)
        } else {
            arm.inverse_dynamics_ref_at(&trig, qd, &(qd_r * w), &(qdd_r * w))
        };
        let full = id - jb.tr_mul(&(el.force + damp_task)) - guard;
        let gravity = arm.gravity_at(&trig);
        let limit = self.limits.torque();
        let within = full.iter().zip(limit.iter()).all(|(t, l)| t.abs() <= *l);

        let (tau, ff_scale, d_scale, clamped) = if within && !el.dropped {
            (full, 1.0, 1.0, false)
        } else {
            let statics = gravity - jb.tr_mul(&el.force);
            let damping = -jb.tr_mul(&damp_task) - guard;
            let feedforward = if w == 0.0 {
                SVector::<f64, N>::zeros()
            } else {
                id - gravity
            };
            let e = saturation::enforce(&statics, &damping, &feedforward, limit);
            (e.tau, e.feedforward, e.damping, e.clamped || el.dropped)
        };
        Ok(self.report(
            Outcome {
                tau,
                gravity,
                w,
                ff_scale,
                s,
                d_scale,
                clamped,
                cond,
                sing_w,
                guard,
                rate_bound,
                null_power: 0.0,
            },
            &el,
            &k,
            qd,
            previous,
        ))
    }

    /// The torque-rate limit, then the report: what both stage sequences
    /// (6 joints, and `N > 6`) decided, with `dissipation` less the
    /// null-space torque's power `null_power` (0 for 6 joints: `x − 0` is
    /// exact, so the 6-joint bits are unchanged).
    #[inline(always)]
    fn report(
        &self,
        o: Outcome<N>,
        el: &elastic::Elastic,
        k: &super::law::Kinematics,
        qd: &SVector<f64, N>,
        previous: Option<&SVector<f64, N>>,
    ) -> SafeStep<N> {
        let Outcome {
            mut tau,
            gravity,
            w,
            ff_scale,
            s,
            d_scale,
            clamped,
            cond,
            sing_w,
            guard,
            rate_bound,
            null_power,
        } = o;
        let limit = self.limits.torque();
        let mut rate_limited = false;
        if let (Some(rate), Some(prev)) = (self.limits.torque_rate(), previous) {
            (tau, rate_limited) = saturation::limit_rate(&tau, prev, rate, self.period, limit);
        }
        let dissipation = if d_scale == 0.0 {
            0.0
        } else {
            d_scale * (s * k.e_v.dot(&(self.controller.kd() * k.e_v)) + guard.dot(qd))
        } - null_power;
        SafeStep {
            tau,
            gravity,
            feedforward_weight: w * ff_scale,
            damping_scale: s * d_scale,
            saturated: ff_scale < 1.0 || d_scale < 1.0 || clamped || rate_limited,
            clamped,
            rate_limited,
            elastic_scale: el.scale,
            conditioning: cond,
            singularity_weight: sing_w,
            // ψ may overflow at absurd speeds, where the damping scale is 0.
            guard_torque: if d_scale == 0.0 {
                SVector::<f64, N>::zeros()
            } else {
                -guard * d_scale
            },
            sampled_rate: rate_bound * d_scale,
            e_v: k.e_v,
            f_g: el.force,
            potential: el.potential,
            dissipation,
            stiffness_margin: s * d_scale * self.kd_min
                / (self.stiffness_scale * self.stiffness * 0.5 * self.period),
        }
    }

    /// The `N > 6` stage sequence.
    #[inline(never)]
    fn evaluate_redundant(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        previous: Option<&SVector<f64, N>>,
    ) -> Result<SafeStep<N>, ControlError> {
        let Pass { trig, jb, jdot, k } = Controller::pass(arm, q, qd, desired)?;
        let (p, f_nominal, xi) = self.controller.potential().energy_and_force_de(&k.err);
        let el = self.saturation.apply(
            self.controller.potential(),
            &k.err,
            &xi,
            p,
            &f_nominal,
            self.stiffness_scale,
        );

        // Feed-forward: none needed in regulation; else blended on conditioning.
        let length = length_scale(arm);
        let mut qd_r = SVector::<f64, N>::zeros();
        let mut qdd_r = SVector::<f64, N>::zeros();
        // M and the dynamically consistent inverse before the blend: the
        // null-space projector needs them in regulation too.
        let m = arm.mass_matrix_at(&trig);
        let consistent = Consistent::new(&m, &jb);
        let cond = conditioning(&jb, manipulability(&jb), length);
        let (sing_w, w) = match &consistent {
            Some(c) if c.is_factored() => {
                self.feedforward(cond, desired, &k, &jdot, &mut qd_r, &mut qdd_r, |x| {
                    c.jbar(x)
                })
            }
            // No usable Λ: no feed-forward and no projection.
            _ => (0.0, 0.0),
        };
        if w == 0.0 {
            qd_r = SVector::zeros();
            qdd_r = SVector::zeros();
        }

        // Damping: speed guard first, K_d scaled into the rest of the margin.
        let (s, guard, rate_bound, null) =
            self.redundant_damping(&m, &jb, qd, consistent.as_ref(), cond);

        let damp_task = (self.controller.kd() * k.e_v) * s;
        let id = if w == 1.0 {
            arm.inverse_dynamics_ref_at(&trig, qd, &qd_r, &qdd_r)
        } else {
            arm.inverse_dynamics_ref_at(&trig, qd, &(qd_r * w), &(qdd_r * w))
        };
        let full = id - jb.tr_mul(&(el.force + damp_task)) - guard + null;
        let gravity = arm.gravity_at(&trig);
        let limit = self.limits.torque();
        let within = full.iter().zip(limit.iter()).all(|(t, l)| t.abs() <= *l);

        let (tau, ff_scale, d_scale, clamped) = if within && !el.dropped {
            (full, 1.0, 1.0, false)
        } else {
            let statics = gravity - jb.tr_mul(&el.force);
            let damping = -jb.tr_mul(&damp_task) - guard;
            // The null-space torque is scaled with the feed-forward.
            let feedforward = if w == 0.0 { null } else { id - gravity + null };
            let e = saturation::enforce(&statics, &damping, &feedforward, limit);
            (e.tau, e.feedforward, e.damping, e.clamped || el.dropped)
        };
        Ok(self.report(
            Outcome {
                tau,
                gravity,
                w,
                ff_scale,
                s,
                d_scale,
                clamped,
                cond,
                sing_w,
                guard,
                rate_bound,
                null_power: ff_scale * null.dot(qd),
            },
            &el,
            &k,
            qd,
            previous,
        ))
    }

    /// `(s, ψ, period·u)`: the `K_d` scale, the speed guard's torque `ψ(q̇)`
    /// (N·m, applied as `−ψ`; slopes `ψᵢ' = bᵢρᵢ`) and the resulting bound
    /// on `period · λ_max` of the incremental damping.
    fn damping(
        &self,
        m: &SMatrix<f64, N, N>,
        jb: &SMatrix<f64, 6, N>,
        qd: &SVector<f64, N>,
    ) -> (f64, SVector<f64, N>, f64) {
        let Some(chol) = sampled::JointCholesky::new(m) else {
            // No usable inertia: no damping can be certified stable.
            return (0.0, SVector::zeros(), 0.0);
        };
        // Nothing reserved: `x − 0` and `x + 0` are exact, the 6-joint bits.
        self.damping_with(&chol, jb, qd, 0.0, self.period)
    }

    /// [`Self::damping`] with `reserved` of the sampled-loop margin already
    /// taken (the redundant arm's null-space damping), on a factored `M`.
    #[inline(always)]
    fn damping_with(
        &self,
        chol: &sampled::JointCholesky<N>,
        jb: &SMatrix<f64, 6, N>,
        qd: &SVector<f64, N>,
        reserved: f64,
        h: f64,
    ) -> (f64, SVector<f64, N>, f64) {
        let speed = self.limits.joint_speed();
        let rho = qd.zip_map(speed, speed::engagement);
        let total: f64 = rho.sum();
        let mut psi = SVector::<f64, N>::zeros();
        let mut guard_rate = 0.0;
        if total > 0.0 {
            // Each engaged joint alone may use the guard's share; together no
            // more. The slope ψ' = bρ is what the sampled loop sees.
            let share = SPEED_GUARD_SHARE * self.margin / total.max(1.0);
            for i in 0..N {
                if rho[i] > 0.0 {
                    let b = share / (h * chol.inverse_diagonal(i));
                    psi[i] = b * speed::guard_profile(qd[i], speed[i]);
                }
            }
            guard_rate = SPEED_GUARD_SHARE * self.margin * total.min(1.0);
        }
        let u = h * sampled::damping_rate_bound(chol, jb, &self.kd_factor);
        let room = self.margin - guard_rate - reserved;
        let s = if u <= room { 1.0 } else { room / u };
        (s, psi, s * u + guard_rate + reserved)
    }

    /// Weights of the feed-forward `(singularity, total)`, filling `q̇_r`,
    /// `q̈_r` from `solve` (`J_b⁻¹`, or `J̄` for `N > 6`) when it is used.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn feedforward(
        &self,
        cond: f64,
        desired: &Desired,
        k: &super::law::Kinematics,
        jdot: &SMatrix<f64, 6, N>,
        qd_r: &mut SVector<f64, N>,
        qdd_r: &mut SVector<f64, N>,
        solve: impl Fn(&Vector6<f64>) -> SVector<f64, N>,
    ) -> (f64, f64) {
        if desired.is_at_rest() {
            (1.0, 1.0)
        } else {
            let sw = singularity::blend_weight(cond, self.blend_off, self.blend_on);
            if sw > 0.0 {
                *qd_r = solve(&k.v_star);
                let vdot_star = acceleration_star(&k.err, &k.e_v, &k.v_star, &desired.acceleration);
                *qdd_r = solve(&(vdot_star - jdot * *qd_r));
                let speed_w = qd_r
                    .iter()
                    .zip(self.limits.joint_speed().iter())
                    .fold(1.0, |acc, (v, l)| acc * (1.0 - speed::engagement(*v, *l)));
                (sw, sw * speed_w)
            } else {
                (0.0, 0.0)
            }
        }
    }

    /// `N > 6`: the damping stage as [`Self::damping`] with the null-space
    /// damping's share reserved, and the null-space torque
    /// `w_sing · (I − J_bᵀJ̄ᵀ)(−d_eff q̇)` (`w_sing` the blend weight of
    /// `cond`, in regulation too; `d_eff` capped at [`NULL_SPACE_SHARE`]).
    #[inline(never)]
    fn redundant_damping(
        &self,
        m: &SMatrix<f64, N, N>,
        jb: &SMatrix<f64, 6, N>,
        qd: &SVector<f64, N>,
        consistent: Option<&Consistent<N>>,
        cond: f64,
    ) -> (f64, SVector<f64, N>, f64, SVector<f64, N>) {
        let h = self.period;
        let Some(chol) = sampled::JointCholesky::new(m) else {
            return (0.0, SVector::zeros(), 0.0, SVector::zeros());
        };
        let d = self.controller.null_space_damping();
        let weight = singularity::blend_weight(cond, self.blend_off, self.blend_on);
        let (reserved, null) = match consistent {
            Some(c) if c.is_factored() && d > 0.0 && weight > 0.0 => {
                // λ_max(M⁻¹(I − J_bᵀJ̄ᵀ)) ≤ λ_max(M⁻¹) ≤ tr M⁻¹.
                let mut trace = 0.0;
                for i in 0..N {
                    trace += chol.inverse_diagonal(i);
                }
                let cap = NULL_SPACE_SHARE * self.margin;
                let u = h * d * weight * trace;
                let d_eff = if u <= cap { d } else { d * cap / u };
                let tau0 = -(qd * d_eff);
                (
                    h * d_eff * weight * trace,
                    c.project_torque(jb, &tau0) * weight,
                )
            }
            _ => (0.0, SVector::zeros()),
        };
        let (s, guard, rate) = self.damping_with(&chol, jb, qd, reserved, h);
        (s, guard, rate, null)
    }

    /// The saturated potential `c(φ_t(P_t) + φ_r(P_r))` at `(g, g_d)` (J) of this layer.
    pub fn potential_energy(&self, g: &Pose, g_d: &Pose) -> f64 {
        let c = super::potential::ConfigError::new(g, g_d);
        let (p, f, xi) = self.controller.potential().energy_and_force_de(&c);
        self.saturation
            .apply(
                self.controller.potential(),
                &c,
                &xi,
                p,
                &f,
                self.stiffness_scale,
            )
            .potential
    }

    /// `V_sat = ½ q̇_eᵀ M q̇_e + c(φ_t(P_t) + φ_r(P_r))` (J), `q̇_e = q̇ − q̇_r` (`q̇_e = q̇` in
    /// regulation, where no solve is needed and nothing is refused).
    ///
    /// # Errors
    /// As [`Controller::lyapunov`] for moving targets.
    pub fn lyapunov(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
    ) -> Result<f64, ControlError> {
        let kinetic = self.controller.kinetic_energy(arm, q, qd, desired)?;
        let v = kinetic + self.potential_energy(&arm.forward_kinematics(q), &desired.pose);
        if v.is_finite() {
            Ok(v)
        } else {
            Err(ControlError::NonFiniteTorque)
        }
    }
}
