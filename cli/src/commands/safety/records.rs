//! The reduction of a run to a row, and the report: the Markdown table and
//! the JSON records.

use super::setup::*;
use crate::args::{Law, SafetyOpts, SimSettings};
use crate::format::{controller_label, sig4, to_json_lines, CONTROLLERS};
use gic::control::ControlError;
use gic::nalgebra::SVector;
use gic::sim::{
    Divergence, PoseTolerance, RangeStop, Sample, SimError, CLIP_BRAKE_SHARE, CLIP_K_POSITION,
    CLIP_SOFT_MARGIN,
};
use serde::Serialize;
use std::fmt::Write;

// ===================================================================== //
// Reduction.
// ===================================================================== //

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
pub(super) fn peak<const N: usize>(
    samples: &[Sample<N>],
    limit: &SVector<f64, N>,
    x: impl Fn(&Sample<N>) -> SVector<f64, N>,
) -> Option<Peak> {
    let mut best: Option<Peak> = None;
    for s in samples {
        let v = x(s);
        for i in 0..N {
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

/// The number of contacts with a hard stop in `stops` (in time order, seen
/// at interval boundaries `period` apart): a joint stopped at consecutive
/// boundaries is one contact.
pub fn contacts(stops: &[RangeStop], period: f64) -> usize {
    let mut last: Vec<(usize, f64)> = Vec::new();
    let mut count = 0;
    for s in stops {
        match last.iter_mut().find(|(j, _)| *j == s.joint) {
            Some((_, t)) => {
                if s.t - *t > 1.5 * period {
                    count += 1;
                }
                *t = s.t;
            }
            None => {
                count += 1;
                last.push((s.joint, s.t));
            }
        }
    }
    count
}

/// The settle time: the first of the samples taken every `every` commands
/// (from t = 0) from which the position error stays within
/// [`SETTLE_POSITION`] and the rotation error within [`SETTLE_ROTATION`] to
/// the end; `None` ("never") if the last one is outside, or there are none.
pub fn settle_time<const N: usize>(samples: &[Sample<N>], every: usize) -> Option<f64> {
    let tolerance = PoseTolerance {
        position: SETTLE_POSITION,
        rotation: SETTLE_ROTATION,
    };
    gic::sim::settle_time(samples.iter().step_by(every.max(1)), &tolerance)
}

/// One row of the report: one run.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Case id.
    pub case: String,
    /// Controller.
    pub controller: Law,
    /// Plain, clip or safe.
    pub variant: Variant,
    /// Why the run stopped early, if it did.
    pub stop: Option<Stop>,
    /// Recorded samples (commands).
    pub samples: usize,
    /// Peak commanded torque over its limit.
    pub torque: Option<Peak>,
    /// Peak applied torque (after the robot's gravity compensation and the
    /// actuators' clip) over its limit.
    pub applied: Option<Peak>,
    /// Peak joint speed over its limit.
    pub speed: Option<Peak>,
    /// Contacts with a hard stop at a range end ([`contacts`]).
    pub range_stops: usize,
    /// Interval boundaries at which a joint was stopped (a joint held
    /// against its stop is stopped at every hold).
    pub range_stop_holds: usize,
    /// The first one: joint (0-based) and time [s].
    pub first_range_stop: Option<(usize, f64)>,
    /// `‖p − p_d‖` at the end [m]; NaN if the run stopped.
    pub final_position_error: f64,
    /// Rotation error angle at the end [rad]; NaN if the run stopped.
    pub final_rotation_error: f64,
    /// [`settle_time`]; `None` if never or the run stopped.
    pub settle_time: Option<f64>,
    /// Safe runs: smallest tank level [J].
    pub min_tank: Option<f64>,
    /// Safe runs: commands at which the governor or a torque limit cut a joint.
    pub governed_steps: Option<usize>,
    /// Safe runs: smallest tank weight.
    pub min_tank_weight: Option<f64>,
    /// Safe runs: smallest feed-forward weight.
    pub min_feedforward_weight: Option<f64>,
    /// Safe runs: smallest damping scale.
    pub min_damping_scale: Option<f64>,
    /// Safe runs: commands with a clamp.
    pub clamped_steps: Option<usize>,
    /// The largest change of the command sent between two commands
    /// ([`command_step`](super::bench::command_step)).
    pub command_step: Option<CommandStep>,
    /// A run-time case's figures (`--runtime`).
    pub change: Option<ChangeFigures>,
    /// Safe runs: samples whose recomputed step failed or disagreed with the
    /// recorded command.
    pub inconsistent: usize,
}

/// The largest change of the command sent `u = τ − G(q)` between two
/// consecutive commands.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CommandStep {
    /// `maxᵢ |Δuᵢ|` (N·m).
    pub size: f64,
    /// With a torque-rate limit `r`: `maxᵢ |Δuᵢ|/(rᵢ·period)`.
    pub ratio: Option<f64>,
}

/// What a run-time case measured on a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChangeFigures {
    /// When the last change was requested [s].
    pub last_request: f64,
    /// Safe runs: the energy paid for the changes [J] (the positive
    /// `change_energy`).
    pub paid: Option<f64>,
    /// Safe runs: how long after the last request the applied target and
    /// gains became the requested ones for good [s] (0: at once).
    pub applied_after: Option<f64>,
    /// Safe runs: the storage identity's relative defect across the changes.
    pub closure: Option<f64>,
    /// With a surface: the normal force at the end [N].
    pub final_force: Option<f64>,
}

