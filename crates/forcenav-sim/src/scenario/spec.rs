//! The scenario file's serde image: [`Spec`] and its sections, every optional key with its
//! default, and the obstacle shapes as data ([`ObstacleSpec`]).
//!
//! A scenario is a TOML file (keys snake_case, grouped `[robot]`, `[world]`, `[field]`,
//! `[controller]`, `[sensor]`, `[sim]`).
//!
//! What it is not: it validates nothing beyond types and key names; [`super::compile`] checks
//! values and builds the [`super::Model`].

use serde::{Deserialize, Serialize};

use forcenav_control::supervisor::{
    ContactRecovery, CurvatureCompensation, SupervisorConfig, DEFAULT_DWELL_TIME,
};

pub use super::choices::{
    CurvatureChoice, FieldChoice, NullSpaceChoice, ReArmChoice, RecoveryChoice, RobotKind,
    SpeedTestChoice,
};
use super::diagnostics::{refine_parse_span, with_suggestion, ScenarioError};
pub use super::obstacles::ObstacleSpec;

fn d_zero() -> f64 {
    0.0
}
fn d_one() -> f64 {
    1.0
}
fn d_true() -> bool {
    true
}

/// The whole scenario file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    /// Scenario name (used for the default output directory).
    pub name: String,
    /// One line saying what the scenario shows.
    #[serde(default)]
    pub description: String,
    /// Start position [x, y] (m); the robot starts at rest.
    pub start: [f64; 2],
    /// Goal x_D [x, y] (m).
    pub goal: [f64; 2],
    /// The robot.
    #[serde(default)]
    pub robot: RobotSpec,
    /// The true world (only the simulator sees it).
    pub world: WorldSpec,
    /// The navigation function (the robot's known map).
    #[serde(default)]
    pub field: FieldSpec,
    /// Gains and supervisor options.
    #[serde(default)]
    pub controller: ControllerSpec,
    /// The force sensor.
    #[serde(default)]
    pub sensor: SensorSpec,
    /// Sampling, integration and termination.
    #[serde(default)]
    pub sim: SimSpec,
}

/// `[robot]`: the point-mass mobile robot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// Robot kind; `"point_mass"` (the manipulator comes with its own kind).
    #[serde(default)]
    pub kind: RobotKind,
    /// True mass (kg).
    #[serde(default = "d_one")]
    pub mass: f64,
    /// Mass the controller's model (3) uses (kg); defaults to `mass`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model_mass: Option<f64>,
    /// The manipulator, for `kind = "arm"` (`[robot.arm]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub arm: Option<ArmSpec>,
}

/// `[robot.arm]`: a planar redundant manipulator (Sec. 3.4, 6.2).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmSpec {
    /// Built-in arm: `"paper-3r"` (links 0.4, 0.3, 0.1 m, 1 kg uniform rods).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub builtin: Option<String>,
    /// Or a URDF file (a planar revolute chain about z), relative to the working directory.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub urdf: Option<String>,
    /// Initial joint angles (rad); default for paper-3r: the canonical IK solution for the
    /// start (θ1 + θ2 + θ3 = 0, θ2 < 0); for any other arm: damped least-squares inverse
    /// kinematics of the start from zig-zag seeds (paper-notes §2.16a).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q0: Option<Vec<f64>>,
    /// Table 3 model error: the computed-torque model's lengths × this factor.
    #[serde(default = "d_one")]
    pub model_length_scale: f64,
    /// Table 3 model error: the computed-torque model's masses × this factor.
    #[serde(default = "d_one")]
    pub model_mass_scale: f64,
    /// Whether the controller's kinematics also use the scaled lengths (default: nominal).
    #[serde(default)]
    pub model_error_in_kinematics: bool,
    /// In-plane gravity [gx, gy] (m/s²), zero by default (horizontal plane).
    #[serde(default)]
    pub gravity: [f64; 2],
    /// K_vj of (16) (1/s).
    #[serde(default = "ArmSpec::d_kvj")]
    pub k_vj: f64,
    /// K_o of (14); 0 turns the null-space avoidance off.
    #[serde(default = "ArmSpec::d_ko")]
    pub k_o: f64,
    /// Control points every this many metres along each link (m).
    #[serde(default = "ArmSpec::d_cps")]
    pub control_point_spacing: f64,
    /// Thinning distance of the touched-point memory (m).
    #[serde(default = "ArmSpec::d_touch_spacing")]
    pub touch_spacing: f64,
    /// Capacity of the touched-point memory.
    #[serde(default = "ArmSpec::d_touch_capacity")]
    pub touch_capacity: usize,
    /// Influence distance d of touched points in β (m).
    #[serde(default = "ArmSpec::d_touch_d")]
    pub touch_d: f64,
    /// Link capsule radius for contact (m).
    #[serde(default = "ArmSpec::d_link_radius")]
    pub link_radius: f64,
    /// Sampling spacing along links for contact detection (m).
    #[serde(default = "ArmSpec::d_sample")]
    pub contact_sample_spacing: f64,
    /// Maximum damping λ of the damped pseudoinverse.
    #[serde(default = "ArmSpec::d_pinv")]
    pub pinv_lambda: f64,
    /// σ_min below which the pseudoinverse is damped.
    #[serde(default = "ArmSpec::d_pinv")]
    pub pinv_eps: f64,
    /// Anti-windup of ẋ_d (12): max ‖ẋ_d − ẋ‖ (m/s); `inf` is the literal integrator.
    #[serde(default = "ArmSpec::d_xd_limit")]
    pub xd_error_limit: f64,
    /// `"log"` (default: K_o ∂ln β/∂θ) or `"product"` (the literal K_o ∂β/∂θ of (14)).
    #[serde(default)]
    pub null_space: NullSpaceChoice,
}

