//! The joint-grid search of a [`Detour`](super::Detour): the blockers, the violation of a
//! configuration, the weighted A* and the shortcut (the parent module's doc has the method),
//! over the buffers of a [`SearchWorkspace`].
//!
//! What it is not: the grid's fixed geometry (`grid.rs`), nor the deadlock monitor,
//! the retreat and the path follower (`monitor.rs`).

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use super::grid::{Cell, JointGrid, Joints};
use super::{
    NoPath, ESCAPE_SLACK, ESCAPE_STEPS, HEURISTIC_WEIGHT, SEGMENT_CHECK_CLEARANCES,
    SHORTCUT_LOOKAHEAD, SOFT_COST, SOFT_SLACK,
};
use crate::arm::{ArmModel, MAX_LINKS};
use crate::field::KnownObstacle;
use crate::math::Vec2;

/// The violation ([`SearchWorkspace::pen`]) of a configuration with no blocker near its links:
/// any negative value means free; −1 m lies below every violation a blocker can produce.
const NO_VIOLATION: f64 = -1.0;

/// A cell's state bits: visited (its violation computed).
const CELL_SEEN: u8 = 1;
/// A cell's state bits: closed (expanded by the A*).
const CELL_CLOSED: u8 = 4;
/// A cell's state bits: the mask of the visit state (unknown 0, seen 1, blocked 2).
const CELL_VISIT_MASK: u8 = 3;
/// The parent direction of the start cell (the walk back ends there).
const PARENT_START: u8 = u8::MAX;

/// An obstacle point for the search: position, radius (0 for a touched point) and the
/// distance below which a link segment's axis blocks the cell (`soft`: costs, not blocks).
///
/// Hard blockers are what the tip's force sensor touched and the known map. The momentum
/// observer's located link contacts are hard in a first search and soft in a second, made
/// when the first finds nothing: their location along the link can be wrong (a contact held
/// while the arm moves leaves a trail of points centimetres off any surface), so the second
/// search pays [`SOFT_COST`] to pass them instead of treating them as walls, and no "no path"
/// verdict rests on them.
#[derive(Clone, Copy, Debug)]
struct Blocker {
    p: Vec2,
    thr: f64,
    soft: bool,
}

/// What one search is asked: from where, round what, with which clearance and tolerance.
#[derive(Clone, Copy, Debug)]
pub(super) struct SearchQuery<'a> {
    /// Time of the search (s), for the [`NoPath`] it may return.
    pub t: f64,
    /// The start configuration (n joint angles): cell 0 of the grid.
    pub q: &'a [f64],
    /// The controller's kinematics.
    pub kin: &'a ArmModel,
    /// The tip's touched points (hard blockers).
    pub touched: &'a [Vec2],
    /// The observer's located link contacts (hard, or soft with `soft_links`).
    pub links: &'a [Vec2],
    /// The known map (hard blockers).
    pub known: &'a [KnownObstacle],
    /// Clearance kept from every blocker (m).
    pub clearance: f64,
    /// Goal tolerance: the search ends with the tip this near x_D (m).
    pub tol: f64,
    /// Whether the link contacts are costs rather than walls.
    pub soft_links: bool,
}

/// Why a search failed: the [`NoPath`], and whether the start itself violated a blocker (the
/// escape rule then limits the search, and its "no path" is no verdict).
#[derive(Clone, Copy, Debug)]
pub(super) struct SearchFailure {
    /// What the search did.
    pub no_path: NoPath,
    /// The start lay on (within the clearance of) what it must clear.
    pub start_violates: bool,
}

/// A found path: the waypoints after the shortcut (the start first) and the cells expanded.
pub(super) type Found = (Vec<Joints>, usize);

/// The search's scratch buffers, one entry per grid cell, allocated at the first search and
/// reset cell by cell (only the cells the last search touched) at each next one.
#[derive(Clone, Debug, Default)]
pub(super) struct SearchWorkspace {
    /// Per cell: 0 unknown, [`CELL_SEEN`], | [`CELL_CLOSED`].
    cells: Vec<u8>,
    /// Per cell: its violation of the hard blockers, NaN until computed.
    pens: Vec<f32>,
    /// Per cell: its violation of the soft blockers (the observer's link contacts).
    softs: Vec<f32>,
    /// Per cell: the A*'s cost from the start.
    g: Vec<f32>,
    /// Per cell: the neighbour direction it was reached by (2·joint + sign),
    /// [`PARENT_START`] for the start.
    parent: Vec<u8>,
    /// The cells the present search touched (to reset for the next).
    touched_cells: Vec<u32>,
    /// The open list: (cost + weighted heuristic, cell).
    open: BinaryHeap<Reverse<(OrdF32, u32)>>,
    /// The blockers of the present search, sorted by x.
    blockers: Vec<Blocker>,
    /// Largest blocker threshold of the present search (m).
    rmax: f64,
    /// The violation at the start of the present search (m).
    start_pen: f64,
    /// The start of the present search.
    q0: Joints,
}

