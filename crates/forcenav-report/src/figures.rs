//! The figures: a path plot with equal axes, time-series panels with contact shading, and
//! x–y series for sweeps.

use std::path::{Path, PathBuf};

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::geometry::{polygonize, shape_of, signed_area, Outline};
use crate::render::{
    best_corner, clip_polyline, decimals_for, decimate_minmax, decimate_stride, densify, fmt_tick,
    log_tick_labels, nice_step, render, Figure, Pe,
};
use crate::{Mode, ReportError, RunData, TrajRow};

/// Size of every figure (pixels; the SVG has the same user units).
pub const FIGURE_SIZE: (u32, u32) = (800, 600);

/// Most points drawn per series (rows are decimated; mode-switch rows are always kept).
pub const MAX_POINTS: usize = 5000;

const FONT: &str = "sans-serif";
// Plotters font sizes; the em is size / 1.24 px (see text.rs).
const TITLE_PX: u32 = 22;
const CAPTION_PX: u32 = 17;
const TICK_PX: u32 = 16;
const DESC_PX: u32 = 18;
const LEGEND_PX: u32 = 16;

const MARGIN_LEFT: u32 = 10;
const MARGIN_RIGHT: u32 = 25;
const MARGIN_TOP: u32 = 10;
const MARGIN_BOTTOM: u32 = 8;
const X_LABEL_AREA: u32 = 48;
const Y_LABEL_AREA: u32 = 78;

const BLUE: RGBColor = RGBColor(31, 119, 180);
const ORANGE: RGBColor = RGBColor(255, 127, 14);
const GREEN: RGBColor = RGBColor(44, 160, 44);
const RED: RGBColor = RGBColor(214, 39, 40);
const PURPLE: RGBColor = RGBColor(148, 103, 189);
const BROWN: RGBColor = RGBColor(140, 86, 75);
const PINK: RGBColor = RGBColor(227, 119, 194);
const GREY: RGBColor = RGBColor(127, 127, 127);
const OLIVE: RGBColor = RGBColor(188, 189, 34);
const CYAN: RGBColor = RGBColor(23, 190, 207);
const PALETTE: [RGBColor; 10] = [
    BLUE, ORANGE, GREEN, RED, PURPLE, BROWN, PINK, GREY, OLIVE, CYAN,
];

const SHADE: RGBColor = RGBColor(212, 212, 212);
const OBSTACLE_FILL: RGBColor = RGBColor(170, 170, 170);
const OBSTACLE_EDGE: RGBColor = RGBColor(80, 80, 80);
const GRID_BOLD: RGBColor = RGBColor(215, 215, 215);
const GRID_LIGHT: RGBColor = RGBColor(238, 238, 238);

// ------------------------------------------------------------------------------------------
// Building blocks

/// How a set of points is marked.
#[derive(Clone, Copy, Debug)]
enum MarkerKind {
    /// Filled triangle.
    Triangle,
    /// Open circle, thick.
    Ring,
    /// Filled circle.
    Dot,
    /// Cross in a circle (a target).
    Target,
}

#[derive(Clone, Debug)]
struct Line {
    label: Option<String>,
    pts: Vec<(f64, f64)>,
    color: RGBColor,
    width: u32,
    dashed: bool,
}

impl Line {
    fn new(label: impl Into<String>, pts: Vec<(f64, f64)>, color: RGBColor) -> Line {
        Line {
            label: Some(label.into()),
            pts,
            color,
            width: 2,
            dashed: false,
        }
    }
    fn dashed(mut self) -> Line {
        self.dashed = true;
        self
    }
    fn width(mut self, w: u32) -> Line {
        self.width = w;
        self
    }
}

/// The start and goal markers every path-like figure carries.
fn push_start_goal(p: &mut Panel, start: (f64, f64), goal: (f64, f64)) {
    p.markers.push(Markers {
        label: format!("start ({}, {})", fmt_g(start.0), fmt_g(start.1)),
        pts: vec![start],
        color: BLACK,
        kind: MarkerKind::Dot,
        size: 5,
    });
    p.markers.push(Markers {
        label: format!("goal x_D ({}, {})", fmt_g(goal.0), fmt_g(goal.1)),
        pts: vec![goal],
        color: GREEN,
        kind: MarkerKind::Target,
        size: 6,
    });
}

#[derive(Clone, Debug)]
struct Markers {
    label: String,
    pts: Vec<(f64, f64)>,
    color: RGBColor,
    kind: MarkerKind,
    size: u32,
}

/// One chart: lines, markers, shaded x intervals, a legend in the emptiest corner.
#[derive(Clone, Debug)]
struct Panel {
    caption: Option<String>,
    x_desc: String,
    y_desc: String,
    x_range: Option<(f64, f64)>,
    y_range: Option<(f64, f64)>,
    y_from_zero: bool,
    log_x: bool,
    log_y: bool,
    /// Equal scaling of x and y (path plots).
    equal: bool,
    shading: Vec<(f64, f64)>,
    shading_label: String,
    /// Filled polygons (data coordinates) drawn under everything: (outline, fill, edge).
    polygons: Vec<(Outline, RGBColor, Option<RGBColor>)>,
    polygon_label: Option<String>,
    lines: Vec<Line>,
    markers: Vec<Markers>,
    /// Points that must be in view (besides lines and markers).
    extent: Vec<(f64, f64)>,
}

impl Panel {
    fn new(x_desc: &str, y_desc: &str) -> Panel {
        Panel {
            caption: None,
            x_desc: x_desc.into(),
            y_desc: y_desc.into(),
            x_range: None,
            y_range: None,
            y_from_zero: false,
            log_x: false,
            log_y: false,
            equal: false,
            shading: Vec::new(),
            shading_label: "contact mode".into(),
            polygons: Vec::new(),
            polygon_label: None,
            lines: Vec::new(),
            markers: Vec::new(),
            extent: Vec::new(),
        }
    }
}

/// A figure: a title over one or more panels stacked vertically (relative heights).
struct Fig {
    title: String,
    panels: Vec<(f64, Panel)>,
}

impl Figure for Fig {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let area = root
            .titled(&self.title, (FONT, TITLE_PX).into_font().color(&BLACK))
            .pe()?;
        let total: f64 = self.panels.iter().map(|(w, _)| w).sum();
        let (_, h) = area.dim_in_pixel();
        let mut rest = area;
        for (k, (w, panel)) in self.panels.iter().enumerate() {
            if k + 1 == self.panels.len() {
                draw_panel(&rest, panel)?;
            } else {
                let ph = (h as f64 * w / total).round() as i32;
                let (top, bottom) = rest.split_vertically(ph);
                draw_panel(&top, panel)?;
                rest = bottom;
            }
        }
        Ok(())
    }
}

fn to_axis(v: f64, log: bool) -> f64 {
    if log {
        if v > 0.0 {
            v.log10()
        } else {
            f64::NAN
        }
    } else {
        v
    }
}

fn finite_range(vals: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for v in vals.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    (lo <= hi).then_some((lo, hi))
}

/// Padded range of axis values: a degenerate range gets a width, `from_zero` starts a
/// non-negative linear axis at 0.
fn pad_range((lo, hi): (f64, f64), pad: f64, from_zero: bool, log: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (lo, hi);
    if hi - lo <= 1e-12 * hi.abs().max(lo.abs()).max(1e-300) {
        let w = if log { 0.5 } else { (hi.abs() * 0.1).max(1e-3) };
        lo -= w;
        hi += w;
    }
    let span = hi - lo;
    let from_zero = from_zero && !log && lo >= 0.0;
    let lo = if from_zero { 0.0 } else { lo - pad * span };
    (lo, hi + pad * span)
}

