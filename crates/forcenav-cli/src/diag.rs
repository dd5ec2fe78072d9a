//! Failures and how they are shown: [`Failure`] (an exit code and a miette report), and the
//! rendering of a scenario error with its TOML source, line, column and span.
//!
//! What it is not: it loads nothing (see `load`) and decides no command's outcome.

use forcenav_sim::output::OutputError;
use forcenav_sim::scenario::{self, field_span, ScenarioError};
use miette::{Diagnostic, NamedSource, SourceSpan};

/// A scenario error rendered with its TOML source and span.
#[derive(Debug, thiserror::Error, Diagnostic)]
#[error("invalid scenario {file}: {message}")]
#[diagnostic(code(forcenav::scenario))]
struct SourceDiag {
    file: String,
    message: String,
    #[source_code]
    src: NamedSource<String>,
    #[label("{label}")]
    span: Option<SourceSpan>,
    label: String,
    #[help]
    help: Option<String>,
}

/// A failure with its exit code.
pub(crate) struct Failure {
    /// The process exit code: 2 invalid input or usage, 3 I/O or internal error.
    pub(crate) code: u8,
    /// What is printed on stderr.
    pub(crate) report: miette::Report,
}

impl Failure {
    /// Invalid input or usage (exit 2).
    pub(crate) fn usage(msg: impl std::fmt::Display) -> Self {
        Failure {
            code: 2,
            report: miette::miette!("{msg}"),
        }
    }
    /// An I/O or internal error (exit 3).
    pub(crate) fn io(e: impl std::fmt::Display) -> Self {
        Failure {
            code: 3,
            report: miette::miette!("{e}"),
        }
    }
    /// An output error: an existing directory forcenav did not write is a usage error,
    /// anything else I/O.
    pub(crate) fn output(e: OutputError) -> Self {
        match e {
            OutputError::Exists { .. } => Failure::usage(e),
            e => Failure::io(e),
        }
    }
}

/// Where a scenario came from: its file name (or `<built-in name>`) and its text.
pub(crate) struct Source {
    /// The file as given, or `<built-in NAME>`.
    pub(crate) file: String,
    /// The TOML text.
    pub(crate) text: String,
    /// The file's directory, against which its relative paths (`robot.arm.urdf`) are
    /// resolved; `None` for a built-in.
    pub(crate) dir: Option<std::path::PathBuf>,
}

/// A scenario error as a usage failure: the message with the field and its line and column,
/// the source with the offending span labelled.
pub(crate) fn scenario_failure(src: &Source, err: ScenarioError) -> Failure {
    let (message, span, label, help) = match &err {
        ScenarioError::Parse { message, span } => {
            let line = span
                .as_ref()
                .map(|s| line_col(&src.text, s.start))
                .map(|(l, c)| format!(" (line {l}, column {c})"))
                .unwrap_or_default();
            let field = span
                .as_ref()
                .and_then(|s| scenario::key_at(&src.text, s.start))
                .map(|k| format!("field `{k}`: "))
                .unwrap_or_default();
            (
                format!("{field}{}{line}", message.trim()),
                span.clone(),
                "here".to_string(),
                None,
            )
        }
        ScenarioError::Invalid { field, message } => {
            let span = field_span(&src.text, field);
            let line = span
                .as_ref()
                .map(|s| line_col(&src.text, s.start))
                .map(|(l, c)| format!(" (line {l}, column {c})"))
                .unwrap_or_default();
            (
                format!("field `{field}`{line}: {message}"),
                span,
                format!("`{field}`"),
                None,
            )
        }
        ScenarioError::Override { .. } => (
            err.to_string(),
            None,
            String::new(),
            Some(
                "--set takes KEY=VALUE with a dotted key, e.g. --set controller.k_d_contact=40"
                    .into(),
            ),
        ),
        ScenarioError::Unknown { .. } => (err.to_string(), None, String::new(), None),
    };
    Failure {
        code: 2,
        report: miette::Report::new(SourceDiag {
            file: src.file.clone(),
            message,
            src: NamedSource::new(src.file.clone(), src.text.clone()),
            span: span.map(|s| SourceSpan::new(s.start.into(), s.end - s.start)),
            label,
            help,
        }),
    }
}

/// 1-based line and column of byte `offset` in `text`.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rfind('\n').map(|i| offset - i).unwrap_or(offset + 1);
    (line, col)
}

#[cfg(test)]
mod tests {
    use super::line_col;

    #[test]
    fn lines_and_columns() {
        assert_eq!(line_col("ab\ncd", 0), (1, 1));
        assert_eq!(line_col("ab\ncd", 4), (2, 2));
    }
}
