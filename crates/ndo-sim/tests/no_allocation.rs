//! A closed loop allocates nothing: a counting global allocator wraps the
//! system one for this whole test binary, counting per thread.

use ndo_core::nalgebra::Vector2;
use ndo_core::{LowPassSpec, Method};
use ndo_sim::{FourierSeries, Reference, SimConfig, Waveform, paper_closed_loop_with};

use ndo_alloc_count::allocations_of;

ndo_alloc_count::install!();

#[test]
fn closed_loops_do_not_allocate() {
    // A 1e4-sample closed loop with noise, a velocity filter and
    // compensation (c = 1, as in the paper's experiment), results handed to
    // a callback.
    let mut config = SimConfig::paper();
    config.duration = 10.0;
    config.compensation = true;
    config.velocity_noise = Vector2::new(0.01, 0.01);
    config.velocity_filter = LowPassSpec::Butterworth(100.0);
    let mut sim = paper_closed_loop_with(1.0, Method::Foh, config).unwrap();
    assert_eq!(sim.sample_count(), 10_000);
    let mut samples = 0usize;
    let n = allocations_of(|| {
        sim.run(|_| samples += 1).unwrap();
    });
    assert_eq!(samples, 10_000);
    assert_eq!(n, 0, "closed loop: {n} allocations");
}

#[test]
fn an_excitation_reference_does_not_allocate() {
    // Building the series and sampling it along a whole run: its
    // coefficients live in fixed arrays inside the Copy waveform.
    let n = allocations_of(|| {
        let series = FourierSeries::new(4.0, 0.1, &[0.3, -0.5, 0.2], &[0.1, 0.2, -0.1]).unwrap();
        let reference = Reference::new([Waveform::Fourier(series); 2]).unwrap();
        let mut config = SimConfig::paper();
        config.duration = 2.0;
        config.reference = reference;
        let mut sim = paper_closed_loop_with(50.0, Method::Foh, config).unwrap();
        sim.run(|_| {}).unwrap();
    });
    assert_eq!(n, 0, "closed loop along a Fourier series: {n} allocations");
}
