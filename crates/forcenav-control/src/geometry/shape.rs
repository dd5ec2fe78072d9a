//! [`Shape`], [`Projection`] and the [`PointQuery`] trait: the shapes as data and their queries.
//!
//! What it is not: the scalar kernels (smooth minimum, segment distance), which are
//! [`super::kernels`]'s.

use super::kernels::{box_q, segment_distance, sign, smooth_min, to_box_frame, X_AXIS};
use crate::math::{vec2, Vec2, VecN};

/// Result of a point query ([`PointQuery::project`]), in the plane (D = 2, the default) or in
/// space (D = 3, [`super::Projection3`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projection<const D: usize = 2> {
    /// Signed distance from the query point to the surface (metres, `> 0` outside).
    pub signed_distance: f64,
    /// Outward unit normal: the gradient of the sdf at the query point, normalised.
    pub normal: VecN<D>,
    /// Closest surface point, `p − signed_distance · normal`.
    ///
    /// Exact for [`Shape::Disk`], [`Shape::Capsule`] and [`Shape::RoundedBox`]; for a
    /// [`Shape::SmoothUnion`] (whose sdf is only a bound on the Euclidean distance inside the
    /// blend region) it is a first-order estimate.
    pub closest: VecN<D>,
}

/// Point queries against a shape (in the spirit of parry's `PointQuery`): the one query trait
/// of the world's shapes, over the dimension D ([`Shape`] in the plane, [`super::Shape3`] in
/// space).
pub trait PointQuery<const D: usize = 2> {
    /// Signed distance from `p` to the surface: `> 0` outside, `< 0` inside (metres).
    fn signed_distance(&self, p: VecN<D>) -> f64;
    /// Signed distance, outward unit normal (gradient of the sdf, normalised) and closest surface
    /// point (`p − d·n`).
    fn project(&self, p: VecN<D>) -> Projection<D>;
    /// A conservative axis-aligned bounding box (lower and upper corners), for culling.
    fn bounds(&self) -> (VecN<D>, VecN<D>);
}

/// An obstacle of the simulated world.
///
/// Parameters are expected to be finite, with non-negative radii, half extents and blend.
///
/// ```
/// use forcenav_control::math::vec2;
/// use forcenav_control::geometry::{PointQuery, Shape};
///
/// // A 1 m wall along the x axis, 5 cm thick on each side, ends rounded.
/// let wall = Shape::Capsule { a: vec2(0.0, 0.0), b: vec2(1.0, 0.0), radius: 0.05 };
/// let pr = wall.project(vec2(0.5, 0.25));
/// assert!((pr.signed_distance - 0.20).abs() < 1e-12);
/// assert_eq!(pr.normal, vec2(0.0, 1.0));
/// assert!(wall.signed_distance(pr.closest).abs() < 1e-12);
/// assert_eq!(wall.kind(), "capsule");
/// ```
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// A disk.
    Disk {
        /// Centre (m).
        center: Vec2,
        /// Radius (m).
        radius: f64,
    },
    /// The segment `a`–`b` grown by `radius` (a stadium: a wall with rounded ends).
    Capsule {
        /// First end point of the core segment (m).
        a: Vec2,
        /// Second end point of the core segment (m).
        b: Vec2,
        /// Radius (m), i.e. half the thickness.
        radius: f64,
    },
    /// A box rotated by `angle`, corners rounded: the inner box (`half_extents`) grown by
    /// `radius`, so the outer half extents are `half_extents + radius`.
    RoundedBox {
        /// Centre (m).
        center: Vec2,
        /// Half extents of the inner box along its own x and y axes (m).
        half_extents: Vec2,
        /// Rotation of the box frame relative to the world frame (rad, counter-clockwise).
        angle: f64,
        /// Rounding radius (m).
        radius: f64,
    },
    /// One obstacle made of several members blended together: the polynomial smooth minimum
    /// ([`smooth_min`]) folded left over the members, `smin(smin(d₁, d₂), d₃)…`.
    ///
    /// Where two members are further than `blend` apart in sdf value it is the plain union; at
    /// outer corners (where `d₁ = d₂`) the surface moves outward by `blend/4`, and inner corners
    /// are filleted. An empty union is empty space (distance `+∞`).
    SmoothUnion {
        /// The blended members (may themselves be smooth unions).
        members: Vec<Shape>,
        /// Blend width `k` (m); `k <= 0` gives the plain union.
        blend: f64,
    },
}

