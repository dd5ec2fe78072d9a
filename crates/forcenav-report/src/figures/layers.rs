//! The layers of a chart drawn from their data alone: the contact shading (by the share of
//! each pixel column in contact), filled polygons, point labels, and the thinning of a
//! polyline to the pixels it changes.
//!
//! What it is not: the panel (`super::panel` holds a chart's data and fits its axes and
//! legend); this module knows no `Panel`.

use plotters::prelude::*;

use super::axis::{to_axis, Axis};
use super::legend::{Glyph, Symbol};
use super::style::{FONT, LEGEND_PX, SHADE};
use crate::geometry::Outline;
use crate::render::Pe;

/// A chart on the figures' axes.
pub(super) type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<Axis, Axis>>;

/// Share of each of `n` equal columns of the axis range `xr` covered by the intervals
/// (data units, converted to axis units).
fn column_shares(iv: &[(f64, f64)], xr: (f64, f64), n: usize, log: bool) -> Vec<f64> {
    let mut share = vec![0.0; n];
    let bw = (xr.1 - xr.0) / n as f64;
    if bw.is_nan() || bw <= 0.0 {
        return share;
    }
    for &(a, b) in iv {
        let (a, b) = (to_axis(a, log).max(xr.0), to_axis(b, log).min(xr.1));
        if b.is_nan() || a.is_nan() || b < a {
            continue;
        }
        let k0 = (((a - xr.0) / bw).floor() as usize).min(n - 1);
        let k1 = (((b - xr.0) / bw).floor() as usize).min(n - 1);
        for (k, s) in share.iter_mut().enumerate().take(k1 + 1).skip(k0) {
            let lo = xr.0 + k as f64 * bw;
            let overlap = (b.min(lo + bw) - a.max(lo)).max(0.0);
            // A contact shorter than the column still counts (it is drawn at least lightly).
            *s += (overlap / bw).max(1e-9);
        }
    }
    for s in &mut share {
        *s = s.min(1.0);
    }
    share
}

/// The contact shading: per pixel column, the grey is the share of the column's time spent
/// in contact, so that chattering (Fig. 8) reads lighter than a steady contact; any contact
/// at all is at least the lightest grey. `intervals` are in data units on an x axis that is
/// logarithmic if `log_x`; `label` is the legend's.
pub(super) fn draw_shading<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    intervals: &[(f64, f64)],
    label: &str,
    log_x: bool,
    xr: (f64, f64),
    yr: (f64, f64),
    pw: f64,
) -> Result<(), String> {
    let bins = column_shares(intervals, xr, pw.round().max(1.0) as usize, log_x);
    let levels = 8usize;
    let level = |share: f64| {
        if share <= 0.0 {
            0
        } else {
            ((share * levels as f64).round() as usize).clamp(1, levels)
        }
    };
    let bw = (xr.1 - xr.0) / bins.len() as f64;
    let mut rects = Vec::new();
    let mut k = 0;
    while k < bins.len() {
        let q = level(bins[k]);
        let mut e = k + 1;
        while e < bins.len() && level(bins[e]) == q {
            e += 1;
        }
        if q > 0 {
            let t = q as f64 / levels as f64;
            let mix = |w: u8, c: u8| (w as f64 + t * (c as f64 - w as f64)).round() as u8;
            let color = RGBColor(mix(255, SHADE.0), mix(255, SHADE.1), mix(255, SHADE.2));
            rects.push((xr.0 + k as f64 * bw, xr.0 + e as f64 * bw, color));
        }
        k = e;
    }
    let partial = bins.iter().filter(|&&b| b > 0.05 && b < 0.95).count();
    let label = if partial > 20 {
        format!("{label} (grey = share of time)")
    } else {
        label.to_string()
    };
    chart
        .draw_series(
            rects
                .iter()
                .map(|&(a, b, c)| Rectangle::new([(a, yr.0), (b, yr.1)], c.filled())),
        )
        .pe()?
        .label(label)
        .legend(|at| Glyph::legend(Symbol::Shade(SHADE), at));
    Ok(())
}

