//! The multiple-Lyapunov stability monitor (Sec. 5, Theorem 4, Props. 5–6), run on every run.
//!
//! From the state at each mode switch it evaluates
//! - V_nc = ½‖ẋ‖² + φ (Prop. 3, corrected) at each entry into free mode (t₀ and every exit);
//! - V_c = ½ yᵀ P y of (20) with P of (21) at each contact entry, where y = (x₁, x₂, x₃) with
//!   x₃ = 0 (reset map), x₁ = (f_d − f_true)/K (paper-notes) and x₂ = ẋ − v_d τ;
//!
//! and checks what Theorem 4 needs — each sequence strictly decreasing over successive entries
//! into its mode — plus, per exit, the conditions of Prop. 5 (φ and ‖x₂‖ both lower than at the
//! hit) and the strict speed bound of paper-notes §1.6, at the exit against its hit (as
//! (33b)) and between successive hits (as Prop. 6). A violated condition is reported, never
//! hidden; it does not stop the run.
//!
//! It reads only logged quantities; it is an analysis, not part of the controller.

use forcenav_control::math::{Vec2, VecN};

use crate::space::cast;
use forcenav_control::supervisor::sampled::SampledLoop;
use forcenav_control::supervisor::{Mode, SpeedTest};
use nalgebra::{Matrix4, Vector4};

use crate::record::{Entry, ExitCheck, HitPair, StabilityReport, SwitchRecord};
use crate::scenario::Model;

/// Gains and constants the monitor needs.
#[derive(Clone, Debug, PartialEq)]
pub struct MonitorParams {
    /// Contact K_D.
    pub k_d: f64,
    /// K_F.
    pub k_f: f64,
    /// K_I.
    pub k_i: f64,
    /// Stiffness K (N/m).
    pub stiffness: f64,
    /// f_d (N).
    pub f_d: f64,
    /// Inertia eigenvalue bounds (kg).
    pub inertia_bounds: (f64, f64),
    /// The closed loops sampled at the control period (free (6), sliding and normal (10);
    /// `forcenav_control::supervisor::sampled`). Theorem 4 is a continuous-time result: it
    /// says nothing of a run whose sampled loops are unstable (ρ ≥ 1), so the verdict counts
    /// them among its conditions. Empty when unknown.
    pub sampled_loops: Vec<SampledLoop>,
    /// The exit speed test in use: under [`SpeedTest::Simplified`] the strict bound is
    /// informational (no guard enforces it).
    pub speed_test: SpeedTest,
}

impl MonitorParams {
    /// The constants of the stability monitor for `model` (true stiffness K, the inertia
    /// bounds the supervisor uses).
    pub fn of(model: &Model) -> Self {
        MonitorParams {
            k_d: model.supervisor.k_d_contact,
            k_f: model.supervisor.k_f,
            k_i: model.supervisor.k_i,
            stiffness: model.world.stiffness,
            f_d: model.supervisor.f_d,
            inertia_bounds: model.supervisor.inertia_bounds,
            sampled_loops: model
                .supervisor
                .sampled_loops(field_curvature(model))
                .to_vec(),
            speed_test: model.supervisor.speed_test,
        }
    }

    /// The strict speed-ratio bound √(3λ/K)/(1 + √a), a = (K_D + K_F K − 1)λ̄/K.
    pub fn strict_bound(&self) -> f64 {
        forcenav_control::supervisor::strict_speed_bound(
            self.k_d,
            self.k_f,
            self.stiffness,
            self.inertia_bounds,
        )
    }

    /// P of (21) for the normal η, in the plane: rows/columns (x₁, x₂ₓ, x₂ᵧ, x₃).
    pub fn p_matrix(&self, eta: Vec2) -> Matrix4<f64> {
        let (kd, kf, ki, k) = (self.k_d, self.k_f, self.k_i, self.stiffness);
        let a = kd + kf * k - 1.0;
        let b = ki * k + kd;
        let c = ki * k + kf * k;
        Matrix4::new(
            a, -eta.x, -eta.y, b, //
            -eta.x, 1.0, 0.0, -eta.x, //
            -eta.y, 0.0, 1.0, -eta.y, //
            b, -eta.x, -eta.y, c,
        )
    }

    /// V_c = ½ yᵀ P y at a contact entry.
    pub fn v_c(&self, x1: f64, x2: Vec2, x3: f64, eta: Vec2) -> f64 {
        let y = Vector4::new(x1, x2.x, x2.y, x3);
        0.5 * (y.transpose() * self.p_matrix(eta) * y)[(0, 0)]
    }