/// Whether a move to violation `to` is allowed: into a free configuration, or — within
/// [`ESCAPE_STEPS`] grid steps of a start that itself lies on what it touches — no worse than
/// the start (`start`) by more than [`ESCAPE_SLACK`], so that the arm can leave a contact it is
/// resting on.
fn allowed(to: f64, start: f64, steps: f64) -> bool {
    to <= 0.0 || (start > 0.0 && steps <= ESCAPE_STEPS && to <= start + ESCAPE_SLACK)
}

/// The A*'s heuristic at `a`: the tip's distance to the goal tolerance, in steps (admissible:
/// one step moves the tip at most `step`).
fn heuristic(grid: &JointGrid, s: &SearchQuery, a: &Joints) -> f32 {
    let (n, goal, step) = (grid.n, grid.cfg.goal, grid.cfg.step);
    (((s.kin.tip_position(&a[..n]) - goal).norm() - s.tol).max(0.0) / step) as f32
}

/// Grid steps of cell `ni` from the start, each joint's the shorter way round (the escape
/// rule's measure: not the cost, which includes the soft blockers' penalty).
fn steps_from_start(grid: &JointGrid, ni: &Cell) -> f64 {
    let (dims, delta, step) = (grid.dims, grid.delta, grid.cfg.step);
    (0..grid.n)
        .map(|k| {
            let i = ni[k].min(dims[k] - ni[k]) as f64;
            grid.lever[k] * i * delta[k] / step
        })
        .sum()
}

impl SearchWorkspace {
    /// Weighted A* over `grid` anchored at `s.q`, then a greedy shortcut: the path (its first
    /// entry `s.q`) and the cells expanded.
    pub fn plan(&mut self, grid: &JointGrid, s: &SearchQuery) -> Result<Found, SearchFailure> {
        self.prepare(grid, s);
        let (found, expanded) = self.astar(grid, s);
        let Some(end) = found else {
            return Err(SearchFailure {
                no_path: NoPath {
                    t: s.t,
                    expanded,
                    points: self.blockers.iter().filter(|b| !b.soft).count(),
                    clearance: s.clearance,
                    goal_tol: s.tol,
                    step: grid.cfg.step,
                },
                start_violates: self.start_pen > 0.0,
            });
        };
        let path = self.walk_back(grid, s.q, end);
        let softs: Vec<f64> = path
            .iter()
            .map(|a| self.pen(grid, &a[..grid.n], s.kin).1.max(0.0))
            .collect();
        Ok((
            self.shortcut(grid, path, &softs, s.kin, s.clearance),
            expanded,
        ))
    }

    /// The blockers of a search: touched points, located link contacts and known obstacles,
    /// each at `link_radius + clearance` (+ its radius), sorted by x; a start already closer
    /// may leave (the escape rule of [`allowed`]).
    fn gather(&mut self, grid: &JointGrid, s: &SearchQuery) {
        self.blockers.clear();
        let base = grid.cfg.link_radius + s.clearance;
        let pts = s
            .touched
            .iter()
            .map(|p| (*p, 0.0, false))
            .chain(s.links.iter().map(|p| (*p, 0.0, s.soft_links)))
            .chain(s.known.iter().map(|k| match *k {
                KnownObstacle::Point { center, .. } => (center, 0.0, false),
                KnownObstacle::Disk { center, radius, .. } => (center, radius, false),
            }));
        for (p, r, soft) in pts {
            self.blockers.push(Blocker {
                p,
                thr: base + r,
                soft,
            });
        }
        self.blockers.sort_by(|a, b| a.p.x.total_cmp(&b.p.x));
    }

