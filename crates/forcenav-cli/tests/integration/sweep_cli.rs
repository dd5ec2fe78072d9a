//! `forcenav sweep` and `sweep-merge` as a user runs them: runs.csv identical (apart from
//! wall_s) across --threads and --shard, resume after SIGKILL losing no finished run, SIGTERM
//! keeping the journal and removing the unfinished kept runs' temporaries, errors with the
//! sweep file's line, a changed sweep file refused, missing indices reported. Sweeps are
//! tiny (horizons of a few seconds).

use crate::common::{self, bin, forcenav, stderr};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn tmp(name: &str) -> PathBuf {
    common::tmp("sweepcli", name)
}

/// runs.csv's lines without the last column (wall_s).
fn without_wall(p: &Path) -> Vec<String> {
    std::fs::read_to_string(p)
        .unwrap()
        .lines()
        .map(|l| l.rsplit_once(',').unwrap().0.to_string())
        .collect()
}

/// 3 × 2 points of fig05 for 2 s.
const SMALL: &str = r#"base = "fig05-disk-pi"
[set]
"sim.horizon" = 2.0
[grid]
"controller.k_i" = [0.01, 0.02, 0.04]
"controller.k_f" = [0.05, 0.1]
"#;

/// 40 points of fig05 for 30 s each: long enough at one thread to be interrupted midway.
const LONG: &str = r#"base = "fig05-disk-pi"
[set]
"sim.horizon" = 30.0
[grid]
"controller.k_i" = [0.01, 0.015, 0.02, 0.03, 0.04]
"controller.k_f" = [0.05, 0.06, 0.07, 0.08, 0.09, 0.1, 0.11, 0.12]
"#;

#[test]
fn runs_csv_is_identical_across_threads_and_shards() {
    let d = tmp("determinism");
    std::fs::write(d.join("small.toml"), SMALL).unwrap();
    for (out, threads) in [("t1", "1"), ("t2", "2")] {
        let o = forcenav(
            &["sweep", "small.toml", "--out", out, "--threads", threads],
            &d,
        );
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    }
    let a = without_wall(&d.join("t1/runs.csv"));
    assert_eq!(a.len(), 7);
    assert_eq!(a, without_wall(&d.join("t2/runs.csv")));
    for i in 0..3 {
        let o = forcenav(
            &[
                "sweep",
                "small.toml",
                "--out",
                &format!("s{i}"),
                "--shard",
                &format!("{i}/3"),
            ],
            &d,
        );
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        assert!(!d.join(format!("s{i}/summary.json")).exists());
    }
    let o = forcenav(&["sweep-merge", "all", "s0", "s1", "s2"], &d);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(a, without_wall(&d.join("all/runs.csv")));
    let s1 = std::fs::read(d.join("t1/summary.json")).unwrap();
    assert_eq!(s1, std::fs::read(d.join("all/summary.json")).unwrap());
    // A two-key grid gets its heat maps, as SVG and PNG.
    for f in ["heatmap-spurious", "heatmap-termination"] {
        for ext in ["svg", "png"] {
            assert!(d.join(format!("t1/{f}.{ext}")).is_file(), "{f}.{ext}");
            assert!(
                d.join(format!("all/{f}.{ext}")).is_file(),
                "merged {f}.{ext}"
            );
        }
    }
    let svg = std::fs::read_to_string(d.join("t1/heatmap-spurious.svg")).unwrap();
    assert!(
        svg.contains("(23) K_F = K_I + 0.003"),
        "the (23) boundary is drawn"
    );
}

