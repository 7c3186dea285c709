//! Shared helpers for the integration tests.
#![allow(dead_code)]

use ndo_core::nalgebra::Vector2;

pub fn v(a: f64, b: f64) -> Vector2<f64> {
    Vector2::new(a, b)
}
