//! A tool frame makes the tool centre point the controlled frame: its pose
//! is `FK_flange(q) · T` bit for bit, `J_tcp` matches central differences of
//! `log(g_tcp(q)⁻¹ g_tcp(q + h eᵢ))/h` and equals `Ad_{T⁻¹} J_flange`, `J̇_tcp`
//! matches differences of `J_tcp`, the UR5e closed forms and the generic
//! chain agree with a tool, every entry point agrees with every other, the
//! dynamics do not see the tool, and without a tool nothing changes bit for
//! bit. Also: `try_with_tool`'s errors, and the closed-form near-miss report
//! (issue 11 item 2).

use core::f64::consts::FRAC_PI_2;
use gic::lie::GeometryError;
use gic::robot::ur5e::{Ur5eGeometry, NEAR_MISS_TOLERANCE};
use gic::robot::{DhLink, DhParameter, JointTrig, ModelError, NearMiss, SerialArm};
use gic::se3::{self, Pose};
use nalgebra::{Matrix3, Matrix6, Rotation3, SVector, Vector3, Vector6};
use proptest::prelude::*;

use crate::robot_common;
use robot_common::joints;

/// π/2 typed to 8 digits: the misrounding this report exists for (and
/// clippy's `approx_constant` would flag in code that meant π/2).
#[allow(clippy::approx_constant)]
const MISROUNDED_HALF_PI: f64 = 1.5707963;

fn velocities() -> impl Strategy<Value = Vector6<f64>> {
    prop::array::uniform6(-2.0f64..2.0).prop_map(Vector6::from)
}

/// A pure offset along the flange axis (a straight gripper), a turned and
/// offset tool, and a general one.
fn tools() -> [Pose; 3] {
    [
        Pose::new(Rotation3::identity(), Vector3::new(0.0, 0.0, 0.15)),
        Pose::new(
            Rotation3::from_euler_angles(0.0, 0.0, 0.7),
            Vector3::new(0.02, -0.03, 0.12),
        ),
        Pose::new(
            Rotation3::from_euler_angles(0.3, -1.1, 2.0),
            Vector3::new(0.1, 0.05, 0.2),
        ),
    ]
}

fn arms() -> [SerialArm<6>; 2] {
    [SerialArm::ur5e(), SerialArm::ur5e_seo2024()]
}

/// Every arm with every tool, through the closed form and the generic chain:
/// `(bare, tooled, tool)`, `bare` on the same path as `tooled`.
fn tooled() -> Vec<(SerialArm<6>, SerialArm<6>, Pose)> {
    let mut out = Vec::new();
    for arm in arms() {
        for bare in [arm.clone(), arm.without_closed_form()] {
            for t in tools() {
                out.push((bare.clone(), bare.clone().with_tool(t), t));
            }
        }
    }
    out
}

