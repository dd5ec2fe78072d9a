//! Baseline navigation controllers behind the same interface, sensor and physics as the hybrid
//! controller, for `forcenav bench-nav`: [`Bug2`] (Lumelsky & Stepanov 1987) and a Khatib
//! potential field on a known map ([`PotentialField`], Khatib 1986).
//!
//! Both take what [`crate::controller::Controller`] takes at each control sample — time, own
//! position and velocity, the force-sensor reading — and return the actuator force of the
//! point mass, with a [`StepInfo`] for the run's log. [`Baseline`] is the static dispatch
//! over them; a step allocates nothing.
//!
//! What it is not: the paper's controller (that is [`crate::controller`]); and the potential
//! field is an *oracle* baseline: its map is the true world copied into the scenario's
//! `field.known` by whoever built the scenario (the benchmark), data the controller owns, but
//! data no touch-based robot has.

pub mod bug2;
pub mod potential;

pub use bug2::Bug2;
pub use potential::{PotentialField, PotentialParams};

use crate::math::Vec2;
use crate::supervisor::{Episode, StepInfo, Supervisor};

/// One of the baseline controllers (static dispatch).
#[derive(Clone, Debug)]
pub enum Baseline {
    /// Bug2 with the contact law's force-regulated sliding.
    Bug2(Bug2),
    /// Khatib's potential field over the known map (the oracle baseline).
    PotentialField(PotentialField),
}

impl Baseline {
    /// One control sample: position `x`, velocity `v`, measured force `f` (the force the
    /// robot exerts on the obstacle, N). Returns the actuator force (N).
    pub fn step_xy(&mut self, t: f64, x: Vec2, v: Vec2, f: Vec2) -> Vec2 {
        match self {
            Baseline::Bug2(b) => b.step_xy(t, x, v, f),
            Baseline::PotentialField(p) => p.step_xy(t, x, v, f),
        }
    }

    /// What the last step decided.
    pub fn info(&self) -> Option<&StepInfo> {
        match self {
            Baseline::Bug2(b) => b.info(),
            Baseline::PotentialField(p) => p.info(),
        }
    }

    /// The supervisor whose mode and episode the run's log reads: Bug2's own; the potential
    /// field's is never stepped (it stays in free mode with no episode) and holds the
    /// scenario's configuration.
    pub fn supervisor(&self) -> &Supervisor {
        match self {
            Baseline::Bug2(b) => b.supervisor(),
            Baseline::PotentialField(p) => p.supervisor(),
        }
    }

    /// The open contact episode, if any.
    pub fn episode(&self) -> Option<&Episode> {
        self.supervisor().episode()
    }

    /// The baseline's name as in `controller.kind`.
    pub fn name(&self) -> &'static str {
        match self {
            Baseline::Bug2(_) => "bug2",
            Baseline::PotentialField(_) => "potential_field",
        }
    }
}
