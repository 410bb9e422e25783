//! `gic safety`: the safety layer ([`SafeController`]) against the plain
//! law and a clipped baseline, on the robot a user has.
//!
//! **Three laws** for each of GIC-1, GIC-2 and GIC-2* with the paper's gains:
//! - `plain`: the [`Controller`] as it is;
//! - `clip`: the baseline a user would write ([`Clipped`], REFERENCE §9): the
//!   plain law's torque, limited joint by joint on the command the robot is
//!   sent, `u = τ − G(q)`, by ros2_control's `joint_soft_limiter` rule (a
//!   speed brake `−k_v(q̇ − v_soft)` with `v_soft = clamp(−k_p(q − q_soft),
//!   ±v_max)` at soft limits [`CLIP_SOFT_MARGIN`] inside each range), then
//!   clamped to `±τ_limit`;
//! - `safe`: [`SafeController::new`] with the robot's limits and period
//!   (which checks the arm), its tank carried from command to command.
//!
//! **Two robots**, chosen in one place ([`run`]); everything else is
//! generic in the joint count `N`:
//! - `ur5e` (default): the `ur5e` model (official link table + 0.1 kg·m²
//!   armature), [`Limits::ur5e`] (with its ±2π / elbow ±π ranges), 500 Hz
//!   (UR's `direct_torque`); the paper's regulation ([`REGULATION_DURATION`])
//!   and tracking cases and a joint path through the wrist singularity.
//! - `panda`: the embedded example-robot-data URDF, `panda_link0` to
//!   `panda_link8`, + 0.1 kg·m² armature, [`Limits::from_arm`], 1 kHz;
//!   regulation from [`panda_start_and_offset`] with the target rotated by
//!   1, 2 and π − 0.01 rad about (1, 1, 1)/√3, and tracking.
//!
//! **The plant** is the user's robot: it compensates gravity itself (the
//! command is sent as `τ − G(q)` of the controller's model and the robot
//! adds its own gravity: [`GravityCompensation::Declared`]), its actuators
//! clip at the torque limits, and its joint ranges are hard stops
//! (reported). By default it equals the model; `--plant-inertia-scale`,
//! `--plant-joint-damping` and `--payload` (at [`PAYLOAD_OFFSET`] along the
//! flange z axis, not declared to the robot: [`GravityCompensation::Of`]
//! the arm without it) make it differ.
//!
//! **Running.** A torque is computed every period and held; each hold is
//! integrated by Dormand–Prince 5(4) and every command is recorded. A run
//! advances in chunks of [`CHUNK`] seconds, each continuing from the last
//! state (and, for `safe`, the tank's content: [`Resumed`]) along the
//! time-shifted trajectory, so a failure loses at most one chunk of samples
//! (the chunk is replayed one hold at a time up to the failing command). A
//! plain or clip run that the law refuses or that diverges is a result: its
//! kind and time are reported. For the safe runs the layer's [`SafeStep`]
//! is recomputed at every command from the recorded state and tank content (tank
//! level, tank weight, governor), and checked against the recorded torque.
//!
//! **A torque-rate limit** (`--torque-rate R`): the limits get
//! `Limits::with_torque_rate`, and the safe runs call
//! [`SafeController::step`] once per period (`stateful.rs`: the rate acts on
//! the command sent, `τ − G`, which only `step` carries), each hold
//! integrated as above; every run reports its largest command step
//! (`Δ(τ − G)`, and over `R × period`).
//!
//! **Run-time cases** (`--runtime`, `runtime.rs`, into `DIR/runtime`): a
//! target jump, a stiffness step on a surface (`set_controller`), a 10 Hz
//! target stream; the safe runs go through `step`, the plain and clip laws
//! take the requested target and gains as they come.
//!
//! **Reported** per run: the settle time ([`settle_time`]), the peak
//! `|τᵢ|/limitᵢ` commanded and applied, the peak `|q̇ᵢ|/limitᵢ`, the range
//! stops, the final errors, and for safe runs the smallest tank level, the
//! share of commands the governor (or a torque limit) cut and the smallest
//! tank weight. The command fails (exit 1) if a safe run stops early or
//! commands a torque beyond a limit ([`verdict`]).

mod bench;
mod panels;
mod records;
mod runtime;
mod setup;
mod stateful;
#[cfg(test)]
mod tests;

use crate::args::{Law, SafetyOpts, SimSettings};
use crate::arm_source::{self, Arm, ForArm};
use crate::failure::Failure;
use crate::format::{controller_label, sig4, CONTROLLERS};
use crate::outdir::Staging;
use crate::plot::{self, Panel};
use crate::runs;
use bench::*;
use gic::control::{Controller, SafeController};
use gic::nalgebra::{Matrix3, SVector, Vector3};
use gic::robot::SerialArm;
use gic::sim::{GravityCompensation, Plant};
use panels::*;
use rayon::prelude::*;
use records::*;
use setup::*;
use std::path::{Path, PathBuf};
use std::time::Instant;

// ===================================================================== //
// The command.
// ===================================================================== //

