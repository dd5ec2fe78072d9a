//! `forcenav bench-nav`: every controller — the paper's law literal, the `paper-robust`
//! preset, the new default, Bug2 and the potential-field oracle — on the canonical mobile
//! worlds and on N seeded random worlds of the generator's `default` mix, on the same
//! sensor and physics, and the table that compares them.
//!
//! - [`CONTROLLERS`]: each controller as its full `--set` list over the world's scenario;
//! - [`worlds`]: the canonical worlds ([`CANONICAL`], horizon [`HORIZON`]) and the random
//!   ones ([`crate::worldgen::generate`] on [`base`], world k of seed S as a sweep's
//!   `[worlds]` block draws it: [`crate::worldgen::world_seed`]`(S, k)`), each with whether
//!   its goal is reachable and its shortest free path ([`crate::worldgen::reach`]);
//! - [`run_all`]: every (world, controller) run on a rayon pool, results in index order
//!   (identical whatever the thread count);
//! - [`table`](mod@table): success rates with Wilson intervals, medians, the files;
//! - [`arm`](mod@arm): the same for the paper's 3-link arm (`forcenav bench-nav --robot arm`):
//!   its configurations, worlds of the generator's `arm` mix, and a table that adds each end
//!   and the safety record.
//!
//! What it is not: a sweep (no journal, no resume, no shards: a benchmark reruns in
//! minutes), and no figure (`forcenav-report` draws them from `table.csv` and `runs.csv`).

pub mod arm;
pub mod table;

use forcenav_control::supervisor::ExitCause;

use crate::worldgen::{generate, reach, world_seed, Mix, WorldGenError};
use forcenav_sim::record::{EpisodeEnd, Row, Termination};
use forcenav_sim::run::{run, Observer};
use forcenav_sim::scenario::{apply_overrides, builtin, KnownSpec, ScenarioError, Spec};

pub use table::{summarise, write, TableRow};

/// The canonical mobile worlds (docs/scenarios.md: each distinct point-robot world).
pub const CANONICAL: [&str; 4] = ["fig05-disk-pi", "fig09-maze", "fig11-normal-hit", "trap-pi"];

/// Horizon of every benchmark run (s): the random worlds' (`forcenav world random`), also
/// given to the canonical worlds so that slower controllers are not cut short.
pub const HORIZON: f64 = 300.0;

/// The sim settings every benchmark world gets: [`HORIZON`], and the stall test at its
/// default (`sim.stall_time`, which the `paper-robust` preset turns off), so that every
/// controller meets the same termination tests and a run at rest away from the goal (the
/// potential field's local minima) ends `stalled` rather than at the horizon.
fn bench_sim(s: &mut Spec) {
    s.sim.horizon = HORIZON;
    s.sim.stall_time = forcenav_sim::scenario::SimSpec::default().stall_time;
}

/// The built-in scenario whose robot, gains, sensor and sim settings the random worlds keep.
pub const BASE: &str = "fig05-disk-pi";

/// One benchmarked controller: a name and the `--set` list that makes it from a world's
/// scenario.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerDef {
    /// Name in the table.
    pub name: &'static str,
    /// The `--set` overrides, in order.
    pub sets: &'static [&'static str],
    /// Whether the world's obstacles are copied into `field.known` (the oracle).
    pub copies_world: bool,
}

impl ControllerDef {
    /// The full `--set` list as the table prints it (the known-map copy included).
    pub fn set_text(&self) -> String {
        let mut s: Vec<String> = self.sets.iter().map(|s| format!("--set {s}")).collect();
        if self.copies_world {
            s.push("field.known = world.obstacles (copied: the oracle's map)".into());
        }
        s.join(" ")
    }
}

