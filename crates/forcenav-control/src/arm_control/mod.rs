//! The manipulator's realisation of the task-space law: redundancy resolution (12)–(16).
//!
//! What it is for: the supervisor ([`crate::supervisor`]) decides the mode and the task-space
//! input u_s of the tip — the free law (6) or the contact law (10) — exactly as for the
//! point mass. [`ArmRobot`] is the [`Robot`] that turns that u_s into joint torques for a
//! planar redundant arm (paper Sec. 3.4, analysed in Sec. 5.5, simulated in Sec. 6.2):
//!
//! 1. ẋ_d of (12): u_s integrated at the control rate into a tip reference *velocity*
//!    (instead of resolving accelerations, which builds up joint velocities), restarted from
//!    the measured tip velocity at every mode switch (bumpless transfer, paper-notes);
//! 2. the touched-point memory ([`TouchMemory`]): every tip position where a force is sensed
//!    in contact mode (‖f‖ > f_on) becomes an obstacle point of β;
//! 3. h = K_o ∂β/∂θ of (14), β of (5) over the control points along the links × (known
//!    obstacles ∪ touched points), leaving out the tip and the control points near it;
//! 4. θ̇_d = J†ẋ_d + (I − J†J)h of (13) with a damped pseudoinverse, and
//!    θ̈_d = J†(ẍ_d − J̇θ̇_d) of (15);
//! 5. the computed-torque law 𝒯 = M(θ̈_d + K_vj(θ̇_d − θ̇)) + Cθ̇ + G + Jᵀf of (16), with the
//!    controller's (possibly wrong, Table 3) dynamics model.
//!
//! Everything is preallocated in [`ArmRobot::new`]; [`Robot::command`] allocates nothing,
//! except when a joint-space detour is planned ([`detour`]: the search grid and its open list
//! at the first plan, the open list again when a later search outgrows it, the path at each).
//!
//! What it is not: it is not the plant (the simulator integrates the true arm), it does not
//! decide modes or guards (the supervisor does), it does not sense link contacts (the arm has
//! a single force sensor at the tip, Sec. 2: a link may press into an obstacle nobody has
//! touched with the tip yet — unless [`Sensing::TipTorque`] estimates them from the torques), and it is not a collision checker: control points only make
//! collisions unlikely (Sec. 2, Fig. 13). Its β is not φ's: the navigation field keeps its
//! own fixed obstacle set (paper-notes), the touched points only steer the null space.
//!
//! Deviations from the printed equations, all from paper-notes: (13) is used as printed,
//! without the second v_d τ of (18)/(34) (§1.8); ẋ_d restarts at every switch and (13)–(16)
//! also run in free mode with u_s of (6); the tip and the control points within
//! `touch_d` of it are left out of β (the tip is meant to touch, and one zero factor of the
//! product β would cancel the whole gradient).
//!
//! A property of (5)/(14) as printed, kept here: β is a *product*, so ∂β/∂θ carries the
//! factor β itself. With a dense touched-point memory near the links (tens of points per
//! control point, each factor < 1) β underflows toward 0 and h with it (the values for the
//! arm-controller benchmark's layouts: BENCHMARKS.md, "β's underflow in the arm-controller
//! benchmark"). The null-space term is strongest for a few isolated obstacle points.
//!
//! Construction: [`ArmRobot::with_supervisor`] takes the arm's own parameters ([`ArmParams`])
//! and reads what the arm shares with the supervisor — the control period T of (12) and the
//! contact threshold f_on of G_nc — from the [`SupervisorConfig`] that will drive it, and the
//! known obstacles from the map. [`ArmRobot::new`] takes the same values spelled out in one
//! [`ArmControlConfig`]. Either computes the eigenvalue bounds of the task-space inertia Λ
//! that [`Robot::inertia_bounds`] reports and [`Controller::new`] hands to the supervisor.
//!
//! Submodules (re-exported here):
//! - [`touch_memory`]: [`TouchMemory`], the touched points — storage and queries, no β;
//! - [`observer`]: [`MomentumObserver`], link contacts from the joint torques (`sensing =
//!   "tip+torque"`), whose estimated obstacle points join the touched points;
//! - [`detour`]: [`Detour`], joint-space detours round what the arm has touched after a
//!   deadlock (paper-notes §2.16f), replacing θ̇_d of (13) while one is followed;
//! - [`link_guard`]: [`LinkGuard`], the observer's last link contact as a one-sided
//!   constraint on θ̇_d (the link may not be driven further into it);
//! - [`null_space`]: [`NullSpaceGradient`], [`control_points`] and β, ∂β/∂θ of (14) over
//!   them — the gradient h, not its projection (13), and the bounded form's gain
//!   (paper-notes §2.16c);
//! - `config`: [`ArmParams`] and [`ArmControlConfig`];
//! - `inertia`: [`task_inertia_eigenvalues`] and the sampled Λ bounds;
//! - `joint_state`: [`JointState`] and [`Torques`];
//! - `command`: the stages of [`Robot::command`], each a function, in the order above.
//!
//! Besides (12)–(16), [`ArmRobot`] keeps θ̇_d within `rate_command_limit` (the drives' rate
//! limit) and reports the task-space command Λ̂u_s + f ([`ArmStepInfo::u_task`]). With
//! [`Sensing::TipTorque`] it also enforces the [`LinkGuard`] on θ̇_d after (13). Two
//! options keep an unmodelled push from running away (paper-notes §2.16e):
//! `force_compensation_limit` caps the force that Jᵀf of (16) cancels, and
//! [`AntiWindup::LeadOnly`] lets ẋ_d lag a tip that runs faster than it.
//!
//! [`Controller::new`]: crate::controller::Controller::new

