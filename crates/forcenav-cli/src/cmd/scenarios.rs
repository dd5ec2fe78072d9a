//! `forcenav list`, `validate` and `show`: the built-in scenarios, checking scenario files,
//! and a scenario fully resolved.
//!
//! What it is not: running a scenario (`run`).

use std::process::ExitCode;

use forcenav_sim::analysis::check::sampled_data_warnings;
use forcenav_sim::scenario::{self, gain_warnings};
use forcenav_sim::Spec;

use crate::diag::Failure;
use crate::load::load_model;

/// `forcenav list`: each built-in's name and description, the planar ones first, then those
/// in space.
pub(crate) fn list() -> Result<ExitCode, Failure> {
    for (name, text) in scenario::BUILTIN.iter().chain(scenario::BUILTIN_3D) {
        let desc = Spec::from_toml(text)
            .map(|s| s.description)
            .unwrap_or_else(|e| format!("(invalid: {e})"));
        say_fmt!("{name:<22} {desc}");
    }
    Ok(ExitCode::SUCCESS)
}

/// `forcenav validate`: every scenario compiled, its gain warnings on stderr; exit 2 when
/// one is invalid (or, with `strict`, has a warning).
pub(crate) fn validate(scenarios: &[String], strict: bool) -> Result<ExitCode, Failure> {
    let mut bad = false;
    for name in scenarios {
        match load_model(name, &[]) {
            Ok((src, _, model)) => {
                let mut w = gain_warnings(&model.supervisor);
                let sampled = sampled_data_warnings(&model);
                let why = match (w.is_empty(), sampled.is_empty()) {
                    (false, true) => "gains break (23)",
                    (true, false) => "a sampled loop is unstable at the control rate",
                    _ => "gains break (23) and a sampled loop is unstable at the control rate",
                };
                w.extend(sampled);
                for x in &w {
                    eprintln!("{}: warning: {x}", src.file);
                }
                if strict && !w.is_empty() {
                    eprintln!("{}: invalid (--strict: {why})", src.file);
                    bad = true;
                } else {
                    say_fmt!("{}: ok", src.file);
                }
            }
            Err(f) => {
                eprintln!("{:?}", f.report);
                bad = true;
            }
        }
    }
    Ok(if bad {
        ExitCode::from(2)
    } else {
        ExitCode::SUCCESS
    })
}

/// `forcenav show`: the resolved scenario as TOML after one comment line naming the
/// reference of its keys, gain warnings on stderr.
pub(crate) fn show(scenario: &str, set: &[String]) -> Result<ExitCode, Failure> {
    let (_, spec, model) = load_model(scenario, set)?;
    print!("# reference: docs/scenario-format.md\n{}", spec.to_toml());
    for w in gain_warnings(&model.supervisor) {
        eprintln!("warning: {w}");
    }
    Ok(ExitCode::SUCCESS)
}
