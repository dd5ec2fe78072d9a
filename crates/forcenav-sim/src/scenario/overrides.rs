//! `--set key=value` overrides applied to a scenario's TOML before it is parsed, and the same
//! for typed values ([`apply_values`], what a sweep file's `[set]` and `[grid]` use).
//!
//! A key is a dotted path whose segments may index arrays: `controller.k_f`,
//! `world.obstacles[1].radius`, `world.obstacles[1].members[0].a`. A missing table on the
//! path is created (so `--set sensor.noise_sigma=1e-3` works on a file without `[sensor]`);
//! an array element must exist. A misspelt key gets "did you mean" from the parser (unknown
//! fields) or from the keys present at that level (a path through an array that is not
//! there).
//!
//! What it is not: the values are validated by [`super::compile`] like a file's.

use super::diagnostics::{with_suggestion, ScenarioError};
use super::spec::Spec;

pub use super::keypath::{parse_key_path, parse_value, set_path, KeySegment};

/// Applies `--set key=value` overrides to TOML source `src` and parses the result.
/// Values parse as TOML values; a bare word that is not a TOML value is taken as a string.
pub fn apply_overrides(src: &str, overrides: &[String]) -> Result<Spec, ScenarioError> {
    if overrides.is_empty() {
        return Spec::from_toml(src);
    }
    let mut values = Vec::with_capacity(overrides.len());
    for arg in overrides {
        let (key, value) = arg.split_once('=').ok_or_else(|| ScenarioError::Override {
            arg: arg.clone(),
            message: "expected key=value, e.g. controller.k_d_contact=40".into(),
        })?;
        values.push((key.trim().to_string(), parse_value(value)));
    }
    apply_values(src, &values).map_err(|e| match e {
        ScenarioError::Override { arg, message } => ScenarioError::Override {
            // Name the argument as the user wrote it.
            arg: overrides
                .iter()
                .find(|o| o.split_once('=').map(|(k, _)| k.trim()) == Some(arg.as_str()))
                .cloned()
                .unwrap_or(arg),
            message,
        },
        e => e,
    })
}

/// Applies typed overrides `(key, value)` to TOML source `src` and parses the result. A
/// key that cannot be set, or whose value the scenario schema rejects, is an
/// [`ScenarioError::Override`] naming that key (`arg` is the key alone).
pub fn apply_values(src: &str, values: &[(String, toml::Value)]) -> Result<Spec, ScenarioError> {
    // Parse the file first so that its own errors keep their spans.
    let base = Spec::from_toml(src)?;
    if values.is_empty() {
        return Ok(base);
    }
    let mut table: toml::Table = toml::from_str(src).map_err(|e| ScenarioError::Parse {
        message: e.message().to_string(),
        span: e.span(),
    })?;
    for (key, value) in values {
        set_path(&mut table, key, value.clone()).map_err(|message| ScenarioError::Override {
            arg: key.clone(),
            message,
        })?;
    }
    // A preset (`controller.preset`, possibly set here) fills what the file and the
    // overrides leave unset, after every override is in.
    let parse = |mut t: toml::Table| {
        super::preset::fill(&mut t).map_err(<toml::de::Error as serde::de::Error>::custom)?;
        toml::Value::Table(t).try_into::<Spec>()
    };
    match parse(table) {
        Ok(spec) => Ok(spec),
        Err(e) => {
            // Find the key to blame: the first whose override alone breaks the file.
            let culprit = values.iter().find(|(k, v)| {
                let mut t: toml::Table = toml::from_str(src).expect("parsed above");
                set_path(&mut t, k, v.clone()).is_ok() && parse(t).is_err()
            });
            Err(ScenarioError::Override {
                arg: culprit.map(|(k, _)| k.clone()).unwrap_or_else(|| {
                    values
                        .iter()
                        .map(|(k, _)| k.as_str())
                        .collect::<Vec<_>>()
                        .join(" ")
                }),
                message: with_suggestion(e.message()),
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::builtin;
    use crate::scenario::ObstacleSpec;

    #[test]
    fn key_paths_parse_with_indices() {
        let p = parse_key_path("world.obstacles[1].members[0].a").unwrap();
        assert_eq!(p.len(), 4);
        assert_eq!(p[1].name, "obstacles");
        assert_eq!(p[1].indices, vec![1]);
        assert_eq!(p[2].indices, vec![0]);
        assert!(parse_key_path("world..x").is_err());
        assert!(parse_key_path("world.obstacles[x].radius").is_err());
        assert!(parse_key_path("world.obstacles[1.radius").is_err());
    }

    #[test]
    fn array_elements_are_reached() {
        let src = builtin("fig05-disk-pi").unwrap();
        let spec = apply_overrides(
            src,
            &[
                "world.obstacles[0].radius=0.05".into(),
                "world.obstacles[1].members[0].a=[0.3, 0.5]".into(),
            ],
        )
        .unwrap();
        match &spec.world.obstacles[0] {
            ObstacleSpec::Disk { radius, .. } => assert_eq!(*radius, 0.05),
            o => panic!("{o:?}"),
        }
        match &spec.world.obstacles[1] {
            ObstacleSpec::Group { members, .. } => match &members[0] {
                ObstacleSpec::Capsule { a, .. } => assert_eq!(*a, [0.3, 0.5]),
                m => panic!("{m:?}"),
            },
            o => panic!("{o:?}"),
        }
    }

    #[test]
    fn out_of_range_index_and_typos_are_named() {
        let src = builtin("fig05-disk-pi").unwrap();
        let e = apply_overrides(src, &["world.obstacles[5].radius=0.05".into()]).unwrap_err();
        let m = e.to_string();
        assert!(
            m.contains("world.obstacles[5]") && m.contains("2 elements"),
            "{m}"
        );
        let e = apply_overrides(src, &["world.obstacles[0].radus=0.05".into()]).unwrap_err();
        let m = e.to_string();
        assert!(m.contains("did you mean `radius`"), "{m}");
        assert!(m.contains("world.obstacles[0].radus=0.05"), "{m}");
        let e = apply_overrides(src, &["world.obstacle[0].radius=0.05".into()]).unwrap_err();
        let m = e.to_string();
        assert!(m.contains("did you mean `obstacles`"), "{m}");
    }
}
