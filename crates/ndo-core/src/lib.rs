//! # ndo-core
//!
//! The nonlinear disturbance observer (NDO) of W.-H. Chen, D. J. Ballance,
//! P. J. Gawthrop and J. O'Reilly, "A Nonlinear Disturbance Observer for
//! Robotic Manipulators", IEEE Trans. Industrial Electronics 47(4), 2000,
//! for deterministic kHz control loops: `no_std`, no allocation, `f32` or
//! `f64`. Equation numbers in the documentation are the paper's; the theory
//! is written up in the repository's docs/theory.md.
//!
//! It estimates the lumped disturbance d in
//!
//! ```text
//! M(q) q̈ + C(q, q̇) q̇ + g(q) = τ + d          (1), the paper's J(θ) θ̈ + G(θ, θ̇) = T + d
//! ```
//!
//! from q, q̇ and the input τ alone. **d is what acts on the arm**: friction
//! opposes motion, so it enters as a negative d when q̇ > 0.
//!
//! ```
//! use nalgebra::Vector2;
//! use ndo_core::{Method, TwoLinkArm, TwoLinkObserver};
//!
//! let arm = TwoLinkArm::<f64>::default();
//! let mut obs = TwoLinkObserver::paper(arm, 50.0, 1e-3, Method::Foh)?;
//! let mut u = Vector2::zeros();
//! for k in 0..3 {
//!     let (theta, dtheta) = (Vector2::new(0.01 * k as f64, 0.0), Vector2::new(0.1, 0.0));
//!     let d_hat = obs.step(theta, dtheta, u)?; // d̂_k from u_{k−1}
//!     u = Vector2::new(0.2, 0.0) - d_hat;      // feed-forward, as in Fig. 7
//! }
//! # Ok::<(), ndo_core::Error>(())
//! ```
//!
//! The pieces:
//! - the model: the [`Arm`] trait (M, g, C q̇, Cᵀ q̇, inertia bounds), the
//!   paper's [`TwoLinkArm`] (eqs. 15, 20, 21), and the [`SerialArm`] of N
//!   revolute or prismatic joints with URDF's frames ([`Joint`], [`Body`],
//!   [`Transform`]) or a Denavit–Hartenberg table ([`DhRow`]);
//! - the observers: the [`DisturbanceObserver`] interface, the [`Observer`]
//!   that runs any [`Design`] under a [`Guard`] with a [`Health`] record, and
//!   Chen's observer ([`Chen`], eqs. 9–19) with four discretizations
//!   ([`Method`]); [`stability_limit`] answers the stability questions
//!   without building an observer;
//! - the dynamics as linear functions of the parameters, for identification:
//!   [`SerialArm::inverse_dynamics_regressor`] and
//!   [`SerialArm::momentum_regressor`] over [`InertialParameters`] (as
//!   [`Regressor`]s), and the same for the [`TwoLinkArm`];
//! - what only the paper's arm has: the [`Certificate`] of eqs. 17 and 23–29;
//! - contact monitoring on the residual τ_ext = d̂ + F(θ̇): [`JointFriction`],
//!   the [`ContactDetector`] and its [`ContactEvent`]s, and the
//!   [`ContactMonitor`] around any observer;
//! - velocity filters ([`Filter`], [`LowPass`]), and the [`BasicObserver`] (3) for reference.
//!
//! The closed-loop simulator, plant friction, reference trajectories and
//! metrics live in the `ndo-sim` crate.

#![cfg_attr(not(feature = "std"), no_std)]
#![forbid(unsafe_code)]

mod contact;
mod error;
mod filter;
mod model;
mod numerics;
mod observer;
mod scalar;
mod two_link;

pub use contact::{
    ContactDetector, ContactEvent, ContactMonitor, DetectorStep, JointFriction, MonitorStep,
};
pub use error::{Error, Num};
pub use filter::{
    Butterworth2, Filter, FilteredDifference, Identity, LowPass, LowPass1, LowPassSpec,
};
pub use model::{
    Arm, Axes, BODY_PARAMETER_NAMES, BODY_PARAMETERS, Body, Bounded, Damping, DhConvention, DhRow,
    InertiaBounds, InertialParameters, Joint, JointKind, JointLimits, RegionCertificate, Regressor,
    SerialArm, Transform,
};
pub use numerics::expm;
pub use observer::{
    BasicObserver, Chen, ChenObserver, ChenSample, ChenState, DEFAULT_SAMPLE_TIME, Design,
    DesignState, DisturbanceModel, DisturbanceObserver, FaultPolicy, Gain, Guard, Health,
    IntegratedTrackingKalman, IntegratedTrackingKalmanObserver, IntegratedTrackingKalmanState,
    Kalman, KalmanNoise, KalmanObserver, KalmanSample, KalmanState, LogRow, Method, Momentum,
    MomentumObserver, MomentumSample, MomentumState, Observer, ObserverState, PAPER_GAIN,
    PositionKalman, PositionKalmanObserver, PositionKalmanState, PositionSample, RowError, Sample,
    StabilityLimit, TrackedCovariance, TrackingKalman, TrackingKalmanObserver, TrackingKalmanState,
    UnknownMethod, Update, stability_limit,
};
pub use scalar::Scalar;
pub use two_link::{
    Certificate, LinkParameters, TwoLinkArm, design_gain, lyapunov, lyapunov_rate,
    lyapunov_rate_matrix,
};

/// The paper's observer on the two-link arm.
pub type TwoLinkObserver<T> = ChenObserver<T, TwoLinkArm<T>, 2>;

pub use nalgebra;
