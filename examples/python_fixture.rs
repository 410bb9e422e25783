//! Writes the fixture that `python/tests/test_bits.py` compares the Python
//! binding with, bit for bit: fixed joint states of the UR5e (DH table,
//! armature 0.1 kg·m²) and the Panda (7 joints, from URDF), with the Rust
//! library's forward kinematics, `J_b`, `J̇_b`, `M`, `C`, `G`, inverse
//! dynamics, each law's torque (GIC-1, GIC-2, GIC-2*; at rest and moving
//! targets; the Panda's with a posture task) and sequences of safe steps
//! (every `SafeStep` field and the tank content carried; with and without
//! the arm check, a torque-rate limit, a small tank, an initial torque and
//! a posture; through the singular wrist, past the speed limits, near the
//! end of a joint range).
//!
//! ```sh
//! cargo run --release --example python_fixture            # writes python/tests/data/rust_reference.json
//! cargo run --release --example python_fixture -- OUT.json
//! ```
//!
//! Run it again whenever the library's numbers change on purpose (the
//! safety layer's, say); the JSON numbers are shortest round-trip decimals,
//! so Python reads back the same bits.

use gic::control::{
    Controller, Desired, InitialTorque, Limits, Posture, Potential, SafeController, SafeStep,
};
use gic::nalgebra::{Matrix3, Matrix6, SMatrix, SVector, Vector6};
use gic::robot::SerialArm;
use gic::se3::{self, Pose};
use serde_json::{json, Value};

/// The tank reserve (J) of the UR5e's options sequence: small, so that it runs low.
const TANK_RESERVE: f64 = 1e-3;

/// The Panda's given initial torque: `G(ready)` plus this on every joint (N·m).
const INITIAL_OFFSET: f64 = 5.0;

/// xorshift64* in [−1, 1] (the benches' generator): reproducible states.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d);
        (x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
    fn vec<const N: usize>(&mut self, a: f64) -> SVector<f64, N> {
        SVector::from_fn(|_, _| a * self.next())
    }
}

fn vector<const N: usize>(v: &SVector<f64, N>) -> Value {
    json!(v.as_slice())
}

/// Row-major nested lists.
fn matrix<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> Value {
    json!((0..R)
        .map(|i| (0..C).map(|j| m[(i, j)]).collect::<Vec<_>>())
        .collect::<Vec<_>>())
}

fn pose(g: &Pose) -> Value {
    matrix(&g.to_homogeneous())
}

/// Every field of a `SafeStep`, by its Rust name.
fn safe_step<const N: usize>(s: &SafeStep<N>) -> Value {
    json!({
        "tau": vector(&s.tau),
        "gravity": vector(&s.gravity),
        "feedforward_weight": s.feedforward_weight,
        "damping_scale": s.damping_scale,
        "saturated": s.saturated,
        "governed": s.governed,
        "clamped": s.clamped,
        "rate_limited": s.rate_limited,
        "tank_weight": s.tank_weight,
        "tank": s.tank,
        "tank_content": s.tank_content,
        "tank_rate": s.tank_rate,
        "storage": s.storage,
        "storage_rate": s.storage_rate,
        "elastic_scale": s.elastic_scale,
        "conditioning": s.conditioning,
        "singularity_weight": s.singularity_weight,
        "guard_torque": vector(&s.guard_torque),
        "barrier_torque": vector(&s.barrier_torque),
        "sampled_rate": s.sampled_rate,
        "e_v": vector(&s.e_v),
        "f_g": vector(&s.f_g),
        "potential": s.potential,
        "dissipation": s.dissipation,
        "stiffness_margin": s.stiffness_margin,
        "gravity_compensated": vector(&s.gravity_compensated()),
        "arm_gravity": vector(&s.arm_gravity),
        "brake_torque": vector(&s.brake_torque),
        "barrier_acted": s.barrier_acted,
        "guard_acted": s.guard_acted,
        "singularity_blended": s.singularity_blended,
        "tank_blended": s.tank_blended,
        "position_error": s.position_error,
        "rotation_error": s.rotation_error,
        "target": pose(&s.target),
        "requested_target": pose(&s.requested_target),
        "stiffness": s.stiffness,
        "requested_stiffness": s.requested_stiffness,
        "change_energy": s.change_energy,
        "change_spill": s.change_spill,
        "change_pending": s.change_pending,
    })
}

struct Case<const N: usize> {
    q: SVector<f64, N>,
    qd: SVector<f64, N>,
    qdd: SVector<f64, N>,
    desired: Desired,
}

