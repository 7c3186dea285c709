//! `ndo.SerialArm`: a serial chain of 1 to 7 joints, from URDF-style joint
//! frames or a Denavit–Hartenberg table.

use std::sync::Arc;

use ndo_core::nalgebra::{Matrix3, SVector, Vector3};
use ndo_core::{
    Body, Damping, DhConvention, DhRow, Joint, JointKind, JointLimits, SerialArm, Transform,
};
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple, PyType};

use crate::base_arm::PyArm;
use crate::convert::{array1, finite_vector, py_repr, table};
use crate::dispatch::with_serial;
use crate::dispatch::{AnyArm, MAX_JOINTS, SerialBuilder};
use crate::errors::{NdoResult, parameter};
use crate::regressor::{Linear, evaluate, parameter_argument};
use crate::site::Site;
use crate::urdf_source::{UrdfBuild, UrdfSource};

/// Where the joint frames come from.
#[derive(Debug, Clone, PartialEq)]
enum Frames {
    /// URDF's joints: axis, origin xyz and rpy per joint, each (n, 3).
    Urdf {
        axis: Vec<f64>,
        xyz: Vec<f64>,
        rpy: Vec<f64>,
    },
    /// A DH table: a, alpha, d, theta per joint.
    Dh {
        a: Vec<f64>,
        alpha: Vec<f64>,
        d: Vec<f64>,
        theta: Vec<f64>,
        convention: DhConvention,
    },
    /// Read from a URDF file: the arm is built from the chain of
    /// [`UrdfSource`], and pickled as that source.
    File,
}

/// Everything a `SerialArm` was built from, as given: the arm is rebuilt from
/// it when unpickled, so that a copy is the same arm bit for bit.
#[derive(Debug, Clone, PartialEq)]
struct SerialSpec {
    dof: usize,
    kinds: Vec<JointKind>,
    frames: Frames,
    mass: Vec<f64>,
    com: Vec<f64>,
    /// (n, 3, 3), about the centre of mass in the body frame's axes.
    inertia: Vec<f64>,
    gravity: [f64; 3],
    armature: Vec<f64>,
    /// (lower, upper, velocity, effort) per joint.
    limits: Vec<[f64; 4]>,
}

impl SerialSpec {
    /// The same spec with the bodies and armature of an arm (its bodies in
    /// their body frames), for the accessors of an arm from
    /// `with_parameters`.
    fn with_bodies(&self, bodies: &[Body<f64>], armature: &[f64]) -> Self {
        Self {
            mass: bodies.iter().map(|b| b.mass).collect(),
            com: bodies.iter().flat_map(|b| b.com.iter().copied()).collect(),
            inertia: bodies
                .iter()
                .flat_map(|b| b.inertia.transpose().iter().copied().collect::<Vec<_>>())
                .collect(),
            armature: armature.to_vec(),
            ..self.clone()
        }
    }
}

fn vec3(v: &[f64], i: usize) -> Vector3<f64> {
    Vector3::new(v[3 * i], v[3 * i + 1], v[3 * i + 2])
}

impl SerialBuilder for SerialSpec {
    fn build<const N: usize>(&self) -> NdoResult<SerialArm<f64, N>> {
        let bodies: [Body<f64>; N] = core::array::from_fn(|i| {
            Body::new(
                self.mass[i],
                vec3(&self.com, i),
                Matrix3::from_row_slice(&self.inertia[9 * i..9 * i + 9]),
            )
        });
        let gravity = Vector3::from(self.gravity);
        let armature = SVector::from_column_slice(&self.armature);
        let limits: [JointLimits<f64>; N] = core::array::from_fn(|i| {
            let [lower, upper, velocity, effort] = self.limits[i];
            JointLimits::new(lower, upper, velocity, effort)
        });
        match &self.frames {
            Frames::Urdf { axis, xyz, rpy } => {
                let mut joints = [Joint::revolute(Transform::identity(), Vector3::z()); N];
                for (i, joint) in joints.iter_mut().enumerate() {
                    let origin = Transform::from_xyz_rpy(vec3(xyz, i), vec3(rpy, i))?;
                    *joint = Joint {
                        kind: self.kinds[i],
                        origin,
                        axis: vec3(axis, i),
                    };
                }
                Ok(SerialArm::from_parts(
                    joints, bodies, gravity, armature, limits,
                )?)
            }
            Frames::Dh {
                a,
                alpha,
                d,
                theta,
                convention,
            } => {
                let rows: [DhRow<f64>; N] = core::array::from_fn(|i| {
                    let make = match self.kinds[i] {
                        JointKind::Revolute => DhRow::revolute,
                        JointKind::Prismatic => DhRow::prismatic,
                    };
                    make(a[i], alpha[i], d[i], theta[i])
                });
                let arm = SerialArm::from_dh(rows, *convention, bodies, gravity)?;
                if self.armature.iter().all(|&x| x == 0.0)
                    && self.limits.iter().all(|l| *l == unlimited_row())
                {
                    return Ok(arm);
                }
                // Once more with the armature and limits, so that the inertia
                // bounds are sampled over the limits.
                Ok(
                    SerialArm::from_parts(*arm.joints(), *arm.bodies(), gravity, armature, limits)?
                        .with_tip(*arm.tip()),
                )
            }
            Frames::File => Err(parameter(
                "urdf",
                "a URDF arm is built from its file, not from arrays".to_owned(),
            )
            .into()),
        }
    }
}

