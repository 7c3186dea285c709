//! Disturbance observers: the interface they share, the guard every one runs
//! under, and the designs (Chen's observer, the momentum observer, the
//! disturbance Kalman filter, and the basic observer (3) for reference).

mod basic;
mod chen;
mod design;
mod disturbance_observer;
mod gain;
mod guard;
mod guarded;
mod health;
mod kalman;
mod log;
mod method;
mod momentum;
mod position_kalman;
mod stability;
mod tracking_kalman;

pub use basic::BasicObserver;
pub use chen::{Chen, ChenObserver, ChenSample, ChenState, DEFAULT_SAMPLE_TIME, PAPER_GAIN};
pub use design::{Design, DesignState, Sample, Update};
pub use disturbance_observer::DisturbanceObserver;
pub use gain::Gain;
pub use guard::{FaultPolicy, Guard};
pub use guarded::{Observer, ObserverState};
pub use health::Health;
pub use kalman::{
    DisturbanceModel, Kalman, KalmanNoise, KalmanObserver, KalmanSample, KalmanState,
};
pub use log::{LogRow, RowError};
pub use method::{Method, UnknownMethod};
pub use momentum::{Momentum, MomentumObserver, MomentumSample, MomentumState};
pub use position_kalman::{
    PositionKalman, PositionKalmanObserver, PositionKalmanState, PositionSample,
};
pub use stability::{StabilityLimit, stability_limit};
pub use tracking_kalman::{
    IntegratedTrackingKalman, IntegratedTrackingKalmanObserver, IntegratedTrackingKalmanState,
    TrackedCovariance, TrackingKalman, TrackingKalmanObserver, TrackingKalmanState,
};
