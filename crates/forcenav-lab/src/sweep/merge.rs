//! `sweep-merge OUT DIR...`: the shards of one sweep into one directory — refused when their
//! sweep hashes or forcenav builds (version and commit) differ, runs.csv rewritten in index
//! order, summary.json when every index is present, and the missing indices reported.
//!
//! What it is not: it runs nothing; run the missing indices with `forcenav sweep --resume`
//! on the shard that lacks them.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

use super::execute::{finish_dir, load_meta, lock_dir, write_meta};
use super::journal::{self, same_apart_from_wall, Rows};
use super::{io_err, SweepError};

/// What [`merge`] wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct MergeReport {
    /// Runs in the merged runs.csv.
    pub runs: u64,
    /// Runs in the whole sweep.
    pub total: u64,
    /// Indices no shard had, increasing.
    pub missing: Vec<u64>,
    /// Whether summary.json was written (nothing missing).
    pub summary_written: bool,
    /// Runs per termination.
    pub terminations: Vec<(String, u64)>,
}

/// Merges the sweep directories `dirs` into `out`.
pub fn merge(out: &Path, dirs: &[PathBuf]) -> Result<MergeReport, SweepError> {
    let Some(first) = dirs.first() else {
        return Err(SweepError::Directory {
            dir: out.to_path_buf(),
            message: "no directory to merge".into(),
        });
    };
    let meta0 = load_meta(first)?;
    let mut merged = Rows::default();
    let mut from: BTreeMap<u64, &PathBuf> = BTreeMap::new();
    for d in dirs {
        let m = load_meta(d)?;
        let mismatch = |message: String| SweepError::Mismatch {
            a: first.clone(),
            b: d.clone(),
            message,
        };
        if m.sweep_hash != meta0.sweep_hash {
            return Err(mismatch(format!(
                "they are shards of different sweeps (sweep hash {} ≠ {}: the sweep file or its base scenario differs)",
                short(&meta0.sweep_hash),
                short(&m.sweep_hash)
            )));
        }
        if m.build != meta0.build {
            return Err(mismatch(format!(
                "they were run by different forcenav builds ({} commit {} ≠ {} commit {})",
                meta0.build.version, meta0.build.commit, m.build.version, m.build.commit
            )));
        }
        let runs = d.join("runs.csv");
        let rows = journal::read(&runs)?;
        if merged.header.is_empty() {
            merged.header = rows.header.clone();
        } else if rows.header != merged.header {
            return Err(mismatch("their runs.csv headers differ".into()));
        }
        for (i, r) in rows.rows {
            if i >= meta0.total_runs {
                return Err(SweepError::Journal {
                    path: runs.clone(),
                    line: 0,
                    message: format!("run {i} is beyond the sweep's {} runs", meta0.total_runs),
                });
            }
            match merged.rows.get(&i) {
                Some(prev) if !same_apart_from_wall(prev, &r) => {
                    return Err(SweepError::Mismatch {
                        a: from[&i].clone(),
                        b: d.clone(),
                        message: format!("run {i} has different results in the two"),
                    })
                }
                Some(_) => {}
                None => {
                    from.insert(i, d);
                    merged.rows.insert(i, r);
                }
            }
        }
    }
    if out.join("sweep.json").exists() {
        let m = load_meta(out)?;
        if m.sweep_hash != meta0.sweep_hash {
            return Err(SweepError::Directory {
                dir: out.to_path_buf(),
                message: "holds a different sweep; choose another output directory".into(),
            });
        }
    } else if out.exists()
        && fs::read_dir(out)
            .map_err(io_err(out))?
            .any(|e| e.map(|e| e.file_name() != ".sweep.lock").unwrap_or(true))
    {
        return Err(SweepError::Directory {
            dir: out.to_path_buf(),
            message: "exists and is not a sweep directory (no sweep.json)".into(),
        });
    }
    fs::create_dir_all(out).map_err(io_err(out))?;
    let _lock = lock_dir(out)?;
    let mut meta = meta0.clone();
    meta.shard = None;
    write_meta(out, &meta)?;
    let missing: Vec<u64> = (0..meta.total_runs)
        .filter(|i| !merged.rows.contains_key(i))
        .collect();
    if !missing.is_empty() {
        // An incomplete merge has no summary: remove a stale one.
        let s = out.join("summary.json");
        if s.exists() {
            fs::remove_file(&s).map_err(io_err(&s))?;
        }
    }
    let (summary_written, terminations) = finish_dir(out, &meta, &merged)?;
    Ok(MergeReport {
        runs: merged.rows.len() as u64,
        total: meta.total_runs,
        missing,
        summary_written,
        terminations,
    })
}

fn short(h: &str) -> &str {
    &h[..h.len().min(12)]
}

/// Indices as ranges: `0-3, 7, 9-10` (for messages).
pub fn ranges(ix: &[u64]) -> String {
    let mut out = Vec::new();
    let mut k = 0;
    while k < ix.len() {
        let start = ix[k];
        let mut end = start;
        while k + 1 < ix.len() && ix[k + 1] == end + 1 {
            k += 1;
            end = ix[k];
        }
        out.push(if start == end {
            start.to_string()
        } else {
            format!("{start}-{end}")
        });
        k += 1;
    }
    out.join(", ")
}