mod command;
mod config;
pub mod detour;
mod inertia;
mod joint_state;
pub mod link_guard;
pub mod null_space;
pub mod observer;
mod step_info;
pub mod touch_memory;

pub use config::{AntiWindup, ArmControlConfig, ArmParams};
use inertia::sampled_inertia_bounds;
pub use inertia::task_inertia_eigenvalues;

pub use detour::{
    Detour, DetourCommand, DetourConfig, DetourContext, DetourEvent, DetourEventKind, DetourPhase,
    DetourStep, NoPath,
};
pub use joint_state::{JointState, Torques};
pub use link_guard::LinkGuard;
pub use null_space::{control_points, NullSpaceGradient};
pub use observer::{MomentumObserver, ObserverConfig, Sensing};
pub use step_info::ArmStepInfo;
pub use touch_memory::TouchMemory;

use nalgebra::{DMatrix, DVector};

use crate::arm::{ArmData, ArmModel};
use crate::field::KnownObstacle;
use crate::math::Vec2;
use crate::robot::{Robot, TaskState};
use crate::supervisor::{StepInfo, SupervisorConfig};
use command::SampleReport;
use null_space::NullSpaceTerm;

/// The redundant manipulator as a [`Robot`]: the realisation (12)–(16) of the supervisor's
/// task-space input u_s for the tip (module doc).
///
/// ```
/// use forcenav_control::arm::{paper_3r, paper_3r_start};
/// use forcenav_control::arm_control::{ArmControlConfig, ArmRobot, JointState};
/// use forcenav_control::controller::Controller;
/// use forcenav_control::field::Field;
/// use forcenav_control::math::vec2;
/// use forcenav_control::supervisor::SupervisorConfig;
///
/// let robot = ArmRobot::new(paper_3r(), paper_3r(), ArmControlConfig::example());
/// assert_eq!(robot.control_points().len(), 33);
/// let field = Field::quadratic(vec2(0.375, 0.6), 1.0);
/// let mut ctl = Controller::new(robot, field, SupervisorConfig::example());
/// let state = JointState::new(&paper_3r_start(), &[0.0; 3]);
/// let tau = ctl.step(0.0, &state, vec2(0.0, 0.0)); // joint torques (N·m)
/// assert_eq!(tau.n, 3);
/// ```
#[derive(Clone, Debug)]
pub struct ArmRobot {
    kin: ArmModel,
    dynm: ArmModel,
    cfg: ArmControlConfig,
    n: usize,
    points: Vec<(usize, f64)>,
    touch: TouchMemory,
    /// With a detour: the link contacts the observer located, for the detour's search only
    /// (without a detour they join `touch`, and the null space of (14)).
    link_touch: TouchMemory,
    /// The link-contact observer (`Sensing::TipTorque`).
    observer: Option<MomentumObserver>,
    /// The observer's last link contact as a constraint on θ̇_d.
    link_guard: LinkGuard,
    /// Joint-space detours (`cfg.detour`).
    detour: Option<Detour>,
    data: ArmData,
    /// Tip Jacobian J (2×n, kinematics model).
    jac: DMatrix<f64>,
    /// Damped pseudoinverse J† (n×2).
    pinv: DMatrix<f64>,
    /// Joint positions o₀ … oₙ (oₙ the tip), kinematics model.
    joints: Vec<Vec2>,
    /// ∂β/∂θ (n).
    dbeta: DVector<f64>,
    /// θ̇_d (n).
    qd_des: DVector<f64>,
    /// θ̈_d (n).
    qdd_des: DVector<f64>,
    /// θ̈_d + K_vj(θ̇_d − θ̇) (n).
    acc: DVector<f64>,
    /// M̂⁻¹Jᵀ (n×2), for Λ̂ of the task-space command.
    minv_jt: DMatrix<f64>,
    /// N = I − J†J (n×n) of (13), for the bounded null-space form's curvature bound.
    nproj: DMatrix<f64>,
    /// L̂ of the last [`NullSpaceTerm::beta_gradient`] (1/rad²).
    curvature: f64,
    xd_dot: Vec2,
    started: bool,
    bounds: (f64, f64),
    last: ArmStepInfo,
}

