//! Arm models: the trait the observers are written against, and the
//! serial-chain arm.

mod arm;
mod serial;

pub use arm::{Arm, InertiaBounds};
pub use serial::{
    Body, Bounded, DhConvention, DhRow, Joint, JointKind, JointLimits, RegionCertificate,
    SerialArm, Transform,
};
