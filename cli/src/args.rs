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

/// A list of joint values `a,b,c,…` [rad].
#[derive(Debug, Clone, PartialEq)]
pub struct JointList(pub Vec<f64>);

/// A position `x,y,z` [m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Position(pub [f64; 3]);

/// Finite numbers separated by commas.
fn parse_numbers(value: &str) -> Result<Vec<f64>, String> {
    value
        .split(',')
        .map(|x| match x.trim().parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(format!("'{}' is not a finite number", x.trim())),
        })
        .collect()
}

fn parse_joints(value: &str) -> Result<JointList, String> {
    let v = parse_numbers(value)?;
    if v.is_empty() || v.len() > 64 {
        return Err("expected 1 to 64 comma-separated joint values [rad]".into());
    }
    Ok(JointList(v))
}

fn parse_position(value: &str) -> Result<Position, String> {
    match parse_numbers(value)?.as_slice() {
        &[x, y, z] => Ok(Position([x, y, z])),
        v => Err(format!("expected x,y,z (3 numbers) [m], got {}", v.len())),
    }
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
    /// The robot: ur5e (500 Hz, UR's limits) or panda (1 kHz, the URDF's limits); panda writes into DIR/panda.
    #[arg(long, value_name = "ROBOT", value_enum, default_value = "ur5e")]
    pub robot: Robot,
    /// The plant's inertia (every link's mass and inertia, and the armature) is K × the model's; the robot compensates its own gravity.
    #[arg(long = "plant-inertia-scale", value_name = "K", default_value = "1", value_parser = parse_inertia_scale, allow_hyphen_values = true)]
    pub plant_inertia_scale: f64,
    /// Viscous friction of every plant joint [N m s/rad], which the controllers do not know.
    #[arg(long = "plant-joint-damping", value_name = "B", default_value = "0", value_parser = parse_joint_damping, allow_hyphen_values = true)]
    pub plant_joint_damping: f64,
    /// A payload [kg] at 0.05 m along the flange z axis that the robot was not told about (its gravity is not compensated).
    #[arg(long, value_name = "KG", default_value = "0", value_parser = parse_payload, allow_hyphen_values = true)]
    pub payload: f64,
}

/// `gic contact` options.
#[derive(Debug, Clone, PartialEq, Args)]
#[command(
    after_help = "Writes DIR/contact.md (also printed), DIR/contact.json and DIR/contact_{force,penetration,lyapunov}.svg.\n\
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
    /// The safety layer against the plain law and a clipped baseline, on the UR5e or the Panda.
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
    /// The table gives per case and controller the settle time of the three laws (the
    /// first time from which the error stays within 5 mm and 0.05 rad, checked every
    /// 10 ms), their peak torque (commanded and applied) and speed over the limits,
    /// range stops and final errors, and for safe runs the tank's lowest level, the
    /// share of commands the governor cut and the lowest tank weight. A plain or clip
    /// run that fails (refused or diverged) is a result, not an error.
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

/// A finite number > 0.
fn positive(value: &str, what: &str) -> Result<f64, String> {
    match value.parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 => Ok(x),
        _ => Err(format!("expected {what}")),
    }
}

/// The metric sampling period every hold period must tile [s].
pub const SAMPLE_PERIOD: f64 = 0.01;

/// Checks a hold period [s]: finite, > 0, and dividing [`SAMPLE_PERIOD`]
/// (metrics are sampled every 10 ms, so the hold must tile that interval).
pub fn check_period(period: f64) -> Result<f64, String> {
    if !(period.is_finite() && period > 0.0) {
        return Err("expected a positive number of seconds".into());
    }
    let per_sample = SAMPLE_PERIOD / period;
    if per_sample < 0.5 || (per_sample - per_sample.round()).abs() > 1e-9 * per_sample {
        return Err("must divide 0.01 s (e.g. 0.0005, 0.001, 0.002)".into());
    }
    Ok(period)
}

/// Checks a run length [s]: finite, > 0, at most 600 s and a multiple of
/// [`SAMPLE_PERIOD`] (the recorder samples every 10 ms: a run ends on a sample).
pub fn check_duration(duration: f64) -> Result<f64, String> {
    if !(duration.is_finite() && duration > 0.0) {
        return Err("expected a positive number of seconds".into());
    }
    if duration > 600.0 {
        return Err("at most 600 s".into());
    }
    let samples = duration / SAMPLE_PERIOD;
    if (samples - samples.round()).abs() > 1e-9 * samples.max(1.0) {
        return Err("must be a multiple of 0.01 s".into());
    }
    Ok(duration)
}

