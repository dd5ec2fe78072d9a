//! Forward kinematics of the chain: ONE forward pass, and everything built on it.
//!
//! What it is for: [`Frames`], the forward pass — per link the cumulative angle
//! φᵢ = θ₁ + … + θᵢ (summed base to tip), its direction eᵢ = (cos φᵢ, sin φᵢ) and the joint
//! positions oᵢ, oᵢ₊₁ = oᵢ + lᵢeᵢ — and the quantities of the controller's model built on it:
//! joint and link-point positions, point velocities J q̇, the Jacobian J of (13) and J̇q̇ of
//! (15). Every one of them walks the chain with [`ArmModel::frames`], so they all see the same
//! angles and positions, bit for bit (the recursive dynamics in [`crate::arm::dynamics`] use
//! the same pass).
//!
//! What it is not: no dynamics (masses enter only in [`crate::arm::dynamics`]), no inverse
//! kinematics ([`crate::arm::ik`]), nothing that allocates.

use nalgebra::DMatrix;

use super::data::{check_data, ArmData, Workspace};
use super::model::{ArmModel, LinkParams};
use crate::math::{rot90, Vec2};

/// One link of the chain at a configuration q, as the forward pass [`Frames`] computes it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkFrame<'a> {
    /// The link's index (0-based: link 0 is the paper's link 1).
    pub index: usize,
    /// Its parameters.
    pub link: &'a LinkParams,
    /// Its absolute angle φᵢ = θ₁ + … + θᵢ (rad), summed base to tip.
    pub angle: f64,
    /// Its direction eᵢ = (cos φᵢ, sin φᵢ).
    pub dir: Vec2,
    /// Its joint's position oᵢ (m): the base for link 0.
    pub origin: Vec2,
    /// Its end oᵢ₊₁ = oᵢ + lᵢeᵢ (m): the next joint, or the tip for the last link.
    pub end: Vec2,
}

/// The forward pass over the links of an arm at a configuration, base to tip (an iterator of
/// [`LinkFrame`]s, from [`ArmModel::frames`]). Allocates nothing.
///
/// ```
/// use forcenav_control::arm::paper_3r;
/// let arm = paper_3r();
/// let q = [0.5, -0.5, 0.5];
/// let last = arm.frames(&q).last().unwrap();
/// assert_eq!(last.end, arm.tip_position(&q));
/// assert!((last.angle - 0.5).abs() < 1e-15);
/// ```
#[derive(Clone, Debug)]
pub struct Frames<'a> {
    links: &'a [LinkParams],
    q: &'a [f64],
    index: usize,
    angle: f64,
    origin: Vec2,
}

impl<'a> Iterator for Frames<'a> {
    type Item = LinkFrame<'a>;

    #[inline]
    fn next(&mut self) -> Option<LinkFrame<'a>> {
        let link = self.links.get(self.index)?;
        let index = self.index;
        self.angle += self.q[index];
        let (s, c) = self.angle.sin_cos();
        let dir = Vec2::new(c, s);
        let origin = self.origin;
        self.origin += link.length * dir;
        self.index += 1;
        Some(LinkFrame {
            index,
            link,
            angle: self.angle,
            dir,
            origin,
            end: self.origin,
        })
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        let n = self.links.len() - self.index;
        (n, Some(n))
    }
}

impl ExactSizeIterator for Frames<'_> {}

impl ArmModel {
    /// The forward pass at `q` (relative joint angles, rad): the links base to tip with their
    /// angles, directions and joint positions (see [`Frames`]).
    ///
    /// # Panics
    /// If `q` does not have one entry per joint.
    #[inline]
    pub fn frames<'a>(&'a self, q: &'a [f64]) -> Frames<'a> {
        self.check(q, "q");
        Frames {
            links: self.links(),
            q,
            index: 0,
            angle: 0.0,
            origin: Vec2::zeros(),
        }
    }

    /// Joint positions: `out[0]` the base (origin), `out[i]` joint i's position, `out[n]` the
    /// tip. `out` must have n + 1 entries.
    pub fn joint_positions_into(&self, q: &[f64], out: &mut [Vec2]) {
        self.check(q, "q");
        assert_eq!(out.len(), self.n_links() + 1, "out must have n + 1 entries");
        out[0] = Vec2::zeros();
        for f in self.frames(q) {
            out[f.index + 1] = f.end;
        }
    }

