//! The scenario file's serde image: [`Spec`] and its sections, every optional key with its
//! default; the obstacle shapes as data ([`ObstacleSpec`], [`KnownSpec`]) are
//! [`super::obstacles`]'s.
//!
//! A scenario is a TOML file (keys snake_case, grouped `[robot]`, `[world]`, `[field]`,
//! `[controller]`, `[sensor]`, `[sim]`).
//!
//! What it is not: it validates nothing beyond types and key names; [`super::compile`] checks
//! values and builds the [`super::Model`].

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use forcenav_control::supervisor::SupervisorConfig;

pub use super::arm_spec::ArmSpec;
pub use super::choices::ControllerKindChoice;
pub use super::choices::{
    AntiWindupChoice, CurvatureChoice, CycleChoice, FieldChoice, NullSpaceChoice, ReArmChoice,
    ReacquireChoice, RecoveryChoice, RobotKind, SlidePlaneChoice, SlideSpeedChoice,
    SpeedTestChoice,
};
pub use super::controller_spec::ControllerSpec;
use super::diagnostics::{
    field_span, refine_missing_span, refine_parse_span, with_suggestion, ScenarioError,
};
pub use super::obstacles::{KnownSpec, ObstacleSpec};
use super::preset::Preset;

fn d_zero() -> f64 {
    0.0
}
fn d_one() -> f64 {
    1.0
}
fn d_true() -> bool {
    true
}

/// The parse error of one element of an array of tables (`world.obstacles`, a group's
/// `members`, `field.known`) as its own type, for [`refine_missing_span`]; `None` when it
/// parses or `array` is none of these.
fn element_error(array: &str, element: &toml::Spanned<toml::de::DeValue<'_>>) -> Option<String> {
    use serde::de::IntoDeserializer;
    let de = element.clone().into_deserializer();
    let message = |e: toml::de::Error| e.message().to_string();
    match array {
        "world.obstacles" | "world.obstacles.members" => {
            ObstacleSpec::deserialize(de).err().map(message)
        }
        "field.known" => KnownSpec::deserialize(de).err().map(message),
        _ => None,
    }
}

/// A forcenav scenario file: the robot, the true world, the robot's known map (the navigation
/// function), the controller's gains, the force sensor and the simulation settings
/// (reference: docs/scenario-format.md).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(title = "forcenav scenario")]
pub struct Spec {
    /// Scenario name: the default output directory is `runs/<name>`.
    pub name: String,
    /// One line saying what the scenario shows.
    #[serde(default)]
    pub description: String,
    /// Start position [x, y] (m), or [x, y, z] for a 3-D world (three components here and in
    /// `goal` make the scenario 3-D); the robot starts at rest (for an arm: where its tip
    /// starts).
    #[schemars(extend("x-unit" = "m"), length(min = 2, max = 3))]
    pub start: Vec<f64>,
    /// Goal x_D [x, y] (m), or [x, y, z] in a 3-D world: the minimum of the navigation function
    /// φ, eq. (4).
    #[schemars(extend("x-unit" = "m"), length(min = 2, max = 3))]
    pub goal: Vec<f64>,
    /// The robot: point mass (Sec. 3.2) or planar arm (Sec. 3.4).
    #[serde(default)]
    pub robot: RobotSpec,
    /// The true world: contact model (7), workspace and obstacles (only the simulator sees
    /// it).
    pub world: WorldSpec,
    /// The navigation function φ, eq. (4), over the robot's known map.
    #[serde(default)]
    pub field: FieldSpec,
    /// Gains of the free law (6) and the contact law (10), and the supervisor's options.
    #[serde(default)]
    pub controller: ControllerSpec,
    /// The force sensor the controller reads.
    #[serde(default)]
    pub sensor: SensorSpec,
    /// Sampling, integration and termination.
    #[serde(default)]
    pub sim: SimSpec,
}

/// `[robot]`: the robot; a point-mass mobile robot (Sec. 3.2) unless `kind = "arm"`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// Robot kind.
    #[serde(default)]
    pub kind: RobotKind,
    /// True mass M of the point robot (kg), eq. (1).
    #[serde(default = "d_one")]
    #[schemars(extend("x-unit" = "kg"))]
    pub mass: f64,
    /// Mass the controller's model (3) assumes (kg); defaults to `mass` (an exact model).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64", extend("x-unit" = "kg", "x-default-text" = "= robot.mass"))]
    pub model_mass: Option<f64>,
    /// The manipulator, for `kind = "arm"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "ArmSpec", extend("x-default-text" = "none; required by kind = \"arm\""))]
    pub arm: Option<ArmSpec>,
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

