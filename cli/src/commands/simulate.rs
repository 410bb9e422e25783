//! `gic simulate SCENARIO.toml`: one scenario from a file, on each of its
//! robots with each of its controllers, written as `gic reproduce` writes
//! its runs ([`comparison::write_outputs`]).
//!
//! Each robot is a UR5e preset (six joints) or an arm from URDF (`panda`,
//! or `{ urdf, base, tip }`): the latter go through
//! [`arm_source::dispatch`], and every run is generic in the joint count
//! ([`OnArm`]). The file is read and checked completely, every robot
//! loaded and every joint count, limit and plant option checked against
//! it, before the output folder is touched: an invalid file leaves
//! nothing behind.

use crate::args::{Law, Model, SimulateOpts};
use crate::arm_source::{self, Arm, ForArm, Source};
use crate::comparison::{self, Job, Outcome};
use crate::failure::Failure;
use crate::metrics::Point;
use crate::outdir::Staging;
use crate::runs;
use crate::scenario::{
    self, AtRange, Frame, FromRobot, Joints, Plant as PlantSpec, RobotSpec, Scenario,
    Trajectory as Motion,
};
use gic::control::{Limits, SafeController};
use gic::nalgebra::SVector;
use gic::robot::SerialArm;
use gic::se3::Pose;
use gic::sim::{
    simulate_arm_on, ArmController, ConstantPose, GravityCompensation, JointPath, JointRanges,
    PaperCubic, Plant, Trajectory,
};
use rayon::prelude::*;
use std::path::Path;
use std::time::Instant;

/// A `(field, why)` error of a scenario checked against a robot.
type FieldError = (&'static str, String);

/// The desired motion of `sc` on `arm` from `q0`.
pub fn trajectory<const N: usize>(
    sc: &Scenario,
    arm: &SerialArm<N>,
    q0: &SVector<f64, N>,
    robot: &str,
) -> Result<Box<dyn Trajectory + Send + Sync>, FieldError> {
    let start = arm.forward_kinematics(q0);
    let target = sc.target.map(|t| {
        let r = match t.rotation.relative_to {
            Frame::Base => t.rotation.rotation,
            Frame::Start => t.rotation.rotation * start.rotation(),
        };
        Pose::new(r, t.position.0)
    });
    match (&sc.trajectory, target) {
        (Some(Motion::JointPath { end, duration }), _) => {
            let end = end
                .of::<N>(robot)
                .map_err(|e| ("trajectory", format!("end {e}")))?;
            JointPath::new(arm, *q0, end, *duration)
                .map(|p| Box::new(p) as Box<dyn Trajectory + Send + Sync>)
                .map_err(|e| ("trajectory", format!("joint path: {e}")))
        }
        (Some(Motion::Cubic { duration }), Some(goal)) => PaperCubic::new(start, goal, *duration)
            .map(|c| Box::new(c) as Box<dyn Trajectory + Send + Sync>)
            .map_err(|e| ("trajectory", format!("cubic: {e}"))),
        (None, Some(goal)) => Ok(Box::new(ConstantPose::new(goal))),
        (_, None) => Err(("target", "no target".into())),
    }
}

/// One robot of the scenario, ready to run: the controller's model, the
/// simulated robot (its own arm, and the arm its gravity compensation
/// believes in), the start, and the safety layer's limits.
pub struct Prepared<const N: usize> {
    name: String,
    model: SerialArm<N>,
    plant_arm: SerialArm<N>,
    believed: Option<SerialArm<N>>,
    q0: SVector<f64, N>,
    qd0: SVector<f64, N>,
    torque_limits: Option<SVector<f64, N>>,
    joint_damping: SVector<f64, N>,
    joint_ranges: Option<JointRanges<N>>,
    limits: Option<Limits<N>>,
}

impl<const N: usize> Prepared<N> {
    fn plant(&self) -> Plant<'_, N> {
        let gravity_compensation = match &self.believed {
            None => GravityCompensation::Off,
            Some(b) => GravityCompensation::Of(b),
        };
        Plant {
            torque_limits: self.torque_limits,
            gravity_compensation,
            joint_damping: self.joint_damping,
            joint_ranges: self.joint_ranges,
            ..Plant::new(&self.plant_arm)
        }
    }
}

