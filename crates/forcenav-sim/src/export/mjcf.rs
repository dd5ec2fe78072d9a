//! A scenario's world and point robot as MuJoCo MJCF, in the plane or in space: what
//! `examples/mujoco/fig05_point_mass.xml` does by hand, for any point-robot scenario
//! ([`to_mjcf`]).
//!
//! The mapping, each choice also stated in the written file's comments:
//!
//! | forcenav | MJCF |
//! |---|---|
//! | the point robot of mass M (`robot.mass`, the true mass) | a body on slide joints `x`, `y` (axes 1 0 0 and 0 1 0) at the origin — and `z` (0 0 1) in a 3-D scenario —, `mass = M` (placeholder inertia 1e-4: no joint turns it), motors `ux`, `uy` (`uz`) (gear 1) on the joints; its collision geometry a sphere `robot` of radius r ([`MjcfOptions::robot_radius`], 2 mm as in the hand-written file) |
//! | the point's contact | every obstacle shrunk by r: the sphere touches a shrunk obstacle exactly when its centre reaches the true surface, so the penetration is the point's |
//! | `disk` (centre c, radius R) | `cylinder` at c, radius R − r, half-height [`MjcfOptions::half_height`] |
//! | `sphere` (centre c, radius R; 3-D) | `sphere` at c, radius R − r: exact |
//! | `capsule` (a, b, R) | `capsule` `fromto` a–b (at z = 0 in the plane), radius R − r; when a = b a `cylinder` in the plane, a `sphere` in space |
//! | `rounded_box` (c, h, θ, R) | `box` at c turned by θ about z (as a quaternion), half sizes h + R − r: its faces are exact; MuJoCo has no rounded box, so each corner, rounded with radius R in forcenav, is rounded here by the sphere's own radius r (the sphere rolls round the box's sharp edge), and lies up to (R − r)(√2 − 1) farther out along the diagonal |
//! | `box` (c, h, `rpy`, rounding R; 3-D) | `box` at c, `quat` the rotation R = Rz(yaw)·Ry(pitch)·Rx(roll) of URDF's `rpy` ([`rpy_quat`], MuJoCo's order w x y z), half sizes h + R − r: as the rounded box, the faces are exact and every edge and corner is rounded by r instead of R — an edge lies up to (R − r)(√2 − 1) farther out along its bisector, a corner up to (R − r)(√3 − 1) along its diagonal |
//! | `group` (smooth union, blend k) | one geom per member, as above, under a comment: MuJoCo has no smooth union, so where members meet their surfaces cross in sharp edges instead of forcenav's fillets (which also move the surface out by up to k/4 there) |
//! | `world.stiffness` K, `world.damping` c | `solref = "−K/M −B/M"` on every geom (negative values are stiffness and damping directly, per unit of MuJoCo's effective mass, which for a body on slide joints only is M), with B = c·f_d: MuJoCo's damping is linear, forcenav's Hunt–Crossley K δ (1 + c δ̇) is linearised at the penetration δ = f_d/K where the controller regulates the force (B = 0 and `-0` when c = 0, as in the hand-written file); `solimp = "0.01 0.01 0.001 0.5 2"`, the hand-written file's small constant impedance (a pressed contact 1 % stiffer, examples/mujoco/README.md) |
//! | `world.friction` μ | `condim = 1`, friction 0 when μ = 0; else `condim = 3`, `friction = "μ 0 0"` (MuJoCo's soft Coulomb cone for forcenav's regularised Coulomb law) |
//! | the plant substep T/`substeps` | `timestep`, `integrator = "Euler"` (MuJoCo's semi-implicit Euler, as the hand-written file; forcenav integrates by RK4), no gravity |
//! | start, goal | a keyframe `start` with qpos = the start (the body stays at the origin: qpos is the position), a site `goal` (visual only: sites do not collide) |
//! | `world.workspace` | not represented: MuJoCo has no workspace bound (forcenav ends a run `left_workspace` beyond its radius); said in a comment |
//!
//! An arm scenario (`robot.kind = "arm"`) is refused ([`ExportError`]): its links, joints and
//! link radius need a different model (`examples/mujoco/fig12_arm.xml` is hand-written).
//!
//! What it is not: a writer of files (the CLI writes the text atomically) or of the
//! controller: MuJoCo is the plant, forcenav's controller runs beside it
//! (`examples/mujoco/mujoco_fig05.py`, `mujoco_fig05_3d.py`).

use std::fmt::Write as _;

use crate::scenario::{ObstacleSpec, RobotKind};
use crate::Model;

/// Choices of the export that the scenario does not make.
#[derive(Clone, Debug, PartialEq)]
pub struct MjcfOptions {
    /// Radius r of the robot's collision sphere (m, > 0): MuJoCo has no point geom, so the
    /// robot is a small sphere and every obstacle is shrunk by r. 2 mm, as
    /// `examples/mujoco/fig05_point_mass.xml`.
    pub robot_radius: f64,
    /// Half-height of a planar scenario's cylinders and boxes along z (m, > r): any value
    /// above the sphere's radius gives the same contacts in the plane. 5 cm, as the
    /// hand-written file. A 3-D scenario's obstacles have their own heights.
    pub half_height: f64,
}

impl Default for MjcfOptions {
    fn default() -> Self {
        MjcfOptions {
            robot_radius: 0.002,
            half_height: 0.05,
        }
    }
}

/// Why a scenario cannot be written as MJCF.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ExportError {
    /// A part of the scenario that the export cannot represent, named by its dotted key.
    #[error("`{field}`: {message}")]
    Unsupported {
        /// Dotted path of the key (`robot.kind`, `world.obstacles[1].members[0].radius`).
        field: String,
        /// What is not supported, and why.
        message: String,
    },
    /// An option out of its range.
    #[error("{0}")]
    Options(String),
}

