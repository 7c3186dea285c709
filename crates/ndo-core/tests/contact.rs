//! Contact detection: the detector's hysteresis and minimum durations on
//! synthetic residuals (f32 and f64), the friction law, rejected samples,
//! no allocation per step, and a monitor around a momentum observer on a
//! simulated two-link arm that detects a load torque step.

#[path = "common/plant.rs"]
mod plant;

use ndo_core::nalgebra::{SVector, Vector2};
use ndo_core::{
    Arm, ContactDetector, ContactEvent, ContactMonitor, Error, JointFriction, MomentumObserver,
    Scalar, TwoLinkArm,
};

use ndo_alloc_count::allocations_of;

ndo_alloc_count::install!();

const H: f64 = 1e-3;

/// A detector with on = 1, off = 0.5 on both joints, min_on = 4.5 ms (over
/// at 6 consecutive samples, detected 5 ms after the start) and min_off =
/// 9.5 ms (ended at the 11th quiet sample).
fn detector<T: Scalar>() -> ContactDetector<T, 2> {
    ContactDetector::new(
        SVector::repeat(T::of(1.0)),
        SVector::repeat(T::of(0.5)),
        T::of(4.5 * H),
        T::of(9.5 * H),
    )
    .unwrap()
}

/// Runs `det` over `rows` (one per sample, t_k = k·H) and returns the events
/// and the samples (indices) at which it was in contact.
fn run<T: Scalar>(
    det: &mut ContactDetector<T, 2>,
    rows: &[[f64; 2]],
) -> (Vec<ContactEvent<T>>, Vec<usize>) {
    let (mut events, mut contact) = (Vec::new(), Vec::new());
    for (k, r) in rows.iter().enumerate() {
        let s = det
            .step(
                T::of(k as f64 * H),
                SVector::from([T::of(r[0]), T::of(r[1])]),
            )
            .unwrap();
        events.extend(s.event);
        if s.in_contact {
            contact.push(k);
        }
    }
    (events, contact)
}

/// `len` samples of `base`, with `value` on joint `joint` over `range`.
fn residual(len: usize, parts: &[(usize, core::ops::Range<usize>, f64)]) -> Vec<[f64; 2]> {
    let mut rows = vec![[0.1, -0.1]; len];
    for (joint, range, value) in parts {
        for r in &mut rows[range.clone()] {
            r[*joint] = *value;
        }
    }
    rows
}

fn close<T: Scalar>(a: T, b: f64) -> bool {
    (a.to_f64() - b).abs() < 1e-6
}

fn a_short_burst_is_no_event<T: Scalar>() {
    // Over `on` at 5 samples: 4 ms, less than min_on.
    let rows = residual(100, &[(0, 20..25, 3.0), (1, 50..55, -3.0)]);
    let (events, contact) = run(&mut detector::<T>(), &rows);
    assert!(events.is_empty() && contact.is_empty(), "{events:?}");
}

fn an_event_has_the_right_start_end_peak_and_joints<T: Scalar>() {
    // Joint 0 over from sample 20 to 59, joint 1 over from 30 to 39 with the
    // peak; chattering between off and on (0.7) from 60 to 79, a dip below
    // off (0.2) of 5 samples at 80..85, then 0.8 until 90 and quiet after.
    let mut rows = residual(
        200,
        &[
            (0, 20..60, 1.5),
            (1, 30..40, -2.5),
            (0, 60..80, 0.7),
            (0, 85..90, 0.8),
        ],
    );
    for (k, r) in rows.iter_mut().enumerate().take(80).skip(60) {
        r[0] = if k % 2 == 0 { 0.7 } else { 1.2 };
    }
    let mut det = detector::<T>();
    let (events, contact) = run(&mut det, &rows);
    assert_eq!(events.len(), 1, "{events:?}");
    let e = events[0];
    // The start is the first sample over on, the confirmation 5 samples on.
    assert!(close(e.start, 20.0 * H), "{e:?}");
    assert!(
        close(e.detected, 25.0 * H) && close(e.delay(), 5.0 * H),
        "{e:?}"
    );
    // Quiet from sample 90; the end is confirmed at 100.
    assert!(close(e.end, 90.0 * H), "{e:?}");
    assert_eq!(contact.first(), Some(&25));
    assert_eq!(contact.last(), Some(&99));
    assert!(close(e.peak, 2.5) && e.peak_joint == 1, "{e:?}");
    assert_eq!(e.joints, 0b11);
    assert_eq!(e.distal_joint, 1);
    assert!(e.involves(0) && e.involves(1) && !e.involves(2));
    assert!(!det.in_contact() && det.ongoing().is_none());
}

