//! Scenario files for `gic simulate`: TOML through serde, deserialized
//! through the library's checked constructors so that a file can never
//! build an unchecked rotation, a gain that is not positive definite or a
//! limit that is not finite and > 0.
//!
//! Every value type that carries a rule is its own type with
//! `#[serde(try_from = …)]` ([`Name`], [`Joints`], [`Gain3`], [`Gain6`],
//! [`Gains`], [`TargetRotation`], [`Trajectory`], [`Safety`], …), so the
//! rule is checked while the file is read and its error carries the line
//! of the offending value. The annotated format is
//! `examples/scenarios/paper_regulation.toml`.

use crate::args::SimSettings;
use serde::Deserialize;

mod fields;
mod safety;
#[cfg(test)]
mod tests;

pub use fields::{
    Controllers, Frame, Gains, Joints, Name, RobotSpec, Robots, Simulation, Target, Trajectory,
};
pub use safety::{AtRange, FromRobot, PerJoint, Plant, PositiveList, Safety};

/// A scenario, checked.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Heading of the tables and prefix of the output files.
    pub name: Name,
    /// One robot or several: a UR5e preset, `panda`, or a URDF chain.
    pub robot: Robots,
    /// The control laws to run (each on every robot).
    pub controllers: Controllers,
    /// Stiffness and damping (default: the paper's).
    #[serde(default)]
    pub gains: Gains,
    /// Start configuration [rad], one value per joint (default: the
    /// paper's `q₀` on a UR5e preset, `PANDA_START` (the ready pose with joint 5 at −0.5 rad) on the Panda; required
    /// for a URDF robot).
    #[serde(default)]
    pub q0: Option<Joints>,
    /// Start velocity [rad/s] (default: rest).
    #[serde(default)]
    pub qd0: Option<Joints>,
    /// The goal pose; required unless the trajectory is a joint path.
    #[serde(default)]
    pub target: Option<Target>,
    /// A desired motion; without one the target is held from `t = 0`.
    #[serde(default)]
    pub trajectory: Option<Trajectory>,
    /// Duration, hold period and integrator tolerances.
    #[serde(default)]
    pub simulation: Simulation,
    /// Wrap every controller in the safety layer.
    #[serde(default)]
    pub safety: Option<Safety>,
    /// The simulated robot's own physics (default: ideal, the controller's model).
    #[serde(default)]
    pub plant: Plant,
}

/// Reads a scenario: one line naming the line of the file and the field on
/// any error (syntax, unknown key, wrong type, broken rule).
pub fn parse(text: &str) -> Result<Scenario, String> {
    let de = toml::Deserializer::parse(text).map_err(|e| one_line(text, "", &e))?;
    let scenario: Scenario = serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        one_line(text, &path, e.inner())
    })?;
    scenario
        .check()
        .map_err(|(key, why)| at_line(text, key, &why))?;
    Ok(scenario)
}

/// `line N: key: why` for a rule on `key` (`q0`, or `table.field` such as
/// `safety.torque`): the line of the field inside its `[table]` if it is
/// written there, else of the table (or top-level key); no line if neither
/// is written.
pub fn at_line(text: &str, key: &str, why: &str) -> String {
    let line = match key.split_once('.') {
        None => key_line(text, key),
        Some((table, field)) => key_line(text, table).map(|t| {
            text.lines()
                .enumerate()
                .skip(t)
                .take_while(|(_, l)| !l.trim_start().starts_with('['))
                .find(|(_, l)| {
                    l.trim_start()
                        .strip_prefix(field)
                        .is_some_and(|rest| rest.trim_start().starts_with('='))
                })
                .map_or(t, |(i, _)| i + 1)
        }),
    };
    let line = line.map_or(String::new(), |l| format!("line {l}: "));
    format!("{line}{key}: {why}")
}

