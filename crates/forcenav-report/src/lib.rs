//! forcenav-report — figures, animations and the Section 6 report for forcenav runs.
//!
//! [`load_run`] reads a run directory written by `forcenav run` (trajectory.csv, events.csv,
//! summary.json, stability.json, see the workspace README) through the simulator's one
//! run-record schema ([`forcenav_sim::record`]); [`plot_run`] draws the figures of the paper's
//! Section 6 for it, each as an SVG and a PNG:
//!
//! | file | figure |
//! |---|---|
//! | `path` | the path among the true obstacles, free and contact segments, hit and exit points (Fig. 5, 9, 11) |
//! | `speed` | ‖ẋ‖₁ against time, contact intervals shaded (Fig. 6) |
//! | `coordinates` | x and y against time, contact intervals shaded (Fig. 7) |
//! | `force` | measured force against time with f_d dashed (Fig. 10) |
//! | `phi` | φ and V_nc against time on a log axis: the multiple-Lyapunov decrease |
//!
//! Across runs: [`fig_small_multiples_xy`] gives each run its own panel over a reference run
//! (the noise variants, Fig. 8), [`fig_path_deviation`] each run's distance from a nominal
//! path (the model errors, Figs. 17–19), [`fig_overlay_xy`] overlays several runs'
//! coordinates on one axis (for a few runs), and [`fig_xy_series`] draws swept quantities
//! (peak force against stiffness, say). Text is drawn with DejaVu Sans, embedded in the library
//! (`assets/DejaVuSans.ttf`, licence in `assets/LICENSE`), so no system font is needed.
//!
//! [`animate_run`] writes a self-contained HTML page that plays a run, and
//! [`paper::write_report`] the whole Section 6 report (runs, figures, tables, prose) that
//! `forcenav paper` writes.
//!
//! A run in space (a scenario whose start and goal have three components) is read by
//! [`load_run3`] into a `RunData<3>` ([`load_any_run`] reads either); [`plot_run3`] draws its
//! path as top, front and side projections and a perspective view ([`fig_space_path`]) and
//! its time series with the planar figures' functions, written over the dimension;
//! [`animate_run3`] writes its interactive 3-D viewer (orbit, zoom, time slider).
//!
//! The modules:
//!
//! | module | what |
//! |---|---|
//! | `data` | a run directory read through the record schema (in space: plus the z columns); V_nc and x₃ from the record's `Row`; [`RowExt`]: ‖ẋ‖₁, ‖f‖ |
//! | `figures/` | `panel` (the small plotting framework: axes, ticks, legends), `run`, `arm`, `field`, `world` (obstacle outlines), `space` and `perspective` (a run in space) |
//! | [`animate`] | the HTML player and the 3-D viewer (their HTML/CSS/JS are assets included at build time) |
//! | [`space`] | obstacles in space for drawing: convex solids, their projected outlines and surface meshes, the camera |
//! | [`paper`] | the Section 6 report: one function per section, markdown → HTML |
//! | [`geometry`] | obstacle outlines (polygonized signed distance) for drawing |
//! | `arm_geometry` | the arm's links drawn with `forcenav-control`'s kinematics |
//! | `render`, `text` | SVG/PNG output and text placement with the embedded font |
//!
//! What it is not: apart from [`paper::write_report`], which runs the models it is given
//! through `forcenav_sim::output::run_to_dir`, it runs nothing; and it holds no controller
//! or simulator code: the rows are the simulator's [`Row`]s, the arm is drawn with
//! `forcenav-control`'s kinematics and the link lengths the run recorded.
#![warn(missing_docs)]

use std::path::{Path, PathBuf};

pub mod animate;
mod arm_geometry;
mod data;
mod figures;
pub mod geometry;
pub mod paper;
mod render;
pub mod space;
mod text;

pub use animate::{animate_run, animate_run3};
pub use data::{read_run_text, RowExt};
pub use figures::{
    fig_arm_snapshots, fig_coordinates, fig_field, fig_force, fig_joint_series, fig_model_field,
    fig_overlay_xy, fig_path, fig_path_deviation, fig_phi, fig_small_multiples_xy, fig_speed,
    fig_xy_series, fig_xy_series_scaled, FieldGridView, FIGURE_SIZE, MAX_POINTS,
};
pub use figures::{fig_bench_nav, fig_sweep_heatmaps, gain_boundary, load_sweep_summary};
pub use figures::{fig_space_path, PERSPECTIVE_ELEVATION, SPACE_FIGURE_SIZE};
pub use forcenav_sim::record::{EventRow, Mode, Row, StabilityReport, Summary, Termination};
pub use geometry::{polygonize, Outline};

