//! The changing state of a [`Detour`]: the deadlock monitor, the retreat, the path follower
//! and the detours' log, and the stages of [`Detour::update`] that read and change it.
//!
//! What it is not: the grid's fixed geometry (`grid.rs`) or the search itself
//! (`search.rs`), which this only calls.

use super::grid::{JointGrid, Joints};
use super::search::{SearchFailure, SearchQuery};
use super::*;

/// A retreat of the tip before a search.
#[derive(Clone, Copy, Debug)]
pub(super) struct Retreat {
    /// Unit direction of the retreat.
    dir: Vec2,
    /// Where the tip was when it began (m).
    from: Vec2,
    /// When it began (s).
    t0: f64,
    /// The tip force when it began (N).
    f0: f64,
}

/// A planned path being followed.
#[derive(Clone, Debug)]
pub(super) struct Following {
    /// The path's waypoints, the start first.
    waypoints: Vec<Joints>,
    /// The waypoint being approached.
    k: usize,
    /// When the distance to the waypoint last shrank by [`HELD_PROGRESS_STEPS`] steps (s).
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

/// What one sample of the follower gives.
enum FollowStep {
    /// θ̇_d toward the next waypoint (the first n entries).
    Rate(Joints),
    /// The path's end was reached.
    Reached,
    /// No progress toward a waypoint for [`HELD_TIME`]: the arm is held.
    Held,
}

/// The monitor's, retreat's and follower's state, and the log (everything [`Detour::reset`]
/// clears).
#[derive(Clone, Debug)]
pub(super) struct DetourState {
    pub following: Option<Following>,
    pub retreat: Option<Retreat>,
    /// The last progress: when, φ then, the tip then.
    t_ref: f64,
    phi_ref: f64,
    x_ref: Vec2,
    /// When a located link contact last started a search (s).
    t_contact_plan: f64,
    /// Start of the present run of link-contact reports, and the last report (s).
    t_held: f64,
    t_seen: f64,
    pub detours: u32,
    pub verdict: Option<NoPath>,
    /// A contact that held the arm was located ([`Detour::request_replan`]): plan at the
    /// next sample.
    pub replan: bool,
    pub events: Vec<DetourEvent>,
    /// The last retreat was dropped for the force it raised: plan without one next time.
    skip_retreat: bool,
    /// The link force a path dropped for a new link contact began with, for its replan.
    carry_lf0: Option<f64>,
}

impl DetourState {
    /// The state of a new run, logging into `events` (cleared; its buffer kept).
    pub fn new(mut events: Vec<DetourEvent>) -> Self {
        events.clear();
        DetourState {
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
            replan: false,
            events,
            skip_retreat: false,
            carry_lf0: None,
        }
    }

    fn log(&mut self, c: &DetourContext, kind: DetourEventKind) {
        self.events.push(DetourEvent {
            t: c.t,
            tip: c.tip,
            kind,
        });
    }

    fn reset_progress(&mut self, c: &DetourContext) {
        self.t_ref = c.t;
        self.phi_ref = c.phi;
        self.x_ref = c.tip;
    }

    /// A detour ended or was dropped: progress counts from now, and ẋ_d restarts.
    fn end(&mut self, c: &DetourContext, held: bool) -> DetourStep {
        self.reset_progress(c);
        DetourStep {
            command: DetourCommand::Paper,
            restart: true,
            held,
        }
    }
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

/// The tip force above which a retreat or detour begun with force `f0` is dropped:
/// [`FORCE_ABORT`], or that much above `f0` when it began in contact.
fn force_limit(f0: f64) -> f64 {
    if f0 > CONTACT_START_FORCE {
        f0 + FORCE_ABORT
    } else {
        FORCE_ABORT
    }
}

impl Detour {
    /// A detour presses the tip on something (its path runs along or into a surface the
    /// touched points only sample): the paper's contact law takes over. A retreat or detour
    /// begun in contact starts with the contact's force (the contact law regulates it near
    /// f_d): only a rise of [`FORCE_ABORT`] above that counts.
    pub(super) fn abort_on_force(&mut self, c: &DetourContext) -> Option<DetourStep> {
        let st = &mut self.state;
        let f0 = st
            .retreat
            .map(|r| r.f0)
            .or(st.following.as_ref().map(|f| f.f0));
        if !f0.is_some_and(|f0| c.force > force_limit(f0)) {
            return None;
        }
        st.log(c, DetourEventKind::Force);
        // A retreat pressed the tip harder (a corner, or a link held): the next detour
        // plans without one.
        st.skip_retreat = st.retreat.is_some();
        st.following = None;
        st.retreat = None;
        Some(st.end(c, false))
    }