/// The five controllers. `default` replaces the whole `[controller]` table by the preset
/// module's `default` (the serde defaults at run time); `bug2` does the same with Bug2's
/// leave rule in place of the guard (33b) and no cycle handling of the hybrid supervisor
/// (Bug2's own full-circuit test, `sim.loop_tol`, decides `unreachable`), so that it slides
/// with the new default's contact law; the others keep the world's gains (fig05's for the
/// random worlds) with the `paper-robust` preset (the potential field reads only K_D of (6)
/// and the field's scale c).
pub const CONTROLLERS: [ControllerDef; 5] = [
    ControllerDef {
        name: "paper-literal",
        sets: &[
            "controller.preset=paper-robust",
            "controller.contact_recovery=none",
            "controller.curvature=none",
        ],
        copies_world: false,
    },
    ControllerDef {
        name: "paper-robust",
        sets: &["controller.preset=paper-robust"],
        copies_world: false,
    },
    ControllerDef {
        name: "default",
        sets: &["controller={ preset = \"default\" }"],
        copies_world: false,
    },
    ControllerDef {
        name: "bug2",
        sets: &["controller={ preset = \"default\", kind = \"bug2\", cycles = \"none\" }"],
        copies_world: false,
    },
    ControllerDef {
        name: "potential-field",
        sets: &[
            "controller.preset=paper-robust",
            "controller.kind=potential_field",
        ],
        copies_world: true,
    },
];

/// Why the benchmark could not run.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// A world could not be generated.
    #[error("world {index}: {source}")]
    World {
        /// Index of the random world.
        index: u64,
        /// The generator's error.
        source: WorldGenError,
    },
    /// A controller's scenario did not build.
    #[error("world {world}, controller {controller}: {source}")]
    Scenario {
        /// World name.
        world: String,
        /// Controller name.
        controller: String,
        /// The scenario error.
        source: ScenarioError,
    },
    /// Writing the output failed.
    #[error(transparent)]
    Output(#[from] forcenav_sim::output::OutputError),
    /// The thread pool could not be built.
    #[error("thread pool of {threads} threads: {message}")]
    Threads {
        /// Threads asked for.
        threads: usize,
        /// rayon's message.
        message: String,
    },
}

/// One benchmark world.
#[derive(Clone, Debug, PartialEq)]
pub struct World {
    /// Scenario name (`fig05-disk-pi`, `random-u_shape-123…`).
    pub name: String,
    /// `canonical` or the generator's family.
    pub family: String,
    /// Whether it is one of [`CANONICAL`].
    pub canonical: bool,
    /// The scenario, TOML (horizon [`HORIZON`]).
    pub text: String,
    /// Whether the goal is reachable (the generator's flood fill at 1 mm clearance).
    pub reachable: bool,
    /// Length of the shortest free path ([`reach::shortest_path`]), m.
    pub shortest: Option<f64>,
}

/// The base of the random worlds: [`BASE`] with the benchmark's sim settings (horizon
/// [`HORIZON`], the stall test on).
pub fn base() -> Spec {
    let mut s = Spec::from_toml(builtin(BASE).expect("the base is built in"))
        .expect("built-in scenarios parse");
    bench_sim(&mut s);
    s
}

/// The keys built-in `name` writes, with the benchmark's sim settings ([`bench_sim`]): what a
/// benchmark world's text keeps ([`Spec::to_toml_leaving_presets`]), so that every
/// preset-governed key the file leaves unset (`field.v_max`, …) is left to the controller's
/// preset rather than written out with `paper-robust`'s value.
fn written(name: &str) -> toml::Table {
    let mut t: toml::Table = toml::from_str(builtin(name).expect("benchmark worlds are built in"))
        .expect("built-in scenarios are TOML");
    let sim = t
        .entry("sim")
        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    if let toml::Value::Table(sim) = sim {
        sim.insert("horizon".into(), toml::Value::Float(HORIZON));
        sim.insert(
            "stall_time".into(),
            toml::Value::Float(forcenav_sim::scenario::SimSpec::default().stall_time),
        );
    }
    t
}

fn with_reach(
    name: String,
    family: String,
    canonical: bool,
    spec: &Spec,
    written: &toml::Table,
) -> World {
    let model = spec.compile().expect("benchmark worlds compile");
    let obs = &model.world.obstacles;
    let r = model.world.workspace_radius;
    let reachable = reach::reachable(
        obs,
        r,
        model.start,
        model.goal,
        crate::worldgen::REACH_CLEARANCE,
    );
    let shortest = if reachable {
        reach::shortest_path(obs, r, model.start, model.goal)
    } else {
        None
    };
    World {
        name,
        family,
        canonical,
        text: spec.to_toml_leaving_presets(written),
        reachable,
        shortest,
    }
}

