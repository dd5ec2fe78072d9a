//! `run`: one scenario run to its end with the GIL released, and what it recorded as Python
//! objects — the trajectory as one numpy float64 array per trajectory.csv column (`mode` as
//! int8 codes), the episodes as dicts with events.csv's columns, and summary.json and
//! stability.json as dicts (serialised by the same serde code as the files, read back by
//! Python's `json`, so every number is the file's).
//!
//! What it is not: the run loop (`forcenav_sim::run`) or the file writers
//! (`forcenav_sim::output`); the `Run` class is Python (python/forcenav/_run.py).

use forcenav_control::supervisor::Mode;
use forcenav_sim::analysis::{run_analysed, Analysed};
use forcenav_sim::record::csv::trajectory_columns;
use forcenav_sim::record::{EventRow, Row};
use forcenav_sim::run::Observer;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::convert::{array, to_py};
use crate::load::load;

/// Code of a mode in the `mode` column: 0 free, 1 contact (the order of `MODE_NAMES`).
pub fn mode_code(m: Mode) -> i8 {
    match m {
        Mode::Free => 0,
        Mode::Contact => 1,
    }
}

/// Collects the kept rows column by column, keeping the rows trajectory.csv keeps: every
/// `every`-th and every switch row.
pub struct Columns {
    every: u64,
    n: u64,
    stiffness: f64,
    joints: usize,
    /// Mode codes ([`mode_code`]).
    pub mode: Vec<i8>,
    /// One vector per numeric column, in [`Columns::names`] order without `mode`.
    pub values: Vec<Vec<f64>>,
}

impl Columns {
    /// An empty record for a run of `joints` joints (0: the point robot).
    pub fn new(every: u64, stiffness: f64, joints: usize) -> Self {
        let n = Self::names(joints).len() - 1;
        Columns {
            every: every.max(1),
            n: 0,
            stiffness,
            joints,
            mode: Vec::new(),
            values: vec![Vec::new(); n],
        }
    }

    /// The column names of trajectory.csv, in its order (`mode` second).
    pub fn names(joints: usize) -> Vec<String> {
        trajectory_columns(joints)
    }
}

impl Observer for Columns {
    fn row(&mut self, r: &Row) {
        let keep = self.n.is_multiple_of(self.every) || r.switched;
        self.n += 1;
        if !keep {
            return;
        }
        self.mode.push(mode_code(r.mode));
        // trajectory.csv's numbers, in its order (`mode` left out): the CSV writer's list.
        let mut vals = r.numbers(self.stiffness).into_iter();
        for (col, x) in self.values.iter_mut().zip(&mut vals) {
            col.push(x);
        }
        if let Some(j) = &r.joints {
            let base = self.values.len() - 3 * self.joints;
            for (k, a) in [&j.q, &j.qd, &j.tau].into_iter().enumerate() {
                for (i, x) in a[..self.joints].iter().enumerate() {
                    self.values[base + k * self.joints + i].push(*x);
                }
            }
        }
    }
}

/// One events.csv row as a dict with its column names (None where the file is empty).
fn event_dict<'py>(py: Python<'py>, e: &EventRow) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("episode", e.episode)?;
    d.set_item("t_hit", e.t_hit)?;
    d.set_item("x_hit", e.x_hit.x)?;
    d.set_item("y_hit", e.x_hit.y)?;
    d.set_item("speed_hit", e.speed_hit)?;
    d.set_item("phi_hit", e.phi_hit)?;
    d.set_item("t_exit", e.t_exit)?;
    d.set_item("x_exit", e.x_exit.map(|p| p.x))?;
    d.set_item("y_exit", e.x_exit.map(|p| p.y))?;
    d.set_item("speed_exit", e.speed_exit)?;
    d.set_item("phi_exit", e.phi_exit)?;
    d.set_item("neg_grad_dot_eta_exit", e.neg_grad_dot_eta_exit)?;
    d.set_item("eta_exit_x", e.eta_exit.map(|p| p.x))?;
    d.set_item("eta_exit_y", e.eta_exit.map(|p| p.y))?;
    d.set_item("slide_sign", e.slide_sign)?;
    d.set_item("tie_break", e.tie_break)?;
    d.set_item("exit_cause", e.exit_cause.as_str())?;
    Ok(d)
}

/// _run(scenario, set=None, every=1) -> dict
///
/// The raw record of one run (used by `forcenav.run`, which wraps it in a `Run`): keys
/// `columns` (names in trajectory.csv order), `trajectory` ({name: array}), `events`,
/// `summary`, `stability`.
#[pyfunction]
#[pyo3(name = "_run", signature = (scenario, set = None, every = 1))]
pub fn run_raw<'py>(
    scenario: &Bound<'py, PyAny>,
    set: Option<&Bound<'py, PyAny>>,
    every: i64,
) -> PyResult<Bound<'py, PyDict>> {
    let py = scenario.py();
    if every < 1 {
        return Err(PyValueError::new_err(format!(
            "every must be at least 1, got {every}"
        )));
    }
    let (_, _, model) = load(scenario, set)?;
    let joints = model.arm.as_ref().map_or(0, |a| a.q0.len());
    let mut cols = Columns::new(every as u64, model.supervisor.stiffness, joints);
    // The run touches no Python object: other Python threads run meanwhile.
    let Analysed {
        out,
        stability,
        summary,
    } = py.detach(|| run_analysed(&model, &mut cols));
    let names = Columns::names(joints);
    let traj = PyDict::new(py);
    let modes = numpy::PyArray1::from_vec(py, std::mem::take(&mut cols.mode));
    let mut values = std::mem::take(&mut cols.values).into_iter();
    for name in &names {
        if name == "mode" {
            traj.set_item(name, &modes)?;
        } else {
            let v = values.next().expect("one vector per numeric column");
            traj.set_item(name, array(py, v))?;
        }
    }
    let events = PyList::empty(py);
    for e in &out.state.log.events {
        events.append(event_dict(py, e)?)?;
    }
    let d = PyDict::new(py);
    d.set_item("columns", names)?;
    d.set_item("trajectory", traj)?;
    d.set_item("events", events)?;
    d.set_item("summary", to_py(py, &summary)?)?;
    d.set_item("stability", to_py(py, &stability)?)?;
    Ok(d)
}
