//! The sampled loop: under a zero-order hold of period `h`, a joint-space
//! damping `D` on inertia `M` is stable only if `h·λ_max(M⁻¹D) < 2`
//! (`< 1` with a one-sample delay). Derivation: `proofs-notes/safety.md` §4.

use nalgebra::{Matrix6, SymmetricEigen, Vector6};

use crate::control::law::all_finite6;
use crate::control::{ControlError, Gain};
use crate::robot::SerialArm;

/// `h* = 2 / λ_max(M(q)⁻¹ J_bᵀ K_d J_b)` (s): the hold period at which the
/// fastest mode of the damping `K_d` alone reaches the stability boundary of
/// the zero-order-hold loop (its per-step factor `1 − hλ` reaches −1).
///
/// Computed exactly (symmetric eigenvalues of `L⁻¹J_bᵀK_dJ_bL⁻ᵀ`, `M = LLᵀ`);
/// for the per-step bound the safety layer uses, see `proofs-notes/safety.md`.
///
/// ```
/// use gic::control::sampled_stability_limit;
/// use gic::robot::SerialArm;
/// use nalgebra::{Matrix6, Vector6};
///
/// let q0 = Vector6::new(0.2, -0.5, 0.4, 0.6, -0.5, 0.2);
/// let kd = Matrix6::identity() * 50.0;
/// let with_armature = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
/// let h = sampled_stability_limit(&with_armature, &q0, &kd)?;
/// assert!((h - 2.07e-3).abs() < 0.01e-3); // 1 kHz is stable, 500 Hz is not
/// let bare = sampled_stability_limit(&SerialArm::ur5e(), &q0, &kd)?;
/// assert!(bare < 1.1e-5); // the bare link table needs a 100 kHz loop
/// # Ok::<(), gic::control::ControlError>(())
/// ```
///
/// # Errors
/// [`ControlError::NonFiniteInput`] for a non-finite `q`;
/// [`ControlError::BadGain`] (`K_d`) if `kd` is not finite, symmetric and
/// positive definite; [`ControlError::NonFiniteTorque`] if the mass matrix
/// is not positive definite numerically (a model with absurd parameters).
/// Returns `+∞` if `λ_max ≤ 0` (never for a positive definite `K_d`).
pub fn sampled_stability_limit(
    arm: &SerialArm<6>,
    q: &Vector6<f64>,
    kd: &Matrix6<f64>,
) -> Result<f64, ControlError> {
    if !all_finite6(q) {
        return Err(ControlError::NonFiniteInput);
    }
    let kd = crate::control::law::spd(kd, Gain::Kd)?;
    let m = arm.mass_matrix(q);
    let jb = arm.body_jacobian(q);
    let linv = lower_inverse(&m).ok_or(ControlError::NonFiniteTorque)?;
    let s = linv * jb.transpose() * kd * jb * linv.transpose();
    let s = (s + s.transpose()) * 0.5;
    let lmax = SymmetricEigen::new(s).eigenvalues.max();
    Ok(if lmax > 0.0 {
        2.0 / lmax
    } else {
        f64::INFINITY
    })
}

/// `L⁻¹` for `M = LLᵀ` (lower Cholesky factor), or `None` if `M` is not
/// numerically positive definite or has a non-finite entry.
pub(crate) fn lower_inverse(m: &Matrix6<f64>) -> Option<Matrix6<f64>> {
    if !m.iter().all(|x| x.is_finite()) {
        return None;
    }
    let l = nalgebra::Cholesky::new(*m)?.unpack();
    let linv = l.solve_lower_triangular(&Matrix6::identity())?;
    linv.iter().all(|x| x.is_finite()).then_some(linv)
}

/// `u = (Σᵢ λᵢ⁴)^{1/4} ≥ λ_max(M⁻¹J_bᵀK_dJ_b)`, from `L⁻¹` and the lower
/// Cholesky factor `L_k` of `K_d`: the eigenvalues are those of `YYᵀ`,
/// `Y = L⁻¹J_bᵀL_k`, and `u = ‖(YYᵀ)²‖_F^{1/2}`. Over-estimates by at most
/// `6^{1/4} ≈ 1.57`, and by under 2 % on the UR5e, where one or two modes
/// dominate (`proofs-notes/safety.md` §4).
pub(crate) fn damping_rate_bound(
    linv: &Matrix6<f64>,
    jb: &Matrix6<f64>,
    kd_factor: &Matrix6<f64>,
) -> f64 {
    let y = linv * (jb.transpose() * kd_factor);
    let g = y * y.transpose();
    libm::sqrt((g * g).norm())
}
