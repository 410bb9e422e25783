//! `gic.Controller` (GIC-1, GIC-2, GIC-2*) and `gic.Posture` (the null-space
//! task of a redundant arm), over `gic::control`.

use gic::control::{Controller, Desired, Posture, Potential};
use gic::nalgebra::{Matrix3, Matrix6};
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::arm::{ArmN, PyArm};
use crate::convert;
use crate::dof::{by_dof, dispatch, pair};
use crate::errors;
use crate::lie::pose_arg;

/// The desired motion from Python's arguments: the pose (a gic.Pose or a
/// 4×4 matrix), the body twist and its derivative (None: zero, regulation)
/// and the feed-forward wrench (body frame, N and N·m; None: zero).
pub fn desired(
    pose: &Bound<'_, PyAny>,
    velocity: Option<&Bound<'_, PyAny>>,
    acceleration: Option<&Bound<'_, PyAny>>,
    wrench: Option<&Bound<'_, PyAny>>,
) -> PyResult<Desired> {
    Ok(Desired {
        pose: pose_arg(pose, "pose")?,
        velocity: convert::vector_or_zero::<6>(velocity, "velocity")?,
        acceleration: convert::vector_or_zero::<6>(acceleration, "acceleration")?,
        wrench: convert::vector_or_zero::<6>(wrench, "wrench")?,
    })
}

/// The Python name of a controller's law.
fn law_name(c: &Controller) -> &'static str {
    match c.potential() {
        Potential::LieGroup { .. } => "gic1",
        Potential::LieAlgebra { .. } => "gic2",
        Potential::LieAlgebraExact { .. } => "gic2_exact",
    }
}

impl PyController {
    /// A `gic.Controller` of a library controller (its law named from its
    /// potential).
    pub fn from_inner(inner: Controller) -> Self {
        Self {
            inner,
            law: law_name(&inner),
        }
    }
}

by_dof!(
    /// A `Posture` of a supported joint count.
    PostureN,
    Posture
);

/// A null-space posture task for a redundant arm (N > 6):
/// τ₀ = −K_n(q − q_n) − D_n q̇, applied as (I − J_bᵀJ̄ᵀ)τ₀, which the task
/// does not see. q_n: posture (rad), shape (N,); k_n: stiffness (N·m/rad),
/// d_n: damping (N·m·s/rad), each (N, N) symmetric positive semidefinite or
/// a number k meaning k·I. Raises gic.ControlError for a bad entry. For
/// N = 6 the null space is empty and a posture has no effect.
#[pyclass(name = "Posture", module = "gic", frozen)]
pub struct PyPosture {
    pub inner: PostureN,
}

#[pymethods]
impl PyPosture {
    #[new]
    fn py_new(
        q_n: &Bound<'_, PyAny>,
        k_n: &Bound<'_, PyAny>,
        d_n: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let n = convert::vector_dyn(q_n, "q_n")?.len();
        let inner = match n {
            6 => PostureN::J6(posture::<6>(q_n, k_n, d_n)?),
            7 => PostureN::J7(posture::<7>(q_n, k_n, d_n)?),
            other => {
                return Err(PyValueError::new_err(format!(
                    "q_n: {other} joints; gic's Python binding supports {}",
                    crate::dof::SUPPORTED
                )))
            }
        };
        Ok(Self { inner })
    }

    /// The number of joints N.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }

    /// q_n (rad), shape (N,).
    #[getter]
    fn q_n<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        dispatch!(&self.inner, PostureN, p, N => convert::out_vector(py, p.q_n()))
    }

    /// K_n (N·m/rad), shape (N, N), symmetrised.
    #[getter]
    fn k_n<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        dispatch!(&self.inner, PostureN, p, N => convert::out_matrix(py, p.k_n()))
    }

    /// D_n (N·m·s/rad), shape (N, N), symmetrised.
    #[getter]
    fn d_n<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        dispatch!(&self.inner, PostureN, p, N => convert::out_matrix(py, p.d_n()))
    }
}

