//! Conversions between Python values and forcenav's: vectors (2-vectors, 3-vectors, joint
//! vectors) from any sequence or numpy array (shape and finiteness checked, [`VectorError`]
//! otherwise), numpy arrays out, and JSON text into Python objects (through the standard
//! `json` module, so every float reads back to the same f64 that forcenav wrote).
//!
//! What it is not: scenario loading ([`crate::load`]).

use forcenav_control::math::VecN;
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

pyo3::create_exception!(
    forcenav,
    VectorError,
    PyValueError,
    "A vector argument of the wrong shape or length, not numbers, or with a non-finite entry \
     (a ValueError).\n\n\
     Attributes: `argument` (the parameter's name, e.g. `x`, `f_tip`), `expected` (the length \
     it must have: 2 or 3 for a point robot in the plane or in space, n for an arm's joints) \
     and `shape` (the shape given as a tuple, None when it is not an array of numbers)."
);

/// A [`VectorError`] about argument `name` (of length `expected`, given shape `shape`).
fn vector_error(
    py: Python<'_>,
    name: &str,
    expected: usize,
    shape: Option<Vec<usize>>,
    text: String,
) -> PyErr {
    let e = VectorError::new_err(text);
    let v = e.value(py);
    let _ = v.setattr("argument", name);
    let _ = v.setattr("expected", expected);
    let shape = shape.and_then(|s| pyo3::types::PyTuple::new(py, s).ok());
    let _ = v.setattr("shape", shape);
    e
}

/// A shape as Python writes the tuple: `()`, `(3,)`, `(3, 1)`.
fn py_tuple(shape: &[usize]) -> String {
    match shape {
        [d] => format!("({d},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// A 1-D float64 vector of length `n` from `obj` (list, tuple or array), every entry finite;
/// [`VectorError`] naming `name` otherwise.
pub fn finite_vector(obj: &Bound<'_, PyAny>, name: &str, n: usize) -> PyResult<Vec<f64>> {
    let py = obj.py();
    let v: Vec<f64> = if let Ok(a) = obj.extract::<PyReadonlyArray1<'_, f64>>() {
        a.as_array().to_vec()
    } else {
        let np = py.import("numpy")?;
        let arr = np.call_method1("asarray", (obj, "float64")).map_err(|e| {
            vector_error(
                py,
                name,
                n,
                None,
                format!("{name} must be a vector of {n} numbers ({e})"),
            )
        })?;
        let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
        if shape.len() != 1 {
            return Err(vector_error(
                py,
                name,
                n,
                Some(shape.clone()),
                format!(
                    "{name} must be a 1-D vector of {n} numbers, got shape {}",
                    py_tuple(&shape)
                ),
            ));
        }
        arr.extract::<PyReadonlyArray1<'_, f64>>()?
            .as_array()
            .to_vec()
    };
    if v.len() != n {
        return Err(vector_error(
            py,
            name,
            n,
            Some(vec![v.len()]),
            format!("{name} must have {n} entries, got {}", v.len()),
        ));
    }
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(vector_error(
            py,
            name,
            n,
            Some(vec![n]),
            format!("{name}[{i}] = {} is not finite", v[i]),
        ));
    }
    Ok(v)
}

/// A finite D-vector from `obj` ([`finite_vector`] of length D).
pub fn finite_vec<const D: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<VecN<D>> {
    let v = finite_vector(obj, name, D)?;
    Ok(VecN::<D>::from_column_slice(&v))
}

/// A finite time.
pub fn finite_time(t: f64) -> PyResult<f64> {
    if t.is_finite() {
        Ok(t)
    } else {
        Err(PyValueError::new_err(format!("t = {t} is not finite")))
    }
}

/// A numpy float64 array owning `v`.
pub fn array<'py>(py: Python<'py>, v: Vec<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, v)
}

/// A numpy float64 array of the D-vector `v` (its components in order).
pub fn vector<'py, const D: usize>(py: Python<'py>, v: VecN<D>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, v.as_slice().to_vec())
}

/// JSON text as Python objects (dicts, lists, floats, ints, strings, None).
pub fn json_to_py<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

/// A serialisable value as Python objects, through JSON.
pub fn to_py<'py, T: serde::Serialize>(py: Python<'py>, v: &T) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(v)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    json_to_py(py, &text)
}
