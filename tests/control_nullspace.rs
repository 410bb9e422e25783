//! Redundant arms (`N = 7`): the dynamically consistent inverse, the
//! null-space posture task and the extended Lyapunov balance
//! (`proofs-notes/control.md` §12), on a 7-joint standard-DH arm
//! (`control_common/redundant.rs`, iiwa-like) until the library has a Panda.

use crate::control_common;

use control_common::redundant::{iiwa_like, q_home};
use control_common::{blkdiag, flow};
use gic::control::{
    dynamically_consistent_inverse, ControlError, Controller, Desired, Gain, GainDefect, Posture,
    Potential, DEFAULT_NULL_SPACE_DAMPING,
};
use gic::robot::SerialArm;
use gic::se3::{self, Pose};
use nalgebra::{DMatrix, Matrix3, Matrix6, SMatrix, SVector, Vector6};

type V7 = SVector<f64, 7>;
type M7 = SMatrix<f64, 7, 7>;

/// SplitMix64, uniform in `[−r, r)`.
struct Rng(u64);

impl Rng {
    fn next(&mut self, r: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        r * ((z >> 11) as f64 / (1u64 << 52) as f64 - 1.0)
    }
    fn vec<const N: usize>(&mut self, r: f64) -> SVector<f64, N> {
        SVector::<f64, N>::from_fn(|_, _| self.next(r))
    }
    /// `A Aᵀ + 0.2 I`, entries of `A` in `[−1, 1]`, times `scale`.
    fn spd<const N: usize>(&mut self, scale: f64) -> SMatrix<f64, N, N> {
        let a = SMatrix::<f64, N, N>::from_fn(|_, _| self.next(1.0));
        (a * a.transpose() + SMatrix::<f64, N, N>::identity() * 0.2) * scale
    }
}

/// A target moving along `g_d(t) = g₀ e^{tY₁} e^{tY₂}` (as in `control_law.rs`).
struct Motion {
    g0: Pose,
    y1: Vector6<f64>,
    y2: Vector6<f64>,
}

impl Motion {
    fn at(&self, t: f64) -> Desired {
        let back = se3::adjoint(&se3::exp(&(self.y2 * -t)));
        Desired {
            pose: flow(&flow(&self.g0, &self.y1, t), &self.y2, t),
            velocity: back * self.y1 + self.y2,
            acceleration: -(se3::ad(&self.y2) * back * self.y1),
            wrench: Default::default(),
        }
    }
}

