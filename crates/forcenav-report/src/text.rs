//! A backend wrapper that fixes two rendering faults of plotters 0.3.7 in PNGs: text and
//! thick lines.
//!
//! plotters 0.3.7's `ab_glyph` text path places every glyph's bounding box at the pen
//! position, dropping its left side bearing, so PNG text looks unevenly spaced ("cl" reads
//! as "d"). [`TextFix`] wraps a backend: it measures text with the embedded font's advances
//! and kerning and, for bitmaps, rasterises glyphs at their true positions (anti-aliased,
//! rotations included); an SVG backend keeps writing `<text>` but is measured the same way,
//! so that both files of a figure have the same layout.
//!
//! Thick polylines are drawn segment by segment with round joins in bitmaps: plotters
//! outlines a whole polyline with mitred joins that spike far out at sharp reversals (a
//! noisy force signal) and at repeated points.
//!
//! What it is not: a general text layout engine; it only corrects plotters' placement and
//! thick-line joins for the embedded font.

use ab_glyph::{point, Font, FontRef, PxScale, ScaleFont};
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
};

/// A backend whose text is laid out (and, when `raster`, drawn) with `font`.
pub(crate) struct TextFix<B> {
    inner: B,
    font: FontRef<'static>,
    raster: bool,
}

impl<B: DrawingBackend> TextFix<B> {
    /// Wraps `inner`; `raster` draws text as pixels (bitmaps), otherwise the inner backend
    /// draws it (SVG).
    pub(crate) fn new(inner: B, font: FontRef<'static>, raster: bool) -> Self {
        TextFix {
            inner,
            font,
            raster,
        }
    }

    /// The glyph scale for a plotters font size (see [`scale_of`]).
    fn scale(&self, size: f64) -> PxScale {
        scale_of(&self.font, size)
    }

    /// Width and height (pixels) of `text` at `size` (see [`measure`]).
    fn measure(&self, text: &str, size: f64) -> (f32, f32) {
        measure(&self.font, text, size)
    }
}

/// The glyph scale of `font` for a plotters font size: plotters' SVG backend writes
/// `font-size = size / 1.24` (the em), so the em is that here too and both files match.
fn scale_of(font: &FontRef<'static>, size: f64) -> PxScale {
    let em = size / 1.24;
    let upem = font.units_per_em().unwrap_or(2048.0) as f64;
    PxScale::from((em * font.height_unscaled() as f64 / upem) as f32)
}

/// Width and height (pixels) of `text` in `font` at the plotters font size `size`:
/// advances plus kerning, ascent − descent. What [`TextFix`] lays text out with, in PNGs
/// and SVGs alike, so a figure can measure its labels before it places them.
pub(crate) fn measure(font: &FontRef<'static>, text: &str, size: f64) -> (f32, f32) {
    let f = font.as_scaled(scale_of(font, size));
    let mut w = 0.0;
    let mut prev = None;
    for c in text.chars() {
        let id = f.glyph_id(c);
        if let Some(p) = prev {
            w += f.kern(p, id);
        }
        w += f.h_advance(id);
        prev = Some(id);
    }
    (w, f.ascent() - f.descent())
}

impl<B: DrawingBackend> DrawingBackend for TextFix<B> {
    type ErrorType = B::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.present()
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_pixel(point, color)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let w = style.stroke_width();
        if !self.raster || w <= 1 {
            return self.inner.draw_path(path, style);
        }
        // Thick polylines segment by segment with round joins: plotters' mitred outline of a
        // whole polyline spikes at sharp reversals and at repeated points.
        let mut pts: Vec<BackendCoord> = path.into_iter().collect();
        pts.dedup();
        if pts.len() == 1 {
            return self.inner.draw_circle(pts[0], w / 2, style, true);
        }
        for (k, seg) in pts.windows(2).enumerate() {
            self.inner.draw_path(seg.iter().copied(), style)?;
            if k > 0 {
                self.inner.draw_circle(seg[0], w / 2, style, true)?;
            }
        }
        Ok(())
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_circle(center, radius, style, fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.fill_polygon(vert, style)
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.blit_bitmap(pos, size, src)
    }

    fn estimate_text_size<TStyle: BackendTextStyle>(
        &self,
        text: &str,
        style: &TStyle,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        let (w, h) = self.measure(text, style.size());
        Ok((w.ceil() as u32, h.ceil() as u32))
    }

    fn draw_text<TStyle: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &TStyle,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        if !self.raster {
            return self.inner.draw_text(text, style, pos);
        }
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        let size = style.size();
        let (width, height) = self.measure(text, size);
        let anchor = style.anchor();
        let dx = match anchor.h_pos {
            HPos::Left => 0.0,
            HPos::Right => -width,
            HPos::Center => -width / 2.0,
        };
        let dy = match anchor.v_pos {
            VPos::Top => 0.0,
            VPos::Center => -height / 2.0,
            VPos::Bottom => -height,
        };
        let trans = style.transform();
        let (w, h) = self.inner.get_size();
        let font = self.font.clone();
        let f = font.as_scaled(self.scale(size));
        let baseline = f.ascent();
        let mut pen = 0.0f32;
        let mut prev = None;
        let mut pixels: Vec<(i32, i32, f32)> = Vec::new();
        for c in text.chars() {
            let id = f.glyph_id(c);
            if let Some(p) = prev {
                pen += f.kern(p, id);
            }
            prev = Some(id);
            let glyph = id.with_scale_and_position(f.scale(), point(pen + dx, baseline + dy));
            pen += f.h_advance(id);
            if let Some(outline) = f.outline_glyph(glyph) {
                let b = outline.px_bounds();
                let (x0, y0) = (b.min.x as i32, b.min.y as i32);
                outline.draw(|x, y, cov| {
                    if cov > 0.0 {
                        pixels.push((x0 + x as i32, y0 + y as i32, cov.min(1.0)));
                    }
                });
            }
        }
        for (x, y, cov) in pixels {
            let (x, y) = trans.transform(x, y);
            let (x, y) = (pos.0 + x, pos.1 + y);
            if x >= 0 && y >= 0 && (x as u32) < w && (y as u32) < h {
                self.inner.draw_pixel(
                    (x, y),
                    BackendColor {
                        alpha: color.alpha * cov as f64,
                        rgb: color.rgb,
                    },
                )?;
            }
        }
        Ok(())
    }
}
