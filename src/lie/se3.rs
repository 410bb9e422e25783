//! SE(3): poses, exp/log in exponential coordinates `ξ = [b; ψ]`, the
//! adjoint representations `Ad_g`, `ad_V`, and the Bernoulli matrix `𝓑_ξ`.

use core::ops::Mul;

use nalgebra::{Matrix3, Matrix4, Matrix6, Rotation3, Vector3, Vector6};

use super::{series, so3};

/// A rigid transformation `g = (R, p)`, acting as `x ↦ R x + p`.
#[derive(Debug, Clone, Copy, PartialEq)]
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
pub fn exp(xi: &Vector6<f64>) -> Pose {
    let (b, psi) = split(xi);
    Pose::new(so3::exp(&psi), so3::left_jacobian(&psi) * b)
}

/// `log(g) = ξ = [A⁻¹(ψ) p; ψ]`, `ψ = log_SO3(R)` (paper eq. log_mapping_SE).
pub fn log(g: &Pose) -> Vector6<f64> {
    let psi = so3::log(&g.rotation);
    join(&(so3::left_jacobian_inv(&psi) * g.translation), &psi)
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

/// The defining series `𝓑_ξ = Σₙ (−1)ⁿ Bₙ/n! ad_ξⁿ`, truncated after `terms`
/// terms (n = 0 … terms−1). A reference for [`bernoulli`]; it converges for
/// `‖ψ‖ < 2π`.
pub fn bernoulli_series(xi: &Vector6<f64>, terms: usize) -> Matrix6<f64> {
    // (−1)ⁿ Bₙ / n! for n = 0, 1, 2, … (odd n > 1 vanish).
    let adx = ad(xi);
    let mut sum = Matrix6::zeros();
    let mut power = Matrix6::identity();
    for n in 0..terms {
        sum += power * series::bernoulli_coefficient(n);
        power *= adx;
    }
    sum
}

/// `𝓑_ξ` in closed form: the inverse right Jacobian of SE(3), so that
/// `ξ̇ = 𝓑_ξ e_V` when `ġ_de = g_de ê_V`.
///
/// Block form `[[J_r⁻¹, −J_r⁻¹ Q(−b, −ψ) J_r⁻¹], [0, J_r⁻¹]]` with
/// `J_r⁻¹(ψ) = A⁻¹(−ψ)` and Barfoot's `Q`.
pub fn bernoulli(xi: &Vector6<f64>) -> Matrix6<f64> {
    let (b, psi) = split(xi);
    let jr_inv = so3::left_jacobian_inv(&(-psi));
    let q = barfoot_q(&(-b), &(-psi));
    blocks(
        &jr_inv,
        &(-(jr_inv * q * jr_inv)),
        &Matrix3::zeros(),
        &jr_inv,
    )
}

/// Barfoot's `Q(ρ, φ)`, the upper-right block of the SE(3) left Jacobian.
fn barfoot_q(rho: &Vector3<f64>, phi: &Vector3<f64>) -> Matrix3<f64> {
    let theta = phi.norm();
    let p = so3::hat(phi);
    let r = so3::hat(rho);
    let pr = p * r;
    let rp = r * p;
    let prp = pr * p;
    let pp = p * p;
    r * 0.5
        + (pr + rp + prp) * series::theta_minus_sin_over_cube(theta)
        + (pp * r + r * pp - prp * 3.0) * series::q_coefficient_2(theta)
        + (prp * p + pp * r * p) * series::q_coefficient_3(theta)
}
