//! `gic.Trajectory` (the library's desired motions: constant pose, the
//! paper's cubic, a minimum-jerk move, a circle), the stiffness matching
//! `match_lie_group` / `match_lie_algebra` and `scaled_paper_gains`.

use gic::control::{self, ControlError as RsControlError};
use gic::nalgebra::Vector3;
use gic::sim::{Circle, ConstantPose, MinimumJerk, PaperCubic, Trajectory};
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arm::{ArmN, PyArm};
use crate::convert;
use crate::dof::dispatch;
use crate::errors;
use crate::lie::{pose_arg, PyPose};

#[derive(Clone, Copy)]
enum Kind {
    Constant(ConstantPose),
    Cubic(PaperCubic),
    MinimumJerk(MinimumJerk),
    Circle(Circle),
}

/// A desired motion t ↦ (g_d, V_d, V̇_d) with exact body-frame twist V_d
/// (m/s, rad/s; ġ_d = g_d V̂_d) and its derivative V̇_d, translation first
/// (gic::sim's trajectories). Build one with Trajectory.constant,
/// Trajectory.paper_cubic, Trajectory.minimum_jerk or Trajectory.circle;
/// desired(t) returns (pose, velocity, acceleration) for SafeController.step.
#[pyclass(name = "Trajectory", module = "gic", frozen)]
pub struct PyTrajectory {
    kind: Kind,
}

fn sim_err(e: gic::sim::SimError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

#[pymethods]
impl PyTrajectory {
    /// Hold pose (V_d = V̇_d = 0).
    #[staticmethod]
    fn constant(pose: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(Self {
            kind: Kind::Constant(ConstantPose::new(pose_arg(pose, "pose")?)),
        })
    }

    /// The paper's cubic from start to goal over duration (s): position
    /// and rotation (along log(R₀ᵀR_f)) scaled by s = 3τ² − 2τ³, τ = t/T;
    /// V̇_d jumps at both ends. Raises ValueError for a duration that is not
    /// finite and > 0.
    #[staticmethod]
    fn paper_cubic(
        start: &Bound<'_, PyAny>,
        goal: &Bound<'_, PyAny>,
        duration: f64,
    ) -> PyResult<Self> {
        let t = PaperCubic::new(pose_arg(start, "start")?, pose_arg(goal, "goal")?, duration)
            .map_err(sim_err)?;
        Ok(Self {
            kind: Kind::Cubic(t),
        })
    }

    /// A minimum-jerk move from start to goal over duration (s): the
    /// quintic s = 10τ³ − 15τ⁴ + 6τ⁵ along the SE(3) geodesic, at rest
    /// (V_d = V̇_d = 0) at both ends. Raises ValueError for a duration that
    /// is not finite and > 0.
    #[staticmethod]
    fn minimum_jerk(
        start: &Bound<'_, PyAny>,
        goal: &Bound<'_, PyAny>,
        duration: f64,
    ) -> PyResult<Self> {
        let t = MinimumJerk::new(pose_arg(start, "start")?, pose_arg(goal, "goal")?, duration)
            .map_err(sim_err)?;
        Ok(Self {
            kind: Kind::MinimumJerk(t),
        })
    }

    /// A circle at constant speed from start's position about the line
    /// through center (m, shape (3,)) along axis (shape (3,), right-hand
    /// rule), one turn per period seconds (negative: the other way), with
    /// start's orientation held. V_d jumps from rest at t = 0 (lead in with
    /// a minimum_jerk). Raises ValueError for a zero or non-finite axis or
    /// period.
    #[staticmethod]
    fn circle(
        start: &Bound<'_, PyAny>,
        center: &Bound<'_, PyAny>,
        axis: &Bound<'_, PyAny>,
        period: f64,
    ) -> PyResult<Self> {
        let c: Vector3<f64> = convert::vector::<3>(center, "center")?;
        let a: Vector3<f64> = convert::vector::<3>(axis, "axis")?;
        let t = Circle::new(pose_arg(start, "start")?, c, a, period).map_err(sim_err)?;
        Ok(Self {
            kind: Kind::Circle(t),
        })
    }

    /// desired(t) → (pose, velocity, acceleration) at time t (s): g_d as a
    /// gic.Pose, V_d and V̇_d as arrays of shape (6,).
    #[allow(clippy::type_complexity)]
    fn desired<'py>(
        &self,
        py: Python<'py>,
        t: f64,
    ) -> (PyPose, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let d = match &self.kind {
            Kind::Constant(x) => x.desired(t),
            Kind::Cubic(x) => x.desired(t),
            Kind::MinimumJerk(x) => x.desired(t),
            Kind::Circle(x) => x.desired(t),
        };
        (
            PyPose::new_inner(d.pose),
            convert::out_vector(py, &d.velocity),
            convert::out_vector(py, &d.acceleration),
        )
    }
}

