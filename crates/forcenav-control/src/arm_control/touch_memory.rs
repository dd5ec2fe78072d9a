//! The touched-point memory of the arm: where the tip has sensed a contact.
//!
//! What it is for: every tip position where a force is sensed in contact mode becomes an
//! obstacle point β_co of β (5) for the null-space term (14) ([`crate::arm_control`]). The
//! memory is a fixed-capacity uniform-grid hash, thinned so that no two points are closer
//! than a spacing, with exact radius queries served from a cell-sorted copy of the points —
//! all allocated once, nothing per step.
//!
//! What it is not: not the navigation field's obstacle set (φ keeps its own fixed map), not a
//! map of the true obstacles (only what the tip touched), and not a nearest-neighbour index
//! for arbitrary data (planar points, radius queries about the cell size).

use std::fmt;

use crate::math::{is_finite, Vec2};

const EMPTY: u32 = u32::MAX;

/// The memory of the tip's contact points: a fixed-capacity uniform-grid hash of points in
/// the plane, thinned so that no two are closer than [`spacing`](TouchMemory::spacing).
///
/// - **Storage**: the points in insertion order (at most `capacity`), a chain link per point
///   and a table of bucket heads (a power of two ≥ 2·capacity) indexed by a hash of the grid
///   cell (⌊x/cell⌋, ⌊y/cell⌋). All of it is allocated by [`new`](TouchMemory::new); nothing
///   allocates afterwards (a clone keeps the capacity).
/// - **Index for queries**: after every insert, a copy of the points sorted by cell, column
///   by column (x cell, then y cell, then the newest point first) with a dense table of
///   where each cell of the points' bounding cell range starts (rebuilt in O(points + cells)
///   by a counting sort; only when that range has more cells than the table, allocated for
///   4 × capacity + 1024 cells, do queries walk the hash chains instead).
/// - **Query** ([`for_each_within`](TouchMemory::for_each_within)): visits the cells that
///   cover the disk's bounding box — one contiguous run of the sorted copy per column — and
///   tests each of their points: O(1) on average for r ≲ cell; when the box covers more cells
///   than there are points it scans the points instead. Exact: a point is reported iff
///   ‖q − p‖ ≤ r, each once, in a fixed order (the cells column by column, x then y; in a
///   cell the newest point first; in insertion order for the scan) that depends only on the
///   stored points and the query, not on whether the table or the hash chains served it.
/// - **Thinning** ([`insert`](TouchMemory::insert)): a point closer than the spacing to a
///   stored one is not stored.
/// - **When full** (an insert that passes the thinning finds `capacity` points): the spacing
///   is doubled and the memory re-thinned in place — the points are revisited in insertion
///   order and each is kept iff no kept point is closer than the new spacing — repeatedly
///   until there is room; then the new point is stored if it passes the new spacing. Old and
///   new points are treated alike; the memory keeps covering everything touched, coarser.
///
/// ```
/// use forcenav_control::arm_control::TouchMemory;
/// use forcenav_control::math::vec2;
/// let mut m = TouchMemory::new(0.005, 100, 0.05);
/// assert!(m.insert(vec2(0.5, 0.3)));
/// assert!(!m.insert(vec2(0.502, 0.3))); // thinned
/// assert!(m.insert(vec2(0.51, 0.3)));
/// let mut n = 0;
/// m.for_each_within(vec2(0.5, 0.3), 0.02, |_| n += 1);
/// assert_eq!(n, 2);
/// ```
pub struct TouchMemory {
    spacing: f64,
    initial_spacing: f64,
    capacity: usize,
    cell: f64,
    inv_cell: f64,
    mask: usize,
    points: Vec<Vec2>,
    /// Each point's grid cell.
    cells: Vec<(i64, i64)>,
    next: Vec<u32>,
    heads: Vec<u32>,
    /// The points sorted by cell (see the type's doc): `sorted[..len]`.
    sorted: Vec<Vec2>,
    /// Dense cell table: the points of cell (ix, iy) are `sorted[start[c]..start[c + 1]]`,
    /// c = (ix − x0)·ny + (iy − y0); allocated once with `table_cells + 1` entries.
    start: Vec<u32>,
    /// The table's cell range (x0, y0, nx, ny) when it describes the points; `None` when the
    /// points' cell range is larger than the table (queries then walk the hash chains).
    dense: Option<(i64, i64, usize, usize)>,
}

