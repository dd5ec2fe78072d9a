//! Helpers shared by the command-line tests: the built binary, and a fresh directory per test.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The `forcenav` binary Cargo built for these tests.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_forcenav"))
}

/// Runs `forcenav ARGS` in `dir` to completion.
pub fn forcenav(args: &[&str], dir: &Path) -> Output {
    bin()
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the binary runs")
}

/// A new empty directory for test `name` of module `module`: every module shares the one test
/// process (and its pid), so the module is part of the name.
pub fn tmp(module: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("forcenav-{module}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A process's standard error, as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}