fn unlimited_row() -> [f64; 4] {
    let l = JointLimits::<f64>::unlimited();
    [l.lower, l.upper, l.velocity, l.effort]
}

/// The joint types: "revolute" (default) or "prismatic" per joint.
fn kinds(obj: Option<&Bound<'_, PyAny>>, dof: usize) -> PyResult<Vec<JointKind>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(vec![JointKind::Revolute; dof]);
    };
    let names: Vec<String> = obj.extract().map_err(|_| {
        parameter(
            "joint_type",
            "joint_type must be a sequence of \"revolute\" or \"prismatic\", one per joint"
                .to_owned(),
        )
    })?;
    if names.len() != dof {
        return Err(parameter(
            "joint_type",
            format!("joint_type has {} entries for {dof} joints", names.len()),
        ));
    }
    names
        .iter()
        .enumerate()
        .map(|(i, n)| match n.as_str() {
            "revolute" | "continuous" => Ok(JointKind::Revolute),
            "prismatic" => Ok(JointKind::Prismatic),
            other => Err(parameter(
                "joint_type",
                format!(
                    "joint_type[{i}] = {other:?} is invalid: expected \"revolute\" or \"prismatic\""
                ),
            )),
        })
        .collect()
}

/// The body inertias as (n, 3, 3): given so, or as (n, 6) rows of URDF's
/// ixx, ixy, ixz, iyy, iyz, izz.
fn inertias(obj: &Bound<'_, PyAny>, dof: usize) -> PyResult<Vec<f64>> {
    if let Ok((_, six)) = table(obj, "inertia", Some(dof), &[6], false) {
        return Ok(six
            .chunks(6)
            .flat_map(|r| [r[0], r[1], r[2], r[1], r[3], r[4], r[2], r[4], r[5]])
            .collect());
    }
    Ok(table(obj, "inertia", Some(dof), &[3, 3], false)?.1)
}

/// A per-joint (n,) argument, or `default` everywhere when None.
fn per_joint(
    obj: Option<&Bound<'_, PyAny>>,
    name: &str,
    dof: usize,
    default: f64,
    infinite_ok: bool,
) -> PyResult<Vec<f64>> {
    match obj.filter(|o| !o.is_none()) {
        None => Ok(vec![default; dof]),
        Some(o) => Ok(table(o, name, Some(dof), &[], infinite_ok)?.1),
    }
}

/// What every constructor has besides the joint frames.
struct Common<'a, 'py> {
    mass: &'a Bound<'py, PyAny>,
    com: Option<&'a Bound<'py, PyAny>>,
    inertia: Option<&'a Bound<'py, PyAny>>,
    joint_type: Option<&'a Bound<'py, PyAny>>,
    gravity: Option<&'a Bound<'py, PyAny>>,
    armature: Option<&'a Bound<'py, PyAny>>,
    lower: Option<&'a Bound<'py, PyAny>>,
    upper: Option<&'a Bound<'py, PyAny>>,
    velocity: Option<&'a Bound<'py, PyAny>>,
    effort: Option<&'a Bound<'py, PyAny>>,
}

