//! The arm's workspaces: [`ArmData`], built once per model, reused by every algorithm.
//!
//! What it is for: the preallocated buffers (joint-space matrices and vectors, per-link
//! scratch) and the last result of each algorithm of [`crate::arm`], so that the algorithms
//! allocate nothing.
//!
//! What it is not: it computes nothing itself (the algorithms are in
//! [`crate::arm::kinematics`] and [`crate::arm::dynamics`]) and holds no parameters
//! ([`crate::arm::ArmModel`]).

use nalgebra::{DMatrix, DVector};

use super::model::ArmModel;
#[cfg(doc)]
use crate::arm::{
    coriolis_centrifugal, crba, forward_dynamics, forward_dynamics_aba, gravity, joint_positions,
    nonlinear_effects, point_jacobian, point_velocity, rnea, tip_jacobian,
};
use crate::math::Vec2;

/// Per-link scratch of the recursive algorithms.
#[derive(Clone, Debug)]
pub(super) struct Workspace {
    /// Link directions eᵢ = (cos φᵢ, sin φᵢ).
    pub(super) e: Vec<Vec2>,
    /// Joint positions o₀ … oₙ (oₙ the tip).
    pub(super) o: Vec<Vec2>,
    /// Angular accelerations of the links.
    pub(super) wd: Vec<f64>,
    /// Centre-of-mass accelerations (gravity folded in as a base acceleration −g).
    pub(super) ac: Vec<Vec2>,
    /// The configuration `e` and `o` were computed for, and the link lengths they were
    /// computed with (the forward pass depends on nothing else): an algorithm called again at
    /// the same q (bit for bit) reuses them instead of recomputing the sines and cosines.
    pub(super) pass_q: Vec<f64>,
    pub(super) pass_len: Vec<f64>,
    /// Whether `pass_q`/`pass_len` describe `e` and `o`.
    pub(super) pass_valid: bool,
}

/// Workspaces and results of the algorithms for one [`ArmModel`] (built once, reused:
/// the algorithms then allocate nothing).
///
/// Each algorithm writes its own result field and returns a reference to it; the accessors
/// give the last result again.
#[derive(Clone, Debug)]
pub struct ArmData {
    pub(super) n: usize,
    pub(super) ws: Workspace,
    pub(super) m: DMatrix<f64>,
    pub(super) chol: DMatrix<f64>,
    pub(super) tau: DVector<f64>,
    pub(super) nle: DVector<f64>,
    pub(super) cor: DVector<f64>,
    pub(super) g: DVector<f64>,
    pub(super) qdd: DVector<f64>,
    pub(super) j: DMatrix<f64>,
}

impl ArmData {
    /// Allocates the workspaces for `model` (all results zero).
    pub fn new(model: &ArmModel) -> Self {
        let n = model.n_links();
        ArmData {
            n,
            ws: Workspace {
                e: vec![Vec2::zeros(); n],
                o: vec![Vec2::zeros(); n + 1],
                wd: vec![0.0; n],
                ac: vec![Vec2::zeros(); n],
                pass_q: vec![0.0; n],
                pass_len: vec![0.0; n],
                pass_valid: false,
            },
            m: DMatrix::zeros(n, n),
            chol: DMatrix::zeros(n, n),
            tau: DVector::zeros(n),
            nle: DVector::zeros(n),
            cor: DVector::zeros(n),
            g: DVector::zeros(n),
            qdd: DVector::zeros(n),
            j: DMatrix::zeros(2, n),
        }
    }

    /// The number of links these workspaces are for.
    pub fn n_links(&self) -> usize {
        self.n
    }
    /// M(q) from the last [`crba`] (or [`forward_dynamics`]).
    pub fn mass_matrix(&self) -> &DMatrix<f64> {
        &self.m
    }
    /// τ from the last [`rnea`].
    pub fn tau(&self) -> &DVector<f64> {
        &self.tau
    }
    /// C(q, q̇) q̇ + G(q) from the last [`nonlinear_effects`] (or [`forward_dynamics`]).
    pub fn nonlinear_effects(&self) -> &DVector<f64> {
        &self.nle
    }
    /// C(q, q̇) q̇ from the last [`coriolis_centrifugal`].
    pub fn coriolis_centrifugal(&self) -> &DVector<f64> {
        &self.cor
    }
    /// G(q) from the last [`gravity`].
    pub fn generalized_gravity(&self) -> &DVector<f64> {
        &self.g
    }
    /// q̈ from the last [`forward_dynamics`] or [`forward_dynamics_aba`].
    pub fn qdd(&self) -> &DVector<f64> {
        &self.qdd
    }
    /// The 2×n Jacobian from the last [`point_jacobian`] or [`tip_jacobian`].
    pub fn jacobian(&self) -> &DMatrix<f64> {
        &self.j
    }
    /// Joint positions o₀ (base) … oₙ (tip) at the configuration of the last algorithm that
    /// walked the chain ([`joint_positions`], [`point_velocity`], [`crba`], [`rnea`] and its
    /// special cases, [`forward_dynamics`]).
    pub fn joint_positions(&self) -> &[Vec2] {
        &self.ws.o
    }
}

/// Panics unless `data` was built for an arm with `model`'s number of links.
#[inline]
pub(super) fn check_data(model: &ArmModel, data: &ArmData) {
    assert_eq!(
        data.n,
        model.n_links(),
        "ArmData was built for {} links, the model has {}",
        data.n,
        model.n_links()
    );
}
