//! The benchmark section: `forcenav bench-nav --worlds 30 --seed 1` run into
//! `bench-nav/` under the report (table.csv, table.md, runs.csv, worlds.csv, failures/),
//! its figure, the table, and a paragraph per controller written from runs.csv's numbers:
//! how many runs failed, how they ended and in which world families.
//!
//! What it is not: the benchmark (`forcenav_lab::bench_nav`) or its figure
//! (`crate::fig_bench_nav`).

use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

use forcenav_lab::bench_nav::{self, RunResult, TableRow, World, CONTROLLERS};
use forcenav_sim::output::OutputError;

use super::tables::Table;
use super::{counted, rep_err, Section};

/// Random worlds of the report's benchmark.
pub const WORLDS: u64 = 30;

/// Their seed.
pub const SEED: u64 = 1;

/// Where the benchmark is written, under the report's directory.
pub(super) const DIR: &str = "bench-nav";

/// The benchmark as run.
pub(super) struct BenchPage {
    worlds: Vec<World>,
    results: Vec<RunResult>,
    rows: Vec<TableRow>,
    /// Runs.
    pub runs: u64,
    /// Wall time of generating the worlds and running them (s).
    pub wall_s: f64,
}

fn bench_err(e: bench_nav::BenchError) -> OutputError {
    match e {
        bench_nav::BenchError::Output(o) => o,
        e => OutputError::Io {
            path: DIR.into(),
            source: std::io::Error::other(e.to_string()),
        },
    }
}

/// Runs the benchmark on the current rayon pool into `tmp/bench-nav` and draws its figure
/// into `tmp/figures/bench-nav/`.
pub(super) fn run(tmp: &Path) -> Result<BenchPage, OutputError> {
    let t0 = Instant::now();
    let worlds = bench_nav::worlds(WORLDS, SEED).map_err(bench_err)?;
    let results = bench_nav::run_all(&worlds, &|| {}).map_err(bench_err)?;
    let wall_s = t0.elapsed().as_secs_f64();
    let rows = bench_nav::write(&tmp.join(DIR), &worlds, &results, SEED, WORLDS, |_| Ok(()))
        .map_err(bench_err)?;
    let figs = tmp.join("figures").join(DIR);
    std::fs::create_dir_all(&figs).map_err(|source| OutputError::Io {
        path: figs.clone(),
        source,
    })?;
    crate::fig_bench_nav(
        &rows,
        &figs,
        &format!("bench-nav: {WORLDS} generated worlds (seed {SEED}) and the canonical worlds"),
    )
    .map_err(rep_err)?;
    Ok(BenchPage {
        runs: results.len() as u64,
        worlds,
        results,
        rows,
        wall_s,
    })
}

fn pct(x: f64) -> String {
    format!("{:.0} %", 100.0 * x)
}

/// One sentence per controller: its failures by termination, each with the families of its
/// worlds (`canonical` for the built-in ones).
fn failure_sentences(p: &BenchPage) -> Vec<String> {
    let mut out = Vec::new();
    for (ci, c) in CONTROLLERS.iter().enumerate() {
        let fails: Vec<&RunResult> = p
            .results
            .iter()
            .filter(|r| r.controller == ci && !r.success)
            .collect();
        let total = p.results.iter().filter(|r| r.controller == ci).count();
        if fails.is_empty() {
            out.push(format!("`{}` succeeded on all {total} worlds.", c.name));
            continue;
        }
        let mut by: BTreeMap<&str, BTreeMap<String, usize>> = BTreeMap::new();
        for r in &fails {
            let w = &p.worlds[r.world];
            let fam = if w.canonical {
                w.name.clone()
            } else {
                w.family.clone()
            };
            *by.entry(r.termination.as_str())
                .or_default()
                .entry(fam)
                .or_insert(0) += 1;
        }
        let parts: Vec<String> = by
            .iter()
            .map(|(t, fams)| {
                let n: usize = fams.values().sum();
                let f: Vec<String> = fams.iter().map(|(k, v)| format!("{k} {v}")).collect();
                format!("{n} ended `{t}` ({})", f.join(", "))
            })
            .collect();
        let lost: usize = p
            .results
            .iter()
            .filter(|r| r.controller == ci)
            .map(|r| r.contact_lost)
            .sum();
        let episodes: usize = p
            .results
            .iter()
            .filter(|r| r.controller == ci)
            .map(|r| r.episodes)
            .sum();
        out.push(format!(
            "`{}` failed on {} of {total} worlds: {}; {} of its {} ended `contact_lost`.",
            c.name,
            fails.len(),
            parts.join("; "),
            lost,
            counted(episodes, "episode"),
        ));
    }
    out
}

/// The section: what was run, the table, where each controller fails, the figure.
pub(super) fn section(p: &BenchPage) -> Section {
    let mut text = vec![format!(
        "Every controller on the {} canonical mobile worlds and {WORLDS} random worlds of the \
         generator's default mix (seed {SEED}), {} in all, each at horizon {} s on the same \
         sensor and physics (files in `{DIR}/`; `forcenav bench-nav --worlds {WORLDS} --seed \
         {SEED}` writes the same; a failing run's scenario is in `{DIR}/failures/`, \
         replayable with `forcenav run`). Success is `converged` on a reachable world and \
         `unreachable` on one whose goal is enclosed; {} of the {} worlds are reachable. \
         `potential-field` is the oracle baseline: its map (`field.known`) is a copy of the \
         true world, which a touch-based robot does not have.",
        bench_nav::CANONICAL.len(),
        counted(p.results.len(), "run"),
        bench_nav::HORIZON,
        p.worlds.iter().filter(|w| w.reachable).count(),
        p.worlds.len(),
    )];
    text.extend(failure_sentences(p));
    let mut t = Table::new(&[
        "worlds",
        "controller",
        "success",
        "95 % interval",
        "median time (s)",
        "path / shortest",
        "peak force median / max (N)",
        "contact_lost / episodes",
    ]);
    for r in &p.rows {
        t.rows.push(vec![
            r.group.to_string(),
            if r.controller == "potential-field" {
                format!("{} (oracle)", r.controller)
            } else {
                r.controller.to_string()
            },
            format!("{}/{} ({})", r.successes, r.runs, pct(r.rate())),
            format!("{}–{}", pct(r.wilson[0]), pct(r.wilson[1])),
            r.median_time.map(|x| format!("{x:.1}")).unwrap_or_default(),
            r.median_path_ratio
                .map(|x| format!("{x:.2}"))
                .unwrap_or_default(),
            format!(
                "{} / {}",
                r.median_peak_force
                    .map(|x| format!("{x:.2}"))
                    .unwrap_or_default(),
                r.max_peak_force
                    .map(|x| format!("{x:.2}"))
                    .unwrap_or_default()
            ),
            format!("{}/{}", r.contact_lost, r.episodes),
        ]);
    }
    let mut sets = String::from("Controllers, each a `--set` list over the world's scenario: ");
    sets += &CONTROLLERS
        .iter()
        .map(|c| format!("`{}`: `{}`", c.name, c.set_text()))
        .collect::<Vec<_>>()
        .join("; ");
    sets.push('.');
    text.push(sets);
    Section {
        title: "Benchmark: the paper's law, presets, Bug2 and a potential field".into(),
        text,
        tables: vec![t],
        figures: vec![(
            format!("{DIR}/bench-nav"),
            "Success rate with 95 % Wilson intervals and peak contact force per controller (a \
             peak force of exactly 0, a controller that never touched anything, is drawn in \
             the row labelled 0 under the log decades)"
                .into(),
        )],
    }
}
