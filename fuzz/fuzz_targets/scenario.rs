//! Fuzz target: arbitrary bytes as a scenario file → parse → `show` → validate (compile) →
//! 10 control steps (`fuzz/harness.rs`, shared with `tests/integration/properties.rs`).
//!
//! Nothing may panic, and every error must be a `ScenarioError` with a non-empty message.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../harness.rs"]
mod harness;

fuzz_target!(|data: &[u8]| {
    let _ = harness::check_bytes(data);
});
