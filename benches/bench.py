"""Python-side benchmarks of ndo against its obvious alternatives, measured
in one run on one machine; prints a JSON object (see benches/run).

Every figure is the median of repeated measurements with its spread (the
interquartile range); ratios compare figures from this same run.

NumPy's and SciPy's BLAS runs on one thread (unless OPENBLAS_NUM_THREADS and
friends are set already): a control loop would run it so, and on a small
shared machine OpenBLAS's threads on 7×7 matrices only add waiting (SciPy's
expm runs 3-5× slower, and far noisier, with them).
"""

from __future__ import annotations

import json
import math
import os
import platform
import statistics
import sys
import time
import timeit

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402

import ndo  # noqa: E402
import ndo._ndo  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "tests"))
from reference_impls import (  # noqa: E402
    NumpyObserver,
    PinocchioChen,
    PinocchioMomentum,
    PinocchioMomentumExact,
    PythonObserver,
    full_crba,
)

ARM = ndo.TwoLinkArm.default()
H = 1e-3


def summary(samples: list[float]) -> dict[str, float]:
    q = statistics.quantiles(samples, n=4) if len(samples) > 1 else [samples[0]] * 3
    return {"median": statistics.median(samples), "q1": q[0], "q3": q[2], "n": len(samples)}


def per_call(fn, calls: int, repeats: int) -> dict[str, float]:
    """Seconds per call of fn(), timed over `calls` calls, `repeats` times."""
    times = timeit.repeat(fn, number=calls, repeat=repeats)
    return summary([t / calls for t in times])


def interleaved(fns: dict, repeats: int) -> dict[str, dict[str, float]]:
    """Seconds per call of each fn in `fns` ({name: (fn, calls)}), the
    functions taking turns within every repeat so that the machine's load
    falls on all of them alike; per-repeat samples are kept (`samples`) for
    same-repeat ratios."""
    samples: dict[str, list[float]] = {name: [] for name in fns}
    for _ in range(repeats):
        for name, (fn, calls) in fns.items():
            samples[name].append(timeit.timeit(fn, number=calls) / calls)
    return {name: {**summary(x), "samples": x} for name, x in samples.items()}


def ratio(num: dict, den: dict) -> dict[str, float]:
    """num / den per repeat of an `interleaved` measurement: median and IQR."""
    return summary([a / b for a, b in zip(num["samples"], den["samples"], strict=True)])


def motion(n: int):
    t = np.arange(n) * H
    theta = np.column_stack([np.sin(2 * t), 0.5 + np.cos(3 * t)])
    dtheta = np.column_stack([2 * np.cos(2 * t), -3 * np.sin(3 * t)])
    u = np.column_stack([0.3 * np.sin(5 * t), np.full(n, 0.1)])
    return theta, dtheta, u


def bench_step() -> dict:
    theta, dtheta, u = motion(1000)
    tuples = [(tuple(theta[k]), tuple(dtheta[k]), tuple(u[k])) for k in range(1000)]
    arrays = [(theta[k].copy(), dtheta[k].copy(), u[k].copy()) for k in range(1000)]
    out = {}
    obs = ndo.Observer(ARM, 50.0, H)
    it = iter(range(10**12))

    def step_tuple():
        a, b, c = tuples[next(it) % 1000]
        obs.step(a, b, c)

    def step_array():
        a, b, c = arrays[next(it) % 1000]
        obs.step(a, b, c)

    def loop_only():
        return tuples[next(it) % 1000]

    out["loop_overhead"] = per_call(loop_only, 100_000, 7)
    out["ndo_tuple"] = per_call(step_tuple, 100_000, 7)
    out["ndo_numpy"] = per_call(step_array, 100_000, 7)
    ref_np = NumpyObserver(ARM.j1, ARM.j2, ARM.j3, ARM.x, ARM.g1, ARM.g2, 50.0, H)
    ref_py = PythonObserver(ARM.j1, ARM.j2, ARM.j3, ARM.x, ARM.g1, ARM.g2, 50.0, H)

    def step_numpy_impl():
        a, b, c = arrays[next(it) % 1000]
        ref_np.step(a, b, c)

    def step_python_impl():
        a, b, c = tuples[next(it) % 1000]
        ref_py.step(a, b, c)

    out["numpy_impl"] = per_call(step_numpy_impl, 2_000, 7)
    out["python_impl"] = per_call(step_python_impl, 20_000, 7)

    # Rust heap allocations per step through the binding.
    before = ndo._ndo._heap_allocations()
    for a, b, c in tuples * 10:
        obs.step(a, b, c)
    after_tuples = ndo._ndo._heap_allocations()
    for a, b, c in arrays * 10:
        obs.step(a, b, c)
    after_arrays = ndo._ndo._heap_allocations()
    out["heap_allocations_per_step"] = {
        "tuple": (after_tuples - before) / 10_000,
        "numpy": (after_arrays - after_tuples) / 10_000,
    }
    return out


