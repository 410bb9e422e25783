//! `gic.Arm`: a `gic::robot::SerialArm<N>` for a supported `N`, its
//! kinematics and dynamics with NumPy arrays, and `gic.JointLimits`.
//!
//! The library's fast methods do not inspect their input (a NaN joint value
//! gives NaN outputs); here every state argument is checked first, so a
//! NaN or infinite entry raises the library's
//! `RobotError::NonFinite { input, joint }` (as `gic.RobotError`), and a
//! result that overflows from finite input raises `RobotError::Overflow`.

use gic::nalgebra::{SMatrix, SVector, Vector3};
use gic::robot::{RobotError, SerialArm, StateInput};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyString;

use crate::convert;
use crate::dof::{by_dof, dispatch};
use crate::errors;
use crate::lie::{pose_arg, PyPose};

by_dof!(
    /// A `SerialArm` of a supported joint count.
    ArmN,
    SerialArm
);

/// The first non-finite entry of `v` as the library's error.
pub fn check<const N: usize>(v: &SVector<f64, N>, input: StateInput) -> PyResult<()> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(joint) => Err(errors::robot(RobotError::NonFinite { input, joint })),
        None => Ok(()),
    }
}

/// `RobotError::Overflow` unless every entry is finite.
fn finite_out<const R: usize, const C: usize>(
    m: SMatrix<f64, R, C>,
) -> PyResult<SMatrix<f64, R, C>> {
    if m.iter().all(|x| x.is_finite()) {
        Ok(m)
    } else {
        Err(errors::robot(RobotError::Overflow))
    }
}

fn q_arg<const N: usize>(q: &Bound<'_, PyAny>) -> PyResult<SVector<f64, N>> {
    let v = convert::vector::<N>(q, "q")?;
    check(&v, StateInput::Position)?;
    Ok(v)
}

fn qd_arg<const N: usize>(qd: &Bound<'_, PyAny>) -> PyResult<SVector<f64, N>> {
    let v = convert::vector::<N>(qd, "qd")?;
    check(&v, StateInput::Velocity)?;
    Ok(v)
}

fn qdd_arg<const N: usize>(qdd: &Bound<'_, PyAny>) -> PyResult<SVector<f64, N>> {
    let v = convert::vector::<N>(qdd, "qdd")?;
    check(&v, StateInput::Acceleration)?;
    Ok(v)
}

/// A serial arm of revolute joints: model, kinematics and rigid-body
/// dynamics (gic::robot::SerialArm). Joint values in rad, speeds in rad/s,
/// accelerations in rad/s², torques in N·m; gravity (0, 0, −9.81) m/s² in
/// the base frame; twists and Jacobian rows translation first [v; ω], in
/// the tip (flange or tool) frame (Pinocchio's LOCAL).
///
/// Build one with Arm.ur5e(), Arm.ur5e_seo2024() or Arm.from_urdf(…);
/// with_armature, with_tool and with_payload return a new arm.
#[pyclass(name = "Arm", module = "gic", frozen)]
pub struct PyArm {
    pub inner: ArmN,
    /// The chain's moving-joint and link names (from the URDF file, or UR's
    /// ROS names for the UR5e presets).
    names: std::sync::Arc<(Vec<String>, Vec<String>)>,
}

/// The limits a URDF file gives, one entry per moving joint.
#[pyclass(name = "JointLimits", module = "gic", frozen, get_all)]
pub struct PyJointLimits {
    /// Lower position bounds (rad); −inf for a continuous joint.
    lower: Py<PyArray1<f64>>,
    /// Upper position bounds (rad); +inf for a continuous joint.
    upper: Py<PyArray1<f64>>,
    /// Speed bounds |q̇| ≤ velocity (rad/s); +inf where the file gives none.
    velocity: Py<PyArray1<f64>>,
    /// Torque bounds |τ| ≤ effort (N·m); +inf where the file gives none.
    effort: Py<PyArray1<f64>>,
}

#[pymethods]
impl PyJointLimits {
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let s = |a: &Py<PyArray1<f64>>| -> PyResult<String> { Ok(a.bind(py).repr()?.to_string()) };
        Ok(format!(
            "JointLimits(lower={}, upper={}, velocity={}, effort={})",
            s(&self.lower)?,
            s(&self.upper)?,
            s(&self.velocity)?,
            s(&self.effort)?
        ))
    }
}

