//! Desired trajectories: analytic body V_d and V̇_d against finite
//! differences of the pose itself.

use gic::se3::{self, Pose};
use gic::sim::{
    Circle, ConstantPose, JointPath, MinimumJerk, PaperCubic, PressAndSlide, SimError, Trajectory,
};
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
    #![proptest_config(crate::common::config(256))]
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

/// Worst relative error of `V_d` (central group difference) and `V̇_d`
/// (second group difference, and central difference of the analytic `V_d`)
/// at `n` instants inside `(t0, t1)`.
fn worst_derivative_errors(tr: &dyn Trajectory, t0: f64, t1: f64, n: usize) -> (f64, f64, f64) {
    let (mut ev, mut ea, mut ea2) = (0.0f64, 0.0f64, 0.0f64);
    for k in 1..n {
        let t = t0 + (t1 - t0) * k as f64 / n as f64;
        let d = tr.desired(t);
        let fd_v = group_velocity(tr, t, 1e-4);
        ev = ev.max((d.velocity - fd_v).norm() / d.velocity.norm().max(1.0));
        let fd_a = group_acceleration(tr, t, 1e-4);
        ea = ea.max((d.acceleration - fd_a).norm() / d.acceleration.norm().max(1.0));
        let h = 1e-5;
        let fd_a2 = (tr.desired(t + h).velocity - tr.desired(t - h).velocity) / (2.0 * h);
        ea2 = ea2.max((d.acceleration - fd_a2).norm() / d.acceleration.norm().max(1.0));
    }
    (ev, ea, ea2)
}

#[test]
fn minimum_jerk_matches_differences_and_rests_at_both_ends() {
    let start = pose([0.3, -1.1, 0.7], [-0.63, -0.33, 0.34]);
    let goal = pose([-0.9, 0.4, 1.6], [-0.5, 0.3, 0.5]);
    let tr = MinimumJerk::new(start, goal, 2.0).unwrap();
    let (ev, ea, ea2) = worst_derivative_errors(&tr, 0.0, 2.0, 40);
    assert!(
        ev < 1e-7 && ea < 1e-5 && ea2 < 1e-8,
        "{ev:e} {ea:e} {ea2:e}"
    );
    // The cross term −ω × Rᵀṗ is present and large enough to be checked.
    let d = tr.desired(0.7);
    let v = Vector3::new(d.velocity[0], d.velocity[1], d.velocity[2]);
    let w = Vector3::new(d.velocity[3], d.velocity[4], d.velocity[5]);
    assert!(w.cross(&v).norm() > 0.05, "{}", w.cross(&v).norm());
    // (s, ṡ, s̈) are each other's derivatives (central differences of s).
    for k in 1..20 {
        let t = 0.1 * k as f64;
        let h = 1e-6;
        let (s, sd, sdd) = tr.time_scaling(t);
        let (sp, sdp, _) = tr.time_scaling(t + h);
        let (sm, sdm, _) = tr.time_scaling(t - h);
        assert!(((sp - sm) / (2.0 * h) - sd).abs() < 1e-9, "ṡ at {t}");
        assert!(((sdp - sdm) / (2.0 * h) - sdd).abs() < 1e-8, "s̈ at {t}");
        assert!((0.0..=1.0).contains(&s));
    }
    // Rest at both ends: V and V̇ vanish, so the feed-forward does not jump.
    let dist = |a: &Pose, b: &Pose| se3::log(&(&a.inverse() * b)).norm();
    for (t, g) in [(-1.0, start), (0.0, start), (2.0, goal), (3.0, goal)] {
        let d = tr.desired(t);
        assert!(dist(&d.pose, &g) < 1e-14, "pose at {t}");
        assert_eq!(d.velocity, Vector6::zeros(), "V at {t}");
        assert_eq!(d.acceleration, Vector6::zeros(), "V̇ at {t}");
    }
    // Halfway s = ½ and s̈ = 0; peak speed ṡ = 15/(8T).
    let (s, sd, sdd) = tr.time_scaling(1.0);
    assert!((s - 0.5).abs() < 1e-15 && (sd - 15.0 / 16.0).abs() < 1e-15 && sdd.abs() < 1e-15);
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            MinimumJerk::new(start, goal, bad),
            Err(SimError::InvalidConfig(_))
        ));
    }
}

