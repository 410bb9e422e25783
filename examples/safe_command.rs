//! The safety layer in a 500 Hz loop for a robot interface that compensates
//! gravity itself (UR's `direct_torque`, Franka's torque interface): send
//! `SafeStep::gravity_compensated()` = `τ − G(q)`, not `τ`.
//!
//! ```text
//! cargo run --release --example safe_command
//! ```
//!
//! The plant here is the simulator's `Plant` with `gravity_compensation`
//! and the UR5e's torque limits, stepped one 2 ms period at a time with
//! `Plant::step`: it receives the command, adds its own `G(q)` and holds
//! it. The target starts
//! half a turn away (GIC-2 alone would ask the wrists for 4.9× their limit,
//! `gic safety`), and the path crosses nothing singular; the same loop runs
//! through the wrist singularity (see `gic safety`).
//!
//! Errors of `SafeController::step` (it is total on finite input: it never
//! refuses a singular or fast state):
//! - `NonFiniteInput`: a NaN or infinite reading. Command the previous
//!   torque for at most one more period, then stop the arm.
//! - `InvalidTarget`: the desired rotation is not a rotation. Keep the
//!   previous target; build targets with the checked constructors.

use gic::control::{ControlError, Controller, Limits, Potential, SafeController};
use gic::nalgebra::{Matrix3, Matrix6, Vector6};
use gic::robot::SerialArm;
use gic::sim::{paper, GravityCompensation, Plant, PlantState, Trajectory};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    const PERIOD: f64 = 0.002; // UR direct_torque: 500 Hz
    const STEPS: usize = 2500; // 5 s
    let arm = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
    let k = Matrix3::identity() * 100.0;
    let gic2 = Controller::new(Potential::lie_algebra(k, k), Matrix6::identity() * 50.0)?;
    let limits = Limits::ur5e();
    let mut safe = SafeController::new(gic2, limits, PERIOD, &arm)?;
    let target = paper::regulation(&arm); // rotation error π − 0.01
    let robot = Plant {
        gravity_compensation: GravityCompensation::Declared,
        torque_limits: Some(*limits.torque()),
        ..Plant::new(&arm)
    };
    let mut state = PlantState {
        t: 0.0,
        q: paper::q0(),
        qd: Vector6::zeros(),
    };
    let mut last_sent = Vector6::zeros();
    let mut bad_readings = 0;
    let (mut peak_ratio, mut saturated) = (0.0f64, 0usize);
    for i in 0..STEPS {
        let t = i as f64 * PERIOD;
        let desired = target.desired(t);
        let sent = match safe.step(&arm, &state.q, &state.qd, &desired) {
            Ok(step) => {
                bad_readings = 0;
                saturated += usize::from(step.saturated);
                for j in 0..6 {
                    peak_ratio = peak_ratio.max(step.tau[j].abs() / limits.torque()[j]);
                }
                // What the gravity-compensating interface expects.
                step.gravity_compensated()
            }
            Err(ControlError::NonFiniteInput { .. }) if bad_readings == 0 => {
                bad_readings += 1;
                last_sent
            }
            Err(e) => {
                eprintln!("stopping the arm at t = {t:.3} s: {e}");
                break;
            }
        };
        last_sent = sent;
        // The robot holds `sent` (plus its own gravity) for one period.
        robot.step(&mut state, &sent, PERIOD)?;
    }
    let g = arm.forward_kinematics(&state.q);
    let goal = target.desired(0.0).pose;
    let rotation = gic::so3::log(&(goal.rotation().inverse() * g.rotation())).norm();
    println!(
        "after {} s at 500 Hz: peak |τ|/τ_max {peak_ratio:.2}, {saturated} saturated steps, \
         position error {:.3e} m, rotation error {rotation:.3} rad (from 3.13)",
        STEPS as f64 * PERIOD,
        (g.translation() - goal.translation()).norm(),
    );
    assert!(peak_ratio <= 1.0, "a command exceeded the limits");
    assert!(rotation < 3.0, "the arm did not move towards the goal");
    Ok(())
}
