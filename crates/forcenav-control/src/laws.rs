//! The two continuous control laws of the hybrid scheme, over task-space quantities.
//!
//! - [`free_law`]: eq. (6), u_s = −K_D ẋ − ∇φ (no-contact mode).
//! - [`contact_law`]: eq. (10), u_s = −K_D ẋ + K_D v_d τ + (K_F Δf + K_I ∫Δf) η, with the
//!   optional re-approach term of the robust contact recovery (paper-notes, "Contact loss").
//!
//! Both return u_s, the input of the feedback-linearised double integrator ẍ = u_s of (2);
//! turning u_s into actuator commands is the robot model's job ([`crate::robot`]). The laws
//! are pure functions: the supervisor ([`crate::supervisor`]) owns every state they use.
//!
//! What they are not: they decide no mode, hold no integrator and know no robot; the
//! curvature feed-forward and the anti-windup of ∫Δf are the supervisor's additions.

use crate::math::VecN;

/// Eq. (6): u_s = −K_D ẋ − ∇φ(x).
///
/// ```
/// use forcenav_control::{laws::free_law, math::vec2};
/// let u = free_law(10.0, vec2(0.1, 0.0), vec2(0.0, -0.2));
/// assert_eq!(u, vec2(-1.0, 0.2));
/// ```
#[inline]
pub fn free_law<const D: usize>(k_d: f64, v: VecN<D>, grad_phi: VecN<D>) -> VecN<D> {
    -k_d * v - grad_phi
}

/// Inputs of the contact law (10) at one control sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactTerms<const D: usize = 2> {
    /// Contact-mode damping K_D (1/s).
    pub k_d: f64,
    /// Proportional force gain K_F (m/(N·s²) for a unit mass).
    pub k_f: f64,
    /// Integral force gain K_I.
    pub k_i: f64,
    /// Reference sliding speed v_d (m/s).
    pub v_d: f64,
    /// Constraint-frame normal η (unit, points into the obstacle).
    pub eta: VecN<D>,
    /// Constraint-frame tangent τ (unit, the slide direction).
    pub tau: VecN<D>,
    /// Force error Δf = f_d − f (N), eq. (9).
    pub delta_f: f64,
    /// Force-error integral ∫Δf dσ since the hit (N·s); x₃ of (17) is this divided by K.
    pub integral: f64,
    /// Re-approach speed along η while the surface is lost (m/s); 0 for the literal law.
    pub approach: f64,
}

/// Eq. (10): u_s = −K_D ẋ + K_D v_d τ + (K_F Δf + K_I ∫Δf) η [+ K_D v_a η].
///
/// The last term is not in the paper: it is the re-approach velocity of
/// `contact_recovery = "robust"`, non-zero only while the measured force is below the
/// detection threshold (paper-notes, "Contact loss"). The supervisor adds the curvature
/// feed-forward a_c η on top of this (paper-notes §2.11e,
/// [`crate::supervisor::CurvatureCompensation`]).
#[inline]
pub fn contact_law<const D: usize>(v: VecN<D>, c: &ContactTerms<D>) -> VecN<D> {
    -c.k_d * v
        + c.k_d * c.v_d * c.tau
        + (c.k_f * c.delta_f + c.k_i * c.integral + c.k_d * c.approach) * c.eta
}