    /// The retreat `r` under way: on until the tip is [`RETREAT_STEPS`] steps from where it
    /// began, [`RETREAT_TIMEOUT`] has passed, or no touched point lies within
    /// `link_radius + clearance`; then the search.
    pub(super) fn continue_retreat(&mut self, r: Retreat, c: &DetourContext) -> DetourStep {
        let cfg = &self.grid.cfg;
        let base = cfg.link_radius + cfg.clearance;
        let done = (c.tip - r.from).norm() >= RETREAT_STEPS * cfg.step
            || c.t - r.t0 > RETREAT_TIMEOUT
            || nearest(c.tip, c.touched, base).0 >= base;
        if !done {
            return DetourStep::of(DetourCommand::Tip(r.dir * cfg.speed));
        }
        self.state.retreat = None;
        self.plan_and_follow(c)
    }

    /// A link contact the observer keeps reporting for [`LINK_HOLD_TIME`] while the paper's
    /// law runs in free mode: the law cannot see it (a link pressing on it, short of a
    /// deadlock, can only press deeper while the tip still makes progress); whether to search
    /// round it now, at most once per `after` s. (A graze, as link 3's on fig12's Π, is
    /// reported for less.)
    pub(super) fn watch_link_contact(&mut self, c: &DetourContext) -> bool {
        let st = &mut self.state;
        let link_contact = c.link_force > 0.0;
        if link_contact && !c.contact {
            if !st.t_held.is_finite() || c.t - st.t_seen > LINK_REPORT_GAP {
                st.t_held = c.t;
            }
            st.t_seen = c.t;
        }
        if link_contact
            && !c.contact
            && st.following.is_none()
            && c.t - st.t_held >= LINK_HOLD_TIME
            && c.t - st.t_contact_plan >= self.grid.cfg.after
        {
            st.t_contact_plan = c.t;
            return true;
        }
        false
    }

    /// The path being followed at this sample: the step to take, or `None` when it was
    /// dropped for a new link contact (to be planned again at once).
    pub(super) fn continue_following(&mut self, c: &DetourContext) -> Option<DetourStep> {
        let st = &mut self.state;
        let f = st.following.as_mut()?;
        // A detour planned in contact mode runs on while that contact is being left; a
        // contact after the arm was free again ends it.
        if !c.contact {
            f.left_contact = true;
        }
        if c.contact && f.left_contact {
            st.following = None;
            st.log(c, DetourEventKind::Contact);
            return Some(st.end(c, false));
        }
        if c.link_force > LINK_FORCE_ABORT.max(f.lf0 + LINK_FORCE_MARGIN) {
            // Pressing a link on something: stop; the next detour starts from the monitor
            // (no progress) or from the link contact held for a while, not at once.
            st.following = None;
            st.log(c, DetourEventKind::LinkForce);
            return Some(st.end(c, false));
        }
        if c.new_contact && c.t - f.t_plan >= REPLAN_MIN_AGE {
            // The replan keeps the link force this chain of paths began with.
            st.carry_lf0 = Some(f.lf0);
            st.following = None;
            st.log(c, DetourEventKind::LinkContact);
            return None;
        }
        Some(match self.follow(c) {
            FollowStep::Rate(w) => DetourStep::of(DetourCommand::Joints(w)),
            // Done or held: the paper's law again.
            FollowStep::Reached => {
                self.state.log(c, DetourEventKind::Reached);
                self.state.end(c, false)
            }
            FollowStep::Held => {
                self.state.log(c, DetourEventKind::Held);
                self.state.end(c, true)
            }
        })
    }

