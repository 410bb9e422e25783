//! The safety layer: a [`SafeController`] wraps a [`Controller`] and keeps
//! every torque within the actuator limits, every joint within its speed
//! limit and its range, crosses singularities smoothly, keeps the sampled
//! loop stable, keeps an energy argument, and returns a torque for every
//! finite state.
//!
//! Any arm with `N ≥ 6` joints: joint-space pieces (limits, speed guard,
//! governor, barrier, `M`'s Cholesky, the damping-rate bound) are
//! `N`-sized, task-space pieces 6; for `N > 6` see [`SafeController`] and
//! `proofs-notes/safety.md` §7.
//!
//! One step, in order (each stage reported in [`SafeStep`]). Each stage is
//! one function in its own module (private; its doc comment states the
//! stage's contract, its `proofs-notes/safety.md` section and its tests), and
//! the step is the sequence of the five calls, after the model at `q`
//! (kinematics, `M` and its Cholesky factor) is computed once:
//!
//! | stage | function (module) | `safety.md` | tests |
//! |---|---|---|---|
//! | 1. law's terms | `law_terms` (`law_terms`) | §1, §2, §6 | `control_safety::transparent_in_the_interior`, `elastic_wrench_is_the_gradient` |
//! | 2. passive joint terms | `passive_terms` (`passive`; `speed`, `barrier`, `sampled`) | §4, §6, §7, §8 | `control_safety::speed_guard_is_passive_and_monotone`, `total_on_finite_input` (claim 7) |
//! | 3. governor and limits | `main_torque` (`governor`; `brake` with a rate limit) | §1, §8, §15 | `control_safety::total_on_finite_input`, `sim_safety::joint_speeds_stay_within_1_2x_the_limit`, `sim_safety_rate::vendor_envelope_holds_with_a_torque_rate_limit` |
//! | 4. tank | `tank_stage`, `Tanked::book` (`tank`; `saturation`, `elastic`) | §2, §3, §9 | `sim_safety::storage_identity_with_the_layer_active` |
//! | 5. rate limit on the command sent | `rate_stage` (`rate`) | §9, §15 | `control_safety::first_command_respects_the_rate_limit`, `total_on_finite_input`, `sim_safety_rate::vendor_envelope_holds_with_a_torque_rate_limit` |
//!
//! 1. **The plain law's terms**: the elastic wrench `f_G` (times the
//!    constant stiffness scale `c`, 1 by default), the feed-forward with its
//!    weight `w` (1 in regulation; otherwise a C¹ fade to 0 as the
//!    dimensionless [`conditioning`] drops from [`DEFAULT_BLEND_ON`] to
//!    [`DEFAULT_BLEND_OFF`], times a fade as the reference joint speed nears
//!    its limit), and the damping `s K_d e_V` with `s ∈ (0, 1]` chosen so
//!    that `period · λ_max(M⁻¹D) ≤ margin` for the applied joint damping
//!    (default [`DEFAULT_SAMPLING_MARGIN`] = 1).
//! 2. **Passive joint terms**: the joint-speed guard `−ψ(q̇)` (C², from
//!    [`SPEED_GUARD_ONSET`] of each limit), and near the end of a joint range
//!    the barrier `−∂B/∂q` and its damping ([`BARRIER_WIDTH`],
//!    [`BARRIER_SHARE`]); for `N > 6` the null-space torque (damping, the
//!    posture task, and the barrier pushed through the null space first).
//! 3. **The governor and the torque limits**: joint by joint the torque is
//!    clamped into the interval that keeps the joint below its speed limit
//!    and stops it before the end of its range ([`GOVERNOR_GAIN`],
//!    [`GOVERNOR_RANGE_MARGIN`]) and within `±τ_limit`. This uses each
//!    joint's own headroom in the current configuration, as clipping does.
//! 4. **The energy tank**: the power of everything the plain law's storage
//!    `V = ½ėᵀMė + cP + B` does not account for is booked in a tank
//!    ([`DEFAULT_TANK_RESERVE`]); while the tank's level is low and the
//!    torque would draw on it, the torque blends toward the passive law of
//!    the saturated potential `cΦ` (`Φ = φ_t(P_t) + φ_r(P_r)`, bounded pull,
//!    damping and feed-forward scaled into the limits), which never draws on
//!    it ([`SafeStep::tank_weight`]).
//! 5. **Torque rate** (optional, [`Limits::with_torque_rate`]): the change
//!    of the command sent ([`SafeStep::command`] of the [`RobotGravity`],
//!    `τ − G` by default, libfranka's `τ_d`) from the previous step (from
//!    the [`InitialTorque`] at the first) is bounded, then the torque limits
//!    re-applied. The governor of stage 3 plans its brake for the rate
//!    (`proofs-notes/safety.md` §15).
//!
//! **Energy.** Under continuous control, `V + F` (F the tank's content,
//! [`SafeStep::storage`]) changes only by what the tank spills at its top
//! ([`SafeStep::dissipation`] ≥ 0), whatever the stages did; the tank's
//! level `T = F + c(P − Φ) ≥ 0` ([`SafeStep::tank`]) bounds what the layer
//! can have added beyond the passive law: `V_sat(t) ≤ V_sat(0) + T(0)`,
//! `V_sat = V − c(P − Φ)` ([`SafeController::lyapunov`]). Only a clamp
//! (gravity alone beyond a limit) and the rate limit are outside it, and both
//! are flagged (`proofs-notes/safety.md` §9).
//!
//! ```
//! use gic::control::{Controller, Desired, Limits, Potential, SafeController};
//! use gic::robot::SerialArm;
//! use gic::nalgebra::{Matrix3, Matrix6, Vector6};
//!
//! let arm = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
//! let k = Matrix3::identity() * 100.0;
//! let gic2 = Controller::new(Potential::lie_algebra(k, k), Matrix6::identity() * 50.0)?;
//! // UR's direct_torque interface runs at 500 Hz; the layer checks the arm.
//! let mut safe = SafeController::new(gic2, Limits::ur5e(), 0.002, &arm)?;
//! // Exactly singular wrist (q5 = 0), half a turn from the target: still a torque.
//! let q = Vector6::new(0.2, -0.5, 0.4, 0.6, 0.0, 0.2);
//! let target = Desired::at_rest(arm.forward_kinematics(&Vector6::new(0.2, -0.5, 0.4, 0.6, -0.5, 3.3)));
//! let step = safe.step(&arm, &q, &Vector6::repeat(4.0), &target)?;
//! assert!(step.tau.iter().zip(Limits::ur5e().torque().iter()).all(|(t, l)| t.abs() <= *l));
//! assert!(step.tank >= 0.0);
//! // What a robot that compensates gravity itself (UR direct_torque) expects:
//! let command = step.gravity_compensated();
//! assert_eq!(command, step.tau - step.gravity);
//! # Ok::<(), gic::control::ControlError>(())
//! ```

