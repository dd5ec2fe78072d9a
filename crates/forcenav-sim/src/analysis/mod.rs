//! Analyses: of a finished run's switch records — the multiple-Lyapunov stability monitor
//! ([`monitor`]) — and of a scenario's gains before any run ([`check`], with its impact
//! prediction [`impact`]).
//!
//! What it is not: part of the controller; these read logged or configured quantities only.

pub mod check;
pub mod impact;
pub mod monitor;

use crate::record::{StabilityReport, Summary};
use crate::run::{run_in, Observer, Outcome};
use crate::scenario::Model;
use crate::space::TaskSpace;
use forcenav_control::math::Dim;

/// A finished run with what every front end derives from it: the stability monitor's report
/// and the summary ([`run_analysed`]).
pub struct Analysed<const D: usize = 2>
where
    Dim<D>: TaskSpace<D>,
{
    /// The run's outcome and final state.
    pub out: Outcome<D>,
    /// The multiple-Lyapunov monitor's report (stability.json).
    pub stability: StabilityReport,
    /// The run's summary (summary.json).
    pub summary: Summary,
}

/// Runs `model` with observer `obs`, then the stability monitor over its switch records and
/// the summary: the one sequence the CLI, sweeps and the Python package share. The summary's
/// wall time is the run's alone.
pub fn run_analysed<O: Observer + ?Sized>(model: &Model, obs: &mut O) -> Analysed {
    run_analysed_in(model, obs)
}

/// [`run_analysed`] in dimension D (3 for a model of a 3-D scenario, [`Model::dim`]).
pub fn run_analysed_in<O: Observer<D> + ?Sized, const D: usize>(
    model: &Model,
    obs: &mut O,
) -> Analysed<D>
where
    Dim<D>: TaskSpace<D>,
{
    let t0 = std::time::Instant::now();
    let out = run_in(model, obs);
    let wall = t0.elapsed().as_secs_f64();
    let stability = monitor::analyse(&out.state.log.switches, &monitor::MonitorParams::of(model));
    let summary = Summary::new(model, &out, &stability, wall);
    Analysed {
        out,
        stability,
        summary,
    }
}