fn controllers(rng: &mut Rng) -> [(&'static str, Controller); 3] {
    let kp = rng.spd::<3>(60.0);
    let kr = rng.spd::<3>(40.0);
    let k_xi = blkdiag(&kp, &kr);
    let kd = rng.spd::<6>(20.0);
    [
        (
            "GIC-1",
            Controller::new(Potential::lie_group(kp, kr), kd).unwrap(),
        ),
        (
            "GIC-2",
            Controller::new(Potential::LieAlgebra { k_xi }, kd).unwrap(),
        ),
        (
            "GIC-2*",
            Controller::new(Potential::LieAlgebraExact { k_xi }, kd).unwrap(),
        ),
    ]
}

/// A random state near `q_home`, and a moving target near the current pose.
fn state(arm: &SerialArm<7>, rng: &mut Rng) -> (V7, V7, Motion) {
    let q = q_home() + rng.vec::<7>(0.8);
    let qd = rng.vec::<7>(1.0);
    let off = rng.vec::<6>(0.3);
    let motion = Motion {
        g0: arm.forward_kinematics(&q) * se3::exp(&off),
        y1: rng.vec::<6>(0.4),
        y2: rng.vec::<6>(0.4),
    };
    (q, qd, motion)
}

fn posture(rng: &mut Rng, stiff: bool) -> Posture<7> {
    let k = if stiff {
        rng.spd::<7>(5.0)
    } else {
        M7::zeros()
    };
    Posture::new(q_home() + rng.vec::<7>(0.5), k, rng.spd::<7>(1.0)).unwrap()
}

/// `J̄` independently: `M = LLᵀ`, `J_w = J_b L⁻ᵀ`, `J̄ = L⁻ᵀ J_w⁺` with the
/// SVD pseudo-inverse (dynamic matrices, nothing shared with the library).
fn jbar_by_svd(arm: &SerialArm<7>, q: &V7) -> SMatrix<f64, 7, 6> {
    let m = DMatrix::from_column_slice(7, 7, arm.mass_matrix(q).as_slice());
    let j = DMatrix::from_column_slice(6, 7, arm.body_jacobian(q).as_slice());
    let l = m.cholesky().unwrap().l();
    let l_inv_t = l.try_inverse().unwrap().transpose();
    let jw = &j * &l_inv_t;
    let pinv = jw.pseudo_inverse(1e-14).unwrap();
    let jbar = l_inv_t * pinv;
    SMatrix::<f64, 7, 6>::from_column_slice(jbar.as_slice())
}

/// (b) `J_b J̄ = I`, `J̄` equals the SVD-built weighted pseudo-inverse, and
/// the step's `q̇_r`, `q̈_r` are `J̄V*_d`, `J̄(V̇*_d − J̇_b q̇_r)`.
#[test]
fn jbar_is_the_mass_weighted_pseudo_inverse() {
    let arm = iiwa_like();
    let mut rng = Rng(11);
    let (mut worst_id, mut worst_svd, mut worst_ref) = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..300 {
        let (q, qd, motion) = state(&arm, &mut rng);
        let jbar = dynamically_consistent_inverse(&arm, &q).unwrap();
        let (jb, jdot) = arm.jacobian_and_derivative(&q, &qd);
        worst_id = worst_id.max((jb * jbar - Matrix6::identity()).amax());
        let svd = jbar_by_svd(&arm, &q);
        worst_svd = worst_svd.max((jbar - svd).amax() / svd.amax());
        let c = controllers(&mut rng)[0].1;
        let s = c.step(&arm, &q, &qd, &motion.at(0.2)).unwrap();
        let qd_r = svd * s.v_star;
        let qdd_r = svd * (s.vdot_star - jdot * qd_r);
        worst_ref = worst_ref
            .max((s.qd_r - qd_r).amax() / (1.0 + qd_r.amax()))
            .max((s.qdd_r - qdd_r).amax() / (1.0 + qdd_r.amax()));
    }
    println!("J J̄ − I: {worst_id:e}; J̄ vs SVD: {worst_svd:e}; q̇_r, q̈_r: {worst_ref:e}");
    assert!(worst_id <= 1e-12, "{worst_id:e}");
    assert!(worst_svd <= 1e-11, "{worst_svd:e}");
    assert!(worst_ref <= 1e-11, "{worst_ref:e}");
    // For N = 6 it is J_b⁻¹.
    let ur = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
    let q6 = Vector6::new(0.2, -0.5, 0.4, 0.6, -0.5, 0.2);
    let inv = ur.body_jacobian(&q6).try_inverse().unwrap();
    let d = dynamically_consistent_inverse(&ur, &q6).unwrap();
    assert!((d - inv).amax() <= 1e-12 * inv.amax());
}

/// (a) The operational-space acceleration does not see the null-space
/// torque: `J_bM⁻¹(I − J_bᵀJ̄ᵀ)τ₀ ≈ 0` for random `τ₀`, and the closed-loop
/// task acceleration `J_b q̈ + J̇_b q̇` with a posture task equals the one
/// without any null-space torque.
#[test]
fn null_space_torque_does_not_reach_the_task() {
    let arm = iiwa_like();
    let mut rng = Rng(12);
    let (mut worst_proj, mut worst_acc, mut moved) = (0.0f64, 0.0f64, 0.0f64);
    for i in 0..300 {
        let (q, qd, motion) = state(&arm, &mut rng);
        let m = arm.mass_matrix(&q);
        let minv = m.try_inverse().unwrap();
        let (jb, jdot) = arm.jacobian_and_derivative(&q, &qd);
        let jbar = dynamically_consistent_inverse(&arm, &q).unwrap();
        let tau0 = rng.vec::<7>(50.0);
        let null = tau0 - jb.transpose() * (jbar.transpose() * tau0);
        let seen = jb * minv * null;
        worst_proj = worst_proj.max(seen.amax() / ((jb * minv).amax() * tau0.amax()));

        let d = if i % 3 == 0 {
            Desired::at_rest(motion.at(0.0).pose)
        } else {
            motion.at(0.1)
        };
        let p = posture(&mut rng, true);
        for (name, c) in controllers(&mut rng) {
            let bare = c.with_null_space_damping(0.0).unwrap();
            let t0 = bare.torque(&arm, &q, &qd, &d).unwrap();
            let tp = c.torque_with_posture(&arm, &q, &qd, &d, &p).unwrap();
            let td = c.torque(&arm, &q, &qd, &d).unwrap();
            let acc = |tau: &V7| jb * arm.forward_dynamics(&q, &qd, tau).unwrap() + jdot * qd;
            let a0 = acc(&t0);
            for (what, t) in [("posture", tp), ("default damping", td)] {
                let a = acc(&t);
                // Relative to the task acceleration and to what the
                // null-space torque would do unprojected.
                let scale = a0.amax() + (jb * minv).amax() * (t - t0).amax();
                let rel = (a - a0).amax() / scale;
                worst_acc = worst_acc.max(rel);
                assert!(
                    rel <= 1e-12,
                    "{name}, {what}: task acceleration moved by {rel:e}"
                );
                moved = moved.max((t - t0).amax());
            }
        }
    }
    println!("J M⁻¹ N τ₀: {worst_proj:e}; task acceleration: {worst_acc:e} (null torques up to {moved:.1} N·m)");
    assert!(worst_proj <= 1e-13, "{worst_proj:e}");
    assert!(moved > 1.0, "the posture torque must be non-trivial");
}

/// The brief's balance written out from `J̄` (regulation, continuous control):
/// `Ẇ = (Ṗ − f_Gᵀe_V) − e_VᵀK_d e_V + νᵀτ₀ + q̇ᵀK_n(q − q_n)`, `ν = (I − J̄J_b)q̇`.
fn balance_from_jbar(
    arm: &SerialArm<7>,
    c: &Controller,
    q: &V7,
    qd: &V7,
    d: &Desired,
    p: &Posture<7>,
) -> f64 {
    let jb = arm.body_jacobian(q);
    let jbar = dynamically_consistent_inverse(arm, q).unwrap();
    let g = arm.forward_kinematics(q);
    let e = jb * qd; // regulation: e_V = V
    let nu = qd - jbar * (jb * qd);
    let tau0 = p.torque(q, qd);
    let defect = c.potential().rate(&g, &d.pose, &e) - c.elastic_force(&g, &d.pose).dot(&e);
    defect - e.dot(&(c.kd() * e)) + nu.dot(&tau0) + qd.dot(&(p.k_n() * (q - p.q_n())))
}

/// (c) The power balance: `lyapunov_rate_with_posture` equals a central
/// finite difference of `W = lyapunov_with_posture` along the closed-loop
/// vector field `q̈ = M⁻¹(τ − Cq̇ − G)` (and, with a moving target, along
/// the target's motion), for GIC-1, GIC-2 and GIC-2*, with and without
/// `K_n`, in regulation and tracking; in regulation it also equals the
/// balance written out from `J̄` (the brief's formula), and
/// `dissipation_rate_with_posture = (Ṗ − f_Gᵀe_V) − lyapunov_rate_with_posture`.
#[test]
fn power_balance_matches_finite_differences() {
    let arm = iiwa_like();
    let mut rng = Rng(13);
    let mut worst = [0.0f64; 2]; // regulation, tracking
    let mut worst_formula = 0.0f64;
    for i in 0..200 {
        let (q, qd, motion) = state(&arm, &mut rng);
        let tracking = i % 2 == 1;
        let at = |t: f64| {
            if tracking {
                motion.at(0.3 + t)
            } else {
                Desired::at_rest(motion.g0)
            }
        };
        let p = posture(&mut rng, i % 4 < 2);
        let default = Posture::damping(M7::identity() * DEFAULT_NULL_SPACE_DAMPING);
        for (name, c) in controllers(&mut rng) {
            for (which, p) in [("posture", &p), ("default", &default)] {
                let d = at(0.0);
                let tau = c.torque_with_posture(&arm, &q, &qd, &d, p).unwrap();
                let qdd = arm.forward_dynamics(&q, &qd, &tau).unwrap();
                let w = |s: f64| {
                    c.lyapunov_with_posture(
                        &arm,
                        &(q + qd * s + qdd * (0.5 * s * s)),
                        &(qd + qdd * s),
                        &at(s),
                        p,
                    )
                    .unwrap()
                };
                // Fourth-order central difference.
                let h = 1e-4;
                let fd = (8.0 * (w(h) - w(-h)) - (w(2.0 * h) - w(-2.0 * h))) / (12.0 * h);
                let rate = c.lyapunov_rate_with_posture(&arm, &q, &qd, &d, p).unwrap();
                let diss = c
                    .dissipation_rate_with_posture(&arm, &q, &qd, &d, p)
                    .unwrap();
                let e = c.step(&arm, &q, &qd, &d).unwrap().e_v;
                let scale = e.dot(&(c.kd() * e)) + diss.abs() + tau.amax() * qd.amax() + w(0.0);
                let rel = (rate - fd).abs() / scale;
                worst[usize::from(tracking)] = worst[usize::from(tracking)].max(rel);
                assert!(
                    rel <= 1e-9,
                    "{name}, {which}, tracking {tracking}: Ẇ {rate} vs FD {fd} ({rel:e})"
                );
                let g = arm.forward_kinematics(&q);
                let defect =
                    c.potential().rate(&g, &d.pose, &e) - c.elastic_force(&g, &d.pose).dot(&e);
                assert!((defect - rate - diss).abs() <= 1e-12 * scale);
                if name != "GIC-2" {
                    assert!(defect.abs() <= 1e-10 * scale, "{name}: defect {defect}");
                }
                if p == &default {
                    // The plain methods use the default posture.
                    assert_eq!(c.lyapunov_rate(&arm, &q, &qd, &d).unwrap(), rate);
                    assert_eq!(c.dissipation_rate(&arm, &q, &qd, &d).unwrap(), diss);
                    assert_eq!(c.torque(&arm, &q, &qd, &d).unwrap(), tau);
                }
                if !tracking {
                    let formula = balance_from_jbar(&arm, &c, &q, &qd, &d, p);
                    let r = (formula - rate).abs() / scale;
                    worst_formula = worst_formula.max(r);
                    assert!(r <= 1e-11, "{name}: formula {formula} vs {rate}");
                }
            }
        }
    }
    println!(
        "Ẇ vs FD: regulation {:e}, tracking {:e}; vs the J̄ formula {worst_formula:e}",
        worst[0], worst[1]
    );
}

/// One RK4 step of `(q, q̇, ∫dissipation)` under `c` with posture `p`.
fn rk4(
    arm: &SerialArm<7>,
    c: &Controller,
    p: &Posture<7>,
    d: &Desired,
    x: &(V7, V7, f64),
    h: f64,
) -> (V7, V7, f64) {
    let f = |q: &V7, qd: &V7| {
        let tau = c.torque_with_posture(arm, q, qd, d, p).unwrap();
        let qdd = arm.forward_dynamics(q, qd, &tau).unwrap();
        let diss = c.dissipation_rate_with_posture(arm, q, qd, d, p).unwrap();
        (*qd, qdd, diss)
    };
    let (q, qd, e) = x;
    let k1 = f(q, qd);
    let k2 = f(&(q + k1.0 * (0.5 * h)), &(qd + k1.1 * (0.5 * h)));
    let k3 = f(&(q + k2.0 * (0.5 * h)), &(qd + k2.1 * (0.5 * h)));
    let k4 = f(&(q + k3.0 * h), &(qd + k3.1 * h));
    let w = h / 6.0;
    (
        q + (k1.0 + k2.0 * 2.0 + k3.0 * 2.0 + k4.0) * w,
        qd + (k1.1 + k2.1 * 2.0 + k3.1 * 2.0 + k4.1) * w,
        e + (k1.2 + 2.0 * k2.2 + 2.0 * k3.2 + k4.2) * w,
    )
}

/// Along a simulated regulation trajectory (hand-written RK4 on the model,
/// 2 s, step 5e−5 s), `W(t) − W(0) + ∫₀ᵗ dissipation` stays at the
/// integrator's rounding, for GIC-1 and GIC-2* with a posture stiffness
/// and with the default damping only.
#[test]
fn lyapunov_identity_along_a_regulation_trajectory() {
    let arm = iiwa_like();
    let k = Matrix3::identity() * 100.0;
    let kd = Matrix6::identity() * 50.0;
    let q0 = q_home();
    let target = Desired::at_rest(
        arm.forward_kinematics(&(q0 + V7::from([0.2, -0.15, 0.1, 0.2, -0.1, 0.15, 0.1]))),
    );
    let qd0 = V7::from([0.2, -0.1, 0.3, 0.0, -0.2, 0.1, 0.4]);
    let stiff = Posture::new(
        q0 + V7::repeat(0.05),
        M7::identity() * 5.0,
        M7::identity() * 2.0,
    )
    .unwrap();
    let damping = Posture::damping(M7::identity() * DEFAULT_NULL_SPACE_DAMPING);
    for (name, c) in [
        (
            "GIC-1",
            Controller::new(Potential::lie_group(k, k), kd).unwrap(),
        ),
        (
            "GIC-2*",
            Controller::new(Potential::lie_algebra_exact(k, k), kd).unwrap(),
        ),
    ] {
        for (which, p) in [("K_n = 5", &stiff), ("damping only", &damping)] {
            let steps: usize = std::env::var("GIC_RK4_STEPS")
                .ok()
                .and_then(|s| s.parse().ok())
                .unwrap_or(40_000);
            let h = 2.0 / steps as f64;
            let mut x = (q0, qd0, 0.0);
            let w0 = c
                .lyapunov_with_posture(&arm, &x.0, &x.1, &target, p)
                .unwrap();
            let mut worst = 0.0f64;
            for _ in 0..steps {
                x = rk4(&arm, &c, p, &target, &x, h);
                let w = c
                    .lyapunov_with_posture(&arm, &x.0, &x.1, &target, p)
                    .unwrap();
                worst = worst.max((w - w0 + x.2).abs());
            }
            let w_end = c
                .lyapunov_with_posture(&arm, &x.0, &x.1, &target, p)
                .unwrap();
            println!(
                "{name}, {which}: W(0) = {w0:.6} J, W(2 s) = {w_end:.3e} J, ∫dissipation = {:.6} J, max |W − W(0) + ∫| = {worst:.2e} J ({:.2e} of W(0))",
                x.2,
                worst / w0
            );
            assert!(
                worst <= 1e-9 * w0,
                "{name}, {which}: residual {worst:e} of W(0) = {w0}"
            );
        }
    }
}

/// (d) For `N = 6` the posture is ignored: every `*_with_posture` method is
/// bit for bit the plain one (the plain ones are held to main's bits by
/// `control_bits.rs`).
#[test]
fn six_joints_ignore_the_posture() {
    let arm = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
    let mut rng = Rng(14);
    for _ in 0..200 {
        let q = rng.vec::<6>(3.0);
        let qd = rng.vec::<6>(1.0);
        let off = rng.vec::<6>(0.3);
        let motion = Motion {
            g0: arm.forward_kinematics(&q) * se3::exp(&off),
            y1: rng.vec::<6>(0.4),
            y2: rng.vec::<6>(0.4),
        };
        let p = Posture::new(rng.vec::<6>(1.0), rng.spd::<6>(5.0), rng.spd::<6>(1.0)).unwrap();
        for (_, c) in controllers(&mut rng) {
            for d in [motion.at(0.1), Desired::at_rest(motion.g0)] {
                assert_eq!(
                    c.step(&arm, &q, &qd, &d),
                    c.step_with_posture(&arm, &q, &qd, &d, &p)
                );
                assert_eq!(
                    c.torque(&arm, &q, &qd, &d),
                    c.torque_with_posture(&arm, &q, &qd, &d, &p)
                );
                assert_eq!(
                    c.lyapunov(&arm, &q, &qd, &d),
                    c.lyapunov_with_posture(&arm, &q, &qd, &d, &p)
                );
                assert_eq!(
                    c.dissipation_rate(&arm, &q, &qd, &d),
                    c.dissipation_rate_with_posture(&arm, &q, &qd, &d, &p)
                );
                assert_eq!(
                    c.lyapunov_rate(&arm, &q, &qd, &d),
                    c.lyapunov_rate_with_posture(&arm, &q, &qd, &d, &p)
                );
                let plain = c.with_null_space_damping(7.0).unwrap();
                assert_eq!(plain.step(&arm, &q, &qd, &d), c.step(&arm, &q, &qd, &d));
            }
        }
    }
}

/// The posture's checked constructor names the field; the default
/// damping and its setter.
#[test]
fn posture_is_checked_and_the_default_is_damping_only() {
    let z = V7::zeros();
    let i = M7::identity();
    let bad = |g| Err::<(), _>(Some(g));
    let gain_of = |r: Result<Posture<7>, ControlError>| match r {
        Ok(_) => Ok(()),
        Err(ControlError::BadGain { gain, .. }) => Err(Some(gain)),
        Err(_) => Err(None),
    };
    let mut nan = z;
    nan[3] = f64::NAN;
    assert_eq!(gain_of(Posture::new(nan, i, i)), bad(Gain::Qn));
    let mut asym = i;
    asym[(0, 1)] = 0.5;
    assert_eq!(gain_of(Posture::new(z, asym, i)), bad(Gain::Kn));
    assert_eq!(gain_of(Posture::new(z, i, asym)), bad(Gain::Dn));
    assert_eq!(gain_of(Posture::new(z, -i, i)), bad(Gain::Kn));
    let mut indefinite = i;
    indefinite[(6, 6)] = -1e-6;
    assert_eq!(gain_of(Posture::new(z, i, indefinite)), bad(Gain::Dn));
    let mut inf = i;
    inf[(2, 2)] = f64::INFINITY;
    assert_eq!(gain_of(Posture::new(z, inf, i)), bad(Gain::Kn));
    // Semidefinite (zero, rank-deficient) is fine.
    let mut rank1 = M7::zeros();
    rank1[(0, 0)] = 3.0;
    assert!(Posture::new(z, M7::zeros(), rank1).is_ok());
    assert!(Posture::new(z, -i, i)
        .unwrap_err()
        .to_string()
        .contains("semidefinite"));
    assert!(Posture::new(nan, i, i)
        .unwrap_err()
        .to_string()
        .contains("q_n entry 3"));

    let k = Matrix3::identity() * 100.0;
    let c = Controller::new(Potential::lie_group(k, k), Matrix6::identity() * 50.0).unwrap();
    assert_eq!(c.null_space_damping(), DEFAULT_NULL_SPACE_DAMPING);
    // Negative or NaN damping is refused, not taken as 0.
    for d in [-1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            c.with_null_space_damping(d),
            Err(ControlError::BadGain {
                gain: Gain::Dn,
                defect: GainDefect::Negative { .. }
            })
        ));
    }
    assert_eq!(
        c.with_null_space_damping(0.0).unwrap().null_space_damping(),
        0.0
    );
    // The plain step is the step with Posture::damping(d·I), and in
    // regulation with d = 0 it is never refused, even at a singular J_b.
    let arm = iiwa_like();
    let q = q_home();
    let qd = V7::from([0.3, -0.2, 0.1, 0.4, -0.1, 0.2, 0.5]);
    let d = Desired::at_rest(arm.forward_kinematics(&(q + V7::repeat(0.1))));
    let p = Posture::damping(M7::identity() * DEFAULT_NULL_SPACE_DAMPING);
    let a = c.torque(&arm, &q, &qd, &d).unwrap();
    let b = c.torque_with_posture(&arm, &q, &qd, &d, &p).unwrap();
    assert!((a - b).amax() <= 1e-13 * a.amax(), "{a} vs {b}");
    let mut straight = V7::zeros();
    straight[0] = 0.3; // every other joint at 0: the iiwa's singular stretched pose
    assert!(c
        .with_null_space_damping(0.0)
        .unwrap()
        .torque(&arm, &straight, &qd, &d)
        .is_ok());
    match c.torque(&arm, &straight, &qd, &d) {
        Err(ControlError::IllConditionedJacobian { conditioning, .. }) => {
            assert!(conditioning < 1e-8, "{conditioning}")
        }
        other => panic!("projecting at a singularity must be refused: {other:?}"),
    }
}

