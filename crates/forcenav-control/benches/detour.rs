//! Run time of one joint-space detour search (forcenav_control::arm_control::detour): the
//! deadlock monitor firing after `detour_after` without progress and the weighted A* over the
//! paper's 3R arm's joint grid (336 × 168 × 42 cells at the default 15 mm step), with the
//! shortcut — what a control sample costs on the rare sample that plans.
//!
//! `wall`: 61 touched points 5 mm apart along y = 0.45 between fig12's start and goal (a path
//! round them exists). `ring`: 200 touched points on a 6 cm circle round the goal (no path:
//! the search expands the start's whole free component before its verdict).
use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use forcenav_control::arm::{paper_3r, paper_3r_start};
use forcenav_control::arm_control::{
    Detour, DetourCommand, DetourConfig, DetourContext, TouchMemory,
};
use forcenav_control::math::{vec2, Vec2};

fn search(d: &mut Detour, touched: &TouchMemory) -> DetourCommand {
    let kin = paper_3r();
    let q = paper_3r_start();
    let tip = kin.tip_position(&q);
    d.reset();
    for t in [0.0, 2.0] {
        let c = d.update(&DetourContext {
            t,
            q: &q,
            tip,
            phi: 1.0,
            contact: false,
            eta: Vec2::zeros(),
            force: 0.0,
            link_force: 0.0,
            new_contact: false,
            kin: &kin,
            touched,
            links: &[],
            known: &[],
        });
        if t > 0.0 {
            return c.command;
        }
    }
    unreachable!()
}

fn bench(c: &mut Criterion) {
    let goal = vec2(0.375, 0.6);
    let mut wall = TouchMemory::new(0.001, 1000, 0.05);
    for k in 0..=60 {
        wall.insert(vec2(0.35 + 0.005 * k as f64, 0.45));
    }
    let mut ring = TouchMemory::new(0.001, 1000, 0.05);
    for k in 0..200 {
        let a = std::f64::consts::TAU * k as f64 / 200.0;
        ring.insert(goal + vec2(a.cos(), a.sin()) * 0.06);
    }
    let mut d = Detour::new(&paper_3r(), DetourConfig::example(goal));
    // The grid is allocated at the first plan: outside the measurement.
    assert!(matches!(search(&mut d, &wall), DetourCommand::Joints(_)));
    assert_eq!(search(&mut d, &ring), DetourCommand::Paper);
    assert!(d.verdict().is_some());
    let mut g = c.benchmark_group("detour_search");
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    g.bench_function("wall", |b| b.iter(|| black_box(search(&mut d, &wall))));
    g.bench_function("ring", |b| b.iter(|| black_box(search(&mut d, &ring))));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
