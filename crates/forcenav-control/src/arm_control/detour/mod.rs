//! Joint-space detours round what the arm has touched: the answer to the link deadlock
//! (paper-notes §2.16f).
//!
//! What it is for: the tip's navigation function φ (4) knows nothing of the links. A link can
//! come to rest on an obstacle short of the goal while −∇φ keeps pulling the tip into a
//! configuration the links cannot take; the single degree of redundancy of (13)–(14) frees it
//! only sometimes (on the generated arm worlds most `stalled` runs end with a link on an
//! obstacle: paper-notes §2.16f). When the tip has made no progress in φ for [`DetourConfig::after`] seconds in
//! free mode, [`Detour`] searches a grid over the joint torus for a path from the present
//! configuration to one whose tip lies within a tolerance of x_D, keeping every link
//! [`DetourConfig::clearance`] away from every point the arm *knows* to be an obstacle: the
//! touched points of (14) (tip contacts and, with `sensing = "tip+torque"`, the link contacts
//! the momentum observer located) and the known map. The arm then follows that path at a
//! bounded speed of its fastest point; on a new contact (the supervisor enters contact mode,
//! or the observer reports a link contact) the detour is dropped, what was felt is
//! remembered, and the paper's law runs again until the next deadlock.
//!
//! What the arm knows is not all equally sure. The tip's touched points (a force sensor) and
//! the known map are walls. The link contacts the momentum observer located are walls in a
//! first search and costs in a second, made only when the first finds nothing: a located
//! point can lie centimetres off along the link (a contact held while the arm moves leaves a
//! trail of them), and a contact on the base link — whose position along it the torques
//! cannot tell — is stored as points along the whole link on the force's side. So the
//! "no path" verdict rests on the tip's touched points and the map alone. A retreat or
//! detour begun in contact is dropped when the tip force rises [`FORCE_ABORT`] above its
//! value at the start (not at [`FORCE_ABORT`], which a contact being left already exceeds); a
//! retreat dropped so is not tried again at the next detour. A link contact the observer
//! reports for [`LINK_HOLD_TIME`] in free mode starts a search too (the free law may press a
//! link deeper while φ still falls), and a path is dropped when the observer's link force
//! passes [`LINK_FORCE_ABORT`]. [`Detour::events`] logs what each detour did (summary.json's
//! `detours`).
//!
//! The parts, as a rigid-body library splits a model from its data: `grid.rs` is the fixed
//! description (the parameters and the joint grid's geometry), `search.rs` the A*'s scratch
//! workspace, `monitor.rs` the changing state (deadlock monitor, retreat, path follower, log)
//! and the stages of [`Detour::update`]. Each sample takes a [`DetourContext`] and returns a
//! [`DetourStep`] that the caller acts on.
//!
//! This is the free-space assumption of planning in unknown terrain (Stentz's D*; Koenig &
//! Likhachev's D* Lite): space not yet felt is free, and each contact refines the map. The
//! planner never reads obstacle geometry. Its "no path" is a statement about what the arm has
//! sensed — with a finite grid and clearance — which the run reports as `unreachable` with the
//! numbers it rests on.
//!
//! The grid: joint j gets `ceil(2π λ_j / step)` cells (no joint limits: each joint wraps), λ_j
//! the distance from joint j to the farthest point outboard of it (the sum of the outer link
//! lengths), so that one cell step of any joint moves no point of the arm by more than `step`.
//! A cell is free when every link segment, a capsule of [`DetourConfig::link_radius`], is at
//! least `clearance` from every known obstacle point (points already closer at the start may
//! not be approached further). Neighbours differ by one step in one joint; since
//! `clearance ≥ step / 2`, the motion between two free neighbours keeps every link at least
//! `clearance − step/2 ≥ 0` off every known point. The search is weighted A* (heuristic: the
//! tip's distance to the goal tolerance in steps, admissible since a step moves the tip at most
//! `step`; weight [`HEURISTIC_WEIGHT`]), then the path is shortcut greedily with segments
//! checked at least every `clearance` of point motion.
//!
//! What it is not: not a planner over the true world, not a proof of unreachability in the
//! world itself, and not part of the paper's law (`robot.arm.detour = "off"` is the paper's
//! arm, and `paper-robust` selects it). It is written for arms of at most three links (the
//! grid is n-dimensional; four links would need ~10⁹ cells).

use crate::arm::{ArmModel, MAX_LINKS};
use crate::field::KnownObstacle;
use crate::math::Vec2;

