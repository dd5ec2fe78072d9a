//! Reading a run directory through the simulator's run-record schema
//! ([`forcenav_sim::record`]): trajectory.csv into [`Row`]s and events.csv into
//! [`EventRow`]s with [`forcenav_sim::record::csv`], and the derived quantities the figures
//! plot (the record's [`Row::v_nc`] and [`Row::x3`]; [`RowExt`]: ‖ẋ‖₁, ‖f‖, the position).
//! A run in space (trajectory.csv with `z`, `vz`, …; events.csv with `z_hit`, …) is read the
//! same way, the simulator's reader taking every column it knows by name, and the z
//! components added by name into `Row<3>`s and `EventRow<3>`s.
//!
//! summary.json and stability.json are read into the record's [`Summary`] and
//! [`StabilityReport`](forcenav_sim::record::StabilityReport) with
//! [`forcenav_sim::record::json::from_json`], which reads
//! a `null` where a number is expected as NaN: serde_json writes a non-finite f64 (a speed
//! ratio 0/0, say) as `null` and would otherwise refuse to read it back.
//!
//! What it is not: no parser of its own beyond the z columns (the column names and their
//! meaning are the simulator's), no figure and no check of the run's numbers; the loaded [`crate::RunData`]
//! is what the figures, the animation and the report read.

use std::fs;
use std::path::{Path, PathBuf};

use forcenav_sim::record::csv::CsvError;
use forcenav_sim::record::{EventRow, Row};

use crate::ReportError;

/// Quantities the figures plot that the record's [`Row`] does not define (V_nc and x₃ are
/// [`Row::v_nc`] and [`Row::x3`], the simulator's own, as it writes them), for a row of any
/// dimension.
pub trait RowExt {
    /// ‖ẋ‖₁ = |vx| + |vy| (+ |vz| in space) (m/s), the speed of the paper's Fig. 6.
    fn speed_l1(&self) -> f64;
    /// ‖f‖ of the measured force (N), noise included (the `f` column).
    fn force_norm(&self) -> f64;
    /// The position's first two coordinates (m): the position in the plane, its top view
    /// (x, y) in space.
    fn xy(&self) -> (f64, f64);
}

impl<const D: usize> RowExt for Row<D> {
    fn speed_l1(&self) -> f64 {
        self.v.iter().map(|c| c.abs()).sum()
    }

    fn force_norm(&self) -> f64 {
        self.f.norm()
    }

    fn xy(&self) -> (f64, f64) {
        (self.x[0], self.x[1])
    }
}

/// A CSV error of the run record as the report's error on `path`.
fn parse_err(path: &Path, e: CsvError) -> ReportError {
    ReportError::Parse {
        path: path.to_path_buf(),
        line: e.line,
        message: e.message,
    }
}

/// Parses trajectory.csv text into rows.
pub(crate) fn parse_trajectory(path: &Path, text: &str) -> Result<Vec<Row>, ReportError> {
    forcenav_sim::record::csv::read_trajectory(text)
        .map(|t| t.rows)
        .map_err(|e| parse_err(path, e))
}

/// Parses events.csv text into episodes.
pub(crate) fn parse_events(path: &Path, text: &str) -> Result<Vec<EventRow>, ReportError> {
    forcenav_sim::record::csv::read_events(text).map_err(|e| parse_err(path, e))
}

/// The columns `names` of a CSV text, by name, one array per record in that order: the
/// first `required` of them must be in the header, the others read as NaN when absent (an
/// empty cell is NaN too). Errors name `path`, the line and the column.
fn z_columns(
    path: &Path,
    text: &str,
    names: &[&str],
    required: usize,
) -> Result<Vec<Vec<f64>>, ReportError> {
    let bad = |line: Option<u64>, message: String| ReportError::Parse {
        path: path.to_path_buf(),
        line,
        message,
    };
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let head = rdr
        .headers()
        .map_err(|e| bad(Some(1), e.to_string()))?
        .clone();
    let index: Vec<Option<usize>> = names
        .iter()
        .map(|n| head.iter().position(|h| h == *n))
        .collect();
    let missing: Vec<&str> = names[..required]
        .iter()
        .zip(&index)
        .filter(|(_, i)| i.is_none())
        .map(|(n, _)| *n)
        .collect();
    if !missing.is_empty() {
        return Err(bad(
            Some(1),
            format!("missing column(s) {} of a run in space", missing.join(", ")),
        ));
    }
    let mut out = Vec::new();
    for record in rdr.records() {
        let record = record.map_err(|e| bad(e.position().map(|p| p.line()), e.to_string()))?;
        let line = record.position().map(|p| p.line());
        let mut v = Vec::with_capacity(names.len());
        for (name, i) in names.iter().zip(&index) {
            let s = i.and_then(|i| record.get(i)).unwrap_or("").trim();
            v.push(if s.is_empty() {
                f64::NAN
            } else {
                s.parse()
                    .map_err(|_| bad(line, format!("column `{name}`: `{s}` is not a number")))?
            });
        }
        out.push(v);
    }
    Ok(out)
}