/// `robot`'s own limits: `Limits::ur5e()` on a UR5e preset, the URDF's
/// `<limit effort velocity>` otherwise (`None` without them).
fn own_limits<const N: usize>(robot: &Arm<N>, preset: bool) -> Option<Limits<N>> {
    if preset {
        let u = Limits::ur5e();
        return Limits::new(
            SVector::from_fn(|i, _| u.torque()[i.min(5)]),
            SVector::from_fn(|i, _| u.joint_speed()[i.min(5)]),
        )
        .ok();
    }
    arm_source::urdf_limits(robot).ok()
}

/// Checks `sc` against `robot` and builds its runs' pieces.
pub fn prepare<const N: usize>(
    sc: &Scenario,
    robot: &Arm<N>,
    preset: bool,
) -> Result<Prepared<N>, FieldError> {
    let name = robot.name.as_str();
    let q0 = match &sc.q0 {
        Some(q) => q.of::<N>(name).map_err(|e| ("q0", e))?,
        None if preset => SVector::from_column_slice(gic::sim::paper::q0().as_slice()),
        None if N == arm_source::PANDA_START.len() && name == "panda" => {
            SVector::from_column_slice(&arm_source::PANDA_START)
        }
        None => {
            return Err((
                "q0",
                format!("required for robot {name} (one value per joint, {N})"),
            ))
        }
    };
    let qd0 = match &sc.qd0 {
        Some(q) => q.of::<N>(name).map_err(|e| ("qd0", e))?,
        None => SVector::zeros(),
    };
    let p: &PlantSpec = &sc.plant;
    let field = |key: &'static str, e: String| (key, e);
    let bare = robot
        .arm
        .clone()
        .with_inertia_scale(p.inertia_scale)
        .map_err(|e| field("plant.inertia_scale", e.to_string()))?
        .with_armature(&(robot.arm.armature() * p.armature_scale));
    let (model, plant_arm, believed) = match &p.payload {
        None => (
            robot.arm.clone(),
            bare.clone(),
            p.gravity_compensation.then_some(bare),
        ),
        Some(pl) => {
            let inertia = pl.inertia.map_or(gic::nalgebra::Matrix3::zeros(), |m| m.0);
            let com = gic::nalgebra::Vector3::from(pl.com);
            let add = |arm: SerialArm<N>| {
                arm.with_payload(pl.mass, com, inertia)
                    .map_err(|e| field("plant.payload", e.to_string()))
            };
            let loaded = add(bare.clone())?;
            let model = if pl.known {
                add(robot.arm.clone())?
            } else {
                robot.arm.clone()
            };
            let believed =
                p.gravity_compensation
                    .then(|| if pl.known { loaded.clone() } else { bare });
            (model, loaded, believed)
        }
    };
    let own = own_limits(robot, preset);
    let torque_limits = match &p.torque_limits {
        None => None,
        Some(FromRobot::Robot) => Some(*own.as_ref().map(|l| l.torque()).ok_or_else(|| {
            field(
                "plant.torque_limits",
                format!("\"robot\": robot {name} has no effort limits; give one value per joint"),
            )
        })?),
        Some(FromRobot::Given(v)) => Some(
            Joints(v.clone())
                .of::<N>(name)
                .map_err(|e| field("plant.torque_limits", e))?,
        ),
    };
    let joint_damping = match &p.joint_damping {
        None => SVector::zeros(),
        Some(d) => d
            .of::<N>(name)
            .map_err(|e| field("plant.joint_damping", e))?,
    };
    let at_range = match p.at_range {
        AtRange::Stop => gic::sim::AtRange::Stop,
        AtRange::Fail => gic::sim::AtRange::Fail,
    };
    let joint_ranges = match &p.joint_ranges {
        None => None,
        Some(FromRobot::Robot) => Some(JointRanges {
            at_range,
            ..JointRanges::of_arm(&robot.arm).ok_or_else(|| {
                field(
                    "plant.joint_ranges",
                    format!(
                        "\"robot\": robot {name} has no URDF joint ranges; give {{ lower, upper }}"
                    ),
                )
            })?
        }),
        Some(FromRobot::Given(r)) => {
            let lower = Joints(r.lower.clone())
                .of::<N>(name)
                .map_err(|e| field("plant.joint_ranges", format!("lower {e}")))?;
            let upper = Joints(r.upper.clone())
                .of::<N>(name)
                .map_err(|e| field("plant.joint_ranges", format!("upper {e}")))?;
            Some(JointRanges {
                lower,
                upper,
                at_range,
            })
        }
    };
    let limits = match &sc.safety {
        None => None,
        Some(s) => Some(s.limits::<N>(name, own).map_err(|(f, e)| {
            let f: &'static str = match f {
                "torque" => "safety.torque",
                "speed" => "safety.speed",
                _ => "safety.torque_rate",
            };
            (f, e)
        })?),
    };
    let prepared = Prepared {
        name: name.to_string(),
        model,
        plant_arm,
        believed,
        q0,
        qd0,
        torque_limits,
        joint_damping,
        joint_ranges,
        limits,
    };
    prepared
        .plant()
        .validate()
        .map_err(|e| field("plant", e.to_string()))?;
    // The trajectory and every law build on this robot.
    trajectory(sc, &prepared.model, &q0, name)?;
    for &law in &sc.controllers.0 {
        controller(sc, law, &prepared).map_err(|e| ("safety", e))?;
    }
    Ok(prepared)
}

