//! The arm simulator: schedule, recorder, control timing, integrator
//! agreement and error paths, and runs that blow up: the official UR5e table
//! without armature under the paper's 1 ms hold, and a tracking run through
//! the wrist singularity, must end in `SimError::Diverged` at the time the
//! bound was crossed, never `Ok`; with the authors' fallback the wrist run
//! completes with bounded speeds.

use gic::control::{ControlError, Controller};
use gic::robot::SerialArm;
use gic::se3::{self, Pose};
use gic::sim::{
    paper, simulate_arm, simulate_arm_on, ControlTiming, Divergence, Integrator, JointPath, Plant,
    Recording, SimConfig, SimError, Trajectory, DEFAULT_MAX_JOINT_SPEED, DEFAULT_MAX_TORQUE,
};
use gic::so3;
use nalgebra::Vector6;

fn ur5e() -> SerialArm<6> {
    SerialArm::ur5e().with_armature(&Vector6::repeat(0.1))
}

fn gic1() -> Controller {
    let [(_, c), _, _] = paper::controllers().unwrap();
    c
}

fn run(arm: &SerialArm<6>, c: &Controller, tr: &dyn Trajectory, config: &SimConfig) -> Recording {
    simulate_arm(arm, c, tr, &paper::q0(), &Vector6::zeros(), config).unwrap()
}

fn cfg(duration: f64, integrator: Integrator, timing: ControlTiming) -> SimConfig {
    SimConfig {
        duration,
        integrator,
        timing,
        sample_period: 0.01,
    }
}

const DP_TIGHT: Integrator = Integrator::DormandPrince {
    rtol: 1e-11,
    atol: 1e-11,
};

#[test]
fn recorder_samples_every_period_with_consistent_fields() {
    let arm = ur5e();
    let tr = paper::tracking_trajectory(&arm);
    let c = gic1();
    let rec = run(
        &arm,
        &c,
        &tr,
        &cfg(1.0, DP_TIGHT, ControlTiming::ZeroOrderHold { period: 1e-3 }),
    );
    assert_eq!(rec.samples.len(), 101);
    assert_eq!(rec.samples.capacity(), 101);
    let s0 = &rec.samples[0];
    assert_eq!(
        (s0.t, s0.q, s0.qd, s0.dissipated),
        (0.0, paper::q0(), Vector6::zeros(), 0.0)
    );
    for (k, s) in rec.samples.iter().enumerate() {
        assert!((s.t - 0.01 * k as f64).abs() < 1e-12);
        let g = arm.forward_kinematics(&s.q);
        assert_eq!(s.pose, g);
        let d = tr.desired(s.t);
        assert_eq!(s.desired, d.pose);
        assert_eq!(s.tau, c.torque(&arm, &s.q, &s.qd, &d).unwrap());
        // Default plant: ideal actuators, the applied torque is the command.
        assert_eq!(s.applied, s.tau);
        assert_eq!(s.lyapunov, c.lyapunov(&arm, &s.q, &s.qd, &d).unwrap());
        let dp = g.translation() - d.pose.translation();
        assert_eq!(s.position_error, dp);
        let re = d.pose.rotation().inverse() * g.rotation();
        assert!((s.rotation_error_angle - so3::log(&re).norm()).abs() < 1e-15);
        // Ψ_SE(3) = Ψ_SO(3) + ½‖p − p_d‖², Ψ_SO(3) = tr(I − R_dᵀR).
        let psi_so3 = 3.0 - re.matrix().trace();
        assert!((s.psi_so3 - psi_so3).abs() < 1e-14);
        assert!((s.psi_se3 - (psi_so3 + 0.5 * dp.norm_squared())).abs() < 1e-14);
        assert!(k == 0 || s.dissipated >= rec.samples[k - 1].dissipated);
    }
    // Under zero-order hold the arm leaves the trajectory a little.
    assert!(rec.samples[50].position_error.norm() > 1e-7);
}

