//! One Python class over every supported arm and joint count.
//!
//! The core is generic in the arm type and the number of joints N, fixed at
//! compile time; Python has one `Observer` class. [`AnyArm`] holds one
//! variant per supported (arm, N): the paper's two-link arm and serial chains
//! of 1 to [`MAX_JOINTS`] joints. [`AnyObserver`] holds one variant per
//! design (Chen's observer, the momentum observer, the Kalman filter with a
//! fixed gain, per configuration with either model, and measuring θ), each an [`OnArm`] over
//! the same arms. `with_observer!` / `with_arm!` run the same code on
//! whichever variant a value holds, with N as a constant, so that every
//! method is written once. The list of joint counts is written once too, in
//! the `dispatch!` invocation below, and the list of designs in
//! [`AnyObserver`].

use ndo_core::{
    ChenObserver, Design, DisturbanceModel, IntegratedTrackingKalmanObserver, KalmanObserver,
    MomentumObserver, Observer, PositionKalmanObserver, SerialArm, TrackingKalmanObserver,
    TwoLinkArm,
};

use crate::errors::{NdoResult, parameter};
use crate::observer::{ChenSettings, GainSpec, KalmanSettings, ObserverSettings};

/// Generates the enums, their dispatch macros and the conversions from one
/// list of (variant, joint count). `$d` is a literal `$`, passed in so that
/// the generated macros can have metavariables of their own.
macro_rules! dispatch {
    ($d:tt; $($variant:ident = $n:literal),+ $(,)?) => {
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

        /// One design on whichever arm: the type parameters are that design
        /// on each arm of [`AnyArm`], in its order.
        #[allow(clippy::large_enum_variant)]
        #[derive(Debug, Clone)]
        pub enum OnArm<TwoLink, $($variant),+> {
            /// On the two-link arm.
            TwoLink(TwoLink),
            $(
                #[doc = concat!("On a serial chain of ", stringify!($n), " joints.")]
                $variant($variant),
            )+
        }

        /// `on_every_arm!(Observer)`: the [`OnArm`] of the design whose
        /// guarded observer type is `Observer<f64, Arm, N>`.
        macro_rules! on_every_arm {
            ($d observer:ident) => {
                $crate::dispatch::OnArm<
                    $d observer<f64, TwoLinkArm<f64>, 2>,
                    $($d observer<f64, SerialArm<f64, $n>, $n>),+
                >
            };
        }

        /// `wrap_every_arm!(Design, Observer)`: `From` each arm's observer
        /// of that design into [`AnyObserver::Design`].
        macro_rules! wrap_every_arm {
            ($d design:ident, $d observer:ident) => {
                impl From<$d observer<f64, TwoLinkArm<f64>, 2>> for AnyObserver {
                    fn from(o: $d observer<f64, TwoLinkArm<f64>, 2>) -> Self {
                        AnyObserver::$d design(OnArm::TwoLink(o))
                    }
                }
                $(
                    impl From<$d observer<f64, SerialArm<f64, $n>, $n>> for AnyObserver {
                        fn from(o: $d observer<f64, SerialArm<f64, $n>, $n>) -> Self {
                            AnyObserver::$d design(OnArm::$variant(o))
                        }
                    }
                )+
            };
        }

        impl From<TwoLinkArm<f64>> for AnyArm {
            fn from(a: TwoLinkArm<f64>) -> Self {
                AnyArm::TwoLink(a)
            }
        }

        impl ArmVariant for TwoLinkArm<f64> {
            fn take(arm: AnyArm) -> Result<Self, AnyArm> {
                match arm {
                    AnyArm::TwoLink(a) => Ok(a),
                    other => Err(other),
                }
            }
        }

        $(
            impl From<SerialArm<f64, $n>> for AnyArm {
                fn from(a: SerialArm<f64, $n>) -> Self {
                    AnyArm::$variant(a)
                }
            }

            impl ArmVariant for SerialArm<f64, $n> {
                fn take(arm: AnyArm) -> Result<Self, AnyArm> {
                    match arm {
                        AnyArm::$variant(a) => Ok(a),
                        other => Err(other),
                    }
                }
            }
        )+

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

        /// `with_on_arm!(value, o, N => body)`: `body` with `o` bound to the
        /// observer inside `value` (an [`OnArm`], by value or reference) and
        /// `N` its joint count.
        macro_rules! with_on_arm {
            ($d value:expr, $d o:ident, $d n:ident => $d body:expr) => {
                match $d value {
                    $crate::dispatch::OnArm::TwoLink($d o) => {
                        #[allow(dead_code)]
                        const $d n: usize = 2;
                        $d body
                    }
                    $(
                        $crate::dispatch::OnArm::$variant($d o) => {
                            #[allow(dead_code)]
                            const $d n: usize = $n;
                            $d body
                        }
                    )+
                }
            };
        }
        pub(crate) use with_on_arm;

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
    Serial1 = 1,
    Serial2 = 2,
    Serial3 = 3,
    Serial4 = 4,
    Serial5 = 5,
    Serial6 = 6,
    Serial7 = 7,
);

/// An arm type that one variant of [`AnyArm`] holds.
// The Err of `take` hands the arm back by value, however large it is.
#[allow(clippy::result_large_err)]
pub trait ArmVariant: Sized {
    /// The arm inside `arm` if it holds this type, else `arm` back.
    fn take(arm: AnyArm) -> Result<Self, AnyArm>;
}

/// Every design on every arm.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum AnyObserver {
    /// Chen's observer.
    Chen(on_every_arm!(ChenObserver)),
    /// The momentum observer.
    Momentum(on_every_arm!(MomentumObserver)),
    /// The Kalman filter with its fixed gain.
    Kalman(on_every_arm!(KalmanObserver)),
    /// The Kalman filter per configuration, random walk.
    Tracking(on_every_arm!(TrackingKalmanObserver)),
    /// The Kalman filter per configuration, integrated random walk.
    IntegratedTracking(on_every_arm!(IntegratedTrackingKalmanObserver)),
    /// The Kalman filter measuring θ as well as θ̇.
    Position(on_every_arm!(PositionKalmanObserver)),
}

