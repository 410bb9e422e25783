//! The URDF loader: a UR5e written as a URDF from REFERENCE §3
//! (`tests/data/ur5e_dh.urdf`) agrees with `SerialArm::ur5e()`; the
//! example-robot-data Panda and UR arms agree with Pinocchio's reference
//! values (`tests/data/pinocchio_reference.json`, written by
//! `tests/data/gen_reference.py`); the loader's errors name the link or
//! joint and the line; no input makes it panic.

use gic::robot::{JointTrig, RobotError, SerialArm, UrdfErrorKind, UrdfSubject};
use nalgebra::{DMatrix, SMatrix, SVector};

const UR5E: &str = include_str!("data/ur5e_dh.urdf");
const PANDA: &str = include_str!("data/panda.urdf");

struct Rng(u64);

impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let u = (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
    fn vec<const N: usize>(&mut self, s: f64) -> SVector<f64, N> {
        SVector::from_fn(|_, _| self.uniform(-s, s))
    }
}

/// `max |a − b| / max(1, max |b|)`: relative to the quantity's scale.
fn rel<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>, b: &SMatrix<f64, R, C>) -> f64 {
    (a - b).amax() / b.amax().max(1.0)
}

#[test]
fn urdf_ur5e_agrees_with_the_dh_preset() {
    let dh = SerialArm::ur5e();
    let urdf = SerialArm::<6>::from_urdf(UR5E, "base", "flange").unwrap();
    assert!(dh.uses_closed_form());
    assert!(!urdf.uses_closed_form());
    assert!(urdf.dh_links().is_none() && dh.dh_links().is_some());
    assert!(urdf.closed_form_near_miss().is_none());
    let mut rng = Rng(7);
    let mut worst = [0.0f64; 9];
    for _ in 0..300 {
        let (q, qd, qdr, qdd) = (
            rng.vec::<6>(3.2),
            rng.vec::<6>(2.0),
            rng.vec::<6>(2.0),
            rng.vec::<6>(5.0),
        );
        let (pa, ja, jda) = dh.kinematics_and_derivative(&q, &qd);
        let (pb, jb, jdb) = urdf.kinematics_and_derivative(&q, &qd);
        let errs = [
            rel(&pa.to_homogeneous(), &pb.to_homogeneous()),
            rel(&ja, &jb),
            rel(&jda, &jdb),
            rel(&dh.mass_matrix(&q), &urdf.mass_matrix(&q)),
            rel(&dh.coriolis_matrix(&q, &qd), &urdf.coriolis_matrix(&q, &qd)),
            rel(&dh.gravity(&q), &urdf.gravity(&q)),
            rel(
                &dh.inverse_dynamics(&q, &qd, &qdd),
                &urdf.inverse_dynamics(&q, &qd, &qdd),
            ),
            rel(
                &dh.inverse_dynamics_ref(&q, &qd, &qdr, &qdd),
                &urdf.inverse_dynamics_ref(&q, &qd, &qdr, &qdd),
            ),
            (dh.potential_energy(&q) - urdf.potential_energy(&q)).abs()
                + (dh.kinetic_energy(&q, &qd) - urdf.kinetic_energy(&q, &qd)).abs(),
        ];
        for (w, e) in worst.iter_mut().zip(errs) {
            *w = w.max(e);
        }
        // The *_at variants take the same path.
        let t = JointTrig::new(&q);
        assert_eq!(urdf.gravity_at(&t), urdf.gravity(&q));
    }
    println!("worst FK, J, J̇, M, C, G, RNEA, Slotine–Li, energies: {worst:?}");
    for e in worst {
        assert!(e < 1e-13, "{worst:?}");
    }
}

fn mat(v: &serde_json::Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        })
        .collect();
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

fn vector<const N: usize>(v: &serde_json::Value) -> SVector<f64, N> {
    let a = v.as_array().unwrap();
    assert_eq!(a.len(), N);
    SVector::from_fn(|i, _| a[i].as_f64().unwrap())
}

fn drel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).amax() / b.amax().max(1.0)
}