mod barrier;
mod brake;
mod change;
mod elastic;
mod force_cap;
mod governor;
mod impact;
mod law_terms;
mod layer;
mod limits;
mod modal;
mod passive;
mod rate;
mod robot_gravity;
mod sampled;
mod saturation;
mod singularity;
mod speed;
mod tank;

use nalgebra::{SVector, Vector6};

use super::error::{ControlError, LimitField};
use super::law::{Controller, Desired};
use super::redundant::{Consistent, Posture};
use super::Potential;
use crate::lie::se3::{self, Pose};
use crate::robot::SerialArm;

pub use barrier::{BARRIER_SHARE, BARRIER_WIDTH};
pub use brake::RATE_BRAKE_INERTIA_SHARE;
pub use governor::{GOVERNOR_GAIN, GOVERNOR_RANGE_MARGIN, GOVERNOR_SPEED_SHARE};
pub use impact::{IMPACT_BRAKE_SHARE, ISO_TS_15066_HAND_ENERGY};
pub use limits::Limits;
pub use modal::MODAL_TARGET_SHARE;
pub use robot_gravity::RobotGravity;
pub use sampled::sampled_stability_limit;
pub use singularity::{conditioning, DEFAULT_BLEND_OFF, DEFAULT_BLEND_ON};
pub use speed::SPEED_GUARD_ONSET;
pub use tank::{DEFAULT_TANK_RESERVE, TANK_LOW_SHARE, TANK_TOP_SHARE};

pub use layer::{
    InitialTorque, SafeController, DEFAULT_ELASTIC_SHARE, DEFAULT_SAMPLING_MARGIN,
    MIN_DAMPING_SCALE, NULL_SPACE_SHARE, RANGE_DAMPING_SHARE, SPEED_GUARD_SHARE,
};

/// What one safe step commanded, and why. Joint-space fields have `N`
/// entries (6 by default), task-space fields six.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct SafeStep<const N: usize = 6> {
    /// The full joint torque `τ` (N·m), `|τᵢ| ≤ limitᵢ`.
    pub tau: SVector<f64, N>,
    /// The model's gravity torque `G(q)` (N·m), payload included.
    pub gravity: SVector<f64, N>,
    /// The gravity torque of the arm alone, without the model's payload
    /// (N·m; [`SerialArm::arm_gravity`]): `gravity` when there is none.
    pub arm_gravity: SVector<f64, N>,
    /// Weight of the feed-forward `M q̈_r + C q̇_r`: 1 nominal, 0 the passive
    /// law. Includes the singularity blend and the reference-speed fade.
    pub feedforward_weight: f64,
    /// Scale `s` of `K_d` from the sampled-loop bound: 1 means the full `K_d`.
    pub damping_scale: f64,
    /// Whether the governor or the torque limits cut a joint's torque, the
    /// tank blended toward the passive law, or the torque-rate limit acted.
    pub saturated: bool,
    /// Whether the governor or the torque limits cut a joint's torque.
    pub governed: bool,
    /// Whether a joint had to be clamped because its gravity and elastic
    /// torque alone exceeded the limit in the passive law, the elastic
    /// wrench overflowed and was dropped, or the tank was empty and the
    /// torque still drew on it (only in tracking with `w < 1`, where the
    /// moving target does work on `cΦ` that no torque refuses; the content
    /// is held at `−c(P − Φ)`). Outside the energy argument.
    pub clamped: bool,
    /// Whether the torque-rate limit acted. It bounds the change of the
    /// command sent, [`SafeStep::command`] of the controller's
    /// [`RobotGravity`] (`τ − G` by default, libfranka's `τ_d`), from one
    /// [`SafeController::step`] to the next.
    pub rate_limited: bool,
    /// The weight `α ∈ [0, 1]` of the main torque (stages 1–3) against the
    /// passive law: 1 unless the tank is low.
    pub tank_weight: f64,
    /// The tank's level `T = F + c(P − Φ)` (J), ≥ 0: what the layer may still
    /// add beyond the passive law.
    pub tank: f64,
    /// The tank's content `F` (J) at this step, kept in `[−c(P − Φ),
    /// reserve]` (so the gap `c(P − Φ)` is `tank − tank_content`).
    pub tank_content: f64,
    /// `Ḟ = −V̇ − dissipation` (W): the rate [`SafeController::step`]
    /// integrates over the period, so that `V + F` changes only by the spill
    /// and by the work of forces from outside (a payload, a contact). While
    /// the tank is overdrawn (flagged in [`Self::clamped`]) it is the rate
    /// of the content's floor, `−d(c(P − Φ))/dt`: the level stays at 0.
    pub tank_rate: f64,
    /// The plain law's storage at this state (J):
    /// `V = ½ėᵀMė + cP + B (+ ½(q − q_n)ᵀK_n(q − q_n))`, `ė = q̇ − w q̇_r`,
    /// `B` the range barrier.
    pub storage: f64,
    /// `V̇` (W) under the commanded torque, from the power balance
    /// `ėᵀ(τ − M q̈_r − C q̇_r − G) + ∂(cP)·e_V + q̇ᵀ∂B − ẇ ėᵀM q̇_r` (exact
    /// under continuous control; `q̇_r`, `q̈_r` weighted by `w`, `ẇ q̇_r` the
    /// weight's own move).
    pub storage_rate: f64,
    /// The smaller of `φ_t'(P_t)`, `φ_r'(P_r)` of the passive fallback's
    /// saturated potential, in `(0, 1]` (1 inside its quadratic region).
    /// 0 only where an overflowed wrench was dropped.
    pub elastic_scale: f64,
    /// The dimensionless [`conditioning`] of `J_b` (0 at a singularity).
    pub conditioning: f64,
    /// The singularity part of the feed-forward weight, before the speed
    /// fade (1 in regulation).
    pub singularity_weight: f64,
    /// The speed guard's joint torque (N·m): `−ψᵢ(q̇ᵢ)`, zero while
    /// `|q̇ᵢ| ≤` [`SPEED_GUARD_ONSET`]`·limitᵢ`, opposing `q̇ᵢ`.
    pub guard_torque: SVector<f64, N>,
    /// The barrier's joint torque near the ends of the ranges (N·m):
    /// `−∂B/∂q` and its damping; zero away from them.
    pub barrier_torque: SVector<f64, N>,
    /// The impact brake's joint torque (N·m,
    /// [`SafeController::with_impact_energy`]): `J_vᵀF_b`, zero without it.
    pub brake_torque: SVector<f64, N>,
    /// `period · u`, `u ≥ λ_max(M⁻¹D)` for the applied incremental damping
    /// `D = sJ_bᵀK_dJ_b + diag(ψᵢ') + (barrier damping)`: below the margin by
    /// construction; the loop is stable below 2.
    pub sampled_rate: f64,
    /// Velocity error `e_V = V − V*_d` (body frame).
    pub e_v: Vector6<f64>,
    /// The applied elastic wrench (body frame; N, N·m): `c f_G`, blended
    /// toward the saturated one by `1 − α`.
    pub f_g: Vector6<f64>,
    /// The potential `cP` of the wrapped law at this state (J).
    pub potential: f64,
    /// Power the tank spills at its top (W), ≥ 0: under continuous control,
    /// `V + F + ∫dissipation` changes only by the external work.
    pub dissipation: f64,
    /// `s·λ_min(K_d) / (c·κ·period/2)`: the sampled loop's stiffness
    /// check (Jury's `β > α/2` for the stiffest mode with the weakest
    /// damping, `proofs-notes/safety.md` §4); [`SafeController::new`] fixes
    /// `c` so that it stays ≥ 2.
    pub stiffness_margin: f64,
    /// What to log, one flag per stage that acted at this step (issue 23.4;
    /// [`SafeStep::governed`] and [`SafeStep::rate_limited`] are the
    /// governor's and the rate limit's):
    /// the joint-range barrier (`barrier_torque ≠ 0`).
    pub barrier_acted: bool,
    /// The joint-speed guard (`guard_torque ≠ 0`).
    pub guard_acted: bool,
    /// The singularity blend (`singularity_weight < 1`: the feed-forward
    /// faded near a singularity).
    pub singularity_blended: bool,
    /// The tank's blend toward the passive law (`tank_weight < 1`).
    pub tank_blended: bool,
    /// The position error `‖p − p_d‖` (m) of the controlled frame to the
    /// applied target ([`SafeStep::target`]).
    pub position_error: f64,
    /// The rotation error `θ ∈ [0, π]` (rad), the angle of `R_dᵀR`.
    pub rotation_error: f64,
    /// The target applied at this step, `g_d` of the law (and of the pose
    /// errors): the requested one unless [`SafeController::step`] is still
    /// paying a change toward it ([`SafeController::set_controller`]).
    pub target: Pose,
    /// The target requested at this step (`desired.pose`).
    pub requested_target: Pose,
    /// The applied stiffness `κ` (N/m; GIC-1: `max(λ_max K_p, 2λ_max
    /// K_R)`, GIC-2: `λ_max K_ξ`; the stiffest direction).
    pub stiffness: f64,
    /// `κ` of the gains requested by [`SafeController::set_controller`].
    pub requested_stiffness: f64,
    /// The energy (J) the change of target or gains put into the storage at
    /// this step, paid from the tank (negative: released into it).
    pub change_energy: f64,
    /// What a released change could not put into the full tank (J, ≥ 0):
    /// `V + F` drops by it.
    pub change_spill: f64,
    /// Whether the applied target or gains still differ from the requested
    /// ones (the tank could not pay the whole change yet).
    pub change_pending: bool,
}

