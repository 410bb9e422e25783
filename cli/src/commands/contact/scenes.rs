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

use gic::control::Desired;
use gic::lie::se3::Pose;
use gic::nalgebra::{SVector, Vector3, Vector6};
use gic::robot::SerialArm;
use gic::sim::{Trajectory, Wall};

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

/// `(s, ṡ, s̈)` of the cubic blend `3τ² − 2τ³` over `[a, b]`.
fn blend(t: f64, a: f64, b: f64) -> (f64, f64, f64) {
    let d = b - a;
    let tau = ((t - a) / d).clamp(0.0, 1.0);
    if t <= a || t >= b {
        return (tau, 0.0, 0.0);
    }
    (
        3.0 * tau * tau - 2.0 * tau.powi(3),
        (6.0 * tau - 6.0 * tau * tau) / d,
        (6.0 - 12.0 * tau) / (d * d),
    )
}

/// The slide's target (see the module docs).
#[derive(Debug, Clone, Copy)]
pub struct Slide {
    /// Start pose (the controlled frame at `q0`).
    pub start: Pose,
    /// Unit direction of the slide (base frame, in the table's plane).
    pub direction: Vector3<f64>,
    /// Depth of the target behind the table's surface [m].
    pub depth: f64,
    /// Feed-forward force into the table [N].
    pub press: f64,
}

impl Slide {
    /// From the controlled frame at `q0`: `depth` m behind the surface and
    /// `press` N of `F_ff`.
    pub fn new<const N: usize>(
        arm: &SerialArm<N>,
        q0: &SVector<f64, N>,
        depth: f64,
        press: f64,
    ) -> Self {
        let start = arm.forward_kinematics(q0);
        Self {
            direction: slide_direction(start.translation()),
            start,
            depth,
            press,
        }
    }
}

impl Trajectory for Slide {
    fn desired(&self, t: f64) -> Desired {
        let (sz, vz, az) = blend(t, 0.0, SLIDE_DESCENT);
        let (sx, vx, ax) = blend(t, SLIDE_DESCENT, SLIDE_END);
        let down = SLIDE_GAP + self.depth;
        let (l, u, z) = (SLIDE_LENGTH, self.direction, Vector3::z());
        let p = self.start.translation() + u * (l * sx) - z * (down * sz);
        let rt = self.start.rotation().inverse();
        let v = rt * (u * (l * vx) - z * (down * vz));
        let a = rt * (u * (l * ax) - z * (down * az));
        let pose = Pose::new(*self.start.rotation(), p);
        let mut wrench = Vector6::zeros();
        wrench
            .fixed_rows_mut::<3>(0)
            .copy_from(&(rt * (-z * (self.press * sz))));
        if v == Vector3::zeros() && a == Vector3::zeros() {
            return Desired::at_rest(pose).with_wrench(wrench);
        }
        let mut vel = Vector6::zeros();
        vel.fixed_rows_mut::<3>(0).copy_from(&v);
        let mut acc = Vector6::zeros();
        acc.fixed_rows_mut::<3>(0).copy_from(&a);
        Desired::moving(pose, vel, acc).with_wrench(wrench)
    }
}
