//! The realized stiffness at the goal and gain matching.
//!
//! `K_static` is the Hessian at `ε = 0` of `ε ↦ P(g_d exp(ε̂), g_d)`,
//! `ε = [δp; δψ]` a body-frame displacement at the goal (translation first):
//! `P(g_d exp(ε̂), g_d) = ½εᵀK_static ε + O(‖ε‖³)`. Because every potential
//! depends on `(g, g_d)` only through `g_d⁻¹g` (left-invariance), the
//! Hessian does not depend on `g_d`, so [`Potential::static_stiffness`]
//! takes no pose. The goal is a critical point (`f_G = 0` there), so the
//! Hessian is intrinsic there (any chart `ε ↦ g_d·(I + ε̂ + O(ε²))` gives the
//! same one), and it is also the Jacobian of the elastic wrench at the goal:
//! `f_G(g_d exp(ε̂), g_d) = K_static ε + O(‖ε‖²)`.
//!
//! Closed forms (derived in `proofs-notes/control.md` §10):
//!
//! - GIC-1: `K_static = blkdiag(K_p, tr(K_R)I − K_R)`. For `K_R = kI` the
//!   rotational stiffness is `2k`: at the paper's equal gains
//!   (`K_p = K_R = K_b = K_ψ = 100 I`) GIC-1 is twice as stiff in rotation
//!   at the goal as GIC-2 (200 vs 100 N·m/rad).
//! - GIC-2 and GIC-2*: `K_static = K_ξ` (`log(exp ε̂) = ε` for `‖δψ‖ < π`,
//!   so `P₂ = ½εᵀK_ξε` exactly along that curve).
//!
//! [`match_stiffness`] inverts these maps: GIC-2/GIC-2* realize every
//! symmetric positive definite `K*` (`K_ξ = K*`); GIC-1 only those with no
//! translation–rotation coupling whose rotational block's every eigenvalue
//! is below half its trace (`K_R = ½tr(K*_rr)I − K*_rr` positive definite).

use core::fmt;

use nalgebra::{Matrix3, Matrix6};

use super::law::Controller;
use super::potential::Potential;

/// Relative tolerance on asymmetry of `K*` and on GIC-1's coupling block:
/// entries up to `1e−12·max|K*ᵢⱼ|` count as rounding (the same tolerance
/// [`Controller::new`] applies to symmetry).
pub const STIFFNESS_TOLERANCE: f64 = 1e-12;

/// Why a desired stiffness `K*` cannot be realized.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StiffnessError {
    /// `K*` has a NaN or infinite entry.
    NonFinite,
    /// `K*` is not symmetric: `max|K* − K*ᵀ| / max|K*|` exceeds
    /// [`STIFFNESS_TOLERANCE`]. Carries that ratio.
    Asymmetric {
        /// `max|K*ᵢⱼ − K*ⱼᵢ| / max|K*ᵢⱼ|`.
        asymmetry: f64,
    },
    /// `K*` (symmetrised) is not positive definite (its Cholesky
    /// factorization fails): no potential has such a Hessian at a strict
    /// minimum.
    NotPositiveDefinite,
    /// GIC-1 only: `K*` couples translation and rotation
    /// (`max|K*_pr| / max|K*|` exceeds [`STIFFNESS_TOLERANCE`]), but GIC-1's
    /// `K_static` is block-diagonal for every gain. Use GIC-2/GIC-2*.
    Coupled {
        /// `max|K*_pr| / max|K*|`, `K*_pr` the upper-right 3×3 block.
        coupling: f64,
    },
    /// GIC-1 only: the rotational block `K*_rr` needs
    /// `K_R = ½tr(K*_rr)I − K*_rr`, which is not positive definite: an
    /// eigenvalue of `K*_rr` is not below half its trace (too anisotropic;
    /// decided by Cholesky of `K_R`, so at the boundary within rounding).
    /// Use GIC-2/GIC-2*.
    RotationUnrealizable {
        /// The largest eigenvalue of `K*_rr`.
        largest_eigenvalue: f64,
        /// `½tr(K*_rr)`, the bound it must stay below.
        half_trace: f64,
    },
}

