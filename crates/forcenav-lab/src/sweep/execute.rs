//! Running a sweep: one run index → one [`RunRecord`] (the run's
//! [`Summary`] plus the contact-mode time an [`Observer`]
//! counts), and [`execute`]: the sweep directory (fresh or
//! resumed), the runs of a shard in parallel on a rayon pool of `threads`, each finished row
//! appended to the journal, and when the slice is complete the index-ordered rewrite of
//! runs.csv and, for the whole sweep, summary.json.
//!
//! Interruption: while [`execute`] runs, [`interrupt_note`] (called from a signal handler)
//! waits for the append in progress, stops further appends and says how many runs are in
//! runs.csv; the handler then removes the kept runs' temporaries
//! ([`forcenav_sim::output::cleanup_pending`]) and exits.
//!
//! What it is not: the progress bar and the signal handler (the CLI's).

use std::fs;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

use forcenav_control::supervisor::{ExitCause, Mode};

use super::journal::{self, Journal, RunRecord};
use super::plan::{value_text, Plan, Shard};
use super::{io_err, stats, Build, Meta, SweepError};
use forcenav_control::math::Dim;
use forcenav_sim::analysis::run_analysed_in;
use forcenav_sim::output::{write_dir_atomically, write_run_files_in};
use forcenav_sim::record::Summary;
use forcenav_sim::record::{EpisodeEnd, Row};
use forcenav_sim::run::Observer;
use forcenav_sim::space::TaskSpace;
use forcenav_sim::Model;

/// Counts control samples in contact mode.
#[derive(Default)]
struct ContactSamples(u64);

impl<const D: usize> Observer<D> for ContactSamples {
    fn row(&mut self, r: &Row<D>) {
        if r.mode == Mode::Contact {
            self.0 += 1;
        }
    }
}

/// Runs index `i` of `plan`; with `keep = Some((dir, every))` also writes the run's
/// directory (trajectory.csv every `every`-th row, events.csv, stability.json,
/// summary.json) atomically into `dir/<i>`.
pub fn run_index(plan: &Plan, i: u64, keep: Option<(&Path, u64)>) -> Result<RunRecord, SweepError> {
    let (w, g, k) = plan.decode(i);
    let point = &plan.points[w * plan.grid_points() + g];
    let seeded;
    let model: &Model = if k == 0 {
        &point.model
    } else {
        let mut m = point.model.clone();
        m.seed = plan.seed + k as u64;
        m.spec.sim.seed = m.seed;
        seeded = m;
        &seeded
    };
    let dir = keep.map(|(dir, every)| (dir.join(i.to_string()), every));
    let ran = if model.dim() == 3 {
        run_in::<3>(model, dir.as_ref())?
    } else {
        run_in::<2>(model, dir.as_ref())?
    };
    let summary = ran.summary;
    // Both times from sample counts over the rate (exact for whole milliseconds at 1 kHz),
    // the same counts as summary.json's spurious_contact_time.
    let contact_time = ran.contact_samples as f64 / model.rate;
    let spurious = ran.spurious_samples as f64 / model.rate;
    let world = plan.parsed.file.worlds.as_ref().map(|_| w as u64);
    Ok(RunRecord {
        index: i,
        values: plan.grid_values(g).iter().map(value_text).collect(),
        seed: model.seed,
        world,
        reachable: world.map(|_| plan.worlds[w].reachable),
        family: world.map(|_| plan.worlds[w].family.clone()),
        termination: summary.termination,
        t_converged: summary.t_converged,
        final_distance: summary.final_distance,
        episodes: summary.episodes as u64,
        guard_exits: ran.guard_exits,
        contact_lost_exits: ran.contact_lost_exits,
        switches: summary.mode_switches,
        peak_force: summary.max_force,
        max_penetration: summary.max_penetration,
        contact_time,
        spurious_contact_time: spurious,
        spurious_contact_share: (contact_time > 0.0).then(|| spurious / contact_time),
        sim_time: summary.sim_time,
        wall_s: summary.wall_time_s,
    })
}