impl ArmSpec {
    fn d_kvj() -> f64 {
        100.0
    }
    fn d_ko() -> f64 {
        0.02
    }
    fn d_cps() -> f64 {
        0.025
    }
    fn d_touch_spacing() -> f64 {
        0.005
    }
    fn d_touch_capacity() -> usize {
        4096
    }
    fn d_touch_d() -> f64 {
        0.05
    }
    fn d_link_radius() -> f64 {
        0.01
    }
    fn d_sample() -> f64 {
        0.002
    }
    fn d_pinv() -> f64 {
        0.05
    }
    fn d_xd_limit() -> f64 {
        0.02
    }
}

impl RobotSpec {}

impl Default for RobotSpec {
    fn default() -> Self {
        RobotSpec {
            kind: Default::default(),
            mass: 1.0,
            model_mass: None,
            arm: None,
        }
    }
}

/// `[world]`: contact model, workspace and obstacles.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldSpec {
    /// Obstacle stiffness K (N/m), eq. (7).
    #[serde(default = "WorldSpec::d_stiffness")]
    pub stiffness: f64,
    /// Hunt–Crossley damping coefficient c (s/m): f_n = K δ (1 + c δ̇), 0 by default.
    #[serde(default = "d_zero")]
    pub damping: f64,
    /// Coulomb friction coefficient μ (regularised), 0 by default (frictionless, as the paper).
    #[serde(default = "d_zero")]
    pub friction: f64,
    /// The workspace disk.
    #[serde(default)]
    pub workspace: WorkspaceSpec,
    /// The obstacles (each one compact, smooth).
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
}

impl WorldSpec {
    fn d_stiffness() -> f64 {
        1e4
    }
}

/// `[world.workspace]`: the disk of radius R centred at the origin.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorkspaceSpec {
    /// Radius R (m): a run that goes beyond it ends `left_workspace`.
    #[serde(default = "d_one")]
    pub radius: f64,
}

impl Default for WorkspaceSpec {
    fn default() -> Self {
        WorkspaceSpec { radius: 1.0 }
    }
}

/// Most plant (RK4) steps per control period a scenario may ask for: 1e5 resolves a contact
/// period of 2 µs at 1 kHz control, far beyond any stiffness in use.
pub const MAX_SUBSTEPS: u32 = 100_000;

/// One obstacle of the robot's *known* map (used by `koditschek_rimon` and `paper_eq4`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum KnownSpec {
    /// A point felt within distance d (the paper's β_co).
    Point {
        /// Position (m).
        center: [f64; 2],
        /// Influence distance d (m).
        d: f64,
    },
    /// A disk (β = 0 on its circle).
    Disk {
        /// Centre (m).
        center: [f64; 2],
        /// Radius (m).
        radius: f64,
        /// Influence parameter d (m).
        d: f64,
    },
}