/// Bold and light tick positions (axis units) for the range.
fn ticks((lo, hi): (f64, f64), n: usize, log: bool) -> (Vec<f64>, Vec<f64>) {
    if log {
        let (d0, d1) = (lo.ceil() as i64, hi.floor() as i64);
        let decades = (d1 - d0 + 1).max(0) as usize;
        let every = decades.div_ceil(n.max(1)).max(1) as i64;
        let mut bold: Vec<f64> = (d0..=d1)
            .filter(|d| (d - d0) % every == 0)
            .map(|d| d as f64)
            .collect();
        let mut light = Vec::new();
        if every == 1 && decades <= 5 {
            for d in (lo.floor() as i64)..=(hi.ceil() as i64) {
                for m in 2..=9 {
                    let v = d as f64 + (m as f64).log10();
                    if v > lo && v < hi {
                        light.push(v);
                    }
                }
            }
        }
        if bold.len() < 3 {
            // Less than three decades in view: label 2× and 5× too.
            for d in (lo.floor() as i64)..=(hi.ceil() as i64) {
                for m in [2.0f64, 5.0] {
                    let v = d as f64 + m.log10();
                    if v >= lo && v <= hi {
                        bold.push(v);
                    }
                }
            }
            bold.sort_by(f64::total_cmp);
        }
        if bold.is_empty() {
            bold = vec![lo, hi];
        }
        (bold, light)
    } else {
        let step = nice_step(hi - lo, n);
        let k0 = (lo / step).ceil() as i64;
        let k1 = (hi / step).floor() as i64;
        let bold = (k0..=k1).map(|k| k as f64 * step).collect();
        (bold, Vec::new())
    }
}

fn tick_formatter(bold: &[f64], log: bool) -> impl Fn(&f64) -> String {
    let step = bold
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(f64::INFINITY, f64::min);
    let decimals = decimals_for(if step.is_finite() { step } else { 1.0 });
    let values: Vec<f64> = bold.iter().map(|t| 10f64.powf(*t)).collect();
    let log_label = log_tick_labels(&values);
    move |v: &f64| {
        if log {
            log_label(10f64.powf(*v))
        } else {
            fmt_tick(*v, decimals)
        }
    }
}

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

