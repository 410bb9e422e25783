//! `N = 6` is bit for bit what it was before the controller became generic
//! over the joint count (issue 11 part 4: "for N = 6 nothing changes").
//!
//! Every output of `Controller::{step, torque, lyapunov, dissipation_rate,
//! lyapunov_rate}` and of `SafeController::evaluate` (every field of `Step`
//! and `SafeStep` that existed before, and every error) over 10 000
//! reproducible random states is folded into one FNV-1a hash of the `f64`
//! bit patterns. The expected values were recorded by running this file,
//! unchanged, on `main` at 3b612da (before any change to `src/control`):
//!
//! ```text
//! GIC_PRINT_HASH=1 cargo test --release --test all control_bits:: -- --nocapture
//! ```
//!
//! The states mix moving and resting targets, the UR5e with and without
//! armature, the authors' fallback on and off, near-singular wrists and
//! joint speeds past the limits, so every branch of both layers is reached.
//!
//! The safety layer's hash was recorded again when the layer was redesigned
//! (issue 17: the governor, the range barrier and the energy tank; every
//! `SafeStep` field, the new ones included), on branch `safety` at the
//! commit that adds this note: from then on it guards those bits.
//!
//! Recorded again for issue 23.1 (branch `stages`): with a torque-rate
//! limit the governor now plans its brake for the rate (`safety::brake`),
//! which changes the rate-limited states' torque; the states without a rate
//! limit are bit for bit as before.

use gic::control::{Controller, Desired, Limits, Potential, SafeController};
use gic::robot::SerialArm;
use gic::se3;
use nalgebra::{Matrix3, Matrix6, Vector6};

/// Recorded on main (3b612da), see the module docs.
const EXPECTED_CONTROLLER: u64 = 0xcd49_86f7_9d2b_a3b7;
/// Recorded after the issue-17 redesign, see the module docs; changed by
/// issue 23.1's rate-aware brake (the cases with a torque-rate limit) and by
/// issue 24's tank fix (`storage_rate` and `tank_rate` book `−ẇėᵀMq̇_r`
/// where the feed-forward weight moves), and by the governor's soft speed
/// at `GOVERNOR_SPEED_SHARE` = 0.95 of the limit (issue 23.1: peak speed
/// ≤ 1.0× on the UR5e at 500 Hz).
const EXPECTED_SAFE: u64 = 0x404b_8a3b_d485_7503;

const STATES: usize = 10_000;

struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
    fn byte(&mut self, b: u8) {
        self.0 ^= u64::from(b);
        self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
    }
    fn f(&mut self, x: f64) {
        for b in x.to_bits().to_le_bytes() {
            self.byte(b);
        }
    }
    fn v(&mut self, x: &Vector6<f64>) {
        for e in x.iter() {
            self.f(*e);
        }
    }
    fn tag(&mut self, s: &str) {
        for b in s.bytes() {
            self.byte(b);
        }
    }
    fn err<E: core::fmt::Debug>(&mut self, e: &E) {
        self.tag(&format!("error {e:?}"));
    }
}

/// SplitMix64, uniform in `[−r, r)`.
struct Rng(u64);

impl Rng {
    fn next(&mut self, r: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        r * ((z >> 11) as f64 / (1u64 << 52) as f64 - 1.0)
    }
    fn vec6(&mut self, r: f64) -> Vector6<f64> {
        Vector6::from_fn(|_, _| self.next(r))
    }
}

struct Case {
    arm: usize,
    q: Vector6<f64>,
    qd: Vector6<f64>,
    desired: Desired,
}

fn cases(arms: &[SerialArm<6>]) -> Vec<Case> {
    let mut rng = Rng(0x0b17_5eed);
    (0..STATES)
        .map(|i| {
            let arm = i % arms.len();
            let mut q = rng.vec6(3.0);
            // Every 7th state near the wrist singularity q5 = 0 (1e-9 .. 1e-2).
            if i % 7 == 0 {
                q[4] = rng.next(1.0) * libm::pow(10.0, -2.0 - 7.0 * (rng.next(0.5) + 0.5));
            }
            // Every 11th exactly singular.
            if i % 11 == 0 {
                q[4] = 0.0;
            }
            // Joint speeds up to 5 rad/s (past the UR5e's π on some).
            let qd = rng.vec6(if i % 5 == 0 { 5.0 } else { 1.0 });
            let err = rng.vec6(if i % 3 == 0 { 2.0 } else { 0.5 });
            let pose = arms[arm].forward_kinematics(&q) * se3::exp(&err).inverse();
            let desired = if i % 4 == 0 {
                Desired::at_rest(pose)
            } else {
                Desired {
                    pose,
                    velocity: rng.vec6(0.5),
                    acceleration: rng.vec6(0.5),
                    wrench: Default::default(),
                }
            };
            Case {
                arm,
                q,
                qd,
                desired,
            }
        })
        .collect()
}

