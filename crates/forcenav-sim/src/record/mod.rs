//! The run record: the one schema of what a run writes and what readers (the report, Python,
//! sweeps) read back — trajectory rows, contact episodes, mode switches, the stability
//! monitor's report and the summary — as typed values with serde, so that no crate passes
//! these as strings.
//!
//! Files: `trajectory.csv` ([`Row`]), `events.csv` ([`EventRow`]), `stability.json`
//! ([`StabilityReport`]), `summary.json` ([`Summary`]). The CSV writers and the atomic run
//! directory are in [`crate::output`]; the values are produced by [`crate::run`](mod@crate::run)(mod@crate::run) and
//! [`crate::analysis`].
//!
//! [`csv`] and [`json`] read the files back into these types (the column names are shared with
//! the writers).
//!
//! What it is not: it computes nothing.

use std::fmt;

pub mod csv;
pub mod json;

use forcenav_control::arm::MAX_LINKS;
use forcenav_control::math::VecN;
pub use forcenav_control::supervisor::Mode;
use forcenav_control::supervisor::{ExitCause, GuardTerms};
use serde::{Deserialize, Serialize};

use crate::scenario::choices::{RecoveryChoice, SpeedTestChoice};
use crate::scenario::spec::Spec;

/// Why a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Termination {
    /// In free mode within `converge_tol` of the goal and slower than `converge_speed`.
    Converged,
    /// The horizon was reached.
    Horizon,
    /// A state variable became NaN or infinite.
    Diverged,
    /// The robot left the workspace disk.
    LeftWorkspace,
    /// Mode switches exceeded the configured rate over the Zeno window.
    Zeno,
    /// Loop closure (as Bug1): during one contact episode the robot came back to its hit
    /// point after a full circuit without meeting G_c — the goal is enclosed; for an arm
    /// also: stalled with the tip at the edge of the arm's reach.
    Unreachable,
    /// An arm broke a limit of its safety record (joint rate, tip force, link penetration)
    /// with `robot.arm.limits` on.
    Unsafe,
    /// No progress: for `sim.stall_time` the speed stayed below `sim.stall_speed` and φ did
    /// not fall by 1 %, away from the goal.
    Stalled,
    /// Cycle detection across episodes (`controller.cycles = "flip"`): the robot came back to
    /// a remembered hit point with no decrease of φ after sliding each way from it
    /// (paper-notes §2.11g).
    Cycling,
    /// In space only (paper-notes §2.20): loops closed in every slide plane explored about the
    /// hit normal without meeting G_c — no exit was found. Not a proof that the goal is
    /// enclosed (the rest of the surface is unexplored), hence not `unreachable`.
    NoExitFound,
}

impl Termination {
    /// Name as written in summary.json and events.csv.
    pub fn as_str(self) -> &'static str {
        match self {
            Termination::Converged => "converged",
            Termination::Horizon => "horizon",
            Termination::Diverged => "diverged",
            Termination::LeftWorkspace => "left_workspace",
            Termination::Zeno => "zeno",
            Termination::Unreachable => "unreachable",
            Termination::Unsafe => "unsafe",
            Termination::Stalled => "stalled",
            Termination::Cycling => "cycling",
            Termination::NoExitFound => "no_exit_found",
        }
    }

    /// Whether a run that ended so answered its world correctly — the one meaning of success
    /// shared by sweeps and bench-nav: `Converged` where the goal is reachable, `Unreachable`
    /// where it is known to be enclosed. `goal_reachable` is `None` where nobody decided it
    /// (a hand-written scenario): then only `Converged` is a success.
    ///
    /// ```
    /// use forcenav_sim::Termination;
    /// assert!(Termination::Converged.answers(Some(true)));
    /// assert!(Termination::Unreachable.answers(Some(false)));
    /// assert!(!Termination::Unreachable.answers(None));
    /// assert!(!Termination::Stalled.answers(Some(false)));
    /// ```
    pub fn answers(self, goal_reachable: Option<bool>) -> bool {
        match goal_reachable {
            Some(false) => matches!(self, Termination::Unreachable | Termination::NoExitFound),
            Some(true) | None => self == Termination::Converged,
        }
    }

    /// Parses a logged name (the inverse of [`Termination::as_str`]).
    pub fn parse(s: &str) -> Option<Self> {
        [
            Termination::Converged,
            Termination::Horizon,
            Termination::Diverged,
            Termination::LeftWorkspace,
            Termination::Zeno,
            Termination::Unreachable,
            Termination::Unsafe,
            Termination::Stalled,
            Termination::Cycling,
            Termination::NoExitFound,
        ]
        .into_iter()
        .find(|t| t.as_str() == s)
    }
}

