//! The true planar manipulator as a plant: links as capsules pushed by the obstacles.
//!
//! Every link is a capsule of radius r (0.01 m) around its segment. For each (link, obstacle)
//! pair whose bounding boxes overlap (the pairs listed by the world's broad phase,
//! [`crate::world::broad`], when it has one), the link is marched along its length (steps of the
//! clearance where it is clear, of `sample_spacing` where it is within reach) and the deepest
//! sample (penetration δ = r − sdf(p) > 0) carries the contact: the
//! obstacle pushes it with K δ n (n the outward normal at p; Hunt–Crossley damping and
//! friction as for the point robot), applied through the Jacobian of that point:
//! τ_c = J_p(q)ᵀ F, computed as (τ_c)_j = (p − p_j) × F. One contact point per pair keeps the
//! force independent of the sampling density. A contact on the last link within r of the
//! tip is the *tip* contact, the only one the force sensor measures; the others are the link
//! contacts the controller cannot sense (Sec. 2).
//!
//! The dynamics are the true model's, q̈ by the articulated-body algorithm
//! ([`forward_dynamics_aba`]: O(n), M never formed; the CRBA + Cholesky path
//! [`forcenav_control::arm::forward_dynamics`] is its reference in the tests), integrated by RK4
//! substeps with the joint torques held over the control period. The controller never calls this module.

use forcenav_control::arm::{
    forward_dynamics_aba, joint_positions, point_velocity, ArmData, ArmModel, MAX_LINKS,
};
use forcenav_control::math::{cross, Vec2};

use crate::world::contact::World;
use crate::world::shapes::PointQuery;

/// Contact state of the arm at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmContact {
    /// Generalised contact torques Σ J_pᵀ F (N·m).
    pub tau: [f64; MAX_LINKS],
    /// Force the obstacles exert on the tip (N) — what the sensor measures, negated.
    pub tip_force_on_robot: Vec2,
    /// Tip penetration (m).
    pub tip_penetration: f64,
    /// Deepest penetration of each link's contacts the sensor cannot see (m): the tip contact
    /// is excluded (it is `tip_penetration`).
    pub link_penetration: [f64; MAX_LINKS],
    /// Largest contact force magnitude on any point (N).
    pub max_force: f64,
}

impl Default for ArmContact {
    fn default() -> Self {
        ArmContact {
            tau: [0.0; MAX_LINKS],
            tip_force_on_robot: Vec2::zeros(),
            tip_penetration: 0.0,
            link_penetration: [0.0; MAX_LINKS],
            max_force: 0.0,
        }
    }
}

/// The true arm and its workspaces.
#[derive(Clone, Debug)]
pub struct ArmPlant {
    /// True model.
    pub model: ArmModel,
    data: ArmData,
    /// Link capsule radius (m).
    pub link_radius: f64,
    /// Sampling spacing along links for contact (m).
    pub sample_spacing: f64,
    joints: [Vec2; MAX_LINKS + 1],
    /// Contact points (obstacle, link, s) found by the last search, reused by RK4's inner
    /// stages.
    active: Vec<(usize, usize, f64)>,
    /// Deepest unsensed penetration of each (link, obstacle) pair over the last
    /// [`ArmPlant::integrate`] call, row-major link × obstacle; sized once for the world.
    pair_peak: Vec<f64>,
    n_obstacles: usize,
    /// Broad-phase candidates (obstacle, link) of the current search; reused.
    candidates: Vec<(u32, u32)>,
    /// Per obstacle, the tag of the last (search, link) that listed it; sized with the pairs.
    stamp: Vec<u32>,
    tag: u32,
}

/// Peaks over one control period of integration.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ArmPeaks {
    /// Peak contact force on any point (N).
    pub max_force: f64,
    /// Peak tip force (N).
    pub max_tip_force: f64,
    /// Peak tip penetration (m). The unsensed link contacts' peaks are per (link, obstacle)
    /// pair in [`ArmPlant::pair_peaks`].
    pub max_tip_penetration: f64,
}

impl ArmPlant {
    /// A plant for the true `model` with links of radius `link_radius`.
    pub fn new(model: ArmModel, link_radius: f64, sample_spacing: f64) -> Self {
        let data = ArmData::new(&model);
        ArmPlant {
            model,
            data,
            link_radius,
            sample_spacing,
            joints: [Vec2::zeros(); MAX_LINKS + 1],
            active: Vec::with_capacity(4 * MAX_LINKS),
            pair_peak: Vec::new(),
            n_obstacles: 0,
            candidates: Vec::with_capacity(4 * MAX_LINKS),
            stamp: Vec::new(),
            tag: 0,
        }
    }

