//! What `gic contact`'s cases share: the periods, the wall of the wall
//! and obstacle cases (see the [module docs](super)), the default arm and
//! how an arm's safe runs are set up.

use super::scenes;
use crate::args::Model;
use crate::arm_source::Arm;
use crate::runs;
use gic::control::Limits;
use gic::nalgebra::SVector;
use gic::robot::SerialArm;
use gic::sim::{paper, Wall};

/// Control period of the safe runs on the UR5e [s] (500 Hz).
pub const PERIOD: f64 = 0.002;
/// Control period of the safe runs on any other arm [s] (1 kHz, libfranka's rate).
pub const OTHER_PERIOD: f64 = 0.001;
/// Distance from the start position to the wall's plane, toward the target [m].
pub const WALL_OFFSET: f64 = 0.03;
/// Wall stiffness [N/m].
pub const WALL_STIFFNESS: f64 = 1e5;
/// Wall damping [N·s/m].
pub const WALL_DAMPING: f64 = 200.0;
/// Simulated time of every run [s].
pub const DURATION: f64 = paper::DURATION;
/// Recording period of the companion runs [s].
pub const COMPANION_SAMPLE_PERIOD: f64 = PERIOD;
/// Tolerance of the companion runs (rtol = atol).
pub const COMPANION_TOL: f64 = 1e-11;
/// Model of the default run.
pub const MODEL: Model = Model::Ur5e;

/// The default arm: the `ur5e` model with REFERENCE §5's case.
pub fn ur5e() -> Arm<6> {
    Arm {
        name: MODEL.name().into(),
        origin: format!(
            "official UR5e link table + {} kg·m² armature per joint",
            runs::ARMATURE
        ),
        arm: runs::arm(MODEL),
        case: paper::ur5e_case(),
    }
}

/// How the safe runs of an arm are set up.
#[derive(Debug, Clone, Copy)]
pub struct Setup<const N: usize> {
    /// The limits the safety layer enforces.
    pub limits: Limits<N>,
    /// Control period [s].
    pub period: f64,
    /// How the limits and the layer are described in the header.
    pub limits_name: &'static str,
    /// Start of the slide cases (rad), at rest.
    pub slide_q0: SVector<f64, N>,
}

/// The UR5e's setup: `Limits::ur5e()`, 500 Hz.
pub fn ur5e_setup() -> Setup<6> {
    Setup {
        limits: Limits::ur5e(),
        period: PERIOD,
        limits_name: "Limits::ur5e()",
        slide_q0: SVector::from(scenes::UR5E_SLIDE_Q0),
    }
}

/// The wall of the scenario for `arm` from `case` (see the module docs).
pub fn wall<const N: usize>(arm: &SerialArm<N>, case: &paper::Case<N>) -> Result<Wall, String> {
    let p0 = *arm.forward_kinematics(&case.q0).translation();
    let pd = case.target_position;
    let u = (pd - p0).normalize();
    Wall::new(p0 + u * WALL_OFFSET, -u, WALL_STIFFNESS, WALL_DAMPING).map_err(|e| e.to_string())
}
