//! The perspective panel of the figure of a run in space: the obstacles' surfaces as quads
//! facing the camera, shaded and painted far to near (painter's algorithm), a floor grid
//! under the scene, the path coloured by mode (dashed and pale where an obstacle hides it
//! from the eye), the hit and exit points, start and goal, and an axis triad.
//!
//! What it is not: the orthographic panels (`space`, through `panel`); the camera and the
//! meshes are [`crate::space`]'s.

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use forcenav_control::math::{vec3, Vec3};

use super::layers::thin_to_pixels;
use super::legend::{Glyph, Symbol};
use super::style::{mix_rgb, CAPTION_PX, FONT, LEGEND_PX};
use crate::render::{nice_step, Pe};
use crate::space::camera::Camera;
use crate::space::Solid;

/// Grey of a face turned away from the light, and of one facing it.
const FACE_DARK: RGBColor = RGBColor(112, 112, 112);
const FACE_LIGHT: RGBColor = RGBColor(228, 228, 228);
/// Floor grid lines.
const FLOOR: RGBColor = RGBColor(215, 215, 215);
/// The axis triad and its labels.
const TRIAD: RGBColor = RGBColor(90, 90, 90);
/// Grey of the panel's caption (as the other panels').
const CAPTION_GREY: RGBColor = RGBColor(60, 60, 60);
/// Share of white mixed into the colour of a hidden stretch of path.
pub(super) const HIDDEN_PALE: f64 = 0.55;
/// Margin round the drawing (px).
const MARGIN: u32 = 12;

/// A polyline of the view in image coordinates, with its style.
#[derive(Clone, Debug)]
pub(super) struct Stroke {
    /// The points (image plane).
    pub(super) pts: Vec<(f64, f64)>,
    /// Colour.
    pub(super) color: RGBColor,
    /// Width (px).
    pub(super) width: u32,
    /// Dashed.
    pub(super) dashed: bool,
}

/// A polygon of the image with its fill colour.
pub(super) type Face = (Vec<(f64, f64)>, RGBColor);

/// A text label at an image point.
pub(super) type Label = (String, (f64, f64));

/// Everything the perspective panel draws, projected: back to front.
#[derive(Clone, Debug)]
pub(super) struct Perspective {
    /// Caption over the panel.
    pub(super) caption: String,
    /// Floor grid lines and the triad's axes (drawn first).
    pub(super) under: Vec<Stroke>,
    /// The faces facing the eye, far to near, with their shaded colour.
    pub(super) faces: Vec<Face>,
    /// The path pieces (over the faces).
    pub(super) path: Vec<Stroke>,
    /// Marked points (over everything): symbol and image point.
    pub(super) marks: Vec<(Symbol, (f64, f64))>,
    /// Text labels (the triad's axis names) at image points.
    pub(super) labels: Vec<Label>,
    /// The image region to show: x range and y range.
    pub(super) view: ((f64, f64), (f64, f64)),
}

/// The faces of `solids` that turn toward `cam`, projected and shaded, far to near.
pub(super) fn faces(cam: &Camera, solids: &[Solid], arc: impl Fn(&Solid) -> usize) -> Vec<Face> {
    let mut faces: Vec<(f64, Face)> = Vec::new();
    for s in solids {
        for q in s.mesh(arc(s)) {
            let c = (q.corners[0] + q.corners[1] + q.corners[2] + q.corners[3]) / 4.0;
            if !cam.faces(c, q.normal) {
                continue;
            }
            let pts: Option<Vec<(f64, f64)>> = q.corners.iter().map(|&p| cam.project(p)).collect();
            if let Some(pts) = pts {
                let color = mix_rgb(FACE_DARK, FACE_LIGHT, cam.shade(q.normal));
                faces.push((cam.depth(c), (pts, color)));
            }
        }
    }
    faces.sort_by(|a, b| b.0.total_cmp(&a.0));
    faces.into_iter().map(|(_, f)| f).collect()
}

