//! Stage 2 of the safe step: the passive joint terms and the damping budget
//! they share with `K_d`.
//!
//! **Contract.** At `(q, q̇)`, with stage 1's `M` factor and `J_b`:
//! - the joint-speed guard `−ψ(q̇)` ([`super::speed`]) and, near the ends of
//!   the joint ranges, the barrier `−∂B/∂q` and its damping `−D_B q̇`
//!   ([`super::barrier`]); each opposes the motion or is the gradient of a
//!   fixed potential, so it is passive;
//! - for `N > 6` the null-space torque (damping or the posture task, and the
//!   barrier pushed through the null space over twice its width), projected
//!   by `I − J_bᵀJ̄ᵀ` and weighted by the singularity blend;
//! - the scale `s ∈ (0, 1]` of `K_d` such that the applied incremental
//!   damping keeps `period · λ_max(M⁻¹D) ≤ margin`, after the guard's
//!   ([`super::SPEED_GUARD_SHARE`]), the barrier damping's
//!   ([`super::RANGE_DAMPING_SHARE`]) and the null space's
//!   ([`super::NULL_SPACE_SHARE`]) shares of the margin are taken
//!   ([`super::sampled`]).
//!
//! All zero, and `s = 1`, in the interior at moderate speed and period.
//! Derivation: `proofs-notes/safety.md` §4 (the budget), §6 (the guard),
//! §7 (the null space), §8 (the barrier). Tests:
//! `control_safety::speed_guard_is_passive_and_monotone`,
//! `control_safety::total_on_finite_input` (claim 7, `sampled_rate ≤ margin`),
//! `control_safety::damping_scale_at_the_paper_start`,
//! `control_nullspace::safe_redundant_null_space_damping_is_capped`,
//! `sim_safety::storage_identity_with_the_layer_active` (the barrier acts).

use nalgebra::{SMatrix, SVector};

use super::law_terms::{LawTerms, Model};
use super::{
    barrier, impact, modal, sampled, singularity, speed, SafeController, IMPACT_BRAKE_SHARE,
    MODAL_TARGET_SHARE,
};
use super::{NULL_SPACE_SHARE, RANGE_DAMPING_SHARE, SPEED_GUARD_SHARE};

/// The damping budget's outputs.
pub(super) struct Damping<const N: usize> {
    /// Scale of `K_d`.
    pub s: f64,
    /// The speed guard's `ψ(q̇)` (applied as `−ψ`).
    pub guard: SVector<f64, N>,
    /// The barrier's damping gains `dᵢ` (applied as `−dᵢq̇ᵢ`).
    pub range: SVector<f64, N>,
    /// `period · u` of everything applied.
    pub rate: f64,
    /// `diag M⁻¹`, for the governor.
    pub minv: SVector<f64, N>,
    /// The task damping cut mode by mode, replacing `s K_d`
    /// ([`SafeController::with_modal_damping`]).
    pub kd: Option<nalgebra::Matrix6<f64>>,
    /// The impact brake's joint torque `τ_b` (N·m; zero without it,
    /// [`SafeController::with_impact_energy`]).
    pub brake: SVector<f64, N>,
}

/// The passive joint terms at one state (stage 2's output).
pub(super) struct PassiveTerms<const N: usize> {
    /// The ranges' barrier at `q`.
    pub bar: barrier::Barrier<N>,
    /// The guard, the barrier's damping gains and the scale of `K_d`.
    pub damping: Damping<N>,
    /// `N > 6`: the projected null-space torque (N·m); zero otherwise.
    pub null: SVector<f64, N>,
    /// `−∂B/∂q − D_B q̇` (N·m), zero away from the ends of the ranges.
    pub barrier_torque: SVector<f64, N>,
    /// The guard's and the barrier's torque together (N·m).
    pub joint_terms: SVector<f64, N>,
}

impl<const N: usize> SafeController<N> {
    /// Stage 2: the passive joint terms at `(q, q̇)` with stage 1's `law`
    /// (see the [module docs](self) for the contract).
    #[inline(always)]
    pub(super) fn passive_terms(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        model: &Model<'_, N>,
        law: &LawTerms<N>,
    ) -> PassiveTerms<N> {
        // The ranges' barrier.
        let limit = self.limits.torque();
        let bar = match self.limits.joint_ranges() {
            Some((lo, hi)) => barrier::Barrier::at(q, lo, hi, limit),
            None => barrier::Barrier::none(),
        };

        // Null space (N > 6): damping or posture, and the barrier through it.
        let sing_weight = singularity::blend_weight(law.cond, self.blend_off, self.blend_on);
        let (null_reserved, tau0) = self.null_space_torque(q, qd, model.chol, sing_weight);

        // Damping: guard, barrier damping, K_d scaled into the rest.
        let damping = self.damping(model.chol, model.jb, qd, &bar.engagement, null_reserved);
        let null = match (model.consistent, tau0) {
            (Some(cs), Some(t0)) if cs.is_factored() && sing_weight > 0.0 => {
                cs.project_torque(model.jb, &t0) * sing_weight
            }
            _ => SVector::zeros(),
        };

        let mut joint_terms = damping.brake - damping.guard;
        let mut barrier_torque = SVector::<f64, N>::zeros();
        if bar.engagement.iter().any(|x| *x > 0.0) {
            // Finite at absurd speeds, as the guard: beyond 1e12 limits it is clamped anyway.
            barrier_torque = (-bar.gradient - damping.range.component_mul(qd))
                .zip_map(limit, |t, l| t.clamp(-1e12 * l, 1e12 * l));
            joint_terms += barrier_torque;
        }
        PassiveTerms {
            bar,
            damping,
            null,
            barrier_torque,
            joint_terms,
        }
    }

