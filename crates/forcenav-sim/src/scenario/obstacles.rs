//! Obstacle shapes as data: [`ObstacleSpec`], the `[[world.obstacles]]` entries of a scenario
//! file, their validation and their conversion into the world's [`Shape`]s.
//!
//! What it is not: the geometry queries, which are [`crate::world::shapes`]'s.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::diagnostics::{finite, finite_pair, non_negative, positive, v, ScenarioError};
use crate::world::shapes::Shape;

/// One obstacle of the true world (`[[world.obstacles]]`): a compact set with a smooth
/// boundary, selected by `kind = "disk" | "capsule" | "rounded_box" | "group"`. The robot
/// does not see it: it feels it through the contact force (7).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ObstacleSpec {
    /// A disk.
    Disk {
        /// Centre [x, y] (m).
        #[schemars(extend("x-unit" = "m"))]
        center: [f64; 2],
        /// Radius (m, > 0).
        #[schemars(extend("x-unit" = "m"))]
        radius: f64,
    },
    /// A segment a–b with rounded ends: the points within `radius` of the segment.
    Capsule {
        /// End a [x, y] (m).
        #[schemars(extend("x-unit" = "m"))]
        a: [f64; 2],
        /// End b [x, y] (m).
        #[schemars(extend("x-unit" = "m"))]
        b: [f64; 2],
        /// Radius (m, > 0).
        #[schemars(extend("x-unit" = "m"))]
        radius: f64,
    },
    /// A box with rounded corners: the points within `radius` of the inner box.
    RoundedBox {
        /// Centre [x, y] (m).
        #[schemars(extend("x-unit" = "m"))]
        center: [f64; 2],
        /// Half extents [hx, hy] of the inner box (m, ≥ 0), before the rotation.
        #[schemars(extend("x-unit" = "m"))]
        half_extents: [f64; 2],
        /// Rotation of the box about its centre, counter-clockwise (rad).
        #[serde(default)]
        #[schemars(extend("x-unit" = "rad"))]
        angle: f64,
        /// Corner radius (m, ≥ 0): the outer box is the inner one grown by it.
        #[schemars(extend("x-unit" = "m"))]
        radius: f64,
    },
    /// Several shapes forming one obstacle by polynomial smooth union (its boundary stays
    /// smooth, as the paper's obstacles are).
    Group {
        /// Blend width k of the polynomial smooth minimum (m, ≥ 0): where two members'
        /// distances differ by less than k their surfaces are blended (outer corners move out
        /// by k/4, inner corners are filleted); 0 is the plain union.
        #[serde(default = "ObstacleSpec::d_blend")]
        #[schemars(extend("x-unit" = "m"))]
        blend: f64,
        /// Member shapes: inline tables `{ kind = "disk" | "capsule" | "rounded_box", … }`
        /// (groups do not nest), at least one.
        members: Vec<ObstacleSpec>,
    },
}

impl ObstacleSpec {
    /// The `kind` as written in a scenario file.
    pub fn kind_name(&self) -> &'static str {
        match self {
            ObstacleSpec::Disk { .. } => "disk",
            ObstacleSpec::Capsule { .. } => "capsule",
            ObstacleSpec::RoundedBox { .. } => "rounded_box",
            ObstacleSpec::Group { .. } => "group",
        }
    }

    fn d_blend() -> f64 {
        0.01
    }

    /// The simulator's shape for this obstacle (what the world is built from).
    pub fn to_shape(&self) -> Shape {
        match self {
            ObstacleSpec::Disk { center, radius } => Shape::Disk {
                center: v(*center),
                radius: *radius,
            },
            ObstacleSpec::Capsule { a, b, radius } => Shape::Capsule {
                a: v(*a),
                b: v(*b),
                radius: *radius,
            },
            ObstacleSpec::RoundedBox {
                center,
                half_extents,
                angle,
                radius,
            } => Shape::RoundedBox {
                center: v(*center),
                half_extents: v(*half_extents),
                angle: *angle,
                radius: *radius,
            },
            ObstacleSpec::Group { blend, members } => Shape::SmoothUnion {
                members: members.iter().map(|m| m.to_shape()).collect(),
                blend: *blend,
            },
        }
    }

    pub(crate) fn validate(&self, path: &str) -> Result<(), ScenarioError> {
        match self {
            ObstacleSpec::Disk { center, radius } => {
                finite_pair(&format!("{path}.center"), center)?;
                positive(&format!("{path}.radius"), *radius)
            }
            ObstacleSpec::Capsule { a, b, radius } => {
                finite_pair(&format!("{path}.a"), a)?;
                finite_pair(&format!("{path}.b"), b)?;
                positive(&format!("{path}.radius"), *radius)
            }
            ObstacleSpec::RoundedBox {
                center,
                half_extents,
                angle,
                radius,
            } => {
                finite_pair(&format!("{path}.center"), center)?;
                finite_pair(&format!("{path}.half_extents"), half_extents)?;
                if half_extents[0] < 0.0 || half_extents[1] < 0.0 {
                    return Err(ScenarioError::invalid(
                        &format!("{path}.half_extents"),
                        "half extents must be ≥ 0",
                    ));
                }
                finite(&format!("{path}.angle"), *angle)?;
                non_negative(&format!("{path}.radius"), *radius)
            }
            ObstacleSpec::Group { blend, members } => {
                non_negative(&format!("{path}.blend"), *blend)?;
                if members.is_empty() {
                    return Err(ScenarioError::invalid(
                        &format!("{path}.members"),
                        "a group needs at least one member",
                    ));
                }
                for (i, m) in members.iter().enumerate() {
                    if matches!(m, ObstacleSpec::Group { .. }) {
                        return Err(ScenarioError::invalid(
                            &format!("{path}.members[{i}]"),
                            "groups do not nest",
                        ));
                    }
                    m.validate(&format!("{path}.members[{i}]"))?;
                }
                Ok(())
            }
        }
    }
}
