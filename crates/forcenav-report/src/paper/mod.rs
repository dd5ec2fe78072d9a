//! The Section 6 report that `forcenav paper` writes: every model run to its full horizon,
//! the figures re-creating the paper's, Tables 1–3 regenerated from the runs, the stability
//! monitor's verdicts and a paragraph per figure written from the measured numbers.
//!
//! Output of [`write_report`] in its directory: `report.md` (images linked), `index.html`
//! (the same markdown converted by pulldown-cmark, figures inline as SVG),
//! `figures/*.svg|png` (a run in space: `figures/<name>/path3d` and the time series),
//! `animations/*.html` (a run in space: its 3-D viewer), `sweeps/gain-map/` (the gain-map sweep's
//! sweep.json, runs.csv and summary.json), `bench-nav/` (the benchmark's table.csv, table.md,
//! runs.csv, worlds.csv and failures/), `presets/default/<name>/` (the preset page's runs
//! under the new default, compacted as `runs/`) and `runs/<name>/` with each run's files
//! (written by `forcenav_sim::output::run_to_dir`, every [`REPORT_EVERY`]-th row; once the
//! figures are drawn, trajectory.csv is compacted to every [`COMPACT_STRIDE`]-th of those
//! rows and every row next to a mode switch, and stability.json is gzipped, so that the
//! report stays under 50 MB).
//!
//! The modules: `overview` (all runs, verdicts, known maps), `mobile` (Sec. 6.1.1, 6.1.3,
//! 6.1.4), `noise` (6.1.2), `stiffness` (the sweep), `arm` (6.2, Table 3, ablations),
//! `gain_map` (the K_I × K_F sweep of the literal law and its heat maps), `bench_nav` (every
//! controller on the canonical and 30 random worlds: table, figure, failures), `presets`
//! (fig05, fig09, fig11, trap-pi and fig12 under the new default beside paper-robust),
//! `space` (the runs in space: "In three dimensions") — one function per section, each
//! returning a `Section` — and `tables` (the table type and
//! the tables several sections share), `words` (counts with their nouns), `compact` (the
//! run directories made small), `markdown` (sections to report.md), `html` (report.md to
//! index.html).
//!
//! What it is not: it does not choose the models (the CLI compiles the built-ins and
//! [`ARM_ABLATIONS`]) nor write atomically (the CLI runs [`write_report`] inside
//! `forcenav_sim::output::write_dir_atomically`).

use std::path::{Path, PathBuf};

use forcenav_lab::sweep::Build;
use forcenav_sim::output::{run_summary_to_dir, OutputError};
use forcenav_sim::record::Summary;
use forcenav_sim::Model;

use crate::{ReportError, RunData};

mod arm;
mod bench_nav;
mod compact;
mod gain_map;
mod html;
mod markdown;
mod mobile;
mod noise;
mod overview;
pub mod presets;
mod space;
mod stiffness;
mod tables;
mod words;

pub use compact::COMPACT_STRIDE;
use tables::Table;
pub use words::{count, counted, noun};

/// Rows each report run logs and its figures are drawn from: every 10th control sample
/// (10 ms) plus every switch row; `forcenav run` writes every row by default. Once the
/// figures are drawn, trajectory.csv is compacted to every [`COMPACT_STRIDE`]-th of these
/// rows plus every switch row and its neighbours (`compact`).
pub const REPORT_EVERY: u64 = 10;

/// Variants of fig12 that the report runs beside the built-ins: (run name, `--set`).
///
/// ```
/// assert_eq!(forcenav_report::paper::ARM_ABLATIONS[0].1, "robot.arm.k_o=0");
/// ```
pub const ARM_ABLATIONS: [(&str, &str); 2] = [
    ("fig12-ablation-k_o-0", "robot.arm.k_o=0"),
    (
        "fig12-ablation-curvature-none",
        "controller.curvature=\"none\"",
    ),
];

