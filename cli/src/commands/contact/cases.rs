//! `gic contact`'s slide and obstacle cases (issue 24, item 5): each of
//! the three laws run three ways under a zero-order hold at the setup's
//! period, on a plant that compensates its own gravity and clips at the
//! limits' torques (RK4 at 1/[`RK4_SUBSTEPS`] of the period, the contact
//! integrated with the arm, as `tests/sim_contact.rs`):
//! - **plain**: the law itself;
//! - **clip**: [`Clipped`], the law's torque clipped to the limits, with the
//!   speed brake and the soft joint limits (the practice the layer is
//!   compared with);
//! - **safe**: [`SafeController::new`] with the contact options the README
//!   recommends: the force cap `with_max_wrench(`[`MAX_FORCE`]`,
//!   `[`MAX_MOMENT`]`)`, the modal damping bound `with_modal_damping(true)`
//!   and the impact brake `with_impact_energy(`[`ISO_TS_15066_HAND_ENERGY`]`)`.
//!
//! Per run: the peak normal force, the steady normal force (mean and range
//! over the steady window, from the first contact on), the chatter share
//! ([`gic::sim::chatter`] over every command of the run, the joint with
//! the most) and the impact speed (the tool's speed toward the surface at
//! the first sample in contact).

use super::scenes;
use super::setup::{self, Setup};
use crate::args::Law;
use crate::arm_source::Arm;
use crate::failure::Failure;
use crate::format::{controller_label, sig4, to_json_lines, CONTROLLERS};
use crate::outdir::Staging;
use crate::plot::{self, Legend, Panel, Series, Style};
use crate::runs;
use gic::control::{SafeController, ISO_TS_15066_HAND_ENERGY};
use gic::nalgebra::{SVector, Vector3};
use gic::robot::SerialArm;
use gic::sim::chatter::chatter;
use gic::sim::{
    simulate_arm_with_environment, ArmController, Clipped, ControlTiming, GravityCompensation,
    Integrator, Plant, Recording, Sample, SimConfig, Trajectory, Wall,
};
use rayon::prelude::*;
use serde::Serialize;
use std::fmt::Write;

/// The safe runs' force cap [N].
pub const MAX_FORCE: f64 = 30.0;
/// The safe runs' moment cap [N·m].
pub const MAX_MOMENT: f64 = 5.0;
/// RK4 steps per control period.
pub const RK4_SUBSTEPS: f64 = 20.0;

/// A contact case.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Case {
    /// The slide, the target [`scenes::PRESS`]`/K_p` behind the table.
    Slide,
    /// The slide, the target on the table and `F_ff` pressing.
    SlideFf,
    /// The obstacle in the way of the regulation case.
    Obstacle,
}

impl Case {
    /// Every case, in table order.
    pub const ALL: [Case; 3] = [Case::Slide, Case::SlideFf, Case::Obstacle];

    /// The name in the records and the file names.
    pub fn name(self) -> &'static str {
        match self {
            Case::Slide => "slide",
            Case::SlideFf => "slide-ff",
            Case::Obstacle => "obstacle",
        }
    }

    /// How the table names it.
    pub fn label(self) -> &'static str {
        match self {
            Case::Slide => "slide, target 10 cm behind",
            Case::SlideFf => "slide, F_ff 10 N",
            Case::Obstacle => "obstacle",
        }
    }

    /// Simulated time [s].
    pub fn duration(self) -> f64 {
        match self {
            Case::Slide | Case::SlideFf => scenes::SLIDE_DURATION,
            Case::Obstacle => scenes::OBSTACLE_DURATION,
        }
    }

    /// Start of the steady window [s] (it ends with the run): the end of
    /// the descent for the slides, the last second for the obstacle (the
    /// safe GIC-2* still turns at 2 s: its force drifts by 2 N).
    pub fn steady_from(self) -> f64 {
        match self {
            Case::Slide | Case::SlideFf => scenes::SLIDE_DESCENT,
            Case::Obstacle => scenes::OBSTACLE_DURATION - 1.0,
        }
    }
}

pub use crate::variant::Variant;

