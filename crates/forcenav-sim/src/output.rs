//! Run outputs: trajectory.csv, events.csv, summary.json, stability.json, written atomically.
//!
//! Numbers are written in the shortest form that reads back to the same f64 (Rust's `{}`),
//! never rounded, so the same scenario and seed give byte-identical CSVs. A run directory is
//! written into a temporary sibling and renamed into place at the end; a directory that
//! forcenav wrote (it holds [`MARKER`]) is replaced, any other existing directory is refused
//! unless forced.

use std::fmt::Write as _;
use std::fs;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use forcenav_control::field::analysis::FieldGrid;

use crate::analysis::run_analysed_in;
use crate::record::{
    DetourEntry, DetourEventName, DetourLog, EventRow, Row, Safety, StabilityReport, Summary,
    UnsensedContact,
};
use crate::run::{Observer, Outcome, Tee};
use crate::scenario::{gain_warnings, Model};
use crate::space::{cast, TaskSpace};
use forcenav_control::math::{Dim, VecN};

/// File that marks a directory as written by forcenav (safe to replace).
pub const MARKER: &str = ".forcenav-run";

pub use crate::record::csv::{
    trajectory_columns, trajectory_columns_in, EVENTS_HEADER, TRAJECTORY_EXTRA, TRAJECTORY_HEADER,
};

/// Streams rows to a CSV writer, keeping every `every`-th row and every switch row.
pub struct CsvObserver<W: Write> {
    out: W,
    every: u64,
    n: u64,
    line: String,
    stiffness: f64,
    /// First write error, if any (rows after it are dropped).
    pub error: Option<io::Error>,
    /// Rows written.
    pub written: u64,
}

impl<W: Write> CsvObserver<W> {
    /// A writer keeping every `every`-th row (≥ 1); `stiffness` converts ∫Δf to x₃; `joints`
    /// adds the arm's columns q1..qn, qd1..qdn, tau1..taun.
    pub fn new(out: W, every: u64, stiffness: f64, joints: usize) -> Self {
        Self::new_in(out, every, stiffness, 2, joints)
    }

    /// [`CsvObserver::new`] for a run in dimension `dim` (2 or 3: the columns of
    /// [`crate::record::csv::trajectory_columns_in`]).
    pub fn new_in(mut out: W, every: u64, stiffness: f64, dim: usize, joints: usize) -> Self {
        let header = trajectory_columns_in(dim, joints).join(",");
        let error = writeln!(out, "{header}").err();
        CsvObserver {
            out,
            every: every.max(1),
            n: 0,
            line: String::with_capacity(512),
            stiffness,
            error,
            written: 0,
        }
    }

    /// Flushes and returns the writer or the first error.
    pub fn finish(mut self) -> io::Result<W> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        self.out.flush()?;
        Ok(self.out)
    }
}

/// Formats one trajectory row (no newline) into `s`: [`Row::numbers`] with `mode` second,
/// each number in Rust's shortest round-trip form (what `{}` prints, by
/// [`crate::record::csv::write_f64`]).
pub fn format_row<const D: usize>(s: &mut String, r: &Row<D>, stiffness: f64) {
    use crate::record::csv::write_f64;
    s.clear();
    let mut i = 0;
    r.for_each_number(stiffness, |x| {
        match i {
            0 => {}
            1 => {
                s.push(',');
                s.push_str(r.mode.as_str());
                s.push(',');
            }
            _ => s.push(','),
        }
        write_f64(s, x);
        i += 1;
    });
    if let Some(j) = &r.joints {
        for a in [&j.q, &j.qd, &j.tau] {
            for &x in &a[..j.n] {
                s.push(',');
                write_f64(s, x);
            }
        }
    }
}

impl<W: Write, const D: usize> Observer<D> for CsvObserver<W> {
    fn row(&mut self, r: &Row<D>) {
        let keep = self.n.is_multiple_of(self.every) || r.switched;
        self.n += 1;
        if !keep || self.error.is_some() {
            return;
        }
        format_row(&mut self.line, r, self.stiffness);
        self.line.push('\n');
        if let Err(e) = self.out.write_all(self.line.as_bytes()) {
            self.error = Some(e);
        } else {
            self.written += 1;
        }
    }
}

fn opt<T: std::fmt::Display>(v: Option<T>) -> String {
    v.map(|x| x.to_string()).unwrap_or_default()
}

