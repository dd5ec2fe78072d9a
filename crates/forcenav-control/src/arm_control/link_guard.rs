//! A link contact found by the joint-torque observer, kept as a one-sided velocity
//! constraint on θ̇_d of (13) (`sensing = "tip+torque"` only).
//!
//! What it is for: the null-space push of the touched points (14) is a *gradient* — it moves
//! the links away from an estimated obstacle point only as far as the 1-D null space of a
//! 3R arm allows, and not at all while the tip task J†ẋ_d drives the link into it. With
//! torque sensing and the gradient alone, runs come to rest with a link lying on an obstacle
//! the tip had not touched (`stalled`), the observer reporting the contact all the while (the
//! perturbed fig12 worlds' counts, with and without this guard, are in docs/paper-notes.md
//! §2.16d, "The link deadlock with the contact known"). [`LinkGuard`] turns the last reported contact (link ℓ, point p_c on it, direction
//! u into the obstacle) into the constraint
//!
//! a θ̇_d ≤ −v_b,  a = uᵀ J_c(θ),  J_c the Jacobian of p_c,
//!
//! enforced, when violated, first inside the null space of the tip Jacobian — θ̇_d ← θ̇_d −
//! N aᵀ (aθ̇_d + v_b)/(a N aᵀ), N = I − J†J, which leaves the tip's velocity unchanged (the
//! redundancy slides the link along the obstacle while the tip keeps its course) — and only
//! when the null space cannot (a N aᵀ < [`NULL_SPACE_SHARE`]·‖a‖²) by the plain projection
//! θ̇_d ← θ̇_d − aᵀ(aθ̇_d + v_b)/‖a‖², which gives up the part of the tip's motion that would
//! push the link in. v_b = [`BACK_OFF`] lifts the link off the surface. The contact is held
//! for [`HOLD`] seconds after the observer last reported it (the residual falls below the
//! threshold as soon as the link stops pressing).
//!
//! What it is not: not a contact law on the link (no force is regulated), not a planner (a
//! link held where no motion of the tip toward the goal is possible still ends `stalled`),
//! and not used with tip-only sensing (the controller knows no link contact then).

use nalgebra::{DMatrix, DVector};

use super::observer::LinkContact;
use crate::arm::MAX_LINKS;
use crate::math::{rot90, Vec2};

/// How long a reported link contact is kept as a constraint after the observer last
/// reported it (s): 0.2 s, ten observer time constants 1/K_O at K_O = 50/s.
pub const HOLD: f64 = 0.2;

/// The velocity v_b (m/s) at which the constrained link point is lifted off the obstacle,
/// 5 mm/s: a penetration of the compliant surface of 1 mm is undone within the 0.2 s of
/// [`HOLD`].
pub const BACK_OFF: f64 = 0.005;

/// The share of ‖a‖² that a N aᵀ must reach for the constraint to be met inside the null
/// space (0.05: the null-space correction is then at most 1/√0.05 ≈ 4.5 times the plain
/// one).
pub const NULL_SPACE_SHARE: f64 = 0.05;

/// The held link contact (module doc).
#[derive(Clone, Copy, Debug, Default)]
pub struct LinkGuard {
    /// (link, s along it, unit direction into the obstacle, time last reported).
    held: Option<(usize, f64, Vec2, f64)>,
    /// Samples at which θ̇_d was corrected inside the null space / by the plain projection.
    corrected: (u64, u64),
}

impl LinkGuard {
    /// Notes a contact the observer reported at time `t`.
    pub fn report(&mut self, c: &LinkContact, t: f64) {
        let fnorm = c.force.norm();
        if fnorm > 0.0 && fnorm.is_finite() {
            self.held = Some((c.link, c.s, -c.force / fnorm, t));
        }
    }

    /// Forgets the held contact and the counters.
    pub fn reset(&mut self) {
        *self = LinkGuard::default();
    }

    /// The samples at which θ̇_d was corrected: (inside the null space, by the plain
    /// projection).
    pub fn corrections(&self) -> (u64, u64) {
        self.corrected
    }

    /// Enforces the constraint of the module doc on `qd_des` at time `t`, with the joint
    /// positions `joints` (o₀ … oₙ of the controller's kinematics) and the null-space
    /// projector `nproj` = I − J†J. Returns whether θ̇_d was changed. Allocates nothing.
    pub fn enforce(
        &mut self,
        t: f64,
        joints: &[Vec2],
        nproj: &DMatrix<f64>,
        qd_des: &mut DVector<f64>,
    ) -> bool {
        let Some((link, s, u, t_rep)) = self.held else {
            return false;
        };
        if t - t_rep > HOLD {
            self.held = None;
            return false;
        }
        let n = qd_des.len();
        let len = (joints[link + 1] - joints[link]).norm();
        if len <= 0.0 {
            return false;
        }
        let p = joints[link] + (s / len) * (joints[link + 1] - joints[link]);
        // a_k = u · ∂p/∂θ_k = u · rot90(p − o_k) for the joints k ≤ ℓ before the point.
        let mut a = [0.0; MAX_LINKS];
        for (k, ak) in a.iter_mut().enumerate().take(link + 1) {
            *ak = u.dot(&rot90(p - joints[k]));
        }
        let a2: f64 = a[..n].iter().map(|x| x * x).sum();
        let v_n: f64 = (0..n).map(|k| a[k] * qd_des[k]).sum::<f64>() + BACK_OFF;
        if v_n <= 0.0 || a2 <= 0.0 {
            return false;
        }
        // w = N aᵀ and a N aᵀ.
        let mut w = [0.0; MAX_LINKS];
        for (i, wi) in w.iter_mut().enumerate().take(n) {
            *wi = (0..n).map(|k| nproj[(i, k)] * a[k]).sum();
        }
        let anw: f64 = (0..n).map(|k| a[k] * w[k]).sum();
        if anw >= NULL_SPACE_SHARE * a2 {
            for k in 0..n {
                qd_des[k] -= w[k] * (v_n / anw);
            }
            self.corrected.0 += 1;
        } else {
            for k in 0..n {
                qd_des[k] -= a[k] * (v_n / a2);
            }
            self.corrected.1 += 1;
        }
        true
    }
}
