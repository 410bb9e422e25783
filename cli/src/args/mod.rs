//! The command line of `gic`, on clap (derive): one struct per subcommand,
//! the shared simulation settings as a flattened [`SimSettings`], the model
//! and controller choices as [`ValueEnum`]s, and the rules on values (the
//! hold period divides 0.01 s, …) as `value_parser` functions, unit-tested
//! below. Every usage mistake becomes one line on stderr ([`usage_line`]) and
//! exit code 2.

use clap::error::{ContextKind, ErrorKind};
use clap::{Args, CommandFactory, FromArgMatches, Parser, Subcommand, ValueEnum};
use std::error::Error as _;
use std::fmt;
use std::path::PathBuf;

#[cfg(test)]
mod tests;
mod values;

pub use values::{check_duration, check_period, check_tolerance, JointList, Position};
use values::{
    parse_armature, parse_count, parse_duration, parse_gain, parse_inertia_scale,
    parse_joint_damping, parse_joints, parse_out, parse_payload, parse_period, parse_position,
    parse_seed, parse_tolerance, parse_torque_rate,
};

/// A command-line mistake: reported as one line on stderr, exit code 2.
#[derive(Debug, Clone, PartialEq)]
pub struct UsageError(pub String);

impl fmt::Display for UsageError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for UsageError {}

/// A robot model, as the command line and scenario files name it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, ValueEnum)]
pub enum Model {
    /// The authors' parameters (Seo et al. 2024, REFERENCE §4).
    #[value(name = "ur5e-seo2024")]
    Ur5eSeo2024,
    /// The official UR5e link table plus 0.1 kg m² armature per joint.
    #[value(name = "ur5e")]
    Ur5e,
    /// The official link table without armature (diverges under the paper's 1 ms hold).
    #[value(name = "ur5e-bare")]
    Ur5eBare,
}

impl Model {
    /// The name used on the command line, in scenario files and in outputs.
    pub fn name(self) -> &'static str {
        match self {
            Model::Ur5eSeo2024 => "ur5e-seo2024",
            Model::Ur5e => "ur5e",
            Model::Ur5eBare => "ur5e-bare",
        }
    }
}

impl fmt::Display for Model {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The robot of `gic reproduce` and `gic safety`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, ValueEnum)]
pub enum Robot {
    /// The UR5e (reproduce: both models, ur5e-seo2024 and ur5e; safety: the ur5e model), REFERENCE §5's start and target.
    #[value(name = "ur5e")]
    Ur5e,
    /// The Franka Panda (example-robot-data URDF, panda_link0 to panda_link8), from the ready pose with joint 5 at -0.5 rad.
    #[value(name = "panda")]
    Panda,
}

/// Which of `gic contact`'s cases to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, ValueEnum)]
pub enum ContactCase {
    /// Every case: the wall, the slides and the obstacle.
    #[value(name = "all")]
    All,
    /// The wall: safe at the control rate, plain with continuous control.
    #[value(name = "wall")]
    Wall,
    /// The 20 cm slides along a frictional table pressing 10 N, with and without the feed-forward wrench: plain, clip and safe.
    #[value(name = "slide")]
    Slide,
    /// The obstacle in the way of the regulation case: plain, clip and safe.
    #[value(name = "obstacle")]
    Obstacle,
}

/// One of the three control laws.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, ValueEnum)]
pub enum Law {
    /// GIC-1: potential on the Lie group.
    #[value(name = "gic1")]
    Gic1,
    /// GIC-2 as published: potential on the Lie algebra, `f_G2 = K_ξ ξ`.
    #[value(name = "gic2")]
    Gic2,
    /// GIC-2*: the exact gradient `𝓑_ξᵀ K_ξ ξ`.
    #[value(name = "gic2-exact")]
    Gic2Exact,
}

impl Law {
    /// Every law, in table order.
    pub const ALL: [Law; 3] = [Law::Gic1, Law::Gic2, Law::Gic2Exact];

    /// The name used on the command line, in scenario files and in outputs.
    pub fn name(self) -> &'static str {
        match self {
            Law::Gic1 => "gic1",
            Law::Gic2 => "gic2",
            Law::Gic2Exact => "gic2-exact",
        }
    }
}

