//! Every parameter of the supervisor: defaults, validation and the gain conditions (23).
//!
//! What it is for: [`SupervisorConfig`] holds the gains of the laws (6) and (10), the
//! contact detector's threshold, the speed test of (33b) and the robust-recovery and
//! curvature options. [`SupervisorConfig::default`] is what a scenario without a
//! `[controller]` table gets; [`SupervisorConfig::validate`] applies the range rules the
//! scenario compiler applies to these values; [`SupervisorConfig::gain_conditions`] evaluates
//! the inequalities (23) of Prop. 2 once, for the warning of a run and the table of a design
//! check alike; [`strict_speed_bound`] is the bound of the strict speed test (30)/(33b).
//!
//! What it is not: it runs nothing (the automaton is [`crate::supervisor::Supervisor`]), and it
//! does not know the robot: the inertia bounds come from the robot model
//! ([`crate::robot::Robot::inertia_bounds`]).

use std::fmt;

use super::curvature::CurvatureCompensation;
use super::cycles::CycleBreak;
use super::slide_speed::{Reacquire, SlideSpeed};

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
    /// How the slide speed follows the surface felt (paper-notes §2.11f).
    pub slide_speed: SlideSpeed,
    /// What the contact law does while the force is lost (paper-notes §2.11f).
    pub reacquire: Reacquire,
    /// Cycle detection across contact episodes (paper-notes §2.11g).
    pub cycles: CycleBreak,
    /// Relative tolerance of the slide-direction tie: |−∇φ·R(90°)η| ≤ tol·‖∇φ‖.
    pub tie_tol: f64,
    /// Slide sign s used on a tie (+1 or −1).
    pub default_slide_sign: f64,
    /// Obstacle stiffness K the gains were designed for (N/m): enters the strict bound.
    pub stiffness: f64,
    /// Lower and upper bounds on the eigenvalues of the task-space inertia M (kg), used only
    /// by the strict speed test. They are the robot's: [`Controller::new`] replaces whatever
    /// this holds by [`Robot::inertia_bounds`] of the robot it drives (m·I for the point
    /// mass, the sampled bounds of Λ for the arm); a [`Supervisor`] built directly uses the
    /// value as given.
    ///
    /// [`Controller::new`]: crate::controller::Controller::new
    /// [`Robot::inertia_bounds`]: crate::robot::Robot::inertia_bounds
    /// [`Supervisor`]: crate::supervisor::Supervisor
    pub inertia_bounds: (f64, f64),
}

impl Default for SupervisorConfig {
    /// The defaults of a scenario file (fig05's gains, which meet (23) for K = 1e4 N/m): the
    /// `[controller]` defaults, `sensor.f_on = 0` (the literal G_nc), one detection sample,
    /// a 1 kHz control period, K = 1e4 N/m and a unit mass.
    ///
    /// ```
    /// use forcenav_control::supervisor::SupervisorConfig;
    /// let c = SupervisorConfig::default();
    /// assert_eq!((c.k_d_contact, c.k_f, c.k_i, c.f_d), (30.0, 0.05, 0.04, 0.1));
    /// assert!(c.validate().is_ok());
    /// assert!(c.gain_conditions().iter().all(|g| g.holds));
    /// ```
    fn default() -> Self {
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
            slide_speed: SlideSpeed::Adaptive {
                max_normal_accel: 0.05,
                window: 0.1,
                max_accel: 0.05,
                min_nominal: 0.02,
            },
            reacquire: Reacquire::LastContact {
                gain: 10.0,
                depth: 1e-3,
            },
            cycles: CycleBreak::FlipOnce {
                tol: 5e-3,
                stall_time: 10.0,
                corner_memory: 0.1,
            },
            tie_tol: 1e-9,
            default_slide_sign: 1.0,
            stiffness: 1e4,
            inertia_bounds: (1.0, 1.0),
        }
    }
}