impl ExportError {
    /// The scenario key the error is about, if any (for pointing at it in the file).
    pub fn field(&self) -> Option<&str> {
        match self {
            ExportError::Unsupported { field, .. } => Some(field),
            ExportError::Options(_) => None,
        }
    }
}

/// A scenario written as MJCF.
#[derive(Clone, Debug, PartialEq)]
pub struct Mjcf {
    /// The XML text.
    pub xml: String,
    /// Obstacle geoms written (a group's members count one each).
    pub geoms: usize,
    /// The scenario's obstacles (a group counts one).
    pub obstacles: usize,
    /// MuJoCo's timestep: the plant substep (s).
    pub timestep: f64,
    /// The robot's slide joints: 2 in the plane (x, y), 3 in space (x, y, z).
    pub dim: usize,
}

/// The unit quaternion (w, x, y, z), MuJoCo's order, of the rotation
/// R = Rz(yaw)·Ry(pitch)·Rx(roll) of URDF's fixed-axis `rpy = [roll, pitch, yaw]` (rad): the
/// product q_z(yaw) q_y(pitch) q_x(roll), w ≥ 0 unless w = 0.
///
/// ```
/// use forcenav_sim::export::mjcf::rpy_quat;
/// let q = rpy_quat([0.0, 0.0, std::f64::consts::FRAC_PI_2]); // a quarter turn about z
/// let h = std::f64::consts::FRAC_1_SQRT_2;
/// assert!((q[0] - h).abs() < 1e-15 && (q[3] - h).abs() < 1e-15);
/// assert_eq!((q[1], q[2]), (0.0, 0.0));
/// ```
pub fn rpy_quat(rpy: [f64; 3]) -> [f64; 4] {
    let (sr, cr) = (rpy[0] / 2.0).sin_cos();
    let (sp, cp) = (rpy[1] / 2.0).sin_cos();
    let (sy, cy) = (rpy[2] / 2.0).sin_cos();
    let q = [
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    ];
    // q and −q are one rotation: the one with w ≥ 0, so that rpy = 0 is "1 0 0 0".
    if q[0] < 0.0 {
        q.map(|c| -c)
    } else {
        q
    }
}

/// A number for the XML: Rust's shortest round-trip form after rounding to 12 significant
/// digits, so that 0.035 − 0.002 is written `0.033` (the rounding is far below any length
/// or time a scenario holds).
fn num(x: f64) -> String {
    let rounded: f64 = format!("{x:.11e}").parse().unwrap_or(x);
    if rounded == 0.0 {
        "0".into()
    } else {
        format!("{rounded}")
    }
}

/// The points `ps` as one attribute value.
fn nums(ps: &[f64]) -> String {
    ps.iter().map(|&x| num(x)).collect::<Vec<_>>().join(" ")
}

/// A point of the scenario as an MJCF position: a planar one at z = 0, a 3-D one as it is.
fn point(p: &[f64]) -> String {
    if p.len() == 2 {
        format!("{} 0", nums(p))
    } else {
        nums(p)
    }
}

/// XML-escapes `s` for an attribute or a comment (`--` cannot appear in a comment).
fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace("--", "- -")
}

/// The attributes every obstacle geom has: it is hit, it hits nothing.
const FIXED: &str = r#"contype="0" conaffinity="1""#;

/// Writes the geom of one shape (not a group) as `name` under `path` (its key in the file).
fn shape_geom(
    out: &mut String,
    o: &ObstacleSpec,
    name: &str,
    path: &str,
    opts: &MjcfOptions,
) -> Result<(), ExportError> {
    let r = opts.robot_radius;
    let shrunk = |key: &str, value: f64, what: &str| -> Result<f64, ExportError> {
        if value - r > 0.0 {
            Ok(value - r)
        } else {
            Err(ExportError::Unsupported {
                field: format!("{path}.{key}"),
                message: format!(
                    "{what} {} m is not larger than the robot sphere's radius {} m: the \
                     obstacle shrunk by it would be empty (a smaller --robot-radius exports it)",
                    num(value),
                    num(r)
                ),
            })
        }
    };
    let h = num(opts.half_height);
    match o {
        ObstacleSpec::Disk { center, radius } => {
            let rr = shrunk("radius", *radius, "radius")?;
            writeln!(
                out,
                r#"    <geom name="{name}" type="cylinder" pos="{}" size="{} {h}" {FIXED}/>"#,
                point(center),
                num(rr)
            )
        }
        ObstacleSpec::Sphere { center, radius } => {
            let rr = shrunk("radius", *radius, "radius")?;
            writeln!(
                out,
                r#"    <geom name="{name}" type="sphere" pos="{}" size="{}" {FIXED}/>"#,
                point(center),
                num(rr)
            )
        }
        ObstacleSpec::Capsule { a, b, radius } => {
            let rr = shrunk("radius", *radius, "radius")?;
            let length = a.iter().zip(b).map(|(p, q)| (p - q) * (p - q)).sum::<f64>();
            if length.sqrt() > 1e-12 {
                writeln!(
                    out,
                    r#"    <geom name="{name}" type="capsule" fromto="{} {}" size="{}" {FIXED}/>"#,
                    point(a),
                    point(b),
                    num(rr)
                )
            } else if a.len() == 2 {
                // A capsule of zero length is a disk; MuJoCo refuses a fromto of one point.
                writeln!(
                    out,
                    r#"    <geom name="{name}" type="cylinder" pos="{}" size="{} {h}" {FIXED}/>"#,
                    point(a),
                    num(rr)
                )
            } else {
                // In space it is a ball.
                writeln!(
                    out,
                    r#"    <geom name="{name}" type="sphere" pos="{}" size="{}" {FIXED}/>"#,
                    point(a),
                    num(rr)
                )
            }
        }
        ObstacleSpec::RoundedBox {
            center,
            half_extents,
            angle,
            radius,
        } => {
            let hx = shrunk("half_extents", half_extents[0] + radius, "half extent + radius")?;
            let hy = shrunk("half_extents", half_extents[1] + radius, "half extent + radius")?;
            let q = [(angle / 2.0).cos(), 0.0, 0.0, (angle / 2.0).sin()];
            writeln!(
                out,
                r#"    <geom name="{name}" type="box" pos="{}" quat="{}" size="{} {} {h}" {FIXED}/>"#,
                point(center),
                nums(&q),
                num(hx),
                num(hy)
            )
        }
        ObstacleSpec::Box {
            center,
            half_extents,
            rounding,
            rpy,
        } => {
            let mut size = [0.0; 3];
            for (s, he) in size.iter_mut().zip(half_extents) {
                *s = shrunk("half_extents", he + rounding, "half extent + rounding")?;
            }
            writeln!(
                out,
                r#"    <geom name="{name}" type="box" pos="{}" quat="{}" size="{}" {FIXED}/>"#,
                point(center),
                nums(&rpy_quat(*rpy)),
                nums(&size)
            )
        }
        ObstacleSpec::Group { .. } => unreachable!("groups are written by obstacle_geoms"),
    }
    .expect("writing to a String does not fail");
    Ok(())
}

