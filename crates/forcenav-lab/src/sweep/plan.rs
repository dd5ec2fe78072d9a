//! The run index set of a sweep: worlds × grid points × noise seeds, each point's scenario
//! (the base with `[set]` and the point's `[grid]` values applied, as `--set` would) compiled
//! once into a [`Model`] that all its runs share, the sweep hash, and shards.
//!
//! What it is not: it runs nothing ([`super::execute()`]).

use std::path::{Path, PathBuf};

use sha2::{Digest, Sha256};

use super::file::Parsed;
use super::{Build, Meta, SweepError};
use forcenav_sim::scenario::overrides::apply_values;
use forcenav_sim::scenario::{builtin, ScenarioError};
use forcenav_sim::Model;

/// One point of the sweep: a world (or the base's) and a grid point, compiled.
#[derive(Clone, Debug)]
pub struct Point {
    /// The compiled scenario, `sim.seed` = the sweep's `seed`.
    pub model: Model,
}

pub use super::worlds::WorldInfo;

/// `--shard I/N`: the runs whose index is I modulo N.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// Slice number, from 0 (as Slurm's array task ids).
    pub index: u64,
    /// Number of slices.
    pub count: u64,
}

impl Shard {
    /// Parses `I/N` with 0 ≤ I < N.
    pub fn parse(arg: &str) -> Result<Shard, SweepError> {
        let bad = |m: &str| SweepError::Shard {
            arg: arg.to_string(),
            message: m.to_string(),
        };
        let (i, n) = arg
            .split_once('/')
            .ok_or_else(|| bad("expected I/N, e.g. 0/4 (I from 0)"))?;
        let index: u64 = i.trim().parse().map_err(|_| bad("I is not a number"))?;
        let count: u64 = n.trim().parse().map_err(|_| bad("N is not a number"))?;
        if count == 0 {
            return Err(bad("N must be at least 1"));
        }
        if index >= count {
            return Err(bad("I must be below N (slices are numbered from 0)"));
        }
        Ok(Shard { index, count })
    }

    /// Whether run `i` belongs to this slice.
    pub fn contains(&self, i: u64) -> bool {
        i % self.count == self.index
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// A sweep ready to run: every point compiled.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The sweep file.
    pub parsed: Parsed,
    /// The base scenario as named in the file.
    pub base_name: String,
    /// [`Meta::sweep_hash`].
    pub hash: String,
    /// Grid keys in file order.
    pub keys: Vec<String>,
    /// Each grid key's values.
    pub values: Vec<Vec<toml::Value>>,
    /// The random worlds (empty without `[worlds]`).
    pub worlds: Vec<WorldInfo>,
    /// Points, world-major: point `w · G + g`.
    pub points: Vec<Point>,
    /// Noise seeds per point.
    pub seeds: u32,
    /// First noise seed.
    pub seed: u64,
}

/// A TOML value as it is written in runs.csv and summary.json: numbers in Rust's shortest
/// round-trip form, strings bare, anything else as TOML.
pub fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::Float(x) => format!("{x}"),
        toml::Value::Integer(i) => format!("{i}"),
        toml::Value::String(s) => s.clone(),
        toml::Value::Boolean(b) => format!("{b}"),
        other => other.to_string(),
    }
}

/// The base scenario's text and the directory its relative paths resolve against.
pub(crate) fn base_source(parsed: &Parsed) -> Result<(String, Option<PathBuf>), SweepError> {
    let name = &parsed.file.base;
    if let Some(text) = builtin(name) {
        return Ok((text.to_string(), None));
    }
    let dir = parsed
        .path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let p = dir.join(name);
    match std::fs::read_to_string(&p) {
        Ok(text) => Ok((
            text,
            Some(p.parent().map(Path::to_path_buf).unwrap_or_default()),
        )),
        Err(e) => Err(parsed.invalid(
            "base",
            None,
            format!(
                "`{name}` is not a built-in scenario (`forcenav list`) and {} cannot be read: {e}",
                p.display()
            ),
        )),
    }
}