fn posture<const N: usize>(
    q_n: &Bound<'_, PyAny>,
    k_n: &Bound<'_, PyAny>,
    d_n: &Bound<'_, PyAny>,
) -> PyResult<Posture<N>> {
    Posture::new(
        convert::vector::<N>(q_n, "q_n")?,
        convert::gain::<N>(k_n, "k_n")?,
        convert::gain::<N>(d_n, "d_n")?,
    )
    .map_err(errors::control)
}

/// A geometric impedance controller: a potential (GIC-1 on the Lie group,
/// GIC-2 on the Lie algebra as published, GIC-2* with the exact gradient)
/// and a damping K_d. Build one with Controller.lie_group(…),
/// Controller.lie_algebra(…) or Controller.lie_algebra_exact(…).
///
/// The control law τ = M q̈_r + C q̇_r + G − J_bᵀ(f_G + K_d e_V) (N·m), for any
/// arm of N ≥ 6 joints (for N > 6 with the dynamically consistent inverse
/// and a null-space task).
#[pyclass(name = "Controller", module = "gic", frozen)]
#[derive(Clone, Copy)]
pub struct PyController {
    pub inner: Controller,
    pub law: &'static str,
}

/// The options shared by the three constructors.
fn build(
    law: &'static str,
    potential: Potential,
    kd: &Bound<'_, PyAny>,
    null_space_damping: Option<f64>,
    singularity_fallback: Option<f64>,
    conditioning_threshold: Option<f64>,
) -> PyResult<PyController> {
    let kd: Matrix6<f64> = convert::gain::<6>(kd, "kd")?;
    let mut c = Controller::new(potential, kd).map_err(errors::control)?;
    if let Some(d) = null_space_damping {
        c = c.with_null_space_damping(d).map_err(errors::control)?;
    }
    if let Some(t) = singularity_fallback {
        c = c.with_singularity_fallback(t);
    }
    if let Some(t) = conditioning_threshold {
        c = c.with_conditioning_threshold(t);
    }
    Ok(PyController { inner: c, law })
}

fn gains3(
    a: &Bound<'_, PyAny>,
    an: &str,
    b: &Bound<'_, PyAny>,
    bn: &str,
) -> PyResult<(Matrix3<f64>, Matrix3<f64>)> {
    Ok((convert::gain::<3>(a, an)?, convert::gain::<3>(b, bn)?))
}

#[pymethods]
impl PyController {
    /// GIC-1: the Lie-group potential P₁ = tr(K_R(I − R_dᵀR)) + ½ p_eᵀK_p p_e
    /// with stiffness kp (N/m) and kr (N·m), each 3×3 symmetric positive
    /// definite, a diagonal (shape (3,)) or a number k for k·I; damping kd
    /// (6×6 or a diagonal of 6, translation first,
    /// N·s/m and N·m·s/rad, or a number). Options: null_space_damping
    /// (N·m·s/rad, the default posture of N > 6 arms, default 1),
    /// singularity_fallback (the authors' |det J_b| threshold, off by
    /// default), conditioning_threshold (default 2.16e−8). Raises
    /// gic.ControlError for a gain that is not symmetric positive definite.
    #[staticmethod]
    #[pyo3(signature = (kp, kr, kd, *, null_space_damping=None, singularity_fallback=None, conditioning_threshold=None))]
    fn lie_group(
        kp: &Bound<'_, PyAny>,
        kr: &Bound<'_, PyAny>,
        kd: &Bound<'_, PyAny>,
        null_space_damping: Option<f64>,
        singularity_fallback: Option<f64>,
        conditioning_threshold: Option<f64>,
    ) -> PyResult<Self> {
        let (kp, kr) = gains3(kp, "kp", kr, "kr")?;
        build(
            "gic1",
            Potential::lie_group(kp, kr),
            kd,
            null_space_damping,
            singularity_fallback,
            conditioning_threshold,
        )
    }