// ---------------------------------------------------------------------------
// The safety layer on a redundant arm.

use gic::control::{sampled_stability_limit, Limits, SafeController};

/// iiwa-7-like limits: torque 176, 176, 110, 110, 110, 40, 40 N·m, speeds
/// 1.71, 1.71, 1.75, 2.27, 2.44, 3.13, 3.13 rad/s.
fn limits7() -> Limits<7> {
    Limits::new(
        V7::from([176.0, 176.0, 110.0, 110.0, 110.0, 40.0, 40.0]),
        V7::from([1.71, 1.71, 1.75, 2.27, 2.44, 3.13, 3.13]),
    )
    .unwrap()
}

fn layers7() -> Vec<(&'static str, SafeController<7>)> {
    let k = Matrix3::identity() * 100.0;
    let kd = Matrix6::identity() * 50.0;
    let rate = limits7().with_torque_rate(V7::repeat(1000.0)).unwrap();
    let mut out = Vec::new();
    for (name, p) in [
        ("GIC-1", Potential::lie_group(k, k)),
        ("GIC-2", Potential::lie_algebra(k, k)),
        ("GIC-2*", Potential::lie_algebra_exact(k, k)),
    ] {
        let c = Controller::new(p, kd).unwrap();
        out.push((
            name,
            SafeController::new_unchecked(c, limits7(), 1e-3).unwrap(),
        ));
        out.push((name, SafeController::new_unchecked(c, rate, 2e-3).unwrap()));
        out.push((
            name,
            SafeController::new_unchecked(
                c.with_null_space_damping(50.0).unwrap(),
                limits7(),
                1e-3,
            )
            .unwrap(),
        ));
    }
    out
}