/// SHA-256 (hex) of the sweep file's bytes, a zero byte, and the base scenario's bytes.
pub fn sweep_hash(sweep_text: &str, base_text: &str) -> String {
    let mut h = Sha256::new();
    h.update(sweep_text.as_bytes());
    h.update([0u8]);
    h.update(base_text.as_bytes());
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

/// Checks the sweep file's counts and keys: at least one seed and one world; every `[set]`
/// and `[grid]` key a valid key path, none of them `sim.seed` (the sweep's) nor, with
/// `[worlds]`, a key the generator writes; no key both fixed and swept.
fn check_keys(parsed: &Parsed) -> Result<(), SweepError> {
    let f = &parsed.file;
    if f.seeds == 0 {
        return Err(parsed.invalid("seeds", None, "must be at least 1".into()));
    }
    if let Some(w) = &f.worlds {
        if w.count == 0 {
            return Err(parsed.invalid("worlds", None, "count must be at least 1".into()));
        }
    }
    for (section, keys) in [("set", &parsed.set_keys), ("grid", &parsed.grid_keys)] {
        for k in keys.iter() {
            if let Err(m) = forcenav_sim::scenario::overrides::parse_key_path(k) {
                return Err(parsed.invalid(section, Some(k), m));
            }
            if k == "sim.seed" {
                return Err(parsed.invalid(
                    section,
                    Some(k),
                    "the noise seed is the sweep's: use `seed` and `seeds` (sim.seed = seed + k)"
                        .into(),
                ));
            }
            if f.worlds.is_some()
                && (k.starts_with("world.")
                    || k.starts_with("world[")
                    || k == "world"
                    || k == "start"
                    || k == "goal")
            {
                return Err(parsed.invalid(
                    section,
                    Some(k),
                    "[worlds] generates the world, start and goal: a key under `world.` (or `start`, `goal`) would be overwritten or would change every world; remove it or remove [worlds]".into(),
                ));
            }
        }
    }
    for k in &parsed.grid_keys {
        if f.set.contains_key(k) {
            return Err(parsed.invalid(
                "grid",
                Some(k),
                "also in [set]: a key is either fixed or swept".into(),
            ));
        }
    }
    Ok(())
}

/// Each `[grid]` key's list of values, in the keys' order; refused unless a non-empty list.
fn grid_lists(parsed: &Parsed) -> Result<Vec<Vec<toml::Value>>, SweepError> {
    let mut values = Vec::new();
    for k in &parsed.grid_keys {
        match &parsed.file.grid[k] {
            toml::Value::Array(a) if !a.is_empty() => values.push(a.clone()),
            _ => {
                return Err(parsed.invalid(
                    "grid",
                    Some(k),
                    "expected a non-empty list of values, e.g. [0.02, 0.05]".into(),
                ))
            }
        }
    }
    Ok(values)
}

/// A scenario error met while compiling the sweep's `context`, pointed at the `[grid]` or
/// `[set]` key it blames (an override's key, an invalid field), else at `base`.
fn scenario_error(parsed: &Parsed, context: String, source: ScenarioError) -> SweepError {
    let key = match &source {
        ScenarioError::Override { arg, .. } => Some(arg.as_str()),
        ScenarioError::Invalid { field, .. } => Some(field.as_str()),
        _ => None,
    };
    let span = match key {
        Some(k) if parsed.grid_keys.iter().any(|g| g == k) => parsed.span("grid", Some(k)),
        Some(k) if parsed.set_keys.iter().any(|g| g == k) => parsed.span("set", Some(k)),
        _ => parsed.span("base", None),
    };
    SweepError::Scenario {
        file: parsed.path.clone(),
        context,
        source: Box::new(source),
        span,
    }
}

/// What compiling one sweep point (world w, grid point g) reads.
struct PointCompiler<'a> {
    parsed: &'a Parsed,
    /// `[set]` and the first seed, applied to the base (not to generated worlds, which carry
    /// them already).
    fixed: &'a [(String, toml::Value)],
    /// Each grid key's values.
    values: &'a [Vec<toml::Value>],
    /// The scenario text of each world (the base alone without `[worlds]`).
    world_texts: &'a [String],
    /// The context named for the base scenario.
    base_ctx: &'a str,
    /// The directory the base's relative paths resolve against.
    base_dir: Option<&'a Path>,
}

