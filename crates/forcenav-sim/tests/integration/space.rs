//! The point robot in space: fig05-3d (a sphere, then a 3-D Π) converges with the sphere-then-Π
//! sequence, both exits by the guard, the force regulated; 3-D scenarios' errors name the field.

use forcenav_control::math::{vec3, Vec3};
use forcenav_sim::analysis::run_analysed_in;
use forcenav_sim::record::EpisodeEnd;
use forcenav_sim::record::Row;
use forcenav_sim::scenario::{ScenarioError, Spec};
use forcenav_sim::Termination;

fn fig05_3d() -> Spec {
    let text = include_str!("../../../../scenarios/space/fig05-3d.toml");
    toml::from_str(text).expect("fig05-3d parses")
}

#[test]
fn fig05_3d_slides_round_the_sphere_into_the_pi_and_converges() {
    let model = fig05_3d().compile().expect("fig05-3d compiles");
    assert_eq!(model.dim(), 3);
    let mut rows: Vec<Row<3>> = Vec::new();
    let done = run_analysed_in::<_, 3>(&model, &mut rows);
    assert_eq!(
        done.out.termination,
        Termination::Converged,
        "{}",
        done.out.detail
    );
    let events = &done.out.state.log.events;
    assert_eq!(events.len(), 2, "two episodes: the sphere, then the Π");
    let world = &model.space.as_ref().unwrap().world;
    // Each hit on the obstacle it should be on: the nearest obstacle to the hit point.
    let nearest = |p: Vec3| {
        (0..world.obstacles.len())
            .min_by(|&a, &b| {
                let (da, db) = (
                    world.obstacles[a].signed_distance(p).abs(),
                    world.obstacles[b].signed_distance(p).abs(),
                );
                da.total_cmp(&db)
            })
            .unwrap()
    };
    assert_eq!(nearest(events[0].x_hit), 0, "the first hit is the sphere");
    assert_eq!(nearest(events[1].x_hit), 1, "the second is the Π");
    for e in events {
        assert_eq!(
            e.exit_cause,
            EpisodeEnd::Exit(forcenav_control::supervisor::ExitCause::Guard)
        );
    }
    // Force regulation in contact, as in fig05: median |f − f_d| ≤ 0.01 N over the samples
    // in contact with a force sensed.
    let mut err: Vec<f64> = rows
        .iter()
        .filter(|r| r.mode == forcenav_control::supervisor::Mode::Contact && r.f.norm() > 0.0)
        .map(|r| (r.f.norm() - 0.1).abs())
        .collect();
    err.sort_by(f64::total_cmp);
    let median = err[err.len() / 2];
    assert!(median <= 0.01, "median |f − f_d| = {median} N");
    // Not a planar run: the robot leaves the start's height.
    let z = |r: &Row<3>| r.x.z;
    let (lo, hi) = rows
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), r| (a.min(z(r)), b.max(z(r))));
    assert!(hi - lo > 0.05, "z spans {lo}..{hi}");
    let goal = vec3(0.37, 0.6, 0.0);
    assert!((rows.last().unwrap().x - goal).norm() < 1e-3);
}

fn invalid_field(text: &str) -> String {
    let spec: Spec = toml::from_str(text).expect("parses");
    match spec.compile() {
        Err(ScenarioError::Invalid { field, .. }) => field,
        other => panic!("expected an invalid field, got {other:?}"),
    }
}

#[test]
fn a_two_vector_in_a_3d_world_and_a_negative_half_extent_are_refused_naming_the_field() {
    let base = include_str!("../../../../scenarios/space/fig05-3d.toml");
    let two = base.replace("goal = [0.37, 0.6, 0.0]", "goal = [0.37, 0.6]");
    assert_eq!(invalid_field(&two), "goal");
    let neg = base.replace(
        "half_extents = [0.06, 0.005, 0.06]",
        "half_extents = [0.06, -0.005, 0.06]",
    );
    assert_eq!(
        invalid_field(&neg),
        "world.obstacles[1].members[0].half_extents"
    );
    let planar = base.replace(
        "kind = \"sphere\"\ncenter = [0.535, 0.36, 0.03]",
        "kind = \"disk\"\ncenter = [0.535, 0.36]",
    );
    assert_eq!(invalid_field(&planar), "world.obstacles[0].kind");
    let wrong_rpy: Result<Spec, _> =
        toml::from_str(&base.replace("rounding = 0.005 }", "rounding = 0.005, rpy = [0.0, 0.1] }"));
    assert!(
        wrong_rpy.is_err(),
        "an rpy of two angles is refused by the parser"
    );
}

/// Runs a built-in 3-D scenario in memory: its termination, detail and episode count.
fn run_builtin_3d(name: &str) -> (Termination, String, usize) {
    let src = forcenav_sim::scenario::builtin(name).expect("a built-in 3-D scenario");
    let model = Spec::from_toml(src).unwrap().compile().unwrap();
    assert_eq!(model.dim(), 3, "{name} is 3-D");
    let done = run_analysed_in::<_, 3>(&model, &mut ());
    (
        done.out.termination,
        done.out.detail,
        done.out.state.log.events.len(),
    )
}

#[test]
fn every_built_in_3d_world_ends_with_its_answer() {
    // The listed ones are exactly these four, each with the answer its world has.
    let names: Vec<&str> = forcenav_sim::scenario::BUILTIN_3D
        .iter()
        .map(|(n, _)| *n)
        .collect();
    assert_eq!(
        names,
        ["fig05-3d", "room-door-3d", "shelf-3d", "enclosed-3d"]
    );
    for name in ["fig05-3d", "room-door-3d", "shelf-3d"] {
        let (t, detail, _) = run_builtin_3d(name);
        assert_eq!(t, Termination::Converged, "{name}: {detail}");
    }
}

#[test]
fn an_enclosed_goal_in_space_ends_no_exit_found_after_every_slide_plane() {
    // The goal inside a closed box: the robot may answer only after a loop has closed in each
    // of the 16 slide planes through its hit point (paper-notes §2.20) — never `horizon`, and
    // not `unreachable`, which in space would claim more than was explored.
    let (t, detail, episodes) = run_builtin_3d("enclosed-3d");
    assert_eq!(t, Termination::NoExitFound, "{detail}");
    assert!(detail.contains("each of the 16 slide planes"), "{detail}");
    assert_eq!(
        episodes, 1,
        "one episode: the robot never leaves the box's surface"
    );
    assert!(t.answers(Some(false)) && !t.answers(Some(true)));
}
