//! The parts of a URDF file that dynamics need: links with their
//! `<inertial>`, joints with their frames, axes, limits, `<dynamics>` and
//! `<mimic>`. Visual and collision geometry, transmissions and Gazebo tags
//! are skipped.

use std::collections::HashMap;

use ndo_core::Transform;
use ndo_core::nalgebra::{Matrix3, Vector3};
use roxmltree::{Document, Node};

use crate::error::{Element, UrdfError};

/// A link's `<inertial>`: mass, the inertial frame's pose in the link frame
/// (its origin the centre of mass) and the inertia about the centre of mass
/// in that frame's axes.
#[derive(Debug, Clone, PartialEq)]
pub struct Inertial {
    /// kg.
    pub mass: f64,
    /// The inertial frame in the link frame.
    pub origin: Transform<f64>,
    /// kg·m², symmetric, from ixx, ixy, ixz, iyy, iyz, izz.
    pub inertia: Matrix3<f64>,
}

/// A `<link>`.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// The link as an element, for messages.
    pub element: Element,
    /// Its `<inertial>`, if it has one.
    pub inertial: Option<Inertial>,
}

/// A joint's type attribute.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointType {
    /// Rotation about the axis, within limits.
    Revolute,
    /// Rotation about the axis, without position limits.
    Continuous,
    /// Translation along the axis.
    Prismatic,
    /// No motion.
    Fixed,
    /// Six degrees of freedom.
    Floating,
    /// Motion in a plane.
    Planar,
}

impl JointType {
    fn parse(text: &str) -> Option<Self> {
        Some(match text {
            "revolute" => JointType::Revolute,
            "continuous" => JointType::Continuous,
            "prismatic" => JointType::Prismatic,
            "fixed" => JointType::Fixed,
            "floating" => JointType::Floating,
            "planar" => JointType::Planar,
            _ => return None,
        })
    }

    /// Whether the joint moves with one coordinate (revolute, continuous,
    /// prismatic).
    pub fn is_single_axis(self) -> bool {
        matches!(
            self,
            JointType::Revolute | JointType::Continuous | JointType::Prismatic
        )
    }
}

/// A `<limit>`: position (±∞ where the file gives none), velocity and effort.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limit {
    /// rad or m.
    pub lower: f64,
    /// rad or m.
    pub upper: f64,
    /// rad/s or m/s (∞ if not given).
    pub velocity: f64,
    /// N·m or N (∞ if not given).
    pub effort: f64,
}

/// A `<joint>`.
#[derive(Debug, Clone, PartialEq)]
pub struct JointElement {
    /// The joint as an element, for messages.
    pub element: Element,
    /// Its type.
    pub kind: JointType,
    /// Parent link name.
    pub parent: String,
    /// Child link name.
    pub child: String,
    /// The joint frame in the parent link frame (`<origin>`).
    pub origin: Transform<f64>,
    /// Unit axis in the joint frame (`<axis>`, default x).
    pub axis: Vector3<f64>,
    /// `<limit>`, if given.
    pub limit: Option<Limit>,
    /// `<dynamics damping>`, N·m·s/rad or N·s/m (0 if not given).
    pub damping: f64,
    /// `<dynamics friction>`, N·m or N (0 if not given).
    pub friction: f64,
    /// The joint this one mimics, if any.
    pub mimic: Option<String>,
}

/// A whole `<robot>`: its links and joints in file order, with indices by
/// name.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    /// The robot's name attribute.
    pub name: String,
    /// Links in file order.
    pub links: Vec<Link>,
    /// Joints in file order.
    pub joints: Vec<JointElement>,
    pub(crate) link_index: HashMap<String, usize>,
}

impl Robot {
    /// Reads a URDF document from its text.
    ///
    /// # Errors
    /// [`UrdfError::Xml`] for text that is not XML, [`UrdfError::NotARobot`],
    /// and for an element: [`UrdfError::Missing`], [`UrdfError::BadNumber`],
    /// [`UrdfError::BadValue`] or [`UrdfError::Duplicate`], naming it and
    /// its line.
    pub fn parse(text: &str) -> Result<Self, UrdfError> {
        let doc = Document::parse(text).map_err(|e| UrdfError::Xml {
            message: e.to_string(),
        })?;
        let root = doc.root_element();
        if root.tag_name().name() != "robot" {
            return Err(UrdfError::NotARobot {
                found: root.tag_name().name().to_owned(),
            });
        }
        let mut robot = Robot {
            name: root.attribute("name").unwrap_or("").to_owned(),
            links: Vec::new(),
            joints: Vec::new(),
            link_index: HashMap::new(),
        };
        let mut joint_names = HashMap::new();
        for node in root.children().filter(Node::is_element) {
            match node.tag_name().name() {
                "link" => {
                    let link = read_link(&doc, node)?;
                    let index = robot.links.len();
                    if robot
                        .link_index
                        .insert(link.element.name.clone(), index)
                        .is_some()
                    {
                        return Err(UrdfError::Duplicate {
                            element: link.element,
                        });
                    }
                    robot.links.push(link);
                }
                "joint" => {
                    let joint = read_joint(&doc, node)?;
                    if joint_names.insert(joint.element.name.clone(), ()).is_some() {
                        return Err(UrdfError::Duplicate {
                            element: joint.element,
                        });
                    }
                    robot.joints.push(joint);
                }
                _ => {}
            }
        }
        Ok(robot)
    }

