//! A 6×6 LU factorisation with partial pivoting, written out for the fixed
//! size: the control step factors `J_b` once and solves twice, and the
//! generic factorisation cost several times more than the rest of the
//! linear algebra in the step. The loops have fixed trip counts.

// Row and column indices mirror the textbook elimination; iterators would hide it.
#![allow(clippy::needless_range_loop)]

#[cfg(test)]
use nalgebra::Matrix6;
use nalgebra::{SMatrix, SVector, Vector6};

/// `P J = L U`, `L` unit lower triangular (stored below the diagonal), `U`
/// upper triangular (on and above it), rows kept in pivot order. The
/// reciprocals of `U`'s diagonal are kept so that each solve multiplies
/// instead of dividing (six divisions on the critical path of every solve).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Lu6 {
    a: [[f64; 6]; 6],
    inv_diag: [f64; 6],
    perm: [usize; 6],
    det: f64,
}

impl Lu6 {
    /// From the first six columns of `m` (all of them for the square `J_b`
    /// of a 6-joint arm; the control step calls it only with `N = 6`).
    pub(crate) fn new<const N: usize>(m: &SMatrix<f64, 6, N>) -> Self {
        let mut lu = Self {
            a: [[0.0; 6]; 6],
            inv_diag: [0.0; 6],
            perm: [0, 1, 2, 3, 4, 5],
            det: 1.0,
        };
        for i in 0..6 {
            for j in 0..6 {
                lu.a[i][j] = m[(i, j)];
            }
        }
        // One call per column, so every inner loop has a constant trip count.
        lu.eliminate::<0>();
        lu.eliminate::<1>();
        lu.eliminate::<2>();
        lu.eliminate::<3>();
        lu.eliminate::<4>();
        lu.eliminate::<5>();
        lu
    }

    /// Column `K`: pick the pivot, swap it up, and eliminate below it.
    #[inline(always)]
    fn eliminate<const K: usize>(&mut self) {
        let a = &mut self.a;
        let mut p = K;
        let mut best = a[K][K].abs();
        for i in K + 1..6 {
            if a[i][K].abs() > best {
                best = a[i][K].abs();
                p = i;
            }
        }
        if p != K {
            // Element by element: whole-row swaps compile to memcpy calls.
            for j in 0..6 {
                let t = a[K][j];
                a[K][j] = a[p][j];
                a[p][j] = t;
            }
            self.perm.swap(p, K);
            self.det = -self.det;
        }
        let pivot = a[K][K];
        self.det *= pivot;
        // A zero (or NaN) pivot leaves det = 0 (or NaN): the caller
        // refuses to solve, so skip the division.
        if pivot == 0.0 || pivot.is_nan() {
            return;
        }
        let inv = 1.0 / pivot;
        self.inv_diag[K] = inv;
        for i in K + 1..6 {
            let l = a[i][K] * inv;
            a[i][K] = l;
            for j in K + 1..6 {
                a[i][j] -= l * a[K][j];
            }
        }
    }

    /// `det J`.
    pub(crate) fn determinant(&self) -> f64 {
        self.det
    }

    /// `J⁻¹ b`; meaningful only when the determinant is non-zero. Returned
    /// as an `N`-vector (`N = 6` on the control path; entries past the
    /// sixth are zero).
    pub(crate) fn solve<const N: usize>(&self, b: &Vector6<f64>) -> SVector<f64, N> {
        let a = &self.a;
        let mut y = [0.0; 6];
        for i in 0..6 {
            let mut s = b[self.perm[i]];
            for j in 0..i {
                s -= a[i][j] * y[j];
            }
            y[i] = s;
        }
        for i in (0..6).rev() {
            let mut s = y[i];
            for j in i + 1..6 {
                s -= a[i][j] * y[j];
            }
            y[i] = s * self.inv_diag[i];
        }
        SVector::<f64, N>::from_fn(|i, _| if i < 6 { y[i] } else { 0.0 })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn mat() -> impl Strategy<Value = Matrix6<f64>> {
        prop::collection::vec(-2.0..2.0f64, 36).prop_map(|x| Matrix6::from_column_slice(&x))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]

        /// Against nalgebra's LU: same determinant, and a small residual.
        #[test]
        fn matches_generic_lu(m in mat(), b in prop::array::uniform6(-1.0..1.0f64)) {
            let b = Vector6::from_column_slice(&b);
            let ours = Lu6::new(&m);
            let theirs = m.lu();
            let d = theirs.determinant();
            prop_assert!((ours.determinant() - d).abs() <= 1e-12 * (1.0 + d.abs()));
            let x: Vector6<f64> = ours.solve(&b);
            let cond = m.norm() * m.try_inverse().unwrap().norm();
            prop_assume!(cond < 1e8);
            prop_assert!((m * x - b).amax() <= 1e-14 * cond * (1.0 + x.amax() * m.amax()));
            prop_assert!((x - theirs.solve(&b).unwrap()).amax() <= 1e-13 * cond * (1.0 + x.amax()));
        }
    }

    #[test]
    fn singular_gives_zero_determinant_and_no_division() {
        let mut m = Matrix6::<f64>::identity();
        m[(3, 3)] = 0.0;
        assert_eq!(Lu6::new(&m).determinant(), 0.0);
        let mut m = Matrix6::from_fn(|i, j| (i + 2 * j) as f64);
        m[(0, 0)] = 1.0;
        assert!(Lu6::new(&m).determinant().abs() < 1e-9);
        assert!(Lu6::new(&Matrix6::from_element(f64::NAN))
            .determinant()
            .is_nan());
    }
}
