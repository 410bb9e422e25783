//! The vendor's envelope as a whole (issue 23.1): with a torque-rate limit
//! of 1000 N·m/s (Franka's), and without one, the safety layer keeps every
//! joint speed within its limit (measured ≤ 0.991 with the governor's soft
//! speed at `GOVERNOR_SPEED_SHARE` = 0.95; 1.040 at the limit itself), and
//! the command sent (`τ − G`, what libfranka checks)
//! never moves more than `rate × period` in one period.
//!
//! Arms: the UR5e at 500 Hz, the Panda at 1 kHz (`Limits::franka_panda`),
//! and from the URDFs of `tests/data` a UR10 and a light 6-joint arm with
//! the Kinova Jaco2's joint speeds (0.63 rad/s on joints 1–3, 0.84 on 4–6:
//! the UR3's links and efforts) at 1 kHz, each with 0.1 kg·m² armature.
//! Regulation to a target 0.3 m and 90° away and the paper's tracking to
//! it, GIC-1 and GIC-2, on plants that are not the model: inertia ×0.5 and
//! ×2, joint damping 0.5 N·m·s/rad, an undeclared 1 kg payload. The robot
//! compensates the gravity it believes in and clips at its limits; ranges
//! are hard stops.

use crate::safety_common;

use gic::control::{Controller, Limits};
use gic::nalgebra::{SVector, Vector3};
use gic::robot::SerialArm;
use gic::sim::paper;
use safety_common::{assert_always_safe, run, Law, Run, TestPlant};

const RATE: f64 = 1000.0;

fn plants<const N: usize>(model: &SerialArm<N>) -> Vec<TestPlant<N>> {
    vec![
        TestPlant::model(model),
        TestPlant::scaled("inertia ×0.5", model, 0.5),
        TestPlant::scaled("inertia ×2", model, 2.0),
        TestPlant::damped("joint damping 0.5", model, 0.5),
        TestPlant::payload("undeclared 1 kg", model, 1.0),
    ]
}

/// A UR-family arm of `tests/data`, base to flange, with 0.1 kg·m² armature.
fn urdf_arm(xml: &str) -> SerialArm<6> {
    SerialArm::<6>::from_urdf(xml, "base_link", "tool0")
        .unwrap()
        .with_armature(&SVector::repeat(0.1))
}

/// Every run of one arm: the claims, and the largest speed ratio and
/// command step (over `rate·h`) seen, per (rate, case).
fn check_arm<const N: usize>(
    label: &str,
    model: &SerialArm<N>,
    limits: &Limits<N>,
    h: f64,
    q0: SVector<f64, N>,
) -> Vec<(String, f64, f64)> {
    let base = paper::Case::with_offset(model, q0, Vector3::new(0.1, 0.2, -0.2))
        .with_rotation_angle(core::f64::consts::FRAC_PI_2);
    let [(n1, gic1), (n2, gic2), _] = paper::controllers().unwrap();
    let laws: [(&str, Controller); 2] = [(n1, gic1), (n2, gic2)];
    let mut table = Vec::new();
    for rate in [Some(RATE), None] {
        let lim = match rate {
            Some(r) => limits.with_torque_rate(SVector::repeat(r)).unwrap(),
            None => *limits,
        };
        for (case, tracking) in [("regulation", false), ("tracking", true)] {
            let (mut worst_speed, mut worst_step) = (0.0f64, 0.0f64);
            for (name, c) in laws {
                for plant in plants(model) {
                    let s: Run = if tracking {
                        let traj = base.tracking(model);
                        run(Law::Safe, c, model, &plant, &lim, h, 4.0, &traj, q0)
                    } else {
                        let traj = base.regulation(model);
                        run(Law::Safe, c, model, &plant, &lim, h, 4.0, &traj, q0)
                    };
                    let at = format!(
                        "{label} {case} {name} rate {rate:?} on {}: q̇ {:.3}, step {:.3} N·m, τ {:.2}, final {:.1e} m",
                        plant.name, s.peak_speed, s.peak_command_step, s.peak_torque, s.final_position
                    );
                    println!("{at}");
                    assert_always_safe(&at, &s);
                    worst_speed = worst_speed.max(s.peak_speed);
                    if let Some(r) = rate {
                        worst_step = worst_step.max(s.peak_command_step / (r * h));
                    }
                }
            }
            table.push((
                format!("{label} {case} rate {rate:?}"),
                worst_speed,
                worst_step,
            ));
        }
    }
    table
}

fn report_and_assert(table: &[(String, f64, f64)]) {
    for (at, speed, step) in table {
        println!("{at}: peak q̇/limit {speed:.3}, peak command step/(r·h) {step:.3}");
    }
    for (at, speed, step) in table {
        // Measured ≤ 0.991 (UR5e regulation, undeclared 1 kg); 1.040 with
        // the soft speed at the limit (the governor riding above it under
        // coupling and the unmodelled load), 1.64× on a UR10 before the
        // rate-aware brake.
        assert!(*speed <= 1.0, "{at}: peak speed {speed:.3}× the limit");
        assert!(*step <= 1.0 + 1e-9, "{at}: command step {step:.3}× r·h");
    }
}

/// The four arms, with and without the rate limit, regulation and tracking,
/// two laws, five plants each.
#[test]
fn vendor_envelope_holds_with_a_torque_rate_limit() {
    let mut table = Vec::new();
    let ur5e = safety_common::ur5e();
    table.extend(check_arm(
        "UR5e 500 Hz",
        &ur5e,
        &Limits::ur5e(),
        0.002,
        paper::q0(),
    ));
    let ur10 = urdf_arm(include_str!("data/ur10_robot.urdf"));
    table.extend(check_arm(
        "UR10 1 kHz",
        &ur10,
        &Limits::from_arm(&ur10).unwrap(),
        0.001,
        paper::q0(),
    ));
    // The UR3's links with the Jaco2's joint speeds and the UR3's efforts.
    let light = urdf_arm(include_str!("data/ur3_robot.urdf"));
    let (lo, hi) = (
        SVector::repeat(-2.0 * core::f64::consts::PI),
        SVector::repeat(2.0 * core::f64::consts::PI),
    );
    let jaco = Limits::new(
        SVector::from([56.0, 56.0, 28.0, 12.0, 12.0, 12.0]),
        SVector::from([0.63, 0.63, 0.63, 0.84, 0.84, 0.84]),
    )
    .unwrap()
    .with_joint_ranges(lo, hi)
    .unwrap();
    table.extend(check_arm(
        "Jaco2-like 1 kHz",
        &light,
        &jaco,
        0.001,
        paper::q0(),
    ));
    let panda = safety_common::panda();
    let franka = Limits::franka_panda();
    let no_rate = Limits::from_arm(&panda).unwrap();
    // The preset's figures are the URDF's (franka_description).
    assert_eq!(franka.torque(), no_rate.torque());
    assert_eq!(franka.joint_speed(), no_rate.joint_speed());
    assert_eq!(franka.joint_ranges(), no_rate.joint_ranges());
    table.extend(check_arm(
        "Panda 1 kHz",
        &panda,
        &no_rate,
        0.001,
        safety_common::panda_start(),
    ));
    report_and_assert(&table);
}