wrap_every_arm!(Chen, ChenObserver);
wrap_every_arm!(Momentum, MomentumObserver);
wrap_every_arm!(Kalman, KalmanObserver);
wrap_every_arm!(Tracking, TrackingKalmanObserver);
wrap_every_arm!(IntegratedTracking, IntegratedTrackingKalmanObserver);
wrap_every_arm!(Position, PositionKalmanObserver);

/// `with_observer!(value, o, N => body)`: `body` with `o` bound to the
/// observer inside `value` (an [`AnyObserver`], by value or reference) and
/// `N` its joint count.
macro_rules! with_observer {
    ($value:expr, $o:ident, $n:ident => $body:expr) => {
        match $value {
            $crate::dispatch::AnyObserver::Chen(x) => {
                $crate::dispatch::with_on_arm!(x, $o, $n => $body)
            }
            $crate::dispatch::AnyObserver::Momentum(x) => {
                $crate::dispatch::with_on_arm!(x, $o, $n => $body)
            }
            $crate::dispatch::AnyObserver::Kalman(x) => {
                $crate::dispatch::with_on_arm!(x, $o, $n => $body)
            }
            $crate::dispatch::AnyObserver::Tracking(x) => {
                $crate::dispatch::with_on_arm!(x, $o, $n => $body)
            }
            $crate::dispatch::AnyObserver::IntegratedTracking(x) => {
                $crate::dispatch::with_on_arm!(x, $o, $n => $body)
            }
            $crate::dispatch::AnyObserver::Position(x) => {
                $crate::dispatch::with_on_arm!(x, $o, $n => $body)
            }
        }
    };
}
pub(crate) use with_observer;

/// `with_design!(value, Design, o, N => body, otherwise)`: as
/// `with_observer!` for the one design `AnyObserver::Design`; `otherwise`
/// for any other.
macro_rules! with_design {
    ($value:expr, $design:ident, $o:ident, $n:ident => $body:expr, $otherwise:expr) => {
        match $value {
            $crate::dispatch::AnyObserver::$design(x) => {
                $crate::dispatch::with_on_arm!(x, $o, $n => $body)
            }
            #[allow(unreachable_patterns)]
            _ => $otherwise,
        }
    };
}
pub(crate) use with_design;