/// events.csv as text, for a run in any dimension: in the plane [`events_csv`]; in space
/// [`crate::record::csv::EVENTS_HEADER_3D`]'s columns.
pub fn events_csv_in<const D: usize>(events: &[EventRow<D>]) -> String {
    if D == 2 {
        let planar: Vec<EventRow> = events
            .iter()
            .map(|e| EventRow {
                episode: e.episode,
                t_hit: e.t_hit,
                x_hit: cast(&e.x_hit),
                speed_hit: e.speed_hit,
                phi_hit: e.phi_hit,
                t_exit: e.t_exit,
                x_exit: e.x_exit.map(|p| cast(&p)),
                speed_exit: e.speed_exit,
                phi_exit: e.phi_exit,
                neg_grad_dot_eta_exit: e.neg_grad_dot_eta_exit,
                eta_exit: e.eta_exit.map(|p| cast(&p)),
                slide_sign: e.slide_sign,
                tie_break: e.tie_break,
                exit_cause: e.exit_cause,
            })
            .collect();
        return events_csv(&planar);
    }
    let comps =
        |p: Option<VecN<D>>| -> [String; 3] { std::array::from_fn(|k| opt(p.map(|p| p[k]))) };
    let mut s = String::new();
    s.push_str(crate::record::csv::EVENTS_HEADER_3D);
    s.push('\n');
    for e in events {
        let [hx, hy, hz] = comps(Some(e.x_hit));
        let [xx, xy, xz] = comps(e.x_exit);
        let [ex, ey, ez] = comps(e.eta_exit);
        let _ = writeln!(
            s,
            "{},{},{hx},{hy},{hz},{},{},{},{xx},{xy},{xz},{},{},{},{ex},{ey},{ez},{},{},{}",
            e.episode,
            e.t_hit,
            e.speed_hit,
            e.phi_hit,
            opt(e.t_exit),
            opt(e.speed_exit),
            opt(e.phi_exit),
            opt(e.neg_grad_dot_eta_exit),
            e.slide_sign,
            e.tie_break,
            e.exit_cause
        );
    }
    s
}

/// events.csv as text.
pub fn events_csv(events: &[EventRow]) -> String {
    let mut s = String::new();
    s.push_str(EVENTS_HEADER);
    s.push('\n');
    for e in events {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            e.episode,
            e.t_hit,
            e.x_hit.x,
            e.x_hit.y,
            e.speed_hit,
            e.phi_hit,
            opt(e.t_exit),
            opt(e.x_exit.map(|p| p.x)),
            opt(e.x_exit.map(|p| p.y)),
            opt(e.speed_exit),
            opt(e.phi_exit),
            opt(e.neg_grad_dot_eta_exit),
            opt(e.eta_exit.map(|p| p.x)),
            opt(e.eta_exit.map(|p| p.y)),
            e.slide_sign,
            e.tie_break,
            e.exit_cause
        );
    }
    s
}