    /// The point at distance `s` (m) from joint `link` along link `link` (0-based). `s` is
    /// usually in [0, lᵢ]; other values extend the link's line.
    pub fn point_on_link(&self, q: &[f64], link: usize, s: f64) -> Vec2 {
        self.check(q, "q");
        self.check_link(link);
        let f = self.frames(q).nth(link).expect("link index checked");
        f.origin + s * f.dir
    }

    /// The tip position (the end of the last link).
    pub fn tip_position(&self, q: &[f64]) -> Vec2 {
        let last = self.n_links() - 1;
        self.point_on_link(q, last, self.links()[last].length)
    }

    /// The velocity of the point [`point_on_link`](Self::point_on_link)`(q, link, s)`:
    /// J(q) q̇ = Σₖ≤ᵢ ωₖ rₖ R(90°)eₖ with ωₖ = θ̇₁ + … + θ̇ₖ, rₖ = lₖ (rᵢ = s).
    pub fn point_velocity(&self, q: &[f64], qd: &[f64], link: usize, s: f64) -> Vec2 {
        self.check(q, "q");
        self.check(qd, "qd");
        self.check_link(link);
        let mut w = 0.0;
        let mut v = Vec2::zeros();
        for f in self.frames(q).take(link + 1) {
            w += qd[f.index];
            let r = if f.index == link { s } else { f.link.length };
            v += (w * r) * rot90(f.dir);
        }
        v
    }

    /// The 2×n Jacobian of the point at distance `s` along link `link`, into `out` (2×n).
    /// Column j is R(90°)(p − oⱼ) for j ≤ `link` (oⱼ joint j's position) and zero beyond.
    pub fn point_jacobian_into(&self, q: &[f64], link: usize, s: f64, out: &mut DMatrix<f64>) {
        let n = self.n_links();
        assert_eq!(out.shape(), (2, n), "the Jacobian must be 2×n");
        let p = self.point_on_link(q, link, s);
        for f in self.frames(q).take(link + 1) {
            let col = rot90(p - f.origin);
            out[(0, f.index)] = col.x;
            out[(1, f.index)] = col.y;
        }
        for j in link + 1..n {
            out[(0, j)] = 0.0;
            out[(1, j)] = 0.0;
        }
    }

    /// The 2×n tip Jacobian, into `out` (2×n).
    pub fn tip_jacobian_into(&self, q: &[f64], out: &mut DMatrix<f64>) {
        let last = self.n_links() - 1;
        self.point_jacobian_into(q, last, self.links()[last].length, out);
    }

    /// J̇(q, q̇) q̇ of the point at distance `s` along link `link`: the point's acceleration
    /// at q̈ = 0, −Σₖ<ᵢ ωₖ² lₖ eₖ − ωᵢ² s eᵢ with ωₖ = θ̇₁ + … + θ̇ₖ and eₖ link k's direction.
    pub fn point_jdot_qd(&self, q: &[f64], qd: &[f64], link: usize, s: f64) -> Vec2 {
        self.check(q, "q");
        self.check(qd, "qd");
        self.check_link(link);
        let mut w = 0.0;
        let mut a = Vec2::zeros();
        for f in self.frames(q).take(link + 1) {
            w += qd[f.index];
            let r = if f.index == link { s } else { f.link.length };
            a -= (w * w * r) * f.dir;
        }
        a
    }

    /// J̇(q, q̇) q̇ of the tip.
    pub fn tip_jdot_qd(&self, q: &[f64], qd: &[f64]) -> Vec2 {
        let last = self.n_links() - 1;
        self.point_jdot_qd(q, qd, last, self.links()[last].length)
    }
}

/// The forward pass into the workspace: link directions eᵢ and joint positions o₀ … oₙ —
/// the values [`ArmModel::frames`] gives, bit for bit. Skipped when the workspace already
/// holds the pass at this `q` for these link lengths (compared bit for bit), so that the
/// algorithms called one after another at one state compute the sines and cosines once.
pub(super) fn forward_pass(model: &ArmModel, ws: &mut Workspace, q: &[f64]) {
    let same = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
    let links = model.links();
    if ws.pass_valid
        && same(q, &ws.pass_q)
        && links
            .iter()
            .zip(&ws.pass_len)
            .all(|(l, p)| l.length.to_bits() == p.to_bits())
    {
        return;
    }
    ws.o[0] = Vec2::zeros();
    for f in model.frames(q) {
        ws.e[f.index] = f.dir;
        ws.o[f.index + 1] = f.end;
    }
    ws.pass_q.copy_from_slice(q);
    for (p, l) in ws.pass_len.iter_mut().zip(links) {
        *p = l.length;
    }
    ws.pass_valid = true;
}