    /// The blockers gathered, the buffers sized for `grid` (or the last search's cells reset)
    /// and the start cell entered: ready for [`SearchWorkspace::astar`].
    fn prepare(&mut self, grid: &JointGrid, s: &SearchQuery) {
        self.gather(grid, s);
        let total = grid.total();
        self.rmax = self.blockers.iter().map(|b| b.thr).fold(0.0, f64::max);
        if self.cells.len() != total {
            self.cells = vec![0; total];
            self.pens = vec![f32::NAN; total];
            self.softs = vec![f32::NAN; total];
            self.g = vec![f32::INFINITY; total];
            self.parent = vec![PARENT_START; total];
        } else {
            for &c in &self.touched_cells {
                self.cells[c as usize] = 0;
                self.pens[c as usize] = f32::NAN;
                self.softs[c as usize] = f32::NAN;
                self.g[c as usize] = f32::INFINITY;
                self.parent[c as usize] = PARENT_START;
            }
        }
        self.touched_cells.clear();
        self.open.clear();
        self.g[0] = 0.0;
        self.cells[0] = CELL_SEEN;
        let (p0, s0) = self.pen(grid, s.q, s.kin);
        self.pens[0] = p0 as f32;
        self.softs[0] = s0 as f32;
        self.start_pen = f64::from(self.pens[0]);
        self.q0 = [0.0; MAX_LINKS];
        self.q0[..grid.n].copy_from_slice(s.q);
        self.touched_cells.push(0);
        let h0 = heuristic(grid, s, &grid.config(s.q, &[0; MAX_LINKS]));
        self.open.push(Reverse((OrdF32(HEURISTIC_WEIGHT * h0), 0)));
    }

    /// The A* from the prepared start: the first free cell whose tip lies within the
    /// tolerance of x_D, if any, and the cells expanded.
    fn astar(&mut self, grid: &JointGrid, s: &SearchQuery) -> (Option<usize>, usize) {
        let mut expanded = 0usize;
        while let Some(Reverse((_, c))) = self.open.pop() {
            let c = c as usize;
            if self.cells[c] & CELL_CLOSED != 0 {
                continue;
            }
            self.cells[c] |= CELL_CLOSED;
            expanded += 1;
            let i = grid.coords(c);
            let a = grid.config(s.q, &i);
            if self.pens[c] <= 0.0
                && (s.kin.tip_position(&a[..grid.n]) - grid.cfg.goal).norm() <= s.tol
            {
                return (Some(c), expanded);
            }
            for j in 0..grid.n {
                for (dir, up) in [(2 * j, true), (2 * j + 1, false)] {
                    self.relax(grid, s, c, grid.neighbour(&i, j, up), j, dir as u8);
                }
            }
        }
        (None, expanded)
    }

    /// One A* edge: from the expanded cell `c` to its neighbour `ni` one step of joint `j` away
    /// (direction `dir`): its violation computed on first sight, the move checked against the
    /// escape rule, and the neighbour opened when the path through `c` is cheaper.
    fn relax(&mut self, grid: &JointGrid, s: &SearchQuery, c: usize, ni: Cell, j: usize, dir: u8) {
        let nc = grid.index(&ni);
        let st = self.cells[nc];
        if st & CELL_CLOSED != 0 {
            return;
        }
        let na = grid.config(s.q, &ni);
        if st & CELL_VISIT_MASK == 0 {
            self.touched_cells.push(nc as u32);
            let (p, sv) = self.pen(grid, &na[..grid.n], s.kin);
            self.pens[nc] = p as f32;
            self.softs[nc] = sv as f32;
            self.cells[nc] = CELL_SEEN;
        }
        let soft_scale = (grid.cfg.link_radius + s.clearance) as f32;
        let cost = (grid.lever[j] * grid.delta[j] / grid.cfg.step) as f32
            + SOFT_COST * self.softs[nc].max(0.0) / soft_scale;
        let ng = self.g[c] + cost;
        let pen = f64::from(self.pens[nc]);
        let steps = if pen > 0.0 && self.start_pen > 0.0 {
            steps_from_start(grid, &ni)
        } else {
            0.0
        };
        if !allowed(pen, self.start_pen, steps) {
            return;
        }
        if ng < self.g[nc] {
            self.g[nc] = ng;
            self.parent[nc] = dir;
            let f = ng + HEURISTIC_WEIGHT * heuristic(grid, s, &na);
            self.open.push(Reverse((OrdF32(f), nc as u32)));
        }
    }

    /// The path from the start `q` to cell `end`, walked back along the parents, the joint
    /// angles accumulated unwrapped (a path may go round a joint's circle).
    fn walk_back(&self, grid: &JointGrid, q: &[f64], end: usize) -> Vec<Joints> {
        let mut moves = Vec::new();
        let mut c = end;
        while self.parent[c] != PARENT_START {
            let dir = self.parent[c] as usize;
            let (j, up) = (dir / 2, dir.is_multiple_of(2));
            moves.push((j, up));
            c = grid.index(&grid.neighbour(&grid.coords(c), j, !up));
        }
        moves.reverse();
        let mut path = Vec::with_capacity(moves.len() + 1);
        let mut a = [0.0; MAX_LINKS];
        a[..grid.n].copy_from_slice(q);
        path.push(a);
        for (j, up) in moves {
            a[j] += if up { grid.delta[j] } else { -grid.delta[j] };
            path.push(a);
        }
        path
    }

