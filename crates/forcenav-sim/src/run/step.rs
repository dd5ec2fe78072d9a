//! The sampled-data simulation: model → state → step.
//!
//! [`State::new`] builds everything that changes during a run (plant state, controller,
//! sensor stream, bookkeeping) from an immutable [`Model`]; [`step`] advances one control
//! period: contact and sensing at t_k, one controller sample, then the plant integrated over
//! [t_k, t_{k+1}) with the command held (zero-order hold) by RK4 substeps. [`run`] steps to a
//! termination cause. A sweep shares one `&Model` across threads; each run owns its `State`.
//!
//! Row semantics (paper-notes): row k holds the state and the measured force at t_k and the
//! mode *after* the supervisor's update at t_k.

use std::collections::VecDeque;

use forcenav_control::arm::MAX_LINKS;
use forcenav_control::arm_control::{ArmRobot, JointState};
use forcenav_control::controller::MobileController;
use forcenav_control::field::Field;
use forcenav_control::math::{is_finite, Vec2};
use forcenav_control::robot::PointMass;
use forcenav_control::supervisor::{GuardTerms, Mode, Transition};
use forcenav_control::Controller;
use serde::Serialize;

use crate::arm_plant::ArmPlant;
use crate::contact::World;
use crate::scenario::Model;
use crate::sensor::ForceSensor;

/// Why a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Termination {
    /// In free mode within `converge_tol` of the goal and slower than `converge_speed`.
    Converged,
    /// The horizon was reached.
    Horizon,
    /// A state variable became NaN or infinite.
    Diverged,
    /// The robot left the workspace disk.
    LeftWorkspace,
    /// Mode switches exceeded the configured rate over the Zeno window.
    Zeno,
    /// Loop closure (as Bug1): during one contact episode the robot came back to its hit
    /// point after a full circuit without meeting G_c — the goal is enclosed.
    Unreachable,
}

impl Termination {
    /// Name as written in summary.json and events.csv.
    pub fn as_str(self) -> &'static str {
        match self {
            Termination::Converged => "converged",
            Termination::Horizon => "horizon",
            Termination::Diverged => "diverged",
            Termination::LeftWorkspace => "left_workspace",
            Termination::Zeno => "zeno",
            Termination::Unreachable => "unreachable",
        }
    }
}

/// One logged control sample (one row of trajectory.csv).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row {
    /// Time t_k (s).
    pub t: f64,
    /// Mode after the update at t_k.
    pub mode: Mode,
    /// Position (m).
    pub x: Vec2,
    /// Velocity (m/s).
    pub v: Vec2,
    /// Measured force the robot exerts on the obstacle (N), noise included.
    pub f: Vec2,
    /// True contact force norm (N).
    pub f_true: f64,
    /// True penetration (m).
    pub penetration: f64,
    /// φ(x) as the controller evaluated it.
    pub phi: f64,
    /// ∇φ(x).
    pub grad: Vec2,
    /// ∫Δf dσ of the contact law (N·s); x₃ of (17) is this over K.
    pub force_integral: f64,
    /// Curvature feed-forward a_c along η in u_s (m/s²); 0 when off.
    pub curvature_accel: f64,
    /// η in use.
    pub eta: Vec2,
    /// τ in use (0 in free mode).
    pub tau: Vec2,
    /// Actuator command u (N).
    pub u: Vec2,
    /// Guard terms.
    pub guards: GuardTerms,
    /// Contact detector armed.
    pub armed: bool,
    /// Episode number (1-based) of the current or last contact; 0 before the first.
    pub episode: u32,
    /// A mode switch happened at this sample.
    pub switched: bool,
    /// Joint state and torques, for an arm.
    pub joints: Option<JointRow>,
}

/// The joint part of a row (arm runs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointRow {
    /// Number of joints.
    pub n: usize,
    /// Joint angles (rad).
    pub q: [f64; MAX_LINKS],
    /// Joint rates (rad/s).
    pub qd: [f64; MAX_LINKS],
    /// Commanded torques (N·m).
    pub tau: [f64; MAX_LINKS],
}

/// Receives every row of a run.
pub trait Observer {
    /// Called once per control sample.
    fn row(&mut self, row: &Row);
}