/// The canonical worlds, then `count` random worlds of seed `seed`, in that order (random
/// worlds generated in parallel on the current rayon pool).
pub fn worlds(count: u64, seed: u64) -> Result<Vec<World>, BenchError> {
    use rayon::prelude::*;
    let mut out: Vec<World> = CANONICAL
        .par_iter()
        .map(|name| {
            let mut s = Spec::from_toml(builtin(name).expect("canonical worlds are built in"))
                .expect("built-in scenarios parse");
            bench_sim(&mut s);
            with_reach(
                name.to_string(),
                "canonical".into(),
                true,
                &s,
                &written(name),
            )
        })
        .collect();
    let b = base();
    let base_written = written(BASE);
    let random: Result<Vec<World>, BenchError> = (0..count)
        .into_par_iter()
        .map(|k| {
            let g = generate(&b, world_seed(seed, k), Mix::default())
                .map_err(|source| BenchError::World { index: k, source })?;
            Ok(with_reach(
                g.spec.name.clone(),
                g.family.to_string(),
                false,
                &g.spec,
                &base_written,
            ))
        })
        .collect();
    out.extend(random?);
    Ok(out)
}

/// The scenario of `world` under controller `c`: its `--set` list applied, and for the
/// oracle the world's obstacles copied into `field.known`.
pub fn scenario(world: &World, c: &ControllerDef) -> Result<Spec, BenchError> {
    let sets: Vec<String> = c.sets.iter().map(|s| s.to_string()).collect();
    let err = |source| BenchError::Scenario {
        world: world.name.clone(),
        controller: c.name.into(),
        source,
    };
    let mut spec = apply_overrides(&world.text, &sets).map_err(err)?;
    if c.copies_world {
        spec.field.known = spec
            .world
            .obstacles
            .iter()
            .map(KnownSpec::from_obstacle)
            .collect();
    }
    spec.compile().map_err(err)?;
    Ok(spec)
}

/// What one benchmark run measured.
#[derive(Clone, Debug, PartialEq)]
pub struct RunResult {
    /// Index of the world in [`worlds`]'s list.
    pub world: usize,
    /// Index of the controller in [`CONTROLLERS`].
    pub controller: usize,
    /// How it ended.
    pub termination: Termination,
    /// First time within the convergence tolerance (s).
    pub t_converged: Option<f64>,
    /// Length of the path travelled (m), sample to sample.
    pub path_length: f64,
    /// Peak true contact force over plant substeps (N).
    pub peak_force: f64,
    /// Contact episodes.
    pub episodes: usize,
    /// Episodes that ended by `contact_lost`.
    pub contact_lost: usize,
    /// Control samples in contact mode, and those with no true contact force.
    pub contact_samples: u64,
    /// See `contact_samples`.
    pub spurious_samples: u64,
    /// Success: `converged` on a reachable world, `unreachable` on an unreachable one.
    pub success: bool,
    /// The termination's sentence (when and why it ended).
    pub detail: String,
    /// Arm runs: the peaks of the safety record (None for a point robot).
    pub arm: Option<arm::ArmPeaks>,
}

/// Sums the path length and counts contact samples.
#[derive(Default)]
struct PathLength {
    last: Option<forcenav_control::math::Vec2>,
    length: f64,
    contact: u64,
}

impl Observer for PathLength {
    fn row(&mut self, r: &Row) {
        if let Some(p) = self.last {
            self.length += (r.x - p).norm();
        }
        self.last = Some(r.x);
        if r.mode == forcenav_control::supervisor::Mode::Contact {
            self.contact += 1;
        }
    }
}

/// Runs controller `ci` of [`CONTROLLERS`] on world `wi` of `worlds`.
pub fn run_one(worlds: &[World], wi: usize, ci: usize) -> Result<RunResult, BenchError> {
    run_def(worlds, wi, ci, &CONTROLLERS[ci])
}

