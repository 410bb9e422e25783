//! Stage 1 of the safe step: the plain law's terms at one state.
//!
//! **Contract.** From `(q, q̇)` and the desired state: the pose and velocity
//! errors (`g_de`, `e_V`, `V*_d`), the wrapped law's elastic wrench and
//! potential times the constant stiffness scale (`c f_G`, `cP`; dropped if
//! they overflowed), the exact gradients of `cP` and of the passive
//! fallback's saturated `cΦ` (for the storage's rate), `M` and its
//! Cholesky factor (and `J̄` for `N > 6`), the dimensionless
//! [`conditioning`], the feed-forward weight `w` (singularity blend times
//! the reference-speed fade; 1 in regulation) with `w q̇_r`, `w q̈_r`, and
//! the Slotine–Li pass `M(wq̈_r) + C(wq̇_r) + G` and `G(q)` itself. The
//! damping `s K_d e_V` is the law's term too, but its scale `s` is set by
//! the sampled-loop budget of stage 2 ([`super::passive`]). Nothing here
//! is limited: with `w = c = 1` these are the plain law's terms bit for bit.
//!
//! Derivation: `proofs-notes/safety.md` §1 (the law), §2 (the saturated
//! potential), §6 (the blend). Tests: `control_safety::transparent_in_the_interior`,
//! `control_safety::elastic_wrench_is_the_gradient`,
//! `control_safety::singularity_sweeps_are_smooth`.

use nalgebra::{SMatrix, SVector, Vector6};

use super::layer::SafeController;
use super::{conditioning, elastic, sampled, singularity, speed};
use crate::control::law::{manipulability, Desired, Kinematics};
use crate::control::lu::Lu6;
use crate::control::redundant::Consistent;
use crate::control::velocity::acceleration_star;
use crate::control::Potential;
use crate::lie::se3;
use crate::robot::{JointTrig, SerialArm};

/// The model at one configuration, computed once per step and borrowed by
/// every stage (held by the caller: the factors are up to ~1 kB each, and a
/// stage's output that moved them would copy them).
pub(super) struct Model<'a, const N: usize> {
    /// The sines and cosines of `q`.
    pub trig: &'a JointTrig<N>,
    /// The pose and velocity errors `g_de`, `e_V`, `V*_d`.
    pub k: &'a Kinematics,
    /// The body Jacobian `J_b` and `J̇_b`.
    pub jb: &'a SMatrix<f64, 6, N>,
    pub jdot: &'a SMatrix<f64, 6, N>,
    /// `M(q)` (kg·m²) and its Cholesky factor, `None` if not positive definite.
    pub m: &'a SMatrix<f64, N, N>,
    pub chol: Option<&'a sampled::JointCholesky<N>>,
    /// `N > 6`: the dynamically consistent inverse.
    pub consistent: Option<&'a Consistent<N>>,
}

/// The plain law's terms at one state (stage 1's output).
pub(super) struct LawTerms<const N: usize> {
    /// The passive fallback's saturated potential and wrench.
    pub el: elastic::Elastic,
    /// The wrapped law's wrench `c f_G` (body frame; N, N·m) and potential
    /// `cP` (J); zero if they overflowed.
    pub f_law: Vector6<f64>,
    pub p_law: f64,
    /// Exact gradients of `cP` and `cΦ` (body frame; N, N·m).
    pub grad_law: Vector6<f64>,
    pub grad_sat: Vector6<f64>,
    /// The dimensionless conditioning of `J_b`.
    pub cond: f64,
    /// The singularity part of the feed-forward weight, and the whole `w`.
    pub sing_w: f64,
    pub w: f64,
    /// `w q̇_r` (rad/s); zero when `w = 0`.
    pub qd_r: SVector<f64, N>,
    /// `ẇ q̇_r` (rad/s²): with `w q̈_r`, the rate of `w q̇_r`; zero while
    /// `w` is constant (regulation, away from the blend and the speed fade).
    pub qd_r_drift: SVector<f64, N>,
    /// `M(wq̈_r) + C(wq̇_r) + G` (N·m).
    pub id: SVector<f64, N>,
    /// `G(q)` (N·m).
    pub gravity: SVector<f64, N>,
    /// `G_arm(q)`, without the payload (N·m): `gravity` without one.
    pub arm_gravity: SVector<f64, N>,
    /// The feed-forward wrench `F_ff` (body frame; N, N·m), if one is set.
    pub wrench: Option<Vector6<f64>>,
}

