//! The 3-D families' shapes, drawn in a local frame — start on −x, goal on +x — then turned by
//! a random rotation and moved by a random offset: clutter of spheres, capsules and boxes;
//! cups and U-channels opening away from the goal (toward the start), tilted; rooms with one
//! door; walls with a slit; goals a few centimetres from a wall; enclosed goals.
//!
//! What it is not: reachability ([`super::reach`]) or the choice of family
//! ([`crate::worldgen::Mix`]).

use forcenav_control::math::{vec3, Matrix3, Vec3};
use forcenav_sim::scenario::ObstacleSpec;
use forcenav_sim::world::shapes::Shape3;

use crate::worldgen::draw::{q, Draw};
use crate::worldgen::Family;

/// A drawn 3-D world before its checks: start, goal, obstacles, the designed gap if any.
pub(crate) struct Candidate3 {
    pub(crate) start: Vec3,
    pub(crate) goal: Vec3,
    pub(crate) obstacles: Vec<ObstacleSpec>,
    pub(crate) gap: Option<f64>,
}

/// Wall thickness of plates (half, m).
const PLATE: f64 = 0.005;

/// Edge rounding of plates (m).
const ROUNDING: f64 = 0.003;

/// The scene's placement: a rotation and an offset.
struct Frame {
    r: Matrix3<f64>,
    offset: Vec3,
}

impl Frame {
    fn draw(d: &mut Draw) -> Frame {
        let rpy = vec3(
            d.range(-std::f64::consts::PI, std::f64::consts::PI),
            d.range(-1.0, 1.0).asin(),
            d.range(-std::f64::consts::PI, std::f64::consts::PI),
        );
        let offset = vec3(d.range(-0.1, 0.1), d.range(-0.1, 0.1), d.range(-0.1, 0.1));
        Frame {
            r: Shape3::rpy_rotation(rpy),
            offset,
        }
    }

    fn point(&self, p: Vec3) -> Vec3 {
        self.r * p + self.offset
    }
}

fn qv3(v: Vec3) -> [f64; 3] {
    [q(v.x), q(v.y), q(v.z)]
}

/// The rpy of a rotation matrix R = Rz(yaw)·Ry(pitch)·Rx(roll).
fn rpy_of(r: &Matrix3<f64>) -> Vec3 {
    let pitch = (-r[(2, 0)]).clamp(-1.0, 1.0).asin();
    vec3(
        r[(2, 1)].atan2(r[(2, 2)]),
        pitch,
        r[(1, 0)].atan2(r[(0, 0)]),
    )
}

/// A box of the local frame (centre, half extents, its own local rotation `tilt`) placed in
/// the world by `f`.
fn plate(f: &Frame, tilt: &Matrix3<f64>, center: Vec3, half: Vec3) -> ObstacleSpec {
    let r = f.r * tilt;
    ObstacleSpec::Box {
        center: qv3(f.point(tilt * center)),
        half_extents: qv3(half),
        rounding: ROUNDING,
        rpy: qv3(rpy_of(&r)),
    }
}

fn group(members: Vec<ObstacleSpec>) -> ObstacleSpec {
    ObstacleSpec::Group {
        blend: 0.0,
        members,
    }
}

/// A small random tilt (about y and z, up to `max` rad each).
fn tilt(d: &mut Draw, max: f64) -> Matrix3<f64> {
    Shape3::rpy_rotation(vec3(0.0, d.range(-max, max), d.range(-max, max)))
}

/// The start and goal of the local frame, jittered, and placed.
fn endpoints(d: &mut Draw, f: &Frame, start_x: f64, goal_x: f64) -> (Vec3, Vec3) {
    let s = vec3(start_x, d.range(-0.03, 0.03), d.range(-0.03, 0.03));
    let g = vec3(goal_x, d.range(-0.02, 0.02), d.range(-0.02, 0.02));
    (f.point(s), f.point(g))
}

