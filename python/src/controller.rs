//! `Controller` and `ArmController`: forcenav's controller, one control sample per call, for
//! a plant or robot that is not forcenav's — a clone of the scenario's compiled controller
//! (`forcenav_sim::Model::controller`, or in space the `SpaceModel`'s), as the run loop's
//! state starts from, and stepped exactly as its control stage steps it (`Controller::step`
//! on the sample's state and measured force), so that fed the same samples it returns the
//! same commands bit for bit.
//!
//! `Controller` drives the point mass in the plane (2-vectors) or in space (3-vectors, a
//! scenario whose start and goal have three components): [`Point`] is the one code over the
//! dimension D, [`PointCtl`] the two compiled variants.
//!
//! The clock: the first call after construction or `reset()` may be at any finite t; every
//! later call must be at the previous t plus the control period T = 1/`sim.control_rate`,
//! within 1e-9 s, else `ValueError` (the laws integrate ∫Δf and ẋ_d at T, and the guards'
//! timers count samples).
//!
//! What it is not: it integrates no plant, reads no sensor model (the caller passes the
//! force it measured; the scenario's `[sensor]` is not applied) and decides no termination.

use forcenav_control::arm_control::{ArmRobot, JointState};
use forcenav_control::controller::MobileController;
use forcenav_control::field::{Field, NavigationField, Quadratic};
use forcenav_control::math::VecN;
use forcenav_control::supervisor::{ExitCause, Mode, StepInfo, Transition};
use forcenav_control::Controller as Ctl;
use forcenav_sim::scenario::CompiledController;
use numpy::PyArray1;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{array, finite_time, finite_vec, finite_vector, vector};
use crate::load::load;

/// Tolerance on the spacing of control samples (s).
pub const CLOCK_TOL: f64 = 1e-9;

/// The sample clock shared by both controllers.
#[derive(Clone, Copy, Debug)]
pub struct Clock {
    period: f64,
    last: Option<f64>,
}

impl Clock {
    /// A clock of period `period` with no sample yet.
    pub fn new(period: f64) -> Self {
        Clock { period, last: None }
    }

    /// Accepts `t` if it is the next sample; `ValueError` otherwise.
    pub fn tick(&mut self, t: f64) -> PyResult<()> {
        let t = finite_time(t)?;
        if let Some(prev) = self.last {
            let want = prev + self.period;
            if (t - want).abs() > CLOCK_TOL {
                return Err(PyValueError::new_err(format!(
                    "step at t = {t} s, but the last step was at t = {prev} s and the control \
                     period is {} s: the next step must be at t = {want} s (± {CLOCK_TOL:e} s); \
                     call reset() to start again",
                    self.period
                )));
            }
        }
        self.last = Some(t);
        Ok(())
    }
}

/// What both controllers report about the last sample (D: the task space's dimension).
#[derive(Clone, Copy, Debug)]
struct Memory<const D: usize = 2> {
    episode: u32,
    last: Option<StepInfo<D>>,
}

impl<const D: usize> Default for Memory<D> {
    fn default() -> Self {
        Memory {
            episode: 0,
            last: None,
        }
    }
}

impl<const D: usize> Memory<D> {
    fn record(&mut self, info: Option<&StepInfo<D>>) {
        if let Some(i) = info {
            if i.transition == Some(Transition::Hit) {
                self.episode += 1;
            }
            self.last = Some(*i);
        }
    }
}

fn transition_name(t: Option<Transition>) -> Option<&'static str> {
    t.map(|t| match t {
        Transition::Hit => "hit",
        Transition::Exit(ExitCause::Guard) => "guard",
        Transition::Exit(ExitCause::ContactLost) => "contact_lost",
    })
}

fn guards_dict<'py, const D: usize>(
    py: Python<'py>,
    info: Option<&StepInfo<D>>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    if let Some(i) = info {
        for w in i.guards.witnesses() {
            d.set_item(w.name, w.value)?;
        }
    }
    Ok(d)
}

