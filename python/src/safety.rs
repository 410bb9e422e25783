//! `gic.Limits`, `gic.SafeController` and `gic.SafeStep`, over
//! `gic::control::safety`.
//!
//! Two places to extend when the library's safety layer grows:
//! - [`limits_from`] is the one place a `gic.Limits` is built from numbers
//!   (the constructor's arrays); `Limits.from_arm` is the library's
//!   `Limits::from_arm`, `Limits.ur5e()`, `Limits.ur10e()` and
//!   `Limits.franka_panda()` its presets;
//! - [`safe_step!`]'s table is the one `SafeStep` → Python conversion: one
//!   `name: "doc"` line per field gives the attribute (a NumPy array, float,
//!   bool or gic.Pose by the field's type, [`Field`]), its place in
//!   `FIELDS`, `repr()` and `as_dict()`;
//! - [`Options`] and [`configure`] carry `SafeController(...)`'s builder
//!   keywords, one `with_*` call each.

use gic::control::{InitialTorque, Limits, RobotGravity, SafeController, SafeStep};
use gic::lie::se3::Pose;
use gic::nalgebra::SVector;
use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::arm::{ArmN, PyArm};
use crate::control::{desired, mismatch, PostureN, PyController, PyPosture};
use crate::convert;
use crate::dof::{by_dof, dispatch, pair};
use crate::errors;
use crate::lie::PyPose;

by_dof!(
    /// `Limits` of a supported joint count.
    LimitsN,
    Limits
);
by_dof!(
    /// A `SafeController` of a supported joint count.
    SafeN,
    SafeController
);
by_dof!(
    /// A `SafeStep` of a supported joint count.
    StepN,
    SafeStep
);

/// The arrays of a `gic.Limits`: torque (N·m), joint speed (rad/s),
/// optionally torque rate (N·m/s) and joint ranges `(lower, upper)` (rad).
struct LimitArrays<'a> {
    torque: &'a [f64],
    joint_speed: &'a [f64],
    torque_rate: Option<&'a [f64]>,
    ranges: Option<(&'a [f64], &'a [f64])>,
}

/// A `gic.Limits` from numbers, for an arm of `torque.len()` joints.
fn limits_from(x: &LimitArrays<'_>) -> PyResult<LimitsN> {
    fn build<const N: usize>(x: &LimitArrays<'_>) -> PyResult<Limits<N>> {
        let v = |x: &[f64]| SVector::<f64, N>::from_column_slice(x);
        let mut l = Limits::new(v(x.torque), v(x.joint_speed)).map_err(errors::control)?;
        if let Some(r) = x.torque_rate {
            l = l.with_torque_rate(v(r)).map_err(errors::control)?;
        }
        if let Some((lo, hi)) = x.ranges {
            l = l.with_joint_ranges(v(lo), v(hi)).map_err(errors::control)?;
        }
        Ok(l)
    }
    let n = x.torque.len();
    let same = |name: &str, len: usize| {
        if len == n {
            Ok(())
        } else {
            Err(errors::shape(name, &format!("({n},) like torque"), &[len]))
        }
    };
    same("joint_speed", x.joint_speed.len())?;
    if let Some(r) = x.torque_rate {
        same("torque_rate", r.len())?;
    }
    if let Some((lo, hi)) = x.ranges {
        same("lower", lo.len())?;
        same("upper", hi.len())?;
    }
    Ok(match n {
        6 => LimitsN::J6(build::<6>(x)?),
        7 => LimitsN::J7(build::<7>(x)?),
        other => {
            return Err(PyValueError::new_err(format!(
                "torque: {other} joints; gic's Python binding supports {}",
                crate::dof::SUPPORTED
            )))
        }
    })
}