/// One file/base/tip case against Pinocchio: worst relative error of
/// FK, J_b, M, C q̇, G, τ.
fn against_pinocchio<const N: usize>(case: &serde_json::Value) -> [f64; 6] {
    let file = case["file"].as_str().unwrap();
    let xml = std::fs::read_to_string(format!("{}/tests/data/{file}", env!("CARGO_MANIFEST_DIR")))
        .unwrap();
    // The variants of gen_reference.py, by the same replacements.
    let var = case["variant"].as_str().unwrap();
    let xml = match var {
        "tilted" => xml.replacen(
            r#"<link name="base"/>"#,
            r#"<link name="world"/><joint name="tilt" type="fixed"><parent link="world"/><child link="base"/><origin xyz="0.1 -0.2 0.3" rpy="0.3 -0.2 0.5"/></joint><link name="base"/>"#,
            1,
        ),
        "oblique" => xml.replacen(r#"<axis xyz="0 0 1"/>"#, r#"<axis xyz="0.48 -0.6 0.64"/>"#, 2),
        _ => xml,
    };
    let (base, tip) = (
        case["base"].as_str().unwrap(),
        case["tip"].as_str().unwrap(),
    );
    assert_eq!(gic::robot::moving_joint_count(&xml, base, tip).unwrap(), N);
    let arm = SerialArm::<N>::from_urdf(&xml, base, tip).unwrap();
    let mut worst = [0.0f64; 6];
    for s in case["states"].as_array().unwrap() {
        let (q, qd, qdd) = (
            vector::<N>(&s["q"]),
            vector::<N>(&s["qd"]),
            vector::<N>(&s["qdd"]),
        );
        let d = |m: SMatrix<f64, 6, N>| DMatrix::from_column_slice(6, N, m.as_slice());
        let sq = |m: SMatrix<f64, N, N>| DMatrix::from_column_slice(N, N, m.as_slice());
        let col = |v: SVector<f64, N>| DMatrix::from_column_slice(N, 1, v.as_slice());
        let h = arm.forward_kinematics(&q).to_homogeneous();
        let errs = [
            drel(
                &DMatrix::from_column_slice(4, 4, h.as_slice()),
                &mat(&s["pose"]),
            ),
            drel(&d(arm.body_jacobian(&q)), &mat(&s["jb"])),
            drel(&sq(arm.mass_matrix(&q)), &mat(&s["m"])),
            drel(
                &col(arm.coriolis_matrix(&q, &qd) * qd),
                &col(vector::<N>(&s["cqd"])),
            ),
            drel(&col(arm.gravity(&q)), &col(vector::<N>(&s["g"]))),
            drel(
                &col(arm.inverse_dynamics(&q, &qd, &qdd)),
                &col(vector::<N>(&s["tau"])),
            ),
        ];
        for (w, e) in worst.iter_mut().zip(errs) {
            *w = w.max(e);
        }
    }
    println!("{file} {var} {base} → {tip}: worst FK, J_b, M, C q̇, G, τ = {worst:?}");
    worst
}

#[test]
fn example_robot_data_arms_agree_with_pinocchio() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/pinocchio_reference.json"
    ))
    .unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    let cases = json["cases"].as_array().unwrap();
    assert!(cases.len() >= 8);
    for case in cases {
        let worst = match case["n"].as_u64().unwrap() {
            6 => against_pinocchio::<6>(case),
            7 => against_pinocchio::<7>(case),
            n => panic!("unexpected n = {n}"),
        };
        for e in worst {
            assert!(e < 1e-12, "{}: {worst:?}", case["tip"]);
        }
    }
}

