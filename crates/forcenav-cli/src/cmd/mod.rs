//! The commands, one module each (a group for the small ones): what `forcenav <command>`
//! does once its arguments are parsed, and the exit code it ends with.
//!
//! | module | commands |
//! |---|---|
//! | `scenarios` | `list`, `validate`, `show` |
//! | `schema` | `schema` (the JSON Schema and the scenario reference) |
//! | `run` | `run` (and the divergence hint) |
//! | `check` | `check` |
//! | `field` | `field` |
//! | `dynamics` | `dynamics` |
//! | `view` | `plot`, `animate` |
//! | `paper` | `paper` |
//! | `world` | `world random` (a seeded random world as a scenario file) |
//! | `sweep` | `sweep`, `sweep-merge` |
//! | `bench_nav` | `bench-nav` (every controller on canonical and random worlds) |
//! | `export` | `export mjcf` (a scenario's world and point robot as MuJoCo MJCF) |
//!
//! What it is not: the command line itself (`main.rs` declares it with clap), and none of
//! the work — running (`forcenav_sim`), figures and the report (`forcenav_report`).

pub(crate) mod bench_nav;
pub(crate) mod check;
pub(crate) mod dynamics;
pub(crate) mod export;
pub(crate) mod field;
pub(crate) mod paper;
pub(crate) mod run;
pub(crate) mod scenarios;
pub(crate) mod schema;
pub(crate) mod sweep;
pub(crate) mod view;
pub(crate) mod world;