/// What a sweep keeps of one run, whatever its dimension.
struct Ran {
    summary: Summary,
    guard_exits: u64,
    contact_lost_exits: u64,
    contact_samples: u64,
    spurious_samples: u64,
}

/// One run of `model` in dimension D, its directory written when `dir` is given.
fn run_in<const D: usize>(model: &Model, dir: Option<&(PathBuf, u64)>) -> Result<Ran, SweepError>
where
    Dim<D>: TaskSpace<D>,
{
    let mut contact = ContactSamples::default();
    let (out, summary) = match dir {
        None => {
            let done = run_analysed_in::<_, D>(model, &mut contact);
            (done.out, done.summary)
        }
        Some((dir, every)) => write_dir_atomically(dir, false, |tmp| {
            write_run_files_in::<_, D>(model, tmp, *every, &mut contact)
        })?,
    };
    let events = &out.state.log.events;
    let count = |e: EpisodeEnd| events.iter().filter(|ev| ev.exit_cause == e).count() as u64;
    Ok(Ran {
        guard_exits: count(EpisodeEnd::Exit(ExitCause::Guard)),
        contact_lost_exits: count(EpisodeEnd::Exit(ExitCause::ContactLost)),
        contact_samples: contact.0,
        spurious_samples: out.state.log.spurious_contact_samples,
        summary,
    })
}

/// How to run a sweep.
#[derive(Clone, Debug)]
pub struct ExecOptions {
    /// Worker threads (≥ 1).
    pub threads: usize,
    /// Run only this slice.
    pub shard: Option<Shard>,
    /// Continue the sweep in the output directory.
    pub resume: bool,
    /// Write each run's directory under `OUT/runs/<index>/`, keeping every `every`-th row.
    pub keep_runs: Option<u64>,
}

/// What [`execute`] did.
#[derive(Clone, Debug, PartialEq)]
pub struct ExecReport {
    /// Runs of the slice already in runs.csv before this call.
    pub done_before: u64,
    /// Runs made by this call.
    pub ran: u64,
    /// Runs in the slice (the whole sweep without a shard).
    pub slice: u64,
    /// Whether a torn last line was dropped on resume.
    pub dropped_torn_line: bool,
    /// Whether summary.json was written (every index of the sweep present).
    pub summary_written: bool,
    /// Runs per termination in this directory's runs.csv, when the slice is complete.
    pub terminations: Vec<(String, u64)>,
}

/// A sweep in progress, for [`interrupt_note`].
struct Active {
    journal: Arc<Journal>,
    finished: Arc<AtomicU64>,
    slice: u64,
    dir: PathBuf,
}

static ACTIVE: Mutex<Option<Active>> = Mutex::new(None);

/// For a signal handler: when a sweep is running, waits for the row being appended, stops
/// further appends, and returns a sentence saying how many runs runs.csv holds.
pub fn interrupt_note() -> Option<String> {
    let guard = ACTIVE.lock().ok()?;
    let a = guard.as_ref()?;
    a.journal.freeze();
    let n = a.finished.load(Ordering::SeqCst);
    Some(format!(
        "{n} of {} runs finished and are kept in {}; `--resume` runs the rest",
        a.slice,
        a.dir.join("runs.csv").display()
    ))
}

fn read_meta(path: &Path) -> Result<Meta, SweepError> {
    let text = fs::read_to_string(path).map_err(io_err(path))?;
    serde_json::from_str(&text).map_err(|e| SweepError::Journal {
        path: path.to_path_buf(),
        line: e.line(),
        message: format!("not a forcenav sweep.json: {e}"),
    })
}

/// Reads `dir/sweep.json`.
pub fn load_meta(dir: &Path) -> Result<Meta, SweepError> {
    let p = dir.join("sweep.json");
    if !p.exists() {
        return Err(SweepError::Directory {
            dir: dir.to_path_buf(),
            message: "not a sweep directory (no sweep.json)".into(),
        });
    }
    read_meta(&p)
}

/// Writes `meta` as `dir/sweep.json`, atomically.
pub(crate) fn write_meta(dir: &Path, meta: &Meta) -> Result<(), SweepError> {
    let json = serde_json::to_string_pretty(meta).expect("meta serialises") + "\n";
    journal::write_atomically(&dir.join("sweep.json"), json.as_bytes())
}

