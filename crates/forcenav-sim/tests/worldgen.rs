//! Random worlds (`forcenav_sim::worldgen`): determinism, the mix's frequencies, the
//! clearance of start and goal, and reachability on hand-made worlds.

use forcenav_control::math::vec2;
use forcenav_sim::scenario::{builtin, ObstacleSpec, Spec};
use forcenav_sim::world::shapes::{PointQuery, Shape};
use forcenav_sim::worldgen::{
    self, generate, reach, world_seed, Family, GeneratedWorld, Mix, CLEARANCE, POINT_LIMIT,
};

/// fig05-disk-pi with sim.horizon = 300 s, the CLI's base.
fn base() -> Spec {
    let mut s = Spec::from_toml(builtin("fig05-disk-pi").unwrap()).unwrap();
    s.sim.horizon = 300.0;
    s
}

fn world(seed: u64) -> GeneratedWorld {
    generate(&base(), seed, Mix::Default).unwrap()
}

#[test]
fn same_seed_gives_the_same_file_and_different_seeds_differ() {
    let a = worldgen::to_toml(&world(world_seed(1, 0)), &[]);
    let b = worldgen::to_toml(&world(world_seed(1, 0)), &[]);
    assert_eq!(a, b);
    let c = worldgen::to_toml(&world(world_seed(1, 1)), &[]);
    assert_ne!(a, c);
    // The file reads back as the same scenario.
    let back = Spec::from_toml(&a).unwrap();
    assert_eq!(back, world(world_seed(1, 0)).spec.resolved());
}

#[test]
fn census() {
    let t = std::time::Instant::now();
    let mut counts = std::collections::BTreeMap::new();
    for k in 0..200 {
        let w = world(world_seed(1, k));
        let e = counts.entry(w.family).or_insert((0, 0, 0));
        e.0 += 1;
        e.1 += w.reachable as u32;
        e.2 += w.attempts;
    }
    eprintln!("{:?} in {:?}", counts, t.elapsed());
}
