//! `gic safety`: the safety layer ([`SafeController`]) against the plain
//! laws at UR's 500 Hz with the UR5e's limits (REFERENCE §7).
//!
//! Three cases (the paper's regulation and tracking cases, and a joint path
//! through the wrist singularity) × the three controllers × {plain, safe},
//! on the `ur5e` model (official link table + armature) with ideal
//! actuators: the plant applies whatever is commanded, so a plain run shows
//! what the law asks of the motors. Every command is recorded (samples every
//! hold period).
//!
//! A plain run that the controller refuses or that diverges is a result:
//! its kind and time are reported, with its samples up to the failure. To
//! keep them, a run advances in chunks of [`CHUNK`] seconds, each continuing
//! from the last state along the time-shifted trajectory, so a failure loses
//! at most one chunk of samples. The integrator restarts at every hold
//! interval anyway (only its step-size hint restarts per chunk), so chunking
//! changes the trajectory at rounding level only.
//!
//! For the safe runs the layer's [`SafeStep`] is recomputed at every sample
//! (`evaluate` without a previous torque: `Limits::ur5e()` has no rate
//! limit), which gives the feed-forward weight, the damping scale and the
//! saturation and clamp flags of every command.

use super::args::{Law, Model, SafetyOpts, SimSettings};
use super::format::{controller_label, sig4, to_json_lines, CONTROLLERS};
use super::metrics;
use super::outdir::Staging;
use super::plot::{self, clip_y, Kind, Legend, Panel, Series, Style};
use super::runs;
use super::Failure;
use gic::control::{ControlError, Desired, Limits, SafeController, SafeStep};
use gic::nalgebra::Vector6;
use gic::robot::SerialArm;
use gic::sim::{
    paper, simulate_arm, ArmController, Divergence, JointPath, Recording, Sample, SimConfig,
    SimError, Trajectory,
};
use rayon::prelude::*;
use serde::Serialize;
use std::fmt::Write;
use std::time::Instant;

/// Control period [s]: UR's `direct_torque` runs at 500 Hz.
pub const PERIOD: f64 = 0.002;
/// Recording period [s]: every command.
pub const SAMPLE_PERIOD: f64 = PERIOD;
/// Length of one simulator call [s] (see the module docs).
pub const CHUNK: f64 = 0.02;
/// Case names, in table order.
pub const CASES: [&str; 3] = ["regulation", "tracking", "wrist-crossing"];
/// Duration of the wrist-crossing joint path [s]; the run lasts 1 s longer.
pub const WRIST_PATH_DURATION: f64 = 2.0;
/// Model of every run (official UR5e link table + armature).
pub const MODEL: Model = Model::Ur5e;

/// End of the wrist-crossing joint path: from the paper's `q0` (q₅ = −0.5)
/// to q₅ = +0.5, crossing q₅ = 0 at t = 1 s (`tests/sim_safety.rs`).
pub fn wrist_end() -> Vector6<f64> {
    Vector6::new(0.4, -0.7, 0.6, 0.4, 0.5, 0.4)
}

/// Simulated time of a case [s].
pub fn duration(case: &str) -> f64 {
    if case == "wrist-crossing" {
        WRIST_PATH_DURATION + 1.0
    } else {
        paper::DURATION
    }
}

/// Heading of a case in the report.
fn case_title(case: &str) -> String {
    match case {
        "regulation" => format!(
            "regulation (the paper's: rotation error π − 0.01, {} s)",
            duration(case)
        ),
        "tracking" => format!(
            "tracking (the paper's 2 s cubic, {} s)",
            duration(case)
        ),
        _ => format!(
            "wrist crossing (joint path q0 → (0.4, −0.7, 0.6, 0.4, 0.5, 0.4) over {} s, q5 = 0 at t = 1 s; {} s)",
            WRIST_PATH_DURATION,
            duration(case)
        ),
    }
}

/// Short name of a case for plot titles.
fn case_short(case: &str) -> &'static str {
    match case {
        "regulation" => "regulation",
        "tracking" => "tracking",
        _ => "wrist crossing",
    }
}

/// The desired motion of a case.
pub fn trajectory(case: &str, arm: &SerialArm<6>) -> Result<Box<dyn Trajectory>, String> {
    match case {
        "wrist-crossing" => JointPath::new(arm, paper::q0(), wrist_end(), WRIST_PATH_DURATION)
            .map(|p| Box::new(p) as Box<dyn Trajectory>)
            .map_err(|e| format!("wrist-crossing path: {e}")),
        other => Ok(runs::scenario(other, arm)),
    }
}

/// `inner` seen from `t0`: `desired(t) = inner.desired(t0 + t)`.
struct Shifted<'a> {
    inner: &'a dyn Trajectory,
    t0: f64,
}

impl Trajectory for Shifted<'_> {
    fn desired(&self, t: f64) -> Desired {
        self.inner.desired(self.t0 + t)
    }
}