/// The free-mode dwell before re-arming (s) of [`ReArm::Dwell`] when a configuration gives
/// none (the scenario key `controller.dwell_time`).
pub const DEFAULT_DWELL_TIME: f64 = 0.05;

impl SupervisorConfig {
    /// A configuration that meets (23) for K = 1e4 N/m (fig05's defaults), for examples: the
    /// same as [`SupervisorConfig::default`].
    pub fn example() -> Self {
        SupervisorConfig::default()
    }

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

    /// Checks every parameter against the range the scenario compiler requires of it, in the
    /// compiler's order, and returns the first that fails:
    ///
    /// - positive and finite: `k_d_free`, `k_d_contact`, `k_f`, `f_d`, `v_d_ratio`, the
    ///   robust recovery's `lost_timeout` and `integral_limit`, `model_stiffness` (K), the
    ///   curvature feed-forward's `curvature_window` and `curvature_max_accel`, the adaptive
    ///   slide speed's `slide_max_normal_accel`, `slide_window` and `slide_accel`, `reacquire_gain`,
    ///   `cycle_tol`, `cycle_stall_time`, and the control `period`;
    /// - finite and ≥ 0: `k_i`, `v_min`, the re-arm `dwell_time`, the recovery's
    ///   `approach_speed`, `reacquire_depth`, `tie_tol` and `sensor.f_on`;
    /// - ranges: `v_d_ratio` < 1, `windup_floor` in [0, 1), `default_slide_sign` ±1,
    ///   `sensor.detect_samples` ≥ 1, and 0 ≤ λ_min ≤ λ_max for `inertia_bounds` (λ_max may be
    ///   ∞: the arm's bounds are (0, ∞) when no configuration is sampled).
    ///
    /// A value that only one variant of an option holds (`dwell_time` of
    /// [`ReArm::Dwell`], the fields of [`ContactRecovery::Robust`],
    /// [`CurvatureCompensation::Measured`], [`SlideSpeed::Adaptive`],
    /// [`Reacquire::LastContact`] and [`CycleBreak::FlipOnce`]) is checked when that variant is selected. The
    /// [`ConfigError`] names the parameter by its scenario key.
    ///
    /// ```
    /// use forcenav_control::supervisor::{ConfigError, SupervisorConfig};
    /// let mut c = SupervisorConfig::default();
    /// c.k_f = 0.0;
    /// let e = c.validate().unwrap_err();
    /// assert_eq!(e.to_string(), "`k_f`: expected a positive number, found 0");
    /// assert_eq!(e.path(), "controller.k_f");
    /// ```
    pub fn validate(&self) -> Result<(), ConfigError> {
        use Requirement::*;
        let check = |field: &'static str, value: f64, req: Requirement| match req.fails(value) {
            Some(reason) => Err(ConfigError::Invalid {
                field,
                value,
                reason,
            }),
            None => Ok(()),
        };
        check("k_d_free", self.k_d_free, Positive)?;
        check("k_d_contact", self.k_d_contact, Positive)?;
        check("k_f", self.k_f, Positive)?;
        check("f_d", self.f_d, Positive)?;
        check("k_i", self.k_i, NonNegative)?;
        check("v_d_ratio", self.v_d_ratio, Positive)?;
        check("v_d_ratio", self.v_d_ratio, RatioBelowOne)?;
        check("v_min", self.v_min, NonNegative)?;
        if let ReArm::Dwell(d) = self.re_arm {
            check("dwell_time", d, NonNegative)?;
        }
        if let ContactRecovery::Robust {
            approach_speed,
            lost_timeout,
            integral_limit,
            windup_floor,
        } = self.contact_recovery
        {
            check("approach_speed", approach_speed, NonNegative)?;
            check("lost_timeout", lost_timeout, Positive)?;
            check("integral_limit", integral_limit, Positive)?;
            check("windup_floor", windup_floor, Fraction)?;
        }
        check("tie_tol", self.tie_tol, NonNegative)?;
        check("default_slide_sign", self.default_slide_sign, Sign)?;
        check("model_stiffness", self.stiffness, Positive)?;
        if let CurvatureCompensation::Measured { window, max_accel } = self.curvature {
            check("curvature_window", window, Positive)?;
            check("curvature_max_accel", max_accel, Positive)?;
        }
        if let SlideSpeed::Adaptive {
            max_normal_accel,
            window,
            max_accel,
            min_nominal,
        } = self.slide_speed
        {
            check("slide_max_normal_accel", max_normal_accel, Positive)?;
            check("slide_window", window, Positive)?;
            check("slide_accel", max_accel, Positive)?;
            check("slide_nominal_min", min_nominal, NonNegative)?;
        }
        if let Reacquire::LastContact { gain, depth } = self.reacquire {
            check("reacquire_gain", gain, Positive)?;
            check("reacquire_depth", depth, NonNegative)?;
        }
        if let CycleBreak::FlipOnce {
            tol,
            stall_time,
            corner_memory,
        } = self.cycles
        {
            check("cycle_tol", tol, Positive)?;
            check("cycle_stall_time", stall_time, Positive)?;
            check("cycle_corner_memory", corner_memory, NonNegative)?;
        }
        check("sensor.f_on", self.f_on, NonNegative)?;
        check(
            "sensor.detect_samples",
            self.detect_samples as f64,
            AtLeastOne,
        )?;
        check("period", self.period, Positive)?;
        let (lo, hi) = self.inertia_bounds;
        check("inertia_bounds", lo, NonNegativeOrInfinite)?;
        check("inertia_bounds", hi, NonNegativeOrInfinite)?;
        if lo > hi {
            return Err(ConfigError::Invalid {
                field: "inertia_bounds",
                value: lo,
                reason: Reason::AboveUpperBound(hi),
            });
        }
        Ok(())
    }

    /// The three inequalities (23) of Prop. 2 for the contact gains and the stiffness K the
    /// gains were designed for ([`SupervisorConfig::stiffness`]): K_D > 3,
    /// K_F > K_I + K_D/K and K_F > 2/K.
    ///
    /// ```
    /// use forcenav_control::supervisor::SupervisorConfig;
    /// let mut c = SupervisorConfig::default();
    /// c.stiffness = 1e3; // K_D/K = 0.03 > K_F − K_I = 0.01
    /// let g = c.gain_conditions();
    /// assert!(g[0].holds && !g[1].holds && g[2].holds);
    /// assert_eq!(
    ///     g[1].message(),
    ///     "(23) K_F > K_I + K_D/K fails: 0.05 ≤ 0.04 + 30/1000 = 0.07"
    /// );
    /// ```
    pub fn gain_conditions(&self) -> [GainCondition; 3] {
        self.gain_conditions_for(self.stiffness)
    }

    /// The inequalities (23) of [`gain_conditions`](Self::gain_conditions) for another
    /// stiffness `k` (N/m), e.g. the true world's when the gains were designed for another.
    pub fn gain_conditions_for(&self, k: f64) -> [GainCondition; 3] {
        let (k_d, k_f, k_i) = (self.k_d_contact, self.k_f, self.k_i);
        let make = |inequality, lhs: f64, rhs: f64| GainCondition {
            inequality,
            lhs,
            rhs,
            holds: lhs > rhs,
            k_d,
            k_f,
            k_i,
            stiffness: k,
        };
        [
            make(GainInequality::DampingAboveThree, k_d, 3.0),
            make(GainInequality::ForceGainAboveIntegral, k_f, k_i + k_d / k),
            make(GainInequality::ForceGainAboveTwoOverK, k_f, 2.0 / k),
        ]
    }
}