/// Runs the comparison for `--robot`; returns the report. Exits non-zero
/// (`Failure::Run`) after writing every output if a safe run failed or
/// exceeded a limit. The one place that chooses the robot.
pub fn run(opts: &SafetyOpts) -> Result<String, Failure> {
    match arm_source::source(&opts.arm)? {
        None if opts.armature.is_some() => Err(Failure::Usage(
            "--armature applies to --robot panda and --urdf (the ur5e model carries UR's 0.1 kg m^2)"
                .into(),
        )),
        None => run_robot(ur5e()?, opts, &opts.out),
        Some(src)
            if src.panda && src.q0.is_none() && src.target.is_none() && opts.armature.is_none() =>
        {
            run_robot(panda()?, opts, &opts.out.join("panda"))
        }
        Some(src) => arm_source::dispatch(&src, OnArm(opts))?,
    }
}

/// `gic safety` on an arm loaded by [`arm_source`].
struct OnArm<'a>(&'a SafetyOpts);

impl ForArm for OnArm<'_> {
    type Output = Result<String, Failure>;
    fn run<const N: usize>(self, arm: &Arm<N>) -> Self::Output {
        let a = &self.0.arm;
        let option = match (&a.urdf, &a.base, &a.tip) {
            (Some(file), Some(base), Some(tip)) => {
                format!("--urdf {} --base {base} --tip {tip}", file.display())
            }
            _ => "--robot panda".into(),
        };
        let setup = of_arm(arm, option, self.0.armature)?;
        run_robot(setup, self.0, &self.0.out.join(&arm.name))
    }
}

/// The plant's arm and the arm whose gravity the robot compensates, for
/// `plant` on `model`.
///
/// # Errors
/// [`Failure::Usage`] if the model refuses the scale or the payload.
fn plant_arms<const N: usize>(
    model: &SerialArm<N>,
    plant: &PlantOptions,
) -> Result<(SerialArm<N>, SerialArm<N>), Failure> {
    let believed = if plant.inertia_scale == 1.0 {
        model.clone()
    } else {
        // Links and armature alike: a plant heavier or lighter as a whole.
        model
            .clone()
            .with_inertia_scale(plant.inertia_scale)
            .map_err(|e| Failure::Usage(format!("--plant-inertia-scale: {e}")))?
            .with_armature(&(model.armature() * plant.inertia_scale))
    };
    let truth = if plant.payload > 0.0 {
        let i = 0.4 * plant.payload * PAYLOAD_RADIUS * PAYLOAD_RADIUS;
        believed
            .clone()
            .with_payload(
                plant.payload,
                Vector3::new(0.0, 0.0, PAYLOAD_OFFSET),
                Matrix3::identity() * i,
            )
            .map_err(|e| Failure::Usage(format!("--payload: {e}")))?
    } else {
        believed.clone()
    };
    Ok((believed, truth))
}

/// The bench for `setup` on the plant `truth`, whose robot compensates the
/// gravity of `believed` (see [`plant_arms`]).
///
/// # Errors
/// [`Failure::Run`] if the safety layer refuses the model.
fn bench<'a, const N: usize>(
    setup: &'a Setup<N>,
    plant_opts: &PlantOptions,
    believed: &'a SerialArm<N>,
    truth: &'a SerialArm<N>,
) -> Result<Bench<'a, N>, Failure> {
    let plant = Plant {
        torque_limits: Some(*setup.limits.torque()),
        gravity_compensation: if plant_opts.payload > 0.0 {
            GravityCompensation::Of(believed)
        } else {
            GravityCompensation::Declared
        },
        joint_damping: SVector::repeat(plant_opts.joint_damping),
        joint_ranges: Some(setup.ranges),
        ..Plant::new(truth)
    };
    let settings = SimSettings {
        period: setup.period,
        ..SimSettings::default()
    };
    let layer = |c: Controller, law: Law| {
        SafeController::new(c, setup.limits, setup.period, &setup.model).map_err(|e| {
            Failure::Run(format!(
                "the safety layer refused the {} model for {}: {e}",
                setup.name,
                controller_label(law)
            ))
        })
    };
    let mut laws = Vec::with_capacity(3);
    let mut safe = Vec::with_capacity(3);
    for law in Law::ALL {
        let c = runs::controller(law).map_err(Failure::Run)?;
        safe.push(layer(c, law)?);
        laws.push(c);
    }
    let three = || Failure::Run("three controllers expected".into());
    let laws = <[Controller; 3]>::try_from(laws).map_err(|_| three())?;
    let safe = <[SafeController<N>; 3]>::try_from(safe).map_err(|_| three())?;
    // Per case: the gains phases, and the layer on the first phase's law.
    let (mut phases, mut case_safe) = (Vec::new(), Vec::new());
    for case in &setup.cases {
        let mut p = Vec::with_capacity(3);
        let mut s = Vec::with_capacity(3);
        for (k, law) in Law::ALL.into_iter().enumerate() {
            let ph = runtime::phases(case, &laws[k])?;
            s.push(if ph.len() == 1 {
                safe[k]
            } else {
                layer(ph[0].1, law)?
            });
            p.push(ph);
        }
        phases.push(<[Vec<(f64, Controller)>; 3]>::try_from(p).map_err(|_| three())?);
        case_safe.push(<[SafeController<N>; 3]>::try_from(s).map_err(|_| three())?);
    }
    Ok(Bench {
        setup,
        plant,
        settings,
        phases,
        case_safe,
    })
}

