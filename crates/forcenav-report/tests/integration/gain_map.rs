//! The report's gain-map section (issue 12, "What it must show" 1): `write_report` runs
//! `examples/sweeps/gain-map.toml` into `sweeps/gain-map/`, draws its two heat maps, and
//! writes a paragraph whose counts agree with the sweep's own files; the sweep's files are
//! identical apart from runs.csv's `wall_s` whatever the thread count.
//!
//! No model is passed (the sections of the runs are then left out or empty), so that only
//! the sweep runs.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use forcenav_lab::sweep::Build;
use forcenav_report::paper::{write_report, Written};

fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("gain-map-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn build() -> Build {
    Build {
        version: "test".into(),
        commit: "test".into(),
    }
}

fn report(dir: &Path, threads: usize) -> Written {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(|| write_report(&[], &build(), dir))
        .unwrap()
}

/// runs.csv as (header, rows), each row split on commas (no field holds a comma).
fn csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text
        .lines()
        .map(|l| l.split(',').map(str::to_string).collect());
    let header: Vec<String> = lines.next().unwrap();
    (header, lines.collect())
}

#[test]
fn paper_runs_the_gain_map_and_describes_it_from_its_files() {
    let root = scratch("report");
    let (a, b) = (root.join("a"), root.join("b"));
    let wa = report(&a, 2);
    let wb = report(&b, 1);
    assert_eq!((wa.gain_map_runs, wb.gain_map_runs), (64, 64));
    assert!(wa.gain_map_wall_s > 0.0 && wb.gain_map_wall_s > 0.0);

    // Only the sweep's three files: no lock file (it holds a PID), no per-run directories.
    let sweep = a.join("sweeps/gain-map");
    let names: BTreeSet<String> = std::fs::read_dir(&sweep)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        ["runs.csv", "summary.json", "sweep.json"]
            .map(String::from)
            .into()
    );

    // Identical apart from wall_s on 2 and 1 threads.
    for f in ["sweep.json", "summary.json"] {
        assert_eq!(
            std::fs::read(sweep.join(f)).unwrap(),
            std::fs::read(b.join("sweeps/gain-map").join(f)).unwrap(),
            "{f} differs between 2 threads and 1"
        );
    }
    let (header, rows) = csv(&sweep.join("runs.csv"));
    let (header_b, rows_b) = csv(&b.join("sweeps/gain-map/runs.csv"));
    assert_eq!(header, header_b);
    let wall = header.iter().position(|h| h == "wall_s").unwrap();
    assert_eq!(rows.len(), 64);
    let drop_wall = |r: &[String]| -> Vec<String> {
        r.iter()
            .enumerate()
            .filter(|&(k, _)| k != wall)
            .map(|(_, v)| v.clone())
            .collect()
    };
    for (ra, rb) in rows.iter().zip(&rows_b) {
        assert_eq!(drop_wall(ra), drop_wall(rb));
    }
    let md = std::fs::read_to_string(a.join("report.md")).unwrap();
    assert_eq!(md, std::fs::read_to_string(b.join("report.md")).unwrap());

    // The paragraph's counts, recomputed here from runs.csv: grid points meeting (23)
    // K_F > K_I + K_D/K (fig05's K_D = 30 1/s, K = 1e4 N/m), and those whose run kept
    // contact (converged, or every episode ended by the guard).
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (ki, kf, term, ep, guard) = (
        col("controller.k_i"),
        col("controller.k_f"),
        col("termination"),
        col("episodes"),
        col("guard_exits"),
    );
    let f = |r: &Vec<String>, k: usize| r[k].parse::<f64>().unwrap();
    let meets = |r: &Vec<String>| f(r, kf) > f(r, ki) + 30.0 / 1e4;
    let keeps =
        |r: &Vec<String>| r[term] == "converged" || (f(r, ep) > 0.0 && f(r, guard) == f(r, ep));
    let n_meet = rows.iter().filter(|r| meets(r)).count();
    let keep_meet = rows.iter().filter(|r| meets(r) && keeps(r)).count();
    let keep_brk = rows.iter().filter(|r| !meets(r) && keeps(r)).count();
    let sec = &md[md
        .find("## Gain map of the literal law")
        .expect("the section")..];
    assert!(
        sec.contains(&format!(
            "{n_meet} of the 64 grid points meet it (above the line), {} break it",
            64 - n_meet
        )),
        "{sec}"
    );
    let keep = keep_meet + keep_brk;
    let expected = if keep == 0 {
        "keeps contact **nowhere** on this grid".to_string()
    } else if keep_meet == n_meet && keep_brk == 0 {
        "keeps contact exactly where (23) holds".to_string()
    } else if keep == 64 {
        "keeps contact at every one of the 64 points".to_string()
    } else {
        format!("keeps contact at {keep} of the 64 points: {keep_meet} of the {n_meet} meeting")
    };
    assert!(sec.contains(&expected), "expected «{expected}» in {sec}");
    // Both heat maps are drawn and placed in the section, and inline in index.html.
    for m in ["heatmap-spurious", "heatmap-termination"] {
        let png = a.join("figures/gain-map").join(format!("{m}.png"));
        let img = image::open(&png).unwrap().to_rgb8();
        assert!(img.width() > 400 && img.height() > 300, "{}", png.display());
        assert!(
            sec.contains(&format!("(figures/gain-map/{m}.png)")),
            "{sec}"
        );
        let svg = std::fs::read_to_string(png.with_extension("svg")).unwrap();
        assert!(svg.contains("(23) K_F = K_I + 0.003"), "{m}: no (23) line");
    }
    let html = std::fs::read_to_string(a.join("index.html")).unwrap();
    assert!(html.contains("Gain map of the literal law"));
    std::fs::remove_dir_all(&root).unwrap();
}
