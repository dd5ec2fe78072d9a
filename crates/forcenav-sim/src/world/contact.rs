//! Compliant, frictionless, *unilateral* contact (eq. 7 made one-sided).
//!
//! Each obstacle pushes the robot with K δ n, where δ = max(0, −sdf(x)) is the penetration and
//! n the outward normal; it never pulls (paper-notes, "Contact physics is unilateral"). The
//! paper's analysis assumes a bilateral linear spring; real surfaces only push. Optional
//! Hunt–Crossley damping f_n = K δ (1 + c δ̇) (clamped at 0) and regularised Coulomb friction
//! are off by default.
//!
//! This is the simulator's truth: the controller never calls it.

use forcenav_control::math::Vec2;

use crate::world::shapes::{PointQuery, Shape};

/// Speed (m/s) below which Coulomb friction is regularised linearly.
pub const FRICTION_REGULARISATION: f64 = 1e-4;

/// The true world: obstacles and contact parameters.
#[derive(Clone, Debug)]
pub struct World {
    /// Obstacles (a smooth-union group is one obstacle).
    pub obstacles: Vec<Shape>,
    /// Stiffness K (N/m).
    pub stiffness: f64,
    /// Hunt–Crossley damping c (s/m).
    pub damping: f64,
    /// Coulomb friction coefficient μ.
    pub friction: f64,
    /// Workspace radius (m).
    pub workspace_radius: f64,
    /// Bounding box of each obstacle: a point outside it cannot touch that obstacle.
    aabbs: Vec<(Vec2, Vec2)>,
}

/// The contact state of a point at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactSample {
    /// Total force the obstacles exert on the robot (N).
    pub force_on_robot: Vec2,
    /// Largest penetration over the obstacles (m), 0 when free.
    pub penetration: f64,
    /// Number of obstacles in contact.
    pub touching: u32,
}

impl World {
    /// A world of `obstacles` with contact stiffness K (N/m), Hunt–Crossley damping c (s/m),
    /// Coulomb friction μ and workspace radius (m).
    pub fn new(
        obstacles: Vec<Shape>,
        stiffness: f64,
        damping: f64,
        friction: f64,
        workspace_radius: f64,
    ) -> World {
        let aabbs = obstacles.iter().map(|o| o.aabb()).collect();
        World {
            obstacles,
            stiffness,
            damping,
            friction,
            workspace_radius,
            aabbs,
        }
    }

    /// Bounding box of obstacle `i`.
    pub fn aabb(&self, i: usize) -> (Vec2, Vec2) {
        self.aabbs[i]
    }

    /// Force obstacle `i` exerts on a ball of radius `radius` centred at `p` moving with `v`,
    /// and its penetration δ = radius − sdf(p); `None` when not touching.
    #[inline]
    pub fn point_force(&self, i: usize, p: Vec2, v: Vec2, radius: f64) -> Option<(Vec2, f64)> {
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

    /// Contact force on a point robot at `x` moving with `v`.
    #[inline]
    pub fn contact(&self, x: Vec2, v: Vec2) -> ContactSample {
        let mut out = ContactSample::default();
        for (i, (lo, hi)) in self.aabbs.iter().enumerate() {
            if x.x < lo.x || x.y < lo.y || x.x > hi.x || x.y > hi.y {
                continue;
            }
            if let Some((f, delta)) = self.point_force(i, x, v, 0.0) {
                out.force_on_robot += f;
                out.penetration = out.penetration.max(delta);
                out.touching += 1;
            }
        }
        out
    }
}