/// The Panda's hand and fingers (below `panda_link8`, fingers through
/// prismatic joints) are lumped into link 7: the arm equals the same file
/// without them plus their composite as a payload, computed here by the
/// rigid-body composition rule from the file's numbers; the tip choice
/// (`panda_link8`, `panda_hand`, `panda_hand_tcp`) changes only the frame.
#[test]
fn panda_hand_and_fingers_are_lumped_into_link_7() {
    use nalgebra::{Matrix3, Rotation3, Vector3};
    let full = SerialArm::<7>::from_urdf(PANDA, "panda_link0", "panda_link8").unwrap();
    let end = PANDA.find("    <joint name=\"panda_hand_joint\"").unwrap();
    let stripped = format!("{}</robot>\n", &PANDA[..end]);
    let bare = SerialArm::<7>::from_urdf(&stripped, "panda_link0", "panda_link8").unwrap();
    // Hand (0.73 kg) and two fingers (0.015 kg) in the link-8 frame.
    let r = Rotation3::from_axis_angle(&Vector3::z_axis(), -std::f64::consts::FRAC_PI_4);
    let parts = [
        (
            0.73,
            Vector3::new(-0.01, 0.0, 0.03),
            Vector3::new(0.001, 0.0025, 0.0017),
        ),
        (
            0.015,
            Vector3::new(0.0, 0.0, 0.0584),
            Vector3::new(2.375e-6, 2.375e-6, 7.5e-7),
        ),
        (
            0.015,
            Vector3::new(0.0, 0.0, 0.0584),
            Vector3::new(2.375e-6, 2.375e-6, 7.5e-7),
        ),
    ];
    let m: f64 = parts.iter().map(|p| p.0).sum();
    let c = parts.iter().map(|p| r * p.1 * p.0).sum::<Vector3<f64>>() / m;
    let mut inertia = Matrix3::zeros();
    for (mi, ci, d) in parts {
        let off = r * ci - c;
        inertia += r.matrix() * Matrix3::from_diagonal(&d) * r.matrix().transpose()
            + (Matrix3::identity() * off.norm_squared() - off * off.transpose()) * mi;
    }
    let lumped = bare.clone().with_payload(m, c, inertia).unwrap();
    let hand = SerialArm::<7>::from_urdf(PANDA, "panda_link0", "panda_hand").unwrap();
    let tcp = SerialArm::<7>::from_urdf(PANDA, "panda_link0", "panda_hand_tcp").unwrap();
    let mut rng = Rng(11);
    for _ in 0..200 {
        let (q, qd, qdd) = (rng.vec::<7>(3.0), rng.vec::<7>(2.0), rng.vec::<7>(5.0));
        let tau = full.inverse_dynamics(&q, &qd, &qdd);
        assert!(rel(&lumped.inverse_dynamics(&q, &qd, &qdd), &tau) < 1e-14);
        assert!(rel(&hand.inverse_dynamics(&q, &qd, &qdd), &tau) < 1e-14);
        assert!(rel(&tcp.mass_matrix(&q), &full.mass_matrix(&q)) < 1e-14);
        // Without the hand the dynamics differ visibly.
        assert!((bare.gravity(&q) - full.gravity(&q)).amax() > 1e-3 || q[1].abs() < 0.1);
    }
}

#[test]
fn joint_limits_are_read() {
    let arm = SerialArm::<7>::from_urdf(PANDA, "panda_link0", "panda_link8").unwrap();
    let l = arm.joint_limits().unwrap();
    assert_eq!(l[0].position, Some((-2.8973, 2.8973)));
    assert_eq!((l[0].velocity, l[0].effort), (2.175, 87.0));
    let (lo, hi, vel, eff) = arm.limit_arrays().unwrap();
    assert_eq!(
        (lo[3], hi[3], vel[6], eff[6]),
        (-3.0718, -0.0698, 2.61, 12.0)
    );
    assert!(SerialArm::ur5e().joint_limits().is_none());
    let ur5e = SerialArm::<6>::from_urdf(UR5E, "base", "flange").unwrap();
    assert_eq!(
        ur5e.limit_arrays().unwrap().3,
        [150.0, 150.0, 150.0, 28.0, 28.0, 28.0]
    );
    // A continuous joint has no position limit.
    let cont = UR5E.replacen("type=\"revolute\"", "type=\"continuous\"", 1);
    let arm = SerialArm::<6>::from_urdf(&cont, "base", "flange").unwrap();
    assert_eq!(arm.joint_limits().unwrap()[0].position, None);
    assert_eq!(arm.limit_arrays().unwrap().0[0], f64::NEG_INFINITY);
}

#[test]
fn rotated_axes_and_a_rotated_base_keep_the_urdf_frames() {
    // Every joint of the UR5e turned to the axis −z (angles negate), then
    // to a general axis with the whole base tilted: FK and J_b still match
    // an arm built from the same frames with axis +z and q negated.
    let neg = UR5E.replace("<axis xyz=\"0 0 1\"/>", "<axis xyz=\"0 0 -2\"/>");
    let a = SerialArm::<6>::from_urdf(&neg, "base", "flange").unwrap();
    let b = SerialArm::<6>::from_urdf(UR5E, "base", "flange").unwrap();
    let mut rng = Rng(5);
    for _ in 0..50 {
        let (q, qd, qdd) = (rng.vec::<6>(3.0), rng.vec::<6>(2.0), rng.vec::<6>(5.0));
        let pa = a.forward_kinematics(&q).to_homogeneous();
        let pb = b.forward_kinematics(&-q).to_homogeneous();
        assert!(rel(&pa, &pb) < 1e-14);
        assert!(rel(&a.body_jacobian(&q), &-b.body_jacobian(&-q)) < 1e-14);
        assert!(
            rel(
                &a.inverse_dynamics(&q, &qd, &qdd),
                &-b.inverse_dynamics(&-q, &-qd, &-qdd)
            ) < 1e-13
        );
    }
}

