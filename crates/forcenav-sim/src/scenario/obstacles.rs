//! Obstacle shapes as data: [`ObstacleSpec`], the `[[world.obstacles]]` entries of a scenario
//! file, and [`KnownSpec`], the `[[field.known]]` entries of the robot's known map; their
//! validation and their conversion into [`Shape`]s (the world's, and the known map's: one
//! geometry, [`forcenav_control::geometry`]).
//!
//! The shape kinds both tables hold (`capsule`, `rounded_box`, `group`) are declared once, by
//! `with_shared_kinds!`: the same fields, units, defaults and validation, each table with
//! its own doc lines.
//!
//! What it is not: the geometry queries, which are [`crate::world::shapes`]'s.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::diagnostics::{finite, finite_pair, non_negative, positive, v, ScenarioError};
use crate::world::shapes::Shape;

/// Declares a `kind`-tagged shape enum: the variants written at the call, then the shape
/// kinds that `[[world.obstacles]]` and `[[field.known]]` share — `capsule`, `rounded_box`
/// and `group` — with one set of fields, units and defaults. The call gives each shared
/// variant's doc comment, and those of the fields the two tables describe in their own words
/// (the box's `angle` and `radius`, the group's `blend` and `members`), so the generated
/// schema keeps each table's text.
macro_rules! with_shared_kinds {
    (
        $(#[$enum_attr:meta])*
        pub enum $name:ident { $($own:tt)* }
        $(#[$capsule:meta])*
        capsule;
        $(#[$rounded_box:meta])*
        rounded_box {
            $(#[$angle:meta])*
            angle;
            $(#[$box_radius:meta])*
            radius;
        }
        $(#[$group:meta])*
        group {
            $(#[$blend:meta])*
            blend;
            $(#[$members:meta])*
            members;
        }
    ) => {
        $(#[$enum_attr])*
        pub enum $name {
            $($own)*
            $(#[$capsule])*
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
            $(#[$rounded_box])*
            RoundedBox {
                /// Centre [x, y] (m).
                #[schemars(extend("x-unit" = "m"))]
                center: [f64; 2],
                /// Half extents [hx, hy] of the inner box (m, ≥ 0), before the rotation.
                #[schemars(extend("x-unit" = "m"))]
                half_extents: [f64; 2],
                $(#[$angle])*
                #[serde(default)]
                #[schemars(extend("x-unit" = "rad"))]
                angle: f64,
                $(#[$box_radius])*
                #[schemars(extend("x-unit" = "m"))]
                radius: f64,
            },
            $(#[$group])*
            Group {
                $(#[$blend])*
                #[serde(default = "d_blend")]
                #[schemars(extend("x-unit" = "m"))]
                blend: f64,
                $(#[$members])*
                members: Vec<ObstacleSpec>,
            },
        }
    };
}

/// Default blend width k of a group (m).
fn d_blend() -> f64 {
    0.01
}

with_shared_kinds! {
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
    }
    /// A segment a–b with rounded ends: the points within `radius` of the segment.
    capsule;
    /// A box with rounded corners: the points within `radius` of the inner box.
    rounded_box {
        /// Rotation of the box about its centre, counter-clockwise (rad).
        angle;
        /// Corner radius (m, ≥ 0): the outer box is the inner one grown by it.
        radius;
    }
    /// Several shapes forming one obstacle by polynomial smooth union (its boundary stays
    /// smooth, as the paper's obstacles are).
    group {
        /// Blend width k of the polynomial smooth minimum (m, ≥ 0): where two members'
        /// distances differ by less than k their surfaces are blended (outer corners move out
        /// by k/4, inner corners are filleted); 0 is the plain union.
        blend;
        /// Member shapes: inline tables `{ kind = "disk" | "capsule" | "rounded_box", … }`
        /// (groups do not nest), at least one.
        members;
    }
}

with_shared_kinds! {
    /// One obstacle of the robot's *known* map (`[[field.known]]`, used by `koditschek_rimon` and
    /// `paper_eq4`): a factor β_co of β, eq. (5).
    #[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
    #[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
    pub enum KnownSpec {
        /// A point felt within distance d (the paper's β_co of a touched point).
        Point {
            /// Position [x, y] (m).
            #[schemars(extend("x-unit" = "m"))]
            center: [f64; 2],
            /// Influence distance d (m).
            #[schemars(extend("x-unit" = "m"))]
            d: f64,
        },
        /// A disk: β_co = 0 on its circle.
        Disk {
            /// Centre [x, y] (m).
            #[schemars(extend("x-unit" = "m"))]
            center: [f64; 2],
            /// Radius (m).
            #[schemars(extend("x-unit" = "m"))]
            radius: f64,
            /// Influence parameter d (m).
            #[schemars(extend("x-unit" = "m"))]
            d: f64,
        },
    }
    /// A capsule, as `world.obstacles`' (read by `controller.kind = "potential_field"` only;
    /// β of (5) has no term for it).
    capsule;
    /// A rounded box, as `world.obstacles`' (potential field only).
    rounded_box {
        /// Rotation about the centre, counter-clockwise (rad).
        angle;
        /// Corner radius (m, ≥ 0).
        radius;
    }
    /// A smooth-union group, as `world.obstacles`' (potential field only).
    group {
        /// Blend width k of the polynomial smooth minimum (m, ≥ 0).
        blend;
        /// Member shapes (`disk`, `capsule`, `rounded_box` as in `world.obstacles`).
        members;
    }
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

impl KnownSpec {
    /// The known-map copy of a world obstacle (what a benchmark gives the oracle baseline).
    /// A disk becomes a one-member group: a known `disk` is β's term, which needs its `d`.
    pub fn from_obstacle(o: &ObstacleSpec) -> KnownSpec {
        match o.clone() {
            ObstacleSpec::Disk { center, radius } => KnownSpec::Group {
                blend: 0.0,
                members: vec![ObstacleSpec::Disk { center, radius }],
            },
            ObstacleSpec::Capsule { a, b, radius } => KnownSpec::Capsule { a, b, radius },
            ObstacleSpec::RoundedBox {
                center,
                half_extents,
                angle,
                radius,
            } => KnownSpec::RoundedBox {
                center,
                half_extents,
                angle,
                radius,
            },
            ObstacleSpec::Group { blend, members } => KnownSpec::Group { blend, members },
        }
    }

    /// The known map's shape of this entry (what the potential-field baseline repels from):
    /// a point is a disk of radius 0, a disk a disk (`d` is β's, not the shape's); a capsule,
    /// rounded box or group is validated as the world obstacle it reads like (`path` names it
    /// in errors, `field.known[i]`) and becomes that obstacle's [`Shape`].
    pub fn to_shape(&self, path: &str) -> Result<Shape, ScenarioError> {
        let obstacle = match self.clone() {
            KnownSpec::Point { center, .. } => {
                return Ok(Shape::Disk {
                    center: v(center),
                    radius: 0.0,
                })
            }
            KnownSpec::Disk { center, radius, .. } => {
                return Ok(Shape::Disk {
                    center: v(center),
                    radius,
                })
            }
            KnownSpec::Capsule { a, b, radius } => ObstacleSpec::Capsule { a, b, radius },
            KnownSpec::RoundedBox {
                center,
                half_extents,
                angle,
                radius,
            } => ObstacleSpec::RoundedBox {
                center,
                half_extents,
                angle,
                radius,
            },
            KnownSpec::Group { blend, members } => ObstacleSpec::Group { blend, members },
        };
        obstacle.validate(path)?;
        Ok(obstacle.to_shape())
    }
}
