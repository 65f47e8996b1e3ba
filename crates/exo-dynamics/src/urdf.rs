//! Building a [`Model`] from a URDF file (feature `urdf`, needs `std`).
//!
//! urdf-rs reads the file; because it is lenient where we must not be (it does not normalise
//! axes, drops non-numeric tokens, gives mass 0 to a link without `<inertial>` and zero limits
//! to a revolute joint without `<limit>`, and checks no tree structure), the raw XML is first
//! validated here, element by element. Fixed joints are merged into their parent body (their
//! inertia added, their link kept as a frame). With [`Base::Floating`], six virtual joints
//! (Px, Py, Pz, Rz, Ry, Rx) are put ahead of the root link.

use crate::joint::{Joint, JointKind};
use crate::model::{is_symmetric_psd, JointLimits, Model, ModelBuilder};
use crate::spatial::{Inertia, Se3};
use crate::DynError;
use nalgebra::{Matrix3, Rotation3, Vector3};
use std::collections::{HashMap, HashSet};
use std::path::Path;
use std::string::{String, ToString};
use std::vec::Vec;
use std::{format, vec};

/// How the URDF's root link is attached to the world.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Base {
    /// The root link is fixed to the universe.
    Fixed,
    /// The root link floats: six virtual joints x, y, z, yaw, pitch, roll come first in `q`.
    Floating,
}

/// What is wrong with a URDF, naming the file part at fault.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum UrdfError {
    /// The file could not be read.
    #[error("cannot read URDF file {path}: {source}")]
    Io {
        /// The path given.
        path: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// The text is not well-formed XML.
    #[error("URDF is not well-formed XML: {0}")]
    NotXml(String),
    /// The document is XML but not a URDF robot.
    #[error("URDF root element is <{0}>, expected <robot>")]
    NotRobot(String),
    /// An element lacks a required attribute or child.
    #[error("URDF {element} lacks {what}")]
    Missing {
        /// The element (`joint 'knee'`, `link 'shank'`...).
        element: String,
        /// What it lacks (`attribute name`, `<limit>`...).
        what: String,
    },
    /// An attribute does not hold the numbers it must.
    #[error("URDF {element}: attribute {attribute}=\"{value}\" must be {expected}")]
    BadNumber {
        /// The element.
        element: String,
        /// The attribute name.
        attribute: String,
        /// Its text.
        value: String,
        /// What was expected.
        expected: &'static str,
    },
    /// Two links or two joints share a name.
    #[error("URDF has two {kind}s named '{name}'")]
    Duplicate {
        /// `link` or `joint`.
        kind: &'static str,
        /// The name.
        name: String,
    },
    /// A joint names a link that does not exist.
    #[error("URDF joint '{joint}' names {role} link '{link}', which does not exist")]
    DanglingLink {
        /// The joint.
        joint: String,
        /// `parent` or `child`.
        role: &'static str,
        /// The missing link.
        link: String,
    },
    /// A link is the child of two joints.
    #[error("URDF link '{link}' is the child of two joints ('{first}' and '{second}')")]
    TwoParents {
        /// The link.
        link: String,
        /// One joint.
        first: String,
        /// The other joint.
        second: String,
    },
    /// The links do not form one tree with a single root.
    #[error("URDF must have exactly one root link, found {0:?}")]
    Roots(Vec<String>),
    /// Some links are in a kinematic loop (not reachable from the root).
    #[error("URDF link '{0}' is in a kinematic loop (not reachable from the root)")]
    Loop(String),
    /// A joint type the loader does not know or does not support.
    #[error("URDF joint '{joint}' has type '{kind}'; supported: revolute, continuous, prismatic, fixed")]
    JointType {
        /// The joint.
        joint: String,
        /// Its type.
        kind: String,
    },
    /// A joint axis of zero length.
    #[error("URDF joint '{0}' has a zero-length axis")]
    ZeroAxis(String),
    /// A joint whose limits are inconsistent.
    #[error("URDF joint '{0}' has lower limit above upper limit, or a negative effort or velocity limit")]
    BadLimits(String),
    /// A link with a negative mass.
    #[error("URDF link '{link}' has negative mass {mass}")]
    NegativeMass {
        /// The link.
        link: String,
        /// The mass.
        mass: f64,
    },
    /// A link whose rotational inertia is not positive definite (or violates the triangle
    /// inequality of principal moments).
    #[error("URDF link '{0}' has an inertia matrix that is not positive definite")]
    Inertia(String),
    /// urdf-rs rejected the document after our checks passed.
    #[error("URDF parse error: {0}")]
    Parse(String),
    /// Building the model failed.
    #[error("URDF model: {0}")]
    Model(DynError),
}

