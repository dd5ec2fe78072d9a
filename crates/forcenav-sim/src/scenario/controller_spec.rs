//! `[controller]` of a scenario file as data: [`ControllerSpec`], the gains of the free law
//! (6) and the contact law (10) and every supervisor option, each key with its default (the
//! controller's own, [`SupervisorConfig::default`]).
//!
//! What it is not: the compilation of these keys into a [`SupervisorConfig`] and the checks of
//! their values ([`super::compile`], [`SupervisorConfig::validate`]); the presets that fill
//! them ([`super::preset`]).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use forcenav_control::supervisor::{
    ContactRecovery, CurvatureCompensation, CycleBreak, Reacquire, SlideSpeed, SupervisorConfig,
    DEFAULT_DWELL_TIME,
};

use super::choices::{
    ControllerKindChoice, CurvatureChoice, CycleChoice, ReArmChoice, ReacquireChoice,
    RecoveryChoice, SlidePlaneChoice, SlideSpeedChoice, SpeedTestChoice,
};
use super::preset::Preset;

/// `[controller]`: the gains of the free law (6) and the contact law (10), and the
/// supervisor's options (guards (33a), (33b)). The gains act on a unit task-space mass: the
/// robot's model (3) multiplies the command u_s by M.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ControllerSpec {
    /// Which preset fills the keys this file leaves unset ([`super::preset`]): `default`
    /// (forcenav's recommended controller), `paper-robust` (the controller that reproduces
    /// Section 6; every built-in scenario selects it) or `paper-literal` (`paper-robust` with
    /// the literal contact law (10)). Keys written in the file or set with `--set` win.
    #[serde(default)]
    pub preset: Preset,
    /// Damping gain K_D of the free law (6) (1/s).
    #[serde(default = "ControllerSpec::d_kd_free")]
    #[schemars(extend("x-unit" = "1/s"))]
    pub k_d_free: f64,
    /// Damping gain K_D of the contact law (10) (1/s); (23) asks K_D > 3.
    #[serde(default = "ControllerSpec::d_kd_contact")]
    #[schemars(extend("x-unit" = "1/s"))]
    pub k_d_contact: f64,
    /// Proportional force gain K_F of (10) ((m/s²)/N); (23) asks K_F > K_I + K_D/K and
    /// K_F > 2/K.
    #[serde(default = "ControllerSpec::d_kf")]
    #[schemars(extend("x-unit" = "(m/s²)/N"))]
    pub k_f: f64,
    /// Integral force gain K_I of (10) ((m/s²)/(N·s)).
    #[serde(default = "ControllerSpec::d_ki")]
    #[schemars(extend("x-unit" = "(m/s²)/(N·s)"))]
    pub k_i: f64,
    /// Desired contact force f_d of (8)–(10) (N).
    #[serde(default = "ControllerSpec::d_fd")]
    #[schemars(extend("x-unit" = "N"))]
    pub f_d: f64,
    /// Slide speed v_d of (10) as a fraction of the hit speed: v_d = max(v_d_ratio ‖ẋ(t_h)‖,
    /// v_min) (dimensionless, < 1).
    #[serde(default = "ControllerSpec::d_ratio")]
    pub v_d_ratio: f64,
    /// Floor v_min of the slide speed v_d (m/s).
    #[serde(default = "ControllerSpec::d_vmin")]
    #[schemars(extend("x-unit" = "m/s"))]
    pub v_min: f64,
    /// The velocity condition of the exit guard (33b).
    #[serde(default)]
    pub speed_test: SpeedTestChoice,
    /// When the contact detector (33a) re-arms after an exit.
    #[serde(default)]
    pub re_arm: ReArmChoice,
    /// Minimum free-mode time before re-arming with `re_arm = "dwell"` (s).
    #[serde(default = "ControllerSpec::d_dwell")]
    #[schemars(extend("x-unit" = "s"))]
    pub dwell_time: f64,
    /// What the contact law (10) does when the force is lost.
    #[serde(default)]
    pub contact_recovery: RecoveryChoice,
    /// Robust recovery: re-approach speed along η while the force is lost (m/s).
    #[serde(default = "ControllerSpec::d_approach")]
    #[schemars(extend("x-unit" = "m/s"))]
    pub approach_speed: f64,
    /// Robust recovery: time without force before the exit `contact_lost` (s).
    #[serde(default = "ControllerSpec::d_lost")]
    #[schemars(extend("x-unit" = "s"))]
    pub lost_timeout: f64,
    /// Robust recovery: upper bound of the integral action K_I∫Δf of (10) (m/s²).
    #[serde(default = "ControllerSpec::d_integral_limit")]
    #[schemars(extend("x-unit" = "m/s²"))]
    pub integral_limit: f64,
    /// Robust recovery: lower bound of K_I∫Δf as a fraction of K_F f_d (dimensionless, in
    /// [0, 1)).
    #[serde(default = "ControllerSpec::d_floor")]
    pub windup_floor: f64,
    /// Normal-acceleration feed-forward of the contact law on curved surfaces.
    #[serde(default)]
    pub curvature: CurvatureChoice,
    /// Regression window of the normal's rotation rate (s); at most 512 control periods are
    /// used (51 ms at 10 kHz).
    #[serde(default = "ControllerSpec::d_curvature_window")]
    #[schemars(extend("x-unit" = "s"))]
    pub curvature_window: f64,
    /// Bound on the curvature feed-forward (m/s²).
    #[serde(default = "ControllerSpec::d_curvature_max_accel")]
    #[schemars(extend("x-unit" = "m/s²"))]
    pub curvature_max_accel: f64,
    /// How the slide speed v_d of (10) follows the surface felt (paper-notes §2.11f):
    /// `adaptive` slows while ‖f‖ < f_d and to √(a_max ρ̂) on a surface of sensed radius ρ̂;
    /// `constant` is the paper's constant v_d.
    #[serde(default)]
    pub slide_speed: SlideSpeedChoice,
    /// Adaptive slide speed: the normal acceleration a_max that the slide may demand,
    /// v_d²/ρ̂ ≤ a_max (m/s²).
    #[serde(default = "ControllerSpec::d_slide_accel")]
    #[schemars(extend("x-unit" = "m/s²"))]
    pub slide_max_normal_accel: f64,
    /// Adaptive slide speed: regression window of the normal's rotation rate when
    /// `curvature = "none"` (s; the feed-forward's `curvature_window` otherwise).
    #[serde(default = "ControllerSpec::d_slide_window")]
    #[schemars(extend("x-unit" = "s"))]
    pub slide_window: f64,
    /// Adaptive slide speed: the largest rate at which v_d may grow again after slowing
    /// (m/s²; it slows without limit).
    #[serde(default = "ControllerSpec::d_slide_accel_t")]
    #[schemars(extend("x-unit" = "m/s²"))]
    pub slide_accel: f64,
    /// Adaptive slide speed: floor of the episode's nominal slide speed, v̄_d =
    /// max(v_d_ratio ‖ẋ(t_h)‖, v_min, slide_nominal_min), and of the simplified speed test's
    /// reference with it (m/s; paper-notes §2.11f).
    #[serde(default = "ControllerSpec::d_slide_nominal_min")]
    #[schemars(extend("x-unit" = "m/s"))]
    pub slide_nominal_min: f64,
    /// What the contact law does while the force is lost (paper-notes §2.11f):
    /// `last_contact` returns to the last point where the force was sensed; `none` keeps the
    /// robust recovery's re-approach along the held η.
    #[serde(default)]
    pub reacquire: ReacquireChoice,
    /// Re-acquisition: gain of the return to the last contact point (1/s).
    #[serde(default = "ControllerSpec::d_reacquire_gain")]
    #[schemars(extend("x-unit" = "1/s"))]
    pub reacquire_gain: f64,
    /// Re-acquisition: how far beyond the last contact point, along η, the return aims (m).
    #[serde(default = "ControllerSpec::d_reacquire_depth")]
    #[schemars(extend("x-unit" = "m"))]
    pub reacquire_depth: f64,
    /// Cycle detection across episodes (paper-notes §2.11g): `flip` slides the other way at a
    /// return to a remembered hit point with no decrease of φ and ends the run `cycling` at a
    /// second; `none` has no memory across episodes.
    #[serde(default)]
    pub cycles: CycleChoice,
    /// Cycle detection: distance under which two hit points are one point (m).
    #[serde(default = "ControllerSpec::d_cycle_tol")]
    #[schemars(extend("x-unit" = "m"))]
    pub cycle_tol: f64,
    /// Cycle detection: a contact episode within `cycle_tol` of one point for this long is
    /// stalled — it backs out along its own path and slides on away from the stall point
    /// once, a second stall ends the run `cycling` (s).
    #[serde(default = "ControllerSpec::d_cycle_stall")]
    #[schemars(extend("x-unit" = "s"))]
    pub cycle_stall_time: f64,
    /// Cycle detection: how long a sensed normal is remembered across a concave turn by the
    /// exit guard's direction term, so that (33b) does not fire at a concave corner while −∇φ
    /// points into the surface just turned off (s; 0 = the literal −∇φᵀη; paper-notes §2.11g).
    #[serde(default = "ControllerSpec::d_cycle_corner_memory")]
    #[schemars(extend("x-unit" = "s"))]
    pub cycle_corner_memory: f64,
    /// Relative tolerance under which the two slide directions ±τ of (10) tie (dimensionless,
    /// paper-notes §2.18).
    #[serde(default = "ControllerSpec::d_tie")]
    pub tie_tol: f64,
    /// Slide sign on a tie: +1 (τ counter-clockwise of η) or −1.
    #[serde(default = "ControllerSpec::d_slide_sign")]
    pub default_slide_sign: f64,
    /// In space only: how the slide plane is kept (paper-notes §2.20); `"hit"` by default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "SlidePlaneChoice", extend("x-default-text" = "\"hit\""))]
    pub slide_plane: Option<SlidePlaneChoice>,
    /// In space only, under `slide_plane = "hit"`: the slide planes explored about the hit
    /// normal (at the angles π·(0, ½, ¼, ¾, ⅛, …)) before a run may end `no_exit_found` (≥ 1;
    /// default 16).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "u32", extend("x-default-text" = "16"))]
    pub slide_planes: Option<u32>,
    /// Obstacle stiffness K the controller assumes in (3), (23) (N/m); defaults to
    /// `world.stiffness` (an exact model).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(
        with = "f64",
        extend("x-unit" = "N/m", "x-default-text" = "= world.stiffness")
    )]
    pub model_stiffness: Option<f64>,
    /// Which controller drives the robot: the paper's `hybrid`, or a baseline (`bug2`,
    /// `potential_field`; point-mass robots only).
    #[serde(default)]
    pub kind: ControllerKindChoice,
    /// Bug2: contact is left only within this distance of the m-line (m).
    #[serde(default = "ControllerSpec::d_bug2_band")]
    #[schemars(extend("x-unit" = "m"))]
    pub bug2_band: f64,
    /// Potential field: repulsion gain η of ½η(1/ρ − 1/ρ₀)² (m⁴/s²).
    #[serde(default = "ControllerSpec::d_pf_gain")]
    #[schemars(extend("x-unit" = "m⁴/s²"))]
    pub pf_gain: f64,
    /// Potential field: influence distance ρ₀ of each known shape (m).
    #[serde(default = "ControllerSpec::d_pf_influence")]
    #[schemars(extend("x-unit" = "m"))]
    pub pf_influence: f64,
}

