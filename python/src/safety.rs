//! `gic.Limits`, `gic.SafeController` and `gic.SafeStep`, over
//! `gic::control::safety`.
//!
//! Two places to extend when the library's safety layer grows:
//! - [`limits_from`] is the one place a `gic.Limits` is built from numbers
//!   (the constructor's arrays, an arm's URDF limits in `from_arm`; the
//!   URDF's position bounds are at hand there for joint position ranges);
//!   `Limits.ur5e()` is the library's own preset;
//! - [`safe_step!`]'s table is the one `SafeStep` → Python conversion: one
//!   `name: "doc"` line per field gives the attribute (a NumPy array, float
//!   or bool by the field's type), its place in `FIELDS`, `repr()` and
//!   `as_dict()`.

use gic::control::{Limits, SafeController, SafeStep};
use gic::nalgebra::SVector;
use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arm::{ArmN, PyArm};
use crate::control::{desired, mismatch, PyController};
use crate::convert;
use crate::dof::{by_dof, dispatch, pair};
use crate::errors;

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

/// A `gic.Limits` from numbers: per-joint torque (N·m) and joint-speed
/// (rad/s) bounds, optionally a torque rate (N·m/s), for an arm of
/// `torque.len()` joints.
fn limits_from(
    torque: &[f64],
    joint_speed: &[f64],
    torque_rate: Option<&[f64]>,
) -> PyResult<LimitsN> {
    fn build<const N: usize>(
        torque: &[f64],
        joint_speed: &[f64],
        torque_rate: Option<&[f64]>,
    ) -> PyResult<Limits<N>> {
        let v = |x: &[f64]| SVector::<f64, N>::from_column_slice(x);
        let mut l = Limits::new(v(torque), v(joint_speed)).map_err(errors::control)?;
        if let Some(r) = torque_rate {
            l = l.with_torque_rate(v(r)).map_err(errors::control)?;
        }
        Ok(l)
    }
    let n = torque.len();
    let same = |name: &str, len: usize| {
        if len == n {
            Ok(())
        } else {
            Err(errors::shape(name, &format!("({n},) like torque"), &[len]))
        }
    };
    same("joint_speed", joint_speed.len())?;
    if let Some(r) = torque_rate {
        same("torque_rate", r.len())?;
    }
    Ok(match n {
        6 => LimitsN::J6(build::<6>(torque, joint_speed, torque_rate)?),
        7 => LimitsN::J7(build::<7>(torque, joint_speed, torque_rate)?),
        other => {
            return Err(PyValueError::new_err(format!(
                "torque: {other} joints; gic's Python binding supports {}",
                crate::dof::SUPPORTED
            )))
        }
    })
}

/// Per-joint actuator limits for the safety layer: torque (N·m) and joint
/// speed (rad/s), applied symmetrically (|τᵢ| ≤ torqueᵢ, |q̇ᵢ| ≤
/// joint_speedᵢ), and optionally a torque rate (N·m/s) between consecutive
/// steps. Every entry finite and > 0, else gic.ControlError naming the
/// joint. The joint count N is the arrays' length (6 or 7).
///
/// Limits(torque, joint_speed, torque_rate=None); Limits.ur5e();
/// Limits.from_arm(arm) (the URDF's effort and velocity limits).
#[pyclass(name = "Limits", module = "gic", frozen)]
pub struct PyLimits {
    pub inner: LimitsN,
}

#[pymethods]
impl PyLimits {
    #[new]
    #[pyo3(signature = (torque, joint_speed, torque_rate=None))]
    fn py_new(
        torque: &Bound<'_, PyAny>,
        joint_speed: &Bound<'_, PyAny>,
        torque_rate: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let t = convert::vector_dyn(torque, "torque")?;
        let s = convert::vector_dyn(joint_speed, "joint_speed")?;
        let r = match torque_rate {
            Some(r) if !r.is_none() => Some(convert::vector_dyn(r, "torque_rate")?),
            _ => None,
        };
        Ok(Self {
            inner: limits_from(&t, &s, r.as_deref())?,
        })
    }

