//! Totality of the tool, payload and near-miss API on arbitrary `f64`
//! patterns (the `guarantees_common` generators: NaN payloads, ±Inf,
//! subnormals, 1e300, arbitrary "rotations"): no input panics, the checked
//! constructors accept exactly what they document, and an arm they accept
//! (physical scale) gives finite outputs for finite joints.

use gic::robot::{ModelError, SerialArm, StateInput};
use gic::se3::Pose;
use nalgebra::{Matrix3, SVector, Vector3, Vector6};
use proptest::prelude::*;

use crate::guarantees_common;
use guarantees_common::*;

/// Every kinematics and dynamics method; with `finite` set, every output
/// must be finite.
fn drive(
    arm: &SerialArm<6>,
    q: &Vector6<f64>,
    qd: &Vector6<f64>,
    finite: bool,
) -> Result<(), TestCaseError> {
    let t = gic::robot::JointTrig::new(q);
    let _ = (arm.tool(), arm.payload(), arm.closed_form_near_miss());
    let mut out: Vec<f64> = Vec::new();
    out.extend(arm.forward_kinematics(q).to_homogeneous().iter());
    out.extend(arm.body_jacobian(q).iter());
    out.extend(arm.body_jacobian_dot(q, qd).iter());
    let (p, j, jd) = arm.kinematics_and_derivative_at(&t, qd);
    out.extend(p.to_homogeneous().iter());
    out.extend(j.iter().chain(jd.iter()));
    let (p, j) = arm.kinematics(q);
    out.extend(p.to_homogeneous().iter().chain(j.iter()));
    out.extend(arm.mass_matrix(q).iter());
    out.extend(arm.coriolis_matrix(q, qd).iter());
    out.extend(arm.gravity(q).iter());
    out.extend(arm.inverse_dynamics(q, qd, qd).iter());
    out.extend(arm.inverse_dynamics_ref_at(&t, qd, qd, qd).iter());
    out.push(arm.kinetic_energy(q, qd));
    out.push(arm.potential_energy(q));
    out.push(arm.characteristic_length());
    let fd = arm.forward_dynamics(q, qd, qd);
    if finite {
        prop_assert!(all_finite(out.iter()), "non-finite output");
        prop_assert!(fd.is_ok(), "{fd:?}");
    }
    Ok(())
}

/// A physical payload (mass ≤ 10 kg, COM within 0.3 m, principal moments
/// with the triangle inequality, arbitrary axes), sometimes a point mass.
fn payload() -> impl Strategy<Value = (f64, Vector3<f64>, Matrix3<f64>)> {
    (
        0.0..10.0f64,
        vec3(-0.3..0.3f64),
        rotation(),
        (1.0..1.9f64, 1.0..1.9f64, 1.0..1.9f64, -5.0..-1.0f64),
        any::<bool>(),
    )
        .prop_map(|(m, c, r, (l1, l2, l3, e), point)| {
            let s = if point || m == 0.0 {
                0.0
            } else {
                10f64.powf(e)
            };
            let i = with_eigenvalues(&r, [l1 * s, l2 * s, l3 * s]);
            (m, c, (i + i.transpose()) * 0.5)
        })
}

proptest! {
    #![proptest_config(crate::common::config(1000))]

    /// `try_with_tool` accepts exactly what `Pose::from_homogeneous` accepts
    /// and `with_tool` takes anything; neither, nor any method of the result,
    /// panics. A proper tool gives finite outputs for finite joints.
    #[test]
    fn tool_is_total(tool in any_pose(), good in pose(), q in vec6(mostly_ordinary()), qd in vec6(-3.0..3.0f64)) {
        let arm = SerialArm::ur5e();
        let checked = arm.clone().try_with_tool(tool);
        match Pose::from_homogeneous(&tool.to_homogeneous()) {
            Ok(_) => prop_assert_eq!(checked, Ok(arm.clone().with_tool(tool))),
            // Debug strings: a NaN deviation is not equal to itself.
            Err(reason) => prop_assert_eq!(
                format!("{checked:?}"),
                format!("{:?}", Err::<SerialArm<6>, _>(ModelError::InvalidTool { reason }))
            ),
        }
        drive(&arm.clone().with_tool(tool), &q, &qd, false)?;
        let ok = arm.try_with_tool(good);
        prop_assert!(ok.is_ok());
        let finite_q = q.iter().all(|x| x.is_finite() && x.abs() < 1e6);
        drive(&ok.unwrap(), &q, &qd, finite_q)?;
    }

    /// `with_payload` never panics on arbitrary input, returns only
    /// `InvalidPayload`, and accepts every physical payload, whose arm then
    /// gives finite outputs for finite joints (also with a tool).
    #[test]
    fn payload_is_total(
        m in any_f64(), c in any_vec3(), i in any_mat3(), good in payload(),
        tool in pose(), q in vec6(-4.0..4.0f64), qd in vec6(-3.0..3.0f64),
    ) {
        let arm = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
        match arm.clone().with_payload(m, c, i) {
            Ok(a) => {
                prop_assert!(m >= 0.0 && m.is_finite());
                drive(&a, &q, &qd, false)?;
            }
            Err(e) => prop_assert!(matches!(e, ModelError::InvalidPayload { .. }), "{e:?}"),
        }
        let (m, c, i) = good;
        let a = arm.with_payload(m, c, i);
        prop_assert!(a.is_ok(), "{:?}", a.err());
        let a = a.unwrap();
        drive(&a, &q, &qd, true)?;
        drive(&a.with_tool(tool), &q, &qd, true)?;
        prop_assert_eq!(
            SerialArm::ur5e().check_state(&SVector::repeat(f64::NAN), &qd),
            Err(gic::robot::RobotError::NonFinite { input: StateInput::Position, joint: 0 })
        );
    }

    /// `closed_form_near_miss` never panics; `Some` only for a table the
    /// fast path refused, naming an entry within 1e−6 of, but not equal to,
    /// its pattern value.
    #[test]
    fn near_miss_is_total(k in 0usize..6, which in 0usize..3, off in prop_oneof![any_f64(), -2e-6..2e-6f64]) {
        let mut t = *SerialArm::ur5e().links();
        match which {
            0 => t[k].alpha += off,
            1 => t[k].a += off,
            _ => t[k].d += off,
        }
        let miss = gic::robot::ur5e::Ur5eGeometry::near_miss(&t);
        if let Ok(arm) = SerialArm::new(t) {
            prop_assert_eq!(arm.closed_form_near_miss(), miss);
            prop_assert!(!(arm.uses_closed_form() && miss.is_some()));
        }
        if let Some(m) = miss {
            prop_assert!(m.value != m.expected && (m.value - m.expected).abs() <= 1e-6);
            prop_assert_eq!(m.link, k);
        }
    }
}
