//! The planar n-link revolute manipulator: kinematics and rigid-body dynamics.
//!
//! What it is for: the controller's *model* of the arm of Sec. 3.4 / 6.2 — the Jacobian J of
//! the tip and of the control points, J̇θ̇, and M(θ), C(θ, θ̇)θ̇, G(θ) of the computed-torque
//! law (16) — and, built from the true parameters, the simulator's plant
//! (M θ̈ + C θ̇ + G = 𝒯 + Σ Jᵀ f). The controller may hold a wrong model
//! ([`ArmModel::scaled`], Table 3) while the plant holds the nominal one.
//!
//! The chain: n ∈ 1..=[`MAX_LINKS`] rigid links in a plane, joined by revolute joints about z,
//! base joint at the origin. Joint angles are *relative*: θ₁ is measured from +x and θᵢ from
//! link i−1, so link i points along φᵢ = θ₁ + … + θᵢ. Gravity is an in-plane vector
//! (zero for the paper's horizontal arm). Links are indexed from 0 in the API (link 0 is the
//! paper's link 1).
//!
//! The design follows Pinocchio: an immutable [`ArmModel`] (parameters) and an [`ArmData`]
//! (preallocated workspaces and results, built once by [`ArmData::new`]), and free algorithms
//! [`crba`] (M by the composite-rigid-body algorithm, O(n²)), [`rnea`] (inverse dynamics by
//! recursive Newton–Euler, O(n)), [`nonlinear_effects`], [`coriolis_centrifugal`],
//! [`gravity`], [`forward_dynamics`] (M q̈ = τ − C q̇ − G by an in-place Cholesky
//! factorisation), [`point_jacobian`], [`tip_jacobian`] and [`jdot_qd`]. None of them
//! allocates. Joint vectors are passed as slices (`&[f64]` of length n; a `DVector` gives one
//! with `as_slice()`).
//!
//! What it is not: a general multibody library. There are no prismatic joints, no branching,
//! no joint limits, friction or motor models, no collision geometry and no contact: the
//! simulator computes contact forces and applies them as generalised forces Jᵀf.
//!
//! Submodules (everything public is re-exported here, so `forcenav_control::arm::crba` etc.):
//! - [`model`]: [`ArmModel`], [`LinkParams`], [`ArmError`] — parameters only, no algorithm;
//! - [`data`]: [`ArmData`] — the workspaces, no computation;
//! - [`kinematics`]: the one forward pass ([`ArmModel::frames`]) and positions, velocities,
//!   J and J̇q̇ on it — no masses;
//! - [`dynamics`]: RNEA, CRBA, forward dynamics, energies — no contact;
//! - [`ik`]: the damped pseudoinverse and tip inverse kinematics — no posture optimisation;
//! - [`paper`]: the paper's 3R arm — no other arm.

pub mod data;
pub mod dynamics;
pub mod ik;
pub mod kinematics;
pub mod model;
pub mod paper;

pub use data::ArmData;
pub use dynamics::{
    coriolis_centrifugal, crba, forward_dynamics, forward_dynamics_aba, gravity, nonlinear_effects,
    rnea,
};
pub use ik::{damped_pinv, tip_inverse_kinematics, PinvInfo};
pub use kinematics::{
    jdot_qd, joint_positions, point_jacobian, point_velocity, tip_jacobian, Frames, LinkFrame,
};
pub use model::{ArmError, ArmModel, LinkParams, MAX_LINKS};
pub use paper::{paper_3r, paper_3r_start, PAPER_3R_LENGTHS, PAPER_3R_MASSES, PAPER_3R_START_TIP};

#[cfg(test)]
mod test_util;
