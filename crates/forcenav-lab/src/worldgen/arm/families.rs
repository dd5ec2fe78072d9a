//! One generator per arm [`Family`]: the goal and the obstacles of a candidate arm world, drawn
//! around fig12-arm-disk-pi's (the disk of radius 3.5 cm at (0.535, 0.36) and the Π of three
//! capsules, 12 × 11 cm, centred at (0.38, 0.605), open towards −x, with the goal inside it).
//!
//! The start is the base's (the arm's start pose is never redrawn), so every generator gets
//! the arm's joint positions at the start ([`Pose`]) and keeps [`CLEARANCE`] between each
//! obstacle it places and every link there, and between each obstacle and the goal; the other
//! checks (compiling, the arm validation, reachability) are [`super::generate`]'s. Every
//! number is computed with `+ − × ÷ √` from the seeded stream and rounded to 0.1 mm, as the
//! point-mass families are ([`crate::worldgen::draw`]): rotations are drawn as unit vectors
//! `unit(1, m)`, never as angles through `sin`/`cos`.
//!
//! What it is not: the checks, and the point-mass families (`worldgen::families`).

use forcenav_control::math::{vec2, Vec2};

use super::super::draw::{capsule, cross, disk, group, perp, qv, rotate, unit, Draw};
use super::super::{Family, CLEARANCE};
use super::reach::link_clearance;
use forcenav_sim::scenario::ObstacleSpec;
use forcenav_sim::world::shapes::PointQuery;

/// Tries per obstacle before the candidate is given up.
const TRIES: u32 = 100;

/// fig12's disk: centre and radius (m).
const DISK: ([f64; 2], f64) = ([0.535, 0.36], 0.035);
/// fig12's Π: centre, width (along x), height (m).
const PI: ([f64; 2], f64, f64) = ([0.38, 0.605], 0.12, 0.11);
/// fig12's goal, relative to the Π's centre (m).
const GOAL_IN_PI: [f64; 2] = [-0.005, -0.005];
/// Capsule radius and blend of the Π's walls (m), fig12's.
const PI_WALL: f64 = 0.01;

/// The arm at its start configuration: joint positions (base first, tip last), link radius.
pub(crate) struct Pose {
    /// Joint positions at the start, the base (origin) first and the tip last (m).
    pub(crate) joints: Vec<Vec2>,
    /// The links' capsule radius (m).
    pub(crate) link_radius: f64,
    /// Σ of the link lengths (m).
    pub(crate) reach: f64,
}

/// What an arm family's generator draws: goal and obstacles.
pub(crate) struct ArmCandidate {
    pub(crate) goal: Vec2,
    pub(crate) obstacles: Vec<ObstacleSpec>,
}

/// A candidate of the arm family `family`.
pub(crate) fn candidate(family: Family, d: &mut Draw, pose: &Pose) -> Option<ArmCandidate> {
    match family {
        Family::ArmMoved => moved(d, pose),
        Family::ArmExtra => extra(d, pose),
        Family::ArmEdgeOfReach => edge_of_reach(d, pose),
        Family::ArmNearBase => near_base(d, pose),
        Family::ArmLinkFirst => link_first(d, pose),
        Family::ArmEnclosedGoal => enclosed(d, pose),
        f => unreachable!("{f} is not an arm family"),
    }
}

/// Whether obstacle `o` keeps [`CLEARANCE`] from every link of the arm at the start and from
/// the goal `g`.
fn clear_of(o: &ObstacleSpec, pose: &Pose, g: Vec2) -> bool {
    let s = o.to_shape();
    if s.signed_distance(g) < CLEARANCE {
        return false;
    }
    let shapes = [&s];
    pose.joints.windows(2).all(|w| {
        link_clearance(&shapes, w[0], w[1], pose.link_radius, &|l, _| {
            l >= CLEARANCE
        })
        .0 >= CLEARANCE
    })
}