/// An optional 1-D argument of any length (`None` and Python's `None` alike).
fn optional_vector(ob: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Option<Vec<f64>>> {
    match ob {
        Some(o) if !o.is_none() => Ok(Some(convert::vector_dyn(o, name)?)),
        _ => Ok(None),
    }
}

/// Per-joint limits for the safety layer: torque (N·m) and joint speed
/// (rad/s), applied symmetrically (|τᵢ| ≤ torqueᵢ, |q̇ᵢ| ≤ joint_speedᵢ),
/// optionally a torque rate (N·m/s) between consecutive steps, and
/// optionally joint position ranges lowerᵢ < upperᵢ (rad; ±inf for a joint
/// without one), which the layer keeps every joint inside (a barrier near
/// the ends and a governor that stops the joint before them). Torque, speed
/// and rate entries finite and > 0; lower and upper given together, NaN
/// refused; else gic.ControlError naming the joint. The joint count N is
/// the arrays' length (6 or 7).
///
/// Limits(torque, joint_speed, torque_rate=None, lower=None, upper=None);
/// the vendors' presets Limits.ur5e(), Limits.ur10e(),
/// Limits.franka_panda() (with its 1000 N·m/s torque rate);
/// Limits.from_arm(arm, torque_rate=None) (the URDF's effort, velocity and
/// position limits).
#[pyclass(name = "Limits", module = "gic", frozen)]
pub struct PyLimits {
    pub inner: LimitsN,
}

#[pymethods]
impl PyLimits {
    #[new]
    #[pyo3(signature = (torque, joint_speed, torque_rate=None, lower=None, upper=None))]
    fn py_new(
        torque: &Bound<'_, PyAny>,
        joint_speed: &Bound<'_, PyAny>,
        torque_rate: Option<&Bound<'_, PyAny>>,
        lower: Option<&Bound<'_, PyAny>>,
        upper: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let t = convert::vector_dyn(torque, "torque")?;
        let s = convert::vector_dyn(joint_speed, "joint_speed")?;
        let r = optional_vector(torque_rate, "torque_rate")?;
        let lo = optional_vector(lower, "lower")?;
        let hi = optional_vector(upper, "upper")?;
        let ranges = match (&lo, &hi) {
            (Some(lo), Some(hi)) => Some((lo.as_slice(), hi.as_slice())),
            (None, None) => None,
            _ => {
                return Err(PyValueError::new_err(
                    "lower and upper: give both joint-range arrays (rad), or neither",
                ))
            }
        };
        Ok(Self {
            inner: limits_from(&LimitArrays {
                torque: &t,
                joint_speed: &s,
                torque_rate: r.as_deref(),
                ranges,
            })?,
        })
    }

    /// The UR5e's published limits: torque 150, 150, 150, 28, 28, 28 N·m
    /// (base, shoulder, elbow, wrists 1–3), π rad/s on every joint, and the
    /// joint ranges of UR's joint_limits.yaml: ±2π rad on every joint but
    /// the elbow, ±π rad there. No torque-rate limit.
    #[staticmethod]
    fn ur5e() -> Self {
        Self {
            inner: LimitsN::J6(Limits::ur5e()),
        }
    }

    /// The UR10e's published limits (UR's e-Series figures, as in UR's ROS 2
    /// description config/ur10e/joint_limits.yaml): torque 330, 330, 150,
    /// 56, 56, 56 N·m (base, shoulder, elbow, wrists 1–3), 2π/3 rad/s
    /// (120°/s) on the base and shoulder and π rad/s (180°/s) on the
    /// others, and the joint ranges ±2π rad, the elbow ±π rad. UR publishes
    /// no torque-rate limit.
    #[staticmethod]
    fn ur10e() -> Self {
        Self {
            inner: LimitsN::J6(Limits::ur10e()),
        }
    }

    /// Franka Emika Panda's published limits (7 joints): torque 87, 87, 87,
    /// 87, 12, 12, 12 N·m, joint speed 2.175 rad/s (joints 1–4) and 2.61
    /// rad/s (joints 5–7), torque rate 1000 N·m/s (libfranka aborts a
    /// torque command that changes faster) and the documented joint ranges
    /// (rad). The rate bounds the command libfranka is sent, τ_d = τ − G
    /// (SafeController(..., robot_gravity="arm_and_payload"), the default;
    /// "arm" when the payload was not given to setLoad).
    #[staticmethod]
    fn franka_panda() -> Self {
        Self {
            inner: LimitsN::J7(Limits::franka_panda()),
        }
    }

    /// The limits of an arm loaded from URDF (gic::control::Limits::from_arm):
    /// its joints' effort (N·m) and velocity (rad/s) bounds and their lower
    /// and upper position bounds (rad) as the joint ranges (±inf for a
    /// continuous joint), optionally with torque_rate (N·m/s, shape (N,)).
    /// Raises ValueError for an arm without URDF limits (the DH presets: use
    /// Limits.ur5e()), gic.ControlError for a joint whose file gives no (or
    /// a non-positive) effort or velocity, or a lower bound not below its
    /// upper one.
    #[staticmethod]
    #[pyo3(signature = (arm, torque_rate=None))]
    fn from_arm(arm: &PyArm, torque_rate: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let r = optional_vector(torque_rate, "torque_rate")?;
        let inner = dispatch!(&arm.inner, ArmN, a, N => {
            if a.limit_arrays().is_none() {
                return Err(PyValueError::new_err(
                    "arm has no URDF joint limits (a DH preset): use gic.Limits.ur5e() or gic.Limits(torque, joint_speed)",
                ));
            }
            let mut l = Limits::from_arm(a).map_err(errors::control)?;
            if let Some(r) = &r {
                if r.len() != N {
                    return Err(errors::shape("torque_rate", &format!("({N},) like the arm"), &[r.len()]));
                }
                l = l
                    .with_torque_rate(SVector::<f64, N>::from_column_slice(r))
                    .map_err(errors::control)?;
            }
            LimitsN::from(l)
        });
        Ok(Self { inner })
    }

    /// The number of joints N.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }

    /// Torque limits (N·m), shape (N,).
    #[getter]
    fn torque<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        dispatch!(&self.inner, LimitsN, l, N => convert::out_vector(py, l.torque()))
    }

    /// Joint-speed limits (rad/s), shape (N,).
    #[getter]
    fn joint_speed<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        dispatch!(&self.inner, LimitsN, l, N => convert::out_vector(py, l.joint_speed()))
    }

    /// Torque-rate limits (N·m/s), shape (N,), or None.
    #[getter]
    fn torque_rate<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        dispatch!(&self.inner, LimitsN, l, N => l.torque_rate().map(|r| convert::out_vector(py, r)))
    }

    /// Joint position ranges (lower, upper) (rad), each shape (N,), or None.
    #[getter]
    #[allow(clippy::type_complexity)]
    fn joint_ranges<'py>(
        &self,
        py: Python<'py>,
    ) -> Option<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>)> {
        dispatch!(&self.inner, LimitsN, l, N => l
            .joint_ranges()
            .map(|(lo, hi)| (convert::out_vector(py, lo), convert::out_vector(py, hi))))
    }

    fn __repr__(&self) -> String {
        // Python's spelling: None, lists, a tuple.
        fn list(v: &[f64]) -> String {
            format!("{v:?}").replace("inf", "math.inf")
        }
        dispatch!(&self.inner, LimitsN, l, N => format!(
            "Limits(torque={}, joint_speed={}, torque_rate={}, joint_ranges={})",
            list(l.torque().as_slice()),
            list(l.joint_speed().as_slice()),
            l.torque_rate().map_or("None".into(), |r| list(r.as_slice())),
            l.joint_ranges().map_or("None".into(), |(lo, hi)| format!(
                "({}, {})",
                list(lo.as_slice()),
                list(hi.as_slice())
            ))
        ))
    }
}

