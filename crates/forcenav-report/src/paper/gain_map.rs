//! The gain-map section: the sweep `examples/sweeps/gain-map.toml` — fig05's world
//! with the literal contact law (10) (`controller.contact_recovery = "none"`,
//! `controller.curvature = "none"`) over an 8 × 8 grid of K_I × K_F spanning the boundary of
//! (23) K_F > K_I + K_D/K — run into `sweeps/gain-map/` (its sweep.json, runs.csv and
//! summary.json; no per-run trajectories), its two heat maps (spurious-contact share and
//! termination, (23) dashed on both) and a paragraph written from summary.json and runs.csv
//! on where the literal law keeps contact.
//!
//! The files under `sweeps/gain-map/` are the sweep engine's own, so they are identical from
//! run to run apart from runs.csv's `wall_s` column; the sweep's wall time is returned to the
//! caller (the CLI prints it) and is not written into the report.
//!
//! What it is not: the sweep engine (`forcenav_lab::sweep`), the heat maps
//! (`crate::fig_sweep_heatmaps`) or the sweep command (`forcenav sweep` in forcenav-cli).

use std::path::{Path, PathBuf};
use std::time::Instant;

use forcenav_lab::sweep::file::Parsed;
use forcenav_lab::sweep::journal::{self, Rows};
use forcenav_lab::sweep::{self, Build, ExecOptions, Plan, SweepError, SweepSummary};
use forcenav_sim::output::OutputError;

use super::{counted, rep_err, Ctx, Section};

/// The sweep file, as shipped in `examples/sweeps/`.
const SWEEP_TEXT: &str = include_str!("../../../../examples/sweeps/gain-map.toml");

/// The sweep file's name as stored in sweep.json (and the anchor of a relative `base`; its
/// base is a built-in, so nothing is read from disk).
const SWEEP_FILE: &str = "examples/sweeps/gain-map.toml";

/// Where the sweep is written, under the report's directory.
pub(super) const SWEEP_DIR: &str = "sweeps/gain-map";

/// Base names of the two heat maps under figures/.
const FIG_DIR: &str = "gain-map";

/// The gain map as run: its plan, and the sweep's wall time.
pub(super) struct GainMap {
    plan: Plan,
    /// Wall time of parsing, compiling and running the sweep (s).
    pub wall_s: f64,
    /// Runs in the sweep.
    pub runs: u64,
}

/// A sweep error as the output error on `path`.
fn sweep_err(path: &Path) -> impl FnOnce(SweepError) -> OutputError + '_ {
    move |e| OutputError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(e.to_string()),
    }
}

/// Runs the gain-map sweep into `tmp/sweeps/gain-map` on `threads` threads (the runs.csv
/// journal, then runs.csv in index order and summary.json), stamped with `build`.
pub(super) fn run(tmp: &Path, build: &Build, threads: usize) -> Result<GainMap, OutputError> {
    let t0 = Instant::now();
    let dir = tmp.join(SWEEP_DIR);
    let plan = Plan::from_parsed(
        Parsed::from_text(Path::new(SWEEP_FILE), SWEEP_TEXT.to_string())
            .map_err(sweep_err(&dir))?,
    )
    .map_err(sweep_err(&dir))?;
    let opts = ExecOptions {
        threads,
        shard: None,
        resume: false,
        keep_runs: None,
    };
    let rep = sweep::execute(&plan, &dir, &opts, build, &|_, _| {}).map_err(sweep_err(&dir))?;
    if !rep.summary_written {
        return Err(OutputError::Io {
            path: dir,
            source: std::io::Error::other("the gain-map sweep finished without summary.json"),
        });
    }
    // The advisory lock file holds the writer's PID: not part of the report.
    let lock = dir.join(".sweep.lock");
    std::fs::remove_file(&lock).map_err(super::io(&lock))?;
    Ok(GainMap {
        runs: plan.total(),
        plan,
        wall_s: t0.elapsed().as_secs_f64(),
    })
}

/// "a–b" with `digits` decimals, or one number when they print the same.
fn range(xs: impl IntoIterator<Item = f64>, digits: usize) -> String {
    let (lo, hi) = xs
        .into_iter()
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| {
            (l.min(x), h.max(x))
        });
    if lo > hi {
        return "—".into();
    }
    let (a, b) = (format!("{lo:.digits$}"), format!("{hi:.digits$}"));
    if a == b {
        a
    } else {
        format!("{a}–{b}")
    }
}

/// What the paragraph is computed from, per grid point: whether it meets (23), whether
/// every run of it kept contact.
struct PointVerdict {
    meets_23: bool,
    keeps_contact: bool,
}