/// Legend entries of a panel: (label, longest label in chars).
fn legend_entries(p: &Panel) -> Vec<String> {
    let mut v = Vec::new();
    if let Some(l) = &p.polygon_label {
        if !p.polygons.is_empty() {
            v.push(l.clone());
        }
    }
    if !p.shading.is_empty() {
        v.push(p.shading_label.clone());
    }
    for l in &p.lines {
        if let Some(s) = &l.label {
            if !l.pts.is_empty() {
                v.push(s.clone());
            }
        }
    }
    for m in &p.markers {
        if !m.pts.is_empty() {
            v.push(m.label.clone());
        }
    }
    v
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel) -> Result<(), String> {
    let area = match &p.caption {
        Some(c) => area
            .titled(
                c,
                (FONT, CAPTION_PX).into_font().color(&RGBColor(60, 60, 60)),
            )
            .pe()?,
        None => area.clone(),
    };
    let (w, h) = area.dim_in_pixel();
    let pw = (w as f64 - (MARGIN_LEFT + MARGIN_RIGHT + Y_LABEL_AREA) as f64).max(50.0);
    let ph = (h as f64 - (MARGIN_TOP + MARGIN_BOTTOM + X_LABEL_AREA) as f64).max(50.0);

    // Everything in axis units (log10 for log axes).
    let ax = |pt: (f64, f64)| (to_axis(pt.0, p.log_x), to_axis(pt.1, p.log_y));
    let mut all: Vec<(f64, f64)> = Vec::new();
    for l in &p.lines {
        all.extend(l.pts.iter().map(|&q| ax(q)));
    }
    for m in &p.markers {
        all.extend(m.pts.iter().map(|&q| ax(q)));
    }
    for (o, _, _) in &p.polygons {
        all.extend(o.iter().map(|&q| ax(q)));
    }
    all.extend(p.extent.iter().map(|&q| ax(q)));
    let mut xr = match p.x_range {
        Some((a, b)) => (to_axis(a, p.log_x), to_axis(b, p.log_x)),
        None => {
            let r = finite_range(all.iter().map(|q| q.0)).ok_or("no data to plot")?;
            pad_range(r, if p.equal { 0.06 } else { 0.03 }, false, p.log_x)
        }
    };
    // The y range of what is in the x range.
    let yr_data = finite_range(
        all.iter()
            .filter(|q| q.0 >= xr.0 && q.0 <= xr.1)
            .map(|q| q.1),
    );
    let mut yr = match p.y_range {
        Some((a, b)) => (to_axis(a, p.log_y), to_axis(b, p.log_y)),
        None => pad_range(
            yr_data.ok_or("no data to plot")?,
            if p.equal { 0.06 } else { 0.05 },
            p.y_from_zero,
            p.log_y,
        ),
    };
    let equalize = |xr: &mut (f64, f64), yr: &mut (f64, f64)| {
        let sx = (xr.1 - xr.0) / pw;
        let sy = (yr.1 - yr.0) / ph;
        let s = sx.max(sy);
        let cx = 0.5 * (xr.0 + xr.1);
        let cy = 0.5 * (yr.0 + yr.1);
        *xr = (cx - 0.5 * s * pw, cx + 0.5 * s * pw);
        *yr = (cy - 0.5 * s * ph, cy + 0.5 * s * ph);
    };
    if p.equal {
        equalize(&mut xr, &mut yr);
    }

    // Legend placement: the corner meeting the least data; if every corner has data, make
    // room above it.
    let entries = legend_entries(p);
    let longest = entries.iter().map(|s| s.chars().count()).max().unwrap_or(0);
    let em = LEGEND_PX as f64 / 1.24;
    let lw = (44.0 + 0.62 * em * longest as f64) / pw;
    let lh = (10.0 + 1.45 * LEGEND_PX as f64 * entries.len() as f64) / ph;
    let mut dense = Vec::new();
    {
        let norm = |q: (f64, f64), xr: (f64, f64), yr: (f64, f64)| {
            ((q.0 - xr.0) / (xr.1 - xr.0), (q.1 - yr.0) / (yr.1 - yr.0))
        };
        let mut push_poly = |pts: &[(f64, f64)], xr, yr| {
            let n: Vec<(f64, f64)> = pts.iter().map(|&q| norm(ax(q), xr, yr)).collect();
            densify(&n, 0.004, &mut dense);
        };
        for l in &p.lines {
            push_poly(&l.pts, xr, yr);
        }
        for (o, _, _) in &p.polygons {
            let mut closed = o.clone();
            closed.extend(o.first().copied());
            push_poly(&closed, xr, yr);
        }
        for m in &p.markers {
            dense.extend(m.pts.iter().map(|&q| norm(ax(q), xr, yr)));
        }
    }
    let (mut corner, count) = best_corner(&dense, (lw, lh));
    if count > 0 && !entries.is_empty() && p.y_range.is_none() {
        let frac = (lh + 0.04).min(0.6);
        yr.1 = yr.0 + (yr.1 - yr.0) / (1.0 - frac);
        if p.equal {
            equalize(&mut xr, &mut yr);
        }
        corner = SeriesLabelPosition::UpperRight;
        // Prefer the upper corner with less data (both are free now up to rounding).
        let renorm: Vec<(f64, f64)> = dense.iter().map(|&(u, v)| (u, v * (1.0 - frac))).collect();
        let left = renorm
            .iter()
            .filter(|q| q.0 <= lw && q.1 >= 1.0 - lh)
            .count();
        let right = renorm
            .iter()
            .filter(|q| q.0 >= 1.0 - lw && q.1 >= 1.0 - lh)
            .count();
        if left < right {
            corner = SeriesLabelPosition::UpperLeft;
        }
    }

    let n_x = ((pw / 80.0) as usize).clamp(3, 10);
    let n_y = ((ph / 45.0) as usize).clamp(3, 10);
    let (xb, xl) = ticks(xr, n_x, p.log_x);
    let (yb, yl) = ticks(yr, n_y, p.log_y);
    let fx = tick_formatter(&xb, p.log_x);
    let fy = tick_formatter(&yb, p.log_y);

    let mut chart = ChartBuilder::on(&area)
        .margin_left(MARGIN_LEFT)
        .margin_right(MARGIN_RIGHT)
        .margin_top(MARGIN_TOP)
        .margin_bottom(MARGIN_BOTTOM)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA)
        .build_cartesian_2d(
            Axis {
                lo: xr.0,
                hi: xr.1,
                bold: xb,
                light: xl,
            },
            Axis {
                lo: yr.0,
                hi: yr.1,
                bold: yb,
                light: yl,
            },
        )
        .pe()?;

    // Shading first, then the grid over it, then the data. Per pixel column, the grey is
    // the share of the column's time spent in contact, so that chattering (Fig. 8) reads
    // lighter than a steady contact; any contact at all is at least the lightest grey.
    if !p.shading.is_empty() {
        let bins = column_shares(&p.shading, xr, pw.round().max(1.0) as usize, p.log_x);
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
            format!("{} (grey = share of time)", p.shading_label)
        } else {
            p.shading_label.clone()
        };
        chart
            .draw_series(
                rects
                    .iter()
                    .map(|&(a, b, c)| Rectangle::new([(a, yr.0), (b, yr.1)], c.filled())),
            )
            .pe()?
            .label(label)
            .legend(|(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], SHADE.filled()));
    }

    chart
        .configure_mesh()
        .x_desc(p.x_desc.clone())
        .y_desc(p.y_desc.clone())
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .label_style((FONT, TICK_PX))
        .axis_desc_style((FONT, DESC_PX))
        .bold_line_style(GRID_BOLD)
        .light_line_style(GRID_LIGHT)
        .axis_style(BLACK)
        .draw()
        .pe()?;

    // Polygons, holes (odd nesting depth) filled white.
    if !p.polygons.is_empty() {
        let mut labelled = false;
        for (o, fill, edge) in &p.polygons {
            let pts: Vec<(f64, f64)> = o.iter().map(|&q| ax(q)).collect();
            let a = chart
                .draw_series(std::iter::once(Polygon::new(pts.clone(), fill.filled())))
                .pe()?;
            if !labelled && *fill != WHITE {
                if let Some(l) = &p.polygon_label {
                    let (f, e) = (*fill, edge.unwrap_or(*fill));
                    a.label(l.clone()).legend(move |(x, y)| {
                        EmptyElement::at((x, y))
                            + Rectangle::new([(0, -6), (20, 6)], f.filled())
                            + Rectangle::new([(0, -6), (20, 6)], e.stroke_width(1))
                    });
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
    }

    for l in &p.lines {
        let pts: Vec<(f64, f64)> = l.pts.iter().map(|&q| ax(q)).collect();
        let pieces = clip_polyline(&pts, xr, yr);
        let style = l.color.stroke_width(l.width);
        let mut first = true;
        for piece in pieces {
            let anno = if l.dashed {
                chart
                    .draw_series(DashedLineSeries::new(piece, 8, 5, style))
                    .pe()?
            } else {
                chart.draw_series(LineSeries::new(piece, style)).pe()?
            };
            if first {
                if let Some(label) = &l.label {
                    let (c, w, dashed) = (l.color, l.width, l.dashed);
                    anno.label(label.clone()).legend(move |(x, y)| {
                        if dashed {
                            EmptyElement::at((x, y))
                                + PathElement::new(vec![(0, 0), (7, 0)], c.stroke_width(w))
                                + PathElement::new(vec![(12, 0), (20, 0)], c.stroke_width(w))
                        } else {
                            EmptyElement::at((x, y))
                                + PathElement::new(vec![(0, 0), (20, 0)], c.stroke_width(w))
                                + PathElement::new(vec![(0, 0), (0, 0)], c.stroke_width(w))
                        }
                    });
                }
                first = false;
            }
        }
    }

    for m in &p.markers {
        let pts: Vec<(f64, f64)> = m
            .pts
            .iter()
            .map(|&q| ax(q))
            .filter(|q| q.0 >= xr.0 && q.0 <= xr.1 && q.1 >= yr.0 && q.1 <= yr.1)
            .collect();
        if pts.is_empty() {
            continue;
        }
        let (c, s) = (m.color, m.size as i32);
        let label = m.label.clone();
        macro_rules! markers {
            ($q:ident => $make:expr) => {{
                chart
                    .draw_series(pts.iter().map(|&$q| $make))
                    .pe()?
                    .label(label)
                    .legend(move |(x, y)| {
                        let $q = (x + 10, y);
                        $make
                    });
            }};
        }
        match m.kind {
            MarkerKind::Triangle => markers!(q => TriangleMarker::new(q, s + 1, c.filled())),
            MarkerKind::Ring => markers!(q => Circle::new(q, s, c.stroke_width(2))),
            MarkerKind::Dot => markers!(q => Circle::new(q, s, c.filled())),
            MarkerKind::Target => markers!(q => EmptyElement::at(q)
                + Circle::new((0, 0), s, c.stroke_width(2))
                + PathElement::new(vec![(-s - 3, 0), (s + 3, 0)], c.stroke_width(2))
                + PathElement::new(vec![(0, -s - 3), (0, s + 3)], c.stroke_width(2))),
        }
    }

    if !entries.is_empty() {
        chart
            .configure_series_labels()
            .position(corner)
            .margin(8)
            .legend_area_size(24)
            .label_font((FONT, LEGEND_PX))
            .background_style(WHITE.mix(0.9))
            .border_style(RGBColor(150, 150, 150))
            .draw()
            .pe()?;
    }
    Ok(())
}

/// A linear axis (in axis units: log10 for log axes) with our own tick positions.
struct Axis {
    lo: f64,
    hi: f64,
    bold: Vec<f64>,
    light: Vec<f64>,
}

impl Ranged for Axis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let len = (limit.1 - limit.0) as f64;
        let r = if self.hi > self.lo {
            (v - self.lo) / (self.hi - self.lo)
        } else {
            0.5
        };
        let px = limit.0 as f64 + len * r;
        // Far outside values (clipped lines never need them) stay representable.
        px.clamp(-1e6, 1e6).round() as i32
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.light.clone()
        } else {
            self.bold.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.lo..self.hi
    }
}

// ------------------------------------------------------------------------------------------
// Run helpers

