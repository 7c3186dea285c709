//! A three-joint arm through the public API: the planar three-link arm
//! written out by hand as a user's own [`Arm`], the same arm as a
//! [`SerialArm`], Chen's observer on each, and a closed loop whose plant is
//! the hand-written arm with a known load.
//!
//! The truth here is independent of ndo's recursions: the hand-written arm
//! uses the textbook Jacobian forms (M = Σ m Jvᵀ Jv + I Jωᵀ Jω, C q̇ = Σ m Jvᵀ
//! J̇v q̇, g = Σ m g Jvᵀ ŷ), not the RNEA/CRBA of the serial chain; and the
//! disturbance the observer must find is the load the simulation applies.

// The Jacobians are written index by index, as in the textbook.
#![allow(clippy::needless_range_loop)]

use ndo_core::nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use ndo_core::{
    Arm, Body, ChenObserver, DisturbanceObserver, Gain, InertiaBounds, Joint, Method, SerialArm,
    Transform,
};
use ndo_sim::{
    ArmState, ClosedLoop, ComputedTorque, Frictionless, LoadStep, Reference, SimConfig, Waveform,
};

type V3 = SVector<f64, 3>;
type M3 = SMatrix<f64, 3, 3>;

/// The planar three-link arm, all joints about z, gravity along −y.
#[derive(Debug, Clone, Copy)]
struct PlanarThreeLink {
    mass: [f64; 3],
    /// Lengths of links 1 and 2 (link 3 ends at the tool).
    length: [f64; 2],
    /// Centre of mass of each link along its x axis.
    com: [f64; 3],
    /// Inertia of each link about its centre of mass, about z.
    inertia: [f64; 3],
    g: f64,
    bounds: InertiaBounds<f64>,
}

impl PlanarThreeLink {
    fn new() -> Self {
        let mut arm = Self {
            mass: [2.0, 1.4, 0.6],
            length: [0.35, 0.3],
            com: [0.17, 0.14, 0.08],
            inertia: [0.021, 0.011, 0.002],
            g: 9.81,
            bounds: InertiaBounds {
                lower: 1.0,
                upper: 1.0,
            },
        };
        // M depends on q2 and q3 only: a fine grid over both, widened.
        let (mut lo, mut hi) = (f64::INFINITY, 0.0_f64);
        for a in 0..90 {
            for b in 0..90 {
                let q = V3::new(0.0, a as f64 * 0.07, b as f64 * 0.07);
                let e = arm.inertia(&q).symmetric_eigenvalues();
                lo = lo.min(e.min());
                hi = hi.max(e.max());
            }
        }
        arm.bounds = InertiaBounds {
            lower: 0.9 * lo,
            upper: 1.1 * hi,
        };
        arm
    }

    /// Absolute link angles φ_j = q1 + … + q_j.
    fn angles(q: &V3) -> [f64; 3] {
        [q[0], q[0] + q[1], q[0] + q[1] + q[2]]
    }

    /// Link i's centre of mass is Σ_{j≤i} a_ij (cos φ_j, sin φ_j), a_ij the
    /// length of link j for j < i and the com distance for j = i.
    fn lever(&self, i: usize, j: usize) -> f64 {
        if j < i { self.length[j] } else { self.com[i] }
    }

    /// The com's linear Jacobian Jv_i (2 × 3): column k is
    /// Σ_{k ≤ j ≤ i} a_ij (−sin φ_j, cos φ_j).
    fn jacobian(&self, i: usize, q: &V3) -> SMatrix<f64, 2, 3> {
        let phi = Self::angles(q);
        let mut jv = SMatrix::<f64, 2, 3>::zeros();
        for k in 0..=i {
            for j in k..=i {
                let a = self.lever(i, j);
                jv[(0, k)] -= a * phi[j].sin();
                jv[(1, k)] += a * phi[j].cos();
            }
        }
        jv
    }

    /// J̇v_i: d/dt of each column, Σ a_ij φ̇_j (−cos φ_j, −sin φ_j).
    fn jacobian_rate(&self, i: usize, q: &V3, dq: &V3) -> SMatrix<f64, 2, 3> {
        let phi = Self::angles(q);
        let rate = Self::angles(dq);
        let mut jd = SMatrix::<f64, 2, 3>::zeros();
        for k in 0..=i {
            for j in k..=i {
                let a = self.lever(i, j) * rate[j];
                jd[(0, k)] -= a * phi[j].cos();
                jd[(1, k)] -= a * phi[j].sin();
            }
        }
        jd
    }

    /// Jω_i: link i turns with φ_i, so ones in the first i + 1 columns.
    fn angular(i: usize) -> SMatrix<f64, 1, 3> {
        SMatrix::<f64, 1, 3>::from_fn(|_, k| if k <= i { 1.0 } else { 0.0 })
    }