/// What a parameter must be (the rules of [`SupervisorConfig::validate`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Requirement {
    Positive,
    NonNegative,
    NonNegativeOrInfinite,
    RatioBelowOne,
    Fraction,
    Sign,
    AtLeastOne,
}

impl Requirement {
    /// Why `v` fails the requirement, or None when it meets it.
    fn fails(self, v: f64) -> Option<Reason> {
        match self {
            Requirement::Positive if !v.is_finite() => Some(Reason::NotFinite),
            Requirement::Positive => (v <= 0.0).then_some(Reason::NotPositive),
            Requirement::NonNegative if !v.is_finite() => Some(Reason::NotFinite),
            Requirement::NonNegative => (v < 0.0).then_some(Reason::Negative),
            Requirement::NonNegativeOrInfinite => {
                (v.is_nan() || v < 0.0).then_some(Reason::Negative)
            }
            Requirement::RatioBelowOne => (v >= 1.0).then_some(Reason::NotBelowOne),
            Requirement::Fraction => (!(0.0..1.0).contains(&v)).then_some(Reason::NotAFraction),
            Requirement::Sign => (v != 1.0 && v != -1.0).then_some(Reason::NotASign),
            Requirement::AtLeastOne => (v < 1.0).then_some(Reason::Zero),
        }
    }
}

