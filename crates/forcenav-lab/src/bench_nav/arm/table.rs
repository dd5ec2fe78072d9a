//! The arm benchmark's table and files: per (world group, configuration) the mobile table's
//! row ([`TableRow`]: success with a 95 % Wilson interval, median time to goal, median and max
//! peak tip force, the `contact_lost` share, the terminations), the count of each way an
//! arm run can end (diverged, unsafe, stalled, unreachable, horizon), and from each run's safety
//! record the runs that broke a limit without ending `unsafe` and the medians and maxima of
//! the peak joint rate, torque, tip force and link penetration; written as `table.csv`,
//! `table.md`, `runs.csv` (each run's termination sentence and safety record), `worlds.csv` and
//! `failures/<configuration>/<world>.toml` (replayable with `forcenav run`).
//!
//! What it is not: the runs ([`super::execute`]) or the mobile table ([`crate::bench_nav::table`],
//! whose rows and writer it reuses).

use std::path::Path;

use super::{ArmPeaks, ARM_CONFIGS};
use crate::bench_nav::table::{median, num, summarise_of, terminations_text, write_files};
use crate::bench_nav::{BenchError, RunResult, TableRow, World};
use crate::sweep::journal::csv_line;
use forcenav_sim::output::OutputError;
use forcenav_sim::Termination;

/// The ends the table counts in their own columns, in its order.
pub const NAMED_ENDS: [Termination; 5] = [
    Termination::Diverged,
    Termination::Unsafe,
    Termination::Stalled,
    Termination::Unreachable,
    Termination::Horizon,
];

/// Median and maximum of one peak over a row's runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spread {
    /// Median over the runs.
    pub median: Option<f64>,
    /// Maximum over the runs.
    pub max: Option<f64>,
}

impl Spread {
    fn of(xs: Vec<f64>) -> Spread {
        Spread {
            max: xs
                .iter()
                .copied()
                .filter(|x| x.is_finite())
                .reduce(f64::max),
            median: median(xs),
        }
    }
}

/// One row of the arm table: a configuration on one group of worlds.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmTableRow {
    /// The mobile table's columns.
    pub row: TableRow,
    /// Count of each of [`NAMED_ENDS`], in that order.
    pub ends: [usize; 5],
    /// Runs whose limits were enforced (`robot.arm.limits = true`).
    pub enforced: usize,
    /// Runs whose safety record lists a broken limit (joint rate, tip force, link
    /// penetration) but that did not end `unsafe`.
    pub broke_without_unsafe: usize,
    /// Peak joint rate over the joints (rad/s).
    pub joint_rate: Spread,
    /// Peak commanded torque over the joints, before saturation (N·m).
    pub torque: Spread,
    /// Peak true tip force (N).
    pub tip_force: Spread,
    /// Deepest unsensed link penetration (m).
    pub link_penetration: Spread,
}

/// Whether run `r` broke a limit of its safety record without ending `unsafe`.
pub fn broke_without_unsafe(r: &RunResult) -> bool {
    r.arm.as_ref().is_some_and(|a| !a.broken.is_empty()) && r.termination != Termination::Unsafe
}

/// The arm table: the mobile table's rows for [`ARM_CONFIGS`] with the arm's columns.
pub fn summarise(worlds: &[World], results: &[RunResult]) -> Vec<ArmTableRow> {
    summarise_of(worlds, results, &ARM_CONFIGS)
        .into_iter()
        .map(|row| {
            let ci = ARM_CONFIGS
                .iter()
                .position(|c| c.name == row.controller)
                .expect("rows are of ARM_CONFIGS");
            let canonical = row.group == "canonical";
            let rs: Vec<&RunResult> = results
                .iter()
                .filter(|r| r.controller == ci && worlds[r.world].canonical == canonical)
                .collect();
            let peaks: Vec<&ArmPeaks> = rs.iter().filter_map(|r| r.arm.as_ref()).collect();
            let spread = |f: fn(&ArmPeaks) -> f64| Spread::of(peaks.iter().map(|p| f(p)).collect());
            ArmTableRow {
                ends: NAMED_ENDS.map(|e| row.terminations.get(e.as_str()).copied().unwrap_or(0)),
                enforced: peaks.iter().filter(|p| p.enforced).count(),
                broke_without_unsafe: rs.iter().filter(|r| broke_without_unsafe(r)).count(),
                joint_rate: spread(|p| p.joint_rate),
                torque: spread(|p| p.torque),
                tip_force: spread(|p| p.tip_force),
                link_penetration: spread(|p| p.link_penetration),
                row,
            }
        })
        .collect()
}

