//! `forcenav sweep` and `forcenav sweep-merge`: a sweep file run on a rayon pool (or one
//! `--shard I/N` of it) with a progress bar and ETA on a terminal, resumed with `--resume`,
//! and the heat maps of a finished two-key grid; shards merged back into one directory.
//!
//! What it is not: the sweep itself (`forcenav_lab::sweep`) or the figures
//! (`forcenav_report::fig_sweep_heatmaps`). Signals are handled in `main.rs`, which asks
//! `forcenav_lab::sweep::interrupt_note` how many runs finished.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use forcenav_lab::sweep::merge::ranges;
use forcenav_lab::sweep::{self, Build, ExecOptions, Plan, Shard, SweepError};
use forcenav_sim::scenario::source::line_col;
use miette::{Diagnostic, NamedSource, SourceSpan};

use crate::diag::Failure;

/// This program's build, as stored with every sweep.
pub(crate) fn build() -> Build {
    Build {
        version: env!("CARGO_PKG_VERSION").to_string(),
        commit: env!("FORCENAV_GIT_COMMIT").to_string(),
    }
}

/// A sweep file error rendered with the file's text and span.
#[derive(Debug, thiserror::Error, Diagnostic)]
#[error("invalid sweep file {file}: {message}")]
#[diagnostic(code(forcenav::sweep))]
struct SweepDiag {
    file: String,
    message: String,
    #[source_code]
    src: NamedSource<String>,
    #[label("here")]
    span: Option<SourceSpan>,
    #[help]
    help: Option<String>,
}

/// A sweep error as a failure: errors in the sweep file (or a point's scenario) with the
/// file's line, column and span, exit 2; I/O errors exit 3.
fn failure(e: SweepError) -> Failure {
    let code = if e.is_usage() { 2 } else { 3 };
    let (file, message, span, help) = match &e {
        SweepError::Parse {
            file,
            message,
            span,
        } => (file, message.clone(), span.clone(), None),
        SweepError::Invalid {
            file,
            key,
            message,
            span,
        } => (file, format!("`{key}`: {message}"), span.clone(), None),
        SweepError::Scenario {
            file,
            context,
            source,
            span,
        } => (
            file,
            format!("{context}: {source}"),
            span.clone(),
            Some(
                "`forcenav validate` and `forcenav show --set KEY=VALUE` check one scenario"
                    .to_string(),
            ),
        ),
        _ => {
            return Failure {
                code,
                report: miette::miette!("{e}"),
            }
        }
    };
    let text = std::fs::read_to_string(file).unwrap_or_default();
    let at = span
        .as_ref()
        .filter(|s| s.end <= text.len())
        .map(|s| {
            let (l, c) = line_col(&text, s.start);
            format!(" (line {l}, column {c})")
        })
        .unwrap_or_default();
    Failure {
        code,
        report: miette::Report::new(SweepDiag {
            file: file.display().to_string(),
            message: format!("{message}{at}"),
            src: NamedSource::new(file.display().to_string(), text.clone()),
            span: span
                .filter(|s| s.end <= text.len())
                .map(|s| SourceSpan::new(s.start.into(), s.end - s.start)),
            help,
        }),
    }
}

