//! The checked constructor, armature validation, and bad joint input.

use gic::robot::{DhLink, LinkField, ModelError, RobotError, SerialArm, StateInput};
use nalgebra::{Matrix3, Vector6};

fn good() -> [DhLink; 6] {
    *SerialArm::ur5e().links()
}

#[test]
fn presets_pass_validation_and_round_trip() {
    for arm in [SerialArm::ur5e(), SerialArm::ur5e_seo2024()] {
        let rebuilt = SerialArm::new(*arm.links()).expect("preset must validate");
        assert_eq!(rebuilt, arm);
        assert!(rebuilt.uses_closed_form());
        assert_eq!(arm.armature(), &Vector6::zeros());
    }
    // The slip documented on ur5e_seo2024: link 3 carries link 1's mass and COM.
    let seo = SerialArm::ur5e_seo2024();
    assert_eq!(seo.links()[2].mass, seo.links()[0].mass);
    assert_eq!(seo.links()[2].com, seo.links()[0].com);
}

#[test]
fn rejects_bad_link_tables() {
    let mut t = good();
    t[2].mass = 0.0;
    assert_eq!(
        SerialArm::new(t),
        Err(ModelError::NonPositiveMass { link: 2, mass: 0.0 })
    );
    let mut t = good();
    t[1].mass = -1.0;
    assert!(matches!(
        SerialArm::new(t),
        Err(ModelError::NonPositiveMass { link: 1, .. })
    ));
    let mut t = good();
    t[4].com.y = f64::NAN;
    assert_eq!(
        SerialArm::new(t),
        Err(ModelError::NonFinite {
            link: 4,
            field: LinkField::Com
        })
    );
    let mut t = good();
    t[0].d = f64::INFINITY;
    assert_eq!(
        SerialArm::new(t),
        Err(ModelError::NonFinite {
            link: 0,
            field: LinkField::Dh
        })
    );
    let mut t = good();
    t[3].inertia[(0, 1)] += 1e-4;
    assert!(matches!(
        SerialArm::new(t),
        Err(ModelError::NonSymmetricInertia { link: 3, .. })
    ));
    let mut t = good();
    t[5].inertia = Matrix3::from_diagonal(&nalgebra::Vector3::new(1.0, -1.0, 1.0));
    assert!(matches!(
        SerialArm::new(t),
        Err(ModelError::NotPositiveDefinite { link: 5, .. })
    ));
    let mut t = good();
    t[5].inertia = Matrix3::new(1.0, 2.0, 0.0, 2.0, 1.0, 0.0, 0.0, 0.0, 1.0); // eigenvalues 3, −1, 1
    assert!(matches!(
        SerialArm::new(t),
        Err(ModelError::NotPositiveDefinite { link: 5, .. })
    ));
    // Positive definite but 1 + 1 < 3: no mass distribution has these moments.
    let mut t = good();
    t[1].inertia = Matrix3::from_diagonal(&nalgebra::Vector3::new(1.0, 1.0, 3.0));
    assert_eq!(
        SerialArm::new(t),
        Err(ModelError::TriangleInequality { link: 1 })
    );
    // Same violation hidden by a rotation of the axes.
    let r = nalgebra::Rotation3::from_euler_angles(0.3, -0.7, 1.1);
    let mut t = good();
    t[1].inertia =
        r * Matrix3::from_diagonal(&nalgebra::Vector3::new(3.0, 1.0, 1.0)) * r.transpose();
    t[1].inertia = (t[1].inertia + t[1].inertia.transpose()) * 0.5;
    assert_eq!(
        SerialArm::new(t),
        Err(ModelError::TriangleInequality { link: 1 })
    );
    // A flat plate sits exactly on the boundary I₁ + I₂ = I₃ and is accepted,
    // also with rounding from a rotation of the axes.
    let mut t = good();
    t[1].inertia =
        r * Matrix3::from_diagonal(&nalgebra::Vector3::new(0.1, 0.3, 0.2)) * r.transpose();
    t[1].inertia = (t[1].inertia + t[1].inertia.transpose()) * 0.5;
    assert!(SerialArm::new(t).is_ok());
    // Just past the boundary is not.
    let mut t = good();
    t[1].inertia =
        r * Matrix3::from_diagonal(&nalgebra::Vector3::new(0.1, 0.3, 0.199)) * r.transpose();
    t[1].inertia = (t[1].inertia + t[1].inertia.transpose()) * 0.5;
    assert_eq!(
        SerialArm::new(t),
        Err(ModelError::TriangleInequality { link: 1 })
    );
    // A thin rod is inside the cone and is accepted.
    let mut t = good();
    t[1].inertia =
        r * Matrix3::from_diagonal(&nalgebra::Vector3::new(0.0 + 1e-9, 0.2, 0.2)) * r.transpose();
    t[1].inertia = (t[1].inertia + t[1].inertia.transpose()) * 0.5;
    assert!(SerialArm::new(t).is_ok());
}

#[test]
fn armature_validation() {
    let arm = SerialArm::ur5e();
    let bad = Vector6::new(0.1, 0.1, -0.1, 0.1, 0.1, 0.1);
    assert!(matches!(
        arm.clone().try_with_armature(&bad),
        Err(ModelError::NegativeArmature { link: 2, .. })
    ));
    let nan = Vector6::new(0.1, f64::NAN, 0.1, 0.1, 0.1, 0.1);
    assert_eq!(
        arm.clone().try_with_armature(&nan),
        Err(ModelError::NonFinite {
            link: 1,
            field: LinkField::Armature
        })
    );
    let ok = arm
        .clone()
        .try_with_armature(&Vector6::repeat(0.1))
        .unwrap();
    assert_eq!(ok, arm.with_armature(&Vector6::repeat(0.1)));
}

