//! `forcenav export mjcf SCENARIO --out FILE`: a scenario's world and point robot, in the
//! plane or in space, as a MuJoCo model (MJCF XML, [`forcenav_sim::export::mjcf`]), written atomically; an arm
//! scenario, or an obstacle no larger than the robot sphere, is refused naming the key, with
//! the scenario's source pointed at (exit 2, nothing written).
//!
//! What it is not: the writer of the XML (`forcenav_sim::export`) or a MuJoCo runner
//! (`examples/mujoco/mujoco_fig05.py` runs a model under forcenav's controller).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Subcommand;
use forcenav_sim::export::mjcf::{self, ExportError, MjcfOptions};

use super::world::write_atomically;
use crate::diag::{export_failure, Failure};
use crate::load::load_model;

/// `forcenav export …`.
#[derive(Subcommand)]
pub(crate) enum ExportCmd {
    /// Write a scenario's world and point robot as MuJoCo MJCF: a body of the robot's mass on
    /// slide joints x, y (and z in a 3-D scenario) with motors ux, uy (uz), a small sphere for
    /// the point (every obstacle shrunk by its radius), one geom per obstacle (a group's
    /// members one each; a 3-D box turned by its rpy as a quaternion), contact compliance
    /// from world.stiffness/damping, timestep = the plant substep. Arm scenarios are refused.
    Mjcf {
        /// Built-in name or path to a .toml file.
        scenario: String,
        /// The MJCF file to write.
        #[arg(long)]
        out: PathBuf,
        /// Override a field: --set world.stiffness=2e4.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Radius of the robot's collision sphere (m); every obstacle is shrunk by it.
        #[arg(long, default_value_t = MjcfOptions::default().robot_radius)]
        robot_radius: f64,
        /// Replace an existing file.
        #[arg(long)]
        force: bool,
    },
}

/// Runs a `forcenav export` command.
pub(crate) fn export(cmd: ExportCmd) -> Result<ExitCode, Failure> {
    match cmd {
        ExportCmd::Mjcf {
            scenario,
            out,
            set,
            robot_radius,
            force,
        } => export_mjcf(&scenario, &out, &set, robot_radius, force),
    }
}

/// `forcenav export mjcf`.
fn export_mjcf(
    scenario: &str,
    out: &Path,
    set: &[String],
    robot_radius: f64,
    force: bool,
) -> Result<ExitCode, Failure> {
    if out.exists() && !force {
        return Err(Failure::usage(format!(
            "{} exists (pass --force to replace it)",
            out.display()
        )));
    }
    let (src, _, model) = load_model(scenario, set)?;
    let opts = MjcfOptions {
        robot_radius,
        ..MjcfOptions::default()
    };
    let m = mjcf::to_mjcf(&model, &opts).map_err(|e| match &e {
        ExportError::Unsupported { field, message } => export_failure(&src, field, message),
        ExportError::Options(_) => Failure::usage(e),
    })?;
    write_atomically(out, m.xml.as_bytes())
        .map_err(|e| Failure::io(format!("{}: {e}", out.display())))?;
    say_fmt!(
        "wrote {}: {} as MJCF, {} geom{} for {} obstacle{}, robot sphere r = {} m on {} slide joints, timestep {} s",
        out.display(),
        model.spec.name,
        m.geoms,
        if m.geoms == 1 { "" } else { "s" },
        m.obstacles,
        if m.obstacles == 1 { "" } else { "s" },
        robot_radius,
        m.dim,
        m.timestep
    );
    Ok(ExitCode::SUCCESS)
}
