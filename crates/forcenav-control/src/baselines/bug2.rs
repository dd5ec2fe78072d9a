//! Bug2 (V. J. Lumelsky and A. A. Stepanov, "Path-planning strategies for a point mobile
//! automaton moving amidst unknown obstacles of arbitrary shape", *Algorithmica* 2, 1987)
//! with the hybrid controller's own force-regulated sliding.
//!
//! The m-line is the segment from the start to the goal. In free motion the robot descends
//! the quadratic φ = c‖x − x_D‖² with law (6), plus a lateral spring that holds it on the
//! m-line (Bug2 moves *along* the m-line). On touch it follows the boundary with the contact
//! law (10) — the same supervisor, force loop, contact recovery and curvature feed-forward
//! as the hybrid controller — in one fixed local direction (`default_slide_sign`), and leaves
//! only by Bug2's rule: back on the m-line (within `band` of it), strictly closer to the goal
//! than the hit point, with the goal direction pointing away from the surface (and the
//! supervisor's speed test). Returning to the hit point without meeting that rule is Bug2's
//! "target unreachable": the simulator's loop-closure test (`sim.loop_tol`) ends the run
//! `unreachable` then.
//!
//! How the leave rule reaches the supervisor: the exit guard (33b) holds only when
//! φ(x) < φ(x_h); off the m-line Bug2 hands the supervisor a φ raised far above φ(x_h), so
//! (33b) cannot hold there. The logged φ and g_phi are the true ones.
//!
//! What it is not: Bug1 (it does not circumnavigate first), and it knows no obstacle.

use crate::field::{Field, NavigationField};
use crate::math::Vec2;
use crate::supervisor::{Mode, StepInfo, Supervisor, SupervisorConfig};

/// The lateral spring toward the m-line in free motion, as a multiple of the attraction's
/// 2c: the free motion's poles across the line are those of (6) with 5× the stiffness.
const LATERAL_GAIN: f64 = 4.0;

/// φ handed to the supervisor off the m-line in contact mode: finite, and far above any φ of
/// the workspace, so that φ(x) − φ(x_h) > 0 there.
const BLOCKED_PHI: f64 = 1e12;

/// The field the supervisor sees: the true φ, or φ raised to [`BLOCKED_PHI`] where Bug2's
/// leave rule forbids leaving.
struct Gated<'a> {
    field: &'a Field,
    open: bool,
}

impl NavigationField for Gated<'_> {
    fn eval(&self, x: Vec2) -> (f64, Vec2) {
        let (phi, grad) = self.field.eval(x);
        if self.open {
            (phi, grad)
        } else {
            (BLOCKED_PHI, grad)
        }
    }
}

/// The Bug2 controller of the point mass.
#[derive(Clone, Debug)]
pub struct Bug2 {
    sup: Supervisor,
    field: Field,
    mass: f64,
    start: Vec2,
    goal: Vec2,
    band: f64,
    last: Option<StepInfo>,
}

impl Bug2 {
    /// Bug2 from `start` to the goal of `field` (a quadratic field: Bug2 heads straight for
    /// the goal), for a point mass of model mass `mass` (kg), leaving contact within `band`
    /// (m) of the m-line. The slide direction is fixed to `cfg.default_slide_sign` (Bug2's
    /// local direction; the tie tolerance is raised so that every hit takes it).
    pub fn new(mass: f64, field: Field, mut cfg: SupervisorConfig, start: Vec2, band: f64) -> Self {
        cfg.inertia_bounds = (mass, mass);
        cfg.tie_tol = 1e300;
        Bug2 {
            sup: Supervisor::new(cfg),
            goal: field.goal,
            field,
            mass,
            start,
            band,
            last: None,
        }
    }

    /// Signed distance of `x` from the m-line (m; positive to the left of start → goal), and
    /// whether its projection lies between start and goal.
    pub fn m_line_offset(&self, x: Vec2) -> (f64, bool) {
        let d = self.goal - self.start;
        let l = d.norm();
        if l == 0.0 {
            return ((x - self.goal).norm(), false);
        }
        let u = d / l;
        let r = x - self.start;
        let along = r.dot(&u);
        (u.x * r.y - u.y * r.x, (0.0..=l).contains(&along))
    }