/// The floor grid at height `z0` over `lo`–`hi` (x and y, padded) and the axis triad at its
/// near corner, projected by `cam`: strokes and the axis labels.
pub(super) fn floor(cam: &Camera, (lo, hi): (Vec3, Vec3), z0: f64) -> (Vec<Stroke>, Vec<Label>) {
    let span = (hi - lo).norm().max(1e-6);
    let pad = 0.08 * span;
    let (x0, x1, y0, y1) = (lo.x - pad, hi.x + pad, lo.y - pad, hi.y + pad);
    let step = nice_step((x1 - x0).max(y1 - y0), 8);
    let mut out = Vec::new();
    let line = |a: Vec3, b: Vec3| -> Option<Stroke> {
        Some(Stroke {
            pts: vec![cam.project(a)?, cam.project(b)?],
            color: FLOOR,
            width: 1,
            dashed: false,
        })
    };
    // The grid lines, then the floor's edges.
    let mut v = (x0 / step).ceil() * step;
    while v <= x1 {
        out.extend(line(vec3(v, y0, z0), vec3(v, y1, z0)));
        v += step;
    }
    let mut v = (y0 / step).ceil() * step;
    while v <= y1 {
        out.extend(line(vec3(x0, v, z0), vec3(x1, v, z0)));
        v += step;
    }
    let c = [(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)].map(|(x, y)| vec3(x, y, z0));
    for w in c.windows(2) {
        out.extend(line(w[0], w[1]));
    }
    // The triad at the floor's corner nearest the eye.
    let eye = cam.eye();
    let corner = [(x0, y0), (x1, y0), (x0, y1), (x1, y1)]
        .into_iter()
        .map(|(x, y)| vec3(x, y, z0))
        .min_by(|a, b| (a - eye).norm().total_cmp(&(b - eye).norm()))
        .unwrap_or(lo);
    let len = 0.12 * span;
    let mut labels = Vec::new();
    let into = |v: f64, a: f64, b: f64| if v <= (a + b) / 2.0 { 1.0 } else { -1.0 };
    let axes = [
        (vec3(into(corner.x, x0, x1), 0.0, 0.0), "x"),
        (vec3(0.0, into(corner.y, y0, y1), 0.0), "y"),
        (Vec3::z(), "z"),
    ];
    for (dir, name) in axes {
        // Each axis points into the grid (x and y) or up (z).
        let end = corner + dir * len;
        if let (Some(a), Some(b)) = (cam.project(corner), cam.project(end)) {
            out.push(Stroke {
                pts: vec![a, b],
                color: TRIAD,
                width: 2,
                dashed: false,
            });
            let sign = if dir.sum() > 0.0 { "+" } else { "−" };
            labels.push((format!("{sign}{name}"), b));
        }
    }
    (out, labels)
}

/// Draws `v` on `area`: the caption, then the floor, faces, path, marks and labels with
/// one scale for x and y.
pub(super) fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    v: &Perspective,
) -> Result<(), String> {
    let area = area
        .titled(
            &v.caption,
            (FONT, CAPTION_PX).into_font().color(&CAPTION_GREY),
        )
        .pe()?;
    let (w, h) = area.dim_in_pixel();
    let (pw, ph) = (
        (w.saturating_sub(2 * MARGIN)).max(10) as f64,
        (h.saturating_sub(2 * MARGIN)).max(10) as f64,
    );
    let ((x0, x1), (y0, y1)) = v.view;
    let s = ((x1 - x0) / pw).max((y1 - y0) / ph).max(1e-12);
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    let xr = (cx - s * pw / 2.0)..(cx + s * pw / 2.0);
    let yr = (cy - s * ph / 2.0)..(cy + s * ph / 2.0);
    let mut chart = ChartBuilder::on(&area)
        .margin(MARGIN)
        .build_cartesian_2d(xr, yr)
        .pe()?;
    for st in &v.under {
        stroke(&mut chart, st)?;
    }
    for (pts, c) in &v.faces {
        // The fill, then its own edge in the same colour: no seams between faces.
        chart
            .draw_series(std::iter::once(Polygon::new(pts.clone(), c.filled())))
            .pe()?;
        let mut ring = pts.clone();
        ring.extend(pts.first().copied());
        chart
            .draw_series(std::iter::once(PathElement::new(ring, c.stroke_width(1))))
            .pe()?;
    }
    for st in &v.path {
        stroke(&mut chart, st)?;
    }
    chart
        .draw_series(v.marks.iter().map(|&(symbol, at)| Glyph { symbol, at }))
        .pe()?;
    let font = (FONT, LEGEND_PX).into_font().color(&TRIAD);
    // Each label a little right of and above its point, clear of the axis it names.
    chart
        .draw_series(v.labels.iter().map(|(t, at)| {
            EmptyElement::at(*at) + Text::new(t.clone(), (5, -(LEGEND_PX as i32)), font.clone())
        }))
        .pe()?;
    Ok(())
}

/// One stroke, dashed or solid; non-finite points break it.
fn stroke<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    st: &Stroke,
) -> Result<(), String> {
    let style = st.color.stroke_width(st.width);
    for piece in st
        .pts
        .split(|p| !(p.0.is_finite() && p.1.is_finite()))
        .filter(|p| p.len() >= 2)
    {
        // Thinned to the pixels it changes (the path has thousands of points).
        let piece = thin_to_pixels(piece.to_vec(), |q| chart.backend_coord(q));
        if st.dashed {
            chart
                .draw_series(DashedLineSeries::new(piece, 6, 4, style))
                .pe()?;
        } else {
            chart.draw_series(LineSeries::new(piece, style)).pe()?;
        }
    }
    Ok(())
}

/// `c` as a hidden stretch of path shows it: mixed with white.
pub(super) fn pale(c: RGBColor) -> RGBColor {
    mix_rgb(c, RGBColor(255, 255, 255), HIDDEN_PALE)
}
