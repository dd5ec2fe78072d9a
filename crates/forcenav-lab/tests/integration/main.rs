//! The integration tests of forcenav-lab in one test binary (the dependencies link once).
//!
//! One module: `cargo test -p forcenav-lab --test integration -- MODULE::`.

mod common;
mod sweep;
mod worldgen;
mod worldgen_arm;
