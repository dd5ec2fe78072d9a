//! `summary.json` of a finished sweep: per grid point (pooling its worlds and noise seeds) and
//! overall, the success rate with its 95 % Wilson score interval — success as bench-nav counts
//! it ([`Termination::answers`]): `converged`, or `unreachable` on a generated world whose goal
//! is enclosed —
//! the quantiles of the time to goal (converged runs) and of the peak force, the counts per
//! termination, and the pooled share of contact-mode time without true contact.
//!
//! The interval counts runs, and a sweep's runs are distinct worlds and noise seeds: seeds
//! on a noiseless scenario, which would only copy a run, are refused by [`super::plan`].
//! Nothing timing-dependent is in the file, so it is identical whatever the threads or shards.
//!
//! What it is not: it reads no file ([`super::journal`]) and draws nothing (the heat map is
//! `forcenav-report`'s).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use forcenav_sim::Termination;

use super::journal::Rows;
use super::{Build, Meta};

/// z of the two-sided 95 % normal quantile.
pub const Z95: f64 = 1.959_963_984_540_054;

/// The Wilson score interval [lo, hi] for `successes` out of `n` at normal quantile `z`
/// (E. B. Wilson, 1927): centre (p̂ + z²/2n)/(1 + z²/n), half-width
/// z/(1 + z²/n)·√(p̂(1 − p̂)/n + z²/4n²). For n = 0 it is [0, 1].
pub fn wilson(successes: u64, n: u64, z: f64) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let nf = n as f64;
    let p = successes as f64 / nf;
    let z2 = z * z;
    let denom = 1.0 + z2 / nf;
    let centre = (p + z2 / (2.0 * nf)) / denom;
    let half = z / denom * (p * (1.0 - p) / nf + z2 / (4.0 * nf * nf)).sqrt();
    [(centre - half).max(0.0), (centre + half).min(1.0)]
}

/// Quantiles of a sample (linear interpolation between order statistics, Hyndman & Fan
/// type 7, as numpy's default).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Quantiles {
    /// Sample size.
    pub n: usize,
    /// Minimum.
    pub min: f64,
    /// 10 % quantile.
    pub p10: f64,
    /// 25 % quantile.
    pub p25: f64,
    /// Median.
    pub median: f64,
    /// 75 % quantile.
    pub p75: f64,
    /// 90 % quantile.
    pub p90: f64,
    /// Maximum.
    pub max: f64,
}

/// The type-7 quantile `q` ∈ [0, 1] of sorted `xs` (non-empty).
pub fn quantile(xs: &[f64], q: f64) -> f64 {
    let h = (xs.len() - 1) as f64 * q;
    let lo = h.floor() as usize;
    let hi = h.ceil() as usize;
    xs[lo] + (h - lo as f64) * (xs[hi] - xs[lo])
}

impl Quantiles {
    /// The quantiles of the finite values of `xs`; `None` when there is none.
    pub fn of(xs: &[f64]) -> Option<Quantiles> {
        let mut v: Vec<f64> = xs.iter().copied().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        Some(Quantiles {
            n: v.len(),
            min: v[0],
            p10: quantile(&v, 0.1),
            p25: quantile(&v, 0.25),
            median: quantile(&v, 0.5),
            p75: quantile(&v, 0.75),
            p90: quantile(&v, 0.9),
            max: v[v.len() - 1],
        })
    }
}

/// Statistics of a set of runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stats {
    /// Runs.
    pub runs: u64,
    /// Runs that converged.
    pub converged: u64,
    /// Runs that answered their world correctly ([`Termination::answers`]): converged, or
    /// with `[worlds]` ended `unreachable` where the goal is enclosed.
    pub successes: u64,
    /// successes / runs.
    pub success_rate: f64,
    /// 95 % Wilson interval of the success rate.
    pub success_wilson95: [f64; 2],
    /// Runs per termination cause.
    pub terminations: BTreeMap<String, u64>,
    /// Time to goal (`t_converged`) over the converged runs (s).
    pub time_to_goal: Option<Quantiles>,
    /// Peak contact force over all runs (N).
    pub peak_force: Option<Quantiles>,
    /// Total time in contact mode (s).
    pub contact_time: f64,
    /// Total time in contact mode without true contact (s).
    pub spurious_contact_time: f64,
    /// spurious_contact_time / contact_time, when there was contact.
    pub spurious_contact_share: Option<f64>,
    /// With `[worlds]`: runs whose world has a reachable goal.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reachable: Option<u64>,
}

/// One grid point's statistics.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PointStats {
    /// Grid point number g.
    pub point: usize,
    /// Its values, one per key (as in runs.csv).
    pub values: Vec<String>,
    /// Its runs' statistics.
    pub stats: Stats,
}

/// summary.json.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepSummary {
    /// The sweep hash (see [`Meta::sweep_hash`]).
    pub sweep_hash: String,
    /// The build that ran it.
    pub build: Build,
    /// Runs.
    pub runs: u64,
    /// Grid keys.
    pub keys: Vec<String>,
    /// Each key's values.
    pub values: Vec<Vec<String>>,
    /// Noise seeds per point.
    pub seeds: u32,
    /// Random worlds.
    pub worlds: Option<u64>,
    /// All runs.
    pub overall: Stats,
    /// Per grid point, in grid order (the last key fastest).
    pub points: Vec<PointStats>,
}

#[derive(Default)]
struct Acc {
    runs: u64,
    converged: u64,
    successes: u64,
    terms: BTreeMap<String, u64>,
    ttg: Vec<f64>,
    force: Vec<f64>,
    contact: f64,
    spurious: f64,
    reachable: Option<u64>,
}