impl PointCompiler<'_> {
    /// The context an error at point (w, g) names: the world and the grid values.
    fn context(&self, w: usize, g: usize, gv: &[toml::Value]) -> String {
        let keys = &self.parsed.grid_keys;
        let mut c = if self.parsed.file.worlds.is_some() {
            format!("world {w}")
        } else {
            String::new()
        };
        if !keys.is_empty() {
            if !c.is_empty() {
                c.push_str(", ");
            }
            let desc: Vec<String> = keys
                .iter()
                .zip(gv)
                .map(|(k, v)| format!("{k} = {}", value_text(v)))
                .collect();
            c.push_str(&format!("grid point {g} ({})", desc.join(", ")));
        }
        if c.is_empty() {
            c = self.base_ctx.to_string();
        }
        c
    }

    /// Compiles world `w` at grid point `g` into its model.
    fn compile(&self, w: usize, g: usize) -> Result<Point, SweepError> {
        let (parsed, f) = (self.parsed, &self.parsed.file);
        let mut vals = if f.worlds.is_some() {
            // The generated scenario already carries [set] and the seed.
            Vec::new()
        } else {
            self.fixed.to_vec()
        };
        let gv = grid_values(self.values, g);
        for (k, v) in parsed.grid_keys.iter().zip(&gv) {
            vals.push((k.clone(), v.clone()));
        }
        let spec = apply_values(&self.world_texts[w], &vals)
            .map_err(|e| scenario_error(parsed, self.context(w, g, &gv), e))?;
        if f.seeds > 1 && spec.sensor.noise_sigma == 0.0 && spec.sensor.drift_sigma == 0.0 {
            return Err(parsed.invalid(
                "seeds",
                None,
                format!(
                    "{}: sim.seed seeds only the sensor noise and drift, and this scenario has neither (sensor.noise_sigma = 0, sensor.drift_sigma = 0): its {} seeds would be {} copies of one run; set seeds = 1",
                    self.context(w, g, &gv),
                    f.seeds,
                    f.seeds
                ),
            ));
        }
        let model = spec
            .compile_in(self.base_dir)
            .map_err(|e| scenario_error(parsed, self.context(w, g, &gv), e))?;
        Ok(Point { model })
    }
}

impl Plan {
    /// Reads the sweep file at `path`, its base scenario, and compiles every point.
    pub fn load(path: &Path) -> Result<Plan, SweepError> {
        Plan::from_parsed(Parsed::read(path)?)
    }

