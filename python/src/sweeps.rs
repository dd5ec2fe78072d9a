//! `sweep`: a sweep file run by `forcenav_lab::sweep::execute` (the engine `forcenav sweep`
//! runs) into a directory with the GIL released, and what it wrote read back: runs.csv as
//! its header and columns of text (typed by python/forcenav/_sweep.py), summary.json and
//! sweep.json as dicts (the files' own text through Python's `json`, so every number is the
//! file's). Sweep-file errors become [`SweepError`] with `file`, `line`, `column`, `field`
//! and `message`, as [`crate::load::ScenarioError`] does for scenarios.
//!
//! What it is not: the sweep itself (runs, journal, statistics are `forcenav_lab::sweep`'s),
//! the temporary directory for `out=None` or the `Sweep` class (both Python), and no
//! progress bar or signal handling (a Ctrl-C is seen when the sweep returns).

use std::path::{Path, PathBuf};

use forcenav_lab::sweep::{self, journal, Build, ExecOptions, Plan, Shard, SweepError as SimError};
use forcenav_sim::scenario::key_at;
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::json_to_py;
use forcenav_sim::scenario::source::line_col;

pyo3::create_exception!(
    forcenav,
    SweepError,
    PyValueError,
    "An invalid sweep file: TOML syntax, an unknown or missing key, a wrong type, an \
     unacceptable entry, or a base scenario or grid point that is not a valid scenario.\n\n\
     Attributes: `file` (the sweep file), `line` and `column` (1-based, None when unknown), \
     `field` (the sweep file's entry, such as `grid.\"controller.k_f\"`, `seeds` or `base`; \
     None when unknown) and `message` (what is wrong; for a point, which point and the \
     scenario's error)."
);

/// This extension's build, as stored in sweep.json: the version and git commit, made as the
/// CLI makes its own (`forcenav_cli::cmd::sweep::build`; python/build.rs sets the commit).
pub fn build() -> Build {
    Build {
        version: env!("CARGO_PKG_VERSION").to_string(),
        commit: env!("FORCENAV_GIT_COMMIT").to_string(),
    }
}

/// A sweep error as a Python exception: the sweep file's errors as [`SweepError`] (text
/// `invalid sweep file FILE: field `F` (line L, column C): MESSAGE`); a bad `shard` and an
/// output directory in the way (or written by another sweep or build) as `ValueError`; I/O
/// and unreadable runs.csv as `OSError`.
pub fn sweep_error(py: Python<'_>, err: SimError) -> PyErr {
    let (file, field, message, span) = match &err {
        SimError::Parse {
            file,
            message,
            span,
        } => (file, None, message.trim().to_string(), span.clone()),
        SimError::Invalid {
            file,
            key,
            message,
            span,
        } => (file, Some(key.clone()), message.clone(), span.clone()),
        SimError::Scenario {
            file,
            context,
            source,
            span,
        } => (file, None, format!("{context}: {source}"), span.clone()),
        SimError::Shard { .. } | SimError::Directory { .. } | SimError::Changed { .. } => {
            return PyValueError::new_err(err.to_string())
        }
        SimError::Mismatch { .. } => return PyValueError::new_err(err.to_string()),
        SimError::Io { .. } | SimError::Journal { .. } | SimError::Output(_) => {
            return PyOSError::new_err(err.to_string())
        }
    };
    let text = std::fs::read_to_string(file).unwrap_or_default();
    let span = span.filter(|s| s.end <= text.len());
    let field = field.or_else(|| {
        span.as_ref()
            .and_then(|s| key_at(&text, s.start))
            .map(|k| quote_entry(&k))
    });
    let lc = span.as_ref().map(|s| line_col(&text, s.start));
    let file = file.display().to_string();
    let mut msg = format!("invalid sweep file {file}: ");
    if let Some(f) = &field {
        msg.push_str(&format!("field `{f}`"));
        if let Some((l, c)) = lc {
            msg.push_str(&format!(" (line {l}, column {c})"));
        }
        msg.push_str(": ");
    } else if let Some((l, c)) = lc {
        msg.push_str(&format!("(line {l}, column {c}) "));
    }
    msg.push_str(&message);
    let e = SweepError::new_err(msg);
    let v = e.value(py);
    let _ = v.setattr("file", file);
    let _ = v.setattr("line", lc.map(|x| x.0));
    let _ = v.setattr("column", lc.map(|x| x.1));
    let _ = v.setattr("field", field);
    let _ = v.setattr("message", message);
    e
}

