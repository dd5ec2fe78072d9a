//! Scenario files: serde spec → validated, immutable [`Model`].
//!
//! A scenario is a TOML file (keys snake_case, grouped `[robot]`, `[world]`, `[field]`,
//! `[controller]`, `[sensor]`, `[sim]`). [`Spec`] is its serde image, every optional key with
//! its default; [`Spec::compile`] validates it and builds the [`Model`] that the simulator
//! steps. Errors name the field by its dotted path (`world.stiffness`) so that a front end can
//! point at the TOML span ([`field_span`]). `--set key=value` overrides go through
//! [`apply_overrides`] with the same validation.
//!
//! What it is not: it runs nothing; the simulator is [`crate::sim`].

use std::ops::Range;

use forcenav_control::field::{Boundary, Field, FieldKind, KnownObstacle};
use forcenav_control::math::{vec2, Vec2};
use forcenav_control::supervisor::{
    ContactRecovery, CurvatureCompensation, ReArm, SpeedTest, SupervisorConfig,
};
use serde::{Deserialize, Serialize};

use crate::shapes::{PointQuery, Shape};

/// Errors from reading, overriding or validating a scenario.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// TOML syntax, a wrong type, an unknown or missing key: from the TOML parser.
    #[error("{message}")]
    Parse {
        /// The parser's message.
        message: String,
        /// Byte span in the source, when known.
        span: Option<Range<usize>>,
    },
    /// A value that parses but is not acceptable.
    #[error("`{field}`: {message}")]
    Invalid {
        /// Dotted path of the offending key (e.g. `world.stiffness`).
        field: String,
        /// What was expected.
        message: String,
    },
    /// A `--set` argument that cannot be applied.
    #[error("--set {arg}: {message}")]
    Override {
        /// The argument as given.
        arg: String,
        /// What went wrong.
        message: String,
    },
    /// A name that is neither a built-in scenario nor a readable file.
    #[error("unknown scenario `{name}` (not a built-in name and no such file); `forcenav list` shows the built-ins")]
    Unknown {
        /// The name given.
        name: String,
    },
}

impl ScenarioError {
    fn invalid(field: &str, message: impl Into<String>) -> Self {
        ScenarioError::Invalid {
            field: field.to_string(),
            message: message.into(),
        }
    }
}

/// Levenshtein distance between two short strings.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            cur[j + 1] = (prev[j] + usize::from(ca != *cb))
                .min(prev[j + 1] + 1)
                .min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

/// Appends "did you mean `x`?" to serde's "unknown field `y`, expected one of `a`, `b`"
/// (and "unknown variant") messages when a known name is close.
pub fn with_suggestion(message: &str) -> String {
    let msg = message.trim().to_string();
    let Some(rest) = msg
        .strip_prefix("unknown field `")
        .or_else(|| msg.strip_prefix("unknown variant `"))
    else {
        return msg;
    };
    let Some((bad, expected)) = rest.split_once('`') else {
        return msg;
    };
    let best = expected
        .split('`')
        .skip(1)
        .step_by(2)
        .map(|c| (edit_distance(bad, c), c))
        .min();
    match best {
        Some((d, c)) if d <= 2.max(bad.len() / 3) => format!("{msg}; did you mean `{c}`?"),
        _ => msg,
    }
}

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
    #[serde(default = "RobotSpec::d_kind")]
    pub kind: String,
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
    #[serde(default = "ArmSpec::d_null")]
    pub null_space: String,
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
    fn d_null() -> String {
        "log".into()
    }
}

impl RobotSpec {
    fn d_kind() -> String {
        "point_mass".into()
    }
}

