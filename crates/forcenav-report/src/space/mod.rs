//! Obstacles in space for drawing: a 3-D scenario's obstacles as the simulator's shapes
//! ([`obstacles`]), each cut into convex [`Solid`]s (a group into its members), the outline
//! of a solid's orthographic projection ([`Solid::outline`]: exact, the convex hull of its
//! projected corners grown by its rounding), its surface as quads ([`Solid::mesh`]) for a
//! perspective view, and the [`camera`] that looks at them.
//!
//! Every obstacle kind of a 3-D world is one convex solid or a union of them: the points
//! within `radius` of a box (`center`, `rotation`, half extents `half`). A sphere is such a
//! box of zero extent, a capsule one of zero width and height along its segment, a rounded
//! box itself. A group (a smooth union) is drawn as its members: the fillets its `blend`
//! adds at the members' joins (at most blend/4 outward at an outer edge) are not drawn.
//!
//! What it is not: no figure and no page (the figures and the 3-D viewer draw these), and
//! no geometry of the simulation (the signed distances are the simulator's
//! [`Shape3`]'s).

use forcenav_control::math::{vec3, Matrix3, Vec3};
use forcenav_sim::scenario::ObstacleSpec;
use forcenav_sim::world::shapes::Shape3;
use forcenav_sim::Spec;

use crate::geometry::Outline;

pub mod camera;

/// The obstacles of a 3-D scenario as the simulator's shapes
/// ([`ObstacleSpec::to_shape3`]); an error message naming the first obstacle that is not a
/// 3-D one (a `disk` or `rounded_box`, a vector without three components, a nested group).
///
/// ```
/// let text = std::fs::read_to_string(concat!(
///     env!("CARGO_MANIFEST_DIR"),
///     "/../../scenarios/space/fig05-3d.toml"
/// ))
/// .unwrap();
/// let spec = forcenav_sim::scenario::apply_overrides(&text, &[]).unwrap();
/// let shapes = forcenav_report::space::obstacles(&spec).unwrap();
/// assert_eq!(shapes.len(), 2);
/// assert_eq!(shapes[0].kind(), "sphere");
/// ```
pub fn obstacles(spec: &Spec) -> Result<Vec<Shape3>, String> {
    for (k, o) in spec.world.obstacles.iter().enumerate() {
        check(o, &format!("world.obstacles[{k}]"), true)?;
    }
    Ok(spec.world.obstacles.iter().map(|o| o.to_shape3()).collect())
}

/// Whether `o` (at key `path`) is a 3-D obstacle: a sphere, box or capsule with 3-vectors,
/// or (when `group` is allowed) a group of those.
fn check(o: &ObstacleSpec, path: &str, group: bool) -> Result<(), String> {
    let three = |name: &str, v: &[f64]| {
        if v.len() == 3 && v.iter().all(|c| c.is_finite()) {
            Ok(())
        } else {
            Err(format!("{path}.{name}: expected three finite components"))
        }
    };
    match o {
        ObstacleSpec::Sphere { center, .. } => three("center", center),
        ObstacleSpec::Box {
            center,
            half_extents,
            rpy,
            ..
        } => {
            three("center", center)?;
            three("half_extents", half_extents)?;
            three("rpy", rpy)
        }
        ObstacleSpec::Capsule { a, b, .. } => {
            three("a", a)?;
            three("b", b)
        }
        ObstacleSpec::Group { members, .. } if group => members
            .iter()
            .enumerate()
            .try_for_each(|(i, m)| check(m, &format!("{path}.members[{i}]"), false)),
        other => Err(format!(
            "{path}: kind = \"{}\" is not an obstacle of a 3-D world",
            other.kind_name()
        )),
    }
}

/// A convex piece of an obstacle: the points within `radius` of the box `center + rotation·b`,
/// |b_k| ≤ `half`\[k\].
#[derive(Clone, Debug, PartialEq)]
pub struct Solid {
    /// Index of the obstacle it belongs to (in `world.obstacles`).
    pub obstacle: usize,
    /// Centre of the box (m).
    pub center: Vec3,
    /// Box frame to world frame (its columns are the box's axes).
    pub rotation: Matrix3<f64>,
    /// Half extents of the inner box (m, ≥ 0).
    pub half: Vec3,
    /// Rounding radius (m, ≥ 0).
    pub radius: f64,
}