/// Runs controller `c` (index `ci` in its list) on world `wi` of `worlds`.
pub(crate) fn run_def(
    worlds: &[World],
    wi: usize,
    ci: usize,
    c: &ControllerDef,
) -> Result<RunResult, BenchError> {
    let w = &worlds[wi];
    let spec = scenario(w, c)?;
    let model = spec.compile().map_err(|source| BenchError::Scenario {
        world: w.name.clone(),
        controller: c.name.into(),
        source,
    })?;
    let mut obs = PathLength::default();
    let out = run(&model, &mut obs);
    let events = &out.state.log.events;
    let contact_lost = events
        .iter()
        .filter(|e| e.exit_cause == EpisodeEnd::Exit(ExitCause::ContactLost))
        .count();
    let success = out.termination.answers(Some(w.reachable));
    Ok(RunResult {
        world: wi,
        controller: ci,
        termination: out.termination,
        t_converged: out.state.t_converged,
        path_length: obs.length,
        peak_force: out.state.max_force,
        episodes: events.len(),
        contact_lost,
        contact_samples: obs.contact,
        spurious_samples: out.state.log.spurious_contact_samples,
        success,
        arm: out.state.controller.arm().map(arm::ArmPeaks::of),
        detail: out.detail,
    })
}

/// Every controller on every world, on the current rayon pool; results ordered by world,
/// then controller. `tick` is called after each run (for a progress bar).
pub fn run_all(worlds: &[World], tick: &(dyn Fn() + Sync)) -> Result<Vec<RunResult>, BenchError> {
    run_all_of(worlds, &CONTROLLERS, tick)
}

/// [`run_all`] for the controllers `controllers`.
pub(crate) fn run_all_of(
    worlds: &[World],
    controllers: &[ControllerDef],
    tick: &(dyn Fn() + Sync),
) -> Result<Vec<RunResult>, BenchError> {
    use rayon::prelude::*;
    let n = controllers.len();
    (0..worlds.len() * n)
        .into_par_iter()
        .map(|i| {
            let r = run_def(worlds, i / n, i % n, &controllers[i % n]);
            tick();
            r
        })
        .collect()
}

/// Runs `job` on a rayon pool of `threads` threads.
pub(crate) fn on_pool<T: Send>(
    threads: usize,
    job: impl FnOnce() -> Result<T, BenchError> + Send,
) -> Result<T, BenchError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| BenchError::Threads {
            threads,
            message: e.to_string(),
        })?;
    pool.install(job)
}

/// [`worlds`] then [`run_all`] on a rayon pool of `threads` threads: the worlds and every
/// run's result, identical whatever `threads`.
pub fn execute(
    count: u64,
    seed: u64,
    threads: usize,
    tick: &(dyn Fn() + Sync),
) -> Result<(Vec<World>, Vec<RunResult>), BenchError> {
    on_pool(threads, || {
        let ws = worlds(count, seed)?;
        let rs = run_all(&ws, tick)?;
        Ok((ws, rs))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    // Regression: bench-nav wrote each world out in full (`Spec::to_toml`), with the values
    // the built-in's `paper-robust` preset had filled in — `field.v_max = 0` among them — so
    // the `default` and `bug2` controllers, which replace only `[controller]`, ran without the
    // new default's free-motion speed limit (fig05's peak force 12.37 N instead of 9.5 N in
    // the first 1000-world table). A world's text now leaves every preset-governed key its
    // file leaves unset to the controller's preset.
    #[test]
    fn default_controller_gets_the_default_presets_field_keys() {
        let ws = worlds(2, 1).expect("benchmark worlds");
        let v_max_default = forcenav_sim::scenario::FieldSpec::default().v_max;
        assert!(v_max_default > 0.0, "the default speed limit is on");
        for w in &ws {
            for c in &CONTROLLERS {
                let s = scenario(w, c).expect("scenario");
                let want = if c.sets.iter().any(|s| s.contains("preset = \"default\"")) {
                    v_max_default
                } else {
                    0.0
                };
                assert_eq!(
                    s.resolved().field.v_max,
                    want,
                    "{} under {}",
                    w.name,
                    c.name
                );
            }
        }
    }
}