    /// V_c in dimension D: [`MonitorParams::v_c`] in the plane (bit for bit); in space the
    /// same quadratic form of (21) with x₂ and η of three components,
    /// ½(a x₁² + ‖x₂‖² + c x₃² + 2b x₁x₃ − 2(x₁ + x₃) ηᵀx₂).
    pub fn v_c_in<const D: usize>(&self, x1: f64, x2: VecN<D>, x3: f64, eta: VecN<D>) -> f64 {
        if D == 2 {
            return self.v_c(x1, cast(&x2), x3, cast(&eta));
        }
        let (kd, kf, ki, k) = (self.k_d, self.k_f, self.k_i, self.stiffness);
        let a = kd + kf * k - 1.0;
        let b = ki * k + kd;
        let c = ki * k + kf * k;
        let ex = eta.dot(&x2);
        0.5 * (a * x1 * x1 + x2.norm_squared() + c * x3 * x3 + 2.0 * b * x1 * x3
            - 2.0 * (x1 + x3) * ex)
    }
}

/// The largest eigenvalue of ∇²φ at the goal (1/s²): the stiffness of the free loop (6).
pub fn field_curvature(model: &Model) -> f64 {
    forcenav_control::field::analysis::sym_eigenvalues(model.field.hessian(model.goal)).1
}

fn mark(values: Vec<(f64, f64)>) -> (Vec<Entry>, bool) {
    let mut all = true;
    let mut prev: Option<f64> = None;
    let out = values
        .into_iter()
        .map(|(t, v)| {
            let d = prev.is_none_or(|p| v < p);
            all &= d;
            prev = Some(v);
            Entry {
                t,
                value: v,
                decreased: d,
            }
        })
        .collect();
    (out, all)
}

/// V_nc = ½‖ẋ‖² + φ at a switch (Prop. 3, corrected).
fn v_nc<const D: usize>(r: &SwitchRecord<D>) -> f64 {
    0.5 * r.v.norm_squared() + r.phi
}

/// Analyses the switch records of a run (the first record is the initial free entry).
pub fn analyse<const D: usize>(records: &[SwitchRecord<D>], p: &MonitorParams) -> StabilityReport {
    let (v_nc_entries, v_nc_decreasing) = mark(
        records
            .iter()
            .filter(|r| r.to == Mode::Free)
            .map(|r| (r.t, v_nc(r)))
            .collect(),
    );
    let hits: Vec<&SwitchRecord<D>> = records.iter().filter(|r| r.to == Mode::Contact).collect();
    let (v_c_entries, v_c_decreasing) = mark(
        hits.iter()
            .map(|r| {
                let x1 = (p.f_d - r.f_true) / p.stiffness;
                let x2 = r.v - r.v_d * r.tau;
                (r.t, p.v_c_in(x1, x2, 0.0, r.eta))
            })
            .collect(),
    );
    let bound = p.strict_bound();
    let exits = exit_checks(records, bound);
    let successive_hits = hit_pairs(&hits, bound);
    let p_pd = p
        .p_matrix(Vec2::new(1.0, 0.0))
        .symmetric_eigenvalues()
        .iter()
        .all(|&l| l > 0.0);
    let failed = failed_conditions(
        (&v_nc_entries, v_nc_decreasing),
        (&v_c_entries, v_c_decreasing),
        p_pd,
        p,
    );
    let theorem4_holds = failed.is_empty();
    let verdict = verdict(
        &failed,
        &v_nc_entries,
        &v_c_entries,
        &exits,
        &successive_hits,
        bound,
        p,
    );
    StabilityReport {
        v_nc_entries,
        v_c_entries,
        v_nc_decreasing,
        v_c_decreasing,
        exits,
        successive_hits,
        strict_bound: bound,
        p_positive_definite: p_pd,
        theorem4_holds,
        verdict,
    }
}

/// Per exit (a contact entry followed by a free entry), Prop. 5's conditions, V_nc at
/// the exit against the hit, and the speed ratio against the strict `bound` (as (33b)).
/// Episodes are numbered by contact entries, from 1.
fn exit_checks<const D: usize>(records: &[SwitchRecord<D>], bound: f64) -> Vec<ExitCheck> {
    let mut exits = Vec::new();
    let mut episode = 0;
    for w in records.windows(2) {
        if w[0].to == Mode::Contact {
            episode += 1;
            if w[1].to == Mode::Free {
                let (h, e) = (&w[0], &w[1]);
                let (sh, se) = (h.v.norm(), e.v.norm());
                let ratio = if sh > 0.0 { se / sh } else { f64::INFINITY };
                exits.push(ExitCheck {
                    episode,
                    t_hit: h.t,
                    t_exit: e.t,
                    phi_hit: h.phi,
                    phi_exit: e.phi,
                    speed_hit: sh,
                    speed_exit: se,
                    v_nc_hit: v_nc(h),
                    v_nc_exit: v_nc(e),
                    prop5_conditions: e.phi < h.phi && se < sh,
                    v_nc_decreased: v_nc(e) < v_nc(h),
                    speed_ratio: ratio,
                    strict_bound_held: ratio < bound,
                });
            }
        }
    }
    exits
}

