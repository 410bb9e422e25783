//! The interface between a control law and the arm simulator.

use nalgebra::SVector;

use crate::control::{ControlError, Controller, Desired, Limits, Posture, SafeController};
use crate::robot::SerialArm;

/// A joint-torque control law the arm simulator can run
/// ([`simulate_arm`](super::simulate_arm), [`simulate_arm_on`](super::simulate_arm_on)).
///
/// `arm` is always the controller's *model* of the robot, which need not be
/// the plant the simulator integrates (see [`Plant`](super::Plant)).
///
/// Generic over the number of joints `N` (default 6, so `dyn ArmController`
/// is the six-joint interface): the simulator runs any `SerialArm<N>` under
/// an `ArmController<N>`.
///
/// Implemented for [`Controller`] (the GIC law, any `N ≥ 6`; for `N > 6`
/// with the default null-space damping), [`ControllerWithPosture<N>`] (the
/// GIC law with a null-space posture task) and [`SafeController<N>`]:
/// `command` is [`Controller::torque`] and ignores `previous`; `lyapunov`
/// and `dissipation_rate` are the methods of the same name.
pub trait ArmController<const N: usize = 6> {
    /// Joint torque τ (N·m) at (q, q̇) for `desired`. `previous` is the torque commanded at the previous control instant (None at the first), for laws with a torque-rate limit.
    fn command(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        previous: Option<&SVector<f64, N>>,
    ) -> Result<SVector<f64, N>, ControlError>;
    /// The law's Lyapunov function V at this state (J).
    fn lyapunov(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
    ) -> Result<f64, ControlError>;
    /// The power the law dissipates at this state (W), e.g. e_VᵀK_d e_V, integrated into `Sample::dissipated`.
    fn dissipation_rate(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
    ) -> Result<f64, ControlError>;

    /// The share `w ∈ [0, 1]` of the desired twist in the reference the
    /// law's storage measures the interaction port against: its storage
    /// changes by the environment's work `∫(V − wV*_d)ᵀF_ext`, which the
    /// simulator integrates into
    /// [`Sample::port_work_error`](super::Sample::port_work_error). 1 (the
    /// default) for the plain law, whose port is `(e_V, F_ext)`; the safety
    /// layer's feed-forward weight for [`SafeController`], whose storage
    /// `½ėᵀMė`, `ė = q̇ − wq̇_r`, sees `J_bė = V − wV*_d`.
    fn port_weight(
        &self,
        _arm: &SerialArm<N>,
        _q: &SVector<f64, N>,
        _qd: &SVector<f64, N>,
        _desired: &Desired,
    ) -> Result<f64, ControlError> {
        Ok(1.0)
    }

    /// [`Self::port_weight`] and the power leaving the storage at one state
    /// (`x`: the internal state, [`Self::dissipation_with_state`]; `None`
    /// for a law without one, [`Self::dissipation_rate`]), which the
    /// simulator needs together at each integrator stage with an
    /// environment. The default calls the two methods; a law that computes
    /// both in one pass overrides it ([`SafeController`]: one
    /// [`SafeController::evaluate`] instead of two, the same numbers).
    ///
    /// # Errors
    /// The first error of the two methods.
    fn port_weight_and_dissipation(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        x: Option<f64>,
    ) -> Result<PortWeightAndDissipation, ControlError> {
        Ok(PortWeightAndDissipation {
            port_weight: self.port_weight(arm, q, qd, desired)?,
            dissipation: match x {
                Some(x) => self.dissipation_with_state(arm, q, qd, desired, x)?,
                None => self.dissipation_rate(arm, q, qd, desired)?,
            },
        })
    }

    /// The law's internal state at the start of a run (one number `x`, such
    /// as an energy tank's content in J), or `None` (the default) for a law
    /// without one. With a state, the simulator carries `x`: integrated
    /// with the ODE under continuous control, set to
    /// [`StatefulCommand::after_hold`] at each period start under a
    /// zero-order hold.
    fn initial_state(&self) -> Option<f64> {
        None
    }

    /// The command at internal state `x`, with `ẋ` and the state one period
    /// later. The default (a law without state) is [`Self::command`] with
    /// `ẋ = 0`.
    fn command_with_state(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        previous: Option<&SVector<f64, N>>,
        x: f64,
    ) -> Result<StatefulCommand<N>, ControlError> {
        Ok(StatefulCommand {
            tau: self.command(arm, q, qd, desired, previous)?,
            rate: 0.0,
            after_hold: x,
        })
    }

    /// The law's storage at internal state `x` (J), recorded as
    /// [`Sample::lyapunov`](super::Sample::lyapunov) for a law with a state.
    /// The default is [`Self::lyapunov`].
    fn lyapunov_with_state(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        _x: f64,
    ) -> Result<f64, ControlError> {
        self.lyapunov(arm, q, qd, desired)
    }

