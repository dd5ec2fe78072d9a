//! [`Shape3`], [`Projection3`] and the [`PointQuery`] trait: the obstacles of a 3-D point
//! robot as data and their point queries, the spatial counterpart of [`super::shape`].
//!
//! The API mirrors the planar one: a sphere, a capsule, a rounded box (oriented by URDF's
//! roll–pitch–yaw) and a smooth union of shapes, each with its signed distance, gradient,
//! projection and conservative bounding box; no query allocates. The 3-D kernels (distance to
//! a segment, a unit vector perpendicular to another) live here, the smooth minimum is
//! [`super::kernels`]'s, shared with the plane.
//!
//! What it is not: a collision-detection library (no shape–shape tests, no ray casts, no broad
//! phase — the simulator's is `forcenav_sim::world::broad`), and not a scenario format: the
//! shapes are plain data without serde, which the scenario layer converts into.

use super::kernels::{sign, smooth_min};
use super::shape::{PointQuery, Projection};
use crate::math::{vec3, Matrix3, Vec3};

/// Fallback normal when the gradient vanishes or is undefined.
const X3: Vec3 = Vec3::new(1.0, 0.0, 0.0);

/// Result of a point query in space: [`Projection`]`<3>`.
pub type Projection3 = Projection<3>;

/// An obstacle of a simulated 3-D world.
///
/// Parameters are expected to be finite, with non-negative radii, half extents and blend, and
/// a [`Shape3::RoundedBox`]'s `rotation` a rotation matrix (orthonormal, determinant `+1`), as
/// [`Shape3::rounded_box`] builds it from roll, pitch and yaw.
///
/// ```
/// use forcenav_control::math::vec3;
/// use forcenav_control::geometry::Shape3;
///
/// // A 1 m bar along the x axis, 5 cm thick, ends rounded.
/// let bar = Shape3::Capsule { a: vec3(0.0, 0.0, 0.0), b: vec3(1.0, 0.0, 0.0), radius: 0.05 };
/// let pr = bar.project(vec3(0.5, 0.15, 0.2));
/// assert!((pr.signed_distance - 0.20).abs() < 1e-12);
/// assert!((pr.normal - vec3(0.0, 0.6, 0.8)).norm() < 1e-12);
/// assert!(bar.signed_distance(pr.closest).abs() < 1e-12);
/// assert_eq!(bar.kind(), "capsule");
///
/// // A flat box turned a quarter turn about z: its long side is along y.
/// let slab = Shape3::rounded_box(
///     vec3(0.0, 0.0, 0.0),
///     vec3(1.0, 0.2, 0.1),
///     vec3(0.0, 0.0, std::f64::consts::FRAC_PI_2),
///     0.0,
/// );
/// assert!((slab.signed_distance(vec3(0.0, 1.5, 0.0)) - 0.5).abs() < 1e-12);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub enum Shape3 {
    /// A ball.
    Sphere {
        /// Centre (m).
        center: Vec3,
        /// Radius (m).
        radius: f64,
    },
    /// The segment `a`–`b` grown by `radius` (a cylinder with hemispherical ends); `a == b`
    /// is a sphere.
    Capsule {
        /// First end point of the core segment (m).
        a: Vec3,
        /// Second end point of the core segment (m).
        b: Vec3,
        /// Radius (m).
        radius: f64,
    },
    /// An oriented box, edges and corners rounded: the inner box (`half_extents`) grown by
    /// `radius`, so the outer half extents are `half_extents + radius`.
    ///
    /// The orientation is stored as the rotation matrix it is queried with (computed once by
    /// [`Shape3::rounded_box`] from URDF's roll, pitch and yaw), so a query costs no
    /// trigonometry.
    RoundedBox {
        /// Centre (m).
        center: Vec3,
        /// Half extents of the inner box along its own x, y and z axes (m).
        half_extents: Vec3,
        /// R, box frame to world frame: a world point is `center + R·local`, and R's columns
        /// are the box's axes in the world.
        rotation: Matrix3<f64>,
        /// Rounding radius (m).
        radius: f64,
    },
    /// One obstacle made of several members blended together: the polynomial smooth minimum
    /// ([`smooth_min`]) folded left over the members, `smin(smin(d₁, d₂), d₃)…`, as in
    /// [`super::Shape::SmoothUnion`].
    ///
    /// Where two members are further than `blend` apart in sdf value it is the plain union; at
    /// outer edges (where `d₁ = d₂`) the surface moves outward by `blend/4`, and inner edges
    /// are filleted. An empty union is empty space (distance `+∞`).
    SmoothUnion {
        /// The blended members (may themselves be smooth unions).
        members: Vec<Shape3>,
        /// Blend width `k` (m); `k <= 0` gives the plain union.
        blend: f64,
    },
}