/// A safe run's command step may exceed `r·period` by rounding only.
pub const STEP_ROUNDING: f64 = 1e-9;

impl Row {
    /// A run that completed, consistently, with every command within the limits.
    pub fn safe_and_sound(&self) -> bool {
        self.stop.is_none()
            && self.inconsistent == 0
            && self.torque.is_some_and(|p| p.ratio <= 1.0)
            && self.within_rate()
    }

    /// Whether no command step exceeded the torque-rate limit (true without
    /// one).
    pub fn within_rate(&self) -> bool {
        self.command_step
            .and_then(|c| c.ratio)
            .is_none_or(|r| r <= 1.0 + STEP_ROUNDING)
    }

    /// The share of commands the governor acted on (safe runs).
    pub fn governed_share(&self) -> Option<f64> {
        self.governed_steps
            .map(|g| g as f64 / self.samples.max(1) as f64)
    }
}

// ===================================================================== //
// Report.
// ===================================================================== //

/// Three significant digits: fixed in [0.01, 1000), scientific otherwise.
pub(super) fn sig3(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    let a = x.abs();
    if a == 0.0 {
        "0".into()
    } else if (0.01..1000.0).contains(&a) {
        let decimals = (2 - a.log10().floor() as i32).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.2e}")
    }
}

pub(super) fn find<'a>(
    rows: &'a [Row],
    case: &str,
    controller: Law,
    variant: Variant,
) -> Option<&'a Row> {
    rows.iter()
        .find(|r| r.case == case && r.controller == controller && r.variant == variant)
}

/// `plain / clip / safe` of `cell` over the three runs ("–" for a missing one).
pub(super) fn three(
    rows: &[Row],
    case: &str,
    controller: Law,
    cell: impl Fn(&Row) -> String,
) -> String {
    Variant::ALL
        .iter()
        .map(|v| find(rows, case, controller, *v).map_or("–".into(), &cell))
        .collect::<Vec<_>>()
        .join(" / ")
}

pub(super) fn settle_cell(r: &Row) -> String {
    match (&r.stop, r.settle_time) {
        (Some(s), _) => format!("failed at {:.3}", s.t),
        (None, Some(t)) => format!("{t:.2}"),
        (None, None) => "never".into(),
    }
}

pub(super) fn stops_cell(r: &Row) -> String {
    match r.first_range_stop {
        None => "0".into(),
        Some((j, t)) => format!("{} (J{} at {t:.2} s)", r.range_stops, j + 1),
    }
}

pub(super) fn final_cell(r: &Row, x: f64) -> String {
    if r.stop.is_some() {
        "–".into()
    } else {
        sig3(x)
    }
}

