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

use super::args::{check_duration, check_period, check_tolerance, Law, Model, SimSettings};
use clap::ValueEnum;
use gic::control::{Controller, Limits, Potential};
use gic::nalgebra::{Matrix3, Matrix6, Quaternion, Rotation3, UnitQuaternion, Vector3};
use gic::sim::paper;
use gic::so3;
use serde::{Deserialize, Deserializer};
use std::path::PathBuf;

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

/// A scenario name: 1–64 characters from `A–Z a–z 0–9 _ -` (it names files).
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(try_from = "String")]
pub struct Name(pub String);

impl TryFrom<String> for Name {
    type Error = String;
    fn try_from(s: String) -> Result<Self, String> {
        let ok = !s.is_empty()
            && s.len() <= 64
            && s.chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
        if ok {
            Ok(Name(s))
        } else {
            Err(format!(
                "'{s}' is not a name: use 1 to 64 of A-Z a-z 0-9 _ - (it prefixes the output files)"
            ))
        }
    }
}

/// A [`ValueEnum`] read from a string by its command-line name, so the file
/// and the command line accept the same names.
fn value_enum<'de, D: Deserializer<'de>, T: ValueEnum>(d: D, what: &str) -> Result<T, D::Error> {
    let s = String::deserialize(d)?;
    T::from_str(&s, false).map_err(|_| {
        let names: Vec<String> = T::value_variants()
            .iter()
            .filter_map(|v| v.to_possible_value().map(|p| p.get_name().to_string()))
            .collect();
        serde::de::Error::custom(format!(
            "unknown {what} '{s}': expected one of {}",
            names.join(", ")
        ))
    })
}

impl<'de> Deserialize<'de> for Model {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        value_enum(d, "robot")
    }
}

/// A robot of a scenario.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RobotSpec {
    /// A UR5e preset (`ur5e`, `ur5e-seo2024`, `ur5e-bare`).
    Preset(Model),
    /// `panda`: the embedded Franka Panda URDF, `panda_link0` to
    /// `panda_link8`, 0.1 kg·m² armature per joint.
    Panda,
    /// `{ urdf = "FILE", base = "LINK", tip = "LINK" }`: a chain from a URDF
    /// file (a relative path is relative to the scenario file's folder),
    /// 0.1 kg·m² armature per joint.
    Urdf {
        /// The file, as written.
        path: PathBuf,
        /// Base link.
        base: String,
        /// Tip link.
        tip: String,
    },
}

impl std::fmt::Display for RobotSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RobotSpec::Preset(m) => write!(f, "{m}"),
            RobotSpec::Panda => f.write_str("panda"),
            RobotSpec::Urdf { path, base, tip } => {
                write!(f, "{} ({base} to {tip})", path.display())
            }
        }
    }
}

/// The `{ urdf, base, tip }` table as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct UrdfSpec {
    urdf: PathBuf,
    base: String,
    tip: String,
}

impl<'de> Deserialize<'de> for RobotSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = RobotSpec;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a robot name or a table { urdf, base, tip }")
            }
            fn visit_str<E: serde::de::Error>(self, s: &str) -> Result<RobotSpec, E> {
                if s == "panda" {
                    return Ok(RobotSpec::Panda);
                }
                Model::from_str(s, false).map(RobotSpec::Preset).map_err(|_| {
                    E::custom(format!(
                        "unknown robot '{s}': expected one of ur5e-seo2024, ur5e, ur5e-bare, panda, \
                         or a table {{ urdf = \"FILE\", base = \"LINK\", tip = \"LINK\" }}"
                    ))
                })
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                map: A,
            ) -> Result<RobotSpec, A::Error> {
                let u = UrdfSpec::deserialize(serde::de::value::MapAccessDeserializer::new(map))?;
                Ok(RobotSpec::Urdf {
                    path: u.urdf,
                    base: u.base,
                    tip: u.tip,
                })
            }
        }
        d.deserialize_any(V)
    }
}

impl<'de> Deserialize<'de> for Law {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        value_enum(d, "controller")
    }
}

/// One or several robots, each at most once.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(try_from = "OneOrMany<RobotSpec>")]
pub struct Robots(pub Vec<RobotSpec>);

/// The laws, each at most once, at least one.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(try_from = "OneOrMany<Law>")]
pub struct Controllers(pub Vec<Law>);

