//! Hand-rolled argument parsing for the `gic` binary: a handful of flags does
//! not justify a parser crate, and this keeps error messages to one line.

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

/// Timing and integrator settings shared by every subcommand that simulates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimSettings {
    /// Zero-order-hold period of the torque [s].
    pub period: f64,
    /// Relative tolerance of the Dormand–Prince integrator.
    pub rtol: f64,
    /// Absolute tolerance of the Dormand–Prince integrator.
    pub atol: f64,
}

impl Default for SimSettings {
    fn default() -> Self {
        SimSettings {
            period: 1e-3,
            rtol: 1e-10,
            atol: 1e-12,
        }
    }
}

/// `gic reproduce` options.
#[derive(Debug, Clone, PartialEq)]
pub struct ReproduceOpts {
    /// Output folder.
    pub out: PathBuf,
    /// Hold period and tolerances.
    pub sim: SimSettings,
}

/// `gic sweep` options.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepOpts {
    /// Number of initial rotation errors.
    pub n: usize,
    /// Seed of the axis generator.
    pub seed: u64,
    /// Output folder.
    pub out: PathBuf,
    /// Model name (`ur5e-seo2024` or `ur5e`).
    pub model: String,
    /// Simulated time per run [s].
    pub duration: f64,
    /// Hold period and tolerances.
    pub sim: SimSettings,
}

/// `gic sensitivity` options.
#[derive(Debug, Clone, PartialEq)]
pub struct SensitivityOpts {
    /// Output folder.
    pub out: PathBuf,
}

/// `gic safety` options.
#[derive(Debug, Clone, PartialEq)]
pub struct SafetyOpts {
    /// Output folder.
    pub out: PathBuf,
}

/// A parsed command line.
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    /// Print the given help text and exit 0.
    Help(&'static str),
    /// Run the paper's comparison.
    Reproduce(ReproduceOpts),
    /// Convergence time against initial rotation error.
    Sweep(SweepOpts),
    /// Hold-period and tolerance sensitivity.
    Sensitivity(SensitivityOpts),
    /// The safety layer against the plain laws.
    Safety(SafetyOpts),
}

/// Default seed of `gic sweep` (fixed so the committed picture is reproducible).
pub const DEFAULT_SEED: u64 = 2024;

/// Top-level help.
pub const HELP_MAIN: &str = "\
gic — reproduce the comparison of geometric impedance controllers (Seo et al., ACC 2024)

Usage: gic <COMMAND> [OPTIONS]

Commands:
  reproduce    run the paper's regulation and tracking cases on both UR5e models
  sweep        convergence time against initial rotation error, per controller
  sensitivity  hold period / tolerance sensitivity and the sampled-loop stability limit
  safety       the safety layer against the plain laws at 500 Hz with the UR5e limits
  help         print this message (or `gic help <COMMAND>`)

Run `gic <COMMAND> --help` for the options of a command.
";

/// Help of `gic reproduce`.
pub const HELP_REPRODUCE: &str = "\
gic reproduce — the paper's comparison (Table I and figures), redone

Runs regulation (initial rotation error pi - 0.01) and the 2 s cubic tracking
case, 5 s each, for gic1, gic2 (published) and gic2-exact on the models
ur5e-seo2024 (the authors' parameters) and ur5e (official link table plus
0.1 kg m^2 armature per joint). Torque is held for --period seconds
(zero-order hold); each hold interval is integrated by Dormand-Prince 5(4).
A companion run with continuous control gives the Lyapunov residual.

Usage: gic reproduce [OPTIONS]

Options:
  --out DIR        output folder (default: results)
  --period SEC     zero-order-hold period of the torque (default: 0.001)
  --rtol R         integrator relative tolerance (default: 1e-10)
  --atol A         integrator absolute tolerance (default: 1e-12)
  -h, --help       print this message

Writes DIR/table.md (also printed), DIR/summary.json, one CSV per run and SVG plots.
";

/// Help of `gic sweep`.
pub const HELP_SWEEP: &str = "\
gic sweep — convergence time against the initial rotation error

