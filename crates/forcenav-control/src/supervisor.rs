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
//! (33b) is a named value with a crossing direction ([`GuardTerms::witnesses`]), logged at
//! every sample, so that every switch can be explained from the log.
//!
//! What it is not: it does not integrate the plant, detect Zeno behaviour or decide that a
//! run is over (the simulator does that); it allocates nothing per step.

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

/// Which velocity condition the exit guard (33b) applies (paper-notes, misprint 6).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SpeedTest {
    /// ‖ẋ(t_e)‖ < max(‖ẋ(t_h)‖, v_min/ratio): what the paper's simulations used (default).
    Simplified,
    /// ‖ẋ(t_e)‖/‖ẋ(t_h)‖ < √(3λ(M)/K)/(1 + √a), a = (K_D + K_F K − 1)λ̄(M)/K: the bound of
    /// (30)/(33b) re-derived from (31)–(32).
    Strict,
    /// ½‖ẋ_e‖² + φ(x_e) < ½‖ẋ_h‖² + φ(x_h): what Prop. 5 actually needs.
    Lyapunov,
}

/// When the contact detector G_nc (33a) is armed again after an exit (paper-notes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ReArm {
    /// At once (the literal reading): re-enters contact within a sample while still pressed.
    Immediate,
    /// Once ‖f‖ ≤ f_on has been seen after the exit (default), or once ‖f‖ rises above
    /// 2·max(‖f(t_e)‖, f_d) + f_on (a new, harder contact).
    AfterRelease,
    /// After a minimum time (s) in free mode.
    Dwell(f64),
}

/// What the contact law does when the surface is lost (paper-notes, "Contact loss").
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ContactRecovery {
    /// The literal law (10): stay in contact mode whatever happens.
    None,
    /// Anti-windup on the force integral, a re-approach velocity along the last η while
    /// ‖f‖ ≤ f_on, and an exit with cause `contact_lost` after `lost_timeout`.
    Robust {
        /// Re-approach speed along η while the force is lost (m/s).
        approach_speed: f64,
        /// Time without force after which the episode ends as `contact_lost` (s).
        lost_timeout: f64,
        /// Upper bound on the integral action K_I ∫Δf (m/s²).
        integral_limit: f64,
        /// Lower bound of the integral action as a fraction w of the proportional push:
        /// K_I ∫Δf ≥ −w K_F f_d (w < 1, so that the integral can never cancel the push
        /// toward the surface; default ½).
        windup_floor: f64,
    },
}

/// Feed-forward of the normal acceleration a curved surface needs (not in the paper; see
/// docs/paper-notes.md §2.11e).
///
/// The analysis of (17) is along a fixed η, i.e. a flat surface. Sliding at speed v_t over a
/// surface of radius R needs a normal acceleration v_t²/R toward the centre of curvature that
/// the literal law (10) can only produce from Δf and ∫Δf: on fig12's disk (R = 0.045 m for the
/// capsule tip, v_t = 0.016 m/s) that is 0.0055 m/s², more than the whole push K_F f_d =
/// 0.005 m/s², so the force sits far below f_d until ∫Δf has grown, at the integral's slow
/// pole −K_I/K_F (1.25 s). The compensation estimates the rotation rate ω of the *sensed*
/// normal η — the controller still never reads the geometry — and adds a_c η to u_s with
///
/// a_c = −ẋ · η̇ = −ω ẋ · R(90°)η,
///
/// which is v_t²/R on the outside of a circle, −v_t²/R on the inside of one and 0 on a flat
/// wall, so the PI of (10) is left with the flat-surface problem that (17) analyses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CurvatureCompensation {
    /// The literal law (10): no feed-forward.
    None,
    /// ω is the slope of a least-squares line through the (unwrapped) angle of the sensed
    /// force over the last `window` seconds of this episode, each sample weighted by ‖f‖²
    /// (the direction of a force near the noise floor is mostly noise: [`NormalRate`]),
    /// shrunk toward 0 by twice its standard error (soft threshold), and only when the
    /// window's directions are coherent ([`MIN_NORMAL_COHERENCE`]): a direction that is
    /// noise gives no push. a_c is applied while the force is sensed, once the window holds
    /// at least half its samples, clamped to ±`max_accel`.
    Measured {
        /// Regression window (s). The estimator holds the last [`NORMAL_RATE_CAPACITY`]
        /// samples, so the window in use is min(window, capacity × T).
        window: f64,
        /// Bound on |a_c| (m/s²).
        max_accel: f64,
    },
}

