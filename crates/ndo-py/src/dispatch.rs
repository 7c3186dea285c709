//! One Python class over every supported arm and joint count.
//!
//! The core is generic in the arm type and the number of joints N, fixed at
//! compile time; Python has one `Observer` class. [`AnyArm`] and
//! [`AnyObserver`] hold one variant per supported (arm, N): the paper's
//! two-link arm and serial chains of 1 to [`MAX_JOINTS`] joints, and for
//! observers one per design (Chen's, the momentum observer, the Kalman
//! filter, and the Kalman filter per configuration for each model of d) on
//! each.
//! `with_observer!` / `with_arm!`
//! run the same code on whichever variant a value holds, with N as a
//! constant, so that every method is written once. The list of joint counts
//! is written once too, in the `dispatch!` invocation below.

use ndo_core::{
    ChenObserver, DisturbanceModel, IntegratedTrackingKalmanObserver, KalmanObserver,
    MomentumObserver, SerialArm, TrackingKalmanObserver, TwoLinkArm,
};

use crate::errors::{NdoResult, parameter};
use crate::observer::{ChenSettings, GainSpec, KalmanSettings, ObserverSettings};

/// Generates the enums, their dispatch macros and the constructors from one
/// list of (variant, joint count). `$d` is a literal `$`, passed in so that
/// the generated macros can have metavariables of their own.
macro_rules! dispatch {
    ($d:tt; $($variant:ident / $momentum:ident / $kalman:ident / $tracking:ident / $integrated:ident = $n:literal),+ $(,)?) => {
        /// The most joints a Python arm may have.
        pub const MAX_JOINTS: usize = { let mut m = 0; $(if $n > m { m = $n; })+ m };

        /// An arm from Python: the paper's two-link arm or a serial chain.
        // Unboxed on purpose: the step reaches the arm without an indirection;
        // a value lives once per Python object, so its size does not matter.
        #[allow(clippy::large_enum_variant)]
        #[derive(Debug, Clone, PartialEq)]
        pub enum AnyArm {
            /// The two-link planar arm (eq. 15).
            TwoLink(TwoLinkArm<f64>),
            $(
                #[doc = concat!("A serial chain of ", stringify!($n), " joints.")]
                $variant(SerialArm<f64, $n>),
            )+
        }

        /// Chen's observer, the momentum observer or the Kalman filter on any
        /// [`AnyArm`].
        #[allow(clippy::large_enum_variant)]
        #[derive(Debug, Clone)]
        pub enum AnyObserver {
            /// Chen's, on the two-link arm.
            TwoLink(ChenObserver<f64, TwoLinkArm<f64>, 2>),
            $(
                #[doc = concat!("Chen's, on a serial chain of ", stringify!($n), " joints.")]
                $variant(ChenObserver<f64, SerialArm<f64, $n>, $n>),
            )+
            /// The momentum observer, on the two-link arm.
            MomentumTwoLink(MomentumObserver<f64, TwoLinkArm<f64>, 2>),
            $(
                #[doc = concat!("The momentum observer, on a serial chain of ", stringify!($n), " joints.")]
                $momentum(MomentumObserver<f64, SerialArm<f64, $n>, $n>),
            )+
            /// The Kalman filter, on the two-link arm.
            KalmanTwoLink(KalmanObserver<f64, TwoLinkArm<f64>, 2>),
            $(
                #[doc = concat!("The Kalman filter, on a serial chain of ", stringify!($n), " joints.")]
                $kalman(KalmanObserver<f64, SerialArm<f64, $n>, $n>),
            )+
            /// The Kalman filter per configuration, on the two-link arm.
            TrackingTwoLink(TrackingKalmanObserver<f64, TwoLinkArm<f64>, 2>),
            $(
                #[doc = concat!("The Kalman filter per configuration, on a serial chain of ", stringify!($n), " joints.")]
                $tracking(TrackingKalmanObserver<f64, SerialArm<f64, $n>, $n>),
            )+
            /// The Kalman filter per configuration of the integrated random
            /// walk, on the two-link arm.
            IntegratedTrackingTwoLink(IntegratedTrackingKalmanObserver<f64, TwoLinkArm<f64>, 2>),
            $(
                #[doc = concat!("The Kalman filter per configuration of the integrated random walk, on a serial chain of ", stringify!($n), " joints.")]
                $integrated(IntegratedTrackingKalmanObserver<f64, SerialArm<f64, $n>, $n>),
            )+
        }

        /// `with_arm!(value, a, N => body)`: `body` with `a` bound to the arm
        /// inside `value` (an [`AnyArm`], by value or reference) and `N` its
        /// joint count.
        macro_rules! with_arm {
            ($d value:expr, $d a:ident, $d n:ident => $d body:expr) => {
                match $d value {
                    $crate::dispatch::AnyArm::TwoLink($d a) => {
                        #[allow(dead_code)]
                        const $d n: usize = 2;
                        $d body
                    }
                    $(
                        $crate::dispatch::AnyArm::$variant($d a) => {
                            #[allow(dead_code)]
                            const $d n: usize = $n;
                            $d body
                        }
                    )+
                }
            };
        }
        pub(crate) use with_arm;

        /// `with_serial!(value, a, N => body, otherwise)`: as `with_arm!` for
        /// the serial chains; `otherwise` for any other arm.
        macro_rules! with_serial {
            ($d value:expr, $d a:ident, $d n:ident => $d body:expr, $d otherwise:expr) => {
                match $d value {
                    $(
                        $crate::dispatch::AnyArm::$variant($d a) => {
                            #[allow(dead_code)]
                            const $d n: usize = $n;
                            $d body
                        }
                    )+
                    _ => $d otherwise,
                }
            };
        }
        pub(crate) use with_serial;

        /// `with_joints!(count, N => body, otherwise)`: `body` with the
        /// constant `N` equal to the run-time joint count `count`, for every
        /// supported count; `otherwise` for any other.
        macro_rules! with_joints {
            ($d count:expr, $d n:ident => $d body:expr, $d otherwise:expr) => {
                match $d count {
                    $(
                        $n => {
                            #[allow(dead_code)]
                            const $d n: usize = $n;
                            $d body
                        }
                    )+
                    _ => $d otherwise,
                }
            };
        }
        pub(crate) use with_joints;

        /// `with_same_arm!(arm, observer, a, o => body, otherwise)`: `body`
        /// with `a` and `o` bound to the arm and the observer when both hold
        /// the same variant (the same arm type and joint count), so that the
        /// body runs on concrete types; `otherwise` for any other pair.
        macro_rules! with_same_arm {
            ($d arm:expr, $d observer:expr, $d a:ident, $d o:ident => $d body:expr, $d otherwise:expr) => {
                match ($d arm, $d observer) {
                    (
                        $crate::dispatch::AnyArm::TwoLink($d a),
                        $crate::dispatch::AnyObserver::TwoLink($d o),
                    ) => $d body,
                    $(
                        (
                            $crate::dispatch::AnyArm::$variant($d a),
                            $crate::dispatch::AnyObserver::$variant($d o),
                        ) => $d body,
                    )+
                    (
                        $crate::dispatch::AnyArm::TwoLink($d a),
                        $crate::dispatch::AnyObserver::MomentumTwoLink($d o),
                    ) => $d body,
                    $(
                        (
                            $crate::dispatch::AnyArm::$variant($d a),
                            $crate::dispatch::AnyObserver::$momentum($d o),
                        ) => $d body,
                    )+
                    (
                        $crate::dispatch::AnyArm::TwoLink($d a),
                        $crate::dispatch::AnyObserver::KalmanTwoLink($d o),
                    ) => $d body,
                    $(
                        (
                            $crate::dispatch::AnyArm::$variant($d a),
                            $crate::dispatch::AnyObserver::$kalman($d o),
                        ) => $d body,
                    )+
                    (
                        $crate::dispatch::AnyArm::TwoLink($d a),
                        $crate::dispatch::AnyObserver::TrackingTwoLink($d o),
                    ) => $d body,
                    $(
                        (
                            $crate::dispatch::AnyArm::$variant($d a),
                            $crate::dispatch::AnyObserver::$tracking($d o),
                        ) => $d body,
                    )+
                    (
                        $crate::dispatch::AnyArm::TwoLink($d a),
                        $crate::dispatch::AnyObserver::IntegratedTrackingTwoLink($d o),
                    ) => $d body,
                    $(
                        (
                            $crate::dispatch::AnyArm::$variant($d a),
                            $crate::dispatch::AnyObserver::$integrated($d o),
                        ) => $d body,
                    )+
                    ($d a, $d o) => $d otherwise(($d a, $d o)),
                }
            };
        }
        pub(crate) use with_same_arm;

        /// `with_observer!(value, o, N => body)`: `body` with `o` bound to
        /// the observer inside `value` (an [`AnyObserver`], by value or
        /// reference) and `N` its joint count.
        macro_rules! with_observer {
            ($d value:expr, $d o:ident, $d n:ident => $d body:expr) => {
                match $d value {
                    $crate::dispatch::AnyObserver::TwoLink($d o) => {
                        #[allow(dead_code)]
                        const $d n: usize = 2;
                        $d body
                    }
                    $(
                        $crate::dispatch::AnyObserver::$variant($d o) => {
                            #[allow(dead_code)]
                            const $d n: usize = $n;
                            $d body
                        }
                    )+
                    $crate::dispatch::AnyObserver::MomentumTwoLink($d o) => {
                        #[allow(dead_code)]
                        const $d n: usize = 2;
                        $d body
                    }
                    $(
                        $crate::dispatch::AnyObserver::$momentum($d o) => {
                            #[allow(dead_code)]
                            const $d n: usize = $n;
                            $d body
                        }
                    )+
                    $crate::dispatch::AnyObserver::KalmanTwoLink($d o) => {
                        #[allow(dead_code)]
                        const $d n: usize = 2;
                        $d body
                    }
                    $(
                        $crate::dispatch::AnyObserver::$kalman($d o) => {
                            #[allow(dead_code)]
                            const $d n: usize = $n;
                            $d body
                        }
                    )+
                    $crate::dispatch::AnyObserver::TrackingTwoLink($d o) => {
                        #[allow(dead_code)]
                        const $d n: usize = 2;
                        $d body
                    }
                    $(
                        $crate::dispatch::AnyObserver::$tracking($d o) => {
                            #[allow(dead_code)]
                            const $d n: usize = $n;
                            $d body
                        }
                    )+
                    $crate::dispatch::AnyObserver::IntegratedTrackingTwoLink($d o) => {
                        #[allow(dead_code)]
                        const $d n: usize = 2;
                        $d body
                    }
                    $(
                        $crate::dispatch::AnyObserver::$integrated($d o) => {
                            #[allow(dead_code)]
                            const $d n: usize = $n;
                            $d body
                        }
                    )+
                }
            };
        }
        pub(crate) use with_observer;

        /// `with_chen!(value, o, N => body, otherwise)`: as `with_observer!`
        /// for Chen's observer; `otherwise` for any other design.
        macro_rules! with_chen {
            ($d value:expr, $d o:ident, $d n:ident => $d body:expr, $d otherwise:expr) => {
                match $d value {
                    $crate::dispatch::AnyObserver::TwoLink($d o) => {
                        #[allow(dead_code)]
                        const $d n: usize = 2;
                        $d body
                    }
                    $(
                        $crate::dispatch::AnyObserver::$variant($d o) => {
                            #[allow(dead_code)]
                            const $d n: usize = $n;
                            $d body
                        }
                    )+
                    _ => $d otherwise,
                }
            };
        }
        pub(crate) use with_chen;

        /// `with_kalman!(value, o, N => body, otherwise)`: as `with_observer!`
        /// for the Kalman filter; `otherwise` for any other design.
        macro_rules! with_kalman {
            ($d value:expr, $d o:ident, $d n:ident => $d body:expr, $d otherwise:expr) => {
                match $d value {
                    $crate::dispatch::AnyObserver::KalmanTwoLink($d o) => {
                        #[allow(dead_code)]
                        const $d n: usize = 2;
                        $d body
                    }
                    $(
                        $crate::dispatch::AnyObserver::$kalman($d o) => {
                            #[allow(dead_code)]
                            const $d n: usize = $n;
                            $d body
                        }
                    )+
                    _ => $d otherwise,
                }
            };
        }
        pub(crate) use with_kalman;

        /// `with_tracking!(value, o, N => body, otherwise)`: as `with_observer!`
        /// for the Kalman filter per configuration, of either model;
        /// `otherwise` for any other.
        macro_rules! with_tracking {
            ($d value:expr, $d o:ident, $d n:ident => $d body:expr, $d otherwise:expr) => {
                match $d value {
                    $crate::dispatch::AnyObserver::TrackingTwoLink($d o) => {
                        #[allow(dead_code)]
                        const $d n: usize = 2;
                        $d body
                    }
                    $(
                        $crate::dispatch::AnyObserver::$tracking($d o) => {
                            #[allow(dead_code)]
                            const $d n: usize = $n;
                            $d body
                        }
                    )+
                    $crate::dispatch::AnyObserver::IntegratedTrackingTwoLink($d o) => {
                        #[allow(dead_code)]
                        const $d n: usize = 2;
                        $d body
                    }
                    $(
                        $crate::dispatch::AnyObserver::$integrated($d o) => {
                            #[allow(dead_code)]
                            const $d n: usize = $n;
                            $d body
                        }
                    )+
                    _ => $d otherwise,
                }
            };
        }
        pub(crate) use with_tracking;

        impl AnyObserver {
            /// The arm, as Python sees it.
            pub fn arm(&self) -> AnyArm {
                match self {
                    AnyObserver::TwoLink(o) => AnyArm::TwoLink(*o.arm()),
                    $(AnyObserver::$variant(o) => AnyArm::$variant(o.arm().clone()),)+
                    AnyObserver::MomentumTwoLink(o) => AnyArm::TwoLink(*o.arm()),
                    $(AnyObserver::$momentum(o) => AnyArm::$variant(o.arm().clone()),)+
                    AnyObserver::KalmanTwoLink(o) => AnyArm::TwoLink(*o.arm()),
                    $(AnyObserver::$kalman(o) => AnyArm::$variant(o.arm().clone()),)+
                    AnyObserver::TrackingTwoLink(o) => AnyArm::TwoLink(*o.arm()),
                    $(AnyObserver::$tracking(o) => AnyArm::$variant(o.arm().clone()),)+
                    AnyObserver::IntegratedTrackingTwoLink(o) => AnyArm::TwoLink(*o.arm()),
                    $(AnyObserver::$integrated(o) => AnyArm::$variant(o.arm().clone()),)+
                }
            }

            /// Chen's observer on `arm` with `settings`.
            pub fn chen(arm: AnyArm, settings: &ChenSettings<'_, '_>) -> NdoResult<Self> {
                Ok(match arm {
                    AnyArm::TwoLink(a) => AnyObserver::TwoLink(settings.build(a, true)?),
                    $(AnyArm::$variant(a) => AnyObserver::$variant(settings.build(a, false)?),)+
                })
            }

            /// The momentum observer on `arm` at rate `c` with `settings`.
            pub fn momentum(arm: AnyArm, c: &GainSpec, settings: &ObserverSettings<'_, '_>) -> NdoResult<Self> {
                Ok(match arm {
                    AnyArm::TwoLink(a) => AnyObserver::MomentumTwoLink(settings.momentum(a, c)?),
                    $(AnyArm::$variant(a) => AnyObserver::$momentum(settings.momentum(a, c)?),)+
                })
            }

            /// The Kalman filter on `arm` with `kalman` and `settings`.
            pub fn kalman(
                arm: AnyArm,
                kalman: &KalmanSettings<'_, '_>,
                settings: &ObserverSettings<'_, '_>,
            ) -> NdoResult<Self> {
                // The filter per configuration is a type per model of d, so
                // that the random walk's state holds only its own blocks.
                let integrated = kalman.model == DisturbanceModel::IntegratedRandomWalk;
                Ok(match (arm, kalman.per_configuration, integrated) {
                    (AnyArm::TwoLink(a), false, _) => AnyObserver::KalmanTwoLink(settings.kalman(a, kalman)?),
                    (AnyArm::TwoLink(a), true, false) => AnyObserver::TrackingTwoLink(settings.tracking_kalman(a, kalman)?),
                    (AnyArm::TwoLink(a), true, true) => AnyObserver::IntegratedTrackingTwoLink(settings.tracking_kalman(a, kalman)?),
                    $(
                        (AnyArm::$variant(a), false, _) => AnyObserver::$kalman(settings.kalman(a, kalman)?),
                        (AnyArm::$variant(a), true, false) => AnyObserver::$tracking(settings.tracking_kalman(a, kalman)?),
                        (AnyArm::$variant(a), true, true) => AnyObserver::$integrated(settings.tracking_kalman(a, kalman)?),
                    )+
                })
            }
        }

        /// Builds the serial chain of whatever length the parts have:
        /// `build::<N>()` for the matching N.
        pub trait SerialBuilder {
            /// The chain for N joints.
            fn build<const N: usize>(&self) -> NdoResult<SerialArm<f64, N>>;
        }

        impl AnyArm {
            /// A serial chain of `dof` joints from `parts`.
            pub fn serial(dof: usize, parts: &impl SerialBuilder) -> NdoResult<Self> {
                match dof {
                    $($n => Ok(AnyArm::$variant(parts.build::<$n>()?)),)+
                    _ => Err(parameter(
                        "joints",
                        format!(
                            "a serial arm has 1 to {MAX_JOINTS} joints here, got {dof}"
                        ),
                    )
                    .into()),
                }
            }
        }
    };
}

