//! Serial-arm models for ndo from URDF files.
//!
//! ```text
//! URDF text ──Robot::parse──▶ Robot ──UrdfChain::new(base, tip)──▶ UrdfChain ──to_arm::<N>──▶ SerialArm<f64, N>
//! ```
//!
//! [`Robot`] holds the file's links and joints as written; [`UrdfChain`]
//! picks the chain between a base and a tip link, folds fixed joints into
//! the frames and merges every link that rides on a body into it
//! (docs/urdf.md). The chain keeps the joint names, limits and
//! `<dynamics damping friction>` for plants and friction compensation.
//!
//! ```
//! let urdf = r#"
//! <robot name="pendulum">
//!   <link name="base"/>
//!   <link name="rod">
//!     <inertial>
//!       <origin xyz="0 0 -0.25"/>
//!       <mass value="1.0"/>
//!       <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.0001"/>
//!     </inertial>
//!   </link>
//!   <joint name="hinge" type="revolute">
//!     <parent link="base"/><child link="rod"/>
//!     <axis xyz="0 1 0"/>
//!     <limit lower="-3" upper="3" velocity="5" effort="10"/>
//!     <dynamics damping="0.1" friction="0.05"/>
//!   </joint>
//! </robot>"#;
//! let chain = ndo_urdf::from_str(urdf, None, None)?;
//! assert_eq!(chain.joint_names(), ["hinge"]);
//! let arm = chain.to_arm::<1>(
//!     ndo_core::nalgebra::Vector3::new(0.0, 0.0, -9.81),
//!     ndo_core::nalgebra::SVector::zeros(),
//! )?;
//! // About the hinge: I = I_c + m l² = 0.02 + 0.0625.
//! let m = ndo_core::Arm::inertia(&arm, &ndo_core::nalgebra::SVector::<f64, 1>::zeros());
//! assert!((m[(0, 0)] - 0.0825).abs() < 1e-12);
//! # Ok::<(), ndo_urdf::UrdfError>(())
//! ```

mod chain;
mod document;
mod error;
mod rigid_body;

pub use chain::{ChainJoint, UrdfChain};
pub use document::{Inertial, JointElement, JointType, Limit, Link, Robot};
pub use error::{Element, UrdfError};

/// The chain of a URDF document given as text; see [`UrdfChain::new`].
///
/// # Errors
/// As [`Robot::parse`] and [`UrdfChain::new`].
pub fn from_str(text: &str, base: Option<&str>, tip: Option<&str>) -> Result<UrdfChain, UrdfError> {
    UrdfChain::new(&Robot::parse(text)?, base, tip)
}

/// The chain of the URDF file at `path`; see [`UrdfChain::new`].
///
/// # Errors
/// [`UrdfError::Io`] if the file cannot be read, then as [`from_str`].
pub fn from_file(
    path: impl AsRef<std::path::Path>,
    base: Option<&str>,
    tip: Option<&str>,
) -> Result<UrdfChain, UrdfError> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|e| UrdfError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    from_str(&text, base, tip)
}