impl Shape {
    /// Signed distance and its *unnormalised* gradient at `p`.
    ///
    /// For disks, capsules and boxes the gradient is a unit vector (they are exact distance
    /// fields); for a smooth union it is propagated exactly through the smooth-min fold and its
    /// norm is `≤ 1` (it can vanish, e.g. midway between two blended disks). Where the sdf is not
    /// differentiable a valid one-sided choice is returned (disk centre: `+x`; point on a
    /// capsule's segment: `rot90(b − a)` normalised, `+x` if `a == b`; box medial axis: the face
    /// with the larger `q` component, x first). An empty union returns `(+∞, 0)`.
    #[inline]
    pub fn gradient(&self, p: Vec2) -> (f64, Vec2) {
        match self {
            Shape::Disk { center, radius } => {
                let v = p - center;
                let n = v.norm();
                let g = if n > 0.0 { v / n } else { X_AXIS };
                (n - radius, g)
            }
            Shape::Capsule { a, b, radius } => {
                let (n, g) = segment_distance(p, *a, *b);
                (n - radius, g)
            }
            Shape::RoundedBox {
                center,
                half_extents,
                angle,
                radius,
            } => {
                let (s, c) = angle.sin_cos();
                let local = to_box_frame(p, *center, s, c);
                let q = box_q(local, *half_extents);
                let (d, gl) = if q.x > 0.0 || q.y > 0.0 {
                    let m = vec2(q.x.max(0.0), q.y.max(0.0));
                    let n = m.norm();
                    (
                        n - radius,
                        vec2(sign(local.x) * m.x / n, sign(local.y) * m.y / n),
                    )
                } else if q.x >= q.y {
                    (q.x - radius, vec2(sign(local.x), 0.0))
                } else {
                    (q.y - radius, vec2(0.0, sign(local.y)))
                };
                (d, vec2(c * gl.x - s * gl.y, s * gl.x + c * gl.y))
            }
            Shape::SmoothUnion { members, blend } => {
                let mut it = members.iter();
                let Some(first) = it.next() else {
                    return (f64::INFINITY, Vec2::zeros());
                };
                let (mut d, mut g) = first.gradient(p);
                for m in it {
                    // A member whose distance exceeds d + blend leaves the fold unchanged
                    // (smooth_min returns (d, 0), and g·1 + gm·0 = g): skip its query.
                    // Bit for bit only when no component of g is −0, which gm·0 could turn
                    // into +0; then the member is evaluated.
                    let neg_zero = |c: f64| c == 0.0 && c.is_sign_negative();
                    if !(neg_zero(g.x) || neg_zero(g.y)) && m.surely_beyond(p, d + blend.max(0.0)) {
                        continue;
                    }
                    let (dm, gm) = m.gradient(p);
                    let (ds, w) = smooth_min(d, dm, *blend);
                    g = g * (1.0 - w) + gm * w;
                    d = ds;
                }
                (d, g)
            }
        }
    }

    /// Whether the signed distance at `p` is certainly above `bound` by more than rounding:
    /// a cheap test without square roots or trigonometry, used to cull members of a smooth
    /// union. `false` means "unknown" (always for nested unions, whose value is not a
    /// distance, and for a non-finite `bound`).
    #[inline]
    fn surely_beyond(&self, p: Vec2, bound: f64) -> bool {
        // Rounding margin: the squared comparisons below are exact to a few ulps of values
        // of order 1 m², far inside 1e-9 m.
        const MARGIN: f64 = 1e-9;
        if !bound.is_finite() {
            return false;
        }
        let reach = |r: f64| {
            let rr = bound + r + MARGIN;
            (rr > 0.0).then_some(rr * rr)
        };
        match self {
            Shape::Disk { center, radius } => {
                reach(*radius).is_some_and(|r2| (p - center).norm_squared() > r2)
            }
            Shape::Capsule { a, b, radius } => reach(*radius).is_some_and(|r2| {
                let ab = b - a;
                let ap = p - a;
                let t = ap.dot(&ab);
                let l2 = ab.norm_squared();
                if t <= 0.0 || l2 == 0.0 {
                    ap.norm_squared() > r2
                } else if t >= l2 {
                    (p - b).norm_squared() > r2
                } else {
                    let c = ab.x * ap.y - ab.y * ap.x;
                    c * c > r2 * l2
                }
            }),
            Shape::RoundedBox {
                center,
                half_extents,
                radius,
                ..
            } => reach(half_extents.norm() + radius)
                .is_some_and(|r2| (p - center).norm_squared() > r2),
            Shape::SmoothUnion { .. } => false,
        }
    }

