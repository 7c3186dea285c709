//! The paper's closed loop (Section IV) on the default arm: prints the
//! friction estimate's error per link, with and without feed-forward
//! compensation, for each discretization.
//!
//! `cargo run --release --example paper`

use ndo_core::Method;
use ndo_sim::{estimate_error, peak_abs, steady_state_error};

// The recorded run the tests check (`paper_run`), so that the example
// prints what they assert on.
#[path = "../tests/common/mod.rs"]
mod common;

fn main() {
    println!("ndo: the paper's simulation on the default arm");
    println!("square-wave references, revised friction (31)-(32) with l = 0.001,");
    println!("computed-torque control, NDO with c = 50 at 1 kHz, 8 s\n");
    println!(
        "{:<7} {:<13} {:>16} {:>16} {:>16} {:>16} {:>14} {:>14}",
        "method",
        "compensation",
        "RMS err 1 (%)",
        "RMS err 2 (%)",
        "peak err 1 (%)",
        "peak err 2 (%)",
        "ss err 1 (rad)",
        "ss err 2 (rad)"
    );
    for method in Method::ALL {
        for compensation in [false, true] {
            let label = if compensation { "on" } else { "off" };
            match common::paper_run(method, compensation) {
                Ok(r) => {
                    let n = r.len();
                    let e = estimate_error(n, 0.5, |k| r[k].t, |k| r[k].d, |k| r[k].d_hat);
                    let peak = peak_abs(n, |k| r[k].d);
                    let ss = steady_state_error(n, |k| r[k].theta_ref, |k| r[k].theta);
                    println!(
                        "{:<7} {:<13} {:>16.3} {:>16.3} {:>16.1} {:>16.1} {:>14.2e} {:>14.2e}",
                        method.name(),
                        label,
                        100.0 * e.rms[0] / peak[0],
                        100.0 * e.rms[1] / peak[1],
                        100.0 * e.peak[0] / peak[0],
                        100.0 * e.peak[1] / peak[1],
                        ss[0],
                        ss[1]
                    );
                }
                Err(err) => println!("{:<7} {:<13} {err}", method.name(), label),
            }
        }
    }
    println!("\nErrors are relative to each link's peak friction, after the first 0.5 s;");
    println!("ss err is the RMS position error over the final quarter of each reference hold.");
}
