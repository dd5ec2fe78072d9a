//! The broad phase of the contact queries: a uniform grid over the obstacles' bounding boxes,
//! in the plane (cells, the default `D = 2`) or in space (voxels, `D = 3`).
//!
//! What it is for: with many obstacles, the point robot's contact query
//! ([`World::contact`](super::contact::World::contact)) and the arm's link–obstacle search
//! ([`ArmPlant::contact`](super::arm_plant::ArmPlant::contact)) would test every obstacle's
//! bounding box at every RK4 stage. [`BroadPhase`] is built once, with the world (immutable,
//! `Sync`, shared by every run and thread of a model): the union of the boxes is cut into
//! about two cells per obstacle and each cell lists, in increasing index, the obstacles whose
//! box meets it. A query visits only the cells under a point or a box. The grid is generic over
//! the dimension `D` of its boxes ([`SVector<f64, D>`](forcenav_control::math::SVector)
//! corners): the planar world's boxes ([`Shape::aabb`](super::shapes::Shape::aabb)) use the
//! default `D = 2`, the 3-D obstacles' boxes
//! ([`Shape3::aabb`](forcenav_control::geometry::Shape3::aabb)) `D = 3`, with the same rules
//! along every axis (for `D = 2` the grid is, bit for bit, the planar grid it generalises).
//!
//! The lists are *candidates*: the callers still apply their exact bounding-box test, and visit
//! the candidates in increasing obstacle index, so the forces they sum (and the order they sum
//! them in) are those of the plain loop over every obstacle, bit for bit.
//!
//! What it is not: no narrow phase (the shapes' point queries, [`super::shapes`]), no
//! incremental updates (the obstacles do not move), and not used below
//! [`MIN_OBSTACLES`] obstacles, where the plain loop is faster.

use forcenav_control::math::SVector;

/// A uniform grid over obstacle bounding boxes with corners in `D` dimensions (see the module
/// doc; `D = 2` by default, the planar world's). Built by [`BroadPhase::new`], immutable
/// afterwards.
#[derive(Clone, Debug)]
pub struct BroadPhase<const D: usize = 2> {
    origin: SVector<f64, D>,
    inv_cell: SVector<f64, D>,
    /// Number of cells along each axis.
    n: [usize; D],
    /// Cell c's candidates are `items[start[c]..start[c + 1]]`, cells row-major (x fastest,
    /// then y, then z).
    start: Vec<u32>,
    items: Vec<u32>,
}

/// The `D`-th root of `v`, by `sqrt` and `cbrt` for 2 and 3 (so the planar grid's cell side
/// is the square root it always was).
#[inline]
fn root<const D: usize>(v: f64) -> f64 {
    match D {
        1 => v,
        2 => v.sqrt(),
        3 => v.cbrt(),
        _ => v.powf(1.0 / D as f64),
    }
}

/// Fewer obstacles than this get no broad phase ([`BroadPhase::new`] returns `None`), in any
/// dimension: below it the plain loop over every obstacle is faster.
pub const MIN_OBSTACLES: usize = 8;

impl<const D: usize> BroadPhase<D> {
    /// Largest number of cells along an axis.
    const MAX_CELLS_PER_AXIS: usize = 1024;

    /// Largest number of voxels per usable box in grids of `D >= 3` (eight times the target
    /// of two). Without it a flat 3-D world (no extent along one axis, where the cell side is
    /// computed from an extent of 1e-12) would get 1024 voxels along each of its two long axes.
    /// Planar grids have no such bound, so that they stay the grids they always were.
    const MAX_CELLS_PER_BOX: usize = 16;