/// The velocity of the point at distance `s` along link `link` (0-based):
/// [`ArmModel::point_velocity`], bit for bit, from the forward pass in `data` (computed here
/// unless `data` holds it at this `q` already, see [`ArmData::joint_positions`]).
pub fn point_velocity(
    model: &ArmModel,
    data: &mut ArmData,
    q: &[f64],
    qd: &[f64],
    link: usize,
    s: f64,
) -> Vec2 {
    check_data(model, data);
    model.check(q, "q");
    model.check(qd, "qd");
    model.check_link(link);
    forward_pass(model, &mut data.ws, q);
    let mut w = 0.0;
    let mut v = Vec2::zeros();
    for (i, l) in model.links().iter().enumerate().take(link + 1) {
        w += qd[i];
        let r = if i == link { s } else { l.length };
        v += (w * r) * rot90(data.ws.e[i]);
    }
    v
}

/// The joint positions o₀ (base) … oₙ (tip), n + 1 points.
pub fn joint_positions<'a>(model: &ArmModel, data: &'a mut ArmData, q: &[f64]) -> &'a [Vec2] {
    check_data(model, data);
    model.check(q, "q");
    forward_pass(model, &mut data.ws, q);
    &data.ws.o
}

/// The 2×n Jacobian of the point at distance `s` along link `link` (0-based), in
/// [`ArmData::jacobian`]. See [`ArmModel::point_jacobian_into`].
pub fn point_jacobian<'a>(
    model: &ArmModel,
    data: &'a mut ArmData,
    q: &[f64],
    link: usize,
    s: f64,
) -> &'a DMatrix<f64> {
    check_data(model, data);
    model.point_jacobian_into(q, link, s, &mut data.j);
    &data.j
}

/// The 2×n tip Jacobian, in [`ArmData::jacobian`].
pub fn tip_jacobian<'a>(model: &ArmModel, data: &'a mut ArmData, q: &[f64]) -> &'a DMatrix<f64> {
    check_data(model, data);
    model.tip_jacobian_into(q, &mut data.j);
    &data.j
}

