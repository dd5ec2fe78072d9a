//! The arm's figures: snapshots of the links over the obstacles (paper Fig. 12–13) and
//! joint series against time (Fig. 14, angles; Fig. 16, rates).
//!
//! What it is not: the tip's own figures (path, force, …) are the run figures of `run`; the
//! arm's geometry (the recorded link lengths, `forcenav-control`'s kinematics) is
//! `crate::arm_geometry`.

use std::path::{Path, PathBuf};

use plotters::style::BLACK;

use super::axis::finite_range;
use super::legend::MarkerKind;
use super::panel::{render_fig, Line, Markers, Panel};
use super::run::{switch_mask, time_panel, time_range, title};
use super::style::{
    fmt_g, viridis, MARGIN_BOTTOM, MARGIN_LEFT, MARGIN_RIGHT, MARGIN_TOP, ORANGE, PALETTE,
    TITLE_PX, X_LABEL_AREA, Y_LABEL_AREA,
};
use super::world::{obstacle_extent, obstacle_polygons, push_start_goal, smooth_union_note};
use super::{FIGURE_SIZE, MAX_POINTS};
use crate::arm_geometry::Arm;
use crate::render::{decimate_minmax, decimate_stride};
use crate::{ReportError, RowExt, RunData};

/// The joint columns `prefix1, prefix2, …` (`q`, `qd` or `tau`, see
/// [`RunData::joint_column`]) of a run; empty for another prefix or the point robot.
fn numbered_columns(run: &RunData, prefix: &str) -> Vec<Vec<f64>> {
    (1..).map_while(|j| run.joint_column(prefix, j)).collect()
}

/// Subscript digits of a number (`12` → `₁₂`).
fn subscript(k: usize) -> String {
    const DIGITS: [char; 10] = ['₀', '₁', '₂', '₃', '₄', '₅', '₆', '₇', '₈', '₉'];
    k.to_string()
        .chars()
        .map(|c| DIGITS[c.to_digit(10).unwrap_or(0) as usize])
        .collect()
}

/// Arm snapshots (paper Fig. 12–13): the obstacles from their true geometry, the arm's links
/// base → elbow → wrist → tip at `n_snapshots` regular times from the start to the
/// convergence time (the end of the run when it does not converge), coloured along a
/// sequential colormap (viridis) with each time in the legend, joints as small circles, the
/// tip path, start and goal; equal axis scaling.
/// The links are drawn with `forcenav-control`'s kinematics and the link lengths the run
/// recorded (summary.json's `link_lengths`): [`ReportError::Parse`] when the run predates
/// them, [`ReportError::Empty`] when the joint angles `q1..qn` or the rows are missing.
/// Writes `out/base.svg` and `out/base.png`.
pub fn fig_arm_snapshots(
    run: &RunData,
    out: &Path,
    base: &str,
    n_snapshots: usize,
) -> Result<Vec<PathBuf>, ReportError> {
    let (t0, t1) = time_range(run)?;
    if n_snapshots == 0 {
        return Err(ReportError::Empty(format!(
            "{base}: no snapshots asked for"
        )));
    }
    let arm = Arm::of_run(run)?;
    let rows = &run.rows;
    // Up to convergence: after it the arm no longer moves and the snapshots would pile up.
    let t1 = run
        .summary
        .t_converged
        .filter(|&tc| tc > t0 && tc < t1)
        .unwrap_or(t1);
    // Rows nearest to the regular times (the first row and the one at t1 included).
    let mut snaps: Vec<usize> = (0..n_snapshots)
        .map(|k| {
            let t = if n_snapshots == 1 {
                t1
            } else {
                t0 + (t1 - t0) * k as f64 / (n_snapshots - 1) as f64
            };
            let j = rows.partition_point(|r| r.t < t).min(rows.len() - 1);
            if j > 0 && (rows[j - 1].t - t).abs() <= (rows[j].t - t).abs() {
                j - 1
            } else {
                j
            }
        })
        .collect();
    snaps.dedup();

    let mut p = Panel::new("x (m)", "y (m)");
    p.equal = true;
    let start = (run.spec.start[0], run.spec.start[1]);
    let goal = (run.spec.goal[0], run.spec.goal[1]);
    let keep = switch_mask(rows);
    let idx = decimate_stride(rows.len(), &keep, MAX_POINTS);
    let tip: Vec<(f64, f64)> = idx.iter().map(|&i| rows[i].xy()).collect();
    let arms: Vec<Vec<(f64, f64)>> = snaps
        .iter()
        .map(|&i| arm.positions(&arm.angles(&rows[i])))
        .collect();
    let mut ext = vec![start, goal, (0.0, 0.0)];
    ext.extend(obstacle_extent(&run.spec.world.obstacles));
    ext.extend(arms.iter().flatten().copied());
    ext.extend(tip.iter().copied());
    let (x0, x1) = finite_range(ext.iter().map(|q| q.0)).unwrap_or((-1.0, 1.0));
    let (y0, y1) = finite_range(ext.iter().map(|q| q.1)).unwrap_or((-1.0, 1.0));
    let span = (x1 - x0).max(y1 - y0).max(1e-6);
    p.polygons = obstacle_polygons(&run.spec.world.obstacles, span / 1200.0);
    p.polygon_label = Some("obstacle (true geometry)".into());
    p.caption = smooth_union_note(&run.spec.world.obstacles);

    // A sequential colormap (viridis, dark purple → green, its pale yellow end left out so
    // that the last arm reads on white), each snapshot's time in the legend.
    for (k, (arm, &i)) in arms.iter().zip(&snaps).enumerate() {
        let s = if arms.len() > 1 {
            k as f64 / (arms.len() - 1) as f64
        } else {
            1.0
        };
        p.lines.push(
            Line::new(
                format!("arm at t = {} s", fmt_g(rows[i].t)),
                arm.clone(),
                viridis(0.85 * s),
            )
            .width(4),
        );
    }
    p.lines.push(Line::new("tip path", tip, ORANGE).width(1));
    p.markers.push(Markers {
        label: "joints".into(),
        pts: arms
            .iter()
            .flat_map(|a| a[..a.len() - 1].iter().copied())
            .collect(),
        color: BLACK,
        kind: MarkerKind::Ring,
        size: 3,
    });
    push_start_goal(&mut p, start, goal);
    // The view: the data on the left, the legend's width free on the right (the legend is
    // long; letting the panel make room above it would shrink the arm under equal scaling).
    let legend_px = p.legend_box().0 + 24.0;
    let pw = FIGURE_SIZE.0 as f64 - (MARGIN_LEFT + MARGIN_RIGHT + Y_LABEL_AREA) as f64;
    let ph = FIGURE_SIZE.1 as f64
        - (MARGIN_TOP + MARGIN_BOTTOM + X_LABEL_AREA) as f64
        - 1.6 * TITLE_PX as f64;
    let pad = 0.06 * span;
    let (x0, y0) = (x0 - pad, y0 - pad);
    let (xs, ys) = (x1 + pad - x0, y1 + pad - y0);
    let s = (xs / (pw - legend_px).max(0.4 * pw)).max(ys / ph);
    p.x_range = Some((x0, x0 + s * pw));
    p.y_range = Some((y0 + 0.5 * ys - 0.5 * s * ph, y0 + 0.5 * ys + 0.5 * s * ph));
    p.extent = ext;
    let what = format!(
        "arm snapshots ({}, {} to t = {} s{})",
        crate::paper::counted(arm.lengths().len(), "link"),
        crate::paper::count(arms.len(), "time", "times"),
        fmt_g(t1),
        if run.summary.t_converged == Some(t1) {
            ", converged"
        } else {
            ""
        }
    );
    render_fig(out, base, title(run, &what), vec![(1.0, p)])
}