impl ArmRobot {
    /// Builds the controller's side of the arm from one flat [`ArmControlConfig`] (see
    /// [`ArmRobot::with_supervisor`] to take the shared values from the supervisor).
    ///
    /// `kinematics`: the geometry the controller uses for the tip position, J, J̇θ̇ and the
    /// control points (nominal unless a scenario says otherwise); `dynamics`: the
    /// computed-torque model (M, C, G) of (16), possibly with Table 3 errors
    /// ([`ArmModel::scaled`]). Jᵀf uses the kinematics' J.
    ///
    /// Computes and sets the eigenvalue bounds of the task-space inertia Λ that
    /// [`Robot::inertia_bounds`] reports, over a coarse sample of configurations (described at
    /// [`ArmRobot::set_inertia_bounds`]); [`Controller::new`] hands them to the supervisor's
    /// strict speed test. Allocates every workspace; nothing allocates later.
    ///
    /// [`Controller::new`]: crate::controller::Controller::new
    ///
    /// # Panics
    /// If the two models have different numbers of links, or a parameter is out of range
    /// (period, spacings and cell not positive and finite; gains, damping, thresholds and
    /// `touch_d` negative or not finite; `force_compensation_limit` not positive).
    pub fn new(kinematics: ArmModel, dynamics: ArmModel, cfg: ArmControlConfig) -> Self {
        let n = kinematics.n_links();
        assert_eq!(
            dynamics.n_links(),
            n,
            "the kinematics model has {n} links, the dynamics model {}",
            dynamics.n_links()
        );
        let pos = |v: f64| v.is_finite() && v > 0.0;
        let nonneg = |v: f64| v.is_finite() && v >= 0.0;
        assert!(pos(cfg.period), "period = {}", cfg.period);
        for (name, v) in [
            ("k_vj", cfg.k_vj),
            ("k_o", cfg.k_o),
            ("touch_d", cfg.touch_d),
            ("pinv_lambda", cfg.pinv_lambda),
            ("pinv_eps", cfg.pinv_eps),
            ("f_on", cfg.f_on),
        ] {
            assert!(nonneg(v), "{name} = {v}, but it must be finite and ≥ 0");
        }
        assert!(
            cfg.force_compensation_limit > 0.0,
            "force_compensation_limit = {}, but it must be > 0 (∞: none)",
            cfg.force_compensation_limit
        );
        assert!(
            cfg.rate_command_limit.is_empty()
                || (cfg.rate_command_limit.len() == n
                    && cfg.rate_command_limit.iter().all(|&l| l > 0.0)),
            "rate_command_limit = {:?}: empty or {n} positive values",
            cfg.rate_command_limit
        );
        let points = control_points(&kinematics, cfg.control_point_spacing);
        // Cells of d/2: a query of radius d visits 3×3 to 5×5 cells, about twice the disk's
        // area in candidates.
        let touch = TouchMemory::new(
            cfg.touch_spacing,
            cfg.touch_capacity,
            (0.5 * cfg.touch_d).max(cfg.touch_spacing),
        );
        let bounds = sampled_inertia_bounds(&kinematics, &dynamics, cfg.pinv_eps);
        let observer = observer::build(&kinematics, &dynamics, cfg.sensing, cfg.period);
        let detour = cfg.detour.map(|d| Detour::new(&kinematics, d));
        let link_touch = TouchMemory::new(
            cfg.touch_spacing,
            if detour.is_some() {
                cfg.touch_capacity
            } else {
                1
            },
            (0.5 * cfg.touch_d).max(cfg.touch_spacing),
        );
        ArmRobot {
            data: ArmData::new(&dynamics),
            kin: kinematics,
            dynm: dynamics,
            cfg,
            n,
            points,
            touch,
            link_touch,
            observer,
            link_guard: LinkGuard::default(),
            detour,
            jac: DMatrix::zeros(2, n),
            pinv: DMatrix::zeros(n, 2),
            joints: vec![Vec2::zeros(); n + 1],
            dbeta: DVector::zeros(n),
            qd_des: DVector::zeros(n),
            qdd_des: DVector::zeros(n),
            acc: DVector::zeros(n),
            minv_jt: DMatrix::zeros(n, 2),
            nproj: DMatrix::identity(n, n),
            curvature: 0.0,
            xd_dot: Vec2::zeros(),
            started: false,
            bounds,
            last: ArmStepInfo::initial(),
        }
    }

    /// Builds the controller's side of the arm for the supervisor configuration `supervisor`
    /// that will drive it: the arm's own parameters `params`, the control period and f_on
    /// taken from `supervisor`, and the map's known obstacles `known` (the navigation field's
    /// [`Field::obstacles`](crate::field::Field::obstacles)). Otherwise as [`ArmRobot::new`]
    /// (the inertia bounds included).
    ///
    /// ```
    /// use forcenav_control::arm::paper_3r;
    /// use forcenav_control::arm_control::{ArmParams, ArmRobot};
    /// use forcenav_control::robot::Robot;
    /// use forcenav_control::supervisor::SupervisorConfig;
    /// let sup = SupervisorConfig::default();
    /// let robot = ArmRobot::with_supervisor(paper_3r(), paper_3r(), ArmParams::example(), &sup, &[]);
    /// assert_eq!(robot.config().period, sup.period);
    /// let (lo, hi) = robot.inertia_bounds(); // sampled Λ bounds (kg)
    /// assert!(0.0 < lo && lo <= hi);
    /// ```
    ///
    /// # Panics
    /// As [`ArmRobot::new`].
    pub fn with_supervisor(
        kinematics: ArmModel,
        dynamics: ArmModel,
        params: ArmParams,
        supervisor: &SupervisorConfig,
        known: &[KnownObstacle],
    ) -> Self {
        ArmRobot::new(
            kinematics,
            dynamics,
            ArmControlConfig::new(params, supervisor, known),
        )
    }

    /// The control points (link, s) of β (5): s metres from joint `link` (0-based) along it.
    /// The tip is the last one.
    pub fn control_points(&self) -> &[(usize, f64)] {
        &self.points
    }

    /// The touched-point memory (tip positions where a force was sensed in contact mode).
    pub fn touched(&self) -> &TouchMemory {
        &self.touch
    }

    /// The touched-point memory, mutable: to seed it from a prior run or a replay.
    pub fn touched_mut(&mut self) -> &mut TouchMemory {
        &mut self.touch
    }

    /// The link-contact observer, when `sensing` is [`Sensing::TipTorque`].
    pub fn observer(&self) -> Option<&MomentumObserver> {
        self.observer.as_ref()
    }

    /// The joint-space detour, when `detour` is configured.
    pub fn detour(&self) -> Option<&Detour> {
        self.detour.as_ref()
    }

    /// What the last [`Robot::command`] computed.
    pub fn last(&self) -> &ArmStepInfo {
        &self.last
    }

    /// The kinematics model (tip, J, control points).
    pub fn kinematics(&self) -> &ArmModel {
        &self.kin
    }

    /// The computed-torque model (M, C, G of (16)).
    pub fn dynamics(&self) -> &ArmModel {
        &self.dynm
    }

    /// The configuration.
    pub fn config(&self) -> &ArmControlConfig {
        &self.cfg
    }

