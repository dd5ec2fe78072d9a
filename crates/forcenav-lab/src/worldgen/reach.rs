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

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use forcenav_control::math::{vec2, Vec2};

use forcenav_sim::world::shapes::{PointQuery, Shape};

/// Distance between grid cell centres (m): 0.5 mm.
pub const SPACING: f64 = 5e-4;

/// Cells per tile side.
const TILE: usize = 32;
/// Cells per sub-tile side.
const SUB: usize = 8;
/// Sub-tiles per tile side.
const SUBS: usize = TILE / SUB;
const _: () = assert!(SUB < 32 && TILE == 32 && TILE.is_multiple_of(SUB));
/// A tile whose every cell is free.
const FULL: [u32; TILE] = [u32::MAX; TILE];

/// A lower bound of `shape`'s sdf at `p` from its bounding box: the distance to the box,
/// less what a smooth union's blend can pull the surface beyond its members' boxes.
pub(crate) fn box_bound(shape: &Shape, (lo, hi): (Vec2, Vec2), p: Vec2) -> f64 {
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

/// What one tile's cells are at one clearance.
#[derive(Clone, Copy, PartialEq)]
enum Class {
    /// Not classified yet.
    Unseen,
    /// No cell is free.
    Empty,
    /// Every cell is free.
    Full,
    /// Some are: the index of its free bitset.
    Mixed(u32),
}

/// The free space of one world at any clearance up to `t_max`, with the sdf values it has
/// needed so far cached (a flood fill at a second clearance reuses them).
pub struct FreeSpace<'a> {
    obstacles: &'a [Shape],
    boxes: Vec<(Vec2, Vec2)>,
    radius: f64,
    t_max: f64,
    origin: f64,
    tiles: usize,
    /// Per tile, once needed: the minimum sdf at its centre over the obstacles that can
    /// matter and the workspace circle, and the range of `rel` listing those obstacles
    /// (the ones that can come within `t_max` of one of its cells).
    tile_info: Vec<Option<(f64, u32, u32)>>,
    rel: Vec<u16>,
    /// Per tile, once a fill needed its sub-tiles: their cached sdf values.
    subs: Vec<Option<Box<SubCache>>>,
}

/// The sdf values of one tile's sub-tiles, computed as needed.
struct SubCache {
    /// Minimum sdf at each sub-tile's centre.
    centre: [f64; SUBS * SUBS],
    /// Per sub-tile, bit `i` set when the tile's `i`-th relevant obstacle can come within
    /// `t_max` of one of its cells (the first 64; any beyond are always evaluated).
    rel: [u64; SUBS * SUBS],
    /// The sdf at each cell of a sub-tile, once needed.
    cells: [Option<Box<[f64; SUB * SUB]>>; SUBS * SUBS],
}