/// The law of `sc` for `law` on `robot`: the plain controller, or wrapped
/// in the safety layer.
fn controller<const N: usize>(
    sc: &Scenario,
    law: Law,
    robot: &Prepared<N>,
) -> Result<Box<dyn ArmController<N> + Send + Sync>, String> {
    let plain = sc.gains.controller(law);
    let (Some(safety), Some(limits)) = (&sc.safety, robot.limits) else {
        return Ok(Box::new(plain));
    };
    let period = sc.simulation.hold_period;
    let safe = if safety.for_arm {
        SafeController::new(plain, limits, period, &robot.model)
    } else {
        SafeController::new_unchecked(plain, limits, period)
    };
    safe.map(|s| Box::new(s) as Box<dyn ArmController<N> + Send + Sync>)
        .map_err(|e| format!("safety layer: {e}"))
}

/// What one run gives: its points and its range stops (a note each).
type RunResult = Result<(Vec<Point>, Vec<String>), String>;

/// One run of `sc` on `robot` (held torque, or continuous control for the
/// residual).
fn run_one<const N: usize>(sc: &Scenario, robot: &Prepared<N>, law: Law, held: bool) -> RunResult {
    let law_impl = controller(sc, law, robot)?;
    let traj = trajectory(sc, &robot.model, &robot.q0, &robot.name).map_err(|(_, e)| e)?;
    let s = sc.settings();
    let cfg = runs::config(
        &s,
        held.then_some(s.period),
        sc.simulation.duration,
        runs::SAMPLE_PERIOD,
    );
    simulate_arm_on(
        &robot.plant(),
        &robot.model,
        law_impl.as_ref(),
        traj.as_ref(),
        &robot.q0,
        &robot.qd0,
        &cfg,
    )
    .map(|rec| {
        let stops = rec
            .range_stops
            .iter()
            .map(|r| {
                format!(
                    "joint {} stopped at {:.4} rad (t = {:.3} s, {:.3} rad/s)",
                    r.joint + 1,
                    r.bound,
                    r.t,
                    r.speed
                )
            })
            .collect();
        (runs::points(&rec), stops)
    })
    .map_err(|e| runs::sim_error(&e))
}

/// Every (law, held/continuous) run of `sc` on one robot, in parallel,
/// with a note per run that hit a joint range.
fn run_robot<const N: usize>(sc: &Scenario, robot: &Prepared<N>) -> (Vec<Outcome>, Vec<String>) {
    let laws = &sc.controllers.0;
    let mut results: Vec<(usize, bool, RunResult)> = (0..laws.len())
        .flat_map(|i| [(i, true), (i, false)])
        .collect::<Vec<_>>()
        .into_par_iter()
        .map(|(i, held)| (i, held, run_one(sc, robot, laws[i], held)))
        .collect();
    results.sort_by_key(|r| (r.0, !r.1));
    let mut notes = Vec::new();
    let mut it = results.into_iter();
    let outcomes = laws
        .iter()
        .map(|&controller| {
            let mut next = |what: &str| match it.next() {
                Some((_, _, Ok((pts, stops)))) => {
                    if let Some(first) = stops.first() {
                        notes.push(format!(
                            "- {}_{}_{controller} ({what}): {} range stops, the first: {first}",
                            sc.name.0,
                            robot.name,
                            stops.len()
                        ));
                    }
                    Ok(pts)
                }
                Some((_, _, Err(e))) => Err(e),
                None => Err("missing".into()),
            };
            let held = next("held");
            let continuous = next("continuous");
            Outcome {
                job: Job {
                    scenario: sc.name.0.clone(),
                    model: robot.name.clone(),
                    controller,
                    moving: sc.trajectory.is_some(),
                },
                held,
                continuous,
            }
        })
        .collect();
    (outcomes, notes)
}