/// Capacity (samples) of the normal-rate estimator's ring buffer, fixed so that the
/// supervisor allocates nothing per step: the regression window is at most this many control
/// periods.
pub const NORMAL_RATE_CAPACITY: usize = 512;

/// Weighted least-squares estimate of the rotation rate of the sensed normal η over a sliding
/// window ([`CurvatureCompensation::Measured`]). A fixed-capacity ring of (t, unwrapped
/// angle, weight); the weight of a sample is ‖f‖², the inverse of its angle's variance under
/// additive sensor noise (σ/‖f‖ rad), so that near-zero forces hardly count when noise is on.
#[derive(Clone, Debug)]
pub struct NormalRate {
    t: [f64; NORMAL_RATE_CAPACITY],
    angle: [f64; NORMAL_RATE_CAPACITY],
    weight: [f64; NORMAL_RATE_CAPACITY],
    dir: [Vec2; NORMAL_RATE_CAPACITY],
    head: usize,
    len: usize,
}

impl Default for NormalRate {
    fn default() -> Self {
        NormalRate {
            t: [0.0; NORMAL_RATE_CAPACITY],
            angle: [0.0; NORMAL_RATE_CAPACITY],
            weight: [0.0; NORMAL_RATE_CAPACITY],
            dir: [Vec2::zeros(); NORMAL_RATE_CAPACITY],
            head: 0,
            len: 0,
        }
    }
}

impl NormalRate {
    /// Forget every sample (at a hit: the estimate belongs to one episode).
    pub fn clear(&mut self) {
        self.len = 0;
        self.head = 0;
    }

    /// Number of samples held.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when no sample is held.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Add the measured force `f` (non-zero) sensed at time `t`: its direction's angle,
    /// unwrapped against the previous sample so that a turn through ±π is continuous, with
    /// weight ‖f‖².
    pub fn push(&mut self, t: f64, f: Vec2) {
        let raw = f.y.atan2(f.x);
        let a = if self.len == 0 {
            raw
        } else {
            let last = (self.head + NORMAL_RATE_CAPACITY - 1) % NORMAL_RATE_CAPACITY;
            let prev = self.angle[last];
            let d = raw - prev;
            prev + (d + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                - std::f64::consts::PI
        };
        self.t[self.head] = t;
        self.angle[self.head] = a;
        self.weight[self.head] = f.norm_squared();
        self.dir[self.head] = f / f.norm();
        self.head = (self.head + 1) % NORMAL_RATE_CAPACITY;
        self.len = (self.len + 1).min(NORMAL_RATE_CAPACITY);
    }

    /// Slope dθ/dt (rad/s) of the weighted least-squares line through the samples with time
    /// in (`now` − `window`, `now`], and its standard error, or None with fewer than
    /// `min_samples` of them.
    ///
    /// The standard error is √(Σw r² / ((n − 2) Σw (t − t̄)²)) with r the residuals: the
    /// weights ‖f‖² are inverse variances up to one common factor, which the residuals
    /// estimate. A clean line has a standard error at rounding level; a direction that is
    /// noise has one as large as the slope.
    ///
    /// ```
    /// use forcenav_control::math::vec2;
    /// use forcenav_control::supervisor::NormalRate;
    /// let mut r = NormalRate::default();
    /// for k in 0..100 {
    ///     let t = k as f64 * 1e-3;
    ///     let a = 0.7 * t + 3.1; // crosses +π: unwrapped
    ///     let f = 0.1 + 0.05 * (k % 3) as f64; // weights differ: a line is still a line
    ///     r.push(t, vec2(f * a.cos(), f * a.sin()));
    /// }
    /// let e = r.rate(0.099, 0.05, 10).unwrap();
    /// assert!((e.omega - 0.7).abs() < 1e-9 && e.std_err < 1e-9);
    /// ```
    pub fn rate(&self, now: f64, window: f64, min_samples: usize) -> Option<RateEstimate> {
        let idx = |k: usize| (self.head + NORMAL_RATE_CAPACITY - 1 - k) % NORMAL_RATE_CAPACITY;
        let (mut n, mut sw, mut st, mut sa) = (0usize, 0.0, 0.0, 0.0);
        let mut resultant = Vec2::zeros();
        for k in 0..self.len {
            let i = idx(k);
            if self.t[i] <= now - window {
                break;
            }
            let w = self.weight[i];
            sw += w;
            resultant += w * self.dir[i];
            st += w * (self.t[i] - now);
            sa += w * self.angle[i];
            n += 1;
        }
        if n < min_samples.max(3) || sw <= 0.0 {
            return None;
        }
        let (tm, am) = (st / sw, sa / sw);
        let (mut stt, mut sta, mut saa) = (0.0, 0.0, 0.0);
        for k in 0..n {
            let i = idx(k);
            let w = self.weight[i];
            let (dt, da) = (self.t[i] - now - tm, self.angle[i] - am);
            stt += w * dt * dt;
            sta += w * dt * da;
            saa += w * da * da;
        }
        if stt <= 0.0 {
            return None;
        }
        let omega = sta / stt;
        let residual = (saa - omega * sta).max(0.0);
        Some(RateEstimate {
            omega,
            std_err: (residual / ((n - 2) as f64 * stt)).sqrt(),
            coherence: resultant.norm() / sw,
        })
    }
}

/// What [`NormalRate::rate`] estimates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RateEstimate {
    /// Rotation rate of the sensed normal (rad/s).
    pub omega: f64,
    /// Its standard error (rad/s).
    pub std_err: f64,
    /// Weighted mean resultant length of the unit directions, |Σ w η| / Σ w, in [0, 1]:
    /// ≈ 1 for a normal that turns a little over the window, ≈ 1/√n for directions that are
    /// noise (whose unwrapped angle is a random walk, which a line may fit "significantly").
    pub coherence: f64,
}