/// The safe runs' options, as the table states them.
pub fn safe_options() -> String {
    format!(
        "cap {MAX_FORCE} N / {MAX_MOMENT} N·m, modal K_d, E_max {:.2} J",
        ISO_TS_15066_HAND_ENERGY
    )
}

/// One record of `contact_cases.json`.
#[derive(Debug, Clone, Serialize)]
pub struct CaseRecord {
    /// `slide`, `slide-ff` or `obstacle`.
    pub case: &'static str,
    /// `plain`, `clip` or `safe`.
    pub variant: &'static str,
    /// Controller name (`gic1`, `gic2`, `gic2-exact`).
    pub controller: &'static str,
    /// The safe run's contact options (empty for plain and clip).
    pub options: String,
    /// `completed` or the failure.
    pub run: String,
    /// Largest normal force [N].
    pub peak_force: f64,
    /// Peak force over the plain law's in the same case [-].
    pub peak_over_plain: f64,
    /// Mean normal force over the steady window [N].
    pub steady_mean: f64,
    /// Smallest normal force over the steady window [N].
    pub steady_min: f64,
    /// Largest normal force over the steady window [N].
    pub steady_max: f64,
    /// Largest share in `[0, 1]` of steps whose torque rate changes sign,
    /// over the joints and the 0.5 s windows ([`gic::sim::chatter`]).
    pub chatter_share: f64,
    /// The joint of `chatter_share` (from 1).
    pub chatter_joint: usize,
    /// The tool's speed toward the surface at the first contact [m/s].
    pub impact_speed: f64,
    /// First sample in contact [s].
    pub first_contact_time: Option<f64>,
    /// Distance the tool moved along the slide (start to end) [m]; NaN for
    /// the obstacle.
    pub slid: f64,
}

/// One run's outcome.
pub struct CaseRun<const N: usize> {
    /// The case.
    pub case: Case,
    /// The variant.
    pub variant: Variant,
    /// The law.
    pub law: Law,
    /// The recording or the failure.
    pub rec: Result<Recording<N>, String>,
}

/// What a case runs against.
struct Scene<const N: usize> {
    /// The wall or the table.
    wall: Wall,
    /// The target.
    target: Box<dyn Trajectory>,
    /// The start, at rest (rad).
    q0: SVector<f64, N>,
}

/// The scene of `case` on `robot`.
fn scene<const N: usize>(robot: &Arm<N>, setup: &Setup<N>, case: Case) -> Result<Scene<N>, String> {
    let arm = &robot.arm;
    Ok(match case {
        Case::Obstacle => Scene {
            wall: setup::wall(arm, &robot.case)?,
            target: Box::new(robot.case.regulation(arm)),
            q0: robot.case.q0,
        },
        Case::Slide | Case::SlideFf => {
            let q0 = setup.slide_q0;
            let (depth, press) = if case == Case::Slide {
                (scenes::PRESS / scenes::PAPER_K_P, 0.0)
            } else {
                (0.0, scenes::PRESS)
            };
            Scene {
                wall: scenes::table(arm, &q0)?,
                target: Box::new(scenes::slide(arm, &q0, depth, press)?),
                q0,
            }
        }
    })
}

fn one<const N: usize>(
    robot: &Arm<N>,
    setup: &Setup<N>,
    case: Case,
    variant: Variant,
    law: Law,
) -> Result<Recording<N>, String> {
    let Scene { wall, target, q0 } = scene(robot, setup, case)?;
    let c = runs::controller(law)?;
    let h = setup.period;
    let plant = Plant {
        torque_limits: Some(*setup.limits.torque()),
        gravity_compensation: GravityCompensation::Declared,
        ..Plant::new(&robot.arm)
    };
    let config = SimConfig {
        duration: case.duration(),
        integrator: Integrator::Rk4 {
            dt: h / RK4_SUBSTEPS,
        },
        timing: ControlTiming::ZeroOrderHold { period: h },
        sample_period: h,
    };
    let clip;
    let safe;
    let ctl: &dyn ArmController<N> = match variant {
        Variant::Plain => &c,
        Variant::Clip => {
            clip = Clipped::new(c, &setup.limits);
            &clip
        }
        Variant::Safe => {
            safe = SafeController::new(c, setup.limits, h, &robot.arm)
                .and_then(|s| s.with_max_wrench(MAX_FORCE, MAX_MOMENT))
                .map(|s| s.with_modal_damping(true))
                .and_then(|s| s.with_impact_energy(ISO_TS_15066_HAND_ENERGY))
                .map_err(|e| format!("{law}: safety layer: {e}"))?;
            &safe
        }
    };
    simulate_arm_with_environment(
        &plant,
        &wall,
        &robot.arm,
        ctl,
        target.as_ref(),
        &q0,
        &SVector::zeros(),
        &config,
    )
    .map_err(|e| runs::sim_error(&e))
}

