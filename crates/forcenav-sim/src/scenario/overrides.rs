//! `--set key=value` overrides applied to a scenario's TOML before it is parsed.
//!
//! What it is not: the values are validated by [`super::compile`] like a file's.

use super::diagnostics::{with_suggestion, ScenarioError};
use super::spec::Spec;

/// Applies `--set key=value` overrides to TOML source `src` and parses the result.
/// Values parse as TOML values; a bare word that is not a TOML value is taken as a string.
pub fn apply_overrides(src: &str, overrides: &[String]) -> Result<Spec, ScenarioError> {
    if overrides.is_empty() {
        return Spec::from_toml(src);
    }
    // Parse the file first so that its own errors keep their spans.
    Spec::from_toml(src)?;
    let mut table: toml::Table = toml::from_str(src).map_err(|e| ScenarioError::Parse {
        message: e.message().to_string(),
        span: e.span(),
    })?;
    for arg in overrides {
        let (key, value) = arg.split_once('=').ok_or_else(|| ScenarioError::Override {
            arg: arg.clone(),
            message: "expected key=value, e.g. controller.k_d_contact=40".into(),
        })?;
        let key = key.trim();
        let value = value.trim();
        let parsed: toml::Value = match toml::from_str::<toml::Table>(&format!("v = {value}")) {
            Ok(mut t) => t.remove("v").expect("the key v was just written"),
            Err(_) => toml::Value::String(value.to_string()),
        };
        let parts: Vec<&str> = key.split('.').collect();
        if parts.iter().any(|p| p.is_empty()) {
            return Err(ScenarioError::Override {
                arg: arg.clone(),
                message: format!("`{key}` is not a dotted key path"),
            });
        }
        let mut cur = &mut table;
        for p in &parts[..parts.len() - 1] {
            let entry = cur
                .entry(p.to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            cur = match entry {
                toml::Value::Table(t) => t,
                _ => {
                    return Err(ScenarioError::Override {
                        arg: arg.clone(),
                        message: format!("`{p}` is not a table"),
                    })
                }
            };
        }
        cur.insert(parts[parts.len() - 1].to_string(), parsed);
    }
    toml::Value::Table(table)
        .try_into::<Spec>()
        .map_err(|e| ScenarioError::Override {
            arg: overrides.join(" "),
            message: with_suggestion(e.message()),
        })
}
