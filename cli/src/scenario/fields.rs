//! The checked value types of a scenario file: names, robots and laws,
//! joints, gains, the target, the trajectory and the timing. Each rule is
//! checked while the file is read (`#[serde(try_from = …)]`).

use crate::args::{check_duration, check_period, check_tolerance, Law, Model, SimSettings};
use clap::ValueEnum;
use gic::control::{Controller, Potential};
use gic::nalgebra::{Matrix3, Matrix6, Quaternion, Rotation3, UnitQuaternion, Vector3};
use gic::sim::paper;
use gic::so3;
use serde::{Deserialize, Deserializer};
use std::path::PathBuf;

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
pub(super) fn value_enum<'de, D: Deserializer<'de>, T: ValueEnum>(
    d: D,
    what: &str,
) -> Result<T, D::Error> {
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
pub(super) struct UrdfSpec {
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

pub(super) fn distinct<T: PartialEq + std::fmt::Display>(
    v: OneOrMany<T>,
) -> Result<Vec<T>, String> {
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

pub(super) fn finite(v: &[f64]) -> Result<(), String> {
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
    pub(super) fn entries(self, n: usize) -> Result<Vec<f64>, String> {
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
                if angle.abs() > std::f64::consts::TAU {
                    return Err(format!(
                        "angle = {angle} is beyond 2π: angles are in radians \
                         ({angle}° would be {:.6} rad)",
                        angle.to_radians()
                    ));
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
