//! No allocation in a control step: a counting global allocator around the
//! system one, and many `torque` (and `step`, `lyapunov`) calls for all
//! three controllers, including the error and fallback paths, and many
//! `SafeController::step` and `evaluate` calls (saturated, rate-limited,
//! blended, singular and error paths).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use gic::control::{Controller, Desired, Limits, Potential, SafeController};
use gic::robot::SerialArm;
use gic::se3;
use nalgebra::{Matrix3, Matrix6, Vector6};

/// Forwards to `System` and counts every allocation and reallocation made
/// by a thread that has switched counting on, per thread (the test
/// harness's own threads, and the other test of this file, allocate
/// concurrently and are not under test).
struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    if COUNTING.with(Cell::get) {
        COUNT.with(|c| c.set(c.get() + 1));
    }
}

/// Allocations counted on this thread so far.
fn allocations() -> usize {
    COUNT.with(Cell::get)
}

// SAFETY: each method forwards its arguments unchanged to `System`, which
// upholds the `GlobalAlloc` contract; the counter has no effect on memory.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn safe_step_allocates_nothing() {
    let arm = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
    let k = Matrix3::identity() * 100.0;
    let kd = Matrix6::identity() * 50.0;
    let controllers = [
        Controller::new(Potential::lie_group(k, k), kd).unwrap(),
        Controller::new(Potential::lie_algebra(k, k), kd).unwrap(),
        Controller::new(Potential::lie_algebra_exact(k, k), kd).unwrap(),
    ];
    let rate = Limits::ur5e()
        .with_torque_rate(Vector6::repeat(1000.0))
        .unwrap();
    // 1 kHz and 500 Hz, with and without a torque-rate limit.
    let mut layers: Vec<SafeController> = Vec::new();
    for c in controllers {
        for (limits, period) in [(Limits::ur5e(), 1e-3), (rate, 2e-3)] {
            layers.push(SafeController::new_unchecked(c, limits, period).unwrap());
        }
    }
    let q0 = Vector6::new(0.2, -0.5, 0.4, 0.6, -0.5, 0.2);
    let target = arm.forward_kinematics(&Vector6::new(0.3, -0.6, 0.5, 0.5, -0.6, 0.1));
    let twist = Vector6::new(0.1, -0.2, 0.05, 0.3, 0.1, -0.2);

    COUNTING.with(|c| c.set(true));
    let before = allocations();
    let (mut ok, mut err, mut saturated, mut sum) = (0usize, 0usize, 0usize, 0.0);
    for i in 0..3000 {
        let s = i as f64 * 1e-3;
        // Moving joints and target; every 50th step exactly at the wrist
        // singularity, every 7th at rest (regulation), every 13th fast
        // (past the speed limits and into the torque limits), every 97th
        // with a NaN, to run every path.
        let mut q = q0 + Vector6::new(s.sin(), s.cos() - 1.0, 0.5 * s, s, 0.3 * s.sin(), s);
        if i % 50 == 0 {
            q[4] = 0.0;
        }
        let mut qd = Vector6::new(s.cos(), -s, 0.2, 0.1 * s, -0.3, 0.4);
        if i % 13 == 0 {
            qd *= 8.0;
        }
        let mut d = Desired {
            pose: target * se3::exp(&(twist * s)),
            velocity: twist,
            acceleration: twist * 0.1,
            wrench: Default::default(),
        };
        if i % 7 == 0 {
            d = Desired::at_rest(d.pose);
        }
        if i % 97 == 0 {
            d.velocity[2] = f64::NAN;
        }
        for safe in layers.iter_mut() {
            match safe.step(&arm, &q, &qd, &d) {
                Ok(st) => {
                    ok += 1;
                    saturated += usize::from(st.saturated);
                    sum += st.tau[0] + st.feedforward_weight;
                }
                Err(_) => err += 1,
            }
            if let Ok(st) = safe.evaluate(&arm, &q, &qd, &d, None, None) {
                sum += st.tau[1];
            }
            if let Ok(st) = safe.evaluate(&arm, &q, &qd, &d, Some(&Vector6::repeat(5.0)), None) {
                sum += st.tau[2];
            }
        }
    }
    let after = allocations();
    COUNTING.with(|c| c.set(false));
    assert!(sum.is_finite());
    // The counter itself must work: one deliberate allocation is seen.
    COUNTING.with(|c| c.set(true));
    let boxed = std::hint::black_box(Box::new(1.0f64));
    COUNTING.with(|c| c.set(false));
    assert_eq!(allocations() - after, 1);
    drop(boxed);
    assert!(
        ok > 10_000 && err > 100 && saturated > 1000,
        "ok {ok}, err {err}, saturated {saturated}: every path must run"
    );
    assert_eq!(
        after - before,
        0,
        "allocations during {ok} + {err} safe steps"
    );
}

