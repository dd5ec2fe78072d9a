//! Controller presets: `[controller] preset = "default" | "paper-robust" | "paper-literal"`.
//!
//! What it is for: a preset is a named set of values for scenario keys that the file (and
//! `--set`) leave unset. The serde defaults of [`Spec`](super::Spec) are the `default` preset:
//! the controller as forcenav recommends it today. `paper-robust` is the controller with which
//! the paper's Section 6 was reproduced (the contact law (10) with the robust contact recovery
//! and the curvature feed-forward of paper-notes §2.11e, tip-only sensing on the arm, …): every
//! built-in scenario file selects it, so that `forcenav paper` and the output hashes stay what
//! they were when the later defaults were introduced. `paper-literal` is `paper-robust` with
//! the literal law (10): no contact recovery, no curvature feed-forward.
//!
//! A key written in the file, or set with `--set`, always wins over the preset; keys under
//! `robot.arm.` are filled only when the file has a `[robot.arm]` table (a point robot has
//! none). [`fill`] does the filling on the TOML table before it is deserialised, so the spec
//! that the compiler sees is the same as if the file had written the preset's keys.
//!
//! What it is not: it validates nothing itself (the filled values go through the same
//! deserialisation and [`Spec::compile`](super::Spec::compile) as written ones), and it holds
//! no physics: a preset only names values of keys that exist.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::keypath::{parse_key_path, parse_value, set_path};

/// `controller.preset`: which set of defaults fills the keys a file leaves unset.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize, JsonSchema)]
pub enum Preset {
    /// The serde defaults of every key: forcenav's recommended controller.
    #[default]
    #[serde(rename = "default")]
    Default,
    /// The controller that reproduces the paper's Section 6 (the built-in scenarios' choice):
    /// the keys of [`PAPER_ROBUST`].
    #[serde(rename = "paper-robust")]
    PaperRobust,
    /// `paper-robust` with the literal contact law (10): [`PAPER_ROBUST`] then
    /// [`PAPER_LITERAL`].
    #[serde(rename = "paper-literal")]
    PaperLiteral,
}

impl Preset {
    /// Every preset, in the order the documentation lists them.
    pub const ALL: [Preset; 3] = [Preset::Default, Preset::PaperRobust, Preset::PaperLiteral];

    /// The name as written in a scenario file.
    pub fn as_str(self) -> &'static str {
        match self {
            Preset::Default => "default",
            Preset::PaperRobust => "paper-robust",
            Preset::PaperLiteral => "paper-literal",
        }
    }

    /// The (dotted key, TOML literal) pairs this preset fills, in order; a key listed twice
    /// takes its first listed value (so [`PAPER_LITERAL`]'s entries come first for
    /// `paper-literal`).
    pub fn entries(self) -> Vec<(&'static str, &'static str)> {
        match self {
            Preset::Default => Vec::new(),
            Preset::PaperRobust => PAPER_ROBUST.to_vec(),
            Preset::PaperLiteral => PAPER_LITERAL
                .iter()
                .chain(PAPER_ROBUST.iter())
                .copied()
                .collect(),
        }
    }

    /// Parses a name as written in a file.
    pub fn parse(name: &str) -> Option<Preset> {
        Preset::ALL.into_iter().find(|p| p.as_str() == name)
    }
}

