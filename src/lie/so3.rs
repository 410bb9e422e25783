//! SO(3): hat/vee, Rodrigues' exponential, the quaternion logarithm, and the
//! left Jacobian `A(ψ)` with its inverse (paper eqs. exp_mapping, A_mat,
//! log_mapping_SE).

use nalgebra::{Matrix3, Rotation3, Vector3};

use super::series;

/// `ψ ↦ ψ̂`, the skew-symmetric matrix with `ψ̂ x = ψ × x`.
#[inline]
pub fn hat(psi: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(
        0.0, -psi.z, psi.y, //
        psi.z, 0.0, -psi.x, //
        -psi.y, psi.x, 0.0,
    )
}

/// `ψ̂ ↦ ψ`, reading the skew part `(M − Mᵀ)/2` of any 3×3 matrix.
#[inline]
pub fn vee(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        0.5 * (m[(2, 1)] - m[(1, 2)]),
        0.5 * (m[(0, 2)] - m[(2, 0)]),
        0.5 * (m[(1, 0)] - m[(0, 1)]),
    )
}

/// `exp(ψ̂) = I + (sin θ/θ) ψ̂ + ((1 − cos θ)/θ²) ψ̂²`, θ = ‖ψ‖ (paper eq. exp_mapping).
pub fn exp(psi: &Vector3<f64>) -> Rotation3<f64> {
    let theta = psi.norm();
    let w = hat(psi);
    let m = Matrix3::identity()
        + w * series::sinc(theta)
        + w * w * series::one_minus_cos_over_sq(theta);
    Rotation3::from_matrix_unchecked(m)
}

/// `log(R)` as a vector ψ with ‖ψ‖ ∈ [0, π], via the largest-pivot unit
/// quaternion and `atan2`. At exactly π the sign of ψ is arbitrary.
pub fn log(r: &Rotation3<f64>) -> Vector3<f64> {
    let m = r.matrix();
    let (m00, m11, m22) = (m[(0, 0)], m[(1, 1)], m[(2, 2)]);
    let tr = m00 + m11 + m22;
    // q = (w, x, y, z) scaled by 4·(largest component).
    let (w, x, y, z) = if tr >= m00 && tr >= m11 && tr >= m22 {
        (
            1.0 + tr,
            m[(2, 1)] - m[(1, 2)],
            m[(0, 2)] - m[(2, 0)],
            m[(1, 0)] - m[(0, 1)],
        )
    } else if m00 >= m11 && m00 >= m22 {
        (
            m[(2, 1)] - m[(1, 2)],
            1.0 + m00 - m11 - m22,
            m[(0, 1)] + m[(1, 0)],
            m[(0, 2)] + m[(2, 0)],
        )
    } else if m11 >= m22 {
        (
            m[(0, 2)] - m[(2, 0)],
            m[(0, 1)] + m[(1, 0)],
            1.0 - m00 + m11 - m22,
            m[(1, 2)] + m[(2, 1)],
        )
    } else {
        (
            m[(1, 0)] - m[(0, 1)],
            m[(0, 2)] + m[(2, 0)],
            m[(1, 2)] + m[(2, 1)],
            1.0 - m00 - m11 + m22,
        )
    };
    let (w, v) = if w < 0.0 {
        (-w, -Vector3::new(x, y, z))
    } else {
        (w, Vector3::new(x, y, z))
    };
    let s = v.norm();
    // ψ = 2 atan2(s, w) v / s; the factor 2 atan2(s,w)/s → 2/w as s → 0.
    let k = if s < 1e-300 || s < 1e-9 * w {
        let r2 = (s / w) * (s / w);
        2.0 / w * (1.0 - r2 / 3.0 * (1.0 - 0.6 * r2))
    } else {
        2.0 * libm::atan2(s, w) / s
    };
    v * k
}

/// `A(ψ) = I + ((1 − cos θ)/θ²) ψ̂ + ((θ − sin θ)/θ³) ψ̂²` (paper eq. A_mat):
/// the SO(3) left Jacobian, `exp_SE3([b; ψ]).p = A(ψ) b`.
pub fn left_jacobian(psi: &Vector3<f64>) -> Matrix3<f64> {
    let theta = psi.norm();
    let w = hat(psi);
    Matrix3::identity()
        + w * series::one_minus_cos_over_sq(theta)
        + w * w * series::theta_minus_sin_over_cube(theta)
}

/// `A⁻¹(ψ) = I − ½ψ̂ + ((1 − α(θ))/θ²) ψ̂²` (paper eq. log_mapping_SE).
pub fn left_jacobian_inv(psi: &Vector3<f64>) -> Matrix3<f64> {
    let theta = psi.norm();
    let w = hat(psi);
    Matrix3::identity() - w * 0.5 + w * w * series::one_minus_alpha_over_sq(theta)
}