    /// Deepest penetration (m) of every (link, obstacle) contact the sensor cannot see (the
    /// tip contact excluded) over the last [`ArmPlant::integrate`] call, as rows of
    /// [`ArmPlant::n_obstacles`] values per link, found at the contact searches (each
    /// substep's first stage and the end of the period).
    pub fn pair_peaks(&self) -> &[f64] {
        &self.pair_peak
    }

    /// Number of obstacles of the world the pair peaks were sized for.
    pub fn n_obstacles(&self) -> usize {
        self.n_obstacles
    }

    fn size_pairs(&mut self, world: &World) {
        let k = world.obstacles.len();
        if self.n_obstacles != k || self.pair_peak.len() != k * self.n() {
            self.n_obstacles = k;
            self.pair_peak = vec![0.0; k * self.n()];
            self.stamp = vec![0; k];
            self.tag = 0;
        }
    }

    /// Number of links.
    pub fn n(&self) -> usize {
        self.model.n_links()
    }

    /// Contact forces at (q, q̇), searching every (link, obstacle) pair whose bounding boxes
    /// overlap for its deepest point, in the order obstacle by obstacle, link by link. With a
    /// broad phase ([`World::broad_phase`]) only the pairs it lists are tested — the same
    /// pairs in the same order, so the same forces bit for bit.
    pub fn contact(&mut self, world: &World, q: &[f64], qd: &[f64]) -> ArmContact {
        self.size_pairs(world);
        self.active.clear();
        let n = self.n();
        let r = self.link_radius;
        let mut out = ArmContact::default();
        self.set_joints(q);
        let finite = self.joints[..n + 1]
            .iter()
            .all(|p| p.x.is_finite() && p.y.is_finite());
        match world.broad_phase() {
            Some(g) if finite => {
                self.candidates.clear();
                for link in 0..n {
                    let (a, b) = (self.joints[link], self.joints[link + 1]);
                    let rr = Vec2::new(r, r);
                    let (la, ha) = (a.inf(&b) - rr, a.sup(&b) + rr);
                    // A fresh tag per (search, link): an obstacle listed in several cells of
                    // the link's box is taken once.
                    self.tag = self.tag.wrapping_add(1);
                    if self.tag == 0 {
                        self.stamp.fill(0);
                        self.tag = 1;
                    }
                    let (tag, stamp, cand) = (self.tag, &mut self.stamp, &mut self.candidates);
                    g.in_box(la, ha, |cell| {
                        for &oi in cell {
                            if let Some(s) = stamp.get_mut(oi as usize) {
                                if *s != tag {
                                    *s = tag;
                                    cand.push((oi, link as u32));
                                }
                            }
                        }
                    });
                }
                // The plain loop's order: obstacle by obstacle, link by link.
                self.candidates.sort_unstable();
                for k in 0..self.candidates.len() {
                    let (oi, link) = self.candidates[k];
                    self.search_pair(world, q, qd, oi as usize, link as usize, &mut out);
                }
            }
            _ => {
                for oi in 0..world.obstacles.len() {
                    for link in 0..n {
                        self.search_pair(world, q, qd, oi, link, &mut out);
                    }
                }
            }
        }
        out
    }

