//! SE(3): poses, exp/log in exponential coordinates `ξ = [b; ψ]`, the
//! adjoint representations `Ad_g`, `ad_V`, and the Bernoulli matrix `𝓑_ξ`.

use core::ops::Mul;

use nalgebra::{Matrix3, Matrix4, Matrix6, Rotation3, Vector3, Vector6};

use super::{series, so3, GeometryError};

/// A rigid transformation `g = (R, p)`, acting as `x ↦ R x + p`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Pose {
    rotation: Rotation3<f64>,
    translation: Vector3<f64>,
}

impl Pose {
    /// `g = (R, p)`.
    pub fn new(rotation: Rotation3<f64>, translation: Vector3<f64>) -> Self {
        Self {
            rotation,
            translation,
        }
    }

    /// The identity `(I, 0)`.
    pub fn identity() -> Self {
        Self::new(Rotation3::identity(), Vector3::zeros())
    }

    /// `g⁻¹ = (Rᵀ, −Rᵀp)`.
    pub fn inverse(&self) -> Self {
        let rt = self.rotation.inverse();
        Self::new(rt, -(rt * self.translation))
    }

    /// `R`.
    pub fn rotation(&self) -> &Rotation3<f64> {
        &self.rotation
    }

    /// `p`.
    pub fn translation(&self) -> &Vector3<f64> {
        &self.translation
    }

    /// A checked pose from an untrusted homogeneous matrix `[[R, p], [0, 1]]`.
    ///
    /// Rejects NaN/Inf entries, a last row that is not exactly `[0 0 0 1]`
    /// (every product of homogeneous matrices keeps it exact, so anything
    /// else is a transposed or projective matrix), and an `R` that
    /// [`so3::rotation_from_matrix`] rejects. `R` and `p` are stored unchanged.
    ///
    /// ```
    /// use gic::se3::Pose;
    /// use gic::nalgebra::Matrix4;
    /// let mut m = Matrix4::identity();
    /// m[(0, 3)] = 0.5;
    /// assert!(Pose::from_homogeneous(&m).is_ok());
    /// assert!(Pose::from_homogeneous(&m.transpose()).is_err());
    /// ```
    pub fn from_homogeneous(m: &Matrix4<f64>) -> Result<Self, GeometryError> {
        if m.iter().any(|x| !x.is_finite()) {
            return Err(GeometryError::NonFinite);
        }
        if m[(3, 0)] != 0.0 || m[(3, 1)] != 0.0 || m[(3, 2)] != 0.0 || m[(3, 3)] != 1.0 {
            return Err(GeometryError::BadLastRow);
        }
        let r = so3::rotation_from_matrix(&m.fixed_view::<3, 3>(0, 0).into_owned())?;
        Ok(Self::new(r, m.fixed_view::<3, 1>(0, 3).into_owned()))
    }

    /// The 4×4 homogeneous matrix `[[R, p], [0, 1]]`.
    pub fn to_homogeneous(&self) -> Matrix4<f64> {
        let mut m = Matrix4::identity();
        m.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(self.rotation.matrix());
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.translation);
        m
    }
}

impl Mul<&Pose> for &Pose {
    type Output = Pose;
    fn mul(self, rhs: &Pose) -> Pose {
        Pose::new(
            self.rotation * rhs.rotation,
            self.rotation * rhs.translation + self.translation,
        )
    }
}

impl Mul<Pose> for Pose {
    type Output = Pose;
    fn mul(self, rhs: Pose) -> Pose {
        &self * &rhs
    }
}

fn split(xi: &Vector6<f64>) -> (Vector3<f64>, Vector3<f64>) {
    (
        xi.fixed_rows::<3>(0).into_owned(),
        xi.fixed_rows::<3>(3).into_owned(),
    )
}

fn join(top: &Vector3<f64>, bottom: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(top.x, top.y, top.z, bottom.x, bottom.y, bottom.z)
}

fn blocks(a: &Matrix3<f64>, b: &Matrix3<f64>, c: &Matrix3<f64>, d: &Matrix3<f64>) -> Matrix6<f64> {
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(a);
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(b);
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(c);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(d);
    m
}

/// `exp(ξ̂) = (exp(ψ̂), A(ψ) b)` for `ξ = [b; ψ]` (paper eq. exp_mapping).
/// NaN in → NaN out.
pub fn exp(xi: &Vector6<f64>) -> Pose {
    let (b, psi) = split(xi);
    let (r, theta, s, c) = so3::exp_with_half_angle(&psi);
    Pose::new(r, so3::left_jacobian_apply(&psi, theta, s, c, &b))
}