/// Discards rows.
impl Observer for () {
    fn row(&mut self, _row: &Row) {}
}

/// Collects rows.
impl Observer for Vec<Row> {
    fn row(&mut self, row: &Row) {
        self.push(*row);
    }
}

/// One contact episode (one row of events.csv).
#[derive(Clone, Debug, PartialEq)]
pub struct EventRow {
    /// 1-based episode number.
    pub episode: u32,
    /// Time of the first contact row (s).
    pub t_hit: f64,
    /// Position at the hit (m).
    pub x_hit: Vec2,
    /// ‖ẋ‖ at the hit (m/s).
    pub speed_hit: f64,
    /// φ(x_h).
    pub phi_hit: f64,
    /// Time of the first free row after the episode (s).
    pub t_exit: Option<f64>,
    /// Position at the exit (m).
    pub x_exit: Option<Vec2>,
    /// ‖ẋ‖ at the exit.
    pub speed_exit: Option<f64>,
    /// φ(x_e).
    pub phi_exit: Option<f64>,
    /// −∇φ(x_e)ᵀη with η held at the exit.
    pub neg_grad_dot_eta_exit: Option<f64>,
    /// η at the exit.
    pub eta_exit: Option<Vec2>,
    /// Slide sign s.
    pub slide_sign: f64,
    /// s came from the tie-break.
    pub tie_break: bool,
    /// `guard`, `contact_lost`, or the run's termination when it ends in contact.
    pub exit_cause: String,
}

/// The state at one mode switch, for the multiple-Lyapunov monitor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SwitchRecord {
    /// Time (s).
    pub t: f64,
    /// Mode entered.
    pub to: Mode,
    /// Position (m).
    pub x: Vec2,
    /// Velocity (m/s).
    pub v: Vec2,
    /// φ(x).
    pub phi: f64,
    /// True contact force norm (N).
    pub f_true: f64,
    /// η in use.
    pub eta: Vec2,
    /// τ in use (contact entries).
    pub tau: Vec2,
    /// v_d of the episode (contact entries; 0 otherwise).
    pub v_d: f64,
}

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
pub enum RobotSim {
    /// The point-mass mobile robot.
    Point(MobileController<Field>),
    /// A planar manipulator (boxed: it carries its workspaces).
    Arm(Box<ArmSim>),
}

impl RobotSim {
    /// What the supervisor decided at the last sample.
    pub fn info(&self) -> Option<&forcenav_control::supervisor::StepInfo> {
        match self {
            RobotSim::Point(c) => c.info(),
            RobotSim::Arm(a) => a.controller.info(),
        }
    }

    /// The supervisor.
    pub fn supervisor(&self) -> &forcenav_control::Supervisor {
        match self {
            RobotSim::Point(c) => c.supervisor(),
            RobotSim::Arm(a) => a.controller.supervisor(),
        }
    }

    /// The arm, for arm runs.
    pub fn arm(&self) -> Option<&ArmSim> {
        match self {
            RobotSim::Arm(a) => Some(a),
            RobotSim::Point(_) => None,
        }
    }
}

/// Everything that changes during a run.
#[derive(Clone, Debug)]
pub struct State {
    /// Control step index k (t = k / rate).
    pub k: u64,
    /// Position (m).
    pub x: Vec2,
    /// Velocity (m/s).
    pub v: Vec2,
    /// The robot and its controller.
    pub controller: RobotSim,
    sensor: ForceSensor,
    zeno: VecDeque<f64>,
    /// Contact episodes so far.
    pub events: Vec<EventRow>,
    /// Mode switches so far.
    pub mode_switches: u64,
    /// Peak penetration over plant substeps (m).
    pub max_penetration: f64,
    /// Peak true contact force over plant substeps (N).
    pub max_force: f64,
    /// First time the convergence condition held (s).
    pub t_converged: Option<f64>,
    /// Termination cause and a sentence explaining it, once the run has ended.
    pub termination: Option<(Termination, String)>,
    /// Every mode switch (and the initial free entry at t = 0).
    pub switches: Vec<SwitchRecord>,
    /// Contact detections while the true force was zero.
    pub false_triggers: u64,
    /// Mode switches at samples where the true force was zero.
    pub free_space_switches: u64,
    /// Samples in free mode, detector armed, true force zero (where a false trigger can occur).
    pub armed_free_samples: u64,
    /// Samples spent in contact mode while the true force was zero.
    pub spurious_contact_samples: u64,
    /// Path length travelled since the current episode's hit (m).
    pub episode_path: f64,
    /// Farthest distance from the current episode's hit point (m).
    pub episode_reach: f64,
    /// Touched points of the current episode (field-learning experiment only).
    pub episode_touches: Vec<Vec2>,
    /// Points added to the field so far (field-learning experiment).
    pub learned_points: usize,
    /// κ after each re-tuning (field-learning experiment).
    pub learned_kappas: Vec<f64>,
}

