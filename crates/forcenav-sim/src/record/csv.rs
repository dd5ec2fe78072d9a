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

/// The arm's column groups of trajectory.csv, after [`TRAJECTORY_EXTRA`]: each group a column
/// per joint j = 1…n (`q1`…`qn` the angles, `qd1`… the rates, `tau1`… the torques).
pub const JOINT_COLUMN_GROUPS: [&str; 3] = ["q", "qd", "tau"];

/// Every column name of trajectory.csv in order: [`TRAJECTORY_HEADER`], [`TRAJECTORY_EXTRA`],
/// then for an arm of `joints` joints each of [`JOINT_COLUMN_GROUPS`] (none for the point
/// robot, `joints` = 0).
///
/// ```
/// let c = forcenav_sim::record::csv::trajectory_columns(2);
/// assert_eq!(&c[..3], ["t", "mode", "x"]);
/// assert_eq!(&c[c.len() - 6..], ["q1", "q2", "qd1", "qd2", "tau1", "tau2"]);
/// ```
pub fn trajectory_columns(joints: usize) -> Vec<String> {
    let mut v: Vec<String> = TRAJECTORY_HEADER
        .split(',')
        .chain(TRAJECTORY_EXTRA.split(','))
        .map(str::to_string)
        .collect();
    for p in JOINT_COLUMN_GROUPS {
        v.extend((1..=joints).map(|j| format!("{p}{j}")));
    }
    v
}

/// The 3-D trajectory.csv's first columns: those of [`TRAJECTORY_HEADER`] with three
/// components per vector.
pub const TRAJECTORY_HEADER_3D: &str =
    "t,mode,x,y,z,vx,vy,vz,fx,fy,fz,f,f_true,penetration,phi,grad_x,grad_y,grad_z,v_nc";

/// The 3-D trajectory.csv's further columns: those of [`TRAJECTORY_EXTRA`] with three
/// components per vector.
pub const TRAJECTORY_EXTRA_3D: &str = "x3,force_integral,a_curv,eta_x,eta_y,eta_z,tau_x,tau_y,tau_z,ux,uy,uz,g_force,g_phi,g_dir,g_speed,armed,episode";

/// Every column name of trajectory.csv in order for a run in dimension `dim` (2 or 3): in the
/// plane [`trajectory_columns`]; in space [`TRAJECTORY_HEADER_3D`] and
/// [`TRAJECTORY_EXTRA_3D`] (the point robot only).
///
/// ```
/// let c = forcenav_sim::record::csv::trajectory_columns_in(3, 0);
/// assert_eq!(&c[2..11], ["x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz"]);
/// ```
pub fn trajectory_columns_in(dim: usize, joints: usize) -> Vec<String> {
    if dim == 3 {
        TRAJECTORY_HEADER_3D
            .split(',')
            .chain(TRAJECTORY_EXTRA_3D.split(','))
            .map(str::to_string)
            .collect()
    } else {
        trajectory_columns(joints)
    }
}

/// Header of events.csv in space: [`EVENTS_HEADER`] with three components per position and
/// normal.
pub const EVENTS_HEADER_3D: &str = "episode,t_hit,x_hit,y_hit,z_hit,speed_hit,phi_hit,t_exit,x_exit,y_exit,z_exit,speed_exit,phi_exit,neg_grad_dot_eta_exit,eta_exit_x,eta_exit_y,eta_exit_z,slide_sign,tie_break,exit_cause";

/// Header of events.csv.
pub const EVENTS_HEADER: &str = "episode,t_hit,x_hit,y_hit,speed_hit,phi_hit,t_exit,x_exit,y_exit,speed_exit,phi_exit,neg_grad_dot_eta_exit,eta_exit_x,eta_exit_y,slide_sign,tie_break,exit_cause";