impl std::fmt::Display for Preset {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The `paper-robust` preset: for every option whose default changed after the paper's
/// Section 6 was reproduced, the value it had then. An option added with a new default adds
/// its old behaviour here, one line per key, grouped by the option with a comment naming it.
pub const PAPER_ROBUST: &[(&str, &str)] = &[
    // robot.arm.sensing (paper-notes §2.16d, §2.16g): the paper's tip-only sensing, no
    // momentum observer.
    ("robot.arm.sensing", "\"tip\""),
    // field.v_max (paper-notes §2.19): no free-motion speed limit, φ as its formula gives it.
    ("field.v_max", "0.0"),
    // controller.slide_speed, controller.reacquire, controller.cycles (paper-notes §2.11f–g):
    // the paper's constant v_d, the robust recovery's re-approach along the held η, no memory of
    // hit points across episodes.
    ("controller.slide_speed", "\"constant\""),
    ("controller.reacquire", "\"none\""),
    ("controller.cycles", "\"none\""),
    // controller.slide_nominal_min (paper-notes §2.11f): v̄_d = max(ratio‖ẋ(t_h)‖,
    // v_min) with no further floor (the key acts only under slide_speed = "adaptive").
    ("controller.slide_nominal_min", "0.0"),
    // controller.cycle_corner_memory (paper-notes §2.11g): the exit guard's direction
    // term is the literal −∇φᵀη (the key acts only under cycles = "flip").
    ("controller.cycle_corner_memory", "0.0"),
    // robot.arm.null_space, robot.arm.limits, sim.stall_time (paper-notes §2.16c): the log
    // form of (14) without the sample-rate gain bound, no actuator limits or `unsafe` end, no
    // `stalled` end.
    ("robot.arm.null_space", "\"log\""),
    ("robot.arm.limits", "false"),
    // robot.arm.detour (paper-notes §2.16f): no joint-space detours.
    ("robot.arm.detour", "\"off\""),
    ("sim.stall_time", "0.0"),
    // robot.arm.force_compensation_limit, robot.arm.anti_windup (paper-notes §2.16e): (16)
    // cancels the whole sensed force, ‖ẋ_d − ẋ‖ bounded both ways.
    ("robot.arm.force_compensation_limit", "0.0"),
    ("robot.arm.anti_windup", "\"symmetric\""),
];

/// What `paper-literal` sets on top of [`PAPER_ROBUST`]: the literal contact law (10).
pub const PAPER_LITERAL: &[(&str, &str)] = &[
    ("controller.contact_recovery", "\"none\""),
    ("controller.curvature", "\"none\""),
];

/// Fills the keys of the preset named in `table`'s `controller.preset` (the `default` preset
/// when it is absent) that `table` leaves unset. Returns whether any key was filled, or an
/// error message when `controller.preset` is not a preset's name (the deserialiser reports
/// that one with its span, so the message is only a fallback).
pub fn fill(table: &mut toml::Table) -> Result<bool, String> {
    let preset = match table
        .get("controller")
        .and_then(|c| c.as_table())
        .and_then(|c| c.get("preset"))
    {
        None => Preset::Default,
        Some(toml::Value::String(s)) => Preset::parse(s).ok_or_else(|| {
            format!(
                "unknown preset `{s}`, expected one of {}",
                Preset::ALL.map(|p| format!("`{p}`")).join(", ")
            )
        })?,
        Some(other) => return Err(format!("`controller.preset` must be a string, not {other}")),
    };
    let mut filled = false;
    for (key, literal) in preset.entries() {
        if key.starts_with("robot.arm.") && !has_path(table, "robot.arm") {
            continue;
        }
        if has_path(table, key) {
            continue;
        }
        set_path(table, key, parse_value(literal))?;
        filled = true;
    }
    Ok(filled)
}

/// Every key some preset fills, once each, in the order the presets list them.
pub fn governed_keys() -> Vec<&'static str> {
    let mut keys: Vec<&'static str> = Vec::new();
    for p in Preset::ALL {
        for (k, _) in p.entries() {
            if !keys.contains(&k) {
                keys.push(k);
            }
        }
    }
    keys
}

/// Removes from `table` (a serialised [`Spec`](super::Spec), where every key is written)
/// each key some preset governs that `written` (the source it was made from, as written,
/// overrides included) leaves unset: the derived file then leaves to its preset what its
/// source left to the preset, and `--set controller.preset=…` on it still selects the
/// preset's values. Generated worlds (`forcenav_lab::worldgen`) are written this way.
pub fn strip_unwritten(table: &mut toml::Table, written: &toml::Table) {
    for key in governed_keys() {
        if has_path(written, key) {
            continue;
        }
        let Ok(segs) = parse_key_path(key) else {
            continue;
        };
        let mut cur = &mut *table;
        for (i, seg) in segs.iter().enumerate() {
            if i + 1 == segs.len() {
                cur.remove(&seg.name);
                break;
            }
            match cur.get_mut(&seg.name) {
                Some(toml::Value::Table(t)) => cur = t,
                _ => break,
            }
        }
    }
}