/// An exclusive advisory lock on `dir/.sweep.lock` (the holder's pid inside).
pub(crate) fn lock_dir(dir: &Path) -> Result<fs::File, SweepError> {
    let p = dir.join(".sweep.lock");
    let f = fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&p)
        .map_err(io_err(&p))?;
    match f.try_lock() {
        Ok(()) => {}
        Err(fs::TryLockError::WouldBlock) => {
            let pid = fs::read_to_string(&p).unwrap_or_default();
            return Err(SweepError::Directory {
                dir: dir.to_path_buf(),
                message: format!(
                    "another forcenav process (PID {}) is writing this sweep",
                    pid.trim()
                ),
            });
        }
        Err(fs::TryLockError::Error(e)) => return Err(io_err(&p)(e)),
    }
    f.set_len(0).map_err(io_err(&p))?;
    (&f).write_all(format!("{}\n", std::process::id()).as_bytes())
        .map_err(io_err(&p))?;
    Ok(f)
}

/// Writes runs.csv in index order and, when every index of the sweep is there,
/// summary.json (both atomically). Returns whether summary.json was written and the
/// termination counts.
pub(crate) fn finish_dir(
    dir: &Path,
    meta: &Meta,
    rows: &journal::Rows,
) -> Result<(bool, Vec<(String, u64)>), SweepError> {
    journal::rewrite(&dir.join("runs.csv"), &rows.header, &rows.rows)?;
    let mut terms = std::collections::BTreeMap::<String, u64>::new();
    for r in rows.rows.values() {
        *terms
            .entry(rows.get(r, "termination").unwrap_or("").to_string())
            .or_default() += 1;
    }
    let complete = rows.rows.len() as u64 == meta.total_runs;
    if complete {
        let s = stats::summarise(meta, rows);
        let json = serde_json::to_string_pretty(&s).expect("summary serialises") + "\n";
        journal::write_atomically(&dir.join("summary.json"), json.as_bytes())?;
    }
    Ok((complete, terms.into_iter().collect()))
}

/// The error for a sweep directory `out` that cannot be used, with why.
fn dir_error(out: &Path, message: String) -> SweepError {
    SweepError::Directory {
        dir: out.to_path_buf(),
        message,
    }
}

/// Checks that `out` may take this sweep: a sweep directory only with `opts.resume`, otherwise
/// absent or empty (its lock file aside). Returns whether it holds a sweep already.
fn check_out_dir(out: &Path, opts: &ExecOptions) -> Result<bool, SweepError> {
    let existing = out.join("sweep.json").exists();
    if existing && !opts.resume {
        return Err(dir_error(
            out,
            "holds a sweep already: pass --resume to continue it, or choose another --out".into(),
        ));
    }
    if !existing && out.exists() {
        let non_empty = fs::read_dir(out)
            .map_err(io_err(out))?
            .any(|e| e.map(|e| e.file_name() != ".sweep.lock").unwrap_or(true));
        if non_empty {
            return Err(dir_error(
                out,
                "exists and is not a sweep directory (no sweep.json); choose another --out".into(),
            ));
        }
    }
    Ok(existing)
}

/// Checks that the sweep in `out` (described by `old`) is this one (`meta`): the same sweep
/// hash, build and shard, so that resuming it cannot mix results.
fn check_resumable(out: &Path, old: Meta, meta: &Meta) -> Result<(), SweepError> {
    if old.sweep_hash != meta.sweep_hash {
        return Err(SweepError::Changed {
            dir: out.to_path_buf(),
            expected: meta.sweep_hash.clone(),
            found: old.sweep_hash,
        });
    }
    if old.build != meta.build {
        return Err(dir_error(out, format!(
            "was written by forcenav {} (commit {}), this is forcenav {} (commit {}): results could differ, so it is not resumed; use a new --out",
            old.build.version, old.build.commit, meta.build.version, meta.build.commit
        )));
    }
    if old.shard != meta.shard {
        return Err(dir_error(
            out,
            format!(
                "holds shard {}, not {}",
                old.shard.as_deref().unwrap_or("(all)"),
                meta.shard.as_deref().unwrap_or("(all)")
            ),
        ));
    }
    Ok(())
}