/// `[world]`: the true world, which only the simulator sees: the compliant contact model
/// (7), the workspace and the obstacles.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WorldSpec {
    /// Obstacle stiffness K of the contact model f = K δ, eq. (7) (N/m).
    #[serde(default = "WorldSpec::d_stiffness")]
    #[schemars(extend("x-unit" = "N/m"))]
    pub stiffness: f64,
    /// Hunt–Crossley damping coefficient c: f_n = K δ (1 + c δ̇) (s/m); 0: the paper's
    /// purely elastic (7).
    #[serde(default = "d_zero")]
    #[schemars(extend("x-unit" = "s/m"))]
    pub damping: f64,
    /// Coulomb friction coefficient μ (dimensionless, regularised); 0: frictionless, as the
    /// paper assumes (forces normal to the surface).
    #[serde(default = "d_zero")]
    pub friction: f64,
    /// The workspace disk.
    #[serde(default)]
    pub workspace: WorkspaceSpec,
    /// The obstacles, each a compact set with a smooth boundary (`[[world.obstacles]]`).
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
}

impl WorldSpec {
    fn d_stiffness() -> f64 {
        1e4
    }
}

/// `[world.workspace]`: the workspace, a disk of radius R centred at the origin.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WorkspaceSpec {
    /// Radius R (m): a run that goes beyond it ends `left_workspace`; with
    /// `field.boundary = true` it is also the boundary term β_c0 of (5).
    #[serde(default = "d_one")]
    #[schemars(extend("x-unit" = "m"))]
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

/// κ as written in a scenario: a number or `"auto"`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(untagged)]
pub enum KappaSpec {
    /// A fixed κ (> 0).
    Value(f64),
    /// `"auto"`: tuned when the scenario is compiled.
    Word(#[schemars(extend("enum" = ["auto"]))] String),
}

/// `[field]`: the navigation function φ, eq. (4), over the robot's known map.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FieldSpec {
    /// Formula of φ (γ = ‖x − x_D‖²).
    #[serde(default)]
    pub kind: FieldChoice,
    /// Scale c multiplying φ (dimensionless; φ is then in m² for the quadratic field).
    #[serde(default = "d_one")]
    pub scale: f64,
    /// Tuning constant κ of (4) (dimensionless, > 0): a number, or `"auto"` to tune it at
    /// compile time so that a free-space scan of the known map finds no minimum but the goal
    /// (written to summary.json). Unused by the quadratic field.
    #[serde(default = "FieldSpec::d_kappa")]
    pub kappa: KappaSpec,
    /// Whether the workspace boundary enters β as the factor β_c0 of (5) (the printed term
    /// corrected, paper-notes §1.1).
    #[serde(default)]
    pub boundary: bool,
    /// Influence distance d of the boundary term β_c0 (m).
    #[serde(default = "FieldSpec::d_boundary_d")]
    #[schemars(extend("x-unit" = "m"))]
    pub boundary_d: f64,
    /// The known obstacles, factors β_co of (5) (`[[field.known]]`).
    #[serde(default)]
    pub known: Vec<KnownSpec>,
    /// Experiment (Sec. 3.1, "obstacle points can be included on the fly"): after each contact
    /// episode, add its touched points (thinned to `learn_spacing`) to the field as points felt
    /// within `learn_d`, and re-tune κ. Off by default: the guard's φ(x_e) < φ(x_h) of (33b)
    /// then compares different fields. Mobile robot with `koditschek_rimon` or `paper_eq4`
    /// only.
    #[serde(default)]
    pub learn_touched: bool,
    /// Thinning distance of learned points (m).
    #[serde(default = "FieldSpec::d_learn_spacing")]
    #[schemars(extend("x-unit" = "m"))]
    pub learn_spacing: f64,
    /// Influence distance d of learned points (m).
    #[serde(default = "FieldSpec::d_learn_d")]
    #[schemars(extend("x-unit" = "m"))]
    pub learn_d: f64,
    /// Free-motion speed limit v_max (m/s); 0 = none (the field as its formula gives it).
    /// φ is reshaped to φ̃ = h(φ), h monotone, so that ‖∇φ̃‖ ≤ K_D,free·v_max and the free
    /// law (6) approaches at most at v_max (exactly for the quadratic field; see paper-notes
    /// §2.19 for the others); the guards (33), V_nc and the monitor read φ̃. The default
    /// 0.05 m/s keeps the impact peak that `forcenav check` predicts for fig05's gains on
    /// K = 1e4 N/m at normal incidence (9.8 N) below its 10 N limit.
    #[serde(default = "FieldSpec::d_v_max")]
    #[schemars(extend("x-unit" = "m/s"))]
    pub v_max: f64,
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
    fn d_v_max() -> f64 {
        0.05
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
            v_max: Self::d_v_max(),
        }
    }
}

