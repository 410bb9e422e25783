//! Sampling-rate chatter of a torque command: how often the commanded
//! torque rate changes sign from one control step to the next.
//!
//! For joint `i` with commands `τ_k` (N·m) at the control steps, the rate
//! step is `Δ_k = τ_k − τ_{k−1}`. Step `k` **flips** when `Δ_k Δ_{k−1} < 0`
//! and both `|Δ_k|` and `|Δ_{k−1}|` are at least [`CHATTER_FLOOR`] of the
//! joint's torque limit (smaller steps are rounding or a resting arm, not
//! chatter). The joint's chatter share is the largest fraction of flipping
//! steps among the steps of any window of [`CHATTER_WINDOW`] seconds
//! (all steps when the run is shorter). A command that alternates at the
//! Nyquist rate scores 1; a smooth one 0.

use nalgebra::SVector;

/// The window (s) over which the share of flipping steps is taken.
pub const CHATTER_WINDOW: f64 = 0.5;

/// The smallest rate step counted, as a share of the joint's torque limit
/// (0.1 %).
pub const CHATTER_FLOOR: f64 = 1e-3;

/// The chatter of a command sequence (see the [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chatter<const N: usize = 6> {
    /// Per joint, the largest share in `[0, 1]` of flipping steps in a window.
    pub share: SVector<f64, N>,
    /// Per joint, the start (s, from the first command) of that window.
    pub window_start: SVector<f64, N>,
}

impl<const N: usize> Chatter<N> {
    /// The largest share over the joints, and its joint.
    pub fn worst(&self) -> (usize, f64) {
        let i = self.share.imax();
        (i, self.share[i])
    }
}

/// The chatter of the commands `torques` (N·m, one per control step of
/// `period` s) against the torque limits `limit` (N·m, > 0).
///
/// ```
/// use gic::sim::chatter::chatter;
/// use gic::nalgebra::Vector1;
///
/// let limit = Vector1::new(10.0);
/// // Alternating by 0.1 N·m at every step of a 1 kHz loop: every step flips.
/// let chattering: Vec<_> = (0..2000).map(|k| Vector1::new(0.05 * (-1f64).powi(k))).collect();
/// assert!(chatter(&chattering, &limit, 1e-3).share[0] > 0.99);
/// // A 2 Hz sine of 1 N·m: four flips a second.
/// let smooth: Vec<_> = (0..2000).map(|k| Vector1::new((12.566e-3 * k as f64).sin())).collect();
/// assert!(chatter(&smooth, &limit, 1e-3).share[0] < 0.01);
/// ```
pub fn chatter<const N: usize>(
    torques: &[SVector<f64, N>],
    limit: &SVector<f64, N>,
    period: f64,
) -> Chatter<N> {
    let steps = torques.len();
    let window = if period > 0.0 && period.is_finite() {
        ((CHATTER_WINDOW / period).round() as usize).clamp(1, steps.max(1))
    } else {
        steps.max(1)
    };
    let mut share = SVector::<f64, N>::zeros();
    let mut window_start = SVector::<f64, N>::zeros();
    // flip(k) for k ≥ 2 needs τ_k, τ_{k−1}, τ_{k−2}.
    let flip = |i: usize, k: usize| -> bool {
        if k < 2 {
            return false;
        }
        let floor = CHATTER_FLOOR * limit[i];
        let a = torques[k][i] - torques[k - 1][i];
        let b = torques[k - 1][i] - torques[k - 2][i];
        a * b < 0.0 && a.abs() >= floor && b.abs() >= floor
    };
    for i in 0..N {
        let mut count = 0usize;
        let mut best = 0usize;
        let mut best_start = 0usize;
        for k in 0..steps {
            count += usize::from(flip(i, k));
            if k >= window {
                count -= usize::from(flip(i, k - window));
            }
            if k + 1 >= window && count > best {
                best = count;
                best_start = k + 1 - window;
            }
        }
        share[i] = best as f64 / window as f64;
        window_start[i] = best_start as f64 * period;
    }
    Chatter {
        share,
        window_start,
    }
}