/// Errors reading a run or writing its figures.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        source: std::io::Error,
    },
    /// A file that does not have the expected content.
    #[error("{path}{}: {message}", line.map(|l| format!(", line {l}")).unwrap_or_default())]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line, when known.
        line: Option<u64>,
        /// What is wrong.
        message: String,
    },
    /// The drawing library failed.
    #[error("plotting {path}: {message}")]
    Plot {
        /// The figure being written.
        path: PathBuf,
        /// The library's message.
        message: String,
    },
    /// Nothing to draw (no rows, no series).
    #[error("{0}")]
    Empty(String),
    /// A directory that holds no run (no summary.json in it), or no directory at all.
    #[error("{} is not a run directory (no summary.json){}", dir.display(), if dir.is_dir() { "" } else { ": no such directory" })]
    NotARun {
        /// The directory given.
        dir: PathBuf,
    },
}

/// A run directory, read: a run in the plane (`RunData`, D = 2, what [`load_run`] reads) or
/// in space (`RunData<3>`, what [`load_run3`] reads: three components per vector).
#[derive(Clone, Debug)]
pub struct RunData<const D: usize = 2> {
    /// The directory it was read from.
    pub dir: PathBuf,
    /// The resolved scenario (summary.json's `options`).
    pub spec: forcenav_sim::Spec,
    /// trajectory.csv, one row per logged control sample.
    pub rows: Vec<Row<D>>,
    /// events.csv, one record per contact episode.
    pub events: Vec<EventRow<D>>,
    /// summary.json.
    pub summary: Summary,
    /// stability.json (the stability monitor's report), when the directory has one.
    pub stability: Option<StabilityReport>,
}

impl<const D: usize> RunData<D> {
    /// Number of joints of an arm run (the `q1…qn` columns), 0 for the point robot.
    pub fn joints(&self) -> usize {
        self.rows
            .first()
            .and_then(|r| r.joints.as_ref())
            .map_or(0, |j| j.n)
    }

    /// One joint quantity over the run, one value per row: `prefix` `q` (angles, rad), `qd`
    /// (rates, rad/s) or `tau` (torques, N·m) of joint `j` (1-based), as the columns
    /// `q1`, `qd1`, `tau1`, … name them. `None` for another prefix or a joint the run lacks.
    pub fn joint_column(&self, prefix: &str, j: usize) -> Option<Vec<f64>> {
        if j == 0 || j > self.joints() {
            return None;
        }
        let pick = match prefix {
            "q" => |r: &forcenav_sim::record::JointRow| r.q,
            "qd" => |r: &forcenav_sim::record::JointRow| r.qd,
            "tau" => |r: &forcenav_sim::record::JointRow| r.tau,
            _ => return None,
        };
        Some(
            self.rows
                .iter()
                .map(|r| r.joints.as_ref().map_or(f64::NAN, |jr| pick(jr)[j - 1]))
                .collect(),
        )
    }

    /// The model stiffness K (N/m) the run's controller used (`controller.model_stiffness`,
    /// else the world's stiffness): x₃ = ∫Δf dσ / K, see [`Row::x3`].
    pub fn model_stiffness(&self) -> f64 {
        self.spec
            .controller
            .model_stiffness
            .unwrap_or(self.spec.world.stiffness)
    }