/// The defaults of `[controller]` are the controller's own ([`SupervisorConfig::default`]).
impl ControllerSpec {
    fn dflt() -> SupervisorConfig {
        SupervisorConfig::default()
    }
    fn d_kd_free() -> f64 {
        Self::dflt().k_d_free
    }
    fn d_kd_contact() -> f64 {
        Self::dflt().k_d_contact
    }
    fn d_kf() -> f64 {
        Self::dflt().k_f
    }
    fn d_ki() -> f64 {
        Self::dflt().k_i
    }
    fn d_fd() -> f64 {
        Self::dflt().f_d
    }
    fn d_ratio() -> f64 {
        Self::dflt().v_d_ratio
    }
    fn d_vmin() -> f64 {
        Self::dflt().v_min
    }
    fn d_dwell() -> f64 {
        DEFAULT_DWELL_TIME
    }
    fn robust() -> (f64, f64, f64, f64) {
        match Self::dflt().contact_recovery {
            ContactRecovery::Robust {
                approach_speed,
                lost_timeout,
                integral_limit,
                windup_floor,
            } => (approach_speed, lost_timeout, integral_limit, windup_floor),
            ContactRecovery::None => unreachable!("the default recovery is robust"),
        }
    }
    fn d_approach() -> f64 {
        Self::robust().0
    }
    fn d_lost() -> f64 {
        Self::robust().1
    }
    fn d_integral_limit() -> f64 {
        Self::robust().2
    }
    fn d_floor() -> f64 {
        Self::robust().3
    }
    fn measured() -> (f64, f64) {
        match Self::dflt().curvature {
            CurvatureCompensation::Measured { window, max_accel } => (window, max_accel),
            CurvatureCompensation::None => unreachable!("the default feed-forward is measured"),
        }
    }
    fn d_curvature_window() -> f64 {
        Self::measured().0
    }
    fn d_curvature_max_accel() -> f64 {
        Self::measured().1
    }
    fn d_slide_accel() -> f64 {
        match Self::dflt().slide_speed {
            SlideSpeed::Adaptive {
                max_normal_accel, ..
            } => max_normal_accel,
            SlideSpeed::Constant => unreachable!("the default slide speed is adaptive"),
        }
    }
    fn d_slide_window() -> f64 {
        match Self::dflt().slide_speed {
            SlideSpeed::Adaptive { window, .. } => window,
            SlideSpeed::Constant => unreachable!("the default slide speed is adaptive"),
        }
    }
    fn d_slide_accel_t() -> f64 {
        match Self::dflt().slide_speed {
            SlideSpeed::Adaptive { max_accel, .. } => max_accel,
            SlideSpeed::Constant => unreachable!("the default slide speed is adaptive"),
        }
    }
    fn d_slide_nominal_min() -> f64 {
        match Self::dflt().slide_speed {
            SlideSpeed::Adaptive { min_nominal, .. } => min_nominal,
            SlideSpeed::Constant => unreachable!("the default slide speed is adaptive"),
        }
    }
    fn reacq() -> (f64, f64) {
        match Self::dflt().reacquire {
            Reacquire::LastContact { gain, depth } => (gain, depth),
            Reacquire::None => unreachable!("the default re-acquisition is last_contact"),
        }
    }
    fn d_reacquire_gain() -> f64 {
        Self::reacq().0
    }
    fn d_reacquire_depth() -> f64 {
        Self::reacq().1
    }
    fn d_cycle_tol() -> f64 {
        match Self::dflt().cycles {
            CycleBreak::FlipOnce { tol, .. } => tol,
            CycleBreak::None => unreachable!("the default cycle detection is flip"),
        }
    }
    fn d_cycle_stall() -> f64 {
        match Self::dflt().cycles {
            CycleBreak::FlipOnce { stall_time, .. } => stall_time,
            CycleBreak::None => unreachable!("the default cycle detection is flip"),
        }
    }
    fn d_cycle_corner_memory() -> f64 {
        match Self::dflt().cycles {
            CycleBreak::FlipOnce { corner_memory, .. } => corner_memory,
            CycleBreak::None => unreachable!("the default cycle detection is flip"),
        }
    }
    fn d_tie() -> f64 {
        Self::dflt().tie_tol
    }
    fn d_slide_sign() -> f64 {
        Self::dflt().default_slide_sign
    }
    fn d_bug2_band() -> f64 {
        2e-3
    }
    fn d_pf_gain() -> f64 {
        1e-4
    }
    fn d_pf_influence() -> f64 {
        0.05
    }
}

impl Default for ControllerSpec {
    fn default() -> Self {
        toml::from_str("").expect("every controller key has a default")
    }
}
