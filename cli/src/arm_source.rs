//! Where a command finds an arm other than the UR5e: the Franka Panda
//! (`--robot panda`, the example-robot-data URDF embedded in the binary) or
//! a URDF file (`--urdf FILE --base LINK --tip LINK`), with the paper's two
//! cases on it ([`paper::Case`]); and the one place that turns that choice
//! into a 6- or 7-joint arm and runs a command generic in the joint count
//! ([`dispatch`], [`ForArm`]). `reproduce`, `contact` and `simulate` go
//! through it; this module uses none of them.
//!
//! - **Chain.** `SerialArm::<N>::from_urdf(xml, base, tip)` with `N` the
//!   number of moving joints between the two links
//!   (`gic::robot::moving_joint_count`): 6 or 7, anything else is a usage
//!   error naming the count.
//! - **Armature.** [`runs::ARMATURE`] = 0.1 kg·m² on every joint, as the
//!   UR5e closed-loop model (URDFs carry none; without it the paper's
//!   K_d = 50 I at a 1 ms hold is beyond the sampled loop's limit for light
//!   wrist links, see `gic sensitivity`).
//! - **Start.** `--q0` (one value per joint; required with `--urdf`); for
//!   the Panda [`PANDA_START`] = (0, −π/4, 0, −3π/4, −0.5, π/2, π/4) rad,
//!   the ready pose [`PANDA_READY`] with joint 5 at −0.5 rad, from which
//!   every case stays inside the joint ranges.
//! - **Target.** Position `--target-position`, default
//!   `FK(q0).p + ` [`TARGET_OFFSET`] = (0.1, 0.2, −0.1) m; rotation
//!   `Rot((1,1,1)/√3, π − 0.01) · R0`, as on the UR5e.

use super::args::{ArmArgs, ReproduceOpts, Robot};
use super::runs;
use crate::failure::Failure;
use gic::control::{Limits, Posture, DEFAULT_NULL_SPACE_DAMPING};
use gic::nalgebra::{SMatrix, SVector, Vector3};
use gic::robot::SerialArm;
use gic::sim::paper;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

/// The Panda's chain: from this link …
pub const PANDA_BASE: &str = "panda_link0";
/// … to this one (the flange; the hand and fingers hang below it and are
/// lumped into it by the loader).
pub const PANDA_TIP: &str = "panda_link8";
/// The Panda's "ready" pose (rad).
pub const PANDA_READY: [f64; 7] = [
    0.0,
    -FRAC_PI_4,
    0.0,
    -3.0 * FRAC_PI_4,
    0.0,
    FRAC_PI_2,
    FRAC_PI_4,
];
/// The start of the Panda's cases (rad): the ready pose with joint 5
/// at −0.5 rad. From the ready pose itself the README offset's π − 0.01
/// target drives joint 6 onto its lower range (−0.0175 rad); from here the
/// plain law reaches the offset's targets rotated by 1.0, 2.0 and π − 0.01
/// rad 0.3 rad inside every range (a search over 54 starts near the ready
/// pose, `proofs-notes/safety.md` §11).
pub const PANDA_START: [f64; 7] = {
    let mut q = PANDA_READY;
    q[4] = -0.5;
    q
};
/// Default target position: the start's flange position plus this (m,
/// base frame). Chosen on the Panda from its ready pose among eleven
/// offsets of 0.1–0.2 m so that all six runs (two cases × three laws) are
/// within 1 mm and 0.01 rad by 5 s; the first candidate, (0.1, 0.2, 0.1),
/// ends near a singular configuration (smallest singular value of `J_b`
/// 0.006–0.1) and needs about 10 s (`proofs-notes/sim.md` §11).
pub const TARGET_OFFSET: [f64; 3] = [0.1, 0.2, -0.1];

/// Where the arm comes from, read from the command line.
#[derive(Debug, Clone, PartialEq)]
pub struct Source {
    /// Name of the robot in the outputs (model column, file names, folder).
    pub name: String,
    /// Description for the header (`example-robot-data panda.urdf`, the path).
    pub origin: String,
    /// The URDF text.
    pub xml: String,
    /// Base link.
    pub base: String,
    /// Tip link.
    pub tip: String,
    /// `--q0`, if given.
    pub q0: Option<Vec<f64>>,
    /// `--target-position`, if given.
    pub target: Option<[f64; 3]>,
    /// Whether the default start is the Panda's [`PANDA_START`].
    pub panda: bool,
    /// Whether the command needs the case's start (`--q0`): false for a
    /// scenario file, which gives its own (the case's start is then zero).
    pub needs_start: bool,
}

