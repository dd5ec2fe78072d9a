//! Reading a run directory: trajectory.csv, events.csv and summary.json.
//!
//! Columns are found by their header names, so extra columns (an arm run's `q1..qn`, say)
//! are tolerated and kept in [`TrajRow::extra`]. The columns of
//! [`forcenav_sim::output::TRAJECTORY_HEADER`] are required; the further documented ones
//! ([`forcenav_sim::output::TRAJECTORY_EXTRA`]) are read when present and NaN otherwise.
//!
//! What it is not: no figure and no check of the run's numbers; the loaded [`crate::RunData`]
//! is what the figures, the animation and the report read.

use std::collections::HashMap;
use std::fs;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::ReportError;

/// Mode of the hybrid automaton in a trajectory row.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Free motion, law (6).
    Free,
    /// Contact (sliding along an obstacle), law (10).
    Contact,
}

impl Mode {
    /// True in contact mode.
    pub fn is_contact(self) -> bool {
        self == Mode::Contact
    }
}

/// One row of trajectory.csv (one control sample; the mode is the one *after* the update).
///
/// Optional columns that the file lacks read as NaN.
#[derive(Clone, Debug, PartialEq)]
pub struct TrajRow {
    /// Time t (s).
    pub t: f64,
    /// Mode after the supervisor's update at t.
    pub mode: Mode,
    /// Position x (m).
    pub x: f64,
    /// Position y (m).
    pub y: f64,
    /// Velocity x (m/s).
    pub vx: f64,
    /// Velocity y (m/s).
    pub vy: f64,
    /// Measured force, x component (N).
    pub fx: f64,
    /// Measured force, y component (N).
    pub fy: f64,
    /// Measured force norm f (N), noise included.
    pub f: f64,
    /// True contact force norm (N).
    pub f_true: f64,
    /// True penetration depth (m).
    pub penetration: f64,
    /// φ as the controller evaluates it.
    pub phi: f64,
    /// V_nc = ½‖ẋ‖² + φ.
    pub v_nc: f64,
    /// Contact law's integral state x₃ (m·s); NaN when the column is absent.
    pub x3: f64,
    /// Contact episode number (current or last); NaN when the column is absent.
    pub episode: f64,
    /// Values of the columns not listed above, in the order of [`RunData::extra_columns`](crate::RunData::extra_columns).
    pub extra: Vec<f64>,
}

impl Default for TrajRow {
    /// t = 0 in free mode; every other number NaN (an absent column), no extras.
    fn default() -> Self {
        let nan = f64::NAN;
        TrajRow {
            t: 0.0,
            mode: Mode::Free,
            x: nan,
            y: nan,
            vx: nan,
            vy: nan,
            fx: nan,
            fy: nan,
            f: nan,
            f_true: nan,
            penetration: nan,
            phi: nan,
            v_nc: nan,
            x3: nan,
            episode: nan,
            extra: Vec::new(),
        }
    }
}

impl TrajRow {
    /// ‖ẋ‖₁ = |vx| + |vy| (m/s), the speed of the paper's Fig. 6.
    pub fn speed_l1(&self) -> f64 {
        self.vx.abs() + self.vy.abs()
    }
}

/// One row of events.csv: a contact episode.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct EventRec {
    /// Episode number (1-based).
    pub episode: u32,
    /// Hit time t_h (s).
    pub t_hit: f64,
    /// Hit point x (m).
    pub x_hit: f64,
    /// Hit point y (m).
    pub y_hit: f64,
    /// Speed at the hit (m/s).
    pub speed_hit: f64,
    /// φ(x_h).
    pub phi_hit: f64,
    /// Exit time t_e (s); `None` if the run ended in contact.
    pub t_exit: Option<f64>,
    /// Exit point x (m).
    pub x_exit: Option<f64>,
    /// Exit point y (m).
    pub y_exit: Option<f64>,
    /// Speed at the exit (m/s).
    pub speed_exit: Option<f64>,
    /// φ(x_e).
    pub phi_exit: Option<f64>,
    /// −∇φ(x_e)ᵀη at the exit.
    pub neg_grad_dot_eta_exit: Option<f64>,
    /// η at the exit, x component.
    pub eta_exit_x: Option<f64>,
    /// η at the exit, y component.
    pub eta_exit_y: Option<f64>,
    /// Slide sign (+1 counter-clockwise of η, −1).
    pub slide_sign: f64,
    /// Whether the slide sign came from the tie-break.
    pub tie_break: bool,
    /// `guard`, `contact_lost`, or the run's termination if it ended in contact.
    pub exit_cause: String,
}