mod grid;
mod monitor;
mod search;
use super::TouchMemory;
use grid::JointGrid;
use monitor::DetourState;
use search::SearchWorkspace;

/// The most links a detour plans for (the grid has one dimension per joint).
pub const DETOUR_MAX_LINKS: usize = 3;

/// Sensed tip force (N) above which a detour or retreat is dropped for the paper's contact
/// law, or the rise above the force it began with when that exceeded
/// [`CONTACT_START_FORCE`]: 2 N, below fig12's contact peaks of 3 N and far below the 30 N
/// safety limit.
pub const FORCE_ABORT: f64 = 2.0;

/// Tip force (N) above which a retreat or detour counts as begun in contact (its abort limit
/// is then [`FORCE_ABORT`] above that force): 0.5 N, well above the sensor's noise and below
/// the contact law's desired force.
pub const CONTACT_START_FORCE: f64 = 0.5;

/// Estimated link-contact force (N) above which a detour being followed is dropped (or
/// [`LINK_FORCE_MARGIN`] above the force its chain of paths began with, if that was higher):
/// the path runs a link into something the search took for free or only for a cost (a link
/// pressed 5 mm into a wall carries ~50 N at the generated worlds' stiffness of 10⁴ N/m).
pub const LINK_FORCE_ABORT: f64 = 10.0;

/// Rise of the observer's link force (N) above its value when a chain of paths began that
/// drops the path when that value already exceeded [`LINK_FORCE_ABORT`]: the same 2 N as
/// [`FORCE_ABORT`].
pub const LINK_FORCE_MARGIN: f64 = 2.0;

/// How far a retreat backs the tip off (in grid steps): 2 steps (3 cm at the default step), as
/// much as a link's radius and clearance with room to spare.
pub const RETREAT_STEPS: f64 = 2.0;

/// The longest a retreat lasts (s): 2 s, over three times what [`RETREAT_STEPS`] steps take
/// at the default detour speed, so that only a retreat held back by something times out.
pub const RETREAT_TIMEOUT: f64 = 2.0;

/// Largest gap between two of the observer's link-contact reports (s) that still counts as
/// one run of reports: 50 ms, so that a short dropout of the reports (the observer's
/// persistence test restarting) does not restart the run.
pub const LINK_REPORT_GAP: f64 = 0.05;

/// How long the observer must keep reporting a link contact in free mode (s) before a search
/// starts round it: 1 s, longer than a graze (link 3's on fig12's Π) lasts.
pub const LINK_HOLD_TIME: f64 = 1.0;

/// How old a path must be (s) before a new link contact drops it for a replan: 0.25 s, so
/// that the contact the path was planned round, still being reported, does not replan it at
/// once.
pub const REPLAN_MIN_AGE: f64 = 0.25;

/// Relative fall of φ that counts as progress for the deadlock monitor: 1 %.
pub const PROGRESS_FRACTION: f64 = 0.01;

/// The goal tolerance of a search is at most this fraction of the tip's present distance to
/// x_D: a half, so that a detour always ends nearer the goal than it began.
pub const GOAL_TOL_FRACTION: f64 = 0.5;

/// The goal tolerance of a search is at least `step` divided by this: a third of a step, as
/// fine as the grid's tip positions are dense (three joints for two coordinates).
pub const GOAL_TOL_MIN_DIVISOR: f64 = 3.0;

/// The smallest clearance in grid steps (a half: the motion between two free neighbours then
/// keeps every link off every known point), and the clearance of the second search tier.
pub const CLEARANCE_MIN_STEPS: f64 = 0.5;

/// Distance to a waypoint (in grid steps of point motion) at which it counts as reached: 0.3,
/// well inside one cell.
pub const WAYPOINT_TOL_STEPS: f64 = 0.3;

/// Shrink of the distance to the waypoint (in grid steps) that counts as progress of the
/// follower: a fifth of a step.
pub const HELD_PROGRESS_STEPS: f64 = 0.2;

/// Time without progress toward a waypoint (s) after which the arm counts as held: 1.5 s, the
/// default time the monitor waits before a detour.
pub const HELD_TIME: f64 = 1.5;

/// Time constant (s) of the approach to the last waypoint: 0.3 s, a first-order approach
/// that does not overshoot the path's end yet does not drag out the detour's last stretch.
pub const LAST_WAYPOINT_TIME_CONSTANT: f64 = 0.3;

/// Distance to the nearest touched point (m) below which the retreat's direction away from it
/// is undefined (the sensed normal is used instead): 1 µm.
pub const RETREAT_MIN_DISTANCE: f64 = 1e-6;

