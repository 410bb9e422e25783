//! The energy tank: the layer's bookkeeping of the energy its limits add to
//! or take from the closed loop, so that clipping, the governor and the
//! rest of the layer's non-passive terms keep a storage function.
//!
//! The layer stores `F` (J), the tank's content relative to the storage
//! `V = ½ėᵀMė + cP + B` of the plain law (with the joint-range barrier `B`):
//! `Ḟ = −V̇` for the power the layer's own torque puts into `V` (the model's
//! power balance, so the work of a payload or a contact is not booked: the
//! loop stays passive at that port), so `V + F` changes only by what the
//! tank spills at its top and by that external work. Its level is `T = F + c(P − Φ)`, with `Φ` the
//! saturated potential of the passive fallback, whose own storage
//! `V_sat = V − c(P − Φ)` makes `V_sat + T = V + F`: `T` is the energy the
//! layer may still spend beyond the passive law. The layer keeps `T ≥ 0` by
//! blending toward the passive law (which never draws on the tank) as `T`
//! falls below [`TANK_LOW_SHARE`] of the reserve, and caps `F` at the
//! reserve (`T ≤ reserve + c(P − Φ)`). Derivation:
//! `proofs-notes/safety.md` §9.
//!
//! **Stage 4 of the safe step** (`SafeController::tank_stage`): the storage
//! `V` and the rate `V̇(τ) = ėᵀ(τ − M q̈_r^w − C q̇_r^w − G) + ∂(cP)·e_V +
//! q̇ᵀ∂B (+ posture)` for any torque, the content `F` kept in `[−gap,
//! reserve]`, the level `T = (F + gap)⁺`, and while `T < TANK_LOW_SHARE ·
//! reserve` and the main torque draws on the tank, the blend `τ = τ_pas +
//! α(τ_main − τ_pas)` toward the passive law (`super::saturation::enforce`).
//! Contract: `α ∈ [0, 1]`, `α = 1` (and the main torque unchanged bit for
//! bit) unless the tank is low and drawn on; at `T = 0` the blend draws
//! nothing; `|τᵢ| ≤ limitᵢ`. Then, after the rate limit, `Tanked::book`
//! gives `V̇` under the torque sent and the spill. Tests:
//! `sim_safety::storage_identity_with_the_layer_active`,
//! `control_nullspace::safe_redundant_energy_balance_in_regulation`,
//! `control_safety::total_on_finite_input` (`tank ≥ 0`).

use nalgebra::{SVector, Vector6};

use super::governor::Main;
use super::law_terms::{LawTerms, Model};
use super::layer::SafeController;
use super::passive::PassiveTerms;
use super::saturation;
use super::speed::smoothstep;

/// Default tank reserve (J): the most the tank holds beyond the gap
/// `c(P − Φ)`, and its starting content. Stack-of-Tasks' TSID uses 5 J.
pub const DEFAULT_TANK_RESERVE: f64 = 5.0;

/// The tank's level `T` below which the layer starts to blend toward the
/// passive law, as a share of the reserve (fully passive at `T = 0`).
pub const TANK_LOW_SHARE: f64 = 0.2;

/// The share of the reserve over which filling tapers off below the top.
pub const TANK_TOP_SHARE: f64 = 0.1;

/// The weight `α ∈ [0, 1]` of the layer's main torque against the passive
/// law's, at level `level` (J) with the reserve `reserve`, when the main
/// torque draws `p_main` (W) from the tank and the passive law `p_passive`
/// (W). 1 when the main torque fills the tank or the level is above the
/// low mark; at level 0 the largest `α` that draws nothing (`p_passive ≤
/// 0`, always so in regulation). In tracking with `w < 1` the passive law
/// can draw too (`p_passive > 0`: the moving target's work on `cΦ`, which
/// no torque refuses); then `α* = p_passive/(p_main + p_passive)`, which
/// draws at most twice the lesser of the two and keeps `α` continuous in
/// both rates (1 as `p_main → 0⁺`, 0 as `p_passive → 0⁺`), so that a
/// continuous-time run does not switch between the two laws.
pub(crate) fn weight(level: f64, reserve: f64, p_main: f64, p_passive: f64) -> f64 {
    let low = TANK_LOW_SHARE * reserve;
    if p_main <= 0.0 || level >= low {
        return 1.0;
    }
    // p_main > 0 ≥ p_passive: the mix draws nothing at α*.
    let neutral = if p_passive < 0.0 {
        (-p_passive / (p_main - p_passive)).clamp(0.0, 1.0)
    } else if p_passive > 0.0 {
        // ∞/∞ at absurd speeds: the passive law.
        match p_passive / (p_main + p_passive) {
            x if x.is_nan() => 0.0,
            x => x.clamp(0.0, 1.0),
        }
    } else {
        0.0
    };
    let open = if level > 0.0 {
        smoothstep(level / low)
    } else {
        0.0
    };
    neutral + (1.0 - neutral) * open
}

