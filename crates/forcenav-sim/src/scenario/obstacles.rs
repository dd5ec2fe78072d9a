//! Obstacle shapes as data: [`ObstacleSpec`], the `[[world.obstacles]]` entries of a scenario
//! file, their validation and their conversion into the world's [`Shape`]s.
//!
//! What it is not: the geometry queries, which are [`crate::world::shapes`]'s.

use serde::{Deserialize, Serialize};

use super::diagnostics::{finite, finite_pair, non_negative, positive, v, ScenarioError};
use crate::world::shapes::Shape;

/// One obstacle shape of a scenario file (`kind = "disk" | "capsule" | "rounded_box" | "group"`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ObstacleSpec {
    /// A disk.
    Disk {
        /// Centre [x, y] (m).
        center: [f64; 2],
        /// Radius (m).
        radius: f64,
    },
    /// A segment a–b with rounded ends.
    Capsule {
        /// End a (m).
        a: [f64; 2],
        /// End b (m).
        b: [f64; 2],
        /// Radius (m).
        radius: f64,
    },
    /// A box with rounded corners.
    RoundedBox {
        /// Centre (m).
        center: [f64; 2],
        /// Half extents of the inner box (m).
        half_extents: [f64; 2],
        /// Rotation (rad).
        #[serde(default)]
        angle: f64,
        /// Corner radius (m).
        radius: f64,
    },
    /// Several shapes forming one obstacle by polynomial smooth union.
    Group {
        /// Blend k (m) of the smooth minimum.
        #[serde(default = "ObstacleSpec::d_blend")]
        blend: f64,
        /// Member shapes.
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
