//! forcenav-lab — the experiments run on forcenav's simulator: sweeps, seeded random worlds
//! and the navigation benchmark.
//!
//! What is here drives [`forcenav_sim`] from the outside: it compiles scenarios, runs them
//! (in parallel, with rayon) and tabulates what they wrote. Nothing here is seen by a run
//! itself, and nothing in `forcenav-sim` depends on this crate. The controller comes from
//! `forcenav-control`.
//!
//! ```text
//! sweep/      sweep files, the run index set, runs.csv journal, summary.json, shards, merge
//! worldgen/   random worlds: mix (families), families, draw (exact draws), reach (flood
//!             fill), emit (the scenario file); arm/: the arm mix and its joint-grid reach
//! bench_nav/  forcenav bench-nav: every controller on canonical and random worlds, the table
//! ```
//!
//! Dependencies run one way: `worldgen` uses only the simulator; `sweep` uses `worldgen` for
//! its random worlds; `bench_nav` uses both.
#![warn(missing_docs)]

pub mod bench_nav;
pub mod sweep;
pub mod worldgen;
