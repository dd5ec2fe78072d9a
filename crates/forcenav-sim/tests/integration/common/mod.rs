//! Helpers shared by the integration tests.
#![allow(dead_code)]

use forcenav_sim::record::Row;
use forcenav_sim::scenario::{apply_overrides, builtin};

use forcenav_sim::{run, Model, Outcome};

/// Compiles built-in scenario `name` with `--set` style overrides.
pub fn model(name: &str, set: &[&str]) -> Model {
    let src = builtin(name).unwrap_or_else(|| panic!("no built-in {name}"));
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    apply_overrides(src, &set).unwrap().compile().unwrap()
}

/// Runs a model and collects its rows.
pub fn run_rows(m: &Model) -> (Outcome, Vec<Row>) {
    let mut rows = Vec::new();
    let out = run(m, &mut rows);
    (out, rows)
}

/// Episodes as (first contact row, first free row after it) index pairs, from the mode column.
pub fn episodes(rows: &[Row]) -> Vec<(usize, Option<usize>)> {
    use forcenav_control::Mode;
    let mut eps = Vec::new();
    let mut cur = None;
    for (i, r) in rows.iter().enumerate() {
        match (r.mode, cur) {
            (Mode::Contact, None) => cur = Some(i),
            (Mode::Free, Some(h)) => {
                eps.push((h, Some(i)));
                cur = None;
            }
            _ => {}
        }
    }
    if let Some(h) = cur {
        eps.push((h, None));
    }
    eps
}

/// Median of |f − f_d| over the second half of an episode.
pub fn median_force_error(rows: &[Row], h: usize, e: usize, f_d: f64) -> f64 {
    let mut v: Vec<f64> = rows[(h + e) / 2..e]
        .iter()
        .map(|r| (r.f.norm() - f_d).abs())
        .collect();
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}
