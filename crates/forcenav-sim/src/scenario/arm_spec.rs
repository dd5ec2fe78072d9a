//! `[robot.arm]` of a scenario file as data: [`ArmSpec`], the planar redundant manipulator's
//! keys and their defaults (the observer's and the detour's are the controller's own,
//! [`ObserverConfig::default`] and [`DetourConfig::default`]).
//!
//! What it is not: the arm's compilation into models and the arm controller's parameters,
//! which is [`super::arm`]'s; the arm's kinematics and dynamics (`forcenav_control::arm`).

use forcenav_control::arm_control::{DetourConfig, ObserverConfig};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::choices::{AntiWindupChoice, NullSpaceChoice};

/// `[robot.arm]`: a planar redundant manipulator whose tip carries the force sensor
/// (Sec. 3.4, 6.2), controlled by the redundancy resolution (12)–(16).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ArmSpec {
    /// Built-in arm: `"paper-3r"` (links 0.4, 0.3, 0.1 m, 1 kg uniform rods, Sec. 6.2).
    /// Exactly one of `builtin` and `urdf`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(
        with = "String",
        extend("enum" = ["paper-3r"], "x-default-text" = "none; set builtin or urdf")
    )]
    pub builtin: Option<String>,
    /// A URDF file describing a planar revolute chain about z, relative to the scenario
    /// file's directory (absolute paths as written). Exactly one of `builtin` and `urdf`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "String", extend("x-default-text" = "none; set builtin or urdf"))]
    pub urdf: Option<String>,
    /// Initial joint angles θ(0) (rad), one per joint. Default for paper-3r: the canonical
    /// inverse-kinematics solution of the start (θ1 + θ2 + θ3 = 0, θ2 < 0); for any other arm:
    /// damped least-squares inverse kinematics of the start from zig-zag seeds
    /// (paper-notes §2.16a).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(
        with = "Vec<f64>",
        extend("x-unit" = "rad", "x-default-text" = "inverse kinematics of start")
    )]
    pub q0: Option<Vec<f64>>,
    /// Table 3 model error: the computed-torque model's link lengths are the true ones × this
    /// factor (dimensionless; 1 = exact).
    #[serde(default = "ArmSpec::d_one")]
    pub model_length_scale: f64,
    /// Table 3 model error: the computed-torque model's link masses are the true ones × this
    /// factor (dimensionless; 1 = exact).
    #[serde(default = "ArmSpec::d_one")]
    pub model_mass_scale: f64,
    /// Whether the controller's kinematics (J, the tip position) also use the scaled lengths;
    /// false: only the dynamics model is wrong.
    #[serde(default)]
    pub model_error_in_kinematics: bool,
    /// In-plane gravity [gx, gy] (m/s²); zero: a horizontal plane, as in the paper.
    #[serde(default)]
    #[schemars(extend("x-unit" = "m/s²"))]
    pub gravity: [f64; 2],
    /// Joint-rate gain K_vj of the joint-space law (16) (1/s).
    #[serde(default = "ArmSpec::d_kvj")]
    #[schemars(extend("x-unit" = "1/s"))]
    pub k_vj: f64,
    /// Null-space gain K_o of h (14) (1/s with the `log` form); 0 turns the null-space
    /// obstacle avoidance off.
    #[serde(default = "ArmSpec::d_ko")]
    #[schemars(extend("x-unit" = "1/s"))]
    pub k_o: f64,
    /// Control points every this many metres along each link, where β of (14) is evaluated
    /// (m).
    #[serde(default = "ArmSpec::d_cps")]
    #[schemars(extend("x-unit" = "m"))]
    pub control_point_spacing: f64,
    /// Thinning distance of the touched-point memory: a new touched point closer than this to
    /// a kept one is dropped (m).
    #[serde(default = "ArmSpec::d_touch_spacing")]
    #[schemars(extend("x-unit" = "m"))]
    pub touch_spacing: f64,
    /// Capacity of the touched-point memory (points; 1 … 4194304).
    #[serde(default = "ArmSpec::d_touch_capacity")]
    pub touch_capacity: usize,
    /// Influence distance d of a touched point in β of (5), (14) (m).
    #[serde(default = "ArmSpec::d_touch_d")]
    #[schemars(extend("x-unit" = "m"))]
    pub touch_d: f64,
    /// Radius of each link's capsule for the simulated contact (m).
    #[serde(default = "ArmSpec::d_link_radius")]
    #[schemars(extend("x-unit" = "m"))]
    pub link_radius: f64,
    /// Sampling spacing along the links for the simulator's contact detection (m).
    #[serde(default = "ArmSpec::d_sample")]
    #[schemars(extend("x-unit" = "m"))]
    pub contact_sample_spacing: f64,
    /// Largest damping λ of the damped pseudoinverse J† of (13), (15) (m, as J's singular
    /// values).
    #[serde(default = "ArmSpec::d_pinv")]
    #[schemars(extend("x-unit" = "m"))]
    pub pinv_lambda: f64,
    /// Smallest singular value σ_min of J below which J† is damped (m).
    #[serde(default = "ArmSpec::d_pinv")]
    #[schemars(extend("x-unit" = "m"))]
    pub pinv_eps: f64,
    /// Anti-windup of the reference velocity ẋ_d of (12): the largest ‖ẋ_d − ẋ‖ (m/s); `inf`
    /// is the literal integrator.
    #[serde(default = "ArmSpec::d_xd_limit")]
    #[schemars(extend("x-unit" = "m/s"))]
    pub xd_error_limit: f64,
    /// When `xd_error_limit` applies: `"lead_only"`, only while ẋ_d is faster than ẋ (a tip
    /// driven faster than its reference, e.g. by a link contact the sensor cannot see, is
    /// braked rather than followed); `"symmetric"`, always.
    #[serde(default)]
    pub anti_windup: AntiWindupChoice,
    /// Largest tip force the compensation +Jᵀf of (16) cancels (N): a larger sensed force
    /// enters (16) scaled to this norm, the rest brakes the arm; 0 turns the limit off ((16)
    /// as printed).
    /// The sensor cannot tell where on its zone (the last `link_radius` of the last link) a
    /// force acts; applied at the tip's end, a force acting behind it turns the tip into the
    /// surface with a couple that grows with the force.
    #[serde(default = "ArmSpec::d_force_compensation_limit")]
    #[schemars(extend("x-unit" = "N"))]
    pub force_compensation_limit: f64,
    /// Form of the null-space term h of (14).
    #[serde(default)]
    pub null_space: NullSpaceChoice,
    /// What the controller senses of its contacts: `"tip"`, the tip force sensor only (the
    /// paper, Sec. 2: a link pressing on an obstacle is unseen); `"tip+torque"` (the default),
    /// also link contacts estimated from the commanded torques and the encoders by a
    /// generalized-momentum observer on the controller's (possibly wrong) model (De Luca et
    /// al. 2006), located on the link and handed to the joint-space detour's search
    /// (`detour = "plan"`), or, with `detour = "off"`, added to the touched points of (14) so
    /// that the null space moves the link away.
    #[serde(default)]
    pub sensing: SensingChoice,
    /// Gain K_O of the momentum observer (1/s) with `sensing = "tip+torque"`: the bandwidth of
    /// its torque estimate; K_O / control_rate must be below 1.
    #[serde(default = "ArmSpec::d_observer_gain")]
    #[schemars(extend("x-unit" = "1/s"))]
    pub observer_gain: f64,
    /// Link-contact threshold of the momentum observer (N·m): a joint torque the tip sensor
    /// does not explain beyond this, for `observer_persistence` samples, is a link contact.
    #[serde(default = "ArmSpec::d_observer_threshold")]
    #[schemars(extend("x-unit" = "N·m"))]
    pub observer_threshold: f64,
    /// Relative model error κ the observer's detection tolerates (dimensionless): each
    /// joint's threshold is `observer_threshold` + κ |D|, D the torque the controller's model
    /// believes moves the arm, through the observer's lag (a model off by a factor α makes
    /// the estimate wrong by ≈ (1 − 1/α) D). 0.75 covers Table 3's 50 % error.
    #[serde(default = "ArmSpec::d_observer_model_error")]
    pub observer_model_error: f64,
    /// Consecutive control samples above `observer_threshold` before a link contact is
    /// reported (1 … 1000).
    #[serde(default = "ArmSpec::d_observer_persistence")]
    pub observer_persistence: u32,
    /// Actuator limits and the safety check: the commanded torques saturated at
    /// `torque_limit`, θ̇_d kept within half of `rate_limit`, and a run that exceeds
    /// `rate_limit`, `tip_force_limit` or `link_penetration_limit` ends `unsafe`. false: the
    /// paper's arm, unlimited (the limits are still reported in summary.json's `safety`).
    #[serde(default = "ArmSpec::d_true")]
    pub limits: bool,
    /// Torque limit |τ_j| of each joint's actuator (N·m), base joint first; one value applies
    /// to every joint. Default 12 N·m: the wrist actuators of the Franka Emika Panda and of
    /// the UR3, arms of this reach (0.855 m, 0.5 m) — 7× the 1.6 N·m fig12 needs at its peak.
    #[serde(default = "ArmSpec::d_torque_limit")]
    #[schemars(extend("x-unit" = "N·m"))]
    pub torque_limit: Vec<f64>,
    /// Rate limit |θ̇_j| of each joint (rad/s), base joint first; one value applies to every
    /// joint. The controller commands at most half of it; exceeding it ends the run `unsafe`
    /// (as a drive's velocity reflex stops a real arm). Default 3 rad/s (the UR3's
    /// base joints allow 3.14 rad/s, the Panda's 2.2–2.6 rad/s); fig12 peaks at 1.0 rad/s.
    #[serde(default = "ArmSpec::d_rate_limit")]
    #[schemars(extend("x-unit" = "rad/s"))]
    pub rate_limit: Vec<f64>,
    /// Largest true tip contact force (N) before the run ends `unsafe` (default 30 N).
    #[serde(default = "ArmSpec::d_tip_force_limit")]
    #[schemars(extend("x-unit" = "N"))]
    pub tip_force_limit: f64,
    /// Deepest penetration of a link into an obstacle (m) — a contact the tip sensor cannot
    /// see — before the run ends `unsafe` (default 5 mm).
    #[serde(default = "ArmSpec::d_link_penetration_limit")]
    #[schemars(extend("x-unit" = "m"))]
    pub link_penetration_limit: f64,
    /// Joint-space detours round what the arm has touched (paper-notes §2.16f–g):
    /// `"plan"`: after `detour_after` s without progress in φ (or 1 s of a link contact
    /// reported by the torques in free mode), the controller searches a grid over the joint
    /// angles for a path to the goal that keeps the links `detour_clearance` off every point
    /// its tip has touched and, while a path exists so, off every link contact it has
    /// located; it follows the path and replans on each new contact. A search that finds no
    /// path even past the located link contacts ends the run `unreachable`; each detour's
    /// events are in summary.json's `detours`. `"off"`: the paper's arm (the `paper-robust`
    /// preset). Arms of at most 3 links.
    #[serde(default)]
    pub detour: DetourChoice,
    /// Time without progress (φ not 1 % lower, the tip within `detour_step` of where it was),
    /// in free or contact mode, before a detour is planned (s).
    #[serde(default = "ArmSpec::d_detour_after")]
    #[schemars(extend("x-unit" = "s"))]
    pub detour_after: f64,
    /// The detour grid's resolution (m): the most any point of the arm moves in one grid
    /// step of one joint.
    #[serde(default = "ArmSpec::d_detour_step")]
    #[schemars(extend("x-unit" = "m"))]
    pub detour_step: f64,
    /// Clearance a detour keeps between a link's surface and each touched point (m), at least
    /// half of `detour_step`; when no path exists with it the search is repeated with half of
    /// `detour_step`.
    #[serde(default = "ArmSpec::d_detour_clearance")]
    #[schemars(extend("x-unit" = "m"))]
    pub detour_clearance: f64,
    /// Speed of the arm's fastest point while it follows a detour (m/s).
    #[serde(default = "ArmSpec::d_detour_speed")]
    #[schemars(extend("x-unit" = "m/s"))]
    pub detour_speed: f64,
    /// Largest goal tolerance of a detour (m): it ends with the tip within min(this, half
    /// the distance to the goal when planned), at least `detour_step`, of the goal.
    #[serde(default = "ArmSpec::d_detour_goal_tol")]
    #[schemars(extend("x-unit" = "m"))]
    pub detour_goal_tol: f64,
    /// Detours planned per run at most (0 … 1000).
    #[serde(default = "ArmSpec::d_detour_max")]
    pub detour_max: u32,
}

