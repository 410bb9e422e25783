//! The force cap ([`SafeController::with_max_wrench`](super::SafeController::with_max_wrench)):
//! the law's elastic wrench bounded in force and in moment by saturating
//! its potential, so the wrench stays the gradient of one fixed potential
//! and the energy argument holds unchanged.
//!
//! With the cap `(F, M)` the layer wraps the law of the saturated
//! potential `P_cap = φ_t(P_t) + φ_r(P_r)` (the saturation of
//! [`elastic`](super::elastic), `φ(P) = P` up to `P₀` and `2√(P₀P) − P₀`
//! beyond) at `P₀,t = F²/(2κ_t)`, `P₀,r = M²/(2κ_r)`: its elastic force is
//! `φ_t'∂P_t` with `‖∂P_t‖² ≤ 2κ_tP_t`, so `‖f‖ ≤ √(2κ_tP₀,t) = F`, and the
//! moment likewise `≤ M` (GIC-1 and the published GIC-2; a coupled `K_ξ`
//! is saturated as a whole at `min(F, M)`). For GIC-2* the applied wrench is
//! `𝓑_ξᵀ` of the saturated `K_ξξ`: its force is `J(ψ)ᵀ` of a force within
//! `F`, `‖J(ψ)‖ = (θ/2)/sin(θ/2)` (1 at `θ = 0`, 1.05 at 60°, π/2 at π),
//! and its moment carries a term in the position error; the cap holds for
//! it at the goal's orientation, and within that factor elsewhere.
//! Near the goal (`P_t ≤ P₀,t`, `P_r ≤ P₀,r`) the law is unchanged bit for
//! bit. For a quadratic part `½kr²` the pull beyond `r₀ = F/k` is the
//! constant `F`: a target placed behind a wall presses with at most `F`.
//!
//! The passive fallback's own saturation (the elastic bound,
//! [`DEFAULT_ELASTIC_SHARE`](super::DEFAULT_ELASTIC_SHARE)) is taken part by
//! part at the smaller `P₀`, so its potential `Φ` stays at most `P_cap` and
//! the tank's gap `c(P_cap − Φ)` stays `≥ 0` (`φ` is increasing in `P₀`).
//! Derivation: `proofs-notes/safety.md` §13.
//!
//! **Choosing the cap.** For power-and-force-limited work next to people,
//! ISO/TS 15066:2016 (Annex A, Table A.2; now in ISO 10218-2:2025 Annex A)
//! gives quasi-static contact force limits per body region, e.g. 140 N for
//! the hands and fingers and for the chest, 110 N for the abdomen,
//! 150 N for the upper arm, 160 N for the forearm, 210 N for the back and
//! shoulders, 65 N for the face; transient contact may reach twice these.
//! The cap bounds the *quasi-static* force the impedance builds up (a
//! target behind an obstacle, or a person clamped); the transient peak of
//! an impact depends on the speed and the effective mass as well (bounded
//! separately, `proofs-notes/safety.md` §14). So: the smallest quasi-static
//! limit of the regions that can be clamped, less the feed-forward wrench
//! the task asks for, e.g. `with_max_wrench(65.0, …)` where the face can
//! be reached, 110 N around the abdomen. Learning stacks cap far lower and
//! without an energy argument, by clipping the pose error (REFERENCE §10):
//! SERL at ±1 cm with `K` up to 2000 N/m (≤ 20 N per axis), CRISP at
//! 0.1 m with `K` up to 900 N/m (≤ 90 N per axis); the same caps here are
//! `with_max_wrench(20.0, …)` and `with_max_wrench(90.0, …)`, as a
//! gradient. The moment: `K_R` times their rotation clips (0.05 and
//! 0.5 rad), e.g. 1.5 N·m at 30 N·m/rad. No cap by default (the plain law).

use super::elastic::Saturation;
use crate::control::Potential;

/// The cap: its bounds and the saturation of the law's potential.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ForceCap {
    /// `F` (N).
    pub force: f64,
    /// `M` (N·m).
    pub moment: f64,
    /// `P₀,t`, `P₀,r` of `P_cap`.
    pub saturation: Saturation,
}

impl ForceCap {
    /// The cap `(force, moment)` for `potential`.
    pub(crate) fn new(potential: &Potential, force: f64, moment: f64) -> Self {
        Self {
            force,
            moment,
            saturation: Saturation::for_wrench(potential, force, moment),
        }
    }
}