/// A planar vector and a z component as a 3-vector.
fn lift(v: forcenav_control::math::Vec2, z: f64) -> forcenav_control::math::Vec3 {
    forcenav_control::math::vec3(v.x, v.y, z)
}

/// Parses a 3-D trajectory.csv (`TRAJECTORY_HEADER_3D`): every column the simulator's
/// reader knows by name, the z components (`z`, `vz`, `fz`, `grad_z`, `eta_z`, `tau_z`,
/// `uz`) added by name.
pub(crate) fn parse_trajectory3(path: &Path, text: &str) -> Result<Vec<Row<3>>, ReportError> {
    let planar = parse_trajectory(path, text)?;
    let names = ["z", "vz", "fz", "grad_z", "eta_z", "tau_z", "uz"];
    let z = z_columns(path, text, &names, 1)?;
    if z.len() != planar.len() {
        return Err(ReportError::Parse {
            path: path.to_path_buf(),
            line: None,
            message: format!("{} rows read, {} with z columns", planar.len(), z.len()),
        });
    }
    Ok(planar
        .iter()
        .zip(&z)
        .map(|(r, z)| Row {
            t: r.t,
            mode: r.mode,
            x: lift(r.x, z[0]),
            v: lift(r.v, z[1]),
            f: lift(r.f, z[2]),
            f_true: r.f_true,
            penetration: r.penetration,
            phi: r.phi,
            grad: lift(r.grad, z[3]),
            force_integral: r.force_integral,
            curvature_accel: r.curvature_accel,
            eta: lift(r.eta, z[4]),
            tau: lift(r.tau, z[5]),
            u: lift(r.u, z[6]),
            guards: r.guards,
            armed: r.armed,
            episode: r.episode,
            switched: r.switched,
            joints: None,
        })
        .collect())
}

/// Parses a 3-D events.csv (`EVENTS_HEADER_3D`): the simulator's reader, the z components
/// (`z_hit`, required; `z_exit`, `eta_exit_z`) added by name.
pub(crate) fn parse_events3(path: &Path, text: &str) -> Result<Vec<EventRow<3>>, ReportError> {
    let planar = parse_events(path, text)?;
    let z = z_columns(path, text, &["z_hit", "z_exit", "eta_exit_z"], 1)?;
    if z.len() != planar.len() {
        return Err(ReportError::Parse {
            path: path.to_path_buf(),
            line: None,
            message: format!("{} episodes read, {} with z columns", planar.len(), z.len()),
        });
    }
    let both = |p: Option<forcenav_control::math::Vec2>, z: f64| {
        p.filter(|_| z.is_finite()).map(|p| lift(p, z))
    };
    Ok(planar
        .into_iter()
        .zip(&z)
        .map(|(e, z)| EventRow {
            episode: e.episode,
            t_hit: e.t_hit,
            x_hit: lift(e.x_hit, z[0]),
            speed_hit: e.speed_hit,
            phi_hit: e.phi_hit,
            t_exit: e.t_exit,
            x_exit: both(e.x_exit, z[1]),
            speed_exit: e.speed_exit,
            phi_exit: e.phi_exit,
            neg_grad_dot_eta_exit: e.neg_grad_dot_eta_exit,
            eta_exit: both(e.eta_exit, z[2]),
            slide_sign: e.slide_sign,
            tie_break: e.tie_break,
            exit_cause: e.exit_cause,
        })
        .collect())
}

/// Reads a whole file, naming it in the error; when `path` does not exist but `path.gz`
/// does (the report's compacted runs gzip `stability.json`), the decompressed `path.gz`.
pub(crate) fn read(path: PathBuf) -> Result<(PathBuf, String), ReportError> {
    let gz = gz_path(&path);
    if !path.exists() && gz.is_file() {
        return match read_gz(&gz) {
            Ok(s) => Ok((gz, s)),
            Err(source) => Err(ReportError::Io { path: gz, source }),
        };
    }
    match fs::read_to_string(&path) {
        Ok(s) => Ok((path, s)),
        Err(source) => Err(ReportError::Io { path, source }),
    }
}

