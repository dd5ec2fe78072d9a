//! Where a scenario comes from, and where in it an error lies: the one loader the command
//! line and the Python package share.
//!
//! A scenario argument is a built-in name (looked up first) or a path to a TOML file, whose
//! relative paths (`robot.arm.urdf`) resolve next to it. [`Source::load`] applies `--set`
//! overrides and compiles the model; [`Source::locate`] turns a [`ScenarioError`] into the
//! field, byte span, line and column both front ends print (the CLI with miette and the
//! source excerpt, Python as a typed exception's attributes).
//!
//! What it is not: it renders nothing and runs nothing.

use std::ops::Range;
use std::path::{Path, PathBuf};

use super::{apply_overrides, builtin, field_span, key_at, Model, ScenarioError, Spec};

/// A scenario's text and where it came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Source {
    /// The path as given, `<built-in NAME>`, or another label the caller chose (`<dict>`).
    pub file: String,
    /// The TOML text.
    pub text: String,
    /// The directory its relative paths resolve against (files only).
    pub dir: Option<PathBuf>,
}

/// Why a scenario argument names no scenario.
#[derive(Debug, thiserror::Error)]
pub enum OpenError {
    /// Neither a built-in name nor an existing file.
    #[error(transparent)]
    Unknown(ScenarioError),
    /// The file exists but cannot be read.
    #[error("cannot read {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
}

/// Where in a [`Source`] a [`ScenarioError`] lies, as both front ends report it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Location {
    /// The dotted key the error is about (`world.stiffness`), when known.
    pub field: Option<String>,
    /// Its byte span in the text, when known.
    pub span: Option<Range<usize>>,
    /// 1-based line and column of the span's start.
    pub line_col: Option<(usize, usize)>,
    /// What is wrong, without the field's name.
    pub message: String,
}

impl Source {
    /// The built-in scenario `name`, if there is one.
    pub fn builtin(name: &str) -> Option<Source> {
        builtin(name).map(|text| Source {
            file: format!("<built-in {name}>"),
            text: text.to_string(),
            dir: None,
        })
    }

    /// The built-in scenario `name`, else the file at path `name`.
    pub fn open(name: &str) -> Result<Source, OpenError> {
        if let Some(s) = Source::builtin(name) {
            return Ok(s);
        }
        let p = Path::new(name);
        if !p.exists() {
            return Err(OpenError::Unknown(ScenarioError::Unknown {
                name: name.to_string(),
            }));
        }
        let text = std::fs::read_to_string(p).map_err(|source| OpenError::Read {
            path: p.to_path_buf(),
            source,
        })?;
        let dir = match p.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        Ok(Source {
            file: p.display().to_string(),
            text,
            dir: Some(dir),
        })
    }

    /// The scenario with the `--set` overrides `set` applied, and its compiled model.
    pub fn load(&self, set: &[String]) -> Result<(Spec, Model), ScenarioError> {
        let spec = apply_overrides(&self.text, set)?;
        let model = spec.compile_in(self.dir.as_deref())?;
        Ok((spec, model))
    }

    /// Where `err` lies in this source: for a parse error the key at its span, for an invalid
    /// value the key's span in the text, for an override the key it set.
    pub fn locate(&self, err: &ScenarioError) -> Location {
        let (field, span, message) = match err {
            ScenarioError::Parse { message, span } => (
                span.as_ref().and_then(|s| key_at(&self.text, s.start)),
                span.clone(),
                message.trim().to_string(),
            ),
            ScenarioError::Invalid { field, message } => (
                Some(field.clone()),
                field_span(&self.text, field),
                message.clone(),
            ),
            ScenarioError::Override { arg, .. } => (
                arg.split('=').next().map(|k| k.trim().to_string()),
                None,
                err.to_string(),
            ),
            ScenarioError::Unknown { .. } => (None, None, err.to_string()),
        };
        let line_col = span.as_ref().map(|s| line_col(&self.text, s.start));
        Location {
            field,
            span,
            line_col,
            message,
        }
    }
}

/// 1-based line and column (in bytes) of byte `offset` in `text`.
///
/// ```
/// use forcenav_sim::scenario::source::line_col;
/// assert_eq!(line_col("ab\ncd", 0), (1, 1));
/// assert_eq!(line_col("ab\ncd", 4), (2, 2));
/// ```
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rfind('\n').map(|i| offset - i).unwrap_or(offset + 1);
    (line, col)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_invalid_value_is_located_at_its_key() {
        let src = Source::builtin("fig05-disk-pi").unwrap();
        let err = src
            .load(&["world.stiffness=-1".to_string()])
            .expect_err("a negative stiffness is refused");
        let loc = src.locate(&err);
        assert_eq!(loc.field.as_deref(), Some("world.stiffness"));
        let (line, _) = loc.line_col.expect("the key is in the file");
        let line_text = src.text.lines().nth(line - 1).unwrap();
        assert!(
            line_text.trim_start().starts_with("stiffness"),
            "{line_text}"
        );
    }

    #[test]
    fn an_unknown_name_is_neither_built_in_nor_a_file() {
        match Source::open("no-such-scenario-anywhere") {
            Err(OpenError::Unknown(ScenarioError::Unknown { name })) => {
                assert_eq!(name, "no-such-scenario-anywhere")
            }
            other => panic!("{other:?}"),
        }
    }
}
