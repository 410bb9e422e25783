//! The saturated potential: quadratic potentials kept near the goal, grown
//! linearly in the error beyond a radius, so the elastic wrench stays
//! bounded and stays the exact gradient of one fixed potential.
//!
//! `φ(P) = P` for `P ≤ P₀` and `φ(P) = 2√(P₀P) − P₀` beyond, so
//! `φ'(P) = min(1, √(P₀/P))` is continuous (C¹ potential). The potential is
//! split into its translational and rotational parts where it separates
//! (GIC-1 always; GIC-2 and GIC-2* for a block-diagonal `K_ξ`),
//! `P = P_t + P_r`, and saturated part by part:
//! `V_sat = c(φ_t(P_t) + φ_r(P_r))`, whose gradient is
//! `c(φ_t' ∂P_t + φ_r' ∂P_r)`: the exact gradient whenever `∂P_t`, `∂P_r`
//! are (GIC-1, GIC-2*). A large rotation error then does not weaken the
//! translational pull, nor the converse. A coupled `K_ξ` is saturated as one
//! `φ(P)`. For a quadratic part `½kr²` the pull beyond its radius
//! `r₀ = √(2P₀/k)` is the constant `√(2kP₀)`.
//! Derivation: `proofs-notes/safety.md` §2.

use nalgebra::{Matrix3, Matrix6, SymmetricEigen, Vector6};

use crate::control::potential::ConfigError;
use crate::control::velocity::{bottom, join, top};
use crate::control::Potential;
use crate::lie::se3;

/// The elastic part of one safe step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Elastic {
    /// `c(φ_t(P_t) + φ_r(P_r))`, or `c φ(P)` (J).
    pub potential: f64,
    /// Its gradient, the applied elastic wrench.
    pub force: Vector6<f64>,
    /// The smaller `φ'` of the parts, in `[0, 1]`; 1 inside the quadratic
    /// region.
    pub scale: f64,
    /// The nominal `P` or `f_G` overflowed (targets beyond ~1e150 m): the
    /// elastic wrench was dropped.
    pub dropped: bool,
}

/// The saturation energies, fixed at construction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Saturation {
    /// `P₀` of the translational and the rotational part.
    Split([f64; 2]),
    /// One `P₀` for a potential that does not separate (coupled `K_ξ`).
    Joint(f64),
}

fn lambda_max3(k: &Matrix3<f64>) -> f64 {
    SymmetricEigen::new(*k).eigenvalues.max()
}

fn lambda_max6(k: &Matrix6<f64>) -> f64 {
    SymmetricEigen::new(*k).eigenvalues.max()
}

/// The blocks `(K_b, K_ψ)` of a block-diagonal `K_ξ`, or `None` if the
/// off-diagonal blocks are not exactly zero.
fn blocks(k_xi: &Matrix6<f64>) -> Option<(Matrix3<f64>, Matrix3<f64>)> {
    let off = k_xi.fixed_view::<3, 3>(0, 3);
    off.iter().all(|x| *x == 0.0).then(|| {
        (
            k_xi.fixed_view::<3, 3>(0, 0).into_owned(),
            k_xi.fixed_view::<3, 3>(3, 3).into_owned(),
        )
    })
}

/// `φ(P)` and `φ'(P)` for saturation energy `p0`.
fn phi(p: f64, p0: f64) -> (f64, f64) {
    if p <= p0 {
        (p, 1.0)
    } else {
        (2.0 * libm::sqrt(p0 * p) - p0, libm::sqrt(p0 / p))
    }
}

impl Saturation {
    /// Saturation energies so that, for GIC-1 and GIC-2, the elastic force
    /// stays within `bound` (N) and the elastic moment within `bound` (N·m):
    /// each part at `P₀ = bound²/(2κ_part)` with `‖∂P_part‖² ≤ 2κ_part P_part`
    /// (`κ = λ_max K_p`, `2λ_max K_R`; `λ_max K_b`, `λ_max K_ψ`); a coupled
    /// `K_ξ` gets `bound²/(2λ_max K_ξ)` for the whole wrench. `+∞` turns the
    /// saturation off.
    pub(crate) fn for_bound(potential: &Potential, bound: f64) -> Self {
        let sq = bound * bound;
        let split = |kt: f64, kr: f64| Self::Split([sq / (2.0 * kt), sq / (2.0 * kr)]);
        match potential {
            Potential::LieGroup { kp, kr } => split(lambda_max3(kp), 2.0 * lambda_max3(kr)),
            Potential::LieAlgebra { k_xi } | Potential::LieAlgebraExact { k_xi } => {
                match blocks(k_xi) {
                    Some((kb, kpsi)) => split(lambda_max3(&kb), lambda_max3(&kpsi)),
                    None => Self::Joint(bound * bound / (2.0 * lambda_max6(k_xi))),
                }
            }
        }
    }

    /// Saturation energies so that, for GIC-1 and GIC-2, the elastic force
    /// stays within `force` (N) and the elastic moment within `moment`
    /// (N·m): [`Saturation::for_bound`] with a bound per part. A coupled
    /// `K_ξ` is saturated as a whole at the smaller of the two.
    pub(crate) fn for_wrench(potential: &Potential, force: f64, moment: f64) -> Self {
        match Self::for_bound(potential, 1.0) {
            Self::Split([t, r]) => Self::Split([t * force * force, r * moment * moment]),
            Self::Joint(p0) => {
                let b = force.min(moment);
                Self::Joint(p0 * b * b)
            }
        }
    }

