//! Desired trajectories: analytic body V_d and V̇_d against finite
//! differences of the pose itself.

use gic::se3::{self, Pose};
use gic::sim::{ConstantPose, JointPath, PaperCubic, SimError, Trajectory};
use gic::so3;
use nalgebra::{Vector3, Vector6};
use proptest::prelude::*;

fn pose(psi: [f64; 3], p: [f64; 3]) -> Pose {
    Pose::new(so3::exp(&Vector3::from(psi)), Vector3::from(p))
}

fn paper_like() -> PaperCubic {
    // Rotation of π − 0.01 about a skew axis, as in the paper's case.
    let start = pose([0.3, -1.1, 0.7], [-0.63, -0.33, 0.34]);
    let n = Vector3::new(1.0, 1.0, 1.0).normalize();
    let goal = Pose::new(
        so3::exp(&(n * (std::f64::consts::PI - 0.01))) * start.rotation(),
        Vector3::new(-0.5, 0.3, 0.5),
    );
    PaperCubic::new(start, goal, 2.0).unwrap()
}

/// log(g(t−h)⁻¹ g(t+h)) / 2h = V(t) + O(h²), a group-level difference that
/// never touches the analytic formula.
fn group_velocity(tr: &dyn Trajectory, t: f64, h: f64) -> Vector6<f64> {
    let a = tr.desired(t - h).pose;
    let b = tr.desired(t + h).pose;
    se3::log(&(a.inverse() * b)) / (2.0 * h)
}

/// [log(g⁻¹g(t+h)) + log(g⁻¹g(t−h))] / h² = V̇(t) + O(h): second
/// difference on the group, also independent of the analytic V_d.
fn group_acceleration(tr: &dyn Trajectory, t: f64, h: f64) -> Vector6<f64> {
    let g = tr.desired(t).pose.inverse();
    let fwd = se3::log(&(g * tr.desired(t + h).pose));
    let bwd = se3::log(&(g * tr.desired(t - h).pose));
    (fwd + bwd) / (h * h)
}

#[test]
fn paper_cubic_velocity_matches_group_central_difference() {
    let tr = paper_like();
    let mut worst: f64 = 0.0;
    for k in 1..40 {
        let t = 0.05 * k as f64; // inside (0, 2)
        let v = tr.desired(t).velocity;
        let fd = group_velocity(&tr, t, 1e-4);
        worst = worst.max((v - fd).norm() / v.norm().max(1.0));
    }
    assert!(worst < 1e-7, "worst relative error {worst:e}");
}

#[test]
fn paper_cubic_acceleration_matches_central_difference_of_velocity() {
    let tr = paper_like();
    let h = 1e-5;
    for k in 1..40 {
        let t = 0.05 * k as f64;
        let a = tr.desired(t).acceleration;
        let fd = (tr.desired(t + h).velocity - tr.desired(t - h).velocity) / (2.0 * h);
        assert!(
            (a - fd).norm() < 1e-8 * a.norm().max(1.0),
            "t {t}: {a} vs {fd}"
        );
    }
}

#[test]
fn paper_cubic_acceleration_matches_second_group_difference() {
    // Catches a missing −ω × R_dᵀṗ_d term even if V_d had the same slip.
    let tr = paper_like();
    for k in 1..40 {
        let t = 0.05 * k as f64;
        let a = tr.desired(t).acceleration;
        let fd = group_acceleration(&tr, t, 1e-4);
        assert!(
            (a - fd).norm() < 1e-5 * a.norm().max(1.0),
            "t {t}: {a} vs {fd}"
        );
    }
    // The cross term is not negligible on this trajectory, so the check bites.
    let d = tr.desired(0.7);
    let v = Vector3::new(d.velocity[0], d.velocity[1], d.velocity[2]);
    let w = Vector3::new(d.velocity[3], d.velocity[4], d.velocity[5]);
    assert!(w.cross(&v).norm() > 0.1, "{}", w.cross(&v).norm());
}

