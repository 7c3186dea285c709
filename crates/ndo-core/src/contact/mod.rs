//! Contact detection on the observer's residual (docs/theory.md §16).
//!
//! An observer's d̂ lumps every torque the model does not explain: friction,
//! payloads, model error and contacts. Subtracting a friction model leaves
//! the external torque τ_ext = d̂ + F(θ̇) (d = −F + τ_ext, the project's sign
//! convention); a contact is declared when τ_ext stays large, following the
//! residual-based scheme surveyed by S. Haddadin, A. De Luca and
//! A. Albu-Schäffer, "Robot collisions: a survey on detection, isolation, and
//! identification", IEEE T-RO 33(6), 2017, and isolated to a body as in
//! A. De Luca and R. Mattone, "Sensorless robot collision detection and
//! hybrid force/motion control", ICRA 2005.
//!
//! - [`JointFriction`]: the identified friction law F(θ̇) per joint;
//! - [`ContactDetector`]: hysteresis and minimum durations on |τ_ext|, and
//!   the [`ContactEvent`]s it reports;
//! - [`ContactMonitor`]: any [`DisturbanceObserver`](crate::DisturbanceObserver)
//!   with a friction model and a detector, one step at a time.

mod detector;
mod event;
mod friction;
mod monitor;

pub use detector::{ContactDetector, DetectorStep};
pub use event::ContactEvent;
pub use friction::JointFriction;
pub use monitor::{ContactMonitor, MonitorStep};