impl fmt::Display for Termination {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// How a contact episode ended: the `exit_cause` column of events.csv.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EpisodeEnd {
    /// Still open (only while the run is going on).
    Open,
    /// Left contact: by the guard G_c (33b), or by contact recovery giving up.
    Exit(ExitCause),
    /// The run ended during the episode, with this termination.
    Run(Termination),
}

impl EpisodeEnd {
    /// `guard`, `contact_lost`, the termination's name, or `""` while open, as logged.
    pub fn as_str(self) -> &'static str {
        match self {
            EpisodeEnd::Open => "",
            EpisodeEnd::Exit(c) => c.as_str(),
            EpisodeEnd::Run(t) => t.as_str(),
        }
    }

    /// Parses a logged name (the inverse of [`EpisodeEnd::as_str`]).
    pub fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "" => EpisodeEnd::Open,
            "guard" => EpisodeEnd::Exit(ExitCause::Guard),
            "contact_lost" => EpisodeEnd::Exit(ExitCause::ContactLost),
            t => EpisodeEnd::Run(Termination::parse(t)?),
        })
    }

    /// True when G_c (33b) ended the episode.
    pub fn is_guard(self) -> bool {
        self == EpisodeEnd::Exit(ExitCause::Guard)
    }
}

impl fmt::Display for EpisodeEnd {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl Serialize for EpisodeEnd {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.as_str())
    }
}

impl<'de> Deserialize<'de> for EpisodeEnd {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        EpisodeEnd::parse(&s)
            .ok_or_else(|| serde::de::Error::custom(format!("unknown exit cause `{s}`")))
    }
}

/// Parses a row's mode (`free` or `contact`, as trajectory.csv writes it).
pub fn parse_mode(s: &str) -> Option<Mode> {
    match s {
        "free" => Some(Mode::Free),
        "contact" => Some(Mode::Contact),
        _ => None,
    }
}

/// One logged control sample (one row of trajectory.csv).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row<const D: usize = 2> {
    /// Time t_k (s).
    pub t: f64,
    /// Mode after the update at t_k.
    pub mode: Mode,
    /// Position (m).
    pub x: VecN<D>,
    /// Velocity (m/s).
    pub v: VecN<D>,
    /// Measured force the robot exerts on the obstacle (N), noise included.
    pub f: VecN<D>,
    /// True contact force norm (N).
    pub f_true: f64,
    /// True penetration (m).
    pub penetration: f64,
    /// φ(x) as the controller evaluated it.
    pub phi: f64,
    /// ∇φ(x).
    pub grad: VecN<D>,
    /// ∫Δf dσ of the contact law (N·s); x₃ of (17) is this over K.
    pub force_integral: f64,
    /// Curvature feed-forward a_c along η in u_s (m/s²); 0 when off.
    pub curvature_accel: f64,
    /// η in use.
    pub eta: VecN<D>,
    /// τ in use (0 in free mode).
    pub tau: VecN<D>,
    /// Actuator command u (N).
    pub u: VecN<D>,
    /// Guard terms.
    pub guards: GuardTerms,
    /// Contact detector armed.
    pub armed: bool,
    /// Episode number (1-based) of the current or last contact; 0 before the first.
    pub episode: u32,
    /// A mode switch happened at this sample.
    pub switched: bool,
    /// Joint state and torques, for an arm.
    pub joints: Option<JointRow>,
}

