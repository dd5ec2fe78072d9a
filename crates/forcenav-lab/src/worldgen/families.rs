//! One generator per [`Family`]: start, goal and obstacles of a candidate world.
//!
//! Each returns `None` when a draw cannot be completed (a shape that will not fit after a
//! bounded number of tries); [`super::generate`] then draws again from the same stream, and
//! checks what it gets (limits, clearance, reachability) on the compiled world. All sizes are
//! in metres; every number is rounded to 0.1 mm as it is drawn ([`super::draw`]).
//!
//! What it is not: the checks, which are [`super::generate`]'s.

use forcenav_control::math::Vec2;

use super::draw::{
    capsule, capsule_parts, cross, disk, group, len, perp, q, qv, rotate, rotation, rounded_box,
    segment_segment, unit, Draw,
};
use super::{Candidate, Family, CLEARANCE, OBSTACLE_LIMIT, POINT_LIMIT};
use forcenav_sim::scenario::ObstacleSpec;
use forcenav_sim::world::shapes::PointQuery;

/// Tries per extra obstacle before the candidate is given up.
const TRIES: u32 = 100;

/// Start and goal are drawn within this radius (m), inside [`POINT_LIMIT`].
const DRAW_RADIUS: f64 = 0.8;
const _: () = assert!(DRAW_RADIUS <= POINT_LIMIT);

/// A candidate of `family`.
pub(crate) fn candidate(family: Family, d: &mut Draw) -> Option<Candidate> {
    match family {
        Family::Clutter => clutter(d),
        Family::UShape => u_shape(d),
        Family::Room => room(d),
        Family::NarrowGap => narrow_gap(d),
        Family::GoalAtWall => goal_at_wall(d),
        Family::Grazing => grazing(d),
        Family::ConcaveCorner => concave_corner(d),
        Family::EnclosedGoal => enclosed_goal(d),
        f => unreachable!("{f} is an arm family (worldgen::arm)"),
    }
}

/// Start and goal, rounded, at least `min_sep` apart.
fn start_goal(d: &mut Draw, min_sep: f64) -> (Vec2, Vec2) {
    loop {
        let s = qv(d.in_disk(DRAW_RADIUS));
        let g = qv(d.in_disk(DRAW_RADIUS));
        if len(g - s) >= min_sep {
            return (s, g);
        }
    }
}

/// `v` turned by a random angle of up to `atan(m)` either way (exact: `v + m·u·v⊥`,
/// normalised).
fn tilt(d: &mut Draw, v: Vec2, m: f64) -> Vec2 {
    unit(v + perp(v) * d.range(-m, m))
}

/// Whether obstacle `o` keeps [`CLEARANCE`] from every point of `pts`.
fn clear_of(o: &ObstacleSpec, pts: &[Vec2]) -> bool {
    let s = o.to_shape();
    pts.iter().all(|&p| s.signed_distance(p) >= CLEARANCE)
}

/// Whether obstacle `o`'s bounding box lies within [`OBSTACLE_LIMIT`].
fn fits(o: &ObstacleSpec) -> bool {
    let (lo, hi) = o.to_shape().aabb();
    [(lo.x, lo.y), (lo.x, hi.y), (hi.x, lo.y), (hi.x, hi.y)]
        .iter()
        .all(|&(x, y)| (x * x + y * y).sqrt() <= OBSTACLE_LIMIT)
}

/// A disk, capsule or rounded box (one chance in three each) of random size and pose centred
/// at `c`: disk radius 1–8 cm; capsule half length 2–15 cm, radius 0.5–3 cm; box half
/// extents 1–10 cm, corner radius 0.2–2 cm, angle uniform in [0, π).
fn random_shape(d: &mut Draw, c: Vec2) -> ObstacleSpec {
    match d.below(3) {
        0 => disk(c, d.range(0.01, 0.08)),
        1 => {
            let u = d.unit();
            let hl = d.range(0.02, 0.15);
            capsule(c - u * hl, c + u * hl, d.range(0.005, 0.03))
        }
        _ => {
            let half = Vec2::new(d.range(0.01, 0.1), d.range(0.01, 0.1));
            let angle = d.range(0.0, std::f64::consts::PI);
            rounded_box(c, half, angle, d.range(0.002, 0.02))
        }
    }
}