    /// Overrides the eigenvalue bounds of the task-space inertia Λ that
    /// [`Robot::inertia_bounds`] reports (kg). By default [`ArmRobot::new`] takes them over
    /// a coarse sample of configurations: θ₁ = 0 (the eigenvalues do not depend on the base
    /// angle), θ₂…θₙ on 2048 quasi-random points of [−π, π)^(n−1), keeping those with
    /// σ_min(J) ≥ `pinv_eps` (near singularities Λ is unbounded); (0, ∞) when none
    /// qualifies. Use [`task_inertia_eigenvalues`] for the values at one configuration (e.g.
    /// the start). Only the strict speed test of (30)/(33b) uses them.
    pub fn set_inertia_bounds(&mut self, bounds: (f64, f64)) {
        self.bounds = bounds;
    }

    /// β of (5) over the control points and ∂β/∂θ into `self.dbeta` (see
    /// [`null_space`]); the joint positions land in `self.joints`, the curvature bound L̂ in
    /// `self.curvature`.
    fn beta_gradient(&mut self, q: &[f64]) -> f64 {
        let term = NullSpaceTerm {
            kinematics: &self.kin,
            points: &self.points,
            known: &self.cfg.known,
            touched: &self.touch,
            touch_d: self.cfg.touch_d,
            mode: self.cfg.null_space,
            null_projector: &self.nproj,
        };
        let (beta, curvature) = term.beta_gradient(q, &mut self.joints, &mut self.dbeta);
        self.curvature = curvature;
        beta
    }
}

impl Robot for ArmRobot {
    type State = JointState;
    type Command = Torques;

    /// The tip's position and velocity J(θ)θ̇, from the kinematics model.
    fn task_state(&self, state: &JointState) -> TaskState {
        let n = self.n;
        assert_eq!(state.n, n, "a {}-joint state for a {n}-link arm", state.n);
        let (q, qd) = (state.q(), state.qd());
        let last = n - 1;
        let l = self.kin.links()[last].length;
        TaskState {
            x: self.kin.tip_position(q),
            v: self.kin.point_velocity(q, qd, last, l),
        }
    }

    /// Eigenvalue bounds of the task-space inertia Λ = (J M⁻¹ Jᵀ)⁻¹ of the dynamics model
    /// with the kinematics' J, over the sample described at [`ArmRobot::set_inertia_bounds`]
    /// (or as set there).
    fn inertia_bounds(&self) -> (f64, f64) {
        self.bounds
    }

    /// One control sample: (12) → touched points → (14) → (13), (15) → (16). Allocates
    /// nothing.
    ///
    /// # Panics
    /// If `state.n` is not the arm's number of links.
    fn command(&mut self, t: f64, state: &JointState, info: &StepInfo, f: Vec2) -> Torques {
        let n = self.n;
        assert_eq!(state.n, n, "a {}-joint state for a {n}-link arm", state.n);
        let (q, qd) = (state.q(), state.qd());
        let v = self.tip_velocity(q, qd);
        let (xd, xdd) = self.reference_velocity(v, info);
        let fnorm = f.norm();
        let link = self.sense_contacts(t, (q, qd), f, fnorm, info);
        let sigma_min = self.pseudoinverse();
        let null_space = self.null_space_term(q);
        let detoured = self.detour_rates(t, q, info, fnorm, link);
        let rate_scale = self.joint_rates(t, xd, detoured);
        self.joint_acceleration(q, xdd, detoured);
        let (out, f_c) = self.torques((q, qd), f, fnorm);
        let u_task = self.task_force(q, xdd, f_c);
        let sample = SampleReport {
            sigma_min,
            detoured,
            rate_scale,
            u_task,
        };
        self.last = self.report(xd, null_space, sample);
        if let Some(o) = self.observer.as_mut() {
            o.applied(out.as_slice());
        }
        out
    }

    /// Clears ẋ_d (the next command restarts it from the measured velocity) and the
    /// touched-point memory (back to its initial spacing).
    fn reset(&mut self) {
        self.xd_dot = Vec2::zeros();
        self.started = false;
        self.touch.clear();
        self.link_touch.clear();
        if let Some(o) = self.observer.as_mut() {
            o.reset();
        }
        self.link_guard.reset();
        if let Some(d) = self.detour.as_mut() {
            d.reset();
        }
        self.last = ArmStepInfo::initial();
    }
}

#[cfg(test)]
mod test_util;

#[cfg(test)]
mod tests {
    use super::command::{resolve, store_link_contact};
    use super::*;
    use crate::arm::{
        crba, damped_pinv, forward_dynamics, nonlinear_effects, paper_3r, paper_3r_start,
    };
    use crate::arm_control::test_util::*;
    use crate::controller::Controller;
    use crate::field::Field;
    use crate::math::vec2;
    use crate::supervisor::{Mode, SupervisorConfig, Transition};
    use nalgebra::{DMatrix, DVector};

    #[test]
    fn resolved_rates_track_the_reference_and_the_null_space_is_invisible() {
        let model = paper_3r();
        let mut j = DMatrix::zeros(2, 3);
        let mut p = DMatrix::zeros(3, 2);
        let mut out = DVector::zeros(3);
        let mut rng = Rng(3);
        let mut tested = 0;
        for _ in 0..200 {
            let q = [
                rng.uniform(-3.0, 3.0),
                rng.uniform(-3.0, 3.0),
                rng.uniform(-3.0, 3.0),
            ];
            model.tip_jacobian_into(&q, &mut j);
            let info = damped_pinv(&j, 0.05, 0.05, &mut p);
            if info.sigma_min <= 0.05 {
                continue;
            }
            let h = DVector::from_fn(3, |_, _| rng.uniform(-2.0, 2.0));
            // The null-space part alone: J (I − J†J) h = 0.
            resolve(&j, &p, Vec2::zeros(), &h, &mut out);
            let jn = &j * &out;
            assert!(jn.norm() < 1e-9, "J(I − J†J)h = {jn}");
            // J θ̇_d = ẋ_d.
            let xd = vec2(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5));
            resolve(&j, &p, xd, &h, &mut out);
            let v = &j * &out;
            assert!((v[0] - xd.x).abs() < 1e-9 && (v[1] - xd.y).abs() < 1e-9);
            // Same as the printed form J†ẋ_d + (I − J†J)h.
            let printed = &p * DVector::from_column_slice(&[xd.x, xd.y])
                + (DMatrix::identity(3, 3) - &p * &j) * &h;
            assert!((printed - &out).norm() < 1e-12);
            tested += 1;
        }
        assert!(tested > 100);

