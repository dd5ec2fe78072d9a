//! Robot models: how the task-space input u_s of (2) becomes an actuator command.
//!
//! The laws and the supervisor work on task-space quantities only (position, velocity and
//! contact force in the plane). A [`Robot`] says what its task point is and how to realise
//! u_s with the feedback-linearising input (3), u = M u_s + C ẋ + G + f. The point-mass
//! mobile robot is [`PointMass`]; the manipulator implements the same trait for its tip.
//!
//! Not here: the plant's true dynamics (the simulator integrates those) — a robot model is the
//! controller's *belief*, and may be wrong (Table 3).

use crate::math::VecN;
use crate::supervisor::StepInfo;

/// Task-space state of a robot's task point: position x and velocity ẋ of (1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskState<const D: usize = 2> {
    /// Position (m).
    pub x: VecN<D>,
    /// Velocity (m/s).
    pub v: VecN<D>,
}

/// A robot model the hybrid controller can drive.
pub trait Robot<const D: usize = 2> {
    /// What the robot's own sensors report (positions, velocities, joint encoders).
    type State;
    /// What its actuators take (a force, joint torques).
    type Command;
    /// The task point's position and velocity, from the robot's own state.
    fn task_state(&self, state: &Self::State) -> TaskState<D>;
    /// Lower and upper bounds on the eigenvalues of the task-space inertia M (kg), used by the
    /// strict speed test (30)/(33b).
    fn inertia_bounds(&self) -> (f64, f64);
    /// Realise the supervisor's decision `info` (its u_s, mode, frame) with measured force
    /// `f` at time `t`. Must not allocate.
    fn command(
        &mut self,
        t: f64,
        state: &Self::State,
        info: &StepInfo<D>,
        f: VecN<D>,
    ) -> Self::Command;
    /// Clear any internal state (integrators) for a new run.
    fn reset(&mut self) {}
}

/// The point-mass mobile robot of Sec. 6.1: M = m·I, C = 0, G = 0, so (3) reads
/// u = m u_s + f with f the *measured* force (noise included, paper-notes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointMass {
    /// Mass the controller believes (kg).
    pub mass: f64,
}

impl<const D: usize> Robot<D> for PointMass {
    type State = TaskState<D>;
    type Command = VecN<D>;
    fn task_state(&self, state: &TaskState<D>) -> TaskState<D> {
        *state
    }
    fn inertia_bounds(&self) -> (f64, f64) {
        (self.mass, self.mass)
    }
    fn command(&mut self, _t: f64, _s: &TaskState<D>, info: &StepInfo<D>, f: VecN<D>) -> VecN<D> {
        self.mass * info.u_s + f
    }
}
