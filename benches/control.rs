//! Criterion group `control`: full GIC steps on `SerialArm::ur5e()` tracking
//! a moving target (feed-forward live), the same steps through the safety
//! layer (`safe_*`: `SafeController::evaluate` with `Limits::ur5e()` at
//! 1 ms, on the same pools, so `safe_gic1_step / gic1_step` is the layer's
//! cost per step, what `examples/step_profile.rs` counts), the elastic
//! forces alone, and `V`.
//!
//! `safe_gic1_step_target_jump` is `SafeController::step` on the same pool:
//! consecutive states have unrelated targets, so every call is a target
//! jump that the change stage prices (and, where the tank cannot pay it,
//! bisects for the share it can): the cost of a target that changes at the
//! loop rate, not of a steady step.
//! Inputs cycle through a pool of random states (random errors; separate
//! near-identity and near-π pools for the steps and the forces, to show the
//! cost does not depend on the data).
//!
//! `ur5e_urdf_gic1_step` is `gic1_step` on the UR5e loaded from
//! `tests/data/ur5e_dh.urdf` (the generic joint model, no closed forms), on
//! the same pool: `ur5e_urdf_gic1_step / gic1_step` is the generic path's
//! cost.
//!
//! `panda_gic1_step` is a GIC-1 step of the Franka Panda loaded from
//! `tests/data/panda.urdf` (`panda_link0` to `panda_link8`, armature
//! 0.1 kg·m²: dynamically consistent inverse and the default null-space
//! damping), on a pool of random states within ±0.8 rad of the ready pose
//! with moving targets. `panda_safe_gic1_step` is the same through
//! `SafeController<7>::evaluate` (the URDF's effort and velocity limits, 1 ms).
//!
//! Run: `cargo bench --bench control` (add `-- --warm-up-time 1
//! --measurement-time 2` for a quick look).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use gic::control::{
    f_g1, f_g2, f_g2_exact, Controller, Desired, Limits, Potential, SafeController,
};
use gic::robot::SerialArm;
use gic::se3::{self, Pose};
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use std::f64::consts::PI;

const POOL: usize = 256;

/// xorshift64* in [−1, 1]: reproducible inputs without a dependency.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d);
        (x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
    fn vec6(&mut self, a: f64) -> Vector6<f64> {
        Vector6::from_fn(|_, _| a * self.next())
    }
}

struct State {
    q: Vector6<f64>,
    qd: Vector6<f64>,
    desired: Desired,
}

/// Random joint states and moving targets; the target's pose error
/// `g_de = g_d⁻¹g` has rotation angle in `[lo, hi)` (radians), or is a
/// random `exp(ξ)`, `|ξ_i| ≤ 0.5`, when `angle` is `None`.
fn states(arm: &SerialArm<6>, rng: &mut Rng, angle: Option<(f64, f64)>) -> Vec<State> {
    let mut out = Vec::with_capacity(POOL);
    while out.len() < POOL {
        let q = rng.vec6(3.0);
        // Keep away from the wrist and elbow singularities.
        if q[4].abs() < 0.2 || q[2].abs() < 0.2 {
            continue;
        }
        let err = match angle {
            None => rng.vec6(0.5),
            Some((lo, hi)) => error_with_angle(rng, lo, hi),
        };
        // g_d = g exp(ξ)⁻¹, so g_de = exp(ξ).
        let pose = arm.forward_kinematics(&q) * se3::exp(&err).inverse();
        out.push(State {
            q,
            qd: rng.vec6(1.0),
            desired: Desired {
                pose,
                velocity: rng.vec6(0.5),
                acceleration: rng.vec6(0.5),
                wrench: Default::default(),
            },
        });
    }
    out
}

/// `ξ = [b; θ n̂]` with a random axis `n̂`, `θ ∈ [lo, hi)`, `|b_i| ≤ 0.3`.
fn error_with_angle(rng: &mut Rng, lo: f64, hi: f64) -> Vector6<f64> {
    let axis = Vector3::new(rng.next(), rng.next(), rng.next()).normalize();
    let angle = lo + (hi - lo) * 0.5 * (rng.next() + 1.0);
    let b = Vector3::new(rng.next(), rng.next(), rng.next()) * 0.3;
    Vector6::new(
        b.x,
        b.y,
        b.z,
        axis.x * angle,
        axis.y * angle,
        axis.z * angle,
    )
}