#[test]
fn zero_order_hold_converges_to_continuous_at_first_order() {
    let arm = ur5e();
    let tr = paper::regulation(&arm);
    let c = gic1();
    let last = |timing| {
        run(&arm, &c, &tr, &cfg(0.5, DP_TIGHT, timing))
            .samples
            .last()
            .unwrap()
            .q
    };
    let cont = last(ControlTiming::Continuous);
    let e1 = (last(ControlTiming::ZeroOrderHold { period: 1e-3 }) - cont).norm();
    let e2 = (last(ControlTiming::ZeroOrderHold { period: 5e-4 }) - cont).norm();
    let ratio = e1 / e2;
    assert!(e1 > 1e-6, "{e1:e}");
    assert!((1.7..2.3).contains(&ratio), "{e1:e} {e2:e} ratio {ratio}");
}

#[test]
fn rk4_and_dormand_prince_agree_and_rk4_is_fourth_order() {
    let arm = ur5e();
    let tr = paper::tracking_trajectory(&arm);
    let c = gic1();
    // Start off the trajectory so there is something to integrate.
    let q0 = paper::q0() + Vector6::repeat(0.05);
    let last = |integrator| {
        simulate_arm(
            &arm,
            &c,
            &tr,
            &q0,
            &Vector6::zeros(),
            &cfg(0.5, integrator, ControlTiming::Continuous),
        )
        .unwrap()
        .samples
        .last()
        .unwrap()
        .q
    };
    let reference = last(DP_TIGHT);
    let e1 = (last(Integrator::Rk4 { dt: 5e-4 }) - reference).norm();
    let e2 = (last(Integrator::Rk4 { dt: 2.5e-4 }) - reference).norm();
    assert!(e2 < 1e-7, "{e2:e}");
    let ratio = e1 / e2;
    assert!((12.0..20.0).contains(&ratio), "{e1:e} {e2:e} ratio {ratio}");
}

#[test]
fn paper_regulation_with_zero_order_hold_converges() {
    for arm in [ur5e(), SerialArm::ur5e_seo2024()] {
        let tr = paper::regulation(&arm);
        for (name, c) in paper::controllers().unwrap() {
            let rec = run(&arm, &c, &tr, &paper::sim_config());
            let end = rec.samples.last().unwrap();
            assert!(
                end.rotation_error_angle < 1e-3,
                "{name}: {}",
                end.rotation_error_angle
            );
            assert!(
                end.position_error.norm() < 1e-3,
                "{name}: {}",
                end.position_error.norm()
            );
            assert!(rec.samples[0].rotation_error_angle > 3.13);
        }
    }
}

#[test]
fn bad_configurations_are_refused() {
    let arm = ur5e();
    let tr = paper::regulation(&arm);
    let c = gic1();
    let ok = paper::sim_config();
    let bad = [
        SimConfig {
            duration: 0.0,
            ..ok
        },
        SimConfig {
            duration: f64::NAN,
            ..ok
        },
        SimConfig {
            duration: 1.005,
            ..ok
        },
        SimConfig {
            sample_period: -0.01,
            ..ok
        },
        SimConfig {
            timing: ControlTiming::ZeroOrderHold { period: 0.003 },
            ..ok
        },
        SimConfig {
            timing: ControlTiming::ZeroOrderHold { period: 0.0 },
            ..ok
        },
        SimConfig {
            integrator: Integrator::Rk4 { dt: 0.0 },
            ..ok
        },
        SimConfig {
            integrator: Integrator::DormandPrince {
                rtol: 0.0,
                atol: 1e-9,
            },
            ..ok
        },
    ];
    for b in bad {
        let r = simulate_arm(&arm, &c, &tr, &paper::q0(), &Vector6::zeros(), &b);
        assert!(matches!(r, Err(SimError::InvalidConfig(_))), "{b:?}: {r:?}");
    }
}

