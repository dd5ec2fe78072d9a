//! A scenario argument into a compiled model, as the CLI loads one: a built-in name, a path
//! to a TOML file (its relative `robot.arm.urdf` resolved next to it), or a dict with the
//! file's structure (what `forcenav.show` returns); then the `set` overrides, then
//! `Spec::compile_in`. Failures become [`ScenarioError`] with `file`, `line`, `column` and
//! `field` attributes (the same message the CLI prints, without the source excerpt).
//!
//! What it is not: it runs nothing.

pub use forcenav_sim::scenario::source::Source;
use forcenav_sim::scenario::source::{Location, OpenError};
use forcenav_sim::scenario::ScenarioError as SimError;
use forcenav_sim::{Model, Spec};
use pyo3::exceptions::{PyOSError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

pyo3::create_exception!(
    forcenav,
    ScenarioError,
    PyValueError,
    "An invalid scenario: unknown name, TOML syntax, a wrong type or an unacceptable value.\n\n\
     Attributes: `file` (the path, `<built-in NAME>` or `<dict>`), `line` and `column` (1-based, \
     None when unknown), `field` (dotted key such as `world.stiffness`, None when unknown) and \
     `message` (what is wrong)."
);

/// Reads the scenario argument `obj`: a str or `os.PathLike` (built-in name first, then a
/// file), or a dict (turned into TOML text).
pub fn source(obj: &Bound<'_, PyAny>) -> PyResult<Source> {
    let py = obj.py();
    if let Ok(d) = obj.cast::<PyDict>() {
        let json: String = py
            .import("json")?
            .call_method1("dumps", (d,))
            .map_err(|e| PyValueError::new_err(format!("the scenario dict is not JSON-like: {e}")))?
            .extract()?;
        let value: serde_json::Value = serde_json::from_str(&json)
            .map_err(|e| PyValueError::new_err(format!("the scenario dict: {e}")))?;
        let table = toml::Value::try_from(value).map_err(|e| {
            PyValueError::new_err(format!("the scenario dict cannot be written as TOML: {e}"))
        })?;
        let text = toml::to_string(&table).map_err(|e| {
            PyValueError::new_err(format!("the scenario dict cannot be written as TOML: {e}"))
        })?;
        return Ok(Source {
            file: "<dict>".into(),
            text,
            dir: None,
        });
    }
    let name: String = if obj.is_instance_of::<PyString>() {
        obj.extract()?
    } else {
        py.import("os")?
            .call_method1("fspath", (obj,))
            .map_err(|_| {
                PyTypeError::new_err(
                    "a scenario is a built-in name, a path to a TOML file, or a dict",
                )
            })?
            .extract()?
    };
    match Source::open(&name) {
        Ok(src) => Ok(src),
        Err(OpenError::Unknown(e)) => Err(scenario_error(
            py,
            &Source {
                file: name.clone(),
                text: String::new(),
                dir: None,
            },
            e,
        )),
        Err(e @ OpenError::Read { .. }) => Err(PyOSError::new_err(e.to_string())),
    }
}

/// The `set` argument as `KEY=VALUE` strings: a dict (values: str as written — TOML, a bare
/// word being a string, as on the command line —, bool, int, float, or lists of those) or a
/// list of `"KEY=VALUE"` strings.
pub fn overrides(set: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<String>> {
    let Some(set) = set else {
        return Ok(Vec::new());
    };
    if set.is_none() {
        return Ok(Vec::new());
    }
    if let Ok(d) = set.cast::<PyDict>() {
        let mut out = Vec::with_capacity(d.len());
        for (k, v) in d.iter() {
            let key: String = k
                .extract()
                .map_err(|_| PyTypeError::new_err("set: every key is a dotted str"))?;
            out.push(format!("{key}={}", toml_literal(&v, &key)?));
        }
        return Ok(out);
    }
    if set.is_instance_of::<PyList>() || set.is_instance_of::<PyTuple>() {
        return set.extract::<Vec<String>>().map_err(|_| {
            PyTypeError::new_err("set: a dict {key: value} or a list of \"KEY=VALUE\" strings")
        });
    }
    Err(PyTypeError::new_err(
        "set: a dict {key: value} or a list of \"KEY=VALUE\" strings",
    ))
}

/// A Python value as a TOML literal for `--set`.
fn toml_literal(v: &Bound<'_, PyAny>, key: &str) -> PyResult<String> {
    if v.is_instance_of::<PyBool>() {
        return Ok(if v.extract::<bool>()? {
            "true"
        } else {
            "false"
        }
        .into());
    }
    if v.is_instance_of::<PyInt>() {
        return v.str()?.extract();
    }
    if v.is_instance_of::<PyFloat>() {
        let x: f64 = v.extract()?;
        // Rust's `{:?}` is the shortest text that reads back to the same f64, and TOML
        // reads it (`1e-5`, `0.1`, `inf`, `nan`).
        return Ok(if x.is_nan() {
            "nan".into()
        } else if x.is_infinite() {
            if x > 0.0 { "inf" } else { "-inf" }.into()
        } else {
            format!("{x:?}")
        });
    }
    if v.is_instance_of::<PyString>() {
        return v.extract();
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items: PyResult<Vec<String>> = v.try_iter()?.map(|x| toml_literal(&x?, key)).collect();
        return Ok(format!("[{}]", items?.join(", ")));
    }
    if let Ok(x) = v.extract::<f64>() {
        // numpy scalars and other numbers.
        return toml_literal(&PyFloat::new(v.py(), x).into_any(), key);
    }
    Err(PyTypeError::new_err(format!(
        "set: the value of `{key}` must be a str, bool, int, float or a list of those"
    )))
}

/// The scenario `obj` with overrides `set`, resolved and compiled.
pub fn load(
    obj: &Bound<'_, PyAny>,
    set: Option<&Bound<'_, PyAny>>,
) -> PyResult<(Source, Spec, Model)> {
    let py = obj.py();
    let src = source(obj)?;
    let set = overrides(set)?;
    let (spec, model) = src.load(&set).map_err(|e| scenario_error(py, &src, e))?;
    Ok((src, spec, model))
}

/// A scenario error as a Python [`ScenarioError`] with `file`, `line`, `column`, `field` and
/// `message`; its text is `invalid scenario FILE: field `F` (line L, column C): MESSAGE`, as
/// the CLI's first line.
pub fn scenario_error(py: Python<'_>, src: &Source, err: SimError) -> PyErr {
    let Location {
        field,
        line_col: lc,
        message,
        ..
    } = src.locate(&err);
    let mut text = format!("invalid scenario {}: ", src.file);
    if let Some(f) = &field {
        text.push_str(&format!("field `{f}`"));
        if let Some((l, c)) = lc {
            text.push_str(&format!(" (line {l}, column {c})"));
        }
        text.push_str(": ");
    } else if let Some((l, c)) = lc {
        text.push_str(&format!("(line {l}, column {c}) "));
    }
    text.push_str(&message);
    let e = ScenarioError::new_err(text);
    let v = e.value(py);
    let _ = v.setattr("file", &src.file);
    let _ = v.setattr("line", lc.map(|x| x.0));
    let _ = v.setattr("column", lc.map(|x| x.1));
    let _ = v.setattr("field", field);
    let _ = v.setattr("message", message);
    e
}
