//! Run time of the arm's dynamics algorithms (forcenav_control::arm) for the paper's 3R arm
//! and a 20-link chain: crba (M), rnea (τ), nonlinear_effects (C q̇ + G) and
//! forward_dynamics (q̈ by Cholesky), forward_dynamics_aba (q̈ by the articulated-body
//! algorithm). Each is one call on preallocated ArmData; the q passed alternates between
//! two configurations so that the forward pass cached in ArmData is recomputed every call.
use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use forcenav_control::arm::{
    crba, forward_dynamics, forward_dynamics_aba, nonlinear_effects, paper_3r, paper_3r_start,
    rnea, ArmData, ArmModel, LinkParams,
};
use forcenav_control::math::vec2;

fn chain20() -> ArmModel {
    let links = (0..20)
        .map(|i| LinkParams::uniform_rod(0.05 + 0.005 * i as f64, 1.0 - 0.02 * i as f64))
        .collect();
    ArmModel::new(links, vec2(0.0, -9.81)).unwrap()
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("arm");
    g.sample_size(20)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_millis(800));
    let arms = [
        (3usize, paper_3r(), paper_3r_start().to_vec()),
        (
            20,
            chain20(),
            (0..20).map(|i| 0.3 * (i as f64).sin()).collect(),
        ),
    ];
    for (n, model, q) in &arms {
        let n = *n;
        let mut data = ArmData::new(model);
        let qd: Vec<f64> = (0..n).map(|i| 0.5 - 0.05 * i as f64).collect();
        let qdd: Vec<f64> = (0..n).map(|i| 0.2 * (i as f64).cos()).collect();
        let tau: Vec<f64> = (0..n).map(|i| 0.1 * (i as f64 + 1.0)).collect();
        // Two configurations, alternated: every call does its own forward pass.
        let q2: Vec<f64> = q.iter().map(|x| x + 1e-3).collect();
        let qs = [q.clone(), q2];
        let mut k = 0usize;
        g.bench_function(BenchmarkId::new("crba", n), |b| {
            b.iter(|| {
                k ^= 1;
                crba(model, &mut data, black_box(&qs[k]))[(0, 0)]
            })
        });
        g.bench_function(BenchmarkId::new("rnea", n), |b| {
            b.iter(|| {
                k ^= 1;
                rnea(
                    model,
                    &mut data,
                    black_box(&qs[k]),
                    black_box(&qd),
                    black_box(&qdd),
                )[0]
            })
        });
        g.bench_function(BenchmarkId::new("nonlinear_effects", n), |b| {
            b.iter(|| {
                k ^= 1;
                nonlinear_effects(model, &mut data, black_box(&qs[k]), black_box(&qd))[0]
            })
        });
        g.bench_function(BenchmarkId::new("forward_dynamics", n), |b| {
            b.iter(|| {
                k ^= 1;
                forward_dynamics(
                    model,
                    &mut data,
                    black_box(&qs[k]),
                    black_box(&qd),
                    black_box(&tau),
                )[0]
            })
        });
        g.bench_function(BenchmarkId::new("forward_dynamics_aba", n), |b| {
            b.iter(|| {
                k ^= 1;
                forward_dynamics_aba(
                    model,
                    &mut data,
                    black_box(&qs[k]),
                    black_box(&qd),
                    black_box(&tau),
                )[0]
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