/// Norm below which a direction (the sensed normal, a retreat's direction) counts as absent
/// rather than a unit vector: a half.
pub const UNIT_NORM_MIN: f64 = 0.5;

/// The fewest cells a joint's circle is cut into, however short the links outboard of it.
pub const MIN_CELLS_PER_JOINT: usize = 4;

/// Grid steps from a violating start within which the search may pass through cells no worse
/// than the start (the escape from a contact the arm rests on).
pub const ESCAPE_STEPS: f64 = 6.0;

/// How much worse than the start (m of violation) a cell within [`ESCAPE_STEPS`] of it may be:
/// 1 mm, a rounding margin far below the grid step, so that the escape approaches a contact by
/// no more than that.
pub const ESCAPE_SLACK: f64 = 1e-3;

/// How much nearer the soft blockers (m of violation) a shortcut segment may come than the
/// stretch of path it replaces: 1 mm, the same margin as [`ESCAPE_SLACK`].
pub const SOFT_SLACK: f64 = 1e-3;

/// Cost of a cell step into a configuration whose links lie fully on a soft blocker (an
/// observer's link contact), in steps, per `link_radius + clearance` of violation: large
/// enough that a path passes a soft blocker only when no path round it exists.
pub const SOFT_COST: f32 = 1000.0;

/// Weight of the heuristic of the weighted A*: 2 trades optimality (paths at most twice the
/// shortest) for far fewer expanded cells.
pub const HEURISTIC_WEIGHT: f32 = 2.0;

/// Points of the arm move at most this many clearances between two checks of a shortcut
/// segment: half a clearance, so that no blocker slips between two checked samples.
pub const SEGMENT_CHECK_CLEARANCES: f64 = 0.5;

/// Waypoints ahead of a kept one that the shortcut tries to reach in one straight segment.
pub const SHORTCUT_LOOKAHEAD: usize = 64;

/// Parameters of the joint-space detour (`robot.arm.detour_*` of a scenario).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DetourConfig {
    /// The navigation function's goal x_D (m): where the search ends (the field's goal).
    pub goal: Vec2,
    /// Time without progress in free mode before a detour is planned (s): φ not
    /// [`PROGRESS_FRACTION`] below its value at the last progress.
    pub after: f64,
    /// Grid resolution (m): the most any point of the arm moves in one cell step of a joint.
    pub step: f64,
    /// Clearance kept between a link's surface and a known obstacle point (m), ≥ `step / 2`.
    /// When no path exists with it, the search is repeated with `step / 2`.
    pub clearance: f64,
    /// Radius of the links as capsules (m): the arm's own body.
    pub link_radius: f64,
    /// Speed of the arm's fastest point while following a detour (m/s).
    pub speed: f64,
    /// Largest goal tolerance of the search (m): a detour ends with the tip within
    /// min(`goal_tol`, half the present distance to x_D), at least `step / 3`, of x_D; the paper's
    /// law then takes the tip the rest of the way.
    pub goal_tol: f64,
    /// Detours planned per run at most; after that the paper's law runs alone (and the run
    /// ends `stalled` if it stays held).
    pub max_detours: u32,
}

/// The defaults for an arm of the paper's size (0.8 m reach), and of a scenario's
/// `robot.arm.detour_*` keys: replan after 1.5 s without progress, 15 mm grid, 10 mm clearance
/// round 10 mm links, 5 cm/s, 3 cm goal tolerance, at most 24 detours. The goal is the origin:
/// set it to the field's ([`DetourConfig::example`]).
impl Default for DetourConfig {
    fn default() -> Self {
        DetourConfig {
            goal: Vec2::zeros(),
            after: 1.5,
            step: 0.015,
            clearance: 0.01,
            link_radius: 0.01,
            speed: 0.05,
            goal_tol: 0.03,
            max_detours: 24,
        }
    }
}

impl DetourConfig {
    /// The defaults ([`DetourConfig::default`]) with the goal `goal`.
    pub fn example(goal: Vec2) -> Self {
        DetourConfig {
            goal,
            ..DetourConfig::default()
        }
    }
}

/// Why a search found no path (the run's `unreachable` reason).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NoPath {
    /// Time of the search (s).
    pub t: f64,
    /// Cells expanded: the whole free component of the start.
    pub expanded: usize,
    /// Known obstacle points the links had to clear.
    pub points: usize,
    /// Clearance of the last search (m).
    pub clearance: f64,
    /// Goal tolerance of the search (m).
    pub goal_tol: f64,
    /// Grid step (m).
    pub step: f64,
}