/// Whether the runs.csv row `r` kept contact: it converged, or it had contact episodes and
/// every one of them ended by the guard G_c (none lost, none running out the horizon).
fn kept_contact(rows: &Rows, r: &[String]) -> bool {
    let n = |c: &str| rows.get(r, c).and_then(|s| s.parse::<u64>().ok());
    rows.get(r, "termination") == Some("converged")
        || matches!((n("episodes"), n("guard_exits")), (Some(e), Some(g)) if e > 0 && g == e)
}

/// The verdict of every grid point of `plan` from its runs in `rows` (index i belongs to
/// grid point (i / seeds) mod G; the plan has no `[worlds]`).
fn verdicts(plan: &Plan, rows: &Rows) -> Vec<PointVerdict> {
    let g_count = plan.grid_points();
    let mut keeps = vec![true; g_count];
    for (&i, r) in &rows.rows {
        let (_, g, _) = plan.decode(i);
        keeps[g] &= kept_contact(rows, r);
    }
    keeps
        .into_iter()
        .enumerate()
        .map(|(g, keeps_contact)| {
            let s = &plan.points[g].model.supervisor;
            PointVerdict {
                meets_23: s.k_f > s.k_i + s.k_d_contact / s.stiffness,
                keeps_contact,
            }
        })
        .collect()
}

/// The sentence on where the literal law keeps contact, from the verdicts.
fn where_sentence(v: &[PointVerdict]) -> String {
    let meet = v.iter().filter(|p| p.meets_23).count();
    let brk = v.len() - meet;
    let keep_meet = v.iter().filter(|p| p.meets_23 && p.keeps_contact).count();
    let keep_brk = v.iter().filter(|p| !p.meets_23 && p.keeps_contact).count();
    let keep = keep_meet + keep_brk;
    if keep == 0 {
        format!(
            "The literal law keeps contact **nowhere** on this grid: at none of the {} meeting (23) and none of the {} breaking it.",
            counted(meet, "point"),
            counted(brk, "point")
        )
    } else if keep_meet == meet && keep_brk == 0 {
        format!(
            "The literal law keeps contact exactly where (23) holds: at all {} meeting it and at none of the {} breaking it.",
            counted(meet, "point"),
            counted(brk, "point")
        )
    } else if keep == v.len() {
        format!(
            "The literal law keeps contact at every one of the {}, on both sides of (23).",
            counted(v.len(), "point")
        )
    } else {
        format!(
            "The literal law keeps contact at {keep} of the {}: {keep_meet} of the {meet} meeting (23) and {keep_brk} of the {brk} breaking it.",
            counted(v.len(), "point")
        )
    }
}

