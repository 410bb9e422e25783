//! Criterion group `dynamics`: kinematics and dynamics of `SerialArm::ur5e()`
//! (armature 0.1 per joint, as in closed-loop runs) on a pool of random
//! states, cycled so no two consecutive calls see the same input.
//!
//! Run: `cargo bench --bench dynamics -- --warm-up-time 1 --measurement-time 2`.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use gic::robot::SerialArm;
use nalgebra::Vector6;

const POOL: usize = 1024;

struct State {
    q: Vector6<f64>,
    qd: Vector6<f64>,
    qdd: Vector6<f64>,
    qdr: Vector6<f64>,
}

fn pool() -> Vec<State> {
    // SplitMix64, uniform in [−r, r).
    let mut x = 0x1234_5678_u64;
    let mut next = |r: f64| {
        x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = x;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        r * ((z >> 11) as f64 / (1u64 << 52) as f64 - 1.0)
    };
    (0..POOL)
        .map(|_| State {
            q: Vector6::from_fn(|_, _| next(core::f64::consts::PI)),
            qd: Vector6::from_fn(|_, _| next(2.0)),
            qdd: Vector6::from_fn(|_, _| next(5.0)),
            qdr: Vector6::from_fn(|_, _| next(2.0)),
        })
        .collect()
}

fn dynamics(c: &mut Criterion) {
    let arm = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
    let states = pool();
    let mut g = c.benchmark_group("dynamics");
    macro_rules! bench {
        ($name:literal, |$s:ident| $body:expr) => {{
            let mut i = 0usize;
            g.bench_function($name, |b| {
                b.iter(|| {
                    i = (i + 1) % POOL;
                    let $s = black_box(&states[i]);
                    black_box($body)
                })
            });
        }};
    }
    // Baseline: the six `libm::sincos` calls every method starts with.
    bench!("sincos6", |s| {
        let mut acc = 0.0;
        for k in 0..6 {
            let (a, b) = libm::sincos(s.q[k]);
            acc += a * b;
        }
        acc
    });
    bench!("fk", |s| arm.forward_kinematics(&s.q));
    bench!("body_jacobian", |s| arm.body_jacobian(&s.q));
    bench!("fk_and_body_jacobian", |s| arm.kinematics(&s.q));
    bench!("body_jacobian_dot", |s| arm.body_jacobian_dot(&s.q, &s.qd));
    bench!("kinematics_and_derivative", |s| arm
        .kinematics_and_derivative(&s.q, &s.qd));
    bench!("rnea", |s| arm.inverse_dynamics(&s.q, &s.qd, &s.qdd));
    bench!("mass_matrix", |s| arm.mass_matrix(&s.q));
    bench!("coriolis_matrix", |s| arm.coriolis_matrix(&s.q, &s.qd));
    bench!("gravity", |s| arm.gravity(&s.q));
    bench!("inverse_dynamics_ref", |s| arm
        .inverse_dynamics_ref(&s.q, &s.qd, &s.qdr, &s.qdd));
    bench!("forward_dynamics", |s| arm
        .forward_dynamics(&s.q, &s.qd, &s.qdd));
    g.finish();
}

criterion_group!(benches, dynamics);
criterion_main!(benches);
