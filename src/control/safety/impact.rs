//! The impact brake ([`SafeController::with_impact_energy`](super::SafeController::with_impact_energy)):
//! a passive limit on the tool's translational kinetic energy
//! `E = ½ v_tᵀΛ_t v_t`, so that the layer does not carry the tool into an
//! obstacle faster than an energy the user allows, whatever the sampled-loop
//! bound did to `K_d`.
//!
//! `v_t` is the translational part of the body twist `V = J_b q̇` (m/s),
//! `J_v` the three translational rows of `J_b` and `Λ_t = (J_vM⁻¹J_vᵀ +
//! εI)⁻¹` the tool's translational inertia (kg; `ε = 1e−9·tr/3` keeps it
//! finite at a singularity, where `J_vᵀΛ_tJ_v ≤ M` still holds). The brake
//! is the damper `F_b = −β(E)Λ_t v_t` at the controlled frame's origin,
//! applied as `τ_b = J_vᵀF_b`, with `β(E) = β_max·min(1, E/E_max)`:
//! - **passive**: its power `q̇ᵀτ_b = −β v_tᵀΛ_tv_t = −2βE ≤ 0`; it only
//!   ever takes energy out (and so fills the tank);
//! - **within the sampled bound**: `M⁻¹J_vᵀΛ_tJ_v` is a projector (its
//!   eigenvalues are 0 and at most 1), so the damper `βΛ_t` has rate `β`;
//!   the nonlinear profile's slope adds `2β'E ≤ 2β` below `E_max`, so the
//!   incremental rate is at most `3β(E)`; `β_max = share·margin/(3h)`, and
//!   `K_d` gets what the brake leaves of the margin;
//! - near rest (`E ≪ E_max`) it vanishes quadratically: the law's own
//!   approach is unchanged at low speed.
//!
//! Its continuous-time effect: while the elastic pull `f` drives the tool,
//! `Ė ≤ f·v_t − 2β(E)E`, so beyond `E_max` the tool's speed settles where
//! `‖f‖ ≈ β_max m v` (`m` the effective mass); at 500 Hz with the default
//! share `β_max` = 83 s⁻¹, and the paper's 65 N pull on a 5 kg tool settles
//! at 0.16 m/s.
//!
//! **Choosing `E_max`.** ISO/TS 15066:2016 Annex A (now ISO 10218-2:2025
//! Annex A) relates the transient contact force limit `F_T` (twice the
//! quasi-static limit of Table A.2) and the body region's effective spring
//! constant `k` (Table A.3) to the energy a contact may transfer,
//! `E = F_T²/(2k)`: hands and fingers 280 N, 75 N/mm → 0.52 J; forearm
//! 320 N, 40 N/mm → 1.28 J; upper arm 300 N, 30 N/mm → 1.5 J; chest
//! 280 N, 25 N/mm → 1.57 J; abdomen 220 N, 10 N/mm → 2.42 J; back and
//! shoulders 420 N, 35 N/mm → 2.52 J (the face and the skull: no transient
//! contact allowed). The smallest region the task may reach sets `E_max`
//! ([`ISO_TS_15066_HAND_ENERGY`]); the brake bounds the tool's energy, not
//! the arm's whole effective mass, so it is a guide, not a certificate.
//! Derivation: `proofs-notes/safety.md` §14.

// Triangular and Gram sums walk arrays in step; index loops say so.
#![allow(clippy::needless_range_loop)]
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use super::sampled::JointCholesky;

/// The transfer energy (J) ISO/TS 15066 allows for a transient contact
/// with the hands and fingers, the smallest of the regions for which it
/// allows one: `F_T²/(2k)` with `F_T = 2 × 140 N`, `k = 75 N/mm`.
pub const ISO_TS_15066_HAND_ENERGY: f64 = 280.0 * 280.0 / (2.0 * 75_000.0);

/// Share of the sampled-loop margin the brake may use at full strength.
pub const IMPACT_BRAKE_SHARE: f64 = 0.5;

/// The brake at one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Brake<const N: usize> {
    /// `τ_b` (N·m).
    pub torque: SVector<f64, N>,
    /// `E` (J).
    pub energy: f64,
    /// `h·3β(E)`: its share of the sampled-loop margin.
    pub rate: f64,
}

/// The brake at `q̇` with `J_b`, `M = LLᵀ`, for `E_max` (J) and `β_max`
/// (1/s, > 0); `None` where it does not act (`E = 0`) or cannot be
/// evaluated (a non-finite `Λ_t`).
pub(crate) fn brake<const N: usize>(
    chol: &JointCholesky<N>,
    jb: &SMatrix<f64, 6, N>,
    qd: &SVector<f64, N>,
    e_max: f64,
    beta_max: f64,
    h: f64,
) -> Option<Brake<N>> {
    // Y = L⁻¹J_vᵀ (N × 3), A = YᵀY = J_vM⁻¹J_vᵀ.
    let mut x = [[0.0f64; 3]; N];
    for i in 0..N {
        for j in 0..3 {
            x[i][j] = jb[(j, i)];
        }
    }
    let y = chol.solve_lower(&x);
    let a = Matrix3::from_fn(|r, c| {
        let mut acc = 0.0;
        for i in 0..N {
            acc += y[i][r] * y[i][c];
        }
        acc
    });
    let eps = 1e-9 * a.trace() / 3.0;
    let v: Vector3<f64> = jb.fixed_rows::<3>(0) * qd;
    let lambda_v = nalgebra::Cholesky::new(a + Matrix3::identity() * eps)?.solve(&v);
    let energy = 0.5 * v.dot(&lambda_v);
    if !(energy.is_finite() && energy > 0.0) {
        return None;
    }
    let beta = beta_max * (energy / e_max).min(1.0);
    let torque = jb.fixed_rows::<3>(0).tr_mul(&lambda_v) * (-beta);
    torque.iter().all(|t| t.is_finite()).then_some(Brake {
        torque,
        energy,
        rate: 3.0 * h * beta,
    })
}
