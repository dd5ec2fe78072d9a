//! The arm mix of the random-world generator (`forcenav_lab::worldgen`, `Mix::Arm`, issue 16
//! item 7): determinism, every family, validity under `forcenav validate --strict`, the
//! joint-space flood fill on fig12, the enclosed goal and a slit the 1° grid cannot settle, and
//! a pin of the generator's output.

use crate::common::{numbers, print_family_table};
use forcenav_control::math::Vec2;
use forcenav_lab::worldgen::{
    self, arm, draw::q, family, generate, world_seed, Family, GeneratedWorld, Mix, WorldGenError,
    CLEARANCE,
};
use forcenav_sim::analysis::check::sampled_data_warnings;
use forcenav_sim::scenario::{builtin, gain_warnings, Spec};
use forcenav_sim::world::shapes::PointQuery;

/// fig12-arm-disk-pi as built in: the arm mix's base (the CLI's too).
fn base() -> Spec {
    Spec::from_toml(builtin("fig12-arm-disk-pi").unwrap()).unwrap()
}

fn world(seed: u64) -> GeneratedWorld {
    generate(&base(), seed, Mix::Arm).unwrap()
}

/// FNV-1a, 64 bits.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

#[test]
fn fig12_is_reachable_in_joint_space() {
    let r = arm::joint_reach(&base().compile().unwrap());
    assert_eq!(r.decided(), Some(true), "{r:?}");
    // The over-approximation keeps every cell the under one does, and most of the torus is
    // free in fig12's world (two small obstacles).
    assert!(r.free_cells[0] >= r.free_cells[1], "{r:?}");
    assert!(r.free_cells[1] > 40_000_000, "{r:?}");
}

#[test]
fn same_seed_gives_the_same_file_and_different_seeds_differ() {
    let a = worldgen::to_toml(&world(world_seed(1, 0)), &[]);
    let b = worldgen::to_toml(&world(world_seed(1, 0)), &[]);
    assert_eq!(a, b);
    let c = worldgen::to_toml(&world(world_seed(1, 1)), &[]);
    assert_ne!(a, c);
    // The file reads back as the scenario, with fig12's arm and settings.
    let w = world(world_seed(1, 0));
    let back = Spec::from_toml(&a).unwrap();
    assert_eq!(back, w.spec.resolved());
    assert_eq!(back.robot, base().resolved().robot);
    assert_eq!(back.start, base().start);
    assert_eq!(back.controller, base().resolved().controller);
    assert!(a.starts_with("# Random arm world, worldgen arm v2, world seed "));
}

/// One world of each family (the first world seed `world_seed(1, k)` that draws it): it is of
/// that family, keeps its promises and passes what `forcenav validate --strict` checks
/// (compiles, the arm validation included, with no gain or sampled-data warning).
#[test]
fn every_family_appears_and_its_worlds_validate_strictly() {
    let mut first = std::collections::BTreeMap::new();
    for k in 0..200u64 {
        let s = world_seed(1, k);
        first.entry(family(s, Mix::Arm)).or_insert(s);
    }
    assert_eq!(first.len(), Family::ARM.len(), "families drawn: {first:?}");
    for (&f, &seed) in &first {
        assert!(f.is_arm());
        let w = world(seed);
        assert_eq!(w.family, f);
        let m = w.spec.compile().unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(gain_warnings(&m.supervisor).is_empty(), "{f}");
        assert!(sampled_data_warnings(&m).is_empty(), "{f}");
        // The recorded reachability is the two fills' common answer.
        assert_eq!(arm::joint_reach(&m).decided(), Some(w.reachable), "{f}");
        if f == Family::ArmEnclosedGoal {
            assert!(!w.reachable, "{f} seed {seed}");
        }
        // Every obstacle 2 cm from the goal; every number rounded to 0.1 mm.
        for o in &m.world.obstacles {
            assert!(o.signed_distance(m.goal) >= CLEARANCE, "{f}");
        }
        let mut xs = vec![w.spec.goal[0], w.spec.goal[1]];
        for o in &w.spec.world.obstacles {
            numbers(o, &mut xs);
        }
        for x in xs {
            assert_eq!(q(x), x, "{f}: {x} is not rounded");
        }
        assert_eq!(w.spec.start, base().start);
        assert!(w.spec.description.contains(f.name()));
        assert!(w.narrowest_passage.is_none() && w.gap.is_none());
    }
}

/// What the generator decides for the first 8 worlds of sweep seed 1 — the header (family,
/// reachability, attempts), the goal, `[world]` and the horizon — is pinned (version 2: version
/// 1's worlds, fingerprint 531116f7a7e3073a without the horizon, with `sim.horizon = 300`). A change that alters them must
/// bump `ARM_GENERATOR_VERSION` and this fingerprint in the same commit.
#[test]
fn the_first_8_arm_worlds_of_seed_1_are_pinned() {
    let mut all = String::new();
    for k in 0..8 {
        let w = world(world_seed(1, k));
        let text = worldgen::to_toml(&w, &[]);
        all += text.split("\n\n").next().unwrap();
        all += &format!("{:?}\n", w.spec.goal);
        all += &toml::to_string(&w.spec.world).unwrap();
        all += &format!("horizon {}\n", w.spec.sim.horizon);
    }
    assert_eq!(arm::ARM_GENERATOR_VERSION, 2);
    assert_eq!(
        format!("{:016x}", fnv1a(all.as_bytes())),
        "d87fb56b84d23cd2"
    );
}

