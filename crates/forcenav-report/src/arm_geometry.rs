//! The planar arm as the report draws it: the link lengths the run recorded (summary.json's
//! `link_lengths`, the arm that moved) and the joint positions from `forcenav-control`'s
//! kinematics ([`ArmModel::joint_positions_into`]) at the logged joint angles. Used by the
//! animation and the arm figures alike.
//!
//! What it is not: kinematics of its own, or a guess of the links — a run directory without
//! `link_lengths` (written before the run record carried them) is an error, not fitted.

use forcenav_control::arm::{ArmModel, LinkParams};
use forcenav_control::math::Vec2;
use forcenav_sim::record::Row;

use crate::{ReportError, RunData};

/// The arm of an arm run, for drawing: the kinematic model of the recorded link lengths.
#[derive(Clone, Debug)]
pub(crate) struct Arm {
    model: ArmModel,
}

impl Arm {
    /// The arm `run` recorded. Errors: not an arm run (no joint columns), no `link_lengths`
    /// in summary.json (the run predates them), or lengths that do not match the joints.
    pub(crate) fn of_run(run: &RunData) -> Result<Arm, ReportError> {
        let joints = run.joints();
        if joints == 0 {
            return Err(ReportError::Empty(format!(
                "{}: not an arm run (no joint angles q1, q2, … in trajectory.csv)",
                run.dir.display()
            )));
        }
        let bad = |message: String| ReportError::Parse {
            path: run.dir.join("summary.json"),
            line: None,
            message,
        };
        let Some(links) = &run.summary.link_lengths else {
            return Err(bad(
                "no `link_lengths`: the run predates link_lengths in summary.json; re-run it \
                 to draw the arm"
                    .into(),
            ));
        };
        if links.len() != joints {
            return Err(bad(format!(
                "`link_lengths` has {} links, trajectory.csv {joints} joints",
                links.len()
            )));
        }
        // Masses do not enter the kinematics; uniform rods of 1 kg, no gravity.
        let params = links
            .iter()
            .map(|&l| LinkParams::uniform_rod(l, 1.0))
            .collect();
        let model = ArmModel::new(params, Vec2::zeros())
            .map_err(|e| bad(format!("`link_lengths`: {e}")))?;
        Ok(Arm { model })
    }

    /// The link lengths (m), base to tip.
    pub(crate) fn lengths(&self) -> Vec<f64> {
        self.model.links().iter().map(|l| l.length).collect()
    }

    /// The joint angles of a row (one per link; NaN when the row has none).
    pub(crate) fn angles(&self, row: &Row) -> Vec<f64> {
        let n = self.model.n_links();
        match &row.joints {
            Some(j) if j.n == n => j.q[..n].to_vec(),
            _ => vec![f64::NAN; n],
        }
    }

    /// Joint positions (base, joints, tip) at the relative joint angles `q`.
    pub(crate) fn positions(&self, q: &[f64]) -> Vec<(f64, f64)> {
        let mut out = vec![Vec2::zeros(); self.model.n_links() + 1];
        self.model.joint_positions_into(q, &mut out);
        out.into_iter().map(|p| (p.x, p.y)).collect()
    }

    /// RMS distance between the tip at the logged angles and the logged tip of `rows`
    /// (rows with a non-finite distance skipped; infinite when none is left).
    pub(crate) fn tip_error<'a>(&self, rows: impl Iterator<Item = &'a Row>) -> f64 {
        let (mut s, mut n) = (0.0, 0usize);
        for r in rows {
            let tip = self.model.tip_position(&self.angles(r));
            let d2 = (tip - r.x).norm_squared();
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
}

#[cfg(test)]
mod tests {
    use forcenav_control::arm::{paper_3r, PAPER_3R_LENGTHS};

    #[test]
    fn joint_positions_are_the_controllers() {
        let links = PAPER_3R_LENGTHS
            .iter()
            .map(|&l| forcenav_control::arm::LinkParams::uniform_rod(l, 1.0))
            .collect();
        let arm = super::Arm {
            model: forcenav_control::arm::ArmModel::new(links, super::Vec2::zeros()).unwrap(),
        };
        let q = [std::f64::consts::FRAC_PI_2, 0.0, 0.0];
        let p = arm.positions(&q);
        assert_eq!(p.len(), 4);
        assert!(
            p[3].0.abs() < 1e-12 && (p[3].1 - 0.8).abs() < 1e-12,
            "{p:?}"
        );
        let tip = paper_3r().tip_position(&q);
        assert_eq!(p[3], (tip.x, tip.y));
        assert_eq!(arm.lengths(), PAPER_3R_LENGTHS.to_vec());
    }
}
