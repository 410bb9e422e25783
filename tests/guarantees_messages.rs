//! Claim: every error a user can meet while setting up a loop says what to
//! fix: it names the input (the link, joint, gain, limit or state vector),
//! the index or field, the bad value, and what would be accepted. One table
//! row per message: the error as the library returns it, and the pieces its
//! text must contain (each checked; a row fails if any piece is missing).

use gic::control::{
    sampled_stability_limit, ControlError, ControlInput, Controller, Desired, Gain, GainDefect,
    LimitField, Limits, Posture, Potential, SafeController,
};
use gic::nalgebra::{Matrix3, Matrix6, SMatrix, SVector, Vector6};
use gic::robot::{RobotError, SerialArm, UrdfErrorKind};

const PANDA: &str = include_str!("data/panda.urdf");

fn line_of(xml: &str, needle: &str) -> usize {
    xml.lines().position(|l| l.contains(needle)).unwrap() + 1
}

fn urdf7(xml: &str, base: &str, tip: &str) -> String {
    match SerialArm::<7>::from_urdf(xml, base, tip) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("accepted"),
    }
}

fn gic1() -> Controller {
    let k = Matrix3::identity() * 100.0;
    Controller::new(Potential::lie_group(k, k), Matrix6::identity() * 50.0).unwrap()
}

fn err<T: std::fmt::Debug>(r: Result<T, ControlError>) -> ControlError {
    r.unwrap_err()
}

