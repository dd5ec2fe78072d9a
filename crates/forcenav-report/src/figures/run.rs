//! The figures of one run (path, speed, coordinates, force, φ) and of several runs or a
//! sweep (coordinates overlaid, x–y series), plus the helpers that turn a run's rows into
//! plotted series.
//!
//! What it is not: the arm's and the field's figures are in `arm` and `field`; how a panel
//! is drawn is in `panel`.

use std::path::{Path, PathBuf};

use super::axis::finite_range;
use super::legend::MarkerKind;
use super::panel::{render_fig, Line, Markers, Panel};
use super::style::{fmt_g, BLUE, GREEN, GREY, ORANGE, PALETTE, PINK, PURPLE, RED};
use super::world::{obstacle_extent, obstacle_polygons, push_start_goal, smooth_union_note};
use super::MAX_POINTS;
use crate::render::{clip_polyline, decimate_minmax, decimate_stride};
use crate::{Mode, ReportError, Row, RowExt, RunData};

/// Rows where the mode differs from the previous or the next row (kept by decimation).
pub(super) fn switch_mask<const D: usize>(rows: &[Row<D>]) -> Vec<bool> {
    let n = rows.len();
    (0..n)
        .map(|i| {
            (i > 0 && rows[i].mode != rows[i - 1].mode)
                || (i + 1 < n && rows[i].mode != rows[i + 1].mode)
        })
        .collect()
}

/// A time series of the run, min/max-decimated to [`MAX_POINTS`].
pub(super) fn series<const D: usize>(
    rows: &[Row<D>],
    keep: &[bool],
    f: impl Fn(&Row<D>) -> f64,
) -> Vec<(f64, f64)> {
    let ys: Vec<f64> = rows.iter().map(&f).collect();
    decimate_minmax(&ys, keep, MAX_POINTS)
        .into_iter()
        .map(|i| (rows[i].t, ys[i]))
        .collect()
}

/// The run's time span (s); a run of one instant gets a span of 1 s.
pub(super) fn time_range<const D: usize>(run: &RunData<D>) -> Result<(f64, f64), ReportError> {
    let (a, b) = match (run.rows.first(), run.rows.last()) {
        (Some(a), Some(b)) => (a.t, b.t),
        _ => {
            return Err(ReportError::Empty(format!(
                "{}: trajectory.csv has no rows",
                run.dir.display()
            )))
        }
    };
    Ok(if b > a { (a, b) } else { (a, a + 1.0) })
}

/// A figure title: the scenario name, then `what`.
pub(super) fn title<const D: usize>(run: &RunData<D>, what: &str) -> String {
    format!("{}: {what}", run.spec.name)
}

/// A panel against t (s) over the run, contact intervals shaded.
pub(super) fn time_panel<const D: usize>(
    run: &RunData<D>,
    y_desc: &str,
) -> Result<Panel, ReportError> {
    let mut p = Panel::new("t (s)", y_desc);
    p.x_range = Some(time_range(run)?);
    p.shading = run.contact_intervals();
    Ok(p)
}

// ------------------------------------------------------------------------------------------
// The figures of a run

/// The line a row of the path belongs to: 0 free motion, 1 contact mode with a measured
/// force (sliding), 2 contact mode with none (drifting off the surface: `contact_lost`).
pub(super) fn path_kind<const D: usize>(r: &Row<D>) -> usize {
    match r.mode {
        Mode::Free => 0,
        Mode::Contact if r.force_norm() > 0.0 => 1,
        Mode::Contact => 2,
    }
}

