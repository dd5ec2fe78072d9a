//! Planar revolute chains from URDF files, into [`ArmModel`]s (cargo feature `urdf`).
//!
//! What it is for: a robot integrator describes the arm in URDF (parsed with the `urdf-rs`
//! crate) instead of by its link parameters, and loads it without the simulator;
//! [`PAPER_3R_URDF`] (`robots/paper-3r.urdf`) is the paper's arm ([`crate::arm::paper_3r`]).
//! What is accepted is the serial chain that [`ArmModel`] models, and nothing else:
//!
//! - one root link (the base, fixed at the origin; its inertial is ignored), optionally
//!   followed by fixed joints with a zero origin (e.g. `world` → `base_link`);
//! - then n ≥ 1 revolute joints about +z (`axis xyz="0 0 1"`), each the only child joint of
//!   its parent link, with rpy = 0 and origin xyz = (length of the previous link, 0, 0) — the
//!   first one at (0, 0, 0);
//! - each revolute joint's child link has an `<inertial>` with mass > 0, origin
//!   (c, 0, 0) with c the centre of mass along the link, rpy = 0, and izz the inertia about
//!   the centre of mass (the other inertia entries are out-of-plane and ignored);
//! - the chain ends in one fixed joint whose origin x is the last link's length and whose
//!   child (the tip, where the force sensor is) is massless and has no child joints.
//!
//! Joint limits, `<dynamics>`, visuals and collisions are ignored. URDF carries no gravity:
//! the model has zero gravity ([`ArmModel::with_gravity`] sets it). Everything else is an
//! error that names the joint (or link) and says why; a joint about −z is an error rather
//! than a silent sign flip of its angle.
//!
//! What it is not: a general URDF model (no trees, prismatic joints, limits or meshes), and
//! it writes nothing. Reading a file ([`load_arm`]) is its only I/O.

use std::collections::HashMap;
use std::path::Path;

use crate::arm::{ArmError, ArmModel, LinkParams};
use crate::math::Vec2;
use urdf_rs::{JointType, Robot};

/// The paper's 3R arm (`robots/paper-3r.urdf`), built in.
pub const PAPER_3R_URDF: &str = include_str!("../../../robots/paper-3r.urdf");

/// Offsets and angles with magnitude at most this count as zero.
const ZERO: f64 = 1e-12;

/// What is wrong with one joint of the chain.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum JointProblem {
    /// Not a revolute or fixed joint.
    #[error("type `{kind}` is not supported: the chain takes revolute joints about z and ends in one fixed joint")]
    UnsupportedType {
        /// The joint's type, lower case.
        kind: String,
    },
    /// A revolute joint whose axis is not +z.
    #[error("axis ({} {} {}) is not +z (0 0 1){}", .xyz[0], .xyz[1], .xyz[2], axis_hint(.xyz))]
    Axis {
        /// The axis as written.
        xyz: [f64; 3],
    },
    /// A non-zero y or z offset in the joint's origin.
    #[error("origin xyz ({} {} {}) has a non-zero y or z offset: each joint must sit at (previous link length, 0, 0)", .xyz[0], .xyz[1], .xyz[2])]
    Offset {
        /// The origin.
        xyz: [f64; 3],
    },
    /// A non-zero origin rotation.
    #[error("origin rpy ({} {} {}) is not zero: the links of the chain are not rotated at q = 0", .rpy[0], .rpy[1], .rpy[2])]
    Rotation {
        /// The origin's rotation.
        rpy: [f64; 3],
    },
    /// The first revolute joint (or a fixed joint before it) is not at the base's origin.
    #[error("origin x = {x}, but the chain's base joint must be at the origin (0 0 0)")]
    BaseOffset {
        /// The origin x.
        x: f64,
    },
    /// The joint's origin x, the length of the link before it, is not positive.
    #[error("origin x = {value} is the length of link `{link}`, which must be positive")]
    Length {
        /// The link whose length this is.
        link: String,
        /// The origin x.
        value: f64,
    },
    /// The child link of a revolute joint has no `<inertial>` (or a zero mass).
    #[error("its child link `{link}` has no <inertial> or a non-positive mass")]
    MissingInertial {
        /// The child link.
        link: String,
    },
    /// The child link's centre of mass is off the link's x axis, or its inertial is rotated.
    #[error("the inertial origin of its child link `{link}` (xyz {} {} {}, rpy {} {} {}) must be (c 0 0) with rpy 0: the centre of mass lies on the link", .xyz[0], .xyz[1], .xyz[2], .rpy[0], .rpy[1], .rpy[2])]
    InertialOffset {
        /// The child link.
        link: String,
        /// Its inertial origin.
        xyz: [f64; 3],
        /// Its inertial rotation.
        rpy: [f64; 3],
    },
    /// The joint's parent link has another child joint: the tree branches.
    #[error("its parent link `{parent}` also has child joint `{other}`: the tree branches, only a serial chain is supported")]
    Branching {
        /// The parent link.
        parent: String,
        /// The other child joint.
        other: String,
    },
    /// The chain ends in a revolute joint: the last link's length is unknown.
    #[error("the chain ends at this revolute joint: it must end in a fixed joint to the tip link, whose origin x is the last link's length")]
    NoTip,
    /// The tip link has a mass (a payload, which the model does not have).
    #[error("its child `{link}` is the tip link but has mass {mass}: a payload at the tip is not modelled")]
    TipMass {
        /// The tip link.
        link: String,
        /// Its mass.
        mass: f64,
    },
    /// A joint after the fixed tip joint.
    #[error("it follows the fixed tip joint `{tip}`: the chain must end there")]
    AfterTip {
        /// The fixed tip joint.
        tip: String,
    },
    /// The joint names a link that is not defined.
    #[error("its {role} link `{link}` is not defined")]
    UnknownLink {
        /// `"parent"` or `"child"`.
        role: &'static str,
        /// The missing link.
        link: String,
    },
    /// The joint's child link is already the child of another joint: not a tree.
    #[error("its child link `{link}` is also the child of joint `{other}`: not a tree")]
    TwoParents {
        /// The child link.
        link: String,
        /// The other joint.
        other: String,
    },
    /// The joint is not reachable from the root link.
    #[error("it is not connected to the chain that starts at the root link `{root}`")]
    NotConnected {
        /// The root link.
        root: String,
    },
    /// A mimic joint (its angle is not a degree of freedom).
    #[error("it mimics joint `{joint}`: mimic joints are not supported")]
    Mimic {
        /// The joint it mimics.
        joint: String,
    },
}

