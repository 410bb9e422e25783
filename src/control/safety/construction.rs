//! Building a [`SafeController`]: [`SafeController::new`] and its check of
//! the arm against the period, and the options (`with_*`).

use nalgebra::SVector;

use super::{
    elastic, force_cap, sampled, InitialTorque, Limits, RobotGravity, SafeController,
    DEFAULT_BLEND_OFF, DEFAULT_BLEND_ON, DEFAULT_ELASTIC_SHARE, DEFAULT_SAMPLING_MARGIN,
    DEFAULT_TANK_RESERVE, MIN_DAMPING_SCALE, RANGE_DAMPING_SHARE, SPEED_GUARD_SHARE,
};
use crate::control::error::{ControlError, LimitField};
use crate::control::law::Controller;
use crate::control::redundant::Posture;
use crate::robot::SerialArm;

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
    /// ([`SafeStep::stiffness_margin`](super::SafeStep::stiffness_margin)). With the paper's gains, `c = 1`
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
    /// positive and at most [`MAX_CONTROL_PERIOD`](crate::control::MAX_CONTROL_PERIOD)
    /// (0.1 s: a period of 1000 is milliseconds typed as seconds).
    pub fn new_unchecked(
        controller: Controller,
        limits: Limits<N>,
        period_s: f64,
    ) -> Result<Self, ControlError> {
        let () = AtLeastSix::<N>::OK;
        if !(period_s.is_finite()
            && period_s > 0.0
            && period_s <= crate::control::MAX_CONTROL_PERIOD)
        {
            return Err(bad(LimitField::Period, period_s));
        }
        // K_d was checked positive definite by Controller::new.
        let kd_factor = sampled::KdFactor::new(controller.kd()).ok_or(ControlError::BadGain {
            gain: crate::control::Gain::Kd,
            defect: crate::control::GainDefect::NotPositive {
                lambda_min: crate::control::error::lambda_min(controller.kd()),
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
    /// by part ([`force_cap`](super) docs: exact for GIC-1 and GIC-2, for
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
    /// (`tests/sim_contact.rs`). [`SafeStep::damping_scale`](super::SafeStep::damping_scale) reports the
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
    /// energies: [`ISO_TS_15066_HAND_ENERGY`](super::ISO_TS_15066_HAND_ENERGY) (0.52 J) where hands may be
    /// hit, 1.3–1.6 J for the arms and the chest. The brake is a damper: it
    /// only takes energy out, and uses at most [`IMPACT_BRAKE_SHARE`](super::IMPACT_BRAKE_SHARE) of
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

    /// Replace the feed-forward blend thresholds of [`conditioning`](super::conditioning): weight 0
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
    /// change of [`SafeStep::command`](super::SafeStep::command) of it between two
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
}
