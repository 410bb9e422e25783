//! Criterion group `lie`: the SO(3)/SE(3) maps on pools of varied inputs
//! (so branch prediction and caches see realistic variety).
//!
//! `cargo bench --bench lie -- --warm-up-time 1 --measurement-time 2`

use core::f64::consts::PI;
use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use gic::{se3, so3};
use nalgebra::{Rotation3, Vector3, Vector6};

const POOL: usize = 64;

/// Deterministic pseudo-random numbers in [0, 1).
fn uniform(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*state >> 11) as f64 / (1u64 << 53) as f64
}

fn direction(state: &mut u64) -> Vector3<f64> {
    let v = Vector3::new(
        uniform(state) - 0.5,
        uniform(state) - 0.5,
        uniform(state) - 0.5,
    );
    v / v.norm().max(1e-3)
}

/// Rotation vectors with θ spread over [0, π), a quarter of them tiny.
fn rotvecs(seed: u64) -> Vec<Vector3<f64>> {
    let mut s = seed;
    (0..POOL)
        .map(|i| {
            let t = if i % 4 == 0 {
                1e-6 * uniform(&mut s)
            } else {
                PI * uniform(&mut s)
            };
            direction(&mut s).normalize() * t
        })
        .collect()
}

fn twists(seed: u64) -> Vec<Vector6<f64>> {
    let mut s = seed;
    rotvecs(seed)
        .into_iter()
        .map(|p| {
            let b = direction(&mut s) * (10.0 * uniform(&mut s));
            Vector6::new(b.x, b.y, b.z, p.x, p.y, p.z)
        })
        .collect()
}

fn bench_lie(c: &mut Criterion) {
    let psis = rotvecs(1);
    let rots: Vec<Rotation3<f64>> = psis.iter().map(so3::exp).collect();
    let mut s = 7u64;
    let near_pi: Vec<Rotation3<f64>> = (0..POOL)
        .map(|_| so3::exp(&(direction(&mut s).normalize() * (PI - 1e-6 * uniform(&mut s)))))
        .collect();
    let xis = twists(3);
    let poses: Vec<se3::Pose> = xis.iter().map(se3::exp).collect();

    let mut g = c.benchmark_group("lie");
    let mut i = 0usize;
    let mut next = move || {
        i = (i + 1) % POOL;
        i
    };
    g.bench_function("so3_exp", |b| b.iter(|| so3::exp(black_box(&psis[next()]))));
    g.bench_function("so3_log", |b| b.iter(|| so3::log(black_box(&rots[next()]))));
    g.bench_function("so3_log_near_pi", |b| {
        b.iter(|| so3::log(black_box(&near_pi[next()])))
    });
    g.bench_function("se3_exp", |b| b.iter(|| se3::exp(black_box(&xis[next()]))));
    g.bench_function("se3_log", |b| {
        b.iter(|| se3::log(black_box(&poses[next()])))
    });
    g.bench_function("bernoulli", |b| {
        b.iter(|| se3::bernoulli(black_box(&xis[next()])))
    });
    g.bench_function("left_jacobian_inv", |b| {
        b.iter(|| so3::left_jacobian_inv(black_box(&psis[next()])))
    });
    g.finish();
}

criterion_group!(lie, bench_lie);
criterion_main!(lie);