fn axis_hint(a: &[f64; 3]) -> &'static str {
    if a[0].abs() <= ZERO && a[1].abs() <= ZERO && a[2] < 0.0 {
        ": a joint about -z turns its angle's sign; write axis 0 0 1 and negate the angle instead"
    } else if a[0] == 1.0 && a[1] == 0.0 && a[2] == 0.0 {
        " (1 0 0 is also URDF's default when <axis> is missing)"
    } else {
        ""
    }
}

/// Errors from loading an arm from URDF. Each message starts with the file name.
#[derive(Debug, thiserror::Error)]
pub enum UrdfError {
    /// The file cannot be read.
    #[error("{file}: cannot read: {source}")]
    Read {
        /// The file.
        file: String,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// Not well-formed XML, or not a URDF robot (from `urdf-rs`).
    #[error("{file}: not a valid URDF: {message}")]
    Parse {
        /// The file (or the name given to [`parse_arm`]).
        file: String,
        /// The parser's message.
        message: String,
    },
    /// A joint that does not fit the chain.
    #[error("{file}: joint `{joint}`: {problem}")]
    Joint {
        /// The file.
        file: String,
        /// The joint's name.
        joint: String,
        /// What is wrong with it.
        problem: JointProblem,
    },
    /// A problem of the whole tree that no single joint is to blame for.
    #[error("{file}: {message}")]
    Tree {
        /// The file.
        file: String,
        /// What is wrong.
        message: String,
    },
    /// The chain was read but its parameters are not a valid arm (e.g. more than 20 links).
    #[error("{file}: {source}")]
    Model {
        /// The file.
        file: String,
        /// Why [`ArmModel::new`] refused it.
        #[source]
        source: ArmError,
    },
}

impl UrdfError {
    /// The joint the error is about, if it is about one.
    pub fn joint(&self) -> Option<&str> {
        match self {
            UrdfError::Joint { joint, .. } => Some(joint),
            _ => None,
        }
    }
}

/// Reads a URDF file and builds the arm (zero gravity). See the module documentation for
/// what is accepted.
pub fn load_arm(path: &Path) -> Result<ArmModel, UrdfError> {
    let file = path.display().to_string();
    let xml = std::fs::read_to_string(path).map_err(|source| UrdfError::Read {
        file: file.clone(),
        source,
    })?;
    parse_arm(&xml, &file)
}

fn is_zero(v: &[f64; 3]) -> bool {
    v.iter().all(|x| x.abs() <= ZERO)
}

/// Builds the arm (zero gravity) from URDF text; `name_for_errors` (usually the file name)
/// starts every error message.
///
/// Stages: the links and joints indexed (names unique, every joint's links defined, a tree
/// with one root), the chain walked from the root joint by joint (origins, axes, inertials,
/// the fixed tip), then every joint checked to lie on that chain.
pub fn parse_arm(xml: &str, name_for_errors: &str) -> Result<ArmModel, UrdfError> {
    let errors = Errors {
        file: name_for_errors.to_string(),
    };
    let robot: Robot = urdf_rs::read_from_string(xml).map_err(|e| UrdfError::Parse {
        file: errors.file.clone(),
        message: e.to_string(),
    })?;
    let tree = Tree::index(&robot, &errors)?;
    let (params, visited) = walk_chain(&tree, &errors)?;
    if visited < robot.joints.len() {
        check_connected(&robot, &tree, &errors)?;
    }
    ArmModel::new(params, Vec2::zeros()).map_err(|source| UrdfError::Model {
        file: errors.file,
        source,
    })
}

/// The file name every error starts with, and the errors' constructors.
struct Errors {
    file: String,
}

impl Errors {
    /// A problem of the whole tree.
    fn tree(&self, message: String) -> UrdfError {
        UrdfError::Tree {
            file: self.file.clone(),
            message,
        }
    }