/// The Markdown report: one table per case, one row per controller.
pub fn markdown<const N: usize>(setup: &Setup<N>, rows: &[Row]) -> String {
    let mut md = String::new();
    let rated = setup.limits.torque_rate().is_some();
    for case in &setup.cases {
        let id = case.id.as_str();
        let _ = writeln!(md, "### {}\n", case.title);
        md.push_str(
            "| controller | settle plain [s] | settle clip [s] | settle safe [s] | peak τ/τ_max commanded (plain / clip / safe) | \
             peak τ/τ_max applied (plain / clip / safe) | peak q̇/q̇_max (plain / clip / safe) | range stops (plain / clip / safe) | \
             final ‖p − p_d‖ [mm] (plain / clip / safe) | final rotation error [rad] (plain / clip / safe) | \
             safe: min tank [J] | safe: governed | safe: min tank weight |",
        );
        if rated {
            md.push_str(" peak Δ(τ − G)/(r·h) (plain / clip / safe) |");
        }
        md.push_str("\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
        if rated {
            md.push_str("---:|");
        }
        md.push('\n');
        for c in CONTROLLERS {
            let settle = |v: Variant| find(rows, id, c, v).map_or("–".into(), settle_cell);
            let ratio = |p: Option<Peak>| p.map_or("–".into(), |p| sig3(p.ratio));
            let safe = find(rows, id, c, Variant::Safe);
            let safe_opt = |f: fn(&Row) -> Option<f64>, show: fn(f64) -> String| {
                safe.and_then(f).map_or("–".into(), show)
            };
            let _ = write!(
                md,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                controller_label(c),
                settle(Variant::Plain),
                settle(Variant::Clip),
                settle(Variant::Safe),
                three(rows, id, c, |r| ratio(r.torque)),
                three(rows, id, c, |r| ratio(r.applied)),
                three(rows, id, c, |r| ratio(r.speed)),
                three(rows, id, c, stops_cell),
                three(rows, id, c, |r| final_cell(r, r.final_position_error * 1e3)),
                three(rows, id, c, |r| final_cell(r, r.final_rotation_error)),
                safe_opt(|r| r.min_tank, sig3),
                safe_opt(Row::governed_share, |x| format!("{:.1} %", 100.0 * x)),
                safe_opt(|r| r.min_tank_weight, sig3),
            );
            if rated {
                let step = |r: &Row| {
                    r.command_step
                        .and_then(|c| c.ratio)
                        .map_or("–".into(), |x| format!("{x:.4}"))
                };
                let _ = write!(md, " {} |", three(rows, id, c, step));
            }
            md.push('\n');
        }
        md.push('\n');
    }
    md.push_str(&runtime_table(setup, rows));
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
                    "- {} {} {}: `{}` at t = {:.4} s ({}): {}",
                    r.case,
                    controller_label(r.controller),
                    r.variant.name(),
                    s.kind,
                    s.t,
                    s.words(),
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

/// The run-time cases' table (`--runtime`; empty otherwise).
fn runtime_table<const N: usize>(setup: &Setup<N>, rows: &[Row]) -> String {
    let mut md = String::new();
    if setup.cases.iter().all(|c| c.runtime.is_none()) {
        return md;
    }
    md.push_str(
        "## Run-time changes\n\n\
         | case | controller | settled after the last request [s] (plain / clip / safe) | safe: applied = requested after [s] | \
         safe: paid [J] | safe: storage identity defect | largest Δ(τ − G) [N·m] (plain / clip / safe) | final force [N] (plain / clip / safe) |\n\
         |---|---|---:|---:|---:|---:|---:|---:|\n",
    );
    for case in &setup.cases {
        let Some(rt) = &case.runtime else { continue };
        let id = case.id.as_str();
        for c in CONTROLLERS {
            let after = |r: &Row| match (&r.stop, r.settle_time) {
                (Some(s), _) => format!("failed at {:.3}", s.t),
                (None, Some(t)) => format!("{:.2}", (t - rt.last_request).max(0.0)),
                (None, None) => "never".into(),
            };
            let safe = find(rows, id, c, Variant::Safe).and_then(|r| r.change);
            let opt = |x: Option<f64>, show: fn(f64) -> String| x.map_or("–".into(), show);
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {} | {} | {} |",
                case.short,
                controller_label(c),
                three(rows, id, c, after),
                opt(safe.and_then(|f| f.applied_after), |x| format!("{x:.3}")),
                opt(safe.and_then(|f| f.paid), sig3),
                opt(safe.and_then(|f| f.closure), |x| format!("{x:.1e}")),
                three(rows, id, c, |r| r
                    .command_step
                    .map_or("–".into(), |s| sig3(s.size))),
                three(rows, id, c, |r| {
                    r.change
                        .and_then(|f| f.final_force)
                        .map_or("–".into(), sig3)
                }),
            );
        }
    }
    md.push_str(
        "\nSettled after the last request: the settle time (5 mm, 0.05 rad to the requested target) less the time of the \
         last request (the jump, the stiffness step back, the stream's last sample). Applied = requested after: from the last \
         request to the last step whose applied target or gains still differed from the requested ones (`SafeStep::change_pending`). \
         Paid: the energy the changes put into the storage, taken from the tank. Storage identity defect: \
         max |(V + F) before a change − (V + F + change_spill) after| over the steps with a change, over the largest |V + F| \
         of the run. Largest Δ(τ − G): the largest change of the command sent between two commands, from 0.\n\n",
    );
    md
}

/// The plant options, as `gic safety` read them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantOptions {
    /// `--plant-inertia-scale` (1: the model's).
    pub inertia_scale: f64,
    /// `--plant-joint-damping` [N·m·s/rad].
    pub joint_damping: f64,
    /// `--payload` [kg] (0: none).
    pub payload: f64,
    /// `--torque-rate` [N·m/s] (`None`: no rate limit).
    pub torque_rate: Option<f64>,
}

