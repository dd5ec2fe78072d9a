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
//! Submodules (all re-exported here):
//! - [`config`]: [`SupervisorConfig`], its defaults, validation and the gain conditions (23) —
//!   parameters only, no state;
//! - [`guards`]: the witness table of G_nc/G_c, [`Transition`] and [`ExitCause`] — the guard
//!   terms' signs, not how they are computed;
//! - [`curvature`]: the curvature feed-forward and its normal-rate estimator — an addition to
//!   the contact law, not a mode decision;
//! - [`slide_speed`]: the slide speed that adapts to the surface felt and the re-acquisition
//!   of a lost surface (paper-notes §2.11f) — the contact law's reference, not a mode decision;
//! - [`cycles`]: the memory of hit points across episodes and the cycle it detects
//!   (paper-notes §2.11g).

pub mod config;
pub mod curvature;
pub mod cycles;
pub mod guards;
pub mod sampled;
pub mod slide_speed;

pub use config::{
    strict_speed_bound, ConfigError, ContactRecovery, GainCondition, GainInequality, ReArm, Reason,
    SpeedTest, SupervisorConfig, DEFAULT_DWELL_TIME,
};
pub use curvature::{
    CurvatureCompensation, NormalRate, RateEstimate, MIN_NORMAL_COHERENCE, NORMAL_RATE_CAPACITY,
};
pub use cycles::{
    Breadcrumbs, CornerMemory, Cycle, CycleBreak, HitMemory, Visit, BREADCRUMBS,
    BREADCRUMB_SPACING, CONCAVE_TURN, CORNER_MEMORY, HIT_MEMORY,
};
pub use guards::{Crossing, ExitCause, Guard, GuardTerms, Transition, Witness};
pub use slide_speed::{Reacquire, SlideSpeed};

use crate::field::NavigationField;
use crate::laws::{contact_law, free_law, ContactTerms};
use crate::math::{rot90, Vec2};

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

/// The memory of one contact episode, set by the reset map (nc → c) at the hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Episode {
    /// Hit time t_h (s).
    pub t_hit: f64,
    /// Hit position x_h (the sampled, already penetrated position).
    pub x_hit: Vec2,
    /// ‖ẋ(t_h)‖ (m/s).
    pub speed_hit: f64,
    /// φ(x_h).
    pub phi_hit: f64,
    /// Slide sign s: τ = s·R(90°)η.
    pub slide_sign: f64,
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
pub struct StepInfo {
    /// Mode after this sample's update (the mode whose law produced u_s).
    pub mode: Mode,
    /// Switch made at this sample, if any.
    pub transition: Option<Transition>,
    /// φ(x) as the controller evaluated it.
    pub phi: f64,
    /// ∇φ(x).
    pub grad: Vec2,
    /// Measured force norm ‖f‖ (N).
    pub force: f64,
    /// Constraint-frame normal η in use (held while ‖f‖ = 0); NaN before the first hit.
    pub eta: Vec2,
    /// Tangent τ in use (zero in free mode).
    pub tau: Vec2,
    /// Force-error integral ∫Δf (N·s); 0 in free mode (reset map).
    pub integral: f64,
    /// Guard terms at this sample (evaluated before the switch).
    pub guards: GuardTerms,
    /// Task-space input u_s (m/s²).
    pub u_s: Vec2,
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
pub struct Supervisor {
    cfg: SupervisorConfig,
    mode: Mode,
    armed: bool,
    f_exit: f64,
    above: u32,
    t_free: f64,
    eta: Vec2,
    integral: f64,
    episode: Option<Episode>,
    normal_rate: NormalRate,
    last: Option<StepInfo>,
    hits: HitMemory,
    cycle: Option<Cycle>,
    last_contact: Option<Vec2>,
    slide: f64,
    anchor: (Vec2, f64),
    stall_flipped: bool,
    crumbs: Breadcrumbs,
    retrace: Option<Retrace>,
    corners: CornerMemory,
}

/// Gain of the back-out along the robot's own path after a stall (1/s): the velocity reference
/// g·(p − x) toward the breadcrumb p, capped at the episode's v̄_d (as the re-acquisition's
/// default gain).
pub const RETRACE_GAIN: f64 = 10.0;

/// A stalled episode backing out along its own path ([`Breadcrumbs`]): the index (0 = newest)
/// of the breadcrumb it is heading for, and the stall point.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Retrace {
    k: usize,
    anchor: Vec2,
}

