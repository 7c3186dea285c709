//! Arm models: the trait the observers are written against, and the
//! serial-chain arm.

mod arm;
mod serial;

pub use arm::{Arm, InertiaBounds};
pub use serial::{
    Axes, BODY_PARAMETER_NAMES, BODY_PARAMETERS, Body, Bounded, Damping, DhConvention, DhRow,
    InertialParameters, Joint, JointKind, JointLimits, RegionCertificate, Regressor, SerialArm,
    Transform,
};
