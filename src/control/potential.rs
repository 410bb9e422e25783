//! Error functions `Ψ`, potentials `P₁`, `P₂` and their elastic forces
//! `f_G1`, `f_G2` (published) and `f_G2*` (exact gradient of `P₂`).
//!
//! Everything here depends on `(g, g_d)` only through `g_de = g_d⁻¹ g`, which
//! makes it left-invariant: `(g_l g, g_l g_d)` gives the same values.

use nalgebra::{Matrix3, Matrix6, Rotation3, Vector3, Vector6};

use crate::lie::{se3, se3::Pose, so3};

/// The configuration error `g_de = g_d⁻¹ g`, kept in the two forms the
/// Lie-group potential needs: `W = R_de − I` computed as `R_dᵀ(R − R_d)`
/// (full relative accuracy when `R ≈ R_d`) and `p_de = R_dᵀ(p − p_d)`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ConfigError {
    /// `R_de − I = R_dᵀ(R − R_d)`.
    pub w: Matrix3<f64>,
    /// `R_de = R_dᵀ R`.
    pub r_de: Matrix3<f64>,
    /// `p_de = R_dᵀ(p − p_d)`.
    pub p_de: Vector3<f64>,
}

impl ConfigError {
    pub(crate) fn new(g: &Pose, g_d: &Pose) -> Self {
        let rdt = g_d.rotation().matrix().transpose();
        let w = rdt * (g.rotation().matrix() - g_d.rotation().matrix());
        Self {
            w,
            r_de: w + Matrix3::identity(),
            p_de: rdt * (g.translation() - g_d.translation()),
        }
    }

    /// `g_de` as a pose.
    pub(crate) fn pose(&self) -> Pose {
        Pose::new(Rotation3::from_matrix_unchecked(self.r_de), self.p_de)
    }

    /// `ξ_de = log(g_de)`.
    pub(crate) fn xi(&self) -> Vector6<f64> {
        se3::log(&self.pose())
    }
}

/// `Ψ_SO(3)(R, R_d) = tr(I − R_dᵀR)` (paper eq. error_fun_SO(3)).
///
/// Evaluated as the equal `½‖R − R_d‖²_F`, which keeps full relative
/// accuracy as `R → R_d` where `3 − tr(R_dᵀR)` cancels.
pub fn psi_so3(r: &Rotation3<f64>, r_d: &Rotation3<f64>) -> f64 {
    0.5 * (r.matrix() - r_d.matrix()).norm_squared()
}

/// `Ψ₁(g, g_d) = Ψ_SE(3) = ½‖I − g_d⁻¹g‖²_F = Ψ_SO(3)(R, R_d) + ½‖p − p_d‖²`
/// (paper eq. error_fun_SE(3)).
pub fn psi_1(g: &Pose, g_d: &Pose) -> f64 {
    psi_so3(g.rotation(), g_d.rotation())
        + 0.5 * (g.translation() - g_d.translation()).norm_squared()
}

/// `Ψ₂(g, g_d) = ½‖ξ_de‖² = ½‖ψ_de‖² + ½‖b_de‖²`, `ξ_de = log(g_d⁻¹g)`
/// (paper eq. error_function_SE3_algebra).
pub fn psi_2(g: &Pose, g_d: &Pose) -> f64 {
    0.5 * ConfigError::new(g, g_d).xi().norm_squared()
}

/// `P₁(g, g_d) = tr(K_R(I − R_dᵀR)) + ½(p − p_d)ᵀ R_d K_p R_dᵀ (p − p_d)`
/// (paper eq. potential_lie_group). `K_p`, `K_R` symmetric positive definite.
///
/// The rotational term is evaluated as the equal `½ tr(W K_R Wᵀ)`,
/// `W = R_de − I = R_dᵀ(R − R_d)` (a sum of non-negative terms, accurate
/// near `R = R_d`).
pub fn p_1(g: &Pose, g_d: &Pose, kp: &Matrix3<f64>, kr: &Matrix3<f64>) -> f64 {
    p_1_de(&ConfigError::new(g, g_d), kp, kr)
}

/// [`p_1`] from `g_de`: `E = R_d W` with `R_d` orthogonal, so
/// `tr(E K_R Eᵀ) = tr(W K_R Wᵀ)`, and `(p − p_d)ᵀR_d K_p R_dᵀ(p − p_d) = p_deᵀK_p p_de`.
pub(crate) fn p_1_de(c: &ConfigError, kp: &Matrix3<f64>, kr: &Matrix3<f64>) -> f64 {
    0.5 * ((c.w * kr).dot(&c.w) + c.p_de.dot(&(kp * c.p_de)))
}