    /// [`Plan::load`] from a parsed file.
    pub fn from_parsed(parsed: Parsed) -> Result<Plan, SweepError> {
        let f = &parsed.file;
        let (base_text, base_dir) = base_source(&parsed)?;
        let hash = sweep_hash(&parsed.text, &base_text);
        check_keys(&parsed)?;
        let values = grid_lists(&parsed)?;
        let set: Vec<(String, toml::Value)> = parsed
            .set_keys
            .iter()
            .map(|k| (k.clone(), f.set[k].clone()))
            .collect();
        // The base with [set] (and the sweep's first seed) applied: a world source.
        let mut fixed = set.clone();
        fixed.push(("sim.seed".into(), toml::Value::Integer(f.seed as i64)));
        let base_ctx = format!("base scenario `{}`", f.base);
        let base_spec = apply_values(&base_text, &fixed)
            .map_err(|e| scenario_error(&parsed, base_ctx.clone(), e))?;
        let (world_texts, worlds) = match &f.worlds {
            None => (vec![base_text.clone()], Vec::new()),
            Some(w) => {
                // What the base writes, [set] included: the keys it leaves to its preset stay
                // unset in the worlds' texts.
                let mut written: toml::Table =
                    toml::from_str(&base_text).expect("the base parsed above");
                for (k, v) in &fixed {
                    forcenav_sim::scenario::overrides::set_path(&mut written, k, v.clone())
                        .expect("the override applied above");
                }
                super_worlds(&parsed, &base_spec, &written, w)?
            }
        };
        let g_count: usize = values.iter().map(Vec::len).product();
        let points_spec: Vec<(usize, usize)> = (0..world_texts.len())
            .flat_map(|w| (0..g_count).map(move |g| (w, g)))
            .collect();
        let compiler = PointCompiler {
            parsed: &parsed,
            fixed: &fixed,
            values: &values,
            world_texts: &world_texts,
            base_ctx: &base_ctx,
            base_dir: base_dir.as_deref(),
        };
        use rayon::prelude::*;
        let points: Vec<Result<Point, SweepError>> = points_spec
            .par_iter()
            .map(|&(w, g)| compiler.compile(w, g))
            .collect();
        let points = points.into_iter().collect::<Result<Vec<_>, _>>()?;
        let keys = parsed.grid_keys.clone();
        Ok(Plan {
            base_name: f.base.clone(),
            hash,
            keys,
            values,
            worlds,
            points,
            seeds: f.seeds,
            seed: f.seed,
            parsed,
        })
    }

    /// Number of grid points G (1 without a grid).
    pub fn grid_points(&self) -> usize {
        self.values.iter().map(Vec::len).product()
    }

    /// Runs in the whole sweep.
    pub fn total(&self) -> u64 {
        self.points.len() as u64 * self.seeds as u64
    }

    /// `(world, grid point, seed number k)` of run `i`.
    pub fn decode(&self, i: u64) -> (usize, usize, u32) {
        let s = self.seeds as u64;
        let g = self.grid_points() as u64;
        let k = (i % s) as u32;
        let p = i / s;
        ((p / g) as usize, (p % g) as usize, k)
    }

    /// The grid values of grid point `g`, one per key.
    pub fn grid_values(&self, g: usize) -> Vec<toml::Value> {
        grid_values(&self.values, g)
    }

    /// The indices of `shard` (all of them for `None`), increasing.
    pub fn indices(&self, shard: Option<Shard>) -> Vec<u64> {
        (0..self.total())
            .filter(|&i| shard.is_none_or(|s| s.contains(i)))
            .collect()
    }

    /// `sweep.json` for this plan run by `build` (`shard` when it is one slice).
    pub fn meta(&self, build: &Build, shard: Option<Shard>) -> Meta {
        Meta {
            sweep_hash: self.hash.clone(),
            build: build.clone(),
            sweep_file: self.parsed.path.display().to_string(),
            base: self.base_name.clone(),
            total_runs: self.total(),
            keys: self.keys.clone(),
            values: self
                .values
                .iter()
                .map(|vs| vs.iter().map(value_text).collect())
                .collect(),
            seeds: self.seeds,
            seed: self.seed,
            worlds: self.parsed.file.worlds.as_ref().map(|w| w.count),
            shard: shard.map(|s| s.to_string()),
        }
    }
}

/// The values of grid point `g` (mixed radix, the last key fastest).
fn grid_values(values: &[Vec<toml::Value>], mut g: usize) -> Vec<toml::Value> {
    let mut out = vec![toml::Value::Boolean(false); values.len()];
    for (j, vs) in values.iter().enumerate().rev() {
        out[j] = vs[g % vs.len()].clone();
        g /= vs.len();
    }
    out
}

/// The scenario texts and records of the random worlds of `[worlds]`.
fn super_worlds(
    parsed: &Parsed,
    base: &forcenav_sim::Spec,
    written: &toml::Table,
    w: &super::file::WorldsSpec,
) -> Result<(Vec<String>, Vec<WorldInfo>), SweepError> {
    super::worlds::generate_all(parsed, base, written, w)
}
