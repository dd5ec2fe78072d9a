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

use forcenav_control::controller::MobileController;
use forcenav_control::field::Field;
use forcenav_control::math::{is_finite, Vec2};
use forcenav_control::robot::PointMass;
use forcenav_control::supervisor::{GuardTerms, Mode, Transition};
use forcenav_control::Controller;
use serde::Serialize;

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

/// Everything that changes during a run.
#[derive(Clone, Debug)]
pub struct State {
    /// Control step index k (t = k / rate).
    pub k: u64,
    /// Position (m).
    pub x: Vec2,
    /// Velocity (m/s).
    pub v: Vec2,
    /// The robot's controller.
    pub controller: MobileController<Field>,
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
}

impl State {
    /// The initial state of `model`: at rest at the start, free mode.
    pub fn new(model: &Model) -> State {
        let controller = Controller::new(
            PointMass {
                mass: model.model_mass,
            },
            model.field.clone(),
            model.supervisor.clone(),
        );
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
            sensor: ForceSensor::new(model.noise_sigma, model.seed),
            zeno: VecDeque::with_capacity(cap.min(1 << 20)),
            events: Vec::with_capacity(64),
            mode_switches: 0,
            max_penetration: 0.0,
            max_force: 0.0,
            t_converged: None,
            termination: None,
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
    let contact = model.world.contact(x, v);
    let f_meas = state.sensor.measure(-contact.force_on_robot);
    let u = state.controller.step_xy(t, x, v, f_meas);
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
    if switched {
        state.mode_switches += 1;
    }
    let row = Row {
        t,
        mode: info.mode,
        x,
        v,
        f: f_meas,
        f_true: contact.force_on_robot.norm(),
        penetration: contact.penetration,
        phi: info.phi,
        grad: info.grad,
        force_integral: info.integral,
        eta: info.eta,
        tau: info.tau,
        u,
        guards: info.guards,
        armed: info.armed,
        episode: state.events.len() as u32,
        switched,
    };
    obs.row(&row);

    // Termination checks at t_k, in order of precedence.
    if !is_finite(u) || !info.phi.is_finite() {
        let what = if !is_finite(u) {
            "the command u"
        } else {
            "φ(x)"
        };
        return end(
            state,
            Termination::Diverged,
            format!("{what} became non-finite at t = {t} s"),
        );
    }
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

    let (xn, vn, fmax, pmax) = integrate_plant(
        &model.world,
        model.mass,
        u,
        x,
        v,
        model.period,
        model.substeps,
    );
    state.max_force = state.max_force.max(fmax);
    state.max_penetration = state.max_penetration.max(pmax);
    state.x = xn;
    state.v = vn;
    state.k += 1;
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
