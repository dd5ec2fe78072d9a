//! Obstacle outlines for drawing: shapes → closed polygons.
//!
//! Disks, capsules and rounded boxes are outlined exactly (vertices on the true boundary,
//! chords no longer than the resolution); a smooth union is outlined by marching squares on
//! its signed distance, each vertex then projected onto the zero level set by Newton steps,
//! so every vertex lies on the true surface to rounding.
//!
//! What it is not: the simulator's geometry (it calls `forcenav_sim`'s shapes for the signed
//! distance) and no drawing (the figures and the animation fill these outlines).

use std::collections::HashMap;
use std::f64::consts::{FRAC_PI_2, PI};

use forcenav_sim::scenario::ObstacleSpec;
use forcenav_sim::world::shapes::{PointQuery, Shape};

/// A closed outline: vertices in order, the last joined back to the first (not repeated).
pub type Outline = Vec<(f64, f64)>;

/// The simulator's shape of an obstacle of a scenario file (`ObstacleSpec::to_shape`, the
/// conversion `forcenav_sim`'s compile step uses).
pub fn shape_of(spec: &ObstacleSpec) -> Shape {
    spec.to_shape()
}

/// Signed distance of `shape` at (x, y).
pub fn sdf(shape: &Shape, x: f64, y: f64) -> f64 {
    shape.signed_distance([x, y].into())
}

/// Number of chords for an arc of `angle` rad and radius `r` at chord length ≤ `res`,
/// at least `min` (so that small disks stay round).
fn arc_segments(angle: f64, r: f64, res: f64, min: usize) -> usize {
    let n = if res > 0.0 && r > 0.0 {
        (angle * r / res).ceil() as usize
    } else {
        0
    };
    n.clamp(min, 100_000)
}

/// Appends the arc of radius `r` about `c` from angle `a0` to `a0 + sweep` (inclusive of
/// the start, exclusive of the end) to `out`.
fn push_arc(out: &mut Outline, c: (f64, f64), r: f64, a0: f64, sweep: f64, n: usize) {
    for k in 0..n {
        let a = a0 + sweep * k as f64 / n as f64;
        out.push((c.0 + r * a.cos(), c.1 + r * a.sin()));
    }
}

/// Closed outlines of `shape`, counter-clockwise, with chords of at most about
/// `resolution` metres (a disk always gets at least 64 vertices).
///
/// A disk, capsule or rounded box gives one outline whose vertices lie exactly on the
/// boundary. A smooth union is traced by marching squares on a grid of spacing
/// `resolution` over its bounding box, each vertex refined onto the zero level set of the
/// signed distance; it gives one outline per connected boundary curve (an obstacle with a
/// hole gives the hole as a second outline, clockwise). An empty union gives none.
pub fn polygonize(shape: &Shape, resolution: f64) -> Vec<Outline> {
    match shape {
        Shape::Disk { center, radius } => {
            let n = arc_segments(2.0 * PI, *radius, resolution, 64);
            let mut out = Vec::with_capacity(n);
            push_arc(&mut out, (center.x, center.y), *radius, 0.0, 2.0 * PI, n);
            vec![out]
        }
        Shape::Capsule { a, b, radius } => {
            let (ax, ay, bx, by) = (a.x, a.y, b.x, b.y);
            let dir = (by - ay).atan2(bx - ax);
            let n = arc_segments(PI, *radius, resolution, 32);
            let mut out = Vec::with_capacity(2 * n + 2);
            // Around b from −90° to +90° of the axis, then around a.
            push_arc(&mut out, (bx, by), *radius, dir - FRAC_PI_2, PI, n);
            push_arc(&mut out, (ax, ay), *radius, dir + FRAC_PI_2, PI, n);
            vec![out]
        }
        Shape::RoundedBox {
            center,
            half_extents,
            angle,
            radius,
        } => {
            let (s, c) = angle.sin_cos();
            let (hx, hy) = (half_extents.x, half_extents.y);
            let corners = [(hx, -hy), (hx, hy), (-hx, hy), (-hx, -hy)];
            let n = if *radius > 0.0 {
                arc_segments(FRAC_PI_2, *radius, resolution, 8)
            } else {
                1
            };
            let mut local = Vec::with_capacity(4 * n);
            for (k, corner) in corners.iter().enumerate() {
                let a0 = -FRAC_PI_2 + k as f64 * FRAC_PI_2;
                if *radius > 0.0 {
                    // Quarter arc about the inner corner, both ends included.
                    for i in 0..=n {
                        let a = a0 + FRAC_PI_2 * i as f64 / n as f64;
                        local.push((corner.0 + radius * a.cos(), corner.1 + radius * a.sin()));
                    }
                } else {
                    local.push(*corner);
                }
            }
            let out = local
                .into_iter()
                .map(|(x, y)| (center.x + c * x - s * y, center.y + s * x + c * y))
                .collect();
            vec![out]
        }
        Shape::SmoothUnion { members, .. } => {
            if members.is_empty() {
                return Vec::new();
            }
            let (lo, hi) = shape.aabb();
            if !(lo.x.is_finite() && lo.y.is_finite() && hi.x.is_finite() && hi.y.is_finite()) {
                return Vec::new();
            }
            let size = (hi.x - lo.x).max(hi.y - lo.y).max(1e-12);
            // At most ~4 M grid nodes whatever the resolution asked for.
            let h = resolution.max(size / 2000.0).max(1e-9);
            marching_squares(
                shape,
                (lo.x - 2.0 * h, lo.y - 2.0 * h),
                (hi.x + 2.0 * h, hi.y + 2.0 * h),
                h,
            )
        }
    }
}

