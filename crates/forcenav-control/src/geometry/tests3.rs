//! Tests of the 3-D shapes: known values of every kind (the rotated box against a brute-force
//! transform), the roll–pitch–yaw convention, the smooth union, and properties (gradients
//! against central differences, the member cull bit for bit, bounding boxes against surface
//! points).

use super::shape3::{box_q, perpendicular, segment_distance};
use super::*;
use crate::math::{vec3, Matrix3, Vec3};
use nalgebra::{Rotation3, Vector3};
use proptest::prelude::*;
use std::f64::consts::{FRAC_PI_2, SQRT_2};

const TOL: f64 = 1e-12;

fn assert_vec_eq(a: Vec3, b: Vec3, tol: f64) {
    assert!((a - b).norm() <= tol, "{a:?} != {b:?} (tol {tol})");
}

fn sphere(c: Vec3, r: f64) -> Shape3 {
    Shape3::Sphere {
        center: c,
        radius: r,
    }
}

fn capsule(a: Vec3, b: Vec3, r: f64) -> Shape3 {
    Shape3::Capsule { a, b, radius: r }
}

/// R = Rz(yaw)·Ry(pitch)·Rx(roll) composed from axis–angle rotations: the reference for
/// [`Shape3::rpy_rotation`].
fn brute_rotation(rpy: Vec3) -> Matrix3<f64> {
    let rx = Rotation3::from_axis_angle(&Vector3::x_axis(), rpy.x);
    let ry = Rotation3::from_axis_angle(&Vector3::y_axis(), rpy.y);
    let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), rpy.z);
    (rz * ry * rx).into_inner()
}