/// Every finite state gives a finite torque within the limits, on the
/// 7-joint arm: random states, the stretched singular pose, speeds past the
/// limits, far targets, moving and resting.
#[test]
fn safe_redundant_torque_is_total_and_within_limits() {
    let arm = iiwa_like();
    let layers = layers7();
    let mut rng = Rng(21);
    let limit = *limits7().torque();
    let (mut n, mut saturated, mut blended) = (0usize, 0usize, 0usize);
    for i in 0..3000 {
        let mut q = q_home() + rng.vec::<7>(2.0);
        if i % 5 == 0 {
            q = V7::zeros();
            q[0] = rng.next(3.0);
            q[3] = rng.next(1e-3) * (i % 3) as f64;
        }
        let qd = rng.vec::<7>(if i % 4 == 0 { 8.0 } else { 1.0 });
        let err = rng.vec::<6>(if i % 3 == 0 { 3.0 } else { 0.4 });
        let pose = arm.forward_kinematics(&q) * se3::exp(&err).inverse();
        let d = if i % 2 == 0 {
            Desired::at_rest(pose)
        } else {
            Desired {
                pose,
                velocity: rng.vec::<6>(1.0),
                acceleration: rng.vec::<6>(1.0),
                wrench: Default::default(),
            }
        };
        let (_, layer) = &layers[i % layers.len()];
        let prev = rng.vec::<7>(30.0);
        let s = layer
            .evaluate(
                &arm,
                &q,
                &qd,
                &d,
                if i % 2 == 0 { Some(&prev) } else { None },
                None,
            )
            .unwrap_or_else(|e| panic!("state {i}: {e}"));
        assert!(s.tau.iter().all(|t| t.is_finite()));
        for j in 0..7 {
            assert!(
                s.tau[j].abs() <= limit[j],
                "joint {j}: {} > {}",
                s.tau[j],
                limit[j]
            );
        }
        assert!(
            s.sampled_rate <= 1.0 + 1e-12,
            "sampled rate {}",
            s.sampled_rate
        );
        n += 1;
        saturated += usize::from(s.saturated);
        blended += usize::from(s.singularity_weight < 1.0);
    }
    println!("{n} safe steps, {saturated} saturated, {blended} blended");
    assert!(saturated > 100 && blended > 100, "{saturated}, {blended}");
}

