//! Is the goal reachable? A flood fill of the free space `{p : sdf(p) ≥ t}` on a square grid.
//!
//! The grid has [`SPACING`] = 0.5 mm between cell centres and covers the workspace disk; a
//! cell is free at clearance `t` when its centre is at signed distance `≥ t` from every
//! obstacle (the compiled [`Shape`]s' own `signed_distance`, so smooth unions count exactly as
//! the simulator sees them) and from the workspace circle. Free cells are joined to their four
//! edge neighbours, and the goal is reachable when its cell is in the start's component.
//!
//! Speed: the grid is never built cell by cell. It is cut into tiles of 32 × 32 cells and
//! sub-tiles of 8 × 8; because every sdf is 1-Lipschitz (exact distances, and the smooth
//! union's gradient is a convex combination of its members', norm ≤ 1), one query at a
//! (sub-)tile's centre decides the whole (sub-)tile when it is further than the half
//! diagonal from the level `t`. Only cells within a few millimetres of the level set are
//! queried one by one, and only in tiles the fill reaches (lazily, cached across clearances).
//! Each tile's free cells are a 32-word bitset and the fill inside a tile is word-parallel.
//! Obstacles are culled per tile by a lower bound from their bounding box.
//!
//! What it is not: a planner (it says whether a path exists, not which), and it knows
//! nothing of the robot's dynamics or the controller: a reachable goal can still be missed.

use std::collections::VecDeque;

use forcenav_control::math::{vec2, Vec2};

use crate::world::shapes::{PointQuery, Shape};

/// Distance between grid cell centres (m): 0.5 mm.
pub const SPACING: f64 = 5e-4;

/// Cells per tile side.
const TILE: usize = 32;
/// Cells per sub-tile side.
const SUB: usize = 8;
/// Sub-tiles per tile side.
const SUBS: usize = TILE / SUB;
/// A tile whose every cell is free.
const FULL: [u32; TILE] = [u32::MAX; TILE];

/// A lower bound of `shape`'s sdf at `p` from its bounding box: the distance to the box,
/// less what a smooth union's blend can pull the surface beyond its members' boxes.
fn box_bound(shape: &Shape, (lo, hi): (Vec2, Vec2), p: Vec2) -> f64 {
    let dx = (lo.x - p.x).max(p.x - hi.x).max(0.0);
    let dy = (lo.y - p.y).max(p.y - hi.y).max(0.0);
    (dx * dx + dy * dy).sqrt() - slack(shape)
}

/// How far below the distance to its members a shape's sdf can reach (its blends, nested).
fn slack(shape: &Shape) -> f64 {
    match shape {
        Shape::SmoothUnion { members, blend } => {
            blend.max(0.0) + members.iter().map(slack).fold(0.0, f64::max)
        }
        _ => 0.0,
    }
}

/// The free space of one world at any clearance up to `t_max`, with the sdf values it has
/// needed so far cached (a flood fill at a second clearance reuses them).
pub struct FreeSpace<'a> {
    obstacles: &'a [Shape],
    radius: f64,
    t_max: f64,
    origin: f64,
    tiles: usize,
    /// Per tile: minimum sdf at its centre over the obstacles that can matter and the
    /// workspace circle.
    tile_min: Vec<f64>,
    /// Per tile: the obstacles that can come within `t_max` of one of its cells
    /// (`rel[rel_at[k]..rel_at[k + 1]]`).
    rel_at: Vec<usize>,
    rel: Vec<u16>,
    /// Per sub-tile: minimum sdf at its centre (NaN until needed).
    sub_min: Vec<f64>,
    /// Per sub-tile: the sdf at each of its 64 cells, when needed.
    sub_cells: Vec<Option<Box<[f64; SUB * SUB]>>>,
}

