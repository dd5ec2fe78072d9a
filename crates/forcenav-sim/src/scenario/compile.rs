//! [`Spec::compile`]: validation of every value and the build of the immutable [`Model`] the
//! simulator steps. Errors name the field by its dotted path (`world.stiffness`).
//!
//! The compiler runs one stage per element of the file, each in its own submodule and each
//! returning a typed part that [`Spec::compile_in`] assembles into the [`Model`]:
//!
//! | stage | what |
//! |---|---|
//! | `sim` | `sim.control_rate` first (the arm's observer is checked against it), then the substeps, horizon and termination thresholds |
//! | `robot` | `robot.kind`, the masses and `[robot.arm]` (through [`super::arm`]) |
//! | `world` | the true world: its values, its shapes, and the start and goal in its free space |
//! | `field` | the navigation function φ of (4)/(5): its known obstacles, κ (tuned when `auto`) and the speed-limit reshape |
//! | `sensor` | the force sensor's noise model and the contact threshold f_on |
//! | `controller` | the supervisor's configuration, and the robot's controller compiled once: the hybrid one (point mass or arm) or a baseline |
//!
//! The stages run in the order of the checks a scenario meets (the first invalid value
//! found is the one reported), which is the order of the calls in [`Spec::compile_in`].
//!
//! What it is not: it runs nothing; the run loop is [`crate::run`](mod@crate::run).

mod controller;
mod field;
mod robot;
mod sensor;
mod sim;
mod space;
mod world;

pub use controller::CompiledController;

use forcenav_control::baselines::Baseline;
use forcenav_control::field::Field;
use forcenav_control::math::Vec2;
use forcenav_control::supervisor::SupervisorConfig;

use super::arm::ArmSetup;
use super::diagnostics::ScenarioError;
use super::spec::{KappaSpec, Spec};

/// The compiled, validated scenario: everything the simulator needs, immutable during a run.
/// One `&Model` can be shared by many runs on many threads (it is `Send + Sync`).
#[derive(Clone, Debug)]
pub struct Model {
    /// The κ search, when the scenario set `kappa = "auto"`.
    pub kappa_tuning: Option<forcenav_control::field::analysis::KappaTuning>,
    /// The robot's controller as built before the first step: the hybrid controller of the
    /// point mass or of the arm, or the baseline of `controller.kind`. Each run clones it.
    pub controller: CompiledController,
    /// The manipulator, for arm scenarios.
    pub arm: Option<ArmSetup>,
    /// The spec with every default resolved (what `forcenav show` prints).
    pub spec: Spec,
    /// Start position (m).
    pub start: Vec2,
    /// Goal (m).
    pub goal: Vec2,
    /// True mass (kg).
    pub mass: f64,
    /// Mass the controller's model uses (kg).
    pub model_mass: f64,
    /// The true world.
    pub world: crate::world::contact::World,
    /// The robot's navigation function.
    pub field: Field,
    /// Supervisor configuration; for an arm, with the task-space inertia bounds of the
    /// compiled arm controller.
    pub supervisor: SupervisorConfig,
    /// Sensor model.
    pub sensor: crate::world::sensor::SensorParams,
    /// Control period T = 1/control_rate (s).
    pub period: f64,
    /// Control rate (Hz); t_k = k / rate exactly.
    pub rate: f64,
    /// Plant substeps per control period: `sim.plant_substeps`, or `sim.plant_rate /
    /// sim.control_rate` when the scenario gives the plant rate.
    pub substeps: u32,
    /// Number of control steps to the horizon.
    pub steps: u64,
    /// Seed of the noise stream.
    pub seed: u64,
    /// Stop at convergence.
    pub stop_at_convergence: bool,
    /// Zeno threshold: switches per second (0 = off).
    pub zeno_rate: f64,
    /// Zeno window (s).
    pub zeno_window: f64,
    /// Convergence distance (m).
    pub converge_tol: f64,
    /// Loop-closure distance (m), 0 = off.
    pub loop_tol: f64,
    /// Speed beyond which the run is `diverged` (m/s).
    pub max_speed: f64,
    /// Convergence speed (m/s).
    pub converge_speed: f64,
    /// The spatial part of a 3-D scenario (start, goal, world, field, sensor, controller);
    /// `None` in the plane, where those are the fields above. In space the planar fields
    /// above hold the projection of start and goal on z = 0, an empty planar world, and the
    /// quadratic planar field: read [`Model::dim`] and this.
    pub space: Option<Box<crate::space::SpaceModel>>,
}