impl Common<'_, '_> {
    /// The spec with `frames(dof)` for the joints; the joint count comes
    /// from `mass`.
    fn spec(&self, frames: impl FnOnce(usize) -> PyResult<Frames>) -> PyResult<SerialSpec> {
        let (dof, mass) = table(self.mass, "mass", None, &[], false)?;
        if dof == 0 || dof > MAX_JOINTS {
            return Err(parameter(
                "mass",
                format!("a serial arm has 1 to {MAX_JOINTS} joints here, got {dof} masses"),
            ));
        }
        let com = match self.com.filter(|o| !o.is_none()) {
            None => vec![0.0; 3 * dof],
            Some(c) => table(c, "com", Some(dof), &[3], false)?.1,
        };
        let gravity = match self.gravity.filter(|o| !o.is_none()) {
            None => [0.0, 0.0, -9.81],
            Some(g) => {
                let g = finite_vector::<3>(g, "gravity")?;
                [g[0], g[1], g[2]]
            }
        };
        let inf = f64::INFINITY;
        let lower = per_joint(self.lower, "lower", dof, -inf, true)?;
        let upper = per_joint(self.upper, "upper", dof, inf, true)?;
        let velocity = per_joint(self.velocity, "velocity", dof, inf, true)?;
        let effort = per_joint(self.effort, "effort", dof, inf, true)?;
        Ok(SerialSpec {
            dof,
            kinds: kinds(self.joint_type, dof)?,
            frames: frames(dof)?,
            mass,
            com,
            inertia: inertias(&required(self.inertia, "inertia")?, dof)?,
            gravity,
            armature: per_joint(self.armature, "armature", dof, 0.0, false)?,
            limits: (0..dof)
                .map(|i| [lower[i], upper[i], velocity[i], effort[i]])
                .collect(),
        })
    }
}

/// A serial chain of 1 to 7 revolute or prismatic joints, each moving one
/// rigid body, with M(q) q̈ + C(q, q̇) q̇ + g(q) = τ + d (docs/theory.md §9).
///
/// SerialArm(axis, xyz, rpy, mass, com, inertia, *, joint_type=None,
///           gravity=(0, 0, -9.81), armature=None, lower=None, upper=None,
///           velocity=None, effort=None)
///
/// The joints are URDF's: joint i's frame sits at `xyz[i]` (m) turned by
/// `rpy[i]` (roll, pitch, yaw, rad) in body i−1's frame (the base for joint
/// 0), and body i moves about or along `axis[i]` (in that frame) by q_i.
/// Each of axis, xyz, rpy and com is an (n, 3) array; mass is (n,) (kg; its
/// length is the joint count n); com is body i's centre of mass in its frame
/// (default zeros); inertia is body i's rotational inertia about its centre
/// of mass in its frame's axes, kg·m², as (n, 3, 3) or as (n, 6) rows of
/// URDF's ixx, ixy, ixz, iyy, iyz, izz. joint_type is "revolute" (default)
/// or "prismatic" per joint; gravity is in the base frame, m/s²; armature
/// (reflected rotor inertia, ≥ 0) is added to M's diagonal; lower/upper
/// (position), velocity and effort are the joint limits (±inf for none).
/// The inertia bounds behind the observer's stability limits are sampled
/// over the position limits.
///
/// Raises ParameterError naming the argument and joint for a bad value,
/// including a joint that moves nothing (M(q) singular) and an inertia
/// that violates the triangle inequality.
#[pyclass(name = "SerialArm", module = "ndo._ndo", extends = PyArm, frozen)]
pub struct PySerialArm {
    spec: Arc<SerialSpec>,
    /// Where the arm came from, if it was read from URDF.
    urdf: Option<Arc<UrdfSource>>,
    /// The arm and parameters `with_parameters` made this one of, if it did.
    derived: Option<Derived>,
}

/// What `with_parameters` made an arm of: the arm as built by a
/// constructor (so that it pickles as that constructor's arguments) and
/// the new parameters.
struct Derived {
    original: Py<PySerialArm>,
    parameters: Vec<f64>,
}

impl PySerialArm {
    fn from_spec(spec: SerialSpec) -> NdoResult<PyClassInitializer<Self>> {
        let arm = AnyArm::serial(spec.dof, &spec)?;
        Ok(PyClassInitializer::from(PyArm::of(arm)).add_subclass(Self {
            spec: Arc::new(spec),
            urdf: None,
            derived: None,
        }))
    }

    /// The arm of a URDF chain, with the caller's armature and gravity.
    fn from_source(
        source: UrdfSource,
        armature: Option<&Bound<'_, PyAny>>,
        gravity: Option<&Bound<'_, PyAny>>,
    ) -> NdoResult<PyClassInitializer<Self>> {
        let chain = &source.chain;
        let dof = chain.dof();
        if dof > MAX_JOINTS {
            return Err(ndo_urdf::UrdfError::JointCount {
                found: dof,
                max: MAX_JOINTS,
            }
            .into());
        }
        let armature = per_joint(armature, "armature", dof, 0.0, false)?;
        let gravity = match gravity.filter(|o| !o.is_none()) {
            None => [0.0, 0.0, -9.81],
            Some(g) => finite_vector::<3>(g, "gravity")?.into(),
        };
        let build = UrdfBuild {
            chain,
            gravity,
            armature: &armature,
        };
        let arm = AnyArm::serial(dof, &build)?;
        let spec = SerialSpec {
            dof,
            kinds: chain.joints.iter().map(|j| j.joint.kind).collect(),
            frames: Frames::File,
            mass: chain.bodies.iter().map(|b| b.mass).collect(),
            com: chain
                .bodies
                .iter()
                .flat_map(|b| b.com.iter().copied())
                .collect(),
            inertia: chain
                .bodies
                .iter()
                .flat_map(|b| b.inertia.transpose().iter().copied().collect::<Vec<_>>())
                .collect(),
            gravity,
            armature,
            limits: chain
                .joints
                .iter()
                .map(|j| {
                    let l = &j.limits;
                    [l.lower, l.upper, l.velocity, l.effort]
                })
                .collect(),
        };
        Ok(PyClassInitializer::from(PyArm::of(arm)).add_subclass(Self {
            spec: Arc::new(spec),
            urdf: Some(Arc::new(source)),
            derived: None,
        }))
    }
}