/// Rows where the mode differs from the previous or the next row (kept by decimation).
fn switch_mask(rows: &[TrajRow]) -> Vec<bool> {
    let n = rows.len();
    (0..n)
        .map(|i| {
            (i > 0 && rows[i].mode != rows[i - 1].mode)
                || (i + 1 < n && rows[i].mode != rows[i + 1].mode)
        })
        .collect()
}

/// A time series of the run, min/max-decimated to [`MAX_POINTS`].
fn series(rows: &[TrajRow], keep: &[bool], f: impl Fn(&TrajRow) -> f64) -> Vec<(f64, f64)> {
    let ys: Vec<f64> = rows.iter().map(&f).collect();
    decimate_minmax(&ys, keep, MAX_POINTS)
        .into_iter()
        .map(|i| (rows[i].t, ys[i]))
        .collect()
}

fn time_range(run: &RunData) -> Result<(f64, f64), ReportError> {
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

fn title(run: &RunData, what: &str) -> String {
    format!("{}: {what}", run.spec.name)
}

fn time_panel(run: &RunData, y_desc: &str) -> Result<Panel, ReportError> {
    let mut p = Panel::new("t (s)", y_desc);
    p.x_range = Some(time_range(run)?);
    p.shading = run.contact_intervals();
    Ok(p)
}

fn render_fig(
    out: &Path,
    base: &str,
    title: String,
    panels: Vec<(f64, Panel)>,
) -> Result<Vec<PathBuf>, ReportError> {
    render(out, base, FIGURE_SIZE, &Fig { title, panels })
}

fn fmt_g(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if (1e-3..1e4).contains(&a) {
        let d = (3 - a.log10().floor() as i32).clamp(0, 6) as usize;
        let s = format!("{v:.d$}");
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        };
        s
    } else {
        format!("{v:.3e}")
    }
}

// ------------------------------------------------------------------------------------------
// The figures of a run

/// The path (paper Fig. 5, 9, 11): obstacles filled from their true geometry, the path
/// coloured by mode, hit and exit points (events.csv), start and goal; equal axis scaling.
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
    let shapes: Vec<_> = run.spec.world.obstacles.iter().map(shape_of).collect();
    let mut ext = vec![start, goal];
    for s in &shapes {
        let (lo, hi) = s.aabb();
        if lo.x.is_finite() && hi.x.is_finite() {
            ext.push((lo.x, lo.y));
            ext.push((hi.x, hi.y));
        }
    }
    ext.extend(idx.iter().map(|&i| (rows[i].x, rows[i].y)));
    let (x0, x1) = finite_range(ext.iter().map(|q| q.0)).unwrap_or((-1.0, 1.0));
    let (y0, y1) = finite_range(ext.iter().map(|q| q.1)).unwrap_or((-1.0, 1.0));
    let span = (x1 - x0).max(y1 - y0).max(1e-6);
    let resolution = span / 1200.0;

    // Obstacles: outer outlines filled, holes (odd nesting depth) white.
    for s in &shapes {
        let mut outlines = polygonize(s, resolution);
        outlines.sort_by(|a, b| signed_area(b).abs().total_cmp(&signed_area(a).abs()));
        for (k, o) in outlines.iter().enumerate() {
            let depth = outlines[..k]
                .iter()
                .filter(|other| o.first().is_some_and(|&q| point_in_polygon(q, other)))
                .count();
            let fill = if depth % 2 == 0 { OBSTACLE_FILL } else { WHITE };
            p.polygons.push((o.clone(), fill, Some(OBSTACLE_EDGE)));
        }
    }
    p.polygon_label = Some("obstacle (true geometry)".into());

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

    // The path by mode: each switch row ends one segment and starts the next.
    let mut free = Line::new("free motion (law 6)", Vec::new(), BLUE);
    let mut contact = Line::new("contact, sliding (law 10)", Vec::new(), RED);
    let mut prev: Option<Mode> = None;
    for &i in &idx {
        let r = &rows[i];
        let q = (r.x, r.y);
        if let Some(m) = prev {
            if m != r.mode {
                // Close the old segment at this point and break it.
                let old = if m == Mode::Free {
                    &mut free
                } else {
                    &mut contact
                };
                old.pts.push(q);
                old.pts.push((f64::NAN, f64::NAN));
            }
        }
        let cur = if r.mode == Mode::Free {
            &mut free
        } else {
            &mut contact
        };
        cur.pts.push(q);
        prev = Some(r.mode);
    }
    p.lines.push(free);
    p.lines.push(contact);

    p.markers.push(Markers {
        label: "hit points x_h".into(),
        pts: run.events.iter().map(|e| (e.x_hit, e.y_hit)).collect(),
        color: ORANGE,
        kind: MarkerKind::Triangle,
        size: 6,
    });
    p.markers.push(Markers {
        label: "exit points x_e".into(),
        pts: run.events.iter().filter_map(|e| e.exit_point()).collect(),
        color: PURPLE,
        kind: MarkerKind::Ring,
        size: 6,
    });
    push_start_goal(&mut p, start, goal);
    p.extent = ext;

    let mut what = String::from("path");
    let term = run.termination();
    if !term.is_empty() {
        what.push_str(&format!(" ({term}"));
        if let Some(t) = run.summary.get("t_converged").and_then(|v| v.as_f64()) {
            what.push_str(&format!(" at t = {} s", fmt_g(t)));
        }
        let n = run.events.len();
        what.push_str(&format!(
            ", {n} contact episode{})",
            if n == 1 { "" } else { "s" }
        ));
    }
    render_fig(out, base, title(run, &what), vec![(1.0, p)])
}

fn point_in_polygon(q: (f64, f64), poly: &[(f64, f64)]) -> bool {
    let mut inside = false;
    let n = poly.len();
    for k in 0..n {
        let (a, b) = (poly[k], poly[(k + 1) % n]);
        if (a.1 > q.1) != (b.1 > q.1) && q.0 < a.0 + (q.1 - a.1) * (b.0 - a.0) / (b.1 - a.1) {
            inside = !inside;
        }
    }
    inside
}

/// Speed (paper Fig. 6): ‖ẋ‖₁ = |vx| + |vy| (m/s) against t (s), contact intervals shaded.
/// Writes `out/base.svg` and `out/base.png`.
pub fn fig_speed(run: &RunData, out: &Path, base: &str) -> Result<Vec<PathBuf>, ReportError> {
    let mut p = time_panel(run, "‖ẋ‖₁ (m/s)")?;
    p.y_from_zero = true;
    let keep = switch_mask(&run.rows);
    p.lines.push(Line::new(
        "‖ẋ‖₁ = |ẋ| + |ẏ|",
        series(&run.rows, &keep, TrajRow::speed_l1),
        BLUE,
    ));
    render_fig(out, base, title(run, "speed ‖ẋ‖₁"), vec![(1.0, p)])
}

