//! `run`: one scenario run to its end with the GIL released, and what it recorded as Python
//! objects — the trajectory as one numpy float64 array per trajectory.csv column (`mode` as
//! int8 codes), the episodes as dicts with events.csv's columns, and summary.json and
//! stability.json as dicts (serialised by the same serde code as the files, read back by
//! Python's `json`, so every number is the file's). A 3-D scenario's run has the 3-D files'
//! columns (three components per vector: `x, y, z, vx, vy, vz, fx, fy, fz, …`; events with
//! `z_hit`, `z_exit`, `eta_exit_z`): the same code over the dimension D.
//!
//! What it is not: the run loop (`forcenav_sim::run`) or the file writers
//! (`forcenav_sim::output`); the `Run` class is Python (python/forcenav/_run.py).

use forcenav_control::math::Dim;
use forcenav_control::supervisor::Mode;
use forcenav_sim::analysis::{run_analysed_in, Analysed};
use forcenav_sim::record::csv::trajectory_columns_in;
use forcenav_sim::record::{EventRow, Row};
use forcenav_sim::run::Observer;
use forcenav_sim::space::TaskSpace;
use forcenav_sim::Model;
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
    /// An empty record for a run in dimension `dim` (2 or 3) of `joints` joints (0: the point
    /// robot).
    pub fn new(every: u64, stiffness: f64, dim: usize, joints: usize) -> Self {
        let n = Self::names(dim, joints).len() - 1;
        Columns {
            every: every.max(1),
            n: 0,
            stiffness,
            joints,
            mode: Vec::new(),
            values: vec![Vec::new(); n],
        }
    }

    /// The column names of trajectory.csv for dimension `dim`, in its order (`mode` second).
    pub fn names(dim: usize, joints: usize) -> Vec<String> {
        trajectory_columns_in(dim, joints)
    }
}

impl<const D: usize> Observer<D> for Columns {
    fn row(&mut self, r: &Row<D>) {
        let keep = self.n.is_multiple_of(self.every) || r.switched;
        self.n += 1;
        if !keep {
            return;
        }
        self.mode.push(mode_code(r.mode));
        // trajectory.csv's numbers, in its order (`mode` left out): the CSV writer's list.
        let mut cols = self.values.iter_mut();
        r.for_each_number(self.stiffness, |x| {
            cols.next().expect("a column per number").push(x);
        });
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

/// The names of a vector's components in events.csv: `x_hit`, `y_hit` (`z_hit` in space)
/// for `("", "_hit")`, `eta_exit_x`… for `("eta_exit_", "")`.
fn component_keys<const D: usize>(prefix: &str, suffix: &str) -> [String; D] {
    std::array::from_fn(|i| format!("{prefix}{}{suffix}", ["x", "y", "z"][i]))
}

/// One events.csv row as a dict with its column names, in the file's order for dimension D
/// (None where the file is empty).
fn event_dict<'py, const D: usize>(
    py: Python<'py>,
    e: &EventRow<D>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("episode", e.episode)?;
    d.set_item("t_hit", e.t_hit)?;
    for (k, c) in component_keys::<D>("", "_hit").iter().zip(e.x_hit.iter()) {
        d.set_item(k, c)?;
    }
    d.set_item("speed_hit", e.speed_hit)?;
    d.set_item("phi_hit", e.phi_hit)?;
    d.set_item("t_exit", e.t_exit)?;
    for (i, k) in component_keys::<D>("", "_exit").iter().enumerate() {
        d.set_item(k, e.x_exit.map(|p| p[i]))?;
    }
    d.set_item("speed_exit", e.speed_exit)?;
    d.set_item("phi_exit", e.phi_exit)?;
    d.set_item("neg_grad_dot_eta_exit", e.neg_grad_dot_eta_exit)?;
    for (i, k) in component_keys::<D>("eta_exit_", "").iter().enumerate() {
        d.set_item(k, e.eta_exit.map(|p| p[i]))?;
    }
    d.set_item("slide_sign", e.slide_sign)?;
    d.set_item("tie_break", e.tie_break)?;
    d.set_item("exit_cause", e.exit_cause.as_str())?;
    Ok(d)
}

/// Runs `model` in dimension D with the GIL released, then builds [`run_raw`]'s dict.
fn record_in<'py, const D: usize>(
    py: Python<'py>,
    model: &Model,
    every: u64,
) -> PyResult<Bound<'py, PyDict>>
where
    Dim<D>: TaskSpace<D>,
{
    let joints = model.arm.as_ref().map_or(0, |a| a.q0.len());
    let mut cols = Columns::new(every, model.supervisor.stiffness, D, joints);
    // The run touches no Python object: other Python threads run meanwhile.
    let Analysed {
        out,
        stability,
        summary,
    } = py.detach(|| run_analysed_in::<_, D>(model, &mut cols));
    let names = Columns::names(D, joints);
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

/// _run(scenario, set=None, every=1) -> dict
///
/// The raw record of one run (used by `forcenav.run`, which wraps it in a `Run`): keys
/// `columns` (names in trajectory.csv order, the 3-D file's for a 3-D scenario),
/// `trajectory` ({name: array}), `events`, `summary`, `stability`.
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
    if model.dim() == 3 {
        record_in::<3>(py, &model, every as u64)
    } else {
        record_in::<2>(py, &model, every as u64)
    }
}