/// Read `path_or_xml`: XML text if it contains `<`, else a file path.
fn urdf_text(ob: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(s) = ob.cast::<PyString>() {
        let s = s.to_cow()?;
        if s.contains('<') {
            return Ok(s.into_owned());
        }
    }
    // A path (str or os.PathLike): Python's own open(), so its errors
    // (FileNotFoundError, …) reach the caller unchanged.
    let py = ob.py();
    let f = py.import("builtins")?.getattr("open")?.call1((ob, "r"))?;
    let text = f.call_method0("read");
    f.call_method0("close")?;
    text?.extract()
}

/// UR's ROS names (ur_description) of the UR5e's joints and links.
fn ur_names() -> (Vec<String>, Vec<String>) {
    let joints = [
        "shoulder_pan_joint",
        "shoulder_lift_joint",
        "elbow_joint",
        "wrist_1_joint",
        "wrist_2_joint",
        "wrist_3_joint",
    ];
    let links = [
        "base_link",
        "shoulder_link",
        "upper_arm_link",
        "forearm_link",
        "wrist_1_link",
        "wrist_2_link",
        "wrist_3_link",
    ];
    (
        joints.iter().map(|s| s.to_string()).collect(),
        links.iter().map(|s| s.to_string()).collect(),
    )
}

impl PyArm {
    fn wrap(inner: ArmN, names: (Vec<String>, Vec<String>)) -> Self {
        Self {
            inner,
            names: std::sync::Arc::new(names),
        }
    }

    /// A changed model of this arm, with the same names.
    fn derive(&self, inner: ArmN) -> Self {
        Self {
            inner,
            names: self.names.clone(),
        }
    }
}

#[pymethods]
impl PyArm {
    /// The UR5e from Universal Robots' published DH table (masses, centres
    /// of mass) with CAD inertias; no joint armature (add it with
    /// with_armature(0.1) for the closed-loop model). 6 joints, flange = DH
    /// frame 6.
    #[staticmethod]
    fn ur5e() -> Self {
        Self::wrap(ArmN::J6(SerialArm::ur5e()), ur_names())
    }

    /// The UR5e model of Seo et al.'s published comparison (their values,
    /// including their link-3 copy slip), for reproducing their figures.
    #[staticmethod]
    fn ur5e_seo2024() -> Self {
        Self::wrap(ArmN::J6(SerialArm::ur5e_seo2024()), ur_names())
    }

    /// Arm.from_urdf(path_or_xml, base, tip): the chain of revolute,
    /// continuous and fixed joints from link `base` to link `tip` of a URDF
    /// file (a path, or the XML text itself when the string contains "<").
    /// Side branches are lumped into their chain link; the file's joint
    /// limits are kept (Arm.limits). Poses and J_b are those of the tip
    /// link's frame in the base link's frame.
    ///
    /// Supports chains of 6 and 7 moving joints. Raises gic.UrdfError (with
    /// `line` and `name`) for a file the library rejects or another joint
    /// count, OSError for a path that cannot be read.
    #[staticmethod]
    fn from_urdf(path_or_xml: &Bound<'_, PyAny>, base: &str, tip: &str) -> PyResult<Self> {
        let xml = urdf_text(path_or_xml)?;
        let n = gic::robot::moving_joint_count(&xml, base, tip).map_err(errors::robot)?;
        let arm = match n {
            6 => ArmN::J6(SerialArm::<6>::from_urdf(&xml, base, tip).map_err(errors::robot)?),
            7 => ArmN::J7(SerialArm::<7>::from_urdf(&xml, base, tip).map_err(errors::robot)?),
            // The library's refusal names the count found and the line.
            n => {
                return Err(match SerialArm::<6>::from_urdf(&xml, base, tip) {
                    Err(e) => errors::joint_count(e),
                    Ok(_) => pyo3::exceptions::PyValueError::new_err(format!(
                        "the chain has {n} moving joints but loads as 6"
                    )),
                })
            }
        };
        let names = gic::robot::chain_names(&xml, base, tip).map_err(errors::robot)?;
        Ok(Self::wrap(arm, (names.joints, names.links)))
    }