impl PlantOptions {
    pub(super) fn of(opts: &SafetyOpts) -> Self {
        Self {
            inertia_scale: opts.plant_inertia_scale,
            joint_damping: opts.plant_joint_damping,
            payload: opts.payload,
            torque_rate: opts.torque_rate,
        }
    }

    pub(super) fn describe(&self) -> String {
        let mut parts = Vec::new();
        if self.inertia_scale == 1.0 {
            parts.push("the model's own inertia".to_string());
        } else {
            parts.push(format!(
                "inertia {} × the model's (--plant-inertia-scale; the robot compensates its own, scaled, gravity)",
                self.inertia_scale
            ));
        }
        if self.joint_damping > 0.0 {
            parts.push(format!(
                "viscous friction {} N·m·s/rad on every joint (--plant-joint-damping)",
                self.joint_damping
            ));
        }
        if self.payload > 0.0 {
            parts.push(format!(
                "an undeclared {} kg payload {PAYLOAD_OFFSET} m along the flange z axis (--payload; \
                 a uniform {PAYLOAD_RADIUS} m sphere; the robot does not compensate its gravity)",
                self.payload
            ));
        }
        parts.join(", ")
    }
}

/// The torque-rate limit in the header, if any.
fn rate_words<const N: usize>(setup: &Setup<N>) -> String {
    let Some(r) = setup.limits.torque_rate() else {
        return String::new();
    };
    let list = r.iter().map(|x| sig4(*x)).collect::<Vec<_>>().join(", ");
    format!(
        ", torque rate {list} N·m/s (`--torque-rate`, `Limits::with_torque_rate`: the command sent, u = τ − G(q), \
         moves by at most r·h per period). The safe runs call `SafeController::step` once per period (the stateful API, \
         which carries the command sent), each hold integrated as the others; the plain and clip laws know no rate. \
         Column peak Δ(τ − G)/(r·h): the largest maxᵢ |Δuᵢ|/(rᵢ·h) between two commands, from u = 0 before the first \
         (a run exceeding 1 + {STEP_ROUNDING:e} fails the command for a safe run)"
    )
}

