"""Python-side benchmarks of ndo against its obvious alternatives, measured
in one run on one machine; prints a JSON object (see benches/run).

Every figure is the median of repeated measurements with its spread (the
interquartile range); ratios compare figures from this same run.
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

import numpy as np

import ndo
import ndo._ndo

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "tests"))
from reference_impls import NumpyObserver, PythonObserver  # noqa: E402

ARM = ndo.TwoLinkArm.default()
H = 1e-3


def summary(samples: list[float]) -> dict[str, float]:
    q = statistics.quantiles(samples, n=4) if len(samples) > 1 else [samples[0]] * 3
    return {"median": statistics.median(samples), "q1": q[0], "q3": q[2], "n": len(samples)}


def per_call(fn, calls: int, repeats: int) -> dict[str, float]:
    """Seconds per call of fn(), timed over `calls` calls, `repeats` times."""
    times = timeit.repeat(fn, number=calls, repeat=repeats)
    return summary([t / calls for t in times])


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
    json.dump(results, sys.stdout, indent=2)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