/// Opens the journal of the sweep in `out`: reopened after its last complete line when the
/// sweep is `existing` (checked to be this one), created with `sweep.json` otherwise. Returns
/// the journal, the run indices it holds and whether a torn last line was dropped.
fn open_journal(
    out: &Path,
    existing: bool,
    meta: &Meta,
    header: &[String],
) -> Result<(Journal, Vec<u64>, bool), SweepError> {
    let runs_path = out.join("runs.csv");
    if !existing {
        write_meta(out, meta)?;
        return Ok((Journal::create(&runs_path, header)?, Vec::new(), false));
    }
    check_resumable(out, read_meta(&out.join("sweep.json"))?, meta)?;
    if !runs_path.exists() {
        return Ok((Journal::create(&runs_path, header)?, Vec::new(), false));
    }
    let rows = journal::read(&runs_path)?;
    if rows.header != header {
        return Err(SweepError::Journal {
            path: runs_path.clone(),
            line: 1,
            message: "the header is not this sweep's".into(),
        });
    }
    let j = Journal::reopen(&runs_path, rows.complete_len)?;
    Ok((j, rows.rows.keys().copied().collect(), rows.torn))
}

/// Runs the sweep `plan` (or its `opts.shard`) into directory `out`, built by `build`;
/// `progress(done, slice)` is called after every finished run.
pub fn execute(
    plan: &Plan,
    out: &Path,
    opts: &ExecOptions,
    build: &Build,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<ExecReport, SweepError> {
    let meta = plan.meta(build, opts.shard);
    let runs_path = out.join("runs.csv");
    let header = journal::header(&plan.keys, plan.parsed.file.worlds.is_some());
    let existing = check_out_dir(out, opts)?;
    fs::create_dir_all(out).map_err(io_err(out))?;
    let _lock = lock_dir(out)?;
    let (journal, done, torn) = open_journal(out, existing, &meta, &header)?;
    let slice = plan.indices(opts.shard);
    let done: std::collections::BTreeSet<u64> = done.into_iter().collect();
    if let Some(stray) = done.iter().find(|i| !slice.contains(i)) {
        return Err(SweepError::Journal {
            path: runs_path,
            line: 0,
            message: format!("run {stray} is not in this sweep or shard"),
        });
    }
    let todo: Vec<u64> = slice
        .iter()
        .copied()
        .filter(|i| !done.contains(i))
        .collect();
    let journal = Arc::new(journal);
    let finished = Arc::new(AtomicU64::new(done.len() as u64));
    let slice_n = slice.len() as u64;
    *ACTIVE.lock().unwrap_or_else(|e| e.into_inner()) = Some(Active {
        journal: journal.clone(),
        finished: finished.clone(),
        slice: slice_n,
        dir: out.to_path_buf(),
    });
    let keep_dir = out.join("runs");
    let result = (|| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(opts.threads.max(1))
            .build()
            .map_err(|e| dir_error(out, format!("cannot start {} threads: {e}", opts.threads)))?;
        use rayon::prelude::*;
        progress(finished.load(Ordering::SeqCst), slice_n);
        pool.install(|| {
            todo.par_iter().try_for_each(|&i| {
                let keep = opts.keep_runs.map(|every| (keep_dir.as_path(), every));
                let rec = run_index(plan, i, keep)?;
                journal.append(&rec.fields())?;
                let n = finished.fetch_add(1, Ordering::SeqCst) + 1;
                progress(n, slice_n);
                Ok::<(), SweepError>(())
            })
        })
    })();
    *ACTIVE.lock().unwrap_or_else(|e| e.into_inner()) = None;
    result?;
    drop(journal);
    let rows = journal::read(&runs_path)?;
    let (summary_written, terminations) = finish_dir(out, &meta, &rows)?;
    Ok(ExecReport {
        done_before: done.len() as u64,
        ran: todo.len() as u64,
        slice: slice_n,
        dropped_torn_line: torn,
        summary_written,
        terminations,
    })
}