    /// GIC-2 as published: P₂ = ½ ξᵀK_ξ ξ, ξ = log(g_d⁻¹g), K_ξ =
    /// blkdiag(kb, kpsi), force f_G2 = K_ξ ξ (not the gradient of P₂ on
    /// SE(3)). kb (N/m), kpsi (N·m/rad): 3×3 or numbers; kd and the options
    /// as Controller.lie_group.
    #[staticmethod]
    #[pyo3(signature = (kb, kpsi, kd, *, null_space_damping=None, singularity_fallback=None, conditioning_threshold=None))]
    fn lie_algebra(
        kb: &Bound<'_, PyAny>,
        kpsi: &Bound<'_, PyAny>,
        kd: &Bound<'_, PyAny>,
        null_space_damping: Option<f64>,
        singularity_fallback: Option<f64>,
        conditioning_threshold: Option<f64>,
    ) -> PyResult<Self> {
        let (kb, kpsi) = gains3(kb, "kb", kpsi, "kpsi")?;
        build(
            "gic2",
            Potential::lie_algebra(kb, kpsi),
            kd,
            null_space_damping,
            singularity_fallback,
            conditioning_threshold,
        )
    }

    /// GIC-2*: P₂ as Controller.lie_algebra with its exact gradient
    /// f_G2* = 𝓑_ξᵀK_ξ ξ (V̇ = −e_VᵀK_d e_V holds exactly). Arguments as
    /// Controller.lie_algebra.
    #[staticmethod]
    #[pyo3(signature = (kb, kpsi, kd, *, null_space_damping=None, singularity_fallback=None, conditioning_threshold=None))]
    fn lie_algebra_exact(
        kb: &Bound<'_, PyAny>,
        kpsi: &Bound<'_, PyAny>,
        kd: &Bound<'_, PyAny>,
        null_space_damping: Option<f64>,
        singularity_fallback: Option<f64>,
        conditioning_threshold: Option<f64>,
    ) -> PyResult<Self> {
        let (kb, kpsi) = gains3(kb, "kb", kpsi, "kpsi")?;
        build(
            "gic2_exact",
            Potential::lie_algebra_exact(kb, kpsi),
            kd,
            null_space_damping,
            singularity_fallback,
            conditioning_threshold,
        )
    }