impl Default for RobotSpec {
    fn default() -> Self {
        RobotSpec {
            kind: Self::d_kind(),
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

/// Joint angles that put the tip of `arm` at `start`, for an arm without `q0`: damped least
/// squares from zig-zag seeds (alternating ±0.5 rad, then ±1 rad, then all 0.3 rad), the
/// first that reaches the start within 1e-10 m.
fn ik_start(arm: &forcenav_control::arm::ArmModel, start: Vec2) -> Result<Vec<f64>, ScenarioError> {
    let n = arm.n_links();
    let seeds = [
        (0..n)
            .map(|i| if i % 2 == 0 { 0.5 } else { -0.5 })
            .collect::<Vec<_>>(),
        (0..n)
            .map(|i| if i % 2 == 0 { 1.0 } else { -1.0 })
            .collect(),
        vec![0.3; n],
    ];
    let mut best = f64::INFINITY;
    for seed in &seeds {
        match forcenav_control::arm::tip_inverse_kinematics(arm, start, seed, 1e-10, 500) {
            Ok(q) => return Ok(q),
            Err(e) => best = best.min(e),
        }
    }
    Err(ScenarioError::invalid(
        "robot.arm.q0",
        format!(
            "no q0 given and the tip cannot reach start ({}, {}): the closest is {best:.3e} m away (reach {:.4} m); give robot.arm.q0",
            start.x,
            start.y,
            arm.reach()
        ),
    ))
}

/// One obstacle shape of a scenario file (`kind = "disk" | "capsule" | "rounded_box" | "group"`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ObstacleSpec {
    /// A disk.
    Disk {
        /// Centre [x, y] (m).
        center: [f64; 2],
        /// Radius (m).
        radius: f64,
    },
    /// A segment a–b with rounded ends.
    Capsule {
        /// End a (m).
        a: [f64; 2],
        /// End b (m).
        b: [f64; 2],
        /// Radius (m).
        radius: f64,
    },
    /// A box with rounded corners.
    RoundedBox {
        /// Centre (m).
        center: [f64; 2],
        /// Half extents of the inner box (m).
        half_extents: [f64; 2],
        /// Rotation (rad).
        #[serde(default)]
        angle: f64,
        /// Corner radius (m).
        radius: f64,
    },
    /// Several shapes forming one obstacle by polynomial smooth union.
    Group {
        /// Blend k (m) of the smooth minimum.
        #[serde(default = "ObstacleSpec::d_blend")]
        blend: f64,
        /// Member shapes.
        members: Vec<ObstacleSpec>,
    },
}

impl ObstacleSpec {
    /// The `kind` as written in a scenario file.
    pub fn kind_name(&self) -> &'static str {
        match self {
            ObstacleSpec::Disk { .. } => "disk",
            ObstacleSpec::Capsule { .. } => "capsule",
            ObstacleSpec::RoundedBox { .. } => "rounded_box",
            ObstacleSpec::Group { .. } => "group",
        }
    }

    fn d_blend() -> f64 {
        0.01
    }

    /// The simulator's shape for this obstacle (what the world is built from).
    pub fn to_shape(&self) -> Shape {
        match self {
            ObstacleSpec::Disk { center, radius } => Shape::Disk {
                center: v(*center),
                radius: *radius,
            },
            ObstacleSpec::Capsule { a, b, radius } => Shape::Capsule {
                a: v(*a),
                b: v(*b),
                radius: *radius,
            },
            ObstacleSpec::RoundedBox {
                center,
                half_extents,
                angle,
                radius,
            } => Shape::RoundedBox {
                center: v(*center),
                half_extents: v(*half_extents),
                angle: *angle,
                radius: *radius,
            },
            ObstacleSpec::Group { blend, members } => Shape::SmoothUnion {
                members: members.iter().map(|m| m.to_shape()).collect(),
                blend: *blend,
            },
        }
    }

    fn validate(&self, path: &str) -> Result<(), ScenarioError> {
        match self {
            ObstacleSpec::Disk { center, radius } => {
                finite_pair(&format!("{path}.center"), center)?;
                positive(&format!("{path}.radius"), *radius)
            }
            ObstacleSpec::Capsule { a, b, radius } => {
                finite_pair(&format!("{path}.a"), a)?;
                finite_pair(&format!("{path}.b"), b)?;
                positive(&format!("{path}.radius"), *radius)
            }
            ObstacleSpec::RoundedBox {
                center,
                half_extents,
                angle,
                radius,
            } => {
                finite_pair(&format!("{path}.center"), center)?;
                finite_pair(&format!("{path}.half_extents"), half_extents)?;
                if half_extents[0] < 0.0 || half_extents[1] < 0.0 {
                    return Err(ScenarioError::invalid(
                        &format!("{path}.half_extents"),
                        "half extents must be ≥ 0",
                    ));
                }
                finite(&format!("{path}.angle"), *angle)?;
                non_negative(&format!("{path}.radius"), *radius)
            }
            ObstacleSpec::Group { blend, members } => {
                non_negative(&format!("{path}.blend"), *blend)?;
                if members.is_empty() {
                    return Err(ScenarioError::invalid(
                        &format!("{path}.members"),
                        "a group needs at least one member",
                    ));
                }
                for (i, m) in members.iter().enumerate() {
                    if matches!(m, ObstacleSpec::Group { .. }) {
                        return Err(ScenarioError::invalid(
                            &format!("{path}.members[{i}]"),
                            "groups do not nest",
                        ));
                    }
                    m.validate(&format!("{path}.members[{i}]"))?;
                }
                Ok(())
            }
        }
    }
}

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
    #[serde(default = "FieldSpec::d_kind")]
    pub kind: String,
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
    fn d_kind() -> String {
        "quadratic".into()
    }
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
            kind: Self::d_kind(),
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
    #[serde(default = "ControllerSpec::d_speed_test")]
    pub speed_test: String,
    /// `"after_release"` (default), `"immediate"` or `"dwell"`.
    #[serde(default = "ControllerSpec::d_re_arm")]
    pub re_arm: String,
    /// Minimum free-mode time before re-arming with `re_arm = "dwell"` (s).
    #[serde(default = "ControllerSpec::d_dwell")]
    pub dwell_time: f64,
    /// `"robust"` (default) or `"none"` (the literal law).
    #[serde(default = "ControllerSpec::d_recovery")]
    pub contact_recovery: String,
    /// Robust recovery: re-approach speed along η while the force is lost (m/s).
    #[serde(default = "ControllerSpec::d_approach")]
    pub approach_speed: f64,
    /// Robust recovery: time without force before the exit `contact_lost` (s).
    #[serde(default = "ControllerSpec::d_lost")]
    pub lost_timeout: f64,
    /// Robust recovery: upper bound of the integral action K_I∫Δf (m/s²).
    #[serde(default = "d_one")]
    pub integral_limit: f64,
    /// Robust recovery: lower bound of K_I∫Δf as a fraction of K_F f_d (in [0, 1)).
    #[serde(default = "ControllerSpec::d_floor")]
    pub windup_floor: f64,
    /// `"measured"` (default): feed-forward of the normal acceleration a curved surface
    /// needs, from the sensed normal's rotation rate; `"none"`: the literal law (10).
    #[serde(default = "ControllerSpec::d_curvature")]
    pub curvature: String,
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
    #[serde(default = "d_one")]
    pub default_slide_sign: f64,
    /// Stiffness K the controller assumes (N/m); defaults to `world.stiffness`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model_stiffness: Option<f64>,
}

