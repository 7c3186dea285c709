//! The serial chain between a base and a tip link of a URDF tree, with every
//! link that does not move on its own merged into the body it rides on.

use ndo_core::nalgebra::{SVector, Vector3};
use ndo_core::{Body, Joint, JointLimits, SerialArm, Transform};

use crate::document::{JointElement, JointType, Robot};
use crate::error::UrdfError;
use crate::rigid_body::{MassPart, check_link_inertia, combine};

/// A moving joint of the chain, with the frame it gets once the fixed joints
/// before it are folded in.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainJoint {
    /// The joint's name in the file.
    pub name: String,
    /// The link it moves (the first link of its body).
    pub child: String,
    /// The model's joint: its frame in the previous body's frame (the base
    /// link's for the first), its axis and its kind.
    pub joint: Joint<f64>,
    /// Position, velocity and effort limits (±∞ / ∞ where the file has none).
    pub limits: JointLimits<f64>,
    /// `<dynamics damping>`: viscous friction, N·m·s/rad or N·s/m.
    pub damping: f64,
    /// `<dynamics friction>`: Coulomb friction, N·m or N.
    pub friction: f64,
}

/// A serial chain read from a URDF tree (docs/urdf.md).
///
/// Body i is everything joint i moves and no later joint does: joint i's
/// child link and every link fixed to it, directly or through other fixed
/// joints. Branches off the chain and everything below the tip ride on the
/// body they hang from; a moving joint among them is locked at q = 0 and
/// listed in [`Self::locked`]. Links above the first moving joint do not
/// move and do not enter the dynamics.
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfChain {
    /// The robot's name.
    pub robot: String,
    /// The base link: the first joint's frame is given in its frame, and so
    /// is gravity.
    pub base: String,
    /// The tip link.
    pub tip: String,
    /// The moving joints, base to tip.
    pub joints: Vec<ChainJoint>,
    /// Body i's merged inertial parameters in joint i's frame.
    pub bodies: Vec<Body<f64>>,
    /// Each body's links, for messages and for naming a point's body.
    pub body_links: Vec<Vec<String>>,
    /// Each of those links' frames in its body's frame (identity for the
    /// body's first link; a link behind a locked joint at q = 0).
    pub link_frames: Vec<Vec<Transform<f64>>>,
    /// Moving joints off the chain, held at q = 0.
    pub locked: Vec<String>,
    /// The tip link's frame in the last body's frame.
    pub tip_frame: Transform<f64>,
}

/// Where a link sits and what it rides on while the chain is walked.
struct Walk<'a> {
    robot: &'a Robot,
    /// Joints by parent link index, in file order.
    children: Vec<Vec<usize>>,
    locked: Vec<String>,
}