/// Coordinates (paper Fig. 7): x and y (m) against t (s), the goal's coordinates dashed,
/// contact intervals shaded. Writes `out/base.svg` and `out/base.png`.
pub fn fig_coordinates(run: &RunData, out: &Path, base: &str) -> Result<Vec<PathBuf>, ReportError> {
    let mut p = time_panel(run, "position (m)")?;
    let keep = switch_mask(&run.rows);
    let (t0, t1) = time_range(run)?;
    p.lines
        .push(Line::new("x", series(&run.rows, &keep, |r| r.x), BLUE));
    p.lines
        .push(Line::new("y", series(&run.rows, &keep, |r| r.y), ORANGE));
    let g = run.spec.goal;
    p.lines.push(
        Line::new(
            format!("goal x_D = {}", fmt_g(g[0])),
            vec![(t0, g[0]), (t1, g[0])],
            BLUE,
        )
        .dashed()
        .width(1),
    );
    p.lines.push(
        Line::new(
            format!("goal y_D = {}", fmt_g(g[1])),
            vec![(t0, g[1]), (t1, g[1])],
            ORANGE,
        )
        .dashed()
        .width(1),
    );
    render_fig(
        out,
        base,
        title(run, "coordinates x(t), y(t)"),
        vec![(1.0, p)],
    )
}

/// Contact force (paper Fig. 10): the measured force f (N) against t (s), f_d
/// (`controller.f_d`) dashed, contact intervals shaded. When impact spikes dwarf f_d a
/// second panel zooms on [0, 2.5 f_d]. Writes `out/base.svg` and `out/base.png`.
pub fn fig_force(run: &RunData, out: &Path, base: &str) -> Result<Vec<PathBuf>, ReportError> {
    let keep = switch_mask(&run.rows);
    let (t0, t1) = time_range(run)?;
    let f_d = run.spec.controller.f_d;
    let f = series(&run.rows, &keep, |r| r.f);
    let (peak_t, peak) = run
        .rows
        .iter()
        .filter(|r| r.f.is_finite())
        .map(|r| (r.t, r.f))
        .fold(
            (f64::NAN, f64::NEG_INFINITY),
            |a, b| if b.1 > a.1 { b } else { a },
        );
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
            "full range: peak {} N at t = {} s",
            fmt_g(peak),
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
pub fn fig_phi(run: &RunData, out: &Path, base: &str) -> Result<Vec<PathBuf>, ReportError> {
    let mut p = time_panel(run, "φ, V_nc")?;
    p.log_y = true;
    let keep = switch_mask(&run.rows);
    p.lines
        .push(Line::new("φ(x)", series(&run.rows, &keep, |r| r.phi), BLUE));
    p.lines.push(
        Line::new(
            "V_nc = ½‖ẋ‖² + φ",
            series(&run.rows, &keep, |r| r.v_nc),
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
            series(&run.rows, &keep, |r| r.x),
            c,
        ));
        p.lines
            .push(Line::new(format!("{label}: y"), series(&run.rows, &keep, |r| r.y), c).dashed());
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
            pts: pts.clone(),
            color: c,
            width: 2,
            dashed: false,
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

// ------------------------------------------------------------------------------------------
// Arm runs and potential fields

/// Obstacles of a scenario as filled polygons (true geometry, chords ≤ `resolution`):
/// outer outlines grey, holes (odd nesting depth) white, as [`fig_path`] draws them.
fn obstacle_polygons(
    obstacles: &[forcenav_sim::scenario::ObstacleSpec],
    resolution: f64,
) -> Vec<(Outline, RGBColor, Option<RGBColor>)> {
    let mut out = Vec::new();
    for s in obstacles.iter().map(shape_of) {
        let mut outlines = polygonize(&s, resolution);
        outlines.sort_by(|a, b| signed_area(b).abs().total_cmp(&signed_area(a).abs()));
        for (k, o) in outlines.iter().enumerate() {
            let depth = outlines[..k]
                .iter()
                .filter(|other| o.first().is_some_and(|&q| point_in_polygon(q, other)))
                .count();
            let fill = if depth % 2 == 0 { OBSTACLE_FILL } else { WHITE };
            out.push((o.clone(), fill, Some(OBSTACLE_EDGE)));
        }
    }
    out
}

/// Corners of the finite bounding boxes of the obstacles.
fn obstacle_extent(obstacles: &[forcenav_sim::scenario::ObstacleSpec]) -> Vec<(f64, f64)> {
    let mut ext = Vec::new();
    for s in obstacles.iter().map(shape_of) {
        let (lo, hi) = s.aabb();
        if lo.x.is_finite() && hi.x.is_finite() && lo.y.is_finite() && hi.y.is_finite() {
            ext.push((lo.x, lo.y));
            ext.push((hi.x, hi.y));
        }
    }
    ext
}

/// Link lengths of an arm run: the built-in `paper-3r` or the links of its URDF (read from
/// the path as given or relative to the run directory).
fn arm_link_lengths(run: &RunData) -> Result<Vec<f64>, ReportError> {
    let arm = run.spec.robot.arm.as_ref().ok_or_else(|| {
        ReportError::Empty(format!(
            "{}: not an arm run (no [robot.arm] in the scenario)",
            run.dir.display()
        ))
    })?;
    if arm.builtin.as_deref() == Some("paper-3r") {
        return Ok(vec![0.4, 0.3, 0.1]);
    }
    if let Some(urdf) = &arm.urdf {
        let p = Path::new(urdf);
        for path in [p.to_path_buf(), run.dir.join(p)] {
            if let Ok(model) = forcenav_sim::urdf::load_arm(&path) {
                return Ok(model.links().iter().map(|l| l.length).collect());
            }
        }
    }
    Err(ReportError::Empty(format!(
        "{}: link lengths of the arm unknown (builtin {:?}, urdf {:?})",
        run.dir.display(),
        arm.builtin,
        arm.urdf
    )))
}

/// The extra columns `prefix1, prefix2, …` (consecutive from 1) of a run.
fn numbered_columns(run: &RunData, prefix: &str) -> Vec<Vec<f64>> {
    (1..)
        .map_while(|j| run.extra_column(&format!("{prefix}{j}")))
        .collect()
}

/// Subscript digits of a number (`12` → `₁₂`).
fn subscript(k: usize) -> String {
    const DIGITS: [char; 10] = ['₀', '₁', '₂', '₃', '₄', '₅', '₆', '₇', '₈', '₉'];
    k.to_string()
        .chars()
        .map(|c| DIGITS[c.to_digit(10).unwrap_or(0) as usize])
        .collect()
}

/// Mixes `a` into `b` by `t` ∈ [0, 1].
fn mix_rgb(a: RGBColor, b: RGBColor, t: f64) -> RGBColor {
    let m = |x: u8, y: u8| (x as f64 + t.clamp(0.0, 1.0) * (y as f64 - x as f64)).round() as u8;
    RGBColor(m(a.0, b.0), m(a.1, b.1), m(a.2, b.2))
}

/// Arm snapshots (paper Fig. 12–13): the obstacles from their true geometry, the arm's links
/// base → elbow → wrist → tip at `n_snapshots` regular times over the run (light to dark
/// with time, joints as small circles), the tip path, start and goal; equal axis scaling.
/// Link lengths come from `run.spec.robot.arm` (the built-in `paper-3r` or a URDF);
/// [`ReportError::Empty`] when they, the joint angles `q1..qn` or the rows are missing.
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
    let links = arm_link_lengths(run)?;
    let qs = numbered_columns(run, "q");
    if qs.len() != links.len() {
        return Err(ReportError::Empty(format!(
            "{}: {} joint-angle columns q1.. for an arm of {} links",
            run.dir.display(),
            qs.len(),
            links.len()
        )));
    }
    let rows = &run.rows;
    let forward = |i: usize| -> Vec<(f64, f64)> {
        let (mut a, mut x, mut y) = (0.0, 0.0, 0.0);
        let mut pts = vec![(x, y)];
        for (l, q) in links.iter().zip(&qs) {
            a += q[i];
            x += l * a.cos();
            y += l * a.sin();
            pts.push((x, y));
        }
        pts
    };
    // Rows nearest to the regular times (the first and the last row included).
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
    let tip: Vec<(f64, f64)> = idx.iter().map(|&i| (rows[i].x, rows[i].y)).collect();
    let arms: Vec<Vec<(f64, f64)>> = snaps.iter().map(|&i| forward(i)).collect();
    let mut ext = vec![start, goal, (0.0, 0.0)];
    ext.extend(obstacle_extent(&run.spec.world.obstacles));
    ext.extend(arms.iter().flatten().copied());
    ext.extend(tip.iter().copied());
    let (x0, x1) = finite_range(ext.iter().map(|q| q.0)).unwrap_or((-1.0, 1.0));
    let (y0, y1) = finite_range(ext.iter().map(|q| q.1)).unwrap_or((-1.0, 1.0));
    let span = (x1 - x0).max(y1 - y0).max(1e-6);
    p.polygons = obstacle_polygons(&run.spec.world.obstacles, span / 1200.0);
    p.polygon_label = Some("obstacle (true geometry)".into());

    let light = RGBColor(158, 202, 225);
    let dark = RGBColor(8, 48, 107);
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
                mix_rgb(light, dark, s),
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
    let longest = legend_entries(&p)
        .iter()
        .map(|s| s.chars().count())
        .max()
        .unwrap_or(0);
    let legend_px = 44.0 + 0.62 * (LEGEND_PX as f64 / 1.24) * longest as f64 + 24.0;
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
        "arm snapshots ({} links, {} times)",
        links.len(),
        arms.len()
    );
    render_fig(out, base, title(run, &what), vec![(1.0, p)])
}