/// The six plates of a box of half size `h` about `c` (local frame), with the wall of index
/// `door` (0: −x, 1: +x, 2: −y, 3: +y, 4: −z, 5: +z) split round a square door of side `w`
/// (no door when `w` = 0).
fn room(f: &Frame, c: Vec3, h: f64, door: usize, w: f64) -> Vec<ObstacleSpec> {
    let id = Matrix3::identity();
    let mut out = Vec::new();
    for wall in 0..6 {
        let axis = wall / 2;
        let sign = if wall % 2 == 0 { -1.0 } else { 1.0 };
        let mut center = c;
        center[axis] += sign * h;
        let mut half = Vec3::repeat(h);
        half[axis] = PLATE;
        if wall != door || w <= 0.0 {
            out.push(plate(f, &id, center, half));
            continue;
        }
        // Split round the door: two full-length strips along u, two short ones along v.
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        let side = (h - w / 2.0) / 2.0;
        for s in [-1.0, 1.0] {
            let mut cc = center;
            cc[u] += s * (w / 2.0 + side);
            let mut hh = half;
            hh[u] = side;
            out.push(plate(f, &id, cc, hh));
            let mut cc = center;
            cc[v] += s * (w / 2.0 + side);
            let mut hh = half;
            hh[u] = w / 2.0;
            hh[v] = side;
            out.push(plate(f, &id, cc, hh));
        }
    }
    out
}

fn clutter(d: &mut Draw, f: &Frame) -> Candidate3 {
    let (start, goal) = endpoints(d, f, -0.35, 0.3);
    let mut obstacles = Vec::new();
    for _ in 0..d.int(4, 9) {
        let c = vec3(
            d.range(-0.22, 0.2),
            d.range(-0.12, 0.12),
            d.range(-0.12, 0.12),
        );
        let o = match d.below(3) {
            0 => ObstacleSpec::Sphere {
                center: qv3(f.point(c)),
                radius: q(d.range(0.02, 0.06)),
            },
            1 => {
                let dir = vec3(d.range(-1.0, 1.0), d.range(-1.0, 1.0), d.range(-1.0, 1.0));
                let dir = dir / dir.norm().max(1e-3);
                let l = d.range(0.03, 0.08);
                ObstacleSpec::Capsule {
                    a: qv3(f.point(c - dir * l)).to_vec(),
                    b: qv3(f.point(c + dir * l)).to_vec(),
                    radius: q(d.range(0.01, 0.03)),
                }
            }
            _ => {
                let t = Shape3::rpy_rotation(vec3(
                    d.range(-3.0, 3.0),
                    d.range(-1.5, 1.5),
                    d.range(-3.0, 3.0),
                ));
                let half = vec3(
                    d.range(0.01, 0.05),
                    d.range(0.01, 0.05),
                    d.range(0.01, 0.05),
                );
                let r = f.r * t;
                ObstacleSpec::Box {
                    center: qv3(f.point(c)),
                    half_extents: qv3(half),
                    rounding: q(d.range(0.003, 0.01)),
                    rpy: qv3(rpy_of(&r)),
                }
            }
        };
        obstacles.push(o);
    }
    Candidate3 {
        start,
        goal,
        obstacles,
        gap: None,
    }
}

/// A cup (five plates) or a U-channel (three), open toward −x (the start), its bottom between
/// start and goal, tilted by up to 25°.
fn cup(d: &mut Draw, f: &Frame, channel: bool) -> Candidate3 {
    let (start, goal) = endpoints(d, f, -0.35, 0.25);
    let t = tilt(d, 0.45);
    let depth = d.range(0.08, 0.14) / 2.0;
    let w = d.range(0.06, 0.11);
    let long = if channel { d.range(0.12, 0.18) } else { w };
    let xb = d.range(0.0, 0.08);
    let mut m = vec![plate(f, &t, vec3(xb, 0.0, 0.0), vec3(PLATE, w, long))];
    m.push(plate(
        f,
        &t,
        vec3(xb - depth, w, 0.0),
        vec3(depth, PLATE, long),
    ));
    m.push(plate(
        f,
        &t,
        vec3(xb - depth, -w, 0.0),
        vec3(depth, PLATE, long),
    ));
    if !channel {
        m.push(plate(
            f,
            &t,
            vec3(xb - depth, 0.0, w),
            vec3(depth, w, PLATE),
        ));
        m.push(plate(
            f,
            &t,
            vec3(xb - depth, 0.0, -w),
            vec3(depth, w, PLATE),
        ));
    }
    Candidate3 {
        start,
        goal,
        obstacles: vec![group(m)],
        gap: None,
    }
}

