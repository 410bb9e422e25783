//! The command line's unit tests.

use super::*;

fn p(args: &[&str]) -> Result<Command, UsageError> {
    match parse(args.iter().copied())? {
        Parsed::Run(c) => Ok(c),
        Parsed::Print(text) => panic!("printed {text}"),
    }
}

fn printed(args: &[&str]) -> String {
    match parse(args.iter().copied()) {
        Ok(Parsed::Print(text)) => text,
        other => panic!("{args:?}: {other:?}"),
    }
}

fn e(args: &[&str]) -> String {
    p(args).unwrap_err().0
}

#[test]
fn clap_definition_is_consistent() {
    Cli::command().debug_assert();
}

#[test]
fn defaults_and_values() {
    match p(&["reproduce"]).unwrap() {
        Command::Reproduce(o) => {
            assert_eq!(o.out.out, PathBuf::from("results/reproduce"));
            assert_eq!(o.sim, SimSettings::default());
        }
        c => panic!("{c:?}"),
    }
    match p(&["reproduce", "--out=x", "--period", "0.002", "--rtol=1e-6"]).unwrap() {
        Command::Reproduce(o) => {
            assert_eq!(o.out.out, PathBuf::from("x"));
            assert_eq!(o.sim.period, 0.002);
            assert_eq!(o.sim.rtol, 1e-6);
            assert_eq!(o.sim.atol, 1e-12);
        }
        c => panic!("{c:?}"),
    }
    match p(&["sweep", "--n", "7", "--seed", "9", "--model", "ur5e"]).unwrap() {
        Command::Sweep(o) => {
            assert_eq!((o.n, o.seed, o.model), (7, 9, Model::Ur5e));
            assert_eq!(o.duration, 10.0);
            assert_eq!(o.sim, SimSettings::default());
        }
        c => panic!("{c:?}"),
    }
    match p(&["sweep"]).unwrap() {
        Command::Sweep(o) => {
            assert_eq!(
                (o.n, o.seed, o.model),
                (200, DEFAULT_SEED, Model::Ur5eSeo2024)
            )
        }
        c => panic!("{c:?}"),
    }
    match p(&["simulate", "a.toml", "--out", "o"]).unwrap() {
        Command::Simulate(o) => {
            assert_eq!(o.scenario, PathBuf::from("a.toml"));
            assert_eq!(o.out.out, PathBuf::from("o"));
        }
        c => panic!("{c:?}"),
    }
}

