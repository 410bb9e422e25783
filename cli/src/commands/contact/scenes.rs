//! The scenes of `gic contact`'s slide and obstacle cases (issue 24,
//! item 5), on any arm.
//!
//! - **slide**: a horizontal table (base normal `+z`) [`SLIDE_GAP`] below
//!   the controlled frame's start, [`TABLE_STIFFNESS`], [`TABLE_DAMPING`],
//!   Coulomb friction [`TABLE_FRICTION`] smoothed over
//!   [`Wall::DEFAULT_SLIP_SPEED`]. The target goes down onto the table over
//!   `[0, SLIDE_DESCENT)` s, then [`SLIDE_LENGTH`] along the table by
//!   [`SLIDE_END`] (cubic blends, zero end velocities), the start's
//!   rotation throughout, held to [`SLIDE_DURATION`]. Pressing
//!   [`PRESS`] N two ways: the target [`PRESS`]`/K_p` = 10 cm behind the
//!   surface (the paper's `K_p = 100 N/m`), or on the surface with the
//!   feed-forward wrench `F_ff` of [`PRESS`] N into it, blended in with the
//!   descent (as `tests/sim_contact.rs`).
//! - **obstacle**: the wall of the wall case (the regulation target 30 mm
//!   past a 1e5 N/m plane) for [`OBSTACLE_DURATION`] s: the arm runs into
//!   it and the target stays behind it.

use gic::nalgebra::{SVector, Vector3};
use gic::robot::SerialArm;
use gic::sim::{PressAndSlide, Wall};

/// Gap between the controlled frame's start and the table [m].
pub const SLIDE_GAP: f64 = 0.01;
/// Length of the slide along the table [m].
pub const SLIDE_LENGTH: f64 = 0.2;
/// End of the descent onto the table [s].
pub const SLIDE_DESCENT: f64 = 1.0;
/// End of the slide [s]; the target is held from here on.
pub const SLIDE_END: f64 = 3.0;
/// Simulated time of a slide run [s].
pub const SLIDE_DURATION: f64 = 4.0;
/// Simulated time of an obstacle run [s].
pub const OBSTACLE_DURATION: f64 = 4.0;
/// The normal force the slide asks for [N].
pub const PRESS: f64 = 10.0;
/// The paper's translational stiffness `K_p` [N/m], which sets the depth
/// of the target without `F_ff`.
pub const PAPER_K_P: f64 = 100.0;
/// Table stiffness [N/m].
pub const TABLE_STIFFNESS: f64 = 1e5;
/// Table damping [N·s/m].
pub const TABLE_DAMPING: f64 = 200.0;
/// Table friction coefficient.
pub const TABLE_FRICTION: f64 = 0.3;
/// The UR5e's slide start: the tool pointing down, 0.5 m out
/// (`tests/contact_common`) [rad].
pub const UR5E_SLIDE_Q0: [f64; 6] = [
    0.0,
    -1.9,
    1.9,
    -core::f64::consts::FRAC_PI_2,
    -core::f64::consts::FRAC_PI_2,
    0.0,
];

/// The table below the controlled frame at `q0`.
pub fn table<const N: usize>(arm: &SerialArm<N>, q0: &SVector<f64, N>) -> Result<Wall, String> {
    let p0 = *arm.forward_kinematics(q0).translation();
    Wall::new(
        p0 - Vector3::z() * SLIDE_GAP,
        Vector3::z(),
        TABLE_STIFFNESS,
        TABLE_DAMPING,
    )
    .and_then(|w| w.with_friction(TABLE_FRICTION, Wall::DEFAULT_SLIP_SPEED))
    .map_err(|e| e.to_string())
}

/// The slide's direction from the start `p0` (base frame): horizontal,
/// toward the base's vertical axis (inside the workspace), base `+x` if the
/// start is on that axis.
pub fn slide_direction(p0: &Vector3<f64>) -> Vector3<f64> {
    let h = Vector3::new(-p0.x, -p0.y, 0.0);
    if h.norm() > 1e-6 {
        h.normalize()
    } else {
        Vector3::x()
    }
}

/// The slide's target (see the module docs) from the controlled frame at
/// `q0`: `depth` m behind the surface and `press` N of `F_ff`, toward
/// [`slide_direction`].
pub fn slide<const N: usize>(
    arm: &SerialArm<N>,
    q0: &SVector<f64, N>,
    depth: f64,
    press: f64,
) -> Result<PressAndSlide, String> {
    let start = arm.forward_kinematics(q0);
    PressAndSlide::new(
        start,
        -Vector3::z() * (SLIDE_GAP + depth),
        slide_direction(start.translation()) * SLIDE_LENGTH,
        -Vector3::z() * press,
        SLIDE_DESCENT,
        SLIDE_END,
    )
    .map_err(|e| e.to_string())
}
