//! Is the goal reachable by the arm? A flood fill over a grid of joint angles.
//!
//! The grid is the lattice `q₀ + δ·ℤ³` on the torus of the three revolute joints, `δ` = 1°
//! ([`STEPS`] = 360 cells per joint): the start configuration `q₀` is the cell (0, 0, 0), and
//! the joints have no position limits (neither paper-3r nor a URDF arm as loaded has any), so
//! every joint wraps. A cell is free at clearance `t` when every link — the capsule of the
//! arm's `link_radius` r round its segment — at the cell's configuration keeps clearance
//! `≥ t_k` from every obstacle (clearance = min over the segment of the world's sdf, less r;
//! [`link_clearance`], through the shapes' [`PointQuery`]). Cells are joined to their six face
//! neighbours; a goal cell is one whose tip lies within [`GOAL_TOL`] (5 mm) of the goal.
//!
//! **Two fills bracket the continuous answer.** Let `Λ_k = Σ_{i≤k} l_i` and
//! `Θ_k = Σ_{i≤k} i·l_i` (for paper-3r Λ = 0.4, 0.7, 0.8 m and Θ = 0.4, 1.0, 1.3 m).
//! - *Under* (certain reachability): `t_k = ½δΛ_k` (3.5, 6.1, 7.0 mm). Moving one joint by δ
//!   moves a point of link k by at most `δΛ_k`, so along the straight joint-space move between
//!   two neighbouring cells no point is more than `½δΛ_k` from where it is at one end: every
//!   link stays clear all the way. A fill that reaches a goal cell is a collision-free motion
//!   of the arm from its start to a configuration with the tip within 5 mm of the goal.
//! - *Over* (certain unreachability): `t_k = −½δΘ_k` (−3.5, −8.7, −11.3 mm) and goal cells
//!   within `5 mm + ½δΘ_3` (16.3 mm). Every configuration is within ½δ per joint of a cell's
//!   centre, which moves a point of link k by at most `½δΘ_k`; a collision-free path passes
//!   through a face-connected chain of cells whose centres all pass this test (at an edge or
//!   corner every cell that touches it does), and ends in one of these goal cells. A fill
//!   that does not reach one proves that no collision-free motion takes the tip within 5 mm of
//!   the goal.
//!
//! The fill at `t = 0` with 5 mm goals (the definition of reachable) lies between the two: when
//! they agree it agrees, and the generator keeps only worlds where they agree
//! ([`JointReach::decided`]); a world they disagree on has a passage the 1° grid cannot settle
//! and is redrawn — the analogue of the point-mass generator's two extra clearances.
//! Self-collision is not considered (the links move in parallel planes, as in the simulator).
//!
//! **Cost.** One link query per link per cell, using the prefix structure: link 1 depends on
//! q₁ only (360 cells), link 2 on (q₁, q₂) (360² rows), link 3 on all three; and the clearance
//! of link k is `l_k`-Lipschitz in its joint angle, so one query settles the next
//! `⌊(c − t)/(l_kδ)⌋` cells of its row for every threshold at once, and a row where
//! `sdf(wrist) − l₃ − r` is above every threshold needs none. Free cells are bitsets (a row of
//! 360 cells in six words) and the fill moves whole runs of a row at a time.
//!
//! What it is not: a planner for the controller (whether the arm's controller gets there is
//! what a run measures), and it ignores the workspace circle (the arm's reach is inside it).

use std::collections::VecDeque;

use forcenav_control::math::{vec2, Vec2};

use forcenav_sim::world::shapes::{PointQuery, Shape};

/// Cells per joint: 360, a 1° grid.
pub const STEPS: usize = 360;

/// A goal cell's tip is within this distance of the goal (m): 5 mm.
pub const GOAL_TOL: f64 = 5e-3;

/// Words of one row's bitset.
const WORDS: usize = STEPS.div_ceil(64);

/// One row of cells (q₃ = 0 … 359 for fixed q₁, q₂) as a bitset; bits ≥ [`STEPS`] are 0.
type Ring = [u64; WORDS];

/// The two fills: [`OVER`] (over-approximation) and [`UNDER`].
const LEVELS: usize = 2;
/// The over-approximating fill's index.
const OVER: usize = 0;
/// The under-approximating fill's index.
const UNDER: usize = 1;

