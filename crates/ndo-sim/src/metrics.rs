//! Error metrics of a recorded run, the ones the paper's figures are judged
//! by. They read samples through accessors, so they work on any storage
//! (records, numpy columns) without allocating.

use ndo_core::nalgebra::SVector;

use ndo_core::Scalar;

/// RMS and peak of a per-joint error over a set of samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorSummary<T: Scalar, const N: usize> {
    /// Root mean square per joint.
    pub rms: SVector<T, N>,
    /// Largest absolute value per joint.
    pub peak: SVector<T, N>,
    /// How many samples were summarised.
    pub samples: usize,
}

/// RMS and peak of `truth(k) − estimate(k)` over the samples k < `len` with
/// `time(k) ≥ t0` (the estimate's start-up transient is excluded that way).
/// Zero samples give zeros.
pub fn estimate_error<T: Scalar, const N: usize>(
    len: usize,
    t0: T,
    time: impl Fn(usize) -> T,
    truth: impl Fn(usize) -> SVector<T, N>,
    estimate: impl Fn(usize) -> SVector<T, N>,
) -> ErrorSummary<T, N> {
    let mut sum = SVector::<T, N>::zeros();
    let mut peak = SVector::<T, N>::zeros();
    let mut samples = 0usize;
    for k in (0..len).filter(|&k| time(k) >= t0) {
        let e = truth(k) - estimate(k);
        sum += e.component_mul(&e);
        peak = peak.zip_map(&e, |p, x| if x.abs() > p { x.abs() } else { p });
        samples += 1;
    }
    let rms = if samples == 0 {
        sum
    } else {
        (sum / T::of(samples as f64)).map(|x| x.sqrt())
    };
    ErrorSummary { rms, peak, samples }
}

/// Largest |x(k)| per joint over k < `len`.
pub fn peak_abs<T: Scalar, const N: usize>(
    len: usize,
    x: impl Fn(usize) -> SVector<T, N>,
) -> SVector<T, N> {
    (0..len).fold(SVector::zeros(), |p, k| {
        p.zip_map(&x(k), |p, v| if v.abs() > p { v.abs() } else { p })
    })
}

/// Steady-state position error of a step-like reference, per joint: the RMS
/// of `reference − actual` over the final quarter of every interval in which
/// that joint's reference is constant. The last interval, cut short by the
/// end of the record, does not count; a joint with no finished interval
/// gets NaN.
pub fn steady_state_error<T: Scalar, const N: usize>(
    len: usize,
    reference: impl Fn(usize) -> SVector<T, N>,
    actual: impl Fn(usize) -> SVector<T, N>,
) -> SVector<T, N> {
    let mut out = SVector::<T, N>::zeros();
    for i in 0..N {
        let mut sum = T::zero();
        let mut n = 0usize;
        let mut start = 0;
        while start < len {
            let level = reference(start)[i];
            let mut end = start + 1;
            while end < len && reference(end)[i] == level {
                end += 1;
            }
            if end < len {
                for k in start + (end - start) * 3 / 4..end {
                    let e = reference(k)[i] - actual(k)[i];
                    sum += e * e;
                    n += 1;
                }
            }
            start = end;
        }
        out[i] = if n == 0 {
            T::of(f64::NAN)
        } else {
            (sum / T::of(n as f64)).sqrt()
        };
    }
    out
}