/// Why a run stopped before its end.
#[derive(Debug, Clone, PartialEq)]
pub struct Stop {
    /// Machine-readable kind (`ill_conditioned_jacobian`, `diverged_joint_speed`, …).
    pub kind: &'static str,
    /// Simulated time of the failure [s].
    pub t: f64,
    /// What the simulator or controller reported (without its time).
    pub detail: String,
    /// For a divergence: the joint (0-based) and the value (rad/s or N·m)
    /// that crossed the simulator's bound.
    pub crossing: Option<(usize, f64)>,
}

impl Stop {
    /// The kind in words.
    fn words(&self) -> &'static str {
        match self.kind {
            "ill_conditioned_jacobian" => "controller refused: J_b ill-conditioned",
            "controller_error" => "controller refused the state",
            "diverged_joint_speed" => "diverged: joint speed past the simulator's bound",
            "diverged_torque" => "diverged: command past the simulator's torque bound",
            "robot_error" => "arm model refused the state",
            "step_size_too_small" => "integrator step below its floor",
            "max_steps_exceeded" => "integrator step budget used up",
            "non_finite" => "state became NaN or infinite",
            "joint_range" => "a joint left its range",
            _ => "invalid configuration",
        }
    }
}

/// The failure of a chunk that started at `t0`.
fn stop(t0: f64, e: &SimError) -> Stop {
    let (kind, detail) = match e {
        SimError::Control {
            error: error @ ControlError::IllConditionedJacobian { .. },
            ..
        } => ("ill_conditioned_jacobian", error.to_string()),
        SimError::Control { error, .. } => ("controller_error", error.to_string()),
        SimError::Diverged {
            quantity,
            joint,
            value,
            bound,
            ..
        } => {
            let (kind, what, unit) = match quantity {
                Divergence::JointSpeed => ("diverged_joint_speed", "speed", "rad/s"),
                Divergence::Torque => ("diverged_torque", "commanded torque", "N·m"),
            };
            (
                kind,
                format!(
                    "J{} {what} {} {unit} beyond the bound {} {unit}",
                    joint + 1,
                    sig4(*value),
                    sig4(*bound)
                ),
            )
        }
        SimError::Robot { error, .. } => ("robot_error", error.to_string()),
        SimError::StepSizeTooSmall { h, .. } => (
            "step_size_too_small",
            format!("step size {h:e} below the minimum"),
        ),
        SimError::MaxStepsExceeded { steps, .. } => {
            ("max_steps_exceeded", format!("more than {steps} steps"))
        }
        SimError::NonFinite { .. } => ("non_finite", "NaN or infinity in the state".into()),
        SimError::InvalidConfig(why) => ("invalid_config", (*why).to_string()),
        SimError::JointRange { .. } => ("joint_range", e.to_string()),
    };
    let crossing = match e {
        SimError::Diverged { joint, value, .. } => Some((*joint, *value)),
        _ => None,
    };
    Stop {
        kind,
        t: t0 + e.time().unwrap_or(0.0),
        detail,
        crossing,
    }
}

/// The samples of a run, and why it stopped early if it did.
struct Trace {
    samples: Vec<Sample>,
    stop: Option<Stop>,
}

/// Runs `law` from the paper's `q0` at rest for `duration` seconds in chunks
/// of [`CHUNK`] (see the module docs); a chunk that fails is run again one
/// hold period at a time, so the samples up to the failing command are kept.
fn simulate(
    arm: &SerialArm<6>,
    law: &dyn ArmController,
    trajectory: &dyn Trajectory,
    duration: f64,
) -> Trace {
    let chunk_cfg = runs::config(&settings(), Some(PERIOD), CHUNK, SAMPLE_PERIOD);
    let hold_cfg = runs::config(&settings(), Some(PERIOD), PERIOD, SAMPLE_PERIOD);
    let per_chunk = (CHUNK / PERIOD).round() as usize;
    let n_chunks = (duration / CHUNK).round().max(1.0) as usize;
    let mut samples: Vec<Sample> = Vec::with_capacity(n_chunks * per_chunk + 1);
    let mut state = (paper::q0(), Vector6::zeros());
    for k in 0..n_chunks {
        let t0 = k as f64 * CHUNK;
        if let Err(e) = advance(
            arm,
            law,
            trajectory,
            t0,
            &chunk_cfg,
            &mut state,
            &mut samples,
        ) {
            // Replay the chunk hold by hold from its start: same states, same
            // commands, up to the one that failed.
            let mut replay = state;
            for j in 0..per_chunk {
                let tj = t0 + j as f64 * PERIOD;
                if let Err(e) = advance(
                    arm,
                    law,
                    trajectory,
                    tj,
                    &hold_cfg,
                    &mut replay,
                    &mut samples,
                ) {
                    return Trace {
                        samples,
                        stop: Some(stop(tj, &e)),
                    };
                }
            }
            // The replay got through (a marginal failure that the restarted
            // step-size hint avoided): report the original error.
            return Trace {
                samples,
                stop: Some(stop(t0, &e)),
            };
        }
    }
    Trace {
        samples,
        stop: None,
    }
}