/// Least coherence ([`RateEstimate::coherence`]) of the window for the curvature
/// feed-forward to act: 0.9 is a spread of about ±25° — a true normal over 0.1 s of sliding
/// turns by a few degrees, noise directions scatter over the circle.
pub const MIN_NORMAL_COHERENCE: f64 = 0.9;

/// Every parameter of the supervisor and its laws. Gains act on a unit task-space mass (the
/// robot model multiplies u_s by M, eq. 3).
#[derive(Clone, Debug, PartialEq)]
pub struct SupervisorConfig {
    /// Control period T (s): the supervisor integrates its states (∫Δf) at this rate.
    pub period: f64,
    /// K_D of the free law (6) (1/s).
    pub k_d_free: f64,
    /// K_D of the contact law (10) (1/s); must meet (23).
    pub k_d_contact: f64,
    /// K_F of (10).
    pub k_f: f64,
    /// K_I of (10).
    pub k_i: f64,
    /// Desired contact force f_d (N).
    pub f_d: f64,
    /// v_d = max(ratio × ‖ẋ(t_h)‖, v_min); ratio in (0, 1).
    pub v_d_ratio: f64,
    /// Floor of v_d (m/s).
    pub v_min: f64,
    /// Contact-detection threshold f_on of G_nc (N): 0 literally, kσ with the dead-zone.
    pub f_on: f64,
    /// Consecutive samples with ‖f‖ > f_on needed to detect a contact (1 = the literal G_nc;
    /// 2 debounces isolated noise samples at the cost of one sample of latency).
    pub detect_samples: u32,
    /// Velocity condition of the exit guard.
    pub speed_test: SpeedTest,
    /// Re-arm policy of the contact detector.
    pub re_arm: ReArm,
    /// Contact-loss policy.
    pub contact_recovery: ContactRecovery,
    /// Normal-acceleration feed-forward on curved surfaces.
    pub curvature: CurvatureCompensation,
    /// Relative tolerance of the slide-direction tie: |−∇φ·R(90°)η| ≤ tol·‖∇φ‖.
    pub tie_tol: f64,
    /// Slide sign s used on a tie (+1 or −1).
    pub default_slide_sign: f64,
    /// Obstacle stiffness K the gains were designed for (N/m): enters the strict bound.
    pub stiffness: f64,
    /// Lower and upper bounds on the eigenvalues of the task-space inertia M (kg).
    pub inertia_bounds: (f64, f64),
}

impl SupervisorConfig {
    /// The strict speed-ratio bound √(3λ(M)/K)/(1 + √a), a = (K_D + K_F K − 1)λ̄(M)/K
    /// (paper-notes item 6, from (31)–(32)).
    pub fn strict_bound(&self) -> f64 {
        strict_speed_bound(
            self.k_d_contact,
            self.k_f,
            self.stiffness,
            self.inertia_bounds,
        )
    }
}

