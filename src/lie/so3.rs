//! SO(3): hat/vee, Rodrigues' exponential, the quaternion logarithm, the
//! left Jacobian `A(ψ)` with its inverse (paper eqs. exp_mapping, A_mat,
//! log_mapping_SE), and checked constructors for untrusted matrices.
//!
//! Fast paths (`exp`, `log`, `left_jacobian`, `left_jacobian_inv`) never
//! panic: a NaN anywhere in the input gives NaN in the output. Checked entry
//! points ([`rotation_from_matrix`], [`project_to_rotation`]) return a
//! [`GeometryError`] instead.

use nalgebra::{Matrix3, Rotation3, Vector3};

use super::{series, GeometryError};

/// Largest accepted `‖RᵀR − I‖_F` in [`rotation_from_matrix`].
///
/// Chosen so that rotations that have passed through single precision
/// (`f32` rounding gives `‖RᵀR − I‖_F` up to about 5e−7) or were printed
/// with 8 or more significant digits are accepted (test:
/// `lie_constructors::tolerance_accepts_f32_and_printed_rotations`; 7 digits
/// usually pass but can exceed it), while anything that is
/// not a rotation up to storage noise (a scaled, sheared or mis-assembled
/// matrix, which deviates by ≫ 1e−6) is rejected. A matrix at this
/// tolerance is within about `1e−6/2` (Frobenius) of its nearest rotation, so
/// `log` of it is off by at most that much; use [`project_to_rotation`] to
/// remove the defect.
pub const ORTHOGONALITY_TOLERANCE: f64 = 1e-6;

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

/// `ψ̂²` from `ψψᵀ − θ²I` (fewer roundings than `ψ̂ ψ̂`).
#[inline]
pub(crate) fn hat_sq(psi: &Vector3<f64>) -> Matrix3<f64> {
    let (x, y, z) = (psi.x, psi.y, psi.z);
    let (xx, yy, zz) = (x * x, y * y, z * z);
    let (xy, xz, yz) = (x * y, x * z, y * z);
    Matrix3::new(
        -(yy + zz),
        xy,
        xz, //
        xy,
        -(xx + zz),
        yz, //
        xz,
        yz,
        -(xx + yy),
    )
}

/// `I + a ψ̂ + b ψ̂²`.
#[inline]
fn quadratic(psi: &Vector3<f64>, a: f64, b: f64) -> Matrix3<f64> {
    let w = hat(psi);
    let w2 = hat_sq(psi);
    Matrix3::identity() + w * a + w2 * b
}

/// `exp(ψ̂) = I + (sin θ/θ) ψ̂ + ((1 − cos θ)/θ²) ψ̂²`, θ = ‖ψ‖ (Rodrigues;
/// paper eq. exp_mapping).
///
/// Evaluated through the half-angle quaternion `q = (w, v) =
/// (cos(θ/2), sin(θ/2) ψ/θ)` as `R = ((w² − ‖v‖²) I + 2vvᵀ + 2w v̂) / ‖q‖²`,
/// which is Rodrigues' formula term by term (`w² − ‖v‖² = cos θ`,
/// `2w‖v‖ = sin θ`, `2‖v‖² = 1 − cos θ`). Dividing by `‖q‖²` summed without
/// rounding error (Dekker's exact squares) removes the common-factor error
/// that would otherwise make `RᵀR − I` as large as 12ε; the result has
/// `‖RᵀR − I‖₂ ≤ 12ε` by a first-order rounding bound, measured ≤ 3.3ε
/// (`tests/lie_props.rs`, `exp_is_orthogonal`), and is
/// accurate to a few ulps normwise (`tests/lie_accuracy.rs`).
///
/// NaN in → NaN out; for ‖ψ‖ > 1e154 the norm overflows and the result is NaN.
pub fn exp(psi: &Vector3<f64>) -> Rotation3<f64> {
    exp_with_half_angle(psi).0
}

