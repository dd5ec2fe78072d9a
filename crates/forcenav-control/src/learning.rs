//! Learning the map by touch (Sec. 3.1): the points a robot touched during a contact episode,
//! thinned, are added to its navigation function's known obstacles at the episode's exit, and
//! κ is re-tuned for the grown map ([`crate::field::analysis::tune_kappa`]).
//!
//! This is an experiment beyond the paper's law (`field.learn_touched` in a scenario; its
//! results are in docs/paper-notes.md §2.16b): after a re-tuning, the exit guard's φ(x_e) < φ(x_h) compares
//! values of two different fields.
//!
//! What it is not: part of the control law; it runs beside it, on what the robot sensed.

use crate::field::analysis::tune_kappa;
use crate::field::{Field, KnownObstacle};
use crate::math::Vec2;
use crate::supervisor::{Mode, StepInfo, Transition};

/// The experiment's parameters and memory.
#[derive(Clone, Debug, PartialEq)]
pub struct FieldLearning {
    /// Thinning distance of the remembered touch points (m).
    pub spacing: f64,
    /// Influence distance d of each learned point in β (m).
    pub d: f64,
    /// Workspace radius the κ tuning scans (m).
    pub workspace_radius: f64,
    /// Touched points of the current episode.
    pub episode_touches: Vec<Vec2>,
    /// Points added to the field so far.
    pub learned_points: usize,
    /// κ after each re-tuning.
    pub learned_kappas: Vec<f64>,
}

impl FieldLearning {
    /// An empty memory with these parameters.
    pub fn new(spacing: f64, d: f64, workspace_radius: f64) -> Self {
        FieldLearning {
            spacing,
            d,
            workspace_radius,
            episode_touches: Vec::new(),
            learned_points: 0,
            learned_kappas: Vec::new(),
        }
    }

    /// One control sample at position `x` with the supervisor's decision `info`: in contact
    /// with a force above `f_on`, remember `x` (at least `spacing` from the last point); at an
    /// exit, add the episode's points to `field` as known points and re-tune κ. `field` is the
    /// robot's navigation function (`None`: nothing is learned, the points are kept).
    pub fn observe(&mut self, info: &StepInfo, x: Vec2, f_on: f64, field: Option<&mut Field>) {
        if info.mode == Mode::Contact
            && info.force > f_on
            && self
                .episode_touches
                .last()
                .is_none_or(|p| (p - x).norm() >= self.spacing)
        {
            self.episode_touches.push(x);
        }
        if let Some(Transition::Exit(_)) = info.transition {
            let Some(field) = field else {
                return;
            };
            for p in self.episode_touches.drain(..) {
                field.obstacles.push(KnownObstacle::Point {
                    center: p,
                    d: self.d,
                });
                self.learned_points += 1;
            }
            if let Ok(t) = tune_kappa(field, self.workspace_radius, 1e-3, 80, 2e-2) {
                field.kappa = t.kappa;
            }
            self.learned_kappas.push(field.kappa);
        }
    }
}
