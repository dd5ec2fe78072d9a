//! Legends of the panels: the symbol of each kind of entry (line, filled area, shading,
//! marker, arrow) as a plotters element, the size of a legend box, and a legend drawn as a
//! column beside a chart, optionally under a colour key.
//!
//! What it is not: it does not decide what is in a legend or where a corner legend goes
//! (`panel` does); it knows nothing of runs.

use plotters::coord::Shift;
use plotters::element::{Drawable, PointCollection};
use plotters::prelude::*;
use plotters_backend::{BackendCoord, DrawingErrorKind};

use super::style::{FONT, LEGEND_PX, MARGIN_TOP, TICK_PX};
use crate::render::Pe;

/// How a set of points is marked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum MarkerKind {
    /// Filled triangle.
    Triangle,
    /// Open circle, thick.
    Ring,
    /// Filled circle.
    Dot,
    /// Cross in a circle (a target).
    Target,
    /// A thick × (a saddle).
    Cross,
}

/// What a legend entry shows left of its label.
#[derive(Clone, Copy, Debug)]
pub(super) enum Symbol {
    /// A line segment, solid or dashed.
    Line {
        /// Colour.
        color: RGBColor,
        /// Stroke width (px).
        width: u32,
        /// Dashed.
        dashed: bool,
    },
    /// A filled box with an edge (polygons).
    Swatch {
        /// Fill.
        fill: RGBColor,
        /// Edge.
        edge: RGBColor,
    },
    /// A filled box without edge (contact shading).
    Shade(RGBColor),
    /// One marker.
    Marker {
        /// Its shape.
        kind: MarkerKind,
        /// Colour.
        color: RGBColor,
        /// Size (px).
        size: u32,
    },
    /// A short arrow pointing right (a direction field).
    Arrow(RGBColor),
}

/// Width of a legend symbol (px): symbols span `x .. x + SYMBOL_W` from their anchor.
const SYMBOL_W: i32 = 20;

/// A [`Symbol`] as a plotters element at one point, in any coordinate: a marker centred on
/// the point, other symbols with their left end there.
#[derive(Clone, Copy, Debug)]
pub(super) struct Glyph<C> {
    /// What is drawn.
    pub(super) symbol: Symbol,
    /// Where.
    pub(super) at: C,
}

impl Glyph<BackendCoord> {
    /// The legend symbol whose slot starts at `(x, y)` (left end, vertical middle): markers
    /// are centred in the slot.
    pub(super) fn legend(symbol: Symbol, (x, y): BackendCoord) -> Self {
        let at = match symbol {
            Symbol::Marker { .. } => (x + SYMBOL_W / 2, y),
            _ => (x, y),
        };
        Glyph { symbol, at }
    }
}

impl<'a, C> PointCollection<'a, C> for &'a Glyph<C> {
    type Point = &'a C;
    type IntoIter = std::iter::Once<&'a C>;
    fn point_iter(self) -> Self::IntoIter {
        std::iter::once(&self.at)
    }
}

