//! The scenario-file fuzz harness, shared by the libFuzzer target
//! (`fuzz/fuzz_targets/scenario.rs`) and the proptest smoke and corpus replay
//! (`tests/integration/properties.rs`).
//!
//! One input is a scenario file's text. It goes the way the CLI takes it: parse
//! (`Spec::from_toml`), the error's span and field lookup (`key_at`, `field_span`, as
//! `forcenav validate` prints them), `forcenav show` (`Spec::to_toml`, which must read back and
//! validate the same way), validate (`compile`, `gain_warnings`), then 10 control steps.
//! Nothing may panic, and every error must be a `ScenarioError` with a non-empty message.
#![allow(dead_code)]

use forcenav_sim::scenario::{field_span, gain_warnings, key_at, ScenarioError};
use forcenav_sim::{step, Spec, State, Termination};

/// Models with more plant substeps per control step than this are validated but not
/// stepped: `compile` accepts up to 1e5 substeps per control period and 1e10 plant steps
/// per run (`sim.max_plant_steps`), so one control step may legitimately take tens of
/// milliseconds (see fuzz/README.md).
pub const MAX_SUBSTEPS: u32 = 1000;

/// Known bugs (fuzz/README.md, "Findings"): an arm whose `control_point_spacing` or
/// `contact_sample_spacing` is tiny but positive validates, then `State::new` tries to
/// allocate ~length/spacing control points (abort: out of memory) or the contact march
/// never advances (hang). [`check`] skips such inputs so that fuzzing goes on;
/// [`check_known_bugs`] does not (the regression check for a fix).
pub const KNOWN_BUG_MIN_SPACING: f64 = 1e-4;

/// The known bug an input that validated would hit, if any (see [`KNOWN_BUG_MIN_SPACING`]).
/// Also: a subnormal `sim.control_rate` validates but makes the period 1/rate infinite, and
/// `ArmRobot::new` asserts a finite period (panic).
pub fn known_bug(model: &forcenav_sim::Model) -> Option<&'static str> {
    let a = model.spec.robot.arm.as_ref()?;
    if a.control_point_spacing < KNOWN_BUG_MIN_SPACING
        || a.contact_sample_spacing < KNOWN_BUG_MIN_SPACING
    {
        return Some("known bug: tiny arm spacing");
    }
    if !model.period.is_finite() {
        return Some("known bug: arm with an infinite control period");
    }
    None
}

/// Control steps taken on a valid model.
pub const STEPS: usize = 10;

/// What happened to one input.
#[derive(Clone, Debug, PartialEq)]
pub enum Verdict {
    /// Not UTF-8 (the CLI's `read_to_string` refuses it).
    NotUtf8,
    /// A parse error (syntax, type, unknown or missing key).
    Parse(String),
    /// A validation error.
    Invalid(String),
    /// Valid, but not stepped (a URDF path, or too many substeps).
    Skipped(&'static str),
    /// Valid and stepped: steps taken, termination if it ended.
    Ran(usize, Option<Termination>),
}

/// Checks what the CLI does with an error: a non-empty message, a span inside the source at
/// character boundaries, and a field lookup that does not panic.
fn check_error(src: &str, e: &ScenarioError) {
    let msg = e.to_string();
    assert!(!msg.trim().is_empty(), "empty error message: {e:?}");
    match e {
        ScenarioError::Parse { message, span } => {
            assert!(!message.trim().is_empty(), "empty parse message: {e:?}");
            if let Some(s) = span {
                assert!(
                    s.start <= s.end && s.end <= src.len(),
                    "span {s:?} outside the source of {} bytes",
                    src.len()
                );
                assert!(
                    src.is_char_boundary(s.start) && src.is_char_boundary(s.end),
                    "span {s:?} splits a character"
                );
                let _ = key_at(src, s.start);
            }
        }
        ScenarioError::Invalid { field, message } => {
            assert!(!field.is_empty(), "invalid without a field: {e:?}");
            assert!(!message.trim().is_empty(), "empty message: {e:?}");
            let _ = field_span(src, field);
        }
        ScenarioError::Override { .. } | ScenarioError::Unknown { .. } => {
            panic!("a file's text cannot give {e:?}")
        }
    }
}

/// Runs one input through parse → show → validate → 10 steps.
pub fn check_bytes(data: &[u8]) -> Verdict {
    match std::str::from_utf8(data) {
        Ok(s) => check(s),
        Err(_) => Verdict::NotUtf8,
    }
}

/// Runs one scenario text through parse → show → validate → 10 steps, skipping the known
/// bugs.
pub fn check(src: &str) -> Verdict {
    check_inner(src, true)
}

/// As [`check`], known bugs included.
pub fn check_known_bugs(src: &str) -> Verdict {
    check_inner(src, false)
}

fn check_inner(src: &str, skip_known: bool) -> Verdict {
    let spec = match Spec::from_toml(src) {
        Ok(s) => s,
        Err(e) => {
            check_error(src, &e);
            return Verdict::Parse(e.to_string());
        }
    };
    if spec.robot.arm.as_ref().is_some_and(|a| a.urdf.is_some()) {
        // Would read a file named by the input.
        return Verdict::Skipped("urdf");
    }
    let compiled = spec.compile();
    // `forcenav show` prints the resolved spec: it must read back, and validate alike.
    let shown = spec.to_toml();
    let reread = Spec::from_toml(&shown)
        .unwrap_or_else(|e| panic!("`show` output does not parse: {e}\n--- show:\n{shown}"));
    let recompiled = reread.compile();
    assert_eq!(
        compiled.is_ok(),
        recompiled.is_ok(),
        "the spec and its `show` output validate differently: {:?} vs {:?}\n--- show:\n{shown}",
        compiled.as_ref().err(),
        recompiled.as_ref().err()
    );
    let model = match compiled {
        Ok(m) => m,
        Err(e) => {
            check_error(src, &e);
            return Verdict::Invalid(e.to_string());
        }
    };
    let _ = gain_warnings(&model.supervisor);
    if skip_known {
        if let Some(bug) = known_bug(&model) {
            return Verdict::Skipped(bug);
        }
    }
    if model.substeps > MAX_SUBSTEPS {
        return Verdict::Skipped("substeps");
    }
    let mut state = State::new(&model);
    for k in 0..STEPS {
        if let Some(t) = step(&model, &mut state, &mut ()) {
            return Verdict::Ran(k + 1, Some(t));
        }
    }
    Verdict::Ran(STEPS, None)
}