/// Every run of `cases` on `robot`, in table order (case, variant, law).
pub fn execute<const N: usize>(
    robot: &Arm<N>,
    setup: &Setup<N>,
    cases: &[Case],
) -> Vec<CaseRun<N>> {
    let jobs: Vec<(Case, Variant, Law)> = cases
        .iter()
        .flat_map(|&c| {
            Variant::ALL
                .into_iter()
                .flat_map(move |v| CONTROLLERS.into_iter().map(move |l| (c, v, l)))
        })
        .collect();
    jobs.par_iter()
        .map(|&(case, variant, law)| CaseRun {
            case,
            variant,
            law,
            rec: one(robot, setup, case, variant, law),
        })
        .collect()
}

/// The tool's velocity `ṗ = R v` (m/s, base frame) at `(q, q̇)`.
fn tool_velocity<const N: usize>(
    arm: &SerialArm<N>,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) -> Vector3<f64> {
    let v = arm.body_jacobian(q) * qd;
    arm.forward_kinematics(q).rotation() * v.fixed_rows::<3>(0).into_owned()
}

/// The normal force `λ` (N) the surface pushes with at a sample.
pub fn normal_force<const N: usize>(wall: &Wall, s: &Sample<N>) -> f64 {
    let f = s.pose.rotation() * s.external.fixed_rows::<3>(0).into_owned();
    f.dot(&wall.normal())
}

fn record<const N: usize>(
    robot: &Arm<N>,
    setup: &Setup<N>,
    run: &CaseRun<N>,
    plain_peak: f64,
) -> CaseRecord {
    let mut r = CaseRecord {
        case: run.case.name(),
        variant: run.variant.name(),
        controller: run.law.name(),
        options: if run.variant == Variant::Safe {
            safe_options()
        } else {
            String::new()
        },
        run: match &run.rec {
            Ok(_) => "completed".into(),
            Err(e) => format!("failed: {e}"),
        },
        peak_force: f64::NAN,
        peak_over_plain: f64::NAN,
        steady_mean: f64::NAN,
        steady_min: f64::NAN,
        steady_max: f64::NAN,
        chatter_share: f64::NAN,
        chatter_joint: 0,
        impact_speed: f64::NAN,
        first_contact_time: None,
        slid: f64::NAN,
    };
    let (Ok(rec), Ok(Scene { wall, .. })) = (&run.rec, scene(robot, setup, run.case)) else {
        return r;
    };
    let mut peak = 0.0f64;
    let (mut sum, mut n) = (0.0, 0usize);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in &rec.samples {
        let lambda = normal_force(&wall, s);
        peak = peak.max(lambda);
        if r.first_contact_time.is_none() && wall.penetration(s.pose.translation()) > 0.0 {
            r.first_contact_time = Some(s.t);
            r.impact_speed = -tool_velocity(&robot.arm, &s.q, &s.qd).dot(&wall.normal());
        }
        let from = r
            .first_contact_time
            .map_or(f64::INFINITY, |t| t.max(run.case.steady_from()));
        if s.t >= from - 1e-9 {
            sum += lambda;
            n += 1;
            lo = lo.min(lambda);
            hi = hi.max(lambda);
        }
    }
    r.peak_force = peak;
    r.peak_over_plain = peak / plain_peak;
    if n > 0 {
        (r.steady_mean, r.steady_min, r.steady_max) = (sum / n as f64, lo, hi);
    }
    let torques: Vec<SVector<f64, N>> = rec.samples.iter().map(|s| s.tau).collect();
    let (j, share) = chatter(&torques, setup.limits.torque(), setup.period).worst();
    (r.chatter_share, r.chatter_joint) = (share, j + 1);
    if run.case != Case::Obstacle {
        if let (Some(a), Some(b)) = (rec.samples.first(), rec.samples.last()) {
            let u = scenes::slide_direction(a.pose.translation());
            r.slid = (b.pose.translation() - a.pose.translation()).dot(&u);
        }
    }
    r
}

