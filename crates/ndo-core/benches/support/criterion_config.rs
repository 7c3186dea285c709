//! The measurement settings every criterion benchmark of ndo uses (ndo-core's
//! and ndo-sim's), so that their numbers are taken alike: half a second of
//! warm-up, two seconds of measurement per benchmark, no plots (the numbers
//! land in target/criterion). A group may lengthen its own measurement.

use std::time::Duration;

use criterion::Criterion;

/// The shared [`Criterion`] settings.
pub fn config() -> Criterion {
    Criterion::default()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
        .without_plots()
}
