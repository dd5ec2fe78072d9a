//! The field-learning experiment (`field.learn_touched`, Sec. 3.1): remember the episode's
//! touched points (thinned), and at each exit add them to the controller's known map and
//! re-tune κ.
//!
//! What it is not: part of the paper's law; measured and documented in docs/paper-notes.md.

use forcenav_control::field::Field;
use forcenav_control::math::Vec2;
use forcenav_control::supervisor::{Mode, StepInfo, Transition};

use crate::scenario::Model;

/// The experiment's memory.
#[derive(Clone, Debug, Default)]
pub struct Learning {
    /// Touched points of the current episode.
    pub episode_touches: Vec<Vec2>,
    /// Points added to the field so far.
    pub learned_points: usize,
    /// κ after each re-tuning.
    pub learned_kappas: Vec<f64>,
}

/// One sample of the experiment, at position `x` with the supervisor's decision `info`;
/// `field` is the point robot's navigation function (`None` for an arm, which the compiler
/// refuses for this experiment).
pub fn learn_step(
    model: &Model,
    l: &mut Learning,
    field: Option<&mut Field>,
    info: &StepInfo,
    x: Vec2,
) {
    let spacing = model.spec.field.learn_spacing;
    if info.mode == Mode::Contact
        && info.force > model.supervisor.f_on
        && l.episode_touches
            .last()
            .is_none_or(|p| (p - x).norm() >= spacing)
    {
        l.episode_touches.push(x);
    }
    if let Some(Transition::Exit(_)) = info.transition {
        let Some(field) = field else {
            return;
        };
        let d = model.spec.field.learn_d;
        for p in l.episode_touches.drain(..) {
            field
                .obstacles
                .push(forcenav_control::field::KnownObstacle::Point { center: p, d });
            l.learned_points += 1;
        }
        if let Ok(t) =
            crate::fieldmap::tune_kappa(field, model.world.workspace_radius, 1e-3, 80, 2e-2)
        {
            field.kappa = t.kappa;
        }
        l.learned_kappas.push(field.kappa);
    }
}