fn urdf_err<const N: usize>(xml: &str, base: &str, tip: &str) -> gic::robot::UrdfError {
    match SerialArm::<N>::from_urdf(xml, base, tip) {
        Err(RobotError::Urdf(e)) => e,
        other => panic!("expected a URDF error, got {other:?}"),
    }
}

fn line_of(xml: &str, needle: &str) -> u32 {
    xml.lines().position(|l| l.contains(needle)).unwrap() as u32 + 1
}

#[test]
fn errors_name_the_link_or_joint_and_the_line() {
    // XML syntax.
    let broken = UR5E.replacen("<link name=\"link3\">", "<link name=\"link3\"", 1);
    let e = urdf_err::<6>(&broken, "base", "flange");
    assert_eq!(
        (e.kind, e.subject),
        (UrdfErrorKind::Xml, UrdfSubject::Parser)
    );
    assert!(e.line >= line_of(UR5E, "<link name=\"link3\">"), "{e}");
    // Missing links.
    let e = urdf_err::<6>(UR5E, "base", "tool0");
    assert_eq!(
        (e.kind, e.name.as_str()),
        (UrdfErrorKind::MissingLink, "tool0")
    );
    assert!(e.to_string().contains("link `tool0`"), "{e}");
    let e = urdf_err::<6>(UR5E, "world", "flange");
    assert_eq!(
        (e.kind, e.name.as_str()),
        (UrdfErrorKind::MissingLink, "world")
    );
    // A broken chain: the base is below the tip.
    let e = urdf_err::<6>(UR5E, "flange", "base");
    assert_eq!(
        (e.kind, e.name.as_str()),
        (UrdfErrorKind::BrokenChain, "base")
    );
    // A prismatic joint on the chain.
    let pris = UR5E.replacen(
        "<joint name=\"joint3\" type=\"revolute\">",
        "<joint name=\"joint3\" type=\"prismatic\">",
        1,
    );
    let e = urdf_err::<6>(&pris, "base", "flange");
    assert_eq!(
        e.kind,
        UrdfErrorKind::UnsupportedJoint {
            joint_type: "prismatic"
        }
    );
    assert_eq!(
        (e.name.as_str(), e.line),
        ("joint3", line_of(&pris, "name=\"joint3\""))
    );
    assert!(e.to_string().contains("unsupported"), "{e}");
    // Wrong N.
    let e = urdf_err::<7>(UR5E, "base", "flange");
    assert_eq!(
        e.kind,
        UrdfErrorKind::WrongJointCount {
            found: 6,
            expected: 7
        }
    );
    assert!(e.to_string().contains("found 6 moving joints"), "{e}");
    assert_eq!(
        gic::robot::moving_joint_count(UR5E, "base", "link3").unwrap(),
        3
    );
    // Inertia not positive definite; negative mass.
    let npd = UR5E.replacen("ixx=\"0.01505885\"", "ixx=\"-0.01505885\"", 1);
    let e = urdf_err::<6>(&npd, "base", "flange");
    assert!(
        matches!(e.kind, UrdfErrorKind::NotPositiveDefinite { .. }),
        "{e}"
    );
    assert_eq!((e.name.as_str(), e.subject), ("link2", UrdfSubject::Link));
    assert_eq!(e.line, line_of(&npd, "ixx=\"-0.01505885\""));
    let tri = UR5E.replacen("ixx=\"0.01505885\"", "ixx=\"0.9\"", 1);
    assert_eq!(
        urdf_err::<6>(&tri, "base", "flange").kind,
        UrdfErrorKind::TriangleInequality
    );
    let neg = UR5E.replacen("<mass value=\"8.058\"/>", "<mass value=\"-8.058\"/>", 1);
    let e = urdf_err::<6>(&neg, "base", "flange");
    assert_eq!(e.kind, UrdfErrorKind::NegativeMass { mass: -8.058 });
    assert_eq!(e.line, line_of(&neg, "-8.058"));
    // Non-finite and malformed numbers.
    let nan = UR5E.replacen("<mass value=\"8.058\"/>", "<mass value=\"NaN\"/>", 1);
    let e = urdf_err::<6>(&nan, "base", "flange");
    assert_eq!(e.kind, UrdfErrorKind::NonFinite { attribute: "value" });
    let inf = UR5E.replacen("xyz=\"-0.425 0 0\"", "xyz=\"-0.425 inf 0\"", 1);
    assert_eq!(
        urdf_err::<6>(&inf, "base", "flange").kind,
        UrdfErrorKind::NonFinite { attribute: "xyz" }
    );
    for bad in [
        "xyz=\"-0.425 0\"",
        "xyz=\"-0.425 0 0 1\"",
        "xyz=\"-0.425 zero 0\"",
    ] {
        let m = UR5E.replacen("xyz=\"-0.425 0 0\"", bad, 1);
        let e = urdf_err::<6>(&m, "base", "flange");
        assert_eq!(
            e.kind,
            UrdfErrorKind::Malformed { attribute: "xyz" },
            "{bad}"
        );
        assert_eq!((e.name.as_str(), e.line), ("joint3", line_of(&m, bad)));
    }
    let rpy = UR5E.replacen("rpy=\"1.5707963267948966 0 0\"", "rpy=\"1.57 0\"", 1);
    assert_eq!(
        urdf_err::<6>(&rpy, "base", "flange").kind,
        UrdfErrorKind::Malformed { attribute: "rpy" }
    );
    // Zero axis.
    let zero = UR5E.replacen("<axis xyz=\"0 0 1\"/>", "<axis xyz=\"0 0 0\"/>", 1);
    assert_eq!(
        urdf_err::<6>(&zero, "base", "flange").kind,
        UrdfErrorKind::ZeroAxis
    );
    // Not a tree; not a robot.
    let two = UR5E.replacen("<child link=\"link1\"/>", "<child link=\"link2\"/>", 1);
    assert_eq!(
        urdf_err::<6>(&two, "base", "flange").kind,
        UrdfErrorKind::MultipleParents
    );
    assert_eq!(
        urdf_err::<6>("<robt/>", "a", "b").kind,
        UrdfErrorKind::NotRobot
    );
    // Display is one line naming the place.
    let e = RobotError::Urdf(urdf_err::<6>(&pris, "base", "flange"));
    assert!(e.to_string().starts_with("URDF line "), "{e}");
}