/// [`exp`] plus `(θ, sin(θ/2), cos(θ/2))`, shared with `se3::exp`.
#[inline]
pub(crate) fn exp_with_half_angle(psi: &Vector3<f64>) -> (Rotation3<f64>, f64, f64, f64) {
    let theta = psi.norm();
    let h = 0.5 * theta;
    let (s, c) = libm::sincos(h);
    // sin(θ/2)/θ = sinc(θ/2)/2, finite at θ = 0.
    let k = 0.5 * series::sinc_with(h, s);
    let m = from_quaternion(c, psi.x * k, psi.y * k, psi.z * k);
    (Rotation3::from_matrix_unchecked(m), theta, s, c)
}

/// The rotation of the (not necessarily unit) quaternion `(w, x, y, z)`:
/// `((w² − ‖v‖²) I + 2vvᵀ + 2w v̂) / ‖q‖²`, with `‖q‖²` summed without
/// rounding error (Dekker's exact squares), so the result is orthogonal to
/// a few ulps (`‖RᵀR − I‖₂ ≤ 12ε`, measured ≤ 3.3ε) whatever
/// the quaternion's length. Entries up to 1e150 in magnitude.
#[inline(always)]
fn from_quaternion(w: f64, x: f64, y: f64, z: f64) -> Matrix3<f64> {
    let (ww, ew) = exact_square(w);
    let (xx, ex) = exact_square(x);
    let (yy, ey) = exact_square(y);
    let (zz, ez) = exact_square(z);
    let (s1, e1) = two_sum(ww, xx);
    let (s2, e2) = two_sum(s1, yy);
    let (s3, e3) = two_sum(s2, zz);
    let n2 = s3 + (((e1 + e2) + (e3 + ew)) + ((ex + ey) + ez));
    let m = Matrix3::new(
        ww + xx - yy - zz,
        2.0 * (x * y - w * z),
        2.0 * (x * z + w * y),
        2.0 * (x * y + w * z),
        ww - xx + yy - zz,
        2.0 * (y * z - w * x),
        2.0 * (x * z - w * y),
        2.0 * (y * z + w * x),
        ww - xx - yy + zz,
    );
    m / n2
}

/// `(a², e)` with `a² = p + e` exactly (Dekker's product, `|a| ≤ 1e150`).
#[inline(always)]
fn exact_square(a: f64) -> (f64, f64) {
    let p = a * a;
    let t = 134_217_729.0 * a; // 2²⁷ + 1
    let hi = t - (t - a);
    let lo = a - hi;
    (p, ((hi * hi - p) + 2.0 * hi * lo) + lo * lo)
}

/// `(a + b, e)` with `a + b = s + e` exactly (Knuth's TwoSum).
#[inline(always)]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// The unnormalised quaternion `(w, v)` of `R`, scaled by four times its
/// largest component, with `w ≥ 0`. Returns `(w, v)`.
#[inline]
fn quaternion(m: &Matrix3<f64>) -> (f64, Vector3<f64>) {
    let (m00, m11, m22) = (m[(0, 0)], m[(1, 1)], m[(2, 2)]);
    let tr = m00 + m11 + m22;
    // 4q² = (1 + tr, 1 + 2mᵢᵢ − tr): pick the largest, so the division
    // below never loses accuracy (Shepperd's method).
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
    if w < 0.0 {
        (-w, Vector3::new(-x, -y, -z))
    } else {
        (w, Vector3::new(x, y, z))
    }
}

/// `log(R)` as the rotation vector ψ with `‖ψ‖ ∈ [0, π]` (inverse of
/// [`exp`]; paper eq. log_mapping_SO, computed without `acos`).
///
/// Method: the unit quaternion `(cos(θ/2), sin(θ/2) n)` of `R` from its
/// largest pivot (so no entry is recovered by cancellation), then
/// `θ = 2 atan2(‖v‖, w)`, which is well conditioned at 0 and at π alike.
///
/// At θ = π exactly (`R` symmetric) `w = 0` and the result is
/// `π·n` with ‖ψ‖ = π on the rotation axis; which of `±n` is returned is not
/// specified (both are logarithms). Within a few ulps of π the sign follows
/// the rounding noise of the skew part of `R`.
///
/// NaN in → NaN out. For a matrix that is not exactly orthogonal the result
/// is the log of a nearby rotation, off by about the orthogonality defect.
pub fn log(r: &Rotation3<f64>) -> Vector3<f64> {
    let (w, v) = quaternion(r.matrix());
    v * series::log_scale(v.norm(), w)
}