/// An arm with its paper case, ready to run.
#[derive(Debug, Clone)]
pub struct Arm<const N: usize> {
    /// Name in the outputs.
    pub name: String,
    /// Description for the header.
    pub origin: String,
    /// The model the controller uses and the plant integrates.
    pub arm: SerialArm<N>,
    /// Start and target.
    pub case: paper::Case<N>,
}

/// An arm of 6 or 7 joints.
#[derive(Debug, Clone)]
pub enum Loaded {
    /// Six joints.
    Six(Box<Arm<6>>),
    /// Seven joints (redundant: the law's null space is damped).
    Seven(Box<Arm<7>>),
}

/// `[A-Za-z0-9_-]` of a file stem, else `urdf`.
fn robot_name(path: &std::path::Path) -> String {
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("");
    let clean: String = stem
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if clean.is_empty() {
        "urdf".into()
    } else {
        clean
    }
}

/// The arm the command line asks for: `None` for the UR5e (the default).
///
/// # Errors
/// [`Failure::Usage`] for `--q0` / `--target-position` with the UR5e, or an
/// unreadable URDF file.
pub fn source(opts: &ArmArgs) -> Result<Option<Source>, Failure> {
    let q0 = opts.q0.as_ref().map(|l| l.0.clone());
    let target = opts.target_position.map(|p| p.0);
    if let Some(path) = &opts.urdf {
        return Ok(Some(Source::urdf_file(
            path,
            opts.base.as_deref().unwrap_or_default(),
            opts.tip.as_deref().unwrap_or_default(),
            q0,
            target,
        )?));
    }
    match opts.robot.unwrap_or(Robot::Ur5e) {
        Robot::Ur5e => {
            if q0.is_some() || target.is_some() {
                return Err(Failure::Usage(
                    "--q0 and --target-position apply to --robot panda and --urdf (the UR5e runs REFERENCE §5's start and target)".into(),
                ));
            }
            Ok(None)
        }
        Robot::Panda => Ok(Some(Source::panda(q0, target))),
    }
}

impl Source {
    /// The embedded Panda, from `q0` (default [`PANDA_START`]) to `target`.
    pub fn panda(q0: Option<Vec<f64>>, target: Option<[f64; 3]>) -> Source {
        Source {
            name: "panda".into(),
            origin: format!("example-robot-data panda.urdf, {PANDA_BASE} to {PANDA_TIP}"),
            xml: PANDA_URDF.to_string(),
            base: PANDA_BASE.into(),
            tip: PANDA_TIP.into(),
            q0,
            target,
            panda: true,
            needs_start: true,
        }
    }

    /// The chain `base` → `tip` of the URDF file at `path`, named after
    /// the file's stem.
    ///
    /// # Errors
    /// [`Failure::Usage`] naming the file if it cannot be read.
    pub fn urdf_file(
        path: &std::path::Path,
        base: &str,
        tip: &str,
        q0: Option<Vec<f64>>,
        target: Option<[f64; 3]>,
    ) -> Result<Source, Failure> {
        let xml = std::fs::read_to_string(path)
            .map_err(|e| Failure::Usage(format!("cannot read URDF {}: {e}", path.display())))?;
        Ok(Source {
            name: robot_name(path),
            origin: format!("{}", path.display()),
            xml,
            base: base.into(),
            tip: tip.into(),
            q0,
            target,
            panda: false,
            needs_start: true,
        })
    }
}

/// A command generic in the joint count: [`dispatch`] loads the arm and
/// calls [`ForArm::run`] with `N = 6` or `N = 7`.
pub trait ForArm {
    /// What the command returns.
    type Output;
    /// Runs the command on `arm`.
    fn run<const N: usize>(self, arm: &Arm<N>) -> Self::Output;
}

/// The one place where a `--robot` / `--urdf` choice (or a scenario's
/// robot) becomes an arm of a known size: loads `src` and runs `command`
/// on it.
///
/// # Errors
/// [`Failure::Usage`] as [`load`].
pub fn dispatch<C: ForArm>(src: &Source, command: C) -> Result<C::Output, Failure> {
    Ok(match load(src)? {
        Loaded::Six(arm) => command.run(arm.as_ref()),
        Loaded::Seven(arm) => command.run(arm.as_ref()),
    })
}