fn info_dict<'py, const D: usize>(
    py: Python<'py>,
    info: Option<&StepInfo<D>>,
) -> PyResult<Option<Bound<'py, PyDict>>> {
    let Some(i) = info else { return Ok(None) };
    let d = PyDict::new(py);
    d.set_item("mode", i.mode.as_str())?;
    d.set_item("transition", transition_name(i.transition))?;
    d.set_item("phi", i.phi)?;
    d.set_item("grad", vector(py, i.grad))?;
    d.set_item("force", i.force)?;
    d.set_item("eta", vector(py, i.eta))?;
    d.set_item("tau", vector(py, i.tau))?;
    d.set_item("force_integral", i.integral)?;
    d.set_item("u_s", vector(py, i.u_s))?;
    d.set_item("curvature_accel", i.curvature_accel)?;
    d.set_item("armed", i.armed)?;
    d.set_item("guards", guards_dict(py, Some(i))?)?;
    Ok(Some(d))
}

fn mode_str(m: Mode) -> &'static str {
    m.as_str()
}

/// forcenav's hybrid controller of the point mass in dimension D, and what it reported.
#[derive(Clone, Debug)]
pub struct Point<F: NavigationField<D>, const D: usize> {
    ctl: MobileController<F, D>,
    mem: Memory<D>,
}

impl<F: NavigationField<D>, const D: usize> Point<F, D> {
    fn new(ctl: &MobileController<F, D>) -> Self
    where
        F: Clone,
    {
        Point {
            ctl: ctl.clone(),
            mem: Memory::default(),
        }
    }

    /// The vectors checked (each of D finite entries, [`crate::convert::VectorError`]
    /// naming it otherwise), then the clock, then one control step: the command u.
    fn step(
        &mut self,
        clock: &mut Clock,
        t: f64,
        x: &Bound<'_, PyAny>,
        v: &Bound<'_, PyAny>,
        f: &Bound<'_, PyAny>,
    ) -> PyResult<VecN<D>> {
        let (x, v, f) = (
            finite_vec::<D>(x, "x")?,
            finite_vec::<D>(v, "v")?,
            finite_vec::<D>(f, "f")?,
        );
        clock.tick(t)?;
        let u = self.ctl.step_xy(t, x, v, f);
        self.mem.record(self.ctl.info());
        Ok(u)
    }

    fn reset(&mut self) {
        self.ctl.reset();
        self.mem = Memory::default();
    }

    fn mode(&self) -> &'static str {
        mode_str(self.ctl.supervisor().mode())
    }
}

/// The compiled point controller of a scenario: in the plane or in space (each boxed: both
/// are tens of kilobytes, the 3-D one the larger).
#[derive(Clone, Debug)]
pub enum PointCtl {
    /// A 2-D scenario's (its field as compiled: quadratic, β, learned).
    Plane(Box<Point<Field, 2>>),
    /// A 3-D scenario's (the quadratic field).
    Space(Box<Point<Quadratic<3>, 3>>),
}

/// `$body` with `$p` bound to the [`Point`] of either variant of `$ctl`.
macro_rules! each {
    ($ctl:expr, $p:ident => $body:expr) => {
        match $ctl {
            PointCtl::Plane($p) => $body,
            PointCtl::Space($p) => $body,
        }
    };
}

/// Controller(scenario, set=None)
///
/// forcenav's hybrid velocity/force controller for a point-mass robot, stepped by your own
/// loop: `u = c.step(t, x, v, f)` once per control period. Built from a scenario (a built-in
/// name such as "fig05-disk-pi", a TOML path, or a dict from `forcenav.show`): its field
/// (goal, known obstacles), its `[controller]` gains, `robot.model_mass` and
/// `sim.control_rate` (`c.period`). The world, the plant and `[sensor]` of the scenario are
/// not used: you supply the measurements.
///
/// A 2-D scenario's controller takes and returns 2-vectors; a 3-D one's (start and goal with
/// three components, e.g. scenarios/space/fig05-3d.toml) 3-vectors (`c.dim`).
///
/// Raises ScenarioError for an invalid scenario and ValueError for an arm scenario (use
/// ArmController) or a baseline controller.kind.
#[pyclass(module = "forcenav", name = "Controller")]
pub struct Controller {
    point: PointCtl,
    clock: Clock,
    start: Vec<f64>,
    goal: Vec<f64>,
}

