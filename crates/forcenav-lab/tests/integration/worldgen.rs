//! Random worlds (`forcenav_lab::worldgen`): determinism, the mix's frequencies, the limits
//! and clearance every world keeps, the families' promises, and reachability on hand-made
//! worlds.

use crate::common::{numbers, print_family_table};
use forcenav_control::math::{vec2, Vec2};
use forcenav_lab::worldgen::{
    self, draw::q, family, generate, reach, world_seed, Family, GeneratedWorld, Mix, WorldGenError,
    CLEARANCE, OBSTACLE_LIMIT, POINT_LIMIT, REACH_CLEARANCE,
};
use forcenav_sim::scenario::{builtin, ObstacleSpec, Spec};
use forcenav_sim::world::shapes::{PointQuery, Shape};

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
    let files: std::collections::BTreeSet<String> = (0..40)
        .map(|k| worldgen::to_toml(&world(world_seed(1, k)), &[]))
        .collect();
    assert_eq!(files.len(), 40, "40 seeds gave only {} files", files.len());
    // The file reads back as the same scenario, and keeps the base's settings.
    let w = world(world_seed(1, 0));
    let back = Spec::from_toml(&a).unwrap();
    assert_eq!(back, w.spec.resolved());
    assert_eq!(back.sim.horizon, 300.0);
    assert_eq!(back.controller, base().resolved().controller);
    assert_eq!(back.world.stiffness, 1e4);
}

/// FNV-1a, 64 bits: a fingerprint of the generated files.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// Same seed ⇒ same file on every platform, and across builds: the first 50 worlds of sweep
/// seed 1 are pinned. A change that alters them must bump `GENERATOR_VERSION` (which is in
/// every file's header) and this fingerprint in the same commit. What is pinned is what the
/// generator decides — the header (family, reachability, passage), start, goal, `[world]` and
/// `[field]` — not the `[controller]`, `[sensor]` and `[sim]` tables copied from the base,
/// which grow a key whenever the controller gains an option.
#[test]
fn the_first_50_worlds_of_seed_1_are_pinned() {
    let mut all = String::new();
    for k in 0..50 {
        let w = world(world_seed(1, k));
        let text = worldgen::to_toml(&w, &[]);
        let header = text.split("\n\n").next().unwrap();
        all += header;
        all += &format!("{:?} {:?}\n", w.spec.start, w.spec.goal);
        all += &toml::to_string(&w.spec.world).unwrap();
        all += &toml::to_string(&w.spec.field).unwrap();
    }
    assert_eq!(worldgen::GENERATOR_VERSION, 1);
    assert_eq!(
        format!("{:016x}", fnv1a(all.as_bytes())),
        "f77d6a4f74cce082"
    );
}

#[test]
fn world_seeds_do_not_collide() {
    let mut seen = std::collections::HashSet::new();
    for s in 0..4 {
        for k in 0..5000 {
            assert!(
                seen.insert(world_seed(s, k)),
                "world_seed({s}, {k}) repeats"
            );
        }
    }
}

#[test]
fn family_frequencies_over_2000_seeds_match_the_mix() {
    let n = 2000u32;
    let mut count = std::collections::BTreeMap::new();
    for k in 0..n {
        *count
            .entry(family(world_seed(1, k.into()), Mix::Default))
            .or_insert(0u32) += 1;
    }
    for &(f, pct) in Mix::Default.weights() {
        let p = f64::from(pct) / 100.0;
        let mean = f64::from(n) * p;
        let sigma = (f64::from(n) * p * (1.0 - p)).sqrt();
        let got = f64::from(count.get(&f).copied().unwrap_or(0));
        assert!(
            (got - mean).abs() <= 4.0 * sigma,
            "{f}: {got} of {n}, expected {mean} ± 4·{sigma:.1}"
        );
    }
}