/// κ as written in a scenario: a number or `"auto"`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum KappaSpec {
    /// A fixed κ.
    Value(f64),
    /// `"auto"`.
    Word(String),
}

/// `[field]`: the navigation function.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FieldSpec {
    /// `"quadratic"` (default), `"koditschek_rimon"` or `"paper_eq4"`.
    #[serde(default)]
    pub kind: FieldChoice,
    /// Scale c of φ.
    #[serde(default = "d_one")]
    pub scale: f64,
    /// κ of (4): a number, or `"auto"` to tune it at compile time so that a free-space scan of
    /// the known map finds no minimum but the goal (written to summary.json).
    #[serde(default = "FieldSpec::d_kappa")]
    pub kappa: KappaSpec,
    /// Whether the workspace boundary enters β (β_c0, corrected).
    #[serde(default)]
    pub boundary: bool,
    /// d of the boundary term (m).
    #[serde(default = "FieldSpec::d_boundary_d")]
    pub boundary_d: f64,
    /// Known obstacles.
    #[serde(default)]
    pub known: Vec<KnownSpec>,
    /// Experiment (Sec. 3.1, "obstacle points can be included on the fly"): after each contact
    /// episode, add its touched points (thinned to `learn_spacing`) to the field as points felt
    /// within `learn_d`, and re-tune κ. Off by default: the guard's φ(x_e) < φ(x_h) then
    /// compares different fields. Mobile robot with `koditschek_rimon` or `paper_eq4` only.
    #[serde(default)]
    pub learn_touched: bool,
    /// Thinning of learned points (m).
    #[serde(default = "FieldSpec::d_learn_spacing")]
    pub learn_spacing: f64,
    /// Influence distance d of learned points (m).
    #[serde(default = "FieldSpec::d_learn_d")]
    pub learn_d: f64,
}

impl FieldSpec {
    fn d_kappa() -> KappaSpec {
        KappaSpec::Value(2.0)
    }
    fn d_boundary_d() -> f64 {
        0.2
    }
    fn d_learn_spacing() -> f64 {
        0.01
    }
    fn d_learn_d() -> f64 {
        0.03
    }
}

impl Default for FieldSpec {
    fn default() -> Self {
        FieldSpec {
            kind: Default::default(),
            scale: 1.0,
            kappa: Self::d_kappa(),
            boundary: false,
            boundary_d: Self::d_boundary_d(),
            known: Vec::new(),
            learn_touched: false,
            learn_spacing: Self::d_learn_spacing(),
            learn_d: Self::d_learn_d(),
        }
    }
}