impl fmt::Display for Law {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Timing and integrator settings shared by every subcommand that simulates.
#[derive(Debug, Clone, Copy, PartialEq, Args)]
pub struct SimSettings {
    /// Zero-order-hold period of the torque [s]; must divide 0.01 s (the metric sampling period).
    #[arg(long, value_name = "SEC", default_value = "0.001", value_parser = parse_period, allow_hyphen_values = true)]
    pub period: f64,
    /// Relative tolerance of the Dormand–Prince integrator.
    #[arg(long, value_name = "R", default_value = "1e-10", value_parser = parse_tolerance, allow_hyphen_values = true)]
    pub rtol: f64,
    /// Absolute tolerance of the Dormand–Prince integrator.
    #[arg(long, value_name = "A", default_value = "1e-12", value_parser = parse_tolerance, allow_hyphen_values = true)]
    pub atol: f64,
}

impl Default for SimSettings {
    /// The paper's setup as the library states it (`gic::sim::paper`): one
    /// source for the hold period and the tolerances.
    fn default() -> Self {
        use gic::sim::paper::{ATOL, CONTROL_PERIOD, RTOL};
        SimSettings {
            period: CONTROL_PERIOD,
            rtol: RTOL,
            atol: ATOL,
        }
    }
}

/// The output folder option, shared by every subcommand.
#[derive(Debug, Clone, PartialEq, Args)]
pub struct OutDir {
    /// Output folder [default: results/<command>] (created if needed; files are replaced only once every output is written, and files this folder's last run wrote that this run does not are removed).
    #[arg(long, value_name = "DIR", default_value = DEFAULT_OUT_ROOT, hide_default_value = true, value_parser = parse_out)]
    pub out: PathBuf,
}

/// Which arm a command runs: `--robot` or `--urdf FILE --base L --tip L`,
/// with its start and target. Shared by `reproduce` and `contact`; turned
/// into a 6- or 7-joint arm in one place (`arm_source::dispatch`).
#[derive(Debug, Clone, PartialEq, Args)]
pub struct ArmArgs {
    /// The robot [default: ur5e]: ur5e (reproduce: both UR5e models into DIR); panda (the Franka Panda, outputs in DIR/panda).
    #[arg(long, value_name = "ROBOT", value_enum, conflicts_with = "urdf")]
    pub robot: Option<Robot>,
    /// Load the arm from this URDF file (6 or 7 moving joints from --base to --tip; 0.1 kg m^2 armature per joint; limits from its <limit> tags); outputs go to DIR/<file stem>.
    #[arg(long, value_name = "FILE", requires_all = ["base", "tip", "q0"])]
    pub urdf: Option<PathBuf>,
    /// The URDF chain's base link.
    #[arg(long, value_name = "LINK", requires = "urdf")]
    pub base: Option<String>,
    /// The URDF chain's tip link (the controlled frame).
    #[arg(long, value_name = "LINK", requires = "urdf")]
    pub tip: Option<String>,
    /// Start configuration [rad], one value per joint (--urdf; for panda, default the ready pose with joint 5 at -0.5 rad).
    #[arg(long, value_name = "RAD,...", value_parser = parse_joints, allow_hyphen_values = true)]
    pub q0: Option<JointList>,
    /// Target position [m], base frame (--urdf or panda; default FK(q0) + (0.1, 0.2, -0.1)).
    #[arg(long = "target-position", value_name = "X,Y,Z", value_parser = parse_position, allow_hyphen_values = true)]
    pub target_position: Option<Position>,
}

/// `gic reproduce` options.
#[derive(Debug, Clone, PartialEq, Args)]
#[command(
    after_help = "Writes DIR/table.md (also printed), DIR/summary.json, one CSV per run and SVG plots.\n\
Exit status 0 if every run completed, 1 if a run failed (the others are still written, each failure named on stderr), 2 for usage errors."
)]
pub struct ReproduceOpts {
    #[command(flatten)]
    #[allow(missing_docs)]
    pub out: OutDir,
    /// Hold period and tolerances.
    #[command(flatten)]
    pub sim: SimSettings,
    /// The robot: the UR5e (default), the Panda, or a URDF arm.
    #[command(flatten)]
    pub arm: ArmArgs,
    /// Null-space posture stiffness [N m/rad] of an arm of more than 6 joints: K_n = K I toward q_n = q0 (default: none, damping only).
    #[arg(long = "posture-stiffness", value_name = "K", value_parser = parse_gain, allow_hyphen_values = true)]
    pub posture_stiffness: Option<f64>,
    /// Null-space damping [N m s/rad] of an arm of more than 6 joints: D_n = D I [default: 1, the control module's].
    #[arg(long = "posture-damping", value_name = "D", value_parser = parse_gain, allow_hyphen_values = true)]
    pub posture_damping: Option<f64>,
}

