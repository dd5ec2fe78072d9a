//! The presets page: fig05, fig09, fig11, trap-pi and fig12 run a second time under
//! forcenav's recommended controller, `controller={ preset = "default" }` (the whole
//! `[controller]` table replaced by the preset's defaults, exactly as `forcenav bench-nav`'s
//! `default` controller is defined; the arm keeps its `[robot.arm]` table, whose preset keys
//! then take their defaults too), beside the `paper-robust` runs of Section 6 the built-in
//! files select. Per world: both path figures side by side, and a table row per preset with
//! the termination, time to goal, the episode sequence (obstacle hit, slide sign, exit
//! cause), peak force and `contact_lost` exits; a sentence per world says what differs.
//!
//! The default runs are written under `presets/default/<name>/` (not `runs/`, whose every
//! entry the output-hash test pins: the default controller is still being tuned), their
//! figures under `figures/presets/default/<name>/`, each run compacted as `runs/` is.
//!
//! What it is not: the paper-robust runs (the built-ins of `runs/`, read through the
//! report's context) or the benchmark over random worlds (`bench_nav`); it draws no figure of
//! its own (`crate::fig_path`).

use std::path::Path;
use std::time::Instant;

use forcenav_lab::bench_nav::CONTROLLERS;
use forcenav_sim::output::{run_to_dir, OutputError};
use forcenav_sim::scenario::{apply_overrides, builtin, preset};
use forcenav_sim::Model;

use super::tables::{fixed_or_dash, Table};
use super::{compact, counted, fig, io, rep_err, Ctx, Section, REPORT_EVERY};
use crate::{EventRow, RunData};

/// The worlds run under both presets: the canonical mobile worlds and the arm's.
pub const WORLDS: [&str; 5] = [
    "fig05-disk-pi",
    "fig09-maze",
    "fig11-normal-hit",
    "trap-pi",
    "fig12-arm-disk-pi",
];

/// Where the default runs are written, under the report's directory (and their figures
/// under `figures/`).
pub(super) const DIR: &str = "presets/default";

/// The `--set` list that makes the new default from a built-in scenario: `bench-nav`'s
/// `default` controller's, so that the page and the benchmark run the same controller.
///
/// ```
/// assert_eq!(
///     forcenav_report::paper::presets::default_sets(),
///     ["controller={ preset = \"default\" }"]
/// );
/// ```
pub fn default_sets() -> &'static [&'static str] {
    CONTROLLERS
        .iter()
        .find(|c| c.name == "default")
        .map(|c| c.sets)
        .expect("bench-nav defines the default controller")
}

/// The default runs, read back before their directories were compacted.
pub(super) struct PresetRuns {
    runs: Vec<(String, RunData)>,
    /// Runs.
    pub runs_done: u64,
    /// Wall time of compiling, running, reading back, drawing and compacting them (s).
    pub wall_s: f64,
}

/// A scenario error as the output error, naming the run directory it was for.
fn scenario_err(dir: &Path, e: forcenav_sim::scenario::ScenarioError) -> OutputError {
    OutputError::Io {
        path: dir.to_path_buf(),
        source: std::io::Error::other(e.to_string()),
    }
}

