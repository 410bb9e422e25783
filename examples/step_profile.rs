//! A load-independent cost figure for the control step and its pieces:
//! `cargo build --release --example step_profile`, then
//!
//! ```text
//! valgrind --tool=callgrind --toggle-collect='*step_profile::measured*' \
//!     target/release/examples/step_profile gic1 10000
//! ```
//!
//! counts the instructions of `10000` calls of the named piece (inputs
//! cycle through a pool of 256 random states, as in the benches); divide
//! the collected `Ir` by the count. A third argument `near_identity` or
//! `near_pi` draws the pose errors with rotation angle in `[1e−9, 1e−4)` or
//! `[π − 1e−3, π − 1e−7)` instead. Pieces: `gic1`, `gic2`, `gic2_exact`,
//! `lyapunov`, `f_g1`, `f_g2`, `f_g2_exact`, `rnea`, `inverse_dynamics_ref`, `fk_and_body_jacobian`,
//! `kinematics_and_derivative`, `mass_matrix`, `coriolis_matrix`, `gravity`,
//! `fk`, `body_jacobian`, and the safety layer's `safe_gic1`, `safe_gic2`,
//! `safe_gic2_exact` (`SafeController::evaluate`, `Limits::ur5e()`, 1 ms),
//! `ur5e_urdf_gic1` (the GIC-1 step of the UR5e loaded from
//! `tests/data/ur5e_dh.urdf`, on the generic path) and `panda_gic1` (the
//! GIC-1 step of the Panda from `tests/data/panda.urdf`, base `panda_link0`
//! to `panda_link8`, 0.1 kg·m² armature, on its own pool of 7-joint states).

use std::f64::consts::PI;
use std::hint::black_box;

use gic::control::{
    f_g1, f_g2, f_g2_exact, Controller, Desired, Limits, Potential, SafeController,
};
use gic::nalgebra::{Matrix3, Matrix6, SVector, Vector3, Vector6};
use gic::robot::SerialArm;
use gic::se3::{self, Pose};

const POOL: usize = 256;

struct State {
    q: Vector6<f64>,
    qd: Vector6<f64>,
    qdd: Vector6<f64>,
    g: Pose,
    desired: Desired,
}

fn pool(arm: &SerialArm<6>, angle: Option<(f64, f64)>) -> Vec<State> {
    // SplitMix64, uniform in [−r, r).
    let mut x = 0x5eed_u64;
    let mut next = |r: f64| {
        x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = x;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        r * ((z >> 11) as f64 / (1u64 << 52) as f64 - 1.0)
    };
    let mut out = Vec::with_capacity(POOL);
    while out.len() < POOL {
        let q = Vector6::from_fn(|_, _| next(3.0));
        if q[4].abs() < 0.2 || q[2].abs() < 0.2 {
            continue;
        }
        let mut err = Vector6::from_fn(|_, _| next(0.5));
        if let Some((lo, hi)) = angle {
            let axis = Vector3::new(next(1.0), next(1.0), next(1.0)).normalize();
            let theta = lo + (hi - lo) * 0.5 * (next(1.0) + 1.0);
            err.fixed_rows_mut::<3>(3).copy_from(&(axis * theta));
        }
        let g = arm.forward_kinematics(&q);
        out.push(State {
            g,
            q,
            qd: Vector6::from_fn(|_, _| next(1.0)),
            qdd: Vector6::from_fn(|_, _| next(2.0)),
            desired: Desired {
                // g_de = g_d⁻¹ g = exp(ξ).
                pose: g * se3::exp(&err).inverse(),
                velocity: Vector6::from_fn(|_, _| next(0.5)),
                acceleration: Vector6::from_fn(|_, _| next(0.5)),
                wrench: Default::default(),
            },
        });
    }
    out
}

/// A 7-joint state of the Panda pool.
struct State7 {
    q: SVector<f64, 7>,
    qd: SVector<f64, 7>,
    desired: Desired,
}

/// 256 Panda states around the ready pose (`±0.5` rad), desired poses
/// within `exp(±0.5)` of the flange, random desired twists.
fn pool7(arm: &SerialArm<7>) -> Vec<State7> {
    let mut x = 0x7eed_u64;
    let mut next = |r: f64| {
        x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = x;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        r * ((z >> 11) as f64 / (1u64 << 52) as f64 - 1.0)
    };
    let ready = SVector::<f64, 7>::from([
        0.0,
        -PI / 4.0,
        0.0,
        -3.0 * PI / 4.0,
        0.0,
        PI / 2.0,
        PI / 4.0,
    ]);
    (0..POOL)
        .map(|_| {
            let q = ready + SVector::<f64, 7>::from_fn(|_, _| next(0.5));
            let err = Vector6::from_fn(|_, _| next(0.5));
            State7 {
                q,
                qd: SVector::<f64, 7>::from_fn(|_, _| next(1.0)),
                desired: Desired {
                    pose: arm.forward_kinematics(&q) * se3::exp(&err).inverse(),
                    velocity: Vector6::from_fn(|_, _| next(0.5)),
                    acceleration: Vector6::from_fn(|_, _| next(0.5)),
                    wrench: Default::default(),
                },
            }
        })
        .collect()
}

/// The measured region for the Panda pool.
#[inline(never)]
fn measured7(f: &dyn Fn(&State7) -> f64, states: &[State7], n: usize) -> f64 {
    let mut acc = 0.0;
    for i in 0..n {
        acc += f(black_box(&states[i % POOL]));
    }
    acc
}

