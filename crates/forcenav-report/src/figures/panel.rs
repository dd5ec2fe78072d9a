//! The plotting framework every figure is drawn with: a [`Panel`] (one chart: lines,
//! markers, filled polygons and cells, shaded x intervals, point labels, a legend in the
//! emptiest corner, in a column beside it or in a strip over it; a numeric or categorical x
//! axis, a linear or log y axis, the log one optionally with a row for zeros), a [`Fig`] (a
//! title over panels stacked vertically) and [`draw_panel`], which fits the axes, ticks and
//! legend to the data.
//!
//! What it is not: it knows nothing of runs, arms or fields; `run`, `arm` and `field` fill
//! panels with their data. The layers drawn from their data alone (contact shading,
//! polygons, point labels, polyline thinning) are `layers`.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::axis::{finite_range, pad_range, tick_formatter, ticks, to_axis, Axis};
use super::layers::{draw_labels, draw_polygons, draw_shading, thin_to_pixels, Chart};
use super::legend::{self, ColorKey, Glyph, MarkerKind, Symbol};
use super::scales::{self, ZeroRow};
use super::style::{
    CAPTION_PX, DESC_PX, FONT, GRID_BOLD, GRID_LIGHT, LEGEND_PX, MARGIN_BOTTOM, MARGIN_LEFT,
    MARGIN_RIGHT, MARGIN_TOP, SHADE, TICK_PX, TITLE_PX, X_LABEL_AREA, Y_LABEL_AREA,
};
use super::FIGURE_SIZE;
use crate::geometry::Outline;
use crate::render::{best_corner, clip_polyline, densify, render, Figure, Pe};
use crate::ReportError;

/// A polyline in data coordinates; non-finite points break it.
#[derive(Clone, Debug)]
pub(super) struct Line {
    /// Legend label (`None`: not in the legend).
    pub(super) label: Option<String>,
    /// The points.
    pub(super) pts: Vec<(f64, f64)>,
    /// Colour.
    pub(super) color: RGBColor,
    /// Stroke width (px).
    pub(super) width: u32,
    /// Dashed.
    pub(super) dashed: bool,
    /// Shown in the legend as an arrow (a direction field drawn as short polylines).
    pub(super) arrow: bool,
}

impl Line {
    /// A solid line of width 2 in the legend as `label`.
    pub(super) fn new(label: impl Into<String>, pts: Vec<(f64, f64)>, color: RGBColor) -> Line {
        Line {
            label: Some(label.into()),
            pts,
            color,
            width: 2,
            dashed: false,
            arrow: false,
        }
    }
    /// The line dashed.
    pub(super) fn dashed(mut self) -> Line {
        self.dashed = true;
        self
    }
    /// The line `w` px wide.
    pub(super) fn width(mut self, w: u32) -> Line {
        self.width = w;
        self
    }
    /// The line with an arrow for its legend symbol.
    pub(super) fn arrow(mut self) -> Line {
        self.arrow = true;
        self
    }
    fn symbol(&self) -> Symbol {
        if self.arrow {
            Symbol::Arrow(self.color)
        } else {
            Symbol::Line {
                color: self.color,
                width: self.width,
                dashed: self.dashed,
            }
        }
    }
}

/// Points marked alike, one legend entry.
#[derive(Clone, Debug)]
pub(super) struct Markers {
    /// Legend label (empty: not in the legend).
    pub(super) label: String,
    /// The points (data coordinates).
    pub(super) pts: Vec<(f64, f64)>,
    /// Colour.
    pub(super) color: RGBColor,
    /// Shape.
    pub(super) kind: MarkerKind,
    /// Size (px).
    pub(super) size: u32,
}

impl Markers {
    fn symbol(&self) -> Symbol {
        Symbol::Marker {
            kind: self.kind,
            color: self.color,
            size: self.size,
        }
    }
}

/// Where a panel's legend goes.
#[derive(Clone, Debug)]
pub(super) enum LegendAt {
    /// Inside the chart, in the corner meeting the least data; if every corner has data,
    /// room is made above it (unless the y range is fixed).
    Corner,
    /// In a column `width` px wide right of the chart, under an optional colour key.
    Column {
        /// Width of the column (px).
        width: u32,
        /// The colour key over the entries.
        key: Option<ColorKey>,
    },
    /// In rows over the chart, outside the plot area, as many as the entries need, each
    /// centred across the panel.
    Strip,
}

