//! Two kinds of axis beside `axis`'s numeric ones: a categorical x axis (one tick per
//! category, labelled under the axis with the category's name, wrapped to the category's
//! width; no numbers) and the zero row of a log y axis (0 has no place on a log scale, so it
//! gets a row of its own below the lowest decade, labelled "0" and cut off from the decades by
//! a broken-axis mark: a zero is drawn as zero, not as some small number).
//!
//! Text is measured with the font the figures are drawn with ([`crate::render::text_size`]),
//! so the label boxes computed here are the ones drawn, in the PNG and the SVG alike.
//!
//! What it is not: the panel that uses them (`panel`), numeric ticks and labels (`axis`).

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axis::{tick_formatter, ticks, to_axis};
use super::layers::Chart;
use super::style::{FONT, TICK_PX};
use crate::render::{text_size, Pe};

/// Gap (px) kept between the labels of neighbouring categories.
pub(super) const CATEGORY_GAP: f64 = 10.0;

/// Length (px) of a category's tick mark under the axis; its label starts twice as far down,
/// as plotters places numeric labels.
pub(super) const CATEGORY_TICK: i32 = 5;

/// Space (px) between two lines of one category label.
const LINE_GAP: f64 = 2.0;

/// Share of the plot's height a log axis gives its zero row.
pub(super) const ZERO_ROW_SHARE: f64 = 0.14;

/// Fill of the zero row, under the grid.
const ZERO_ROW_FILL: RGBColor = RGBColor(246, 246, 246);

/// A text's box (px): left, top, right, bottom.
pub(super) type TextBox = [f64; 4];

/// The x of category `k` (from 0) on a categorical axis.
pub(super) fn category_x(k: usize) -> f64 {
    k as f64 + 1.0
}

/// The x range of a categorical axis of `n` categories: half a category either side.
pub(super) fn category_range(n: usize) -> (f64, f64) {
    (0.5, n as f64 + 0.5)
}

/// The x of the light grid lines between neighbouring categories.
pub(super) fn category_separators(n: usize) -> Vec<f64> {
    (1..n).map(|k| k as f64 + 0.5).collect()
}

/// `label` as lines no wider than `max_w` px at the plotters font size `size`: broken at
/// spaces, and a word still too wide after its hyphens; a piece that fits nowhere stays whole
/// on its own line.
pub(super) fn wrap(label: &str, max_w: f64, size: u32) -> Vec<String> {
    let fits = |s: &str| text_size(s, size).0 <= max_w;
    let mut pieces: Vec<String> = Vec::new();
    for word in label.split_whitespace() {
        if fits(word) {
            pieces.push(word.to_string());
            continue;
        }
        let mut part = String::new();
        for c in word.chars() {
            part.push(c);
            if c == '-' {
                pieces.push(std::mem::take(&mut part));
            }
        }
        if !part.is_empty() {
            pieces.push(part);
        }
    }
    // Join pieces greedily: a hyphen's piece joins the next without a space.
    let mut lines: Vec<String> = Vec::new();
    for piece in pieces {
        match lines.last_mut() {
            Some(last) => {
                let sep = if last.ends_with('-') { "" } else { " " };
                let joined = format!("{last}{sep}{piece}");
                if fits(&joined) {
                    *last = joined;
                } else {
                    lines.push(piece);
                }
            }
            None => lines.push(piece),
        }
    }
    lines
}

/// Height (px) of one line of a category label.
fn line_height() -> f64 {
    text_size("Ag", TICK_PX).1 + LINE_GAP
}

/// One line of a category label: its text, where it is anchored (centre, top; px) and its box.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct LabelLine {
    /// The category (from 0).
    pub(super) category: usize,
    /// The text.
    pub(super) text: String,
    /// Anchor (px): horizontal centre and top.
    pub(super) at: (f64, f64),
    /// Its box (px).
    pub(super) bbox: TextBox,
}

/// The label lines of `names` on a categorical axis from pixel `x0` to `x1` whose line lies at
/// pixel row `bottom`: each name wrapped to its category's width less [`CATEGORY_GAP`],
/// centred under the category, its first line `2 ×` [`CATEGORY_TICK`] below the axis.
pub(super) fn layout_categories(
    names: &[String],
    (x0, x1): (f64, f64),
    bottom: f64,
) -> Vec<LabelLine> {
    let n = names.len().max(1);
    let cat_w = (x1 - x0) / n as f64;
    let lh = line_height();
    let mut out = Vec::new();
    for (k, name) in names.iter().enumerate() {
        let cx = x0 + cat_w * (k as f64 + 0.5);
        for (i, text) in wrap(name, cat_w - CATEGORY_GAP, TICK_PX)
            .into_iter()
            .enumerate()
        {
            let top = bottom + 2.0 * CATEGORY_TICK as f64 + i as f64 * lh;
            let (w, h) = text_size(&text, TICK_PX);
            out.push(LabelLine {
                category: k,
                at: (cx, top),
                bbox: [cx - w / 2.0, top, cx + w / 2.0, top + h],
                text,
            });
        }
    }
    out
}