/// `[sensor]`: the force sensor at the robot (or the arm's tip) that the controller reads.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SensorSpec {
    /// Standard deviation σ of the Gaussian noise on each force component (N), Sec. 5.3.
    #[serde(default = "d_zero")]
    #[schemars(extend("x-unit" = "N"))]
    pub noise_sigma: f64,
    /// Contact-detection threshold f_on of the guard G_nc (33a) (N); 0 is the literal G_nc.
    /// Exclusive with `dead_zone_k`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(
        with = "f64",
        extend(
            "x-unit" = "N",
            "x-default-text" = "dead_zone_k × noise_sigma, else 0"
        )
    )]
    pub f_on: Option<f64>,
    /// Consecutive samples above f_on that detect a contact (1 = the literal G_nc).
    #[serde(default = "SensorSpec::d_detect")]
    pub detect_samples: u32,
    /// Dead-zone of Sec. 5.3.2: f_on = k σ (k = 3 in the paper; dimensionless). Exclusive
    /// with `f_on`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64", extend("x-default-text" = "none (f_on applies)"))]
    pub dead_zone_k: Option<f64>,
    /// Constant bias [bx, by] added to the measured force (N); [bx, by, bz] in a 3-D world.
    #[serde(default = "SensorSpec::d_bias")]
    #[schemars(extend("x-unit" = "N"), length(min = 2, max = 3))]
    pub bias: Vec<f64>,
    /// Random-walk drift density of the bias (N/√s); 0 = none.
    #[serde(default = "d_zero")]
    #[schemars(extend("x-unit" = "N/√s"))]
    pub drift_sigma: f64,
    /// First-order low-pass filter cut-off (Hz); 0 = none.
    #[serde(default = "d_zero")]
    #[schemars(extend("x-unit" = "Hz"))]
    pub lowpass_hz: f64,
    /// Saturation of each component (N); 0 = none.
    #[serde(default = "d_zero")]
    #[schemars(extend("x-unit" = "N"))]
    pub saturation: f64,
    /// Quantization step of each component (N); 0 = none.
    #[serde(default = "d_zero")]
    #[schemars(extend("x-unit" = "N"))]
    pub quantization: f64,
}

impl SensorSpec {
    fn d_detect() -> u32 {
        SupervisorConfig::default().detect_samples
    }
    fn d_bias() -> Vec<f64> {
        vec![0.0, 0.0]
    }
}

impl Default for SensorSpec {
    fn default() -> Self {
        toml::from_str("").expect("every sensor key has a default")
    }
}

