//! Loading a scenario: a built-in name or a file, `--set` overrides applied, compiled into
//! a model ([`forcenav_sim::scenario::source`], shared with the Python package); every failure
//! rendered with its source (see `diag`).
//!
//! What it is not: it runs nothing.

use forcenav_sim::scenario::source::{OpenError, Source};
use forcenav_sim::{Model, Spec};

use crate::diag::{scenario_failure, Failure};

/// The text of the built-in scenario `name` or of the file `name`.
pub(crate) fn load_source(name: &str) -> Result<Source, Failure> {
    Source::open(name).map_err(|e| match e {
        OpenError::Unknown(e) => Failure::usage(e),
        e @ OpenError::Read { .. } => Failure::io(e),
    })
}

/// The scenario `name` with the overrides `set`, resolved and compiled.
pub(crate) fn load_model(name: &str, set: &[String]) -> Result<(Source, Spec, Model), Failure> {
    let src = load_source(name)?;
    let (spec, model) = src.load(set).map_err(|e| scenario_failure(&src, e))?;
    Ok((src, spec, model))
}