/// One chart: lines, markers, shaded x intervals, a legend in the emptiest corner.
#[derive(Clone, Debug)]
pub(super) struct Panel {
    /// A caption over the chart.
    pub(super) caption: Option<String>,
    /// x axis label.
    pub(super) x_desc: String,
    /// y axis label.
    pub(super) y_desc: String,
    /// Fixed x range (data units), else fitted to the data.
    pub(super) x_range: Option<(f64, f64)>,
    /// Fixed y range (data units), else fitted to the data in the x range.
    pub(super) y_range: Option<(f64, f64)>,
    /// A fitted linear y axis of non-negative data starts at 0.
    pub(super) y_from_zero: bool,
    /// Log x axis.
    pub(super) log_x: bool,
    /// Log y axis.
    pub(super) log_y: bool,
    /// With `log_y`: zeros are drawn in a row of their own below the decades, labelled "0"
    /// (see [`ZeroRow`]); otherwise a zero is not drawn on a log axis.
    pub(super) zero_row: bool,
    /// The names of a categorical x axis: category k (from 0) is at x = k + 1, its name
    /// under the axis (wrapped to its width), no numbers; empty for a numeric x axis. It
    /// fixes the x range to half a category either side.
    pub(super) x_categories: Vec<String>,
    /// Equal scaling of x and y (path plots).
    pub(super) equal: bool,
    /// Padding of fitted ranges as a share of their span; default 0.06 with equal scaling,
    /// else 0.03 for x and 0.05 for y.
    pub(super) pad: Option<f64>,
    /// x intervals shaded grey by the share of each pixel column they cover.
    pub(super) shading: Vec<(f64, f64)>,
    /// Legend label of the shading.
    pub(super) shading_label: String,
    /// Filled rectangles `[corner, opposite corner]` (data coordinates) over the grid and
    /// under everything else; not in the legend.
    pub(super) cells: Vec<([(f64, f64); 2], RGBColor)>,
    /// Lines drawn over the cells and under the polygons (a direction field).
    pub(super) under: Vec<Line>,
    /// Filled polygons (data coordinates) drawn under the lines: (outline, fill, edge).
    pub(super) polygons: Vec<(Outline, RGBColor, Option<RGBColor>)>,
    /// Legend label of the polygons.
    pub(super) polygon_label: Option<String>,
    /// Lines over the polygons.
    pub(super) lines: Vec<Line>,
    /// Markers over the lines.
    pub(super) markers: Vec<Markers>,
    /// Text labels on white boxes right of their points (left near the right edge); labels
    /// of points within a few pixels of each other are joined.
    pub(super) labels: Vec<((f64, f64), String)>,
    /// Points that must be in view (besides lines, markers, polygons and cells).
    pub(super) extent: Vec<(f64, f64)>,
    /// Where the legend goes.
    pub(super) legend: LegendAt,
}

impl Panel {
    /// An empty panel with these axis labels.
    pub(super) fn new(x_desc: &str, y_desc: &str) -> Panel {
        Panel {
            caption: None,
            x_desc: x_desc.into(),
            y_desc: y_desc.into(),
            x_range: None,
            y_range: None,
            y_from_zero: false,
            log_x: false,
            log_y: false,
            zero_row: false,
            x_categories: Vec::new(),
            equal: false,
            pad: None,
            shading: Vec::new(),
            shading_label: "contact mode".into(),
            cells: Vec::new(),
            under: Vec::new(),
            polygons: Vec::new(),
            polygon_label: None,
            lines: Vec::new(),
            markers: Vec::new(),
            labels: Vec::new(),
            extent: Vec::new(),
            legend: LegendAt::Corner,
        }
    }