/// The path (paper Fig. 5, 9, 11): obstacles filled from their true geometry, the path
/// coloured by mode (contact-mode rows without a measured force dashed pink: the drift
/// that ends `contact_lost`), hit and exit points (events.csv), start and goal; equal axis
/// scaling.
/// Writes `out/base.svg` and `out/base.png`.
pub fn fig_path(run: &RunData, out: &Path, base: &str) -> Result<Vec<PathBuf>, ReportError> {
    time_range(run)?;
    let rows = &run.rows;
    let keep = switch_mask(rows);
    let idx = decimate_stride(rows.len(), &keep, MAX_POINTS);
    let mut p = Panel::new("x (m)", "y (m)");
    p.equal = true;

    // The view: start, goal, path and obstacles.
    let start = (run.spec.start[0], run.spec.start[1]);
    let goal = (run.spec.goal[0], run.spec.goal[1]);
    let obstacles = &run.spec.world.obstacles;
    let mut ext = vec![start, goal];
    ext.extend(obstacle_extent(obstacles));
    ext.extend(idx.iter().map(|&i| rows[i].xy()));
    let (x0, x1) = finite_range(ext.iter().map(|q| q.0)).unwrap_or((-1.0, 1.0));
    let (y0, y1) = finite_range(ext.iter().map(|q| q.1)).unwrap_or((-1.0, 1.0));
    let span = (x1 - x0).max(y1 - y0).max(1e-6);

    // Obstacles: outer outlines filled, holes (odd nesting depth) white.
    p.polygons = obstacle_polygons(obstacles, span / 1200.0);
    p.polygon_label = Some("obstacle (true geometry)".into());
    p.caption = smooth_union_note(obstacles);

    // The workspace boundary where it is in view.
    let r = run.spec.world.workspace.radius;
    let circle: Vec<(f64, f64)> = (0..=720)
        .map(|k| {
            let a = k as f64 * std::f64::consts::TAU / 720.0;
            (r * a.cos(), r * a.sin())
        })
        .collect();
    let pad = 0.1 * span;
    if !clip_polyline(&circle, (x0 - pad, x1 + pad), (y0 - pad, y1 + pad)).is_empty() {
        let mut l = Line::new("workspace boundary", Vec::new(), GREY)
            .dashed()
            .width(1);
        // Only the part near the view, so that the boundary does not widen it.
        for piece in clip_polyline(&circle, (x0 - pad, x1 + pad), (y0 - pad, y1 + pad)) {
            if !l.pts.is_empty() {
                l.pts.push((f64::NAN, f64::NAN));
            }
            l.pts.extend(piece);
        }
        p.lines.push(l);
    }

    // The path by kind of row: each change of kind ends one segment and starts the next.
    // A contact-mode row with no measured force (the robot has slid off and drifts until
    // the episode ends `contact_lost`) is drawn apart from sliding.
    let mut lines = [
        Line::new("free motion (law 6)", Vec::new(), BLUE),
        Line::new("contact, sliding (law 10)", Vec::new(), RED),
        Line::new(
            "contact mode, ‖f‖ = 0: drifting (contact_lost)",
            Vec::new(),
            PINK,
        )
        .dashed(),
    ];
    let mut prev: Option<usize> = None;
    for &i in &idx {
        let r = &rows[i];
        let q = r.xy();
        let kind = path_kind(r);
        if let Some(m) = prev {
            if m != kind {
                // Close the old segment at this point and break it.
                lines[m].pts.push(q);
                lines[m].pts.push((f64::NAN, f64::NAN));
            }
        }
        lines[kind].pts.push(q);
        prev = Some(kind);
    }
    p.lines.extend(lines);

    p.markers.push(Markers {
        label: "hit points x_h".into(),
        pts: run.events.iter().map(|e| (e.x_hit.x, e.x_hit.y)).collect(),
        color: ORANGE,
        kind: MarkerKind::Triangle,
        size: 6,
    });
    p.markers.push(Markers {
        label: "exit points x_e".into(),
        pts: run
            .events
            .iter()
            .filter_map(|e| e.x_exit.map(|p| (p.x, p.y)))
            .collect(),
        color: PURPLE,
        kind: MarkerKind::Ring,
        size: 6,
    });
    push_start_goal(&mut p, start, goal);
    p.extent = ext;

    let mut what = format!("path ({}", run.termination());
    if let Some(t) = run.summary.t_converged {
        what.push_str(&format!(" at t = {} s", fmt_g(t)));
    }
    let n = run.events.len();
    what.push_str(&format!(
        ", {n} contact episode{})",
        if n == 1 { "" } else { "s" }
    ));
    render_fig(out, base, title(run, &what), vec![(1.0, p)])
}

/// Speed (paper Fig. 6): ‖ẋ‖₁ = |vx| + |vy| (+ |vz| in space) (m/s) against t (s), contact
/// intervals shaded. Writes `out/base.svg` and `out/base.png`.
pub fn fig_speed<const D: usize>(
    run: &RunData<D>,
    out: &Path,
    base: &str,
) -> Result<Vec<PathBuf>, ReportError> {
    let mut p = time_panel(run, "‖ẋ‖₁ (m/s)")?;
    p.y_from_zero = true;
    let keep = switch_mask(&run.rows);
    p.lines.push(Line::new(
        if D == 3 {
            "‖ẋ‖₁ = |ẋ| + |ẏ| + |ż|"
        } else {
            "‖ẋ‖₁ = |ẋ| + |ẏ|"
        },
        series(&run.rows, &keep, |r| r.speed_l1()),
        BLUE,
    ));
    render_fig(out, base, title(run, "speed ‖ẋ‖₁"), vec![(1.0, p)])
}

