//! Everything that changes during a run: [`State`] (plant state, the robot's controller,
//! the sensor stream, the run's log and counters) and the manipulator's part of it.
//!
//! What it is not: the stepping is in [`super::step`](mod@super::step); the immutable model,
//! which holds the compiled controller a run starts from, in [`crate::scenario::Model`].

use std::collections::VecDeque;

use forcenav_control::arm::MAX_LINKS;
use forcenav_control::arm_control::ArmRobot;
use forcenav_control::controller::MobileController;
use forcenav_control::field::Field;
use forcenav_control::learning::FieldLearning;
use forcenav_control::math::{Dim, VecN};
use forcenav_control::supervisor::{Cycle, Episode, Exploration, Mode, StepInfo};
use forcenav_control::Controller;

use super::observe::RunLog;
use crate::record::{SwitchRecord, Termination};
use crate::scenario::{ArmSetup, CompiledController, Model};
use crate::space::{cast, cast_episode, cast_info, FieldOf, ShapeOf, TaskSpace};
use crate::world::arm_plant::ArmPlant;
use crate::world::contact::{ContactSample, World};
use crate::world::sensor::ForceSensor;

/// The manipulator's part of a run's state.
#[derive(Clone, Debug)]
pub struct ArmSim {
    /// The robot's controller.
    pub controller: Controller<ArmRobot, Field>,
    /// The true arm.
    pub plant: ArmPlant,
    /// Joint angles (rad).
    pub q: [f64; MAX_LINKS],
    /// Joint rates (rad/s).
    pub qd: [f64; MAX_LINKS],
    /// Torques held over the current period (N·m).
    pub tau: [f64; MAX_LINKS],
    /// One record per (link, obstacle) pair, row-major: the contacts the sensor cannot see.
    pub unsensed: Vec<UnsensedPair>,
    /// Largest joint rate seen (rad/s).
    pub max_joint_rate: f64,
    /// The safety record's peaks and broken limits.
    pub safety: ArmSafety,
    /// The actuator and safety limits (`[robot.arm]`).
    pub limits: crate::scenario::arm::ArmLimits,
}

/// What the safety record of an arm run has seen so far (summary.json's `safety`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ArmSafety {
    /// Largest |θ̇_j| per joint at the control samples (rad/s).
    pub peak_rate: [f64; MAX_LINKS],
    /// Largest commanded |τ_j| per joint, before saturation (N·m).
    pub peak_torque: [f64; MAX_LINKS],
    /// Control periods with some joint's torque saturated.
    pub saturated_periods: u64,
    /// Largest true tip force over plant substeps (N).
    pub peak_tip_force: f64,
    /// Deepest unsensed link penetration over plant substeps (m).
    pub max_link_penetration: f64,
    /// The limits broken so far, each once, in order.
    pub broken: Vec<&'static str>,
}

impl ArmSafety {
    /// Notes that limit `what` was broken (once).
    pub fn broke(&mut self, what: &'static str) {
        if !self.broken.contains(&what) {
            self.broken.push(what);
        }
    }
}

/// What one (link, obstacle) pair of an arm did that the tip sensor could not see.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnsensedPair {
    /// Deepest penetration (m).
    pub max_penetration: f64,
    /// Start of the control period in which it was deepest (s); NaN if never touched.
    pub t_max: f64,
    /// First and last control periods with contact (s); NaN if never touched.
    pub t_first: f64,
    /// See `t_first`.
    pub t_last: f64,
    /// Total time in contact (s), counted in control periods.
    pub contact_time: f64,
}

impl Default for UnsensedPair {
    fn default() -> Self {
        UnsensedPair {
            max_penetration: 0.0,
            t_max: f64::NAN,
            t_first: f64::NAN,
            t_last: f64::NAN,
            contact_time: 0.0,
        }
    }
}

impl ArmSim {
    /// The arm `setup` at rest in its start configuration, driven by a clone of the compiled
    /// `controller`, in a world of `obstacles` obstacles.
    fn new(controller: &Controller<ArmRobot, Field>, setup: &ArmSetup, obstacles: usize) -> ArmSim {
        let mut q = [0.0; MAX_LINKS];
        q[..setup.q0.len()].copy_from_slice(&setup.q0);
        ArmSim {
            controller: controller.clone(),
            plant: ArmPlant::new(
                setup.true_model.clone(),
                setup.link_radius,
                setup.sample_spacing,
            ),
            q,
            qd: [0.0; MAX_LINKS],
            tau: [0.0; MAX_LINKS],
            unsensed: vec![UnsensedPair::default(); setup.q0.len() * obstacles],
            max_joint_rate: 0.0,
            safety: ArmSafety::default(),
            limits: setup.limits.clone(),
        }
    }

