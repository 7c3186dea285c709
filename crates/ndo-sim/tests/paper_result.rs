//! The paper's simulation result (Section IV-B, Figs. 5–6) and the
//! compensation result (Fig. 8), on the default arm.

mod common;

use common::{EstimateError, paper_run, steady_state_error};
use ndo_core::Method;

#[test]
fn foh_tracks_friction_within_five_percent_of_peak() {
    let run = paper_run(Method::Foh, false).unwrap();
    let err = EstimateError::of(&run, 0.5);
    let rel = err.relative_rms();
    println!(
        "foh relative RMS error: {rel:?}, peak friction {:?}",
        err.peak_friction
    );
    for (link, r) in rel.iter().enumerate() {
        assert!(
            *r < 0.05,
            "link {}: RMS error {r:.4} of peak friction",
            link + 1
        );
    }
    // The friction really does vary: each link's reversals drive it through
    // both Coulomb levels, so the estimate has something to track.
    assert!(err.peak_friction[0] > 0.0541 && err.peak_friction[1] > 0.0176);
}

#[test]
fn zoh_is_far_worse_than_foh() {
    let foh = EstimateError::of(&paper_run(Method::Foh, false).unwrap(), 0.5);
    let zoh = EstimateError::of(&paper_run(Method::Zoh, false).unwrap(), 0.5);
    let ratio = [zoh.rms[0] / foh.rms[0], zoh.rms[1] / foh.rms[1]];
    println!("zoh/foh RMS error ratio: {ratio:?}");
    // Observed about 120 (link 1) and 1060 (link 2); assert with margin.
    assert!(ratio[0] > 50.0, "link 1 ratio {}", ratio[0]);
    assert!(ratio[1] > 300.0, "link 2 ratio {}", ratio[1]);
}

#[test]
fn feed_forward_removes_the_steady_state_error() {
    let without = steady_state_error(&paper_run(Method::Foh, false).unwrap());
    let with = steady_state_error(&paper_run(Method::Foh, true).unwrap());
    let ratio = [without[0] / with[0], without[1] / with[1]];
    println!("steady-state error without {without:?}, with {with:?}, ratio {ratio:?}");
    for (link, r) in ratio.iter().enumerate() {
        assert!(*r >= 50.0, "link {}: only {r:.1}x smaller", link + 1);
    }
    // Without compensation the error is the stiction dead band, z/(J Kp):
    // millirad, not a numerical artefact.
    assert!(without[0] > 1e-3 && without[1] > 1e-3);
}

#[test]
fn estimate_with_compensation_still_tracks() {
    let err = EstimateError::of(&paper_run(Method::Foh, true).unwrap(), 0.5);
    for r in err.relative_rms() {
        assert!(r < 0.05, "{r}");
    }
}