/// Why a parameter of [`SupervisorConfig`] was refused.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Reason {
    /// Not a finite number.
    NotFinite,
    /// Zero or negative where a positive number is needed.
    NotPositive,
    /// Negative (or NaN) where a number ≥ 0 is needed.
    Negative,
    /// `v_d_ratio` ≥ 1 (it must lie in (0, 1)).
    NotBelowOne,
    /// `windup_floor` outside [0, 1).
    NotAFraction,
    /// `default_slide_sign` neither 1 nor −1.
    NotASign,
    /// `sensor.detect_samples` = 0.
    Zero,
    /// The lower inertia bound exceeds the upper one (given here).
    AboveUpperBound(f64),
}

/// A parameter of [`SupervisorConfig`] out of its range ([`SupervisorConfig::validate`]).
///
/// The message after the key is the scenario compiler's, word for word ([`ConfigError::message`]).
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum ConfigError {
    /// A parameter out of its range.
    #[error("`{field}`: {}", describe(.value, .reason))]
    Invalid {
        /// The parameter, by its scenario key: a `[controller]` key bare (`k_f`,
        /// `model_stiffness` for [`SupervisorConfig::stiffness`], `dwell_time`,
        /// `curvature_window`, …), a `[sensor]` key with its table (`sensor.f_on`,
        /// `sensor.detect_samples`), and `period` / `inertia_bounds` for the two that no key
        /// sets directly (1/`sim.control_rate`, and the robot model's).
        field: &'static str,
        /// Its value (`detect_samples` as a number).
        value: f64,
        /// What is wrong with it.
        reason: Reason,
    },
}

impl ConfigError {
    /// The parameter's key (see [`ConfigError::Invalid`]).
    pub fn field(&self) -> &'static str {
        match self {
            ConfigError::Invalid { field, .. } => field,
        }
    }

    /// The parameter's dotted path in a scenario file: `controller.<key>` for the bare
    /// `[controller]` keys, the `[sensor]` keys as they are, `sim.control_rate` for the
    /// period and `robot.model_mass` for the inertia bounds.
    pub fn path(&self) -> String {
        match self.field() {
            "period" => "sim.control_rate".to_string(),
            "inertia_bounds" => "robot.model_mass".to_string(),
            f if f.contains('.') => f.to_string(),
            f => format!("controller.{f}"),
        }
    }

    /// What was expected and what was found, as the scenario compiler words it (e.g.
    /// "expected a positive number, found 0").
    pub fn message(&self) -> String {
        let ConfigError::Invalid { value, reason, .. } = self;
        describe(value, reason)
    }
}

