//! A fixed-rate control loop, written as it would run on a robot, against
//! the simulator's plant standing in for the hardware:
//!
//! ```text
//! cargo run --release --example control_loop
//! ```
//!
//! Each period (1 ms): read `(q, q̇)`, evaluate the controller, send the
//! torque, wait. Here "send and wait" is one RK4 integration over the
//! period of the simulator's plant (`gic::sim::Plant`: the arm's true
//! dynamics and its actuators, here the UR5e's torque limits) with the
//! torque held, which is what a torque-controlled arm does between two
//! commands, so the example runs anywhere.
//!
//! **Allocation-free.** Everything the loop touches is a fixed-size
//! `nalgebra` value on the stack (`Vector6`, `Pose`, `Desired`); the
//! controller, the arm model and the trajectory are built once before the
//! loop. `Controller::torque` and `SerialArm::forward_dynamics` allocate
//! nothing (`tests/control_alloc.rs` counts it); neither does anything else
//! in the loop below, and this example checks that with a counting
//! allocator. Logging that allocates (`println!` with formatting) stays out
//! of the loop: the loop keeps a few numbers and prints them after.
//!
//! **What to do with each error** (see `handle` below): the controller's
//! errors are per step, and the right reaction depends on which one:
//! - `IllConditionedJacobian`: the feed-forward needs `J_b⁻¹`, which is not
//!   usable here. Command the passive law `G − J_bᵀ(f_G + K_d e_V)` for this
//!   step (`Controller::with_singularity_fallback` does that for you), or
//!   wrap the controller in `SafeController`, which fades the feed-forward
//!   out smoothly and never refuses (see `examples/safe_command.rs`).
//! - `NonFiniteInput`: a sensor value is NaN or infinite. Nothing can be
//!   computed from it: hold the previous torque for at most one more period,
//!   then stop the arm.
//! - `InvalidTarget`: the desired rotation is not a rotation. Keep the
//!   previous target; build targets with the checked constructors.
//! - `NonFiniteTorque`: finite inputs of absurd size (gains, speeds). Stop.
//! - `BadGain`, `BadLimit`: configuration errors, only at construction.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use gic::control::{ControlError, Controller, Desired, Potential};
use gic::nalgebra::{Matrix3, Matrix6, SVector, Vector6};
use gic::robot::SerialArm;
use gic::sim::integrate::rk4_step;
use gic::sim::{paper, Plant, SimError, Trajectory};

/// Counts allocations while `COUNTING` is on (the loop), to show there are none.
struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);
static COUNTING: AtomicBool = AtomicBool::new(false);

// SAFETY: every method forwards unchanged to `System`; the counter does not
// touch the memory.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// What the loop does after a failed step.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Reaction {
    /// Send this torque instead.
    Command(Vector6<f64>),
    /// Send the previous torque once more, then stop if it happens again.
    HoldOnce,
    /// Stop the arm (on a UR: leave direct-torque mode / brake).
    Stop,
}