    /// The UR5e's published limits: torque 150, 150, 150, 28, 28, 28 N·m
    /// (base, shoulder, elbow, wrists 1–3), π rad/s on every joint, no
    /// torque-rate limit.
    #[staticmethod]
    fn ur5e() -> Self {
        Self {
            inner: LimitsN::J6(Limits::ur5e()),
        }
    }

    /// The limits of an arm loaded from URDF: its joints' effort (N·m) and
    /// velocity (rad/s) bounds, optionally with torque_rate (N·m/s, shape
    /// (N,)). Raises ValueError for an arm without URDF limits (the DH
    /// presets: use Limits.ur5e()), gic.ControlError for a joint whose file
    /// gives no (or a non-positive) effort or velocity.
    #[staticmethod]
    #[pyo3(signature = (arm, torque_rate=None))]
    fn from_arm(arm: &PyArm, torque_rate: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let r = match torque_rate {
            Some(r) if !r.is_none() => Some(convert::vector_dyn(r, "torque_rate")?),
            _ => None,
        };
        let arrays = dispatch!(&arm.inner, ArmN, a, N => a
            .limit_arrays()
            .map(|(_, _, velocity, effort)| (effort.to_vec(), velocity.to_vec())));
        let (effort, velocity) = arrays.ok_or_else(|| {
            PyValueError::new_err(
                "arm has no URDF joint limits (a DH preset): use gic.Limits.ur5e() or gic.Limits(torque, joint_speed)",
            )
        })?;
        Ok(Self {
            inner: limits_from(&effort, &velocity, r.as_deref())?,
        })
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

    fn __repr__(&self) -> String {
        dispatch!(&self.inner, LimitsN, l, N => format!(
            "Limits(torque={:?}, joint_speed={:?}, torque_rate={:?})",
            l.torque().as_slice(),
            l.joint_speed().as_slice(),
            l.torque_rate().map(|r| r.as_slice().to_vec())
        ))
    }
}

/// A controller with actuator limits (gic::control::SafeController): every
/// torque within the limits, a smooth (C¹) fade of the feed-forward at
/// singularities, a joint-speed guard, a sampled-loop damping bound and a
/// saturated potential; a torque for every finite state.
///
/// SafeController(controller, limits, period, *, arm=None, elastic_bound=None,
/// stiffness_scale=None, sampling_margin=None, blend=None)
///
/// controller: a gic.Controller; limits: a gic.Limits (its length is the
/// joint count N); period: the control period (s; 0.002 for UR's 500 Hz
/// direct_torque, 0.001 for 1 kHz). With arm, the stiffness scale is fixed
/// for that arm's sampled loop (SafeController::for_arm, about 1.5 ms once).
/// elastic_bound: the elastic force (N) and moment (N·m) bound, default
/// 0.75 × the smallest torque limit, inf turns the saturation off;
/// stiffness_scale in (0, 1]; sampling_margin in (0, 2), default 1;
/// blend: (off, on) conditioning thresholds of the feed-forward fade,
/// default (3e−4, 3e−3). Raises gic.ControlError for an out-of-range
/// setting.
#[pyclass(name = "SafeController", module = "gic")]
pub struct PySafeController {
    inner: SafeN,
}

fn configure<const N: usize>(
    mut s: SafeController<N>,
    elastic_bound: Option<f64>,
    stiffness_scale: Option<f64>,
    sampling_margin: Option<f64>,
    blend: Option<(f64, f64)>,
) -> PyResult<SafeController<N>> {
    if let Some(b) = elastic_bound {
        s = s.with_elastic_bound(b).map_err(errors::control)?;
    }
    if let Some(c) = stiffness_scale {
        s = s.with_stiffness_scale(c).map_err(errors::control)?;
    }
    if let Some(m) = sampling_margin {
        s = s.with_sampling_margin(m).map_err(errors::control)?;
    }
    if let Some((off, on)) = blend {
        s = s.with_blend(off, on).map_err(errors::control)?;
    }
    Ok(s)
}

#[pymethods]
impl PySafeController {
    #[new]
    #[pyo3(signature = (controller, limits, period, *, arm=None, elastic_bound=None, stiffness_scale=None, sampling_margin=None, blend=None))]
    #[allow(clippy::too_many_arguments)]
    fn py_new(
        controller: &PyController,
        limits: &PyLimits,
        period: f64,
        arm: Option<&PyArm>,
        elastic_bound: Option<f64>,
        stiffness_scale: Option<f64>,
        sampling_margin: Option<f64>,
        blend: Option<(f64, f64)>,
    ) -> PyResult<Self> {
        let c = controller.inner;
        let inner = match arm {
            None => dispatch!(&limits.inner, LimitsN, l, N => {
                let s = SafeController::new(c, *l, period).map_err(errors::control)?;
                SafeN::from(configure(s, elastic_bound, stiffness_scale, sampling_margin, blend)?)
            }),
            Some(a) => pair!(&a.inner, ArmN, &limits.inner, LimitsN, a, l, N => {
                let s = SafeController::for_arm(c, *l, period, a).map_err(errors::control)?;
                SafeN::from(configure(s, elastic_bound, stiffness_scale, sampling_margin, blend)?)
            }, else na, nl => return Err(mismatch("limits", na, nl))),
        };
        Ok(Self { inner })
    }

