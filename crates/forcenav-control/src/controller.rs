//! The controller a robot's loop calls: supervisor + navigation field + robot model.
//!
//! [`Controller::step`] takes (time, own state, force-sensor reading) and returns the
//! actuator command. Everything it needs is allocated when it is built; a step allocates
//! nothing.
//!
//! What it is not: it never sees the world's geometry, integrates no plant and decides no
//! termination; the laws, guards and robot models it composes live in their own modules.

use crate::field::NavigationField;
use crate::math::VecN;
use crate::robot::{PointMass, Robot, TaskState};
use crate::supervisor::{StepInfo, Supervisor, SupervisorConfig};

/// The hybrid velocity/force controller of Palejiya & Tanner, for robot `R` over field `F`.
///
/// ```
/// use forcenav_control::controller::Controller;
/// use forcenav_control::field::Field;
/// use forcenav_control::math::vec2;
/// use forcenav_control::robot::{PointMass, TaskState};
/// use forcenav_control::supervisor::SupervisorConfig;
///
/// let field = Field::quadratic(vec2(0.37, 0.6), 1.0);
/// let mut ctl = Controller::new(PointMass { mass: 1.0 }, field, SupervisorConfig::example());
/// let state = TaskState { x: vec2(0.6, 0.25), v: vec2(0.0, 0.0) };
/// let u = ctl.step(0.0, &state, vec2(0.0, 0.0)); // force command (N)
/// assert!(u.x < 0.0 && u.y > 0.0); // toward the goal
/// ```
#[derive(Clone, Debug)]
pub struct Controller<R: Robot<D>, F: NavigationField<D>, const D: usize = 2> {
    robot: R,
    field: F,
    supervisor: Supervisor<D>,
}

impl<R: Robot<D>, F: NavigationField<D>, const D: usize> Controller<R, F, D> {
    /// Builds a controller. The supervisor's inertia bounds are the robot's:
    /// [`SupervisorConfig::inertia_bounds`] is set to [`Robot::inertia_bounds`] of `robot`
    /// (whatever `cfg` held there is not used; [`Controller::supervisor`] shows the
    /// configuration in force).
    pub fn new(robot: R, field: F, mut cfg: SupervisorConfig) -> Self {
        cfg.inertia_bounds = robot.inertia_bounds();
        Controller {
            robot,
            field,
            supervisor: Supervisor::new(cfg),
        }
    }

    /// One control sample: own state and the force-sensor reading `f` (the force the robot
    /// exerts on the obstacle, world frame, N). Returns the actuator command.
    pub fn step(&mut self, t: f64, state: &R::State, f: VecN<D>) -> R::Command {
        let TaskState { x, v } = self.robot.task_state(state);
        let info = self.supervisor.step(t, x, v, f, &self.field);
        self.robot.command(t, state, &info, f)
    }

    /// What the last step decided (mode, guard terms, φ, η, τ, u_s).
    pub fn info(&self) -> Option<&StepInfo<D>> {
        self.supervisor.last()
    }

    /// The supervisor (mode, current episode).
    pub fn supervisor(&self) -> &Supervisor<D> {
        &self.supervisor
    }

    /// The navigation field.
    pub fn field(&self) -> &F {
        &self.field
    }

    /// The navigation field, mutable: for experiments that change the known map during a run
    /// (then φ(x_e) < φ(x_h) of the guard compares two different fields).
    pub fn field_mut(&mut self) -> &mut F {
        &mut self.field
    }

    /// The robot model.
    pub fn robot(&self) -> &R {
        &self.robot
    }

    /// The robot model, mutable: e.g. to seed an arm's touched-point memory
    /// ([`ArmRobot::touched_mut`](crate::arm_control::ArmRobot::touched_mut)) from a prior run.
    pub fn robot_mut(&mut self) -> &mut R {
        &mut self.robot
    }

    /// Back to the initial state for a new run.
    pub fn reset(&mut self) {
        self.supervisor.reset();
        self.robot.reset();
    }
}

/// The mobile robot's controller.
pub type MobileController<F, const D: usize = 2> = Controller<PointMass, F, D>;

impl<F: NavigationField<D>, const D: usize> Controller<PointMass, F, D> {
    /// Convenience for the point mass: step with position and velocity directly.
    pub fn step_xy(&mut self, t: f64, x: VecN<D>, v: VecN<D>, f: VecN<D>) -> VecN<D> {
        self.step(t, &TaskState { x, v }, f)
    }
}
