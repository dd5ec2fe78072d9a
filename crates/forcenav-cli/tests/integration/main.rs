//! The command-line tests of forcenav (each runs the built `forcenav` binary), one module per former test file,
//! in one test binary: it links the dependencies once, where the 8 files linked them 8
//! times (link time, and disk on a CI machine).
//!
//! One module: `cargo test -p forcenav-cli --test integration -- MODULE::`.

mod bench_nav_cli;
mod cli;
mod common;
mod export_cli;
mod output_hashes;
mod reliability_cli;
mod schema;
mod sweep_cli;
mod world_cli;
