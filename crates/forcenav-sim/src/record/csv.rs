//! The run record's two CSV files read back: `trajectory.csv` into [`Row`]s and `events.csv`
//! into [`EventRow`]s, by column name, with the column names the writers
//! ([`crate::output`]) use.
//!
//! Reading what `forcenav run` wrote gives back the rows it logged bit for bit (numbers are
//! written in the shortest form that reads back to the same f64). Columns beyond the fixed
//! [`TRAJECTORY_HEADER`] are optional (older or hand-made files): an absent number reads as
//! NaN, an absent `armed` as false, an absent `episode` as 0. A row's `switched` is derived:
//! the mode differs from the previous row's (every switch row is always kept in the file).
//!
//! What it is not: a general CSV library; the writers are in [`crate::output`].

use std::collections::HashMap;

use forcenav_control::arm::MAX_LINKS;
use forcenav_control::math::Vec2;
use forcenav_control::supervisor::GuardTerms;

use super::{parse_mode, EpisodeEnd, EventRow, JointRow, Mode, Row};

/// The first columns of trajectory.csv, fixed by the interface.
pub const TRAJECTORY_HEADER: &str =
    "t,mode,x,y,vx,vy,fx,fy,f,f_true,penetration,phi,grad_x,grad_y,v_nc";

/// Further documented columns of trajectory.csv.
pub const TRAJECTORY_EXTRA: &str =
    "x3,force_integral,a_curv,eta_x,eta_y,tau_x,tau_y,ux,uy,g_force,g_phi,g_dir,g_speed,armed,episode";

/// Header of events.csv.
pub const EVENTS_HEADER: &str = "episode,t_hit,x_hit,y_hit,speed_hit,phi_hit,t_exit,x_exit,y_exit,speed_exit,phi_exit,neg_grad_dot_eta_exit,eta_exit_x,eta_exit_y,slide_sign,tie_break,exit_cause";

/// A malformed file: the 1-based line (when known) and what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{message}", line.map(|l| format!("line {l}: ")).unwrap_or_default())]
pub struct CsvError {
    /// 1-based line of the file, when known.
    pub line: Option<u64>,
    /// What is wrong, naming the column.
    pub message: String,
}

/// A trajectory.csv read back.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    /// The rows, in file order.
    pub rows: Vec<Row>,
    /// The header's column names, in file order.
    pub columns: Vec<String>,
    /// Joints of an arm run (the `q1…qn` columns), 0 for the point robot.
    pub joints: usize,
}

fn csv_error(e: csv::Error) -> CsvError {
    CsvError {
        line: e.position().map(|p| p.line()),
        message: e.to_string(),
    }
}

fn number(s: &str) -> Option<f64> {
    let s = s.trim();
    if s.is_empty() {
        Some(f64::NAN)
    } else {
        s.parse().ok()
    }
}

