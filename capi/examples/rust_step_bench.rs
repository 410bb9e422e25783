//! The Rust twin of `capi/bench/step_bench.c`: the same safe steps on the
//! library directly (no ABI), timed the same way (a benchmark program, not
//! a test).
//!
//! ```text
//! cargo run --release -p gic-capi --example rust_step_bench
//! ```

use std::hint::black_box;
use std::time::Instant;

use gic::control::{Controller, Desired, Limits, Potential, SafeController};
use gic::nalgebra::{Matrix3, Matrix6, Vector6};
use gic::robot::SerialArm;

const STATES: usize = 64;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // rust_step_bench [ROUNDS [STEPS]], as step_bench.c.
    let arg = |i: usize, d: usize| {
        std::env::args()
            .nth(i)
            .and_then(|a| a.parse().ok())
            .unwrap_or(d)
    };
    let (rounds_n, steps) = (arg(1, 9).max(1), arg(2, 20000).max(1));
    let arm = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
    let k = Matrix3::identity() * 100.0;
    let law = Controller::new(Potential::lie_algebra(k, k), Matrix6::identity() * 50.0)?;
    let mut safe = SafeController::new(law, Limits::ur5e(), 0.002, &arm)?;
    let target = Desired {
        pose: arm.forward_kinematics(&Vector6::new(0.3, -0.6, 0.5, 0.5, -0.6, 0.1)),
        velocity: Vector6::new(0.01, 0.02, -0.01, 0.05, -0.02, 0.03),
        acceleration: Vector6::new(0.1, 0.0, 0.0, 0.0, 0.1, 0.0),
        wrench: Default::default(),
    };
    let states: Vec<(Vector6<f64>, Vector6<f64>)> = (0..STATES)
        .map(|k| {
            (
                Vector6::from_fn(|j, _| 0.2 * (j + 1) as f64 - 0.6 + 0.01 * k as f64),
                Vector6::from_fn(|j, _| 0.05 * ((k + j) % 5) as f64 - 0.1),
            )
        })
        .collect();
    let mut rounds = vec![0.0f64; rounds_n];
    let mut sink = 0.0;
    for r in rounds.iter_mut() {
        let t0 = Instant::now();
        for i in 0..steps {
            let (q, qd) = &states[i % STATES];
            let s = safe.step(&arm, black_box(q), black_box(qd), black_box(&target))?;
            sink += s.tau[0];
        }
        *r = t0.elapsed().as_secs_f64() / steps as f64 * 1e9;
    }
    rounds.sort_by(f64::total_cmp);
    println!(
        "safe step in Rust: median {:.0} ns (min {:.0}, max {:.0}) over {rounds_n} rounds of {steps} steps [{}]",
        rounds[rounds_n / 2],
        rounds[0],
        rounds[rounds_n - 1],
        u8::from(black_box(sink) > 0.0)
    );
    Ok(())
}
