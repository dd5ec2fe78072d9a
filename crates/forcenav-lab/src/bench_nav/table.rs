//! The benchmark's table and files: per (world group, controller) the success rate with a
//! 95 % Wilson interval, median time to goal, median path length relative to the shortest
//! free path, median and max peak force, the `contact_lost` share of episodes and the
//! terminations; written as `table.csv`, `table.md`, `runs.csv`, `worlds.csv` and
//! `failures/<controller>/<world>.toml` (each failing run's scenario, replayable with
//! `forcenav run`).
//!
//! What it is not: the runs ([`super::run_all`]) or the figures (forcenav-report's).

use std::collections::BTreeMap;
use std::fs;
use std::path::Path;

use super::{scenario, BenchError, ControllerDef, RunResult, World, CONTROLLERS};
use crate::sweep::journal::csv_line;
use crate::sweep::stats::{quantile, wilson, Z95};
use forcenav_sim::output::{write_dir_atomically, OutputError};

/// One row of the table: a controller on one group of worlds.
#[derive(Clone, Debug, PartialEq)]
pub struct TableRow {
    /// `canonical` or `generated`.
    pub group: &'static str,
    /// Controller name.
    pub controller: &'static str,
    /// Its full `--set` list.
    pub sets: String,
    /// Worlds (runs).
    pub runs: usize,
    /// Of which reachable.
    pub reachable: usize,
    /// Successes: converged on reachable worlds, `unreachable` on unreachable ones.
    pub successes: usize,
    /// Wilson 95 % interval of the success rate.
    pub wilson: [f64; 2],
    /// Median time to goal over converged runs on reachable worlds (s).
    pub median_time: Option<f64>,
    /// Median path length / shortest free path over the same runs.
    pub median_path_ratio: Option<f64>,
    /// Median and max peak force over every run (N).
    pub median_peak_force: Option<f64>,
    /// See `median_peak_force`.
    pub max_peak_force: Option<f64>,
    /// Contact episodes over every run.
    pub episodes: usize,
    /// Of which ended by `contact_lost`.
    pub contact_lost: usize,
    /// Count per termination, sorted by name.
    pub terminations: BTreeMap<&'static str, usize>,
}

impl TableRow {
    /// The success rate (NaN for no runs).
    pub fn rate(&self) -> f64 {
        self.successes as f64 / self.runs as f64
    }

    /// `contact_lost` exits as a share of episodes (NaN with no episode).
    pub fn contact_lost_share(&self) -> f64 {
        self.contact_lost as f64 / self.episodes as f64
    }
}

pub(crate) fn median(mut xs: Vec<f64>) -> Option<f64> {
    xs.retain(|x| x.is_finite());
    if xs.is_empty() {
        return None;
    }
    xs.sort_by(f64::total_cmp);
    Some(quantile(&xs, 0.5))
}

/// The table: for each group present (`canonical`, then `generated`), one row per controller.
pub fn summarise(worlds: &[World], results: &[RunResult]) -> Vec<TableRow> {
    summarise_of(worlds, results, &CONTROLLERS)
}

/// [`summarise`] for the controllers `controllers` (the indices of [`RunResult::controller`]).
pub(crate) fn summarise_of(
    worlds: &[World],
    results: &[RunResult],
    controllers: &[ControllerDef],
) -> Vec<TableRow> {
    let mut rows = Vec::new();
    for (group, canonical) in [("canonical", true), ("generated", false)] {
        if !worlds.iter().any(|w| w.canonical == canonical) {
            continue;
        }
        for (ci, c) in controllers.iter().enumerate() {
            let rs: Vec<&RunResult> = results
                .iter()
                .filter(|r| r.controller == ci && worlds[r.world].canonical == canonical)
                .collect();
            let good: Vec<&&RunResult> = rs
                .iter()
                .filter(|r| worlds[r.world].reachable && r.success)
                .collect();
            let successes = rs.iter().filter(|r| r.success).count();
            let mut terminations = BTreeMap::new();
            for r in &rs {
                *terminations.entry(r.termination.as_str()).or_insert(0) += 1;
            }
            let peaks: Vec<f64> = rs.iter().map(|r| r.peak_force).collect();
            rows.push(TableRow {
                group,
                controller: c.name,
                sets: c.set_text(),
                runs: rs.len(),
                reachable: rs.iter().filter(|r| worlds[r.world].reachable).count(),
                successes,
                wilson: wilson(successes as u64, rs.len() as u64, Z95),
                median_time: median(good.iter().filter_map(|r| r.t_converged).collect()),
                median_path_ratio: median(
                    good.iter()
                        .filter_map(|r| worlds[r.world].shortest.map(|s| r.path_length / s))
                        .collect(),
                ),
                median_peak_force: median(peaks.clone()),
                max_peak_force: peaks.iter().copied().reduce(f64::max),
                episodes: rs.iter().map(|r| r.episodes).sum(),
                contact_lost: rs.iter().map(|r| r.contact_lost).sum(),
                terminations,
            });
        }
    }
    rows
}