    /// The names of the moving joints, in the order of q (entry i is q[i]):
    /// from the URDF file for Arm.from_urdf, UR's ROS names
    /// (shoulder_pan_joint, …, wrist_3_joint) for the UR5e presets. To map q
    /// to a simulator's joint order, look these up there (MuJoCo:
    /// model.joint(name).qposadr).
    fn joint_names(&self) -> Vec<String> {
        self.names.0.clone()
    }

    /// The names of the chain's links from the base link to the tip link
    /// (links after fixed joints included); N + 1 entries for the presets.
    fn link_names(&self) -> Vec<String> {
        self.names.1.clone()
    }

    /// The URDF file's moving joints off the chain (a gripper's fingers),
    /// frozen at 0 and lumped into the chain link they hang from; empty for
    /// the presets.
    fn frozen_joints(&self) -> Vec<String> {
        dispatch!(&self.inner, ArmN, a, N => a
            .frozen_joints()
            .names()
            .iter()
            .map(|n| n.as_str().to_string())
            .collect())
    }

    /// The number of joints N.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }

    /// The same arm with joint armature (reflected rotor inertia, kg·m²)
    /// added to M's diagonal and every dynamics method: an array of shape
    /// (N,) or one number for every joint. Raises gic.ModelError for a
    /// negative or non-finite entry.
    fn with_armature(&self, armature: &Bound<'_, PyAny>) -> PyResult<Self> {
        dispatch!(&self.inner, ArmN, a, N => {
            let v = convert::vector_or_scalar::<N>(armature, "armature")?;
            let arm = a.clone().try_with_armature(&v).map_err(errors::model)?;
            Ok(self.derive(arm.into()))
        })
    }

    /// The same arm controlled at a tool centre point: `tool` is the TCP's
    /// pose in the flange (tip) frame (a gic.Pose or a 4×4 matrix, metres).
    /// Kinematics then refer to the TCP; dynamics are unchanged (a tool is
    /// massless).
    fn with_tool(&self, tool: &Bound<'_, PyAny>) -> PyResult<Self> {
        let pose = pose_arg(tool, "tool")?;
        dispatch!(&self.inner, ArmN, a, N => {
            let arm = a.clone().try_with_tool(pose).map_err(errors::model)?;
            Ok(self.derive(arm.into()))
        })
    }

    /// The same arm carrying a rigid payload on its last link: `mass` (kg),
    /// centre of mass `com` in the flange frame (m, shape (3,)), inertia
    /// about that centre of mass in flange axes (kg·m², 3×3). Raises
    /// gic.ModelError for a body that is not physical.
    fn with_payload(
        &self,
        mass: f64,
        com: &Bound<'_, PyAny>,
        inertia: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let c: Vector3<f64> = convert::vector::<3>(com, "com")?;
        let i = convert::matrix::<3, 3>(inertia, "inertia")?;
        dispatch!(&self.inner, ArmN, a, N => {
            let arm = a.clone().with_payload(mass, c, i).map_err(errors::model)?;
            Ok(self.derive(arm.into()))
        })
    }