/// A controller with actuator limits (gic::control::SafeController): every
/// torque within the limits, every joint within its speed limit and its
/// range (a speed guard, a barrier near the ends of the ranges and a
/// governor), a smooth (C¹) fade of the feed-forward at singularities, a
/// sampled-loop damping bound, and an energy tank that blends toward a
/// passive law of a saturated potential when the layer has added what it
/// may; a torque for every finite state.
///
/// SafeController(controller, limits, period, *, arm=None, elastic_bound=None,
/// stiffness_scale=None, sampling_margin=None, blend=None, tank_reserve=None,
/// initial_torque=None, posture=None, robot_gravity=None, max_wrench=None,
/// impact_energy=None, modal_damping=None)
///
/// controller: a gic.Controller; limits: a gic.Limits (its length is the
/// joint count N); period: the control period (s; 0.002 for UR's 500 Hz
/// direct_torque, 0.001 for 1 kHz).
///
/// arm: the controller's model of the robot, a gic.Arm of N joints. Give
/// it: this is the recommended constructor (SafeController::new). It checks
/// the arm against the period over a grid of configurations (about 2 ms,
/// once), fixes the stiffness scale for that arm's sampled loop, and raises
/// gic.ControlError (kind "ArmTooLight"; attributes armature, period, joint,
/// damping_scale) for an arm too light for the period, naming the armature
/// per joint (kg·m²) or the period (s) that would do. Without arm
/// (SafeController::new_unchecked) the arm check is skipped and the
/// stiffness scale is 1 whatever the arm: on an arm too light for the
/// period the sampled loop may swing or chatter.
///
/// elastic_bound: the passive fallback's elastic force (N) and moment (N·m)
/// bound, default 0.75 × the smallest torque limit, inf turns the
/// saturation off; stiffness_scale in (0, 1] (replaces the one arm chose);
/// sampling_margin in (0, 2), default 1; blend: (off, on) conditioning
/// thresholds of the feed-forward fade, default (3e−4, 3e−3); tank_reserve:
/// the energy tank's reserve (J, finite, > 0; default 5 J), its starting
/// content; initial_torque: the torque the robot holds before the first
/// step, from which a torque-rate limit starts: "gravity" (G(q) at the
/// first step, the default: a robot holding itself), "zero", or the
/// present full command (N·m, shape (N,), finite); posture: a gic.Posture
/// of N joints, the null-space task of a redundant arm (N = 7; ignored for
/// N = 6), whose D_n replaces the controller's null-space damping.
///
/// robot_gravity: which gravity the robot adds to the command it is sent
/// (SafeController::with_robot_gravity), so which command the torque-rate
/// limit bounds and SafeStep.command() should send: "arm_and_payload" (the
/// default, τ − G: UR direct_torque with the model's payload set on the
/// pendant or by set_target_payload; libfranka after setLoad with the
/// model's payload), "arm" (τ − G_arm, the payload's gravity in the
/// command: MuJoCo's gravcomp, a UR told no payload, libfranka not told the
/// load), "none" (τ: a torque interface without gravity compensation).
///
/// Contact (issue 24): max_wrench = (force, moment) (N, N·m, each > 0; inf
/// leaves a part uncapped) caps the law's elastic wrench by saturating its
/// potential (an energy argument still holds; a target behind an obstacle
/// presses with at most force); choose it below ISO/TS 15066's
/// quasi-static contact limits for the body regions the task may clamp
/// (e.g. 140 N hands and chest, 110 N abdomen, 65 N face), less any
/// feed-forward wrench. impact_energy (J, finite, > 0): a passive brake
/// that holds the tool's translational kinetic energy ½v_tᵀΛ_tv_t near it
/// (ISO/TS 15066's transfer energy: 0.52 J where hands may be hit, 1.3–1.6
/// J arms and chest); SafeStep.brake_torque is its torque. modal_damping
/// (bool, default False): the sampled-loop damping bound mode by mode, so
/// that the tool's translation keeps the plain law's damping.
///
/// Raises gic.ControlError for an out-of-range setting (max_wrench,
/// impact_energy, …) or an arm too light, ValueError for a joint-count
/// mismatch, a bad robot_gravity string or a bad initial_torque (a wrong
/// string or shape, a NaN or infinite entry; TypeError for a non-real
/// dtype).
#[pyclass(name = "SafeController", module = "gic")]
pub struct PySafeController {
    inner: SafeN,
    /// The arm `SafeController(…, arm=…)` checked (kept alive, so its
    /// identity is a cheap test in `step`).
    checked: Option<Py<PyArm>>,
}

