//! The planar arm as the report draws it: joint positions from relative joint angles, the
//! link lengths a run's scenario names (the built-in `paper-3r`, a URDF), and link lengths
//! fitted to the logged tip when neither is known. Used by the animation and the arm
//! figures alike.
//!
//! What it is not: the controller's or the simulator's kinematics (`forcenav-control` has
//! the arm model); this is a copy kept in one place until the run record carries the link
//! lengths and the figures use that model.

use std::path::{Path, PathBuf};

use crate::{RunData, TrajRow};

/// Link lengths of the built-in `paper-3r` arm (m).
pub(crate) const PAPER_3R: [f64; 3] = [0.4, 0.3, 0.1];

/// Where a run's link lengths came from.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum LinkSource {
    /// `robot.arm.builtin = "paper-3r"`.
    Paper3r,
    /// The URDF `robot.arm.urdf`, read from this path.
    Urdf(PathBuf),
}

/// The link lengths the scenario of `run` names, in order of preference: the built-in
/// `paper-3r`'s, then the URDF's at each path that loads (as given, then relative to the
/// run directory). Empty when the run has no arm or its URDF cannot be read.
pub(crate) fn scenario_links(run: &RunData) -> Vec<(Vec<f64>, LinkSource)> {
    let mut out = Vec::new();
    let Some(arm) = &run.spec.robot.arm else {
        return out;
    };
    if arm.builtin.as_deref() == Some("paper-3r") {
        out.push((PAPER_3R.to_vec(), LinkSource::Paper3r));
    }
    if let Some(urdf) = &arm.urdf {
        let p = Path::new(urdf);
        for path in [p.to_path_buf(), run.dir.join(p)] {
            if let Ok(model) = forcenav_control::urdf::load_arm(&path) {
                let l = model.links().iter().map(|l| l.length).collect();
                out.push((l, LinkSource::Urdf(path)));
            }
        }
    }
    out
}

/// Joint positions (base, joints, tip) of a planar chain with its base at the origin and
/// relative joint angles `q`.
pub(crate) fn forward(links: &[f64], q: &[f64]) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(links.len() + 1);
    let (mut phi, mut x, mut y) = (0.0, 0.0, 0.0);
    out.push((x, y));
    for (l, qi) in links.iter().zip(q) {
        phi += qi;
        x += l * phi.cos();
        y += l * phi.sin();
        out.push((x, y));
    }
    out
}

/// RMS distance between the tip of `links` at the logged `q` and the logged (x, y).
pub(crate) fn tip_error(links: &[f64], qs: &[Vec<f64>], rows: &[TrajRow]) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for (q, r) in qs.iter().zip(rows) {
        let tip = *forward(links, q).last().expect("base is pushed");
        let d2 = (tip.0 - r.x).powi(2) + (tip.1 - r.y).powi(2);
        if d2.is_finite() {
            s += d2;
            n += 1;
        }
    }
    if n == 0 {
        f64::INFINITY
    } else {
        (s / n as f64).sqrt()
    }
}

/// Link lengths fitted to the logged tip positions by least squares (the tip is linear in
/// the lengths given the angles); `None` when the angles do not determine them.
pub(crate) fn fit_links(qs: &[Vec<f64>], rows: &[TrajRow], n: usize) -> Option<Vec<f64>> {
    let mut a = vec![vec![0.0; n + 1]; n];
    for (q, r) in qs.iter().zip(rows) {
        if !(r.x.is_finite() && r.y.is_finite() && q.iter().all(|v| v.is_finite())) {
            continue;
        }
        let mut phi = 0.0;
        let mut c = Vec::with_capacity(n);
        let mut s = Vec::with_capacity(n);
        for qi in q {
            phi += qi;
            c.push(f64::cos(phi));
            s.push(f64::sin(phi));
        }
        for i in 0..n {
            for j in 0..n {
                a[i][j] += c[i] * c[j] + s[i] * s[j];
            }
            a[i][n] += c[i] * r.x + s[i] * r.y;
        }
    }
    // Gaussian elimination with partial pivoting on the normal equations.
    let scale = (0..n).map(|i| a[i][i]).fold(0.0, f64::max);
    if scale <= 0.0 {
        return None;
    }
    for k in 0..n {
        let p = (k..n).max_by(|&i, &j| a[i][k].abs().total_cmp(&a[j][k].abs()))?;
        if a[p][k].abs() < 1e-10 * scale {
            return None;
        }
        a.swap(k, p);
        let pivot = a[k].clone();
        for row in a.iter_mut().skip(k + 1) {
            let m = row[k] / pivot[k];
            for (x, p) in row.iter_mut().zip(&pivot).skip(k) {
                *x -= m * p;
            }
        }
    }
    let mut l = vec![0.0; n];
    for k in (0..n).rev() {
        let s: f64 = (k + 1..n).map(|j| a[k][j] * l[j]).sum();
        l[k] = (a[k][n] - s) / a[k][k];
    }
    l.iter().all(|v| v.is_finite() && *v > 0.0).then_some(l)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Mode;

    #[test]
    fn forward_chain() {
        let p = forward(&PAPER_3R, &[std::f64::consts::FRAC_PI_2, 0.0, 0.0]);
        assert_eq!(p.len(), 4);
        assert!(
            p[3].0.abs() < 1e-12 && (p[3].1 - 0.8).abs() < 1e-12,
            "{p:?}"
        );
    }

    #[test]
    fn link_fit_recovers_lengths() {
        let l = [0.4, 0.3, 0.1];
        let mut qs = Vec::new();
        let mut rows = Vec::new();
        for k in 0..200 {
            let s = k as f64 * 0.01;
            let q = vec![0.3 + s, -0.8 + 0.5 * s.sin(), 0.5 - 0.7 * s];
            let tip = *forward(&l, &q).last().unwrap();
            rows.push(TrajRow {
                t: s,
                mode: Mode::Free,
                x: tip.0,
                y: tip.1,
                ..TrajRow::default()
            });
            qs.push(q);
        }
        let fit = fit_links(&qs, &rows, 3).unwrap();
        for (a, b) in fit.iter().zip(l) {
            assert!((a - b).abs() < 1e-9, "{fit:?}");
        }
        assert!(tip_error(&l, &qs, &rows) < 1e-12);
        // Angles that never change do not determine three lengths.
        let still = vec![qs[0].clone(); 50];
        assert!(fit_links(&still, &rows[..50], 3).is_none());
    }
}
