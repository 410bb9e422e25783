//! A 7-joint test arm (standard DH, KUKA-iiwa-like table): the redundant
//! law's tests on an arm built without the URDF loader (the Panda runs are
//! in `tests/sim_posture.rs`, `cli/tests/cli_robot.rs` and the benches).
//! Shared by `tests/control_nullspace.rs` and `tests/control_alloc.rs`;
//! depends only on `gic` and `nalgebra`.
#![allow(dead_code)]

use gic::robot::{DhLink, SerialArm};
use nalgebra::SVector;
use std::f64::consts::FRAC_PI_2;

/// `d = (0.34, 0, 0.4, 0, 0.4, 0, 0.126)` m, `a = 0`,
/// `α = (−π/2, π/2, π/2, −π/2, −π/2, π/2, 0)`, masses of an iiwa 7
/// (4, 4, 3, 2.7, 1.7, 1.8, 0.3 kg), centres of mass a few cm off the joint
/// axes, inertias of slender links, armature 0.1 kg·m² on every joint.
pub fn iiwa_like() -> SerialArm<7> {
    let d = [0.34, 0.0, 0.4, 0.0, 0.4, 0.0, 0.126];
    let alpha = [
        -FRAC_PI_2, FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2, 0.0,
    ];
    let mass = [4.0, 4.0, 3.0, 2.7, 1.7, 1.8, 0.3];
    let com = [
        [0.0, -0.03, 0.12],
        [0.0003, 0.059, 0.042],
        [0.0, 0.03, 0.13],
        [0.0, 0.067, 0.034],
        [0.0001, 0.021, 0.076],
        [0.0, 0.0006, 0.0004],
        [0.0, 0.0, 0.02],
    ];
    // (Ixx, Ixy, Ixz, Iyy, Iyz, Izz) about the COM, kg·m².
    let inertia = [
        [0.1, 0.0, 0.0, 0.09, 0.0, 0.02],
        [0.05, 0.0, 0.0, 0.018, 0.0, 0.044],
        [0.08, 0.0, 0.0, 0.075, 0.0, 0.01],
        [0.03, 0.0, 0.0, 0.01, 0.0, 0.029],
        [0.02, 0.0, 0.0, 0.018, 0.0, 0.005],
        [0.005, 0.0, 0.0, 0.0036, 0.0, 0.0047],
        [0.001, 0.0, 0.0, 0.001, 0.0, 0.001],
    ];
    let links =
        core::array::from_fn(|k| DhLink::new(0.0, d[k], alpha[k], mass[k], com[k], inertia[k]));
    SerialArm::<7>::new(links)
        .expect("valid table")
        .with_armature(&SVector::<f64, 7>::repeat(0.1))
}

/// A joint configuration well inside the workspace, away from singularities.
pub fn q_home() -> SVector<f64, 7> {
    SVector::<f64, 7>::from([0.1, 0.6, -0.2, -1.4, 0.3, 0.9, 0.2])
}