/// Height (px) the labels of `names` need under a categorical axis `plot_w` px wide: the
/// tallest wrapped label below the tick marks, and a few px of margin.
pub(super) fn category_label_height(names: &[String], plot_w: f64) -> u32 {
    let lines = layout_categories(names, (0.0, plot_w), 0.0);
    let bottom = lines.iter().map(|l| l.bbox[3]).fold(0.0, f64::max);
    (bottom + 6.0).ceil() as u32
}

/// The pixel (relative to `area`) of the data point `q` (axis units) of `chart`.
fn px_in<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    chart: &Chart<'_, DB>,
    q: (f64, f64),
) -> (i32, i32) {
    let (bx, by) = area.get_base_pixel();
    let (x, y) = chart.backend_coord(&q);
    (x - bx, y - by)
}

/// Draws the tick marks and the labels of the categorical axis `names` under `chart`, whose y
/// range starts at `y0` (axis units), on `area` (the chart's whole area).
pub(super) fn draw_categories<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    chart: &Chart<'_, DB>,
    names: &[String],
    y0: f64,
) -> Result<(), String> {
    let (l, bottom) = px_in(area, chart, (category_range(names.len()).0, y0));
    let (r, _) = px_in(area, chart, (category_range(names.len()).1, y0));
    for k in 0..names.len() {
        let (x, y) = px_in(area, chart, (category_x(k), y0));
        area.draw(&PathElement::new(
            vec![(x, y), (x, y + CATEGORY_TICK)],
            BLACK.stroke_width(1),
        ))
        .pe()?;
    }
    let style = TextStyle::from((FONT, TICK_PX).into_font())
        .color(&BLACK)
        .pos(Pos::new(HPos::Center, VPos::Top));
    for line in layout_categories(names, (l as f64, r as f64), bottom as f64) {
        let at = (line.at.0.round() as i32, line.at.1.round() as i32);
        area.draw(&Text::new(line.text, at, style.clone())).pe()?;
    }
    Ok(())
}

/// The zero row of a log y axis, in axis units (log10): the decades run from `edge` up, the
/// row from `lo` to `edge`, and a zero is drawn at `at`, the row's middle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct ZeroRow {
    /// Lower end of the axis: the row's bottom.
    pub(super) lo: f64,
    /// Where a zero is drawn and labelled "0".
    pub(super) at: f64,
    /// The row's top: the lower end of the decades, where the axis is broken.
    pub(super) edge: f64,
}

impl ZeroRow {
    /// The row under decades spanning `decades` (axis units), [`ZERO_ROW_SHARE`] of the
    /// axis's height.
    pub(super) fn below(decades: (f64, f64)) -> ZeroRow {
        let band = ZERO_ROW_SHARE * (decades.1 - decades.0) / (1.0 - ZERO_ROW_SHARE);
        ZeroRow {
            lo: decades.0 - band,
            at: decades.0 - 0.5 * band,
            edge: decades.0,
        }
    }

    /// The value `v` in axis units: 0 at [`ZeroRow::at`], a positive value at its log10, a
    /// negative one nowhere (NaN).
    pub(super) fn map(&self, v: f64) -> f64 {
        if v == 0.0 {
            self.at
        } else {
            to_axis(v, true)
        }
    }

    /// Bold and light ticks of an axis with this row whose top is `hi` (axis units): the zero
    /// first, then the decades' ticks (at most `n − 1`), which stay above the break.
    pub(super) fn ticks(&self, hi: f64, n: usize) -> (Vec<f64>, Vec<f64>) {
        let (bold, light) = ticks((self.edge, hi), n.saturating_sub(1).max(1), true);
        let mut all = vec![self.at];
        all.extend(bold.into_iter().filter(|&t| t >= self.edge));
        (all, light)
    }

    /// The labels of the ticks `bold` from [`ZeroRow::ticks`]: "0" at the row, the decades'
    /// labels above it.
    pub(super) fn formatter(&self, bold: &[f64]) -> impl Fn(&f64) -> String {
        let log_label = tick_formatter(bold.get(1..).unwrap_or(&[]), true);
        let at = self.at;
        move |v: &f64| {
            if (v - at).abs() < 1e-9 {
                "0".to_string()
            } else {
                log_label(v)
            }
        }
    }

