//! Failures and how they are shown: [`Failure`] (an exit code and a miette report), and the
//! rendering of a scenario error with its TOML source, line, column and span.
//!
//! What it is not: it loads nothing (see `load`) and decides no command's outcome.

use forcenav_sim::output::OutputError;
use forcenav_sim::scenario::source::Source;
use forcenav_sim::scenario::ScenarioError;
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

/// A scenario that `forcenav export` cannot write, with its TOML source and the key's span.
#[derive(Debug, thiserror::Error, Diagnostic)]
#[error("cannot export {file}: `{field}`: {message}")]
#[diagnostic(code(forcenav::export))]
struct ExportDiag {
    file: String,
    field: String,
    message: String,
    #[source_code]
    src: NamedSource<String>,
    #[label("not supported by the export")]
    span: Option<SourceSpan>,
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

/// A scenario error as a usage failure: the message with the field and its line and column,
/// the source with the offending span labelled.
pub(crate) fn scenario_failure(src: &Source, err: ScenarioError) -> Failure {
    let loc = src.locate(&err);
    let line = loc
        .line_col
        .map(|(l, c)| format!(" (line {l}, column {c})"))
        .unwrap_or_default();
    let (message, label, help) = match &err {
        ScenarioError::Parse { .. } => {
            let field = loc
                .field
                .as_ref()
                .map(|k| format!("field `{k}`: "))
                .unwrap_or_default();
            (
                format!("{field}{}{line}", loc.message),
                "here".to_string(),
                None,
            )
        }
        ScenarioError::Invalid { field, .. } => (
            format!("field `{field}`{line}: {}", loc.message),
            format!("`{field}`"),
            None,
        ),
        ScenarioError::Override { .. } => (
            loc.message,
            String::new(),
            Some(
                "--set takes KEY=VALUE with a dotted key, e.g. --set controller.k_d_contact=40"
                    .into(),
            ),
        ),
        ScenarioError::Unknown { .. } => (loc.message, String::new(), None),
    };
    Failure {
        code: 2,
        report: miette::Report::new(SourceDiag {
            file: src.file.clone(),
            message,
            src: NamedSource::new(src.file.clone(), src.text.clone()),
            span: loc
                .span
                .map(|s| SourceSpan::new(s.start.into(), s.end - s.start)),
            label,
            help,
        }),
    }
}

/// A scenario part the export cannot represent (`field`, a dotted key) as a usage failure,
/// the key's span in the scenario's source labelled when the file writes it.
pub(crate) fn export_failure(src: &Source, field: &str, message: &str) -> Failure {
    let span = forcenav_sim::scenario::field_span(&src.text, field);
    Failure {
        code: 2,
        report: miette::Report::new(ExportDiag {
            file: src.file.clone(),
            field: field.to_string(),
            message: message.to_string(),
            src: NamedSource::new(src.file.clone(), src.text.clone()),
            span: span.map(|s| SourceSpan::new(s.start.into(), s.end - s.start)),
        }),
    }
}