impl State {
    /// The initial state of `model`: at rest at the start, free mode.
    pub fn new(model: &Model) -> State {
        let controller = match &model.arm {
            None => RobotSim::Point(Controller::new(
                PointMass {
                    mass: model.model_mass,
                },
                model.field.clone(),
                model.supervisor.clone(),
            )),
            Some(a) => {
                let robot = ArmRobot::new(a.kinematics.clone(), a.dynamics.clone(), a.cfg.clone());
                let mut q = [0.0; MAX_LINKS];
                q[..a.q0.len()].copy_from_slice(&a.q0);
                RobotSim::Arm(Box::new(ArmSim {
                    controller: Controller::new(
                        robot,
                        model.field.clone(),
                        model.supervisor.clone(),
                    ),
                    plant: ArmPlant::new(a.true_model.clone(), a.link_radius, a.sample_spacing),
                    q,
                    qd: [0.0; MAX_LINKS],
                    tau: [0.0; MAX_LINKS],
                    unsensed: vec![
                        UnsensedPair::default();
                        a.q0.len() * model.world.obstacles.len()
                    ],
                    max_joint_rate: 0.0,
                }))
            }
        };
        let cap = if model.zeno_rate > 0.0 {
            (model.zeno_rate * model.zeno_window).ceil() as usize + 2
        } else {
            0
        };
        State {
            k: 0,
            x: model.start,
            v: Vec2::zeros(),
            controller,
            sensor: ForceSensor::with_params(model.sensor, model.period, model.seed),
            zeno: VecDeque::with_capacity(cap.min(1 << 20)),
            events: Vec::with_capacity(64),
            mode_switches: 0,
            max_penetration: 0.0,
            max_force: 0.0,
            t_converged: None,
            termination: None,
            switches: vec![SwitchRecord {
                t: 0.0,
                to: Mode::Free,
                x: model.start,
                v: Vec2::zeros(),
                phi: forcenav_control::NavigationField::phi(&model.field, model.start),
                f_true: 0.0,
                eta: Vec2::zeros(),
                tau: Vec2::zeros(),
                v_d: 0.0,
            }],
            false_triggers: 0,
            free_space_switches: 0,
            armed_free_samples: 0,
            spurious_contact_samples: 0,
            episode_path: 0.0,
            episode_reach: 0.0,
            episode_touches: Vec::new(),
            learned_points: 0,
            learned_kappas: Vec::new(),
        }
    }

    /// Current time t_k (s).
    pub fn time(&self, model: &Model) -> f64 {
        self.k as f64 / model.rate
    }
}

#[inline]
fn accel(world: &World, mass: f64, u: Vec2, x: Vec2, v: Vec2) -> (Vec2, f64, f64) {
    let c = world.contact(x, v);
    (
        (u + c.force_on_robot) / mass,
        c.force_on_robot.norm(),
        c.penetration,
    )
}

