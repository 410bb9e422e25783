//! Shared generators for the `control_*` test binaries.
#![allow(dead_code)]

use gic::se3::{self, Pose};
use gic::so3;
use nalgebra::{Matrix3, Matrix6, SMatrix, Vector3, Vector6};
use proptest::prelude::*;

/// A vector of `N` uniform entries in `[-a, a]`.
pub fn vec_n<const N: usize>(a: f64) -> impl Strategy<Value = SMatrix<f64, N, 1>> {
    prop::array::uniform::<_, N>(-a..a).prop_map(|x| SMatrix::<f64, N, 1>::from_column_slice(&x))
}

/// A rotation vector with norm below `max_angle`.
pub fn rotvec(max_angle: f64) -> impl Strategy<Value = Vector3<f64>> {
    (vec_n::<3>(1.0), 0.0..max_angle).prop_map(|(v, a)| {
        let n = v.norm();
        if n < 1e-3 {
            Vector3::new(a, 0.0, 0.0)
        } else {
            v * (a / n)
        }
    })
}

/// A pose with rotation angle below π and translation in `[-a, a]³`.
pub fn pose(a: f64) -> impl Strategy<Value = Pose> {
    (rotvec(3.1), vec_n::<3>(a)).prop_map(|(w, p)| Pose::new(so3::exp(&w), p))
}

/// `ξ = [b; ψ]` with `‖ψ‖ < max_angle`, `b ∈ [-a, a]³`.
pub fn twist(a: f64, max_angle: f64) -> impl Strategy<Value = Vector6<f64>> {
    (vec_n::<3>(a), rotvec(max_angle)).prop_map(|(b, w)| join(&b, &w))
}

/// A symmetric positive definite `N×N` matrix `A Aᵀ + 0.2 I`, entries of
/// `A` in `[-2, 2]`: generically far from a multiple of the identity.
pub fn spd<const N: usize>() -> impl Strategy<Value = SMatrix<f64, N, N>> {
    prop::collection::vec(-2.0..2.0f64, N * N).prop_map(|x| {
        let a = SMatrix::<f64, N, N>::from_column_slice(&x);
        a * a.transpose() + SMatrix::<f64, N, N>::identity() * 0.2
    })
}

pub fn join(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
}

pub fn blkdiag(a: &Matrix3<f64>, b: &Matrix3<f64>) -> Matrix6<f64> {
    let mut k = Matrix6::zeros();
    k.fixed_view_mut::<3, 3>(0, 0).copy_from(a);
    k.fixed_view_mut::<3, 3>(3, 3).copy_from(b);
    k
}

/// `g exp(t ξ̂)`.
pub fn flow(g: &Pose, xi: &Vector6<f64>, t: f64) -> Pose {
    g * &se3::exp(&(xi * t))
}

/// Distance between poses: max-abs entry of the homogeneous difference.
pub fn pose_dist(a: &Pose, b: &Pose) -> f64 {
    (a.to_homogeneous() - b.to_homogeneous()).amax()
}
pub mod redundant;
