//! The path of a run in space: one figure of four panels — the top (x–y), front (x–z) and
//! side (y–z) orthographic projections, laid out as an engineering drawing (the top view
//! over the front view, the side view right of it, each on equal axes), and a perspective
//! view (`perspective`) beside the top view — under one legend.
//!
//! In the projections each obstacle is drawn as the exact outline of its members'
//! projections (a group's members filled together, their inner edges covered), painted far
//! to near along the view; the path, coloured by mode as in the plane, and the hit, exit,
//! start and goal markers are drawn over them.
//!
//! What it is not: the time series of a run in space are the planar figures' own
//! (`run`, written over the dimension); the geometry is [`crate::space`]'s.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use forcenav_control::math::Vec3;

use super::legend::{self, MarkerKind, Symbol};
use super::panel::{draw_panel, Line, Markers, Panel};
use super::perspective::{self, pale, Perspective, Stroke};
use super::run::{path_kind, switch_mask, time_range, title};
use super::style::{
    fmt_g, BLUE, FONT, GREEN, MARGIN_LEFT, MARGIN_RIGHT, OBSTACLE_EDGE, OBSTACLE_FILL, ORANGE,
    PINK, PURPLE, RED, TITLE_PX,
};
use super::MAX_POINTS;
use crate::render::{decimate_stride, render, Figure, Pe};
use crate::space::camera::{choose_azimuth, Camera};
use crate::space::{arc_cells, bounds, convex_hull, inset, obstacles, Solid};
use crate::{ReportError, RunData};
use forcenav_sim::world::shapes::Shape3;

/// Size of the figure of a run in space (pixels; the SVG has the same user units).
pub const SPACE_FIGURE_SIZE: (u32, u32) = (1200, 1050);

/// Elevation of the perspective view's camera (degrees).
pub const PERSPECTIVE_ELEVATION: f64 = 30.0;

/// The smallest share of the width a column of panels gets, and of the height a row.
const MIN_COLUMN: f64 = 0.36;
const MIN_ROW: f64 = 0.3;
/// A group's inner edges are covered by its members filled again, moved inward by this many
/// outline chords (two to three pixels: clear of the outer edge's stroke, whatever the
/// rounding to pixels).
const INSET_DIVISIONS: f64 = 1.6;

/// One orthographic view: the coordinates it shows, the one it looks along (and from which
/// side: +1 the eye on the high side), its caption and axis labels.
struct View {
    axes: [usize; 2],
    along: (usize, f64),
    caption: &'static str,
    labels: [&'static str; 2],
}

/// The three projections: top (from +z), front (from −y), side (from +x).
const VIEWS: [View; 3] = [
    View {
        axes: [0, 1],
        along: (2, 1.0),
        caption: "top view (x–y, from +z)",
        labels: ["x (m)", "y (m)"],
    },
    View {
        axes: [0, 2],
        along: (1, -1.0),
        caption: "front view (x–z, from −y)",
        labels: ["x (m)", "z (m)"],
    },
    View {
        axes: [1, 2],
        along: (0, 1.0),
        caption: "side view (y–z, from +x)",
        labels: ["y (m)", "z (m)"],
    },
];

/// The figure: title, legend, the three views and the perspective, the shares of the
/// columns (left, right) and rows (top, bottom).
struct SpaceFig {
    title: String,
    legend: Vec<(String, Symbol)>,
    views: [Panel; 3],
    perspective: Perspective,
    columns: f64,
    rows: f64,
}

impl Figure for SpaceFig {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let area = root
            .titled(&self.title, (FONT, TITLE_PX).into_font().color(&BLACK))
            .pe()?;
        let (w, h) = area.dim_in_pixel();
        let strip = legend::strip_height(
            &self.legend,
            w.saturating_sub(MARGIN_LEFT + MARGIN_RIGHT) as f64,
        );
        let (top, rest) = area.split_vertically(strip);
        legend::draw_strip(&top, &self.legend, (MARGIN_LEFT, MARGIN_RIGHT))?;
        let left = (w as f64 * self.columns).round() as i32;
        let upper = ((h - strip) as f64 * self.rows).round() as i32;
        let (up, down) = rest.split_vertically(upper);
        let (tl, tr) = up.split_horizontally(left);
        let (bl, br) = down.split_horizontally(left);
        draw_panel(&tl, &self.views[0])?;
        perspective::draw(&tr, &self.perspective)?;
        draw_panel(&bl, &self.views[1])?;
        draw_panel(&br, &self.views[2])
    }
}

