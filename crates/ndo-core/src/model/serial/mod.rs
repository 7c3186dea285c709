//! Serial-chain arms with URDF's frames: any number of revolute or
//! prismatic joints about any axes, their dynamics by the recursive
//! Newton–Euler and composite-rigid-body algorithms, and Denavit–Hartenberg
//! tables (docs/theory.md §9).

mod aligned;
mod body;
mod bounds;
mod chain;
mod crba;
mod dh;
mod geometric_bounds;
mod jacobian;
mod joint;
mod limits;
mod momentum;
mod region_certificate;
mod regressor;
mod rnea;
mod spatial;
mod transform;

pub use body::Body;
pub use chain::SerialArm;
pub use dh::{DhConvention, DhRow};
pub use jacobian::{Axes, Damping};
pub use joint::{Joint, JointKind};
pub use limits::JointLimits;
pub use region_certificate::{Bounded, RegionCertificate};
pub use regressor::{BODY_PARAMETER_NAMES, BODY_PARAMETERS, InertialParameters, Regressor};
pub use transform::Transform;
