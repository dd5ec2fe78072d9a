//! A potential field over the known map (O. Khatib, "Real-time obstacle avoidance for
//! manipulators and mobile robots", *Int. J. Robotics Research* 5(1), 1986): the oracle
//! baseline.
//!
//! U(x) = c‖x − x_D‖² + Σᵢ ½ η (1/ρᵢ − 1/ρ₀)² for ρᵢ < ρ₀ (else 0), with ρᵢ the distance
//! from x to known shape i ([`KnownShape::gradient`]), and the control law is (6) on U:
//! u_s = −K_D ẋ − ∇U, ∇U = 2c(x − x_D) − Σᵢ η (1/ρᵢ − 1/ρ₀)/ρᵢ² ∇ρᵢ. The attraction is the
//! hybrid controller's quadratic φ (same c, same K_D), so the two move alike in free space.
//! ρᵢ is clamped below at [`MIN_DISTANCE`] so that U stays finite should the robot be pushed
//! into a shape. The force sensor is not read: Khatib's field avoids contact rather than
//! regulating it; a touch is only what the plant's physics does to the robot.
//!
//! What it is not: a navigation function — U has local minima (a concave obstacle facing
//! the goal traps it, e.g. trap-pi), where the robot comes to rest short of the goal. And its
//! map is the true world, which a touch-based robot does not have: an oracle, to compare
//! against, not a competitor.

use crate::field::known::KnownShape;
use crate::math::Vec2;
use crate::supervisor::{GuardTerms, Mode, StepInfo, Supervisor, SupervisorConfig};

/// Smallest distance the repulsion is evaluated at (m): 0.5 mm.
pub const MIN_DISTANCE: f64 = 5e-4;

/// The parameters of the field and its law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PotentialParams {
    /// Attraction scale c of c‖x − x_D‖² (1/s²).
    pub scale: f64,
    /// Repulsion gain η (m⁴/s²).
    pub gain: f64,
    /// Influence distance ρ₀ (m): shapes further than this do not repel.
    pub influence: f64,
    /// Damping K_D (1/s).
    pub k_d: f64,
}

/// The potential-field controller of the point mass.
#[derive(Clone, Debug)]
pub struct PotentialField {
    map: Vec<KnownShape>,
    goal: Vec2,
    params: PotentialParams,
    mass: f64,
    idle: Supervisor,
    last: Option<StepInfo>,
}

impl PotentialField {
    /// The field toward `goal` over the known shapes `map`, for a point mass of model mass
    /// `mass` (kg). `cfg` is kept for the run's records only (a supervisor that is never
    /// stepped: the mode stays free).
    pub fn new(
        map: Vec<KnownShape>,
        goal: Vec2,
        params: PotentialParams,
        mass: f64,
        cfg: SupervisorConfig,
    ) -> Self {
        PotentialField {
            map,
            goal,
            params,
            mass,
            idle: Supervisor::new(cfg),
            last: None,
        }
    }

    /// U(x) and ∇U(x).
    pub fn eval(&self, x: Vec2) -> (f64, Vec2) {
        let p = &self.params;
        let r = x - self.goal;
        let mut u = p.scale * r.norm_squared();
        let mut g = 2.0 * p.scale * r;
        let inv0 = 1.0 / p.influence;
        for s in &self.map {
            let (rho, drho) = s.gradient(x);
            if rho >= p.influence {
                continue;
            }
            let rho = rho.max(MIN_DISTANCE);
            let e = 1.0 / rho - inv0;
            u += 0.5 * p.gain * e * e;
            g -= (p.gain * e / (rho * rho)) * drho;
        }
        (u, g)
    }

    /// One control sample; returns the actuator force m·u_s (N). `f` is not read.
    pub fn step_xy(&mut self, _t: f64, x: Vec2, v: Vec2, _f: Vec2) -> Vec2 {
        let (phi, grad) = self.eval(x);
        let u_s = crate::laws::free_law(self.params.k_d, v, grad);
        let info = StepInfo {
            mode: Mode::Free,
            transition: None,
            phi,
            grad,
            force: _f.norm(),
            eta: Vec2::new(f64::NAN, f64::NAN),
            tau: Vec2::zeros(),
            integral: 0.0,
            guards: GuardTerms {
                g_force: f64::NAN,
                g_phi: f64::NAN,
                g_dir: f64::NAN,
                g_speed: f64::NAN,
            },
            u_s,
            curvature_accel: 0.0,
            armed: false,
        };
        self.last = Some(info);
        self.mass * u_s
    }

    /// What the last step decided (U as φ, ∇U as ∇φ; always free mode).
    pub fn info(&self) -> Option<&StepInfo> {
        self.last.as_ref()
    }

    /// The supervisor that is never stepped (free mode, no episode).
    pub fn supervisor(&self) -> &Supervisor {
        &self.idle
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::vec2;

    fn pf(map: Vec<KnownShape>) -> PotentialField {
        PotentialField::new(
            map,
            vec2(0.0, 0.0),
            PotentialParams {
                scale: 1.0,
                gain: 1e-4,
                influence: 0.05,
                k_d: 10.0,
            },
            1.0,
            SupervisorConfig::example(),
        )
    }

    #[test]
    fn gradient_matches_central_differences_inside_the_influence() {
        let f = pf(vec![KnownShape::Capsule {
            a: vec2(0.2, -0.1),
            b: vec2(0.2, 0.1),
            radius: 0.01,
        }]);
        for p in [vec2(0.24, 0.0), vec2(0.17, 0.05), vec2(0.21, 0.13)] {
            let (_, g) = f.eval(p);
            let h = 1e-7;
            let n = vec2(
                (f.eval(p + vec2(h, 0.0)).0 - f.eval(p - vec2(h, 0.0)).0) / (2.0 * h),
                (f.eval(p + vec2(0.0, h)).0 - f.eval(p - vec2(0.0, h)).0) / (2.0 * h),
            );
            assert!((g - n).norm() <= 1e-5 * n.norm().max(1.0), "{g:?} vs {n:?}");
        }
    }

    #[test]
    fn far_from_every_shape_it_is_law_6_on_the_quadratic_field() {
        let mut f = pf(vec![KnownShape::Disk {
            center: vec2(0.5, 0.5),
            radius: 0.05,
        }]);
        let u = f.step_xy(0.0, vec2(0.1, -0.2), vec2(0.01, 0.0), vec2(3.0, 0.0));
        assert_eq!(u, vec2(-0.1 - 0.2, 0.4));
        assert_eq!(f.info().unwrap().mode, Mode::Free);
    }

    #[test]
    fn a_wall_between_robot_and_goal_pushes_back_within_the_influence() {
        let f = pf(vec![KnownShape::Capsule {
            a: vec2(-0.1, 0.1),
            b: vec2(0.1, 0.1),
            radius: 0.01,
        }]);
        // 1 cm above the wall's surface, the goal below: the repulsion wins.
        let (_, g) = f.eval(vec2(0.0, 0.12));
        assert!(g.y < 0.0, "{g:?}");
    }
}