impl ControllerSpec {
    fn d_kd_free() -> f64 {
        10.0
    }
    fn d_kd_contact() -> f64 {
        30.0
    }
    fn d_kf() -> f64 {
        0.05
    }
    fn d_ki() -> f64 {
        0.04
    }
    fn d_fd() -> f64 {
        0.1
    }
    fn d_ratio() -> f64 {
        0.5
    }
    fn d_vmin() -> f64 {
        1e-3
    }
    fn d_speed_test() -> String {
        "simplified".into()
    }
    fn d_re_arm() -> String {
        "after_release".into()
    }
    fn d_dwell() -> f64 {
        0.05
    }
    fn d_recovery() -> String {
        "robust".into()
    }
    fn d_approach() -> f64 {
        5e-3
    }
    fn d_lost() -> f64 {
        2.0
    }
    fn d_floor() -> f64 {
        0.5
    }
    fn d_curvature() -> String {
        "measured".into()
    }
    fn d_curvature_window() -> f64 {
        0.1
    }
    fn d_curvature_max_accel() -> f64 {
        0.1
    }
    fn d_tie() -> f64 {
        1e-9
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
        1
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
    fn d_substeps() -> u32 {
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

fn v(p: [f64; 2]) -> Vec2 {
    vec2(p[0], p[1])
}

fn finite(field: &str, x: f64) -> Result<(), ScenarioError> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(ScenarioError::invalid(
            field,
            format!("expected a finite number, found {x}"),
        ))
    }
}

fn finite_pair(field: &str, p: &[f64; 2]) -> Result<(), ScenarioError> {
    finite(field, p[0]).and_then(|_| finite(field, p[1]))
}

fn positive(field: &str, x: f64) -> Result<(), ScenarioError> {
    finite(field, x)?;
    if x > 0.0 {
        Ok(())
    } else {
        Err(ScenarioError::invalid(
            field,
            format!("expected a positive number, found {x}"),
        ))
    }
}

fn non_negative(field: &str, x: f64) -> Result<(), ScenarioError> {
    finite(field, x)?;
    if x >= 0.0 {
        Ok(())
    } else {
        Err(ScenarioError::invalid(
            field,
            format!("expected a number ≥ 0, found {x}"),
        ))
    }
}

fn one_of<'a>(field: &str, value: &'a str, options: &[&str]) -> Result<&'a str, ScenarioError> {
    if options.contains(&value) {
        Ok(value)
    } else {
        Err(ScenarioError::invalid(
            field,
            format!("expected one of {options:?}, found \"{value}\""),
        ))
    }
}

/// The compiled manipulator of an arm scenario.
#[derive(Clone, Debug)]
pub struct ArmSetup {
    /// True model (the plant).
    pub true_model: forcenav_control::arm::ArmModel,
    /// The controller's kinematics.
    pub kinematics: forcenav_control::arm::ArmModel,
    /// The controller's computed-torque model (Table 3 errors).
    pub dynamics: forcenav_control::arm::ArmModel,
    /// Controller configuration (without period and f_on, filled from the supervisor's).
    pub cfg: forcenav_control::arm_control::ArmControlConfig,
    /// Initial joint angles (rad).
    pub q0: Vec<f64>,
    /// Link capsule radius (m).
    pub link_radius: f64,
    /// Contact sampling spacing along links (m).
    pub sample_spacing: f64,
}

