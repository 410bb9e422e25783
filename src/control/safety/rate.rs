//! Stage 5 of the safe step: the torque-rate limit
//! ([`Limits::with_torque_rate`](super::Limits::with_torque_rate)).
//!
//! **Contract.** With a rate limit `r` (N·m/s), the command sent moves by
//! at most `rᵢ·period` per joint from the previous step's (the torque is
//! clamped into the previous torque moved by the change of the gravity the
//! robot adds, `± rᵢ·period`), then the torque is clamped back into
//! `±limitᵢ` (which wins; it can move the command by the change of gravity
//! over one period). The command sent is
//! `SafeStep::command` of the controller's `RobotGravity`: `τ − G(q)` by
//! default (libfranka checks `τ_d`, gravity excluded), `τ − G_arm(q)`, or
//! `τ`. `SafeController::step` carries it; at its first step it starts
//! from the `InitialTorque` (`G(q)`, 0 or the given full torque) as the
//! robot would send it. `SafeController::evaluate` with a previous full
//! torque bounds the change of `τ` itself (it does not know the previous
//! `q`). Without a rate limit, or without a previous torque, nothing
//! changes; the torque is unchanged bit for bit where the bound does not
//! act. Outside the energy argument (flagged as `SafeStep::rate_limited`);
//! the tank books the power of the torque sent. The governor plans for the
//! rate (`super::brake`). Derivation: `proofs-notes/safety.md` §9 (what the
//! tank books), §15 (the rate-aware brake). Tests:
//! `control_safety::first_command_respects_the_rate_limit`,
//! `control_safety::total_on_finite_input` (random rate limits),
//! `control_nullspace::safe_redundant_torque_is_total_and_within_limits`,
//! `sim_safety_rate::vendor_envelope_holds_with_a_torque_rate_limit` (the
//! command step on the plant's side).

use nalgebra::SVector;

use super::law_terms::LawTerms;
use super::saturation::clamp_to;
use super::{InitialTorque, RobotGravity, SafeController};

/// Where the rate limit starts from.
pub(super) enum Start<'a, const N: usize> {
    /// No previous torque: no rate limit.
    Free,
    /// The full torque commanded one period earlier (`evaluate`).
    Torque(&'a SVector<f64, N>),
    /// `step`: the full torque commanded one period earlier and the gravity
    /// the robot added to it then (zero for `RobotGravity::None`).
    Sent(&'a SVector<f64, N>, &'a SVector<f64, N>),
    /// The first step of `step`: the robot holds the initial torque.
    Initial(InitialTorque<N>),
}

/// Moves `tau` by at most `rate·period` per joint from `previous`, then
/// back within `limit`; returns whether the rate bound acted.
pub(crate) fn limit_rate<const N: usize>(
    tau: &SVector<f64, N>,
    previous: &SVector<f64, N>,
    rate: &SVector<f64, N>,
    period: f64,
    limit: &SVector<f64, N>,
) -> (SVector<f64, N>, bool) {
    let mut out = *tau;
    let mut acted = false;
    for i in 0..N {
        let step = rate[i] * period;
        let p = if previous[i].is_finite() {
            previous[i]
        } else {
            0.0
        };
        let t = tau[i].clamp(p - step, p + step);
        acted |= t != tau[i];
        out[i] = t;
    }
    (clamp_to(&out, limit), acted)
}

impl<const N: usize> SafeController<N> {
    /// Stage 5: `tau` rate-limited from `start`, with stage 1's `law` for
    /// the gravity the robot adds, and whether the limit acted (see the
    /// [module docs](self) for the contract).
    #[inline(always)]
    pub(super) fn rate_stage(
        &self,
        tau: &SVector<f64, N>,
        start: Start<'_, N>,
        law: &LawTerms<N>,
    ) -> (SVector<f64, N>, bool) {
        let Some(rate) = self.limits.torque_rate() else {
            return (*tau, false);
        };
        let (h, limit) = (self.period, self.limits.torque());
        // The window's centre in τ: the previous torque moved by the change
        // of the gravity the robot adds, so that the command sent, τ − G_robot,
        // moves by at most r·h (exactly the previous torque at the same q).
        let centre = match start {
            Start::Free => return (*tau, false),
            Start::Torque(p) => *p,
            Start::Sent(p, g_then) => match self.added_gravity(law) {
                Some(g_now) => p + (g_now - g_then),
                None => *p,
            },
            Start::Initial(InitialTorque::Gravity) => law.gravity,
            Start::Initial(InitialTorque::Zero) => SVector::zeros(),
            Start::Initial(InitialTorque::Given(t)) => t,
        };
        limit_rate(tau, &centre, rate, h, limit)
    }

    /// The gravity the robot adds at this step (N·m); `None` for
    /// `RobotGravity::None`.
    #[inline(always)]
    pub(super) fn added_gravity(&self, law: &LawTerms<N>) -> Option<SVector<f64, N>> {
        match self.robot_gravity {
            RobotGravity::ArmAndPayload => Some(law.gravity),
            RobotGravity::Arm => Some(law.arm_gravity),
            RobotGravity::None => None,
        }
    }
}
