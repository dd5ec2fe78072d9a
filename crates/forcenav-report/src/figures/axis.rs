//! Axes of the panels: data to axis units (log10 on log axes), padded ranges, tick
//! positions and labels, and [`Axis`], the plotters coordinate that uses them.
//!
//! What it is not: it draws nothing and knows nothing of runs; `panel` builds charts on it.

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};

use crate::render::{decimals_for, fmt_tick, log_tick_labels, nice_step};

/// `v` in axis units: log10 on a log axis (NaN for a non-positive value), else `v`.
pub(super) fn to_axis(v: f64, log: bool) -> f64 {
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

/// Smallest and largest finite values, `None` when there is none.
pub(super) fn finite_range(vals: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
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
pub(super) fn pad_range((lo, hi): (f64, f64), pad: f64, from_zero: bool, log: bool) -> (f64, f64) {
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
pub(super) fn ticks((lo, hi): (f64, f64), n: usize, log: bool) -> (Vec<f64>, Vec<f64>) {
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

/// Labels of the ticks `bold` (axis units): fixed decimals from the tick step on a linear
/// axis, powers of ten (and 2×, 5×) on a log axis.
pub(super) fn tick_formatter(bold: &[f64], log: bool) -> impl Fn(&f64) -> String {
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

/// A linear axis (in axis units: log10 for log axes) with our own tick positions.
pub(super) struct Axis {
    /// Lower end (axis units).
    pub(super) lo: f64,
    /// Upper end (axis units).
    pub(super) hi: f64,
    /// Labelled ticks and bold grid lines.
    pub(super) bold: Vec<f64>,
    /// Light grid lines, unlabelled.
    pub(super) light: Vec<f64>,
}

impl Axis {
    /// The axis over `range` with ticks `(bold, light)` as [`ticks`] returns them.
    pub(super) fn new(range: (f64, f64), (bold, light): (Vec<f64>, Vec<f64>)) -> Axis {
        Axis {
            lo: range.0,
            hi: range.1,
            bold,
            light,
        }
    }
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