    /// The joint armature (kg·m²), shape (N,).
    #[getter]
    fn armature<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        dispatch!(&self.inner, ArmN, a, N => convert::out_vector(py, a.armature()))
    }

    /// The URDF file's joint limits (a gic.JointLimits), or None for an arm
    /// built from a DH table (the UR5e presets: use gic.Limits.ur5e()).
    #[getter]
    fn limits(&self, py: Python<'_>) -> PyResult<Option<PyJointLimits>> {
        dispatch!(&self.inner, ArmN, a, N => {
            Ok(a.limit_arrays().map(|(lower, upper, velocity, effort)| PyJointLimits {
                lower: convert::out_slice(py, &lower).unbind(),
                upper: convert::out_slice(py, &upper).unbind(),
                velocity: convert::out_slice(py, &velocity).unbind(),
                effort: convert::out_slice(py, &effort).unbind(),
            }))
        })
    }

    /// forward_kinematics(q) → Pose: the tip frame (flange, or TCP with a
    /// tool) in the base frame. q: joint values (rad), shape (N,).
    fn forward_kinematics(&self, q: &Bound<'_, PyAny>) -> PyResult<PyPose> {
        dispatch!(&self.inner, ArmN, a, N => {
            let q = q_arg::<N>(q)?;
            let g = a.forward_kinematics(&q);
            finite_out(g.to_homogeneous())?;
            Ok(PyPose::new_inner(g))
        })
    }

    /// body_jacobian(q) → J_b, shape (6, N): the tip's body twist
    /// [v (m/s); ω (rad/s)] in the tip frame is J_b q̇. q (rad), shape (N,).
    fn body_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        dispatch!(&self.inner, ArmN, a, N => {
            let q = q_arg::<N>(q)?;
            Ok(convert::out_matrix(py, &finite_out(a.body_jacobian(&q))?))
        })
    }

    /// body_jacobian_dot(q, qd) → J̇_b, shape (6, N): the time derivative of
    /// J_b along q̇. q (rad), qd (rad/s), shape (N,) each.
    fn body_jacobian_dot<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        dispatch!(&self.inner, ArmN, a, N => {
            let (q, qd) = (q_arg::<N>(q)?, qd_arg::<N>(qd)?);
            Ok(convert::out_matrix(py, &finite_out(a.body_jacobian_dot(&q, &qd))?))
        })
    }

    /// mass_matrix(q) → M(q) (kg·m²), shape (N, N), armature on the
    /// diagonal; symmetric positive definite. q (rad), shape (N,).
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        dispatch!(&self.inner, ArmN, a, N => {
            let q = q_arg::<N>(q)?;
            Ok(convert::out_matrix(py, &finite_out(a.mass_matrix(&q))?))
        })
    }

    /// coriolis_matrix(q, qd) → C(q, q̇) (N·m·s/rad), shape (N, N): the
    /// Christoffel-consistent Coriolis matrix (Ṁ = C + Cᵀ). q (rad), qd
    /// (rad/s), shape (N,) each.
    fn coriolis_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        dispatch!(&self.inner, ArmN, a, N => {
            let (q, qd) = (q_arg::<N>(q)?, qd_arg::<N>(qd)?);
            Ok(convert::out_matrix(py, &finite_out(a.coriolis_matrix(&q, &qd))?))
        })
    }

    /// gravity(q) → G(q) (N·m), shape (N,): the joint torque that holds the
    /// arm still against gravity (0, 0, −9.81) m/s². q (rad), shape (N,).
    fn gravity<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        dispatch!(&self.inner, ArmN, a, N => {
            let q = q_arg::<N>(q)?;
            Ok(convert::out_vector(py, &finite_out(a.gravity(&q))?))
        })
    }

    /// inverse_dynamics(q, qd, qdd) → τ = M(q) q̈ + C(q, q̇) q̇ + G(q) (N·m),
    /// shape (N,), by recursive Newton–Euler, armature included. q (rad),
    /// qd (rad/s), qdd (rad/s²), shape (N,) each.
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        dispatch!(&self.inner, ArmN, a, N => {
            let (q, qd, qdd) = (q_arg::<N>(q)?, qd_arg::<N>(qd)?, qdd_arg::<N>(qdd)?);
            Ok(convert::out_vector(py, &finite_out(a.inverse_dynamics(&q, &qd, &qdd))?))
        })
    }

    /// forward_dynamics(q, qd, tau) → q̈ = M⁻¹(τ − C q̇ − G) (rad/s²), shape
    /// (N,). q (rad), qd (rad/s), tau (N·m), shape (N,) each. Raises
    /// gic.RobotError for non-finite input or a result that overflows.
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        dispatch!(&self.inner, ArmN, a, N => {
            let q = convert::vector::<N>(q, "q")?;
            let qd = convert::vector::<N>(qd, "qd")?;
            let tau = convert::vector::<N>(tau, "tau")?;
            let qdd = a.forward_dynamics(&q, &qd, &tau).map_err(errors::robot)?;
            Ok(convert::out_vector(py, &qdd))
        })
    }

    fn __repr__(&self) -> String {
        dispatch!(&self.inner, ArmN, a, N => format!(
            "Arm(dof={N}, model={}, armature={:?}, tool={}, payload={})",
            if a.dh_links().is_some() { "DH table" } else { "URDF chain" },
            a.armature().as_slice(),
            a.tool().is_some(),
            a.payload().is_some()
        ))
    }
}
