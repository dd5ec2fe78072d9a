//! One control period, as its named stages: [`sense`] → [`control`] → [`observe`] →
//! terminate ([`super::termination`]) → [`integrate`].
//!
//! Row semantics (paper-notes): row k holds the state and the measured force at t_k and the
//! mode *after* the supervisor's update at t_k.
//!
//! What it is not: the plants' physics are in [`crate::world`]; the controller is
//! `forcenav_control`'s.

use forcenav_control::arm_control::JointState;
use forcenav_control::math::{Dim, VecN};
use forcenav_control::supervisor::{Mode, StepInfo};

use super::observe::{Observer, Sample};
use super::state::{RobotSim, State};
use super::termination::{self as term, Ending};
use crate::record::{JointRow, Row, Termination};
use crate::scenario::Model;
use crate::space::{cast, TaskSpace};
use crate::world::point_plant::integrate_plant_from;

/// What the robot's sensors read at t_k, and the true contact behind it.
#[derive(Clone, Copy, Debug)]
pub struct Sensed<const D: usize = 2> {
    /// True contact force on the robot (the tip, for an arm) (N).
    pub contact_force: VecN<D>,
    /// True penetration (m).
    pub penetration: f64,
    /// Measured force the robot exerts on the obstacle (N), noise included.
    pub f_meas: VecN<D>,
}

/// The command held over [t_k, t_{k+1}).
#[derive(Clone, Copy, Debug)]
pub struct Command<const D: usize = 2> {
    /// Actuator force u (N) for the point robot; for an arm the task-space force command
    /// Λ̂ u_s + f that the torques realise at the tip (`ArmStepInfo::u_task`), or NaN when a
    /// torque is not finite (the torques are held in the arm's state).
    pub u: VecN<D>,
    /// The arm's joint state and torques at t_k.
    pub joints: Option<JointRow>,
}

/// Sense: the true contact at (x, ẋ) (or the arm's configuration) and the force sensor's
/// reading of it.
pub fn sense<const D: usize>(model: &Model, state: &mut State<D>) -> Sensed<D>
where
    Dim<D>: TaskSpace<D>,
{
    let (contact_force, penetration) = match &mut state.controller {
        RobotSim::Point(_) | RobotSim::Baseline(_) => {
            let c = state.point_contact(<Dim<D> as TaskSpace<D>>::world(model));
            (c.force_on_robot, c.penetration)
        }
        RobotSim::Arm(a) => {
            let n = a.plant.n();
            let c = a.plant.contact(&model.world, &a.q[..n], &a.qd[..n]);
            (cast(&c.tip_force_on_robot), c.tip_penetration)
        }
    };
    let f_meas = state.sensor.measure(-contact_force);
    Sensed {
        contact_force,
        penetration,
        f_meas,
    }
}

/// Control: one sample of the robot's controller on what it senses.
pub fn control<const D: usize>(state: &mut State<D>, t: f64, sensed: &Sensed<D>) -> Command<D>
where
    Dim<D>: TaskSpace<D>,
{
    let (x, v) = (state.x, state.v);
    match &mut state.controller {
        RobotSim::Point(ctl) => Command {
            u: ctl.step_xy(t, x, v, sensed.f_meas),
            joints: None,
        },
        RobotSim::Baseline(b) => Command {
            u: cast(&b.step_xy(t, cast(&x), cast(&v), cast(&sensed.f_meas))),
            joints: None,
        },
        RobotSim::Arm(a) => {
            let n = a.plant.n();
            let js = JointState {
                n,
                q: a.q,
                qd: a.qd,
            };
            let tq = a.controller.step(t, &js, cast(&sensed.f_meas));
            a.tau = tq.tau;
            let finite = tq.tau[..n].iter().all(|x| x.is_finite());
            // The actuators: |τ_j| saturated at the torque limit (when enforced).
            let mut saturated = false;
            for j in 0..n {
                let lim = a.limits.torque[j];
                a.safety.peak_torque[j] = a.safety.peak_torque[j].max(a.tau[j].abs());
                if a.limits.enforced && a.tau[j].abs() > lim {
                    a.tau[j] = a.tau[j].clamp(-lim, lim);
                    saturated = true;
                }
            }
            a.safety.saturated_periods += u64::from(saturated);
            // ux, uy: the task-space command (zero where Λ̂ is singular); NaN flags a torque
            // that is not finite.
            let u_task = a.controller.robot().last().u_task;
            let u = if finite {
                if forcenav_control::math::is_finite(u_task) {
                    cast(&u_task)
                } else {
                    VecN::<D>::zeros()
                }
            } else {
                VecN::<D>::repeat(f64::NAN)
            };
            Command {
                u,
                joints: Some(JointRow {
                    n,
                    q: a.q,
                    qd: a.qd,
                    tau: a.tau,
                }),
            }
        }
    }
}