/// Integrates M ẍ = u + F_contact(x, ẋ) over `dt` with `n` RK4 substeps, u held.
/// Returns the new (x, v) and the peak contact force and penetration at the substep points.
pub fn integrate_plant(
    world: &World,
    mass: f64,
    u: Vec2,
    x0: Vec2,
    v0: Vec2,
    dt: f64,
    n: u32,
) -> (Vec2, Vec2, f64, f64) {
    let h = dt / n as f64;
    let (mut x, mut v) = (x0, v0);
    let (mut fmax, mut pmax) = (0.0f64, 0.0f64);
    for _ in 0..n {
        let (a1, f1, p1) = accel(world, mass, u, x, v);
        fmax = fmax.max(f1);
        pmax = pmax.max(p1);
        let (x2, v2) = (x + 0.5 * h * v, v + 0.5 * h * a1);
        let (a2, _, _) = accel(world, mass, u, x2, v2);
        let (x3, v3) = (x + 0.5 * h * v2, v + 0.5 * h * a2);
        let (a3, _, _) = accel(world, mass, u, x3, v3);
        let (x4, v4) = (x + h * v3, v + h * a3);
        let (a4, _, _) = accel(world, mass, u, x4, v4);
        x += h / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4);
        v += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
    }
    let c = world.contact(x, v);
    (
        x,
        v,
        fmax.max(c.force_on_robot.norm()),
        pmax.max(c.penetration),
    )
}

/// The field-learning experiment: remember the episode's touched points (thinned), and at the
/// exit add them to the controller's field and re-tune κ (Sec. 3.1).
fn learn_step(
    model: &Model,
    state: &mut State,
    info: &forcenav_control::supervisor::StepInfo,
    x: Vec2,
) {
    let spacing = model.spec.field.learn_spacing;
    if info.mode == Mode::Contact
        && info.force > model.supervisor.f_on
        && state
            .episode_touches
            .last()
            .is_none_or(|p| (p - x).norm() >= spacing)
    {
        state.episode_touches.push(x);
    }
    if let Some(Transition::Exit(_)) = info.transition {
        let RobotSim::Point(ctl) = &mut state.controller else {
            return;
        };
        let d = model.spec.field.learn_d;
        let field = ctl.field_mut();
        for p in state.episode_touches.drain(..) {
            field
                .obstacles
                .push(forcenav_control::field::KnownObstacle::Point { center: p, d });
            state.learned_points += 1;
        }
        if let Ok(t) =
            crate::fieldmap::tune_kappa(field, model.world.workspace_radius, 1e-3, 80, 2e-2)
        {
            field.kappa = t.kappa;
        }
        state.learned_kappas.push(field.kappa);
    }
}

fn end(state: &mut State, cause: Termination, why: String) -> Option<Termination> {
    state.termination = Some((cause, why));
    Some(cause)
}