fn desired_json(d: &Desired) -> Value {
    json!({
        "pose": pose(&d.pose),
        "velocity": vector(&d.velocity),
        "acceleration": vector(&d.acceleration),
    })
}

/// Kinematics, dynamics and the three laws' torques at each case.
fn arm_cases<const N: usize>(
    arm: &SerialArm<N>,
    cases: &[Case<N>],
    laws: &[(&str, Controller)],
    posture: Option<&Posture<N>>,
) -> Value {
    let out: Vec<Value> = cases
        .iter()
        .map(|c| {
            let mut torques = serde_json::Map::new();
            for (name, law) in laws {
                let tau = match posture {
                    None => law.torque(arm, &c.q, &c.qd, &c.desired),
                    Some(p) => law.torque_with_posture(arm, &c.q, &c.qd, &c.desired, p),
                };
                let v = tau.expect("the fixture's states are regular");
                torques.insert((*name).into(), vector(&v));
            }
            json!({
                "q": vector(&c.q),
                "qd": vector(&c.qd),
                "qdd": vector(&c.qdd),
                "desired": desired_json(&c.desired),
                "forward_kinematics": pose(&arm.forward_kinematics(&c.q)),
                "body_jacobian": matrix(&arm.body_jacobian(&c.q)),
                "body_jacobian_dot": matrix(&arm.body_jacobian_dot(&c.q, &c.qd)),
                "mass_matrix": matrix(&arm.mass_matrix(&c.q)),
                "coriolis_matrix": matrix(&arm.coriolis_matrix(&c.q, &c.qd)),
                "gravity": vector(&arm.gravity(&c.q)),
                "inverse_dynamics": vector(&arm.inverse_dynamics(&c.q, &c.qd, &c.qdd)),
                "torque": Value::Object(torques),
            })
        })
        .collect();
    json!(out)
}

/// One safe controller stepped through `cases` in order (the torque-rate
/// limit sees the previous step, the tank carries its content), with the
/// content carried after each step.
fn safe_sequence<const N: usize>(
    arm: &SerialArm<N>,
    mut safe: SafeController<N>,
    cases: &[Case<N>],
) -> Value {
    let steps: Vec<Value> = cases
        .iter()
        .map(|c| {
            let s = safe
                .step(arm, &c.q, &c.qd, &c.desired)
                .expect("finite states always step");
            json!({
                "q": vector(&c.q),
                "qd": vector(&c.qd),
                "desired": desired_json(&c.desired),
                "step": safe_step(&s),
                "tank_content_after": safe.tank_content(),
            })
        })
        .collect();
    json!(steps)
}

fn laws(k: f64, kd: f64) -> Vec<(&'static str, Controller)> {
    let k3 = Matrix3::identity() * k;
    let d = Matrix6::identity() * kd;
    vec![
        (
            "gic1",
            Controller::new(Potential::lie_group(k3, k3), d).unwrap(),
        ),
        (
            "gic2",
            Controller::new(Potential::lie_algebra(k3, k3), d).unwrap(),
        ),
        (
            "gic2_exact",
            Controller::new(Potential::lie_algebra_exact(k3, k3), d).unwrap(),
        ),
    ]
}

/// Random states near `centre` (± `spread` rad), targets `g exp(ξ)⁻¹`;
/// every other one moving.
fn random_cases<const N: usize>(
    arm: &SerialArm<N>,
    rng: &mut Rng,
    centre: &SVector<f64, N>,
    spread: f64,
    count: usize,
) -> Vec<Case<N>> {
    (0..count)
        .map(|i| {
            let q = centre + rng.vec::<N>(spread);
            let g = arm.forward_kinematics(&q) * se3::exp(&rng.vec::<6>(0.5)).inverse();
            let (velocity, acceleration) = if i % 2 == 0 {
                (Vector6::zeros(), Vector6::zeros())
            } else {
                (rng.vec::<6>(0.5), rng.vec::<6>(0.5))
            };
            Case {
                q,
                qd: rng.vec::<N>(1.0),
                qdd: rng.vec::<N>(2.0),
                desired: Desired {
                    pose: g,
                    velocity,
                    acceleration,
                    wrench: Default::default(),
                },
            }
        })
        .collect()
}