impl UrdfChain {
    /// The chain of `robot` from `base` (default: the root link) to `tip`
    /// (default: follow the moving joints down from the base while they do
    /// not branch; the last body reached is the tip).
    ///
    /// # Errors
    /// [`UrdfError::UnknownLink`] and [`UrdfError::NotATree`] for a file
    /// whose joints do not make one tree; [`UrdfError::NoSuchLink`],
    /// [`UrdfError::TipNotBelowBase`] for a bad `base` or `tip`;
    /// [`UrdfError::Branch`] when no tip is given and the moving joints
    /// branch; [`UrdfError::UnsupportedJoint`] for a floating, planar or
    /// mimic joint on the chain (or a floating or planar one riding on it);
    /// [`UrdfError::NoInertial`] for a body none of whose links has an
    /// `<inertial>`; [`UrdfError::Inertia`] for a link whose inertia is not
    /// physical; [`UrdfError::JointCount`] for a chain without moving joints.
    pub fn new(robot: &Robot, base: Option<&str>, tip: Option<&str>) -> Result<Self, UrdfError> {
        let parent_joint = parent_joints(robot)?;
        let root = single_root(robot, &parent_joint)?;
        let find = |role: &'static str, name: &str| {
            robot
                .link_index
                .get(name)
                .copied()
                .ok_or_else(|| UrdfError::NoSuchLink {
                    role,
                    name: name.to_owned(),
                    known: robot.links.iter().map(|l| l.element.name.clone()).collect(),
                })
        };
        let base = match base {
            Some(name) => find("base", name)?,
            None => root,
        };
        let mut children = vec![Vec::new(); robot.links.len()];
        for (j, joint) in robot.joints.iter().enumerate() {
            children[robot.link_index[&joint.parent]].push(j);
        }
        let walk = Walk {
            robot,
            children,
            locked: Vec::new(),
        };
        let tip = match tip {
            Some(name) => find("tip", name)?,
            None => walk.default_tip(base)?,
        };
        let path = path_between(robot, &parent_joint, base, tip)?;
        walk.build(base, tip, &path)
    }

    /// The number of moving joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The joint names, base to tip.
    pub fn joint_names(&self) -> Vec<String> {
        self.joints.iter().map(|j| j.name.clone()).collect()
    }

    /// The arm for N = [`Self::dof`] joints, with `gravity` in the base
    /// link's frame (m/s²) and `armature` (reflected rotor inertia) added to
    /// M's diagonal.
    ///
    /// # Errors
    /// [`UrdfError::JointCount`] if N is not the chain's joint count;
    /// [`UrdfError::Arm`] naming the joint when the model refuses the chain
    /// (a bad armature, or M(q) singular because a joint moves nothing).
    pub fn to_arm<const N: usize>(
        &self,
        gravity: Vector3<f64>,
        armature: SVector<f64, N>,
    ) -> Result<SerialArm<f64, N>, UrdfError> {
        if self.joints.len() != N {
            return Err(UrdfError::JointCount {
                found: self.joints.len(),
                max: N,
            });
        }
        let joints: [Joint<f64>; N] = core::array::from_fn(|i| self.joints[i].joint);
        let bodies: [Body<f64>; N] = core::array::from_fn(|i| self.bodies[i]);
        let limits: [JointLimits<f64>; N] = core::array::from_fn(|i| self.joints[i].limits);
        SerialArm::from_parts(joints, bodies, gravity, armature, limits)
            .map(|arm| arm.with_tip(self.tip_frame))
            .map_err(|source| UrdfError::Arm {
                joint: joint_of(&source).and_then(|i| self.joints.get(i).map(|j| j.name.clone())),
                source,
            })
    }
}

/// The joint (or body) index an error of the model names, if any.
fn joint_of(error: &ndo_core::Error) -> Option<usize> {
    match error {
        ndo_core::Error::InvalidParameter { index, .. } => *index,
        _ => None,
    }
}

/// The joint whose child each link is, checking that every joint's links
/// exist and no link has two parents.
fn parent_joints(robot: &Robot) -> Result<Vec<Option<usize>>, UrdfError> {
    let mut parent = vec![None; robot.links.len()];
    for (j, joint) in robot.joints.iter().enumerate() {
        let unknown = |role, link: &str| UrdfError::UnknownLink {
            joint: joint.element.clone(),
            role,
            link: link.to_owned(),
        };
        if !robot.link_index.contains_key(&joint.parent) {
            return Err(unknown("parent", &joint.parent));
        }
        let c = *robot
            .link_index
            .get(&joint.child)
            .ok_or_else(|| unknown("child", &joint.child))?;
        if let Some(other) = parent[c] {
            let other: &JointElement = &robot.joints[other];
            return Err(UrdfError::NotATree {
                message: format!(
                    "link {:?} is the child of both joint {:?} and joint {:?}",
                    joint.child, other.element.name, joint.element.name
                ),
            });
        }
        parent[c] = Some(j);
    }
    Ok(parent)
}

