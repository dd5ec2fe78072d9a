//! `forcenav plot` and `animate`: the figures and the animation page of a run directory.
//!
//! What it is not: the figures or the page (`forcenav_report`).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use crate::diag::Failure;

/// A run directory read back; a missing or malformed one is a usage error.
fn load(run: &Path) -> Result<forcenav_report::RunData, Failure> {
    forcenav_report::load_run(run).map_err(|e| Failure::usage(e.to_string()))
}

/// `forcenav plot`: the run's figures into `out` (default `<run>/figures`).
pub(crate) fn plot(run: &Path, out: Option<PathBuf>) -> Result<ExitCode, Failure> {
    let data = load(run)?;
    let out = out.unwrap_or_else(|| run.join("figures"));
    std::fs::create_dir_all(&out).map_err(|e| Failure::io(format!("{}: {e}", out.display())))?;
    let files = forcenav_report::plot_run(&data, &out).map_err(Failure::io)?;
    for f in files {
        say_fmt!("wrote {}", f.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// `forcenav animate`: the run's animation page into `out` (default
/// `<run>/animation.html`).
pub(crate) fn animate(run: &Path, out: Option<PathBuf>) -> Result<ExitCode, Failure> {
    let data = load(run)?;
    let out = out.unwrap_or_else(|| run.join("animation.html"));
    let p = forcenav_report::animate_run(&data, &out).map_err(Failure::io)?;
    say_fmt!("wrote {} (open it in a browser)", p.display());
    Ok(ExitCode::SUCCESS)
}