#[pymethods]
impl PySerialArm {
    #[new]
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (
        axis, xyz, rpy, mass, com=None, inertia=None, *, joint_type=None, gravity=None,
        armature=None, lower=None, upper=None, velocity=None, effort=None
    ))]
    fn new(
        axis: &Bound<'_, PyAny>,
        xyz: &Bound<'_, PyAny>,
        rpy: &Bound<'_, PyAny>,
        mass: &Bound<'_, PyAny>,
        com: Option<&Bound<'_, PyAny>>,
        inertia: Option<&Bound<'_, PyAny>>,
        joint_type: Option<&Bound<'_, PyAny>>,
        gravity: Option<&Bound<'_, PyAny>>,
        armature: Option<&Bound<'_, PyAny>>,
        lower: Option<&Bound<'_, PyAny>>,
        upper: Option<&Bound<'_, PyAny>>,
        velocity: Option<&Bound<'_, PyAny>>,
        effort: Option<&Bound<'_, PyAny>>,
    ) -> NdoResult<PyClassInitializer<Self>> {
        let common = Common {
            mass,
            com,
            inertia,
            joint_type,
            gravity,
            armature,
            lower,
            upper,
            velocity,
            effort,
        };
        let spec = common.spec(|n| {
            Ok(Frames::Urdf {
                axis: table(axis, "axis", Some(n), &[3], false)?.1,
                xyz: table(xyz, "xyz", Some(n), &[3], false)?.1,
                rpy: table(rpy, "rpy", Some(n), &[3], false)?.1,
            })
        })?;
        Self::from_spec(spec)
    }

    /// SerialArm.from_dh(a, alpha, d, theta, mass, com=None, inertia=None, *,
    ///                   convention="modified", joint_type=None, ...)
    ///
    /// A chain from a Denavit–Hartenberg table: a (m), alpha (rad), d (m)
    /// and theta (rad, the offset added to q for a revolute joint) per joint,
    /// each (n,). convention "modified" (Craig's: row i is Rx(α) Tx(a) Rz(θ)
    /// Tz(d) from frame i−1 to frame i, and body i's com and inertia are in
    /// frame i) or "standard" (row i is Rz(θ) Tz(d) Tx(a) Rx(α), and body i's
    /// com and inertia are in DH frame i, at the link's far end). The other
    /// arguments are SerialArm's.
    #[classmethod]
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (
        a, alpha, d, theta, mass, com=None, inertia=None, *, convention="modified",
        joint_type=None, gravity=None, armature=None, lower=None, upper=None, velocity=None,
        effort=None
    ))]
    fn from_dh<'py>(
        cls: &Bound<'py, PyType>,
        a: &Bound<'_, PyAny>,
        alpha: &Bound<'_, PyAny>,
        d: &Bound<'_, PyAny>,
        theta: &Bound<'_, PyAny>,
        mass: &Bound<'_, PyAny>,
        com: Option<&Bound<'_, PyAny>>,
        inertia: Option<&Bound<'_, PyAny>>,
        convention: &str,
        joint_type: Option<&Bound<'_, PyAny>>,
        gravity: Option<&Bound<'_, PyAny>>,
        armature: Option<&Bound<'_, PyAny>>,
        lower: Option<&Bound<'_, PyAny>>,
        upper: Option<&Bound<'_, PyAny>>,
        velocity: Option<&Bound<'_, PyAny>>,
        effort: Option<&Bound<'_, PyAny>>,
    ) -> NdoResult<Bound<'py, Self>> {
        let convention = match convention {
            "modified" => DhConvention::Modified,
            "standard" => DhConvention::Standard,
            other => {
                return Err(parameter(
                    "convention",
                    format!(
                        "convention = {other:?} is invalid: expected \"modified\" or \"standard\""
                    ),
                )
                .into());
            }
        };
        let common = Common {
            mass,
            com,
            inertia,
            joint_type,
            gravity,
            armature,
            lower,
            upper,
            velocity,
            effort,
        };
        let spec = common.spec(|n| {
            Ok(Frames::Dh {
                a: table(a, "a", Some(n), &[], false)?.1,
                alpha: table(alpha, "alpha", Some(n), &[], false)?.1,
                d: table(d, "d", Some(n), &[], false)?.1,
                theta: table(theta, "theta", Some(n), &[], false)?.1,
                convention,
            })
        })?;
        Ok(Bound::new(cls.py(), Self::from_spec(spec)?)?)
    }

    /// SerialArm.from_urdf(path, base=None, tip=None, *, armature=None,
    ///                     gravity=(0, 0, -9.81))
    ///
    /// The serial chain of a URDF file from link `base` (default: the root)
    /// to link `tip` (default: down the moving joints while they do not
    /// branch). Fixed joints are folded into the frames and their links
    /// merged into the body they ride on; branches off the chain and links
    /// below the tip ride along, a moving joint among them locked at q = 0
    /// (`locked_joints`). armature (reflected rotor inertia per joint, which
    /// URDF has no field for) is added to M's diagonal; gravity is in the
    /// base link's frame, m/s². The file's limits become the arm's limits and
    /// `<dynamics damping friction>` are kept as `damping` and `friction`.
    ///
    /// Raises UrdfError naming the element, its line and the problem (a
    /// missing inertial, a branch when no tip is given, a mimic or floating
    /// joint on the chain, an unphysical inertia, an unknown base or tip),
    /// and OSError if the file cannot be read.
    #[classmethod]
    #[pyo3(signature = (path, base=None, tip=None, *, armature=None, gravity=None))]
    fn from_urdf<'py>(
        cls: &Bound<'py, PyType>,
        path: std::path::PathBuf,
        base: Option<String>,
        tip: Option<String>,
        armature: Option<&Bound<'_, PyAny>>,
        gravity: Option<&Bound<'_, PyAny>>,
    ) -> NdoResult<Bound<'py, Self>> {
        let text = std::fs::read_to_string(&path).map_err(|e| {
            pyo3::exceptions::PyOSError::new_err(format!("cannot read {}: {e}", path.display()))
        })?;
        Self::from_urdf_string(cls, text, base, tip, armature, gravity)
    }

    /// SerialArm.from_urdf_string(text, base=None, tip=None, *, armature=None,
    ///                            gravity=(0, 0, -9.81))
    ///
    /// As from_urdf, from the URDF document itself (for example a ROS
    /// robot_description parameter).
    #[classmethod]
    #[pyo3(signature = (text, base=None, tip=None, *, armature=None, gravity=None))]
    fn from_urdf_string<'py>(
        cls: &Bound<'py, PyType>,
        text: String,
        base: Option<String>,
        tip: Option<String>,
        armature: Option<&Bound<'_, PyAny>>,
        gravity: Option<&Bound<'_, PyAny>>,
    ) -> NdoResult<Bound<'py, Self>> {
        let source = UrdfSource::read(text, base, tip)?;
        Ok(Bound::new(
            cls.py(),
            Self::from_source(source, armature, gravity)?,
        )?)
    }

    /// The moving joints' names, base to tip (None unless read from URDF).
    #[getter]
    fn joint_names(&self) -> Option<Vec<String>> {
        self.urdf.as_ref().map(|u| u.chain.joint_names())
    }

    /// The base and tip links of the chain (None unless read from URDF).
    #[getter]
    fn links(&self) -> Option<(String, String)> {
        self.urdf
            .as_ref()
            .map(|u| (u.chain.base.clone(), u.chain.tip.clone()))
    }

    /// The links each body is made of, base to tip (None unless read from
    /// URDF).
    #[getter]
    fn body_links(&self) -> Option<Vec<Vec<String>>> {
        self.urdf.as_ref().map(|u| u.chain.body_links.clone())
    }

    /// Moving joints off the chain, held at q = 0 (empty unless read from
    /// URDF).
    #[getter]
    fn locked_joints(&self) -> Vec<String> {
        self.urdf
            .as_ref()
            .map_or_else(Vec::new, |u| u.chain.locked.clone())
    }

    /// URDF's `<dynamics damping>` per joint (viscous, N·m·s/rad or N·s/m;
    /// zeros unless read from URDF), shape (n,).
    #[getter]
    fn damping<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<f64> = match &self.urdf {
            Some(u) => u.chain.joints.iter().map(|j| j.damping).collect(),
            None => vec![0.0; self.spec.dof],
        };
        PyArray1::from_vec(py, v)
    }

    /// URDF's `<dynamics friction>` per joint (Coulomb, N·m or N; zeros
    /// unless read from URDF), shape (n,).
    #[getter]
    fn friction<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<f64> = match &self.urdf {
            Some(u) => u.chain.joints.iter().map(|j| j.friction).collect(),
            None => vec![0.0; self.spec.dof],
        };
        PyArray1::from_vec(py, v)
    }

    /// "revolute" or "prismatic" per joint.
    #[getter]
    fn joint_type(&self) -> Vec<&'static str> {
        self.spec
            .kinds
            .iter()
            .map(|k| match k {
                JointKind::Revolute => "revolute",
                JointKind::Prismatic => "prismatic",
            })
            .collect()
    }

    /// Body masses, kg, shape (n,).
    #[getter]
    fn mass<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.spec.mass)
    }

    /// Centres of mass in the body frames, m, shape (n, 3).
    #[getter]
    fn com<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.spec.dof;
        Ok(Array2::from_shape_vec((n, 3), self.spec.com.clone())
            .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?
            .into_pyarray(py))
    }

    /// Rotational inertias about the centres of mass, kg·m², shape (n, 3, 3).
    #[getter]
    fn body_inertia<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let n = self.spec.dof;
        Ok(Array3::from_shape_vec((n, 3, 3), self.spec.inertia.clone())
            .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?
            .into_pyarray(py))
    }

    /// Gravity in the base frame, m/s², shape (3,).
    #[getter]
    fn gravity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.spec.gravity)
    }

    /// Armature per joint, shape (n,).
    #[getter]
    fn armature<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.spec.armature)
    }

    /// Joint limits as an (n, 4) array of lower, upper, velocity, effort.
    #[getter]
    fn limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.spec.dof;
        let flat: Vec<f64> = self.spec.limits.iter().flatten().copied().collect();
        Ok(Array2::from_shape_vec((n, 4), flat)
            .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?
            .into_pyarray(py))
    }

    /// τ = M(q) q̈ + C(q, q̇) q̇ + g(q) by the Newton–Euler recursion, shape
    /// (n,).
    fn inverse_dynamics<'py>(
        slf: &Bound<'py, Self>,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
        dtheta: &Bound<'py, PyAny>,
        ddtheta: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        with_serial!(&slf.as_super().get().arm, a, N => {
            let q = finite_vector::<N>(theta, "theta")?;
            let w = finite_vector::<N>(dtheta, "dtheta")?;
            let acc = finite_vector::<N>(ddtheta, "ddtheta")?;
            let tau = crate::convert::finite_result(a.inverse_dynamics(&q, &w, &acc), "tau")?;
            Ok(array1(py, &tau))
        }, unreachable_arm())
    }

    /// Each joint's frame at q = 0 in the frame of the body before it (URDF's
    /// joint `<origin>`, with any fixed joints folded in), as an (n, 4, 4)
    /// array of homogeneous matrices.
    #[getter]
    fn joint_origins<'py>(
        slf: &Bound<'py, Self>,
        py: Python<'py>,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        with_serial!(&slf.as_super().get().arm, a, N => {
            let flat: Vec<f64> = a
                .joints()
                .iter()
                .flat_map(|j| {
                    let m = j.origin.to_homogeneous();
                    (0..16).map(move |k| m[(k / 4, k % 4)])
                })
                .collect();
            Ok(Array3::from_shape_vec((N, 4, 4), flat)
                .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?
                .into_pyarray(py))
        }, unreachable_arm())
    }

    /// Each joint's unit axis in its own frame (URDF's `<axis>`), shape (n, 3).
    #[getter]
    fn joint_axes<'py>(
        slf: &Bound<'py, Self>,
        py: Python<'py>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        with_serial!(&slf.as_super().get().arm, a, N => {
            let flat: Vec<f64> = a.joints().iter().flat_map(|j| j.axis.normalize().iter().copied().collect::<Vec<_>>()).collect();
            Ok(Array2::from_shape_vec((N, 3), flat)
                .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?
                .into_pyarray(py))
        }, unreachable_arm())
    }

    /// Body i's frame in the base frame at q, as a 4×4 homogeneous matrix.
    fn body_pose<'py>(
        slf: &Bound<'py, Self>,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
        body: usize,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        with_serial!(&slf.as_super().get().arm, a, N => {
            let q = finite_vector::<N>(theta, "theta")?;
            let pose = a.body_pose(&q, body).ok_or_else(|| {
                parameter("body", format!("body = {body} is invalid: the arm has {N} bodies"))
            })?;
            Ok(crate::convert::matrix(py, &pose.to_homogeneous()))
        }, unreachable_arm())
    }

    /// The 6 × n geometric Jacobian [v; ω] = J q̇ of `point` (m, default
    /// the origin) fixed to `body` (an index, or a URDF link name with the
    /// point in that link's frame): rows 0–2 the point's linear velocity,
    /// rows 3–5 the angular velocity, in the base's axes (`frame="world"`)
    /// or the body's or named link's (`frame="body"`); zero columns for the
    /// joints after the body. (6, n) for (n,) theta, (T, 6, n) for (T, n).
    #[pyo3(signature = (theta, body, point=None, frame="world"))]
    fn jacobian<'py>(
        slf: &Bound<'py, Self>,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
        body: &Bound<'py, PyAny>,
        point: Option<&Bound<'py, PyAny>>,
        frame: &str,
    ) -> NdoResult<Bound<'py, PyAny>> {
        let chain = slf.get().urdf.as_ref().map(|u| &u.chain);
        with_serial!(&slf.as_super().get().arm, a, N => {
            let site = Site::read(body, point, frame, N, chain)?;
            let [j] = evaluate::<N, 1, 1>(py, [(theta, "theta")], ("jacobian", &[6, N]), |[q], [out]| {
                site.push_jacobian(&a.jacobian(q, site.body, &site.point, site.axes)?, out);
                Ok(())
            })?;
            Ok(j)
        }, unreachable_arm().map_err(Into::into))
    }

    /// The external wrench [f; m] at `point` on `body` (as `jacobian`) that
    /// explains the external joint torques `tau_ext` by τ = Jᵀ F: the force
    /// (N) and the moment about the point (N·m), in the axes of `frame`, by
    /// damped least squares F = (J Jᵀ + λ² I)⁻¹ J τ with λ = `damping`
    /// (0: exact, refused where J loses rank). With `threshold` ε > 0 the
    /// damping adapts: λ² = damping² (1 − (σ_min/ε)²) below ε, 0 above.
    /// Only the joints up to the body enter. (6,) for (n,) inputs, (T, 6)
    /// for (T, n) ones.
    #[pyo3(signature = (theta, tau_ext, body, point=None, frame="world", damping=0.0, threshold=None))]
    #[allow(clippy::too_many_arguments)]
    fn wrench<'py>(
        slf: &Bound<'py, Self>,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
        tau_ext: &Bound<'py, PyAny>,
        body: &Bound<'py, PyAny>,
        point: Option<&Bound<'py, PyAny>>,
        frame: &str,
        damping: f64,
        threshold: Option<f64>,
    ) -> NdoResult<Bound<'py, PyAny>> {
        let chain = slf.get().urdf.as_ref().map(|u| &u.chain);
        let damping = match threshold {
            None => Damping::Fixed(damping),
            Some(threshold) => Damping::Adaptive {
                max: damping,
                threshold,
            },
        };
        with_serial!(&slf.as_super().get().arm, a, N => {
            let site = Site::read(body, point, frame, N, chain)?;
            let inputs = [(theta, "theta"), (tau_ext, "tau_ext")];
            let [f] = evaluate::<N, 2, 1>(py, inputs, ("wrench", &[6]), |[q, tau], [out]| {
                site.push_wrench(&a.wrench(q, tau, site.body, &site.point, site.axes, damping)?, out);
                Ok(())
            })?;
            Ok(f)
        }, unreachable_arm().map_err(Into::into))
    }

    /// The same joints, limits, gravity and tip (and URDF names, damping and
    /// friction) with the bodies and armature of `parameters` (as
    /// `arm.parameters` orders them): body j gets m, c = (m c)/m and the
    /// inertia about c, I − m (|c|² 1 − c cᵀ). Raises ParameterError naming
    /// the body (`joint`) and the value for an inconsistent body, a
    /// massless one with a first moment, a negative armature or an M(q) that
    /// is not positive definite; InputError for a wrong length.
    fn with_parameters<'py>(
        slf: &Bound<'py, Self>,
        parameters: &Bound<'py, PyAny>,
    ) -> NdoResult<Bound<'py, Self>> {
        let py = slf.py();
        let me = slf.get();
        let arm = &slf.as_super().get().arm;
        let count = with_serial!(arm, a, N => Linear::<N>::parameter_count(a), 0);
        let values = parameter_argument(parameters, count)?;
        let (arm, spec) = with_serial!(arm, a, N => {
            let new = a.with_values(&values)?;
            let spec = me.spec.with_bodies(new.bodies(), new.armature().as_slice());
            (AnyArm::from(new), spec)
        }, return unreachable_arm().map_err(Into::into));
        let original = match &me.derived {
            Some(d) => d.original.clone_ref(py),
            None => slf.clone().unbind(),
        };
        let derived = Self {
            spec: Arc::new(spec),
            urdf: me.urdf.clone(),
            derived: Some(Derived {
                original,
                parameters: values,
            }),
        };
        Ok(Bound::new(
            py,
            PyClassInitializer::from(PyArm::of(arm)).add_subclass(derived),
        )?)
    }

    fn __eq__(slf: &Bound<'_, Self>, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PySerialArm>()
            .is_ok_and(|o| o.as_super().get().arm == slf.as_super().get().arm)
    }

    fn __hash__(&self) -> PyResult<isize> {
        Err(pyo3::exceptions::PyTypeError::new_err(
            "unhashable type: 'SerialArm'",
        ))
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "<SerialArm of {} joints: {}; mass {}>",
            self.spec.dof,
            py_repr(py, PyTuple::new(py, self.joint_type())?),
            py_repr(py, PyTuple::new(py, &self.spec.mass)?)
        ))
    }

    /// Pickles as the constructor and the arguments it was given.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let s = &slf.get().spec;
        let rebuild = py.import("ndo._ndo")?.getattr("_rebuild")?;
        if let Some(d) = &slf.get().derived {
            // The original pickles as its constructor's arguments; its
            // bound `with_parameters` pickles as that arm and the name.
            let method = d.original.bind(py).getattr("with_parameters")?;
            let args = PyTuple::new(py, [PyArray1::from_slice(py, &d.parameters)])?;
            let call = (method, args, PyDict::new(py)).into_pyobject(py)?;
            return PyTuple::new(py, [rebuild, call.into_any()]);
        }
        if let Some(u) = &slf.get().urdf {
            let kwargs = PyDict::new(py);
            kwargs.set_item("base", &u.base)?;
            kwargs.set_item("tip", &u.tip)?;
            kwargs.set_item("armature", PyArray1::from_slice(py, &s.armature))?;
            kwargs.set_item("gravity", s.gravity.to_vec())?;
            let ctor = slf.get_type().getattr("from_urdf_string")?;
            let args = PyTuple::new(py, [&u.text])?;
            return PyTuple::new(
                py,
                [rebuild, (ctor, args, kwargs).into_pyobject(py)?.into_any()],
            );
        }
        let n = s.dof;
        let rows3 = |v: &[f64]| -> PyResult<Bound<'py, PyAny>> {
            Ok(Array2::from_shape_vec((n, 3), v.to_vec())
                .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?
                .into_pyarray(py)
                .into_any())
        };
        let one = |v: &[f64]| PyArray1::from_slice(py, v).into_any();
        let column = |k: usize| -> Vec<f64> { s.limits.iter().map(|l| l[k]).collect() };
        let kwargs = PyDict::new(py);
        kwargs.set_item("mass", one(&s.mass))?;
        kwargs.set_item("com", rows3(&s.com)?)?;
        kwargs.set_item(
            "inertia",
            Array3::from_shape_vec((n, 3, 3), s.inertia.clone())
                .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?
                .into_pyarray(py),
        )?;
        kwargs.set_item("joint_type", slf.get().joint_type())?;
        kwargs.set_item("gravity", s.gravity.to_vec())?;
        kwargs.set_item("armature", one(&s.armature))?;
        for (k, name) in ["lower", "upper", "velocity", "effort"].iter().enumerate() {
            kwargs.set_item(*name, one(&column(k)))?;
        }
        let cls = slf.get_type();
        let (ctor, args): (Bound<'py, PyAny>, Bound<'py, PyTuple>) = match &s.frames {
            Frames::Urdf { axis, xyz, rpy } => (
                cls.into_any(),
                PyTuple::new(py, [rows3(axis)?, rows3(xyz)?, rows3(rpy)?])?,
            ),
            Frames::Dh {
                a,
                alpha,
                d,
                theta,
                convention,
            } => {
                kwargs.set_item(
                    "convention",
                    match convention {
                        DhConvention::Modified => "modified",
                        DhConvention::Standard => "standard",
                    },
                )?;
                (
                    cls.getattr("from_dh")?,
                    PyTuple::new(py, [one(a), one(alpha), one(d), one(theta)])?,
                )
            }
            Frames::File => return unreachable_arm(),
        };
        PyTuple::new(
            py,
            [rebuild, (ctor, args, kwargs).into_pyobject(py)?.into_any()],
        )
    }
}

fn required<'py>(obj: Option<&Bound<'py, PyAny>>, name: &str) -> PyResult<Bound<'py, PyAny>> {
    obj.filter(|o| !o.is_none()).cloned().ok_or_else(|| {
        parameter(
            name,
            format!("{name} is required: one body inertia per joint, (n, 3, 3) or (n, 6)"),
        )
    })
}

fn unreachable_arm<T>() -> PyResult<T> {
    Err(pyo3::exceptions::PyTypeError::new_err(
        "a SerialArm holds a serial chain",
    ))
}
