//! Figures that compare runs with a reference run: small multiples of the coordinates (the
//! noise runs over the noise-free one, paper Fig. 8) and the deviation of each run's path
//! from the reference path against time (the model-error runs, Fig. 17–19).
//!
//! What it is not: the figures of one run (`run`) or of a sweep (`run::fig_xy_series`).

use std::path::{Path, PathBuf};

use super::axis::finite_range;
use super::panel::{render_fig_sized, LegendAt, Line, Panel};
use super::run::{series, switch_mask, time_range};
use super::style::{fmt_g, BLUE, GREY, ORANGE, PALETTE};
use super::FIGURE_SIZE;
use crate::{distance_to_path, ReportError, RowExt, RunData};

/// Height (px) of each panel of [`fig_small_multiples_xy`].
const MULTIPLE_PX: u32 = 270;

/// Width (px) of the legend columns of [`fig_path_deviation`].
const DEVIATION_LEGEND_PX: u32 = 230;

/// Deviations below this (mm, 10 nm) are drawn at it, so that the log axis has a floor.
const DEVIATION_FLOOR_MM: f64 = 1e-5;

/// Width (px) of the legend column right of each panel of [`fig_small_multiples_xy`].
const LEGEND_COLUMN_PX: u32 = 170;

/// Small multiples of the coordinates (paper Fig. 8): one panel per run of `runs`, each
/// with that run's x(t) (blue) and y(t) (orange, dashed) over the `reference` run's x and y
/// (thin grey), that run's contact intervals shaded (grey = share of time, so chatter reads
/// lighter than a steady contact), its termination in the panel's caption, the legend in a
/// column beside it. Every panel has the same axes, fitted to the data. Writes `out/base.svg` and
/// `out/base.png`, 270 px of height per panel.
pub fn fig_small_multiples_xy(
    reference: (&str, &RunData),
    runs: &[(&str, &RunData)],
    out: &Path,
    base: &str,
    title: &str,
) -> Result<Vec<PathBuf>, ReportError> {
    if runs.is_empty() {
        return Err(ReportError::Empty(format!("{base}: no runs to compare")));
    }
    let (ref_label, reference) = reference;
    let ref_keep = switch_mask(&reference.rows);
    let ref_x = series(&reference.rows, &ref_keep, |r| r.x.x);
    let ref_y = series(&reference.rows, &ref_keep, |r| r.x.y);
    // Shared axes: the time spans and the coordinates of every run, the reference's too.
    let mut t = time_range(reference)?;
    let mut ys: Vec<f64> = ref_x.iter().chain(&ref_y).map(|p| p.1).collect();
    for (_, r) in runs {
        let (a, b) = time_range(r)?;
        t = (t.0.min(a), t.1.max(b));
        ys.extend(r.rows.iter().flat_map(|q| [q.x.x, q.x.y]));
    }
    let (y0, y1) = finite_range(ys.into_iter())
        .ok_or_else(|| ReportError::Empty(format!("{base}: no finite coordinates")))?;
    let pad = 0.06 * (y1 - y0).max(1e-6);
    let mut panels = Vec::new();
    for (label, r) in runs {
        let mut p = Panel::new("t (s)", "position (m)");
        p.x_range = Some(t);
        p.y_range = Some((y0 - pad, y1 + pad));
        p.shading = r.contact_intervals();
        let keep = switch_mask(&r.rows);
        p.legend = LegendAt::Column {
            width: LEGEND_COLUMN_PX,
            key: None,
        };
        p.lines
            .push(Line::new(format!("{ref_label}: x, y"), ref_x.clone(), GREY).width(1));
        p.lines.push(Line {
            label: None,
            ..Line::new("", ref_y.clone(), GREY).width(1)
        });
        p.lines
            .push(Line::new("x", series(&r.rows, &keep, |q| q.x.x), BLUE));
        p.lines
            .push(Line::new("y", series(&r.rows, &keep, |q| q.x.y), ORANGE).dashed());
        let mut cap = format!("{label}: {}", r.termination());
        if let Some(tc) = r.summary.t_converged {
            cap.push_str(&format!(" at t = {} s", fmt_g(tc)));
        }
        p.caption = Some(cap);
        panels.push((1.0, p));
    }
    let h = 40 + MULTIPLE_PX * panels.len() as u32;
    render_fig_sized(out, base, (FIGURE_SIZE.0, h), title.to_string(), panels)
}

