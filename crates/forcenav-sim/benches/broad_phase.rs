//! The broad phase (issue 12's row "1000 extra capsules vs none, per control step ≤ 1.5×"):
//! whole runs of fig05-disk-pi (point robot) and fig12-arm-disk-pi (the 3-link arm) over their
//! first 20 s (`sim.horizon = 20`, both hit the disk within it), as built in (`none`), with 1000
//! random small capsules added away from the path (`capsules1000`, the broad phase of
//! world/broad.rs in use), and with the same 1000 capsules queried by the plain loop over every
//! obstacle (`capsules1000_plain`, what the code did before the broad phase).
//!
//! The capsules (radius 2–10 mm, length ≤ 6 cm, seeded) are drawn in the workspace and kept only
//! when they stay ≥ 3 cm from every point of the run's path — for the arm, from every link
//! segment at every 10th control sample — so the runs touch none of them: the setup asserts
//! that every row is the same, bit for bit, with and without them. Per control step =
//! the median ÷ 20 000.
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use forcenav_control::arm::paper_3r;
use forcenav_control::math::{vec2, Vec2};
use forcenav_sim::record::Row;
use forcenav_sim::run::Observer;
use forcenav_sim::scenario::{apply_overrides, builtin};
use forcenav_sim::world::contact::World;
use forcenav_sim::world::shapes::{PointQuery, Shape};
use forcenav_sim::{run, Model};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

const HORIZON: &str = "sim.horizon=20";

fn model(name: &str) -> Model {
    let set = vec![
        HORIZON.to_string(),
        "sim.stop_at_convergence=false".to_string(),
    ];
    apply_overrides(builtin(name).unwrap(), &set)
        .unwrap()
        .compile()
        .unwrap()
}

/// Every segment the robot occupies along the run: the point's path (degenerate segments) or
/// the arm's links, every 10th sample.
struct Path(Vec<(Vec2, Vec2)>, usize);
impl Observer for Path {
    fn row(&mut self, r: &Row) {
        self.1 += 1;
        if !self.1.is_multiple_of(10) {
            return;
        }
        match &r.joints {
            Some(j) => {
                let arm = paper_3r();
                let mut p = vec![Vec2::zeros(); j.n + 1];
                arm.joint_positions_into(&j.q[..j.n], &mut p);
                for w in p.windows(2) {
                    self.0.push((w[0], w[1]));
                }
            }
            None => self.0.push((r.x, r.x)),
        }
    }
}

fn with_capsules(base: &Model, count: usize) -> Model {
    let mut path = Path(Vec::new(), 0);
    run(base, &mut path);
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    let w = &base.world;
    let mut obstacles = w.obstacles.clone();
    let mut added = 0;
    while added < count {
        let a = vec2(rng.random_range(-0.95..0.95), rng.random_range(-0.95..0.95));
        let b = a + vec2(rng.random_range(-0.04..0.04), rng.random_range(-0.04..0.04));
        let c = Shape::Capsule {
            a,
            b,
            radius: rng.random_range(0.002..0.01),
        };
        // 3 cm from the path: a segment's points are within |ab|/2 of its end points or
        // midpoint, so test those three against the capsule grown by the half length.
        let far = path.0.iter().all(|&(p, q)| {
            let half = 0.5 * (q - p).norm();
            [p, q, 0.5 * (p + q)]
                .iter()
                .all(|&x| c.signed_distance(x) > 0.03 + half)
        });
        if far && a.norm() < 0.95 && b.norm() < 0.95 {
            obstacles.push(c);
            added += 1;
        }
    }
    let mut m = base.clone();
    m.world = World::new(
        obstacles,
        w.stiffness,
        w.damping,
        w.friction,
        w.workspace_radius,
    );
    m
}

/// Every row of the run, as text (`{:?}` prints each number's shortest round trip: equal
/// text is equal bits, NaN included).
fn rows(m: &Model) -> String {
    let mut rows: Vec<Row> = Vec::new();
    run(m, &mut rows);
    format!("{rows:?}")
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("broad_phase");
    g.sample_size(10);
    for name in ["fig05-disk-pi", "fig12-arm-disk-pi"] {
        let base = model(name);
        let crowded = with_capsules(&base, 1000);
        assert!(crowded.world.broad_phase().is_some());
        let mut plain = crowded.clone();
        plain.world = plain.world.clone().without_broad_phase();
        let reference = rows(&base);
        assert!(
            rows(&crowded) == reference && rows(&plain) == reference,
            "{name}: the capsules changed the run"
        );
        for (label, m) in [
            ("none", &base),
            ("capsules1000", &crowded),
            ("capsules1000_plain", &plain),
        ] {
            g.bench_function(BenchmarkId::new(name, label), |b| {
                b.iter(|| run(m, &mut ()).state.k)
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
