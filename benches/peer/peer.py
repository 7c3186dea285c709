"""ndo beside mikhel1984/ext_observer: the shared log, ndo from Python, and the reports.

run.sh drives it; the subcommands are

* ``log OUT.csv``: the input every implementation reads. 10 s at 1 kHz of a smooth motion of
  ndo's default two-link arm (``ndo.TwoLinkArm.default()``, horizontal) with a constant
  disturbance d = (0.3, -0.2) N·m from t = 0 on (both libraries start from d̂ = 0 and see it
  first at their second sample, so the start-up is a step response). Per row: θ, θ̇, the
  torque at the sample (``tau``, what the peer's observers take) and the torque averaged over
  the period after the sample (``u``, the held input of ndo's contract
  d̂_k = step(θ_k, θ̇_k, u_{k−1})), both from the arm's exact inverse dynamics: the same
  physical motion in each library's own terms.
* ``time LOG PASSES ROUND``: ndo's ``Observer.run`` (per row) and ``Observer.step`` (per call)
  from Python, one JSON line per observer and way, as the C++ and Rust harnesses print them.
* ``estimates LOG OUT.csv``: ndo's estimates from Python (``Observer.run``).
* ``compare LOG REF.csv EST.csv ...``: how far each estimate is from d, and from REF's.
* ``summarize JSONL ...``: the timing table: medians over rounds, and the ratio peer / ndo per
  round (their median and range).
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import ndo

DT = 1e-3
SECONDS = 10.0
STEP_AT = 0.0
STEADY_FROM = 1.0
DISTURBANCE = (0.3, -0.2)
GAIN = 50.0
VELOCITY_NOISE = 0.01
DISTURBANCE_RATE = 1.0

# The motion: θ1 = A1 sin(ω1 t), θ2 = O2 + A2 sin(ω2 t + φ2).
A1, W1 = 0.8, 2.0
O2, A2, W2, PHI2 = 0.4, 1.0, 1.5, 0.3


def motion(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """θ, θ̇, θ̈ at times t, each of shape (len(t), 2)."""
    s1, c1 = np.sin(W1 * t), np.cos(W1 * t)
    s2, c2 = np.sin(W2 * t + PHI2), np.cos(W2 * t + PHI2)
    theta = np.column_stack([A1 * s1, O2 + A2 * s2])
    dtheta = np.column_stack([A1 * W1 * c1, A2 * W2 * c2])
    ddtheta = np.column_stack([-A1 * W1 * W1 * s1, -A2 * W2 * W2 * s2])
    return theta, dtheta, ddtheta


def inverse_dynamics(arm: ndo.TwoLinkArm, t: np.ndarray) -> tuple[np.ndarray, ...]:
    """θ, θ̇ and J(θ) θ̈ + G(θ, θ̇) (eq. 15, as ndo's TwoLinkArm) at times t."""
    theta, dtheta, ddtheta = motion(t)
    c2, s2 = np.cos(theta[:, 1]), np.sin(theta[:, 1])
    xc = arm.x * c2
    j11, j12, j22 = arm.j1 + 2.0 * xc, arm.j2 + xc, arm.j3
    hs = arm.x * s2
    w1, w2 = dtheta[:, 0], dtheta[:, 1]
    g12 = arm.g2 * np.cos(theta[:, 0] + theta[:, 1])
    torque = np.column_stack(
        [
            j11 * ddtheta[:, 0]
            + j12 * ddtheta[:, 1]
            - hs * (2.0 * w1 + w2) * w2
            + arm.g1 * np.cos(theta[:, 0])
            + g12,
            j12 * ddtheta[:, 0] + j22 * ddtheta[:, 1] + hs * w1 * w1 + g12,
        ]
    )
    return theta, dtheta, torque


def make_log(out: Path) -> None:
    """Writes the shared log (see the module's docstring)."""
    arm = ndo.TwoLinkArm.default()
    rows = round(SECONDS / DT)
    k = np.arange(rows)
    t = k * DT
    theta, dtheta, torque = inverse_dynamics(arm, t)
    # The check that these are ndo's Coriolis terms: C(θ, θ̇) θ̇ from ndo itself.
    for i in (0, rows // 3, rows - 1):
        c = np.asarray(arm.coriolis(tuple(theta[i]), tuple(dtheta[i])))
        _, _, ours = inverse_dynamics(arm, t[i : i + 1])
        _, _, accel = motion(t[i : i + 1])
        xc = arm.x * math.cos(theta[i, 1])
        j = np.array([[arm.j1 + 2 * xc, arm.j2 + xc], [arm.j2 + xc, arm.j3]])
        expected = j @ accel[0] + c @ dtheta[i]
        if not np.allclose(ours[0], expected, rtol=1e-13, atol=1e-15):
            sys.exit(f"inverse dynamics disagree with ndo's model at row {i}")
    d = np.where((k >= round(STEP_AT / DT))[:, None], np.array(DISTURBANCE), 0.0)
    tau = torque - d
    # The torque held over [t_k, t_k + h] that moves the arm exactly as tau(t) does: its mean,
    # by 8-point Gauss-Legendre (d is constant over each period).
    nodes, weights = np.polynomial.legendre.leggauss(8)
    mean = np.zeros_like(torque)
    for node, weight in zip(nodes, weights, strict=True):
        _, _, at_node = inverse_dynamics(arm, t + 0.5 * DT * (node + 1.0))
        mean += 0.5 * weight * at_node
    u = mean - d
    with out.open("w") as f:
        f.write(
            f"# arm j1={arm.j1!r} j2={arm.j2!r} j3={arm.j3!r} x={arm.x!r} "
            f"g1={arm.g1!r} g2={arm.g2!r}\n"
        )
        f.write(f"# dt={DT!r}\n")
        f.write("t,theta1,theta2,dtheta1,dtheta2,tau1,tau2,u1,u2,d1,d2\n")
        table = np.column_stack([t, theta, dtheta, tau, u, d])
        np.savetxt(f, table, delimiter=",", fmt="%.17g")


def read_log(path: Path) -> dict[str, np.ndarray]:
    """The columns of a CSV file by name (lines starting with # skipped)."""
    lines = [line for line in path.read_text().splitlines() if not line.startswith("#")]
    names = lines[0].split(",")
    table = np.loadtxt(lines[1:], delimiter=",", ndmin=2)
    return {name: np.ascontiguousarray(table[:, i]) for i, name in enumerate(names)}


def pairs(log: dict[str, np.ndarray], name: str) -> np.ndarray:
    """Columns name1, name2 as a (T, 2) array."""
    return np.ascontiguousarray(np.column_stack([log[f"{name}1"], log[f"{name}2"]]))


def observers() -> dict[str, ndo.Observer]:
    """ndo's observers at the comparison's gains."""
    arm = ndo.TwoLinkArm.default()
    return {
        "momentum": ndo.Observer(arm, c=GAIN, dt=DT, observer="momentum"),
        "chen_cI": ndo.Observer(arm, dt=DT, gain=GAIN * np.eye(2)),
        "chen_paper": ndo.Observer(arm, c=GAIN, dt=DT),
        "kalman": ndo.Observer(
            arm,
            dt=DT,
            observer="kalman",
            velocity_noise=VELOCITY_NOISE,
            disturbance_rate=DISTURBANCE_RATE,
        ),
    }


def time_python(log_path: Path, passes: int, round_no: int) -> None:
    """Prints the median time per row of run() and per call of step(), per observer."""
    log = read_log(log_path)
    theta, dtheta, u = pairs(log, "theta"), pairs(log, "dtheta"), pairs(log, "u")
    rows = len(theta)
    # step() takes u_{k−1}: the input held over the period that just ended.
    held = np.vstack([np.zeros((1, 2)), u[:-1]])
    calls = [
        (tuple(map(float, a)), tuple(map(float, b)), tuple(map(float, c)))
        for a, b, c in zip(theta, dtheta, held, strict=True)
    ]
    obs = observers()
    timings: dict[tuple[str, str], list[float]] = {}

    def run_pass(o: ndo.Observer) -> float:
        o.reset()
        start = time.perf_counter_ns()
        o.run(theta, dtheta, u, u0=(0.0, 0.0))
        return (time.perf_counter_ns() - start) / rows

    def step_pass(o: ndo.Observer) -> float:
        o.reset()
        step = o.step
        start = time.perf_counter_ns()
        for th, w, uk in calls:
            step(th, w, uk)
        return (time.perf_counter_ns() - start) / rows

    for o in obs.values():  # warm-up
        run_pass(o)
        step_pass(o)
    for _ in range(passes):
        for name, o in obs.items():
            timings.setdefault(("ndo_py_run", name), []).append(run_pass(o))
            timings.setdefault(("ndo_py_step", name), []).append(step_pass(o))
    for (impl, name), ns in timings.items():
        q1, _, q3 = statistics.quantiles(ns, n=4)
        record = {
            "impl": impl,
            "observer": name,
            "round": round_no,
            "median_ns": statistics.median(ns),
            "q1_ns": q1,
            "q3_ns": q3,
            "passes": passes,
            "steps_per_pass": rows,
        }
        print(json.dumps(record))


def estimates(log_path: Path, out: Path) -> None:
    """Writes ndo's estimates from Python's Observer.run, one column pair per observer."""
    log = read_log(log_path)
    theta, dtheta, u = pairs(log, "theta"), pairs(log, "dtheta"), pairs(log, "u")
    columns = [log["t"]]
    header = ["t"]
    for name, o in observers().items():
        columns.append(o.run(theta, dtheta, u, u0=(0.0, 0.0)))
        header += [f"{name}1", f"{name}2"]
    np.savetxt(
        out,
        np.column_stack(columns),
        delimiter=",",
        fmt="%.17g",
        header=",".join(header),
        comments="",
    )


def time_constant(t: np.ndarray, err: np.ndarray, size: float) -> float:
    """Time until |err| first falls below size/e, s."""
    below = np.nonzero(np.abs(err) <= size / math.e)[0]
    return float(t[below[0]]) if below.size else math.nan


def decay_rate(t: np.ndarray, err: np.ndarray, size: float, floor: float) -> float:
    """The rate of the exponential decay of |err| from `size`, 1/s: a least-squares line
    through ln|err| over the samples, within the first 0.2 s, with |err| between 100 `floor`
    and size/2 (the start-up transient's clean exponential)."""
    a = np.abs(err)
    use = (t > 0) & (t <= 0.2) & (a <= 0.5 * size) & (a >= 100.0 * floor)
    if np.count_nonzero(use) < 3:
        return math.nan
    slope = np.polyfit(t[use], np.log(a[use]), 1)[0]
    return float(-slope)


def compare(log_path: Path, paths: list[Path]) -> None:
    """Markdown: each estimate's error against d; then each other file's estimates against the
    first file's of the same observer."""
    log = read_log(log_path)
    t, d = log["t"], pairs(log, "d")
    files: list[dict[str, np.ndarray]] = []
    for path in paths:
        data = read_log(path)
        if not np.array_equal(data["t"], t):
            sys.exit(f"{path}: its rows are not the log's")
        files.append(
            {
                f"{path.stem}:{name[:-1]}": pairs(data, name[:-1])
                for name in data
                if name != "t" and name.endswith("1")
            }
        )
    steady = t >= STEADY_FROM
    start = (t > 0) & (t < 0.1)
    print(
        f"| estimate | RMS error, t ≥ {STEADY_FROM:g} s (joint 1, 2), N·m | max error, "
        f"t ≥ {STEADY_FROM:g} s | time to 1/e of d (joint 1, 2), ms | fitted decay rate, 1/s "
        "(momentum observer) |"
    )
    print("|---|---|---|---|---|")
    for key, e in (item for f in files for item in f.items()):
        err = d - e
        rms = np.sqrt(np.mean(err[steady] ** 2, axis=0))
        worst = np.max(np.abs(err[steady]), axis=0)
        size = np.abs(np.array(DISTURBANCE))
        tau = [1e3 * time_constant(t, err[:, j], size[j]) for j in range(2)]
        # One exponential only for the momentum observer (L = c I); the others mix rates.
        if key.endswith(":momentum"):
            rate = ", ".join(f"{decay_rate(t, err[:, j], size[j], worst[j]):.1f}" for j in range(2))
        else:
            rate = "–"
        print(
            f"| {key} | {rms[0]:.2e}, {rms[1]:.2e} | {worst[0]:.2e}, {worst[1]:.2e} | "
            f"{tau[0]:.0f}, {tau[1]:.0f} | {rate} |"
        )
    print()
    print(
        "| pair | max difference, 0 < t < 0.1 s (joint 1, 2), N·m | "
        f"max difference, t ≥ {STEADY_FROM:g} s |"
    )
    print("|---|---|---|")
    reference = files[0]
    ref_stem = next(iter(reference)).split(":")[0]
    for other in files[1:]:
        for a, ea in other.items():
            b = f"{ref_stem}:{a.split(':')[1]}"
            if b not in reference:
                continue
            diff = np.abs(ea - reference[b])
            early, late = np.max(diff[start], axis=0), np.max(diff[steady], axis=0)
            print(f"| {a} vs {b} | {early[0]:.2e}, {early[1]:.2e} | {late[0]:.2e}, {late[1]:.2e} |")


def summarize(paths: list[Path]) -> None:
    """Markdown: per (impl, observer) the median over rounds; ratios to ndo's Rust per round."""
    records = [json.loads(line) for p in paths for line in p.read_text().splitlines() if line]
    timing = [r for r in records if "median_ns" in r]
    allocs = {
        (r["impl"], r["observer"]): r["allocs_per_step"] for r in records if "allocs_per_step" in r
    }
    by: dict[tuple[str, str], dict[int, float]] = {}
    for r in timing:
        by.setdefault((r["impl"], r["observer"]), {})[r["round"]] = r["median_ns"]
    rounds = sorted({r["round"] for r in timing})
    rows = [
        ("Momentum observer, c = 50", "momentum", "momentum"),
        ("Chen NDO, Y = 50 I (peer: DisturbanceObserver)", "chen_cI", "chen_cI"),
        (
            "Chen NDO, paper's Y = 50 [[1,0],[1,1]] (ndo only; vs the peer's Y = 50 I)",
            "chen_cI",
            "chen_paper",
        ),
        ("Disturbance Kalman filter", "kalman", "kalman"),
    ]

    def med(impl: str, name: str) -> float:
        values = by.get((impl, name), {})
        return statistics.median(values.values()) if values else math.nan

    def ratio(impl_a: str, a: str, impl_b: str, b: str) -> tuple[float, float, float]:
        per = [
            by[(impl_a, a)][r] / by[(impl_b, b)][r]
            for r in rounds
            if r in by.get((impl_a, a), {}) and r in by.get((impl_b, b), {})
        ]
        if not per:
            return math.nan, math.nan, math.nan
        return statistics.median(per), min(per), max(per)

    print(
        f"Rounds: {len(rounds)}. Times are ns per step, the median over rounds of each "
        "round's median pass.\n"
    )
    print(
        "| observer | peer C++ | ndo Rust | peer / ndo Rust (range over rounds) | "
        "ndo Python run(), per row | ndo Python step(), per call | peer allocs / step |"
    )
    print("|---|---|---|---|---|---|---|")
    for label, peer_name, ndo_name in rows:
        r, lo, hi = ratio("peer_cpp", peer_name, "ndo_rust", ndo_name)
        alloc = allocs.get(("peer_cpp", peer_name), math.nan)
        print(
            f"| {label} | {med('peer_cpp', peer_name):.1f} | {med('ndo_rust', ndo_name):.1f} | "
            f"{r:.2f}× ({lo:.2f}–{hi:.2f}) | {med('ndo_py_run', ndo_name):.1f} | "
            f"{med('ndo_py_step', ndo_name):.0f} | {alloc:g} |"
        )
    mc = med("peer_cpp", "model_calls")
    alloc = allocs.get(("peer_cpp", "model_calls"), math.nan)
    print(f"| (peer: M, C and G calls of the model alone) | {mc:.1f} | | | | | {alloc:g} |")
    ndo_allocs = {k[1]: v for k, v in allocs.items() if k[0] == "ndo_rust"}
    if ndo_allocs:
        print(
            "\nndo Rust heap allocations per step: "
            + ", ".join(f"{k} {v:g}" for k, v in ndo_allocs.items())
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("log")
    p.add_argument("out", type=Path)
    p = sub.add_parser("time")
    p.add_argument("log", type=Path)
    p.add_argument("passes", type=int)
    p.add_argument("round", type=int, nargs="?", default=0)
    p = sub.add_parser("estimates")
    p.add_argument("log", type=Path)
    p.add_argument("out", type=Path)
    p = sub.add_parser("compare")
    p.add_argument("log", type=Path)
    p.add_argument("estimates", type=Path, nargs="+")
    p = sub.add_parser("summarize")
    p.add_argument("jsonl", type=Path, nargs="+")
    args = parser.parse_args()
    if args.command == "log":
        make_log(args.out)
    elif args.command == "time":
        time_python(args.log, args.passes, args.round)
    elif args.command == "estimates":
        estimates(args.log, args.out)
    elif args.command == "compare":
        compare(args.log, args.estimates)
    else:
        summarize(args.jsonl)


if __name__ == "__main__":
    main()
