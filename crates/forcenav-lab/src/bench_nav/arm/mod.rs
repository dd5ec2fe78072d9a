//! `forcenav bench-nav --robot arm`: the paper's 3-link arm under five configurations — the
//! `paper-robust` preset (tip sensing, the log null space, no limits) and the new defaults
//! with tip or tip + joint-torque sensing, each with and without the actuator limits — on the
//! canonical arm worlds and on N seeded random worlds of the generator's `arm` mix.
//!
//! - [`ARM_CONFIGS`]: each configuration as its full `--set` list over the world's scenario;
//! - [`worlds`]: the canonical arm worlds ([`ARM_CANONICAL`]) and the random ones
//!   ([`crate::worldgen::generate`] on [`base`] with [`Mix::Arm`], world k of seed S drawn
//!   from [`crate::worldgen::world_seed`]`(S, k)`), each with whether its goal is reachable
//!   (the generator's flood fill in joint space);
//! - [`execute`]: every (world, configuration) run on a rayon pool, results in index order;
//! - [`table`](mod@table): the mobile table's columns, the count of each end, and the safety
//!   record's peaks (summary.json's `safety`) with the runs that broke a limit without ending
//!   `unsafe`.
//!
//! Every benchmark world keeps its scenario's horizon and gets the stall test at its default
//! (`sim.stall_time`, which the `paper-robust` preset turns off), as the mobile bench does, so
//! that every configuration meets the same termination tests. Keys a preset governs are left
//! out of each world's text, so that a configuration's `controller.preset` decides them.
//!
//! What it is not: the mobile bench ([`super`], whose table and files it shares), a sweep
//! (no journal, resume or shards), or a figure.

pub mod table;

use super::{on_pool, run_all_of, scenario, BenchError, ControllerDef, RunResult, World};
use crate::worldgen::{generate, world_seed, Mix};
use forcenav_sim::run::ArmSim;
use forcenav_sim::scenario::overrides::{parse_value, set_path};
use forcenav_sim::scenario::{builtin, Spec};

pub use table::{summarise, write, ArmTableRow};

/// The canonical arm worlds: fig12's disk and Π, and fig17's three model errors (the same
/// world with the controller's model 10, 20 and 50 % off).
pub const ARM_CANONICAL: [&str; 4] = [
    "fig12-arm-disk-pi",
    "fig17-arm-error-10",
    "fig17-arm-error-20",
    "fig17-arm-error-50",
];

/// The built-in scenario whose arm, start pose, gains, sensor and sim settings the random arm
/// worlds keep.
pub const ARM_BASE: &str = "fig12-arm-disk-pi";

/// The five configurations. `paper-robust` is the preset the built-in files select (today's
/// arm options: tip sensing, `null_space = "log"`, no limits); the four others select the
/// `default` preset (every new default: the bounded null space, the stall and `unsafe` ends,
/// the speed-limited field, …) with the world's gains, and set the sensing and the limits
/// explicitly.
pub const ARM_CONFIGS: [ControllerDef; 5] = [
    ControllerDef {
        name: "paper-robust",
        sets: &["controller.preset=paper-robust"],
        copies_world: false,
    },
    ControllerDef {
        name: "tip",
        sets: &[
            "controller.preset=default",
            "robot.arm.sensing=\"tip\"",
            "robot.arm.limits=true",
        ],
        copies_world: false,
    },
    ControllerDef {
        name: "tip+torque",
        sets: &[
            "controller.preset=default",
            "robot.arm.sensing=\"tip+torque\"",
            "robot.arm.limits=true",
        ],
        copies_world: false,
    },
    ControllerDef {
        name: "tip-no-limits",
        sets: &[
            "controller.preset=default",
            "robot.arm.sensing=\"tip\"",
            "robot.arm.limits=false",
        ],
        copies_world: false,
    },
    ControllerDef {
        name: "tip+torque-no-limits",
        sets: &[
            "controller.preset=default",
            "robot.arm.sensing=\"tip+torque\"",
            "robot.arm.limits=false",
        ],
        copies_world: false,
    },
];

/// What the safety record of one arm run saw (summary.json's `safety`), each peak over the
/// joints where it is per joint.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmPeaks {
    /// Whether the limits were enforced (`robot.arm.limits`).
    pub enforced: bool,
    /// Largest |θ̇_j| over the joints, at the control samples (rad/s).
    pub joint_rate: f64,
    /// Largest commanded |τ_j| over the joints, before saturation (N·m).
    pub torque: f64,
    /// Largest true tip contact force over plant substeps (N).
    pub tip_force: f64,
    /// Deepest penetration of a link contact the tip sensor cannot see (m).
    pub link_penetration: f64,
    /// The limits broken (`joint_rate`, `tip_force`, `link_penetration`), in the order they
    /// were first broken; with the limits enforced the first one ends the run `unsafe`.
    pub broken: Vec<&'static str>,
}

