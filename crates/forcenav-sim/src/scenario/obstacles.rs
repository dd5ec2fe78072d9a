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

use forcenav_control::math::{vec2, vec3, Vec2, Vec3};

use super::diagnostics::{finite, finite_pair, non_negative, positive, v, ScenarioError};
use crate::world::shapes::{Shape, Shape3};

/// Declares a `kind`-tagged shape enum: the variants written at the call, then the shape
/// kinds that `[[world.obstacles]]` and `[[field.known]]` share — `capsule`, `rounded_box`
/// and `group` — with one set of fields, units and defaults. The call gives, as string
/// literals (a line break as `\n`), each shared variant's doc and those of the fields the two
/// tables describe in their own words (the box's `angle` and `radius`, the group's `blend`
/// and `members`), so the generated schema keeps each table's text.
macro_rules! with_shared_kinds {
    (
        $(#[$enum_attr:meta])*
        pub enum $name:ident { $($own:tt)* }
        capsule: $capsule:literal,
        rounded_box: $rounded_box:literal,
        box_angle: $angle:literal,
        box_radius: $box_radius:literal,
        group: $group:literal,
        group_blend: $blend:literal,
        group_members: $members:literal $(,)?
    ) => {
        $(#[$enum_attr])*
        pub enum $name {
            $($own)*
            #[doc = $capsule]
            Capsule {
                /// End a [x, y] (m); [x, y, z] in a 3-D world.
                #[schemars(extend("x-unit" = "m"), length(min = 2, max = 3))]
                a: Vec<f64>,
                /// End b [x, y] (m); [x, y, z] in a 3-D world.
                #[schemars(extend("x-unit" = "m"), length(min = 2, max = 3))]
                b: Vec<f64>,
                /// Radius (m, > 0).
                #[schemars(extend("x-unit" = "m"))]
                radius: f64,
            },
            #[doc = $rounded_box]
            RoundedBox {
                /// Centre [x, y] (m).
                #[schemars(extend("x-unit" = "m"))]
                center: [f64; 2],
                /// Half extents [hx, hy] of the inner box (m, ≥ 0), before the rotation.
                #[schemars(extend("x-unit" = "m"))]
                half_extents: [f64; 2],
                #[doc = $angle]
                #[serde(default)]
                #[schemars(extend("x-unit" = "rad"))]
                angle: f64,
                #[doc = $box_radius]
                #[schemars(extend("x-unit" = "m"))]
                radius: f64,
            },
            #[doc = $group]
            Group {
                #[doc = $blend]
                #[serde(default = "d_blend")]
                #[schemars(extend("x-unit" = "m"))]
                blend: f64,
                #[doc = $members]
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
    /// boundary, selected by `kind = "disk" | "capsule" | "rounded_box" | "group"` in the plane,
    /// `"sphere" | "capsule" | "box" | "group"` in space. The robot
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
        /// A ball, in a 3-D world (start and goal with three components).
        Sphere {
            /// Centre [x, y, z] (m).
            #[schemars(extend("x-unit" = "m"))]
            center: [f64; 3],
            /// Radius (m, > 0).
            #[schemars(extend("x-unit" = "m"))]
            radius: f64,
        },
        /// An oriented box with rounded edges, in a 3-D world: the points within `rounding` of
        /// the inner box of half extents `half_extents`, turned by `rpy`.
        Box {
            /// Centre [x, y, z] (m).
            #[schemars(extend("x-unit" = "m"))]
            center: [f64; 3],
            /// Half extents of the inner box along its own axes (m, each ≥ 0).
            #[schemars(extend("x-unit" = "m"))]
            half_extents: [f64; 3],
            /// Edge rounding (m, ≥ 0): the box is the inner one grown by it.
            #[serde(default)]
            #[schemars(extend("x-unit" = "m"))]
            rounding: f64,
            /// Orientation: fixed-axis roll, pitch, yaw (rad), as URDF's `rpy`
            /// (R = Rz(yaw)·Ry(pitch)·Rx(roll)).
            #[serde(default)]
            #[schemars(extend("x-unit" = "rad"))]
            rpy: [f64; 3],
        },
    }
    capsule: "A segment a–b with rounded ends: the points within `radius` of the segment.",
    rounded_box: "A box with rounded corners: the points within `radius` of the inner box.",
    box_angle: "Rotation of the box about its centre, counter-clockwise (rad).",
    box_radius: "Corner radius (m, ≥ 0): the outer box is the inner one grown by it.",
    group: "Several shapes forming one obstacle by polynomial smooth union (its boundary stays\n\
        smooth, as the paper's obstacles are).",
    group_blend: "Blend width k of the polynomial smooth minimum (m, ≥ 0): where two members'\n\
        distances differ by less than k their surfaces are blended (outer corners move out\n\
        by k/4, inner corners are filleted); 0 is the plain union.",
    group_members: "Member shapes: inline tables `{ kind = \"disk\" | \"capsule\" | \
        \"rounded_box\", … }`\n(groups do not nest), at least one.",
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
    capsule: "A capsule, as `world.obstacles`' (read by \
        `controller.kind = \"potential_field\"` only;\nβ of (5) has no term for it).",
    rounded_box: "A rounded box, as `world.obstacles`' (potential field only).",
    box_angle: "Rotation about the centre, counter-clockwise (rad).",
    box_radius: "Corner radius (m, ≥ 0).",
    group: "A smooth-union group, as `world.obstacles`' (potential field only).",
    group_blend: "Blend width k of the polynomial smooth minimum (m, ≥ 0).",
    group_members: "Member shapes (`disk`, `capsule`, `rounded_box` as in `world.obstacles`).",
}

impl ObstacleSpec {
    /// The `kind` as written in a scenario file.
    pub fn kind_name(&self) -> &'static str {
        match self {
            ObstacleSpec::Disk { .. } => "disk",
            ObstacleSpec::Sphere { .. } => "sphere",
            ObstacleSpec::Box { .. } => "box",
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
                a: v2(a),
                b: v2(b),
                radius: *radius,
            },
            ObstacleSpec::Sphere { .. } | ObstacleSpec::Box { .. } => {
                unreachable!("a 3-D kind is refused in a planar world by validate")
            }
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
                coords(&format!("{path}.a"), a, 2)?;
                coords(&format!("{path}.b"), b, 2)?;
                positive(&format!("{path}.radius"), *radius)
            }
            ObstacleSpec::Sphere { .. } | ObstacleSpec::Box { .. } => Err(ScenarioError::invalid(
                &format!("{path}.kind"),
                format!(
                    "kind = \"{}\" is a 3-D shape: give start and goal three components to make the world 3-D",
                    self.kind_name()
                ),
            )),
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

impl ObstacleSpec {
    /// The 3-D world's shape for this obstacle, which the compiler has validated for a 3-D world.
    pub fn to_shape3(&self) -> Shape3 {
        match self {
            ObstacleSpec::Sphere { center, radius } => Shape3::Sphere {
                center: v3(center),
                radius: *radius,
            },
            ObstacleSpec::Capsule { a, b, radius } => Shape3::Capsule {
                a: v3(a),
                b: v3(b),
                radius: *radius,
            },
            ObstacleSpec::Box {
                center,
                half_extents,
                rounding,
                rpy,
            } => Shape3::rounded_box(v3(center), v3(half_extents), v3(rpy), *rounding),
            ObstacleSpec::Group { blend, members } => Shape3::SmoothUnion {
                members: members.iter().map(|m| m.to_shape3()).collect(),
                blend: *blend,
            },
            ObstacleSpec::Disk { .. } | ObstacleSpec::RoundedBox { .. } => {
                unreachable!("a planar kind is refused in a 3-D world by validate3")
            }
        }
    }

    /// Validation in a 3-D world: `sphere`, `box`, `capsule` with 3-vectors and groups of
    /// these; the planar kinds are refused, naming the 3-D kind to use.
    pub(crate) fn validate3(&self, path: &str) -> Result<(), ScenarioError> {
        let planar = |instead: &str| {
            Err(ScenarioError::invalid(
                &format!("{path}.kind"),
                format!(
                    "kind = \"{}\" is planar; in a 3-D world (start and goal with three components) use kind = \"{instead}\"",
                    self.kind_name()
                ),
            ))
        };
        match self {
            ObstacleSpec::Disk { .. } => planar("sphere"),
            ObstacleSpec::RoundedBox { .. } => planar("box"),
            ObstacleSpec::Sphere { center, radius } => {
                coords(&format!("{path}.center"), center, 3)?;
                positive(&format!("{path}.radius"), *radius)
            }
            ObstacleSpec::Capsule { a, b, radius } => {
                coords(&format!("{path}.a"), a, 3)?;
                coords(&format!("{path}.b"), b, 3)?;
                positive(&format!("{path}.radius"), *radius)
            }
            ObstacleSpec::Box {
                center,
                half_extents,
                rounding,
                rpy,
            } => {
                coords(&format!("{path}.center"), center, 3)?;
                coords(&format!("{path}.half_extents"), half_extents, 3)?;
                if half_extents.iter().any(|&h| h < 0.0) {
                    return Err(ScenarioError::invalid(
                        &format!("{path}.half_extents"),
                        "half extents must be ≥ 0",
                    ));
                }
                coords(&format!("{path}.rpy"), rpy, 3)?;
                non_negative(&format!("{path}.rounding"), *rounding)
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
                    m.validate3(&format!("{path}.members[{i}]"))?;
                }
                Ok(())
            }
        }
    }
}

/// `p` has `n` finite components, or the error names `field`.
pub(crate) fn coords(field: &str, p: &[f64], n: usize) -> Result<(), ScenarioError> {
    if p.len() != n {
        let world = if n == 3 { "a 3-D" } else { "a planar" };
        return Err(ScenarioError::invalid(
            field,
            format!(
                "{field} has {} components; {world} world needs {n} (the dimension is set by start and goal)",
                p.len()
            ),
        ));
    }
    if let Some(i) = p.iter().position(|c| !c.is_finite()) {
        return Err(ScenarioError::invalid(
            field,
            format!("{field}[{i}] = {} is not finite", p[i]),
        ));
    }
    Ok(())
}

/// The planar point of a validated 2-component slice.
pub(crate) fn v2(p: &[f64]) -> Vec2 {
    vec2(p[0], p[1])
}

/// The point in space of a validated 3-component slice.
pub(crate) fn v3(p: &[f64]) -> Vec3 {
    vec3(p[0], p[1], p[2])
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
            // The known map is planar: a 3-D shape stays one, which its validation refuses.
            o @ (ObstacleSpec::Sphere { .. } | ObstacleSpec::Box { .. }) => KnownSpec::Group {
                blend: 0.0,
                members: vec![o],
            },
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

#[cfg(test)]
mod tests {
    use super::*;
    use forcenav_control::geometry::PointQuery;
    use forcenav_control::math::vec2;

    /// One entry of each shared kind, as both tables write it.
    const SHARED: &str = r#"
        [[e]]
        kind = "capsule"
        a = [0.1, 0.2]
        b = [0.4, 0.2]
        radius = 0.02
        [[e]]
        kind = "rounded_box"
        center = [-0.3, 0.1]
        half_extents = [0.1, 0.05]
        angle = 0.4
        radius = 0.01
        [[e]]
        kind = "group"
        members = [
            { kind = "disk", center = [0.0, -0.4], radius = 0.05 },
            { kind = "capsule", a = [0.0, -0.4], b = [0.2, -0.4], radius = 0.01 },
        ]
    "#;

    #[derive(Debug, Deserialize)]
    struct Entries<T> {
        e: Vec<T>,
    }

    #[test]
    fn shared_kinds_read_alike_and_give_the_same_shapes_in_both_tables() {
        let world: Entries<ObstacleSpec> = toml::from_str(SHARED).unwrap();
        let known: Entries<KnownSpec> = toml::from_str(SHARED).unwrap();
        for (i, (o, k)) in world.e.iter().zip(&known.e).enumerate() {
            let path = format!("field.known[{i}]");
            // Same shape, so the same bits at every query point.
            assert_eq!(k.to_shape(&path).unwrap(), o.to_shape());
            assert_eq!(&KnownSpec::from_obstacle(o), k);
        }
        // The group's default blend is the same in both tables.
        let blend = |k: &KnownSpec| match k {
            KnownSpec::Group { blend, .. } => *blend,
            _ => unreachable!(),
        };
        assert_eq!(blend(&known.e[2]), 0.01);
        assert!(matches!(world.e[2], ObstacleSpec::Group { blend, .. } if blend == 0.01));
        // Both tables refuse a key the kind does not have.
        let bad =
            "[[e]]\nkind = \"capsule\"\na = [0, 0]\nb = [1, 0]\nradius = 0.1\ncenter = [0, 0]\n";
        let ew = toml::from_str::<Entries<ObstacleSpec>>(bad).unwrap_err();
        let ek = toml::from_str::<Entries<KnownSpec>>(bad).unwrap_err();
        assert!(ew.message().contains("unknown field `center`"), "{ew}");
        assert_eq!(ew.message(), ek.message());
    }

    #[test]
    fn known_points_and_disks_are_disks_and_shared_kinds_are_validated() {
        let point = KnownSpec::Point {
            center: [0.3, -0.2],
            d: 0.1,
        };
        let shape = point.to_shape("field.known[0]").unwrap();
        assert_eq!(
            shape,
            Shape::Disk {
                center: vec2(0.3, -0.2),
                radius: 0.0
            }
        );
        let q = vec2(0.6, 0.2);
        assert_eq!(shape.signed_distance(q), (q - vec2(0.3, -0.2)).norm());
        // A capsule of the known map is checked as a world obstacle, under its own path.
        let flat = KnownSpec::Capsule {
            a: vec![0.0, 0.0],
            b: vec![1.0, 0.0],
            radius: 0.0,
        };
        let e = flat.to_shape("field.known[3]").unwrap_err();
        assert!(e.to_string().contains("field.known[3].radius"), "{e}");
        let nested = KnownSpec::Group {
            blend: 0.01,
            members: vec![ObstacleSpec::Group {
                blend: 0.0,
                members: vec![],
            }],
        };
        let e = nested.to_shape("field.known[1]").unwrap_err();
        assert!(e.to_string().contains("field.known[1].members[0]"), "{e}");
    }
}