proptest! {
    #![proptest_config(crate::common::config(500))]

    /// The TCP pose is the flange pose times `T`, exactly, from every entry
    /// point (single, combined, `*_at`).
    #[test]
    fn tool_pose_is_flange_pose_times_tool(q in joints(), qd in velocities()) {
        for (bare, arm, t) in tooled() {
            prop_assert_eq!(arm.tool(), Some(&t));
            let want = bare.forward_kinematics(&q) * t;
            prop_assert_eq!(arm.forward_kinematics(&q), want);
            let trig = JointTrig::new(&q);
            prop_assert_eq!(arm.kinematics(&q).0, want);
            prop_assert_eq!(arm.kinematics_at(&trig).0, want);
            prop_assert_eq!(arm.kinematics_and_derivative(&q, &qd).0, want);
            prop_assert_eq!(arm.kinematics_and_derivative_at(&trig, &qd).0, want);
        }
    }

    /// Column i of `J_tcp` is `log(g_tcp(q)⁻¹ g_tcp(q + h eᵢ))/h` as h → 0
    /// (central difference, h = 1e−5, error O(h²) ≈ 1e−10), and `J_tcp`
    /// equals `Ad_{T⁻¹} J_flange` built from `se3::adjoint` (≤ 1e−15).
    #[test]
    fn tool_jacobian_matches_log_differences(q in joints()) {
        for (bare, arm, t) in tooled() {
            let g_inv = arm.forward_kinematics(&q).inverse();
            let j = arm.body_jacobian(&q);
            let h = 1e-5;
            let mut fd = Matrix6::zeros();
            for i in 0..6 {
                let mut qp = q;
                qp[i] += h;
                let mut qm = q;
                qm[i] -= h;
                let xp = se3::log(&(g_inv * arm.forward_kinematics(&qp)));
                let xm = se3::log(&(g_inv * arm.forward_kinematics(&qm)));
                fd.set_column(i, &((xp - xm) / (2.0 * h)));
            }
            let err = (j - fd).amax();
            prop_assert!(within!("robot_tool::tool_jacobian_matches_log_differences:103", err, 2e-10, false), "J_tcp vs FD: {err:e}");
            let ad = se3::adjoint(&t.inverse()) * bare.body_jacobian(&q);
            let err = (j - ad).amax();
            prop_assert!(within!("robot_tool::tool_jacobian_matches_log_differences:106", err, 1e-15, false), "J_tcp vs Ad J: {err:e}");
        }
    }

    /// `J̇_tcp = d/dt J_tcp(q + t q̇)` at t = 0 (five-point stencil, error
    /// O(h⁴) ≈ 1e−13 at h = 1e−4), from every entry point, and
    /// `= Ad_{T⁻¹} J̇_flange`.
    #[test]
    fn tool_jacobian_dot_matches_differences(q in joints(), qd in velocities()) {
        for (bare, arm, t) in tooled() {
            let (j, jd) = arm.jacobian_and_derivative(&q, &qd);
            prop_assert_eq!(j, arm.body_jacobian(&q));
            prop_assert_eq!(jd, arm.body_jacobian_dot(&q, &qd));
            let (_, j2, jd2) = arm.kinematics_and_derivative_at(&JointTrig::new(&q), &qd);
            prop_assert!((j2 - j).amax() <= 1e-15 && (jd2 - jd).amax() <= 1e-14);
            let h = 1e-4;
            let j_at = |s: f64| arm.body_jacobian(&(q + qd * s));
            let fd = (j_at(-2.0 * h) - j_at(-h) * 8.0 + j_at(h) * 8.0 - j_at(2.0 * h)) / (12.0 * h);
            let err = (jd - fd).amax();
            prop_assert!(within!("robot_tool::tool_jacobian_dot_matches_differences:125", err, 1e-10, false), "J̇_tcp vs FD: {err:e}");
            let ad = se3::adjoint(&t.inverse()) * bare.body_jacobian_dot(&q, &qd);
            prop_assert!(within!("robot_tool::tool_jacobian_dot_matches_differences:127", (jd - ad).amax(), 1e-14, false), "J̇_tcp vs Ad J̇: {:e}", (jd - ad).amax());
        }
    }

    /// With a tool, the UR5e closed forms and the generic chain agree to
    /// ≤ 1e−14 on pose, `J_tcp` and `J̇_tcp`.
    #[test]
    fn tool_closed_form_matches_chain(q in joints(), qd in velocities()) {
        for arm in arms() {
            for t in tools() {
                let fast = arm.clone().with_tool(t);
                let chain = arm.clone().without_closed_form().with_tool(t);
                prop_assert!(fast.uses_closed_form() && !chain.uses_closed_form());
                let (p1, j1, d1) = fast.kinematics_and_derivative(&q, &qd);
                let (p2, j2, d2) = chain.kinematics_and_derivative(&q, &qd);
                let dr = (p1.rotation().matrix() - p2.rotation().matrix()).amax();
                let dp = (p1.translation() - p2.translation()).amax();
                let dj = (j1 - j2).amax();
                let dd = (d1 - d2).amax();
                prop_assert!(dr <= 1e-14 && dp <= 1e-14 && dj <= 1e-14 && dd <= 1e-13,
                    "dR {dr:e} dp {dp:e} dJ {dj:e} dJ̇ {dd:e}");
            }
        }
    }

    /// A tool is massless: every dynamics output is bit for bit the bare
    /// arm's.
    #[test]
    fn tool_leaves_dynamics_unchanged(q in joints(), qd in velocities(), qdd in velocities()) {
        let bare = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
        for t in tools() {
            let arm = bare.clone().with_tool(t);
            prop_assert_eq!(arm.inverse_dynamics(&q, &qd, &qdd), bare.inverse_dynamics(&q, &qd, &qdd));
            prop_assert_eq!(arm.inverse_dynamics_ref(&q, &qd, &qdd, &qd), bare.inverse_dynamics_ref(&q, &qd, &qdd, &qd));
            prop_assert_eq!(arm.mass_matrix(&q), bare.mass_matrix(&q));
            prop_assert_eq!(arm.coriolis_matrix(&q, &qd), bare.coriolis_matrix(&q, &qd));
            prop_assert_eq!(arm.gravity(&q), bare.gravity(&q));
            prop_assert_eq!(arm.kinetic_energy(&q, &qd), bare.kinetic_energy(&q, &qd));
            prop_assert_eq!(arm.potential_energy(&q), bare.potential_energy(&q));
            prop_assert_eq!(arm.forward_dynamics(&q, &qd, &qdd), bare.forward_dynamics(&q, &qd, &qdd));
        }
    }
}

