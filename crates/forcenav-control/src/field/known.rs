//! The robot's known map as shapes: signed distance and its gradient to every kind of
//! obstacle a world can hold (point, disk, capsule, rounded box, smooth-union group).
//!
//! What it is for: the potential-field baseline ([`crate::baselines::potential`]) repels from
//! the distance to each *known* shape, so its map must be able to hold whatever the world
//! holds (a benchmark copies the world into `field.known`; the map is then the controller's
//! own data, and the controller still reads no simulator geometry). The formulas are the
//! exact Euclidean signed distances of the shapes (a smooth union's is the polynomial smooth
//! minimum of its members', as the simulator defines the union's surface), written here
//! again because the controller crate depends on no simulator.
//!
//! What it is not: the obstacle terms β of the navigation function (5) — those are
//! [`super::beta`]'s, for points and disks only — and it is never the true world.
//! Nothing here allocates per query.

use crate::math::{rot90, vec2, Vec2};

/// One shape of the robot's known map.
#[derive(Clone, Debug, PartialEq)]
pub enum KnownShape {
    /// A point (distance to it).
    Point {
        /// Position (m).
        center: Vec2,
    },
    /// A disk.
    Disk {
        /// Centre (m).
        center: Vec2,
        /// Radius (m).
        radius: f64,
    },
    /// The points within `radius` of the segment a–b.
    Capsule {
        /// End a (m).
        a: Vec2,
        /// End b (m).
        b: Vec2,
        /// Radius (m).
        radius: f64,
    },
    /// The points within `radius` of a box of half extents `half_extents` rotated by `angle`.
    RoundedBox {
        /// Centre (m).
        center: Vec2,
        /// Half extents of the inner box (m), before the rotation.
        half_extents: Vec2,
        /// Rotation, counter-clockwise (rad).
        angle: f64,
        /// Corner radius (m).
        radius: f64,
    },
    /// The polynomial smooth union of its members with blend width `blend` (m).
    Group {
        /// Members (not groups).
        members: Vec<KnownShape>,
        /// Blend width k of the smooth minimum (m); 0 is the plain union.
        blend: f64,
    },
}

/// Polynomial smooth minimum of `a` and `b` with width `k`, and the weight of `b` in the
/// gradient (the simulator's `smooth_min`: same formula, same values).
#[inline]
fn smooth_min(a: f64, b: f64, k: f64) -> (f64, f64) {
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

#[inline]
fn sign(x: f64) -> f64 {
    if x < 0.0 {
        -1.0
    } else {
        1.0
    }
}

/// Distance to the segment a–b and the unit direction from its closest point to `p`.
#[inline]
fn segment(p: Vec2, a: Vec2, b: Vec2) -> (f64, Vec2) {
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
        (0.0, vec2(1.0, 0.0))
    }
}

