//! The observe stage: what a run records of each control sample — the [`Observer`] trait that
//! receives rows, episodes and mode switches, and [`RunLog`], the run's own observer, which
//! keeps the episodes (events.csv), the switch records (for the stability monitor) and the
//! counters of summary.json.
//!
//! What it is not: it decides nothing; termination is [`super::termination`]'s.

use forcenav_control::math::{to_space, VecN};
use forcenav_control::supervisor::{Episode, Mode, StepInfo, Transition};

use crate::record::{EpisodeEnd, EventRow, Row, SwitchRecord};

/// Receives what a run records: every row, and each mode switch and finished episode.
///
/// Only [`Observer::row`] is required; the other two default to doing nothing.
pub trait Observer<const D: usize = 2> {
    /// Called once per control sample, after the sample's bookkeeping.
    fn row(&mut self, row: &Row<D>);
    /// Called at each mode switch (after the row of its sample).
    fn switch(&mut self, _switch: &SwitchRecord<D>) {}
}

/// Discards rows.
impl<const D: usize> Observer<D> for () {
    fn row(&mut self, _row: &Row<D>) {}
}

/// Collects rows.
impl<const D: usize> Observer<D> for Vec<Row<D>> {
    fn row(&mut self, row: &Row<D>) {
        self.push(*row);
    }
}

/// Feeds two observers, the first first.
pub struct Tee<'a, A: ?Sized, B: ?Sized>(pub &'a mut A, pub &'a mut B);

impl<A: Observer<D> + ?Sized, B: Observer<D> + ?Sized, const D: usize> Observer<D>
    for Tee<'_, A, B>
{
    fn row(&mut self, r: &Row<D>) {
        self.0.row(r);
        self.1.row(r);
    }
    fn switch(&mut self, s: &SwitchRecord<D>) {
        self.0.switch(s);
        self.1.switch(s);
    }
}

/// What the observe stage knows of one control sample at t_k.
#[derive(Clone, Copy, Debug)]
pub struct Sample<'a, const D: usize = 2> {
    /// t_k (s).
    pub t: f64,
    /// Position at t_k (m).
    pub x: VecN<D>,
    /// Velocity at t_k (m/s).
    pub v: VecN<D>,
    /// The supervisor's decision at t_k.
    pub info: &'a StepInfo<D>,
    /// The episode open after the update (set at a hit).
    pub episode: Option<&'a Episode<D>>,
    /// True contact force norm at t_k (N).
    pub f_true: f64,
}

/// The run's log: episodes, mode switches and the counters of summary.json.
#[derive(Clone, Debug)]
pub struct RunLog<const D: usize = 2> {
    /// Contact episodes so far.
    pub events: Vec<EventRow<D>>,
    /// Every mode switch (and the initial free entry at t = 0).
    pub switches: Vec<SwitchRecord<D>>,
    /// Mode switches so far.
    pub mode_switches: u64,
    /// Contact detections while the true force was zero.
    pub false_triggers: u64,
    /// Mode switches at samples where the true force was zero.
    pub free_space_switches: u64,
    /// Samples in free mode, detector armed, true force zero (where a false trigger can occur).
    pub armed_free_samples: u64,
    /// Samples spent in contact mode while the true force was zero.
    pub spurious_contact_samples: u64,
    /// Path length travelled since the current episode's hit (m).
    pub episode_path: f64,
    /// Farthest distance from the current episode's hit point (m).
    pub episode_reach: f64,
    /// Signed turn of the sensed normal η since the current episode's hit (rad): ±2π once
    /// the tip has gone round an obstacle.
    pub episode_turn: f64,
    /// η at the last contact-mode sample (zero after a free sample).
    pub eta_prev: VecN<D>,
}

