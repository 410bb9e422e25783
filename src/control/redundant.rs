//! Redundant arms (`N > 6`): the dynamically consistent inverse
//! `J̄ = M⁻¹J_bᵀ(J_bM⁻¹J_bᵀ)⁻¹` (REFERENCE §8), the null-space torque
//! `(I − J_bᵀJ̄ᵀ)τ₀` of a posture task `τ₀ = −K_n(q − q_n) − D_n q̇`, and the
//! terms of the extended Lyapunov function. Derivations:
//! `proofs-notes/control.md` §12.
//!
//! Everything is fixed-size (`SMatrix`), so nothing allocates: one Cholesky
//! of `M` (`N × N`) and one of `Λ⁻¹ = J_bM⁻¹J_bᵀ` (6 × 6) per step. `J̄` is
//! never formed: `J̄ x = (M⁻¹J_bᵀ)(Λ x)` and `J̄ᵀ y = Λ(M⁻¹J_bᵀ)ᵀ y`.

use nalgebra::{Cholesky, Matrix6, SMatrix, SVector, Vector6};

use super::error::{
    lambda_min, non_finite, symmetrised, ControlError, ControlInput, Gain, GainDefect,
};
use crate::robot::{JointTrig, SerialArm};

/// Default null-space damping of [`Controller`](super::Controller) (N·m·s/rad):
/// the plain methods apply the posture [`Posture::damping`]`(d·I)` with this
/// `d`, i.e. damping only, no posture stiffness.
///
/// Why 1 N·m·s/rad: it removes the self-motion that the task leaves
/// undamped (without it a redundant arm drifts along its self-motion
/// manifold), on a time scale `I/d` of 0.1–1 s for the joint inertias of
/// 7-joint arms (0.1–1 kg·m² with armature), and it costs nothing in the
/// sampled loop: at 1 kHz `h·d/I_min ≤ 1e−3/0.1 = 0.01`, far inside the
/// margin of 1 (`proofs-notes/safety.md` §4). For `N = 6` the null space
/// is empty and the value is not used.
pub const DEFAULT_NULL_SPACE_DAMPING: f64 = 1.0;

/// A posture task for the null space of a redundant arm: `q_n` (rad), the
/// stiffness `K_n` (N·m/rad) and the damping `D_n` (N·m·s/rad), giving the
/// joint torque `τ₀ = −K_n(q − q_n) − D_n q̇`, applied through the projector
/// `I − J_bᵀJ̄ᵀ` so that it does not reach the task
/// (`J_bM⁻¹(I − J_bᵀJ̄ᵀ) = 0`). Ignored for `N = 6` (the null space is
/// empty).
///
/// ```
/// use gic::control::Posture;
/// use gic::nalgebra::{SMatrix, SVector};
///
/// let k = SMatrix::<f64, 7, 7>::identity() * 10.0;
/// let d = SMatrix::<f64, 7, 7>::identity() * 2.0;
/// let p = Posture::new(SVector::<f64, 7>::zeros(), k, d)?;
/// assert_eq!(p.k_n()[(0, 0)], 10.0);
/// assert!(Posture::new(SVector::<f64, 7>::zeros(), -k, d).is_err());
/// assert_eq!(Posture::damping(d).k_n(), &SMatrix::<f64, 7, 7>::zeros());
/// # Ok::<(), gic::control::ControlError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Posture<const N: usize> {
    q_n: SVector<f64, N>,
    k_n: SMatrix<f64, N, N>,
    d_n: SMatrix<f64, N, N>,
}

impl<const N: usize> Posture<N> {
    /// A checked posture task.
    ///
    /// # Errors
    /// [`ControlError::BadGain`] naming the field: [`Gain::Qn`] for a
    /// non-finite `q_n`; [`Gain::Kn`], [`Gain::Dn`] unless the matrix is
    /// finite, symmetric (to `1e−12` relative; it is then symmetrised) and
    /// positive semidefinite to rounding (`K + 1e−12·max|K|·I` has a
    /// Cholesky factor, so no eigenvalue is below about `−1e−12·max|K|`;
    /// zero is allowed: no stiffness, or no damping).
    pub fn new(
        q_n: SVector<f64, N>,
        k_n: SMatrix<f64, N, N>,
        d_n: SMatrix<f64, N, N>,
    ) -> Result<Self, ControlError> {
        if let Some(i) = q_n.iter().position(|x| !x.is_finite()) {
            return Err(ControlError::BadGain {
                gain: Gain::Qn,
                defect: GainDefect::NonFinite {
                    row: i,
                    col: 0,
                    value: q_n[i],
                },
            });
        }
        Ok(Self {
            q_n,
            k_n: psd(&k_n, Gain::Kn)?,
            d_n: psd(&d_n, Gain::Dn)?,
        })
    }

