//! `list_scenarios`, `show` and `validate`: the built-ins, one scenario fully resolved as a
//! dict, and the checks of `forcenav validate` (gain conditions (23) and the sampled loops).
//!
//! What it is not: running a scenario ([`crate::runs`]).

use forcenav_sim::analysis::check::sampled_data_warnings;
use forcenav_sim::scenario::{gain_warnings, BUILTIN};
use forcenav_sim::Spec;
use pyo3::prelude::*;

use crate::convert::to_py;
use crate::load::load;

/// list_scenarios() -> list[tuple[str, str]]
///
/// The built-in scenarios (the paper's Section 6 worlds) as (name, description) pairs, in
/// the order `forcenav list` prints them.
#[pyfunction]
pub fn list_scenarios() -> Vec<(String, String)> {
    BUILTIN
        .iter()
        .map(|(name, text)| {
            let desc = Spec::from_toml(text)
                .map(|s| s.description)
                .unwrap_or_else(|e| format!("(invalid: {e})"));
            (name.to_string(), desc)
        })
        .collect()
}

/// show(scenario, set=None) -> dict
///
/// The scenario with every key and every default resolved (what `forcenav show` prints as
/// TOML), as nested dicts and lists. The dict can be edited and passed back to `run`,
/// `Controller` or `show`.
///
/// scenario: a built-in name, a path to a TOML file, or a dict.
/// set: overrides {"controller.k_f": 0.06} (or ["controller.k_f=0.06"]).
/// Raises ScenarioError when the scenario is invalid.
#[pyfunction]
#[pyo3(signature = (scenario, set = None))]
pub fn show<'py>(
    scenario: &Bound<'py, PyAny>,
    set: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let (_, spec, _) = load(scenario, set)?;
    to_py(scenario.py(), &spec)
}

/// validate(scenario, set=None) -> list[str]
///
/// Compiles the scenario as `forcenav validate` does and returns its warnings: broken gain
/// conditions (23) and sampled loops unstable at the control rate (an empty list when there
/// are none). Raises ScenarioError (with file, line, field) when it is invalid.
#[pyfunction]
#[pyo3(signature = (scenario, set = None))]
pub fn validate(
    scenario: &Bound<'_, PyAny>,
    set: Option<&Bound<'_, PyAny>>,
) -> PyResult<Vec<String>> {
    let (_, _, model) = load(scenario, set)?;
    let mut w = gain_warnings(&model.supervisor);
    w.extend(sampled_data_warnings(&model));
    Ok(w)
}