/// What the joint-space fill found for one world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointReach {
    /// The over-approximating fill reached a goal cell: `false` proves the goal unreachable.
    pub over: bool,
    /// The under-approximating fill reached a goal cell: `true` proves it reachable.
    pub under: bool,
    /// Free cells of the grid in the over- and under-approximation (of 360³ = 46 656 000).
    pub free_cells: [u64; LEVELS],
    /// Link queries ([`link_clearance`] calls) the classification took.
    pub queries: u64,
}

impl JointReach {
    /// `Some(reachable)` when the two fills agree, `None` when the 1° grid cannot tell.
    pub fn decided(&self) -> Option<bool> {
        (self.over == self.under).then_some(self.under)
    }
}

/// Accuracy of [`link_clearance`] (m): it refines until its two bounds are this close.
pub const LINK_TOL: f64 = 1e-4;

/// Most sdf evaluations of one [`link_clearance`] (beyond: the bounds it has).
const MAX_EVALS: usize = 64;

/// Minimum of the shapes' signed distances at `p` (`+∞` for none).
fn sdf(shapes: &[&Shape], p: Vec2) -> f64 {
    shapes
        .iter()
        .map(|s| s.signed_distance(p))
        .fold(f64::INFINITY, f64::min)
}

/// Bounds `(lower, upper)` of the clearance of the capsule of radius `r` round the segment
/// `a`–`b` from `shapes`: `min over the segment of min_o sdf_o − r` (m; negative when it
/// overlaps one).
///
/// Branch and bound on the 1-Lipschitz sdf: between two samples `h` apart with values `d₀`,
/// `d₁` the minimum is at least `(d₀ + d₁ − h)/2`; the interval with the smallest such bound is
/// halved until the bounds are [`LINK_TOL`] apart, `done(lower, upper)` says the caller has
/// what it needs, or 64 samples are spent. `upper` is the smallest sample (a true
/// value), `lower` a true lower bound.
pub fn link_clearance(
    shapes: &[&Shape],
    a: Vec2,
    b: Vec2,
    r: f64,
    done: &dyn Fn(f64, f64) -> bool,
) -> (f64, f64) {
    if shapes.is_empty() {
        return (f64::INFINITY, f64::INFINITY);
    }
    let l = (b - a).norm();
    let (da, db) = (sdf(shapes, a), sdf(shapes, b));
    let mut upper = da.min(db);
    // Intervals (s0, s1, d0, d1) along the segment, s in [0, 1], and their lower bounds.
    let mut iv = [(0.0, 0.0, 0.0, 0.0); MAX_EVALS];
    let mut lbs = [0.0; MAX_EVALS];
    let lb =
        |(s0, s1, d0, d1): (f64, f64, f64, f64)| (0.5 * (d0 + d1 - (s1 - s0) * l)).min(d0).min(d1);
    iv[0] = (0.0, 1.0, da, db);
    lbs[0] = lb(iv[0]);
    let mut count = 1;
    let mut evals = 2;
    loop {
        let (k, lower) = lbs[..count]
            .iter()
            .enumerate()
            .fold(
                (0, f64::INFINITY),
                |m, (k, &x)| if x < m.1 { (k, x) } else { m },
            );
        if upper - lower <= LINK_TOL || evals >= MAX_EVALS || done(lower - r, upper - r) {
            return (lower - r, upper - r);
        }
        let (s0, s1, d0, d1) = iv[k];
        let sm = 0.5 * (s0 + s1);
        let dm = sdf(shapes, a + (b - a) * sm);
        evals += 1;
        upper = upper.min(dm);
        iv[k] = (s0, sm, d0, dm);
        lbs[k] = lb(iv[k]);
        iv[count] = (sm, s1, dm, d1);
        lbs[count] = lb(iv[count]);
        count += 1;
    }
}

/// Bit `i` of `r`.
fn get(r: &Ring, i: usize) -> bool {
    r[i / 64] >> (i % 64) & 1 == 1
}

/// Sets bits `a..b` of `r`.
fn set_range(r: &mut Ring, a: usize, b: usize) {
    for i in a..b {
        r[i / 64] |= 1 << (i % 64);
    }
}

/// Whether `r` has a bit in `a..b`.
fn any_in(r: &Ring, a: usize, b: usize) -> bool {
    (a..b).any(|i| get(r, i))
}