/// One simulator call from `state` at absolute time `t0`; appends its
/// samples (all but the first after the first call, which repeats the
/// previous call's last) and moves `state` to the end.
fn advance(
    arm: &SerialArm<6>,
    law: &dyn ArmController,
    trajectory: &dyn Trajectory,
    t0: f64,
    cfg: &SimConfig,
    state: &mut (Vector6<f64>, Vector6<f64>),
    samples: &mut Vec<Sample>,
) -> Result<(), SimError> {
    let shifted = Shifted {
        inner: trajectory,
        t0,
    };
    let rec = simulate_arm(arm, law, &shifted, &state.0, &state.1, cfg)?;
    let offset = samples.last().map_or(0.0, |s| s.dissipated);
    let skip = usize::from(!samples.is_empty());
    for mut s in rec.samples.into_iter().skip(skip) {
        s.t += t0;
        s.dissipated += offset;
        samples.push(s);
    }
    if let Some(last) = samples.last() {
        *state = (last.q, last.qd);
    }
    Ok(())
}

struct Job {
    case: &'static str,
    controller: Law,
    safe: bool,
}

struct Outcome {
    job: Job,
    trace: Trace,
    /// The layer's step at every sample (safe runs; empty for plain ones).
    steps: Vec<SafeStep>,
    /// Samples at which `evaluate` failed or its torque differed from the
    /// recorded command (both should be 0).
    inconsistent: usize,
}

fn settings() -> SimSettings {
    SimSettings {
        period: PERIOD,
        ..SimSettings::default()
    }
}

fn execute(job: Job) -> Result<Outcome, String> {
    let arm = runs::arm(MODEL);
    let controller = runs::controller(job.controller)?;
    let traj = trajectory(job.case, &arm)?;
    let dur = duration(job.case);
    if !job.safe {
        let trace = simulate(&arm, &controller, traj.as_ref(), dur);
        return Ok(Outcome {
            job,
            trace,
            steps: Vec::new(),
            inconsistent: 0,
        });
    }
    let safe = SafeController::new(controller, Limits::ur5e(), PERIOD)
        .map_err(|e| format!("safety layer for {}: {e}", job.controller))?;
    let trace = simulate(&arm, &safe, traj.as_ref(), dur);
    let mut steps = Vec::with_capacity(trace.samples.len());
    let mut inconsistent = 0;
    for s in &trace.samples {
        match safe.evaluate(&arm, &s.q, &s.qd, &traj.desired(s.t), None) {
            Ok(step) => {
                if step.tau != s.tau {
                    inconsistent += 1;
                }
                steps.push(step);
            }
            Err(_) => inconsistent += 1,
        }
    }
    Ok(Outcome {
        job,
        trace,
        steps,
        inconsistent,
    })
}

/// A peak over the samples: ratio, joint (0-based) and time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    /// `maxᵢ |xᵢ| / limitᵢ`.
    pub ratio: f64,
    /// Joint of the peak, 0-based.
    pub joint: usize,
    /// Time of the peak [s].
    pub t: f64,
}

/// Largest `|x(s)ᵢ| / limitᵢ` over the samples and joints (NaN-aware: a NaN
/// entry is the peak).
fn peak(samples: &[Sample], limit: &Vector6<f64>, x: fn(&Sample) -> Vector6<f64>) -> Option<Peak> {
    let mut best: Option<Peak> = None;
    for s in samples {
        let v = x(s);
        for i in 0..6 {
            let r = v[i].abs() / limit[i];
            let better = match best {
                None => true,
                Some(b) => r > b.ratio || (r.is_nan() && !b.ratio.is_nan()),
            };
            if better {
                best = Some(Peak {
                    ratio: r,
                    joint: i,
                    t: s.t,
                });
            }
        }
    }
    best
}

/// One row of the report.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Case name.
    pub case: &'static str,
    /// Controller.
    pub controller: Law,
    /// Wrapped in the safety layer?
    pub safe: bool,
    /// Why the run stopped early, if it did.
    pub stop: Option<Stop>,
    /// Recorded samples (commands).
    pub samples: usize,
    /// Peak commanded torque over its limit.
    pub torque: Option<Peak>,
    /// Peak joint speed over π rad/s.
    pub speed: Option<Peak>,
    /// `‖p − p_d‖` at the end [m]; NaN if the run stopped.
    pub final_position_error: f64,
    /// Rotation error angle at the end [rad]; NaN if the run stopped.
    pub final_rotation_error: f64,
    /// As `reproduce` (rotation < 0.01 rad and position < 1 mm from then on).
    pub convergence_time: Option<f64>,
    /// Safe runs: smallest feed-forward weight.
    pub min_feedforward_weight: Option<f64>,
    /// Safe runs: smallest damping scale.
    pub min_damping_scale: Option<f64>,
    /// Safe runs: commands at which the torque limits acted.
    pub saturated_steps: Option<usize>,
    /// Safe runs: commands with a clamp.
    pub clamped_steps: Option<usize>,
    /// Safe runs: samples whose recomputed step failed or disagreed with the
    /// recorded command.
    pub inconsistent: usize,
}