/// `gic sweep` options.
#[derive(Debug, Clone, PartialEq, Args)]
#[command(
    after_help = "Writes DIR/sweep.csv, DIR/sweep.svg and DIR/sweep_summary.md (also printed).\n\
Exit status 0 if every run completed (converged or not), 1 if a simulation failed, 2 for usage errors."
)]
pub struct SweepOpts {
    /// Number of initial rotation errors (1 to 100000).
    #[arg(long, value_name = "N", default_value = "200", value_parser = parse_count, allow_hyphen_values = true)]
    pub n: usize,
    /// Seed of the rotation axes.
    #[arg(long, value_name = "SEED", default_value_t = DEFAULT_SEED, value_parser = parse_seed, allow_hyphen_values = true)]
    pub seed: u64,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub out: OutDir,
    /// Robot model.
    #[arg(long, value_name = "MODEL", value_enum, default_value_t = Model::Ur5eSeo2024)]
    pub model: Model,
    /// Simulated time per run [s]: a multiple of 0.01 s, at most 600 s.
    #[arg(long, value_name = "SEC", default_value = "10", value_parser = parse_duration, allow_hyphen_values = true)]
    pub duration: f64,
    /// Also run GIC-1 at gains matching GIC-2's static stiffness at the goal (K_p = 100 I, K_R = 50 I) and write DIR/sweep_matched.md.
    #[arg(long)]
    pub matched: bool,
    /// Hold period and tolerances.
    #[command(flatten)]
    pub sim: SimSettings,
}

/// `gic sensitivity` options.
#[derive(Debug, Clone, PartialEq, Args)]
#[command(after_help = "Writes DIR/sensitivity.md (also printed).\n\
Exit status 0 if every run the study needs completed (the settings it probes for divergence are results), \
1 if one failed, 2 for usage errors.")]
pub struct SensitivityOpts {
    #[command(flatten)]
    #[allow(missing_docs)]
    pub out: OutDir,
}