/// The first index `≥ from` whose bit equals `bit` ([`STEPS`] if none).
fn next(r: &Ring, from: usize, bit: bool) -> usize {
    let mut w = from / 64;
    if w >= WORDS {
        return STEPS;
    }
    let word = |w: usize| if bit { r[w] } else { !r[w] };
    let mut x = word(w) & (!0u64 << (from % 64));
    loop {
        if x != 0 {
            return (w * 64 + x.trailing_zeros() as usize).min(STEPS);
        }
        w += 1;
        if w == WORDS {
            return STEPS;
        }
        x = word(w);
    }
}

/// Every cell of `free` in a cyclic run (of consecutive free cells, wrapping from 359 to 0)
/// that holds a cell of `seed`.
fn runs(free: &Ring, seed: &Ring) -> Ring {
    let mut out = [0; WORDS];
    let mut spans = Vec::new();
    let mut a = next(free, 0, true);
    while a < STEPS {
        let b = next(free, a, false);
        spans.push((a, b));
        a = next(free, b, true);
    }
    let hit = |&(a, b): &(usize, usize)| any_in(seed, a, b);
    let n = spans.len();
    let wraps = n > 1 && spans[0].0 == 0 && spans[n - 1].1 == STEPS;
    for (k, sp) in spans.iter().enumerate() {
        let joined = wraps && (k == 0 || k == n - 1);
        let on = if joined {
            hit(&spans[0]) || hit(&spans[n - 1])
        } else {
            hit(sp)
        };
        if on {
            set_range(&mut out, sp.0, sp.1);
        }
    }
    out
}

/// Classifies one row of cells of a link whose clearance is `lambda`-Lipschitz in the cell
/// index: `query(i, done)` gives bounds `(lower, upper)` of cell `i`'s clearance; `floor` is a
/// lower bound for every cell. Bit `i` of level `l` is set when the cell is free at `th[l]`:
/// for [`OVER`] when `upper ≥ th` (every cell truly at or above it is kept), for [`UNDER`]
/// when `lower ≥ th` (every cell kept truly is). Cells the Lipschitz bound settles at both
/// levels from a queried neighbour are not queried.
fn classify(
    th: [f64; LEVELS],
    lambda: f64,
    floor: f64,
    queries: &mut u64,
    mut query: impl FnMut(usize, &dyn Fn(f64, f64) -> bool) -> (f64, f64),
) -> [Ring; LEVELS] {
    let mut out = [[0; WORDS]; LEVELS];
    if th.iter().all(|&t| floor >= t) {
        for o in &mut out {
            set_range(o, 0, STEPS);
        }
        return out;
    }
    // Settled: every level decided by the bounds.
    let settled = |lo: f64, hi: f64| th.iter().all(|&t| lo >= t || hi < t);
    let mut i = 0;
    while i < STEPS {
        let (lo, hi) = query(i, &settled);
        *queries += 1;
        let lo = lo.max(floor);
        let mut skip = STEPS - 1 - i;
        for (l, &t) in th.iter().enumerate() {
            let v = if l == OVER { hi } else { lo };
            if v >= t {
                set_range(&mut out[l], i, i + 1);
            }
            let k = if lo >= t {
                ((lo - t) / lambda).floor() as usize
            } else if hi < t {
                (((t - hi) / lambda).ceil() as usize).saturating_sub(1)
            } else {
                0
            };
            skip = skip.min(k);
        }
        for (l, &t) in th.iter().enumerate() {
            if lo >= t {
                set_range(&mut out[l], i + 1, i + 1 + skip);
            }
        }
        i += 1 + skip;
    }
    out
}

/// The shapes of `all` (with their bounding boxes) that can come within `reach` of `p`.
fn near<'s>(all: &'s [Shape], boxes: &[(Vec2, Vec2)], p: Vec2, reach: f64) -> Vec<&'s Shape> {
    all.iter()
        .zip(boxes)
        .filter(|(s, b)| super::super::reach::box_bound(s, **b, p) < reach)
        .map(|(s, _)| s)
        .collect()
}

