//! A 7-joint loop to copy: the Franka Panda from its URDF, at 1 kHz, sent
//! what libfranka's torque interface takes, and a payload the robot was not
//! told about.
//!
//! ```text
//! cargo run --release --example panda_loop
//! ```
//!
//! - **Arm.** `SerialArm::<7>::from_urdf` on the example-robot-data Panda
//!   (`tests/data/panda.urdf`, `panda_link0` to `panda_link8`), 0.1 kg·m²
//!   armature per joint; its limits from the URDF's `<limit effort
//!   velocity>` (87/12 N·m, 2.175/2.61 rad/s) plus libfranka's torque-rate
//!   limit of 1000 N·m/s (`Limits::with_torque_rate`).
//! - **Command.** `SafeStep::gravity_compensated()` = `τ − G(q)`: libfranka
//!   adds the gravity of the arm (and of a payload it has been told about)
//!   itself.
//! - **Robot.** `Plant::step`, one 1 ms period at a time, on the arm with a
//!   0.5 kg payload at the flange that the robot does not know about
//!   (`GravityCompensation::Of(&arm)`: it adds only the bare arm's gravity),
//!   its actuators clipped at the limits and its joints stopped at the
//!   URDF's ranges.
//!
//! The run checks itself: every command within the torque limits and the
//! torque-rate limit; at the end the flange within the static deflection
//! the unknown load explains (`m g / K_p`, plus 1 cm), the rotation error
//! a tenth of its start, and no joint at a range stop.
//!
//! On an `Err` from `SafeController::step` (it is total on finite input):
//! `NonFiniteInput` names the reading; hold the last command one period,
//! then stop (libfranka: leave the control loop). `InvalidTarget`: keep the
//! previous target.

use gic::control::{ControlError, Controller, Desired, Limits, Potential, SafeController};
use gic::nalgebra::{Matrix3, Matrix6, SVector, Vector3};
use gic::robot::SerialArm;
use gic::se3::Pose;
use gic::sim::{GravityCompensation, JointRanges, Plant, PlantState};
use gic::so3;

type V7 = SVector<f64, 7>;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    const PERIOD: f64 = 0.001; // libfranka: 1 kHz
    const STEPS: usize = 5000; // 5 s
    const RATE: f64 = 1000.0; // libfranka's torque-rate limit [N·m/s]
    const PAYLOAD: f64 = 0.5; // [kg], not declared to the robot
    const KP: f64 = 100.0; // [N/m]

    let xml = include_str!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/panda.urdf"
    ));
    let arm = SerialArm::<7>::from_urdf(xml, "panda_link0", "panda_link8")?
        .with_armature(&V7::repeat(0.1));
    let (_, _, speed, effort) = arm.limit_arrays().ok_or("the URDF has no <limit>")?;
    let limits =
        Limits::new(V7::from(effort), V7::from(speed))?.with_torque_rate(V7::repeat(RATE))?;

    let k = Matrix3::identity() * KP;
    let gic1 = Controller::new(Potential::lie_group(k, k), Matrix6::identity() * 50.0)?;
    let mut safe = SafeController::new(gic1, limits, PERIOD, &arm)?;

    // The robot: the arm plus a payload it was not told about.
    let loaded = arm.clone().with_payload(
        PAYLOAD,
        Vector3::new(0.0, 0.0, 0.05),
        Matrix3::identity() * 1e-4,
    )?;
    let robot = Plant {
        gravity_compensation: GravityCompensation::Of(&arm),
        torque_limits: Some(*limits.torque()),
        joint_ranges: JointRanges::of_arm(&arm),
        ..Plant::new(&loaded)
    };

    // From the ready pose, 10 cm along x and y, 5 cm down, turned 0.3 rad about z.
    let q0 = V7::from([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]);
    let start = arm.forward_kinematics(&q0);
    let goal = Pose::new(
        so3::exp(&Vector3::new(0.0, 0.0, 0.3)) * start.rotation(),
        start.translation() + Vector3::new(0.1, 0.1, -0.05),
    );
    let desired = Desired::at_rest(goal);
    let rotation_error = |g: &Pose| so3::log(&(goal.rotation().inverse() * g.rotation())).norm();

    let mut state = PlantState {
        t: 0.0,
        q: q0,
        qd: V7::zeros(),
    };
    let (mut last_sent, mut previous) = (V7::zeros(), None::<V7>);
    let (mut bad_readings, mut stops) = (0, 0usize);
    let (mut peak, mut peak_rate) = (0.0f64, 0.0f64);
    for _ in 0..STEPS {
        let sent = match safe.step(&arm, &state.q, &state.qd, &desired) {
            Ok(step) => {
                bad_readings = 0;
                // libfranka checks the rate of what it is sent (`τ_d`, gravity
                // excluded), and so does the layer's rate limit.
                let command = step.gravity_compensated();
                for j in 0..7 {
                    peak = peak.max(step.tau[j].abs() / limits.torque()[j]);
                    if let Some(p) = previous {
                        peak_rate = peak_rate.max((command[j] - p[j]).abs() / (RATE * PERIOD));
                    }
                }
                previous = Some(command);
                command
            }
            Err(ControlError::NonFiniteInput { .. }) if bad_readings == 0 => {
                bad_readings += 1;
                last_sent
            }
            Err(e) => return Err(format!("stopping at t = {:.3} s: {e}", state.t).into()),
        };
        last_sent = sent;
        let applied = robot.step(&mut state, &sent, PERIOD)?;
        stops += applied.stopped.iter().filter(|s| **s).count();
    }

    let g = arm.forward_kinematics(&state.q);
    let position = (g.translation() - goal.translation()).norm();
    let sag = PAYLOAD * 9.81 / KP;
    println!(
        "Panda, 1 kHz, {PAYLOAD} kg undeclared payload, after {} s: peak |τ|/τ_max {peak:.3}, \
         peak |Δτ|/(rate·h) {peak_rate:.3}, position error {position:.4} m (static deflection m g/K_p = {sag:.4} m), \
         rotation error {:.4} rad (from {:.4}), {stops} range stops",
        STEPS as f64 * PERIOD,
        rotation_error(&g),
        rotation_error(&start),
    );
    assert!(peak <= 1.0, "a command exceeded a torque limit: {peak}");
    assert!(
        peak_rate <= 1.0 + 1e-9,
        "a command exceeded the torque rate: {peak_rate}"
    );
    assert!(
        position <= sag + 0.01,
        "the flange did not reach the target: {position} m"
    );
    assert!(
        rotation_error(&g) <= 0.1 * rotation_error(&start),
        "the rotation did not converge"
    );
    assert_eq!(stops, 0, "a joint hit its range");
    Ok(())
}