    /// Fills the row (under the grid) across the x range `xr` of `chart`.
    pub(super) fn fill<DB: DrawingBackend>(
        &self,
        chart: &mut Chart<'_, DB>,
        xr: (f64, f64),
    ) -> Result<(), String> {
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(xr.0, self.lo), (xr.1, self.edge)],
                ZERO_ROW_FILL.filled(),
            )))
            .pe()?;
        Ok(())
    }

    /// Draws the broken-axis mark, two short slanted strokes across the y axis at the row's
    /// top, on `area` (the chart's whole area), whose x range starts at `x0` (axis units).
    pub(super) fn draw_break<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        chart: &Chart<'_, DB>,
        x0: f64,
    ) -> Result<(), String> {
        let (x, y) = px_in(area, chart, (x0, self.edge));
        area.draw(&Rectangle::new(
            [(x - 7, y - 3), (x + 7, y + 3)],
            WHITE.filled(),
        ))
        .pe()?;
        for dy in [-3, 3] {
            area.draw(&PathElement::new(
                vec![(x - 7, y + dy + 3), (x + 7, y + dy - 3)],
                BLACK.stroke_width(1),
            ))
            .pe()?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_breaks_at_spaces_then_hyphens_only_when_too_wide() {
        let wide = text_size("potential-field (oracle)", TICK_PX).0;
        assert_eq!(
            wrap("potential-field (oracle)", wide + 1.0, TICK_PX),
            ["potential-field (oracle)"]
        );
        let word = text_size("potential-field", TICK_PX).0;
        assert_eq!(
            wrap("potential-field (oracle)", word + 1.0, TICK_PX),
            ["potential-field", "(oracle)"]
        );
        assert_eq!(
            wrap("potential-field", word - 1.0, TICK_PX),
            ["potential-", "field"]
        );
        // Nothing fits: every piece on its own line, none lost.
        assert_eq!(wrap("ab cd", 1.0, TICK_PX), ["ab", "cd"]);
        for lines in [
            wrap("paper-literal", 60.0, TICK_PX),
            wrap("a b c d e f", 30.0, TICK_PX),
        ] {
            for l in &lines {
                assert!(text_size(l, TICK_PX).0 <= 60.0 || !l.contains(' '), "{l}");
            }
        }
    }

    #[test]
    fn category_labels_are_centred_and_do_not_overlap() {
        let names: Vec<String> = ["paper-literal", "paper-robust", "default", "bug2"]
            .iter()
            .chain(&["potential-field (oracle)"])
            .map(|s| s.to_string())
            .collect();
        let lines = layout_categories(&names, (100.0, 780.0), 400.0);
        let cat_w = 680.0 / 5.0;
        for l in &lines {
            let cx = 100.0 + cat_w * (l.category as f64 + 0.5);
            assert!((l.at.0 - cx).abs() < 1e-9);
            assert!(
                l.bbox[0] >= cx - cat_w / 2.0 && l.bbox[2] <= cx + cat_w / 2.0,
                "{l:?}"
            );
            assert!(l.bbox[1] >= 400.0 + 2.0 * CATEGORY_TICK as f64);
        }
        for (i, a) in lines.iter().enumerate() {
            for b in &lines[i + 1..] {
                let apart = a.bbox[2] <= b.bbox[0]
                    || b.bbox[2] <= a.bbox[0]
                    || a.bbox[3] <= b.bbox[1]
                    || b.bbox[3] <= a.bbox[1];
                assert!(apart, "{a:?} overlaps {b:?}");
            }
        }
        // The oracle's name is two lines; the others one.
        assert_eq!(lines.iter().filter(|l| l.category == 4).count(), 2);
        assert_eq!(lines.len(), 6);
        assert!(category_label_height(&names, 680.0) as f64 > 2.0 * line_height());
    }

    #[test]
    fn zero_row_sits_below_the_decades() {
        let z = ZeroRow::below((-1.0, 2.0));
        assert!(z.lo < z.at && z.at < z.edge && z.edge == -1.0);
        let share = (z.edge - z.lo) / (2.0 - z.lo);
        assert!((share - ZERO_ROW_SHARE).abs() < 1e-12);
        assert_eq!(z.map(0.0), z.at);
        assert_eq!(z.map(10.0), 1.0);
        assert!(z.map(-1.0).is_nan());
        // 1e-3 is three decades down, not the zero row (the figure drew zeros there before).
        assert!(z.map(1e-3) < z.lo);
        let (bold, _) = z.ticks(2.0, 5);
        assert_eq!(bold[0], z.at);
        assert!(bold[1..].iter().all(|&t| t >= z.edge));
        let label = z.formatter(&bold);
        assert_eq!(label(&z.at), "0");
        assert_eq!(label(&1.0), "10");
    }
}