impl Shape3 {
    /// The rotation of fixed-axis roll, pitch and yaw `rpy = (r, p, y)` (radians), as in
    /// URDF's `<origin rpy>`: `R = Rz(y)·Ry(p)·Rx(r)` (roll about the world x axis first, then
    /// pitch about world y, then yaw about world z).
    ///
    /// ```
    /// use forcenav_control::geometry::Shape3;
    /// use forcenav_control::math::vec3;
    /// let r = Shape3::rpy_rotation(vec3(0.0, 0.0, std::f64::consts::FRAC_PI_2));
    /// assert!((r * vec3(1.0, 0.0, 0.0) - vec3(0.0, 1.0, 0.0)).norm() < 1e-15);
    /// ```
    pub fn rpy_rotation(rpy: Vec3) -> Matrix3<f64> {
        let (sr, cr) = rpy.x.sin_cos();
        let (sp, cp) = rpy.y.sin_cos();
        let (sy, cy) = rpy.z.sin_cos();
        Matrix3::new(
            cy * cp,
            cy * sp * sr - sy * cr,
            cy * sp * cr + sy * sr,
            sy * cp,
            sy * sp * sr + cy * cr,
            sy * sp * cr - cy * sr,
            -sp,
            cp * sr,
            cp * cr,
        )
    }

    /// A [`Shape3::RoundedBox`] at `center` with inner half extents `half_extents`, oriented
    /// by URDF roll, pitch and yaw `rpy` ([`Shape3::rpy_rotation`]), rounded by `radius`: the
    /// constructor the scenario layer converts a box through.
    pub fn rounded_box(center: Vec3, half_extents: Vec3, rpy: Vec3, radius: f64) -> Shape3 {
        Shape3::RoundedBox {
            center,
            half_extents,
            rotation: Self::rpy_rotation(rpy),
            radius,
        }
    }