/// The spill (W, ≥ 0) at content `free` (J) when the storage changes at
/// `v_dot = V̇` (W): what flows in (`−V̇ > 0`) is kept up to the top
/// [`TANK_TOP_SHARE`] of the reserve and spilled, smoothly more, above it
/// (all of it at the reserve), so that under continuous control `Ḟ = −V̇ −
/// spill` keeps `F ≤ reserve`.
pub(crate) fn spill(v_dot: f64, free: f64, reserve: f64) -> f64 {
    let inflow = -v_dot;
    // NaN (an absurd state) spills nothing.
    if inflow.is_nan() || inflow <= 0.0 {
        return 0.0;
    }
    let band = TANK_TOP_SHARE * reserve;
    let share = smoothstep((free - (reserve - band)) / band);
    // Below the band nothing spills, even an infinite inflow (an
    // overflowed `V̇` at absurd speeds), where `∞ · 0` would be NaN.
    if share == 0.0 {
        0.0
    } else {
        inflow * share
    }
}

/// The storage's rate for any torque: `V̇(τ) = ėᵀ(τ − id) + base` (W).
pub(super) struct StorageRate<const N: usize> {
    /// `ė = q̇ − w q̇_r` (rad/s).
    e: SVector<f64, N>,
    /// `M(wq̈_r) + C(wq̇_r) + G` (N·m).
    id: SVector<f64, N>,
    /// `∂(cP)·e_V + q̇ᵀ∂B (+ posture)` (W).
    base: f64,
}

impl<const N: usize> StorageRate<N> {
    /// `V̇` (W) under the torque `tau` (N·m).
    #[inline(always)]
    pub(super) fn at(&self, tau: &SVector<f64, N>) -> f64 {
        self.e.dot(&(tau - self.id)) + self.base
    }
}

/// Stage 4's output.
pub(super) struct Tanked<const N: usize> {
    /// The torque after the blend (N·m).
    pub tau: SVector<f64, N>,
    /// The blend weight `α`.
    pub alpha: f64,
    /// The applied elastic wrench (body frame; N, N·m).
    pub f_applied: Vector6<f64>,
    /// An elastic wrench dropped, or the passive law clamped.
    pub clamped: bool,
    /// `V̇(τ)` for any torque.
    pub rate: StorageRate<N>,
    /// `V` (J).
    pub storage: f64,
    /// The content `F` (J), within `[−gap, reserve]`.
    pub content: f64,
    /// The level `T` (J), ≥ 0.
    pub level: f64,
    /// The gap's rate `d(c(P − Φ))/dt` (W).
    pub gap_rate: f64,
}

/// What the tank books for the torque sent.
pub(super) struct Booked {
    /// The tank is empty (`T = 0`) and the torque sent still draws on it
    /// (`Ṫ < 0`): the content is then held at `−gap`, outside the balance.
    pub overdrawn: bool,
    /// `V̇` (W), 0 if not representable.
    pub v_dot: f64,
    /// The spill (W), ≥ 0.
    pub spill: f64,
    /// `Ḟ = −V̇ − spill` (W), `−d(gap)/dt` while overdrawn, 0 if not
    /// representable.
    pub tank_rate: f64,
}

