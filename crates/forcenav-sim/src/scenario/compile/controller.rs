//! The `controller` stage of the compiler: the supervisor's configuration (the gains of
//! (6), (10) and the guards (33)), and the robot's controller, compiled once — the hybrid
//! controller of the point mass or of the arm (redundancy resolution (12)–(16)), or a
//! baseline — which every run clones.
//!
//! What it is not: the controllers themselves ([`forcenav_control`]); the run's state
//! ([`crate::run::State`]).

use forcenav_control::arm_control::ArmRobot;
use forcenav_control::baselines::{Baseline, Bug2, PotentialField, PotentialParams};
use forcenav_control::controller::MobileController;
use forcenav_control::field::{Field, FieldKind, KnownShape};
use forcenav_control::math::Vec2;
use forcenav_control::robot::{PointMass, Robot};
use forcenav_control::supervisor::{
    ContactRecovery, CurvatureCompensation, CycleBreak, ReArm, Reacquire, SlidePlane, SlideSpeed,
    SpeedTest, SupervisorConfig,
};
use forcenav_control::Controller;

use crate::scenario::arm::{check_arm_world, ArmSetup};
use crate::scenario::diagnostics::{positive, ScenarioError};
use crate::scenario::spec::{
    ControllerKindChoice, ControllerSpec, CurvatureChoice, CycleChoice, ReArmChoice,
    ReacquireChoice, RecoveryChoice, RobotKind, SlidePlaneChoice, SlideSpeedChoice, Spec,
    SpeedTestChoice,
};
use crate::world::contact::World;

/// How far (m) the tip of an arm's start configuration `q0` may be from `start`.
const START_TIP_TOL: f64 = 1e-6;

/// The robot's controller as compiled, before the first step ([`crate::scenario::Model`]'s
/// `controller`); a run clones it into its state.
// The point robot's variant is the common case: kept inline; the others are boxed.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
pub enum CompiledController {
    /// The hybrid controller of the point-mass robot.
    Point(MobileController<Field>),
    /// The hybrid controller of a planar manipulator: the supervisor on the tip and the arm's
    /// redundancy resolution, with its task-space inertia bounds already sampled.
    Arm(Box<Controller<ArmRobot, Field>>),
    /// A baseline controller (`controller.kind` other than `hybrid`) of the point mass.
    Baseline(Box<Baseline>),
    /// The hybrid controller of the point mass in space: it is [`crate::space::SpaceModel`]'s
    /// ([`crate::scenario::Model::space`]).
    Space,
}

/// The supervisor's options with their parameters: as selected by the scenario, or every
/// one as if it were selected.
#[derive(Clone, Copy, Debug)]
struct Options {
    re_arm: ReArm,
    contact_recovery: ContactRecovery,
    curvature: CurvatureCompensation,
    slide_speed: SlideSpeed,
    reacquire: Reacquire,
    cycles: CycleBreak,
}

/// Every option of `[controller]` with its parameters, whether selected or not.
fn every_option(c: &ControllerSpec) -> Options {
    Options {
        re_arm: ReArm::Dwell(c.dwell_time),
        contact_recovery: ContactRecovery::Robust {
            approach_speed: c.approach_speed,
            lost_timeout: c.lost_timeout,
            integral_limit: c.integral_limit,
            windup_floor: c.windup_floor,
        },
        curvature: CurvatureCompensation::Measured {
            window: c.curvature_window,
            max_accel: c.curvature_max_accel,
        },
        slide_speed: SlideSpeed::Adaptive {
            max_normal_accel: c.slide_max_normal_accel,
            window: c.slide_window,
            max_accel: c.slide_accel,
            min_nominal: c.slide_nominal_min,
        },
        reacquire: Reacquire::LastContact {
            gain: c.reacquire_gain,
            depth: c.reacquire_depth,
        },
        cycles: CycleBreak::FlipOnce {
            tol: c.cycle_tol,
            stall_time: c.cycle_stall_time,
            corner_memory: c.cycle_corner_memory,
        },
    }
}

