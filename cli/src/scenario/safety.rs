//! The `[safety]` and `[plant]` tables of a scenario file: the safety
//! layer's limits and options, and how the simulated robot differs from the
//! model.

use super::fields::*;
use gic::control::Limits;
use gic::nalgebra::Matrix3;
use serde::{Deserialize, Deserializer};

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
pub(super) fn checked() -> bool {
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

pub(super) fn one() -> f64 {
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
