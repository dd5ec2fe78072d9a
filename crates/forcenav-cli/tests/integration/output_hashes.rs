//! Output hashes: the run record of every built-in scenario (`forcenav run <name>`, every row)
//! and of every run of `forcenav paper` must hash to the values in `tests/data/output-hashes.txt`.
//!
//! The file was written from unmodified main before the architecture refactoring (issue #8) and
//! pins behaviour: a refactoring that changes no arithmetic changes no byte. A change that
//! alters a hash on purpose updates the file in its own commit, naming the runs and why. This
//! test only reads the file; it never writes it.
//!
//! `summary.json` is hashed without its `"wall_time_s"` line, the only timing field; a paper
//! run's `stability.json` is stored gzipped (`stability.json.gz`) and its content hashed.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

use sha2::{Digest, Sha256};

const FILES: [&str; 4] = [
    "trajectory.csv",
    "events.csv",
    "stability.json",
    "summary.json",
];

fn expected() -> BTreeMap<String, String> {
    let text = include_str!("../data/output-hashes.txt");
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let (k, v) = l.split_once(' ').expect("`key hash` lines");
            (k.to_string(), v.trim().to_string())
        })
        .collect()
}

fn hash_file(path: &Path, name: &str) -> String {
    // The report's runs hold stability.json gzipped (report/ under 50 MB): the content is
    // hashed, so that its hash is the plain file's.
    let bytes = if !path.exists() && name == "stability.json" {
        forcenav_report::read_run_text(path)
            .unwrap_or_else(|e| panic!("{e}"))
            .into_bytes()
    } else {
        std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
    };
    let bytes = if name == "summary.json" {
        let text = String::from_utf8(bytes).expect("summary.json is UTF-8");
        let kept: String = text
            .split_inclusive('\n')
            .filter(|l| !l.trim_start().starts_with("\"wall_time_s\":"))
            .collect();
        assert!(
            kept.len() < text.len(),
            "{}: no wall_time_s line",
            path.display()
        );
        kept.into_bytes()
    } else {
        bytes
    };
    format!("{:x}", Sha256::digest(&bytes))
}

fn hash_run(dir: &Path, prefix: &str, got: &mut BTreeMap<String, String>) {
    for f in FILES {
        got.insert(format!("{prefix}/{f}"), hash_file(&dir.join(f), f));
    }
}

fn forcenav() -> Command {
    Command::new(env!("CARGO_BIN_EXE_forcenav"))
}

/// Compares and lists every mismatch (not only the first), so a deliberate change's commit can
/// name all the runs it alters.
fn compare(want: &BTreeMap<String, String>, got: &BTreeMap<String, String>, prefix: &str) {
    let want: BTreeMap<_, _> = want.iter().filter(|(k, _)| k.starts_with(prefix)).collect();
    let mut bad = Vec::new();
    for (k, v) in &want {
        match got.get(k.as_str()) {
            None => bad.push(format!("{k}: not produced")),
            Some(g) if g != *v => bad.push(format!("{k}: {g} (expected {v})")),
            _ => {}
        }
    }
    for k in got.keys() {
        if !want.contains_key(k) {
            bad.push(format!("{k}: produced but not in output-hashes.txt"));
        }
    }
    assert!(
        bad.is_empty(),
        "{} hash mismatch(es):\n{}",
        bad.len(),
        bad.join("\n")
    );
}

#[test]
fn builtin_runs_hash_as_recorded() {
    let want = expected();
    let list = forcenav().arg("list").output().unwrap();
    assert!(list.status.success());
    let names: Vec<String> = String::from_utf8(list.stdout)
        .unwrap()
        .lines()
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .collect();
    // The 18 planar built-ins and the 4 in space (fig05-3d, room-door-3d, shelf-3d, enclosed-3d).
    assert_eq!(names.len(), 22, "the 22 built-ins: {names:?}");
    let tmp = tempdir("runs");
    let mut got = BTreeMap::new();
    for n in &names {
        let dir = tmp.join(n);
        // fig08-noise-*mN end `horizon` (exit 1) by design; any other code is a failure.
        let st = forcenav()
            .args(["run", n, "--out"])
            .arg(&dir)
            .output()
            .unwrap();
        assert!(
            matches!(st.status.code(), Some(0) | Some(1)),
            "{n}: {}",
            String::from_utf8_lossy(&st.stderr)
        );
        hash_run(&dir, &format!("run/{n}"), &mut got);
        std::fs::remove_dir_all(&dir).unwrap();
    }
    compare(&want, &got, "run/");
}

#[test]
fn paper_runs_hash_as_recorded() {
    let want = expected();
    let tmp = tempdir("paper");
    let out = tmp.join("report");
    let st = forcenav()
        .args(["paper", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    // The console summary names the gain-map sweep (issue 12) and its wall time; its files
    // sit beside runs/ and are not hashed (runs.csv holds wall_s).
    let stdout = String::from_utf8_lossy(&st.stdout);
    assert!(
        stdout
            .lines()
            .any(|l| l.starts_with("gain map: 64 runs in ") && l.contains(" s (")),
        "{stdout}"
    );
    assert!(out.join("sweeps/gain-map/summary.json").is_file());
    let mut got = BTreeMap::new();
    for e in std::fs::read_dir(out.join("runs")).unwrap() {
        let e = e.unwrap();
        let name = e.file_name().to_string_lossy().to_string();
        hash_run(&e.path(), &format!("paper/{name}"), &mut got);
    }
    std::fs::remove_dir_all(&tmp).unwrap();
    compare(&want, &got, "paper/");
}

/// A fresh directory under the target directory's temporary folder.
fn tempdir(what: &str) -> std::path::PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("output-hashes-{what}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}