/// In regulation, under continuous control and within the limits,
/// `V̇_sat = −SafeStep::dissipation` (the applied null-space torque's power
/// included): `SafeController::lyapunov` differentiated along the closed
/// loop, GIC-1 and GIC-2*. And a nominal step (no limit, blend or cap acting) is
/// `Controller::torque` to rounding.
#[test]
fn safe_redundant_energy_balance_in_regulation() {
    let arm = iiwa_like();
    let mut rng = Rng(22);
    let mut worst = 0.0f64;
    let mut nominal = 0usize;
    // GIC-2's published force is not the gradient of its potential: no balance.
    for (name, layer) in layers7()
        .into_iter()
        .filter(|(n, l)| *n != "GIC-2" && l.limits().torque_rate().is_none())
    {
        for _ in 0..300 {
            let q = q_home() + rng.vec::<7>(0.8);
            let qd = rng.vec::<7>(0.8);
            let err = rng.vec::<6>(0.2);
            let d = Desired::at_rest(arm.forward_kinematics(&q) * se3::exp(&err).inverse());
            let s = layer.evaluate(&arm, &q, &qd, &d, None, None).unwrap();
            if s.saturated || s.clamped {
                continue;
            }
            let qdd = arm.forward_dynamics(&q, &qd, &s.tau).unwrap();
            let v = |t: f64| {
                layer
                    .evaluate(
                        &arm,
                        &(q + qd * t + qdd * (0.5 * t * t)),
                        &(qd + qdd * t),
                        &d,
                        None,
                        None,
                    )
                    .unwrap()
                    .storage
            };
            let h = 1e-4;
            let fd = (8.0 * (v(h) - v(-h)) - (v(2.0 * h) - v(-2.0 * h))) / (12.0 * h);
            let scale = s.storage_rate.abs() + s.tau.amax() * qd.amax() + v(0.0);
            let rel = (fd - s.storage_rate).abs() / scale;
            worst = worst.max(rel);
            assert!(
                rel <= 1e-9,
                "{name}: dV/dt {fd} vs the booked V̇ {}",
                s.storage_rate
            );
            // The null-space torque is weighted by the blend of `conditioning`
            // in regulation too.
            if s.is_nominal() && s.conditioning >= gic::control::DEFAULT_BLEND_ON {
                let t = layer.controller().torque(&arm, &q, &qd, &d).unwrap();
                let cap = layer.controller().null_space_damping() * 1e-3 * 7.0 / 0.1;
                if cap < 0.25 {
                    nominal += 1;
                    assert!(
                        (t - s.tau).amax() <= 1e-12 * t.amax(),
                        "{name}: {t} vs {}",
                        s.tau
                    );
                }
            }
        }
    }
    println!("V̇_sat + dissipation: {worst:e}; {nominal} nominal steps equal Controller::torque");
    assert!(nominal > 100, "{nominal}");
}

