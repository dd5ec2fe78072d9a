//! The `sim` stage of the compiler: the control rate, the plant substeps (given, or from
//! `sim.plant_rate`), the horizon in control steps and the termination thresholds.
//!
//! What it is not: the run loop that uses them ([`crate::run`](mod@crate::run)).

use crate::scenario::diagnostics::{non_negative, positive, ScenarioError};
use crate::scenario::spec::{SimSpec, MAX_SUBSTEPS};

/// The control rates the simulator supports (Hz): the period 1/rate must be a normal number.
const CONTROL_RATE_RANGE: std::ops::RangeInclusive<f64> = 1e-3..=1e7;

/// Relative tolerance of `plant_rate / control_rate` on a whole number of substeps.
const WHOLE_RATIO_TOL: f64 = 1e-9;

/// Control samples per mode switch at the default Zeno threshold (`sim.zeno_rate` unset):
/// a switch every other sample.
const ZENO_SAMPLES_PER_SWITCH: f64 = 2.0;

/// What the `sim` stage computes; the rest of `[sim]` is copied into the model as given.
#[derive(Clone, Copy, Debug)]
pub(super) struct Timing {
    /// Control period T = 1/control_rate (s).
    pub period: f64,
    /// Plant substeps per control period.
    pub substeps: u32,
    /// Control steps to the horizon.
    pub steps: u64,
    /// Zeno threshold: switches per second (0 = off).
    pub zeno_rate: f64,
}

/// `sim.control_rate`: positive and within [`CONTROL_RATE_RANGE`].
pub(super) fn check_control_rate(rate: f64) -> Result<(), ScenarioError> {
    positive("sim.control_rate", rate)?;
    if !CONTROL_RATE_RANGE.contains(&rate) {
        return Err(ScenarioError::invalid(
            "sim.control_rate",
            format!("expected 0.001 … 1e7 Hz, found {rate} (the period must be a normal number)"),
        ));
    }
    Ok(())
}

/// The `[sim]` table of the resolved spec; `given_substeps` is `sim.plant_substeps` as the
/// file gave it (before defaults), which must agree with a `sim.plant_rate`.
pub(super) fn compile_sim(sim: &SimSpec, given_substeps: u32) -> Result<Timing, ScenarioError> {
    let substeps = substeps(sim, given_substeps)?;
    positive("sim.horizon", sim.horizon)?;
    positive("sim.converge_tol", sim.converge_tol)?;
    non_negative("sim.converge_speed", sim.converge_speed)?;
    let zeno_rate = sim
        .zeno_rate
        .unwrap_or(sim.control_rate / ZENO_SAMPLES_PER_SWITCH);
    non_negative("sim.zeno_rate", zeno_rate)?;
    positive("sim.zeno_window", sim.zeno_window)?;
    non_negative("sim.loop_tol", sim.loop_tol)?;
    non_negative("sim.stall_time", sim.stall_time)?;
    positive("sim.stall_speed", sim.stall_speed)?;
    positive("sim.max_speed", sim.max_speed)?;
    let period = 1.0 / sim.control_rate;
    let steps_f = (sim.horizon * sim.control_rate).ceil();
    check_run_length(sim, steps_f, substeps)?;
    Ok(Timing {
        period,
        substeps,
        steps: steps_f as u64,
        zeno_rate,
    })
}

/// Plant substeps per control period: `sim.plant_rate / sim.control_rate` when the plant
/// rate is given (a whole number, agreeing with a `sim.plant_substeps` the file gave), else
/// `sim.plant_substeps`; at least 1.
fn substeps(sim: &SimSpec, given_substeps: u32) -> Result<u32, ScenarioError> {
    let substeps = match sim.plant_rate {
        Some(pr) => {
            positive("sim.plant_rate", pr)?;
            let n = pr / sim.control_rate;
            if (n - n.round()).abs() > WHOLE_RATIO_TOL * n.max(1.0) || n.round() < 1.0 {
                return Err(ScenarioError::invalid(
                    "sim.plant_rate",
                    format!(
                        "the control period 1/{} s is not a whole number of plant steps 1/{pr} s (ratio {n})",
                        sim.control_rate
                    ),
                ));
            }
            if given_substeps != SimSpec::d_substeps() && given_substeps as f64 != n.round() {
                return Err(ScenarioError::invalid(
                    "sim.plant_substeps",
                    format!(
                        "plant_substeps = {given_substeps} contradicts plant_rate / control_rate = {n}"
                    ),
                ));
            }
            n.round() as u32
        }
        None => sim.plant_substeps,
    };
    if substeps == 0 {
        return Err(ScenarioError::invalid(
            "sim.plant_substeps",
            "expected at least 1 substep",
        ));
    }
    Ok(substeps)
}

/// The run's size: `steps_f` control steps within `sim.max_steps`, `substeps` within
/// [`MAX_SUBSTEPS`], and their product within `sim.max_plant_steps`.
fn check_run_length(sim: &SimSpec, steps_f: f64, substeps: u32) -> Result<(), ScenarioError> {
    if steps_f > sim.max_steps as f64 {
        return Err(ScenarioError::invalid(
            "sim.horizon",
            format!(
                "horizon × control_rate = {steps_f} control steps exceeds sim.max_steps = {}",
                sim.max_steps
            ),
        ));
    }
    if substeps > MAX_SUBSTEPS {
        return Err(ScenarioError::invalid(
            "sim.plant_substeps",
            format!(
                "{substeps} plant steps per control period is beyond any reasonable run (at most {MAX_SUBSTEPS}; raise sim.control_rate instead)"
            ),
        ));
    }
    positive("sim.max_plant_steps", sim.max_plant_steps)?;
    if steps_f * substeps as f64 > sim.max_plant_steps {
        return Err(ScenarioError::invalid(
            "sim.plant_substeps",
            format!(
                "{steps_f} control steps × {substeps} substeps = {:e} plant steps exceeds sim.max_plant_steps = {:e}",
                steps_f * substeps as f64,
                sim.max_plant_steps
            ),
        ));
    }
    Ok(())
}