/// Without a tool (never set, or reset to the identity) the arm is the
/// bare arm, and its kinematics are bit for bit the bare arm's.
#[test]
fn no_tool_is_bit_identical() {
    let bare = SerialArm::ur5e();
    assert_eq!(bare.tool(), None);
    let reset = bare
        .clone()
        .with_tool(tools()[2])
        .with_tool(Pose::identity());
    assert_eq!(reset, bare);
    assert_eq!(reset.tool(), None);
    assert_eq!(reset.characteristic_length(), bare.characteristic_length());
    let q = Vector6::new(0.2, -0.5, 0.4, 0.6, -0.5, 0.2);
    let qd = Vector6::new(0.1, 0.0, -0.2, 0.3, 0.0, 0.1);
    // The flange pose at the golden state, as published (REFERENCE §3).
    let g = bare.forward_kinematics(&Vector6::new(
        0.0, -FRAC_PI_2, FRAC_PI_2, 0.0, FRAC_PI_2, 0.0,
    ));
    assert!((g.translation() - Vector3::new(-0.4918, -0.1333, 0.4878)).amax() < 1e-15);
    assert_eq!(
        reset.kinematics_and_derivative(&q, &qd),
        bare.kinematics_and_derivative(&q, &qd)
    );
}

/// The characteristic length grows by `|p_T|`, so it stays an upper bound
/// on the controlled frame's distance from the base.
#[test]
fn tool_extends_characteristic_length() {
    let bare = SerialArm::ur5e();
    for t in tools() {
        let arm = bare.clone().with_tool(t);
        let want = bare.characteristic_length() + t.translation().norm();
        assert_eq!(arm.characteristic_length(), want);
        let q = Vector6::new(0.0, -FRAC_PI_2, 0.0, -FRAC_PI_2, 0.0, 0.0); // stretched up
        assert!(arm.forward_kinematics(&q).translation().norm() <= want);
    }
}

/// `try_with_tool` accepts rigid transformations and names what is wrong
/// with anything else.
#[test]
fn try_with_tool_rejects_bad_poses() {
    let arm = SerialArm::ur5e();
    for t in tools() {
        assert_eq!(arm.clone().try_with_tool(t), Ok(arm.clone().with_tool(t)));
    }
    let bad_p = Pose::new(Rotation3::identity(), Vector3::new(0.0, f64::NAN, 0.1));
    assert_eq!(
        arm.clone().try_with_tool(bad_p),
        Err(ModelError::InvalidTool {
            reason: GeometryError::NonFinite
        })
    );
    let mut m = Matrix3::identity();
    m[(2, 0)] = f64::INFINITY;
    let bad_r = Pose::new(Rotation3::from_matrix_unchecked(m), Vector3::zeros());
    assert_eq!(
        arm.clone().try_with_tool(bad_r),
        Err(ModelError::InvalidTool {
            reason: GeometryError::NonFinite
        })
    );
    let scaled = Pose::new(
        Rotation3::from_matrix_unchecked(Matrix3::identity() * 1.01),
        Vector3::zeros(),
    );
    match arm.clone().try_with_tool(scaled) {
        Err(ModelError::InvalidTool {
            reason: GeometryError::NotOrthogonal { deviation },
        }) => assert!(
            (deviation - 0.0201 * 3f64.sqrt()).abs() < 1e-12,
            "{deviation}"
        ),
        other => panic!("{other:?}"),
    }
    let mirror = Pose::new(
        Rotation3::from_matrix_unchecked(Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0))),
        Vector3::zeros(),
    );
    assert_eq!(
        arm.clone().try_with_tool(mirror),
        Err(ModelError::InvalidTool {
            reason: GeometryError::Reflection { det: -1.0 }
        })
    );
    let e = ModelError::InvalidTool {
        reason: GeometryError::Reflection { det: -1.0 },
    };
    assert!(e.to_string().contains("tool") && e.to_string().contains("reflection"));
}