/// The scenario compiler's wording of a refusal.
fn describe(value: &f64, reason: &Reason) -> String {
    let value = *value;
    match *reason {
        Reason::NotFinite => format!("expected a finite number, found {value}"),
        Reason::NotPositive => format!("expected a positive number, found {value}"),
        Reason::Negative => format!("expected a number ≥ 0, found {value}"),
        Reason::NotBelowOne => format!("expected a ratio in (0, 1), found {value}"),
        Reason::NotAFraction => format!("expected a fraction in [0, 1), found {value}"),
        Reason::NotASign => format!("expected 1 or -1, found {value}"),
        Reason::Zero => "expected at least 1 sample".to_string(),
        Reason::AboveUpperBound(hi) => {
            format!("expected λ_min ≤ λ_max, found ({value}, {hi})")
        }
    }
}

/// Which inequality of (23) a [`GainCondition`] is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum GainInequality {
    /// K_D > 3.
    DampingAboveThree,
    /// K_F > K_I + K_D/K.
    ForceGainAboveIntegral,
    /// K_F > 2/K.
    ForceGainAboveTwoOverK,
}

/// One inequality lhs > rhs of (23), evaluated ([`SupervisorConfig::gain_conditions`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GainCondition {
    /// Which inequality.
    pub inequality: GainInequality,
    /// Its left-hand side (K_D or K_F).
    pub lhs: f64,
    /// Its right-hand side (3, K_I + K_D/K or 2/K).
    pub rhs: f64,
    /// lhs > rhs (false when either is NaN).
    pub holds: bool,
    /// K_D of the contact law (10).
    pub k_d: f64,
    /// K_F.
    pub k_f: f64,
    /// K_I.
    pub k_i: f64,
    /// The stiffness K it was evaluated for (N/m).
    pub stiffness: f64,
}

impl GainCondition {
    /// The inequality as written in the paper: `"K_D > 3"`, `"K_F > K_I + K_D/K"` or
    /// `"K_F > 2/K"`.
    pub fn name(&self) -> &'static str {
        match self.inequality {
            GainInequality::DampingAboveThree => "K_D > 3",
            GainInequality::ForceGainAboveIntegral => "K_F > K_I + K_D/K",
            GainInequality::ForceGainAboveTwoOverK => "K_F > 2/K",
        }
    }

    /// lhs ≤ rhs: the inequality is violated (false when either side is NaN, so that a NaN
    /// gain, which the validation refuses anyway, raises no warning). For finite values this
    /// is `!holds`.
    pub fn violated(&self) -> bool {
        self.lhs <= self.rhs
    }

    /// The warning for a violated inequality, as a run reports it, e.g.
    /// `"(23) K_D > 3 fails: k_d_contact = 2"` or
    /// `"(23) K_F > 2/K fails: 0.0001 ≤ 0.0002"`. The gains and K are written as given; the
    /// derived right-hand sides (K_I + K_D/K, 2/K) to 4 significant digits (`0.043`, not
    /// `0.043000000000000003`).
    pub fn message(&self) -> String {
        let (k_d, k_f, k_i, k) = (self.k_d, self.k_f, self.k_i, self.stiffness);
        match self.inequality {
            GainInequality::DampingAboveThree => {
                format!("(23) K_D > 3 fails: k_d_contact = {k_d}")
            }
            GainInequality::ForceGainAboveIntegral => format!(
                "(23) K_F > K_I + K_D/K fails: {k_f} ≤ {k_i} + {k_d}/{k} = {}",
                sig4(self.rhs)
            ),
            GainInequality::ForceGainAboveTwoOverK => {
                format!("(23) K_F > 2/K fails: {k_f} ≤ {}", sig4(self.rhs))
            }
        }
    }

    /// The inequality with its numbers, whether it holds or not, as a design check lists it,
    /// e.g. `"(23) K_D > 3: K_D = 30"` or `"(23) K_F > 2/K: 0.05 > 0.0002"`; numbers as in
    /// [`message`](Self::message).
    pub fn statement(&self) -> String {
        let (k_d, k_f, k_i, k) = (self.k_d, self.k_f, self.k_i, self.stiffness);
        match self.inequality {
            GainInequality::DampingAboveThree => format!("(23) K_D > 3: K_D = {k_d}"),
            GainInequality::ForceGainAboveIntegral => format!(
                "(23) K_F > K_I + K_D/K: {k_f} > {k_i} + {k_d}/{k} = {}",
                sig4(self.rhs)
            ),
            GainInequality::ForceGainAboveTwoOverK => {
                format!("(23) K_F > 2/K: {k_f} > {}", sig4(self.rhs))
            }
        }
    }
}

