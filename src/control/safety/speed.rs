//! The joint-speed guard: a passive joint torque `−ψᵢ(q̇ᵢ)` that ramps in,
//! C², as a joint approaches its speed limit.
//!
//! The guard is shaped by its slope, not by a gain: `ψ'(q̇) = b·ρ(|q̇|/v)`
//! with `ρ` the C¹ ramp below, so the incremental damping the sampled loop
//! sees is at most `b` (a gain `b·ρ(|q̇|)` times `q̇` would have the slope
//! `b(ρ + rρ')`, up to 7.25 b, and chatters under a zero-order hold).
//! `ψ(q̇) = b·v·sign(q̇)·Φ(|q̇|/v)`, `Φ(r) = ∫₀ʳ ρ`: zero up to the onset,
//! `0.1 b v` at the limit, then growing with slope `b`.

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

/// `S'(x) = 6x(1 − x)` on `(0, 1)`, 0 elsewhere (NaN: 0).
pub(crate) fn smoothstep_slope(x: f64) -> f64 {
    if x > 0.0 && x < 1.0 {
        6.0 * x * (1.0 - x)
    } else {
        0.0
    }
}

/// The rate of [`engagement`] (1/s) at `speed` changing at `accel`
/// (rad/s²): `S'(x)·sign(speed)·accel / (limit(1 − onset))`.
pub(crate) fn engagement_rate(speed: f64, accel: f64, limit: f64) -> f64 {
    let width = 1.0 - SPEED_GUARD_ONSET;
    let x = (speed.abs() / limit - SPEED_GUARD_ONSET) / width;
    let slope = smoothstep_slope(x);
    if slope == 0.0 {
        return 0.0;
    }
    slope * speed.signum() * accel / (limit * width)
}

/// The ramp `ρ ∈ [0, 1]` at `|q̇| = speed` for limit `limit`: 0 up to
/// [`SPEED_GUARD_ONSET`]·limit, 1 from the limit on, C¹ between. A NaN
/// speed (a reference speed `J_b⁻¹V*_d` that overflowed) counts as past the
/// limit.
pub(crate) fn engagement(speed: f64, limit: f64) -> f64 {
    let x = (speed.abs() / limit - SPEED_GUARD_ONSET) / (1.0 - SPEED_GUARD_ONSET);
    if x.is_nan() {
        return 1.0;
    }
    smoothstep(x)
}

/// `ψ(q̇)/b` (rad/s) for limit `v`: `v·sign(q̇)·Φ(|q̇|/v)` with
/// `Φ(r) = w(x³ − x⁴/2)`, `x = (r − onset)/w`, `w = 1 − onset` on the ramp
/// (the integral of the smoothstep), `w/2 + (r − 1)` beyond the limit.
pub(crate) fn guard_profile(qd: f64, limit: f64) -> f64 {
    let width = 1.0 - SPEED_GUARD_ONSET;
    let r = qd.abs() / limit;
    let phi = if r <= SPEED_GUARD_ONSET {
        0.0
    } else if r >= 1.0 {
        0.5 * width + (r - 1.0)
    } else {
        let x = (r - SPEED_GUARD_ONSET) / width;
        width * x * x * x * (1.0 - 0.5 * x)
    };
    if qd < 0.0 {
        -limit * phi
    } else {
        limit * phi
    }
}