/// `P₂(g, g_d) = ½ ξ_deᵀ K_ξ ξ_de`, `ξ_de = log(g_d⁻¹g)` (paper eq.
/// potential_lie_algebra). `K_ξ` symmetric positive definite.
pub fn p_2(g: &Pose, g_d: &Pose, k_xi: &Matrix6<f64>) -> f64 {
    p_2_xi(&ConfigError::new(g, g_d).xi(), k_xi)
}

pub(crate) fn p_2_xi(xi: &Vector6<f64>, k_xi: &Matrix6<f64>) -> f64 {
    0.5 * xi.dot(&(k_xi * xi))
}

/// `f_G1 = [Rᵀ R_d K_p R_dᵀ (p − p_d); (K_R R_dᵀR − RᵀR_d K_R)^∨]`, the
/// elastic wrench of `P₁` (paper, the equation after eq. control_law):
/// `Ṗ₁ = f_G1ᵀ e_V` whenever `ġ_de = g_de ê_V`.
pub fn f_g1(g: &Pose, g_d: &Pose, kp: &Matrix3<f64>, kr: &Matrix3<f64>) -> Vector6<f64> {
    f_g1_de(&ConfigError::new(g, g_d), kp, kr)
}

pub(crate) fn f_g1_de(c: &ConfigError, kp: &Matrix3<f64>, kr: &Matrix3<f64>) -> Vector6<f64> {
    let f_p = c.r_de.transpose() * (kp * c.p_de);
    // K_R R_de − R_deᵀ K_R = K_R W − Wᵀ K_R exactly (the K_R·I terms cancel),
    // and W = R_de − I is accurate near the target where R_de is not.
    let f_r = so3::vee(&(kr * c.w - c.w.transpose() * kr));
    Vector6::new(f_p.x, f_p.y, f_p.z, f_r.x, f_r.y, f_r.z)
}

/// `f_G2 = K_ξ ξ_de`, the elastic wrench of GIC-2 as published (paper, the
/// equation after eq. control_law).
///
/// Not the gradient of `P₂` on SE(3): `Ṗ₂ − f_G2ᵀ e_V = ξᵀK_ξ(𝓑_ξ − I)e_V`
/// (see `proofs-notes/control.md`); use [`f_g2_exact`] for that.
pub fn f_g2(g: &Pose, g_d: &Pose, k_xi: &Matrix6<f64>) -> Vector6<f64> {
    f_g2_xi(&ConfigError::new(g, g_d).xi(), k_xi)
}

pub(crate) fn f_g2_xi(xi: &Vector6<f64>, k_xi: &Matrix6<f64>) -> Vector6<f64> {
    k_xi * xi
}

/// `f_G2* = 𝓑_ξᵀ K_ξ ξ_de`, the exact gradient of `P₂`: `Ṗ₂ = f_G2*ᵀ e_V`
/// whenever `ġ_de = g_de ê_V`, because `ξ̇_de = 𝓑_ξ e_V`.
pub fn f_g2_exact(g: &Pose, g_d: &Pose, k_xi: &Matrix6<f64>) -> Vector6<f64> {
    f_g2_exact_xi(&ConfigError::new(g, g_d).xi(), k_xi)
}

pub(crate) fn f_g2_exact_xi(xi: &Vector6<f64>, k_xi: &Matrix6<f64>) -> Vector6<f64> {
    se3::bernoulli(xi).tr_mul(&(k_xi * xi))
}

/// The stiffness part of a controller: which potential, with its gains.
///
/// Gains must be symmetric positive definite; [`Controller::new`](super::Controller::new)
/// checks that. The free functions ([`p_1`], [`f_g1`], …) take gains as given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Potential {
    /// `P₁` on the Lie group (GIC-1), force [`f_g1`].
    LieGroup {
        /// Translational stiffness `K_p` (N/m).
        kp: Matrix3<f64>,
        /// Rotational stiffness `K_R` (N·m: the moment per unit of the
        /// dimensionless `Ψ_SO(3) = tr(I − R_dᵀR)`; `≈ K_R` N·m/rad for
        /// small angles, where the moment is `K_R` times the angle).
        kr: Matrix3<f64>,
    },
    /// `P₂` on the Lie algebra with the published force [`f_g2`] (GIC-2).
    LieAlgebra {
        /// Stiffness `K_ξ` on `ξ = [b; ψ]` (translation first): N/m on the
        /// `b` block, N·m/rad on the `ψ` block, N/rad off the diagonal.
        k_xi: Matrix6<f64>,
    },
    /// `P₂` on the Lie algebra with its exact gradient [`f_g2_exact`] (GIC-2*).
    LieAlgebraExact {
        /// Stiffness `K_ξ` (translation first; units as for [`Potential::LieAlgebra`]).
        k_xi: Matrix6<f64>,
    },
}