/// `log(R)` and `A⁻¹(log R) x` together (for `se3::log`), reusing the
/// quaternion: with `k = 2 atan2(s, w)/s`, `θ = k s` and
/// `sinc(θ/2) = 2/(‖q‖ k)` exactly, so `(1 − α)/θ² = Ψ(θ)(‖q‖k/2)²` needs no
/// sine, no extra square root of ψ and no division in the series branch.
#[inline]
pub(crate) fn log_and_jacobian_inv_apply(
    r: &Rotation3<f64>,
    x: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    let (w, v) = quaternion(r.matrix());
    let s = v.norm();
    let k = series::log_scale(s, w);
    let psi = v * k;
    let theta = k * s;
    let qn = libm::sqrt(w * w + s * s);
    let big_psi = if theta < series::PSI_THRESHOLD {
        series::branches::psi_series(theta)
    } else {
        series::branches::psi_closed(theta, s / qn, w / qn)
    };
    let half = 0.5 * qn * k;
    let d = big_psi * (half * half);
    let y = psi.cross(x);
    (psi, x - y * 0.5 + psi.cross(&y) * d)
}

/// `A(ψ) = I + ((1 − cos θ)/θ²) ψ̂ + ((θ − sin θ)/θ³) ψ̂²` (paper eq. A_mat):
/// the SO(3) left Jacobian, `exp_SE3([b; ψ]).p = A(ψ) b`. NaN in → NaN out.
pub fn left_jacobian(psi: &Vector3<f64>) -> Matrix3<f64> {
    let theta = psi.norm();
    quadratic(
        psi,
        series::one_minus_cos_over_sq(theta),
        series::theta_minus_sin_over_cube(theta),
    )
}

/// `A⁻¹(ψ) = I − ½ψ̂ + ((1 − α(θ))/θ²) ψ̂²`, `α(y) = (y/2)cot(y/2)` (paper
/// eq. log_mapping_SE). Defined for ‖ψ‖ < 2π (A is singular at 2π); NaN in
/// → NaN out.
pub fn left_jacobian_inv(psi: &Vector3<f64>) -> Matrix3<f64> {
    let theta = psi.norm();
    quadratic(psi, -0.5, series::one_minus_alpha_over_sq(theta))
}

/// `A(ψ) x = x + ((1 − cos θ)/θ²) ψ×x + ((θ − sin θ)/θ³) ψ×(ψ×x)` from known
/// `θ`, `s = sin(θ/2)`, `c = cos(θ/2)` (used by `se3::exp`).
#[inline]
pub(crate) fn left_jacobian_apply(
    psi: &Vector3<f64>,
    theta: f64,
    s: f64,
    c: f64,
    x: &Vector3<f64>,
) -> Vector3<f64> {
    let a = series::one_minus_cos_over_sq_with(theta, s);
    let b = series::theta_minus_sin_over_cube_with(theta, 2.0 * s * c);
    let y = psi.cross(x);
    x + y * a + psi.cross(&y) * b
}