/// `x` rounded to 4 significant digits, for printing a derived number with `{}`
/// (`0.043000000000000003` → `0.043`, `2/3e4` → `0.00006667`); zero and non-finite unchanged.
pub(crate) fn sig4(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    format!("{x:.3e}").parse().unwrap_or(x)
}

impl fmt::Display for GainCondition {
    /// The [`statement`](GainCondition::statement).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.statement())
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

#[cfg(test)]
mod tests {
    use super::*;

    /// forcenav-sim's `gain_warnings` as it was written (scenario.rs) before this function,
    /// with the derived numbers to 4 significant digits.
    fn old_gain_warnings(c: &SupervisorConfig) -> Vec<String> {
        let k = c.stiffness;
        let mut w = Vec::new();
        if c.k_d_contact <= 3.0 {
            w.push(format!(
                "(23) K_D > 3 fails: k_d_contact = {}",
                c.k_d_contact
            ));
        }
        if c.k_f <= c.k_i + c.k_d_contact / k {
            w.push(format!(
                "(23) K_F > K_I + K_D/K fails: {} ≤ {} + {}/{} = {}",
                c.k_f,
                c.k_i,
                c.k_d_contact,
                k,
                sig4(c.k_i + c.k_d_contact / k)
            ));
        }
        if c.k_f <= 2.0 / k {
            w.push(format!(
                "(23) K_F > 2/K fails: {} ≤ {}",
                c.k_f,
                sig4(2.0 / k)
            ));
        }
        w
    }

    /// forcenav-sim's check.rs conditions as they were written, with the derived numbers to 4
    /// significant digits.
    fn old_check(c: &SupervisorConfig, k: f64) -> Vec<(String, bool)> {
        let (kd, kf, ki) = (c.k_d_contact, c.k_f, c.k_i);
        vec![
            (format!("(23) K_D > 3: K_D = {kd}"), kd > 3.0),
            (
                format!(
                    "(23) K_F > K_I + K_D/K: {kf} > {ki} + {kd}/{k} = {}",
                    sig4(ki + kd / k)
                ),
                kf > ki + kd / k,
            ),
            (
                format!("(23) K_F > 2/K: {kf} > {}", sig4(2.0 / k)),
                kf > 2.0 / k,
            ),
        ]
    }

    #[test]
    fn gain_messages_print_derived_numbers_to_4_significant_digits() {
        let c = SupervisorConfig {
            k_d_contact: 30.0,
            k_f: 0.04,
            k_i: 0.04,
            stiffness: 1e4,
            ..SupervisorConfig::default()
        };
        // 0.04 + 30/1e4 is 0.043000000000000003 in f64.
        assert_ne!(format!("{}", 0.04 + 30.0 / 1e4), "0.043");
        let g = c.gain_conditions();
        assert_eq!(
            g[1].message(),
            "(23) K_F > K_I + K_D/K fails: 0.04 ≤ 0.04 + 30/10000 = 0.043"
        );
        let g = SupervisorConfig { k_f: 0.05, ..c }.gain_conditions_for(3e4);
        assert_eq!(
            g[1].statement(),
            "(23) K_F > K_I + K_D/K: 0.05 > 0.04 + 30/30000 = 0.041"
        );
        assert_eq!(g[2].statement(), "(23) K_F > 2/K: 0.05 > 0.00006667");
        let g = SupervisorConfig { k_f: 1e-5, ..c }.gain_conditions_for(3e4);
        assert_eq!(g[2].message(), "(23) K_F > 2/K fails: 0.00001 ≤ 0.00006667");
        assert_eq!(sig4(123456.0), 123500.0);
        assert!(sig4(f64::NAN).is_nan());
    }