fn compile_arm(s: &Spec) -> Result<ArmSetup, ScenarioError> {
    use forcenav_control::arm::{paper_3r, paper_3r_start};
    let a = s.robot.arm.clone().ok_or_else(|| {
        ScenarioError::invalid(
            "robot.arm",
            "robot.kind = \"arm\" needs a [robot.arm] table",
        )
    })?;
    let base = match (&a.builtin, &a.urdf) {
        (Some(b), None) => match b.as_str() {
            "paper-3r" => paper_3r(),
            other => {
                return Err(ScenarioError::invalid(
                    "robot.arm.builtin",
                    format!("expected \"paper-3r\", found \"{other}\""),
                ))
            }
        },
        (None, Some(path)) => crate::urdf::load_arm(std::path::Path::new(path))
            .map_err(|e| ScenarioError::invalid("robot.arm.urdf", e.to_string()))?,
        _ => {
            return Err(ScenarioError::invalid(
                "robot.arm",
                "set exactly one of robot.arm.builtin and robot.arm.urdf",
            ))
        }
    };
    finite_pair("robot.arm.gravity", &a.gravity)?;
    let g = v(a.gravity);
    let true_model = base
        .with_gravity(g)
        .map_err(|e| ScenarioError::invalid("robot.arm.gravity", e.to_string()))?;
    positive("robot.arm.model_length_scale", a.model_length_scale)?;
    positive("robot.arm.model_mass_scale", a.model_mass_scale)?;
    let dynamics = true_model
        .scaled(a.model_length_scale, a.model_mass_scale)
        .map_err(|e| ScenarioError::invalid("robot.arm.model_length_scale", e.to_string()))?;
    let kinematics = if a.model_error_in_kinematics {
        dynamics.clone()
    } else {
        true_model.clone()
    };
    for (name, x) in [
        ("robot.arm.k_vj", a.k_vj),
        ("robot.arm.control_point_spacing", a.control_point_spacing),
        ("robot.arm.touch_spacing", a.touch_spacing),
        ("robot.arm.touch_d", a.touch_d),
        ("robot.arm.link_radius", a.link_radius),
        ("robot.arm.contact_sample_spacing", a.contact_sample_spacing),
        ("robot.arm.pinv_eps", a.pinv_eps),
    ] {
        positive(name, x)?;
    }
    non_negative("robot.arm.k_o", a.k_o)?;
    // Sizes that would make a step unbounded (found by fuzzing: 1e-300 m spacings hung the
    // contact march and exhausted memory with control points).
    for (name, x, lo) in [
        (
            "robot.arm.control_point_spacing",
            a.control_point_spacing,
            1e-3,
        ),
        (
            "robot.arm.contact_sample_spacing",
            a.contact_sample_spacing,
            1e-5,
        ),
        ("robot.arm.touch_spacing", a.touch_spacing, 1e-5),
        ("robot.arm.link_radius", a.link_radius, 1e-5),
    ] {
        if x < lo {
            return Err(ScenarioError::invalid(
                name,
                format!("{x} m is below the smallest supported {lo} m"),
            ));
        }
    }
    if a.xd_error_limit.is_nan() || a.xd_error_limit <= 0.0 {
        return Err(ScenarioError::invalid(
            "robot.arm.xd_error_limit",
            format!(
                "expected a positive number or inf, found {}",
                a.xd_error_limit
            ),
        ));
    }
    let null_space = match one_of("robot.arm.null_space", &a.null_space, &["log", "product"])? {
        "log" => forcenav_control::arm_control::NullSpaceGradient::Log,
        _ => forcenav_control::arm_control::NullSpaceGradient::Product,
    };
    non_negative("robot.arm.pinv_lambda", a.pinv_lambda)?;
    if a.touch_capacity == 0 || a.touch_capacity > 1 << 22 {
        return Err(ScenarioError::invalid(
            "robot.arm.touch_capacity",
            format!("expected 1 … {}, found {}", 1 << 22, a.touch_capacity),
        ));
    }
    let n = true_model.n_links();
    let q0 = match &a.q0 {
        Some(q) => {
            if q.len() != n {
                return Err(ScenarioError::invalid(
                    "robot.arm.q0",
                    format!("expected {n} joint angles, found {}", q.len()),
                ));
            }
            for (i, x) in q.iter().enumerate() {
                finite(&format!("robot.arm.q0[{i}]"), *x)?;
            }
            q.clone()
        }
        None if a.builtin.as_deref() == Some("paper-3r") => paper_3r_start().to_vec(),
        // Any other arm: inverse kinematics of the start (paper-notes §2.16a).
        None => ik_start(&kinematics, vec2(s.start[0], s.start[1]))?,
    };
    let known = Vec::new();
    let cfg = forcenav_control::arm_control::ArmControlConfig {
        period: 1.0 / s.sim.control_rate,
        k_vj: a.k_vj,
        k_o: a.k_o,
        control_point_spacing: a.control_point_spacing,
        touch_spacing: a.touch_spacing,
        touch_capacity: a.touch_capacity,
        touch_d: a.touch_d,
        known,
        pinv_lambda: a.pinv_lambda,
        pinv_eps: a.pinv_eps,
        f_on: 0.0,
        xd_error_limit: a.xd_error_limit,
        null_space,
    };
    Ok(ArmSetup {
        true_model,
        kinematics,
        dynamics,
        cfg,
        q0,
        link_radius: a.link_radius,
        sample_spacing: a.contact_sample_spacing,
    })
}

/// The compiled, validated scenario: everything the simulator needs, immutable during a run.
/// One `&Model` can be shared by many runs on many threads.
#[derive(Clone, Debug)]
pub struct Model {
    /// The κ search, when the scenario set `kappa = "auto"`.
    pub kappa_tuning: Option<crate::fieldmap::KappaTuning>,
    /// The manipulator, for arm scenarios.
    pub arm: Option<ArmSetup>,
    /// The spec with every default resolved (what `forcenav show` prints).
    pub spec: Spec,
    /// Start position (m).
    pub start: Vec2,
    /// Goal (m).
    pub goal: Vec2,
    /// True mass (kg).
    pub mass: f64,
    /// Mass the controller's model uses (kg).
    pub model_mass: f64,
    /// The true world.
    pub world: crate::contact::World,
    /// The robot's navigation function.
    pub field: Field,
    /// Supervisor configuration.
    pub supervisor: SupervisorConfig,
    /// Sensor model.
    pub sensor: crate::sensor::SensorParams,
    /// Control period T = 1/control_rate (s).
    pub period: f64,
    /// Control rate (Hz); t_k = k / rate exactly.
    pub rate: f64,
    /// Plant substeps per control period.
    pub substeps: u32,
    /// Number of control steps to the horizon.
    pub steps: u64,
    /// Seed of the noise stream.
    pub seed: u64,
    /// Stop at convergence.
    pub stop_at_convergence: bool,
    /// Zeno threshold: switches per second (0 = off).
    pub zeno_rate: f64,
    /// Zeno window (s).
    pub zeno_window: f64,
    /// Convergence distance (m).
    pub converge_tol: f64,
    /// Loop-closure distance (m), 0 = off.
    pub loop_tol: f64,
    /// Speed beyond which the run is `diverged` (m/s).
    pub max_speed: f64,
    /// Convergence speed (m/s).
    pub converge_speed: f64,
}

impl Model {
    /// The constants of the stability monitor for this scenario (true stiffness K).
    pub fn monitor_params(&self) -> crate::monitor::MonitorParams {
        crate::monitor::MonitorParams {
            k_d: self.supervisor.k_d_contact,
            k_f: self.supervisor.k_f,
            k_i: self.supervisor.k_i,
            stiffness: self.world.stiffness,
            f_d: self.supervisor.f_d,
            inertia_bounds: self.supervisor.inertia_bounds,
        }
    }
}