/// A closed room round the goal with one door of 3–6 cm in a random wall, or (enclosed) none.
fn room_family(d: &mut Draw, f: &Frame, door: bool) -> Candidate3 {
    let h = d.range(0.08, 0.13);
    let (start, _) = endpoints(d, f, -0.4, 0.0);
    let goal = f.point(vec3(
        d.range(-0.3, 0.3) * h,
        d.range(-0.3, 0.3) * h,
        d.range(-0.3, 0.3) * h,
    ));
    let w = if door { d.range(0.03, 0.06) } else { 0.0 };
    let wall = d.below(6) as usize;
    Candidate3 {
        start,
        goal,
        obstacles: vec![group(room(f, Vec3::zeros(), h, wall, w))],
        gap: door.then_some(w),
    }
}

/// A wall across the way with a square slit of 2–5 cm, off the axis by up to 8 cm, at the
/// mouth of a closed tube round the goal (so that the slit is the only way in).
fn slit(d: &mut Draw, f: &Frame) -> Candidate3 {
    let (start, goal) = endpoints(d, f, -0.35, 0.12);
    let e = 0.13;
    let w = d.range(0.02, 0.05);
    let off = vec3(0.0, d.range(-0.06, 0.06), d.range(-0.06, 0.06));
    let id = Matrix3::identity();
    let mut m = room(f, vec3(0.13, 0.0, 0.0), e, 0, 0.0);
    // The −x wall (index 0) of the tube, replaced by one with the slit off its centre.
    m.remove(0);
    let x = 0.0;
    let (lo_y, hi_y) = (off.y - w / 2.0, off.y + w / 2.0);
    let (lo_z, hi_z) = (off.z - w / 2.0, off.z + w / 2.0);
    let strip = |a: f64, b: f64| ((a + b) / 2.0, (b - a) / 2.0);
    let (cy0, hy0) = strip(-e, lo_y);
    let (cy1, hy1) = strip(hi_y, e);
    m.push(plate(f, &id, vec3(x, cy0, 0.0), vec3(PLATE, hy0, e)));
    m.push(plate(f, &id, vec3(x, cy1, 0.0), vec3(PLATE, hy1, e)));
    let (cz0, hz0) = strip(-e, lo_z);
    let (cz1, hz1) = strip(hi_z, e);
    m.push(plate(
        f,
        &id,
        vec3(x, off.y, cz0),
        vec3(PLATE, w / 2.0, hz0),
    ));
    m.push(plate(
        f,
        &id,
        vec3(x, off.y, cz1),
        vec3(PLATE, w / 2.0, hz1),
    ));
    Candidate3 {
        start,
        goal,
        obstacles: vec![group(m)],
        gap: Some(w),
    }
}

/// The goal 1–3 cm in front of a wall (on the start's side), the wall tilted by up to 30°.
fn goal_at_wall(d: &mut Draw, f: &Frame) -> Candidate3 {
    let gap = d.range(0.01, 0.03);
    let (start, _) = endpoints(d, f, -0.35, 0.0);
    let t = tilt(d, 0.5);
    let e = d.range(0.08, 0.15);
    let wall = plate(f, &t, vec3(gap + PLATE, 0.0, 0.0), vec3(PLATE, e, e));
    Candidate3 {
        start,
        goal: f.point(Vec3::zeros()),
        obstacles: vec![wall],
        gap: Some(gap),
    }
}

/// One candidate of a 3-D family (`None`: the family is not a 3-D one).
pub(crate) fn candidate3(family: Family, d: &mut Draw) -> Option<Candidate3> {
    let f = Frame::draw(d);
    Some(match family {
        Family::Clutter3d => clutter(d, &f),
        Family::Cup3d => cup(d, &f, false),
        Family::Channel3d => cup(d, &f, true),
        Family::Room3d => room_family(d, &f, true),
        Family::Slit3d => slit(d, &f),
        Family::GoalAtWall3d => goal_at_wall(d, &f),
        Family::Enclosed3d => room_family(d, &f, false),
        _ => return None,
    })
}