/// Adds `n` random shapes to `c`, each clear of start and goal and inside the limits: six in
/// ten centred within 15 cm of a point of the start–goal segment (15–85 % along it), the
/// rest anywhere within 0.85 m of the origin. `false` if one would not fit in [`TRIES`].
fn add_clutter(d: &mut Draw, c: &mut Candidate, n: u32) -> bool {
    for _ in 0..n {
        let mut placed = false;
        for _ in 0..TRIES {
            let centre = if d.chance(0.6) {
                c.start + (c.goal - c.start) * d.range(0.15, 0.85) + d.in_disk(0.15)
            } else {
                d.in_disk(0.85)
            };
            let o = random_shape(d, centre);
            if fits(&o) && clear_of(&o, &[c.start, c.goal]) {
                c.obstacles.push(o);
                placed = true;
                break;
            }
        }
        if !placed {
            return false;
        }
    }
    true
}

/// A candidate with start, goal and no obstacles yet.
fn empty(start: Vec2, goal: Vec2) -> Candidate {
    Candidate {
        start,
        goal,
        obstacles: Vec::new(),
        gap: None,
    }
}

/// Adds the structure `o` if it fits and keeps clear of start and goal, then 0–2 clutter
/// shapes.
fn with_extras(d: &mut Draw, mut c: Candidate, o: ObstacleSpec) -> Option<Candidate> {
    if !fits(&o) || !clear_of(&o, &[c.start, c.goal]) {
        return None;
    }
    c.obstacles.push(o);
    let n = d.int(0, 2);
    add_clutter(d, &mut c, n).then_some(c)
}

/// 3–12 random shapes; start and goal at least 30 cm apart.
fn clutter(d: &mut Draw) -> Option<Candidate> {
    let (s, g) = start_goal(d, 0.3);
    let mut c = empty(s, g);
    let n = d.int(3, 12);
    add_clutter(d, &mut c, n).then_some(c)
}

/// The start in a U that opens away from the goal: the base 4–12 cm ahead of the start
/// (towards the goal, the axis tilted by up to ±22°), half width 5–20 cm, arms reaching
/// 3–20 cm behind the start; walls 0.5–2 cm thick, blend 0.5–1.5 cm; 0–2 extra shapes.
fn u_shape(d: &mut Draw) -> Option<Candidate> {
    let (s, g) = start_goal(d, 0.35);
    let axis = tilt(d, unit(g - s), 0.4);
    let n = perp(axis);
    let ahead = d.range(0.04, 0.12);
    let half = d.range(0.05, 0.2);
    let depth = ahead + d.range(0.03, 0.2);
    let r = q(d.range(0.005, 0.02));
    let k = d.range(0.005, 0.015);
    let base = s + axis * ahead;
    let (p1, p2) = (base + n * half, base - n * half);
    let u = group(
        k,
        vec![
            capsule(p1, p2, r),
            capsule(p1, p1 - axis * depth, r),
            capsule(p2, p2 - axis * depth, r),
        ],
    );
    with_extras(d, empty(s, g), u)
}

/// The start in a rectangular room (half sizes 8–22 cm, axis towards the goal tilted by up
/// to ±27°) with one door 3–12 cm wide in the back or a side wall, never the wall facing the
/// goal; the goal outside; walls 0.5–1.5 cm thick, blend 0.5–1.2 cm; 0–2 extra shapes.
fn room(d: &mut Draw) -> Option<Candidate> {
    let (s, g) = start_goal(d, 0.4);
    let axis = tilt(d, unit(g - s), 0.5);
    let n = perp(axis);
    let (hx, hy) = (d.range(0.08, 0.22), d.range(0.08, 0.22));
    let r = q(d.range(0.005, 0.015));
    let k = d.range(0.005, 0.012);
    let ox = d.range(-(hx - 0.04), hx - 0.04);
    let oy = d.range(-(hy - 0.04), hy - 0.04);
    let c = s - axis * ox - n * oy;
    let fp = qv(c + axis * hx + n * hy);
    let fm = qv(c + axis * hx - n * hy);
    let bp = qv(c - axis * hx + n * hy);
    let bm = qv(c - axis * hx - n * hy);
    // Walls: front (facing the goal), left, right, back.
    let walls = [(fp, fm), (fp, bp), (fm, bm), (bp, bm)];
    let door = 1 + d.below(3) as usize;
    let width = d.range(0.03, 0.12);
    let (p, qq) = walls[door];
    let lw = len(qq - p);
    let margin = width / 2.0 + r + 0.02;
    if lw < 2.0 * margin {
        return None;
    }
    let at = d.range(margin, lw - margin);
    let u = unit(qq - p);
    let mut members = Vec::new();
    for (i, &(a, b)) in walls.iter().enumerate() {
        if i == door {
            members.push(capsule(a, a + u * (at - width / 2.0 - r), r));
            members.push(capsule(a + u * (at + width / 2.0 + r), b, r));
        } else {
            members.push(capsule(a, b, r));
        }
    }
    let local = g - c;
    let (gx, gy) = (local.dot(&axis).abs(), local.dot(&n).abs());
    if gx <= hx + r + CLEARANCE && gy <= hy + r + CLEARANCE {
        return None;
    }
    with_extras(d, empty(s, g), group(k, members))
}

