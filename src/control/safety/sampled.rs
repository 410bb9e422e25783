//! The sampled loop: under a zero-order hold of period `h`, a joint-space
//! damping `D` on inertia `M` is stable only if `h·λ_max(M⁻¹D) < 2`
//! (`< 1` with a one-sample delay). Derivation: `proofs-notes/safety.md` §4.

// Triangular recursions walk several arrays in step; index loops say so.
#![allow(clippy::needless_range_loop)]

use nalgebra::{Matrix6, SMatrix, SVector, SymmetricEigen, Vector6};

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
/// use gic::nalgebra::{Matrix6, Vector6};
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
///
/// For a redundant arm (`N > 6`) the non-zero eigenvalues are computed as
/// those of the 6 × 6 `L_kᵀ(J_bM⁻¹J_bᵀ)L_k` (`K_d = L_kL_kᵀ`), which has
/// the same non-zero spectrum.
pub fn sampled_stability_limit<const N: usize>(
    arm: &SerialArm<N>,
    q: &SVector<f64, N>,
    kd: &Matrix6<f64>,
) -> Result<f64, ControlError> {
    if let Some(e) = crate::control::error::non_finite(q, crate::control::ControlInput::Position) {
        return Err(e);
    }
    let kd = crate::control::law::spd(kd, Gain::Kd)?;
    let m = arm.mass_matrix(q);
    let jb = arm.body_jacobian(q);
    let chol = JointCholesky::new(&m).ok_or(ControlError::NonFiniteTorque)?;
    let s: Matrix6<f64> = if N == 6 {
        let linv = chol.lower_inverse();
        let s = linv * jb.transpose() * kd * jb * linv.transpose();
        Matrix6::from_fn(|i, j| s[(i, j)])
    } else {
        let mchol = nalgebra::Cholesky::new(m).ok_or(ControlError::NonFiniteTorque)?;
        let a = jb * mchol.solve(&jb.transpose());
        let lk = nalgebra::Cholesky::new(kd)
            .ok_or(ControlError::BadGain {
                gain: Gain::Kd,
                defect: crate::control::GainDefect::NotPositive {
                    lambda_min: crate::control::error::lambda_min(&kd),
                    semidefinite: false,
                },
            })?
            .unpack();
        lk.transpose() * a * lk
    };
    let s = (s + s.transpose()) * 0.5;
    let lmax = SymmetricEigen::new(s).eigenvalues.max();
    Ok(if lmax > 0.0 {
        2.0 / lmax
    } else {
        f64::INFINITY
    })
}

/// The lower Cholesky factor `L` of `M = LLᵀ` (`N × N`), row-major, with the
/// reciprocals of its diagonal. Fixed trip counts, no allocation.
#[derive(Debug, Clone, Copy)]
pub(crate) struct JointCholesky<const N: usize> {
    l: [[f64; N]; N],
    inv_diag: [f64; N],
}

impl<const N: usize> JointCholesky<N> {
    /// `None` if `M` is not numerically positive definite or has a
    /// non-finite entry.
    // Inlined: the 0.3 kB factor is then built in place, not copied out.
    #[inline(always)]
    pub(crate) fn new(m: &SMatrix<f64, N, N>) -> Option<Self> {
        let mut l = [[0.0f64; N]; N];
        let mut inv_diag = [0.0f64; N];
        for j in 0..N {
            let mut d = m[(j, j)];
            for k in 0..j {
                d -= l[j][k] * l[j][k];
            }
            // Also refuses NaN.
            if !(d > 0.0 && d.is_finite()) {
                return None;
            }
            let ljj = libm::sqrt(d);
            l[j][j] = ljj;
            inv_diag[j] = 1.0 / ljj;
            for i in (j + 1)..N {
                let mut x = m[(i, j)];
                for k in 0..j {
                    x -= l[i][k] * l[j][k];
                }
                if !x.is_finite() {
                    return None;
                }
                l[i][j] = x * inv_diag[j];
            }
        }
        Some(Self { l, inv_diag })
    }

    /// `Y = L⁻¹X` by forward substitution (`X` is `N × K`, row-major). Each
    /// entry accumulates over `k` in increasing order, as a column-by-column
    /// substitution does; the `K` columns of a row advance together, so the
    /// inner loop runs over contiguous memory.
    pub(crate) fn solve_lower<const K: usize>(&self, x: &[[f64; K]; N]) -> [[f64; K]; N] {
        let mut y = [[0.0f64; K]; N];
        for i in 0..N {
            let mut acc = x[i];
            for k in 0..i {
                let lik = self.l[i][k];
                let yk = y[k];
                for j in 0..K {
                    acc[j] -= lik * yk[j];
                }
            }
            let d = self.inv_diag[i];
            for j in 0..K {
                y[i][j] = acc[j] * d;
            }
        }
        y
    }

