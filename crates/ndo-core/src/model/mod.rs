//! Arm models: the trait the observers are written against.

mod arm;

pub use arm::{Arm, InertiaBounds};