/// Joint series (paper Fig. 14, joint angles; Fig. 16, joint rates): every joint column
/// `prefix1..prefixN` of the run (`prefix` `q`, `qd` or `tau`, see
/// [`RunData::joint_column`]) against t (s), contact intervals shaded. The legend reads
/// θ₁..θ_N for `q`, dθ₁/dt..dθ_N/dt for `qd` (rates), the column names otherwise; a θ̇ in
/// `y_label` is written dθ/dt, as the PNG text has no combining dot. Writes `out/base.svg`
/// and `out/base.png`.
pub fn fig_joint_series(
    run: &RunData,
    out: &Path,
    base: &str,
    prefix: &str,
    title: &str,
    y_label: &str,
) -> Result<Vec<PathBuf>, ReportError> {
    let cols = numbered_columns(run, prefix);
    if cols.is_empty() {
        return Err(ReportError::Empty(format!(
            "{}: no columns {prefix}1, {prefix}2, … (the run has {} joints; q, qd and tau \
             are the joint columns)",
            run.dir.display(),
            run.joints()
        )));
    }
    // The PNG text path draws no combining marks, so θ̇ (θ + U+0307) would read as θ.
    let y_label = y_label.replace("θ\u{307}", "dθ/dt");
    let mut p = time_panel(run, &y_label)?;
    let keep = switch_mask(&run.rows);
    for (k, col) in cols.iter().enumerate() {
        let label = match prefix {
            "q" => format!("θ{}", subscript(k + 1)),
            "qd" => format!("dθ{}/dt", subscript(k + 1)),
            _ => format!("{prefix}{}", k + 1),
        };
        let ys: Vec<f64> = col.clone();
        let pts = decimate_minmax(&ys, &keep, MAX_POINTS)
            .into_iter()
            .map(|i| (run.rows[i].t, ys[i]))
            .collect();
        p.lines
            .push(Line::new(label, pts, PALETTE[k % PALETTE.len()]));
    }
    render_fig(
        out,
        base,
        format!("{}: {title}", run.spec.name),
        vec![(1.0, p)],
    )
}