def bench_run() -> dict:
    theta, dtheta, u = motion(1_000_000)
    out = {}
    for method in ("foh", "zoh", "rk4", "euler"):
        c = 50.0 if method in ("foh", "zoh") else 0.5  # explicit methods need a small c
        times = []
        for _ in range(7):
            obs = ndo.Observer(ARM, c, H, method)
            t0 = time.perf_counter()
            obs.run(theta, dtheta, u)
            times.append(time.perf_counter() - t0)
        s = summary(times)
        out[method] = {"seconds_1e6_rows": s, "rows_per_second": 1e6 / s["median"]}
    return out


def bench_simulate() -> dict:
    times = []
    for _ in range(7):
        t0 = time.perf_counter()
        ndo.simulate(ARM, duration=10.0, plant_dt=1e-4)
        times.append(time.perf_counter() - t0)
    return {"seconds_10s": summary(times)}


# --- the same closed loop in SciPy ------------------------------------------


def scipy_closed_loop(duration: float) -> tuple[float, np.ndarray]:
    """The paper's closed loop with the plant integrated by solve_ivp (RK45,
    rtol 1e-8) over each held-input period; controller and observer at 1 kHz.
    The plant is written in NumPy: same arm, same revised friction."""
    from scipy.integrate import solve_ivp

    j1, j2, j3, x = ARM.j1, ARM.j2, ARM.j3, ARM.x
    z = np.array([0.0541, 0.0176])
    k = np.array([0.00676, 0.0088])
    ell = 0.001

    def inertia(th2):
        c2 = math.cos(th2)
        return np.array([[j1 + 2 * x * c2, j2 + x * c2], [j2 + x * c2, j3]])

    def bias(th, w):
        hs = x * math.sin(th[1])
        return np.array([-hs * (2 * w[0] * w[1] + w[1] ** 2), hs * w[0] ** 2])

    def rhs(_t, s, u):
        th, w = s[:2], s[2:]
        g = bias(th, w)
        held = u - g
        f = z * np.sign(w) + k * w
        ta = np.clip(held, -z, z)
        fa = f + (ta - f) * np.exp(-((w / ell) ** 2))
        acc = np.linalg.solve(inertia(th[1]), u - fa - g)
        return np.concatenate([w, acc])

    kp, kd = 100.0, 20.0
    n = round(duration / H)
    state = np.zeros(4)
    obs = ndo.Observer(ARM, 50.0, H)
    u_prev = np.zeros(2)
    t0 = time.perf_counter()
    for i in range(n):
        t = i * H
        th, w = state[:2], state[2:]
        obs.step(th, w, u_prev)
        ref = np.array([0.5 if (t / 4.0) % 1 < 0.5 else -0.5, 0.3 if (t / 3.0) % 1 < 0.5 else -0.3])
        u = inertia(th[1]) @ (kp * (ref - th) - kd * w) + bias(th, w)
        sol = solve_ivp(rhs, (t, t + H), state, method="RK45", rtol=1e-8, atol=1e-10, args=(u,))
        state = sol.y[:, -1]
        u_prev = u
    return time.perf_counter() - t0, state