    /// A problem of joint `joint`.
    fn joint(&self, joint: &str, problem: JointProblem) -> UrdfError {
        UrdfError::Joint {
            file: self.file.clone(),
            joint: joint.to_string(),
            problem,
        }
    }
}

/// The robot's links by name, each link's child joints, and the root link.
struct Tree<'a> {
    links: HashMap<&'a str, &'a urdf_rs::Link>,
    children: HashMap<&'a str, Vec<&'a urdf_rs::Joint>>,
    root: &'a str,
}

impl<'a> Tree<'a> {
    /// Indexes the links and the joints, checking names and the tree property: unique names,
    /// every joint's links defined, no link the child of two joints, one root link.
    fn index(robot: &'a Robot, errors: &Errors) -> Result<Self, UrdfError> {
        let mut links = HashMap::new();
        for l in &robot.links {
            if links.insert(l.name.as_str(), l).is_some() {
                return Err(errors.tree(format!("link `{}` is defined twice", l.name)));
            }
        }
        let mut joint_names = HashMap::new();
        let mut parent_joint: HashMap<&str, &str> = HashMap::new();
        let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
        for j in &robot.joints {
            if joint_names.insert(j.name.as_str(), ()).is_some() {
                return Err(errors.tree(format!("joint `{}` is defined twice", j.name)));
            }
            for (role, link) in [("parent", &j.parent.link), ("child", &j.child.link)] {
                if !links.contains_key(link.as_str()) {
                    let problem = JointProblem::UnknownLink {
                        role,
                        link: link.clone(),
                    };
                    return Err(errors.joint(&j.name, problem));
                }
            }
            if let Some(other) = parent_joint.insert(j.child.link.as_str(), j.name.as_str()) {
                let problem = JointProblem::TwoParents {
                    link: j.child.link.clone(),
                    other: other.to_string(),
                };
                return Err(errors.joint(&j.name, problem));
            }
            children.entry(j.parent.link.as_str()).or_default().push(j);
        }
        let root = find_root(robot, &parent_joint, errors)?;
        Ok(Tree {
            links,
            children,
            root,
        })
    }

    /// The first child joint of `link`, if any.
    fn first_child(&self, link: &str) -> Option<&'a urdf_rs::Joint> {
        self.children.get(link).and_then(|k| k.first()).copied()
    }
}

/// The one link that is no joint's child (`parent_joint`: each child link's joint).
fn find_root<'a>(
    robot: &'a Robot,
    parent_joint: &HashMap<&str, &str>,
    errors: &Errors,
) -> Result<&'a str, UrdfError> {
    let roots: Vec<&str> = robot
        .links
        .iter()
        .map(|l| l.name.as_str())
        .filter(|l| !parent_joint.contains_key(l))
        .collect();
    match roots.as_slice() {
        [root] => Ok(*root),
        [] if robot.links.is_empty() => Err(errors.tree("the robot has no links".into())),
        [] => Err(errors.tree("every link is the child of a joint: the joints form a loop".into())),
        many => Err(errors.tree(format!(
            "the robot has {} root links ({}): the links must form one chain",
            many.len(),
            many.iter()
                .map(|l| format!("`{l}`"))
                .collect::<Vec<_>>()
                .join(", ")
        ))),
    }
}

