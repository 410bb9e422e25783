//! The sampled-loop damping bound mode by mode: instead of scaling all of
//! `K_d` by one `s` when the fastest mode is too fast for the period, only
//! the modes that are too fast are cut, each to the largest rate the
//! period allows; the others keep their full damping.
//!
//! Why: the fast modes of a serial arm are its light wrist rotations; the
//! tool's translation is a heavy mode whose rate `h·λ` is far below the
//! bound. One scale `s < 1` cuts the translational damping with the wrist's
//! and the tool then approaches an obstacle faster than the plain law
//! (measured in `tests/sim_contact.rs`: at 500 Hz 0.73 against 0.47 m/s
//! and a 1.30× peak force for GIC-2). Cut mode by mode, the translational
//! damping stays the plain law's.
//!
//! With `M = LLᵀ`, `K_d = L_kL_kᵀ` and `Y = L⁻¹J_bᵀL_k` (`N × 6`), the
//! non-zero rates `λᵢ` of `M⁻¹J_bᵀK_dJ_b` are the eigenvalues of the
//! `6 × 6` `S = YᵀY = L_kᵀ(J_bM⁻¹J_bᵀ)L_k = QΛQᵀ`. The applied task damping
//! is `K_d' = L_k Q diag(fᵢ) Qᵀ L_kᵀ`, `fᵢ = min(1, u_max/λᵢ)`: symmetric,
//! `0 ≤ K_d' ≤ K_d` (so `−e_VᵀK_d'e_V ≤ 0`, still a damper, and every
//! energy argument that holds for `sK_d` holds for it), and the rates of
//! `M⁻¹J_bᵀK_d'J_b` are `min(λᵢ, u_max)` (the eigenvalues of
//! `diag(f)^{1/2}Λdiag(f)^{1/2}`), so `h·λ_max ≤ h·u_max`: the same bound
//! as the scalar stage. Derivation: `proofs-notes/safety.md` §14.

// Triangular and Gram sums walk arrays in step; index loops say so.
#![allow(clippy::needless_range_loop)]
use nalgebra::{Matrix6, SMatrix, SymmetricEigen};

use super::sampled::{JointCholesky, KdFactor};

/// The share of the room left in the sampled-loop margin to which the modes
/// that are too fast are cut: a half, so that on a plant up to 2× lighter
/// than the model a cut mode's per-step factor `1 − hλ` stays `≥ 0` (no
/// alternation at the sampling rate, the chatter `proofs-notes/safety.md`
/// §14 measures) while the slow modes keep all their damping.
pub const MODAL_TARGET_SHARE: f64 = 0.5;

/// The task damping of one step, cut mode by mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Modal {
    /// `K_d'` (body frame; N·s/m, N·m·s/rad).
    pub kd: Matrix6<f64>,
    /// The smallest `fᵢ` (1: nothing cut).
    pub smallest: f64,
    /// `λ_max` of `M⁻¹J_bᵀK_d'J_b` (1/s).
    pub rate: f64,
}

/// `L_k` as a matrix.
fn factor(kd_factor: &KdFactor) -> Matrix6<f64> {
    match kd_factor {
        KdFactor::Diagonal(d) => Matrix6::from_diagonal(d),
        KdFactor::Full(lk) => *lk,
    }
}