/// `sampled_stability_limit` for `N = 7` (through the 6 × 6 spectrum)
/// against the `N × N` eigenvalues by nalgebra, and `for_arm` runs.
#[test]
fn sampled_limit_and_for_arm_on_seven_joints() {
    let arm = iiwa_like();
    let kd = Matrix6::identity() * 50.0;
    let mut rng = Rng(23);
    for _ in 0..50 {
        let q = q_home() + rng.vec::<7>(1.0);
        let h = sampled_stability_limit(&arm, &q, &kd).unwrap();
        let m = DMatrix::from_column_slice(7, 7, arm.mass_matrix(&q).as_slice());
        let j = DMatrix::from_column_slice(6, 7, arm.body_jacobian(&q).as_slice());
        let kdd = DMatrix::from_column_slice(6, 6, kd.as_slice());
        let linv = m.cholesky().unwrap().l().try_inverse().unwrap();
        let s = &linv * j.transpose() * kdd * &j * linv.transpose();
        let s = (&s + s.transpose()) * 0.5;
        let lmax = s.symmetric_eigenvalues().max();
        assert!((h - 2.0 / lmax).abs() <= 1e-10 * h, "{h} vs {}", 2.0 / lmax);
    }
    let k = Matrix3::identity() * 100.0;
    let c = Controller::new(Potential::lie_group(k, k), kd).unwrap();
    let safe = SafeController::new(c, limits7(), 1e-3, &arm).unwrap();
    assert!(safe.stiffness_scale() > 0.0 && safe.stiffness_scale() <= 1.0);
}