/// A rotation `(cos, sin)` by the angle `atan(m)`, `m` drawn in `[lo, hi)` (exact:
/// `unit(1, m)`).
fn turn(d: &mut Draw, lo: f64, hi: f64) -> (f64, f64) {
    let u = unit(vec2(1.0, d.range(lo, hi)));
    (u.x, u.y)
}

/// fig12's disk moved by up to ±5 cm in x and ±4 cm in y, radius 2.5–5 cm.
fn moved_disk(d: &mut Draw) -> ObstacleSpec {
    let c = vec2(
        DISK.0[0] + d.range(-0.05, 0.05),
        DISK.0[1] + d.range(-0.04, 0.04),
    );
    disk(c, d.range(0.025, 0.05))
}

/// A Π (one smooth-union group of capsules of radius 1 cm, blend 1 cm, as fig12's) centred at
/// `c`, `w` × `h` before the rotation `rot`, open towards its local −x. Also the point `local` (in the Π's frame) in world coordinates, rounded.
fn pi(c: Vec2, w: f64, h: f64, rot: (f64, f64), local: Vec2) -> (ObstacleSpec, Vec2) {
    let p = |x: f64, y: f64| c + rotate(vec2(x, y), rot);
    let (x0, x1, y0, y1) = (-w / 2.0, w / 2.0, -h / 2.0, h / 2.0);
    let members = vec![
        capsule(p(x0, y0), p(x1, y0), PI_WALL),
        capsule(p(x0, y1), p(x1, y1), PI_WALL),
        capsule(p(x1, y0), p(x1, y1), PI_WALL),
    ];
    (group(PI_WALL, members), qv(p(local.x, local.y)))
}

/// fig12's Π, unmoved, and fig12's goal.
fn fig12_pi() -> (ObstacleSpec, Vec2) {
    pi(
        vec2(PI.0[0], PI.0[1]),
        PI.1,
        PI.2,
        (1.0, 0.0),
        vec2(GOAL_IN_PI[0], GOAL_IN_PI[1]),
    )
}

/// Pushes the obstacles `os` onto `c` if each keeps clear of the arm and the goal.
fn push_all(c: &mut ArmCandidate, pose: &Pose, os: Vec<ObstacleSpec>) -> bool {
    for o in os {
        if !clear_of(&o, pose, c.goal) {
            return false;
        }
        c.obstacles.push(o);
    }
    true
}

/// Adds the obstacle `make` draws, retried up to [`TRIES`] times until it keeps clear of the
/// arm and the goal; `false` if it never does.
fn add(
    d: &mut Draw,
    c: &mut ArmCandidate,
    pose: &Pose,
    make: impl Fn(&mut Draw) -> ObstacleSpec,
) -> bool {
    for _ in 0..TRIES {
        let o = make(d);
        if clear_of(&o, pose, c.goal) {
            c.obstacles.push(o);
            return true;
        }
    }
    false
}

/// fig12's disk and Π moved, resized and rotated: the disk as [`moved_disk`]; the Π's centre
/// moved by up to ±3 cm, 10–14 cm × 10–13 cm, turned by up to ±29° (`atan 0.55`); the goal
/// inside it, 0–3 cm from fig12's place towards the opening and up to ±1.2 cm across.
fn moved(d: &mut Draw, pose: &Pose) -> Option<ArmCandidate> {
    let c = vec2(
        PI.0[0] + d.range(-0.03, 0.03),
        PI.0[1] + d.range(-0.03, 0.03),
    );
    let (w, h) = (d.range(0.10, 0.14), d.range(0.10, 0.13));
    let rot = turn(d, -0.55, 0.55);
    let local = vec2(GOAL_IN_PI[0] - d.range(0.0, 0.03), d.range(-0.012, 0.012));
    let (p, g) = pi(c, w, h, rot, local);
    let mut cand = ArmCandidate {
        goal: g,
        obstacles: Vec::new(),
    };
    let dk = moved_disk(d);
    push_all(&mut cand, pose, vec![dk, p]).then_some(cand)
}