/// The speed ratio of each pair of successive hits against the strict `bound` (as
/// Prop. 6).
fn hit_pairs<const D: usize>(hits: &[&SwitchRecord<D>], bound: f64) -> Vec<HitPair> {
    hits.windows(2)
        .enumerate()
        .map(|(i, w)| {
            let (a, b) = (w[0].v.norm(), w[1].v.norm());
            let ratio = if a > 0.0 { b / a } else { f64::INFINITY };
            HitPair {
                from: i + 1,
                to: i + 2,
                speed_ratio: ratio,
                strict_bound_held: ratio < bound,
            }
        })
        .collect()
}

/// How many entries of a sequence decreased.
fn decreased(v: &[Entry]) -> usize {
    v.iter().filter(|e| e.decreased).count()
}

/// The conditions Theorem 4 rests on that fail, each named: the two sequences (each with
/// whether it decreased throughout), P of (21) (V_c is a Lyapunov function only when P ≻ 0,
/// `p_pd`) and the sampled loops (the theorem is continuous-time). Empty when Theorem 4's
/// conditions hold.
fn failed_conditions(
    (v_nc_entries, v_nc_decreasing): (&[Entry], bool),
    (v_c_entries, v_c_decreasing): (&[Entry], bool),
    p_pd: bool,
    p: &MonitorParams,
) -> Vec<String> {
    let (n_nc, n_c) = (decreased(v_nc_entries), decreased(v_c_entries));
    let mut failed = Vec::new();
    if !v_nc_decreasing {
        failed.push(format!(
            "V_nc did not decrease at {}/{} free entries",
            v_nc_entries.len() - n_nc,
            v_nc_entries.len()
        ));
    }
    if !v_c_decreasing {
        failed.push(format!(
            "V_c did not decrease at {}/{} contact entries",
            v_c_entries.len() - n_c,
            v_c_entries.len()
        ));
    }
    if !p_pd {
        failed.push("P (21) is not positive definite".to_string());
    }
    for l in p.sampled_loops.iter().filter(|l| !l.holds()) {
        failed.push(format!("{} fails", l.statement()));
    }
    failed
}