/// A link whose revolute joint has been read but whose length (the next joint's origin x)
/// is not known yet.
struct Pending<'a> {
    joint: &'a str,
    link: &'a str,
    mass: f64,
    com: f64,
    inertia: f64,
}

/// Walks the chain from the root: the links' parameters, and the joints visited.
fn walk_chain(tree: &Tree, errors: &Errors) -> Result<(Vec<LinkParams>, usize), UrdfError> {
    let mut params: Vec<LinkParams> = Vec::new();
    let mut pending: Option<Pending> = None;
    let mut visited = 0usize;
    let mut cur = tree.root;
    let empty = Vec::new();
    loop {
        let kids = tree.children.get(cur).unwrap_or(&empty);
        let Some(&j) = kids.first() else {
            // The end of the chain without a fixed tip joint.
            return Err(match pending {
                Some(p) => errors.joint(p.joint, JointProblem::NoTip),
                None => errors.tree(format!(
                    "no revolute joint: the root link `{}` starts no chain",
                    tree.root
                )),
            });
        };
        if let Some(other) = kids.get(1) {
            let problem = JointProblem::Branching {
                parent: cur.to_string(),
                other: j.name.clone(),
            };
            return Err(errors.joint(&other.name, problem));
        }
        visited += 1;
        let x = joint_origin(j, errors)?;
        let child = tree.links[j.child.link.as_str()];
        match j.joint_type {
            JointType::Revolute => {
                check_axis(j, errors)?;
                close_link(j, x, pending.take(), &mut params, errors)?;
                pending = Some(link_inertial(j, child, errors)?);
            }
            JointType::Fixed if pending.is_none() && params.is_empty() => {
                // A fixed joint before the first revolute joint re-roots the base.
                close_link(j, x, None, &mut params, errors)?;
            }
            JointType::Fixed => {
                close_link(j, x, pending.take(), &mut params, errors)?;
                check_tip(tree, j, child, errors)?;
                break;
            }
            ref other => {
                let kind = format!("{other:?}").to_lowercase();
                return Err(errors.joint(&j.name, JointProblem::UnsupportedType { kind }));
            }
        }
        cur = &j.child.link;
    }
    Ok((params, visited))
}

/// A joint's origin: no mimic, no rotation, no y or z offset. Returns its x.
fn joint_origin(j: &urdf_rs::Joint, errors: &Errors) -> Result<f64, UrdfError> {
    if let Some(m) = &j.mimic {
        let problem = JointProblem::Mimic {
            joint: m.joint.clone(),
        };
        return Err(errors.joint(&j.name, problem));
    }
    let xyz = *j.origin.xyz;
    if !is_zero(&j.origin.rpy) {
        let problem = JointProblem::Rotation { rpy: *j.origin.rpy };
        return Err(errors.joint(&j.name, problem));
    }
    if xyz[1].abs() > ZERO || xyz[2].abs() > ZERO {
        return Err(errors.joint(&j.name, JointProblem::Offset { xyz }));
    }
    Ok(xyz[0])
}

/// A revolute joint's axis: +z.
fn check_axis(j: &urdf_rs::Joint, errors: &Errors) -> Result<(), UrdfError> {
    let a = *j.axis.xyz;
    if !(a[0].abs() <= ZERO && a[1].abs() <= ZERO && a[2] > 0.0) {
        return Err(errors.joint(&j.name, JointProblem::Axis { xyz: a }));
    }
    Ok(())
}

/// Joint `j`'s origin x closes the pending link (its length), or must be zero before the
/// first revolute joint.
fn close_link(
    j: &urdf_rs::Joint,
    x: f64,
    pending: Option<Pending>,
    params: &mut Vec<LinkParams>,
    errors: &Errors,
) -> Result<(), UrdfError> {
    match pending {
        None if x.abs() > ZERO => Err(errors.joint(&j.name, JointProblem::BaseOffset { x })),
        None => Ok(()),
        Some(p) if x.is_nan() || x <= 0.0 => Err(errors.joint(
            &j.name,
            JointProblem::Length {
                link: p.link.to_string(),
                value: x,
            },
        )),
        Some(p) => {
            params.push(LinkParams {
                length: x,
                mass: p.mass,
                com: p.com,
                inertia: p.inertia,
            });
            Ok(())
        }
    }
}

