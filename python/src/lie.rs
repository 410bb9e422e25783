//! `gic.Pose` and the `gic.so3`, `gic.se3` functions: SO(3)/SE(3) numerics
//! of `gic::lie`, twists translation first `ξ = [b; ψ]`.

use gic::lie::se3::{self, Pose};
use gic::lie::{so3, GeometryError as RsGeometryError};
use gic::nalgebra::{Matrix3, Matrix4, Vector3, Vector6};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

use crate::convert;
use crate::errors;

/// A rigid transformation g = (R, p) acting as x ↦ R x + p: rotation R
/// (3×3, orthogonal, det +1) and translation p (3, metres). Every
/// constructor is checked (NaN or infinite entries, ‖RᵀR − I‖_F > 1e−6, a
/// reflection raise gic.GeometryError).
///
/// Pose(rotation=None, translation=None): identity rotation and zero
/// translation by default.
#[pyclass(name = "Pose", module = "gic", frozen)]
#[derive(Clone, Copy)]
pub struct PyPose {
    pub inner: Pose,
}

impl PyPose {
    pub fn new_inner(inner: Pose) -> Self {
        Self { inner }
    }
}

/// A 4×4 homogeneous matrix as a checked pose.
fn checked(m: &Matrix4<f64>, what: &str) -> PyResult<Pose> {
    Pose::from_homogeneous(m).map_err(|e| errors::geometry(what, e))
}

/// A pose argument: a `gic.Pose`, or a 4×4 homogeneous matrix (checked).
pub fn pose_arg(ob: &Bound<'_, PyAny>, name: &str) -> PyResult<Pose> {
    if let Ok(p) = ob.cast::<PyPose>() {
        return Ok(p.get().inner);
    }
    let m = convert::matrix::<4, 4>(ob, &format!("{name} (a gic.Pose or a 4×4 matrix)"))?;
    checked(&m, name)
}

#[pymethods]
impl PyPose {
    #[new]
    #[pyo3(signature = (rotation=None, translation=None))]
    fn py_new(
        rotation: Option<&Bound<'_, PyAny>>,
        translation: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let r = match rotation {
            Some(r) if !r.is_none() => convert::matrix::<3, 3>(r, "rotation")?,
            _ => Matrix3::identity(),
        };
        let p: Vector3<f64> = convert::vector_or_zero::<3>(translation, "translation")?;
        let mut m = Matrix4::identity();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&p);
        Ok(Self::new_inner(checked(&m, "pose")?))
    }

    /// Pose.from_matrix(m): a checked pose from a 4×4 homogeneous matrix
    /// [[R, p], [0, 1]] (p in metres). Raises gic.GeometryError for NaN or
    /// infinite entries, a last row that is not exactly [0, 0, 0, 1], an R
    /// that is not orthogonal within 1e−6 (the message carries ‖RᵀR − I‖_F)
    /// or a reflection.
    #[staticmethod]
    fn from_matrix(m: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(Self::new_inner(checked(
            &convert::matrix::<4, 4>(m, "m")?,
            "pose",
        )?))
    }

    /// The identity pose (I, 0).
    #[staticmethod]
    fn identity() -> Self {
        Self::new_inner(Pose::identity())
    }

    /// R, a new 3×3 float64 array.
    #[getter]
    fn rotation<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        convert::out_matrix(py, self.inner.rotation().matrix())
    }

    /// p (m), a new float64 array of shape (3,).
    #[getter]
    fn translation<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::out_vector(py, self.inner.translation())
    }

    /// The 4×4 homogeneous matrix [[R, p], [0, 1]] (p in metres), a new array.
    fn matrix<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        convert::out_matrix(py, &self.inner.to_homogeneous())
    }

    /// The same as matrix(), as a property (Pinocchio's name).
    #[getter]
    fn homogeneous<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.matrix(py)
    }

    /// g⁻¹ = (Rᵀ, −Rᵀp).
    fn inverse(&self) -> Self {
        Self::new_inner(self.inner.inverse())
    }

    /// g · h, the composition (x ↦ g(h(x))).
    fn __mul__(&self, other: &Bound<'_, PyAny>) -> PyResult<Self> {
        let h = pose_arg(other, "other")?;
        Ok(Self::new_inner(self.inner * h))
    }

    fn __repr__(&self) -> String {
        let r = self.inner.rotation().matrix();
        let p = self.inner.translation();
        format!(
            "Pose(rotation=[[{:?}, {:?}, {:?}], [{:?}, {:?}, {:?}], [{:?}, {:?}, {:?}]], translation=[{:?}, {:?}, {:?}])",
            r[(0, 0)], r[(0, 1)], r[(0, 2)], r[(1, 0)], r[(1, 1)], r[(1, 2)],
            r[(2, 0)], r[(2, 1)], r[(2, 2)], p.x, p.y, p.z
        )
    }
}

