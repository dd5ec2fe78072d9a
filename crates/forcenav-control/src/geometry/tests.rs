//! Tests of the shapes: known values of every kind, the smooth union's corners, and
//! properties (gradients against central differences, the member cull bit for bit, boxes).

use super::kernels::{box_q, to_box_frame};
use super::*;
use crate::math::{vec2, Vec2};
use approx::assert_abs_diff_eq;
use proptest::prelude::*;
use std::f64::consts::{FRAC_PI_2, SQRT_2};

const TOL: f64 = 1e-12;

/// Closest point of the segment `a`–`b` to `p` (the textbook way, for the margins).
fn closest_on_segment(p: Vec2, a: Vec2, b: Vec2) -> Vec2 {
    let ab = b - a;
    let l2 = ab.norm_squared();
    let t = if l2 > 0.0 {
        ((p - a).dot(&ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    a + ab * t
}

fn assert_vec_eq(a: Vec2, b: Vec2, tol: f64) {
    assert!((a - b).norm() <= tol, "{a:?} != {b:?} (tol {tol})");
}

fn disk(cx: f64, cy: f64, r: f64) -> Shape {
    Shape::Disk {
        center: vec2(cx, cy),
        radius: r,
    }
}

fn capsule(a: Vec2, b: Vec2, r: f64) -> Shape {
    Shape::Capsule { a, b, radius: r }
}

fn rbox(center: Vec2, half: Vec2, angle: f64, r: f64) -> Shape {
    Shape::RoundedBox {
        center,
        half_extents: half,
        angle,
        radius: r,
    }
}

/// The L of the brief: two capsules meeting at a right angle at (0.45, 0.45).
fn l_shape() -> (Shape, Shape, Shape) {
    let c1 = capsule(vec2(0.45, 0.45), vec2(0.65, 0.45), 0.01);
    let c2 = capsule(vec2(0.45, 0.45), vec2(0.45, 0.30), 0.01);
    let u = Shape::SmoothUnion {
        members: vec![c1.clone(), c2.clone()],
        blend: 0.01,
    };
    (c1, c2, u)
}

// ---------------------------------------------------------------- smooth_min

#[test]
fn smooth_min_values_and_weights() {
    assert_eq!(smooth_min(0.0, 0.0, 1.0), (-0.25, 0.5));
    assert_eq!(smooth_min(0.0, 0.5, 1.0), (-0.0625, 0.25));
    assert_eq!(smooth_min(0.5, 0.0, 1.0), (-0.0625, 0.75));
    assert_eq!(smooth_min(0.0, 2.0, 1.0), (0.0, 0.0));
    assert_eq!(smooth_min(2.0, 0.0, 1.0), (0.0, 1.0));
    assert_eq!(smooth_min(0.0, 1.0, 1.0), (0.0, 0.0)); // exactly at the blend edge
    assert_eq!(smooth_min(1.0, 2.0, 0.0), (1.0, 0.0));
    assert_eq!(smooth_min(2.0, 1.0, -1.0), (1.0, 1.0));
    assert_eq!(smooth_min(2.0, 1.0, f64::NAN), (1.0, 1.0));
    assert_eq!(smooth_min(f64::INFINITY, 1.0, 0.5), (1.0, 1.0));
}

// ---------------------------------------------------------------- disk

#[test]
fn disk_known_values() {
    let d = disk(1.0, 2.0, 0.5);
    assert_eq!(d.signed_distance(vec2(1.0, 4.0)), 1.5);
    assert_eq!(d.signed_distance(vec2(4.0, 6.0)), 4.5);
    assert_eq!(d.signed_distance(vec2(1.0, 2.0)), -0.5);
    assert_eq!(d.signed_distance(vec2(1.0, 2.25)), -0.25);
    assert_eq!(d.signed_distance(vec2(1.5, 2.0)), 0.0);
    let pr = d.project(vec2(4.0, 6.0));
    assert_eq!(pr.signed_distance, 4.5);
    assert_vec_eq(pr.normal, vec2(0.6, 0.8), TOL);
    assert_vec_eq(pr.closest, vec2(1.3, 2.4), TOL);
    // Centre: +x by convention.
    let pr = d.project(vec2(1.0, 2.0));
    assert_eq!(pr.normal, vec2(1.0, 0.0));
    assert_eq!(pr.closest, vec2(1.5, 2.0));
    assert_eq!(d.aabb(), (vec2(0.5, 1.5), vec2(1.5, 2.5)));
    assert_eq!(d.kind(), "disk");
}

// ---------------------------------------------------------------- capsule

#[test]
fn capsule_known_values() {
    let c = capsule(vec2(0.0, 0.0), vec2(2.0, 0.0), 0.5);
    assert_eq!(c.signed_distance(vec2(1.0, 3.0)), 2.5); // beside the segment
    assert_eq!(c.signed_distance(vec2(-3.0, 4.0)), 4.5); // beyond end a
    assert_eq!(c.signed_distance(vec2(5.0, -4.0)), 4.5); // beyond end b
    assert_eq!(c.signed_distance(vec2(1.0, 0.25)), -0.25); // inside
    let pr = c.project(vec2(1.0, -3.0));
    assert_eq!(pr.signed_distance, 2.5);
    assert_eq!(pr.normal, vec2(0.0, -1.0));
    assert_eq!(pr.closest, vec2(1.0, -0.5));
    let pr = c.project(vec2(-3.0, 4.0));
    assert_vec_eq(pr.normal, vec2(-0.6, 0.8), TOL);
    assert_vec_eq(pr.closest, vec2(-0.3, 0.4), TOL);
    // On the segment: rot90(b − a) normalised.
    let pr = c.project(vec2(1.0, 0.0));
    assert_eq!(pr.signed_distance, -0.5);
    assert_eq!(pr.normal, vec2(0.0, 1.0));
    assert_eq!(pr.closest, vec2(1.0, 0.5));
    // Degenerate capsule (a == b) is a disk; at its centre, +x.
    let dc = capsule(vec2(1.0, 1.0), vec2(1.0, 1.0), 0.25);
    let pr = dc.project(vec2(1.0, 1.0));
    assert_eq!(pr.signed_distance, -0.25);
    assert_eq!(pr.normal, vec2(1.0, 0.0));
    assert_eq!(dc.signed_distance(vec2(1.0, 2.0)), 0.75);
    assert_eq!(c.aabb(), (vec2(-0.5, -0.5), vec2(2.5, 0.5)));
    assert_eq!(c.kind(), "capsule");
}

// ---------------------------------------------------------------- rounded box

#[test]
fn box_known_values_axis_aligned() {
    let b = rbox(vec2(1.0, 1.0), vec2(2.0, 1.0), 0.0, 0.0);
    // Face region.
    let pr = b.project(vec2(4.0, 1.0));
    assert_eq!(pr.signed_distance, 1.0);
    assert_eq!(pr.normal, vec2(1.0, 0.0));
    assert_eq!(pr.closest, vec2(3.0, 1.0));
    assert_eq!(b.signed_distance(vec2(1.0, -2.0)), 2.0);
    // Corner region.
    let pr = b.project(vec2(4.0, 3.0));
    assert_eq!(pr.signed_distance, SQRT_2);
    assert_vec_eq(pr.normal, vec2(1.0, 1.0) / SQRT_2, TOL);
    assert_vec_eq(pr.closest, vec2(3.0, 2.0), TOL);
    assert_eq!(b.signed_distance(vec2(-4.0, -4.0)), 5.0);
    // Inside: nearest face.
    let pr = b.project(vec2(1.0, 1.5));
    assert_eq!(pr.signed_distance, -0.5);
    assert_eq!(pr.normal, vec2(0.0, 1.0));
    assert_eq!(pr.closest, vec2(1.0, 2.0));
    let pr = b.project(vec2(-0.75, 1.0));
    assert_eq!(pr.signed_distance, -0.25);
    assert_eq!(pr.normal, vec2(-1.0, 0.0));
    assert_eq!(pr.closest, vec2(-1.0, 1.0));
    assert_eq!(b.signed_distance(vec2(1.0, 1.0)), -1.0);
    assert_eq!(b.aabb(), (vec2(-1.0, 0.0), vec2(3.0, 2.0)));
    assert_eq!(b.kind(), "rounded_box");
}

#[test]
fn box_known_values_rounded() {
    let b = rbox(vec2(1.0, 1.0), vec2(2.0, 1.0), 0.0, 0.25);
    assert_eq!(b.signed_distance(vec2(4.0, 1.0)), 0.75);
    assert_eq!(b.signed_distance(vec2(1.0, 1.5)), -0.75);
    assert_eq!(b.signed_distance(vec2(3.25, 1.0)), 0.0);
    let pr = b.project(vec2(4.0, 3.0));
    assert_abs_diff_eq!(pr.signed_distance, SQRT_2 - 0.25, epsilon = TOL);
    let c = 0.25 / SQRT_2;
    assert_vec_eq(pr.closest, vec2(3.0 + c, 2.0 + c), TOL);
    // Inside a rounded box the closest point is on the grown face.
    let pr = b.project(vec2(1.0, 1.5));
    assert_vec_eq(pr.closest, vec2(1.0, 2.25), TOL);
    let (lo, hi) = b.aabb();
    assert_vec_eq(lo, vec2(-1.25, -0.25), TOL);
    assert_vec_eq(hi, vec2(3.25, 2.25), TOL);
}

#[test]
fn box_known_values_rotated() {
    // Rotated by 90°: spans x ∈ [−1, 1], y ∈ [−2, 2] in the world.
    let b = rbox(vec2(0.0, 0.0), vec2(2.0, 1.0), FRAC_PI_2, 0.0);
    let pr = b.project(vec2(0.0, 3.0));
    assert_abs_diff_eq!(pr.signed_distance, 1.0, epsilon = TOL);
    assert_vec_eq(pr.normal, vec2(0.0, 1.0), TOL);
    assert_vec_eq(pr.closest, vec2(0.0, 2.0), TOL);
    let pr = b.project(vec2(3.0, 0.0));
    assert_abs_diff_eq!(pr.signed_distance, 2.0, epsilon = TOL);
    assert_vec_eq(pr.normal, vec2(1.0, 0.0), TOL);
    let pr = b.project(vec2(0.5, 0.0));
    assert_abs_diff_eq!(pr.signed_distance, -0.5, epsilon = TOL);
    assert_vec_eq(pr.normal, vec2(1.0, 0.0), TOL);
    assert_abs_diff_eq!(b.signed_distance(vec2(2.0, 3.0)), SQRT_2, epsilon = TOL);
    let (lo, hi) = b.aabb();
    assert_vec_eq(lo, vec2(-1.0, -2.0), TOL);
    assert_vec_eq(hi, vec2(1.0, 2.0), TOL);
    // 45°: a unit square becomes a diamond with vertices at distance √2 on the axes.
    let d = rbox(vec2(0.0, 0.0), vec2(1.0, 1.0), FRAC_PI_2 / 2.0, 0.0);
    assert_abs_diff_eq!(
        d.signed_distance(vec2(3.0, 0.0)),
        3.0 - SQRT_2,
        epsilon = TOL
    );
    assert_abs_diff_eq!(
        d.signed_distance(vec2(1.0, 1.0)),
        SQRT_2 - 1.0,
        epsilon = TOL
    );
}

#[test]
fn rotated_box_and_point_member_known_values() {
    // Rotated by 90°: the long side is along y.
    let b = rbox(vec2(0.0, 0.0), vec2(0.2, 0.1), FRAC_PI_2, 0.01);
    assert_abs_diff_eq!(b.signed_distance(vec2(0.0, 0.5)), 0.29, epsilon = TOL);
    assert_abs_diff_eq!(b.signed_distance(vec2(0.5, 0.0)), 0.39, epsilon = TOL);
    assert_abs_diff_eq!(
        b.signed_distance(vec2(0.1 + 0.3, 0.2 + 0.4)),
        0.49,
        epsilon = TOL
    );
    // A touched point of a known map is a disk of radius 0: the distance to the point, with
    // the same bits as the norm.
    let p = disk(-1.0, 0.0, 0.0);
    let q = vec2(-0.7, 0.4);
    assert_eq!(
        p.gradient(q).0.to_bits(),
        (q - vec2(-1.0, 0.0)).norm().to_bits()
    );
    let u = Shape::SmoothUnion {
        members: vec![disk(1.0, 0.0, 0.5), p],
        blend: 0.0,
    };
    assert_abs_diff_eq!(u.signed_distance(vec2(-1.0, 0.3)), 0.3, epsilon = 1e-15);
}

// ---------------------------------------------------------------- smooth union

#[test]
fn smooth_union_known_values() {
    let u = Shape::SmoothUnion {
        members: vec![disk(0.0, 0.0, 1.0), disk(3.0, 0.0, 1.0)],
        blend: 0.5,
    };
    // Far from the blend region: the plain union, exactly.
    assert_eq!(u.signed_distance(vec2(10.0, 0.0)), 6.0);
    assert_eq!(u.signed_distance(vec2(-2.0, 0.0)), 1.0);
    assert_eq!(u.signed_distance(vec2(0.0, 0.0)), -1.0);
    // Midway: a = b = 0.5 → 0.5 − k/4.
    assert_eq!(u.signed_distance(vec2(1.5, 0.0)), 0.375);
    // There the gradient vanishes (saddle): unnormalised zero, normal falls back to +x.
    let (d, g) = u.gradient(vec2(1.5, 0.0));
    assert_eq!(d, 0.375);
    assert_eq!(g, vec2(0.0, 0.0));
    assert_eq!(u.project(vec2(1.5, 0.0)).normal, vec2(1.0, 0.0));
    // Partial blend: a = 0.5, b = 0.75 → h = 0.5, d = 0.5 − 0.25·0.5/4.
    let q = vec2(1.5 - 0.125, 0.0); // a = 0.375, b = 0.625, |a − b| = 0.25
    assert_abs_diff_eq!(
        u.signed_distance(q),
        0.375 - 0.25 * 0.5 / 4.0,
        epsilon = TOL
    );
    let (_, g) = u.gradient(q);
    // w = h/2 = 0.25: ∇ = 0.75·(1, 0) + 0.25·(−1, 0).
    assert_vec_eq(g, vec2(0.5, 0.0), TOL);
    // Blend 0: plain union.
    let plain = Shape::SmoothUnion {
        members: vec![disk(0.0, 0.0, 1.0), disk(3.0, 0.0, 1.0)],
        blend: 0.0,
    };
    assert_eq!(plain.signed_distance(vec2(1.5, 0.0)), 0.5);
    assert_eq!(u.kind(), "smooth_union");
    let (lo, hi) = u.aabb();
    assert_vec_eq(lo, vec2(-1.125, -1.125), TOL);
    assert_vec_eq(hi, vec2(4.125, 1.125), TOL);
}

#[test]
fn empty_and_single_member_unions() {
    let e = Shape::SmoothUnion {
        members: vec![],
        blend: 0.1,
    };
    assert_eq!(e.signed_distance(vec2(0.0, 0.0)), f64::INFINITY);
    assert_eq!(e.gradient(vec2(0.0, 0.0)), (f64::INFINITY, Vec2::zeros()));
    assert_eq!(e.project(vec2(0.0, 0.0)).normal, vec2(1.0, 0.0));
    let (lo, hi) = e.aabb();
    assert!(lo.x > hi.x && lo.y > hi.y);
    let one = Shape::SmoothUnion {
        members: vec![disk(0.0, 0.0, 1.0)],
        blend: 0.1,
    };
    assert_eq!(
        one.project(vec2(3.0, 4.0)),
        disk(0.0, 0.0, 1.0).project(vec2(3.0, 4.0))
    );
    assert_eq!(one.aabb(), disk(0.0, 0.0, 1.0).aabb());
}

#[test]
fn l_shape_outer_corner_moves_out_by_quarter_blend() {
    let (c1, c2, u) = l_shape();
    let k = 0.01;
    // Outer corner (x < 0.45, y > 0.45): both capsules' distance comes from the shared end
    // point, so a == b exactly along the diagonal.
    for s in [0.0, 0.005, 0.01 / SQRT_2, 0.01, 0.03] {
        let p = vec2(0.45 - s, 0.45 + s);
        let (a, b) = (c1.signed_distance(p), c2.signed_distance(p));
        assert_eq!(a, b);
        assert_abs_diff_eq!(u.signed_distance(p), a.min(b) - k / 4.0, epsilon = 1e-15);
    }
    // The surface on the diagonal sits at 0.01 + 0.0025 from the corner instead of 0.01.
    let n = vec2(-1.0, 1.0) / SQRT_2;
    let plain_surface = vec2(0.45, 0.45) + n * 0.01;
    let smooth_surface = vec2(0.45, 0.45) + n * 0.0125;
    assert_abs_diff_eq!(u.signed_distance(plain_surface), -0.0025, epsilon = 1e-15);
    assert_abs_diff_eq!(u.signed_distance(smooth_surface), 0.0, epsilon = 1e-15);
    let pr = u.project(plain_surface);
    assert_vec_eq(pr.normal, n, 1e-12);
    assert_vec_eq(pr.closest, smooth_surface, 1e-12);
}

#[test]
fn l_shape_inner_corner_is_filleted() {
    let (c1, c2, u) = l_shape();
    // The plain union's concave corner is at (0.46, 0.44).
    let corner = vec2(0.46, 0.44);
    assert_abs_diff_eq!(c1.signed_distance(corner), 0.0, epsilon = 1e-15);
    assert_abs_diff_eq!(c2.signed_distance(corner), 0.0, epsilon = 1e-15);
    assert_abs_diff_eq!(u.signed_distance(corner), -0.0025, epsilon = 1e-15);
    // A point in free space of the plain union, 2 mm into the corner, is filled by the fillet.
    let p = vec2(0.462, 0.438);
    let plain = c1.signed_distance(p).min(c2.signed_distance(p));
    assert_abs_diff_eq!(plain, 0.002, epsilon = 1e-15);
    assert_abs_diff_eq!(u.signed_distance(p), 0.002 - 0.0025, epsilon = 1e-15);
    // On the bisector the fillet normal points along it, into the free corner.
    let pr = u.project(vec2(0.47, 0.43));
    assert_vec_eq(pr.normal, vec2(1.0, -1.0) / SQRT_2, 1e-12);
    // Along the arms, further than the blend from the other member: the plain union.
    let arm = vec2(0.6, 0.43);
    assert_eq!(u.signed_distance(arm), c1.signed_distance(arm));
    assert_eq!(u.project(arm).normal, vec2(0.0, -1.0));
    let arm = vec2(0.48, 0.33);
    assert_eq!(u.signed_distance(arm), c2.signed_distance(arm));
}

#[test]
fn three_member_bulge_is_inside_aabb() {
    // Three coincident disks: the fold pulls the surface out by k·(1/4 + 9/64) > k/4.
    let (r, k) = (0.1, 0.04);
    let u = Shape::SmoothUnion {
        members: vec![disk(0.0, 0.0, r), disk(0.0, 0.0, r), disk(0.0, 0.0, r)],
        blend: k,
    };
    let bulge = k * (0.25 + 9.0 / 64.0);
    assert_abs_diff_eq!(
        u.signed_distance(vec2(r + bulge, 0.0)),
        0.0,
        epsilon = 1e-15
    );
    assert!(u.signed_distance(vec2(r + 0.3 * k, 0.0)) < 0.0);
    let (lo, hi) = u.aabb();
    assert!(hi.x >= r + bulge && lo.x <= -(r + bulge));
}

// ---------------------------------------------------------------- properties

fn arb_vec(lo: f64, hi: f64) -> impl Strategy<Value = Vec2> {
    (lo..hi, lo..hi).prop_map(|(x, y)| vec2(x, y))
}

fn arb_primitive() -> impl Strategy<Value = Shape> {
    prop_oneof![
        (arb_vec(-1.0, 1.0), 0.01..0.5f64)
            .prop_map(|(center, radius)| Shape::Disk { center, radius }),
        (arb_vec(-1.0, 1.0), arb_vec(-1.0, 1.0), 0.0..0.3f64)
            .prop_map(|(a, b, radius)| Shape::Capsule { a, b, radius }),
        (
            arb_vec(-1.0, 1.0),
            arb_vec(0.0, 0.5),
            -4.0..4.0f64,
            0.0..0.1f64
        )
            .prop_map(|(center, half_extents, angle, radius)| Shape::RoundedBox {
                center,
                half_extents,
                angle,
                radius
            }),
    ]
}

/// Capsules along a random polyline (they share end points, so the blend is exercised).
fn arb_chain() -> impl Strategy<Value = Shape> {
    (
        prop::collection::vec(arb_vec(-1.0, 1.0), 3..=5),
        0.005..0.1f64,
        0.005..0.2f64,
    )
        .prop_map(|(pts, radius, blend)| Shape::SmoothUnion {
            members: pts
                .windows(2)
                .map(|w| Shape::Capsule {
                    a: w[0],
                    b: w[1],
                    radius,
                })
                .collect(),
            blend,
        })
}

fn arb_union() -> impl Strategy<Value = Shape> {
    let member = prop_oneof![3 => arb_primitive(), 1 => arb_chain()];
    (prop::collection::vec(member, 2..=4), 0.005..0.3f64)
        .prop_map(|(members, blend)| Shape::SmoothUnion { members, blend })
}

fn arb_shape() -> impl Strategy<Value = Shape> {
    prop_oneof![arb_primitive(), arb_chain(), arb_union()]
}

/// Query points: either uniform, or near the surface of one of the shape's leaves (the
/// closest point of a random seed plus a small offset), which is where the blend lives.
fn query_point(shape: &Shape, seed: Vec2, pick: usize, offset: Vec2, near: bool) -> Vec2 {
    if !near {
        return seed;
    }
    let mut leaves = Vec::new();
    collect_leaves(shape, &mut leaves);
    let leaf = leaves[pick % leaves.len()];
    leaf.project(seed).closest + offset
}

fn collect_leaves<'a>(s: &'a Shape, out: &mut Vec<&'a Shape>) {
    match s {
        Shape::SmoothUnion { members, .. } => {
            for m in members {
                collect_leaves(m, out);
            }
        }
        _ => out.push(s),
    }
}

/// Distances (lower bounds) from `p` to where the sdf is not smooth: `(singular, edge)`.
///
/// `singular`: where curvature blows up (disk centre, capsule segment, inner box corner from
/// outside) — needs a wide margin for the central difference's truncation error. `edge`:
/// kinks and second-derivative jumps (box medial axis and region borders, capsule end
/// lines, smooth-min blend edges |a − b| = k) — only needs to exceed the step.
fn non_smooth_margins(s: &Shape, p: Vec2) -> (f64, f64) {
    match s {
        Shape::Disk { center, .. } => ((p - center).norm(), f64::INFINITY),
        Shape::Capsule { a, b, .. } => {
            let sing = (p - closest_on_segment(p, *a, *b)).norm();
            let ab = b - a;
            let l = ab.norm();
            if l == 0.0 {
                return (sing, f64::INFINITY);
            }
            let u = ab / l;
            (sing, (p - a).dot(&u).abs().min((p - b).dot(&u).abs()))
        }
        Shape::RoundedBox {
            center,
            half_extents,
            angle,
            ..
        } => {
            let (sn, cs) = angle.sin_cos();
            let l = to_box_frame(p, *center, sn, cs);
            let q = box_q(l, *half_extents);
            let mut edge = q.x.abs().min(q.y.abs()).min(l.x.abs()).min(l.y.abs());
            let sing = if q.x > 0.0 || q.y > 0.0 {
                vec2(q.x.max(0.0), q.y.max(0.0)).norm()
            } else {
                edge = edge.min((q.x - q.y).abs() / SQRT_2);
                f64::INFINITY
            };
            (sing, edge)
        }
        Shape::SmoothUnion { members, blend } => {
            let (mut sing, mut edge) = (f64::INFINITY, f64::INFINITY);
            let mut d = f64::NAN;
            for (i, m) in members.iter().enumerate() {
                let (ms, me) = non_smooth_margins(m, p);
                sing = sing.min(ms);
                edge = edge.min(me);
                let dm = m.signed_distance(p);
                if i == 0 {
                    d = dm;
                } else {
                    // Values move by at most |p step| (gradients have norm ≤ 1): halve.
                    edge = edge.min(((d - dm).abs() - blend).abs() / 2.0);
                    d = smooth_min(d, dm, *blend).0;
                }
            }
            (sing, edge)
        }
    }
}

fn numeric_gradient(s: &Shape, p: Vec2) -> Vec2 {
    let h = 1e-6;
    let dx = vec2(h, 0.0);
    let dy = vec2(0.0, h);
    vec2(
        (s.signed_distance(p + dx) - s.signed_distance(p - dx)) / (2.0 * h),
        (s.signed_distance(p + dy) - s.signed_distance(p - dy)) / (2.0 * h),
    )
}

/// The smooth-union fold without the member cull: what `gradient` computed before it.
fn gradient_unculled(s: &Shape, p: Vec2) -> (f64, Vec2) {
    match s {
        Shape::SmoothUnion { members, blend } => {
            let mut it = members.iter();
            let Some(first) = it.next() else {
                return (f64::INFINITY, Vec2::zeros());
            };
            let (mut d, mut g) = gradient_unculled(first, p);
            for m in it {
                let (dm, gm) = gradient_unculled(m, p);
                let (ds, w) = smooth_min(d, dm, *blend);
                g = g * (1.0 - w) + gm * w;
                d = ds;
            }
            (d, g)
        }
        leaf => leaf.gradient(p),
    }
}

fn bits(d: f64, g: Vec2) -> [u64; 3] {
    [d.to_bits(), g.x.to_bits(), g.y.to_bits()]
}

#[test]
fn member_cull_is_bit_exact_on_the_axis_aligned_pi() {
    // The Π of fig05: horizontal capsules have gradients with a −0 x component, which the
    // full fold's g·1 + gm·0 can turn into +0; the cull must not skip that.
    let pi = Shape::SmoothUnion {
        members: vec![
            capsule(vec2(0.32, 0.55), vec2(0.44, 0.55), 0.01),
            capsule(vec2(0.32, 0.66), vec2(0.44, 0.66), 0.01),
            capsule(vec2(0.44, 0.55), vec2(0.44, 0.66), 0.01),
        ],
        blend: 0.01,
    };
    for i in 0..200 {
        for j in 0..200 {
            let p = vec2(0.28 + 0.001 * i as f64, 0.50 + 0.001 * j as f64);
            let (d, g) = pi.gradient(p);
            let (dr, gr) = gradient_unculled(&pi, p);
            assert_eq!(bits(d, g), bits(dr, gr), "at {p:?}");
            assert_eq!(pi.signed_distance(p).to_bits(), dr.to_bits(), "at {p:?}");
        }
    }
}

fn arb_query() -> impl Strategy<Value = (Vec2, usize, Vec2, bool)> {
    (
        arb_vec(-1.5, 1.5),
        0usize..64,
        arb_vec(-0.15, 0.15),
        any::<bool>(),
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2048, max_global_rejects: 20_000, ..ProptestConfig::default() })]

    #[test]
    fn member_cull_changes_no_bit(
        shape in arb_shape(),
        (seed, pick, offset, near) in arb_query(),
    ) {
        let p = query_point(&shape, seed, pick, offset, near);
        let (d, g) = shape.gradient(p);
        let (dr, gr) = gradient_unculled(&shape, p);
        prop_assert_eq!(bits(d, g), bits(dr, gr));
        prop_assert_eq!(shape.signed_distance(p).to_bits(), dr.to_bits());
    }

    #[test]
    fn gradient_matches_central_differences(
        shape in arb_shape(),
        (seed, pick, offset, near) in arb_query(),
    ) {
        let p = query_point(&shape, seed, pick, offset, near);
        let (sing, edge) = non_smooth_margins(&shape, p);
        prop_assume!(sing > 0.02 && edge > 1e-5);
        let (d, g) = shape.gradient(p);
        prop_assert_eq!(d, shape.signed_distance(p));
        let num = numeric_gradient(&shape, p);
        let err = (g - num).norm();
        prop_assert!(err <= 1e-6 * num.norm().max(1.0),
            "{} at {:?}: analytic {:?} numeric {:?} err {:e}", shape.kind(), p, g, num, err);
        // project: normal = normalised gradient, closest = p − d·n.
        let pr = shape.project(p);
        prop_assert_eq!(pr.signed_distance, d);
        if g.norm() > 1e-9 {
            prop_assert!((pr.normal - g / g.norm()).norm() < 1e-15);
        }
        prop_assert!((pr.normal.norm() - 1.0).abs() < 1e-15);
        prop_assert_eq!(pr.closest, p - pr.normal * d);
    }

    #[test]
    fn primitives_have_unit_gradient_and_closest_on_surface(
        shape in arb_primitive(),
        p in arb_vec(-1.5, 1.5),
    ) {
        let (d, g) = shape.gradient(p);
        prop_assert!((g.norm() - 1.0).abs() < 1e-14);
        let pr = shape.project(p);
        prop_assert!(shape.signed_distance(pr.closest).abs() < 1e-12,
            "{} at {:?}: sdf(closest) = {:e}", shape.kind(), p, shape.signed_distance(pr.closest));
        // The closest point is at distance |d| from p (exact distance field).
        prop_assert!(((pr.closest - p).norm() - d.abs()).abs() < 1e-12);
    }

    #[test]
    fn closest_on_surface_exactly_at_degenerate_points(shape in arb_primitive()) {
        // Centres / segment points / box centres: the one-sided conventions still land on the
        // surface.
        let p = match &shape {
            Shape::Disk { center, .. } => *center,
            Shape::Capsule { a, b, .. } => (a + b) * 0.5,
            Shape::RoundedBox { center, .. } => *center,
            Shape::SmoothUnion { .. } => unreachable!(),
        };
        let pr = shape.project(p);
        prop_assert!(shape.signed_distance(pr.closest).abs() < 1e-12);
    }

    #[test]
    fn aabb_is_conservative(
        shape in arb_shape(),
        (seed, pick, offset, near) in arb_query(),
    ) {
        let p = query_point(&shape, seed, pick, offset, near);
        let (lo, hi) = shape.aabb();
        prop_assert!(lo.x <= hi.x && lo.y <= hi.y);
        let outside = p.x < lo.x || p.y < lo.y || p.x > hi.x || p.y > hi.y;
        if outside {
            prop_assert!(shape.signed_distance(p) > -1e-12,
                "{} at {:?} outside aabb {:?}..{:?} but sdf {}", shape.kind(), p, lo, hi,
                shape.signed_distance(p));
        }
        // The closest point of a primitive is always inside its box.
        if shape.kind() != "smooth_union" {
            let c = shape.project(p).closest;
            let e = 1e-12;
            prop_assert!(c.x >= lo.x - e && c.y >= lo.y - e && c.x <= hi.x + e && c.y <= hi.y + e);
        }
    }

    #[test]
    fn smooth_min_weight_is_the_partial_derivative(
        a in -1.0..1.0f64,
        b in -1.0..1.0f64,
        k in 0.01..1.0f64,
    ) {
        prop_assume!(((a - b).abs() - k).abs() > 1e-4);
        let (d, w) = smooth_min(a, b, k);
        let h = 1e-6;
        let da = (smooth_min(a + h, b, k).0 - smooth_min(a - h, b, k).0) / (2.0 * h);
        let db = (smooth_min(a, b + h, k).0 - smooth_min(a, b - h, k).0) / (2.0 * h);
        prop_assert!((da - (1.0 - w)).abs() < 1e-6);
        prop_assert!((db - w).abs() < 1e-6);
        prop_assert!(d <= a.min(b) && d >= a.min(b) - k / 4.0);
        // Symmetric in its arguments (the weight swaps).
        let (d2, w2) = smooth_min(b, a, k);
        prop_assert!((d - d2).abs() < 1e-15 && (w + w2 - 1.0).abs() < 1e-15);
    }
}