/// `K_d'` for the rate bound `u_max` (1/s, > 0), or `None` if the eigen
/// decomposition is not finite (then the caller keeps its scalar bound).
pub(crate) fn cut<const N: usize>(
    chol: &JointCholesky<N>,
    jb: &SMatrix<f64, 6, N>,
    kd: &Matrix6<f64>,
    kd_factor: &KdFactor,
    u_max: f64,
) -> Option<Modal> {
    let lk = factor(kd_factor);
    // Y = L⁻¹ J_bᵀ L_k, row-major N × 6.
    let p = jb.transpose() * lk;
    let mut x = [[0.0f64; 6]; N];
    for i in 0..N {
        for j in 0..6 {
            x[i][j] = p[(i, j)];
        }
    }
    let y = chol.solve_lower(&x);
    let s = Matrix6::from_fn(|a, b| {
        let mut acc = 0.0;
        for i in 0..N {
            acc += y[i][a] * y[i][b];
        }
        acc
    });
    let eig = SymmetricEigen::new(s);
    if !eig.eigenvalues.iter().all(|l| l.is_finite()) {
        return None;
    }
    let mut smallest: f64 = 1.0;
    let mut rate: f64 = 0.0;
    // K_d' = K_d − L_k Q diag(1 − f) Qᵀ L_kᵀ over the cut modes only, so an
    // uncut mode keeps K_d's own entries.
    let mut cut = Matrix6::<f64>::zeros();
    for i in 0..6 {
        let lambda = eig.eigenvalues[i].max(0.0);
        if lambda > u_max {
            let f = u_max / lambda;
            smallest = smallest.min(f);
            let w = lk * eig.eigenvectors.column(i);
            cut += (w * w.transpose()) * (1.0 - f);
            rate = rate.max(u_max);
        } else {
            rate = rate.max(lambda);
        }
    }
    if smallest == 1.0 {
        return Some(Modal {
            kd: *kd,
            smallest,
            rate,
        });
    }
    let kd_cut = kd - cut;
    Some(Modal {
        kd: (kd_cut + kd_cut.transpose()) * 0.5,
        smallest,
        rate,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::{JointTrig, SerialArm};
    use nalgebra::Vector6;

    /// The cut rates are `min(λᵢ, u_max)` (against an independent
    /// generalized eigen solve of `(J_bᵀK_d'J_b, M)` through `M⁻¹`), `K_d'`
    /// is symmetric positive semidefinite and below `K_d`, and the modes
    /// below the bound keep their damping.
    #[test]
    fn cut_keeps_slow_modes_and_caps_fast_ones() {
        let arm = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
        let q = Vector6::new(0.2, -0.5, 0.4, 0.6, -0.5, 0.2);
        let trig = JointTrig::new(&q);
        let (_, jb) = arm.kinematics_at(&trig);
        let m = arm.mass_matrix_at(&trig);
        let chol = JointCholesky::new(&m).unwrap();
        let kd = Matrix6::from_diagonal(&Vector6::new(50.0, 40.0, 60.0, 50.0, 30.0, 45.0));
        let kf = KdFactor::new(&kd).unwrap();
        // Independent of `cut`: nalgebra's Cholesky of the whole M and the
        // eigenvalues of L⁻¹(J_bᵀKJ_b)L⁻ᵀ (6 × 6 joint space).
        let li = nalgebra::Cholesky::new(m)
            .unwrap()
            .l()
            .try_inverse()
            .unwrap();
        let rates = |k: &Matrix6<f64>| {
            let a = li * jb.transpose() * k * jb * li.transpose();
            let mut e: [f64; 6] = SymmetricEigen::new((a + a.transpose()) * 0.5)
                .eigenvalues
                .into();
            e.sort_by(|a, b| a.partial_cmp(b).unwrap());
            e
        };
        let full = rates(&kd);
        let u_max = 0.5 * full[5];
        let c = cut(&chol, &jb, &kd, &kf, u_max).unwrap();
        let after = rates(&c.kd);
        for i in 0..6 {
            let want = full[i].min(u_max);
            assert!(
                (after[i] - want).abs() <= 1e-9 * full[5],
                "{} {want}",
                after[i]
            );
        }
        assert!((c.rate - u_max).abs() <= 1e-12 * u_max);
        assert!(c.smallest > 0.0 && c.smallest < 1.0);
        let d = kd - c.kd;
        let sym = SymmetricEigen::new(d).eigenvalues;
        assert!(sym.min() >= -1e-9 * 60.0, "K_d − K_d' ≥ 0: {sym}");
        assert!(SymmetricEigen::new(c.kd).eigenvalues.min() >= -1e-9 * 60.0);
        // A bound above every rate cuts nothing, bit for bit.
        let none = cut(&chol, &jb, &kd, &kf, 2.0 * full[5]).unwrap();
        assert_eq!(none.kd, kd);
        assert_eq!(none.smallest, 1.0);
    }
}