dispatch!($;
    Serial1 / MomentumSerial1 / KalmanSerial1 / TrackingSerial1 / IntegratedTrackingSerial1 = 1,
    Serial2 / MomentumSerial2 / KalmanSerial2 / TrackingSerial2 / IntegratedTrackingSerial2 = 2,
    Serial3 / MomentumSerial3 / KalmanSerial3 / TrackingSerial3 / IntegratedTrackingSerial3 = 3,
    Serial4 / MomentumSerial4 / KalmanSerial4 / TrackingSerial4 / IntegratedTrackingSerial4 = 4,
    Serial5 / MomentumSerial5 / KalmanSerial5 / TrackingSerial5 / IntegratedTrackingSerial5 = 5,
    Serial6 / MomentumSerial6 / KalmanSerial6 / TrackingSerial6 / IntegratedTrackingSerial6 = 6,
    Serial7 / MomentumSerial7 / KalmanSerial7 / TrackingSerial7 / IntegratedTrackingSerial7 = 7,
);

impl AnyArm {
    /// The number of joints.
    pub fn dof(&self) -> usize {
        with_arm!(self, _a, N => N)
    }
}

impl AnyObserver {
    /// The number of joints.
    pub fn dof(&self) -> usize {
        with_observer!(self, _o, N => N)
    }

    /// Which observer it is: "chen", "momentum" or "kalman".
    pub fn kind(&self) -> &'static str {
        with_chen!(
            self,
            _o,
            N => "chen",
            with_kalman!(
                self,
                _o,
                N => "kalman",
                with_tracking!(self, _o, N => "kalman", "momentum")
            )
        )
    }

    /// How it is discretized: Chen's method ("foh", "zoh", "rk4", "euler"),
    /// or "exact" for the momentum observer and the Kalman filter (their
    /// only form).
    pub fn method_name(&self) -> &'static str {
        with_chen!(self, o, N => o.method().name(), "exact")
    }
}
