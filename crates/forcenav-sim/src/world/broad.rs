//! The broad phase of the contact queries: a uniform grid over the obstacles' bounding boxes.
//!
//! What it is for: with many obstacles, the point robot's contact query
//! ([`World::contact`](super::contact::World::contact)) and the arm's link–obstacle search
//! ([`ArmPlant::contact`](super::arm_plant::ArmPlant::contact)) would test every obstacle's
//! bounding box at every RK4 stage. [`BroadPhase`] is built once, with the world (immutable,
//! `Sync`, shared by every run and thread of a model): the union of the boxes is cut into
//! about two cells per obstacle and each cell lists, in increasing index, the obstacles whose
//! box meets it. A query visits only the cells under a point or a box.
//!
//! The lists are *candidates*: the callers still apply their exact bounding-box test, and visit
//! the candidates in increasing obstacle index, so the forces they sum (and the order they sum
//! them in) are those of the plain loop over every obstacle, bit for bit.
//!
//! What it is not: no narrow phase (the shapes' point queries, [`super::shapes`]), no
//! incremental updates (the obstacles do not move), and not used below
//! [`BroadPhase::MIN_OBSTACLES`] obstacles, where the plain loop is faster.

use forcenav_control::math::Vec2;

/// A uniform grid over obstacle bounding boxes (see the module doc). Built by
/// [`BroadPhase::new`], immutable afterwards.
#[derive(Clone, Debug)]
pub struct BroadPhase {
    origin: Vec2,
    inv_cell: Vec2,
    nx: usize,
    ny: usize,
    /// Cell c's candidates are `items[start[c]..start[c + 1]]`, cells row-major (x fastest).
    start: Vec<u32>,
    items: Vec<u32>,
}

impl BroadPhase {
    /// Fewer obstacles than this get no broad phase ([`BroadPhase::new`] returns `None`).
    pub const MIN_OBSTACLES: usize = 8;

    /// Largest number of cells along an axis.
    const MAX_CELLS_PER_AXIS: usize = 1024;

    /// The grid for obstacles with bounding boxes `aabbs` (`(min, max)`, as
    /// [`Shape::aabb`](super::shapes::Shape::aabb)), or `None` for fewer than
    /// [`Self::MIN_OBSTACLES`] obstacles, when no box is finite and non-empty, or when more
    /// than 2³² − 1 entries would be needed. Boxes that are empty or not finite are listed
    /// nowhere: no finite point is inside them.
    pub fn new(aabbs: &[(Vec2, Vec2)]) -> Option<BroadPhase> {
        if aabbs.len() < Self::MIN_OBSTACLES || aabbs.len() > u32::MAX as usize {
            return None;
        }
        let usable = |(lo, hi): &(Vec2, Vec2)| {
            lo.x.is_finite()
                && lo.y.is_finite()
                && hi.x.is_finite()
                && hi.y.is_finite()
                && lo.x <= hi.x
                && lo.y <= hi.y
        };
        let mut lo = Vec2::repeat(f64::INFINITY);
        let mut hi = Vec2::repeat(f64::NEG_INFINITY);
        let mut count = 0usize;
        for b in aabbs.iter().filter(|b| usable(b)) {
            lo = lo.inf(&b.0);
            hi = hi.sup(&b.1);
            count += 1;
        }
        if count == 0 {
            return None;
        }
        // About two cells per obstacle, square cells where the extent allows.
        let ext = hi - lo;
        let target = (2 * count) as f64;
        let side = ((ext.x.max(1e-12) * ext.y.max(1e-12)) / target).sqrt();
        let cells = |e: f64| ((e / side).ceil() as usize).clamp(1, Self::MAX_CELLS_PER_AXIS);
        let (nx, ny) = (cells(ext.x), cells(ext.y));
        let inv = |e: f64, n: usize| if e > 0.0 { n as f64 / e } else { 0.0 };
        let mut grid = BroadPhase {
            origin: lo,
            inv_cell: Vec2::new(inv(ext.x, nx), inv(ext.y, ny)),
            nx,
            ny,
            start: vec![0; nx * ny + 1],
            items: Vec::new(),
        };
        // Counting sort: count per cell, prefix sums, then fill in increasing obstacle index.
        let mut total = 0usize;
        for b in aabbs.iter().filter(|b| usable(b)) {
            let (x0, x1, y0, y1) = grid.cell_range(b.0, b.1);
            for iy in y0..=y1 {
                for ix in x0..=x1 {
                    grid.start[iy * nx + ix + 1] += 1;
                }
            }
            total += (x1 - x0 + 1) * (y1 - y0 + 1);
        }
        if total > u32::MAX as usize {
            return None;
        }
        for c in 0..nx * ny {
            grid.start[c + 1] += grid.start[c];
        }
        let mut fill: Vec<u32> = grid.start[..nx * ny].to_vec();
        grid.items = vec![0; total];
        for (i, b) in aabbs.iter().enumerate().filter(|(_, b)| usable(b)) {
            let (x0, x1, y0, y1) = grid.cell_range(b.0, b.1);
            for iy in y0..=y1 {
                for ix in x0..=x1 {
                    let c = iy * nx + ix;
                    grid.items[fill[c] as usize] = i as u32;
                    fill[c] += 1;
                }
            }
        }
        Some(grid)
    }