/// Whether two arms are the same model (every field of `SerialArm`).
fn same_model(a: &ArmN, b: &ArmN) -> bool {
    match (a, b) {
        (ArmN::J6(x), ArmN::J6(y)) => x == y,
        (ArmN::J7(x), ArmN::J7(y)) => x == y,
        _ => false,
    }
}

/// The builder options of every joint count.
struct Options {
    elastic_bound: Option<f64>,
    stiffness_scale: Option<f64>,
    sampling_margin: Option<f64>,
    blend: Option<(f64, f64)>,
    tank_reserve: Option<f64>,
    max_wrench: Option<(f64, f64)>,
    impact_energy: Option<f64>,
    modal_damping: Option<bool>,
    robot_gravity: Option<RobotGravity>,
}

fn configure<const N: usize>(mut s: SafeController<N>, o: &Options) -> PyResult<SafeController<N>> {
    if let Some(b) = o.elastic_bound {
        s = s.with_elastic_bound(b).map_err(errors::control)?;
    }
    if let Some(c) = o.stiffness_scale {
        s = s.with_stiffness_scale(c).map_err(errors::control)?;
    }
    if let Some(m) = o.sampling_margin {
        s = s.with_sampling_margin(m).map_err(errors::control)?;
    }
    if let Some((off, on)) = o.blend {
        s = s.with_blend(off, on).map_err(errors::control)?;
    }
    if let Some(r) = o.tank_reserve {
        s = s.with_tank_reserve(r).map_err(errors::control)?;
    }
    if let Some((force, moment)) = o.max_wrench {
        s = s.with_max_wrench(force, moment).map_err(errors::control)?;
    }
    if let Some(e) = o.impact_energy {
        s = s.with_impact_energy(e).map_err(errors::control)?;
    }
    if let Some(on) = o.modal_damping {
        s = s.with_modal_damping(on);
    }
    if let Some(g) = o.robot_gravity {
        s = s.with_robot_gravity(g);
    }
    Ok(s)
}

/// The Python spelling of a [`RobotGravity`].
const ROBOT_GRAVITY: [(&str, RobotGravity); 3] = [
    ("arm", RobotGravity::Arm),
    ("arm_and_payload", RobotGravity::ArmAndPayload),
    ("none", RobotGravity::None),
];

/// `"arm"`, `"arm_and_payload"` or `"none"` as a [`RobotGravity`]; else a
/// ValueError naming the argument and the value.
fn parse_robot_gravity(s: &str, name: &str) -> PyResult<RobotGravity> {
    ROBOT_GRAVITY
        .iter()
        .find(|(k, _)| *k == s)
        .map(|(_, g)| *g)
        .ok_or_else(|| {
            PyValueError::new_err(format!(
                "{name}: expected \"arm\", \"arm_and_payload\" or \"none\", got {s:?}"
            ))
        })
}

fn robot_gravity_name(g: RobotGravity) -> &'static str {
    ROBOT_GRAVITY
        .iter()
        .find(|(_, v)| *v == g)
        .map_or("arm_and_payload", |(k, _)| k)
}

/// `initial_torque`: "gravity", "zero" or a finite array of shape (N,).
fn parse_initial_torque<const N: usize>(ob: &Bound<'_, PyAny>) -> PyResult<InitialTorque<N>> {
    const NAME: &str = "initial_torque";
    if ob.is_instance_of::<PyString>() {
        return match ob.extract::<String>()?.as_str() {
            "gravity" => Ok(InitialTorque::Gravity),
            "zero" => Ok(InitialTorque::Zero),
            other => Err(PyValueError::new_err(format!(
                "{NAME}: expected \"gravity\", \"zero\" or an array of shape ({N},) (N·m), got {other:?}"
            ))),
        };
    }
    let tau = convert::vector::<N>(ob, NAME)?;
    match tau.iter().position(|x| !x.is_finite()) {
        Some(j) => Err(PyValueError::new_err(format!(
            "{NAME}: entry {j} (0-based) is not finite: {}",
            tau[j]
        ))),
        None => Ok(InitialTorque::Given(tau)),
    }
}