/// fig12's Π and goal, its disk moved ([`moved_disk`]), and 1–4 extra shapes centred in
/// [0.2, 0.7] × [0.1, 0.7] m: a disk (radius 1.5–4 cm) or a capsule (length 4–10 cm, radius
/// 0.5–1.5 cm, any direction), one chance in two each.
fn extra(d: &mut Draw, pose: &Pose) -> Option<ArmCandidate> {
    let (p, g) = fig12_pi();
    let mut cand = ArmCandidate {
        goal: g,
        obstacles: Vec::new(),
    };
    let dk = moved_disk(d);
    if !push_all(&mut cand, pose, vec![dk, p]) {
        return None;
    }
    for _ in 0..d.int(1, 4) {
        let placed = add(d, &mut cand, pose, |d| {
            let c = vec2(d.range(0.2, 0.7), d.range(0.1, 0.7));
            if d.chance(0.5) {
                disk(c, d.range(0.015, 0.04))
            } else {
                let u = d.unit() * (0.5 * d.range(0.04, 0.1));
                capsule(c - u, c + u, d.range(0.005, 0.015))
            }
        });
        if !placed {
            return None;
        }
    }
    Some(cand)
}

/// A unit vector at an angle in `[atan lo, atan hi]` from +x (`0 < lo < hi`), by rejection.
fn direction(d: &mut Draw, lo: f64, hi: f64) -> Vec2 {
    loop {
        let u = d.unit();
        if u.x > 0.0 && u.y >= lo * u.x && u.y <= hi * u.x {
            return u;
        }
    }
}

/// The goal 92.5–98.75 % of the reach from the base (0.74–0.79 m for paper-3r) at 23–69° from
/// +x (slopes 0.4228–2.572); fig12's disk moved, and a disk (radius 2–4 cm) beside the
/// stretched arm's line: 80 % of the way to the goal, 3–8 cm to either side of it.
fn edge_of_reach(d: &mut Draw, pose: &Pose) -> Option<ArmCandidate> {
    let u = direction(d, 0.4228, 2.572);
    let g = qv(u * (pose.reach * d.range(0.925, 0.9875)));
    let mut cand = ArmCandidate {
        goal: g,
        obstacles: Vec::new(),
    };
    let dk = moved_disk(d);
    let side = perp(u) * (d.sign() * d.range(0.03, 0.08));
    let near = disk(g * 0.8 + side, d.range(0.02, 0.04));
    push_all(&mut cand, pose, vec![dk, near]).then_some(cand)
}

/// The goal 12–20 cm from the base at 17–80° from +x (slopes 0.3093–5.798), the arm folded;
/// fig12's disk moved, and a disk (radius 2–3.5 cm) at (0.33, 0.17–0.23) m.
fn near_base(d: &mut Draw, pose: &Pose) -> Option<ArmCandidate> {
    let u = direction(d, 0.3093, 5.798);
    let g = qv(u * d.range(0.12, 0.2));
    let mut cand = ArmCandidate {
        goal: g,
        obstacles: Vec::new(),
    };
    let dk = moved_disk(d);
    let near = disk(vec2(0.33, 0.2 + d.range(-0.03, 0.03)), d.range(0.02, 0.035));
    push_all(&mut cand, pose, vec![dk, near]).then_some(cand)
}

/// fig12's Π and goal and its disk moved, and one disk (radius 1.5–3 cm) that a link meets
/// before the tip: beside link 1 (two chances in three), 15–35 cm from the base on a ray
/// turned 11–26° (slopes 0.2027–0.4831) counter-clockwise from link 1 at the start — the side
/// the base joint turns to on its way to the goal; or beside link 2, 20–90 % along it, 3–6 cm
/// off it on either side.
fn link_first(d: &mut Draw, pose: &Pose) -> Option<ArmCandidate> {
    let (p, g) = fig12_pi();
    let mut cand = ArmCandidate {
        goal: g,
        obstacles: Vec::new(),
    };
    let dk = moved_disk(d);
    if !push_all(&mut cand, pose, vec![dk, p]) {
        return None;
    }
    let j = &pose.joints;
    let placed = add(d, &mut cand, pose, |d| {
        if d.below(3) < 2 {
            let u1 = unit(j[1] - j[0]);
            let rot = turn(d, 0.2027, 0.4831);
            let c = j[0] + rotate(u1, rot) * d.range(0.15, 0.35);
            disk(c, d.range(0.015, 0.03))
        } else {
            let (a, b) = (j[1], j[2]);
            let c = a + (b - a) * d.range(0.2, 0.9);
            let n = perp(unit(b - a)) * (d.sign() * d.range(0.03, 0.06));
            disk(c + n, d.range(0.015, 0.03))
        }
    });
    placed.then_some(cand)
}

