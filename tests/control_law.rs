//! The control law on the UR5e: the fast path against the paper's literal
//! operational-space formula, the closed-loop Lyapunov rate by finite
//! differences along the joint dynamics, the kinetic-energy identity,
//! singularities, bad input and the authors' fallback.

use crate::control_common;

use control_common::*;
use gic::control::*;
use gic::robot::SerialArm;
use gic::se3::{self, Pose};
use nalgebra::{Matrix3, Matrix6, Vector6};
use proptest::prelude::*;

/// A desired motion `g_d(t) = g_d0 e^{tY₁} e^{tY₂}` with analytic body twist
/// `Ad_{e^{−tY₂}} Y₁ + Y₂` and its derivative `−ad_{Y₂} Ad_{e^{−tY₂}} Y₁`.
#[derive(Debug, Clone)]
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

fn arm() -> SerialArm<6> {
    SerialArm::ur5e()
}

/// Joint states away from the UR5e's singular sets (wrist q5 = 0, elbow
/// q3 = 0, shoulder): rejected below by the conditioning measure.
fn joints() -> impl Strategy<Value = Vector6<f64>> {
    vec_n::<6>(3.0)
}

fn controllers(
    kp: Matrix3<f64>,
    kr: Matrix3<f64>,
    k_xi: Matrix6<f64>,
    kd: Matrix6<f64>,
) -> [(&'static str, Controller); 3] {
    [
        (
            "GIC-1",
            Controller::new(Potential::LieGroup { kp, kr }, kd).unwrap(),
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

/// A desired motion near the arm's current pose (errors up to ~1 rad, 0.3 m).
fn motion_near(
    arm: &SerialArm<6>,
    q: &Vector6<f64>,
    off: &Vector6<f64>,
    y1: &Vector6<f64>,
    y2: &Vector6<f64>,
) -> Motion {
    Motion {
        g0: arm.forward_kinematics(q) * se3::exp(off),
        y1: *y1,
        y2: *y2,
    }
}

/// The paper's operational-space formula written out literally, with explicit
/// inverses (eq. robot_dynamics_eef and eq. control_law).
fn literal_torque(
    arm: &SerialArm<6>,
    c: &Controller,
    q: &Vector6<f64>,
    qd: &Vector6<f64>,
    d: &Desired,
) -> Vector6<f64> {
    let g = arm.forward_kinematics(q);
    let j = arm.body_jacobian(q);
    let ji = j.try_inverse().unwrap();
    let m = arm.mass_matrix(q);
    let cor = arm.coriolis_matrix(q, qd);
    let jd = arm.body_jacobian_dot(q, qd);
    let m_t = ji.transpose() * m * ji;
    let c_t = ji.transpose() * (cor - m * ji * jd) * ji;
    let g_t = ji.transpose() * arm.gravity(q);
    let g_ed = (d.pose.inverse() * g).inverse();
    let v_star = se3::adjoint(&g_ed) * d.velocity;
    let e = j * qd - v_star;
    let vdot_star = se3::adjoint(&g_ed) * d.acceleration - se3::ad(&e) * v_star;
    let f = c.elastic_force(&g, &d.pose);
    j.transpose() * (m_t * vdot_star + c_t * v_star + g_t - f - c.kd() * e)
}

proptest! {
    #![proptest_config(crate::common::config(300))]

    /// `τ = M q̈_r + C q̇_r + G − J_bᵀ(f_G + K_d e_V)` equals
    /// `J_bᵀ(M̃ V̇*_d + C̃ V*_d + G̃ − f_G − K_d e_V)` to ≤ 1e−10 relative.
    #[test]
    fn fast_path_matches_operational_space_formula(
        q in joints(), qd in vec_n::<6>(2.0), off in twist(0.3, 1.0),
        y1 in vec_n::<6>(1.0), y2 in vec_n::<6>(1.0), t in 0.0..1.0f64,
        kp in spd::<3>(), kr in spd::<3>(), k_xi in spd::<6>(), kd in spd::<6>(),
    ) {
        let arm = arm();
        let d = motion_near(&arm, &q, &off, &y1, &y2).at(t);
        for (name, c) in controllers(kp * 50.0, kr * 50.0, k_xi * 50.0, kd * 10.0) {
            let Ok(step) = c.step(&arm, &q, &qd, &d) else {
                prop_assume!(false);
                unreachable!();
            };
            prop_assume!(step.conditioning > 1e-3);
            let lit = literal_torque(&arm, &c, &q, &qd, &d);
            let rel = (step.tau - lit).norm() / lit.norm();
            prop_assert!(within!("control_law::fast_path_matches_operational_space_formula:129", rel, 1e-10, false), "{name}: relative difference {rel:e}");
        }
    }

    /// Along the closed-loop joint dynamics (`q̈` from `forward_dynamics` with
    /// the computed τ, desired advanced in time), `dV/dt` by central
    /// differences equals `−e_Vᵀ K_d e_V` for GIC-1 and GIC-2*, and
    /// `−e_Vᵀ K_d e_V + ξᵀK_ξ(𝓑_ξ − I)e_V` for published GIC-2.
    #[test]
    fn closed_loop_lyapunov_rate(
        q in joints(), qd in vec_n::<6>(1.0), off in twist(0.3, 1.0),
        y1 in vec_n::<6>(0.5), y2 in vec_n::<6>(0.5), t in 0.0..1.0f64,
        kp in spd::<3>(), kr in spd::<3>(), k_xi in spd::<6>(), kd in spd::<6>(),
    ) {
        let arm = arm();
        let motion = motion_near(&arm, &q, &off, &y1, &y2);
        let d = motion.at(t);
        for (name, c) in controllers(kp * 20.0, kr * 20.0, k_xi * 20.0, kd * 5.0) {
            let Ok(step) = c.step(&arm, &q, &qd, &d) else {
                prop_assume!(false);
                unreachable!();
            };
            prop_assume!(step.conditioning > 1e-3);
            let qdd = arm.forward_dynamics(&q, &qd, &step.tau).unwrap();
            let h = 1e-6;
            let v_at = |s: f64| c.lyapunov(&arm, &(q + qd * s), &(qd + qdd * s), &motion.at(t + s)).unwrap();
            let fd = (v_at(h) - v_at(-h)) / (2.0 * h);
            let e = step.e_v;
            let damping = e.dot(&(c.kd() * e));
            let g = arm.forward_kinematics(&q);
            let extra = match c.potential() {
                Potential::LieAlgebra { k_xi } => {
                    let xi = se3::log(&(d.pose.inverse() * g));
                    xi.dot(&(k_xi * (se3::bernoulli(&xi) - Matrix6::identity()) * e))
                }
                _ => 0.0,
            };
            let scale = damping + step.f_g.norm() * e.norm() + v_at(0.0);
            let tol = 1e-6 * scale;
            prop_assert!(within!("control_law::closed_loop_lyapunov_rate:168", (fd - (-damping + extra)).abs(), tol, false),
                "{name}: dV/dt {fd} vs predicted {} (extra {extra})", -damping + extra);
            prop_assert!(within!("control_law::closed_loop_lyapunov_rate:170", (c.lyapunov_rate(&arm, &q, &qd, &d).unwrap() - fd).abs(), tol, false));
            prop_assert!(within!("control_law::closed_loop_lyapunov_rate:171", (c.dissipation_rate(&arm, &q, &qd, &d).unwrap() - damping).abs(), 1e-12 * (1.0 + damping), false));
        }
    }

    /// `½ e_Vᵀ M̃ e_V` with `M̃ = J_b⁻ᵀ M J_b⁻¹` formed literally equals the
    /// kinetic part of `lyapunov` (`½ q̇_eᵀ M q̇_e`).
    #[test]
    fn kinetic_energy_identity(
        q in joints(), qd in vec_n::<6>(2.0), off in twist(0.3, 1.0),
        y1 in vec_n::<6>(1.0), y2 in vec_n::<6>(1.0),
    ) {
        let arm = arm();
        let d = motion_near(&arm, &q, &off, &y1, &y2).at(0.3);
        let c = Controller::new(Potential::lie_group(Matrix3::identity() * 100.0, Matrix3::identity() * 100.0), Matrix6::identity() * 50.0).unwrap();
        let Ok(v) = c.lyapunov(&arm, &q, &qd, &d) else {
            prop_assume!(false);
            unreachable!();
        };
        let j = arm.body_jacobian(&q);
        prop_assume!(j.determinant().abs() > 1e-4);
        let ji = j.try_inverse().unwrap();
        let g = arm.forward_kinematics(&q);
        let e = velocity_error(&g, &(j * qd), &d.pose, &d.velocity);
        let kin = 0.5 * e.dot(&(ji.transpose() * arm.mass_matrix(&q) * ji * e));
        let lit = kin + c.potential_energy(&g, &d.pose);
        prop_assert!(within!("control_law::kinetic_energy_identity:196", (v - lit).abs(), 1e-10 * lit, false), "{v} vs {lit}");
    }

    /// The conditioning measure's promise: `κ₂(J_b) ≤ 216 / c`.
    #[test]
    fn conditioning_bounds_the_condition_number(q in joints()) {
        let arm = arm();
        let c = Controller::new(Potential::lie_group(Matrix3::identity(), Matrix3::identity()), Matrix6::identity())
            .unwrap()
            .with_conditioning_threshold(0.0);
        let step = c.step(&arm, &q, &Vector6::zeros(), &Desired::at_rest(arm.forward_kinematics(&q)));
        let j = arm.body_jacobian(&q);
        let sv = j.singular_values();
        let kappa = sv.max() / sv.min();
        match step {
            Ok(s) => {
                prop_assert!(within!("control_law::conditioning_bounds_the_condition_number:212", kappa, 216.0 / s.conditioning * (1.0 + 1e-12), false), "κ = {kappa}, c = {}", s.conditioning);
                // Pin the measure itself: |det J_b| / (‖J_b‖²_F / 6)³ from the
                // singular values (independent of the LU), and c ≤ 1 (AM–GM).
                let f = sv.iter().map(|x| x * x).sum::<f64>() / 6.0;
                let want = sv.iter().product::<f64>() / (f * f * f);
                prop_assert!(within!("control_law::conditioning_bounds_the_condition_number:217", (s.conditioning - want).abs(), 1e-9 * want, false), "c = {}, want {want}", s.conditioning);
                prop_assert!(within!("control_law::conditioning_bounds_the_condition_number:218", s.conditioning, 1.0 + 1e-12, false));
            }
            Err(ControlError::IllConditionedJacobian { conditioning, .. }) => prop_assert!(conditioning == 0.0),
            Err(e) => prop_assert!(false, "{e}"),
        }
    }
}

fn gic1() -> Controller {
    Controller::new(
        Potential::lie_group(Matrix3::identity() * 100.0, Matrix3::identity() * 100.0),
        Matrix6::identity() * 50.0,
    )
    .unwrap()
}

/// At exactly singular configurations (wrist q5 = 0, elbow q3 = 0) and near
/// them, a moving target needs `J_b⁻¹`: every entry point that solves
/// returns a typed error carrying the measure. Regulation (`V_d = V̇_d = 0`)
/// needs no solve and is accepted at the same states, with the exact
/// `q̇_r = q̈_r = 0`.
#[test]
fn singular_jacobian_is_an_error_not_a_nan() {
    let arm = arm();
    let rest =
        Desired::at_rest(arm.forward_kinematics(&Vector6::new(0.1, -1.0, 1.0, 0.3, 0.8, 0.2)));
    let d = Desired {
        velocity: Vector6::new(0.1, -0.2, 0.1, 0.2, 0.1, -0.3),
        acceleration: Vector6::new(0.0, 0.1, 0.0, -0.1, 0.0, 0.2),
        ..rest
    };
    let qd = Vector6::new(0.1, 0.2, -0.3, 0.4, 0.1, -0.2);
    for q in [
        Vector6::new(0.1, -1.0, 1.0, 0.3, 0.0, 0.2),
        Vector6::new(0.1, -1.0, 0.0, 0.3, 0.8, 0.2),
        Vector6::new(0.1, -1.0, 1.0, 0.3, 1e-9, 0.2),
    ] {
        for c in controllers(
            Matrix3::identity(),
            Matrix3::identity(),
            Matrix6::identity(),
            Matrix6::identity(),
        )
        .map(|x| x.1)
        {
            match c.torque(&arm, &q, &qd, &d) {
                Err(ControlError::IllConditionedJacobian {
                    conditioning,
                    det,
                    threshold,
                }) => {
                    assert!(conditioning < threshold, "{conditioning} {threshold}");
                    assert!(det.abs() < 1e-8, "det {det}");
                    assert_eq!(threshold, DEFAULT_MIN_CONDITIONING);
                }
                other => panic!("q = {q}: expected an error, got {other:?}"),
            }
            assert!(matches!(
                c.lyapunov(&arm, &q, &qd, &d),
                Err(ControlError::IllConditionedJacobian { .. })
            ));
            // No solve needed: the dissipation rate is still defined.
            assert!(c.dissipation_rate(&arm, &q, &qd, &d).unwrap().is_finite());
            // Regulation: accepted, finite, with zero reference motion.
            let s = c.step(&arm, &q, &qd, &rest).unwrap();
            assert!(s.tau.iter().all(|t| t.is_finite()) && !s.fallback);
            assert_eq!((s.qd_r, s.qdd_r), (Vector6::zeros(), Vector6::zeros()));
            assert!(c.lyapunov(&arm, &q, &qd, &rest).unwrap().is_finite());
        }
    }
}

#[test]
fn non_finite_inputs_are_errors() {
    let arm = arm();
    let q = Vector6::new(0.1, -1.0, 1.0, 0.3, 0.8, 0.2);
    let good = Desired::at_rest(arm.forward_kinematics(&q));
    let c = gic1();
    assert!(c.torque(&arm, &q, &Vector6::zeros(), &good).is_ok());
    // The error names the input and the entry (the first bad one).
    fn at<T>(r: Result<T, ControlError>) -> Option<(ControlInput, usize)> {
        match r {
            Err(ControlError::NonFiniteInput {
                input,
                index,
                value,
            }) => {
                assert!(!value.is_finite());
                Some((input, index))
            }
            _ => None,
        }
    }
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for i in 0..6 {
            let mut qb = q;
            qb[i] = bad;
            assert_eq!(
                at(c.torque(&arm, &qb, &Vector6::zeros(), &good)),
                Some((ControlInput::Position, i))
            );
            assert_eq!(
                at(c.torque(&arm, &q, &Vector6::ith(i, bad), &good)),
                Some((ControlInput::Velocity, i))
            );
            let mut d = good;
            d.velocity[i] = bad;
            assert_eq!(
                at(c.torque(&arm, &q, &Vector6::zeros(), &d)),
                Some((ControlInput::DesiredVelocity, i))
            );
            let mut d = good;
            d.acceleration[i] = bad;
            assert_eq!(
                at(c.lyapunov(&arm, &q, &Vector6::zeros(), &d)),
                Some((ControlInput::DesiredAcceleration, i))
            );
        }
        let d = Desired::at_rest(Pose::new(
            *good.pose.rotation(),
            good.pose.translation().map(|_| bad),
        ));
        assert_eq!(
            at(c.torque(&arm, &q, &Vector6::zeros(), &d)),
            Some((ControlInput::DesiredPosition, 0))
        );
    }
    // Finite but absurd velocities overflow: an error, not an infinite torque.
    let huge = Vector6::repeat(1e200);
    let mut moving = good;
    moving.velocity = huge;
    assert_eq!(
        c.torque(&arm, &q, &huge, &moving),
        Err(ControlError::NonFiniteTorque)
    );
}

/// The authors' fallback is opt-in; when it triggers the torque is
/// `G − J_bᵀ(f_G + K_d e_V)` exactly, also at an exact singularity.
#[test]
fn singularity_fallback_is_opt_in() {
    let arm = arm();
    let d = Desired {
        pose: arm.forward_kinematics(&Vector6::new(0.1, -1.0, 1.0, 0.3, 0.8, 0.2)),
        velocity: Vector6::new(0.1, 0.0, -0.2, 0.3, 0.1, 0.0),
        acceleration: Vector6::new(0.0, 0.5, 0.0, 0.1, 0.0, -0.1),
        wrench: Default::default(),
    };
    let qd = Vector6::new(0.1, 0.2, -0.3, 0.4, 0.1, -0.2);
    for c in controllers(
        Matrix3::identity() * 100.0,
        Matrix3::identity() * 100.0,
        Matrix6::identity() * 100.0,
        Matrix6::identity() * 50.0,
    )
    .map(|x| x.1)
    {
        let fb = c.with_singularity_fallback(0.01);
        for q5 in [0.0, 1e-6, 0.05] {
            let q = Vector6::new(0.1, -1.0, 1.0, 0.3, q5, 0.2);
            let j = arm.body_jacobian(&q);
            let g = arm.forward_kinematics(&q);
            let e = velocity_error(&g, &(j * qd), &d.pose, &d.velocity);
            let expected =
                arm.gravity(&q) - j.transpose() * (c.elastic_force(&g, &d.pose) + c.kd() * e);
            let step = fb.step(&arm, &q, &qd, &d).unwrap();
            assert!(step.fallback, "q5 = {q5}, det = {}", step.det);
            assert!(
                (step.tau - expected).amax() <= 1e-12 * expected.amax(),
                "{} vs {expected}",
                step.tau
            );
            if q5 == 0.0 {
                assert!(c.torque(&arm, &q, &qd, &d).is_err());
            }
        }
        // Away from singularities the fallback changes nothing.
        let q = Vector6::new(0.1, -1.0, 1.0, 0.3, 0.8, 0.2);
        let a = fb.step(&arm, &q, &qd, &d).unwrap();
        assert!(!a.fallback && a.det.abs() >= 0.01);
        assert_eq!(a.tau, c.torque(&arm, &q, &qd, &d).unwrap());
    }
}

#[test]
fn bad_gains_are_rejected() {
    let i3 = Matrix3::identity();
    let i6 = Matrix6::identity();
    let mut asym = i3;
    asym[(0, 1)] = 0.5;
    let indefinite = Matrix3::from_diagonal(&nalgebra::Vector3::new(1.0, -1.0, 1.0));
    let mut nan = i3;
    nan[(2, 2)] = f64::NAN;
    for (kp, kr, gain) in [
        (asym, i3, Gain::Kp),
        (i3, indefinite, Gain::KR),
        (nan, i3, Gain::Kp),
        (i3, Matrix3::zeros(), Gain::KR),
    ] {
        let gain_of = |r: Result<Controller, ControlError>| match r {
            Err(ControlError::BadGain { gain, .. }) => Some(gain),
            _ => None,
        };
        assert_eq!(
            gain_of(Controller::new(Potential::lie_group(kp, kr), i6)),
            Some(gain)
        );
        // A block-diagonal K_ξ names the block the caller wrote.
        let block = if gain == Gain::Kp {
            Gain::Kb
        } else {
            Gain::KPsi
        };
        assert_eq!(
            gain_of(Controller::new(Potential::lie_algebra(kp, kr), i6)),
            Some(block)
        );
        assert_eq!(
            gain_of(Controller::new(Potential::lie_algebra_exact(kp, kr), i6)),
            Some(block)
        );
    }
    assert!(matches!(
        Controller::new(Potential::lie_group(i3, i3), -i6),
        Err(ControlError::BadGain {
            gain: Gain::Kd,
            defect: GainDefect::NotPositive { lambda_min, semidefinite: false }
        }) if lambda_min == -1.0
    ));
    // Symmetric to rounding is accepted and symmetrised.
    let mut nearly = Matrix6::identity() * 3.0;
    nearly[(0, 5)] = 1e-14;
    let c = Controller::new(Potential::LieAlgebra { k_xi: nearly }, i6).unwrap();
    match c.potential() {
        Potential::LieAlgebra { k_xi } => assert_eq!(*k_xi, k_xi.transpose()),
        p => panic!("{p:?}"),
    }
    let msg = format!(
        "{}",
        ControlError::BadGain {
            gain: Gain::KR,
            defect: GainDefect::Asymmetric {
                deviation: 2.0,
                tolerance: 1e-12
            }
        }
    );
    assert!(msg.contains("K_R"), "{msg}");
}

/// The paper's regulation target (REFERENCE §5) on the seo2024 model, with
/// the arm moving: the finite-difference `dV/dt` of the closed loop matches
/// `−e_VᵀK_d e_V` for GIC-1 and GIC-2*, and for published GIC-2 misses it by
/// the predicted `ξᵀK(𝓑 − I)e_V`, which here is far from negligible.
#[test]
fn published_gic2_is_not_dissipative_on_the_paper_case() {
    let arm = SerialArm::ur5e_seo2024();
    let q = Vector6::new(0.2, -0.5, 0.4, 0.6, -0.5, 0.2);
    let qd = Vector6::new(0.3, -0.2, 0.4, 0.5, -0.3, 0.2);
    let g0 = arm.forward_kinematics(&q);
    let n = nalgebra::Vector3::new(1.0, 1.0, 1.0).normalize();
    let r_d = gic::so3::exp(&(n * (core::f64::consts::PI - 0.01))) * g0.rotation();
    let d = Desired::at_rest(Pose::new(r_d, nalgebra::Vector3::new(-0.5, 0.3, 0.5)));
    let k = Matrix3::identity() * 100.0;
    let kd = Matrix6::identity() * 50.0;
    for (name, c) in controllers(k, k, Matrix6::identity() * 100.0, kd) {
        let tau = c.torque(&arm, &q, &qd, &d).unwrap();
        let qdd = arm.forward_dynamics(&q, &qd, &tau).unwrap();
        let h = 1e-6;
        let v_at = |s: f64| {
            c.lyapunov(&arm, &(q + qd * s), &(qd + qdd * s), &d)
                .unwrap()
        };
        let fd = (v_at(h) - v_at(-h)) / (2.0 * h);
        let damping = c.dissipation_rate(&arm, &q, &qd, &d).unwrap();
        let exact = c.lyapunov_rate(&arm, &q, &qd, &d).unwrap();
        println!(
            "{name}: dV/dt (differences) = {fd:.9}, −e_VᵀK_d e_V = {:.9}, mismatch = {:.6e}",
            -damping,
            fd + damping
        );
        assert!(
            (fd - exact).abs() < 1e-6 * damping,
            "{name}: {fd} vs {exact}"
        );
        if name == "GIC-2" {
            assert!(
                (fd + damping).abs() > 1e-2 * damping,
                "{name}: mismatch unexpectedly small"
            );
        } else {
            assert!(
                (fd + damping).abs() < 1e-6 * damping,
                "{name}: {fd} vs {}",
                -damping
            );
        }
    }
}

/// The default threshold acts where its documentation says: at the paper's
/// `q0` with `q₅` moved towards the wrist singularity, steps toward a moving
/// target are accepted at `q₅ = 2e−6` and refused at `q₅ = 4e−7` (the
/// measure is linear in `q₅`, about `0.026 q₅`, so the switch is near `8e−7`).
#[test]
fn default_threshold_acts_where_documented() {
    let arm = arm();
    let c = gic1();
    let at = |q5: f64| {
        let q = Vector6::new(0.2, -0.5, 0.4, 0.6, q5, 0.2);
        let mut d = Desired::at_rest(arm.forward_kinematics(&q));
        d.velocity[5] = 0.1;
        (q, d)
    };
    let (q, d) = at(2e-6);
    let s = c.step(&arm, &q, &Vector6::zeros(), &d).unwrap();
    assert!(
        s.conditioning > DEFAULT_MIN_CONDITIONING
            && s.conditioning < 3.0 * DEFAULT_MIN_CONDITIONING
    );
    let (q, d) = at(4e-7);
    assert!(matches!(
        c.step(&arm, &q, &Vector6::zeros(), &d),
        Err(ControlError::IllConditionedJacobian { .. })
    ));
    // The authors' fallback threshold sits far above: |det J_b| = 0.01 near q₅ = 0.2.
    let (q, d) = at(0.1);
    let s = c
        .with_singularity_fallback(0.01)
        .step(&arm, &q, &Vector6::zeros(), &d)
        .unwrap();
    assert!(s.fallback && s.conditioning > 1e-3);
}
