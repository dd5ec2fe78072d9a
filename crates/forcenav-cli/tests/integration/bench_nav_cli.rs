//! Issue 13, `forcenav bench-nav`: the five controllers on the canonical worlds and 3 random
//! worlds give the same files on 1 and 2 threads; the table agrees with runs.csv recomputed
//! here (successes, Wilson interval, contact_lost share); every failure's scenario file
//! replays with `forcenav run` to the termination runs.csv records; the oracle baseline is
//! marked; bad input is refused without writing anything.
use crate::common::{self, forcenav};
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    common::tmp("bench", name)
}

fn read(p: PathBuf) -> String {
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The fields of one CSV line (RFC 4180 quoting, as the csv crate writes it).
fn fields(line: &str) -> Vec<String> {
    let mut out = vec![String::new()];
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                chars.next();
                out.last_mut().unwrap().push('"');
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(String::new()),
            (c, _) => out.last_mut().unwrap().push(c),
        }
    }
    out
}

/// Rows of a CSV file (no field holds a newline) as maps from the header's names.
fn csv(text: &str) -> Vec<std::collections::HashMap<String, String>> {
    let mut lines = text.lines();
    let h = fields(lines.next().expect("a header"));
    lines
        .map(|l| h.iter().cloned().zip(fields(l)).collect())
        .collect()
}