impl Acc {
    fn add(&mut self, rows: &Rows, r: &[String]) {
        let num = |c: &str| rows.get(r, c).and_then(|s| s.parse::<f64>().ok());
        self.runs += 1;
        let term = rows.get(r, "termination").unwrap_or("").to_string();
        let ended = Termination::parse(&term);
        let reachable = rows.get(r, "reachable").map(|s| s == "true");
        self.successes += u64::from(ended.is_some_and(|t| t.answers(reachable)));
        if ended == Some(Termination::Converged) {
            self.converged += 1;
            if let Some(t) = num("t_converged") {
                self.ttg.push(t);
            }
        }
        *self.terms.entry(term).or_default() += 1;
        if let Some(f) = num("peak_force") {
            self.force.push(f);
        }
        self.contact += num("contact_time").unwrap_or(0.0);
        self.spurious += num("spurious_contact_time").unwrap_or(0.0);
        if let Some(reach) = rows.get(r, "reachable") {
            *self.reachable.get_or_insert(0) += u64::from(reach == "true");
        }
    }

    fn stats(&self) -> Stats {
        Stats {
            runs: self.runs,
            converged: self.converged,
            successes: self.successes,
            success_rate: if self.runs > 0 {
                self.successes as f64 / self.runs as f64
            } else {
                0.0
            },
            success_wilson95: wilson(self.successes, self.runs, Z95),
            terminations: self.terms.clone(),
            time_to_goal: Quantiles::of(&self.ttg),
            peak_force: Quantiles::of(&self.force),
            contact_time: self.contact,
            spurious_contact_time: self.spurious,
            spurious_contact_share: (self.contact > 0.0).then(|| self.spurious / self.contact),
            reachable: self.reachable,
        }
    }
}

/// The summary of the complete sweep `meta` whose runs are `rows` (every index present).
pub fn summarise(meta: &Meta, rows: &Rows) -> SweepSummary {
    let g_count: usize = meta.values.iter().map(Vec::len).product();
    let mut points: Vec<Acc> = (0..g_count).map(|_| Acc::default()).collect();
    let mut all = Acc::default();
    for (&i, r) in &rows.rows {
        let g = ((i / meta.seeds.max(1) as u64) % g_count as u64) as usize;
        points[g].add(rows, r);
        all.add(rows, r);
    }
    SweepSummary {
        sweep_hash: meta.sweep_hash.clone(),
        build: meta.build.clone(),
        runs: rows.rows.len() as u64,
        keys: meta.keys.clone(),
        values: meta.values.clone(),
        seeds: meta.seeds,
        worlds: meta.worlds,
        overall: all.stats(),
        points: points
            .iter()
            .enumerate()
            .map(|(g, a)| PointStats {
                point: g,
                values: point_values(&meta.values, g),
                stats: a.stats(),
            })
            .collect(),
    }
}

/// The values of grid point `g` (the last key fastest).
pub fn point_values(values: &[Vec<String>], mut g: usize) -> Vec<String> {
    let mut out = vec![String::new(); values.len()];
    for (j, vs) in values.iter().enumerate().rev() {
        out[j] = vs[g % vs.len()].clone();
        g /= vs.len();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_published_values() {
        // Newcombe (1998), Table I: 81/263 → 0.2553–0.3662; 15/148 → 0.0624–0.1605.
        let [lo, hi] = wilson(81, 263, Z95);
        assert!(
            (lo - 0.2553).abs() < 5e-5 && (hi - 0.3662).abs() < 5e-5,
            "{lo} {hi}"
        );
        let [lo, hi] = wilson(15, 148, Z95);
        assert!(
            (lo - 0.0624).abs() < 5e-5 && (hi - 0.1605).abs() < 5e-5,
            "{lo} {hi}"
        );
        // 0/n: lower bound 0, upper z²/(n + z²).
        let [lo, hi] = wilson(0, 10, Z95);
        assert_eq!(lo, 0.0);
        assert!((hi - Z95 * Z95 / (10.0 + Z95 * Z95)).abs() < 1e-12);
    }

    #[test]
    fn quantiles_interpolate_linearly() {
        let q = Quantiles::of(&[4.0, 1.0, 3.0, 2.0, f64::NAN]).unwrap();
        assert_eq!((q.n, q.min, q.max), (4, 1.0, 4.0));
        assert_eq!(q.median, 2.5);
        assert!((q.p25 - 1.75).abs() < 1e-15 && (q.p90 - 3.7).abs() < 1e-12);
        assert!(Quantiles::of(&[]).is_none());
    }

    /// A sweep's success is bench-nav's: a correct `unreachable` on an enclosed goal counts,
    /// an `unreachable` on a reachable goal does not, and `converged` on a reachable one does.
    #[test]
    fn a_correct_unreachable_is_a_success() {
        let header: Vec<String> = ["index", "reachable", "termination"]
            .map(String::from)
            .to_vec();
        let rows = Rows {
            header,
            rows: [
                ("true", "converged"),
                ("false", "unreachable"),
                ("true", "unreachable"),
                ("false", "stalled"),
            ]
            .iter()
            .enumerate()
            .map(|(i, (r, t))| (i as u64, vec![i.to_string(), r.to_string(), t.to_string()]))
            .collect(),
            complete_len: 0,
            torn: false,
        };
        let mut acc = Acc::default();
        for r in rows.rows.values() {
            acc.add(&rows, r);
        }
        let s = acc.stats();
        assert_eq!((s.runs, s.converged, s.successes), (4, 1, 2));
        assert_eq!(s.success_rate, 0.5);
        assert_eq!(s.reachable, Some(2));
    }
}