#[pymethods]
impl Controller {
    #[new]
    #[pyo3(signature = (scenario, set = None))]
    fn new(scenario: &Bound<'_, PyAny>, set: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let (_, _, model) = load(scenario, set)?;
        let (point, start, goal) = match &model.controller {
            CompiledController::Point(ctl) => (
                PointCtl::Plane(Box::new(Point::new(ctl))),
                model.start.as_slice().to_vec(),
                model.goal.as_slice().to_vec(),
            ),
            CompiledController::Space => {
                let space = model
                    .space
                    .as_deref()
                    .expect("a model compiled as 3-D carries its SpaceModel");
                (
                    PointCtl::Space(Box::new(Point::new(&space.controller))),
                    space.start.as_slice().to_vec(),
                    space.goal.as_slice().to_vec(),
                )
            }
            CompiledController::Baseline(b) => {
                return Err(PyValueError::new_err(format!(
                    "scenario `{}` selects controller.kind = \"{}\": the Python controller is the hybrid one",
                    model.spec.name,
                    b.name()
                )))
            }
            CompiledController::Arm(_) => {
                return Err(PyValueError::new_err(format!(
                    "scenario `{}` is an arm (robot.kind = \"arm\"): use forcenav.ArmController",
                    model.spec.name
                )))
            }
        };
        Ok(Controller {
            point,
            clock: Clock::new(model.period),
            start,
            goal,
        })
    }

    /// step(t, x, v, f) -> numpy.ndarray
    ///
    /// One control sample at time t (s): x, v the robot's position (m) and velocity (m/s)
    /// and f the measured force the robot exerts on the obstacle (N; minus the contact
    /// force on the robot), all in world axes as `dim`-vectors (2 in the plane, 3 in space).
    /// Returns the actuator force u = M·u_s + f of (3) (N), a `dim`-vector, to be held until
    /// the next sample.
    ///
    /// t must be the previous call's t plus `period` (± 1e-9 s); the first call after
    /// construction or reset() may be at any t. VectorError (a ValueError) naming the
    /// argument on a wrong shape or length or a non-finite entry; ValueError on a wrong t.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        x: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        f: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let clock = &mut self.clock;
        Ok(each!(&mut self.point, p => vector(py, p.step(clock, t, x, v, f)?)))
    }

    /// Back to the state before the first step (free mode, no episode, clock cleared).
    fn reset(&mut self) {
        each!(&mut self.point, p => p.reset());
        self.clock = Clock::new(self.clock.period);
    }

    /// The task space's dimension: 2 (a planar scenario) or 3 (a 3-D one), the length of
    /// every vector step() takes and returns.
    #[getter]
    fn dim(&self) -> usize {
        match self.point {
            PointCtl::Plane(_) => 2,
            PointCtl::Space(_) => 3,
        }
    }

    /// "free" (law (6)) or "contact" (law (10)): the mode after the last step's update.
    #[getter]
    fn mode(&self) -> &'static str {
        each!(&self.point, p => p.mode())
    }

    /// The guard terms at the last step, by name: g_force = ‖f‖ − f_on (G_nc (33a) fires when
    /// > 0); g_phi = φ(x) − φ(x_h), g_dir = −∇φᵀη, g_speed (G_c (33b) holds when all three
    /// are < 0; NaN in free mode). Empty before the first step.
    #[getter]
    fn guards<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        each!(&self.point, p => guards_dict(py, p.mem.last.as_ref()))
    }

    /// Number of the current or last contact episode (0 before the first hit).
    #[getter]
    fn episode(&self) -> u32 {
        each!(&self.point, p => p.mem.episode)
    }

    /// Everything the last step decided: mode, transition (None, "hit", "guard",
    /// "contact_lost"), phi, grad, force, eta, tau, force_integral, u_s, curvature_accel,
    /// armed, guards (grad, eta, tau and u_s as `dim`-vectors). None before the first step.
    #[getter]
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        each!(&self.point, p => info_dict(py, p.mem.last.as_ref()))
    }

    /// The control period T = 1/sim.control_rate (s).
    #[getter]
    fn period(&self) -> f64 {
        self.clock.period
    }

    /// The scenario's start position (m), a `dim`-vector.
    #[getter]
    fn start<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, self.start.clone())
    }

    /// The scenario's goal (m), a `dim`-vector.
    #[getter]
    fn goal<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, self.goal.clone())
    }

    /// The supervisor's configuration in force (gains, f_d, f_on, period, inertia bounds).
    #[getter]
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        each!(&self.point, p => config_dict(py, p.ctl.supervisor().config()))
    }

    fn __repr__(&self) -> String {
        format!(
            "<forcenav.Controller dim={} mode={} episode={} period={}>",
            self.dim(),
            self.mode(),
            self.episode(),
            self.clock.period
        )
    }
}

