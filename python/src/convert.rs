//! Conversions between Python values and forcenav's: 2-vectors and joint vectors from any
//! sequence or numpy array (shape and finiteness checked, `ValueError` otherwise), numpy
//! arrays out, and JSON text into Python objects (through the standard `json` module, so
//! every float reads back to the same f64 that forcenav wrote).
//!
//! What it is not: scenario loading ([`crate::load`]).

use forcenav_control::math::Vec2;
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// A 1-D float64 vector of length `n` from `obj` (list, tuple or array), every entry finite.
pub fn finite_vector(obj: &Bound<'_, PyAny>, name: &str, n: usize) -> PyResult<Vec<f64>> {
    let v: Vec<f64> = if let Ok(a) = obj.extract::<PyReadonlyArray1<'_, f64>>() {
        a.as_array().to_vec()
    } else {
        let np = obj.py().import("numpy")?;
        let arr = np
            .call_method1("asarray", (obj, "float64"))
            .map_err(|e| PyValueError::new_err(format!("{name}: not a vector of numbers ({e})")))?;
        let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
        if shape.len() != 1 {
            return Err(PyValueError::new_err(format!(
                "{name} must be a 1-D vector of {n} numbers, got shape {shape:?}"
            )));
        }
        arr.extract::<PyReadonlyArray1<'_, f64>>()?
            .as_array()
            .to_vec()
    };
    if v.len() != n {
        return Err(PyValueError::new_err(format!(
            "{name} must have {n} entries, got {}",
            v.len()
        )));
    }
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "{name}[{i}] = {} is not finite",
            v[i]
        )));
    }
    Ok(v)
}

/// A finite 2-vector (x, y) from `obj`.
pub fn finite_vec2(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec2> {
    let v = finite_vector(obj, name, 2)?;
    Ok(Vec2::new(v[0], v[1]))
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

/// A numpy float64 array of the 2-vector `v`.
pub fn array2<'py>(py: Python<'py>, v: Vec2) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, vec![v.x, v.y])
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