#[test]
fn reproduce_robot_and_urdf_options() {
    match p(&["reproduce"]).unwrap() {
        Command::Reproduce(o) => {
            assert_eq!(o.arm.robot, None);
            assert_eq!((o.arm.urdf, o.arm.base, o.arm.tip), (None, None, None));
            assert_eq!((o.arm.q0, o.arm.target_position), (None, None));
        }
        c => panic!("{c:?}"),
    }
    match p(&[
        "reproduce",
        "--robot",
        "panda",
        "--q0",
        "-0.5,1,2e-1",
        "--target-position=0.4,-0.2,0.6",
    ])
    .unwrap()
    {
        Command::Reproduce(o) => {
            assert_eq!(o.arm.robot, Some(Robot::Panda));
            assert_eq!(o.arm.q0, Some(JointList(vec![-0.5, 1.0, 0.2])));
            assert_eq!(o.arm.target_position, Some(Position([0.4, -0.2, 0.6])));
        }
        c => panic!("{c:?}"),
    }
    match p(&[
        "reproduce",
        "--urdf",
        "a.urdf",
        "--base",
        "b0",
        "--tip",
        "t",
        "--q0",
        "0,0,0,0,0,0",
    ])
    .unwrap()
    {
        Command::Reproduce(o) => {
            assert_eq!(o.arm.urdf, Some(PathBuf::from("a.urdf")));
            assert_eq!(o.arm.base.as_deref(), Some("b0"));
            assert_eq!(o.arm.tip.as_deref(), Some("t"));
            assert_eq!(o.arm.q0.map(|q| q.0.len()), Some(6));
        }
        c => panic!("{c:?}"),
    }
    let cases: [(&[&str], &str); 8] = [
        (
            &["reproduce", "--robot", "kuka"],
            "invalid value 'kuka' for '--robot': expected one of ur5e, panda",
        ),
        (
            &["reproduce", "--urdf", "a.urdf", "--base", "b"],
            "missing argument",
        ),
        (
            &["reproduce", "--base", "b"],
            "missing argument --tip <LINK>, --q0 <RAD,...>, --urdf <FILE>",
        ),
        (
            &["reproduce", "--q0", "1,x"],
            "invalid value '1,x' for '--q0': 'x' is not a finite number",
        ),
        (
            &["reproduce", "--q0", "1,nan"],
            "'nan' is not a finite number",
        ),
        (
            &["reproduce", "--target-position", "1,2"],
            "expected x,y,z (3 numbers) [m], got 2",
        ),
        (
            &[
                "reproduce",
                "--robot",
                "panda",
                "--urdf",
                "a",
                "--base",
                "b",
                "--tip",
                "c",
                "--q0",
                "1",
            ],
            "'--robot'",
        ),
        (&["reproduce", "--q0"], "option '--q0' needs a value"),
    ];
    for (args, needle) in cases {
        let msg = e(args);
        assert!(msg.contains(needle), "{args:?}: {msg}");
        assert!(!msg.contains('\n'), "{args:?}: {msg}");
    }
    let help = printed(&["reproduce", "--help"]);
    for flag in [
        "--robot <ROBOT>",
        "--urdf <FILE>",
        "--base <LINK>",
        "--tip <LINK>",
        "--q0 <RAD,...>",
        "--target-position <X,Y,Z>",
    ] {
        assert!(help.contains(flag), "{flag}: {help}");
    }
}

#[test]
fn value_enums_name_what_they_parse() {
    for m in [Model::Ur5eSeo2024, Model::Ur5e, Model::Ur5eBare] {
        assert_eq!(Model::from_str(m.name(), false), Ok(m));
    }
    for l in Law::ALL {
        assert_eq!(Law::from_str(l.name(), false), Ok(l));
    }
    assert_eq!(Model::value_variants().len(), 3);
    assert_eq!(Law::value_variants(), &Law::ALL);
}

#[test]
fn period_must_divide_the_sampling_period() {
    for ok in [0.01, 0.005, 0.002, 0.001, 0.0005, 1e-5] {
        assert_eq!(check_period(ok), Ok(ok), "{ok}");
    }
    for bad in [0.003, 0.02, 0.0015, 0.0, -0.001, f64::NAN, f64::INFINITY] {
        assert!(check_period(bad).is_err(), "{bad}");
    }
    assert!(check_period(0.003)
        .unwrap_err()
        .contains("must divide 0.01"));
    assert!(check_duration(0.015)
        .unwrap_err()
        .contains("multiple of 0.01 s"));
    assert!(check_duration(601.0).unwrap_err().contains("at most 600"));
    assert_eq!(check_duration(5.0), Ok(5.0));
    assert!(check_tolerance(0.0).is_err());
    assert_eq!(
        parse_count("0").unwrap_err(),
        "expected an integer from 1 to 100000"
    );
    assert!(parse_seed("-3").is_err());
    assert!(parse_out("").is_err());
}

#[test]
fn help_and_version() {
    for args in [&[][..], &["--help"], &["help"]] {
        let t = printed(args);
        assert!(t.contains("Commands:"), "{args:?}: {t}");
        for c in [
            "reproduce",
            "sweep",
            "sensitivity",
            "safety",
            "contact",
            "simulate",
        ] {
            assert!(t.contains(&format!("\n  {c} ")), "{c}: {t}");
        }
    }
    assert!(printed(&["reproduce", "--help"]).contains("--period <SEC>"));
    assert!(printed(&["sweep", "-h"]).contains("--n <N>"));
    assert!(printed(&["help", "sensitivity"]).contains("stability limit"));
    assert!(printed(&["safety", "--help"]).contains("Usage: gic safety"));
    assert!(printed(&["simulate", "--help"]).contains("SCENARIO.toml"));
    assert_eq!(
        printed(&["--version"]),
        format!("gic {}\n", env!("CARGO_PKG_VERSION"))
    );
    // --help wins over the other flags.
    assert!(printed(&["reproduce", "--out", "x", "--help"]).contains("Usage: gic reproduce"));
}