impl Spec {
    /// Parses a scenario from TOML text.
    pub fn from_toml(src: &str) -> Result<Spec, ScenarioError> {
        toml::from_str(src).map_err(|e| ScenarioError::Parse {
            message: with_suggestion(e.message()),
            span: e.span(),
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

    /// The resolved spec as TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string(&self.resolved()).expect("a spec always serialises")
    }

    /// Validates the spec and builds the [`Model`].
    pub fn compile(&self) -> Result<Model, ScenarioError> {
        if self.sensor.f_on.is_some() && self.sensor.dead_zone_k.is_some() {
            if let (Some(f_on), Some(k)) = (self.sensor.f_on, self.sensor.dead_zone_k) {
                if (f_on - k * self.sensor.noise_sigma).abs() > 1e-15 * f_on.abs().max(1.0) {
                    return Err(ScenarioError::invalid(
                        "sensor.dead_zone_k",
                        "set either sensor.f_on or sensor.dead_zone_k (f_on = k·σ), not both",
                    ));
                }
            }
        }
        let s = self.resolved();
        finite_pair("start", &s.start)?;
        finite_pair("goal", &s.goal)?;
        let arm = match one_of("robot.kind", &s.robot.kind, &["point_mass", "arm"])? {
            "arm" => Some(compile_arm(&s)?),
            _ => {
                if s.robot.arm.is_some() {
                    return Err(ScenarioError::invalid(
                        "robot.arm",
                        "[robot.arm] needs robot.kind = \"arm\"",
                    ));
                }
                None
            }
        };
        positive("robot.mass", s.robot.mass)?;
        positive(
            "robot.model_mass",
            s.robot.model_mass.unwrap_or(s.robot.mass),
        )?;
        let w = &s.world;
        positive("world.stiffness", w.stiffness)?;
        non_negative("world.damping", w.damping)?;
        non_negative("world.friction", w.friction)?;
        positive("world.workspace.radius", w.workspace.radius)?;
        for (i, o) in w.obstacles.iter().enumerate() {
            o.validate(&format!("world.obstacles[{i}]"))?;
        }
        let f = &s.field;
        let kind = match one_of(
            "field.kind",
            &f.kind,
            &["quadratic", "koditschek_rimon", "paper_eq4"],
        )? {
            "quadratic" => FieldKind::Quadratic,
            "koditschek_rimon" => FieldKind::KoditschekRimon,
            _ => FieldKind::PaperEq4,
        };
        positive("field.scale", f.scale)?;
        let kappa_auto = match &f.kappa {
            KappaSpec::Value(k) => {
                positive("field.kappa", *k)?;
                None
            }
            KappaSpec::Word(w) if w == "auto" => Some(()),
            KappaSpec::Word(w) => {
                return Err(ScenarioError::invalid(
                    "field.kappa",
                    format!("expected a positive number or \"auto\", found \"{w}\""),
                ))
            }
        };
        positive("field.boundary_d", f.boundary_d)?;
        if f.learn_touched {
            positive("field.learn_spacing", f.learn_spacing)?;
            positive("field.learn_d", f.learn_d)?;
            if kind == FieldKind::Quadratic || s.robot.kind == "arm" {
                return Err(ScenarioError::invalid(
                    "field.learn_touched",
                    "learning touched points needs a mobile robot and a field with obstacle terms (koditschek_rimon or paper_eq4)",
                ));
            }
        }
        let mut known = Vec::with_capacity(f.known.len());
        for (i, k) in f.known.iter().enumerate() {
            let p = format!("field.known[{i}]");
            known.push(match k {
                KnownSpec::Point { center, d } => {
                    finite_pair(&format!("{p}.center"), center)?;
                    positive(&format!("{p}.d"), *d)?;
                    KnownObstacle::Point {
                        center: v(*center),
                        d: *d,
                    }
                }
                KnownSpec::Disk { center, radius, d } => {
                    finite_pair(&format!("{p}.center"), center)?;
                    positive(&format!("{p}.radius"), *radius)?;
                    positive(&format!("{p}.d"), *d)?;
                    KnownObstacle::Disk {
                        center: v(*center),
                        radius: *radius,
                        d: *d,
                    }
                }
            });
        }
        let c = &s.controller;
        for (name, x) in [
            ("controller.k_d_free", c.k_d_free),
            ("controller.k_d_contact", c.k_d_contact),
            ("controller.k_f", c.k_f),
            ("controller.f_d", c.f_d),
        ] {
            positive(name, x)?;
        }
        non_negative("controller.k_i", c.k_i)?;
        positive("controller.v_d_ratio", c.v_d_ratio)?;
        if c.v_d_ratio >= 1.0 {
            return Err(ScenarioError::invalid(
                "controller.v_d_ratio",
                format!("expected a ratio in (0, 1), found {}", c.v_d_ratio),
            ));
        }
        non_negative("controller.v_min", c.v_min)?;
        non_negative("controller.dwell_time", c.dwell_time)?;
        non_negative("controller.approach_speed", c.approach_speed)?;
        positive("controller.lost_timeout", c.lost_timeout)?;
        positive("controller.integral_limit", c.integral_limit)?;
        if !(0.0..1.0).contains(&c.windup_floor) {
            return Err(ScenarioError::invalid(
                "controller.windup_floor",
                format!("expected a fraction in [0, 1), found {}", c.windup_floor),
            ));
        }
        non_negative("controller.tie_tol", c.tie_tol)?;
        if c.default_slide_sign != 1.0 && c.default_slide_sign != -1.0 {
            return Err(ScenarioError::invalid(
                "controller.default_slide_sign",
                format!("expected 1 or -1, found {}", c.default_slide_sign),
            ));
        }
        let model_k = c.model_stiffness.unwrap_or(w.stiffness);
        positive("controller.model_stiffness", model_k)?;
        let speed_test = match one_of(
            "controller.speed_test",
            &c.speed_test,
            &["simplified", "strict", "lyapunov"],
        )? {
            "simplified" => SpeedTest::Simplified,
            "strict" => SpeedTest::Strict,
            _ => SpeedTest::Lyapunov,
        };
        let re_arm = match one_of(
            "controller.re_arm",
            &c.re_arm,
            &["after_release", "immediate", "dwell"],
        )? {
            "after_release" => ReArm::AfterRelease,
            "immediate" => ReArm::Immediate,
            _ => ReArm::Dwell(c.dwell_time),
        };
        let contact_recovery = match one_of(
            "controller.contact_recovery",
            &c.contact_recovery,
            &["robust", "none"],
        )? {
            "robust" => ContactRecovery::Robust {
                approach_speed: c.approach_speed,
                lost_timeout: c.lost_timeout,
                integral_limit: c.integral_limit,
                windup_floor: c.windup_floor,
            },
            _ => ContactRecovery::None,
        };
        positive("controller.curvature_window", c.curvature_window)?;
        positive("controller.curvature_max_accel", c.curvature_max_accel)?;
        let curvature = match one_of("controller.curvature", &c.curvature, &["measured", "none"])? {
            "measured" => CurvatureCompensation::Measured {
                window: c.curvature_window,
                max_accel: c.curvature_max_accel,
            },
            _ => CurvatureCompensation::None,
        };
        let se = &s.sensor;
        non_negative("sensor.noise_sigma", se.noise_sigma)?;
        if let Some(k) = se.dead_zone_k {
            non_negative("sensor.dead_zone_k", k)?;
        }
        let f_on = se.f_on.unwrap_or(0.0);
        non_negative("sensor.f_on", f_on)?;
        finite_pair("sensor.bias", &se.bias)?;
        if se.detect_samples == 0 {
            return Err(ScenarioError::invalid(
                "sensor.detect_samples",
                "expected at least 1 sample",
            ));
        }
        non_negative("sensor.drift_sigma", se.drift_sigma)?;
        non_negative("sensor.lowpass_hz", se.lowpass_hz)?;
        non_negative("sensor.saturation", se.saturation)?;
        non_negative("sensor.quantization", se.quantization)?;
        let sim = &s.sim;
        positive("sim.control_rate", sim.control_rate)?;
        if !(1e-3..=1e7).contains(&sim.control_rate) {
            return Err(ScenarioError::invalid(
                "sim.control_rate",
                format!(
                    "expected 0.001 … 1e7 Hz, found {} (the period must be a normal number)",
                    sim.control_rate
                ),
            ));
        }
        let substeps = match sim.plant_rate {
            Some(pr) => {
                positive("sim.plant_rate", pr)?;
                let n = pr / sim.control_rate;
                if (n - n.round()).abs() > 1e-9 * n.max(1.0) || n.round() < 1.0 {
                    return Err(ScenarioError::invalid(
                        "sim.plant_rate",
                        format!(
                            "the control period 1/{} s is not a whole number of plant steps 1/{pr} s (ratio {n})",
                            sim.control_rate
                        ),
                    ));
                }
                if self.sim.plant_substeps != SimSpec::d_substeps()
                    && self.sim.plant_substeps as f64 != n.round()
                {
                    return Err(ScenarioError::invalid(
                        "sim.plant_substeps",
                        format!(
                            "plant_substeps = {} contradicts plant_rate / control_rate = {n}",
                            self.sim.plant_substeps
                        ),
                    ));
                }
                n.round() as u32
            }
            None => sim.plant_substeps,
        };
        if substeps == 0 {
            return Err(ScenarioError::invalid(
                "sim.plant_substeps",
                "expected at least 1 substep",
            ));
        }
        positive("sim.horizon", sim.horizon)?;
        positive("sim.converge_tol", sim.converge_tol)?;
        non_negative("sim.converge_speed", sim.converge_speed)?;
        let zeno_rate = sim.zeno_rate.unwrap_or(sim.control_rate / 2.0);
        non_negative("sim.zeno_rate", zeno_rate)?;
        positive("sim.zeno_window", sim.zeno_window)?;
        non_negative("sim.loop_tol", sim.loop_tol)?;
        positive("sim.max_speed", sim.max_speed)?;
        let period = 1.0 / sim.control_rate;
        let steps_f = (sim.horizon * sim.control_rate).ceil();
        if steps_f > sim.max_steps as f64 {
            return Err(ScenarioError::invalid(
                "sim.horizon",
                format!(
                    "horizon × control_rate = {steps_f} control steps exceeds sim.max_steps = {}",
                    sim.max_steps
                ),
            ));
        }
        if substeps > MAX_SUBSTEPS {
            return Err(ScenarioError::invalid(
                "sim.plant_substeps",
                format!(
                    "{substeps} plant steps per control period is beyond any reasonable run (at most {MAX_SUBSTEPS}; raise sim.control_rate instead)"
                ),
            ));
        }
        positive("sim.max_plant_steps", sim.max_plant_steps)?;
        if steps_f * substeps as f64 > sim.max_plant_steps {
            return Err(ScenarioError::invalid(
                "sim.plant_substeps",
                format!(
                    "{steps_f} control steps × {substeps} substeps = {:e} plant steps exceeds sim.max_plant_steps = {:e}",
                    steps_f * substeps as f64,
                    sim.max_plant_steps
                ),
            ));
        }
        let world = crate::contact::World::new(
            w.obstacles.iter().map(|o| o.to_shape()).collect(),
            w.stiffness,
            w.damping,
            w.friction,
            w.workspace.radius,
        );
        let start = v(s.start);
        let goal = v(s.goal);
        for (name, p) in [("start", start), ("goal", goal)] {
            if name == "start" && arm.is_some() {
                // The arm's start is its configuration; the tip's start is derived from q0.
                continue;
            }
            if p.norm() >= w.workspace.radius {
                return Err(ScenarioError::invalid(
                    name,
                    format!(
                        "{name} ({}, {}) is outside the workspace of radius {}",
                        p.x, p.y, w.workspace.radius
                    ),
                ));
            }
            for (i, o) in world.obstacles.iter().enumerate() {
                let d = o.signed_distance(p);
                if d <= 0.0 {
                    return Err(ScenarioError::invalid(
                        name,
                        format!(
                            "{name} ({}, {}) is inside or on obstacle world.obstacles[{i}] ({}; signed distance {d} m)",
                            p.x, p.y, o.kind()
                        ),
                    ));
                }
            }
        }
        let mut field = Field {
            goal,
            kind,
            scale: f.scale,
            kappa: match f.kappa {
                KappaSpec::Value(k) => k,
                KappaSpec::Word(_) => 1.0,
            },
            obstacles: known,
            boundary: f.boundary.then_some(Boundary {
                radius: w.workspace.radius,
                d: f.boundary_d,
            }),
        };
        let model_mass = s.robot.model_mass.unwrap_or(s.robot.mass);
        let supervisor = SupervisorConfig {
            period,
            k_d_free: c.k_d_free,
            k_d_contact: c.k_d_contact,
            k_f: c.k_f,
            k_i: c.k_i,
            f_d: c.f_d,
            v_d_ratio: c.v_d_ratio,
            v_min: c.v_min,
            f_on,
            detect_samples: se.detect_samples,
            speed_test,
            re_arm,
            contact_recovery,
            curvature,
            tie_tol: c.tie_tol,
            default_slide_sign: c.default_slide_sign,
            stiffness: model_k,
            inertia_bounds: (model_mass, model_mass),
        };
        let mut kappa_tuning = None;
        if kappa_auto.is_some() && kind != FieldKind::Quadratic {
            let t = crate::fieldmap::tune_kappa(&field, w.workspace.radius, 1e-3, 120, 1e-2)
                .map_err(|e| ScenarioError::invalid("field.kappa", format!("κ = \"auto\": {e}")))?;
            field.kappa = t.kappa;
            kappa_tuning = Some(t);
        }
        let resolved_kappa = field.kappa;
        let mut arm = arm;
        if let Some(a) = arm.as_mut() {
            a.cfg.f_on = f_on;
            a.cfg.known = field.obstacles.clone();
            let tip = a.kinematics.tip_position(&a.q0);
            if (tip - start).norm() > 1e-6 {
                return Err(ScenarioError::invalid(
                    "start",
                    format!(
                        "start ({}, {}) is not the tip of robot.arm.q0, which is at ({}, {})",
                        start.x, start.y, tip.x, tip.y
                    ),
                ));
            }
        }
        Ok(Model {
            kappa_tuning,
            arm,
            start,
            goal,
            mass: s.robot.mass,
            model_mass,
            world,
            field,
            supervisor,
            sensor: crate::sensor::SensorParams {
                noise_sigma: se.noise_sigma,
                bias: v(se.bias),
                drift_sigma: se.drift_sigma,
                lowpass_hz: se.lowpass_hz,
                saturation: se.saturation,
                quantization: se.quantization,
            },
            period,
            rate: sim.control_rate,
            substeps,
            steps: steps_f as u64,
            seed: sim.seed,
            stop_at_convergence: sim.stop_at_convergence,
            zeno_rate,
            zeno_window: sim.zeno_window,
            converge_tol: sim.converge_tol,
            loop_tol: sim.loop_tol,
            max_speed: sim.max_speed,
            converge_speed: sim.converge_speed,
            spec: {
                let mut sp = s.clone();
                if kappa_auto.is_some() {
                    sp.field.kappa = KappaSpec::Value(resolved_kappa);
                }
                sp
            },
        })
    }
}

/// Checks of the gains against the conditions (23) of Prop. 2, for the contact K_D.
/// Returns one message per violated inequality (empty when all hold).
pub fn gain_warnings(c: &SupervisorConfig) -> Vec<String> {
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
            c.k_i + c.k_d_contact / k
        ));
    }
    if c.k_f <= 2.0 / k {
        w.push(format!("(23) K_F > 2/K fails: {} ≤ {}", c.k_f, 2.0 / k));
    }
    w
}