    #[test]
    fn gain_conditions_reproduce_both_old_texts() {
        let values = [
            0.0,
            1e-4,
            0.01,
            0.04,
            0.05,
            2.0,
            3.0,
            3.0000000000000004,
            30.0,
            1e3,
            1e4,
            1e6,
            f64::INFINITY,
            f64::NAN,
        ];
        let mut n = 0;
        for &k_d in &values {
            for &k_f in &values {
                for &k_i in &values[..6] {
                    for &k in &values[5..] {
                        let c = SupervisorConfig {
                            k_d_contact: k_d,
                            k_f,
                            k_i,
                            stiffness: k,
                            ..SupervisorConfig::default()
                        };
                        let got: Vec<String> = c
                            .gain_conditions()
                            .iter()
                            .filter(|g| g.violated())
                            .map(GainCondition::message)
                            .collect();
                        assert_eq!(got, old_gain_warnings(&c));
                        let k_true = 2.5 * k;
                        let got: Vec<(String, bool)> = c
                            .gain_conditions_for(k_true)
                            .iter()
                            .map(|g| (g.statement(), g.holds))
                            .collect();
                        assert_eq!(got, old_check(&c, k_true));
                        n += 1;
                    }
                }
            }
        }
        assert!(n > 5000);
    }

    #[test]
    fn gain_conditions_name_their_inequality() {
        let g = SupervisorConfig::default().gain_conditions();
        let names: Vec<_> = g.iter().map(GainCondition::name).collect();
        assert_eq!(names, ["K_D > 3", "K_F > K_I + K_D/K", "K_F > 2/K"]);
        assert!(g.iter().all(|g| g.holds && !g.violated()));
        assert_eq!(g[0].to_string(), "(23) K_D > 3: K_D = 30");
        assert_eq!((g[1].lhs, g[1].rhs), (0.05, 0.04 + 30.0 / 1e4));
    }

    #[test]
    fn default_is_the_example_and_valid() {
        assert_eq!(SupervisorConfig::default(), SupervisorConfig::example());
        assert_eq!(SupervisorConfig::default().validate(), Ok(()));
    }

    fn refused(c: SupervisorConfig) -> (String, String) {
        let e = c.validate().unwrap_err();
        (e.path(), e.message())
    }