impl Row {
    /// A safe run that completed with every command within the limits.
    pub fn safe_and_sound(&self) -> bool {
        self.stop.is_none() && self.inconsistent == 0 && self.torque.is_some_and(|p| p.ratio <= 1.0)
    }
}

fn summarize(o: &Outcome) -> Row {
    let limits = Limits::ur5e();
    let s = &o.trace.samples;
    let done = o.trace.stop.is_none();
    let last = s.last().filter(|_| done);
    let points = runs::points(&Recording {
        samples: s.clone(),
        range_stops: Vec::new(),
    });
    let min = |f: fn(&SafeStep) -> f64| {
        (!o.steps.is_empty()).then(|| o.steps.iter().map(f).fold(f64::INFINITY, f64::min))
    };
    let count = |f: fn(&SafeStep) -> bool| {
        o.job
            .safe
            .then(|| o.steps.iter().filter(|st| f(st)).count())
    };
    // A command or speed that crossed the simulator's bound counts too.
    let with_crossing = |p: Option<Peak>, kind: &str, limit: &Vector6<f64>| {
        let Some(stop) = o.trace.stop.as_ref().filter(|st| st.kind == kind) else {
            return p;
        };
        let Some((joint, value)) = stop.crossing else {
            return p;
        };
        let r = value.abs() / limit[joint];
        match p {
            Some(p) if p.ratio >= r => Some(p),
            _ => Some(Peak {
                ratio: r,
                joint,
                t: stop.t,
            }),
        }
    };
    Row {
        case: o.job.case,
        controller: o.job.controller,
        safe: o.job.safe,
        stop: o.trace.stop.clone(),
        samples: s.len(),
        torque: with_crossing(
            peak(s, limits.torque(), |s| s.tau),
            "diverged_torque",
            limits.torque(),
        ),
        speed: with_crossing(
            peak(s, limits.joint_speed(), |s| s.qd),
            "diverged_joint_speed",
            limits.joint_speed(),
        ),
        final_position_error: last.map_or(f64::NAN, |l| l.position_error.norm()),
        final_rotation_error: last.map_or(f64::NAN, |l| l.rotation_error_angle),
        convergence_time: if done {
            metrics::convergence_time(&points, metrics::ROT_TOL, metrics::POS_TOL)
        } else {
            None
        },
        min_feedforward_weight: min(|st| st.feedforward_weight),
        min_damping_scale: min(|st| st.damping_scale),
        saturated_steps: count(|st| st.saturated),
        clamped_steps: count(|st| st.clamped),
        inconsistent: o.inconsistent,
    }
}

fn law(safe: bool) -> &'static str {
    if safe {
        "safe"
    } else {
        "plain"
    }
}

fn peak_at(p: Option<Peak>) -> (String, String) {
    match p {
        Some(p) => (sig4(p.ratio), format!("J{}, {:.3} s", p.joint + 1, p.t)),
        None => ("–".into(), "–".into()),
    }
}

fn opt(x: Option<f64>) -> String {
    x.map_or("–".into(), sig4)
}

/// The Markdown report: one table per case.
pub fn markdown(rows: &[Row]) -> String {
    let mut md = String::new();
    for case in CASES {
        let _ = writeln!(md, "### {}\n", case_title(case));
        md.push_str(
            "| controller | law | outcome | peak τ/τ_max | at | peak q̇/π | at | final ‖p − p_d‖ [m] | final rotation error [rad] | convergence time [s] | min w | min s | saturated steps | clamped steps |\n\
             |---|---|---|---:|---|---:|---|---:|---:|---:|---:|---:|---:|---:|\n",
        );
        for r in rows.iter().filter(|r| r.case == case) {
            let outcome = match &r.stop {
                None => "completed".to_string(),
                Some(s) => format!("**failed** at {:.3} s: {}", s.t, s.words()),
            };
            let (tq, tq_at) = peak_at(r.torque);
            let (sp, sp_at) = peak_at(r.speed);
            let conv = match (&r.stop, r.convergence_time) {
                (Some(_), _) => "–".into(),
                (None, Some(t)) => format!("{t:.2}"),
                (None, None) => "never".into(),
            };
            let count = |c: Option<usize>| c.map_or("–".into(), |c| format!("{c}/{}", r.samples));
            let _ = writeln!(
                md,
                "| {} | {} | {outcome} | {tq} | {tq_at} | {sp} | {sp_at} | {} | {} | {conv} | {} | {} | {} | {} |",
                controller_label(r.controller),
                law(r.safe),
                if r.stop.is_some() { "–".into() } else { sig4(r.final_position_error) },
                if r.stop.is_some() { "–".into() } else { sig4(r.final_rotation_error) },
                opt(r.min_feedforward_weight),
                opt(r.min_damping_scale),
                count(r.saturated_steps),
                count(r.clamped_steps),
            );
        }
        md.push('\n');
    }
    let failures: Vec<&Row> = rows.iter().filter(|r| r.stop.is_some()).collect();
    if !failures.is_empty() {
        md.push_str(
            "Runs that stopped early (their peaks are over the commands before the failure and, \
             for a divergence, the value that crossed the simulator's bound):\n\n",
        );
        for r in failures {
            if let Some(s) = &r.stop {
                let _ = writeln!(
                    md,
                    "- {} {} {}: `{}` at t = {:.4} s: {}",
                    r.case,
                    controller_label(r.controller),
                    law(r.safe),
                    s.kind,
                    s.t,
                    s.detail
                );
            }
        }
        md.push('\n');
    }
    for r in rows.iter().filter(|r| r.inconsistent > 0) {
        let _ = writeln!(
            md,
            "- {} {} safe: at {} samples the recomputed step failed or differed from the recorded command\n",
            r.case,
            controller_label(r.controller),
            r.inconsistent
        );
    }
    md
}