impl ArmSpec {
    fn d_one() -> f64 {
        1.0
    }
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
    fn d_force_compensation_limit() -> f64 {
        10.0
    }
    fn d_true() -> bool {
        true
    }
    fn d_torque_limit() -> Vec<f64> {
        vec![12.0]
    }
    fn d_rate_limit() -> Vec<f64> {
        vec![3.0]
    }
    fn d_tip_force_limit() -> f64 {
        30.0
    }
    fn d_link_penetration_limit() -> f64 {
        0.005
    }
}

/// The defaults of the link-contact sensing and detour keys are the controller's own
/// ([`ObserverConfig::default`], [`DetourConfig::default`]).
impl ArmSpec {
    fn d_observer_gain() -> f64 {
        ObserverConfig::default().gain
    }
    fn d_observer_threshold() -> f64 {
        ObserverConfig::default().threshold
    }
    fn d_observer_model_error() -> f64 {
        ObserverConfig::default().model_error
    }
    fn d_observer_persistence() -> u32 {
        ObserverConfig::default().persistence
    }
    fn d_detour_after() -> f64 {
        DetourConfig::default().after
    }
    fn d_detour_step() -> f64 {
        DetourConfig::default().step
    }
    fn d_detour_clearance() -> f64 {
        DetourConfig::default().clearance
    }
    fn d_detour_speed() -> f64 {
        DetourConfig::default().speed
    }
    fn d_detour_goal_tol() -> f64 {
        DetourConfig::default().goal_tol
    }
    fn d_detour_max() -> u32 {
        DetourConfig::default().max_detours
    }
}

