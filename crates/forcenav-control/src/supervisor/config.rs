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
//! ([`crate::robot::Robot::inertia_bounds`]); nor does it know the scenario file: a refusal
//! names the parameter as a [`Param`], which the scenario layer maps to its own key.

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

/// How the slide direction is chosen in space, where the tangent plane of the surface holds a
/// circle of directions (paper-notes §2.20). In the plane there is one slide line and this is
/// not read.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SlidePlane {
    /// The default: the plane spanned by η and −∇φ at the hit, fixed for the episode; the
    /// slide follows the surface's intersection with it, τ = s·normalize(n × η). A loop closed
    /// in the plane (back within `loop_tol` of where the plane was set, after ≥ 4·`loop_tol`
    /// of reach and ≥ 10·`loop_tol` of path) turns it about the hit normal, to the next angle
    /// of π·(0, ½, ¼, ¾, ⅛, …) (the van der Corput sequence); once loops have closed in
    /// `planes` planes the supervisor reports that no exit was found
    /// ([`super::Supervisor::exploration`]). `loop_tol` = 0 never turns it.
    Hit {
        /// Planes to explore before answering (≥ 1).
        planes: u32,
        /// Loop-closure tolerance (m).
        loop_tol: f64,
    },
    /// The plane re-chosen at every sample from the current η and −∇φ: the tangent projection
    /// of −∇φ, which stops at the minimum of φ on the surface (the pitfall of §2.20, kept to be
    /// measured beside the default).
    Follow,
}

