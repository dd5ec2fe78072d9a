//! The integration tests of forcenav-report (figures, gain maps, the animation page), one module per former test file,
//! in one test binary: it links the dependencies once, where the 4 files linked them 4
//! times (link time, and disk on a CI machine).
//!
//! One module: `cargo test -p forcenav-report --test integration -- MODULE::`.

mod animate_browser;
mod arm_field_figures;
mod figures;
mod gain_map;
mod space;