/// Applies `--set key=value` overrides to TOML source `src` and parses the result.
/// Values parse as TOML values; a bare word that is not a TOML value is taken as a string.
pub fn apply_overrides(src: &str, overrides: &[String]) -> Result<Spec, ScenarioError> {
    if overrides.is_empty() {
        return Spec::from_toml(src);
    }
    // Parse the file first so that its own errors keep their spans.
    Spec::from_toml(src)?;
    let mut table: toml::Table = toml::from_str(src).map_err(|e| ScenarioError::Parse {
        message: e.message().to_string(),
        span: e.span(),
    })?;
    for arg in overrides {
        let (key, value) = arg.split_once('=').ok_or_else(|| ScenarioError::Override {
            arg: arg.clone(),
            message: "expected key=value, e.g. controller.k_d_contact=40".into(),
        })?;
        let key = key.trim();
        let value = value.trim();
        let parsed: toml::Value = match toml::from_str::<toml::Table>(&format!("v = {value}")) {
            Ok(mut t) => t.remove("v").expect("the key v was just written"),
            Err(_) => toml::Value::String(value.to_string()),
        };
        let parts: Vec<&str> = key.split('.').collect();
        if parts.iter().any(|p| p.is_empty()) {
            return Err(ScenarioError::Override {
                arg: arg.clone(),
                message: format!("`{key}` is not a dotted key path"),
            });
        }
        let mut cur = &mut table;
        for p in &parts[..parts.len() - 1] {
            let entry = cur
                .entry(p.to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            cur = match entry {
                toml::Value::Table(t) => t,
                _ => {
                    return Err(ScenarioError::Override {
                        arg: arg.clone(),
                        message: format!("`{p}` is not a table"),
                    })
                }
            };
        }
        cur.insert(parts[parts.len() - 1].to_string(), parsed);
    }
    toml::Value::Table(table)
        .try_into::<Spec>()
        .map_err(|e| ScenarioError::Override {
            arg: overrides.join(" "),
            message: e.message().to_string(),
        })
}

/// Byte span of the value at dotted `path` (`world.obstacles[1].radius`) in TOML `src`,
/// for pointing at the offending field; falls back to the nearest enclosing key.
pub fn field_span(src: &str, path: &str) -> Option<Range<usize>> {
    use toml::de::{DeTable, DeValue};
    let doc = DeTable::parse(src).ok()?;
    let mut table = doc.get_ref();
    let mut best: Option<Range<usize>> = None;
    let segs: Vec<&str> = path.split('.').collect();
    for (n, seg) in segs.iter().enumerate() {
        let (name, index) = match seg.find('[') {
            Some(i) => (&seg[..i], seg[i + 1..seg.len() - 1].parse::<usize>().ok()),
            None => (*seg, None),
        };
        let (key, val) = table.iter().find(|(k, _)| k.get_ref().as_ref() == name)?;
        best = Some(key.span());
        let mut val = val;
        if let Some(i) = index {
            if let DeValue::Array(a) = val.get_ref() {
                val = a.get(i)?;
                best = Some(val.span());
            }
        }
        if n + 1 == segs.len() {
            return Some(val.span());
        }
        match val.get_ref() {
            DeValue::Table(t) => table = t,
            _ => return best,
        }
    }
    best
}

/// Dotted path of the innermost key whose key or value span contains byte `offset` of TOML
/// `src` (e.g. `sim.horizon`), for naming the field of a parser error.
pub fn key_at(src: &str, offset: usize) -> Option<String> {
    use toml::de::{DeTable, DeValue};
    fn walk(t: &DeTable<'_>, offset: usize, prefix: &str) -> Option<String> {
        for (k, v) in t.iter() {
            let name = if prefix.is_empty() {
                k.get_ref().to_string()
            } else {
                format!("{prefix}.{}", k.get_ref())
            };
            let ks = k.span();
            let vs = v.span();
            let inside = |r: &Range<usize>| r.start <= offset && offset < r.end.max(r.start + 1);
            if inside(&ks) {
                return Some(name);
            }
            if inside(&vs) || (ks.end <= offset && offset < vs.end) {
                return match v.get_ref() {
                    DeValue::Table(t) => walk(t, offset, &name).or(Some(name)),
                    DeValue::Array(a) => {
                        for (i, item) in a.iter().enumerate() {
                            if inside(&item.span()) {
                                let n = format!("{name}[{i}]");
                                if let DeValue::Table(t) = item.get_ref() {
                                    return walk(t, offset, &n).or(Some(n));
                                }
                                return Some(n);
                            }
                        }
                        Some(name)
                    }
                    _ => Some(name),
                };
            }
        }
        // Array-of-tables headers ([[world.obstacles]]) nest their tables under arrays whose
        // spans may not cover the body: search them too.
        for (k, v) in t.iter() {
            let name = if prefix.is_empty() {
                k.get_ref().to_string()
            } else {
                format!("{prefix}.{}", k.get_ref())
            };
            match v.get_ref() {
                DeValue::Table(t) => {
                    if let Some(n) = walk(t, offset, &name) {
                        return Some(n);
                    }
                }
                DeValue::Array(a) => {
                    for (i, item) in a.iter().enumerate() {
                        if let DeValue::Table(t) = item.get_ref() {
                            if let Some(n) = walk(t, offset, &format!("{name}[{i}]")) {
                                return Some(n);
                            }
                        }
                    }
                }
                _ => {}
            }
        }
        None
    }
    let doc = DeTable::parse(src).ok()?;
    walk(doc.get_ref(), offset, "")
}

macro_rules! builtin {
    ($($name:literal),* $(,)?) => {
        /// The built-in scenarios: (name, TOML source), embedded in the binary.
        pub const BUILTIN: &[(&str, &str)] = &[
            $(($name, include_str!(concat!("../../../scenarios/paper/", $name, ".toml")))),*
        ];
    };
}

builtin!(
    "fig05-disk-pi",
    "fig12-arm-disk-pi",
    "fig17-arm-error-10",
    "fig17-arm-error-20",
    "fig17-arm-error-50",
    "fig08-noise-1mN",
    "fig08-noise-5mN",
    "fig08-noise-1mN-deadzone",
    "fig08-noise-5mN-deadzone",
    "fig09-maze",
    "fig11-normal-hit",
    "trap-pi",
    "known-disk-unknown-pi",
    "known-map-wrong",
    "stiffness-1e3",
    "stiffness-1e4",
    "stiffness-1e5",
    "stiffness-1e6",
);

/// The TOML source of a built-in scenario.
pub fn builtin(name: &str) -> Option<&'static str> {
    BUILTIN.iter().find(|(n, _)| *n == name).map(|(_, s)| *s)
}
