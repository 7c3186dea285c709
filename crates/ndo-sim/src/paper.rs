//! The paper's simulation (Section IV-B), in one place.

use ndo_core::nalgebra::SVector;
use ndo_core::{LowPassSpec, Method, Scalar, TwoLinkArm, TwoLinkObserver};

use crate::closed_loop::{ArmState, ClosedLoop, SimConfig};
use crate::control::ComputedTorque;
use crate::error::SimError;
use crate::friction::RevisedFriction;
use crate::reference::Reference;

impl<T: Scalar> SimConfig<T, 2> {
    /// The paper's simulation on the default arm: square-wave references on
    /// both links, computed-torque control at a 10 rad/s, critically damped
    /// bandwidth, no compensation, a 1e-4 s plant step and 8 s of motion.
    pub fn paper() -> Self {
        Self {
            plant_step: T::of(1e-4),
            duration: T::of(8.0),
            reference: Reference::paper_square_waves(),
            controller: ComputedTorque::from_bandwidth_unchecked(T::of(10.0), T::one()),
            compensation: false,
            load: None,
            velocity_noise: SVector::zeros(),
            noise_seed: 0,
            velocity_filter: LowPassSpec::None,
            initial: ArmState::at_rest(SVector::zeros()),
        }
    }
}

/// The paper's closed loop as a type: the default two-link arm as plant and
/// as the observer's model, Chen's observer on it, and the revised friction
/// (31)–(34), in f64.
pub type PaperClosedLoop =
    ClosedLoop<f64, TwoLinkArm<f64>, TwoLinkObserver<f64>, RevisedFriction<f64, 2>, 2>;

/// The closed loop of the paper's simulation: the default arm as plant and
/// model, the revised friction (31)–(34) with l = 0.001 rad/s, the paper's
/// observer at `c` and 1 kHz with `method`, and [`SimConfig::paper`] with the
/// estimate fed forward if `compensation`.
///
/// # Errors
/// As [`TwoLinkObserver::paper`] and [`ClosedLoop::new`].
pub fn paper_closed_loop(
    c: f64,
    method: Method,
    compensation: bool,
) -> Result<PaperClosedLoop, SimError> {
    let mut config = SimConfig::paper();
    config.compensation = compensation;
    paper_closed_loop_with(c, method, config)
}

/// The paper's plant, friction and observer, as in [`paper_closed_loop`],
/// around any `config`: for runs that change the paper's duration, load,
/// noise or velocity filter but not what is simulated.
///
/// # Errors
/// As [`TwoLinkObserver::paper`] and [`ClosedLoop::new`].
pub fn paper_closed_loop_with(
    c: f64,
    method: Method,
    config: SimConfig<f64, 2>,
) -> Result<PaperClosedLoop, SimError> {
    let arm = TwoLinkArm::default();
    let observer = TwoLinkObserver::paper(arm, c, 1e-3, method)?;
    Ok(ClosedLoop::new(
        arm,
        RevisedFriction::paper(),
        observer,
        config,
    )?)
}
