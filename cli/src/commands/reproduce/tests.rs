//! `gic reproduce`'s unit tests.

use super::*;
use crate::args::Law;
use crate::args::Model;
use crate::metrics;
use gic::robot::SerialArm;

/// The generic path of `--robot panda` / `--urdf`, fed the UR5e closed-
/// loop model and REFERENCE §5's case, gives the UR5e path's points to
/// the bit, for every case and law, held and continuous.
#[test]
fn generic_arm_path_on_the_ur5e_is_the_ur5e_path() {
    let robot = Arm {
        name: "ur5e-generic".into(),
        origin: "test".into(),
        arm: SerialArm::ur5e().with_armature(&SVector::repeat(runs::ARMATURE)),
        case: paper::ur5e_case(),
    };
    assert_eq!(robot.arm, runs::arm(Model::Ur5e));
    let settings = SimSettings::default();
    let outcomes = arm_outcomes(&robot, &settings, None);
    assert_eq!(outcomes.len(), SCENARIOS.len() * CONTROLLERS.len());
    for o in &outcomes {
        assert_eq!(o.job.model, "ur5e-generic");
        for held in [true, false] {
            let cfg = runs::config(
                &settings,
                held.then_some(settings.period),
                paper::DURATION,
                runs::SAMPLE_PERIOD,
            );
            let want =
                runs::run_scenario(&o.job.scenario, Model::Ur5e, o.job.controller, &cfg).unwrap();
            let got = if held { &o.held } else { &o.continuous };
            assert_eq!(
                got.as_ref().unwrap(),
                &want,
                "{} {}",
                o.job.scenario,
                o.job.controller
            );
        }
    }
}

#[test]
fn arm_header_names_start_target_and_timing() {
    let robot = Arm {
        name: "r".into(),
        origin: "somewhere.urdf".into(),
        arm: SerialArm::ur5e(),
        case: paper::Case::new(
            SVector::<f64, 6>::zeros(),
            gic::nalgebra::Vector3::new(0.1, 0.2, 0.3),
        ),
    };
    let h = arm_header(&robot, &SimSettings::default(), None);
    assert!(h.contains("robot r (6 joints, somewhere.urdf)"), "{h}");
    assert!(
        h.contains("q0 = [0.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.0000] rad"),
        "{h}"
    );
    assert!(h.contains("p_d = [0.1000, 0.2000, 0.3000] m"), "{h}");
    assert!(h.contains("zero-order hold, period 1 ms"), "{h}");
    let o = crate::args::parse(["reproduce", "--out", "res"]).unwrap();
    let crate::args::Parsed::Run(crate::args::Command::Reproduce(o)) = o else {
        panic!()
    };
    assert_eq!(arm_out_dir(&robot, &o), PathBuf::from("res/r"));
}

/// A 7-joint DH arm (iiwa-like kinematics) through `run_arm`,
/// from a start whose two cases stay clear of singular configurations
/// (from several others the tracking case runs into one and diverges):
/// every run completes, the outputs land in
/// `DIR/<name>`, the CSVs have seven joint columns, and GIC-1's and
/// GIC-2*'s regulation residuals are at rounding.
#[test]
fn seven_joint_arm_runs_through_the_generic_path() {
    use gic::robot::DhLink;
    use std::f64::consts::FRAC_PI_2;
    let d = [0.34, 0.0, 0.4, 0.0, 0.4, 0.0, 0.126];
    let alpha = [
        -FRAC_PI_2, FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2, 0.0,
    ];
    let mass = [4.0, 4.0, 3.0, 2.7, 1.7, 1.8, 0.3];
    let links = core::array::from_fn(|k| {
        DhLink::new(
            0.0,
            d[k],
            alpha[k],
            mass[k],
            [0.0, 0.01, 0.05],
            [0.02, 0.0, 0.0, 0.02, 0.0, 0.005],
        )
    });
    let arm = SerialArm::<7>::new(links)
        .unwrap()
        .with_armature(&SVector::repeat(runs::ARMATURE));
    let q0 = SVector::<f64, 7>::from([0.2, -0.6, 0.3, -1.8, 0.2, 1.1, 0.5]);
    let robot = Arm {
        name: "iiwa-dh".into(),
        origin: "test".into(),
        case: paper::Case::with_offset(
            &arm,
            q0,
            gic::nalgebra::Vector3::from(arm_source::TARGET_OFFSET),
        ),
        arm,
    };
    let dir = std::env::temp_dir().join(format!("gic-reproduce-seven-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let o = crate::args::parse(["reproduce", "--out", dir.to_str().unwrap()]).unwrap();
    let crate::args::Parsed::Run(crate::args::Command::Reproduce(o)) = o else {
        panic!()
    };
    let table = run_arm(&robot, &o).unwrap();
    assert!(table.contains("### regulation, model iiwa-dh"), "{table}");
    let out = dir.join("iiwa-dh");
    let json = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert_eq!(json.matches("\"model\": \"iiwa-dh\"").count(), 6, "{json}");
    let csv = std::fs::read_to_string(out.join("tracking_iiwa-dh_gic1.csv")).unwrap();
    assert!(csv
        .lines()
        .next()
        .unwrap()
        .ends_with(",tau6,tau7,qd1,qd2,qd3,qd4,qd5,qd6,qd7"));
    let outcomes = arm_outcomes(&robot, &SimSettings::default(), None);
    for o in &outcomes {
        assert!(
            o.held.is_ok() && o.continuous.is_ok(),
            "{} {}",
            o.job.scenario,
            o.job.controller
        );
        if o.job.scenario == "regulation" {
            let r = metrics::lyapunov_residual(o.continuous.as_ref().unwrap());
            let rel = r.relative.unwrap();
            if o.job.controller == Law::Gic2 {
                assert!(rel > 1e-6, "{rel:e}");
            } else {
                assert!(rel < 1e-9, "{}: {rel:e}", o.job.controller);
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