    /// Damping only: `τ₀ = −D_n q̇` (`K_n = 0`, `q_n` irrelevant). `D_n` is
    /// taken as given; use [`Posture::new`] to check it.
    pub fn damping(d_n: SMatrix<f64, N, N>) -> Self {
        Self {
            q_n: SVector::zeros(),
            k_n: SMatrix::zeros(),
            d_n,
        }
    }

    /// The posture `q_n` (rad).
    pub fn q_n(&self) -> &SVector<f64, N> {
        &self.q_n
    }

    /// The stiffness `K_n` (N·m/rad).
    pub fn k_n(&self) -> &SMatrix<f64, N, N> {
        &self.k_n
    }

    /// The damping `D_n` (N·m·s/rad).
    pub fn d_n(&self) -> &SMatrix<f64, N, N> {
        &self.d_n
    }

    /// `τ₀ = −K_n(q − q_n) − D_n q̇` (N·m).
    pub fn torque(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        -(self.k_n * (q - self.q_n)) - self.d_n * qd
    }

    /// `½(q − q_n)ᵀK_n(q − q_n)` (J).
    pub fn energy(&self, q: &SVector<f64, N>) -> f64 {
        let e = q - self.q_n;
        0.5 * e.dot(&(self.k_n * e))
    }
}

/// Finite, symmetric to rounding, positive semidefinite; symmetrised.
fn psd<const N: usize>(
    k: &SMatrix<f64, N, N>,
    gain: Gain,
) -> Result<SMatrix<f64, N, N>, ControlError> {
    let sym = symmetrised(k, gain)?;
    let scale = k.amax();
    if scale == 0.0 {
        return Ok(sym);
    }
    // Semidefinite to rounding: K + 1e−12·max|K|·I must factor.
    let shifted = sym + SMatrix::<f64, N, N>::identity() * (1e-12 * scale);
    match Cholesky::new(shifted) {
        Some(_) => Ok(sym),
        None => Err(ControlError::BadGain {
            gain,
            defect: GainDefect::NotPositive {
                lambda_min: lambda_min(&sym),
                semidefinite: true,
            },
        }),
    }
}

/// The joint-space pieces of the dynamically consistent inverse at one `q`,
/// from the Cholesky factor `M = L Lᵀ`: `X = L⁻¹J_bᵀ` (one forward
/// substitution with six right-hand sides), so that `Λ⁻¹ = J_bM⁻¹J_bᵀ =
/// XᵀX` and `M⁻¹J_bᵀ y = L⁻ᵀ(X y)` (one back substitution per vector: the
/// step needs two or three such vectors, cheaper than forming `M⁻¹J_bᵀ`).
pub(crate) struct Consistent<const N: usize> {
    /// `L`, lower triangular, `M = L Lᵀ`.
    l: SMatrix<f64, N, N>,
    /// `1 / L_ii` (the substitutions multiply rather than divide).
    inv_diag: SVector<f64, N>,
    /// `X = L⁻¹J_bᵀ` (`N × 6`).
    x: SMatrix<f64, N, 6>,
    /// `L_Λ`, the Cholesky factor of `J_bM⁻¹J_bᵀ` (lower triangle), and its
    /// `1 / L_ii`: the same in-place factorisation as `M`'s, so the three
    /// `Λ` solves per step multiply by reciprocals rather than divide.
    lambda_l: Matrix6<f64>,
    lambda_inv_diag: Vector6<f64>,
    /// Whether `J_bM⁻¹J_bᵀ` factored (positive definite to rounding).
    factored: bool,
    /// `√det(J_bM⁻¹J_bᵀ)`, the product of the mass-weighted Jacobian's
    /// singular values (0 when the factorisation failed).
    pub(crate) det: f64,
    /// `√det(A)/(tr A/6)³`, `A = J_bM⁻¹J_bᵀ` (0 when the factorisation failed).
    pub(crate) conditioning: f64,
}

impl<const N: usize> Consistent<N> {
    /// From `M` and `J_b`; `None` if `M` is not positive definite.
    // Inlined into its one caller per step: the struct is ~1 kB.
    #[inline(always)]
    pub(crate) fn new(m: &SMatrix<f64, N, N>, jb: &SMatrix<f64, 6, N>) -> Option<Self> {
        let mut l = *m;
        if !cholesky_in_place(&mut l) {
            return None;
        }
        let inv_diag = SVector::<f64, N>::from_fn(|i, _| 1.0 / l[(i, i)]);
        let mut x = jb.transpose();
        for c in 0..6 {
            forward_substitute(&l, &inv_diag, &mut x, c);
        }
        let mut lambda_l: Matrix6<f64> = x.tr_mul(&x);
        let trace = lambda_l.trace();
        let factored = cholesky_in_place(&mut lambda_l);
        let (det, conditioning, lambda_inv_diag) = if factored {
            let det = lambda_l.diagonal().product();
            let f = trace / 6.0;
            let inv = Vector6::from_fn(|i, _| 1.0 / lambda_l[(i, i)]);
            (det, det / (f * f * f), inv)
        } else {
            (0.0, 0.0, Vector6::zeros())
        };
        Some(Self {
            l,
            inv_diag,
            x,
            lambda_l,
            lambda_inv_diag,
            factored,
            det,
            conditioning,
        })
    }