    /// The link named `name`.
    pub fn link(&self, name: &str) -> Option<&Link> {
        self.link_index.get(name).map(|&i| &self.links[i])
    }
}

fn element(doc: &Document<'_>, node: Node<'_, '_>, kind: &'static str) -> Element {
    Element {
        kind,
        name: node.attribute("name").unwrap_or("").to_owned(),
        line: doc.text_pos_at(node.range().start).row,
    }
}

fn child<'a, 'input>(node: Node<'a, 'input>, tag: &str) -> Option<Node<'a, 'input>> {
    node.children()
        .find(|c| c.is_element() && c.tag_name().name() == tag)
}

fn require_name(element: &Element) -> Result<(), UrdfError> {
    if element.name.is_empty() {
        return Err(UrdfError::Missing {
            element: element.clone(),
            what: "name attribute".to_owned(),
        });
    }
    Ok(())
}

/// A number attribute: `Ok(None)` when absent.
fn number(
    element: &Element,
    node: Node<'_, '_>,
    attribute: &str,
) -> Result<Option<f64>, UrdfError> {
    let Some(text) = node.attribute(attribute) else {
        return Ok(None);
    };
    let value: f64 = text.trim().parse().map_err(|_| UrdfError::BadNumber {
        element: element.clone(),
        attribute: format!("<{}> {attribute}", node.tag_name().name()),
        value: text.to_owned(),
        expected: "a number",
    })?;
    if !value.is_finite() {
        return Err(UrdfError::BadNumber {
            element: element.clone(),
            attribute: format!("<{}> {attribute}", node.tag_name().name()),
            value: text.to_owned(),
            expected: "a finite number",
        });
    }
    Ok(Some(value))
}

fn required_number(
    element: &Element,
    node: Node<'_, '_>,
    attribute: &str,
) -> Result<f64, UrdfError> {
    number(element, node, attribute)?.ok_or_else(|| UrdfError::Missing {
        element: element.clone(),
        what: format!("attribute {attribute} of <{}>", node.tag_name().name()),
    })
}

/// A three-number attribute ("x y z"), `default` when absent.
fn triple(
    element: &Element,
    node: Node<'_, '_>,
    attribute: &str,
    default: Vector3<f64>,
) -> Result<Vector3<f64>, UrdfError> {
    let Some(text) = node.attribute(attribute) else {
        return Ok(default);
    };
    let bad = || UrdfError::BadNumber {
        element: element.clone(),
        attribute: format!("<{}> {attribute}", node.tag_name().name()),
        value: text.to_owned(),
        expected: "three finite numbers",
    };
    let mut out = Vector3::zeros();
    let mut parts = text.split_whitespace();
    for slot in out.iter_mut() {
        let value: f64 = parts.next().ok_or_else(bad)?.parse().map_err(|_| bad())?;
        if !value.is_finite() {
            return Err(bad());
        }
        *slot = value;
    }
    if parts.next().is_some() {
        return Err(bad());
    }
    Ok(out)
}

/// `<origin xyz rpy>` under `node` as a transform (identity if absent).
fn origin(element: &Element, node: Node<'_, '_>) -> Result<Transform<f64>, UrdfError> {
    let Some(o) = child(node, "origin") else {
        return Ok(Transform::identity());
    };
    let xyz = triple(element, o, "xyz", Vector3::zeros())?;
    let rpy = triple(element, o, "rpy", Vector3::zeros())?;
    // Finite by construction, so this cannot fail.
    Transform::from_xyz_rpy(xyz, rpy).map_err(|source| UrdfError::Arm {
        joint: None,
        source,
    })
}

