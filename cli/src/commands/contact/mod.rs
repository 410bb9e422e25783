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
//! [`setup::WALL_STIFFNESS`], damping [`setup::WALL_DAMPING`].

use crate::args::{ContactCase, ContactOpts};
use crate::arm_source::{self, Arm, ForArm};
use crate::failure::Failure;
use crate::outdir::Staging;
use std::time::Instant;

pub mod cases;
pub mod scenes;
pub mod setup;
#[cfg(test)]
mod tests;
pub mod wall_case;

use cases::Case;
use setup::{ur5e, ur5e_setup, Setup, OTHER_PERIOD};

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
