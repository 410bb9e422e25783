//! Torque-limit enforcement: the damping and feed-forward torques are scaled
//! down together; only if gravity and the elastic torque alone exceed a
//! limit is the torque clamped (last resort, flagged). The elastic wrench is
//! never scaled here (the saturated potential bounds it instead).
//! Derivation: `proofs-notes/safety.md` §3.

use nalgebra::SVector;

/// What [`enforce`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Enforced<const N: usize> {
    /// The torque, `|τᵢ| ≤ limitᵢ`.
    pub tau: SVector<f64, N>,
    /// Factor applied to the feed-forward torque, in `[0, 1]`.
    pub feedforward: f64,
    /// Factor applied to the damping torque, in `[0, 1]`.
    pub damping: f64,
    /// Some joint's elastic + gravity torque alone exceeded its limit and was
    /// clamped (the energy argument does not cover this step).
    pub clamped: bool,
}

/// The largest `λ ∈ [0, 1]` with `|aᵢ + λbᵢ| ≤ Lᵢ` on every joint, and
/// whether every joint allows `λ = 0` (`|aᵢ| ≤ Lᵢ`). Joints that do not
/// are left out (they are clamped later); a non-finite `bᵢ` forces 0.
fn largest_scale<const N: usize>(
    a: &SVector<f64, N>,
    b: &SVector<f64, N>,
    limit: &SVector<f64, N>,
) -> (f64, bool) {
    let mut lambda: f64 = 1.0;
    let mut feasible = true;
    for i in 0..N {
        let (ai, bi, li) = (a[i], b[i], limit[i]);
        // Before the infeasible-joint skip: a non-finite entry anywhere
        // would make `a + λb` non-finite on that joint for any λ > 0.
        if !bi.is_finite() {
            lambda = 0.0;
        }
        if ai.is_nan() || ai.abs() > li {
            feasible = false;
            continue;
        }
        if bi > 0.0 {
            lambda = lambda.min((li - ai) / bi);
        } else if bi < 0.0 {
            lambda = lambda.min((li + ai) / -bi);
        }
    }
    (lambda.clamp(0.0, 1.0), feasible)
}

/// `a + λb`, without touching `b` when `λ = 0` (it may be non-finite).
fn combine<const N: usize>(
    a: &SVector<f64, N>,
    lambda: f64,
    b: &SVector<f64, N>,
) -> SVector<f64, N> {
    if lambda > 0.0 {
        a + b * lambda
    } else {
        *a
    }
}

/// `tau` clamped into `±limit`, joint by joint.
pub(super) fn clamp_to<const N: usize>(
    tau: &SVector<f64, N>,
    limit: &SVector<f64, N>,
) -> SVector<f64, N> {
    tau.zip_map(limit, |t, l| t.clamp(-l, l))
}

/// Torque within `limit` from its parts: `statics` = gravity + elastic,
/// `damping`, `feedforward` (each a joint torque, N·m).
///
/// Damping and feed-forward are scaled together, by the largest `λ ∈ [0, 1]`
/// that keeps every joint whose statics fit within its limit. `λ` is
/// continuous in the parts wherever the statics are strictly within the
/// limits. A priority order (feed-forward first, then damping) is not: the
/// second stage starts on the limit of the binding joint, and the room it
/// leaves jumps from 0 to `2L/|fᵢ|` where that joint's feed-forward changes
/// sign (`control_safety::torque_limit_stage_is_continuous`).
pub(crate) fn enforce<const N: usize>(
    statics: &SVector<f64, N>,
    damping: &SVector<f64, N>,
    feedforward: &SVector<f64, N>,
    limit: &SVector<f64, N>,
) -> Enforced<N> {
    let active = damping + feedforward;
    let (lambda, feasible) = largest_scale(statics, &active, limit);
    Enforced {
        tau: clamp_to(&combine(statics, lambda, &active), limit),
        feedforward: lambda,
        damping: lambda,
        clamped: !feasible,
    }
}