    /// Ṁ = Σ m (J̇vᵀ Jv + Jvᵀ J̇v) (the rotational part is constant).
    fn inertia_rate(&self, q: &V3, dq: &V3) -> M3 {
        (0..3).fold(M3::zeros(), |acc, i| {
            let (jv, jd) = (self.jacobian(i, q), self.jacobian_rate(i, q, dq));
            acc + (jd.transpose() * jv + jv.transpose() * jd) * self.mass[i]
        })
    }

    /// The same arm as a serial chain: joint frames along the links,
    /// bodies with their com on the link's x axis.
    fn serial(&self) -> SerialArm<f64, 3> {
        let at = |x: f64| Transform::from_xyz_rpy(Vector3::new(x, 0.0, 0.0), Vector3::zeros());
        let joints = [
            Joint::revolute(at(0.0).unwrap(), Vector3::z()),
            Joint::revolute(at(self.length[0]).unwrap(), Vector3::z()),
            Joint::revolute(at(self.length[1]).unwrap(), Vector3::z()),
        ];
        // Out-of-plane moments do not enter a motion about z; they are made
        // different from zero to show it.
        let bodies: [Body<f64>; 3] = core::array::from_fn(|i| {
            Body::new(
                self.mass[i],
                Vector3::new(self.com[i], 0.0, 0.0),
                Matrix3::from_diagonal(&Vector3::new(
                    0.7 * self.inertia[i],
                    0.6 * self.inertia[i],
                    self.inertia[i],
                )),
            )
        });
        SerialArm::new(joints, bodies, Vector3::new(0.0, -self.g, 0.0)).unwrap()
    }
}

impl Arm<f64, 3> for PlanarThreeLink {
    fn inertia(&self, q: &V3) -> M3 {
        (0..3).fold(M3::zeros(), |acc, i| {
            let (jv, jw) = (self.jacobian(i, q), Self::angular(i));
            acc + jv.transpose() * jv * self.mass[i] + jw.transpose() * jw * self.inertia[i]
        })
    }

    fn gravity(&self, q: &V3) -> V3 {
        // ∂V/∂q with V = Σ m g y_i: the y rows of the Jacobians.
        (0..3).fold(V3::zeros(), |acc, i| {
            acc + self.jacobian(i, q).row(1).transpose() * (self.mass[i] * self.g)
        })
    }

    fn coriolis_torque(&self, q: &V3, dq: &V3) -> V3 {
        (0..3).fold(V3::zeros(), |acc, i| {
            let jv = self.jacobian(i, q);
            acc + jv.transpose() * (self.jacobian_rate(i, q, dq) * dq) * self.mass[i]
        })
    }

    fn coriolis_transpose_torque(&self, q: &V3, dq: &V3) -> V3 {
        // Ṁ = C + Cᵀ.
        self.inertia_rate(q, dq) * dq - self.coriolis_torque(q, dq)
    }

    fn inertia_bounds(&self) -> InertiaBounds<f64> {
        self.bounds
    }
}

fn configurations() -> impl Iterator<Item = (V3, V3)> {
    // A deterministic spread of positions and velocities, up to 3 rad/s.
    (0..200).map(|k| {
        let x = k as f64;
        (
            V3::new(
                (1.3 * x).sin() * 3.0,
                (0.7 * x + 1.0).cos() * 3.0,
                (2.1 * x).sin() * 3.0,
            ),
            V3::new(
                (0.9 * x).cos() * 3.0,
                (1.7 * x + 0.5).sin() * 3.0,
                (0.4 * x).cos() * 3.0,
            ),
        )
    })
}

#[test]
fn serial_chain_matches_the_hand_written_arm() {
    let hand = PlanarThreeLink::new();
    let chain = hand.serial();
    for (q, dq) in configurations() {
        let m = hand.inertia(&q);
        let scale = m.amax();
        assert!(
            (chain.inertia(&q) - m).amax() <= 1e-13 * scale,
            "M at {q:?}"
        );
        let g = Arm::gravity(&hand, &q);
        let g_scale = hand.mass.iter().sum::<f64>() * hand.g * 1.0;
        assert!((Arm::gravity(&chain, &q) - g).amax() <= 1e-13 * g_scale);
        let c_scale = hand.mass.iter().sum::<f64>() * 1.0 * dq.amax().powi(2) * 3.0;
        let c = hand.coriolis_torque(&q, &dq);
        assert!((chain.coriolis_torque(&q, &dq) - c).amax() <= 1e-13 * c_scale);
        let ct = hand.coriolis_transpose_torque(&q, &dq);
        assert!((chain.coriolis_transpose_torque(&q, &dq) - ct).amax() <= 1e-13 * c_scale);
        // Cᵀ q̇ is not C q̇ for this arm: the test above has teeth.
        assert!((ct - c).amax() > 1e-6 * c_scale || dq.amax() < 0.1);
    }
}