    /// The grid for obstacles with bounding boxes `aabbs` (`(min, max)`, as
    /// [`Shape::aabb`](super::shapes::Shape::aabb) gives them in the plane), or `None` for
    /// fewer than [`MIN_OBSTACLES`] obstacles, when no box is finite and non-empty, or
    /// when more than 2³² − 1 entries would be needed. Boxes that are empty or not finite are
    /// listed nowhere (a shape's box is not finite only when the shape is empty, like an empty
    /// union's `(+∞, −∞)`, or its parameters are not finite).
    pub fn new(aabbs: &[(SVector<f64, D>, SVector<f64, D>)]) -> Option<BroadPhase<D>> {
        const { assert!(D >= 1, "a grid needs at least one axis") };
        if aabbs.len() < MIN_OBSTACLES || aabbs.len() > u32::MAX as usize {
            return None;
        }
        let usable = |(lo, hi): &(SVector<f64, D>, SVector<f64, D>)| {
            (0..D).all(|i| lo[i].is_finite() && hi[i].is_finite() && lo[i] <= hi[i])
        };
        let mut lo = SVector::<f64, D>::repeat(f64::INFINITY);
        let mut hi = SVector::<f64, D>::repeat(f64::NEG_INFINITY);
        let mut count = 0usize;
        for b in aabbs.iter().filter(|b| usable(b)) {
            lo = lo.inf(&b.0);
            hi = hi.sup(&b.1);
            count += 1;
        }
        if count == 0 {
            return None;
        }
        let ext = hi - lo;
        let n = Self::cell_counts(&ext, count);
        let inv = |e: f64, n: usize| if e > 0.0 { n as f64 / e } else { 0.0 };
        let cells: usize = n.iter().product();
        let mut grid = BroadPhase {
            origin: lo,
            inv_cell: SVector::from_fn(|i, _| inv(ext[i], n[i])),
            n,
            start: vec![0; cells + 1],
            items: Vec::new(),
        };
        // Counting sort: count per cell, prefix sums, then fill in increasing obstacle index.
        let mut total = 0usize;
        for b in aabbs.iter().filter(|b| usable(b)) {
            let (c0, c1) = grid.cell_range(b.0, b.1);
            let start = &mut grid.start;
            Self::for_each_run(&n, &c0, &c1, |r0, r1| {
                for c in r0..=r1 {
                    start[c + 1] += 1;
                }
            });
            let size = (0..D).fold(1usize, |s, i| s.saturating_mul(c1[i] - c0[i] + 1));
            total = total.saturating_add(size);
        }
        if total > u32::MAX as usize {
            return None;
        }
        for c in 0..cells {
            grid.start[c + 1] += grid.start[c];
        }
        let mut fill: Vec<u32> = grid.start[..cells].to_vec();
        let mut items = vec![0; total];
        for (i, b) in aabbs.iter().enumerate().filter(|(_, b)| usable(b)) {
            let (c0, c1) = grid.cell_range(b.0, b.1);
            Self::for_each_run(&n, &c0, &c1, |r0, r1| {
                for c in r0..=r1 {
                    items[fill[c] as usize] = i as u32;
                    fill[c] += 1;
                }
            });
        }
        grid.items = items;
        Some(grid)
    }

    /// Cells per axis for the union box of extents `ext` holding `count` usable boxes: about
    /// two cells per obstacle, cubic cells where the extent allows, at most
    /// [`Self::MAX_CELLS_PER_AXIS`] along an axis and, for `D >= 3`,
    /// [`Self::MAX_CELLS_PER_BOX`]` · count` in all (the cell side grows until they fit).
    fn cell_counts(ext: &SVector<f64, D>, count: usize) -> [usize; D] {
        let max_cells = if D <= 2 {
            usize::MAX
        } else {
            Self::MAX_CELLS_PER_BOX.saturating_mul(count)
        };
        let target = (2 * count) as f64;
        let volume = ext.iter().fold(1.0, |v, e| v * e.max(1e-12));
        let mut side = root::<D>(volume / target);
        loop {
            let n: [usize; D] = std::array::from_fn(|i| {
                ((ext[i] / side).ceil() as usize).clamp(1, Self::MAX_CELLS_PER_AXIS)
            });
            let cells = n.iter().fold(1usize, |c, &k| c.saturating_mul(k));
            if cells <= max_cells {
                return n;
            }
            side *= root::<D>(cells as f64 / max_cells as f64).max(1.01);
        }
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

    /// Per-axis cell ranges `(first, last)`, inclusive, covering the box `lo`–`hi` (finite).
    #[inline]
    fn cell_range(&self, lo: SVector<f64, D>, hi: SVector<f64, D>) -> ([usize; D], [usize; D]) {
        let (o, inv, n) = (&self.origin, &self.inv_cell, &self.n);
        (
            std::array::from_fn(|i| Self::axis(lo[i], o[i], inv[i], n[i])),
            std::array::from_fn(|i| Self::axis(hi[i], o[i], inv[i], n[i])),
        )
    }

    /// Calls `f(first, last)` with the linear indices of each run of cells along x in the
    /// range `c0..=c1`, runs in row-major order (y, then z, increasing).
    #[inline]
    fn for_each_run(
        n: &[usize; D],
        c0: &[usize; D],
        c1: &[usize; D],
        mut f: impl FnMut(usize, usize),
    ) {
        let mut idx = *c0;
        loop {
            let row = (1..D).rev().fold(0, |r, k| r * n[k] + idx[k]) * n[0];
            f(row + c0[0], row + c1[0]);
            let mut k = 1;
            loop {
                if k >= D {
                    return;
                }
                if idx[k] < c1[k] {
                    idx[k] += 1;
                    break;
                }
                idx[k] = c0[k];
                k += 1;
            }
        }
    }

    /// The candidates of cell `c`.
    #[inline]
    fn cell(&self, c: usize) -> &[u32] {
        &self.items[self.start[c] as usize..self.start[c + 1] as usize]
    }

    /// The obstacles whose bounding box may contain `p` (finite), in increasing index: every
    /// obstacle whose box contains `p` is among them.
    #[inline]
    pub fn at_point(&self, p: SVector<f64, D>) -> &[u32] {
        let (o, inv, n) = (&self.origin, &self.inv_cell, &self.n);
        let c = (0..D)
            .rev()
            .fold(0, |c, k| c * n[k] + Self::axis(p[k], o[k], inv[k], n[k]));
        self.cell(c)
    }

    /// Calls `f` with the candidates of every cell that meets the box `lo`–`hi` (finite): every
    /// obstacle whose box meets `lo`–`hi` is among them, possibly several times (once per
    /// shared cell), in no particular order across cells.
    #[inline]
    pub fn in_box(&self, lo: SVector<f64, D>, hi: SVector<f64, D>, mut f: impl FnMut(&[u32])) {
        let (c0, c1) = self.cell_range(lo, hi);
        Self::for_each_run(&self.n, &c0, &c1, |r0, r1| {
            for c in r0..=r1 {
                f(self.cell(c));
            }
        });
    }

    /// Number of cells along each axis (x, y, …): voxels in 3-D.
    pub fn cells(&self) -> [usize; D] {
        self.n
    }
}

impl BroadPhase<2> {
    /// The module's [`MIN_OBSTACLES`], under the name the planar callers use
    /// (`BroadPhase::MIN_OBSTACLES`; an associated constant of the generic impl would leave
    /// `D` uninferred there).
    pub const MIN_OBSTACLES: usize = MIN_OBSTACLES;