// A sweep shares one `&Model` across its threads: a field that is not `Send + Sync` is a
// compile error here.
const _: fn() = || {
    fn shared<T: Send + Sync>() {}
    shared::<Model>();
};

impl Model {
    /// The task space's dimension: 3 for a scenario in space, 2 in the plane.
    pub fn dim(&self) -> usize {
        if self.space.is_some() {
            3
        } else {
            2
        }
    }

    /// The baseline controller (`controller.kind` other than `hybrid`), if the scenario
    /// selects one.
    pub fn baseline(&self) -> Option<&Baseline> {
        match &self.controller {
            CompiledController::Baseline(b) => Some(b),
            CompiledController::Point(_)
            | CompiledController::Arm(_)
            | CompiledController::Space => None,
        }
    }
}

impl Spec {
    /// Validates the spec and builds the [`Model`]; a relative `robot.arm.urdf` is read from
    /// the working directory (see [`Spec::compile_in`] for a scenario read from a file).
    pub fn compile(&self) -> Result<Model, ScenarioError> {
        self.compile_in(None)
    }

    /// [`Spec::compile`] for a scenario read from a file in directory `base_dir`: a relative
    /// `robot.arm.urdf` is resolved against `base_dir`, as URDF and MJCF tools resolve the
    /// files a model names; an absolute path is used as is. `None` (a built-in scenario, or
    /// text without a file) resolves against the working directory.
    pub fn compile_in(&self, base_dir: Option<&std::path::Path>) -> Result<Model, ScenarioError> {
        // On the spec as given, before its defaults and preset are resolved.
        sensor::check_threshold_given_once(&self.sensor)?;
        let s = self.resolved();
        let dim = space::dimension(&s)?;
        if dim == 3 {
            space::check_space(&s)?;
        }
        // Before the robot: the arm's observer is checked against the control rate.
        sim::check_control_rate(s.sim.control_rate)?;
        let robot = robot::compile_robot(&s, base_dir)?;
        let planar_world = (dim == 2).then_some(&s.world);
        if let Some(w) = planar_world {
            world::check_world(w)?;
        } else {
            world::check_world_values(&s.world)?;
        }
        let terms = field::compile_field_terms(&s)?;
        let sensor = sensor::compile_sensor(&s.sensor, dim)?;
        let timing = sim::compile_sim(&s.sim, self.sim.plant_substeps)?;
        // In space the planar world is empty (the world is the SpaceModel's).
        let world = match planar_world {
            Some(w) => world::build_world(w),
            None => world::build_world(&crate::scenario::spec::WorldSpec {
                obstacles: Vec::new(),
                ..s.world.clone()
            }),
        };
        let (start, goal) = (space::projected(&s.start), space::projected(&s.goal));
        if dim == 2 {
            world::check_endpoints(&world, start, goal, robot.arm.is_some())?;
        }
        let kappa_auto = terms.kappa_auto;
        let mut field = field::build_field(&s, goal, terms.kind, terms.known);
        let mut supervisor =
            controller::compile_supervisor(&s, sensor.f_on, timing.period, robot.model_mass)?;
        let kappa_tuning = field::tune_field(&mut field, &s, kappa_auto)?;
        let baseline = controller::compile_baseline(
            &s,
            &field,
            &supervisor,
            terms.known_map,
            start,
            robot.model_mass,
        )?;
        let controller = controller::compile_controller(
            baseline,
            robot.arm.as_ref(),
            &field,
            &mut supervisor,
            &world,
            (start, goal),
            robot.model_mass,
        )?;
        let (controller, space) = if dim == 3 {
            let m = space::build_space(&s, &field, &sensor.params, &supervisor, robot.model_mass)?;
            (CompiledController::Space, Some(Box::new(m)))
        } else {
            (controller, None)
        };
        let mut spec = s.clone();
        if kappa_auto {
            spec.field.kappa = KappaSpec::Value(field.kappa);
        }
        Ok(Model {
            kappa_tuning,
            controller,
            arm: robot.arm,
            start,
            goal,
            mass: robot.mass,
            model_mass: robot.model_mass,
            world,
            field,
            supervisor,
            sensor: sensor.params,
            period: timing.period,
            rate: s.sim.control_rate,
            substeps: timing.substeps,
            steps: timing.steps,
            seed: s.sim.seed,
            stop_at_convergence: s.sim.stop_at_convergence,
            zeno_rate: timing.zeno_rate,
            zeno_window: s.sim.zeno_window,
            converge_tol: s.sim.converge_tol,
            loop_tol: s.sim.loop_tol,
            max_speed: s.sim.max_speed,
            converge_speed: s.sim.converge_speed,
            space,
            spec,
        })
    }
}

