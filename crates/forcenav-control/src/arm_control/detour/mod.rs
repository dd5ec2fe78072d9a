//! Joint-space detours round what the arm has touched: the answer to the link deadlock
//! (issue 16; paper-notes §2.16f).
//!
//! What it is for: the tip's navigation function φ (4) knows nothing of the links. A link can
//! come to rest on an obstacle short of the goal while −∇φ keeps pulling the tip into a
//! configuration the links cannot take; the single degree of redundancy of (13)–(14) frees it
//! only sometimes (measured on the arm mix: 91 of 300 worlds `stalled`, most with a link on an
//! obstacle). When the tip has made no progress in φ for [`DetourConfig::after`] seconds in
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
//! detour begun in contact is dropped when the tip force rises 2 N above its value at the
//! start (not at 2 N, which a contact being left already exceeds); a retreat dropped so is
//! not tried again at the next detour. A link contact the observer reports for 1 s in free
//! mode starts a search too (the free law may press a link deeper while φ still falls), and a
//! path is dropped when the observer's link force passes [`LINK_FORCE_ABORT`].
//! [`Detour::events`] logs what each detour did (summary.json's `detours`).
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
//! `step`; weight 2), then the path is shortcut greedily with segments checked at least every
//! `clearance` of point motion.
//!
//! What it is not: not a planner over the true world, not a proof of unreachability in the
//! world itself, and not part of the paper's law (`robot.arm.detour = "off"` is the paper's
//! arm, and `paper-robust` selects it). It is written for arms of at most three links (the
//! grid is n-dimensional; four links would need ~10⁹ cells).

use crate::arm::{ArmModel, MAX_LINKS};
use crate::field::KnownObstacle;
use crate::math::Vec2;

mod search;
use super::TouchMemory;
use search::Blocker;

/// Sensed tip force (N) above which a detour or retreat is dropped for the paper's contact
/// law (fig12's contacts peak at 3 N; the limit of issue 16 is 30 N).
const FORCE_ABORT: f64 = 2.0;

/// Estimated link-contact force (N) above which a detour being followed is dropped (or 2 N
/// above the force its chain of paths began with, if that was higher): the path runs a link
/// into something the search took for free or only for a cost (a link pressed 5 mm into a
/// wall carries ~50 N at the generated worlds' stiffness of 10⁴ N/m).
pub const LINK_FORCE_ABORT: f64 = 10.0;

/// The most links a detour plans for (the grid has one dimension per joint).
pub const DETOUR_MAX_LINKS: usize = 3;

/// Parameters of the joint-space detour (`robot.arm.detour_*` of a scenario).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DetourConfig {
    /// The navigation function's goal x_D (m): where the search ends (the field's goal).
    pub goal: Vec2,
    /// Time without progress in free mode before a detour is planned (s): φ not 1 % below its
    /// value at the last progress.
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