/// A single value or a list (`robot = "ur5e"` or `robot = ["ur5e", …]`);
/// the element's own error (an unknown name) comes through.
#[derive(Debug)]
pub enum OneOrMany<T> {
    /// One value.
    One(T),
    /// A list.
    Many(Vec<T>),
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for OneOrMany<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>> serde::de::Visitor<'de> for V<T> {
            type Value = OneOrMany<T>;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a name or a list of names")
            }
            fn visit_str<E: serde::de::Error>(self, s: &str) -> Result<Self::Value, E> {
                T::deserialize(serde::de::value::StrDeserializer::<E>::new(s)).map(OneOrMany::One)
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                map: A,
            ) -> Result<Self::Value, A::Error> {
                T::deserialize(serde::de::value::MapAccessDeserializer::new(map))
                    .map(OneOrMany::One)
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<Self::Value, A::Error> {
                let mut v = Vec::new();
                while let Some(x) = seq.next_element()? {
                    v.push(x);
                }
                Ok(OneOrMany::Many(v))
            }
        }
        d.deserialize_any(V(std::marker::PhantomData))
    }
}

fn distinct<T: PartialEq + std::fmt::Display>(v: OneOrMany<T>) -> Result<Vec<T>, String> {
    let v = match v {
        OneOrMany::One(x) => vec![x],
        OneOrMany::Many(v) => v,
    };
    if v.is_empty() {
        return Err("the list is empty".into());
    }
    for (i, x) in v.iter().enumerate() {
        if v[..i].contains(x) {
            return Err(format!("'{x}' is listed twice"));
        }
    }
    Ok(v)
}

impl TryFrom<OneOrMany<RobotSpec>> for Robots {
    type Error = String;
    fn try_from(v: OneOrMany<RobotSpec>) -> Result<Self, String> {
        distinct(v).map(Robots)
    }
}

impl TryFrom<OneOrMany<Law>> for Controllers {
    type Error = String;
    fn try_from(v: OneOrMany<Law>) -> Result<Self, String> {
        distinct(v).map(Controllers)
    }
}

/// Finite joint values, one per joint (1 to 64; the count is checked
/// against each robot's when the robot is loaded, [`Joints::of`]).
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(try_from = "Vec<f64>")]
pub struct Joints(pub Vec<f64>);

impl TryFrom<Vec<f64>> for Joints {
    type Error = String;
    fn try_from(v: Vec<f64>) -> Result<Self, String> {
        if v.is_empty() || v.len() > 64 {
            return Err(format!("expected 1 to 64 joint values, found {}", v.len()));
        }
        finite(&v)?;
        Ok(Joints(v))
    }
}

impl Joints {
    /// The values as an `N`-vector.
    ///
    /// # Errors
    /// A message naming both counts if there are not `N` values.
    pub fn of<const N: usize>(
        &self,
        robot: &str,
    ) -> Result<gic::nalgebra::SVector<f64, N>, String> {
        if self.0.len() == N {
            Ok(gic::nalgebra::SVector::from_column_slice(&self.0))
        } else {
            Err(format!(
                "has {} values; robot {robot} has {N} joints",
                self.0.len()
            ))
        }
    }
}

fn finite(v: &[f64]) -> Result<(), String> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(format!("entry {} is {}, not a finite number", i + 1, v[i])),
        None => Ok(()),
    }
}

/// A gain as its diagonal (`[a, b, c]`) or in full (`[[…], […], […]]`, rows).
#[derive(Debug, Deserialize)]
#[serde(
    untagged,
    expecting = "a gain: a list of its diagonal entries, or a list of rows (a full matrix)"
)]
pub enum GainSpec {
    /// The diagonal.
    Diagonal(Vec<f64>),
    /// The rows of the full matrix.
    Full(Vec<Vec<f64>>),
}

impl GainSpec {
    /// Row-major entries of the `n × n` matrix.
    fn entries(self, n: usize) -> Result<Vec<f64>, String> {
        let out = match self {
            GainSpec::Diagonal(d) => {
                if d.len() != n {
                    return Err(format!(
                        "a diagonal gain needs {n} entries, found {}",
                        d.len()
                    ));
                }
                let mut m = vec![0.0; n * n];
                for (i, x) in d.into_iter().enumerate() {
                    m[i * n + i] = x;
                }
                m
            }
            GainSpec::Full(rows) => {
                if rows.len() != n || rows.iter().any(|r| r.len() != n) {
                    return Err(format!("a full gain needs {n} rows of {n} entries"));
                }
                rows.into_iter().flatten().collect()
            }
        };
        finite(&out)?;
        Ok(out)
    }
}

/// A 3 × 3 gain (checked symmetric positive definite with the others, in [`Gains`]).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(try_from = "GainSpec")]
pub struct Gain3(pub Matrix3<f64>);

/// A 6 × 6 gain (checked symmetric positive definite with the others, in [`Gains`]).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(try_from = "GainSpec")]
pub struct Gain6(pub Matrix6<f64>);