#[test]
fn control_step_allocates_nothing() {
    let arm = SerialArm::ur5e();
    let k = Matrix3::identity() * 100.0;
    let kd = Matrix6::identity() * 50.0;
    let controllers = [
        Controller::new(Potential::lie_group(k, k), kd).unwrap(),
        Controller::new(Potential::lie_algebra(k, k), kd).unwrap(),
        Controller::new(Potential::lie_algebra_exact(k, k), kd).unwrap(),
    ];
    let fallback = controllers.map(|c| c.with_singularity_fallback(0.01));
    let q0 = Vector6::new(0.2, -0.5, 0.4, 0.6, -0.5, 0.2);
    let target = arm.forward_kinematics(&Vector6::new(0.3, -0.6, 0.5, 0.5, -0.6, 0.1));
    let twist = Vector6::new(0.1, -0.2, 0.05, 0.3, 0.1, -0.2);

    COUNTING.with(|c| c.set(true));
    let before = allocations();
    let (mut ok, mut err, mut sum) = (0usize, 0usize, 0.0);
    for i in 0..3000 {
        let s = i as f64 * 1e-3;
        // Moving joints and target; every 50th step exactly at the wrist
        // singularity, every 97th with a NaN, to run the error paths too.
        let mut q = q0 + Vector6::new(s.sin(), s.cos() - 1.0, 0.5 * s, s, 0.3 * s.sin(), s);
        if i % 50 == 0 {
            q[4] = 0.0;
        }
        let qd = Vector6::new(s.cos(), -s, 0.2, 0.1 * s, -0.3, 0.4);
        let mut d = Desired {
            pose: target * se3::exp(&(twist * s)),
            velocity: twist,
            acceleration: twist * 0.1,
            wrench: Default::default(),
        };
        if i % 97 == 0 {
            d.velocity[2] = f64::NAN;
        }
        for c in controllers.iter().chain(fallback.iter()) {
            match c.torque(&arm, &q, &qd, &d) {
                Ok(tau) => {
                    ok += 1;
                    sum += tau[0];
                }
                Err(_) => err += 1,
            }
            if let Ok(v) = c.lyapunov(&arm, &q, &qd, &d) {
                sum += v;
            }
            if let Ok(st) = c.step(&arm, &q, &qd, &d) {
                sum += st.e_v[0];
            }
        }
    }
    let after = allocations();
    COUNTING.with(|c| c.set(false));
    assert!(sum.is_finite());
    // The counter itself must work: one deliberate allocation is seen.
    COUNTING.with(|c| c.set(true));
    let boxed = std::hint::black_box(Box::new(1.0f64));
    COUNTING.with(|c| c.set(false));
    assert_eq!(allocations() - after, 1);
    drop(boxed);
    assert!(
        ok > 10_000 && err > 100,
        "ok {ok}, err {err}: both paths must run"
    );
    assert_eq!(
        after - before,
        0,
        "allocations during {ok} + {err} control steps"
    );
}

#[path = "control_common/redundant.rs"]
mod redundant;