#[test]
fn each_command_has_its_own_default_folder() {
    for c in ["reproduce", "sweep", "sensitivity", "safety", "contact"] {
        let Parsed::Run(mut cmd) = parse([c]).unwrap() else {
            panic!()
        };
        assert_eq!(*out_of(&mut cmd), PathBuf::from("results").join(c), "{c}");
    }
    let Parsed::Run(mut cmd) = parse(["simulate", "a.toml"]).unwrap() else {
        panic!()
    };
    assert_eq!(*out_of(&mut cmd), PathBuf::from("results/simulate"));
    // An explicit --out, even "results", is kept.
    let Parsed::Run(mut cmd) = parse(["simulate", "a.toml", "--out", "results"]).unwrap() else {
        panic!()
    };
    assert_eq!(*out_of(&mut cmd), PathBuf::from("results"));
}

#[test]
fn safety_options_and_their_defaults() {
    let none = ArmArgs {
        robot: None,
        urdf: None,
        base: None,
        tip: None,
        q0: None,
        target_position: None,
    };
    let want = SafetyOpts {
        out: PathBuf::from("results/safety"),
        arm: none.clone(),
        armature: None,
        plant_inertia_scale: 1.0,
        plant_joint_damping: 0.0,
        payload: 0.0,
        torque_rate: None,
        runtime: false,
    };
    assert_eq!(p(&["safety"]).unwrap(), Command::Safety(want.clone()));
    assert_eq!(
        p(&[
            "safety",
            "--out=x/y",
            "--robot",
            "panda",
            "--plant-inertia-scale",
            "1.5",
            "--plant-joint-damping=0.25",
            "--payload",
            "2",
            "--torque-rate",
            "1000",
        ])
        .unwrap(),
        Command::Safety(SafetyOpts {
            out: PathBuf::from("x/y"),
            arm: ArmArgs {
                robot: Some(Robot::Panda),
                ..none.clone()
            },
            armature: None,
            plant_inertia_scale: 1.5,
            plant_joint_damping: 0.25,
            payload: 2.0,
            torque_rate: Some(1000.0),
            runtime: false,
        })
    );
    assert_eq!(
        p(&[
            "safety",
            "--urdf",
            "ur10.urdf",
            "--base",
            "base_link",
            "--tip",
            "tool0",
            "--q0",
            "0,-1.5,1.5,-1.5,-1.5,0",
            "--target-position",
            "0.5,0.2,0.6",
            "--armature",
            "0.05",
        ])
        .unwrap(),
        Command::Safety(SafetyOpts {
            arm: ArmArgs {
                urdf: Some(PathBuf::from("ur10.urdf")),
                base: Some("base_link".into()),
                tip: Some("tool0".into()),
                q0: Some(JointList(vec![0.0, -1.5, 1.5, -1.5, -1.5, 0.0])),
                target_position: Some(Position([0.5, 0.2, 0.6])),
                ..none.clone()
            },
            armature: Some(0.05),
            ..want.clone()
        })
    );
    // Zero friction and no payload are the defaults, so accepted as values.
    assert!(p(&["safety", "--plant-joint-damping", "0", "--payload", "0"]).is_ok());
    for (args, needle) in [
        (
            &["safety", "--period", "0.001"][..],
            "unknown option '--period'",
        ),
        (&["safety", "--out"], "'--out' needs a value"),
        (&["safety", "--out", ""], "expected a folder path"),
        (&["safety", "now"], "unexpected argument 'now'"),
        (
            &["safety", "--robot", "kuka"],
            "expected one of ur5e, panda",
        ),
        (
            &["safety", "--armature", "-0.1"],
            "invalid value '-0.1' for '--armature': expected an armature in kg m^2, finite and ≥ 0",
        ),
        (&["safety", "--armature", "nan"], "'--armature'"),
        (
            &["safety", "--torque-rate", "nan"],
            "invalid value 'nan' for '--torque-rate': expected a torque rate in N m/s, finite and > 0",
        ),
        (
            &["safety", "--torque-rate", "0"],
            "invalid value '0' for '--torque-rate'",
        ),
        (
            &["safety", "--torque-rate=-5"],
            "invalid value '-5' for '--torque-rate'",
        ),
        (
            &["safety", "--urdf", "arm.urdf", "--base", "b", "--tip", "t"],
            "--q0",
        ),
        (&["safety", "--base", "b"], "--urdf"),
        (
            &["safety", "--robot", "panda", "--urdf", "a.urdf"],
            "option '--robot' given twice or with a conflicting option",
        ),
        (
            &["safety", "--plant-inertia-scale", "0"],
            "invalid value '0' for '--plant-inertia-scale': expected a finite number > 0",
        ),
        (
            &["safety", "--plant-inertia-scale", "-2"],
            "'--plant-inertia-scale'",
        ),
        (
            &["safety", "--plant-inertia-scale", "inf"],
            "expected a finite number > 0",
        ),
        (
            &["safety", "--plant-joint-damping", "-0.1"],
            "invalid value '-0.1' for '--plant-joint-damping': expected a finite number ≥ 0",
        ),
        (
            &["safety", "--plant-joint-damping", "nan"],
            "'--plant-joint-damping'",
        ),
        (
            &["safety", "--payload", "-1"],
            "invalid value '-1' for '--payload': expected a mass in kg",
        ),
        (&["safety", "--payload", "two"], "'--payload'"),
    ] {
        let msg = e(args);
        assert!(msg.contains(needle), "{args:?}: {msg}");
        assert!(!msg.contains('\n'), "{args:?}: {msg}");
    }
}