/// Waits until `dir/runs.csv` holds at least `n` rows (header excluded).
fn wait_rows(dir: &Path, n: usize, child: &mut Child) {
    let t0 = Instant::now();
    loop {
        let rows = std::fs::read_to_string(dir.join("runs.csv"))
            .map(|t| t.lines().count().saturating_sub(1))
            .unwrap_or(0);
        if rows >= n {
            return;
        }
        if let Some(s) = child.try_wait().unwrap() {
            panic!("the sweep ended ({s}) before {n} rows");
        }
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "no {n} rows in 60 s"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
}

fn start(d: &Path, out: &str, extra: &[&str]) -> Child {
    bin()
        .args(["sweep", "long.toml", "--out", out, "--threads", "1"])
        .args(extra)
        .current_dir(d)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary starts")
}

#[test]
fn resume_after_sigkill_loses_no_finished_run() {
    let d = tmp("sigkill");
    std::fs::write(d.join("long.toml"), LONG).unwrap();
    let o = forcenav(&["sweep", "long.toml", "--out", "reference"], &d);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let reference = without_wall(&d.join("reference/runs.csv"));
    assert_eq!(reference.len(), 41);

    let mut child = start(&d, "out", &[]);
    wait_rows(&d.join("out"), 3, &mut child);
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let text = std::fs::read_to_string(d.join("out/runs.csv")).unwrap();
    // Every complete line written before the kill.
    let complete = &text[..text.rfind('\n').unwrap() + 1];
    let before: Vec<String> = complete
        .lines()
        .skip(1)
        .map(|l| l.rsplit_once(',').unwrap().0.to_string())
        .collect();
    assert!(
        before.len() >= 3 && before.len() < 40,
        "{} rows",
        before.len()
    );
    assert!(!d.join("out/summary.json").exists());

    let o = forcenav(&["sweep", "long.toml", "--out", "out", "--resume"], &d);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains(&format!("{} already done", before.len())),
        "{out}"
    );
    let after = without_wall(&d.join("out/runs.csv"));
    assert_eq!(after, reference);
    for row in &before {
        assert!(after.contains(row), "lost {row}");
    }
    assert_eq!(
        std::fs::read(d.join("reference/summary.json")).unwrap(),
        std::fs::read(d.join("out/summary.json")).unwrap()
    );
}

#[test]
fn sigterm_keeps_the_journal_and_removes_unfinished_kept_runs() {
    let d = tmp("sigterm");
    std::fs::write(d.join("long.toml"), LONG).unwrap();
    let mut child = start(&d, "out", &["--keep-runs", "--every", "1000"]);
    wait_rows(&d.join("out"), 2, &mut child);
    let k = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(k.success());
    let o = child.wait_with_output().unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(130), "{err}");
    let text = std::fs::read_to_string(d.join("out/runs.csv")).unwrap();
    assert!(text.ends_with('\n'), "runs.csv ends in a whole line");
    let rows = text.lines().count() - 1;
    assert!(
        err.contains(&format!("{rows} of 40 runs finished")),
        "{rows} rows: {err}"
    );
    // Each finished run's directory is complete; no temporary is left.
    let mut dirs: Vec<String> = std::fs::read_dir(d.join("out/runs"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    dirs.sort();
    assert!(dirs.iter().all(|n| !n.starts_with('.')), "{dirs:?}");
    assert!(dirs.len() >= rows, "{dirs:?} for {rows} rows");
    for n in &dirs {
        assert!(d.join("out/runs").join(n).join("summary.json").is_file());
    }
}

#[test]
fn sweep_file_errors_name_the_line_and_the_key() {
    let d = tmp("errors");
    std::fs::write(
        d.join("typo.toml"),
        "base = \"fig05-disk-pi\"\n[grid]\n\"world.obstacles[0].radus\" = [0.02, 0.03]\n",
    )
    .unwrap();
    let o = forcenav(&["sweep", "typo.toml", "--out", "o"], &d);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("did you mean `radius`") && e.contains("line 3"),
        "{e}"
    );
    assert!(!d.join("o").exists(), "nothing written");
    std::fs::write(d.join("bad.toml"), "base = \"fig05-disk-pi\"\nseedz = 1\n").unwrap();
    let o = forcenav(&["sweep", "bad.toml"], &d);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("line 2") && e.contains("seedz"), "{e}");
    let o = forcenav(&["sweep", "bad.toml", "--shard", "4/4"], &d);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("below N"), "{}", stderr(&o));
}

#[test]
fn resume_refuses_a_changed_sweep_file_and_merge_reports_missing_runs() {
    let d = tmp("changed");
    std::fs::write(d.join("small.toml"), SMALL).unwrap();
    let o = forcenav(
        &["sweep", "small.toml", "--out", "s0", "--shard", "0/2"],
        &d,
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = forcenav(&["sweep-merge", "m", "s0"], &d);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("missing 3 runs: 1, 3, 5"),
        "{}",
        stderr(&o)
    );
    std::fs::write(d.join("small.toml"), SMALL.replace("2.0", "3.0")).unwrap();
    let o = forcenav(
        &[
            "sweep",
            "small.toml",
            "--out",
            "s0",
            "--shard",
            "0/2",
            "--resume",
        ],
        &d,
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("different sweep"), "{}", stderr(&o));
    let o = forcenav(
        &["sweep", "small.toml", "--out", "s1", "--shard", "1/2"],
        &d,
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = forcenav(&["sweep-merge", "m2", "s0", "s1"], &d);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("different sweeps"), "{}", stderr(&o));
}
