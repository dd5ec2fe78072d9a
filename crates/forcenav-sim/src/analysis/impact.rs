//! The impact prediction of `forcenav check`: the peak contact force when the robot meets an
//! obstacle at the speed its navigation field gives it.
//!
//! Two stages, both from the scenario alone:
//!
//! 1. **The approach.** The free law (6) moves the robot at the terminal speed ‖∇φ̃‖/K_D,free
//!    along −∇φ̃ (for the quadratic field a straight line to the goal). [`approach`] traces that
//!    gradient path from the start until it first meets an obstacle of the world (the world's
//!    geometry: `check` is a design tool, not the controller) and returns the hit point, the
//!    approach velocity −∇φ̃/K_D,free there and the surface's outward normal; the worst case is
//!    the largest ‖∇φ̃‖/K_D,free along the path, at normal incidence.
//! 2. **The impact.** [`impact_peak`] runs the sampled closed loop on a *flat* wall of the
//!    scenario's contact law (stiffness K, Hunt–Crossley damping, friction) from that
//!    velocity: the scenario's own supervisor (detection threshold f_on and its latency of
//!    `detect_samples` periods, the contact law (10) with its damping K_D,contact, force gains
//!    and the scenario's recovery options), the point-mass model's cancellation (3)
//!    u = m̂ u_s + f of the *measured* force, the command held over each control period
//!    (zero-order hold), the plant integrated by the scenario's RK4 substeps and the sensor's
//!    deterministic stages (low-pass, saturation, quantization; no noise, bias or drift). The
//!    free law's field is a ramp φ = φ_r + gᵀx with g = −K_D,free·v_hit, which holds the
//!    approach velocity until the hit. The peak is the largest contact force at any substep
//!    over the first second after the touch, the worst over four phases of the touch within
//!    a control period.
//!
//! What it is not: a run of the scenario. The wall is flat (an obstacle's curvature, which
//! rotates the normal during the transient, is left out), the approach is the field's
//! terminal speed (the lag of the free motion's slow pole is left out), and an arm is treated
//! as the point mass of `robot.mass` (its task-space inertia varies with the configuration).
//! The test `impact_prediction` measures how close this is to the runs' peaks.

use forcenav_control::controller::Controller;
use forcenav_control::field::NavigationField;
use forcenav_control::math::{vec2, Vec2};
use forcenav_control::robot::PointMass;
use forcenav_control::supervisor::Mode;
use serde::Serialize;

use crate::scenario::Model;
use crate::world::contact::World;
use crate::world::point_plant::integrate_plant;
use crate::world::sensor::{ForceSensor, SensorParams};
use crate::world::shapes::{PointQuery, Shape};

/// The stated impact-force limit when the sensor has no saturation (N): a 10 N range is a
/// common small six-axis force/torque sensor's, 100 × fig05's f_d = 0.1 N. With
/// `sensor.saturation` set, the limit is the saturation: above it the measured force, and
/// with it the cancellation (3), is wrong.
pub const DEFAULT_FORCE_LIMIT: f64 = 10.0;

/// Where the free motion first meets the world.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Approach {
    /// Hit point on the gradient path (m).
    pub hit: (f64, f64),
    /// Approach velocity −∇φ̃/K_D,free at the hit (m/s).
    pub velocity: (f64, f64),
    /// The surface's outward unit normal at the hit.
    pub normal: (f64, f64),
    /// Speed into the surface, −vᵀn (m/s).
    pub normal_speed: f64,
}

/// The predicted impact at one approach.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ImpactPeak {
    /// Speed into the surface (m/s).
    pub normal_speed: f64,
    /// Tangential speed (m/s).
    pub tangential_speed: f64,
    /// Peak contact force (N), worst over the touch phases.
    pub peak_force: f64,
    /// Peak penetration (m).
    pub peak_penetration: f64,
    /// From the touch to the supervisor's switch into contact mode (s), at the worst phase.
    pub detection_delay: f64,
    /// Smallest peak over the touch phases (N): the spread the phase of the touch makes.
    pub peak_force_min: f64,
}