/// One record of `safety.json`; `None` (null) where a value does not apply.
#[derive(Debug, Serialize)]
struct SafetyRecord<'a> {
    case: &'a str,
    controller: &'a str,
    law: &'a str,
    completed: bool,
    failure_kind: Option<&'a str>,
    failure_time: Option<f64>,
    failure_detail: Option<&'a str>,
    samples: usize,
    peak_torque_ratio: Option<f64>,
    peak_torque_joint: Option<usize>,
    peak_torque_time: Option<f64>,
    peak_speed_ratio: Option<f64>,
    peak_speed_joint: Option<usize>,
    peak_speed_time: Option<f64>,
    final_position_error: f64,
    final_rotation_error: f64,
    convergence_time: Option<f64>,
    min_feedforward_weight: Option<f64>,
    min_damping_scale: Option<f64>,
    saturated_steps: Option<usize>,
    clamped_steps: Option<usize>,
}

/// `safety.json`: one record per row (joints 1-based); `null` where a value
/// does not apply, and for a non-finite number.
pub fn json(rows: &[Row]) -> String {
    let records: Vec<SafetyRecord<'_>> = rows
        .iter()
        .map(|r| SafetyRecord {
            case: r.case,
            controller: r.controller.name(),
            law: law(r.safe),
            completed: r.stop.is_none(),
            failure_kind: r.stop.as_ref().map(|s| s.kind),
            failure_time: r.stop.as_ref().map(|s| s.t),
            failure_detail: r.stop.as_ref().map(|s| s.detail.as_str()),
            samples: r.samples,
            peak_torque_ratio: r.torque.map(|p| p.ratio),
            peak_torque_joint: r.torque.map(|p| p.joint + 1),
            peak_torque_time: r.torque.map(|p| p.t),
            peak_speed_ratio: r.speed.map(|p| p.ratio),
            peak_speed_joint: r.speed.map(|p| p.joint + 1),
            peak_speed_time: r.speed.map(|p| p.t),
            final_position_error: r.final_position_error,
            final_rotation_error: r.final_rotation_error,
            convergence_time: r.convergence_time,
            min_feedforward_weight: r.min_feedforward_weight,
            min_damping_scale: r.min_damping_scale,
            saturated_steps: r.saturated_steps,
            clamped_steps: r.clamped_steps,
        })
        .collect();
    to_json_lines(&records)
}

/// Controller shown in the torque and speed plots.
const PLOTTED: Law = Law::Gic2;

fn find<'a>(
    outcomes: &'a [Outcome],
    case: &str,
    controller: Law,
    safe: bool,
) -> Option<&'a Outcome> {
    outcomes
        .iter()
        .find(|o| o.job.case == case && o.job.controller == controller && o.job.safe == safe)
}

/// Two horizontal lines at `±level` over `[0, t_end]`, one legend entry.
fn limit_lines(label: String, level: f64, t_end: f64) -> Series {
    Series {
        label,
        style: Style::Limit,
        segments: vec![
            vec![(0.0, level), (t_end, level)],
            vec![(0.0, -level), (t_end, -level)],
        ],
        kind: Kind::Line,
    }
}

fn run_title(case: &str, o: Option<&Outcome>, safe: bool) -> String {
    let head = format!(
        "{}, {} {}",
        case_short(case),
        controller_label(PLOTTED),
        law(safe)
    );
    match o.and_then(|o| o.trace.stop.as_ref()) {
        Some(s) => format!("{head} (stopped at {:.2} s)", s.t),
        None => head,
    }
}