    /// Searches link `link` against obstacle `oi` (after the bounding-box test) for its
    /// deepest point and applies its contact.
    fn search_pair(
        &mut self,
        world: &World,
        q: &[f64],
        qd: &[f64],
        oi: usize,
        link: usize,
        out: &mut ArmContact,
    ) {
        let r = self.link_radius;
        let shape = &world.obstacles[oi];
        let (lo, hi) = world.aabb(oi);
        let (a, b) = (self.joints[link], self.joints[link + 1]);
        let (la, ha) = (a.inf(&b), a.sup(&b));
        if ha.x + r < lo.x || ha.y + r < lo.y || la.x - r > hi.x || la.y - r > hi.y {
            return;
        }
        // The third separating axis, the link's normal: when the obstacle's box lies further
        // than r (+ a margin for the rounding of the march's sample points) from the link's
        // line, no point of the capsule is within r of the obstacle and the march below
        // would find nothing. Skipping it changes no result.
        let ab = b - a;
        let l = ab.norm();
        if l > 0.0 {
            let nrm = Vec2::new(-ab.y, ab.x) / l;
            let (c, h) = (0.5 * (lo + hi), 0.5 * (hi - lo));
            let reach = nrm.x.abs() * h.x + nrm.y.abs() * h.y + r + 1e-9;
            if (nrm.dot(&(a - c))).abs() > reach {
                return;
            }
        }
        let len = self.model.links()[link].length;
        let ds = self.sample_spacing;
        let mut best: Option<(f64, f64)> = None; // (delta, s)
                                                 // March along the segment: the signed distance is 1-Lipschitz (smooth unions too:
                                                 // their gradient is a convex combination of unit vectors), so where the capsule is a
                                                 // clearance c away from the obstacle no contact lies within c.
        let mut s = 0.0;
        loop {
            let p = a + (b - a) * (s / len);
            let clearance = shape.signed_distance(p) - r;
            if clearance < 0.0 && best.is_none_or(|(bd, _)| -clearance > bd) {
                best = Some((-clearance, s));
            }
            if s >= len {
                break;
            }
            s = (s + clearance.max(ds)).min(len);
        }
        let Some((_, s)) = best else { return };
        if self.active.len() < self.active.capacity() {
            self.active.push((oi, link, s));
        }
        if let Some(delta) = self.apply(world, q, qd, oi, link, s, out) {
            let i = link * self.n_obstacles + oi;
            if let Some(p) = self.pair_peak.get_mut(i) {
                *p = p.max(delta);
            }
        }
    }

    /// Contact forces at (q, q̇) at the contact points of the last [`ArmPlant::contact`]
    /// search (RK4's inner stages: the points move by micrometres within a substep).
    pub fn contact_reuse(&mut self, world: &World, q: &[f64], qd: &[f64]) -> ArmContact {
        let mut out = ArmContact::default();
        self.set_joints(q);
        for k in 0..self.active.len() {
            let (oi, link, s) = self.active[k];
            self.apply(world, q, qd, oi, link, s, &mut out);
        }
        out
    }

    /// The joint positions at `q` into `self.joints`, by the forward pass that the contact
    /// points' velocities and the forward dynamics at the same `q` then reuse (one sine and
    /// cosine per joint and state).
    fn set_joints(&mut self, q: &[f64]) {
        let n = self.n();
        let o = joint_positions(&self.model, &mut self.data, q);
        self.joints[..n + 1].copy_from_slice(o);
    }

    /// Applies the contact of `link` with obstacle `oi` at arc length `s`; returns its
    /// penetration when it is a contact the sensor cannot see (not the tip's).
    #[allow(clippy::too_many_arguments)]
    fn apply(
        &mut self,
        world: &World,
        q: &[f64],
        qd: &[f64],
        oi: usize,
        link: usize,
        s: f64,
        out: &mut ArmContact,
    ) -> Option<f64> {
        let n = self.n();
        let r = self.link_radius;
        let len = self.model.links()[link].length;
        let (a, b) = (self.joints[link], self.joints[link + 1]);
        let p = a + (b - a) * (s / len);
        let v = point_velocity(&self.model, &mut self.data, q, qd, link, s);
        let (f, delta) = world.point_force(oi, p, v, r)?;
        for (j, t) in out.tau.iter_mut().enumerate().take(link + 1) {
            *t += cross(p - self.joints[j], f);
        }
        out.max_force = out.max_force.max(f.norm());
        if link + 1 == n && s >= len - r {
            out.tip_force_on_robot += f;
            out.tip_penetration = out.tip_penetration.max(delta);
            None
        } else {
            out.link_penetration[link] = out.link_penetration[link].max(delta);
            Some(delta)
        }
    }

    fn accel(
        &mut self,
        world: &World,
        tau: &[f64],
        q: &[f64],
        qd: &[f64],
        out: &mut [f64],
        search: bool,
    ) -> ArmContact {
        let n = self.n();
        let c = if search {
            self.contact(world, q, qd)
        } else {
            self.contact_reuse(world, q, qd)
        };
        let mut total = [0.0; MAX_LINKS];
        for j in 0..n {
            total[j] = tau[j] + c.tau[j];
        }
        let qdd = forward_dynamics_aba(&self.model, &mut self.data, q, qd, &total[..n]);
        out[..n].copy_from_slice(qdd.as_slice());
        c
    }

