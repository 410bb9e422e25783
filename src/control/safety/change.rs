//! Stage 0 of [`SafeController::step`]: run-time changes of the target and
//! of the gains, paid from the tank
//! ([`SafeController::set_controller`]; issue 23.2).
//!
//! **What a change costs.** The storage `V = ½ėᵀMė + cP + B` holds the
//! potential of the applied target `g_a` and the applied gains. Between two
//! steps the tank books `V̇` under the desired velocity `V_d`, so the target
//! it accounts for at the next step is the previous applied one carried by
//! `V_d` over one period, `ĝ = g_a·exp(h V_d)` (`g_a` itself at rest). A
//! requested target `g_r ≠ ĝ` or new gains change `V` at the current pose
//! `g` by `ΔV = cP_new(g, g_new) − cP_old(g, ĝ)` (the layer's own potential:
//! the stiffness scale `c` and the force cap included); the kinetic and
//! barrier terms do not change (a jump of `V_d` is not paid: at-rest and
//! smoothly moving targets have none).
//!
//! **Contract.** `ΔV` is taken from the tank's content `F`, which keeps at
//! least [`TANK_LOW_SHARE`](super::TANK_LOW_SHARE) of the reserve (so the
//! main law is not blended away by a change): the applied target moves along
//! the geodesic `ĝ·exp(t·log(ĝ⁻¹g_r))` and the gains along the segment
//! `(1 − t)K_from + tK_to` ([`Controller`]'s gains; `P` is linear in them),
//! with the largest `t ∈ [0, 1]` whose `ΔV(t)` the tank can pay (the whole
//! change when it can: then the step is bit for bit the step toward `g_r`
//! with the new gains). A release (`ΔV < 0`) fills the tank up to the
//! reserve; the rest is spilled (`SafeStep::change_spill`). So `V + F`
//! (`+` the spill) is the same before and after the change at the current
//! state, and `F` never drops below `min(F, TANK_LOW_SHARE·reserve)`.
//! The rest of the change is paid at the following steps, as the damping
//! refills the tank: the applied target and gains reach the requested ones
//! once the arm has dissipated what was paid (`tests/sim_safety_change.rs`
//! measures the times). Potentials of different kinds are switched whole
//! (no segment between them). The stiffness scale `c` of
//! [`SafeController::new`]'s arm check is kept. Derivation:
//! `proofs-notes/safety.md` §16.

use nalgebra::Vector6;

use super::layer::GainChange;
use super::{elastic, force_cap, sampled, SafeController, TANK_LOW_SHARE};
use crate::control::potential::ConfigError;
use crate::control::{Controller, Desired};
use crate::lie::se3::{self, Pose};
use crate::robot::SerialArm;

/// What stage 0 decided: the layer to evaluate (with the applied gains), the
/// applied target, the tank content after paying, and what was paid.
pub(super) struct Plan<const N: usize> {
    /// The layer with the applied gains (`None`: unchanged).
    pub layer: Option<SafeController<N>>,
    pub target: Pose,
    /// The tank content after paying (`None`: unchanged).
    pub tank: Option<f64>,
    /// `ΔV` (J).
    pub energy: f64,
    /// What a release could not put into the full tank (J, ≥ 0).
    pub spill: f64,
    /// Whether the applied target or gains still differ from the requested.
    pub pending: bool,
}

/// Bisection steps for the share `t` of a change the tank can pay.
const SHARE_STEPS: usize = 40;

impl<const N: usize> SafeController<N> {
    /// This layer with `controller` as the applied law: every term derived
    /// from its gains rebuilt (`K_d`'s factor and `λ_min`, `κ`, the
    /// fallback's saturation and the force cap for the same bounds); the
    /// state (tank, previous torque, pending changes) kept. `None` if `K_d`
    /// does not factor (never for a [`Controller::new`] one).
    pub(super) fn with_law(&self, controller: Controller) -> Option<Self> {
        let kd_factor = sampled::KdFactor::new(controller.kd())?;
        let mut s = *self;
        s.controller = controller;
        s.kd_factor = kd_factor;
        s.stiffness = elastic::stiffness_bound(controller.potential());
        s.kd_min = nalgebra::SymmetricEigen::new(*controller.kd())
            .eigenvalues
            .min();
        s.saturation = elastic::Saturation::for_bound(controller.potential(), self.elastic_bound);
        if let Some(cap) = &self.cap {
            let c = force_cap::ForceCap::new(controller.potential(), cap.force, cap.moment);
            s.saturation = s.saturation.tighter(&c.saturation);
            s.cap = Some(c);
        }
        Some(s)
    }