/// `simulate` on one robot, generic in the joint count: checks (`run =
/// false`) or runs.
struct OnArm<'a> {
    sc: &'a Scenario,
    preset: bool,
    run: bool,
}

impl ForArm for OnArm<'_> {
    type Output = RobotRuns;
    fn run<const N: usize>(self, arm: &Arm<N>) -> Self::Output {
        let prepared = prepare(self.sc, arm, self.preset)?;
        Ok(if self.run {
            run_robot(self.sc, &prepared)
        } else {
            (Vec::new(), Vec::new())
        })
    }
}

/// The source of a URDF robot of the file at `path`.
fn source(spec: &RobotSpec, path: &Path) -> Result<Option<Source>, Failure> {
    Ok(match spec {
        RobotSpec::Preset(_) => None,
        RobotSpec::Panda => Some(Source::panda(None, None)),
        RobotSpec::Urdf {
            path: file,
            base,
            tip,
        } => {
            let file = match path.parent() {
                Some(dir) if file.is_relative() => dir.join(file),
                _ => file.clone(),
            };
            let mut src = Source::urdf_file(&file, base, tip, None, None)?;
            // The scenario gives its own start (checked in `prepare`).
            src.needs_start = false;
            Some(src)
        }
    })
}

/// A UR5e preset as an [`Arm`] (its case is not used).
fn preset(model: Model) -> Arm<6> {
    Arm {
        name: model.name().into(),
        origin: model.name().into(),
        arm: runs::arm(model),
        case: gic::sim::paper::ur5e_case(),
    }
}

/// A robot's outcomes and range-stop notes, or the field its check failed.
type RobotRuns = Result<(Vec<Outcome>, Vec<String>), FieldError>;

/// Checks (`run = false`) or runs `sc` on `spec`.
fn on_robot(sc: &Scenario, spec: &RobotSpec, path: &Path, run: bool) -> Result<RobotRuns, Failure> {
    match (spec, source(spec, path)?) {
        (RobotSpec::Preset(m), _) => Ok(OnArm {
            sc,
            preset: true,
            run,
        }
        .run(&preset(*m))),
        (_, Some(src)) => arm_source::dispatch(
            &src,
            OnArm {
                sc,
                preset: false,
                run,
            },
        ),
        (_, None) => Err(Failure::Usage("no robot".into())),
    }
}