/// `table.csv`: one line per row, numbers in full precision.
pub fn table_csv(rows: &[ArmTableRow]) -> String {
    let mut head: Vec<String> = [
        "group",
        "configuration",
        "runs",
        "reachable",
        "successes",
        "success_rate",
        "wilson_lo",
        "wilson_hi",
        "median_time_to_goal_s",
        "episodes",
        "contact_lost",
        "contact_lost_share",
    ]
    .map(String::from)
    .to_vec();
    head.extend(NAMED_ENDS.map(|e| e.as_str().to_string()));
    head.extend(
        [
            "terminations",
            "limits_enforced_runs",
            "broke_limit_without_unsafe",
            "median_peak_joint_rate_rad_s",
            "max_peak_joint_rate_rad_s",
            "median_peak_torque_nm",
            "max_peak_torque_nm",
            "median_peak_tip_force_n",
            "max_peak_tip_force_n",
            "median_link_penetration_m",
            "max_link_penetration_m",
            "set",
        ]
        .map(String::from),
    );
    let mut s = csv_line(&head);
    let o = |x: Option<f64>| x.map(|v| v.to_string()).unwrap_or_default();
    for a in rows {
        let r = &a.row;
        let mut f = vec![
            r.group.to_string(),
            r.controller.to_string(),
            r.runs.to_string(),
            r.reachable.to_string(),
            r.successes.to_string(),
            r.rate().to_string(),
            r.wilson[0].to_string(),
            r.wilson[1].to_string(),
            o(r.median_time),
            r.episodes.to_string(),
            r.contact_lost.to_string(),
            if r.episodes > 0 {
                r.contact_lost_share().to_string()
            } else {
                String::new()
            },
        ];
        f.extend(a.ends.iter().map(|n| n.to_string()));
        f.extend([
            terminations_text(&r.terminations),
            a.enforced.to_string(),
            a.broke_without_unsafe.to_string(),
        ]);
        for sp in [a.joint_rate, a.torque, a.tip_force, a.link_penetration] {
            f.extend([o(sp.median), o(sp.max)]);
        }
        f.push(r.sets.clone());
        s += &csv_line(&f);
    }
    s
}

fn spread_text(s: Spread, scale: f64, digits: usize) -> String {
    format!(
        "{} / {}",
        num(s.median.map(|x| x * scale), digits),
        num(s.max.map(|x| x * scale), digits)
    )
}

