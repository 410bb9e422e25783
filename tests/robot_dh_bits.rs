//! The DH path is unchanged in bits by the general joint placement: every
//! UR5e output (FK, `J_b`, `J̇_b`, `M`, `C`, `G`, RNEA, Slotine–Li, the
//! energies, forward dynamics), for both presets, with and without the
//! closed forms, on 300 pseudo-random states, hashed bit for bit (FNV-1a
//! over `f64::to_bits`). The golden hash was recorded on the code before
//! the general placement existed (commit 3b612da).

use gic::robot::{JointTrig, SerialArm};
use nalgebra::Vector6;

struct Fnv(u64);

impl Fnv {
    fn add(&mut self, x: f64) {
        for b in x.to_bits().to_le_bytes() {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x100_0000_01b3);
        }
    }
    fn all<'a>(&mut self, xs: impl IntoIterator<Item = &'a f64>) {
        for &x in xs {
            self.add(x);
        }
    }
}

/// A deterministic generator (xorshift64*), so the states need no crate.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let u = (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
    fn vec6(&mut self, s: f64) -> Vector6<f64> {
        Vector6::from_fn(|_, _| self.uniform(-s, s))
    }
}

fn dh_hash() -> u64 {
    let mut h = Fnv(0xcbf2_9ce4_8422_2325);
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let armature = Vector6::repeat(0.1);
    let arms = [
        SerialArm::ur5e(),
        SerialArm::ur5e().with_armature(&armature),
        SerialArm::ur5e().without_closed_form(),
        SerialArm::ur5e_seo2024(),
    ];
    for _ in 0..300 {
        let (q, qd, qdr, qdd) = (rng.vec6(3.2), rng.vec6(2.0), rng.vec6(2.0), rng.vec6(5.0));
        for arm in &arms {
            let (pose, j, jd) = arm.kinematics_and_derivative(&q, &qd);
            h.all(pose.rotation().matrix().iter());
            h.all(pose.translation().iter());
            h.all(j.iter());
            h.all(jd.iter());
            h.all(arm.forward_kinematics(&q).translation().iter());
            h.all(arm.body_jacobian(&q).iter());
            h.all(arm.body_jacobian_dot(&q, &qd).iter());
            h.all(arm.mass_matrix(&q).iter());
            h.all(arm.coriolis_matrix(&q, &qd).iter());
            h.all(arm.gravity(&q).iter());
            h.all(arm.inverse_dynamics(&q, &qd, &qdd).iter());
            h.all(arm.inverse_dynamics_ref(&q, &qd, &qdr, &qdd).iter());
            let t = JointTrig::new(&q);
            h.all(arm.kinematics_at(&t).1.iter());
            h.all(arm.inverse_dynamics_ref_at(&t, &qd, &qdr, &qdd).iter());
            h.all(arm.mass_matrix_at(&t).iter());
            h.add(arm.kinetic_energy(&q, &qd));
            h.add(arm.potential_energy(&q));
            h.all(arm.forward_dynamics(&q, &qd, &qdd).unwrap().iter());
        }
    }
    h.0
}

#[test]
fn dh_outputs_are_bit_identical_to_before_the_general_placement() {
    assert_eq!(dh_hash(), GOLDEN, "got {:#018x}", dh_hash());
}

const GOLDEN: u64 = 0x89b2_331c_4991_2834;
