//! `[worlds]`: the random worlds of a sweep, world k generated from the base scenario (with
//! `[set]` applied) by [`crate::worldgen::generate`] with seed
//! [`crate::worldgen::world_seed`]`(seed, k)`, in parallel; each world's scenario is then the
//! starting text of its grid points. A key some preset governs is written in a world's text only
//! when the base (with `[set]`) writes it ([`forcenav_sim::scenario::preset::strip_unwritten`]).
//!
//! What it is not: the generator itself ([`crate::worldgen`]).

use super::file::{Parsed, WorldsSpec};
use super::SweepError;
use crate::worldgen::{generate, world_seed, Mix};
use forcenav_sim::Spec;

/// What a random world records besides its scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct WorldInfo {
    /// The generator's family of this world (`clutter`, `u_shape`, …).
    pub family: String,
    /// Whether the goal is reachable from the start (the generator's flood fill).
    pub reachable: bool,
}

/// Each world's scenario text and record, world 0 first.
pub(crate) fn generate_all(
    parsed: &Parsed,
    base: &Spec,
    written: &toml::Table,
    w: &WorldsSpec,
) -> Result<(Vec<String>, Vec<WorldInfo>), SweepError> {
    use rayon::prelude::*;
    let mix: Mix =
        toml::Value::String(w.mix.clone())
            .try_into()
            .map_err(|e: toml::de::Error| {
                parsed.invalid(
                    "worlds",
                    Some("mix"),
                    forcenav_sim::scenario::with_suggestion(e.message()),
                )
            })?;
    let worlds: Vec<Result<(String, WorldInfo), SweepError>> = (0..w.count)
        .into_par_iter()
        .map(|k| {
            let g = generate(base, world_seed(w.seed, k), mix)
                .map_err(|e| parsed.invalid("worlds", None, format!("world {k}: {e}")))?;
            // Keys the base left to its preset stay unset, so that a `controller.preset`
            // grid or set key still selects them.
            let mut table = toml::Table::try_from(&g.spec).expect("a spec always serialises");
            forcenav_sim::scenario::preset::strip_unwritten(&mut table, written);
            let text = toml::to_string(&table).expect("a table always serialises");
            Ok((
                text,
                WorldInfo {
                    family: g.family.to_string(),
                    reachable: g.reachable,
                },
            ))
        })
        .collect();
    let worlds = worlds.into_iter().collect::<Result<Vec<_>, _>>()?;
    Ok(worlds.into_iter().unzip())
}