pub(super) fn header<const N: usize>(
    setup: &Setup<N>,
    plant: &PlantOptions,
    s: &SimSettings,
) -> String {
    let list = |v: &SVector<f64, N>| v.iter().map(|x| sig4(*x)).collect::<Vec<_>>().join(", ");
    let ranges = setup.ranges.lower.iter().zip(setup.ranges.upper.iter());
    let ranges: Vec<String> = ranges
        .map(|(lo, hi)| format!("[{}, {}]", sig4(*lo), sig4(*hi)))
        .collect();
    format!(
        "# Safety layer against the plain law and a clipped baseline (`gic safety {}`)\n\n\
         - Robot: {}; {} controllers (the paper's gains) × {} cases × plain/clip/safe.\n\
         - Limits: torque {} N·m, speed {} rad/s, ranges {} rad{}.\n\
         - Timing: torque computed every {} ms and held ({}); adaptive Dormand–Prince 5(4), rtol {:e}, atol {:e}, \
         restarted at every hold interval; every command recorded.\n\
         - Plant: {}. The robot compensates gravity itself (the command is sent as τ − G(q) of the controller's model), \
         its actuators clip at the torque limits, and its joint ranges are hard stops (the joint is put back on its bound, \
         its outward speed removed). The simulator stops a run past {} rad/s or at a command beyond {:e} N·m.\n\
         - Laws: plain = the controller as it is; clip = its torque limited joint by joint on u = τ − G(q) by ros2_control's \
         joint_soft_limiter rule (brake −k_v(q̇ − v_soft), k_v = τ_max/({CLIP_BRAKE_SHARE}·v_max), v_soft = clamp(−{CLIP_K_POSITION}/s · \
         (q − q_soft), ±v_max) at soft limits {CLIP_SOFT_MARGIN} rad inside each range), then τ clamped to ±τ_max; \
         safe = `SafeController::new(law, limits, {}, &model)` with its defaults (tank reserve {} J).\n\
         - Columns: settle time = the first time from which ‖p − p_d‖ ≤ {} mm and the rotation error ≤ {} rad (checked every \
         {} ms) to the end, else never; peak τ/τ_max = maxᵢ |τᵢ|/limitᵢ over joints and commands, commanded (the law's output) \
         and applied (what the actuators deliver); peak q̇/q̇_max = maxᵢ |q̇ᵢ|/limitᵢ; range stops: contacts with a hard stop at a range end \
         (a joint held against its stop over consecutive holds counts once), the first joint and time; final errors at the end; safe: the smallest tank level T (J), the share of commands \
         at which the governor or a torque limit cut a joint, the smallest tank weight α (1: the governed torque, 0: the \
         passive fallback).\n",
        setup.option,
        setup.description,
        CONTROLLERS.len(),
        setup.cases.len(),
        list(setup.limits.torque()),
        list(setup.limits.joint_speed()),
        ranges.join(", "),
        rate_words(setup),
        setup.period * 1e3,
        setup.interface,
        s.rtol,
        s.atol,
        plant.describe(),
        gic::sim::DEFAULT_MAX_JOINT_SPEED,
        gic::sim::DEFAULT_MAX_TORQUE,
        setup.period,
        gic::control::DEFAULT_TANK_RESERVE,
        SETTLE_POSITION * 1e3,
        SETTLE_ROTATION,
        SETTLE_SAMPLE * 1e3,
    )
}