/// `path` with `.gz` appended.
pub(crate) fn gz_path(path: &Path) -> PathBuf {
    let mut s = path.as_os_str().to_os_string();
    s.push(".gz");
    PathBuf::from(s)
}

/// The text of a gzipped file.
fn read_gz(path: &Path) -> std::io::Result<String> {
    use std::io::Read as _;
    let mut s = String::new();
    flate2::read::GzDecoder::new(fs::File::open(path)?).read_to_string(&mut s)?;
    Ok(s)
}

/// The text of a run file `path` (`dir/stability.json`, say), or of `path.gz` when only the
/// gzipped file exists, as the report's compacted runs hold `stability.json`. Errors name
/// the file read.
///
/// ```
/// let dir = std::env::temp_dir().join(format!("forcenav-doc-gz-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// std::fs::write(dir.join("a.txt"), "plain").unwrap();
/// assert_eq!(forcenav_report::read_run_text(&dir.join("a.txt")).unwrap(), "plain");
/// assert!(forcenav_report::read_run_text(&dir.join("none.txt")).is_err());
/// # std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn read_run_text(path: &Path) -> Result<String, ReportError> {
    read(path.to_path_buf()).map(|(_, s)| s)
}

/// A row at time `t` in `mode` with every other number NaN (absent columns), not armed,
/// episode 0 and no joints: for tests that build trajectories by hand.
#[cfg(test)]
pub(crate) fn test_row(t: f64, mode: forcenav_sim::record::Mode) -> Row {
    use forcenav_control::math::Vec2;
    use forcenav_control::supervisor::GuardTerms;
    let nan = f64::NAN;
    let v = Vec2::new(nan, nan);
    Row {
        t,
        mode,
        x: v,
        v,
        f: v,
        f_true: nan,
        penetration: nan,
        phi: nan,
        grad: v,
        force_integral: nan,
        curvature_accel: nan,
        eta: v,
        tau: v,
        u: v,
        guards: GuardTerms {
            g_force: nan,
            g_phi: nan,
            g_dir: nan,
            g_speed: nan,
        },
        armed: false,
        episode: 0,
        switched: false,
        joints: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use forcenav_sim::record::Mode;

    #[test]
    fn trajectory_through_the_record_schema() {
        let text = "q1,t,mode,x,y,vx,vy,fx,fy,f,f_true,penetration,phi,grad_x,grad_y,v_nc,q2\n\
                    0.5,0,free,0.6,0.25,0,0,0,0,0,0,0,0.1,0,0,0.1,-1\n\
                    0.6,0.001,contact,0.6,0.25,-1,2,3,4,5,0,0,0.1,0,0,0.1,NaN\n";
        let rows = parse_trajectory(Path::new("t.csv"), text).unwrap();
        assert_eq!(rows.len(), 2);
        assert_eq!(rows[1].mode, Mode::Contact);
        assert_eq!(rows[1].speed_l1(), 3.0);
        assert_eq!(rows[1].force_norm(), 5.0);
        assert_eq!(rows[1].v_nc(), 0.5 * 5.0 + 0.1);
        let j = rows[0].joints.unwrap();
        assert_eq!((j.n, j.q[0], j.q[1]), (2, 0.5, -1.0));
        assert!(rows[1].joints.unwrap().q[1].is_nan());
        assert!(rows[0].x3(1e3).is_nan());
    }

    #[test]
    fn trajectory_errors_name_the_file_column_and_line() {
        let text = "t,mode,x,y\n0,free,0,0\n";
        let e = parse_trajectory(Path::new("t.csv"), text).unwrap_err();
        assert!(e.to_string().contains("missing column(s) vx"), "{e}");
        let text = "t,mode,x,y,vx,vy,fx,fy,f,f_true,penetration,phi,grad_x,grad_y,v_nc\n\
                    0,free,0,0,0,0,0,0,0,0,0,0,0,0,0\n\
                    0,flying,0,0,0,0,0,0,0,0,0,0,0,0,0\n";
        let e = parse_trajectory(Path::new("t.csv"), text).unwrap_err();
        let s = e.to_string();
        assert!(s.contains("t.csv") && s.contains("line 3"), "{s}");
        assert!(s.contains("flying"), "{s}");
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
        let exit = ev[0].x_exit.unwrap();
        assert_eq!((exit.x, exit.y), (0.51, 0.33));
        assert!(ev[0].exit_cause.is_guard());
        assert_eq!(ev[1].x_exit, None);
        assert!(ev[1].tie_break);
        assert_eq!(
            ev[1].exit_cause,
            forcenav_sim::record::EpisodeEnd::Run(forcenav_sim::record::Termination::Horizon)
        );
    }
}