impl<const D: usize> Row<D> {
    /// V_nc = ½‖ẋ‖² + φ (Prop. 3, corrected): the `v_nc` column.
    pub fn v_nc(&self) -> f64 {
        0.5 * self.v.norm_squared() + self.phi
    }

    /// The contact law's integral state x₃ = ∫Δf dσ / K of (17) (m·s) for the stiffness K
    /// (N/m) the gains were designed for: the `x3` column.
    pub fn x3(&self, stiffness: f64) -> f64 {
        self.force_integral / stiffness
    }

    /// The numbers of one trajectory.csv record, in [`crate::record::csv::trajectory_columns_in`]'s
    /// order for this dimension (the vectors with D components each), passed to `out` one by
    /// one.
    pub fn for_each_number(&self, stiffness: f64, mut out: impl FnMut(f64)) {
        out(self.t);
        self.x.iter().for_each(|&c| out(c));
        self.v.iter().for_each(|&c| out(c));
        self.f.iter().for_each(|&c| out(c));
        out(self.f.norm());
        out(self.f_true);
        out(self.penetration);
        out(self.phi);
        self.grad.iter().for_each(|&c| out(c));
        out(self.v_nc());
        out(self.x3(stiffness));
        out(self.force_integral);
        out(self.curvature_accel);
        self.eta.iter().for_each(|&c| out(c));
        self.tau.iter().for_each(|&c| out(c));
        self.u.iter().for_each(|&c| out(c));
        out(self.guards.g_force);
        out(self.guards.g_phi);
        out(self.guards.g_dir);
        out(self.guards.g_speed);
        out(f64::from(u8::from(self.armed)));
        out(f64::from(self.episode));
    }
}

impl Row {
    /// The numeric columns of trajectory.csv in their order, `mode` (column 2) left out:
    /// `t`, then `x` … `episode` of [`csv::TRAJECTORY_HEADER`] and [`csv::TRAJECTORY_EXTRA`]
    /// (`armed` as 0/1, `episode` as a float; both print as the integers they are), for the
    /// stiffness K (N/m) of `x3`. The one list the CSV writer and the Python package share.
    pub fn numbers(&self, stiffness: f64) -> [f64; ROW_NUMBERS] {
        [
            self.t,
            self.x.x,
            self.x.y,
            self.v.x,
            self.v.y,
            self.f.x,
            self.f.y,
            self.f.norm(),
            self.f_true,
            self.penetration,
            self.phi,
            self.grad.x,
            self.grad.y,
            self.v_nc(),
            self.x3(stiffness),
            self.force_integral,
            self.curvature_accel,
            self.eta.x,
            self.eta.y,
            self.tau.x,
            self.tau.y,
            self.u.x,
            self.u.y,
            self.guards.g_force,
            self.guards.g_phi,
            self.guards.g_dir,
            self.guards.g_speed,
            f64::from(u8::from(self.armed)),
            f64::from(self.episode),
        ]
    }
}

/// How many numbers [`Row::numbers`] gives: every trajectory.csv column before the joints but
/// `mode`.
pub const ROW_NUMBERS: usize = 29;

/// The joint part of a row (arm runs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointRow {
    /// Number of joints.
    pub n: usize,
    /// Joint angles (rad).
    pub q: [f64; MAX_LINKS],
    /// Joint rates (rad/s).
    pub qd: [f64; MAX_LINKS],
    /// Commanded torques (N·m).
    pub tau: [f64; MAX_LINKS],
}