    #[test]
    fn validation_refuses_what_the_scenario_compiler_refuses() {
        let d = SupervisorConfig::default;
        let cases: Vec<(SupervisorConfig, &str, &str)> = vec![
            (
                SupervisorConfig {
                    k_d_free: 0.0,
                    ..d()
                },
                "controller.k_d_free",
                "expected a positive number, found 0",
            ),
            (
                SupervisorConfig {
                    k_d_contact: f64::INFINITY,
                    ..d()
                },
                "controller.k_d_contact",
                "expected a finite number, found inf",
            ),
            (
                SupervisorConfig { f_d: -1.0, ..d() },
                "controller.f_d",
                "expected a positive number, found -1",
            ),
            (
                SupervisorConfig { k_i: -0.5, ..d() },
                "controller.k_i",
                "expected a number ≥ 0, found -0.5",
            ),
            (
                SupervisorConfig {
                    v_d_ratio: 1.0,
                    ..d()
                },
                "controller.v_d_ratio",
                "expected a ratio in (0, 1), found 1",
            ),
            (
                SupervisorConfig {
                    v_d_ratio: 0.0,
                    ..d()
                },
                "controller.v_d_ratio",
                "expected a positive number, found 0",
            ),
            (
                SupervisorConfig {
                    v_min: f64::NAN,
                    ..d()
                },
                "controller.v_min",
                "expected a finite number, found NaN",
            ),
            (
                SupervisorConfig {
                    re_arm: ReArm::Dwell(-0.1),
                    ..d()
                },
                "controller.dwell_time",
                "expected a number ≥ 0, found -0.1",
            ),
            (
                SupervisorConfig {
                    contact_recovery: ContactRecovery::Robust {
                        approach_speed: 5e-3,
                        lost_timeout: 0.0,
                        integral_limit: 1.0,
                        windup_floor: 0.5,
                    },
                    ..d()
                },
                "controller.lost_timeout",
                "expected a positive number, found 0",
            ),
            (
                SupervisorConfig {
                    contact_recovery: ContactRecovery::Robust {
                        approach_speed: 5e-3,
                        lost_timeout: 2.0,
                        integral_limit: 1.0,
                        windup_floor: 1.0,
                    },
                    ..d()
                },
                "controller.windup_floor",
                "expected a fraction in [0, 1), found 1",
            ),
            (
                SupervisorConfig {
                    tie_tol: -1e-9,
                    ..d()
                },
                "controller.tie_tol",
                "expected a number ≥ 0, found -0.000000001",
            ),
            (
                SupervisorConfig {
                    default_slide_sign: 0.5,
                    ..d()
                },
                "controller.default_slide_sign",
                "expected 1 or -1, found 0.5",
            ),
            (
                SupervisorConfig {
                    stiffness: 0.0,
                    ..d()
                },
                "controller.model_stiffness",
                "expected a positive number, found 0",
            ),
            (
                SupervisorConfig {
                    curvature: CurvatureCompensation::Measured {
                        window: 0.1,
                        max_accel: -1.0,
                    },
                    ..d()
                },
                "controller.curvature_max_accel",
                "expected a positive number, found -1",
            ),
            (
                SupervisorConfig { f_on: -0.1, ..d() },
                "sensor.f_on",
                "expected a number ≥ 0, found -0.1",
            ),
            (
                SupervisorConfig {
                    detect_samples: 0,
                    ..d()
                },
                "sensor.detect_samples",
                "expected at least 1 sample",
            ),
            (
                SupervisorConfig { period: 0.0, ..d() },
                "sim.control_rate",
                "expected a positive number, found 0",
            ),
            (
                SupervisorConfig {
                    inertia_bounds: (2.0, 1.0),
                    ..d()
                },
                "robot.model_mass",
                "expected λ_min ≤ λ_max, found (2, 1)",
            ),
            (
                SupervisorConfig {
                    inertia_bounds: (f64::NAN, 1.0),
                    ..d()
                },
                "robot.model_mass",
                "expected a number ≥ 0, found NaN",
            ),
        ];
        for (c, path, message) in cases {
            assert_eq!(refused(c), (path.to_string(), message.to_string()));
        }
        // The first failure in the compiler's order is reported.
        let c = SupervisorConfig {
            k_f: 0.0,
            f_on: -1.0,
            ..d()
        };
        assert_eq!(c.validate().unwrap_err().field(), "k_f");
        // Accepted edge values: the arm's unsampled bounds, zero thresholds, the literal laws.
        let ok = SupervisorConfig {
            inertia_bounds: (0.0, f64::INFINITY),
            k_i: 0.0,
            v_min: 0.0,
            default_slide_sign: -1.0,
            re_arm: ReArm::Dwell(0.0),
            contact_recovery: ContactRecovery::None,
            curvature: CurvatureCompensation::None,
            ..d()
        };
        assert_eq!(ok.validate(), Ok(()));
        let e = SupervisorConfig { k_f: 0.0, ..d() }.validate().unwrap_err();
        assert_eq!(e.to_string(), "`k_f`: expected a positive number, found 0");
    }
}
