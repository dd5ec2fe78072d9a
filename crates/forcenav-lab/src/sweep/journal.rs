//! `runs.csv`: one row per run, its columns, the journal a running sweep appends to (one
//! whole line per write, flushed), reading it back (a torn last line dropped), and the final
//! rewrite in index order.
//!
//! Columns: `index`, every grid key, `seed`, `world` (the world id k, empty without
//! `[worlds]`), with `[worlds]` also `reachable` and `family`, then `termination`,
//! `t_converged` (empty when it never converged), `final_distance`, `episodes`,
//! `guard_exits`, `contact_lost_exits`, `switches`, `peak_force`, `max_penetration`,
//! `contact_time` (s in contact mode), `spurious_contact_time` (s in contact mode with no
//! true contact force), `spurious_contact_share` (their ratio; empty without contact),
//! `sim_time` and `wall_s` (the only timing column). Floats are Rust's shortest round trip.
//!
//! What it is not: it runs nothing and computes no statistic ([`super::stats`]).

use std::collections::BTreeMap;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use super::{io_err, SweepError};
use forcenav_sim::Termination;

/// The columns after the grid keys, seed and world columns.
/// `wall_s` is last: the only column that differs between identical runs.
pub const RESULT_COLUMNS: [&str; 14] = [
    "termination",
    "t_converged",
    "final_distance",
    "episodes",
    "guard_exits",
    "contact_lost_exits",
    "switches",
    "peak_force",
    "max_penetration",
    "contact_time",
    "spurious_contact_time",
    "spurious_contact_share",
    "sim_time",
    "wall_s",
];

/// The header of runs.csv for grid `keys`, with the random-world columns when `worlds`.
pub fn header(keys: &[String], worlds: bool) -> Vec<String> {
    let mut h = vec!["index".to_string()];
    h.extend(keys.iter().cloned());
    h.push("seed".into());
    h.push("world".into());
    if worlds {
        h.push("reachable".into());
        h.push("family".into());
    }
    h.extend(RESULT_COLUMNS.iter().map(|c| c.to_string()));
    h
}

/// One run's row, as typed values.
#[derive(Clone, Debug, PartialEq)]
pub struct RunRecord {
    /// Run index.
    pub index: u64,
    /// Grid values as text, one per key.
    pub values: Vec<String>,
    /// `sim.seed` of the run.
    pub seed: u64,
    /// World id k, with `[worlds]`.
    pub world: Option<u64>,
    /// With `[worlds]`: whether the goal is reachable.
    pub reachable: Option<bool>,
    /// With `[worlds]`: the world's family.
    pub family: Option<String>,
    /// Why the run ended.
    pub termination: Termination,
    /// First time the convergence condition held (s).
    pub t_converged: Option<f64>,
    /// ‖x − x_D‖ at the end (m).
    pub final_distance: f64,
    /// Contact episodes.
    pub episodes: u64,
    /// Episodes ended by the guard G_c (33b).
    pub guard_exits: u64,
    /// Episodes ended by contact recovery giving up.
    pub contact_lost_exits: u64,
    /// Mode switches.
    pub switches: u64,
    /// Peak true contact force over plant substeps (N).
    pub peak_force: f64,
    /// Peak penetration over plant substeps (m).
    pub max_penetration: f64,
    /// Time in contact mode (s).
    pub contact_time: f64,
    /// Time in contact mode with zero true force (s).
    pub spurious_contact_time: f64,
    /// `spurious_contact_time / contact_time`, when there was contact.
    pub spurious_contact_share: Option<f64>,
    /// Simulated time (s).
    pub sim_time: f64,
    /// Wall time of the run (s).
    pub wall_s: f64,
}

fn opt<T: std::fmt::Display>(v: &Option<T>) -> String {
    v.as_ref().map(|x| x.to_string()).unwrap_or_default()
}

impl RunRecord {
    /// The row's fields in [`header`] order.
    pub fn fields(&self) -> Vec<String> {
        let mut f = vec![self.index.to_string()];
        f.extend(self.values.iter().cloned());
        f.push(self.seed.to_string());
        f.push(opt(&self.world));
        if self.world.is_some() {
            f.push(opt(&self.reachable));
            f.push(opt(&self.family));
        }
        f.extend([
            self.termination.as_str().to_string(),
            opt(&self.t_converged),
            self.final_distance.to_string(),
            self.episodes.to_string(),
            self.guard_exits.to_string(),
            self.contact_lost_exits.to_string(),
            self.switches.to_string(),
            self.peak_force.to_string(),
            self.max_penetration.to_string(),
            self.contact_time.to_string(),
            self.spurious_contact_time.to_string(),
            opt(&self.spurious_contact_share),
            self.sim_time.to_string(),
            self.wall_s.to_string(),
        ]);
        f
    }
}

/// One CSV line (with its newline) of `fields`, quoted where needed.
pub fn csv_line(fields: &[String]) -> String {
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    w.write_record(fields).expect("writing to memory");
    String::from_utf8(w.into_inner().expect("writing to memory")).expect("fields are UTF-8")
}

/// What a runs.csv holds: its header and its rows by index.
#[derive(Clone, Debug, Default)]
pub struct Rows {
    /// The header.
    pub header: Vec<String>,
    /// Each run's fields, by index.
    pub rows: BTreeMap<u64, Vec<String>>,
    /// Bytes of complete lines (a torn last line, when there is one, starts here).
    pub complete_len: u64,
    /// Whether the file ended in a torn (unterminated) line, which was dropped.
    pub torn: bool,
}