    /// `diag M⁻¹`: `(M⁻¹)ᵢᵢ = ‖L⁻¹eᵢ‖²`, each entry [`Self::inverse_diagonal`].
    /// (A substitution on the identity gives the same bits, since the
    /// structural zeros of `L⁻¹` add and subtract exact zeros, in more than
    /// twice the operations.)
    pub(crate) fn inverse_diagonals(&self) -> SVector<f64, N> {
        SVector::<f64, N>::from_fn(|i, _| self.inverse_diagonal(i))
    }

    /// `(M⁻¹)ᵢᵢ = ‖L⁻¹eᵢ‖²`.
    pub(crate) fn inverse_diagonal(&self, i: usize) -> f64 {
        let mut z = [0.0f64; N];
        z[i] = self.inv_diag[i];
        let mut sum = z[i] * z[i];
        for k in (i + 1)..N {
            let mut acc = 0.0;
            for j in i..k {
                acc -= self.l[k][j] * z[j];
            }
            z[k] = acc * self.inv_diag[k];
            sum += z[k] * z[k];
        }
        sum
    }

    /// `L⁻¹` as a matrix (for [`sampled_stability_limit`]).
    fn lower_inverse(&self) -> SMatrix<f64, N, N> {
        let mut id = [[0.0f64; N]; N];
        for i in 0..N {
            id[i][i] = 1.0;
        }
        let x = self.solve_lower(&id);
        SMatrix::<f64, N, N>::from_fn(|i, j| x[i][j])
    }
}

/// `u = (Σᵢ λᵢ⁴)^{1/4} ≥ λ_max(M⁻¹J_bᵀK_dJ_b)`, from `M = LLᵀ` and the
/// factor `L_k` of `K_d`: the eigenvalues are those of `G = YYᵀ`,
/// `Y = L⁻¹J_bᵀL_k`, and `Σλᵢ⁴ = ‖G²‖²_F = Σᵢⱼ(gᵢ·gⱼ)²` over the rows `gᵢ`
/// of the symmetric `G`. Over-estimates by at most `6^{1/4} ≈ 1.57`, and by
/// under 2 % on the UR5e, where one or two modes dominate
/// (`proofs-notes/safety.md` §4).
///
/// For `N > 6` the same with `N × N` `G` (the rows `gᵢ` run over joints).
pub(crate) fn damping_rate_bound<const N: usize>(
    chol: &JointCholesky<N>,
    jb: &SMatrix<f64, 6, N>,
    kd_factor: &KdFactor,
) -> f64 {
    // X = J_bᵀ L_k, row-major.
    let mut x = [[0.0f64; 6]; N];
    match kd_factor {
        KdFactor::Diagonal(d) => {
            for i in 0..N {
                for j in 0..6 {
                    x[i][j] = jb[(j, i)] * d[j];
                }
            }
        }
        KdFactor::Full(lk) => {
            let p = jb.transpose() * lk;
            for i in 0..N {
                for j in 0..6 {
                    x[i][j] = p[(i, j)];
                }
            }
        }
    }
    let y = chol.solve_lower(&x);
    // G = YYᵀ (symmetric), then Σᵢⱼ (gᵢ·gⱼ)².
    let mut g = [[0.0f64; N]; N];
    for i in 0..N {
        for j in 0..=i {
            let mut acc = 0.0;
            for k in 0..6 {
                acc += y[i][k] * y[j][k];
            }
            g[i][j] = acc;
            g[j][i] = acc;
        }
    }
    let mut sum = 0.0;
    for i in 0..N {
        for j in 0..=i {
            let mut acc = 0.0;
            for k in 0..N {
                acc += g[i][k] * g[j][k];
            }
            sum += if i == j { acc * acc } else { 2.0 * acc * acc };
        }
    }
    libm::sqrt(libm::sqrt(sum))
}

/// The factor `L_k` of `K_d = L_kL_kᵀ`: a diagonal `√K_d` when `K_d` is
/// diagonal (the usual case, and cheaper), else the lower Cholesky factor.
#[derive(Debug, Clone, Copy, PartialEq)]
// One per controller, never moved on the step path: size is irrelevant.
#[allow(clippy::large_enum_variant)]
pub(crate) enum KdFactor {
    /// `√diag(K_d)`.
    Diagonal(Vector6<f64>),
    /// Lower Cholesky factor.
    Full(Matrix6<f64>),
}

impl KdFactor {
    /// `None` if `kd` is not numerically positive definite.
    pub(crate) fn new(kd: &Matrix6<f64>) -> Option<Self> {
        let off_diagonal_zero = (0..6).all(|i| (0..6).all(|j| i == j || kd[(i, j)] == 0.0));
        if off_diagonal_zero {
            let d = kd.diagonal();
            if d.iter().all(|x| *x > 0.0 && x.is_finite()) {
                return Some(Self::Diagonal(d.map(libm::sqrt)));
            }
            return None;
        }
        Some(Self::Full(nalgebra::Cholesky::new(*kd)?.unpack()))
    }
}
