//! The joint-range barrier: a potential `B(q) = Σᵢ Bᵢ(qᵢ)` that is zero away
//! from the ends of each joint's range and pushes a joint back inside it,
//! with a damping that ramps in over the same zone.
//!
//! Joint `i` with a finite end at `qₑ` gets a zone of width
//! `δᵢ = min(`[`BARRIER_WIDTH`]`, ¼(upperᵢ − lowerᵢ))` inside that end. With
//! the depth `x = (q − (qₑ − δ))/δ` (upper end; mirrored at the lower one),
//! `Bᵢ = Fᵢ δ β(x)`, `β(x) = x³ − x⁴/2` on `[0, 1]`, `½ + (x − 1)` beyond, 0
//! before: `β' = S(x)`, the C¹ smoothstep, so the barrier torque
//! `−∂Bᵢ/∂qᵢ = ∓Fᵢ S(x)` grows from 0 at the zone's start to
//! `Fᵢ = `[`BARRIER_SHARE`]`·τ_limit,i` at the end of the range, and `B` is
//! C². It is a fixed potential of `q`, so it enters the layer's energy
//! function and its identity stays exact. Derivation:
//! `proofs-notes/safety.md` §8.

use nalgebra::SVector;

use super::speed::smoothstep;

/// Largest width of the barrier zone inside each end of a range (rad).
pub const BARRIER_WIDTH: f64 = 0.2;

/// The barrier torque at the end of a range, as a share of the joint's
/// torque limit.
pub const BARRIER_SHARE: f64 = 0.5;

/// `β(x)`: 0 for `x ≤ 0`, `x³ − x⁴/2` on `[0, 1]`, `½ + (x − 1)` beyond.
fn beta(x: f64) -> f64 {
    if x <= 0.0 {
        0.0
    } else if x < 1.0 {
        x * x * x * (1.0 - 0.5 * x)
    } else {
        0.5 + (x - 1.0)
    }
}

/// The barrier at one configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Barrier<const N: usize> {
    /// `B(q)` (J).
    pub energy: f64,
    /// `∂B/∂q` (N·m); the barrier torque is its negative.
    pub gradient: SVector<f64, N>,
    /// `S(x)` of the deeper end of each joint, in `[0, 1]`: the damping's
    /// engagement.
    pub engagement: SVector<f64, N>,
}

impl<const N: usize> Barrier<N> {
    /// No ranges: nothing.
    pub(crate) fn none() -> Self {
        Self {
            energy: 0.0,
            gradient: SVector::zeros(),
            engagement: SVector::zeros(),
        }
    }

    /// The barrier of the ranges `(lower, upper)` with end forces
    /// [`BARRIER_SHARE`]`·limit`, at `q`.
    pub(crate) fn at(
        q: &SVector<f64, N>,
        lower: &SVector<f64, N>,
        upper: &SVector<f64, N>,
        limit: &SVector<f64, N>,
    ) -> Self {
        Self::at_width(q, lower, upper, limit, 1.0)
    }

    /// [`Self::at`] with every zone `widen` times as wide (the redundant
    /// arm's null-space push starts earlier than the barrier itself).
    pub(crate) fn at_width(
        q: &SVector<f64, N>,
        lower: &SVector<f64, N>,
        upper: &SVector<f64, N>,
        limit: &SVector<f64, N>,
        widen: f64,
    ) -> Self {
        let mut out = Self::none();
        for i in 0..N {
            let (lo, hi) = (lower[i], upper[i]);
            let width = widen * BARRIER_WIDTH.min(0.25 * (hi - lo));
            // Away from both zones (the usual case) nothing to compute; an
            // infinite end never has a zone.
            if q[i] < hi - width && q[i] > lo + width {
                continue;
            }
            let force = BARRIER_SHARE * limit[i];
            // An infinite end has no zone (its depth is −∞ or NaN: 0 below).
            let up = (q[i] - (hi - width)) / width;
            let down = ((lo + width) - q[i]) / width;
            if up > 0.0 {
                out.energy += force * width * beta(up);
                out.gradient[i] += force * smoothstep(up);
            }
            if down > 0.0 {
                out.energy += force * width * beta(down);
                out.gradient[i] -= force * smoothstep(down);
            }
            out.engagement[i] = smoothstep(up.max(down));
        }
        out
    }

    /// `B(q)` alone (J).
    pub(crate) fn energy_at(
        q: &SVector<f64, N>,
        lower: &SVector<f64, N>,
        upper: &SVector<f64, N>,
        limit: &SVector<f64, N>,
    ) -> f64 {
        Self::at(q, lower, upper, limit).energy
    }
}
