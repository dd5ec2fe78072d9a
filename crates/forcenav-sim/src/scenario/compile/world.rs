//! The `world` stage of the compiler: the true world's values and shapes, and the start and
//! goal in its free space.
//!
//! What it is not: the contact physics ([`crate::world::contact`]); the arm's own checks
//! against the world are [`crate::scenario::arm`]'s.

use forcenav_control::math::Vec2;

use crate::scenario::diagnostics::{non_negative, positive, ScenarioError};
use crate::scenario::spec::WorldSpec;
use crate::world::contact::World;
use crate::world::shapes::PointQuery;

/// The values of `[world]` but its obstacles: stiffness, damping, friction, workspace (a 3-D
/// world's obstacles are checked by the `space` stage).
pub(super) fn check_world_values(w: &WorldSpec) -> Result<(), ScenarioError> {
    positive("world.stiffness", w.stiffness)?;
    non_negative("world.damping", w.damping)?;
    non_negative("world.friction", w.friction)?;
    positive("world.workspace.radius", w.workspace.radius)
}

/// The values of `[world]`: stiffness, damping, friction, workspace and every obstacle.
pub(super) fn check_world(w: &WorldSpec) -> Result<(), ScenarioError> {
    check_world_values(w)?;
    for (i, o) in w.obstacles.iter().enumerate() {
        o.validate(&format!("world.obstacles[{i}]"))?;
    }
    Ok(())
}

/// The true world of a `[world]` table that [`check_world`] accepted.
pub(super) fn build_world(w: &WorldSpec) -> World {
    World::new(
        w.obstacles.iter().map(|o| o.to_shape()).collect(),
        w.stiffness,
        w.damping,
        w.friction,
        w.workspace.radius,
    )
}

/// The start and the goal inside the workspace and outside every obstacle. An arm's start
/// is not checked here: it is its configuration `q0`, whose tip the `controller` stage
/// compares with `start`.
pub(super) fn check_endpoints(
    world: &World,
    start: Vec2,
    goal: Vec2,
    arm: bool,
) -> Result<(), ScenarioError> {
    let radius = world.workspace_radius;
    for (name, p) in [("start", start), ("goal", goal)] {
        if name == "start" && arm {
            continue;
        }
        if p.norm() >= radius {
            return Err(ScenarioError::invalid(
                name,
                format!(
                    "{name} ({}, {}) is outside the workspace of radius {radius}",
                    p.x, p.y
                ),
            ));
        }
        for (i, o) in world.obstacles.iter().enumerate() {
            let d = o.signed_distance(p);
            if d <= 0.0 {
                return Err(ScenarioError::invalid(
                    name,
                    format!(
                        "{name} ({}, {}) is inside or on obstacle world.obstacles[{i}] ({}; signed distance {d} m)",
                        p.x, p.y, o.kind()
                    ),
                ));
            }
        }
    }
    Ok(())
}
