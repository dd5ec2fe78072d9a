//! Run time of whole scenarios (release): fig05-disk-pi's 100 s horizon without logging (with
//! and without the curvature feed-forward), and with the CSV row formatting that `forcenav run`
//! does.
use criterion::{criterion_group, criterion_main, Criterion};
use forcenav_sim::output::format_row;
use forcenav_sim::record::Row;
use forcenav_sim::run::Observer;
use forcenav_sim::scenario::{apply_overrides, builtin};
use forcenav_sim::{run, Model};

fn model(set: &[&str]) -> Model {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    apply_overrides(builtin("fig05-disk-pi").unwrap(), &set)
        .unwrap()
        .compile()
        .unwrap()
}

struct Format(String, usize);
impl Observer for Format {
    fn row(&mut self, r: &Row) {
        format_row(&mut self.0, r, 1e4);
        self.1 += self.0.len();
    }
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("fig05");
    g.sample_size(10);
    // The full 100 s horizon (stop_at_convergence = false), 100 000 control steps.
    let full = model(&["sim.stop_at_convergence=false"]);
    g.bench_function("100s_no_log", |b| b.iter(|| run(&full, &mut ()).state.k));
    // The same run with the literal contact law (no curvature feed-forward): the cost of the
    // normal-rate regression (paper-notes §2.11e), side by side.
    let literal = model(&[
        "sim.stop_at_convergence=false",
        "controller.curvature=\"none\"",
    ]);
    g.bench_function("100s_no_log_curvature_none", |b| {
        b.iter(|| run(&literal, &mut ()).state.k)
    });
    g.bench_function("100s_format_rows", |b| {
        b.iter(|| {
            let mut o = Format(String::with_capacity(512), 0);
            run(&full, &mut o);
            o.1
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