    /// Part by part the smaller saturation energy of `self` and `other`
    /// (both built for the same potential): `φ` is increasing in `P₀`, so
    /// the result's potential is at most either's.
    pub(crate) fn tighter(&self, other: &Self) -> Self {
        match (self, other) {
            (Self::Split([a, b]), Self::Split([c, d])) => Self::Split([a.min(*c), b.min(*d)]),
            (Self::Joint(a), Self::Joint(b)) => Self::Joint(a.min(*b)),
            // Not built for the same potential: the smaller overall energy.
            _ => Self::Joint(self.energy().min(other.energy())),
        }
    }

    /// The energy (J) below which the potential is unmodified: the smaller
    /// part's `P₀` (each part is at most the whole potential).
    pub(crate) fn energy(&self) -> f64 {
        match self {
            Self::Split([a, b]) => a.min(*b),
            Self::Joint(p0) => *p0,
        }
    }

    /// The saturated potential and its gradient at the configuration error
    /// `err` (with `ξ = log(g_de)` for the Lie-algebra potentials), from the
    /// nominal `(P, f_G)` of `potential` there, with the
    /// constant stiffness scale `c ∈ (0, 1]`. Bit for bit `(P, f_G)` when no
    /// part is beyond its `P₀` and `c = 1`.
    pub(crate) fn apply(
        &self,
        potential: &Potential,
        err: &ConfigError,
        xi: &Vector6<f64>,
        p: f64,
        f_g: &Vector6<f64>,
        c: f64,
    ) -> Elastic {
        if !p.is_finite() || !f_g.iter().all(|x| x.is_finite()) {
            return Elastic {
                potential: if self.energy().is_finite() {
                    f64::MAX
                } else {
                    p
                },
                force: Vector6::zeros(),
                scale: 0.0,
                dropped: true,
            };
        }
        let (potential_sat, force, scale) = match (self, potential) {
            (Self::Split([p0t, p0r]), Potential::LieGroup { kp, kr }) => {
                let pt = 0.5 * err.p_de.dot(&(kp * err.p_de));
                let pr = 0.5 * (err.w * kr).dot(&err.w);
                let ((vt, st), (vr, sr)) = (phi(pt, *p0t), phi(pr, *p0r));
                if st == 1.0 && sr == 1.0 {
                    (p, *f_g, 1.0)
                } else {
                    // f_G1 = [∂P_t; ∂P_r] row block by row block.
                    (
                        vt + vr,
                        join(&(top(f_g) * st), &(bottom(f_g) * sr)),
                        st.min(sr),
                    )
                }
            }
            (
                Self::Split([p0t, p0r]),
                Potential::LieAlgebra { k_xi } | Potential::LieAlgebraExact { k_xi },
            ) => {
                let (b, psi) = (top(xi), bottom(xi));
                let kb = k_xi.fixed_view::<3, 3>(0, 0);
                let kpsi = k_xi.fixed_view::<3, 3>(3, 3);
                let (gb, gpsi) = (kb * b, kpsi * psi);
                let ((vt, st), (vr, sr)) =
                    (phi(0.5 * b.dot(&gb), *p0t), phi(0.5 * psi.dot(&gpsi), *p0r));
                if st == 1.0 && sr == 1.0 {
                    (p, *f_g, 1.0)
                } else {
                    let scaled = join(&(gb * st), &(gpsi * sr));
                    let force = match potential {
                        // f_G2* = 𝓑_ξᵀK_ξξ, linear in K_ξξ.
                        Potential::LieAlgebraExact { .. } => se3::bernoulli(xi).tr_mul(&scaled),
                        _ => scaled,
                    };
                    (vt + vr, force, st.min(sr))
                }
            }
            (Self::Joint(p0), _) => {
                let (v, s) = phi(p, *p0);
                if s == 1.0 {
                    (p, *f_g, 1.0)
                } else {
                    (v, f_g * s, s)
                }
            }
        };
        let (potential_sat, force) = if c == 1.0 {
            (potential_sat, force)
        } else {
            (c * potential_sat, force * c)
        };
        Elastic {
            potential: potential_sat,
            force,
            scale,
            dropped: false,
        }
    }
}

/// A stiffness `κ` with `‖f_G‖² ≤ 2κP` for GIC-1 (`max(λ_max K_p,
/// 2 λ_max K_R)`) and GIC-2 (`λ_max K_ξ`); GIC-2*'s `‖𝓑_ξᵀK_ξξ‖` carries an
/// extra `‖𝓑_ξ‖` (see `proofs-notes/safety.md` §2). Also the stiffest
/// direction for the sampled loop's stiffness check.
pub(crate) fn stiffness_bound(potential: &Potential) -> f64 {
    match potential {
        Potential::LieGroup { kp, kr } => lambda_max3(kp).max(2.0 * lambda_max3(kr)),
        Potential::LieAlgebra { k_xi } | Potential::LieAlgebraExact { k_xi } => lambda_max6(k_xi),
    }
}
