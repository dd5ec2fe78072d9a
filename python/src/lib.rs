//! `forcenav` for Python (PyO3): scenarios, runs and the stepwise controller.
//!
//! The extension module `forcenav._forcenav`; the package `forcenav` (python/forcenav/)
//! re-exports it and adds the `Run` and `Sweep` classes. What each Python function does is in its
//! docstring (`help(forcenav.run)`); the Rust side is split by concern:
//!
//! | module | what |
//! |---|---|
//! | [`load`] | a scenario argument (built-in name, path or dict) and `set` overrides into a compiled model; [`load::ScenarioError`] with file, line and field |
//! | [`runs`] | `run`: a whole run (2-D or 3-D) with the GIL released, its trajectory as numpy columns |
//! | [`scenarios`] | `list_scenarios`, `show`, `validate` |
//! | [`sweeps`] | `sweep`: a sweep file run by `forcenav_lab::sweep` with the GIL released, runs.csv and summary.json read back; [`sweeps::SweepError`] |
//! | [`controller`] | `Controller` and `ArmController`: the compiled model's controller (cloned), one control sample per call |
//! | [`convert`] | numpy/JSON conversions and the checks of shapes and finiteness |
//!
//! What it is not: no physics, control or sweep logic is written here — every number comes from
//! `forcenav-sim` and `forcenav-control`, built exactly as the CLI builds them.

use pyo3::prelude::*;

pub mod controller;
pub mod convert;
pub mod load;
pub mod runs;
pub mod scenarios;
pub mod sweeps;

/// The extension module `forcenav._forcenav`.
#[pymodule]
fn _forcenav(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ScenarioError", py.get_type::<load::ScenarioError>())?;
    m.add_function(wrap_pyfunction!(scenarios::list_scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(scenarios::show, m)?)?;
    m.add_function(wrap_pyfunction!(scenarios::validate, m)?)?;
    m.add("SweepError", py.get_type::<sweeps::SweepError>())?;
    m.add("VectorError", py.get_type::<convert::VectorError>())?;
    m.add_function(wrap_pyfunction!(runs::run_raw, m)?)?;
    m.add_function(wrap_pyfunction!(sweeps::sweep_raw, m)?)?;
    m.add_class::<controller::Controller>()?;
    m.add_class::<controller::ArmController>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
