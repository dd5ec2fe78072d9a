//! Reachability in space: a flood fill on a voxel grid, as the planar generator's on its grid.
//!
//! The grid covers the obstacles' bounding boxes, the start and the goal, grown by a margin;
//! everything outside it is free (the obstacles are inside), so every free voxel on the grid's
//! boundary is connected to every other through the outside. A voxel is free at clearance t
//! when the signed distance at its centre is ≥ t (optimistic) or ≥ t + h√3/2 (pessimistic:
//! then the whole voxel is at least t away); a world is used only when both tests agree on
//! whether the goal's voxel is reached from the start's, so that no verdict hangs on the grid.
//!
//! What it is not: a path planner (no path is returned), or the planar grid
//! ([`super::super::reach`]).

use std::collections::VecDeque;

use forcenav_control::math::Vec3;
use forcenav_sim::world::shapes::Shape3;

/// Voxel edge (m): 5 mm, so that the narrowest designed passage (2 cm) spans four voxels.
pub const VOXEL: f64 = 5e-3;

/// Margin of the grid round the obstacles' bounding boxes, start and goal (m).
const MARGIN: f64 = 0.03;

/// Whether `goal` is reachable from `start` among `obstacles` at clearance `t` (m), by both
/// the optimistic and the pessimistic voxel test: `Some(answer)` when they agree, `None` when
/// the answer depends on the grid (the world is then redrawn).
pub fn connected(obstacles: &[Shape3], start: Vec3, goal: Vec3, t: f64) -> Option<bool> {
    let grid = Grid::new(obstacles, start, goal);
    let sd = grid.distances(obstacles);
    let half_diag = VOXEL * 3f64.sqrt() / 2.0;
    let optimistic = grid.flood(&sd, t, start, goal);
    let pessimistic = grid.flood(&sd, t + half_diag, start, goal);
    (optimistic == pessimistic).then_some(optimistic)
}

struct Grid {
    lo: Vec3,
    n: [usize; 3],
}

impl Grid {
    fn new(obstacles: &[Shape3], start: Vec3, goal: Vec3) -> Grid {
        let mut lo = start.inf(&goal);
        let mut hi = start.sup(&goal);
        for o in obstacles {
            let (a, b) = o.aabb();
            lo = lo.inf(&a);
            hi = hi.sup(&b);
        }
        let m = Vec3::repeat(MARGIN);
        let (lo, hi) = (lo - m, hi + m);
        let n = [0, 1, 2].map(|k| ((hi[k] - lo[k]) / VOXEL).ceil().max(1.0) as usize);
        Grid { lo, n }
    }

    fn index(&self, i: usize, j: usize, k: usize) -> usize {
        (k * self.n[1] + j) * self.n[0] + i
    }

    fn center(&self, i: usize, j: usize, k: usize) -> Vec3 {
        self.lo + Vec3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * VOXEL
    }

    fn voxel_of(&self, p: Vec3) -> [usize; 3] {
        [0, 1, 2]
            .map(|k| (((p[k] - self.lo[k]) / VOXEL).floor().max(0.0) as usize).min(self.n[k] - 1))
    }

    /// The smallest signed distance to the obstacles at each voxel centre (∞ far from all).
    fn distances(&self, obstacles: &[Shape3]) -> Vec<f64> {
        let boxes: Vec<(Vec3, Vec3)> = obstacles.iter().map(|o| o.aabb()).collect();
        let reach = Vec3::repeat(0.05);
        let mut sd = vec![f64::INFINITY; self.n[0] * self.n[1] * self.n[2]];
        for k in 0..self.n[2] {
            for j in 0..self.n[1] {
                for i in 0..self.n[0] {
                    let c = self.center(i, j, k);
                    let mut d = f64::INFINITY;
                    for (o, (a, b)) in obstacles.iter().zip(&boxes) {
                        let (a, b) = (a - reach, b + reach);
                        if (0..3).all(|q| c[q] >= a[q] && c[q] <= b[q]) {
                            d = d.min(o.signed_distance(c));
                        }
                    }
                    sd[self.index(i, j, k)] = d;
                }
            }
        }
        sd
    }