/// `[controller]`: gains of (6) and (10) and the supervisor's options.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerSpec {
    /// K_D of the free law (6) (1/s).
    #[serde(default = "ControllerSpec::d_kd_free")]
    pub k_d_free: f64,
    /// K_D of the contact law (10) (1/s).
    #[serde(default = "ControllerSpec::d_kd_contact")]
    pub k_d_contact: f64,
    /// K_F of (10).
    #[serde(default = "ControllerSpec::d_kf")]
    pub k_f: f64,
    /// K_I of (10).
    #[serde(default = "ControllerSpec::d_ki")]
    pub k_i: f64,
    /// Desired contact force f_d (N).
    #[serde(default = "ControllerSpec::d_fd")]
    pub f_d: f64,
    /// v_d = max(v_d_ratio ‖ẋ(t_h)‖, v_min).
    #[serde(default = "ControllerSpec::d_ratio")]
    pub v_d_ratio: f64,
    /// Floor of v_d (m/s).
    #[serde(default = "ControllerSpec::d_vmin")]
    pub v_min: f64,
    /// `"simplified"` (default), `"strict"` or `"lyapunov"`.
    #[serde(default)]
    pub speed_test: SpeedTestChoice,
    /// `"after_release"` (default), `"immediate"` or `"dwell"`.
    #[serde(default)]
    pub re_arm: ReArmChoice,
    /// Minimum free-mode time before re-arming with `re_arm = "dwell"` (s).
    #[serde(default = "ControllerSpec::d_dwell")]
    pub dwell_time: f64,
    /// `"robust"` (default) or `"none"` (the literal law).
    #[serde(default)]
    pub contact_recovery: RecoveryChoice,
    /// Robust recovery: re-approach speed along η while the force is lost (m/s).
    #[serde(default = "ControllerSpec::d_approach")]
    pub approach_speed: f64,
    /// Robust recovery: time without force before the exit `contact_lost` (s).
    #[serde(default = "ControllerSpec::d_lost")]
    pub lost_timeout: f64,
    /// Robust recovery: upper bound of the integral action K_I∫Δf (m/s²).
    #[serde(default = "ControllerSpec::d_integral_limit")]
    pub integral_limit: f64,
    /// Robust recovery: lower bound of K_I∫Δf as a fraction of K_F f_d (in [0, 1)).
    #[serde(default = "ControllerSpec::d_floor")]
    pub windup_floor: f64,
    /// `"measured"` (default): feed-forward of the normal acceleration a curved surface
    /// needs, from the sensed normal's rotation rate; `"none"`: the literal law (10).
    #[serde(default)]
    pub curvature: CurvatureChoice,
    /// Regression window of the normal's rotation rate (s); at most 512 control periods are
    /// used (51 ms at 10 kHz).
    #[serde(default = "ControllerSpec::d_curvature_window")]
    pub curvature_window: f64,
    /// Bound on the curvature feed-forward (m/s²).
    #[serde(default = "ControllerSpec::d_curvature_max_accel")]
    pub curvature_max_accel: f64,
    /// Relative tolerance of the slide-direction tie.
    #[serde(default = "ControllerSpec::d_tie")]
    pub tie_tol: f64,
    /// Slide sign on a tie: +1 (counter-clockwise of η) or −1.
    #[serde(default = "ControllerSpec::d_slide_sign")]
    pub default_slide_sign: f64,
    /// Stiffness K the controller assumes (N/m); defaults to `world.stiffness`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model_stiffness: Option<f64>,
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
    fn d_tie() -> f64 {
        Self::dflt().tie_tol
    }
    fn d_slide_sign() -> f64 {
        Self::dflt().default_slide_sign
    }
}

impl Default for ControllerSpec {
    fn default() -> Self {
        toml::from_str("").expect("every controller key has a default")
    }
}

/// `[sensor]`: the force sensor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSpec {
    /// σ of the Gaussian noise on each force component (N).
    #[serde(default = "d_zero")]
    pub noise_sigma: f64,
    /// Contact-detection threshold f_on (N); 0 by default (the literal G_nc).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub f_on: Option<f64>,
    /// Consecutive samples above f_on that detect a contact (1 = the literal G_nc).
    #[serde(default = "SensorSpec::d_detect")]
    pub detect_samples: u32,
    /// Dead-zone of Sec. 5.3.2: f_on = k σ (k = 3 in the paper). Exclusive with `f_on`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dead_zone_k: Option<f64>,
    /// Constant bias [bx, by] (N).
    #[serde(default)]
    pub bias: [f64; 2],
    /// Random-walk drift density (N/√s); 0 = none.
    #[serde(default = "d_zero")]
    pub drift_sigma: f64,
    /// First-order low-pass cut-off (Hz); 0 = none.
    #[serde(default = "d_zero")]
    pub lowpass_hz: f64,
    /// Saturation per component (N); 0 = none.
    #[serde(default = "d_zero")]
    pub saturation: f64,
    /// Quantization step per component (N); 0 = none.
    #[serde(default = "d_zero")]
    pub quantization: f64,
}

impl SensorSpec {
    fn d_detect() -> u32 {
        SupervisorConfig::default().detect_samples
    }
}

impl Default for SensorSpec {
    fn default() -> Self {
        toml::from_str("").expect("every sensor key has a default")
    }
}