/// Reads trajectory.csv text.
pub fn read_trajectory(text: &str) -> Result<Trajectory, CsvError> {
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_reader(text.as_bytes());
    let headers = rdr.headers().map_err(csv_error)?.clone();
    let columns: Vec<String> = headers.iter().map(|h| h.trim().to_string()).collect();
    let index: HashMap<&str, usize> = columns
        .iter()
        .enumerate()
        .map(|(i, h)| (h.as_str(), i))
        .collect();
    let missing: Vec<&str> = TRAJECTORY_HEADER
        .split(',')
        .filter(|c| !index.contains_key(c))
        .collect();
    if !missing.is_empty() {
        return Err(CsvError {
            line: Some(1),
            message: format!("missing column(s) {}", missing.join(", ")),
        });
    }
    let joints = (1..=MAX_LINKS)
        .take_while(|j| index.contains_key(format!("q{j}").as_str()))
        .count();
    let joint_cols: Vec<[Option<usize>; 3]> = (1..=joints)
        .map(|j| ["q", "qd", "tau"].map(|p| index.get(format!("{p}{j}").as_str()).copied()))
        .collect();
    let col = |name: &str| index.get(name).copied();
    let mut rows: Vec<Row> = Vec::new();
    let mut record = csv::StringRecord::new();
    loop {
        match rdr.read_record(&mut record) {
            Ok(false) => break,
            Ok(true) => {}
            Err(e) => return Err(csv_error(e)),
        }
        let line = record.position().map(|p| p.line());
        let bad = |message: String| CsvError { line, message };
        let get = |name: &str| -> Result<f64, CsvError> {
            match col(name) {
                None => Ok(f64::NAN),
                Some(i) => {
                    let s = record.get(i).unwrap_or("");
                    number(s).ok_or_else(|| bad(format!("column `{name}`: `{s}` is not a number")))
                }
            }
        };
        let pair = |a: &str, b: &str| -> Result<Vec2, CsvError> { Ok(Vec2::new(get(a)?, get(b)?)) };
        let mode_s = record.get(index["mode"]).map(str::trim).unwrap_or("");
        let mode: Mode = parse_mode(mode_s).ok_or_else(|| {
            bad(format!(
                "column `mode`: expected `free` or `contact`, found `{mode_s}`"
            ))
        })?;
        let armed = match col("armed").map(|i| record.get(i).unwrap_or("").trim()) {
            None | Some("") | Some("0") => false,
            Some("1") => true,
            Some(s) => return Err(bad(format!("column `armed`: expected 0 or 1, found `{s}`"))),
        };
        let episode = match col("episode").map(|i| record.get(i).unwrap_or("").trim()) {
            None | Some("") => 0,
            Some(s) => s
                .parse()
                .map_err(|_| bad(format!("column `episode`: `{s}` is not a whole number")))?,
        };
        let joints_row = if joints > 0 {
            let mut j = JointRow {
                n: joints,
                q: [0.0; MAX_LINKS],
                qd: [0.0; MAX_LINKS],
                tau: [0.0; MAX_LINKS],
            };
            for (k, cols) in joint_cols.iter().enumerate() {
                for (which, c) in cols.iter().enumerate() {
                    let v = match c {
                        None => f64::NAN,
                        Some(i) => {
                            let s = record.get(*i).unwrap_or("");
                            number(s).ok_or_else(|| {
                                bad(format!("column `{}`: `{s}` is not a number", columns[*i]))
                            })?
                        }
                    };
                    [&mut j.q, &mut j.qd, &mut j.tau][which][k] = v;
                }
            }
            Some(j)
        } else {
            None
        };
        let switched = rows.last().is_some_and(|p| p.mode != mode);
        rows.push(Row {
            t: get("t")?,
            mode,
            x: pair("x", "y")?,
            v: pair("vx", "vy")?,
            f: pair("fx", "fy")?,
            f_true: get("f_true")?,
            penetration: get("penetration")?,
            phi: get("phi")?,
            grad: pair("grad_x", "grad_y")?,
            force_integral: get("force_integral")?,
            curvature_accel: get("a_curv")?,
            eta: pair("eta_x", "eta_y")?,
            tau: pair("tau_x", "tau_y")?,
            u: pair("ux", "uy")?,
            guards: GuardTerms {
                g_force: get("g_force")?,
                g_phi: get("g_phi")?,
                g_dir: get("g_dir")?,
                g_speed: get("g_speed")?,
            },
            armed,
            episode,
            switched,
            joints: joints_row,
        });
    }
    Ok(Trajectory {
        rows,
        columns,
        joints,
    })
}

/// Reads events.csv text (columns by name; extra columns ignored).
pub fn read_events(text: &str) -> Result<Vec<EventRow>, CsvError> {
    #[derive(serde::Deserialize)]
    struct Raw {
        episode: u32,
        t_hit: f64,
        x_hit: f64,
        y_hit: f64,
        speed_hit: f64,
        phi_hit: f64,
        t_exit: Option<f64>,
        x_exit: Option<f64>,
        y_exit: Option<f64>,
        speed_exit: Option<f64>,
        phi_exit: Option<f64>,
        neg_grad_dot_eta_exit: Option<f64>,
        eta_exit_x: Option<f64>,
        eta_exit_y: Option<f64>,
        slide_sign: f64,
        tie_break: bool,
        exit_cause: EpisodeEnd,
    }
    let both = |a: Option<f64>, b: Option<f64>| Some(Vec2::new(a?, b?));
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    rdr.deserialize::<Raw>()
        .map(|r| {
            let r = r.map_err(csv_error)?;
            Ok(EventRow {
                episode: r.episode,
                t_hit: r.t_hit,
                x_hit: Vec2::new(r.x_hit, r.y_hit),
                speed_hit: r.speed_hit,
                phi_hit: r.phi_hit,
                t_exit: r.t_exit,
                x_exit: both(r.x_exit, r.y_exit),
                speed_exit: r.speed_exit,
                phi_exit: r.phi_exit,
                neg_grad_dot_eta_exit: r.neg_grad_dot_eta_exit,
                eta_exit: both(r.eta_exit_x, r.eta_exit_y),
                slide_sign: r.slide_sign,
                tie_break: r.tie_break,
                exit_cause: r.exit_cause,
            })
        })
        .collect()
}