    /// Integrates the arm over `dt` with `substeps` RK4 steps, joint torques `tau` held.
    pub fn integrate(
        &mut self,
        world: &World,
        tau: &[f64],
        q: &mut [f64],
        qd: &mut [f64],
        dt: f64,
        substeps: u32,
    ) -> ArmPeaks {
        let n = self.n();
        let h = dt / substeps as f64;
        let mut peaks = ArmPeaks::default();
        self.size_pairs(world);
        self.pair_peak.fill(0.0);
        let z = [0.0; MAX_LINKS];
        let (mut a1, mut a2, mut a3, mut a4) = (z, z, z, z);
        let (mut q2, mut v2, mut q3, mut v3, mut q4, mut v4) = (z, z, z, z, z, z);
        let track = |c: &ArmContact, p: &mut ArmPeaks| {
            p.max_force = p.max_force.max(c.max_force);
            p.max_tip_force = p.max_tip_force.max(c.tip_force_on_robot.norm());
            p.max_tip_penetration = p.max_tip_penetration.max(c.tip_penetration);
        };
        for _ in 0..substeps {
            let c = self.accel(world, tau, q, qd, &mut a1, true);
            track(&c, &mut peaks);
            for j in 0..n {
                q2[j] = q[j] + 0.5 * h * qd[j];
                v2[j] = qd[j] + 0.5 * h * a1[j];
            }
            self.accel(world, tau, &q2[..n], &v2[..n], &mut a2, false);
            for j in 0..n {
                q3[j] = q[j] + 0.5 * h * v2[j];
                v3[j] = qd[j] + 0.5 * h * a2[j];
            }
            self.accel(world, tau, &q3[..n], &v3[..n], &mut a3, false);
            for j in 0..n {
                q4[j] = q[j] + h * v3[j];
                v4[j] = qd[j] + h * a3[j];
            }
            self.accel(world, tau, &q4[..n], &v4[..n], &mut a4, false);
            for j in 0..n {
                q[j] += h / 6.0 * (qd[j] + 2.0 * v2[j] + 2.0 * v3[j] + v4[j]);
                qd[j] += h / 6.0 * (a1[j] + 2.0 * a2[j] + 2.0 * a3[j] + a4[j]);
            }
        }
        let c = self.contact(world, q, qd);
        track(&c, &mut peaks);
        peaks
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::shapes::Shape;
    use forcenav_control::arm::{paper_3r, paper_3r_start};
    use forcenav_control::math::vec2;

    fn wall_world(x: f64) -> World {
        // Half-plane right of x (surface at x, obstacle beyond).
        World::new(
            vec![Shape::RoundedBox {
                center: vec2(x + 1.0, 0.0),
                half_extents: vec2(1.0, 5.0),
                angle: 0.0,
                radius: 0.0,
            }],
            1e4,
            0.0,
            0.0,
            2.0,
        )
    }

    #[test]
    fn tip_contact_pushes_back_through_the_jacobian() {
        let mut p = ArmPlant::new(paper_3r(), 0.01, 0.002);
        let q = paper_3r_start();
        let tip = p.model.tip_position(&q);
        // Surface 5 mm beyond the tip (link 3 points along +x at the start): the tip's end
        // cap (r = 1 cm) penetrates 5 mm.
        let w = wall_world(tip.x + 0.005);
        let c = p.contact(&w, &q, &[0.0; 3]);
        assert!(
            (c.tip_penetration - 0.005).abs() < 1e-9,
            "{}",
            c.tip_penetration
        );
        // The tip contact is sensed: it is not among the unsensed link penetrations.
        assert_eq!(c.link_penetration[..3], [0.0; 3]);
        let f = c.tip_force_on_robot;
        assert!((f - vec2(-50.0, 0.0)).norm() < 1e-6, "{f:?}");
        // τ = Jᵀ F at the tip.
        let mut j = nalgebra::DMatrix::zeros(2, 3);
        p.model.tip_jacobian_into(&q, &mut j);
        let expect = j.transpose() * nalgebra::DVector::from_column_slice(&[f.x, f.y]);
        for k in 0..3 {
            assert!(
                (c.tau[k] - expect[k]).abs() < 1e-9,
                "{k}: {} vs {}",
                c.tau[k],
                expect[k]
            );
        }
    }

    #[test]
    fn a_link_contact_is_not_a_tip_contact() {
        let mut p = ArmPlant::new(paper_3r(), 0.01, 0.002);
        let q = [0.0, 0.0, 0.0]; // stretched along +x, tip at 0.8
                                 // A disk touching link 1 from above at x = 0.2.
        let w = World::new(
            vec![Shape::Disk {
                center: vec2(0.2, 0.05),
                radius: 0.045,
            }],
            1e4,
            0.0,
            0.0,
            2.0,
        );
        let c = p.contact(&w, &q, &[0.0; 3]);
        assert!(c.link_penetration[0] > 0.0);
        assert_eq!(c.tip_force_on_robot, Vec2::zeros());
        // Recorded per (link, obstacle) pair: link 1 × obstacle 0.
        assert_eq!(p.n_obstacles(), 1);
        assert_eq!(p.pair_peaks()[0], c.link_penetration[0]);
        assert_eq!(p.pair_peaks()[1..], [0.0, 0.0]);
        assert!((c.link_penetration[0] - 0.005).abs() < 1e-3);
    }

    #[test]
    fn broad_phase_link_search_is_bit_exact() {
        // The arm swept over fig05's world with 1000 random capsules: the broad phase lists the
        // same (obstacle, link) pairs in the same order as the plain loop, so contacts, torques
        // and per-pair peaks agree bit for bit.
        let w = crate::world::contact::tests::cluttered(1000, 9);
        assert!(w.broad_phase().is_some());
        let plain = w.clone().without_broad_phase();
        let mut pa = ArmPlant::new(paper_3r(), 0.01, 0.002);
        let mut pb = ArmPlant::new(paper_3r(), 0.01, 0.002);
        let bits = |c: &ArmContact| {
            let mut v: Vec<u64> = c.tau.iter().map(|x| x.to_bits()).collect();
            v.extend(c.link_penetration.iter().map(|x| x.to_bits()));
            v.extend([
                c.tip_force_on_robot.x.to_bits(),
                c.tip_force_on_robot.y.to_bits(),
                c.tip_penetration.to_bits(),
                c.max_force.to_bits(),
            ]);
            v
        };
        let mut touching = 0;
        for k in 0..3000 {
            let t = k as f64 * 0.002;
            let q = [
                1.3 * (0.7 * t).sin(),
                1.8 * (1.1 * t).cos(),
                2.5 * (1.7 * t).sin(),
            ];
            let qd = [0.1, -0.2, 0.3];
            let (a, b) = (pa.contact(&w, &q, &qd), pb.contact(&plain, &q, &qd));
            assert_eq!(bits(&a), bits(&b), "at q = {q:?}");
            assert_eq!(pa.pair_peaks(), pb.pair_peaks());
            let (ra, rb) = (
                pa.contact_reuse(&w, &q, &qd),
                pb.contact_reuse(&plain, &q, &qd),
            );
            assert_eq!(bits(&ra), bits(&rb));
            touching += (a.max_force > 0.0) as usize;
        }
        assert!(touching > 300, "{touching}");
    }

    /// The plant as it was before the broad phase, the normal-axis cull and the shared
    /// forward pass: every pair marched, the model's own joint positions and point
    /// velocities, and a fresh workspace (hence a fresh forward pass) for every forward
    /// dynamics call — by ABA (`aba`, as the plant now) or by CRBA + RNEA + Cholesky (as the
    /// plant did before ABA).
    mod before {
        use super::*;

        pub struct Old {
            pub model: ArmModel,
            pub r: f64,
            pub ds: f64,
            pub active: Vec<(usize, usize, f64)>,
            pub aba: bool,
        }

        impl Old {
            fn apply(
                &self,
                w: &World,
                q: &[f64],
                qd: &[f64],
                k: (usize, usize, f64),
                out: &mut ArmContact,
            ) {
                let (oi, link, s) = k;
                let n = self.model.n_links();
                let mut joints = vec![Vec2::zeros(); n + 1];
                self.model.joint_positions_into(q, &mut joints);
                let len = self.model.links()[link].length;
                let (a, b) = (joints[link], joints[link + 1]);
                let p = a + (b - a) * (s / len);
                let v = self.model.point_velocity(q, qd, link, s);
                let Some((f, delta)) = w.point_force(oi, p, v, self.r) else {
                    return;
                };
                for (j, t) in out.tau.iter_mut().enumerate().take(link + 1) {
                    *t += cross(p - joints[j], f);
                }
                out.max_force = out.max_force.max(f.norm());
                if link + 1 == n && s >= len - self.r {
                    out.tip_force_on_robot += f;
                    out.tip_penetration = out.tip_penetration.max(delta);
                } else {
                    out.link_penetration[link] = out.link_penetration[link].max(delta);
                }
            }

            pub fn contact(&mut self, w: &World, q: &[f64], qd: &[f64]) -> ArmContact {
                self.active.clear();
                let n = self.model.n_links();
                let r = self.r;
                let mut joints = vec![Vec2::zeros(); n + 1];
                self.model.joint_positions_into(q, &mut joints);
                let mut out = ArmContact::default();
                for (oi, shape) in w.obstacles.iter().enumerate() {
                    let (lo, hi) = w.aabb(oi);
                    for link in 0..n {
                        let (a, b) = (joints[link], joints[link + 1]);
                        let (la, ha) = (a.inf(&b), a.sup(&b));
                        if ha.x + r < lo.x || ha.y + r < lo.y || la.x - r > hi.x || la.y - r > hi.y
                        {
                            continue;
                        }
                        let len = self.model.links()[link].length;
                        let mut best: Option<(f64, f64)> = None;
                        let mut s = 0.0;
                        loop {
                            let p = a + (b - a) * (s / len);
                            let clearance = shape.signed_distance(p) - r;
                            if clearance < 0.0 && best.is_none_or(|(bd, _)| -clearance > bd) {
                                best = Some((-clearance, s));
                            }
                            if s >= len {
                                break;
                            }
                            s = (s + clearance.max(self.ds)).min(len);
                        }
                        let Some((_, s)) = best else { continue };
                        if self.active.len() < 4 * MAX_LINKS {
                            self.active.push((oi, link, s));
                        }
                        self.apply(w, q, qd, (oi, link, s), &mut out);
                    }
                }
                out
            }

            pub fn accel(
                &mut self,
                w: &World,
                tau: &[f64],
                q: &[f64],
                qd: &[f64],
                search: bool,
            ) -> Vec<f64> {
                let c = if search {
                    self.contact(w, q, qd)
                } else {
                    let mut out = ArmContact::default();
                    for k in self.active.clone() {
                        self.apply(w, q, qd, k, &mut out);
                    }
                    out
                };
                let n = self.model.n_links();
                let total: Vec<f64> = (0..n).map(|j| tau[j] + c.tau[j]).collect();
                let mut data = ArmData::new(&self.model);
                let qdd = if self.aba {
                    forward_dynamics_aba(&self.model, &mut data, q, qd, &total)
                } else {
                    forcenav_control::arm::forward_dynamics(&self.model, &mut data, q, qd, &total)
                };
                qdd.as_slice().to_vec()
            }

            pub fn integrate(
                &mut self,
                w: &World,
                tau: &[f64],
                q: &mut [f64],
                qd: &mut [f64],
                dt: f64,
                sub: u32,
            ) {
                let n = self.model.n_links();
                let h = dt / sub as f64;
                for _ in 0..sub {
                    let a1 = self.accel(w, tau, q, qd, true);
                    let q2: Vec<f64> = (0..n).map(|j| q[j] + 0.5 * h * qd[j]).collect();
                    let v2: Vec<f64> = (0..n).map(|j| qd[j] + 0.5 * h * a1[j]).collect();
                    let a2 = self.accel(w, tau, &q2, &v2, false);
                    let q3: Vec<f64> = (0..n).map(|j| q[j] + 0.5 * h * v2[j]).collect();
                    let v3: Vec<f64> = (0..n).map(|j| qd[j] + 0.5 * h * a2[j]).collect();
                    let a3 = self.accel(w, tau, &q3, &v3, false);
                    let q4: Vec<f64> = (0..n).map(|j| q[j] + h * v3[j]).collect();
                    let v4: Vec<f64> = (0..n).map(|j| qd[j] + h * a3[j]).collect();
                    let a4 = self.accel(w, tau, &q4, &v4, false);
                    for j in 0..n {
                        q[j] += h / 6.0 * (qd[j] + 2.0 * v2[j] + 2.0 * v3[j] + v4[j]);
                        qd[j] += h / 6.0 * (a1[j] + 2.0 * a2[j] + 2.0 * a3[j] + a4[j]);
                    }
                }
            }
        }
    }

    #[test]
    fn plant_keeps_every_bit_of_the_code_it_replaced() {
        // The broad phase, the cull on the link's normal axis and the forward pass shared by
        // the contact points and the dynamics must change no bit of the plant's trajectory:
        // the arm driven through fig05's world with 1000 extra capsules, and through fig05's
        // world alone, by torques that press it into the obstacles, against the old code (q̈
        // by ABA in both: ABA's own change is checked by plant_with_aba_follows_crba_cholesky).
        for extra in [0, 1000] {
            let w = crate::world::contact::tests::cluttered(extra, 21);
            let mut new = ArmPlant::new(paper_3r(), 0.01, 0.002);
            let mut old = before::Old {
                model: paper_3r(),
                r: 0.01,
                ds: 0.002,
                active: Vec::new(),
                aba: true,
            };
            let (mut q, mut qd) = (paper_3r_start(), [0.0; 3]);
            let (mut qo, mut qdo) = (q, qd);
            let mut touched = 0;
            let start = paper_3r_start();
            for k in 0..3000 {
                // A PD law towards a configuration that sweeps the links across the disk.
                let t = k as f64 * 1e-3;
                let target = [
                    start[0] + 0.5 * (0.9 * t).sin(),
                    start[1] + 0.9 * (1.3 * t).sin(),
                    start[2] + 1.5 * (1.9 * t).sin(),
                ];
                let tau: Vec<f64> = (0..3)
                    .map(|j| 20.0 * (target[j] - q[j]) - 2.0 * qd[j])
                    .collect();
                let peaks = new.integrate(&w, &tau, &mut q, &mut qd, 1e-3, 10);
                old.integrate(&w, &tau, &mut qo, &mut qdo, 1e-3, 10);
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&q), bits(&qo), "q at step {k} ({extra} capsules)");
                assert_eq!(bits(&qd), bits(&qdo), "q̇ at step {k} ({extra} capsules)");
                touched += (peaks.max_force > 0.0) as usize;
            }
            assert!(touched > 100, "{extra}: {touched} steps in contact");
        }
    }

    #[test]
    fn plant_with_aba_follows_crba_cholesky() {
        // q̈ by the articulated-body algorithm instead of CRBA + RNEA + Cholesky changes the
        // plant by rounding only. Along 3 s of the PD sweep through fig05's world, in and out
        // of contact, each control period is integrated from the same state both ways: the
        // results must agree to 1e-14 rad and 1e-12 rad/s, a bound on rounding, not a fit to
        // the differences seen (the test prints them; BENCHMARKS.md, bullet "Arm plant").
        // (Whole trajectories drift apart further: contact switches amplify rounding
        // differences.)
        let w = crate::world::contact::tests::cluttered(0, 21);
        let mut new = ArmPlant::new(paper_3r(), 0.01, 0.002);
        let mut old = before::Old {
            model: paper_3r(),
            r: 0.01,
            ds: 0.002,
            active: Vec::new(),
            aba: false,
        };
        let start = paper_3r_start();
        let (mut q, mut qd) = (start, [0.0; 3]);
        let (mut dq, mut dqd, mut touched) = (0.0f64, 0.0f64, 0);
        for k in 0..3000 {
            let t = k as f64 * 1e-3;
            let target = [
                start[0] + 0.5 * (0.9 * t).sin(),
                start[1] + 0.9 * (1.3 * t).sin(),
                start[2] + 1.5 * (1.9 * t).sin(),
            ];
            let tau: Vec<f64> = (0..3)
                .map(|j| 20.0 * (target[j] - q[j]) - 2.0 * qd[j])
                .collect();
            let (mut qo, mut qdo) = (q, qd);
            let peaks = new.integrate(&w, &tau, &mut q, &mut qd, 1e-3, 10);
            old.integrate(&w, &tau, &mut qo, &mut qdo, 1e-3, 10);
            for j in 0..3 {
                dq = dq.max((q[j] - qo[j]).abs());
                dqd = dqd.max((qd[j] - qdo[j]).abs());
            }
            touched += (peaks.max_force > 0.0) as usize;
        }
        assert!(touched > 100, "{touched} steps in contact");
        assert!(dq <= 1e-14 && dqd <= 1e-12, "|Δq| {dq:e}, |Δq̇| {dqd:e}");
        eprintln!("one period, ABA vs CRBA + Cholesky: |Δq| ≤ {dq:e}, |Δq̇| ≤ {dqd:e}");
    }
}