    /// The power leaving the storage at internal state `x` (W), integrated
    /// into [`Sample::dissipated`](super::Sample::dissipated) for a law with
    /// a state. The default is [`Self::dissipation_rate`].
    fn dissipation_with_state(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        _x: f64,
    ) -> Result<f64, ControlError> {
        self.dissipation_rate(arm, q, qd, desired)
    }
}

/// [`ArmController::port_weight_and_dissipation`]: the law's port weight
/// and dissipated power at one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PortWeightAndDissipation {
    /// [`ArmController::port_weight`], in `[0, 1]`.
    pub port_weight: f64,
    /// The power leaving the storage (W).
    pub dissipation: f64,
}

/// A command of a law with an internal state `x`
/// ([`ArmController::command_with_state`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StatefulCommand<const N: usize = 6> {
    /// Joint torque (N·m).
    pub tau: SVector<f64, N>,
    /// `ẋ` at this state, for continuous control.
    pub rate: f64,
    /// `x` one control period later under a zero-order hold, by the law's
    /// own update rule.
    pub after_hold: f64,
}

impl<const N: usize> ArmController<N> for Controller {
    /// [`Controller::torque`]; `previous` is ignored (the law has no rate limit).
    fn command(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        _previous: Option<&SVector<f64, N>>,
    ) -> Result<SVector<f64, N>, ControlError> {
        Controller::torque(self, arm, q, qd, desired)
    }

    /// [`Controller::lyapunov`].
    fn lyapunov(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
    ) -> Result<f64, ControlError> {
        Controller::lyapunov(self, arm, q, qd, desired)
    }

    /// [`Controller::dissipation_rate`].
    fn dissipation_rate(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
    ) -> Result<f64, ControlError> {
        Controller::dissipation_rate(self, arm, q, qd, desired)
    }
}

impl<const N: usize> ArmController<N> for SafeController<N> {
    /// [`SafeController::evaluate`]'s torque with a full tank, with
    /// `previous` for the torque-rate limit (the simulator uses
    /// [`Self::command_with_state`], which carries the tank).
    fn command(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        previous: Option<&SVector<f64, N>>,
    ) -> Result<SVector<f64, N>, ControlError> {
        self.evaluate(arm, q, qd, desired, previous, None)
            .map(|s| s.tau)
    }

    /// [`SafeController::lyapunov`]: the passive law's `V_sat`.
    fn lyapunov(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
    ) -> Result<f64, ControlError> {
        SafeController::lyapunov(self, arm, q, qd, desired)
    }

    /// [`SafeStep::dissipation`](crate::control::SafeStep::dissipation)
    /// with a full tank.
    fn dissipation_rate(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
    ) -> Result<f64, ControlError> {
        self.evaluate(arm, q, qd, desired, None, None)
            .map(|s| s.dissipation)
    }

    /// [`SafeStep::feedforward_weight`](crate::control::SafeStep::feedforward_weight)
    /// `w`: the layer's storage takes the port's work on `V − wV*_d`
    /// (`proofs-notes/safety.md` §9), which is `e_V` in regulation and
    /// wherever the feed-forward is whole.
    fn port_weight(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
    ) -> Result<f64, ControlError> {
        self.evaluate(arm, q, qd, desired, None, None)
            .map(|s| s.feedforward_weight)
    }

    /// One [`SafeController::evaluate`] for both: the feed-forward weight
    /// is set before the tank stage and does not depend on the tank's
    /// content, so it is the weight [`Self::port_weight`] gives (full tank).
    fn port_weight_and_dissipation(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        x: Option<f64>,
    ) -> Result<PortWeightAndDissipation, ControlError> {
        let s = self.evaluate(arm, q, qd, desired, None, x)?;
        Ok(PortWeightAndDissipation {
            port_weight: s.feedforward_weight,
            dissipation: s.dissipation,
        })
    }

    /// The tank's content carried by this controller
    /// ([`SafeController::tank_content`]), or the reserve (a full tank).
    fn initial_state(&self) -> Option<f64> {
        Some(self.tank_content().unwrap_or(self.tank_reserve()))
    }

    /// [`SafeController::evaluate`] with the tank's content `x`: `ẋ` is
    /// [`SafeStep::tank_rate`](crate::control::SafeStep::tank_rate), and
    /// after a hold the content [`SafeController::step`] would carry.
    fn command_with_state(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        previous: Option<&SVector<f64, N>>,
        x: f64,
    ) -> Result<StatefulCommand<N>, ControlError> {
        let s = self.evaluate(arm, q, qd, desired, previous, Some(x))?;
        Ok(StatefulCommand {
            tau: s.tau,
            rate: s.tank_rate,
            after_hold: self.next_tank(&s),
        })
    }