/// `table.md`: the outcome table, the safety table, each configuration's `--set` list, and
/// the runs of the `tip+torque` configuration (the new defaults) that did not succeed, with why.
pub fn table_md(
    rows: &[ArmTableRow],
    worlds: &[World],
    results: &[RunResult],
    seed: u64,
    count: u64,
) -> String {
    let mut s = format!(
        "# bench-nav --robot arm: {count} generated arm worlds (seed {seed}) and the canonical \
         arm worlds\n\n\
         Success: `converged` on a reachable world, `unreachable` on an unreachable one (95 % \
         Wilson interval); reachability is the generator's flood fill over the joint grid. \
         Median time to goal over the successful runs on reachable worlds. Every world keeps \
         its scenario's horizon and gets the stall test at its default (`sim.stall_time`).\n\n\
         | worlds | configuration | success | 95 % interval | median time to goal (s) | \
         contact_lost / episodes | diverged | unsafe | stalled | unreachable | horizon | \
         terminations |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|\n"
    );
    for a in rows {
        let r = &a.row;
        s += &format!(
            "| {} | {} | {}/{} ({:.1} %) | {:.1}–{:.1} % | {} | {} | {} | {} |\n",
            r.group,
            r.controller,
            r.successes,
            r.runs,
            100.0 * r.rate(),
            100.0 * r.wilson[0],
            100.0 * r.wilson[1],
            num(r.median_time, 1),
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
            a.ends
                .iter()
                .map(|n| n.to_string())
                .collect::<Vec<_>>()
                .join(" | "),
            terminations_text(&r.terminations),
        );
    }
    s += "\nThe safety record (summary.json's `safety`) of every run: a limit is broken when a \
          joint rate exceeds `robot.arm.rate_limit` (3 rad/s), the true tip force \
          `tip_force_limit` (30 N) or a link's unsensed penetration `link_penetration_limit` \
          (5 mm); with the limits enforced the first one ends the run `unsafe`. Peaks are over \
          the joints, then median / max over the runs.\n\n\
          | worlds | configuration | limits enforced | broke a limit without `unsafe` | \
          peak joint rate (rad/s) | peak torque (N·m) | peak tip force (N) | link penetration \
          (mm) |\n\
          |---|---|---|---|---|---|---|---|\n";
    for a in rows {
        let r = &a.row;
        s += &format!(
            "| {} | {} | {}/{} | {} | {} | {} | {} | {} |\n",
            r.group,
            r.controller,
            a.enforced,
            r.runs,
            a.broke_without_unsafe,
            spread_text(a.joint_rate, 1.0, 2),
            spread_text(a.torque, 1.0, 2),
            spread_text(a.tip_force, 1.0, 2),
            spread_text(a.link_penetration, 1e3, 2),
        );
    }
    s += &must_show(rows, worlds, results);
    s += "\nConfigurations (each applied to the world's scenario file):\n\n";
    for c in ARM_CONFIGS.iter() {
        s += &format!("- `{}`: `{}`\n", c.name, c.set_text());
    }
    let tip = ARM_CONFIGS
        .iter()
        .position(|c| c.name == "tip+torque")
        .expect("tip+torque is a configuration");
    let failed: Vec<&RunResult> = results
        .iter()
        .filter(|r| r.controller == tip && !r.success)
        .collect();
    s += &format!(
        "\nRuns of `tip+torque` (the new defaults) that did not succeed: {} (every configuration's \
         in runs.csv, scenario files in failures/):\n\n",
        failed.len()
    );
    for r in failed {
        let w = &worlds[r.world];
        s += &format!(
            "- {} ({}, goal {}reachable): {} — {}\n",
            w.name,
            w.family,
            if w.reachable { "" } else { "not " },
            r.termination.as_str(),
            r.detail
        );
    }
    s
}