/// Massless links are allowed (the UR5e file's flange, the Panda's link 8);
/// a massless link with a non-zero inertia must still be semidefinite.
#[test]
fn massless_links_are_accepted() {
    let zero = UR5E.replacen("<mass value=\"0.365\"/>", "<mass value=\"0\"/>", 1);
    let z = zero.replacen("ixx=\"0.00018694\"", "ixx=\"0\"", 1);
    assert!(SerialArm::<6>::from_urdf(&zero, "base", "flange").is_ok());
    assert!(SerialArm::<6>::from_urdf(&z, "base", "flange").is_err());
}

mod no_panic {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(crate::common::config(300))]
        /// A loaded Panda's methods are finite for finite joints, and its
        /// `J_b` does not read `q₁` even with the general model.
        #[test]
        fn loaded_panda_is_total(
            q in prop::array::uniform7(-1e3f64..1e3),
            qd in prop::array::uniform7(-50f64..50.0),
            q1 in -1e3f64..1e3,
        ) {
            let arm = SerialArm::<7>::from_urdf(PANDA, "panda_link0", "panda_hand_tcp").unwrap();
            let (q, qd) = (SVector::<f64, 7>::from(q), SVector::<f64, 7>::from(qd));
            let (pose, j, jd) = arm.kinematics_and_derivative(&q, &qd);
            prop_assert!(pose.to_homogeneous().iter().all(|x| x.is_finite()));
            prop_assert!(j.iter().chain(jd.iter()).all(|x| x.is_finite()));
            let tau = arm.inverse_dynamics(&q, &qd, &qd);
            let m = arm.mass_matrix(&q);
            let c = arm.coriolis_matrix(&q, &qd);
            prop_assert!(tau.iter().chain(m.iter()).chain(c.iter()).all(|x| x.is_finite()));
            prop_assert!(arm.forward_dynamics(&q, &qd, &tau).is_ok());
            let mut q2 = q;
            q2[0] = q1;
            prop_assert_eq!(arm.body_jacobian(&q2), arm.body_jacobian(&q));
        }

        /// Truncated and mutated files never panic the loader.
        #[test]
        fn mutated_urdf_never_panics(
            cut in 0usize..5000,
            at in 0usize..5000,
            byte in prop::sample::select(vec![b'<', b'>', b'"', b' ', b'0', b'-', b'e', b'/', b'x', b'.']),
            tip in prop::sample::select(vec!["flange", "link3", "base", "nope"]),
        ) {
            let mut bytes = UR5E.as_bytes().to_vec();
            let at = at % bytes.len();
            bytes[at] = byte;
            let cut = cut.min(bytes.len());
            let text = String::from_utf8_lossy(&bytes[..bytes.len() - cut % bytes.len()]).into_owned();
            let _ = SerialArm::<6>::from_urdf(&text, "base", tip);
            let _ = SerialArm::<3>::from_urdf(&text, "base", tip);
            let _ = gic::robot::moving_joint_count(&text, "base", tip);
            let _ = SerialArm::<7>::from_urdf(&text.replace("ur5e", "x"), "panda_link0", "panda_hand");
        }
    }
}