    /// Force regulation per contact episode longer than `min_len` seconds: (t_hit, t_exit,
    /// median |f − f_d| over the episode's second half), the figure forcenav's force-regulation
    /// criterion (median < 0.01 N for episodes longer than 3 s) is stated in. f is the
    /// *measured* force.
    ///
    /// ```
    /// use forcenav_report::{force_regulation, Mode, Row};
    /// # fn blank(t: f64, mode: Mode) -> Row {
    /// #     let text = format!("{}\n{t},{},0,0,0,0,0,0,0,0,0,0,0,0,0\n",
    /// #         forcenav_sim::output::TRAJECTORY_HEADER, mode.as_str());
    /// #     forcenav_sim::record::csv::read_trajectory(&text).unwrap().rows[0]
    /// # }
    /// // A row with the measured force (f, 0).
    /// let row = |t: f64, mode, f| Row { f: [f, 0.0].into(), ..blank(t, mode) };
    /// let mut rows = vec![row(0.0, Mode::Free, 0.0)];
    /// for k in 1..=40 { rows.push(row(k as f64 * 0.1, Mode::Contact, if k < 20 { 1.0 } else { 0.12 })); }
    /// rows.push(row(4.1, Mode::Free, 0.0));
    /// let reg = force_regulation(&rows, 0.1, 3.0);
    /// assert_eq!(reg.len(), 1);
    /// assert!((reg[0].2 - 0.02).abs() < 1e-12);
    /// ```
    pub fn force_regulation(&self, f_d: f64, min_len: f64) -> Vec<(f64, f64, f64)> {
        force_regulation(&self.rows, f_d, min_len)
    }

    /// Time intervals `[t_start, t_end]` (s) of contact mode: from the first row in contact
    /// mode to the next row in free mode (or the last row if the run ends in contact).
    pub fn contact_intervals(&self) -> Vec<(f64, f64)> {
        contact_intervals(&self.rows)
    }

    /// Why the run ended (summary.json's `termination`).
    pub fn termination(&self) -> Termination {
        self.summary.termination
    }
}

/// Force regulation of a trajectory (in any dimension), see [`RunData::force_regulation`].
pub fn force_regulation<const D: usize>(
    rows: &[Row<D>],
    f_d: f64,
    min_len: f64,
) -> Vec<(f64, f64, f64)> {
    let mut out = Vec::new();
    for (t0, t1) in contact_intervals(rows) {
        if t1 - t0 <= min_len {
            continue;
        }
        let mid = 0.5 * (t0 + t1);
        let mut err: Vec<f64> = rows
            .iter()
            .filter(|r| r.mode == Mode::Contact && r.t >= mid && r.t <= t1)
            .map(|r| (r.force_norm() - f_d).abs())
            .collect();
        if err.is_empty() {
            continue;
        }
        err.sort_by(f64::total_cmp);
        out.push((t0, t1, err[err.len() / 2]));
    }
    out
}

/// The rows of a run whose distance from the nominal path the report's Table 3 and its
/// deviation figure ([`fig_path_deviation`]) take: every 5th logged row (50 ms in the
/// report), bounding the O(rows²) work.
pub const DEVIATION_EVERY: usize = 5;

/// Largest distance (m) from a point of path `a` (sampled every `every` rows) to the path
/// `b` (the polyline through all its rows), both up to `t_end` (s): how far a perturbed
/// run's path strays from a nominal one, whatever the timing. The distance is to the
/// polyline's segments, not to its vertices, so the spacing of `b`'s rows adds nothing
/// (distances to the vertices once read 0.93 mm for a path within 0.38 mm).
/// O(|a| / every · |b|).
///
/// ```
/// # fn row(t: f64, x: f64, y: f64) -> forcenav_report::Row {
/// #     let text = format!("{}\n{t},free,{x},{y},0,0,0,0,0,0,0,0,0,0,0\n",
/// #         forcenav_sim::output::TRAJECTORY_HEADER);
/// #     forcenav_sim::record::csv::read_trajectory(&text).unwrap().rows[0]
/// # }
/// let b = [row(0.0, 0.0, 0.0), row(1.0, 1.0, 0.0)];
/// let a = [row(0.0, 0.5, 0.2), row(1.0, 1.0, 0.0)];
/// assert!((forcenav_report::path_deviation(&a, &b, 1, 10.0) - 0.2).abs() < 1e-12);
/// ```
pub fn path_deviation(a: &[Row], b: &[Row], every: usize, t_end: f64) -> f64 {
    let path: Vec<(f64, f64)> = b.iter().filter(|p| p.t <= t_end).map(|p| p.xy()).collect();
    a.iter()
        .step_by(every.max(1))
        .filter(|p| p.t <= t_end)
        .map(|p| distance_to_path(p.xy(), &path))
        .fold(0.0, f64::max)
}