impl<const N: usize> Tanked<N> {
    /// `V̇`, the spill and `Ḟ` under the torque sent, `tau`, with the
    /// reserve `reserve` (J).
    #[inline(always)]
    pub(super) fn book(&self, tau: &SVector<f64, N>, reserve: f64) -> Booked {
        let v_dot = match self.rate.at(tau) {
            x if x.is_nan() => 0.0,
            x => x,
        };
        let spill = spill(v_dot, self.content, reserve);
        let overdrawn = self.level <= 0.0 && -v_dot - spill + self.gap_rate < 0.0;
        // Overdrawn, the content follows its floor −gap (the level stays 0),
        // so that an integrated content never runs below what is kept.
        let rate = if overdrawn {
            -self.gap_rate
        } else {
            -v_dot - spill
        };
        Booked {
            overdrawn,
            v_dot,
            spill,
            // inf − inf at absurd speeds: nothing booked.
            tank_rate: match rate {
                x if x.is_nan() => 0.0,
                x => x,
            },
        }
    }
}

impl<const N: usize> SafeController<N> {
    /// Stage 4: the storage, the tank's level and the blend toward the
    /// passive law while it is low, at `(q, q̇)` with the content `tank`
    /// carried from the previous step (`None`: full), from stages 1–3 (see
    /// the [module docs](self) for the contract).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(super) fn tank_stage(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tank: Option<f64>,
        model: &Model<'_, N>,
        law: &LawTerms<N>,
        passive: &PassiveTerms<N>,
        main: &Main<N>,
    ) -> Tanked<N> {
        let (el, bar, damping) = (&law.el, &passive.bar, &passive.damping);
        // The storage's rate for a torque τ: V̇ = ėᵀ(τ − id) + ∂(cP)·e_V + q̇ᵀ∂B (+ posture).
        let e = qd - law.qd_r;
        let posture_rate = match (&self.posture, N > 6) {
            (Some(pst), true) => qd.dot(&(pst.k_n() * (q - pst.q_n()))),
            _ => 0.0,
        };
        // A weight w that changes moves the reference w q̇_r by ẇ q̇_r too.
        let drift_rate = if law.qd_r_drift == SVector::<f64, N>::zeros() {
            0.0
        } else {
            -e.dot(&(model.m * law.qd_r_drift))
        };
        let base_rate =
            law.grad_law.dot(&model.k.e_v) + qd.dot(&bar.gradient) + posture_rate + drift_rate;
        let rate = StorageRate {
            e,
            id: law.id,
            base: base_rate,
        };
        let gap_rate = (law.grad_law - law.grad_sat).dot(&model.k.e_v);
        let gap = if el.dropped {
            0.0
        } else {
            law.p_law - el.potential
        };
        let kinetic = 0.5 * e.dot(&(model.m * e));
        let posture_energy = match (&self.posture, N > 6) {
            (Some(pst), true) => pst.energy(q),
            _ => 0.0,
        };
        // Not representable at absurd speeds (an infinite kinetic energy).
        let v = match kinetic + law.p_law + bar.energy + posture_energy {
            x if x.is_nan() => f64::INFINITY,
            x => x,
        };
        // The content, kept within [−gap, reserve].
        let content = match tank {
            Some(f) if f.is_finite() => f.min(self.reserve).max(-gap),
            _ => self.reserve,
        };
        let level = (content + gap).max(0.0);

        // The tank: blend toward the passive law while it is low.
        let main_tau = &main.governed.tau;
        let v_main = rate.at(main_tau);
        let mut alpha = 1.0;
        let mut tau = *main_tau;
        let mut f_applied = law.f_law;
        let mut clamped = el.dropped;
        if level < TANK_LOW_SHARE * self.reserve && v_main - gap_rate > 0.0 {
            let statics = law.gravity - model.jb.tr_mul(&law.grad_sat)
                + if bar.energy > 0.0 {
                    -bar.gradient
                } else {
                    SVector::zeros()
                };
            let damp =
                -model.jb.tr_mul(&main.damp_task) - damping.guard - damping.range.component_mul(qd)
                    + damping.brake;
            let ff = law.id - law.gravity;
            let passive_law = saturation::enforce(&statics, &damp, &ff, self.limits.torque());
            clamped |= passive_law.clamped;
            let v_passive = rate.at(&passive_law.tau);
            alpha = weight(level, self.reserve, v_main - gap_rate, v_passive - gap_rate);
            if alpha < 1.0 {
                tau = passive_law.tau + (*main_tau - passive_law.tau) * alpha;
                f_applied = law.grad_sat + (law.f_law - law.grad_sat) * alpha;
            }
        }
        Tanked {
            tau,
            alpha,
            f_applied,
            clamped,
            rate,
            storage: v,
            content,
            level,
            gap_rate,
        }
    }
}