/// For each of `models` named in [`WORLDS`] (the report's paper-robust runs), runs its
/// built-in scenario under [`default_sets`] (with the model's `sim.stop_at_convergence`, so
/// that both runs of a world cover the same span: the full horizon in `forcenav paper`) into
/// `tmp/presets/default/<name>`, draws its path figure into
/// `tmp/figures/presets/default/<name>/` and compacts the run directory. No such model: no
/// run.
pub(super) fn run(models: &[Model], tmp: &Path) -> Result<PresetRuns, OutputError> {
    use rayon::prelude::*;
    let t0 = Instant::now();
    let root = tmp.join(DIR);
    let models: Vec<Model> = WORLDS
        .iter()
        .filter_map(|name| models.iter().find(|m| m.spec.name == *name))
        .map(|paper| {
            let name = paper.spec.name.as_str();
            let dir = root.join(name);
            let src = builtin(name).ok_or_else(|| OutputError::Io {
                path: dir.clone(),
                source: std::io::Error::other(format!("no built-in scenario {name}")),
            })?;
            let mut set = vec![format!(
                "sim.stop_at_convergence={}",
                paper.spec.sim.stop_at_convergence
            )];
            set.extend(default_sets().iter().map(|s| s.to_string()));
            apply_overrides(src, &set)
                .and_then(|s| s.compile())
                .map_err(|e| scenario_err(&dir, e))
        })
        .collect::<Result<_, _>>()?;
    let runs: Vec<(String, RunData)> = models
        .par_iter()
        .map(|m| {
            let name = m.spec.name.clone();
            let dir = root.join(&name);
            run_to_dir(m, &dir, REPORT_EVERY, false)?;
            let r = crate::load_run(&dir).map_err(rep_err)?;
            let figs = tmp.join("figures").join(DIR).join(&name);
            std::fs::create_dir_all(&figs).map_err(io(&figs))?;
            crate::fig_path(&r, &figs, "path").map_err(rep_err)?;
            let modes: Vec<crate::Mode> = r.rows.iter().map(|x| x.mode).collect();
            let keep = compact::kept_rows(&modes, compact::COMPACT_STRIDE);
            compact::compact_run(&dir, &keep, r.rows.len())?;
            Ok((name, r))
        })
        .collect::<Result<_, OutputError>>()?;
    Ok(PresetRuns {
        runs_done: runs.len() as u64,
        runs,
        wall_s: t0.elapsed().as_secs_f64(),
    })
}

/// One episode as the page describes it.
#[derive(Clone, Debug, PartialEq)]
struct Step {
    /// Index of the obstacle nearest the hit point (true geometry).
    obstacle: usize,
    /// Its kind (`disk`, `group`, …).
    kind: &'static str,
    /// Slide sign s (τ = s·R(90°)η).
    sign: f64,
    /// Whether s came from the tie-break.
    tie: bool,
    /// Exit cause as logged.
    cause: String,
}

/// The episode sequence of run `r`: for each hit, the obstacle nearest to it.
fn sequence(r: &RunData) -> Vec<Step> {
    let shapes: Vec<_> = r
        .spec
        .world
        .obstacles
        .iter()
        .map(crate::geometry::shape_of)
        .collect();
    r.events
        .iter()
        .map(|e: &EventRow| {
            let (obstacle, kind) = shapes
                .iter()
                .map(|s| crate::geometry::sdf(s, e.x_hit.x, e.x_hit.y))
                .enumerate()
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(k, _)| (k, shapes[k].kind()))
                .unwrap_or((usize::MAX, "none"));
            Step {
                obstacle,
                kind,
                sign: e.slide_sign,
                tie: e.tie_break,
                cause: e.exit_cause.to_string(),
            }
        })
        .collect()
}