/// Joint series (paper Fig. 14, joint angles; Fig. 16, joint rates): every extra column
/// `prefix1..prefixN` of the run against t (s), contact intervals shaded. The legend reads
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
            "{}: no columns {prefix}1, {prefix}2, … (extra columns: {:?})",
            run.dir.display(),
            run.extra_columns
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

/// A sampled potential field for [`fig_field`]: φ and ∇φ at the nodes of a rectilinear grid.
#[derive(Clone, Copy, Debug)]
pub struct FieldGridView<'a> {
    /// Node x coordinates (m), increasing.
    pub xs: &'a [f64],
    /// Node y coordinates (m), increasing.
    pub ys: &'a [f64],
    /// φ at the nodes, row-major: node (i, j) at `j * xs.len() + i`.
    pub phi: &'a [f64],
    /// ∇φ at the nodes, same layout.
    pub grad: &'a [(f64, f64)],
}

/// Three significant digits, for band edges.
fn fmt_sig3(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() {
        format!("{v}")
    } else if (1e-3..1e4).contains(&a) {
        let d = (2 - a.log10().floor() as i32).clamp(0, 5) as usize;
        fmt_tick(v, d)
    } else {
        format!("{v:.2e}")
    }
}

/// Number of φ bands of [`fig_field`].
const FIELD_BANDS: usize = 12;

/// Viridis, sampled (perceptually uniform, dark to light).
const VIRIDIS: [(u8, u8, u8); 9] = [
    (68, 1, 84),
    (71, 44, 122),
    (59, 81, 139),
    (44, 113, 142),
    (33, 144, 141),
    (39, 173, 129),
    (92, 200, 99),
    (170, 220, 50),
    (253, 231, 37),
];

/// The ramp at `s` ∈ [0, 1], lightened towards white so that black arrows read on it.
fn ramp(s: f64) -> RGBColor {
    let s = s.clamp(0.0, 1.0) * (VIRIDIS.len() - 1) as f64;
    let k = (s.floor() as usize).min(VIRIDIS.len() - 2);
    let (a, b) = (VIRIDIS[k], VIRIDIS[k + 1]);
    let c = mix_rgb(
        RGBColor(a.0, a.1, a.2),
        RGBColor(b.0, b.1, b.2),
        s - k as f64,
    );
    mix_rgb(c, WHITE, 0.3)
}

struct FieldFig<'a> {
    title: String,
    grid: FieldGridView<'a>,
    /// Band edges, increasing (bands = edges.len() - 1).
    edges: Vec<f64>,
    obstacles: Vec<(Outline, RGBColor, Option<RGBColor>)>,
    start: (f64, f64),
    goal: (f64, f64),
    critical: Vec<(f64, f64, String)>,
}

impl FieldFig<'_> {
    fn band(&self, v: f64) -> Option<usize> {
        if !v.is_finite() {
            return None;
        }
        let n = self.edges.len() - 1;
        Some(self.edges[1..n].partition_point(|&e| e <= v))
    }
}

/// Quantile band edges of the finite values: `bands` bands holding about equal numbers of
/// grid nodes, repeated edges merged.
fn quantile_edges(vals: &[f64], bands: usize) -> Option<Vec<f64>> {
    let mut v: Vec<f64> = vals.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let mut edges: Vec<f64> = (0..=bands)
        .map(|k| v[((k * (n - 1)) as f64 / bands as f64).round() as usize])
        .collect();
    edges.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * a.abs().max(b.abs()));
    if edges.len() < 2 {
        let e = edges[0];
        let w = (e.abs() * 0.1).max(1e-9);
        edges = vec![e - w, e + w];
    }
    Some(edges)
}