/// A closed loop on the hand-written plant with a load from t = 0.5 s and
/// Chen's observer at 1 kHz on `model`; returns (t, d, d̂) per sample.
fn closed_loop<A: Arm<f64, 3> + Clone>(model: A) -> Vec<(f64, V3, V3)> {
    let observer = ChenObserver::new(
        model,
        Gain::scaled_identity(40.0).unwrap(),
        1e-3,
        Method::Foh,
    )
    .unwrap();
    let sine = |amplitude, period| Waveform::Sine {
        amplitude,
        period,
        offset: 0.0,
        phase: 0.0,
    };
    let config = SimConfig {
        plant_step: 1e-4,
        duration: 3.0,
        reference: Reference::new([sine(0.6, 2.0), sine(0.5, 1.5), sine(0.8, 1.2)]).unwrap(),
        controller: ComputedTorque::from_bandwidth(10.0, 1.0).unwrap(),
        compensation: false,
        load: Some(LoadStep {
            start: 0.5,
            end: f64::INFINITY,
            torque: V3::new(0.8, -0.5, 0.3),
        }),
        velocity_noise: V3::zeros(),
        noise_seed: 0,
        velocity_filter: ndo_core::LowPassSpec::None,
        initial: ArmState::at_rest(V3::zeros()),
    };
    let mut sim = ClosedLoop::new(PlanarThreeLink::new(), Frictionless, observer, config).unwrap();
    let mut out = Vec::with_capacity(sim.sample_count());
    sim.run(|r| out.push((r.t, r.d, r.d_hat))).unwrap();
    out
}

#[test]
fn observer_on_a_serial_chain_finds_the_load_on_a_hand_written_plant() {
    let hand = PlanarThreeLink::new();
    let on_chain = closed_loop(hand.serial());
    let on_hand = closed_loop(hand);
    let load = V3::new(0.8, -0.5, 0.3);
    // Before the load: no disturbance, and the estimate stays near zero.
    // After it: the error decays at least as fast as the slowest mode of
    // ė = −L e, L = c M⁻¹, i.e. c / max eig M.
    let slowest = 40.0 / hand.bounds.upper;
    for (t, d, d_hat) in &on_chain {
        if *t >= 0.5 {
            assert_eq!(*d, load);
        }
        if *t >= 0.5 + 12.0 / slowest {
            // e^-12 of the step, plus what motion leaves at 1 kHz.
            let err = (d - d_hat).amax();
            assert!(err <= 2e-3 * load.amax(), "t = {t}: |d − d̂| = {err:e}");
        }
    }
    // The two models are the same arm to rounding: so are the estimates.
    let scale = load.amax();
    for ((t, _, a), (_, _, b)) in on_chain.iter().zip(&on_hand) {
        assert!((a - b).amax() <= 1e-9 * scale, "t = {t}");
    }
    assert!(12.0 / slowest < 2.0, "the test must see the converged part");
}

#[test]
fn the_observer_interface_runs_both_models() {
    // The trait object-free interface: a function generic over any
    // DisturbanceObserver, as the simulator and the guard are.
    fn run<O: DisturbanceObserver<f64, 3>>(o: &mut O) -> V3 {
        let mut last = V3::zeros();
        for k in 0..50 {
            let q = V3::new(0.01 * k as f64, -0.02 * k as f64, 0.0);
            let dq = V3::new(0.1, -0.2, 0.05);
            last = o.step(q, dq, V3::new(0.5, 0.2, -0.1)).unwrap();
        }
        last
    }
    let hand = PlanarThreeLink::new();
    let gain = || Gain::scaled_identity(40.0).unwrap();
    let mut a = ChenObserver::new(hand.serial(), gain(), 1e-3, Method::Foh).unwrap();
    let mut b = ChenObserver::new(hand, gain(), 1e-3, Method::Foh).unwrap();
    let (da, db) = (run(&mut a), run(&mut b));
    assert!((da - db).amax() <= 1e-10 * da.amax().max(1.0));
    assert!(da.amax() > 0.1, "the estimate must move");
    // state / restore / reset through the trait.
    let saved = a.state();
    let next = a.step(V3::zeros(), V3::zeros(), V3::zeros()).unwrap();
    a.restore(saved);
    assert_eq!(a.step(V3::zeros(), V3::zeros(), V3::zeros()).unwrap(), next);
    a.reset();
    assert_eq!(a.estimate(), V3::zeros());
}