/// One face of a solid's surface mesh: four corners in order round it (m) and its outward
/// unit normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quad {
    /// The corners.
    pub corners: [Vec3; 4],
    /// The outward unit normal.
    pub normal: Vec3,
}

impl Solid {
    /// The solids of the obstacles `shapes`, in order: one per sphere, capsule and rounded
    /// box, one per member of a smooth union, each with the index of its obstacle.
    pub fn of(shapes: &[Shape3]) -> Vec<Solid> {
        let mut out = Vec::new();
        for (k, s) in shapes.iter().enumerate() {
            push_solids(s, k, &mut out);
        }
        out
    }

    /// The corners of the inner box (world frame, m): 8, fewer when some extent is zero
    /// (one for a sphere, two for a capsule).
    pub fn corners(&self) -> Vec<Vec3> {
        let mut out: Vec<Vec3> = Vec::with_capacity(8);
        for k in 0..8 {
            let s = |bit: usize| if k & bit == 0 { -1.0 } else { 1.0 };
            let local = vec3(s(1) * self.half.x, s(2) * self.half.y, s(4) * self.half.z);
            let p = self.center + self.rotation * local;
            if !out.iter().any(|q| (q - p).norm() <= 1e-12) {
                out.push(p);
            }
        }
        out
    }

    /// The outline of the solid's orthographic projection onto the coordinates `axes` (0 x,
    /// 1 y, 2 z), counter-clockwise: the convex hull of the projected corners, each grown by
    /// a circle of the rounding radius with chords of at most about `resolution` m. Exact
    /// up to the chords (the projection of a convex solid is its corners' hull grown by the
    /// radius).
    pub fn outline(&self, axes: [usize; 2], resolution: f64) -> Outline {
        let mut pts = Vec::new();
        let n = if self.radius > 0.0 {
            let per = if resolution > 0.0 {
                std::f64::consts::TAU * self.radius / resolution
            } else {
                64.0
            };
            (per.ceil() as usize).clamp(16, 256)
        } else {
            1
        };
        for c in self.corners() {
            let (x, y) = (c[axes[0]], c[axes[1]]);
            if n == 1 {
                pts.push((x, y));
                continue;
            }
            for k in 0..n {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                pts.push((x + self.radius * a.cos(), y + self.radius * a.sin()));
            }
        }
        convex_hull(pts)
    }

    /// The solid's surface as quads: each face of the outer box (the inner one grown by the
    /// radius) cut into a grid, mapped onto the rounded surface (the nearest point of the
    /// inner box plus the radius along the way out), `arc` cells across each 45° of a
    /// rounded edge (≥ 1). Degenerate quads (a sphere's, where faces meet) are left out.
    pub fn mesh(&self, arc: usize) -> Vec<Quad> {
        let arc = arc.max(1);
        let h = [self.half.x, self.half.y, self.half.z];
        let r = self.radius;
        let mut out = Vec::new();
        for k in 0..3 {
            let (i, j) = ((k + 1) % 3, (k + 2) % 3);
            let (us, vs) = (axis_samples(h[i], r, arc), axis_samples(h[j], r, arc));
            for sign in [-1.0, 1.0] {
                let point = |u: f64, v: f64| {
                    let mut p = [0.0; 3];
                    p[k] = sign * (h[k] + r);
                    p[i] = u;
                    p[j] = v;
                    self.surface(vec3(p[0], p[1], p[2]))
                };
                for a in 0..us.len().saturating_sub(1) {
                    for b in 0..vs.len().saturating_sub(1) {
                        let c = [
                            point(us[a], vs[b]),
                            point(us[a + 1], vs[b]),
                            point(us[a + 1], vs[b + 1]),
                            point(us[a], vs[b + 1]),
                        ];
                        out.extend(self.quad(c));
                    }
                }
            }
        }
        out
    }