#[pymethods]
impl PySafeController {
    #[new]
    #[pyo3(signature = (controller, limits, period, *, arm=None, elastic_bound=None, stiffness_scale=None, sampling_margin=None, blend=None, tank_reserve=None, initial_torque=None, posture=None, robot_gravity=None, max_wrench=None, impact_energy=None, modal_damping=None))]
    #[allow(clippy::too_many_arguments)]
    fn py_new(
        controller: &PyController,
        limits: &PyLimits,
        period: f64,
        arm: Option<Bound<'_, PyArm>>,
        elastic_bound: Option<f64>,
        stiffness_scale: Option<f64>,
        sampling_margin: Option<f64>,
        blend: Option<(f64, f64)>,
        tank_reserve: Option<f64>,
        initial_torque: Option<&Bound<'_, PyAny>>,
        posture: Option<&PyPosture>,
        robot_gravity: Option<&str>,
        max_wrench: Option<(f64, f64)>,
        impact_energy: Option<f64>,
        modal_damping: Option<bool>,
    ) -> PyResult<Self> {
        let c = controller.inner;
        let o = Options {
            elastic_bound,
            stiffness_scale,
            sampling_margin,
            blend,
            tank_reserve,
            max_wrench,
            impact_energy,
            modal_damping,
            robot_gravity: robot_gravity
                .map(|g| parse_robot_gravity(g, "robot_gravity"))
                .transpose()?,
        };
        let checked = arm.as_ref().map(|a| a.clone().unbind());
        let mut inner = match arm.as_ref().map(|a| a.get()) {
            None => dispatch!(&limits.inner, LimitsN, l, N => {
                let s = SafeController::new_unchecked(c, *l, period).map_err(errors::control)?;
                SafeN::from(configure(s, &o)?)
            }),
            Some(a) => pair!(&a.inner, ArmN, &limits.inner, LimitsN, a, l, N => {
                let s = SafeController::new(c, *l, period, a).map_err(errors::control)?;
                SafeN::from(configure(s, &o)?)
            }, else na, nl => return Err(mismatch("limits", na, nl))),
        };
        if let Some(t) = initial_torque.filter(|t| !t.is_none()) {
            dispatch!(&mut inner, SafeN, s, N => *s = s.with_initial_torque(parse_initial_torque::<N>(t)?));
        }
        if let Some(p) = posture {
            pair!(&mut inner, SafeN, &p.inner, PostureN, s, p, N => *s = s.with_posture(*p),
            else ns, np => return Err(PyValueError::new_err(format!(
                "posture has {np} joints but the limits have {ns}"
            ))));
        }
        Ok(Self { inner, checked })
    }

    /// step(arm, q, qd, pose, velocity=None, acceleration=None, *, wrench=None)
    /// → SafeStep.
    ///
    /// One step of the safety layer at the joint state q (rad), qd (rad/s),
    /// shape (N,) each, towards the desired pose g_d (gic.Pose or 4×4) with
    /// body twist velocity = V_d (m/s, rad/s) and acceleration = V̇_d
    /// (m/s², rad/s²), shape (6,), None for zero (regulation); wrench: the
    /// feed-forward wrench F_ff = [f; m] the tool is to exert (body frame;
    /// N, N·m), shape (6,), None for zero, added as J_bᵀF_ff with its power
    /// booked in the tank. The torque (for the next step's torque-rate
    /// limit), the energy tank's content (tank_content) and the applied
    /// target are carried to the next step; reset() forgets them. A new
    /// target may come at any step: the energy its jump puts into the
    /// storage is paid from the tank, and while the tank cannot pay it the
    /// applied target (SafeStep.target) moves toward the requested one.
    ///
    /// Returns a gic.SafeStep: tau (N·m, |τᵢ| ≤ limitᵢ), gravity G(q), the
    /// stage weights, flags and the tank; command(robot) is what to send a
    /// robot that adds the given gravity itself (τ − G by default, for UR
    /// direct_torque and libfranka).
    ///
    /// Total on finite input. Raises gic.ControlError for a NaN or infinite
    /// input (command the previous torque at most one more period, then
    /// stop the arm) or a desired rotation that is not orthogonal (keep the
    /// previous target); nothing is carried then.
    #[pyo3(signature = (arm, q, qd, pose, velocity=None, acceleration=None, *, wrench=None))]
    #[allow(clippy::too_many_arguments)]
    fn step(
        &mut self,
        arm: &PyArm,
        q: &Bound<'_, PyAny>,
        qd: &Bound<'_, PyAny>,
        pose: &Bound<'_, PyAny>,
        velocity: Option<&Bound<'_, PyAny>>,
        acceleration: Option<&Bound<'_, PyAny>>,
        wrench: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PySafeStep> {
        // The same object (one pointer comparison), else the same model.
        if let Some(c) = &self.checked {
            let c = c.get();
            if !core::ptr::eq(c, arm) && !same_model(&c.inner, &arm.inner) {
                return Err(PyValueError::new_err(
                    "step: arm is not the model SafeController(…, arm=…) checked \
                     (a different arm, armature, tool or payload); pass that arm, \
                     or build a SafeController for this one",
                ));
            }
        }
        let d = desired(pose, velocity, acceleration, wrench)?;
        pair!(&arm.inner, ArmN, &mut self.inner, SafeN, a, s, N => {
            let (q, qd) = (convert::vector::<N>(q, "q")?, convert::vector::<N>(qd, "qd")?);
            let out = s.step(a, &q, &qd, &d).map_err(errors::control)?;
            Ok(PySafeStep { inner: StepN::from(out) })
        }, else na, ns => Err(mismatch("the safe controller", na, ns)))
    }

    /// Forget the previous torque, the tank and the applied target: the next
    /// step starts afresh (the torque-rate limit from the initial torque, a
    /// full tank; gains still pending from set_controller are taken whole).
    fn reset(&mut self) {
        dispatch!(&mut self.inner, SafeN, s, N => s.reset())
    }

    /// set_controller(controller): change the gains at run time, without a
    /// bump (SafeController::set_controller). From the next step() the
    /// applied stiffness and damping move from the present ones toward
    /// controller's (a gic.Controller), keeping the tank and the previous
    /// torque. The energy the change puts into the storage at the current
    /// state, c·(P_new − P_old) (J, SafeStep.change_energy), is paid from
    /// the tank; what it cannot pay yet is applied at the following steps
    /// as the damping refills it (SafeStep.stiffness against
    /// requested_stiffness, change_pending). Softer gains are applied at
    /// once; a potential of another kind is switched whole when the tank
    /// can pay it. The stiffness scale c is kept (check a much stiffer law
    /// with SafeController(..., arm=...) first). Before the first step or
    /// after reset() the gains are taken whole. Raises gic.ControlError
    /// (kind BadGain) if its K_d does not factor; the layer is then
    /// unchanged.
    fn set_controller(&mut self, controller: &PyController) -> PyResult<()> {
        dispatch!(&mut self.inner, SafeN, s, N => s.set_controller(controller.inner))
            .map_err(errors::control)
    }

    /// The applied controller, a gic.Controller (the gains step() uses now).
    #[getter]
    fn controller(&self) -> PyController {
        dispatch!(&self.inner, SafeN, s, N => PyController::from_inner(*s.controller()))
    }

    /// The controller requested by the last set_controller() (the applied
    /// one, controller, once reached), a gic.Controller.
    #[getter]
    fn requested_controller(&self) -> PyController {
        dispatch!(&self.inner, SafeN, s, N => PyController::from_inner(*s.requested_controller()))
    }

    /// Which gravity the robot adds to the command: "arm_and_payload" (the
    /// default), "arm" or "none" (the robot_gravity keyword).
    #[getter]
    fn robot_gravity(&self) -> &'static str {
        dispatch!(&self.inner, SafeN, s, N => robot_gravity_name(s.robot_gravity()))
    }