/// Per-joint curves of `x(s)[j]` for `joints`, clipped to `±clip`.
fn joint_series(
    o: Option<&Outcome>,
    joints: std::ops::Range<usize>,
    clip: f64,
    x: fn(&Sample) -> Vector6<f64>,
) -> Vec<Series> {
    let Some(o) = o else { return Vec::new() };
    joints
        .enumerate()
        .map(|(k, j)| Series {
            label: format!("J{}", j + 1),
            style: Style::Palette(k as u8),
            segments: clip_y(
                &o.trace
                    .samples
                    .iter()
                    .map(|s| (s.t, x(s)[j]))
                    .collect::<Vec<_>>(),
                -clip,
                clip,
            ),
            kind: Kind::Line,
        })
        .collect()
}

/// A vertical line at the time a run stopped, spanning `±clip`.
fn stop_marker(o: Option<&Outcome>, clip: f64) -> Option<Series> {
    let stop = o?.trace.stop.as_ref()?;
    let label = match (stop.kind, stop.crossing) {
        ("diverged_torque", Some((j, v))) => {
            format!("stopped: J{} command {} N·m", j + 1, sig4(v))
        }
        ("diverged_joint_speed", Some((j, v))) => {
            format!("stopped: J{} speed {} rad/s", j + 1, sig4(v))
        }
        (kind, _) => format!("stopped: {kind}"),
    };
    Some(Series::line(
        label,
        Style::Reference,
        vec![(stop.t, -clip), (stop.t, clip)],
    ))
}

/// Torque of [`PLOTTED`], plain and safe, per joint group, with the limits;
/// the axis spans twice the limit and curves beyond it are cut there.
fn torque_panels(case: &str, outcomes: &[Outcome]) -> Vec<Panel> {
    let t_end = duration(case);
    let mut panels = Vec::new();
    for (joints, limit, group) in [(0..3, 150.0, "J1–J3"), (3..6, 28.0, "J4–J6")] {
        for safe in [false, true] {
            let o = find(outcomes, case, PLOTTED, safe);
            let mut series = joint_series(o, joints.clone(), 2.0 * limit, |s| s.tau);
            series.push(limit_lines(format!("limit ±{limit} N·m"), limit, t_end));
            series.extend(stop_marker(o, 2.0 * limit));
            panels.push(Panel {
                title: format!("{}: {group}", run_title(case, o, safe)),
                x_label: "time t [s]".into(),
                y_label: format!("τ [N·m], clipped at ±{}", 2.0 * limit),
                series,
                legend: Legend::LowerRight,
                y_range: Some((-2.0 * limit, 2.0 * limit)),
            });
        }
    }
    panels
}

/// Joint speeds of [`PLOTTED`], plain and safe, with ±π; the axis spans
/// `±3π` and curves beyond it are cut there.
fn speed_panels(case: &str, outcomes: &[Outcome]) -> Vec<Panel> {
    let t_end = duration(case);
    let v = Limits::ur5e().joint_speed()[0];
    [false, true]
        .into_iter()
        .map(|safe| {
            let o = find(outcomes, case, PLOTTED, safe);
            let mut series = joint_series(o, 0..6, 3.0 * v, |s| s.qd);
            series.push(limit_lines("limit ±π rad/s".into(), v, t_end));
            series.extend(stop_marker(o, 3.0 * v));
            Panel {
                title: run_title(case, o, safe),
                x_label: "time t [s]".into(),
                y_label: "q̇ [rad/s], clipped at ±3π".into(),
                series,
                legend: Legend::UpperRight,
                y_range: Some((-3.0 * v, 3.0 * v)),
            }
        })
        .collect()
}

/// The safe runs' feed-forward weight and damping scale (every controller),
/// and the conditioning that drives the blend (for [`PLOTTED`]).
fn weight_panels(case: &str, outcomes: &[Outcome]) -> Vec<Panel> {
    let t_end = duration(case);
    let per_controller = |f: fn(&SafeStep) -> f64| -> Vec<Series> {
        CONTROLLERS
            .iter()
            .filter_map(|c| find(outcomes, case, *c, true))
            .map(|o| {
                Series::line(
                    controller_label(o.job.controller),
                    Style::of_controller(o.job.controller),
                    o.trace
                        .samples
                        .iter()
                        .zip(&o.steps)
                        .map(|(s, st)| (s.t, f(st)))
                        .collect(),
                )
            })
            .collect()
    };
    let mut cond = Vec::new();
    let mut c_max = gic::control::DEFAULT_BLEND_ON;
    if let Some(o) = find(outcomes, case, PLOTTED, true) {
        c_max = o
            .steps
            .iter()
            .map(|st| st.conditioning)
            .fold(c_max, f64::max);
        cond.push(Series::line(
            format!("{} safe", controller_label(PLOTTED)),
            Style::of_controller(PLOTTED),
            o.trace
                .samples
                .iter()
                .zip(&o.steps)
                .map(|(s, st)| (s.t, st.conditioning))
                .collect(),
        ));
    }
    cond.push(Series {
        label: format!(
            "blend: w = 1 above {}, 0 below {}",
            gic::control::DEFAULT_BLEND_ON,
            gic::control::DEFAULT_BLEND_OFF
        ),
        style: Style::Limit,
        segments: [
            gic::control::DEFAULT_BLEND_ON,
            gic::control::DEFAULT_BLEND_OFF,
        ]
        .iter()
        .map(|c| vec![(0.0, *c), (t_end, *c)])
        .collect(),
        kind: Kind::Line,
    });
    vec![
        Panel {
            title: format!("{}, safe: feed-forward weight w", case_short(case)),
            x_label: "time t [s]".into(),
            y_label: "w [–]".into(),
            series: per_controller(|st| st.feedforward_weight),
            legend: Legend::LowerRight,
            y_range: Some((-0.05, 1.05)),
        },
        Panel {
            title: format!("{}, safe: damping scale s of K_d", case_short(case)),
            x_label: "time t [s]".into(),
            y_label: "s [–]".into(),
            series: per_controller(|st| st.damping_scale),
            legend: Legend::LowerRight,
            y_range: Some((-0.05, 1.05)),
        },
        Panel {
            title: format!("{}, safe: conditioning of J_b", case_short(case)),
            x_label: "time t [s]".into(),
            y_label: "c(J_b) [–]".into(),
            series: cond,
            // Headroom above the curve for the legend.
            legend: Legend::UpperRight,
            y_range: Some((-0.03 * c_max, 1.5 * c_max)),
        },
    ]
}