/// What the detour is doing at a control sample ([`super::ArmStepInfo::detour`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum DetourPhase {
    /// Detours are off, or the paper's law is running.
    #[default]
    Idle,
    /// Following a planned path: θ̇_d is the path's, not (13)'s.
    Following,
}

/// What θ̇_d is at a control sample ([`DetourStep::command`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DetourCommand {
    /// The paper's law: θ̇_d of (13).
    Paper,
    /// A detour's joint rates θ̇_d (rad/s; the first n entries).
    Joints([f64; MAX_LINKS]),
    /// A retreat of the tip at this velocity (m/s): θ̇_d = J† ẋ, no null space.
    Tip(Vec2),
}

/// What one sample of [`Detour::update`] asks of the arm's controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DetourStep {
    /// What θ̇_d is.
    pub command: DetourCommand,
    /// A detour just ended or was dropped: ẋ_d of (12) must restart from the measured tip
    /// velocity.
    pub restart: bool,
    /// The detour was given up because the arm was held (no progress toward a waypoint): the
    /// controller may locate the contact that holds it and answer with
    /// [`Detour::request_replan`].
    pub held: bool,
}

impl DetourStep {
    /// `command`, nothing else asked.
    fn of(command: DetourCommand) -> Self {
        DetourStep {
            command,
            restart: false,
            held: false,
        }
    }
}

/// What the detour reads at a control sample ([`Detour::update`]).
#[derive(Clone, Copy, Debug)]
pub struct DetourContext<'a> {
    /// Time (s).
    pub t: f64,
    /// Joint angles θ (the arm's n).
    pub q: &'a [f64],
    /// The tip's position (m), from the controller's kinematics.
    pub tip: Vec2,
    /// φ(tip) of (4).
    pub phi: f64,
    /// Whether the supervisor is in contact mode.
    pub contact: bool,
    /// The supervisor's sensed normal η.
    pub eta: Vec2,
    /// ‖f‖ of the tip sensor (N).
    pub force: f64,
    /// The magnitude of the link-contact force the observer reported this sample (N; 0 for
    /// none).
    pub link_force: f64,
    /// That report stored a new point (in `links`).
    pub new_contact: bool,
    /// The controller's kinematics.
    pub kin: &'a ArmModel,
    /// The tip's touched points.
    pub touched: &'a TouchMemory,
    /// The link contacts the observer located.
    pub links: &'a [Vec2],
    /// The known map.
    pub known: &'a [KnownObstacle],
}

/// What happened to a detour at one instant: an entry of [`Detour::events`] (summary.json's
/// `detours` of an arm run).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DetourEvent {
    /// When (s).
    pub t: f64,
    /// The tip's position then (m).
    pub tip: Vec2,
    /// What happened.
    pub kind: DetourEventKind,
}

/// The kinds of [`DetourEvent`]: a detour begins with `Retreat` or `Planned` (or a search
/// that finds nothing) and ends with one of the others.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DetourEventKind {
    /// No progress for [`DetourConfig::after`] with the tip near a touched point: it backs off.
    Retreat,
    /// A path was found and is being followed.
    Planned {
        /// Waypoints after the shortcut (the start included).
        waypoints: usize,
        /// Cells the search expanded.
        expanded: usize,
        /// Clearance the path keeps (m) from the tip's touched points and the map.
        clearance: f64,
    },
    /// No path from a start resting on a contact (the escape rule's limit): no verdict, the
    /// paper's law runs on.
    NoPathFromContact {
        /// Cells the search expanded.
        expanded: usize,
    },
    /// No path from a free start: the verdict ([`Detour::verdict`]).
    NoPath,
    /// The path's end was reached.
    Reached,
    /// The arm made no progress toward a waypoint for [`HELD_TIME`]: held by something.
    Held,
    /// A tip contact after the arm had been free: the paper's contact law takes over.
    Contact,
    /// The tip force exceeded the abort force: [`FORCE_ABORT`], or that much above the force
    /// the retreat or path began with.
    Force,
    /// The observer located a new link contact: the path is planned again.
    LinkContact,
    /// The observer's link-contact force rose past [`LINK_FORCE_ABORT`]: the path is dropped.
    LinkForce,
}