/// Filled polygons (outline, fill, edge; data coordinates, `ax` to axis units), holes (odd
/// nesting depth) filled white; the first filled one carries the legend `label`.
pub(super) fn draw_polygons<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    polygons: &[(Outline, RGBColor, Option<RGBColor>)],
    label: Option<&String>,
    ax: &impl Fn((f64, f64)) -> (f64, f64),
) -> Result<(), String> {
    let mut labelled = false;
    for (o, fill, edge) in polygons {
        let pts: Vec<(f64, f64)> = o.iter().map(|&q| ax(q)).collect();
        let a = chart
            .draw_series(std::iter::once(Polygon::new(pts.clone(), fill.filled())))
            .pe()?;
        if !labelled && *fill != WHITE {
            if let Some(l) = label {
                let s = Symbol::Swatch {
                    fill: *fill,
                    edge: edge.unwrap_or(*fill),
                };
                a.label(l.clone()).legend(move |c| Glyph::legend(s, c));
                labelled = true;
            }
        }
        if let Some(e) = edge {
            let mut closed = pts;
            closed.extend(closed.first().copied());
            chart
                .draw_series(std::iter::once(PathElement::new(closed, e.stroke_width(1))))
                .pe()?;
        }
    }
    Ok(())
}

/// The points of a polyline that change what is drawn at whole pixels (`px`: data → pixel):
/// of each run of consecutive points in one pixel column, the first, the lowest, the highest
/// and the last (in their order), and no point on the same pixel as the one before. The
/// line through them covers the same pixels, with far fewer points in the SVG (a chattering
/// run logs tens of thousands of switch rows).
pub(super) fn thin_to_pixels(
    pts: Vec<(f64, f64)>,
    px: impl Fn(&(f64, f64)) -> (i32, i32),
) -> Vec<(f64, f64)> {
    if pts.len() <= 4 {
        return pts;
    }
    let p: Vec<(i32, i32)> = pts.iter().map(&px).collect();
    let mut keep: Vec<usize> = Vec::with_capacity(pts.len().min(4096));
    let mut s = 0;
    while s < pts.len() {
        let mut e = s + 1;
        while e < pts.len() && p[e].0 == p[s].0 {
            e += 1;
        }
        let (lo, hi) = (s..e).fold((s, s), |(lo, hi), i| {
            (
                if p[i].1 < p[lo].1 { i } else { lo },
                if p[i].1 > p[hi].1 { i } else { hi },
            )
        });
        let mut g = [s, lo, hi, e - 1];
        g.sort_unstable();
        for i in g {
            if keep.last().is_none_or(|&k| k != i && p[k] != p[i]) {
                keep.push(i);
            }
        }
        s = e;
    }
    keep.into_iter().map(|i| pts[i]).collect()
}

/// The point labels (data coordinates, `ax` to axis units) in view, on white boxes right of
/// their points (left of them near the right edge); labels of points within 4 px of each
/// other joined.
pub(super) fn draw_labels<DB: DrawingBackend>(
    chart: &Chart<'_, DB>,
    labels: &[((f64, f64), String)],
    ax: &impl Fn((f64, f64)) -> (f64, f64),
    xr: (f64, f64),
    yr: (f64, f64),
) -> Result<(), String> {
    let font = (FONT, LEGEND_PX).into_font().color(&BLACK);
    let em = LEGEND_PX as f64 / 1.24;
    let plot = chart.plotting_area();
    let mut joined: Vec<((i32, i32), String)> = Vec::new();
    for (q, text) in labels {
        let q = ax(*q);
        if !(q.0 >= xr.0 && q.0 <= xr.1 && q.1 >= yr.0 && q.1 <= yr.1) {
            continue;
        }
        let pq = plot.map_coordinate(&q);
        match joined
            .iter_mut()
            .find(|(o, _)| (o.0 - pq.0).abs() <= 4 && (o.1 - pq.1).abs() <= 4)
        {
            Some((_, t)) => {
                t.push_str(", ");
                t.push_str(text);
            }
            None => joined.push((pq, text.clone())),
        }
    }
    let a = plot.strip_coord_spec();
    let (ox, oy) = a.get_base_pixel();
    let (pr, _) = plot.get_pixel_range();
    for ((px, py), text) in joined {
        let tw = (0.62 * em * text.chars().count() as f64).round() as i32 + 6;
        let th = LEGEND_PX as i32 + 2;
        let x = if px + 10 + tw < pr.end {
            px + 10
        } else {
            px - 10 - tw
        };
        let (bx, by) = (x - ox, py - th / 2 - oy);
        a.draw(&Rectangle::new(
            [(bx, by), (bx + tw, by + th)],
            WHITE.mix(0.85).filled(),
        ))
        .pe()?;
        a.draw(&Text::new(text, (bx + 3, by + 1), font.clone()))
            .pe()?;
    }
    Ok(())
}