impl Supervisor {
    /// A supervisor in free mode with the detector armed (Init of Sec. 5.4).
    pub fn new(cfg: SupervisorConfig) -> Self {
        Supervisor {
            cfg,
            mode: Mode::Free,
            armed: true,
            f_exit: 0.0,
            above: 0,
            t_free: 0.0,
            eta: Vec2::new(f64::NAN, f64::NAN),
            integral: 0.0,
            episode: None,
            normal_rate: NormalRate::default(),
            last: None,
            hits: HitMemory::default(),
            cycle: None,
            last_contact: None,
            slide: 0.0,
            anchor: (Vec2::zeros(), 0.0),
            stall_flipped: false,
            crumbs: Breadcrumbs::default(),
            retrace: None,
            corners: CornerMemory::default(),
        }
    }

    /// The cycle this supervisor could not break ([`CycleBreak::FlipOnce`]): once set, the
    /// robot has returned twice to one hit point with no decrease of φ, once with each slide
    /// sign, and the run should end (`cycling`). None otherwise.
    pub fn cycle(&self) -> Option<&Cycle> {
        self.cycle.as_ref()
    }

    /// The hit points remembered across episodes ([`CycleBreak::FlipOnce`]).
    pub fn hit_memory(&self) -> &HitMemory {
        &self.hits
    }

