//! The terminate stage: every cause that ends a run, each a named check on the sample at t_k
//! (or on the state after integration), in the order of precedence [`super::step`](mod@super::step) applies.
//!
//! Each check returns the cause with a sentence saying when and why, or `None`.
//!
//! What it is not: it changes no state but the bookkeeping each check needs (the Zeno window,
//! the convergence time, the loop-closure reach).

use forcenav_control::math::{is_finite, Vec2};
use forcenav_control::supervisor::{Mode, StepInfo};

use super::state::State;
use crate::record::Termination;
use crate::scenario::Model;

/// A cause and its sentence.
pub type Ending = (Termination, String);

/// A non-finite command or φ: the run ends before the sample's row is written, so no output
/// row carries a NaN or ∞ state or command.
pub fn non_finite_command(t: f64, u: Vec2, info: &StepInfo) -> Option<Ending> {
    if is_finite(u) && info.phi.is_finite() {
        return None;
    }
    let what = if !is_finite(u) {
        "the actuator command"
    } else {
        "φ(x)"
    };
    Some((
        Termination::Diverged,
        format!("{what} became non-finite at t = {t} s"),
    ))
}

/// More mode switches within `sim.zeno_window` than `sim.zeno_rate` allows.
pub fn zeno(model: &Model, state: &mut State, t: f64, switched: bool) -> Option<Ending> {
    if !(switched && model.zeno_rate > 0.0) {
        return None;
    }
    state.zeno.push_back(t);
    while let Some(&t0) = state.zeno.front() {
        if t0 < t - model.zeno_window {
            state.zeno.pop_front();
        } else {
            break;
        }
    }
    let limit = model.zeno_rate * model.zeno_window;
    (state.zeno.len() as f64 > limit).then(|| {
        (
            Termination::Zeno,
            format!(
                "{} mode switches within {} s before t = {t} s exceed the Zeno limit of {} per second",
                state.zeno.len(),
                model.zeno_window,
                model.zeno_rate
            ),
        )
    })
}

/// In free mode within `converge_tol` of the goal and slower than `converge_speed`: records
/// the first such time, and ends the run when the scenario stops at convergence.
pub fn converged(
    model: &Model,
    state: &mut State,
    t: f64,
    x: Vec2,
    v: Vec2,
    mode: Mode,
) -> Option<Ending> {
    let dist = (x - model.goal).norm();
    if mode == Mode::Free
        && dist < model.converge_tol
        && v.norm() < model.converge_speed
        && state.t_converged.is_none()
    {
        state.t_converged = Some(t);
        if model.stop_at_convergence {
            return Some((
                Termination::Converged,
                format!("within {dist:.3e} m of the goal at t = {t} s"),
            ));
        }
    }
    None
}

/// Loop closure (Bug1): in one contact episode, back within `loop_tol` of the hit point after
/// having gone round without meeting G_c — the goal is enclosed.
pub fn loop_closed(
    model: &Model,
    state: &mut State,
    t: f64,
    x: Vec2,
    mode: Mode,
    switched: bool,
) -> Option<Ending> {
    if !(mode == Mode::Contact && model.loop_tol > 0.0) {
        return None;
    }
    let log = &mut state.log;
    let x_h = log.events.last().map(|e| e.x_hit).unwrap_or(x);
    let d = (x - x_h).norm();
    log.episode_reach = log.episode_reach.max(d);
    (!switched
        && log.episode_reach > 4.0 * model.loop_tol
        && log.episode_path > 10.0 * model.loop_tol
        && d < model.loop_tol)
        .then(|| {
            (
                Termination::Unreachable,
                format!(
                    "loop closed at t = {t} s: back within {} m of the hit point ({}, {}) after {:.3} m of sliding without meeting G_c",
                    model.loop_tol, x_h.x, x_h.y, log.episode_path
                ),
            )
        })
}

/// Outside the workspace disk.
pub fn left_workspace(model: &Model, t: f64, x: Vec2) -> Option<Ending> {
    (x.norm() > model.world.workspace_radius).then(|| {
        (
            Termination::LeftWorkspace,
            format!(
                "left the workspace (‖x‖ = {} m > {} m) at t = {t} s",
                x.norm(),
                model.world.workspace_radius
            ),
        )
    })
}

/// The horizon: `converged` if the convergence condition held at some time, else `horizon`.
pub fn horizon(model: &Model, state: &State, t: f64) -> Option<Ending> {
    (state.k >= model.steps).then(|| {
        let cause = if state.t_converged.is_some() {
            Termination::Converged
        } else {
            Termination::Horizon
        };
        (cause, format!("horizon {t} s reached"))
    })
}

/// After integrating from t to the current time: a speed beyond `sim.max_speed` (a numerical
/// blow-up), or a non-finite state.
pub fn diverged(model: &Model, state: &State, t: f64) -> Option<Ending> {
    let (xn, vn) = (state.x, state.v);
    if is_finite(vn) && vn.norm() > model.max_speed {
        return Some((
            Termination::Diverged,
            format!(
                "ẋ blew up between t = {t} s and t = {} s: ‖ẋ‖ = {:.3e} m/s exceeds sim.max_speed = {} m/s (a numerical instability, not motion)",
                state.time(model),
                vn.norm(),
                model.max_speed
            ),
        ));
    }
    if !is_finite(xn) || !is_finite(vn) {
        let var = if !is_finite(xn) { "x" } else { "ẋ" };
        return Some((
            Termination::Diverged,
            format!(
                "{var} became non-finite between t = {t} s and t = {} s",
                state.time(model)
            ),
        ));
    }
    None
}
