//! The exception hierarchy and the mapping of the library's errors onto it.
//! Every exception carries the Rust error's message (its `Display`) and a
//! `kind` attribute naming the Rust variant; a `UrdfError` also carries
//! `line` (1-based) and `name` (the link or joint), a `ControlError` of
//! kind `ArmTooLight` the variant's `joint` (0-based), `damping_scale`,
//! `armature` (kg·m²) and `period` (s).
//!
//! ```text
//! ValueError
//! └── gic.GicError
//!     ├── gic.GeometryError   (a matrix that is not a rotation or a pose)
//!     ├── gic.ControlError    (gains, limits, a refused control step)
//!     └── gic.RobotError      (a non-finite state, an overflow)
//!         ├── gic.ModelError  (armature, tool, payload)
//!         └── gic.UrdfError   (a rejected URDF file, with its line)
//! ```

use pyo3::create_exception;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

use gic::control::ControlError as RsControlError;
use gic::lie::GeometryError as RsGeometryError;
use gic::robot::{ModelError as RsModelError, RobotError as RsRobotError};

create_exception!(
    gic,
    GicError,
    PyValueError,
    "Base class of the errors the gic library reports (a subclass of ValueError)."
);
create_exception!(
    gic,
    GeometryError,
    GicError,
    "A matrix rejected by a checked constructor: NaN or infinite entries, not orthogonal (carries the deviation), a reflection, a bad last row."
);
create_exception!(
    gic,
    ControlError,
    GicError,
    "A controller that could not be built (a gain that is not symmetric positive definite, a bad limit, an arm too light for the control period: kind 'ArmTooLight' with attributes armature, period, joint, damping_scale) or a step that was refused (non-finite input, invalid target, ill-conditioned Jacobian, overflow)."
);
create_exception!(
    gic,
    RobotError,
    GicError,
    "A robot computation that refused its input: a NaN or infinite joint value (naming the input and the joint), a result that overflowed, a singular mass matrix."
);
create_exception!(
    gic,
    ModelError,
    RobotError,
    "An arm model rejected: a negative or non-finite armature, a tool pose that is not rigid, a payload that is not a physical rigid body."
);
create_exception!(
    gic,
    UrdfError,
    RobotError,
    "A URDF file rejected by Arm.from_urdf: the message names the line, the link or joint and what is wrong; attributes `line` (1-based) and `name`."
);

/// The Rust variant's name: the `Debug` form up to its fields.
fn variant(debug: &str) -> String {
    debug
        .split(|c: char| !c.is_alphanumeric() && c != '_')
        .next()
        .unwrap_or("")
        .to_string()
}

/// `exc(message)` with the attribute `kind`, then what `extra` sets (a URDF
/// error's `line` and `name`, …).
fn with_attrs(
    err: PyErr,
    debug: &str,
    extra: impl FnOnce(&Bound<'_, PyAny>) -> PyResult<()>,
) -> PyErr {
    Python::attach(|py| {
        let value = err.value(py).as_any();
        let set = || -> PyResult<()> {
            value.setattr("kind", variant(debug))?;
            extra(value)
        };
        match set() {
            Ok(()) => err,
            Err(e) => e,
        }
    })
}

/// No attributes beyond `kind`.
fn no_extra(_: &Bound<'_, PyAny>) -> PyResult<()> {
    Ok(())
}

/// A [`gic::control::ControlError`] as `gic.ControlError`; `ArmTooLight`
/// also carries its fields as attributes (what would make the arm usable).
pub fn control(e: RsControlError) -> PyErr {
    with_attrs(
        ControlError::new_err(e.to_string()),
        &format!("{e:?}"),
        |value| match e {
            RsControlError::ArmTooLight {
                joint,
                damping_scale,
                armature,
                period,
            } => {
                value.setattr("joint", joint)?;
                value.setattr("damping_scale", damping_scale)?;
                value.setattr("armature", armature)?;
                value.setattr("period", period)
            }
            _ => Ok(()),
        },
    )
}

/// A [`gic::lie::GeometryError`] as `gic.GeometryError`, its message
/// prefixed by what was checked (`"pose"`, `"rotation"`, …).
pub fn geometry(what: &str, e: RsGeometryError) -> PyErr {
    with_attrs(
        GeometryError::new_err(format!("{what}: {e}")),
        &format!("{e:?}"),
        no_extra,
    )
}

/// A [`gic::robot::ModelError`] as `gic.ModelError`.
pub fn model(e: RsModelError) -> PyErr {
    with_attrs(
        ModelError::new_err(e.to_string()),
        &format!("{e:?}"),
        no_extra,
    )
}

/// A [`gic::robot::RobotError`] as `gic.RobotError`, or `gic.UrdfError`
/// (with `line` and `name`) for a rejected file.
pub fn robot(e: RsRobotError) -> PyErr {
    robot_with(e, "")
}

/// [`robot`] with `suffix` appended to the message.
fn robot_with(e: RsRobotError, suffix: &str) -> PyErr {
    match e {
        RsRobotError::Urdf(u) => with_attrs(
            UrdfError::new_err(format!("{u}{suffix}")),
            &format!("{:?}", u.kind),
            |value| {
                value.setattr("line", u.line)?;
                value.setattr("name", u.name.as_str())
            },
        ),
        other => with_attrs(
            RobotError::new_err(format!("{other}{suffix}")),
            &format!("{other:?}"),
            no_extra,
        ),
    }
}

/// The library's refusal of a URDF chain whose joint count this binding
/// does not support (`WrongJointCount`, with the line), naming the counts
/// it does.
pub fn joint_count(e: RsRobotError) -> PyErr {
    robot_with(
        e,
        &format!("; gic's Python binding supports {}", crate::dof::SUPPORTED),
    )
}

/// An argument of the wrong shape: names it and the expected shape.
pub fn shape(name: &str, expected: &str, got: &[usize]) -> PyErr {
    let got = match got {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            got.iter()
                .map(|n| n.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    PyValueError::new_err(format!("{name}: expected shape {expected}, got {got}"))
}

/// An argument that is not a real number array.
pub fn dtype(name: &str, expected: &str, got: &str) -> PyErr {
    PyTypeError::new_err(format!(
        "{name}: expected a real-valued array-like of shape {expected} (converted to float64), got {got}"
    ))
}

/// Register the exception classes on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("GicError", py.get_type::<GicError>())?;
    m.add("GeometryError", py.get_type::<GeometryError>())?;
    m.add("ControlError", py.get_type::<ControlError>())?;
    m.add("RobotError", py.get_type::<RobotError>())?;
    m.add("ModelError", py.get_type::<ModelError>())?;
    m.add("UrdfError", py.get_type::<UrdfError>())?;
    Ok(())
}