impl Model {
    /// Loads the URDF file at `path`.
    pub fn from_urdf_file(path: impl AsRef<Path>, base: Base) -> Result<Model, UrdfError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path)
            .map_err(|source| UrdfError::Io { path: path.display().to_string(), source })?;
        Self::from_urdf_str(&text, base)
    }

    /// Builds a model from URDF text.
    pub fn from_urdf_str(text: &str, base: Base) -> Result<Model, UrdfError> {
        validate_xml(text)?;
        let robot = urdf_rs::read_from_string(text).map_err(|e| UrdfError::Parse(e.to_string()))?;
        build(&robot, base)
    }
}

const VECTOR_ATTRS: [(&str, &str); 5] =
    [("origin", "xyz"), ("origin", "rpy"), ("axis", "xyz"), ("box", "size"), ("color", "rgba")];

/// Checks what urdf-rs would let through: names, joint types, `<limit>` presence, numeric
/// tokens, masses.
fn validate_xml(text: &str) -> Result<(), UrdfError> {
    let doc = roxmltree::Document::parse(text).map_err(|e| UrdfError::NotXml(e.to_string()))?;
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err(UrdfError::NotRobot(root.tag_name().name().to_string()));
    }
    for el in root.children().filter(|n| n.is_element()) {
        let tag = el.tag_name().name();
        if tag != "link" && tag != "joint" {
            continue;
        }
        let name = el
            .attribute("name")
            .ok_or_else(|| UrdfError::Missing { element: format!("<{tag}> element"), what: "attribute name".into() })?;
        let element = format!("{tag} '{name}'");
        check_numbers(el, &element)?;
        if tag == "joint" {
            let kind = el
                .attribute("type")
                .ok_or_else(|| UrdfError::Missing { element: element.clone(), what: "attribute type".into() })?;
            match kind {
                "revolute" | "prismatic" => {
                    let limit = child(el, "limit")
                        .ok_or_else(|| UrdfError::Missing { element: element.clone(), what: "<limit>".into() })?;
                    for attr in ["lower", "upper", "effort", "velocity"] {
                        if limit.attribute(attr).is_none() {
                            return Err(UrdfError::Missing {
                                element: element.clone(),
                                what: format!("<limit {attr}=...>"),
                            });
                        }
                    }
                }
                "continuous" | "fixed" => {}
                other => return Err(UrdfError::JointType { joint: name.to_string(), kind: other.to_string() }),
            }
            for (sub, role) in [("parent", "parent"), ("child", "child")] {
                let link = child(el, sub).and_then(|c| c.attribute("link"));
                if link.is_none() {
                    return Err(UrdfError::Missing { element: element.clone(), what: format!("<{role} link=...>") });
                }
            }
        }
    }
    Ok(())
}

fn child<'a, 'i>(el: roxmltree::Node<'a, 'i>, tag: &str) -> Option<roxmltree::Node<'a, 'i>> {
    el.children().find(|c| c.is_element() && c.tag_name().name() == tag)
}

