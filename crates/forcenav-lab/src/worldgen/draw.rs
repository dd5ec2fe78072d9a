//! The generator's random draws and plane geometry, in IEEE-exact arithmetic only.
//!
//! Every number a generated world contains is computed from the ChaCha8 stream with `+`, `−`,
//! `×`, `÷` and `sqrt` (each correctly rounded by IEEE 754, so the same on every platform) and
//! then rounded to 0.1 mm ([`q`]): no `sin`, `cos`, `exp` or `atan2`, whose last bits differ
//! between libms. Directions are random unit vectors normalised with `sqrt`, rotations by
//! fixed angles use exact `(cos, sin)` pairs built from `sqrt` (`rotation`), and uniform
//! draws take 53 bits of one `u64` (`Draw::u01`) instead of a distribution whose algorithm
//! could change with a `rand` release.
//!
//! What it is not: the choice of shapes (`families`) or the checks (`reach`).

use forcenav_control::math::{vec2, Vec2};
use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use forcenav_sim::scenario::ObstacleSpec;

/// Steps per metre (or per radian) of every emitted number: 10⁴, a resolution of 0.1 mm.
pub const STEPS_PER_UNIT: f64 = 1e4;

/// `x` rounded to a multiple of 1/[`STEPS_PER_UNIT`] (`-0.0` becomes `0.0`).
///
/// `(x · 10⁴).round() / 10⁴`: the product, `round` and the division are exact IEEE operations,
/// so the result is the same `f64` on every platform, the nearest to a 4-decimal number, and
/// it prints as one (`0.1234`).
pub fn q(x: f64) -> f64 {
    (x * STEPS_PER_UNIT).round() / STEPS_PER_UNIT + 0.0
}

/// `v` with both coordinates rounded by [`q`].
pub(crate) fn qv(v: Vec2) -> Vec2 {
    vec2(q(v.x), q(v.y))
}

/// The seeded stream every draw of one world comes from.
pub(crate) struct Draw {
    rng: ChaCha8Rng,
}