/// Writes the heat maps of the two-key sweep in `out` (from its summary.json) into a
/// temporary directory and moves them into `out`; returns the files.
fn write_heatmaps(
    out: &Path,
    title: &str,
    overlay: &[(String, Vec<(f64, f64)>)],
) -> Result<Vec<PathBuf>, Failure> {
    let s = forcenav_report::load_sweep_summary(out).map_err(Failure::io)?;
    if s.keys.len() != 2 {
        return Ok(Vec::new());
    }
    let tmp = out.join(format!(".figures.tmp-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).map_err(Failure::io)?;
    let drawn = forcenav_report::fig_sweep_heatmaps(&s, &tmp, title, overlay);
    let mut files = Vec::new();
    let result = drawn.map_err(Failure::io).and_then(|fs| {
        for f in fs {
            let name = f.file_name().expect("a figure file has a name").to_owned();
            let dest = out.join(&name);
            std::fs::rename(&f, &dest).map_err(Failure::io)?;
            files.push(dest);
        }
        Ok(())
    });
    let _ = std::fs::remove_dir_all(&tmp);
    result.map(|_| files)
}

/// `forcenav sweep`: exit 0 when the sweep (or shard) is complete.
pub(crate) fn sweep(
    file: &Path,
    out: Option<PathBuf>,
    threads: Option<usize>,
    shard: Option<String>,
    resume: bool,
    keep_runs: bool,
    every: u64,
) -> Result<ExitCode, Failure> {
    if every == 0 {
        return Err(Failure::usage("--every must be at least 1"));
    }
    if threads == Some(0) {
        return Err(Failure::usage("--threads must be at least 1"));
    }
    let shard = shard
        .map(|s| Shard::parse(&s))
        .transpose()
        .map_err(failure)?;
    let threads = threads.unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    });
    let plan = Plan::load(file).map_err(failure)?;
    let stem = file
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "sweep".into());
    let out = out.unwrap_or_else(|| PathBuf::from("runs").join(&stem));
    let slice = plan.indices(shard).len() as u64;
    let bar = indicatif::ProgressBar::with_draw_target(
        Some(slice),
        indicatif::ProgressDrawTarget::stderr(),
    );
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{bar:30} {pos}/{len} runs  {elapsed} elapsed, ETA {eta}",
    ) {
        bar.set_style(style);
    }
    let progress = |done: u64, _: u64| bar.set_position(done);
    let t0 = std::time::Instant::now();
    let opts = ExecOptions {
        threads,
        shard,
        resume,
        keep_runs: keep_runs.then_some(every),
    };
    let report = sweep::execute(&plan, &out, &opts, &build(), &progress);
    bar.finish_and_clear();
    let report = report.map_err(failure)?;
    let wall = t0.elapsed().as_secs_f64();
    if report.dropped_torn_line {
        eprintln!("resume: dropped the torn last line of runs.csv (a run cut off mid-write)");
    }
    let terms: Vec<String> = report
        .terminations
        .iter()
        .map(|(t, n)| format!("{t} {n}"))
        .collect();
    say_fmt!(
        "sweep {}{}: {} runs ({} run now on {} thread{}, {} already done) in {:.2} s | {}",
        plan.parsed.path.display(),
        shard.map(|s| format!(" shard {s}")).unwrap_or_default(),
        report.slice,
        report.ran,
        threads,
        if threads == 1 { "" } else { "s" },
        report.done_before,
        wall,
        terms.join(", ")
    );
    if report.summary_written {
        let s = forcenav_report::load_sweep_summary(&out).map_err(Failure::io)?;
        let o = &s.overall;
        say_fmt!(
            "success rate {:.3} (95 % Wilson interval {:.3}–{:.3}) over {} runs",
            o.success_rate,
            o.success_wilson95[0],
            o.success_wilson95[1],
            o.runs
        );
        for f in write_heatmaps(&out, &stem, &forcenav_report::gain_boundary(&plan))? {
            say_fmt!("wrote {}", f.display());
        }
    }
    say_fmt!("wrote {}", out.display());
    Ok(ExitCode::SUCCESS)
}

/// `forcenav sweep-merge`: exit 0 when every index is present, 1 when some are missing.
pub(crate) fn merge(out: &Path, dirs: &[PathBuf]) -> Result<ExitCode, Failure> {
    let r = sweep::merge(out, dirs).map_err(failure)?;
    let terms: Vec<String> = r
        .terminations
        .iter()
        .map(|(t, n)| format!("{t} {n}"))
        .collect();
    say_fmt!(
        "merged {} of {} runs from {} director{} into {} | {}",
        r.runs,
        r.total,
        dirs.len(),
        if dirs.len() == 1 { "y" } else { "ies" },
        out.display(),
        terms.join(", ")
    );
    if !r.missing.is_empty() {
        eprintln!(
            "missing {} run{}: {} (run them with `forcenav sweep … --resume` on the shard that lacks them); no summary.json written",
            r.missing.len(),
            if r.missing.len() == 1 { "" } else { "s" },
            ranges(&r.missing)
        );
        return Ok(ExitCode::from(1));
    }
    let stem = out
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "sweep".into());
    for f in write_heatmaps(out, &stem, &[])? {
        say_fmt!("wrote {}", f.display());
    }
    Ok(ExitCode::SUCCESS)
}
