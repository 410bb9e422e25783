//! `gic._gic`, the extension module behind the Python package `gic`: thin
//! `#[pyclass]` wrappers over the `gic` library. Conversions (`convert`),
//! argument checks and error mapping (`errors`) only; every number comes
//! from the Rust library, whose tests keep covering the numerics.
//!
//! One module per concept: `lie` (Pose, so3, se3), `arm` (Arm,
//! JointLimits), `control` (Controller, Posture), `safety` (Limits,
//! SafeController, SafeStep); `dof` maps the library's const joint count
//! `N` onto the counts supported at run time.
#![deny(unsafe_code)]

mod arm;
mod control;
mod convert;
mod dof;
mod errors;
mod helpers;
mod lie;
mod safety;

use pyo3::prelude::*;

#[pymodule]
fn _gic(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;
    lie::register(m)?;
    m.add_class::<arm::PyArm>()?;
    m.add_class::<arm::PyJointLimits>()?;
    m.add_class::<control::PyController>()?;
    m.add_class::<control::PyPosture>()?;
    m.add_class::<safety::PyLimits>()?;
    m.add_class::<safety::PySafeController>()?;
    m.add_class::<safety::PySafeStep>()?;
    m.add_class::<helpers::PyTrajectory>()?;
    m.add_function(wrap_pyfunction!(helpers::match_lie_group, m)?)?;
    m.add_function(wrap_pyfunction!(helpers::match_lie_algebra, m)?)?;
    m.add_function(wrap_pyfunction!(helpers::scaled_paper_gains, m)?)?;
    m.add("SUPPORTED_DOF", (6usize, 7usize))?;
    Ok(())
}
