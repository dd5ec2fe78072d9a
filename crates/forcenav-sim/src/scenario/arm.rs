//! Compiling `[robot.arm]`: the manipulator models (kinematic, true and controller's), the
//! start configuration (given, or by inverse kinematics of the start) and the arm controller's
//! configuration.
//!
//! What it is not: the arm's kinematics and dynamics live in `forcenav_control::arm`; its
//! plant in [`crate::world::arm_plant`].

use forcenav_control::arm::{paper_3r, paper_3r_start, ArmModel};
use forcenav_control::arm_control::{AntiWindup, ArmParams, NullSpaceGradient};
use forcenav_control::math::{vec2, Vec2};

use super::arm_spec::ArmSpec;
use super::diagnostics::{finite, finite_pair, non_negative, positive, v, ScenarioError};
use super::spec::{AntiWindupChoice, NullSpaceChoice, Spec};

/// Joint angles that put the tip of `arm` at `start`, for an arm without `q0`: damped least
/// squares from zig-zag seeds (alternating ±0.5 rad, then ±1 rad, then all 0.3 rad), the
/// first that reaches the start within 1e-10 m.
fn ik_start(arm: &forcenav_control::arm::ArmModel, start: Vec2) -> Result<Vec<f64>, ScenarioError> {
    let n = arm.n_links();
    let seeds = [
        (0..n)
            .map(|i| if i % 2 == 0 { 0.5 } else { -0.5 })
            .collect::<Vec<_>>(),
        (0..n)
            .map(|i| if i % 2 == 0 { 1.0 } else { -1.0 })
            .collect(),
        vec![0.3; n],
    ];
    let mut best = f64::INFINITY;
    for seed in &seeds {
        match forcenav_control::arm::tip_inverse_kinematics(arm, start, seed, 1e-10, 500) {
            Ok(q) => return Ok(q),
            Err(e) => best = best.min(e),
        }
    }
    Err(ScenarioError::invalid(
        "robot.arm.q0",
        format!(
            "no q0 given and the tip cannot reach start ({}, {}): the closest is {best:.3e} m away (reach {:.4} m); give robot.arm.q0",
            start.x,
            start.y,
            arm.reach()
        ),
    ))
}

/// The compiled manipulator of an arm scenario.
#[derive(Clone, Debug)]
pub struct ArmSetup {
    /// True model (the plant).
    pub true_model: forcenav_control::arm::ArmModel,
    /// The controller's kinematics.
    pub kinematics: forcenav_control::arm::ArmModel,
    /// The controller's computed-torque model (Table 3 errors).
    pub dynamics: forcenav_control::arm::ArmModel,
    /// The arm controller's own parameters; the period, f_on and the known map come from the
    /// supervisor's configuration and the field when the robot is built
    /// (`ArmRobot::with_supervisor`).
    pub params: ArmParams,
    /// Initial joint angles (rad).
    pub q0: Vec<f64>,
    /// Link capsule radius (m).
    pub link_radius: f64,
    /// Contact sampling spacing along links (m).
    pub sample_spacing: f64,
    /// The actuator limits and the safety check's limits.
    pub limits: ArmLimits,
}

/// The actuator and safety limits of `[robot.arm]`, one entry per joint.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmLimits {
    /// Whether they are applied (`robot.arm.limits`): torques saturated, θ̇_d limited, a run
    /// that breaks a limit ends `unsafe`. When false they are only reported.
    pub enforced: bool,
    /// |τ_j| limits (N·m).
    pub torque: Vec<f64>,
    /// |θ̇_j| limits (rad/s).
    pub rate: Vec<f64>,
    /// True tip contact force limit (N).
    pub tip_force: f64,
    /// Link penetration limit (m).
    pub link_penetration: f64,
}

/// The share of `rate_limit` the controller may command (θ̇_d of (13)): the rest is left for
/// the joint loop's tracking error, so that the drives' limit is not reached by a transient.
pub const RATE_COMMAND_SHARE: f64 = 0.5;

/// `values` (one, or one per joint) as n per-joint values, each positive and finite.
fn per_joint(key: &str, values: &[f64], n: usize) -> Result<Vec<f64>, ScenarioError> {
    let out = match values.len() {
        1 => vec![values[0]; n],
        k if k == n => values.to_vec(),
        k => {
            return Err(ScenarioError::invalid(
                key,
                format!("expected one value or {n} (one per joint), found {k}"),
            ))
        }
    };
    for (i, x) in out.iter().enumerate() {
        if !(x.is_finite() && *x > 0.0) {
            return Err(ScenarioError::invalid(
                &format!("{key}[{i}]"),
                format!("expected a positive finite limit, found {x}"),
            ));
        }
    }
    Ok(out)
}