        // Through `command`, with obstacles felt (h ≠ 0).
        let mut r = obstacle_robot(0.05);
        let q = paper_3r_start();
        let s = JointState::new(&q, &[0.1, -0.2, 0.3]);
        let info = step_info(Mode::Free, vec2(0.3, -0.1), None);
        r.command(0.0, &s, &info, Vec2::zeros());
        let last = *r.last();
        assert!(last.h_norm > 1e-3, "h = {}", last.h_norm);
        assert!(last.sigma_min > 0.05);
        model.tip_jacobian_into(&q, &mut j);
        let qd_des = DVector::from_column_slice(&last.qd_des[..3]);
        let v = &j * qd_des;
        assert!((v[0] - last.xd_dot.x).abs() < 1e-9 && (v[1] - last.xd_dot.y).abs() < 1e-9);
    }

    #[test]
    fn bumpless_restart_integration_and_force_feedforward() {
        let model = paper_3r();
        let q = paper_3r_start();
        let qd = [0.2, -0.1, 0.05];
        let s = JointState::new(&q, &qd);
        let v = model.point_velocity(&q, &qd, 2, 0.1);
        let mut r = paper_robot(ArmControlConfig::example());
        let u = vec2(1.0, -2.0);
        // First call: ẋ_d = measured ẋ, then integrated.
        r.command(0.0, &s, &step_info(Mode::Free, u, None), Vec2::zeros());
        assert_eq!(r.last().xd_dot, v);
        r.command(0.001, &s, &step_info(Mode::Free, u, None), Vec2::zeros());
        assert!((r.last().xd_dot - (v + u * 1e-3)).norm() < 1e-15);
        // A switch restarts it from the measurement.
        let f = vec2(0.3, -0.4);
        r.command(
            0.002,
            &s,
            &step_info(Mode::Contact, u, Some(Transition::Hit)),
            f,
        );
        assert_eq!(r.last().xd_dot, v);
        assert_eq!(r.touched().len(), 1);
        // Reset clears both.
        r.reset();
        assert_eq!(r.touched().len(), 0);
        let rest = JointState::new(&q, &[0.0; 3]);
        // At rest, u_s = 0, no obstacles, G = 0: 𝒯 = Jᵀ f exactly.
        let t = r.command(
            0.0,
            &rest,
            &step_info(Mode::Contact, Vec2::zeros(), None),
            f,
        );
        let mut j = DMatrix::zeros(2, 3);
        model.tip_jacobian_into(&q, &mut j);
        let jtf = j.transpose() * DVector::from_column_slice(&[f.x, f.y]);
        for k in 0..3 {
            assert!((t.tau[k] - jtf[k]).abs() < 1e-15, "{t:?} vs {jtf}");
        }
        assert!(t.tau[3..].iter().all(|&x| x == 0.0));
        // No force in contact mode (f_on = 0): nothing remembered beyond the first.
        r.command(
            0.001,
            &rest,
            &step_info(Mode::Contact, Vec2::zeros(), None),
            Vec2::zeros(),
        );
        assert_eq!(r.touched().len(), 1);
    }

    #[test]
    fn torque_is_the_computed_torque_law() {
        // 𝒯 = M(θ̈_d + K_vj(θ̇_d − θ̇)) + C θ̇ + G + Jᵀ f with a gravity model and model error.
        let kin = paper_3r();
        let dynm = paper_3r()
            .with_gravity(vec2(0.0, -9.81))
            .unwrap()
            .scaled(1.2, 1.2)
            .unwrap();
        let mut r = ArmRobot::new(kin.clone(), dynm.clone(), ArmControlConfig::example());
        let q = [0.9, -1.1, 0.4];
        let qd = [0.3, 0.2, -0.4];
        let f = vec2(0.1, 0.05);
        let t = r.command(
            0.0,
            &JointState::new(&q, &qd),
            &step_info(Mode::Contact, vec2(0.2, 0.1), None),
            f,
        );
        let last = *r.last();
        let mut data = ArmData::new(&dynm);
        let m = crba(&dynm, &mut data, &q).clone();
        let nle = nonlinear_effects(&dynm, &mut data, &q, &qd).clone();
        let a = DVector::from_fn(3, |k, _| last.qdd_des[k] + 50.0 * (last.qd_des[k] - qd[k]));
        let mut j = DMatrix::zeros(2, 3);
        kin.tip_jacobian_into(&q, &mut j);
        let want = &m * a + nle + j.transpose() * DVector::from_column_slice(&[f.x, f.y]);
        for k in 0..3 {
            assert!((t.tau[k] - want[k]).abs() < 1e-12, "{t:?} vs {want}");
        }
        // θ̈_d = J†(ẍ_d − J̇θ̇_d) with J̇ along θ̇_d.
        let mut p = DMatrix::zeros(3, 2);
        damped_pinv(&j, 0.05, 0.05, &mut p);
        let jd = kin.tip_jdot_qd(&q, &last.qd_des[..3]);
        let want = &p * DVector::from_column_slice(&[0.2 - jd.x, 0.1 - jd.y]);
        for k in 0..3 {
            assert!((last.qdd_des[k] - want[k]).abs() < 1e-12);
        }
    }

    /// RK4 of the true arm over `dt`, torque held.
    fn rk4(
        model: &ArmModel,
        data: &mut ArmData,
        q: &mut [f64; 3],
        qd: &mut [f64; 3],
        tau: &[f64],
        dt: f64,
    ) {
        let mut f = |q: &[f64; 3], qd: &[f64; 3]| -> [f64; 3] {
            let a = forward_dynamics(model, data, q, qd, tau);
            [a[0], a[1], a[2]]
        };
        let add = |x: &[f64; 3], k: f64, y: &[f64; 3]| {
            [x[0] + k * y[0], x[1] + k * y[1], x[2] + k * y[2]]
        };
        let a1 = f(q, qd);
        let v1 = *qd;
        let (q2, v2) = (add(q, dt / 2.0, &v1), add(qd, dt / 2.0, &a1));
        let a2 = f(&q2, &v2);
        let (q3, v3) = (add(q, dt / 2.0, &v2), add(qd, dt / 2.0, &a2));
        let a3 = f(&q3, &v3);
        let (q4, v4) = (add(q, dt, &v3), add(qd, dt, &a3));
        let a4 = f(&q4, &v4);
        for i in 0..3 {
            q[i] += dt / 6.0 * (v1[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
            qd[i] += dt / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
        }
    }

    struct Run {
        t_conv: f64,
        final_err: f64,
        max_rate: f64,
        /// max ‖θ̇_d − θ̇‖ after the first second.
        max_track: f64,
    }

    /// Free-mode closed loop: supervisor + quadratic field + ArmRobot, plant = paper arm,
    /// control 1 kHz, RK4 10 substeps, 60 s.
    fn closed_loop(dynamics: ArmModel) -> Run {
        let plant = paper_3r();
        let goal = vec2(0.375, 0.6);
        let robot = ArmRobot::new(paper_3r(), dynamics, ArmControlConfig::example());
        let field = Field::quadratic(goal, 1.0);
        let mut ctl = Controller::new(robot, field, SupervisorConfig::example());
        let mut data = ArmData::new(&plant);
        let mut q = paper_3r_start();
        let mut qd = [0.0; 3];
        let (t_end, t_ctl) = (60.0, 1e-3);
        let steps = (t_end / t_ctl) as usize;
        let mut t_conv = 0.0;
        let mut max_rate = 0.0f64;
        let mut max_track = 0.0f64;
        for k in 0..steps {
            let t = k as f64 * t_ctl;
            let s = JointState::new(&q, &qd);
            let err = (plant.tip_position(&q) - goal).norm();
            if err >= 1e-3 {
                t_conv = t + t_ctl;
            }
            let tau = ctl.step(t, &s, Vec2::zeros());
            assert_eq!(ctl.supervisor().mode(), Mode::Free);
            if t >= 1.0 {
                let d = ctl.robot().last().qd_des;
                let e = (0..3).map(|i| (d[i] - qd[i]).powi(2)).sum::<f64>().sqrt();
                max_track = max_track.max(e);
            }
            for _ in 0..10 {
                rk4(
                    &plant,
                    &mut data,
                    &mut q,
                    &mut qd,
                    tau.as_slice(),
                    t_ctl / 10.0,
                );
            }
            max_rate = qd.iter().fold(max_rate, |m, x| m.max(x.abs()));
            assert!(q.iter().chain(&qd).all(|x| x.is_finite()));
        }
        Run {
            t_conv,
            final_err: (plant.tip_position(&q) - goal).norm(),
            max_rate,
            max_track,
        }
    }

    #[test]
    fn closed_loop_converges_with_the_true_and_a_50_percent_wrong_model() {
        let exact = closed_loop(paper_3r());
        let wrong = closed_loop(paper_3r().scaled(1.5, 1.5).unwrap());
        println!(
            "true model: within 1 mm from t = {:.3} s, final error {:.2e} m, max |θ̇| {:.3} rad/s, \
             max ‖θ̇_d − θ̇‖ after 1 s {:.2e} rad/s",
            exact.t_conv, exact.final_err, exact.max_rate, exact.max_track
        );
        println!(
            "50 % error: within 1 mm from t = {:.3} s, final error {:.2e} m, max |θ̇| {:.3} rad/s, \
             max ‖θ̇_d − θ̇‖ after 1 s {:.2e} rad/s (Δt = {:+.3} s)",
            wrong.t_conv,
            wrong.final_err,
            wrong.max_rate,
            wrong.max_track,
            wrong.t_conv - exact.t_conv
        );
        for run in [&exact, &wrong] {
            assert!(run.t_conv < 60.0 && run.final_err < 1e-3);
            assert!(run.max_rate < 3.0, "max |θ̇| = {}", run.max_rate);
        }
    }

    // Tip-only sensing, a generated arm world's `unsafe` end by a tip force above 30 N
    // (docs/paper-notes.md §2.16e, "The compensation +Jᵀf of (16) at the wrong point"): the
    // side of the last link, within a link radius behind the tip's end, lies on a disk, so
    // the tip sensor feels the contact; (16) cancels it with Jᵀf at the tip's end while the
    // obstacle pushes about 9 mm further back. The couple left over turns the tip into the
    // disk, the velocity loop K_vj cannot hold joint 3 against it, and the anti-windup keeps
    // ẋ_d within 2 cm/s of the tip, so the contact law cannot win it back and the true force
    // runs away within a fraction of a second of the hit. Capping the force that (16)
    // cancels lets the contact itself brake the arm.
    /// The paper arm at its start pose (link 3 along +x) moving its tip up at 2.7 cm/s into
    /// a disk (radius 37 mm) whose surface touches link 3's capsule 9 mm behind the tip's
    /// end, in contact mode under the contact law (10) without sliding (fig12's gains). The
    /// plant applies K δ (K = 10⁴ N/m) at the deepest point of link 3's axis, through that
    /// point's Jacobian; the sensor reports it as the tip force while that point lies within
    /// r = 1 cm of the tip's end. Returns the peak force (N) and the peak |θ̇₃| (rad/s) over
    /// 0.5 s, stopping once the force passes 30 N.
    fn side_contact_run(force_compensation_limit: f64) -> (f64, f64) {
        let plant = paper_3r();
        let (r, stiffness, radius) = (0.01, 1e4, 0.037);
        let cfg = ArmControlConfig {
            k_vj: 100.0,
            k_o: 0.0,
            force_compensation_limit,
            ..ArmControlConfig::example()
        };
        let mut robot = paper_robot(cfg);
        let joints = |q: &[f64; 3]| {
            let mut o = [Vec2::zeros(); 4];
            plant.joint_positions_into(q, &mut o);
            o
        };
        let mut q = paper_3r_start();
        let wrist = joints(&q)[2];
        // The disk's surface 0.1 mm off the capsule's top at s = 0.091 m.
        let center = wrist + vec2(0.091, r + radius + 1e-4);
        // Joint rates moving the tip up at 2.7 cm/s.
        let mut j = DMatrix::zeros(2, 3);
        plant.tip_jacobian_into(&q, &mut j);
        let mut p = DMatrix::zeros(3, 2);
        damped_pinv(&j, 0.05, 0.05, &mut p);
        let w = &p * DVector::from_column_slice(&[0.0, 0.027]);
        let mut qd = [w[0], w[1], w[2]];
        // The contact at q: the generalized force on the plant and the sensed f (the force
        // the robot exerts, zero when the contact is not in the tip's zone).
        let contact = |q: &[f64; 3]| -> ([f64; 3], Vec2) {
            let o = joints(q);
            let (a, b) = (o[2], o[3]);
            let d = b - a;
            let len = d.norm();
            let s = ((center - a).dot(&d) / len).clamp(0.0, len);
            let pt = a + d * (s / len);
            let delta = radius + r - (pt - center).norm();
            if delta <= 0.0 {
                return ([0.0; 3], Vec2::zeros());
            }
            let f_env = (pt - center).normalize() * (stiffness * delta);
            let tau = [
                crate::math::cross(pt - o[0], f_env),
                crate::math::cross(pt - o[1], f_env),
                crate::math::cross(pt - o[2], f_env),
            ];
            let sensed = if s >= len - r { -f_env } else { Vec2::zeros() };
            (tau, sensed)
        };
        let mut data = ArmData::new(&plant);
        let (period, sub) = (1e-3, 20);
        let (mut integral, mut peak, mut peak_rate) = (0.0, 0.0f64, 0.0f64);
        for k in 0..500 {
            let (_, f) = contact(&q);
            let v = plant.point_velocity(&q, &qd, 2, 0.1);
            let fnorm = f.norm();
            let eta = if fnorm > 0.0 {
                f / fnorm
            } else {
                vec2(0.0, 1.0)
            };
            let terms = crate::laws::ContactTerms {
                k_d: 30.0,
                k_f: 0.05,
                k_i: 0.04,
                v_d: 0.0,
                eta,
                tau: crate::math::rot90(eta),
                delta_f: 0.1 - fnorm,
                integral,
                approach: 0.0,
            };
            integral += (0.1 - fnorm) * period;
            let u_s = crate::laws::contact_law(v, &terms);
            let hit = (k == 0).then_some(Transition::Hit);
            let info = step_info(Mode::Contact, u_s, hit);
            let tau = robot.command(k as f64 * period, &JointState::new(&q, &qd), &info, f);
            // Semi-implicit Euler, the contact force re-evaluated at every substep.
            let dt = period / sub as f64;
            for _ in 0..sub {
                let (tc, f_sub) = contact(&q);
                peak = peak.max(f_sub.norm());
                let total = [tau.tau[0] + tc[0], tau.tau[1] + tc[1], tau.tau[2] + tc[2]];
                let a = forward_dynamics(&plant, &mut data, &q, &qd, &total);
                for i in 0..3 {
                    qd[i] += a[i] * dt;
                    q[i] += qd[i] * dt;
                }
            }
            peak_rate = peak_rate.max(qd[2].abs());
            assert!(q.iter().chain(&qd).all(|x| x.is_finite()));
            if peak > 30.0 {
                break;
            }
        }
        (peak, peak_rate)
    }

    #[test]
    fn a_side_contact_in_the_tip_zone_does_not_run_away_with_a_capped_compensation() {
        let (printed, printed_rate) = side_contact_run(f64::INFINITY);
        let (capped, capped_rate) = side_contact_run(10.0);
        println!(
            "(16) as printed: peak force {printed:.2} N, peak |θ̇₃| {printed_rate:.3} rad/s; \
             compensation capped at 10 N: {capped:.2} N, {capped_rate:.3} rad/s"
        );
        // The mechanism: with the whole force cancelled at the tip's end the force runs away.
        assert!(printed > 30.0, "peak force {printed} N");
        // Capped, the contact brakes the arm well below the 30 N limit.
        assert!(capped < 15.0, "peak force {capped} N");
        assert!(capped_rate < 1.0, "peak |θ̇₃| {capped_rate} rad/s");
    }

    // Tip-only sensing, a generated arm world's `unsafe` end by a joint rate above 3 rad/s in
    // free mode (docs/paper-notes.md §2.16e, "The anti-windup dragging ẋ_d along"): link 1
    // held by an obstacle the tip never touched, the computed torque's coupling drove joint 3
    // on, and the tip ran away from its reference; the symmetric anti-windup then kept ẋ_d
    // within 2 cm/s of the runaway tip, dragging the reference along, so the loop never
    // braked harder than that. `LeadOnly` still bounds
    // a reference that leads a blocked tip, but lets it lag a tip that runs ahead.
    #[test]
    fn lead_only_anti_windup_brakes_a_runaway_tip_and_still_bounds_a_blocked_one() {
        let q = paper_3r_start();
        let model = paper_3r();
        let mut j = DMatrix::zeros(2, 3);
        model.tip_jacobian_into(&q, &mut j);
        let mut p = DMatrix::zeros(3, 2);
        damped_pinv(&j, 0.05, 0.05, &mut p);
        // A joint state whose tip moves at `v` (m/s) along +x.
        let moving = |v: f64| {
            let w = &p * DVector::from_column_slice(&[v, 0.0]);
            JointState::new(&q, &[w[0], w[1], w[2]])
        };
        let brake = step_info(Mode::Free, vec2(-2.0, 0.0), None);
        let push = step_info(Mode::Free, vec2(5.0, 0.0), None);
        for (form, dragged) in [(AntiWindup::Symmetric, true), (AntiWindup::LeadOnly, false)] {
            let cfg = ArmControlConfig {
                anti_windup: form,
                ..ArmControlConfig::example()
            };
            // Runaway: the reference starts at the tip's 0.1 m/s and brakes; the tip is then
            // driven to 0.3 m/s.
            let mut r = paper_robot(cfg.clone());
            r.command(0.0, &moving(0.1), &brake, Vec2::zeros());
            r.command(0.001, &moving(0.3), &brake, Vec2::zeros());
            r.command(0.002, &moving(0.3), &brake, Vec2::zeros());
            let xd = r.last().xd_dot;
            let v = model.point_velocity(&q, moving(0.3).qd(), 2, 0.1);
            if dragged {
                assert!((xd - v).norm() <= 0.02 + 1e-12, "{form:?}: ẋ_d = {xd:?}");
            } else {
                // Braked: 0.1 m/s less two samples of 2 m/s², not pulled up to 0.28 m/s.
                assert!(
                    (xd.x - 0.096).abs() < 1e-3 && xd.y.abs() < 1e-3,
                    "ẋ_d = {xd:?}"
                );
            }
            // Blocked: the tip at rest while u_s pushes at 5 m/s² for 20 samples; ẋ_d stays
            // within xd_error_limit of it under both forms.
            let mut r = paper_robot(cfg);
            for k in 0..20 {
                r.command(k as f64 * 1e-3, &moving(0.0), &push, Vec2::zeros());
            }
            let xd = r.last().xd_dot;
            assert!(
                xd.norm() <= 0.02 + 1e-12 && xd.x > 0.019,
                "{form:?}: ẋ_d = {xd:?}"
            );
        }
    }

    #[test]
    fn inertia_bounds_are_sampled_and_can_be_overridden() {
        let mut r = paper_robot(ArmControlConfig::example());
        let (lo, hi) = r.inertia_bounds();
        let at_start =
            task_inertia_eigenvalues(&paper_3r(), &paper_3r(), &paper_3r_start()).unwrap();
        println!("Λ bounds over the sample: ({lo:.4}, {hi:.4}) kg; at the start {at_start:?}");
        assert!(lo > 0.0 && lo <= hi && hi.is_finite());
        assert!(lo <= at_start.0 + 1e-12 && at_start.1 <= hi + 1e-12);
        // Λ from its definition at the start.
        let model = paper_3r();
        let q = paper_3r_start();
        let mut data = ArmData::new(&model);
        let m = crba(&model, &mut data, &q).clone();
        let mut j = DMatrix::zeros(2, 3);
        model.tip_jacobian_into(&q, &mut j);
        let lam = (&j * m.try_inverse().unwrap() * j.transpose())
            .try_inverse()
            .unwrap();
        let ev = lam.symmetric_eigen().eigenvalues;
        assert!((ev.min() - at_start.0).abs() < 1e-9 && (ev.max() - at_start.1).abs() < 1e-9);
        r.set_inertia_bounds((1.0, 2.0));
        assert_eq!(r.inertia_bounds(), (1.0, 2.0));
    }

    /// The torques cannot tell where along the base link a contact is (one joint before it):
    /// the detour's search gets points along the whole link on the force's side, not one
    /// mid-link guess.
    #[test]
    fn an_unlocated_base_link_contact_is_stored_along_the_whole_link_on_its_side() {
        let kin = paper_3r();
        let q = paper_3r_start();
        let mut o = [Vec2::zeros(); 4];
        kin.joint_positions_into(&q, &mut o);
        let u = (o[1] - o[0]).normalize();
        let normal = Vec2::new(-u.y, u.x);
        let point = (o[0] + o[1]) * 0.5;
        let c = observer::LinkContact {
            link: 0,
            s: 0.5 * (o[1] - o[0]).norm(),
            located: false,
            point,
            force: normal * 2.0,
            obstacle_point: point - normal * 0.01,
        };
        let mut m = TouchMemory::new(0.005, 100, 0.05);
        assert!(store_link_contact(&kin, &q, &c, &mut m));
        assert_eq!(m.len(), 4);
        for (p, s) in m.points().iter().zip([0.25, 0.5, 0.75, 1.0]) {
            let want = o[0] + (o[1] - o[0]) * s - normal * 0.01;
            assert!((p - want).norm() < 1e-12, "{p:?} vs {want:?}");
        }
        // A located contact: its one point.
        let mut m = TouchMemory::new(0.005, 100, 0.05);
        let located = observer::LinkContact { located: true, ..c };
        assert!(store_link_contact(&kin, &q, &located, &mut m));
        assert_eq!(m.points(), &[c.obstacle_point]);
    }
}