/// Runs the comparison; returns the report. Exits non-zero (`Failure::Run`)
/// after writing every output if a safe run failed or exceeded a limit.
pub fn run(opts: &SafetyOpts) -> Result<String, Failure> {
    let start = Instant::now();
    let mut out = Staging::new(&opts.out.out).map_err(Failure::Usage)?;
    let s = settings();
    let l = Limits::ur5e();
    let torques: Vec<String> = l.torque().iter().map(|x| format!("{x}")).collect();
    let header = format!(
        "# Safety layer against the plain laws (`gic safety`)\n\n\
         - Runs: {} cases × {} controllers × plain/safe on the {MODEL} model (official UR5e link table + {} kg·m² \
         armature per joint), the paper's gains, from q0 at rest.\n\
         - Timing: torque computed every {} ms and held (UR's 500 Hz direct_torque rate); adaptive Dormand–Prince 5(4), \
         rtol {:e}, atol {:e}, restarted at every hold interval; every command recorded.\n\
         - Plant: ideal actuators (a plain command beyond the limits is applied as commanded); the simulator stops a run \
         past {} rad/s or a {:e} N·m command.\n\
         - safe: `SafeController::new(law, Limits::ur5e(), {PERIOD})` with its defaults. Limits: torque {} N·m (J1–J3 base, \
         shoulder, elbow; J4–J6 wrists 1–3), speed π rad/s on every joint.\n\
         - Columns: peak τ/τ_max = maxᵢ |τᵢ|/limitᵢ over joints and commands, and where; peak q̇/π = maxᵢ |q̇ᵢ|/π, and where; \
         final errors at the end; convergence time as in `reproduce` (rotation < {} rad and position < {} mm from then on); \
         from `SafeStep` recomputed at every command: min w (feed-forward weight), min s (scale of K_d), saturated steps \
         (the torque limits acted) and clamped steps.\n",
        CASES.len(),
        CONTROLLERS.len(),
        runs::ARMATURE,
        PERIOD * 1e3,
        s.rtol,
        s.atol,
        gic::sim::DEFAULT_MAX_JOINT_SPEED,
        gic::sim::DEFAULT_MAX_TORQUE,
        torques.join(", "),
        metrics::ROT_TOL,
        metrics::POS_TOL * 1e3,
    );
    print!("{header}");

    let jobs: Vec<Job> = CASES
        .iter()
        .flat_map(|&case| {
            CONTROLLERS.iter().flat_map(move |&controller| {
                [false, true].map(|safe| Job {
                    case,
                    controller,
                    safe,
                })
            })
        })
        .collect();
    let outcomes: Vec<Outcome> = jobs
        .into_par_iter()
        .map(execute)
        .collect::<Result<_, _>>()
        .map_err(Failure::Run)?;
    let rows: Vec<Row> = outcomes.iter().map(summarize).collect();

    let table = markdown(&rows);
    let md = format!("{header}\n{table}");
    super::write(&mut out, "safety.md", md.as_bytes())?;
    super::write(&mut out, "safety.json", json(&rows).as_bytes())?;
    for case in CASES {
        let path = out.path(&format!("safety_{case}_torque.svg"));
        plot::write_svg(&path, &torque_panels(case, &outcomes), 2, (640, 380))
            .map_err(Failure::Io)?;
        let path = out.path(&format!("safety_{case}_speed.svg"));
        plot::write_svg(&path, &speed_panels(case, &outcomes), 2, (640, 380))
            .map_err(Failure::Io)?;
        let path = out.path(&format!("safety_{case}_weights.svg"));
        plot::write_svg(&path, &weight_panels(case, &outcomes), 1, (900, 300))
            .map_err(Failure::Io)?;
    }
    let files = out.commit().map_err(Failure::Io)?;
    print!("\n{table}");
    println!(
        "wrote {} files to {} in {:.1} s",
        files.len(),
        opts.out.out.display(),
        start.elapsed().as_secs_f64()
    );

    verdict(&rows).map(|()| md).map_err(Failure::Run)
}

