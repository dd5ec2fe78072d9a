//! The families of random worlds and the mixes that weight them.
//!
//! The default mix is fixed and never changes, so that a seed of it keeps naming the same
//! world (and a published sweep over it stays reproducible): a later mix gets a new name. The
//! `arm` mix draws worlds for the planar 3-link arm around fig12-arm-disk-pi
//! ([`super::arm`]); its families are the `Arm…` variants of [`Family`].
//!
//! What it is not: the shapes themselves (`families`, `arm::families`).

use serde::{Deserialize, Serialize};

use super::draw::Draw;

/// A mix of families: which share of the worlds each family gets.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq, Default, Hash)]
#[serde(rename_all = "snake_case")]
pub enum Mix {
    /// 35 % clutter, 15 % U-shapes, 15 % rooms, 10 % narrow gaps, 10 % goal at a wall or
    /// in a corner, 5 % grazing, 5 % concave corners and V's, 5 % enclosed goal.
    #[default]
    Default,
    /// Arm worlds around fig12-arm-disk-pi: 20 % the disk and Π moved, resized and
    /// rotated, 20 % extra disks and capsules, 15 % goal near the edge of reach, 15 % goal
    /// near the base, 20 % an obstacle a link meets before the tip, 10 % enclosed goal.
    Arm,
    /// Worlds in space for the 3-D point robot (`"3d"`), on fig05-3d: 30 % clutter, 15 %
    /// cups and 10 % U-channels opening away from the goal, 15 % rooms with one door, 10 %
    /// slits, 10 % goals at a wall, 10 % enclosed goals ([`Family::SPACE`]).
    #[serde(rename = "3d")]
    Space,
}

/// One kind of world.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[serde(rename_all = "snake_case")]
pub enum Family {
    /// 3–12 disks, capsules and rounded boxes of random size and pose, overlapping allowed.
    Clutter,
    /// The start inside a U (one smooth-union group of three capsules) that opens away from
    /// the goal: its closed end faces the goal.
    UShape,
    /// The start inside a rectangular room whose door is in a wall not facing the goal.
    Room,
    /// Start or goal inside a polygonal pocket whose only opening is a slit 3–10 mm wide.
    NarrowGap,
    /// The goal 2–4 cm from a wall (either side), or in the inner corner of an L.
    GoalAtWall,
    /// 1–4 obstacles whose surface passes within ±5 mm of the start–goal segment.
    Grazing,
    /// A V or an L (two capsules) across the start–goal segment, opening towards the start.
    ConcaveCorner,
    /// The goal inside a closed polygonal ring: never reachable.
    EnclosedGoal,
    /// Arm: fig12's disk and Π moved (±5 cm, ±3 cm), resized and rotated (±29°), the goal
    /// inside the Π.
    ArmMoved,
    /// Arm: fig12's Π and its disk (moved) with 1–4 extra disks and capsules.
    ArmExtra,
    /// Arm: the goal 92.5–98.75 % of the arm's reach from its base.
    ArmEdgeOfReach,
    /// Arm: the goal 12–20 cm from the base, the arm folded.
    ArmNearBase,
    /// Arm: an obstacle beside link 1 or link 2 on its way, met by a link before the tip.
    ArmLinkFirst,
    /// Arm: two walls along rays from near the base confine the arm to the sector of its start
    /// pose, the goal in the other sector: never reachable (a ring round the goal is no
    /// enclosure for an arm, whose links would cross it).
    ArmEnclosedGoal,
    /// In space: spheres, capsules and boxes between start and goal.
    #[serde(rename = "clutter_3d")]
    Clutter3d,
    /// In space: a cup (five plates) opening toward the start, away from the goal, tilted.
    #[serde(rename = "cup_3d")]
    Cup3d,
    /// In space: a U-channel (three plates) opening toward the start, tilted.
    #[serde(rename = "channel_3d")]
    Channel3d,
    /// In space: a closed room round the goal with one door in a random wall.
    #[serde(rename = "room_3d")]
    Room3d,
    /// In space: the only way to the goal a square slit of 2–5 cm.
    #[serde(rename = "slit_3d")]
    Slit3d,
    /// In space: the goal 1–3 cm in front of a wall.
    #[serde(rename = "goal_at_wall_3d")]
    GoalAtWall3d,
    /// In space: the goal inside a closed box.
    #[serde(rename = "enclosed_3d")]
    Enclosed3d,
}

impl Family {
    /// Every family of the point-mass robot (the default mix's), in the order of the enum.
    pub const ALL: [Family; 8] = [
        Family::Clutter,
        Family::UShape,
        Family::Room,
        Family::NarrowGap,
        Family::GoalAtWall,
        Family::Grazing,
        Family::ConcaveCorner,
        Family::EnclosedGoal,
    ];

    /// Every family of the arm (the `arm` mix's), in the order of the enum.
    pub const ARM: [Family; 6] = [
        Family::ArmMoved,
        Family::ArmExtra,
        Family::ArmEdgeOfReach,
        Family::ArmNearBase,
        Family::ArmLinkFirst,
        Family::ArmEnclosedGoal,
    ];