impl<'a> FreeSpace<'a> {
    /// The free space among `obstacles` inside the workspace disk of radius `radius` (m),
    /// for clearances up to `t_max` (m). Nothing is evaluated until a fill needs it.
    ///
    /// # Panics
    /// With more than 65 535 obstacles.
    pub fn new(obstacles: &'a [Shape], radius: f64, t_max: f64) -> FreeSpace<'a> {
        assert!(
            obstacles.len() <= usize::from(u16::MAX),
            "too many obstacles"
        );
        let tiles = ((2.0 * radius) / (TILE as f64 * SPACING)).ceil() as usize;
        FreeSpace {
            obstacles,
            boxes: obstacles.iter().map(|o| o.aabb()).collect(),
            radius,
            t_max,
            origin: -((tiles * TILE) as f64) * SPACING / 2.0,
            tiles,
            tile_info: vec![None; tiles * tiles],
            rel: Vec::new(),
            subs: (0..tiles * tiles).map(|_| None).collect(),
        }
    }

    /// The largest clearance this free space answers for (m).
    pub fn t_max(&self) -> f64 {
        self.t_max
    }

    /// Tile `k`'s centre minimum and its relevant obstacles (computed once).
    fn info(&mut self, k: usize) -> (f64, u32, u32) {
        if let Some(i) = self.tile_info[k] {
            return i;
        }
        let h = SPACING;
        let hd = TILE as f64 / 2.0 * h * std::f64::consts::SQRT_2;
        let (tx, ty) = (k % self.tiles, k / self.tiles);
        let c = vec2(
            self.origin + ((tx * TILE) as f64 + TILE as f64 / 2.0) * h,
            self.origin + ((ty * TILE) as f64 + TILE as f64 / 2.0) * h,
        );
        let mut m = self.radius - (c.x * c.x + c.y * c.y).sqrt();
        let from = self.rel.len() as u32;
        if m + hd >= 0.0 {
            for (i, o) in self.obstacles.iter().enumerate() {
                if box_bound(o, self.boxes[i], c) - hd >= self.t_max {
                    continue;
                }
                let d = o.signed_distance(c);
                if d - hd < self.t_max {
                    self.rel.push(i as u16);
                }
                m = m.min(d);
            }
        }
        let i = (m, from, self.rel.len() as u32);
        self.tile_info[k] = Some(i);
        i
    }

    /// Minimum of the workspace term and the sdf at `p` of the relevant obstacles
    /// `rel[from..to]` whose bit is set in `mask` (bit `i` for the `i`-th, all beyond 63).
    fn sdf(&self, (from, to): (u32, u32), mask: u64, p: Vec2) -> f64 {
        let mut m = self.radius - (p.x * p.x + p.y * p.y).sqrt();
        for (i, &k) in self.rel[from as usize..to as usize].iter().enumerate() {
            if i >= 64 || mask & (1 << i) != 0 {
                m = m.min(self.obstacles[usize::from(k)].signed_distance(p));
            }
        }
        m
    }

    /// The sub-tile cache of tile `k` (its centres evaluated on first use).
    fn sub_cache(&mut self, k: usize, (from, to): (u32, u32)) -> &mut SubCache {
        if self.subs[k].is_none() {
            let h = SPACING;
            let hd_s = SUB as f64 / 2.0 * h * std::f64::consts::SQRT_2;
            let (tx, ty) = (k % self.tiles, k / self.tiles);
            let mut c = SubCache {
                centre: [0.0; SUBS * SUBS],
                rel: [0; SUBS * SUBS],
                cells: std::array::from_fn(|_| None),
            };
            for s in 0..SUBS * SUBS {
                let (gx, gy) = (tx * SUBS + s % SUBS, ty * SUBS + s / SUBS);
                let p = vec2(
                    self.origin + ((gx * SUB) as f64 + SUB as f64 / 2.0) * h,
                    self.origin + ((gy * SUB) as f64 + SUB as f64 / 2.0) * h,
                );
                let mut m = self.radius - (p.x * p.x + p.y * p.y).sqrt();
                for (i, &o) in self.rel[from as usize..to as usize].iter().enumerate() {
                    let d = self.obstacles[usize::from(o)].signed_distance(p);
                    if i < 64 && d - hd_s < self.t_max {
                        c.rel[s] |= 1 << i;
                    }
                    m = m.min(d);
                }
                c.centre[s] = m;
            }
            self.subs[k] = Some(Box::new(c));
        }
        self.subs[k].as_mut().expect("just filled")
    }

    /// The cell `(i, j)` containing `p`, clamped to the grid.
    fn cell(&self, p: Vec2) -> (usize, usize) {
        let n = (self.tiles * TILE) as f64;
        let f = |x: f64| (((x - self.origin) / SPACING).floor().clamp(0.0, n - 1.0)) as usize;
        (f(p.x), f(p.y))
    }

    /// Tile `k` at clearance `t`: `Some(false)` when no cell is free, `Some(true)` when all
    /// are, else `None` with its free cells in `mask` as 32 rows of 32 bits (bit `c` of row
    /// `r` is the cell in column `c`, row `r`).
    fn classify(&mut self, k: usize, t: f64, mask: &mut [u32; TILE]) -> Option<bool> {
        let h = SPACING;
        let hd_t = TILE as f64 / 2.0 * h * std::f64::consts::SQRT_2;
        let (m, from, to) = self.info(k);
        if m - hd_t >= t {
            return Some(true);
        }
        if m + hd_t < t {
            return Some(false);
        }
        let hd_s = SUB as f64 / 2.0 * h * std::f64::consts::SQRT_2;
        let (tx, ty) = (k % self.tiles, k / self.tiles);
        let ones = (1u32 << SUB) - 1;
        *mask = [0u32; TILE];
        for s in 0..SUBS * SUBS {
            let (sx, sy) = (s % SUBS, s / SUBS);
            let sm = self.sub_cache(k, (from, to)).centre[s];
            let block: [u32; SUB] = if sm - hd_s >= t {
                [ones; SUB]
            } else if sm + hd_s < t {
                [0; SUB]
            } else {
                if self.sub_cache(k, (from, to)).cells[s].is_none() {
                    let rel = self.sub_cache(k, (from, to)).rel[s];
                    let (gx, gy) = (tx * SUBS + sx, ty * SUBS + sy);
                    let mut cells = Box::new([0.0; SUB * SUB]);
                    for j in 0..SUB {
                        for i in 0..SUB {
                            let p = vec2(
                                self.origin + ((gx * SUB + i) as f64 + 0.5) * h,
                                self.origin + ((gy * SUB + j) as f64 + 0.5) * h,
                            );
                            cells[j * SUB + i] = self.sdf((from, to), rel, p);
                        }
                    }
                    self.sub_cache(k, (from, to)).cells[s] = Some(cells);
                }
                let cells = self.sub_cache(k, (from, to)).cells[s]
                    .as_ref()
                    .expect("just filled");
                let mut b = [0u32; SUB];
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
                mask[sy * SUB + j] |= row << (sx * SUB);
            }
        }
        if *mask == FULL {
            Some(true)
        } else if *mask == [0; TILE] {
            Some(false)
        } else {
            None
        }
    }

    /// Whether `goal` is in the same 4-connected component of free cells as `start` at
    /// clearance `t` (m, `≤ t_max`). `false` when either cell is not free.
    ///
    /// Two fills run in turns, one from each end, each expanding first the tile nearest its
    /// target (best-first): a reachable goal is found after a walk of about the start–goal
    /// distance, and an unreachable one as soon as the smaller of the two components is
    /// exhausted. Tiles are classified as a fill reaches them; a tile whose cells are all free
    /// is one node, and only tiles with some blocked cells carry bitsets.
    ///
    /// # Panics
    /// When `t > t_max`.
    pub fn connected(&mut self, start: Vec2, goal: Vec2, t: f64) -> bool {
        assert!(t <= self.t_max, "clearance {t} beyond t_max {}", self.t_max);
        let mut grid = Grid {
            class: vec![Class::Unseen; self.tiles * self.tiles],
            free: Vec::new(),
            t,
        };
        let (Some(mut a), Some(mut b)) = (
            Fill::new(self, &mut grid, start, goal),
            Fill::new(self, &mut grid, goal, start),
        ) else {
            return false;
        };
        loop {
            for f in [&mut a, &mut b] {
                match f.step(self, &mut grid) {
                    Step::Found => return true,
                    Step::Exhausted => return false,
                    Step::Going => {}
                }
            }
        }
    }

    /// The largest clearance in `[lo, t_max]` at which `start` and `goal` are connected, to
    /// within `tol` (m), by bisection (taking connectivity to shrink as the clearance grows);
    /// `None` when they are not connected at `lo`.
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

/// The tiles' classes at one clearance, shared by the two fills of [`FreeSpace::connected`].
struct Grid {
    class: Vec<Class>,
    free: Vec<[u32; TILE]>,
    t: f64,
}

impl Grid {
    fn class(&mut self, fs: &mut FreeSpace, k: usize) -> Class {
        if self.class[k] == Class::Unseen {
            let mut mask = [0; TILE];
            self.class[k] = match fs.classify(k, self.t, &mut mask) {
                Some(true) => Class::Full,
                Some(false) => Class::Empty,
                None => {
                    self.free.push(mask);
                    Class::Mixed((self.free.len() - 1) as u32)
                }
            };
        }
        self.class[k]
    }
}

/// One outcome of [`Fill::step`].
enum Step {
    Found,
    Exhausted,
    Going,
}

/// A best-first flood fill from one cell towards a target cell.
struct Fill {
    n: usize,
    target: (usize, usize, u32),
    target_tile: (usize, usize),
    /// Per tile: not reached, a full tile reached whole, or the index of its reached bits.
    reached: Vec<u32>,
    bits: Vec<[u32; TILE]>,
    queued: Vec<bool>,
    queue: BinaryHeap<(Reverse<usize>, usize)>,
}

/// [`Fill::reached`]: not reached.
const NONE: u32 = u32::MAX;
/// [`Fill::reached`]: a full tile, reached.
const WHOLE: u32 = u32::MAX - 1;

impl Fill {
    /// The fill from `from` towards `to`; `None` when `from`'s cell is not free.
    fn new(fs: &mut FreeSpace, grid: &mut Grid, from: Vec2, to: Vec2) -> Option<Fill> {
        let n = fs.tiles;
        let (si, sj) = fs.cell(from);
        let (gi, gj) = fs.cell(to);
        let mut f = Fill {
            n,
            target: ((gj / TILE) * n + gi / TILE, gj % TILE, 1 << (gi % TILE)),
            target_tile: (gi / TILE, gj / TILE),
            reached: vec![NONE; n * n],
            bits: Vec::new(),
            queued: vec![false; n * n],
            queue: BinaryHeap::new(),
        };
        let k = (sj / TILE) * n + si / TILE;
        let mut seed = [0u32; TILE];
        seed[sj % TILE] = 1 << (si % TILE);
        f.add(fs, grid, k, &seed).then_some(f)
    }

    /// Marks the cells `seed` of tile `k` (those that are free) as reached and queues the
    /// tile if that reached anything new; whether it did.
    fn add(&mut self, fs: &mut FreeSpace, grid: &mut Grid, k: usize, seed: &[u32; TILE]) -> bool {
        let grew = match grid.class(fs, k) {
            Class::Unseen | Class::Empty => false,
            Class::Full => {
                let g = self.reached[k] == NONE;
                self.reached[k] = WHOLE;
                g
            }
            Class::Mixed(m) => {
                if self.reached[k] == NONE {
                    self.bits.push([0; TILE]);
                    self.reached[k] = (self.bits.len() - 1) as u32;
                }
                let f = &grid.free[m as usize];
                let r = &mut self.bits[self.reached[k] as usize];
                let mut grew = false;
                for y in 0..TILE {
                    let add = seed[y] & f[y] & !r[y];
                    if add != 0 {
                        r[y] |= add;
                        grew = true;
                    }
                }
                grew
            }
        };
        if grew && !self.queued[k] {
            self.queued[k] = true;
            let (tx, ty) = (k % self.n, k / self.n);
            let d = tx.abs_diff(self.target_tile.0) + ty.abs_diff(self.target_tile.1);
            self.queue.push((Reverse(d), k));
        }
        grew
    }

    /// Expands the queued tile nearest the target.
    fn step(&mut self, fs: &mut FreeSpace, grid: &mut Grid) -> Step {
        let Some((_, k)) = self.queue.pop() else {
            return Step::Exhausted;
        };
        self.queued[k] = false;
        let r = match self.reached[k] {
            WHOLE => FULL,
            i => {
                let Class::Mixed(m) = grid.class[k] else {
                    unreachable!("only mixed tiles carry bits")
                };
                let r = &mut self.bits[i as usize];
                fill_tile(r, &grid.free[m as usize]);
                *r
            }
        };
        let (kt, row, bit) = self.target;
        if k == kt && r[row] & bit != 0 {
            return Step::Found;
        }
        let n = self.n;
        let (tx, ty) = (k % n, k / n);
        if tx + 1 < n && r.iter().any(|w| w >> 31 != 0) {
            let mut s = [0; TILE];
            for (y, w) in r.iter().enumerate() {
                s[y] = w >> 31;
            }
            self.add(fs, grid, k + 1, &s);
        }
        if tx > 0 && r.iter().any(|w| w & 1 != 0) {
            let mut s = [0; TILE];
            for (y, w) in r.iter().enumerate() {
                s[y] = (w & 1) << 31;
            }
            self.add(fs, grid, k - 1, &s);
        }
        if ty + 1 < n && r[TILE - 1] != 0 {
            let mut s = [0; TILE];
            s[0] = r[TILE - 1];
            self.add(fs, grid, k + n, &s);
        }
        if ty > 0 && r[0] != 0 {
            let mut s = [0; TILE];
            s[TILE - 1] = r[0];
            self.add(fs, grid, k - n, &s);
        }
        Step::Going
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

/// Grid spacing of [`shortest_path`] (m): 1 mm.
pub const PATH_SPACING: f64 = 1e-3;

/// Clearance of [`shortest_path`]'s free cells (m): 0.5 mm. On the 1 mm grid a passage wider
/// than 2·0.5 mm + √2 mm ≈ 2.4 mm always holds a free 4-connected strip, and the generator
/// emits no passage of 1–3 mm, so every reachable world's route is found, and no passage
/// narrower than 1 mm is used.
pub const PATH_CLEARANCE: f64 = 5e-4;

/// One move of [`shortest_path`]: (dx, dy) in cells, its length (m), and the two cells it
/// passes over (offsets).
type Move = (i32, i32, f64, [(i32, i32); 2]);

/// The moves of [`shortest_path`]'s 16-neighbourhood (one octant's (1,0), (2,1), (1,1) and
/// their images), with the cells each passes over that must be free too.
const MOVES: [(i32, i32); 16] = [
    (1, 0),
    (0, 1),
    (-1, 0),
    (0, -1),
    (1, 1),
    (-1, 1),
    (-1, -1),
    (1, -1),
    (2, 1),
    (1, 2),
    (-1, 2),
    (-2, 1),
    (-2, -1),
    (-1, -2),
    (1, -2),
    (2, -1),
];

/// Length (m) of the shortest path from `start` to `goal` through the free space at
/// clearance [`PATH_CLEARANCE`] among `obstacles` in the workspace disk of radius `radius`:
/// A* (Euclidean heuristic) on a [`PATH_SPACING`] grid with 16-connected moves (a move is
/// allowed when the cells it passes over are free), from the cell of `start` to that of
/// `goal`, plus the two end pieces. `None` when they are not connected.
///
/// Accuracy: a 16-neighbourhood path is at most 1/cos(13.3°) − 1 ≈ 2.75 % longer than the
/// straight segment it replaces, and the clearance and cell size add ≲ 2 mm per corner; the
/// result is an upper bound of the shortest free path's length within those margins. It is
/// the reference of the benchmark's "path length relative to the shortest free path".
pub fn shortest_path(obstacles: &[Shape], radius: f64, start: Vec2, goal: Vec2) -> Option<f64> {
    let n = (2.0 * radius / PATH_SPACING).ceil() as i32 + 2;
    let origin = -(n as f64) * PATH_SPACING / 2.0;
    let centre = |i: i32, j: i32| {
        vec2(
            origin + (i as f64 + 0.5) * PATH_SPACING,
            origin + (j as f64 + 0.5) * PATH_SPACING,
        )
    };
    let cell = |p: Vec2| {
        (
            ((p.x - origin) / PATH_SPACING).floor() as i32,
            ((p.y - origin) / PATH_SPACING).floor() as i32,
        )
    };
    let boxes: Vec<(Vec2, Vec2)> = obstacles.iter().map(|o| o.aabb()).collect();
    let total = (n as usize) * (n as usize);
    // 0 unknown, 1 free, 2 blocked.
    let mut state = vec![0u8; total];
    let free = |i: i32, j: i32, state: &mut [u8]| -> bool {
        if i < 0 || j < 0 || i >= n || j >= n {
            return false;
        }
        let k = j as usize * n as usize + i as usize;
        if state[k] == 0 {
            let p = centre(i, j);
            let mut ok = radius - p.norm() >= PATH_CLEARANCE;
            for (o, b) in obstacles.iter().zip(&boxes) {
                if !ok {
                    break;
                }
                if box_bound(o, *b, p) >= PATH_CLEARANCE {
                    continue;
                }
                ok = o.signed_distance(p) >= PATH_CLEARANCE;
            }
            state[k] = if ok { 1 } else { 2 };
        }
        state[k] == 1
    };
    let (s, g) = (cell(start), cell(goal));
    if !free(s.0, s.1, &mut state) || !free(g.0, g.1, &mut state) {
        return None;
    }
    let steps: Vec<Move> = MOVES
        .iter()
        .map(|&(dx, dy)| {
            let len = ((dx * dx + dy * dy) as f64).sqrt() * PATH_SPACING;
            // Cells passed over: for a unit or diagonal move its two axis neighbours (the
            // diagonal must not cut a corner), for a knight move the two it crosses.
            let over = if dx.abs() + dy.abs() == 1 {
                [(dx, dy), (dx, dy)]
            } else if dx.abs() == 1 && dy.abs() == 1 {
                [(dx, 0), (0, dy)]
            } else if dx.abs() == 2 {
                [(dx / 2, 0), (dx / 2, dy)]
            } else {
                [(0, dy / 2), (dx, dy / 2)]
            };
            (dx, dy, len, over)
        })
        .collect();
    let mut dist = vec![f64::INFINITY; total];
    let idx = |i: i32, j: i32| j as usize * n as usize + i as usize;
    let goal_c = centre(g.0, g.1);
    let h = |i: i32, j: i32| (centre(i, j) - goal_c).norm();
    // Keys are f64 bit patterns of non-negative numbers: they order as the numbers do.
    let mut heap = BinaryHeap::new();
    dist[idx(s.0, s.1)] = 0.0;
    heap.push(Reverse((h(s.0, s.1).to_bits(), s.0, s.1)));
    while let Some(Reverse((_, i, j))) = heap.pop() {
        let d = dist[idx(i, j)];
        if (i, j) == g {
            let ends = (start - centre(s.0, s.1)).norm() + (goal - goal_c).norm();
            return Some(d + ends);
        }
        for &(dx, dy, len, over) in &steps {
            let (a, b) = (i + dx, j + dy);
            if !free(a, b, &mut state)
                || !over
                    .iter()
                    .all(|&(ox, oy)| free(i + ox, j + oy, &mut state))
            {
                continue;
            }
            let nd = d + len;
            let k = idx(a, b);
            if nd < dist[k] {
                dist[k] = nd;
                heap.push(Reverse(((nd + h(a, b)).to_bits(), a, b)));
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tile_fill_follows_a_serpentine_and_stops_at_walls() {
        // Free: rows 0, 2, 4, … fully, joined alternately at column 31 and column 0.
        let mut f = [0u32; TILE];
        for (y, w) in f.iter_mut().enumerate() {
            *w = if y % 2 == 0 {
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

    /// The same question answered the slow way: every cell's sdf, then a breadth-first
    /// search over the whole grid.
    fn brute_force(obstacles: &[Shape], radius: f64, start: Vec2, goal: Vec2, t: f64) -> bool {
        let fs = FreeSpace::new(obstacles, radius, t);
        let n = fs.tiles * TILE;
        let free: Vec<bool> = (0..n * n)
            .map(|c| {
                let p = vec2(
                    fs.origin + ((c % n) as f64 + 0.5) * SPACING,
                    fs.origin + ((c / n) as f64 + 0.5) * SPACING,
                );
                let ws = radius - (p.x * p.x + p.y * p.y).sqrt();
                obstacles
                    .iter()
                    .map(|o| o.signed_distance(p))
                    .fold(ws, f64::min)
                    >= t
            })
            .collect();
        let (si, sj) = fs.cell(start);
        let (gi, gj) = fs.cell(goal);
        let (s, g) = (sj * n + si, gj * n + gi);
        if !free[s] || !free[g] {
            return false;
        }
        let mut seen = vec![false; n * n];
        let mut q = std::collections::VecDeque::from([s]);
        seen[s] = true;
        while let Some(c) = q.pop_front() {
            if c == g {
                return true;
            }
            let (i, j) = (c % n, c / n);
            let mut nb = Vec::new();
            if i + 1 < n {
                nb.push(c + 1);
            }
            if i > 0 {
                nb.push(c - 1);
            }
            if j + 1 < n {
                nb.push(c + n);
            }
            if j > 0 {
                nb.push(c - n);
            }
            for d in nb {
                if free[d] && !seen[d] {
                    seen[d] = true;
                    q.push_back(d);
                }
            }
        }
        false
    }

    #[test]
    fn tiled_fill_agrees_with_brute_force_on_random_worlds() {
        use crate::worldgen::draw::Draw;
        let mut d = Draw::new(12);
        let (mut yes, mut no) = (0, 0);
        for case in 0..60 {
            // A small workspace (a 0.16 m square grid of 320² cells) crowded with walls and
            // blobs, so that both answers occur.
            let radius = 0.08;
            let mut obstacles = Vec::new();
            for _ in 0..d.int(3, 12) {
                let c = d.in_disk(radius);
                obstacles.push(match d.below(3) {
                    0 => Shape::Disk {
                        center: c,
                        radius: d.range(0.002, 0.02),
                    },
                    1 => {
                        let u = d.unit() * d.range(0.01, 0.06);
                        Shape::Capsule {
                            a: c - u,
                            b: c + u,
                            radius: d.range(0.0005, 0.004),
                        }
                    }
                    _ => Shape::SmoothUnion {
                        members: vec![
                            Shape::Capsule {
                                a: c,
                                b: c + d.unit() * 0.04,
                                radius: 0.002,
                            },
                            Shape::RoundedBox {
                                center: c,
                                half_extents: vec2(d.range(0.0, 0.01), d.range(0.0, 0.01)),
                                angle: d.range(0.0, 3.0),
                                radius: 0.001,
                            },
                        ],
                        blend: d.range(0.0, 0.01),
                    },
                });
            }
            let (s, g) = (d.in_disk(radius), d.in_disk(radius));
            let t = [0.0, 5e-4, 1e-3, 2e-3][case % 4];
            let expected = brute_force(&obstacles, radius, s, g, t);
            let mut fs = FreeSpace::new(&obstacles, radius, 0.004);
            assert_eq!(fs.connected(s, g, t), expected, "case {case}");
            // Twice, and in the other direction, with the caches warm.
            assert_eq!(fs.connected(g, s, t), expected, "case {case} reversed");
            if expected {
                yes += 1;
            } else {
                no += 1;
            }
        }
        assert!(yes >= 10 && no >= 10, "{yes} connected, {no} not");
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

    #[test]
    fn shortest_path_is_straight_in_free_space_and_goes_round_a_wall() {
        let (a, b) = (vec2(-0.5, 0.0), vec2(0.5, 0.0));
        let free = shortest_path(&[], 1.0, a, b).unwrap();
        assert!((1.0 - 2e-3..=1.0275 + 2e-3).contains(&free), "{free}");
        // A wall across the segment from y = −0.3 to 0.3 (radius 1 cm): round its end, a
        // path of 2·√(0.5² + 0.31²) ≈ 1.1766 m at least.
        let wall = Shape::Capsule {
            a: vec2(0.0, -0.3),
            b: vec2(0.0, 0.3),
            radius: 0.01,
        };
        let round = shortest_path(std::slice::from_ref(&wall), 1.0, a, b).unwrap();
        let exact = 2.0 * (0.25f64 + 0.31 * 0.31).sqrt();
        assert!(
            round >= exact - 2e-3 && round <= exact * 1.0275,
            "{round} vs {exact}"
        );
        // A closed ring round the goal: no path.
        let ring: Vec<Shape> = (0..24)
            .map(|k| {
                let t0 = k as f64 * std::f64::consts::TAU / 24.0;
                let t1 = t0 + std::f64::consts::TAU / 24.0;
                Shape::Capsule {
                    a: b + vec2(t0.cos(), t0.sin()) * 0.1,
                    b: b + vec2(t1.cos(), t1.sin()) * 0.1,
                    radius: 0.01,
                }
            })
            .collect();
        assert_eq!(shortest_path(&ring, 1.0, a, b), None);
    }
}