/// `log(g) = ξ = [A⁻¹(ψ) p; ψ]`, `ψ = log_SO3(R)` (paper eq. log_mapping_SE).
///
/// `‖ψ‖ ∈ [0, π]`; at θ = π the sign of ψ is not specified (see
/// [`so3::log`]) and `b` is the one that matches it. NaN in → NaN out.
pub fn log(g: &Pose) -> Vector6<f64> {
    let (psi, b) = so3::log_and_jacobian_inv_apply(&g.rotation, &g.translation);
    join(&b, &psi)
}

/// `Ad_g = [[R, p̂R], [0, R]]` (paper eq. Ad_and_ad).
pub fn adjoint(g: &Pose) -> Matrix6<f64> {
    let r = *g.rotation.matrix();
    blocks(&r, &(so3::hat(&g.translation) * r), &Matrix3::zeros(), &r)
}

/// `ad_V = [[ω̂, v̂], [0, ω̂]]` for `V = [v; ω]` (paper eq. Ad_and_ad).
pub fn ad(v: &Vector6<f64>) -> Matrix6<f64> {
    let (lin, ang) = split(v);
    let w = so3::hat(&ang);
    blocks(&w, &so3::hat(&lin), &Matrix3::zeros(), &w)
}

/// The defining series `𝓑_ξ = Σₙ (−1)ⁿ Bₙ/n! ad_ξⁿ` (`B₁ = −1/2`), summed
/// for n = 0 … terms−1 (paper, proof of Theorem 2). A reference for
/// [`bernoulli`], by plain matrix powers.
///
/// Converges for `‖ψ‖ < 2π`, like `(‖ψ‖/2π)ⁿ`. The coefficients are
/// tabulated up to n = 100 (see [`series::bernoulli_coefficient`]), so
/// `terms` above 101 add nothing and are capped there.
pub fn bernoulli_series(xi: &Vector6<f64>, terms: usize) -> Matrix6<f64> {
    let adx = ad(xi);
    let mut sum = Matrix6::zeros();
    let mut power = Matrix6::identity();
    for n in 0..terms.min(101) {
        sum += power * series::bernoulli_coefficient(n);
        power *= adx;
    }
    sum
}

/// `𝓑_ξ` in closed form: the inverse right Jacobian of SE(3), so that
/// `ξ̇ = 𝓑_ξ e_V` when `ġ_de = g_de ê_V` (paper, proof of Theorem 2;
/// Bullo–Murray 1995, Lemma 4).
///
/// `𝓑_ξ = I + ½ ad_ξ + d(θ) ad_ξ² + c₄(θ) ad_ξ²(ad_ξ² + θ² I)`, θ = ‖ψ‖, with
/// `d = (1 − α)/θ²` ([`series::one_minus_alpha_over_sq`]) and
/// `c₄ = (1 − α + θα′/2)/θ⁴` ([`series::bernoulli_quartic`]); derivation in
/// `proofs-notes/lie.md`. In blocks, with `W = ψ̂`, `B = b̂`,
/// `C = WB + BW = bψᵀ + ψbᵀ − 2(ψ·b)I`:
/// `𝓑_ξ = [[J, ½B + dC + c₄(W²C + Cψψᵀ)], [0, J]]`, `J = I + ½W + dW²`.
///
/// Accurate to a few ulps (normwise per block) for `‖ψ‖ ≤ π`; defined for
/// `‖ψ‖ < 2π`. NaN in → NaN out.
pub fn bernoulli(xi: &Vector6<f64>) -> Matrix6<f64> {
    let (b, psi) = split(xi);
    let theta = psi.norm();
    let (s, c) = libm::sincos(0.5 * theta);
    // One division for 1/sinc²(θ/2), shared by both coefficients.
    let inv = series::inv_sinc_sq(0.5 * theta, s);
    let d = series::psi_value(theta, s, c) * inv;
    let c4 = 2.0 * series::phi_value(theta, s, c) * inv;
    let w = so3::hat(&psi);
    let w2 = so3::hat_sq(&psi);
    let bh = so3::hat(&b);
    let pb = psi.dot(&b);
    let cm = b * psi.transpose() + psi * b.transpose() - Matrix3::identity() * (2.0 * pb);
    // ad²(ad² + θ²) has zero diagonal blocks (W⁴ = −θ²W²) and upper block
    // W²C + C(W² + θ²I) = W²C + Cψψᵀ.
    let e = w2 * cm + (cm * psi) * psi.transpose();
    let j = Matrix3::identity() + w * 0.5 + w2 * d;
    let upper = bh * 0.5 + cm * d + e * c4;
    blocks(&j, &upper, &Matrix3::zeros(), &j)
}