/// `gic safety` options.
#[derive(Debug, Clone, PartialEq, Args)]
#[command(
    after_help = "Writes DIR/safety.md (also printed), DIR/safety.json and DIR/safety_<case>_{errors,torque,speed,weights}.svg \
(DIR/panda/… for --robot panda); older safety* files in that folder that this run did not write are removed.\n\
Exit status 0 if every safe run completed with every commanded torque within the limits, \
1 otherwise (the failing run named on stderr; every output is still written), 2 for usage errors."
)]
pub struct SafetyOpts {
    /// Output folder (created if needed; files are replaced only once every output is written).
    #[arg(long, value_name = "DIR", default_value = "results/safety", value_parser = parse_out)]
    pub out: PathBuf,
    /// The robot: the UR5e (default; 500 Hz, UR's limits), the Panda (1 kHz, the URDF's limits, into DIR/panda) or a URDF arm (1 kHz, its URDF's limits and ranges, into DIR/<file stem>).
    #[command(flatten)]
    pub arm: ArmArgs,
    /// Armature added to every joint of a --urdf or --robot panda model [kg m^2] (default 0.1): URDFs carry none, and the safety layer refuses an arm too light for its period.
    #[arg(long, value_name = "KG_M2", value_parser = parse_armature, allow_hyphen_values = true)]
    pub armature: Option<f64>,
    /// The plant's inertia (every link's mass and inertia, and the armature) is K × the model's; the robot compensates its own gravity.
    #[arg(long = "plant-inertia-scale", value_name = "K", default_value = "1", value_parser = parse_inertia_scale, allow_hyphen_values = true)]
    pub plant_inertia_scale: f64,
    /// Viscous friction of every plant joint [N m s/rad], which the controllers do not know.
    #[arg(long = "plant-joint-damping", value_name = "B", default_value = "0", value_parser = parse_joint_damping, allow_hyphen_values = true)]
    pub plant_joint_damping: f64,
    /// A payload [kg] at 0.05 m along the flange z axis that the robot was not told about (its gravity is not compensated).
    #[arg(long, value_name = "KG", default_value = "0", value_parser = parse_payload, allow_hyphen_values = true)]
    pub payload: f64,
    /// A torque-rate limit on every joint [N m/s] (Franka's: 1000), applied with Limits::with_torque_rate: the command sent, tau - G, moves by at most R x period per period. The safe runs then call SafeController::step once per period (the stateful API, which carries the command sent); the table adds the largest command step over R x period. Plain and clip runs are the laws as they are.
    #[arg(long = "torque-rate", value_name = "R", value_parser = parse_torque_rate, allow_hyphen_values = true)]
    pub torque_rate: Option<f64>,
    /// Run the run-time cases instead, into DIR/runtime (DIR/panda/runtime, …): a 10 cm / 30 deg target jump at 0.5 s (6 s); the translational stiffness 100 -> 1000 N/m at 1 s and back at 2.5 s while pressing on a surface 1 cm below the tool, the target 2 cm behind it (4 s); a 10 Hz zero-order-held target stream along 20 cm of y over 2 s (6 s). Safe runs call SafeController::step (set_controller for the stiffness), which pays each change from the tank; a table "Run-time changes" adds the time the applied target or gains took to reach the requested ones, the energy paid, the storage identity across the changes and the command steps.
    #[arg(long)]
    pub runtime: bool,
}

/// `gic contact` options.
#[derive(Debug, Clone, PartialEq, Args)]
#[command(
    after_help = "Writes DIR/contact.md (also printed); the wall case DIR/contact.json and DIR/contact_{force,penetration,lyapunov}.svg; \
the slide and obstacle cases DIR/contact_cases.json and DIR/contact_{slide,slide-ff,obstacle}_force.svg.\n\
Exit status 0 if every run completed, 1 if a run failed (the others are still written, each failure named on stderr), \
2 for usage errors."
)]
pub struct ContactOpts {
    #[command(flatten)]
    #[allow(missing_docs)]
    pub out: OutDir,
    /// The robot: the UR5e (default), the Panda, or a URDF arm.
    #[command(flatten)]
    pub arm: ArmArgs,
    /// Which cases to run.
    #[arg(long, value_name = "CASE", default_value = "all")]
    pub case: ContactCase,
}

/// `gic simulate` options.
#[derive(Debug, Clone, PartialEq, Args)]
#[command(
    after_help = "The file format is documented in examples/scenarios/paper_regulation.toml.\n\
Writes DIR/table.md (also printed), DIR/summary.json, one CSV per run and SVG plots, as `gic reproduce`.\n\
Exit status 0 if every run completed, 1 if a run failed (the others are still written, each failure named on stderr), \
2 for usage errors and invalid files (the message names the field and the line; nothing is written)."
)]
pub struct SimulateOpts {
    /// The scenario file (TOML).
    #[arg(value_name = "SCENARIO.toml")]
    pub scenario: PathBuf,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub out: OutDir,
}