    /// The legend's entries: direction-field lines, polygons, shading, lines, markers
    /// (those with a label and something to draw).
    pub(super) fn legend_entries(&self) -> Vec<(String, Symbol)> {
        let mut v = Vec::new();
        let labelled = |l: &Line| l.label.clone().filter(|_| !l.pts.is_empty());
        for l in &self.under {
            v.extend(labelled(l).map(|s| (s, l.symbol())));
        }
        if let (Some(l), Some(first)) = (&self.polygon_label, self.polygons.first()) {
            let (fill, edge) = self
                .polygons
                .iter()
                .find(|p| p.1 != WHITE)
                .map_or((first.1, first.2), |p| (p.1, p.2));
            let edge = edge.unwrap_or(fill);
            v.push((l.clone(), Symbol::Swatch { fill, edge }));
        }
        if !self.shading.is_empty() {
            v.push((self.shading_label.clone(), Symbol::Shade(SHADE)));
        }
        for l in &self.lines {
            v.extend(labelled(l).map(|s| (s, l.symbol())));
        }
        for m in &self.markers {
            if !m.pts.is_empty() && !m.label.is_empty() {
                v.push((m.label.clone(), m.symbol()));
            }
        }
        v
    }

    /// Estimated size (px) of the panel's corner legend.
    pub(super) fn legend_box(&self) -> (f64, f64) {
        let entries = self.legend_entries();
        let longest = entries
            .iter()
            .map(|(s, _)| s.chars().count())
            .max()
            .unwrap_or(0);
        legend::box_size(entries.len(), longest)
    }
}

/// A figure: a title over one or more panels stacked vertically (relative heights).
pub(super) struct Fig {
    /// The title.
    pub(super) title: String,
    /// (relative height, panel), top first.
    pub(super) panels: Vec<(f64, Panel)>,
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

/// Writes the figure `title` over `panels` as `out/base.svg` and `out/base.png` of
/// [`FIGURE_SIZE`].
pub(super) fn render_fig(
    out: &Path,
    base: &str,
    title: String,
    panels: Vec<(f64, Panel)>,
) -> Result<Vec<PathBuf>, ReportError> {
    render_fig_sized(out, base, FIGURE_SIZE, title, panels)
}

/// [`render_fig`] at `size` pixels (a figure of small multiples is taller).
pub(super) fn render_fig_sized(
    out: &Path,
    base: &str,
    size: (u32, u32),
    title: String,
    panels: Vec<(f64, Panel)>,
) -> Result<Vec<PathBuf>, ReportError> {
    render(out, base, size, &Fig { title, panels })
}

/// The smallest plot area (px) either side is fitted to, however small the panel.
const MIN_PLOT_PX: f64 = 50.0;
/// Padding of a fitted range as a share of its span, with equal scaling.
const PAD_EQUAL: f64 = 0.06;
/// Padding of a fitted x range as a share of its span.
const PAD_X: f64 = 0.03;
/// Padding of a fitted y range as a share of its span.
const PAD_Y: f64 = 0.05;
/// Step (share of the plot's side) at which lines and outlines are sampled for the legend
/// placement, so that a long straight segment counts where it passes.
const LEGEND_SAMPLE_STEP: f64 = 0.004;
/// Room made above the data for a corner legend: the legend's height plus this share of
/// the plot, at most [`LEGEND_ROOM_MAX`] of it.
const LEGEND_ROOM_GAP: f64 = 0.04;
/// The largest share of the plot made room for a corner legend.
const LEGEND_ROOM_MAX: f64 = 0.6;
/// Pixels per tick on the x axis.
const PX_PER_X_TICK: f64 = 80.0;
/// Pixels per tick on the y axis.
const PX_PER_Y_TICK: f64 = 45.0;
/// The fewest ticks on an axis.
const TICKS_MIN: usize = 3;
/// The most ticks on an axis.
const TICKS_MAX: usize = 10;
/// Grey of a panel's caption.
const CAPTION_GREY: RGBColor = RGBColor(60, 60, 60);
/// The corner legend's margin (px).
const LEGEND_MARGIN: u32 = 8;
/// The corner legend's height per entry (px).
const LEGEND_ENTRY_PX: u32 = 24;
/// The opacity of the corner legend's white background.
const LEGEND_OPACITY: f64 = 0.9;
/// The corner legend's border.
const LEGEND_BORDER: RGBColor = RGBColor(150, 150, 150);

/// The legend area split off a panel.
enum LegendArea<'k, DB: DrawingBackend> {
    /// A column right of the chart, and the colour key over its entries.
    Column(DrawingArea<DB, Shift>, Option<&'k ColorKey>),
    /// A strip over the chart.
    Strip(DrawingArea<DB, Shift>),
}

/// A panel's chart area and its legend area, if any (none for a corner legend).
type PanelAreas<'k, DB> = (DrawingArea<DB, Shift>, Option<LegendArea<'k, DB>>);

