//! Issue: the other built-in mobile scenarios (fig11-normal-hit, trap-pi) and the CLI list.
use crate::common;

use common::*;
use forcenav_sim::Termination;

#[test]
fn fig11_normal_hit_uses_the_tie_break_and_converges() {
    let m = model("fig11-normal-hit", &[]);
    let (out, _) = run_rows(&m);
    assert_eq!(out.termination, Termination::Converged, "{}", out.detail);
    assert!(!out.state.log.events.is_empty());
    let ev = &out.state.log.events[0];
    assert!(
        ev.tie_break,
        "first episode's slide sign did not come from the tie-break"
    );
    assert_eq!(ev.slide_sign, 1.0);
    assert_eq!(ev.exit_cause.as_str(), "guard");
}

#[test]
fn trap_pi_converges() {
    let m = model("trap-pi", &[]);
    let (out, _) = run_rows(&m);
    assert_eq!(out.termination, Termination::Converged, "{}", out.detail);
    assert!((out.state.x - m.goal).norm() < 1e-3);
    assert!(out.state.log.events.iter().all(|e| e.exit_cause.is_guard()));
}

#[test]
fn every_builtin_parses_and_compiles() {
    for (name, src) in forcenav_sim::scenario::BUILTIN {
        let spec = forcenav_sim::Spec::from_toml(src).unwrap();
        assert_eq!(&spec.name, name);
        let m = spec.compile().unwrap();
        let warnings = forcenav_sim::scenario::gain_warnings(&m.supervisor);
        // stiffness-1e3 keeps fig05's gains on purpose: K_F > K_I + K_D/K fails there.
        if *name == "stiffness-1e3" {
            assert_eq!(warnings.len(), 1, "{warnings:?}");
        } else {
            assert!(
                warnings.is_empty(),
                "{name}: gains break (23): {warnings:?}"
            );
        }
        // `show` output reads back to the same resolved spec.
        let again = forcenav_sim::Spec::from_toml(&spec.to_toml()).unwrap();
        assert_eq!(again.resolved(), spec.resolved());
    }
}

#[test]
fn choice_fields_parse_as_enums_and_suggest_on_a_typo() {
    use forcenav_sim::scenario::{apply_overrides, builtin, SpeedTestChoice};
    let src = builtin("fig05-disk-pi").unwrap();
    let s = apply_overrides(src, &["controller.speed_test=strict".into()]).unwrap();
    assert_eq!(s.controller.speed_test, SpeedTestChoice::Strict);
    // Written back as the same word.
    assert!(s.to_toml().contains("speed_test = \"strict\""));
    for (set, bad, good) in [
        ("controller.speed_test=simplifed", "simplifed", "simplified"),
        (
            "controller.re_arm=after_relase",
            "after_relase",
            "after_release",
        ),
        ("field.kind=quadratik", "quadratik", "quadratic"),
        ("robot.kind=point-mass", "point-mass", "point_mass"),
    ] {
        let msg = apply_overrides(src, &[set.into()]).unwrap_err().to_string();
        assert!(
            msg.contains(&format!("unknown variant `{bad}`"))
                && msg.contains(&format!("did you mean `{good}`?")),
            "{set}: {msg}"
        );
    }
}

#[test]
fn every_builtin_is_stable_as_sampled() {
    // The sampled-data conditions (free, sliding and normal loops at the control period) hold
    // for every built-in, so `forcenav run` warns of none of them.
    for (name, src) in forcenav_sim::scenario::BUILTIN {
        let m = forcenav_sim::Spec::from_toml(src)
            .unwrap()
            .compile()
            .unwrap();
        let w = forcenav_sim::analysis::check::sampled_data_warnings(&m);
        assert!(w.is_empty(), "{name}: {w:?}");
    }
}
