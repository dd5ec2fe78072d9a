//! The hybrid supervisor: modes, guards (33a)/(33b), reset maps, and the two laws.
//!
//! This is the automaton of the paper's Fig. 2 and Sec. 5.4, run at the control rate over
//! task-space quantities (a position x, a velocity ẋ and a measured contact force f in the
//! plane), so that the point-mass robot and the manipulator's tip share it unchanged. It
//! decides the mode and returns the task-space input u_s of (2); the robot model turns that
//! into actuator commands. It sees only what a robot sees: its own state, the force-sensor
//! reading and φ of its known map — never the obstacles' geometry.
//!
//! Guards are witness functions (like Drake's `WitnessFunction`): every term of (33a) and
//! (33b) is a named value with a crossing direction and its guard ([`GuardTerms::witnesses`]),
//! logged at every sample; the switches are decided from that table, so that every switch can
//! be explained from the log.
//!
//! What it is not: it does not integrate the plant, detect Zeno behaviour or decide that a
//! run is over (the simulator does that); it allocates nothing per step.
//!
//! One sample, [`Supervisor::step`], is a sequence of stages (as MuJoCo's `mj_step` is), each
//! a function of the private `step` module, each writing the state named beside it (the
//! private `state` module); they run in this order:
//!
//! | stage | function | state it writes |
//! |---|---|---|
//! | sense: φ, ∇φ, ‖f‖, G_nc's witness; η, the path, the sensed normals | `sense` | `SurfaceMemory` (η, corner memory), `StallMemory` (breadcrumbs) |
//! | free mode — G_nc (33a): re-arm policy, debounce | `free_mode`, `Detector::detects` | `Detector` |
//! | free mode — reset map nc → c: slide sign, hit memory, v̄_d | `begin_episode` | [`Episode`], `CycleMemory`, and the reset of the others |
//! | contact mode — time without force, stall watch, back-out | `contact_mode`, `StallMemory::watch`, `StallMemory::back_out` | [`Episode`] (lost time, slide sign), `StallMemory`, `CycleMemory` |
//! | contact mode — G_c (33b): its terms, the exit | `exit_terms`, `contact_mode` | the sample's [`GuardTerms`] |
//! | contact mode — reset map c → nc | `end_episode` | `Detector`, [`Episode`] (ended), `ForceIntegral` |
//! | reference: normal rate and a_c, back-out velocity, slide speed v_d(t), re-acquisition | `feel_surface`, `StallMemory::back_out_velocity`, `slide_speed_now`, `reacquire` | `SurfaceMemory` (normal rate), `Reference` |
//! | law (10) with its additions, or (6) | `law`, [`crate::laws`] | — |
//! | integrator: ∫Δf, anti-windup | `integrate` | `ForceIntegral` |
//!
//! Submodules (the public ones re-exported here):
//! - [`config`]: [`SupervisorConfig`], its defaults, validation and the gain conditions (23) —
//!   parameters only, no state;
//! - [`guards`]: the witness table of G_nc/G_c, [`Transition`] and [`ExitCause`] — the guard
//!   terms' signs, not how they are computed;
//! - [`curvature`]: the curvature feed-forward and its normal-rate estimator — an addition to
//!   the contact law, not a mode decision;
//! - [`slide_speed`]: the slide speed that adapts to the surface felt and the re-acquisition
//!   of a lost surface (paper-notes §2.11f) — the contact law's reference, not a mode decision;
//! - [`cycles`]: the memory of hit points across episodes and the cycle it detects
//!   (paper-notes §2.11g);
//! - `step` and `state` (private): the stages of [`Supervisor::step`] and the state each
//!   owns.

pub mod config;
pub mod curvature;
pub mod cycles;
pub mod guards;
pub mod sampled;
pub mod slide_speed;
mod state;
mod step;

pub use config::{
    strict_speed_bound, ConfigError, ContactRecovery, GainCondition, GainInequality, Param, ReArm,
    Reason, SlidePlane, SpeedTest, SupervisorConfig, DEFAULT_DWELL_TIME,
};
pub use curvature::{
    CurvatureCompensation, NormalRate, RateEstimate, MIN_FIT_SAMPLES, MIN_NORMAL_COHERENCE,
    NORMAL_RATE_CAPACITY, SOFT_THRESHOLD_STD_ERRS,
};
pub use cycles::{
    Breadcrumbs, CornerMemory, Cycle, CycleBreak, HitMemory, Visit, BREADCRUMBS,
    BREADCRUMB_SPACING, CONCAVE_TURN, CORNER_MEMORY, HIT_MEMORY,
};
pub use guards::{Crossing, ExitCause, Guard, GuardTerms, Transition, Witness};
pub use slide_speed::{Reacquire, SlideSpeed};