/// Every numeric attribute below `el` must hold finite numbers, the right count of them.
fn check_numbers(el: roxmltree::Node<'_, '_>, element: &str) -> Result<(), UrdfError> {
    for d in el.descendants().filter(|n| n.is_element()) {
        let tag = d.tag_name().name();
        for a in d.attributes() {
            let count = match (tag, a.name()) {
                (t, n) if VECTOR_ATTRS.contains(&(t, n)) => {
                    if n == "rgba" {
                        4
                    } else {
                        3
                    }
                }
                ("mass", "value")
                | ("inertia", _)
                | ("limit", _)
                | ("dynamics", _)
                | ("cylinder", _)
                | ("sphere", _)
                | ("capsule", _)
                | ("safety_controller", _) => 1,
                _ => continue,
            };
            let tokens: Vec<&str> = a.value().split_whitespace().collect();
            let ok = tokens.len() == count && tokens.iter().all(|t| t.parse::<f64>().is_ok_and(f64::is_finite));
            if !ok {
                return Err(UrdfError::BadNumber {
                    element: format!("{element} <{tag}>"),
                    attribute: a.name().to_string(),
                    value: a.value().to_string(),
                    expected: if count == 1 { "one finite number" } else { "finite numbers, one per component" },
                });
            }
        }
    }
    Ok(())
}

fn pose(p: &urdf_rs::Pose) -> Se3 {
    let ([roll, pitch, yaw], [x, y, z]) = (p.rpy.0, p.xyz.0);
    Se3::new(Rotation3::from_euler_angles(roll, pitch, yaw).into_inner(), Vector3::new(x, y, z))
}

/// The link's inertia in its own frame, validated.
fn link_inertia(link: &urdf_rs::Link) -> Result<Inertia, UrdfError> {
    let inl = &link.inertial;
    let mass = inl.mass.value;
    if mass < 0.0 {
        return Err(UrdfError::NegativeMass { link: link.name.clone(), mass });
    }
    let i = &inl.inertia;
    let ic = Matrix3::new(i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz);
    if mass > 0.0 && !is_positive_definite_inertia(&ic) {
        return Err(UrdfError::Inertia(link.name.clone()));
    }
    let x = pose(&inl.origin);
    Ok(Inertia::new(mass, x.translation, x.rotation * ic * x.rotation.transpose()))
}

/// Positive definite, with principal moments satisfying the triangle inequality (with a
/// relative tolerance for the flat-body limit).
fn is_positive_definite_inertia(i: &Matrix3<f64>) -> bool {
    if !is_symmetric_psd(i) {
        return false;
    }
    let e = i.symmetric_eigenvalues();
    let tol = 1e-9 * e.max();
    e.min() > 0.0 && e.x + e.y + tol >= e.z && e.y + e.z + tol >= e.x && e.x + e.z + tol >= e.y
}