    /// Number of cells along x and y (the planar [`BroadPhase::cells`]).
    pub fn dims(&self) -> (usize, usize) {
        (self.n[0], self.n[1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use forcenav_control::math::vec2;
    use forcenav_control::math::Vec2;
    use proptest::prelude::*;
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

    /// The planar grid as it was before it was made generic (commit 91d64c5): the reference
    /// the `D = 2` grid must equal field by field.
    mod planar_reference {
        use forcenav_control::math::Vec2;

        pub struct Grid {
            pub origin: Vec2,
            pub inv_cell: Vec2,
            pub nx: usize,
            pub ny: usize,
            pub start: Vec<u32>,
            pub items: Vec<u32>,
        }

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

        impl Grid {
            fn cell_range(&self, lo: Vec2, hi: Vec2) -> (usize, usize, usize, usize) {
                let (o, inv) = (self.origin, self.inv_cell);
                (
                    axis(lo.x, o.x, inv.x, self.nx),
                    axis(hi.x, o.x, inv.x, self.nx),
                    axis(lo.y, o.y, inv.y, self.ny),
                    axis(hi.y, o.y, inv.y, self.ny),
                )
            }

            pub fn new(aabbs: &[(Vec2, Vec2)]) -> Option<Grid> {
                if aabbs.len() < 8 {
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
                let ext = hi - lo;
                let target = (2 * count) as f64;
                let side = ((ext.x.max(1e-12) * ext.y.max(1e-12)) / target).sqrt();
                let cells = |e: f64| ((e / side).ceil() as usize).clamp(1, 1024);
                let (nx, ny) = (cells(ext.x), cells(ext.y));
                let inv = |e: f64, n: usize| if e > 0.0 { n as f64 / e } else { 0.0 };
                let mut grid = Grid {
                    origin: lo,
                    inv_cell: Vec2::new(inv(ext.x, nx), inv(ext.y, ny)),
                    nx,
                    ny,
                    start: vec![0; nx * ny + 1],
                    items: Vec::new(),
                };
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

            /// The cells met by `lo`–`hi` in the order the planar `in_box` visited them.
            pub fn in_box_cells(&self, lo: Vec2, hi: Vec2) -> Vec<usize> {
                let (x0, x1, y0, y1) = self.cell_range(lo, hi);
                let mut out = Vec::new();
                for iy in y0..=y1 {
                    for ix in x0..=x1 {
                        out.push(iy * self.nx + ix);
                    }
                }
                out
            }
        }
    }

    /// Planar box sets that stress the cell count: random, all on a line (one degenerate
    /// axis), all at one point, one huge box among tiny ones, thin but not degenerate.
    fn planar_box_sets() -> Vec<Vec<(Vec2, Vec2)>> {
        let mut rng = ChaCha8Rng::seed_from_u64(21);
        let mut sets = vec![
            random_boxes(&mut rng, 8),
            random_boxes(&mut rng, 100),
            random_boxes(&mut rng, 1000),
        ];
        let line = |k: usize| {
            let x = k as f64 * 0.37;
            (vec2(x, 2.0), vec2(x + 0.1, 2.0))
        };
        sets.push((0..50).map(line).collect());
        sets.push(vec![(vec2(1.0, 1.0), vec2(1.0, 1.0)); 9]);
        let mut huge = random_boxes(&mut rng, 30);
        huge.push((vec2(-50.0, -50.0), vec2(50.0, 50.0)));
        sets.push(huge);
        sets.push(
            (0..40)
                .map(|k| {
                    let x = k as f64 * 0.25;
                    (vec2(x, 0.0), vec2(x + 0.2, 1e-7 * (k % 3) as f64))
                })
                .collect(),
        );
        sets
    }

    #[test]
    fn planar_grid_is_the_pre_generic_grid_bit_for_bit() {
        let mut rng = ChaCha8Rng::seed_from_u64(22);
        for boxes in planar_box_sets() {
            let (Some(g), Some(r)) = (BroadPhase::new(&boxes), planar_reference::Grid::new(&boxes))
            else {
                panic!("no grid for {} boxes", boxes.len());
            };
            assert_eq!(g.dims(), (r.nx, r.ny));
            assert_eq!(g.cells(), [r.nx, r.ny]);
            for i in 0..2 {
                assert_eq!(g.origin[i].to_bits(), r.origin[i].to_bits());
                assert_eq!(g.inv_cell[i].to_bits(), r.inv_cell[i].to_bits());
            }
            assert_eq!(g.start, r.start);
            assert_eq!(g.items, r.items);
            // in_box visits the same cells in the same order.
            for _ in 0..200 {
                let c = vec2(rng.random_range(-2.0..12.0), rng.random_range(-2.0..3.0));
                let e = vec2(rng.random_range(0.0..0.5), rng.random_range(0.0..0.5));
                let mut got = Vec::new();
                g.in_box(c - e, c + e, |cell| got.push(cell.as_ptr()));
                let expect: Vec<_> = r
                    .in_box_cells(c - e, c + e)
                    .into_iter()
                    .map(|k| g.items[g.start[k] as usize..].as_ptr())
                    .collect();
                assert_eq!(got, expect);
            }
        }
    }

    type V3 = SVector<f64, 3>;

    fn inside3(p: V3, (lo, hi): (V3, V3)) -> bool {
        (0..3).all(|i| !(p[i] < lo[i] || p[i] > hi[i]))
    }

    /// Finite and non-empty: the boxes the grid lists (the others are listed nowhere).
    fn usable3((lo, hi): (V3, V3)) -> bool {
        (0..3).all(|i| lo[i].is_finite() && hi[i].is_finite() && lo[i] <= hi[i])
    }

    fn overlap3((alo, ahi): (V3, V3), (blo, bhi): (V3, V3)) -> bool {
        (0..3).all(|i| !(ahi[i] < blo[i] || alo[i] > bhi[i]))
    }

    /// 3-D boxes: mostly small, a few large, some flat (zero extent along an axis), some
    /// empty, infinite or NaN (listed nowhere).
    fn arb_boxes3() -> impl Strategy<Value = Vec<(V3, V3)>> {
        let coord = || -1.0..1.0f64;
        let one = (
            (coord(), coord(), coord()),
            (0.0..0.05f64, 0.0..0.05f64, 0.0..0.05f64),
            0u8..20,
        )
            .prop_map(|((x, y, z), (ex, ey, ez), kind)| {
                let c = V3::new(x, y, z);
                let e = match kind {
                    0 => V3::new(ex, ey, ez) * 20.0,
                    1 => V3::new(ex, ey, 0.0),
                    2 => return (V3::repeat(f64::INFINITY), V3::repeat(f64::NEG_INFINITY)),
                    3 => return (c, V3::new(f64::INFINITY, c.y, c.z)),
                    4 => return (c, V3::new(c.x, f64::NAN, c.z)),
                    _ => V3::new(ex, ey, ez),
                };
                (c - e, c + e)
            });
        prop::collection::vec(one, MIN_OBSTACLES..400)
    }

    fn arb_point3() -> impl Strategy<Value = V3> {
        (-1.5..1.5f64, -1.5..1.5f64, -1.5..1.5f64).prop_map(|(x, y, z)| V3::new(x, y, z))
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, ..Default::default() })]

        #[test]
        fn voxel_candidates_hold_every_box_containing_the_point(
            boxes in arb_boxes3(),
            points in prop::collection::vec(arb_point3(), 64),
            corner in 0usize..8,
        ) {
            let Some(g) = BroadPhase::new(&boxes) else {
                // Only when no box is usable.
                prop_assert!(boxes.iter().all(|b| !usable3(*b)));
                return Ok(());
            };
            let usable = boxes.iter().filter(|b| usable3(**b)).count();
            let cells: usize = g.cells().iter().product();
            prop_assert!(cells <= BroadPhase::<3>::MAX_CELLS_PER_BOX * usable);
            // Random points, and a corner of every box (on the boundary of its cells).
            let corners = boxes.iter().filter(|b| usable3(**b)).map(|(lo, hi)| {
                V3::from_fn(|i, _| if corner >> i & 1 == 0 { lo[i] } else { hi[i] })
            });
            for p in points.iter().copied().chain(corners) {
                let cand = g.at_point(p);
                prop_assert!(cand.windows(2).all(|w| w[0] < w[1]), "not increasing");
                let hit = |i: u32| usable3(boxes[i as usize]) && inside3(p, boxes[i as usize]);
                let expect: Vec<u32> = (0..boxes.len() as u32).filter(|&i| hit(i)).collect();
                let got: Vec<u32> = cand.iter().copied().filter(|&i| hit(i)).collect();
                prop_assert_eq!(got, expect, "at {:?}", p);
                // Unusable boxes are listed nowhere.
                prop_assert!(cand.iter().all(|&i| usable3(boxes[i as usize])));
            }
        }

        #[test]
        fn voxel_box_candidates_hold_every_overlapping_box(
            boxes in arb_boxes3(),
            queries in prop::collection::vec((arb_point3(), arb_point3()), 32),
        ) {
            let Some(g) = BroadPhase::new(&boxes) else {
                return Ok(());
            };
            for (c, e) in queries {
                let e = e.abs() * 0.2;
                let q = (c - e, c + e);
                let mut seen = vec![false; boxes.len()];
                g.in_box(q.0, q.1, |cand| {
                    for &i in cand {
                        seen[i as usize] = true;
                    }
                });
                for (i, b) in boxes.iter().enumerate() {
                    prop_assert!(!usable3(*b) || !overlap3(q, *b) || seen[i], "box {} missed", i);
                }
            }
        }
    }

    #[test]
    fn flat_3d_world_is_coarsened_to_the_cell_bound() {
        // 1000 boxes in the plane z = 0 (no extent along z): without the bound per box both
        // long axes would get 1024 voxels.
        let mut rng = ChaCha8Rng::seed_from_u64(23);
        let boxes: Vec<(V3, V3)> = (0..1000)
            .map(|_| {
                let c = V3::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    0.0,
                );
                let e = V3::new(
                    rng.random_range(0.0..0.03),
                    rng.random_range(0.0..0.03),
                    0.0,
                );
                (c - e, c + e)
            })
            .collect();
        let g = BroadPhase::new(&boxes).unwrap();
        let [nx, ny, nz] = g.cells();
        assert_eq!(nz, 1);
        assert!(nx < 1024 && ny < 1024, "{nx} × {ny} × {nz}");
        assert!(nx * ny <= BroadPhase::<3>::MAX_CELLS_PER_BOX * 1000);
        assert!(nx * ny >= 8000, "{nx} × {ny}: coarsened more than needed");
        for _ in 0..5000 {
            let p = V3::new(
                rng.random_range(-1.1..1.1),
                rng.random_range(-1.1..1.1),
                0.0,
            );
            let got: Vec<u32> = g
                .at_point(p)
                .iter()
                .copied()
                .filter(|&i| inside3(p, boxes[i as usize]))
                .collect();
            let expect: Vec<u32> = (0..1000u32)
                .filter(|&i| inside3(p, boxes[i as usize]))
                .collect();
            assert_eq!(got, expect);
        }
        // A cube of well-spread boxes gets about two voxels per box.
        let cube: Vec<(V3, V3)> = (0..1000)
            .map(|_| {
                let c = V3::from_fn(|_, _| rng.random_range(-1.0..1.0));
                (c - V3::repeat(0.01), c + V3::repeat(0.01))
            })
            .collect();
        let cells: usize = BroadPhase::new(&cube).unwrap().cells().iter().product();
        assert!((1000..=4000).contains(&cells), "{cells}");
    }
}