    /// The force cap (force, moment) (N, N·m) of the max_wrench keyword, or
    /// None.
    #[getter]
    fn max_wrench(&self) -> Option<(f64, f64)> {
        dispatch!(&self.inner, SafeN, s, N => s.max_wrench())
    }

    /// lyapunov(arm, q, qd, pose, velocity=None, acceleration=None, *,
    /// wrench=None) → V_sat
    /// (J) = ½ q̇_eᵀM q̇_e + cΦ + B, the passive law's storage (q̇_e = q̇ −
    /// q̇_r, q̇ in regulation; cΦ = c(φ_t(P_t) + φ_r(P_r)) the saturated
    /// potential; B the joint-range barrier). With the tank, V_sat + tank =
    /// storage + tank_content (SafeStep). Arguments as step(); raises
    /// gic.ControlError as Controller.lyapunov for moving targets.
    #[pyo3(signature = (arm, q, qd, pose, velocity=None, acceleration=None, *, wrench=None))]
    #[allow(clippy::too_many_arguments)]
    fn lyapunov(
        &self,
        arm: &PyArm,
        q: &Bound<'_, PyAny>,
        qd: &Bound<'_, PyAny>,
        pose: &Bound<'_, PyAny>,
        velocity: Option<&Bound<'_, PyAny>>,
        acceleration: Option<&Bound<'_, PyAny>>,
        wrench: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<f64> {
        let d = desired(pose, velocity, acceleration, wrench)?;
        pair!(&arm.inner, ArmN, &self.inner, SafeN, a, s, N => {
            let (q, qd) = (convert::vector::<N>(q, "q")?, convert::vector::<N>(qd, "qd")?);
            s.lyapunov(a, &q, &qd, &d).map_err(errors::control)
        }, else na, ns => Err(mismatch("the safe controller", na, ns)))
    }

    /// The number of joints N.
    #[getter]
    fn dof(&self) -> usize {
        dispatch!(&self.inner, SafeN, _s, N => N)
    }

    /// The control period (s).
    #[getter]
    fn period(&self) -> f64 {
        dispatch!(&self.inner, SafeN, s, N => s.period())
    }

    /// The limits, a gic.Limits.
    #[getter]
    fn limits(&self) -> PyLimits {
        dispatch!(&self.inner, SafeN, s, N => PyLimits { inner: LimitsN::from(*s.limits()) })
    }

    /// The saturation energy (J) of the passive fallback's potential: below
    /// it Φ = P.
    #[getter]
    fn saturation_energy(&self) -> f64 {
        dispatch!(&self.inner, SafeN, s, N => s.saturation_energy())
    }

    /// The constant stiffness scale c ∈ (0, 1].
    #[getter]
    fn stiffness_scale(&self) -> f64 {
        dispatch!(&self.inner, SafeN, s, N => s.stiffness_scale())
    }

    /// The energy tank's reserve (J): its starting content and the most it
    /// holds beyond the gap c(P − Φ).
    #[getter]
    fn tank_reserve(&self) -> f64 {
        dispatch!(&self.inner, SafeN, s, N => s.tank_reserve())
    }

    /// The tank's content F (J) carried to the next step; None before the
    /// first step and after reset() (a full tank: tank_reserve).
    #[getter]
    fn tank_content(&self) -> Option<f64> {
        dispatch!(&self.inner, SafeN, s, N => s.tank_content())
    }
}

/// What one safe step commanded, and why (gic::control::SafeStep).
/// Joint-space arrays have shape (N,), task-space (body-frame, translation
/// first) arrays (6,); every array is a new float64 array.
#[pyclass(name = "SafeStep", module = "gic", frozen)]
pub struct PySafeStep {
    inner: StepN,
}

/// How a field reaches Python.
trait Field {
    fn to_py<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>>;
}

impl<const N: usize> Field for SVector<f64, N> {
    fn to_py<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(convert::out_vector(py, self).into_any())
    }
}

