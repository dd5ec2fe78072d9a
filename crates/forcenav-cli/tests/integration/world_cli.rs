//! Issue 12, random worlds: `forcenav world random` writes a scenario file that is the same
//! for the same seed, that `validate --strict` and `run` accept, and refuses bad input
//! without writing anything.
use std::path::{Path, PathBuf};

use crate::common::{self, forcenav};
use forcenav_lab::worldgen::{family, world_seed, Family, Mix};

fn tmp(name: &str) -> PathBuf {
    common::tmp("world", name)
}

fn random(dir: &Path, seed: &str, extra: &[&str], out: &str) -> String {
    let mut args = vec!["world", "random", "--seed", seed, "--out", out];
    args.extend_from_slice(extra);
    let o = forcenav(&args, dir);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    std::fs::read_to_string(dir.join(out)).unwrap()
}

/// The file without its comment header.
fn body(s: &str) -> &str {
    &s[s.find("\nname = ").expect("a name key") + 1..]
}

#[test]
fn same_seed_same_bytes_and_index_picks_the_sweeps_world() {
    let d = tmp("same");
    let a = random(&d, "7", &[], "a.toml");
    let b = random(&d, "7", &[], "b.toml");
    assert_eq!(a, b);
    let c = random(&d, "8", &[], "c.toml");
    assert_ne!(body(&a), body(&c));
    // --index I is world I of the sweep: the world seed world_seed(S, I), stated in the header.
    let i = random(&d, "7", &["--index", "3"], "i.toml");
    let ws = world_seed(7, 3).to_string();
    let direct = random(&d, &ws, &["--mix", "default"], "direct.toml");
    assert_eq!(body(&i), body(&direct));
    assert!(i.contains("world 3 of a sweep whose [worlds] block has seed = 7"));
    assert!(a.starts_with("# Random world, worldgen v1, world seed 7: family "));
    assert!(a.contains("# goal reachable: "));
}

#[test]
fn generated_files_validate_strictly_and_runs_terminate() {
    let d = tmp("run");
    // One world of each family (the first seeds that draw it), so every family's file is run.
    let mut files = Vec::new();
    for f in Family::ALL {
        let seed = (0u64..)
            .find(|&s| family(s, Mix::Default) == f)
            .unwrap()
            .to_string();
        let name = format!("{f}.toml");
        let text = random(&d, &seed, &[], &name);
        assert!(text.contains(&format!("family {f}")));
        files.push(name);
    }
    let mut args = vec!["validate", "--strict"];
    args.extend(files.iter().map(String::as_str));
    let o = forcenav(&args, &d);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in &files {
        let out = format!("run-{f}");
        let o = forcenav(
            &[
                "run",
                f,
                "--out",
                &out,
                "--every",
                "100",
                "--set",
                "sim.horizon=20",
            ],
            &d,
        );
        // 0: converged, 1: another termination; anything else is a failure.
        assert!(
            matches!(o.status.code(), Some(0 | 1)),
            "{f}: {:?} {}",
            o.status,
            String::from_utf8_lossy(&o.stderr)
        );
        let summary = std::fs::read_to_string(d.join(&out).join("summary.json")).unwrap();
        assert!(summary.contains("\"termination\""));
    }
}

#[test]
fn bad_input_is_refused_and_nothing_is_written() {
    let d = tmp("bad");
    let o = forcenav(
        &[
            "world", "random", "--seed", "1", "--mix", "bogus", "--out", "x.toml",
        ],
        &d,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown mix (known: default, arm, 3d)"));
    assert!(!d.join("x.toml").exists());
    // An existing file is kept unless --force.
    std::fs::write(d.join("mine.toml"), "hand-written").unwrap();
    let o = forcenav(
        &["world", "random", "--seed", "1", "--out", "mine.toml"],
        &d,
    );
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        std::fs::read_to_string(d.join("mine.toml")).unwrap(),
        "hand-written"
    );
    let o = forcenav(
        &[
            "world",
            "random",
            "--seed",
            "1",
            "--out",
            "mine.toml",
            "--force",
        ],
        &d,
    );
    assert!(o.status.success());
    // A missing seed is a usage error.
    let o = forcenav(&["world", "random", "--out", "y.toml"], &d);
    assert_eq!(o.status.code(), Some(2));
    // Nothing but the files asked for: no temporaries left.
    let names: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(names, ["mine.toml"]);
}