/// The joint-space detour: deadlock monitor, planner and path follower (module doc), as its
/// fixed grid, the search's workspace and the changing state.
#[derive(Clone, Debug)]
pub struct Detour {
    /// The parameters and the grid's geometry (fixed).
    grid: JointGrid,
    /// The A*'s buffers (allocated at the first plan).
    work: SearchWorkspace,
    /// Monitor, retreat, follower and log.
    state: DetourState,
}

impl Detour {
    /// A detour for an arm with the links of `kinematics` (at most [`DETOUR_MAX_LINKS`]).
    /// The search grid is allocated at the first plan.
    ///
    /// # Panics
    /// If the arm has more than [`DETOUR_MAX_LINKS`] links, or a parameter is not positive
    /// and finite, or `clearance < step / 2`.
    pub fn new(kinematics: &ArmModel, cfg: DetourConfig) -> Self {
        Detour {
            grid: JointGrid::new(kinematics, cfg),
            work: SearchWorkspace::default(),
            state: DetourState::new(Vec::new()),
        }
    }

    /// The parameters.
    pub fn config(&self) -> &DetourConfig {
        &self.grid.cfg
    }

    /// Cells per joint of the search grid.
    pub fn dims(&self) -> &[usize] {
        &self.grid.dims[..self.grid.n]
    }

    /// Detours planned so far.
    pub fn detours(&self) -> u32 {
        self.state.detours
    }

    /// What the detours did, in time order.
    pub fn events(&self) -> &[DetourEvent] {
        &self.state.events
    }

    /// The search that found no path, once one has: the run ends `unreachable`.
    pub fn verdict(&self) -> Option<&NoPath> {
        self.state.verdict.as_ref()
    }

    /// What the detour is doing.
    pub fn phase(&self) -> DetourPhase {
        if self.state.following.is_some() || self.state.retreat.is_some() {
            DetourPhase::Following
        } else {
            DetourPhase::Idle
        }
    }

    /// Back to the state of a new run (the grid and the search's buffers kept).
    pub fn reset(&mut self) {
        let events = std::mem::take(&mut self.state.events);
        self.state = DetourState::new(events);
    }

    /// One control sample: what θ̇_d is — the paper's law, a detour's joint rates or a
    /// retreat's tip velocity — and whether ẋ_d restarts or the arm was found held.
    ///
    /// Stages: the tip-force abort; a retreat under way; the observer's link contacts; the
    /// path being followed; the deadlock monitor, which may begin a detour.
    pub fn update(&mut self, c: &DetourContext) -> DetourStep {
        if let Some(step) = self.abort_on_force(c) {
            return step;
        }
        if let Some(r) = self.state.retreat {
            return self.continue_retreat(r, c);
        }
        let mut replan = std::mem::take(&mut self.state.replan);
        replan |= self.watch_link_contact(c);
        if self.state.following.is_some() {
            match self.continue_following(c) {
                Some(step) => return step,
                None => replan = true,
            }
        }
        self.monitor(c, replan)
    }

    /// Asks for a new detour at the next sample: the answer to [`DetourStep::held`] once the
    /// contact that held the arm was located.
    pub fn request_replan(&mut self) {
        self.state.replan = true;
    }
}

#[cfg(test)]
mod tests {
    use super::search::{seg_dist, Found, SearchFailure, SearchQuery};
    use super::*;
    use crate::arm::{paper_3r, paper_3r_start};
    use crate::math::vec2;

    /// One search of `d` from `q` round the touched points `touched` and link contacts
    /// `links` (soft with `soft`), no map.
    #[allow(clippy::too_many_arguments)]
    fn plan(
        d: &mut Detour,
        q: &[f64],
        kin: &ArmModel,
        touched: &[Vec2],
        links: &[Vec2],
        clearance: f64,
        tol: f64,
        soft: bool,
    ) -> Result<Found, SearchFailure> {
        let query = SearchQuery {
            t: 0.0,
            q,
            kin,
            touched,
            links,
            known: &[],
            clearance,
            tol,
            soft_links: soft,
        };
        d.work.plan(&d.grid, &query)
    }