impl Summary {
    /// Builds the summary of a finished run (in the plane or in space).
    pub fn new<const D: usize>(
        model: &Model,
        out: &Outcome<D>,
        stability: &StabilityReport,
        wall_time_s: f64,
    ) -> Summary
    where
        Dim<D>: TaskSpace<D>,
    {
        let s = &out.state;
        let sim_time = s.time(model);
        Summary {
            scenario: model.spec.name.clone(),
            termination: out.termination,
            termination_detail: out.detail.clone(),
            t_converged: s.t_converged,
            final_distance: (s.x - <Dim<D> as TaskSpace<D>>::goal(model)).norm(),
            episodes: s.log.events.len(),
            mode_switches: s.log.mode_switches,
            max_penetration: s.max_penetration,
            max_force: s.max_force,
            sim_time,
            steps: s.k,
            wall_time_s,
            seed: model.seed,
            false_triggers: s.log.false_triggers,
            false_trigger_rate: if s.log.armed_free_samples > 0 {
                s.log.false_triggers as f64 / s.log.armed_free_samples as f64
            } else {
                0.0
            },
            false_triggers_per_s: if sim_time > 0.0 {
                s.log.false_triggers as f64 / sim_time
            } else {
                0.0
            },
            free_space_switches: s.log.free_space_switches,
            spurious_contact_time: s.log.spurious_contact_samples as f64 * model.period,
            speed_test: model.spec.controller.speed_test,
            contact_recovery: model.spec.controller.contact_recovery,
            stability: stability.verdict.clone(),
            link_max_penetration: s
                .controller
                .arm()
                .map(|a| a.link_max_penetration()),
            unsensed_contacts: s.controller.arm().map(|a| {
                let k = model.world.obstacles.len().max(1);
                a.unsensed
                    .iter()
                    .enumerate()
                    .filter(|(_, u)| u.contact_time > 0.0)
                    .map(|(i, u)| UnsensedContact {
                        link: i / k + 1,
                        obstacle: i % k,
                        obstacle_kind: model
                            .spec
                            .world
                            .obstacles
                            .get(i % k)
                            .map(|o| o.kind_name().to_string())
                            .unwrap_or_default(),
                        max_penetration: u.max_penetration,
                        t_max: u.t_max,
                        t_first: u.t_first,
                        t_last: u.t_last,
                        contact_time: u.contact_time,
                    })
                    .collect()
            }),
            max_joint_rate: s.controller.arm().map(|a| a.max_joint_rate),
            safety: s.controller.arm().map(|a| {
                let n = a.plant.n();
                Safety {
                    enforced: a.limits.enforced,
                    peak_joint_rate: a.safety.peak_rate[..n].to_vec(),
                    joint_rate_limit: a.limits.rate.clone(),
                    peak_torque: a.safety.peak_torque[..n].to_vec(),
                    torque_limit: a.limits.torque.clone(),
                    torque_saturated_time: a.safety.saturated_periods as f64 * model.period,
                    peak_tip_force: a.safety.peak_tip_force,
                    tip_force_limit: a.limits.tip_force,
                    max_link_penetration: a.safety.max_link_penetration,
                    link_penetration_limit: a.limits.link_penetration,
                    broken: a.safety.broken.iter().map(|b| b.to_string()).collect(),
                }
            }),
            detours: s
                .controller
                .arm()
                .and_then(|a| a.controller.robot().detour())
                .map(detour_log),
            kappa: model.field.kappa,
            learned: model.spec.field.learn_touched.then(|| {
                serde_json::json!({
                    "points": s.learning.learned_points,
                    "kappas": s.learning.learned_kappas,
                    "note": "the guard's φ(x_e) < φ(x_h) compared different fields after each re-tuning",
                })
            }),
            kappa_scans: model.kappa_tuning.as_ref().map(|t| t.scans.clone()),
            touched_points: s
                .controller
                .arm()
                .map(|a| a.controller.robot().touched().len()),
            link_lengths: s
                .controller
                .arm()
                .map(|a| a.plant.model.links().iter().map(|l| l.length).collect()),
            gain_warnings: gain_warnings(&model.supervisor),
            options: model.spec.clone(),
        }
    }
}

/// Errors writing a run directory.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The target exists and was not written by forcenav.
    #[error("{path} exists and was not written by forcenav (no {MARKER} in it); pass --force to replace it")]
    Exists {
        /// The directory.
        path: PathBuf,
    },
    /// An I/O error.
    #[error("{path}: {source}")]
    Io {
        /// Where.
        path: PathBuf,
        /// What.
        source: io::Error,
    },
}