    /// The point of the rounded surface over `p` on the outer box (local frame), in the
    /// world frame.
    fn surface(&self, p: Vec3) -> Vec3 {
        let q = vec3(
            p.x.clamp(-self.half.x, self.half.x),
            p.y.clamp(-self.half.y, self.half.y),
            p.z.clamp(-self.half.z, self.half.z),
        );
        let d = p - q;
        let local = if self.radius > 0.0 && d.norm() > 0.0 {
            q + d * (self.radius / d.norm())
        } else {
            p
        };
        self.center + self.rotation * local
    }

    /// The quad through `c` with its outward normal (the corners reordered if they turn the
    /// other way); `None` when it has no area.
    fn quad(&self, mut c: [Vec3; 4]) -> Option<Quad> {
        let n = (c[2] - c[0]).cross(&(c[3] - c[1]));
        let len = n.norm();
        let scale = (c[2] - c[0]).norm().max((c[3] - c[1]).norm());
        if len.is_nan() || len <= 1e-9 * scale * scale {
            return None;
        }
        let mut normal = n / len;
        let centroid = (c[0] + c[1] + c[2] + c[3]) / 4.0;
        if normal.dot(&(centroid - self.center)) < 0.0 {
            c.reverse();
            normal = -normal;
        }
        Some(Quad { corners: c, normal })
    }
}

/// The box (lo, hi) holding the obstacles' finite bounds and the finite `points`; the cube
/// [−1, 1]³ when there is nothing.
pub fn bounds(shapes: &[Shape3], points: impl IntoIterator<Item = Vec3>) -> (Vec3, Vec3) {
    let mut lo = Vec3::repeat(f64::INFINITY);
    let mut hi = Vec3::repeat(f64::NEG_INFINITY);
    let mut add = |p: Vec3| {
        if p.iter().all(|c| c.is_finite()) {
            lo = lo.inf(&p);
            hi = hi.sup(&p);
        }
    };
    for s in shapes {
        let (a, b) = s.aabb();
        add(a);
        add(b);
    }
    points.into_iter().for_each(add);
    if lo.x > hi.x {
        return (Vec3::repeat(-1.0), Vec3::repeat(1.0));
    }
    (lo, hi)
}

/// The cells across each 45° of a rounding of `radius` (m) in a view of `span` (m) that
/// [`Solid::mesh`] is given: 1 for a rounding under a few pixels, up to 6 for a ball that
/// fills a good part of the view.
pub fn arc_cells(radius: f64, span: f64) -> usize {
    ((6.0 * radius / (0.05 * span.max(1e-9))).ceil() as usize).clamp(1, 6)
}

/// The solids of shape `s` (obstacle `k`) appended to `out`.
fn push_solids(s: &Shape3, k: usize, out: &mut Vec<Solid>) {
    match s {
        Shape3::Sphere { center, radius } => out.push(Solid {
            obstacle: k,
            center: *center,
            rotation: Matrix3::identity(),
            half: Vec3::zeros(),
            radius: *radius,
        }),
        Shape3::Capsule { a, b, radius } => {
            let axis = b - a;
            let len = axis.norm();
            out.push(Solid {
                obstacle: k,
                center: (a + b) / 2.0,
                rotation: if len > 0.0 {
                    frame_along(axis / len)
                } else {
                    Matrix3::identity()
                },
                half: vec3(len / 2.0, 0.0, 0.0),
                radius: *radius,
            });
        }
        Shape3::RoundedBox {
            center,
            half_extents,
            rotation,
            radius,
        } => out.push(Solid {
            obstacle: k,
            center: *center,
            rotation: *rotation,
            half: *half_extents,
            radius: *radius,
        }),
        Shape3::SmoothUnion { members, .. } => {
            for m in members {
                push_solids(m, k, out);
            }
        }
    }
}

/// A rotation whose first column is the unit vector `e1`.
fn frame_along(e1: Vec3) -> Matrix3<f64> {
    let a = e1.abs();
    let other = if a.x <= a.y && a.x <= a.z {
        Vec3::x()
    } else if a.y <= a.z {
        Vec3::y()
    } else {
        Vec3::z()
    };
    let e2 = e1.cross(&other).normalize();
    let e3 = e1.cross(&e2);
    Matrix3::from_columns(&[e1, e2, e3])
}