/// The arm's characteristic length (m) for the conditioning measure, or 1
/// if it is not a positive finite number.
#[inline(always)]
fn length_scale<const N: usize>(arm: &SerialArm<N>) -> f64 {
    let length = arm.characteristic_length();
    if length.is_finite() && length > 0.0 {
        length
    } else {
        1.0
    }
}

impl<const N: usize> SafeController<N> {
    /// Stage 1: the plain law's terms at `(q, q̇)` (with the `model` at `q`)
    /// for `desired` (see the [module docs](self) for the contract).
    #[inline(always)]
    pub(super) fn law_terms(
        &self,
        arm: &SerialArm<N>,
        model: &Model<'_, N>,
        qd: &SVector<f64, N>,
        desired: &Desired,
    ) -> LawTerms<N> {
        let (trig, jb, jdot, k) = (model.trig, model.jb, model.jdot, model.k);
        let potential = self.controller.potential();
        let (p, f_nominal, xi) = potential.energy_and_force_de(&k.err);
        let c = self.stiffness_scale;
        let el = self
            .saturation
            .apply(potential, &k.err, &xi, p, &f_nominal, c);
        // The force cap: the law of the capped potential P_cap.
        let (p_cap, f_cap) = match &self.cap {
            Some(cap) => {
                let capped = cap
                    .saturation
                    .apply(potential, &k.err, &xi, p, &f_nominal, 1.0);
                (capped.potential, capped.force)
            }
            None => (p, f_nominal),
        };
        // The wrapped law's wrench and potential, with the stiffness scale;
        // an overflowed one (targets beyond ~1e150 m) is dropped.
        let (f_law, p_law) = if el.dropped {
            (Vector6::zeros(), 0.0)
        } else if c == 1.0 {
            (f_cap, p_cap)
        } else {
            (f_cap * c, p_cap * c)
        };
        // Exact gradients of cP and cΦ, for the storage's rate: the
        // published GIC-2's wrench is not one (`proofs-notes/control.md` §4).
        let (grad_law, grad_sat) = match potential {
            Potential::LieAlgebra { .. } => {
                let b = se3::bernoulli(&xi);
                (b.tr_mul(&f_law), b.tr_mul(&el.force))
            }
            _ => (f_law, el.force),
        };

        let length = length_scale(arm);
        let lu = if N == 6 { Some(Lu6::new(jb)) } else { None };
        let cond = match &lu {
            Some(lu) => conditioning(jb, lu.determinant(), length),
            None => conditioning(jb, manipulability(jb), length),
        };

        // Feed-forward: none needed in regulation; else blended on conditioning.
        let mut qd_r = SVector::<f64, N>::zeros();
        let mut qdd_r = SVector::<f64, N>::zeros();
        // d ln|det|/dt for the conditioning's rate, needed only inside the blend.
        let dlog_det = || match &lu {
            Some(lu) => (0..6).fold(0.0, |acc, i| {
                acc + lu.solve::<6>(&jdot.fixed_columns::<1>(i).into_owned())[i]
            }),
            None => {
                let jjt = jb * jb.transpose();
                let rate = jdot * jb.transpose();
                let lu = Lu6::new(&jjt);
                (0..6).fold(0.0, |acc, i| {
                    acc + lu.solve::<6>(&rate.fixed_columns::<1>(i).into_owned())[i]
                })
            }
        };
        let rates = ConditioningRate {
            jb,
            jdot,
            length,
            dlog_det,
        };
        let (sing_w, w, w_rate) = match (&lu, model.consistent) {
            (Some(lu), _) => {
                self.feedforward(cond, &rates, desired, k, &mut qd_r, &mut qdd_r, |x| {
                    lu.solve(x)
                })
            }
            (None, Some(cs)) if cs.is_factored() => {
                self.feedforward(cond, &rates, desired, k, &mut qd_r, &mut qdd_r, |x| {
                    cs.jbar(x)
                })
            }
            // No usable Λ: no feed-forward and no projection.
            _ => (0.0, 0.0, 0.0),
        };
        // ẇ q̇_r: the part of d(w q̇_r)/dt that w q̈_r leaves out.
        let qd_r_drift = if w_rate == 0.0 {
            SVector::zeros()
        } else {
            qd_r * w_rate
        };
        if w == 0.0 {
            qd_r = SVector::zeros();
            qdd_r = SVector::zeros();
        } else if w != 1.0 {
            qd_r *= w;
            qdd_r *= w;
        }
        let id = arm.inverse_dynamics_ref_at(trig, qd, &qd_r, &qdd_r);
        let gravity = arm.gravity_at(trig);
        let arm_gravity = match arm.payload() {
            Some(_) => arm.arm_gravity_at(trig),
            None => gravity,
        };
        LawTerms {
            el,
            f_law,
            p_law,
            grad_law,
            grad_sat,
            cond,
            sing_w,
            w,
            qd_r,
            qd_r_drift,
            id,
            gravity,
            arm_gravity,
            wrench: desired.has_wrench().then_some(desired.wrench),
        }
    }