/// The one link without a parent, checking there are no cycles.
fn single_root(robot: &Robot, parent: &[Option<usize>]) -> Result<usize, UrdfError> {
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&l| parent[l].is_none())
        .collect();
    if roots.len() != 1 {
        let names: Vec<&str> = roots
            .iter()
            .map(|&l| robot.links[l].element.name.as_str())
            .collect();
        return Err(UrdfError::NotATree {
            message: if names.is_empty() {
                "every link has a parent (the joints form a cycle)".to_owned()
            } else {
                format!("{} links have no parent: {}", names.len(), names.join(", "))
            },
        });
    }
    // With one root and one parent each, a link that does not reach the root
    // in `links` steps is on a cycle.
    for start in 0..robot.links.len() {
        let mut link = start;
        for _ in 0..=robot.links.len() {
            match parent[link] {
                None => break,
                Some(j) => link = robot.link_index[&robot.joints[j].parent],
            }
        }
        if parent[link].is_some() {
            return Err(UrdfError::NotATree {
                message: format!(
                    "link {:?} is on a cycle of joints",
                    robot.links[start].element.name
                ),
            });
        }
    }
    Ok(roots[0])
}

/// The joints from `base` down to `tip`, in that order.
fn path_between(
    robot: &Robot,
    parent: &[Option<usize>],
    base: usize,
    tip: usize,
) -> Result<Vec<usize>, UrdfError> {
    let mut path = Vec::new();
    let mut link = tip;
    while link != base {
        match parent[link] {
            Some(j) => {
                path.push(j);
                link = robot.link_index[&robot.joints[j].parent];
            }
            None => {
                return Err(UrdfError::TipNotBelowBase {
                    base: robot.links[base].element.name.clone(),
                    tip: robot.links[tip].element.name.clone(),
                });
            }
        }
    }
    path.reverse();
    Ok(path)
}

