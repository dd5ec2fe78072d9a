//! The families of random worlds and the mixes that weight them.
//!
//! The default mix is fixed (issue 12) and never changes: a later mix gets a new name.
//!
//! What it is not: the shapes themselves (`families`).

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
}

impl Family {
    /// Every family, in the order of the enum.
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
        }
    }

    /// Whether a world of this family may have this reachability: an enclosed goal must be
    /// unreachable and a narrow gap passable; a draw that is not is redrawn.
    pub(crate) fn allows(self, reachable: bool) -> bool {
        match self {
            Family::EnclosedGoal => !reachable,
            Family::NarrowGap => reachable,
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
    pub const ALL: [Mix; 1] = [Mix::Default];

    /// The name as serialised and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Mix::Default => "default",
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
        #[derive(Serialize)]
        struct W {
            f: Family,
        }
        for f in Family::ALL {
            let s = toml::to_string(&W { f }).unwrap();
            assert_eq!(s.trim(), format!("f = \"{}\"", f.name()));
        }
    }
}