/// Coordinates (paper Fig. 7): x and y (and z in space) (m) against t (s), the goal's
/// coordinates dashed, contact intervals shaded. Writes `out/base.svg` and `out/base.png`.
pub fn fig_coordinates<const D: usize>(
    run: &RunData<D>,
    out: &Path,
    base: &str,
) -> Result<Vec<PathBuf>, ReportError> {
    let mut p = time_panel(run, "position (m)")?;
    let keep = switch_mask(&run.rows);
    let (t0, t1) = time_range(run)?;
    let axes = [("x", BLUE), ("y", ORANGE), ("z", GREEN)];
    for (k, (name, color)) in axes.iter().enumerate().take(D) {
        p.lines.push(Line::new(
            *name,
            series(&run.rows, &keep, |r| r.x[k]),
            *color,
        ));
    }
    let g = &run.spec.goal;
    for (k, (name, color)) in axes.iter().enumerate().take(D.min(g.len())) {
        p.lines.push(
            Line::new(
                format!("goal {name}_D = {}", fmt_g(g[k])),
                vec![(t0, g[k]), (t1, g[k])],
                *color,
            )
            .dashed()
            .width(1),
        );
    }
    let what = if D == 3 {
        "coordinates x(t), y(t), z(t)"
    } else {
        "coordinates x(t), y(t)"
    };
    render_fig(out, base, title(run, what), vec![(1.0, p)])
}

/// Contact force (paper Fig. 10): the measured force f (N) against t (s), f_d
/// (`controller.f_d`) dashed, contact intervals shaded. When impact spikes dwarf f_d a
/// second panel zooms on [0, 2.5 f_d]; the peak quoted is summary.json's `max_force` (the
/// true force over plant substeps), not a logged row's. Writes `out/base.svg` and
/// `out/base.png`.
pub fn fig_force<const D: usize>(
    run: &RunData<D>,
    out: &Path,
    base: &str,
) -> Result<Vec<PathBuf>, ReportError> {
    let keep = switch_mask(&run.rows);
    let (t0, t1) = time_range(run)?;
    let f_d = run.spec.controller.f_d;
    let f = series(&run.rows, &keep, |r| r.force_norm());
    // The peak quoted is summary.json's (the true force over plant substeps, the number the
    // report's tables give), never one of the logged (decimated) rows; its time is that of
    // the largest true force among the logged rows.
    let peak = run.summary.max_force;
    let peak_t = run
        .rows
        .iter()
        .filter(|r| r.f_true.is_finite())
        .map(|r| (r.t, r.f_true))
        .fold(
            (f64::NAN, f64::NEG_INFINITY),
            |a, b| if b.1 > a.1 { b } else { a },
        )
        .0;
    let make = |zoom: bool| -> Result<Panel, ReportError> {
        let mut p = time_panel(run, "f (N)")?;
        p.y_from_zero = true;
        // f_d under the data, so that the regulated force shows on top of it.
        p.lines.push(
            Line::new(
                format!("f_d = {} N", fmt_g(f_d)),
                vec![(t0, f_d), (t1, f_d)],
                RED,
            )
            .dashed(),
        );
        p.lines
            .push(Line::new("measured force ‖f‖", f.clone(), BLUE).width(if zoom { 2 } else { 1 }));
        if zoom {
            p.y_range = Some((0.0, 2.5 * f_d));
        }
        Ok(p)
    };
    let panels = if peak.is_finite() && peak > 5.0 * f_d {
        let mut full = make(false)?;
        full.caption = Some(format!(
            "full range: peak true force {peak:.3} N (plant substeps) near t = {} s",
            fmt_g(peak_t)
        ));
        let mut zoom = make(true)?;
        zoom.caption = Some(format!(
            "zoom on f_d: 0 to {} N, larger values clipped",
            fmt_g(2.5 * f_d)
        ));
        vec![(0.42, full), (0.58, zoom)]
    } else {
        vec![(1.0, make(false)?)]
    };
    render_fig(out, base, title(run, "contact force"), panels)
}