/// The vertices of a regular `m`-gon of circumradius `rho` about `centre`, turned by a random
/// angle (exact rotations, [`rotation`]), rounded.
fn polygon(d: &mut Draw, centre: Vec2, m: u32, rho: f64) -> Vec<Vec2> {
    let rot = rotation(m);
    let mut u = d.unit();
    let mut v = Vec::with_capacity(m as usize);
    for _ in 0..m {
        v.push(qv(centre + u * rho));
        u = rotate(u, rot);
    }
    v
}

/// Start or goal (one chance in two each) inside a regular 4-, 6- or 8-gon pocket
/// (circumradius 6–16 cm, walls 0.4–1.2 cm thick, blend 0.4–1 cm) whose only opening is a
/// slit 3–10 mm wide (to 0.1 mm) in one edge: the pocket is one group of capsules along all
/// edges but the last, and a separate capsule along the last edge stops the slit's width short
/// of the first vertex (separate, so the blend cannot narrow the slit).
fn narrow_gap(d: &mut Draw) -> Option<Candidate> {
    let (s, g) = start_goal(d, 0.4);
    let pocket_goal = d.chance(0.5);
    let (p, other) = if pocket_goal { (g, s) } else { (s, g) };
    let m = [4, 6, 8][d.below(3) as usize];
    let rho = d.range(0.06, 0.16);
    let r = q(d.range(0.004, 0.012));
    let k = d.range(0.004, 0.01);
    let w = q(d.range(0.003, 0.010));
    let v = polygon(d, p, m, rho);
    let n = v.len();
    let members: Vec<_> = (0..n - 1).map(|i| capsule(v[i], v[i + 1], r)).collect();
    let (a, b) = (v[n - 1], v[0]);
    let e = a + unit(b - a) * (len(b - a) - w - 2.0 * r);
    let sep = capsule(a, e, r);
    let (sa, se, sr) = capsule_parts(&sep).expect("a capsule");
    let gap = segment_segment(sa, se, v[0], v[1]) - sr - r;
    if !(0.003..=0.010).contains(&gap) || len(other - p) < rho + r + CLEARANCE + 0.05 {
        return None;
    }
    let pocket = group(k, members);
    let mut c = empty(s, g);
    for o in [pocket, sep] {
        if !fits(&o) || !clear_of(&o, &[s, g]) {
            return None;
        }
        c.obstacles.push(o);
    }
    c.gap = Some(gap);
    Some(c)
}

/// The goal at a wall (one chance in two): a capsule wall (half length 8–30 cm, radius
/// 0.5–3 cm) with the goal 2.1–4 cm from its surface on either side; or in the inner corner
/// of an L (two capsules at 60–120°, arms 10–30 cm, radius 0.5–2 cm, blend 0.5–1.5 cm), on
/// the bisector 2.1–3.5 cm from both arms. The start anywhere at least 25 cm away; 0–2 extra
/// shapes.
fn goal_at_wall(d: &mut Draw) -> Option<Candidate> {
    let (o, g) = if d.chance(0.5) {
        let c = d.in_disk(0.6);
        let u = d.unit();
        let hl = d.range(0.08, 0.3);
        let r = q(d.range(0.005, 0.03));
        let wall = capsule(c - u * hl, c + u * hl, r);
        let (a, b, _) = capsule_parts(&wall).expect("a capsule");
        let along = d.range(-0.7, 0.7);
        let side = d.sign();
        let off = r + d.range(CLEARANCE + 0.001, CLEARANCE + 0.02);
        let g = qv((a + b) * 0.5 + (b - a) * (0.5 * along) + perp(unit(b - a)) * (side * off));
        (wall, g)
    } else {
        let v = qv(d.in_disk(0.6));
        let u1 = d.unit();
        let u2 = unit(perp(u1) + u1 * d.range(-0.58, 0.58));
        let (l1, l2) = (d.range(0.1, 0.3), d.range(0.1, 0.3));
        let r = q(d.range(0.005, 0.02));
        let k = q(d.range(0.005, 0.015));
        let l = group(
            k,
            vec![capsule(v, v + u1 * l1, r), capsule(v, v + u2 * l2, r)],
        );
        let b = unit(u1 + u2);
        let sin_half = cross(u1, b).abs();
        let c = d.range(CLEARANCE + 0.001, CLEARANCE + 0.015);
        let g = qv(v + b * ((r + c + k / 4.0) / sin_half));
        (l, g)
    };
    let mut s = None;
    for _ in 0..TRIES {
        let p = qv(d.in_disk(DRAW_RADIUS));
        if len(p - g) >= 0.25 {
            s = Some(p);
            break;
        }
    }
    with_extras(d, empty(s?, g), o)
}