def bench_scipy() -> dict:
    seconds, state = scipy_closed_loop(1.0)
    ref = ndo.simulate(ARM, duration=1.001, plant_dt=1e-4)
    gap = float(np.abs(state[:2] - ref.theta[-1]).max())
    return {
        "seconds_1s": seconds,
        "seconds_10s_extrapolated": 10 * seconds,
        "final_position_gap_vs_ndo": gap,
    }


def bench_mujoco() -> dict:
    import mujoco

    import mujoco_arm as ma

    links = ma.Links()
    model, data = ma.build(links, timestep=1e-4)
    data.ctrl[:] = [0.05, 0.01]
    steps = 100_000
    times = []
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(steps):
            mujoco.mj_step(model, data)
        times.append((time.perf_counter() - t0) / steps)
    loop = []
    for _ in range(3):
        t0 = time.perf_counter()
        ma.run_closed_loop(links, arm=ARM, duration=10.0)
        loop.append(time.perf_counter() - t0)
    return {
        "mj_step_seconds": summary(times),
        "closed_loop_10s_seconds": summary(loop),
        "version": mujoco.__version__,
    }


# --- a real 7-joint arm: the Franka Panda against Pinocchio -----------------

PANDA_C = 50.0  # Y = c·I, ndo's default for an arm other than the paper's
PANDA_ARMATURE = 0.1
PANDA_STATES = 1000  # one period of the motion, 1 s at 1 kHz
PANDA_RUN_ROWS = 200_000
PANDA_VELOCITY_NOISE = 0.01  # the Kalman filter's σ_v, rad/s, as in panda.rs
# Its σ_w per model of d, as in panda.rs: N·m/√s, and N·m/s/√s for the rate.
PANDA_DISTURBANCE_RATE = {"random_walk": 0.3, "integrated_random_walk": 1.0}


def panda_urdf() -> str:
    """example-robot-data's Panda, as the tests and the Rust benchmark read it."""
    import importlib.metadata

    files = importlib.metadata.files("example-robot-data") or []
    for f in files:
        if str(f).endswith("panda_description/urdf/panda.urdf"):
            return str(f.locate())
    raise FileNotFoundError("example-robot-data has no panda_description/urdf/panda.urdf")


def panda_models(path: str):
    """ndo's arm and Pinocchio's model of the same file: chain to panda_hand
    (fingers locked), armature 0.1 on every joint."""
    import pinocchio as pin

    arm = ndo.SerialArm.from_urdf(path, tip="panda_hand", armature=[PANDA_ARMATURE] * 7)
    full = pin.buildModelFromUrdf(path)
    locked = [full.getJointId(n) for n in ("panda_finger_joint1", "panda_finger_joint2")]
    model = pin.buildReducedModel(full, locked, pin.neutral(full))
    model.armature = np.full(model.nv, PANDA_ARMATURE)
    return arm, model


def panda_motion(model, n: int):
    """The Rust benchmark's motion (crates/ndo-urdf/benches/panda.rs): joint i
    swings about the middle of its range by 30 % of the half-range at 1 or
    2 Hz, with a smooth input of a few N·m; periodic over 1 s."""
    t = np.arange(n)[:, None] * H
    i = np.arange(model.nv)[None, :]
    lo, hi = model.lowerPositionLimit[None, :], model.upperPositionLimit[None, :]
    mid, amp = 0.5 * (lo + hi), 0.15 * (hi - lo)
    w = 2 * np.pi * (1 + i % 2)
    theta = mid + amp * np.sin(w * t + i)
    dtheta = amp * w * np.cos(w * t + i)
    u = 2.0 * np.sin(2 * np.pi * t + 0.5 * i)
    return theta, dtheta, u