/// The safety layer's limits of an arm loaded from URDF: torque from each
/// joint's `effort`, speed from its `velocity`.
///
/// # Errors
/// A message naming the first joint without a finite, positive effort or
/// velocity (or a file without `<limit>` tags).
pub fn urdf_limits<const N: usize>(arm: &Arm<N>) -> Result<Limits<N>, String> {
    let (lower, upper, velocity, effort) = arm.arm.limit_arrays().ok_or_else(|| {
        format!(
            "{}: the chain's joints carry no <limit effort velocity>, which the safety layer needs",
            arm.origin
        )
    })?;
    // With the joint ranges (a continuous joint's are ±∞).
    Limits::new(SVector::from(effort), SVector::from(velocity))
        .and_then(|l| l.with_joint_ranges(SVector::from(lower), SVector::from(upper)))
        .map_err(|e| {
            format!(
                "{}: the URDF's <limit effort velocity lower upper>: {e}",
                arm.origin
            )
        })
}

/// One line: a loader's message may span several.
fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Loads the chain and sets up its case.
///
/// # Errors
/// [`Failure::Usage`] (exit 2, one line) for a URDF the loader refuses
/// (its message, naming the link or joint), a chain of other than 6 or 7
/// moving joints, a `--q0` of the wrong length.
pub fn load(src: &Source) -> Result<Loaded, Failure> {
    let what = format!("{} ({} to {})", src.origin, src.base, src.tip);
    let n = joint_count(&src.xml, &src.base, &src.tip)
        .map_err(|e| Failure::Usage(format!("{what}: {}", one_line(&e))))?;
    match n {
        6 => Ok(Loaded::Six(Box::new(build::<6>(src, &what)?))),
        7 => Ok(Loaded::Seven(Box::new(build::<7>(src, &what)?))),
        n => Err(Failure::Usage(format!(
            "{what}: the chain has {n} moving joints; gic runs arms of 6 or 7"
        ))),
    }
}

/// The case of `src` on its `N`-joint arm.
fn build<const N: usize>(src: &Source, what: &str) -> Result<Arm<N>, Failure> {
    let arm = from_urdf::<N>(&src.xml, &src.base, &src.tip)
        .map_err(|e| Failure::Usage(format!("{what}: {}", one_line(&e))))?
        .with_armature(&SVector::repeat(runs::ARMATURE));
    Ok(Arm {
        name: src.name.clone(),
        origin: src.origin.clone(),
        case: case::<N>(&arm, src)?,
        arm,
    })
}

/// Start and target of `src` on `arm` (see the module docs).
///
/// # Errors
/// [`Failure::Usage`] for a `--q0` whose length is not `N`, or no `--q0`
/// where there is no default.
pub fn case<const N: usize>(arm: &SerialArm<N>, src: &Source) -> Result<paper::Case<N>, Failure> {
    let q0: SVector<f64, N> = match &src.q0 {
        Some(v) if v.len() == N => SVector::from_column_slice(v),
        Some(v) => {
            return Err(Failure::Usage(format!(
                "--q0 has {} values; the arm has {N} joints",
                v.len()
            )))
        }
        None if src.panda && N == PANDA_START.len() => SVector::from_column_slice(&PANDA_START),
        None if !src.needs_start => SVector::zeros(),
        None => return Err(Failure::Usage("--q0 is required with --urdf".into())),
    };
    Ok(match src.target {
        Some(p) => paper::Case::new(q0, Vector3::from(p)),
        None => paper::Case::with_offset(arm, q0, Vector3::from(TARGET_OFFSET)),
    })
}

/// The usage error of `--posture-stiffness` / `--posture-damping` on a
/// six-joint arm.
const NO_NULL_SPACE: &str = "--posture-stiffness and --posture-damping apply to arms of more than 6 joints (a 6-joint arm has no null space)";

/// The null-space law `--posture-stiffness K` / `--posture-damping D` ask
/// for on an `N`-joint arm starting at `q0`: `None` if neither is given
/// (the plain [`Controller`](gic::control::Controller), damping only with
/// [`DEFAULT_NULL_SPACE_DAMPING`]); else `K_n = K·I` (default 0),
/// `D_n = D·I` (default [`DEFAULT_NULL_SPACE_DAMPING`]), `q_n = q0`.
///
/// # Errors
/// [`Failure::Usage`] for either option with `N = 6` (and
/// [`check_posture_options`] for the UR5e path); for gains the
/// control module refuses (the parser already takes only finite values
/// ≥ 0).
pub fn posture<const N: usize>(
    opts: &ReproduceOpts,
    q0: &SVector<f64, N>,
) -> Result<Option<Posture<N>>, Failure> {
    if opts.posture_stiffness.is_none() && opts.posture_damping.is_none() {
        return Ok(None);
    }
    if N <= 6 {
        return Err(Failure::Usage(NO_NULL_SPACE.into()));
    }
    let k = opts.posture_stiffness.unwrap_or(0.0);
    let d = opts.posture_damping.unwrap_or(DEFAULT_NULL_SPACE_DAMPING);
    Posture::new(
        *q0,
        SMatrix::<f64, N, N>::identity() * k,
        SMatrix::<f64, N, N>::identity() * d,
    )
    .map(Some)
    .map_err(|e| {
        Failure::Usage(format!(
            "--posture-stiffness {k}, --posture-damping {d}: {e}"
        ))
    })
}

