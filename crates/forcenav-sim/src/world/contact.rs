//! Compliant, frictionless, *unilateral* contact (eq. 7 made one-sided).
//!
//! Each obstacle pushes the robot with K δ n, where δ = max(0, −sdf(x)) is the penetration and
//! n the outward normal; it never pulls (paper-notes, "Contact physics is unilateral"). The
//! paper's analysis assumes a bilateral linear spring; real surfaces only push. Optional
//! Hunt–Crossley damping f_n = K δ (1 + c δ̇) (clamped at 0) and regularised Coulomb friction
//! are off by default.
//!
//! This is the simulator's truth: the controller never calls it.

use forcenav_control::math::{all_finite, VecN};

use crate::world::broad::BroadPhase;
use crate::world::shapes::{PointQuery, Shape, Shape3};

/// Speed (m/s) below which Coulomb friction is regularised linearly.
pub const FRICTION_REGULARISATION: f64 = 1e-4;

/// The true world: obstacles and contact parameters.
#[derive(Clone, Debug)]
pub struct World<S = Shape, const D: usize = 2> {
    /// Obstacles (a smooth-union group is one obstacle).
    pub obstacles: Vec<S>,
    /// Stiffness K (N/m).
    pub stiffness: f64,
    /// Hunt–Crossley damping c (s/m).
    pub damping: f64,
    /// Coulomb friction coefficient μ.
    pub friction: f64,
    /// Workspace radius (m).
    pub workspace_radius: f64,
    /// Bounding box of each obstacle: a point outside it cannot touch that obstacle.
    aabbs: Vec<(VecN<D>, VecN<D>)>,
    /// The grid over the boxes, built here once ([`BroadPhase::MIN_OBSTACLES`] obstacles or
    /// more).
    broad: Option<BroadPhase<D>>,
}

/// The contact state of a point at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactSample<const D: usize = 2> {
    /// Total force the obstacles exert on the robot (N).
    pub force_on_robot: VecN<D>,
    /// Largest penetration over the obstacles (m), 0 when free.
    pub penetration: f64,
    /// Number of obstacles in contact.
    pub touching: u32,
}

impl<const D: usize> Default for ContactSample<D> {
    /// No contact: zero force, zero penetration, nothing touched.
    fn default() -> Self {
        ContactSample {
            force_on_robot: VecN::<D>::zeros(),
            penetration: 0.0,
            touching: 0,
        }
    }
}

/// The world of a 3-D point robot: [`Shape3`] obstacles in space.
pub type World3 = World<Shape3, 3>;

impl<S: PointQuery<D>, const D: usize> World<S, D> {
    /// A world of `obstacles` with contact stiffness K (N/m), Hunt–Crossley damping c (s/m),
    /// Coulomb friction μ and workspace radius (m).
    pub fn new(
        obstacles: Vec<S>,
        stiffness: f64,
        damping: f64,
        friction: f64,
        workspace_radius: f64,
    ) -> Self {
        let aabbs: Vec<_> = obstacles.iter().map(|o| o.bounds()).collect();
        let broad = BroadPhase::new(&aabbs);
        World {
            obstacles,
            stiffness,
            damping,
            friction,
            workspace_radius,
            aabbs,
            broad,
        }
    }

    /// The same world without its broad phase: every query loops over every obstacle. The
    /// results are the same bit for bit; for tests and benchmarks of the broad phase.
    pub fn without_broad_phase(mut self) -> Self {
        self.broad = None;
        self
    }

    /// The broad phase over the obstacles' boxes, when the world has
    /// [`BroadPhase::MIN_OBSTACLES`] obstacles or more.
    pub fn broad_phase(&self) -> Option<&BroadPhase<D>> {
        self.broad.as_ref()
    }

    /// Bounding box of obstacle `i`.
    pub fn aabb(&self, i: usize) -> (VecN<D>, VecN<D>) {
        self.aabbs[i]
    }

    /// Force obstacle `i` exerts on a ball of radius `radius` centred at `p` moving with `v`,
    /// and its penetration δ = radius − sdf(p); `None` when not touching.
    #[inline]
    pub fn point_force(
        &self,
        i: usize,
        p: VecN<D>,
        v: VecN<D>,
        radius: f64,
    ) -> Option<(VecN<D>, f64)> {
        let pr = self.obstacles[i].project(p);
        let delta = radius - pr.signed_distance;
        if delta <= 0.0 {
            return None;
        }
        let n = pr.normal;
        let mut fn_ = self.stiffness * delta;
        if self.damping > 0.0 {
            let delta_dot = -v.dot(&n);
            fn_ = (fn_ * (1.0 + self.damping * delta_dot)).max(0.0);
        }
        let mut f = fn_ * n;
        if self.friction > 0.0 {
            let vt = v - v.dot(&n) * n;
            let s = vt.norm();
            let scale = if s > FRICTION_REGULARISATION {
                1.0 / s
            } else {
                1.0 / FRICTION_REGULARISATION
            };
            f -= self.friction * fn_ * scale * vt;
        }
        Some((f, delta))
    }

