//! `forcenav`: run touch-based navigation scenarios and write the paper's Section 6 report.
//!
//! Exit codes: 0 success (a run that converged, a written report); 1 completed but not
//! successful (a run whose termination is not `converged`); 2 invalid input or usage;
//! 3 I/O or internal error.
//!
//! This file is the command line only (clap's declaration and the dispatch); each command
//! is in `cmd/`, failures and their rendering in `diag.rs`, scenario loading in `load.rs`.
//!
//! What it is not: the simulator (`forcenav_sim`) or the figures and report
//! (`forcenav_report`).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// `println!` that ignores a closed stdout (see [`say`]).
macro_rules! say_fmt {
    ($($arg:tt)*) => {
        $crate::say(&format!($($arg)*))
    };
}

mod cmd;
mod diag;
mod load;

use diag::Failure;

#[derive(Parser)]
#[command(
    name = "forcenav",
    version,
    about = "Touch-based robot navigation: the hybrid velocity/force control of Palejiya & Tanner",
    after_help = "Exit codes: 0 success, 1 completed but not successful, 2 invalid input or usage, 3 I/O or internal error."
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// List the built-in scenarios.
    List,
    /// Check scenario files without running them (exit 2 on the first invalid one).
    Validate {
        /// Scenario files (or built-in names).
        #[arg(required = true)]
        scenarios: Vec<String>,
        /// Treat warnings (gains that break (23)) as errors.
        #[arg(long)]
        strict: bool,
    },
    /// Print the fully resolved scenario as TOML (every default written out).
    Show {
        /// Built-in name or path to a .toml file.
        scenario: String,
        /// Override a field: --set controller.k_d_contact=40 (TOML value; bare words are strings).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Print the scenario file's JSON Schema (for editors) or its reference
    /// (docs/scenario-format.md): every key, type, unit, default and meaning.
    Schema {
        /// `json` (the JSON Schema, docs/scenario.schema.json) or `markdown`
        /// (docs/scenario-format.md).
        #[arg(long, value_enum, default_value = "json")]
        format: cmd::schema::SchemaFormat,
    },
    /// Run one scenario and write trajectory.csv, events.csv and summary.json.
    Run {
        /// Built-in name or path to a .toml file.
        scenario: String,
        /// Output directory (default `runs/<name>`).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override a field: --set controller.k_d_contact=40.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Keep every N-th row of trajectory.csv (switch rows are always kept).
        #[arg(long, default_value_t = 1)]
        every: u64,
        /// Replace an existing output directory even if forcenav did not write it.
        #[arg(long)]
        force: bool,
    },
    /// Check a scenario's gains: (23), the spectra of A (17) and P (21), the strict speed
    /// bound, the normal force loop's poles and surface following.
    Check {
        /// Built-in name or path to a .toml file.
        scenario: String,
        /// Override a field: --set controller.k_f=0.1.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Impact speed to size v_d for the surface-following check (m/s).
        #[arg(long, default_value_t = 0.05)]
        speed: f64,
        /// Curvature radius for the surface-following check (m); default: the world's smallest.
        #[arg(long)]
        radius: Option<f64>,
        /// Print the report as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Print the arm's dynamics at one state as JSON: M, C q̇, G, τ = ID(q̈), FD(τ = 0), tip,
    /// J, J̇q̇ — for checking against other libraries.
    Dynamics {
        /// A planar revolute chain in URDF.
        #[arg(long, conflicts_with = "arm")]
        urdf: Option<PathBuf>,
        /// A built-in arm (`paper-3r`).
        #[arg(long)]
        arm: Option<String>,
        /// Joint angles, comma-separated (rad).
        #[arg(long, allow_hyphen_values = true)]
        q: String,
        /// Joint rates (rad/s); zeros by default.
        #[arg(long, allow_hyphen_values = true)]
        qd: Option<String>,
        /// Joint accelerations for inverse dynamics (rad/s²); zeros by default.
        #[arg(long, allow_hyphen_values = true)]
        qdd: Option<String>,
        /// In-plane gravity gx,gy (m/s²).
        #[arg(long, allow_hyphen_values = true)]
        gravity: Option<String>,
    },
    /// Map the scenario's navigation function: field.csv (x, y, phi, grad_x, grad_y, beta) on
    /// an N×N grid over the workspace, and its critical points in the known free space.
    Field {
        /// Built-in name or path to a .toml file.
        scenario: String,
        /// Grid points per side.
        #[arg(long, default_value_t = 200)]
        grid: usize,
        /// Output directory (default `runs/<name>-field`).
        #[arg(long)]
        out: Option<PathBuf>,
        /// κ: a number, or `auto` to tune it (doubling, then bisection, verified by a scan).
        #[arg(long)]
        kappa: Option<String>,
        /// Override a field: --set field.kappa=4.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Replace an existing output directory even if forcenav did not write it.
        #[arg(long)]
        force: bool,
    },
    /// Draw the figures that fit one run directory (path, speed, coordinates, force, φ; a run
    /// in space: its path in top, front, side and perspective views).
    Plot {
        /// A run directory written by `forcenav run`.
        run: PathBuf,
        /// Output directory for the figures (default `<run>/figures`).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Write one self-contained HTML page that plays a run (world, robot or arm, force, mode;
    /// a run in space: an interactive 3-D view to orbit and zoom).
    Animate {
        /// A run directory written by `forcenav run`.
        run: PathBuf,
        /// Output file (default `<run>/animation.html`).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Run a sweep file: a grid of overrides × noise seeds (× random worlds) in parallel,
    /// into runs.csv, summary.json and, for a two-key grid, heat maps (docs/sweeps.md).
    Sweep {
        /// The sweep file (TOML).
        file: PathBuf,
        /// Output directory (default `runs/<sweep file name>`).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads (default: every core).
        #[arg(long)]
        threads: Option<usize>,
        /// Run only slice I of N (I from 0, as Slurm's SLURM_ARRAY_TASK_ID): the runs whose
        /// index is I modulo N.
        #[arg(long, value_name = "I/N")]
        shard: Option<String>,
        /// Continue the sweep in --out: drop a torn last line, run the missing indices.
        #[arg(long)]
        resume: bool,
        /// Also write every run's directory under `OUT/runs/<index>/`.
        #[arg(long)]
        keep_runs: bool,
        /// With --keep-runs: keep every N-th trajectory row (switch rows are always kept).
        #[arg(long, default_value_t = 1)]
        every: u64,
    },
    /// Merge the shard directories of one sweep into OUT (exit 1 when runs are missing).
    SweepMerge {
        /// The merged directory.
        out: PathBuf,
        /// The shard directories.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
    },
    /// Generate scenario files: `world random` writes a seeded random world.
    World {
        #[command(subcommand)]
        cmd: cmd::world::WorldCmd,
    },
    /// Write a scenario for another simulator: `export mjcf` writes a scenario's world and
    /// point robot (2-D or 3-D) as MuJoCo MJCF XML.
    Export {
        #[command(subcommand)]
        cmd: cmd::export::ExportCmd,
    },
    /// Benchmark every controller — the paper's law literal, the `paper-robust` preset, the
    /// new default, Bug2 and a potential field given the true map (the oracle) — on the
    /// canonical mobile worlds and N seeded random worlds; writes table.csv, table.md,
    /// runs.csv, worlds.csv, failures/ and the figure. `--robot arm`: the paper's 3-link arm
    /// under `paper-robust` and the new defaults with tip or tip + joint-torque sensing, with
    /// and without actuator limits, on the canonical arm worlds and N worlds of the `arm` mix.
    BenchNav {
        /// Which robot: `mobile` (the point robot) or `arm` (the paper's 3-link arm).
        #[arg(long, value_enum, default_value = "mobile")]
        robot: cmd::bench_nav::BenchRobot,
        /// Random worlds of the generator's `default` mix (`arm` mix with `--robot arm`;
        /// world k from seed S as a sweep's `[worlds]` block draws it).
        #[arg(long, default_value_t = 30)]
        worlds: u64,
        /// Seed of the random worlds.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Threads (default: all cores); the outputs do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Output directory (default runs/bench-nav, runs/bench-nav-arm with `--robot arm`).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Run every built-in scenario (and the scenarios in space) and write the Section 6 report.
    Paper {
        /// Output directory.
        #[arg(long, default_value = "report")]
        out: PathBuf,
        /// Replace an existing output directory even if forcenav did not write it.
        #[arg(long)]
        force: bool,
    },
}

/// Prints a line to stdout, ignoring a closed pipe (`forcenav … | head` must not panic).
fn say(line: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stdout(), "{line}");
}

fn real_main() -> Result<ExitCode, Failure> {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return Ok(ExitCode::from(code));
        }
    };
    match cli.cmd {
        Cmd::List => cmd::scenarios::list(),
        Cmd::Validate { scenarios, strict } => cmd::scenarios::validate(&scenarios, strict),
        Cmd::Show { scenario, set } => cmd::scenarios::show(&scenario, &set),
        Cmd::Schema { format } => cmd::schema::schema(format),
        Cmd::Run {
            scenario,
            out,
            set,
            every,
            force,
        } => cmd::run::run(&scenario, out, &set, every, force),
        Cmd::Paper { out, force } => cmd::paper::paper(&out, force),
        Cmd::BenchNav {
            robot,
            worlds,
            seed,
            threads,
            out,
        } => cmd::bench_nav::bench_nav(robot, worlds, seed, threads, out),
        Cmd::World { cmd } => cmd::world::world(cmd),
        Cmd::Export { cmd } => cmd::export::export(cmd),
        Cmd::Sweep {
            file,
            out,
            threads,
            shard,
            resume,
            keep_runs,
            every,
        } => cmd::sweep::sweep(&file, out, threads, shard, resume, keep_runs, every),
        Cmd::SweepMerge { out, dirs } => cmd::sweep::merge(&out, &dirs),
        Cmd::Animate { run, out } => cmd::view::animate(&run, out),
        Cmd::Plot { run, out } => cmd::view::plot(&run, out),
        Cmd::Field {
            scenario,
            grid,
            out,
            kappa,
            set,
            force,
        } => cmd::field::field(&scenario, grid, out, kappa, set, force),
        Cmd::Dynamics {
            urdf,
            arm,
            q,
            qd,
            qdd,
            gravity,
        } => cmd::dynamics::dynamics(urdf, arm, &q, qd, qdd, gravity),
        Cmd::Check {
            scenario,
            set,
            speed,
            radius,
            json,
        } => cmd::check::check(&scenario, &set, speed, radius, json),
    }
}

fn main() -> ExitCode {
    // Ctrl-C, SIGTERM (timeout, kill, systemd, Slurm) and SIGHUP (ctrlc's `termination`
    // feature): remove the temporary output directories and this process's output locks so
    // nothing half-written stays behind, and exit 130. ctrlc does not say which signal came.
    // A sweep keeps its journal: the append in progress completes, and the message says how
    // many runs runs.csv holds.
    let _ = ctrlc::set_handler(|| {
        let sweep = forcenav_lab::sweep::interrupt_note();
        forcenav_sim::output::cleanup_pending();
        match sweep {
            Some(note) => eprintln!(
                "interrupted (SIGINT/SIGTERM/SIGHUP): {note}; unfinished runs' temporaries removed"
            ),
            None => eprintln!(
                "interrupted (SIGINT/SIGTERM/SIGHUP): partial output removed, no output written"
            ),
        }
        std::process::exit(130);
    });
    // Long messages stay on one line: they name file, line and field, and scripts grep them.
    let _ = miette::set_hook(Box::new(|_| {
        Box::new(miette::MietteHandlerOpts::new().wrap_lines(false).build())
    }));
    match real_main() {
        Ok(code) => code,
        Err(f) => {
            eprintln!("{:?}", f.report);
            ExitCode::from(f.code)
        }
    }
}