/// Lyapunov functions: φ(x) and V_nc = ½‖ẋ‖² + φ against t on a log axis, φ at each hit
/// and exit marked (the guard asks φ(x_e) < φ(x_h)), contact intervals shaded.
/// Writes `out/base.svg` and `out/base.png`.
pub fn fig_phi<const D: usize>(
    run: &RunData<D>,
    out: &Path,
    base: &str,
) -> Result<Vec<PathBuf>, ReportError> {
    let mut p = time_panel(run, "φ, V_nc")?;
    p.log_y = true;
    let keep = switch_mask(&run.rows);
    p.lines
        .push(Line::new("φ(x)", series(&run.rows, &keep, |r| r.phi), BLUE));
    p.lines.push(
        Line::new(
            "V_nc = ½‖ẋ‖² + φ",
            series(&run.rows, &keep, |r| r.v_nc()),
            ORANGE,
        )
        .width(1),
    );
    p.markers.push(Markers {
        label: "φ(x_h) at a hit".into(),
        pts: run.events.iter().map(|e| (e.t_hit, e.phi_hit)).collect(),
        color: RED,
        kind: MarkerKind::Triangle,
        size: 6,
    });
    p.markers.push(Markers {
        label: "φ(x_e) at an exit".into(),
        pts: run
            .events
            .iter()
            .filter_map(|e| Some((e.t_exit?, e.phi_exit?)))
            .collect(),
        color: PURPLE,
        kind: MarkerKind::Ring,
        size: 6,
    });
    render_fig(
        out,
        base,
        title(run, "φ and V_nc (log scale)"),
        vec![(1.0, p)],
    )
}

// ------------------------------------------------------------------------------------------
// Several runs, sweeps

/// Overlays the coordinates x(t) (solid) and y(t) (dashed) of several labelled runs, one
/// colour per run (paper Fig. 8, noise variants; Fig. 17–19, model errors). Writes
/// `out/base.svg` and `out/base.png`.
pub fn fig_overlay_xy(
    runs: &[(&str, &RunData)],
    out: &Path,
    base: &str,
    title: &str,
) -> Result<Vec<PathBuf>, ReportError> {
    if runs.is_empty() {
        return Err(ReportError::Empty(format!("{base}: no runs to overlay")));
    }
    let mut p = Panel::new("t (s)", "position (m)");
    let mut t0 = f64::INFINITY;
    let mut t1 = f64::NEG_INFINITY;
    for (k, (label, run)) in runs.iter().enumerate() {
        let (a, b) = time_range(run)?;
        t0 = t0.min(a);
        t1 = t1.max(b);
        let keep = switch_mask(&run.rows);
        let c = PALETTE[k % PALETTE.len()];
        p.lines.push(Line::new(
            format!("{label}: x"),
            series(&run.rows, &keep, |r| r.x.x),
            c,
        ));
        p.lines.push(
            Line::new(
                format!("{label}: y"),
                series(&run.rows, &keep, |r| r.x.y),
                c,
            )
            .dashed(),
        );
    }
    p.x_range = Some((t0, t1));
    render_fig(out, base, title.to_string(), vec![(1.0, p)])
}

/// Named x–y series with point markers, for sweeps (peak force or penetration against
/// stiffness K, say); `log_x` puts x on a log axis. Writes `out/base.svg` and `out/base.png`.
pub fn fig_xy_series(
    out: &Path,
    base: &str,
    title: &str,
    x_label: &str,
    y_label: &str,
    log_x: bool,
    series: &[(&str, Vec<(f64, f64)>)],
) -> Result<Vec<PathBuf>, ReportError> {
    fig_xy_series_scaled(out, base, title, x_label, y_label, (log_x, false), series)
}

/// [`fig_xy_series`] with a choice of log axes for x and y: `(log_x, log_y)`. Points with a
/// non-positive coordinate on a log axis are left out.
pub fn fig_xy_series_scaled(
    out: &Path,
    base: &str,
    title: &str,
    x_label: &str,
    y_label: &str,
    (log_x, log_y): (bool, bool),
    series: &[(&str, Vec<(f64, f64)>)],
) -> Result<Vec<PathBuf>, ReportError> {
    if series.iter().all(|(_, s)| s.is_empty()) {
        return Err(ReportError::Empty(format!("{base}: no points to plot")));
    }
    let mut p = Panel::new(x_label, y_label);
    p.log_x = log_x;
    p.log_y = log_y;
    for (k, (label, pts)) in series.iter().enumerate() {
        let c = PALETTE[k % PALETTE.len()];
        let mut pts = pts.clone();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        p.lines.push(Line {
            label: None,
            ..Line::new("", pts.clone(), c)
        });
        p.markers.push(Markers {
            label: (*label).to_string(),
            pts,
            color: c,
            kind: MarkerKind::Dot,
            size: 4,
        });
    }
    render_fig(out, base, title.to_string(), vec![(1.0, p)])
}