/// `with_same_arm!(arm, observer, a, o => body, otherwise)`: `body` with `a`
/// and `o` the arm and the observer, both by value, when the arm is of the
/// observer's arm type (the same variant of [`AnyArm`]), so that the body
/// runs on concrete types; `otherwise((arm, observer))` for any other pair.
macro_rules! with_same_arm {
    ($arm:expr, $observer:expr, $a:ident, $o:ident => $body:expr, $otherwise:expr) => {{
        let arm: $crate::dispatch::AnyArm = $arm;
        $crate::dispatch::with_observer!($observer, $o, N => {
            match $crate::dispatch::arm_like(arm, &$o) {
                Ok($a) => $body,
                Err(arm) => ($otherwise)((arm, $crate::dispatch::AnyObserver::from($o))),
            }
        })
    }};
}
pub(crate) use with_same_arm;

/// `arm` as the arm type of `observer`, or `arm` back if it holds another.
#[allow(clippy::result_large_err)]
pub fn arm_like<D: Design<f64, N>, const N: usize>(
    arm: AnyArm,
    _observer: &Observer<f64, D, N>,
) -> Result<D::Arm, AnyArm>
where
    D::Arm: ArmVariant,
{
    ArmVariant::take(arm)
}

/// Builds the serial chain of whatever length the parts have:
/// `build::<N>()` for the matching N.
pub trait SerialBuilder {
    /// The chain for N joints.
    fn build<const N: usize>(&self) -> NdoResult<SerialArm<f64, N>>;
}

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

    /// The arm, as Python sees it.
    // The two-link arm is Copy, a serial chain is not; one body serves both.
    #[allow(clippy::clone_on_copy)]
    pub fn arm(&self) -> AnyArm {
        with_observer!(self, o, N => AnyArm::from(o.arm().clone()))
    }

    /// Which observer it is: "chen", "momentum" or "kalman".
    pub fn kind(&self) -> &'static str {
        match self {
            AnyObserver::Chen(_) => "chen",
            AnyObserver::Momentum(_) => "momentum",
            AnyObserver::Kalman(_)
            | AnyObserver::Tracking(_)
            | AnyObserver::IntegratedTracking(_)
            | AnyObserver::Position(_) => "kalman",
        }
    }

    /// How it is discretized: Chen's method ("foh", "zoh", "rk4", "euler"),
    /// or "exact" for the momentum observer and the Kalman filters (their
    /// only form).
    pub fn method_name(&self) -> &'static str {
        with_design!(self, Chen, o, N => o.method().name(), "exact")
    }

    /// Chen's observer on `arm` with `settings`.
    pub fn chen(arm: AnyArm, settings: &ChenSettings<'_, '_>) -> NdoResult<Self> {
        let two_link = matches!(arm, AnyArm::TwoLink(_));
        with_arm!(arm, a, N => Ok(settings.build(a, two_link)?.into()))
    }

    /// The momentum observer on `arm` at rate `c` with `settings`.
    pub fn momentum(
        arm: AnyArm,
        c: &GainSpec,
        settings: &ObserverSettings<'_, '_>,
    ) -> NdoResult<Self> {
        with_arm!(arm, a, N => Ok(settings.momentum(a, c)?.into()))
    }

    /// The Kalman filter on `arm` with `kalman` and `settings`: measuring θ
    /// too when it has a position noise, else per configuration or with its
    /// fixed gain.
    pub fn kalman(
        arm: AnyArm,
        kalman: &KalmanSettings<'_, '_>,
        settings: &ObserverSettings<'_, '_>,
    ) -> NdoResult<Self> {
        let integrated = kalman.model == DisturbanceModel::IntegratedRandomWalk;
        with_arm!(arm, a, N => Ok(match (kalman.position_noise, kalman.per_configuration) {
            (Some(q), _) => settings.position_kalman(a, kalman, q)?.into(),
            (None, true) if integrated => {
                let o: IntegratedTrackingKalmanObserver<f64, _, N> =
                    settings.tracking_kalman(a, kalman)?;
                o.into()
            }
            (None, true) => {
                let o: TrackingKalmanObserver<f64, _, N> = settings.tracking_kalman(a, kalman)?;
                o.into()
            }
            (None, false) => settings.kalman(a, kalman)?.into(),
        }))
    }
}