/// Pairs `(g, g_d)` whose error has rotation angle in `[lo, hi)`.
fn pose_pairs(rng: &mut Rng, lo: f64, hi: f64) -> Vec<(Pose, Pose)> {
    (0..POOL)
        .map(|_| {
            let g_d = se3::exp(&rng.vec6(2.0));
            (g_d * se3::exp(&error_with_angle(rng, lo, hi)), g_d)
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let arm = SerialArm::ur5e();
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let pool = states(&arm, &mut rng, None);
    // Same joint-state distribution, pose errors at the two ends of the
    // series' ranges: near the identity and near a half turn.
    let pool_near_identity = states(&arm, &mut rng, Some((1e-9, 1e-4)));
    let pool_near_pi = states(&arm, &mut rng, Some((PI - 1e-3, PI - 1e-7)));
    let k = Matrix3::identity() * 100.0;
    let kd = Matrix6::identity() * 50.0;
    let k6 = Matrix6::identity() * 100.0;
    let ctl = [
        (
            "gic1_step",
            Controller::new(Potential::lie_group(k, k), kd).unwrap(),
        ),
        (
            "gic2_step",
            Controller::new(Potential::lie_algebra(k, k), kd).unwrap(),
        ),
        (
            "gic2_exact_step",
            Controller::new(Potential::lie_algebra_exact(k, k), kd).unwrap(),
        ),
    ];
    let mut group = c.benchmark_group("control");
    let pools = [
        ("", &pool),
        ("_near_identity", &pool_near_identity),
        ("_near_pi", &pool_near_pi),
    ];
    let urdf_arm =
        SerialArm::<6>::from_urdf(include_str!("../tests/data/ur5e_dh.urdf"), "base", "flange")
            .unwrap();
    let gic1 = ctl[0].1;
    assert!(pool
        .iter()
        .all(|s| gic1.torque(&urdf_arm, &s.q, &s.qd, &s.desired).is_ok()));
    let mut i = 0;
    group.bench_function("ur5e_urdf_gic1_step", |b| {
        b.iter(|| {
            let s = &pool[i % POOL];
            i += 1;
            gic1.torque(
                &urdf_arm,
                black_box(&s.q),
                black_box(&s.qd),
                black_box(&s.desired),
            )
        })
    });
    for (suffix, set) in pools {
        for (name, controller) in &ctl {
            // Every state takes the full path (no early refusal in the timing).
            assert!(set
                .iter()
                .all(|s| controller.torque(&arm, &s.q, &s.qd, &s.desired).is_ok()));
            let mut i = 0;
            group.bench_function(format!("{name}{suffix}"), |b| {
                b.iter(|| {
                    let s = &set[i % POOL];
                    i += 1;
                    controller.torque(
                        &arm,
                        black_box(&s.q),
                        black_box(&s.qd),
                        black_box(&s.desired),
                    )
                })
            });
        }
        for (name, controller) in &ctl {
            let safe = SafeController::new_unchecked(*controller, Limits::ur5e(), 1e-3).unwrap();
            assert!(set.iter().all(|s| safe
                .evaluate(&arm, &s.q, &s.qd, &s.desired, None, None)
                .is_ok()));
            let mut i = 0;
            group.bench_function(format!("safe_{name}{suffix}"), |b| {
                b.iter(|| {
                    let s = &set[i % POOL];
                    i += 1;
                    safe.evaluate(
                        &arm,
                        black_box(&s.q),
                        black_box(&s.qd),
                        black_box(&s.desired),
                        None,
                        None,
                    )
                })
            });
        }
    }
    let mut jumping = SafeController::new_unchecked(ctl[0].1, Limits::ur5e(), 1e-3).unwrap();
    let mut i = 0;
    group.bench_function("safe_gic1_step_target_jump", |b| {
        b.iter(|| {
            let s = &pool[i % POOL];
            i += 1;
            jumping.step(
                &arm,
                black_box(&s.q),
                black_box(&s.qd),
                black_box(&s.desired),
            )
        })
    });
    // A redundant arm: 7 joints, J̄ = M⁻¹J_bᵀ(J_bM⁻¹J_bᵀ)⁻¹, null-space damping.
    let arm7 = SerialArm::<7>::from_urdf(
        include_str!("../tests/data/panda.urdf"),
        "panda_link0",
        "panda_link8",
    )
    .unwrap()
    .with_armature(&nalgebra::SVector::<f64, 7>::repeat(0.1));
    let ready = nalgebra::SVector::<f64, 7>::from([
        0.0,
        -PI / 4.0,
        0.0,
        -3.0 * PI / 4.0,
        0.0,
        PI / 2.0,
        PI / 4.0,
    ]);
    let pool7: Vec<_> = (0..POOL)
        .map(|_| {
            let q = ready + nalgebra::SVector::<f64, 7>::from_fn(|_, _| 0.8 * rng.next());
            let qd = nalgebra::SVector::<f64, 7>::from_fn(|_, _| rng.next());
            let pose = arm7.forward_kinematics(&q) * se3::exp(&rng.vec6(0.5)).inverse();
            let desired = Desired {
                pose,
                velocity: rng.vec6(0.5),
                acceleration: rng.vec6(0.5),
                wrench: Default::default(),
            };
            (q, qd, desired)
        })
        .collect();
    assert!(pool7
        .iter()
        .all(|(q, qd, d)| gic1.torque(&arm7, q, qd, d).is_ok()));
    let mut i = 0;
    group.bench_function("panda_gic1_step", |b| {
        b.iter(|| {
            let (q, qd, d) = &pool7[i % POOL];
            i += 1;
            gic1.torque(&arm7, black_box(q), black_box(qd), black_box(d))
        })
    });
    // The same through the safety layer (the URDF's limits, 1 ms).
    let (_, _, velocity, effort) = arm7.limit_arrays().unwrap();
    let limits7 = Limits::new(effort.into(), velocity.into()).unwrap();
    let safe7 = SafeController::new_unchecked(gic1, limits7, 1e-3).unwrap();
    let mut i = 0;
    group.bench_function("panda_safe_gic1_step", |b| {
        b.iter(|| {
            let (q, qd, d) = &pool7[i % POOL];
            i += 1;
            safe7.evaluate(&arm7, black_box(q), black_box(qd), black_box(d), None, None)
        })
    });
    let pairs = [
        ("", pose_pairs(&mut rng, 0.0, 3.1)),
        ("_near_identity", pose_pairs(&mut rng, 1e-9, 1e-4)),
        ("_near_pi", pose_pairs(&mut rng, PI - 1e-3, PI - 1e-7)),
    ];
    for (suffix, set) in &pairs {
        let mut i = 0;
        group.bench_function(format!("f_g1{suffix}"), |b| {
            b.iter(|| {
                let (g, g_d) = &set[i % POOL];
                i += 1;
                f_g1(black_box(g), black_box(g_d), &k, &k)
            })
        });
        group.bench_function(format!("f_g2{suffix}"), |b| {
            b.iter(|| {
                let (g, g_d) = &set[i % POOL];
                i += 1;
                f_g2(black_box(g), black_box(g_d), &k6)
            })
        });
        group.bench_function(format!("f_g2_exact{suffix}"), |b| {
            b.iter(|| {
                let (g, g_d) = &set[i % POOL];
                i += 1;
                f_g2_exact(black_box(g), black_box(g_d), &k6)
            })
        });
    }
    let mut i = 0;
    let gic1 = &ctl[0].1;
    group.bench_function("lyapunov", |b| {
        b.iter(|| {
            let s = &pool[i % POOL];
            i += 1;
            gic1.lyapunov(
                &arm,
                black_box(&s.q),
                black_box(&s.qd),
                black_box(&s.desired),
            )
        })
    });
    group.finish();
}

criterion_group!(control, bench);
criterion_main!(control);