/// The smallest supported sizes (m) of `[robot.arm]`: below them a step would be unbounded
/// (found by fuzzing: 1e-300 m spacings hung the contact march and exhausted memory with
/// control points).
const MIN_CONTROL_POINT_SPACING: f64 = 1e-3;
/// See [`MIN_CONTROL_POINT_SPACING`].
const MIN_CONTACT_SAMPLE_SPACING: f64 = 1e-5;
/// See [`MIN_CONTROL_POINT_SPACING`].
const MIN_TOUCH_SPACING: f64 = 1e-5;
/// See [`MIN_CONTROL_POINT_SPACING`].
const MIN_LINK_RADIUS: f64 = 1e-5;

/// The largest `robot.arm.touch_capacity` (touched points) supported.
const MAX_TOUCH_CAPACITY: usize = 1 << 22;

/// The arm of `s`; a relative `robot.arm.urdf` is resolved against `base_dir` when given.
pub(crate) fn compile_arm(
    s: &Spec,
    base_dir: Option<&std::path::Path>,
) -> Result<ArmSetup, ScenarioError> {
    let a = s.robot.arm.clone().ok_or_else(|| {
        ScenarioError::invalid(
            "robot.arm",
            "robot.kind = \"arm\" needs a [robot.arm] table",
        )
    })?;
    let base = base_model(&a, base_dir)?;
    let models = arm_models(&a, base)?;
    check_arm_values(&a)?;
    let n = models.true_model.n_links();
    let q0 = start_configuration(&a, &models.kinematics, vec2(s.start[0], s.start[1]))?;
    let limits = compile_limits(&a, n)?;
    let params = compile_params(&a, n, &limits, s)?;
    Ok(ArmSetup {
        true_model: models.true_model,
        kinematics: models.kinematics,
        dynamics: models.dynamics,
        params,
        q0,
        link_radius: a.link_radius,
        sample_spacing: a.contact_sample_spacing,
        limits,
    })
}

/// The arm `robot.arm.builtin` or `robot.arm.urdf` names (exactly one of them), as given.
fn base_model(a: &ArmSpec, base_dir: Option<&std::path::Path>) -> Result<ArmModel, ScenarioError> {
    match (&a.builtin, &a.urdf) {
        (Some(b), None) => match b.as_str() {
            "paper-3r" => Ok(paper_3r()),
            other => Err(ScenarioError::invalid(
                "robot.arm.builtin",
                format!("expected \"paper-3r\", found \"{other}\""),
            )),
        },
        (None, Some(path)) => {
            let path = std::path::Path::new(path);
            let path = match base_dir {
                Some(dir) if path.is_relative() => dir.join(path),
                _ => path.to_path_buf(),
            };
            forcenav_control::urdf::load_arm(&path)
                .map_err(|e| ScenarioError::invalid("robot.arm.urdf", e.to_string()))
        }
        _ => Err(ScenarioError::invalid(
            "robot.arm",
            "set exactly one of robot.arm.builtin and robot.arm.urdf",
        )),
    }
}

/// The three models of an arm: the true one, the controller's computed-torque model and
/// the controller's kinematics.
struct ArmModels {
    true_model: ArmModel,
    dynamics: ArmModel,
    kinematics: ArmModel,
}

/// The true arm (`base` under `robot.arm.gravity`) and the controller's models: the
/// dynamics scaled by the Table 3 errors, the kinematics the true arm's unless
/// `robot.arm.model_error_in_kinematics`.
fn arm_models(a: &ArmSpec, base: ArmModel) -> Result<ArmModels, ScenarioError> {
    finite_pair("robot.arm.gravity", &a.gravity)?;
    let g = v(a.gravity);
    let true_model = base
        .with_gravity(g)
        .map_err(|e| ScenarioError::invalid("robot.arm.gravity", e.to_string()))?;
    positive("robot.arm.model_length_scale", a.model_length_scale)?;
    positive("robot.arm.model_mass_scale", a.model_mass_scale)?;
    let dynamics = true_model
        .scaled(a.model_length_scale, a.model_mass_scale)
        .map_err(|e| ScenarioError::invalid("robot.arm.model_length_scale", e.to_string()))?;
    let kinematics = if a.model_error_in_kinematics {
        dynamics.clone()
    } else {
        true_model.clone()
    };
    Ok(ArmModels {
        true_model,
        dynamics,
        kinematics,
    })
}

