//! Generators shared by the `guarantees_*` suites: arbitrary `f64` bit
//! patterns mixed with the special values a safety review asks about, and
//! vectors/matrices built from them.
#![allow(dead_code)]

use core::f64::consts::PI;

use gic::robot::DhLink;
use gic::so3;
use nalgebra::{Matrix3, Matrix4, Matrix6, Rotation3, SVector, Vector3, Vector6};
use proptest::prelude::*;

/// The special values, each drawn often enough to meet every code path.
pub const SPECIAL: [f64; 14] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::MIN_POSITIVE,
    5e-324,                // smallest subnormal
    -2.2250738585072e-309, // a negative subnormal
    1e300,
    -1e300,
    f64::MAX,
    -0.0,
    0.0,
    1.0,
    PI,
    1e-8,
];

/// Any `f64`: a special value, an ordinary one in [−10, 10], a tiny one
/// (|x| < 1e−6) or a raw bit pattern (every NaN payload, subnormal, …).
pub fn any_f64() -> impl Strategy<Value = f64> + Clone {
    prop_oneof![
        3 => proptest::sample::select(&SPECIAL[..]),
        4 => -10.0..10.0f64,
        1 => -1e-6..1e-6f64,
        2 => any::<u64>().prop_map(f64::from_bits),
    ]
}

/// Like [`any_f64`], but finite: the special finite values, ordinary values
/// and raw finite bit patterns.
pub fn finite_f64() -> impl Strategy<Value = f64> + Clone {
    any_f64().prop_map(|x| if x.is_finite() { x } else { 0.5 })
}

/// Mostly ordinary entries with a special value now and then, so that
/// structured inputs (rotations, states) are sometimes poisoned in one entry.
pub fn mostly_ordinary() -> impl Strategy<Value = f64> + Clone {
    prop_oneof![
        8 => -4.0..4.0f64,
        1 => -1e-9..1e-9f64,
        1 => proptest::sample::select(&SPECIAL[..]),
    ]
}

pub fn vec3(e: impl Strategy<Value = f64> + Clone) -> impl Strategy<Value = Vector3<f64>> {
    proptest::array::uniform3(e).prop_map(Vector3::from)
}

pub fn vec6(e: impl Strategy<Value = f64> + Clone) -> impl Strategy<Value = Vector6<f64>> {
    proptest::array::uniform6(e).prop_map(Vector6::from)
}

pub fn mat3(e: impl Strategy<Value = f64> + Clone) -> impl Strategy<Value = Matrix3<f64>> {
    proptest::array::uniform9(e).prop_map(|a| Matrix3::from_row_slice(&a))
}

pub fn mat4(e: impl Strategy<Value = f64> + Clone) -> impl Strategy<Value = Matrix4<f64>> {
    proptest::array::uniform16(e).prop_map(|a| Matrix4::from_row_slice(&a))
}

pub fn mat6(e: impl Strategy<Value = f64> + Clone) -> impl Strategy<Value = Matrix6<f64>> {
    proptest::collection::vec(e, 36).prop_map(|a| Matrix6::from_row_slice(&a))
}

/// A rotation vector with ‖ψ‖ < π.
pub fn rotvec() -> impl Strategy<Value = Vector3<f64>> {
    (vec3(-1.0..1.0f64), 0.0..PI).prop_map(|(d, t)| {
        let n = d.norm();
        if n < 1e-3 {
            Vector3::new(t, 0.0, 0.0)
        } else {
            d * (t / n)
        }
    })
}

/// A proper rotation.
pub fn rotation() -> impl Strategy<Value = Rotation3<f64>> {
    rotvec().prop_map(|v| so3::exp(&v))
}

/// Any 3×3 matrix wrapped as a "rotation" without checks, as a caller of
/// the fast paths could do: proper rotations, poisoned rotations, arbitrary
/// matrices (non-orthogonal, det −1, singular).
pub fn any_rotation() -> impl Strategy<Value = Rotation3<f64>> {
    prop_oneof![
        2 => rotation(),
        2 => (rotation(), 0usize..9, any_f64()).prop_map(|(r, k, x)| {
            let mut m = *r.matrix();
            m[k] = x;
            Rotation3::from_matrix_unchecked(m)
        }),
        1 => rotation().prop_map(|r| Rotation3::from_matrix_unchecked(-r.matrix())),
        1 => mat3(any_f64()).prop_map(Rotation3::from_matrix_unchecked),
        1 => mat3(mostly_ordinary()).prop_map(Rotation3::from_matrix_unchecked),
    ]
}