/// The joint-space fill for a 3-link arm with link lengths `lengths`, link capsule radius
/// `link_radius`, base at the origin and start configuration `q0` (rad), among `obstacles`,
/// towards `goal` (see the module doc).
///
/// # Panics
/// Unless `lengths` and `q0` have three entries.
pub fn joint_reach(
    obstacles: &[Shape],
    lengths: &[f64],
    link_radius: f64,
    q0: &[f64],
    goal: Vec2,
) -> JointReach {
    assert!(lengths.len() == 3 && q0.len() == 3, "a 3-link arm");
    let n = STEPS;
    let delta = std::f64::consts::TAU / n as f64;
    let r = link_radius;
    let l = [lengths[0], lengths[1], lengths[2]];
    let lam = [l[0], l[0] + l[1], l[0] + l[1] + l[2]];
    let theta = [l[0], l[0] + 2.0 * l[1], l[0] + 2.0 * l[1] + 3.0 * l[2]];
    // th[k][level]: link k's threshold at each level.
    let th: [[f64; LEVELS]; 3] =
        std::array::from_fn(|k| [-0.5 * delta * theta[k], 0.5 * delta * lam[k]]);
    let tol = [GOAL_TOL + 0.5 * delta * theta[2], GOAL_TOL];
    let top = |k: usize| th[k].iter().copied().fold(f64::NEG_INFINITY, f64::max);
    // dirs[k][m]: unit vector of link k at absolute angle index m.
    let phi0 = [q0[0], q0[0] + q0[1], q0[0] + q0[1] + q0[2]];
    let dirs: [Vec<Vec2>; 3] = std::array::from_fn(|k| {
        (0..n)
            .map(|m| {
                let a = phi0[k] + m as f64 * delta;
                vec2(a.cos(), a.sin())
            })
            .collect()
    });
    let boxes: Vec<(Vec2, Vec2)> = obstacles.iter().map(|o| o.aabb()).collect();
    let mut queries = 0u64;
    let origin = Vec2::zeros();
    // Link 1, per q₁.
    let s1 = near(obstacles, &boxes, origin, l[0] + r + top(0));
    let link1 = classify(
        th[0],
        l[0] * delta,
        f64::NEG_INFINITY,
        &mut queries,
        |i, done| link_clearance(&s1, origin, dirs[0][i] * l[0], r, done),
    );
    // Links 2 and 3, per (q₁, q₂): the row of q₃ with both prefixes folded in.
    let mut rows: Vec<[Ring; LEVELS]> = vec![[[0; WORDS]; LEVELS]; n * n];
    let mut link2_rows = vec![[[0u64; WORDS]; LEVELS]; n];
    for i1 in 0..n {
        if !get(&link1[OVER], i1) {
            continue;
        }
        let p1 = dirs[0][i1] * l[0];
        let s2 = near(obstacles, &boxes, p1, l[1] + r + top(1));
        link2_rows[i1] = classify(
            th[1],
            l[1] * delta,
            f64::NEG_INFINITY,
            &mut queries,
            |i2, done| link_clearance(&s2, p1, p1 + dirs[1][(i1 + i2) % n] * l[1], r, done),
        );
    }
    for i1 in 0..n {
        for i2 in 0..n {
            let ok: [bool; LEVELS] =
                std::array::from_fn(|v| get(&link1[v], i1) && get(&link2_rows[i1][v], i2));
            if !ok[OVER] {
                continue;
            }
            let p2 = dirs[0][i1] * l[0] + dirs[1][(i1 + i2) % n] * l[1];
            let s3 = near(obstacles, &boxes, p2, l[2] + r + top(2));
            let floor = s3
                .iter()
                .map(|s| s.signed_distance(p2))
                .fold(f64::INFINITY, f64::min)
                - l[2]
                - r;
            let base = (i1 + i2) % n;
            let mut row = classify(th[2], l[2] * delta, floor, &mut queries, |i3, done| {
                link_clearance(&s3, p2, p2 + dirs[2][(base + i3) % n] * l[2], r, done)
            });
            for v in 0..LEVELS {
                if !ok[v] {
                    row[v] = [0; WORDS];
                }
            }
            rows[i1 * n + i2] = row;
        }
    }
    let free_cells: [u64; LEVELS] = std::array::from_fn(|v| {
        rows.iter()
            .map(|r| r[v].iter().map(|w| u64::from(w.count_ones())).sum::<u64>())
            .sum()
    });
    let over = fill(&rows, OVER, &goal_rows(&dirs, l, goal, tol[OVER]));
    // The under-approximation is inside the over one: it can only reach if that does.
    let under = over && fill(&rows, UNDER, &goal_rows(&dirs, l, goal, tol[UNDER]));
    JointReach {
        over,
        under,
        free_cells,
        queries,
    }
}