impl ArmPeaks {
    /// The peaks of a finished arm run.
    pub fn of(a: &ArmSim) -> ArmPeaks {
        let n = a.plant.n();
        let max = |v: &[f64]| v[..n].iter().copied().fold(0.0, f64::max);
        ArmPeaks {
            enforced: a.limits.enforced,
            joint_rate: max(&a.safety.peak_rate),
            torque: max(&a.safety.peak_torque),
            tip_force: a.safety.peak_tip_force,
            link_penetration: a.safety.max_link_penetration,
            broken: a.safety.broken.clone(),
        }
    }
}

/// The keys a built-in file writes, as a table (what [`Spec::to_toml_leaving_presets`] keeps),
/// with the benchmark's `sim.stall_time`.
fn written(name: &str) -> toml::Table {
    let mut t: toml::Table = toml::from_str(builtin(name).expect("arm worlds are built in"))
        .expect("built-in scenarios are TOML");
    let sim = t
        .entry("sim")
        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    if let toml::Value::Table(sim) = sim {
        sim.insert(
            "stall_time".into(),
            toml::Value::Float(forcenav_sim::scenario::SimSpec::default().stall_time),
        );
    }
    t
}

/// `name`'s built-in scenario with the benchmark's stall test (`sim.stall_time` at its
/// default).
fn bench_spec(name: &str) -> Spec {
    let mut s = Spec::from_toml(builtin(name).expect("arm worlds are built in"))
        .expect("built-in scenarios parse");
    s.sim.stall_time = forcenav_sim::scenario::SimSpec::default().stall_time;
    s
}

/// The base of the random arm worlds: [`ARM_BASE`] with the stall test on.
pub fn base() -> Spec {
    bench_spec(ARM_BASE)
}

/// Whether the arm of `spec` can bring its tip within 5 mm of the goal from its start pose:
/// the generator's two flood fills over the 1° joint grid
/// ([`crate::worldgen::arm::joint_reach`]); where they disagree (a passage the grid cannot
/// settle, which the generator redraws) the under-approximation's answer, a proof of
/// reachability when true.
fn reachable(spec: &Spec) -> bool {
    let model = spec.compile().expect("benchmark worlds compile");
    let r = crate::worldgen::arm::joint_reach(&model);
    r.decided().unwrap_or(r.under)
}

/// The text of a benchmark world whose scenario is `spec`: the keys its built-in file writes
/// (`written`, the benchmark's `sim.stall_time` included) with `spec`'s name, description,
/// start, goal and obstacles — what the generator replaces — so that every other key is left
/// to its default or the configuration's preset. Checked to parse back to `spec`; otherwise
/// (a generator that replaced more) `spec` written out without the preset-governed keys
/// `written` leaves unset.
fn world_text(spec: &Spec, written: &toml::Table) -> String {
    let full = toml::Table::try_from(spec.resolved()).expect("a spec always serialises");
    let mut t = written.clone();
    for key in ["name", "description", "start", "goal"] {
        if let Some(v) = full.get(key) {
            t.insert(key.into(), v.clone());
        }
    }
    let obstacles = full
        .get("world")
        .and_then(|w| w.as_table())
        .and_then(|w| w.get("obstacles"));
    if let (Some(o), Some(toml::Value::Table(w))) = (obstacles, t.get_mut("world")) {
        w.insert("obstacles".into(), o.clone());
    }
    // The generator's horizon (generated arm worlds run 300 s, fig12 100 s).
    let horizon = full
        .get("sim")
        .and_then(|w| w.as_table())
        .and_then(|w| w.get("horizon"));
    if let (Some(h), Some(toml::Value::Table(sim))) = (horizon, t.get_mut("sim")) {
        sim.insert("horizon".into(), h.clone());
    }
    let text = toml::to_string(&t).expect("a table always serialises");
    match Spec::from_toml(&text) {
        Ok(back) if back == *spec => text,
        _ => spec.to_toml_leaving_presets(written),
    }
}