#[test]
fn the_arm_mix_needs_a_3_link_arm_base() {
    let fig05 = Spec::from_toml(builtin("fig05-disk-pi").unwrap()).unwrap();
    let e = generate(&fig05, 1, Mix::Arm).unwrap_err();
    assert!(matches!(e, WorldGenError::Unsupported { .. }), "{e}");
    assert!(e.to_string().contains("robot.kind"), "{e}");
}

/// A slit in a wall closed round the goal: link 3 must pass it. Below 2 cm (the link's
/// diameter) the tip cannot be put at the goal and the arm validation refuses the world; from
/// 2.2 to 3.4 cm the arm can thread the slit (a clear goal configuration exists and link 3 can
/// slide in along it) but only with clearance below ½δΛ₃ = 7 mm on a side, which the 1° grid
/// cannot certify: the over-approximation is open, the under one shut, and the generator would
/// redraw such a world; from 3.8 cm both are open. (2·(r + 7 mm) = 3.4 cm is the theory's
/// bound; the grid's cells fall where they do within 4 mm of it.)
#[test]
fn a_slit_the_1_degree_grid_cannot_settle_is_undecided() {
    for w_mm in [10.0, 18.0] {
        let e = slit_world(w_mm * 1e-3).compile().unwrap_err();
        assert!(e.to_string().contains("no configuration"), "{w_mm} mm: {e}");
    }
    for w_mm in [22.0, 30.0, 34.0] {
        let r = arm::joint_reach(&slit_world(w_mm * 1e-3).compile().unwrap());
        assert!(r.over && !r.under, "{w_mm} mm: {r:?}");
        assert_eq!(r.decided(), None);
    }
    for w_mm in [38.0, 50.0] {
        let r = arm::joint_reach(&slit_world(w_mm * 1e-3).compile().unwrap());
        assert_eq!(r.decided(), Some(true), "{w_mm} mm: {r:?}");
    }
}

/// Not a check but a measurement (docs/random-worlds.md): families, reachability, draws and
/// time of the arm mix's worlds `world_seed(1, k)`, k < N (`ARM_CENSUS_N`, default 100), on
/// one thread (`cargo test --release -p forcenav-lab --test integration worldgen_arm::census -- --ignored
/// --nocapture`).
#[test]
#[ignore = "a measurement: run it with --ignored --nocapture"]
fn census_of_arm_worlds() {
    let n: u64 = std::env::var("ARM_CENSUS_N")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(100);
    let b = base();
    let t = std::time::Instant::now();
    let worlds: Vec<_> = (0..n)
        .map(|k| generate(&b, world_seed(1, k), Mix::Arm).unwrap())
        .collect();
    let wall = t.elapsed();
    print_family_table(&worlds);
    let t1 = std::time::Instant::now();
    let m = b.compile().unwrap();
    let r = arm::joint_reach(&m);
    println!("fig12's fill alone: {:?}, {r:?}", t1.elapsed());
    println!(
        "{n} worlds in {:.2} s ({:.3} s per world, one thread)",
        wall.as_secs_f64(),
        wall.as_secs_f64() / n as f64
    );
    let _ = Vec2::zeros();
}

/// fig12 with its Π closed on the open side but for a slit of width `w` (m) centred on the
/// goal's height: link 3 must pass the slit to put the tip at the goal.
fn slit_world(w: f64) -> Spec {
    let mut s = base();
    let (x0, y0, y1) = (0.32, 0.55, 0.66);
    let yc = 0.6;
    let r = 0.01;
    let mut text = String::new();
    text += &format!(
        "[[world.obstacles]]\nkind = \"group\"\nblend = 0.01\nmembers = [\n\
         {{ kind = \"capsule\", a = [0.32, 0.55], b = [0.44, 0.55], radius = 0.01 }},\n\
         {{ kind = \"capsule\", a = [0.32, 0.66], b = [0.44, 0.66], radius = 0.01 }},\n\
         {{ kind = \"capsule\", a = [0.44, 0.55], b = [0.44, 0.66], radius = 0.01 }},\n\
         {{ kind = \"capsule\", a = [{x0}, {y0}], b = [{x0}, {}], radius = 0.01 }},\n]\n",
        yc - w / 2.0 - r
    );
    text += &format!(
        "[[world.obstacles]]\nkind = \"capsule\"\na = [{x0}, {}]\nb = [{x0}, {y1}]\nradius = {r}\n",
        yc + w / 2.0 + r
    );
    let t: toml::Table = toml::from_str(&text).unwrap();
    s.world.obstacles = t["world"]["obstacles"].clone().try_into().unwrap();
    s
}
