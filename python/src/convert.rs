//! NumPy in and out: any array-like of the right shape comes in (a float64
//! array, strided or not, without a copy through NumPy; anything else
//! through `numpy.asarray`), new float64 arrays go out. A wrong shape names
//! the argument and the shape expected (`ValueError`), a non-real dtype
//! likewise (`TypeError`). Values are not inspected here: the library (or
//! the caller's check) decides what a NaN means.

use gic::nalgebra::{SMatrix, SVector};
use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyFloat;

use crate::errors;

/// `numpy.asarray`, looked up once.
fn asarray(py: Python<'_>) -> PyResult<&Bound<'_, PyAny>> {
    static ASARRAY: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
    ASARRAY
        .get_or_try_init(py, || -> PyResult<_> {
            Ok(py.import("numpy")?.getattr("asarray")?.unbind())
        })
        .map(|f| f.bind(py))
}

/// Any array-like as a float64 NumPy array of any shape: the array itself if
/// it is one, else `numpy.asarray(x)` of a real (bool, integer or float)
/// dtype, converted.
fn float_array<'py>(
    ob: &Bound<'py, PyAny>,
    name: &str,
    expected: &str,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    if let Ok(a) = ob.cast::<PyArrayDyn<f64>>() {
        return Ok(a.clone());
    }
    let py = ob.py();
    let arr = asarray(py)?
        .call1((ob,))
        .map_err(|e| errors::dtype(name, expected, &format!("{} ({e})", type_name(ob))))?;
    let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "b" | "i" | "u" | "f") {
        let dt = arr.getattr("dtype")?.str()?.to_string();
        return Err(errors::dtype(
            name,
            expected,
            &format!("{} of dtype {dt}", type_name(ob)),
        ));
    }
    let f = arr.call_method1("astype", ("float64",))?;
    Ok(f.cast_into::<PyArrayDyn<f64>>()?)
}

fn type_name(ob: &Bound<'_, PyAny>) -> String {
    ob.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "object".into())
}

fn vector_shape(n: usize) -> String {
    format!("({n},)")
}

/// An `N`-vector argument (the fast path: a 1-D float64 array).
pub fn vector<const N: usize>(ob: &Bound<'_, PyAny>, name: &str) -> PyResult<SVector<f64, N>> {
    if let Ok(a) = ob.cast::<PyArray1<f64>>() {
        let n = a.len();
        if n != N {
            return Err(errors::shape(name, &vector_shape(N), &[n]));
        }
        // Element reads honour any stride and need no borrow; every index
        // is in bounds (n = N), so the NaN fallback is never taken.
        return Ok(SVector::from_fn(|i, _| {
            a.get_owned([i]).unwrap_or(f64::NAN)
        }));
    }
    let a = float_array(ob, name, &vector_shape(N))?;
    let ro = a.try_readonly()?;
    let v = ro.as_array();
    if v.shape() != [N] {
        return Err(errors::shape(name, &vector_shape(N), v.shape()));
    }
    Ok(SVector::from_fn(|i, _| v[[i]]))
}

/// An optional `N`-vector argument: `None` is the zero vector.
pub fn vector_or_zero<const N: usize>(
    ob: Option<&Bound<'_, PyAny>>,
    name: &str,
) -> PyResult<SVector<f64, N>> {
    match ob {
        Some(o) if !o.is_none() => vector::<N>(o, name),
        _ => Ok(SVector::zeros()),
    }
}

/// A 1-D argument of any length (to learn a joint count from it).
pub fn vector_dyn(ob: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    let a = float_array(ob, name, "(n,)")?;
    let ro = a.try_readonly()?;
    let v = ro.as_array();
    if v.ndim() != 1 {
        return Err(errors::shape(name, "(n,)", v.shape()));
    }
    Ok(v.iter().copied().collect())
}

/// An `R × C` matrix argument.
pub fn matrix<const R: usize, const C: usize>(
    ob: &Bound<'_, PyAny>,
    name: &str,
) -> PyResult<SMatrix<f64, R, C>> {
    let expected = format!("({R}, {C})");
    let a = match ob.cast::<PyArray2<f64>>() {
        Ok(a) => a.to_dyn().clone(),
        Err(_) => float_array(ob, name, &expected)?,
    };
    let ro = a.try_readonly()?;
    let v = ro.as_array();
    if v.shape() != [R, C] {
        return Err(errors::shape(name, &expected, v.shape()));
    }
    Ok(SMatrix::from_fn(|i, j| v[[i, j]]))
}

/// A gain: an `N × N` matrix, a diagonal of `N` entries (`diag(k)`, the
/// common form), or a number `k` meaning `k·I`.
pub fn gain<const N: usize>(ob: &Bound<'_, PyAny>, name: &str) -> PyResult<SMatrix<f64, N, N>> {
    if let Some(k) = scalar(ob) {
        return Ok(SMatrix::<f64, N, N>::identity() * k);
    }
    if let Ok(d) = vector::<N>(ob, name) {
        return Ok(SMatrix::<f64, N, N>::from_diagonal(&d));
    }
    matrix::<N, N>(
        ob,
        &format!("{name} (or its diagonal, shape ({N},), or a number k for k·I)"),
    )
}

/// An `N`-vector, or a number `x` meaning `x` in every entry.
pub fn vector_or_scalar<const N: usize>(
    ob: &Bound<'_, PyAny>,
    name: &str,
) -> PyResult<SVector<f64, N>> {
    match scalar(ob) {
        Some(x) => Ok(SVector::repeat(x)),
        None => vector::<N>(ob, &format!("{name} (or a number)")),
    }
}

/// A Python or NumPy real number (not a bool, not an array of one entry).
fn scalar(ob: &Bound<'_, PyAny>) -> Option<f64> {
    if ob.is_instance_of::<PyFloat>() || ob.is_instance_of::<pyo3::types::PyInt>() {
        return ob.extract::<f64>().ok();
    }
    let py = ob.py();
    let number = py.import("numbers").and_then(|m| m.getattr("Real")).ok()?;
    if ob.is_instance(&number).unwrap_or(false) && !ob.is_instance_of::<pyo3::types::PyBool>() {
        ob.extract::<f64>().ok()
    } else {
        None
    }
}

/// A new float64 array of an `N`-vector.
pub fn out_vector<'py, const N: usize>(
    py: Python<'py>,
    v: &SVector<f64, N>,
) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v.as_slice())
}

/// A new float64 `R × C` array (C order) of a matrix.
pub fn out_matrix<'py, const R: usize, const C: usize>(
    py: Python<'py>,
    m: &SMatrix<f64, R, C>,
) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((R, C), |(i, j)| m[(i, j)]).into_pyarray(py)
}

/// A new float64 array of a slice.
pub fn out_slice<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    Array1::from(v.to_vec()).into_pyarray(py)
}
