//! The mobile robot's sections: navigation and force regulation (Sec. 6.1.1, Fig. 5–7,
//! Table 1), the cluttered environment (6.1.3, Fig. 9–10, Table 2) and the singular hit
//! with the trap (6.1.4, Fig. 11).
//!
//! What it is not: the noise runs (`noise`), the stiffness sweep (`stiffness`) or the arm
//! (`arm`); the per-run figures it names are drawn by `write_report` beforehand.

use super::tables::{exit_table, fixed_or_dash};
use super::{counted, fig, guard_sentence, Ctx, Section};
use crate::RunData;

/// How many distinct obstacles the run's hit points lie on: for each hit, the obstacle
/// nearest to it (least signed distance of its true geometry).
fn obstacles_touched(r: &RunData) -> usize {
    let shapes: Vec<_> = r
        .spec
        .world
        .obstacles
        .iter()
        .map(crate::geometry::shape_of)
        .collect();
    let mut hit: Vec<usize> = r
        .events
        .iter()
        .filter_map(|e| {
            shapes
                .iter()
                .map(|s| crate::geometry::sdf(s, e.x_hit.x, e.x_hit.y))
                .enumerate()
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(k, _)| k)
        })
        .collect();
    hit.sort_unstable();
    hit.dedup();
    hit.len()
}

/// Sec. 6.1.1 from `fig05-disk-pi`, `None` without that run.
pub(super) fn navigation(cx: &Ctx) -> Option<Section> {
    let (r, s) = (cx.get("fig05-disk-pi")?, cx.sum("fig05-disk-pi")?);
    let t = exit_table(r);
    let mut text = vec![format!(
        "The robot starts at (0.6, 0.25) and, knowing nothing of the obstacles (quadratic φ), touches {} in {} and converges to (0.37, 0.6) at t = {} s (final distance {:.2e} m, peak contact force {:.3} N). The paper shows the same two episodes — the disk, then the Π — within 100 s.",
        counted(obstacles_touched(r), "obstacle"),
        counted(r.events.len(), "contact episode"),
        fixed_or_dash(s.t_converged, 2),
        s.final_distance,
        s.max_force
    )];
    text.push(guard_sentence(r));
    text.push(format!(
        "Table 1 as measured: the paper's φ values are on an unstated scale (its φ(x_h) for the disk is 0.9692; ours is φ = ‖x − x_D‖², {:.4}); what carries over is the pattern: φ(x_e) < φ(x_h), ‖x₂e‖ < ‖x₂h‖ and −∇φ(x_e)ᵀη < 0 at every exit. The paper's exit/hit speed ratios are 0.89 and 0.48 — the simplified speed test; ours are {}.",
        r.events.first().map(|e| e.phi_hit).unwrap_or(f64::NAN),
        r.events
            .iter()
            .filter_map(|e| e.speed_exit.map(|x| format!("{:.2}", x / e.speed_hit)))
            .collect::<Vec<_>>()
            .join(" and ")
    ));
    let f = |kind: &str, caption: &str| (fig("fig05-disk-pi", kind), caption.to_string());
    Some(Section {
        title: "6.1.1 Navigation and force regulation (Fig. 5–7, Table 1)".into(),
        text,
        tables: vec![t],
        figures: vec![
            f(
                "path",
                "Fig. 5: path; contact segments in red, hits ▲, exits ○",
            ),
            f("speed", "Fig. 6: ‖ẋ‖₁ against time, contact shaded"),
            f(
                "coordinates",
                "Fig. 7: x and y against time, contact shaded",
            ),
            f("force", "Contact force with f_d"),
            f("phi", "φ and V_nc: the multiple-Lyapunov picture"),
        ],
    })
}

/// Sec. 6.1.3 from `fig09-maze`, `None` without that run.
pub(super) fn maze(cx: &Ctx) -> Option<Section> {
    let (r, s) = (cx.get("fig09-maze")?, cx.sum("fig09-maze")?);
    Some(Section {
        title: "6.1.3 Cluttered environment (Fig. 9–10, Table 2)".into(),
        text: vec![
            format!(
                "From inside the box the robot follows the maze's contour out and round the outer wall: {}, converged at t = {} s, peak force {:.3} N. The paper's Table 2 lists three exits on its maze and one on the Π; our canonical maze (scenarios.md) is a box open at the bottom plus one wall, and the robot needs one episode on each.",
                counted(r.events.len(), "episode"),
                fixed_or_dash(s.t_converged, 2),
                s.max_force
            ),
            guard_sentence(r),
        ],
        tables: vec![exit_table(r)],
        figures: vec![
            (fig("fig09-maze", "path"), "Fig. 9: the maze path".into()),
            (
                fig("fig09-maze", "force"),
                "Fig. 10: contact force, regulated to f_d = 0.1 N".into(),
            ),
        ],
    })
}

/// Sec. 6.1.4 from `fig11-normal-hit` (and `trap-pi`), `None` without the former.
pub(super) fn singularity(cx: &Ctx) -> Option<Section> {
    let r = cx.get("fig11-normal-hit")?;
    let tie = r.events.first().map(|e| e.tie_break).unwrap_or(false);
    Some(Section {
        title: "6.1.4 Potential-field singularity (Fig. 11) and a trap".into(),
        text: vec![
            format!(
                "The disk sits on the start–goal line, so the robot hits along the normal: −∇φ·τ vanishes up to rounding and the slide direction {} from the tie-break. The guard still ends the episode and the run {}.",
                if tie { "came" } else { "did not come" },
                r.termination()
            ),
            format!(
                "trap-pi (beyond the paper): the goal sits in a pocket that a plain potential-field planner cannot leave; the robot {}.",
                cx.get("trap-pi").map_or("—", |r| r.termination().as_str())
            ),
        ],
        tables: vec![],
        figures: vec![
            (
                fig("fig11-normal-hit", "path"),
                "Fig. 11: the normal hit".into(),
            ),
            (
                fig("trap-pi", "path"),
                "trap-pi: out of the trap round the Π".into(),
            ),
        ],
    })
}