/// Writes the geoms of obstacle `i` (a group's members one each, under a comment); returns
/// how many.
fn obstacle_geoms(
    out: &mut String,
    i: usize,
    o: &ObstacleSpec,
    opts: &MjcfOptions,
) -> Result<usize, ExportError> {
    let path = format!("world.obstacles[{i}]");
    match o {
        ObstacleSpec::Group { blend, members } => {
            let _ = writeln!(
                out,
                "    <!-- obstacle {i}: a smooth union (group, blend k = {} m) of {} members, \
                 one geom each: MuJoCo has no smooth union, so where the members meet their \
                 surfaces cross in sharp edges here, where forcenav's blend rounds the inner \
                 corners with fillets and moves the surface out by up to k/4 = {} m -->",
                num(*blend),
                members.len(),
                num(blend / 4.0)
            );
            for (j, m) in members.iter().enumerate() {
                let member = format!("{path}.members[{j}]");
                shape_geom(out, m, &format!("obstacle{i}_member{j}"), &member, opts)?;
            }
            Ok(members.len())
        }
        _ => {
            shape_geom(out, o, &format!("obstacle{i}"), &path, opts)?;
            Ok(1)
        }
    }
}

/// The header's paragraph on the robot and the shapes, in the plane (`dim` 2) or in space.
fn robot_paragraph(model: &Model, opts: &MjcfOptions, dim: usize) -> String {
    let mass = num(model.mass);
    let r = num(opts.robot_radius);
    if dim == 3 {
        format!(
            "     The robot: a {mass} kg body on three slide joints (x, y, z), no gravity; its\n     \
             collision geometry a sphere of radius r = {r} m. forcenav's robot is a point, so\n     \
             every obstacle is shrunk by r: the sphere touches a shrunk obstacle exactly when\n     \
             its centre reaches the true surface, and the penetration is the point's. Spheres\n     \
             are spheres and capsules capsules (exact); a box is a box turned by its rpy\n     \
             (quat = Rz(yaw) Ry(pitch) Rx(roll), w x y z) of half sizes h + R - r, exact on its\n     \
             faces, its edges and corners rounded by the sphere's radius r instead of the\n     \
             rounding R (MuJoCo has no rounded box: an edge lies up to (R - r)(sqrt 2 - 1), a\n     \
             corner up to (R - r)(sqrt 3 - 1) farther out); a group's members are one geom\n     \
             each (no smooth union)."
        )
    } else {
        format!(
            "     The robot: a {mass} kg body on two slide joints (x, y) in the horizontal plane, no\n     \
             gravity; its collision geometry a sphere of radius r = {r} m. forcenav's robot is a\n     \
             point, so every obstacle is shrunk by r: the sphere touches a shrunk obstacle exactly\n     \
             when its centre reaches the true surface, and the penetration is the point's. Disks\n     \
             are cylinders along z, capsules capsules; a rounded box is a box of half sizes\n     \
             h + R - r, exact on its faces, its corners rounded by the sphere's radius r instead of\n     \
             R (MuJoCo has no rounded box); a group's members are one geom each (no smooth union)."
        )
    }
}

