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
                        let n = format!("{name}[{i}]");
                        if let DeValue::Table(t) = item.get_ref() {
                            if let Some(n) = walk(t, offset, &n) {
                                return Some(n);
                            }
                        }
                        // The element's own `[[…]]` header (its span).
                        let s = item.span();
                        if s.start <= offset && offset < s.end.max(s.start + 1) {
                            return Some(n);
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

/// The span of the key a parser error is about, when the parser's `span` only points at an
/// array of tables (`[[world.obstacles]]`: the obstacle shapes are buffered for their `kind`
/// tag, so the toml crate reports the span of the whole array, at its first header, whatever
/// element is wrong). The key is found by name inside the array's elements, nested arrays of
/// inline tables included: the key of "unknown field `k`" (preferring an element whose other
/// keys are all among the expected ones), or the key whose value is the one of
/// "invalid type: string \"x\", …" / "invalid value: …" / "unknown variant `v`". Any other
/// span, or no match, is returned unchanged.
pub fn refine_parse_span(src: &str, message: &str, span: Range<usize>) -> Range<usize> {
    use toml::de::DeTable;
    let Ok(doc) = DeTable::parse(src) else {
        return span;
    };
    let Some(scope) = array_scope(doc.get_ref(), span.start) else {
        return span;
    };
    let mut leaves = Vec::new();
    collect_leaves(scope, &mut leaves);
    let msg = message.trim();
    if let Some(rest) = msg.strip_prefix("unknown field `") {
        let Some((bad, expected)) = rest.split_once('`') else {
            return span;
        };
        let expected: Vec<&str> = expected.split('`').skip(1).step_by(2).collect();
        let fits = |t: &DeTable<'_>| {
            t.iter().all(|(k, _)| {
                let k: &str = k.get_ref();
                k == bad || k == "kind" || expected.contains(&k)
            })
        };
        let hits: Vec<&Leaf<'_, '_>> = leaves.iter().filter(|l| l.key == bad).collect();
        return hits
            .iter()
            .find(|l| fits(l.table))
            .or(hits.first())
            .map(|l| l.key_span.clone())
            .unwrap_or(span);
    }
    let Some(wanted) = unexpected_value(msg) else {
        return span;
    };
    leaves
        .iter()
        .find(|l| wanted.matches(l.value))
        .map(|l| l.key_span.clone())
        .unwrap_or(span)
}

/// A key with its table, for [`refine_parse_span`].
struct Leaf<'a, 'i> {
    key: &'a str,
    key_span: Range<usize>,
    value: &'a toml::de::DeValue<'i>,
    table: &'a toml::de::DeTable<'i>,
}

/// The value serde's "invalid type: …" / "invalid value: …" / "unknown variant `…`" names.
enum Unexpected {
    Str(String),
    Int(i64),
    Float(f64),
    Bool(bool),
}

impl Unexpected {
    fn matches(&self, v: &toml::de::DeValue<'_>) -> bool {
        use toml::de::DeValue;
        match (self, v) {
            (Unexpected::Str(s), DeValue::String(x)) => x.as_ref() == s,
            (Unexpected::Int(i), DeValue::Integer(x)) => {
                i64::from_str_radix(&x.as_str().replace('_', ""), x.radix()).ok() == Some(*i)
            }
            (Unexpected::Float(f), DeValue::Float(x)) => {
                x.as_str().replace('_', "").parse::<f64>().ok() == Some(*f)
            }
            (Unexpected::Bool(b), DeValue::Boolean(x)) => b == x,
            _ => false,
        }
    }
}

/// The value a serde message says was found, if it names one.
fn unexpected_value(msg: &str) -> Option<Unexpected> {
    if let Some(rest) = msg.strip_prefix("unknown variant `") {
        return Some(Unexpected::Str(rest.split_once('`')?.0.to_string()));
    }
    let rest = msg
        .strip_prefix("invalid type: ")
        .or_else(|| msg.strip_prefix("invalid value: "))?;
    let found = rest.rsplit_once(", expected")?.0;
    if let Some(s) = found.strip_prefix("string ") {
        // serde writes the string with Rust's `{:?}`: undo the common escapes.
        let s = s.strip_prefix('"')?.strip_suffix('"')?;
        return Some(Unexpected::Str(
            s.replace("\\\"", "\"").replace("\\\\", "\\"),
        ));
    }
    let tick = |p: &str| found.strip_prefix(p)?.strip_prefix('`')?.strip_suffix('`');
    if let Some(i) = tick("integer ") {
        return i.parse().ok().map(Unexpected::Int);
    }
    if let Some(f) = tick("floating point ") {
        return f.parse().ok().map(Unexpected::Float);
    }
    if let Some(b) = tick("boolean ") {
        return b.parse().ok().map(Unexpected::Bool);
    }
    None
}

