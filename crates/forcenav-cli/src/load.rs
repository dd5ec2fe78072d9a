//! Loading a scenario: a built-in name or a file, `--set` overrides applied, compiled into
//! a model; every failure rendered with its source (see `diag`).
//!
//! What it is not: it runs nothing.

use std::path::Path;

use forcenav_sim::scenario::{self, apply_overrides, ScenarioError};
use forcenav_sim::{Model, Spec};

use crate::diag::{scenario_failure, Failure, Source};

/// The text of the built-in scenario `name` or of the file `name`.
pub(crate) fn load_source(name: &str) -> Result<Source, Failure> {
    if let Some(text) = scenario::builtin(name) {
        return Ok(Source {
            file: format!("<built-in {name}>"),
            text: text.to_string(),
            dir: None,
        });
    }
    let p = Path::new(name);
    if p.exists() {
        let text = std::fs::read_to_string(p).map_err(|e| Failure {
            code: 3,
            report: miette::miette!("cannot read {}: {e}", p.display()),
        })?;
        // The directory relative paths in the file (robot.arm.urdf) are resolved against.
        let dir = match p.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => std::path::PathBuf::from("."),
        };
        return Ok(Source {
            file: p.display().to_string(),
            text,
            dir: Some(dir),
        });
    }
    Err(Failure::usage(ScenarioError::Unknown {
        name: name.to_string(),
    }))
}

/// The scenario `name` with the overrides `set`, resolved and compiled.
pub(crate) fn load_model(name: &str, set: &[String]) -> Result<(Source, Spec, Model), Failure> {
    let src = load_source(name)?;
    let spec = apply_overrides(&src.text, set).map_err(|e| scenario_failure(&src, e))?;
    let model = spec
        .compile_in(src.dir.as_deref())
        .map_err(|e| scenario_failure(&src, e))?;
    Ok((src, spec, model))
}
