//! The interface between a control law and the arm simulator.

use nalgebra::SVector;

use crate::control::{ControlError, Controller, Desired, SafeController};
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
/// with the default null-space damping) and [`SafeController<N>`]:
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
    /// [`SafeController::evaluate`]'s torque, with `previous` for the
    /// torque-rate limit.
    fn command(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
        previous: Option<&SVector<f64, N>>,
    ) -> Result<SVector<f64, N>, ControlError> {
        self.evaluate(arm, q, qd, desired, previous).map(|s| s.tau)
    }

    /// [`SafeController::lyapunov`]: `½q̇_eᵀMq̇_e + cφ(P)`.
    fn lyapunov(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
    ) -> Result<f64, ControlError> {
        SafeController::lyapunov(self, arm, q, qd, desired)
    }

    /// [`SafeStep::dissipation`](crate::control::SafeStep::dissipation) of
    /// the step at this state (no previous torque): the power of the damping
    /// the layer applies.
    fn dissipation_rate(
        &self,
        arm: &SerialArm<N>,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
    ) -> Result<f64, ControlError> {
        self.evaluate(arm, q, qd, desired, None)
            .map(|s| s.dissipation)
    }
}