/// A NaN or infinite entry of a Lie-algebra argument, or a result that
/// overflowed, as `gic.GeometryError` (kind `NonFinite`).
fn non_finite(what: &str) -> PyErr {
    errors::geometry(what, RsGeometryError::NonFinite)
}

fn finite<const N: usize>(v: &gic::nalgebra::SVector<f64, N>, name: &str) -> PyResult<()> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(non_finite(name))
    }
}

/// `gic.so3`.
pub mod so3_py {
    use super::*;

    /// exp(psi) → R: the rotation by the angle ‖ψ‖ (rad) about ψ/‖ψ‖, a new
    /// 3×3 array. psi: rotation vector, shape (3,), rad. Raises
    /// gic.GeometryError for a NaN or infinite entry, or ‖ψ‖ > 1e154 (the
    /// norm overflows).
    #[pyfunction]
    pub fn exp<'py>(
        py: Python<'py>,
        psi: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let v = convert::vector::<3>(psi, "psi")?;
        finite(&v, "psi")?;
        let r = so3::exp(&v);
        if !r.matrix().iter().all(|x| x.is_finite()) {
            return Err(non_finite("so3.exp(psi): result (‖ψ‖ overflows)"));
        }
        Ok(convert::out_matrix(py, r.matrix()))
    }

    /// log(R) → psi: the rotation vector (rad, ‖ψ‖ ≤ π) with exp(ψ) = R, a
    /// new array of shape (3,). R: shape (3, 3), checked (NaN or infinite
    /// entries, ‖RᵀR − I‖_F > 1e−6, a reflection raise gic.GeometryError).
    #[pyfunction]
    #[pyo3(name = "log", signature = (r))]
    pub fn log<'py>(py: Python<'py>, r: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let m = convert::matrix::<3, 3>(r, "R")?;
        let rot = so3::rotation_from_matrix(&m).map_err(|e| errors::geometry("R", e))?;
        Ok(convert::out_vector(py, &so3::log(&rot)))
    }
}

/// `gic.se3`.
pub mod se3_py {
    use super::*;

    /// exp(xi) → Pose: the pose of exponential coordinates ξ = [b; ψ]
    /// (translation first: b in metres, ψ in rad), shape (6,). Raises
    /// gic.GeometryError for a NaN or infinite entry, or a result that
    /// overflows.
    #[pyfunction]
    pub fn exp(xi: &Bound<'_, PyAny>) -> PyResult<PyPose> {
        let v: Vector6<f64> = convert::vector::<6>(xi, "xi")?;
        finite(&v, "xi")?;
        let g = se3::exp(&v);
        if !g.to_homogeneous().iter().all(|x| x.is_finite()) {
            return Err(non_finite("se3.exp(xi): result (overflow)"));
        }
        Ok(PyPose::new_inner(g))
    }

    /// log(g) → xi: exponential coordinates ξ = [b; ψ] (m, rad; ‖ψ‖ ≤ π) with
    /// exp(ξ) = g, a new array of shape (6,). g: a gic.Pose, or a 4×4
    /// homogeneous matrix (checked as Pose.from_matrix).
    #[pyfunction]
    pub fn log<'py>(py: Python<'py>, g: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let pose = pose_arg(g, "g")?;
        let xi = se3::log(&pose);
        if !xi.iter().all(|x| x.is_finite()) {
            return Err(non_finite("se3.log(g): result (overflow)"));
        }
        Ok(convert::out_vector(py, &xi))
    }
}

/// Register `Pose` and the `so3`, `se3` submodules.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<PyPose>()?;
    let so3m = PyModule::new(py, "so3")?;
    so3m.add_function(wrap_pyfunction!(so3_py::exp, &so3m)?)?;
    so3m.add_function(wrap_pyfunction!(so3_py::log, &so3m)?)?;
    m.add_submodule(&so3m)?;
    let se3m = PyModule::new(py, "se3")?;
    se3m.add_function(wrap_pyfunction!(se3_py::exp, &se3m)?)?;
    se3m.add_function(wrap_pyfunction!(se3_py::log, &se3m)?)?;
    m.add_submodule(&se3m)?;
    Ok(())
}