/// The inertial of revolute joint `j`'s child link: a positive mass, the centre of mass on
/// the link's x axis, no rotation. The link, its length still to come.
fn link_inertial<'a>(
    j: &'a urdf_rs::Joint,
    child: &'a urdf_rs::Link,
    errors: &Errors,
) -> Result<Pending<'a>, UrdfError> {
    let inertial = &child.inertial;
    let mass = inertial.mass.value;
    if mass.is_nan() || mass <= 0.0 {
        let problem = JointProblem::MissingInertial {
            link: child.name.clone(),
        };
        return Err(errors.joint(&j.name, problem));
    }
    let (cxyz, crpy) = (*inertial.origin.xyz, *inertial.origin.rpy);
    if cxyz[1].abs() > ZERO || cxyz[2].abs() > ZERO || !is_zero(&crpy) {
        let problem = JointProblem::InertialOffset {
            link: child.name.clone(),
            xyz: cxyz,
            rpy: crpy,
        };
        return Err(errors.joint(&j.name, problem));
    }
    Ok(Pending {
        joint: &j.name,
        link: &child.name,
        mass,
        com: cxyz[0],
        inertia: inertial.inertia.izz,
    })
}

/// The fixed tip joint `j`'s child: massless, and the end of the chain.
fn check_tip(
    tree: &Tree,
    j: &urdf_rs::Joint,
    child: &urdf_rs::Link,
    errors: &Errors,
) -> Result<(), UrdfError> {
    let mass = child.inertial.mass.value;
    if mass != 0.0 {
        let problem = JointProblem::TipMass {
            link: child.name.clone(),
            mass,
        };
        return Err(errors.joint(&j.name, problem));
    }
    if let Some(after) = tree.first_child(child.name.as_str()) {
        let problem = JointProblem::AfterTip {
            tip: j.name.clone(),
        };
        return Err(errors.joint(&after.name, problem));
    }
    Ok(())
}