fn blkdiag(kb: &Matrix3<f64>, kpsi: &Matrix3<f64>) -> Matrix6<f64> {
    let mut k = Matrix6::zeros();
    k.fixed_view_mut::<3, 3>(0, 0).copy_from(kb);
    k.fixed_view_mut::<3, 3>(3, 3).copy_from(kpsi);
    k
}

impl Potential {
    /// GIC-1: `P₁` with `K_p` (N/m), `K_R` (N·m).
    pub fn lie_group(kp: Matrix3<f64>, kr: Matrix3<f64>) -> Self {
        Self::LieGroup { kp, kr }
    }

    /// GIC-2 as published: `P₂` with `K_ξ = blkdiag(K_b, K_ψ)` (`K_b` in
    /// N/m, `K_ψ` in N·m/rad) and `f_G2 = K_ξ ξ`. Checked by
    /// [`Controller::new`](super::Controller::new), which names a bad block
    /// as [`Gain::Kb`](super::Gain::Kb) or [`Gain::KPsi`](super::Gain::KPsi).
    pub fn lie_algebra(kb: Matrix3<f64>, kpsi: Matrix3<f64>) -> Self {
        Self::LieAlgebra {
            k_xi: blkdiag(&kb, &kpsi),
        }
    }

    /// GIC-2*: `P₂` with `K_ξ = blkdiag(K_b, K_ψ)` (units as
    /// [`Potential::lie_algebra`]) and `f_G2* = 𝓑_ξᵀ K_ξ ξ`.
    pub fn lie_algebra_exact(kb: Matrix3<f64>, kpsi: Matrix3<f64>) -> Self {
        Self::LieAlgebraExact {
            k_xi: blkdiag(&kb, &kpsi),
        }
    }

    /// The potential energy `P(g, g_d)` ([`p_1`] or [`p_2`]).
    pub fn energy(&self, g: &Pose, g_d: &Pose) -> f64 {
        self.energy_de(&ConfigError::new(g, g_d))
    }

    /// The elastic wrench `f_G(g, g_d)` ([`f_g1`], [`f_g2`] or [`f_g2_exact`]).
    pub fn force(&self, g: &Pose, g_d: &Pose) -> Vector6<f64> {
        self.force_de(&ConfigError::new(g, g_d))
    }

    /// The exact rate `Ṗ` of the potential when `ġ_de = g_de ê_V`:
    /// `f_G1ᵀ e_V` for `P₁`, `ξᵀK_ξ𝓑_ξ e_V` for `P₂` (either force).
    pub fn rate(&self, g: &Pose, g_d: &Pose, e_v: &Vector6<f64>) -> f64 {
        self.rate_de(&ConfigError::new(g, g_d), e_v)
    }

    /// `P` from a precomputed configuration error.
    pub(crate) fn energy_de(&self, c: &ConfigError) -> f64 {
        match self {
            Self::LieGroup { kp, kr } => p_1_de(c, kp, kr),
            Self::LieAlgebra { k_xi } | Self::LieAlgebraExact { k_xi } => p_2_xi(&c.xi(), k_xi),
        }
    }

    /// `f_G` from a precomputed configuration error.
    pub(crate) fn force_de(&self, c: &ConfigError) -> Vector6<f64> {
        match self {
            Self::LieGroup { kp, kr } => f_g1_de(c, kp, kr),
            Self::LieAlgebra { k_xi } => f_g2_xi(&c.xi(), k_xi),
            Self::LieAlgebraExact { k_xi } => f_g2_exact_xi(&c.xi(), k_xi),
        }
    }

    /// `(P, f_G, ξ)` from one configuration error, with one logarithm (`ξ`
    /// is `log(g_de)` for the Lie-algebra potentials, zero for GIC-1, which
    /// needs none); the force is bit-identical to [`Potential::force_de`].
    pub(crate) fn energy_and_force_de(&self, c: &ConfigError) -> (f64, Vector6<f64>, Vector6<f64>) {
        match self {
            Self::LieGroup { kp, kr } => (p_1_de(c, kp, kr), f_g1_de(c, kp, kr), Vector6::zeros()),
            Self::LieAlgebra { k_xi } => {
                let xi = c.xi();
                (p_2_xi(&xi, k_xi), f_g2_xi(&xi, k_xi), xi)
            }
            Self::LieAlgebraExact { k_xi } => {
                let xi = c.xi();
                (p_2_xi(&xi, k_xi), f_g2_exact_xi(&xi, k_xi), xi)
            }
        }
    }

    pub(crate) fn rate_de(&self, c: &ConfigError, e_v: &Vector6<f64>) -> f64 {
        match self {
            Self::LieGroup { kp, kr } => f_g1_de(c, kp, kr).dot(e_v),
            Self::LieAlgebra { k_xi } | Self::LieAlgebraExact { k_xi } => {
                f_g2_exact_xi(&c.xi(), k_xi).dot(e_v)
            }
        }
    }
}