/// Distance (m) from `p` to the polyline through `path` (to its only point when it has
/// one; infinite when it has none).
pub fn distance_to_path(p: (f64, f64), path: &[(f64, f64)]) -> f64 {
    if let [q] = path {
        return (p.0 - q.0).hypot(p.1 - q.1);
    }
    path.windows(2)
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let len2 = dx * dx + dy * dy;
            let s = if len2 > 0.0 {
                (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (p.0 - a.0 - s * dx).hypot(p.1 - a.1 - s * dy)
        })
        .fold(f64::INFINITY, f64::min)
}

/// Contact intervals of a trajectory (in any dimension), see [`RunData::contact_intervals`].
pub fn contact_intervals<const D: usize>(rows: &[Row<D>]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut start: Option<f64> = None;
    for r in rows {
        match (r.mode, start) {
            (Mode::Contact, None) => start = Some(r.t),
            (Mode::Free, Some(s)) => {
                out.push((s, r.t));
                start = None;
            }
            _ => {}
        }
    }
    if let (Some(s), Some(last)) = (start, rows.last()) {
        out.push((s, last.t));
    }
    out
}

/// The dimension of a scenario: 3 when its start or goal has three components (a scenario
/// in space), else 2.
pub fn spec_dim(spec: &forcenav_sim::Spec) -> usize {
    if spec.start.len() == 3 || spec.goal.len() == 3 {
        3
    } else {
        2
    }
}

/// What every run directory holds whatever its dimension: the scenario (summary.json's
/// `options`), the summary, and stability.json (or stability.json.gz) when present.
type Record = (forcenav_sim::Spec, Summary, Option<StabilityReport>);

/// Reads summary.json and (when present) stability.json of the run directory `dir`.
fn load_record(dir: &Path) -> Result<Record, ReportError> {
    if !dir.join("summary.json").is_file() {
        return Err(ReportError::NotARun {
            dir: dir.to_path_buf(),
        });
    }
    let (sp, summary_text) = data::read(dir.join("summary.json"))?;
    let value: serde_json::Value =
        serde_json::from_str(&summary_text).map_err(|e| ReportError::Parse {
            path: sp.clone(),
            line: Some(e.line() as u64),
            message: e.to_string(),
        })?;
    let options = value
        .get("options")
        .cloned()
        .ok_or_else(|| ReportError::Parse {
            path: sp.clone(),
            line: None,
            message: "no `options` (the resolved scenario)".into(),
        })?;
    let spec: forcenav_sim::Spec =
        serde_json::from_value(options).map_err(|e| ReportError::Parse {
            path: sp.clone(),
            line: None,
            message: format!("`options` is not a scenario: {e}"),
        })?;
    let summary: Summary =
        forcenav_sim::record::json::from_json(&summary_text).map_err(|e| ReportError::Parse {
            path: sp.clone(),
            line: (e.line() > 0).then_some(e.line() as u64),
            message: format!("not a run summary: {e}"),
        })?;
    let stp = dir.join("stability.json");
    let stability = if stp.exists() || data::gz_path(&stp).is_file() {
        let (stp, text) = data::read(stp)?;
        Some(
            forcenav_sim::record::json::from_json(&text).map_err(|e| ReportError::Parse {
                path: stp,
                line: (e.line() > 0).then_some(e.line() as u64),
                message: e.to_string(),
            })?,
        )
    } else {
        None
    };
    Ok((spec, summary, stability))
}

/// The error of a run read in the wrong dimension: summary.json names what it holds.
fn wrong_dim(dir: &Path, dim: usize) -> ReportError {
    ReportError::Parse {
        path: dir.join("summary.json"),
        line: None,
        message: if dim == 3 {
            "a run in space (start and goal with three components): read it with load_run3 or load_any_run".into()
        } else {
            "a run in the plane: read it with load_run or load_any_run".into()
        },
    }
}

/// Reads trajectory.csv, events.csv, summary.json and (when present) stability.json (or
/// stability.json.gz, as the report's runs hold it) from `dir`, as the simulator's run record
/// ([`forcenav_sim::record`]).
///
/// The scenario is parsed from summary.json's `options`. Errors name the file (and the
/// line, for the CSV files); a run in space is an error ([`load_run3`] reads it,
/// [`load_any_run`] either).
pub fn load_run(dir: &Path) -> Result<RunData, ReportError> {
    let (spec, summary, stability) = load_record(dir)?;
    if spec_dim(&spec) != 2 {
        return Err(wrong_dim(dir, spec_dim(&spec)));
    }
    let (tp, text) = data::read(dir.join("trajectory.csv"))?;
    let rows = data::parse_trajectory(&tp, &text)?;
    drop(text);
    let (ep, text) = data::read(dir.join("events.csv"))?;
    let events = data::parse_events(&ep, &text)?;
    Ok(RunData {
        dir: dir.to_path_buf(),
        spec,
        rows,
        events,
        summary,
        stability,
    })
}