impl TryFrom<GainSpec> for Gain3 {
    type Error = String;
    fn try_from(g: GainSpec) -> Result<Self, String> {
        Ok(Gain3(Matrix3::from_row_slice(&g.entries(3)?)))
    }
}

impl TryFrom<GainSpec> for Gain6 {
    type Error = String;
    fn try_from(g: GainSpec) -> Result<Self, String> {
        Ok(Gain6(Matrix6::from_row_slice(&g.entries(6)?)))
    }
}

/// The `[gains]` table as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GainsSpec {
    kp: Option<Gain3>,
    kr: Option<Gain3>,
    kb: Option<Gain3>,
    kpsi: Option<Gain3>,
    kxi: Option<Gain6>,
    kd: Option<Gain6>,
}

/// The three controllers built from the gains through
/// [`Controller::new`], which checks every gain (finite, symmetric,
/// positive definite). Unset gains are the paper's.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(try_from = "GainsSpec")]
pub struct Gains {
    /// GIC-1, GIC-2 and GIC-2*, in [`Law::ALL`] order.
    pub controllers: [Controller; 3],
}

impl Default for Gains {
    fn default() -> Self {
        let all = GainsSpec {
            kp: None,
            kr: None,
            kb: None,
            kpsi: None,
            kxi: None,
            kd: None,
        };
        // The paper's gains are positive definite.
        Gains::try_from(all).unwrap_or_else(|_| unreachable!("the paper's gains are valid"))
    }
}

impl TryFrom<GainsSpec> for Gains {
    type Error = String;
    fn try_from(g: GainsSpec) -> Result<Self, String> {
        let p = paper::gains();
        let kp = g.kp.map_or(p.kp, |k| k.0);
        let kr = g.kr.map_or(p.kr, |k| k.0);
        let kd = g.kd.map_or(p.kd, |k| k.0);
        let k_xi = match (g.kxi, g.kb, g.kpsi) {
            (Some(_), Some(_), _) | (Some(_), _, Some(_)) => {
                return Err(
                    "give either kxi (6 × 6) or kb and kpsi (3 × 3 blocks), not both".into(),
                )
            }
            (Some(k), None, None) => k.0,
            (None, kb, kpsi) => {
                let mut k = Matrix6::zeros();
                k.fixed_view_mut::<3, 3>(0, 0)
                    .copy_from(&kb.map_or(p.kb, |k| k.0));
                k.fixed_view_mut::<3, 3>(3, 3)
                    .copy_from(&kpsi.map_or(p.kpsi, |k| k.0));
                k
            }
        };
        let build = |potential| Controller::new(potential, kd).map_err(|e| e.to_string());
        Ok(Gains {
            controllers: [
                build(Potential::lie_group(kp, kr))?,
                build(Potential::LieAlgebra { k_xi })?,
                build(Potential::LieAlgebraExact { k_xi })?,
            ],
        })
    }
}

impl Gains {
    /// The controller of a law.
    pub fn controller(&self, law: Law) -> Controller {
        match law {
            Law::Gic1 => self.controllers[0],
            Law::Gic2 => self.controllers[1],
            Law::Gic2Exact => self.controllers[2],
        }
    }
}

/// The goal pose.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Target {
    /// Flange position in the base frame [m].
    pub position: Position,
    /// Flange rotation.
    pub rotation: TargetRotation,
}

/// Three finite coordinates [m].
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(try_from = "[f64; 3]")]
pub struct Position(pub Vector3<f64>);

impl TryFrom<[f64; 3]> for Position {
    type Error = String;
    fn try_from(v: [f64; 3]) -> Result<Self, String> {
        finite(&v)?;
        Ok(Position(Vector3::from(v)))
    }
}

/// What a target rotation is relative to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Frame {
    /// `R_d = R` in the base frame.
    #[default]
    Base,
    /// `R_d = R · R₀` with `R₀ = FK(q₀).R` (a base-frame axis applied to
    /// the start orientation, as the paper's target).
    Start,
}

/// The `rotation` table as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotationSpec {
    axis: Option<[f64; 3]>,
    angle: Option<f64>,
    quaternion: Option<[f64; 4]>,
    #[serde(default)]
    relative_to: Frame,
}

/// Tolerance on a quaternion's norm: `|‖q‖ − 1| ≤` this.
pub const QUATERNION_NORM_TOLERANCE: f64 = 1e-6;

/// A rotation built by a checked constructor ([`so3::exp`] of an
/// axis-angle, or a unit quaternion passed through
/// [`so3::rotation_from_matrix`]), and its frame.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(try_from = "RotationSpec")]
pub struct TargetRotation {
    /// The rotation `R`.
    pub rotation: Rotation3<f64>,
    /// What `R` is relative to.
    pub relative_to: Frame,
}