    /// step(arm, q, qd, pose, velocity=None, acceleration=None) → SafeStep.
    ///
    /// One step of the safety layer at the joint state q (rad), qd (rad/s),
    /// shape (N,) each, towards the desired pose g_d (gic.Pose or 4×4) with
    /// body twist velocity = V_d (m/s, rad/s) and acceleration = V̇_d
    /// (m/s², rad/s²), shape (6,), None for zero (regulation). The torque is
    /// kept for the next step's torque-rate limit (reset() forgets it).
    ///
    /// Returns a gic.SafeStep: tau (N·m, |τᵢ| ≤ limitᵢ), gravity G(q), the
    /// stage weights and flags; gravity_compensated() = τ − G is the
    /// command for a robot that compensates gravity itself (UR
    /// direct_torque, Franka).
    ///
    /// Total on finite input. Raises gic.ControlError for a NaN or infinite
    /// input (command the previous torque at most one more period, then
    /// stop the arm) or a desired rotation that is not orthogonal (keep the
    /// previous target).
    #[pyo3(signature = (arm, q, qd, pose, velocity=None, acceleration=None))]
    fn step(
        &mut self,
        arm: &PyArm,
        q: &Bound<'_, PyAny>,
        qd: &Bound<'_, PyAny>,
        pose: &Bound<'_, PyAny>,
        velocity: Option<&Bound<'_, PyAny>>,
        acceleration: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PySafeStep> {
        let d = desired(pose, velocity, acceleration)?;
        pair!(&arm.inner, ArmN, &mut self.inner, SafeN, a, s, N => {
            let (q, qd) = (convert::vector::<N>(q, "q")?, convert::vector::<N>(qd, "qd")?);
            let out = s.step(a, &q, &qd, &d).map_err(errors::control)?;
            Ok(PySafeStep { inner: StepN::from(out) })
        }, else na, ns => Err(mismatch("the safe controller", na, ns)))
    }

    /// Forget the previous torque (the torque-rate limit starts afresh).
    fn reset(&mut self) {
        dispatch!(&mut self.inner, SafeN, s, N => s.reset())
    }

    /// lyapunov(arm, q, qd, pose, velocity=None, acceleration=None) → V_sat
    /// (J) = ½ q̇_eᵀM q̇_e + c(φ_t(P_t) + φ_r(P_r)), the storage function of
    /// the layer's saturated potential. Arguments as step(); raises
    /// gic.ControlError as Controller.lyapunov for moving targets.
    #[pyo3(signature = (arm, q, qd, pose, velocity=None, acceleration=None))]
    fn lyapunov(
        &self,
        arm: &PyArm,
        q: &Bound<'_, PyAny>,
        qd: &Bound<'_, PyAny>,
        pose: &Bound<'_, PyAny>,
        velocity: Option<&Bound<'_, PyAny>>,
        acceleration: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<f64> {
        let d = desired(pose, velocity, acceleration)?;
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

    /// The saturation energy (J): below it the potential and the elastic
    /// wrench are the controller's own.
    #[getter]
    fn saturation_energy(&self) -> f64 {
        dispatch!(&self.inner, SafeN, s, N => s.saturation_energy())
    }

    /// The constant stiffness scale c ∈ (0, 1].
    #[getter]
    fn stiffness_scale(&self) -> f64 {
        dispatch!(&self.inner, SafeN, s, N => s.stiffness_scale())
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

impl Field for bool {
    fn to_py<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(self.into_pyobject(py)?.to_owned().into_any())
    }
}

/// The `SafeStep` → Python table: each `name: "doc"` line is one field of
/// the Rust struct, exposed as a read-only attribute (NumPy array, float or
/// bool as the field's type), listed in `FIELDS`, `repr()` and `as_dict()`.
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
            /// gravity itself (UR direct_torque, Franka's torque interface).
            fn gravity_compensated<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
                dispatch!(&self.inner, StepN, s, N => convert::out_vector(py, &s.gravity_compensated()))
            }

            /// Whether no limit, blend or damping adjustment acted: then tau is bit
            /// for bit Controller.torque.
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
    gravity: "The model's gravity torque G(q) (N·m), shape (N,).";
    feedforward_weight: "Weight of the feed-forward M q̈_r + C q̇_r: 1 nominal, 0 the passive law (singularity blend × reference-speed fade × torque-limit scaling).";
    damping_scale: "Scale of K_d actually applied: 1 means the full K_d.";
    saturated: "Whether the torque limits acted (feed-forward or damping scaled down, or a clamp) or the torque-rate limit acted.";
    clamped: "Whether a joint was clamped because gravity and elastic torque alone exceeded its limit (or an overflowed elastic wrench was dropped): outside the energy argument.";
    rate_limited: "Whether the torque-rate limit acted.";
    elastic_scale: "The smaller of φ_t'(P_t), φ_r'(P_r) in (0, 1]: 1 inside the saturated potential's quadratic region (f_g is then the nominal f_G bit for bit).";
    conditioning: "The dimensionless conditioning of J_b (length-scaled; 0 at a singularity).";
    singularity_weight: "The singularity part of the feed-forward weight, before the speed fade and the torque limits (1 in regulation).";
    guard_torque: "The joint-speed guard's torque actually applied (N·m), shape (N,): zero while |q̇ᵢ| ≤ 0.8 × limitᵢ, opposing q̇ᵢ.";
    sampled_rate: "period · u, u ≥ λ_max(M⁻¹D) for the applied incremental damping D: below the sampling margin by construction (stable below 2).";
    e_v: "Velocity error e_V = V − V*_d (body frame; m/s, rad/s), shape (6,).";
    f_g: "The applied elastic wrench c φ'(P) f_G (body frame; N, N·m), shape (6,).";
    potential: "The saturated potential c(φ_t(P_t) + φ_r(P_r)) (J).";
    dissipation: "Power dissipated by the applied damping (W); in regulation V̇_sat = −dissipation (for N > 6 including the null-space torque's power).";
    stiffness_margin: "s·λ_min(K_d)/(c·κ·period/2): the sampled loop's stiffness check, above 1 when the Jury condition holds for the stiffest mode.";
}