/// One contact episode (one row of events.csv).
#[derive(Clone, Debug, PartialEq)]
pub struct EventRow<const D: usize = 2> {
    /// 1-based episode number.
    pub episode: u32,
    /// Time of the first contact row (s).
    pub t_hit: f64,
    /// Position at the hit (m).
    pub x_hit: VecN<D>,
    /// ‖ẋ‖ at the hit (m/s).
    pub speed_hit: f64,
    /// φ(x_h).
    pub phi_hit: f64,
    /// Time of the first free row after the episode (s).
    pub t_exit: Option<f64>,
    /// Position at the exit (m).
    pub x_exit: Option<VecN<D>>,
    /// ‖ẋ‖ at the exit.
    pub speed_exit: Option<f64>,
    /// φ(x_e).
    pub phi_exit: Option<f64>,
    /// −∇φ(x_e)ᵀη with η held at the exit.
    pub neg_grad_dot_eta_exit: Option<f64>,
    /// η at the exit.
    pub eta_exit: Option<VecN<D>>,
    /// Slide sign s.
    pub slide_sign: f64,
    /// s came from the tie-break.
    pub tie_break: bool,
    /// `guard`, `contact_lost`, or the run's termination when it ends in contact.
    pub exit_cause: EpisodeEnd,
}

/// The state at one mode switch, for the multiple-Lyapunov monitor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SwitchRecord<const D: usize = 2> {
    /// Time (s).
    pub t: f64,
    /// Mode entered.
    pub to: Mode,
    /// Position (m).
    pub x: VecN<D>,
    /// Velocity (m/s).
    pub v: VecN<D>,
    /// φ(x).
    pub phi: f64,
    /// True contact force norm (N).
    pub f_true: f64,
    /// η in use.
    pub eta: VecN<D>,
    /// τ in use (contact entries).
    pub tau: VecN<D>,
    /// v_d of the episode (contact entries; 0 otherwise).
    pub v_d: f64,
}

/// One (link, obstacle) pair of an arm run that touched without the tip sensor seeing it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct UnsensedContact {
    /// Link number, 1-based from the base.
    pub link: usize,
    /// Obstacle index in `world.obstacles` (0-based).
    pub obstacle: usize,
    /// The obstacle's `kind` (`disk`, `group`, …).
    pub obstacle_kind: String,
    /// Deepest penetration (m).
    pub max_penetration: f64,
    /// When it was deepest (s).
    pub t_max: f64,
    /// First control period with contact (s).
    pub t_first: f64,
    /// Last control period with contact (s).
    pub t_last: f64,
    /// Time in contact (s).
    pub contact_time: f64,
}

/// An arm run's safety record (summary.json's `safety`): each peak against its limit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Safety {
    /// Whether the limits were applied (`robot.arm.limits`): torques saturated, a broken
    /// limit ends the run `unsafe`.
    pub enforced: bool,
    /// Largest |θ̇_j| of each joint, sampled at the control rate (rad/s).
    pub peak_joint_rate: Vec<f64>,
    /// Each joint's rate limit (rad/s).
    pub joint_rate_limit: Vec<f64>,
    /// Largest |τ_j| the controller commanded, before saturation (N·m).
    pub peak_torque: Vec<f64>,
    /// Each joint's torque limit (N·m).
    pub torque_limit: Vec<f64>,
    /// Time during which some joint's torque was saturated (s; 0 when not enforced).
    pub torque_saturated_time: f64,
    /// Largest true tip contact force over plant substeps (N).
    pub peak_tip_force: f64,
    /// The tip force limit (N).
    pub tip_force_limit: f64,
    /// Deepest penetration of a link contact the tip sensor cannot see (m).
    pub max_link_penetration: f64,
    /// The link penetration limit (m).
    pub link_penetration_limit: f64,
    /// The limits broken (`joint_rate`, `tip_force`, `link_penetration`), each once, in the
    /// order they were first broken.
    pub broken: Vec<String>,
}

