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

/// One segment of a key path: a table key, with the array indices that follow it
/// (`members[0]` is `("members", [0])`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct KeySegment {
    /// The table key.
    pub name: String,
    /// Array indices applied in turn to the key's value.
    pub indices: Vec<usize>,
}

/// Parses a key path `a.b[1].c[0][2]` into its segments; `Err` says what is malformed.
pub fn parse_key_path(key: &str) -> Result<Vec<KeySegment>, String> {
    let key = key.trim();
    if key.is_empty() {
        return Err("the key is empty".into());
    }
    let mut out = Vec::new();
    for part in key.split('.') {
        let (name, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if name.is_empty() {
            return Err(format!("`{key}` is not a dotted key path"));
        }
        let mut indices = Vec::new();
        while !rest.is_empty() {
            let Some(close) = rest.find(']') else {
                return Err(format!("`{key}`: `[` without `]`"));
            };
            if !rest.starts_with('[') {
                return Err(format!("`{key}`: unexpected `{rest}`"));
            }
            let idx = rest[1..close]
                .trim()
                .parse::<usize>()
                .map_err(|_| format!("`{key}`: `{}` is not an array index", &rest[1..close]))?;
            indices.push(idx);
            rest = &rest[close + 1..];
        }
        out.push(KeySegment {
            name: name.to_string(),
            indices,
        });
    }
    Ok(out)
}

/// "unknown field `bad`, expected one of `a`, `b`" with "did you mean" when a name is close,
/// the names being the keys of `table`.
fn unknown_in(bad: &str, table: &toml::Table, what: &str) -> String {
    let names: Vec<String> = table.keys().map(|k| format!("`{k}`")).collect();
    if names.is_empty() {
        return format!("{what} `{bad}` does not exist here");
    }
    with_suggestion(&format!(
        "unknown field `{bad}`, expected one of {}",
        names.join(", ")
    ))
}

/// Sets `value` at the key path `key` in `table` (see the module docs for the path syntax).
/// `Err` is a message naming what on the path is wrong.
pub fn set_path(table: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), String> {
    let segs = parse_key_path(key)?;
    let mut cur = table;
    let mut walked = String::new();
    let n = segs.len();
    for (si, seg) in segs.iter().enumerate() {
        if !walked.is_empty() {
            walked.push('.');
        }
        walked.push_str(&seg.name);
        let last = si + 1 == n;
        if seg.indices.is_empty() {
            if last {
                cur.insert(seg.name.clone(), value);
                return Ok(());
            }
            let entry = cur
                .entry(seg.name.clone())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            cur = match entry {
                toml::Value::Table(t) => t,
                _ => return Err(format!("`{walked}` is not a table")),
            };
            continue;
        }
        // An indexed segment: the array must exist.
        if !cur.contains_key(&seg.name) {
            return Err(format!(
                "`{walked}` is not in the scenario: {}",
                unknown_in(&seg.name, cur, "array")
            ));
        }
        let mut v = cur.get_mut(&seg.name).expect("checked above");
        let k = seg.indices.len();
        for (ii, &idx) in seg.indices.iter().enumerate() {
            let toml::Value::Array(a) = v else {
                return Err(format!("`{walked}` is not an array"));
            };
            let len = a.len();
            let Some(elem) = a.get_mut(idx) else {
                return Err(format!(
                    "`{walked}[{idx}]`: index out of range (`{walked}` has {len} element{})",
                    if len == 1 { "" } else { "s" }
                ));
            };
            walked.push_str(&format!("[{idx}]"));
            if last && ii + 1 == k {
                *elem = value;
                return Ok(());
            }
            v = elem;
        }
        cur = match v {
            toml::Value::Table(t) => t,
            _ => return Err(format!("`{walked}` is not a table")),
        };
    }
    unreachable!("the last segment returns")
}

/// Parses a `--set` value: a TOML value, or a bare word taken as a string.
pub fn parse_value(value: &str) -> toml::Value {
    let value = value.trim();
    match toml::from_str::<toml::Table>(&format!("v = {value}")) {
        Ok(mut t) => t.remove("v").expect("the key v was just written"),
        Err(_) => toml::Value::String(value.to_string()),
    }
}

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
        super::preset::fill(&mut t)
            .map_err(|m| <toml::de::Error as serde::de::Error>::custom(m))?;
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
