//! Issue 13, item 1: contact kept at convex features. A flat wall (a 0.2 m face whose end is
//! rounded with 5 cm), a disk of radius 0.035 m and a capsule's 1 cm end cap, each hit at
//! about 0.05, 0.1, 0.2 and 0.4 m/s (field.scale sets the approach speed; `field.v_max = 0`
//! so that the free law is not speed-limited), with the new defaults: the adaptive slide
//! speed and the re-acquisition at the last contact point (paper-notes §2.11f).
//!
//! What is asserted, for every one of the 12 runs, over the episode after a transient of
//! 0.5 s from the hit (the impact and its rebound; the normal loop settles in ≈ 0.3 s,
//! scenario fig05's comment):
//! - the run converges and every exit has cause `guard` (no `contact_lost`);
//! - the disk and the wall: f > 0 on all but 2 samples (2 ms) and |f − f_d| ≤ 0.1 N;
//! - the end cap: the surface is lost where the flat side meets the cap (the sensed normal
//!   cannot announce a curvature before it is felt, and at v_d ≥ 1 cm/s K_F f_d = 0.005 m/s²
//!   cannot hold a 1 cm radius), for at most 25 ms in all, and re-acquired; |f − f_d| ≤ 1 N
//!   (the re-contact), and ≤ 0.15 N on 95 % of the samples (the re-contact bump lasts ≈ 0.1 s).
//!
//! Measured (this commit, `cargo test -p forcenav-sim --test integration convex_contact:: -- --nocapture`):
//! disk max |f − f_d| 0.044–0.065 N, wall 0.069–0.076 N, neither loses the surface; cap 3–14
//! ms lost, max |f − f_d| 0.11–0.76 N, 95th percentile 0.063–0.128 N.

use forcenav_sim::scenario::Spec;
use forcenav_sim::{run, Termination};

#[derive(Clone, Copy, Debug)]
enum Feature {
    Wall,
    Disk,
    Cap,
}

fn scenario(feature: Feature, scale: f64) -> String {
    let (obstacle, start, goal) = match feature {
        Feature::Wall => (
            r#"{ kind = "rounded_box", center = [0.05, 0.0], half_extents = [0.0, 0.1], radius = 0.05 }"#,
            "[-0.3, 0.0]",
            "[0.4, 0.2]",
        ),
        Feature::Disk => (
            r#"{ kind = "disk", center = [0.0, 0.0], radius = 0.035 }"#,
            "[-0.3, 0.012]",
            "[0.3, 0.0]",
        ),
        Feature::Cap => (
            r#"{ kind = "capsule", a = [0.0, -0.2], b = [0.0, 0.0], radius = 0.01 }"#,
            "[-0.3, -0.12]",
            "[0.3, 0.06]",
        ),
    };
    format!(
        r#"
name = "convex-{feature:?}"
start = {start}
goal = {goal}
[world]
stiffness = 1e4
workspace = {{ radius = 1.0 }}
obstacles = [{obstacle}]
[field]
kind = "quadratic"
scale = {scale}
v_max = 0.0
[sim]
horizon = 100.0
"#
    )
}

struct Measured {
    v_hit: f64,
    lost_samples: usize,
    max_err: f64,
    p95_err: f64,
}

fn measure(feature: Feature, impact: f64) -> Measured {
    // Approach speed ≈ 0.068 m/s per unit of scale from 0.3 m away (measured), the wall's
    // start is farther: 0.085.
    let per_scale = match feature {
        Feature::Wall => 0.085,
        _ => 0.068,
    };
    let src = scenario(feature, impact / per_scale);
    let model = Spec::from_toml(&src).unwrap().compile().unwrap();
    assert_eq!(model.spec.controller.preset, Default::default());
    let mut rows = Vec::new();
    let out = run(&model, &mut rows);
    let tag = format!("{feature:?} at {impact} m/s");
    assert_eq!(
        out.termination,
        Termination::Converged,
        "{tag}: {}",
        out.detail
    );
    let ev = &out.state.log.events;
    assert!(!ev.is_empty(), "{tag}: no contact");
    assert!(
        ev.iter().all(|e| e.exit_cause.is_guard()),
        "{tag}: {:?}",
        ev.iter().map(|e| e.exit_cause).collect::<Vec<_>>()
    );
    let f_d = model.supervisor.f_d;
    let mut lost = 0;
    let mut errs = Vec::new();
    for e in ev {
        let t_exit = e.t_exit.unwrap();
        for r in rows.iter().filter(|r| {
            r.t >= e.t_hit + 0.5 && r.t < t_exit && r.mode == forcenav_control::Mode::Contact
        }) {
            let f = r.f.norm();
            if f > 0.0 {
                errs.push((f - f_d).abs());
            } else {
                lost += 1;
            }
        }
    }
    assert!(
        errs.len() > 500,
        "{tag}: only {} samples after the transient",
        errs.len()
    );
    errs.sort_by(f64::total_cmp);
    Measured {
        v_hit: ev[0].speed_hit,
        lost_samples: lost,
        max_err: *errs.last().unwrap(),
        p95_err: errs[errs.len() * 95 / 100],
    }
}

const IMPACTS: [f64; 4] = [0.05, 0.1, 0.2, 0.4];

fn check(feature: Feature) {
    for impact in IMPACTS {
        let m = measure(feature, impact);
        let tag = format!(
            "{feature:?} at {impact} m/s (hit at {:.3} m/s): {} samples lost, max |f − f_d| {:.4} N, p95 {:.4} N",
            m.v_hit, m.lost_samples, m.max_err, m.p95_err
        );
        eprintln!("{tag}");
        // The approach speed is the one named (±30 %).
        assert!((m.v_hit / impact - 1.0).abs() < 0.3, "{tag}");
        match feature {
            Feature::Wall | Feature::Disk => {
                assert!(m.lost_samples <= 2, "{tag}");
                assert!(m.max_err <= 0.1, "{tag}");
            }
            Feature::Cap => {
                assert!(m.lost_samples <= 25, "{tag}");
                assert!(m.max_err <= 1.0, "{tag}");
                assert!(m.p95_err <= 0.15, "{tag}");
            }
        }
    }
}

#[test]
fn contact_is_kept_along_a_flat_wall_and_round_its_end() {
    check(Feature::Wall);
}

#[test]
fn contact_is_kept_round_a_disk_of_radius_35_mm() {
    check(Feature::Disk);
}

#[test]
fn contact_is_kept_round_a_capsule_end_cap_of_radius_1_cm() {
    check(Feature::Cap);
}

#[test]
fn the_paper_robust_preset_loses_the_capsule_end_cap() {
    // What went wrong (issue 13): v_d = ½ × the impact speed, constant, flies off the 1 cm
    // cap, and the episode ends `contact_lost` after lost_timeout. This pins the regression
    // the new defaults fix.
    let src = scenario(Feature::Cap, 0.2 / 0.068)
        .replace("[sim]", "[controller]\npreset = \"paper-robust\"\n[sim]");
    let model = Spec::from_toml(&src).unwrap().compile().unwrap();
    let out = run(&model, &mut ());
    let causes: Vec<_> = out.state.log.events.iter().map(|e| e.exit_cause).collect();
    assert!(
        causes.iter().any(|c| c.as_str() == "contact_lost"),
        "{causes:?}"
    );
}