impl<const D: usize> RunLog<D> {
    /// An empty log whose first switch record is the initial free entry.
    pub fn new(initial: SwitchRecord<D>) -> Self {
        RunLog {
            events: Vec::with_capacity(64),
            switches: vec![initial],
            mode_switches: 0,
            false_triggers: 0,
            free_space_switches: 0,
            armed_free_samples: 0,
            spurious_contact_samples: 0,
            episode_path: 0.0,
            episode_reach: 0.0,
            episode_turn: 0.0,
            eta_prev: VecN::<D>::zeros(),
        }
    }

    /// Number of the current or last episode (1-based; 0 before the first).
    pub fn episode(&self) -> u32 {
        self.events.len() as u32
    }

    /// Records one sample: opens or closes an episode at a switch, appends the switch record
    /// and updates the counters. Returns whether a switch happened at this sample.
    pub fn record(&mut self, s: &Sample<'_, D>) -> bool {
        let info = s.info;
        let mut switched = false;
        match info.transition {
            Some(Transition::Hit) => {
                switched = true;
                let ep = s.episode.expect("a hit opens an episode");
                let n = self.events.len() as u32 + 1;
                self.events.push(EventRow {
                    episode: n,
                    t_hit: s.t,
                    x_hit: s.x,
                    speed_hit: ep.speed_hit,
                    phi_hit: ep.phi_hit,
                    t_exit: None,
                    x_exit: None,
                    speed_exit: None,
                    phi_exit: None,
                    neg_grad_dot_eta_exit: None,
                    eta_exit: None,
                    slide_sign: ep.slide_sign,
                    tie_break: ep.tie_break,
                    exit_cause: EpisodeEnd::Open,
                });
            }
            Some(Transition::Exit(cause)) => {
                switched = true;
                if let Some(ev) = self.events.last_mut() {
                    ev.t_exit = Some(s.t);
                    ev.x_exit = Some(s.x);
                    ev.speed_exit = Some(s.v.norm());
                    ev.phi_exit = Some(info.phi);
                    ev.neg_grad_dot_eta_exit = Some(info.guards.g_dir);
                    ev.eta_exit = Some(info.eta);
                    ev.exit_cause = EpisodeEnd::Exit(cause);
                }
            }
            None => {}
        }
        let f_true = s.f_true;
        if switched {
            self.mode_switches += 1;
            if f_true == 0.0 {
                self.free_space_switches += 1;
                if info.transition == Some(Transition::Hit) {
                    self.false_triggers += 1;
                }
            }
            self.switches.push(SwitchRecord {
                t: s.t,
                to: info.mode,
                x: s.x,
                v: s.v,
                phi: info.phi,
                f_true,
                eta: info.eta,
                tau: info.tau,
                v_d: s.episode.map(|e| e.v_d).unwrap_or(0.0),
            });
            self.episode_path = 0.0;
            self.episode_reach = 0.0;
            self.episode_turn = 0.0;
        }
        if f_true == 0.0 && info.mode == Mode::Contact {
            self.spurious_contact_samples += 1;
        }
        if info.mode == Mode::Contact {
            let (a, e) = (self.eta_prev, info.eta);
            if a.norm() > 0.5 && e.norm() > 0.5 {
                // The normal's turn: signed about +z in the plane, unsigned in space.
                let cross = if D == 2 {
                    a[0] * e[1] - a[1] * e[0]
                } else {
                    to_space(&a).cross(&to_space(&e)).norm()
                };
                self.episode_turn += cross.atan2(a.dot(&e));
            }
            self.eta_prev = e;
        } else {
            self.eta_prev = VecN::<D>::zeros();
        }
        // Samples at which G_nc was evaluated armed with no true contact (the exit sample itself
        // does not evaluate it: one switch per sample).
        let detector_ran = match info.transition {
            Some(Transition::Hit) => true,
            Some(Transition::Exit(_)) => false,
            None => info.mode == Mode::Free && info.armed,
        };
        if f_true == 0.0 && detector_ran {
            self.armed_free_samples += 1;
        }
        switched
    }
}