#[test]
fn every_world_keeps_its_limits_clearance_and_family_promises() {
    let norm = |p: Vec2| (p.x * p.x + p.y * p.y).sqrt();
    let mut seen = std::collections::BTreeSet::new();
    for k in 0..400 {
        let seed = world_seed(1, k);
        let w = world(seed);
        seen.insert(w.family);
        assert_eq!(w.family, family(seed, Mix::Default));
        assert_eq!(w.seed, seed);
        let m = w.spec.compile().unwrap();
        assert!(norm(m.start) <= POINT_LIMIT && norm(m.goal) <= POINT_LIMIT);
        for o in &m.world.obstacles {
            let (lo, hi) = o.aabb();
            for c in [lo, hi, vec2(lo.x, hi.y), vec2(hi.x, lo.y)] {
                assert!(norm(c) <= OBSTACLE_LIMIT, "seed {seed}: {o:?}");
            }
            for p in [m.start, m.goal] {
                assert!(
                    o.signed_distance(p) >= CLEARANCE,
                    "seed {seed}: {p:?} is {} m from {o:?}",
                    o.signed_distance(p)
                );
            }
        }
        // The recorded reachability is the fill's, at 1 mm.
        let r = reach::reachable(&m.world.obstacles, 1.0, m.start, m.goal, REACH_CLEARANCE);
        assert_eq!(w.reachable, r, "seed {seed}");
        assert_eq!(w.narrowest_passage.is_some(), w.reachable);
        if let Some(np) = w.narrowest_passage {
            // Outside the ambiguous band of widths 1–3 mm, at most the 4 cm cap.
            assert!((3e-3..=2.0 * CLEARANCE).contains(&np), "seed {seed}: {np}");
        }
        match w.family {
            Family::EnclosedGoal => assert!(!w.reachable, "seed {seed}"),
            Family::NarrowGap => assert!(w.reachable, "seed {seed}"),
            _ => {}
        }
        // Every emitted number is a multiple of 0.1 mm, and so are start and goal.
        let mut xs = vec![
            w.spec.start[0],
            w.spec.start[1],
            w.spec.goal[0],
            w.spec.goal[1],
        ];
        for o in &w.spec.world.obstacles {
            numbers(o, &mut xs);
        }
        for x in xs {
            assert_eq!(q(x), x, "seed {seed}: {x} is not rounded");
        }
        assert!(w.spec.description.contains(w.family.name()));
    }
    assert_eq!(seen.len(), Family::ALL.len(), "families seen: {seen:?}");
}

#[test]
fn narrow_gap_worlds_have_a_3_to_10_mm_slit_and_it_is_the_bottleneck() {
    let mut found = 0;
    for k in 0.. {
        let seed = world_seed(2, k);
        if family(seed, Mix::Default) != Family::NarrowGap {
            continue;
        }
        let w = world(seed);
        let gap = w.gap.expect("a narrow-gap world records its gap");
        assert!((3e-3..=10e-3).contains(&gap), "seed {seed}: gap {gap}");
        let m = w.spec.compile().unwrap();
        assert!(w.reachable);
        // The flood fill's bottleneck is the slit, to the grid's resolution (a 4-connected
        // path needs a strip about one cell diagonal wide).
        let np = w.narrowest_passage.unwrap();
        assert!(
            np <= gap + 2e-4 && np >= gap - 8e-4,
            "seed {seed}: narrowest {np} vs gap {gap}"
        );
        // Closing the slit (a disk over it) makes the pocket unreachable.
        let (a, e, r) = slit(&w.spec.world.obstacles[1]);
        let mut closed = m.world.obstacles.clone();
        closed.push(Shape::Disk {
            center: e + (e - a) / ((e - a).norm()) * (r + gap / 2.0),
            radius: gap,
        });
        assert!(!reach::reachable(
            &closed,
            1.0,
            m.start,
            m.goal,
            REACH_CLEARANCE
        ));
        found += 1;
        if found == 25 {
            break;
        }
    }
}

/// The separate capsule of a narrow-gap pocket: (its vertex end, its free end, radius).
fn slit(o: &ObstacleSpec) -> (Vec2, Vec2, f64) {
    match o {
        ObstacleSpec::Capsule { a, b, radius } => (vec2(a[0], a[1]), vec2(b[0], b[1]), *radius),
        _ => panic!("the second obstacle of a narrow-gap world is its slit's capsule: {o:?}"),
    }
}

fn capsule(a: (f64, f64), b: (f64, f64), r: f64) -> Shape {
    Shape::Capsule {
        a: vec2(a.0, a.1),
        b: vec2(b.0, b.1),
        radius: r,
    }
}