/// `--posture-stiffness` / `--posture-damping` on the UR5e path (no null
/// space).
///
/// # Errors
/// [`Failure::Usage`] if either is given.
pub fn check_posture_options(opts: &ReproduceOpts) -> Result<(), Failure> {
    if opts.posture_stiffness.is_some() || opts.posture_damping.is_some() {
        return Err(Failure::Usage(NO_NULL_SPACE.into()));
    }
    Ok(())
}

/// The header line naming the null-space law of an `N > 6`-joint run
/// (`None` for `N = 6`: there is no null space).
pub fn null_space_line<const N: usize>(posture: Option<&Posture<N>>) -> Option<String> {
    if N <= 6 {
        return None;
    }
    Some(match posture {
        None => format!(
            "null space: damping only, τ₀ = −D_n q̇ with D_n = {DEFAULT_NULL_SPACE_DAMPING} I N·m·s/rad \
             (the control module's default), no posture stiffness"
        ),
        Some(p) => {
            let (k, d) = (p.k_n()[(0, 0)], p.d_n()[(0, 0)]);
            if k == 0.0 {
                format!(
                    "null space: damping only, τ₀ = −D_n q̇ with D_n = {d} I N·m·s/rad \
                     (--posture-damping), no posture stiffness"
                )
            } else {
                format!(
                    "null space: posture task τ₀ = −K_n(q − q_n) − D_n q̇ with K_n = {k} I N·m/rad, \
                     D_n = {d} I N·m·s/rad, q_n = q0; the Lyapunov function includes ½(q − q_n)ᵀK_n(q − q_n)"
                )
            }
        }
    })
}

// ===================================================================== //
// The URDF loader (`SerialArm::from_urdf`, `gic::robot::moving_joint_count`)
// and the embedded Panda file.
// ===================================================================== //

/// The embedded Panda URDF (example-robot-data, `tests/data/README.md`).
pub const PANDA_URDF: &str = include_str!("../../tests/data/panda.urdf");

/// Moving joints from `base` to `tip`.
fn joint_count(xml: &str, base: &str, tip: &str) -> Result<usize, String> {
    gic::robot::moving_joint_count(xml, base, tip).map_err(|e| e.to_string())
}

