//! The saturated potential `φ(P)`: quadratic potentials kept near the goal,
//! grown linearly in the error beyond a radius, so the elastic wrench stays
//! bounded and stays the exact gradient of one fixed potential.
//!
//! `φ(P) = P` for `P ≤ P₀` and `φ(P) = 2√(P₀P) − P₀` beyond, so
//! `φ'(P) = min(1, √(P₀/P))` is continuous (C¹ potential) and
//! `f_sat = c φ'(P) f_G` is the gradient of `c φ(P)` whenever `f_G` is the
//! gradient of `P` (GIC-1, GIC-2*). For a quadratic `P = ½kr²`,
//! `‖f_sat‖ = √(2kP₀)` beyond the radius `r₀ = √(2P₀/k)`: a constant pull.
//! Derivation: `proofs-notes/safety.md` §2.

use nalgebra::{Matrix3, Matrix6, SymmetricEigen, Vector6};

use crate::control::Potential;

/// The elastic part of one safe step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Elastic {
    /// `c φ(P)` (J).
    pub potential: f64,
    /// `c φ'(P) f_G`.
    pub force: Vector6<f64>,
    /// `φ'(P) ∈ [0, 1]`; 1 inside the quadratic region.
    pub scale: f64,
    /// The nominal `P` or `f_G` overflowed (targets beyond ~1e150 m): the
    /// elastic wrench was dropped.
    pub dropped: bool,
}

/// `c φ(P)`, `c φ'(P) f_G` with saturation energy `p0` (J, `+∞` = off) and
/// stiffness scale `c ∈ (0, 1]`. Bit-exact `(P, f_G)` when `P ≤ P₀` and `c = 1`.
pub(crate) fn saturate(p: f64, f_g: &Vector6<f64>, p0: f64, c: f64) -> Elastic {
    if !p.is_finite() || !f_g.iter().all(|x| x.is_finite()) {
        return Elastic {
            potential: if p0.is_finite() { f64::MAX } else { p },
            force: Vector6::zeros(),
            scale: 0.0,
            dropped: true,
        };
    }
    if p <= p0 {
        let (potential, force) = if c == 1.0 {
            (p, *f_g)
        } else {
            (c * p, f_g * c)
        };
        return Elastic {
            potential,
            force,
            scale: 1.0,
            dropped: false,
        };
    }
    let scale = libm::sqrt(p0 / p);
    Elastic {
        potential: c * (2.0 * libm::sqrt(p0 * p) - p0),
        force: f_g * (c * scale),
        scale,
        dropped: false,
    }
}

fn lambda_max3(k: &Matrix3<f64>) -> f64 {
    SymmetricEigen::new(*k).eigenvalues.max()
}

fn lambda_max6(k: &Matrix6<f64>) -> f64 {
    SymmetricEigen::new(*k).eigenvalues.max()
}

/// A stiffness `κ` with `‖f_G‖² ≤ 2κP` for GIC-1 (`max(λ_max K_p,
/// 2 λ_max K_R)`) and GIC-2 (`λ_max K_ξ`); GIC-2*'s `‖𝓑_ξᵀK_ξξ‖` carries an
/// extra `‖𝓑_ξ‖` (see `proofs-notes/safety.md` §2).
pub(crate) fn stiffness_bound(potential: &Potential) -> f64 {
    match potential {
        Potential::LieGroup { kp, kr } => lambda_max3(kp).max(2.0 * lambda_max3(kr)),
        Potential::LieAlgebra { k_xi } | Potential::LieAlgebraExact { k_xi } => lambda_max6(k_xi),
    }
}

/// `P₀ = F²/(2κ)`: the saturation energy at which `‖f_sat‖` reaches `F`
/// (GIC-1, GIC-2).
pub(crate) fn energy_for_wrench_bound(potential: &Potential, bound: f64) -> f64 {
    bound * bound / (2.0 * stiffness_bound(potential))
}
