//! The energy tank: the layer's bookkeeping of the energy its limits add to
//! or take from the closed loop, so that clipping, the governor and the
//! rest of the layer's non-passive terms keep a storage function.
//!
//! The layer stores `F` (J), the tank's content relative to the storage
//! `V = ½ėᵀMė + cP + B` of the plain law (with the joint-range barrier `B`):
//! `Ḟ = −V̇` for the power the layer's own torque puts into `V` (the model's
//! power balance, so the work of a payload or a contact is not booked: the
//! loop stays passive at that port), so `V + F` changes only by what the
//! tank spills at its top and by that external work. Its level is `T = F + c(P − Φ)`, with `Φ` the
//! saturated potential of the passive fallback, whose own storage
//! `V_sat = V − c(P − Φ)` makes `V_sat + T = V + F`: `T` is the energy the
//! layer may still spend beyond the passive law. The layer keeps `T ≥ 0` by
//! blending toward the passive law (which never draws on the tank) as `T`
//! falls below [`TANK_LOW_SHARE`] of the reserve, and caps `F` at the
//! reserve (`T ≤ reserve + c(P − Φ)`). Derivation:
//! `proofs-notes/safety.md` §9.

use super::speed::smoothstep;

/// Default tank reserve (J): the most the tank holds beyond the gap
/// `c(P − Φ)`, and its starting content. Stack-of-Tasks' TSID uses 5 J.
pub const DEFAULT_TANK_RESERVE: f64 = 5.0;

/// The tank's level `T` below which the layer starts to blend toward the
/// passive law, as a share of the reserve (fully passive at `T = 0`).
pub const TANK_LOW_SHARE: f64 = 0.2;

/// The share of the reserve over which filling tapers off below the top.
pub const TANK_TOP_SHARE: f64 = 0.1;

/// The weight `α ∈ [0, 1]` of the layer's main torque against the passive
/// law's, at level `level` (J) with the reserve `reserve`, when the main
/// torque draws `p_main` (W) from the tank and the passive law `p_passive`
/// (`≤ 0`, W). 1 when the main torque fills the tank or the level is above
/// the low mark; at level 0 the largest `α` that draws nothing.
pub(crate) fn weight(level: f64, reserve: f64, p_main: f64, p_passive: f64) -> f64 {
    let low = TANK_LOW_SHARE * reserve;
    if p_main <= 0.0 || level >= low {
        return 1.0;
    }
    // p_main > 0 ≥ p_passive: the mix draws nothing at α*.
    let neutral = if p_passive < 0.0 {
        (-p_passive / (p_main - p_passive)).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let open = if level > 0.0 {
        smoothstep(level / low)
    } else {
        0.0
    };
    neutral + (1.0 - neutral) * open
}

/// The spill (W, ≥ 0) at content `free` (J) when the storage changes at
/// `v_dot = V̇` (W): what flows in (`−V̇ > 0`) is kept up to the top
/// [`TANK_TOP_SHARE`] of the reserve and spilled, smoothly more, above it
/// (all of it at the reserve), so that under continuous control `Ḟ = −V̇ −
/// spill` keeps `F ≤ reserve`.
pub(crate) fn spill(v_dot: f64, free: f64, reserve: f64) -> f64 {
    let inflow = -v_dot;
    // NaN (an absurd state) spills nothing.
    if inflow.is_nan() || inflow <= 0.0 {
        return 0.0;
    }
    let band = TANK_TOP_SHARE * reserve;
    inflow * smoothstep((free - (reserve - band)) / band)
}
