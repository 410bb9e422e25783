//! Stage 5 of the safe step: the torque-rate limit
//! ([`Limits::with_torque_rate`](super::Limits::with_torque_rate)).
//!
//! **Contract.** With a rate limit `r` (N·m/s), the torque sent moves by at
//! most `rᵢ·period` per joint from the previous step's (from the
//! [`InitialTorque`](super::InitialTorque) at the first step of
//! `SafeController::step`; a non-finite previous entry counts as 0), then is
//! clamped back into `±limitᵢ`; without one, or without a previous torque,
//! nothing changes. Outside the energy argument (flagged as
//! `SafeStep::rate_limited`); the tank books the power of the torque sent.
//! Derivation: `proofs-notes/safety.md` §9 (what the tank books). Tests:
//! `control_safety::first_command_respects_the_rate_limit`,
//! `control_safety::total_on_finite_input` (random rate limits),
//! `control_nullspace::safe_redundant_torque_is_total_and_within_limits`.

use nalgebra::SVector;

use super::saturation::clamp_to;
use super::SafeController;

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
    /// Stage 5: `tau` rate-limited from `previous` (or, at the `first` step
    /// of `step` without one, from `G(q)` = `gravity`), and whether the
    /// limit acted (see the [module docs](self) for the contract).
    #[inline(always)]
    pub(super) fn rate_stage(
        &self,
        tau: &SVector<f64, N>,
        previous: Option<&SVector<f64, N>>,
        first: bool,
        gravity: &SVector<f64, N>,
    ) -> (SVector<f64, N>, bool) {
        // The torque rate, from the previous command or the initial torque.
        let start = match previous {
            Some(p) => Some(*p),
            None if first => Some(*gravity),
            None => None,
        };
        match (self.limits.torque_rate(), start) {
            (Some(rate), Some(prev)) => {
                limit_rate(tau, &prev, rate, self.period, self.limits.torque())
            }
            _ => (*tau, false),
        }
    }
}
