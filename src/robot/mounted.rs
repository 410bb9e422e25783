//! The types of what is mounted on the flange, the tool frame and the
//! payload (their rules: `tool.rs`), apart from the arm's methods that mount
//! them so that the arm's type can hold them without importing those
//! methods.

use nalgebra::{Matrix3, SMatrix, Vector3};

use crate::lie::so3;
use crate::se3::Pose;

/// A tool pose with `Ad_{T⁻¹}`'s blocks precomputed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ToolFrame {
    pub pose: Pose,
    /// `R_Tᵀ`.
    rt: Matrix3<f64>,
    /// `R_Tᵀ p̂_T`, so that `v' = R_Tᵀ v − R_Tᵀ p̂_T ω`.
    rt_phat: Matrix3<f64>,
}

impl ToolFrame {
    pub(crate) fn new(pose: Pose) -> Self {
        let rt = pose.rotation().matrix().transpose();
        Self {
            pose,
            rt,
            rt_phat: rt * so3::hat(pose.translation()),
        }
    }

    /// `g_flange · T`.
    #[inline]
    pub fn pose_of(&self, flange: &Pose) -> Pose {
        flange * &self.pose
    }

    /// `J ← Ad_{T⁻¹} J` for a `6 × N` body Jacobian (or its derivative),
    /// column by column: `v' = R_Tᵀ v − R_Tᵀ p̂_T ω`, `ω' = R_Tᵀ ω`.
    #[inline]
    pub fn apply<const N: usize>(&self, j: &mut SMatrix<f64, 6, N>) {
        let (r, a) = (&self.rt, &self.rt_phat);
        for k in 0..N {
            let v = [j[(0, k)], j[(1, k)], j[(2, k)]];
            let w = [j[(3, k)], j[(4, k)], j[(5, k)]];
            for i in 0..3 {
                let rv = r[(i, 0)] * v[0] + r[(i, 1)] * v[1] + r[(i, 2)] * v[2];
                let aw = a[(i, 0)] * w[0] + a[(i, 1)] * w[1] + a[(i, 2)] * w[2];
                j[(i, k)] = rv - aw;
                j[(3 + i, k)] = r[(i, 0)] * w[0] + r[(i, 1)] * w[1] + r[(i, 2)] * w[2];
            }
        }
    }
}

/// A rigid payload fixed to the last link (see the [`tool`](super::tool) module docs):
/// mass (kg), centre of mass in the flange frame `{N}` (m), inertia about
/// its own centre of mass in the flange frame's axes (kg·m²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Payload {
    /// Mass `m ≥ 0` (kg).
    pub mass: f64,
    /// Centre of mass in the flange frame `{N}` (m).
    pub com: Vector3<f64>,
    /// Inertia about the centre of mass, flange-frame axes (kg·m²);
    /// symmetric positive semidefinite, stored symmetrised.
    pub inertia: Matrix3<f64>,
}