/// Tool, armature and the characteristic length work on a URDF arm as on
/// the DH arm it describes.
#[test]
fn tool_armature_and_length_on_a_urdf_arm() {
    use gic::se3::Pose;
    use nalgebra::{Rotation3, Vector3};
    let tool = Pose::new(
        Rotation3::from_euler_angles(0.1, -0.2, 0.3),
        Vector3::new(0.01, 0.02, 0.15),
    );
    let arm = SerialArm::<6>::from_urdf(UR5E, "base", "flange").unwrap();
    assert!(
        (arm.characteristic_length() - SerialArm::ur5e().characteristic_length()).abs() < 1e-15
    );
    let a = SerialArm::ur5e()
        .with_tool(tool)
        .with_armature(&SVector::repeat(0.1));
    let b = arm.with_tool(tool).with_armature(&SVector::repeat(0.1));
    assert!((a.characteristic_length() - b.characteristic_length()).abs() < 1e-15);
    assert!(b.links().iter().all(|l| l.mass == 0.0 && l.a == 0.0));
    let mut rng = Rng(3);
    for _ in 0..50 {
        let (q, qd, qdd) = (rng.vec::<6>(3.0), rng.vec::<6>(2.0), rng.vec::<6>(5.0));
        let (pa, ja, jda) = a.kinematics_and_derivative(&q, &qd);
        let (pb, jb, jdb) = b.kinematics_and_derivative(&q, &qd);
        assert!(rel(&pa.to_homogeneous(), &pb.to_homogeneous()) < 1e-14);
        assert!(rel(&ja, &jb) < 1e-14 && rel(&jda, &jdb) < 1e-14);
        let (ta, tb) = (
            a.forward_dynamics(&q, &qd, &qdd).unwrap(),
            b.forward_dynamics(&q, &qd, &qdd).unwrap(),
        );
        assert!(rel(&ta, &tb) < 1e-12);
    }
}