/// Appends `x` to `out` exactly as `write!(out, "{x}")` does (Rust's `Display` for f64: the
/// shortest digits that read back to the same f64, laid out without exponent, `-0` for
/// negative zero, `NaN`, `inf`, `-inf`, an integer without `.0`), faster:
/// the shortest digits come from the `ryu` crate (the same shortest, closest digits: proptest
/// `write_f64_prints_what_display_prints` over arbitrary bit patterns) and are re-laid out
/// here. The trajectory writer ([`crate::output::format_row`]) formats every number with it.
pub fn write_f64(out: &mut String, x: f64) {
    if !x.is_finite() {
        out.push_str(if x.is_nan() {
            "NaN"
        } else if x > 0.0 {
            "inf"
        } else {
            "-inf"
        });
        return;
    }
    if x == 0.0 {
        out.push_str(if x.is_sign_negative() { "-0" } else { "0" });
        return;
    }
    let mut buf = ryu::Buffer::new();
    let s = buf.format_finite(x).as_bytes();
    let (neg, s) = match s.split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, s),
    };
    // The printed form is d.ddd, ddd.d, 0.000ddd or d.ddde±n: gather the significant digits
    // (at most 17) and the position of the decimal point relative to them.
    let (mantissa, exp) = match s.iter().position(|&c| c == b'e') {
        Some(i) => {
            let e = std::str::from_utf8(&s[i + 1..])
                .ok()
                .and_then(|e| e.parse::<i32>().ok())
                .unwrap_or(0);
            (&s[..i], e)
        }
        None => (s, 0),
    };
    let mut digits = [0u8; 40];
    let mut n = 0usize;
    let mut point = None;
    for &c in mantissa {
        if c == b'.' {
            point = Some(n);
        } else if n < digits.len() {
            digits[n] = c;
            n += 1;
        }
    }
    let mut pos = point.unwrap_or(n) as i32 + exp;
    let lead = digits[..n].iter().take_while(|&&c| c == b'0').count();
    pos -= lead as i32;
    let mut d = &digits[lead..n];
    while let Some((&b'0', rest)) = d.split_last() {
        d = rest;
    }
    // Ties: when x lies exactly halfway between two shortest candidates, ryu picks the one
    // with the even last digit and `{}` the upper one.
    let mut bumped = [0u8; 41];
    if is_lower_of_a_tie(x, d, pos) {
        let mut k = d.len();
        bumped[1..=k].copy_from_slice(d);
        loop {
            if bumped[k] == b'9' {
                bumped[k] = b'0';
                k -= 1;
            } else {
                bumped[k] = if k == 0 { b'1' } else { bumped[k] + 1 };
                break;
            }
        }
        let len = d.len();
        let (start, grew) = if k == 0 { (0, 1) } else { (1, 0) };
        pos += grew;
        let mut end = len + 1;
        while end > start + 1 && bumped[end - 1] == b'0' {
            end -= 1;
        }
        d = &bumped[start..end];
    }
    if neg {
        out.push('-');
    }
    // ASCII digits only from here on.
    fn digits_str(b: &[u8]) -> &str {
        std::str::from_utf8(b).unwrap_or_default()
    }
    if pos <= 0 {
        out.push_str("0.");
        for _ in 0..-pos {
            out.push('0');
        }
        out.push_str(digits_str(d));
    } else if pos as usize >= d.len() {
        out.push_str(digits_str(d));
        for _ in 0..pos as usize - d.len() {
            out.push('0');
        }
    } else {
        let (int, frac) = d.split_at(pos as usize);
        out.push_str(digits_str(int));
        out.push('.');
        out.push_str(digits_str(frac));
    }
}

/// Whether |x| is exactly the midpoint between the decimal `digits` (point after `pos` of
/// them) and the next decimal up at the same precision: |x| = (10·D + 5)·10^q, D the digits
/// as an integer and q the exponent of the extra 5. Exact, in integers: with |x| = M·2^E and
/// M odd, (10·D + 5)·10^q is odd·2^q·5^q, so a tie needs q = E < 0 and M·5^(−q) = 10·D + 5.
/// (q ≥ 0 would need an odd M ≥ 10·D + 5 > 2^53 for the 16–17 digits a tie takes.)
fn is_lower_of_a_tie(x: f64, digits: &[u8], pos: i32) -> bool {
    if digits.is_empty() || digits.len() > 17 {
        return false;
    }
    let q = pos - digits.len() as i32 - 1;
    if q >= 0 {
        return false;
    }
    let bits = x.abs().to_bits();
    let (exp_bits, frac) = ((bits >> 52) as i32, bits & ((1u64 << 52) - 1));
    let (mut m, mut e) = if exp_bits == 0 {
        (frac, -1074)
    } else {
        (frac | (1u64 << 52), exp_bits - 1075)
    };
    if m == 0 {
        return false;
    }
    let t = m.trailing_zeros();
    m >>= t;
    e += t as i32;
    let j = -q;
    if e != q || j > 27 {
        return false;
    }
    let mut d: u128 = 0;
    for &c in digits {
        d = d * 10 + (c - b'0') as u128;
    }
    (m as u128) * 5u128.pow(j as u32) == 10 * d + 5
}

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