def check_panda_chen(arm, model, theta, dtheta, u, steps: int = 500) -> float:
    """Runs ndo's Observer and PinocchioChen side by side over `steps` samples
    and raises if they differ by more than 1e-9 of the estimate's size."""
    obs = ndo.Observer(arm, c=PANDA_C, dt=H)
    ref = PinocchioChen(model, PANDA_C, H)
    worst, scale = 0.0, 1.0
    for k in range(steps):
        u_prev = u[k - 1] if k else np.zeros(model.nv)
        d_ndo = np.asarray(obs.step(tuple(theta[k]), tuple(dtheta[k]), tuple(u_prev)))
        d_ref = ref.step(theta[k], dtheta[k], u_prev)
        worst = max(worst, float(np.max(np.abs(d_ndo - d_ref))))
        scale = max(scale, float(np.max(np.abs(d_ref))))
    gap = worst / scale
    if not gap <= 1e-9:
        raise SystemExit(
            f"bench.py: the Pinocchio + SciPy Chen step differs from ndo's Observer.step by "
            f"{gap:.2e} of the estimate (worst {worst:.3e} N·m over {steps} steps): the "
            "two steps are not the same computation, so their timings cannot be compared"
        )
    return gap


def bench_panda() -> dict:
    import pinocchio as pin
    import scipy.linalg

    path = panda_urdf()
    arm, model = panda_models(path)
    data = model.createData()
    theta, dtheta, u = panda_motion(model, PANDA_STATES)
    out = {
        "urdf": os.path.relpath(path, os.path.join(HERE, "..")),
        "pinocchio": pin.__version__,
        "c": PANDA_C,
        "armature": PANDA_ARMATURE,
        "chen_max_relative_gap": check_panda_chen(arm, model, theta, dtheta, u),
    }
    states = [(theta[k].copy(), dtheta[k].copy(), u[k].copy()) for k in range(PANDA_STATES)]
    # Tuples of Python floats, as a control loop written in Python holds them.
    tuples = [(tuple(a.tolist()), tuple(b.tolist()), tuple(c.tolist())) for a, b, c in states]
    it = iter(range(10**12))

    def loop_only():
        return states[next(it) % PANDA_STATES]

    # Dynamics alone, from Python: Pinocchio's and ndo's.
    def pin_crba():
        q, _, _ = states[next(it) % PANDA_STATES]
        pin.crba(model, data, q)

    def pin_nle():
        q, dq, _ = states[next(it) % PANDA_STATES]
        pin.nonLinearEffects(model, data, q, dq)

    def ndo_inertia():
        q, _, _ = states[next(it) % PANDA_STATES]
        arm.inertia(q)

    def ndo_bias():
        q, dq, _ = states[next(it) % PANDA_STATES]
        arm.bias(q, dq)

    # The matrices the exact step exponentiates, −h c M(q)⁻¹.
    full_inertia = full_crba(pin, model, model.createData())
    neg_lh = [np.linalg.inv(full_inertia(q)) * (-PANDA_C * H) for q, _, _ in states]

    def scipy_expm():
        scipy.linalg.expm(neg_lh[next(it) % PANDA_STATES])

    # The whole observer step.
    obs = ndo.Observer(arm, c=PANDA_C, dt=H)

    def step_tuple():
        a, b, c = tuples[next(it) % PANDA_STATES]
        obs.step(a, b, c)

    def step_array():
        a, b, c = states[next(it) % PANDA_STATES]
        obs.step(a, b, c)

    chen = PinocchioChen(model, PANDA_C, H)

    def step_pinocchio_scipy():
        a, b, c = states[next(it) % PANDA_STATES]
        chen.step(a, b, c)

    momentum = PinocchioMomentum(model, PANDA_C, H)

    def step_momentum():
        a, b, c = states[next(it) % PANDA_STATES]
        momentum.step(a, b, c)

    # ndo's momentum observer, and the same computation with Pinocchio.
    mom = ndo.Observer(arm, c=PANDA_C, dt=H, observer="momentum")

    def step_ndo_momentum():
        a, b, c = tuples[next(it) % PANDA_STATES]
        mom.step(a, b, c)

    # ndo's Kalman filter, each model of d, at its nominal period (the fixed
    # gain) and its default reference configuration.
    def kalman_step(disturbance: str):
        kal = ndo.Observer(
            arm,
            dt=H,
            observer="kalman",
            velocity_noise=PANDA_VELOCITY_NOISE,
            disturbance_rate=PANDA_DISTURBANCE_RATE[disturbance],
            disturbance=disturbance,
        )

        def step():
            a, b, c = tuples[next(it) % PANDA_STATES]
            kal.step(a, b, c)

        return step

    exact = PinocchioMomentumExact(model, PANDA_C, H)

    def step_momentum_exact():
        a, b, c = states[next(it) % PANDA_STATES]
        exact.step(a, b, c)

    # Each call sees a new state; the observers see consecutive ones (the
    # motion is periodic, so wrapping around keeps it smooth).
    out.update(
        interleaved(
            {
                "loop_overhead": (loop_only, 20_000),
                "pin_crba": (pin_crba, 10_000),
                "pin_nonlinear_effects": (pin_nle, 10_000),
                "ndo_inertia": (ndo_inertia, 10_000),
                "ndo_bias": (ndo_bias, 10_000),
                "scipy_expm": (scipy_expm, 500),
                "ndo_tuple": (step_tuple, 4_000),
                "ndo_numpy": (step_array, 4_000),
                "pinocchio_scipy_chen": (step_pinocchio_scipy, 400),
                "pinocchio_numpy_momentum": (step_momentum, 1_000),
                "ndo_momentum_tuple": (step_ndo_momentum, 10_000),
                "ndo_kalman_random_walk_tuple": (kalman_step("random_walk"), 10_000),
                "ndo_kalman_integrated_random_walk_tuple": (
                    kalman_step("integrated_random_walk"),
                    10_000,
                ),
                "pinocchio_numpy_momentum_exact": (step_momentum_exact, 1_000),
            },
            repeats=21,
        )
    )
    out["ratio_pinocchio_scipy_to_ndo_tuple"] = ratio(out["pinocchio_scipy_chen"], out["ndo_tuple"])
    out["ratio_pinocchio_scipy_to_ndo_numpy"] = ratio(out["pinocchio_scipy_chen"], out["ndo_numpy"])
    out["ratio_pinocchio_momentum_to_ndo_momentum"] = ratio(
        out["pinocchio_numpy_momentum_exact"], out["ndo_momentum_tuple"]
    )
    for disturbance in PANDA_DISTURBANCE_RATE:
        out[f"ratio_ndo_kalman_{disturbance}_to_ndo_momentum"] = ratio(
            out[f"ndo_kalman_{disturbance}_tuple"], out["ndo_momentum_tuple"]
        )
    out["ratio_pin_crba_to_ndo_inertia"] = ratio(out["pin_crba"], out["ndo_inertia"])
    out["ratio_pin_nle_to_ndo_bias"] = ratio(out["pin_nonlinear_effects"], out["ndo_bias"])

    # Observer.run over a long log (the motion repeated).
    reps = PANDA_RUN_ROWS // PANDA_STATES
    th_log, w_log, u_log = (np.tile(x, (reps, 1)) for x in (theta, dtheta, u))
    times = []
    for _ in range(7):
        run_obs = ndo.Observer(arm, c=PANDA_C, dt=H)
        t0 = time.perf_counter()
        run_obs.run(th_log, w_log, u_log)
        times.append(time.perf_counter() - t0)
    s = summary(times)
    out["run"] = {
        "rows": PANDA_RUN_ROWS,
        "seconds": s,
        "rows_per_second": PANDA_RUN_ROWS / s["median"],
        "rows_per_second_q1_q3": [PANDA_RUN_ROWS / s["q3"], PANDA_RUN_ROWS / s["q1"]],
    }
    return out


def main() -> None:
    import scipy

    try:
        import mujoco

        mj_version = mujoco.__version__
    except ImportError:
        mj_version = None
    results = {
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "mujoco": mj_version,
        "ndo": ndo.__version__,
        "step": bench_step(),
        "run": bench_run(),
        "simulate": bench_simulate(),
        "solve_ivp": bench_scipy(),
    }
    if mj_version:
        results["mujoco_bench"] = bench_mujoco()
    try:
        import pinocchio  # noqa: F401
    except ImportError:
        print("bench.py: pinocchio is not installed: no Panda figures", file=sys.stderr)
    else:
        results["panda"] = bench_panda()
    json.dump(results, sys.stdout, indent=2)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