    /// The deadlock monitor: progress is φ [`PROGRESS_FRACTION`] below its reference, or the
    /// tip out of a ball of radius `step` round where it was then. Without progress for
    /// `after` s (or on `replan`) a detour begins: a retreat first when the tip rests near
    /// what it touched, else the search.
    pub(super) fn monitor(&mut self, c: &DetourContext, replan: bool) -> DetourStep {
        let (st, cfg) = (&mut self.state, &self.grid.cfg);
        if !st.phi_ref.is_finite()
            || c.phi < st.phi_ref - PROGRESS_FRACTION * st.phi_ref.abs()
            || (c.tip - st.x_ref).norm() > cfg.step
        {
            st.reset_progress(c);
        }
        if st.verdict.is_some()
            || st.detours >= cfg.max_detours
            || (!replan && c.t - st.t_ref < cfg.after)
        {
            return DetourStep {
                command: DetourCommand::Paper,
                restart: replan,
                held: false,
            };
        }
        st.detours += 1;
        st.reset_progress(c);
        if let Some(step) = self.start_retreat(c) {
            return step;
        }
        self.plan_and_follow(c)
    }

    /// The tip resting on (or near) what it touched: a point obstacle has no inside, so the
    /// search could lead the tip through the surface. Retreat first, against the sensed
    /// normal (in contact) or away from the nearest touched point, until the tip is
    /// `link_radius + clearance` off every touched point ([`RETREAT_STEPS`] steps or
    /// [`RETREAT_TIMEOUT`] at most). `None`: no retreat, search at once.
    fn start_retreat(&mut self, c: &DetourContext) -> Option<DetourStep> {
        let cfg = &self.grid.cfg;
        let base = cfg.link_radius + cfg.clearance;
        let (near_d, near_p) = nearest(c.tip, c.touched, base);
        let near = near_d < base;
        if !near || std::mem::take(&mut self.state.skip_retreat) {
            return None;
        }
        let away = if near_d > RETREAT_MIN_DISTANCE {
            (c.tip - near_p) / near_d
        } else {
            -c.eta
        };
        let dir = if c.contact && c.eta.norm() > UNIT_NORM_MIN {
            -c.eta
        } else {
            away
        };
        if !(dir.iter().all(|x| x.is_finite()) && dir.norm() > UNIT_NORM_MIN) {
            return None;
        }
        self.state.log(c, DetourEventKind::Retreat);
        self.state.retreat = Some(Retreat {
            dir: dir / dir.norm(),
            from: c.tip,
            t0: c.t,
            f0: c.force,
        });
        Some(DetourStep::of(DetourCommand::Tip(
            dir / dir.norm() * cfg.speed,
        )))
    }

    /// The goal tolerance of a search from a tip `dist` from x_D: half that distance, at most
    /// `goal_tol`, at least a step over [`GOAL_TOL_MIN_DIVISOR`]. At least a fraction of a
    /// step: the tip positions of the grid's cells are far denser than its step (three joints
    /// for two coordinates), and a deadlock 1 cm short of the goal (a link on an obstacle at
    /// the edge of reach) needs a detour as much as one farther away.
    fn goal_tolerance(&self, dist: f64) -> f64 {
        let cfg = &self.grid.cfg;
        (GOAL_TOL_FRACTION * dist)
            .min(cfg.goal_tol)
            .max(cfg.step / GOAL_TOL_MIN_DIVISOR)
    }

    /// Plans from `c.q` in tiers and starts following the first path found, or sets the
    /// verdict. Tiers: the observer's link contacts as walls, at the clearance and at half a
    /// step; then as costs (they can be misplaced along the link: `search.rs`), so that
    /// a verdict rests on the tip's touched points and the map alone.
    fn plan_and_follow(&mut self, c: &DetourContext) -> DetourStep {
        let dist = (c.tip - self.grid.cfg.goal).norm();
        let tol = self.goal_tolerance(dist);
        if dist <= tol {
            return DetourStep::of(DetourCommand::Paper);
        }
        let cl = self.grid.cfg.clearance;
        let half = CLEARANCE_MIN_STEPS * self.grid.cfg.step;
        let mut last = None;
        let mut from_contact = None;
        for (soft, clearance) in [(false, cl), (false, half), (true, cl), (true, half)] {
            if (clearance < cl && cl <= half) || (soft && c.links.is_empty()) {
                continue;
            }
            let query = SearchQuery {
                t: c.t,
                q: c.q,
                kin: c.kin,
                touched: c.touched.points(),
                links: c.links,
                known: c.known,
                clearance,
                tol,
                soft_links: soft,
            };
            match self.work.plan(&self.grid, &query) {
                Ok((path, expanded)) => return self.start_following(c, path, expanded, clearance),
                // From a start lying on what it touches, "no path" may be the escape rule's:
                // no verdict, the paper's law runs on.
                Err(SearchFailure {
                    no_path,
                    start_violates: true,
                }) => {
                    from_contact = Some(no_path.expanded);
                    last = None;
                }
                Err(e) => last = Some(e.no_path),
            }
        }
        if last.is_some() {
            self.state.log(c, DetourEventKind::NoPath);
        } else if let Some(expanded) = from_contact {
            self.state
                .log(c, DetourEventKind::NoPathFromContact { expanded });
        }
        self.state.verdict = last;
        DetourStep {
            command: DetourCommand::Paper,
            restart: true,
            held: false,
        }
    }