    /// `V + F`: the plain law's storage with the barrier
    /// ([`SafeStep::storage`](crate::control::SafeStep::storage)) and the
    /// tank's content `x`.
    fn lyapunov_with_state(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        x: f64,
    ) -> Result<f64, ControlError> {
        self.evaluate(arm, q, qd, desired, None, Some(x))
            .map(|s| s.storage + s.tank_content)
    }

    /// [`SafeStep::dissipation`](crate::control::SafeStep::dissipation): the
    /// tank's spill, so that the recorder's residual `(V + F)(t) − (V +
    /// F)(0) + ∫spill` checks the power balance the tank books.
    fn dissipation_with_state(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        x: f64,
    ) -> Result<f64, ControlError> {
        self.evaluate(arm, q, qd, desired, None, Some(x))
            .map(|s| s.dissipation)
    }
}

/// The GIC law with a null-space posture task, for the simulator: a
/// [`Controller`] and a [`Posture<N>`] run through
/// [`Controller::torque_with_posture`],
/// [`Controller::lyapunov_with_posture`] and
/// [`Controller::dissipation_rate_with_posture`].
///
/// So for `N > 6` the joint torque carries `(I − J_bᵀJ̄ᵀ)τ₀`,
/// `τ₀ = −K_n(q − q_n) − D_n q̇`, the recorded `V` is the extended
/// `W = ½q̇_eᵀMq̇_e + P + ½(q − q_n)ᵀK_n(q − q_n)`, and the recorder's
/// Lyapunov residual `W(t) − W(0) + ∫dissipation` covers the posture
/// energy. The posture's `D_n` replaces the controller's default
/// null-space damping (it is not added to it). For `N = 6` the posture is
/// ignored and every method gives the bits of the plain [`Controller`].
///
/// ```
/// use gic::control::Posture;
/// use gic::sim::ControllerWithPosture;
/// use gic::nalgebra::{SMatrix, SVector};
///
/// let (_, gic1) = gic::sim::paper::controllers()?[0];
/// let k = SMatrix::<f64, 7, 7>::identity() * 10.0;
/// let d = SMatrix::<f64, 7, 7>::identity() * 2.0;
/// let law = ControllerWithPosture::new(gic1, Posture::new(SVector::zeros(), k, d)?);
/// assert_eq!(law.posture.k_n()[(3, 3)], 10.0);
/// # Ok::<(), gic::control::ControlError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerWithPosture<const N: usize> {
    /// The task-space law.
    pub controller: Controller,
    /// The null-space posture task (ignored for `N = 6`).
    pub posture: Posture<N>,
}

impl<const N: usize> ControllerWithPosture<N> {
    /// `controller` with the null-space task `posture`.
    pub fn new(controller: Controller, posture: Posture<N>) -> Self {
        Self {
            controller,
            posture,
        }
    }
}

impl<const N: usize> ArmController<N> for ControllerWithPosture<N> {
    /// [`Controller::torque_with_posture`]; `previous` is ignored.
    fn command(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        _previous: Option<&SVector<f64, N>>,
    ) -> Result<SVector<f64, N>, ControlError> {
        self.controller
            .torque_with_posture(arm, q, qd, desired, &self.posture)
    }

    /// [`Controller::lyapunov_with_posture`]: `W`, with the posture energy.
    fn lyapunov(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
    ) -> Result<f64, ControlError> {
        self.controller
            .lyapunov_with_posture(arm, q, qd, desired, &self.posture)
    }

    /// [`Controller::dissipation_rate_with_posture`]: `−Ẇ` under
    /// continuous control (its sign is not guaranteed for `N > 6`).
    fn dissipation_rate(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
    ) -> Result<f64, ControlError> {
        self.controller
            .dissipation_rate_with_posture(arm, q, qd, desired, &self.posture)
    }
}

/// [`Clipped`]'s soft limits sit this far inside each joint range (rad).
pub const CLIP_SOFT_MARGIN: f64 = 0.1;
/// [`Clipped`]'s position gain `k_p` (1/s): the soft speed toward a soft
/// limit is `k_p ×` the distance to it.
pub const CLIP_K_POSITION: f64 = 10.0;
/// [`Clipped`]'s brake slope is `k_v,i = τ_max,i / (share · v_max,i)`
/// (N·m·s/rad): the brake reaches the full torque limit at this share of
/// the speed limit beyond the soft speed.
pub const CLIP_BRAKE_SHARE: f64 = 0.2;