/// The goal cells of the joint grid, per (q₁, q₂) row: the q₃ cells whose tip lies within
/// `tol` of `goal` (`None` for a row whose wrist is not within l₃ ± tol of it). `dirs[k][m]` is
/// link k's unit vector at absolute angle index m, `l` the link lengths.
fn goal_rows(dirs: &[Vec<Vec2>; 3], l: [f64; 3], goal: Vec2, tol: f64) -> Vec<Option<Ring>> {
    let n = STEPS;
    let mut g = vec![None; n * n];
    for i1 in 0..n {
        for i2 in 0..n {
            let p2 = dirs[0][i1] * l[0] + dirs[1][(i1 + i2) % n] * l[1];
            if ((goal - p2).norm() - l[2]).abs() > tol {
                continue;
            }
            let mut m = [0; WORDS];
            for i3 in 0..n {
                let tip = p2 + dirs[2][(i1 + i2 + i3) % n] * l[2];
                if (tip - goal).norm() <= tol {
                    set_range(&mut m, i3, i3 + 1);
                }
            }
            g[i1 * n + i2] = Some(m);
        }
    }
    g
}

/// The flood fill at level `v` from cell (0, 0, 0): whether it reaches a cell of `goal`
/// (per row, `None` for a row without goal cells).
fn fill(rows: &[[Ring; LEVELS]], v: usize, goal: &[Option<Ring>]) -> bool {
    let n = STEPS;
    let free = |x: usize| &rows[x][v];
    let mut start = [0; WORDS];
    set_range(&mut start, 0, 1);
    if !get(free(0), 0) {
        return false;
    }
    let mut reached = vec![[0u64; WORDS]; n * n];
    let mut queued = vec![false; n * n];
    let mut queue = VecDeque::new();
    let neighbours = |x: usize| {
        let (i1, i2) = (x / n, x % n);
        [
            ((i1 + 1) % n) * n + i2,
            ((i1 + n - 1) % n) * n + i2,
            i1 * n + (i2 + 1) % n,
            i1 * n + (i2 + n - 1) % n,
        ]
    };
    let hits =
        |x: usize, r: &Ring| goal[x].is_some_and(|g| g.iter().zip(r).any(|(a, b)| a & b != 0));
    reached[0] = runs(free(0), &start);
    if hits(0, &reached[0]) {
        return true;
    }
    for y in neighbours(0) {
        queued[y] = true;
        queue.push_back(y);
    }
    while let Some(x) = queue.pop_front() {
        queued[x] = false;
        let f = free(x);
        if f.iter().all(|&w| w == 0) {
            continue;
        }
        let mut seed = reached[x];
        for y in neighbours(x) {
            for w in 0..WORDS {
                seed[w] |= reached[y][w] & f[w];
            }
        }
        if seed == reached[x] {
            continue;
        }
        let new = runs(f, &seed);
        if new == reached[x] {
            continue;
        }
        reached[x] = new;
        if hits(x, &new) {
            return true;
        }
        for y in neighbours(x) {
            if !queued[y] {
                queued[y] = true;
                queue.push_back(y);
            }
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;
    use forcenav_control::math::vec2;

    #[test]
    fn link_clearance_brackets_the_exact_capsule_distance() {
        // A disk of radius 0.05 at (0.3, 0.1): the segment (0,0)–(0.6,0) passes 0.05 from
        // its surface; a link of radius 0.01 has clearance 0.04.
        let d = Shape::Disk {
            center: vec2(0.3, 0.1),
            radius: 0.05,
        };
        let (lo, hi) = link_clearance(&[&d], vec2(0.0, 0.0), vec2(0.6, 0.0), 0.01, &|_, _| false);
        assert!(lo <= 0.04 + 1e-12 && hi >= 0.04 - 1e-12, "{lo} {hi}");
        // Near a disk's closest point the sdf is flat to second order, so the bisection
        // spends its MAX_EVALS samples before the bounds come LINK_TOL apart (2.7e-4 m here):
        // what the fills need is a true bracket, tight to well under their 3.5 mm margins.
        assert!(hi - lo <= 1e-3, "{lo} {hi}");
        // Parallel to a wall at constant distance: the bound is still within the cap.
        let w = Shape::Capsule {
            a: vec2(-1.0, 0.03),
            b: vec2(1.0, 0.03),
            radius: 0.01,
        };
        let (lo, hi) = link_clearance(&[&w], vec2(0.0, 0.0), vec2(0.3, 0.0), 0.01, &|_, _| false);
        assert!(
            (hi - 0.01).abs() < 1e-12 && lo <= 0.01 && lo > 0.0,
            "{lo} {hi}"
        );
    }
}