impl EventRec {
    /// The exit point, when the episode ended.
    pub fn exit_point(&self) -> Option<(f64, f64)> {
        Some((self.x_exit?, self.y_exit?))
    }
}

/// Columns that a trajectory.csv must have: the simulator's fixed header.
fn required() -> impl Iterator<Item = &'static str> {
    forcenav_sim::output::TRAJECTORY_HEADER.split(',')
}

/// Documented columns that are not kept in named fields (they are not put in `extra`).
const KNOWN_UNNAMED: [&str; 15] = [
    "grad_x",
    "grad_y",
    "force_integral",
    "a_curv",
    "eta_x",
    "eta_y",
    "tau_x",
    "tau_y",
    "ux",
    "uy",
    "g_force",
    "g_phi",
    "g_dir",
    "g_speed",
    "armed",
];

fn csv_err(path: &Path, e: csv::Error) -> ReportError {
    ReportError::Parse {
        path: path.to_path_buf(),
        line: e.position().map(|p| p.line()),
        message: e.to_string(),
    }
}

fn parse_f64(s: &str) -> Option<f64> {
    let s = s.trim();
    if s.is_empty() {
        Some(f64::NAN)
    } else {
        s.parse().ok()
    }
}

/// Parses trajectory.csv text; returns the rows and the names of the extra columns.
pub(crate) fn parse_trajectory(
    path: &Path,
    text: &str,
) -> Result<(Vec<TrajRow>, Vec<String>), ReportError> {
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_reader(text.as_bytes());
    let headers = rdr.headers().map_err(|e| csv_err(path, e))?.clone();
    let index: HashMap<&str, usize> = headers
        .iter()
        .enumerate()
        .map(|(i, h)| (h.trim(), i))
        .collect();
    let missing: Vec<&str> = required().filter(|c| !index.contains_key(c)).collect();
    if !missing.is_empty() {
        return Err(ReportError::Parse {
            path: path.to_path_buf(),
            line: Some(1),
            message: format!("missing column(s) {}", missing.join(", ")),
        });
    }
    let col = |name: &str| index.get(name).copied();
    let named = [
        "t",
        "x",
        "y",
        "vx",
        "vy",
        "fx",
        "fy",
        "f",
        "f_true",
        "penetration",
        "phi",
        "v_nc",
        "x3",
        "episode",
    ];
    let named_idx: Vec<Option<usize>> = named.iter().map(|n| col(n)).collect();
    let mode_idx = index["mode"];
    let extra: Vec<(usize, String)> = headers
        .iter()
        .enumerate()
        .filter(|(_, h)| {
            let h = h.trim();
            h != "mode" && !named.contains(&h) && !KNOWN_UNNAMED.contains(&h)
        })
        .map(|(i, h)| (i, h.trim().to_string()))
        .collect();
    let mut rows = Vec::new();
    let mut record = csv::StringRecord::new();
    loop {
        match rdr.read_record(&mut record) {
            Ok(false) => break,
            Ok(true) => {}
            Err(e) => return Err(csv_err(path, e)),
        }
        let line = record.position().map(|p| p.line());
        let bad = |message: String| ReportError::Parse {
            path: path.to_path_buf(),
            line,
            message,
        };
        let get = |i: Option<usize>, name: &str| -> Result<f64, ReportError> {
            match i {
                None => Ok(f64::NAN),
                Some(i) => {
                    let s = record.get(i).unwrap_or("");
                    parse_f64(s)
                        .ok_or_else(|| bad(format!("column `{name}`: `{s}` is not a number")))
                }
            }
        };
        let mut v = [0.0; 14];
        for (k, name) in named.iter().enumerate() {
            v[k] = get(named_idx[k], name)?;
        }
        let mode = match record.get(mode_idx).map(str::trim) {
            Some("free") => Mode::Free,
            Some("contact") => Mode::Contact,
            other => {
                return Err(bad(format!(
                    "column `mode`: expected `free` or `contact`, found `{}`",
                    other.unwrap_or("")
                )))
            }
        };
        let mut ex = Vec::with_capacity(extra.len());
        for (i, name) in &extra {
            ex.push(get(Some(*i), name)?);
        }
        rows.push(TrajRow {
            t: v[0],
            mode,
            x: v[1],
            y: v[2],
            vx: v[3],
            vy: v[4],
            fx: v[5],
            fy: v[6],
            f: v[7],
            f_true: v[8],
            penetration: v[9],
            phi: v[10],
            v_nc: v[11],
            x3: v[12],
            episode: v[13],
            extra: ex,
        });
    }
    Ok((rows, extra.into_iter().map(|(_, n)| n).collect()))
}