/// Observe: the run log's bookkeeping of the sample (episodes, switches, counters), the
/// field-learning experiment (`forcenav_control::learning`), and the sample's row.
pub fn observe<const D: usize>(
    model: &Model,
    state: &mut State<D>,
    t: f64,
    sensed: &Sensed<D>,
    cmd: &Command<D>,
    info: &StepInfo<D>,
) -> Row<D>
where
    Dim<D>: TaskSpace<D>,
{
    let (x, v) = (state.x, state.v);
    let f_true = sensed.contact_force.norm();
    let episode = state.controller.episode();
    let switched = state.log.record(&Sample {
        t,
        x,
        v,
        info,
        episode: episode.as_ref(),
        f_true,
    });
    if model.spec.field.learn_touched {
        let field = match &mut state.controller {
            RobotSim::Point(ctl) => Some(ctl.field_mut()),
            RobotSim::Arm(_) | RobotSim::Baseline(_) => None,
        };
        <Dim<D> as TaskSpace<D>>::learn(&mut state.learning, info, x, model.supervisor.f_on, field);
    }
    Row {
        t,
        mode: info.mode,
        x,
        v,
        f: sensed.f_meas,
        f_true,
        penetration: sensed.penetration,
        phi: info.phi,
        grad: info.grad,
        force_integral: info.integral,
        curvature_accel: info.curvature_accel,
        eta: info.eta,
        tau: info.tau,
        u: cmd.u,
        guards: info.guards,
        armed: info.armed,
        episode: state.log.episode(),
        switched,
        joints: cmd.joints,
    }
}

/// Integrate: the plant over [t_k, t_{k+1}) with the command held; updates the state, the
/// peaks and the arm's unsensed-contact records.
/// `mode` is the mode after the update at t_k (the path length of a contact episode grows
/// only in contact mode).
pub fn integrate<const D: usize>(
    model: &Model,
    state: &mut State<D>,
    t: f64,
    cmd: &Command<D>,
    mode: Mode,
) where
    Dim<D>: TaskSpace<D>,
{
    let (x, v) = (state.x, state.v);
    let (xn, vn, fmax, pmax) = match &mut state.controller {
        RobotSim::Point(_) | RobotSim::Baseline(_) => {
            let world = <Dim<D> as TaskSpace<D>>::world(model);
            let c0 = state.point_contact(world);
            let s = integrate_plant_from(
                world,
                model.mass,
                cmd.u,
                x,
                v,
                &c0,
                model.period,
                model.substeps,
            );
            state.boundary = Some((s.x, s.v, s.end));
            (s.x, s.v, s.max_force, s.max_penetration)
        }
        RobotSim::Arm(a) => {
            let n = a.plant.n();
            let tau = a.tau;
            let peaks = a.plant.integrate(
                &model.world,
                &tau[..n],
                &mut a.q[..n],
                &mut a.qd[..n],
                model.period,
                model.substeps,
            );
            for (u, &p) in a.unsensed.iter_mut().zip(a.plant.pair_peaks()) {
                u.record(t, model.period, p);
            }
            let link_pen = a.plant.pair_peaks().iter().copied().fold(0.0, f64::max);
            for j in 0..n {
                a.max_joint_rate = a.max_joint_rate.max(a.qd[j].abs());
                a.safety.peak_rate[j] = a.safety.peak_rate[j].max(a.qd[j].abs());
            }
            a.safety.peak_tip_force = a.safety.peak_tip_force.max(peaks.max_tip_force);
            a.safety.max_link_penetration = a.safety.max_link_penetration.max(link_pen);
            let m = &a.plant.model;
            let last = n - 1;
            let tip = m.tip_position(&a.q[..n]);
            let tip_v = m.point_velocity(&a.q[..n], &a.qd[..n], last, m.links()[last].length);
            (
                cast(&tip),
                cast(&tip_v),
                peaks.max_tip_force,
                peaks.max_tip_penetration,
            )
        }
    };
    state.max_force = state.max_force.max(fmax);
    state.max_penetration = state.max_penetration.max(pmax);
    if mode == Mode::Contact {
        state.log.episode_path += (xn - x).norm();
    }
    state.x = xn;
    state.v = vn;
    state.k += 1;
}

fn end<const D: usize>(state: &mut State<D>, e: Ending) -> Option<Termination>
where
    Dim<D>: TaskSpace<D>,
{
    let cause = e.0;
    state.termination = Some(e);
    Some(cause)
}

/// One control period. Returns the termination cause when the run has ended.
pub fn step<O: Observer<D> + ?Sized, const D: usize>(
    model: &Model,
    state: &mut State<D>,
    obs: &mut O,
) -> Option<Termination>
where
    Dim<D>: TaskSpace<D>,
{
    if let Some((t, _)) = state.termination {
        return Some(t);
    }
    let t = state.time(model);
    let sensed = sense(model, state);
    let cmd = control(state, t, &sensed);
    let info = state
        .controller
        .info()
        .expect("the controller has just stepped");
    let row = observe(model, state, t, &sensed, &cmd, &info);
    // Termination checks at t_k, in order of precedence.
    if let Some(e) = term::non_finite_command(t, cmd.u, &info) {
        return end(state, e);
    }
    obs.row(&row);
    if row.switched {
        if let Some(s) = state.log.switches.last() {
            obs.switch(s);
        }
    }
    let (x, v, mode, switched) = (row.x, row.v, info.mode, row.switched);
    let ending = term::zeno(model, state, t, switched)
        .or_else(|| term::converged(model, state, t, x, v, mode))
        .or_else(|| term::loop_closed(model, state, t, x, mode, switched))
        .or_else(|| term::cycling(state, t))
        .or_else(|| term::left_workspace(model, t, x))
        .or_else(|| term::detour_no_path(state, t))
        .or_else(|| term::stalled(model, state, t, x, v, info.phi))
        .or_else(|| term::horizon(model, state, t));
    if let Some(e) = ending {
        return end(state, e);
    }
    integrate(model, state, t, &cmd, mode);
    term::unsafe_arm(state, t)
        .or_else(|| term::diverged(model, state, t))
        .and_then(|e| end(state, e))
}