impl Field for f64 {
    fn to_py<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(self.into_pyobject(py)?.into_any())
    }
}

impl Field for Pose {
    fn to_py<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(Bound::new(py, PyPose::new_inner(*self))?.into_any())
    }
}

impl Field for bool {
    fn to_py<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(self.into_pyobject(py)?.to_owned().into_any())
    }
}

/// The `SafeStep` → Python table: each `name: "doc"` line is one field of
/// the Rust struct, exposed as a read-only attribute (NumPy array, float,
/// bool or gic.Pose as the field's type), listed in `FIELDS`, `repr()` and `as_dict()`.
macro_rules! safe_step {
    ($($name:ident: $doc:literal;)*) => {
        #[pymethods]
        impl PySafeStep {
            $(
                #[doc = $doc]
                #[getter]
                fn $name<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                    dispatch!(&self.inner, StepN, s, N => s.$name.to_py(py))
                }
            )*

            /// The field names, in order.
            #[classattr]
            #[allow(non_snake_case)]
            fn FIELDS() -> Vec<&'static str> {
                vec![$(stringify!($name)),*]
            }

            /// Every field in a new dict (arrays as new float64 arrays).
            fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
                let d = PyDict::new(py);
                dispatch!(&self.inner, StepN, s, N => {
                    $(d.set_item(stringify!($name), s.$name.to_py(py)?)?;)*
                });
                Ok(d)
            }

            /// τ − G(q) (N·m), shape (N,): the command for a robot that compensates
            /// the gravity of its links and of the model's payload itself (UR
            /// direct_torque with the payload set on the pendant, libfranka told
            /// the load with setLoad); the same as command("arm_and_payload").
            fn gravity_compensated<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
                dispatch!(&self.inner, StepN, s, N => convert::out_vector(py, &s.gravity_compensated()))
            }

            /// command(robot="arm_and_payload") → the command (N·m), shape (N,),
            /// for a robot that adds robot's gravity itself: "arm_and_payload"
            /// τ − G(q) (UR direct_torque with the model's payload set on the
            /// pendant or by set_target_payload; libfranka's τ_d after setLoad
            /// with the model's payload), "arm" τ − G_arm(q), the payload's
            /// gravity left in the command (MuJoCo's gravcomp, a UR told no
            /// payload, libfranka not told the load), "none" τ (a torque
            /// interface or simulator without gravity compensation). Send the
            /// one of SafeController's robot_gravity, which the torque-rate
            /// limit bounds. Raises ValueError naming robot for another string.
            #[pyo3(signature = (robot="arm_and_payload"))]
            fn command<'py>(&self, py: Python<'py>, robot: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
                let g = parse_robot_gravity(robot, "robot")?;
                Ok(dispatch!(&self.inner, StepN, s, N => convert::out_vector(py, &s.command(g))))
            }

            /// Whether no limit, blend, guard, barrier, tank or damping adjustment
            /// acted: then tau is bit for bit Controller.torque (for N = 6).
            fn is_nominal(&self) -> bool {
                dispatch!(&self.inner, StepN, s, N => s.is_nominal())
            }

            /// The number of joints N.
            #[getter]
            fn dof(&self) -> usize {
                dispatch!(&self.inner, StepN, _s, N => N)
            }

            fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
                let mut parts = Vec::new();
                dispatch!(&self.inner, StepN, s, N => {
                    $(parts.push(format!("{}={}", stringify!($name), s.$name.to_py(py)?.repr()?));)*
                });
                Ok(format!("SafeStep({})", parts.join(", ")))
            }
        }
    };
}