/// The verdict: whether Theorem 4's conditions hold (else the `failed` ones), the two
/// sequences counted, and beside it Prop. 5 at the exits and the strict `bound` at the exits
/// and successive hits.
fn verdict(
    failed: &[String],
    v_nc_entries: &[Entry],
    v_c_entries: &[Entry],
    exits: &[ExitCheck],
    successive_hits: &[HitPair],
    bound: f64,
    p: &MonitorParams,
) -> String {
    let (n_nc, n_c) = (decreased(v_nc_entries), decreased(v_c_entries));
    let n5 = exits.iter().filter(|e| e.prop5_conditions).count();
    let ns = exits.iter().filter(|e| e.strict_bound_held).count();
    let nh = successive_hits
        .iter()
        .filter(|h| h.strict_bound_held)
        .count();
    let sequences = format!(
        "V_nc decreased at {n_nc}/{} free entries, V_c at {n_c}/{} contact entries",
        v_nc_entries.len(),
        v_c_entries.len()
    );
    let headline = if failed.is_empty() {
        let loops = if p.sampled_loops.is_empty() {
            ""
        } else {
            ", the sampled loops stable (ρ < 1)"
        };
        format!("Theorem 4 conditions hold: {sequences}, P (21) positive definite{loops}")
    } else {
        format!(
            "Theorem 4 conditions do NOT hold: {} ({sequences})",
            failed.join("; ")
        )
    };
    let strict_role = if p.speed_test == SpeedTest::Simplified {
        " (informational: the speed test is simplified)"
    } else {
        ""
    };
    format!(
        "{headline}. Beside it: Prop. 5 conditions held at {n5}/{} exits; strict bound {:.3e} held at {ns}/{} exits and {nh}/{} successive hits{strict_role}",
        exits.len(),
        bound,
        exits.len(),
        successive_hits.len(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use forcenav_control::math::vec2;

    fn params() -> MonitorParams {
        MonitorParams {
            k_d: 30.0,
            k_f: 0.05,
            k_i: 0.04,
            stiffness: 1e4,
            f_d: 0.1,
            inertia_bounds: (1.0, 1.0),
            sampled_loops: Vec::new(),
            speed_test: SpeedTest::Simplified,
        }
    }

    fn rec(t: f64, to: Mode, speed: f64, phi: f64) -> SwitchRecord {
        SwitchRecord {
            t,
            to,
            x: vec2(0.0, 0.0),
            v: vec2(speed, 0.0),
            phi,
            f_true: if to == Mode::Contact { 0.5 } else { 0.0 },
            eta: vec2(0.0, -1.0),
            tau: vec2(1.0, 0.0),
            v_d: 0.5 * speed,
        }
    }

    #[test]
    fn a_decreasing_sequence_passes() {
        let r = [
            rec(0.0, Mode::Free, 0.0, 1.0),
            rec(1.0, Mode::Contact, 0.06, 0.5),
            rec(2.0, Mode::Free, 0.03, 0.4),
            rec(3.0, Mode::Contact, 0.02, 0.1),
            rec(4.0, Mode::Free, 0.01, 0.05),
        ];
        let rep = analyse(&r, &params());
        assert!(rep.theorem4_holds, "{}", rep.verdict);
        assert_eq!(rep.exits.len(), 2);
        assert!(rep
            .exits
            .iter()
            .all(|e| e.prop5_conditions && e.v_nc_decreased));
        assert!(rep.p_positive_definite);
    }

    #[test]
    fn a_sequence_that_violates_theorem_4_is_flagged() {
        // The second exit leaves with a higher V_nc than the first (faster, higher φ), and the
        // second hit is faster than the first: both sequences increase.
        let r = [
            rec(0.0, Mode::Free, 0.0, 1.0),
            rec(1.0, Mode::Contact, 0.02, 0.5),
            rec(2.0, Mode::Free, 0.01, 0.3),
            rec(3.0, Mode::Contact, 0.08, 0.6),
            rec(4.0, Mode::Free, 0.09, 0.7),
        ];
        let rep = analyse(&r, &params());
        assert!(!rep.theorem4_holds);
        assert!(!rep.v_nc_decreasing);
        assert!(!rep.v_c_decreasing);
        assert!(!rep.v_nc_entries[2].decreased);
        assert!(!rep.exits[1].prop5_conditions);
        assert!(
            rep.verdict.starts_with(
                "Theorem 4 conditions do NOT hold: V_nc did not decrease at 1/3 free entries; V_c did not decrease at 1/2 contact entries"
            ),
            "{}",
            rep.verdict
        );
    }

    #[test]
    fn decreasing_sequences_do_not_hold_theorem_4_when_p_or_a_sampled_loop_fails() {
        // Decreasing sequences are not enough: V_c is a Lyapunov function only when P (21)
        // is positive definite, and the continuous-time theorem says nothing of a run whose
        // sampled loops are unstable.
        let r = [
            rec(0.0, Mode::Free, 0.0, 1.0),
            rec(1.0, Mode::Contact, 0.06, 0.5),
            rec(2.0, Mode::Free, 0.03, 0.4),
        ];
        let mut p = params();
        p.k_f = 0.01; // K_D + K_F K − 1 = 129 but P's Schur complement goes negative
        let rep = analyse(&r, &p);
        assert!(!rep.p_positive_definite);
        assert!(!rep.theorem4_holds);
        assert!(
            rep.verdict
                .starts_with("Theorem 4 conditions do NOT hold: P (21) is not positive definite"),
            "{}",
            rep.verdict
        );
        let mut p = params();
        p.sampled_loops = vec![SampledLoop {
            kind: forcenav_control::supervisor::sampled::LoopKind::Sliding,
            period: 0.1,
            radius: 2.0,
        }];
        let rep = analyse(&r, &p);
        assert!(rep.p_positive_definite && rep.v_nc_decreasing && rep.v_c_decreasing);
        assert!(!rep.theorem4_holds);
        assert!(
            rep.verdict.contains("sampled sliding loop (10)"),
            "{}",
            rep.verdict
        );
    }

    #[test]
    fn v_c_uses_the_full_p_of_21() {
        // y = (x1, 0, 0, 0): V_c = ½ (K_D + K_F K − 1) x1².
        let p = params();
        let v = p.v_c(1e-3, Vec2::zeros(), 0.0, vec2(1.0, 0.0));
        assert!((v - 0.5 * (30.0 + 500.0 - 1.0) * 1e-6).abs() < 1e-15);
        // cross term −2 x1 ηᵀx2 (the term (22) drops is the x1–x3 one; here x3 = 0)
        let v = p.v_c(1e-3, vec2(0.01, 0.0), 0.0, vec2(1.0, 0.0));
        let expect = 0.5 * (529.0 * 1e-6 - 2.0 * 1e-3 * 0.01 + 1e-4);
        assert!((v - expect).abs() < 1e-15);
    }
}