/// Moving joints off the chain are listed on the loaded arm (frozen at 0);
/// a mimic joint is refused on the chain but accepted off it (the Panda's
/// second finger mimics the first); the file's roots and leaves are listed;
/// the file can be read by path.
#[test]
fn frozen_joints_mimic_chain_ends_and_files() {
    use gic::robot::urdf::chain_ends;
    let names = |a: &SerialArm<7>| -> Vec<String> {
        a.frozen_joints()
            .names()
            .iter()
            .map(|n| n.as_str().to_string())
            .collect()
    };
    for tip in ["panda_link7", "panda_link8", "panda_hand"] {
        let arm = SerialArm::<7>::from_urdf(PANDA, "panda_link0", tip).unwrap();
        assert_eq!(
            names(&arm),
            ["panda_finger_joint1", "panda_finger_joint2"],
            "{tip}"
        );
        assert_eq!(arm.frozen_joints().count(), 2);
    }
    // Cut the fingers off: nothing is frozen.
    let end = PANDA.find("    <joint name=\"panda_hand_joint\"").unwrap();
    let stripped = format!("{}</robot>\n", &PANDA[..end]);
    let bare = SerialArm::<7>::from_urdf(&stripped, "panda_link0", "panda_link8").unwrap();
    assert!(bare.frozen_joints().is_empty());
    let ur5e = SerialArm::<6>::from_urdf(UR5E, "base", "flange").unwrap();
    assert!(ur5e.frozen_joints().is_empty() && SerialArm::ur5e().frozen_joints().is_empty());
    // More frozen joints than names kept: all are counted.
    let mut many = stripped.replace("</robot>\n", "");
    for k in 0..11 {
        many.push_str(&format!(
            "<link name=\"extra{k}\"/><joint name=\"extra_joint{k}\" type=\"revolute\"><parent link=\"panda_link{}\"/><child link=\"extra{k}\"/><limit effort=\"1\" velocity=\"1\" lower=\"-1\" upper=\"1\"/></joint>\n",
            1 + k % 7
        ));
    }
    many.push_str("</robot>\n");
    let arm = SerialArm::<7>::from_urdf(&many, "panda_link0", "panda_link8").unwrap();
    assert_eq!(arm.frozen_joints().count(), 11);
    assert_eq!(arm.frozen_joints().names().len(), 8);

    // A mimic joint on the chain: refused, naming it and the line of <mimic>.
    let with_mimic = PANDA.replacen(
        "<joint name=\"panda_joint2\" type=\"revolute\">",
        "<joint name=\"panda_joint2\" type=\"revolute\">\n        <mimic joint=\"panda_joint1\"/>",
        1,
    );
    let e = urdf_err::<7>(&with_mimic, "panda_link0", "panda_link8");
    assert_eq!(e.kind, UrdfErrorKind::MimicJoint);
    assert_eq!(
        (e.name.as_str(), e.detail()),
        ("panda_joint2", "panda_joint1")
    );
    assert_eq!(
        e.line,
        line_of(&with_mimic, "<mimic joint=\"panda_joint1\"/>")
    );
    // A chain that ends before it loads.
    assert!(SerialArm::<1>::from_urdf(&with_mimic, "panda_link0", "panda_link1").is_ok());

    // Degrees: refused beyond ±4π; ±2π (UR's multi-turn joints) accepted.
    let deg = UR5E.replacen("lower=\"-6.283185307179586\"", "lower=\"-360\"", 1);
    assert_ne!(deg, UR5E);
    let e = urdf_err::<6>(&deg, "base", "flange");
    assert!(matches!(e.kind, UrdfErrorKind::RangeTooWide { lower, .. } if lower == -360.0));
    let tp = std::f64::consts::TAU;
    let wide = PANDA.replacen(
        "lower=\"-2.8973\" upper=\"2.8973\"",
        &format!("lower=\"{}\" upper=\"{}\"", -2.0 * tp, 2.0 * tp),
        1,
    );
    assert!(SerialArm::<7>::from_urdf(&wide, "panda_link0", "panda_link8").is_ok());
    let wider = PANDA.replacen(
        "lower=\"-2.8973\" upper=\"2.8973\"",
        "lower=\"-12.6\" upper=\"1\"",
        1,
    );
    let e = urdf_err::<7>(&wider, "panda_link0", "panda_link8");
    assert_eq!(
        e.kind,
        UrdfErrorKind::RangeTooWide {
            lower: -12.6,
            upper: 1.0
        }
    );

    // Roots and leaves.
    let ends = chain_ends(PANDA).unwrap();
    assert_eq!(ends.roots, ["panda_link0"]);
    let mut leaves = ends.leaves.clone();
    leaves.sort();
    assert_eq!(
        leaves,
        ["panda_hand_tcp", "panda_leftfinger", "panda_rightfinger"]
    );
    let ends = chain_ends(UR5E).unwrap();
    assert_eq!((ends.roots.len(), ends.leaves.len()), (1, 1));
    assert!(SerialArm::<6>::from_urdf(UR5E, &ends.roots[0], &ends.leaves[0]).is_ok());
    assert!(chain_ends("<robot><link name=\"a\"/><link name=\"a\"/></robot>").is_err());

    // A path where the text is expected; and the file read by path.
    for path in [
        "tests/data/panda.urdf",
        "panda.URDF",
        "C:\\robots\\arm.xml",
        " ./x ",
    ] {
        let e = urdf_err::<7>(path, "panda_link0", "panda_link8");
        assert_eq!(
            (e.kind, e.subject),
            (UrdfErrorKind::LooksLikePath, UrdfSubject::File),
            "{path}"
        );
    }
    assert_eq!(urdf_err::<7>("not xml", "a", "b").kind, UrdfErrorKind::Xml);
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/panda.urdf");
    let from_file = SerialArm::<7>::from_urdf_file(path, "panda_link0", "panda_link8").unwrap();
    let from_text = SerialArm::<7>::from_urdf(PANDA, "panda_link0", "panda_link8").unwrap();
    assert_eq!(from_file, from_text);
    match SerialArm::<7>::from_urdf_file("/no/such.urdf", "panda_link0", "panda_link8") {
        Err(RobotError::Urdf(e)) => {
            assert_eq!(
                (e.kind, e.subject),
                (UrdfErrorKind::Unreadable, UrdfSubject::File)
            );
            assert_eq!(e.name.as_str(), "/no/such.urdf");
        }
        other => panic!("{other:?}"),
    }
}