/// The baseline a user would write instead of the safety layer: the plain
/// law clipped the way ros2_control's `joint_soft_limiter` limits an effort
/// command (REFERENCE §9). Joint by joint, on `u = τ − G(q)` (N·m, the
/// command a robot that compensates gravity itself is sent):
///
/// - soft speeds `v⁻ = clamp(−k_p(q − (lower + m)), ±v_max)` and
///   `v⁺ = clamp(−k_p(q − (upper − m)), ±v_max)` (rad/s; `k_p` =
///   [`CLIP_K_POSITION`], soft limits `m` = [`CLIP_SOFT_MARGIN`] inside the
///   range, its midpoint for a range narrower than `2m`; `±v_max` without a
///   range);
/// - `u` clamped into `[−k_v(q̇ − v⁻), −k_v(q̇ − v⁺)]`, `k_v = τ_max/(`
///   [`CLIP_BRAKE_SHARE`]` · v_max)`: no push beyond the soft speed, a brake
///   past it;
/// - then the full torque `τ = u + G` clamped to `±τ_max` (ros2 clamps its
///   soft efforts to the effort limit; here the limit is the actuators', on
///   the full torque).
///
/// No energy argument, no certificate: the Lyapunov function and
/// dissipation it reports are the plain law's. Allocates nothing.
///
/// ```
/// use gic::control::Limits;
/// use gic::nalgebra::Vector6;
/// use gic::sim::{paper, Clipped};
///
/// let [(_, law), _, _] = paper::controllers()?;
/// let clip = Clipped::new(law, &Limits::ur5e());
/// let tau = Vector6::new(10.0, 200.0, -170.0, 30.0, -1.0, 0.5);
/// // At rest mid-range only the torque limits (150, 150, 150, 28, 28, 28 N·m) act.
/// let out = clip.clip(&paper::q0(), &Vector6::zeros(), &Vector6::zeros(), &tau);
/// assert_eq!(out, Vector6::new(10.0, 150.0, -150.0, 28.0, -1.0, 0.5));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clipped<const N: usize = 6> {
    law: Controller,
    torque: SVector<f64, N>,
    speed: SVector<f64, N>,
    soft: (SVector<f64, N>, SVector<f64, N>),
}

impl<const N: usize> Clipped<N> {
    /// `law` clipped to `limits`: their torque and speed limits, and their
    /// joint ranges, if any, for the soft limits.
    pub fn new(law: Controller, limits: &Limits<N>) -> Self {
        let soft = match limits.joint_ranges() {
            Some((lo, hi)) => {
                let mut a = lo.add_scalar(CLIP_SOFT_MARGIN);
                let mut b = hi.add_scalar(-CLIP_SOFT_MARGIN);
                for i in 0..N {
                    if a[i] > b[i] {
                        let mid = 0.5 * (lo[i] + hi[i]);
                        (a[i], b[i]) = (mid, mid);
                    }
                }
                (a, b)
            }
            None => (
                SVector::repeat(f64::NEG_INFINITY),
                SVector::repeat(f64::INFINITY),
            ),
        };
        Self {
            law,
            torque: *limits.torque(),
            speed: *limits.joint_speed(),
            soft,
        }
    }

    /// The law it clips.
    pub fn law(&self) -> &Controller {
        &self.law
    }

    /// The clipped torque (N·m) for the plain law's `tau` (N·m) at `q`
    /// (rad), `q̇` (rad/s), with gravity torque `gravity` (N·m).
    pub fn clip(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        gravity: &SVector<f64, N>,
        tau: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        SVector::from_fn(|i, _| {
            let (l, v) = (self.torque[i], self.speed[i]);
            let kv = l / (CLIP_BRAKE_SHARE * v);
            // An infinite soft limit gives ∓∞ here, clamped to ∓v.
            let v_lo = (-CLIP_K_POSITION * (q[i] - self.soft.0[i])).clamp(-v, v);
            let v_hi = (-CLIP_K_POSITION * (q[i] - self.soft.1[i])).clamp(-v, v);
            let u_lo = -kv * (qd[i] - v_lo);
            let u_hi = -kv * (qd[i] - v_hi);
            let u = (tau[i] - gravity[i]).clamp(u_lo.min(u_hi), u_hi.max(u_lo));
            (u + gravity[i]).clamp(-l, l)
        })
    }
}

impl<const N: usize> ArmController<N> for Clipped<N> {
    /// [`Controller::torque`], then [`Clipped::clip`] with the model's
    /// gravity; `previous` is ignored.
    fn command(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        _previous: Option<&SVector<f64, N>>,
    ) -> Result<SVector<f64, N>, ControlError> {
        let tau = self.law.torque(arm, q, qd, desired)?;
        Ok(self.clip(q, qd, &arm.gravity(q), &tau))
    }

    /// The plain law's [`Controller::lyapunov`].
    fn lyapunov(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
    ) -> Result<f64, ControlError> {
        self.law.lyapunov(arm, q, qd, desired)
    }

    /// The plain law's [`Controller::dissipation_rate`].
    fn dissipation_rate(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
    ) -> Result<f64, ControlError> {
        self.law.dissipation_rate(arm, q, qd, desired)
    }
}
