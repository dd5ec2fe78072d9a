//! [`Spec::compile`]: validation of every value and the build of the immutable [`Model`] the
//! simulator steps. Errors name the field by its dotted path (`world.stiffness`).
//!
//! What it is not: it runs nothing; the run loop is [`crate::run`](mod@crate::run).

use forcenav_control::arm_control::ArmRobot;
use forcenav_control::baselines::{Baseline, Bug2, PotentialField, PotentialParams};
use forcenav_control::field::KnownShape;
use forcenav_control::field::{Boundary, Field, FieldKind, KnownObstacle, Reshape};
use forcenav_control::math::Vec2;
use forcenav_control::robot::Robot;
use forcenav_control::supervisor::{
    ContactRecovery, CurvatureCompensation, CycleBreak, ReArm, Reacquire, SlideSpeed, SpeedTest,
    SupervisorConfig,
};

use super::arm::{compile_arm, ArmSetup};
use super::diagnostics::{finite_pair, non_negative, positive, v, ScenarioError};
use super::spec::ControllerKindChoice;
use super::spec::{
    CurvatureChoice, CycleChoice, FieldChoice, KappaSpec, KnownSpec, ReArmChoice, ReacquireChoice,
    RecoveryChoice, RobotKind, SimSpec, SlideSpeedChoice, Spec, SpeedTestChoice, MAX_SUBSTEPS,
};
use crate::world::shapes::PointQuery;