/// The header comment: where the file comes from and every mapping choice with its numbers.
fn header(model: &Model, opts: &MjcfOptions, solref: &str, timestep: f64, dim: usize) -> String {
    let s = &model.spec;
    let w = &s.world;
    let mut t = String::new();
    let _ = writeln!(
        t,
        "<!-- forcenav scenario {} as MuJoCo MJCF, written by `forcenav export mjcf`.\n     \
         {}\n",
        escape(&s.name),
        escape(&s.description)
    );
    let _ = writeln!(t, "{}", robot_paragraph(model, opts, dim));
    let damping = if w.damping > 0.0 {
        format!(
            "forcenav's Hunt-Crossley damping f = K d (1 + c d'), c = {} s/m, linearised at\n     \
             the regulated penetration d = f_d/K: B = c f_d = {} N s/m",
            num(w.damping),
            num(w.damping * model.supervisor.f_d)
        )
    } else {
        "no damping (world.damping = 0)".to_string()
    };
    let friction = if w.friction > 0.0 {
        format!(
            "condim = 3 with friction mu = {} (MuJoCo's soft Coulomb cone; forcenav's is\n     \
             regularised below 1e-4 m/s)",
            num(w.friction)
        )
    } else {
        "frictionless (condim = 1)".to_string()
    };
    let _ = writeln!(
        t,
        "\n     Contact: {friction}; solref = \"{solref}\":\n     \
         world.stiffness K = {} N/m and {damping},\n     \
         each divided by the mass (negative solref values are stiffness and damping directly,\n     \
         per unit of MuJoCo's effective mass, here the body's {} kg), so that force /\n     \
         penetration is K; solimp with dmin = dmax = 0.01: a small constant impedance (a\n     \
         pressed contact 1 % stiffer). MuJoCo steps at the scenario's plant substep,\n     \
         timestep = 1/({} Hz x {} substeps) = {} s, with its semi-implicit Euler integrator\n     \
         (forcenav integrates its plant by RK4); the controller runs at {} Hz beside it.",
        num(w.stiffness),
        num(model.mass),
        num(model.rate),
        model.substeps,
        num(timestep),
        num(model.rate)
    );
    let _ = write!(
        t,
        "\n     Not represented: the workspace {} of radius {} m (forcenav ends a run\n     \
         `left_workspace` beyond it). The keyframe `start` holds the start position\n     \
         ({}); the site `goal` marks the goal ({}) and does not collide. -->",
        if dim == 3 { "ball" } else { "disk" },
        num(w.workspace.radius),
        nums(&s.start),
        nums(&s.goal)
    );
    t
}

/// The refusals that do not depend on an obstacle: an arm, options out of range.
fn check(model: &Model, opts: &MjcfOptions) -> Result<(), ExportError> {
    if model.spec.robot.kind == RobotKind::Arm || model.arm.is_some() {
        return Err(ExportError::Unsupported {
            field: "robot.kind".into(),
            message: "robot.kind = \"arm\" is not supported: the MJCF export writes the point \
                      robot only (a body on slide joints); an arm's links, hinge joints and \
                      link radius need another model (examples/mujoco/fig12_arm.xml is written \
                      by hand)"
                .into(),
        });
    }
    let r = opts.robot_radius;
    if !(r.is_finite() && r > 0.0) {
        return Err(ExportError::Options(format!(
            "--robot-radius {r}: the robot sphere needs a radius > 0 (MuJoCo has no point geom)"
        )));
    }
    if !(opts.half_height.is_finite() && opts.half_height > r) {
        return Err(ExportError::Options(format!(
            "half-height {} m: the obstacles must be taller than the robot sphere ({} m)",
            opts.half_height, r
        )));
    }
    Ok(())
}