For N initial rotation errors theta0 spread evenly over (0, pi), each about a
random axis (seeded), runs regulation to the paper's target position with
each controller and records the convergence time (rotation error < 0.01 rad
and position error < 1 mm from then on).

Usage: gic sweep [OPTIONS]

Options:
  --n N            number of initial errors (default: 200)
  --seed S         seed for the rotation axes (default: 2024)
  --out DIR        output folder (default: results)
  --model NAME     ur5e-seo2024 or ur5e (default: ur5e-seo2024)
  --duration SEC   simulated time per run (default: 10)
  --period SEC     zero-order-hold period of the torque (default: 0.001)
  --rtol R         integrator relative tolerance (default: 1e-10)
  --atol A         integrator absolute tolerance (default: 1e-12)
  -h, --help       print this message

Writes DIR/sweep.csv, DIR/sweep.svg and DIR/sweep_summary.md (also printed).
";

/// Help of `gic sensitivity`.
pub const HELP_SENSITIVITY: &str = "\
gic sensitivity — how the results depend on the hold period and tolerance

Shows that the official UR5e link table without armature diverges under the
paper's K_d = 50 I with a 1 ms hold, compares the predicted sampled-loop
stability limit h* = 2 / lambda_max(M^-1 J_b^T K_d J_b) with the measured one
for each model, and reruns the published-model regulation case at several
hold periods and integrator tolerances.

Usage: gic sensitivity [OPTIONS]

Options:
  --out DIR        output folder (default: results)
  -h, --help       print this message

Writes DIR/sensitivity.md (also printed).
";

/// Help of `gic safety`.
pub const HELP_SAFETY: &str = "\
gic safety — the safety layer against the plain laws at UR's 500 Hz

On the ur5e model (official link table plus 0.1 kg m^2 armature per joint)
with the paper's gains, torque held for 2 ms (UR's direct_torque rate) and
each hold integrated by Dormand-Prince 5(4) (rtol 1e-10, atol 1e-12), runs
three cases for gic1, gic2 and gic2-exact, each once with the plain law and
once wrapped in SafeController with the UR5e limits (torque 150/150/150/28/28/28
N m, speed pi rad/s): the paper's regulation case (5 s), its tracking case
(5 s), and a joint path through the wrist singularity q5 = 0 at t = 1 s (3 s).
A plain run that fails (refused or diverged) is a result, not an error.

Usage: gic safety [OPTIONS]

Options:
  --out DIR        output folder (default: results)
  -h, --help       print this message

Writes DIR/safety.md (also printed), DIR/safety.json and DIR/safety_*.svg.
Exit status 0 if every safe run completed with every torque within the
limits, 1 otherwise (the failing run named on stderr), 2 for usage errors.
";

/// Parses the arguments after the program name.
pub fn parse<I, S>(args: I) -> Result<Command, UsageError>
where
    I: IntoIterator<Item = S>,
    S: Into<String>,
{
    let args: Vec<String> = args.into_iter().map(Into::into).collect();
    let Some((cmd, rest)) = args.split_first() else {
        return Ok(Command::Help(HELP_MAIN));
    };
    match cmd.as_str() {
        "-h" | "--help" => Ok(Command::Help(HELP_MAIN)),
        "help" => match rest.first().map(String::as_str) {
            None => Ok(Command::Help(HELP_MAIN)),
            Some(_) if rest.len() > 1 => Err(UsageError(format!(
                "unexpected argument '{}' after 'help {}'",
                rest[1], rest[0]
            ))),
            Some("reproduce") => Ok(Command::Help(HELP_REPRODUCE)),
            Some("sweep") => Ok(Command::Help(HELP_SWEEP)),
            Some("sensitivity") => Ok(Command::Help(HELP_SENSITIVITY)),
            Some("safety") => Ok(Command::Help(HELP_SAFETY)),
            Some(other) => Err(UsageError(format!("unknown command '{other}'"))),
        },
        "reproduce" => parse_reproduce(rest),
        "sweep" => parse_sweep(rest),
        "sensitivity" => parse_sensitivity(rest),
        "safety" => parse_safety(rest),
        other if other.starts_with('-') => Err(UsageError(format!(
            "unexpected option '{other}' before a command (try `gic --help`)"
        ))),
        other => Err(UsageError(format!(
            "unknown command '{other}' (expected reproduce, sweep, sensitivity, safety or help)"
        ))),
    }
}