/// The redundant path (`N = 7`: Cholesky of `M` and of `J_bM⁻¹J_bᵀ`, the
/// null-space projection) allocates nothing either: `step`, `torque`,
/// `step_with_posture`, `lyapunov(_with_posture)`,
/// `dissipation_rate(_with_posture)` and `lyapunov_rate(_with_posture)`,
/// moving and resting targets, the fallback and the error paths; and
/// `SafeController<7>::step` (torque-rate limit, speeds past the limits).
#[test]
fn redundant_step_allocates_nothing() {
    use gic::control::Posture;
    use nalgebra::{SMatrix, SVector};
    let arm = redundant::iiwa_like();
    let k = Matrix3::identity() * 100.0;
    let kd = Matrix6::identity() * 50.0;
    let controllers = [
        Controller::new(Potential::lie_group(k, k), kd).unwrap(),
        Controller::new(Potential::lie_algebra(k, k), kd).unwrap(),
        Controller::new(Potential::lie_algebra_exact(k, k), kd)
            .unwrap()
            .with_singularity_fallback(0.01),
    ];
    let posture = Posture::new(
        redundant::q_home(),
        SMatrix::<f64, 7, 7>::identity() * 10.0,
        SMatrix::<f64, 7, 7>::identity() * 2.0,
    )
    .unwrap();
    let limits = gic::control::Limits::new(
        SVector::<f64, 7>::repeat(100.0),
        SVector::<f64, 7>::repeat(2.0),
    )
    .unwrap();
    let mut layers: Vec<SafeController<7>> = controllers
        .iter()
        .map(|c| {
            SafeController::new_unchecked(
                *c,
                limits
                    .with_torque_rate(SVector::<f64, 7>::repeat(1000.0))
                    .unwrap(),
                1e-3,
            )
            .unwrap()
        })
        .collect();
    let q0 = redundant::q_home();
    let target = arm.forward_kinematics(&(q0 + SVector::<f64, 7>::repeat(0.1)));
    let twist = Vector6::new(0.1, -0.2, 0.05, 0.3, 0.1, -0.2);

    COUNTING.with(|c| c.set(true));
    let before = allocations();
    let (mut ok, mut err, mut sum) = (0usize, 0usize, 0.0);
    for i in 0..2000 {
        let s = i as f64 * 1e-3;
        let q = q0 + SVector::<f64, 7>::from_fn(|j, _| (s * (j + 1) as f64).sin());
        let qd = SVector::<f64, 7>::from_fn(|j, _| (s + j as f64).cos());
        let mut d = Desired {
            pose: target * se3::exp(&(twist * s)),
            velocity: twist,
            acceleration: twist * 0.1,
            wrench: Default::default(),
        };
        if i % 5 == 0 {
            d = Desired::at_rest(d.pose);
        }
        if i % 97 == 0 {
            d.velocity[2] = f64::NAN;
        }
        for safe in layers.iter_mut() {
            match safe.step(&arm, &q, &(qd * 3.0), &d) {
                Ok(st) => sum += st.tau[0],
                Err(_) => err += 1,
            }
            if let Ok(v) = safe.lyapunov(&arm, &q, &qd, &d) {
                sum += v;
            }
        }
        for c in &controllers {
            match c.torque(&arm, &q, &qd, &d) {
                Ok(tau) => {
                    ok += 1;
                    sum += tau[0];
                }
                Err(_) => err += 1,
            }
            for r in [
                c.step_with_posture(&arm, &q, &qd, &d, &posture)
                    .map(|s| s.tau[1]),
                c.step(&arm, &q, &qd, &d).map(|s| s.qd_r[2]),
                c.lyapunov(&arm, &q, &qd, &d),
                c.lyapunov_with_posture(&arm, &q, &qd, &d, &posture),
                c.dissipation_rate(&arm, &q, &qd, &d),
                c.dissipation_rate_with_posture(&arm, &q, &qd, &d, &posture),
                c.lyapunov_rate(&arm, &q, &qd, &d),
                c.lyapunov_rate_with_posture(&arm, &q, &qd, &d, &posture),
            ] {
                match r {
                    Ok(x) => sum += x,
                    Err(_) => err += 1,
                }
            }
        }
    }
    let after = allocations();
    COUNTING.with(|c| c.set(false));
    assert!(sum.is_finite());
    assert!(ok > 5000 && err > 10, "ok {ok}, err {err}");
    assert_eq!(after - before, 0, "allocations during {ok} redundant steps");
}