/// The arm controller's scalar values and sizes: positive, within the supported sizes
/// ([`MIN_CONTROL_POINT_SPACING`] …, [`MAX_TOUCH_CAPACITY`]).
fn check_arm_values(a: &ArmSpec) -> Result<(), ScenarioError> {
    for (name, x) in [
        ("robot.arm.k_vj", a.k_vj),
        ("robot.arm.control_point_spacing", a.control_point_spacing),
        ("robot.arm.touch_spacing", a.touch_spacing),
        ("robot.arm.touch_d", a.touch_d),
        ("robot.arm.link_radius", a.link_radius),
        ("robot.arm.contact_sample_spacing", a.contact_sample_spacing),
        ("robot.arm.pinv_eps", a.pinv_eps),
    ] {
        positive(name, x)?;
    }
    non_negative("robot.arm.k_o", a.k_o)?;
    for (name, x, lo) in [
        (
            "robot.arm.control_point_spacing",
            a.control_point_spacing,
            MIN_CONTROL_POINT_SPACING,
        ),
        (
            "robot.arm.contact_sample_spacing",
            a.contact_sample_spacing,
            MIN_CONTACT_SAMPLE_SPACING,
        ),
        (
            "robot.arm.touch_spacing",
            a.touch_spacing,
            MIN_TOUCH_SPACING,
        ),
        ("robot.arm.link_radius", a.link_radius, MIN_LINK_RADIUS),
    ] {
        if x < lo {
            return Err(ScenarioError::invalid(
                name,
                format!("{x} m is below the smallest supported {lo} m"),
            ));
        }
    }
    if a.xd_error_limit.is_nan() || a.xd_error_limit <= 0.0 {
        return Err(ScenarioError::invalid(
            "robot.arm.xd_error_limit",
            format!(
                "expected a positive number or inf, found {}",
                a.xd_error_limit
            ),
        ));
    }
    non_negative(
        "robot.arm.force_compensation_limit",
        a.force_compensation_limit,
    )?;
    non_negative("robot.arm.pinv_lambda", a.pinv_lambda)?;
    if a.touch_capacity == 0 || a.touch_capacity > MAX_TOUCH_CAPACITY {
        return Err(ScenarioError::invalid(
            "robot.arm.touch_capacity",
            format!(
                "expected 1 … {MAX_TOUCH_CAPACITY}, found {}",
                a.touch_capacity
            ),
        ));
    }
    Ok(())
}

/// The start configuration: `robot.arm.q0` (one finite angle per joint), else the paper's
/// for the built-in paper-3r, else the inverse kinematics of `start` by the controller's
/// `kinematics` (paper-notes §2.16a).
fn start_configuration(
    a: &ArmSpec,
    kinematics: &ArmModel,
    start: Vec2,
) -> Result<Vec<f64>, ScenarioError> {
    let n = kinematics.n_links();
    match &a.q0 {
        Some(q) => {
            if q.len() != n {
                return Err(ScenarioError::invalid(
                    "robot.arm.q0",
                    format!("expected {n} joint angles, found {}", q.len()),
                ));
            }
            for (i, x) in q.iter().enumerate() {
                finite(&format!("robot.arm.q0[{i}]"), *x)?;
            }
            Ok(q.clone())
        }
        None if a.builtin.as_deref() == Some("paper-3r") => Ok(paper_3r_start().to_vec()),
        None => ik_start(kinematics, start),
    }
}

/// The actuator and safety limits of an `n`-joint arm.
fn compile_limits(a: &ArmSpec, n: usize) -> Result<ArmLimits, ScenarioError> {
    positive("robot.arm.tip_force_limit", a.tip_force_limit)?;
    positive("robot.arm.link_penetration_limit", a.link_penetration_limit)?;
    Ok(ArmLimits {
        enforced: a.limits,
        torque: per_joint("robot.arm.torque_limit", &a.torque_limit, n)?,
        rate: per_joint("robot.arm.rate_limit", &a.rate_limit, n)?,
        tip_force: a.tip_force_limit,
        link_penetration: a.link_penetration_limit,
    })
}

