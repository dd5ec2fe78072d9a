//! forcenav-sim — the world, the scenario compiler, the run loop and the run record.
//!
//! Everything the controller must not see lives here: the true obstacle geometry, compliant
//! unilateral contact, the force sensor and the plants ([`world`]); scenario files compiled
//! into an immutable model ([`scenario`]); the sampled-data run loop as named stages
//! ([`run`](mod@run)); the one schema of what a run writes ([`record`]) and the writers ([`output`]);
//! analyses of finished runs and of a scenario's gains ([`analysis`]). The controller itself
//! comes from `forcenav-control`; the experiments run on this simulator (sweeps, random-world
//! generators, bench-nav) live in `forcenav-lab`, which this crate does not know of.
//!
//! ```text
//! world/      shapes (one point-query trait), contact, sensor, point_plant, arm_plant
//! scenario/   spec (serde), compile/ (→ Model, one stage per element: sim, robot, world,
//!             field, sensor, controller; the model holds the compiled controller), arm,
//!             overrides (--set), source (a scenario's origin and an error's location, the
//!             CLI's and Python's one loader), config_keys, diagnostics, builtin
//! run/        state, step (sense → control → observe → terminate → integrate),
//!             observe (Observer, RunLog), termination, learning
//! record.rs   Row, EventRow, SwitchRecord, Summary, StabilityReport, Termination, EpisodeEnd
//! output.rs   trajectory.csv / events.csv / *.json writers, atomic run directories
//! analysis/   monitor (multiple-Lyapunov, Theorem 4), check (gains: (23), spectra, bounds),
//!             run_analysed (run → monitor → summary, as every front end runs it)
//! export/     a scenario for other simulators: mjcf (the world and point robot as MuJoCo
//!             MJCF XML, `forcenav export mjcf`)
//! ```
//!
//! Dependencies run one way: `world` ← `scenario` ← `run` ← `analysis` ← `output`, and
//! `record` uses only `scenario::spec`; `export` uses only `scenario` (the compiled model).
#![warn(missing_docs)]

pub mod analysis;
pub mod export;
pub mod output;
pub mod record;
pub mod run;
pub mod scenario;
pub mod space;
pub mod world;

pub use record::Termination;
pub use run::{run, step, Outcome, State};
pub use scenario::{Model, Spec};
