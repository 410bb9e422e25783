//! The scenario files' unit tests.

use super::*;
use crate::args::{Law, Model};
use gic::control::Potential;
use gic::nalgebra::Vector3;
use gic::sim::paper;
use gic::so3;

const MINIMAL: &str = "name = \"t\"\nrobot = \"ur5e\"\ncontrollers = \"gic2\"\n\
    [target]\nposition = [-0.5, 0.3, 0.5]\nrotation = { axis = [0, 0, 1], angle = 0.5 }\n";

fn err(text: &str) -> String {
    parse(text).unwrap_err()
}

#[test]
fn minimal_file_takes_the_paper_defaults() {
    let s = parse(MINIMAL).unwrap();
    assert_eq!(s.name.0, "t");
    assert_eq!(s.robot.0, vec![RobotSpec::Preset(Model::Ur5e)]);
    assert_eq!(s.controllers.0, vec![Law::Gic2]);
    // The start defaults per robot (the paper's q0 on a UR5e preset).
    assert_eq!((&s.q0, &s.qd0), (&None, &None));
    assert!(s.plant.is_ideal());
    assert_eq!(s.simulation, Simulation::default());
    assert_eq!(s.settings(), SimSettings::default());
    let [g1, g2, g2x] = paper::controllers().unwrap().map(|c| c.1);
    assert_eq!(s.gains.controllers, [g1, g2, g2x]);
    assert!(s.trajectory.is_none() && s.safety.is_none());
    let r = s.target.unwrap().rotation;
    assert_eq!(r.relative_to, Frame::Base);
    assert!((so3::log(&r.rotation) - Vector3::new(0.0, 0.0, 0.5)).norm() < 1e-15);
}

#[test]
fn gains_diagonal_or_full_and_checked() {
    let full = format!(
        "{MINIMAL}[gains]\nkp = [[100, 10, 0], [10, 100, 0], [0, 0, 100]]\nkd = [50, 50, 50, 50, 50, 50]\n"
    );
    let s = parse(&full).unwrap();
    match s.gains.controller(Law::Gic1).potential() {
        Potential::LieGroup { kp, .. } => assert_eq!(kp[(0, 1)], 10.0),
        p => panic!("{p:?}"),
    }
    let not_spd = format!("{MINIMAL}[gains]\nkd = [50, 50, -50, 50, 50, 50]\n");
    let e = err(&not_spd);
    assert!(
        e.contains("line 7") && e.contains("gains") && e.contains("K_d"),
        "{e}"
    );
    let asym = format!("{MINIMAL}[gains]\nkr = [[1, 2, 0], [0, 1, 0], [0, 0, 1]]\n");
    assert!(err(&asym).contains("K_R"), "{}", err(&asym));
    let short = format!("{MINIMAL}[gains]\nkb = [1, 2]\n");
    let e = err(&short);
    assert!(
        e.contains("gains.kb") && e.contains("needs 3 entries") && e.contains("line 8"),
        "{e}"
    );
    let both = format!("{MINIMAL}[gains]\nkb = [1, 1, 1]\nkxi = [1, 1, 1, 1, 1, 1]\n");
    assert!(err(&both).contains("not both"));
}

#[test]
fn rotations_are_checked() {
    let with = |rot: &str| MINIMAL.replace("{ axis = [0, 0, 1], angle = 0.5 }", rot);
    // A unit quaternion (w, x, y, z): 90° about z.
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let s = parse(&with(&format!("{{ quaternion = [{h}, 0, 0, {h}] }}"))).unwrap();
    let r = s.target.unwrap().rotation.rotation;
    assert!((so3::log(&r) - Vector3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2)).norm() < 1e-15);
    let e = err(&with("{ quaternion = [1, 0, 0, 0.1] }"));
    assert!(
        e.contains("line 6") && e.contains("target.rotation") && e.contains("norm"),
        "{e}"
    );
    let e = err(&with("{ axis = [0, 0, 0], angle = 1 }"));
    assert!(e.contains("non-zero"), "{e}");
    // Angles are radians: beyond ±2π is refused with the hint; 2π itself,
    // −2π and 6.2 pass.
    for (angle, fails) in [
        ("90", true),
        ("-90", true),
        ("6.2832", true),
        ("360", true),
        ("6.283185307179586", false),
        ("-6.283185307179586", false),
        ("6.2", false),
        ("-3", false),
    ] {
        let text = with(&format!("{{ axis = [0, 0, 1], angle = {angle} }}"));
        match (parse(&text), fails) {
            (Err(e), true) => assert!(
                e.contains("line 6")
                    && e.contains(&format!(
                        "angle = {angle} is beyond 2π: angles are in radians"
                    )),
                "{angle}: {e}"
            ),
            (Ok(_), false) => {}
            (r, _) => panic!("angle = {angle}: {r:?}"),
        }
    }
    let e = err(&with("{ axis = [0, 0, 1], angle = 90 }"));
    assert!(e.contains("(90° would be 1.570796 rad)"), "{e}");
    let e = err(&with("{ axis = [0, 0, 1] }"));
    assert!(e.contains("either axis and angle"), "{e}");
    let e = err(&with(
        "{ axis = [0, 0, 1], angle = 1, quaternion = [1, 0, 0, 0] }",
    ));
    assert!(e.contains("either"), "{e}");
    let e = err(&with(
        "{ axis = [0, 0, 1], angle = 1, relative_to = \"tool\" }",
    ));
    assert!(e.contains("relative_to") || e.contains("tool"), "{e}");
    let s = parse(&with(
        "{ axis = [0, 0, 1], angle = 1, relative_to = \"start\" }",
    ))
    .unwrap();
    assert_eq!(s.target.unwrap().rotation.relative_to, Frame::Start);
}