/// Whether `u` lies in the counter-clockwise sector from `a` to `b` (exact: signs of cross
/// products).
fn in_sector(u: Vec2, a: Vec2, b: Vec2) -> bool {
    let (ca, cb) = (cross(a, u) >= 0.0, cross(u, b) >= 0.0);
    if cross(a, b) >= 0.0 {
        ca && cb
    } else {
        ca || cb
    }
}

/// A unit vector in the counter-clockwise sector from `a` to `b`, by rejection.
fn in_sector_unit(d: &mut Draw, a: Vec2, b: Vec2) -> Vec2 {
    loop {
        let u = d.unit();
        if in_sector(u, a, b) {
            return u;
        }
    }
}

/// `(cos, sin)` of 15°, to 4 decimals (only for sector tests, never emitted).
const DEG15: (f64, f64) = (0.9659, 0.2588);

/// An enclosed goal for the arm: two straight walls (capsules of radius 1 cm) along rays from
/// the base, from 6–10 cm out to 0.92 m (beyond the reach), one at −100° to −40° and one at
/// 100° to 150° from +x, so that no link can turn across either and the arm is confined to
/// the sector of its start pose (fig12's arm lies between 22° and 58°); the goal in the other
/// sector, 35–70 cm from the base and at least 15° from both walls, where a configuration
/// with every link clear exists (the arm validation checks it) but none the arm can get to —
/// reaching round a wall's inner end, links 2 and 3 take the tip at most 20 cm from the base.
/// fig12's disk moved. Never reachable.
///
/// (A ring round the goal, as the point-mass family has, is no enclosed goal for an arm: its
/// links would cross the ring at every configuration placing the tip inside, and the arm
/// validation refuses such a goal.)
fn enclosed(d: &mut Draw, pose: &Pose) -> Option<ArmCandidate> {
    let wa = in_sector_unit(d, vec2(-0.1736, -0.9848), vec2(0.7660, -0.6428));
    let wb = in_sector_unit(d, vec2(-0.1736, 0.9848), vec2(-0.8660, 0.5));
    let from = rotate(wb, DEG15);
    let to = rotate(wa, (DEG15.0, -DEG15.1));
    let u = in_sector_unit(d, from, to);
    let g = qv(u * d.range(0.35, 0.7));
    let mut cand = ArmCandidate {
        goal: g,
        obstacles: Vec::new(),
    };
    let (ra, rb) = (d.range(0.06, 0.1), d.range(0.06, 0.1));
    let walls = vec![
        capsule(wa * ra, wa * 0.92, PI_WALL),
        capsule(wb * rb, wb * 0.92, PI_WALL),
    ];
    if !push_all(&mut cand, pose, walls) {
        return None;
    }
    let placed = add(d, &mut cand, pose, moved_disk);
    placed.then_some(cand)
}

#[cfg(test)]
mod tests {
    use super::super::super::draw::{len, q};
    use super::*;

    #[test]
    fn turn_is_a_rotation_by_the_drawn_slope() {
        let mut d = Draw::new(5);
        for _ in 0..100 {
            let (c, s) = turn(&mut d, -0.55, 0.55);
            assert!((c * c + s * s - 1.0).abs() < 1e-15);
            assert!(c > 0.0 && (s / c).abs() <= 0.55 + 1e-15);
        }
        let u = direction(&mut d, 0.4228, 2.572);
        assert!((len(u) - 1.0).abs() < 1e-15 && u.y / u.x >= 0.4228);
        assert_eq!(q(0.12345), 0.1235);
    }
}