    /// `N > 6`: the null-space torque `τ₀` before projection (the posture
    /// task or the damping `−d_eff q̇`, plus the barrier over twice its
    /// width) and the share of the sampled-loop margin its damping takes;
    /// `(0, None)` for `N = 6` or without a usable `M`.
    fn null_space_torque(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        chol: Option<&sampled::JointCholesky<N>>,
        weight: f64,
    ) -> (f64, Option<SVector<f64, N>>) {
        let Some(chol) = chol.filter(|_| N > 6 && weight > 0.0) else {
            return (0.0, None);
        };
        let mut trace = 0.0;
        for i in 0..N {
            trace += chol.inverse_diagonal(i);
        }
        // λ_max(M⁻¹(I − J_bᵀJ̄ᵀ)) ≤ λ_max(M⁻¹) ≤ tr M⁻¹.
        let cap = NULL_SPACE_SHARE * self.margin;
        let h = self.period;
        let (mut tau0, d) = match &self.posture {
            Some(p) => {
                let d = self.posture_damping;
                let u = h * d * weight * trace;
                let scale = if u <= cap { 1.0 } else { cap / u };
                (
                    -(p.k_n() * (q - p.q_n())) - (p.d_n() * qd) * scale,
                    d * scale,
                )
            }
            None => {
                let d = self.controller.null_space_damping();
                let u = h * d * weight * trace;
                let d_eff = if u <= cap { d } else { d * cap / u };
                (-(qd * d_eff), d_eff)
            }
        };
        if let Some((lo, hi)) = self.limits.joint_ranges() {
            // The barrier twice as wide, through the null space first.
            let wide = barrier::Barrier::at_width(q, lo, hi, self.limits.torque(), 2.0);
            tau0 -= wide.gradient;
        }
        (h * d * weight * trace, Some(tau0))
    }

    /// The damping budget: the speed guard `ψ` (slopes `ψᵢ' = bᵢρᵢ`), the
    /// barrier's damping gains, and `s` so that the applied incremental
    /// damping keeps `period · λ_max(M⁻¹D) ≤ margin`, with `reserved`
    /// already taken by the null space.
    fn damping(
        &self,
        chol: Option<&sampled::JointCholesky<N>>,
        jb: &SMatrix<f64, 6, N>,
        qd: &SVector<f64, N>,
        range: &SVector<f64, N>,
        reserved: f64,
    ) -> Damping<N> {
        let Some(chol) = chol else {
            // No usable inertia: no damping can be certified stable.
            return Damping {
                s: 0.0,
                guard: SVector::zeros(),
                range: SVector::zeros(),
                rate: 0.0,
                minv: SVector::repeat(f64::NAN),
                kd: None,
                brake: SVector::zeros(),
            };
        };
        let h = self.period;
        let minv = chol.inverse_diagonals();
        let speed = self.limits.joint_speed();
        let rho = qd.zip_map(speed, speed::engagement);
        let mut guard = SVector::<f64, N>::zeros();
        let mut used = 0.0;
        let total: f64 = rho.sum();
        if total > 0.0 {
            // Each engaged joint alone may use the guard's share; together no
            // more. The slope ψ' = bρ is what the sampled loop sees.
            let share = SPEED_GUARD_SHARE * self.margin / total.max(1.0);
            let limit = self.limits.torque();
            for i in 0..N {
                if rho[i] > 0.0 {
                    let b = share / (h * minv[i]);
                    // Finite at absurd speeds: beyond 1e12 limits it is clamped anyway.
                    let cap = 1e12 * limit[i];
                    guard[i] = (b * speed::guard_profile(qd[i], speed[i])).clamp(-cap, cap);
                }
            }
            used += SPEED_GUARD_SHARE * self.margin * total.min(1.0);
        }
        let mut range_gain = SVector::<f64, N>::zeros();
        let engaged: f64 = range.sum();
        if engaged > 0.0 {
            let share = RANGE_DAMPING_SHARE * self.margin / engaged.max(1.0);
            for i in 0..N {
                if range[i] > 0.0 {
                    range_gain[i] = share / (h * minv[i]) * range[i];
                }
            }
            used += RANGE_DAMPING_SHARE * self.margin * engaged.min(1.0);
        }
        let mut brake = SVector::<f64, N>::zeros();
        if let Some(e_max) = self.impact_energy {
            let avail = (self.margin - used - reserved).max(0.0);
            let beta_max = IMPACT_BRAKE_SHARE * self.margin / (3.0 * h);
            if let Some(b) = impact::brake(chol, jb, qd, e_max, beta_max, h) {
                // At most half of what the guard, the barrier and the null space left.
                let scale = if b.rate > 0.5 * avail {
                    0.5 * avail / b.rate
                } else {
                    1.0
                };
                brake = b.torque * scale;
                used += b.rate * scale;
            }
        }
        let u = h * sampled::damping_rate_bound(chol, jb, &self.kd_factor);
        let room = self.margin - used - reserved;
        let target = MODAL_TARGET_SHARE * room;
        if self.modal && u > target && target > 0.0 {
            if let Some(md) =
                modal::cut(chol, jb, self.controller.kd(), &self.kd_factor, target / h)
            {
                return Damping {
                    s: md.smallest,
                    guard,
                    range: range_gain,
                    rate: h * md.rate + used + reserved,
                    minv,
                    kd: (md.smallest < 1.0).then_some(md.kd),
                    brake,
                };
            }
        }
        let s = if u <= room { 1.0 } else { room / u };
        Damping {
            s,
            guard,
            range: range_gain,
            rate: s * u + used + reserved,
            minv,
            kd: None,
            brake,
        }
    }
}