/// `model`'s world and point robot as MJCF, a 2-D scenario's or a 3-D one's ([`Model::dim`];
/// see the module's table for the mapping). Refuses an arm scenario, an obstacle no larger
/// than the robot sphere, and options out of range, naming the key.
pub fn to_mjcf(model: &Model, opts: &MjcfOptions) -> Result<Mjcf, ExportError> {
    check(model, opts)?;
    let s = &model.spec;
    let dim = model.dim();
    let w = &s.world;
    let r = opts.robot_radius;
    let timestep = model.period / model.substeps as f64;
    let m = model.mass;
    let damping = w.damping * model.supervisor.f_d;
    let solref = format!("-{} -{}", num(w.stiffness / m), num(damping / m));
    let contact = if w.friction > 0.0 {
        format!(r#"condim="3" friction="{} 0 0""#, num(w.friction))
    } else {
        r#"condim="1" friction="0 0 0""#.to_string()
    };
    let mut x = header(model, opts, &solref, timestep, dim);
    let _ = writeln!(x);
    let _ = writeln!(x, r#"<mujoco model="forcenav-{}">"#, escape(&s.name));
    let _ = writeln!(
        x,
        r#"  <option timestep="{}" gravity="0 0 0" integrator="Euler"/>"#,
        num(timestep)
    );
    let _ = writeln!(x, "  <default>");
    let _ = writeln!(
        x,
        r#"    <geom {contact} solref="{solref}" solimp="0.01 0.01 0.001 0.5 2"/>"#
    );
    let _ = writeln!(x, "  </default>");
    let _ = writeln!(x, "  <worldbody>");
    let mut geoms = 0;
    for (i, o) in w.obstacles.iter().enumerate() {
        geoms += obstacle_geoms(&mut x, i, o, opts)?;
    }
    let _ = writeln!(
        x,
        r#"    <site name="goal" type="sphere" pos="{}" size="{}" rgba="0 0.6 0 0.5"/>"#,
        point(&s.goal),
        num(r)
    );
    robot_body(&mut x, m, r, dim);
    let _ = writeln!(x, "  </worldbody>");
    let _ = writeln!(x, "  <actuator>");
    for axis in &AXES[..dim] {
        let _ = writeln!(x, r#"    <motor name="u{axis}" joint="{axis}" gear="1"/>"#);
    }
    let _ = writeln!(x, "  </actuator>");
    let _ = writeln!(x, "  <keyframe>");
    let _ = writeln!(x, r#"    <key name="start" qpos="{}"/>"#, nums(&s.start));
    let _ = writeln!(x, "  </keyframe>");
    let _ = writeln!(x, "</mujoco>");
    Ok(Mjcf {
        xml: x,
        geoms,
        obstacles: w.obstacles.len(),
        timestep,
        dim,
    })
}

/// The slide joints' names, in order; joint k slides along world axis k.
const AXES: [&str; 3] = ["x", "y", "z"];

/// The robot: a body of mass `m` on `dim` slide joints (x, y and, in space, z), a sphere of
/// radius `r`.
fn robot_body(x: &mut String, m: f64, r: f64, dim: usize) {
    let _ = writeln!(x, r#"    <body name="robot" pos="0 0 0">"#);
    for (k, axis) in AXES[..dim].iter().enumerate() {
        let mut dir = [0.0; 3];
        dir[k] = 1.0;
        let _ = writeln!(
            x,
            r#"      <joint name="{axis}" type="slide" axis="{}"/>"#,
            nums(&dir)
        );
    }
    let _ = writeln!(
        x,
        r#"      <inertial pos="0 0 0" mass="{}" diaginertia="1e-4 1e-4 1e-4"/>"#,
        num(m)
    );
    let _ = writeln!(
        x,
        r#"      <geom name="robot" type="sphere" size="{}" contype="1" conaffinity="0" mass="0"/>"#,
        num(r)
    );
    let _ = writeln!(x, "    </body>");
}

#[cfg(test)]
mod tests {
    use std::collections::HashMap;

    use super::*;
    use crate::scenario::builtin;
    use crate::Spec;

    /// An element of the written XML: its tag and attributes.
    #[derive(Debug)]
    struct El {
        tag: String,
        attrs: HashMap<String, String>,
    }

    impl El {
        fn get(&self, k: &str) -> &str {
            self.attrs
                .get(k)
                .unwrap_or_else(|| panic!("{} has no {k}", self.tag))
        }
        fn nums(&self, k: &str) -> Vec<f64> {
            self.get(k)
                .split_whitespace()
                .map(|v| v.parse().unwrap())
                .collect()
        }
    }

    /// Every element of `xml`, in order, and its comments; panics unless it is well-formed
    /// XML with one root `mujoco`.
    fn parse(xml: &str) -> (Vec<El>, Vec<String>) {
        use quick_xml::events::Event;
        let mut r = quick_xml::Reader::from_str(xml);
        r.config_mut().check_end_names = true;
        let (mut els, mut comments, mut depth, mut roots) = (Vec::new(), Vec::new(), 0, 0);
        loop {
            let ev = r.read_event().expect("well-formed XML");
            let (e, opens) = match ev {
                Event::Start(e) => (e, true),
                Event::Empty(e) => (e, false),
                Event::End(_) => {
                    depth -= 1;
                    continue;
                }
                Event::Comment(c) => {
                    comments.push(String::from_utf8(c.to_vec()).unwrap());
                    continue;
                }
                Event::Eof => break,
                _ => continue,
            };
            if depth == 0 {
                roots += 1;
            }
            let attrs = e
                .attributes()
                .map(|a| {
                    let a = a.expect("a well-formed attribute");
                    (
                        String::from_utf8(a.key.as_ref().to_vec()).unwrap(),
                        a.unescape_value().unwrap().into_owned(),
                    )
                })
                .collect();
            els.push(El {
                tag: String::from_utf8(e.name().as_ref().to_vec()).unwrap(),
                attrs,
            });
            if opens {
                depth += 1;
            }
        }
        assert_eq!(depth, 0);
        assert_eq!(roots, 1);
        assert_eq!(els[0].tag, "mujoco");
        (els, comments)
    }

    fn model_of(toml: &str) -> Model {
        Spec::from_toml(toml).unwrap().compile().unwrap()
    }

    fn close(a: &[f64], b: &[f64]) {
        assert_eq!(a.len(), b.len(), "{a:?} vs {b:?}");
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() < 1e-12, "{a:?} vs {b:?}");
        }
    }

    #[test]
    fn fig05_is_the_hand_written_model() {
        let model = model_of(builtin("fig05-disk-pi").unwrap());
        let out = to_mjcf(&model, &MjcfOptions::default()).unwrap();
        assert_eq!((out.obstacles, out.geoms), (2, 4));
        assert_eq!(out.timestep, 1e-4);
        let (els, comments) = parse(&out.xml);
        let one = |tag: &str| {
            let v: Vec<&El> = els.iter().filter(|e| e.tag == tag).collect();
            assert_eq!(v.len(), 1, "{tag}");
            v[0]
        };
        let opt = one("option");
        assert_eq!(opt.get("timestep"), "0.0001");
        assert_eq!(opt.get("gravity"), "0 0 0");
        assert_eq!(opt.get("integrator"), "Euler");
        let geoms: Vec<&El> = els.iter().filter(|e| e.tag == "geom").collect();
        // The default class, four obstacle geoms (the disk, the Π's three capsules), the robot.
        assert_eq!(geoms.len(), 6);
        let default = geoms[0];
        assert_eq!(default.get("solref"), "-10000 -0");
        assert_eq!(default.get("solimp"), "0.01 0.01 0.001 0.5 2");
        assert_eq!(default.get("condim"), "1");
        assert_eq!(default.get("friction"), "0 0 0");
        let disk = geoms[1];
        assert_eq!(disk.get("type"), "cylinder");
        close(&disk.nums("pos"), &[0.535, 0.36, 0.0]);
        close(&disk.nums("size"), &[0.033, 0.05]);
        let want = [
            [0.32, 0.55, 0.0, 0.44, 0.55, 0.0],
            [0.32, 0.66, 0.0, 0.44, 0.66, 0.0],
            [0.44, 0.55, 0.0, 0.44, 0.66, 0.0],
        ];
        for (g, w) in geoms[2..5].iter().zip(want) {
            assert_eq!(g.get("type"), "capsule");
            close(&g.nums("fromto"), &w);
            close(&g.nums("size"), &[0.008]);
        }
        for g in &geoms[1..5] {
            assert_eq!((g.get("contype"), g.get("conaffinity")), ("0", "1"));
        }
        let robot = geoms[5];
        assert_eq!(robot.get("name"), "robot");
        assert_eq!(robot.get("type"), "sphere");
        close(&robot.nums("size"), &[0.002]);
        assert_eq!((robot.get("contype"), robot.get("conaffinity")), ("1", "0"));
        assert_eq!(one("inertial").get("mass"), "1");
        let joints: Vec<(&str, &str, &str)> = els
            .iter()
            .filter(|e| e.tag == "joint")
            .map(|e| (e.get("name"), e.get("type"), e.get("axis")))
            .collect();
        assert_eq!(joints, [("x", "slide", "1 0 0"), ("y", "slide", "0 1 0")]);
        let motors: Vec<(&str, &str)> = els
            .iter()
            .filter(|e| e.tag == "motor")
            .map(|e| (e.get("name"), e.get("joint")))
            .collect();
        assert_eq!(motors, [("ux", "x"), ("uy", "y")]);
        close(&one("key").nums("qpos"), &[0.6, 0.25]);
        close(&one("site").nums("pos"), &[0.37, 0.6, 0.0]);
        // The group's comment says how it is approximated.
        assert!(comments
            .iter()
            .any(|c| c.contains("obstacle 1: a smooth union") && c.contains("3 members")));
        assert!(comments[0].contains("fig05-disk-pi") && comments[0].contains("left_workspace"));
    }

    /// A world of every shape kind, with damping, friction, a 2 kg robot and 5 substeps.
    const EVERY_KIND: &str = r#"
name = "every-kind"
description = "one obstacle of each kind"
start = [-0.5, -0.5]
goal = [0.5, 0.5]
[robot]
mass = 2.0
[world]
stiffness = 2e4
damping = 0.5
friction = 0.3
[[world.obstacles]]
kind = "disk"
center = [0.0, 0.5]
radius = 0.05
[[world.obstacles]]
kind = "capsule"
a = [-0.3, 0.0]
b = [-0.1, 0.1]
radius = 0.02
[[world.obstacles]]
kind = "capsule"
a = [0.3, -0.3]
b = [0.3, -0.3]
radius = 0.03
[[world.obstacles]]
kind = "rounded_box"
center = [0.2, 0.0]
half_extents = [0.1, 0.04]
angle = 0.5
radius = 0.01
[[world.obstacles]]
kind = "group"
blend = 0.02
members = [
  { kind = "disk", center = [-0.5, 0.3], radius = 0.04 },
  { kind = "rounded_box", center = [-0.5, 0.4], half_extents = [0.02, 0.06], radius = 0.0 },
]
[sim]
control_rate = 500.0
plant_substeps = 5
"#;

    #[test]
    fn every_shape_kind_one_geom_each_with_its_size() {
        let model = model_of(EVERY_KIND);
        let out = to_mjcf(&model, &MjcfOptions::default()).unwrap();
        assert_eq!((out.obstacles, out.geoms), (5, 6));
        assert_eq!(out.timestep, 1.0 / 2500.0);
        let (els, _) = parse(&out.xml);
        assert_eq!(
            els.iter()
                .find(|e| e.tag == "option")
                .unwrap()
                .get("timestep"),
            "0.0004"
        );
        let geoms: Vec<&El> = els.iter().filter(|e| e.tag == "geom").collect();
        let default = geoms[0];
        // K/M = 1e4, B/M = c f_d / M (f_d = the default preset's 0.1 N... as compiled).
        let fd = model.supervisor.f_d;
        close(&default.nums("solref"), &[-1e4, -(0.5 * fd / 2.0)]);
        assert_eq!(default.get("condim"), "3");
        close(&default.nums("friction"), &[0.3, 0.0, 0.0]);
        let by_name = |n: &str| {
            *geoms
                .iter()
                .find(|g| g.attrs.get("name").map(String::as_str) == Some(n))
                .unwrap()
        };
        let g = by_name("obstacle0");
        assert_eq!(g.get("type"), "cylinder");
        close(&g.nums("size"), &[0.048, 0.05]);
        let g = by_name("obstacle1");
        assert_eq!(g.get("type"), "capsule");
        close(&g.nums("fromto"), &[-0.3, 0.0, 0.0, -0.1, 0.1, 0.0]);
        close(&g.nums("size"), &[0.018]);
        // A capsule of zero length is a disk.
        let g = by_name("obstacle2");
        assert_eq!(g.get("type"), "cylinder");
        close(&g.nums("pos"), &[0.3, -0.3, 0.0]);
        close(&g.nums("size"), &[0.028, 0.05]);
        let g = by_name("obstacle3");
        assert_eq!(g.get("type"), "box");
        close(&g.nums("size"), &[0.108, 0.048, 0.05]);
        close(&g.nums("quat"), &[0.25f64.cos(), 0.0, 0.0, 0.25f64.sin()]);
        let g = by_name("obstacle4_member0");
        close(&g.nums("size"), &[0.038, 0.05]);
        let g = by_name("obstacle4_member1");
        assert_eq!(g.get("type"), "box");
        close(&g.nums("size"), &[0.018, 0.058, 0.05]);
        close(&g.nums("quat"), &[1.0, 0.0, 0.0, 0.0]);
        assert_eq!(
            els.iter()
                .find(|e| e.tag == "inertial")
                .unwrap()
                .get("mass"),
            "2"
        );
        // A larger robot sphere shrinks every obstacle by its radius.
        let big = MjcfOptions {
            robot_radius: 0.01,
            ..MjcfOptions::default()
        };
        let (els, _) = parse(&to_mjcf(&model, &big).unwrap().xml);
        let g = els
            .iter()
            .find(|e| {
                e.tag == "geom" && e.attrs.get("name").map(String::as_str) == Some("obstacle0")
            })
            .unwrap();
        close(&g.nums("size"), &[0.04, 0.05]);
    }

    #[test]
    fn arms_thin_obstacles_and_bad_options_are_refused_naming_the_key() {
        let arm = model_of(builtin("fig12-arm-disk-pi").unwrap());
        let e = to_mjcf(&arm, &MjcfOptions::default()).unwrap_err();
        assert_eq!(e.field(), Some("robot.kind"));
        assert!(
            e.to_string()
                .contains("robot.kind = \"arm\" is not supported"),
            "{e}"
        );
        let model = model_of(EVERY_KIND);
        let thick = MjcfOptions {
            robot_radius: 0.03,
            ..MjcfOptions::default()
        };
        let e = to_mjcf(&model, &thick).unwrap_err();
        assert_eq!(e.field(), Some("world.obstacles[1].radius"), "{e}");
        let thicker = MjcfOptions {
            robot_radius: 0.045,
            ..MjcfOptions::default()
        };
        let toml = EVERY_KIND
            .replace("radius = 0.02\n", "radius = 0.05\n")
            .replace("radius = 0.03\n", "radius = 0.05\n");
        let toml = toml.replace("half_extents = [0.1, 0.04]", "half_extents = [0.1, 0.1]");
        let e = to_mjcf(&model_of(&toml), &thicker).unwrap_err();
        assert_eq!(
            e.field(),
            Some("world.obstacles[4].members[0].radius"),
            "{e}"
        );
        for r in [0.0, -1.0, f64::NAN] {
            let bad = MjcfOptions {
                robot_radius: r,
                ..MjcfOptions::default()
            };
            let e = to_mjcf(&model, &bad).unwrap_err();
            assert_eq!(e.field(), None);
        }
    }

    fn fig05_3d() -> Model {
        model_of(include_str!("../../../../scenarios/space/fig05-3d.toml"))
    }

    fn geoms_by_name(els: &[El]) -> HashMap<&str, &El> {
        els.iter()
            .filter(|e| e.tag == "geom")
            .filter_map(|e| Some((e.attrs.get("name")?.as_str(), e)))
            .collect()
    }

    #[test]
    fn fig05_3d_is_a_body_on_three_slides_among_a_sphere_and_three_boxes() {
        let model = fig05_3d();
        assert_eq!(model.dim(), 3);
        let out = to_mjcf(&model, &MjcfOptions::default()).unwrap();
        assert_eq!((out.obstacles, out.geoms, out.dim), (2, 4, 3));
        assert_eq!(out.timestep, 1e-4);
        let (els, comments) = parse(&out.xml);
        let joints: Vec<(&str, &str, &str)> = els
            .iter()
            .filter(|e| e.tag == "joint")
            .map(|e| (e.get("name"), e.get("type"), e.get("axis")))
            .collect();
        assert_eq!(
            joints,
            [
                ("x", "slide", "1 0 0"),
                ("y", "slide", "0 1 0"),
                ("z", "slide", "0 0 1")
            ]
        );
        let motors: Vec<(&str, &str)> = els
            .iter()
            .filter(|e| e.tag == "motor")
            .map(|e| (e.get("name"), e.get("joint")))
            .collect();
        assert_eq!(motors, [("ux", "x"), ("uy", "y"), ("uz", "z")]);
        let one = |tag: &str| els.iter().find(|e| e.tag == tag).unwrap();
        close(&one("key").nums("qpos"), &[0.6, 0.25, 0.05]);
        close(&one("site").nums("pos"), &[0.37, 0.6, 0.0]);
        assert_eq!(one("option").get("gravity"), "0 0 0");
        let g = geoms_by_name(&els);
        // The sphere: its centre with z, its radius shrunk by the robot's 2 mm.
        let sphere = g["obstacle0"];
        assert_eq!(sphere.get("type"), "sphere");
        close(&sphere.nums("pos"), &[0.535, 0.36, 0.03]);
        close(&sphere.nums("size"), &[0.033]);
        // The Π's boxes: half sizes h + rounding − r, unturned.
        let want = [
            ([0.38, 0.55, 0.0], [0.063, 0.008, 0.063]),
            ([0.38, 0.66, 0.0], [0.063, 0.008, 0.063]),
            ([0.44, 0.605, 0.0], [0.008, 0.063, 0.063]),
        ];
        for (j, (pos, size)) in want.iter().enumerate() {
            let b = g[format!("obstacle1_member{j}").as_str()];
            assert_eq!(b.get("type"), "box");
            close(&b.nums("pos"), pos);
            close(&b.nums("size"), size);
            close(&b.nums("quat"), &[1.0, 0.0, 0.0, 0.0]);
            assert_eq!((b.get("contype"), b.get("conaffinity")), ("0", "1"));
        }
        assert_eq!(g["robot"].get("type"), "sphere");
        assert!(comments[0].contains("three slide joints") && comments[0].contains("ball"));
        assert!(comments[0].contains("(sqrt 3 - 1)"), "{}", comments[0]);
    }

    /// The rotation matrix of a unit quaternion (w, x, y, z), row-major.
    fn quat_matrix(q: [f64; 4]) -> [[f64; 3]; 3] {
        let [w, x, y, z] = q;
        [
            [
                1.0 - 2.0 * (y * y + z * z),
                2.0 * (x * y - w * z),
                2.0 * (x * z + w * y),
            ],
            [
                2.0 * (x * y + w * z),
                1.0 - 2.0 * (x * x + z * z),
                2.0 * (y * z - w * x),
            ],
            [
                2.0 * (x * z - w * y),
                2.0 * (y * z + w * x),
                1.0 - 2.0 * (x * x + y * y),
            ],
        ]
    }

    #[test]
    fn rpy_quat_is_the_rotation_forcenav_turns_a_box_by() {
        use forcenav_control::geometry::Shape3;
        use forcenav_control::math::vec3;
        for rpy in [
            [0.0, 0.0, 0.0],
            [0.3, 0.0, 0.0],
            [0.0, -0.7, 0.0],
            [0.0, 0.0, 2.5],
            [0.3, -0.5, 1.1],
            [-2.0, 1.2, 3.0],
            [1.0, 2.0, -3.0],
            [std::f64::consts::PI, 0.0, 0.0],
        ] {
            let q = rpy_quat(rpy);
            let norm: f64 = q.iter().map(|c| c * c).sum();
            assert!((norm - 1.0).abs() < 1e-15, "{rpy:?}");
            assert!(q[0] >= 0.0, "{rpy:?}: {q:?}");
            let want = Shape3::rpy_rotation(vec3(rpy[0], rpy[1], rpy[2]));
            let got = quat_matrix(q);
            for (i, row) in got.iter().enumerate() {
                for (j, &c) in row.iter().enumerate() {
                    assert!((c - want[(i, j)]).abs() < 1e-14, "{rpy:?} ({i}, {j})");
                }
            }
        }
        // MuJoCo's order is w first: a half turn about x is (0, 1, 0, 0).
        close(
            &rpy_quat([std::f64::consts::PI, 0.0, 0.0]),
            &[0.0, 1.0, 0.0, 0.0],
        );
    }

    /// A 3-D world of every kind: a turned, rounded box, a slanted capsule, a capsule of zero
    /// length, a group of a sphere and a sharp box.
    const EVERY_KIND_3D: &str = r#"
name = "every-kind-3d"
description = "one obstacle of each 3-D kind"
start = [-0.5, -0.5, 0.2]
goal = [0.5, 0.5, -0.1]
[robot]
mass = 2.0
[world]
stiffness = 2e4
[[world.obstacles]]
kind = "box"
center = [0.2, 0.0, 0.1]
half_extents = [0.1, 0.04, 0.02]
rounding = 0.01
rpy = [0.3, -0.5, 1.1]
[[world.obstacles]]
kind = "capsule"
a = [-0.3, 0.0, -0.1]
b = [-0.1, 0.1, 0.2]
radius = 0.02
[[world.obstacles]]
kind = "capsule"
a = [0.3, -0.3, 0.05]
b = [0.3, -0.3, 0.05]
radius = 0.03
[[world.obstacles]]
kind = "group"
blend = 0.02
members = [
  { kind = "sphere", center = [-0.5, 0.3, 0.0], radius = 0.04 },
  { kind = "box", center = [-0.5, 0.4, 0.0], half_extents = [0.02, 0.06, 0.03] },
]
[field]
kind = "quadratic"
"#;

    #[test]
    fn every_3d_kind_one_geom_each_with_its_size_and_orientation() {
        let model = model_of(EVERY_KIND_3D);
        let out = to_mjcf(&model, &MjcfOptions::default()).unwrap();
        assert_eq!((out.obstacles, out.geoms, out.dim), (4, 5, 3));
        let (els, _) = parse(&out.xml);
        let g = geoms_by_name(&els);
        let b = g["obstacle0"];
        assert_eq!(b.get("type"), "box");
        close(&b.nums("pos"), &[0.2, 0.0, 0.1]);
        close(&b.nums("size"), &[0.108, 0.048, 0.028]);
        close(&b.nums("quat"), &rpy_quat([0.3, -0.5, 1.1]));
        let c = g["obstacle1"];
        assert_eq!(c.get("type"), "capsule");
        close(&c.nums("fromto"), &[-0.3, 0.0, -0.1, -0.1, 0.1, 0.2]);
        close(&c.nums("size"), &[0.018]);
        // A capsule of zero length in space is a ball.
        let c = g["obstacle2"];
        assert_eq!(c.get("type"), "sphere");
        close(&c.nums("pos"), &[0.3, -0.3, 0.05]);
        close(&c.nums("size"), &[0.028]);
        let s = g["obstacle3_member0"];
        assert_eq!(s.get("type"), "sphere");
        close(&s.nums("size"), &[0.038]);
        let b = g["obstacle3_member1"];
        close(&b.nums("size"), &[0.018, 0.058, 0.028]);
        close(&b.nums("quat"), &[1.0, 0.0, 0.0, 0.0]);
        close(
            &els[0..]
                .iter()
                .find(|e| e.tag == "key")
                .unwrap()
                .nums("qpos"),
            &[-0.5, -0.5, 0.2],
        );
        let default = els.iter().find(|e| e.tag == "geom").unwrap();
        close(&default.nums("solref"), &[-1e4, 0.0]);
        // A box no thicker than the robot sphere along one axis is refused, naming the key.
        let thick = MjcfOptions {
            robot_radius: 0.03,
            half_height: 0.05,
        };
        let e = to_mjcf(&model, &thick).unwrap_err();
        assert_eq!(e.field(), Some("world.obstacles[0].half_extents"), "{e}");
        // A group's member is named by its own key.
        let toml = EVERY_KIND_3D
            .replace(
                "half_extents = [0.1, 0.04, 0.02]",
                "half_extents = [0.1, 0.04, 0.04]",
            )
            .replace("radius = 0.02\n", "radius = 0.05\n")
            .replace("radius = 0.03\n", "radius = 0.05\n");
        let thicker = MjcfOptions {
            robot_radius: 0.035,
            half_height: 0.05,
        };
        let e = to_mjcf(&model_of(&toml), &thicker).unwrap_err();
        assert_eq!(
            e.field(),
            Some("world.obstacles[3].members[1].half_extents"),
            "{e}"
        );
    }

    #[test]
    fn numbers_are_short_and_exact_enough() {
        assert_eq!(num(0.035 - 0.002), "0.033");
        assert_eq!(num(1e-4), "0.0001");
        assert_eq!(num(1e4), "10000");
        assert_eq!(num(-0.0), "0");
        assert_eq!(num(0.1 + 0.2), "0.3");
        assert_eq!(num(1.0 / 3.0).parse::<f64>().unwrap(), 0.333333333333);
        assert_eq!(escape("a--b <c>"), "a- -b &lt;c&gt;");
    }
}
