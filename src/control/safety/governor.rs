//! The governor: the interval of joint torque that keeps each joint within
//! its speed limit and stops it before the end of its range, in the style
//! of ros2_control's soft joint limiter (REFERENCE §9), with gains sized by
//! the sampled loop.
//!
//! On the torque net of gravity, `u = τ − G(q)`, joint `i` is allowed
//! `−kᵢ(v⁻ᵢ + q̇ᵢ) ≤ uᵢ ≤ kᵢ(v⁺ᵢ − q̇ᵢ)`: no push beyond the soft speed
//! `v⁺ᵢ` forwards (`v⁻ᵢ` backwards), a brake of slope `kᵢ` past it. The soft
//! speeds are [`GOVERNOR_SPEED_SHARE`] of the speed limit, lowered near an end of the range to
//! `k_p,i · (distance to the end − margin)`, so a joint is slowed to rest at
//! [`GOVERNOR_RANGE_MARGIN`] from the end. The slope
//! `kᵢ = `[`GOVERNOR_GAIN`]`/(h (M⁻¹)ᵢᵢ)` makes one period of the brake take
//! that share of a speed excess away (a deadbeat brake at 1, unstable at
//! 2); `k_p,i = a_i/v_i` with the braking deceleration
//! `a_i = ½τ_limit,i (M⁻¹)ᵢᵢ` stops a joint at full speed within
//! `vᵢ²/aᵢ`. Then the torque limits. Derivation: `proofs-notes/safety.md` §8.
//!
//! **Stage 3 of the safe step** (`SafeController::main_torque`): the main
//! torque `τ_des = M(wq̈_r) + C(wq̇_r) + G − J_bᵀ(c f_G + s K_d e_V) + (the
//! passive joint terms)` clamped joint by joint into the governor's
//! interval, which lies within `±τ_limit`. Contract: `|τ_main,i| ≤
//! limitᵢ`, finite for finite input (a NaN entry becomes the nearer bound),
//! and `τ_des` unchanged bit for bit where it is inside the interval.
//! Derivation: `proofs-notes/safety.md` §1, §8. Tests:
//! `control_safety::total_on_finite_input`,
//! `control_safety::transparent_in_the_interior`,
//! `sim_safety::joint_speeds_stay_within_1_2x_the_limit`,
//! `sim_safety_effective::*` (speeds ≤ 1.2×, no range stop).

use nalgebra::{SVector, Vector6};

use super::brake;
use super::law_terms::{LawTerms, Model};
use super::layer::SafeController;
use super::passive::PassiveTerms;

/// Share of a speed excess the governor's brake removes per period.
pub const GOVERNOR_GAIN: f64 = 0.5;

/// The governor's soft speed as a share of each joint's speed limit. The
/// brake rides a joint at its soft speed with an excess of about
/// `h·a/GOVERNOR_GAIN` under an acceleration `a` the decoupled brake does
/// not see (an undeclared payload, the coupling of the other joints
/// through `M⁻¹`): at the limit itself the UR5e at 500 Hz peaked at 1.038×
/// (regulation, an undeclared 1 kg payload; 1.040× with a 1000 N·m/s
/// rate). At 0.95 every run of `tests/sim_safety_rate.rs` stays within the
/// limit.
pub const GOVERNOR_SPEED_SHARE: f64 = 0.95;

/// Distance from the end of a range (rad) at which the governor brings a
/// joint to rest.
pub const GOVERNOR_RANGE_MARGIN: f64 = 0.02;

/// The allowed torque interval of each joint at one state (N·m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Governor<const N: usize> {
    lower: SVector<f64, N>,
    upper: SVector<f64, N>,
}

/// What [`Governor::apply`] did.
pub(crate) struct Governed<const N: usize> {
    pub tau: SVector<f64, N>,
    /// Some joint's torque was cut (by the governor or a torque limit).
    pub acted: bool,
}

