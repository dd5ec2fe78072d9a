//! "In three dimensions": the runs in space (each built-in or listed scenario whose start and
//! goal have three components), one section to introduce them and one per run — its
//! figures (the four-panel path, the contact force, the coordinates), its episodes (hit and
//! exit times, points and causes, the guard's terms), and the stability monitor's verdict.
//!
//! What it is not: it runs nothing (`write_report` runs the models in space beside the planar
//! ones, draws the figures and writes the viewer pages beforehand); the planar sections
//! never see these runs.

use forcenav_control::math::Vec3;

use super::tables::{fixed_or_dash, regulation_cell, Table};
use super::{counted, fig, guard_sentence, Section};
use crate::space::obstacles;
use crate::RunData;

/// A point as "(x, y, z)" with 4 decimals (m).
fn xyz(p: Vec3) -> String {
    format!("({:.4}, {:.4}, {:.4})", p.x, p.y, p.z)
}

/// How many distinct obstacles the run's hit points lie on: for each hit, the obstacle of
/// least signed distance.
fn obstacles_touched(r: &RunData<3>) -> usize {
    let Ok(shapes) = obstacles(&r.spec) else {
        return 0;
    };
    let mut hit: Vec<usize> = r
        .events
        .iter()
        .filter_map(|e| {
            shapes
                .iter()
                .map(|s| s.signed_distance(e.x_hit))
                .enumerate()
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(k, _)| k)
        })
        .collect();
    hit.sort_unstable();
    hit.dedup();
    hit.len()
}

/// The episodes of a run in space: one row each.
fn episode_table(r: &RunData<3>) -> Table {
    let mut t = Table::new(&[
        "episode",
        "t_hit (s)",
        "x_h (m)",
        "t_exit (s)",
        "x_e (m)",
        "φ(x_h)",
        "φ(x_e)",
        "−∇φ(x_e)ᵀη",
        "exit cause",
    ]);
    for e in &r.events {
        t.rows.push(vec![
            e.episode.to_string(),
            format!("{:.3}", e.t_hit),
            xyz(e.x_hit),
            fixed_or_dash(e.t_exit, 3),
            e.x_exit.map_or_else(|| "—".into(), xyz),
            format!("{:.5e}", e.phi_hit),
            e.phi_exit
                .map_or_else(|| "—".into(), |p| format!("{p:.5e}")),
            e.neg_grad_dot_eta_exit
                .map_or_else(|| "—".into(), |g| format!("{g:.4e}")),
            e.exit_cause.to_string(),
        ]);
    }
    t
}

/// The sections about the runs in space `runs` (name, run read back, in run order): an
/// introduction, then one per run; none without runs.
pub(super) fn sections(runs: &[(String, RunData<3>)]) -> Vec<Section> {
    if runs.is_empty() {
        return Vec::new();
    }
    let names: Vec<String> = runs.iter().map(|(n, _)| format!("`{n}`")).collect();
    let mut out = vec![Section {
        title: "In three dimensions".into(),
        text: vec![
            format!(
                "The point robot in space: a scenario whose start and goal have three components runs the same hybrid controller with a 3-axis force sensor, sliding along the obstacle's surface, and the same guards decide its exits. {} in space, run to the full horizon: {}.",
                counted(runs.len(), "run"),
                names.join(", ")
            ),
            "For each run: its path in four panels — the top (x–y), front (x–z) and side (y–z) projections on equal axes, the obstacles as the exact outlines of their members (a group drawn as its members, without the fillets its blend adds at their joins), and a perspective view whose faces are painted far to near and in which the path is dashed where an obstacle hides it from the camera — then the contact force against f_d and the coordinates x, y and z, contact shaded. `animations/<name>.html` plays the run in an interactive 3-D view: drag to orbit, wheel or pinch to zoom, the time slider to scrub.".into(),
        ],
        tables: vec![],
        figures: vec![],
    }];
    out.extend(runs.iter().map(|(name, r)| run_section(name, r)));
    out
}