#[test]
fn three_worlds_same_files_on_one_and_two_threads_table_from_runs_failures_replay() {
    let d = tmp("three");
    for (threads, out) in [("2", "a"), ("1", "b")] {
        let o = forcenav(
            &[
                "bench-nav",
                "--worlds",
                "3",
                "--seed",
                "1",
                "--threads",
                threads,
                "--out",
                out,
            ],
            &d,
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    for f in ["table.csv", "table.md", "runs.csv", "worlds.csv"] {
        assert_eq!(read(d.join("a").join(f)), read(d.join("b").join(f)), "{f}");
    }
    for f in ["bench-nav.svg", "bench-nav.png"] {
        assert!(d.join("a").join(f).exists(), "{f}");
    }
    let runs = csv(&read(d.join("a/runs.csv")));
    // 4 canonical + 3 generated worlds, 5 controllers each.
    assert_eq!(runs.len(), 7 * 5);
    let table = csv(&read(d.join("a/table.csv")));
    assert_eq!(table.len(), 2 * 5);
    for row in &table {
        let canonical = row["group"] == "canonical";
        let mine: Vec<_> = runs
            .iter()
            .filter(|r| {
                r["controller"] == row["controller"] && (r["family"] == "canonical") == canonical
            })
            .collect();
        assert_eq!(row["runs"], mine.len().to_string());
        let ok = mine.iter().filter(|r| r["success"] == "true").count();
        assert_eq!(row["successes"], ok.to_string());
        // Success is converged on reachable worlds, unreachable on the others.
        for r in &mine {
            let want = if r["reachable"] == "true" {
                "converged"
            } else {
                "unreachable"
            };
            assert_eq!(r["success"] == "true", r["termination"] == want, "{r:?}");
        }
        let w =
            forcenav_lab::sweep::stats::wilson(ok as u64, mine.len() as u64, 1.959_963_984_540_054);
        assert_eq!(row["wilson_lo"], w[0].to_string());
        assert_eq!(row["wilson_hi"], w[1].to_string());
        let episodes: usize = mine
            .iter()
            .map(|r| r["episodes"].parse::<usize>().unwrap())
            .sum();
        let lost: usize = mine
            .iter()
            .map(|r| r["contact_lost"].parse::<usize>().unwrap())
            .sum();
        assert_eq!(row["episodes"], episodes.to_string());
        assert_eq!(row["contact_lost"], lost.to_string());
        assert!(row["set"].contains("--set "), "{row:?}");
    }
    let md = read(d.join("a/table.md"));
    assert!(md.contains("potential-field (oracle)"));
    // The canonical worlds: the paper-robust preset converges on each (docs/scenarios.md).
    for r in runs
        .iter()
        .filter(|r| r["family"] == "canonical" && r["controller"] == "paper-robust")
    {
        assert_eq!(r["termination"], "converged", "{r:?}");
    }
    // Every failure is written, and one of them replays to the same termination.
    let failing: Vec<_> = runs.iter().filter(|r| r["success"] == "false").collect();
    for r in &failing {
        let p = d
            .join("a/failures")
            .join(&r["controller"])
            .join(format!("{}.toml", r["world"]));
        assert!(p.exists(), "{}", p.display());
    }
    if let Some(r) = failing.iter().find(|r| r["controller"] != "paper-literal") {
        let p = format!("a/failures/{}/{}.toml", r["controller"], r["world"]);
        let o = forcenav(&["run", &p, "--out", "replay"], &d);
        let s = read(d.join("replay/summary.json"));
        assert!(
            s.contains(&format!("\"termination\": \"{}\"", r["termination"])),
            "{p}: {}",
            String::from_utf8_lossy(&o.stdout)
        );
    }
}

#[test]
fn zero_threads_is_refused_and_nothing_is_written() {
    let d = tmp("zero");
    let o = forcenav(
        &["bench-nav", "--worlds", "1", "--threads", "0", "--out", "x"],
        &d,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--threads"));
    assert!(!d.join("x").exists());
}

/// Issue 16 item 7, `forcenav bench-nav --robot arm`: the five arm configurations on the four
/// canonical arm worlds and 3 worlds of the `arm` mix. The table agrees with runs.csv
/// recomputed here (successes, Wilson interval, each named end, the runs that broke a limit
/// without ending `unsafe`, the peaks' medians and maxima); with the limits on no run breaks
/// a limit without ending `unsafe`; every run that did not succeed says why; the canonical
/// worlds converge under `paper-robust` and the new defaults with tip sensing; a failure's
/// scenario file replays to the termination runs.csv records.
#[test]
fn arm_three_worlds_table_from_runs_limits_hold_failures_replay() {
    let d = tmp("arm");
    let o = forcenav(
        &[
            "bench-nav",
            "--robot",
            "arm",
            "--worlds",
            "3",
            "--seed",
            "1",
            "--threads",
            "2",
            "--out",
            "a",
        ],
        &d,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let runs = csv(&read(d.join("a/runs.csv")));
    // 4 canonical + 3 generated worlds, 5 configurations each.
    assert_eq!(runs.len(), 7 * 5);
    let worlds = csv(&read(d.join("a/worlds.csv")));
    assert_eq!(worlds.len(), 7);
    assert_eq!(
        worlds.iter().filter(|w| w["family"] == "canonical").count(),
        4
    );
    let table = csv(&read(d.join("a/table.csv")));
    assert_eq!(table.len(), 2 * 5);
    let f = |r: &std::collections::HashMap<String, String>, k: &str| -> f64 {
        r[k].parse::<f64>()
            .unwrap_or_else(|e| panic!("{k} = {:?}: {e}", r[k]))
    };
    for row in &table {
        let canonical = row["group"] == "canonical";
        let mine: Vec<_> = runs
            .iter()
            .filter(|r| {
                r["configuration"] == row["configuration"]
                    && (r["family"] == "canonical") == canonical
            })
            .collect();
        assert_eq!(row["runs"], mine.len().to_string());
        let ok = mine.iter().filter(|r| r["success"] == "true").count();
        assert_eq!(row["successes"], ok.to_string());
        let w =
            forcenav_lab::sweep::stats::wilson(ok as u64, mine.len() as u64, 1.959_963_984_540_054);
        assert_eq!(row["wilson_lo"], w[0].to_string());
        assert_eq!(row["wilson_hi"], w[1].to_string());
        for end in ["diverged", "unsafe", "stalled", "unreachable", "horizon"] {
            let n = mine.iter().filter(|r| r["termination"] == end).count();
            assert_eq!(row[end], n.to_string(), "{end}: {row:?}");
        }
        let broke = mine
            .iter()
            .filter(|r| !r["broken"].is_empty() && r["termination"] != "unsafe")
            .count();
        assert_eq!(row["broke_limit_without_unsafe"], broke.to_string());
        let enforced = mine
            .iter()
            .filter(|r| r["limits_enforced"] == "true")
            .count();
        assert_eq!(row["limits_enforced_runs"], enforced.to_string());
        // Limits on: a broken limit ends the run unsafe (issue 16, must-show 1).
        if row["set"].contains("robot.arm.limits=true") {
            assert_eq!(enforced, mine.len(), "{row:?}");
            assert_eq!(row["broke_limit_without_unsafe"], "0", "{row:?}");
        }
        for (col, max_col) in [
            ("peak_joint_rate_rad_s", "max_peak_joint_rate_rad_s"),
            ("peak_torque_nm", "max_peak_torque_nm"),
            ("peak_tip_force_n", "max_peak_tip_force_n"),
            ("max_link_penetration_m", "max_link_penetration_m"),
        ] {
            let mut xs: Vec<f64> = mine.iter().map(|r| f(r, col)).collect();
            xs.sort_by(f64::total_cmp);
            let max = xs.last().copied().unwrap();
            assert_eq!(f(row, max_col), max, "{max_col}");
            let median_col = max_col.replacen("max_", "median_", 1);
            let median = forcenav_lab::sweep::stats::quantile(&xs, 0.5);
            assert_eq!(f(row, &median_col), median, "{median_col}");
        }
        assert!(row["set"].contains("--set controller.preset="), "{row:?}");
    }
    for r in &runs {
        // Success is converged on reachable worlds, unreachable on the others.
        let want = if r["reachable"] == "true" {
            "converged"
        } else {
            "unreachable"
        };
        assert_eq!(r["success"] == "true", r["termination"] == want, "{r:?}");
        // The tip force column of the mobile table is the safety record's.
        assert_eq!(r["peak_force_n"], r["peak_tip_force_n"], "{r:?}");
        assert!(!r["termination_detail"].is_empty(), "{r:?}");
        assert_ne!(r["termination"], "diverged", "{r:?}");
    }
    for r in runs.iter().filter(|r| {
        r["family"] == "canonical"
            && ["paper-robust", "tip", "tip+torque"].contains(&r["configuration"].as_str())
    }) {
        assert_eq!(r["termination"], "converged", "{r:?}");
    }
    let md = read(d.join("a/table.md"));
    for c in [
        "paper-robust",
        "tip",
        "tip+torque",
        "tip-no-limits",
        "tip+torque-no-limits",
    ] {
        assert!(md.contains(&format!("| canonical | {c} |")), "{c}");
        assert!(md.contains(&format!("| generated | {c} |")), "{c}");
    }
    assert!(md.contains("broke a limit without `unsafe`"));
    // The must-show list has one line per configuration with the limits on.
    assert!(md.contains("| tip | holds: 0 |") || md.contains("| tip | **fails**: "));
    assert!(md.contains("| tip+torque | "));
    assert!(!md.contains("| tip-no-limits | holds"));
    // Every failure is written, and one replays to the same termination.
    let failing: Vec<_> = runs.iter().filter(|r| r["success"] == "false").collect();
    for r in &failing {
        let p = d
            .join("a/failures")
            .join(&r["configuration"])
            .join(format!("{}.toml", r["world"]));
        assert!(p.exists(), "{}", p.display());
    }
    if let Some(r) = failing.first() {
        let p = format!("a/failures/{}/{}.toml", r["configuration"], r["world"]);
        let o = forcenav(&["run", &p, "--out", "replay"], &d);
        let s = read(d.join("replay/summary.json"));
        assert!(
            s.contains(&format!("\"termination\": \"{}\"", r["termination"])),
            "{p}: {}",
            String::from_utf8_lossy(&o.stdout)
        );
    }
}