/// The measured region: callgrind collects inside this function only.
#[inline(never)]
fn measured(f: &dyn Fn(&State) -> f64, states: &[State], n: usize) -> f64 {
    let mut acc = 0.0;
    for i in 0..n {
        acc += f(black_box(&states[i % POOL]));
    }
    acc
}

fn main() {
    let mut args = std::env::args().skip(1);
    let what = args.next().unwrap_or_else(|| "gic1".into());
    let n: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(10_000);
    let angle = match args.next().as_deref() {
        None => None,
        Some("near_identity") => Some((1e-9, 1e-4)),
        Some("near_pi") => Some((PI - 1e-3, PI - 1e-7)),
        Some(other) => {
            eprintln!("unknown pool {other}");
            std::process::exit(2);
        }
    };
    let arm = SerialArm::ur5e();
    let states = pool(&arm, angle);
    let k = Matrix3::identity() * 100.0;
    let kd = Matrix6::identity() * 50.0;
    let k6 = Matrix6::identity() * 100.0;
    let make = |p| Controller::new(p, kd).expect("valid gains");
    let gic1 = make(Potential::lie_group(k, k));
    let gic2 = make(Potential::lie_algebra(k, k));
    let gic2x = make(Potential::lie_algebra_exact(k, k));
    let torque = |c: &Controller, s: &State| {
        c.torque(&arm, &s.q, &s.qd, &s.desired)
            .map_or(f64::NAN, |t| t[0])
    };
    let safe = |c: Controller| {
        SafeController::new_unchecked(c, Limits::ur5e(), 1e-3).expect("valid limits")
    };
    let (safe1, safe2, safe2x) = (safe(gic1), safe(gic2), safe(gic2x));
    let safe_torque = |c: &SafeController, s: &State| {
        c.evaluate(&arm, &s.q, &s.qd, &s.desired, None, None)
            .map_or(f64::NAN, |t| t.tau[0])
    };
    if what == "panda_gic1" {
        let panda = SerialArm::<7>::from_urdf(
            include_str!("../tests/data/panda.urdf"),
            "panda_link0",
            "panda_link8",
        )
        .expect("the committed Panda URDF loads")
        .with_armature(&SVector::<f64, 7>::repeat(0.1));
        let states7 = pool7(&panda);
        let f = |s: &State7| {
            gic1.torque(&panda, &s.q, &s.qd, &s.desired)
                .map_or(f64::NAN, |t| t[0])
        };
        println!("{what} x{n}: checksum {}", measured7(&f, &states7, n));
        return;
    }
    let urdf_arm =
        SerialArm::<6>::from_urdf(include_str!("../tests/data/ur5e_dh.urdf"), "base", "flange")
            .expect("the committed UR5e URDF loads");
    let f: Box<dyn Fn(&State) -> f64> = match what.as_str() {
        "ur5e_urdf_gic1" => Box::new(|s| {
            gic1.torque(&urdf_arm, &s.q, &s.qd, &s.desired)
                .map_or(f64::NAN, |t| t[0])
        }),
        "safe_gic1" => Box::new(|s| safe_torque(&safe1, s)),
        "safe_gic2" => Box::new(|s| safe_torque(&safe2, s)),
        "safe_gic2_exact" => Box::new(|s| safe_torque(&safe2x, s)),
        "gic1" => Box::new(|s| torque(&gic1, s)),
        "gic2" => Box::new(|s| torque(&gic2, s)),
        "gic2_exact" => Box::new(|s| torque(&gic2x, s)),
        "lyapunov" => Box::new(|s| {
            gic1.lyapunov(&arm, &s.q, &s.qd, &s.desired)
                .unwrap_or(f64::NAN)
        }),
        "f_g1" => Box::new(|s| f_g1(&s.g, &s.desired.pose, &k, &k)[0]),
        "f_g2" => Box::new(|s| f_g2(&s.g, &s.desired.pose, &k6)[0]),
        "f_g2_exact" => Box::new(|s| f_g2_exact(&s.g, &s.desired.pose, &k6)[0]),
        "rnea" => Box::new(|s| arm.inverse_dynamics(&s.q, &s.qd, &s.qdd)[0]),
        "inverse_dynamics_ref" => {
            Box::new(|s| arm.inverse_dynamics_ref(&s.q, &s.qd, &s.qd, &s.qdd)[0])
        }
        "fk_and_body_jacobian" => Box::new(|s| arm.kinematics(&s.q).1[(0, 1)]),
        "kinematics_and_derivative" => {
            Box::new(|s| arm.kinematics_and_derivative(&s.q, &s.qd).2[(0, 1)])
        }
        "mass_matrix" => Box::new(|s| arm.mass_matrix(&s.q)[(0, 1)]),
        "coriolis_matrix" => Box::new(|s| arm.coriolis_matrix(&s.q, &s.qd)[(0, 1)]),
        "gravity" => Box::new(|s| arm.gravity(&s.q)[1]),
        "fk" => Box::new(|s| arm.forward_kinematics(&s.q).translation().x),
        "body_jacobian" => Box::new(|s| arm.body_jacobian(&s.q)[(0, 1)]),
        other => {
            eprintln!("unknown piece {other}");
            std::process::exit(2);
        }
    };
    println!("{what} x{n}: checksum {}", measured(&*f, &states, n));
}
