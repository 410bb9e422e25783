//! Which gravity the robot compensates (issue 23.3): a robot that adds only
//! its links' gravity (MuJoCo's gravcomp, libfranka without `setLoad`, UR
//! without the payload on the pendant) holds a declared payload when it is
//! sent `SafeStep::command(RobotGravity::Arm)`, and lets it sag `m·g/k_t`
//! when it is sent `gravity_compensated()` (`τ − G` with the payload).

use crate::safety_common;

use gic::control::{Desired, Limits, RobotGravity, SafeController};
use gic::nalgebra::{Matrix3, SVector, Vector3};
use gic::robot::SerialArm;
use gic::sim::{paper, GravityCompensation, Plant, PlantState};

/// Final position error (m) after holding the start pose for 3 s with the
/// payload declared to the controller, the robot compensating only `bare`.
fn sag<const N: usize>(
    bare: &SerialArm<N>,
    limits: &Limits<N>,
    h: f64,
    q0: SVector<f64, N>,
    send: RobotGravity,
) -> f64 {
    let model = bare
        .clone()
        .with_payload(
            1.0,
            Vector3::new(0.0, 0.0, 0.05),
            Matrix3::identity() * 1e-3,
        )
        .unwrap();
    let [(_, gic1), _, _] = paper::controllers().unwrap();
    let mut safe = SafeController::new(gic1, *limits, h, &model)
        .unwrap()
        .with_robot_gravity(send);
    let robot = Plant {
        torque_limits: Some(*limits.torque()),
        gravity_compensation: GravityCompensation::Of(bare),
        ..Plant::new(&model)
    };
    let target = Desired::at_rest(model.forward_kinematics(&q0));
    let mut s = PlantState {
        t: 0.0,
        q: q0,
        qd: SVector::zeros(),
    };
    for _ in 0..(3.0 / h).round() as usize {
        let step = safe.step(&model, &s.q, &s.qd, &target).unwrap();
        robot.step(&mut s, &step.command(send), h).unwrap();
    }
    (model.forward_kinematics(&s.q).translation() - target.pose.translation()).norm()
}

#[test]
fn declared_payload_is_held_by_a_robot_that_compensates_its_arm_only() {
    let ur5e = safety_common::ur5e();
    let panda = safety_common::panda();
    for (label, held, dropped) in [
        (
            "UR5e 500 Hz",
            sag(
                &ur5e,
                &Limits::ur5e(),
                0.002,
                paper::q0(),
                RobotGravity::Arm,
            ),
            sag(
                &ur5e,
                &Limits::ur5e(),
                0.002,
                paper::q0(),
                RobotGravity::ArmAndPayload,
            ),
        ),
        (
            "Panda 1 kHz",
            sag(
                &panda,
                &Limits::franka_panda(),
                0.001,
                safety_common::panda_start(),
                RobotGravity::Arm,
            ),
            sag(
                &panda,
                &Limits::franka_panda(),
                0.001,
                safety_common::panda_start(),
                RobotGravity::ArmAndPayload,
            ),
        ),
    ] {
        println!("{label}: sag {held:.2e} m sent command(Arm), {dropped:.3} m sent τ − G");
        assert!(held < 1e-3, "{label}: sag {held} m with command(Arm)");
        // m·g/k_t = 1 · 9.81 / 100 = 98 mm: the wrong convention drops it.
        assert!(dropped > 0.05, "{label}: sag {dropped} m with τ − G");
    }
}