/// No panic on the redundant path for hostile input, and every `Ok` is
/// finite: special values (NaN, ±Inf, ±1e300, `f64::MAX`, subnormals, 0) in
/// `q`, `q̇`, the desired motion and an unchecked `Posture::damping`, for
/// every `Controller` and `SafeController<7>` method, `Posture::new` and
/// `dynamically_consistent_inverse`.
#[test]
fn redundant_methods_are_total() {
    let arm = iiwa_like();
    let specials = [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        1e300,
        -1e300,
        f64::MAX,
        5e-324,
        0.0,
        -0.0,
        1e-8,
        3.0,
    ];
    let k = Matrix3::identity() * 100.0;
    let c = Controller::new(
        Potential::lie_algebra_exact(k, k),
        Matrix6::identity() * 50.0,
    )
    .unwrap()
    .with_singularity_fallback(0.01);
    let safe = SafeController::new_unchecked(c, limits7(), 1e-3).unwrap();
    let mut rng = Rng(31);
    let mut oks = 0usize;
    for i in 0..4000 {
        let mut q = q_home() + rng.vec::<7>(1.0);
        let mut qd = rng.vec::<7>(1.0);
        let mut d = Desired {
            pose: arm.forward_kinematics(&q) * se3::exp(&rng.vec::<6>(0.5)),
            velocity: rng.vec::<6>(0.5),
            acceleration: rng.vec::<6>(0.5),
            wrench: Default::default(),
        };
        let x = specials[i % specials.len()];
        match (i / specials.len()) % 5 {
            0 => q[i % 7] = x,
            1 => qd[i % 7] = x,
            2 => d.velocity[i % 6] = x,
            3 => d.acceleration[i % 6] = x,
            _ => {}
        }
        let mut dn = M7::identity();
        dn[(i % 7, (i / 7) % 7)] = x;
        let p = Posture::damping(dn);
        let _ = Posture::new(q, dn, dn);
        if let Ok(j) = dynamically_consistent_inverse(&arm, &q) {
            assert!(j.iter().all(|v| v.is_finite()));
        }
        // A vector's value is NaN unless every entry is finite.
        let all = |t: &V7| {
            if t.iter().all(|x| x.is_finite()) {
                t.amax()
            } else {
                f64::NAN
            }
        };
        let results = [
            c.torque(&arm, &q, &qd, &d).map(|t| all(&t)),
            c.torque_with_posture(&arm, &q, &qd, &d, &p)
                .map(|t| all(&t)),
            c.lyapunov(&arm, &q, &qd, &d),
            c.lyapunov_with_posture(&arm, &q, &qd, &d, &p),
            c.dissipation_rate(&arm, &q, &qd, &d),
            c.dissipation_rate_with_posture(&arm, &q, &qd, &d, &p),
            c.lyapunov_rate(&arm, &q, &qd, &d),
            c.lyapunov_rate_with_posture(&arm, &q, &qd, &d, &p),
            safe.evaluate(&arm, &q, &qd, &d, None, None)
                .map(|s| all(&s.tau)),
            safe.lyapunov(&arm, &q, &qd, &d),
        ];
        for v in results.into_iter().flatten() {
            assert!(v.is_finite(), "state {i}: {v}");
            oks += 1;
        }
    }
    assert!(oks > 10_000, "{oks}");
}

/// The feed-forward blend at `0 < w < 1` on the 7-joint arm: along a sweep
/// of joint 4 into its stretched singularity, with a moving target, every
/// state whose conditioning lies between `DEFAULT_BLEND_OFF` and
/// `DEFAULT_BLEND_ON` has a weight strictly inside (0, 1), and its torque is
/// the passive law's plus `w` times the plain law's feed-forward (both
/// computed by `Controller`, independently of the layer): the torque is
/// affine in `w` (`M(wq̈_r) + C(wq̇_r)`), so a weight fixed at 0 or 1 fails.
#[test]
fn safe_redundant_feedforward_blend_is_partial_between_the_thresholds() {
    let arm = iiwa_like();
    let k = Matrix3::identity() * 100.0;
    let kd = Matrix6::identity() * 50.0;
    let c = Controller::new(Potential::lie_group(k, k), kd)
        .unwrap()
        .with_null_space_damping(0.0)
        .unwrap()
        .with_conditioning_threshold(0.0);
    let passive = c.with_singularity_fallback(f64::INFINITY);
    // No torque, speed or range limit in the way; a period short enough for K_d.
    let limits = Limits::new(V7::repeat(1e6), V7::repeat(1e3)).unwrap();
    let safe = SafeController::new_unchecked(c, limits, 1e-5).unwrap();
    let qd = V7::from([0.1, -0.2, 0.1, 0.05, -0.1, 0.2, -0.1]);
    let mut partial = 0;
    for i in 0..400 {
        let mut q = q_home();
        q[3] = -0.2 * (i as f64) / 400.0;
        let pose = arm.forward_kinematics(&q)
            * se3::exp(&Vector6::new(0.02, -0.01, 0.03, 0.05, 0.02, -0.04));
        let d = Desired {
            pose,
            velocity: Vector6::new(0.05, 0.02, -0.03, 0.1, -0.05, 0.02),
            acceleration: Vector6::new(0.1, -0.1, 0.05, 0.0, 0.2, -0.1),
            wrench: Default::default(),
        };
        let s = safe.evaluate(&arm, &q, &qd, &d, None, None).unwrap();
        if s.conditioning <= gic::control::DEFAULT_BLEND_OFF
            || s.conditioning >= gic::control::DEFAULT_BLEND_ON
        {
            continue;
        }
        partial += 1;
        let w = s.feedforward_weight;
        assert!(w > 0.0 && w < 1.0, "q4 {}: w {w}", q[3]);
        assert_eq!(s.damping_scale, 1.0);
        let plain = c.torque(&arm, &q, &qd, &d).unwrap();
        let fallback = passive.torque(&arm, &q, &qd, &d).unwrap();
        let expected = fallback + (plain - fallback) * w;
        let err = (s.tau - expected).amax();
        assert!(
            err <= 1e-9 * plain.amax(),
            "q4 {}: w {w}: |τ − τ_expected| = {err:e}",
            q[3]
        );
    }
    println!("{partial} states in the blend zone");
    assert!(partial > 20, "{partial}");
}