/// Parses events.csv text (columns by name; extra columns ignored).
pub(crate) fn parse_events(path: &Path, text: &str) -> Result<Vec<EventRec>, ReportError> {
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let mut out = Vec::new();
    for rec in rdr.deserialize::<EventRec>() {
        out.push(rec.map_err(|e| csv_err(path, e))?);
    }
    Ok(out)
}

/// Reads a whole file, naming it in the error.
pub(crate) fn read(path: PathBuf) -> Result<(PathBuf, String), ReportError> {
    match fs::read_to_string(&path) {
        Ok(s) => Ok((path, s)),
        Err(source) => Err(ReportError::Io { path, source }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trajectory_by_header_names_with_extra_columns() {
        let text = "q1,t,mode,x,y,vx,vy,fx,fy,f,f_true,penetration,phi,grad_x,grad_y,v_nc,q2\n\
                    0.5,0,free,0.6,0.25,0,0,0,0,0,0,0,0.1,0,0,0.1,-1\n\
                    0.6,0.001,contact,0.6,0.25,-1,2,0,0,0,0,0,0.1,0,0,0.1,NaN\n";
        let (rows, extra) = parse_trajectory(Path::new("t.csv"), text).unwrap();
        assert_eq!(extra, vec!["q1".to_string(), "q2".to_string()]);
        assert_eq!(rows.len(), 2);
        assert_eq!(rows[1].mode, Mode::Contact);
        assert_eq!(rows[1].speed_l1(), 3.0);
        assert_eq!(rows[0].extra, vec![0.5, -1.0]);
        assert!(rows[1].extra[1].is_nan());
        assert!(rows[0].x3.is_nan());
    }

    #[test]
    fn trajectory_errors_name_the_column_and_line() {
        let text = "t,mode,x,y\n0,free,0,0\n";
        let e = parse_trajectory(Path::new("t.csv"), text).unwrap_err();
        assert!(e.to_string().contains("missing column(s) vx"), "{e}");
        let text = "t,mode,x,y,vx,vy,fx,fy,f,f_true,penetration,phi,grad_x,grad_y,v_nc\n\
                    0,free,0,0,0,0,0,0,0,0,0,0,0,0,0\n\
                    0,flying,0,0,0,0,0,0,0,0,0,0,0,0,0\n";
        let e = parse_trajectory(Path::new("t.csv"), text).unwrap_err();
        assert!(e.to_string().contains("line 3"), "{e}");
        assert!(e.to_string().contains("flying"), "{e}");
    }

    #[test]
    fn events_with_an_open_episode() {
        let text = format!(
            "{}\n1,1.5,0.5,0.3,0.02,0.1,2.5,0.51,0.33,0.01,0.09,-0.2,0.1,0.9,1,false,guard\n\
             2,3,0.4,0.5,0.02,0.05,,,,,,,,,-1,true,horizon\n",
            forcenav_sim::output::EVENTS_HEADER
        );
        let ev = parse_events(Path::new("e.csv"), &text).unwrap();
        assert_eq!(ev.len(), 2);
        assert_eq!(ev[0].exit_point(), Some((0.51, 0.33)));
        assert_eq!(ev[1].exit_point(), None);
        assert!(ev[1].tie_break);
        assert_eq!(ev[1].exit_cause, "horizon");
    }
}