    /// "gic1", "gic2" or "gic2_exact".
    #[getter]
    fn law(&self) -> &'static str {
        self.law
    }

    /// K_d (symmetrised), shape (6, 6).
    #[getter]
    fn kd<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        convert::out_matrix(py, self.inner.kd())
    }

    /// The null-space damping of N > 6 arms without a posture (N·m·s/rad).
    #[getter]
    fn null_space_damping(&self) -> f64 {
        self.inner.null_space_damping()
    }

    /// torque(arm, q, qd, pose, velocity=None, acceleration=None, posture=None,
    /// *, wrench=None) → τ (N·m), shape (N,).
    ///
    /// arm: a gic.Arm of N joints; q (rad), qd (rad/s): shape (N,); pose: the
    /// desired pose g_d (gic.Pose or 4×4); velocity: its body twist
    /// V_d = [v; ω] (m/s, rad/s), acceleration: V̇_d (m/s², rad/s²), shape
    /// (6,) each, None for zero (regulation, which needs no J_b⁻¹ and is
    /// never refused for conditioning); posture: a gic.Posture for N > 6;
    /// wrench: the feed-forward wrench F_ff = [f; m] the tool is to exert
    /// (body frame; N, N·m), shape (6,), None for zero, added as J_bᵀF_ff.
    ///
    /// Raises gic.ControlError: non-finite input, an invalid target
    /// rotation, an ill-conditioned J_b (moving targets), an overflowed
    /// torque. On an error a real arm should get the passive law of
    /// gic.SafeController, which never refuses a finite state.
    #[pyo3(signature = (arm, q, qd, pose, velocity=None, acceleration=None, posture=None, *, wrench=None))]
    #[allow(clippy::too_many_arguments)]
    fn torque<'py>(
        &self,
        py: Python<'py>,
        arm: &PyArm,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        pose: &Bound<'py, PyAny>,
        velocity: Option<&Bound<'py, PyAny>>,
        acceleration: Option<&Bound<'py, PyAny>>,
        posture: Option<&PyPosture>,
        wrench: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let d = desired(pose, velocity, acceleration, wrench)?;
        let c = &self.inner;
        match posture {
            None => dispatch!(&arm.inner, ArmN, a, N => {
                let (q, qd) = (convert::vector::<N>(q, "q")?, convert::vector::<N>(qd, "qd")?);
                let tau = c.torque(a, &q, &qd, &d).map_err(errors::control)?;
                Ok(convert::out_vector(py, &tau))
            }),
            Some(p) => pair!(&arm.inner, ArmN, &p.inner, PostureN, a, p, N => {
                let (q, qd) = (convert::vector::<N>(q, "q")?, convert::vector::<N>(qd, "qd")?);
                let tau = c.torque_with_posture(a, &q, &qd, &d, p).map_err(errors::control)?;
                Ok(convert::out_vector(py, &tau))
            }, else na, np => Err(mismatch("posture", na, np))),
        }
    }

    /// lyapunov(arm, q, qd, pose, velocity=None, acceleration=None, posture=None,
    /// *, wrench=None) → V (J): ½ e_Vᵀ M̃ e_V + P (with ½(q − q_n)ᵀK_n(q − q_n) for a posture).
    /// Arguments and errors as torque().
    #[pyo3(signature = (arm, q, qd, pose, velocity=None, acceleration=None, posture=None, *, wrench=None))]
    #[allow(clippy::too_many_arguments)]
    fn lyapunov<'py>(
        &self,
        arm: &PyArm,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        pose: &Bound<'py, PyAny>,
        velocity: Option<&Bound<'py, PyAny>>,
        acceleration: Option<&Bound<'py, PyAny>>,
        posture: Option<&PyPosture>,
        wrench: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<f64> {
        let d = desired(pose, velocity, acceleration, wrench)?;
        let c = &self.inner;
        match posture {
            None => dispatch!(&arm.inner, ArmN, a, N => {
                let (q, qd) = (convert::vector::<N>(q, "q")?, convert::vector::<N>(qd, "qd")?);
                c.lyapunov(a, &q, &qd, &d).map_err(errors::control)
            }),
            Some(p) => pair!(&arm.inner, ArmN, &p.inner, PostureN, a, p, N => {
                let (q, qd) = (convert::vector::<N>(q, "q")?, convert::vector::<N>(qd, "qd")?);
                c.lyapunov_with_posture(a, &q, &qd, &d, p).map_err(errors::control)
            }, else na, np => Err(mismatch("posture", na, np))),
        }
    }

    /// potential_energy(g, g_d) → P(g, g_d) (J) of this controller's
    /// potential; g, g_d: gic.Pose or 4×4.
    fn potential_energy(&self, g: &Bound<'_, PyAny>, g_d: &Bound<'_, PyAny>) -> PyResult<f64> {
        Ok(self
            .inner
            .potential_energy(&pose_arg(g, "g")?, &pose_arg(g_d, "g_d")?))
    }

    /// elastic_force(g, g_d) → f_G (body frame; N, N·m), shape (6,).
    fn elastic_force<'py>(
        &self,
        py: Python<'py>,
        g: &Bound<'py, PyAny>,
        g_d: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let f = self
            .inner
            .elastic_force(&pose_arg(g, "g")?, &pose_arg(g_d, "g_d")?);
        Ok(convert::out_vector(py, &f))
    }

    fn __repr__(&self) -> String {
        format!("Controller(law={:?})", self.law)
    }
}

/// Two arguments of different joint counts.
pub fn mismatch(what: &str, arm: usize, other: usize) -> PyErr {
    PyValueError::new_err(format!("{what} has {other} joints but the arm has {arm}"))
}