fn read_link(doc: &Document<'_>, node: Node<'_, '_>) -> Result<Link, UrdfError> {
    let element = element(doc, node, "link");
    require_name(&element)?;
    let inertial = match child(node, "inertial") {
        None => None,
        Some(i) => {
            let mass_node = child(i, "mass").ok_or_else(|| UrdfError::Missing {
                element: element.clone(),
                what: "<mass> in its <inertial>".to_owned(),
            })?;
            let mass = required_number(&element, mass_node, "value")?;
            if mass < 0.0 {
                return Err(UrdfError::BadValue {
                    element,
                    attribute: "<mass> value".to_owned(),
                    value: mass,
                    requirement: "must be >= 0",
                });
            }
            let inertia_node = child(i, "inertia").ok_or_else(|| UrdfError::Missing {
                element: element.clone(),
                what: "<inertia> in its <inertial>".to_owned(),
            })?;
            let mut entries = [0.0; 6];
            for (slot, name) in entries
                .iter_mut()
                .zip(["ixx", "ixy", "ixz", "iyy", "iyz", "izz"])
            {
                *slot = required_number(&element, inertia_node, name)?;
            }
            let [ixx, ixy, ixz, iyy, iyz, izz] = entries;
            Some(Inertial {
                mass,
                origin: origin(&element, i)?,
                inertia: Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz),
            })
        }
    };
    Ok(Link { element, inertial })
}

fn read_joint(doc: &Document<'_>, node: Node<'_, '_>) -> Result<JointElement, UrdfError> {
    let element = element(doc, node, "joint");
    require_name(&element)?;
    let type_text = node.attribute("type").ok_or_else(|| UrdfError::Missing {
        element: element.clone(),
        what: "type attribute".to_owned(),
    })?;
    let kind = JointType::parse(type_text).ok_or_else(|| UrdfError::UnsupportedJoint {
        joint: element.clone(),
        problem: format!(
            "has type {type_text:?}: expected revolute, continuous, prismatic, fixed, floating or planar"
        ),
    })?;
    let link_of = |tag: &str| -> Result<String, UrdfError> {
        child(node, tag)
            .and_then(|c| c.attribute("link"))
            .map(str::to_owned)
            .ok_or_else(|| UrdfError::Missing {
                element: element.clone(),
                what: format!("<{tag} link=...>"),
            })
    };
    let parent = link_of("parent")?;
    let child_link = link_of("child")?;
    let axis = match child(node, "axis") {
        None => Vector3::x(),
        Some(a) => triple(&element, a, "xyz", Vector3::x())?,
    };
    let norm = axis.norm();
    if kind.is_single_axis() && !(norm > 0.0) {
        return Err(UrdfError::BadValue {
            element,
            attribute: "<axis> xyz".to_owned(),
            value: norm,
            requirement: "has length 0: an axis must be a non-zero vector",
        });
    }
    let axis = if norm > 0.0 {
        axis / norm
    } else {
        Vector3::x()
    };
    let limit = match child(node, "limit") {
        None => None,
        Some(l) => {
            let lower = number(&element, l, "lower")?;
            let upper = number(&element, l, "upper")?;
            // Continuous joints have no position limits whatever the file says.
            let (lower, upper) = if kind == JointType::Continuous {
                (f64::NEG_INFINITY, f64::INFINITY)
            } else {
                (
                    lower.unwrap_or(f64::NEG_INFINITY),
                    upper.unwrap_or(f64::INFINITY),
                )
            };
            if lower > upper {
                return Err(UrdfError::BadValue {
                    element,
                    attribute: "<limit> lower".to_owned(),
                    value: lower,
                    requirement: "is above upper",
                });
            }
            let positive = |name: &str, v: Option<f64>| -> Result<f64, UrdfError> {
                match v {
                    None => Ok(f64::INFINITY),
                    Some(v) if v > 0.0 => Ok(v),
                    Some(v) => Err(UrdfError::BadValue {
                        element: element.clone(),
                        attribute: format!("<limit> {name}"),
                        value: v,
                        requirement: "must be > 0",
                    }),
                }
            };
            Some(Limit {
                lower,
                upper,
                velocity: positive("velocity", number(&element, l, "velocity")?)?,
                effort: positive("effort", number(&element, l, "effort")?)?,
            })
        }
    };
    let (damping, friction) = match child(node, "dynamics") {
        None => (0.0, 0.0),
        Some(d) => {
            let damping = number(&element, d, "damping")?.unwrap_or(0.0);
            let friction = number(&element, d, "friction")?.unwrap_or(0.0);
            for (name, v) in [("damping", damping), ("friction", friction)] {
                if v < 0.0 {
                    return Err(UrdfError::BadValue {
                        element,
                        attribute: format!("<dynamics> {name}"),
                        value: v,
                        requirement: "must be >= 0",
                    });
                }
            }
            (damping, friction)
        }
    };
    let mimic = child(node, "mimic").map(|m| m.attribute("joint").unwrap_or("").to_owned());
    Ok(JointElement {
        origin: origin(&element, node)?,
        element,
        kind,
        parent,
        child: child_link,
        axis,
        limit,
        damping,
        friction,
        mimic,
    })
}
