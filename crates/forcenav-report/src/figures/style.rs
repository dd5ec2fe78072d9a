//! How every figure looks: fonts and their sizes, margins, colours, and the short number
//! format of labels.
//!
//! What it is not: no drawing happens here (see `panel` and `legend`); these are constants
//! and two small pure helpers.

use plotters::style::RGBColor;

pub(super) const FONT: &str = "sans-serif";
// Plotters font sizes; the em is size / 1.24 px (see text.rs).
pub(super) const TITLE_PX: u32 = 22;
pub(super) const CAPTION_PX: u32 = 17;
pub(super) const TICK_PX: u32 = 16;
pub(super) const DESC_PX: u32 = 18;
pub(super) const LEGEND_PX: u32 = 16;

pub(super) const MARGIN_LEFT: u32 = 10;
pub(super) const MARGIN_RIGHT: u32 = 25;
pub(super) const MARGIN_TOP: u32 = 10;
pub(super) const MARGIN_BOTTOM: u32 = 8;
pub(super) const X_LABEL_AREA: u32 = 48;
pub(super) const Y_LABEL_AREA: u32 = 78;

pub(super) const BLUE: RGBColor = RGBColor(31, 119, 180);
pub(super) const ORANGE: RGBColor = RGBColor(255, 127, 14);
pub(super) const GREEN: RGBColor = RGBColor(44, 160, 44);
pub(super) const RED: RGBColor = RGBColor(214, 39, 40);
pub(super) const PURPLE: RGBColor = RGBColor(148, 103, 189);
const BROWN: RGBColor = RGBColor(140, 86, 75);
pub(super) const PINK: RGBColor = RGBColor(227, 119, 194);
pub(super) const GREY: RGBColor = RGBColor(127, 127, 127);
const OLIVE: RGBColor = RGBColor(188, 189, 34);
const CYAN: RGBColor = RGBColor(23, 190, 207);
/// One colour per series, in this order (then again from the start).
pub(super) const PALETTE: [RGBColor; 10] = [
    BLUE, ORANGE, GREEN, RED, PURPLE, BROWN, PINK, GREY, OLIVE, CYAN,
];

pub(super) const SHADE: RGBColor = RGBColor(212, 212, 212);
pub(super) const OBSTACLE_FILL: RGBColor = RGBColor(170, 170, 170);
pub(super) const OBSTACLE_EDGE: RGBColor = RGBColor(80, 80, 80);
pub(super) const GRID_BOLD: RGBColor = RGBColor(215, 215, 215);
pub(super) const GRID_LIGHT: RGBColor = RGBColor(238, 238, 238);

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

/// The viridis colormap at `s` ∈ [0, 1] (dark purple at 0, yellow at 1), interpolated.
pub(super) fn viridis(s: f64) -> RGBColor {
    let s = s.clamp(0.0, 1.0) * (VIRIDIS.len() - 1) as f64;
    let k = (s.floor() as usize).min(VIRIDIS.len() - 2);
    let (a, b) = (VIRIDIS[k], VIRIDIS[k + 1]);
    mix_rgb(
        RGBColor(a.0, a.1, a.2),
        RGBColor(b.0, b.1, b.2),
        s - k as f64,
    )
}

/// Mixes `a` into `b` by `t` ∈ [0, 1].
pub(super) fn mix_rgb(a: RGBColor, b: RGBColor, t: f64) -> RGBColor {
    let m = |x: u8, y: u8| (x as f64 + t.clamp(0.0, 1.0) * (y as f64 - x as f64)).round() as u8;
    RGBColor(m(a.0, b.0), m(a.1, b.1), m(a.2, b.2))
}

/// About four significant digits, trailing zeros dropped; scientific outside [1e-3, 1e4).
pub(super) fn fmt_g(v: f64) -> String {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_numbers() {
        assert_eq!(fmt_g(0.375), "0.375");
        assert_eq!(fmt_g(100.0), "100");
        assert_eq!(fmt_g(14.2857), "14.29");
        assert_eq!(fmt_g(2.5e-5), "2.500e-5");
        assert_eq!(
            mix_rgb(RGBColor(0, 0, 0), RGBColor(255, 255, 255), 0.5),
            RGBColor(128, 128, 128)
        );
    }
}