fn config_dict<'py>(
    py: Python<'py>,
    c: &forcenav_control::supervisor::SupervisorConfig,
) -> PyResult<Bound<'py, PyAny>> {
    let d = PyDict::new(py);
    d.set_item("period", c.period)?;
    d.set_item("f_d", c.f_d)?;
    d.set_item("f_on", c.f_on)?;
    d.set_item("stiffness", c.stiffness)?;
    d.set_item("k_d_free", c.k_d_free)?;
    d.set_item("k_d_contact", c.k_d_contact)?;
    d.set_item("k_f", c.k_f)?;
    d.set_item("k_i", c.k_i)?;
    d.set_item("inertia_bounds", c.inertia_bounds)?;
    Ok(d.into_any())
}

/// ArmController(scenario, set=None)
///
/// forcenav's controller for a planar n-link arm (the supervisor on the tip, the redundancy
/// resolution (12)–(16) into joint torques), stepped by your own loop:
/// `tau = c.step(t, q, qd, f_tip)`. Built from an arm scenario (e.g. "fig12-arm-disk-pi"):
/// the controller's kinematics and dynamics models, `[robot.arm]` parameters, field and gains.
/// Same clock rules as Controller.
///
/// Raises ScenarioError for an invalid scenario and ValueError for a point-mass scenario.
#[pyclass(module = "forcenav", name = "ArmController")]
pub struct ArmController {
    ctl: Ctl<ArmRobot, Field>,
    n: usize,
    clock: Clock,
    mem: Memory,
    q0: Vec<f64>,
    goal: [f64; 2],
    lengths: Vec<f64>,
    masses: Vec<f64>,
    link_radius: f64,
}

#[pymethods]
impl ArmController {
    #[new]
    #[pyo3(signature = (scenario, set = None))]
    fn new(scenario: &Bound<'_, PyAny>, set: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let (_, _, model) = load(scenario, set)?;
        match (&model.controller, &model.arm) {
            (CompiledController::Arm(ctl), Some(setup)) => {
                let n = setup.true_model.n_links();
                let links = setup.true_model.links();
                Ok(ArmController {
                    ctl: Ctl::clone(ctl),
                    n,
                    clock: Clock::new(model.period),
                    mem: Memory::default(),
                    q0: setup.q0.clone(),
                    goal: [model.goal.x, model.goal.y],
                    lengths: links.iter().map(|l| l.length).collect(),
                    masses: links.iter().map(|l| l.mass).collect(),
                    link_radius: setup.link_radius,
                })
            }
            _ => Err(PyValueError::new_err(format!(
                "scenario `{}` is not an arm (robot.kind = \"arm\"): use forcenav.Controller",
                model.spec.name
            ))),
        }
    }