/// The path of a run in space (the 3-D counterpart of [`crate::fig_path`]): the top, front
/// and side projections and a perspective view, the obstacles from their true geometry
/// (groups as their members), the path coloured by mode, hit and exit points, start and goal;
/// the perspective's camera at the azimuth that hides the least of the path
/// ([`choose_azimuth`]) and [`PERSPECTIVE_ELEVATION`]. Writes `out/base.svg` and
/// `out/base.png` of [`SPACE_FIGURE_SIZE`].
///
/// Errors: [`ReportError::Empty`] without rows, [`ReportError::Parse`] when an obstacle of
/// the scenario is not a 3-D one.
pub fn fig_space_path(
    run: &RunData<3>,
    out: &Path,
    base: &str,
) -> Result<Vec<PathBuf>, ReportError> {
    time_range(run)?;
    let shapes = obstacles(&run.spec).map_err(|message| ReportError::Parse {
        path: run.dir.join("summary.json"),
        line: None,
        message,
    })?;
    let solids = Solid::of(&shapes);
    let rows = &run.rows;
    let keep = switch_mask(rows);
    let idx = decimate_stride(rows.len(), &keep, MAX_POINTS);
    let path: Vec<(Vec3, usize)> = idx
        .iter()
        .map(|&i| (rows[i].x, path_kind(&rows[i])))
        .collect();
    let (start, goal) = (point(&run.spec.start), point(&run.spec.goal));
    let bounds = bounds(&shapes, path.iter().map(|p| p.0).chain([start, goal]));
    let span = (bounds.1 - bounds.0).norm().max(1e-6);
    let hits: Vec<Vec3> = run.events.iter().map(|e| e.x_hit).collect();
    let exits: Vec<Vec3> = run.events.iter().filter_map(|e| e.x_exit).collect();
    let marks = Marks {
        hits: &hits,
        exits: &exits,
        start,
        goal,
    };

    let views = VIEWS.map(|v| view_panel(&v, &solids, &path, &marks, span));
    let pts: Vec<Vec3> = path.iter().map(|p| p.0).collect();
    let az = choose_azimuth(
        &shapes,
        bounds,
        PERSPECTIVE_ELEVATION.to_radians(),
        &pts,
        &[start, goal],
    );
    let cam = Camera::framing(bounds.0, bounds.1, az, PERSPECTIVE_ELEVATION.to_radians());
    let (persp, any_hidden) = perspective_view(&cam, &shapes, &solids, &path, &marks, bounds);

    let d = |k: usize| (bounds.1[k] - bounds.0[k]).max(1e-3 * span);
    let columns = (d(0) / (d(0) + d(1))).clamp(MIN_COLUMN, 1.0 - MIN_COLUMN);
    let rows_share = (d(1) / (d(1) + d(2))).clamp(MIN_ROW, 1.0 - MIN_ROW);
    let drifting = path.iter().any(|p| p.1 == 2);
    let fig = SpaceFig {
        title: title(run, &what(run)),
        legend: legend_entries(&marks, drifting, any_hidden),
        views,
        perspective: persp,
        columns,
        rows: rows_share,
    };
    render(out, base, SPACE_FIGURE_SIZE, &fig)
}

/// The title's description: termination, time of convergence, episodes.
fn what(run: &RunData<3>) -> String {
    let mut what = format!("path in space ({}", run.termination());
    if let Some(t) = run.summary.t_converged {
        what.push_str(&format!(" at t = {} s", fmt_g(t)));
    }
    let n = run.events.len();
    what.push_str(&format!(
        ", {n} contact episode{})",
        if n == 1 { "" } else { "s" }
    ));
    what
}

/// The marked points of the figure.
struct Marks<'a> {
    hits: &'a [Vec3],
    exits: &'a [Vec3],
    start: Vec3,
    goal: Vec3,
}

/// A scenario's start or goal as a point (missing components 0).
fn point(v: &[f64]) -> Vec3 {
    let c = |k: usize| v.get(k).copied().unwrap_or(0.0);
    Vec3::new(c(0), c(1), c(2))
}