    /// Axis-aligned bounding box `(min, max)` of the shape (the set where the sdf is `<= 0`),
    /// conservative.
    ///
    /// For a smooth union it is the union of the member boxes grown by the largest amount the
    /// fold can pull the surface outward: `blend/4` for two members, and in general
    /// `min((n − 1)·blend/4, blend)` for `n` members (three members meeting at one point bulge
    /// out by more than `blend/4`). An empty union gives the empty box `(+∞, −∞)`.
    pub fn aabb(&self) -> (Vec2, Vec2) {
        match self {
            Shape::Disk { center, radius } => {
                let r = vec2(*radius, *radius);
                (center - r, center + r)
            }
            Shape::Capsule { a, b, radius } => {
                let r = vec2(*radius, *radius);
                (a.inf(b) - r, a.sup(b) + r)
            }
            Shape::RoundedBox {
                center,
                half_extents,
                angle,
                radius,
            } => {
                let (s, c) = angle.sin_cos();
                let (s, c) = (s.abs(), c.abs());
                let e = vec2(
                    c * half_extents.x + s * half_extents.y + radius,
                    s * half_extents.x + c * half_extents.y + radius,
                );
                (center - e, center + e)
            }
            Shape::SmoothUnion { members, blend } => {
                let mut lo = Vec2::repeat(f64::INFINITY);
                let mut hi = Vec2::repeat(f64::NEG_INFINITY);
                for m in members {
                    let (l, h) = m.aabb();
                    lo = lo.inf(&l);
                    hi = hi.sup(&h);
                }
                let k = blend.max(0.0);
                let steps = members.len().saturating_sub(1).min(4) as f64;
                let grow = Vec2::repeat(steps * 0.25 * k);
                (lo - grow, hi + grow)
            }
        }
    }

    /// Short human name: `"disk"`, `"capsule"`, `"rounded_box"` or `"smooth_union"`.
    pub fn kind(&self) -> &'static str {
        match self {
            Shape::Disk { .. } => "disk",
            Shape::Capsule { .. } => "capsule",
            Shape::RoundedBox { .. } => "rounded_box",
            Shape::SmoothUnion { .. } => "smooth_union",
        }
    }
}

impl PointQuery for Shape {
    #[inline]
    fn signed_distance(&self, p: Vec2) -> f64 {
        match self {
            Shape::Disk { center, radius } => (p - center).norm() - radius,
            Shape::Capsule { a, b, radius } => segment_distance(p, *a, *b).0 - radius,
            Shape::RoundedBox {
                center,
                half_extents,
                angle,
                radius,
            } => {
                let (s, c) = angle.sin_cos();
                let q = box_q(to_box_frame(p, *center, s, c), *half_extents);
                let outside = vec2(q.x.max(0.0), q.y.max(0.0)).norm();
                outside + q.x.max(q.y).min(0.0) - radius
            }
            Shape::SmoothUnion { members, blend } => {
                let mut it = members.iter();
                let Some(first) = it.next() else {
                    return f64::INFINITY;
                };
                let mut d = first.signed_distance(p);
                for m in it {
                    // As in `gradient`: a member beyond d + blend leaves d unchanged.
                    if m.surely_beyond(p, d + blend.max(0.0)) {
                        continue;
                    }
                    d = smooth_min(d, m.signed_distance(p), *blend).0;
                }
                d
            }
        }
    }

    #[inline]
    fn project(&self, p: Vec2) -> Projection {
        let (d, g) = self.gradient(p);
        let n = g.norm();
        let normal = if n > 0.0 && n.is_finite() {
            g / n
        } else {
            X_AXIS
        };
        Projection {
            signed_distance: d,
            normal,
            closest: p - normal * d,
        }
    }

    #[inline]
    fn bounds(&self) -> (Vec2, Vec2) {
        Shape::aabb(self)
    }
}