    /// One control sample; returns the actuator force (N): m·u_s + f, as the hybrid
    /// controller's point mass ((3): the sensed force is cancelled).
    pub fn step_xy(&mut self, t: f64, x: Vec2, v: Vec2, f: Vec2) -> Vec2 {
        let (offset, within) = self.m_line_offset(x);
        let on_line = within && offset.abs() <= self.band;
        let open = self.sup.mode() == Mode::Free || on_line;
        let gated = Gated {
            field: &self.field,
            open,
        };
        let mut info = self.sup.step(t, x, v, f, &gated);
        let (phi, _) = self.field.eval(x);
        info.phi = phi;
        if info.guards.g_phi.is_finite() {
            if let Some(ep) = self.sup.episode() {
                info.guards.g_phi = phi - ep.phi_hit;
            }
        }
        if info.mode == Mode::Free {
            let d = self.goal - self.start;
            let l = d.norm();
            if l > 0.0 {
                let n = Vec2::new(-d.y, d.x) / l;
                info.u_s -= (LATERAL_GAIN * 2.0 * self.field.scale * offset) * n;
            }
        }
        self.last = Some(info);
        self.mass * info.u_s + f
    }

    /// What the last step decided (φ and g_phi the true ones).
    pub fn info(&self) -> Option<&StepInfo> {
        self.last.as_ref()
    }

    /// The supervisor running the contact law.
    pub fn supervisor(&self) -> &Supervisor {
        &self.sup
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::vec2;

    fn bug() -> Bug2 {
        Bug2::new(
            1.0,
            Field::quadratic(vec2(1.0, 0.0), 1.0),
            SupervisorConfig::example(),
            vec2(0.0, 0.0),
            2e-3,
        )
    }

    #[test]
    fn m_line_offset_is_signed_and_bounded_by_the_segment() {
        let b = bug();
        assert_eq!(b.m_line_offset(vec2(0.5, 0.1)), (0.1, true));
        assert_eq!(b.m_line_offset(vec2(0.5, -0.1)), (-0.1, true));
        assert!(!b.m_line_offset(vec2(1.5, 0.0)).1);
    }

    #[test]
    fn free_motion_is_pulled_back_onto_the_m_line() {
        let mut b = bug();
        let u = b.step_xy(0.0, vec2(0.5, 0.1), vec2(0.0, 0.0), vec2(0.0, 0.0));
        // Attraction 2(x_D − x) = (1, −0.2) plus the lateral spring −8·0.1 along +y.
        assert!((u - vec2(1.0, -0.2 - 0.8)).norm() < 1e-12, "{u:?}");
    }

    #[test]
    fn contact_off_the_m_line_never_exits_and_logs_the_true_phi() {
        let mut b = bug();
        // A hit on the m-line: the wall at x = 0.5 is in front (η = +x).
        let info = *{
            b.step_xy(0.0, vec2(0.5, 0.0), vec2(0.05, 0.0), vec2(0.2, 0.0));
            b.info().unwrap()
        };
        assert_eq!(info.mode, Mode::Contact);
        // Off the line, past the wall's end, with the goal behind (−∇φ·η < 0), closer
        // than the hit point and slow: every term of (33b) but the m-line holds.
        for k in 1..200 {
            b.step_xy(
                k as f64 * 1e-3,
                vec2(0.9, 0.05),
                vec2(0.0, 0.0),
                vec2(-0.1, 0.0),
            );
            let i = b.info().unwrap();
            assert_eq!(i.mode, Mode::Contact, "left off the m-line at k = {k}");
            assert!((i.phi - (0.01 + 0.0025)).abs() < 1e-12);
            assert!(i.guards.g_phi < 0.0);
        }
        // Back on the m-line there: it leaves.
        b.step_xy(0.2, vec2(0.9, 0.0), vec2(0.0, 0.0), vec2(-0.1, 0.0));
        assert_eq!(b.info().unwrap().mode, Mode::Free);
    }
}