impl<'a> FreeSpace<'a> {
    /// The free space among `obstacles` inside the workspace disk of radius `radius` (m),
    /// for clearances up to `t_max` (m).
    ///
    /// # Panics
    /// With more than 65 535 obstacles.
    pub fn new(obstacles: &'a [Shape], radius: f64, t_max: f64) -> FreeSpace<'a> {
        assert!(
            obstacles.len() <= usize::from(u16::MAX),
            "too many obstacles"
        );
        let h = SPACING;
        let tiles = ((2.0 * radius) / (TILE as f64 * h)).ceil() as usize;
        let origin = -((tiles * TILE) as f64) * h / 2.0;
        let hd = TILE as f64 / 2.0 * h * std::f64::consts::SQRT_2;
        let boxes: Vec<_> = obstacles.iter().map(|o| o.aabb()).collect();
        let mut tile_min = Vec::with_capacity(tiles * tiles);
        let mut rel_at = Vec::with_capacity(tiles * tiles + 1);
        let mut rel = Vec::new();
        rel_at.push(0);
        for ty in 0..tiles {
            for tx in 0..tiles {
                let c = vec2(
                    origin + ((tx * TILE) as f64 + TILE as f64 / 2.0) * h,
                    origin + ((ty * TILE) as f64 + TILE as f64 / 2.0) * h,
                );
                let mut m = radius - (c.x * c.x + c.y * c.y).sqrt();
                if m + hd >= 0.0 {
                    for (k, o) in obstacles.iter().enumerate() {
                        if box_bound(o, boxes[k], c) - hd >= t_max {
                            continue;
                        }
                        let d = o.signed_distance(c);
                        if d - hd < t_max {
                            rel.push(k as u16);
                        }
                        m = m.min(d);
                    }
                }
                tile_min.push(m);
                rel_at.push(rel.len());
            }
        }
        let subs = tiles * SUBS;
        FreeSpace {
            obstacles,
            radius,
            t_max,
            origin,
            tiles,
            tile_min,
            rel_at,
            rel,
            sub_min: vec![f64::NAN; subs * subs],
            sub_cells: vec![None; subs * subs],
        }
    }

    /// The largest clearance this free space answers for (m).
    pub fn t_max(&self) -> f64 {
        self.t_max
    }

    /// Minimum of the workspace term and the tile's relevant obstacles' sdf at `p`.
    fn sdf(&self, tile: usize, p: Vec2) -> f64 {
        let mut m = self.radius - (p.x * p.x + p.y * p.y).sqrt();
        for &k in &self.rel[self.rel_at[tile]..self.rel_at[tile + 1]] {
            m = m.min(self.obstacles[usize::from(k)].signed_distance(p));
        }
        m
    }

    /// The cell `(i, j)` containing `p`, clamped to the grid.
    fn cell(&self, p: Vec2) -> (usize, usize) {
        let n = (self.tiles * TILE) as f64;
        let f = |x: f64| (((x - self.origin) / SPACING).floor().clamp(0.0, n - 1.0)) as usize;
        (f(p.x), f(p.y))
    }

    /// The free cells of tile `k` at clearance `t` as 32 rows of 32 bits (bit `c` of row `r`
    /// is the cell in column `c`, row `r`).
    fn free_mask(&mut self, k: usize, t: f64) -> [u32; TILE] {
        let h = SPACING;
        let hd_t = TILE as f64 / 2.0 * h * std::f64::consts::SQRT_2;
        let m = self.tile_min[k];
        if m - hd_t >= t {
            return FULL;
        }
        if m + hd_t < t {
            return [0; TILE];
        }
        let hd_s = SUB as f64 / 2.0 * h * std::f64::consts::SQRT_2;
        let (tx, ty) = (k % self.tiles, k / self.tiles);
        let subs = self.tiles * SUBS;
        let mut mask = [0u32; TILE];
        for sy in 0..SUBS {
            for sx in 0..SUBS {
                let (gx, gy) = (tx * SUBS + sx, ty * SUBS + sy);
                let s = gy * subs + gx;
                if self.sub_min[s].is_nan() {
                    let c = vec2(
                        self.origin + ((gx * SUB) as f64 + SUB as f64 / 2.0) * h,
                        self.origin + ((gy * SUB) as f64 + SUB as f64 / 2.0) * h,
                    );
                    self.sub_min[s] = self.sdf(k, c);
                }
                let sm = self.sub_min[s];
                let block: [u8; SUB] = if sm - hd_s >= t {
                    [u8::MAX; SUB]
                } else if sm + hd_s < t {
                    [0; SUB]
                } else {
                    if self.sub_cells[s].is_none() {
                        let mut cells = Box::new([0.0; SUB * SUB]);
                        for j in 0..SUB {
                            for i in 0..SUB {
                                let p = vec2(
                                    self.origin + ((gx * SUB + i) as f64 + 0.5) * h,
                                    self.origin + ((gy * SUB + j) as f64 + 0.5) * h,
                                );
                                cells[j * SUB + i] = self.sdf(k, p);
                            }
                        }
                        self.sub_cells[s] = Some(cells);
                    }
                    let cells = self.sub_cells[s].as_ref().expect("just filled");
                    let mut b = [0u8; SUB];
                    for (j, row) in b.iter_mut().enumerate() {
                        for i in 0..SUB {
                            if cells[j * SUB + i] >= t {
                                *row |= 1 << i;
                            }
                        }
                    }
                    b
                };
                for (j, &row) in block.iter().enumerate() {
                    mask[sy * SUB + j] |= u32::from(row) << (sx * SUB);
                }
            }
        }
        mask
    }

    /// Whether `goal` is in the same 4-connected component of free cells as `start` at
    /// clearance `t` (m, `≤ t_max`). `false` when either cell is not free.
    ///
    /// # Panics
    /// When `t > t_max`.
    pub fn connected(&mut self, start: Vec2, goal: Vec2, t: f64) -> bool {
        assert!(t <= self.t_max, "clearance {t} beyond t_max {}", self.t_max);
        let n = self.tiles;
        let (si, sj) = self.cell(start);
        let (gi, gj) = self.cell(goal);
        let tile_of = |i: usize, j: usize| (j / TILE) * n + i / TILE;
        let (ks, kg) = (tile_of(si, sj), tile_of(gi, gj));
        let (gr, gbit) = (gj % TILE, 1u32 << (gi % TILE));
        let mut free: Vec<Option<[u32; TILE]>> = vec![None; n * n];
        let mut reached = vec![[0u32; TILE]; n * n];
        let mut queued = vec![false; n * n];
        let fs = self.free_mask(ks, t);
        let (sr, sbit) = (sj % TILE, 1u32 << (si % TILE));
        if fs[sr] & sbit == 0 {
            return false;
        }
        free[ks] = Some(fs);
        reached[ks][sr] = sbit;
        let mut queue = VecDeque::from([ks]);
        queued[ks] = true;
        while let Some(k) = queue.pop_front() {
            queued[k] = false;
            let f = free[k].expect("a queued tile is classified");
            let r = &mut reached[k];
            if f == FULL {
                *r = FULL;
            } else {
                fill_tile(r, &f);
            }
            let r = *r;
            if k == kg && r[gr] & gbit != 0 {
                return true;
            }
            let (tx, ty) = (k % n, k / n);
            let mut seeds: [(Option<usize>, [u32; TILE]); 4] = [(None, [0; TILE]); 4];
            if tx + 1 < n && r.iter().any(|w| w >> 31 != 0) {
                let mut s = [0; TILE];
                for (y, w) in r.iter().enumerate() {
                    s[y] = w >> 31;
                }
                seeds[0] = (Some(k + 1), s);
            }
            if tx > 0 && r.iter().any(|w| w & 1 != 0) {
                let mut s = [0; TILE];
                for (y, w) in r.iter().enumerate() {
                    s[y] = (w & 1) << 31;
                }
                seeds[1] = (Some(k - 1), s);
            }
            if ty + 1 < n && r[TILE - 1] != 0 {
                let mut s = [0; TILE];
                s[0] = r[TILE - 1];
                seeds[2] = (Some(k + n), s);
            }
            if ty > 0 && r[0] != 0 {
                let mut s = [0; TILE];
                s[TILE - 1] = r[0];
                seeds[3] = (Some(k - n), s);
            }
            for (nb, s) in seeds {
                let Some(nb) = nb else { continue };
                let fnb = match free[nb] {
                    Some(f) => f,
                    None => {
                        let f = self.free_mask(nb, t);
                        free[nb] = Some(f);
                        f
                    }
                };
                let mut grew = false;
                for y in 0..TILE {
                    let add = s[y] & fnb[y] & !reached[nb][y];
                    if add != 0 {
                        reached[nb][y] |= add;
                        grew = true;
                    }
                }
                if grew && !queued[nb] {
                    queued[nb] = true;
                    queue.push_back(nb);
                }
            }
        }
        false
    }

    /// The largest clearance in `[lo, t_max]` at which `start` and `goal` are connected, to
    /// within `tol` (m), by bisection; `None` when they are not connected at `lo`.
    pub fn bottleneck(&mut self, start: Vec2, goal: Vec2, lo: f64, tol: f64) -> Option<f64> {
        if !self.connected(start, goal, lo) {
            return None;
        }
        let (mut lo, mut hi) = (lo, self.t_max);
        if self.connected(start, goal, hi) {
            return Some(hi);
        }
        while hi - lo > tol {
            let mid = 0.5 * (lo + hi);
            if self.connected(start, goal, mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(lo)
    }
}

/// Grows `r` inside the free cells `f` of one tile until it stops changing (4-connected).
fn fill_tile(r: &mut [u32; TILE], f: &[u32; TILE]) {
    loop {
        let mut changed = false;
        for y in 0..TILE {
            let mut w = r[y];
            if y > 0 {
                w |= r[y - 1];
            }
            if y + 1 < TILE {
                w |= r[y + 1];
            }
            w &= f[y];
            loop {
                let g = (w | (w << 1) | (w >> 1)) & f[y];
                if g == w {
                    break;
                }
                w = g;
            }
            if w != r[y] {
                r[y] = w;
                changed = true;
            }
        }
        for y in (0..TILE - 1).rev() {
            let w = r[y] | (r[y + 1] & f[y]);
            if w != r[y] {
                let mut w = w;
                loop {
                    let g = (w | (w << 1) | (w >> 1)) & f[y];
                    if g == w {
                        break;
                    }
                    w = g;
                }
                r[y] = w;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
}

/// Whether `goal` is reachable from `start` among `obstacles` in the workspace disk of
/// radius `radius` through points at signed distance `≥ clearance` (m) from every obstacle
/// and from the workspace circle (one [`FreeSpace::connected`]).
pub fn reachable(
    obstacles: &[Shape],
    radius: f64,
    start: Vec2,
    goal: Vec2,
    clearance: f64,
) -> bool {
    FreeSpace::new(obstacles, radius, clearance).connected(start, goal, clearance)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tile_fill_follows_a_serpentine_and_stops_at_walls() {
        // Free: rows 0, 2, 4, … fully, joined alternately at column 31 and column 0.
        let mut f = [0u32; TILE];
        for y in 0..TILE {
            f[y] = if y % 2 == 0 {
                u32::MAX
            } else if y % 4 == 1 {
                1 << 31
            } else {
                1
            };
        }
        let mut r = [0u32; TILE];
        r[0] = 1;
        fill_tile(&mut r, &f);
        assert_eq!(r, f);
        // Cut the serpentine at row 9: nothing above it is reached.
        f[9] = 0;
        let mut r = [0u32; TILE];
        r[0] = 1;
        fill_tile(&mut r, &f);
        assert!(r[..9].iter().zip(&f[..9]).all(|(a, b)| a == b));
        assert!(r[9..].iter().all(|&w| w == 0));
    }

    #[test]
    fn empty_world_is_connected_and_the_workspace_bounds_it() {
        let mut fs = FreeSpace::new(&[], 1.0, 0.02);
        assert!(fs.connected(vec2(-0.9, 0.0), vec2(0.9, 0.1), 0.001));
        // A goal outside the workspace disk is never free.
        assert!(!fs.connected(vec2(0.0, 0.0), vec2(0.99, 0.99), 0.001));
        assert_eq!(
            fs.bottleneck(vec2(0.0, 0.0), vec2(0.5, 0.0), 0.001, 1e-4),
            Some(0.02)
        );
    }
}
