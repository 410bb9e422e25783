//! Writes the fixture of the C ABI's bit-equality test
//! (`capi/tests/fixture.c`): the Rust library's own numbers, computed here
//! without the ABI, for the inputs the C test uses.
//!
//! ```text
//! cargo run --release -p gic-capi --example capi_fixture [OUT]
//! ```
//! (OUT defaults to `capi/tests/data/rust_fixture.txt`.) Each record is
//! `name count v1 … v_count`, every value the 16 hex digits of its IEEE-754
//! bits, in the order the C test computes them. Matrices are row-major.

use std::fmt::Write as _;

use gic::control::{Controller, Desired, Limits, Potential, SafeController};
use gic::nalgebra::{Matrix3, Matrix6, SMatrix, SVector, Vector6};
use gic::robot::SerialArm;

fn record(out: &mut String, name: &str, values: &[f64]) {
    write!(out, "{name} {}", values.len()).unwrap();
    for v in values {
        write!(out, " {:016x}", v.to_bits()).unwrap();
    }
    out.push('\n');
}

fn row_major<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> Vec<f64> {
    let mut v = Vec::with_capacity(R * C);
    for i in 0..R {
        for j in 0..C {
            v.push(m[(i, j)]);
        }
    }
    v
}

fn law(kind: usize) -> Controller {
    let k = Matrix3::identity() * 100.0;
    let p = match kind {
        1 => Potential::lie_group(k, k),
        2 => Potential::lie_algebra(k, k),
        _ => Potential::lie_algebra_exact(k, k),
    };
    Controller::new(p, Matrix6::identity() * 50.0).expect("the paper's gains")
}

/// One arm's records: kinematics and dynamics at each state, the three
/// plain laws at each state, and four safe steps of each law.
fn arm_records<const N: usize>(
    out: &mut String,
    arm: &SerialArm<N>,
    limits: Limits<N>,
    period: f64,
    states: &[([f64; N], [f64; N])],
    q_target: [f64; N],
) {
    let target = Desired {
        pose: arm.forward_kinematics(&SVector::from(q_target)),
        velocity: Vector6::new(0.01, 0.02, -0.01, 0.05, -0.02, 0.03),
        acceleration: Vector6::new(0.1, 0.0, 0.0, 0.0, 0.1, 0.0),
        wrench: Default::default(),
    };
    record(out, "target", &row_major(&target.pose.to_homogeneous()));
    for (q, _) in states {
        let q = SVector::from(*q);
        record(
            out,
            "fk",
            &row_major(&arm.forward_kinematics(&q).to_homogeneous()),
        );
        record(out, "jb", &row_major(&arm.body_jacobian(&q)));
        record(out, "m", &row_major(&arm.mass_matrix(&q)));
        record(out, "g", arm.gravity(&q).as_slice());
    }
    for kind in 1..=3 {
        let c = law(kind);
        for (q, qd) in states {
            let tau = c
                .torque(arm, &SVector::from(*q), &SVector::from(*qd), &target)
                .expect("a regular state");
            record(out, "law", tau.as_slice());
        }
    }
    for kind in 1..=3 {
        let mut safe = SafeController::new(law(kind), limits, period, arm).expect("armature 0.1");
        for i in 0..4 {
            let (q, qd) = &states[i % states.len()];
            let s = safe
                .step(arm, &SVector::from(*q), &SVector::from(*qd), &target)
                .expect("finite input");
            record(out, "tau", s.tau.as_slice());
            record(out, "command", s.gravity_compensated().as_slice());
            record(out, "tank", &[s.tank]);
        }
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args().nth(1).unwrap_or_else(|| {
        concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/rust_fixture.txt").into()
    });
    let mut out = String::new();

    // The UR5e (DH, closed forms) with 0.1 kg·m² armature, UR's limits, 500 Hz.
    let ur5e = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
    let states6 = [
        (
            [0.2, -0.5, 0.4, 0.6, -0.5, 0.2],
            [0.1, -0.2, 0.3, -0.4, 0.5, -0.6],
        ),
        ([0.1, -1.2, 1.4, -1.6, -1.4, 0.3], [0.0; 6]),
    ];
    arm_records(
        &mut out,
        &ur5e,
        Limits::ur5e(),
        0.002,
        &states6,
        [0.3, -0.6, 0.5, 0.5, -0.6, 0.1],
    );

    // The Panda from its URDF with 0.1 kg·m² armature, its URDF limits and
    // Franka's 1000 N·m/s, 1 kHz.
    let xml = include_str!("../../tests/data/panda.urdf");
    let panda = SerialArm::<7>::from_urdf(xml, "panda_link0", "panda_link8")?
        .with_armature(&SVector::<f64, 7>::repeat(0.1));
    let limits = Limits::from_arm(&panda)?.with_torque_rate(SVector::<f64, 7>::repeat(1000.0))?;
    let states7 = [
        (
            [0.0, -0.785, 0.0, -2.356, -0.5, 1.571, 0.785],
            [0.1, -0.1, 0.2, -0.2, 0.3, -0.3, 0.1],
        ),
        ([0.2, -0.5, 0.1, -2.0, -0.4, 1.8, 0.5], [0.0; 7]),
    ];
    arm_records(
        &mut out,
        &panda,
        limits,
        0.001,
        &states7,
        [0.1, -0.685, 0.1, -2.256, -0.4, 1.671, 0.885],
    );

    std::fs::write(&path, out)?;
    println!("wrote {path}");
    Ok(())
}