fn the_ongoing_event_and_a_proximal_contact<T: Scalar>() {
    // Only joint 0: the contact is on body 0 (distal joint 0).
    let rows = residual(40, &[(0, 10..40, -1.8)]);
    let mut det = detector::<T>();
    let (events, contact) = run(&mut det, &rows);
    assert!(events.is_empty());
    assert_eq!(contact.first(), Some(&15));
    let e = det.ongoing().unwrap();
    assert!(close(e.start, 10.0 * H) && close(e.end, 39.0 * H), "{e:?}");
    assert!(close(e.peak, 1.8) && e.peak_joint == 0 && e.joints == 1 && e.distal_joint == 0);
    det.reset();
    assert!(det.ongoing().is_none() && det.last_time().is_none());
}

fn zero_durations_act_at_once<T: Scalar>() {
    let mut det = ContactDetector::<T, 2>::new(
        SVector::repeat(T::of(1.0)),
        SVector::repeat(T::of(1.0)),
        T::zero(),
        T::zero(),
    )
    .unwrap();
    let rows = residual(10, &[(1, 3..5, 2.0)]);
    let (events, contact) = run(&mut det, &rows);
    assert_eq!(contact, vec![3, 4]);
    assert_eq!(events.len(), 1);
    assert!(close(events[0].start, 3.0 * H) && close(events[0].end, 5.0 * H));
}