/// trajectory.csv's header read: the column names, where each is, and the arm's joint
/// columns.
struct Header {
    /// The column names, trimmed, in file order.
    columns: Vec<String>,
    /// Column index by name.
    index: HashMap<String, usize>,
    /// Joints of an arm run (the `q1…qn` columns), 0 for the point robot.
    joints: usize,
    /// Per joint, the columns of q, q̇ and τ (absent ones `None`).
    joint_cols: Vec<[Option<usize>; 3]>,
}

impl Header {
    /// The header `headers`; an error names the columns of [`TRAJECTORY_HEADER`] it lacks.
    fn read(headers: &csv::StringRecord) -> Result<Header, CsvError> {
        let columns: Vec<String> = headers.iter().map(|h| h.trim().to_string()).collect();
        let index: HashMap<String, usize> = columns
            .iter()
            .enumerate()
            .map(|(i, h)| (h.clone(), i))
            .collect();
        let missing: Vec<&str> = TRAJECTORY_HEADER
            .split(',')
            .filter(|c| !index.contains_key(*c))
            .collect();
        if !missing.is_empty() {
            return Err(CsvError {
                line: Some(1),
                message: format!("missing column(s) {}", missing.join(", ")),
            });
        }
        let joints = (1..=MAX_LINKS)
            .take_while(|j| index.contains_key(format!("{}{j}", JOINT_COLUMN_GROUPS[0]).as_str()))
            .count();
        let joint_cols: Vec<[Option<usize>; 3]> = (1..=joints)
            .map(|j| JOINT_COLUMN_GROUPS.map(|p| index.get(format!("{p}{j}").as_str()).copied()))
            .collect();
        Ok(Header {
            columns,
            index,
            joints,
            joint_cols,
        })
    }

    /// The index of column `name`, if present.
    fn col(&self, name: &str) -> Option<usize> {
        self.index.get(name).copied()
    }
}

/// Reads trajectory.csv text.
pub fn read_trajectory(text: &str) -> Result<Trajectory, CsvError> {
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_reader(text.as_bytes());
    let header = Header::read(rdr.headers().map_err(csv_error)?)?;
    let mut rows: Vec<Row> = Vec::new();
    let mut record = csv::StringRecord::new();
    loop {
        match rdr.read_record(&mut record) {
            Ok(false) => break,
            Ok(true) => {}
            Err(e) => return Err(csv_error(e)),
        }
        let row = read_row(&record, &header, rows.last().map(|p| p.mode))?;
        rows.push(row);
    }
    Ok(Trajectory {
        rows,
        columns: header.columns,
        joints: header.joints,
    })
}

/// One record of trajectory.csv as a [`Row`]; `prev` is the previous row's mode (the row
/// is `switched` when its mode differs).
fn read_row(
    record: &csv::StringRecord,
    header: &Header,
    prev: Option<Mode>,
) -> Result<Row, CsvError> {
    let line = record.position().map(|p| p.line());
    let bad = |message: String| CsvError { line, message };
    let get = |name: &str| -> Result<f64, CsvError> {
        match header.col(name) {
            None => Ok(f64::NAN),
            Some(i) => {
                let s = record.get(i).unwrap_or("");
                number(s).ok_or_else(|| bad(format!("column `{name}`: `{s}` is not a number")))
            }
        }
    };
    let pair = |a: &str, b: &str| -> Result<Vec2, CsvError> { Ok(Vec2::new(get(a)?, get(b)?)) };
    let (mode, armed, episode) = read_flags(record, header, &bad)?;
    let joints = read_joints(record, header, &bad)?;
    let switched = prev.is_some_and(|p| p != mode);
    Ok(Row {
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
        joints,
    })
}

