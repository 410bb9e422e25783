//! Zero-torque simulation conserves `T + U`, to the order of the integrator.
//!
//! A test-local classical RK4 integrates `q̈ = M⁻¹(−C q̇ − G)` from random
//! states for 1 s. RK4's energy error is O(h⁴): the test measures the
//! largest `|E(t) − E(0)|` over the run, asserts it is below 2e−5 of the
//! state's energy scale at h = 5 ms, and that halving h to 2.5 ms shrinks it
//! by a factor in [12, 20] (16 in theory; measured 14.6–17.3). A wrong `M`,
//! `C` or `G` makes energy drift at O(1) whatever h, and fails the ratio.

use gic::robot::SerialArm;
use nalgebra::Vector6;

type S = (Vector6<f64>, Vector6<f64>);

fn deriv(arm: &SerialArm<6>, (q, qd): &S) -> S {
    let qdd = arm.forward_dynamics(q, qd, &Vector6::zeros()).unwrap();
    (*qd, qdd)
}

fn rk4(arm: &SerialArm<6>, s: &S, h: f64) -> S {
    let add = |a: &S, k: &S, f: f64| (a.0 + k.0 * f, a.1 + k.1 * f);
    let k1 = deriv(arm, s);
    let k2 = deriv(arm, &add(s, &k1, h / 2.0));
    let k3 = deriv(arm, &add(s, &k2, h / 2.0));
    let k4 = deriv(arm, &add(s, &k3, h));
    (
        s.0 + (k1.0 + k2.0 * 2.0 + k3.0 * 2.0 + k4.0) * (h / 6.0),
        s.1 + (k1.1 + k2.1 * 2.0 + k3.1 * 2.0 + k4.1) * (h / 6.0),
    )
}

fn energy(arm: &SerialArm<6>, (q, qd): &S) -> f64 {
    arm.kinetic_energy(q, qd) + arm.potential_energy(q)
}

fn drift(arm: &SerialArm<6>, s0: &S, h: f64, t: f64) -> f64 {
    let e0 = energy(arm, s0);
    let mut s = *s0;
    let mut worst = 0.0f64;
    for _ in 0..(t / h).round() as usize {
        s = rk4(arm, &s, h);
        worst = worst.max((energy(arm, &s) - e0).abs());
    }
    worst
}

/// Deterministic uniform numbers in [−1, 1) (SplitMix64).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
    fn vec(&mut self, r: f64) -> Vector6<f64> {
        Vector6::from_fn(|_, _| r * self.next())
    }
}

#[test]
fn zero_torque_motion_conserves_energy_to_fourth_order() {
    let mut rng = Rng(7);
    let arms = [
        SerialArm::ur5e().with_armature(&Vector6::repeat(0.1)),
        SerialArm::ur5e_seo2024(),
    ];
    for arm in &arms {
        for _ in 0..4 {
            let s0 = (rng.vec(3.0), rng.vec(1.5));
            // Energy scale: kinetic energy plus the swing of U over the arm's reach.
            let scale = arm.kinetic_energy(&s0.0, &s0.1) + 20.0;
            let e1 = drift(arm, &s0, 5e-3, 1.0);
            let e2 = drift(arm, &s0, 2.5e-3, 1.0);
            let ratio = e1 / e2;
            assert!(e1 <= 2e-5 * scale, "drift {e1:e} at h = 5 ms");
            assert!(
                (12.0..=20.0).contains(&ratio),
                "drift ratio {ratio} ({e1:e} → {e2:e})"
            );
        }
    }
}