    /// The families of the `3d` mix.
    pub const SPACE: [Family; 7] = [
        Family::Clutter3d,
        Family::Cup3d,
        Family::Channel3d,
        Family::Room3d,
        Family::Slit3d,
        Family::GoalAtWall3d,
        Family::Enclosed3d,
    ];

    /// Whether this is a family of the `3d` mix.
    pub fn is_space(self) -> bool {
        Family::SPACE.contains(&self)
    }

    /// Whether this is an arm family ([`Family::ARM`]).
    pub fn is_arm(self) -> bool {
        Family::ARM.contains(&self)
    }

    /// The name as serialised (`"u_shape"`).
    pub fn name(self) -> &'static str {
        match self {
            Family::Clutter => "clutter",
            Family::UShape => "u_shape",
            Family::Room => "room",
            Family::NarrowGap => "narrow_gap",
            Family::GoalAtWall => "goal_at_wall",
            Family::Grazing => "grazing",
            Family::ConcaveCorner => "concave_corner",
            Family::EnclosedGoal => "enclosed_goal",
            Family::ArmMoved => "arm_moved",
            Family::ArmExtra => "arm_extra",
            Family::ArmEdgeOfReach => "arm_edge_of_reach",
            Family::ArmNearBase => "arm_near_base",
            Family::ArmLinkFirst => "arm_link_first",
            Family::ArmEnclosedGoal => "arm_enclosed_goal",
            Family::Clutter3d => "clutter_3d",
            Family::Cup3d => "cup_3d",
            Family::Channel3d => "channel_3d",
            Family::Room3d => "room_3d",
            Family::Slit3d => "slit_3d",
            Family::GoalAtWall3d => "goal_at_wall_3d",
            Family::Enclosed3d => "enclosed_3d",
        }
    }

    /// Whether a world of this family may have this reachability: an enclosed goal must be
    /// unreachable and a narrow gap passable; a draw that is not is redrawn.
    pub(crate) fn allows(self, reachable: bool) -> bool {
        match self {
            Family::EnclosedGoal | Family::ArmEnclosedGoal | Family::Enclosed3d => !reachable,
            Family::NarrowGap | Family::Slit3d | Family::Room3d => reachable,
            _ => true,
        }
    }
}

impl std::fmt::Display for Family {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl Mix {
    /// Every mix.
    pub const ALL: [Mix; 3] = [Mix::Default, Mix::Arm, Mix::Space];

    /// The name as serialised and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Mix::Default => "default",
            Mix::Arm => "arm",
            Mix::Space => "3d",
        }
    }

    /// The mix called `name`.
    pub fn from_name(name: &str) -> Option<Mix> {
        Mix::ALL.into_iter().find(|m| m.name() == name)
    }

    /// Each family's weight in percent (they sum to 100).
    pub fn weights(self) -> &'static [(Family, u32)] {
        match self {
            Mix::Default => &[
                (Family::Clutter, 35),
                (Family::UShape, 15),
                (Family::Room, 15),
                (Family::NarrowGap, 10),
                (Family::GoalAtWall, 10),
                (Family::Grazing, 5),
                (Family::ConcaveCorner, 5),
                (Family::EnclosedGoal, 5),
            ],
            Mix::Arm => &[
                (Family::ArmMoved, 20),
                (Family::ArmExtra, 20),
                (Family::ArmEdgeOfReach, 15),
                (Family::ArmNearBase, 15),
                (Family::ArmLinkFirst, 20),
                (Family::ArmEnclosedGoal, 10),
            ],
            Mix::Space => &[
                (Family::Clutter3d, 30),
                (Family::Cup3d, 15),
                (Family::Channel3d, 10),
                (Family::Room3d, 15),
                (Family::Slit3d, 10),
                (Family::GoalAtWall3d, 10),
                (Family::Enclosed3d, 10),
            ],
        }
    }

    /// A family drawn with the mix's weights (one integer draw in `0..100`).
    pub(crate) fn draw(self, d: &mut Draw) -> Family {
        let mut u = d.below(100);
        for &(f, w) in self.weights() {
            if u < w {
                return f;
            }
            u -= w;
        }
        unreachable!("the weights sum to 100")
    }
}

impl std::fmt::Display for Mix {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_sum_to_100_and_names_match_serde() {
        for m in Mix::ALL {
            assert_eq!(m.weights().iter().map(|w| w.1).sum::<u32>(), 100);
            assert_eq!(Mix::from_name(m.name()), Some(m));
        }
        assert!(Mix::Default.weights().iter().all(|w| !w.0.is_arm()));
        assert!(Mix::Arm.weights().iter().all(|w| w.0.is_arm()));
        assert!(Mix::Space.weights().iter().all(|w| w.0.is_space()));
        #[derive(Serialize)]
        struct W {
            f: Family,
        }
        for f in Family::ALL
            .into_iter()
            .chain(Family::ARM)
            .chain(Family::SPACE)
        {
            let s = toml::to_string(&W { f }).unwrap();
            assert_eq!(s.trim(), format!("f = \"{}\"", f.name()));
        }
    }
}