impl<const N: usize> SafeStep<N> {
    /// `τ − G(q)`: the command for a robot that compensates the gravity of
    /// its links and of the model's payload itself, such as UR's
    /// `direct_torque` interface with the payload set on the pendant, or
    /// libfranka told the load with `setLoad` (REFERENCE §7). The same as
    /// [`SafeStep::command`]`(`[`RobotGravity::ArmAndPayload`]`)`.
    pub fn gravity_compensated(&self) -> SVector<f64, N> {
        self.tau - self.gravity
    }

    /// The command for a robot that adds `robot` gravity itself (N·m):
    /// `τ − G_arm(q)` ([`RobotGravity::Arm`]), `τ − G(q)`
    /// ([`RobotGravity::ArmAndPayload`]) or `τ` ([`RobotGravity::None`]).
    pub fn command(&self, robot: RobotGravity) -> SVector<f64, N> {
        match robot {
            RobotGravity::Arm => self.tau - self.arm_gravity,
            RobotGravity::ArmAndPayload => self.tau - self.gravity,
            RobotGravity::None => self.tau,
        }
    }

    /// Whether no limit, blend, guard, barrier or damping adjustment acted:
    /// then `tau` is bit for bit [`Controller::torque`] (for `N = 6`).
    pub fn is_nominal(&self) -> bool {
        self.feedforward_weight == 1.0
            && self.damping_scale == 1.0
            && !self.saturated
            && self.tank_weight == 1.0
            && self.guard_torque == SVector::<f64, N>::zeros()
            && self.barrier_torque == SVector::<f64, N>::zeros()
            && self.brake_torque == SVector::<f64, N>::zeros()
    }
}