/// A table within 1e−6 of the UR5e pattern but not on it loses the fast
/// path, and `closed_form_near_miss` names the link and parameter; exact
/// tables, far tables, other sizes and a deliberate `without_closed_form`
/// report nothing.
#[test]
fn closed_form_near_miss_names_link_and_parameter() {
    let good = *SerialArm::ur5e().links();
    for arm in [SerialArm::ur5e(), SerialArm::ur5e_seo2024()] {
        assert!(arm.uses_closed_form());
        assert_eq!(arm.closed_form_near_miss(), None);
        assert_eq!(arm.without_closed_form().closed_form_near_miss(), None);
    }
    // α₄ = π/2 typed to 8 digits.
    let mut t = good;
    t[3].alpha = MISROUNDED_HALF_PI;
    let arm = SerialArm::new(t).unwrap();
    assert!(!arm.uses_closed_form());
    assert_eq!(
        arm.closed_form_near_miss(),
        Some(NearMiss {
            link: 3,
            parameter: DhParameter::Alpha,
            value: MISROUNDED_HALF_PI,
            expected: FRAC_PI_2,
        })
    );
    // −π/2 off by one ulp-ish amount, and a second miss later: the first is named.
    let mut t = good;
    t[4].alpha = -FRAC_PI_2 + 1e-12;
    t[5].a = 3e-7;
    let miss = SerialArm::new(t).unwrap().closed_form_near_miss().unwrap();
    assert_eq!((miss.link, miss.parameter), (4, DhParameter::Alpha));
    assert_eq!(miss.expected, -FRAC_PI_2);
    // A stray micrometre in a₁, d₃.
    for (k, p) in [(0, DhParameter::A), (2, DhParameter::D)] {
        let mut t = good;
        match p {
            DhParameter::A => t[k].a = -1e-6,
            _ => t[k].d = 5e-7,
        }
        let miss = SerialArm::new(t).unwrap().closed_form_near_miss().unwrap();
        assert_eq!((miss.link, miss.parameter, miss.expected), (k, p, 0.0));
    }
    // Farther than the tolerance: a different arm, not a near miss.
    let mut t = good;
    t[3].alpha = FRAC_PI_2 + 2.0 * NEAR_MISS_TOLERANCE;
    assert_eq!(SerialArm::new(t).unwrap().closed_form_near_miss(), None);
    let mut t = good;
    t[0].alpha = MISROUNDED_HALF_PI;
    t[1].d = 0.01;
    assert_eq!(SerialArm::new(t).unwrap().closed_form_near_miss(), None);
    // NaN is never near (SerialArm::new rejects it; the detector is total).
    let mut t = good;
    t[2].alpha = f64::NAN;
    assert_eq!(Ur5eGeometry::near_miss(&t), None);
    // Unconstrained entries (a₂, a₃, d₁, d₄–d₆) are free.
    let mut t = good;
    t[1].a = -0.6;
    t[5].d = 0.2;
    assert!(SerialArm::new(t).unwrap().uses_closed_form());
    // Other sizes have no pattern.
    let four: [DhLink; 4] = core::array::from_fn(|k| good[k]);
    assert_eq!(SerialArm::new(four).unwrap().closed_form_near_miss(), None);
    // The generic fallback of a near miss is the closed form to the size of
    // the miss.
    let mut t = good;
    t[3].alpha = MISROUNDED_HALF_PI;
    let near = SerialArm::new(t).unwrap();
    let q = SVector::<f64, 6>::new(0.2, -0.5, 0.4, 0.6, -0.5, 0.2);
    let d = (near.body_jacobian(&q) - SerialArm::ur5e().body_jacobian(&q)).amax();
    assert!(d < 1e-7, "{d:e}");
}