/// The shared legend: obstacles, path kinds, the hidden path, markers (those the figure
/// shows).
fn legend_entries(m: &Marks, drifting: bool, hidden: bool) -> Vec<(String, Symbol)> {
    let line = |color, dashed| Symbol::Line {
        color,
        width: 2,
        dashed,
    };
    let marker = |kind, color, size| Symbol::Marker { kind, color, size };
    let xyz = |p: Vec3| format!("({}, {}, {})", fmt_g(p.x), fmt_g(p.y), fmt_g(p.z));
    let mut v = vec![
        (
            "obstacle (true geometry; a group as its members)".to_string(),
            Symbol::Swatch {
                fill: OBSTACLE_FILL,
                edge: OBSTACLE_EDGE,
            },
        ),
        ("free motion (law 6)".into(), line(BLUE, false)),
        ("contact, sliding (law 10)".into(), line(RED, false)),
    ];
    if drifting {
        v.push((
            "contact mode, ‖f‖ = 0: drifting (contact_lost)".into(),
            line(PINK, true),
        ));
    }
    if hidden {
        v.push((
            "path hidden by an obstacle (perspective)".into(),
            line(pale(BLUE), true),
        ));
    }
    if !m.hits.is_empty() {
        v.push((
            "hit points x_h".into(),
            marker(MarkerKind::Triangle, ORANGE, 6),
        ));
    }
    if !m.exits.is_empty() {
        v.push((
            "exit points x_e".into(),
            marker(MarkerKind::Ring, PURPLE, 6),
        ));
    }
    v.push((
        format!("start {}", xyz(m.start)),
        marker(MarkerKind::Dot, BLACK, 5),
    ));
    v.push((
        format!("goal x_D {}", xyz(m.goal)),
        marker(MarkerKind::Target, GREEN, 6),
    ));
    v
}

/// The colour of a path kind (`run::path_kind`): free, sliding, drifting.
fn kind_color(kind: usize) -> (RGBColor, bool) {
    match kind {
        0 => (BLUE, false),
        1 => (RED, false),
        _ => (PINK, true),
    }
}

/// The points of `path` split where its kind (or, with `split`, another flag) changes: each
/// piece's kind, flag and points (a piece ends on the first point of the next).
fn pieces<T: Copy>(
    path: &[(Vec3, usize)],
    flag: impl Fn(usize) -> bool,
    at: impl Fn(Vec3) -> Option<T>,
) -> Vec<(usize, bool, Vec<T>)> {
    let mut out: Vec<(usize, bool, Vec<T>)> = Vec::new();
    for (i, &(p, kind)) in path.iter().enumerate() {
        let Some(q) = at(p) else {
            continue;
        };
        let f = flag(i);
        match out.last_mut() {
            Some(last) if last.0 == kind && last.1 == f => last.2.push(q),
            Some(last) => {
                last.2.push(q);
                out.push((kind, f, vec![q]));
            }
            None => out.push((kind, f, vec![q])),
        }
    }
    out
}

/// One orthographic view: the obstacles' outlines painted far to near along the view, the
/// path by kind, the markers; equal axes, no legend of its own.
fn view_panel(v: &View, solids: &[Solid], path: &[(Vec3, usize)], m: &Marks, span: f64) -> Panel {
    let [a, b] = v.axes;
    let mut p = Panel::new(v.labels[0], v.labels[1]);
    p.caption = Some(v.caption.into());
    p.equal = true;
    // Chords of about a pixel and a half at the figure's size (the outlines' arcs are the
    // members' roundings; finer adds bytes, not detail).
    let res = span / 400.0;
    // Obstacles far to near: by the largest coordinate toward the eye of their members.
    let (k, side) = v.along;
    let mut order: Vec<usize> = solids.iter().map(|s| s.obstacle).collect();
    order.dedup();
    let near = |o: usize| {
        solids
            .iter()
            .filter(|s| s.obstacle == o)
            .map(|s| side * s.center[k])
            .fold(f64::NEG_INFINITY, f64::max)
    };
    order.sort_by(|x, y| near(*x).total_cmp(&near(*y)));
    for o in order {
        let members: Vec<_> = solids
            .iter()
            .filter(|s| s.obstacle == o)
            .map(|s| s.outline([a, b], res))
            .collect();
        for outline in &members {
            p.polygons
                .push((outline.clone(), OBSTACLE_FILL, Some(OBSTACLE_EDGE)));
        }
        if members.len() > 1 {
            for outline in &members {
                let inner = convex_hull(inset(outline, INSET_DIVISIONS * res));
                p.polygons.push((inner, OBSTACLE_FILL, None));
            }
        }
    }
    for (kind, _, pts) in pieces(path, |_| false, |q| Some((q[a], q[b]))) {
        let (color, dashed) = kind_color(kind);
        let mut l = Line {
            label: None,
            ..Line::new("", pts, color)
        };
        l.dashed = dashed;
        p.lines.push(l);
    }
    let proj = |q: &Vec3| (q[a], q[b]);
    let mark = |pts: Vec<(f64, f64)>, color, kind, size| Markers {
        label: String::new(),
        pts,
        color,
        kind,
        size,
    };
    p.markers.push(mark(
        m.hits.iter().map(proj).collect(),
        ORANGE,
        MarkerKind::Triangle,
        6,
    ));
    p.markers.push(mark(
        m.exits.iter().map(proj).collect(),
        PURPLE,
        MarkerKind::Ring,
        6,
    ));
    p.markers
        .push(mark(vec![proj(&m.start)], BLACK, MarkerKind::Dot, 5));
    p.markers
        .push(mark(vec![proj(&m.goal)], GREEN, MarkerKind::Target, 6));
    p
}