impl Figure for FieldFig<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let area = root
            .titled(&self.title, (FONT, TITLE_PX).into_font().color(&BLACK))
            .pe()?;
        let (w, h) = area.dim_in_pixel();
        let key_w = 200;
        let (left, right) = area.split_horizontally(w.saturating_sub(key_w));
        let (lw, _) = left.dim_in_pixel();
        let pw = (lw as f64 - (MARGIN_LEFT + MARGIN_RIGHT + Y_LABEL_AREA) as f64).max(50.0);
        let ph = (h as f64 - (MARGIN_TOP + MARGIN_BOTTOM + X_LABEL_AREA) as f64).max(50.0);
        let g = &self.grid;
        let (nx, ny) = (g.xs.len(), g.ys.len());

        // The grid, the markers; equal scaling.
        let mut ext = vec![self.start, self.goal];
        ext.extend(self.critical.iter().map(|c| (c.0, c.1)));
        ext.push((g.xs[0], g.ys[0]));
        ext.push((g.xs[nx - 1], g.ys[ny - 1]));
        let xr = finite_range(ext.iter().map(|q| q.0)).ok_or("no data to plot")?;
        let yr = finite_range(ext.iter().map(|q| q.1)).ok_or("no data to plot")?;
        let (mut xr, mut yr) = (
            pad_range(xr, 0.02, false, false),
            pad_range(yr, 0.02, false, false),
        );
        let s = ((xr.1 - xr.0) / pw).max((yr.1 - yr.0) / ph);
        let (cx, cy) = (0.5 * (xr.0 + xr.1), 0.5 * (yr.0 + yr.1));
        xr = (cx - 0.5 * s * pw, cx + 0.5 * s * pw);
        yr = (cy - 0.5 * s * ph, cy + 0.5 * s * ph);
        let (xb, _) = ticks(xr, ((pw / 80.0) as usize).clamp(3, 10), false);
        let (yb, _) = ticks(yr, ((ph / 45.0) as usize).clamp(3, 10), false);
        let fx = tick_formatter(&xb, false);
        let fy = tick_formatter(&yb, false);
        let mut chart = ChartBuilder::on(&left)
            .margin_left(MARGIN_LEFT)
            .margin_right(MARGIN_RIGHT)
            .margin_top(MARGIN_TOP)
            .margin_bottom(MARGIN_BOTTOM)
            .x_label_area_size(X_LABEL_AREA)
            .y_label_area_size(Y_LABEL_AREA)
            .build_cartesian_2d(
                Axis {
                    lo: xr.0,
                    hi: xr.1,
                    bold: xb,
                    light: Vec::new(),
                },
                Axis {
                    lo: yr.0,
                    hi: yr.1,
                    bold: yb,
                    light: Vec::new(),
                },
            )
            .pe()?;
        chart
            .configure_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .label_style((FONT, TICK_PX))
            .axis_desc_style((FONT, DESC_PX))
            .bold_line_style(GRID_BOLD)
            .light_line_style(GRID_LIGHT)
            .axis_style(BLACK)
            .draw()
            .pe()?;

        // Bands: each node's cell (bounded by the midpoints to its neighbours) in the colour
        // of its band, runs of equal colour along a row merged.
        let mid = |v: &[f64], k: usize| -> (f64, f64) {
            let lo = if k == 0 {
                v[0]
            } else {
                0.5 * (v[k - 1] + v[k])
            };
            let hi = if k + 1 == v.len() {
                v[k]
            } else {
                0.5 * (v[k] + v[k + 1])
            };
            (lo, hi)
        };
        let nb = (self.edges.len() - 1).max(1);
        let colour = |b: usize| {
            ramp(if nb > 1 {
                b as f64 / (nb - 1) as f64
            } else {
                0.5
            })
        };
        let mut rects = Vec::new();
        for j in 0..ny {
            let (ya, yb) = mid(g.ys, j);
            let mut i = 0;
            while i < nx {
                let b = self.band(g.phi[j * nx + i]);
                let mut e = i + 1;
                while e < nx && self.band(g.phi[j * nx + e]) == b {
                    e += 1;
                }
                if let Some(b) = b {
                    let (xa, _) = mid(g.xs, i);
                    let (_, xb) = mid(g.xs, e - 1);
                    rects.push(Rectangle::new([(xa, ya), (xb, yb)], colour(b).filled()));
                }
                i = e;
            }
        }
        chart.draw_series(rects).pe()?;

        // Quiver of −∇φ, normalised, on a subgrid of about 20 × 20 nodes.
        let (si, sj) = (nx.div_ceil(20).max(1), ny.div_ceil(20).max(1));
        let dx = (g.xs[nx - 1] - g.xs[0]) / nx.max(2).saturating_sub(1) as f64 * si as f64;
        let dy = (g.ys[ny - 1] - g.ys[0]) / ny.max(2).saturating_sub(1) as f64 * sj as f64;
        let len = 0.75 * dx.abs().min(dy.abs());
        let mut arrows = Vec::new();
        for j in (sj / 2..ny).step_by(sj) {
            for i in (si / 2..nx).step_by(si) {
                let (gx, gy) = g.grad[j * nx + i];
                let n = gx.hypot(gy);
                if !(n.is_finite() && n > 0.0 && len > 0.0) {
                    continue;
                }
                let (ux, uy) = (-gx / n, -gy / n);
                let (x, y) = (g.xs[i], g.ys[j]);
                let (ax, ay) = (x - 0.5 * len * ux, y - 0.5 * len * uy);
                let (bx, by) = (x + 0.5 * len * ux, y + 0.5 * len * uy);
                let hl = 0.35 * len;
                let (c, sn) = (0.9f64.cos(), 0.45f64.sin());
                let left = (bx - hl * (ux * c - uy * sn), by - hl * (uy * c + ux * sn));
                let right = (bx - hl * (ux * c + uy * sn), by - hl * (uy * c - ux * sn));
                arrows.push(PathElement::new(
                    vec![(ax, ay), (bx, by)],
                    BLACK.stroke_width(1),
                ));
                arrows.push(PathElement::new(
                    vec![left, (bx, by), right],
                    BLACK.stroke_width(1),
                ));
            }
        }
        chart.draw_series(arrows).pe()?;

        // Obstacles on top.
        for (o, fill, edge) in &self.obstacles {
            chart
                .draw_series(std::iter::once(Polygon::new(o.clone(), fill.filled())))
                .pe()?;
            if let Some(e) = edge {
                let mut closed = o.clone();
                closed.extend(o.first().copied());
                chart
                    .draw_series(std::iter::once(PathElement::new(closed, e.stroke_width(1))))
                    .pe()?;
            }
        }

        // Start, goal, critical points with their labels.
        let label_font = (FONT, LEGEND_PX).into_font().color(&BLACK);
        let em = LEGEND_PX as f64 / 1.24;
        let inside = |q: (f64, f64)| q.0 >= xr.0 && q.0 <= xr.1 && q.1 >= yr.0 && q.1 <= yr.1;
        let mut labels: Vec<((f64, f64), String)> = Vec::new();
        if inside(self.start) {
            chart
                .draw_series(std::iter::once(Circle::new(self.start, 5, BLACK.filled())))
                .pe()?;
            labels.push((self.start, "start".into()));
        }
        if inside(self.goal) {
            let s = 6;
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at(self.goal)
                        + Circle::new((0, 0), s, RED.stroke_width(2))
                        + PathElement::new(vec![(-s - 3, 0), (s + 3, 0)], RED.stroke_width(2))
                        + PathElement::new(vec![(0, -s - 3), (0, s + 3)], RED.stroke_width(2)),
                ))
                .pe()?;
            labels.push((self.goal, "goal".into()));
        }
        for (x, y, kind) in &self.critical {
            let q = (*x, *y);
            if !inside(q) {
                continue;
            }
            let c = MAGENTA;
            match kind.as_str() {
                "minimum" => chart
                    .draw_series(std::iter::once(Circle::new(q, 5, c.filled())))
                    .pe()
                    .map(|_| ())?,
                "maximum" => chart
                    .draw_series(std::iter::once(Circle::new(q, 5, c.stroke_width(2))))
                    .pe()
                    .map(|_| ())?,
                _ => chart
                    .draw_series(std::iter::once(
                        EmptyElement::at(q)
                            + PathElement::new(vec![(-5, -5), (5, 5)], c.stroke_width(3))
                            + PathElement::new(vec![(-5, 5), (5, -5)], c.stroke_width(3)),
                    ))
                    .pe()
                    .map(|_| ())?,
            }
            labels.push((q, kind.clone()));
        }
        // Labels on white boxes, right of the point (left of it near the right edge); the
        // labels of points within a few pixels of each other (a goal at the minimum) joined.
        let plot = chart.plotting_area();
        let mut joined: Vec<((i32, i32), String)> = Vec::new();
        for (q, text) in labels {
            let pq = plot.map_coordinate(&q);
            match joined
                .iter_mut()
                .find(|(o, _)| (o.0 - pq.0).abs() <= 4 && (o.1 - pq.1).abs() <= 4)
            {
                Some((_, t)) => {
                    t.push_str(", ");
                    t.push_str(&text);
                }
                None => joined.push((pq, text)),
            }
        }
        for ((px, py), text) in joined {
            let tw = (0.62 * em * text.chars().count() as f64).round() as i32 + 6;
            let th = LEGEND_PX as i32 + 2;
            let (pr, _) = plot.get_pixel_range();
            let x = if px + 10 + tw < pr.end {
                px + 10
            } else {
                px - 10 - tw
            };
            let y = py - th / 2;
            let a = plot.strip_coord_spec();
            let (ox, oy) = a.get_base_pixel();
            let (bx, by) = (x - ox, y - oy);
            a.draw(&Rectangle::new(
                [(bx, by), (bx + tw, by + th)],
                WHITE.mix(0.85).filled(),
            ))
            .pe()?;
            a.draw(&Text::new(text, (bx + 3, by + 1), label_font.clone()))
                .pe()?;
        }

        // The key: φ bands, then the symbols.
        let key_font = (FONT, TICK_PX).into_font().color(&BLACK);
        let x0 = 8;
        let mut y = MARGIN_TOP as i32 + 4;
        right
            .draw(&Text::new(
                "φ bands (quantiles)",
                (x0, y),
                (FONT, LEGEND_PX).into_font().color(&BLACK),
            ))
            .pe()?;
        y += LEGEND_PX as i32 + 8;
        let box_h = ((h as i32 / 2 - y) / nb as i32).clamp(12, 24);
        // Highest band on top, edges labelled between the boxes.
        for b in (0..nb).rev() {
            right
                .draw(&Rectangle::new(
                    [(x0, y), (x0 + 26, y + box_h)],
                    colour(b).filled(),
                ))
                .pe()?;
            right
                .draw(&Rectangle::new(
                    [(x0, y), (x0 + 26, y + box_h)],
                    RGBColor(120, 120, 120).stroke_width(1),
                ))
                .pe()?;
            right
                .draw(&Text::new(
                    fmt_sig3(self.edges[b + 1]),
                    (x0 + 34, y - TICK_PX as i32 / 2),
                    key_font.clone(),
                ))
                .pe()?;
            y += box_h;
        }
        right
            .draw(&Text::new(
                fmt_sig3(self.edges[0]),
                (x0 + 34, y - TICK_PX as i32 / 2),
                key_font.clone(),
            ))
            .pe()?;
        y += 2 * LEGEND_PX as i32;
        let row = LEGEND_PX as i32 + 8;
        let sym = |y: i32| (x0 + 13, y + LEGEND_PX as i32 / 2);
        let tx = x0 + 34;
        let entries: Vec<&str> = {
            let mut v = vec!["−∇φ (direction)", "obstacle", "start", "goal"];
            for k in ["minimum", "saddle", "maximum"] {
                if self.critical.iter().any(|c| c.2 == k) {
                    v.push(k);
                }
            }
            v
        };
        for e in entries {
            let c = sym(y);
            match e {
                "obstacle" => {
                    right
                        .draw(&Rectangle::new(
                            [(c.0 - 10, c.1 - 6), (c.0 + 10, c.1 + 6)],
                            OBSTACLE_FILL.filled(),
                        ))
                        .pe()?;
                    right
                        .draw(&Rectangle::new(
                            [(c.0 - 10, c.1 - 6), (c.0 + 10, c.1 + 6)],
                            OBSTACLE_EDGE.stroke_width(1),
                        ))
                        .pe()?;
                }
                "start" => right.draw(&Circle::new(c, 5, BLACK.filled())).pe()?,
                "goal" => {
                    right.draw(&Circle::new(c, 6, RED.stroke_width(2))).pe()?;
                    right
                        .draw(&PathElement::new(
                            vec![(c.0 - 9, c.1), (c.0 + 9, c.1)],
                            RED.stroke_width(2),
                        ))
                        .pe()?;
                    right
                        .draw(&PathElement::new(
                            vec![(c.0, c.1 - 9), (c.0, c.1 + 9)],
                            RED.stroke_width(2),
                        ))
                        .pe()?;
                }
                "minimum" => right.draw(&Circle::new(c, 5, MAGENTA.filled())).pe()?,
                "maximum" => right
                    .draw(&Circle::new(c, 5, MAGENTA.stroke_width(2)))
                    .pe()?,
                "saddle" => {
                    for (a, b) in [((-5, -5), (5, 5)), ((-5, 5), (5, -5))] {
                        right
                            .draw(&PathElement::new(
                                vec![(c.0 + a.0, c.1 + a.1), (c.0 + b.0, c.1 + b.1)],
                                MAGENTA.stroke_width(3),
                            ))
                            .pe()?;
                    }
                }
                _ => {
                    right
                        .draw(&PathElement::new(
                            vec![(c.0 - 10, c.1), (c.0 + 10, c.1)],
                            BLACK.stroke_width(1),
                        ))
                        .pe()?;
                    right
                        .draw(&PathElement::new(
                            vec![(c.0 + 5, c.1 - 4), (c.0 + 10, c.1), (c.0 + 5, c.1 + 4)],
                            BLACK.stroke_width(1),
                        ))
                        .pe()?;
                }
            }
            let label = match e {
                "minimum" | "saddle" | "maximum" => format!("{e} of φ"),
                _ => e.to_string(),
            };
            right
                .draw(&Text::new(label, (tx, y), key_font.clone()))
                .pe()?;
            y += row;
        }
        Ok(())
    }
}