/// An axis range (axis units): (low, high).
type Range = (f64, f64);

/// The label of a tick (axis units).
type TickLabel = Box<dyn Fn(&f64) -> String>;

/// A data point of `p` in axis units (log10 on a log axis; a zero at the zero row, if any).
fn axis_point(p: &Panel, zero: Option<&ZeroRow>, q: (f64, f64)) -> (f64, f64) {
    let y = match zero {
        Some(z) => z.map(q.1),
        None => to_axis(q.1, p.log_y),
    };
    (to_axis(q.0, p.log_x), y)
}

/// The x label area (px) of `p` on a plot `pw` px wide: the categories' wrapped names, and
/// the axis label under them, when there are categories; else the fixed [`X_LABEL_AREA`].
fn x_label_area(p: &Panel, pw: f64) -> u32 {
    if p.x_categories.is_empty() {
        return X_LABEL_AREA;
    }
    let desc = if p.x_desc.is_empty() { 0 } else { DESC_PX + 6 };
    scales::category_label_height(&p.x_categories, pw) + desc
}

/// The bold and light ticks of the x and y axes over `xr` × `yr` (axis units) of a plot
/// `pw` × `ph` px, and the label of a y tick.
fn axis_ticks(
    p: &Panel,
    zero: Option<&ZeroRow>,
    (xr, yr): (Range, Range),
    (pw, ph): (f64, f64),
) -> (Axis, Axis, TickLabel) {
    let n_x = ((pw / PX_PER_X_TICK) as usize).clamp(TICKS_MIN, TICKS_MAX);
    let n_y = ((ph / PX_PER_Y_TICK) as usize).clamp(TICKS_MIN, TICKS_MAX);
    let xt = if p.x_categories.is_empty() {
        ticks(xr, n_x, p.log_x)
    } else {
        // No numbered ticks: the categories' own marks and names are drawn after the mesh,
        // light lines between neighbours.
        (
            Vec::new(),
            scales::category_separators(p.x_categories.len()),
        )
    };
    let (yt, fy): (_, TickLabel) = match zero {
        Some(z) => {
            let yt = z.ticks(yr.1, n_y);
            let f = z.formatter(&yt.0);
            (yt, Box::new(f))
        }
        None => {
            let yt = ticks(yr, n_y, p.log_y);
            let f = tick_formatter(&yt.0, p.log_y);
            (yt, Box::new(f))
        }
    };
    (Axis::new(xr, xt), Axis::new(yr, yt), fy)
}