/// Splits `--flag=value` / `--flag value` pairs; yields (flag, value) or a help request.
struct Flags<'a> {
    cmd: &'static str,
    args: std::slice::Iter<'a, String>,
}

enum Item {
    Help,
    Flag(String, String),
}

impl Flags<'_> {
    fn next_item(&mut self, valued: &[&str]) -> Result<Option<Item>, UsageError> {
        let Some(arg) = self.args.next() else {
            return Ok(None);
        };
        if arg == "-h" || arg == "--help" {
            return Ok(Some(Item::Help));
        }
        if !arg.starts_with("--") {
            return Err(UsageError(format!(
                "unexpected argument '{arg}' for `gic {}` (see `gic {} --help`)",
                self.cmd, self.cmd
            )));
        }
        let (name, inline) = match arg.split_once('=') {
            Some((n, v)) => (n.to_string(), Some(v.to_string())),
            None => (arg.clone(), None),
        };
        if !valued.contains(&name.as_str()) {
            return Err(UsageError(format!(
                "unknown option '{name}' for `gic {}` (see `gic {} --help`)",
                self.cmd, self.cmd
            )));
        }
        let value = match inline {
            Some(v) => v,
            None => match self.args.next() {
                Some(v) => v.clone(),
                None => return Err(UsageError(format!("option '{name}' needs a value"))),
            },
        };
        Ok(Some(Item::Flag(name, value)))
    }
}

fn parse_f64(name: &str, value: &str, what: &str) -> Result<f64, UsageError> {
    match value.parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 => Ok(x),
        _ => Err(UsageError(format!(
            "invalid value '{value}' for '{name}': expected {what}"
        ))),
    }
}

fn parse_out(value: &str) -> Result<PathBuf, UsageError> {
    if value.is_empty() {
        Err(UsageError(
            "invalid value '' for '--out': expected a folder path".into(),
        ))
    } else {
        Ok(PathBuf::from(value))
    }
}

/// Applies a shared simulation flag; `Ok(false)` if `name` is not one.
fn sim_flag(sim: &mut SimSettings, name: &str, value: &str) -> Result<bool, UsageError> {
    match name {
        "--period" => {
            sim.period = parse_f64(name, value, "a positive number of seconds")?;
            // Metrics are sampled every 10 ms, so the hold must tile that interval.
            let per_sample = 0.01 / sim.period;
            if per_sample < 0.5 || (per_sample - per_sample.round()).abs() > 1e-9 * per_sample {
                return Err(UsageError(format!(
                    "invalid value '{value}' for '--period': must divide 0.01 s (e.g. 0.0005, 0.001, 0.002)"
                )));
            }
        }
        "--rtol" => sim.rtol = parse_f64(name, value, "a positive tolerance")?,
        "--atol" => sim.atol = parse_f64(name, value, "a positive tolerance")?,
        _ => return Ok(false),
    }
    Ok(true)
}

const SIM_FLAGS: [&str; 3] = ["--period", "--rtol", "--atol"];

fn parse_reproduce(rest: &[String]) -> Result<Command, UsageError> {
    let mut opts = ReproduceOpts {
        out: PathBuf::from("results"),
        sim: SimSettings::default(),
    };
    let mut flags = Flags {
        cmd: "reproduce",
        args: rest.iter(),
    };
    let valued: Vec<&str> = ["--out"].into_iter().chain(SIM_FLAGS).collect();
    while let Some(item) = flags.next_item(&valued)? {
        match item {
            Item::Help => return Ok(Command::Help(HELP_REPRODUCE)),
            Item::Flag(name, value) => {
                if name == "--out" {
                    opts.out = parse_out(&value)?;
                } else {
                    sim_flag(&mut opts.sim, &name, &value)?;
                }
            }
        }
    }
    Ok(Command::Reproduce(opts))
}