impl Default for SlidePlane {
    /// [`SlidePlane::Hit`] with 16 planes (π/16 ≈ 11° apart once all are explored) and a 2 mm
    /// loop tolerance (`sim.loop_tol`'s default).
    fn default() -> Self {
        SlidePlane::Hit {
            planes: 16,
            loop_tol: 2e-3,
        }
    }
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
    /// How the slide plane is kept in space (paper-notes §2.20); not read in the plane.
    pub slide_plane: SlidePlane,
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
            slide_plane: SlidePlane::default(),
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
    /// (paper-notes §1.6, from (31)–(32)).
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
    ///   robust recovery's `lost_timeout` and `integral_limit`, `stiffness` (K), the curvature
    ///   feed-forward's `window` and `max_accel`, the adaptive slide speed's
    ///   `max_normal_accel`, `window` and `max_accel`, the re-acquisition's `gain`, the cycle
    ///   detection's `tol` and `stall_time`, and the control `period`;
    /// - finite and ≥ 0: `k_i`, `v_min`, the dwell of [`ReArm::Dwell`], the recovery's
    ///   `approach_speed`, the adaptive slide speed's `min_nominal`, the re-acquisition's
    ///   `depth`, `tie_tol`, the cycle detection's `corner_memory` and `f_on`;
    /// - ranges: `v_d_ratio` < 1, `windup_floor` in [0, 1), `default_slide_sign` ±1,
    ///   `detect_samples` ≥ 1, and 0 ≤ λ_min ≤ λ_max for `inertia_bounds` (λ_max may be ∞:
    ///   the arm's bounds are (0, ∞) when no configuration is sampled).
    ///
    /// A value that only one variant of an option holds (`dwell_time` of
    /// [`ReArm::Dwell`], the fields of [`ContactRecovery::Robust`],
    /// [`CurvatureCompensation::Measured`], [`SlideSpeed::Adaptive`],
    /// [`Reacquire::LastContact`] and [`CycleBreak::FlipOnce`]) is checked when that variant is
    /// selected. The [`ConfigError`] names the parameter as a [`Param`].
    ///
    /// ```
    /// use forcenav_control::supervisor::{Param, SupervisorConfig};
    /// let mut c = SupervisorConfig::default();
    /// c.k_f = 0.0;
    /// let e = c.validate().unwrap_err();
    /// assert_eq!(e.param(), Param::KF);
    /// assert_eq!(e.to_string(), "`k_f`: expected a positive number, found 0");
    /// ```
    pub fn validate(&self) -> Result<(), ConfigError> {
        use Requirement::*;
        let check = |param: Param, value: f64, req: Requirement| match req.fails(value) {
            Some(reason) => Err(ConfigError::Invalid {
                param,
                value,
                reason,
            }),
            None => Ok(()),
        };
        check(Param::KDFree, self.k_d_free, Positive)?;
        check(Param::KDContact, self.k_d_contact, Positive)?;
        check(Param::KF, self.k_f, Positive)?;
        check(Param::FD, self.f_d, Positive)?;
        check(Param::KI, self.k_i, NonNegative)?;
        check(Param::VDRatio, self.v_d_ratio, Positive)?;
        check(Param::VDRatio, self.v_d_ratio, RatioBelowOne)?;
        check(Param::VMin, self.v_min, NonNegative)?;
        if let ReArm::Dwell(d) = self.re_arm {
            check(Param::Dwell, d, NonNegative)?;
        }
        if let ContactRecovery::Robust {
            approach_speed,
            lost_timeout,
            integral_limit,
            windup_floor,
        } = self.contact_recovery
        {
            check(Param::ApproachSpeed, approach_speed, NonNegative)?;
            check(Param::LostTimeout, lost_timeout, Positive)?;
            check(Param::IntegralLimit, integral_limit, Positive)?;
            check(Param::WindupFloor, windup_floor, Fraction)?;
        }
        check(Param::TieTol, self.tie_tol, NonNegative)?;
        check(Param::DefaultSlideSign, self.default_slide_sign, Sign)?;
        check(Param::Stiffness, self.stiffness, Positive)?;
        if let CurvatureCompensation::Measured { window, max_accel } = self.curvature {
            check(Param::CurvatureWindow, window, Positive)?;
            check(Param::CurvatureMaxAccel, max_accel, Positive)?;
        }
        if let SlideSpeed::Adaptive {
            max_normal_accel,
            window,
            max_accel,
            min_nominal,
        } = self.slide_speed
        {
            check(Param::SlideMaxNormalAccel, max_normal_accel, Positive)?;
            check(Param::SlideWindow, window, Positive)?;
            check(Param::SlideMaxAccel, max_accel, Positive)?;
            check(Param::SlideMinNominal, min_nominal, NonNegative)?;
        }
        if let Reacquire::LastContact { gain, depth } = self.reacquire {
            check(Param::ReacquireGain, gain, Positive)?;
            check(Param::ReacquireDepth, depth, NonNegative)?;
        }
        if let CycleBreak::FlipOnce {
            tol,
            stall_time,
            corner_memory,
        } = self.cycles
        {
            check(Param::CycleTol, tol, Positive)?;
            check(Param::CycleStallTime, stall_time, Positive)?;
            check(Param::CycleCornerMemory, corner_memory, NonNegative)?;
        }
        check(Param::FOn, self.f_on, NonNegative)?;
        check(Param::DetectSamples, self.detect_samples as f64, AtLeastOne)?;
        check(Param::Period, self.period, Positive)?;
        let (lo, hi) = self.inertia_bounds;
        check(Param::InertiaBounds, lo, NonNegativeOrInfinite)?;
        check(Param::InertiaBounds, hi, NonNegativeOrInfinite)?;
        if lo > hi {
            return Err(ConfigError::Invalid {
                param: Param::InertiaBounds,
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
    /// `detect_samples` = 0.
    Zero,
    /// The lower inertia bound exceeds the upper one (given here).
    AboveUpperBound(f64),
}

/// A parameter of [`SupervisorConfig`], as [`ConfigError`] names it: a field, or the field of
/// the one variant of an option that holds it (the dwell time of [`ReArm::Dwell`], the fields
/// of [`ContactRecovery::Robust`], [`CurvatureCompensation::Measured`],
/// [`SlideSpeed::Adaptive`], [`Reacquire::LastContact`] and [`CycleBreak::FlipOnce`]).
///
/// This crate knows no scenario file: the scenario layer maps a parameter to its key.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Param {
    /// [`SupervisorConfig::k_d_free`]: K_D of the free law (6).
    KDFree,
    /// [`SupervisorConfig::k_d_contact`]: K_D of the contact law (10).
    KDContact,
    /// [`SupervisorConfig::k_f`]: K_F of (10).
    KF,
    /// [`SupervisorConfig::f_d`]: the desired force f_d.
    FD,
    /// [`SupervisorConfig::k_i`]: K_I of (10).
    KI,
    /// [`SupervisorConfig::v_d_ratio`]: v_d's ratio to the hit speed.
    VDRatio,
    /// [`SupervisorConfig::v_min`]: v_d's floor.
    VMin,
    /// The dwell of [`ReArm::Dwell`] in [`SupervisorConfig::re_arm`].
    Dwell,
    /// `approach_speed` of [`ContactRecovery::Robust`].
    ApproachSpeed,
    /// `lost_timeout` of [`ContactRecovery::Robust`].
    LostTimeout,
    /// `integral_limit` of [`ContactRecovery::Robust`].
    IntegralLimit,
    /// `windup_floor` of [`ContactRecovery::Robust`].
    WindupFloor,
    /// [`SupervisorConfig::tie_tol`]: the slide-direction tie's tolerance.
    TieTol,
    /// [`SupervisorConfig::default_slide_sign`]: the slide sign on a tie.
    DefaultSlideSign,
    /// [`SupervisorConfig::stiffness`]: the stiffness K of (23) and the strict bound.
    Stiffness,
    /// `window` of [`CurvatureCompensation::Measured`].
    CurvatureWindow,
    /// `max_accel` of [`CurvatureCompensation::Measured`].
    CurvatureMaxAccel,
    /// `max_normal_accel` of [`SlideSpeed::Adaptive`].
    SlideMaxNormalAccel,
    /// `window` of [`SlideSpeed::Adaptive`].
    SlideWindow,
    /// `max_accel` of [`SlideSpeed::Adaptive`].
    SlideMaxAccel,
    /// `min_nominal` of [`SlideSpeed::Adaptive`].
    SlideMinNominal,
    /// `gain` of [`Reacquire::LastContact`].
    ReacquireGain,
    /// `depth` of [`Reacquire::LastContact`].
    ReacquireDepth,
    /// `tol` of [`CycleBreak::FlipOnce`].
    CycleTol,
    /// `stall_time` of [`CycleBreak::FlipOnce`].
    CycleStallTime,
    /// `corner_memory` of [`CycleBreak::FlipOnce`].
    CycleCornerMemory,
    /// [`SupervisorConfig::f_on`]: G_nc's threshold (33a).
    FOn,
    /// [`SupervisorConfig::detect_samples`]: G_nc's debounce.
    DetectSamples,
    /// [`SupervisorConfig::period`]: the control period T.
    Period,
    /// [`SupervisorConfig::inertia_bounds`]: the bounds of the task-space inertia M.
    InertiaBounds,
}

impl Param {
    /// Every parameter, in [`SupervisorConfig::validate`]'s order.
    pub const ALL: [Param; 30] = [
        Param::KDFree,
        Param::KDContact,
        Param::KF,
        Param::FD,
        Param::KI,
        Param::VDRatio,
        Param::VMin,
        Param::Dwell,
        Param::ApproachSpeed,
        Param::LostTimeout,
        Param::IntegralLimit,
        Param::WindupFloor,
        Param::TieTol,
        Param::DefaultSlideSign,
        Param::Stiffness,
        Param::CurvatureWindow,
        Param::CurvatureMaxAccel,
        Param::SlideMaxNormalAccel,
        Param::SlideWindow,
        Param::SlideMaxAccel,
        Param::SlideMinNominal,
        Param::ReacquireGain,
        Param::ReacquireDepth,
        Param::CycleTol,
        Param::CycleStallTime,
        Param::CycleCornerMemory,
        Param::FOn,
        Param::DetectSamples,
        Param::Period,
        Param::InertiaBounds,
    ];

    /// The parameter's Rust name in [`SupervisorConfig`]: the field (`k_f`, `stiffness`,
    /// `period`), or the option's field and its variant's (`contact_recovery.lost_timeout`,
    /// `slide_speed.max_accel`; `re_arm.Dwell` for the dwell time).
    pub fn name(self) -> &'static str {
        match self {
            Param::KDFree => "k_d_free",
            Param::KDContact => "k_d_contact",
            Param::KF => "k_f",
            Param::FD => "f_d",
            Param::KI => "k_i",
            Param::VDRatio => "v_d_ratio",
            Param::VMin => "v_min",
            Param::Dwell => "re_arm.Dwell",
            Param::ApproachSpeed => "contact_recovery.approach_speed",
            Param::LostTimeout => "contact_recovery.lost_timeout",
            Param::IntegralLimit => "contact_recovery.integral_limit",
            Param::WindupFloor => "contact_recovery.windup_floor",
            Param::TieTol => "tie_tol",
            Param::DefaultSlideSign => "default_slide_sign",
            Param::Stiffness => "stiffness",
            Param::CurvatureWindow => "curvature.window",
            Param::CurvatureMaxAccel => "curvature.max_accel",
            Param::SlideMaxNormalAccel => "slide_speed.max_normal_accel",
            Param::SlideWindow => "slide_speed.window",
            Param::SlideMaxAccel => "slide_speed.max_accel",
            Param::SlideMinNominal => "slide_speed.min_nominal",
            Param::ReacquireGain => "reacquire.gain",
            Param::ReacquireDepth => "reacquire.depth",
            Param::CycleTol => "cycles.tol",
            Param::CycleStallTime => "cycles.stall_time",
            Param::CycleCornerMemory => "cycles.corner_memory",
            Param::FOn => "f_on",
            Param::DetectSamples => "detect_samples",
            Param::Period => "period",
            Param::InertiaBounds => "inertia_bounds",
        }
    }
}

/// A parameter of [`SupervisorConfig`] out of its range ([`SupervisorConfig::validate`]).
///
/// The message after the parameter's name is the scenario compiler's, word for word
/// ([`ConfigError::message`]); the scenario layer names the parameter by its own key.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum ConfigError {
    /// A parameter out of its range.
    #[error("`{}`: {}", .param.name(), describe(.value, .reason))]
    Invalid {
        /// The parameter.
        param: Param,
        /// Its value (`detect_samples` as a number, the lower bound for `inertia_bounds`).
        value: f64,
        /// What is wrong with it.
        reason: Reason,
    },
}

impl ConfigError {
    /// The parameter refused.
    pub fn param(&self) -> Param {
        match self {
            ConfigError::Invalid { param, .. } => *param,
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

/// The strict speed-ratio bound of (30)/(33b) re-derived from (31)–(32) (paper-notes §1.6):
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
    fn gain_conditions_name_their_inequality() {
        let g = SupervisorConfig::default().gain_conditions();
        let names: Vec<_> = g.iter().map(GainCondition::name).collect();
        assert_eq!(names, ["K_D > 3", "K_F > K_I + K_D/K", "K_F > 2/K"]);
        assert!(g.iter().all(|g| g.holds && !g.violated()));
        assert_eq!(g[0].to_string(), "(23) K_D > 3: K_D = 30");
        assert_eq!((g[1].lhs, g[1].rhs), (0.05, 0.04 + 30.0 / 1e4));
    }

    #[test]
    fn gain_conditions_are_strict_inequalities() {
        // (23) asks for strict inequalities: on the boundary each fails, just above it holds.
        let c = SupervisorConfig::default();
        let k = c.stiffness;
        let on_boundary = [
            SupervisorConfig {
                k_d_contact: 3.0,
                ..c.clone()
            },
            SupervisorConfig {
                k_f: c.k_i + c.k_d_contact / k,
                ..c.clone()
            },
            SupervisorConfig {
                k_f: 2.0 / k,
                k_i: 0.0,
                k_d_contact: 3.5,
                ..c.clone()
            },
        ];
        for (i, b) in on_boundary.iter().enumerate() {
            let g = b.gain_conditions();
            assert!(!g[i].holds && g[i].violated(), "{}", g[i]);
            let above = SupervisorConfig {
                k_d_contact: if i == 0 {
                    3.0f64.next_up()
                } else {
                    b.k_d_contact
                },
                k_f: if i == 0 { b.k_f } else { b.k_f.next_up() },
                ..b.clone()
            };
            let g = above.gain_conditions();
            assert!(g[i].holds && !g[i].violated(), "{}", g[i]);
        }
        // NaN gains neither hold nor warn (the validation refuses them).
        let g = SupervisorConfig {
            k_f: f64::NAN,
            ..c.clone()
        }
        .gain_conditions();
        assert!(!g[1].holds && !g[1].violated());
        // The design stiffness is the default of gain_conditions_for.
        assert_eq!(c.gain_conditions(), c.gain_conditions_for(k));
    }

    #[test]
    fn strict_bound_is_its_closed_form() {
        // K_D + K_F K = 1: a = 0 and the bound is √(3λ/K).
        let b = strict_speed_bound(0.5, 0.5e-4, 1e4, (2.0, 5.0));
        assert!((b - (3.0 * 2.0 / 1e4f64).sqrt()).abs() < 1e-15, "{b}");
        // a = (K_D + K_F K − 1)λ̄/K = (30 + 500 − 1)·1/1e4 for the defaults.
        let a: f64 = (30.0 + 0.05 * 1e4 - 1.0) / 1e4;
        let want = (3.0f64 / 1e4).sqrt() / (1.0 + a.sqrt());
        assert!((SupervisorConfig::default().strict_bound() - want).abs() < 1e-15);
        // More damping or a heavier upper bound only lowers it.
        let lower = strict_speed_bound(60.0, 0.05, 1e4, (1.0, 1.0));
        assert!(lower < SupervisorConfig::default().strict_bound());
        assert!(strict_speed_bound(30.0, 0.05, 1e4, (1.0, 4.0)) < want);
    }

    /// The default configuration with `param` given a value its rule refuses (the variant that
    /// holds it selected).
    fn with_bad(param: Param) -> SupervisorConfig {
        let mut c = SupervisorConfig::default();
        let robust = |c: &mut SupervisorConfig, k: usize| {
            let mut v = [5e-3, 2.0, 1.0, 0.5];
            v[k] = -1.0;
            c.contact_recovery = ContactRecovery::Robust {
                approach_speed: v[0],
                lost_timeout: v[1],
                integral_limit: v[2],
                windup_floor: v[3],
            };
        };
        match param {
            Param::KDFree => c.k_d_free = 0.0,
            Param::KDContact => c.k_d_contact = -1.0,
            Param::KF => c.k_f = 0.0,
            Param::FD => c.f_d = f64::NAN,
            Param::KI => c.k_i = -1.0,
            Param::VDRatio => c.v_d_ratio = 1.5,
            Param::VMin => c.v_min = f64::INFINITY,
            Param::Dwell => c.re_arm = ReArm::Dwell(-1.0),
            Param::ApproachSpeed => robust(&mut c, 0),
            Param::LostTimeout => robust(&mut c, 1),
            Param::IntegralLimit => robust(&mut c, 2),
            Param::WindupFloor => robust(&mut c, 3),
            Param::TieTol => c.tie_tol = -1.0,
            Param::DefaultSlideSign => c.default_slide_sign = 0.0,
            Param::Stiffness => c.stiffness = 0.0,
            Param::CurvatureWindow | Param::CurvatureMaxAccel => {
                let bad = param == Param::CurvatureWindow;
                c.curvature = CurvatureCompensation::Measured {
                    window: if bad { 0.0 } else { 0.1 },
                    max_accel: if bad { 0.1 } else { 0.0 },
                };
            }
            Param::SlideMaxNormalAccel
            | Param::SlideWindow
            | Param::SlideMaxAccel
            | Param::SlideMinNominal => {
                let v = |p| if p == param { -1.0 } else { 0.05 };
                c.slide_speed = SlideSpeed::Adaptive {
                    max_normal_accel: v(Param::SlideMaxNormalAccel),
                    window: v(Param::SlideWindow),
                    max_accel: v(Param::SlideMaxAccel),
                    min_nominal: v(Param::SlideMinNominal),
                };
            }
            Param::ReacquireGain | Param::ReacquireDepth => {
                let v = |p| if p == param { -1.0 } else { 1e-3 };
                c.reacquire = Reacquire::LastContact {
                    gain: v(Param::ReacquireGain),
                    depth: v(Param::ReacquireDepth),
                };
            }
            Param::CycleTol | Param::CycleStallTime | Param::CycleCornerMemory => {
                let v = |p| if p == param { -1.0 } else { 1.0 };
                c.cycles = CycleBreak::FlipOnce {
                    tol: v(Param::CycleTol),
                    stall_time: v(Param::CycleStallTime),
                    corner_memory: v(Param::CycleCornerMemory),
                };
            }
            Param::FOn => c.f_on = -1.0,
            Param::DetectSamples => c.detect_samples = 0,
            Param::Period => c.period = 0.0,
            Param::InertiaBounds => c.inertia_bounds = (1.0, -1.0),
        }
        c
    }

    #[test]
    fn every_parameter_is_checked_and_named() {
        assert_eq!(SupervisorConfig::default().validate(), Ok(()));
        for p in Param::ALL {
            let e = with_bad(p).validate().unwrap_err();
            assert_eq!(e.param(), p, "{e}");
            assert!(
                e.to_string().starts_with(&format!("`{}`: ", p.name())),
                "{e}"
            );
        }
        let mut names: Vec<_> = Param::ALL.iter().map(|p| p.name()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), Param::ALL.len(), "names are distinct");
        // A parameter of a variant that is not selected is not checked.
        let c = SupervisorConfig {
            re_arm: ReArm::AfterRelease,
            ..with_bad(Param::Dwell)
        };
        assert_eq!(c.validate(), Ok(()));
    }

    fn refused(c: SupervisorConfig) -> (Param, String) {
        let e = c.validate().unwrap_err();
        (e.param(), e.message())
    }

    #[test]
    fn validation_refuses_each_rule_in_the_compilers_words() {
        let d = SupervisorConfig::default;
        let cases: Vec<(SupervisorConfig, Param, &str)> = vec![
            (
                SupervisorConfig {
                    k_d_free: 0.0,
                    ..d()
                },
                Param::KDFree,
                "expected a positive number, found 0",
            ),
            (
                SupervisorConfig {
                    k_d_contact: f64::INFINITY,
                    ..d()
                },
                Param::KDContact,
                "expected a finite number, found inf",
            ),
            (
                SupervisorConfig { f_d: -1.0, ..d() },
                Param::FD,
                "expected a positive number, found -1",
            ),
            (
                SupervisorConfig { k_i: -0.5, ..d() },
                Param::KI,
                "expected a number ≥ 0, found -0.5",
            ),
            (
                SupervisorConfig {
                    v_d_ratio: 1.0,
                    ..d()
                },
                Param::VDRatio,
                "expected a ratio in (0, 1), found 1",
            ),
            (
                SupervisorConfig {
                    v_d_ratio: 0.0,
                    ..d()
                },
                Param::VDRatio,
                "expected a positive number, found 0",
            ),
            (
                SupervisorConfig {
                    v_min: f64::NAN,
                    ..d()
                },
                Param::VMin,
                "expected a finite number, found NaN",
            ),
            (
                SupervisorConfig {
                    re_arm: ReArm::Dwell(-0.1),
                    ..d()
                },
                Param::Dwell,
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
                Param::LostTimeout,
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
                Param::WindupFloor,
                "expected a fraction in [0, 1), found 1",
            ),
            (
                SupervisorConfig {
                    tie_tol: -1e-9,
                    ..d()
                },
                Param::TieTol,
                "expected a number ≥ 0, found -0.000000001",
            ),
            (
                SupervisorConfig {
                    default_slide_sign: 0.5,
                    ..d()
                },
                Param::DefaultSlideSign,
                "expected 1 or -1, found 0.5",
            ),
            (
                SupervisorConfig {
                    stiffness: 0.0,
                    ..d()
                },
                Param::Stiffness,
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
                Param::CurvatureMaxAccel,
                "expected a positive number, found -1",
            ),
            (
                SupervisorConfig { f_on: -0.1, ..d() },
                Param::FOn,
                "expected a number ≥ 0, found -0.1",
            ),
            (
                SupervisorConfig {
                    detect_samples: 0,
                    ..d()
                },
                Param::DetectSamples,
                "expected at least 1 sample",
            ),
            (
                SupervisorConfig { period: 0.0, ..d() },
                Param::Period,
                "expected a positive number, found 0",
            ),
            (
                SupervisorConfig {
                    inertia_bounds: (2.0, 1.0),
                    ..d()
                },
                Param::InertiaBounds,
                "expected λ_min ≤ λ_max, found (2, 1)",
            ),
            (
                SupervisorConfig {
                    inertia_bounds: (f64::NAN, 1.0),
                    ..d()
                },
                Param::InertiaBounds,
                "expected a number ≥ 0, found NaN",
            ),
        ];
        for (c, param, message) in cases {
            assert_eq!(refused(c), (param, message.to_string()));
        }
        // The first failure in the compiler's order is reported.
        let c = SupervisorConfig {
            k_f: 0.0,
            f_on: -1.0,
            ..d()
        };
        assert_eq!(c.validate().unwrap_err().param(), Param::KF);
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