/// What a joint-space detour did at one instant (an entry of summary.json's `detours`;
/// [`forcenav_control::arm_control::DetourEvent`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DetourEventName {
    /// The tip backs off from what it touched before a search.
    Retreat,
    /// A path was found and is being followed.
    Planned,
    /// No path from a start resting on a contact: the paper's law runs on.
    NoPathFromContact,
    /// No path from a free start: the run ends `unreachable`.
    NoPath,
    /// The path's end was reached.
    Reached,
    /// No progress toward a waypoint for 1.5 s: the arm is held.
    Held,
    /// A tip contact after the arm had been free.
    Contact,
    /// The tip force exceeded the detour's abort force.
    Force,
    /// A new link contact located by the observer: planned again.
    LinkContact,
    /// The observer's link-contact force rose past the detour's limit: the path was dropped.
    LinkForce,
}

/// One entry of summary.json's `detours`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DetourEntry {
    /// When (s).
    pub t: f64,
    /// What happened.
    pub event: DetourEventName,
    /// The tip then (m).
    pub x: f64,
    /// The tip then (m).
    pub y: f64,
    /// `planned`: waypoints after the shortcut.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub waypoints: Option<usize>,
    /// `planned`, `no_path_from_contact`: cells the search expanded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub expanded: Option<usize>,
    /// `planned`: the clearance the path keeps (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clearance: Option<f64>,
}

/// summary.json's `detours` (arm runs with `robot.arm.detour = "plan"`): how many detours
/// were planned, and every event of them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DetourLog {
    /// Detours begun (searches and retreats count one each time the deadlock monitor fired).
    pub started: u32,
    /// The most a run may begin (`robot.arm.detour_max`).
    pub max: u32,
    /// Every event, in time order.
    pub events: Vec<DetourEntry>,
}

/// summary.json's content.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// Termination cause.
    pub termination: Termination,
    /// When and why it ended.
    pub termination_detail: String,
    /// First time the convergence condition held (s).
    pub t_converged: Option<f64>,
    /// ‖x − x_D‖ at the end (m).
    pub final_distance: f64,
    /// Contact episodes.
    pub episodes: usize,
    /// Mode switches.
    pub mode_switches: u64,
    /// Peak penetration over plant substeps (m).
    pub max_penetration: f64,
    /// Peak true contact force over plant substeps (N).
    pub max_force: f64,
    /// Simulated time (s).
    pub sim_time: f64,
    /// Control steps taken.
    pub steps: u64,
    /// Wall time of the simulation (s); the only field that differs between identical runs.
    pub wall_time_s: f64,
    /// Seed of the noise stream.
    pub seed: u64,
    /// Contact detections while the true force was zero.
    pub false_triggers: u64,
    /// False triggers per armed free-mode sample with zero true force.
    pub false_trigger_rate: f64,
    /// False triggers per second of simulated time (1/s).
    pub false_triggers_per_s: f64,
    /// Mode switches at samples where the true force was zero (free-motion chatter).
    pub free_space_switches: u64,
    /// Time spent in contact mode while the true force was zero (s).
    pub spurious_contact_time: f64,
    /// Speed test of the exit guard.
    pub speed_test: SpeedTestChoice,
    /// Contact-loss policy.
    pub contact_recovery: RecoveryChoice,
    /// The stability monitor's one-line verdict (details in stability.json).
    pub stability: String,
    /// Arm runs: peak penetration of each link over plant substeps (m) — only the contacts
    /// the controller could not sense (the tip's is `max_penetration`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub link_max_penetration: Option<Vec<f64>>,
    /// Arm runs: every (link, obstacle) pair that touched without the sensor seeing it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub unsensed_contacts: Option<Vec<UnsensedContact>>,
    /// Arm runs: largest |q̇_j| (rad/s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_joint_rate: Option<f64>,
    /// Arm runs: touched points remembered at the end.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub touched_points: Option<usize>,
    /// Arm runs: the true arm's link lengths from the base (m), so that readers draw the links
    /// from the logged joint angles with the arm that moved (not the controller's model).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub link_lengths: Option<Vec<f64>>,
    /// Arm runs: the safety record, each peak against its limit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub safety: Option<Safety>,
    /// Arm runs with joint-space detours: what they did.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub detours: Option<DetourLog>,
    /// κ of the field in use (tuned when the scenario said `"auto"`).
    pub kappa: f64,
    /// The κ search (κ, spurious minima) when `kappa = "auto"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kappa_scans: Option<Vec<(f64, usize)>>,
    /// Field-learning experiment: points added to φ and κ after each re-tuning.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub learned: Option<serde_json::Value>,
    /// Gain conditions (23) that fail for the model stiffness (warnings).
    pub gain_warnings: Vec<String>,
    /// The resolved scenario, every default filled in. Written with its keys sorted (through
    /// a JSON value, as summary.json always wrote it) and read back as a typed [`Spec`].
    #[serde(with = "sorted_spec")]
    pub options: Spec,
}