/// The warnings of the gain conditions (23) of Prop. 2 for the contact K_D and the stiffness
/// the gains were designed for: one message per violated inequality (empty when all hold).
/// The inequalities themselves are [`SupervisorConfig::gain_conditions`].
pub fn gain_warnings(c: &SupervisorConfig) -> Vec<String> {
    c.gain_conditions()
        .iter()
        .filter(|g| g.violated())
        .map(|g| g.message())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{apply_overrides, builtin};
    use forcenav_control::robot::Robot;

    fn model(name: &str, set: &[&str]) -> Result<Model, ScenarioError> {
        let src = builtin(name).expect("a built-in scenario");
        let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
        apply_overrides(src, &set)?.compile()
    }

    /// The compiled controller is the scenario's robot's, and an arm's supervisor
    /// configuration carries the bounds its compiled arm controller sampled.
    #[test]
    fn each_robot_compiles_its_own_controller() {
        let point = model("fig05-disk-pi", &[]).unwrap();
        assert!(matches!(point.controller, CompiledController::Point(_)));
        assert!(point.baseline().is_none());

        let bug2 = model(
            "fig05-disk-pi",
            &["controller.kind=\"bug2\"", "field.kind=\"quadratic\""],
        )
        .unwrap();
        assert!(matches!(bug2.controller, CompiledController::Baseline(_)));
        assert!(bug2.baseline().is_some());

        let arm = model("fig12-arm-disk-pi", &[]).unwrap();
        let CompiledController::Arm(ctl) = &arm.controller else {
            panic!("fig12 compiles to {:?}", arm.controller);
        };
        let bounds = ctl.robot().inertia_bounds();
        assert_eq!(arm.supervisor.inertia_bounds, bounds);
        assert_eq!(ctl.supervisor().config().inertia_bounds, bounds);
        assert_ne!(bounds, (arm.model_mass, arm.model_mass));
    }

    /// `sim.plant_rate` sets the model's substeps (the file's `plant_substeps` is not
    /// rewritten); a rate that is not a whole multiple of the control rate is refused.
    #[test]
    fn plant_rate_sets_the_substeps() {
        // fig05: control_rate = 1000 Hz, plant_substeps = 10.
        let m = model("fig05-disk-pi", &["sim.plant_rate=3000"]).unwrap();
        assert_eq!(m.substeps, 3);
        assert_eq!(m.spec.sim.plant_substeps, 10);
        match model("fig05-disk-pi", &["sim.plant_rate=1500"]) {
            Err(ScenarioError::Invalid { field, .. }) => assert_eq!(field, "sim.plant_rate"),
            other => panic!("expected an invalid sim.plant_rate, found {other:?}"),
        }
    }
}