/// A record's mode, `armed` flag (absent or empty: false) and episode number (absent or
/// empty: 0); `bad` makes the error of a malformed one.
fn read_flags(
    record: &csv::StringRecord,
    header: &Header,
    bad: &impl Fn(String) -> CsvError,
) -> Result<(Mode, bool, u32), CsvError> {
    let mode_s = record
        .get(header.index["mode"])
        .map(str::trim)
        .unwrap_or("");
    let mode: Mode = parse_mode(mode_s).ok_or_else(|| {
        bad(format!(
            "column `mode`: expected `free` or `contact`, found `{mode_s}`"
        ))
    })?;
    let armed = match header
        .col("armed")
        .map(|i| record.get(i).unwrap_or("").trim())
    {
        None | Some("") | Some("0") => false,
        Some("1") => true,
        Some(s) => return Err(bad(format!("column `armed`: expected 0 or 1, found `{s}`"))),
    };
    let episode = match header
        .col("episode")
        .map(|i| record.get(i).unwrap_or("").trim())
    {
        None | Some("") => 0,
        Some(s) => s
            .parse()
            .map_err(|_| bad(format!("column `episode`: `{s}` is not a whole number")))?,
    };
    Ok((mode, armed, episode))
}

/// A record's joint columns (q, q̇, τ per joint; an absent column NaN), `None` for the point
/// robot; `bad` makes the error of a malformed number.
fn read_joints(
    record: &csv::StringRecord,
    header: &Header,
    bad: &impl Fn(String) -> CsvError,
) -> Result<Option<JointRow>, CsvError> {
    if header.joints == 0 {
        return Ok(None);
    }
    let mut j = JointRow {
        n: header.joints,
        q: [0.0; MAX_LINKS],
        qd: [0.0; MAX_LINKS],
        tau: [0.0; MAX_LINKS],
    };
    for (k, cols) in header.joint_cols.iter().enumerate() {
        for (which, c) in cols.iter().enumerate() {
            let v = match c {
                None => f64::NAN,
                Some(i) => {
                    let s = record.get(*i).unwrap_or("");
                    number(s).ok_or_else(|| {
                        bad(format!(
                            "column `{}`: `{s}` is not a number",
                            header.columns[*i]
                        ))
                    })?
                }
            };
            [&mut j.q, &mut j.qd, &mut j.tau][which][k] = v;
        }
    }
    Ok(Some(j))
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

#[cfg(test)]
mod format_tests {
    use super::write_f64;
    use proptest::prelude::*;

    fn check(x: f64) {
        let mut s = String::new();
        write_f64(&mut s, x);
        assert_eq!(s, format!("{x}"), "bits {:#x}", x.to_bits());
    }

    #[test]
    fn write_f64_prints_what_display_prints_at_the_edges() {
        for x in [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            0.3,
            1e-3,
            1.5e-5,
            1e-7,
            123456.789,
            1e15,
            1e16,
            1e17,
            1e21,
            1e22,
            1e23,
            9007199254740993.0,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            f64::EPSILON,
            std::f64::consts::PI,
            f64::NAN,
            -f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            57.784,
            9.999e-5,
            2.0f64.powi(60),
            2.0f64.powi(-60),
            // Halfway between two shortest candidates: `{}` takes the upper (…353.3), ryu
            // the even one (…353.2).
            f64::from_bits(0x430edb1541bd73ca),
        ] {
            check(x);
        }
        for e in -330..310 {
            check(10f64.powi(e));
            check(-1.2345678901234567 * 10f64.powi(e));
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(20_000))]
        #[test]
        fn write_f64_prints_what_display_prints(bits in any::<u64>()) {
            check(f64::from_bits(bits));
        }

        #[test]
        fn write_f64_prints_what_display_prints_for_run_like_numbers(
            m in -1e4f64..1e4, e in -12i32..6
        ) {
            check(m * 10f64.powi(e));
        }
    }
}