/// The subcommands.
#[derive(Debug, Clone, PartialEq, Subcommand)]
pub enum Command {
    /// Run the paper's regulation and tracking cases on both UR5e models (or the Panda, or a URDF arm).
    ///
    /// Runs regulation (initial rotation error pi - 0.01) and the 2 s cubic tracking
    /// case, 5 s each, for gic1, gic2 (published) and gic2-exact on the models
    /// ur5e-seo2024 (the authors' parameters) and ur5e (official link table plus
    /// 0.1 kg m^2 armature per joint). Torque is held for --period seconds
    /// (zero-order hold); each hold interval is integrated by Dormand-Prince 5(4).
    /// A companion run with continuous control gives the Lyapunov residual.
    /// With --robot panda or --urdf the same cases run on that arm (0.1 kg m^2
    /// armature per joint) from --q0 (Panda: the ready pose with joint 5 at -0.5 rad) to the target position
    /// (default FK(q0) + (0.1, 0.2, -0.1) m) with the rotation Rot((1,1,1)/sqrt 3, pi - 0.01) R0.
    /// On a 7-joint arm the null space is damped (1 N m s/rad per joint); --posture-stiffness K
    /// adds the posture task -K (q - q0) (and --posture-damping D sets the damping).
    Reproduce(ReproduceOpts),
    /// Convergence time against initial rotation error, per controller.
    ///
    /// For N initial rotation errors theta0 spread evenly over (0, pi), each about a
    /// random axis (seeded), runs regulation to the paper's target position with
    /// each controller and records the convergence time (rotation error < 0.01 rad
    /// and position error < 1 mm from then on).
    Sweep(SweepOpts),
    /// Hold period / tolerance sensitivity and the sampled-loop stability limit.
    ///
    /// Shows that the official UR5e link table without armature diverges under the
    /// paper's K_d = 50 I with a 1 ms hold, compares the predicted sampled-loop
    /// stability limit h* = 2 / lambda_max(M^-1 J_b^T K_d J_b) with the measured one
    /// for each model, and reruns the published-model regulation case at several
    /// hold periods and integrator tolerances.
    Sensitivity(SensitivityOpts),
    /// The safety layer against the plain law and a clipped baseline, on the UR5e, the Panda or a URDF arm.
    ///
    /// For gic1, gic2 and gic2-exact with the paper's gains, runs every case three
    /// ways: plain (the law as it is), clip (its torque limited by a ros2_control-style
    /// soft limiter on speed and position, on the command tau - G, then clamped to the
    /// torque limits) and safe (SafeController::new with the robot's limits, which checks
    /// the arm). The plant is a real robot's: it compensates gravity itself (the command
    /// is sent as tau - G), its actuators clip at the torque limits and its joint ranges
    /// are hard stops (reported). --plant-inertia-scale, --plant-joint-damping and
    /// --payload make the plant differ from the controllers' model. The torque is held
    /// for one period and each hold integrated by Dormand-Prince 5(4) (rtol 1e-10,
    /// atol 1e-12).
    ///
    /// ur5e: the ur5e model (official link table plus 0.1 kg m^2 armature per joint),
    /// UR's limits (150/150/150/28/28/28 N m, pi rad/s, ranges +-2 pi, elbow +-pi),
    /// 2 ms (500 Hz); the paper's regulation (8 s) and tracking (5 s) cases and a joint
    /// path through the wrist singularity q5 = 0 at t = 1 s (3 s).
    ///
    /// panda: the example-robot-data URDF (panda_link0 to panda_link8) plus 0.1 kg m^2
    /// armature, the URDF's limits, 1 ms (1 kHz); from the ready pose with joint 5 at -0.5 rad, regulation to
    /// FK(q0) + (0.1, 0.2, -0.1) m with the target rotated by 1, 2 and pi - 0.01 rad
    /// about (1,1,1)/sqrt 3 (8 s each), and tracking (5 s).
    ///
    /// --urdf FILE --base LINK --tip LINK --q0 RAD,...: any arm of 6 or 7 moving joints,
    /// its URDF's limits and ranges, plus --armature (default 0.1 kg m^2) per joint,
    /// 1 ms (1 kHz); the Panda's cases from --q0 to --target-position (default FK(q0) +
    /// (0.1, 0.2, -0.1) m), written into DIR/<file stem>. --q0, --target-position and
    /// --armature also apply to --robot panda.
    ///
    /// The table gives per case and controller the settle time of the three laws (the
    /// first time from which the error stays within 5 mm and 0.05 rad, checked every
    /// 10 ms), their peak torque (commanded and applied) and speed over the limits,
    /// range stops and final errors, and for safe runs the tank's lowest level, the
    /// share of commands the governor cut and the lowest tank weight. A plain or clip
    /// run that fails (refused or diverged) is a result, not an error.
    ///
    /// --torque-rate R (N m/s, every joint; Franka: 1000): the safe runs call
    /// SafeController::step once per period, the rate bounds the command sent tau - G,
    /// and the table adds the largest command step over R x period (a safe run beyond
    /// it fails the command). --runtime: the run-time cases instead (a 10 cm / 30 deg
    /// target jump, a stiffness step 100 -> 1000 -> 100 N/m pressing on a surface, a
    /// 10 Hz target stream along 20 cm), into DIR/runtime, with a table of the time
    /// the applied target or gains took to reach the requested ones, the energy paid
    /// from the tank, the storage identity across the changes and the command steps.
    Safety(SafetyOpts),
    /// The tool pushed into a stiff wall (1e5 N/m), safe at 500 Hz (UR5e) or 1 kHz, with the port identity.
    ///
    /// The paper's regulation case on the ur5e model (or --robot panda, or --urdf)
    /// with a wall 3 cm beyond the start toward the target, so the target lies
    /// behind it: for gic1, gic2 and gic2-exact, a run with SafeController (UR5e
    /// limits and 2 ms on the UR5e; the URDF's limits, SafeController::new (arm-checked) and
    /// 1 ms on another arm)
    /// gives the contact force, penetration and rebound, and a companion run of
    /// the plain law with continuous control gives the residual of the port
    /// identity V(t) - V(0) + int e_V^T K_d e_V = int (V - V*_d)^T F_ext.
    Contact(ContactOpts),
    /// Run one scenario from a TOML file (robot, controllers, gains, start, target, trajectory, timing, safety layer).
    ///
    /// Runs every chosen controller on every chosen robot from the file's start
    /// configuration to its target (or along its trajectory), with the torque held
    /// for the file's hold period, plus a companion run with continuous control for
    /// the Lyapunov residual, and writes the same outputs as `gic reproduce`.
    Simulate(SimulateOpts),
}