/// The strict speed-ratio bound of (30)/(33b) re-derived from (31)–(32) (paper-notes item 6):
/// √(3λ(M)/K)/(1 + √a), a = (K_D + K_F K − 1)λ̄(M)/K, for contact gains K_D, K_F, stiffness K and
/// inertia eigenvalue bounds (λ, λ̄).
///
/// ```
/// let b = forcenav_control::supervisor::strict_speed_bound(30.0, 0.05, 1e4, (1.0, 1.0));
/// assert!((b - 0.01408).abs() < 1e-5);
/// ```
pub fn strict_speed_bound(k_d: f64, k_f: f64, k: f64, (lmin, lmax): (f64, f64)) -> f64 {
    let a = (k_d + k_f * k - 1.0) * lmax / k;
    (3.0 * lmin / k).sqrt() / (1.0 + a.max(0.0).sqrt())
}

/// Crossing direction of a witness: which sign of the value makes its condition hold.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Crossing {
    /// The condition holds when the value is > 0 (it fires on a negative-to-positive crossing).
    Positive,
    /// The condition holds when the value is < 0.
    Negative,
}

/// One named guard term.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Witness {
    /// Name as logged (`g_force`, `g_phi`, `g_dir`, `g_speed`).
    pub name: &'static str,
    /// Current value.
    pub value: f64,
    /// Which sign satisfies it.
    pub direction: Crossing,
}

impl Witness {
    /// True when the condition holds.
    pub fn holds(&self) -> bool {
        match self.direction {
            Crossing::Positive => self.value > 0.0,
            Crossing::Negative => self.value < 0.0,
        }
    }
}

/// The terms of the guards at one sample, all as values whose sign decides.
///
/// G_nc (33a, corrected): `g_force = ‖f‖ − f_on > 0`. G_c (33b): `g_phi = φ(x) − φ(x_h) < 0`,
/// `g_dir = −∇φ(x)ᵀη < 0`, `g_speed < 0` (the configured speed test, as a margin). In free
/// mode the contact terms are NaN.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GuardTerms {
    /// ‖f‖ − f_on (N).
    pub g_force: f64,
    /// φ(x) − φ(x_h).
    pub g_phi: f64,
    /// −∇φ(x)ᵀη.
    pub g_dir: f64,
    /// Speed-test margin (m/s for simplified and strict, φ units for lyapunov).
    pub g_speed: f64,
}

impl GuardTerms {
    /// The four terms as named witnesses.
    pub fn witnesses(&self) -> [Witness; 4] {
        [
            Witness {
                name: "g_force",
                value: self.g_force,
                direction: Crossing::Positive,
            },
            Witness {
                name: "g_phi",
                value: self.g_phi,
                direction: Crossing::Negative,
            },
            Witness {
                name: "g_dir",
                value: self.g_dir,
                direction: Crossing::Negative,
            },
            Witness {
                name: "g_speed",
                value: self.g_speed,
                direction: Crossing::Negative,
            },
        ]
    }

    /// True when every term of G_c (33b) holds.
    pub fn exit_holds(&self) -> bool {
        self.g_phi < 0.0 && self.g_dir < 0.0 && self.g_speed < 0.0
    }
}

/// Why a contact episode ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExitCause {
    /// G_c (33b) held.
    Guard,
    /// Robust recovery gave up: no force for `lost_timeout`.
    ContactLost,
}

impl ExitCause {
    /// `"guard"` or `"contact_lost"`, as logged.
    pub fn as_str(self) -> &'static str {
        match self {
            ExitCause::Guard => "guard",
            ExitCause::ContactLost => "contact_lost",
        }
    }
}

/// A mode switch made at this sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Transition {
    /// Free → contact (G_nc held).
    Hit,
    /// Contact → free.
    Exit(ExitCause),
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
}