impl TryFrom<RotationSpec> for TargetRotation {
    type Error = String;
    fn try_from(r: RotationSpec) -> Result<Self, String> {
        let rotation = match (r.axis, r.angle, r.quaternion) {
            (Some(axis), Some(angle), None) => {
                finite(&axis)?;
                let axis = Vector3::from(axis);
                let norm = axis.norm();
                if !(norm > 0.0 && norm.is_finite() && angle.is_finite()) {
                    return Err(
                        "the axis must be a non-zero finite vector and the angle finite".into(),
                    );
                }
                // The axis is normalised (as the paper's (1, 1, 1)/√3).
                so3::exp(&(axis.normalize() * angle))
            }
            (None, None, Some(q)) => {
                finite(&q)?;
                let q = Quaternion::new(q[0], q[1], q[2], q[3]);
                let norm = q.norm();
                if (norm - 1.0).abs() > QUATERNION_NORM_TOLERANCE {
                    return Err(format!(
                        "the quaternion [w, x, y, z] has norm {norm}, not 1 (within {QUATERNION_NORM_TOLERANCE})"
                    ));
                }
                let m = UnitQuaternion::from_quaternion(q).to_rotation_matrix();
                so3::rotation_from_matrix(m.matrix()).map_err(|e| e.to_string())?
            }
            _ => {
                return Err(
                    "give either axis and angle (axis-angle) or quaternion = [w, x, y, z]".into(),
                )
            }
        };
        Ok(TargetRotation {
            rotation,
            relative_to: r.relative_to,
        })
    }
}

/// The `[trajectory]` table as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrajectorySpec {
    kind: String,
    duration: f64,
    end: Option<Vec<f64>>,
}

/// A desired motion.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(try_from = "TrajectorySpec")]
pub enum Trajectory {
    /// The paper's cubic from `FK(q₀)` to the target over `duration`, then held.
    Cubic {
        /// [s]
        duration: f64,
    },
    /// `gic::sim::JointPath` from `q₀` to `end` over `duration`, then held.
    JointPath {
        /// End configuration [rad], one value per joint.
        end: Joints,
        /// [s]
        duration: f64,
    },
}

impl TryFrom<TrajectorySpec> for Trajectory {
    type Error = String;
    fn try_from(t: TrajectorySpec) -> Result<Self, String> {
        if !(t.duration.is_finite() && t.duration > 0.0) {
            return Err(format!("duration {} must be finite and > 0", t.duration));
        }
        match (t.kind.as_str(), t.end) {
            ("cubic", None) => Ok(Trajectory::Cubic {
                duration: t.duration,
            }),
            ("cubic", Some(_)) => Err("a cubic goes to the [target]: remove `end`".into()),
            ("joint-path", Some(end)) => Ok(Trajectory::JointPath {
                end: Joints::try_from(end)?,
                duration: t.duration,
            }),
            ("joint-path", None) => Err("a joint path needs `end` (one value per joint)".into()),
            (other, _) => Err(format!(
                "unknown kind '{other}': expected cubic or joint-path"
            )),
        }
    }
}

/// The `[simulation]` table, checked with the command line's rules.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(try_from = "SimulationSpec")]
pub struct Simulation {
    /// Simulated time [s].
    pub duration: f64,
    /// Zero-order-hold period of the torque [s].
    pub hold_period: f64,
    /// Dormand–Prince relative tolerance.
    pub rtol: f64,
    /// Dormand–Prince absolute tolerance.
    pub atol: f64,
}

impl Default for Simulation {
    fn default() -> Self {
        let s = SimSettings::default();
        Simulation {
            duration: paper::DURATION,
            hold_period: s.period,
            rtol: s.rtol,
            atol: s.atol,
        }
    }
}

/// The `[simulation]` table as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationSpec {
    duration: Option<f64>,
    hold_period: Option<f64>,
    rtol: Option<f64>,
    atol: Option<f64>,
}

impl TryFrom<SimulationSpec> for Simulation {
    type Error = String;
    fn try_from(s: SimulationSpec) -> Result<Self, String> {
        let d = Simulation::default();
        let field = |name: &str, r: Result<f64, String>| r.map_err(|e| format!("{name}: {e}"));
        Ok(Simulation {
            duration: field("duration", check_duration(s.duration.unwrap_or(d.duration)))?,
            hold_period: field(
                "hold_period",
                check_period(s.hold_period.unwrap_or(d.hold_period)),
            )?,
            rtol: field("rtol", check_tolerance(s.rtol.unwrap_or(d.rtol)))?,
            atol: field("atol", check_tolerance(s.atol.unwrap_or(d.atol)))?,
        })
    }
}