#[test]
fn paper_cubic_endpoints_and_hold() {
    let start = pose([0.1, 0.2, -0.3], [1.0, 2.0, 3.0]);
    let goal = pose([-0.5, 0.4, 1.2], [-1.0, 0.5, 0.0]);
    let tr = PaperCubic::new(start, goal, 2.0).unwrap();
    let at = |t: f64| tr.desired(t);
    let dist = |a: &Pose, b: &Pose| se3::log(&(&a.inverse() * b)).norm();
    assert!(dist(&at(0.0).pose, &start) < 1e-14);
    assert!(dist(&at(2.0).pose, &goal) < 1e-14);
    assert!(dist(&at(4.5).pose, &goal) < 1e-14);
    assert!(dist(&at(-1.0).pose, &start) < 1e-14);
    for t in [0.0, 2.0, 3.0, 5.0, -0.5] {
        assert!(at(t).velocity.norm() < 1e-15, "V at {t}");
    }
    for t in [2.0, 3.0, -0.5] {
        assert_eq!(at(t).acceleration, Vector6::zeros(), "V̇ at {t}");
    }
    // At t = 0 the cubic starts with s̈ = 6/T²: V̇ is the pure-s̈ value.
    let (s, sd, sdd) = tr.time_scaling(0.0);
    assert_eq!((s, sd, sdd), (0.0, 0.0, 1.5));
    // Halfway: s = 1/2, ṡ = 3/(2T), s̈ = 0.
    let (s, sd, sdd) = tr.time_scaling(1.0);
    assert!((s - 0.5).abs() < 1e-15 && (sd - 0.75).abs() < 1e-15 && sdd.abs() < 1e-15);
    // Rotation stays on the geodesic: R₀ᵀR_d(t) = exp(s w_f).
    let w_f = tr.rotation_axis_angle();
    let rt = start.rotation().inverse() * at(1.3).pose.rotation();
    let s = tr.time_scaling(1.3).0;
    assert!((so3::log(&rt) - w_f * s).norm() < 1e-13);
}

#[test]
fn bad_duration_is_rejected() {
    let g = Pose::identity();
    for d in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            PaperCubic::new(g, g, d),
            Err(SimError::InvalidConfig(_))
        ));
    }
}

#[test]
fn constant_pose_is_at_rest() {
    let g = pose([0.4, -0.2, 0.9], [0.1, 0.2, 0.3]);
    let c = ConstantPose::new(g);
    for t in [0.0, 1.0, 7.5] {
        let d = c.desired(t);
        assert_eq!(d.pose, g);
        assert_eq!(d.velocity, Vector6::zeros());
        assert_eq!(d.acceleration, Vector6::zeros());
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(crate::common::cases(256)))]
    #[test]
    fn random_cubics_velocity_and_acceleration(
        a in prop::array::uniform3(-1.5f64..1.5),
        b in prop::array::uniform3(-1.5f64..1.5),
        p in prop::array::uniform3(-1.0f64..1.0),
        q in prop::array::uniform3(-1.0f64..1.0),
        big_t in 0.5f64..4.0,
        frac in 0.02f64..0.98,
    ) {
        let tr = PaperCubic::new(pose(a, p), pose(b, q), big_t).unwrap();
        let t = frac * big_t;
        let d = tr.desired(t);
        let fd_v = group_velocity(&tr, t, 1e-4 * big_t);
        prop_assert!(within!("sim_trajectory::random_cubics_velocity_and_acceleration:158", (d.velocity - fd_v).norm(), 1e-6 * d.velocity.norm().max(1.0), true));
        let fd_a = group_acceleration(&tr, t, 1e-4 * big_t);
        prop_assert!(within!("sim_trajectory::random_cubics_velocity_and_acceleration:160", (d.acceleration - fd_a).norm(), 1e-4 * d.acceleration.norm().max(1.0), true));
    }
}

/// `JointPath`: its end points and durations are checked, it holds its end
/// points outside `[0, T]`, and its twist and acceleration are the pose's
/// derivatives (central differences of the pose along random paths).
#[test]
fn joint_path_is_checked_and_consistent() {
    let arm = gic::robot::SerialArm::ur5e();
    let a = Vector6::new(0.2, -0.5, 0.4, 0.6, -0.5, 0.2);
    let b = Vector6::new(0.4, -0.7, 0.6, 0.4, 0.5, 0.4);
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            JointPath::new(&arm, a, b, bad),
            Err(SimError::InvalidConfig(_))
        ));
    }
    let mut nan = a;
    nan[3] = f64::NAN;
    assert!(matches!(
        JointPath::new(&arm, nan, b, 2.0),
        Err(SimError::InvalidConfig(_))
    ));
    let path = JointPath::new(&arm, a, b, 2.0).unwrap();
    assert_eq!(path.joints(-1.0), (a, Vector6::zeros(), Vector6::zeros()));
    assert_eq!(path.joints(3.0), (b, Vector6::zeros(), Vector6::zeros()));
    assert_eq!(path.desired(2.5).pose, arm.forward_kinematics(&b));
    for t in [0.3, 0.9, 1.4, 1.9] {
        let d = path.desired(t);
        let fd_v = group_velocity(&path, t, 1e-4);
        assert!(
            (d.velocity - fd_v).norm() < 1e-6 * d.velocity.norm().max(1.0),
            "{t}"
        );
        let fd_a = group_acceleration(&path, t, 1e-4);
        assert!(
            (d.acceleration - fd_a).norm() < 1e-4 * d.acceleration.norm().max(1.0),
            "{t}"
        );
    }
}