    /// Whether the goal's voxel is reached from the start's through voxels with sd ≥ `t`, the
    /// free voxels of the grid's boundary all connected through the free outside.
    fn flood(&self, sd: &[f64], t: f64, start: Vec3, goal: Vec3) -> bool {
        let n = self.n;
        let free = |idx: usize| sd[idx] >= t;
        let [si, sj, sk] = self.voxel_of(start);
        let [gi, gj, gk] = self.voxel_of(goal);
        let (s, g) = (self.index(si, sj, sk), self.index(gi, gj, gk));
        if !free(s) || !free(g) {
            return false;
        }
        let mut seen = vec![false; sd.len()];
        let mut queue = VecDeque::new();
        seen[s] = true;
        queue.push_back([si, sj, sk]);
        let mut outside_reached = false;
        let on_boundary = |[i, j, k]: [usize; 3]| {
            i == 0 || j == 0 || k == 0 || i + 1 == n[0] || j + 1 == n[1] || k + 1 == n[2]
        };
        loop {
            while let Some(v) = queue.pop_front() {
                if self.index(v[0], v[1], v[2]) == g {
                    return true;
                }
                if on_boundary(v) {
                    outside_reached = true;
                }
                for (axis, step) in [(0, -1i64), (0, 1), (1, -1), (1, 1), (2, -1), (2, 1)] {
                    let w = v[axis] as i64 + step;
                    if w < 0 || w as usize >= n[axis] {
                        continue;
                    }
                    let mut u = v;
                    u[axis] = w as usize;
                    let idx = self.index(u[0], u[1], u[2]);
                    if !seen[idx] && free(idx) {
                        seen[idx] = true;
                        queue.push_back(u);
                    }
                }
            }
            if !outside_reached {
                return false;
            }
            // Through the outside: every free boundary voxel not seen yet joins the fill, once.
            outside_reached = false;
            let mut grew = false;
            for k in 0..n[2] {
                for j in 0..n[1] {
                    for i in 0..n[0] {
                        let v = [i, j, k];
                        let idx = self.index(i, j, k);
                        if on_boundary(v) && !seen[idx] && free(idx) {
                            seen[idx] = true;
                            queue.push_back(v);
                            grew = true;
                        }
                    }
                }
            }
            if !grew {
                return false;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use forcenav_control::math::vec3;

    fn wall(x: f64) -> Shape3 {
        Shape3::rounded_box(vec3(x, 0.0, 0.0), vec3(0.005, 0.2, 0.2), Vec3::zeros(), 0.0)
    }

    #[test]
    fn a_finite_wall_is_gone_round_and_a_closed_box_is_not_left() {
        let (s, g) = (vec3(-0.2, 0.0, 0.0), vec3(0.2, 0.0, 0.0));
        assert_eq!(connected(&[wall(0.0)], s, g, 1e-3), Some(true));
        // A closed box round the goal: six walls.
        let h = 0.08;
        let plate = |c: Vec3, e: Vec3| Shape3::rounded_box(c, e, Vec3::zeros(), 0.0);
        let t = 0.005;
        let walls = vec![
            plate(g + vec3(h, 0.0, 0.0), vec3(t, h, h)),
            plate(g - vec3(h, 0.0, 0.0), vec3(t, h, h)),
            plate(g + vec3(0.0, h, 0.0), vec3(h, t, h)),
            plate(g - vec3(0.0, h, 0.0), vec3(h, t, h)),
            plate(g + vec3(0.0, 0.0, h), vec3(h, h, t)),
            plate(g - vec3(0.0, 0.0, h), vec3(h, h, t)),
        ];
        assert_eq!(connected(&walls, s, g, 1e-3), Some(false));
        // The same box without its −x wall is open.
        assert_eq!(
            connected(
                &walls[..1]
                    .iter()
                    .chain(&walls[2..])
                    .cloned()
                    .collect::<Vec<_>>(),
                s,
                g,
                1e-3
            ),
            Some(true)
        );
    }

    #[test]
    fn a_slit_is_passable_when_wide_and_not_when_narrower_than_the_clearance() {
        let (s, g) = (vec3(-0.2, 0.0, 0.0), vec3(0.2, 0.0, 0.0));
        // A wall spanning far beyond the grid in y and z would be gone round; this one is
        // closed by a box round the goal's side instead: a tube with the slit in its cap.
        let slit = |w: f64| {
            let e = 0.15;
            let t = 0.005;
            let plate = |c: Vec3, h: Vec3| Shape3::rounded_box(c, h, Vec3::zeros(), 0.0);
            let half = (e - w / 2.0) / 2.0;
            vec![
                // The cap at x = 0, split round a slit of width w along z.
                plate(vec3(0.0, w / 2.0 + half, 0.0), vec3(t, half, e)),
                plate(vec3(0.0, -(w / 2.0 + half), 0.0), vec3(t, half, e)),
                // The tube's four sides, from x = 0 to beyond the goal, closed at the far end.
                plate(vec3(0.15, e, 0.0), vec3(0.15, t, e)),
                plate(vec3(0.15, -e, 0.0), vec3(0.15, t, e)),
                plate(vec3(0.15, 0.0, e), vec3(0.15, e, t)),
                plate(vec3(0.15, 0.0, -e), vec3(0.15, e, t)),
                plate(vec3(0.3, 0.0, 0.0), vec3(t, e, e)),
            ]
        };
        assert_eq!(connected(&slit(0.03), s, g, 1e-3), Some(true));
        assert_eq!(connected(&slit(0.0), s, g, 1e-3), Some(false));
    }
}