/// The `[safety]` table, checked entry by entry (finite and > 0) while
/// read; the counts and the robot's own limits are applied per robot
/// ([`Safety::limits`]).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Safety {
    /// Torque limits [N·m], one per joint; default: the robot's
    /// (`Limits::ur5e()` on a UR5e preset, the URDF's `effort`).
    #[serde(default)]
    pub torque: Option<PositiveList>,
    /// Speed limits [rad/s]; default: the robot's (π on a UR5e preset,
    /// the URDF's `velocity`).
    #[serde(default)]
    pub speed: Option<PositiveList>,
    /// Torque-rate limits [N·m/s] (optional).
    #[serde(default)]
    pub torque_rate: Option<PositiveList>,
    /// Check the arm against the period and fix the stiffness scale for it
    /// (`SafeController::new`, the default), or not
    /// (`SafeController::new_unchecked`, `for_arm = false`).
    #[serde(default = "checked")]
    pub for_arm: bool,
}

/// The default of `[safety] for_arm`: the arm-aware constructor.
fn checked() -> bool {
    true
}

/// Per-joint values, each finite and > 0 (1 to 64 of them).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(try_from = "Vec<f64>")]
pub struct PositiveList(pub Vec<f64>);

impl TryFrom<Vec<f64>> for PositiveList {
    type Error = String;
    fn try_from(v: Vec<f64>) -> Result<Self, String> {
        if v.is_empty() || v.len() > 64 {
            return Err(format!("expected 1 to 64 values, found {}", v.len()));
        }
        match v.iter().position(|x| !(x.is_finite() && *x > 0.0)) {
            Some(i) => Err(format!("entry {} is {}, not finite and > 0", i + 1, v[i])),
            None => Ok(PositiveList(v)),
        }
    }
}

impl PositiveList {
    fn of<const N: usize>(&self, robot: &str) -> Result<gic::nalgebra::SVector<f64, N>, String> {
        Joints(self.0.clone()).of::<N>(robot)
    }
}

impl Safety {
    /// The limits on an `N`-joint robot whose own limits are `own` (`None`
    /// for an arm without them): `(field, why)` on an error.
    pub fn limits<const N: usize>(
        &self,
        robot: &str,
        own: Option<Limits<N>>,
    ) -> Result<Limits<N>, (&'static str, String)> {
        let pick = |field: &'static str,
                    given: &Option<PositiveList>,
                    own: Option<gic::nalgebra::SVector<f64, N>>| {
            match (given, own) {
                (Some(v), _) => v.of::<N>(robot).map_err(|e| (field, e)),
                (None, Some(o)) => Ok(o),
                (None, None) => Err((
                    field,
                    format!("robot {robot} has no limits of its own: give {field} (one value per joint)"),
                )),
            }
        };
        let torque = pick("torque", &self.torque, own.map(|l| *l.torque()))?;
        let speed = pick("speed", &self.speed, own.map(|l| *l.joint_speed()))?;
        let why = |e: gic::control::ControlError| ("torque", e.to_string());
        let mut limits = Limits::new(torque, speed).map_err(why)?;
        if let Some(rate) = &self.torque_rate {
            let rate = rate.of::<N>(robot).map_err(|e| ("torque_rate", e))?;
            limits = limits.with_torque_rate(rate).map_err(why)?;
        }
        Ok(limits)
    }
}

/// Where a plant's per-joint values come from: the robot's own (`"robot"`:
/// the URDF's `<limit>`, or `Limits::ur5e()` on a UR5e preset) or a list.
#[derive(Debug, Clone, PartialEq)]
pub enum FromRobot<T> {
    /// The robot's own.
    Robot,
    /// As given.
    Given(T),
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for FromRobot<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw<T> {
            Word(String),
            Value(T),
        }
        match Raw::<T>::deserialize(d)? {
            Raw::Word(w) if w == "robot" => Ok(FromRobot::Robot),
            Raw::Word(w) => Err(serde::de::Error::custom(format!(
                "'{w}': expected \"robot\" (the robot's own values) or the values themselves"
            ))),
            Raw::Value(v) => Ok(FromRobot::Given(v)),
        }
    }
}

/// One value for every joint, or one per joint.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum PerJoint {
    /// The same for every joint.
    All(f64),
    /// One per joint.
    Each(Vec<f64>),
}

impl PerJoint {
    pub fn of<const N: usize>(
        &self,
        robot: &str,
    ) -> Result<gic::nalgebra::SVector<f64, N>, String> {
        match self {
            PerJoint::All(x) => Ok(gic::nalgebra::SVector::repeat(*x)),
            PerJoint::Each(v) => Joints(v.clone()).of::<N>(robot),
        }
    }
}

