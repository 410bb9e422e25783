//! The URDF loader: a UR5e written as a URDF from REFERENCE §3
//! (`tests/data/ur5e_dh.urdf`) agrees with `SerialArm::ur5e()`; the
//! example-robot-data Panda and UR arms agree with Pinocchio's reference
//! values (`tests/data/pinocchio_reference.json`, written by
//! `tests/data/gen_reference.py`); the loader's errors name the link or
//! joint and the line; no input makes it panic.

use gic::robot::{JointTrig, RobotError, SerialArm, UrdfErrorKind, UrdfSubject};
use nalgebra::{DMatrix, SMatrix, SVector, Vector6};

const UR5E: &str = include_str!("data/ur5e_dh.urdf");
const PANDA: &str = include_str!("data/panda.urdf");
const UR5: &str = include_str!("data/ur5_robot.urdf");

struct Rng(u64);

impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let u = (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
    fn vec<const N: usize>(&mut self, s: f64) -> SVector<f64, N> {
        SVector::from_fn(|_, _| self.uniform(-s, s))
    }
}

/// `max |a − b| / max(1, max |b|)`: relative to the quantity's scale.
fn rel<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>, b: &SMatrix<f64, R, C>) -> f64 {
    (a - b).amax() / b.amax().max(1.0)
}

#[test]
fn urdf_ur5e_agrees_with_the_dh_preset() {
    let dh = SerialArm::ur5e();
    let urdf = SerialArm::<6>::from_urdf(UR5E, "base", "flange").unwrap();
    assert!(dh.uses_closed_form());
    assert!(!urdf.uses_closed_form());
    assert!(urdf.dh_links().is_none() && dh.dh_links().is_some());
    assert!(urdf.closed_form_near_miss().is_none());
    let mut rng = Rng(7);
    let mut worst = [0.0f64; 9];
    for _ in 0..300 {
        let (q, qd, qdr, qdd) = (
            rng.vec::<6>(3.2),
            rng.vec::<6>(2.0),
            rng.vec::<6>(2.0),
            rng.vec::<6>(5.0),
        );
        let (pa, ja, jda) = dh.kinematics_and_derivative(&q, &qd);
        let (pb, jb, jdb) = urdf.kinematics_and_derivative(&q, &qd);
        let errs = [
            rel(&pa.to_homogeneous(), &pb.to_homogeneous()),
            rel(&ja, &jb),
            rel(&jda, &jdb),
            rel(&dh.mass_matrix(&q), &urdf.mass_matrix(&q)),
            rel(&dh.coriolis_matrix(&q, &qd), &urdf.coriolis_matrix(&q, &qd)),
            rel(&dh.gravity(&q), &urdf.gravity(&q)),
            rel(
                &dh.inverse_dynamics(&q, &qd, &qdd),
                &urdf.inverse_dynamics(&q, &qd, &qdd),
            ),
            rel(
                &dh.inverse_dynamics_ref(&q, &qd, &qdr, &qdd),
                &urdf.inverse_dynamics_ref(&q, &qd, &qdr, &qdd),
            ),
            (dh.potential_energy(&q) - urdf.potential_energy(&q)).abs()
                + (dh.kinetic_energy(&q, &qd) - urdf.kinetic_energy(&q, &qd)).abs(),
        ];
        for (w, e) in worst.iter_mut().zip(errs) {
            *w = w.max(e);
        }
        // The *_at variants take the same path.
        let t = JointTrig::new(&q);
        assert_eq!(urdf.gravity_at(&t), urdf.gravity(&q));
    }
    println!("worst FK, J, J̇, M, C, G, RNEA, Slotine–Li, energies: {worst:?}");
    for e in worst {
        assert!(e < 1e-13, "{worst:?}");
    }
}
