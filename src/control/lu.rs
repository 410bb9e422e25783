//! A 6×6 LU factorisation with partial pivoting, written out for the fixed
//! size: the control step factors `J_b` once and solves twice, and the
//! generic factorisation cost several times more than the rest of the
//! linear algebra in the step. The loops have fixed trip counts.

use nalgebra::{Matrix6, Vector6};

/// `P J = L U`, `L` unit lower triangular (stored below the diagonal), `U`
/// upper triangular (on and above it), rows kept in pivot order.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Lu6 {
    a: [[f64; 6]; 6],
    perm: [usize; 6],
    det: f64,
}

impl Lu6 {
    pub(crate) fn new(m: &Matrix6<f64>) -> Self {
        let mut a = [[0.0; 6]; 6];
        for (i, row) in a.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x = m[(i, j)];
            }
        }
        let mut perm = [0, 1, 2, 3, 4, 5];
        let mut det = 1.0;
        for k in 0..6 {
            let mut p = k;
            let mut best = a[k][k].abs();
            for (i, row) in a.iter().enumerate().skip(k + 1) {
                if row[k].abs() > best {
                    best = row[k].abs();
                    p = i;
                }
            }
            if p != k {
                a.swap(p, k);
                perm.swap(p, k);
                det = -det;
            }
            let pivot = a[k][k];
            det *= pivot;
            // A zero (or NaN) pivot leaves det = 0 (or NaN): the caller
            // refuses to solve, so skip the division.
            if pivot == 0.0 || pivot.is_nan() {
                continue;
            }
            let inv = 1.0 / pivot;
            let (top, rest) = a.split_at_mut(k + 1);
            let rk = &top[k];
            for row in rest.iter_mut() {
                let l = row[k] * inv;
                row[k] = l;
                for j in k + 1..6 {
                    row[j] -= l * rk[j];
                }
            }
        }
        Self { a, perm, det }
    }

    /// `det J`.
    pub(crate) fn determinant(&self) -> f64 {
        self.det
    }

    /// `J⁻¹ b`; meaningful only when the determinant is non-zero.
    pub(crate) fn solve(&self, b: &Vector6<f64>) -> Vector6<f64> {
        let mut y = [0.0; 6];
        for i in 0..6 {
            let mut s = b[self.perm[i]];
            for (j, yj) in y.iter().enumerate().take(i) {
                s -= self.a[i][j] * yj;
            }
            y[i] = s;
        }
        for i in (0..6).rev() {
            let mut s = y[i];
            for (aij, yj) in self.a[i].iter().zip(y.iter()).skip(i + 1) {
                s -= aij * yj;
            }
            y[i] = s / self.a[i][i];
        }
        Vector6::from_column_slice(&y)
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
            let x = ours.solve(&b);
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
