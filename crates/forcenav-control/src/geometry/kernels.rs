//! The scalar kernels behind [`super::Shape`]'s queries: the polynomial smooth minimum, the
//! distance to a segment, a point in a box's frame.
//!
//! What it is not: a shape; these are the pieces [`super::shape`] composes.

use crate::math::{rot90, vec2, Vec2};

/// Polynomial smooth minimum with blend `k`.
///
/// `h = max(k − |a − b|, 0)/k`, `d = min(a, b) − h²k/4`; returns `(d, w)` where `w` is the
/// weight of `b` in the gradient: `∇d = (1 − w)∇a + w∇b` (for `a < b`, `w = h/2`; for `b < a`,
/// `w = 1 − h/2`; both give `1/2` at `a = b`). For `k <= 0` (or NaN) it is the plain min, with
/// `w ∈ {0, 1}`.
///
/// ```
/// use forcenav_control::geometry::smooth_min;
/// assert_eq!(smooth_min(0.0, 0.0, 1.0), (-0.25, 0.5));
/// assert_eq!(smooth_min(0.0, 2.0, 1.0), (0.0, 0.0));
/// assert_eq!(smooth_min(2.0, 1.0, 0.0), (1.0, 1.0));
/// ```
#[inline]
pub fn smooth_min(a: f64, b: f64, k: f64) -> (f64, f64) {
    if k <= 0.0 || k.is_nan() {
        return if a <= b { (a, 0.0) } else { (b, 1.0) };
    }
    let h = (k - (a - b).abs()).max(0.0) / k;
    let dip = h * h * k * 0.25;
    if a <= b {
        (a - dip, 0.5 * h)
    } else {
        (b - dip, 1.0 - 0.5 * h)
    }
}

/// Fallback normal when the gradient vanishes or is undefined.
pub(super) const X_AXIS: Vec2 = Vec2::new(1.0, 0.0);

/// Distance from `p` to the segment `a`–`b` and the unit direction from the segment's closest
/// point towards `p` (`rot90(b − a)` normalised when `p` is on the segment, `+x` if also
/// `a == b`).
///
/// Beside the segment the direction is computed as the exact perpendicular (sign of the cross
/// product), so it stays perpendicular even when `p` is within rounding of the segment.
#[inline]
pub(super) fn segment_distance(p: Vec2, a: Vec2, b: Vec2) -> (f64, Vec2) {
    let ab = b - a;
    let ap = p - a;
    let l2 = ab.norm_squared();
    let t = ap.dot(&ab);
    let v = if l2 == 0.0 || t <= 0.0 {
        ap
    } else if t >= l2 {
        p - b
    } else {
        let perp = rot90(ab) / l2.sqrt();
        let s = perp.dot(&ap);
        return (s.abs(), perp * sign(s));
    };
    let n = v.norm();
    if n > 0.0 {
        (n, v / n)
    } else {
        let l = l2.sqrt();
        (0.0, if l > 0.0 { rot90(ab) / l } else { X_AXIS })
    }
}

/// The point `p` in the frame of a box at `center` rotated by `(sin, cos)` of its angle.
#[inline]
pub(super) fn to_box_frame(p: Vec2, center: Vec2, s: f64, c: f64) -> Vec2 {
    let d = p - center;
    vec2(c * d.x + s * d.y, -s * d.x + c * d.y)
}

/// Box-frame `q = |p_local| − half_extents`.
#[inline]
pub(super) fn box_q(local: Vec2, half_extents: Vec2) -> Vec2 {
    vec2(
        local.x.abs() - half_extents.x,
        local.y.abs() - half_extents.y,
    )
}

/// Sign with `+1` at zero.
#[inline]
pub(super) fn sign(x: f64) -> f64 {
    if x < 0.0 {
        -1.0
    } else {
        1.0
    }
}
