//! Key paths into a scenario's TOML table: `controller.k_f`, `world.obstacles[1].radius`,
//! `world.obstacles[1].members[0].a` — parsing them, setting a value at one, and parsing a
//! `--set` value.
//!
//! What it is for: the one implementation of the path syntax that `--set`
//! ([`super::overrides`]), sweep files and the presets ([`super::preset`]) share. A missing
//! table on the path is created; an array element must exist; a misspelt key gets "did you
//! mean" from the keys present at that level.
//!
//! What it is not: it knows nothing of the scenario schema ([`super::spec`]); the values it
//! sets are validated when the table is parsed and compiled.

use super::diagnostics::with_suggestion;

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