/// Closest point of the segment `a`–`b` to `p` (the textbook way, for the margins).
fn closest_on_segment(p: Vec3, a: Vec3, b: Vec3) -> Vec3 {
    let ab = b - a;
    let l2 = ab.norm_squared();
    let t = if l2 > 0.0 {
        ((p - a).dot(&ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    a + ab * t
}

// ---------------------------------------------------------------- rpy convention

#[test]
fn rpy_convention_is_urdf() {
    let yaw = Shape3::rpy_rotation(vec3(0.0, 0.0, FRAC_PI_2));
    assert_vec_eq(yaw * vec3(1.0, 0.0, 0.0), vec3(0.0, 1.0, 0.0), 1e-15);
    let roll = Shape3::rpy_rotation(vec3(FRAC_PI_2, 0.0, 0.0));
    assert_vec_eq(roll * vec3(0.0, 1.0, 0.0), vec3(0.0, 0.0, 1.0), 1e-15);
    let pitch = Shape3::rpy_rotation(vec3(0.0, FRAC_PI_2, 0.0));
    assert_vec_eq(pitch * vec3(0.0, 0.0, 1.0), vec3(1.0, 0.0, 0.0), 1e-15);
    // Fixed axes: roll first, then yaw. Local +y → (roll π/2) world +z → (yaw π/2) still +z;
    // local +z → −y → (yaw) +x.
    let both = Shape3::rpy_rotation(vec3(FRAC_PI_2, 0.0, FRAC_PI_2));
    assert_vec_eq(both * vec3(0.0, 1.0, 0.0), vec3(0.0, 0.0, 1.0), 1e-15);
    assert_vec_eq(both * vec3(0.0, 0.0, 1.0), vec3(1.0, 0.0, 0.0), 1e-15);
    for rpy in [
        vec3(0.3, -0.5, 1.1),
        vec3(-2.0, 1.2, 3.0),
        vec3(1.0, 2.0, -3.0),
    ] {
        let r = Shape3::rpy_rotation(rpy);
        assert!((r - brute_rotation(rpy)).abs().max() < 1e-15);
        let ea = Rotation3::from_euler_angles(rpy.x, rpy.y, rpy.z).into_inner();
        assert!((r - ea).abs().max() < 1e-15);
        assert!((r.transpose() * r - Matrix3::identity()).abs().max() < 1e-15);
    }
}

// ---------------------------------------------------------------- sphere

#[test]
fn sphere_known_values() {
    let s = sphere(vec3(1.0, 2.0, 3.0), 0.5);
    assert_eq!(s.signed_distance(vec3(1.0, 2.0, 5.0)), 1.5);
    assert_eq!(s.signed_distance(vec3(3.0, 5.0, 9.0)), 6.5);
    assert_eq!(s.signed_distance(vec3(1.0, 2.25, 3.0)), -0.25);
    assert_eq!(s.signed_distance(vec3(1.0, 2.0, 2.5)), 0.0);
    let pr = s.project(vec3(3.0, 5.0, 9.0));
    assert_eq!(pr.signed_distance, 6.5);
    assert_vec_eq(pr.normal, vec3(2.0, 3.0, 6.0) / 7.0, TOL);
    assert_vec_eq(pr.closest, vec3(1.0, 2.0, 3.0) + pr.normal * 0.5, TOL);
    // Centre: +x by convention.
    let pr = s.project(vec3(1.0, 2.0, 3.0));
    assert_eq!(pr.signed_distance, -0.5);
    assert_eq!(pr.normal, vec3(1.0, 0.0, 0.0));
    assert_eq!(pr.closest, vec3(1.5, 2.0, 3.0));
    assert_eq!(s.aabb(), (vec3(0.5, 1.5, 2.5), vec3(1.5, 2.5, 3.5)));
    assert_eq!(s.kind(), "sphere");
    assert!(s.contains(vec3(1.0, 2.0, 3.0)));
    assert!(!s.contains(vec3(1.5, 2.0, 3.0)));
}

// ---------------------------------------------------------------- capsule

#[test]
fn capsule_known_values() {
    let c = capsule(vec3(0.0, 0.0, 0.0), vec3(2.0, 0.0, 0.0), 0.5);
    // Beside the segment.
    let pr = c.project(vec3(1.0, 3.0, 4.0));
    assert_eq!(pr.signed_distance, 4.5);
    assert_vec_eq(pr.normal, vec3(0.0, 0.6, 0.8), TOL);
    assert_vec_eq(pr.closest, vec3(1.0, 0.3, 0.4), TOL);
    // Beyond end b, beyond end a (the caps).
    let pr = c.project(vec3(5.0, 4.0, 0.0));
    assert_eq!(pr.signed_distance, 4.5);
    assert_vec_eq(pr.normal, vec3(0.6, 0.8, 0.0), TOL);
    assert_vec_eq(pr.closest, vec3(2.3, 0.4, 0.0), TOL);
    let pr = c.project(vec3(-3.0, 0.0, -4.0));
    assert_eq!(pr.signed_distance, 4.5);
    assert_vec_eq(pr.normal, vec3(-0.6, 0.0, -0.8), TOL);
    // Inside.
    assert_eq!(c.signed_distance(vec3(1.0, 0.0, 0.25)), -0.25);
    // On the segment: the fixed perpendicular of b − a = +x, i.e. x × y = +z.
    let pr = c.project(vec3(1.0, 0.0, 0.0));
    assert_eq!(pr.signed_distance, -0.5);
    assert_eq!(pr.normal, vec3(0.0, 0.0, 1.0));
    assert_eq!(pr.closest, vec3(1.0, 0.0, 0.5));
    // At an end point exactly: the same perpendicular.
    assert_eq!(c.project(vec3(0.0, 0.0, 0.0)).normal, vec3(0.0, 0.0, 1.0));
    assert_eq!(c.aabb(), (vec3(-0.5, -0.5, -0.5), vec3(2.5, 0.5, 0.5)));
    assert_eq!(c.kind(), "capsule");
}

#[test]
fn zero_length_capsule_is_a_sphere_bit_for_bit() {
    let a = vec3(0.3, -0.2, 0.7);
    let c = capsule(a, a, 0.25);
    let s = sphere(a, 0.25);
    let pr = c.project(a);
    assert_eq!(pr.signed_distance, -0.25);
    assert_eq!(pr.normal, vec3(1.0, 0.0, 0.0));
    for i in 0..1000 {
        let t = i as f64 * 0.01;
        let p = vec3(t.sin(), (1.7 * t).cos(), (0.3 * t).sin() - 0.2);
        assert_eq!(c.project(p), s.project(p));
        assert_eq!(
            c.signed_distance(p).to_bits(),
            s.signed_distance(p).to_bits()
        );
    }
    assert_eq!(c.aabb(), s.aabb());
}

// ---------------------------------------------------------------- rounded box

#[test]
fn box_known_values_axis_aligned() {
    let b = Shape3::rounded_box(vec3(1.0, 1.0, 1.0), vec3(2.0, 1.0, 0.5), Vec3::zeros(), 0.0);
    // Face, edge and corner regions.
    let pr = b.project(vec3(4.0, 1.0, 1.0));
    assert_eq!(pr.signed_distance, 1.0);
    assert_eq!(pr.normal, vec3(1.0, 0.0, 0.0));
    assert_eq!(pr.closest, vec3(3.0, 1.0, 1.0));
    let pr = b.project(vec3(3.3, 2.4, 1.0));
    assert!((pr.signed_distance - 0.5).abs() < TOL);
    assert_vec_eq(pr.normal, vec3(0.6, 0.8, 0.0), TOL);
    assert_vec_eq(pr.closest, vec3(3.0, 2.0, 1.0), TOL);
    let pr = b.project(vec3(3.2, -0.2, 1.6));
    assert!((pr.signed_distance - 0.3).abs() < TOL);
    assert_vec_eq(pr.normal, vec3(2.0, -2.0, 1.0) / 3.0, TOL);
    // Inside: nearest face; at the centre the z face (the largest q).
    let pr = b.project(vec3(1.0, 1.0, 1.25));
    assert_eq!(pr.signed_distance, -0.25);
    assert_eq!(pr.normal, vec3(0.0, 0.0, 1.0));
    assert_eq!(pr.closest, vec3(1.0, 1.0, 1.5));
    let pr = b.project(vec3(1.0, 1.0, 1.0));
    assert_eq!(pr.signed_distance, -0.5);
    assert_eq!(pr.normal, vec3(0.0, 0.0, 1.0));
    assert_eq!(b.aabb(), (vec3(-1.0, 0.0, 0.5), vec3(3.0, 2.0, 1.5)));
    assert_eq!(b.kind(), "rounded_box");
    // Medial ties: x before y before z.
    let cube = Shape3::rounded_box(Vec3::zeros(), Vec3::repeat(1.0), Vec3::zeros(), 0.0);
    assert_eq!(cube.project(Vec3::zeros()).normal, vec3(1.0, 0.0, 0.0));
    assert_eq!(
        cube.project(vec3(0.0, 0.5, 0.5)).normal,
        vec3(0.0, 1.0, 0.0)
    );
}

#[test]
fn rotated_box_face_edge_corner_against_brute_force() {
    let (c, h, r) = (vec3(0.1, -0.2, 0.3), vec3(0.3, 0.2, 0.1), 0.05);
    let rpy = vec3(0.3, -0.5, 1.1);
    let b = Shape3::rounded_box(c, h, rpy, r);
    let rot = brute_rotation(rpy);
    let world = |l: Vec3| c + rot * l;
    // (local point, expected distance, local normal, local closest point)
    let cases = [
        // +x face.
        (
            vec3(h.x + r + 0.2, 0.05, -0.03),
            0.2,
            vec3(1.0, 0.0, 0.0),
            vec3(h.x + r, 0.05, -0.03),
        ),
        // −z face.
        (
            vec3(0.1, -0.1, -(h.z + r + 0.15)),
            0.15,
            vec3(0.0, 0.0, -1.0),
            vec3(0.1, -0.1, -(h.z + r)),
        ),
        // +x/−y edge: 0.3, 0.4 beyond the inner box.
        (
            vec3(h.x + 0.3, -(h.y + 0.4), 0.02),
            0.5 - r,
            vec3(0.6, -0.8, 0.0),
            vec3(h.x + 0.6 * r, -(h.y + 0.8 * r), 0.02),
        ),
        // +x/−y/+z corner: 0.2, 0.2, 0.1 beyond.
        (
            vec3(h.x + 0.2, -(h.y + 0.2), h.z + 0.1),
            0.3 - r,
            vec3(2.0, -2.0, 1.0) / 3.0,
            vec3(h.x, -h.y, h.z) + vec3(2.0, -2.0, 1.0) / 3.0 * r,
        ),
        // Inside, nearest the +x face.
        (
            vec3(0.25, 0.01, 0.0),
            -0.1,
            vec3(1.0, 0.0, 0.0),
            vec3(h.x + r, 0.01, 0.0),
        ),
    ];
    for (local, d, n, closest) in cases {
        let pr = b.project(world(local));
        assert!(
            (pr.signed_distance - d).abs() < TOL,
            "{local:?}: {} != {d}",
            pr.signed_distance
        );
        assert_vec_eq(pr.normal, rot * n, TOL);
        assert_vec_eq(pr.closest, world(closest), TOL);
    }
    // The box around the eight rotated corners of the inner box, grown by r.
    let mut lo = Vec3::repeat(f64::INFINITY);
    let mut hi = Vec3::repeat(f64::NEG_INFINITY);
    for k in 0..8 {
        let s = |bit: i32| if k & bit == 0 { -1.0 } else { 1.0 };
        let w = world(vec3(s(1) * h.x, s(2) * h.y, s(4) * h.z));
        lo = lo.inf(&w);
        hi = hi.sup(&w);
    }
    let (blo, bhi) = b.aabb();
    assert_vec_eq(blo, lo - Vec3::repeat(r), TOL);
    assert_vec_eq(bhi, hi + Vec3::repeat(r), TOL);
}

#[test]
fn quarter_turn_box() {
    // Yaw π/2: the long side (local x) is along world y.
    let b = Shape3::rounded_box(
        Vec3::zeros(),
        vec3(1.0, 0.2, 0.1),
        vec3(0.0, 0.0, FRAC_PI_2),
        0.0,
    );
    assert!((b.signed_distance(vec3(0.0, 1.5, 0.0)) - 0.5).abs() < TOL);
    assert!((b.signed_distance(vec3(0.5, 0.0, 0.0)) - 0.3).abs() < TOL);
    // Roll π/2: local y is along world z.
    let b = Shape3::rounded_box(
        Vec3::zeros(),
        vec3(0.1, 1.0, 0.2),
        vec3(FRAC_PI_2, 0.0, 0.0),
        0.0,
    );
    assert!((b.signed_distance(vec3(0.0, 0.0, 1.5)) - 0.5).abs() < TOL);
    assert!((b.signed_distance(vec3(0.0, 1.0, 0.0)) - 0.8).abs() < TOL);
    let (lo, hi) = b.aabb();
    assert_vec_eq(lo, vec3(-0.1, -0.2, -1.0), TOL);
    assert_vec_eq(hi, vec3(0.1, 0.2, 1.0), TOL);
}

// ---------------------------------------------------------------- smooth union

#[test]
fn smooth_union_known_values() {
    let (s1, s2) = (sphere(Vec3::zeros(), 1.0), sphere(vec3(3.0, 0.0, 0.0), 1.0));
    let u = Shape3::SmoothUnion {
        members: vec![s1.clone(), s2.clone()],
        blend: 0.5,
    };
    // Far from the blend region: the plain union, exactly.
    assert_eq!(u.signed_distance(vec3(10.0, 0.0, 0.0)), 6.0);
    assert_eq!(u.signed_distance(vec3(-2.0, 0.0, 0.0)), 1.0);
    assert_eq!(u.signed_distance(Vec3::zeros()), -1.0);
    // Midway: a = b = 0.5 → 0.5 − k/4, the gradient vanishes, the normal falls back to +x.
    assert_eq!(u.signed_distance(vec3(1.5, 0.0, 0.0)), 0.375);
    assert_eq!(u.gradient(vec3(1.5, 0.0, 0.0)), (0.375, Vec3::zeros()));
    assert_eq!(u.project(vec3(1.5, 0.0, 0.0)).normal, vec3(1.0, 0.0, 0.0));
    // Off the axis in the blend: ∇ = (1 − w)∇a + w∇b with w = 1/2 on the mid plane.
    let p = vec3(1.5, 0.0, 2.0);
    let (_, g) = u.gradient(p);
    let (ga, gb) = (s1.gradient(p).1, s2.gradient(p).1);
    assert_vec_eq(g, (ga + gb) * 0.5, 1e-15);
    assert_eq!(u.kind(), "smooth_union");
    let (lo, hi) = u.aabb();
    assert_vec_eq(lo, Vec3::repeat(-1.125), TOL);
    assert_vec_eq(hi, vec3(4.125, 1.125, 1.125), TOL);
    // Empty and single-member unions.
    let e = Shape3::SmoothUnion {
        members: vec![],
        blend: 0.1,
    };
    assert_eq!(e.signed_distance(Vec3::zeros()), f64::INFINITY);
    assert_eq!(e.gradient(Vec3::zeros()), (f64::INFINITY, Vec3::zeros()));
    assert_eq!(e.project(Vec3::zeros()).normal, vec3(1.0, 0.0, 0.0));
    assert!(!e.contains(Vec3::zeros()));
    let (lo, hi) = e.aabb();
    assert!(lo.x > hi.x && lo.y > hi.y && lo.z > hi.z);
    let one = Shape3::SmoothUnion {
        members: vec![s1.clone()],
        blend: 0.1,
    };
    let q = vec3(3.0, 4.0, 12.0);
    assert_eq!(one.project(q), s1.project(q));
    assert_eq!(one.aabb(), s1.aabb());
}

#[test]
fn smooth_union_of_far_members_is_the_min() {
    let a = capsule(vec3(-1.0, 0.0, 0.0), vec3(-0.5, 0.3, 0.2), 0.1);
    let b = Shape3::rounded_box(
        vec3(1.0, 0.5, -0.5),
        vec3(0.2, 0.1, 0.3),
        vec3(0.4, 0.2, -0.7),
        0.02,
    );
    let k = 0.1;
    let u = Shape3::SmoothUnion {
        members: vec![a.clone(), b.clone()],
        blend: k,
    };
    let mut checked = 0;
    for i in 0..40 {
        for j in 0..40 {
            let p = vec3(-1.5 + 0.075 * i as f64, -0.5 + 0.04 * j as f64, 0.1);
            let (da, db) = (a.signed_distance(p), b.signed_distance(p));
            if (da - db).abs() >= k {
                assert_eq!(u.signed_distance(p).to_bits(), da.min(db).to_bits());
                let winner = if da <= db { &a } else { &b };
                assert_eq!(u.gradient(p), winner.gradient(p));
                checked += 1;
            }
        }
    }
    assert!(checked > 1000, "{checked}");
}

/// The smooth-union fold without the member cull: every member evaluated.
fn gradient_unculled(s: &Shape3, p: Vec3) -> (f64, Vec3) {
    match s {
        Shape3::SmoothUnion { members, blend } => {
            let mut it = members.iter();
            let Some(first) = it.next() else {
                return (f64::INFINITY, Vec3::zeros());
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

fn bits(d: f64, g: Vec3) -> [u64; 4] {
    [d.to_bits(), g.x.to_bits(), g.y.to_bits(), g.z.to_bits()]
}

#[test]
fn member_cull_is_bit_exact_on_an_axis_aligned_frame() {
    // Axis-aligned capsules and boxes have gradients with −0 components, which the full
    // fold's g·1 + gm·0 can turn into +0; the cull must not skip those members.
    let frame = Shape3::SmoothUnion {
        members: vec![
            capsule(vec3(0.0, 0.0, 0.0), vec3(0.4, 0.0, 0.0), 0.01),
            capsule(vec3(0.0, 0.0, 0.0), vec3(0.0, 0.4, 0.0), 0.01),
            capsule(vec3(0.0, 0.0, 0.0), vec3(0.0, 0.0, 0.4), 0.01),
            Shape3::rounded_box(
                vec3(0.4, 0.4, 0.0),
                vec3(0.1, 0.1, 0.05),
                Vec3::zeros(),
                0.0,
            ),
            sphere(vec3(0.0, 0.4, 0.4), 0.05),
        ],
        blend: 0.02,
    };
    let n = 48;
    for i in 0..n {
        for j in 0..n {
            for l in 0..n {
                let s = |k: usize| -0.1 + 0.6 * k as f64 / (n - 1) as f64;
                let p = vec3(s(i), s(j), s(l));
                let (d, g) = frame.gradient(p);
                let (dr, gr) = gradient_unculled(&frame, p);
                assert_eq!(bits(d, g), bits(dr, gr), "at {p:?}");
                assert_eq!(frame.signed_distance(p).to_bits(), dr.to_bits());
            }
        }
    }
}

#[test]
fn point_query3_trait_is_the_inherent_query() {
    fn via_trait<Q: PointQuery<3>>(q: &Q, p: Vec3) -> (f64, Projection3) {
        (q.signed_distance(p), q.project(p))
    }
    let b = Shape3::rounded_box(
        Vec3::zeros(),
        vec3(0.3, 0.2, 0.1),
        vec3(1.0, 2.0, 3.0),
        0.01,
    );
    let p = vec3(0.4, -0.3, 0.2);
    assert_eq!(via_trait(&b, p), (b.signed_distance(p), b.project(p)));
}

// ---------------------------------------------------------------- properties

fn arb_vec(lo: f64, hi: f64) -> impl Strategy<Value = Vec3> {
    (lo..hi, lo..hi, lo..hi).prop_map(|(x, y, z)| vec3(x, y, z))
}

/// Points on a 0.25 m lattice: axis-aligned segments, zero components, exact ties.
fn arb_lattice() -> impl Strategy<Value = Vec3> {
    (-4i32..=4, -4i32..=4, -4i32..=4)
        .prop_map(|(x, y, z)| vec3(x as f64, y as f64, z as f64) * 0.25)
}

fn arb_point() -> impl Strategy<Value = Vec3> {
    prop_oneof![3 => arb_vec(-1.0, 1.0), 1 => arb_lattice()]
}

/// Roll, pitch, yaw: random, or quarter turns (axis-aligned boxes, rotations with zeros).
fn arb_rpy() -> impl Strategy<Value = Vec3> {
    prop_oneof![
        3 => arb_vec(-4.0, 4.0),
        1 => (0i32..4, 0i32..4, 0i32..4)
            .prop_map(|(r, p, y)| vec3(r as f64, p as f64, y as f64) * FRAC_PI_2),
    ]
}

fn arb_primitive() -> impl Strategy<Value = Shape3> {
    prop_oneof![
        (arb_point(), 0.01..0.5f64).prop_map(|(center, radius)| sphere(center, radius)),
        (arb_point(), arb_point(), 0.0..0.3f64).prop_map(|(a, b, r)| capsule(a, b, r)),
        (arb_point(), arb_vec(0.0, 0.5), arb_rpy(), 0.0..0.1f64)
            .prop_map(|(c, h, rpy, r)| Shape3::rounded_box(c, h, rpy, r)),
    ]
}

/// Capsules along a random polyline (they share end points, so the blend is exercised).
fn arb_chain() -> impl Strategy<Value = Shape3> {
    (
        prop::collection::vec(arb_point(), 3..=5),
        0.005..0.1f64,
        0.005..0.2f64,
    )
        .prop_map(|(pts, radius, blend)| Shape3::SmoothUnion {
            members: pts
                .windows(2)
                .map(|w| capsule(w[0], w[1], radius))
                .collect(),
            blend,
        })
}

fn arb_union() -> impl Strategy<Value = Shape3> {
    let member = prop_oneof![3 => arb_primitive(), 1 => arb_chain()];
    (prop::collection::vec(member, 2..=4), 0.005..0.3f64)
        .prop_map(|(members, blend)| Shape3::SmoothUnion { members, blend })
}

fn arb_shape() -> impl Strategy<Value = Shape3> {
    prop_oneof![arb_primitive(), arb_chain(), arb_union()]
}

fn collect_leaves<'a>(s: &'a Shape3, out: &mut Vec<&'a Shape3>) {
    match s {
        Shape3::SmoothUnion { members, .. } => {
            for m in members {
                collect_leaves(m, out);
            }
        }
        _ => out.push(s),
    }
}

/// Query points: either uniform, or near the surface of one of the shape's leaves (the
/// closest point of a random seed plus a small offset), which is where the blend lives.
fn query_point(shape: &Shape3, seed: Vec3, pick: usize, offset: Vec3, near: bool) -> Vec3 {
    if !near {
        return seed;
    }
    let mut leaves = Vec::new();
    collect_leaves(shape, &mut leaves);
    leaves[pick % leaves.len()].project(seed).closest + offset
}

fn arb_query() -> impl Strategy<Value = (Vec3, usize, Vec3, bool)> {
    (
        arb_vec(-1.5, 1.5),
        0usize..64,
        arb_vec(-0.15, 0.15),
        any::<bool>(),
    )
}

/// Distances (lower bounds) from `p` to where the sdf is not smooth: `(singular, edge)`.
///
/// `singular`: where curvature blows up (sphere centre, capsule segment, inner box from
/// outside) — needs a wide margin for the central difference's truncation error. `edge`:
/// kinks and second-derivative jumps (box medial surfaces and region borders, capsule end
/// planes, smooth-min blend edges |a − b| = k) — only needs to exceed the step.
fn non_smooth_margins(s: &Shape3, p: Vec3) -> (f64, f64) {
    match s {
        Shape3::Sphere { center, .. } => ((p - center).norm(), f64::INFINITY),
        Shape3::Capsule { a, b, .. } => {
            let sing = (p - closest_on_segment(p, *a, *b)).norm();
            let ab = b - a;
            let l = ab.norm();
            if l == 0.0 {
                return (sing, f64::INFINITY);
            }
            let u = ab / l;
            (sing, (p - a).dot(&u).abs().min((p - b).dot(&u).abs()))
        }
        Shape3::RoundedBox {
            center,
            half_extents,
            rotation,
            ..
        } => {
            let l = rotation.tr_mul(&(p - center));
            let q = box_q(l, *half_extents);
            let mut edge = q.abs().min().min(l.abs().min());
            let sing = if q.max() > 0.0 {
                q.map(|c| c.max(0.0)).norm()
            } else {
                let pairs = [(q.x, q.y), (q.x, q.z), (q.y, q.z)];
                for (u, v) in pairs {
                    edge = edge.min((u - v).abs() / SQRT_2);
                }
                f64::INFINITY
            };
            (sing, edge)
        }
        Shape3::SmoothUnion { members, blend } => {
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

/// Step of the central differences.
const H: f64 = 1e-6;

/// Central differences of the signed distance, step [`H`].
///
/// Error per component ≤ H²/6·|∂³f| + ε·|f|/H. With |f| ≲ 4 m and ε = 2.2e-16 the rounding
/// term is ≲ 1e-9; the primitives' third derivatives are ≲ 2/ρ² at distance ρ ≥ 0.02 m from
/// their singular set (sphere centre, segment, inner box), and the blend adds ≲ 1/(k·ρ) with
/// k ≥ 0.005 m, so the truncation term is ≲ 1e-12/6 · 2e4 ≈ 4e-9. Both are far below the
/// tolerance 1e-6 of the test; the edge margin > 10·H keeps the stencil off kinks.
fn numeric_gradient(s: &Shape3, p: Vec3) -> Vec3 {
    let d = |e: Vec3| (s.signed_distance(p + e * H) - s.signed_distance(p - e * H)) / (2.0 * H);
    vec3(
        d(vec3(1.0, 0.0, 0.0)),
        d(vec3(0.0, 1.0, 0.0)),
        d(vec3(0.0, 0.0, 1.0)),
    )
}

/// A surface point by bisection on the ray from `inside` (sdf `< 0`) along `dir` (unit) to
/// 8 m away (outside every generated shape).
fn surface_on_ray(s: &Shape3, inside: Vec3, dir: Vec3) -> Option<Vec3> {
    let (mut lo, mut hi) = (0.0, 8.0);
    if s.signed_distance(inside) >= 0.0 || s.signed_distance(inside + dir * hi) <= 0.0 {
        return None;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid == lo || mid == hi {
            break;
        }
        if s.signed_distance(inside + dir * mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(inside + dir * hi)
}

/// A point of a leaf's core (sphere centre, capsule midpoint, box centre).
fn core_point(leaf: &Shape3) -> Vec3 {
    match leaf {
        Shape3::Sphere { center, .. } | Shape3::RoundedBox { center, .. } => *center,
        Shape3::Capsule { a, b, .. } => (a + b) * 0.5,
        Shape3::SmoothUnion { .. } => unreachable!(),
    }
}

fn in_box(p: Vec3, (lo, hi): (Vec3, Vec3), tol: f64) -> bool {
    (0..3).all(|i| p[i] >= lo[i] - tol && p[i] <= hi[i] + tol)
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
        prop_assume!(sing > 0.02 && edge > 10.0 * H);
        let (d, g) = shape.gradient(p);
        prop_assert_eq!(d, shape.signed_distance(p));
        let num = numeric_gradient(&shape, p);
        let err = (g - num).norm();
        prop_assert!(err <= 1e-6 * num.norm().max(1.0),
            "{} at {:?}: analytic {:?} numeric {:?} err {:e}", shape.kind(), p, g, num, err);
        // project: normal = normalised gradient (a unit vector), closest = p − d·n.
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
        prop_assert_eq!(shape.contains(p), d < 0.0);
    }

    #[test]
    fn closest_on_surface_exactly_at_degenerate_points(shape in arb_primitive()) {
        // Centres / segment points / box centres: the one-sided conventions still land on the
        // surface.
        let pr = shape.project(core_point(&shape));
        prop_assert!(shape.signed_distance(pr.closest).abs() < 1e-12);
        prop_assert!((pr.normal.norm() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn aabb_is_conservative(
        shape in arb_shape(),
        (seed, pick, offset, near) in arb_query(),
    ) {
        let p = query_point(&shape, seed, pick, offset, near);
        let bb = shape.aabb();
        prop_assert!((0..3).all(|i| bb.0[i] <= bb.1[i]));
        if !in_box(p, bb, 0.0) {
            prop_assert!(shape.signed_distance(p) > -1e-12,
                "{} at {:?} outside aabb {:?} but sdf {}", shape.kind(), p, bb,
                shape.signed_distance(p));
        }
        // The closest point of a primitive is always inside its box.
        if shape.kind() != "smooth_union" {
            prop_assert!(in_box(shape.project(p).closest, bb, 1e-12));
        }
    }

    #[test]
    fn aabb_holds_surface_points(
        shape in arb_shape(),
        dirs in prop::collection::vec(arb_vec(-1.0, 1.0), 16),
    ) {
        // Surface points found by bisection along rays from every leaf's core: exact surface
        // points of the union too, not only of its members.
        let bb = shape.aabb();
        let mut leaves = Vec::new();
        collect_leaves(&shape, &mut leaves);
        for leaf in leaves {
            for dir in &dirs {
                let n = dir.norm();
                if n < 1e-3 {
                    continue;
                }
                if let Some(s) = surface_on_ray(&shape, core_point(leaf), dir / n) {
                    prop_assert!(in_box(s, bb, 1e-12), "{} surface {:?} outside {:?}",
                        shape.kind(), s, bb);
                }
            }
        }
    }

    #[test]
    fn segment_direction_stays_perpendicular(
        a in arb_vec(-1.0, 1.0),
        b in arb_vec(-1.0, 1.0),
        t in 0.01..0.99f64,
        off in arb_vec(-1.0, 1.0),
        scale in prop_oneof![Just(1.0), Just(1e-9), Just(1e-14)],
    ) {
        // Beside the segment, even within rounding of it, the direction is perpendicular to
        // it; the fixed perpendicular is a unit vector orthogonal to its argument.
        let ab = b - a;
        prop_assume!(ab.norm() > 1e-3 && off.norm() > 1e-3);
        let perp = off - ab * (off.dot(&ab) / ab.norm_squared());
        prop_assume!(perp.norm() > 1e-3);
        let p = a + ab * t + perp * scale;
        let (dist, dir) = segment_distance(p, a, b);
        prop_assert!((dir.norm() - 1.0).abs() < 1e-15);
        prop_assert!(dir.dot(&ab).abs() <= 1e-14 * ab.norm(), "{:e}", dir.dot(&ab));
        prop_assert!((dist - perp.norm() * scale).abs() < 1e-14);
        let n = perpendicular(ab);
        prop_assert!((n.norm() - 1.0).abs() < 1e-15 && n.dot(&ab).abs() < 1e-15);
    }
}