/// A checked rotation from an untrusted matrix, stored unchanged.
///
/// Rejects, in this order: any NaN/infinite entry
/// ([`GeometryError::NonFinite`]); `‖MᵀM − I‖_F >` [`ORTHOGONALITY_TOLERANCE`]
/// ([`GeometryError::NotOrthogonal`]); `det M < 0`
/// ([`GeometryError::Reflection`]).
///
/// ```
/// use gic::so3;
/// use gic::nalgebra::Matrix3;
/// let r = so3::rotation_from_matrix(&Matrix3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0));
/// assert!(r.is_ok());
/// assert!(so3::rotation_from_matrix(&(Matrix3::identity() * 1.01)).is_err());
/// ```
pub fn rotation_from_matrix(m: &Matrix3<f64>) -> Result<Rotation3<f64>, GeometryError> {
    if m.iter().any(|x| !x.is_finite()) {
        return Err(GeometryError::NonFinite);
    }
    let deviation = (m.transpose() * m - Matrix3::identity()).norm();
    if deviation.is_nan() || deviation > ORTHOGONALITY_TOLERANCE {
        return Err(GeometryError::NotOrthogonal { deviation });
    }
    let det = m.determinant();
    if det < 0.0 {
        return Err(GeometryError::Reflection { det });
    }
    Ok(Rotation3::from_matrix_unchecked(*m))
}

/// The rotation nearest to `m` in the Frobenius norm (special orthogonal
/// Procrustes / polar factor): with the SVD `m = U Σ Vᵀ`,
/// `R = U diag(1, 1, d) Vᵀ`, `d = sign det(U Vᵀ)`.
///
/// For `det m > 0` this is the orthogonal polar factor of `m`; for
/// `det m < 0` the sign fix flips the direction of the smallest singular
/// value, which is the nearest rotation. Deterministic (nalgebra's SVD has
/// no randomness). When `det m < 0` and `σ₂ = σ₃` the nearest rotation is not
/// unique and one of them is returned.
///
/// Errors: [`GeometryError::NonFinite`] for NaN/Inf entries;
/// [`GeometryError::RankDeficient`] when `σ₂ ≤ 1e−12 σ₁` (rank ≤ 1: no unique
/// nearest rotation) or the SVD fails to converge.
pub fn project_to_rotation(m: &Matrix3<f64>) -> Result<Rotation3<f64>, GeometryError> {
    if m.iter().any(|x| !x.is_finite()) {
        return Err(GeometryError::NonFinite);
    }
    // The nearest rotation does not change with a positive scale; scaling
    // the largest entry to 1 keeps the SVD's internal norms from
    // overflowing (entries near f64::MAX) or underflowing (subnormals).
    let scale = m.amax();
    if scale == 0.0 {
        return Err(GeometryError::RankDeficient);
    }
    let m = m / scale;
    let svd = m
        .try_svd(true, true, f64::EPSILON, 200)
        .ok_or(GeometryError::RankDeficient)?;
    let (u, v_t) = match (svd.u, svd.v_t) {
        (Some(u), Some(v_t)) => (u, v_t),
        _ => return Err(GeometryError::RankDeficient),
    };
    let sv = svd.singular_values;
    let (smax, smid) = sorted_top_two(sv[0], sv[1], sv[2]);
    if smid.is_nan() || smid <= 1e-12 * smax {
        return Err(GeometryError::RankDeficient);
    }
    // Index of the smallest singular value (nalgebra sorts, but do not rely on it).
    let k = if sv[0] <= sv[1] && sv[0] <= sv[2] {
        0
    } else if sv[1] <= sv[2] {
        1
    } else {
        2
    };
    let d = (u * v_t).determinant();
    let mut u = u;
    if d < 0.0 {
        u.column_mut(k).neg_mut();
    }
    // `U Vᵀ` is a product of two SVD factors, each orthogonal only to
    // rounding: its defect `‖RᵀR − I‖_F` reached 18ε over 2·10⁵ inputs.
    // Its quaternion, turned back into a matrix with the exactly summed
    // norm, is orthogonal to a few ulps and moves the result by about that
    // defect (`proofs-notes/property-margins.md`).
    let (w, q) = quaternion(&(u * v_t));
    Ok(Rotation3::from_matrix_unchecked(from_quaternion(
        w, q.x, q.y, q.z,
    )))
}

/// The largest and the middle of three numbers.
fn sorted_top_two(a: f64, b: f64, c: f64) -> (f64, f64) {
    let max = a.max(b).max(c);
    let mid = a.min(b).max(a.max(b).min(c));
    (max, mid)
}
