//! Compacting the report's run directories once the figures are drawn, so that `report/`
//! stays small (under 50 MB): each run's `trajectory.csv` keeps, byte for byte, the header,
//! the first and the last row, every [`COMPACT_STRIDE`]-th row and every switch row (where
//! the mode changes) with its neighbours, which is what an independent checker needs to
//! recompute every episode, its hit, exit and guard; `stability.json`
//! (thousands of entries for the noise runs) is gzipped to `stability.json.gz`, which
//! [`crate::load_run`] reads as well.
//!
//! What it is not: the figures and the prose are written from the uncompacted run before
//! this (every [`super::REPORT_EVERY`]-th control sample); nothing is recomputed here and no
//! number is rounded: the kept lines are the simulator's own.

use std::io::Write as _;
use std::path::Path;

use forcenav_sim::output::OutputError;

use super::io;
use crate::{Mode, Row};

/// Of the rows away from the switches, every `COMPACT_STRIDE`-th of the report's logged rows
/// is kept: with [`super::REPORT_EVERY`] = 10 at 1 kHz, one row per 0.2 s (about 500 rows
/// for a 100 s run; the noise runs' switch rows dominate their files whatever the stride).
pub const COMPACT_STRIDE: usize = 20;

/// Indices of the rows that the compact trajectory keeps (increasing): the first and the
/// last, every `stride`-th, and every switch row (a row whose mode differs from the previous
/// row's) with its neighbours, the rows before and after it.
pub(super) fn kept_rows(modes: &[Mode], stride: usize) -> Vec<usize> {
    let n = modes.len();
    let switch = |i: usize| i > 0 && i < n && modes[i] != modes[i - 1];
    (0..n)
        .filter(|&i| {
            i == 0
                || i + 1 == n
                || i % stride.max(1) == 0
                || switch(i)
                || switch(i + 1)
                || (i > 0 && switch(i - 1))
        })
        .collect()
}

/// The rows `keep` of `rows`.
pub(super) fn pick<const D: usize>(rows: &[Row<D>], keep: &[usize]) -> Vec<Row<D>> {
    keep.iter().map(|&i| rows[i]).collect()
}

/// Rewrites `dir/trajectory.csv` with its header and the data lines `keep` (0-based data
/// rows, as [`kept_rows`] gives them, for a file of `n_rows` rows), and gzips
/// `dir/stability.json` into `dir/stability.json.gz` (removing the plain file).
///
/// Errors: [`OutputError::Io`] when a file cannot be read or written, or when the file does
/// not have `n_rows` data lines (it is then left as it was).
pub(super) fn compact_run(dir: &Path, keep: &[usize], n_rows: usize) -> Result<(), OutputError> {
    let p = dir.join("trajectory.csv");
    let text = std::fs::read_to_string(&p).map_err(io(&p))?;
    let mut lines = text.split_inclusive('\n');
    let head = lines.next().unwrap_or_default();
    let data: Vec<&str> = lines.collect();
    if data.len() != n_rows {
        return Err(OutputError::Io {
            path: p.clone(),
            source: std::io::Error::other(format!(
                "{} data lines where {n_rows} rows were read: not compacted",
                data.len()
            )),
        });
    }
    let mut out = String::with_capacity(head.len() + keep.len() * 512);
    out.push_str(head);
    for &i in keep {
        out.push_str(data[i]);
    }
    drop(data);
    std::fs::write(&p, out).map_err(io(&p))?;

    let st = dir.join("stability.json");
    if st.exists() {
        let bytes = std::fs::read(&st).map_err(io(&st))?;
        let gz = dir.join("stability.json.gz");
        let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::new(6));
        enc.write_all(&bytes).map_err(io(&gz))?;
        let packed = enc.finish().map_err(io(&gz))?;
        std::fs::write(&gz, packed).map_err(io(&gz))?;
        std::fs::remove_file(&st).map_err(io(&st))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use Mode::{Contact as C, Free as F};

    #[test]
    fn keeps_switch_rows_their_neighbours_the_ends_and_a_stride() {
        //            0  1  2  3  4  5  6  7  8  9 10 11 12 13 14 15 16 17 18 19 20 21 22
        let modes = [
            F, F, F, F, F, F, F, C, C, C, C, C, C, C, C, F, F, F, F, F, F, F, F,
        ];
        let k = kept_rows(&modes, 10);
        // 0 (first, stride), 6-8 (switch row 7 and its neighbours), 10 (stride), 14-16
        // (switch row 15 and its neighbours), 20 (stride), 22 (last).
        assert_eq!(k, vec![0, 6, 7, 8, 10, 14, 15, 16, 20, 22]);
        // The modes seen through the kept rows switch exactly where the full ones do.
        let seen: Vec<Mode> = k.iter().map(|&i| modes[i]).collect();
        let switches = |m: &[Mode]| m.windows(2).filter(|w| w[0] != w[1]).count();
        assert_eq!(switches(&seen), switches(&modes));
        assert_eq!(kept_rows(&[], 10), Vec::<usize>::new());
        assert_eq!(kept_rows(&[F], 10), vec![0]);
    }

    #[test]
    fn compacts_the_file_and_gzips_stability() {
        let dir = std::env::temp_dir().join(format!("forcenav-compact-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("trajectory.csv"),
            "t,mode\n0,free\n1,free\n2,contact\n",
        )
        .unwrap();
        std::fs::write(dir.join("stability.json"), "{\"verdict\": \"x\"}\n").unwrap();
        compact_run(&dir, &[0, 2], 3).unwrap();
        assert_eq!(
            std::fs::read_to_string(dir.join("trajectory.csv")).unwrap(),
            "t,mode\n0,free\n2,contact\n"
        );
        assert!(!dir.join("stability.json").exists());
        let back = crate::read_run_text(&dir.join("stability.json")).unwrap();
        assert_eq!(back, "{\"verdict\": \"x\"}\n");
        // A row count that does not match: an error, the file untouched.
        let e = compact_run(&dir, &[0], 5).unwrap_err();
        assert!(e.to_string().contains("not compacted"), "{e}");
        assert_eq!(
            std::fs::read_to_string(dir.join("trajectory.csv")).unwrap(),
            "t,mode\n0,free\n2,contact\n"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