/// The null-space damping cap on the 7-joint arm: with `d` large enough
/// that `period·d·tr(M⁻¹)` exceeds `NULL_SPACE_SHARE` of the margin, the
/// layer's null-space torque is the projection of `−d_eff q̇` with
/// `d_eff = NULL_SPACE_SHARE·margin/(period·tr M⁻¹)` (computed here from
/// `M` and compared with `Controller::torque` at `d_eff`), not at `d`;
/// below the cap it is the projection at `d` itself.
#[test]
fn safe_redundant_null_space_damping_is_capped() {
    let arm = iiwa_like();
    let k = Matrix3::identity() * 100.0;
    let kd = Matrix6::identity() * 50.0;
    let base = Controller::new(Potential::lie_group(k, k), kd).unwrap();
    let limits = Limits::new(V7::repeat(1e6), V7::repeat(1e3)).unwrap();
    // Short enough that K_d keeps its full scale beside the null space's share.
    let h = 2e-4;
    let q = q_home();
    let qd = V7::from([0.2, -0.1, 0.3, -0.2, 0.1, 0.2, -0.3]);
    let d = Desired::at_rest(
        arm.forward_kinematics(&q) * se3::exp(&Vector6::new(0.01, 0.0, -0.02, 0.03, 0.0, 0.01)),
    );
    let trace = arm.mass_matrix(&q).try_inverse().unwrap().trace();
    let null = |damping: f64| {
        let c = base.with_null_space_damping(damping).unwrap();
        c.torque(&arm, &q, &qd, &d).unwrap()
            - base
                .with_null_space_damping(0.0)
                .unwrap()
                .torque(&arm, &q, &qd, &d)
                .unwrap()
    };
    let layer = |damping: f64| {
        SafeController::new_unchecked(base.with_null_space_damping(damping).unwrap(), limits, h)
            .unwrap()
            .evaluate(&arm, &q, &qd, &d, None, None)
            .unwrap()
    };
    let zero = layer(0.0);
    let cap_d =
        gic::control::NULL_SPACE_SHARE * gic::control::DEFAULT_SAMPLING_MARGIN / (h * trace);
    println!("tr M⁻¹ = {trace:.3}: the cap binds above d = {cap_d:.3} N·m·s/rad");
    for damping in [0.5 * cap_d, 4.0 * cap_d, 100.0 * cap_d] {
        let s = layer(damping);
        assert!(s.conditioning >= gic::control::DEFAULT_BLEND_ON);
        assert_eq!(
            (s.damping_scale, zero.damping_scale),
            (1.0, 1.0),
            "K_d unscaled in both"
        );
        let applied = s.tau - zero.tau;
        let expected = null(damping.min(cap_d));
        let err = (applied - expected).amax();
        println!(
            "d = {damping:.3}: |τ_null − τ_null(d_eff)| = {err:e} (‖τ_null‖ {:.3e})",
            applied.amax()
        );
        assert!(err <= 1e-10 * expected.amax(), "d = {damping}: {err:e}");
        if damping > cap_d {
            // Uncapped it would be larger by d/d_eff.
            assert!((null(damping) - applied).amax() > 0.5 * expected.amax());
        }
        assert!(s.sampled_rate <= gic::control::DEFAULT_SAMPLING_MARGIN * (1.0 + 1e-12));
    }
}

/// The posture task through the layer (`with_posture`, `N > 6`): in the
/// interior the safe torque is `Controller::torque_with_posture` to 1e−12
/// (relative); in closed loop on the Panda (1 kHz, regulation to a 1 rad
/// turn) the posture keeps the null space from drifting: the final
/// `‖q − q_n‖` with the posture is below that without.
#[test]
fn safe_redundant_posture_task_is_accepted() {
    let arm = iiwa_like();
    let k = Matrix3::identity() * 100.0;
    let kd = Matrix6::identity() * 50.0;
    let c = Controller::new(Potential::lie_group(k, k), kd).unwrap();
    let q_n = q_home();
    let posture = Posture::new(
        q_n,
        SMatrix::<f64, 7, 7>::identity() * 10.0,
        SMatrix::<f64, 7, 7>::identity() * 2.0,
    )
    .unwrap();
    let limits = Limits::new(V7::repeat(1e6), V7::repeat(1e3)).unwrap();
    let safe = SafeController::new_unchecked(c, limits, 1e-3)
        .unwrap()
        .with_posture(posture);
    let q = q_home() + V7::from([0.05, -0.05, 0.1, 0.05, -0.1, 0.05, 0.1]);
    let qd = V7::from([0.1, -0.1, 0.05, 0.0, 0.1, -0.05, 0.1]);
    let d = Desired::at_rest(arm.forward_kinematics(&q_home()));
    let s = safe.evaluate(&arm, &q, &qd, &d, None, None).unwrap();
    let plain = c.torque_with_posture(&arm, &q, &qd, &d, &posture).unwrap();
    assert!(s.is_nominal(), "{s:?}");
    assert!(
        (s.tau - plain).amax() <= 1e-12 * plain.amax(),
        "{} vs {plain}",
        s.tau
    );
    // Closed loop: regulation from q_n to a target 1 rad away, with and without.
    let target = Desired::at_rest(
        arm.forward_kinematics(&q_n) * se3::exp(&Vector6::new(0.05, 0.05, 0.0, 0.0, 0.0, 1.0)),
    );
    let drift = |layer: SafeController<7>| {
        let mut layer = layer;
        let (mut q, mut qd) = (q_n, V7::zeros());
        for _ in 0..3000 {
            let tau = layer.step(&arm, &q, &qd, &target).unwrap().tau;
            let qdd = arm.forward_dynamics(&q, &qd, &tau).unwrap();
            qd += qdd * 1e-3;
            q += qd * 1e-3;
        }
        (q - q_n).norm()
    };
    let with = drift(safe);
    let without = drift(SafeController::new_unchecked(c, limits, 1e-3).unwrap());
    println!("final ‖q − q_n‖: with the posture {with:.4} rad, without {without:.4} rad");
    assert!(with < without, "{with} vs {without}");
}
