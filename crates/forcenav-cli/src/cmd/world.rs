//! `forcenav world random`: one seeded random world written as a scenario file
//! (docs/random-worlds.md).
//!
//! The world is `forcenav_sim::worldgen::generate` on the built-in fig05-disk-pi's robot,
//! contact, field, controller, sensor and sim settings with `sim.horizon = 300` s (a random
//! world's route can be several times fig05's); the file's comment header says how it was
//! made and whether its goal is reachable.
//!
//! What it is not: the generator (`forcenav_sim::worldgen`) or a runner: `forcenav run FILE`
//! runs the world.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Subcommand;
use forcenav_sim::scenario::builtin;
use forcenav_sim::worldgen::{self, world_seed, Mix, CLEARANCE};
use forcenav_sim::Spec;

use crate::diag::Failure;

/// The built-in scenario whose settings a random world keeps.
pub(crate) const BASE: &str = "fig05-disk-pi";

/// `sim.horizon` of a random world (s).
pub(crate) const HORIZON: f64 = 300.0;

/// `forcenav world …`.
#[derive(Subcommand)]
pub(crate) enum WorldCmd {
    /// Write a seeded random world as a scenario file: start, goal and obstacles drawn from
    /// a mix of families (clutter, U-shapes, rooms, narrow gaps, …) in the unit disk, with
    /// whether the goal is reachable; fig05-disk-pi's settings, sim.horizon = 300 s.
    Random {
        /// World seed; with --index, the seed of a sweep's `[worlds]` block.
        #[arg(long)]
        seed: u64,
        /// The mix of families (`default`).
        #[arg(long, default_value = "default")]
        mix: String,
        /// Write world INDEX of the sweep whose `[worlds]` block has this seed and mix.
        #[arg(long)]
        index: Option<u64>,
        /// The scenario file to write.
        #[arg(long)]
        out: PathBuf,
        /// Replace an existing file.
        #[arg(long)]
        force: bool,
    },
}

/// The base spec: fig05-disk-pi with `sim.horizon` = [`HORIZON`].
pub(crate) fn base() -> Spec {
    let mut s = Spec::from_toml(builtin(BASE).expect("fig05-disk-pi is built in"))
        .expect("a built-in scenario parses");
    s.sim.horizon = HORIZON;
    s
}

/// Runs a `forcenav world` command.
pub(crate) fn world(cmd: WorldCmd) -> Result<ExitCode, Failure> {
    match cmd {
        WorldCmd::Random {
            seed,
            mix,
            index,
            out,
            force,
        } => random(seed, &mix, index, &out, force),
    }
}

/// `forcenav world random`.
fn random(
    seed: u64,
    mix: &str,
    index: Option<u64>,
    out: &Path,
    force: bool,
) -> Result<ExitCode, Failure> {
    let Some(m) = Mix::from_name(mix) else {
        let names: Vec<_> = Mix::ALL.iter().map(|m| m.name()).collect();
        return Err(Failure::usage(format!(
            "--mix {mix}: unknown mix (known: {})",
            names.join(", ")
        )));
    };
    if out.exists() && !force {
        return Err(Failure::usage(format!(
            "{} exists (pass --force to replace it)",
            out.display()
        )));
    }
    let ws = match index {
        Some(i) => world_seed(seed, i),
        None => seed,
    };
    let w = worldgen::generate(&base(), ws, m).map_err(Failure::io)?;
    let mut how = format!("forcenav world random --seed {seed}");
    if let Some(i) = index {
        how += &format!(" --index {i}");
    }
    how += &format!(" --mix {m}");
    let mut provenance = vec![format!(
        "made by `{how}`: {BASE}'s settings with sim.horizon = {HORIZON} s"
    )];
    if let Some(i) = index {
        provenance.push(format!(
            "world {i} of a sweep whose [worlds] block has seed = {seed}, mix = \"{m}\""
        ));
    }
    // The world leaves to fig05's preset what fig05 leaves to it.
    let mut written: toml::Table =
        toml::from_str(builtin(BASE).expect("fig05-disk-pi is built in")).expect("it parses");
    forcenav_sim::scenario::overrides::set_path(&mut written, "sim.horizon", HORIZON.into())
        .expect("sim is a table");
    write_atomically(
        out,
        worldgen::to_toml_from(&w, &provenance, Some(&written)).as_bytes(),
    )
    .map_err(|e| Failure::io(format!("{}: {e}", out.display())))?;
    let mut line = format!(
        "wrote {}: world seed {ws}, family {}, goal {}",
        out.display(),
        w.family,
        if w.reachable {
            "reachable"
        } else {
            "not reachable"
        }
    );
    if let Some(p) = w.narrowest_passage {
        if p >= 2.0 * CLEARANCE {
            line += &format!(", narrowest passage ≥ {:.1} mm", p * 1e3);
        } else {
            line += &format!(", narrowest passage {:.1} mm", p * 1e3);
        }
    }
    say_fmt!("{line}");
    Ok(ExitCode::SUCCESS)
}

/// Writes `bytes` to a temporary sibling of `path` and renames it into place, so `path` is
/// either absent, its old self, or complete.
fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}