#[test]
fn singular_start_and_nan_are_typed_errors() {
    let arm = ur5e();
    // A moving target needs J_b⁻¹ (the cubic's V̇_d(0) ≠ 0); regulation does not.
    let tr = paper::tracking_trajectory(&arm);
    let c = gic1();
    let config = cfg(0.1, DP_TIGHT, ControlTiming::ZeroOrderHold { period: 1e-3 });
    // q₅ = 0 aligns wrist axes 4 and 6: J_b is singular.
    let q_sing = Vector6::new(0.2, -0.5, 0.4, 0.6, 0.0, 0.2);
    let r = simulate_arm(&arm, &c, &tr, &q_sing, &Vector6::zeros(), &config);
    assert!(
        matches!(
            r,
            Err(SimError::Control {
                t: 0.0,
                error: ControlError::IllConditionedJacobian { .. }
            })
        ),
        "{r:?}"
    );
    // With the authors' fallback the same start runs, and V is NaN there.
    let fb = c.with_singularity_fallback(paper::FALLBACK_DET);
    let rec = simulate_arm(&arm, &fb, &tr, &q_sing, &Vector6::zeros(), &config).unwrap();
    assert!(rec.samples[0].lyapunov.is_nan());
    assert!(rec.samples[0].tau.iter().all(|x| x.is_finite()));
    // Regulation from the singular start runs without the fallback, V defined.
    let rest = paper::regulation(&arm);
    let rec = simulate_arm(&arm, &c, &rest, &q_sing, &Vector6::zeros(), &config).unwrap();
    assert!(rec.samples.iter().all(|s| s.lyapunov.is_finite()));
    let mut q_nan = paper::q0();
    q_nan[2] = f64::NAN;
    let r = simulate_arm(&arm, &c, &tr, &q_nan, &Vector6::zeros(), &config);
    assert!(
        matches!(
            r,
            Err(SimError::Control {
                t: 0.0,
                error: ControlError::NonFiniteInput {
                    input: gic::control::ControlInput::Position,
                    index: 2,
                    ..
                }
            })
        ),
        "{r:?}"
    );
}

#[test]
fn errors_display_and_chain() {
    let e = SimError::Control {
        t: 0.25,
        error: ControlError::NonFiniteInput {
            input: gic::control::ControlInput::Position,
            index: 2,
            value: f64::NAN,
        },
    };
    assert!(e.to_string().starts_with("controller at t = 0.25: "), "{e}");
    assert!(std::error::Error::source(&e).is_some());
    assert!(SimError::StepSizeTooSmall { t: 1.0, h: 1e-13 }
        .to_string()
        .contains("1e-13"));
}

// ------------------------------------------------------------ blow-ups ----

/// The paper's regulation case on the official UR5e link table without
/// armature, 1 ms hold: the sampled loop is unstable (h* = 10 µs, the wrist-3
/// mode's factor 1 − hλ ≈ −200 per hold) and wrist 3 (joint 5) passes
/// 50 rad/s within about 2 ms. The run must be `Diverged` on that joint at a
/// time no earlier than the crossing and at most one hold after it; the
/// crossing time `t*` comes from RK4 at 0.1 µs (its stages see the bound
/// within 0.1 µs of the crossing).
///
/// Measured (t* / reported at the paper's Dormand–Prince 1e−8, 1e−10):
/// GIC-1 2.0129 / 2.0469 ms, GIC-2 1.0167 / 1.0376 ms, GIC-2* 1.0231 /
/// 1.0332 ms; Dormand–Prince at 1e−3/1e−6 reports 2.2 and 1.2 ms.
#[test]
fn official_ur5e_without_armature_diverges_under_the_paper_hold() {
    let bare = SerialArm::ur5e();
    let tr = paper::regulation(&bare);
    let diverged_at = |c: &Controller, integrator| {
        let config = SimConfig {
            integrator,
            ..paper::sim_config()
        };
        match simulate_arm(&bare, c, &tr, &paper::q0(), &Vector6::zeros(), &config) {
            Err(SimError::Diverged {
                t,
                quantity: Divergence::JointSpeed,
                joint: 5,
                value,
                bound,
            }) => {
                assert_eq!(bound, DEFAULT_MAX_JOINT_SPEED);
                assert!(value.abs() > bound);
                t
            }
            other => panic!("{integrator:?}: {other:?}"),
        }
    };
    for (name, c) in paper::controllers().unwrap() {
        let crossing = diverged_at(&c, Integrator::Rk4 { dt: 1e-7 });
        // First hold accelerates wrist 3, the second (or third) overshoots.
        assert!((1.0e-3..2.1e-3).contains(&crossing), "{name}: {crossing}");
        for integrator in [
            paper::sim_config().integrator,
            Integrator::DormandPrince {
                rtol: 1e-3,
                atol: 1e-6,
            },
        ] {
            let t = diverged_at(&c, integrator);
            println!("{name} {integrator:?}: crossing {crossing:e}, reported {t:e}");
            assert!(
                t >= crossing - 1e-6 && t <= crossing + paper::CONTROL_PERIOD,
                "{name} {integrator:?}: {t} vs {crossing}"
            );
            assert!(t < 5e-3);
        }
    }
}