/// Moves (x, y) onto the zero level set of `shape` by Newton steps along the gradient.
fn refine(shape: &Shape, mut p: (f64, f64), h: f64) -> (f64, f64) {
    let start = p;
    for _ in 0..8 {
        let (d, g) = shape.gradient([p.0, p.1].into());
        let g2 = g.x * g.x + g.y * g.y;
        if !d.is_finite() || g2 < 1e-12 {
            break;
        }
        if d.abs() < 1e-13 {
            break;
        }
        p = (p.0 - d * g.x / g2, p.1 - d * g.y / g2);
    }
    // A vertex must not wander away from its cell (a vanishing gradient in a blend region).
    if (p.0 - start.0).hypot(p.1 - start.1) > 2.0 * h
        || sdf(shape, p.0, p.1).abs() > sdf(shape, start.0, start.1).abs()
    {
        start
    } else {
        p
    }
}

/// Contours `sdf = 0` of `shape` on the grid of spacing `h` over [lo, hi] (whose border must
/// be outside the shape), as closed loops (outer boundaries counter-clockwise).
fn marching_squares(shape: &Shape, lo: (f64, f64), hi: (f64, f64), h: f64) -> Vec<Outline> {
    let nx = ((hi.0 - lo.0) / h).ceil() as usize + 1;
    let ny = ((hi.1 - lo.1) / h).ceil() as usize + 1;
    let node = |i: usize, j: usize| (lo.0 + i as f64 * h, lo.1 + j as f64 * h);
    let mut v = vec![0.0; nx * ny];
    for j in 0..ny {
        for i in 0..nx {
            let (x, y) = node(i, j);
            v[j * nx + i] = sdf(shape, x, y);
        }
    }
    let val = |i: usize, j: usize| v[j * nx + i];
    // Edge ids: horizontal edge from node (i, j) to (i+1, j) is 2·(j·nx + i), vertical edge
    // from (i, j) to (i, j+1) is 2·(j·nx + i) + 1.
    let h_edge = |i: usize, j: usize| 2 * (j * nx + i);
    let v_edge = |i: usize, j: usize| 2 * (j * nx + i) + 1;
    let mut points: HashMap<usize, (f64, f64)> = HashMap::new();
    let mut point = |id: usize| -> (f64, f64) {
        *points.entry(id).or_insert_with(|| {
            let k = id / 2;
            let (i, j) = (k % nx, k / nx);
            let (i2, j2) = if id.is_multiple_of(2) {
                (i + 1, j)
            } else {
                (i, j + 1)
            };
            let (a, b) = (val(i, j), val(i2, j2));
            let s = if a != b { a / (a - b) } else { 0.5 };
            let (p0, p1) = (node(i, j), node(i2, j2));
            let p = (p0.0 + s * (p1.0 - p0.0), p0.1 + s * (p1.1 - p0.1));
            refine(shape, p, h)
        })
    };
    // Directed segments with the inside on the left: walking them gives counter-clockwise
    // outer boundaries.
    let mut next: HashMap<usize, usize> = HashMap::new();
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            // Corners counter-clockwise: (i,j), (i+1,j), (i+1,j+1), (i,j+1); inside = sdf < 0.
            let c = [val(i, j), val(i + 1, j), val(i + 1, j + 1), val(i, j + 1)];
            let inside = c.map(|d| d < 0.0);
            // Edges counter-clockwise: bottom, right, top, left (edge k joins corner k, k+1).
            let e = [
                h_edge(i, j),
                v_edge(i + 1, j),
                h_edge(i, j + 1),
                v_edge(i, j),
            ];
            // Where the contour leaves the cell's inside corners going counter-clockwise round
            // the cell (corner k inside, k+1 outside) a segment starts; where it re-enters
            // (corner k outside, k+1 inside) one ends. Running from the first kind to the
            // second keeps the inside on the left.
            let starts: Vec<usize> = (0..4)
                .filter(|&k| inside[k] && !inside[(k + 1) % 4])
                .collect();
            let ends: Vec<usize> = (0..4)
                .filter(|&k| !inside[k] && inside[(k + 1) % 4])
                .collect();
            match (starts.len(), ends.len()) {
                (0, 0) => {}
                (1, 1) => {
                    next.insert(e[starts[0]], e[ends[0]]);
                }
                (2, 2) => {
                    // Saddle: the centre value decides whether the two inside corners connect
                    // (each outside corner cut off alone: turn to the next edge) or not (each
                    // inside corner cut off alone: turn back to the previous edge).
                    let (x0, y0) = node(i, j);
                    let centre_inside = sdf(shape, x0 + 0.5 * h, y0 + 0.5 * h) < 0.0;
                    for &k in &starts {
                        let to = if centre_inside {
                            (k + 1) % 4
                        } else {
                            (k + 3) % 4
                        };
                        next.insert(e[k], e[to]);
                    }
                }
                _ => unreachable!("a square has an even number of sign changes"),
            }
        }
    }
    // Walk the loops.
    let mut loops = Vec::new();
    let mut keys: Vec<usize> = next.keys().copied().collect();
    keys.sort_unstable();
    let mut used = std::collections::HashSet::new();
    for start in keys {
        if used.contains(&start) {
            continue;
        }
        let mut outline = Vec::new();
        let mut cur = start;
        loop {
            if !used.insert(cur) {
                break;
            }
            outline.push(point(cur));
            match next.get(&cur) {
                Some(&n) => cur = n,
                None => break,
            }
        }
        if outline.len() >= 3 {
            loops.push(outline);
        }
    }
    loops
}