#[test]
fn every_error_names_field_and_line() {
    let cases: [(&str, &str, &str); 11] = [
        (
            "robot = \"ur5e\"",
            "robot = \"kuka\"",
            "unknown robot 'kuka'",
        ),
        (
            "robot = \"ur5e\"",
            "robot = [\"ur5e\", \"ur5e\"]",
            "listed twice",
        ),
        ("controllers = \"gic2\"", "controllers = []", "empty"),
        (
            "controllers = \"gic2\"",
            "controllers = \"gic3\"",
            "unknown controller 'gic3'",
        ),
        ("name = \"t\"", "name = \"a b\"", "not a name"),
        ("name = \"t\"", "name = \"t\"\nq0 = []", "q0"),
        ("name = \"t\"", "name = \"t\"\nbogus = 1", "bogus"),
        (
            "[target]",
            "[simulation]\nhold_period = 0.003\n[target]",
            "must divide 0.01",
        ),
        (
            "[target]",
            "[simulation]\nduration = 0.015\n[target]",
            "multiple of 0.01",
        ),
        (
            "[target]",
            "[safety]\ntorque = [1, 1, 1, 1, 1, -1]\nspeed = [1, 1, 1, 1, 1, 1]\n[target]",
            "entry 6 is -1",
        ),
        (
            "[target]",
            "[trajectory]\nkind = \"spline\"\nduration = 1\n[target]",
            "unknown kind",
        ),
    ];
    for (from, to, needle) in cases {
        let text = MINIMAL.replace(from, to);
        let e = err(&text);
        assert!(e.contains(needle), "{to}: {e}");
        assert!(e.starts_with("line "), "{to}: {e}");
        assert!(!e.contains('\n'), "{to}: {e}");
    }
    // Syntax errors too.
    let e = err("name = \n");
    assert!(e.starts_with("line 1"), "{e}");
    // Cross-field rules name the key's line.
    let e = err(&MINIMAL.replace(
        "[target]",
        "[trajectory]\nkind = \"joint-path\"\nend = [0, 0, 0, 0, 0, 0]\nduration = 1\n[target]",
    ));
    assert!(e.starts_with("line 8: target: not used"), "{e}");
    let e = err("name = \"t\"\nrobot = \"ur5e\"\ncontrollers = \"gic1\"\n");
    assert!(e.contains("target: missing"), "{e}");
    let e = err(&MINIMAL.replace(
        "[target]",
        "[trajectory]\nkind = \"cubic\"\nduration = 9\n[target]",
    ));
    assert!(
        e.starts_with("line 4: trajectory: duration 9 s is longer"),
        "{e}"
    );
}

#[test]
fn plant_options_are_read_and_checked() {
    let with = |plant: &str| format!("{MINIMAL}[plant]\n{plant}\n");
    let s = parse(&with(
        "gravity_compensation = true\npayload = { mass = 1.0, com = [0, 0, 0.05], known = false }\n\
         inertia_scale = 1.1\narmature_scale = 0.5\njoint_damping = [0.1, 0.1, 0.1, 0.1, 0.1, 0.1]\n\
         torque_limits = \"robot\"\njoint_ranges = { lower = [-1, -1, -1, -1, -1, -1], upper = [1, 1, 1, 1, 1, 1] }\n\
         at_range = \"fail\"",
    ))
    .unwrap();
    let p = &s.plant;
    assert!(p.gravity_compensation && !p.payload.as_ref().unwrap().known);
    assert_eq!((p.inertia_scale, p.armature_scale), (1.1, 0.5));
    assert_eq!(p.torque_limits, Some(FromRobot::Robot));
    assert_eq!(p.at_range, AtRange::Fail);
    assert!(!p.is_ideal());
    for (plant, needle) in [
        (
            "inertia_scale = 0",
            "line 8: plant.inertia_scale: 0 must be finite and > 0",
        ),
        ("armature_scale = -1", "plant.armature_scale"),
        (
            "joint_damping = -0.5",
            "line 8: plant.joint_damping: entry 1 is -0.5",
        ),
        ("torque_limits = \"urdf\"", "expected \"robot\""),
        (
            "torque_limits = [1, 0]",
            "plant.torque_limits: entry 2 is 0",
        ),
        (
            "joint_ranges = { lower = [1], upper = [0] }",
            "lower < upper",
        ),
        ("at_range = \"bounce\"", "at_range"),
        ("bogus = 1", "bogus"),
    ] {
        let e = err(&with(plant));
        assert!(e.contains(needle), "{plant}: {e}");
        assert!(e.starts_with("line "), "{plant}: {e}");
    }
}

#[test]
fn names_match_the_command_line() {
    for m in [Model::Ur5eSeo2024, Model::Ur5e, Model::Ur5eBare] {
        let text = MINIMAL.replace("\"ur5e\"", &format!("\"{}\"", m.name()));
        assert_eq!(parse(&text).unwrap().robot.0, vec![RobotSpec::Preset(m)]);
    }
    for (robot, want) in [
        ("\"panda\"", RobotSpec::Panda),
        (
            "{ urdf = \"a.urdf\", base = \"b\", tip = \"t\" }",
            RobotSpec::Urdf {
                path: "a.urdf".into(),
                base: "b".into(),
                tip: "t".into(),
            },
        ),
    ] {
        let text = MINIMAL.replace("\"ur5e\"", robot);
        assert_eq!(parse(&text).unwrap().robot.0, vec![want]);
    }
    let text = MINIMAL.replace("\"gic2\"", "[\"gic1\", \"gic2\", \"gic2-exact\"]");
    assert_eq!(parse(&text).unwrap().controllers.0, Law::ALL.to_vec());
}
