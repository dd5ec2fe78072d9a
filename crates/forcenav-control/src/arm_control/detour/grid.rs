//! The fixed description of a [`Detour`](super::Detour): its parameters and the joint grid's
//! geometry (cells per joint, their angle, each joint's lever), computed once from the arm.
//!
//! What it is not: the search's buffers (`search.rs`) or the monitor and follower's state
//! (`monitor.rs`); nothing here changes after [`JointGrid::new`].

use super::{DetourConfig, CLEARANCE_MIN_STEPS, DETOUR_MAX_LINKS, MIN_CELLS_PER_JOINT};
use crate::arm::{ArmModel, MAX_LINKS};

/// A cell's grid coordinates: one index per joint (entries ≥ n are 0).
pub(super) type Cell = [usize; MAX_LINKS];

/// A joint configuration of the grid's arm (entries ≥ n are 0).
pub(super) type Joints = [f64; MAX_LINKS];

/// The detour's parameters and its grid over the joint torus (the parent module's doc).
#[derive(Clone, Debug)]
pub(super) struct JointGrid {
    /// The parameters.
    pub cfg: DetourConfig,
    /// Joints n of the arm.
    pub n: usize,
    /// λ_j: the distance from joint j to the farthest point outboard of it (m).
    pub lever: [f64; MAX_LINKS],
    /// Cells per joint, `ceil(2π λ_j / step)` (at least [`MIN_CELLS_PER_JOINT`]).
    pub dims: [usize; MAX_LINKS],
    /// The angle of one cell step of each joint (rad).
    pub delta: [f64; MAX_LINKS],
    /// Index strides of the cells' flat numbering (joint 0 fastest).
    pub stride: [usize; MAX_LINKS],
}

impl JointGrid {
    /// The grid for the links of `kinematics` and the parameters `cfg`.
    ///
    /// # Panics
    /// As [`Detour::new`](super::Detour::new).
    pub fn new(kinematics: &ArmModel, cfg: DetourConfig) -> Self {
        let n = kinematics.n_links();
        assert!(
            n <= DETOUR_MAX_LINKS,
            "a detour plans for at most {DETOUR_MAX_LINKS} links"
        );
        for (name, v) in [
            ("after", cfg.after),
            ("step", cfg.step),
            ("clearance", cfg.clearance),
            ("link_radius", cfg.link_radius),
            ("speed", cfg.speed),
            ("goal_tol", cfg.goal_tol),
        ] {
            assert!(v.is_finite() && v > 0.0, "{name} = {v} must be positive");
        }
        assert!(
            cfg.clearance >= CLEARANCE_MIN_STEPS * cfg.step,
            "clearance < step / 2"
        );
        let mut lever = [0.0; MAX_LINKS];
        let mut dims = [1usize; MAX_LINKS];
        let mut delta = [0.0; MAX_LINKS];
        for j in 0..n {
            lever[j] = kinematics.links()[j..n].iter().map(|l| l.length).sum();
            dims[j] = ((std::f64::consts::TAU * lever[j] / cfg.step).ceil() as usize)
                .max(MIN_CELLS_PER_JOINT);
            delta[j] = std::f64::consts::TAU / dims[j] as f64;
        }
        let mut stride = [1usize; MAX_LINKS];
        for j in 1..n {
            stride[j] = stride[j - 1] * dims[j - 1];
        }
        JointGrid {
            cfg,
            n,
            lever,
            dims,
            delta,
            stride,
        }
    }

    /// Cells in the grid.
    pub fn total(&self) -> usize {
        self.dims[..self.n].iter().product()
    }

    /// The grid coordinates of flat cell `c`.
    pub fn coords(&self, mut c: usize) -> Cell {
        let mut i = [0usize; MAX_LINKS];
        for (j, ij) in i.iter_mut().enumerate().take(self.n) {
            *ij = c % self.dims[j];
            c /= self.dims[j];
        }
        i
    }

    /// The flat number of cell `i`.
    pub fn index(&self, i: &Cell) -> usize {
        (0..self.n).map(|k| i[k] * self.stride[k]).sum()
    }

    /// The configuration of cell `i` of the grid anchored at `q` (cell 0).
    pub fn config(&self, q: &[f64], i: &Cell) -> Joints {
        let mut a = [0.0; MAX_LINKS];
        for j in 0..self.n {
            a[j] = q[j] + i[j] as f64 * self.delta[j];
        }
        a
    }

    /// Cell `i` moved one step of joint `j`, up or down (wrapping round the joint's circle).
    pub fn neighbour(&self, i: &Cell, j: usize, up: bool) -> Cell {
        let mut ni = *i;
        ni[j] = if up {
            (i[j] + 1) % self.dims[j]
        } else {
            (i[j] + self.dims[j] - 1) % self.dims[j]
        };
        ni
    }

    /// Σ_j λ_j |b_j − a_j|: a bound on how far any point of the arm moves between the two
    /// configurations along the straight joint-space segment (m).
    pub fn point_motion(&self, a: &[f64], b: &[f64]) -> f64 {
        (0..self.n)
            .map(|j| self.lever[j] * (b[j] - a[j]).abs())
            .sum()
    }
}