fn parse_sweep(rest: &[String]) -> Result<Command, UsageError> {
    let mut opts = SweepOpts {
        n: 200,
        seed: DEFAULT_SEED,
        out: PathBuf::from("results"),
        model: "ur5e-seo2024".into(),
        duration: 10.0,
        sim: SimSettings::default(),
    };
    let mut flags = Flags {
        cmd: "sweep",
        args: rest.iter(),
    };
    let valued: Vec<&str> = ["--n", "--seed", "--out", "--model", "--duration"]
        .into_iter()
        .chain(SIM_FLAGS)
        .collect();
    while let Some(item) = flags.next_item(&valued)? {
        match item {
            Item::Help => return Ok(Command::Help(HELP_SWEEP)),
            Item::Flag(name, value) => match name.as_str() {
                "--n" => {
                    opts.n = match value.parse::<usize>() {
                        Ok(n) if (1..=100_000).contains(&n) => n,
                        _ => {
                            return Err(UsageError(format!(
                        "invalid value '{value}' for '--n': expected an integer from 1 to 100000"
                    )))
                        }
                    }
                }
                "--seed" => {
                    opts.seed = value.parse::<u64>().map_err(|_| {
                        UsageError(format!(
                            "invalid value '{value}' for '--seed': expected a non-negative integer"
                        ))
                    })?
                }
                "--out" => opts.out = parse_out(&value)?,
                "--model" => {
                    if value != "ur5e-seo2024" && value != "ur5e" {
                        return Err(UsageError(format!(
                            "invalid value '{value}' for '--model': expected ur5e-seo2024 or ur5e"
                        )));
                    }
                    opts.model = value;
                }
                "--duration" => {
                    opts.duration = parse_f64(&name, &value, "a positive number of seconds")?;
                    if opts.duration > 600.0 {
                        return Err(UsageError(format!(
                            "invalid value '{value}' for '--duration': at most 600 s"
                        )));
                    }
                    // The recorder samples every 10 ms: a run must end on a sample.
                    let samples = opts.duration / 0.01;
                    if (samples - samples.round()).abs() > 1e-9 * samples.max(1.0) {
                        return Err(UsageError(format!(
                            "invalid value '{value}' for '--duration': must be a multiple of 0.01 s"
                        )));
                    }
                }
                _ => {
                    sim_flag(&mut opts.sim, &name, &value)?;
                }
            },
        }
    }
    Ok(Command::Sweep(opts))
}

fn parse_sensitivity(rest: &[String]) -> Result<Command, UsageError> {
    let mut opts = SensitivityOpts {
        out: PathBuf::from("results"),
    };
    let mut flags = Flags {
        cmd: "sensitivity",
        args: rest.iter(),
    };
    while let Some(item) = flags.next_item(&["--out"])? {
        match item {
            Item::Help => return Ok(Command::Help(HELP_SENSITIVITY)),
            Item::Flag(_, value) => opts.out = parse_out(&value)?,
        }
    }
    Ok(Command::Sensitivity(opts))
}