/// The arm's acceptance criteria on the generated worlds, for each configuration with the
/// limits on, each item counted from the runs: no `diverged`, no limit broken without ending
/// `unsafe`, `unsafe` on at most 1 % of the worlds, at least 95 % of the reachable worlds
/// converged, and every other run `stalled` or `unreachable`.
fn must_show(rows: &[ArmTableRow], worlds: &[World], results: &[RunResult]) -> String {
    let mut s = String::from(
        "\nIssue 16, must-show 1, on the generated worlds, for each configuration with the \
         limits on (`tip+torque` is the new defaults):\n\n\
         | configuration | no `diverged` | no limit broken without `unsafe` | `unsafe` ≤ 1 % of \
         worlds | ≥ 95 % of reachable worlds converge | every other run `stalled` or \
         `unreachable` |\n\
         |---|---|---|---|---|---|\n",
    );
    let mark = |ok: bool| if ok { "holds" } else { "**fails**" };
    for a in rows.iter().filter(|a| a.row.group == "generated") {
        let r = &a.row;
        if a.enforced < r.runs {
            continue;
        }
        let ci = ARM_CONFIGS
            .iter()
            .position(|c| c.name == r.controller)
            .expect("rows are of ARM_CONFIGS");
        let rs: Vec<&RunResult> = results
            .iter()
            .filter(|x| x.controller == ci && !worlds[x.world].canonical)
            .collect();
        let diverged = a.ends[0];
        let unsafe_ = a.ends[1];
        let converged = rs
            .iter()
            .filter(|x| worlds[x.world].reachable && x.success)
            .count();
        let other = rs
            .iter()
            .filter(|x| {
                !x.success
                    && !matches!(
                        x.termination,
                        Termination::Unsafe | Termination::Stalled | Termination::Unreachable
                    )
            })
            .count();
        let pct = |k: usize, n: usize| 100.0 * k as f64 / n.max(1) as f64;
        s += &format!(
            "| {} | {}: {diverged} | {}: {} | {}: {unsafe_}/{} ({:.1} %) | {}: {converged}/{} \
             ({:.1} %) | {}: {other} other |\n",
            r.controller,
            mark(diverged == 0),
            mark(a.broke_without_unsafe == 0),
            a.broke_without_unsafe,
            mark(pct(unsafe_, r.runs) <= 1.0),
            r.runs,
            pct(unsafe_, r.runs),
            mark(pct(converged, r.reachable) >= 95.0),
            r.reachable,
            pct(converged, r.reachable),
            mark(other == 0),
        );
    }
    s
}

/// `runs.csv`: one line per run, with its termination sentence and safety record.
pub fn runs_csv(worlds: &[World], results: &[RunResult]) -> String {
    let mut s = csv_line(
        &[
            "world",
            "family",
            "reachable",
            "configuration",
            "termination",
            "success",
            "t_converged_s",
            "path_length_m",
            "peak_force_n",
            "episodes",
            "contact_lost",
            "contact_samples",
            "spurious_contact_samples",
            "limits_enforced",
            "peak_joint_rate_rad_s",
            "peak_torque_nm",
            "peak_tip_force_n",
            "max_link_penetration_m",
            "broken",
            "termination_detail",
        ]
        .map(String::from),
    );
    for r in results {
        let w = &worlds[r.world];
        let mut f = vec![
            w.name.clone(),
            w.family.clone(),
            w.reachable.to_string(),
            ARM_CONFIGS[r.controller].name.into(),
            r.termination.as_str().into(),
            r.success.to_string(),
            r.t_converged.map(|t| t.to_string()).unwrap_or_default(),
            r.path_length.to_string(),
            r.peak_force.to_string(),
            r.episodes.to_string(),
            r.contact_lost.to_string(),
            r.contact_samples.to_string(),
            r.spurious_samples.to_string(),
        ];
        match &r.arm {
            Some(a) => f.extend([
                a.enforced.to_string(),
                a.joint_rate.to_string(),
                a.torque.to_string(),
                a.tip_force.to_string(),
                a.link_penetration.to_string(),
                a.broken.join(" "),
            ]),
            None => f.extend(std::iter::repeat_n(String::new(), 6)),
        }
        f.push(r.detail.clone());
        s += &csv_line(&f);
    }
    s
}

/// Writes the arm benchmark into `dir` atomically: table.csv, table.md, runs.csv,
/// worlds.csv, failures/, then whatever `extra` adds into the same temporary directory.
pub fn write(
    dir: &Path,
    worlds: &[World],
    results: &[RunResult],
    seed: u64,
    count: u64,
    extra: impl FnOnce(&Path) -> Result<(), OutputError>,
) -> Result<Vec<ArmTableRow>, BenchError> {
    let rows = summarise(worlds, results);
    let files = [
        ("table.csv", table_csv(&rows)),
        ("table.md", table_md(&rows, worlds, results, seed, count)),
        ("runs.csv", runs_csv(worlds, results)),
    ];
    write_files(
        dir,
        worlds,
        results,
        &ARM_CONFIGS,
        &files,
        &super::failure_text,
        extra,
    )?;
    Ok(rows)
}
