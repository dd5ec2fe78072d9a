//! The joint-grid search of a [`Detour`]: the blockers, the violation of a configuration, the
//! weighted A* and the shortcut (the parent module's doc has the method).
//!
//! What it is not: the deadlock monitor, the retreat and the path follower, which are the
//! parent module's.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use super::{Detour, NoPath};
use crate::arm::{ArmModel, MAX_LINKS};
use crate::field::KnownObstacle;
use crate::math::Vec2;

/// Grid steps from a violating start within which the search may pass through cells no worse
/// than the start ([`Detour`]'s escape from a contact it rests on).
const ESCAPE_STEPS: f64 = 6.0;

/// Cost of a cell step into a configuration whose links lie fully on a soft blocker (an
/// observer's link contact), in steps, per `link_radius + clearance` of violation.
const SOFT_COST: f32 = 1000.0;

/// An obstacle point for the search: position, radius (0 for a touched point) and the
/// distance below which a link segment's axis blocks the cell (`soft`: costs, not blocks).
///
/// Hard blockers are what the tip's force sensor touched and the known map. The momentum
/// observer's located link contacts are hard in a first search and soft in a second, made
/// when the first finds nothing: their location along the link can be wrong (measured on
/// generated worlds: a contact held while the arm moves leaves a trail of points up to 8 cm
/// off any surface), so the second search pays [`SOFT_COST`] to pass them instead of treating
/// them as walls, and no "no path" verdict rests on them.
#[derive(Clone, Copy, Debug)]
pub(super) struct Blocker {
    p: Vec2,
    thr: f64,
    soft: bool,
}