impl SupervisorConfig {
    /// A configuration that meets (23) for K = 1e4 N/m (fig05's defaults), for examples.
    pub fn example() -> Self {
        SupervisorConfig {
            period: 1e-3,
            k_d_free: 10.0,
            k_d_contact: 30.0,
            k_f: 0.05,
            k_i: 0.04,
            f_d: 0.1,
            v_d_ratio: 0.5,
            v_min: 1e-3,
            f_on: 0.0,
            detect_samples: 1,
            speed_test: SpeedTest::Simplified,
            re_arm: ReArm::AfterRelease,
            contact_recovery: ContactRecovery::Robust {
                approach_speed: 5e-3,
                lost_timeout: 2.0,
                integral_limit: 1.0,
                windup_floor: 0.5,
            },
            curvature: CurvatureCompensation::Measured {
                window: 0.1,
                max_accel: 0.1,
            },
            tie_tol: 1e-9,
            default_slide_sign: 1.0,
            stiffness: 1e4,
            inertia_bounds: (1.0, 1.0),
        }
    }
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
        }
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
        let sensing = fnorm > cfg.f_on;
        if sensing && fnorm > 0.0 {
            self.eta = f / fnorm;
        }
        let speed = v.norm();
        let mut transition = None;
        let mut guards = GuardTerms {
            g_force: fnorm - cfg.f_on,
            g_phi: f64::NAN,
            g_dir: f64::NAN,
            g_speed: f64::NAN,
        };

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
                    let (sign, tie) = if downhill.abs() <= cfg.tie_tol * grad.norm() {
                        (cfg.default_slide_sign, true)
                    } else {
                        (downhill.signum(), false)
                    };
                    let v_d = (cfg.v_d_ratio * speed).max(cfg.v_min);
                    self.episode = Some(Episode {
                        t_hit: t,
                        x_hit: x,
                        speed_hit: speed,
                        phi_hit: phi,
                        slide_sign: sign,
                        tie_break: tie,
                        v_d,
                        speed_ref: speed.max(cfg.v_min / cfg.v_d_ratio),
                        lost_time: 0.0,
                    });
                    self.integral = 0.0;
                    self.normal_rate.clear();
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
                let ep = *ep;
                guards.g_phi = phi - ep.phi_hit;
                guards.g_dir = -grad.dot(&self.eta);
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
        let (u_s, tau) = match (self.mode, self.episode.as_ref()) {
            (Mode::Contact, Some(ep)) => {
                let tau = ep.slide_sign * rot90(self.eta);
                let delta_f = cfg.f_d - fnorm;
                let (approach, lim, windup_floor) = match cfg.contact_recovery {
                    ContactRecovery::Robust {
                        approach_speed,
                        integral_limit,
                        windup_floor,
                        ..
                    } => (
                        if sensing { 0.0 } else { approach_speed },
                        Some(integral_limit),
                        windup_floor,
                    ),
                    ContactRecovery::None => (0.0, None, 0.0),
                };
                let terms = ContactTerms {
                    k_d: cfg.k_d_contact,
                    k_f: cfg.k_f,
                    k_i: cfg.k_i,
                    v_d: ep.v_d,
                    eta: self.eta,
                    tau,
                    delta_f,
                    integral: self.integral,
                    approach,
                };
                let mut u = contact_law(v, &terms);
                if let CurvatureCompensation::Measured { window, max_accel } = cfg.curvature {
                    if sensing && fnorm > 0.0 {
                        self.normal_rate.push(t, f);
                    }
                    let window = window.min(NORMAL_RATE_CAPACITY as f64 * cfg.period);
                    let min = ((0.5 * window / cfg.period).round() as usize).max(2);
                    if sensing {
                        if let Some(e) = self
                            .normal_rate
                            .rate(t, window, min)
                            .filter(|e| e.coherence >= MIN_NORMAL_COHERENCE)
                        {
                            // Soft threshold at two standard errors: a rate the data do not
                            // support (a noise-dominated direction) gives no push.
                            let w = e.omega.signum() * (e.omega.abs() - 2.0 * e.std_err).max(0.0);
                            curvature_accel =
                                (-w * v.dot(&rot90(self.eta))).clamp(-max_accel, max_accel);
                            u += curvature_accel * self.eta;
                        }
                    }
                }
                // x₃ integrated at the control rate (forward Euler), after use.
                let robust_lost = lim.is_some() && !sensing;
                if !robust_lost {
                    self.integral += delta_f * cfg.period;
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

    #[test]
    fn normal_rate_weights_small_forces_less_and_forgets_old_samples() {
        let mut r = NormalRate::default();
        // 50 samples turning at 1 rad/s with 1 N, then 50 with a wild direction at 1 mN.
        for k in 0..100 {
            let t = k as f64 * 1e-3;
            let (a, f) = if k < 50 {
                (t, 1.0)
            } else {
                (if k % 2 == 0 { 1.0 } else { -1.0 }, 1e-3)
            };
            r.push(t, vec2(f * f64::cos(a), f * f64::sin(a)));
        }
        let w = r.rate(0.099, 0.1, 10).unwrap().omega;
        assert!((w - 1.0).abs() < 0.05, "ω = {w}");
        // A window that holds only the last 20 samples sees too few of them.
        assert_eq!(r.rate(0.099, 0.02, 21), None);
        assert_eq!(r.len(), 100);
        r.clear();
        assert!(r.is_empty());
    }
}