/// `forward_kinematics_at`, `body_jacobian_at`, `forward_dynamics_at` and
/// `gravity_at`, which the simulator's plant calls on one `JointTrig` per
/// integrator stage, give bit for bit what the `q` methods give, on every
/// path they take: the UR5e closed form, the same table as a DH chain, a
/// tool, the URDF UR5e on a tilted base (joint 1's angle read by the
/// dynamics), the Panda (7 joints) and its TCP; and the same errors for a
/// non-finite `q`, `q̇` or `τ`.
#[test]
fn trig_variants_of_the_plant_passes_are_bit_identical() {
    let tilted_xml = UR5E.replacen(
        r#"<link name="base"/>"#,
        r#"<link name="world"/><joint name="tilt" type="fixed"><parent link="world"/><child link="base"/><origin xyz="0.1 -0.2 0.3" rpy="0.3 -0.2 0.5"/></joint><link name="base"/>"#,
        1,
    );
    let tool = gic::se3::Pose::new(
        nalgebra::Rotation3::from_euler_angles(0.1, -0.2, 0.3),
        nalgebra::Vector3::new(0.01, 0.02, 0.15),
    );
    let ur5e = SerialArm::ur5e().with_armature(&SVector::<f64, 6>::repeat(0.1));
    let six = [
        ur5e.clone(),
        ur5e.clone().without_closed_form(),
        ur5e.clone().with_tool(tool),
        SerialArm::<6>::from_urdf(&tilted_xml, "world", "flange").unwrap(),
    ];
    let seven = [
        SerialArm::<7>::from_urdf(PANDA, "panda_link0", "panda_link8").unwrap(),
        SerialArm::<7>::from_urdf(PANDA, "panda_link0", "panda_hand_tcp").unwrap(),
    ];
    assert!(six[0].uses_closed_form() && !six[1].uses_closed_form());
    let mut rng = Rng(0x5eed_7a11);
    fn check<const N: usize>(arm: &SerialArm<N>, rng: &mut Rng) -> usize {
        let mut joint_1_moves_dynamics = 0;
        for _ in 0..200 {
            let (q, qd, tau) = (rng.vec::<N>(3.0), rng.vec::<N>(2.0), rng.vec::<N>(50.0));
            let t = JointTrig::new(&q);
            assert_eq!(arm.forward_kinematics_at(&t), arm.forward_kinematics(&q));
            assert_eq!(arm.body_jacobian_at(&t), arm.body_jacobian(&q));
            assert_eq!(arm.gravity_at(&t), arm.gravity(&q));
            let qdd = arm.forward_dynamics(&q, &qd, &tau).unwrap();
            assert_eq!(arm.forward_dynamics_at(&t, &qd, &tau).unwrap(), qdd);
            // Whether joint 1's angle reaches the dynamics on this arm.
            let mut turned = q;
            turned[0] += 0.7;
            joint_1_moves_dynamics +=
                usize::from(arm.forward_dynamics(&turned, &qd, &tau).unwrap() != qdd);
        }
        for k in [0, N - 1] {
            for bad in [f64::NAN, f64::INFINITY] {
                let (mut q, mut qd, mut tau) =
                    (rng.vec::<N>(1.0), rng.vec::<N>(1.0), rng.vec::<N>(1.0));
                q[k] = bad;
                let t = JointTrig::new(&q);
                assert_eq!(
                    arm.forward_dynamics_at(&t, &qd, &tau),
                    arm.forward_dynamics(&q, &qd, &tau)
                );
                assert!(matches!(
                    arm.forward_dynamics_at(&t, &qd, &tau),
                    Err(RobotError::NonFinite { joint, .. }) if joint == k
                ));
                q[k] = 0.1;
                let t = JointTrig::new(&q);
                qd[k] = bad;
                assert_eq!(
                    arm.forward_dynamics_at(&t, &qd, &tau),
                    arm.forward_dynamics(&q, &qd, &tau)
                );
                qd[k] = 0.1;
                tau[k] = bad;
                assert_eq!(
                    arm.forward_dynamics_at(&t, &qd, &tau),
                    arm.forward_dynamics(&q, &qd, &tau)
                );
            }
        }
        joint_1_moves_dynamics
    }
    let moved: Vec<usize> = six.iter().map(|a| check(a, &mut rng)).collect();
    for a in &seven {
        check(a, &mut rng);
    }
    // Joint 1 is read by the dynamics only on the tilted base: that path is
    // covered, and the others do not depend on it.
    assert_eq!(&moved[..3], &[0, 0, 0]);
    assert_eq!(moved[3], 200);
}