impl Detour {
    /// The blockers of a search: touched points, located link contacts and known obstacles,
    /// each at `link_radius + clearance` (+ its radius); a start already closer may leave
    /// ([`Detour::plan`]'s escape rule).
    pub(super) fn gather(
        &mut self,
        touched: &[Vec2],
        links: &[Vec2],
        known: &[KnownObstacle],
        clearance: f64,
        soft_links: bool,
    ) {
        self.blockers.clear();
        let base = self.cfg.link_radius + clearance;
        let pts = touched
            .iter()
            .map(|p| (*p, 0.0, false))
            .chain(links.iter().map(|p| (*p, 0.0, soft_links)))
            .chain(known.iter().map(|k| match *k {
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

    /// The violation of configuration `q`: the largest `thr − distance` over the links and
    /// the hard blockers, and over the soft ones (m; ≤ 0: free).
    pub(super) fn pen(&self, q: &[f64], kin: &ArmModel) -> (f64, f64) {
        let mut joints = [Vec2::zeros(); MAX_LINKS + 1];
        kin.joint_positions_into(q, &mut joints[..=self.n]);
        let rmax = self.rmax;
        let (mut worst, mut soft) = (-1.0f64, -1.0f64);
        for j in 0..self.n {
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

    /// Whether a move to violation `to` is allowed: into a free configuration, or — within
    /// [`ESCAPE_STEPS`] grid steps of a start that itself lies on what it touches — no worse
    /// than the start (`start`) by more than 1 mm, so that the arm can leave a contact it
    /// is resting on.
    fn allowed(to: f64, start: f64, steps: f64) -> bool {
        to <= 0.0 || (start > 0.0 && steps <= ESCAPE_STEPS && to <= start + 1e-3)
    }

    /// Whether the straight joint-space segment from `a` to `b` is allowed throughout, and
    /// comes no nearer the soft blockers than `soft` (violation, m), checked at least every
    /// `clearance / 2` of point motion.
    fn segment_free(
        &self,
        a: &[f64; MAX_LINKS],
        b: &[f64; MAX_LINKS],
        kin: &ArmModel,
        c: f64,
        soft: f64,
    ) -> bool {
        let n = self.n;
        let d: f64 = (0..n).map(|j| self.lever[j] * (b[j] - a[j]).abs()).sum();
        let k = (d / (0.5 * c)).ceil().max(1.0) as usize;
        let mut q = [0.0; MAX_LINKS];
        let start = self.start_pen;
        (1..=k).all(|i| {
            let s = i as f64 / k as f64;
            for j in 0..n {
                q[j] = a[j] + s * (b[j] - a[j]);
            }
            let (p, ps) = self.pen(&q[..n], kin);
            if ps > soft.max(0.0) + 1e-3 {
                return false;
            }
            // Along a shortcut the escape allowance holds only as near the start as the
            // search allowed it.
            let steps = (0..n)
                .map(|j| self.lever[j] * (q[j] - self.q0[j]).abs())
                .sum::<f64>()
                / self.cfg.step;
            Self::allowed(p, start, steps)
        })
    }

    /// Weighted A* over the joint grid anchored at `q`, then a greedy shortcut: the path (its
    /// first entry `q`) and the cells expanded.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn plan(
        &mut self,
        t: f64,
        q: &[f64],
        kin: &ArmModel,
        touched: &[Vec2],
        links: &[Vec2],
        known: &[KnownObstacle],
        clearance: f64,
        tol: f64,
        soft_links: bool,
    ) -> Result<(Vec<[f64; MAX_LINKS]>, usize), NoPath> {
        let n = self.n;
        self.gather(touched, links, known, clearance, soft_links);
        let total: usize = self.dims[..n].iter().product();
        self.rmax = self.blockers.iter().map(|b| b.thr).fold(0.0, f64::max);
        if self.cells.len() != total {
            self.cells = vec![0; total];
            self.pens = vec![f32::NAN; total];
            self.softs = vec![f32::NAN; total];
            self.g = vec![f32::INFINITY; total];
            self.parent = vec![255; total];
        } else {
            for &c in &self.touched_cells {
                self.cells[c as usize] = 0;
                self.pens[c as usize] = f32::NAN;
                self.softs[c as usize] = f32::NAN;
                self.g[c as usize] = f32::INFINITY;
                self.parent[c as usize] = 255;
            }
        }
        self.touched_cells.clear();
        let (dims, delta, step) = (self.dims, self.delta, self.cfg.step);
        let goal = self.cfg.goal;
        let stride = {
            let mut s = [1usize; MAX_LINKS];
            for j in 1..n {
                s[j] = s[j - 1] * dims[j - 1];
            }
            s
        };
        let coords = |mut c: usize| {
            let mut i = [0usize; MAX_LINKS];
            for j in 0..n {
                i[j] = c % dims[j];
                c /= dims[j];
            }
            i
        };
        let config = |i: &[usize; MAX_LINKS]| {
            let mut a = [0.0; MAX_LINKS];
            for j in 0..n {
                a[j] = q[j] + i[j] as f64 * delta[j];
            }
            a
        };
        let h = |a: &[f64; MAX_LINKS]| {
            (((kin.tip_position(&a[..n]) - goal).norm() - tol).max(0.0) / step) as f32
        };
        let soft_scale = (self.cfg.link_radius + clearance) as f32;
        let mut open: BinaryHeap<Reverse<(OrdF32, u32)>> = BinaryHeap::new();
        self.g[0] = 0.0;
        self.cells[0] = 1;
        let (p0, s0) = self.pen(q, kin);
        self.pens[0] = p0 as f32;
        self.softs[0] = s0 as f32;
        self.start_pen = f64::from(self.pens[0]);
        self.q0 = [0.0; MAX_LINKS];
        self.q0[..n].copy_from_slice(q);
        self.touched_cells.push(0);
        open.push(Reverse((OrdF32(2.0 * h(&config(&[0; MAX_LINKS]))), 0)));
        let mut expanded = 0usize;
        let mut found = None;
        while let Some(Reverse((_, c))) = open.pop() {
            let c = c as usize;
            if self.cells[c] & 4 != 0 {
                continue;
            }
            self.cells[c] |= 4;
            expanded += 1;
            let i = coords(c);
            let a = config(&i);
            if self.pens[c] <= 0.0 && (kin.tip_position(&a[..n]) - goal).norm() <= tol {
                found = Some(c);
                break;
            }
            for j in 0..n {
                for (dir, up) in [(2 * j, true), (2 * j + 1, false)] {
                    let mut ni = i;
                    ni[j] = if up {
                        (i[j] + 1) % dims[j]
                    } else {
                        (i[j] + dims[j] - 1) % dims[j]
                    };
                    let nc: usize = (0..n).map(|k| ni[k] * stride[k]).sum();
                    let st = self.cells[nc];
                    if st & 4 != 0 {
                        continue;
                    }
                    let na = config(&ni);
                    if st & 3 == 0 {
                        self.touched_cells.push(nc as u32);
                        let (p, s) = self.pen(&na[..n], kin);
                        self.pens[nc] = p as f32;
                        self.softs[nc] = s as f32;
                        self.cells[nc] = 1;
                    }
                    let cost = (self.lever[j] * delta[j] / step) as f32
                        + SOFT_COST * self.softs[nc].max(0.0) / soft_scale;
                    let ng = self.g[c] + cost;
                    // Grid steps from the start (the escape rule's measure: not the cost,
                    // which includes the soft blockers' penalty).
                    let pen = f64::from(self.pens[nc]);
                    let steps = if pen > 0.0 && self.start_pen > 0.0 {
                        (0..n)
                            .map(|k| {
                                let i = ni[k].min(dims[k] - ni[k]) as f64;
                                self.lever[k] * i * delta[k] / step
                            })
                            .sum()
                    } else {
                        0.0
                    };
                    if !Self::allowed(pen, self.start_pen, steps) {
                        continue;
                    }
                    if ng < self.g[nc] {
                        self.g[nc] = ng;
                        self.parent[nc] = dir as u8;
                        open.push(Reverse((OrdF32(ng + 2.0 * h(&na)), nc as u32)));
                    }
                }
            }
        }
        let Some(end) = found else {
            return Err(NoPath {
                t,
                expanded,
                points: self.blockers.iter().filter(|b| !b.soft).count(),
                clearance,
                goal_tol: tol,
                step,
            });
        };
        // Walk back, accumulating unwrapped steps.
        let mut moves = Vec::new();
        let mut c = end;
        while self.parent[c] != 255 {
            let dir = self.parent[c] as usize;
            let (j, up) = (dir / 2, dir.is_multiple_of(2));
            moves.push((j, up));
            let mut i = coords(c);
            i[j] = if up {
                (i[j] + dims[j] - 1) % dims[j]
            } else {
                (i[j] + 1) % dims[j]
            };
            c = (0..n).map(|k| i[k] * stride[k]).sum();
        }
        moves.reverse();
        let mut path = Vec::with_capacity(moves.len() + 1);
        let mut a = [0.0; MAX_LINKS];
        a[..n].copy_from_slice(q);
        path.push(a);
        for (j, up) in moves {
            a[j] += if up { delta[j] } else { -delta[j] };
            path.push(a);
        }
        let softs: Vec<f64> = path
            .iter()
            .map(|a| self.pen(&a[..n], kin).1.max(0.0))
            .collect();
        Ok((self.shortcut(path, &softs, kin, clearance), expanded))
    }

    /// Greedy shortcut: from each kept waypoint, the farthest of the next 64 reachable by a
    /// free straight segment that comes no nearer the soft blockers than the path it replaces
    /// (`softs`: the violation at each waypoint).
    fn shortcut(
        &self,
        path: Vec<[f64; MAX_LINKS]>,
        softs: &[f64],
        kin: &ArmModel,
        c: f64,
    ) -> Vec<[f64; MAX_LINKS]> {
        let last = path.len() - 1;
        let mut out = vec![path[0]];
        let mut i = 0;
        while i < last {
            let mut j = (i + 64).min(last);
            while j > i + 1 && {
                let soft = softs[i..=j].iter().fold(0.0f64, |m, &v| m.max(v));
                !self.segment_free(&path[i], &path[j], kin, c, soft)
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