/// `line N: path: message` from a toml error. A table's own rule names its
/// key first (`hold_period: …`): the line is then that key's, not the
/// table's.
fn one_line(text: &str, path: &str, e: &toml::de::Error) -> String {
    let msg = e.message().lines().next().unwrap_or("invalid").trim();
    let line = e.span().map(|s| {
        let start = text[..s.start.min(text.len())].matches('\n').count();
        let key = msg.split(':').next().unwrap_or("");
        let is_key = !key.is_empty() && key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        // The value's lines: to the end of its span, or of its table.
        let end = text[..s.end.min(text.len())].matches('\n').count();
        let within = text
            .lines()
            .enumerate()
            .skip(start)
            .take_while(|(i, l)| *i <= end || !l.trim_start().starts_with('['))
            .find(|(_, l)| {
                is_key
                    && l.trim_start()
                        .strip_prefix(key)
                        .is_some_and(|rest| rest.trim_start().starts_with('='))
            });
        within.map_or(start, |(i, _)| i) + 1
    });
    let mut out = String::new();
    if let Some(l) = line {
        out.push_str(&format!("line {l}: "));
    }
    if !path.is_empty() && path != "." {
        out.push_str(&format!("{path}: "));
    }
    out.push_str(msg);
    out
}

/// The line (1-based) where a top-level key or `[table]` starts.
fn key_line(text: &str, key: &str) -> Option<usize> {
    text.lines()
        .position(|l| {
            let l = l.trim_start();
            l.starts_with(&format!("[{key}]"))
                || l.strip_prefix(key)
                    .is_some_and(|rest| rest.trim_start().starts_with('='))
        })
        .map(|i| i + 1)
}

impl Scenario {
    /// The rules that span several fields: `(top-level key, why)`.
    fn check(&self) -> Result<(), (&'static str, String)> {
        match (&self.trajectory, &self.target) {
            (Some(Trajectory::JointPath { .. }), Some(_)) => Err((
                "target",
                "not used with a joint-path trajectory (its goal is FK of the path's end); remove it".into(),
            )),
            (Some(Trajectory::JointPath { .. }), None) => Ok(()),
            (_, None) => Err((
                "target",
                "missing: a [target] table is required unless the trajectory is a joint path".into(),
            )),
            _ => Ok(()),
        }?;
        let p = &self.plant;
        if !(p.inertia_scale.is_finite() && p.inertia_scale > 0.0) {
            return Err((
                "plant.inertia_scale",
                format!("{} must be finite and > 0", p.inertia_scale),
            ));
        }
        if !(p.armature_scale.is_finite() && p.armature_scale >= 0.0) {
            return Err((
                "plant.armature_scale",
                format!("{} must be finite and ≥ 0", p.armature_scale),
            ));
        }
        let damping = match &p.joint_damping {
            Some(PerJoint::All(x)) => vec![*x],
            Some(PerJoint::Each(v)) => v.clone(),
            None => vec![],
        };
        if let Some(i) = damping.iter().position(|b| !(b.is_finite() && *b >= 0.0)) {
            return Err((
                "plant.joint_damping",
                format!(
                    "entry {} is {} N·m·s/rad, not finite and ≥ 0",
                    i + 1,
                    damping[i]
                ),
            ));
        }
        if let Some(FromRobot::Given(v)) = &p.torque_limits {
            PositiveList::try_from(v.clone()).map_err(|e| ("plant.torque_limits", e))?;
        }
        if let Some(FromRobot::Given(r)) = &p.joint_ranges {
            let bad = r.lower.len() != r.upper.len()
                || r.lower
                    .iter()
                    .zip(&r.upper)
                    .any(|(lo, hi)| lo.partial_cmp(hi) != Some(std::cmp::Ordering::Less));
            if bad {
                return Err((
                    "plant.joint_ranges",
                    "lower and upper need one value per joint each, with lower < upper".into(),
                ));
            }
        }
        if let Some(Trajectory::Cubic { duration } | Trajectory::JointPath { duration, .. }) =
            &self.trajectory
        {
            if *duration > self.simulation.duration {
                return Err((
                    "trajectory",
                    format!(
                        "duration {duration} s is longer than the simulation's {} s",
                        self.simulation.duration
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The hold period and tolerances as the runs take them.
    pub fn settings(&self) -> SimSettings {
        SimSettings {
            period: self.simulation.hold_period,
            rtol: self.simulation.rtol,
            atol: self.simulation.atol,
        }
    }
}
