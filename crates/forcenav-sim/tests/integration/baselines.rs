//! Issue 13, item 4: the baselines behind the same controller interface, sensor and physics.
//! Bug2 slides with the contact law and leaves only on the m-line; it converges on trap-pi
//! and ends `unreachable` (full circuit) on an enclosed goal. The potential field over the
//! true map (field.known copied from the world, capsules and groups included) comes to rest
//! in trap-pi's local minimum without touching; it converges in free space. Bad
//! `controller.kind` combinations are refused naming the key.
use forcenav_control::supervisor::Mode;
use forcenav_sim::record::{EpisodeEnd, Row, Termination};
use forcenav_sim::run::run;
use forcenav_sim::scenario::{apply_overrides, builtin, KnownSpec, ScenarioError, Spec};

fn spec(name: &str, sets: &[&str]) -> Spec {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    apply_overrides(builtin(name).unwrap(), &sets).unwrap()
}

fn oracle(mut s: Spec) -> Spec {
    s.field.known = s
        .world
        .obstacles
        .iter()
        .map(KnownSpec::from_obstacle)
        .collect();
    s
}

const BUG2: &[&str] = &[
    "controller={ preset = \"default\", kind = \"bug2\", cycles = \"none\" }",
    "sim.horizon=300",
];

#[test]
fn bug2_converges_on_trap_pi_leaving_every_contact_on_the_m_line() {
    let s = spec("trap-pi", BUG2);
    let m = s.compile().unwrap();
    let mut rows: Vec<Row> = Vec::new();
    let out = run(&m, &mut rows);
    assert_eq!(out.termination, Termination::Converged, "{}", out.detail);
    // Every guard exit is on the m-line (within bug2_band = 2 mm, plus the sample's travel)
    // and strictly closer to the goal than its hit point.
    let (a, b) = (m.start, m.goal);
    let u = (b - a).normalize();
    let off = |x: forcenav_control::math::Vec2| (u.x * (x.y - a.y) - u.y * (x.x - a.x)).abs();
    let events = &out.state.log.events;
    assert!(!events.is_empty());
    for e in events {
        if let (EpisodeEnd::Exit(_), Some(xe)) = (e.exit_cause, e.x_exit) {
            assert!(
                off(xe) <= 2e-3 + 1e-4,
                "exit {xe:?} is {} m off the m-line",
                off(xe)
            );
            assert!((xe - b).norm() < (e.x_hit - b).norm(), "{e:?}");
        }
    }
    // The slide is force-regulated: some contact sample has the force near f_d.
    let f_d = m.supervisor.f_d;
    assert!(rows
        .iter()
        .any(|r| r.mode == Mode::Contact && (r.f.norm() - f_d).abs() < 0.2 * f_d));
}

#[test]
fn bug2_ends_unreachable_after_a_full_circuit_round_an_enclosed_goal() {
    // A ring of capsules round fig05's goal.
    let mut s = spec("fig05-disk-pi", BUG2);
    let g = s.goal.clone();
    s.world.obstacles = vec![forcenav_sim::scenario::ObstacleSpec::Group {
        blend: 0.01,
        members: (0..8)
            .map(|k| {
                let t0 = k as f64 * std::f64::consts::TAU / 8.0;
                let t1 = t0 + std::f64::consts::TAU / 8.0;
                forcenav_sim::scenario::ObstacleSpec::Capsule {
                    a: vec![g[0] + 0.1 * t0.cos(), g[1] + 0.1 * t0.sin()],
                    b: vec![g[0] + 0.1 * t1.cos(), g[1] + 0.1 * t1.sin()],
                    radius: 0.01,
                }
            })
            .collect(),
    }];
    let m = s.compile().unwrap();
    let out = run(&m, &mut ());
    assert_eq!(out.termination, Termination::Unreachable, "{}", out.detail);
    assert!(out.detail.contains("loop closed"), "{}", out.detail);
}

#[test]
fn potential_field_oracle_rests_in_trap_pis_local_minimum_without_touching() {
    let s = oracle(spec(
        "trap-pi",
        &[
            "controller.kind=potential_field",
            "sim.horizon=300",
            "sim.stall_time=10",
        ],
    ));
    // trap-pi's walls are a group of capsules: the known map holds them as shapes.
    assert!(matches!(s.field.known[1], KnownSpec::Group { .. }));
    let m = s.compile().unwrap();
    let out = run(&m, &mut ());
    assert_eq!(out.termination, Termination::Stalled, "{}", out.detail);
    assert_eq!(out.state.max_force, 0.0, "the oracle never touches");
    assert!((out.state.x - m.goal).norm() > m.converge_tol);
}

#[test]
fn potential_field_converges_where_nothing_is_in_the_way() {
    let mut s = oracle(spec("fig05-disk-pi", &["controller.kind=potential_field"]));
    s.world.obstacles.clear();
    s.field.known.clear();
    let out = run(&s.compile().unwrap(), &mut ());
    assert_eq!(out.termination, Termination::Converged, "{}", out.detail);
}

fn invalid(s: &Spec) -> String {
    match s.compile() {
        Err(e @ ScenarioError::Invalid { .. }) => e.to_string(),
        other => panic!("expected an invalid-field error, got {other:?}"),
    }
}

#[test]
fn bad_combinations_are_refused_naming_the_key() {
    let arm = spec("fig12-arm-disk-pi", &["controller.kind=bug2"]);
    assert!(invalid(&arm).contains("controller.kind"));
    let kr = spec(
        "fig05-disk-pi",
        &[
            "controller.kind=potential_field",
            "field.kind=koditschek_rimon",
            "field.known=[{ kind = \"capsule\", a = [0.0, 0.0], b = [0.1, 0.0], radius = 0.01 }]",
        ],
    );
    assert!(invalid(&kr).contains("field.known[0]"));
    let band = spec(
        "fig05-disk-pi",
        &["controller.kind=bug2", "controller.bug2_band=0"],
    );
    assert!(invalid(&band).contains("controller.bug2_band"));
}
