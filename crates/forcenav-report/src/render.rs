//! Drawing plumbing: the embedded font, one figure to SVG and PNG, decimation, clipping,
//! tick formatting and legend placement.
//!
//! What it is not: the layout of a chart (`figures::panel`) or any figure's content.

use std::fmt::Display;
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

use crate::text::TextFix;
use crate::ReportError;

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// Registers the embedded DejaVu Sans for every generic family plotters asks for.
pub(crate) fn ensure_font() -> Result<(), ReportError> {
    static DONE: OnceLock<bool> = OnceLock::new();
    let ok = *DONE.get_or_init(|| {
        ["sans-serif", "serif", "monospace"].iter().all(|family| {
            [FontStyle::Normal, FontStyle::Bold]
                .into_iter()
                .all(|style| plotters::style::register_font(family, style, FONT).is_ok())
        })
    });
    if ok {
        Ok(())
    } else {
        Err(ReportError::Plot {
            path: PathBuf::from("assets/DejaVuSans.ttf"),
            message: "the embedded font does not load".into(),
        })
    }
}

/// The embedded font, parsed once.
fn embedded_font() -> Result<ab_glyph::FontRef<'static>, ReportError> {
    ab_glyph::FontRef::try_from_slice(FONT).map_err(|e| ReportError::Plot {
        path: PathBuf::from("assets/DejaVuSans.ttf"),
        message: e.to_string(),
    })
}

/// Width and height (px) of `text` at the plotters font size `size`, as every figure lays it
/// out ([`crate::text::measure`] with the embedded font); (0, 0) if the font does not load
/// (then [`render`] fails anyway).
pub(crate) fn text_size(text: &str, size: u32) -> (f64, f64) {
    static PARSED: OnceLock<Option<ab_glyph::FontRef<'static>>> = OnceLock::new();
    match PARSED.get_or_init(|| embedded_font().ok()) {
        Some(f) => {
            let (w, h) = crate::text::measure(f, text, size as f64);
            (w as f64, h as f64)
        }
        None => (0.0, 0.0),
    }
}

/// A figure that can draw itself on any backend.
pub(crate) trait Figure {
    /// Draws on `root` (already filled white).
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

/// Converts a plotters error to a string.
pub(crate) trait Pe<T> {
    fn pe(self) -> Result<T, String>;
}

impl<T, E: Display> Pe<T> for Result<T, E> {
    fn pe(self) -> Result<T, String> {
        self.map_err(|e| e.to_string())
    }
}

/// Writes `fig` as `out/base.svg` and `out/base.png` of `size` pixels.
pub(crate) fn render(
    out: &Path,
    base: &str,
    size: (u32, u32),
    fig: &impl Figure,
) -> Result<Vec<PathBuf>, ReportError> {
    ensure_font()?;
    fs::create_dir_all(out).map_err(|source| ReportError::Io {
        path: out.to_path_buf(),
        source,
    })?;
    let svg = out.join(format!("{base}.svg"));
    let png = out.join(format!("{base}.png"));
    let plot_err = |path: &Path| {
        let path = path.to_path_buf();
        move |message: String| ReportError::Plot { path, message }
    };
    let font = embedded_font()?;
    {
        let root =
            TextFix::new(SVGBackend::new(&svg, size), font.clone(), false).into_drawing_area();
        root.fill(&WHITE).pe().map_err(plot_err(&svg))?;
        fig.draw(&root).map_err(plot_err(&svg))?;
        root.present().pe().map_err(plot_err(&svg))?;
    }
    {
        let root = TextFix::new(BitMapBackend::new(&png, size), font, true).into_drawing_area();
        root.fill(&WHITE).pe().map_err(plot_err(&png))?;
        fig.draw(&root).map_err(plot_err(&png))?;
        root.present().pe().map_err(plot_err(&png))?;
    }
    Ok(vec![svg, png])
}

/// Indices of rows to plot for a time series `ys` over `n` rows: the first and last rows,
/// every row in `keep` (mode switches), and per bucket of rows the ones holding the minimum
/// and the maximum of `ys` (so that impact spikes survive), about `max_points` in all.
pub(crate) fn decimate_minmax(ys: &[f64], keep: &[bool], max_points: usize) -> Vec<usize> {
    let n = ys.len();
    if n <= max_points {
        return (0..n).collect();
    }
    let buckets = (max_points / 2).max(1);
    let size = n.div_ceil(buckets);
    let mut idx = Vec::with_capacity(max_points + 16);
    idx.push(0);
    for b in (0..n).step_by(size) {
        let end = (b + size).min(n);
        let (mut lo, mut hi) = (None::<usize>, None::<usize>);
        for i in b..end {
            let y = ys[i];
            if !y.is_finite() {
                // Keep the gap visible: a non-finite value breaks the line.
                idx.push(i);
                continue;
            }
            if lo.is_none_or(|j| y < ys[j]) {
                lo = Some(i);
            }
            if hi.is_none_or(|j| y > ys[j]) {
                hi = Some(i);
            }
        }
        idx.extend(lo);
        idx.extend(hi);
    }
    idx.extend((0..n).filter(|&i| keep[i]));
    idx.push(n - 1);
    idx.sort_unstable();
    idx.dedup();
    idx
}

/// Indices of rows to plot for a path: every `n / max_points`-th row, the rows in `keep`
/// and the last row.
pub(crate) fn decimate_stride(n: usize, keep: &[bool], max_points: usize) -> Vec<usize> {
    if n <= max_points {
        return (0..n).collect();
    }
    let stride = n.div_ceil(max_points);
    let mut idx: Vec<usize> = (0..n)
        .filter(|&i| i.is_multiple_of(stride) || keep[i])
        .collect();
    if idx.last() != Some(&(n - 1)) {
        idx.push(n - 1);
    }
    idx
}

/// Clips the polyline `pts` to the box `[x0, x1] × [y0, y1]`, returning the visible pieces;
/// non-finite points break the line.
pub(crate) fn clip_polyline(
    pts: &[(f64, f64)],
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    let inside = |p: (f64, f64)| p.0 >= x0 && p.0 <= x1 && p.1 >= y0 && p.1 <= y1;
    let finite = |p: (f64, f64)| p.0.is_finite() && p.1.is_finite();
    if pts.len() == 1 && finite(pts[0]) && inside(pts[0]) {
        return vec![pts.to_vec()];
    }
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        if !finite(a) || !finite(b) {
            if cur.len() > 1 {
                out.push(std::mem::take(&mut cur));
            }
            cur.clear();
            continue;
        }
        // Liang–Barsky.
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        let mut visible = true;
        for (p, q) in [
            (-dx, a.0 - x0),
            (dx, x1 - a.0),
            (-dy, a.1 - y0),
            (dy, y1 - a.1),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    visible = false;
                    break;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
            }
        }
        if !visible || t0 > t1 {
            if cur.len() > 1 {
                out.push(std::mem::take(&mut cur));
            }
            cur.clear();
            continue;
        }
        let pa = (a.0 + t0 * dx, a.1 + t0 * dy);
        let pb = (a.0 + t1 * dx, a.1 + t1 * dy);
        if cur.is_empty() || t0 > 0.0 {
            if cur.len() > 1 {
                out.push(std::mem::take(&mut cur));
            }
            cur.clear();
            cur.push(pa);
        }
        cur.push(pb);
        if t1 < 1.0 {
            out.push(std::mem::take(&mut cur));
        }
    }
    if cur.len() > 1 {
        out.push(cur);
    }
    out
}