    /// Deepest unsensed penetration of each link over all obstacles (m), from
    /// [`ArmSim::unsensed`].
    pub fn link_max_penetration(&self) -> Vec<f64> {
        let k = self.unsensed.len() / self.plant.n().max(1);
        (0..self.plant.n())
            .map(|j| {
                self.unsensed[j * k..(j + 1) * k]
                    .iter()
                    .map(|u| u.max_penetration)
                    .fold(0.0, f64::max)
            })
            .collect()
    }
}

impl UnsensedPair {
    /// Adds one control period starting at `t` whose deepest penetration was `p` (0: none).
    pub fn record(&mut self, t: f64, period: f64, p: f64) {
        if p <= 0.0 {
            return;
        }
        if self.t_first.is_nan() {
            self.t_first = t;
        }
        self.t_last = t;
        self.contact_time += period;
        if p > self.max_penetration {
            self.max_penetration = p;
            self.t_max = t;
        }
    }
}

/// The robot being simulated and its controller.
// The point robot's variant is the hot, common case: kept inline; the arm's is boxed.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
pub enum RobotSim<const D: usize = 2>
where
    Dim<D>: TaskSpace<D>,
{
    /// The point-mass mobile robot (in the plane or in space).
    Point(MobileController<FieldOf<D>, D>),
    /// A planar manipulator (boxed: it carries its workspaces).
    Arm(Box<ArmSim>),
    /// The point mass driven by a baseline controller (`controller.kind`; boxed).
    Baseline(Box<forcenav_control::baselines::Baseline>),
}

impl<const D: usize> RobotSim<D>
where
    Dim<D>: TaskSpace<D>,
{
    /// What the supervisor decided at the last sample (None before the first).
    pub fn info(&self) -> Option<StepInfo<D>> {
        match self {
            RobotSim::Point(c) => c.info().copied(),
            RobotSim::Arm(a) => a.controller.info().map(cast_info),
            RobotSim::Baseline(b) => b.info().map(cast_info),
        }
    }

    /// The supervisor's current contact episode (None in free mode).
    pub fn episode(&self) -> Option<Episode<D>> {
        match self {
            RobotSim::Point(c) => c.supervisor().episode().copied(),
            RobotSim::Arm(a) => a.controller.supervisor().episode().map(cast_episode),
            RobotSim::Baseline(b) => b.supervisor().episode().map(cast_episode),
        }
    }

    /// The cycle the supervisor could not break, as (t, hit point, (φ first, φ now), hits in
    /// all) ([`forcenav_control::supervisor::Cycle`]).
    pub fn cycle(&self) -> Option<(f64, VecN<D>, (f64, f64), usize)> {
        let planar = |c: &Cycle| (c.t, cast(&c.x_hit), c.phi, c.hits);
        match self {
            RobotSim::Point(p) => p
                .supervisor()
                .cycle()
                .map(|c| (c.t, c.x_hit, c.phi, c.hits)),
            RobotSim::Arm(a) => a.controller.supervisor().cycle().map(planar),
            RobotSim::Baseline(b) => b.supervisor().cycle().map(planar),
        }
    }

    /// What the point robot has explored of the surface in space (paper-notes §2.20); nothing
    /// in the plane.
    pub fn exploration(&self) -> Exploration {
        match self {
            RobotSim::Point(p) => p.supervisor().exploration(),
            RobotSim::Arm(_) | RobotSim::Baseline(_) => Exploration::default(),
        }
    }

    /// The arm, for arm runs.
    pub fn arm(&self) -> Option<&ArmSim> {
        match self {
            RobotSim::Arm(a) => Some(a),
            RobotSim::Point(_) | RobotSim::Baseline(_) => None,
        }
    }
}

impl RobotSim {
    /// The planar supervisor (of the point robot, the arm's tip or the baseline).
    pub fn supervisor(&self) -> &forcenav_control::Supervisor {
        match self {
            RobotSim::Point(c) => c.supervisor(),
            RobotSim::Arm(a) => a.controller.supervisor(),
            RobotSim::Baseline(b) => b.supervisor(),
        }
    }
}