/// One record of `safety.json`; `None` (null) where a value does not apply.
#[derive(Debug, Serialize)]
pub(super) struct SafetyRecord<'a> {
    pub(super) robot: &'a str,
    pub(super) case: &'a str,
    pub(super) controller: &'a str,
    pub(super) law: &'a str,
    pub(super) completed: bool,
    pub(super) failure_kind: Option<&'a str>,
    pub(super) failure_time: Option<f64>,
    pub(super) failure_detail: Option<&'a str>,
    pub(super) samples: usize,
    pub(super) settle_time: Option<f64>,
    pub(super) peak_torque_ratio: Option<f64>,
    pub(super) peak_torque_joint: Option<usize>,
    pub(super) peak_torque_time: Option<f64>,
    pub(super) peak_applied_torque_ratio: Option<f64>,
    pub(super) peak_applied_torque_joint: Option<usize>,
    pub(super) peak_applied_torque_time: Option<f64>,
    pub(super) peak_speed_ratio: Option<f64>,
    pub(super) peak_speed_joint: Option<usize>,
    pub(super) peak_speed_time: Option<f64>,
    pub(super) range_stops: usize,
    pub(super) range_stop_holds: usize,
    pub(super) first_range_stop_joint: Option<usize>,
    pub(super) first_range_stop_time: Option<f64>,
    pub(super) final_position_error: f64,
    pub(super) final_rotation_error: f64,
    pub(super) min_tank: Option<f64>,
    pub(super) governed_share: Option<f64>,
    pub(super) min_tank_weight: Option<f64>,
    pub(super) min_feedforward_weight: Option<f64>,
    pub(super) min_damping_scale: Option<f64>,
    pub(super) clamped_steps: Option<usize>,
    pub(super) peak_command_step: Option<f64>,
    pub(super) peak_command_step_ratio: Option<f64>,
    pub(super) torque_rate: Option<f64>,
    pub(super) last_request: Option<f64>,
    pub(super) change_paid: Option<f64>,
    pub(super) change_applied_after: Option<f64>,
    pub(super) change_closure: Option<f64>,
    pub(super) final_force: Option<f64>,
    pub(super) plant_inertia_scale: f64,
    pub(super) plant_joint_damping: f64,
    pub(super) payload: f64,
}

/// `safety.json`: one record per run (joints 1-based; errors in m and rad;
/// times in s); `null` where a value does not apply, and for a non-finite
/// number.
pub fn json(robot: &str, plant: &PlantOptions, rows: &[Row]) -> String {
    let records: Vec<SafetyRecord<'_>> = rows
        .iter()
        .map(|r| SafetyRecord {
            robot,
            case: &r.case,
            controller: r.controller.name(),
            law: r.variant.name(),
            completed: r.stop.is_none(),
            failure_kind: r.stop.as_ref().map(|s| s.kind),
            failure_time: r.stop.as_ref().map(|s| s.t),
            failure_detail: r.stop.as_ref().map(|s| s.detail.as_str()),
            samples: r.samples,
            settle_time: r.settle_time,
            peak_torque_ratio: r.torque.map(|p| p.ratio),
            peak_torque_joint: r.torque.map(|p| p.joint + 1),
            peak_torque_time: r.torque.map(|p| p.t),
            peak_applied_torque_ratio: r.applied.map(|p| p.ratio),
            peak_applied_torque_joint: r.applied.map(|p| p.joint + 1),
            peak_applied_torque_time: r.applied.map(|p| p.t),
            peak_speed_ratio: r.speed.map(|p| p.ratio),
            peak_speed_joint: r.speed.map(|p| p.joint + 1),
            peak_speed_time: r.speed.map(|p| p.t),
            range_stops: r.range_stops,
            range_stop_holds: r.range_stop_holds,
            first_range_stop_joint: r.first_range_stop.map(|(j, _)| j + 1),
            first_range_stop_time: r.first_range_stop.map(|(_, t)| t),
            final_position_error: r.final_position_error,
            final_rotation_error: r.final_rotation_error,
            min_tank: r.min_tank,
            governed_share: r.governed_share(),
            min_tank_weight: r.min_tank_weight,
            min_feedforward_weight: r.min_feedforward_weight,
            min_damping_scale: r.min_damping_scale,
            clamped_steps: r.clamped_steps,
            peak_command_step: r.command_step.map(|c| c.size),
            peak_command_step_ratio: r.command_step.and_then(|c| c.ratio),
            torque_rate: plant.torque_rate,
            last_request: r.change.map(|f| f.last_request),
            change_paid: r.change.and_then(|f| f.paid),
            change_applied_after: r.change.and_then(|f| f.applied_after),
            change_closure: r.change.and_then(|f| f.closure),
            final_force: r.change.and_then(|f| f.final_force),
            plant_inertia_scale: plant.inertia_scale,
            plant_joint_damping: plant.joint_damping,
            payload: plant.payload,
        })
        .collect();
    to_json_lines(&records)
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
    pub(super) fn words(&self) -> &'static str {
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
pub(super) fn stop(t0: f64, e: &SimError) -> Stop {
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
