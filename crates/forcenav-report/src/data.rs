//! Reading a run directory through the simulator's run-record schema
//! ([`forcenav_sim::record`]): trajectory.csv into [`Row`]s and events.csv into
//! [`EventRow`]s with [`forcenav_sim::record::csv`], and the derived quantities the figures
//! plot (the record's [`Row::v_nc`] and [`Row::x3`]; [`RowExt`]: ‖ẋ‖₁, ‖f‖, the position).
//!
//! summary.json and stability.json are read into the record's [`Summary`] and
//! [`StabilityReport`](forcenav_sim::record::StabilityReport) with
//! [`forcenav_sim::record::json::from_json`], which reads
//! a `null` where a number is expected as NaN: serde_json writes a non-finite f64 (a speed
//! ratio 0/0, say) as `null` and would otherwise refuse to read it back.
//!
//! What it is not: no parser of its own (the column names and their meaning are the
//! simulator's), no figure and no check of the run's numbers; the loaded [`crate::RunData`]
//! is what the figures, the animation and the report read.

use std::fs;
use std::path::{Path, PathBuf};

use forcenav_sim::record::csv::CsvError;
use forcenav_sim::record::{EventRow, Row};

use crate::ReportError;

/// Quantities the figures plot that the record's [`Row`] does not define (V_nc and x₃ are
/// [`Row::v_nc`] and [`Row::x3`], the simulator's own, as it writes them).
pub trait RowExt {
    /// ‖ẋ‖₁ = |vx| + |vy| (m/s), the speed of the paper's Fig. 6.
    fn speed_l1(&self) -> f64;
    /// ‖f‖ of the measured force (N), noise included (the `f` column).
    fn force_norm(&self) -> f64;
    /// The position as a pair (m).
    fn xy(&self) -> (f64, f64);
}

impl RowExt for Row {
    fn speed_l1(&self) -> f64 {
        self.v.x.abs() + self.v.y.abs()
    }

    fn force_norm(&self) -> f64 {
        self.f.norm()
    }

    fn xy(&self) -> (f64, f64) {
        (self.x.x, self.x.y)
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