impl<C, DB: DrawingBackend> Drawable<DB> for Glyph<C> {
    fn draw<I: Iterator<Item = BackendCoord>>(
        &self,
        mut pos: I,
        backend: &mut DB,
        ps: (u32, u32),
    ) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
        let Some(p) = pos.next() else {
            return Ok(());
        };
        let at = std::iter::once(p);
        let (o, w) = ((0, 0), SYMBOL_W);
        let empty = EmptyElement::<BackendCoord, DB>::at;
        match self.symbol {
            Symbol::Line {
                color: c,
                width,
                dashed: true,
            } => (empty(o)
                + PathElement::new(vec![(0, 0), (7, 0)], c.stroke_width(width))
                + PathElement::new(vec![(12, 0), (w, 0)], c.stroke_width(width)))
            .draw(at, backend, ps),
            Symbol::Line {
                color: c, width, ..
            } => (empty(o)
                + PathElement::new(vec![(0, 0), (w, 0)], c.stroke_width(width))
                + PathElement::new(vec![(0, 0), (0, 0)], c.stroke_width(width)))
            .draw(at, backend, ps),
            Symbol::Swatch { fill, edge } => (empty(o)
                + Rectangle::new([(0, -6), (w, 6)], fill.filled())
                + Rectangle::new([(0, -6), (w, 6)], edge.stroke_width(1)))
            .draw(at, backend, ps),
            Symbol::Shade(c) => {
                (empty(o) + Rectangle::new([(0, -6), (w, 6)], c.filled())).draw(at, backend, ps)
            }
            Symbol::Arrow(c) => (empty(o)
                + PathElement::new(vec![(0, 0), (w, 0)], c.stroke_width(1))
                + PathElement::new(vec![(w - 5, -4), (w, 0), (w - 5, 4)], c.stroke_width(1)))
            .draw(at, backend, ps),
            Symbol::Marker {
                kind,
                color: c,
                size,
            } => {
                let s = size as i32;
                match kind {
                    MarkerKind::Triangle => {
                        TriangleMarker::new(o, s + 1, c.filled()).draw(at, backend, ps)
                    }
                    MarkerKind::Ring => Circle::new(o, s, c.stroke_width(2)).draw(at, backend, ps),
                    MarkerKind::Dot => Circle::new(o, s, c.filled()).draw(at, backend, ps),
                    MarkerKind::Target => (empty(o)
                        + Circle::new((0, 0), s, c.stroke_width(2))
                        + PathElement::new(vec![(-s - 3, 0), (s + 3, 0)], c.stroke_width(2))
                        + PathElement::new(vec![(0, -s - 3), (0, s + 3)], c.stroke_width(2)))
                    .draw(at, backend, ps),
                    MarkerKind::Cross => (empty(o)
                        + PathElement::new(vec![(-s, -s), (s, s)], c.stroke_width(3))
                        + PathElement::new(vec![(-s, s), (s, -s)], c.stroke_width(3)))
                    .draw(at, backend, ps),
                }
            }
        }
    }
}

/// Estimated size (px) of a corner legend with `n` entries whose longest label has
/// `longest` characters.
pub(super) fn box_size(n: usize, longest: usize) -> (f64, f64) {
    let em = LEGEND_PX as f64 / 1.24;
    (
        44.0 + 0.62 * em * longest as f64,
        10.0 + 1.45 * LEGEND_PX as f64 * n as f64,
    )
}

/// A colour key: boxes in the colours of value bands, their edges labelled.
#[derive(Clone, Debug)]
pub(super) struct ColorKey {
    /// Heading over the boxes.
    pub(super) title: String,
    /// Colour of each band, lowest first.
    pub(super) colors: Vec<RGBColor>,
    /// Labels of the band edges, lowest first (one more than the colours).
    pub(super) edges: Vec<String>,
}

/// Draws a legend as a column at the top of `area`: the colour key, if any (highest band
/// on top, the boxes sharing half the column's height), then one row per entry.
pub(super) fn draw_column<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    key: Option<&ColorKey>,
    entries: &[(String, Symbol)],
) -> Result<(), String> {
    let (_, h) = area.dim_in_pixel();
    let font = (FONT, TICK_PX).into_font().color(&BLACK);
    let x0 = 8;
    let mut y = MARGIN_TOP as i32 + 4;
    if let Some(key) = key {
        area.draw(&Text::new(
            key.title.clone(),
            (x0, y),
            (FONT, LEGEND_PX).into_font().color(&BLACK),
        ))
        .pe()?;
        y += LEGEND_PX as i32 + 8;
        let nb = key.colors.len().max(1);
        let box_h = ((h as i32 / 2 - y) / nb as i32).clamp(12, 24);
        let label = |k: usize| key.edges.get(k).cloned().unwrap_or_default();
        for (b, c) in key.colors.iter().enumerate().rev() {
            let cell = [(x0, y), (x0 + 26, y + box_h)];
            area.draw(&Rectangle::new(cell, c.filled())).pe()?;
            area.draw(&Rectangle::new(
                cell,
                RGBColor(120, 120, 120).stroke_width(1),
            ))
            .pe()?;
            area.draw(&Text::new(
                label(b + 1),
                (x0 + 34, y - TICK_PX as i32 / 2),
                font.clone(),
            ))
            .pe()?;
            y += box_h;
        }
        area.draw(&Text::new(
            label(0),
            (x0 + 34, y - TICK_PX as i32 / 2),
            font.clone(),
        ))
        .pe()?;
        y += 2 * LEGEND_PX as i32;
    }
    for (label, s) in entries {
        area.draw(&Glyph::legend(*s, (x0 + 3, y + LEGEND_PX as i32 / 2)))
            .pe()?;
        area.draw(&Text::new(label.clone(), (x0 + 34, y), font.clone()))
            .pe()?;
        y += LEGEND_PX as i32 + 8;
    }
    Ok(())
}