/// A wall across the whole workspace along y = 0 with a gap of width `w` at x = 0.
fn wall_with_gap(w: f64) -> Vec<Shape> {
    let r = 0.01;
    vec![
        capsule((-1.2, 0.0), (-w / 2.0 - r, 0.0), r),
        capsule((w / 2.0 + r, 0.0), (1.2, 0.0), r),
    ]
}

#[test]
fn hand_made_reachability() {
    let (s, g) = (vec2(0.0, -0.5), vec2(0.0, 0.5));
    let t = REACH_CLEARANCE;
    // A 3 mm gap is passable at 1 mm clearance; a 0.5 mm one is not, nor is a 1.9 mm one.
    assert!(reach::reachable(&wall_with_gap(3e-3), 1.0, s, g, t));
    assert!(!reach::reachable(&wall_with_gap(0.5e-3), 1.0, s, g, t));
    assert!(!reach::reachable(&wall_with_gap(1.9e-3), 1.0, s, g, t));
    // ... and the start's side is all reachable.
    assert!(reach::reachable(
        &wall_with_gap(0.5e-3),
        1.0,
        s,
        vec2(0.6, -0.3),
        t
    ));
    // A closed ring (a smooth-union square) round the goal: unreachable; from inside the
    // ring, a goal inside it is reachable.
    let c = [(0.4, 0.4), (0.6, 0.4), (0.6, 0.6), (0.4, 0.6)];
    let ring = Shape::SmoothUnion {
        members: (0..4)
            .map(|i| capsule(c[i], c[(i + 1) % 4], 0.01))
            .collect(),
        blend: 0.01,
    };
    assert!(!reach::reachable(
        std::slice::from_ref(&ring),
        1.0,
        vec2(-0.3, 0.0),
        vec2(0.5, 0.5),
        t
    ));
    assert!(reach::reachable(
        std::slice::from_ref(&ring),
        1.0,
        vec2(0.45, 0.55),
        vec2(0.55, 0.45),
        t
    ));
    // An open U round the start, its closed end towards the goal: reachable (round it).
    let u = Shape::SmoothUnion {
        members: vec![
            capsule((-0.1, 0.1), (0.1, 0.1), 0.01),
            capsule((-0.1, 0.1), (-0.1, -0.2), 0.01),
            capsule((0.1, 0.1), (0.1, -0.2), 0.01),
        ],
        blend: 0.01,
    };
    assert!(reach::reachable(
        std::slice::from_ref(&u),
        1.0,
        vec2(0.0, 0.0),
        vec2(0.0, 0.5),
        t
    ));
    // Closing the U's mouth makes it a ring: unreachable.
    let closed = vec![u, capsule((-0.1, -0.2), (0.1, -0.2), 0.01)];
    assert!(!reach::reachable(
        &closed,
        1.0,
        vec2(0.0, 0.0),
        vec2(0.0, 0.5),
        t
    ));
}

#[test]
fn bases_a_random_world_cannot_use_are_refused() {
    let arm = Spec::from_toml(builtin("fig12-arm-disk-pi").unwrap()).unwrap();
    assert!(matches!(
        generate(&arm, 1, Mix::Default),
        Err(WorldGenError::Unsupported { .. })
    ));
    let mut small = base();
    small.world.workspace.radius = 0.5;
    let e = generate(&small, 1, Mix::Default).unwrap_err();
    assert!(e.to_string().contains("world.workspace.radius"), "{e}");
}

/// Not a check but the measurement docs/random-worlds.md quotes: the families and reachable
/// counts of the default mix's worlds `world_seed(1, k)`, k < 1000, and the time they take
/// (`cargo test --release -p forcenav-lab --test integration worldgen::census -- --ignored --nocapture`).
#[test]
#[ignore = "a measurement: run it with --ignored --nocapture"]
fn census_of_1000_worlds() {
    let b = base();
    let t = std::time::Instant::now();
    let worlds: Vec<_> = (0..1000)
        .map(|k| generate(&b, world_seed(1, k), Mix::Default).unwrap())
        .collect();
    let wall = t.elapsed();
    let rows = print_family_table(&worlds);
    let reachable = worlds.iter().filter(|w| w.reachable).count();
    let gaps: Vec<f64> = worlds.iter().filter_map(|w| w.gap).collect();
    let lo = gaps.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = gaps.iter().copied().fold(0.0, f64::max);
    println!("narrow gaps: {} from {lo} to {hi} m", gaps.len());
    println!(
        "1000 worlds in {:.2} s ({reachable} reachable)",
        wall.as_secs_f64()
    );
    assert_eq!(rows.values().map(|r| r.0).sum::<u32>(), 1000);
}