/// The compiled, validated scenario: everything the simulator needs, immutable during a run.
/// One `&Model` can be shared by many runs on many threads.
#[derive(Clone, Debug)]
pub struct Model {
    /// The κ search, when the scenario set `kappa = "auto"`.
    pub kappa_tuning: Option<forcenav_control::field::analysis::KappaTuning>,
    /// The baseline controller (`controller.kind` other than `hybrid`), as built before the
    /// first step; each run clones it.
    pub baseline: Option<Baseline>,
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
    /// Supervisor configuration.
    pub supervisor: SupervisorConfig,
    /// Sensor model.
    pub sensor: crate::world::sensor::SensorParams,
    /// Control period T = 1/control_rate (s).
    pub period: f64,
    /// Control rate (Hz); t_k = k / rate exactly.
    pub rate: f64,
    /// Plant substeps per control period.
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
        if self.sensor.f_on.is_some() && self.sensor.dead_zone_k.is_some() {
            if let (Some(f_on), Some(k)) = (self.sensor.f_on, self.sensor.dead_zone_k) {
                if (f_on - k * self.sensor.noise_sigma).abs() > 1e-15 * f_on.abs().max(1.0) {
                    return Err(ScenarioError::invalid(
                        "sensor.dead_zone_k",
                        "set either sensor.f_on or sensor.dead_zone_k (f_on = k·σ), not both",
                    ));
                }
            }
        }
        let s = self.resolved();
        finite_pair("start", &s.start)?;
        finite_pair("goal", &s.goal)?;
        // Before the robot: the arm's observer is checked against the control rate.
        positive("sim.control_rate", s.sim.control_rate)?;
        if !(1e-3..=1e7).contains(&s.sim.control_rate) {
            return Err(ScenarioError::invalid(
                "sim.control_rate",
                format!(
                    "expected 0.001 … 1e7 Hz, found {} (the period must be a normal number)",
                    s.sim.control_rate
                ),
            ));
        }
        let arm = match s.robot.kind {
            RobotKind::Arm => Some(compile_arm(&s, base_dir)?),
            RobotKind::PointMass => {
                if s.robot.arm.is_some() {
                    return Err(ScenarioError::invalid(
                        "robot.arm",
                        "[robot.arm] needs robot.kind = \"arm\"",
                    ));
                }
                None
            }
        };
        positive("robot.mass", s.robot.mass)?;
        positive(
            "robot.model_mass",
            s.robot.model_mass.unwrap_or(s.robot.mass),
        )?;
        let w = &s.world;
        positive("world.stiffness", w.stiffness)?;
        non_negative("world.damping", w.damping)?;
        non_negative("world.friction", w.friction)?;
        positive("world.workspace.radius", w.workspace.radius)?;
        for (i, o) in w.obstacles.iter().enumerate() {
            o.validate(&format!("world.obstacles[{i}]"))?;
        }
        let f = &s.field;
        let kind = match f.kind {
            FieldChoice::Quadratic => FieldKind::Quadratic,
            FieldChoice::KoditschekRimon => FieldKind::KoditschekRimon,
            FieldChoice::PaperEq4 => FieldKind::PaperEq4,
        };
        positive("field.scale", f.scale)?;
        let kappa_auto = match &f.kappa {
            KappaSpec::Value(k) => {
                positive("field.kappa", *k)?;
                None
            }
            KappaSpec::Word(w) if w == "auto" => Some(()),
            KappaSpec::Word(w) => {
                return Err(ScenarioError::invalid(
                    "field.kappa",
                    format!("expected a positive number or \"auto\", found \"{w}\""),
                ))
            }
        };
        positive("field.boundary_d", f.boundary_d)?;
        non_negative("field.v_max", f.v_max)?;
        if f.learn_touched {
            positive("field.learn_spacing", f.learn_spacing)?;
            positive("field.learn_d", f.learn_d)?;
            if kind == FieldKind::Quadratic || s.robot.kind == RobotKind::Arm {
                return Err(ScenarioError::invalid(
                    "field.learn_touched",
                    "learning touched points needs a mobile robot and a field with obstacle terms (koditschek_rimon or paper_eq4)",
                ));
            }
        }
        let mut known = Vec::with_capacity(f.known.len());
        // `field.known` as shapes (every kind), for the potential-field baseline.
        let known_map = (f.known.iter().enumerate())
            .map(|(i, k)| k.to_shape(&format!("field.known[{i}]")))
            .collect::<Result<Vec<KnownShape>, _>>()?;
        for (i, k) in f.known.iter().enumerate() {
            let p = format!("field.known[{i}]");
            known.push(match k {
                KnownSpec::Point { center, d } => {
                    finite_pair(&format!("{p}.center"), center)?;
                    positive(&format!("{p}.d"), *d)?;
                    KnownObstacle::Point {
                        center: v(*center),
                        d: *d,
                    }
                }
                KnownSpec::Disk { center, radius, d } => {
                    finite_pair(&format!("{p}.center"), center)?;
                    positive(&format!("{p}.radius"), *radius)?;
                    positive(&format!("{p}.d"), *d)?;
                    KnownObstacle::Disk {
                        center: v(*center),
                        radius: *radius,
                        d: *d,
                    }
                }
                KnownSpec::Capsule { .. } | KnownSpec::RoundedBox { .. } | KnownSpec::Group { .. } => {
                    if kind != FieldKind::Quadratic {
                        return Err(ScenarioError::invalid(
                            &format!("{p}.kind"),
                            "β of (5) has terms for known points and disks only: capsules, rounded boxes and groups in field.known are read by controller.kind = \"potential_field\" (use field.kind = \"quadratic\")",
                        ));
                    }
                    continue;
                }
            });
        }
        let c = &s.controller;
        let model_k = c.model_stiffness.unwrap_or(w.stiffness);
        let speed_test = match c.speed_test {
            SpeedTestChoice::Simplified => SpeedTest::Simplified,
            SpeedTestChoice::Strict => SpeedTest::Strict,
            SpeedTestChoice::Lyapunov => SpeedTest::Lyapunov,
        };
        let re_arm = match c.re_arm {
            ReArmChoice::AfterRelease => ReArm::AfterRelease,
            ReArmChoice::Immediate => ReArm::Immediate,
            ReArmChoice::Dwell => ReArm::Dwell(c.dwell_time),
        };
        let robust_recovery = ContactRecovery::Robust {
            approach_speed: c.approach_speed,
            lost_timeout: c.lost_timeout,
            integral_limit: c.integral_limit,
            windup_floor: c.windup_floor,
        };
        let contact_recovery = match c.contact_recovery {
            RecoveryChoice::Robust => robust_recovery,
            RecoveryChoice::None => ContactRecovery::None,
        };
        let measured_curvature = CurvatureCompensation::Measured {
            window: c.curvature_window,
            max_accel: c.curvature_max_accel,
        };
        let curvature = match c.curvature {
            CurvatureChoice::Measured => measured_curvature,
            CurvatureChoice::None => CurvatureCompensation::None,
        };
        let adaptive_slide = SlideSpeed::Adaptive {
            max_normal_accel: c.slide_max_normal_accel,
            window: c.slide_window,
            max_accel: c.slide_accel,
            min_nominal: c.slide_nominal_min,
        };
        let slide_speed = match c.slide_speed {
            SlideSpeedChoice::Adaptive => adaptive_slide,
            SlideSpeedChoice::Constant => SlideSpeed::Constant,
        };
        let last_contact = Reacquire::LastContact {
            gain: c.reacquire_gain,
            depth: c.reacquire_depth,
        };
        let reacquire = match c.reacquire {
            ReacquireChoice::LastContact => last_contact,
            ReacquireChoice::None => Reacquire::None,
        };
        let flip_cycles = CycleBreak::FlipOnce {
            tol: c.cycle_tol,
            stall_time: c.cycle_stall_time,
            corner_memory: c.cycle_corner_memory,
        };
        let cycles = match c.cycles {
            CycleChoice::Flip => flip_cycles,
            CycleChoice::None => CycleBreak::None,
        };
        let se = &s.sensor;
        non_negative("sensor.noise_sigma", se.noise_sigma)?;
        if let Some(k) = se.dead_zone_k {
            non_negative("sensor.dead_zone_k", k)?;
        }
        let f_on = se.f_on.unwrap_or(0.0);
        finite_pair("sensor.bias", &se.bias)?;
        non_negative("sensor.drift_sigma", se.drift_sigma)?;
        non_negative("sensor.lowpass_hz", se.lowpass_hz)?;
        non_negative("sensor.saturation", se.saturation)?;
        non_negative("sensor.quantization", se.quantization)?;
        let sim = &s.sim;
        let substeps = match sim.plant_rate {
            Some(pr) => {
                positive("sim.plant_rate", pr)?;
                let n = pr / sim.control_rate;
                if (n - n.round()).abs() > 1e-9 * n.max(1.0) || n.round() < 1.0 {
                    return Err(ScenarioError::invalid(
                        "sim.plant_rate",
                        format!(
                            "the control period 1/{} s is not a whole number of plant steps 1/{pr} s (ratio {n})",
                            sim.control_rate
                        ),
                    ));
                }
                if self.sim.plant_substeps != SimSpec::d_substeps()
                    && self.sim.plant_substeps as f64 != n.round()
                {
                    return Err(ScenarioError::invalid(
                        "sim.plant_substeps",
                        format!(
                            "plant_substeps = {} contradicts plant_rate / control_rate = {n}",
                            self.sim.plant_substeps
                        ),
                    ));
                }
                n.round() as u32
            }
            None => sim.plant_substeps,
        };
        if substeps == 0 {
            return Err(ScenarioError::invalid(
                "sim.plant_substeps",
                "expected at least 1 substep",
            ));
        }
        positive("sim.horizon", sim.horizon)?;
        positive("sim.converge_tol", sim.converge_tol)?;
        non_negative("sim.converge_speed", sim.converge_speed)?;
        let zeno_rate = sim.zeno_rate.unwrap_or(sim.control_rate / 2.0);
        non_negative("sim.zeno_rate", zeno_rate)?;
        positive("sim.zeno_window", sim.zeno_window)?;
        non_negative("sim.loop_tol", sim.loop_tol)?;
        non_negative("sim.stall_time", sim.stall_time)?;
        positive("sim.stall_speed", sim.stall_speed)?;
        positive("sim.max_speed", sim.max_speed)?;
        let period = 1.0 / sim.control_rate;
        let steps_f = (sim.horizon * sim.control_rate).ceil();
        if steps_f > sim.max_steps as f64 {
            return Err(ScenarioError::invalid(
                "sim.horizon",
                format!(
                    "horizon × control_rate = {steps_f} control steps exceeds sim.max_steps = {}",
                    sim.max_steps
                ),
            ));
        }
        if substeps > MAX_SUBSTEPS {
            return Err(ScenarioError::invalid(
                "sim.plant_substeps",
                format!(
                    "{substeps} plant steps per control period is beyond any reasonable run (at most {MAX_SUBSTEPS}; raise sim.control_rate instead)"
                ),
            ));
        }
        positive("sim.max_plant_steps", sim.max_plant_steps)?;
        if steps_f * substeps as f64 > sim.max_plant_steps {
            return Err(ScenarioError::invalid(
                "sim.plant_substeps",
                format!(
                    "{steps_f} control steps × {substeps} substeps = {:e} plant steps exceeds sim.max_plant_steps = {:e}",
                    steps_f * substeps as f64,
                    sim.max_plant_steps
                ),
            ));
        }
        let world = crate::world::contact::World::new(
            w.obstacles.iter().map(|o| o.to_shape()).collect(),
            w.stiffness,
            w.damping,
            w.friction,
            w.workspace.radius,
        );
        let start = v(s.start);
        let goal = v(s.goal);
        for (name, p) in [("start", start), ("goal", goal)] {
            if name == "start" && arm.is_some() {
                // The arm's start is its configuration; the tip's start is derived from q0.
                continue;
            }
            if p.norm() >= w.workspace.radius {
                return Err(ScenarioError::invalid(
                    name,
                    format!(
                        "{name} ({}, {}) is outside the workspace of radius {}",
                        p.x, p.y, w.workspace.radius
                    ),
                ));
            }
            for (i, o) in world.obstacles.iter().enumerate() {
                let d = o.signed_distance(p);
                if d <= 0.0 {
                    return Err(ScenarioError::invalid(
                        name,
                        format!(
                            "{name} ({}, {}) is inside or on obstacle world.obstacles[{i}] ({}; signed distance {d} m)",
                            p.x, p.y, o.kind()
                        ),
                    ));
                }
            }
        }
        let mut field = Field {
            goal,
            kind,
            scale: f.scale,
            kappa: match f.kappa {
                KappaSpec::Value(k) => k,
                KappaSpec::Word(_) => 1.0,
            },
            obstacles: known,
            boundary: f.boundary.then_some(Boundary {
                radius: w.workspace.radius,
                d: f.boundary_d,
            }),
            reshape: None,
        };
        let model_mass = s.robot.model_mass.unwrap_or(s.robot.mass);
        let mut supervisor = SupervisorConfig {
            period,
            k_d_free: c.k_d_free,
            k_d_contact: c.k_d_contact,
            k_f: c.k_f,
            k_i: c.k_i,
            f_d: c.f_d,
            v_d_ratio: c.v_d_ratio,
            v_min: c.v_min,
            f_on,
            detect_samples: se.detect_samples,
            speed_test,
            re_arm,
            contact_recovery,
            curvature,
            slide_speed,
            reacquire,
            cycles,
            tie_tol: c.tie_tol,
            default_slide_sign: c.default_slide_sign,
            stiffness: model_k,
            inertia_bounds: (model_mass, model_mass),
        };
        // The controller's own rules (forcenav-control's `SupervisorConfig::validate`), applied
        // to every key of the file: the parameters of an option that is not selected (the
        // dwell of `re_arm = "dwell"`, the robust recovery's, the curvature feed-forward's) are
        // checked as if it were.
        let mut every_option = supervisor.clone();
        every_option.re_arm = ReArm::Dwell(c.dwell_time);
        every_option.contact_recovery = robust_recovery;
        every_option.curvature = measured_curvature;
        every_option.slide_speed = adaptive_slide;
        every_option.reacquire = last_contact;
        every_option.cycles = flip_cycles;
        for cfg in [&supervisor, &every_option] {
            cfg.validate()
                .map_err(|e| super::config_keys::scenario_error(&e))?;
        }
        let mut kappa_tuning = None;
        if kappa_auto.is_some() && kind != FieldKind::Quadratic {
            let t = forcenav_control::field::analysis::tune_kappa(
                &field,
                w.workspace.radius,
                1e-3,
                120,
                1e-2,
            )
            .map_err(|e| ScenarioError::invalid("field.kappa", format!("κ = \"auto\": {e}")))?;
            field.kappa = t.kappa;
            kappa_tuning = Some(t);
        }
        let resolved_kappa = field.kappa;
        // The free-motion speed limit (issue 13): ‖∇φ̃‖ ≤ K_D,free·v_max, exact for the
        // quadratic field; for the others ≤ ρ K_D,free·v_max (field::reshape, `forcenav check`).
        if f.v_max > 0.0 {
            field.reshape = Some(Reshape::for_bound(c.k_d_free * f.v_max, f.scale, 1.0));
        }
        let baseline = compile_baseline(&s, &field, &supervisor, known_map, start, model_mass)?;
        if let Some(a) = arm.as_ref() {
            let tip = a.kinematics.tip_position(&a.q0);
            if (tip - start).norm() > 1e-6 {
                return Err(ScenarioError::invalid(
                    "start",
                    format!(
                        "start ({}, {}) is not the tip of robot.arm.q0, which is at ({}, {})",
                        start.x, start.y, tip.x, tip.y
                    ),
                ));
            }
            super::arm::check_arm_world(a, &world, goal)?;
            // The arm's supervisor runs with the task-space inertia bounds its robot samples
            // (`Controller::new` takes them from the robot); the model's copy, which the
            // stability monitor and `forcenav check` read, must hold the same bounds, not the
            // point mass's (m, m).
            let robot = ArmRobot::with_supervisor(
                a.kinematics.clone(),
                a.dynamics.clone(),
                a.params.clone(),
                &supervisor,
                &field.obstacles,
            );
            supervisor.inertia_bounds = robot.inertia_bounds();
        }
        Ok(Model {
            kappa_tuning,
            baseline,
            arm,
            start,
            goal,
            mass: s.robot.mass,
            model_mass,
            world,
            field,
            supervisor,
            sensor: crate::world::sensor::SensorParams {
                noise_sigma: se.noise_sigma,
                bias: v(se.bias),
                drift_sigma: se.drift_sigma,
                lowpass_hz: se.lowpass_hz,
                saturation: se.saturation,
                quantization: se.quantization,
            },
            period,
            rate: sim.control_rate,
            substeps,
            steps: steps_f as u64,
            seed: sim.seed,
            stop_at_convergence: sim.stop_at_convergence,
            zeno_rate,
            zeno_window: sim.zeno_window,
            converge_tol: sim.converge_tol,
            loop_tol: sim.loop_tol,
            max_speed: sim.max_speed,
            converge_speed: sim.converge_speed,
            spec: {
                let mut sp = s.clone();
                if kappa_auto.is_some() {
                    sp.field.kappa = KappaSpec::Value(resolved_kappa);
                }
                sp
            },
        })
    }
}

/// The baseline controller of `controller.kind`, or `None` for the hybrid controller.
fn compile_baseline(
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
