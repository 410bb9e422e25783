//! The interface between a control law and the arm simulator.

use nalgebra::{SVector, Vector6};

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
/// Implemented for [`Controller`] (the GIC law) and [`SafeController`] on
/// six joints: `command` is [`Controller::torque`] and ignores `previous`;
/// `lyapunov` and `dissipation_rate` are the methods of the same name.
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

// MERGE POINT (branch `sim-any` × the generic `Controller`): once
// `Controller::{torque, lyapunov, dissipation_rate}` take any `SerialArm<N>`,
// replace this `impl ArmController<6> for Controller` by
// `impl<const N: usize> ArmController<N> for Controller` with the same three
// bodies (only the types change). This is the only place to edit; the
// simulator itself is already generic over N.
impl ArmController<6> for Controller {
    /// [`Controller::torque`]; `previous` is ignored (the law has no rate limit).
    fn command(
        &self,
        arm: &SerialArm<6>,
        q: &Vector6<f64>,
        qd: &Vector6<f64>,
        desired: &Desired,
        _previous: Option<&Vector6<f64>>,
    ) -> Result<Vector6<f64>, ControlError> {
        Controller::torque(self, arm, q, qd, desired)
    }

    /// [`Controller::lyapunov`].
    fn lyapunov(
        &self,
        arm: &SerialArm<6>,
        q: &Vector6<f64>,
        qd: &Vector6<f64>,
        desired: &Desired,
    ) -> Result<f64, ControlError> {
        Controller::lyapunov(self, arm, q, qd, desired)
    }

    /// [`Controller::dissipation_rate`].
    fn dissipation_rate(
        &self,
        arm: &SerialArm<6>,
        q: &Vector6<f64>,
        qd: &Vector6<f64>,
        desired: &Desired,
    ) -> Result<f64, ControlError> {
        Controller::dissipation_rate(self, arm, q, qd, desired)
    }
}

impl ArmController<6> for SafeController {
    /// [`SafeController::evaluate`]'s torque, with `previous` for the
    /// torque-rate limit.
    fn command(
        &self,
        arm: &SerialArm<6>,
        q: &Vector6<f64>,
        qd: &Vector6<f64>,
        desired: &Desired,
        previous: Option<&Vector6<f64>>,
    ) -> Result<Vector6<f64>, ControlError> {
        self.evaluate(arm, q, qd, desired, previous).map(|s| s.tau)
    }

    /// [`SafeController::lyapunov`]: `½q̇_eᵀMq̇_e + cφ(P)`.
    fn lyapunov(
        &self,
        arm: &SerialArm<6>,
        q: &Vector6<f64>,
        qd: &Vector6<f64>,
        desired: &Desired,
    ) -> Result<f64, ControlError> {
        SafeController::lyapunov(self, arm, q, qd, desired)
    }

    /// [`SafeStep::dissipation`](crate::control::SafeStep::dissipation) of
    /// the step at this state (no previous torque): the power of the damping
    /// the layer applies.
    fn dissipation_rate(
        &self,
        arm: &SerialArm<6>,
        q: &Vector6<f64>,
        qd: &Vector6<f64>,
        desired: &Desired,
    ) -> Result<f64, ControlError> {
        self.evaluate(arm, q, qd, desired, None)
            .map(|s| s.dissipation)
    }
}
