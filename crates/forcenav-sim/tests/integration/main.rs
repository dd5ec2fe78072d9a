//! The integration tests of forcenav-sim, one module per former test file,
//! in one test binary: it links the dependencies once, where the 21 files linked them 21
//! times (link time, and disk on a CI machine).
//!
//! `step_allocations` stays a test binary of its own: it installs a counting global allocator,
//! which would count the other tests' allocations too.
//!
//! One module: `cargo test -p forcenav-sim --test integration -- MODULE::`.

mod arm;
mod arm_detour;
mod arm_observer;
mod arm_safety;
mod baselines;
mod common;
mod convex_contact;
mod cycles;
mod impact_prediction;
mod known_map;
mod mobile_fig05;
mod plant;
mod presets_episodes;
mod properties;
mod record_roundtrip;
mod scenario_errors;
mod scenarios_builtin;
mod section61;
mod space;
mod undesigned_regressions;