/// Checks an integrator tolerance: finite and > 0.
pub fn check_tolerance(tol: f64) -> Result<f64, String> {
    if tol.is_finite() && tol > 0.0 {
        Ok(tol)
    } else {
        Err("expected a positive tolerance".into())
    }
}

/// A finite number ≥ 0, else "expected {what}".
fn non_negative(value: &str, what: &str) -> Result<f64, String> {
    match value.trim().parse::<f64>() {
        Ok(x) if x.is_finite() && x >= 0.0 => Ok(x),
        _ => Err(format!("expected {what}")),
    }
}

/// A null-space gain: finite and ≥ 0.
fn parse_gain(value: &str) -> Result<f64, String> {
    non_negative(value, "a finite number ≥ 0")
}

/// `--plant-inertia-scale`: finite and > 0 (1: the model's own inertia).
fn parse_inertia_scale(value: &str) -> Result<f64, String> {
    positive(value.trim(), "a finite number > 0 (1: the model's inertia)")
}

/// `--plant-joint-damping`: finite and ≥ 0 [N m s/rad].
fn parse_joint_damping(value: &str) -> Result<f64, String> {
    non_negative(value, "a finite number ≥ 0 [N m s/rad]")
}

/// `--payload`: finite and ≥ 0 [kg] (0: none).
fn parse_payload(value: &str) -> Result<f64, String> {
    non_negative(value, "a mass in kg, finite and ≥ 0 (0: none)")
}

fn parse_period(value: &str) -> Result<f64, String> {
    check_period(positive(value, "a positive number of seconds")?)
}

fn parse_tolerance(value: &str) -> Result<f64, String> {
    check_tolerance(positive(value, "a positive tolerance")?)
}

fn parse_duration(value: &str) -> Result<f64, String> {
    check_duration(positive(value, "a positive number of seconds")?)
}

fn parse_count(value: &str) -> Result<usize, String> {
    match value.parse::<usize>() {
        Ok(n) if (1..=100_000).contains(&n) => Ok(n),
        _ => Err("expected an integer from 1 to 100000".into()),
    }
}

fn parse_seed(value: &str) -> Result<u64, String> {
    value
        .parse::<u64>()
        .map_err(|_| "expected a non-negative integer".into())
}