    /// Whether `Λ⁻¹` factored (positive definite to rounding).
    pub(crate) fn is_factored(&self) -> bool {
        self.factored
    }

    /// `Λ x = (J_bM⁻¹J_bᵀ)⁻¹ x`; zero if not factored (callers check first).
    pub(crate) fn lambda(&self, x: &Vector6<f64>) -> Vector6<f64> {
        if !self.factored {
            return Vector6::zeros();
        }
        let mut v = *x;
        forward_substitute(&self.lambda_l, &self.lambda_inv_diag, &mut v, 0);
        back_substitute(&self.lambda_l, &self.lambda_inv_diag, &mut v);
        v
    }

    /// `(Λ a, Λ b)` in one pass: the two solves are independent, so
    /// interleaved they share the latency of one dependency chain (each
    /// column's arithmetic, hence its bits, is that of [`Self::lambda`]).
    pub(crate) fn lambda_pair(
        &self,
        a: &Vector6<f64>,
        b: &Vector6<f64>,
    ) -> (Vector6<f64>, Vector6<f64>) {
        if !self.factored {
            return (Vector6::zeros(), Vector6::zeros());
        }
        let mut v = SMatrix::<f64, 6, 2>::from_columns(&[*a, *b]);
        forward_substitute_all(&self.lambda_l, &self.lambda_inv_diag, &mut v);
        back_substitute_all(&self.lambda_l, &self.lambda_inv_diag, &mut v);
        (v.column(0).into_owned(), v.column(1).into_owned())
    }

    /// `M⁻¹J_bᵀ y = L⁻ᵀ(X y)`.
    pub(crate) fn minv_jt(&self, y: &Vector6<f64>) -> SVector<f64, N> {
        let mut v = self.x * y;
        back_substitute(&self.l, &self.inv_diag, &mut v);
        v
    }

    /// `(M⁻¹J_bᵀ)ᵀ τ = Xᵀ(L⁻¹τ)`.
    pub(crate) fn minv_jt_tr(&self, tau: &SVector<f64, N>) -> Vector6<f64> {
        let mut v = SMatrix::<f64, N, 1>::from_column_slice(tau.as_slice());
        forward_substitute(&self.l, &self.inv_diag, &mut v, 0);
        self.x.tr_mul(&v)
    }

    /// `J̄ x = M⁻¹J_bᵀ Λ x`.
    pub(crate) fn jbar(&self, x: &Vector6<f64>) -> SVector<f64, N> {
        self.minv_jt(&self.lambda(x))
    }

    /// `J̄` as a matrix (`N × 6`), for analysis.
    fn jbar_matrix(&self) -> SMatrix<f64, N, 6> {
        SMatrix::<f64, N, 6>::from_columns(&core::array::from_fn::<_, 6, _>(|k| {
            self.jbar(&Vector6::ith(k, 1.0))
        }))
    }

    /// `(I − J_bᵀJ̄ᵀ) τ₀ = τ₀ − J_bᵀ Λ (M⁻¹J_bᵀ)ᵀ τ₀`, the null-space torque.
    pub(crate) fn project_torque(
        &self,
        jb: &SMatrix<f64, 6, N>,
        tau0: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        tau0 - jb.tr_mul(&self.lambda(&self.minv_jt_tr(tau0)))
    }

    /// `ν = (I − J̄J_b) q̇ = q̇ − J̄ V`, `V = J_b q̇`: the self-motion part of
    /// the joint velocity.
    pub(crate) fn self_motion(
        &self,
        jb: &SMatrix<f64, 6, N>,
        qd: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        qd - self.jbar(&(jb * qd))
    }
}

/// `M = L Lᵀ` in place: the lower triangle of `a` becomes `L` (the strict
/// upper triangle is left as it was and never read). `false` if a pivot is
/// not positive (or NaN): `M` is not positive definite to rounding.
fn cholesky_in_place<const N: usize>(a: &mut SMatrix<f64, N, N>) -> bool {
    for j in 0..N {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= a[(j, k)] * a[(j, k)];
        }
        // Also refuses a NaN pivot.
        if d.partial_cmp(&0.0) != Some(core::cmp::Ordering::Greater) {
            return false;
        }
        let d = libm::sqrt(d);
        a[(j, j)] = d;
        let inv = 1.0 / d;
        for i in (j + 1)..N {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = s * inv;
        }
    }
    true
}