/// Everything `forcenav check` says about impacts.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ImpactReport {
    /// The first hit of the free motion, if the gradient path meets an obstacle.
    pub approach: Option<Approach>,
    /// The prediction at that hit.
    pub at_hit: Option<ImpactPeak>,
    /// The largest ‖∇φ̃‖/K_D,free along the gradient path (m/s).
    pub worst_speed: f64,
    /// The prediction at the worst speed, at normal incidence.
    pub worst: ImpactPeak,
    /// The limit compared with (N).
    pub limit: f64,
    /// Where the limit comes from.
    pub limit_source: String,
    /// The free-motion speed limit `field.v_max` in force (m/s; 0 = none).
    pub v_max: f64,
    /// The largest terminal speed ‖∇φ̃‖/K_D,free of the free motion on the known map: over a
    /// 201 × 201 grid of the known free space where φ ≤ φ(x_start)
    /// (`field::reshape::max_gradient`; m/s). v_max for the quadratic field (when the start
    /// lies beyond r₀); up to ρ·v_max for the others (paper-notes §2.19).
    pub speed_bound: f64,
}

/// The ramp field of the impact simulation: φ = φ_r + gᵀx.
struct Ramp {
    g: Vec2,
    phi_r: f64,
}

impl NavigationField for Ramp {
    fn eval(&self, x: Vec2) -> (f64, Vec2) {
        (self.phi_r + self.g.dot(&x), self.g)
    }
}