/// Reproduce the comparison of geometric impedance controllers (Seo et al., ACC 2024), and run scenarios from files.
#[derive(Debug, Clone, PartialEq, Parser)]
#[command(
    name = "gic",
    version,
    color = clap::ColorChoice::Never,
    after_help = "Run `gic <COMMAND> --help` for the options of a command."
)]
pub struct Cli {
    /// The subcommand; none prints the help.
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The folder under which each command writes by default: `results/<command>`.
pub const DEFAULT_OUT_ROOT: &str = "results";

/// Default seed of `gic sweep` (fixed so the committed picture is reproducible).
pub const DEFAULT_SEED: u64 = 2024;

/// What the command line asks for.
#[derive(Debug, Clone, PartialEq)]
pub enum Parsed {
    /// Run a subcommand.
    Run(Command),
    /// Print this text (help or version) on stdout and exit 0.
    Print(String),
}

/// Parses the arguments after the program name.
pub fn parse<I, S>(args: I) -> Result<Parsed, UsageError>
where
    I: IntoIterator<Item = S>,
    S: Into<String>,
{
    let args: Vec<String> = args.into_iter().map(Into::into).collect();
    let argv = std::iter::once("gic".to_string()).chain(args.iter().cloned());
    let parsed = Cli::command()
        .try_get_matches_from(argv)
        .and_then(|m| Cli::from_arg_matches(&m).map(|cli| (cli, m)));
    match parsed {
        Ok((
            Cli {
                command: Some(mut command),
            },
            m,
        )) => {
            // No --out: the command's own folder, results/<command>, so no
            // command replaces or leaves files among another's.
            if let Some((name, sub)) = m.subcommand() {
                if sub.value_source("out") == Some(clap::parser::ValueSource::DefaultValue) {
                    *out_of(&mut command) = PathBuf::from(DEFAULT_OUT_ROOT).join(name);
                }
            }
            Ok(Parsed::Run(command))
        }
        Ok((Cli { command: None }, _)) => {
            Ok(Parsed::Print(Cli::command().render_long_help().to_string()))
        }
        Err(e) if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) => {
            Ok(Parsed::Print(e.render().to_string()))
        }
        Err(e) => Err(UsageError(usage_line(&e, &args))),
    }
}