/// A joint-space path through the wrist singularity (`gic::sim::JointPath`):
/// the paper's cubic over 2 s from `q0` to `(0.4, −0.7, 0.6, 0.4, 0.5, 0.4)`,
/// `q₅` from −0.5 to +0.5 (zero at t = 1 s, where `q̇₅ = 0.75` rad/s).
fn through_wrist_singularity(arm: &SerialArm<6>) -> JointPath {
    JointPath::new(
        arm,
        paper::q0(),
        Vector6::new(0.4, -0.7, 0.6, 0.4, 0.5, 0.4),
        2.0,
    )
    .unwrap()
}

fn peaks(rec: &Recording) -> (f64, f64) {
    let qd = rec.samples.iter().map(|s| s.qd.amax()).fold(0.0, f64::max);
    let tau = rec.samples.iter().map(|s| s.tau.amax()).fold(0.0, f64::max);
    (qd, tau)
}

/// The test trajectory is what it claims: it crosses `q₅ = 0` at t = 1 s,
/// and its twist and acceleration match central differences of the pose.
#[test]
fn wrist_singularity_path_is_consistent() {
    let arm = ur5e();
    let tr = through_wrist_singularity(&arm);
    assert_eq!(tr.joints(1.0).0[4], 0.0);
    assert!(arm.body_jacobian(&tr.joints(1.0).0).determinant().abs() < 1e-15);
    let h = 1e-4;
    for t in [0.3, 0.9, 1.0, 1.4] {
        let d = tr.desired(t);
        let (gm, gp) = (tr.desired(t - h).pose, tr.desired(t + h).pose);
        let v_fd = se3::log(&(gm.inverse() * gp)) / (2.0 * h);
        assert!((v_fd - d.velocity).norm() < 1e-7 * d.velocity.norm(), "{t}");
        let a_fd = (tr.desired(t + h).velocity - tr.desired(t - h).velocity) / (2.0 * h);
        assert!(
            (a_fd - d.acceleration).norm() < 1e-6 * d.acceleration.norm().max(1.0),
            "{t}"
        );
    }
}

/// The run that used to return `Ok`: tracking through the wrist singularity
/// with the plain law (no fallback) under the paper's 1 ms hold. With the
/// divergence bounds off (+∞, the old behaviour) Dormand–Prince at 1e−6/1e−8
/// still returns `Ok` — measured peak |q̇| 1.8e5 rad/s (GIC-1) and 5.3e5
/// (GIC-2), commands 4.5e7 and 6.3e7 N·m. With the default bounds it is
/// `Diverged` on the commanded torque of joint 1 at the hold starting at
/// t = 1 s, where the desired pose is exactly singular (measured 4.47e7 and
/// 6.30e7 N·m). Under continuous control the bound is first exceeded inside
/// an integrator stage just before the crossing (measured t = 0.99997 s),
/// i.e. between two recording instants.
#[test]
fn wrist_singularity_run_is_an_error_not_ok() {
    let arm = ur5e();
    let tr = through_wrist_singularity(&arm);
    let q0 = tr.joints(0.0).0;
    let [(_, gic1), (_, gic2), _] = paper::controllers().unwrap();
    let loose = Integrator::DormandPrince {
        rtol: 1e-6,
        atol: 1e-8,
    };
    let hold = ControlTiming::ZeroOrderHold { period: 1e-3 };
    let unbounded = Plant {
        max_joint_speed: f64::INFINITY,
        max_torque: f64::INFINITY,
        ..Plant::new(&arm)
    };
    for (name, c) in [("gic1", gic1), ("gic2", gic2)] {
        let config = cfg(3.0, loose, hold);
        let old = simulate_arm_on(&unbounded, &arm, &c, &tr, &q0, &Vector6::zeros(), &config)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let (qd, tau) = peaks(&old);
        println!("{name}, bounds off: Ok with peak |q̇| {qd:e} rad/s, |τ| {tau:e} N·m");
        assert!(qd > 1e5 && tau > 4e7, "{name}: {qd:e} {tau:e}");

        for config in [config, cfg(3.0, paper::sim_config().integrator, hold)] {
            let r = simulate_arm(&arm, &c, &tr, &q0, &Vector6::zeros(), &config);
            let Err(SimError::Diverged {
                t,
                quantity: Divergence::Torque,
                joint: 1,
                value,
                bound,
            }) = r
            else {
                panic!("{name}: {r:?}")
            };
            assert_eq!(bound, DEFAULT_MAX_TORQUE);
            assert!(value.abs() > 4e7, "{name}: {value:e}");
            assert!((t - 1.0).abs() < 1e-12, "{name}: {t}");
        }

        let r = simulate_arm(
            &arm,
            &c,
            &tr,
            &q0,
            &Vector6::zeros(),
            &cfg(
                3.0,
                paper::sim_config().integrator,
                ControlTiming::Continuous,
            ),
        );
        let Err(SimError::Diverged {
            t,
            quantity: Divergence::Torque,
            ..
        }) = r
        else {
            panic!("{name}: {r:?}")
        };
        println!("{name}, continuous: diverged at t = {t}");
        assert!((0.999..1.0).contains(&t), "{name}: {t}");
        assert!(
            (t / 0.01 - (t / 0.01).round()).abs() > 1e-6,
            "{name}: {t} is a sample time"
        );
    }
}