    /// The slide speed v_d(t) the contact law used at the last sample (m/s): the episode's
    /// v̄_d under [`SlideSpeed::Constant`], the adapted one under [`SlideSpeed::Adaptive`]; 0
    /// in free mode.
    pub fn slide_speed(&self) -> f64 {
        self.slide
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
    pub fn episode(&self) -> Option<&Episode> {
        self.episode.as_ref()
    }

    /// What the last [`Supervisor::step`] decided.
    pub fn last(&self) -> Option<&StepInfo> {
        self.last.as_ref()
    }

    /// Back to the initial state (free mode, armed, no episode).
    pub fn reset(&mut self) {
        *self = Supervisor::new(self.cfg.clone());
    }

    fn speed_margin(&self, ep: &Episode, speed: f64, phi: f64) -> f64 {
        match self.cfg.speed_test {
            SpeedTest::Simplified => speed - ep.speed_ref,
            SpeedTest::Strict => speed - self.cfg.strict_bound() * ep.speed_hit,
            SpeedTest::Lyapunov => {
                (0.5 * speed * speed + phi) - (0.5 * ep.speed_hit * ep.speed_hit + ep.phi_hit)
            }
        }
    }

    /// One control sample at time `t`: task position `x`, velocity `v`, measured force `f`
    /// (the force the robot exerts on the obstacle, world frame). Returns what was decided,
    /// including u_s.
    pub fn step<F: NavigationField + ?Sized>(
        &mut self,
        t: f64,
        x: Vec2,
        v: Vec2,
        f: Vec2,
        field: &F,
    ) -> StepInfo {
        let cfg = &self.cfg;
        let (phi, grad) = field.eval(x);
        let fnorm = f.norm();
        let mut guards = GuardTerms {
            g_force: fnorm - cfg.f_on,
            g_phi: f64::NAN,
            g_dir: f64::NAN,
            g_speed: f64::NAN,
        };
        // G_nc's witness: a force above f_on is sensed (‖f‖ − f_on > 0 ⇔ ‖f‖ > f_on).
        let sensing = guards.hit_holds();
        if sensing && fnorm > 0.0 {
            self.eta = f / fnorm;
        }
        let speed = v.norm();
        let mut transition = None;
        let corner_memory = match cfg.cycles {
            CycleBreak::FlipOnce { corner_memory, .. } => corner_memory,
            CycleBreak::None => 0.0,
        };
        if matches!(cfg.cycles, CycleBreak::FlipOnce { .. }) && self.retrace.is_none() {
            self.crumbs.record(x);
        }
        if corner_memory > 0.0 && sensing && fnorm > 0.0 {
            self.corners.push(t, self.eta);
        }

        match self.mode {
            Mode::Free => {
                // Re-arm policy of G_nc.
                if !self.armed {
                    self.armed = match cfg.re_arm {
                        ReArm::Immediate => true,
                        // Re-arm on release — or when the force *rises* above twice the larger
                        // of its value at the exit and f_d: that is a new contact, not the
                        // residual press of a grazing exit (an exit decided on a
                        // noise-dominated η must not let the free law plow on undetected).
                        ReArm::AfterRelease => {
                            !sensing || fnorm > 2.0 * self.f_exit.max(cfg.f_d) + cfg.f_on
                        }
                        ReArm::Dwell(d) => t - self.t_free >= d - 1e-12,
                    };
                }
                self.above = if self.armed && sensing {
                    self.above.saturating_add(1)
                } else {
                    0
                };
                if self.above >= cfg.detect_samples.max(1) {
                    self.above = 0;
                    // Reset map nc → c: (x, x₂) ↦ (x, 0, x₂, 0).
                    let n = rot90(self.eta);
                    let downhill = -grad.dot(&n);
                    let (mut sign, mut tie) = if downhill.abs() <= cfg.tie_tol * grad.norm() {
                        (cfg.default_slide_sign, true)
                    } else {
                        (downhill.signum(), false)
                    };
                    if let CycleBreak::FlipOnce { tol, .. } = cfg.cycles {
                        match self.hits.visit(t, x, phi, sign, tol) {
                            Visit::Keep => {}
                            Visit::Flip(s) => {
                                sign = s;
                                tie = false;
                            }
                            Visit::Cycling(c) => {
                                if self.cycle.is_none() {
                                    self.cycle = Some(c);
                                }
                            }
                        }
                    }
                    let mut v_d = (cfg.v_d_ratio * speed).max(cfg.v_min);
                    let mut speed_ref = speed.max(cfg.v_min / cfg.v_d_ratio);
                    if let SlideSpeed::Adaptive { min_nominal, .. } = cfg.slide_speed {
                        // The nominal slide speed's floor, and the speed test's reference with
                        // it (paper-notes §2.11f): an exit at v̄_d must stay possible.
                        v_d = v_d.max(min_nominal);
                        speed_ref = speed_ref.max(min_nominal / cfg.v_d_ratio);
                    }
                    self.episode = Some(Episode {
                        t_hit: t,
                        x_hit: x,
                        speed_hit: speed,
                        phi_hit: phi,
                        slide_sign: sign,
                        tie_break: tie,
                        v_d,
                        speed_ref,
                        lost_time: 0.0,
                    });
                    self.integral = 0.0;
                    self.normal_rate.clear();
                    self.last_contact = None;
                    self.anchor = (x, t);
                    self.stall_flipped = false;
                    self.retrace = None;
                    self.mode = Mode::Contact;
                    transition = Some(Transition::Hit);
                }
            }
            Mode::Contact => {
                let ep = self
                    .episode
                    .as_mut()
                    .expect("contact mode always has an episode");
                if sensing {
                    ep.lost_time = 0.0;
                } else {
                    ep.lost_time += cfg.period;
                }
                if let CycleBreak::FlipOnce {
                    tol, stall_time, ..
                } = cfg.cycles
                {
                    // No progress: within tol of one point for stall_time.
                    if (x - self.anchor.0).norm() > tol {
                        self.anchor = (x, t);
                    } else if t - self.anchor.1 >= stall_time - 1e-12 {
                        if self.stall_flipped {
                            if self.cycle.is_none() {
                                self.cycle = Some(Cycle {
                                    t,
                                    x_hit: self.anchor.0,
                                    phi: (ep.phi_hit, phi),
                                    hits: self.hits.visits(),
                                });
                            }
                        } else {
                            // Back out along the path that led here, then slide on away from
                            // the stall point (the flip is the fallback when no path is held).
                            ep.slide_sign = -ep.slide_sign;
                            self.stall_flipped = true;
                            if !self.crumbs.is_empty() {
                                self.retrace = Some(Retrace {
                                    k: 0,
                                    anchor: self.anchor.0,
                                });
                            }
                        }
                        self.anchor = (x, t);
                    }
                    if let Some(rt) = self.retrace.as_mut() {
                        let near = |k: usize| {
                            self.crumbs
                                .back(k)
                                .is_some_and(|p| (x - p).norm() < 0.5 * BREADCRUMB_SPACING)
                        };
                        while near(rt.k) && rt.k + 1 < self.crumbs.len() {
                            rt.k += 1;
                        }
                        let away = x - rt.anchor;
                        if away.norm() >= 2.0 * tol || (rt.k + 1 >= self.crumbs.len() && near(rt.k))
                        {
                            // Out: slide on along the surface, away from where it stalled.
                            let along = rot90(self.eta).dot(&away);
                            if along != 0.0 && along.is_finite() {
                                ep.slide_sign = along.signum();
                            }
                            self.retrace = None;
                        }
                    }
                }
                let ep = *ep;
                guards.g_phi = phi - ep.phi_hit;
                guards.g_dir = if corner_memory > 0.0 {
                    let tau = ep.slide_sign * rot90(self.eta);
                    self.corners
                        .direction_term(t, corner_memory, self.eta, tau, -grad)
                } else {
                    -grad.dot(&self.eta)
                };
                guards.g_speed = self.speed_margin(&ep, speed, phi);
                let lost = match cfg.contact_recovery {
                    ContactRecovery::Robust { lost_timeout, .. } => {
                        ep.lost_time >= lost_timeout - 1e-12
                    }
                    ContactRecovery::None => false,
                };
                let cause = if guards.exit_holds() {
                    Some(ExitCause::Guard)
                } else if lost {
                    Some(ExitCause::ContactLost)
                } else {
                    None
                };
                if let Some(cause) = cause {
                    // Reset map c → nc: x₁ = x₃ = 0.
                    self.mode = Mode::Free;
                    self.episode = None;
                    self.integral = 0.0;
                    self.t_free = t;
                    self.f_exit = fnorm;
                    self.retrace = None;
                    // A contact_lost exit happens because no force was sensed for
                    // lost_timeout: the release has been seen, so the detector re-arms at once
                    // (otherwise a re-touch at the exit sample would never be detected).
                    self.armed = matches!(self.cfg.re_arm, ReArm::Immediate)
                        || cause == ExitCause::ContactLost;
                    transition = Some(Transition::Exit(cause));
                }
            }
        }

        let cfg = &self.cfg;
        let integral_used = self.integral;
        let mut curvature_accel = 0.0;
        let hit_now = transition == Some(Transition::Hit);
        let slide_before = self.slide;
        self.slide = 0.0;
        let (u_s, tau) = match (self.mode, self.episode.as_ref()) {
            (Mode::Contact, Some(ep)) => {
                let tau = ep.slide_sign * rot90(self.eta);
                // The curvature feed-forward first: it feeds this sample's force to the
                // normal-rate estimator that the adaptive slide speed reads.
                let ff = cfg.curvature.feed_forward(
                    &mut self.normal_rate,
                    cfg.period,
                    t,
                    f,
                    fnorm,
                    sensing,
                    v,
                    self.eta,
                );
                let window = match (cfg.curvature, cfg.slide_speed) {
                    (CurvatureCompensation::Measured { window, .. }, _) => window,
                    (CurvatureCompensation::None, SlideSpeed::Adaptive { window, .. }) => {
                        // As the feed-forward does: drop the samples that left the window
                        // before pushing, so that `rate` walks no stale samples.
                        self.normal_rate.evict(t - window);
                        if sensing && fnorm > 0.0 {
                            self.normal_rate.push(t, f);
                        }
                        window
                    }
                    (CurvatureCompensation::None, SlideSpeed::Constant) => 0.0,
                };
                // v_d(t): the episode's v̄_d at the hit sample (V_c's entry value,
                // paper-notes §2.11f), adapted afterwards.
                // Backing out after a stall: no slide, a velocity reference toward the breadcrumb.
                let retrace = self.retrace.and_then(|rt| self.crumbs.back(rt.k)).map(|p| {
                    let r = RETRACE_GAIN * (p - x);
                    let n = r.norm();
                    if n > ep.v_d && n > 0.0 {
                        r * (ep.v_d / n)
                    } else {
                        r
                    }
                });
                let v_d = match cfg.slide_speed {
                    _ if retrace.is_some() => Some(0.0),
                    _ if hit_now => None,
                    SlideSpeed::Constant => None,
                    SlideSpeed::Adaptive { max_accel, .. } => slide_speed::adaptive_slide_speed(
                        &cfg.slide_speed,
                        &self.normal_rate,
                        t,
                        cfg.period,
                        window,
                        (ep.v_d, cfg.v_min, cfg.f_d),
                        (fnorm, sensing),
                        v,
                        tau,
                    )
                    // Speeding up is slew-limited (slowing down is not): a speed that follows
                    // the force at once makes a limit cycle with the normal loop.
                    .map(|target| target.min(slide_before + max_accel * cfg.period)),
                }
                .unwrap_or(ep.v_d);
                self.slide = v_d;
                if sensing {
                    self.last_contact = Some(x);
                }
                let reacquire = if sensing {
                    None
                } else if retrace.is_some() {
                    retrace
                } else {
                    let cap = match cfg.contact_recovery {
                        ContactRecovery::Robust { approach_speed, .. } => {
                            ep.v_d.max(approach_speed)
                        }
                        ContactRecovery::None => ep.v_d,
                    };
                    slide_speed::reacquire_velocity(
                        &cfg.reacquire,
                        self.last_contact,
                        x,
                        self.eta,
                        cap,
                    )
                };
                let delta_f = cfg.f_d - fnorm;
                let (approach, lim, windup_floor) = match cfg.contact_recovery {
                    ContactRecovery::Robust {
                        approach_speed,
                        integral_limit,
                        windup_floor,
                        ..
                    } => (
                        if sensing || reacquire.is_some() {
                            0.0
                        } else {
                            approach_speed
                        },
                        Some(integral_limit),
                        windup_floor,
                    ),
                    ContactRecovery::None => (0.0, None, 0.0),
                };
                let terms = ContactTerms {
                    k_d: cfg.k_d_contact,
                    k_f: cfg.k_f,
                    k_i: cfg.k_i,
                    v_d,
                    eta: self.eta,
                    tau,
                    delta_f,
                    integral: self.integral,
                    approach,
                };
                let mut u = contact_law(v, &terms);
                if let Some(r) = reacquire.or(retrace) {
                    u += cfg.k_d_contact * r;
                }
                if let Some(a) = ff {
                    curvature_accel = a;
                    u += curvature_accel * self.eta;
                }
                // x₃ integrated at the control rate (forward Euler), after use.
                let robust_lost = lim.is_some() && !sensing;
                if !robust_lost {
                    if let SlideSpeed::Adaptive { .. } = cfg.slide_speed {
                        // The impact's force spike (tens of N against f_d = 0.1 N) would wind
                        // ∫Δf down to its floor in a few samples, and the slide would then start
                        // with the force well below f_d: integrate Δf ≥ −f_d only.
                        self.integral += delta_f.max(-cfg.f_d) * cfg.period;
                    } else {
                        self.integral += delta_f * cfg.period;
                    }
                }
                if let Some(lim) = lim {
                    if cfg.k_i > 0.0 {
                        let lo = -windup_floor * cfg.k_f * cfg.f_d / cfg.k_i;
                        let hi = lim / cfg.k_i;
                        self.integral = self.integral.clamp(lo, hi);
                    }
                }
                (u, tau)
            }
            _ => (free_law(cfg.k_d_free, v, grad), Vec2::zeros()),
        };
        let info = StepInfo {
            mode: self.mode,
            transition,
            phi,
            grad,
            force: fnorm,
            eta: self.eta,
            tau,
            integral: if self.mode == Mode::Contact {
                integral_used
            } else {
                0.0
            },
            guards,
            u_s,
            curvature_accel,
            armed: self.armed,
        };
        self.last = Some(info);
        info
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::field::Field;
    use crate::math::vec2;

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
        // are rounding residue (measured ≈ 5e-9 relative).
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