/// A potential field: filled bands of φ (12 quantile levels on a viridis ramp, each grid
/// node's cell coloured by its band), a quiver of −∇φ (unit arrows on a subgrid of about
/// 20 × 20 nodes), the obstacles filled grey from their true geometry on top, start, goal
/// and the critical points `(x, y, kind)` (`"minimum"`, `"saddle"`, `"maximum"`) marked and
/// labelled, a key with the band edges; equal axis scaling. [`ReportError::Empty`] when the
/// grid is smaller than 2 × 2, its arrays do not match, or φ has no finite value.
/// Writes `out/base.svg` and `out/base.png`.
#[allow(clippy::too_many_arguments)]
pub fn fig_field(
    out: &Path,
    base: &str,
    title: &str,
    grid: &FieldGridView,
    obstacles: &[forcenav_sim::scenario::ObstacleSpec],
    start: (f64, f64),
    goal: (f64, f64),
    critical: &[(f64, f64, &str)],
) -> Result<Vec<PathBuf>, ReportError> {
    let (nx, ny) = (grid.xs.len(), grid.ys.len());
    if nx < 2 || ny < 2 {
        return Err(ReportError::Empty(format!(
            "{base}: the grid has {nx} × {ny} nodes, at least 2 × 2 needed"
        )));
    }
    if grid.phi.len() != nx * ny || grid.grad.len() != nx * ny {
        return Err(ReportError::Empty(format!(
            "{base}: {} φ values and {} gradients for {nx} × {ny} nodes",
            grid.phi.len(),
            grid.grad.len()
        )));
    }
    let edges = quantile_edges(grid.phi, FIELD_BANDS)
        .ok_or_else(|| ReportError::Empty(format!("{base}: φ has no finite value")))?;
    let span = (grid.xs[nx - 1] - grid.xs[0])
        .abs()
        .max((grid.ys[ny - 1] - grid.ys[0]).abs())
        .max(1e-6);
    let fig = FieldFig {
        title: title.to_string(),
        grid: *grid,
        edges,
        obstacles: obstacle_polygons(obstacles, span / 1200.0),
        start,
        goal,
        critical: critical
            .iter()
            .map(|&(x, y, k)| (x, y, k.to_string()))
            .collect(),
    };
    render(out, base, FIGURE_SIZE, &fig)
}