/// The records of `runs`, in their order.
pub fn records<const N: usize>(
    robot: &Arm<N>,
    setup: &Setup<N>,
    runs: &[CaseRun<N>],
) -> Vec<CaseRecord> {
    let peaks: Vec<CaseRecord> = runs
        .iter()
        .map(|r| record(robot, setup, r, f64::NAN))
        .collect();
    runs.iter()
        .map(|r| {
            let plain = runs
                .iter()
                .zip(&peaks)
                .find(|(p, _)| p.case == r.case && p.law == r.law && p.variant == Variant::Plain)
                .map_or(f64::NAN, |(_, rec)| rec.peak_force);
            record(robot, setup, r, plain)
        })
        .collect()
}

/// The Markdown table of the case records.
pub fn markdown(records: &[CaseRecord]) -> String {
    let mut md = String::from(
        "| case | controller | run | peak force [N] | peak / plain's | steady force [N], mean (min–max) | chatter share [%] (joint) | impact speed [m/s] | slid [mm] |\n\
         |---|---|---|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in records {
        let label = Case::ALL
            .into_iter()
            .find(|c| c.name() == r.case)
            .map_or(r.case, Case::label);
        let law = CONTROLLERS
            .into_iter()
            .find(|l| l.name() == r.controller)
            .map_or(r.controller, controller_label);
        // The safe runs name their contact options.
        let variant = if r.options.is_empty() {
            r.variant.to_string()
        } else {
            format!("{} ({})", r.variant, r.options)
        };
        let run = if r.run == "completed" {
            variant
        } else {
            format!("{variant}: {}", r.run)
        };
        let _ = writeln!(
            md,
            "| {label} | {law} | {run} | {} | {} | {} ({}–{}) | {} ({}) | {} | {} |",
            sig4(r.peak_force),
            if r.variant == "plain" {
                "1".into()
            } else {
                format!("{:.2}", r.peak_over_plain)
            },
            sig4(r.steady_mean),
            sig4(r.steady_min),
            sig4(r.steady_max),
            format_args!("{:.1}", 100.0 * r.chatter_share),
            r.chatter_joint,
            format_args!("{:.3}", r.impact_speed),
            if r.slid.is_nan() {
                "–".into()
            } else {
                sig4(r.slid * 1e3)
            },
        );
    }
    md
}

/// Per case, the normal force against time: one panel per variant, one
/// curve per law, every panel of a case on one scale.
pub fn force_panels<const N: usize>(
    robot: &Arm<N>,
    setup: &Setup<N>,
    runs: &[CaseRun<N>],
    case: Case,
) -> Vec<Panel> {
    let Ok(Scene { wall, .. }) = scene(robot, setup, case) else {
        return Vec::new();
    };
    let hz = (1.0 / setup.period).round();
    let mut panels: Vec<Panel> = Variant::ALL
        .into_iter()
        .map(|v| Panel {
            title: format!("{}: {} ({hz} Hz)", case.label(), v.name()),
            x_label: "time t [s]".into(),
            y_label: "normal force λ [N]".into(),
            series: runs
                .iter()
                .filter(|r| r.case == case && r.variant == v)
                .filter_map(|r| {
                    let rec = r.rec.as_ref().ok()?;
                    Some(Series::line(
                        controller_label(r.law),
                        Style::of_controller(r.law),
                        rec.samples
                            .iter()
                            .map(|s| (s.t, normal_force(&wall, s)))
                            .collect(),
                    ))
                })
                .collect(),
            legend: Legend::UpperRight,
            y_range: None,
        })
        .collect();
    plot::share_y(&mut panels);
    panels
}