/// `[sim]`: sampling, integration, termination.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimSpec {
    /// Control and sensing rate (Hz).
    #[serde(default = "SimSpec::d_rate")]
    pub control_rate: f64,
    /// RK4 plant substeps per control period.
    #[serde(default = "SimSpec::d_substeps")]
    pub plant_substeps: u32,
    /// Alternatively, the plant rate (Hz): must be a whole multiple of `control_rate`, and then
    /// sets `plant_substeps = plant_rate / control_rate`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plant_rate: Option<f64>,
    /// Simulated time limit (s).
    #[serde(default = "SimSpec::d_horizon")]
    pub horizon: f64,
    /// Seed of the sensor-noise stream.
    #[serde(default = "SimSpec::d_seed")]
    pub seed: u64,
    /// Stop the run when it has converged.
    #[serde(default = "d_true")]
    pub stop_at_convergence: bool,
    /// Mode switches per second, sustained over `zeno_window`, that end the run as `zeno`;
    /// defaults to half the control rate; 0 turns the check off.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub zeno_rate: Option<f64>,
    /// Window of the Zeno check (s).
    #[serde(default = "d_one")]
    pub zeno_window: f64,
    /// Convergence: ‖x − x_D‖ below this (m), in free mode.
    #[serde(default = "SimSpec::d_tol")]
    pub converge_tol: f64,
    /// Convergence: ‖ẋ‖ below this (m/s).
    #[serde(default = "SimSpec::d_tol")]
    pub converge_speed: f64,
    /// A speed no motion of this world can reach (m/s): exceeding it ends the run `diverged`
    /// (a numerical blow-up that stays finite, e.g. a plant step too coarse for the stiffness).
    #[serde(default = "SimSpec::d_max_speed")]
    pub max_speed: f64,
    /// Loop-closure distance of the `unreachable` test (m); 0 turns it off.
    #[serde(default = "SimSpec::d_loop")]
    pub loop_tol: f64,
    /// Refuse scenarios needing more control steps than this.
    #[serde(default = "SimSpec::d_max_steps")]
    pub max_steps: u64,
    /// Refuse scenarios needing more plant (RK4) steps than this in all: 1e10 is about an
    /// hour of the point robot on one core (0.3 µs per plant step, BENCHMARKS.md).
    #[serde(default = "SimSpec::d_max_plant_steps")]
    pub max_plant_steps: f64,
}

impl SimSpec {
    fn d_rate() -> f64 {
        1000.0
    }
    pub(crate) fn d_substeps() -> u32 {
        10
    }
    fn d_horizon() -> f64 {
        100.0
    }
    fn d_seed() -> u64 {
        1
    }
    fn d_tol() -> f64 {
        1e-4
    }
    fn d_max_speed() -> f64 {
        100.0
    }
    fn d_loop() -> f64 {
        2e-3
    }
    fn d_max_steps() -> u64 {
        100_000_000
    }
    fn d_max_plant_steps() -> f64 {
        1e10
    }
}

impl Default for SimSpec {
    fn default() -> Self {
        toml::from_str("").expect("every sim key has a default")
    }
}

impl Spec {
    /// Parses a scenario from TOML text.
    pub fn from_toml(src: &str) -> Result<Spec, ScenarioError> {
        toml::from_str(src).map_err(|e| ScenarioError::Parse {
            message: with_suggestion(e.message()),
            span: e.span().map(|s| refine_parse_span(src, e.message(), s)),
        })
    }

    /// The spec with every default written out (`zeno_rate`, `f_on`, model parameters).
    pub fn resolved(&self) -> Spec {
        let mut s = self.clone();
        if s.robot.model_mass.is_none() {
            s.robot.model_mass = Some(s.robot.mass);
        }
        if s.controller.model_stiffness.is_none() {
            s.controller.model_stiffness = Some(s.world.stiffness);
        }
        if s.sensor.f_on.is_none() {
            s.sensor.f_on = Some(match s.sensor.dead_zone_k {
                Some(k) => k * s.sensor.noise_sigma,
                None => 0.0,
            });
        }
        if s.sim.zeno_rate.is_none() {
            s.sim.zeno_rate = Some(s.sim.control_rate / 2.0);
        }
        s
    }

    /// The resolved spec as TOML, each float in the shorter of its decimal and exponent
    /// forms that reads back to the same `f64` (the decimal form kept on a tie and when at
    /// most three characters longer: `10.0`, `1000.0` and `0.00001` stay, `10000000000.0`
    /// becomes `1e10`, `0.000000001` becomes `1e-9`).
    pub fn to_toml(&self) -> String {
        super::toml_floats::shorten_floats(
            &toml::to_string(&self.resolved()).expect("a spec always serialises"),
        )
    }
}