/// The perspective view from `cam`, and whether any of the path is hidden in it.
fn perspective_view(
    cam: &Camera,
    shapes: &[Shape3],
    solids: &[Solid],
    path: &[(Vec3, usize)],
    m: &Marks,
    bounds: (Vec3, Vec3),
) -> (Perspective, bool) {
    let span = (bounds.1 - bounds.0).norm().max(1e-6);
    let margin = 0.01 * span;
    let hidden: Vec<bool> = path
        .iter()
        .map(|p| cam.hidden(shapes, p.0, margin))
        .collect();
    // At most 4 cells per 45° of rounding: the panel is a few hundred pixels across.
    let faces = perspective::faces(cam, solids, |s| arc_cells(s.radius, span).min(4));
    let (under, labels) = perspective::floor(cam, bounds, bounds.0.z);
    let path_strokes: Vec<Stroke> = pieces(path, |i| hidden[i], |q| cam.project(q))
        .into_iter()
        .map(|(kind, hid, pts)| {
            let (color, dashed) = kind_color(kind);
            Stroke {
                pts,
                color: if hid { pale(color) } else { color },
                width: if hid { 1 } else { 2 },
                dashed: dashed || hid,
            }
        })
        .collect();
    let marker = |kind, color, size| Symbol::Marker { kind, color, size };
    let mut marks = Vec::new();
    let mut mark = |pts: &[Vec3], s: Symbol| {
        marks.extend(pts.iter().filter_map(|&q| cam.project(q)).map(|q| (s, q)));
    };
    mark(m.hits, marker(MarkerKind::Triangle, ORANGE, 6));
    mark(m.exits, marker(MarkerKind::Ring, PURPLE, 6));
    mark(&[m.start], marker(MarkerKind::Dot, BLACK, 5));
    mark(&[m.goal], marker(MarkerKind::Target, GREEN, 6));
    // The view: everything projected.
    let mut xs = Vec::new();
    let mut ys = Vec::new();
    let mut take = |q: (f64, f64)| {
        xs.push(q.0);
        ys.push(q.1);
    };
    under
        .iter()
        .flat_map(|s| s.pts.iter())
        .for_each(|&q| take(q));
    faces.iter().flat_map(|f| f.0.iter()).for_each(|&q| take(q));
    path_strokes
        .iter()
        .flat_map(|s| s.pts.iter())
        .for_each(|&q| take(q));
    let range = |v: &[f64]| {
        let (lo, hi) = super::axis::finite_range(v.iter().copied()).unwrap_or((-1.0, 1.0));
        let pad = 0.04 * (hi - lo).max(1e-9);
        (lo - pad, hi + pad)
    };
    let view = (range(&xs), range(&ys));
    let caption = format!(
        "perspective (azimuth {:.0}°, elevation {:.0}°)",
        cam.azimuth.to_degrees(),
        cam.elevation.to_degrees()
    );
    let any_hidden = hidden.iter().any(|&h| h);
    (
        Perspective {
            caption,
            under,
            faces,
            path: path_strokes,
            marks,
            labels,
            view,
        },
        any_hidden,
    )
}