/// The `N`-joint arm from `base` to `tip`.
fn from_urdf<const N: usize>(xml: &str, base: &str, tip: &str) -> Result<SerialArm<N>, String> {
    SerialArm::<N>::from_urdf(xml, base, tip).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::args::{parse, Command, Parsed};

    fn arm_opts(args: &[&str]) -> ArmArgs {
        opts(args).arm
    }

    fn opts(args: &[&str]) -> ReproduceOpts {
        match parse(std::iter::once("reproduce").chain(args.iter().copied())) {
            Ok(Parsed::Run(Command::Reproduce(o))) => o,
            other => panic!("{args:?}: {other:?}"),
        }
    }

    fn usage(r: Result<impl std::fmt::Debug, Failure>) -> String {
        match r {
            Err(Failure::Usage(m)) => {
                assert!(!m.contains('\n'), "{m}");
                m
            }
            other => panic!("expected a usage error, got {other:?}"),
        }
    }

    fn src(q0: Option<Vec<f64>>, target: Option<[f64; 3]>, panda: bool) -> Source {
        Source {
            name: "arm".into(),
            origin: "test".into(),
            xml: String::new(),
            base: "b".into(),
            tip: "t".into(),
            q0,
            target,
            panda,
            needs_start: true,
        }
    }

    #[test]
    fn the_ur5e_is_the_default_and_takes_no_start_or_target() {
        assert_eq!(source(&arm_opts(&[])).unwrap(), None);
        assert_eq!(source(&arm_opts(&["--robot", "ur5e"])).unwrap(), None);
        let m = usage(source(&arm_opts(&["--q0", "1,2,3,4,5,6"])));
        assert!(m.contains("--q0 and --target-position apply to"), "{m}");
        usage(source(&arm_opts(&[
            "--robot",
            "ur5e",
            "--target-position",
            "0,0,1",
        ])));
    }

    #[test]
    fn an_unreadable_urdf_is_a_usage_error_naming_the_file() {
        let m = usage(source(&arm_opts(&[
            "--urdf",
            "/nonexistent/arm.urdf",
            "--base",
            "a",
            "--tip",
            "b",
            "--q0",
            "0",
        ])));
        assert!(
            m.starts_with("cannot read URDF /nonexistent/arm.urdf"),
            "{m}"
        );
    }

    #[test]
    fn start_and_target_of_a_case() {
        let arm = SerialArm::ur5e();
        let q = [0.1, -0.4, 0.3, 0.2, 0.5, -0.1];
        // Given start, default target: FK(q0) + (0.1, 0.2, −0.1).
        let c = case::<6>(&arm, &src(Some(q.to_vec()), None, false)).unwrap();
        assert_eq!(c.q0.as_slice(), &q);
        let p0 = *arm.forward_kinematics(&c.q0).translation();
        assert_eq!(c.target_position, p0 + Vector3::from(TARGET_OFFSET));
        // Given target.
        let c = case::<6>(&arm, &src(Some(q.to_vec()), Some([0.3, 0.2, 0.1]), false)).unwrap();
        assert_eq!(c.target_position, Vector3::new(0.3, 0.2, 0.1));
        // Wrong length, missing start.
        let m = usage(case::<6>(&arm, &src(Some(vec![0.0; 7]), None, false)));
        assert_eq!(m, "--q0 has 7 values; the arm has 6 joints");
        let m = usage(case::<6>(&arm, &src(None, None, false)));
        assert_eq!(m, "--q0 is required with --urdf");
        // The default start is the Panda's (7 joints) only.
        usage(case::<6>(&arm, &src(None, None, true)));
    }

    #[test]
    fn panda_ready_pose_is_the_documented_one() {
        let want = [
            0.0,
            -std::f64::consts::PI / 4.0,
            0.0,
            -3.0 * std::f64::consts::PI / 4.0,
            0.0,
            std::f64::consts::PI / 2.0,
            std::f64::consts::PI / 4.0,
        ];
        for (a, b) in PANDA_READY.iter().zip(want) {
            assert!((a - b).abs() < 1e-15);
        }
    }

    #[test]
    fn robot_names_are_file_stems_safe_for_paths() {
        use std::path::Path;
        assert_eq!(robot_name(Path::new("dir/ur10e.urdf")), "ur10e");
        assert_eq!(robot_name(Path::new("my arm (v2).urdf")), "my_arm__v2_");
        assert_eq!(robot_name(Path::new(".urdf")), "_urdf");
        assert_eq!(robot_name(Path::new("/")), "urdf");
    }

    #[test]
    fn posture_options_build_the_null_space_law() {
        let q0 = SVector::<f64, 7>::from_column_slice(&PANDA_READY);
        assert_eq!(
            posture::<7>(&opts(&["--robot", "panda"]), &q0).unwrap(),
            None
        );
        let p = posture::<7>(
            &opts(&["--robot", "panda", "--posture-stiffness", "10"]),
            &q0,
        )
        .unwrap()
        .unwrap();
        assert_eq!(p.q_n(), &q0);
        assert_eq!(p.k_n(), &(SMatrix::<f64, 7, 7>::identity() * 10.0));
        // Default damping: the control module's.
        assert_eq!(
            p.d_n(),
            &(SMatrix::<f64, 7, 7>::identity() * DEFAULT_NULL_SPACE_DAMPING)
        );
        let p = posture::<7>(&opts(&["--robot", "panda", "--posture-damping", "0"]), &q0)
            .unwrap()
            .unwrap();
        assert_eq!((p.k_n().amax(), p.d_n().amax()), (0.0, 0.0));
        assert!(null_space_line(Some(&p)).unwrap().contains("damping only"));
        assert!(null_space_line::<7>(None).unwrap().contains("default"));
        assert_eq!(null_space_line::<6>(None), None);
        let m = usage(posture::<6>(
            &opts(&["--robot", "panda", "--posture-stiffness", "1"]),
            &SVector::zeros(),
        ));
        assert_eq!(m, NO_NULL_SPACE);
        let m = usage(check_posture_options(&opts(&["--posture-damping", "2"])));
        assert_eq!(m, NO_NULL_SPACE);
    }

    #[test]
    fn loader_messages_become_one_line() {
        assert_eq!(one_line("a\n  b\tc "), "a b c");
    }
}