/// Draws `p` on `area`: axes fitted to the data, grid, shading, cells, polygons, lines,
/// markers, labels, legend.
pub(super) fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &Panel,
) -> Result<(), String> {
    let entries = p.legend_entries();
    let (area, legend_area) = panel_areas(area, p, &entries)?;
    let (w, h) = area.dim_in_pixel();
    let pw = (w as f64 - (MARGIN_LEFT + MARGIN_RIGHT + Y_LABEL_AREA) as f64).max(MIN_PLOT_PX);
    let x_area = x_label_area(p, pw);
    let ph = (h as f64 - (MARGIN_TOP + MARGIN_BOTTOM + x_area) as f64).max(MIN_PLOT_PX);
    let (mut xr, mut yr, zero) = fit_ranges(p, &axis_points(p), (pw, ph))?;
    let ax = |q: (f64, f64)| axis_point(p, zero.as_ref(), q);
    let corner = match legend_area {
        None => legend_corner(p, &entries, &ax, (&mut xr, &mut yr), (pw, ph)),
        Some(_) => SeriesLabelPosition::UpperRight,
    };
    let (x_axis, y_axis, fy) = axis_ticks(p, zero.as_ref(), (xr, yr), (pw, ph));
    let fx = tick_formatter(&x_axis.bold, p.log_x);

    let mut chart = ChartBuilder::on(&area)
        .margin_left(MARGIN_LEFT)
        .margin_right(MARGIN_RIGHT)
        .margin_top(MARGIN_TOP)
        .margin_bottom(MARGIN_BOTTOM)
        .x_label_area_size(x_area)
        .y_label_area_size(Y_LABEL_AREA)
        .build_cartesian_2d(x_axis, y_axis)
        .pe()?;

    // Shading and the zero row first, then the grid over them, then the data.
    if !p.shading.is_empty() {
        draw_shading(
            &mut chart,
            &p.shading,
            &p.shading_label,
            p.log_x,
            xr,
            yr,
            pw,
        )?;
    }
    if let Some(z) = &zero {
        z.fill(&mut chart, xr)?;
    }

    let mut mesh = chart.configure_mesh();
    if !p.x_desc.is_empty() {
        mesh.x_desc(p.x_desc.clone());
    }
    mesh.y_desc(p.y_desc.clone())
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .label_style((FONT, TICK_PX))
        .axis_desc_style((FONT, DESC_PX))
        .bold_line_style(GRID_BOLD)
        .light_line_style(GRID_LIGHT)
        .axis_style(BLACK)
        .draw()
        .pe()?;
    if !p.x_categories.is_empty() {
        scales::draw_categories(&area, &chart, &p.x_categories, yr.0)?;
    }
    if let Some(z) = &zero {
        z.draw_break(&area, &chart, xr.0)?;
    }

    draw_data(&mut chart, p, &ax, xr, yr)?;

    match legend_area {
        Some(LegendArea::Column(col, key)) => legend::draw_column(&col, key, &entries)?,
        Some(LegendArea::Strip(strip)) => {
            legend::draw_strip(&strip, &entries, (MARGIN_LEFT, MARGIN_RIGHT))?
        }
        None if !entries.is_empty() => chart
            .configure_series_labels()
            .position(corner)
            .margin(LEGEND_MARGIN)
            .legend_area_size(LEGEND_ENTRY_PX)
            .label_font((FONT, LEGEND_PX))
            .background_style(WHITE.mix(LEGEND_OPACITY))
            .border_style(LEGEND_BORDER)
            .draw()
            .pe()?,
        None => {}
    }
    Ok(())
}

/// The chart's area of `area` under the panel's caption, and the legend column split off
/// its right (for [`LegendAt::Column`]) or the strip of `entries` split off its top (for
/// [`LegendAt::Strip`]).
fn panel_areas<'k, DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &'k Panel,
    entries: &[(String, Symbol)],
) -> Result<PanelAreas<'k, DB>, String> {
    let area = match &p.caption {
        Some(c) => area
            .titled(c, (FONT, CAPTION_PX).into_font().color(&CAPTION_GREY))
            .pe()?,
        None => area.clone(),
    };
    Ok(match &p.legend {
        LegendAt::Corner => (area, None),
        LegendAt::Column { width, key } => {
            let (w, _) = area.dim_in_pixel();
            let (left, right) = area.split_horizontally(w.saturating_sub(*width));
            (left, Some(LegendArea::Column(right, key.as_ref())))
        }
        LegendAt::Strip => {
            let (w, _) = area.dim_in_pixel();
            let rows = w.saturating_sub(MARGIN_LEFT + MARGIN_RIGHT) as f64;
            let (top, rest) = area.split_vertically(legend::strip_height(entries, rows));
            (rest, Some(LegendArea::Strip(top)))
        }
    })
}

/// Every point of `p` that must be in view, in axis units: lines, markers, polygons,
/// cells and the extent (zeros on a log axis left out: a zero row is added under the fitted
/// decades).
fn axis_points(p: &Panel) -> Vec<(f64, f64)> {
    let ax = |q: (f64, f64)| axis_point(p, None, q);
    let mut all: Vec<(f64, f64)> = Vec::new();
    for l in p.under.iter().chain(&p.lines) {
        all.extend(l.pts.iter().map(|&q| ax(q)));
    }
    for m in &p.markers {
        all.extend(m.pts.iter().map(|&q| ax(q)));
    }
    for (o, _, _) in &p.polygons {
        all.extend(o.iter().map(|&q| ax(q)));
    }
    for (c, _) in &p.cells {
        all.extend(c.iter().map(|&q| ax(q)));
    }
    all.extend(p.extent.iter().map(|&q| ax(q)));
    all
}

