//! The arm simulator: schedule, recorder, control timing, integrator
//! agreement and error paths.

use gic::control::{ControlError, Controller};
use gic::robot::SerialArm;
use gic::sim::{
    paper, simulate_arm, ControlTiming, Integrator, Recording, SimConfig, SimError, Trajectory,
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
    let tr = paper::regulation(&arm);
    let c = gic1();
    let config = cfg(0.1, DP_TIGHT, ControlTiming::ZeroOrderHold { period: 1e-3 });
    // q₅ = 0 aligns wrist axes 4 and 6: J_b is singular.
    let q_sing = Vector6::new(0.2, -0.5, 0.4, 0.6, 0.0, 0.2);
    let r = simulate_arm(&arm, &c, &tr, &q_sing, &Vector6::zeros(), &config);
    assert!(
        matches!(
            r,
            Err(SimError::Control(
                ControlError::IllConditionedJacobian { .. }
            ))
        ),
        "{r:?}"
    );
    // With the authors' fallback the same start runs, and V is NaN there.
    let fb = c.with_singularity_fallback(paper::FALLBACK_DET);
    let rec = simulate_arm(&arm, &fb, &tr, &q_sing, &Vector6::zeros(), &config).unwrap();
    assert!(rec.samples[0].lyapunov.is_nan());
    assert!(rec.samples[0].tau.iter().all(|x| x.is_finite()));
    let mut q_nan = paper::q0();
    q_nan[2] = f64::NAN;
    let r = simulate_arm(&arm, &c, &tr, &q_nan, &Vector6::zeros(), &config);
    assert!(
        matches!(r, Err(SimError::Control(ControlError::NonFiniteInput))),
        "{r:?}"
    );
}

#[test]
fn errors_display_and_chain() {
    let e = SimError::Control(ControlError::NonFiniteInput);
    assert!(e.to_string().starts_with("controller: "));
    assert!(std::error::Error::source(&e).is_some());
    assert!(SimError::StepSizeTooSmall { t: 1.0, h: 1e-13 }
        .to_string()
        .contains("1e-13"));
}