/// 1–4 shapes whose surface passes within ±5 mm of the start–goal segment (negative: it cuts
/// the segment), at 15–85 % along it: a disk (radius 1–8 cm), a capsule parallel to the
/// segment (half length 2–10 cm) or a capsule end-on (length 3–20 cm, leaning up to ±27°),
/// capsule radius 0.5–3 cm. Start and goal at least 40 cm apart.
fn grazing(d: &mut Draw) -> Option<Candidate> {
    let (s, g) = start_goal(d, 0.4);
    let dir = unit(g - s);
    let n = perp(dir);
    let mut c = empty(s, g);
    for _ in 0..d.int(1, 4) {
        let mut placed = false;
        for _ in 0..TRIES {
            let p = s + (g - s) * d.range(0.15, 0.85);
            let side = n * d.sign();
            let delta = d.range(-0.005, 0.005);
            let o = match d.below(3) {
                0 => {
                    let r = q(d.range(0.01, 0.08));
                    disk(p + side * (r + delta), r)
                }
                1 => {
                    let r = q(d.range(0.005, 0.03));
                    let hl = d.range(0.02, 0.1);
                    let m = p + side * (r + delta);
                    capsule(m - dir * hl, m + dir * hl, r)
                }
                _ => {
                    let r = q(d.range(0.005, 0.03));
                    let a = p + side * (r + delta);
                    let out = unit(side + dir * d.range(-0.5, 0.5));
                    capsule(a, a + out * d.range(0.03, 0.2), r)
                }
            };
            if fits(&o) && clear_of(&o, &[s, g]) {
                c.obstacles.push(o);
                placed = true;
                break;
            }
        }
        if !placed {
            return None;
        }
    }
    Some(c)
}

/// A V or an L across the start–goal segment: the vertex 35–70 % along it, the arms
/// (8–25 cm, radius 0.5–2 cm, blend 0.5–1.5 cm) opening back towards the start about a
/// bisector tilted by up to ±17°; half-angle 45° (an L, three chances in ten) or with
/// tangent 0.27–1.2 (15–50°). 0–2 extra shapes.
fn concave_corner(d: &mut Draw) -> Option<Candidate> {
    let (s, g) = start_goal(d, 0.35);
    let v = s + (g - s) * d.range(0.35, 0.7);
    let b = tilt(d, unit(s - g), 0.3);
    let nb = perp(b);
    let tan = if d.chance(0.3) {
        1.0
    } else {
        d.range(0.27, 1.2)
    };
    let (u1, u2) = (unit(b + nb * tan), unit(b - nb * tan));
    let (l1, l2) = (d.range(0.08, 0.25), d.range(0.08, 0.25));
    let r = q(d.range(0.005, 0.02));
    let k = d.range(0.005, 0.015);
    let vq = qv(v);
    let corner = group(
        k,
        vec![capsule(vq, vq + u1 * l1, r), capsule(vq, vq + u2 * l2, r)],
    );
    with_extras(d, empty(s, g), corner)
}

/// The goal inside a closed regular 4-, 6-, 8- or 12-gon ring (circumradius 5–18 cm, walls
/// 0.5–2 cm thick, blend 0.4–1.2 cm), the start outside: one group of capsules along every
/// edge.
fn enclosed_goal(d: &mut Draw) -> Option<Candidate> {
    let (s, g) = start_goal(d, 0.35);
    let m = [4, 6, 8, 12][d.below(4) as usize];
    let rho = d.range(0.05, 0.18);
    let r = q(d.range(0.005, 0.02));
    let k = d.range(0.004, 0.012);
    let v = polygon(d, g, m, rho);
    if len(s - g) < rho + r + CLEARANCE + 0.02 {
        return None;
    }
    let n = v.len();
    let ring = group(
        k,
        (0..n).map(|i| capsule(v[i], v[(i + 1) % n], r)).collect(),
    );
    if !fits(&ring) || !clear_of(&ring, &[s, g]) {
        return None;
    }
    let mut c = empty(s, g);
    c.obstacles.push(ring);
    Some(c)
}