/// Traces the free motion's gradient path −∇φ̃ from the start, in steps of 0.1 mm (at most
/// 10⁵ of them), until it meets an obstacle of the world (then the hit, bisected to 1 nm) or
/// stops (‖∇φ̃‖ below 10⁻⁹ or φ̃ below the convergence tolerance's). Returns the hit, if any,
/// and the largest ‖∇φ̃‖/K_D,free on the path.
pub fn approach(model: &Model) -> (Option<Approach>, f64) {
    let kd = model.supervisor.k_d_free;
    let field = &model.field;
    let sdf = |x: Vec2| {
        model
            .world
            .obstacles
            .iter()
            .map(|o| o.signed_distance(x))
            .fold(f64::INFINITY, f64::min)
    };
    let ds = 1e-4;
    let mut x = model.start;
    let mut worst = field.grad(x).norm() / kd;
    for _ in 0..100_000 {
        let (_, g) = field.eval(x);
        let gn = g.norm();
        if gn < 1e-9 || (x - model.goal).norm() < model.converge_tol {
            break;
        }
        let next = x - g / gn * ds;
        worst = worst.max(field.grad(next).norm() / kd);
        if sdf(next) <= 0.0 {
            let (mut lo, mut hi) = (x, next);
            while (hi - lo).norm() > 1e-9 {
                let mid = 0.5 * (lo + hi);
                if sdf(mid) <= 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            let o = model
                .world
                .obstacles
                .iter()
                .min_by(|a, b| a.signed_distance(lo).total_cmp(&b.signed_distance(lo)))
                .expect("an obstacle was hit");
            let n = o.project(lo).normal;
            let v = -field.grad(lo) / kd;
            return (
                Some(Approach {
                    hit: (lo.x, lo.y),
                    velocity: (v.x, v.y),
                    normal: (n.x, n.y),
                    normal_speed: -v.dot(&n),
                }),
                worst,
            );
        }
        x = next;
    }
    (None, worst)
}

/// The peak force of the sampled closed loop hitting a flat wall at `normal_speed` (m/s,
/// > 0) with `tangential_speed` along it (see the module doc).
pub fn impact_peak(model: &Model, normal_speed: f64, tangential_speed: f64) -> ImpactPeak {
    let mut worst: Option<ImpactPeak> = None;
    let mut min_peak = f64::INFINITY;
    for phase in [0.25, 0.5, 0.75, 1.0] {
        let p = impact_at_phase(model, normal_speed, tangential_speed, phase);
        min_peak = min_peak.min(p.peak_force);
        if worst.is_none_or(|w| p.peak_force > w.peak_force) {
            worst = Some(p);
        }
    }
    ImpactPeak {
        peak_force_min: min_peak,
        ..worst.expect("four phases")
    }
}

/// One impact: the wall is y ≤ 0 (a long capsule's flat face), the robot starts at rest
/// relative to its approach, (2 + `phase`) periods of travel above it.
fn impact_at_phase(model: &Model, vn: f64, vt: f64, phase: f64) -> ImpactPeak {
    let w = &model.world;
    let wall = Shape::Capsule {
        a: vec2(-1e3, -1.0),
        b: vec2(1e3, -1.0),
        radius: 1.0,
    };
    let world = World::new(vec![wall], w.stiffness, w.damping, w.friction, 2e3);
    let dt = model.period;
    let v0 = vec2(vt, -vn);
    let field = Ramp {
        g: -model.supervisor.k_d_free * v0,
        phi_r: 1e3,
    };
    let mut ctl = Controller::new(
        PointMass {
            mass: model.model_mass,
        },
        field,
        model.supervisor.clone(),
    );
    let mut sensor = ForceSensor::with_params(
        SensorParams {
            noise_sigma: 0.0,
            bias: Vec2::zeros(),
            drift_sigma: 0.0,
            ..model.sensor
        },
        dt,
        0,
    );
    let mut x = vec2(0.0, vn * dt * (2.0 + phase));
    let mut v = v0;
    let (mut peak, mut pen) = (0.0f64, 0.0f64);
    let mut touch: Option<f64> = None;
    let mut detected: Option<f64> = None;
    let steps = (1.0 / dt).ceil() as u64 + 3;
    for k in 0..steps * 2 {
        let t = k as f64 * dt;
        if touch.is_some_and(|t0| t - t0 > 1.0) {
            break;
        }
        let c = world.contact(x, v);
        let f_meas = sensor.measure(-c.force_on_robot);
        let u = ctl.step_xy(t, x, v, f_meas);
        if detected.is_none() && ctl.supervisor().mode() == Mode::Contact {
            detected = Some(t);
        }
        let (x1, v1, fmax, pmax) = integrate_plant(&world, model.mass, u, x, v, dt, model.substeps);
        if touch.is_none() && pmax > 0.0 {
            // The touch within this period, at the approach speed: y(t) = y_k − v_n (t − t_k).
            touch = Some(t + (x.y / vn).clamp(0.0, dt));
        }
        peak = peak.max(fmax);
        pen = pen.max(pmax);
        x = x1;
        v = v1;
    }
    let t0 = touch.unwrap_or(f64::NAN);
    ImpactPeak {
        normal_speed: vn,
        tangential_speed: vt,
        peak_force: peak,
        peak_penetration: pen,
        detection_delay: detected.map_or(f64::NAN, |t| t - t0),
        peak_force_min: peak,
    }
}

/// The impact report of `model`: the first hit of its free motion and the worst case.
pub fn impact_report(model: &Model) -> ImpactReport {
    let (app, worst_speed) = approach(model);
    let at_hit = app.map(|a| {
        let n = vec2(a.normal.0, a.normal.1);
        let v = vec2(a.velocity.0, a.velocity.1);
        let vt = (v + a.normal_speed * n).norm();
        impact_peak(model, a.normal_speed.max(1e-9), vt)
    });
    let worst = impact_peak(model, worst_speed.max(1e-9), 0.0);
    let (limit, limit_source) = if model.sensor.saturation > 0.0 {
        (model.sensor.saturation, "sensor.saturation".to_string())
    } else {
        (
            DEFAULT_FORCE_LIMIT,
            format!("default {DEFAULT_FORCE_LIMIT} N (no sensor.saturation)"),
        )
    };
    let speed_bound = forcenav_control::field::reshape::max_gradient(
        &model.field,
        model.world.workspace_radius,
        201,
        model.field.eval_raw(model.start).0,
    ) / model.supervisor.k_d_free;
    ImpactReport {
        speed_bound,
        approach: app,
        at_hit,
        worst_speed,
        worst,
        limit,
        limit_source,
        v_max: model.spec.field.v_max,
    }
}