fn arms() -> Vec<SerialArm<6>> {
    vec![
        SerialArm::ur5e().with_armature(&Vector6::repeat(0.1)),
        SerialArm::ur5e(),
        SerialArm::ur5e_seo2024(),
    ]
}

fn controllers() -> Vec<Controller> {
    let k = Matrix3::identity() * 100.0;
    let kd = Matrix6::identity() * 50.0;
    let a = Matrix3::new(120.0, 10.0, -5.0, 10.0, 90.0, 3.0, -5.0, 3.0, 150.0);
    let mut out = Vec::new();
    for p in [
        Potential::lie_group(k, k),
        Potential::lie_algebra(k, k),
        Potential::lie_algebra_exact(k, k),
        Potential::lie_group(a, a * 0.5),
        Potential::lie_algebra_exact(a, a),
    ] {
        let c = Controller::new(p, kd).unwrap();
        out.push(c);
        out.push(c.with_singularity_fallback(0.01));
    }
    out
}

fn controller_hash() -> u64 {
    let arms = arms();
    let cs = controllers();
    let mut h = Fnv::new();
    for (i, c) in cases(&arms).iter().enumerate() {
        let arm = &arms[c.arm];
        let ctl = &cs[i % cs.len()];
        match ctl.step(arm, &c.q, &c.qd, &c.desired) {
            Ok(s) => {
                h.tag("step");
                for v in [
                    &s.tau,
                    &s.e_v,
                    &s.f_g,
                    &s.v_star,
                    &s.vdot_star,
                    &s.qd_r,
                    &s.qdd_r,
                ] {
                    h.v(v);
                }
                h.f(s.det);
                h.f(s.conditioning);
                h.byte(u8::from(s.fallback));
            }
            Err(e) => h.err(&e),
        }
        match ctl.torque(arm, &c.q, &c.qd, &c.desired) {
            Ok(t) => h.v(&t),
            Err(e) => h.err(&e),
        }
        for r in [
            ctl.lyapunov(arm, &c.q, &c.qd, &c.desired),
            ctl.dissipation_rate(arm, &c.q, &c.qd, &c.desired),
            ctl.lyapunov_rate(arm, &c.q, &c.qd, &c.desired),
        ] {
            match r {
                Ok(x) => h.f(x),
                Err(e) => h.err(&e),
            }
        }
    }
    h.0
}

fn safe_hash() -> u64 {
    let arms = arms();
    let cs = controllers();
    let rate = Limits::ur5e()
        .with_torque_rate(Vector6::repeat(1000.0))
        .unwrap();
    let mut layers = Vec::new();
    for c in &cs {
        layers.push(SafeController::new_unchecked(*c, Limits::ur5e(), 1e-3).unwrap());
        layers.push(SafeController::new_unchecked(*c, rate, 2e-3).unwrap());
    }
    layers.push(SafeController::new(cs[0], Limits::ur5e(), 2e-3, &arms[0]).unwrap());
    let mut h = Fnv::new();
    let mut previous = Vector6::zeros();
    for (i, c) in cases(&arms).iter().enumerate() {
        let arm = &arms[c.arm];
        let layer = &layers[i % layers.len()];
        let prev = if i % 2 == 0 { None } else { Some(&previous) };
        match layer.evaluate(arm, &c.q, &c.qd, &c.desired, prev, None) {
            Ok(s) => {
                h.tag("safe");
                for v in [
                    &s.tau,
                    &s.gravity,
                    &s.guard_torque,
                    &s.barrier_torque,
                    &s.e_v,
                    &s.f_g,
                ] {
                    h.v(v);
                }
                for x in [
                    s.feedforward_weight,
                    s.damping_scale,
                    s.elastic_scale,
                    s.conditioning,
                    s.singularity_weight,
                    s.sampled_rate,
                    s.potential,
                    s.dissipation,
                    s.stiffness_margin,
                    s.tank_weight,
                    s.tank,
                    s.tank_content,
                    s.tank_rate,
                    s.storage,
                    s.storage_rate,
                ] {
                    h.f(x);
                }
                for b in [s.saturated, s.clamped, s.rate_limited, s.governed] {
                    h.byte(u8::from(b));
                }
                previous = s.tau;
            }
            Err(e) => h.err(&e),
        }
        match layer.lyapunov(arm, &c.q, &c.qd, &c.desired) {
            Ok(x) => h.f(x),
            Err(e) => h.err(&e),
        }
    }
    h.0
}

#[test]
fn controller_n6_is_bit_identical_to_main() {
    let h = controller_hash();
    if std::env::var_os("GIC_PRINT_HASH").is_some() {
        println!("controller hash: {h:#018x}");
    }
    assert_eq!(h, EXPECTED_CONTROLLER, "controller hash {h:#018x}");
}

#[test]
fn safe_controller_n6_is_bit_identical_to_main() {
    let h = safe_hash();
    if std::env::var_os("GIC_PRINT_HASH").is_some() {
        println!("safe hash: {h:#018x}");
    }
    assert_eq!(h, EXPECTED_SAFE, "safe hash {h:#018x}");
}
