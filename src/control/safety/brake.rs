//! The rate-aware brake: with a torque-rate limit `r` (N·m/s), a joint's
//! net torque `u = τ − G` can only move `r·h` per period, so a brake cannot
//! start at once. The governor therefore never lets `u` push toward a soft
//! speed `v⁺` harder than a ramp down at the rate, started at the next
//! step, can take back before the joint reaches `v⁺`.
//!
//! Decoupled joint `i` of inertia `m = 1/(M⁻¹)ᵢᵢ` at speed `q̇`, command
//! `u > 0` held for one period, then `u − r h`, `u − 2r h`, …: the speed
//! gained is `h u/m + Σⱼ≥₁ h(u − j r h)⁺/m ≤ h u/m + u²/(2 r m)` (the
//! staircase lies under the line). So `q̇ + h u/m + u²/(2 r m) ≤ v⁺` keeps
//! the peak at or below `v⁺`, and it holds again at the next step for the
//! ramped command `u − r h` (the left side drops by `r h²/(2m)`): the
//! rate-limited brake is always feasible once the bound held. Solving the
//! quadratic: `u ≤ √((r h)² + 2 r m (v⁺ − q̇)) − r h`. The brake takes
//! `m` as [`RATE_BRAKE_INERTIA_SHARE`] of the model's, so that a plant up
//! to that much lighter still stops in time. Without a rate limit the bound
//! is not applied (the governor's own brake then acts within one period).
//! Derivation: `proofs-notes/safety.md` §15. Tests:
//! `sim_safety_rate::vendor_envelope_holds_with_a_torque_rate_limit`.

/// Share of the model's joint inertia the rate-aware brake plans with: 0.5
/// stops a plant up to 2× lighter than the model in time, as the sampled
/// loop's default margin allows for ([`super::DEFAULT_SAMPLING_MARGIN`]).
pub const RATE_BRAKE_INERTIA_SHARE: f64 = 0.5;

/// The largest net torque (N·m, ≥ 0) toward a soft speed `room` away
/// (rad/s, positive), for a joint with `(M⁻¹)ᵢᵢ = minv` (1/(kg·m²)), the torque
/// rate `rate` (N·m/s) and the period `h` (s):
/// `√((r h)² + 2 r m room) − r h`, `m = RATE_BRAKE_INERTIA_SHARE / minv`.
/// NaN for a NaN `minv` (a singular `M`), which the governor's `min` drops.
#[inline]
pub(crate) fn ramp_bound(room: f64, minv: f64, rate: f64, h: f64) -> f64 {
    let m = RATE_BRAKE_INERTIA_SHARE / minv;
    let step = rate * h;
    libm::sqrt(step * step + 2.0 * rate * m * room) - step
}