fn parse_safety(rest: &[String]) -> Result<Command, UsageError> {
    let mut opts = SafetyOpts {
        out: PathBuf::from("results"),
    };
    let mut flags = Flags {
        cmd: "safety",
        args: rest.iter(),
    };
    while let Some(item) = flags.next_item(&["--out"])? {
        match item {
            Item::Help => return Ok(Command::Help(HELP_SAFETY)),
            Item::Flag(_, value) => opts.out = parse_out(&value)?,
        }
    }
    Ok(Command::Safety(opts))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(args: &[&str]) -> Result<Command, UsageError> {
        parse(args.iter().copied())
    }

    #[test]
    fn defaults_and_values() {
        match p(&["reproduce"]).unwrap() {
            Command::Reproduce(o) => {
                assert_eq!(o.out, PathBuf::from("results"));
                assert_eq!(o.sim, SimSettings::default());
            }
            c => panic!("{c:?}"),
        }
        match p(&["reproduce", "--out=x", "--period", "0.002", "--rtol=1e-6"]).unwrap() {
            Command::Reproduce(o) => {
                assert_eq!(o.out, PathBuf::from("x"));
                assert_eq!(o.sim.period, 0.002);
                assert_eq!(o.sim.rtol, 1e-6);
                assert_eq!(o.sim.atol, 1e-12);
            }
            c => panic!("{c:?}"),
        }
        match p(&["sweep", "--n", "7", "--seed", "9", "--model", "ur5e"]).unwrap() {
            Command::Sweep(o) => {
                assert_eq!((o.n, o.seed, o.model.as_str()), (7, 9, "ur5e"));
                assert_eq!(o.duration, 10.0);
            }
            c => panic!("{c:?}"),
        }
    }

    #[test]
    fn help_per_subcommand() {
        assert_eq!(p(&[]).unwrap(), Command::Help(HELP_MAIN));
        assert_eq!(p(&["--help"]).unwrap(), Command::Help(HELP_MAIN));
        assert_eq!(
            p(&["reproduce", "--help"]).unwrap(),
            Command::Help(HELP_REPRODUCE)
        );
        assert_eq!(p(&["sweep", "-h"]).unwrap(), Command::Help(HELP_SWEEP));
        assert_eq!(
            p(&["help", "sensitivity"]).unwrap(),
            Command::Help(HELP_SENSITIVITY)
        );
        assert_eq!(
            p(&["safety", "--help"]).unwrap(),
            Command::Help(HELP_SAFETY)
        );
        assert_eq!(p(&["help", "safety"]).unwrap(), Command::Help(HELP_SAFETY));
        assert!(HELP_MAIN.contains("\n  safety "));
    }

    #[test]
    fn safety_takes_only_an_output_folder() {
        assert_eq!(
            p(&["safety"]).unwrap(),
            Command::Safety(SafetyOpts {
                out: PathBuf::from("results")
            })
        );
        assert_eq!(
            p(&["safety", "--out=x/y"]).unwrap(),
            Command::Safety(SafetyOpts {
                out: PathBuf::from("x/y")
            })
        );
        let e = |a: &[&str]| p(a).unwrap_err().0;
        assert!(e(&["safety", "--period", "0.001"]).contains("unknown option '--period'"));
        assert!(e(&["safety", "--out"]).contains("needs a value"));
        assert!(e(&["safety", "--out", ""]).contains("expected a folder path"));
        assert!(e(&["safety", "now"]).contains("unexpected argument 'now'"));
    }

    #[test]
    fn errors_name_the_problem() {
        let e = |a: &[&str]| p(a).unwrap_err().0;
        assert!(e(&["reproduce", "--bogus"]).contains("unknown option '--bogus'"));
        assert!(e(&["reproduce", "--period", "-1"]).contains("invalid value '-1'"));
        assert!(e(&["reproduce", "--period", "nan"]).contains("invalid value 'nan'"));
        assert!(e(&["reproduce", "--period"]).contains("needs a value"));
        assert!(e(&["reproduce", "--period", "0.003"]).contains("must divide 0.01"));
        assert!(e(&["reproduce", "--period", "0.02"]).contains("must divide 0.01"));
        assert!(p(&["reproduce", "--period", "0.0005"]).is_ok());
        assert!(p(&["reproduce", "--period", "1e-5"]).is_ok());
        assert!(e(&["sweep", "--n", "0"]).contains("'--n'"));
        assert!(e(&["sweep", "--n", "abc"]).contains("'--n'"));
        assert!(e(&["sweep", "--seed", "-3"]).contains("'--seed'"));
        assert!(e(&["sweep", "--model", "kuka"]).contains("'--model'"));
        assert!(e(&["sweep", "--out", "x", "extra"]).contains("unexpected argument 'extra'"));
        assert!(e(&["frobnicate"]).contains("unknown command 'frobnicate'"));
        assert!(e(&["sensitivity", "--period", "0.001"]).contains("unknown option"));
        for a in [&["reproduce", "--x"][..], &["sweep", "--n", "q"], &["nope"]] {
            assert!(!e(a).contains('\n'));
        }
    }
}