/// A wall across the workspace through `c` along the unit vector `u`, with a gap of width
/// `w` at `c`.
fn tilted_wall_with_gap(c: Vec2, u: Vec2, w: f64) -> Vec<Shape> {
    let r = 0.005;
    let end = |s: f64| c + u * s;
    vec![
        Shape::Capsule {
            a: end(-2.5),
            b: end(-w / 2.0 - r),
            radius: r,
        },
        Shape::Capsule {
            a: end(w / 2.0 + r),
            b: end(2.5),
            radius: r,
        },
    ]
}

#[test]
fn every_passage_1_to_3_mm_wide_is_caught_as_ambiguous_whatever_its_angle() {
    // The answers at 0.1, 1 and 1.5 mm clearance, for gaps in walls at 12 angles (not aligned
    // with the grid) through points off the cell centres.
    let answers = |walls: &[Shape], s: Vec2, g: Vec2| {
        let mut fs = reach::FreeSpace::new(walls, 1.0, CLEARANCE);
        let mut a = vec![fs.connected(s, g, REACH_CLEARANCE)];
        for t in worldgen::AMBIGUITY_CLEARANCES {
            a.push(fs.connected(s, g, t));
        }
        a
    };
    for i in 0..12 {
        let x = f64::from(i) / 12.0 * 2.0 - 1.0;
        let u = vec2(1.0, x * 1.7 + 0.05);
        let u = u / u.norm();
        let n = vec2(-u.y, u.x);
        let c = vec2(0.01 * x + 0.000_13, -0.02 + 0.000_37 * f64::from(i));
        let (s, g) = (c - n * 0.4, c + n * 0.4);
        for w_mm in [1.05, 1.3, 1.6, 2.0, 2.4, 2.7, 2.95] {
            let a = answers(&tilted_wall_with_gap(c, u, w_mm * 1e-3), s, g);
            assert!(
                a.iter().any(|&x| x != a[0]),
                "angle {i}: a {w_mm} mm gap gave {a:?} at 1, 0.1 and 1.5 mm: not caught"
            );
        }
        // Clearly shut and clearly open gaps agree at all three.
        assert_eq!(
            answers(&tilted_wall_with_gap(c, u, 0.4e-3), s, g),
            [false; 3]
        );
        assert_eq!(
            answers(&tilted_wall_with_gap(c, u, 3.8e-3), s, g),
            [true; 3]
        );
    }
}

#[test]
fn worlds_in_space_are_3d_seeded_and_answer_as_their_family_allows() {
    // `--mix 3d`: each world a 3-D scenario on fig05-3d, the same world for the same seed, the
    // flood fill's answer the one its family allows (an enclosed goal never reachable, a
    // room's door and a slit always passable), and every family drawn over 60 seeds.
    use forcenav_lab::worldgen::{generate, space, Family, Mix};
    let base = space::base();
    let mut families = std::collections::BTreeSet::new();
    for seed in 0..60 {
        let w = generate(&base, seed, Mix::Space).expect("a 3-D world is drawn");
        assert_eq!(
            w,
            generate(&base, seed, Mix::Space).unwrap(),
            "seed {seed} is deterministic"
        );
        assert!(w.family.is_space());
        assert_eq!((w.spec.start.len(), w.spec.goal.len()), (3, 3));
        let model = w.spec.compile().expect("a drawn world compiles");
        assert_eq!(model.dim(), 3);
        match w.family {
            Family::Enclosed3d => assert!(!w.reachable, "seed {seed}"),
            Family::Room3d | Family::Slit3d => assert!(w.reachable, "seed {seed}"),
            _ => {}
        }
        families.insert(w.family);
    }
    assert_eq!(families.len(), Family::SPACE.len(), "{families:?}");
}