/// The same path with the authors' fallback (`|det J_b| < 0.01 ⇒
/// τ = G − J_bᵀ(f_G + K_d e_V)`): the run completes through `q₅ = 0` with the
/// path's own speeds. Measured, continuous and 1 ms hold, GIC-1 and GIC-2:
/// peak |q̇| 0.7502 rad/s (the path's q̇₅ at t = 1 s is 0.75), peak |τ| 54.24
/// N·m, largest position error 1.10–1.19 mm, final 1.6e−5 to 8.9e−5 m; the
/// fallback acts at 50 of the 301 samples (0.5 s around the crossing).
#[test]
fn wrist_singularity_with_fallback_stays_bounded() {
    let arm = ur5e();
    let tr = through_wrist_singularity(&arm);
    let q0 = tr.joints(0.0).0;
    let [(_, gic1), (_, gic2), _] = paper::controllers().unwrap();
    for (name, c) in [("gic1", gic1), ("gic2", gic2)] {
        let c = c.with_singularity_fallback(paper::FALLBACK_DET);
        for timing in [
            ControlTiming::Continuous,
            ControlTiming::ZeroOrderHold { period: 1e-3 },
        ] {
            let config = cfg(3.0, paper::sim_config().integrator, timing);
            let rec = simulate_arm(&arm, &c, &tr, &q0, &Vector6::zeros(), &config)
                .unwrap_or_else(|e| panic!("{name} {timing:?}: {e}"));
            let (qd, tau) = peaks(&rec);
            let err = rec
                .samples
                .iter()
                .map(|s| s.position_error.norm())
                .fold(0.0, f64::max);
            let last = rec.samples.last().unwrap();
            println!(
                "{name} {timing:?}: peak |q̇| {qd}, |τ| {tau}, max ‖p − p_d‖ {err:e}, final {:e}",
                last.position_error.norm()
            );
            assert!(qd < 0.8 && tau < 60.0, "{name} {timing:?}: {qd} {tau}");
            assert!(err < 2e-3 && last.position_error.norm() < 2e-4);
            // It really went through: q₅ changed sign, and J_b was singular
            // enough on the way for the fallback to act.
            assert!(rec.samples[0].q[4] < -0.4 && last.q[4] > 0.4);
            let fell_back = rec
                .samples
                .iter()
                .filter(|s| {
                    c.step(&arm, &s.q, &s.qd, &tr.desired(s.t))
                        .unwrap()
                        .fallback
                })
                .count();
            println!("  fallback at {fell_back} samples");
            assert!(fell_back > 0);
        }
    }
}

#[test]
fn every_error_has_a_time_except_invalid_config() {
    let arm = ur5e();
    let tr = paper::regulation(&arm);
    let r = simulate_arm(
        &arm,
        &gic1(),
        &tr,
        &paper::q0(),
        &Vector6::repeat(60.0),
        &paper::sim_config(),
    );
    // A start above the speed bound is diverged at t = 0, before the controller runs.
    assert!(
        matches!(
            r,
            Err(SimError::Diverged {
                t: 0.0,
                quantity: Divergence::JointSpeed,
                joint: 0,
                value: 60.0,
                bound: 50.0
            })
        ),
        "{r:?}"
    );
    let _ = Pose::identity();
}
