//! Legends of the panels: the symbol of each kind of entry (line, filled area, shading,
//! marker, arrow) as a plotters element, the size of a legend box, a legend drawn as a
//! column beside a chart, optionally under a colour key, and a legend drawn as a strip of
//! rows over a chart (its entries measured with the figures' font, so none is cut or
//! overlaps another).
//!
//! What it is not: it does not decide what is in a legend or where a corner legend goes
//! (`panel` does); it knows nothing of runs.

use plotters::coord::Shift;
use plotters::element::{Drawable, PointCollection};
use plotters::prelude::*;
use plotters_backend::{BackendCoord, DrawingErrorKind};

use super::style::{FONT, LEGEND_PX, MARGIN_TOP, TICK_PX};
use crate::render::{text_size, Pe};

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

/// Offset (px) of a strip entry's label from its symbol's left end.
const STRIP_LABEL_DX: f64 = 28.0;

/// Gap (px) between neighbouring entries of a strip.
const STRIP_GAP: f64 = 22.0;

/// Height (px) of one row of a strip.
const STRIP_ROW_PX: f64 = LEGEND_PX as f64 + 8.0;

/// Space (px) over a strip's first row.
const STRIP_TOP_PX: f64 = 6.0;

/// Width (px) of a strip entry: its symbol, the gap, its label as drawn.
pub(super) fn strip_entry_width(label: &str) -> f64 {
    STRIP_LABEL_DX + text_size(label, LEGEND_PX).0
}

/// Where each entry of a strip goes (px: left end, top, relative to the strip's left end
/// and top) when entries `widths` px wide are laid out left to right, [`STRIP_GAP`] apart,
/// in rows no wider than `width`, each row centred: an entry that would pass the row's end
/// starts the next row (alone, when it is wider than a row).
pub(super) fn strip_layout(widths: &[f64], width: f64) -> Vec<(f64, f64)> {
    let (mut x, mut row) = (0.0, 0usize);
    let mut placed: Vec<(f64, usize)> = Vec::with_capacity(widths.len());
    let mut row_ends: Vec<f64> = vec![0.0];
    for &w in widths {
        if x > 0.0 && x + w > width {
            x = 0.0;
            row += 1;
            row_ends.push(0.0);
        }
        placed.push((x, row));
        row_ends[row] = x + w;
        x += w + STRIP_GAP;
    }
    placed
        .into_iter()
        .map(|(x, row)| {
            let shift = ((width - row_ends[row]) / 2.0).max(0.0);
            (x + shift, STRIP_TOP_PX + row as f64 * STRIP_ROW_PX)
        })
        .collect()
}

/// Height (px) of the strip of `entries` in rows no wider than `width` px.
pub(super) fn strip_height(entries: &[(String, Symbol)], width: f64) -> u32 {
    let widths: Vec<f64> = entries.iter().map(|(l, _)| strip_entry_width(l)).collect();
    match strip_layout(&widths, width).last() {
        Some(&(_, top)) => (top + STRIP_ROW_PX).ceil() as u32,
        None => 0,
    }
}

/// Draws `entries` as a strip on `area`, its rows centred between `left` px from the area's
/// left end and `right` px short of its right end.
pub(super) fn draw_strip<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[(String, Symbol)],
    (left, right): (u32, u32),
) -> Result<(), String> {
    let (w, _) = area.dim_in_pixel();
    let width = w.saturating_sub(left + right) as f64;
    let widths: Vec<f64> = entries.iter().map(|(l, _)| strip_entry_width(l)).collect();
    let font = (FONT, LEGEND_PX).into_font().color(&BLACK);
    for ((label, s), (x, y)) in entries.iter().zip(strip_layout(&widths, width)) {
        let (x, y) = ((left as f64 + x).round() as i32, y.round() as i32);
        area.draw(&Glyph::legend(*s, (x, y + LEGEND_PX as i32 / 2)))
            .pe()?;
        area.draw(&Text::new(
            label.clone(),
            (x + STRIP_LABEL_DX as i32, y),
            font.clone(),
        ))
        .pe()?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strip_rows_wrap_before_the_end_and_entries_do_not_overlap() {
        let widths = [200.0, 250.0, 300.0, 120.0, 900.0, 50.0];
        let at = strip_layout(&widths, 600.0);
        // 200 + 22 + 250 = 472 fits; + 22 + 300 does not: a new row; 300 + 22 + 120 fits;
        // 900 is wider than a row: alone; then 50. Each row centred in the 600 px.
        let rows: Vec<f64> = at.iter().map(|p| p.1).collect();
        assert_eq!(at[0].0, 64.0);
        assert_eq!(at[1].0, 64.0 + 222.0);
        assert_eq!(at[2].0, 79.0);
        assert_eq!(at[3].0, 79.0 + 322.0);
        assert_eq!(at[4].0, 0.0);
        assert_eq!(at[5].0, 275.0);
        assert!(rows[0] == rows[1] && rows[1] < rows[2] && rows[2] == rows[3]);
        assert!(rows[3] < rows[4] && rows[4] < rows[5]);
        for (i, (a, wa)) in at.iter().zip(widths).enumerate() {
            if wa <= 600.0 {
                assert!(a.0 + wa <= 600.0, "entry {i} passes the end");
            }
            for (b, wb) in at.iter().zip(widths).skip(i + 1) {
                assert!(a.1 != b.1 || a.0 + wa <= b.0 || b.0 + wb <= a.0);
            }
        }
        let entries = vec![("x".to_string(), Symbol::Shade(RGBColor(0, 0, 0)))];
        assert_eq!(
            strip_height(&entries, 600.0),
            (STRIP_TOP_PX + STRIP_ROW_PX).ceil() as u32
        );
        assert_eq!(strip_height(&[], 600.0), 0);
    }
}