/// `[sim]`: sampling, integration and termination.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SimSpec {
    /// Control and sensing rate 1/T (Hz): the controller runs sampled, with the command held
    /// between samples.
    #[serde(default = "SimSpec::d_rate")]
    #[schemars(extend("x-unit" = "Hz"))]
    pub control_rate: f64,
    /// RK4 plant substeps per control period (1 … 100000).
    #[serde(default = "SimSpec::d_substeps")]
    pub plant_substeps: u32,
    /// Alternatively, the plant rate (Hz): must be a whole multiple of `control_rate`, and then
    /// sets `plant_substeps = plant_rate / control_rate`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(
        with = "f64",
        extend("x-unit" = "Hz", "x-default-text" = "none (plant_substeps applies)")
    )]
    pub plant_rate: Option<f64>,
    /// Simulated time limit (s): a run still going then ends `horizon`.
    #[serde(default = "SimSpec::d_horizon")]
    #[schemars(extend("x-unit" = "s"))]
    pub horizon: f64,
    /// Seed of the sensor-noise stream (same seed, same run, bit for bit).
    #[serde(default = "SimSpec::d_seed")]
    pub seed: u64,
    /// Stop the run when it has converged.
    #[serde(default = "d_true")]
    pub stop_at_convergence: bool,
    /// Mode switches per second, sustained over `zeno_window`, that end the run as `zeno`
    /// (1/s); 0 turns the check off.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(
        with = "f64",
        extend("x-unit" = "1/s", "x-default-text" = "control_rate / 2")
    )]
    pub zeno_rate: Option<f64>,
    /// Window of the Zeno check (s).
    #[serde(default = "d_one")]
    #[schemars(extend("x-unit" = "s"))]
    pub zeno_window: f64,
    /// Convergence: ‖x − x_D‖ below this, in free mode (m).
    #[serde(default = "SimSpec::d_tol")]
    #[schemars(extend("x-unit" = "m"))]
    pub converge_tol: f64,
    /// Convergence: ‖ẋ‖ below this (m/s).
    #[serde(default = "SimSpec::d_tol")]
    #[schemars(extend("x-unit" = "m/s"))]
    pub converge_speed: f64,
    /// A speed no motion of this world can reach (m/s): exceeding it ends the run `diverged`
    /// (a numerical blow-up that stays finite, e.g. a plant step too coarse for the stiffness).
    #[serde(default = "SimSpec::d_max_speed")]
    #[schemars(extend("x-unit" = "m/s"))]
    pub max_speed: f64,
    /// Loop-closure distance of the `unreachable` test (m); 0 turns it off.
    #[serde(default = "SimSpec::d_loop")]
    #[schemars(extend("x-unit" = "m"))]
    pub loop_tol: f64,
    /// Stall test (s): a run whose speed stays below `stall_speed` for this long with φ never
    /// 1 % below its value at the start of that time, away from the goal, ends `stalled` (an
    /// arm stretched to the edge of its reach: `unreachable`); 0 turns it off.
    #[serde(default = "SimSpec::d_stall_time")]
    #[schemars(extend("x-unit" = "s"))]
    pub stall_time: f64,
    /// Speed below which the stall test counts a sample as at rest (m/s).
    #[serde(default = "SimSpec::d_stall_speed")]
    #[schemars(extend("x-unit" = "m/s"))]
    pub stall_speed: f64,
    /// Refuse scenarios needing more control steps than this (horizon × control_rate).
    #[serde(default = "SimSpec::d_max_steps")]
    pub max_steps: u64,
    /// Refuse scenarios needing more plant (RK4) steps than this in all: 1e10 is about an
    /// hour of the point robot on one core (the plant step's cost: BENCHMARKS.md, the point-mass plant substep rows).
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
    fn d_stall_time() -> f64 {
        10.0
    }
    fn d_stall_speed() -> f64 {
        1e-3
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
        let spec: Spec = toml::from_str(src).map_err(|e| ScenarioError::Parse {
            message: with_suggestion(e.message()),
            span: e.span().map(|s| {
                let s = refine_parse_span(src, e.message(), s);
                refine_missing_span(src, e.message(), s, &element_error)
            }),
        })?;
        if spec.controller.preset == Preset::Default {
            return Ok(spec);
        }
        // The file parsed as it is written: fill the preset's keys it leaves unset and parse
        // the filled table (its values are the preset's, checked by the preset's tests).
        let mut table: toml::Table = toml::from_str(src).expect("the file parsed above");
        let span = field_span(src, "controller.preset");
        let filled = super::preset::fill(&mut table).map_err(|message| ScenarioError::Parse {
            message,
            span: span.clone(),
        })?;
        if !filled {
            return Ok(spec);
        }
        toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| ScenarioError::Parse {
                message: format!("preset `{}`: {}", spec.controller.preset, e.message()),
                span,
            })
    }

    /// The JSON Schema (draft 7) of a scenario file, generated from these types: each key's
    /// type, `default` and `description` (its doc comment: meaning, unit, paper equation),
    /// with two extensions that validators ignore: `x-unit` (the SI unit) and
    /// `x-default-text` (a default that depends on other keys, or none). Editors with a TOML
    /// language server (Taplo, Even Better TOML) complete and check scenario files with it;
    /// `forcenav schema` prints it and docs/scenario-format.md is generated from it.
    pub fn json_schema() -> serde_json::Value {
        let schema = schemars::generate::SchemaSettings::draft07()
            .into_generator()
            .into_root_schema_for::<Spec>();
        serde_json::to_value(schema).expect("a schema is JSON")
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

    /// [`Spec::to_toml`] without the keys a preset governs that `written` (the source this
    /// spec was made from, overrides included) leaves unset
    /// ([`super::preset::strip_unwritten`]): a file derived from a scenario (a generated
    /// world) leaves to its preset what the scenario left to it.
    pub fn to_toml_leaving_presets(&self, written: &toml::Table) -> String {
        let mut table = toml::Table::try_from(self.resolved()).expect("a spec always serialises");
        super::preset::strip_unwritten(&mut table, written);
        super::toml_floats::shorten_floats(
            &toml::to_string(&table).expect("a table always serialises"),
        )
    }
}