impl Walk<'_> {
    fn child_link(&self, joint: usize) -> usize {
        self.robot.link_index[&self.robot.joints[joint].child]
    }

    /// Whether the subtree below `joint`, the joint included, has a moving
    /// joint.
    fn moves(&self, joint: usize) -> bool {
        self.robot.joints[joint].kind != JointType::Fixed
            || self.children[self.child_link(joint)]
                .iter()
                .any(|&j| self.moves(j))
    }

    fn default_tip(&self, base: usize) -> Result<usize, UrdfError> {
        let mut link = base;
        loop {
            let moving: Vec<usize> = self.children[link]
                .iter()
                .copied()
                .filter(|&j| self.moves(j))
                .collect();
            match moving.as_slice() {
                [] => return Ok(link),
                [j] => link = self.child_link(*j),
                _ => {
                    return Err(UrdfError::Branch {
                        link: self.robot.links[link].element.clone(),
                        branches: moving
                            .iter()
                            .map(|&j| self.robot.joints[j].child.clone())
                            .collect(),
                    });
                }
            }
        }
    }

    /// Adds `link` at `pose` (in the current body's frame) and everything
    /// below it except the chain's next joint to `parts`.
    fn ride(
        &mut self,
        link: usize,
        pose: &Transform<f64>,
        skip: Option<usize>,
        parts: &mut Vec<MassPart>,
    ) -> Result<(), UrdfError> {
        let l = &self.robot.links[link];
        if let Some(inertial) = &l.inertial {
            check_link_inertia(&l.element, inertial)?;
        }
        parts.push(MassPart {
            link: l.element.name.clone(),
            pose: *pose,
            inertial: l.inertial.clone(),
        });
        for j in self.children[link].clone() {
            if Some(j) == skip {
                continue;
            }
            let joint = &self.robot.joints[j];
            match joint.kind {
                JointType::Fixed => {}
                JointType::Floating | JointType::Planar => {
                    return Err(unsupported(
                        joint,
                        "is floating or planar and rides on the chain: it cannot be locked",
                    ));
                }
                _ => self.locked.push(joint.element.name.clone()),
            }
            let child_pose = *pose * joint.origin;
            self.ride(self.child_link(j), &child_pose, None, parts)?;
        }
        Ok(())
    }

    fn build(mut self, base: usize, tip: usize, path: &[usize]) -> Result<UrdfChain, UrdfError> {
        let robot = self.robot;
        let mut joints: Vec<ChainJoint> = Vec::new();
        let mut bodies = Vec::new();
        let mut body_links = Vec::new();
        let mut link_frames = Vec::new();
        let mut parts: Vec<MassPart> = Vec::new();
        // The current link's frame in the current body's frame (the base
        // link's frame before the first moving joint).
        let mut pose = Transform::identity();
        let mut link = base;
        // The moving joint whose body is being collected.
        let mut moving: Option<usize> = None;
        // Each joint of the path, then None for what hangs below the tip.
        for next in path.iter().copied().map(Some).chain(core::iter::once(None)) {
            if moving.is_some() {
                self.ride(link, &pose, next, &mut parts)?;
            }
            let Some(j) = next else { break };
            let joint = &robot.joints[j];
            match joint.kind {
                JointType::Fixed => pose = pose * joint.origin,
                JointType::Floating | JointType::Planar => {
                    return Err(unsupported(
                        joint,
                        "is floating or planar: a serial arm's joints move along one axis",
                    ));
                }
                kind => {
                    if let Some(of) = &joint.mimic {
                        return Err(unsupported(
                            joint,
                            &format!(
                                "mimics joint {of:?}: the chain's joints must be independent \
                                 (pick a tip above it to lock it)"
                            ),
                        ));
                    }
                    if let Some(previous) = moving {
                        bodies.push(self.body_of(
                            previous,
                            &mut parts,
                            (&mut body_links, &mut link_frames),
                        )?);
                    }
                    moving = Some(j);
                    let origin = pose * joint.origin;
                    let model_joint = match kind {
                        JointType::Prismatic => Joint::prismatic(origin, joint.axis),
                        _ => Joint::revolute(origin, joint.axis),
                    };
                    let limits = joint.limit.map_or(JointLimits::unlimited(), |l| {
                        JointLimits::new(l.lower, l.upper, l.velocity, l.effort)
                    });
                    joints.push(ChainJoint {
                        name: joint.element.name.clone(),
                        child: joint.child.clone(),
                        joint: model_joint,
                        limits,
                        damping: joint.damping,
                        friction: joint.friction,
                    });
                    pose = Transform::identity();
                }
            }
            link = self.child_link(j);
        }
        let Some(last) = moving else {
            return Err(UrdfError::JointCount { found: 0, max: 0 });
        };
        bodies.push(self.body_of(last, &mut parts, (&mut body_links, &mut link_frames))?);
        Ok(UrdfChain {
            robot: robot.name.clone(),
            base: robot.links[base].element.name.clone(),
            tip: robot.links[tip].element.name.clone(),
            joints,
            bodies,
            body_links,
            link_frames,
            locked: self.locked,
            tip_frame: pose,
        })
    }

    /// The body `joint` moves, from the parts collected since it; their
    /// names and frames are appended to `body_links` and `link_frames`.
    fn body_of(
        &self,
        joint: usize,
        parts: &mut Vec<MassPart>,
        (body_links, link_frames): (&mut Vec<Vec<String>>, &mut Vec<Vec<Transform<f64>>>),
    ) -> Result<Body<f64>, UrdfError> {
        let taken = core::mem::take(parts);
        let links: Vec<String> = taken.iter().map(|p| p.link.clone()).collect();
        if taken.iter().all(|p| p.inertial.is_none()) {
            return Err(UrdfError::NoInertial {
                joint: self.robot.joints[joint].element.clone(),
                links,
            });
        }
        body_links.push(links);
        link_frames.push(taken.iter().map(|p| p.pose).collect());
        Ok(combine(&taken))
    }
}

fn unsupported(joint: &JointElement, problem: &str) -> UrdfError {
    UrdfError::UnsupportedJoint {
        joint: joint.element.clone(),
        problem: problem.to_owned(),
    }
}
