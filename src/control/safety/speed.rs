//! The joint-speed guard: passive joint damping that ramps in, C¹ in `q̇`,
//! as a joint approaches its speed limit.

/// Fraction of the speed limit at which the guard starts to act.
pub const SPEED_GUARD_ONSET: f64 = 0.8;

/// `S(x) = x²(3 − 2x)` on `[0, 1]`, 0 below, 1 above: C¹, slope ≤ 1.5.
pub(crate) fn smoothstep(x: f64) -> f64 {
    if x <= 0.0 {
        0.0
    } else if x >= 1.0 {
        1.0
    } else {
        x * x * (3.0 - 2.0 * x)
    }
}

/// The guard's engagement `ρ ∈ [0, 1]` at `|q̇| = speed` for limit `limit`:
/// 0 up to [`SPEED_GUARD_ONSET`]·limit, 1 from the limit on, C¹ between.
/// A NaN speed (a reference speed `J_b⁻¹V*_d` that overflowed) counts as
/// past the limit.
pub(crate) fn engagement(speed: f64, limit: f64) -> f64 {
    let x = (speed.abs() / limit - SPEED_GUARD_ONSET) / (1.0 - SPEED_GUARD_ONSET);
    if x.is_nan() {
        return 1.0;
    }
    smoothstep(x)
}