    /// step(t, q, qd, f_tip) -> numpy.ndarray
    ///
    /// One control sample at time t (s): q the relative joint angles (rad, base first), qd
    /// their rates (rad/s), both of length n, and f_tip the measured force the tip exerts on
    /// the obstacle (N, world axes, 2-vector). Returns the joint torques 𝒯 of (16) (N·m), to
    /// be held until the next sample. Same clock rule and errors as Controller.step.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        f_tip: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = finite_vector(q, "q", self.n)?;
        let qd = finite_vector(qd, "qd", self.n)?;
        let f = finite_vec::<2>(f_tip, "f_tip")?;
        self.clock.tick(t)?;
        let js = JointState::new(&q, &qd);
        let tq = self.ctl.step(t, &js, f);
        self.mem.record(self.ctl.info());
        let tau = tq.as_slice().to_vec();
        if tau.iter().any(|x| !x.is_finite()) {
            return Err(PyRuntimeError::new_err(format!(
                "the arm controller produced a non-finite torque {tau:?} at t = {t} s \
                 (a singular configuration?)"
            )));
        }
        Ok(array(py, tau))
    }

    /// Back to the state before the first step (free mode, no episode, no touched points,
    /// clock cleared).
    fn reset(&mut self) {
        self.ctl.reset();
        self.clock = Clock::new(self.clock.period);
        self.mem = Memory::default();
    }

    /// "free" or "contact": the mode after the last step's update.
    #[getter]
    fn mode(&self) -> &'static str {
        mode_str(self.ctl.supervisor().mode())
    }

    /// The guard terms at the last step, by name (see Controller.guards).
    #[getter]
    fn guards<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        guards_dict(py, self.mem.last.as_ref())
    }

    /// Number of the current or last contact episode (0 before the first hit).
    #[getter]
    fn episode(&self) -> u32 {
        self.mem.episode
    }

    /// Everything the last step decided (see Controller.info).
    #[getter]
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        info_dict(py, self.mem.last.as_ref())
    }

    /// The control period T (s).
    #[getter]
    fn period(&self) -> f64 {
        self.clock.period
    }

    /// Number of joints n.
    #[getter]
    fn n(&self) -> usize {
        self.n
    }

    /// The scenario's start configuration (rad): the tip at the scenario's start, at rest.
    #[getter]
    fn q0<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, self.q0.clone())
    }

    /// The scenario's goal for the tip (m).
    #[getter]
    fn goal<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, self.goal.to_vec())
    }

    /// The true arm's link lengths (m), base first (what a plant should be built with).
    #[getter]
    fn link_lengths<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, self.lengths.clone())
    }

    /// The true arm's link masses (kg), base first.
    #[getter]
    fn link_masses<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, self.masses.clone())
    }

    /// The links' capsule radius in forcenav's plant (m).
    #[getter]
    fn link_radius(&self) -> f64 {
        self.link_radius
    }

    /// Tip position (m) of configuration q by the controller's kinematics model.
    fn tip_position<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = finite_vector(q, "q", self.n)?;
        Ok(vector(py, self.ctl.robot().kinematics().tip_position(&q)))
    }

    /// Number of tip positions in the touched-point memory (the null-space term (14)).
    #[getter]
    fn touched_points(&self) -> usize {
        self.ctl.robot().touched().len()
    }

    /// The supervisor's configuration in force.
    #[getter]
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        config_dict(py, self.ctl.supervisor().config())
    }

    fn __repr__(&self) -> String {
        format!(
            "<forcenav.ArmController n={} mode={} episode={} period={}>",
            self.n,
            self.mode(),
            self.mem.episode,
            self.clock.period
        )
    }
}