    /// Weights of the feed-forward `(singularity, total, total's rate ẇ
    /// in 1/s)`, filling `q̇_r`, `q̈_r` from `solve` (`J_b⁻¹`, or `J̄` for
    /// `N > 6`) when it is used. `ẇ` is the exact rate along the motion of the
    /// weight `w(q, t)`: the conditioning's rate through the blend and `q̈_r`
    /// through the speed fade (zero where neither ramps).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn feedforward(
        &self,
        cond: f64,
        rates: &ConditioningRate<'_, N, impl Fn() -> f64>,
        desired: &Desired,
        k: &Kinematics,
        qd_r: &mut SVector<f64, N>,
        qdd_r: &mut SVector<f64, N>,
        solve: impl Fn(&Vector6<f64>) -> SVector<f64, N>,
    ) -> (f64, f64, f64) {
        if desired.is_at_rest() {
            (1.0, 1.0, 0.0)
        } else {
            let sw = singularity::blend_weight(cond, self.blend_off, self.blend_on);
            if sw > 0.0 {
                *qd_r = solve(&k.v_star);
                let vdot_star = acceleration_star(&k.err, &k.e_v, &k.v_star, &desired.acceleration);
                *qdd_r = solve(&(vdot_star - rates.jdot * *qd_r));
                // The speed fade Π(1 − ρᵢ) and its rate, factor by factor.
                let (speed_w, speed_w_rate) = qd_r
                    .iter()
                    .zip(qdd_r.iter())
                    .zip(self.limits.joint_speed().iter())
                    .fold((1.0, 0.0), |(p, p_dot), ((v, a), l)| {
                        let factor = 1.0 - speed::engagement(*v, *l);
                        let factor_rate = -speed::engagement_rate(*v, *a, *l);
                        (p * factor, p_dot * factor + p * factor_rate)
                    });
                let sw_rate = if sw < 1.0 {
                    let c_dot = singularity::conditioning_rate(
                        rates.jb,
                        rates.jdot,
                        (rates.dlog_det)(),
                        rates.length,
                        cond,
                    );
                    singularity::blend_weight_rate(cond, c_dot, self.blend_off, self.blend_on)
                } else {
                    0.0
                };
                let w_rate = match sw_rate * speed_w + sw * speed_w_rate {
                    // An overflowed reference speed: nothing to book.
                    x if x.is_finite() => x,
                    _ => 0.0,
                };
                (sw, sw * speed_w, w_rate)
            } else {
                (0.0, 0.0, 0.0)
            }
        }
    }
}

/// What the conditioning's rate needs: `J_b`, `J̇_b`, the length scale and
/// `d ln|det|/dt`, evaluated only inside the blend.
struct ConditioningRate<'a, const N: usize, D: Fn() -> f64> {
    jb: &'a SMatrix<f64, 6, N>,
    jdot: &'a SMatrix<f64, 6, N>,
    length: f64,
    dlog_det: D,
}