impl fmt::Display for StiffnessError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NonFinite => write!(f, "desired stiffness K* has a NaN or infinite entry"),
            Self::Asymmetric { asymmetry } => write!(
                f,
                "desired stiffness K* is not symmetric (max|K* − K*ᵀ|/max|K*| = {asymmetry:e})"
            ),
            Self::NotPositiveDefinite => {
                write!(f, "desired stiffness K* is not positive definite")
            }
            Self::Coupled { coupling } => write!(
                f,
                "GIC-1 cannot realize K*: it couples translation and rotation (max|K*_pr|/max|K*| = {coupling:e}), GIC-1's stiffness is block-diagonal"
            ),
            Self::RotationUnrealizable {
                largest_eigenvalue,
                half_trace,
            } => write!(
                f,
                "GIC-1 cannot realize K*: K_R = ½tr(K*_rr)I − K*_rr is not positive definite (largest eigenvalue of K*_rr {largest_eigenvalue:e} is not below half its trace {half_trace:e})"
            ),
        }
    }
}

impl core::error::Error for StiffnessError {}

/// `½(K + Kᵀ)`, as `½K + ½Kᵀ` (no overflow for entries near `f64::MAX`;
/// bit-identical to `K` when `K` is symmetric, subnormal entries aside).
fn sym<const N: usize>(k: &nalgebra::SMatrix<f64, N, N>) -> nalgebra::SMatrix<f64, N, N> {
    k * 0.5 + k.transpose() * 0.5
}

fn blkdiag(a: &Matrix3<f64>, b: &Matrix3<f64>) -> Matrix6<f64> {
    let mut k = Matrix6::zeros();
    k.fixed_view_mut::<3, 3>(0, 0).copy_from(a);
    k.fixed_view_mut::<3, 3>(3, 3).copy_from(b);
    k
}

impl Potential {
    /// `K_static`, the Hessian of the potential at the goal in body
    /// coordinates: `P(g_d exp(ε̂), g_d) = ½εᵀK_static ε + O(‖ε‖³)`,
    /// `ε = [δp; δψ]` (translation first), for every `g_d` (left-invariance,
    /// so no pose argument).
    ///
    /// - GIC-1 ([`Potential::LieGroup`]): `blkdiag(K_p, tr(K_R)I − K_R)`;
    ///   `K_R = kI` gives rotational stiffness `2k`.
    /// - GIC-2, GIC-2*: `K_ξ`.
    ///
    /// Gains enter through their symmetric parts (the Hessian of a quadratic
    /// form is symmetric); for symmetric gains, as [`Controller::new`]
    /// guarantees, that is the gains themselves and the goal is a critical
    /// point, where `K_static` is also the Jacobian of [`Potential::force`]
    /// (all three forces). Tests:
    /// `control_stiffness::static_stiffness_is_the_finite_difference_hessian`,
    /// `control_stiffness::elastic_wrench_jacobian_at_the_goal_is_the_static_stiffness`.
    pub fn static_stiffness(&self) -> Matrix6<f64> {
        match self {
            Self::LieGroup { kp, kr } => {
                let kr = sym(kr);
                blkdiag(&sym(kp), &(Matrix3::identity() * kr.trace() - kr))
            }
            Self::LieAlgebra { k_xi } | Self::LieAlgebraExact { k_xi } => sym(k_xi),
        }
    }
}

impl Controller {
    /// [`Potential::static_stiffness`] of this controller's (symmetrised)
    /// potential: the tool's stiffness at the goal, body frame.
    pub fn static_stiffness(&self) -> Matrix6<f64> {
        self.potential().static_stiffness()
    }
}

/// Gains realizing one desired stiffness `K*` at the goal with each
/// controller: `static_stiffness()` of each equals `K*` (symmetrised).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MatchedGains {
    /// GIC-1: `K_p = K*_pp`, `K_R = ½tr(K*_rr)I − K*_rr`.
    pub gic1: Potential,
    /// GIC-2 as published: `K_ξ = K*`.
    pub gic2: Potential,
    /// GIC-2*: `K_ξ = K*`.
    pub gic2_exact: Potential,
}

