//! One Python class over every supported arm and joint count.
//!
//! The core is generic in the arm type and the number of joints N, fixed at
//! compile time; Python has one `Observer` class. [`AnyArm`] and
//! [`AnyObserver`] hold one variant per supported (arm, N), and
//! [`with_observer!`](crate::with_observer) / [`with_arm!`](crate::with_arm)
//! run the same code on whichever variant a value holds, with N as a
//! constant, so that every method is written once.

use ndo_core::{ChenObserver, TwoLinkArm};

use crate::errors::NdoResult;
use crate::observer::ChenSettings;

/// An arm from Python: the paper's two-link arm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AnyArm {
    /// The two-link planar arm (eq. 15).
    TwoLink(TwoLinkArm<f64>),
}

/// Chen's observer on any [`AnyArm`].
#[derive(Debug, Clone)]
pub enum AnyObserver {
    /// On the two-link arm.
    TwoLink(ChenObserver<f64, TwoLinkArm<f64>, 2>),
}

/// `with_arm!(value, a, N => body)`: `body` with `a` bound to the arm inside
/// `value` (an [`AnyArm`], by value or reference) and `N` its joint count.
#[macro_export]
macro_rules! with_arm {
    ($value:expr, $a:ident, $n:ident => $body:expr) => {
        match $value {
            $crate::dispatch::AnyArm::TwoLink($a) => {
                #[allow(dead_code)]
                const $n: usize = 2;
                $body
            }
        }
    };
}

/// `with_observer!(value, o, N => body)`: `body` with `o` bound to the
/// observer inside `value` (an [`AnyObserver`], by value or reference) and
/// `N` its joint count.
#[macro_export]
macro_rules! with_observer {
    ($value:expr, $o:ident, $n:ident => $body:expr) => {
        match $value {
            $crate::dispatch::AnyObserver::TwoLink($o) => {
                #[allow(dead_code)]
                const $n: usize = 2;
                $body
            }
        }
    };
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
    pub fn arm(&self) -> AnyArm {
        match self {
            AnyObserver::TwoLink(o) => AnyArm::TwoLink(*o.arm()),
        }
    }

    /// Chen's observer on `arm` with `settings`.
    pub fn chen(arm: AnyArm, settings: &ChenSettings<'_, '_>) -> NdoResult<Self> {
        Ok(match arm {
            AnyArm::TwoLink(a) => AnyObserver::TwoLink(settings.build(a, true)?),
        })
    }
}
