//! Kinematics: closed form vs generic DH chain, `J_b` vs finite differences
//! of the SE(3) log of the pose, `J̇_b` vs finite differences of `J_b`.
//! Random states include the wrist (q5 ≈ 0) and elbow (q3 ≈ 0) singularities.

use gic::robot::SerialArm;
use gic::se3;
use nalgebra::{Matrix6, Vector6};
use proptest::prelude::*;

use crate::robot_common;
use robot_common::joints;

fn velocities() -> impl Strategy<Value = Vector6<f64>> {
    prop::array::uniform6(-2.0f64..2.0).prop_map(Vector6::from)
}

fn arms() -> [SerialArm<6>; 2] {
    [SerialArm::ur5e(), SerialArm::ur5e_seo2024()]
}

proptest! {
    #![proptest_config(crate::common::config(2000))]

    /// The UR5e closed forms reproduce the generic chain to ≤ 1e−14 (entries
    /// are O(1): metres and direction cosines).
    #[test]
    fn closed_form_matches_chain(q in joints()) {
        for arm in arms() {
            prop_assert!(arm.uses_closed_form());
            let chain = arm.clone().without_closed_form();
            let (p1, j1) = arm.kinematics(&q);
            let (p2, j2) = chain.kinematics(&q);
            let dr = (p1.rotation().matrix() - p2.rotation().matrix()).amax();
            let dp = (p1.translation() - p2.translation()).amax();
            let dj = (j1 - j2).amax();
            prop_assert!(dr <= 1e-14 && dp <= 1e-14 && dj <= 1e-14, "dR {dr:e} dp {dp:e} dJ {dj:e}");
            // The single-purpose entry points agree with the combined pass.
            let p3 = arm.forward_kinematics(&q);
            prop_assert_eq!(p3, p1);
            prop_assert_eq!(arm.body_jacobian(&q), j1);
            let dr3 = (arm.forward_kinematics(&q).rotation().matrix() - chain.forward_kinematics(&q).rotation().matrix()).amax();
            prop_assert!(within!("robot_kinematics::closed_form_matches_chain:42", dr3, 1e-14, false));
        }
    }

    /// Column i of `J_b` is `log(FK(q)⁻¹ FK(q + h eᵢ))/h` as h → 0 (central
    /// difference, h = 1e−5, error O(h²) ≈ 1e−10).
    #[test]
    fn body_jacobian_matches_log_differences(q in joints()) {
        for arm in arms() {
            for a in [arm.clone(), arm.without_closed_form()] {
                let g_inv = a.forward_kinematics(&q).inverse();
                let j = a.body_jacobian(&q);
                let h = 1e-5;
                let mut fd = Matrix6::zeros();
                for i in 0..6 {
                    let mut qp = q;
                    qp[i] += h;
                    let mut qm = q;
                    qm[i] -= h;
                    let xp = se3::log(&(g_inv * a.forward_kinematics(&qp)));
                    let xm = se3::log(&(g_inv * a.forward_kinematics(&qm)));
                    fd.set_column(i, &((xp - xm) / (2.0 * h)));
                }
                let err = (j - fd).amax();
                prop_assert!(within!("robot_kinematics::body_jacobian_matches_log_differences:66", err, 2e-10, false), "J_b vs FD: {err:e}");
            }
        }
    }

    /// `J̇_b = d/dt J_b(q + t q̇)` at t = 0, by finite differences.
    #[test]
    fn jacobian_dot_matches_differences(q in joints(), qd in velocities()) {
        for arm in arms() {
            let (j, jd) = arm.jacobian_and_derivative(&q, &qd);
            prop_assert_eq!(j, arm.body_jacobian(&q));
            prop_assert_eq!(jd, arm.body_jacobian_dot(&q, &qd));
            // Five-point stencil, error O(h⁴) ≈ 1e−13 at h = 1e−4 (roundoff ≈ 1e−12).
            let h = 1e-4;
            let j_at = |t: f64| arm.body_jacobian(&(q + qd * t));
            let fd = (j_at(-2.0 * h) - j_at(-h) * 8.0 + j_at(h) * 8.0 - j_at(2.0 * h)) / (12.0 * h);
            let err = (jd - fd).amax();
            prop_assert!(within!("robot_kinematics::jacobian_dot_matches_differences:83", err, 1e-10, false), "J̇_b vs FD: {err:e}");
            let generic = arm.clone().without_closed_form().body_jacobian_dot(&q, &qd);
            prop_assert!(within!("robot_kinematics::jacobian_dot_matches_differences:85", (generic - jd).amax(), 1e-13, false));
        }
    }

    /// Flange body twist from `J_b` equals `(g⁻¹ ġ)^∨` along a joint path.
    #[test]
    fn body_twist_is_left_trivialised_velocity(q in joints(), qd in velocities()) {
        let arm = SerialArm::ur5e();
        let h = 1e-5;
        let g_inv = arm.forward_kinematics(&q).inverse();
        let xp = se3::log(&(g_inv * arm.forward_kinematics(&(q + qd * h))));
        let xm = se3::log(&(g_inv * arm.forward_kinematics(&(q - qd * h))));
        let v = arm.body_jacobian(&q) * qd;
        prop_assert!(within!("robot_kinematics::body_twist_is_left_trivialised_velocity:98", (v - (xp - xm) / (2.0 * h)).amax(), 1e-8, false));
    }
}

/// At q5 = 0 the wrist is singular: joints 4 and 6 spin about the same
/// line, so those `J_b` columns' angular parts coincide up to sign and the
/// Jacobian loses rank. At q3 = 0 the elbow is stretched: the columns of
/// joints 2–4 become linearly dependent.
#[test]
fn singular_configurations_lose_rank() {
    let arm = SerialArm::ur5e();
    let wrist = Vector6::new(0.3, -1.0, 1.2, -0.4, 0.0, 0.7);
    let elbow = Vector6::new(0.3, -1.0, 0.0, -0.4, 0.9, 0.7);
    let regular = Vector6::new(0.3, -1.0, 1.2, -0.4, 0.9, 0.7);
    let det = |q: &Vector6<f64>| arm.body_jacobian(q).determinant();
    assert!(det(&wrist).abs() < 1e-15, "{:e}", det(&wrist));
    assert!(det(&elbow).abs() < 1e-15, "{:e}", det(&elbow));
    assert!(det(&regular).abs() > 1e-3, "{:e}", det(&regular));
}