impl Draw {
    /// The stream of world seed `seed`.
    pub(crate) fn new(seed: u64) -> Draw {
        Draw {
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    /// Uniform in `[0, 1)`: the top 53 bits of one `u64`, times 2⁻⁵³ (exact).
    pub(crate) fn u01(&mut self) -> f64 {
        (self.rng.next_u64() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
    }

    /// Uniform in `[a, b)`.
    pub(crate) fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.u01()
    }

    /// Uniform integer in `0..n` (`n ≥ 1`), by the multiply-shift of one `u64` (bias < 2⁻⁵⁰).
    pub(crate) fn below(&mut self, n: u32) -> u32 {
        ((u128::from(self.rng.next_u64()) * u128::from(n)) >> 64) as u32
    }

    /// Uniform integer in `lo..=hi`.
    pub(crate) fn int(&mut self, lo: u32, hi: u32) -> u32 {
        lo + self.below(hi - lo + 1)
    }

    /// `true` with probability `p`.
    pub(crate) fn chance(&mut self, p: f64) -> bool {
        self.u01() < p
    }

    /// `+1.0` or `−1.0`, each with probability ½.
    pub(crate) fn sign(&mut self) -> f64 {
        if self.below(2) == 0 {
            1.0
        } else {
            -1.0
        }
    }

    /// Uniform in the disk of radius `r` centred at the origin (rejection from the square).
    pub(crate) fn in_disk(&mut self, r: f64) -> Vec2 {
        loop {
            let p = vec2(self.range(-1.0, 1.0), self.range(-1.0, 1.0));
            let n2 = p.x * p.x + p.y * p.y;
            if n2 <= 1.0 {
                return p * r;
            }
        }
    }

    /// A uniformly distributed unit vector: a point of the unit disk (rejection), normalised.
    pub(crate) fn unit(&mut self) -> Vec2 {
        loop {
            let p = vec2(self.range(-1.0, 1.0), self.range(-1.0, 1.0));
            let n2 = p.x * p.x + p.y * p.y;
            if n2 <= 1.0 && n2 > 1e-4 {
                return p / n2.sqrt();
            }
        }
    }
}

/// Euclidean length, `sqrt(x² + y²)`.
pub(crate) fn len(v: Vec2) -> f64 {
    (v.x * v.x + v.y * v.y).sqrt()
}

/// `v / |v|`.
pub(crate) fn unit(v: Vec2) -> Vec2 {
    v / len(v)
}

/// `v` turned by +90°.
pub(crate) fn perp(v: Vec2) -> Vec2 {
    vec2(-v.y, v.x)
}

/// `z` of `a × b`.
pub(crate) fn cross(a: Vec2, b: Vec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// `v` turned by the angle whose cosine and sine are `(c, s)`.
pub(crate) fn rotate(v: Vec2, (c, s): (f64, f64)) -> Vec2 {
    vec2(c * v.x - s * v.y, s * v.x + c * v.y)
}

/// `(cos, sin)` of 2π/m for the polygons the generator builds (m ∈ {3, 4, 6, 8, 12}), from
/// `sqrt` only.
pub(crate) fn rotation(m: u32) -> (f64, f64) {
    match m {
        3 => (-0.5, 3f64.sqrt() / 2.0),
        4 => (0.0, 1.0),
        6 => (0.5, 3f64.sqrt() / 2.0),
        8 => (0.5f64.sqrt(), 0.5f64.sqrt()),
        12 => (3f64.sqrt() / 2.0, 0.5),
        _ => panic!("no exact rotation by 2π/{m}"),
    }
}

/// Distance from `p` to the segment `a`–`b`.
pub(crate) fn point_segment(p: Vec2, a: Vec2, b: Vec2) -> f64 {
    let ab = b - a;
    let l2 = ab.x * ab.x + ab.y * ab.y;
    let t = if l2 > 0.0 {
        ((p - a).dot(&ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    len(p - (a + ab * t))
}

/// Distance between the segments `a`–`b` and `c`–`d` (0 when they cross).
pub(crate) fn segment_segment(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> f64 {
    let o1 = cross(b - a, c - a);
    let o2 = cross(b - a, d - a);
    let o3 = cross(d - c, a - c);
    let o4 = cross(d - c, b - c);
    if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
        return 0.0;
    }
    point_segment(a, c, d)
        .min(point_segment(b, c, d))
        .min(point_segment(c, a, b))
        .min(point_segment(d, a, b))
}

/// A disk with rounded numbers.
pub(crate) fn disk(center: Vec2, radius: f64) -> ObstacleSpec {
    let c = qv(center);
    ObstacleSpec::Disk {
        center: [c.x, c.y],
        radius: q(radius),
    }
}

/// A capsule with rounded numbers.
pub(crate) fn capsule(a: Vec2, b: Vec2, radius: f64) -> ObstacleSpec {
    let (a, b) = (qv(a), qv(b));
    ObstacleSpec::Capsule {
        a: vec![a.x, a.y],
        b: vec![b.x, b.y],
        radius: q(radius),
    }
}

/// A rounded box with rounded numbers (`angle` in radians, itself drawn, never computed).
pub(crate) fn rounded_box(center: Vec2, half: Vec2, angle: f64, radius: f64) -> ObstacleSpec {
    let (c, h) = (qv(center), qv(half));
    ObstacleSpec::RoundedBox {
        center: [c.x, c.y],
        half_extents: [h.x, h.y],
        angle: q(angle),
        radius: q(radius),
    }
}

/// A smooth-union group with a rounded blend.
pub(crate) fn group(blend: f64, members: Vec<ObstacleSpec>) -> ObstacleSpec {
    ObstacleSpec::Group {
        blend: q(blend),
        members,
    }
}

/// The emitted segment of a capsule spec (`a`, `b`, radius).
pub(crate) fn capsule_parts(o: &ObstacleSpec) -> Option<(Vec2, Vec2, f64)> {
    match o {
        ObstacleSpec::Capsule { a, b, radius } => {
            Some((vec2(a[0], a[1]), vec2(b[0], b[1]), *radius))
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding_is_to_a_tenth_of_a_millimetre_and_prints_short() {
        assert_eq!(q(0.123_456), 0.1235);
        assert_eq!(q(-0.000_01), 0.0);
        assert!(q(-0.000_01).is_sign_positive());
        assert_eq!(format!("{}", q(0.3 + 1e-9)), "0.3");
        assert_eq!(format!("{}", q(-0.123_456)), "-0.1235");
    }

    #[test]
    fn exact_rotations_close_the_polygon() {
        for m in [3, 4, 6, 8, 12] {
            let r = rotation(m);
            let mut v = vec2(1.0, 0.0);
            for _ in 0..m {
                v = rotate(v, r);
            }
            assert!(len(v - vec2(1.0, 0.0)) < 1e-14, "m = {m}: {v:?}");
        }
    }

    #[test]
    fn draws_are_in_range_and_units_are_unit() {
        let mut d = Draw::new(3);
        for _ in 0..1000 {
            let u = d.u01();
            assert!((0.0..1.0).contains(&u));
            assert!(d.below(7) < 7);
            let k = d.int(3, 12);
            assert!((3..=12).contains(&k));
            assert!((len(d.unit()) - 1.0).abs() < 1e-15);
            assert!(len(d.in_disk(0.5)) <= 0.5);
        }
    }

    #[test]
    fn segment_distances() {
        let (a, b) = (vec2(0.0, 0.0), vec2(1.0, 0.0));
        assert_eq!(point_segment(vec2(0.5, 2.0), a, b), 2.0);
        assert_eq!(point_segment(vec2(-3.0, 4.0), a, b), 5.0);
        assert_eq!(segment_segment(a, b, vec2(2.0, 0.0), vec2(3.0, 0.0)), 1.0);
        assert_eq!(segment_segment(a, b, vec2(0.5, -1.0), vec2(0.5, 1.0)), 0.0);
        assert_eq!(segment_segment(a, b, vec2(0.5, 0.5), vec2(0.7, 3.0)), 0.5);
    }
}