/// The slide and obstacle cases: runs, `contact_cases.json`, the force
/// panels; returns the Markdown, the failed runs and the number of runs.
pub fn run<const N: usize>(
    robot: &Arm<N>,
    setup: &Setup<N>,
    out: &mut Staging,
    cases: &[Case],
) -> Result<(String, Vec<String>, usize), Failure> {
    let p0 = *robot.arm.forward_kinematics(&setup.slide_q0).translation();
    let u = scenes::slide_direction(&p0);
    let v = |x: Vector3<f64>| format!("({:.4}, {:.4}, {:.4})", x.x, x.y, x.z);
    let header = format!(
        "# Slide and obstacle (`gic contact`)\n\n\
         - Loop: zero-order hold at {} ms on the {} model with {}, the plant compensating its own gravity and clipping at the limits' torques; \
         RK4 at 1/{} of the period, the contact integrated with the arm; every command recorded.\n\
         - plain: the law; clip: `sim::Clipped` (torque clipped to the limits, speed brake, soft joint limits); \
         safe: `SafeController::new(law, {}, {}, &arm).with_max_wrench({MAX_FORCE}, {MAX_MOMENT}).with_modal_damping(true).with_impact_energy(ISO_TS_15066_HAND_ENERGY)` ({}).\n\
         - Slide: from q0 = {:?} (controlled frame at {} m), a table {} mm below (normal +z, {:e} N/m, {} N·s/m, μ = {}, slip speed {} m/s); \
         the target goes down over {} s, then {} mm along {} by {} s, held to {} s; pressing {} N: the target {} mm behind the surface (K_p = {} N/m), \
         or on it with F_ff = {} N into it.\n\
         - Obstacle: the wall case's wall in the way of the regulation case, {} s.\n\
         - Normal force λ from the recorded wrench; steady: over [max(first contact, t₀), end], t₀ = {} s for the slides and {} s for the obstacle; \
         chatter share: `gic::sim::chatter` over every command (the largest share over the joints and the 0.5 s windows of steps whose torque rate changes sign, \
         steps below 0.1 % of the torque limit ignored); impact speed: the tool's speed toward the surface at the first sample in contact; \
         slid: the tool's travel along the slide's direction.\n",
        setup.period * 1e3,
        robot.name,
        setup.limits_name,
        RK4_SUBSTEPS,
        setup.limits_name,
        setup.period,
        safe_options(),
        setup.slide_q0.as_slice(),
        v(p0),
        scenes::SLIDE_GAP * 1e3,
        scenes::TABLE_STIFFNESS,
        scenes::TABLE_DAMPING,
        scenes::TABLE_FRICTION,
        gic::sim::Wall::DEFAULT_SLIP_SPEED,
        scenes::SLIDE_DESCENT,
        scenes::SLIDE_LENGTH * 1e3,
        v(u),
        scenes::SLIDE_END,
        scenes::SLIDE_DURATION,
        scenes::PRESS,
        scenes::PRESS / scenes::PAPER_K_P * 1e3,
        scenes::PAPER_K_P,
        scenes::PRESS,
        scenes::OBSTACLE_DURATION,
        Case::Slide.steady_from(),
        Case::Obstacle.steady_from(),
    );
    print!("\n{header}");
    let runs = execute(robot, setup, cases);
    let records = records(robot, setup, &runs);
    let table = markdown(&records);
    crate::outdir::write(
        out,
        "contact_cases.json",
        to_json_lines(&records).as_bytes(),
    )?;
    for &case in cases {
        let panels = force_panels(robot, setup, &runs, case);
        let path = out.path(&format!("contact_{}_force.svg", case.name()));
        plot::write_svg(&path, &panels, 3, (480, 340)).map_err(Failure::Io)?;
    }
    print!("\n{table}");
    let failed = runs
        .iter()
        .filter_map(|r| {
            r.rec
                .as_ref()
                .err()
                .map(|e| format!("{} {} {} run: {e}", r.case.name(), r.variant.name(), r.law))
        })
        .collect();
    Ok((format!("{header}\n{table}"), failed, runs.len()))
}
