//! The conditioning measure and the feed-forward blend.
//!
//! Only the feed-forward terms `M q̈_r + C q̇_r` need `J_b⁻¹`. Near a
//! singularity their weight fades, C¹ in the state, to the passive law
//! `τ = G − J_bᵀ(f_G + K_d e_V)`, which needs no inverse.

use nalgebra::SMatrix;

use super::speed::{smoothstep, smoothstep_slope};

/// Default full-feed-forward threshold of [`conditioning`]: the weight is 1
/// for `c ≥ 3e−3`.
///
/// On the UR5e `c ≈ 0.0146·|q₅|` near the wrist singularity at the paper's
/// start pose, whose own `c` is 7.27e−3 (the whole paper tracking case stays
/// there), and the authors' hard switch `|det J_b| < 0.01` falls at
/// `c ≈ 3.2e−3`: the fade starts about where their switch acts, and the
/// paper's cases stay nominal. `κ₂(J_s) ≤ 216/c` is then at most 7.2e4.
pub const DEFAULT_BLEND_ON: f64 = 3e-3;
/// Default zero-feed-forward threshold of [`conditioning`]: the weight is 0
/// for `c ≤ 3e−4` (on the UR5e, `|q₅| ≲ 0.02` rad near the wrist
/// singularity). Every solve with `J_b` then has `κ₂(J_s) ≤ 7.2e5`.
pub const DEFAULT_BLEND_OFF: f64 = 3e-4;

/// The dimensionless conditioning measure of the safety layer:
/// `c = |det J_s| / (‖J_s‖²_F / 6)³ ∈ [0, 1]` of the length-scaled Jacobian
/// `J_s = diag(I₃/ℓ, I₃) J_b`, `ℓ` the arm's characteristic length
/// ([`SerialArm::characteristic_length`](crate::robot::SerialArm::characteristic_length)).
///
/// Scaling the translation rows by `1/ℓ` makes the measure independent of
/// the arm's size and of the unit of length (an arm scaled by `k` has
/// `J_v` scaled by `k` and `ℓ` too), unlike `|det J_b|` (m³). As for the
/// plain controller's measure, `κ₂(J_s) ≤ 216/c`.
///
/// `det` is `det J_b`, from the step's LU.
///
/// For a redundant arm (`N > 6`, `J_b` is `6 × N`) pass `det = √det(J_bJ_bᵀ)`
/// (Yoshikawa's manipulability): the measure is then
/// `√det(J_sJ_sᵀ)/(‖J_s‖²_F/6)³`, which for `N = 6` is the formula above
/// (`√det(J_sJ_sᵀ) = |det J_s|`), still in `[0, 1]` with
/// `κ₂(J_s) ≤ 216/c` (AM–GM on the six singular values of `J_s`).
pub fn conditioning<const N: usize>(jb: &SMatrix<f64, 6, N>, det: f64, length: f64) -> f64 {
    let inv = 1.0 / length;
    let v = jb.fixed_rows::<3>(0).norm_squared() * inv * inv;
    let w = jb.fixed_rows::<3>(3).norm_squared();
    let f = (v + w) / 6.0;
    det.abs() * inv * inv * inv / (f * f * f)
}

/// `ċ`, the rate of [`conditioning`] along the motion (1/s): `c · (d ln|det|/dt
/// − 3ḟ/f)`, `f = ‖J_s‖²_F/6`, from `J̇_b` and `dlog_det = d ln|det|/dt`
/// (`tr(J_b⁻¹J̇_b)` for `N = 6`, `tr((J_bJ_bᵀ)⁻¹J̇_bJ_bᵀ)` for `N > 6`).
pub(crate) fn conditioning_rate<const N: usize>(
    jb: &SMatrix<f64, 6, N>,
    jdot: &SMatrix<f64, 6, N>,
    dlog_det: f64,
    length: f64,
    c: f64,
) -> f64 {
    let inv2 = 1.0 / (length * length);
    let f =
        (jb.fixed_rows::<3>(0).norm_squared() * inv2 + jb.fixed_rows::<3>(3).norm_squared()) / 6.0;
    let f_dot = (jb.fixed_rows::<3>(0).dot(&jdot.fixed_rows::<3>(0)) * inv2
        + jb.fixed_rows::<3>(3).dot(&jdot.fixed_rows::<3>(3)))
        / 3.0;
    c * (dlog_det - 3.0 * f_dot / f)
}

/// The singularity part of the feed-forward weight: `S((c − off)/(on − off))`
/// with the C¹ smoothstep `S`, so 0 for `c ≤ off`, 1 for `c ≥ on`; 0 for NaN.
pub(crate) fn blend_weight(c: f64, off: f64, on: f64) -> f64 {
    if c.is_nan() {
        return 0.0;
    }
    smoothstep((c - off) / (on - off))
}

/// The rate of [`blend_weight`] (1/s) at `c` moving at `c_dot` (1/s).
pub(crate) fn blend_weight_rate(c: f64, c_dot: f64, off: f64, on: f64) -> f64 {
    smoothstep_slope((c - off) / (on - off)) * c_dot / (on - off)
}