fn main() {
    let out = std::env::args().nth(1).unwrap_or_else(|| {
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/python/tests/data/rust_reference.json"
        )
        .into()
    });
    let mut rng = Rng(0x0005_eed0_f91c_2024);
    let pi = std::f64::consts::PI;

    // UR5e: the golden state of REFERENCE §3, the paper's start, random states.
    let ur5e = SerialArm::ur5e().with_armature(&Vector6::repeat(0.1));
    let q0 = Vector6::new(0.2, -0.5, 0.4, 0.6, -0.5, 0.2);
    let paper_target = {
        let g0 = ur5e.forward_kinematics(&q0);
        let n = gic::nalgebra::Vector3::new(1.0, 1.0, 1.0).normalize() * (pi - 0.01);
        Pose::new(
            gic::so3::exp(&n) * g0.rotation(),
            gic::nalgebra::Vector3::new(-0.5, 0.3, 0.5),
        )
    };
    let mut cases6 = vec![
        Case {
            q: Vector6::new(0.0, -pi / 2.0, pi / 2.0, 0.0, pi / 2.0, 0.0),
            qd: rng.vec::<6>(1.0),
            qdd: rng.vec::<6>(1.0),
            desired: Desired::at_rest(paper_target),
        },
        Case {
            q: q0,
            qd: Vector6::zeros(),
            qdd: Vector6::zeros(),
            desired: Desired::at_rest(paper_target),
        },
    ];
    cases6.extend(random_cases(&ur5e, &mut rng, &q0, 1.0, 8));
    let laws6 = laws(100.0, 50.0);

    // Safe steps: the paper's regulation, a moving target, the singular
    // wrist (q5 = 0), speeds past the limits.
    let mut safe_cases6 = random_cases(&ur5e, &mut rng, &q0, 0.3, 4);
    safe_cases6.push(Case {
        q: Vector6::new(0.2, -0.5, 0.4, 0.6, 0.0, 0.2),
        qd: Vector6::repeat(4.0),
        qdd: Vector6::zeros(),
        desired: Desired {
            pose: paper_target,
            velocity: rng.vec::<6>(0.5),
            acceleration: rng.vec::<6>(0.5),
            wrench: Default::default(),
        },
    });
    safe_cases6.push(Case {
        q: q0,
        qd: Vector6::zeros(),
        qdd: Vector6::zeros(),
        desired: Desired::at_rest(paper_target),
    });
    // The elbow 0.05 rad from the end of its range (π), moving towards it.
    safe_cases6.push(Case {
        q: Vector6::new(0.2, -0.5, pi - 0.05, 0.6, -0.5, 0.2),
        qd: Vector6::new(0.0, 0.0, 1.0, 0.0, 0.0, 0.0),
        qdd: Vector6::zeros(),
        desired: Desired::at_rest(paper_target),
    });
    let (gic1, gic2, gic2x) = (laws6[0].1, laws6[1].1, laws6[2].1);
    let limits6 = Limits::ur5e();
    let rate6 = limits6.with_torque_rate(Vector6::repeat(1000.0)).unwrap();
    // The options: a small tank, the rate limit from zero torque; the
    // published GIC-2 (whose wrench is not a gradient) drawing on the tank
    // near a moving target, three steps in a row, until the tank runs low
    // and the layer blends toward the passive law.
    let options6 = SafeController::new(gic2, rate6, 0.002, &ur5e)
        .unwrap()
        .with_tank_reserve(TANK_RESERVE)
        .unwrap()
        .with_initial_torque(InitialTorque::Zero);
    let mut options_cases6 = random_cases(&ur5e, &mut rng, &q0, 0.3, 2);
    let q_draw = Vector6::new(0.47, -0.82, 0.55, 0.26, -0.99, 1.07);
    for _ in 0..3 {
        options_cases6.push(Case {
            q: q_draw,
            qd: Vector6::new(-0.65, 0.01, -0.6, 0.0, -2.37, 1.13),
            qdd: Vector6::zeros(),
            desired: Desired {
                pose: ur5e.forward_kinematics(&q_draw)
                    * se3::exp(&Vector6::new(0.025, -0.002, -0.011, -0.036, 0.034, 0.013)),
                velocity: Vector6::new(1.23, 1.3, -0.95, -1.97, -0.83, -0.85),
                acceleration: Vector6::new(1.23, 1.3, -0.95, -1.97, -0.83, -0.85),
                wrench: Default::default(),
            },
        });
    }

    // Holding a pose (nominal, ungoverned steps), then a 10 cm / 30° target
    // jump the default tank cannot pay at once (a pending change: the
    // applied target short of the requested one).
    let q_hold = Vector6::new(0.2, -1.2, 1.4, -1.6, -1.4, 0.3);
    let g_hold = ur5e.forward_kinematics(&q_hold);
    let jumped = g_hold * se3::exp(&Vector6::new(0.1, 0.0, 0.0, 0.0, 0.0, pi / 6.0));
    let mut hold_cases6 = Vec::new();
    for (k, target) in [g_hold, g_hold, g_hold, g_hold, jumped, jumped, jumped]
        .into_iter()
        .enumerate()
    {
        hold_cases6.push(Case {
            q: q_hold,
            qd: Vector6::repeat(0.01 * k as f64),
            qdd: Vector6::zeros(),
            desired: Desired::at_rest(target),
        });
    }

    // Panda: 7 joints from URDF, near the ready pose, with a posture task.
    let xml = include_str!("../tests/data/panda.urdf");
    let panda = SerialArm::<7>::from_urdf(xml, "panda_link0", "panda_link8")
        .unwrap()
        .with_armature(&SVector::<f64, 7>::repeat(0.1));
    let ready = SVector::<f64, 7>::from([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]);
    let cases7 = random_cases(&panda, &mut rng, &ready, 0.5, 6);
    let posture = Posture::new(
        ready,
        SMatrix::<f64, 7, 7>::identity() * 10.0,
        SMatrix::<f64, 7, 7>::identity() * 2.0,
    )
    .unwrap();
    // The URDF's effort, velocity and position limits.
    let limits7 = Limits::from_arm(&panda).unwrap();
    let safe_cases7 = random_cases(&panda, &mut rng, &ready, 0.5, 4);
    // Franka's torque-rate limit, from a given torque (gravity at the ready pose
    // plus 5 N·m on every joint), with the posture task.
    let rate7 = limits7
        .with_torque_rate(SVector::<f64, 7>::repeat(1000.0))
        .unwrap();
    let given = panda.gravity(&ready).add_scalar(INITIAL_OFFSET);
    let options7 = SafeController::new(gic1, rate7, 0.001, &panda)
        .unwrap()
        .with_posture(posture)
        .with_initial_torque(InitialTorque::Given(given));

    let fixture = json!({
        "about": "Written by `cargo run --release --example python_fixture`; read by python/tests/test_bits.py.",
        "gains": {"k": 100.0, "kd": 50.0, "armature": 0.1},
        "ur5e": {
            "cases": arm_cases(&ur5e, &cases6, &laws6, None),
            "safe": {
                "gic1_500hz": safe_sequence(&ur5e, SafeController::new_unchecked(gic1, limits6, 0.002).unwrap(), &safe_cases6),
                "gic2_500hz_rate": safe_sequence(&ur5e, SafeController::new_unchecked(gic2, rate6, 0.002).unwrap(), &safe_cases6),
                "gic2_exact_1khz_arm": safe_sequence(&ur5e, SafeController::new(gic2x, limits6, 0.001, &ur5e).unwrap(), &safe_cases6),
                "gic2_500hz_arm_options": safe_sequence(&ur5e, options6, &options_cases6),
                "gic1_500hz_arm_hold_and_jump": safe_sequence(&ur5e, SafeController::new(gic1, limits6, 0.002, &ur5e).unwrap(), &hold_cases6),
            },
            "options": {"law": "gic2", "tank_reserve": TANK_RESERVE, "torque_rate": 1000.0, "initial_torque": "zero"},
        },
        "panda": {
            "base": "panda_link0",
            "tip": "panda_link8",
            "posture": {"q_n": vector(&ready), "k_n": 10.0, "d_n": 2.0},
            "cases": arm_cases(&panda, &cases7, &laws6, None),
            "cases_posture": arm_cases(&panda, &cases7, &laws6, Some(&posture)),
            "safe": {
                "gic1_1khz": safe_sequence(&panda, SafeController::new_unchecked(gic1, limits7, 0.001).unwrap(), &safe_cases7),
                "gic1_1khz_arm_options": safe_sequence(&panda, options7, &safe_cases7),
            },
            "options": {"law": "gic1", "torque_rate": 1000.0, "initial_torque": vector(&given), "posture": "the posture above"},
        },
    });
    let text = serde_json::to_string_pretty(&fixture).expect("JSON");
    std::fs::write(&out, text + "\n").unwrap_or_else(|e| panic!("writing {out}: {e}"));
    println!("wrote {out}");
}