    /// The violation of configuration `q`: the largest `thr − distance` over the links and
    /// the hard blockers, and over the soft ones (m; ≤ 0: free).
    fn pen(&self, grid: &JointGrid, q: &[f64], kin: &ArmModel) -> (f64, f64) {
        let n = grid.n;
        let mut joints = [Vec2::zeros(); MAX_LINKS + 1];
        kin.joint_positions_into(q, &mut joints[..=n]);
        let rmax = self.rmax;
        let (mut worst, mut soft) = (NO_VIOLATION, NO_VIOLATION);
        for j in 0..n {
            let (a, b) = (joints[j], joints[j + 1]);
            let lo = a.x.min(b.x) - rmax;
            let hi = a.x.max(b.x) + rmax;
            let (ylo, yhi) = (a.y.min(b.y) - rmax, a.y.max(b.y) + rmax);
            let start = self.blockers.partition_point(|k| k.p.x < lo);
            for k in self.blockers[start..].iter().take_while(|k| k.p.x <= hi) {
                if k.p.y >= ylo && k.p.y <= yhi {
                    let v = k.thr - seg_dist(a, b, k.p);
                    if k.soft {
                        soft = soft.max(v);
                    } else {
                        worst = worst.max(v);
                    }
                }
            }
        }
        (worst, soft)
    }

    /// Whether the straight joint-space segment from `a` to `b` is allowed throughout, and
    /// comes no nearer the soft blockers than `soft` (violation, m), checked at least every
    /// [`SEGMENT_CHECK_CLEARANCES`] of the clearance `c` of point motion.
    fn segment_free(
        &self,
        grid: &JointGrid,
        (a, b): (&Joints, &Joints),
        kin: &ArmModel,
        c: f64,
        soft: f64,
    ) -> bool {
        let n = grid.n;
        let d = grid.point_motion(&a[..n], &b[..n]);
        let k = (d / (SEGMENT_CHECK_CLEARANCES * c)).ceil().max(1.0) as usize;
        let mut q = [0.0; MAX_LINKS];
        let start = self.start_pen;
        (1..=k).all(|i| {
            let s = i as f64 / k as f64;
            for j in 0..n {
                q[j] = a[j] + s * (b[j] - a[j]);
            }
            let (p, ps) = self.pen(grid, &q[..n], kin);
            if ps > soft.max(0.0) + SOFT_SLACK {
                return false;
            }
            // Along a shortcut the escape allowance holds only as near the start as the
            // search allowed it.
            let steps = grid.point_motion(&self.q0[..n], &q[..n]) / grid.cfg.step;
            allowed(p, start, steps)
        })
    }

    /// Greedy shortcut: from each kept waypoint, the farthest of the next
    /// [`SHORTCUT_LOOKAHEAD`] reachable by a free straight segment that comes no nearer the
    /// soft blockers than the path it replaces (`softs`: the violation at each waypoint).
    fn shortcut(
        &self,
        grid: &JointGrid,
        path: Vec<Joints>,
        softs: &[f64],
        kin: &ArmModel,
        c: f64,
    ) -> Vec<Joints> {
        let last = path.len() - 1;
        let mut out = vec![path[0]];
        let mut i = 0;
        while i < last {
            let mut j = (i + SHORTCUT_LOOKAHEAD).min(last);
            while j > i + 1 && {
                let soft = softs[i..=j].iter().fold(0.0f64, |m, &v| m.max(v));
                !self.segment_free(grid, (&path[i], &path[j]), kin, c, soft)
            } {
                j -= 1;
            }
            out.push(path[j]);
            i = j;
        }
        out
    }
}

/// f32 ordered by `total_cmp`, for the open list.
#[derive(Clone, Copy, Debug, PartialEq)]
struct OrdF32(f32);

impl Eq for OrdF32 {}

impl PartialOrd for OrdF32 {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for OrdF32 {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

/// Distance from `p` to the segment [a, b] (m).
pub(super) fn seg_dist(a: Vec2, b: Vec2, p: Vec2) -> f64 {
    let ab = b - a;
    let l2 = ab.norm_squared();
    let s = if l2 > 0.0 {
        ((p - a).dot(&ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + ab * s - p).norm()
}
