//! `forcenav bench-nav`: the five controllers (paper-literal, paper-robust, default, Bug2,
//! the potential-field oracle) on the canonical mobile worlds and `--worlds N` random worlds
//! of seed `--seed`, on a rayon pool of `--threads`, with a progress bar; writes the table,
//! runs, worlds, failures and the figure into `--out` (default `runs/bench-nav`) atomically.
//! `--robot arm`: the arm's five configurations on the canonical arm worlds and `--worlds N`
//! worlds of the `arm` mix (`forcenav_lab::bench_nav::arm`), into `runs/bench-nav-arm`, no
//! figure.
//!
//! What it is not: the benchmark (`forcenav_lab::bench_nav`) or the figure
//! (`forcenav_report::fig_bench_nav`).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use forcenav_lab::bench_nav::{self, arm, BenchError, TableRow};
use forcenav_sim::output::OutputError;

use crate::diag::Failure;

fn failure(e: BenchError) -> Failure {
    match e {
        BenchError::Output(o) => Failure::output(o),
        e => Failure::io(e),
    }
}

/// What `bench-nav` measured, for its callers (`forcenav paper`).
pub(crate) struct Bench {
    /// The table's rows.
    pub(crate) rows: Vec<TableRow>,
    /// Wall time of the runs (s).
    pub(crate) wall: f64,
}

/// Runs the benchmark into `out`; `quiet` hides the progress bar.
pub(crate) fn run_bench(
    worlds: u64,
    seed: u64,
    threads: usize,
    out: &Path,
    quiet: bool,
) -> Result<Bench, Failure> {
    let t0 = std::time::Instant::now();
    let total = (bench_nav::CANONICAL.len() as u64 + worlds) * bench_nav::CONTROLLERS.len() as u64;
    let bar = if quiet {
        indicatif::ProgressBar::hidden()
    } else {
        progress(total)
    };
    let tick = || bar.inc(1);
    let done = bench_nav::execute(worlds, seed, threads, &tick);
    bar.finish_and_clear();
    let (ws, results) = done.map_err(failure)?;
    let wall = t0.elapsed().as_secs_f64();
    let title =
        format!("bench-nav: {worlds} generated worlds (seed {seed}) and the canonical worlds");
    let rows = bench_nav::write(out, &ws, &results, seed, worlds, |tmp| {
        let rows = bench_nav::summarise(&ws, &results);
        forcenav_report::fig_bench_nav(&rows, tmp, &title)
            .map(|_| ())
            .map_err(|e| OutputError::Io {
                path: tmp.join("bench-nav.svg"),
                source: std::io::Error::other(e.to_string()),
            })
    })
    .map_err(failure)?;
    Ok(Bench { rows, wall })
}

/// Which robot `bench-nav` benchmarks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum BenchRobot {
    /// The point robot: five controllers on the canonical mobile worlds and the `default` mix.
    Mobile,
    /// The paper's 3-link arm: five configurations on the canonical arm worlds and the `arm`
    /// mix.
    Arm,
}

fn progress(total: u64) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::with_draw_target(
        Some(total),
        indicatif::ProgressDrawTarget::stderr(),
    );
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{bar:30} {pos}/{len} runs  {elapsed} elapsed, ETA {eta}",
    ) {
        bar.set_style(style);
    }
    bar
}

/// `forcenav bench-nav`.
pub(crate) fn bench_nav(
    robot: BenchRobot,
    worlds: u64,
    seed: u64,
    threads: Option<usize>,
    out: Option<PathBuf>,
) -> Result<ExitCode, Failure> {
    if threads == Some(0) {
        return Err(Failure::usage("--threads must be at least 1"));
    }
    let threads = threads.unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    });
    if robot == BenchRobot::Arm {
        let out = out.unwrap_or_else(|| PathBuf::from("runs").join("bench-nav-arm"));
        return bench_arm(worlds, seed, threads, &out);
    }
    let out = out.unwrap_or_else(|| PathBuf::from("runs").join("bench-nav"));
    let b = run_bench(worlds, seed, threads, &out, false)?;
    say_fmt!(
        "bench-nav: {} controllers on {} canonical and {worlds} generated worlds (seed {seed}) in {:.1} s on {threads} thread{} → {}",
        bench_nav::CONTROLLERS.len(),
        bench_nav::CANONICAL.len(),
        b.wall,
        if threads == 1 { "" } else { "s" },
        out.display()
    );
    for r in &b.rows {
        say_row(r, 16, "");
    }
    Ok(ExitCode::SUCCESS)
}

fn say_row(r: &TableRow, width: usize, extra: &str) {
    say_fmt!(
        "  {:9} {:width$} success {:>4}/{:<4} ({:5.1} %, 95 % {:5.1}–{:5.1} %) | {}{extra}",
        r.group,
        r.controller,
        r.successes,
        r.runs,
        100.0 * r.rate(),
        100.0 * r.wilson[0],
        100.0 * r.wilson[1],
        r.terminations
            .iter()
            .map(|(k, v)| format!("{k} {v}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
}

/// `forcenav bench-nav --robot arm`.
fn bench_arm(worlds: u64, seed: u64, threads: usize, out: &Path) -> Result<ExitCode, Failure> {
    let t0 = std::time::Instant::now();
    let total = (arm::ARM_CANONICAL.len() as u64 + worlds) * arm::ARM_CONFIGS.len() as u64;
    let bar = progress(total);
    let tick = || bar.inc(1);
    let done = arm::execute(worlds, seed, threads, &tick);
    bar.finish_and_clear();
    let (ws, results) = done.map_err(failure)?;
    let wall = t0.elapsed().as_secs_f64();
    let rows = arm::write(out, &ws, &results, seed, worlds, |_| Ok(())).map_err(failure)?;
    say_fmt!(
        "bench-nav --robot arm: {} configurations on {} canonical and {worlds} generated arm worlds (seed {seed}) in {wall:.1} s on {threads} thread{} → {}",
        arm::ARM_CONFIGS.len(),
        arm::ARM_CANONICAL.len(),
        if threads == 1 { "" } else { "s" },
        out.display()
    );
    for a in &rows {
        say_row(
            &a.row,
            21,
            &format!(
                " | broke a limit without unsafe: {}",
                a.broke_without_unsafe
            ),
        );
    }
    Ok(ExitCode::SUCCESS)
}