/// `robot.arm.sensing`: what the arm's controller senses of its contacts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, Serialize, Deserialize, JsonSchema)]
pub enum SensingChoice {
    /// The tip force sensor only (the paper's arm, Sec. 2).
    #[serde(rename = "tip")]
    Tip,
    /// The tip sensor and link contacts from the joint torques (a momentum observer): the
    /// default. With `detour = "plan"` the located contacts feed the detour's search (not
    /// the null space of (14)); measured against the tip alone in paper-notes §2.16f–g.
    #[default]
    #[serde(rename = "tip+torque")]
    TipTorque,
}

impl SensingChoice {
    /// The name as written in a scenario file.
    pub fn as_str(self) -> &'static str {
        match self {
            SensingChoice::Tip => "tip",
            SensingChoice::TipTorque => "tip+torque",
        }
    }
}

impl std::fmt::Display for SensingChoice {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// `robot.arm.detour`: whether the arm plans joint-space detours round what it has touched.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, Serialize, Deserialize, JsonSchema)]
pub enum DetourChoice {
    /// Plan a detour after a deadlock (the default).
    #[default]
    #[serde(rename = "plan")]
    Plan,
    /// No detours: the paper's arm (the `paper-robust` preset).
    #[serde(rename = "off")]
    Off,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The arm's one link radius (the simulated capsules) is also what the observer and the
    /// detour assume of the links: a default `[robot.arm]` hands the controller its default
    /// observer and detour configurations, the link radius included.
    #[test]
    fn a_default_arm_spec_compiles_to_the_controllers_default_observer_and_detour() {
        let a: ArmSpec = toml::from_str("builtin = \"paper-3r\"").unwrap();
        use crate::scenario::arm::{detour_config, observer_config};
        assert_eq!(observer_config(&a), ObserverConfig::default());
        let goal = DetourConfig::default().goal;
        assert_eq!(detour_config(&a, goal), DetourConfig::default());
    }
}
