//! The paper's setup (REFERENCE §5) on the seo2024 model.

use gic::robot::SerialArm;
use gic::sim::paper;
use gic::sim::{ControlTiming, Integrator, Trajectory};
use gic::so3;
use nalgebra::{Matrix3, Matrix6, Vector3};

#[test]
fn initial_position_on_the_seo2024_model() {
    let arm = SerialArm::ur5e_seo2024();
    let p = *arm.forward_kinematics(&paper::q0()).translation();
    let expect = Vector3::new(-0.629205565, -0.333309462, 0.335878602);
    assert!((p - expect).abs().max() < 1e-9, "{p}");
}

#[test]
fn regulation_target_is_left_multiplied_rotation_of_pi_minus_epsilon() {
    let arm = SerialArm::ur5e_seo2024();
    let g0 = arm.forward_kinematics(&paper::q0());
    let gd = paper::regulation_target(&arm);
    assert_eq!(*gd.translation(), Vector3::new(-0.5, 0.3, 0.5));
    let err = so3::log(&(gd.rotation().inverse() * g0.rotation())).norm();
    assert!((err - 3.13159).abs() < 5e-6, "{err}");
    assert!((err - (std::f64::consts::PI - 0.01)).abs() < 1e-12, "{err}");
    // Left-multiplied: R_d R₀ᵀ is the rotation about the base axis (1,1,1)/√3.
    let axis = so3::log(&(gd.rotation() * g0.rotation().inverse()));
    let n = Vector3::new(1.0, 1.0, 1.0).normalize();
    assert!(
        (axis - n * (std::f64::consts::PI - 0.01)).norm() < 1e-12,
        "{axis}"
    );
    // … and not the right-multiplied one (the two differ here).
    let right = so3::log(&(g0.rotation().inverse() * gd.rotation()));
    assert!((right - n * (std::f64::consts::PI - 0.01)).norm() > 0.1);
}

#[test]
fn tracking_trajectory_joins_start_to_target_in_two_seconds() {
    let arm = SerialArm::ur5e_seo2024();
    let tr = paper::tracking_trajectory(&arm);
    let g0 = arm.forward_kinematics(&paper::q0());
    let gd = paper::regulation_target(&arm);
    let dist = |a: &gic::se3::Pose, b: &gic::se3::Pose| gic::se3::log(&(&a.inverse() * b)).norm();
    assert!(dist(&tr.desired(0.0).pose, &g0) < 1e-14);
    assert!(dist(&tr.desired(paper::TRAJECTORY_DURATION).pose, &gd) < 1e-12);
    assert!(dist(&tr.desired(5.0).pose, &gd) < 1e-12);
    assert!(tr.desired(1.0).velocity.norm() > 1.0);
    assert_eq!(tr.duration(), 2.0);
}

#[test]
fn gains_controllers_and_timing() {
    let g = paper::gains();
    for k in [g.kp, g.kr, g.kb, g.kpsi] {
        assert_eq!(k, Matrix3::identity() * 100.0);
    }
    assert_eq!(g.kd, Matrix6::identity() * 50.0);
    let names: Vec<_> = paper::controllers().unwrap().iter().map(|c| c.0).collect();
    assert_eq!(names, ["gic1", "gic2", "gic2-exact"]);
    for (_, c) in paper::controllers().unwrap() {
        assert_eq!(*c.kd(), g.kd);
    }
    let cfg = paper::sim_config();
    assert_eq!(cfg.duration, 5.0);
    assert_eq!(cfg.sample_period, 0.01);
    assert_eq!(cfg.timing, ControlTiming::ZeroOrderHold { period: 1e-3 });
    assert!(matches!(cfg.integrator, Integrator::DormandPrince { .. }));
    // GIC-2 and GIC-2* differ at the paper's start (the ~36 % gap of REFERENCE §2).
    let arm = SerialArm::ur5e_seo2024();
    let g0 = arm.forward_kinematics(&paper::q0());
    let gd = paper::regulation_target(&arm);
    let [_, (_, c2), (_, c2x)] = paper::controllers().unwrap();
    let (f2, f2x) = (c2.elastic_force(&g0, &gd), c2x.elastic_force(&g0, &gd));
    let rel = (f2 - f2x).norm() / f2.norm();
    assert!(rel > 0.2, "{rel}");
}