/// [`load_run`] for a run in space (a scenario whose start and goal have three components,
/// as `forcenav run` writes it: trajectory.csv with the columns of
/// `forcenav_sim::record::csv::TRAJECTORY_HEADER_3D`, events.csv with `z_hit`, …). Errors
/// as [`load_run`]'s; a planar run, or an obstacle that is not a 3-D shape, is an error.
pub fn load_run3(dir: &Path) -> Result<RunData<3>, ReportError> {
    let (spec, summary, stability) = load_record(dir)?;
    if spec_dim(&spec) != 3 {
        return Err(wrong_dim(dir, spec_dim(&spec)));
    }
    space::obstacles(&spec).map_err(|message| ReportError::Parse {
        path: dir.join("summary.json"),
        line: None,
        message,
    })?;
    let (tp, text) = data::read(dir.join("trajectory.csv"))?;
    let rows = data::parse_trajectory3(&tp, &text)?;
    drop(text);
    let (ep, text) = data::read(dir.join("events.csv"))?;
    let events = data::parse_events3(&ep, &text)?;
    Ok(RunData {
        dir: dir.to_path_buf(),
        spec,
        rows,
        events,
        summary,
        stability,
    })
}

/// A run directory of either dimension, read by [`load_any_run`].
#[derive(Clone, Debug)]
pub enum AnyRun {
    /// A run in the plane.
    Plane(RunData),
    /// A run in space.
    Space(RunData<3>),
}

/// Reads the run in `dir` in its own dimension ([`spec_dim`] of its scenario): [`load_run`]
/// or [`load_run3`].
pub fn load_any_run(dir: &Path) -> Result<AnyRun, ReportError> {
    let (spec, _, _) = load_record(dir)?;
    if spec_dim(&spec) == 3 {
        load_run3(dir).map(AnyRun::Space)
    } else {
        load_run(dir).map(AnyRun::Plane)
    }
}

/// Draws every figure of a run into `out_dir` (created if needed): `path`, `speed`,
/// `coordinates`, `force` and `phi`, and for an arm run also `arm` (the links at 6 instants,
/// [`fig_arm_snapshots`]), `joints` and `joint_rates` ([`fig_joint_series`]), each as `.svg`
/// and `.png`. Returns the files written.
pub fn plot_run(run: &RunData, out_dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
    let mut files = Vec::new();
    files.extend(fig_path(run, out_dir, "path")?);
    files.extend(fig_speed(run, out_dir, "speed")?);
    files.extend(fig_coordinates(run, out_dir, "coordinates")?);
    files.extend(fig_force(run, out_dir, "force")?);
    files.extend(fig_phi(run, out_dir, "phi")?);
    if run.joints() > 0 {
        files.extend(fig_arm_snapshots(run, out_dir, "arm", 6)?);
        files.extend(fig_joint_series(
            run,
            out_dir,
            "joints",
            "q",
            "Joint angles",
            "θ (rad)",
        )?);
        files.extend(fig_joint_series(
            run,
            out_dir,
            "joint_rates",
            "qd",
            "Joint rates",
            "θ̇ (rad/s)",
        )?);
    }
    Ok(files)
}

/// Draws every figure of a run in space into `out_dir` (created if needed): `path3d` (top,
/// front and side projections and a perspective view, [`fig_space_path`]), `speed`,
/// `coordinates` (x, y and z), `force` and `phi`, each as `.svg` and `.png`. Returns the
/// files written.
pub fn plot_run3(run: &RunData<3>, out_dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
    let mut files = Vec::new();
    files.extend(fig_space_path(run, out_dir, "path3d")?);
    files.extend(fig_speed(run, out_dir, "speed")?);
    files.extend(fig_coordinates(run, out_dir, "coordinates")?);
    files.extend(fig_force(run, out_dir, "force")?);
    files.extend(fig_phi(run, out_dir, "phi")?);
    Ok(files)
}