/// A dotted path from `key_at` in the sweep file's spelling: the `[grid]` and `[set]`
/// entries are quoted `--set` keys (`grid.controller.k_f` → `grid."controller.k_f"`, as
/// [`SimError::Invalid`] names them).
fn quote_entry(k: &str) -> String {
    for table in ["grid.", "set."] {
        if let Some(rest) = k.strip_prefix(table) {
            return format!("{table}\"{rest}\"");
        }
    }
    k.to_string()
}

/// A JSON file of `dir` as Python objects, None when it does not exist.
fn json_file<'py>(py: Python<'py>, dir: &Path, name: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
    let p = dir.join(name);
    if !p.exists() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(&p)
        .map_err(|e| PyOSError::new_err(format!("{}: {e}", p.display())))?;
    json_to_py(py, &text).map(Some)
}

/// _sweep(path, out, threads=None, shard=None, resume=False, keep_every=None) -> dict
///
/// The raw result of one sweep into directory `out` (used by `forcenav.sweep`, which makes
/// the temporary directory and wraps the result in a `Sweep`): keys `header` (runs.csv's
/// columns), `columns` ({name: list of str}, runs.csv's text, rows in index order), `summary`
/// (summary.json, None for an incomplete shard), `meta` (sweep.json) and `report` (runs
/// done before, run now, in the slice; whether a torn last line was dropped; runs per
/// termination).
#[pyfunction]
#[pyo3(name = "_sweep", signature = (path, out, threads = None, shard = None, resume = false, keep_every = None))]
pub fn sweep_raw<'py>(
    py: Python<'py>,
    path: PathBuf,
    out: PathBuf,
    threads: Option<i64>,
    shard: Option<String>,
    resume: bool,
    keep_every: Option<i64>,
) -> PyResult<Bound<'py, PyDict>> {
    let threads = match threads {
        None => std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1),
        Some(n) if n >= 1 => n as usize,
        Some(n) => {
            return Err(PyValueError::new_err(format!(
                "threads must be at least 1, got {n}"
            )))
        }
    };
    let keep_runs = match keep_every {
        None => None,
        Some(n) if n >= 1 => Some(n as u64),
        Some(n) => {
            return Err(PyValueError::new_err(format!(
                "every must be at least 1, got {n}"
            )))
        }
    };
    let shard = shard
        .map(|s| Shard::parse(&s))
        .transpose()
        .map_err(|e| sweep_error(py, e))?;
    let opts = ExecOptions {
        threads,
        shard,
        resume,
        keep_runs,
    };
    // Loading compiles every point's scenario and the sweep runs them: no Python object is
    // touched, so other Python threads run meanwhile.
    let result = py.detach(|| -> Result<_, SimError> {
        let plan = Plan::load(&path)?;
        let report = sweep::execute(&plan, &out, &opts, &build(), &|_, _| {})?;
        let rows = journal::read(&out.join("runs.csv"))?;
        Ok((report, rows))
    });
    let (report, rows) = result.map_err(|e| sweep_error(py, e))?;
    let columns = PyDict::new(py);
    for (k, name) in rows.header.iter().enumerate() {
        let col: Vec<&str> = rows.rows.values().map(|r| r[k].as_str()).collect();
        columns.set_item(name, col)?;
    }
    let rep = PyDict::new(py);
    rep.set_item("done_before", report.done_before)?;
    rep.set_item("ran", report.ran)?;
    rep.set_item("slice", report.slice)?;
    rep.set_item("dropped_torn_line", report.dropped_torn_line)?;
    rep.set_item("summary_written", report.summary_written)?;
    rep.set_item(
        "terminations",
        report.terminations.into_iter().collect::<Vec<_>>(),
    )?;
    let d = PyDict::new(py);
    d.set_item("header", &rows.header)?;
    d.set_item("columns", columns)?;
    d.set_item("summary", json_file(py, &out, "summary.json")?)?;
    d.set_item("meta", json_file(py, &out, "sweep.json")?)?;
    d.set_item("report", rep)?;
    Ok(d)
}
