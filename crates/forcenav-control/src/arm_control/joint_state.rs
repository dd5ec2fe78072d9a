//! The arm's joint-space state and command: [`JointState`] (the encoders θ, θ̇) and [`Torques`]
//! (𝒯 of (16)), fixed-size for arms of at most [`MAX_LINKS`] links.
//!
//! What it is not: the controller that maps one to the other ([`super::ArmRobot`]).

use crate::arm::MAX_LINKS;

/// Joint encoders of an n-link arm (n ≤ [`MAX_LINKS`]); entries ≥ n are ignored.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointState {
    /// Number of joints n.
    pub n: usize,
    /// Relative joint angles θ (rad), see [`crate::arm`].
    pub q: [f64; MAX_LINKS],
    /// Joint rates θ̇ (rad/s).
    pub qd: [f64; MAX_LINKS],
}

impl JointState {
    /// A state from slices of equal length n ≤ [`MAX_LINKS`] (the rest zero).
    ///
    /// # Panics
    /// If the lengths differ or exceed [`MAX_LINKS`].
    ///
    /// ```
    /// use forcenav_control::arm_control::JointState;
    /// let s = JointState::new(&[0.1, 0.2, 0.3], &[0.0; 3]);
    /// assert_eq!(s.q(), &[0.1, 0.2, 0.3]);
    /// ```
    pub fn new(q: &[f64], qd: &[f64]) -> Self {
        assert_eq!(q.len(), qd.len(), "q and qd must have the same length");
        assert!(q.len() <= MAX_LINKS, "at most {MAX_LINKS} joints");
        let mut s = JointState {
            n: q.len(),
            q: [0.0; MAX_LINKS],
            qd: [0.0; MAX_LINKS],
        };
        s.q[..q.len()].copy_from_slice(q);
        s.qd[..q.len()].copy_from_slice(qd);
        s
    }

    /// θ, the first n entries.
    pub fn q(&self) -> &[f64] {
        &self.q[..self.n]
    }

    /// θ̇, the first n entries.
    pub fn qd(&self) -> &[f64] {
        &self.qd[..self.n]
    }
}

/// Joint torques 𝒯 of (16) (N·m); entries ≥ n are zero.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Torques {
    /// Number of joints n.
    pub n: usize,
    /// The torques, base joint first.
    pub tau: [f64; MAX_LINKS],
}

impl Torques {
    /// The first n torques.
    pub fn as_slice(&self) -> &[f64] {
        &self.tau[..self.n]
    }
}