/// A failing run's scenario file: the world's text with the configuration's `--set` values
/// written into it and `description` — what the benchmark ran, keys left to their defaults as
/// in the world's text; checked to parse to the run's scenario, otherwise the scenario
/// resolved (every key written).
pub(crate) fn failure_text(
    w: &World,
    c: &ControllerDef,
    description: String,
) -> Result<String, BenchError> {
    let mut want = scenario(w, c)?;
    want.description = description.clone();
    let mut t: toml::Table = toml::from_str(&w.text).expect("world texts are TOML");
    for set in c.sets {
        let (key, value) = set.split_once('=').expect("configurations are key=value");
        if set_path(&mut t, key.trim(), parse_value(value)).is_err() {
            return Ok(want.to_toml());
        }
    }
    t.insert("description".into(), toml::Value::String(description));
    let text = toml::to_string(&t).expect("a table always serialises");
    Ok(match Spec::from_toml(&text) {
        Ok(back) if back == want => text,
        _ => want.to_toml(),
    })
}

fn world(name: String, family: String, canonical: bool, spec: &Spec, reachable: bool) -> World {
    let from = if canonical { name.as_str() } else { ARM_BASE };
    World {
        text: world_text(spec, &written(from)),
        name,
        family,
        canonical,
        reachable,
        shortest: None,
    }
}

/// The canonical arm worlds, then `count` random worlds of the `arm` mix of seed `seed`, in
/// that order (generated in parallel on the current rayon pool).
pub fn worlds(count: u64, seed: u64) -> Result<Vec<World>, BenchError> {
    use rayon::prelude::*;
    let mut out: Vec<World> = ARM_CANONICAL
        .par_iter()
        .map(|name| {
            let s = bench_spec(name);
            let r = reachable(&s);
            world(name.to_string(), "canonical".into(), true, &s, r)
        })
        .collect();
    let b = base();
    let random: Result<Vec<World>, BenchError> = (0..count)
        .into_par_iter()
        .map(|k| {
            let g = generate(&b, world_seed(seed, k), Mix::Arm)
                .map_err(|source| BenchError::World { index: k, source })?;
            Ok(world(
                g.spec.name.clone(),
                g.family.to_string(),
                false,
                &g.spec,
                g.reachable,
            ))
        })
        .collect();
    out.extend(random?);
    Ok(out)
}

/// [`worlds`] then every configuration of [`ARM_CONFIGS`] on every world, on a rayon pool of
/// `threads` threads: the worlds and every run's result (ordered by world, then
/// configuration), identical whatever `threads`. `tick` is called after each run.
pub fn execute(
    count: u64,
    seed: u64,
    threads: usize,
    tick: &(dyn Fn() + Sync),
) -> Result<(Vec<World>, Vec<RunResult>), BenchError> {
    on_pool(threads, || {
        let ws = worlds(count, seed)?;
        let rs = run_all_of(&ws, &ARM_CONFIGS, tick)?;
        Ok((ws, rs))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The texts the benchmark writes are the compact ones (the built-in file's keys, not
    /// every resolved key: a failure file is about half the size) and mean exactly the
    /// scenario that ran: a world's text parses back to its spec, and a failure file to the
    /// run's scenario, under every configuration.
    #[test]
    fn world_and_failure_texts_are_compact_and_parse_to_what_ran() {
        let mut specs = vec![(ARM_CANONICAL[0].to_string(), bench_spec(ARM_CANONICAL[0]))];
        specs.push((ARM_CANONICAL[3].to_string(), bench_spec(ARM_CANONICAL[3])));
        let b = base();
        for k in 0..2 {
            let g = generate(&b, world_seed(1, k), Mix::Arm).expect("arm worlds generate");
            specs.push((g.spec.name.clone(), g.spec));
        }
        for (i, (name, spec)) in specs.iter().enumerate() {
            let w = world(name.clone(), "x".into(), i < 2, spec, true);
            // Compact: keys the built-in file leaves to their defaults stay unwritten.
            assert!(!w.text.contains("observer_gain"), "{name}: {}", w.text);
            assert!(!w.text.contains("null_space"), "{name}");
            assert_eq!(Spec::from_toml(&w.text).unwrap(), *spec, "{name}");
            for c in &ARM_CONFIGS {
                let text = failure_text(&w, c, "d".into()).unwrap();
                assert!(!text.contains("observer_gain"), "{name}, {}", c.name);
                let mut want = scenario(&w, c).unwrap();
                want.description = "d".into();
                assert_eq!(Spec::from_toml(&text).unwrap(), want, "{name}, {}", c.name);
            }
        }
    }
}