/// summary.json's `options`: a [`Spec`] written through a `serde_json::Value`, whose object
/// keys are sorted, so that the file's bytes do not depend on the spec's field order.
mod sorted_spec {
    use super::Spec;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(spec: &Spec, s: S) -> Result<S::Ok, S::Error> {
        serde_json::to_value(spec)
            .map_err(serde::ser::Error::custom)?
            .serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Spec, D::Error> {
        Spec::deserialize(d)
    }
}

/// One value of a Lyapunov sequence.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Entry {
    /// Switch time (s).
    pub t: f64,
    /// Value.
    pub value: f64,
    /// Strictly below the previous entry of the same mode (true for the first).
    pub decreased: bool,
}

/// Checks at one exit against its hit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExitCheck {
    /// Episode (1-based).
    pub episode: usize,
    /// Hit time (s).
    pub t_hit: f64,
    /// Exit time (s).
    pub t_exit: f64,
    /// φ(x_h).
    pub phi_hit: f64,
    /// φ(x_e).
    pub phi_exit: f64,
    /// ‖ẋ(t_h)‖.
    pub speed_hit: f64,
    /// ‖ẋ(t_e)‖.
    pub speed_exit: f64,
    /// V_nc at the hit.
    pub v_nc_hit: f64,
    /// V_nc at the exit.
    pub v_nc_exit: f64,
    /// Prop. 5's conditions (φ and ‖x₂‖ lower at the exit).
    pub prop5_conditions: bool,
    /// V_nc(exit) < V_nc(hit).
    pub v_nc_decreased: bool,
    /// ‖ẋ_e‖/‖ẋ_h‖.
    pub speed_ratio: f64,
    /// Whether the ratio is below the strict bound.
    pub strict_bound_held: bool,
}

/// Prop. 6 between two successive hits.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HitPair {
    /// Earlier episode.
    pub from: usize,
    /// Later episode.
    pub to: usize,
    /// ‖x₂(t_k)‖/‖x₂(t_j)‖ with x₂ = ẋ at the hit.
    pub speed_ratio: f64,
    /// Below the strict bound.
    pub strict_bound_held: bool,
}

/// stability.json.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StabilityReport {
    /// V_nc at each free-mode entry.
    pub v_nc_entries: Vec<Entry>,
    /// V_c at each contact entry.
    pub v_c_entries: Vec<Entry>,
    /// Every V_nc entry below its predecessor (Theorem 4 for the free mode).
    pub v_nc_decreasing: bool,
    /// Every V_c entry below its predecessor (Theorem 4 for the contact mode).
    pub v_c_decreasing: bool,
    /// Per-exit checks.
    pub exits: Vec<ExitCheck>,
    /// Successive-hit checks (Prop. 6).
    pub successive_hits: Vec<HitPair>,
    /// The strict bound √(3λ/K)/(1 + √a).
    pub strict_bound: f64,
    /// P of (21) positive definite for these gains (checked at η = (1, 0); P's spectrum does
    /// not depend on the direction of η).
    pub p_positive_definite: bool,
    /// Theorem 4's sequence conditions both hold.
    pub theorem4_holds: bool,
    /// One-line verdict.
    pub verdict: String,
}