/// The arm controller's own parameters ([`ArmParams`]) for an `n`-link arm with `limits`,
/// in scenario `s` (its control rate and goal).
fn compile_params(
    a: &ArmSpec,
    n: usize,
    limits: &ArmLimits,
    s: &Spec,
) -> Result<ArmParams, ScenarioError> {
    // 0: no limit, (16) as printed.
    let force_compensation_limit = if a.force_compensation_limit == 0.0 {
        f64::INFINITY
    } else {
        a.force_compensation_limit
    };
    let anti_windup = match a.anti_windup {
        AntiWindupChoice::LeadOnly => AntiWindup::LeadOnly,
        AntiWindupChoice::Symmetric => AntiWindup::Symmetric,
    };
    let null_space = match a.null_space {
        NullSpaceChoice::Log => NullSpaceGradient::Log,
        NullSpaceChoice::Product => NullSpaceGradient::Product,
        NullSpaceChoice::Bounded => NullSpaceGradient::Bounded,
    };
    let rate_command_limit = if limits.enforced {
        limits.rate.iter().map(|r| r * RATE_COMMAND_SHARE).collect()
    } else {
        Vec::new()
    };
    let sensing = compile_sensing(a, s.sim.control_rate)?;
    let detour = compile_detour(a, n, vec2(s.goal[0], s.goal[1]))?;
    Ok(ArmParams {
        k_vj: a.k_vj,
        k_o: a.k_o,
        control_point_spacing: a.control_point_spacing,
        touch_spacing: a.touch_spacing,
        touch_capacity: a.touch_capacity,
        touch_d: a.touch_d,
        pinv_lambda: a.pinv_lambda,
        pinv_eps: a.pinv_eps,
        xd_error_limit: a.xd_error_limit,
        null_space,
        sensing,
        rate_command_limit,
        detour,
        force_compensation_limit,
        anti_windup,
    })
}

/// `robot.arm.detour` and its keys (`detour_*`): the joint-space detour of an arm of at most
/// three links.
fn compile_detour(
    a: &super::arm_spec::ArmSpec,
    n: usize,
    goal: Vec2,
) -> Result<Option<forcenav_control::arm_control::DetourConfig>, ScenarioError> {
    use super::arm_spec::DetourChoice;
    use forcenav_control::arm_control::detour::DETOUR_MAX_LINKS;
    if a.detour == DetourChoice::Off {
        return Ok(None);
    }
    if n > DETOUR_MAX_LINKS {
        return Err(ScenarioError::invalid(
            "robot.arm.detour",
            format!(
                "\"plan\" searches a grid over the joint angles of arms of at most {DETOUR_MAX_LINKS} links; this arm has {n} (set \"off\")"
            ),
        ));
    }
    for (name, x) in [
        ("robot.arm.detour_after", a.detour_after),
        ("robot.arm.detour_step", a.detour_step),
        ("robot.arm.detour_clearance", a.detour_clearance),
        ("robot.arm.detour_speed", a.detour_speed),
        ("robot.arm.detour_goal_tol", a.detour_goal_tol),
    ] {
        positive(name, x)?;
    }
    if a.detour_step < 2e-3 {
        return Err(ScenarioError::invalid(
            "robot.arm.detour_step",
            format!(
                "{} m is below the smallest supported 0.002 m (the grid would hold over 10⁹ cells)",
                a.detour_step
            ),
        ));
    }
    if a.detour_clearance < 0.5 * a.detour_step {
        return Err(ScenarioError::invalid(
            "robot.arm.detour_clearance",
            format!(
                "{} m is below half of detour_step = {} m: the motion between two grid cells could then bring a link onto a touched point",
                a.detour_clearance, a.detour_step
            ),
        ));
    }
    if a.detour_max > 1000 {
        return Err(ScenarioError::invalid(
            "robot.arm.detour_max",
            format!("expected 0 … 1000, found {}", a.detour_max),
        ));
    }
    Ok(Some(detour_config(a, goal)))
}

/// The detour's configuration from the `detour_*` keys and the link radius, towards `goal`.
pub(crate) fn detour_config(
    a: &super::arm_spec::ArmSpec,
    goal: Vec2,
) -> forcenav_control::arm_control::DetourConfig {
    forcenav_control::arm_control::DetourConfig {
        goal,
        after: a.detour_after,
        step: a.detour_step,
        clearance: a.detour_clearance,
        link_radius: a.link_radius,
        speed: a.detour_speed,
        goal_tol: a.detour_goal_tol,
        max_detours: a.detour_max,
    }
}

