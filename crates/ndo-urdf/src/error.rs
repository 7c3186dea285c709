//! What can be wrong with a URDF file or the chain asked of it. Every variant
//! names the element and says what is wrong with it.

use core::fmt;

/// An element of the file, for error messages: its kind, its name and the
/// line it starts on.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Element {
    /// `"link"` or `"joint"` (or `"robot"`).
    pub kind: &'static str,
    /// The element's `name` attribute.
    pub name: String,
    /// 1-based line of the element's start tag; 0 when not from a file.
    pub line: u32,
}

impl fmt::Display for Element {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} {:?}", self.kind, self.name)?;
        if self.line > 0 {
            write!(f, " (line {})", self.line)?;
        }
        Ok(())
    }
}

/// Why a URDF model could not be read or a chain could not be built from it.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum UrdfError {
    /// The file could not be read.
    Io {
        /// The path as given.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// The text is not well-formed XML.
    Xml {
        /// The parser's message, with the line and column.
        message: String,
    },
    /// The root element is not `<robot>`.
    NotARobot {
        /// The root element's tag.
        found: String,
    },
    /// A required child element or attribute is missing.
    Missing {
        /// Where it is missing.
        element: Element,
        /// What is missing, e.g. `"<mass>"` or `"the attribute value of <mass>"`.
        what: String,
    },
    /// An attribute is not a number, or has the wrong number of entries.
    BadNumber {
        /// The element holding it.
        element: Element,
        /// The attribute, e.g. `"<origin> rpy"`.
        attribute: String,
        /// The text found.
        value: String,
        /// What was expected.
        expected: &'static str,
    },
    /// A value is out of its range (a negative mass, a zero axis, limits
    /// with lower > upper, ...).
    BadValue {
        /// The element holding it.
        element: Element,
        /// The attribute, e.g. `"<mass> value"`.
        attribute: String,
        /// The value.
        value: f64,
        /// What it must satisfy.
        requirement: &'static str,
    },
    /// Two links or two joints share a name.
    Duplicate {
        /// The second element with the name.
        element: Element,
    },
    /// A joint names a parent or child link that does not exist.
    UnknownLink {
        /// The joint.
        joint: Element,
        /// `"parent"` or `"child"`.
        role: &'static str,
        /// The link name it gives.
        link: String,
    },
    /// The links do not form one tree: a link with two parents, a cycle, or
    /// several roots.
    NotATree {
        /// What was found.
        message: String,
    },
    /// `base` or `tip` names no link of the file.
    NoSuchLink {
        /// `"base"` or `"tip"`.
        role: &'static str,
        /// The name given.
        name: String,
        /// Some of the links there are, for the message.
        known: Vec<String>,
    },
    /// The tip is not below the base.
    TipNotBelowBase {
        /// The base link.
        base: String,
        /// The tip link.
        tip: String,
    },
    /// No tip was given and the chain branches: several subtrees below a
    /// link hold moving joints.
    Branch {
        /// The link where it branches.
        link: Element,
        /// The first link of each moving branch.
        branches: Vec<String>,
    },
    /// A joint on the chain is of a kind a serial arm cannot hold
    /// (floating, planar), or mimics another joint.
    UnsupportedJoint {
        /// The joint.
        joint: Element,
        /// Why.
        problem: String,
    },
    /// A body moved by a joint has no `<inertial>` in any of its links.
    NoInertial {
        /// The joint that moves it.
        joint: Element,
        /// The links of the body.
        links: Vec<String>,
    },
    /// A link's inertia is not physical.
    Inertia {
        /// The link.
        link: Element,
        /// What is wrong with it.
        problem: String,
    },
    /// The chain has no moving joint, or more than the caller can hold.
    JointCount {
        /// The joints on the chain.
        found: usize,
        /// The most allowed.
        max: usize,
    },
    /// The arm could not be built from the chain (for example M(q) is
    /// singular because a joint moves nothing).
    Arm {
        /// The joint it names, if any.
        joint: Option<String>,
        /// The model's error.
        source: ndo_core::Error,
    },
}

impl fmt::Display for UrdfError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            UrdfError::Io { path, message } => write!(f, "cannot read {path:?}: {message}"),
            UrdfError::Xml { message } => write!(f, "not well-formed XML: {message}"),
            UrdfError::NotARobot { found } => {
                write!(f, "the root element is <{found}>, not <robot>")
            }
            UrdfError::Missing { element, what } => write!(f, "{element} has no {what}"),
            UrdfError::BadNumber {
                element,
                attribute,
                value,
                expected,
            } => write!(f, "{element}: {attribute} = {value:?} is not {expected}"),
            UrdfError::BadValue {
                element,
                attribute,
                value,
                requirement,
            } => write!(f, "{element}: {attribute} = {value} {requirement}"),
            UrdfError::Duplicate { element } => {
                write!(
                    f,
                    "{element}: the name is used by an earlier {}",
                    element.kind
                )
            }
            UrdfError::UnknownLink { joint, role, link } => {
                write!(f, "{joint}: its {role} link {link:?} is not in the file")
            }
            UrdfError::NotATree { message } => write!(f, "the links are not a tree: {message}"),
            UrdfError::NoSuchLink { role, name, known } => write!(
                f,
                "{role} = {name:?} is not a link of the file (links: {})",
                known.join(", ")
            ),
            UrdfError::TipNotBelowBase { base, tip } => {
                write!(f, "tip {tip:?} is not below base {base:?}")
            }
            UrdfError::Branch { link, branches } => write!(
                f,
                "the chain branches at {link} into {}, each with moving joints: give tip= to pick one",
                branches.join(", ")
            ),
            UrdfError::UnsupportedJoint { joint, problem } => write!(f, "{joint} {problem}"),
            UrdfError::NoInertial { joint, links } => write!(
                f,
                "{joint} moves links {} and none has an <inertial>: the body's mass is unknown",
                links.join(", ")
            ),
            UrdfError::Inertia { link, problem } => write!(f, "{link}: its inertia {problem}"),
            UrdfError::JointCount { found: 0, .. } => {
                write!(f, "the chain has no moving joint between its base and tip")
            }
            UrdfError::JointCount { found, max } => write!(
                f,
                "the chain has {found} moving joints; 1 to {max} are supported"
            ),
            UrdfError::Arm { joint, source } => match joint {
                Some(j) => write!(f, "joint {j:?}: {source}"),
                None => write!(f, "{source}"),
            },
        }
    }
}

impl std::error::Error for UrdfError {}