use crate::math::{Vec3, VecN};

/// Discrete state of the automaton (paper Sec. 5.4: Q = {c, nc}).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Mode {
    /// No-contact mode: law (6).
    Free,
    /// Contact mode: law (10).
    Contact,
}

impl Mode {
    /// `"free"` or `"contact"`, as logged.
    pub fn as_str(self) -> &'static str {
        match self {
            Mode::Free => "free",
            Mode::Contact => "contact",
        }
    }
}

/// What the robot has explored in space ([`Supervisor::exploration`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Exploration {
    /// Slide planes of the current episode in which a loop has closed.
    pub planes_closed: u32,
    /// Loops have closed in every plane [`SlidePlane::Hit`] explores: no exit was found.
    pub exhausted: bool,
}

/// The memory of one contact episode, set by the reset map (nc → c) at the hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Episode<const D: usize = 2> {
    /// Hit time t_h (s).
    pub t_hit: f64,
    /// Hit position x_h (the sampled, already penetrated position).
    pub x_hit: VecN<D>,
    /// ‖ẋ(t_h)‖ (m/s).
    pub speed_hit: f64,
    /// φ(x_h).
    pub phi_hit: f64,
    /// Slide sign s: τ = s·R(90°)η in the plane, τ = s·normalize(n × η) in space
    /// ([`crate::math::slide_tangent`]).
    pub slide_sign: f64,
    /// Normal n of the slide plane fixed at the hit (paper-notes §2.20): +ẑ in the plane;
    /// in space the plane spanned by η and −∇φ at the hit ([`crate::math::slide_plane_normal`]),
    /// turned about η when a loop closes in it.
    pub slide_normal: Vec3,
    /// True when s came from the tie-break.
    pub tie_break: bool,
    /// Reference sliding speed v_d (m/s).
    pub v_d: f64,
    /// Reference of the simplified speed test, max(‖ẋ_h‖, v_min/ratio) (m/s).
    pub speed_ref: f64,
    /// Time spent with ‖f‖ ≤ f_on since the force was last seen (s).
    pub lost_time: f64,
}

/// What the supervisor decided at one sample: everything a log row needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepInfo<const D: usize = 2> {
    /// Mode after this sample's update (the mode whose law produced u_s).
    pub mode: Mode,
    /// Switch made at this sample, if any.
    pub transition: Option<Transition>,
    /// φ(x) as the controller evaluated it.
    pub phi: f64,
    /// ∇φ(x).
    pub grad: VecN<D>,
    /// Measured force norm ‖f‖ (N).
    pub force: f64,
    /// Constraint-frame normal η in use (held while ‖f‖ = 0); NaN before the first hit.
    pub eta: VecN<D>,
    /// Tangent τ in use (zero in free mode).
    pub tau: VecN<D>,
    /// Force-error integral ∫Δf (N·s); 0 in free mode (reset map).
    pub integral: f64,
    /// Guard terms at this sample (evaluated before the switch).
    pub guards: GuardTerms,
    /// Task-space input u_s (m/s²).
    pub u_s: VecN<D>,
    /// Curvature feed-forward a_c included in u_s along η (m/s²); 0 when off or not ready.
    pub curvature_accel: f64,
    /// Whether the contact detector is armed.
    pub armed: bool,
}