/// The axis ranges (axis units) of a plot `pw` × `ph` px: the fixed ones (a categorical x
/// axis's from its categories), else fitted to `all` and padded (y to what lies in the x
/// range), equalized for equal scaling; with a zero row, the y range grows down by the row,
/// which is returned (a panel of zeros alone gets the decades 1–10 over it).
fn fit_ranges(
    p: &Panel,
    all: &[(f64, f64)],
    (pw, ph): (f64, f64),
) -> Result<(Range, Range, Option<ZeroRow>), String> {
    let with_zero_row = p.zero_row && p.log_y;
    let mut xr = match p.x_range {
        _ if !p.x_categories.is_empty() => scales::category_range(p.x_categories.len()),
        Some((a, b)) => (to_axis(a, p.log_x), to_axis(b, p.log_x)),
        None => {
            let r = finite_range(all.iter().map(|q| q.0)).ok_or("no data to plot")?;
            let pad = p.pad.unwrap_or(if p.equal { PAD_EQUAL } else { PAD_X });
            pad_range(r, pad, false, p.log_x)
        }
    };
    // The y range of what is in the x range.
    let yr_data = finite_range(
        all.iter()
            .filter(|q| q.0 >= xr.0 && q.0 <= xr.1)
            .map(|q| q.1),
    );
    let yr_data = match yr_data {
        None if with_zero_row => Some((0.0, 1.0)),
        r => r,
    };
    let mut yr = match p.y_range {
        Some((a, b)) => (to_axis(a, p.log_y), to_axis(b, p.log_y)),
        None => pad_range(
            yr_data.ok_or("no data to plot")?,
            p.pad.unwrap_or(if p.equal { PAD_EQUAL } else { PAD_Y }),
            p.y_from_zero,
            p.log_y,
        ),
    };
    let zero = with_zero_row.then(|| ZeroRow::below(yr));
    if let Some(z) = &zero {
        yr.0 = z.lo;
    }
    if p.equal {
        equalize(&mut xr, &mut yr, (pw, ph));
    }
    Ok((xr, yr, zero))
}

/// Widens the shorter of the ranges about its centre so that x and y have one scale on a
/// plot `pw` × `ph` px.
fn equalize(xr: &mut (f64, f64), yr: &mut (f64, f64), (pw, ph): (f64, f64)) {
    let sx = (xr.1 - xr.0) / pw;
    let sy = (yr.1 - yr.0) / ph;
    let s = sx.max(sy);
    let cx = 0.5 * (xr.0 + xr.1);
    let cy = 0.5 * (yr.0 + yr.1);
    *xr = (cx - 0.5 * s * pw, cx + 0.5 * s * pw);
    *yr = (cy - 0.5 * s * ph, cy + 0.5 * s * ph);
}