    /// The context of a sample at `t` with the tip at `q`'s, in free mode, no force, no link
    /// contact, nothing touched or known.
    fn context<'a>(
        t: f64,
        q: &'a [f64],
        kin: &'a ArmModel,
        touched: &'a TouchMemory,
    ) -> DetourContext<'a> {
        DetourContext {
            t,
            q,
            tip: kin.tip_position(q),
            phi: 1.0,
            contact: false,
            eta: Vec2::zeros(),
            force: 0.0,
            link_force: 0.0,
            new_contact: false,
            kin,
            touched,
            links: &[],
            known: &[],
        }
    }

    /// A wall of touched points between the start and the goal that the straight tip path
    /// crosses: the planned path reaches the goal tolerance and every waypoint (and every
    /// point between waypoints, sampled at 1 mm) keeps the links off every touched point.
    #[test]
    fn a_planned_detour_reaches_the_goal_and_keeps_the_links_off_the_touched_points() {
        let kin = paper_3r();
        let q0 = paper_3r_start();
        let goal = vec2(0.375, 0.6);
        let mut d = Detour::new(&kin, DetourConfig::example(goal));
        // A wall of points 5 mm apart along y = 0.45 from x = 0.35 to 0.65.
        let wall: Vec<Vec2> = (0..=60)
            .map(|k| vec2(0.35 + 0.005 * k as f64, 0.45))
            .collect();
        let (path, _) =
            plan(&mut d, &q0, &kin, &wall, &[], 0.01, 0.03, false).expect("a path round the wall");
        let end = path.last().unwrap();
        assert!((kin.tip_position(&end[..3]) - goal).norm() <= 0.03);
        let mut joints = [Vec2::zeros(); 4];
        for w in path.windows(2) {
            for k in 0..=200 {
                let s = k as f64 / 200.0;
                let q: Vec<f64> = (0..3).map(|j| w[0][j] + s * (w[1][j] - w[0][j])).collect();
                kin.joint_positions_into(&q, &mut joints);
                for p in &wall {
                    for j in 0..3 {
                        assert!(
                            seg_dist(joints[j], joints[j + 1], *p) > 0.01,
                            "link {j} within its radius of {p:?}"
                        );
                    }
                }
            }
        }
    }

    /// A goal walled in all round by touched points: no path, with the whole free component
    /// expanded.
    #[test]
    fn a_goal_ringed_by_touched_points_has_no_path() {
        let kin = paper_3r();
        let q0 = paper_3r_start();
        let goal = vec2(0.375, 0.6);
        let mut d = Detour::new(&kin, DetourConfig::example(goal));
        let ring = ring(goal);
        let e = plan(&mut d, &q0, &kin, &ring, &[], 0.0075, 0.03, false)
            .expect_err("the ring closes the goal");
        assert!(e.no_path.expanded > 1000);
        assert!(!e.start_violates);
    }

    /// 200 points on a 6 cm circle round `goal`.
    fn ring(goal: Vec2) -> Vec<Vec2> {
        (0..200)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / 200.0;
                goal + vec2(a.cos(), a.sin()) * 0.06
            })
            .collect()
    }

    /// One sample of `d.update` with the tip at `q`'s, φ = 1, free space known.
    #[allow(clippy::too_many_arguments)]
    fn sample(
        d: &mut Detour,
        kin: &ArmModel,
        t: f64,
        q: &[f64],
        contact: bool,
        eta: Vec2,
        force: f64,
        touched: &TouchMemory,
        links: &[Vec2],
    ) -> DetourCommand {
        let c = DetourContext {
            contact,
            eta,
            force,
            links,
            ..context(t, q, kin, touched)
        };
        d.update(&c).command
    }

    /// The observer's link contacts may lie off along the link: a ring of them round the goal
    /// (and nothing the tip touched) does not end the run `unreachable` — the second search
    /// treats them as costs and plans a path.
    #[test]
    fn a_goal_ringed_by_link_contacts_alone_gets_a_path_and_no_verdict() {
        let kin = paper_3r();
        let q0 = paper_3r_start();
        let goal = vec2(0.375, 0.6);
        let mut d = Detour::new(&kin, DetourConfig::example(goal));
        let ring = ring(goal);
        let touched = TouchMemory::new(0.005, 1000, 0.05);
        let z = Vec2::zeros();
        assert_eq!(
            sample(&mut d, &kin, 0.0, &q0, false, z, 0.0, &touched, &ring),
            DetourCommand::Paper
        );
        let cmd = sample(&mut d, &kin, 2.0, &q0, false, z, 0.0, &touched, &ring);
        assert!(matches!(cmd, DetourCommand::Joints(_)), "{cmd:?}");
        assert!(d.verdict().is_none());
        assert!(matches!(
            d.events().last().map(|e| e.kind),
            Some(DetourEventKind::Planned { .. })
        ));
        // The same ring as touched points (walls): the verdict.
        let mut d = Detour::new(&kin, DetourConfig::example(goal));
        let mut walls = TouchMemory::new(0.001, 1000, 0.05);
        for p in &ring {
            walls.insert(*p);
        }
        sample(&mut d, &kin, 0.0, &q0, false, z, 0.0, &walls, &[]);
        sample(&mut d, &kin, 2.0, &q0, false, z, 0.0, &walls, &[]);
        assert!(d.verdict().is_some());
        assert_eq!(d.events().last().unwrap().kind, DetourEventKind::NoPath);
    }

    /// Regression: a retreat begun in contact started with the contact's force (≈ f_d = 3 N
    /// and more) and was dropped at the next sample by the fixed 2 N abort, so a generated arm
    /// world could use up its detours on retreats that ended 1 ms after they began and end
    /// `stalled` (docs/paper-notes.md §2.16g). Now only a rise of 2 N above the force at the start drops it, and a retreat
    /// dropped so is skipped at the next detour.
    #[test]
    fn a_retreat_begun_in_contact_is_not_dropped_for_the_force_of_the_contact_it_leaves() {
        let kin = paper_3r();
        let q0 = paper_3r_start();
        let tip = kin.tip_position(&q0);
        let mut d = Detour::new(&kin, DetourConfig::example(vec2(0.375, 0.6)));
        let mut touched = TouchMemory::new(0.005, 1000, 0.05);
        touched.insert(tip + vec2(0.0, 0.002));
        let eta = vec2(0.0, 1.0);
        sample(&mut d, &kin, 0.0, &q0, true, eta, 3.0, &touched, &[]);
        let cmd = sample(&mut d, &kin, 2.0, &q0, true, eta, 3.0, &touched, &[]);
        let speed = d.config().speed;
        assert_eq!(
            cmd,
            DetourCommand::Tip(-eta * speed),
            "a retreat against the normal"
        );
        let cmd = sample(&mut d, &kin, 2.001, &q0, true, eta, 4.5, &touched, &[]);
        assert_eq!(
            cmd,
            DetourCommand::Tip(-eta * speed),
            "4.5 N is within 2 N of the 3 N it began with"
        );
        let cmd = sample(&mut d, &kin, 2.002, &q0, true, eta, 5.5, &touched, &[]);
        assert_eq!(cmd, DetourCommand::Paper, "5.5 N is 2.5 N above the start");
        assert_eq!(d.events().last().unwrap().kind, DetourEventKind::Force);
        // The next detour plans at once instead of retreating again.
        sample(&mut d, &kin, 4.0, &q0, true, eta, 3.0, &touched, &[]);
        let last = d.events().last().unwrap().kind;
        assert!(
            !matches!(last, DetourEventKind::Retreat),
            "retreated again: {last:?}"
        );
    }

    /// Regression: the escape rule (a start resting on a touched point may pass through cells
    /// no worse than it within 6 grid steps) counted the path's cost, which includes the soft
    /// link contacts' penalty; from a start lying on both, every neighbour cost more than 6
    /// and the search expanded one cell, detour after detour until the run ended `stalled`
    /// (docs/paper-notes.md §2.16g).
    #[test]
    fn the_escape_from_a_start_on_a_link_contact_counts_grid_steps_not_the_soft_penalty() {
        let kin = paper_3r();
        let q0 = paper_3r_start();
        let goal = vec2(0.375, 0.6);
        let mut d = Detour::new(&kin, DetourConfig::example(goal));
        let mut o = [Vec2::zeros(); 4];
        kin.joint_positions_into(&q0, &mut o);
        let mid = (o[1] + o[2]) * 0.5;
        let normal = {
            let u = (o[2] - o[1]).normalize();
            vec2(-u.y, u.x)
        };
        // A touched point 12 mm off link 2 (inside its 20 mm threshold), and link contacts on it.
        let touched = [mid + normal * 0.012];
        let links: Vec<Vec2> = (0..5)
            .map(|k| o[1] + (o[2] - o[1]) * (0.3 + 0.1 * k as f64) - normal * 0.011)
            .collect();
        let (path, expanded) = plan(&mut d, &q0, &kin, &touched, &links, 0.01, 0.03, true)
            .expect("the start escapes its contacts");
        assert!(expanded > 1);
        assert!((kin.tip_position(&path.last().unwrap()[..3]) - goal).norm() <= 0.03);
    }

    /// A link pressed on something while the free law still makes progress (φ falling): no
    /// deadlock, so the monitor never fires, and the link can be squeezed into a wall near the
    /// base until the run ends `unsafe` (docs/paper-notes.md §2.16g). The observer's reports
    /// for 1 s start a search.
    #[test]
    fn a_link_contact_reported_for_a_second_in_free_mode_starts_a_search() {
        let kin = paper_3r();
        let q0 = paper_3r_start();
        let mut d = Detour::new(&kin, DetourConfig::example(vec2(0.375, 0.6)));
        let touched = TouchMemory::new(0.005, 1000, 0.05);
        let mut first = None;
        for k in 0..=150 {
            let t = 0.01 * k as f64;
            // φ falls 2 % per sample: progress all along.
            let c = DetourContext {
                phi: 0.98f64.powi(k),
                link_force: 5.0,
                ..context(t, &q0, &kin, &touched)
            };
            let cmd = d.update(&c).command;
            if cmd != DetourCommand::Paper && first.is_none() {
                first = Some(t);
            }
        }
        let t = first.expect("a search started");
        assert!((1.0..1.05).contains(&t), "started at {t} s");
        // Without the reports, the same samples start nothing.
        let mut d = Detour::new(&kin, DetourConfig::example(vec2(0.375, 0.6)));
        for k in 0..=150 {
            let c = DetourContext {
                phi: 0.98f64.powi(k),
                ..context(0.01 * k as f64, &q0, &kin, &touched)
            };
            assert_eq!(d.update(&c).command, DetourCommand::Paper);
        }
    }

    /// A path that presses a link on something (the observer's force past 10 N) is dropped.
    #[test]
    fn a_detour_that_presses_a_link_past_ten_newtons_is_dropped() {
        let kin = paper_3r();
        let q0 = paper_3r_start();
        let mut d = Detour::new(&kin, DetourConfig::example(vec2(0.375, 0.6)));
        let touched = TouchMemory::new(0.005, 1000, 0.05);
        let z = Vec2::zeros();
        sample(&mut d, &kin, 0.0, &q0, false, z, 0.0, &touched, &[]);
        let cmd = sample(&mut d, &kin, 2.0, &q0, false, z, 0.0, &touched, &[]);
        assert!(matches!(cmd, DetourCommand::Joints(_)), "{cmd:?}");
        let pressed = |t: f64, link_force: f64| DetourContext {
            link_force,
            ..context(t, &q0, &kin, &touched)
        };
        let step = d.update(&pressed(2.001, 9.0));
        assert!(matches!(step.command, DetourCommand::Joints(_)), "{step:?}");
        let step = d.update(&pressed(2.002, 11.0));
        assert_eq!(step.command, DetourCommand::Paper);
        assert!(step.restart && !step.held);
        assert_eq!(d.events().last().unwrap().kind, DetourEventKind::LinkForce);
    }

    /// An arm that does not move along its path is held: after [`HELD_TIME`] without progress
    /// toward the waypoint the step says so (and restarts ẋ_d), once; the caller's answer,
    /// [`Detour::request_replan`], plans again at the next sample.
    #[test]
    fn a_held_arm_is_reported_once_and_a_requested_replan_plans_again() {
        let kin = paper_3r();
        let q0 = paper_3r_start();
        let mut d = Detour::new(&kin, DetourConfig::example(vec2(0.375, 0.6)));
        let touched = TouchMemory::new(0.005, 1000, 0.05);
        d.update(&context(0.0, &q0, &kin, &touched));
        let step = d.update(&context(2.0, &q0, &kin, &touched));
        assert!(matches!(step.command, DetourCommand::Joints(_)), "{step:?}");
        let mut held = Vec::new();
        for k in 1..=2000 {
            let t = 2.0 + 1e-3 * k as f64;
            let step = d.update(&context(t, &q0, &kin, &touched));
            if step.held {
                assert!(step.restart);
                assert_eq!(step.command, DetourCommand::Paper);
                held.push(t);
            }
        }
        assert_eq!(held.len(), 1, "held at {held:?}");
        assert!(
            (held[0] - 2.0 - HELD_TIME).abs() < 2e-3,
            "held at {} s",
            held[0]
        );
        assert_eq!(d.phase(), DetourPhase::Idle);
        assert!(d.events().iter().any(|e| e.kind == DetourEventKind::Held));
        assert_eq!(d.detours(), 1);
        d.request_replan();
        let step = d.update(&context(4.5, &q0, &kin, &touched));
        assert!(matches!(step.command, DetourCommand::Joints(_)), "{step:?}");
        assert_eq!(d.detours(), 2);
        assert_eq!(d.phase(), DetourPhase::Following);
    }
}
