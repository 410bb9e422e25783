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

fn mat(v: &serde_json::Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        })
        .collect();
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

fn vector<const N: usize>(v: &serde_json::Value) -> SVector<f64, N> {
    let a = v.as_array().unwrap();
    assert_eq!(a.len(), N);
    SVector::from_fn(|i, _| a[i].as_f64().unwrap())
}

fn drel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).amax() / b.amax().max(1.0)
}

/// One file/base/tip case against Pinocchio: worst relative error of
/// FK, J_b, M, C q̇, G, τ.
fn against_pinocchio<const N: usize>(case: &serde_json::Value) -> [f64; 6] {
    let file = case["file"].as_str().unwrap();
    let xml = std::fs::read_to_string(format!("{}/tests/data/{file}", env!("CARGO_MANIFEST_DIR")))
        .unwrap();
    let (base, tip) = (
        case["base"].as_str().unwrap(),
        case["tip"].as_str().unwrap(),
    );
    assert_eq!(gic::robot::moving_joint_count(&xml, base, tip).unwrap(), N);
    let arm = SerialArm::<N>::from_urdf(&xml, base, tip).unwrap();
    let mut worst = [0.0f64; 6];
    for s in case["states"].as_array().unwrap() {
        let (q, qd, qdd) = (
            vector::<N>(&s["q"]),
            vector::<N>(&s["qd"]),
            vector::<N>(&s["qdd"]),
        );
        let d = |m: SMatrix<f64, 6, N>| DMatrix::from_column_slice(6, N, m.as_slice());
        let sq = |m: SMatrix<f64, N, N>| DMatrix::from_column_slice(N, N, m.as_slice());
        let col = |v: SVector<f64, N>| DMatrix::from_column_slice(N, 1, v.as_slice());
        let h = arm.forward_kinematics(&q).to_homogeneous();
        let errs = [
            drel(
                &DMatrix::from_column_slice(4, 4, h.as_slice()),
                &mat(&s["pose"]),
            ),
            drel(&d(arm.body_jacobian(&q)), &mat(&s["jb"])),
            drel(&sq(arm.mass_matrix(&q)), &mat(&s["m"])),
            drel(
                &col(arm.coriolis_matrix(&q, &qd) * qd),
                &col(vector::<N>(&s["cqd"])),
            ),
            drel(&col(arm.gravity(&q)), &col(vector::<N>(&s["g"]))),
            drel(
                &col(arm.inverse_dynamics(&q, &qd, &qdd)),
                &col(vector::<N>(&s["tau"])),
            ),
        ];
        for (w, e) in worst.iter_mut().zip(errs) {
            *w = w.max(e);
        }
    }
    println!("{file} {base} → {tip}: worst FK, J_b, M, C q̇, G, τ = {worst:?}");
    worst
}

#[test]
fn example_robot_data_arms_agree_with_pinocchio() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/pinocchio_reference.json"
    ))
    .unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    let cases = json["cases"].as_array().unwrap();
    assert!(cases.len() >= 5);
    for case in cases {
        let worst = match case["n"].as_u64().unwrap() {
            6 => against_pinocchio::<6>(case),
            7 => against_pinocchio::<7>(case),
            n => panic!("unexpected n = {n}"),
        };
        for e in worst {
            assert!(e < 1e-12, "{}: {worst:?}", case["tip"]);
        }
    }
}