    /// `cP` of the layer's law (`P_cap` with a force cap) at the error `err`
    /// (J): the potential part of the storage, as stage 1 computes it.
    pub(super) fn law_potential(&self, err: &ConfigError) -> f64 {
        let potential = self.controller.potential();
        let (p, f, xi) = potential.energy_and_force_de(err);
        let c = self.stiffness_scale;
        let el = self.saturation.apply(potential, err, &xi, p, &f, c);
        if el.dropped {
            return 0.0;
        }
        let p_cap = match &self.cap {
            Some(cap) => {
                cap.saturation
                    .apply(potential, err, &xi, p, &f, 1.0)
                    .potential
            }
            None => p,
        };
        if c == 1.0 {
            p_cap
        } else {
            p_cap * c
        }
    }

    /// The target the storage holds at this step: the previous applied one
    /// carried by its desired velocity over one period.
    fn held_target(&self) -> Option<Pose> {
        self.applied.map(|(pose, v)| {
            if v == Vector6::zeros() {
                pose
            } else {
                pose * se3::exp(&(v * self.period))
            }
        })
    }

    /// Stage 0: what of the requested target (`desired.pose`) and gains
    /// (`set_controller`) the tank pays for at `q`. Mutates nothing.
    pub(super) fn plan_change(
        &self,
        arm: &SerialArm<N>,
        q: &nalgebra::SVector<f64, N>,
        desired: &Desired,
    ) -> Plan<N> {
        let requested = desired.pose;
        let unchanged = Plan {
            layer: None,
            target: requested,
            tank: None,
            energy: 0.0,
            spill: 0.0,
            pending: false,
        };
        // Before the first step nothing is stored yet: take the target as is.
        let (Some(held), Some(content)) = (self.held_target(), self.tank) else {
            return unchanged;
        };
        if held == requested && self.gains.is_none() {
            return unchanged;
        }
        let xi = se3::log(&(held.inverse() * requested));
        // A held target or a path that overflowed (a V_d near f64::MAX):
        // nothing to pay along, take the request as is (totality).
        let finite = |p: &Pose| {
            p.rotation().matrix().iter().all(|x| x.is_finite())
                && p.translation().iter().all(|x| x.is_finite())
        };
        if !(finite(&held) && xi.iter().all(|x| x.is_finite())) {
            return Plan {
                pending: false,
                ..unchanged
            };
        }
        let g = arm.forward_kinematics(q);
        let p0 = self.law_potential(&ConfigError::new(&g, &held));
        // The applied law and target at share t of the change.
        let at = |t: f64| -> (Option<Self>, Pose, f64) {
            let pose = if t >= 1.0 {
                requested
            } else {
                held * se3::exp(&(xi * t))
            };
            let layer = self.gains.and_then(|gc| {
                let s = gc.t + t * (1.0 - gc.t);
                let law = if s >= 1.0 {
                    Some(gc.to)
                } else {
                    gc.from.blend(&gc.to, s)
                };
                // Different kinds of potential: the current law until t = 1.
                law.and_then(|c| self.with_law(c))
            });
            let p = layer
                .as_ref()
                .unwrap_or(self)
                .law_potential(&ConfigError::new(&g, &pose));
            (layer, pose, p - p0)
        };
        let budget = (content - TANK_LOW_SHARE * self.reserve).max(0.0);
        let full = at(1.0);
        let (t, (layer, pose, cost)) = if full.2 <= budget || full.2.is_nan() {
            (1.0, full)
        } else {
            let (mut lo, mut hi) = (0.0, 1.0);
            for _ in 0..SHARE_STEPS {
                let mid = 0.5 * (lo + hi);
                if at(mid).2 <= budget {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            (lo, at(lo))
        };
        // A NaN cost (an absurd state) is not paid.
        let cost = if cost.is_finite() { cost } else { 0.0 };
        let after = content - cost;
        let (tank, spill) = if after > self.reserve {
            (self.reserve.max(content), after - self.reserve.max(content))
        } else {
            (after, 0.0)
        };
        // The gains' share reached: a kind switch counts only when whole.
        let layer = layer.map(|mut l| {
            l.gains = self.gains.and_then(|gc| {
                let s = gc.t + t * (1.0 - gc.t);
                if s >= 1.0 {
                    None
                } else if gc.from.blend(&gc.to, s).is_some() {
                    Some(GainChange { t: s, ..gc })
                } else {
                    Some(gc)
                }
            });
            l
        });
        let gains_pending = match &layer {
            Some(l) => l.gains.is_some(),
            None => self.gains.is_some() && t < 1.0,
        };
        Plan {
            layer,
            target: pose,
            tank: Some(tank),
            energy: cost,
            spill,
            pending: t < 1.0 || gains_pending,
        }
    }
}