fn io_err(path: &Path) -> impl FnOnce(io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Temporary directories being written, removed by [`cleanup_pending`] (e.g. on Ctrl-C).
static PENDING: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

/// Lock files held by this process (see [`write_dir_atomically`]), removed by
/// [`cleanup_pending`].
static HELD_LOCKS: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

/// Removes every temporary directory still being written and every output lock file this
/// process holds (call from a signal handler before exiting), so that an interrupted run
/// leaves nothing half-written beside its output. The locks themselves are released when the
/// process exits.
pub fn cleanup_pending() {
    if let Ok(mut v) = PENDING.lock() {
        for p in v.drain(..) {
            let _ = fs::remove_dir_all(p);
        }
    }
    if let Ok(mut v) = HELD_LOCKS.lock() {
        for p in v.drain(..) {
            let _ = fs::remove_file(p);
        }
    }
}

/// An exclusive advisory lock on `.NAME.lock` beside an output directory; dropping it removes
/// the file and then releases the lock.
struct OutputLock {
    path: PathBuf,
    file: fs::File,
}

/// True when `file` is still the file at `path` (it was not removed, or removed and
/// recreated, by the previous holder while this process waited for it).
#[cfg(unix)]
fn same_file(file: &fs::File, path: &Path) -> io::Result<bool> {
    use std::os::unix::fs::MetadataExt;
    let a = file.metadata()?;
    Ok(match fs::metadata(path) {
        Ok(b) => a.dev() == b.dev() && a.ino() == b.ino(),
        Err(e) if e.kind() == io::ErrorKind::NotFound => false,
        Err(e) => return Err(e),
    })
}

#[cfg(not(unix))]
fn same_file(_file: &fs::File, path: &Path) -> io::Result<bool> {
    Ok(path.exists())
}

impl OutputLock {
    /// Takes the lock at `path`, waiting (with one line on stderr naming the holder's pid)
    /// while another process holds it.
    fn acquire(path: PathBuf, dir: &Path) -> Result<OutputLock, OutputError> {
        let mut told = false;
        loop {
            let file = fs::OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .map_err(io_err(&path))?;
            match file.try_lock() {
                Ok(()) => {}
                Err(fs::TryLockError::WouldBlock) => {
                    if !told {
                        let holder = fs::read_to_string(&path).unwrap_or_default();
                        let holder = holder.trim();
                        let holder = if holder.is_empty() { "?" } else { holder };
                        eprintln!(
                            "waiting for PID {holder} which is writing {}",
                            dir.display()
                        );
                        told = true;
                    }
                    file.lock().map_err(io_err(&path))?;
                }
                Err(fs::TryLockError::Error(e)) => return Err(io_err(&path)(e)),
            }
            // The previous holder removes the file before releasing it: a lock on a removed
            // (or since recreated) file locks nothing, so start again on the current one.
            if !same_file(&file, &path).map_err(io_err(&path))? {
                continue;
            }
            file.set_len(0).map_err(io_err(&path))?;
            (&file)
                .write_all(format!("{}\n", std::process::id()).as_bytes())
                .map_err(io_err(&path))?;
            if let Ok(mut v) = HELD_LOCKS.lock() {
                v.push(path.clone());
            }
            return Ok(OutputLock { path, file });
        }
    }
}

impl Drop for OutputLock {
    fn drop(&mut self) {
        if let Ok(mut v) = HELD_LOCKS.lock() {
            v.retain(|q| q != &self.path);
        }
        // Removed while still held, so no other process can hold (or be about to take) a
        // lock on the name this one removes; a waiter on this file sees it gone and retries.
        let _ = fs::remove_file(&self.path);
        let _ = self.file.unlock();
    }
}

/// Removes `.name.tmp-PID` and `.name.old-PID` siblings left by a process that no longer
/// exists (killed with SIGKILL, or aborted): only where the process table can be read
/// (`/proc`), and never one of a live process.
fn remove_stale_temporaries(parent: &Path, name: &str) {
    let proc_fs = Path::new("/proc/self");
    if !proc_fs.exists() {
        return;
    }
    let Ok(entries) = fs::read_dir(parent) else {
        return;
    };
    for e in entries.flatten() {
        let file = e.file_name();
        let f = file.to_string_lossy();
        let pid = f
            .strip_prefix(&format!(".{name}.tmp-"))
            .or_else(|| f.strip_prefix(&format!(".{name}.old-")))
            .and_then(|p| p.parse::<u32>().ok());
        if let Some(pid) = pid {
            if pid != std::process::id() && !Path::new(&format!("/proc/{pid}")).exists() {
                let _ = fs::remove_dir_all(e.path());
            }
        }
    }
}

fn pending(p: &Path, add: bool) {
    if let Ok(mut v) = PENDING.lock() {
        if add {
            v.push(p.to_path_buf());
        } else {
            v.retain(|q| q != p);
        }
    }
}

/// Writes into a fresh temporary sibling of `dir` with `fill`, then moves it into place,
/// replacing an old forcenav directory (or any directory when `force`).
///
/// Concurrent writers to one `dir` are serialized by an exclusive advisory lock
/// ([`fs::File::lock`], `flock` on Unix) on the sibling file `.NAME.lock`, held from before
/// the existence check until the new directory is in place: a second process prints
/// "waiting for PID … which is writing DIR" on stderr, waits for the first to finish, then
/// replaces its output as usual. The holder writes its pid into the file and removes the
/// file *before* releasing the lock; a waiter that then gets the lock checks that the file
/// it locked is still the one at that path (same device and inode) and otherwise starts
/// again on the current file, so two processes never both believe they hold the lock and no
/// process removes a lock file another one holds. Afterwards only `dir` remains beside it,
/// whichever process came last. A lock file left by a killed process holds no lock (the
/// kernel released it) and is taken over and removed by the next writer. The lock is per
/// name, so parallel writers of different directories in one parent do not wait for each
/// other.
pub fn write_dir_atomically<T>(
    dir: &Path,
    force: bool,
    fill: impl FnOnce(&Path) -> Result<T, OutputError>,
) -> Result<T, OutputError> {
    if dir.exists() && !force && !dir.join(MARKER).exists() {
        return Err(OutputError::Exists {
            path: dir.to_path_buf(),
        });
    }
    let parent = dir
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    fs::create_dir_all(parent).map_err(io_err(parent))?;
    let name = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "run".into());
    let _lock = OutputLock::acquire(parent.join(format!(".{name}.lock")), dir)?;
    // Checked again under the lock: the previous holder may have written `dir` meanwhile.
    if dir.exists() && !force && !dir.join(MARKER).exists() {
        return Err(OutputError::Exists {
            path: dir.to_path_buf(),
        });
    }
    remove_stale_temporaries(parent, &name);
    let tmp = parent.join(format!(".{name}.tmp-{}", std::process::id()));
    if tmp.exists() {
        fs::remove_dir_all(&tmp).map_err(io_err(&tmp))?;
    }
    // Registered before it exists, so that a Ctrl-C between the two cannot leave it behind.
    pending(&tmp, true);
    fs::create_dir_all(&tmp).map_err(io_err(&tmp))?;
    let result = fill(&tmp).and_then(|v| {
        fs::write(tmp.join(MARKER), "written by forcenav\n").map_err(io_err(&tmp))?;
        Ok(v)
    });
    let value = match result {
        Ok(v) => v,
        Err(e) => {
            let _ = fs::remove_dir_all(&tmp);
            pending(&tmp, false);
            return Err(e);
        }
    };
    if dir.exists() {
        // Swap: move the old directory aside, the new one in, then delete the old one.
        let old = parent.join(format!(".{name}.old-{}", std::process::id()));
        fs::rename(dir, &old).map_err(io_err(dir))?;
        fs::rename(&tmp, dir).map_err(io_err(dir))?;
        let _ = fs::remove_dir_all(&old);
    } else {
        fs::rename(&tmp, dir).map_err(io_err(dir))?;
    }
    pending(&tmp, false);
    Ok(value)
}