    /// The cell index along one axis of a coordinate, clamped to the grid. Monotone in `v`
    /// (a subtraction, a multiplication by a positive constant and a floor all are), so a
    /// point inside a box lies in a cell of the box's range.
    #[inline]
    fn axis(v: f64, origin: f64, inv: f64, n: usize) -> usize {
        let c = ((v - origin) * inv).floor();
        if c >= n as f64 {
            n - 1
        } else if c > 0.0 {
            c as usize
        } else {
            0
        }
    }

    /// Cell ranges `(x0, x1, y0, y1)`, inclusive, covering the box `lo`–`hi` (finite).
    #[inline]
    fn cell_range(&self, lo: Vec2, hi: Vec2) -> (usize, usize, usize, usize) {
        let (o, inv) = (self.origin, self.inv_cell);
        (
            Self::axis(lo.x, o.x, inv.x, self.nx),
            Self::axis(hi.x, o.x, inv.x, self.nx),
            Self::axis(lo.y, o.y, inv.y, self.ny),
            Self::axis(hi.y, o.y, inv.y, self.ny),
        )
    }

    /// The obstacles whose bounding box may contain `p` (finite), in increasing index: every
    /// obstacle whose box contains `p` is among them.
    #[inline]
    pub fn at_point(&self, p: Vec2) -> &[u32] {
        let (o, inv) = (self.origin, self.inv_cell);
        let ix = Self::axis(p.x, o.x, inv.x, self.nx);
        let iy = Self::axis(p.y, o.y, inv.y, self.ny);
        let c = iy * self.nx + ix;
        &self.items[self.start[c] as usize..self.start[c + 1] as usize]
    }

    /// Calls `f` with the candidates of every cell that meets the box `lo`–`hi` (finite): every
    /// obstacle whose box meets `lo`–`hi` is among them, possibly several times (once per
    /// shared cell), in no particular order across cells.
    #[inline]
    pub fn in_box(&self, lo: Vec2, hi: Vec2, mut f: impl FnMut(&[u32])) {
        let (x0, x1, y0, y1) = self.cell_range(lo, hi);
        for iy in y0..=y1 {
            let row = iy * self.nx;
            for ix in x0..=x1 {
                let c = row + ix;
                f(&self.items[self.start[c] as usize..self.start[c + 1] as usize]);
            }
        }
    }

    /// Number of cells along x and y.
    pub fn dims(&self) -> (usize, usize) {
        (self.nx, self.ny)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use forcenav_control::math::vec2;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random_boxes(rng: &mut ChaCha8Rng, n: usize) -> Vec<(Vec2, Vec2)> {
        (0..n)
            .map(|k| {
                if k % 97 == 3 {
                    // Empty box (an empty smooth union).
                    return (Vec2::repeat(f64::INFINITY), Vec2::repeat(f64::NEG_INFINITY));
                }
                let c = vec2(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
                let size = if k % 50 == 0 { 0.8 } else { 0.03 };
                let e = vec2(rng.random_range(0.0..size), rng.random_range(0.0..size));
                (c - e, c + e)
            })
            .collect()
    }

    fn inside(p: Vec2, (lo, hi): (Vec2, Vec2)) -> bool {
        !(p.x < lo.x || p.y < lo.y || p.x > hi.x || p.y > hi.y)
    }

    #[test]
    fn few_obstacles_get_no_grid() {
        let b = vec![(vec2(0.0, 0.0), vec2(1.0, 1.0)); BroadPhase::MIN_OBSTACLES - 1];
        assert!(BroadPhase::new(&b).is_none());
    }

    #[test]
    fn point_candidates_hold_every_box_containing_the_point_in_order() {
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        let boxes = random_boxes(&mut rng, 1000);
        let g = BroadPhase::new(&boxes).unwrap();
        let (nx, ny) = g.dims();
        assert!(nx * ny >= 1000 && nx * ny <= 4000, "{nx} × {ny}");
        for k in 0..20_000 {
            // Points inside, outside and on the edges of the boxes.
            let p = if k % 3 == 0 {
                let (lo, hi) = boxes[k % boxes.len()];
                if !lo.x.is_finite() {
                    continue;
                }
                if k % 2 == 0 {
                    lo
                } else {
                    hi
                }
            } else {
                vec2(rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0))
            };
            let cand = g.at_point(p);
            assert!(cand.windows(2).all(|w| w[0] < w[1]), "not increasing");
            let expect: Vec<u32> = (0..boxes.len() as u32)
                .filter(|&i| inside(p, boxes[i as usize]))
                .collect();
            let got: Vec<u32> = cand
                .iter()
                .copied()
                .filter(|&i| inside(p, boxes[i as usize]))
                .collect();
            assert_eq!(got, expect, "at {p:?}");
        }
    }

    #[test]
    fn box_candidates_hold_every_overlapping_box() {
        let mut rng = ChaCha8Rng::seed_from_u64(13);
        let boxes = random_boxes(&mut rng, 500);
        let g = BroadPhase::new(&boxes).unwrap();
        for _ in 0..2000 {
            let c = vec2(rng.random_range(-1.5..1.5), rng.random_range(-1.5..1.5));
            let e = vec2(rng.random_range(0.0..0.4), rng.random_range(0.0..0.4));
            let (lo, hi) = (c - e, c + e);
            let mut seen = vec![false; boxes.len()];
            g.in_box(lo, hi, |cand| {
                for &i in cand {
                    seen[i as usize] = true;
                }
            });
            for (i, (blo, bhi)) in boxes.iter().enumerate() {
                let overlap = !(hi.x < blo.x || hi.y < blo.y || lo.x > bhi.x || lo.y > bhi.y);
                assert!(!overlap || seen[i], "box {i} missed");
            }
        }
    }
}
