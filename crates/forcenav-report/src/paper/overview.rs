//! The sections about all runs together: the table of every run (first in the report),
//! the known-map runs (Sec. 3.1) and the stability monitor's verdicts (last).
//!
//! What it is not: a section of one of the paper's figures (`mobile`, `noise`, `arm`, …).

use super::tables::{e3, fixed_or_dash, regulation_or_dash, Table};
use super::{counted, fig, Ctx, Section};

/// "All runs": one row per run (termination, distances, times, episodes, forces,
/// regulation, Theorem 4).
pub(super) fn all_runs(cx: &Ctx) -> Section {
    let mut all = Table::new(&[
        "scenario",
        "termination",
        "final distance (m)",
        "t converged (s)",
        "episodes",
        "mode switches",
        "peak force (N)",
        "peak penetration (m)",
        "median |f − f_d| per episode > 3 s (N)",
        "Theorem 4",
    ]);
    for r in cx.summaries {
        all.rows.push(vec![
            r.scenario.clone(),
            r.termination.to_string(),
            e3(r.final_distance),
            fixed_or_dash(r.t_converged, 3),
            r.episodes.to_string(),
            r.mode_switches.to_string(),
            format!("{:.3}", r.max_force),
            e3(r.max_penetration),
            regulation_or_dash(cx.get(&r.scenario)),
            match cx
                .get(&r.scenario)
                .and_then(|d| d.stability.as_ref())
                .map(|st| st.theorem4_holds)
            {
                Some(true) => "hold".into(),
                Some(false) => "violated".into(),
                None => "— (no stability.json)".into(),
            },
        ]);
    }
    Section {
        title: "All runs".into(),
        text: vec!["Every built-in scenario run to its full horizon (`stop_at_convergence = false`, so the time axes match the paper's); `t converged` is when the convergence condition first held. Each run's files are under `runs/<name>/`; the figures are drawn from every 10th control sample, and trajectory.csv then keeps every 200th sample (0.2 s) and every mode switch with the rows either side of it, stability.json is gzipped (`forcenav run <name>` writes every row).".into()],
        tables: vec![all],
        figures: vec![],
    }
}

/// Known obstacles in the navigation function (the `known-*` runs), `None` without them.
pub(super) fn known_maps(cx: &Ctx) -> Option<Section> {
    let known = cx.with_prefix("known-");
    if known.is_empty() {
        return None;
    }
    Some(Section {
        title: "Known obstacles in the navigation function (Sec. 3.1)".into(),
        text: known
            .iter()
            .map(|s| {
                format!(
                    "{}: {} ({}, κ = {}).",
                    s.scenario,
                    s.termination,
                    counted(s.episodes, "episode"),
                    s.kappa
                )
            })
            .collect(),
        tables: vec![],
        figures: known
            .iter()
            .map(|s| (fig(&s.scenario, "path"), format!("{}: path", s.scenario)))
            .collect(),
    })
}

/// The stability monitor's verdict on every run.
pub(super) fn verdicts(cx: &Ctx) -> Section {
    Section {
        title: "Stability monitor verdicts".into(),
        text: cx
            .summaries
            .iter()
            .map(|s| format!("{}: {}", s.scenario, s.stability))
            .collect(),
        tables: vec![],
        figures: vec![],
    }
}