/// Runs `model` and writes trajectory.csv, events.csv and summary.json into `dir`.
pub fn run_to_dir(
    model: &Model,
    dir: &Path,
    every: u64,
    force: bool,
) -> Result<(Outcome, Summary), OutputError> {
    write_dir_atomically(dir, force, |tmp| {
        write_run_files(model, tmp, every, &mut ())
    })
}

/// [`run_to_dir`] for a model in any dimension ([`Model::dim`]: the planar run, or the run
/// in space with three components per vector in trajectory.csv and events.csv): the summary.
pub fn run_summary_to_dir(
    model: &Model,
    dir: &Path,
    every: u64,
    force: bool,
) -> Result<Summary, OutputError> {
    if model.dim() == 3 {
        write_dir_atomically(dir, force, |tmp| {
            write_run_files_in::<(), 3>(model, tmp, every, &mut ()).map(|(_, s)| s)
        })
    } else {
        run_to_dir(model, dir, every, force).map(|(_, s)| s)
    }
}

/// Runs `model` and writes its files into directory `tmp`: trajectory.csv (every `every`-th
/// row and every mode-switch row), events.csv, stability.json and summary.json; `extra`
/// observes the run too. Used inside [`write_dir_atomically`] by `forcenav run` and by sweeps
/// that keep their runs.
pub fn write_run_files<O: Observer>(
    model: &Model,
    tmp: &Path,
    every: u64,
    extra: &mut O,
) -> Result<(Outcome, Summary), OutputError> {
    write_run_files_in(model, tmp, every, extra)
}