/// Everything that changes during a run.
#[derive(Clone, Debug)]
pub struct State<const D: usize = 2>
where
    Dim<D>: TaskSpace<D>,
{
    /// Control step index k (t = k / rate).
    pub k: u64,
    /// Position (m).
    pub x: VecN<D>,
    /// Velocity (m/s).
    pub v: VecN<D>,
    /// The robot and its controller.
    pub controller: RobotSim<D>,
    pub(super) sensor: ForceSensor<D>,
    pub(super) zeno: VecDeque<f64>,
    /// The point robot's contact at (x, ẋ) when known: (x, ẋ, contact), from the last
    /// integration's end or this period's sensor read ([`State::point_contact`]).
    pub(super) boundary: Option<(VecN<D>, VecN<D>, ContactSample<D>)>,
    /// Peak penetration over plant substeps (m).
    pub max_penetration: f64,
    /// Peak true contact force over plant substeps (N).
    pub max_force: f64,
    /// First time the convergence condition held (s).
    pub t_converged: Option<f64>,
    /// Termination cause and a sentence explaining it, once the run has ended.
    pub termination: Option<(Termination, String)>,
    /// The run's log: episodes, mode switches and the counters of the summary.
    pub log: RunLog<D>,
    /// The field-learning experiment's memory (unused unless `field.learn_touched`).
    pub learning: FieldLearning,
    /// The stall detector's reference: the time and φ of the last progress (s, φ).
    pub(super) stall_ref: (f64, f64),
    /// An arm's stall reference: the tip's position at the last progress (m; NaN before the
    /// first sample).
    pub(super) stall_x: VecN<D>,
}

impl State {
    /// The initial state of a planar `model`: at rest at the start, free mode, with a clone of
    /// the model's compiled controller.
    pub fn new(model: &Model) -> State {
        State::new_in(model)
    }
}

impl<const D: usize> State<D>
where
    Dim<D>: TaskSpace<D>,
{
    /// [`State::new`] in dimension D: D = 3 for a model of a 3-D scenario ([`Model::dim`]).
    pub fn new_in(model: &Model) -> Self {
        let start = <Dim<D> as TaskSpace<D>>::start(model);
        let point = <Dim<D> as TaskSpace<D>>::point(model);
        let controller = match &model.controller {
            CompiledController::Point(_) | CompiledController::Space => RobotSim::Point(
                point
                    .expect("the model's point controller is compiled for its dimension")
                    .clone(),
            ),
            CompiledController::Baseline(b) => RobotSim::Baseline(b.clone()),
            CompiledController::Arm(c) => {
                let arm = model
                    .arm
                    .as_ref()
                    .expect("an arm controller is compiled with its arm");
                RobotSim::Arm(Box::new(ArmSim::new(c, arm, model.world.obstacles.len())))
            }
        };
        let cap = if model.zeno_rate > 0.0 {
            (model.zeno_rate * model.zeno_window).ceil() as usize + 2
        } else {
            0
        };
        State {
            k: 0,
            x: start,
            v: VecN::<D>::zeros(),
            controller,
            sensor: ForceSensor::with_params(
                <Dim<D> as TaskSpace<D>>::sensor(model),
                model.period,
                model.seed,
            ),
            boundary: None,
            zeno: VecDeque::with_capacity(cap.min(1 << 20)),
            max_penetration: 0.0,
            max_force: 0.0,
            t_converged: None,
            termination: None,
            log: RunLog::new(SwitchRecord {
                t: 0.0,
                to: Mode::Free,
                x: start,
                v: VecN::<D>::zeros(),
                phi: forcenav_control::NavigationField::phi(
                    <Dim<D> as TaskSpace<D>>::field(model),
                    start,
                ),
                f_true: 0.0,
                eta: VecN::<D>::zeros(),
                tau: VecN::<D>::zeros(),
                v_d: 0.0,
            }),
            learning: FieldLearning::new(
                model.spec.field.learn_spacing,
                model.spec.field.learn_d,
                model.world.workspace_radius,
            ),
            stall_ref: (0.0, f64::INFINITY),
            stall_x: VecN::<D>::repeat(f64::NAN),
        }
    }

    /// Current time t_k (s).
    pub fn time(&self, model: &Model) -> f64 {
        self.k as f64 / model.rate
    }

    /// The point robot's contact with `world` at (x, ẋ): the one already known for this very
    /// state (bit for bit: the end of the last integration, which the sensor then reads and the
    /// next integration starts from), else a fresh query, remembered. The contact is a pure
    /// function of (x, ẋ), so the result is the query's, bit for bit, either way.
    pub(super) fn point_contact(&mut self, world: &World<ShapeOf<D>, D>) -> ContactSample<D> {
        let same = |a: VecN<D>, b: VecN<D>| {
            a.iter()
                .zip(b.iter())
                .all(|(p, q)| p.to_bits() == q.to_bits())
        };
        match self.boundary {
            Some((x, v, c)) if same(x, self.x) && same(v, self.v) => c,
            _ => {
                let c = world.contact(self.x, self.v);
                self.boundary = Some((self.x, self.v, c));
                c
            }
        }
    }
}