#[test]
fn errors_display() {
    let e = ModelError::TriangleInequality { link: 3 };
    assert!(e.to_string().contains("triangle"));
    let e = RobotError::NonFinite {
        input: StateInput::Torque,
        joint: 2,
    };
    assert!(e.to_string().contains("Torque") && e.to_string().contains('2'));
    let _: &dyn std::error::Error = &e;
    let _: &dyn std::error::Error = &ModelError::NonPositiveMass { link: 0, mass: 0.0 };
}

/// Non-finite joint values: checked entry points return typed errors; the
/// fast methods never panic and every output that depends on the bad
/// coordinate is NaN (here: each method's output contains a NaN).
#[test]
fn non_finite_joint_values() {
    let arm = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
    let q0 = Vector6::new(0.2, -0.5, 0.4, 0.6, -0.5, 0.2);
    let v0 = Vector6::new(0.1, 0.2, -0.3, 0.4, -0.5, 0.6);
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for i in 0..6 {
            let mut q = q0;
            q[i] = bad;
            let mut v = v0;
            v[i] = bad;
            assert_eq!(
                arm.check_state(&q, &v0),
                Err(RobotError::NonFinite {
                    input: StateInput::Position,
                    joint: i
                })
            );
            assert_eq!(
                arm.check_state(&q0, &v),
                Err(RobotError::NonFinite {
                    input: StateInput::Velocity,
                    joint: i
                })
            );
            assert_eq!(
                arm.forward_dynamics(&q0, &v0, &v),
                Err(RobotError::NonFinite {
                    input: StateInput::Torque,
                    joint: i
                })
            );
            assert!(arm.forward_dynamics(&q, &v0, &v0).is_err());
            assert!(arm.forward_dynamics(&q0, &v, &v0).is_err());
            let has_nan = |x: &[f64]| x.iter().any(|y| y.is_nan());
            let pose = arm.forward_kinematics(&q);
            assert!(has_nan(pose.rotation().matrix().as_slice()));
            // J_b does not depend on q₁; with q₁ bad it must stay exact.
            let j = arm.body_jacobian(&q);
            if i == 0 {
                assert_eq!(j, arm.body_jacobian(&q0));
            } else {
                assert!(has_nan(j.as_slice()));
            }
            // J̇_b does not depend on q̇₁ (no later column moves with it).
            let jd = arm.body_jacobian_dot(&q0, &v);
            if i == 0 {
                assert_eq!(jd, arm.body_jacobian_dot(&q0, &v0));
            } else {
                assert!(has_nan(jd.as_slice()));
            }
            assert!(has_nan(arm.inverse_dynamics(&q0, &v, &v0).as_slice()));
            assert!(has_nan(arm.inverse_dynamics(&q0, &v0, &v).as_slice()));
            assert!(has_nan(
                arm.inverse_dynamics_ref(&q0, &v0, &v, &v0).as_slice()
            ));
            assert!(has_nan(arm.coriolis_matrix(&q0, &v).as_slice()));
            assert!(arm.kinetic_energy(&q0, &v).is_nan());
            // The dynamics are invariant under the base joint's angle q₁,
            // and the recursions never touch it: a bad q₁ changes nothing.
            if i == 0 {
                assert_eq!(
                    arm.inverse_dynamics(&q, &v0, &v0),
                    arm.inverse_dynamics(&q0, &v0, &v0)
                );
                assert_eq!(arm.mass_matrix(&q), arm.mass_matrix(&q0));
                assert_eq!(arm.coriolis_matrix(&q, &v0), arm.coriolis_matrix(&q0, &v0));
                assert_eq!(arm.gravity(&q), arm.gravity(&q0));
                assert_eq!(arm.potential_energy(&q), arm.potential_energy(&q0));
            } else {
                assert!(has_nan(arm.inverse_dynamics(&q, &v0, &v0).as_slice()));
                assert!(has_nan(
                    arm.inverse_dynamics_ref(&q, &v0, &v0, &v0).as_slice()
                ));
                assert!(has_nan(arm.mass_matrix(&q).as_slice()));
                assert!(has_nan(arm.coriolis_matrix(&q, &v0).as_slice()));
                assert!(arm.kinetic_energy(&q, &v0).is_nan());
            }
            if (1..5).contains(&i) {
                assert!(has_nan(arm.gravity(&q).as_slice()));
                assert!(arm.potential_energy(&q).is_nan());
            }
        }
    }
    assert_eq!(arm.check_state(&q0, &v0), Ok(()));
    // Finite but absurd inputs: a typed error, not a non-finite "result".
    let huge = Vector6::repeat(1e300);
    assert_eq!(
        arm.forward_dynamics(&q0, &huge, &v0),
        Err(RobotError::Overflow)
    );
    assert_eq!(
        arm.forward_dynamics(&q0, &v0, &huge)
            .map(|x| x.iter().all(|y| y.is_finite())),
        Ok(true)
    );
    // Negative armature (unchecked `with_armature`) can break M's definiteness.
    let broken = SerialArm::ur5e().with_armature(&Vector6::repeat(-1.0));
    assert_eq!(
        broken.forward_dynamics(&q0, &v0, &v0),
        Err(RobotError::SingularMassMatrix)
    );
}