impl Clone for TouchMemory {
    fn clone(&self) -> Self {
        let mut points = Vec::with_capacity(self.capacity);
        points.extend_from_slice(&self.points);
        TouchMemory {
            spacing: self.spacing,
            initial_spacing: self.initial_spacing,
            capacity: self.capacity,
            cell: self.cell,
            inv_cell: self.inv_cell,
            mask: self.mask,
            points,
            cells: self.cells.clone(),
            next: self.next.clone(),
            heads: self.heads.clone(),
            sorted: self.sorted.clone(),
            start: self.start.clone(),
            dense: self.dense,
        }
    }
}

impl fmt::Debug for TouchMemory {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("TouchMemory")
            .field("len", &self.points.len())
            .field("capacity", &self.capacity)
            .field("spacing", &self.spacing)
            .field("cell", &self.cell)
            .finish_non_exhaustive()
    }
}

impl TouchMemory {
    /// An empty memory thinned to `spacing` (m), holding at most `capacity` points, over a
    /// grid of square cells of side `cell` (m; best about the usual query radius).
    ///
    /// # Panics
    /// If `spacing` or `cell` is not positive and finite, or `capacity` ≥ 2³¹.
    pub fn new(spacing: f64, capacity: usize, cell: f64) -> Self {
        assert!(
            spacing.is_finite() && spacing > 0.0,
            "the touched-point spacing must be positive and finite, not {spacing}"
        );
        assert!(
            cell.is_finite() && cell > 0.0,
            "the grid cell must be positive and finite, not {cell}"
        );
        assert!(capacity < (1 << 31), "capacity {capacity} too large");
        let buckets = (2 * capacity).max(8).next_power_of_two();
        let table_cells = 4 * capacity + 1024;
        TouchMemory {
            spacing,
            initial_spacing: spacing,
            capacity,
            cell,
            inv_cell: 1.0 / cell,
            mask: buckets - 1,
            points: Vec::with_capacity(capacity),
            cells: vec![(0, 0); capacity],
            next: vec![EMPTY; capacity],
            heads: vec![EMPTY; buckets],
            sorted: vec![Vec2::zeros(); capacity],
            start: vec![0; table_cells + 1],
            dense: None,
        }
    }

    /// Stores `p` unless a stored point is closer than the spacing (or `p` is not finite, or
    /// the capacity is 0). When the memory is full, doubles the spacing and re-thins first
    /// (see the type's doc). Returns whether `p` was stored. Allocates nothing.
    pub fn insert(&mut self, p: Vec2) -> bool {
        if !is_finite(p) || self.capacity == 0 || self.any_closer(p, self.spacing) {
            return false;
        }
        while self.points.len() >= self.capacity {
            self.spacing *= 2.0;
            self.rethin();
            if self.any_closer(p, self.spacing) {
                return false;
            }
        }
        let k = self.points.len();
        self.points.push(p); // within the capacity reserved by `new`: no allocation
        self.link(k);
        self.index();
        true
    }

    /// Number of stored points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// True when no point is stored.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The current thinning distance (m): the initial one × 2^(number of re-thinnings).
    pub fn spacing(&self) -> f64 {
        self.spacing
    }

    /// The fixed capacity.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// The grid's cell size (m).
    pub fn cell(&self) -> f64 {
        self.cell
    }

    /// Calls `f` once for every stored point q with ‖q − p‖ ≤ r (none if p or r is not
    /// finite-comparable). O(1) on average for r ≲ cell; allocates nothing.
    pub fn for_each_within(&self, p: Vec2, r: f64, mut f: impl FnMut(Vec2)) {
        let r2 = r * r;
        self.visit(p, r, |q| {
            if (q - p).norm_squared() <= r2 {
                f(q);
            }
            true
        });
    }

    /// The stored points, in insertion order (re-thinning keeps the order of the kept ones).
    pub fn points(&self) -> &[Vec2] {
        &self.points
    }

    /// Forgets every point and restores the initial spacing (allocates nothing).
    pub fn clear(&mut self) {
        self.points.clear();
        self.heads.fill(EMPTY);
        self.dense = None;
        self.spacing = self.initial_spacing;
    }

    #[inline]
    fn cell_of(&self, v: f64) -> i64 {
        (v * self.inv_cell).floor() as i64
    }