/// A "nice" tick step for a range: 1, 2 or 5 × 10ᵏ giving about `n` ticks.
pub(crate) fn nice_step(range: f64, n: usize) -> f64 {
    if !(range.is_finite() && range > 0.0) {
        return 1.0;
    }
    let raw = range / n.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let f = raw / mag;
    let m = if f < 1.5 {
        1.0
    } else if f < 3.0 {
        2.0
    } else if f < 7.0 {
        5.0
    } else {
        10.0
    };
    m * mag
}

/// Decimals needed to print multiples of `step` exactly.
pub(crate) fn decimals_for(step: f64) -> usize {
    if !(step.is_finite() && step > 0.0) {
        return 2;
    }
    let mut d = 0;
    while d < 10 {
        let scaled = step * 10f64.powi(d as i32);
        if (scaled - scaled.round()).abs() < 1e-6 * scaled.max(1.0) {
            break;
        }
        d += 1;
    }
    d
}

/// Formats a tick value with `decimals` decimals, without a negative zero.
pub(crate) fn fmt_tick(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

/// Superscript digits of an integer (`-3` → `⁻³`).
fn superscript(k: i32) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::new();
    if k < 0 {
        s.push('⁻');
    }
    for c in k.unsigned_abs().to_string().chars() {
        s.push(DIGITS[c.to_digit(10).unwrap_or(0) as usize]);
    }
    s
}

/// Labels for the ticks `values` of a log axis (values, not exponents): plain decimals
/// when every tick is in [0.01, 10⁴), otherwise powers of ten (`10⁻³`, `2×10⁻³`), the
/// same style for the whole axis.
pub(crate) fn log_tick_labels(values: &[f64]) -> impl Fn(f64) -> String {
    let plain = values
        .iter()
        .all(|&v| (0.01 * (1.0 - 1e-9)..1e4 * (1.0 - 1e-9)).contains(&v));
    move |v: f64| {
        if !(v > 0.0 && v.is_finite()) {
            return String::new();
        }
        let k = (v.log10() + 1e-9).floor() as i32;
        let m = v / 10f64.powi(k);
        let m_round = (m * 10.0).round() / 10.0;
        if plain {
            let d = if k < 0 {
                (-k) as usize + usize::from(m_round.fract() != 0.0)
            } else {
                0
            };
            fmt_tick(v, d)
        } else if (m_round - 1.0).abs() < 1e-6 {
            format!("10{}", superscript(k))
        } else {
            format!(
                "{}×10{}",
                fmt_tick(m_round, usize::from(m_round.fract() != 0.0)),
                superscript(k)
            )
        }
    }
}