/// The hybrid automaton over task-space quantities.
///
/// ```
/// use forcenav_control::field::Field;
/// use forcenav_control::math::vec2;
/// use forcenav_control::supervisor::{Mode, Supervisor, SupervisorConfig};
/// let field = Field::quadratic(vec2(0.0, 0.0), 1.0);
/// let mut sup = Supervisor::new(SupervisorConfig::example());
/// // Free motion, no force: law (6).
/// let info = sup.step(0.0, vec2(0.1, 0.0), vec2(0.0, 0.0), vec2(0.0, 0.0), &field);
/// assert_eq!(info.mode, Mode::Free);
/// // A force is sensed: G_nc fires and the contact law runs at the same sample.
/// let info = sup.step(0.001, vec2(0.1, 0.0), vec2(-0.01, 0.0), vec2(-0.5, 0.0), &field);
/// assert_eq!(info.mode, Mode::Contact);
/// ```
#[derive(Clone, Debug)]
pub struct Supervisor<const D: usize = 2> {
    cfg: SupervisorConfig,
    mode: Mode,
    detector: state::Detector,
    surface: state::SurfaceMemory<D>,
    episode: Option<Episode<D>>,
    reference: state::Reference<D>,
    integral: state::ForceIntegral,
    cycles: state::CycleMemory<D>,
    stall: state::StallMemory<D>,
    explore: state::Exploration<D>,
    last: Option<StepInfo<D>>,
}

/// Gain of the back-out along the robot's own path after a stall (1/s): the velocity reference
/// g·(p − x) toward the breadcrumb p, capped at the episode's v̄_d (as the re-acquisition's
/// default gain).
pub const RETRACE_GAIN: f64 = 10.0;

/// Slack of the supervisor's time comparisons (s): a duration (a dwell, a stall, a timeout, a
/// memory) counts as elapsed when it is short of its bound by less than this, so that a bound
/// that is a whole number of control periods, accumulated in floating point, is met on time.
pub const TIME_SLACK: f64 = 1e-12;

impl<const D: usize> Supervisor<D> {
    /// A supervisor in free mode with the detector armed (Init of Sec. 5.4).
    pub fn new(cfg: SupervisorConfig) -> Self {
        Supervisor {
            cfg,
            mode: Mode::Free,
            detector: state::Detector::default(),
            surface: state::SurfaceMemory::default(),
            episode: None,
            reference: state::Reference::default(),
            integral: state::ForceIntegral::default(),
            cycles: state::CycleMemory::default(),
            stall: state::StallMemory::default(),
            explore: state::Exploration::default(),
            last: None,
        }
    }

    /// The cycle this supervisor could not break ([`CycleBreak::FlipOnce`]): once set, the
    /// robot has returned twice to one hit point with no decrease of φ, once with each slide
    /// sign, and the run should end (`cycling`). None otherwise.
    pub fn cycle(&self) -> Option<&Cycle<D>> {
        self.cycles.cycle.as_ref()
    }

    /// What the robot has explored of the surface in space ([`SlidePlane::Hit`]): the slide
    /// planes in which a loop has closed in the current episode, and whether that was all of
    /// them — then no exit was found, and the run should end `no_exit_found` (paper-notes
    /// §2.20). Always zero and `false` in the plane, where the simulator's loop closure
    /// answers.
    pub fn exploration(&self) -> Exploration {
        Exploration {
            planes_closed: self.explore.closed,
            exhausted: self.explore.exhausted,
        }
    }

    /// The hit points remembered across episodes ([`CycleBreak::FlipOnce`]).
    pub fn hit_memory(&self) -> &HitMemory<D> {
        &self.cycles.hits
    }

    /// The slide speed v_d(t) the contact law used at the last sample (m/s): the episode's
    /// v̄_d under [`SlideSpeed::Constant`], the adapted one under [`SlideSpeed::Adaptive`]; 0
    /// in free mode.
    pub fn slide_speed(&self) -> f64 {
        self.reference.slide
    }

    /// The configuration.
    pub fn config(&self) -> &SupervisorConfig {
        &self.cfg
    }

    /// Current mode.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// The current contact episode (None in free mode).
    pub fn episode(&self) -> Option<&Episode<D>> {
        self.episode.as_ref()
    }

    /// What the last [`Supervisor::step`] decided.
    pub fn last(&self) -> Option<&StepInfo<D>> {
        self.last.as_ref()
    }