impl Rows {
    /// The value of column `name` in `row`.
    pub fn get<'a>(&self, row: &'a [String], name: &str) -> Option<&'a str> {
        let j = self.header.iter().position(|h| h == name)?;
        row.get(j).map(String::as_str)
    }
}

/// Reads runs.csv at `path`: a last line without its newline (a write cut by a kill) is
/// dropped; any other malformed line is an error. A repeated index keeps its first row and
/// must agree with it apart from `wall_s`.
pub fn read(path: &Path) -> Result<Rows, SweepError> {
    let bytes = fs::read(path).map_err(io_err(path))?;
    let complete = match bytes.iter().rposition(|&b| b == b'\n') {
        Some(i) => i + 1,
        None => 0,
    };
    let torn = complete < bytes.len();
    let text = std::str::from_utf8(&bytes[..complete]).map_err(|_| SweepError::Journal {
        path: path.to_path_buf(),
        line: 1,
        message: "not UTF-8 text".into(),
    })?;
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(text.as_bytes());
    let mut out = Rows {
        complete_len: complete as u64,
        torn,
        ..Rows::default()
    };
    for (n, rec) in rdr.records().enumerate() {
        let line = n + 1;
        let bad = |message: String| SweepError::Journal {
            path: path.to_path_buf(),
            line,
            message,
        };
        let rec = rec.map_err(|e| bad(e.to_string()))?;
        let fields: Vec<String> = rec.iter().map(str::to_string).collect();
        if n == 0 {
            if fields.first().map(String::as_str) != Some("index") {
                return Err(bad(
                    "not a forcenav runs.csv (first column is not `index`)".into()
                ));
            }
            out.header = fields;
            continue;
        }
        if fields.len() != out.header.len() {
            return Err(bad(format!(
                "{} fields, the header has {}",
                fields.len(),
                out.header.len()
            )));
        }
        let index: u64 = fields[0]
            .parse()
            .map_err(|_| bad(format!("index `{}` is not a number", fields[0])))?;
        match out.rows.get(&index) {
            Some(prev) if !same_apart_from_wall(prev, &fields) => {
                return Err(bad(format!(
                    "run {index} appears twice with different results"
                )))
            }
            Some(_) => {}
            None => {
                out.rows.insert(index, fields);
            }
        }
    }
    if out.header.is_empty() {
        return Err(SweepError::Journal {
            path: path.to_path_buf(),
            line: 1,
            message: "no header line".into(),
        });
    }
    Ok(out)
}

/// Whether two rows agree in every column but the last (`wall_s`).
pub fn same_apart_from_wall(a: &[String], b: &[String]) -> bool {
    a.len() == b.len() && a[..a.len().saturating_sub(1)] == b[..b.len().saturating_sub(1)]
}

/// Writes `header` and `rows` (in index order) to `path` atomically: into a temporary
/// sibling, then renamed over it.
pub fn rewrite(
    path: &Path,
    header: &[String],
    rows: &BTreeMap<u64, Vec<String>>,
) -> Result<(), SweepError> {
    let mut text = csv_line(header);
    for r in rows.values() {
        text.push_str(&csv_line(r));
    }
    write_atomically(path, text.as_bytes())
}

/// Writes `bytes` to a temporary sibling of `path` (flushed to disk), then renames it over
/// `path`.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), SweepError> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    let mut f = fs::File::create(&tmp).map_err(io_err(&tmp))?;
    f.write_all(bytes).map_err(io_err(&tmp))?;
    f.sync_all().map_err(io_err(&tmp))?;
    drop(f);
    fs::rename(&tmp, path).map_err(io_err(path))
}

/// The journal of a running sweep: runs.csv opened for appending.
#[derive(Debug)]
pub struct Journal {
    path: PathBuf,
    file: Mutex<fs::File>,
}

impl Journal {
    /// Creates runs.csv at `path` with `header` (replacing any file there).
    pub fn create(path: &Path, header: &[String]) -> Result<Journal, SweepError> {
        write_atomically(path, csv_line(header).as_bytes())?;
        Journal::append_to(path)
    }

    /// Opens an existing runs.csv for appending after its first `complete_len` bytes (a torn
    /// last line beyond them is cut off).
    pub fn reopen(path: &Path, complete_len: u64) -> Result<Journal, SweepError> {
        let f = fs::OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(io_err(path))?;
        f.set_len(complete_len).map_err(io_err(path))?;
        drop(f);
        Journal::append_to(path)
    }

    fn append_to(path: &Path) -> Result<Journal, SweepError> {
        let file = fs::OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(io_err(path))?;
        Ok(Journal {
            path: path.to_path_buf(),
            file: Mutex::new(file),
        })
    }

    /// Appends one row as a single write and flushes it.
    pub fn append(&self, fields: &[String]) -> Result<(), SweepError> {
        let line = csv_line(fields);
        let mut f = self.file.lock().unwrap_or_else(|e| e.into_inner());
        f.write_all(line.as_bytes()).map_err(io_err(&self.path))?;
        f.flush().map_err(io_err(&self.path))
    }

    /// Blocks until no append is in progress and keeps every later one waiting for ever
    /// (for a process about to exit on a signal: runs.csv then ends in a whole line).
    pub fn freeze(&self) {
        let guard = self.file.lock().unwrap_or_else(|e| e.into_inner());
        std::mem::forget(guard);
    }
}