/// A payload on the last link: mass [kg], centre of mass [m] and the
/// inertia about it [kg·m²] (diagonal `[ixx, iyy, izz]` or rows) in the
/// flange frame, and whether the robot (and the controller's model) knows
/// it.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PayloadSpec {
    /// Mass [kg].
    pub mass: f64,
    /// Centre of mass in the flange frame [m] (default: the origin).
    #[serde(default)]
    pub com: [f64; 3],
    /// Inertia about the centre of mass [kg·m²] (default: zero, a point mass).
    #[serde(default)]
    pub inertia: Option<Gain3Any>,
    /// Declared to the robot: the controller's model includes it and a
    /// robot that compensates gravity adds its gravity. Default false.
    #[serde(default)]
    pub known: bool,
}

/// A 3 × 3 matrix as its diagonal or its rows (any sign: checked by the
/// library's constructor that uses it).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(try_from = "GainSpec")]
pub struct Gain3Any(pub Matrix3<f64>);

impl TryFrom<GainSpec> for Gain3Any {
    type Error = String;
    fn try_from(g: GainSpec) -> Result<Self, String> {
        Ok(Gain3Any(Matrix3::from_row_slice(&g.entries(3)?)))
    }
}

/// Joint ranges as given.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RangesSpec {
    /// Lower bounds [rad], one per joint.
    pub lower: Vec<f64>,
    /// Upper bounds [rad], one per joint.
    pub upper: Vec<f64>,
}

/// What a joint does at an end of its range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AtRange {
    /// A hard, inelastic stop (reported under the tables).
    #[default]
    Stop,
    /// The run fails.
    Fail,
}

/// The `[plant]` table: the simulated robot's own physics, apart from the
/// controller's model (every key optional; defaults: the ideal plant).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plant {
    /// The robot adds the gravity of what it believes it is (its own links,
    /// plus the payload if `known`), as UR's `direct_torque` and
    /// libfranka's torque interface do; the controller's command is sent
    /// as `τ − G_model(q)`.
    #[serde(default)]
    pub gravity_compensation: bool,
    /// A payload on the last link of the simulated robot.
    #[serde(default)]
    pub payload: Option<PayloadSpec>,
    /// The simulated links' masses and inertias × this (> 0; default 1).
    #[serde(default = "one")]
    pub inertia_scale: f64,
    /// The simulated armature × this (≥ 0; default 1).
    #[serde(default = "one")]
    pub armature_scale: f64,
    /// Viscous joint friction [N·m·s/rad], ≥ 0: one value or one per joint.
    #[serde(default)]
    pub joint_damping: Option<PerJoint>,
    /// Actuator clipping [N·m]: `"robot"` or one value per joint.
    #[serde(default)]
    pub torque_limits: Option<FromRobot<Vec<f64>>>,
    /// Joint ranges [rad]: `"robot"` (the URDF's) or `{ lower, upper }`.
    #[serde(default)]
    pub joint_ranges: Option<FromRobot<RangesSpec>>,
    /// At a range: `"stop"` (default) or `"fail"`.
    #[serde(default)]
    pub at_range: AtRange,
}

fn one() -> f64 {
    1.0
}

impl Default for Plant {
    fn default() -> Self {
        Plant {
            gravity_compensation: false,
            payload: None,
            inertia_scale: 1.0,
            armature_scale: 1.0,
            joint_damping: None,
            torque_limits: None,
            joint_ranges: None,
            at_range: AtRange::Stop,
        }
    }
}