/// Some joint was not visited on the walk: every joint is someone's child link's parent, so
/// an unvisited one hangs off a loop. The first joint off the chain from the root.
fn check_connected(robot: &Robot, tree: &Tree, errors: &Errors) -> Result<(), UrdfError> {
    let mut on_chain = HashMap::new();
    let mut cur = tree.root;
    while let Some(j) = tree.first_child(cur) {
        on_chain.insert(j.name.as_str(), ());
        cur = &j.child.link;
        if on_chain.len() > robot.joints.len() {
            break;
        }
    }
    if let Some(j) = robot
        .joints
        .iter()
        .find(|j| !on_chain.contains_key(j.name.as_str()))
    {
        let problem = JointProblem::NotConnected {
            root: tree.root.to_string(),
        };
        return Err(errors.joint(&j.name, problem));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::paper_3r;

    fn paper_path() -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/paper-3r.urdf")
    }

    fn assert_same(a: &ArmModel, b: &ArmModel) {
        assert_eq!(a.n_links(), b.n_links());
        assert_eq!(a.gravity(), b.gravity());
        for (x, y) in a.links().iter().zip(b.links()) {
            assert!((x.length - y.length).abs() < 1e-12, "{x:?} vs {y:?}");
            assert!((x.mass - y.mass).abs() < 1e-12, "{x:?} vs {y:?}");
            assert!((x.com - y.com).abs() < 1e-12, "{x:?} vs {y:?}");
            assert!((x.inertia - y.inertia).abs() < 1e-12, "{x:?} vs {y:?}");
        }
    }

    #[test]
    fn the_shipped_paper_arm_is_paper_3r() {
        let loaded = load_arm(&paper_path()).unwrap();
        assert_same(&loaded, &paper_3r());
        let builtin = parse_arm(PAPER_3R_URDF, "paper-3r.urdf").unwrap();
        assert_same(&builtin, &paper_3r());
    }

    /// A test chain: links and joints as data, turned into URDF text.
    #[derive(Clone)]
    struct L {
        name: &'static str,
        /// mass, inertial xyz, inertial rpy, izz.
        inertial: Option<(f64, [f64; 3], [f64; 3], f64)>,
    }
    #[derive(Clone)]
    struct J {
        name: &'static str,
        ty: &'static str,
        parent: &'static str,
        child: &'static str,
        xyz: [f64; 3],
        rpy: [f64; 3],
        axis: Option<[f64; 3]>,
        extra: &'static str,
    }

    fn v3(v: [f64; 3]) -> String {
        format!("{} {} {}", v[0], v[1], v[2])
    }

    fn xml(links: &[L], joints: &[J]) -> String {
        let mut s = String::from("<?xml version=\"1.0\"?>\n<robot name=\"t\">\n");
        for l in links {
            match l.inertial {
                None => s += &format!("<link name=\"{}\"/>\n", l.name),
                Some((m, xyz, rpy, izz)) => {
                    s += &format!(
                        "<link name=\"{}\"><inertial><origin xyz=\"{}\" rpy=\"{}\"/><mass value=\"{m}\"/>\
                         <inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"{izz}\"/></inertial></link>\n",
                        l.name,
                        v3(xyz),
                        v3(rpy)
                    )
                }
            }
        }
        for j in joints {
            s += &format!(
                "<joint name=\"{}\" type=\"{}\"><origin xyz=\"{}\" rpy=\"{}\"/><parent link=\"{}\"/><child link=\"{}\"/>",
                j.name,
                j.ty,
                v3(j.xyz),
                v3(j.rpy),
                j.parent,
                j.child
            );
            if let Some(a) = j.axis {
                s += &format!("<axis xyz=\"{}\"/>", v3(a));
            }
            s += j.extra;
            s += "</joint>\n";
        }
        s + "</robot>\n"
    }

    /// The paper's arm as test data.
    fn chain() -> (Vec<L>, Vec<J>) {
        let rod = |l: f64| Some((1.0, [l / 2.0, 0.0, 0.0], [0.0; 3], l * l / 12.0));
        let links = vec![
            L {
                name: "base",
                inertial: None,
            },
            L {
                name: "l1",
                inertial: rod(0.4),
            },
            L {
                name: "l2",
                inertial: rod(0.3),
            },
            L {
                name: "l3",
                inertial: rod(0.1),
            },
            L {
                name: "tip",
                inertial: None,
            },
        ];
        let j = |name, ty, parent, child, x: f64| J {
            name,
            ty,
            parent,
            child,
            xyz: [x, 0.0, 0.0],
            rpy: [0.0; 3],
            axis: (ty == "revolute").then_some([0.0, 0.0, 1.0]),
            extra: "",
        };
        let joints = vec![
            j("j1", "revolute", "base", "l1", 0.0),
            j("j2", "revolute", "l1", "l2", 0.4),
            j("j3", "revolute", "l2", "l3", 0.3),
            j("jtip", "fixed", "l3", "tip", 0.1),
        ];
        (links, joints)
    }

    fn parse(links: &[L], joints: &[J]) -> Result<ArmModel, UrdfError> {
        parse_arm(&xml(links, joints), "test.urdf")
    }

    /// Parses, expects a joint error about `joint` matching `want`, and checks the message.
    fn expect_joint(
        links: &[L],
        joints: &[J],
        joint: &str,
        want: fn(&JointProblem) -> bool,
    ) -> String {
        let err = parse(links, joints).unwrap_err();
        let msg = err.to_string();
        match &err {
            UrdfError::Joint {
                joint: j, problem, ..
            } => {
                assert_eq!(j, joint, "{msg}");
                assert!(want(problem), "unexpected problem: {msg}");
            }
            other => panic!("expected a joint error, got {other:?}"),
        }
        assert!(msg.starts_with("test.urdf: "), "{msg}");
        assert!(msg.contains(&format!("joint `{joint}`")), "{msg}");
        assert_eq!(err.joint(), Some(joint));
        msg
    }

    #[test]
    fn the_test_chain_loads() {
        let (l, j) = chain();
        assert_same(&parse(&l, &j).unwrap(), &paper_3r());
    }

    #[test]
    fn a_leading_fixed_joint_at_the_origin_is_accepted() {
        let (mut l, mut j) = chain();
        l.push(L {
            name: "world",
            inertial: None,
        });
        j.push(J {
            name: "world_to_base",
            ty: "fixed",
            parent: "world",
            child: "base",
            xyz: [0.0; 3],
            rpy: [0.0; 3],
            axis: None,
            extra: "",
        });
        assert_same(&parse(&l, &j).unwrap(), &paper_3r());
        j.last_mut().unwrap().xyz = [0.1, 0.0, 0.0];
        expect_joint(&l, &j, "world_to_base", |p| {
            matches!(p, JointProblem::BaseOffset { .. })
        });
    }

    #[test]
    fn unsupported_joint_types() {
        for ty in ["prismatic", "continuous", "floating", "planar"] {
            let (l, mut j) = chain();
            j[1].ty = ty;
            let msg = expect_joint(&l, &j, "j2", |p| {
                matches!(p, JointProblem::UnsupportedType { .. })
            });
            assert!(msg.contains(ty), "{msg}");
        }
    }

    #[test]
    fn axis_not_z() {
        let (l, mut j) = chain();
        j[2].axis = Some([0.0, 0.0, -1.0]);
        let msg = expect_joint(&l, &j, "j3", |p| matches!(p, JointProblem::Axis { .. }));
        assert!(msg.contains("-z"), "{msg}");
        j[2].axis = Some([0.0, 1.0, 0.0]);
        expect_joint(&l, &j, "j3", |p| matches!(p, JointProblem::Axis { .. }));
        j[2].axis = None;
        let msg = expect_joint(&l, &j, "j3", |p| matches!(p, JointProblem::Axis { .. }));
        assert!(msg.contains("default"), "{msg}");
    }

    #[test]
    fn offsets_and_rotations() {
        let (l, mut j) = chain();
        j[1].xyz = [0.4, 0.01, 0.0];
        expect_joint(&l, &j, "j2", |p| matches!(p, JointProblem::Offset { .. }));
        let (l, mut j) = chain();
        j[3].xyz = [0.1, 0.0, 0.02];
        expect_joint(&l, &j, "jtip", |p| matches!(p, JointProblem::Offset { .. }));
        let (l, mut j) = chain();
        j[1].rpy = [0.0, 0.0, 0.5];
        expect_joint(&l, &j, "j2", |p| matches!(p, JointProblem::Rotation { .. }));
        let (l, mut j) = chain();
        j[0].xyz = [0.05, 0.0, 0.0];
        expect_joint(&l, &j, "j1", |p| {
            matches!(p, JointProblem::BaseOffset { .. })
        });
    }

    #[test]
    fn non_positive_length() {
        let (l, mut j) = chain();
        j[2].xyz = [0.0, 0.0, 0.0];
        let msg = expect_joint(&l, &j, "j3", |p| matches!(p, JointProblem::Length { .. }));
        assert!(msg.contains("`l2`"), "{msg}");
        let (l, mut j) = chain();
        j[3].xyz = [-0.1, 0.0, 0.0];
        expect_joint(&l, &j, "jtip", |p| matches!(p, JointProblem::Length { .. }));
    }

    #[test]
    fn missing_inertial() {
        let (mut l, j) = chain();
        l[2].inertial = None;
        let msg = expect_joint(&l, &j, "j2", |p| {
            matches!(p, JointProblem::MissingInertial { .. })
        });
        assert!(msg.contains("`l2`"), "{msg}");
    }

    #[test]
    fn inertial_off_the_link() {
        let (mut l, j) = chain();
        l[3].inertial = Some((1.0, [0.05, 0.01, 0.0], [0.0; 3], 1e-3));
        expect_joint(&l, &j, "j3", |p| {
            matches!(p, JointProblem::InertialOffset { .. })
        });
        l[3].inertial = Some((1.0, [0.05, 0.0, 0.0], [0.1, 0.0, 0.0], 1e-3));
        expect_joint(&l, &j, "j3", |p| {
            matches!(p, JointProblem::InertialOffset { .. })
        });
    }

    #[test]
    fn branching_tree() {
        let (mut l, mut j) = chain();
        l.push(L {
            name: "side",
            inertial: None,
        });
        j.push(J {
            name: "side_joint",
            ty: "fixed",
            parent: "l1",
            child: "side",
            xyz: [0.1, 0.0, 0.0],
            rpy: [0.0; 3],
            axis: None,
            extra: "",
        });
        let msg = expect_joint(&l, &j, "side_joint", |p| {
            matches!(p, JointProblem::Branching { .. })
        });
        assert!(msg.contains("`j2`") && msg.contains("`l1`"), "{msg}");
    }

    #[test]
    fn chain_without_fixed_tip() {
        let (mut l, mut j) = chain();
        j.pop();
        l.pop();
        let msg = expect_joint(&l, &j, "j3", |p| *p == JointProblem::NoTip);
        assert!(msg.contains("fixed joint"), "{msg}");
    }

    #[test]
    fn tip_with_mass() {
        let (mut l, j) = chain();
        l[4].inertial = Some((0.2, [0.0; 3], [0.0; 3], 0.0));
        expect_joint(&l, &j, "jtip", |p| {
            matches!(p, JointProblem::TipMass { .. })
        });
    }

    #[test]
    fn joint_after_the_tip() {
        let (mut l, mut j) = chain();
        l.push(L {
            name: "extra",
            inertial: Some((1.0, [0.05, 0.0, 0.0], [0.0; 3], 1e-3)),
        });
        j.push(J {
            name: "j5",
            ty: "revolute",
            parent: "tip",
            child: "extra",
            xyz: [0.0; 3],
            rpy: [0.0; 3],
            axis: Some([0.0, 0.0, 1.0]),
            extra: "",
        });
        let msg = expect_joint(&l, &j, "j5", |p| matches!(p, JointProblem::AfterTip { .. }));
        assert!(msg.contains("`jtip`"), "{msg}");
    }

    #[test]
    fn unknown_link_and_two_parents() {
        let (l, mut j) = chain();
        j[1].child = "nowhere";
        let msg = expect_joint(&l, &j, "j2", |p| {
            matches!(p, JointProblem::UnknownLink { .. })
        });
        assert!(msg.contains("`nowhere`"), "{msg}");
        let (l, mut j) = chain();
        j[2].child = "l2";
        expect_joint(&l, &j, "j3", |p| {
            matches!(p, JointProblem::TwoParents { .. })
        });
    }

    #[test]
    fn mimic_joint() {
        let (l, mut j) = chain();
        j[2].extra = "<mimic joint=\"j2\" multiplier=\"1\"/>";
        expect_joint(&l, &j, "j3", |p| matches!(p, JointProblem::Mimic { .. }));
    }

    #[test]
    fn disconnected_loop() {
        // Two extra links joined in a loop, hanging off nothing.
        let (mut l, mut j) = chain();
        for name in ["a", "b"] {
            l.push(L {
                name,
                inertial: None,
            });
        }
        let fixed = |name, parent, child| J {
            name,
            ty: "fixed",
            parent,
            child,
            xyz: [0.0; 3],
            rpy: [0.0; 3],
            axis: None,
            extra: "",
        };
        j.push(fixed("ab", "a", "b"));
        j.push(fixed("ba", "b", "a"));
        expect_joint(&l, &j, "ab", |p| {
            matches!(p, JointProblem::NotConnected { .. })
        });
    }

    #[test]
    fn tree_errors() {
        // Two roots.
        let (mut l, j) = chain();
        l.push(L {
            name: "stray",
            inertial: None,
        });
        let err = parse(&l, &j).unwrap_err();
        assert!(matches!(err, UrdfError::Tree { .. }), "{err:?}");
        assert!(err.to_string().contains("`stray`"), "{err}");
        // No revolute joint.
        let err = parse(&chain().0[..1], &[]).unwrap_err();
        assert!(err.to_string().contains("no revolute joint"), "{err}");
        // Not XML.
        let err = parse_arm("<robot", "bad.urdf").unwrap_err();
        assert!(matches!(err, UrdfError::Parse { .. }), "{err:?}");
        assert!(err.to_string().starts_with("bad.urdf: "), "{err}");
        // No such file.
        let err = load_arm(Path::new("/nonexistent/arm.urdf")).unwrap_err();
        assert!(matches!(err, UrdfError::Read { .. }), "{err:?}");
        assert!(err.to_string().contains("/nonexistent/arm.urdf"), "{err}");
    }

    #[test]
    fn too_many_links_is_a_model_error() {
        let names: Vec<&'static str> = (0..=22)
            .map(|i| &*Box::leak(format!("l{i}").into_boxed_str()))
            .collect();
        let jnames: Vec<&'static str> = (0..=21)
            .map(|i| &*Box::leak(format!("j{i}").into_boxed_str()))
            .collect();
        let mut links = vec![L {
            name: names[0],
            inertial: None,
        }];
        let mut joints = Vec::new();
        for i in 1..=21 {
            links.push(L {
                name: names[i],
                inertial: Some((1.0, [0.05, 0.0, 0.0], [0.0; 3], 1e-3)),
            });
            joints.push(J {
                name: jnames[i - 1],
                ty: "revolute",
                parent: names[i - 1],
                child: names[i],
                xyz: [if i == 1 { 0.0 } else { 0.1 }, 0.0, 0.0],
                rpy: [0.0; 3],
                axis: Some([0.0, 0.0, 1.0]),
                extra: "",
            });
        }
        links.push(L {
            name: names[22],
            inertial: None,
        });
        joints.push(J {
            name: jnames[21],
            ty: "fixed",
            parent: names[21],
            child: names[22],
            xyz: [0.1, 0.0, 0.0],
            rpy: [0.0; 3],
            axis: None,
            extra: "",
        });
        let err = parse(&links, &joints).unwrap_err();
        assert!(
            matches!(
                err,
                UrdfError::Model {
                    source: ArmError::LinkCount(21),
                    ..
                }
            ),
            "{err:?}"
        );
        // Twenty links are fine.
        let mut j20 = joints[..20].to_vec();
        j20.push(J {
            parent: names[20],
            child: names[22],
            ..joints[21].clone()
        });
        let mut l20 = links[..21].to_vec();
        l20.push(links[22].clone());
        assert_eq!(parse(&l20, &j20).unwrap().n_links(), 20);
    }
}
