//! Sweeps: many runs of one scenario over a grid of overrides, noise seeds and (optionally)
//! seeded random worlds, run in parallel, journalled in `runs.csv`, summarised with 95 %
//! Wilson intervals, sharded across machines and merged back (`forcenav sweep`,
//! `forcenav sweep-merge`; the file format is in `docs/sweeps.md`).
//!
//! | module | what |
//! |---|---|
//! | [`file`](mod@file) | the sweep file's serde image ([`SweepFile`]) and its TOML spans |
//! | [`plan`] | the run index set worlds × grid points × seeds, one compiled [`Model`](forcenav_sim::Model) per point, shards |
//! | [`journal`] | `runs.csv`: its columns, the append-and-flush journal, reading it back, the final rewrite in index order |
//! | [`execute`](mod@execute) | one run → one row; the whole sweep in parallel (resume, interruption) |
//! | [`stats`] | `summary.json`: success rates with Wilson intervals, quantiles, termination counts |
//! | [`merge`](mod@merge) | `sweep-merge`: shards of one sweep into one directory |
//!
//! A sweep directory holds `sweep.json` ([`Meta`]: the sweep hash, forcenav version and
//! commit, the keys and their values), `runs.csv`, and once every index is present
//! `summary.json`. Index `i` is `((w · G) + g) · S + k` for world `w`, grid point `g` (the
//! last grid key varying fastest) and noise seed `k` (`sim.seed = seed + k`).
//!
//! What it is not: the command line (progress bar, signals, the heat map figure are
//! `forcenav-cli`'s and `forcenav-report`'s), and no random-world generator
//! (`crate::worldgen`).

pub mod execute;
pub mod file;
pub mod journal;
pub mod merge;
pub mod plan;
pub mod stats;
mod worlds;

use std::ops::Range;
use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use forcenav_sim::output::OutputError;
use forcenav_sim::scenario::ScenarioError;

pub use execute::{execute, interrupt_note, ExecOptions, ExecReport};
pub use file::{SweepFile, WorldsSpec};
pub use journal::{Journal, RunRecord};
pub use merge::{merge, MergeReport};
pub use plan::{Plan, Shard};
pub use stats::{PointStats, Quantiles, Stats, SweepSummary};

/// The forcenav build a sweep was run with: stored in `sweep.json`, and shards of
/// different builds are not merged.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Build {
    /// `CARGO_PKG_VERSION` of the program.
    pub version: String,
    /// `git rev-parse HEAD` when it was built, or `unknown`.
    pub commit: String,
}

/// `sweep.json`: what identifies a sweep and its grid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Meta {
    /// SHA-256 (hex) of the sweep file's bytes, a zero byte, and the base scenario's bytes.
    pub sweep_hash: String,
    /// The build that ran it.
    pub build: Build,
    /// The sweep file as given.
    pub sweep_file: String,
    /// The base scenario (a built-in name or the file's path).
    pub base: String,
    /// Runs in the whole sweep.
    pub total_runs: u64,
    /// Grid keys, in file order.
    pub keys: Vec<String>,
    /// Each grid key's values, as TOML text.
    pub values: Vec<Vec<String>>,
    /// Noise seeds per point.
    pub seeds: u32,
    /// First noise seed.
    pub seed: u64,
    /// Random worlds, when `[worlds]` is present.
    pub worlds: Option<u64>,
    /// The slice this directory holds (`I/N`), or `None` for the whole sweep or a merge.
    pub shard: Option<String>,
}

/// Errors of a sweep: its file, its runs, its directory and merging.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The sweep file does not parse (TOML syntax, unknown or missing key, wrong type).
    #[error("{file}: {message}")]
    Parse {
        /// The sweep file.
        file: PathBuf,
        /// What the parser said.
        message: String,
        /// Byte span in the sweep file.
        span: Option<Range<usize>>,
    },
    /// A sweep file entry that parses but is not acceptable.
    #[error("{file}: `{key}`: {message}")]
    Invalid {
        /// The sweep file.
        file: PathBuf,
        /// The entry (`grid."controller.k_f"`, `seeds`).
        key: String,
        /// What is wrong.
        message: String,
        /// Byte span in the sweep file.
        span: Option<Range<usize>>,
    },
    /// The base scenario, or the scenario of one point, is invalid.
    #[error("{file}: {context}: {source}")]
    Scenario {
        /// The sweep file.
        file: PathBuf,
        /// Which point (`base scenario fig05-disk-pi`, `grid point 3 (controller.k_f = 0.1)`).
        context: String,
        /// The scenario error.
        source: Box<ScenarioError>,
        /// Span of the sweep file entry responsible (the grid key, or `base`).
        span: Option<Range<usize>>,
    },
    /// `--resume` on a directory written by a different sweep file or base scenario.
    #[error("{dir}: written by a different sweep (hash {found}, this file's is {expected}); the sweep file or its base scenario changed, so resuming would mix two sweeps — use a new --out")]
    Changed {
        /// The directory.
        dir: PathBuf,
        /// The hash this sweep file has.
        expected: String,
        /// The hash stored in the directory.
        found: String,
    },
    /// The output directory exists and holds something else, or a sweep without `--resume`.
    #[error("{dir}: {message}")]
    Directory {
        /// The directory.
        dir: PathBuf,
        /// What is in the way.
        message: String,
    },
    /// A `runs.csv` line that cannot be read (other than a torn last line).
    #[error("{path}:{line}: {message}")]
    Journal {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// Shards that cannot be merged.
    #[error("cannot merge {a} and {b}: {message}")]
    Mismatch {
        /// One directory.
        a: PathBuf,
        /// The other.
        b: PathBuf,
        /// What differs.
        message: String,
    },
    /// A `--shard I/N` that is not one.
    #[error("--shard {arg}: {message}")]
    Shard {
        /// As given.
        arg: String,
        /// What is wrong.
        message: String,
    },
    /// Writing a kept run directory.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// An I/O error.
    #[error("{path}: {source}")]
    Io {
        /// Where.
        path: PathBuf,
        /// What.
        source: std::io::Error,
    },
}

impl SweepError {
    /// True for errors of the user's input (exit 2), false for I/O and internal ones.
    pub fn is_usage(&self) -> bool {
        !matches!(
            self,
            SweepError::Io { .. }
                | SweepError::Output(OutputError::Io { .. })
                | SweepError::Journal { .. }
        )
    }
}

pub(crate) fn io_err(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> SweepError + '_ {
    move |source| SweepError::Io {
        path: path.to_path_buf(),
        source,
    }
}
