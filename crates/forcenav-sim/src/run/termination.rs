//! The terminate stage: every cause that ends a run, each a named check on the sample at t_k
//! (or on the state after integration), in the order of precedence [`super::step`](mod@super::step) applies.
//!
//! Each check returns the cause with a sentence saying when and why, or `None`.
//!
//! What it is not: it changes no state but the bookkeeping each check needs (the Zeno window,
//! the convergence time, the loop-closure reach).

use forcenav_control::math::{all_finite, Dim, VecN};
use forcenav_control::supervisor::{Mode, StepInfo};

use crate::space::TaskSpace;

use super::state::State;
use crate::record::Termination;
use crate::scenario::Model;

/// A cause and its sentence.
pub type Ending = (Termination, String);

/// A point as the run's sentences write it: "(x, y)" in the plane, "(x, y, z)" in space.
pub fn point<const D: usize>(p: &VecN<D>) -> String {
    let parts: Vec<String> = p.iter().map(|c| c.to_string()).collect();
    format!("({})", parts.join(", "))
}

/// A non-finite command or φ: the run ends before the sample's row is written, so no output
/// row carries a NaN or ∞ state or command.
pub fn non_finite_command<const D: usize>(
    t: f64,
    u: VecN<D>,
    info: &StepInfo<D>,
) -> Option<Ending> {
    if all_finite(&u) && info.phi.is_finite() {
        return None;
    }
    let what = if !all_finite(&u) {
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
pub fn zeno<const D: usize>(
    model: &Model,
    state: &mut State<D>,
    t: f64,
    switched: bool,
) -> Option<Ending>
where
    Dim<D>: TaskSpace<D>,
{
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
pub fn converged<const D: usize>(
    model: &Model,
    state: &mut State<D>,
    t: f64,
    x: VecN<D>,
    v: VecN<D>,
    mode: Mode,
) -> Option<Ending>
where
    Dim<D>: TaskSpace<D>,
{
    let dist = (x - <Dim<D> as TaskSpace<D>>::goal(model)).norm();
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
pub fn loop_closed<const D: usize>(
    model: &Model,
    state: &mut State<D>,
    t: f64,
    x: VecN<D>,
    mode: Mode,
    switched: bool,
) -> Option<Ending>
where
    Dim<D>: TaskSpace<D>,
{
    if !(mode == Mode::Contact && model.loop_tol > 0.0) {
        return None;
    }
    if D == 3 {
        return no_exit_found(state, t, x);
    }
    let log = &mut state.log;
    let x_h = log.events.last().map(|e| e.x_hit).unwrap_or(x);
    let d = (x - x_h).norm();
    log.episode_reach = log.episode_reach.max(d);
    // An arm's tip can be pushed back along its own path by its links, which a point robot's
    // slide never is: for an arm, back at the hit point closes a loop only once the sensed
    // normal has turned most of the way round (|Δη| > 1.5π) — the tip went round the obstacle.
    let wound =
        state.controller.arm().is_none() || log.episode_turn.abs() > 1.5 * std::f64::consts::PI;
    (!switched
        && wound
        && log.episode_reach > 4.0 * model.loop_tol
        && log.episode_path > 10.0 * model.loop_tol
        && d < model.loop_tol)
        .then(|| {
            (
                Termination::Unreachable,
                format!(
                    "loop closed at t = {t} s: back within {} m of the hit point {} after {:.3} m of sliding without meeting G_c",
                    model.loop_tol, point(&x_h), log.episode_path
                ),
            )
        })
}

/// In space (paper-notes §2.20): loops have closed in every slide plane the supervisor
/// explores about the hit normal, without meeting G_c — no exit was found (which is not a
/// proof that the goal is enclosed: the verdict is `no_exit_found`, not `unreachable`).
fn no_exit_found<const D: usize>(state: &State<D>, t: f64, x: VecN<D>) -> Option<Ending>
where
    Dim<D>: TaskSpace<D>,
{
    let e = state.controller.exploration();
    if !e.exhausted {
        return None;
    }
    let x_h = state.log.events.last().map(|e| e.x_hit).unwrap_or(x);
    Some((
        Termination::NoExitFound,
        format!(
            "no exit found at t = {t} s: a loop closed in each of the {} slide planes turned about the normal at the hit point {} without meeting G_c",
            e.planes_closed,
            point(&x_h)
        ),
    ))
}

/// Cycle detection across episodes: the supervisor has found that both slide directions
/// from a remembered hit point lead back to it with no decrease of φ
/// ([`forcenav_control::supervisor::Cycle`]); the run ends `cycling` at that hit.
pub fn cycling<const D: usize>(state: &State<D>, t: f64) -> Option<Ending>
where
    Dim<D>: TaskSpace<D>,
{
    let (_, x_hit, phi, hits) = state.controller.cycle()?;
    Some((
        Termination::Cycling,
        format!(
            "cycling at t = {t} s: back at the hit point {} with φ = {:.6e} (first {:.6e}) after sliding each way from it; {} hits in all",
            point(&x_hit), phi.1, phi.0, hits
        ),
    ))
}

/// No progress (`sim.stall_time` > 0): for `sim.stall_time` seconds every sample slower than
/// `sim.stall_speed` (an arm: its tip within `sim.stall_speed` · `sim.stall_time` of where it
/// was at the last progress) and φ never 1 % below its value at the last progress, away from the
/// goal (not within `converge_tol`, never converged). An arm stalled with its tip Jacobian
/// damped (σ_min(J) < `pinv_eps`: stretched to the edge of its reach) ends `unreachable`,
/// any other run `stalled`.
pub fn stalled<const D: usize>(
    model: &Model,
    state: &mut State<D>,
    t: f64,
    x: VecN<D>,
    v: VecN<D>,
    phi: f64,
) -> Option<Ending>
where
    Dim<D>: TaskSpace<D>,
{
    let sim = &model.spec.sim;
    if sim.stall_time <= 0.0 {
        return None;
    }
    let (t_ref, phi_ref) = state.stall_ref;
    // Motion: for a point robot the speed at this sample; for an arm the tip's distance from
    // where it was at the last progress, against stall_speed · stall_time — an arm held by a
    // link chatters (its tip barely moves while its speed stays above stall_speed: paper-notes
    // §2.16d, "Every end named"), which the per-sample test never counts as rest.
    let moving = if state.controller.arm().is_some() {
        let moved = (x - state.stall_x).norm();
        // NaN before the first sample: counted as motion.
        moved.is_nan() || moved >= sim.stall_speed * sim.stall_time
    } else {
        v.norm() >= sim.stall_speed
    };
    if moving || phi < phi_ref - 0.01 * phi_ref.abs() {
        state.stall_ref = (t, phi);
        state.stall_x = x;
        return None;
    }
    let dist = (x - <Dim<D> as TaskSpace<D>>::goal(model)).norm();
    if t - t_ref < sim.stall_time || state.t_converged.is_some() || dist < model.converge_tol {
        return None;
    }
    let rest = if state.controller.arm().is_some() {
        format!(
            "the tip within {} m of where it was",
            sim.stall_speed * sim.stall_time
        )
    } else {
        format!("slower than {} m/s", sim.stall_speed)
    };
    let what = format!(
        "for {:.3} s (since t = {t_ref} s) {rest} with φ = {phi:.6e} not 1 % below {phi_ref:.6e}, {dist:.4} m from the goal",
        t - t_ref,
    );
    let mut what = what;
    if let Some(a) = state.controller.arm() {
        // The reason an arm may be held: a link lying on an obstacle the tip never sensed.
        let k = model.world.obstacles.len().max(1);
        for (i, u) in a.unsensed.iter().enumerate() {
            if u.t_last >= t - 2.0 * model.period {
                what += &format!(
                    "; link {} lies on world.obstacles[{}] (unsensed, {:.2e} m deep at most)",
                    i / k + 1,
                    i % k,
                    u.max_penetration
                );
            }
        }
        let robot = a.controller.robot();
        let sigma = robot.last().sigma_min;
        if sigma < robot.config().pinv_eps {
            return Some((
                Termination::Unreachable,
                format!(
                    "stalled at the edge of the arm's reach at t = {t} s: σ_min(J) = {sigma:.3e} m < pinv_eps = {} m, {what}",
                    robot.config().pinv_eps
                ),
            ));
        }
    }
    Some((
        Termination::Stalled,
        format!("stalled at t = {t} s: {what}"),
    ))
}

/// An arm whose joint-space detour ([`forcenav_control::arm_control::detour`]) found no path:
/// no configuration with the tip at the goal is joined to the present one on the search grid
/// without bringing a link within the clearance of a point the arm has touched — the goal is
/// unreachable as far as the arm has sensed.
pub fn detour_no_path<const D: usize>(state: &State<D>, t: f64) -> Option<Ending>
where
    Dim<D>: TaskSpace<D>,
{
    let a = state.controller.arm()?;
    let e = a.controller.robot().detour()?.verdict()?;
    Some((
        Termination::Unreachable,
        format!(
            "unreachable at t = {t} s: the joint-space detour planned at t = {} s found no path to the goal (tip within {:.4} m) that keeps the links {} m off the {} points the arm has touched and the known obstacles; the search expanded every one of {} cells of its {} m grid it could reach",
            e.t, e.goal_tol, e.clearance, e.points, e.expanded, e.step
        ),
    ))
}

/// An arm's safety limits, checked after integrating from t: a joint rate beyond
/// `rate_limit`, a true tip force beyond `tip_force_limit` or a link penetration beyond
/// `link_penetration_limit` (peaks over the plant substeps) is noted in the safety record,
/// and ends the run `unsafe` when `robot.arm.limits` is on.
pub fn unsafe_arm<const D: usize>(state: &mut State<D>, t: f64) -> Option<Ending>
where
    Dim<D>: TaskSpace<D>,
{
    let super::state::RobotSim::Arm(a) = &mut state.controller else {
        return None;
    };
    let n = a.plant.n();
    let lim = &a.limits;
    let mut first = None;
    if let Some(j) = (0..n).find(|&j| a.qd[j].abs() > lim.rate[j]) {
        a.safety.broke("joint_rate");
        first = first.or(Some(format!(
            "joint {} at {:.3} rad/s exceeds its rate limit {} rad/s",
            j + 1,
            a.qd[j].abs(),
            lim.rate[j]
        )));
    }
    if a.safety.peak_tip_force > lim.tip_force {
        a.safety.broke("tip_force");
        first = first.or(Some(format!(
            "the tip force {:.3} N exceeds its limit {} N",
            a.safety.peak_tip_force, lim.tip_force
        )));
    }
    if a.safety.max_link_penetration > lim.link_penetration {
        a.safety.broke("link_penetration");
        first = first.or(Some(format!(
            "a link is {:.3e} m inside an obstacle, beyond the limit {} m",
            a.safety.max_link_penetration, lim.link_penetration
        )));
    }
    let what = first?;
    lim.enforced.then(|| {
        (
            Termination::Unsafe,
            format!("unsafe between t = {t} s and the next sample: {what}"),
        )
    })
}

/// Outside the workspace disk.
pub fn left_workspace<const D: usize>(model: &Model, t: f64, x: VecN<D>) -> Option<Ending>
where
    Dim<D>: TaskSpace<D>,
{
    let radius = <Dim<D> as TaskSpace<D>>::world(model).workspace_radius;
    (x.norm() > radius).then(|| {
        (
            Termination::LeftWorkspace,
            format!(
                "left the workspace (‖x‖ = {} m > {} m) at t = {t} s",
                x.norm(),
                radius
            ),
        )
    })
}

/// The horizon: `converged` if the convergence condition held at some time, else `horizon`.
pub fn horizon<const D: usize>(model: &Model, state: &State<D>, t: f64) -> Option<Ending>
where
    Dim<D>: TaskSpace<D>,
{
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
pub fn diverged<const D: usize>(model: &Model, state: &State<D>, t: f64) -> Option<Ending>
where
    Dim<D>: TaskSpace<D>,
{
    let (xn, vn) = (state.x, state.v);
    if all_finite(&vn) && vn.norm() > model.max_speed {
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
    if !all_finite(&xn) || !all_finite(&vn) {
        let var = if !all_finite(&xn) { "x" } else { "ẋ" };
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
