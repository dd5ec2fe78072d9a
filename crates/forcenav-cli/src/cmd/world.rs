//! `forcenav world random`: one seeded random world written as a scenario file
//! (docs/random-worlds.md).
//!
//! The world is `forcenav_lab::worldgen::generate` on the built-in fig05-disk-pi's robot,
//! contact, field, controller, sensor and sim settings with `sim.horizon = 300` s (a random
//! world's route can be several times fig05's); with `--mix arm`, on fig12-arm-disk-pi's arm,
//! start pose and settings as they are. The file's comment header says how it was made and
//! whether its goal is reachable.
//!
//! What it is not: the generator (`forcenav_lab::worldgen`) or a runner: `forcenav run FILE`
//! runs the world.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Subcommand;
use forcenav_lab::worldgen::{self, world_seed, Mix, CLEARANCE};
use forcenav_sim::scenario::builtin;
use forcenav_sim::Spec;

use crate::diag::Failure;

/// The built-in scenario whose settings a random world keeps.
pub(crate) const BASE: &str = "fig05-disk-pi";

/// `sim.horizon` of a random world (s).
pub(crate) const HORIZON: f64 = 300.0;

/// The built-in scenario whose arm, start pose and settings an arm world (`--mix arm`) keeps.
pub(crate) const ARM_BASE: &str = "fig12-arm-disk-pi";

/// `forcenav world …`.
#[derive(Subcommand)]
pub(crate) enum WorldCmd {
    /// Write a seeded random world as a scenario file: start, goal and obstacles drawn from
    /// a mix of families (clutter, U-shapes, rooms, narrow gaps, …) in the unit disk, with
    /// whether the goal is reachable; fig05-disk-pi's settings, sim.horizon = 300 s. With
    /// `--mix arm`: goal and obstacles round fig12-arm-disk-pi's, its arm and settings, the
    /// reachability decided in joint space.
    Random {
        /// World seed; with --index, the seed of a sweep's `[worlds]` block.
        #[arg(long)]
        seed: u64,
        /// The mix of families (`default`, or `arm` for the 3-link arm).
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

/// The base spec of an arm world: fig12-arm-disk-pi as it is.
pub(crate) fn arm_base() -> Spec {
    Spec::from_toml(builtin(ARM_BASE).expect("fig12-arm-disk-pi is built in"))
        .expect("a built-in scenario parses")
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
    let arm = m == Mix::Arm;
    let space = m == Mix::Space;
    let b = if arm {
        arm_base()
    } else if space {
        worldgen::space::base()
    } else {
        base()
    };
    let w = worldgen::generate(&b, ws, m).map_err(Failure::io)?;
    let mut how = format!("forcenav world random --seed {seed}");
    if let Some(i) = index {
        how += &format!(" --index {i}");
    }
    how += &format!(" --mix {m}");
    let mut provenance = vec![if arm {
        format!("made by `{how}`: {ARM_BASE}'s arm, start pose and settings")
    } else if space {
        format!(
            "made by `{how}`: fig05-3d's settings with sim.horizon = {} s",
            worldgen::space::HORIZON
        )
    } else {
        format!("made by `{how}`: {BASE}'s settings with sim.horizon = {HORIZON} s")
    }];
    if let Some(i) = index {
        provenance.push(format!(
            "world {i} of a sweep whose [worlds] block has seed = {seed}, mix = \"{m}\""
        ));
    }
    // The world leaves to its base's preset what the base leaves to it.
    let base_name = if arm {
        ARM_BASE
    } else if space {
        "fig05-3d"
    } else {
        BASE
    };
    let mut written: toml::Table =
        toml::from_str(builtin(base_name).expect("built in")).expect("it parses");
    if !arm {
        let horizon = if space {
            worldgen::space::HORIZON
        } else {
            HORIZON
        };
        forcenav_sim::scenario::overrides::set_path(&mut written, "sim.horizon", horizon.into())
            .expect("sim is a table");
    }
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
/// either absent, its old self, or complete (also `forcenav export`'s writer).
pub(crate) fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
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
