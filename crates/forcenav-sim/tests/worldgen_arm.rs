//! The arm mix of the random-world generator (`forcenav_sim::worldgen`, `Mix::Arm`).

use forcenav_sim::scenario::{builtin, Spec};
use forcenav_sim::worldgen::{self, arm, generate, world_seed, Family, GeneratedWorld, Mix};

/// fig12-arm-disk-pi as built in: the arm mix's base.
fn base() -> Spec {
    Spec::from_toml(builtin("fig12-arm-disk-pi").unwrap()).unwrap()
}

fn world(seed: u64) -> GeneratedWorld {
    generate(&base(), seed, Mix::Arm).unwrap()
}

#[test]
fn fig12_is_reachable_in_joint_space() {
    let m = base().compile().unwrap();
    let t = std::time::Instant::now();
    let r = arm::joint_reach(&m);
    eprintln!("{r:?} in {:?}", t.elapsed());
    assert_eq!(r.decided(), Some(true), "{r:?}");
}

#[test]
#[ignore = "a measurement"]
fn census() {
    let t = std::time::Instant::now();
    for k in 0..40 {
        let t1 = std::time::Instant::now();
        let w = world(world_seed(1, k));
        let m = w.spec.compile().unwrap();
        let r = arm::joint_reach(&m);
        eprintln!("{k} {} {} attempts {} {:?} {:?}", w.family, w.reachable, w.attempts, r, t1.elapsed());
    }
    eprintln!("{:?}", t.elapsed());
    let _ = (worldgen::GENERATOR_VERSION, Family::ARM);
}