impl Plant {
    /// Whether every key is at its default (the ideal plant).
    pub fn is_ideal(&self) -> bool {
        *self == Plant::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = "name = \"t\"\nrobot = \"ur5e\"\ncontrollers = \"gic2\"\n\
        [target]\nposition = [-0.5, 0.3, 0.5]\nrotation = { axis = [0, 0, 1], angle = 0.5 }\n";

    fn err(text: &str) -> String {
        parse(text).unwrap_err()
    }

    #[test]
    fn minimal_file_takes_the_paper_defaults() {
        let s = parse(MINIMAL).unwrap();
        assert_eq!(s.name.0, "t");
        assert_eq!(s.robot.0, vec![RobotSpec::Preset(Model::Ur5e)]);
        assert_eq!(s.controllers.0, vec![Law::Gic2]);
        // The start defaults per robot (the paper's q0 on a UR5e preset).
        assert_eq!((&s.q0, &s.qd0), (&None, &None));
        assert!(s.plant.is_ideal());
        assert_eq!(s.simulation, Simulation::default());
        assert_eq!(s.settings(), SimSettings::default());
        let [g1, g2, g2x] = paper::controllers().unwrap().map(|c| c.1);
        assert_eq!(s.gains.controllers, [g1, g2, g2x]);
        assert!(s.trajectory.is_none() && s.safety.is_none());
        let r = s.target.unwrap().rotation;
        assert_eq!(r.relative_to, Frame::Base);
        assert!((so3::log(&r.rotation) - Vector3::new(0.0, 0.0, 0.5)).norm() < 1e-15);
    }

    #[test]
    fn gains_diagonal_or_full_and_checked() {
        let full = format!(
            "{MINIMAL}[gains]\nkp = [[100, 10, 0], [10, 100, 0], [0, 0, 100]]\nkd = [50, 50, 50, 50, 50, 50]\n"
        );
        let s = parse(&full).unwrap();
        match s.gains.controller(Law::Gic1).potential() {
            Potential::LieGroup { kp, .. } => assert_eq!(kp[(0, 1)], 10.0),
            p => panic!("{p:?}"),
        }
        let not_spd = format!("{MINIMAL}[gains]\nkd = [50, 50, -50, 50, 50, 50]\n");
        let e = err(&not_spd);
        assert!(
            e.contains("line 7") && e.contains("gains") && e.contains("K_d"),
            "{e}"
        );
        let asym = format!("{MINIMAL}[gains]\nkr = [[1, 2, 0], [0, 1, 0], [0, 0, 1]]\n");
        assert!(err(&asym).contains("K_R"), "{}", err(&asym));
        let short = format!("{MINIMAL}[gains]\nkb = [1, 2]\n");
        let e = err(&short);
        assert!(
            e.contains("gains.kb") && e.contains("needs 3 entries") && e.contains("line 8"),
            "{e}"
        );
        let both = format!("{MINIMAL}[gains]\nkb = [1, 1, 1]\nkxi = [1, 1, 1, 1, 1, 1]\n");
        assert!(err(&both).contains("not both"));
    }

    #[test]
    fn rotations_are_checked() {
        let with = |rot: &str| MINIMAL.replace("{ axis = [0, 0, 1], angle = 0.5 }", rot);
        // A unit quaternion (w, x, y, z): 90° about z.
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let s = parse(&with(&format!("{{ quaternion = [{h}, 0, 0, {h}] }}"))).unwrap();
        let r = s.target.unwrap().rotation.rotation;
        assert!(
            (so3::log(&r) - Vector3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2)).norm() < 1e-15
        );
        let e = err(&with("{ quaternion = [1, 0, 0, 0.1] }"));
        assert!(
            e.contains("line 6") && e.contains("target.rotation") && e.contains("norm"),
            "{e}"
        );
        let e = err(&with("{ axis = [0, 0, 0], angle = 1 }"));
        assert!(e.contains("non-zero"), "{e}");
        let e = err(&with("{ axis = [0, 0, 1] }"));
        assert!(e.contains("either axis and angle"), "{e}");
        let e = err(&with(
            "{ axis = [0, 0, 1], angle = 1, quaternion = [1, 0, 0, 0] }",
        ));
        assert!(e.contains("either"), "{e}");
        let e = err(&with(
            "{ axis = [0, 0, 1], angle = 1, relative_to = \"tool\" }",
        ));
        assert!(e.contains("relative_to") || e.contains("tool"), "{e}");
        let s = parse(&with(
            "{ axis = [0, 0, 1], angle = 1, relative_to = \"start\" }",
        ))
        .unwrap();
        assert_eq!(s.target.unwrap().rotation.relative_to, Frame::Start);
    }