/// Whether the dotted (index-free) `key` names a value present in `table`.
fn has_path(table: &toml::Table, key: &str) -> bool {
    let Ok(segs) = parse_key_path(key) else {
        return false;
    };
    let mut cur = table;
    for (i, seg) in segs.iter().enumerate() {
        match cur.get(&seg.name) {
            None => return false,
            Some(v) if i + 1 == segs.len() => return seg.indices.is_empty() || v.is_array(),
            Some(toml::Value::Table(t)) => cur = t,
            Some(_) => return false,
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{builtin, Spec, BUILTIN};

    const MINIMAL: &str = "name = \"m\"\nstart = [0.5, 0.0]\ngoal = [0.0, 0.5]\n[world]\n";

    #[test]
    fn every_preset_key_is_a_scenario_key_and_fills_a_minimal_file() {
        // A preset entry naming a key that does not exist (a typo, a renamed key) would make
        // every file selecting the preset fail to parse: each entry must deserialise.
        for preset in Preset::ALL {
            let src = format!("{MINIMAL}[controller]\npreset = \"{preset}\"\n");
            let spec = Spec::from_toml(&src).unwrap_or_else(|e| panic!("{preset}: {e}"));
            assert_eq!(spec.controller.preset, preset);
        }
        let arm = builtin("fig12-arm-disk-pi").expect("fig12 is built in");
        let src = arm.replace("preset = \"paper-robust\"", "preset = \"paper-literal\"");
        Spec::from_toml(&src).expect("the literal preset fills an arm file");
    }

    #[test]
    fn written_keys_win_over_the_preset() {
        let src = format!(
            "{MINIMAL}[controller]\npreset = \"paper-literal\"\ncurvature = \"measured\"\n"
        );
        let spec = Spec::from_toml(&src).unwrap();
        assert_eq!(spec.controller.curvature.as_str(), "measured");
        assert_eq!(spec.controller.contact_recovery.as_str(), "none");
        let lit = Spec::from_toml(&format!(
            "{MINIMAL}[controller]\npreset = \"paper-literal\"\n"
        ))
        .unwrap();
        assert_eq!(lit.controller.curvature.as_str(), "none");
    }

    #[test]
    fn set_overrides_reach_the_preset_and_win_over_it() {
        // The minimal file writes no controller key (fig05's file writes them all).
        let src = &format!("{MINIMAL}[controller]\npreset = \"paper-robust\"\n");
        let spec =
            crate::scenario::apply_overrides(src, &["controller.preset=paper-literal".into()])
                .unwrap();
        assert_eq!(spec.controller.contact_recovery.as_str(), "none");
        let spec = crate::scenario::apply_overrides(
            src,
            &[
                "controller.preset=paper-literal".into(),
                "controller.contact_recovery=robust".into(),
            ],
        )
        .unwrap();
        assert_eq!(spec.controller.contact_recovery.as_str(), "robust");
    }

    #[test]
    fn every_builtin_selects_paper_robust() {
        for (name, src) in BUILTIN {
            let spec = Spec::from_toml(src).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(spec.controller.preset, Preset::PaperRobust, "{name}");
        }
    }

    #[test]
    fn a_derived_file_leaves_to_the_preset_what_its_source_left() {
        // A spec serialised whole writes every key: without the strip, a generated world
        // would pin paper-robust's values and `--set controller.preset=…` would change
        // nothing.
        let src = format!("{MINIMAL}[controller]\npreset = \"paper-literal\"\n");
        let spec = Spec::from_toml(&src).unwrap();
        let mut t: toml::Table = toml::from_str(&spec.to_toml()).unwrap();
        let written: toml::Table = toml::from_str(&src).unwrap();
        strip_unwritten(&mut t, &written);
        let c = t["controller"].as_table().unwrap();
        assert!(!c.contains_key("curvature") && !c.contains_key("contact_recovery"));
        assert!(c.contains_key("k_f"), "keys no preset governs stay written");
        let back = Spec::from_toml(&toml::to_string(&t).unwrap()).unwrap();
        assert_eq!(back.controller.curvature.as_str(), "none");
        let mut written = written;
        super::set_path(&mut written, "controller.curvature", "measured".into()).unwrap();
        let mut t: toml::Table = toml::from_str(&spec.to_toml()).unwrap();
        strip_unwritten(&mut t, &written);
        assert!(t["controller"]
            .as_table()
            .unwrap()
            .contains_key("curvature"));
    }

    #[test]
    fn an_unknown_preset_is_refused_with_the_names() {
        let src = format!("{MINIMAL}[controller]\npreset = \"papr\"\n");
        let e = Spec::from_toml(&src).unwrap_err().to_string();
        assert!(e.contains("papr"), "{e}");
    }
}