    #[inline]
    fn bucket(&self, ix: i64, iy: i64) -> usize {
        let mut h = (ix as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
            ^ (iy as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
        h ^= h >> 29;
        h = h.wrapping_mul(0xBF58_476D_1CE4_E5B9);
        h ^= h >> 32;
        (h as usize) & self.mask
    }

    fn link(&mut self, k: usize) {
        let p = self.points[k];
        let c = (self.cell_of(p.x), self.cell_of(p.y));
        let b = self.bucket(c.0, c.1);
        self.cells[k] = c;
        self.next[k] = self.heads[b];
        self.heads[b] = k as u32;
    }

    /// True when a stored point is strictly closer than `r` to `p`.
    fn any_closer(&self, p: Vec2, r: f64) -> bool {
        let r2 = r * r;
        let mut found = false;
        self.visit(p, r, |q| {
            found = (q - p).norm_squared() < r2;
            !found
        });
        found
    }

    /// Calls `f` on every candidate within the bounding box of the disk (p, r), each once,
    /// until `f` returns false.
    fn visit(&self, p: Vec2, r: f64, mut f: impl FnMut(Vec2) -> bool) {
        if self.points.is_empty() || !is_finite(p) || r.is_nan() || r < 0.0 {
            return;
        }
        let scan = |f: &mut dyn FnMut(Vec2) -> bool| {
            for &q in &self.points {
                if !f(q) {
                    return;
                }
            }
        };
        if !r.is_finite() {
            scan(&mut f);
            return;
        }
        // Pad the box so that rounding in p ± r can never drop a point on the circle.
        let pad = 1e-9 * (1.0 + p.x.abs().max(p.y.abs()) + r);
        let (x0, x1) = (self.cell_of(p.x - r - pad), self.cell_of(p.x + r + pad));
        let (y0, y1) = (self.cell_of(p.y - r - pad), self.cell_of(p.y + r + pad));
        let nx = (x1.saturating_sub(x0) as u64).saturating_add(1);
        let ny = (y1.saturating_sub(y0) as u64).saturating_add(1);
        if nx.saturating_mul(ny) > self.points.len() as u64 {
            scan(&mut f);
            return;
        }
        if let Some((cx, cy, tnx, tny)) = self.dense {
            // The same cells in the same order as the chains below, each column's cells
            // y0..=y1 one contiguous run of the sorted copy.
            let (xa, xb) = (x0.max(cx), x1.min(cx + tnx as i64 - 1));
            let (ya, yb) = (y0.max(cy), y1.min(cy + tny as i64 - 1));
            if xa > xb || ya > yb {
                return;
            }
            let (ra, rb) = ((ya - cy) as usize, (yb - cy) as usize + 1);
            for ix in xa..=xb {
                let col = (ix - cx) as usize * tny;
                let (s, e) = (self.start[col + ra] as usize, self.start[col + rb] as usize);
                for &q in &self.sorted[s..e] {
                    if !f(q) {
                        return;
                    }
                }
            }
            return;
        }
        self.visit_chains(x0, x1, y0, y1, f);
    }

    /// The hash-chain walk of [`Self::visit`] over the cells x0..=x1 × y0..=y1.
    fn visit_chains(&self, x0: i64, x1: i64, y0: i64, y1: i64, mut f: impl FnMut(Vec2) -> bool) {
        for ix in x0..=x1 {
            for iy in y0..=y1 {
                let mut k = self.heads[self.bucket(ix, iy)];
                while k != EMPTY {
                    let i = k as usize;
                    // Other cells may share the bucket: report each point from its own cell.
                    if self.cells[i] == (ix, iy) && !f(self.points[i]) {
                        return;
                    }
                    k = self.next[i];
                }
            }
        }
    }

    /// Rebuilds the cell-sorted copy and its dense table (see the type's doc), or marks it
    /// absent when the points' cell range has more cells than the table.
    fn index(&mut self) {
        self.dense = None;
        let len = self.points.len();
        if len == 0 {
            return;
        }
        let (mut x0, mut x1, mut y0, mut y1) = (i64::MAX, i64::MIN, i64::MAX, i64::MIN);
        for &(ix, iy) in &self.cells[..len] {
            (x0, x1, y0, y1) = (x0.min(ix), x1.max(ix), y0.min(iy), y1.max(iy));
        }
        let (nx, ny) = ((x1 - x0) as u64 + 1, (y1 - y0) as u64 + 1);
        let table = self.start.len() as u64 - 1;
        if nx > table || ny > table || nx * ny > table {
            return;
        }
        let (nx, ny) = (nx as usize, ny as usize);
        let cells = nx * ny;
        let cell = |c: (i64, i64)| (c.0 - x0) as usize * ny + (c.1 - y0) as usize;
        // Counting sort: counts, inclusive prefix sums (each cell's end), then the points in
        // insertion order placed from each cell's end backwards (newest first in a cell).
        self.start[..=cells].fill(0);
        for &c in &self.cells[..len] {
            self.start[cell(c)] += 1;
        }
        for c in 1..cells {
            self.start[c] += self.start[c - 1];
        }
        for k in 0..len {
            let c = cell(self.cells[k]);
            self.start[c] -= 1;
            self.sorted[self.start[c] as usize] = self.points[k];
        }
        self.start[cells] = len as u32;
        self.dense = Some((x0, y0, nx, ny));
    }

    /// Re-thins in place at the current spacing, keeping the insertion order.
    fn rethin(&mut self) {
        // Queries during the re-thinning see the kept points through the chains.
        self.dense = None;
        self.heads.fill(EMPTY);
        let len = self.points.len();
        let mut kept = 0;
        for k in 0..len {
            let p = self.points[k];
            // The grid holds exactly the kept points 0..kept.
            if !self.any_closer(p, self.spacing) {
                self.points[kept] = p;
                self.link(kept);
                kept += 1;
            }
        }
        self.points.truncate(kept);
        self.index();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::vec2;
    use proptest::prelude::*;

    fn brute_within(pts: &[Vec2], p: Vec2, r: f64) -> Vec<(u64, u64)> {
        let mut v: Vec<_> = pts
            .iter()
            .filter(|q| (*q - p).norm_squared() <= r * r)
            .map(|q| (q.x.to_bits(), q.y.to_bits()))
            .collect();
        v.sort_unstable();
        v
    }

    fn queried(m: &TouchMemory, p: Vec2, r: f64) -> Vec<(u64, u64)> {
        let mut v = Vec::new();
        m.for_each_within(p, r, |q| v.push((q.x.to_bits(), q.y.to_bits())));
        v.sort_unstable();
        v
    }

    fn min_pair_distance(pts: &[Vec2]) -> f64 {
        let mut d = f64::INFINITY;
        for i in 0..pts.len() {
            for j in 0..i {
                d = d.min((pts[i] - pts[j]).norm());
            }
        }
        d
    }

    proptest! {
        #[test]
        fn thinning_and_queries_match_brute_force(
            raw in prop::collection::vec((-0.2f64..0.2, -0.2f64..0.2), 1..300),
            spacing in 0.001f64..0.03,
            cell in 0.005f64..0.1,
            queries in prop::collection::vec((-0.25f64..0.25, -0.25f64..0.25, 0.0f64..0.3), 1..20),
        ) {
            let mut m = TouchMemory::new(spacing, 1000, cell);
            for &(x, y) in &raw {
                let p = vec2(x, y);
                let near = m.points().iter().any(|q| (q - p).norm() < spacing);
                prop_assert_eq!(m.insert(p), !near);
            }
            prop_assert_eq!(m.spacing(), spacing);
            prop_assert!(min_pair_distance(m.points()) >= spacing);
            for &(x, y, r) in &queries {
                let p = vec2(x, y);
                prop_assert_eq!(queried(&m, p, r), brute_within(m.points(), p, r));
            }
            // Points on the query circle itself are reported.
            for q in m.points().to_vec() {
                let p = q + vec2(0.01, 0.0);
                prop_assert_eq!(queried(&m, p, 0.01), brute_within(m.points(), p, 0.01));
            }
        }

        #[test]
        fn a_full_memory_doubles_its_spacing_and_keeps_working(
            raw in prop::collection::vec((-0.3f64..0.3, -0.3f64..0.3), 50..400),
            capacity in 1usize..40,
        ) {
            let mut m = TouchMemory::new(0.002, capacity, 0.02);
            for &(x, y) in &raw {
                let p = vec2(x, y);
                let stored = m.insert(p);
                prop_assert!(m.len() <= capacity);
                if stored {
                    prop_assert_eq!(*m.points().last().unwrap(), p);
                }
                prop_assert!(min_pair_distance(m.points()) >= m.spacing());
            }
            let doublings = (m.spacing() / 0.002).log2();
            prop_assert!((doublings - doublings.round()).abs() < 1e-9);
            for &(x, y) in raw.iter().take(10) {
                let p = vec2(x, y);
                prop_assert_eq!(queried(&m, p, 0.05), brute_within(m.points(), p, 0.05));
            }
            m.clear();
            prop_assert!(m.is_empty());
            prop_assert_eq!(m.spacing(), 0.002);
        }
    }

    /// The points a query reports, in the order it reports them.
    fn in_order(m: &TouchMemory, p: Vec2, r: f64) -> Vec<(u64, u64)> {
        let mut v = Vec::new();
        m.for_each_within(p, r, |q| v.push((q.x.to_bits(), q.y.to_bits())));
        v
    }

    proptest! {
        #[test]
        fn the_sorted_table_reports_what_the_chains_report_in_the_same_order(
            raw in prop::collection::vec((-0.3f64..0.3, -0.3f64..0.3), 1..400),
            spacing in 0.001f64..0.02,
            cell in 0.002f64..0.05,
            capacity in 5usize..300,
            queries in prop::collection::vec((-0.35f64..0.35, -0.35f64..0.35, 0.0f64..0.1), 1..30),
        ) {
            // The order matters: the null-space term multiplies the factors in it, so a
            // different order would change β's last bits. The chains are the reference.
            let mut m = TouchMemory::new(spacing, capacity, cell);
            for &(x, y) in &raw {
                m.insert(vec2(x, y));
                let mut chains = m.clone();
                chains.dense = None;
                for &(qx, qy, r) in queries.iter().take(3) {
                    let p = vec2(qx, qy);
                    prop_assert_eq!(in_order(&m, p, r), in_order(&chains, p, r));
                }
            }
            let mut chains = m.clone();
            chains.dense = None;
            for &(x, y, r) in &queries {
                let p = vec2(x, y);
                prop_assert_eq!(in_order(&m, p, r), in_order(&chains, p, r));
                prop_assert_eq!(queried(&m, p, r), brute_within(m.points(), p, r));
            }
        }
    }

    #[test]
    fn a_grid_of_ten_thousand_points_is_served_by_the_table() {
        // The arm-controller benchmark's layout (BENCHMARKS.md, the `touch_capacity = 10000` row):
        // 10⁴ points on a 1 cm grid, fig12's cell (1 cm).
        let mut m = TouchMemory::new(0.005, 10_000, 0.01);
        for i in 0..100 {
            for j in 0..100 {
                assert!(m.insert(vec2(-0.5 + 0.01 * i as f64, 0.01 * j as f64)));
            }
        }
        assert_eq!(m.len(), 10_000);
        assert!(m.dense.is_some());
        let mut chains = m.clone();
        chains.dense = None;
        for k in 0..500 {
            let p = vec2(-0.55 + 0.0023 * k as f64, 1.05 - 0.0021 * k as f64);
            assert_eq!(in_order(&m, p, 0.02), in_order(&chains, p, 0.02));
            assert_eq!(queried(&m, p, 0.02), brute_within(m.points(), p, 0.02));
        }
        // Points spread wider than the table holds: the chains serve the queries.
        let mut wide = TouchMemory::new(0.005, 10, 0.01);
        assert!(wide.insert(vec2(0.0, 0.0)));
        assert!(wide.insert(vec2(100.0, 100.0)));
        assert!(wide.dense.is_none());
        assert_eq!(in_order(&wide, vec2(100.0, 100.01), 0.02).len(), 1);
    }

    #[test]
    fn full_memory_rethins_in_place() {
        // 10 points 1 cm apart on a line, capacity 10, spacing 9 mm: the 11th triggers
        // spacing 18 mm, keeping every other point (0, 2, 4, 6, 8 cm), then stores it.
        let mut m = TouchMemory::new(0.009, 10, 0.05);
        let base = m.points().as_ptr();
        for k in 0..10 {
            assert!(m.insert(vec2(0.01 * k as f64 + 1e-4, 0.0)));
        }
        assert_eq!(m.len(), 10);
        assert!(m.insert(vec2(0.5, 0.0)));
        assert_eq!(m.spacing(), 0.018);
        assert_eq!(m.len(), 6);
        let xs: Vec<f64> = m.points().iter().map(|p| p.x).collect();
        let want = [0.0001, 0.0201, 0.0401, 0.0601, 0.0801, 0.5];
        for (a, b) in xs.iter().zip(want) {
            assert!((a - b).abs() < 1e-12, "{xs:?}");
        }
        // Rejected under the new spacing.
        assert!(!m.insert(vec2(0.515, 0.0)));
        assert!(m.insert(vec2(0.53, 0.0)));
        assert_eq!(m.points().as_ptr(), base, "the buffer was reallocated");
        let clone = m.clone();
        assert_eq!(clone.points(), m.points());
        assert_eq!(clone.capacity(), 10);
        // Zero capacity never stores; non-finite points are refused.
        let mut z = TouchMemory::new(0.01, 0, 0.05);
        assert!(!z.insert(vec2(0.0, 0.0)));
        assert!(!m.insert(vec2(f64::NAN, 0.0)));
        let mut n = 0;
        m.for_each_within(vec2(0.0, 0.0), f64::INFINITY, |_| n += 1);
        assert_eq!(n, m.len());
        m.for_each_within(vec2(0.0, 0.0), f64::NAN, |_| n += 1);
        assert_eq!(n, m.len());
    }
}