impl KnownShape {
    /// Signed distance from `p` to the shape (m, < 0 inside) and its gradient (a unit vector
    /// except for a group, where its norm is ≤ 1).
    ///
    /// ```
    /// use forcenav_control::field::KnownShape;
    /// use forcenav_control::math::vec2;
    /// let wall = KnownShape::Capsule { a: vec2(0.0, 0.0), b: vec2(1.0, 0.0), radius: 0.05 };
    /// let (d, g) = wall.distance(vec2(0.5, 0.25));
    /// assert!((d - 0.2).abs() < 1e-15 && g == vec2(0.0, 1.0));
    /// ```
    pub fn distance(&self, p: Vec2) -> (f64, Vec2) {
        match self {
            KnownShape::Point { center } => {
                let v = p - center;
                let n = v.norm();
                (n, if n > 0.0 { v / n } else { vec2(1.0, 0.0) })
            }
            KnownShape::Disk { center, radius } => {
                let v = p - center;
                let n = v.norm();
                (n - radius, if n > 0.0 { v / n } else { vec2(1.0, 0.0) })
            }
            KnownShape::Capsule { a, b, radius } => {
                let (n, g) = segment(p, *a, *b);
                (n - radius, g)
            }
            KnownShape::RoundedBox {
                center,
                half_extents,
                angle,
                radius,
            } => {
                let (s, c) = angle.sin_cos();
                let d = p - center;
                let local = vec2(c * d.x + s * d.y, -s * d.x + c * d.y);
                let q = vec2(
                    local.x.abs() - half_extents.x,
                    local.y.abs() - half_extents.y,
                );
                let (dist, gl) = if q.x > 0.0 || q.y > 0.0 {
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
                (dist, vec2(c * gl.x - s * gl.y, s * gl.x + c * gl.y))
            }
            KnownShape::Group { members, blend } => {
                let mut it = members.iter();
                let Some(first) = it.next() else {
                    return (f64::INFINITY, Vec2::zeros());
                };
                let (mut d, mut g) = first.distance(p);
                for m in it {
                    let (dm, gm) = m.distance(p);
                    let (ds, w) = smooth_min(d, dm, *blend);
                    g = g * (1.0 - w) + gm * w;
                    d = ds;
                }
                (d, g)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn numeric(s: &KnownShape, p: Vec2) -> Vec2 {
        let h = 1e-7;
        vec2(
            (s.distance(p + vec2(h, 0.0)).0 - s.distance(p - vec2(h, 0.0)).0) / (2.0 * h),
            (s.distance(p + vec2(0.0, h)).0 - s.distance(p - vec2(0.0, h)).0) / (2.0 * h),
        )
    }

    #[test]
    fn distances_of_each_shape_at_known_points() {
        let disk = KnownShape::Disk {
            center: vec2(1.0, 0.0),
            radius: 0.5,
        };
        assert!((disk.distance(vec2(2.0, 0.0)).0 - 0.5).abs() < 1e-15);
        assert!((disk.distance(vec2(1.0, 0.25)).0 + 0.25).abs() < 1e-15);
        let b = KnownShape::RoundedBox {
            center: vec2(0.0, 0.0),
            half_extents: vec2(0.2, 0.1),
            angle: std::f64::consts::FRAC_PI_2,
            radius: 0.01,
        };
        // Rotated by 90°: the long side is along y.
        assert!((b.distance(vec2(0.0, 0.5)).0 - 0.29).abs() < 1e-12);
        assert!((b.distance(vec2(0.5, 0.0)).0 - 0.39).abs() < 1e-12);
        let corner = b.distance(vec2(0.1 + 0.3, 0.2 + 0.4)).0;
        assert!((corner - 0.49).abs() < 1e-12, "{corner}");
        let g = KnownShape::Group {
            members: vec![
                disk.clone(),
                KnownShape::Point {
                    center: vec2(-1.0, 0.0),
                },
            ],
            blend: 0.0,
        };
        assert!((g.distance(vec2(-1.0, 0.3)).0 - 0.3).abs() < 1e-15);
    }

    #[test]
    fn gradients_match_central_differences_away_from_kinks() {
        let shapes = [
            KnownShape::Capsule {
                a: vec2(-0.3, 0.1),
                b: vec2(0.4, -0.2),
                radius: 0.02,
            },
            KnownShape::RoundedBox {
                center: vec2(0.1, 0.2),
                half_extents: vec2(0.15, 0.05),
                angle: 0.7,
                radius: 0.01,
            },
            KnownShape::Group {
                members: vec![
                    KnownShape::Disk {
                        center: vec2(0.0, 0.0),
                        radius: 0.1,
                    },
                    KnownShape::Disk {
                        center: vec2(0.15, 0.0),
                        radius: 0.1,
                    },
                ],
                blend: 0.05,
            },
        ];
        for s in &shapes {
            for k in 0..40 {
                let a = k as f64 * 0.157;
                let p = vec2(0.45 * a.cos(), 0.45 * a.sin());
                let (_, g) = s.distance(p);
                let n = numeric(s, p);
                assert!((g - n).norm() < 1e-6, "{s:?} at {p:?}: {g:?} vs {n:?}");
            }
        }
    }
}