/// The momentum observer's configuration from the `observer_*` keys and the link radius.
pub(crate) fn observer_config(
    a: &super::arm_spec::ArmSpec,
) -> forcenav_control::arm_control::ObserverConfig {
    forcenav_control::arm_control::ObserverConfig {
        gain: a.observer_gain,
        threshold: a.observer_threshold,
        model_error: a.observer_model_error,
        persistence: a.observer_persistence,
        link_radius: a.link_radius,
    }
}

/// `robot.arm.sensing` and the momentum observer's keys (`observer_*`).
fn compile_sensing(
    a: &super::arm_spec::ArmSpec,
    control_rate: f64,
) -> Result<forcenav_control::arm_control::Sensing, ScenarioError> {
    use super::arm_spec::SensingChoice;
    use forcenav_control::arm_control::Sensing;
    positive("robot.arm.observer_gain", a.observer_gain)?;
    if a.sensing == SensingChoice::TipTorque && a.observer_gain >= control_rate {
        return Err(ScenarioError::invalid(
            "robot.arm.observer_gain",
            format!(
                "{} 1/s at a control rate of {control_rate} Hz: the discrete observer needs \
                 observer_gain < control_rate",
                a.observer_gain
            ),
        ));
    }
    non_negative("robot.arm.observer_threshold", a.observer_threshold)?;
    non_negative("robot.arm.observer_model_error", a.observer_model_error)?;
    if !(1..=1000).contains(&a.observer_persistence) {
        return Err(ScenarioError::invalid(
            "robot.arm.observer_persistence",
            format!(
                "expected 1 … 1000 samples, found {}",
                a.observer_persistence
            ),
        ));
    }
    Ok(match a.sensing {
        SensingChoice::Tip => Sensing::Tip,
        SensingChoice::TipTorque => Sensing::TipTorque(observer_config(a)),
    })
}

/// Smallest clearance (signed distance − `radius`) of the segment `a`–`b` from `shape`, and
/// the arc length where it is smallest, sampled every `radius / 2` (at most 1 mm) from `a`.
fn segment_clearance(
    shape: &crate::world::shapes::Shape,
    a: Vec2,
    b: Vec2,
    radius: f64,
) -> (f64, f64) {
    use crate::world::shapes::PointQuery;
    let len = (b - a).norm();
    let step = (0.5 * radius).min(1e-3);
    let k = (len / step).ceil().max(1.0) as usize;
    let mut best = (f64::INFINITY, 0.0);
    for i in 0..=k {
        let s = len * i as f64 / k as f64;
        let p = if len > 0.0 {
            a + (b - a) * (s / len)
        } else {
            a
        };
        let c = shape.signed_distance(p) - radius;
        if c < best.0 {
            best = (c, s);
        }
    }
    best
}

/// The checks of an arm scenario against its world, run by the compiler once the world is
/// built: the goal within the arm's reach ([`check_goal_in_reach`]); no link nor the base
/// overlapping an obstacle at the start configuration ([`check_start_clear`]); and, for a
/// 3-link arm, some configuration that places the tip at the goal with every link clear of
/// every obstacle ([`check_goal_placeable`]). Lengths are the true arm's. Errors name the
/// key: `goal`, or `world.obstacles[i]` for an overlap at the start.
pub(crate) fn check_arm_world(
    a: &ArmSetup,
    world: &crate::world::contact::World,
    goal: Vec2,
) -> Result<(), ScenarioError> {
    let lengths: Vec<f64> = a.true_model.links().iter().map(|l| l.length).collect();
    check_goal_in_reach(&lengths, goal)?;
    check_start_clear(a, world)?;
    if lengths.len() == 3 && !world.obstacles.is_empty() {
        check_goal_placeable(a, world, goal, [lengths[0], lengths[1], lengths[2]])?;
    }
    Ok(())
}