/// Deviation from a reference path (paper Fig. 17–19, model errors): a top panel with the
/// `reference` run's x(t) and y(t), its contact intervals shaded, and below it, for each of
/// `runs`, the distance (mm) of its position at t from the reference path (the polyline
/// through its rows: the quantity whose maximum Table 3 gives, see
/// [`crate::path_deviation`]), one colour per run, up to the run's
/// convergence time (the whole run when it does not converge), on a log axis (values below
/// 10 nm drawn at 10 nm), the maximum in the legend. Four overlaid paths that
/// differ by less than a millimetre are indistinguishable; their deviations are not.
/// Writes `out/base.svg` and `out/base.png`.
pub fn fig_path_deviation(
    reference: (&str, &RunData),
    runs: &[(&str, &RunData)],
    out: &Path,
    base: &str,
    title: &str,
) -> Result<Vec<PathBuf>, ReportError> {
    if runs.is_empty() {
        return Err(ReportError::Empty(format!("{base}: no runs to compare")));
    }
    let (ref_label, reference) = reference;
    let t_ref = time_range(reference)?;
    let ref_keep = switch_mask(&reference.rows);
    let mut top = Panel::new("t (s)", "position (m)");
    top.x_range = Some(t_ref);
    top.shading = reference.contact_intervals();
    top.lines.push(Line::new(
        format!("{ref_label}: x"),
        series(&reference.rows, &ref_keep, |r| r.x.x),
        BLUE,
    ));
    top.lines.push(
        Line::new(
            format!("{ref_label}: y"),
            series(&reference.rows, &ref_keep, |r| r.x.y),
            ORANGE,
        )
        .dashed(),
    );
    top.caption = Some(format!("{ref_label}: tip coordinates"));
    top.legend = LegendAt::Column {
        width: DEVIATION_LEGEND_PX,
        key: None,
    };
    // The reference path at every logged row (the distances are to it).
    let path: Vec<(f64, f64)> = reference.rows.iter().map(|r| r.xy()).collect();
    let mut dev = Panel::new("t (s)", "deviation (mm)");
    dev.log_y = true;
    dev.legend = LegendAt::Column {
        width: DEVIATION_LEGEND_PX,
        key: None,
    };
    let mut t1 = t_ref.1;
    for (k, (label, r)) in runs.iter().enumerate() {
        let t_end = r.summary.t_converged.unwrap_or(f64::INFINITY);
        // Every DEVIATION_EVERY-th logged row, as Table 3 takes them.
        let rows: Vec<_> = r
            .rows
            .iter()
            .step_by(crate::DEVIATION_EVERY)
            .filter(|q| q.t <= t_end)
            .collect();
        let d: Vec<f64> = rows
            .iter()
            .map(|q| distance_to_path(q.xy(), &path))
            .collect();
        let max = d.iter().copied().fold(0.0, f64::max);
        let line: Vec<(f64, f64)> = rows
            .iter()
            .zip(&d)
            .map(|(q, &d)| (q.t, (d * 1e3).max(DEVIATION_FLOOR_MM)))
            .collect();
        if let Some(last) = line.last() {
            t1 = t1.max(last.0);
        }
        dev.lines.push(Line::new(
            format!("{label}: max {:.3} mm", max * 1e3),
            line,
            PALETTE[(k + 2) % PALETTE.len()],
        ));
    }
    dev.x_range = Some((t_ref.0, t1));
    dev.caption = Some(format!(
        "distance from the {ref_label} path up to each run's convergence (log scale)"
    ));
    render_fig_sized(
        out,
        base,
        FIGURE_SIZE,
        title.to_string(),
        vec![(0.4, top), (0.6, dev)],
    )
}