/// What [`write_report`] did: the runs' summaries and the gain-map sweep's size and time.
#[derive(Clone, Debug)]
pub struct Written {
    /// The summaries, in the order of the models.
    pub summaries: Vec<Summary>,
    /// Runs of the gain-map sweep (`sweeps/gain-map/`).
    pub gain_map_runs: u64,
    /// Wall time of the gain-map sweep: compiling its points and running them (s).
    pub gain_map_wall_s: f64,
    /// Runs of the benchmark (`bench-nav/`: every controller on the canonical worlds and
    /// 30 random worlds of seed 1).
    pub bench_nav_runs: u64,
    /// Its wall time: generating the worlds and running them (s).
    pub bench_nav_wall_s: f64,
    /// Runs of the presets page (`presets/default/`: [`presets::WORLDS`] under the new
    /// default).
    pub presets_runs: u64,
    /// Their wall time: running, reading back, drawing and compacting them (s).
    pub presets_wall_s: f64,
}

/// One section of the report: a heading, generated prose, tables and figures.
struct Section {
    title: String,
    text: Vec<String>,
    tables: Vec<Table>,
    /// (figure base name under figures/, caption).
    figures: Vec<(String, String)>,
}

/// What the sections are written from: the summaries, the runs read back, where figures go.
struct Ctx<'a> {
    summaries: &'a [Summary],
    runs: &'a [(String, RunData)],
    figs: PathBuf,
}

impl Ctx<'_> {
    /// The run `name`, read back.
    fn get(&self, name: &str) -> Option<&RunData> {
        self.runs.iter().find(|(n, _)| n == name).map(|(_, r)| r)
    }
    /// The summary of run `name`.
    fn sum(&self, name: &str) -> Option<&Summary> {
        self.summaries.iter().find(|s| s.scenario == name)
    }
    /// The summaries of the runs whose names start with `prefix`, in run order.
    fn with_prefix(&self, prefix: &str) -> Vec<&Summary> {
        self.summaries
            .iter()
            .filter(|s| s.scenario.starts_with(prefix))
            .collect()
    }
}

/// The base name of a per-run figure: `name/kind`.
fn fig(name: &str, kind: &str) -> String {
    format!("{name}/{kind}")
}