/// The corner legend's placement: the corner meeting the least data; if every corner has
/// data (and the y range is not fixed), room is made above the data (`yr` grows, `xr` too
/// when equalized) and the upper corner with less data is taken.
fn legend_corner(
    p: &Panel,
    entries: &[(String, Symbol)],
    ax: &impl Fn((f64, f64)) -> (f64, f64),
    (xr, yr): (&mut Range, &mut Range),
    (pw, ph): (f64, f64),
) -> SeriesLabelPosition {
    let (lw, lh) = p.legend_box();
    let (lw, lh) = (lw / pw, lh / ph);
    let dense = normalized_data(p, ax, *xr, *yr);
    let (mut corner, count) = best_corner(&dense, (lw, lh));
    if count > 0 && !entries.is_empty() && p.y_range.is_none() {
        let frac = (lh + LEGEND_ROOM_GAP).min(LEGEND_ROOM_MAX);
        yr.1 = yr.0 + (yr.1 - yr.0) / (1.0 - frac);
        if p.equal {
            equalize(xr, yr, (pw, ph));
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
    corner
}

/// The lines, closed polygon outlines (both densified) and markers of `p` (mapped to axis
/// units by `ax`) in the unit square of the ranges `xr` × `yr`: where the data meets a
/// corner legend.
fn normalized_data(
    p: &Panel,
    ax: &impl Fn((f64, f64)) -> (f64, f64),
    xr: (f64, f64),
    yr: (f64, f64),
) -> Vec<(f64, f64)> {
    let norm = |q: (f64, f64)| {
        let q = ax(q);
        ((q.0 - xr.0) / (xr.1 - xr.0), (q.1 - yr.0) / (yr.1 - yr.0))
    };
    let mut dense = Vec::new();
    let mut push_poly = |pts: &[(f64, f64)]| {
        let n: Vec<(f64, f64)> = pts.iter().map(|&q| norm(q)).collect();
        densify(&n, LEGEND_SAMPLE_STEP, &mut dense);
    };
    for l in p.under.iter().chain(&p.lines) {
        push_poly(&l.pts);
    }
    for (o, _, _) in &p.polygons {
        let mut closed = o.clone();
        closed.extend(o.first().copied());
        push_poly(&closed);
    }
    for m in &p.markers {
        dense.extend(m.pts.iter().map(|&q| norm(q)));
    }
    dense
}

/// The data of `p` over the grid, bottom to top: cells, direction-field lines, polygons,
/// lines, markers, labels.
fn draw_data<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    p: &Panel,
    ax: &impl Fn((f64, f64)) -> (f64, f64),
    xr: (f64, f64),
    yr: (f64, f64),
) -> Result<(), String> {
    if !p.cells.is_empty() {
        chart
            .draw_series(
                p.cells
                    .iter()
                    .map(|(c, color)| Rectangle::new([ax(c[0]), ax(c[1])], color.filled())),
            )
            .pe()?;
    }
    for l in &p.under {
        draw_line(chart, l, ax, xr, yr)?;
    }
    if !p.polygons.is_empty() {
        draw_polygons(chart, &p.polygons, p.polygon_label.as_ref(), ax)?;
    }
    for l in &p.lines {
        draw_line(chart, l, ax, xr, yr)?;
    }
    for m in &p.markers {
        draw_markers(chart, m, ax, xr, yr)?;
    }
    if !p.labels.is_empty() {
        draw_labels(chart, &p.labels, ax, xr, yr)?;
    }
    Ok(())
}

/// One marker set, the points in view only, one glyph per pixel (thousands of hits of a
/// chattering run fall on a few pixels); nothing (and no legend entry) when none is in view.
fn draw_markers<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    m: &Markers,
    ax: &impl Fn((f64, f64)) -> (f64, f64),
    xr: (f64, f64),
    yr: (f64, f64),
) -> Result<(), String> {
    let mut seen = std::collections::HashSet::new();
    let pts: Vec<(f64, f64)> = m
        .pts
        .iter()
        .map(|&q| ax(q))
        .filter(|q| q.0 >= xr.0 && q.0 <= xr.1 && q.1 >= yr.0 && q.1 <= yr.1)
        .filter(|q| seen.insert(chart.backend_coord(q)))
        .collect();
    if pts.is_empty() {
        return Ok(());
    }
    let sym = m.symbol();
    let drawn = chart
        .draw_series(pts.iter().map(|&at| Glyph { symbol: sym, at }))
        .pe()?;
    if !m.label.is_empty() {
        drawn
            .label(m.label.clone())
            .legend(move |at| Glyph::legend(sym, at));
    }
    Ok(())
}

/// One line, clipped to the view; its label goes with its first visible piece.
fn draw_line<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    l: &Line,
    ax: &impl Fn((f64, f64)) -> (f64, f64),
    xr: (f64, f64),
    yr: (f64, f64),
) -> Result<(), String> {
    let pts: Vec<(f64, f64)> = l.pts.iter().map(|&q| ax(q)).collect();
    let style = l.color.stroke_width(l.width);
    let mut first = true;
    // Thinned to whole pixels; a piece that covers one pixel, or exactly the pixels of a
    // piece already drawn (a chattering run's path crosses the same spot thousands of
    // times), is left out: what is drawn is the same, the SVG much smaller.
    let mut seen = std::collections::HashSet::new();
    let pieces: Vec<Vec<(f64, f64)>> = clip_polyline(&pts, xr, yr)
        .into_iter()
        .map(|piece| thin_to_pixels(piece, |q| chart.backend_coord(q)))
        .filter(|piece| {
            let px: Vec<(i32, i32)> = piece.iter().map(|q| chart.backend_coord(q)).collect();
            px.windows(2).any(|w| w[0] != w[1]) && seen.insert(px)
        })
        .collect();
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
                let s = l.symbol();
                anno.label(label.clone())
                    .legend(move |at| Glyph::legend(s, at));
            }
            first = false;
        }
    }
    Ok(())
}