/// Check `K*`: finite, symmetric to [`STIFFNESS_TOLERANCE`], positive
/// definite; returns it symmetrised.
fn checked(k_star: &Matrix6<f64>) -> Result<Matrix6<f64>, StiffnessError> {
    if !k_star.iter().all(|x| x.is_finite()) {
        return Err(StiffnessError::NonFinite);
    }
    let scale = k_star.amax();
    let asym = (k_star - k_star.transpose()).amax();
    if asym > STIFFNESS_TOLERANCE * scale {
        return Err(StiffnessError::Asymmetric {
            asymmetry: asym / scale,
        });
    }
    let k = sym(k_star);
    match nalgebra::Cholesky::new(k) {
        Some(_) => Ok(k),
        None => Err(StiffnessError::NotPositiveDefinite),
    }
}

/// The GIC-2 / GIC-2* gain for `K*`: `K_ξ = K*` (symmetrised), for every
/// finite, symmetric positive definite `K*`. Errors: `NonFinite`,
/// `Asymmetric`, `NotPositiveDefinite`.
pub fn match_lie_algebra(k_star: &Matrix6<f64>) -> Result<Matrix6<f64>, StiffnessError> {
    checked(k_star)
}

/// The GIC-1 gains `(K_p, K_R)` for `K*`: `K_p = K*_pp`,
/// `K_R = ½tr(K*_rr)I − K*_rr` (from `tr(K_R)I − K_R = K*_rr`, whose trace
/// gives `2tr(K_R) = tr(K*_rr)`).
///
/// Realizable exactly when `K*` is symmetric positive definite, its coupling
/// block `K*_pr` is zero (to [`STIFFNESS_TOLERANCE`] relative; it is then
/// dropped) and every eigenvalue `λᵢ` of `K*_rr` is below `½tr(K*_rr)`, i.e.
/// the eigenvalues satisfy the strict triangle inequalities
/// `λᵢ < λⱼ + λₖ` (`K*_rr = kI` is fine: `K_R = ½kI`). Errors, in this
/// order: `NonFinite`, `Asymmetric`, `NotPositiveDefinite`, `Coupled`,
/// `RotationUnrealizable`. The returned gains pass [`Controller::new`].
pub fn match_lie_group(
    k_star: &Matrix6<f64>,
) -> Result<(Matrix3<f64>, Matrix3<f64>), StiffnessError> {
    let k = checked(k_star)?;
    let coupling = k.fixed_view::<3, 3>(0, 3).amax();
    let scale = k.amax();
    if coupling > STIFFNESS_TOLERANCE * scale {
        return Err(StiffnessError::Coupled {
            coupling: coupling / scale,
        });
    }
    let kp: Matrix3<f64> = k.fixed_view::<3, 3>(0, 0).into_owned();
    let krr: Matrix3<f64> = k.fixed_view::<3, 3>(3, 3).into_owned();
    let half_trace = 0.5 * krr.trace();
    let kr = Matrix3::identity() * half_trace - krr;
    if nalgebra::Cholesky::new(kr).is_none() {
        return Err(StiffnessError::RotationUnrealizable {
            largest_eigenvalue: nalgebra::SymmetricEigen::new(krr).eigenvalues.max(),
            half_trace,
        });
    }
    // K_p is a principal block of a positive definite K*, so positive definite.
    Ok((kp, kr))
}

/// Gains for all three controllers realizing `K*` at the goal
/// ([`match_lie_group`] and [`match_lie_algebra`]); fails with
/// [`match_lie_group`]'s errors when GIC-1 cannot realize `K*` (GIC-2 alone:
/// [`match_lie_algebra`]). Test:
/// `control_stiffness::matched_gains_realize_the_desired_stiffness`.
pub fn match_stiffness(k_star: &Matrix6<f64>) -> Result<MatchedGains, StiffnessError> {
    let k_xi = match_lie_algebra(k_star)?;
    let (kp, kr) = match_lie_group(k_star)?;
    Ok(MatchedGains {
        gic1: Potential::lie_group(kp, kr),
        gic2: Potential::LieAlgebra { k_xi },
        gic2_exact: Potential::LieAlgebraExact { k_xi },
    })
}