/// "0 disk +1 → guard; 1 group +1 → guard" (tie-break marked).
fn sequence_cell(seq: &[Step]) -> String {
    if seq.is_empty() {
        return "none".into();
    }
    seq.iter()
        .map(|s| {
            format!(
                "{} {} {}{} → {}",
                s.obstacle,
                s.kind,
                if s.sign < 0.0 { "−1" } else { "+1" },
                if s.tie { " (tie-break)" } else { "" },
                s.cause
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// `contact_lost` exits of run `r`.
fn contact_lost(r: &RunData) -> usize {
    r.events
        .iter()
        .filter(|e| e.exit_cause.as_str() == "contact_lost")
        .count()
}

/// "hold" / "violated" / "—" for the run's Theorem 4 conditions.
fn theorem4(r: &RunData) -> &'static str {
    match r.stability.as_ref().map(|s| s.theorem4_holds) {
        Some(true) => "hold",
        Some(false) => "violated",
        None => "—",
    }
}

/// The table row of run `r` under `preset`.
fn row(world: &str, preset: &str, r: &RunData) -> Vec<String> {
    let s = &r.summary;
    vec![
        world.to_string(),
        preset.to_string(),
        s.termination.to_string(),
        fixed_or_dash(s.t_converged, 2),
        sequence_cell(&sequence(r)),
        format!("{:.3}", s.max_force),
        format!("{}/{}", contact_lost(r), r.events.len()),
        theorem4(r).to_string(),
    ]
}

/// What differs between the paper-robust run `a` and the default run `b` of `world`.
fn comparison(world: &str, a: &RunData, b: &RunData) -> String {
    let (sa, sb) = (sequence(a), sequence(b));
    let seq = if sa == sb {
        format!(
            "the same episode sequence ({})",
            counted(sa.len(), "episode")
        )
    } else {
        format!(
            "A DIFFERENT EPISODE SEQUENCE (paper-robust: {}; default: {})",
            sequence_cell(&sa),
            sequence_cell(&sb)
        )
    };
    let time = match (a.summary.t_converged, b.summary.t_converged) {
        (Some(ta), Some(tb)) => format!(
            "converges at {tb:.2} s instead of {ta:.2} s ({} s)",
            format!("{:+.2}", tb - ta).replace('-', "−")
        ),
        _ => format!(
            "ends `{}` (paper-robust: `{}`)",
            b.summary.termination, a.summary.termination
        ),
    };
    let hit = |r: &RunData| r.events.first().map(|e| format!("{:.4}", e.speed_hit));
    let impact = match (hit(a), hit(b)) {
        (Some(ha), Some(hb)) if ha == hb => format!(", first impact at the same {hb} m/s"),
        (Some(ha), Some(hb)) => format!(", first impact at {hb} m/s instead of {ha} m/s"),
        _ => String::new(),
    };
    let lost = match (contact_lost(a), contact_lost(b)) {
        (0, 0) => "no `contact_lost` exit under either preset".to_string(),
        (la, lb) if la == lb => format!("{} under both", counted(la, "`contact_lost` exit")),
        (la, lb) => format!(
            "{} (paper-robust: {la})",
            counted(lb, "`contact_lost` exit")
        ),
    };
    let monitor = if theorem4(a) == theorem4(b) {
        String::new()
    } else {
        format!(
            "; the stability monitor's Theorem 4 conditions {} under the default ({} under paper-robust), V_c at the contact entries {} (paper-robust: {}): {}",
            theorem4(b),
            theorem4(a),
            v_c_entries(b),
            v_c_entries(a),
            b.summary.stability
        )
    };
    format!(
        "{world}: under the default, {seq}; it {time}; peak force {:.3} N instead of {:.3} N{impact}; {lost}{monitor}.",
        b.summary.max_force, a.summary.max_force,
    )
}

/// The value of the dotted `key` in the resolved scenario `spec` (as JSON), `None` when it
/// has no such key (a point robot's `robot.arm.*`).
fn spec_value(spec: &serde_json::Value, key: &str) -> Option<String> {
    let v = key.split('.').try_fold(spec, |v, k| v.get(k))?;
    Some(match v {
        serde_json::Value::String(s) => s.clone(),
        other => other.to_string(),
    })
}

/// Each preset key ([`preset::governed_keys`]) whose value differs between the resolved
/// scenarios of runs `a` and `b`, as "`key` a → b".
fn differing_keys(a: &RunData, b: &RunData) -> Vec<String> {
    let (Ok(ja), Ok(jb)) = (serde_json::to_value(&a.spec), serde_json::to_value(&b.spec)) else {
        return Vec::new();
    };
    preset::governed_keys()
        .into_iter()
        .filter_map(|k| {
            let (va, vb) = (spec_value(&ja, k), spec_value(&jb, k));
            (va != vb).then(|| {
                let show = |v: Option<String>| v.unwrap_or_else(|| "unset".into());
                format!("`{k}` {} → {}", show(va), show(vb))
            })
        })
        .collect()
}

/// V_c at each contact entry of run `r`, "a, b, …" (—" without stability.json).
fn v_c_entries(r: &RunData) -> String {
    r.stability
        .as_ref()
        .map(|s| {
            s.v_c_entries
                .iter()
                .map(|e| format!("{:.3e} at {:.2} s", e.value, e.t))
                .collect::<Vec<_>>()
                .join(", ")
        })
        .unwrap_or_else(|| "—".into())
}

/// The page: what was run, the table, a sentence and the two path figures per world.
/// Worlds missing from either set of runs are left out; `None` when that leaves none.
pub(super) fn section(cx: &Ctx, p: &PresetRuns, dir: &Path) -> Option<Section> {
    let sets = default_sets()
        .iter()
        .map(|s| format!("`--set {s}`"))
        .collect::<Vec<_>>()
        .join(" ");
    let pairs: Vec<(&str, &RunData, &RunData)> = WORLDS
        .iter()
        .filter_map(|w| {
            let b = p.runs.iter().find(|(n, _)| n == w).map(|x| &x.1)?;
            Some((*w, cx.get(w)?, b))
        })
        .collect();
    if pairs.is_empty() {
        return None;
    }
    let names: Vec<&str> = pairs.iter().map(|x| x.0).collect();
    let mut diffs: Vec<String> = Vec::new();
    for (_, a, b) in &pairs {
        for d in differing_keys(a, b) {
            if !diffs.contains(&d) {
                diffs.push(d);
            }
        }
    }
    let mut text = vec![format!(
        "The Section 6 runs above use the `paper-robust` preset that every built-in scenario file selects. Here {} run a second time under forcenav's recommended controller, {sets} over the built-in file, over the same span as the runs above. The default runs' files are under `{DIR}/<name>/` (compacted like `runs/`); `forcenav run <name> --set '{}'` writes the same. Episode sequence: per episode, the obstacle nearest the hit point (index in the file, kind), the slide sign s (τ = s·R(90°)η) and the exit cause.",
        names.join(", "),
        default_sets().join("' --set '"),
    )];
    text.push(if diffs.is_empty() {
        "The two presets resolve every preset key of these runs alike.".to_string()
    } else {
        format!(
            "What the presets resolve differently in these runs (key: paper-robust → default, from each run's resolved scenario): {}.",
            diffs.join("; ")
        )
    });
    let mut t = Table::new(&[
        "world",
        "preset",
        "termination",
        "time to goal (s)",
        "episodes: obstacle, slide sign → exit",
        "peak force (N)",
        "contact_lost / episodes",
        "Theorem 4",
    ]);
    // Per world: what differs, then the two path figures side by side.
    let mut blocks = Vec::new();
    for &(w, a, b) in &pairs {
        t.rows.push(row(w, "paper-robust", a));
        t.rows.push(row(w, "default", b));
        blocks.push(comparison(w, a, b));
        let left = fig(w, "path");
        let right = format!("{DIR}/{w}/path");
        let exists = |base: &str| dir.join("figures").join(format!("{base}.png")).exists();
        if exists(&left) && exists(&right) {
            blocks.push(format!(
                "![{w}: paper-robust](figures/{left}.png) ![{w}: default](figures/{right}.png)\n\n*{w}: the path under paper-robust (left, as in Section 6) and under the default (right); contact in red, hits ▲, exits ○*"
            ));
        }
    }
    text.push(t.md());
    text.extend(blocks);
    Some(Section {
        title: "Presets: the new default beside paper-robust".into(),
        text,
        tables: vec![],
        figures: vec![],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A scratch directory under the system's temporary folder.
    fn scratch(what: &str) -> std::path::PathBuf {
        let d =
            std::env::temp_dir().join(format!("forcenav-presets-{what}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    /// The page as `write_report` builds it, for the paper-robust built-ins `models`: their
    /// runs and path figures, the default runs, the section, report.md and index.html.
    fn page(models: &[Model], dir: &Path) -> (Option<Section>, PresetRuns, String, String) {
        let summaries = super::super::run_models(models, dir).unwrap();
        let runs: Vec<(String, RunData)> = summaries
            .iter()
            .map(|s| {
                let r = crate::load_run(&dir.join("runs").join(&s.scenario)).unwrap();
                let out = dir.join("figures").join(&s.scenario);
                crate::fig_path(&r, &out, "path").unwrap();
                (s.scenario.clone(), r)
            })
            .collect();
        let p = run(models, dir).unwrap();
        let cx = Ctx {
            summaries: &summaries,
            runs: &runs,
            figs: dir.join("figures"),
        };
        let sec = section(&cx, &p, dir);
        let md = super::super::markdown::report(dir, sec.as_slice());
        let html = super::super::html::page(&md, dir);
        (sec, p, md, html)
    }

    #[test]
    fn the_page_shows_each_world_under_both_presets_with_its_paths_side_by_side() {
        // The whole page: fig05, fig09, fig11, trap-pi and fig12 under the new default
        // beside paper-robust. Runs stop at convergence here (the report runs full horizons).
        let dir = scratch("page");
        let models: Vec<Model> = WORLDS
            .iter()
            .map(|n| {
                apply_overrides(builtin(n).unwrap(), &[])
                    .unwrap()
                    .compile()
                    .unwrap()
            })
            .collect();
        let (sec, p, md, html) = page(&models, &dir);
        let sec = sec.expect("a page");
        assert_eq!(p.runs_done, 5);

        // The default runs: under presets/default/<name>/, the preset and the caller's
        // stop_at_convergence in their resolved scenario, compacted as runs/ is.
        for (name, r) in &p.runs {
            let d = dir.join(DIR).join(name);
            let s = crate::load_run(&d).unwrap();
            assert_eq!(s.spec.controller.preset.as_str(), "default", "{name}");
            assert!(s.spec.sim.stop_at_convergence, "{name}");
            assert!(s.rows.len() < r.rows.len(), "{name}: compacted");
            assert!(d.join("stability.json.gz").is_file(), "{name}");
            assert!(dir
                .join("figures")
                .join(DIR)
                .join(name)
                .join("path.svg")
                .is_file());
        }

        // The table: two rows per world, paper-robust then default, each converged with the
        // episode sequence the runs logged (tests/integration/presets_episodes.rs asserts docs/scenarios.md's).
        let table: Vec<Vec<&str>> = md
            .lines()
            .filter(|l| l.starts_with("| ") && !l.starts_with("| world"))
            .map(|l| l.trim_matches('|').split(" | ").map(str::trim).collect())
            .collect();
        assert_eq!(table.len(), 10, "{md}");
        for (k, w) in WORLDS.iter().enumerate() {
            for (j, preset) in ["paper-robust", "default"].iter().enumerate() {
                let row = &table[2 * k + j];
                assert_eq!(
                    (row[0], row[1], row[2]),
                    (*w, *preset, "converged"),
                    "{row:?}"
                );
                let t: f64 = row[3].parse().unwrap();
                assert!(t > 10.0 && t < 150.0, "{row:?}");
                let r = if j == 0 {
                    &runs_of(&dir, w)
                } else {
                    &p.runs.iter().find(|x| x.0 == *w).unwrap().1
                };
                assert_eq!(row[4], sequence_cell(&sequence(r)), "{row:?}");
                assert_eq!(row[6], format!("{}/{}", contact_lost(r), r.events.len()));
            }
        }
        let fig05 = "0 disk +1 → guard; 1 smooth_union +1 → guard";
        assert_eq!((table[0][4], table[1][4]), (fig05, fig05));
        assert_eq!(table[4][4], "0 disk +1 (tie-break) → guard");
        assert!(
            table[7][4].contains("1 smooth_union −1 → guard"),
            "{:?}",
            table[7]
        );

        // A sentence per world saying whether the sequence is the same.
        for w in &WORLDS[..4] {
            assert!(
                sec.text.iter().any(|t| t.starts_with(&format!(
                    "{w}: under the default, the same episode sequence"
                ))),
                "{w}: {md}"
            );
        }
        // What the presets resolve differently, from the runs' scenarios: field.v_max is 0
        // under paper-robust (PAPER_ROBUST) and the spec's default under the new default.
        let v_max = forcenav_sim::scenario::FieldSpec::default().v_max;
        assert!(v_max > 0.0);
        assert!(
            md.contains(&format!("`field.v_max` 0.0 → {}", serde_json::json!(v_max))),
            "{md}"
        );

        // Both paths of each world side by side in index.html, inline SVG.
        assert_eq!(html.matches("<div class=\"figrow\">").count(), 5, "{html}");
        for w in WORLDS {
            assert!(md.contains(&format!(
                "![{w}: paper-robust](figures/{w}/path.png) ![{w}: default](figures/{DIR}/{w}/path.png)"
            )));
            assert!(html.contains(&format!("<figcaption>{w}: default</figcaption>")));
        }
        assert!(!html.contains("<img"), "every figure inline");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// The paper-robust run `name` read back from `dir/runs`.
    fn runs_of(dir: &Path, name: &str) -> RunData {
        crate::load_run(&dir.join("runs").join(name)).unwrap()
    }

    #[test]
    fn no_paper_robust_run_of_the_worlds_no_page() {
        // write_report(&[], …) (the gain-map test) runs none of the default runs.
        let dir = scratch("none");
        let (sec, p, md, _) = page(&[], &dir);
        assert!(sec.is_none());
        assert_eq!(p.runs_done, 0);
        assert!(!md.contains("Presets"));
        assert!(!dir.join(DIR).exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
