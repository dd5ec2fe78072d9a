//! The `space` stage of the compiler: a scenario whose start and goal have three components is
//! a 3-D one — a point mass among [`Shape3`](crate::world::shapes::Shape3) obstacles
//! ([`SpaceModel`]).
//!
//! What it checks: start and goal of one dimension; in space a point mass driven by the hybrid
//! controller, the quadratic field with no known map, every obstacle a 3-D kind
//! ([`ObstacleSpec::validate3`]), a 3-component sensor bias, and start and goal in the
//! workspace ball, outside every obstacle. What it is not: the planar stages, which a 3-D
//! scenario skips where they read planar geometry (the world's shapes, the known map, the
//! arm).

use forcenav_control::controller::Controller;
use forcenav_control::field::{Field, Quadratic};
use forcenav_control::math::Vec3;
use forcenav_control::robot::PointMass;
use forcenav_control::supervisor::SupervisorConfig;

use crate::scenario::diagnostics::ScenarioError;
use crate::scenario::obstacles::{coords, v3};
use crate::scenario::spec::{ControllerKindChoice, FieldChoice, RobotKind, Spec};
use crate::space::SpaceModel;
use crate::world::contact::World;
use crate::world::sensor::SensorParams;

/// The dimension of a scenario, 2 or 3, from its start and goal (which must agree).
pub(super) fn dimension(s: &Spec) -> Result<usize, ScenarioError> {
    let n = s.start.len();
    if n != 2 && n != 3 {
        return Err(ScenarioError::invalid(
            "start",
            format!("start has {n} components: [x, y] in the plane or [x, y, z] in space"),
        ));
    }
    coords("start", &s.start, n)?;
    coords("goal", &s.goal, n)?;
    Ok(n)
}

/// The planar stand-ins a 3-D model carries in its planar fields: start and goal projected on
/// z = 0.
pub(super) fn projected(p: &[f64]) -> forcenav_control::math::Vec2 {
    forcenav_control::math::vec2(p[0], p[1])
}

/// What of the scenario a 3-D world accepts: the point mass, the hybrid controller, the
/// quadratic field without known map or learning, 3-D obstacles.
pub(super) fn check_space(s: &Spec) -> Result<(), ScenarioError> {
    if s.robot.kind != RobotKind::PointMass {
        return Err(ScenarioError::invalid(
            "robot.kind",
            "the arm is planar: a 3-D world (start and goal with three components) takes robot.kind = \"point_mass\"",
        ));
    }
    if s.controller.kind != ControllerKindChoice::Hybrid {
        return Err(ScenarioError::invalid(
            "controller.kind",
            format!(
                "controller.kind = \"{}\" is planar: a 3-D world runs the hybrid controller",
                s.controller.kind
            ),
        ));
    }
    if s.field.kind != FieldChoice::Quadratic || !s.field.known.is_empty() {
        return Err(ScenarioError::invalid(
            "field.kind",
            "a 3-D world has no known map: field.kind = \"quadratic\" and no field.known",
        ));
    }
    if s.field.learn_touched {
        return Err(ScenarioError::invalid(
            "field.learn_touched",
            "learning touched points into φ is planar",
        ));
    }
    for (i, o) in s.world.obstacles.iter().enumerate() {
        o.validate3(&format!("world.obstacles[{i}]"))?;
    }
    Ok(())
}

/// The 3-D sensor's corruption: the planar one's with a 3-component bias (`[0, 0]`, the
/// default, is read as zero).
fn sensor3(s: &Spec, planar: &SensorParams) -> Result<SensorParams<3>, ScenarioError> {
    let b = &s.sensor.bias;
    let bias = if b.iter().all(|&c| c == 0.0) {
        Vec3::zeros()
    } else {
        coords("sensor.bias", b, 3)?;
        v3(b)
    };
    Ok(SensorParams {
        noise_sigma: planar.noise_sigma,
        bias,
        drift_sigma: planar.drift_sigma,
        lowpass_hz: planar.lowpass_hz,
        saturation: planar.saturation,
        quantization: planar.quantization,
    })
}

/// The spatial model of a 3-D scenario that [`check_space`] accepted: its world, field (the
/// planar field's scale and speed limit about the 3-D goal), sensor and point controller.
pub(super) fn build_space(
    s: &Spec,
    planar_field: &Field,
    planar_sensor: &SensorParams,
    supervisor: &SupervisorConfig,
    model_mass: f64,
) -> Result<SpaceModel, ScenarioError> {
    let (start, goal) = (v3(&s.start), v3(&s.goal));
    let w = &s.world;
    let world = World::new(
        w.obstacles.iter().map(|o| o.to_shape3()).collect(),
        w.stiffness,
        w.damping,
        w.friction,
        w.workspace.radius,
    );
    for (name, p) in [("start", start), ("goal", goal)] {
        let r = world.workspace_radius;
        if p.norm() >= r {
            return Err(ScenarioError::invalid(
                name,
                format!(
                    "{name} ({}, {}, {}) is outside the workspace of radius {r}",
                    p.x, p.y, p.z
                ),
            ));
        }
        for (i, o) in world.obstacles.iter().enumerate() {
            let d = o.signed_distance(p);
            if d <= 0.0 {
                return Err(ScenarioError::invalid(
                    name,
                    format!(
                        "{name} ({}, {}, {}) is inside or on obstacle world.obstacles[{i}] ({}; signed distance {d} m)",
                        p.x, p.y, p.z, o.kind()
                    ),
                ));
            }
        }
    }
    let field = Quadratic {
        goal,
        scale: planar_field.scale,
        reshape: planar_field.reshape,
    };
    let controller = Controller::new(
        PointMass { mass: model_mass },
        field.clone(),
        supervisor.clone(),
    );
    Ok(SpaceModel {
        start,
        goal,
        world,
        field,
        sensor: sensor3(s, planar_sensor)?,
        controller,
    })
}