    /// Back to the initial state (free mode, armed, no episode).
    pub fn reset(&mut self) {
        *self = Supervisor::new(self.cfg.clone());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::field::Field;
    use crate::math::{vec2, Vec2};

    fn hit(sup: &mut Supervisor, field: &Field) -> StepInfo {
        sup.step(0.0, vec2(0.5, 0.0), vec2(-0.1, 0.0), vec2(-1.0, 0.0), field)
    }

    #[test]
    fn hit_sets_the_reset_map_and_slides_downhill() {
        let field = Field::quadratic(vec2(0.0, 0.3), 1.0);
        let mut sup = Supervisor::new(SupervisorConfig::example());
        let info = hit(&mut sup, &field);
        assert_eq!(info.transition, Some(Transition::Hit));
        let ep = *sup.episode().unwrap();
        assert_eq!(ep.speed_hit, 0.1);
        assert!((ep.v_d - 0.05).abs() < 1e-15);
        assert!(!ep.tie_break);
        // Goal is above: τ must point up (−∇φ·τ > 0).
        assert!(info.tau.y > 0.0, "τ = {:?}", info.tau);
        assert_eq!(info.integral, 0.0);
    }

    #[test]
    fn normal_hit_uses_the_tie_break() {
        let field = Field::quadratic(vec2(-1.0, 0.0), 1.0);
        let mut sup = Supervisor::new(SupervisorConfig::example());
        hit(&mut sup, &field);
        let ep = sup.episode().unwrap();
        assert!(ep.tie_break);
        assert_eq!(ep.slide_sign, 1.0);
    }

    #[test]
    fn exit_needs_every_guard_term() {
        let field = Field::quadratic(vec2(0.0, 0.3), 1.0);
        let mut sup = Supervisor::new(SupervisorConfig::example());
        hit(&mut sup, &field);
        // Closer to the goal, slower, but −∇φ points into the obstacle: stay.
        let i = sup.step(
            0.001,
            vec2(0.5, 0.1),
            vec2(0.0, 0.05),
            vec2(-1.0, 0.0),
            &field,
        );
        assert!(i.guards.g_phi < 0.0 && i.guards.g_speed < 0.0 && i.guards.g_dir > 0.0);
        assert_eq!(i.mode, Mode::Contact);
        // Force now along +y... −∇φ·η < 0 when η points away from the goal.
        let i = sup.step(
            0.002,
            vec2(0.5, 0.1),
            vec2(0.0, 0.05),
            vec2(0.3, -1.0),
            &field,
        );
        assert!(i.guards.exit_holds(), "{:?}", i.guards);
        assert_eq!(i.transition, Some(Transition::Exit(ExitCause::Guard)));
        // after_release: still pressed, not re-armed.
        let i = sup.step(
            0.003,
            vec2(0.5, 0.1),
            vec2(0.0, 0.05),
            vec2(0.3, -1.0),
            &field,
        );
        assert_eq!(i.mode, Mode::Free);
        assert!(!i.armed);
        let i = sup.step(
            0.004,
            vec2(0.5, 0.1),
            vec2(0.0, 0.05),
            vec2(0.0, 0.0),
            &field,
        );
        assert!(i.armed);
    }

    #[test]
    fn robust_recovery_gives_up_after_the_timeout() {
        let field = Field::quadratic(vec2(0.0, 0.3), 1.0);
        let mut cfg = SupervisorConfig::example();
        cfg.contact_recovery = ContactRecovery::Robust {
            approach_speed: 5e-3,
            lost_timeout: 0.01,
            integral_limit: 1.0,
            windup_floor: 0.5,
        };
        let mut sup = Supervisor::new(cfg);
        hit(&mut sup, &field);
        let mut cause = None;
        for k in 1..20 {
            let i = sup.step(
                k as f64 * 1e-3,
                vec2(0.5, 0.0),
                vec2(0.0, 0.0),
                Vec2::zeros(),
                &field,
            );
            if let Some(Transition::Exit(c)) = i.transition {
                cause = Some((k, c));
                break;
            }
            // While lost, the law re-approaches along the held η (−x).
            assert!(i.u_s.x < 0.0);
        }
        assert_eq!(cause, Some((10, ExitCause::ContactLost)));
    }

    #[test]
    fn a_stalled_episode_flips_its_slide_once_then_is_a_cycle() {
        // Wedged: pressed at one point (force sensed), never moving. After cycle_stall_time
        // (10 s) the slide sign flips; after 10 s more without progress the supervisor
        // reports a cycle (the run ends `cycling`).
        let field = Field::quadratic(vec2(0.0, 0.3), 1.0);
        let mut sup = Supervisor::new(SupervisorConfig::example());
        let first = hit(&mut sup, &field).tau;
        let mut flipped_at = None;
        for k in 1..=20_500 {
            let t = k as f64 * 1e-3;
            let i = sup.step(t, vec2(0.5, 0.0), Vec2::zeros(), vec2(-0.1, 0.0), &field);
            assert_eq!(i.mode, Mode::Contact);
            if flipped_at.is_none() && i.tau.dot(&first) < 0.0 {
                flipped_at = Some(k);
            }
            if k < 20_000 {
                assert!(sup.cycle().is_none(), "sample {k}");
            }
        }
        assert_eq!(flipped_at, Some(10_000));
        let c = sup.cycle().expect("a second stall is a cycle");
        assert!((c.t - 20.0).abs() < 1.5e-3, "{c:?}");
        // The paper's automaton has no such memory.
        let mut cfg = SupervisorConfig::example();
        cfg.cycles = CycleBreak::None;
        let mut sup = Supervisor::new(cfg);
        hit(&mut sup, &field);
        for k in 1..=20_500 {
            let i = sup.step(
                k as f64 * 1e-3,
                vec2(0.5, 0.0),
                Vec2::zeros(),
                vec2(-0.1, 0.0),
                &field,
            );
            assert!(i.tau.dot(&first) > 0.0);
        }
        assert!(sup.cycle().is_none());
    }

    #[test]
    fn a_stalled_episode_backs_out_along_its_path_then_slides_away_from_the_stall() {
        // Regression (random world 16 of examples/sweeps/random-worlds-default.toml): wedged
        // at the end of a crevice, the bare flip of the slide sign only made the robot circle
        // a pocket narrower than the contact's penetration, and the run ended `cycling`. Here
        // the robot slides 20 mm along a wall (η = −y, toward +x), then is stuck at one point;
        // after cycle_stall_time the supervisor must command motion back along −x (the path
        // it came by), with no slide, and once 2·cycle_tol from the stall point slide on
        // with τ pointing away from it (−x).
        let field = Field::quadratic(vec2(5.0, -5.0), 1.0);
        let mut sup = Supervisor::new(SupervisorConfig::example());
        let f = vec2(0.0, -0.1);
        let dt = 1e-3;
        let mut t = 0.0;
        let i = sup.step(t, vec2(0.0, 0.0), vec2(0.05, 0.0), vec2(0.0, -1.0), &field);
        assert_eq!(i.transition, Some(Transition::Hit));
        let sign0 = sup.episode().unwrap().slide_sign;
        assert!(i.tau.x > 0.0, "downhill is +x");
        for k in 1..=1000 {
            t = k as f64 * dt;
            sup.step(t, vec2(0.02 * t, 0.0), vec2(0.02, 0.0), f, &field);
        }
        // Stuck at x = 0.02 m: no progress for 10 s.
        let stuck = vec2(0.02, 0.0);
        let mut backing = None;
        for k in 1..=10_100 {
            let tk = t + k as f64 * dt;
            let i = sup.step(tk, stuck, Vec2::zeros(), f, &field);
            if backing.is_none() && i.u_s.x < -0.1 {
                backing = Some(tk);
            }
        }
        let t_back = backing.expect("the stall starts the back-out");
        // The stall clock started when the slide last came within cycle_tol (5 mm) of the
        // point where it stopped: between 0.25 s before the stop (at 0.02 m/s) and the stop.
        assert!(
            (t + 10.0 - 0.25 - 2e-3..=t + 10.0 + 2e-3).contains(&t_back),
            "at {t_back}"
        );
        assert_eq!(sup.slide_speed(), 0.0, "no slide while backing out");
        assert!(sup.cycle().is_none());
        // Backing out: it moves back to 2·tol = 10 mm from the stall point.
        t += 10.1;
        let mut x = stuck;
        for _ in 0..2000 {
            t += dt;
            let i = sup.step(t, x, Vec2::zeros(), f, &field);
            x.x += i.u_s.x.clamp(-0.02, 0.02) * dt;
            if sup.slide_speed() > 0.0 {
                break;
            }
        }
        assert!((stuck - x).norm() >= 0.01 - 1e-4, "backed out 10 mm: {x:?}");
        let ep = sup.episode().unwrap();
        assert_eq!(ep.slide_sign, -sign0, "slides on away from the stall point");
        let i = sup.step(t + dt, x, Vec2::zeros(), f, &field);
        assert!(
            i.tau.x < 0.0,
            "τ points away from the stall point: {:?}",
            i.tau
        );
    }

    #[test]
    fn strict_bound_matches_paper_notes() {
        let cfg = SupervisorConfig::example();
        // K = 1e4, M = 1, K_D = 30, K_F = 0.05: about 0.014.
        let b = cfg.strict_bound();
        assert!((b - 0.014).abs() < 0.001, "{b}");
    }

    /// Slides at speed `v` along a circle of radius `r` about the origin (outside it when
    /// `outside`, pressing with f_d toward the surface) for 200 samples; returns the last a_c.
    fn slide_on_circle(cfg: SupervisorConfig, r: f64, v: f64, outside: bool) -> f64 {
        // φ grows along the slide (y grows, the goal is below): G_c never holds.
        let field = Field::quadratic(vec2(0.0, -5.0), 1.0);
        let mut sup = Supervisor::new(cfg);
        let mut last = f64::NAN;
        for k in 0..200 {
            let t = k as f64 * 1e-3;
            let th = 0.3 + v / r * t;
            let radial = vec2(th.cos(), th.sin());
            let x = r * radial;
            let vel = v * vec2(-th.sin(), th.cos());
            let f = if outside { -0.1 * radial } else { 0.1 * radial };
            let i = sup.step(t, x, vel, f, &field);
            assert_eq!(i.mode, Mode::Contact, "sample {k}");
            last = i.curvature_accel;
            if k < 49 {
                assert_eq!(last, 0.0, "the window is not half full at sample {k}");
            }
        }
        last
    }

    #[test]
    fn curvature_feedforward_is_the_centripetal_acceleration_on_a_circle() {
        let (r, v) = (0.045, 0.0158);
        // Tolerance: the soft threshold subtracts 2 standard errors, which for an exact circle
        // are rounding residue, far below the 1e-6 relative tolerance.
        let a = slide_on_circle(SupervisorConfig::example(), r, v, true);
        assert!((a - v * v / r).abs() < 1e-6 * v * v / r, "a_c = {a}");
        // Inside a circle the surface supplies the centripetal force: push less.
        let a = slide_on_circle(SupervisorConfig::example(), r, v, false);
        assert!((a + v * v / r).abs() < 1e-6 * v * v / r, "a_c = {a}");
        // The literal law has none.
        let cfg = SupervisorConfig {
            curvature: CurvatureCompensation::None,
            ..SupervisorConfig::example()
        };
        assert_eq!(slide_on_circle(cfg, r, v, true), 0.0);
    }

    #[test]
    fn curvature_feedforward_vanishes_on_a_flat_wall() {
        let field = Field::quadratic(vec2(-5.0, 0.0), 1.0);
        let mut sup = Supervisor::new(SupervisorConfig::example());
        for k in 0..200 {
            let t = k as f64 * 1e-3;
            let x = vec2(0.02 * t, 0.0);
            let i = sup.step(t, x, vec2(0.02, 0.0), vec2(0.0, -0.1), &field);
            assert_eq!(i.mode, Mode::Contact);
            assert!(
                i.curvature_accel.abs() < 1e-20,
                "sample {k}: {}",
                i.curvature_accel
            );
        }
    }

    #[test]
    fn curvature_feedforward_ignores_a_direction_that_is_noise() {
        // A "contact" whose force is pure noise (the paper's noise runs without dead-zone):
        // random directions every sample. The feed-forward must not turn them into pushes.
        let field = Field::quadratic(vec2(-5.0, 0.0), 1.0);
        let mut sup = Supervisor::new(SupervisorConfig::example());
        let mut seed: u64 = 0x2545_f491_4f6c_dd1d;
        let mut pushes = 0;
        for k in 0..2000 {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            let a = (seed >> 11) as f64 / (1u64 << 53) as f64 * std::f64::consts::TAU;
            let f = 0.006 * vec2(a.cos(), a.sin());
            let t = k as f64 * 1e-3;
            let i = sup.step(t, vec2(0.03 * t, 0.0), vec2(0.03, 0.0), f, &field);
            if i.mode == Mode::Contact && i.curvature_accel != 0.0 {
                pushes += 1;
            }
        }
        assert_eq!(pushes, 0);
    }
}