#[test]
fn circle_matches_differences_and_keeps_its_radius() {
    let start = pose([0.3, -1.1, 0.7], [0.5, 0.1, 0.4]);
    let center = Vector3::new(0.4, 0.0, 0.35);
    let axis = Vector3::new(0.2, -0.3, 1.0);
    for period in [4.0, -2.5] {
        let tr = Circle::new(start, center, axis, period).unwrap();
        assert!((tr.angular_rate() - 2.0 * std::f64::consts::PI / period).abs() < 1e-15);
        let (ev, ea, ea2) = worst_derivative_errors(&tr, -1.0, 5.0, 60);
        assert!(
            ev < 1e-7 && ea < 1e-5 && ea2 < 1e-8,
            "{ev:e} {ea:e} {ea2:e}"
        );
        let n = axis.normalize();
        let r0 = start.translation() - center;
        for k in 0..20 {
            let t = 0.37 * k as f64;
            let d = tr.desired(t);
            assert_eq!(d.pose.rotation(), start.rotation());
            let r = d.pose.translation() - center;
            // Same distance from the axis, same height along it.
            assert!((r.dot(&n) - r0.dot(&n)).abs() < 1e-15);
            assert!((r.norm() - r0.norm()).abs() < 1e-15);
        }
        // One period brings it back.
        let back = tr.desired(period.abs()).pose.translation() - start.translation();
        assert!(back.norm() < 1e-15, "{back}");
    }
    for (c, a, p) in [
        (center, Vector3::zeros(), 1.0),
        (center, axis, 0.0),
        (center, axis, f64::NAN),
        (Vector3::new(f64::NAN, 0.0, 0.0), axis, 1.0),
        (center, Vector3::new(f64::INFINITY, 0.0, 0.0), 1.0),
    ] {
        assert!(matches!(
            Circle::new(start, c, a, p),
            Err(SimError::InvalidConfig(_))
        ));
    }
}

/// `Desired`, `Limits` and `PlantState` serialise (feature `serde`) with
/// their fields by name and every number as given.
#[cfg(feature = "serde")]
#[test]
fn desired_limits_and_plant_state_serialise() {
    use gic::control::{Desired, Limits};
    use gic::sim::PlantState;
    let tr = MinimumJerk::new(
        pose([0.1, 0.2, 0.3], [0.4, 0.5, 0.6]),
        pose([0.3, -0.2, 0.1], [0.4, 0.1, 0.6]),
        1.5,
    )
    .unwrap();
    let d: Desired = tr.desired(0.4);
    let v = serde_json::to_value(d).unwrap();
    let nums = |x: &serde_json::Value| -> Vec<f64> {
        let mut out = Vec::new();
        fn walk(x: &serde_json::Value, out: &mut Vec<f64>) {
            match x {
                serde_json::Value::Number(n) => out.push(n.as_f64().unwrap()),
                serde_json::Value::Array(a) => a.iter().for_each(|y| walk(y, out)),
                serde_json::Value::Object(o) => o.values().for_each(|y| walk(y, out)),
                _ => {}
            }
        }
        walk(x, &mut out);
        out
    };
    assert_eq!(nums(&v["velocity"]), d.velocity.as_slice());
    assert_eq!(nums(&v["acceleration"]), d.acceleration.as_slice());
    assert!(v.get("pose").is_some(), "{v}");
    let limits = Limits::ur5e()
        .with_torque_rate(Vector6::repeat(1000.0))
        .unwrap();
    let l = serde_json::to_value(limits).unwrap();
    assert_eq!(nums(&l["torque"]), limits.torque().as_slice());
    assert_eq!(nums(&l["joint_speed"]), limits.joint_speed().as_slice());
    assert_eq!(nums(&l["torque_rate"]), vec![1000.0; 6]);
    let s = PlantState {
        t: 0.25,
        q: Vector6::new(0.1, -0.2, 0.3, -0.4, 0.5, -0.6),
        qd: Vector6::repeat(0.01),
    };
    let j = serde_json::to_value(s).unwrap();
    assert_eq!(j["t"].as_f64(), Some(0.25));
    assert_eq!(nums(&j["q"]), s.q.as_slice());
    assert_eq!(nums(&j["qd"]), s.qd.as_slice());
}