/// `Ok` if every safe run completed with every command within the limits;
/// else one line naming each that did not (plain runs never fail it).
pub fn verdict(rows: &[Row]) -> Result<(), String> {
    let bad: Vec<String> = rows
        .iter()
        .filter(|r| r.safe && !r.safe_and_sound())
        .map(|r| {
            let what = match (&r.stop, r.torque) {
                (Some(s), _) => format!("stopped at t = {:.4} s ({}: {})", s.t, s.kind, s.detail),
                (None, Some(p)) if p.ratio > 1.0 || p.ratio.is_nan() => format!(
                    "peak torque {}× the limit at J{}, t = {:.3} s",
                    sig4(p.ratio),
                    p.joint + 1,
                    p.t
                ),
                (None, None) => "no samples".into(),
                _ => format!("{} inconsistent recomputed steps", r.inconsistent),
            };
            format!("{} {} safe: {what}", r.case, controller_label(r.controller))
        })
        .collect();
    if bad.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "{} safe run(s) failed: {}",
            bad.len(),
            bad.join("; ")
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shifted_trajectory_and_wrist_path() {
        let arm = runs::arm(MODEL);
        let path = trajectory("wrist-crossing", &arm).unwrap();
        let shifted = Shifted {
            inner: path.as_ref(),
            t0: 0.98,
        };
        assert_eq!(shifted.desired(0.02), path.desired(0.98 + 0.02));
        // q5 passes 0 at t = 1 s: the desired pose there is FK at the midpoint.
        let mid = (paper::q0() + wrist_end()) * 0.5;
        assert_eq!(mid[4], 0.0);
        let d = path.desired(1.0).pose;
        let fk = arm.forward_kinematics(&mid);
        assert!((d.translation() - fk.translation()).norm() < 1e-15);
        assert_eq!(duration("wrist-crossing"), 3.0);
        assert_eq!(duration("regulation"), 5.0);
    }

    #[test]
    fn stop_reports_absolute_time_and_kind() {
        let e = SimError::Diverged {
            t: 0.004,
            quantity: Divergence::JointSpeed,
            joint: 5,
            value: -60.0,
            bound: 50.0,
        };
        let s = stop(1.0, &e);
        assert_eq!(s.kind, "diverged_joint_speed");
        assert!((s.t - 1.004).abs() < 1e-15);
        assert!(
            s.detail.starts_with("J6 speed -60.00 rad/s"),
            "{}",
            s.detail
        );
        let e = SimError::Control {
            t: 0.01,
            error: ControlError::NonFiniteInput {
                input: gic::control::ControlInput::Velocity,
                index: 0,
                value: f64::NAN,
            },
        };
        assert_eq!(stop(0.5, &e).kind, "controller_error");
    }

    fn row(safe: bool, ratio: f64, stop: Option<Stop>) -> Row {
        Row {
            case: "tracking",
            controller: Law::Gic2,
            safe,
            stop,
            samples: 3,
            torque: Some(Peak {
                ratio,
                joint: 3,
                t: 0.5,
            }),
            speed: None,
            final_position_error: 0.0,
            final_rotation_error: 0.0,
            convergence_time: None,
            min_feedforward_weight: None,
            min_damping_scale: None,
            saturated_steps: None,
            clamped_steps: None,
            inconsistent: 0,
        }
    }

    #[test]
    fn verdict_fails_only_on_safe_runs() {
        let refused = Stop {
            kind: "ill_conditioned_jacobian",
            t: 1.0,
            detail: "too ill-conditioned".into(),
            crossing: None,
        };
        // Plain runs beyond the limits or stopped are results, not failures.
        assert!(verdict(&[
            row(false, 5.0, None),
            row(false, 0.1, Some(refused.clone()))
        ])
        .is_ok());
        assert!(verdict(&[row(true, 1.0, None)]).is_ok());
        let e =
            verdict(&[row(true, 1.0 + 1e-12, None), row(true, 0.5, Some(refused))]).unwrap_err();
        assert!(
            e.starts_with("2 safe run(s) failed: tracking GIC-2 safe: peak torque"),
            "{e}"
        );
        assert!(e.contains("J4"), "{e}");
        assert!(
            e.contains("stopped at t = 1.0000 s (ill_conditioned_jacobian"),
            "{e}"
        );
        assert!(!e.contains('\n'));
        assert!(verdict(&[row(true, f64::NAN, None)]).is_err());
    }
}