fn run_robot<const N: usize>(
    mut setup: Setup<N>,
    opts: &SafetyOpts,
    dir: &Path,
) -> Result<String, Failure> {
    let start = Instant::now();
    if let Some(r) = opts.torque_rate {
        setup.limits = setup
            .limits
            .with_torque_rate(SVector::repeat(r))
            .map_err(|e| Failure::Usage(format!("--torque-rate {r}: {e}")))?;
        setup.option = format!("{} --torque-rate {r}", setup.option);
    }
    let runtime_dir;
    let dir = if opts.runtime {
        setup.cases = runtime::cases(&setup.model, &setup.q0)?;
        setup.option = format!("{} --runtime", setup.option);
        runtime_dir = dir.join("runtime");
        runtime_dir.as_path()
    } else {
        dir
    };
    let setup = &setup;
    let plant_opts = PlantOptions::of(opts);
    let (believed, truth) = plant_arms(&setup.model, &plant_opts)?;
    let bench = bench(setup, &plant_opts, &believed, &truth)?;
    let settings = bench.settings;
    let mut out = Staging::new(dir).map_err(Failure::Usage)?;

    let head = header(setup, &plant_opts, &settings);
    print!("{head}");
    let jobs: Vec<Job> = (0..setup.cases.len())
        .flat_map(|case| {
            CONTROLLERS.iter().flat_map(move |&controller| {
                Variant::ALL.map(|variant| Job {
                    case,
                    controller,
                    variant,
                })
            })
        })
        .collect();
    let outcomes: Vec<Outcome> = jobs.into_par_iter().map(|j| bench.execute(j)).collect();
    let rows: Vec<Row> = outcomes.iter().map(|o| o.row.clone()).collect();

    let table = markdown(setup, &rows);
    let md = format!("{head}\n{table}");
    crate::outdir::write(&mut out, "safety.md", md.as_bytes())?;
    crate::outdir::write(
        &mut out,
        "safety.json",
        json(&setup.name, &plant_opts, &rows).as_bytes(),
    )?;
    for (i, c) in setup.cases.iter().enumerate() {
        let svg = |out: &mut Staging, kind: &str, panels: &[Panel], columns, size| {
            let path = out.path(&format!("safety_{}_{kind}.svg", c.id));
            plot::write_svg(&path, panels, columns, size).map_err(Failure::Io)
        };
        svg(
            &mut out,
            "errors",
            &error_panels(i, c, &outcomes),
            2,
            (640, 330),
        )?;
        let torque = joint_panels(i, c, &outcomes, "τᵢ/τ_max,i commanded", 2.0, |d| &d.tau);
        svg(&mut out, "torque", &torque, 3, (560, 460))?;
        let speed = joint_panels(i, c, &outcomes, "q̇ᵢ/q̇_max,i", 3.0, |d| &d.qd);
        svg(&mut out, "speed", &speed, 3, (560, 460))?;
        svg(
            &mut out,
            "weights",
            &weight_panels(i, c, &outcomes),
            1,
            (900, 300),
        )?;
    }
    let files = out.commit().map_err(Failure::Io)?;
    let removed = remove_stale(dir, &files);
    print!("\n{table}");
    println!(
        "wrote {} files to {} in {:.1} s{}",
        files.len(),
        dir.display(),
        start.elapsed().as_secs_f64(),
        if removed > 0 {
            format!(" (removed {removed} older safety* files this run did not write)")
        } else {
            String::new()
        }
    );

    verdict(&rows).map(|()| md).map_err(Failure::Run)
}

/// Removes the files `safety*.md`, `safety*.json` and `safety*.svg` in
/// `dir` that are not among `written` (outputs of an earlier run under
/// names this run no longer writes); returns how many.
fn remove_stale(dir: &Path, written: &[PathBuf]) -> usize {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return 0;
    };
    let mut removed = 0;
    for e in entries.flatten() {
        let path = e.path();
        let name = e.file_name().to_string_lossy().into_owned();
        let ours = name.starts_with("safety")
            && [".md", ".json", ".svg"].iter().any(|x| name.ends_with(x));
        let is_file = e.file_type().is_ok_and(|t| t.is_file());
        if ours
            && is_file
            && !written.iter().any(|w| w == &path)
            && std::fs::remove_file(&path).is_ok()
        {
            removed += 1;
        }
    }
    removed
}

/// `Ok` if every safe run completed with every commanded torque within the
/// limits; else one line naming each that did not (plain and clip runs
/// never fail it).
pub fn verdict(rows: &[Row]) -> Result<(), String> {
    let bad: Vec<String> = rows
        .iter()
        .filter(|r| r.variant == Variant::Safe && !r.safe_and_sound())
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
                (None, Some(_)) if !r.within_rate() => format!(
                    "command step {}× r·h",
                    r.command_step
                        .and_then(|c| c.ratio)
                        .map_or("?".into(), sig4)
                ),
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
