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
//! The type itself: [`SafeController`] (`layer`), built and configured in
//! `construction` (`new`, its check of the arm, the `with_*` options), read
//! and changed at run time in `accessors`; the step here; what a step
//! reports, [`SafeStep`], in `step`.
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

mod accessors;
mod barrier;
mod brake;
mod change;
mod construction;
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
mod step;
mod tank;

use nalgebra::{SVector, Vector6};

use super::error::ControlError;
use super::law::{Controller, Desired};
use super::redundant::Consistent;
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
pub use step::SafeStep;
pub use tank::{DEFAULT_TANK_RESERVE, TANK_LOW_SHARE, TANK_TOP_SHARE};

pub use layer::{
    InitialTorque, SafeController, DEFAULT_ELASTIC_SHARE, DEFAULT_SAMPLING_MARGIN,
    MIN_DAMPING_SCALE, NULL_SPACE_SHARE, RANGE_DAMPING_SHARE, SPEED_GUARD_SHARE,
};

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

impl<const N: usize> SafeController<N> {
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