/// Corner of the plotting area where a legend box covering the fractions `(w, h)` of it
/// meets the fewest of `pts` (normalised to [0, 1]², y up), and how many it meets there.
pub(crate) fn best_corner(pts: &[(f64, f64)], (w, h): (f64, f64)) -> (SeriesLabelPosition, usize) {
    let corners = [
        (SeriesLabelPosition::UpperRight, 1.0 - w, 1.0 - h),
        (SeriesLabelPosition::UpperLeft, 0.0, 1.0 - h),
        (SeriesLabelPosition::LowerRight, 1.0 - w, 0.0),
        (SeriesLabelPosition::LowerLeft, 0.0, 0.0),
    ];
    let mut best = (SeriesLabelPosition::UpperRight, usize::MAX);
    for (pos, x0, y0) in corners {
        let count = pts
            .iter()
            .filter(|p| {
                p.0 >= x0 - 0.02 && p.0 <= x0 + w + 0.02 && p.1 >= y0 - 0.02 && p.1 <= y0 + h + 0.02
            })
            .count();
        if count < best.1 {
            best = (pos, count);
        }
    }
    best
}

/// Points along a polyline, sub-sampled so that no gap exceeds `step` (in the same units),
/// for legend placement.
pub(crate) fn densify(pts: &[(f64, f64)], step: f64, out: &mut Vec<(f64, f64)>) {
    if let Some(&p) = pts.first() {
        out.push(p);
    }
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let d = (b.0 - a.0).hypot(b.1 - a.1);
        if !d.is_finite() {
            continue;
        }
        let n = ((d / step).ceil() as usize).clamp(1, 200);
        for k in 1..=n {
            let s = k as f64 / n as f64;
            out.push((a.0 + s * (b.0 - a.0), a.1 + s * (b.1 - a.1)));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minmax_decimation_keeps_spikes_and_switches() {
        let n = 100_000;
        let mut ys: Vec<f64> = (0..n).map(|i| (i as f64 * 1e-3).sin()).collect();
        ys[54_321] = 50.0;
        let mut keep = vec![false; n];
        keep[777] = true;
        let idx = decimate_minmax(&ys, &keep, 5000);
        assert!(idx.len() <= 5010, "{}", idx.len());
        assert!(idx.contains(&54_321));
        assert!(idx.contains(&777));
        assert!(idx.contains(&0) && idx.contains(&(n - 1)));
        assert!(idx.windows(2).all(|w| w[0] < w[1]));
        let idx = decimate_stride(n, &keep, 5000);
        assert!(idx.len() <= 5002 && idx.contains(&777) && idx.contains(&(n - 1)));
    }

    #[test]
    fn clipping() {
        let pts = [(0.0, 0.0), (1.0, 2.0), (2.0, 0.0), (3.0, 0.5)];
        let pieces = clip_polyline(&pts, (0.0, 3.0), (0.0, 1.0));
        assert_eq!(pieces.len(), 2);
        assert_eq!(pieces[0], vec![(0.0, 0.0), (0.5, 1.0)]);
        assert_eq!(pieces[1], vec![(1.5, 1.0), (2.0, 0.0), (3.0, 0.5)]);
        let pieces = clip_polyline(
            &[(0.0, 0.5), (f64::NAN, 0.0), (1.0, 0.5), (2.0, 0.5)],
            (0.0, 3.0),
            (0.0, 1.0),
        );
        assert_eq!(pieces, vec![vec![(1.0, 0.5), (2.0, 0.5)]]);
    }

    #[test]
    fn ticks() {
        assert_eq!(nice_step(0.42, 8), 0.05);
        assert_eq!(decimals_for(0.05), 2);
        assert_eq!(decimals_for(10.0), 0);
        assert_eq!(fmt_tick(-0.0001, 2), "0.00");
        let f = log_tick_labels(&[0.01, 0.1, 1.0, 1000.0]);
        assert_eq!(
            (f(0.01), f(0.02), f(1000.0), f(5.0)),
            ("0.01".into(), "0.02".into(), "1000".into(), "5".into())
        );
        let f = log_tick_labels(&[1e-8, 1e-4, 1.0]);
        assert_eq!(
            (f(1e-8), f(1.0), f(2e-3), f(1e4)),
            ("10⁻⁸".into(), "10⁰".into(), "2×10⁻³".into(), "10⁴".into())
        );
    }
}
