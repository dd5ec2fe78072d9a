//! Run time of whole scenarios (release): fig05-disk-pi's 100 s horizon without logging (with
//! and without the curvature feed-forward), and with the CSV row formatting that `forcenav run`
//! does, and that formatting alone over 10⁵ stored rows (`format_1e5_rows`: divide by 10⁵
//! for the time per row).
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
    // Formatting alone: the first 10⁵ rows of the run, collected once, formatted per
    // iteration (30 numbers each, the mode; shortest round trip, as trajectory.csv).
    let mut rows: Vec<Row> = Vec::with_capacity(100_001);
    run(&full, &mut rows);
    rows.truncate(100_000);
    g.bench_function("format_1e5_rows", |b| {
        let mut line = String::with_capacity(512);
        b.iter(|| {
            let mut n = 0;
            for r in &rows {
                format_row(&mut line, r, 1e4);
                n += line.len();
            }
            n
        })
    });
    // The same with every number through `write!("{}")`, as format_row did before
    // record::csv::write_f64 (same bytes: asserted).
    g.bench_function("format_1e5_rows_display", |b| {
        let mut line = String::with_capacity(512);
        b.iter(|| {
            let mut n = 0;
            for r in &rows {
                format_row_display(&mut line, r, 1e4);
                n += line.len();
            }
            n
        })
    });
    let (mut a, mut b) = (String::new(), String::new());
    for r in rows.iter().step_by(97) {
        format_row(&mut a, r, 1e4);
        format_row_display(&mut b, r, 1e4);
        assert_eq!(a, b);
    }
    g.finish();
}

/// format_row as it was with `write!("{}")` per number.
fn format_row_display(s: &mut String, r: &Row, stiffness: f64) {
    use std::fmt::Write as _;
    s.clear();
    for (i, x) in r.numbers(stiffness).iter().enumerate() {
        let _ = match i {
            0 => write!(s, "{x}"),
            1 => write!(s, ",{},{x}", r.mode.as_str()),
            _ => write!(s, ",{x}"),
        };
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