/// The goal within the annulus r_min ≤ ‖x_D‖ ≤ Σ l_i about the base at the origin that the
/// tip of an arm of link `lengths` reaches, with r_min = max(0, 2 max l_i − Σ l_i).
fn check_goal_in_reach(lengths: &[f64], goal: Vec2) -> Result<(), ScenarioError> {
    let reach: f64 = lengths.iter().sum();
    let longest = lengths.iter().copied().fold(0.0, f64::max);
    let inner = (2.0 * longest - reach).max(0.0);
    let r_goal = goal.norm();
    let sum = lengths
        .iter()
        .map(|l| format!("{l}"))
        .collect::<Vec<_>>()
        .join(" + ");
    if r_goal > reach {
        return Err(ScenarioError::invalid(
            "goal",
            format!(
                "goal ({}, {}) is {r_goal:.4} m from the arm's base, beyond its reach {reach:.4} m (links {sum} m)",
                goal.x, goal.y
            ),
        ));
    }
    if r_goal < inner {
        return Err(ScenarioError::invalid(
            "goal",
            format!(
                "goal ({}, {}) is {r_goal:.4} m from the arm's base, inside the {inner:.4} m the tip cannot reach (links {sum} m)",
                goal.x, goal.y
            ),
        ));
    }
    Ok(())
}

/// No obstacle covering the base nor overlapping a link (a capsule of `link_radius`) of the
/// true arm at its start configuration `q0`.
fn check_start_clear(
    a: &ArmSetup,
    world: &crate::world::contact::World,
) -> Result<(), ScenarioError> {
    use crate::world::shapes::PointQuery;
    let model = &a.true_model;
    let r = a.link_radius;
    let n = model.n_links();
    let mut joints = vec![Vec2::zeros(); n + 1];
    model.joint_positions_into(&a.q0, &mut joints);
    for (i, o) in world.obstacles.iter().enumerate() {
        let d_base = o.signed_distance(joints[0]);
        if d_base < r {
            return Err(ScenarioError::invalid(
                &format!("world.obstacles[{i}]"),
                format!(
                    "{} covers the arm's base at ({}, {}) (signed distance {d_base:.4} m, link radius {r} m)",
                    o.kind(),
                    joints[0].x,
                    joints[0].y
                ),
            ));
        }
        for link in 0..n {
            let (c, s) = segment_clearance(o, joints[link], joints[link + 1], r);
            if c < 0.0 {
                return Err(ScenarioError::invalid(
                    &format!("world.obstacles[{i}]"),
                    format!(
                        "{} overlaps link {} of the arm at the start by {:.1} mm ({s:.3} m from its joint; robot.arm.q0 = {:?})",
                        o.kind(),
                        link + 1,
                        -c * MM_PER_M,
                        a.q0
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Millimetres per metre, for the overlap in messages.
const MM_PER_M: f64 = 1e3;

/// The tip orientations a goal placement tries: one per degree.
const PLACEMENT_ORIENTATIONS_DEG: u32 = 360;

/// Some configuration of a 3-link arm of link `lengths` (l₁, l₂, l₃) with its tip at the
/// goal and every link clear of every obstacle: the tip's orientation every 1°
/// ([`PLACEMENT_ORIENTATIONS_DEG`]), both elbows — 720 inverse-kinematics solutions.
fn check_goal_placeable(
    a: &ArmSetup,
    world: &crate::world::contact::World,
    goal: Vec2,
    [l1, l2, l3]: [f64; 3],
) -> Result<(), ScenarioError> {
    let model = &a.true_model;
    let r = a.link_radius;
    let clear = |q: &[f64]| {
        let mut js = [Vec2::zeros(); 4];
        model.joint_positions_into(q, &mut js);
        world
            .obstacles
            .iter()
            .all(|o| (0..3).all(|k| segment_clearance(o, js[k], js[k + 1], r).0 >= 0.0))
    };
    for deg in 0..PLACEMENT_ORIENTATIONS_DEG {
        let psi = (deg as f64).to_radians();
        let w = goal - l3 * Vec2::new(psi.cos(), psi.sin());
        let c2 = (w.norm_squared() - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
        if !(-1.0..=1.0).contains(&c2) {
            continue;
        }
        for sign in [1.0, -1.0] {
            let t2 = sign * c2.acos();
            let t1 = w.y.atan2(w.x) - (l2 * t2.sin()).atan2(l1 + l2 * t2.cos());
            let q = [t1, t2, psi - t1 - t2];
            if clear(&q) {
                return Ok(());
            }
        }
    }
    Err(ScenarioError::invalid(
        "goal",
        format!(
            "no configuration of the arm places its tip at the goal ({}, {}) with every link (radius {r} m) clear of the obstacles: checked the tip's orientation every 1° with both elbows",
            goal.x, goal.y
        ),
    ))
}
