//! The sampled-data run loop: model → state → step.
//!
//! [`State::new`] builds everything that changes during a run (plant state, controller,
//! sensor stream, the run's log) from an immutable [`Model`]; [`step()`] advances one control
//! period through its named stages — sense (contact and the force sensor at t_k), control (one
//! controller sample), observe (the run log and the row), terminate (each cause a named
//! check), integrate (the plant over [t_k, t_{k+1}) with the command held by RK4 substeps).
//! [`run`] steps to a termination cause. A sweep shares one `&Model` across threads; each run
//! owns its `State`.
//!
//! | module | what |
//! |---|---|
//! | [`state`] | [`State`]: everything that changes during a run |
//! | [`step`](mod@step) | the stages and [`step()`] |
//! | [`observe`] | [`Observer`] and the run's own log ([`RunLog`]) |
//! | [`termination`] | every cause that ends a run |
//!
//! What it is not: the world's physics ([`crate::world`]) or the written files
//! ([`crate::output`]).

pub mod observe;
pub mod state;
pub mod step;
pub mod termination;

pub use observe::{Observer, RunLog, Tee};
pub use state::{ArmSafety, ArmSim, RobotSim, State, UnsensedPair};
pub use step::step;

use crate::record::{EpisodeEnd, Termination};
use crate::scenario::Model;
use crate::space::TaskSpace;
use forcenav_control::math::Dim;

/// The result of a whole run.
#[derive(Clone, Debug)]
pub struct Outcome<const D: usize = 2>
where
    Dim<D>: TaskSpace<D>,
{
    /// Why it ended.
    pub termination: Termination,
    /// A sentence saying when and why.
    pub detail: String,
    /// The final state.
    pub state: State<D>,
}

/// Runs `model` to termination, feeding every row to `obs`.
pub fn run<O: Observer + ?Sized>(model: &Model, obs: &mut O) -> Outcome {
    run_in(model, obs)
}

/// [`run`] in dimension D: D = 3 for a model compiled from a scenario in space
/// ([`Model::dim`]), D = 2 otherwise.
pub fn run_in<O: Observer<D> + ?Sized, const D: usize>(model: &Model, obs: &mut O) -> Outcome<D>
where
    Dim<D>: TaskSpace<D>,
{
    let mut state = State::<D>::new_in(model);
    let termination = loop {
        if let Some(t) = step(model, &mut state, obs) {
            break t;
        }
    };
    // An episode still open when the run ends gets the termination as its exit cause.
    if let Some(ev) = state.log.events.last_mut() {
        if ev.t_exit.is_none() {
            ev.exit_cause = EpisodeEnd::Run(termination);
        }
    }
    let detail = state
        .termination
        .as_ref()
        .map(|(_, d)| d.clone())
        .unwrap_or_default();
    Outcome {
        termination,
        detail,
        state,
    }
}