/// A pose from [`any_rotation`] and an arbitrary translation.
pub fn any_pose() -> impl Strategy<Value = gic::se3::Pose> {
    (any_rotation(), vec3(any_f64())).prop_map(|(r, p)| gic::se3::Pose::new(r, p))
}

/// A proper pose with translation in [−2, 2]³.
pub fn pose() -> impl Strategy<Value = gic::se3::Pose> {
    (rotation(), vec3(-2.0..2.0f64)).prop_map(|(r, p)| gic::se3::Pose::new(r, p))
}

/// Any 6-vector: all-arbitrary, mostly ordinary, or ordinary.
pub fn any_vec6() -> impl Strategy<Value = Vector6<f64>> {
    prop_oneof![
        1 => vec6(any_f64()),
        2 => vec6(mostly_ordinary()),
        1 => vec6(-3.0..3.0f64),
    ]
}

/// Any 3-vector, same mix as [`any_vec6`].
pub fn any_vec3() -> impl Strategy<Value = Vector3<f64>> {
    prop_oneof![
        1 => vec3(any_f64()),
        2 => vec3(mostly_ordinary()),
        1 => vec3(-3.0..3.0f64),
    ]
}

/// Any matrix, same mix: arbitrary (non-symmetric, singular, poisoned) or ordinary.
pub fn any_mat3() -> impl Strategy<Value = Matrix3<f64>> {
    prop_oneof![
        1 => mat3(any_f64()),
        2 => mat3(mostly_ordinary()),
    ]
}

pub fn any_mat6() -> impl Strategy<Value = Matrix6<f64>> {
    prop_oneof![
        1 => mat6(any_f64()),
        2 => mat6(mostly_ordinary()),
    ]
}

/// A symmetric positive definite `n×n` gain `A Aᵀ + c·I` with `c` at least
/// a tenth of `‖A‖²_F` (so Cholesky succeeds with a wide margin), scaled
/// by `10^e`, `e ∈ [−3, 6]`.
pub fn spd3() -> impl Strategy<Value = Matrix3<f64>> {
    (mat3(-1.0..1.0f64), 0.1..2.0f64, -3.0..6.0f64).prop_map(|(a, c, e)| {
        let s = a * a.transpose();
        (s + Matrix3::identity() * (c * (1.0 + a.norm_squared()))) * 10f64.powf(e)
    })
}

pub fn spd6() -> impl Strategy<Value = Matrix6<f64>> {
    (mat6(-1.0..1.0f64), 0.1..2.0f64, -3.0..6.0f64).prop_map(|(a, c, e)| {
        let s = a * a.transpose();
        (s + Matrix6::identity() * (c * (1.0 + a.norm_squared()))) * 10f64.powf(e)
    })
}

/// `Q diag(λ) Qᵀ` with the given eigenvalues and a random rotation `Q`.
pub fn with_eigenvalues(q: &Rotation3<f64>, l: [f64; 3]) -> Matrix3<f64> {
    q.matrix() * Matrix3::from_diagonal(&Vector3::from(l)) * q.matrix().transpose()
}

/// A physically valid link: finite DH row, positive mass, an inertia with
/// principal moments satisfying the triangle inequality with margin,
/// rotated to arbitrary principal axes.
pub fn valid_link() -> impl Strategy<Value = DhLink> {
    (
        (-1.0..1.0f64, -1.0..1.0f64, -PI..PI),
        0.05..20.0f64,
        vec3(-0.3..0.3f64),
        rotation(),
        (1.0..1.9f64, 1.0..1.9f64, 1.0..1.9f64, -4.0..0.0f64),
    )
        .prop_map(|((a, d, alpha), mass, com, q, (l1, l2, l3, e))| {
            let s = 10f64.powf(e);
            let i = with_eigenvalues(&q, [l1 * s, l2 * s, l3 * s]);
            DhLink {
                a,
                d,
                alpha,
                mass,
                com,
                inertia: i,
            }
        })
}

/// The paper's start `q₀`.
pub fn q0() -> SVector<f64, 6> {
    SVector::<f64, 6>::new(0.2, -0.5, 0.4, 0.6, -0.5, 0.2)
}

/// True if every entry of an iterator is finite.
pub fn all_finite<'a>(it: impl IntoIterator<Item = &'a f64>) -> bool {
    it.into_iter().all(|x| x.is_finite())
}

/// True if some entry is NaN.
pub fn has_nan<'a>(it: impl IntoIterator<Item = &'a f64>) -> bool {
    it.into_iter().any(|x| x.is_nan())
}
