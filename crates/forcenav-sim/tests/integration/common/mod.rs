//! Helpers shared by the integration tests.
#![allow(dead_code)]

use forcenav_sim::record::Row;
use forcenav_sim::scenario::{apply_overrides, builtin, ObstacleSpec};
use forcenav_sim::worldgen::{Family, GeneratedWorld};
use forcenav_sim::{run, Model, Outcome};
use std::collections::BTreeMap;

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

/// Every number an obstacle spec holds, in order (the generators' rounding checks).
pub fn numbers(o: &ObstacleSpec, out: &mut Vec<f64>) {
    match o {
        ObstacleSpec::Disk { center, radius } => out.extend([center[0], center[1], *radius]),
        ObstacleSpec::Capsule { a, b, radius } => out.extend([a[0], a[1], b[0], b[1], *radius]),
        ObstacleSpec::RoundedBox {
            center,
            half_extents,
            angle,
            radius,
        } => out.extend([
            center[0],
            center[1],
            half_extents[0],
            half_extents[1],
            *angle,
            *radius,
        ]),
        ObstacleSpec::Group { blend, members } => {
            out.push(*blend);
            for m in members {
                numbers(m, out);
            }
        }
    }
}

/// Prints the censuses' table and returns its rows: per family, the worlds drawn, how many are
/// reachable and the draws they took.
pub fn print_family_table(worlds: &[GeneratedWorld]) -> BTreeMap<Family, (u32, u32, u32)> {
    let mut rows = BTreeMap::new();
    for w in worlds {
        let e = rows.entry(w.family).or_insert((0u32, 0u32, 0u32));
        e.0 += 1;
        e.1 += u32::from(w.reachable);
        e.2 += w.attempts;
    }
    println!("| family | worlds | reachable | draws |");
    println!("|---|---|---|---|");
    for (f, (n, r, a)) in &rows {
        println!("| {f} | {n} | {r} | {a} |");
    }
    rows
}