/// The options `[controller]` selects, their parameters taken from `every`.
fn selected_options(c: &ControllerSpec, every: &Options) -> Options {
    Options {
        re_arm: match c.re_arm {
            ReArmChoice::AfterRelease => ReArm::AfterRelease,
            ReArmChoice::Immediate => ReArm::Immediate,
            ReArmChoice::Dwell => every.re_arm,
        },
        contact_recovery: match c.contact_recovery {
            RecoveryChoice::Robust => every.contact_recovery,
            RecoveryChoice::None => ContactRecovery::None,
        },
        curvature: match c.curvature {
            CurvatureChoice::Measured => every.curvature,
            CurvatureChoice::None => CurvatureCompensation::None,
        },
        slide_speed: match c.slide_speed {
            SlideSpeedChoice::Adaptive => every.slide_speed,
            SlideSpeedChoice::Constant => SlideSpeed::Constant,
        },
        reacquire: match c.reacquire {
            ReacquireChoice::LastContact => every.reacquire,
            ReacquireChoice::None => Reacquire::None,
        },
        cycles: match c.cycles {
            CycleChoice::Flip => every.cycles,
            CycleChoice::None => CycleBreak::None,
        },
    }
}

/// `cfg` with the options of `o`.
fn with_options(cfg: &SupervisorConfig, o: &Options) -> SupervisorConfig {
    SupervisorConfig {
        re_arm: o.re_arm,
        contact_recovery: o.contact_recovery,
        curvature: o.curvature,
        slide_speed: o.slide_speed,
        reacquire: o.reacquire,
        cycles: o.cycles,
        ..cfg.clone()
    }
}

/// The supervisor's configuration of the resolved spec `s`, with the contact threshold
/// `f_on`, the control period and the controller's model mass (its inertia bounds (m, m):
/// an arm's are set by [`compile_controller`]).
///
/// The controller's own rules (forcenav-control's `SupervisorConfig::validate`) are applied
/// to every key of the file: the parameters of an option that is not selected (the dwell of
/// `re_arm = "dwell"`, the robust recovery's, the curvature feed-forward's) are checked as if
/// it were.
pub(super) fn compile_supervisor(
    s: &Spec,
    f_on: f64,
    period: f64,
    model_mass: f64,
) -> Result<SupervisorConfig, ScenarioError> {
    let c = &s.controller;
    let speed_test = match c.speed_test {
        SpeedTestChoice::Simplified => SpeedTest::Simplified,
        SpeedTestChoice::Strict => SpeedTest::Strict,
        SpeedTestChoice::Lyapunov => SpeedTest::Lyapunov,
    };
    let every = every_option(c);
    let selected = selected_options(c, &every);
    if c.slide_planes == Some(0) {
        return Err(ScenarioError::invalid(
            "controller.slide_planes",
            "controller.slide_planes must be at least 1 (the slide planes explored in space)",
        ));
    }
    let supervisor = SupervisorConfig {
        period,
        k_d_free: c.k_d_free,
        k_d_contact: c.k_d_contact,
        k_f: c.k_f,
        k_i: c.k_i,
        f_d: c.f_d,
        v_d_ratio: c.v_d_ratio,
        v_min: c.v_min,
        f_on,
        detect_samples: s.sensor.detect_samples,
        speed_test,
        re_arm: selected.re_arm,
        contact_recovery: selected.contact_recovery,
        curvature: selected.curvature,
        slide_speed: selected.slide_speed,
        reacquire: selected.reacquire,
        cycles: selected.cycles,
        tie_tol: c.tie_tol,
        default_slide_sign: c.default_slide_sign,
        slide_plane: match c.slide_plane.unwrap_or_default() {
            SlidePlaneChoice::Hit => SlidePlane::Hit {
                planes: c.slide_planes.unwrap_or(16),
                loop_tol: s.sim.loop_tol,
            },
            SlidePlaneChoice::Follow => SlidePlane::Follow,
        },
        stiffness: c.model_stiffness.unwrap_or(s.world.stiffness),
        inertia_bounds: (model_mass, model_mass),
    };
    for cfg in [&supervisor, &with_options(&supervisor, &every)] {
        cfg.validate()
            .map_err(|e| crate::scenario::config_keys::scenario_error(&e))?;
    }
    Ok(supervisor)
}