/// The angle `θ ∈ [0, π]` (rad) of `R_de = I + W`: `atan2(sin θ, cos θ)`
/// with `sin θ = ½‖(W − Wᵀ)^∨‖`, `cos θ = (tr W + 2)/2`, accurate near 0
/// and near π alike.
fn rotation_angle(w: &nalgebra::Matrix3<f64>) -> f64 {
    let axial = nalgebra::Vector3::new(
        w[(2, 1)] - w[(1, 2)],
        w[(0, 2)] - w[(2, 0)],
        w[(1, 0)] - w[(0, 1)],
    );
    let sin = 0.5 * axial.norm();
    let cos = 0.5 * (w.trace() + 2.0);
    libm::atan2(sin, cos)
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

/// The 3125-point grid of [`SafeController::new`]: `q₂ … q₆` each in
/// `{−π, −π/2, 0, π/2, 3π/4}`, further joints `k` at the grid value
/// `(i + k) mod 5`.
fn grid_configuration<const N: usize>(i: usize) -> SVector<f64, N> {
    let values = [
        -core::f64::consts::PI,
        -core::f64::consts::FRAC_PI_2,
        0.0,
        core::f64::consts::FRAC_PI_2,
        0.75 * core::f64::consts::PI,
    ];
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
    q
}

impl<const N: usize> SafeController<N> {
    /// # Construction
    ///
    /// The safety layer around `controller` for `arm` (the controller's
    /// model of the robot) in a loop of period `period_s` (s; 0.002 for UR's
    /// 500 Hz, 0.001 for 1 kHz), with `limits` and the defaults: passive
    /// fallback's elastic bound [`DEFAULT_ELASTIC_SHARE`] of the smallest
    /// torque limit, margin [`DEFAULT_SAMPLING_MARGIN`], blend
    /// [`DEFAULT_BLEND_OFF`]–[`DEFAULT_BLEND_ON`], tank reserve
    /// [`DEFAULT_TANK_RESERVE`], initial torque [`InitialTorque::Gravity`].
    ///
    /// It checks the arm against the period over a grid of 5⁵
    /// configurations (`q₂ … q₆` each in `{−π, −π/2, 0, π/2, 3π/4}`; for
    /// `N > 6` each further joint `k` takes the grid value `(i + k) mod 5`):
    /// the smallest damping scale `s_min` the sampled-loop bound chooses must
    /// be at least [`MIN_DAMPING_SCALE`], and the stiffness scale is fixed
    /// at `c = min(1, s_min·λ_min(K_d)/(κ·period))` so that the sampled
    /// loop's stiffness check keeps a factor 2
    /// ([`SafeStep::stiffness_margin`]). With the paper's gains, `c = 1`
    /// on the UR5e with 0.1 kg·m² armature at 1 and 2 ms and on the Panda
    /// with it at 1 ms. Costs about 2 ms, once.
    ///
    /// ```
    /// use gic::control::{ControlError, Limits, SafeController};
    /// use gic::robot::SerialArm;
    /// use gic::nalgebra::Vector6;
    ///
    /// let [(_, gic1), _, _] = gic::sim::paper::controllers()?;
    /// // The official link table leaves out the motors' rotor inertia: wrist 3
    /// // alone is 2.6e−4 kg·m², too light for a 1 kHz loop.
    /// let bare = SerialArm::ur5e();
    /// let Err(ControlError::ArmTooLight { armature, period, .. }) =
    ///     SafeController::new(gic1, Limits::ur5e(), 0.001, &bare)
    /// else { panic!() };
    /// // The error says what would do: this armature on every joint, or this period.
    /// let fixed = bare.with_armature(&Vector6::repeat(armature));
    /// assert!(SafeController::new(gic1, Limits::ur5e(), 0.001, &fixed).is_ok());
    /// assert!(SafeController::new(gic1, Limits::ur5e(), period, &SerialArm::ur5e()).is_ok());
    /// # Ok::<(), ControlError>(())
    /// ```
    ///
    /// # Errors
    /// - [`ControlError::BadLimit`] (`Period`) unless `period_s` is finite
    ///   and > 0;
    /// - [`ControlError::BadLimit`] (`Armature`) for a negative or
    ///   non-finite armature;
    /// - [`ControlError::ArmTooLight`] for an arm too light for the period,
    ///   with the armature per joint or the period that would do.
    pub fn new(
        controller: Controller,
        limits: Limits<N>,
        period_s: f64,
        arm: &SerialArm<N>,
    ) -> Result<Self, ControlError> {
        let mut safe = Self::new_unchecked(controller, limits, period_s)?;
        if let Some(j) = arm
            .armature()
            .iter()
            .position(|a| !a.is_finite() || *a < 0.0)
        {
            return Err(ControlError::BadLimit {
                what: LimitField::Armature,
                joint: Some(j),
                value: arm.armature()[j],
            });
        }
        let s_min = safe.smallest_damping_scale(arm, period_s);
        // NaN (no usable M somewhere) refuses too.
        if s_min.partial_cmp(&MIN_DAMPING_SCALE) == Some(core::cmp::Ordering::Less)
            || s_min.is_nan()
        {
            return Err(safe.too_light(arm, period_s, s_min));
        }
        let c = s_min * safe.kd_min / (safe.stiffness * period_s);
        if c < 1.0 {
            safe.stiffness_scale = c;
        }
        Ok(safe)
    }

    /// The layer without the arm check of [`SafeController::new`]: stiffness
    /// scale 1 whatever the arm. On an arm too light for the period (the
    /// bare UR5e table at 1 ms), the sampled loop may swing or chatter; use
    /// it only for a model already checked, or for tests.
    ///
    /// # Errors
    /// [`ControlError::BadLimit`] (`Period`) unless `period_s` is finite,
    /// positive and at most [`MAX_CONTROL_PERIOD`](super::MAX_CONTROL_PERIOD)
    /// (0.1 s: a period of 1000 is milliseconds typed as seconds).
    pub fn new_unchecked(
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
            reserve: DEFAULT_TANK_RESERVE,
            initial: InitialTorque::Gravity,
            robot_gravity: RobotGravity::ArmAndPayload,
            posture: None,
            posture_damping: 0.0,
            previous: None,
            tank: None,
            cap: None,
            modal: false,
            impact_energy: None,
            elastic_bound: bound,
            gains: None,
            applied: None,
        })
    }

    /// `s_min` over the grid at period `h`, with the guard's and the barrier
    /// damping's shares taken.
    fn smallest_damping_scale(&self, arm: &SerialArm<N>, h: f64) -> f64 {
        let room = self.margin * (1.0 - SPEED_GUARD_SHARE - RANGE_DAMPING_SHARE);
        let mut s_min: f64 = 1.0;
        for i in 0..3125 {
            let q = grid_configuration::<N>(i);
            let trig = crate::robot::JointTrig::new(&q);
            let (_, jb) = arm.kinematics_at(&trig);
            match sampled::JointCholesky::new(&arm.mass_matrix_at(&trig)) {
                Some(chol) => {
                    let u = h * sampled::damping_rate_bound(&chol, &jb, &self.kd_factor);
                    if u > room {
                        s_min = s_min.min(room / u);
                    }
                }
                None => return 0.0,
            }
        }
        s_min
    }

    /// The [`ControlError::ArmTooLight`] for `arm` at `h`: the period that
    /// would do (`s` scales as `1/h`), and the armature on every joint that
    /// would (bisection), and the joint with the largest `h·τ_limit·(M⁻¹)ᵢᵢ`.
    fn too_light(&self, arm: &SerialArm<N>, h: f64, s_min: f64) -> ControlError {
        let period = if s_min > 0.0 {
            h * s_min / MIN_DAMPING_SCALE
        } else {
            0.0
        };
        let base = *arm.armature();
        let ok = |a: f64| {
            let heavier = arm.clone().with_armature(&base.add_scalar(a));
            self.smallest_damping_scale(&heavier, h) >= MIN_DAMPING_SCALE
        };
        // A decade that brackets it (up to 1e3 kg·m²), then bisection.
        let (mut lo, mut hi) = (0.0f64, 1e-3f64);
        for _ in 0..6 {
            if ok(hi) {
                break;
            }
            (lo, hi) = (hi, hi * 10.0);
        }
        for _ in 0..30 {
            let mid = 0.5 * (lo + hi);
            if ok(mid) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let mut joint = 0;
        let mut worst = 0.0f64;
        for i in 0..3125 {
            let trig = crate::robot::JointTrig::new(&grid_configuration::<N>(i));
            if let Some(chol) = sampled::JointCholesky::new(&arm.mass_matrix_at(&trig)) {
                for j in 0..N {
                    let step = h * self.limits.torque()[j] * chol.inverse_diagonal(j);
                    let share = step / self.limits.joint_speed()[j];
                    if share > worst {
                        worst = share;
                        joint = j;
                    }
                }
            }
        }
        ControlError::ArmTooLight {
            joint,
            damping_scale: s_min,
            armature: hi,
            period,
        }
    }

    /// Bound the passive fallback's elastic wrench: its force part within
    /// `bound` (N) and its moment part within `bound` (N·m), each from its
    /// own part of the potential, saturated at `P₀ = bound²/(2κ_part)`; a
    /// coupled `K_ξ` is saturated as a whole. `f64::INFINITY` turns the
    /// saturation off.
    ///
    /// # Errors
    /// [`ControlError::BadLimit`] (`Saturation`) unless `bound > 0` (NaN rejected).
    pub fn with_elastic_bound(mut self, bound: f64) -> Result<Self, ControlError> {
        if bound.is_nan() || bound <= 0.0 {
            return Err(bad(LimitField::Saturation, bound));
        }
        self.saturation = elastic::Saturation::for_bound(self.controller.potential(), bound);
        self.elastic_bound = bound;
        if let Some(cap) = &self.cap {
            self.saturation = self.saturation.tighter(&cap.saturation);
        }
        Ok(self)
    }

    /// Cap the law's elastic wrench: its force within `force` (N) and its
    /// moment within `moment` (N·m), by saturating the law's potential part
    /// by part ([`force_cap`](self) docs: exact for GIC-1 and GIC-2, for
    /// GIC-2* at the goal's orientation and within `(θ/2)/sin(θ/2)`
    /// elsewhere). The wrench stays the gradient of one fixed potential, so
    /// every energy argument holds; near the goal nothing changes. A target
    /// behind an obstacle then presses with at most `force`. The passive
    /// fallback's elastic bound is lowered to the cap where the cap is
    /// tighter. `f64::INFINITY` leaves a part uncapped.
    ///
    /// Choosing it: below the quasi-static contact force limit of ISO/TS
    /// 15066 (Annex A) for the body regions the task may clamp (e.g. 140 N
    /// hands and chest, 110 N abdomen, 65 N face), less any feed-forward
    /// wrench; SERL's and CRISP's pose-error clips amount to 20 N and 90 N
    /// per axis at their gains (REFERENCE §10).
    ///
    /// ```
    /// use gic::control::{Limits, SafeController};
    /// use gic::robot::SerialArm;
    /// use gic::nalgebra::Vector6;
    ///
    /// let arm = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
    /// let [(_, gic1), _, _] = gic::sim::paper::controllers()?;
    /// let safe = SafeController::new(gic1, Limits::ur5e(), 0.002, &arm)?.with_max_wrench(30.0, 5.0)?;
    /// // 1 m from the goal at 100 N/m: the cap's 30 N instead of 100 N.
    /// let q = Vector6::new(0.2, -0.5, 0.4, 0.6, -0.5, 0.2);
    /// let g = arm.forward_kinematics(&q);
    /// let goal = gic::se3::Pose::new(*g.rotation(), g.translation() + gic::nalgebra::Vector3::new(1.0, 0.0, 0.0));
    /// let target = gic::control::Desired::at_rest(goal);
    /// let step = safe.evaluate(&arm, &q, &Vector6::zeros(), &target, None, None)?;
    /// assert!((step.f_g.fixed_rows::<3>(0).norm() - 30.0).abs() < 1e-9);
    /// # Ok::<(), gic::control::ControlError>(())
    /// ```
    ///
    /// # Errors
    /// [`ControlError::BadLimit`] (`MaxWrench`) unless both are > 0 (NaN
    /// rejected).
    pub fn with_max_wrench(mut self, force: f64, moment: f64) -> Result<Self, ControlError> {
        // NaN is refused by name.
        if force.is_nan() || force <= 0.0 {
            return Err(bad(LimitField::MaxWrench, force));
        }
        if moment.is_nan() || moment <= 0.0 {
            return Err(bad(LimitField::MaxWrench, moment));
        }
        let cap = force_cap::ForceCap::new(self.controller.potential(), force, moment);
        self.saturation = self.saturation.tighter(&cap.saturation);
        self.cap = Some(cap);
        Ok(self)
    }

    /// The force cap `(force, moment)` (N, N·m) of
    /// [`SafeController::with_max_wrench`], if any.
    pub fn max_wrench(&self) -> Option<(f64, f64)> {
        self.cap.map(|c| (c.force, c.moment))
    }

    /// Take the sampled-loop damping bound mode by mode (default off): where
    /// `K_d`'s fastest modes are too fast for the period, only those are
    /// cut, to the largest rate the margin allows, instead of scaling all of
    /// `K_d` by one `s` (module `modal`; `proofs-notes/safety.md` §14). The
    /// tool's translation (a heavy mode) then keeps the plain law's damping,
    /// and the layer approaches an obstacle no faster than the plain law
    /// (`tests/sim_contact.rs`). [`SafeStep::damping_scale`] reports the
    /// smallest factor of a mode. Costs one 6 × 6 symmetric eigen
    /// decomposition on the steps where the scalar bound would cut.
    ///
    /// **Why it is off by default.** It changes the command on every step
    /// where the scalar bound cuts, so the layer's published figures (the
    /// bit hash of `tests/control_bits.rs`, the Python and C fixtures, the
    /// `gic safety` tables) are those of the scalar bound, which
    /// [`SafeController::new`]'s arm check certifies; and where the scalar
    /// factor was near 1 it leaves the wrists less damping than the scalar
    /// bound. Turn it on for contact: with it and
    /// [`SafeController::with_impact_energy`] the layer hits an obstacle no
    /// harder than the plain law (`gic contact --case obstacle`; README,
    /// Contact).
    pub fn with_modal_damping(mut self, on: bool) -> Self {
        self.modal = on;
        self
    }

    /// Brake the tool's translational kinetic energy `½v_tᵀΛ_tv_t` toward
    /// `e_max` (J) with a passive damper of the tool's own inertia (module
    /// `impact`, `proofs-notes/safety.md` §14): the layer then carries the
    /// tool into an obstacle with about `e_max` at most, whatever the
    /// sampled-loop bound did to `K_d`. A guide from ISO/TS 15066's transfer
    /// energies: [`ISO_TS_15066_HAND_ENERGY`] (0.52 J) where hands may be
    /// hit, 1.3–1.6 J for the arms and the chest. The brake is a damper: it
    /// only takes energy out, and uses at most [`IMPACT_BRAKE_SHARE`] of
    /// the sampled-loop margin (`K_d` gets the rest).
    ///
    /// **Why it is opt-in.** `E_max` is the task's choice (which body region
    /// the tool may meet), not the layer's: no one value fits every task.
    /// And the brake acts whenever the tool moves (`β ∝ E`), in free motion
    /// too: at 0.52 J it holds the paper's 65 N pull to about 0.16 m/s, so
    /// regulation and tracking are slower than the plain law's (on `gic
    /// contact`'s obstacle the safe runs reach the wall at 0.11–0.18 m/s
    /// against the plain law's 0.47–0.83 m/s). A default on would also move
    /// the layer's bit hash and fixtures. Turn it on, with
    /// [`SafeController::with_modal_damping`] and
    /// [`SafeController::with_max_wrench`], wherever the arm may touch a
    /// person or an obstacle it does not know.
    ///
    /// # Errors
    /// [`ControlError::BadLimit`] (`ImpactEnergy`) unless finite and > 0.
    pub fn with_impact_energy(mut self, e_max: f64) -> Result<Self, ControlError> {
        if !(e_max.is_finite() && e_max > 0.0) {
            return Err(bad(LimitField::ImpactEnergy, e_max));
        }
        self.impact_energy = Some(e_max);
        Ok(self)
    }

    /// Scale the potential's stiffness by the constant `c ∈ (0, 1]` (after
    /// [`SafeController::new`] chose its own): for a loop whose period is
    /// too long for the stiffness itself. Still one fixed potential.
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

    /// Replace [`DEFAULT_SAMPLING_MARGIN`]. The arm check of
    /// [`SafeController::new`] ran at the default; a smaller margin lowers
    /// the damping scale further than it checked.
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

    /// Replace [`DEFAULT_TANK_RESERVE`] (J): the tank's starting content and
    /// the most it holds beyond the gap `c(P − Φ)`.
    ///
    /// # Errors
    /// [`ControlError::BadLimit`] (`TankReserve`) unless finite and > 0.
    pub fn with_tank_reserve(mut self, reserve: f64) -> Result<Self, ControlError> {
        if !(reserve.is_finite() && reserve > 0.0) {
            return Err(bad(LimitField::TankReserve, reserve));
        }
        self.reserve = reserve;
        Ok(self)
    }

    /// The torque the robot holds before the first step (default
    /// [`InitialTorque::Gravity`]), the start of the torque-rate limit.
    pub fn with_initial_torque(mut self, initial: InitialTorque<N>) -> Self {
        self.initial = initial;
        self
    }

    /// Which gravity the robot adds to the command (default
    /// [`RobotGravity::ArmAndPayload`]): the torque-rate limit bounds the
    /// change of [`SafeStep::command`] of it between two
    /// [`SafeController::step`]s, as the robot sees it.
    pub fn with_robot_gravity(mut self, robot: RobotGravity) -> Self {
        self.robot_gravity = robot;
        self
    }

    /// A null-space posture task for `N > 6` (ignored for `N = 6`): `τ₀ =
    /// −K_n(q − q_n) − D_n q̇` projected by `I − J_bᵀJ̄ᵀ`, whose `D_n`
    /// replaces the controller's null-space damping; its energy
    /// `½(q − q_n)ᵀK_n(q − q_n)` joins the storage.
    pub fn with_posture(mut self, posture: Posture<N>) -> Self {
        // Gershgorin: λ_max(D_n) ≤ maxᵢ Σⱼ |D_n,ij| (exact for a diagonal D_n).
        let d = posture.d_n();
        self.posture_damping = (0..N)
            .map(|i| (0..N).map(|j| d[(i, j)].abs()).sum::<f64>())
            .fold(0.0, f64::max);
        self.posture = Some(posture);
        self
    }

    /// # Accessors
    ///
    /// The wrapped controller.
    pub fn controller(&self) -> &Controller {
        &self.controller
    }

    /// Which gravity the robot adds ([`SafeController::with_robot_gravity`]).
    pub fn robot_gravity(&self) -> RobotGravity {
        self.robot_gravity
    }

    /// The limits.
    pub fn limits(&self) -> &Limits<N> {
        &self.limits
    }

    /// The control period (s).
    pub fn period(&self) -> f64 {
        self.period
    }

    /// The saturation energy (J) of the passive fallback's potential: below
    /// it `Φ = P`.
    pub fn saturation_energy(&self) -> f64 {
        self.saturation.energy()
    }

    /// The constant stiffness scale `c`.
    pub fn stiffness_scale(&self) -> f64 {
        self.stiffness_scale
    }

    /// The tank reserve (J).
    pub fn tank_reserve(&self) -> f64 {
        self.reserve
    }

    /// The tank's content `F` (J) carried to the next step; `None` before
    /// the first (a full tank).
    pub fn tank_content(&self) -> Option<f64> {
        self.tank
    }

    /// Forget the previous torque and the tank: the next step starts afresh
    /// (rate limit from the [`InitialTorque`], a full tank).
    pub fn reset(&mut self) {
        self.previous = None;
        self.tank = None;
        self.applied = None;
        // A full tank again: pending gains are taken whole.
        if let Some(gc) = self.gains.take() {
            if let Some(s) = self.with_law(gc.to) {
                *self = s;
            }
        }
    }

    /// Change the gains at run time (issue 23.2): from the next
    /// [`SafeController::step`], the applied stiffness and damping move
    /// from the present ones toward `controller`'s, keeping the tank and the
    /// previous torque (no restart, no bump). The energy the change injects
    /// at the current state, `c·(P_new − P_old)`, is paid from the tank; what
    /// the tank cannot pay yet is applied at the following steps as the
    /// damping refills it (module `change`, `proofs-notes/safety.md` §16):
    /// [`SafeStep::stiffness`] and [`SafeStep::requested_stiffness`] show
    /// the progress, [`SafeStep::change_pending`] that it is not done.
    /// Softer gains are applied at once (they release energy). The gains
    /// move on the segment `(1 − t)K_old + tK_new` (`K_d` too; both ends
    /// positive definite, so every point is); a potential of another kind
    /// is switched whole when the tank can pay it. The other settings of
    /// `controller` (singularity fallback, conditioning threshold,
    /// null-space damping) apply at once. [`SafeController::new`]'s
    /// stiffness scale `c` is kept: check a much stiffer law with `new` on
    /// the arm first. Before the first step, or after
    /// [`SafeController::reset`], the gains are taken whole. Allocates
    /// nothing.
    ///
    /// ```
    /// use gic::control::{Controller, Desired, Limits, Potential, SafeController};
    /// use gic::robot::SerialArm;
    /// use gic::nalgebra::{Matrix3, Matrix6, Vector6};
    ///
    /// let arm = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
    /// let law = |k: f64| Controller::new(
    ///     Potential::lie_group(Matrix3::identity() * k, Matrix3::identity() * 10.0),
    ///     Matrix6::identity() * 40.0,
    /// );
    /// let mut safe = SafeController::new(law(100.0)?, Limits::ur5e(), 0.002, &arm)?;
    /// let q = Vector6::new(0.2, -0.5, 0.4, 0.6, -0.5, 0.2);
    /// let g = arm.forward_kinematics(&q);
    /// let target = Desired::at_rest(gic::se3::Pose::new(*g.rotation(), g.translation() + gic::nalgebra::Vector3::new(0.0, 0.0, 0.01)));
    /// safe.step(&arm, &q, &Vector6::zeros(), &target)?;
    /// safe.set_controller(law(1000.0)?)?;
    /// let step = safe.step(&arm, &q, &Vector6::zeros(), &target)?;
    /// // 1 cm from the target: ½·900·0.01² = 0.045 J, paid at once.
    /// assert!((step.change_energy - 0.045).abs() < 1e-3);
    /// assert_eq!(step.stiffness, step.requested_stiffness);
    /// assert!(!step.change_pending);
    /// # Ok::<(), gic::control::ControlError>(())
    /// ```
    ///
    /// # Errors
    /// [`ControlError::BadGain`] ([`Gain::Kd`](super::Gain::Kd)) if `K_d`
    /// does not factor (never for a [`Controller::new`] one); the layer is
    /// then unchanged.
    pub fn set_controller(&mut self, controller: Controller) -> Result<(), ControlError> {
        let Some(whole) = self.with_law(controller) else {
            return Err(ControlError::BadGain {
                gain: super::Gain::Kd,
                defect: super::GainDefect::NotPositive {
                    lambda_min: super::error::lambda_min(controller.kd()),
                    semidefinite: false,
                },
            });
        };
        if self.tank.is_none() {
            *self = whole;
            self.gains = None;
        } else {
            self.gains = Some(layer::GainChange {
                from: self.controller,
                to: controller,
                t: 0.0,
            });
        }
        Ok(())
    }

    /// The gains requested by the last [`SafeController::set_controller`]
    /// (the applied ones, [`SafeController::controller`], once reached).
    pub fn requested_controller(&self) -> &Controller {
        match &self.gains {
            Some(gc) => &gc.to,
            None => &self.controller,
        }
    }

    /// # Evaluation
    ///
    /// One step of the layer at `(q, q̇)` (rad, rad/s) for `desired`: the
    /// torque, and the tank and the previous torque carried to the next step.
    /// See [`Self::evaluate`].
    ///
    /// # Errors
    /// As [`Self::evaluate`]; on an error nothing is carried.
    pub fn step(
        &mut self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
    ) -> Result<SafeStep<N>, ControlError> {
        let start = match &self.previous {
            Some((p, g)) => rate::Start::Sent(p, g),
            None => rate::Start::Initial(self.initial),
        };
        // Stage 0: the changes of target and gains the tank pays for.
        Controller::check_inputs(q, qd, desired)?;
        let plan = self.plan_change(arm, q, desired);
        let applied = Desired {
            pose: plan.target,
            ..*desired
        };
        let layer = plan.layer.as_ref().unwrap_or(self);
        let tank = plan.tank.or(self.tank);
        let mut out = layer.evaluate_with(arm, q, qd, &applied, start, tank)?;
        out.requested_target = desired.pose;
        out.requested_stiffness = elastic::stiffness_bound(self.requested_controller().potential());
        out.change_energy = plan.energy;
        out.change_spill = plan.spill;
        out.change_pending = plan.pending;
        if let Some(l) = plan.layer {
            let (previous, tank) = (self.previous, self.tank);
            *self = l;
            self.previous = previous;
            self.tank = tank;
        }
        self.applied = Some((plan.target, desired.velocity));
        // The torque and the gravity the robot added to it, for the next
        // step's rate limit on the command sent.
        let added = match self.robot_gravity {
            RobotGravity::ArmAndPayload => out.gravity,
            RobotGravity::Arm => out.arm_gravity,
            RobotGravity::None => SVector::zeros(),
        };
        self.previous = Some((out.tau, added));
        self.tank = Some(self.next_tank(&out));
        Ok(out)
    }

    /// The tank's content one period after the step `out`: `F + h·Ḟ`, kept
    /// within `[−gap, reserve]` (the level `T = F + gap` never below 0).
    pub(crate) fn next_tank(&self, out: &SafeStep<N>) -> f64 {
        let gap = out.tank - out.tank_content;
        let next = out.tank_content + self.period * out.tank_rate;
        // ±∞ (an absurd state) ends at a bound; NaN keeps the content.
        if next.is_nan() {
            out.tank_content
        } else {
            next.min(self.reserve).max(-gap)
        }
    }

    /// The step without state: `previous` is the full torque commanded one
    /// period earlier (for the torque-rate limit, which then bounds the
    /// change of `τ`: without the previous `q` the change of `τ − G` is not
    /// known; [`Self::step`] carries the command sent and bounds its change;
    /// `None`: no rate limit), `tank` the
    /// tank's content `F` (J) carried from the previous step (`None`: a full
    /// tank, the reserve). Allocates nothing.
    ///
    /// Total on finite input: for every finite `q`, `q̇` and desired state
    /// (singular configurations, speeds past the limits, far targets, joints
    /// past their ranges) the result is `Ok` with a finite `tau` within the
    /// limits.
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
        tank: Option<f64>,
    ) -> Result<SafeStep<N>, ControlError> {
        let start = match previous {
            Some(p) => rate::Start::Torque(p),
            None => rate::Start::Free,
        };
        self.evaluate_with(arm, q, qd, desired, start, tank)
    }

    /// [`Self::evaluate`]; `start` is where the rate limit starts from
    /// (the previous full torque for `evaluate`, the previous command sent
    /// or the initial torque for [`Self::step`]).
    // Inlined into `step` and `evaluate`: returning the 0.5 kB `SafeStep`
    // through another frame costs copies.
    #[inline(always)]
    fn evaluate_with(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        start: rate::Start<'_, N>,
        tank: Option<f64>,
    ) -> Result<SafeStep<N>, ControlError> {
        Controller::check_inputs(q, qd, desired)?;
        // The model at q (kinematics, M, its Cholesky, N > 6: J̄) and the errors.
        let trig = crate::robot::JointTrig::new(q);
        let (g, jb, jdot) = arm.kinematics_and_derivative_at(&trig, qd);
        let k = Controller::errors(&g, &jb, qd, desired);
        let m = arm.mass_matrix_at(&trig);
        let chol = sampled::JointCholesky::new(&m);
        let consistent = if N > 6 {
            Consistent::new(&m, &jb)
        } else {
            None
        };
        let model = law_terms::Model {
            trig: &trig,
            k: &k,
            jb: &jb,
            jdot: &jdot,
            m: &m,
            chol: chol.as_ref(),
            consistent: consistent.as_ref(),
        };
        // The five stages.
        let law = self.law_terms(arm, &model, qd, desired);
        let passive = self.passive_terms(q, qd, &model, &law);
        let main = self.main_torque(q, qd, &model, &law, &passive);
        let tanked = self.tank_stage(q, qd, tank, &model, &law, &passive, &main);
        let (tau, rate_limited) = self.rate_stage(&tanked.tau, start, &law);
        let booked = tanked.book(&tau, self.reserve);
        let clamped = tanked.clamped || booked.overdrawn;
        Ok(SafeStep {
            tau,
            gravity: law.gravity,
            arm_gravity: law.arm_gravity,
            feedforward_weight: law.w,
            damping_scale: passive.damping.s,
            saturated: main.governed.acted || tanked.alpha < 1.0 || rate_limited || clamped,
            governed: main.governed.acted,
            clamped,
            rate_limited,
            tank_weight: tanked.alpha,
            tank: tanked.level,
            tank_content: tanked.content,
            tank_rate: booked.tank_rate,
            storage: tanked.storage,
            storage_rate: booked.v_dot,
            elastic_scale: law.el.scale,
            conditioning: law.cond,
            singularity_weight: law.sing_w,
            guard_torque: -passive.damping.guard,
            barrier_torque: passive.barrier_torque,
            brake_torque: passive.damping.brake,
            sampled_rate: passive.damping.rate,
            e_v: k.e_v,
            f_g: tanked.f_applied,
            potential: law.p_law,
            dissipation: booked.spill,
            stiffness_margin: passive.damping.s * self.kd_min
                / (self.stiffness_scale * self.stiffness * 0.5 * self.period),
            barrier_acted: passive.barrier_torque != SVector::<f64, N>::zeros(),
            guard_acted: passive.damping.guard != SVector::<f64, N>::zeros(),
            singularity_blended: law.sing_w < 1.0,
            tank_blended: tanked.alpha < 1.0,
            position_error: k.err.p_de.norm(),
            rotation_error: rotation_angle(&k.err.w),
            target: desired.pose,
            requested_target: desired.pose,
            stiffness: self.stiffness,
            requested_stiffness: self.stiffness,
            change_energy: 0.0,
            change_spill: 0.0,
            change_pending: false,
        })
    }

    /// The passive fallback's saturated potential `cΦ` at `(g, g_d)` (J).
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

    /// The passive fallback's elastic wrench at `(g, g_d)` (body frame; N,
    /// N·m): the exact gradient of `cΦ` (for GIC-2 too, whose published
    /// wrench is not a gradient), bounded for GIC-1 by the elastic bound
    /// in force and in moment.
    pub fn passive_force(&self, g: &Pose, g_d: &Pose) -> Vector6<f64> {
        let c = super::potential::ConfigError::new(g, g_d);
        let potential = self.controller.potential();
        let (p, f, xi) = potential.energy_and_force_de(&c);
        let el = self
            .saturation
            .apply(potential, &c, &xi, p, &f, self.stiffness_scale);
        match potential {
            Potential::LieAlgebra { .. } => se3::bernoulli(&xi).tr_mul(&el.force),
            _ => el.force,
        }
    }

    /// The joint-range barrier `B(q)` (J); 0 without ranges.
    pub fn barrier_energy(&self, q: &SVector<f64, N>) -> f64 {
        match self.limits.joint_ranges() {
            Some((lo, hi)) => barrier::Barrier::energy_at(q, lo, hi, self.limits.torque()),
            None => 0.0,
        }
    }

    /// `V_sat = ½ q̇_eᵀ M q̇_e + cΦ + B` (J), the passive law's storage
    /// (`q̇_e = q̇ − q̇_r`, `q̇_e = q̇` in regulation, where no solve is
    /// needed and nothing is refused; `B` the range barrier). With the tank,
    /// `V_sat + T = V + F` ([`SafeStep::storage`]).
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
        let v = kinetic
            + self.potential_energy(&arm.forward_kinematics(q), &desired.pose)
            + self.barrier_energy(q);
        if v.is_finite() {
            Ok(v)
        } else {
            Err(ControlError::NonFiniteTorque)
        }
    }
}
