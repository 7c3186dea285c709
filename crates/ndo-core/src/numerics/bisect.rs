//! Finding where a stable quantity starts to grow.

use crate::Scalar;

/// Marches x = step, 2·step, … (by repeated addition) until `grows(x)`;
/// returns the bracket (last x that did not grow, first that did), or `Err`
/// with the last x that did not grow once x passes `max`.
pub(crate) fn march<T: Scalar>(step: T, max: T, grows: impl Fn(T) -> bool) -> Result<(T, T), T> {
    let mut lo = T::zero();
    let mut hi = step;
    while !grows(hi) {
        lo = hi;
        hi += step;
        if hi > max {
            return Err(lo);
        }
    }
    Ok((lo, hi))
}

/// The largest x of a bracket [lo, hi] at which `grows` is still false, to
/// `iterations` halvings, given grows(lo) false and grows(hi) true.
pub(crate) fn last_stable<T: Scalar>(
    mut lo: T,
    mut hi: T,
    iterations: u32,
    grows: impl Fn(T) -> bool,
) -> T {
    for _ in 0..iterations {
        let mid = (lo + hi) * T::of(0.5);
        if grows(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    lo
}