/// The grid coordinates across one axis of an outer box face: the flat part `[−h, h]` as
/// one cell, each rounded end (width `r`) as `arc` cells of equal angle.
fn axis_samples(h: f64, r: f64, arc: usize) -> Vec<f64> {
    let tan = |k: usize| (std::f64::consts::FRAC_PI_4 * k as f64 / arc as f64).tan();
    let mut v = Vec::new();
    if r > 0.0 {
        v.extend((1..=arc).rev().map(|k| -h - r * tan(k)));
    }
    v.push(-h);
    if h > 0.0 {
        v.push(h);
    }
    if r > 0.0 {
        v.extend((1..=arc).map(|k| h + r * tan(k)));
    }
    v
}

/// The convex hull of `pts`, counter-clockwise, without repeated or collinear points
/// (Andrew's monotone chain); fewer than three distinct points come back as they are.
pub fn convex_hull(mut pts: Vec<(f64, f64)>) -> Outline {
    pts.retain(|p| p.0.is_finite() && p.1.is_finite());
    pts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut hull: Vec<(f64, f64)> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = hull.len();
        let it: Box<dyn Iterator<Item = &(f64, f64)>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in it {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

/// The counter-clockwise convex polygon `poly` moved inward by `d` (each edge parallel to
/// itself, corners mitred); a polygon of fewer than three points comes back as it is.
pub fn inset(poly: &[(f64, f64)], d: f64) -> Outline {
    let n = poly.len();
    if n < 3 {
        return poly.to_vec();
    }
    let normal = |a: (f64, f64), b: (f64, f64)| {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let l = dx.hypot(dy);
        if l > 0.0 {
            (-dy / l, dx / l)
        } else {
            (0.0, 0.0)
        }
    };
    (0..n)
        .map(|k| {
            let (p, q, r) = (poly[(k + n - 1) % n], poly[k], poly[(k + 1) % n]);
            let (n1, n2) = (normal(p, q), normal(q, r));
            let s = 1.0 + n1.0 * n2.0 + n1.1 * n2.1;
            if s < 1e-6 {
                return q;
            }
            (q.0 + d * (n1.0 + n2.0) / s, q.1 + d * (n1.1 + n2.1) / s)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(o: &[(f64, f64)]) -> f64 {
        crate::geometry::signed_area(o)
    }

    #[test]
    fn outlines_are_the_exact_projections() {
        let sphere = Shape3::Sphere {
            center: vec3(0.1, 0.2, 0.3),
            radius: 0.5,
        };
        let s = &Solid::of(std::slice::from_ref(&sphere))[0];
        let o = s.outline([0, 2], 1e-3);
        assert!(
            (area(&o) - std::f64::consts::PI * 0.25).abs() < 1e-4,
            "{}",
            area(&o)
        );
        assert!(o
            .iter()
            .all(|p| ((p.0 - 0.1).hypot(p.1 - 0.3) - 0.5).abs() < 1e-9));
        // A unit cube turned 45° about z: its top view is a square of side 1 turned 45°, its
        // front view a rectangle √2 wide and 1 high.
        let cube = Shape3::rounded_box(
            Vec3::zeros(),
            vec3(0.5, 0.5, 0.5),
            vec3(0.0, 0.0, std::f64::consts::FRAC_PI_4),
            0.0,
        );
        let s = &Solid::of(&[cube])[0];
        assert_eq!(s.corners().len(), 8);
        assert!((area(&s.outline([0, 1], 1e-3)) - 1.0).abs() < 1e-12);
        let front = s.outline([0, 2], 1e-3);
        assert_eq!(front.len(), 4);
        assert!((area(&front) - 2f64.sqrt()).abs() < 1e-12);
        // A capsule along x seen from above: a stadium.
        let cap = Shape3::Capsule {
            a: vec3(0.0, 0.0, 0.0),
            b: vec3(1.0, 0.0, 0.5),
            radius: 0.1,
        };
        let s = &Solid::of(&[cap])[0];
        assert_eq!(s.corners().len(), 2);
        let want = 1.0 * 0.2 + std::f64::consts::PI * 0.01;
        assert!((area(&s.outline([0, 1], 1e-4)) - want).abs() < 1e-4);
    }

    #[test]
    fn meshes_lie_on_the_surface_and_face_out() {
        let shapes = [
            Shape3::Sphere {
                center: vec3(0.0, 0.0, 1.0),
                radius: 0.3,
            },
            Shape3::Capsule {
                a: vec3(0.0, 0.0, 0.0),
                b: vec3(0.3, 0.4, 0.0),
                radius: 0.05,
            },
            Shape3::rounded_box(
                vec3(1.0, 0.0, 0.0),
                vec3(0.2, 0.1, 0.05),
                vec3(0.3, -0.2, 0.7),
                0.02,
            ),
            Shape3::rounded_box(Vec3::zeros(), vec3(0.2, 0.1, 0.05), Vec3::zeros(), 0.0),
        ];
        for (s, shape) in Solid::of(&shapes).iter().zip(&shapes) {
            let mesh = s.mesh(3);
            assert!(mesh.len() >= 6, "{}", mesh.len());
            let mut total = 0.0;
            for q in &mesh {
                for c in q.corners {
                    assert!(shape.signed_distance(c).abs() < 1e-9, "{c:?}");
                }
                let mid = (q.corners[0] + q.corners[2]) / 2.0;
                let out = shape.gradient(mid).1;
                assert!(q.normal.dot(&out) > 0.5, "{:?} vs {out:?}", q.normal);
                total += 0.5
                    * (q.corners[2] - q.corners[0])
                        .cross(&(q.corners[3] - q.corners[1]))
                        .norm();
            }
            // The mesh's area is near the surface's (a chord mesh lies inside it).
            let (lo, hi) = shape.aabb();
            assert!(total > 0.0 && total < 2.0 * 6.0 * (hi - lo).norm_squared());
        }
        // A sphere's mesh area is within 3 % of 4πr².
        let s = &Solid::of(&shapes[..1])[0];
        let a: f64 = s
            .mesh(4)
            .iter()
            .map(|q| {
                0.5 * (q.corners[2] - q.corners[0])
                    .cross(&(q.corners[3] - q.corners[1]))
                    .norm()
            })
            .sum();
        let want = 4.0 * std::f64::consts::PI * 0.09;
        assert!((a / want - 1.0).abs() < 0.03, "{a} vs {want}");
    }

    #[test]
    fn groups_give_their_members_and_bad_kinds_are_named() {
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../scenarios/space/fig05-3d.toml"
        ))
        .unwrap();
        let spec = forcenav_sim::scenario::apply_overrides(&text, &[]).unwrap();
        let solids = Solid::of(&obstacles(&spec).unwrap());
        assert_eq!(solids.len(), 4);
        assert_eq!(
            solids.iter().map(|s| s.obstacle).collect::<Vec<_>>(),
            [0, 1, 1, 1]
        );
        let planar = forcenav_sim::scenario::apply_overrides(
            forcenav_sim::scenario::builtin("fig05-disk-pi").unwrap(),
            &[],
        )
        .unwrap();
        let e = obstacles(&planar).unwrap_err();
        assert!(
            e.contains("world.obstacles[0]") && e.contains("disk"),
            "{e}"
        );
    }

    #[test]
    fn hull_and_inset() {
        let h = convex_hull(vec![
            (0.0, 0.0),
            (1.0, 0.0),
            (0.5, 0.5),
            (1.0, 1.0),
            (0.0, 1.0),
            (0.5, 0.0),
        ]);
        assert_eq!(h, vec![(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]);
        let i = inset(&h, 0.1);
        assert!((area(&i) - 0.64).abs() < 1e-12, "{i:?}");
        assert!((i[0].0 - 0.1).abs() < 1e-12 && (i[0].1 - 0.1).abs() < 1e-12);
    }
}