impl<const N: usize> Governor<N> {
    /// The interval at `(q, q̇)` with gravity `g`, torque limits `limit`,
    /// speed limits `speed`, optional ranges, the diagonal of `M⁻¹`, the
    /// period `h` and the optional torque-rate limit `rate` (N·m/s; then
    /// the push toward a soft speed is also kept within the rate-aware
    /// brake's bound, [`super::brake`]).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        g: &SVector<f64, N>,
        limit: &SVector<f64, N>,
        speed: &SVector<f64, N>,
        ranges: Option<(&SVector<f64, N>, &SVector<f64, N>)>,
        minv_diag: &SVector<f64, N>,
        h: f64,
        rate: Option<&SVector<f64, N>>,
    ) -> Self {
        let mut lower = -limit;
        let mut upper = *limit;
        for i in 0..N {
            let (l, v, mi) = (limit[i], speed[i], minv_diag[i]);
            let k = GOVERNOR_GAIN / (h * mi);
            let soft = v * GOVERNOR_SPEED_SHARE;
            let (mut v_up, mut v_down) = (soft, soft);
            if let Some((lo, hi)) = ranges {
                let kp = 0.5 * l * mi / v;
                // min() drops the NaN of an infinite end.
                v_up = v_up.min(kp * (hi[i] - GOVERNOR_RANGE_MARGIN - q[i]));
                v_down = v_down.min(kp * (q[i] - lo[i] - GOVERNOR_RANGE_MARGIN));
            }
            let mut u_hi = k * (v_up - qd[i]);
            let mut u_lo = -k * (v_down + qd[i]);
            if let Some(r) = rate {
                // The brake can only ramp in at the rate: push no harder
                // than it can take back before the soft speed.
                let (up, down) = (v_up - qd[i], v_down + qd[i]);
                if up > 0.0 {
                    u_hi = u_hi.min(brake::ramp_bound(up, mi, r[i], h));
                }
                if down > 0.0 {
                    u_lo = u_lo.max(-brake::ramp_bound(down, mi, r[i], h));
                }
            }
            if u_lo > u_hi {
                // Both ends closer than their margins: hold the middle.
                let mid = 0.5 * (u_lo + u_hi);
                (u_lo, u_hi) = (mid, mid);
            }
            // The torque limits bound the result; a NaN slope (a singular M)
            // leaves the limits alone.
            if (g[i] + u_hi) < l {
                upper[i] = (g[i] + u_hi).max(-l);
            }
            if (g[i] + u_lo) > -l {
                lower[i] = (g[i] + u_lo).min(l);
            }
        }
        Self { lower, upper }
    }

    /// `tau` clamped into the interval, joint by joint.
    pub(crate) fn apply(&self, tau: &SVector<f64, N>) -> Governed<N> {
        let mut out = *tau;
        let mut acted = false;
        for i in 0..N {
            let t = tau[i].max(self.lower[i]).min(self.upper[i]);
            // A NaN entry becomes the nearer bound of the interval.
            let t = if t.is_nan() {
                self.lower[i].max(0.0).min(self.upper[i])
            } else {
                t
            };
            acted |= t != tau[i];
            out[i] = t;
        }
        Governed { tau: out, acted }
    }
}

/// Stage 3's output: the main torque and the damping it applied.
pub(super) struct Main<const N: usize> {
    /// The governed main torque, and whether it was cut.
    pub governed: Governed<N>,
    /// `s K_d e_V` (body frame; N, N·m).
    pub damp_task: Vector6<f64>,
}

impl<const N: usize> SafeController<N> {
    /// Stage 3: the main torque from stage 1's `law` and stage 2's
    /// `passive`, governed and within the torque limits (see the
    /// [module docs](self) for the contract).
    #[inline(always)]
    pub(super) fn main_torque(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        model: &Model<'_, N>,
        law: &LawTerms<N>,
        passive: &PassiveTerms<N>,
    ) -> Main<N> {
        let damp_task = match &passive.damping.kd {
            Some(kd) => kd * model.k.e_v,
            None => (self.controller.kd() * model.k.e_v) * passive.damping.s,
        };
        let mut desired_tau = law.id - model.jb.tr_mul(&(law.f_law + damp_task));
        // The feed-forward wrench J_bᵀF_ff: its power is in V̇, so the tank books it.
        if let Some(w) = &law.wrench {
            desired_tau += model.jb.tr_mul(w);
        }
        if passive.joint_terms.iter().any(|x| *x != 0.0) {
            desired_tau += passive.joint_terms;
        }
        if N > 6 {
            desired_tau += passive.null;
        }
        let governor = Governor::new(
            q,
            qd,
            &law.gravity,
            self.limits.torque(),
            self.limits.joint_speed(),
            self.limits.joint_ranges(),
            &passive.damping.minv,
            self.period,
            self.limits.torque_rate(),
        );
        Main {
            governed: governor.apply(&desired_tau),
            damp_task,
        }
    }
}