impl DetourConfig {
    /// The defaults for an arm of the paper's size (0.8 m reach): replan after 1.5 s without
    /// progress, 15 mm grid, 10 mm clearance round 10 mm links, 5 cm/s, 3 cm goal tolerance,
    /// at most 24 detours.
    pub fn example(goal: Vec2) -> Self {
        DetourConfig {
            goal,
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

/// What θ̇_d is at a control sample ([`Detour::update`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DetourCommand {
    /// The paper's law: θ̇_d of (13).
    Paper,
    /// A detour's joint rates (written into `qd_des`).
    Joints,
    /// A retreat of the tip at the velocity written into `tip_v` (θ̇_d = J† ẋ, no null space).
    Tip,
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
    /// The arm made no progress toward a waypoint for 1.5 s: held by something.
    Held,
    /// A tip contact after the arm had been free: the paper's contact law takes over.
    Contact,
    /// The tip force exceeded the abort force: 2 N, or 2 N above the force the retreat or
    /// path began with.
    Force,
    /// The observer located a new link contact: the path is planned again.
    LinkContact,
    /// The observer's link-contact force rose past [`LINK_FORCE_ABORT`]: the path is dropped.
    LinkForce,
}

/// A retreat of the tip before a search.
#[derive(Clone, Copy, Debug)]
struct Retreat {
    dir: Vec2,
    from: Vec2,
    t0: f64,
    /// The tip force when it began (N).
    f0: f64,
}

/// The nearest point of `touched` within `r` of `p`: (distance, point); (∞, p) when there is
/// none. The memory's own grid query: O(1) per sample, whatever the number of points.
fn nearest(p: Vec2, touched: &TouchMemory, r: f64) -> (f64, Vec2) {
    let mut best = (f64::INFINITY, p);
    touched.for_each_within(p, r, |x| {
        let d = (x - p).norm();
        if d < best.0 {
            best = (d, x);
        }
    });
    best
}

/// A planned path being followed.
#[derive(Clone, Debug)]
struct Following {
    waypoints: Vec<[f64; MAX_LINKS]>,
    k: usize,
    t_advance: f64,
    /// When the path was planned (s).
    t_plan: f64,
    /// Smallest distance to the current waypoint so far.
    best: f64,
    /// Whether the arm has been in free mode since the detour began.
    left_contact: bool,
    /// The tip force when it began (N).
    f0: f64,
    /// The observer's link-contact force when it began (N; 0 for none).
    lf0: f64,
}

/// The joint-space detour: deadlock monitor, planner and path follower (module doc).
#[derive(Clone, Debug)]
pub struct Detour {
    cfg: DetourConfig,
    n: usize,
    lever: [f64; MAX_LINKS],
    dims: [usize; MAX_LINKS],
    delta: [f64; MAX_LINKS],
    /// Per cell: 0 unknown, 1 free, 2 blocked, | 4 closed (A*).
    cells: Vec<u8>,
    /// Per cell: its violation ([`Detour::pen`]) of the hard blockers, NaN until computed.
    pens: Vec<f32>,
    /// Per cell: its violation of the soft blockers (the observer's link contacts).
    softs: Vec<f32>,
    /// Largest blocker threshold of the present search (m).
    rmax: f64,
    /// The violation at the start of the present search (m).
    start_pen: f64,
    /// The start of the present search.
    q0: [f64; MAX_LINKS],
    g: Vec<f32>,
    /// Per cell: the neighbour direction it was reached by (2·joint + sign), 255 = start.
    parent: Vec<u8>,
    touched_cells: Vec<u32>,
    blockers: Vec<Blocker>,
    following: Option<Following>,
    retreat: Option<Retreat>,
    t_ref: f64,
    phi_ref: f64,
    x_ref: Vec2,
    /// When a located link contact last started a search (s).
    t_contact_plan: f64,
    /// Start of the present run of link-contact reports, and the last report (s).
    t_held: f64,
    t_seen: f64,
    detours: u32,
    verdict: Option<NoPath>,
    /// Set when a detour ended or was dropped: the robot restarts ẋ_d from the measured ẋ.
    restart: bool,
    stuck: bool,
    replan: bool,
    events: Vec<DetourEvent>,
    /// The last retreat was dropped for the force it raised: plan without one next time.
    skip_retreat: bool,
    /// The link force a path dropped for a new link contact began with, for its replan.
    carry_lf0: Option<f64>,
}

impl Detour {
    /// A detour for an arm with the links of `kinematics` (at most [`DETOUR_MAX_LINKS`]).
    /// The search grid is allocated at the first plan.
    ///
    /// # Panics
    /// If the arm has more than [`DETOUR_MAX_LINKS`] links, or a parameter is not positive
    /// and finite, or `clearance < step / 2`.
    pub fn new(kinematics: &ArmModel, cfg: DetourConfig) -> Self {
        let n = kinematics.n_links();
        assert!(n <= DETOUR_MAX_LINKS, "a detour plans for at most 3 links");
        for (name, v) in [
            ("after", cfg.after),
            ("step", cfg.step),
            ("clearance", cfg.clearance),
            ("link_radius", cfg.link_radius),
            ("speed", cfg.speed),
            ("goal_tol", cfg.goal_tol),
        ] {
            assert!(v.is_finite() && v > 0.0, "{name} = {v} must be positive");
        }
        assert!(cfg.clearance >= 0.5 * cfg.step, "clearance < step / 2");
        let mut lever = [0.0; MAX_LINKS];
        let mut dims = [1usize; MAX_LINKS];
        let mut delta = [0.0; MAX_LINKS];
        for j in 0..n {
            lever[j] = kinematics.links()[j..n].iter().map(|l| l.length).sum();
            dims[j] = ((std::f64::consts::TAU * lever[j] / cfg.step).ceil() as usize).max(4);
            delta[j] = std::f64::consts::TAU / dims[j] as f64;
        }
        Detour {
            cfg,
            n,
            lever,
            dims,
            delta,
            cells: Vec::new(),
            pens: Vec::new(),
            softs: Vec::new(),
            rmax: 0.0,
            start_pen: 0.0,
            q0: [0.0; MAX_LINKS],
            g: Vec::new(),
            parent: Vec::new(),
            touched_cells: Vec::new(),
            blockers: Vec::new(),
            following: None,
            retreat: None,
            t_ref: 0.0,
            phi_ref: f64::INFINITY,
            x_ref: Vec2::zeros(),
            t_contact_plan: f64::NEG_INFINITY,
            t_held: f64::NAN,
            t_seen: f64::NEG_INFINITY,
            detours: 0,
            verdict: None,
            restart: false,
            stuck: false,
            replan: false,
            events: Vec::new(),
            skip_retreat: false,
            carry_lf0: None,
        }
    }

    /// The parameters.
    pub fn config(&self) -> &DetourConfig {
        &self.cfg
    }

    /// Cells per joint of the search grid.
    pub fn dims(&self) -> &[usize] {
        &self.dims[..self.n]
    }

    /// Detours planned so far.
    pub fn detours(&self) -> u32 {
        self.detours
    }

    /// What the detours did, in time order.
    pub fn events(&self) -> &[DetourEvent] {
        &self.events
    }

    fn log(&mut self, t: f64, tip: Vec2, kind: DetourEventKind) {
        self.events.push(DetourEvent { t, tip, kind });
    }

    /// The search that found no path, once one has: the run ends `unreachable`.
    pub fn verdict(&self) -> Option<&NoPath> {
        self.verdict.as_ref()
    }

    /// What the detour is doing.
    pub fn phase(&self) -> DetourPhase {
        if self.following.is_some() || self.retreat.is_some() {
            DetourPhase::Following
        } else {
            DetourPhase::Idle
        }
    }

    /// Whether ẋ_d must restart from the measured velocity (a detour just ended), clearing
    /// the flag.
    pub fn take_restart(&mut self) -> bool {
        std::mem::take(&mut self.restart)
    }

    /// Back to the state of a new run.
    pub fn reset(&mut self) {
        self.following = None;
        self.retreat = None;
        self.t_ref = 0.0;
        self.phi_ref = f64::INFINITY;
        self.t_contact_plan = f64::NEG_INFINITY;
        self.t_held = f64::NAN;
        self.t_seen = f64::NEG_INFINITY;
        self.detours = 0;
        self.verdict = None;
        self.restart = false;
        self.stuck = false;
        self.replan = false;
        self.events.clear();
        self.skip_retreat = false;
        self.carry_lf0 = None;
    }

    /// One control sample. `contact`: the supervisor is in contact mode; `eta`: its sensed
    /// normal; `force`: ‖f‖ of the tip sensor; `link_force`: the magnitude of the link contact
    /// force the observer reported this sample (N; 0 for none); `new_contact`: that report
    /// stored a new point (in `links`). Returns what θ̇_d is: the paper's law, a
    /// detour's joint rates (written into `qd_des`), or a retreat's tip velocity (written
    /// into `tip_v`).
    #[allow(clippy::too_many_arguments)]
    pub fn update(
        &mut self,
        t: f64,
        q: &[f64],
        tip: Vec2,
        phi: f64,
        contact: bool,
        eta: Vec2,
        force: f64,
        link_force: f64,
        new_contact: bool,
        kin: &ArmModel,
        touched: &TouchMemory,
        links: &[Vec2],
        known: &[KnownObstacle],
        qd_des: &mut [f64],
        tip_v: &mut Vec2,
    ) -> DetourCommand {
        // A detour presses the tip on something (its path runs along or into a surface the
        // touched points only sample): the paper's contact law takes over.
        // A retreat or detour begun in contact starts with the contact's force (the contact
        // law regulates it near f_d): only a rise of FORCE_ABORT above that counts.
        let f0 = self
            .retreat
            .map(|r| r.f0)
            .or(self.following.as_ref().map(|f| f.f0));
        let limit = |f0: f64| {
            if f0 > 0.5 {
                f0 + FORCE_ABORT
            } else {
                FORCE_ABORT
            }
        };
        if f0.is_some_and(|f0| force > limit(f0)) {
            self.log(t, tip, DetourEventKind::Force);
            // A retreat pressed the tip harder (a corner, or a link held): the next detour
            // plans without one.
            self.skip_retreat = self.retreat.is_some();
            self.following = None;
            self.retreat = None;
            self.restart = true;
            self.reset_progress(t, tip, phi);
            return DetourCommand::Paper;
        }
        let base = self.cfg.link_radius + self.cfg.clearance;
        if let Some(r) = self.retreat {
            let done = (tip - r.from).norm() >= 2.0 * self.cfg.step
                || t - r.t0 > 2.0
                || nearest(tip, touched, base).0 >= base;
            if !done {
                *tip_v = r.dir * self.cfg.speed;
                return DetourCommand::Tip;
            }
            self.retreat = None;
            return self.plan_and_follow(
                t, q, tip, contact, force, link_force, kin, touched, links, known, qd_des,
            );
        }
        let mut replan = std::mem::take(&mut self.replan);
        let link_contact = link_force > 0.0;
        // A link contact the observer keeps reporting for 1 s while the paper's law runs in
        // free mode: the law cannot see it (a link pressing on it, short of a deadlock, can
        // only press deeper — measured: links pressed 5 mm into a wall near the base while
        // the tip still made progress, the run ending `unsafe`); search round it, at most once
        // per `after` s. (A graze, as link 3's on fig12's Π, is reported for less.)
        if link_contact && !contact {
            if !self.t_held.is_finite() || t - self.t_seen > 0.05 {
                self.t_held = t;
            }
            self.t_seen = t;
        }
        if link_contact
            && !contact
            && self.following.is_none()
            && t - self.t_held >= 1.0
            && t - self.t_contact_plan >= self.cfg.after
        {
            self.t_contact_plan = t;
            replan = true;
        }
        if let Some(f) = self.following.as_mut() {
            // A detour planned in contact mode runs on while that contact is being left; a
            // contact after the arm was free again ends it.
            if !contact {
                f.left_contact = true;
            }
            if contact && f.left_contact {
                self.following = None;
                self.log(t, tip, DetourEventKind::Contact);
                self.restart = true;
                self.reset_progress(t, tip, phi);
                return DetourCommand::Paper;
            }
            if link_force > LINK_FORCE_ABORT.max(f.lf0 + 2.0) {
                // Pressing a link on something: stop; the next detour starts from the monitor
                // (no progress) or from the link contact held for 1 s, not at once.
                self.following = None;
                self.log(t, tip, DetourEventKind::LinkForce);
                self.restart = true;
                self.reset_progress(t, tip, phi);
                return DetourCommand::Paper;
            }
            if new_contact && t - f.t_plan >= 0.25 {
                // The replan keeps the link force this chain of paths began with.
                self.carry_lf0 = Some(f.lf0);
                self.following = None;
                self.log(t, tip, DetourEventKind::LinkContact);
                replan = true;
            } else if self.follow(t, q, kin, qd_des) {
                return DetourCommand::Joints;
            } else {
                let kind = if self.stuck {
                    DetourEventKind::Held
                } else {
                    DetourEventKind::Reached
                };
                self.log(t, tip, kind);
                // Done or stuck: the paper's law again.
                self.restart = true;
                self.reset_progress(t, tip, phi);
                return DetourCommand::Paper;
            }
        }
        // Progress: φ 1 % below its reference, or the tip out of a ball of radius `step`
        // round where it was then.
        if !self.phi_ref.is_finite()
            || phi < self.phi_ref - 0.01 * self.phi_ref.abs()
            || (tip - self.x_ref).norm() > self.cfg.step
        {
            self.reset_progress(t, tip, phi);
        }
        if self.verdict.is_some()
            || self.detours >= self.cfg.max_detours
            || (!replan && t - self.t_ref < self.cfg.after)
        {
            if replan {
                self.restart = true;
            }
            return DetourCommand::Paper;
        }
        self.detours += 1;
        self.reset_progress(t, tip, phi);
        // The tip resting on (or near) what it touched: a point obstacle has no inside, so the
        // search could lead the tip through the surface. Retreat first, against the sensed
        // normal (in contact) or away from the nearest touched point, until the tip is
        // `link_radius + clearance` off every touched point (3 cm or 2 s at most).
        let (near_d, near_p) = nearest(tip, touched, base);
        if near_d < base && !std::mem::take(&mut self.skip_retreat) {
            let away = if near_d > 1e-6 {
                (tip - near_p) / near_d
            } else {
                -eta
            };
            let dir = if contact && eta.norm() > 0.5 {
                -eta
            } else {
                away
            };
            if dir.iter().all(|x| x.is_finite()) && dir.norm() > 0.5 {
                self.log(t, tip, DetourEventKind::Retreat);
                self.retreat = Some(Retreat {
                    dir: dir / dir.norm(),
                    from: tip,
                    t0: t,
                    f0: force,
                });
                *tip_v = dir / dir.norm() * self.cfg.speed;
                return DetourCommand::Tip;
            }
        }
        self.plan_and_follow(
            t, q, tip, contact, force, link_force, kin, touched, links, known, qd_des,
        )
    }

    /// Plans from `q` (retrying with half a step's clearance) and starts following, or sets
    /// the verdict.
    #[allow(clippy::too_many_arguments)]
    fn plan_and_follow(
        &mut self,
        t: f64,
        q: &[f64],
        tip: Vec2,
        contact: bool,
        force: f64,
        link_force: f64,
        kin: &ArmModel,
        touched: &TouchMemory,
        links: &[Vec2],
        known: &[KnownObstacle],
        qd_des: &mut [f64],
    ) -> DetourCommand {
        let dist = (tip - self.cfg.goal).norm();
        // At least a third of a step: the tip positions of the grid's cells are far denser
        // than its step (three joints for two coordinates), and a deadlock 1 cm short of the
        // goal (a link on an obstacle at the edge of reach) needs a detour as much as one
        // farther away.
        let tol = (0.5 * dist).min(self.cfg.goal_tol).max(self.cfg.step / 3.0);
        if dist <= tol {
            return DetourCommand::Paper;
        }
        let (c, half) = (self.cfg.clearance, 0.5 * self.cfg.step);
        let mut last = None;
        let mut from_contact = None;
        // Tiers: the observer's link contacts as walls, at the clearance and at half a step;
        // then as costs (they can be misplaced along the link: search.rs), so that a verdict
        // rests on the tip's touched points and the map alone.
        for (soft, clearance) in [(false, c), (false, half), (true, c), (true, half)] {
            if (clearance < c && c <= half) || (soft && links.is_empty()) {
                continue;
            }
            let r = self.plan(
                t,
                q,
                kin,
                touched.points(),
                links,
                known,
                clearance,
                tol,
                soft,
            );
            match r {
                Ok((path, expanded)) => {
                    self.log(
                        t,
                        tip,
                        DetourEventKind::Planned {
                            waypoints: path.len(),
                            expanded,
                            clearance,
                        },
                    );
                    self.following = Some(Following {
                        waypoints: path,
                        k: 1,
                        t_advance: t,
                        best: f64::INFINITY,
                        t_plan: t,
                        left_contact: !contact,
                        f0: force,
                        lf0: self
                            .carry_lf0
                            .take()
                            .map_or(link_force, |c| c.min(link_force)),
                    });
                    return if self.follow(t, q, kin, qd_des) {
                        DetourCommand::Joints
                    } else {
                        DetourCommand::Paper
                    };
                }
                // From a start lying on what it touches, "no path" may be the escape rule's:
                // no verdict, the paper's law runs on.
                Err(e) if self.start_pen > 0.0 => {
                    from_contact = Some(e.expanded);
                    last = None;
                }
                Err(e) => last = Some(e),
            }
        }
        if last.is_some() {
            self.log(t, tip, DetourEventKind::NoPath);
        } else if let Some(expanded) = from_contact {
            self.log(t, tip, DetourEventKind::NoPathFromContact { expanded });
        }
        self.verdict = last;
        self.restart = true;
        DetourCommand::Paper
    }

    fn reset_progress(&mut self, t: f64, tip: Vec2, phi: f64) {
        self.t_ref = t;
        self.phi_ref = phi;
        self.x_ref = tip;
    }

    /// θ̇_d toward the next waypoint, the fastest point of the arm at `speed`; false when the
    /// path is done, or when the distance to the waypoint has not shrunk by `step / 5` for
    /// 1.5 s (the arm is held: [`Detour::take_stuck`]).
    fn follow(&mut self, t: f64, q: &[f64], kin: &ArmModel, qd_des: &mut [f64]) -> bool {
        let n = self.n;
        let speed = self.cfg.speed;
        let (tol, step) = (0.3 * self.cfg.step, self.cfg.step);
        let lever = self.lever;
        let dist =
            |w: &[f64; MAX_LINKS]| -> f64 { (0..n).map(|j| lever[j] * (w[j] - q[j]).abs()).sum() };
        let Some(f) = self.following.as_mut() else {
            return false;
        };
        loop {
            if dist(&f.waypoints[f.k]) > tol {
                break;
            }
            f.k += 1;
            f.best = f64::INFINITY;
            if f.k == f.waypoints.len() {
                self.following = None;
                return false;
            }
        }
        let w = f.waypoints[f.k];
        let d = dist(&w);
        // Held: over 1.5 s the distance to the waypoint shrank by less than `step / 5`.
        if !f.best.is_finite() || f.best - d > 0.2 * step {
            f.best = d;
            f.t_advance = t;
        } else if t - f.t_advance > 1.5 {
            self.following = None;
            self.stuck = true;
            return false;
        }
        // The fastest point of the arm for the joint motion w − q: a point's velocity is
        // affine along a link, so the fastest lies at a joint or the tip.
        let mut o = [Vec2::zeros(); MAX_LINKS + 1];
        kin.joint_positions_into(q, &mut o[..=n]);
        let mut vmax = 0.0f64;
        for k in 1..=n {
            let mut v = Vec2::zeros();
            for j in 0..k {
                let r = o[k] - o[j];
                v += Vec2::new(-r.y, r.x) * (w[j] - q[j]);
            }
            vmax = vmax.max(v.norm());
        }
        // The last waypoint is approached with a 0.3 s time constant (no overshoot).
        let last = f.k + 1 == f.waypoints.len();
        let s = if vmax > 0.0 { speed / vmax } else { 0.0 };
        let s = if last { s.min(1.0 / 0.3) } else { s };
        for j in 0..n {
            qd_des[j] = (w[j] - q[j]) * s;
        }
        true
    }

    /// Whether the last detour was given up because the arm was held (no progress toward a
    /// waypoint), clearing the flag: the robot may then locate the contact that holds it.
    pub fn take_stuck(&mut self) -> bool {
        std::mem::take(&mut self.stuck)
    }

    /// Asks for a new detour at the next sample (a contact that held the arm was located).
    pub fn request_replan(&mut self) {
        self.replan = true;
    }
}

#[cfg(test)]
mod tests {
    use super::search::seg_dist;
    use super::*;
    use crate::arm::{paper_3r, paper_3r_start};
    use crate::math::vec2;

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
        let (path, _) = d
            .plan(0.0, &q0, &kin, &wall, &[], &[], 0.01, 0.03, false)
            .expect("a path round the wall");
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
        let e = d
            .plan(0.0, &q0, &kin, &ring, &[], &[], 0.0075, 0.03, false)
            .expect_err("the ring closes the goal");
        assert!(e.expanded > 1000);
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
        let (mut qd, mut v) = ([0.0; 3], Vec2::zeros());
        let tip = kin.tip_position(q);
        d.update(
            t,
            q,
            tip,
            1.0,
            contact,
            eta,
            force,
            0.0,
            false,
            kin,
            touched,
            links,
            &[],
            &mut qd,
            &mut v,
        )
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
        assert_eq!(cmd, DetourCommand::Joints);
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
    /// and more) and was dropped at the next sample by the fixed 2 N abort — in generated arm
    /// world 0 the retreats of 11 of its 24 detours ended so, 1 ms after they began, and it ended
    /// `stalled`. Now only a rise of 2 N above the force at the start drops it, and a retreat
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
        assert_eq!(cmd, DetourCommand::Tip, "a retreat against the normal");
        let cmd = sample(&mut d, &kin, 2.001, &q0, true, eta, 4.5, &touched, &[]);
        assert_eq!(
            cmd,
            DetourCommand::Tip,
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
    /// and the search expanded one cell (generated world 16: 24 detours in a row, `stalled`).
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
        let (path, expanded) = d
            .plan(0.0, &q0, &kin, &touched, &links, &[], 0.01, 0.03, true)
            .expect("the start escapes its contacts");
        assert!(expanded > 1);
        assert!((kin.tip_position(&path.last().unwrap()[..3]) - goal).norm() <= 0.03);
    }

    /// A link pressed on something while the free law still makes progress (φ falling): no
    /// deadlock, so the monitor never fires — measured, links pressed 5 mm into a wall near the
    /// base and the run ended `unsafe`. The observer's reports for 1 s start a search.
    #[test]
    fn a_link_contact_reported_for_a_second_in_free_mode_starts_a_search() {
        let kin = paper_3r();
        let q0 = paper_3r_start();
        let tip = kin.tip_position(&q0);
        let mut d = Detour::new(&kin, DetourConfig::example(vec2(0.375, 0.6)));
        let touched = TouchMemory::new(0.005, 1000, 0.05);
        let (mut qd, mut v) = ([0.0; 3], Vec2::zeros());
        let mut first = None;
        for k in 0..=150 {
            let t = 0.01 * k as f64;
            // φ falls 2 % per sample: progress all along.
            let phi = 0.98f64.powi(k);
            let cmd = d.update(
                t,
                &q0,
                tip,
                phi,
                false,
                Vec2::zeros(),
                0.0,
                5.0,
                false,
                &kin,
                &touched,
                &[],
                &[],
                &mut qd,
                &mut v,
            );
            if cmd != DetourCommand::Paper && first.is_none() {
                first = Some(t);
            }
        }
        let t = first.expect("a search started");
        assert!((1.0..1.05).contains(&t), "started at {t} s");
        // Without the reports, the same samples start nothing.
        let mut d = Detour::new(&kin, DetourConfig::example(vec2(0.375, 0.6)));
        for k in 0..=150 {
            let phi = 0.98f64.powi(k);
            let cmd = d.update(
                0.01 * k as f64,
                &q0,
                tip,
                phi,
                false,
                Vec2::zeros(),
                0.0,
                0.0,
                false,
                &kin,
                &touched,
                &[],
                &[],
                &mut qd,
                &mut v,
            );
            assert_eq!(cmd, DetourCommand::Paper);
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
        assert_eq!(
            sample(&mut d, &kin, 2.0, &q0, false, z, 0.0, &touched, &[]),
            DetourCommand::Joints
        );
        let (mut qd, mut v) = ([0.0; 3], Vec2::zeros());
        let tip = kin.tip_position(&q0);
        let run = |d: &mut Detour, t: f64, lf: f64, qd: &mut [f64; 3], v: &mut Vec2| {
            d.update(
                t,
                &q0,
                tip,
                1.0,
                false,
                z,
                0.0,
                lf,
                false,
                &kin,
                &touched,
                &[],
                &[],
                qd,
                v,
            )
        };
        assert_eq!(
            run(&mut d, 2.001, 9.0, &mut qd, &mut v),
            DetourCommand::Joints
        );
        assert_eq!(
            run(&mut d, 2.002, 11.0, &mut qd, &mut v),
            DetourCommand::Paper
        );
        assert_eq!(d.events().last().unwrap().kind, DetourEventKind::LinkForce);
    }
}