/// [`write_run_files`] in dimension D (3 for a model of a 3-D scenario, [`Model::dim`]):
/// trajectory.csv and events.csv with D components per vector.
pub fn write_run_files_in<O: Observer<D>, const D: usize>(
    model: &Model,
    tmp: &Path,
    every: u64,
    extra: &mut O,
) -> Result<(Outcome<D>, Summary), OutputError>
where
    Dim<D>: TaskSpace<D>,
{
    let path = tmp.join("trajectory.csv");
    let file = fs::File::create(&path).map_err(io_err(&path))?;
    let joints = model.arm.as_ref().map_or(0, |a| a.q0.len());
    let mut obs = CsvObserver::new_in(
        BufWriter::with_capacity(1 << 16, file),
        every,
        model.supervisor.stiffness,
        D,
        joints,
    );
    let done = run_analysed_in(model, &mut Tee(&mut obs, extra));
    obs.finish().map_err(io_err(&path))?;
    let ev = tmp.join("events.csv");
    fs::write(&ev, events_csv_in(&done.out.state.log.events)).map_err(io_err(&ev))?;
    let st = tmp.join("stability.json");
    let json = serde_json::to_string_pretty(&done.stability).expect("report serialises");
    fs::write(&st, json + "\n").map_err(io_err(&st))?;
    let sp = tmp.join("summary.json");
    let json = serde_json::to_string_pretty(&done.summary).expect("summary serialises");
    fs::write(&sp, json + "\n").map_err(io_err(&sp))?;
    Ok((done.out, done.summary))
}

/// Writes a sampled field as `field.csv`: `x,y,phi,grad_x,grad_y,beta`, one row per grid
/// point, row-major (x fastest).
pub fn write_field_csv(grid: &FieldGrid, path: impl AsRef<Path>) -> io::Result<()> {
    let mut w = BufWriter::new(fs::File::create(path)?);
    writeln!(w, "x,y,phi,grad_x,grad_y,beta")?;
    for (j, &y) in grid.ys.iter().enumerate() {
        for (i, &x) in grid.xs.iter().enumerate() {
            let k = j * grid.n + i;
            let g = grid.grad[k];
            writeln!(
                w,
                "{},{},{},{},{},{}",
                x, y, grid.phi[k], g.x, g.y, grid.beta[k]
            )?;
        }
    }
    w.flush()
}

/// summary.json's `detours` from the controller's detour.
fn detour_log(d: &forcenav_control::arm_control::Detour) -> DetourLog {
    use forcenav_control::arm_control::DetourEventKind as K;
    let events = d
        .events()
        .iter()
        .map(|e| {
            let (event, waypoints, expanded, clearance) = match e.kind {
                K::Retreat => (DetourEventName::Retreat, None, None, None),
                K::Planned {
                    waypoints,
                    expanded,
                    clearance,
                } => (
                    DetourEventName::Planned,
                    Some(waypoints),
                    Some(expanded),
                    Some(clearance),
                ),
                K::NoPathFromContact { expanded } => (
                    DetourEventName::NoPathFromContact,
                    None,
                    Some(expanded),
                    None,
                ),
                K::NoPath => (DetourEventName::NoPath, None, None, None),
                K::Reached => (DetourEventName::Reached, None, None, None),
                K::Held => (DetourEventName::Held, None, None, None),
                K::Contact => (DetourEventName::Contact, None, None, None),
                K::Force => (DetourEventName::Force, None, None, None),
                K::LinkContact => (DetourEventName::LinkContact, None, None, None),
                K::LinkForce => (DetourEventName::LinkForce, None, None, None),
            };
            DetourEntry {
                t: e.t,
                event,
                x: e.tip.x,
                y: e.tip.y,
                waypoints,
                expanded,
                clearance,
            }
        })
        .collect();
    DetourLog {
        started: d.detours(),
        max: d.config().max_detours,
        events,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use forcenav_control::field::analysis::sample_grid;
    use forcenav_control::field::{Field, KnownObstacle, NavigationField};
    use forcenav_control::math::vec2;

    #[test]
    fn field_csv_has_header_and_row_major_rows() {
        let mut f = Field::quadratic(vec2(0.0, 0.0), 1.0);
        f.obstacles.push(KnownObstacle::Disk {
            center: vec2(0.3, 0.1),
            radius: 0.05,
            d: 0.1,
        });
        let n = 7;
        let g = sample_grid(&f, vec2(0.1, -0.2), 0.5, n);
        let path =
            std::env::temp_dir().join(format!("forcenav-field-csv-{}.csv", std::process::id()));
        write_field_csv(&g, &path).unwrap();
        let text = fs::read_to_string(&path).unwrap();
        fs::remove_file(&path).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some("x,y,phi,grad_x,grad_y,beta"));
        let rows: Vec<Vec<f64>> = lines
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        assert_eq!(rows.len(), n * n);
        let (i, j) = (2, 5);
        let p = vec2(g.xs[i], g.ys[j]);
        let gr = f.grad(p);
        assert_eq!(
            rows[j * n + i],
            [p.x, p.y, f.phi(p), gr.x, gr.y, f.beta(p).0]
        );
    }
}
