//! Helpers shared by the integration tests of forcenav-lab.

use forcenav_lab::worldgen::{Family, GeneratedWorld};
use forcenav_sim::scenario::ObstacleSpec;
use std::collections::BTreeMap;

/// Every number an obstacle spec holds, in order (the generators' rounding checks).
pub fn numbers(o: &ObstacleSpec, out: &mut Vec<f64>) {
    match o {
        ObstacleSpec::Disk { center, radius } => out.extend([center[0], center[1], *radius]),
        ObstacleSpec::Sphere { center, radius } => {
            out.extend(center);
            out.push(*radius);
        }
        ObstacleSpec::Box {
            center,
            half_extents,
            rounding,
            rpy,
        } => {
            out.extend(center.iter().chain(half_extents).chain(rpy));
            out.push(*rounding);
        }
        ObstacleSpec::Capsule { a, b, radius } => {
            out.extend(a.iter().chain(b));
            out.push(*radius);
        }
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