    /// Signed distance and its *unnormalised* gradient at `p`.
    ///
    /// For spheres, capsules and boxes the gradient is a unit vector, the outward normal (they
    /// are exact distance fields); for a smooth union it is propagated exactly through the
    /// smooth-min fold and its norm is `≤ 1` (it can vanish, e.g. midway between two blended
    /// spheres) — [`PointQuery::project`] normalises it. Where the sdf is not differentiable
    /// a valid one-sided choice is returned (sphere centre: `+x`; point on a capsule's
    /// segment: a fixed unit vector perpendicular to `b − a` (its cross product with the axis of
    /// `b − a`'s smallest component), `+x` if `a == b`; box medial surface: the face
    /// with the larger `q` component, x before y before z). An empty union returns `(+∞, 0)`.
    #[inline]
    pub fn gradient(&self, p: Vec3) -> (f64, Vec3) {
        match self {
            Shape3::Sphere { center, radius } => {
                let v = p - center;
                let n = v.norm();
                let g = if n > 0.0 { v / n } else { X3 };
                (n - radius, g)
            }
            Shape3::Capsule { a, b, radius } => {
                let (n, g) = segment_distance(p, *a, *b);
                (n - radius, g)
            }
            Shape3::RoundedBox {
                center,
                half_extents,
                rotation,
                radius,
            } => {
                let local = rotation.tr_mul(&(p - center));
                let q = box_q(local, *half_extents);
                let (d, gl) = if q.x > 0.0 || q.y > 0.0 || q.z > 0.0 {
                    let m = q.map(|c| c.max(0.0));
                    let n = m.norm();
                    (
                        n - radius,
                        vec3(
                            sign(local.x) * m.x / n,
                            sign(local.y) * m.y / n,
                            sign(local.z) * m.z / n,
                        ),
                    )
                } else if q.x >= q.y && q.x >= q.z {
                    (q.x - radius, vec3(sign(local.x), 0.0, 0.0))
                } else if q.y >= q.z {
                    (q.y - radius, vec3(0.0, sign(local.y), 0.0))
                } else {
                    (q.z - radius, vec3(0.0, 0.0, sign(local.z)))
                };
                (d, rotation * gl)
            }
            Shape3::SmoothUnion { members, blend } => {
                let mut it = members.iter();
                let Some(first) = it.next() else {
                    return (f64::INFINITY, Vec3::zeros());
                };
                let (mut d, mut g) = first.gradient(p);
                for m in it {
                    // A member whose distance exceeds d + blend leaves the fold unchanged
                    // (smooth_min returns (d, 0), and g·1 + gm·0 = g): skip its query.
                    // Bit for bit only when no component of g is −0, which gm·0 could turn
                    // into +0; then the member is evaluated.
                    let neg_zero = |c: f64| c == 0.0 && c.is_sign_negative();
                    if !(neg_zero(g.x) || neg_zero(g.y) || neg_zero(g.z))
                        && m.surely_beyond(p, d + blend.max(0.0))
                    {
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

    /// Signed distance from `p` to the surface: `> 0` outside, `< 0` inside (metres); the
    /// same bits as [`Shape3::gradient`]'s distance.
    #[inline]
    pub fn signed_distance(&self, p: Vec3) -> f64 {
        match self {
            Shape3::Sphere { center, radius } => (p - center).norm() - radius,
            Shape3::Capsule { a, b, radius } => segment_distance(p, *a, *b).0 - radius,
            Shape3::RoundedBox {
                center,
                half_extents,
                rotation,
                radius,
            } => {
                let q = box_q(rotation.tr_mul(&(p - center)), *half_extents);
                let outside = q.map(|c| c.max(0.0)).norm();
                outside + q.x.max(q.y).max(q.z).min(0.0) - radius
            }
            Shape3::SmoothUnion { members, blend } => {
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

    /// Signed distance, outward unit normal (the gradient normalised, `+x` where it vanishes)
    /// and closest surface point `p − d·n`.
    #[inline]
    pub fn project(&self, p: Vec3) -> Projection3 {
        let (d, g) = self.gradient(p);
        let n = g.norm();
        let normal = if n > 0.0 && n.is_finite() { g / n } else { X3 };
        Projection3 {
            signed_distance: d,
            normal,
            closest: p - normal * d,
        }
    }

    /// Whether `p` is strictly inside the shape (signed distance `< 0`).
    #[inline]
    pub fn contains(&self, p: Vec3) -> bool {
        self.signed_distance(p) < 0.0
    }

    /// Whether the signed distance at `p` is certainly above `bound` by more than rounding:
    /// a cheap test without square roots, used to cull members of a smooth union. `false`
    /// means "unknown" (always for nested unions, whose value is not a distance, and for a
    /// non-finite `bound`).
    #[inline]
    fn surely_beyond(&self, p: Vec3, bound: f64) -> bool {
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
            Shape3::Sphere { center, radius } => {
                reach(*radius).is_some_and(|r2| (p - center).norm_squared() > r2)
            }
            Shape3::Capsule { a, b, radius } => reach(*radius).is_some_and(|r2| {
                let ab = b - a;
                let ap = p - a;
                let t = ap.dot(&ab);
                let l2 = ab.norm_squared();
                if t <= 0.0 || l2 == 0.0 {
                    ap.norm_squared() > r2
                } else if t >= l2 {
                    (p - b).norm_squared() > r2
                } else {
                    // |ab × ap| = |ab|·(distance to the line).
                    ap.cross(&ab).norm_squared() > r2 * l2
                }
            }),
            Shape3::RoundedBox {
                center,
                half_extents,
                radius,
                ..
            } => reach(half_extents.norm() + radius)
                .is_some_and(|r2| (p - center).norm_squared() > r2),
            Shape3::SmoothUnion { .. } => false,
        }
    }

    /// Axis-aligned bounding box `(min, max)` of the shape (the set where the sdf is `<= 0`),
    /// conservative: what a broad phase (`forcenav_sim::world::broad`) grids.
    ///
    /// A rounded box's is the rotated inner box's (`Σⱼ |Rᵢⱼ|·hⱼ` along world axis `i`) grown by
    /// `radius`. For a smooth union it is the union of the member boxes grown by the largest
    /// amount the fold can pull the surface outward, as in [`super::Shape::aabb`]:
    /// `min((n − 1)·blend/4, blend)` for `n` members. An empty union gives the empty box
    /// `(+∞, −∞)`.
    pub fn aabb(&self) -> (Vec3, Vec3) {
        match self {
            Shape3::Sphere { center, radius } => {
                let r = Vec3::repeat(*radius);
                (center - r, center + r)
            }
            Shape3::Capsule { a, b, radius } => {
                let r = Vec3::repeat(*radius);
                (a.inf(b) - r, a.sup(b) + r)
            }
            Shape3::RoundedBox {
                center,
                half_extents,
                rotation,
                radius,
            } => {
                let e = rotation.abs() * half_extents + Vec3::repeat(*radius);
                (center - e, center + e)
            }
            Shape3::SmoothUnion { members, blend } => {
                let mut lo = Vec3::repeat(f64::INFINITY);
                let mut hi = Vec3::repeat(f64::NEG_INFINITY);
                for m in members {
                    let (l, h) = m.aabb();
                    lo = lo.inf(&l);
                    hi = hi.sup(&h);
                }
                let k = blend.max(0.0);
                let steps = members.len().saturating_sub(1).min(4) as f64;
                let grow = Vec3::repeat(steps * 0.25 * k);
                (lo - grow, hi + grow)
            }
        }
    }

    /// Short human name: `"sphere"`, `"capsule"`, `"rounded_box"` or `"smooth_union"`.
    pub fn kind(&self) -> &'static str {
        match self {
            Shape3::Sphere { .. } => "sphere",
            Shape3::Capsule { .. } => "capsule",
            Shape3::RoundedBox { .. } => "rounded_box",
            Shape3::SmoothUnion { .. } => "smooth_union",
        }
    }
}

impl PointQuery<3> for Shape3 {
    #[inline]
    fn signed_distance(&self, p: Vec3) -> f64 {
        Shape3::signed_distance(self, p)
    }

    #[inline]
    fn project(&self, p: Vec3) -> Projection3 {
        Shape3::project(self, p)
    }

    #[inline]
    fn bounds(&self) -> (Vec3, Vec3) {
        Shape3::aabb(self)
    }
}

/// A unit vector perpendicular to `v` (non-zero): `v × e` normalised, `e` the coordinate axis
/// along which `v` has its smallest absolute component (x before y before z) — the fixed
/// one-sided normal of a point on a capsule's segment.
#[inline]
pub(super) fn perpendicular(v: Vec3) -> Vec3 {
    let a = v.map(f64::abs);
    let e = if a.x <= a.y && a.x <= a.z {
        X3
    } else if a.y <= a.z {
        vec3(0.0, 1.0, 0.0)
    } else {
        vec3(0.0, 0.0, 1.0)
    };
    v.cross(&e).normalize()
}

/// Distance from `p` to the segment `a`–`b` and the unit direction from the segment's closest
/// point towards `p` ([`perpendicular`] of `b − a` when `p` is on the segment, `+x` if also
/// `a == b`).
///
/// Beside the segment the direction is `(b − a) × ((p − a) × (b − a))` normalised, the part of
/// `p − a` perpendicular to the segment computed by cross products: it stays perpendicular to
/// rounding even when `p` is within rounding of the segment (the 3-D form of the planar
/// kernel's exact perpendicular).
#[inline]
pub(super) fn segment_distance(p: Vec3, a: Vec3, b: Vec3) -> (f64, Vec3) {
    let ab = b - a;
    let ap = p - a;
    let l2 = ab.norm_squared();
    let t = ap.dot(&ab);
    let v = if l2 == 0.0 || t <= 0.0 {
        ap
    } else if t >= l2 {
        p - b
    } else {
        let l = l2.sqrt();
        let c = ap.cross(&ab);
        let w = ab.cross(&c);
        let wn = w.norm();
        let dir = if wn > 0.0 { w / wn } else { perpendicular(ab) };
        return (c.norm() / l, dir);
    };
    let n = v.norm();
    if n > 0.0 {
        (n, v / n)
    } else if l2 > 0.0 {
        (0.0, perpendicular(ab))
    } else {
        (0.0, X3)
    }
}

/// Box-frame `q = |p_local| − half_extents`.
#[inline]
pub(super) fn box_q(local: Vec3, half_extents: Vec3) -> Vec3 {
    local.map(f64::abs) - half_extents
}