/// An I/O error on `path` as the output error.
fn io(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// A figure error as the output error.
fn rep_err(e: ReportError) -> OutputError {
    OutputError::Io {
        path: PathBuf::from("figures"),
        source: std::io::Error::other(e.to_string()),
    }
}

/// "a of n episodes ended by the guard G_c (33b), each with φ(x_e) < φ(x_h) and
/// −∇φ(x_e)ᵀη < 0" (or that some guard exit does not meet (33b)), then the episodes that
/// ended otherwise.
fn guard_sentence<const D: usize>(r: &RunData<D>) -> String {
    let n = r.events.len();
    let guard = r.events.iter().filter(|e| e.exit_cause.is_guard()).count();
    let ok = r
        .events
        .iter()
        .filter(|e| e.exit_cause.is_guard())
        .all(|e| {
            e.phi_exit.is_some_and(|p| p < e.phi_hit)
                && e.neg_grad_dot_eta_exit.is_some_and(|g| g < 0.0)
        });
    let other: Vec<String> = r
        .events
        .iter()
        .filter(|e| !e.exit_cause.is_guard())
        .map(|e| format!("episode {} ended `{}`", e.episode, e.exit_cause))
        .collect();
    format!(
        "{guard} of {} ended by the guard G_c (33b){}{}.",
        counted(n, "episode"),
        if ok {
            ", each with φ(x_e) < φ(x_h) and −∇φ(x_e)ᵀη < 0"
        } else {
            "; SOME GUARD EXIT DOES NOT MEET (33b)"
        },
        if other.is_empty() {
            String::new()
        } else {
            format!("; {}", other.join(", "))
        }
    )
}

/// Runs every model (full horizons) into `tmp/runs`, the gain-map sweep into
/// `tmp/sweeps/gain-map` (stamped with `build`, as `forcenav sweep` stamps its sweeps),
/// the benchmark into `tmp/bench-nav`, [`presets::WORLDS`] under the new default into
/// `tmp/presets/default`, draws the figures into `tmp/figures`, the animations of fig05 and
/// fig12 and the 3-D viewer of every model in space into `tmp/animations`, and writes
/// report.md and index.html. Returns the summaries, in the order of `models`, and the
/// sweep's size and wall time.
///
/// The models in space ([`Model::dim`] 3) are run beside the planar ones and written up in
/// their own sections, "In three dimensions", after the planar report, which they leave as
/// it is (its tables, verdicts and figures are the planar runs').
///
/// A progress bar is drawn on stderr when it is a terminal. Errors: a run, the sweep or a
/// file that cannot be written ([`OutputError::Io`]; figure errors are reported with the
/// path `figures`, sweep errors with the sweep's directory).
pub fn write_report(models: &[Model], build: &Build, tmp: &Path) -> Result<Written, OutputError> {
    let summaries = run_models(models, tmp)?;
    let gain_map = gain_map::run(tmp, build, rayon::current_num_threads())?;
    let bench = bench_nav::run(tmp)?;
    let presets = presets::run(models, tmp)?;
    let figs = tmp.join("figures");
    std::fs::create_dir_all(&figs).map_err(io(&figs))?;
    let (plane, space_runs) = read_and_plot(models, &summaries, tmp, &figs)?;
    let planar: Vec<Summary> = summaries
        .iter()
        .zip(models)
        .filter(|(_, m)| m.dim() != 3)
        .map(|(s, _)| s.clone())
        .collect();

    let cx = Ctx {
        summaries: &planar,
        runs: &plane,
        figs,
    };
    let mut sections = vec![overview::all_runs(&cx)];
    sections.extend(mobile::navigation(&cx));
    sections.extend(noise::noise(&cx)?);
    sections.extend(mobile::maze(&cx));
    sections.extend(mobile::singularity(&cx));
    sections.extend(stiffness::stiffness(&cx)?);
    sections.extend(arm::arm(&cx)?);
    sections.extend(overview::known_maps(&cx));
    sections.push(overview::verdicts(&cx));
    sections.push(gain_map::section(&cx, tmp, &gain_map)?);
    sections.push(bench_nav::section(&bench));
    sections.extend(presets::section(&cx, &presets, tmp));
    sections.extend(space::sections(&space_runs));

    compact_and_animate(&plane, &space_runs, tmp)?;
    let md = markdown::report(tmp, &sections);
    let p = tmp.join("report.md");
    std::fs::write(&p, &md).map_err(io(&p))?;
    let p = tmp.join("index.html");
    std::fs::write(&p, html::page(&md, tmp)).map_err(io(&p))?;
    Ok(Written {
        summaries,
        gain_map_runs: gain_map.runs,
        gain_map_wall_s: gain_map.wall_s,
        bench_nav_runs: bench.runs,
        bench_nav_wall_s: bench.wall_s,
        presets_runs: presets.runs_done,
        presets_wall_s: presets.wall_s,
    })
}

/// The runs in the plane and in space, read back from `tmp/runs` (the summaries are those of
/// `models`, in order), each with its figures drawn into `figs/<name>` (in parallel).
type ReadBack = (Vec<(String, RunData)>, Vec<(String, RunData<3>)>);

/// Reads back the runs of `models` (whose summaries are `summaries`) and draws their figures
/// into `figs/<name>`: [`crate::plot_run`] for a planar run, [`crate::plot_run3`] for one in
/// space.
fn read_and_plot(
    models: &[Model],
    summaries: &[Summary],
    tmp: &Path,
    figs: &Path,
) -> Result<ReadBack, OutputError> {
    use rayon::prelude::*;
    let named = |want: usize| -> Vec<String> {
        summaries
            .iter()
            .zip(models)
            .filter(|(_, m)| (m.dim() == 3) == (want == 3))
            .map(|(s, _)| s.scenario.clone())
            .collect()
    };
    let out = |name: &str| -> Result<PathBuf, OutputError> {
        let out = figs.join(name);
        std::fs::create_dir_all(&out).map_err(io(&out))?;
        Ok(out)
    };
    let plane: Vec<(String, RunData)> = named(2)
        .into_par_iter()
        .map(|name| {
            let r = crate::load_run(&tmp.join("runs").join(&name)).map_err(rep_err)?;
            crate::plot_run(&r, &out(&name)?).map_err(rep_err)?;
            Ok((name, r))
        })
        .collect::<Result<_, OutputError>>()?;
    let space: Vec<(String, RunData<3>)> = named(3)
        .into_par_iter()
        .map(|name| {
            let r = crate::load_run3(&tmp.join("runs").join(&name)).map_err(rep_err)?;
            crate::plot_run3(&r, &out(&name)?).map_err(rep_err)?;
            Ok((name, r))
        })
        .collect::<Result<_, OutputError>>()?;
    Ok((plane, space))
}

/// The run directories compacted (report/ stays small), then the animations of the two
/// headline runs and the 3-D viewer of every run in space, from the rows their
/// trajectory.csv keeps (the page plays what is there).
fn compact_and_animate(
    plane: &[(String, RunData)],
    space_runs: &[(String, RunData<3>)],
    tmp: &Path,
) -> Result<(), OutputError> {
    use rayon::prelude::*;
    fn compact<const D: usize>(
        tmp: &Path,
        name: &str,
        rows: &[crate::Row<D>],
    ) -> Result<Vec<usize>, OutputError> {
        let modes: Vec<crate::Mode> = rows.iter().map(|x| x.mode).collect();
        let keep = compact::kept_rows(&modes, compact::COMPACT_STRIDE);
        compact::compact_run(&tmp.join("runs").join(name), &keep, rows.len())?;
        Ok(keep)
    }
    let kept: Vec<Vec<usize>> = plane
        .par_iter()
        .map(|(name, r)| compact(tmp, name, &r.rows))
        .collect::<Result<_, OutputError>>()?;
    for name in ["fig05-disk-pi", "fig12-arm-disk-pi"] {
        if let Some(k) = plane.iter().position(|(n, _)| n == name) {
            let r = &plane[k].1;
            let compacted = RunData {
                rows: compact::pick(&r.rows, &kept[k]),
                ..r.clone()
            };
            crate::animate_run(
                &compacted,
                &tmp.join("animations").join(format!("{name}.html")),
            )
            .map_err(rep_err)?;
        }
    }
    space_runs
        .par_iter()
        .map(|(name, r)| {
            let keep = compact(tmp, name, &r.rows)?;
            let compacted = RunData {
                rows: compact::pick(&r.rows, &keep),
                ..r.clone()
            };
            crate::animate_run3(
                &compacted,
                &tmp.join("animations").join(format!("{name}.html")),
            )
            .map_err(rep_err)?;
            Ok(())
        })
        .collect()
}

/// Runs the models in parallel into `tmp/runs/<name>` (a model in space as such,
/// [`forcenav_sim::output::run_summary_to_dir`]), a progress bar on stderr (indicatif draws
/// nothing when stderr is not a terminal).
fn run_models(models: &[Model], tmp: &Path) -> Result<Vec<Summary>, OutputError> {
    use rayon::prelude::*;
    let bar = indicatif::ProgressBar::with_draw_target(
        Some(models.len() as u64),
        indicatif::ProgressDrawTarget::stderr(),
    );
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{bar:30} {pos:>2}/{len} runs {elapsed}  last done: {msg}",
    ) {
        bar.set_style(style);
    }
    let results: Vec<Result<Summary, OutputError>> = models
        .par_iter()
        .map(|m| {
            let dir = tmp.join("runs").join(&m.spec.name);
            let r = run_summary_to_dir(m, &dir, REPORT_EVERY, false);
            bar.set_message(m.spec.name.clone());
            bar.inc(1);
            r
        })
        .collect();
    bar.finish_and_clear();
    results.into_iter().collect()
}