/// The section of one run in space.
fn run_section(name: &str, r: &RunData<3>) -> Section {
    let s = &r.summary;
    let start = &r.spec.start;
    let mut text = vec![format!(
        "{} The robot starts at ({}) and touches {} in {}: {}{} (final distance {:.2e} m, peak contact force {:.3} N, peak penetration {:.2e} m).",
        r.spec.description.trim().trim_end_matches('.').to_string() + ".",
        start
            .iter()
            .map(|c| format!("{c}"))
            .collect::<Vec<_>>()
            .join(", "),
        counted(obstacles_touched(r), "obstacle"),
        counted(r.events.len(), "contact episode"),
        s.termination,
        s.t_converged
            .map(|t| format!(" at t = {t:.2} s"))
            .unwrap_or_default(),
        s.final_distance,
        s.max_force,
        s.max_penetration
    )];
    text.push(guard_sentence(r));
    text.push(format!(
        "Median |f − f_d| over the second half of each episode longer than 3 s: {} N (f_d = {} N). The animation: `animations/{name}.html`.",
        regulation_cell(r),
        r.spec.controller.f_d
    ));
    text.push(format!("Stability monitor: {}", s.stability));
    let f = |kind: &str, caption: String| (fig(name, kind), caption);
    Section {
        title: format!("In three dimensions: {name}"),
        text,
        tables: vec![episode_table(r)],
        figures: vec![
            f(
                "path3d",
                format!("{name}: the path in space — top, front and side views and a perspective; contact in red, hits ▲, exits ○"),
            ),
            f("force", format!("{name}: contact force with f_d")),
            f(
                "coordinates",
                format!("{name}: x, y and z against time, contact shaded"),
            ),
        ],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// fig05-3d run (every 10th row) into a temporary directory and read back.
    fn fig05_3d() -> RunData<3> {
        let root = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../scenarios/space/fig05-3d.toml"
        );
        let text = std::fs::read_to_string(root).unwrap();
        let model = forcenav_sim::scenario::apply_overrides(&text, &[])
            .unwrap()
            .compile()
            .unwrap();
        let dir = std::env::temp_dir().join(format!("forcenav-paper-space-{}", std::process::id()));
        forcenav_sim::output::run_summary_to_dir(&model, &dir, 10, true).unwrap();
        let run = crate::load_run3(&dir).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        run
    }

    #[test]
    fn sections_of_a_run_in_space() {
        assert!(sections(&[]).is_empty());
        let r = fig05_3d();
        let secs = sections(&[("fig05-3d".to_string(), r)]);
        assert_eq!(secs.len(), 2);
        assert_eq!(secs[0].title, "In three dimensions");
        assert!(
            secs[0].text[0].contains("1 run in space") && secs[0].text[0].contains("`fig05-3d`")
        );
        let s = &secs[1];
        assert_eq!(s.title, "In three dimensions: fig05-3d");
        let text = s.text.join("\n");
        for want in [
            "The robot starts at (0.6, 0.25, 0.05) and touches 2 obstacles in 2 contact episodes: converged at t = 50.36 s",
            "2 of 2 episodes ended by the guard G_c (33b), each with φ(x_e) < φ(x_h)",
            "animations/fig05-3d.html",
            "Stability monitor: Theorem 4 conditions hold",
        ] {
            assert!(text.contains(want), "lacks {want:?}:\n{text}");
        }
        let t = &s.tables[0];
        assert_eq!(t.rows.len(), 2);
        assert_eq!(t.head[8], "exit cause");
        assert!(t.rows.iter().all(|row| row[8] == "guard"), "{:?}", t.rows);
        // The hit on the sphere, to 4 decimals.
        assert!(
            t.rows[0][2].starts_with("(0.5482, 0.3288, 0.0387)"),
            "{}",
            t.rows[0][2]
        );
        let figs: Vec<&str> = s.figures.iter().map(|f| f.0.as_str()).collect();
        assert_eq!(
            figs,
            ["fig05-3d/path3d", "fig05-3d/force", "fig05-3d/coordinates"]
        );
    }
}