fn build(robot: &urdf_rs::Robot, base: Base) -> Result<Model, UrdfError> {
    let mut links: HashMap<&str, &urdf_rs::Link> = HashMap::new();
    for l in &robot.links {
        if links.insert(l.name.as_str(), l).is_some() {
            return Err(UrdfError::Duplicate { kind: "link", name: l.name.clone() });
        }
    }
    // By link name: the joint the link is the child of, and the joints it is the parent of
    // (in file order).
    let mut joint_names: HashSet<&str> = HashSet::new();
    let mut parent_joint: HashMap<&str, &urdf_rs::Joint> = HashMap::new();
    let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
    for j in &robot.joints {
        if !joint_names.insert(j.name.as_str()) {
            return Err(UrdfError::Duplicate { kind: "joint", name: j.name.clone() });
        }
        for (role, link) in [("parent", &j.parent.link), ("child", &j.child.link)] {
            if !links.contains_key(link.as_str()) {
                return Err(UrdfError::DanglingLink { joint: j.name.clone(), role, link: link.clone() });
            }
        }
        if let Some(first) = parent_joint.insert(j.child.link.as_str(), j) {
            return Err(UrdfError::TwoParents {
                link: j.child.link.clone(),
                first: first.name.clone(),
                second: j.name.clone(),
            });
        }
        children.entry(j.parent.link.as_str()).or_default().push(j);
    }
    let roots: Vec<&urdf_rs::Link> =
        robot.links.iter().filter(|l| !parent_joint.contains_key(l.name.as_str())).collect();
    let root = match (roots.as_slice(), robot.links.first()) {
        ([root], _) => *root,
        // Every link has a parent: following parents from any link must come back round.
        ([], Some(first)) => return Err(UrdfError::Loop(first.name.clone())),
        _ => return Err(UrdfError::Roots(roots.iter().map(|l| l.name.clone()).collect())),
    };

    let mut b = ModelBuilder::new();
    let root_body = match base {
        Base::Fixed => 0,
        Base::Floating => b.floating_base().map_err(UrdfError::Model)?,
    };
    // Depth first in file order, so that joints get their indices (and `q` its order) as the
    // tree is walked: each stack entry is a link, the body it hangs from, its pose in that
    // body, and the joint that leads to it.
    let mut placed: HashSet<&str> = HashSet::new();
    let mut stack: Vec<(&urdf_rs::Link, usize, Se3, Option<&urdf_rs::Joint>)> =
        vec![(root, root_body, Se3::IDENTITY, None)];
    while let Some((link, parent_body, x_parent, via)) = stack.pop() {
        let (body, x) = match via {
            Some(j) => add_urdf_joint(&mut b, j, parent_body, x_parent)?,
            None => (parent_body, x_parent),
        };
        placed.insert(link.name.as_str());
        let inertia = link_inertia(link)?;
        if inertia.mass > 0.0 {
            b.add_inertia(body, &inertia.transformed(&x)).map_err(UrdfError::Model)?;
        }
        b.add_link_frame(&link.name, body, x, inertia.mass).map_err(UrdfError::Model)?;
        for &j in children.get(link.name.as_str()).into_iter().flatten().rev() {
            // Checked above: every joint's child link exists.
            let child = links.get(j.child.link.as_str()).ok_or_else(|| UrdfError::DanglingLink {
                joint: j.name.clone(),
                role: "child",
                link: j.child.link.clone(),
            })?;
            stack.push((child, body, x.compose(&pose(&j.origin)), Some(j)));
        }
    }
    if let Some(l) = robot.links.iter().find(|l| !placed.contains(l.name.as_str())) {
        return Err(UrdfError::Loop(l.name.clone()));
    }
    Ok(b.build())
}

/// Adds URDF joint `j` whose origin is at `x` in body `parent`; returns the body the child
/// link lands on and the child link's pose in it (a fixed joint adds nothing).
fn add_urdf_joint(b: &mut ModelBuilder, j: &urdf_rs::Joint, parent: usize, x: Se3) -> Result<(usize, Se3), UrdfError> {
    let kind = match j.joint_type {
        urdf_rs::JointType::Fixed => return Ok((parent, x)),
        urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => JointKind::Revolute,
        urdf_rs::JointType::Prismatic => JointKind::Prismatic,
        ref other => {
            return Err(UrdfError::JointType { joint: j.name.clone(), kind: format!("{other:?}").to_lowercase() })
        }
    };
    let [ax, ay, az] = j.axis.xyz.0;
    let axis = Vector3::new(ax, ay, az);
    let joint = Joint::new(kind, axis).ok_or_else(|| UrdfError::ZeroAxis(j.name.clone()))?;
    let lim = &j.limit;
    let limits = if matches!(j.joint_type, urdf_rs::JointType::Continuous) {
        JointLimits {
            effort: if lim.effort > 0.0 { lim.effort } else { f64::INFINITY },
            velocity: if lim.velocity > 0.0 { lim.velocity } else { f64::INFINITY },
            ..JointLimits::default()
        }
    } else {
        // Written so that a NaN also fails.
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !(lim.lower <= lim.upper) || lim.effort < 0.0 || lim.velocity < 0.0 {
            return Err(UrdfError::BadLimits(j.name.clone()));
        }
        JointLimits { lower: lim.lower, upper: lim.upper, effort: lim.effort, velocity: lim.velocity }
    };
    let id = b.add_joint(parent, &j.name, joint, x, limits).map_err(UrdfError::Model)?;
    Ok((id, Se3::IDENTITY))
}