/// Signed area of a closed outline (m², positive when counter-clockwise).
pub fn signed_area(outline: &[(f64, f64)]) -> f64 {
    let n = outline.len();
    let mut a = 0.0;
    for k in 0..n {
        let (x0, y0) = outline[k];
        let (x1, y1) = outline[(k + 1) % n];
        a += x0 * y1 - x1 * y0;
    }
    0.5 * a
}

#[cfg(test)]
mod tests {
    use super::*;

    fn capsule(a: [f64; 2], b: [f64; 2], r: f64) -> Shape {
        Shape::Capsule {
            a: a.into(),
            b: b.into(),
            radius: r,
        }
    }

    #[test]
    fn disk_area_within_one_percent() {
        let r = 0.035;
        let d = Shape::Disk {
            center: [0.535, 0.36].into(),
            radius: r,
        };
        for res in [1e-2, 1e-3, 1e-4] {
            let p = polygonize(&d, res);
            assert_eq!(p.len(), 1);
            let a = signed_area(&p[0]);
            let exact = PI * r * r;
            assert!(
                (a - exact).abs() < 0.01 * exact,
                "res {res}: {a} vs {exact}"
            );
            for &(x, y) in &p[0] {
                assert!(sdf(&d, x, y).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn capsule_area_is_a_stadium() {
        let (r, l) = (0.01, 0.12);
        let c = capsule([0.32, 0.55], [0.32 + l * 0.6, 0.55 + l * 0.8], r);
        let p = polygonize(&c, 5e-4);
        assert_eq!(p.len(), 1);
        let a = signed_area(&p[0]);
        let exact = 2.0 * r * l + PI * r * r;
        assert!((a - exact).abs() < 0.01 * exact, "{a} vs {exact}");
        for &(x, y) in &p[0] {
            assert!(sdf(&c, x, y).abs() < 1e-12);
        }
    }

    #[test]
    fn rounded_box_area() {
        let (hx, hy, r) = (0.1, 0.05, 0.02);
        let b = Shape::RoundedBox {
            center: [0.1, -0.2].into(),
            half_extents: [hx, hy].into(),
            angle: 0.3,
            radius: r,
        };
        let p = polygonize(&b, 1e-3);
        let a = signed_area(&p[0]);
        let exact = 4.0 * hx * hy + 2.0 * r * 2.0 * (hx + hy) + PI * r * r;
        assert!((a - exact).abs() < 0.01 * exact, "{a} vs {exact}");
        for &(x, y) in &p[0] {
            assert!(sdf(&b, x, y).abs() < 1e-12);
        }
        let sharp = Shape::RoundedBox {
            center: [0.0, 0.0].into(),
            half_extents: [hx, hy].into(),
            angle: 0.0,
            radius: 0.0,
        };
        let p = polygonize(&sharp, 1e-3);
        assert_eq!(p[0].len(), 4);
        assert!((signed_area(&p[0]) - 4.0 * hx * hy).abs() < 1e-15);
    }

    #[test]
    fn smooth_union_outline_lies_on_the_surface() {
        // The Π of fig05.
        let pi = Shape::SmoothUnion {
            members: vec![
                capsule([0.32, 0.55], [0.44, 0.55], 0.01),
                capsule([0.32, 0.66], [0.44, 0.66], 0.01),
                capsule([0.44, 0.55], [0.44, 0.66], 0.01),
            ],
            blend: 0.01,
        };
        let res = 5e-4;
        let p = polygonize(&pi, res);
        assert_eq!(p.len(), 1, "one connected outline");
        assert!(p[0].len() > 100);
        for &(x, y) in &p[0] {
            let d = sdf(&pi, x, y);
            assert!(d.abs() < res, "|sdf| = {d} at ({x}, {y})");
        }
        // Counter-clockwise, and about the area of the three capsules (overlaps and fillets
        // are small).
        let a = signed_area(&p[0]);
        let bars = 3.0 * (2.0 * 0.01 * 0.12) + PI * 0.01 * 0.01;
        assert!(a > 0.0 && (a - bars).abs() < 0.1 * bars, "{a} vs {bars}");
        // Chords about the grid spacing.
        for k in 0..p[0].len() {
            let (a, b) = (p[0][k], p[0][(k + 1) % p[0].len()]);
            assert!((a.0 - b.0).hypot(a.1 - b.1) < 2.0 * res);
        }
    }

    #[test]
    fn ring_gives_an_outer_outline_and_a_hole() {
        let s = 0.1;
        let ring = Shape::SmoothUnion {
            members: vec![
                capsule([-s, -s], [s, -s], 0.01),
                capsule([s, -s], [s, s], 0.01),
                capsule([s, s], [-s, s], 0.01),
                capsule([-s, s], [-s, -s], 0.01),
            ],
            blend: 0.005,
        };
        let p = polygonize(&ring, 1e-3);
        assert_eq!(p.len(), 2);
        let mut areas: Vec<f64> = p.iter().map(|o| signed_area(o)).collect();
        areas.sort_by(f64::total_cmp);
        assert!(areas[0] < 0.0 && areas[1] > 0.0, "{areas:?}");
        assert!(
            (areas[1] - 0.22 * 0.22).abs() < 0.01 * 0.22 * 0.22,
            "{areas:?}"
        );
    }

    #[test]
    fn disjoint_members_and_saddles() {
        // Two disks touching diagonally across grid cells exercise the saddle cases.
        let u = Shape::SmoothUnion {
            members: vec![
                Shape::Disk {
                    center: [0.0, 0.0].into(),
                    radius: 0.05,
                },
                Shape::Disk {
                    center: [0.2, 0.0].into(),
                    radius: 0.05,
                },
            ],
            blend: 0.0,
        };
        let p = polygonize(&u, 2e-3);
        assert_eq!(p.len(), 2);
        for o in &p {
            let a = signed_area(o);
            assert!((a - PI * 0.0025).abs() < 0.01 * PI * 0.0025, "{a}");
        }
        let empty = Shape::SmoothUnion {
            members: vec![],
            blend: 0.01,
        };
        assert!(polygonize(&empty, 1e-3).is_empty());
    }

    #[test]
    fn spec_conversion_matches_the_simulator() {
        let spec = forcenav_sim::Spec::from_toml(
            forcenav_sim::scenario::builtin("fig05-disk-pi").unwrap(),
        )
        .unwrap();
        let model = spec.compile().unwrap();
        for (o, s) in spec.world.obstacles.iter().zip(&model.world.obstacles) {
            assert_eq!(&shape_of(o), s);
        }
    }
}