    #[test]
    fn every_error_names_field_and_line() {
        let cases: [(&str, &str, &str); 11] = [
            (
                "robot = \"ur5e\"",
                "robot = \"kuka\"",
                "unknown robot 'kuka'",
            ),
            (
                "robot = \"ur5e\"",
                "robot = [\"ur5e\", \"ur5e\"]",
                "listed twice",
            ),
            ("controllers = \"gic2\"", "controllers = []", "empty"),
            (
                "controllers = \"gic2\"",
                "controllers = \"gic3\"",
                "unknown controller 'gic3'",
            ),
            ("name = \"t\"", "name = \"a b\"", "not a name"),
            ("name = \"t\"", "name = \"t\"\nq0 = []", "q0"),
            ("name = \"t\"", "name = \"t\"\nbogus = 1", "bogus"),
            (
                "[target]",
                "[simulation]\nhold_period = 0.003\n[target]",
                "must divide 0.01",
            ),
            (
                "[target]",
                "[simulation]\nduration = 0.015\n[target]",
                "multiple of 0.01",
            ),
            (
                "[target]",
                "[safety]\ntorque = [1, 1, 1, 1, 1, -1]\nspeed = [1, 1, 1, 1, 1, 1]\n[target]",
                "entry 6 is -1",
            ),
            (
                "[target]",
                "[trajectory]\nkind = \"spline\"\nduration = 1\n[target]",
                "unknown kind",
            ),
        ];
        for (from, to, needle) in cases {
            let text = MINIMAL.replace(from, to);
            let e = err(&text);
            assert!(e.contains(needle), "{to}: {e}");
            assert!(e.starts_with("line "), "{to}: {e}");
            assert!(!e.contains('\n'), "{to}: {e}");
        }
        // Syntax errors too.
        let e = err("name = \n");
        assert!(e.starts_with("line 1"), "{e}");
        // Cross-field rules name the key's line.
        let e = err(&MINIMAL.replace(
            "[target]",
            "[trajectory]\nkind = \"joint-path\"\nend = [0, 0, 0, 0, 0, 0]\nduration = 1\n[target]",
        ));
        assert!(e.starts_with("line 8: target: not used"), "{e}");
        let e = err("name = \"t\"\nrobot = \"ur5e\"\ncontrollers = \"gic1\"\n");
        assert!(e.contains("target: missing"), "{e}");
        let e = err(&MINIMAL.replace(
            "[target]",
            "[trajectory]\nkind = \"cubic\"\nduration = 9\n[target]",
        ));
        assert!(
            e.starts_with("line 4: trajectory: duration 9 s is longer"),
            "{e}"
        );
    }

    #[test]
    fn plant_options_are_read_and_checked() {
        let with = |plant: &str| format!("{MINIMAL}[plant]\n{plant}\n");
        let s = parse(&with(
            "gravity_compensation = true\npayload = { mass = 1.0, com = [0, 0, 0.05], known = false }\n\
             inertia_scale = 1.1\narmature_scale = 0.5\njoint_damping = [0.1, 0.1, 0.1, 0.1, 0.1, 0.1]\n\
             torque_limits = \"robot\"\njoint_ranges = { lower = [-1, -1, -1, -1, -1, -1], upper = [1, 1, 1, 1, 1, 1] }\n\
             at_range = \"fail\"",
        ))
        .unwrap();
        let p = &s.plant;
        assert!(p.gravity_compensation && !p.payload.as_ref().unwrap().known);
        assert_eq!((p.inertia_scale, p.armature_scale), (1.1, 0.5));
        assert_eq!(p.torque_limits, Some(FromRobot::Robot));
        assert_eq!(p.at_range, AtRange::Fail);
        assert!(!p.is_ideal());
        for (plant, needle) in [
            (
                "inertia_scale = 0",
                "line 8: plant.inertia_scale: 0 must be finite and > 0",
            ),
            ("armature_scale = -1", "plant.armature_scale"),
            (
                "joint_damping = -0.5",
                "line 8: plant.joint_damping: entry 1 is -0.5",
            ),
            ("torque_limits = \"urdf\"", "expected \"robot\""),
            (
                "torque_limits = [1, 0]",
                "plant.torque_limits: entry 2 is 0",
            ),
            (
                "joint_ranges = { lower = [1], upper = [0] }",
                "lower < upper",
            ),
            ("at_range = \"bounce\"", "at_range"),
            ("bogus = 1", "bogus"),
        ] {
            let e = err(&with(plant));
            assert!(e.contains(needle), "{plant}: {e}");
            assert!(e.starts_with("line "), "{plant}: {e}");
        }
    }

    #[test]
    fn names_match_the_command_line() {
        for m in [Model::Ur5eSeo2024, Model::Ur5e, Model::Ur5eBare] {
            let text = MINIMAL.replace("\"ur5e\"", &format!("\"{}\"", m.name()));
            assert_eq!(parse(&text).unwrap().robot.0, vec![RobotSpec::Preset(m)]);
        }
        for (robot, want) in [
            ("\"panda\"", RobotSpec::Panda),
            (
                "{ urdf = \"a.urdf\", base = \"b\", tip = \"t\" }",
                RobotSpec::Urdf {
                    path: "a.urdf".into(),
                    base: "b".into(),
                    tip: "t".into(),
                },
            ),
        ] {
            let text = MINIMAL.replace("\"ur5e\"", robot);
            assert_eq!(parse(&text).unwrap().robot.0, vec![want]);
        }
        let text = MINIMAL.replace("\"gic2\"", "[\"gic1\", \"gic2\", \"gic2-exact\"]");
        assert_eq!(parse(&text).unwrap().controllers.0, Law::ALL.to_vec());
    }
}
