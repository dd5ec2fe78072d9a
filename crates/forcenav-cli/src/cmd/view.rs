//! `forcenav plot` and `animate`: the figures and the animation page of a run directory.
//!
//! What it is not: the figures or the page (`forcenav_report`).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use forcenav_report::AnyRun;

use crate::diag::Failure;

/// A run directory of either dimension read back; a missing or malformed one is a usage
/// error.
fn load(run: &Path) -> Result<forcenav_report::AnyRun, Failure> {
    forcenav_report::load_any_run(run).map_err(|e| Failure::usage(e.to_string()))
}

/// `forcenav plot`: the run's figures into `out` (default `<run>/figures`): a run in space
/// gets the four-panel path (`path3d`) and the time series.
pub(crate) fn plot(run: &Path, out: Option<PathBuf>) -> Result<ExitCode, Failure> {
    let data = load(run)?;
    let out = out.unwrap_or_else(|| run.join("figures"));
    std::fs::create_dir_all(&out).map_err(|e| Failure::io(format!("{}: {e}", out.display())))?;
    let files = match &data {
        AnyRun::Plane(r) => forcenav_report::plot_run(r, &out),
        AnyRun::Space(r) => forcenav_report::plot_run3(r, &out),
    }
    .map_err(Failure::io)?;
    for f in files {
        say_fmt!("wrote {}", f.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// `forcenav animate`: the run's animation page into `out` (default
/// `<run>/animation.html`): for a run in space the 3-D viewer (orbit, zoom, time slider).
pub(crate) fn animate(run: &Path, out: Option<PathBuf>) -> Result<ExitCode, Failure> {
    let data = load(run)?;
    let out = out.unwrap_or_else(|| run.join("animation.html"));
    let p = match &data {
        AnyRun::Plane(r) => forcenav_report::animate_run(r, &out),
        AnyRun::Space(r) => forcenav_report::animate_run3(r, &out),
    }
    .map_err(Failure::io)?;
    say_fmt!("wrote {} (open it in a browser)", p.display());
    Ok(ExitCode::SUCCESS)
}