/// The gain-map section from the finished sweep `gm` in `tmp/sweeps/gain-map` (writes
/// figures/gain-map/heatmap-spurious and heatmap-termination).
pub(super) fn section(cx: &Ctx, tmp: &Path, gm: &GainMap) -> Result<Section, OutputError> {
    let dir = tmp.join(SWEEP_DIR);
    let summary: SweepSummary = crate::load_sweep_summary(&dir).map_err(rep_err)?;
    let runs_path = dir.join("runs.csv");
    let rows = journal::read(&runs_path).map_err(sweep_err(&runs_path))?;
    let out: PathBuf = cx.figs.join(FIG_DIR);
    std::fs::create_dir_all(&out).map_err(super::io(&out))?;
    crate::fig_sweep_heatmaps(
        &summary,
        &out,
        "Gain map, literal law (10)",
        &crate::gain_boundary(&gm.plan),
    )
    .map_err(rep_err)?;

    let plan = &gm.plan;
    let sup = &plan.points[0].model.supervisor;
    let dims: Vec<String> = plan.values.iter().map(|v| v.len().to_string()).collect();
    let v = verdicts(plan, &rows);
    let num = |r: &[String], c: &str| {
        rows.get(r, c)
            .and_then(|s| s.parse::<f64>().ok())
            .unwrap_or(f64::NAN)
    };
    let all_rows: Vec<&Vec<String>> = rows.rows.values().collect();
    let col = |c: &str| -> Vec<f64> { all_rows.iter().map(|r| num(r, c)).collect() };
    let sum_col = |c: &str| col(c).into_iter().filter(|x| x.is_finite()).sum::<f64>() as u64;
    let true_contact = all_rows
        .iter()
        .map(|r| num(r, "contact_time") - num(r, "spurious_contact_time"));
    let shares: Vec<f64> = summary
        .points
        .iter()
        .filter_map(|p| p.stats.spurious_contact_share)
        .map(|s| 100.0 * s)
        .collect();
    let terms: Vec<String> = summary
        .overall
        .terminations
        .iter()
        .map(|(t, n)| format!("`{t}` {n}"))
        .collect();
    let terminations = if summary.overall.terminations.len() == 1 {
        format!(
            "every run ends `{}`",
            summary.overall.terminations.keys().next().map_or("", |s| s)
        )
    } else {
        format!("the runs end {}", terms.join(", "))
    };
    let ttg = match &summary.overall.time_to_goal {
        Some(q) => format!(
            "; the converged ones reach the goal in {}–{} s (median {:.2} s)",
            format_args!("{:.2}", q.min),
            format_args!("{:.2}", q.max),
            q.median
        ),
        None => String::new(),
    };
    let episodes = range(col("episodes"), 0);
    let episodes = format!(
        "{episodes} {}",
        if episodes == "1" {
            "episode"
        } else {
            "episodes"
        }
    );
    let no_share = summary.points.len() - shares.len();
    let text = vec![
        format!(
            "Fig. 5's world with the literal contact law (10) — `controller.contact_recovery = \"none\"`, `controller.curvature = \"none\"` — over the {} grid of K_I × K_F (`{SWEEP_FILE}`, {}, {}; its sweep.json, runs.csv and summary.json are in `{SWEEP_DIR}/`). The gain condition (23) K_F > K_I + K_D/K, with K_D = {} 1/s and K = {:e} N/m (K_D/K = {}), is the dashed line: {} of the {} meet it (above the line), {} break it.",
            dims.join(" × "),
            counted(summary.runs as usize, "run"),
            if summary.seeds == 1 {
                "one per grid point".to_string()
            } else {
                format!("{} noise seeds per grid point", summary.seeds)
            },
            sup.k_d_contact,
            sup.stiffness,
            sup.k_d_contact / sup.stiffness,
            v.iter().filter(|p| p.meets_23).count(),
            counted(v.len(), "grid point"),
            v.iter().filter(|p| !p.meets_23).count(),
        ),
        format!(
            "A run keeps contact when it converges or when every one of its contact episodes ends by the guard G_c. {} Measured: {terminations}{ttg}, after {} s simulated; {episodes} per run, {} guard exits and {} contact-lost exits in all; peak force {} N (f_d = {} N); true contact {} s per run, while {} % of each point's contact-mode time is spent without contact{}.",
            where_sentence(&v),
            range(col("sim_time"), 1),
            sum_col("guard_exits"),
            sum_col("contact_lost_exits"),
            range(col("peak_force"), 1),
            sup.f_d,
            range(true_contact, 2),
            range(shares.iter().copied(), 1),
            if no_share > 0 {
                format!(" ({} without any contact)", counted(no_share, "point"))
            } else {
                String::new()
            }
        ),
    ];
    Ok(Section {
        title: "Gain map of the literal law".into(),
        text,
        tables: Vec::new(),
        figures: vec![
            (
                format!("{FIG_DIR}/heatmap-spurious"),
                "Share of contact-mode time without true contact per (K_I, K_F); (23) dashed"
                    .into(),
            ),
            (
                format!("{FIG_DIR}/heatmap-termination"),
                "Termination per (K_I, K_F); (23) dashed".into(),
            ),
        ],
    })
}

#[cfg(test)]
mod tests {
    use super::{range, where_sentence, PointVerdict};

    #[test]
    fn range_prints_one_number_when_the_ends_agree() {
        assert_eq!(range([1.0, 2.0, 1.5], 1), "1.0–2.0");
        assert_eq!(range([1.04, 1.01], 1), "1.0");
        assert_eq!(range([f64::NAN], 1), "—");
    }

    fn v(meets_23: bool, keeps_contact: bool) -> PointVerdict {
        PointVerdict {
            meets_23,
            keeps_contact,
        }
    }

    #[test]
    fn the_sentence_follows_the_verdicts() {
        let s = where_sentence(&[v(true, false), v(false, false)]);
        assert!(
            s.contains("nowhere") && s.contains("1 point meeting"),
            "{s}"
        );
        let s = where_sentence(&[v(true, true), v(true, true), v(false, false)]);
        assert!(s.contains("exactly where (23) holds"), "{s}");
        let s = where_sentence(&[v(true, true), v(false, true)]);
        assert!(s.contains("every one of the 2 points"), "{s}");
        let s = where_sentence(&[v(true, true), v(true, false), v(false, true)]);
        assert!(
            s.contains("at 2 of the 3 points: 1 of the 2 meeting (23) and 1 of the 1"),
            "{s}"
        );
    }
}