    /// A path was found: log it and take the first step along it.
    fn start_following(
        &mut self,
        c: &DetourContext,
        path: Vec<Joints>,
        expanded: usize,
        clearance: f64,
    ) -> DetourStep {
        let st = &mut self.state;
        let kind = DetourEventKind::Planned {
            waypoints: path.len(),
            expanded,
            clearance,
        };
        st.log(c, kind);
        st.following = Some(Following {
            waypoints: path,
            k: 1,
            t_advance: c.t,
            best: f64::INFINITY,
            t_plan: c.t,
            left_contact: !c.contact,
            f0: c.force,
            lf0: st
                .carry_lf0
                .take()
                .map_or(c.link_force, |l| l.min(c.link_force)),
        });
        match self.follow(c) {
            FollowStep::Rate(w) => DetourStep::of(DetourCommand::Joints(w)),
            FollowStep::Reached => DetourStep::of(DetourCommand::Paper),
            FollowStep::Held => DetourStep {
                command: DetourCommand::Paper,
                restart: false,
                held: true,
            },
        }
    }

    /// θ̇_d toward the next waypoint, the fastest point of the arm at `speed`; `Reached` when
    /// the path is done, `Held` when the distance to the waypoint has not shrunk by
    /// [`HELD_PROGRESS_STEPS`] steps for [`HELD_TIME`].
    fn follow(&mut self, c: &DetourContext) -> FollowStep {
        let grid = &self.grid;
        let (n, q) = (grid.n, c.q);
        let (tol, step) = (WAYPOINT_TOL_STEPS * grid.cfg.step, grid.cfg.step);
        let dist = |w: &Joints| -> f64 { grid.point_motion(&q[..n], &w[..n]) };
        let Some(f) = self.state.following.as_mut() else {
            return FollowStep::Reached;
        };
        loop {
            if dist(&f.waypoints[f.k]) > tol {
                break;
            }
            f.k += 1;
            f.best = f64::INFINITY;
            if f.k == f.waypoints.len() {
                self.state.following = None;
                return FollowStep::Reached;
            }
        }
        let w = f.waypoints[f.k];
        let d = dist(&w);
        if !f.best.is_finite() || f.best - d > HELD_PROGRESS_STEPS * step {
            f.best = d;
            f.t_advance = c.t;
        } else if c.t - f.t_advance > HELD_TIME {
            self.state.following = None;
            return FollowStep::Held;
        }
        let last = f.k + 1 == f.waypoints.len();
        FollowStep::Rate(grid_rates(grid, c, &w, last))
    }
}

/// The joint rates toward waypoint `w`, scaled so that the arm's fastest point moves at
/// `speed`: a point's velocity is affine along a link, so the fastest lies at a joint or the
/// tip. The `last` waypoint is approached with the time constant
/// [`LAST_WAYPOINT_TIME_CONSTANT`] (no overshoot).
fn grid_rates(grid: &JointGrid, c: &DetourContext, w: &Joints, last: bool) -> Joints {
    let (n, q) = (grid.n, c.q);
    let mut o = [Vec2::zeros(); MAX_LINKS + 1];
    c.kin.joint_positions_into(q, &mut o[..=n]);
    let mut vmax = 0.0f64;
    for k in 1..=n {
        let mut v = Vec2::zeros();
        for j in 0..k {
            let r = o[k] - o[j];
            v += Vec2::new(-r.y, r.x) * (w[j] - q[j]);
        }
        vmax = vmax.max(v.norm());
    }
    let s = if vmax > 0.0 {
        grid.cfg.speed / vmax
    } else {
        0.0
    };
    let s = if last {
        s.min(1.0 / LAST_WAYPOINT_TIME_CONSTANT)
    } else {
        s
    };
    let mut qd = [0.0; MAX_LINKS];
    for j in 0..n {
        qd[j] = (w[j] - q[j]) * s;
    }
    qd
}