#[test]
fn every_message_names_input_index_value_and_what_is_accepted() {
    let arm = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
    let q0 = Vector6::new(0.2, -0.5, 0.4, 0.6, -0.5, 0.2);
    let hold = Desired::at_rest(arm.forward_kinematics(&q0));
    let c = gic1();
    let i3 = Matrix3::identity() * 100.0;
    let i6 = Matrix6::identity() * 50.0;

    let bad_type = PANDA.replacen(
        "<joint name=\"panda_joint3\" type=\"revolute\">",
        "<joint name=\"panda_joint3\" type=\"revolut\">",
        1,
    );
    let bad_child = PANDA.replacen(
        "<child link=\"panda_link4\"/>",
        "<child link=\"panda_lnk4\"/>",
        1,
    );
    let j4_limit =
        "<limit effort=\"87.0\" lower=\"-3.0718\" upper=\"-0.0698\" velocity=\"2.175\"/>";
    let mimic = PANDA.replacen(
        j4_limit,
        &format!("{j4_limit}\n        <mimic joint=\"panda_joint3\" multiplier=\"1\"/>"),
        1,
    );
    let degrees = PANDA.replacen(
        "<limit effort=\"87.0\" lower=\"-2.8973\" upper=\"2.8973\" velocity=\"2.175\"/>",
        "<limit effort=\"87.0\" lower=\"-166\" upper=\"166\" velocity=\"2.175\"/>",
        1,
    );
    let no_effort = PANDA.replacen(
        "<limit effort=\"87.0\" lower=\"-1.7628\"",
        "<limit lower=\"-1.7628\"",
        1,
    );
    let no_effort_arm =
        SerialArm::<7>::from_urdf(&no_effort, "panda_link0", "panda_link8").unwrap();
    let mut q_nan = q0;
    q_nan[3] = f64::NAN;
    let mut moving = hold;
    moving.velocity[4] = f64::INFINITY;
    let mut kp_nan = i3;
    kp_nan[(0, 1)] = f64::NAN;
    let mut kb_asym = i3;
    kb_asym[(0, 2)] = 2.0;
    let mut kd_neg = i6;
    kd_neg[(2, 2)] = -50.0;
    let mut kn_neg = SMatrix::<f64, 7, 7>::identity();
    kn_neg[(6, 6)] = -3.0;
    let mut q7_nan = SVector::<f64, 7>::zeros();
    q7_nan[5] = f64::INFINITY;

    let rows: Vec<(&str, String, Vec<String>)> = vec![
        (
            "URDF: unknown joint type",
            urdf7(&bad_type, "panda_link0", "panda_link8"),
            vec![
                format!("URDF line {}", line_of(PANDA, "name=\"panda_joint3\"")),
                "joint `panda_joint3`".into(),
                "`revolut`".into(),
                "revolute, continuous, prismatic, fixed, floating, planar".into(),
            ],
        ),
        (
            "URDF: a requested tip link that is not in the file",
            urdf7(PANDA, "panda_link0", "panda_link9"),
            vec![
                // The line of the nearest link, not of <robot>.
                format!(
                    "URDF line {}",
                    line_of(PANDA, "<link name=\"panda_link8\">")
                ),
                "link `panda_link9`".into(),
                "no <link> has this name".into(),
                "`panda_link8` (this line)".into(),
                "`panda_link7`".into(),
            ],
        ),
        (
            "URDF: a joint's child link that is not in the file",
            urdf7(&bad_child, "panda_link0", "panda_link8"),
            vec![
                format!(
                    "URDF line {}",
                    line_of(&bad_child, "<child link=\"panda_lnk4\"/>")
                ),
                "link `panda_lnk4`".into(),
                "nearest: `panda_link4`".into(),
            ],
        ),
        (
            "URDF: a mimic joint on the chain",
            urdf7(&mimic, "panda_link0", "panda_link8"),
            vec![
                format!(
                    "URDF line {}",
                    line_of(&mimic, "<mimic joint=\"panda_joint3\"")
                ),
                "joint `panda_joint4`".into(),
                "a <mimic> joint is on the chain".into(),
                "it mimics `panda_joint3`".into(),
            ],
        ),
        (
            "URDF: a revolute range in degrees",
            urdf7(&degrees, "panda_link0", "panda_link8"),
            vec![
                format!("URDF line {}", line_of(&degrees, "lower=\"-166\"")),
                "joint `panda_joint1`".into(),
                "[-166, 166] rad is wider than ±4π: degrees?".into(),
                "type=\"continuous\"".into(),
            ],
        ),
        (
            "URDF: a file path given as the XML text",
            urdf7("robots/panda.urdf", "panda_link0", "panda_link8"),
            vec![
                "`robots/panda.urdf`".into(),
                "this looks like a file path".into(),
                "SerialArm::from_urdf_file".into(),
            ],
        ),
        (
            "URDF: a base link not in the file suggests the chains' roots",
            urdf7(PANDA, "base_link", "panda_link8"),
            vec![
                format!(
                    "URDF line {}",
                    line_of(PANDA, "<link name=\"panda_link0\">")
                ),
                "link `base_link`".into(),
                "`panda_link0` (root, this line)".into(),
            ],
        ),
        (
            "URDF: a file that cannot be read",
            match SerialArm::<7>::from_urdf_file(
                "/no/such/dir/panda.urdf",
                "panda_link0",
                "panda_link8",
            ) {
                Err(e) => e.to_string(),
                Ok(_) => panic!("accepted"),
            },
            vec![
                "URDF file `/no/such/dir/panda.urdf`: cannot be read".into(),
                "not found".into(),
            ],
        ),
        (
            "safety: a URDF joint without `effort` (loaded as +∞)",
            err(Limits::<7>::from_arm(&no_effort_arm)).to_string(),
            vec![
                "torque limit".into(),
                "joint index 1 (0-based): inf".into(),
                "without `effort`".into(),
            ],
        ),
        (
            "safety: limits from an arm that has none",
            err(Limits::<6>::from_arm(&arm)).to_string(),
            vec!["the arm has no joint limits".into(), "Limits::new".into()],
        ),
        (
            "control: a NaN joint position",
            err(c.torque(&arm, &q_nan, &Vector6::zeros(), &hold)).to_string(),
            vec![
                "joint position q entry 3 (0-based) is NaN".into(),
                "must be finite".into(),
            ],
        ),
        (
            "control: an infinite desired twist",
            err(c.torque(&arm, &q0, &Vector6::zeros(), &moving)).to_string(),
            vec!["desired twist V_d entry 4 (0-based) is inf".into()],
        ),
        (
            "control: a NaN joint position in sampled_stability_limit",
            err(sampled_stability_limit(&arm, &q_nan, &i6)).to_string(),
            vec!["joint position q entry 3".into()],
        ),
        (
            "gain: a non-finite entry",
            err(Controller::new(Potential::lie_group(kp_nan, i3), i6)).to_string(),
            vec![
                "gain K_p entry (0, 1)".into(),
                "is NaN".into(),
                "must be finite".into(),
            ],
        ),
        (
            "gain: an asymmetric K_b is reported as K_b, not K_ξ",
            err(Controller::new(Potential::lie_algebra(kb_asym, i3), i6)).to_string(),
            vec![
                "gain K_b is not symmetric".into(),
                "max |K − Kᵀ| = 2e0".into(),
                "1e-12 · max |K|".into(),
            ],
        ),
        (
            "gain: K_d not positive definite",
            err(Controller::new(Potential::lie_group(i3, i3), kd_neg)).to_string(),
            vec![
                "gain K_d is not positive definite".into(),
                "λ_min = -5e1".into(),
                "needs > 0".into(),
            ],
        ),
        (
            "gain: negative null-space damping",
            err(c.with_null_space_damping(-5.0)).to_string(),
            vec![
                "gain D_n = -5 N·m·s/rad".into(),
                "needs finite and ≥ 0".into(),
            ],
        ),
        (
            "gain: posture stiffness not semidefinite",
            err(Posture::new(
                SVector::<f64, 7>::zeros(),
                kn_neg,
                SMatrix::<f64, 7, 7>::identity(),
            ))
            .to_string(),
            vec![
                "gain K_n is not positive semidefinite".into(),
                "λ_min = -3e0".into(),
                "needs ≥ 0".into(),
            ],
        ),
        (
            "gain: a non-finite posture",
            err(Posture::new(
                q7_nan,
                SMatrix::<f64, 7, 7>::identity(),
                SMatrix::<f64, 7, 7>::identity(),
            ))
            .to_string(),
            vec!["posture q_n entry 5 (0-based) is inf (rad)".into()],
        ),
        (
            "safety: a control rate in hertz given as the period",
            err(SafeController::new_unchecked(c, Limits::ur5e(), 1000.0)).to_string(),
            vec![
                "bad control period: 1000 s".into(),
                "at most 0.1 s".into(),
                "did you mean 0.001 s (1000 Hz)?".into(),
            ],
        ),
        (
            "safety: a control period in milliseconds",
            err(SafeController::new_unchecked(c, Limits::ur5e(), 1.0)).to_string(),
            vec![
                "bad control period: 1 s".into(),
                "did you mean 0.001 s (1 ms)?".into(),
            ],
        ),
        (
            "safety: a period that is milliseconds or hertz",
            err(SafeController::new_unchecked(c, Limits::ur5e(), 50.0)).to_string(),
            vec!["did you mean 0.05 s (50 ms) or 0.02 s (50 Hz)?".into()],
        ),
        (
            "safety: a zero control period",
            err(SafeController::new_unchecked(c, Limits::ur5e(), 0.0)).to_string(),
            vec![
                "bad control period: 0 s".into(),
                "must be finite and > 0".into(),
            ],
        ),
        (
            "safety: a negative control period",
            err(SafeController::new_unchecked(c, Limits::ur5e(), -0.001)).to_string(),
            vec![
                "bad control period: -0.001 s".into(),
                "must be finite and > 0".into(),
            ],
        ),
        (
            "safety: a negative armature (the unchecked with_armature)",
            err(SafeController::new(
                c,
                Limits::ur5e(),
                0.001,
                &SerialArm::ur5e().with_armature(&Vector6::new(0.1, 0.1, -0.1, 0.1, 0.1, 0.1)),
            ))
            .to_string(),
            vec![
                "bad joint armature (kg·m², finite, ≥ 0".into(),
                "at joint index 2 (0-based): -0.1".into(),
            ],
        ),
        (
            "safety: a torque limit that is not > 0",
            err(Limits::new(
                Vector6::new(150.0, 150.0, 150.0, 28.0, 28.0, -1.0),
                Vector6::repeat(3.0),
            ))
            .to_string(),
            vec![
                "torque limit (N·m, finite, > 0)".into(),
                "joint index 5 (0-based)".into(),
                ": -1".into(),
            ],
        ),
        (
            "robot: a NaN joint velocity",
            arm.check_state(&q0, &Vector6::new(0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0))
                .unwrap_err()
                .to_string(),
            vec!["Velocity entry 1 is NaN or infinite".into()],
        ),
    ];
    let mut failures = Vec::new();
    for (what, message, pieces) in &rows {
        assert!(!message.contains('\n'), "{what}: one line: {message}");
        for piece in pieces {
            if !message.contains(piece.as_str()) {
                failures.push(format!("{what}: `{piece}` missing from: {message}"));
            }
        }
    }
    // No hint that does not fit: a zero or negative period is not a unit slip.
    for (what, message, _) in &rows {
        let non_positive =
            what.contains("zero control period") || what.contains("negative control period");
        if non_positive && message.contains("did you mean") {
            failures.push(format!(
                "{what}: a unit hint for a non-positive period: {message}"
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert_eq!(rows.len(), 27);
}

/// The structured errors carry the same facts as their text: a caller can
/// act on them without parsing.
#[test]
fn the_fields_carry_what_the_text_says() {
    let arm = SerialArm::ur5e();
    let q0 = Vector6::new(0.2, -0.5, 0.4, 0.6, -0.5, 0.2);
    let hold = Desired::at_rest(arm.forward_kinematics(&q0));
    let mut qd = Vector6::zeros();
    qd[2] = f64::NEG_INFINITY;
    match gic1().torque(&arm, &q0, &qd, &hold) {
        Err(ControlError::NonFiniteInput {
            input: ControlInput::Velocity,
            index: 2,
            value,
        }) => assert_eq!(value, f64::NEG_INFINITY),
        other => panic!("{other:?}"),
    }
    let mut kpsi = Matrix3::identity();
    kpsi[(1, 1)] = -2.0;
    match Controller::new(
        Potential::lie_algebra_exact(Matrix3::identity(), kpsi),
        Matrix6::identity(),
    ) {
        Err(ControlError::BadGain {
            gain: Gain::KPsi,
            defect:
                GainDefect::NotPositive {
                    lambda_min,
                    semidefinite: false,
                },
        }) => assert!((lambda_min + 2.0).abs() < 1e-14, "{lambda_min}"),
        other => panic!("{other:?}"),
    }
    // A full K_ξ with a coupling block stays K_ξ; its λ_min is the
    // eigenvalue of the whole matrix (here 1 − 3 = −2).
    let mut k_xi = Matrix6::identity();
    k_xi[(0, 3)] = 3.0;
    k_xi[(3, 0)] = 3.0;
    match Controller::new(Potential::LieAlgebra { k_xi }, Matrix6::identity()) {
        Err(ControlError::BadGain {
            gain: Gain::KXi,
            defect: GainDefect::NotPositive { lambda_min, .. },
        }) => assert!((lambda_min + 2.0).abs() < 1e-12, "{lambda_min}"),
        other => panic!("{other:?}"),
    }
    match SerialArm::<7>::from_urdf(PANDA, "panda_link0", "panda_link9") {
        Err(RobotError::Urdf(e)) => {
            assert_eq!(e.kind, UrdfErrorKind::MissingLink);
            assert!(e.detail().starts_with("`panda_link8`"), "{e}");
            assert_eq!(e.name.as_str(), "panda_link9");
            assert!(std::mem::size_of::<RobotError>() <= 120);
        }
        other => panic!("{other:?}"),
    }
    // A negative armature is named with its joint and value, before the
    // arm is measured (it used to come out as ArmTooLight at period 0).
    let light = SerialArm::ur5e().with_armature(&Vector6::new(0.1, 0.1, 0.1, 0.1, -0.1, f64::NAN));
    match SafeController::new(gic1(), Limits::ur5e(), 0.001, &light).err() {
        Some(ControlError::BadLimit {
            what: LimitField::Armature,
            joint: Some(4),
            value,
        }) => assert_eq!(value, -0.1),
        other => panic!("{other:?}"),
    }
    // Periods up to 0.1 s are accepted, beyond refused.
    assert!(SafeController::new_unchecked(gic1(), Limits::ur5e(), 0.1).is_ok());
    assert!(SafeController::new_unchecked(gic1(), Limits::ur5e(), 0.1000001).is_err());
}