fn stiffness(e: control::StiffnessError) -> PyErr {
    errors::ControlError::new_err(format!("stiffness: {e}"))
}

/// match_lie_group(k_star) → (kp, kr): the GIC-1 gains whose static
/// stiffness at the goal is the 6×6 k_star (translation first, N/m and
/// N·m/rad): kp = K*_pp, kr = ½tr(K*_rr)I − K*_rr. Raises gic.ControlError
/// when k_star is not symmetric positive definite, couples translation and
/// rotation, or its rotational eigenvalues break the triangle inequality.
#[pyfunction]
#[allow(clippy::type_complexity)]
pub fn match_lie_group<'py>(
    py: Python<'py>,
    k_star: &Bound<'py, PyAny>,
) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>)> {
    let k = convert::matrix::<6, 6>(k_star, "k_star")?;
    let (kp, kr) = control::match_lie_group(&k).map_err(stiffness)?;
    Ok((convert::out_matrix(py, &kp), convert::out_matrix(py, &kr)))
}

/// match_lie_algebra(k_star) → k_xi: the GIC-2 / GIC-2* gain for the
/// static stiffness k_star (K_ξ = K*, symmetrised). Raises gic.ControlError
/// when k_star is not symmetric positive definite.
#[pyfunction]
pub fn match_lie_algebra<'py>(
    py: Python<'py>,
    k_star: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let k = convert::matrix::<6, 6>(k_star, "k_star")?;
    let kx = control::match_lie_algebra(&k).map_err(stiffness)?;
    Ok(convert::out_matrix(py, &kx))
}

/// scaled_paper_gains(arm, q, torque_limits, position_error, rotation_error,
/// share=0.5) → dict(scale, stiffness, damping, joint, paper_pull): the
/// paper's GIC-1 gains (K_p = K_R = 100, K_d = 50) scaled by
/// c = min(1, minᵢ share·τᵢ / (100(‖vᵢ‖e_p + 2‖ωᵢ‖e_R))) so that a pose
/// error of position_error (m) and rotation_error (rad), in any direction,
/// pulls every joint with at most share of its torque limit (N·m) at q;
/// stiffness = 100c, damping = 50√c (the damping ratio kept). Build the
/// controller with gic.Controller.lie_group(stiffness, stiffness, damping).
#[pyfunction]
#[pyo3(signature = (arm, q, torque_limits, position_error, rotation_error, share=0.5))]
pub fn scaled_paper_gains<'py>(
    py: Python<'py>,
    arm: &PyArm,
    q: &Bound<'py, PyAny>,
    torque_limits: &Bound<'py, PyAny>,
    position_error: f64,
    rotation_error: f64,
    share: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let g = dispatch!(&arm.inner, ArmN, a, N => {
        let q = convert::vector::<N>(q, "q")?;
        let t = convert::vector::<N>(torque_limits, "torque_limits")?;
        control::scaled_paper_gains(a, &q, &t, position_error, rotation_error, share)
            .map_err(|e: RsControlError| errors::control(e))?
    });
    let d = PyDict::new(py);
    d.set_item("scale", g.scale)?;
    d.set_item("stiffness", g.stiffness)?;
    d.set_item("damping", g.damping)?;
    d.set_item("joint", g.joint)?;
    d.set_item("paper_pull", g.paper_pull)?;
    Ok(d)
}