/// The output folder of a command.
fn out_of(command: &mut Command) -> &mut PathBuf {
    match command {
        Command::Reproduce(o) => &mut o.out.out,
        Command::Sweep(o) => &mut o.out.out,
        Command::Sensitivity(o) => &mut o.out.out,
        Command::Safety(o) => &mut o.out,
        Command::Contact(o) => &mut o.out.out,
        Command::Simulate(o) => &mut o.out.out,
    }
}

/// The subcommand named in `args`, if any: the first argument that is one.
fn subcommand(args: &[String]) -> Option<&str> {
    let cmd = Cli::command();
    args.iter()
        .map(String::as_str)
        .find(|a| a == &"help" || cmd.find_subcommand(a).is_some())
}

/// `--period <SEC>` → `--period`.
fn bare_arg(arg: &str) -> String {
    arg.split([' ', '=']).next().unwrap_or(arg).to_string()
}

/// One line for a clap error, naming the bad argument.
pub fn usage_line(e: &clap::Error, args: &[String]) -> String {
    let ctx = |k: ContextKind| e.get(k).map(|v| v.to_string());
    let arg = ctx(ContextKind::InvalidArg).map(|a| bare_arg(&a));
    let cmd = subcommand(args);
    match e.kind() {
        ErrorKind::UnknownArgument => {
            let a = arg.unwrap_or_default();
            match cmd {
                Some("help") => {
                    let rest: Vec<&str> = args
                        .iter()
                        .skip_while(|x| x.as_str() != "help")
                        .skip(1)
                        .take_while(|x| x.as_str() != a)
                        .map(String::as_str)
                        .collect();
                    format!("unexpected argument '{a}' after 'help {}'", rest.join(" "))
                }
                Some(c) if a.starts_with('-') => {
                    format!("unknown option '{a}' for `gic {c}` (see `gic {c} --help`)")
                }
                Some(c) => {
                    format!("unexpected argument '{a}' for `gic {c}` (see `gic {c} --help`)")
                }
                None if a.starts_with('-') => {
                    format!("unexpected option '{a}' before a command (try `gic --help`)")
                }
                None => format!("unexpected argument '{a}' (try `gic --help`)"),
            }
        }
        ErrorKind::InvalidSubcommand => {
            let bad = ctx(ContextKind::InvalidSubcommand).unwrap_or_default();
            let after_help: Vec<&str> = args
                .iter()
                .skip_while(|x| x.as_str() != "help")
                .skip(1)
                .take_while(|x| **x != bad)
                .map(String::as_str)
                .collect();
            if cmd == Some("help") && !after_help.is_empty() {
                format!(
                    "unexpected argument '{bad}' after 'help {}'",
                    after_help.join(" ")
                )
            } else {
                format!(
                    "unknown command '{bad}' (expected reproduce, sweep, sensitivity, safety, contact, simulate or help)"
                )
            }
        }
        ErrorKind::InvalidValue | ErrorKind::ValueValidation => {
            let a = arg.unwrap_or_default();
            let value = ctx(ContextKind::InvalidValue).unwrap_or_default();
            if e.kind() == ErrorKind::InvalidValue && value.is_empty() {
                return format!("option '{a}' needs a value");
            }
            let why = match (e.source(), e.get(ContextKind::ValidValue)) {
                (Some(source), _) => source.to_string(),
                (None, Some(valid)) => format!("expected one of {valid}"),
                (None, None) => "not accepted".into(),
            };
            format!("invalid value '{value}' for '{a}': {why}")
        }
        ErrorKind::MissingRequiredArgument => {
            let missing = ctx(ContextKind::InvalidArg).unwrap_or_default();
            let c = cmd.unwrap_or("<COMMAND>");
            format!("missing argument {missing} for `gic {c}` (see `gic {c} --help`)")
        }
        ErrorKind::ArgumentConflict => format!(
            "option '{}' given twice or with a conflicting option",
            arg.unwrap_or_default()
        ),
        _ => {
            // Any other kind: the first line of clap's own message.
            let text = e.render().to_string();
            let first = text.lines().next().unwrap_or("invalid command line");
            first.trim_start_matches("error: ").to_string()
        }
    }
}