/// Runs the scenario file; returns the tables. Every output is written even
/// if a run fails; then the result is [`Failure::Runs`].
pub fn run(opts: &SimulateOpts) -> Result<String, Failure> {
    let start = Instant::now();
    let path = &opts.scenario;
    let text = std::fs::read_to_string(path)
        .map_err(|e| Failure::Usage(format!("cannot read scenario {}: {e}", path.display())))?;
    let bad = |e: String| Failure::Usage(format!("scenario {}: {e}", path.display()));
    let sc = scenario::parse(&text).map_err(bad)?;
    // Every robot loaded and checked before anything is written.
    for spec in &sc.robot.0 {
        if let Err((key, why)) = on_robot(&sc, spec, path, false).map_err(|e| match e {
            Failure::Usage(m) => bad(scenario::at_line(&text, "robot", &m)),
            other => other,
        })? {
            return Err(bad(scenario::at_line(&text, key, &why)));
        }
    }
    let out_dir = &opts.out.out;
    let mut out = Staging::new(out_dir).map_err(Failure::Usage)?;

    let robots: Vec<String> = sc.robot.0.iter().map(|r| r.to_string()).collect();
    let laws: Vec<&str> = sc.controllers.0.iter().map(|l| l.name()).collect();
    let safety = match &sc.safety {
        None => "no safety layer".to_string(),
        Some(s) => format!(
            "safety layer: SafeController::{}, torque limits {}, speed limits {}",
            if s.for_arm {
                format!("new(law, limits, {} s, &arm)", sc.simulation.hold_period)
            } else {
                format!(
                    "new_unchecked(law, limits, {} s)",
                    sc.simulation.hold_period
                )
            },
            s.torque
                .as_ref()
                .map_or("the robot's".into(), |t| format!("{:?} N·m", t.0)),
            s.speed
                .as_ref()
                .map_or("the robot's".into(), |t| format!("{:?} rad/s", t.0)),
        ),
    };
    let plant = if sc.plant.is_ideal() {
        String::new()
    } else {
        format!("plant: {}\n", describe_plant(&sc.plant))
    };
    let header = format!(
        "gic simulate {}: scenario {}, robots {}, controllers {}, {} s each\n{}\n{safety}\n{plant}\
         Lyapunov residual: companion run of each combination with continuous control (same integrator){}\n",
        path.display(),
        sc.name.0,
        robots.join(", "),
        laws.join(", "),
        sc.simulation.duration,
        runs::describe(&sc.settings()),
        if sc.safety.is_some() {
            ", of the safety layer's own storage V_sat (its passive law's), not the paper's V"
        } else {
            ""
        },
    );
    print!("{header}");

    let mut outcomes = Vec::new();
    let mut notes = Vec::new();
    for spec in &sc.robot.0 {
        let (o, n) = on_robot(&sc, spec, path, true)?.map_err(|(k, e)| bad(format!("{k}: {e}")))?;
        outcomes.extend(o);
        notes.extend(n);
    }
    let footer = if notes.is_empty() {
        String::new()
    } else {
        format!("Joint range stops:\n\n{}\n\n", notes.join("\n"))
    };
    let lyapunov = if sc.safety.is_some() {
        crate::format::LYAPUNOV_SAFETY
    } else {
        crate::format::LYAPUNOV_PLAIN
    };
    let (table, failed) =
        comparison::write_outputs(&mut out, &header, &outcomes, &footer, lyapunov)?;
    let files = out.commit().map_err(Failure::Io)?;
    print!("\n{table}");
    println!(
        "wrote {} files to {} in {:.1} s",
        files.len(),
        out_dir.display(),
        start.elapsed().as_secs_f64()
    );
    crate::failure::check_runs(table, failed, 2 * outcomes.len(), out_dir)
}

/// One line naming the plant options that differ from the ideal plant.
fn describe_plant(p: &PlantSpec) -> String {
    let mut parts = Vec::new();
    if p.gravity_compensation {
        parts.push("the robot compensates gravity (it is sent τ − G_model(q))".to_string());
    }
    if let Some(pl) = &p.payload {
        parts.push(format!(
            "payload {} kg at {:?} m, {}",
            pl.mass,
            pl.com,
            if pl.known {
                "declared (in the controller's model)"
            } else {
                "not declared (the controller's model and the robot's gravity compensation lack it)"
            }
        ));
    }
    if p.inertia_scale != 1.0 {
        parts.push(format!("link masses and inertias × {}", p.inertia_scale));
    }
    if p.armature_scale != 1.0 {
        parts.push(format!("armature × {}", p.armature_scale));
    }
    if let Some(d) = &p.joint_damping {
        parts.push(match d {
            scenario::PerJoint::All(x) => format!("joint damping {x} N·m·s/rad on every joint"),
            scenario::PerJoint::Each(v) => format!("joint damping {v:?} N·m·s/rad"),
        });
    }
    if let Some(t) = &p.torque_limits {
        parts.push(match t {
            FromRobot::Robot => "actuators clipped at the robot's torque limits".to_string(),
            FromRobot::Given(v) => format!("actuators clipped at {v:?} N·m"),
        });
    }
    if let Some(r) = &p.joint_ranges {
        parts.push(format!(
            "joint ranges {} ({} at a bound)",
            match r {
                FromRobot::Robot => "the robot's".to_string(),
                FromRobot::Given(r) => format!("{:?} to {:?} rad", r.lower, r.upper),
            },
            match p.at_range {
                AtRange::Stop => "hard stop",
                AtRange::Fail => "the run fails",
            }
        ));
    }
    parts.join("; ")
}