/// One control period. Returns the termination cause when the run has ended.
pub fn step<O: Observer + ?Sized>(
    model: &Model,
    state: &mut State,
    obs: &mut O,
) -> Option<Termination> {
    if let Some((t, _)) = state.termination {
        return Some(t);
    }
    let t = state.time(model);
    let (x, v) = (state.x, state.v);
    let (contact_force, penetration, f_meas, u, joints) = match &mut state.controller {
        RobotSim::Point(ctl) => {
            let c = model.world.contact(x, v);
            let f_meas = state.sensor.measure(-c.force_on_robot);
            let u = ctl.step_xy(t, x, v, f_meas);
            (c.force_on_robot, c.penetration, f_meas, u, None)
        }
        RobotSim::Arm(a) => {
            let n = a.plant.n();
            let c = a.plant.contact(&model.world, &a.q[..n], &a.qd[..n]);
            let f_meas = state.sensor.measure(-c.tip_force_on_robot);
            let js = JointState {
                n,
                q: a.q,
                qd: a.qd,
            };
            let tq = a.controller.step(t, &js, f_meas);
            a.tau = tq.tau;
            let finite = tq.tau[..n].iter().all(|x| x.is_finite());
            let u = if finite {
                Vec2::zeros()
            } else {
                Vec2::new(f64::NAN, f64::NAN)
            };
            let jr = JointRow {
                n,
                q: a.q,
                qd: a.qd,
                tau: a.tau,
            };
            (c.tip_force_on_robot, c.tip_penetration, f_meas, u, Some(jr))
        }
    };
    let info = *state
        .controller
        .info()
        .expect("the controller has just stepped");

    let mut switched = false;
    match info.transition {
        Some(Transition::Hit) => {
            switched = true;
            let ep = state
                .controller
                .supervisor()
                .episode()
                .expect("a hit opens an episode");
            let n = state.events.len() as u32 + 1;
            state.events.push(EventRow {
                episode: n,
                t_hit: t,
                x_hit: x,
                speed_hit: ep.speed_hit,
                phi_hit: ep.phi_hit,
                t_exit: None,
                x_exit: None,
                speed_exit: None,
                phi_exit: None,
                neg_grad_dot_eta_exit: None,
                eta_exit: None,
                slide_sign: ep.slide_sign,
                tie_break: ep.tie_break,
                exit_cause: String::new(),
            });
        }
        Some(Transition::Exit(cause)) => {
            switched = true;
            if let Some(ev) = state.events.last_mut() {
                ev.t_exit = Some(t);
                ev.x_exit = Some(x);
                ev.speed_exit = Some(v.norm());
                ev.phi_exit = Some(info.phi);
                ev.neg_grad_dot_eta_exit = Some(info.guards.g_dir);
                ev.eta_exit = Some(info.eta);
                ev.exit_cause = cause.as_str().to_string();
            }
        }
        None => {}
    }
    let f_true = contact_force.norm();
    if switched {
        state.mode_switches += 1;
        if f_true == 0.0 {
            state.free_space_switches += 1;
            if info.transition == Some(Transition::Hit) {
                state.false_triggers += 1;
            }
        }
        let v_d = state
            .controller
            .supervisor()
            .episode()
            .map(|e| e.v_d)
            .unwrap_or(0.0);
        state.switches.push(SwitchRecord {
            t,
            to: info.mode,
            x,
            v,
            phi: info.phi,
            f_true,
            eta: info.eta,
            tau: info.tau,
            v_d,
        });
        state.episode_path = 0.0;
        state.episode_reach = 0.0;
    }
    if f_true == 0.0 && info.mode == Mode::Contact {
        state.spurious_contact_samples += 1;
    }
    if model.spec.field.learn_touched {
        learn_step(model, state, &info, x);
    }
    // Samples at which G_nc was evaluated armed with no true contact (the exit sample itself
    // does not evaluate it: one switch per sample).
    let detector_ran = match info.transition {
        Some(Transition::Hit) => true,
        Some(Transition::Exit(_)) => false,
        None => info.mode == Mode::Free && info.armed,
    };
    if f_true == 0.0 && detector_ran {
        state.armed_free_samples += 1;
    }
    let row = Row {
        t,
        mode: info.mode,
        x,
        v,
        f: f_meas,
        f_true,
        penetration,
        phi: info.phi,
        grad: info.grad,
        force_integral: info.integral,
        curvature_accel: info.curvature_accel,
        eta: info.eta,
        tau: info.tau,
        u,
        guards: info.guards,
        armed: info.armed,
        episode: state.events.len() as u32,
        switched,
        joints,
    };
    // Termination checks at t_k, in order of precedence. A non-finite command or φ ends the
    // run before its row is written: no output row carries a NaN or ∞ state or command.
    if !is_finite(u) || !info.phi.is_finite() {
        let what = if !is_finite(u) {
            "the actuator command"
        } else {
            "φ(x)"
        };
        return end(
            state,
            Termination::Diverged,
            format!("{what} became non-finite at t = {t} s"),
        );
    }
    obs.row(&row);
    if switched && model.zeno_rate > 0.0 {
        state.zeno.push_back(t);
        while let Some(&t0) = state.zeno.front() {
            if t0 < t - model.zeno_window {
                state.zeno.pop_front();
            } else {
                break;
            }
        }
        let limit = model.zeno_rate * model.zeno_window;
        if state.zeno.len() as f64 > limit {
            return end(
                state,
                Termination::Zeno,
                format!(
                    "{} mode switches within {} s before t = {t} s exceed the Zeno limit of {} per second",
                    state.zeno.len(),
                    model.zeno_window,
                    model.zeno_rate
                ),
            );
        }
    }
    let dist = (x - model.goal).norm();
    if info.mode == Mode::Free
        && dist < model.converge_tol
        && v.norm() < model.converge_speed
        && state.t_converged.is_none()
    {
        state.t_converged = Some(t);
        if model.stop_at_convergence {
            return end(
                state,
                Termination::Converged,
                format!("within {dist:.3e} m of the goal at t = {t} s"),
            );
        }
    }
    if info.mode == Mode::Contact && model.loop_tol > 0.0 {
        // Loop closure (Bug1): back within loop_tol of x_h after having gone round.
        let x_h = state.events.last().map(|e| e.x_hit).unwrap_or(x);
        let d = (x - x_h).norm();
        state.episode_reach = state.episode_reach.max(d);
        if !switched
            && state.episode_reach > 4.0 * model.loop_tol
            && state.episode_path > 10.0 * model.loop_tol
            && d < model.loop_tol
        {
            return end(
                state,
                Termination::Unreachable,
                format!(
                    "loop closed at t = {t} s: back within {} m of the hit point ({}, {}) after {:.3} m of sliding without meeting G_c",
                    model.loop_tol, x_h.x, x_h.y, state.episode_path
                ),
            );
        }
    }
    if x.norm() > model.world.workspace_radius {
        return end(
            state,
            Termination::LeftWorkspace,
            format!(
                "left the workspace (‖x‖ = {} m > {} m) at t = {t} s",
                x.norm(),
                model.world.workspace_radius
            ),
        );
    }
    if state.k >= model.steps {
        let cause = if state.t_converged.is_some() {
            Termination::Converged
        } else {
            Termination::Horizon
        };
        return end(state, cause, format!("horizon {t} s reached"));
    }

    let (xn, vn, fmax, pmax) = match &mut state.controller {
        RobotSim::Point(_) => integrate_plant(
            &model.world,
            model.mass,
            u,
            x,
            v,
            model.period,
            model.substeps,
        ),
        RobotSim::Arm(a) => {
            let n = a.plant.n();
            let tau = a.tau;
            let peaks = a.plant.integrate(
                &model.world,
                &tau[..n],
                &mut a.q[..n],
                &mut a.qd[..n],
                model.period,
                model.substeps,
            );
            for (u, &p) in a.unsensed.iter_mut().zip(a.plant.pair_peaks()) {
                u.record(t, model.period, p);
            }
            for j in 0..n {
                a.max_joint_rate = a.max_joint_rate.max(a.qd[j].abs());
            }
            let m = &a.plant.model;
            let last = n - 1;
            let tip = m.tip_position(&a.q[..n]);
            let tip_v = m.point_velocity(&a.q[..n], &a.qd[..n], last, m.links()[last].length);
            (tip, tip_v, peaks.max_tip_force, peaks.max_tip_penetration)
        }
    };
    state.max_force = state.max_force.max(fmax);
    state.max_penetration = state.max_penetration.max(pmax);
    if info.mode == Mode::Contact {
        state.episode_path += (xn - x).norm();
    }
    state.x = xn;
    state.v = vn;
    state.k += 1;
    if is_finite(vn) && vn.norm() > model.max_speed {
        return end(
            state,
            Termination::Diverged,
            format!(
                "ẋ blew up between t = {t} s and t = {} s: ‖ẋ‖ = {:.3e} m/s exceeds sim.max_speed = {} m/s (a numerical instability, not motion)",
                state.time(model),
                vn.norm(),
                model.max_speed
            ),
        );
    }
    if !is_finite(xn) || !is_finite(vn) {
        let var = if !is_finite(xn) { "x" } else { "ẋ" };
        return end(
            state,
            Termination::Diverged,
            format!(
                "{var} became non-finite between t = {t} s and t = {} s",
                state.time(model)
            ),
        );
    }
    None
}

/// The result of a whole run.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// Why it ended.
    pub termination: Termination,
    /// A sentence saying when and why.
    pub detail: String,
    /// The final state.
    pub state: State,
}

/// Runs `model` to termination, feeding every row to `obs`.
pub fn run<O: Observer + ?Sized>(model: &Model, obs: &mut O) -> Outcome {
    let mut state = State::new(model);
    let termination = loop {
        if let Some(t) = step(model, &mut state, obs) {
            break t;
        }
    };
    // An episode still open when the run ends gets the termination as its exit cause.
    if let Some(ev) = state.events.last_mut() {
        if ev.t_exit.is_none() {
            ev.exit_cause = termination.as_str().to_string();
        }
    }
    let detail = state
        .termination
        .as_ref()
        .map(|(_, d)| d.clone())
        .unwrap_or_default();
    Outcome {
        termination,
        detail,
        state,
    }
}