    /// Contact force on a point robot at `x` moving with `v`: the sum, in increasing obstacle
    /// index, over the obstacles whose bounding box contains `x` (the broad phase's candidates
    /// when there is one and `x` is finite; the same obstacles in the same order, bit for bit).
    #[inline]
    pub fn contact(&self, x: VecN<D>, v: VecN<D>) -> ContactSample<D> {
        let mut out = ContactSample::default();
        match &self.broad {
            Some(g) if all_finite(&x) => {
                for &i in g.at_point(x) {
                    self.add_point_contact(i as usize, x, v, &mut out);
                }
            }
            _ => {
                for i in 0..self.aabbs.len() {
                    self.add_point_contact(i, x, v, &mut out);
                }
            }
        }
        out
    }

    /// Adds obstacle `i`'s force on the point `x` to `out` when `x` is in its box.
    #[inline(always)]
    fn add_point_contact(&self, i: usize, x: VecN<D>, v: VecN<D>, out: &mut ContactSample<D>) {
        let (lo, hi) = self.aabbs[i];
        let outside = if D == 2 {
            x[0] < lo[0] || x[1] < lo[1] || x[0] > hi[0] || x[1] > hi[1]
        } else {
            (0..D).any(|k| x[k] < lo[k] || x[k] > hi[k])
        };
        if outside {
            return;
        }
        if let Some((f, delta)) = self.point_force(i, x, v, 0.0) {
            out.force_on_robot += f;
            out.penetration = out.penetration.max(delta);
            out.touching += 1;
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use forcenav_control::math::{vec2, Vec2};
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// fig05's disk and Π plus `extra` random small capsules, some of them overlapping.
    pub(crate) fn cluttered(extra: usize, seed: u64) -> World {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let cap = |a: Vec2, b: Vec2| Shape::Capsule { a, b, radius: 0.01 };
        let mut obstacles = vec![
            Shape::Disk {
                center: vec2(0.535, 0.36),
                radius: 0.035,
            },
            Shape::SmoothUnion {
                members: vec![
                    cap(vec2(0.32, 0.55), vec2(0.44, 0.55)),
                    cap(vec2(0.32, 0.66), vec2(0.44, 0.66)),
                    cap(vec2(0.44, 0.55), vec2(0.44, 0.66)),
                ],
                blend: 0.01,
            },
        ];
        for _ in 0..extra {
            let a = vec2(rng.random_range(-0.9..0.9), rng.random_range(-0.9..0.9));
            let d = vec2(rng.random_range(-0.03..0.03), rng.random_range(-0.03..0.03));
            obstacles.push(Shape::Capsule {
                a,
                b: a + d,
                radius: rng.random_range(0.002..0.02),
            });
        }
        World::new(obstacles, 1e4, 0.5, 0.2, 1.0)
    }

    fn bits(c: &ContactSample) -> [u64; 4] {
        [
            c.force_on_robot.x.to_bits(),
            c.force_on_robot.y.to_bits(),
            c.penetration.to_bits(),
            c.touching as u64,
        ]
    }

    #[test]
    fn broad_phase_contact_is_bit_exact() {
        let w = cluttered(1000, 5);
        assert!(w.broad_phase().is_some());
        let plain = w.clone().without_broad_phase();
        let mut rng = ChaCha8Rng::seed_from_u64(6);
        let mut touching = 0;
        for k in 0..50_000 {
            // Near obstacle surfaces half the time, so contacts (and overlaps) are sampled.
            let x = if k % 2 == 0 {
                let o = &w.obstacles[k % w.obstacles.len()];
                let seed = vec2(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
                o.project(seed).closest
                    + vec2(rng.random_range(-0.01..0.01), rng.random_range(-0.01..0.01))
            } else {
                vec2(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0))
            };
            let v = vec2(rng.random_range(-0.2..0.2), rng.random_range(-0.2..0.2));
            let (a, b) = (w.contact(x, v), plain.contact(x, v));
            assert_eq!(bits(&a), bits(&b), "at {x:?}");
            touching += (a.touching > 0) as usize;
        }
        // The test sees contacts, several obstacles at once among them.
        assert!(touching > 10_000, "{touching}");
        // A non-finite state takes the plain loop.
        let nan = vec2(f64::NAN, 0.3);
        assert_eq!(
            bits(&w.contact(nan, Vec2::zeros())),
            bits(&plain.contact(nan, Vec2::zeros()))
        );
    }
}