/// Column `c` of `b` ← `L⁻¹ b_c` (forward substitution; `inv_diag` holds
/// `1 / L_ii`).
#[inline(always)]
fn forward_substitute<const N: usize, const C: usize>(
    l: &SMatrix<f64, N, N>,
    inv_diag: &SVector<f64, N>,
    b: &mut SMatrix<f64, N, C>,
    c: usize,
) {
    for i in 0..N {
        let mut s = b[(i, c)];
        for k in 0..i {
            s -= l[(i, k)] * b[(k, c)];
        }
        b[(i, c)] = s * inv_diag[i];
    }
}

/// Both columns of `b` ← `L⁻¹ b_c`, interleaved.
#[inline(always)]
fn forward_substitute_all<const N: usize>(
    l: &SMatrix<f64, N, N>,
    inv_diag: &SVector<f64, N>,
    b: &mut SMatrix<f64, N, 2>,
) {
    for i in 0..N {
        for c in 0..2 {
            let mut s = b[(i, c)];
            for k in 0..i {
                s -= l[(i, k)] * b[(k, c)];
            }
            b[(i, c)] = s * inv_diag[i];
        }
    }
}

/// Both columns of `b` ← `L⁻ᵀ b_c`, interleaved.
#[inline(always)]
fn back_substitute_all<const N: usize>(
    l: &SMatrix<f64, N, N>,
    inv_diag: &SVector<f64, N>,
    b: &mut SMatrix<f64, N, 2>,
) {
    for i in (0..N).rev() {
        for c in 0..2 {
            let mut s = b[(i, c)];
            for k in (i + 1)..N {
                s -= l[(k, i)] * b[(k, c)];
            }
            b[(i, c)] = s * inv_diag[i];
        }
    }
}

/// `v ← L⁻ᵀ v` (back substitution with `Lᵀ`).
#[inline(always)]
fn back_substitute<const N: usize>(
    l: &SMatrix<f64, N, N>,
    inv_diag: &SVector<f64, N>,
    v: &mut SVector<f64, N>,
) {
    for i in (0..N).rev() {
        let mut s = v[i];
        for k in (i + 1)..N {
            s -= l[(k, i)] * v[k];
        }
        v[i] = s * inv_diag[i];
    }
}

/// `J̄ = M⁻¹J_bᵀ(J_bM⁻¹J_bᵀ)⁻¹` (`N × 6`) at `q`, the dynamically
/// consistent inverse of the body Jacobian (REFERENCE §8): `J_b J̄ = I₆`,
/// and `J̄` is the `M`-weighted pseudo-inverse (the `q̇` of least kinetic
/// energy among those with `J_b q̇ = V`). For `N = 6` it is `J_b⁻¹`. For
/// analysis and tests; the control step never forms it.
///
/// ```
/// use gic::control::dynamically_consistent_inverse;
/// use gic::robot::SerialArm;
/// use gic::nalgebra::{Matrix6, Vector6};
///
/// let arm = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
/// let q = Vector6::new(0.2, -0.5, 0.4, 0.6, -0.5, 0.2);
/// let jbar = dynamically_consistent_inverse(&arm, &q)?;
/// assert!((arm.body_jacobian(&q) * jbar - Matrix6::identity()).amax() < 1e-12);
/// # Ok::<(), gic::control::ControlError>(())
/// ```
///
/// # Errors
/// [`ControlError::NonFiniteInput`] for a non-finite `q`;
/// [`ControlError::NonFiniteTorque`] if `M` is not positive definite
/// numerically; [`ControlError::IllConditionedJacobian`] (threshold 0) if
/// `J_bM⁻¹J_bᵀ` is not.
pub fn dynamically_consistent_inverse<const N: usize>(
    arm: &SerialArm<N>,
    q: &SVector<f64, N>,
) -> Result<SMatrix<f64, N, 6>, ControlError> {
    if let Some(e) = non_finite(q, ControlInput::Position) {
        return Err(e);
    }
    let trig = JointTrig::new(q);
    let (_, jb) = arm.kinematics_at(&trig);
    let c =
        Consistent::new(&arm.mass_matrix_at(&trig), &jb).ok_or(ControlError::NonFiniteTorque)?;
    match c.factored {
        true => Ok(c.jbar_matrix()),
        false => Err(ControlError::IllConditionedJacobian {
            conditioning: c.conditioning,
            det: c.det,
            threshold: 0.0,
        }),
    }
}
