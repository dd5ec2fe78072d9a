//! The sweep file: its serde image [`SweepFile`] (unknown keys refused), the order of its
//! `[set]` and `[grid]` keys as written, and the byte span of each entry for diagnostics.
//!
//! ```toml
//! base = "fig05-disk-pi"        # a built-in name or a scenario file (relative to this file)
//! seeds = 1                     # noise seeds per point: sim.seed = seed + k, k = 0..seeds-1
//! seed = 1
//! [set]                         # fixed overrides, --set keys, TOML values
//! "sim.horizon" = 150.0
//! [grid]                        # cartesian product of every key's list
//! "controller.k_f" = [0.02, 0.05, 0.1]
//! [worlds]                      # optional: seeded random worlds
//! count = 1000
//! seed = 7
//! mix = "default"
//! ```
//!
//! What it is not: it checks only the file's shape; [`super::plan`] applies the keys to the
//! scenario and validates the points.

use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::SweepError;
use forcenav_sim::scenario::with_suggestion;

fn d_one_u32() -> u32 {
    1
}
fn d_one_u64() -> u64 {
    1
}
fn d_mix() -> String {
    "default".into()
}

/// The sweep file.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// A built-in scenario name or a scenario file, relative to the sweep file.
    pub base: String,
    /// Noise seeds per point (≥ 1): `sim.seed = seed + k`, k = 0..seeds−1.
    #[serde(default = "d_one_u32")]
    pub seeds: u32,
    /// First noise seed.
    #[serde(default = "d_one_u64")]
    pub seed: u64,
    /// Fixed overrides: `--set` keys with TOML values.
    #[serde(default)]
    pub set: toml::Table,
    /// Each key's list of values; the runs are their cartesian product.
    #[serde(default)]
    pub grid: toml::Table,
    /// Seeded random worlds.
    #[serde(default)]
    pub worlds: Option<WorldsSpec>,
}

/// `[worlds]`: `count` random worlds, world k generated with `worldgen::world_seed(seed, k)`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldsSpec {
    /// Number of worlds (≥ 1).
    pub count: u64,
    /// Seed of the world sequence.
    #[serde(default = "d_one_u64")]
    pub seed: u64,
    /// The generator's mix (`"default"`).
    #[serde(default = "d_mix")]
    pub mix: String,
}

/// A parsed sweep file with its text, path and the order and spans of its entries.
#[derive(Clone, Debug)]
pub struct Parsed {
    /// The file as given.
    pub path: PathBuf,
    /// Its text.
    pub text: String,
    /// Its content.
    pub file: SweepFile,
    /// `[set]` keys in file order.
    pub set_keys: Vec<String>,
    /// `[grid]` keys in file order.
    pub grid_keys: Vec<String>,
}

impl Parsed {
    /// Reads and parses the sweep file at `path`.
    pub fn read(path: &Path) -> Result<Parsed, SweepError> {
        let text = std::fs::read_to_string(path).map_err(super::io_err(path))?;
        Parsed::from_text(path, text)
    }

    /// Parses sweep file text (`path` names it in errors and anchors a relative `base`).
    pub fn from_text(path: &Path, text: String) -> Result<Parsed, SweepError> {
        let file: SweepFile = toml::from_str(&text).map_err(|e| SweepError::Parse {
            file: path.to_path_buf(),
            message: with_suggestion(e.message()),
            span: e.span(),
        })?;
        // serde's table and the span parser both sort keys: file order is span order.
        let order = |section: &str, table: &toml::Table| -> Vec<String> {
            let mut keys: Vec<(usize, String)> = table
                .keys()
                .map(|k| {
                    let at = entry_span(&text, section, Some(k)).map_or(usize::MAX, |s| s.start);
                    (at, k.clone())
                })
                .collect();
            keys.sort();
            keys.into_iter().map(|(_, k)| k).collect()
        };
        let set_keys = order("set", &file.set);
        let grid_keys = order("grid", &file.grid);
        // Nested tables (`[set.sim] horizon = 1`) are not flattened: refuse them by name.
        for (section, table) in [("set", &file.set), ("grid", &file.grid)] {
            for (k, v) in table {
                if let toml::Value::Table(_) = v {
                    return Err(SweepError::Invalid {
                        file: path.to_path_buf(),
                        key: format!("{section}.{k}"),
                        message: format!(
                            "write each key in full and quoted, e.g. `\"{k}.horizon\" = 1.0`, not a table"
                        ),
                        span: entry_span(&text, section, Some(k)),
                    });
                }
            }
        }
        Ok(Parsed {
            path: path.to_path_buf(),
            text,
            file,
            set_keys,
            grid_keys,
        })
    }

    /// Span of `section.key` (or of the top-level `section` when `key` is `None`).
    pub fn span(&self, section: &str, key: Option<&str>) -> Option<Range<usize>> {
        entry_span(&self.text, section, key)
    }

    /// An [`SweepError::Invalid`] about `section.key`.
    pub fn invalid(&self, section: &str, key: Option<&str>, message: String) -> SweepError {
        SweepError::Invalid {
            file: self.path.clone(),
            key: match key {
                Some(k) => format!("{section}.\"{k}\""),
                None => section.to_string(),
            },
            message,
            span: self.span(section, key),
        }
    }
}

/// Byte span of the value of top-level `section` (key `None`) or of the key `key` inside
/// table `section`.
pub fn entry_span(text: &str, section: &str, key: Option<&str>) -> Option<Range<usize>> {
    use toml::de::{DeTable, DeValue};
    let doc = DeTable::parse(text).ok()?;
    let (k, v) = doc
        .get_ref()
        .iter()
        .find(|(k, _)| k.get_ref().as_ref() == section)?;
    let Some(key) = key else {
        return Some(k.span());
    };
    match v.get_ref() {
        DeValue::Table(t) => t
            .iter()
            .find(|(k, _)| k.get_ref().as_ref() == key)
            .map(|(k, _)| k.span()),
        _ => Some(k.span()),
    }
}
