//! Criterion group `control`: full GIC steps on `SerialArm::ur5e()` tracking
//! a moving target (feed-forward live), the elastic forces alone, and `V`.
//! Inputs cycle through a pool of random states (random errors; separate
//! near-identity and near-π pools for the forces, to show the cost does not
//! depend on the data).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use gic::control::{f_g1, f_g2, f_g2_exact, Controller, Desired, Potential};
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

fn states(arm: &SerialArm<6>, rng: &mut Rng) -> Vec<State> {
    let mut out = Vec::with_capacity(POOL);
    while out.len() < POOL {
        let q = rng.vec6(3.0);
        // Keep away from the wrist and elbow singularities.
        if q[4].abs() < 0.2 || q[2].abs() < 0.2 {
            continue;
        }
        let pose = arm.forward_kinematics(&q) * se3::exp(&rng.vec6(0.5));
        out.push(State {
            q,
            qd: rng.vec6(1.0),
            desired: Desired {
                pose,
                velocity: rng.vec6(0.5),
                acceleration: rng.vec6(0.5),
            },
        });
    }
    out
}

/// Pairs `(g, g_d)` whose error has rotation angle in `[lo, hi)`.
fn pose_pairs(rng: &mut Rng, lo: f64, hi: f64) -> Vec<(Pose, Pose)> {
    (0..POOL)
        .map(|_| {
            let g_d = se3::exp(&rng.vec6(2.0));
            let axis = Vector3::new(rng.next(), rng.next(), rng.next()).normalize();
            let angle = lo + (hi - lo) * 0.5 * (rng.next() + 1.0);
            let b = Vector3::new(rng.next(), rng.next(), rng.next()) * 0.3;
            let xi = Vector6::new(
                b.x,
                b.y,
                b.z,
                axis.x * angle,
                axis.y * angle,
                axis.z * angle,
            );
            (g_d * se3::exp(&xi), g_d)
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let arm = SerialArm::ur5e();
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let pool = states(&arm, &mut rng);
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
    for (name, controller) in &ctl {
        let mut i = 0;
        group.bench_function(*name, |b| {
            b.iter(|| {
                let s = &pool[i % POOL];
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