#[test]
fn errors_name_the_problem_in_one_line() {
    let cases: [(&[&str], &str); 20] = [
        (
            &["reproduce", "--bogus"],
            "unknown option '--bogus' for `gic reproduce`",
        ),
        (
            &["reproduce", "--period", "-1"],
            "invalid value '-1' for '--period'",
        ),
        (
            &["reproduce", "--period", "nan"],
            "invalid value 'nan' for '--period'",
        ),
        (
            &["reproduce", "--period"],
            "option '--period' needs a value",
        ),
        (&["reproduce", "--period", "0.003"], "must divide 0.01"),
        (&["reproduce", "--period", "0.02"], "must divide 0.01"),
        (
            &["reproduce", "--rtol", "0"],
            "invalid value '0' for '--rtol'",
        ),
        (&["sweep", "--n", "0"], "invalid value '0' for '--n'"),
        (&["sweep", "--n", "abc"], "'--n'"),
        (
            &["sweep", "--seed", "-3"],
            "invalid value '-3' for '--seed'",
        ),
        (
            &["sweep", "--model", "kuka"],
            "invalid value 'kuka' for '--model': expected one of",
        ),
        (
            &["sweep", "--out", "x", "extra"],
            "unexpected argument 'extra'",
        ),
        (&["sweep", "--duration", "0.015"], "multiple of 0.01 s"),
        (&["frobnicate"], "unknown command 'frobnicate'"),
        (
            &["sensitivity", "--period", "0.001"],
            "unknown option '--period'",
        ),
        (
            &["help", "sweep", "--bogus"],
            "unexpected argument '--bogus'",
        ),
        (&["--verbose"], "unexpected option '--verbose'"),
        (&["simulate"], "missing argument"),
        (&["reproduce", "--out", "a", "--out", "b"], "'--out'"),
        (
            &["simulate", "a.toml", "b.toml"],
            "unexpected argument 'b.toml'",
        ),
    ];
    for (args, needle) in cases {
        let msg = e(args);
        assert!(msg.contains(needle), "{args:?}: {msg}");
        assert!(!msg.contains('\n'), "{args:?}: {msg}");
    }
    assert!(p(&["reproduce", "--period", "0.0005"]).is_ok());
    assert!(p(&["reproduce", "--period", "1e-5"]).is_ok());
    assert!(e(&["sweep", "--model", "kuka"]).contains("ur5e-seo2024, ur5e, ur5e-bare"));
}