safe_step! {
    tau: "The full joint torque τ (N·m), shape (N,), |τᵢ| ≤ limitᵢ.";
    gravity: "The model's gravity torque G(q) (N·m), shape (N,), payload included.";
    arm_gravity: "The gravity torque of the arm alone, without the model's payload (N·m), shape (N,): gravity when the arm has none. command(\"arm\") is tau − arm_gravity.";
    feedforward_weight: "Weight w of the feed-forward M q̈_r + C q̇_r: 1 nominal, 0 the passive law. The singularity blend times the reference-speed fade.";
    damping_scale: "Scale s of K_d from the sampled-loop bound: 1 means the full K_d.";
    saturated: "Whether the governor or the torque limits cut a joint's torque, the tank blended toward the passive law, or the torque-rate limit acted.";
    governed: "Whether the governor or the torque limits cut a joint's torque.";
    clamped: "Whether a joint had to be clamped because its gravity and elastic torque alone exceeded the limit in the passive law, the elastic wrench overflowed and was dropped, or the tank was empty and the torque still drew on it (only in tracking with w < 1; the content is held at −c(P − Φ)): outside the energy argument.";
    rate_limited: "Whether the torque-rate limit acted. It bounds the change of the command sent, command() of the SafeController's robot_gravity (τ − G by default, libfranka's τ_d), from one step() to the next.";
    tank_weight: "The weight α ∈ [0, 1] of the main torque against the passive law: 1 unless the tank is low.";
    tank: "The tank's level T = F + c(P − Φ) (J), ≥ 0: what the layer may still add beyond the passive law.";
    tank_content: "The tank's content F (J) at this step, kept in [−c(P − Φ), reserve] (the gap c(P − Φ) is tank − tank_content).";
    tank_rate: "Ḟ = −V̇ − dissipation (W): the rate step() integrates over the period, so that V + F changes only by the spill and by the work of forces from outside (a payload, a contact); while the tank is overdrawn (flagged in clamped), −d(c(P − Φ))/dt, the level staying at 0.";
    storage: "The plain law's storage at this state (J): V = ½ėᵀMė + cP + B (+ ½(q − q_n)ᵀK_n(q − q_n) with a posture), ė = q̇ − w q̇_r, B the joint-range barrier.";
    storage_rate: "V̇ (W) under the commanded torque, from the power balance ėᵀ(τ − M q̈_r − C q̇_r − G) + ∂(cP)·e_V + q̇ᵀ∂B − ẇ ėᵀM q̇_r (exact under continuous control).";
    elastic_scale: "The smaller of φ_t'(P_t), φ_r'(P_r) of the passive fallback's saturated potential, in (0, 1] (1 inside its quadratic region); 0 only where an overflowed wrench was dropped.";
    conditioning: "The dimensionless conditioning of J_b (length-scaled; 0 at a singularity).";
    singularity_weight: "The singularity part of the feed-forward weight, before the speed fade (1 in regulation).";
    guard_torque: "The joint-speed guard's torque (N·m), shape (N,): −ψᵢ(q̇ᵢ), zero while |q̇ᵢ| ≤ 0.8 × limitᵢ, opposing q̇ᵢ.";
    barrier_torque: "The joint-range barrier's torque (N·m), shape (N,): −∂B/∂q and its damping near the ends of the ranges; zero away from them.";
    brake_torque: "The impact brake's joint torque (N·m), shape (N,): J_vᵀF_b, zero without SafeController(..., impact_energy=...).";
    sampled_rate: "period · u, u ≥ λ_max(M⁻¹D) for the applied incremental damping D (K_d through J_b, the guard's and the barrier's): below the sampling margin by construction (stable below 2).";
    e_v: "Velocity error e_V = V − V*_d (body frame; m/s, rad/s), shape (6,).";
    f_g: "The applied elastic wrench (body frame; N, N·m), shape (6,): c f_G, blended toward the saturated one by 1 − tank_weight.";
    potential: "The potential cP of the wrapped law at this state (J).";
    dissipation: "Power the tank spills at its top (W), ≥ 0: under continuous control V + F + ∫dissipation changes only by the external work.";
    stiffness_margin: "s·λ_min(K_d)/(c·κ·period/2): the sampled loop's stiffness check (Jury's condition for the stiffest mode with the weakest damping); the arm-aware constructor fixes c so that it stays ≥ 2.";
    barrier_acted: "Whether the joint-range barrier acted at this step (barrier_torque ≠ 0). One flag per stage that acted, with governed (governor or torque limits), rate_limited, guard_acted, singularity_blended and tank_blended: what to log.";
    guard_acted: "Whether the joint-speed guard acted (guard_torque ≠ 0).";
    singularity_blended: "Whether the singularity blend acted (singularity_weight < 1: the feed-forward faded near a singularity).";
    tank_blended: "Whether the tank blended toward the passive law (tank_weight < 1).";
    position_error: "The position error ‖p − p_d‖ (m) of the controlled frame to the applied target (target), p and p_d in the base frame.";
    rotation_error: "The rotation error θ ∈ [0, π] (rad), the angle of R_dᵀR (R_d the applied target's rotation).";
    target: "The target applied at this step, g_d of the law and of the pose errors (a gic.Pose, base frame): the requested one unless step() is still paying a change of target or gains toward it.";
    requested_target: "The target requested at this step, the pose given to step() (a gic.Pose, base frame).";
    stiffness: "The applied stiffness κ (N/m; GIC-1: max(λ_max K_p, 2λ_max K_R), GIC-2: λ_max K_ξ; the stiffest direction).";
    requested_stiffness: "κ (N/m) of the gains requested by SafeController.set_controller() (the applied ones without a change).";
    change_energy: "The energy (J) the change of target or gains put into the storage at this step, paid from the tank (negative: released into it).";
    change_spill: "What a released change could not put into the full tank (J, ≥ 0): V + F drops by it.";
    change_pending: "Whether the applied target or gains still differ from the requested ones (the tank could not pay the whole change yet).";
}