/// The reaction to each controller error (see the module docs).
fn handle(
    error: ControlError,
    arm: &SerialArm<6>,
    passive: &Controller,
    q: &Vector6<f64>,
    qd: &Vector6<f64>,
    desired: &Desired,
) -> Reaction {
    match error {
        // The passive law needs no J_b⁻¹: a controller with the fallback
        // always set computes it where J_b is ill-conditioned.
        ControlError::IllConditionedJacobian { .. } => passive
            .torque(arm, q, qd, desired)
            .map_or(Reaction::Stop, Reaction::Command),
        ControlError::NonFiniteInput { .. } => Reaction::HoldOnce,
        // A bad target is the caller's: keep the previous one (here: stop,
        // since this loop's target is fixed).
        ControlError::InvalidTarget(_) => Reaction::Stop,
        ControlError::NonFiniteTorque => Reaction::Stop,
        ControlError::BadGain { .. }
        | ControlError::BadLimit { .. }
        | ControlError::ArmTooLight { .. } => Reaction::Stop,
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // --- Set-up (allocates freely) ---------------------------------------
    const PERIOD: f64 = 1e-3; // 1 kHz
    const STEPS: usize = 3000; // 3 s
    let arm = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
    let k = Matrix3::identity() * 100.0;
    let kd = Matrix6::identity() * 50.0;
    let controller = Controller::new(Potential::lie_algebra_exact(k, k), kd)?;
    // The same law, always passive where J_b is ill-conditioned.
    let passive = controller.with_singularity_fallback(f64::INFINITY);
    let trajectory = paper::tracking_trajectory(&arm);
    // The "hardware": the same arm, with actuators that saturate.
    let plant = Plant {
        torque_limits: Some(Vector6::new(150.0, 150.0, 150.0, 28.0, 28.0, 28.0)),
        ..Plant::new(&arm)
    };
    let (mut q, mut qd) = (paper::q0(), Vector6::zeros());
    let mut t = 0.0;
    let mut previous = Vector6::zeros();
    let mut held_once = false;
    let (mut refused, mut peak_tau) = (0usize, 0.0f64);

    // --- The loop (allocates nothing) -------------------------------------
    COUNTING.store(true, Ordering::SeqCst);
    for _ in 0..STEPS {
        // 1. Read the state (here: the plant's). 2. The target for now.
        let desired = trajectory.desired(t);
        // 3. The command, or the reaction to its error.
        let tau = match controller.torque(&arm, &q, &qd, &desired) {
            Ok(tau) => {
                held_once = false;
                tau
            }
            Err(e) => {
                refused += 1;
                match handle(e, &arm, &passive, &q, &qd, &desired) {
                    Reaction::Command(tau) => tau,
                    Reaction::HoldOnce if !held_once => {
                        held_once = true;
                        previous
                    }
                    Reaction::HoldOnce | Reaction::Stop => break,
                }
            }
        };
        peak_tau = tau.iter().fold(peak_tau, |m, x| m.max(x.abs()));
        previous = tau;
        // 4. Send it and wait one period: the plant integrates with τ held.
        let mut rhs = |_s: f64, y: &SVector<f64, 12>| -> Result<SVector<f64, 12>, SimError> {
            let (q, qd) = (
                y.fixed_rows::<6>(0).into_owned(),
                y.fixed_rows::<6>(6).into_owned(),
            );
            let applied = plant.applied_torque(&arm, &q, &tau);
            let qdd = plant
                .arm
                .forward_dynamics(&q, &qd, &applied)
                .map_err(|error| SimError::Robot { t, error })?;
            let mut dy = SVector::<f64, 12>::zeros();
            dy.fixed_rows_mut::<6>(0).copy_from(&qd);
            dy.fixed_rows_mut::<6>(6).copy_from(&qdd);
            Ok(dy)
        };
        let mut y = SVector::<f64, 12>::zeros();
        y.fixed_rows_mut::<6>(0).copy_from(&q);
        y.fixed_rows_mut::<6>(6).copy_from(&qd);
        // On a robot a failed read is the NonFiniteInput case above; here the
        // plant's own failure ends the run.
        let Ok(next) = rk4_step(&mut rhs, t, &y, PERIOD) else {
            break;
        };
        q = next.fixed_rows::<6>(0).into_owned();
        qd = next.fixed_rows::<6>(6).into_owned();
        t += PERIOD;
    }
    COUNTING.store(false, Ordering::SeqCst);

    // --- After the loop: report ------------------------------------------
    let allocations = ALLOCATIONS.load(Ordering::SeqCst);
    let g = arm.forward_kinematics(&q);
    let goal = trajectory.desired(t).pose;
    let error = (g.translation() - goal.translation()).norm();
    println!(
        "{:.3} s at 1 kHz: final position error {error:.2e} m, peak |τ| {peak_tau:.1} N·m, \
         {refused} refused steps, {allocations} allocations in the loop",
        t
    );
    assert_eq!(allocations, 0, "the control loop allocated");
    assert!(
        (t - STEPS as f64 * PERIOD).abs() < 1e-9,
        "the loop stopped early"
    );
    assert!(error < 1e-3, "tracking error {error}");
    Ok(())
}