/// The innermost array of tables whose span, or one of whose elements' spans, contains
/// `offset`.
fn array_scope<'a, 'i>(
    t: &'a toml::de::DeTable<'i>,
    offset: usize,
) -> Option<&'a toml::de::DeArray<'i>> {
    use toml::de::DeValue;
    let inside = |r: &Range<usize>| r.start <= offset && offset < r.end.max(r.start + 1);
    for (_, v) in t.iter() {
        match v.get_ref() {
            DeValue::Table(t) => {
                if let Some(a) = array_scope(t, offset) {
                    return Some(a);
                }
            }
            DeValue::Array(a) => {
                let tables = a.iter().all(|i| matches!(i.get_ref(), DeValue::Table(_)));
                let hit = inside(&v.span()) || a.iter().any(|i| inside(&i.span()));
                for item in a.iter() {
                    if let DeValue::Table(t) = item.get_ref() {
                        if let Some(inner) = array_scope(t, offset) {
                            return Some(inner);
                        }
                    }
                }
                if tables && hit && !a.is_empty() {
                    return Some(a);
                }
            }
            _ => {}
        }
    }
    None
}

/// Every key of the tables in `a` (and of the tables nested in them, arrays of inline tables
/// included), in source order.
fn collect_leaves<'a, 'i>(a: &'a toml::de::DeArray<'i>, out: &mut Vec<Leaf<'a, 'i>>) {
    use toml::de::{DeTable, DeValue};
    fn table<'a, 'i>(t: &'a DeTable<'i>, out: &mut Vec<Leaf<'a, 'i>>) {
        for (k, v) in t.iter() {
            out.push(Leaf {
                key: k.get_ref(),
                key_span: k.span(),
                value: v.get_ref(),
                table: t,
            });
            match v.get_ref() {
                DeValue::Table(t) => table(t, out),
                DeValue::Array(a) => collect_leaves(a, out),
                _ => {}
            }
        }
    }
    for item in a.iter() {
        if let DeValue::Table(t) = item.get_ref() {
            table(t, out);
        }
    }
}

/// The span of the element that a "missing field `k`" error is about, when the parser's
/// `span` points elsewhere (inside `[[world.obstacles]]` the toml crate reports the whole
/// array, at its first header). `element_error(array, element)` deserializes one element of
/// the array at dotted `array` (indices left out: `world.obstacles`,
/// `world.obstacles.members`) as its type and returns its error message, `None` when it parses
/// or the array is not one it knows. The first element, in source order, that fails with this
/// message is the one (the parser stops at the first error); when one of its own arrays of
/// tables holds a failing element (a group's `members`), that inner one. The span returned is
/// the element's: its own `[[…]]` header, or the inline table's braces. Any other message, or
/// no match, returns `span` unchanged.
pub fn refine_missing_span(
    src: &str,
    message: &str,
    span: Range<usize>,
    element_error: &dyn Fn(&str, &toml::Spanned<toml::de::DeValue<'_>>) -> Option<String>,
) -> Range<usize> {
    let msg = message.trim();
    if !msg.starts_with("missing field `") {
        return span;
    }
    let Ok(doc) = toml::de::DeTable::parse(src) else {
        return span;
    };
    missing_in(doc.get_ref(), "", msg, element_error).unwrap_or(span)
}

/// The span of the first element of an array of tables under `t` (at dotted `prefix`) that
/// fails with `msg`, for [`refine_missing_span`].
fn missing_in(
    t: &toml::de::DeTable<'_>,
    prefix: &str,
    msg: &str,
    element_error: &dyn Fn(&str, &toml::Spanned<toml::de::DeValue<'_>>) -> Option<String>,
) -> Option<Range<usize>> {
    use toml::de::DeValue;
    for (k, v) in t.iter() {
        let path = if prefix.is_empty() {
            k.get_ref().to_string()
        } else {
            format!("{prefix}.{}", k.get_ref())
        };
        match v.get_ref() {
            DeValue::Table(inner) => {
                if let Some(s) = missing_in(inner, &path, msg, element_error) {
                    return Some(s);
                }
            }
            DeValue::Array(a) => {
                for item in a.iter() {
                    if element_error(&path, item).as_deref().map(str::trim) != Some(msg) {
                        continue;
                    }
                    if let DeValue::Table(inner) = item.get_ref() {
                        if let Some(s) = missing_in(inner, &path, msg, element_error) {
                            return Some(s);
                        }
                    }
                    return Some(item.span());
                }
            }
            _ => {}
        }
    }
    None
}