/// The baseline controller of `controller.kind`, or `None` for the hybrid controller.
pub(super) fn compile_baseline(
    s: &Spec,
    field: &Field,
    supervisor: &SupervisorConfig,
    known_map: Vec<KnownShape>,
    start: Vec2,
    model_mass: f64,
) -> Result<Option<Baseline>, ScenarioError> {
    let c = &s.controller;
    if c.kind == ControllerKindChoice::Hybrid {
        return Ok(None);
    }
    if s.robot.kind != RobotKind::PointMass {
        return Err(ScenarioError::invalid(
            "controller.kind",
            format!(
                "controller.kind = \"{}\" drives the point mass only (robot.kind = \"point_mass\")",
                c.kind
            ),
        ));
    }
    if field.kind != FieldKind::Quadratic {
        return Err(ScenarioError::invalid(
            "controller.kind",
            format!(
                "controller.kind = \"{}\" heads for the goal on the quadratic φ: it needs field.kind = \"quadratic\"",
                c.kind
            ),
        ));
    }
    if s.field.learn_touched {
        return Err(ScenarioError::invalid(
            "field.learn_touched",
            "learning touched points is an experiment of the hybrid controller (controller.kind = \"hybrid\")",
        ));
    }
    Ok(Some(match c.kind {
        ControllerKindChoice::Hybrid => unreachable!("returned above"),
        ControllerKindChoice::Bug2 => {
            positive("controller.bug2_band", c.bug2_band)?;
            Baseline::Bug2(Bug2::new(
                model_mass,
                field.clone(),
                supervisor.clone(),
                start,
                c.bug2_band,
            ))
        }
        ControllerKindChoice::PotentialField => {
            positive("controller.pf_gain", c.pf_gain)?;
            positive("controller.pf_influence", c.pf_influence)?;
            Baseline::PotentialField(PotentialField::new(
                known_map,
                field.goal,
                PotentialParams {
                    scale: field.scale,
                    gain: c.pf_gain,
                    influence: c.pf_influence,
                    k_d: supervisor.k_d_free,
                },
                model_mass,
                supervisor.clone(),
            ))
        }
    }))
}

/// The robot's controller over the finished `field`: the `baseline` when there is one, else
/// the hybrid controller of the point mass (model mass `model_mass`) or of the arm `arm`.
/// For an arm, first its checks against the world (its start configuration's tip at
/// `start`, [`check_arm_world`] with the goal), then the arm controller is built; the
/// `supervisor` the model keeps gets the task-space inertia bounds that controller sampled
/// (the stability monitor and `forcenav check` read them there), not the point mass's (m, m).
pub(super) fn compile_controller(
    baseline: Option<Baseline>,
    arm: Option<&ArmSetup>,
    field: &Field,
    supervisor: &mut SupervisorConfig,
    world: &World,
    (start, goal): (Vec2, Vec2),
    model_mass: f64,
) -> Result<CompiledController, ScenarioError> {
    if let Some(b) = baseline {
        return Ok(CompiledController::Baseline(Box::new(b)));
    }
    let Some(a) = arm else {
        return Ok(CompiledController::Point(Controller::new(
            PointMass { mass: model_mass },
            field.clone(),
            supervisor.clone(),
        )));
    };
    let tip = a.kinematics.tip_position(&a.q0);
    if (tip - start).norm() > START_TIP_TOL {
        return Err(ScenarioError::invalid(
            "start",
            format!(
                "start ({}, {}) is not the tip of robot.arm.q0, which is at ({}, {})",
                start.x, start.y, tip.x, tip.y
            ),
        ));
    }
    check_arm_world(a, world, goal)?;
    let robot = ArmRobot::with_supervisor(
        a.kinematics.clone(),
        a.dynamics.clone(),
        a.params.clone(),
        supervisor,
        &field.obstacles,
    );
    supervisor.inertia_bounds = robot.inertia_bounds();
    let controller = Controller::new(robot, field.clone(), supervisor.clone());
    Ok(CompiledController::Arm(Box::new(controller)))
}