pub(crate) fn num(x: Option<f64>, digits: usize) -> String {
    x.map(|v| format!("{v:.digits$}")).unwrap_or_default()
}

pub(crate) fn terminations_text(t: &BTreeMap<&'static str, usize>) -> String {
    t.iter()
        .map(|(k, v)| format!("{k} {v}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// `table.csv`: one line per row, numbers in full precision.
pub fn table_csv(rows: &[TableRow]) -> String {
    let mut s = csv_line(
        &[
            "group",
            "controller",
            "runs",
            "reachable",
            "successes",
            "success_rate",
            "wilson_lo",
            "wilson_hi",
            "median_time_to_goal_s",
            "median_path_ratio",
            "median_peak_force_n",
            "max_peak_force_n",
            "episodes",
            "contact_lost",
            "contact_lost_share",
            "terminations",
            "set",
        ]
        .map(String::from),
    );
    let o = |x: Option<f64>| x.map(|v| v.to_string()).unwrap_or_default();
    for r in rows {
        s += &csv_line(&[
            r.group.into(),
            r.controller.into(),
            r.runs.to_string(),
            r.reachable.to_string(),
            r.successes.to_string(),
            r.rate().to_string(),
            r.wilson[0].to_string(),
            r.wilson[1].to_string(),
            o(r.median_time),
            o(r.median_path_ratio),
            o(r.median_peak_force),
            o(r.max_peak_force),
            r.episodes.to_string(),
            r.contact_lost.to_string(),
            if r.episodes > 0 {
                r.contact_lost_share().to_string()
            } else {
                String::new()
            },
            terminations_text(&r.terminations),
            r.sets.clone(),
        ]);
    }
    s
}

/// `table.md`: the table as markdown, then each controller's `--set` list.
pub fn table_md(rows: &[TableRow], seed: u64, count: u64) -> String {
    let mut s = format!(
        "# bench-nav: {count} generated worlds (seed {seed}) and the canonical worlds\n\n\
         Success: `converged` on a reachable world, `unreachable` on an unreachable one (95 % \
         Wilson interval). Time and path over the successful runs on reachable worlds; path \
         relative to the shortest free path (A* on a 1 mm grid, 16-connected). Peak force \
         over every run. `potential-field` is the oracle baseline: its map is the true \
         world.\n\n\
         | worlds | controller | success | 95 % interval | median time to goal (s) | \
         median path / shortest | median peak force (N) | max peak force (N) | \
         contact_lost / episodes | terminations |\n\
         |---|---|---|---|---|---|---|---|---|---|\n"
    );
    for r in rows {
        let oracle = if r.controller == "potential-field" {
            " (oracle)"
        } else {
            ""
        };
        s += &format!(
            "| {} | {}{} | {}/{} ({:.1} %) | {:.1}–{:.1} % | {} | {} | {} | {} | {} | {} |\n",
            r.group,
            r.controller,
            oracle,
            r.successes,
            r.runs,
            100.0 * r.rate(),
            100.0 * r.wilson[0],
            100.0 * r.wilson[1],
            num(r.median_time, 1),
            num(r.median_path_ratio, 2),
            num(r.median_peak_force, 2),
            num(r.max_peak_force, 2),
            if r.episodes > 0 {
                format!(
                    "{}/{} ({:.1} %)",
                    r.contact_lost,
                    r.episodes,
                    100.0 * r.contact_lost_share()
                )
            } else {
                "0/0".into()
            },
            terminations_text(&r.terminations),
        );
    }
    s += "\nControllers (each applied to the world's scenario file):\n\n";
    for c in CONTROLLERS.iter() {
        s += &format!("- `{}`: `{}`\n", c.name, c.set_text());
    }
    s
}

/// `runs.csv`: one line per run.
pub fn runs_csv(worlds: &[World], results: &[RunResult]) -> String {
    let mut s = csv_line(
        &[
            "world",
            "family",
            "reachable",
            "controller",
            "termination",
            "success",
            "t_converged_s",
            "path_length_m",
            "shortest_path_m",
            "peak_force_n",
            "episodes",
            "contact_lost",
            "contact_samples",
            "spurious_contact_samples",
        ]
        .map(String::from),
    );
    for r in results {
        let w = &worlds[r.world];
        s += &csv_line(&[
            w.name.clone(),
            w.family.clone(),
            w.reachable.to_string(),
            CONTROLLERS[r.controller].name.into(),
            r.termination.as_str().into(),
            r.success.to_string(),
            r.t_converged.map(|t| t.to_string()).unwrap_or_default(),
            r.path_length.to_string(),
            w.shortest.map(|t| t.to_string()).unwrap_or_default(),
            r.peak_force.to_string(),
            r.episodes.to_string(),
            r.contact_lost.to_string(),
            r.contact_samples.to_string(),
            r.spurious_samples.to_string(),
        ]);
    }
    s
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes the benchmark into `dir` atomically (into a temporary directory, renamed at the
/// end): table.csv, table.md, runs.csv, worlds.csv, failures/, then whatever `extra` adds
/// (the figures) into the same temporary directory.
pub fn write(
    dir: &Path,
    worlds: &[World],
    results: &[RunResult],
    seed: u64,
    count: u64,
    extra: impl FnOnce(&Path) -> Result<(), OutputError>,
) -> Result<Vec<TableRow>, BenchError> {
    let rows = summarise(worlds, results);
    let files = [
        ("table.csv", table_csv(&rows)),
        ("table.md", table_md(&rows, seed, count)),
        ("runs.csv", runs_csv(worlds, results)),
    ];
    write_files(
        dir,
        worlds,
        results,
        &CONTROLLERS,
        &files,
        &resolved_failure,
        extra,
    )?;
    Ok(rows)
}

/// A failing run's scenario as a file: `world` under `c`, resolved (every key written), with
/// `description` in place of the world's.
pub(crate) fn resolved_failure(
    world: &World,
    c: &ControllerDef,
    description: String,
) -> Result<String, BenchError> {
    let mut spec = scenario(world, c)?;
    spec.description = description;
    Ok(spec.to_toml())
}

/// Makes a failing run's scenario file: (world, controller, description) → its text.
pub(crate) type FailureText<'a> =
    dyn Fn(&World, &ControllerDef, String) -> Result<String, BenchError> + 'a;

/// Writes `files` (name, text), worlds.csv and failures/`<controller>`/`<world>`.toml (each
/// failing run's scenario under `controllers`, the indices of [`RunResult::controller`], as
/// `failure` writes it) into `dir` atomically, then whatever `extra` adds into the same
/// temporary directory.
pub(crate) fn write_files(
    dir: &Path,
    worlds: &[World],
    results: &[RunResult],
    controllers: &[ControllerDef],
    files: &[(&str, String)],
    failure: &FailureText,
    extra: impl FnOnce(&Path) -> Result<(), OutputError>,
) -> Result<(), BenchError> {
    // The failing runs' scenarios, built before anything is written.
    let mut failures = Vec::new();
    for r in results.iter().filter(|r| !r.success) {
        let c = &controllers[r.controller];
        let w = &worlds[r.world];
        let description = format!(
            "bench-nav failure: {} on {} ended {} ({}; controller {})",
            c.name,
            w.name,
            r.termination.as_str(),
            if w.reachable {
                "goal reachable"
            } else {
                "goal not reachable"
            },
            c.set_text()
        );
        failures.push((c.name, w.name.clone(), failure(w, c, description)?));
    }
    let mut worlds_csv =
        csv_line(&["world", "family", "reachable", "shortest_path_m"].map(String::from));
    for w in worlds {
        worlds_csv += &csv_line(&[
            w.name.clone(),
            w.family.clone(),
            w.reachable.to_string(),
            w.shortest.map(|t| t.to_string()).unwrap_or_default(),
        ]);
    }
    write_dir_atomically(dir, false, |tmp| {
        let put = |name: &str, text: &str| {
            let p = tmp.join(name);
            fs::write(&p, text).map_err(io(&p))
        };
        for (name, text) in files {
            put(name, text)?;
        }
        put("worlds.csv", &worlds_csv)?;
        let fd = tmp.join("failures");
        fs::create_dir_all(&fd).map_err(io(&fd))?;
        for (c, w, text) in &failures {
            let d = fd.join(c);
            fs::create_dir_all(&d).map_err(io(&d))?;
            let p = d.join(format!("{w}.toml"));
            fs::write(&p, text).map_err(io(&p))?;
        }
        extra(tmp)
    })?;
    Ok(())
}