/// `PressAndSlide` (issue 24's contact target): `V_d` and `V̇_d` match group
/// differences of the pose inside each blend, the feed-forward force
/// follows the descent, the ends are at rest, bad figures are refused.
#[test]
fn press_and_slide_matches_differences_and_presses_after_the_descent() {
    let start = pose([0.3, -1.1, 0.7], [0.5, 0.1, 0.4]);
    let (down, along, press) = (
        Vector3::new(0.0, 0.0, -0.11),
        Vector3::new(-0.15, 0.13, 0.0),
        Vector3::new(0.0, 0.0, -10.0),
    );
    let tr = PressAndSlide::new(start, down, along, press, 1.0, 3.0).unwrap();
    for (t0, t1) in [(0.0, 1.0), (1.0, 3.0)] {
        let (ev, ea, ea2) = worst_derivative_errors(&tr, t0, t1, 40);
        assert!(
            ev < 1e-7 && ea < 1e-5 && ea2 < 1e-8,
            "[{t0}, {t1}]: {ev:e} {ea:e} {ea2:e}"
        );
    }
    let dist = |a: &Pose, b: &Pose| se3::log(&(&a.inverse() * b)).norm();
    let p_end = start.translation() + down + along;
    let end = Pose::new(*start.rotation(), p_end);
    let below = Pose::new(*start.rotation(), start.translation() + down);
    for (t, g, force) in [
        (-1.0, start, 0.0),
        (0.0, start, 0.0),
        (1.0, below, 10.0),
        (3.0, end, 10.0),
        (9.0, end, 10.0),
    ] {
        let d = tr.desired(t);
        assert!(dist(&d.pose, &g) < 1e-14, "pose at {t}");
        // At rest before and after; at the start of each blend (t = 0, 1)
        // V = 0 and V̇ already the blend's 6/T² (right-continuous, as
        // PaperCubic's).
        assert_eq!(d.velocity, Vector6::zeros(), "V at {t}");
        assert_eq!(
            d.acceleration == Vector6::zeros(),
            !(0.0..3.0).contains(&t),
            "V̇ at {t}"
        );
        // The force in base axes is the blended press.
        let f = start.rotation() * d.wrench.fixed_rows::<3>(0).into_owned();
        assert!(
            (f - press * (force / 10.0)).norm() < 1e-12,
            "force at {t}: {f}"
        );
        assert_eq!(d.pose.rotation(), start.rotation());
    }
    // Halfway down: half the descent and half the force.
    let d = tr.desired(0.5);
    assert!((d.pose.translation() - (start.translation() + down * 0.5)).norm() < 1e-15);
    let f = start.rotation() * d.wrench.fixed_rows::<3>(0).into_owned();
    assert!((f - press * 0.5).norm() < 1e-12, "{f}");
    let bad_times = [
        (0.0, 1.0),
        (1.0, 1.0),
        (2.0, 1.0),
        (f64::NAN, 3.0),
        (1.0, f64::INFINITY),
    ];
    for (a, b) in bad_times {
        assert!(matches!(
            PressAndSlide::new(start, down, along, press, a, b),
            Err(SimError::InvalidConfig(_))
        ));
    }
    let nan = Vector3::new(f64::NAN, 0.0, 0.0);
    for (d, a, f) in [(nan, along, press), (down, nan, press), (down, along, nan)] {
        assert!(PressAndSlide::new(start, d, a, f, 1.0, 3.0).is_err());
    }
}