/// J̇(q, q̇) q̇ of the point at distance `s` along link `link`; see
/// [`ArmModel::point_jdot_qd`] (and [`ArmModel::tip_jdot_qd`] for the tip).
pub fn jdot_qd(model: &ArmModel, q: &[f64], qd: &[f64], link: usize, s: f64) -> Vec2 {
    model.point_jdot_qd(q, qd, link, s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::test_util::*;
    use nalgebra::DVector;

    /// The chain's closed forms on random arms, long ones and angles past ±2π included: each
    /// joint lies one link length from the last along the absolute angle Σθ; a point at `s`
    /// (also past the link's end) lies `s` along its link; J's column j is the point's offset
    /// from joint j turned by 90° (zero outboard of the link); v = J θ̇; and J̇θ̇, the time
    /// derivative of v, is Σ_j (ṗ − ȯ_j)⊥ θ̇_j with the velocities of the point and the joints.
    #[test]
    fn the_forward_pass_matches_the_closed_forms_of_the_chain() {
        let perp = |v: Vec2| Vec2::new(-v.y, v.x);
        let mut rng = Rng(9);
        for n in [1, 2, 3, 7, 20] {
            let model = random_arm(&mut rng, n, false);
            let mut data = ArmData::new(&model);
            let mut pts = vec![Vec2::zeros(); n + 1];
            let mut j = DMatrix::zeros(2, n);
            for _ in 0..50 {
                let q = rng.vec(n, -7.0, 7.0);
                let qd = rng.vec(n, -3.0, 3.0);
                model.joint_positions_into(&q, &mut pts);
                assert_eq!(pts[0], Vec2::zeros());
                let mut phi = 0.0;
                for (i, l) in model.links().iter().enumerate() {
                    phi += q[i];
                    let want = pts[i] + l.length * Vec2::new(phi.cos(), phi.sin());
                    assert!((pts[i + 1] - want).norm() < 1e-12, "n = {n}, joint {i}");
                }
                assert_eq!(joint_positions(&model, &mut data, &q), &pts[..]);
                // The joints' velocities: ȯ_0 = 0, ȯ_{i+1} the end of link i.
                let mut vj = vec![Vec2::zeros(); n + 1];
                for i in 0..n {
                    vj[i + 1] = model.point_velocity(&q, &qd, i, model.links()[i].length);
                }
                for link in 0..n {
                    let len = model.links()[link].length;
                    for s in [0.0, rng.uniform(0.0, 1.0) * len, 1.3] {
                        let p = model.point_on_link(&q, link, s);
                        let e = (pts[link + 1] - pts[link]) / len;
                        assert!((p - (pts[link] + s * e)).norm() < 1e-12);
                        j.fill(f64::NAN);
                        model.point_jacobian_into(&q, link, s, &mut j);
                        let mut v_want = Vec2::zeros();
                        for k in 0..n {
                            let col = if k <= link {
                                perp(p - pts[k])
                            } else {
                                Vec2::zeros()
                            };
                            assert!((Vec2::new(j[(0, k)], j[(1, k)]) - col).norm() < 1e-12);
                            v_want += col * qd[k];
                        }
                        let v = model.point_velocity(&q, &qd, link, s);
                        assert!(
                            (v - v_want).norm() < 1e-12 * (1.0 + v_want.norm()),
                            "v: {v} vs {v_want}"
                        );
                        let a_want: Vec2 = (0..=link).map(|k| perp(v - vj[k]) * qd[k]).sum();
                        let a = model.point_jdot_qd(&q, &qd, link, s);
                        assert!(
                            (a - a_want).norm() < 1e-11 * (1.0 + a_want.norm()),
                            "J̇θ̇: {a} vs {a_want}"
                        );
                    }
                }
                let last = model.frames(&q).last().unwrap();
                assert!((last.end - model.tip_position(&q)).norm() < 1e-15);
                assert!((last.end - pts[n]).norm() < 1e-12);
            }
        }
    }

    #[test]
    fn jacobians_match_finite_differences() {
        let mut rng = Rng(7);
        for n in [1, 3, 7] {
            let model = random_arm(&mut rng, n, false);
            let mut data = ArmData::new(&model);
            let h = 1e-6;
            for _ in 0..10 {
                let q = rng.vec(n, -3.2, 3.2);
                let qd = rng.vec(n, -2.0, 2.0);
                for link in 0..n {
                    let s = rng.uniform(0.0, model.links()[link].length);
                    let j = point_jacobian(&model, &mut data, &q, link, s).clone();
                    for k in 0..n {
                        let mut qp = q.clone();
                        let mut qm = q.clone();
                        qp[k] += h;
                        qm[k] -= h;
                        let col = (model.point_on_link(&qp, link, s)
                            - model.point_on_link(&qm, link, s))
                            / (2.0 * h);
                        assert!(
                            (col.x - j[(0, k)]).abs() < 1e-8 && (col.y - j[(1, k)]).abs() < 1e-8
                        );
                        if k > link {
                            assert_eq!((j[(0, k)], j[(1, k)]), (0.0, 0.0));
                        }
                    }
                    // The velocity is J q̇.
                    let v = &j * DVector::from_column_slice(&qd);
                    let v2 = model.point_velocity(&q, &qd, link, s);
                    assert!((v[0] - v2.x).abs() < 1e-13 && (v[1] - v2.y).abs() < 1e-13);
                    // J̇ q̇ against (J(q + h q̇) − J(q − h q̇)) q̇ / 2h.
                    let jp =
                        point_jacobian(&model, &mut data, &add_scaled(&q, h, &qd), link, s).clone();
                    let jm = point_jacobian(&model, &mut data, &add_scaled(&q, -h, &qd), link, s)
                        .clone();
                    let fd = (jp - jm) * DVector::from_column_slice(&qd) / (2.0 * h);
                    let a = jdot_qd(&model, &q, &qd, link, s);
                    assert!(
                        (fd[0] - a.x).abs() < 1e-7 && (fd[1] - a.y).abs() < 1e-7,
                        "{fd} vs {a}"
                    );
                }
                // The tip.
                let jt = tip_jacobian(&model, &mut data, &q).clone();
                let last = n - 1;
                let l = model.links()[last].length;
                let jl = point_jacobian(&model, &mut data, &q, last, l);
                assert_eq!(&jt, jl);
                assert_eq!(
                    model.tip_jdot_qd(&q, &qd),
                    model.point_jdot_qd(&q, &qd, last, l)
                );
                let mut pts = vec![Vec2::zeros(); n + 1];
                model.joint_positions_into(&q, &mut pts);
                assert!((pts[n] - model.tip_position(&q)).norm() < 1e-15);
                assert_eq!(joint_positions(&model, &mut data, &q), &pts[..]);
                for (i, p) in pts.iter().enumerate().take(n) {
                    assert!((model.point_on_link(&q, i, 0.0) - p).norm() < 1e-15);
                }
            }
        }
    }
}