fn parse_out(value: &str) -> Result<PathBuf, String> {
    if value.is_empty() {
        Err("expected a folder path".into())
    } else {
        Ok(PathBuf::from(value))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(args: &[&str]) -> Result<Command, UsageError> {
        match parse(args.iter().copied())? {
            Parsed::Run(c) => Ok(c),
            Parsed::Print(text) => panic!("printed {text}"),
        }
    }

    fn printed(args: &[&str]) -> String {
        match parse(args.iter().copied()) {
            Ok(Parsed::Print(text)) => text,
            other => panic!("{args:?}: {other:?}"),
        }
    }

    fn e(args: &[&str]) -> String {
        p(args).unwrap_err().0
    }

    #[test]
    fn clap_definition_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn defaults_and_values() {
        match p(&["reproduce"]).unwrap() {
            Command::Reproduce(o) => {
                assert_eq!(o.out.out, PathBuf::from("results/reproduce"));
                assert_eq!(o.sim, SimSettings::default());
            }
            c => panic!("{c:?}"),
        }
        match p(&["reproduce", "--out=x", "--period", "0.002", "--rtol=1e-6"]).unwrap() {
            Command::Reproduce(o) => {
                assert_eq!(o.out.out, PathBuf::from("x"));
                assert_eq!(o.sim.period, 0.002);
                assert_eq!(o.sim.rtol, 1e-6);
                assert_eq!(o.sim.atol, 1e-12);
            }
            c => panic!("{c:?}"),
        }
        match p(&["sweep", "--n", "7", "--seed", "9", "--model", "ur5e"]).unwrap() {
            Command::Sweep(o) => {
                assert_eq!((o.n, o.seed, o.model), (7, 9, Model::Ur5e));
                assert_eq!(o.duration, 10.0);
                assert_eq!(o.sim, SimSettings::default());
            }
            c => panic!("{c:?}"),
        }
        match p(&["sweep"]).unwrap() {
            Command::Sweep(o) => {
                assert_eq!(
                    (o.n, o.seed, o.model),
                    (200, DEFAULT_SEED, Model::Ur5eSeo2024)
                )
            }
            c => panic!("{c:?}"),
        }
        match p(&["simulate", "a.toml", "--out", "o"]).unwrap() {
            Command::Simulate(o) => {
                assert_eq!(o.scenario, PathBuf::from("a.toml"));
                assert_eq!(o.out.out, PathBuf::from("o"));
            }
            c => panic!("{c:?}"),
        }
    }

    #[test]
    fn reproduce_robot_and_urdf_options() {
        match p(&["reproduce"]).unwrap() {
            Command::Reproduce(o) => {
                assert_eq!(o.arm.robot, None);
                assert_eq!((o.arm.urdf, o.arm.base, o.arm.tip), (None, None, None));
                assert_eq!((o.arm.q0, o.arm.target_position), (None, None));
            }
            c => panic!("{c:?}"),
        }
        match p(&[
            "reproduce",
            "--robot",
            "panda",
            "--q0",
            "-0.5,1,2e-1",
            "--target-position=0.4,-0.2,0.6",
        ])
        .unwrap()
        {
            Command::Reproduce(o) => {
                assert_eq!(o.arm.robot, Some(Robot::Panda));
                assert_eq!(o.arm.q0, Some(JointList(vec![-0.5, 1.0, 0.2])));
                assert_eq!(o.arm.target_position, Some(Position([0.4, -0.2, 0.6])));
            }
            c => panic!("{c:?}"),
        }
        match p(&[
            "reproduce",
            "--urdf",
            "a.urdf",
            "--base",
            "b0",
            "--tip",
            "t",
            "--q0",
            "0,0,0,0,0,0",
        ])
        .unwrap()
        {
            Command::Reproduce(o) => {
                assert_eq!(o.arm.urdf, Some(PathBuf::from("a.urdf")));
                assert_eq!(o.arm.base.as_deref(), Some("b0"));
                assert_eq!(o.arm.tip.as_deref(), Some("t"));
                assert_eq!(o.arm.q0.map(|q| q.0.len()), Some(6));
            }
            c => panic!("{c:?}"),
        }
        let cases: [(&[&str], &str); 8] = [
            (
                &["reproduce", "--robot", "kuka"],
                "invalid value 'kuka' for '--robot': expected one of ur5e, panda",
            ),
            (
                &["reproduce", "--urdf", "a.urdf", "--base", "b"],
                "missing argument",
            ),
            (
                &["reproduce", "--base", "b"],
                "missing argument --tip <LINK>, --q0 <RAD,...>, --urdf <FILE>",
            ),
            (
                &["reproduce", "--q0", "1,x"],
                "invalid value '1,x' for '--q0': 'x' is not a finite number",
            ),
            (
                &["reproduce", "--q0", "1,nan"],
                "'nan' is not a finite number",
            ),
            (
                &["reproduce", "--target-position", "1,2"],
                "expected x,y,z (3 numbers) [m], got 2",
            ),
            (
                &[
                    "reproduce",
                    "--robot",
                    "panda",
                    "--urdf",
                    "a",
                    "--base",
                    "b",
                    "--tip",
                    "c",
                    "--q0",
                    "1",
                ],
                "'--robot'",
            ),
            (&["reproduce", "--q0"], "option '--q0' needs a value"),
        ];
        for (args, needle) in cases {
            let msg = e(args);
            assert!(msg.contains(needle), "{args:?}: {msg}");
            assert!(!msg.contains('\n'), "{args:?}: {msg}");
        }
        let help = printed(&["reproduce", "--help"]);
        for flag in [
            "--robot <ROBOT>",
            "--urdf <FILE>",
            "--base <LINK>",
            "--tip <LINK>",
            "--q0 <RAD,...>",
            "--target-position <X,Y,Z>",
        ] {
            assert!(help.contains(flag), "{flag}: {help}");
        }
    }

    #[test]
    fn value_enums_name_what_they_parse() {
        for m in [Model::Ur5eSeo2024, Model::Ur5e, Model::Ur5eBare] {
            assert_eq!(Model::from_str(m.name(), false), Ok(m));
        }
        for l in Law::ALL {
            assert_eq!(Law::from_str(l.name(), false), Ok(l));
        }
        assert_eq!(Model::value_variants().len(), 3);
        assert_eq!(Law::value_variants(), &Law::ALL);
    }

    #[test]
    fn period_must_divide_the_sampling_period() {
        for ok in [0.01, 0.005, 0.002, 0.001, 0.0005, 1e-5] {
            assert_eq!(check_period(ok), Ok(ok), "{ok}");
        }
        for bad in [0.003, 0.02, 0.0015, 0.0, -0.001, f64::NAN, f64::INFINITY] {
            assert!(check_period(bad).is_err(), "{bad}");
        }
        assert!(check_period(0.003)
            .unwrap_err()
            .contains("must divide 0.01"));
        assert!(check_duration(0.015)
            .unwrap_err()
            .contains("multiple of 0.01 s"));
        assert!(check_duration(601.0).unwrap_err().contains("at most 600"));
        assert_eq!(check_duration(5.0), Ok(5.0));
        assert!(check_tolerance(0.0).is_err());
        assert_eq!(
            parse_count("0").unwrap_err(),
            "expected an integer from 1 to 100000"
        );
        assert!(parse_seed("-3").is_err());
        assert!(parse_out("").is_err());
    }

    #[test]
    fn help_and_version() {
        for args in [&[][..], &["--help"], &["help"]] {
            let t = printed(args);
            assert!(t.contains("Commands:"), "{args:?}: {t}");
            for c in [
                "reproduce",
                "sweep",
                "sensitivity",
                "safety",
                "contact",
                "simulate",
            ] {
                assert!(t.contains(&format!("\n  {c} ")), "{c}: {t}");
            }
        }
        assert!(printed(&["reproduce", "--help"]).contains("--period <SEC>"));
        assert!(printed(&["sweep", "-h"]).contains("--n <N>"));
        assert!(printed(&["help", "sensitivity"]).contains("stability limit"));
        assert!(printed(&["safety", "--help"]).contains("Usage: gic safety"));
        assert!(printed(&["simulate", "--help"]).contains("SCENARIO.toml"));
        assert_eq!(
            printed(&["--version"]),
            format!("gic {}\n", env!("CARGO_PKG_VERSION"))
        );
        // --help wins over the other flags.
        assert!(printed(&["reproduce", "--out", "x", "--help"]).contains("Usage: gic reproduce"));
    }

    #[test]
    fn each_command_has_its_own_default_folder() {
        for c in ["reproduce", "sweep", "sensitivity", "safety", "contact"] {
            let Parsed::Run(mut cmd) = parse([c]).unwrap() else {
                panic!()
            };
            assert_eq!(*out_of(&mut cmd), PathBuf::from("results").join(c), "{c}");
        }
        let Parsed::Run(mut cmd) = parse(["simulate", "a.toml"]).unwrap() else {
            panic!()
        };
        assert_eq!(*out_of(&mut cmd), PathBuf::from("results/simulate"));
        // An explicit --out, even "results", is kept.
        let Parsed::Run(mut cmd) = parse(["simulate", "a.toml", "--out", "results"]).unwrap()
        else {
            panic!()
        };
        assert_eq!(*out_of(&mut cmd), PathBuf::from("results"));
    }

    #[test]
    fn safety_options_and_their_defaults() {
        let want = SafetyOpts {
            out: PathBuf::from("results/safety"),
            robot: Robot::Ur5e,
            plant_inertia_scale: 1.0,
            plant_joint_damping: 0.0,
            payload: 0.0,
        };
        assert_eq!(p(&["safety"]).unwrap(), Command::Safety(want.clone()));
        assert_eq!(
            p(&[
                "safety",
                "--out=x/y",
                "--robot",
                "panda",
                "--plant-inertia-scale",
                "1.5",
                "--plant-joint-damping=0.25",
                "--payload",
                "2",
            ])
            .unwrap(),
            Command::Safety(SafetyOpts {
                out: PathBuf::from("x/y"),
                robot: Robot::Panda,
                plant_inertia_scale: 1.5,
                plant_joint_damping: 0.25,
                payload: 2.0,
            })
        );
        // Zero friction and no payload are the defaults, so accepted as values.
        assert!(p(&["safety", "--plant-joint-damping", "0", "--payload", "0"]).is_ok());
        for (args, needle) in [
            (
                &["safety", "--period", "0.001"][..],
                "unknown option '--period'",
            ),
            (&["safety", "--out"], "'--out' needs a value"),
            (&["safety", "--out", ""], "expected a folder path"),
            (&["safety", "now"], "unexpected argument 'now'"),
            (
                &["safety", "--robot", "kuka"],
                "expected one of ur5e, panda",
            ),
            (
                &["safety", "--plant-inertia-scale", "0"],
                "invalid value '0' for '--plant-inertia-scale': expected a finite number > 0",
            ),
            (
                &["safety", "--plant-inertia-scale", "-2"],
                "'--plant-inertia-scale'",
            ),
            (
                &["safety", "--plant-inertia-scale", "inf"],
                "expected a finite number > 0",
            ),
            (
                &["safety", "--plant-joint-damping", "-0.1"],
                "invalid value '-0.1' for '--plant-joint-damping': expected a finite number ≥ 0",
            ),
            (
                &["safety", "--plant-joint-damping", "nan"],
                "'--plant-joint-damping'",
            ),
            (
                &["safety", "--payload", "-1"],
                "invalid value '-1' for '--payload': expected a mass in kg",
            ),
            (&["safety", "--payload", "two"], "'--payload'"),
        ] {
            let msg = e(args);
            assert!(msg.contains(needle), "{args:?}: {msg}");
            assert!(!msg.contains('\n'), "{args:?}: {msg}");
        }
    }

    #[test]
    fn errors_name_the_problem_in_one_line() {
        let cases: [(&[&str], &str); 20] = [
            (
                &["reproduce", "--bogus"],
                "unknown option '--bogus' for `gic reproduce`",
            ),
            (
                &["reproduce", "--period", "-1"],
                "invalid value '-1' for '--period'",
            ),
            (
                &["reproduce", "--period", "nan"],
                "invalid value 'nan' for '--period'",
            ),
            (
                &["reproduce", "--period"],
                "option '--period' needs a value",
            ),
            (&["reproduce", "--period", "0.003"], "must divide 0.01"),
            (&["reproduce", "--period", "0.02"], "must divide 0.01"),
            (
                &["reproduce", "--rtol", "0"],
                "invalid value '0' for '--rtol'",
            ),
            (&["sweep", "--n", "0"], "invalid value '0' for '--n'"),
            (&["sweep", "--n", "abc"], "'--n'"),
            (
                &["sweep", "--seed", "-3"],
                "invalid value '-3' for '--seed'",
            ),
            (
                &["sweep", "--model", "kuka"],
                "invalid value 'kuka' for '--model': expected one of",
            ),
            (
                &["sweep", "--out", "x", "extra"],
                "unexpected argument 'extra'",
            ),
            (&["sweep", "--duration", "0.015"], "multiple of 0.01 s"),
            (&["frobnicate"], "unknown command 'frobnicate'"),
            (
                &["sensitivity", "--period", "0.001"],
                "unknown option '--period'",
            ),
            (
                &["help", "sweep", "--bogus"],
                "unexpected argument '--bogus'",
            ),
            (&["--verbose"], "unexpected option '--verbose'"),
            (&["simulate"], "missing argument"),
            (&["reproduce", "--out", "a", "--out", "b"], "'--out'"),
            (
                &["simulate", "a.toml", "b.toml"],
                "unexpected argument 'b.toml'",
            ),
        ];
        for (args, needle) in cases {
            let msg = e(args);
            assert!(msg.contains(needle), "{args:?}: {msg}");
            assert!(!msg.contains('\n'), "{args:?}: {msg}");
        }
        assert!(p(&["reproduce", "--period", "0.0005"]).is_ok());
        assert!(p(&["reproduce", "--period", "1e-5"]).is_ok());
        assert!(e(&["sweep", "--model", "kuka"]).contains("ur5e-seo2024, ur5e, ur5e-bare"));
    }
}
