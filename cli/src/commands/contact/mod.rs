//! `gic contact`: contact on the UR5e (default), the Panda (`--robot
//! panda`) or a URDF arm (`--urdf`), through [`arm_source::dispatch`]: the
//! command is generic in the joint count. Three cases (`--case`, default
//! all):
//! - **wall** ([`wall_case`], issue 13 item 4): the tool pushed into a
//!   stiff wall, safe at the control rate and plain with continuous control
//!   for the port identity; `contact.json`.
//! - **slide** and **obstacle** ([`cases`], [`scenes`], issue 24 item 5):
//!   20 cm along a frictional table pressing 10 N (the target behind the
//!   surface, or on it with the feed-forward wrench), and the wall of the
//!   wall case in the way of the regulation case; plain, clip and safe runs
//!   under a zero-order hold; `contact_cases.json`.
//!
//! Every case writes its table into `contact.md` (also printed).
//!
//! The wall's geometry: the paper's regulation case (target position and
//! the rotation error π − 0.01, from `q0` at rest) with a wall in the way.
//! With `p₀` the start position of the controlled frame and `p_d` the
//! regulation target, the wall's plane passes through `p₀ + WALL_OFFSET·u`,
//! `u = (p_d − p₀)/‖p_d − p₀‖`, with its normal `−u` (free space on the
//! start's side): the target lies behind the wall, so the position error
//! drives the tool into it and keeps it pressed there. Stiffness
//! [`WALL_STIFFNESS`], damping [`WALL_DAMPING`].

use crate::args::{ContactCase, ContactOpts, Model};
use crate::arm_source::{self, Arm, ForArm};
use crate::failure::Failure;
use crate::outdir::Staging;
use crate::runs;
use gic::control::Limits;
use gic::nalgebra::SVector;
use gic::robot::SerialArm;
use gic::sim::{paper, Wall};
use std::time::Instant;

pub mod cases;
pub mod scenes;
#[cfg(test)]
mod tests;
pub mod wall_case;

use cases::Case;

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

/// Runs the scenario on the arm the command line names; returns the
/// report. Exits non-zero after writing every output if a run failed.
pub fn run(opts: &ContactOpts) -> Result<String, Failure> {
    match arm_source::source(&opts.arm)? {
        None => run_on(&ur5e(), &ur5e_setup(), &opts.out.out, opts.case),
        Some(src) => arm_source::dispatch(&src, OnArm(opts))?,
    }
}

/// `gic contact` as a command generic in the joint count: the URDF's
/// limits, 1 kHz, outputs in `DIR/<robot>`.
struct OnArm<'a>(&'a ContactOpts);

impl ForArm for OnArm<'_> {
    type Output = Result<String, Failure>;
    fn run<const N: usize>(self, robot: &Arm<N>) -> Self::Output {
        let limits = arm_source::urdf_limits(robot).map_err(Failure::Usage)?;
        let setup = Setup {
            limits,
            period: OTHER_PERIOD,
            limits_name: "the URDF's <limit effort velocity>",
            slide_q0: robot.case.q0,
        };
        run_on(
            robot,
            &setup,
            &self.0.out.out.join(&robot.name),
            self.0.case,
        )
    }
}

/// The chosen cases on `robot` with `setup`, outputs in `out_dir`.
pub fn run_on<const N: usize>(
    robot: &Arm<N>,
    setup: &Setup<N>,
    out_dir: &std::path::Path,
    which: ContactCase,
) -> Result<String, Failure> {
    let start = Instant::now();
    let mut out = Staging::new(out_dir).map_err(Failure::Usage)?;
    let mut md = String::new();
    let mut failed = Vec::new();
    let mut total = 0;
    if matches!(which, ContactCase::All | ContactCase::Wall) {
        let (text, fails, runs) = wall_case::run(robot, setup, &mut out)?;
        md.push_str(&text);
        failed.extend(fails);
        total += runs;
    }
    let cases: &[Case] = match which {
        ContactCase::All => &Case::ALL,
        ContactCase::Wall => &[],
        ContactCase::Slide => &[Case::Slide, Case::SlideFf],
        ContactCase::Obstacle => &[Case::Obstacle],
    };
    if !cases.is_empty() {
        let (text, fails, runs) = cases::run(robot, setup, &mut out, cases)?;
        if !md.is_empty() {
            md.push('\n');
        }
        md.push_str(&text);
        failed.extend(fails);
        total += runs;
    }
    crate::outdir::write(&mut out, "contact.md", md.as_bytes())?;
    let files = out.commit().map_err(Failure::Io)?;
    println!(
        "wrote {} files to {} in {:.1} s",
        files.len(),
        out_dir.display(),
        start.elapsed().as_secs_f64()
    );
    crate::failure::check_runs(md, failed, total, out_dir)
}
