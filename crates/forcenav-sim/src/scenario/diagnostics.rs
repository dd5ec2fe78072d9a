//! Scenario diagnostics: the error type, "did you mean" suggestions, the value checks every
//! compile step uses, and the TOML span look-ups that let a front end point at a field.
//!
//! What it is not: it validates nothing by itself; the rules are in [`super::compile`].

use std::ops::Range;

use forcenav_control::math::{vec2, Vec2};

/// Errors from reading, overriding or validating a scenario.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// TOML syntax, a wrong type, an unknown or missing key: from the TOML parser.
    #[error("{message}")]
    Parse {
        /// The parser's message.
        message: String,
        /// Byte span in the source, when known.
        span: Option<Range<usize>>,
    },
    /// A value that parses but is not acceptable.
    #[error("`{field}`: {message}")]
    Invalid {
        /// Dotted path of the offending key (e.g. `world.stiffness`).
        field: String,
        /// What was expected.
        message: String,
    },
    /// A `--set` argument that cannot be applied.
    #[error("--set {arg}: {message}")]
    Override {
        /// The argument as given.
        arg: String,
        /// What went wrong.
        message: String,
    },
    /// A name that is neither a built-in scenario nor a readable file.
    #[error("unknown scenario `{name}` (not a built-in name and no such file); `forcenav list` shows the built-ins")]
    Unknown {
        /// The name given.
        name: String,
    },
}

impl ScenarioError {
    pub(crate) fn invalid(field: &str, message: impl Into<String>) -> Self {
        ScenarioError::Invalid {
            field: field.to_string(),
            message: message.into(),
        }
    }
}

/// Levenshtein distance between two short strings.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            cur[j + 1] = (prev[j] + usize::from(ca != *cb))
                .min(prev[j + 1] + 1)
                .min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

/// Appends "did you mean `x`?" to serde's "unknown field `y`, expected one of `a`, `b`"
/// (and "unknown variant") messages when a known name is close.
pub fn with_suggestion(message: &str) -> String {
    let msg = message.trim().to_string();
    let Some(rest) = msg
        .strip_prefix("unknown field `")
        .or_else(|| msg.strip_prefix("unknown variant `"))
    else {
        return msg;
    };
    let Some((bad, expected)) = rest.split_once('`') else {
        return msg;
    };
    let best = expected
        .split('`')
        .skip(1)
        .step_by(2)
        .map(|c| (edit_distance(bad, c), c))
        .min();
    match best {
        Some((d, c)) if d <= 2.max(bad.len() / 3) => format!("{msg}; did you mean `{c}`?"),
        _ => msg,
    }
}

pub(crate) fn v(p: [f64; 2]) -> Vec2 {
    vec2(p[0], p[1])
}

pub(crate) fn finite(field: &str, x: f64) -> Result<(), ScenarioError> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(ScenarioError::invalid(
            field,
            format!("expected a finite number, found {x}"),
        ))
    }
}

pub(crate) fn finite_pair(field: &str, p: &[f64; 2]) -> Result<(), ScenarioError> {
    finite(field, p[0]).and_then(|_| finite(field, p[1]))
}

pub(crate) fn positive(field: &str, x: f64) -> Result<(), ScenarioError> {
    finite(field, x)?;
    if x > 0.0 {
        Ok(())
    } else {
        Err(ScenarioError::invalid(
            field,
            format!("expected a positive number, found {x}"),
        ))
    }
}

pub(crate) fn non_negative(field: &str, x: f64) -> Result<(), ScenarioError> {
    finite(field, x)?;
    if x >= 0.0 {
        Ok(())
    } else {
        Err(ScenarioError::invalid(
            field,
            format!("expected a number ≥ 0, found {x}"),
        ))
    }
}

/// Byte span of the value at dotted `path` (`world.obstacles[1].radius`) in TOML `src`,
/// for pointing at the offending field; falls back to the nearest enclosing key.
pub fn field_span(src: &str, path: &str) -> Option<Range<usize>> {
    use toml::de::{DeTable, DeValue};
    let doc = DeTable::parse(src).ok()?;
    let mut table = doc.get_ref();
    let mut best: Option<Range<usize>> = None;
    let segs: Vec<&str> = path.split('.').collect();
    for (n, seg) in segs.iter().enumerate() {
        let (name, index) = match seg.find('[') {
            Some(i) => (&seg[..i], seg[i + 1..seg.len() - 1].parse::<usize>().ok()),
            None => (*seg, None),
        };
        let (key, val) = table.iter().find(|(k, _)| k.get_ref().as_ref() == name)?;
        best = Some(key.span());
        let mut val = val;
        if let Some(i) = index {
            if let DeValue::Array(a) = val.get_ref() {
                val = a.get(i)?;
                best = Some(val.span());
            }
        }
        if n + 1 == segs.len() {
            return Some(val.span());
        }
        match val.get_ref() {
            DeValue::Table(t) => table = t,
            _ => return best,
        }
    }
    best
}

/// Dotted path of the innermost key whose key or value span contains byte `offset` of TOML
/// `src` (e.g. `sim.horizon`), for naming the field of a parser error.
pub fn key_at(src: &str, offset: usize) -> Option<String> {
    use toml::de::{DeTable, DeValue};
    fn walk(t: &DeTable<'_>, offset: usize, prefix: &str) -> Option<String> {
        for (k, v) in t.iter() {
            let name = if prefix.is_empty() {
                k.get_ref().to_string()
            } else {
                format!("{prefix}.{}", k.get_ref())
            };
            let ks = k.span();
            let vs = v.span();
            let inside = |r: &Range<usize>| r.start <= offset && offset < r.end.max(r.start + 1);
            if inside(&ks) {
                return Some(name);
            }
            if inside(&vs) || (ks.end <= offset && offset < vs.end) {
                return match v.get_ref() {
                    DeValue::Table(t) => walk(t, offset, &name).or(Some(name)),
                    DeValue::Array(a) => {
                        for (i, item) in a.iter().enumerate() {
                            if inside(&item.span()) {
                                let n = format!("{name}[{i}]");
                                if let DeValue::Table(t) = item.get_ref() {
                                    return walk(t, offset, &n).or(Some(n));
                                }
                                return Some(n);
                            }
                        }
                        Some(name)
                    }
                    _ => Some(name),
                };
            }
        }
        // Array-of-tables headers ([[world.obstacles]]) nest their tables under arrays whose
        // spans may not cover the body: search them too.
        for (k, v) in t.iter() {
            let name = if prefix.is_empty() {
                k.get_ref().to_string()
            } else {
                format!("{prefix}.{}", k.get_ref())
            };
            match v.get_ref() {
                DeValue::Table(t) => {
                    if let Some(n) = walk(t, offset, &name) {
                        return Some(n);
                    }
                }
                DeValue::Array(a) => {
                    for (i, item) in a.iter().enumerate() {
                        if let DeValue::Table(t) = item.get_ref() {
                            if let Some(n) = walk(t, offset, &format!("{name}[{i}]")) {
                                return Some(n);
                            }
                        }
                    }
                }
                _ => {}
            }
        }
        None
    }
    let doc = DeTable::parse(src).ok()?;
    walk(doc.get_ref(), offset, "")
}
