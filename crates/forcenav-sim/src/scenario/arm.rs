//! Compiling `[robot.arm]`: the manipulator models (kinematic, true and controller's), the
//! start configuration (given, or by inverse kinematics of the start) and the arm controller's
//! configuration.
//!
//! What it is not: the arm's kinematics and dynamics live in `forcenav_control::arm`; its
//! plant in [`crate::world::arm_plant`].

use forcenav_control::arm_control::ArmParams;
use forcenav_control::math::{vec2, Vec2};

use super::diagnostics::{finite, finite_pair, non_negative, positive, v, ScenarioError};
use super::spec::{NullSpaceChoice, Spec};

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
}

/// The arm of `s`; a relative `robot.arm.urdf` is resolved against `base_dir` when given.
pub(crate) fn compile_arm(
    s: &Spec,
    base_dir: Option<&std::path::Path>,
) -> Result<ArmSetup, ScenarioError> {
    use forcenav_control::arm::{paper_3r, paper_3r_start};
    let a = s.robot.arm.clone().ok_or_else(|| {
        ScenarioError::invalid(
            "robot.arm",
            "robot.kind = \"arm\" needs a [robot.arm] table",
        )
    })?;
    let base = match (&a.builtin, &a.urdf) {
        (Some(b), None) => match b.as_str() {
            "paper-3r" => paper_3r(),
            other => {
                return Err(ScenarioError::invalid(
                    "robot.arm.builtin",
                    format!("expected \"paper-3r\", found \"{other}\""),
                ))
            }
        },
        (None, Some(path)) => {
            let path = std::path::Path::new(path);
            let path = match base_dir {
                Some(dir) if path.is_relative() => dir.join(path),
                _ => path.to_path_buf(),
            };
            forcenav_control::urdf::load_arm(&path)
                .map_err(|e| ScenarioError::invalid("robot.arm.urdf", e.to_string()))?
        }
        _ => {
            return Err(ScenarioError::invalid(
                "robot.arm",
                "set exactly one of robot.arm.builtin and robot.arm.urdf",
            ))
        }
    };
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
    // Sizes that would make a step unbounded (found by fuzzing: 1e-300 m spacings hung the
    // contact march and exhausted memory with control points).
    for (name, x, lo) in [
        (
            "robot.arm.control_point_spacing",
            a.control_point_spacing,
            1e-3,
        ),
        (
            "robot.arm.contact_sample_spacing",
            a.contact_sample_spacing,
            1e-5,
        ),
        ("robot.arm.touch_spacing", a.touch_spacing, 1e-5),
        ("robot.arm.link_radius", a.link_radius, 1e-5),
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
    let null_space = match a.null_space {
        NullSpaceChoice::Log => forcenav_control::arm_control::NullSpaceGradient::Log,
        NullSpaceChoice::Product => forcenav_control::arm_control::NullSpaceGradient::Product,
    };
    non_negative("robot.arm.pinv_lambda", a.pinv_lambda)?;
    if a.touch_capacity == 0 || a.touch_capacity > 1 << 22 {
        return Err(ScenarioError::invalid(
            "robot.arm.touch_capacity",
            format!("expected 1 … {}, found {}", 1 << 22, a.touch_capacity),
        ));
    }
    let n = true_model.n_links();
    let q0 = match &a.q0 {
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
            q.clone()
        }
        None if a.builtin.as_deref() == Some("paper-3r") => paper_3r_start().to_vec(),
        // Any other arm: inverse kinematics of the start (paper-notes §2.16a).
        None => ik_start(&kinematics, vec2(s.start[0], s.start[1]))?,
    };
    let params = ArmParams {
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
    };
    Ok(ArmSetup {
        true_model,
        kinematics,
        dynamics,
        params,
        q0,
        link_radius: a.link_radius,
        sample_spacing: a.contact_sample_spacing,
    })
}