macro_rules! both_precisions {
    ($($name:ident),+) => {
        mod f64_detector {
            $(#[test] fn $name() { super::$name::<f64>(); })+
        }
        mod f32_detector {
            $(#[test] fn $name() { super::$name::<f32>(); })+
        }
    };
}

both_precisions!(
    a_short_burst_is_no_event,
    an_event_has_the_right_start_end_peak_and_joints,
    the_ongoing_event_and_a_proximal_contact,
    zero_durations_act_at_once
);

#[test]
fn bad_parameters_are_named_with_their_joint() {
    let v = |a: f64, b: f64| Vector2::new(a, b);
    let cases = [
        (
            ContactDetector::new(v(1.0, 0.0), v(0.5, 0.5), 0.0, 0.0),
            "on",
            Some(1),
        ),
        (
            ContactDetector::new(v(1.0, 1.0), v(0.5, 1.5), 0.0, 0.0),
            "off",
            Some(1),
        ),
        (
            ContactDetector::new(v(1.0, 1.0), v(f64::NAN, 0.5), 0.0, 0.0),
            "off",
            Some(0),
        ),
        (
            ContactDetector::new(v(1.0, 1.0), v(0.5, 0.5), -1.0, 0.0),
            "min_on",
            None,
        ),
        (
            ContactDetector::new(v(1.0, 1.0), v(0.5, 0.5), 0.0, f64::INFINITY),
            "min_off",
            None,
        ),
    ];
    for (result, name, joint) in cases {
        let e = result.unwrap_err();
        assert_eq!((e.argument(), e.joint()), (Some(name), joint), "{e}");
    }
    let e = JointFriction::new(v(0.1, -0.1), v(0.0, 0.0), v(0.0, 0.0)).unwrap_err();
    assert_eq!((e.argument(), e.joint()), (Some("coulomb"), Some(1)), "{e}");
    let e = JointFriction::new(v(0.1, 0.1), v(f64::NAN, 0.0), v(0.0, 0.0)).unwrap_err();
    assert_eq!((e.argument(), e.joint()), (Some("viscous"), Some(0)), "{e}");
    let e = JointFriction::new(v(0.1, 0.1), v(0.0, 0.0), v(0.0, f64::INFINITY)).unwrap_err();
    assert_eq!((e.argument(), e.joint()), (Some("offset"), Some(1)), "{e}");
}

#[test]
fn the_friction_law_is_coulomb_viscous_offset_with_sign_of_zero_zero() {
    let f = JointFriction::new(
        Vector2::new(0.5, 0.2),
        Vector2::new(0.1, 0.3),
        Vector2::new(-0.05, 0.0),
    )
    .unwrap();
    let tau = f.torque(&Vector2::new(2.0, -1.0));
    assert!((tau - Vector2::new(0.5 + 0.2 - 0.05, -0.2 - 0.3)).amax() < 1e-15);
    assert_eq!(f.torque(&Vector2::new(0.0, -0.0)), Vector2::new(-0.05, 0.0));
    assert_eq!(
        JointFriction::<f64, 2>::zero().torque(&Vector2::new(3.0, 1.0)),
        Vector2::zeros()
    );
}

#[test]
fn a_rejected_sample_leaves_the_detector_as_it_was() {
    let mut det = detector::<f64>();
    for k in 0..10 {
        det.step(k as f64 * H, Vector2::new(2.0, 0.0)).unwrap();
    }
    let before = det;
    let e = det.step(0.02, Vector2::new(1.0, f64::NAN)).unwrap_err();
    assert_eq!((e.argument(), e.joint()), (Some("tau_ext"), Some(1)), "{e}");
    let e = det.step(f64::NAN, Vector2::zeros()).unwrap_err();
    assert_eq!(e.argument(), Some("t"));
    let e = det.step(0.005, Vector2::zeros()).unwrap_err();
    assert!(matches!(e, Error::TimeNotIncreasing { .. }), "{e}");
    assert_eq!(
        (e.argument(), e.value(), e.limit()),
        (Some("t"), Some(0.005), Some(9.0 * H))
    );
    assert_eq!(det, before);
}

/// The simulated arm: the paper's two-link arm under PD control with
/// gravity compensation tracking a slow sine, with plant friction (the same
/// law the monitor subtracts) and a load torque over [0.5, 1.0) s.
struct Sim {
    arm: TwoLinkArm<f64>,
    friction: JointFriction<f64, 2>,
    load: Vector2<f64>,
    load_on: (f64, f64),
}

/// The samples t_k, θ_k, θ̇_k, u_{k−1}, and the load that acted over
/// [t_{k−1}, t_k).
type Row = (f64, Vector2<f64>, Vector2<f64>, Vector2<f64>, Vector2<f64>);

impl Sim {
    fn new() -> Self {
        Self {
            arm: TwoLinkArm::default(),
            friction: JointFriction::new(
                Vector2::new(0.2, 0.1),
                Vector2::new(0.3, 0.2),
                Vector2::zeros(),
            )
            .unwrap(),
            load: Vector2::new(3.0, 1.5),
            load_on: (0.5, 1.0),
        }
    }

    fn rows(&self, len: usize) -> Vec<Row> {
        let (mut q, mut dq) = (Vector2::new(0.2, 0.4), Vector2::zeros());
        let mut u_prev = Vector2::zeros();
        let mut load_prev = Vector2::zeros();
        let mut rows = Vec::with_capacity(len);
        for k in 0..len {
            let t = k as f64 * H;
            rows.push((t, q, dq, u_prev, load_prev));
            let reference = Vector2::new(0.2 + 0.3 * (2.0 * t).sin(), 0.4 - 0.2 * (3.0 * t).sin());
            let u = Arm::gravity(&self.arm, &q) + (reference - q) * 40.0 - dq * 8.0;
            let load = if (self.load_on.0..self.load_on.1).contains(&t) {
                self.load
            } else {
                Vector2::zeros()
            };
            for _ in 0..10 {
                let d = load - self.friction.torque(&dq);
                (q, dq) = plant::rk4(&self.arm, &q, &dq, &u, &d, H / 10.0);
            }
            (u_prev, load_prev) = (u, load);
        }
        rows
    }
}

fn monitor(sim: &Sim) -> ContactMonitor<MomentumObserver<f64, TwoLinkArm<f64>, 2>, f64, 2> {
    let observer = MomentumObserver::momentum(sim.arm, 50.0, H).unwrap();
    let detector = ContactDetector::new(
        SVector::repeat(1.0),
        SVector::repeat(0.5),
        4.5 * H,
        19.5 * H,
    )
    .unwrap();
    ContactMonitor::new(observer, Some(sim.friction), detector)
}

#[test]
fn a_monitor_on_a_momentum_observer_detects_a_load_step() {
    let sim = Sim::new();
    let rows = sim.rows(1500);
    let mut m = monitor(&sim);
    let mut events = Vec::new();
    let mut worst_free: f64 = 0.0;
    for &(t, q, dq, u, load) in &rows {
        let s = m.step(t, q, dq, u).unwrap();
        events.extend(s.event.map(|e| (t, e)));
        if t < 0.5 {
            // Before the load the residual is the observer's error alone.
            worst_free = worst_free.max(s.tau_ext.amax());
            assert!(!s.in_contact, "contact at {t}");
        }
        if t > 0.7 && t < 1.0 {
            assert!(
                (s.tau_ext - load).amax() < 0.05,
                "{t}: {} vs {load}",
                s.tau_ext
            );
        }
    }
    assert!(worst_free < 0.5, "free motion residual up to {worst_free}");
    assert_eq!(events.len(), 1, "{events:?}");
    let (reported, e) = events[0];
    // The load first shows in the sample after 0.5 s; the residual is a
    // first-order filter at c = 50/s, so joint 0's 3 N·m crosses on = 1 N·m
    // after ln(1.5)/50 = 8.1 ms (at the 9th sample after 0.5 s; the free
    // residual may bring it a sample or two earlier, never before the load).
    let onset = 0.5 + H;
    let crossing = 0.5 + (1.5f64).ln() / 50.0;
    assert!(e.start >= onset && e.start >= crossing - 3.0 * H, "{e:?}");
    assert!(e.start <= crossing + H, "{e:?}");
    assert!((e.delay() - 5.0 * H).abs() < 1e-9, "{e:?}");
    // Off at 1.0 s: 3 e^(−50 τ) < 0.5 after ln(6)/50 = 36 ms, reported 20 ms
    // on; the free residual (friction transients, a tenth of a N·m) moves
    // that slow crossing by a few ms.
    let quiet = 1.0 + H + 6f64.ln() / 50.0;
    assert!(
        e.end >= quiet - 8.0 * H && e.end <= quiet + 8.0 * H,
        "{e:?}"
    );
    assert!(
        (reported - e.end - 20.0 * H).abs() < 1e-9,
        "{reported} {e:?}"
    );
    assert!((e.peak - 3.0).abs() < 0.05 && e.peak_joint == 0, "{e:?}");
    assert_eq!((e.joints, e.distal_joint), (0b11, 1));
}

#[test]
fn a_rejected_sample_leaves_the_monitor_as_it_was() {
    let sim = Sim::new();
    let rows = sim.rows(520);
    let mut m = monitor(&sim);
    for &(t, q, dq, u, _) in &rows {
        m.step(t, q, dq, u).unwrap();
    }
    let (t, q, dq, u, _) = rows[rows.len() - 1];
    let (state, detector) = (m.observer().state(), *m.detector());
    let bad = [
        (t - H, q, dq, u, "t"),
        (f64::NAN, q, dq, u, "t"),
        (t + H, q, Vector2::new(f64::NAN, 0.0), u, "dtheta"),
        (t + H, q, Vector2::new(1e200, 0.0), u, "dtheta"),
        (t + H, Vector2::new(0.0, f64::INFINITY), dq, u, "theta"),
        (t + H, q, dq, Vector2::new(f64::NAN, 0.0), "u"),
    ];
    for (t, q, dq, u, name) in bad {
        let e = m.step(t, q, dq, u).unwrap_err();
        assert_eq!(e.argument(), Some(name), "{e}");
        assert_eq!(m.observer().state(), state);
        assert_eq!(*m.detector(), detector);
    }
    // Huge viscous friction at a legal speed: F(θ̇) overflows.
    let observer = MomentumObserver::momentum(sim.arm, 50.0, H).unwrap();
    let friction =
        JointFriction::new(Vector2::zeros(), Vector2::new(1e154, 0.0), Vector2::zeros()).unwrap();
    let mut m = ContactMonitor::new(observer, Some(friction), detector);
    let e = m.step(1.0, q, Vector2::new(1e10, 0.0), u).unwrap_err();
    assert_eq!(e.argument(), Some("friction"), "{e}");
    assert_eq!(m.observer().health().accepted, 0);
}

#[test]
fn a_monitor_step_allocates_nothing() {
    let sim = Sim::new();
    let rows = sim.rows(1500);
    let mut m = monitor(&sim);
    let mut events = 0;
    let count = allocations_of(|| {
        for &(t, q, dq, u, _) in &rows {
            events += usize::from(m.step(t, q, dq, u).unwrap().event.is_some());
        }
    });
    assert_eq!((count, events), (0, 1));
    let mut det = detector::<f32>();
    let count = allocations_of(|| {
        for k in 0..10_000 {
            let x = if (k / 100) % 3 == 0 { 2.0 } else { 0.1 };
            let _ = det.step(k as f32 * 1e-3, SVector::from([x, -x]));
        }
    });
    assert_eq!(count, 0);
}
