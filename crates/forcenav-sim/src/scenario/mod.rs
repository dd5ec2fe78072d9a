//! Scenario files: serde spec → validated, immutable [`Model`].
//!
//! [`Spec`] is a scenario file's serde image, every optional key with its default;
//! [`Spec::compile`] validates it and builds the [`Model`] that the run loop steps. Errors name
//! the field by its dotted path (`world.stiffness`) so that a front end can point at the TOML
//! span ([`field_span`]). `--set key=value` overrides go through [`apply_overrides`] with the
//! same validation.
//!
//! | module | what |
//! |---|---|
//! | [`spec`] | the serde structs of the file, defaults, obstacle shapes as data |
//! | [`obstacles`] | obstacle shapes as data: validation, conversion into world shapes |
//! | [`choices`] | the choice fields (`robot.kind`, `controller.speed_test`, …) as enums |
//! | [`compile`] | validation and the [`Model`], one stage per element (robot, world, field, sensor, sim, controller) |
//! | [`arm_spec`] | `[robot.arm]` as data: the manipulator's keys and defaults |
//! | [`arm`] | `[robot.arm]`: the manipulator models, start configuration, arm controller configuration |
//! | [`keypath`] | key paths (`world.obstacles[1].radius`): parse, set, `--set` values |
//! | [`overrides`] | `--set key=value` |
//! | [`preset`] | `controller.preset`: named sets of defaults (`paper-robust`, …) |
//! | [`diagnostics`] | [`ScenarioError`], "did you mean", TOML span look-ups |
//! | `toml_floats` | shorter float literals in [`Spec::to_toml`]'s output (`1e-9`, `1e10`) |
//! | [`builtin`](mod@builtin) | the built-in scenarios embedded in the binary |
//!
//! What it is not: it runs nothing; the run loop is [`crate::run`](mod@crate::run).

pub mod arm;
pub mod arm_spec;
pub mod builtin;
pub mod choices;
pub mod compile;
pub mod config_keys;
pub mod controller_spec;
pub mod diagnostics;
pub mod keypath;
pub mod obstacles;
pub mod overrides;
pub mod preset;
pub mod source;
pub mod spec;
mod toml_floats;

pub use arm::ArmSetup;
pub use builtin::{builtin, BUILTIN, BUILTIN_3D};
pub use compile::{gain_warnings, CompiledController, Model};
pub use diagnostics::{field_span, key_at, refine_parse_span, with_suggestion, ScenarioError};
pub use overrides::apply_overrides;
pub use preset::Preset;
pub use spec::{
    AntiWindupChoice, ArmSpec, ControllerKindChoice, ControllerSpec, CurvatureChoice, FieldChoice,
    FieldSpec, KappaSpec, KnownSpec, NullSpaceChoice, ObstacleSpec, ReArmChoice, RecoveryChoice,
    RobotKind, RobotSpec, SensorSpec, SimSpec, Spec, SpeedTestChoice, WorkspaceSpec, WorldSpec,
    MAX_SUBSTEPS,
};
