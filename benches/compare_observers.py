"""How accurate each observer is, at each gain and velocity-noise level, on MuJoCo logs.

Research for choosing an observer and its gain automatically. MuJoCo is the plant and the
source of the true disturbance, through the helpers of the tests (tests/mujoco_arm.py for the
planar two-link arm, tests/mujoco_urdf.py for the Panda and the UR5): computed-torque loops at
1 kHz with joint damping, frictionloss (MuJoCo's dry friction) and a load step, logged with
d = qfrc_passive + qfrc_constraint + qfrc_applied at t_k⁻ (the truth the observer's
d̂_k = step(θ_k, θ̇_k, u_{k−1}) estimates; see those modules). The observers get ndo's model of
the same arm, armature included (the Panda's fingers locked, as ndo.SerialArm.from_urdf does).

For every log and every velocity-noise level (white Gaussian noise of RMS 0, 0.01 and
0.05 rad/s added to the logged θ̇ the observer sees, from fixed seeds; θ, u and the truth stay
noise-free), every observer runs at every gain c in GAINS:

* chen-paper: Chen's NDO with the paper's Y = c [[1, 0], [1, 1]] (the two-link arm only);
* chen-cI: Chen's NDO with Y = c·I (gain=c·I on the two-link arm, c= on the others);
* momentum: the generalized-momentum observer, L = c·I.

The estimate is scored as the observer returns it (filter "plain": no smoothing). The metric
is, per joint, RMS(d − d̂)/RMS(d) over t ≥ 0.5 s (the start-up transient discarded); a run
counts as diverged if d̂ has a non-finite value or exceeds HUGE times the largest |d|, and as
refused if ndo raises. For each (log, noise level) the report gives the whole table, the best
(observer, c) per joint, and the single choices within 10 % of the best on every joint (or, if
none, the one whose worst joint is closest to its best); then the same question across logs.

Run from the repository root, with ndo and MuJoCo installed (the test extras):

    python benches/compare_observers.py

It prints the markdown report, writes it to /tmp/compare_observers.md and the raw numbers to
/tmp/compare_observers.json. Everything is deterministic; it takes a few seconds (NumPy's BLAS
kept on one thread).
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests"))

import mujoco_arm as ma  # noqa: E402
import mujoco_urdf as mu  # noqa: E402
import ndo  # noqa: E402

DT = 1e-3  # s, the sample time of the logs and the observers
DURATION = 5.0  # s per log
T_SETTLE = 0.5  # s; the metric is taken from here on
GAINS = (1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0)
NOISE = (0.0, 0.01, 0.05)  # rad/s, RMS of the noise on the velocities the observer sees
NOISE_SEED = 20240601  # with the log's and the level's index, through a SeedSequence
NEAR = 0.10  # "within 10 % of the best"
HUGE = 1e3  # max |d̂| beyond HUGE · max |d| counts as diverged
TRAJECTORY_SEED = 2  # the URDF arms' sums of sines (as in tests/test_mujoco_urdf.py)

MD_PATH = "/tmp/compare_observers.md"
JSON_PATH = "/tmp/compare_observers.json"

# The paper's friction, (31)-(32), as MuJoCo damping and frictionloss (tests/test_mujoco.py).
TWO_LINK_DAMPING = (0.00676, 0.0088)  # N·m·s/rad
TWO_LINK_FRICTIONLOSS = (0.0541, 0.0176)  # N·m
TWO_LINK_LOAD = ma.Load((0.3, -0.2), start=1.1)
URDF_LOADS = {
    "panda": mu.Load((0.0, 3.0, 0.0, -2.0, 0.0, 0.5, 0.0), start=1.5),
    "ur5": mu.Load((0.0, 5.0, -3.0, 0.0, 0.0, 0.0), start=1.5),
}

# The estimate as it is scored; only "plain" (no post-filtering) for now.
FILTERS: dict[str, Callable[[np.ndarray], np.ndarray]] = {"plain": lambda d_hat: d_hat}


@dataclass(frozen=True)
class Log:
    """A closed-loop log with its true disturbance and the model the observer is given."""

    name: str
    description: str
    arm: ndo.TwoLinkArm | ndo.SerialArm
    t: np.ndarray
    theta: np.ndarray
    dtheta: np.ndarray
    u: np.ndarray
    d: np.ndarray
    info: dict

    @property
    def joints(self) -> int:
        return self.theta.shape[1]


def two_link_log() -> Log:
    links = ma.Links()  # g = 0, MuJoCo's armature = ndo's a1, a2
    run = ma.run_closed_loop(
        links,
        damping=TWO_LINK_DAMPING,
        frictionloss=TWO_LINK_FRICTIONLOSS,
        duration=DURATION,
        dt=DT,
        substeps=10,
        load=TWO_LINK_LOAD,
    )
    description = (
        "planar two-link arm (tests/mujoco_arm.py), g = 0, the paper's damping and "
        f"frictionloss, load {TWO_LINK_LOAD.torque} N·m from {TWO_LINK_LOAD.start} s, "
        "square-wave references, MuJoCo at 0.1 ms"
    )
    return Log(
        "two-link",
        description,
        links.ndo_arm(),
        run.t,
        run.theta,
        run.dtheta,
        run.u,
        run.d,
        {},
    )


def urdf_log(name: str) -> Log:
    robot = mu.ROBOTS[name]
    trajectory = mu.Trajectory.random(robot.centre, seed=TRAJECTORY_SEED, speed=1.0)
    load = URDF_LOADS[name]
    run = mu.run_closed_loop(robot, trajectory, duration=DURATION, dt=DT, substeps=5, load=load)
    description = (
        f"{name} (tests/mujoco_urdf.py), armature {robot.armature}, damping {robot.damping}, "
        f"frictionloss {robot.frictionloss}, load {load.torque} N·m from {load.start} s, "
        "sums of sines up to 1 rad/s per joint, MuJoCo at 0.2 ms"
    )
    info = {"constraint_rows_other_than_friction": run.info["constraint_rows"]}
    return Log(name, description, robot.arm(), run.t, run.theta, run.dtheta, run.u, run.d, info)


def observers(log: Log) -> dict[str, Callable[[float], ndo.Observer]]:
    """name: c ↦ a fresh observer on the log's model."""
    arm, n = log.arm, log.joints
    if isinstance(arm, ndo.TwoLinkArm):
        return {
            "chen-paper": lambda c: ndo.Observer(arm, c=c, dt=DT),
            "chen-cI": lambda c: ndo.Observer(arm, dt=DT, gain=c * np.eye(n)),
            "momentum": lambda c: ndo.Observer(arm, c=c, dt=DT, observer="momentum"),
        }
    return {
        "chen-cI": lambda c: ndo.Observer(arm, c=c, dt=DT),
        "momentum": lambda c: ndo.Observer(arm, c=c, dt=DT, observer="momentum"),
    }


def noisy_velocities(log: Log, log_index: int, level_index: int) -> np.ndarray:
    sigma = NOISE[level_index]
    if sigma == 0.0:
        return log.dtheta.copy()
    rng = np.random.default_rng([NOISE_SEED, log_index, level_index])
    return log.dtheta + rng.normal(0.0, sigma, log.dtheta.shape)


def relative_rms(log: Log, d_hat: np.ndarray) -> np.ndarray:
    after = log.t >= T_SETTLE
    d = log.d[after]
    err = d - d_hat[after]
    return np.sqrt(np.mean(err**2, axis=0)) / np.sqrt(np.mean(d**2, axis=0))


def score(
    log: Log, make: Callable[[float], ndo.Observer], c: float, dtheta: np.ndarray
) -> list[dict]:
    """One observer at one gain on one (noisy) log: per filter, the metric per joint and the
    status ("ok", "diverged" or "refused: ...")."""
    try:
        d_hat = make(c).run(log.theta, dtheta, log.u)
    except (ndo.NdoError, ValueError, FloatingPointError) as exc:
        status = f"refused: {type(exc).__name__}: {exc}"
        return [{"filter": f, "status": status, "error": None} for f in FILTERS]
    rows = []
    for filt, apply in FILTERS.items():
        estimate = apply(d_hat)
        finite = bool(np.all(np.isfinite(estimate)))
        huge = finite and float(np.abs(estimate).max()) > HUGE * float(np.abs(log.d).max())
        error = relative_rms(log, estimate).tolist() if finite else None
        rows.append(
            {"filter": filt, "status": "ok" if finite and not huge else "diverged", "error": error}
        )
    return rows


def evaluate(log: Log, log_index: int) -> list[dict]:
    """Every observer × gain × filter at every noise level on the log."""
    cases = []
    makers = observers(log)
    for level_index, sigma in enumerate(NOISE):
        dtheta = noisy_velocities(log, log_index, level_index)
        rows = [
            {"observer": name, "c": c, **row}
            for name, make in makers.items()
            for c in GAINS
            for row in score(log, make, c, dtheta)
        ]
        cases.append({"noise": sigma, "rows": rows, **summarize(rows, log.joints)})
    return cases


def usable(row: dict) -> bool:
    return row["status"] == "ok" and row["error"] is not None


def pick(row: dict) -> dict:
    return {"observer": row["observer"], "c": row["c"], "filter": row["filter"]}


def summarize(rows: list[dict], joints: int) -> dict:
    """The best row per joint, the rows within NEAR of it on every joint, and the row whose
    worst joint is closest to that joint's best (the minimax choice)."""
    ok = [r for r in rows if usable(r)]
    best = []
    for j in range(joints):
        top = min(ok, key=lambda r: r["error"][j])
        best.append({**pick(top), "error": top["error"][j]})
    best_values = np.array([b["error"] for b in best])
    for r in rows:
        r["worst_ratio"] = float(np.max(np.array(r["error"]) / best_values)) if usable(r) else None
    near = [
        {**pick(r), "worst_ratio": r["worst_ratio"]}
        for r in sorted(ok, key=lambda r: r["worst_ratio"])
        if r["worst_ratio"] <= 1.0 + NEAR
    ]
    minimax = min(ok, key=lambda r: r["worst_ratio"])
    return {
        "best_per_joint": best,
        "within_10_percent": near,
        "minimax": {**pick(minimax), "worst_ratio": minimax["worst_ratio"]},
    }


def across(logs: list[Log], results: dict, noise_indices: list[int]) -> list[dict]:
    """For the (log, noise level) cases given, every (observer, c) that runs on all of them
    (Chen's c·I and the momentum observer), ranked by its worst ratio to the per-joint best
    over all joints of all those cases."""
    ratio: dict[tuple[str, float, str], float] = {}
    count: dict[tuple[str, float, str], int] = {}
    for log in logs:
        for k in noise_indices:
            for r in results[log.name]["cases"][k]["rows"]:
                key = (r["observer"], r["c"], r["filter"])
                worst = math.inf if r["worst_ratio"] is None else r["worst_ratio"]
                ratio[key] = max(ratio.get(key, 0.0), worst)
                count[key] = count.get(key, 0) + 1
    total = len(logs) * len(noise_indices)
    ranked = sorted((v, key) for key, v in ratio.items() if count[key] == total)
    return [
        {"observer": o, "c": c, "filter": f, "worst_ratio": v if math.isfinite(v) else None}
        for v, (o, c, f) in ranked
    ]


def fmt(x: float | None) -> str:
    if x is None:
        return "—"
    if not math.isfinite(x):
        return str(x)
    return f"{x:.3g}" if x >= 1e-3 else f"{x:.2e}"


def choice(entry: dict) -> str:
    """(observer, c), with the filter unless it is plain."""
    filt = entry.get("filter", "plain")
    return f"{entry['observer']} c={entry['c']:g}" + ("" if filt == "plain" else f" {filt}")


def markdown(logs: list[Log], results: dict, seconds_logs: float) -> str:
    lines = [
        "# Observer accuracy on MuJoCo logs",
        "",
        "Metric: per joint RMS(d − d̂)/RMS(d) over t ≥ "
        f"{T_SETTLE} s; {DURATION} s logs at {1 / DT:g} Hz; the estimate as returned "
        "(filter: plain). **Bold**: the best in its column. worst/best: the row's largest "
        "ratio to the per-joint best. Velocity noise: white Gaussian on the θ̇ the observer "
        "sees (the truth is noise-free).",
        "",
    ]
    for log in logs:
        res = results[log.name]
        lines += [f"## {log.name}", "", log.description + ".", ""]
        lines.append(
            "RMS(d) per joint after the transient, N·m: " + ", ".join(fmt(v) for v in res["rms_d"])
        )
        lines.append("")
        for case in res["cases"]:
            lines += table(log, case)
    lines += summary(logs, results)
    lines += ["", f"(MuJoCo {mujoco.__version__}; logging took {seconds_logs:.1f} s.)", ""]
    return "\n".join(lines)


def table(log: Log, case: dict) -> list[str]:
    n = log.joints
    heads = [f"j{j + 1}" for j in range(n)]
    lines = [
        f"### {log.name}, velocity noise {case['noise']:g} rad/s",
        "",
        "| observer | c | " + " | ".join(heads) + " | worst/best | status |",
        "|---|---:|" + "---:|" * n + "---:|---|",
    ]
    best = [b["error"] for b in case["best_per_joint"]]
    for r in case["rows"]:
        cells = []
        for j in range(n):
            if r["error"] is None:
                cells.append("—")
                continue
            v = r["error"][j]
            cells.append(f"**{fmt(v)}**" if v == best[j] else fmt(v))
        status = r["status"] if not r["status"].startswith("refused") else "refused"
        lines.append(
            f"| {r['observer']}{'' if r['filter'] == 'plain' else ' ' + r['filter']} | "
            f"{r['c']:g} | " + " | ".join(cells) + f" | {fmt(r['worst_ratio'])} | {status} |"
        )
    lines += ["", "Best per joint:", "", "| joint | observer | c | RMS(d − d̂)/RMS(d) |"]
    lines.append("|---|---|---:|---:|")
    for j, b in enumerate(case["best_per_joint"]):
        lines.append(f"| j{j + 1} | {b['observer']} | {b['c']:g} | {fmt(b['error'])} |")
    lines.append("")
    if case["within_10_percent"]:
        names = ", ".join(
            f"{choice(e)} ({fmt(e['worst_ratio'])})" for e in case["within_10_percent"]
        )
        lines.append(f"Within 10 % of the best on every joint (worst/best): {names}.")
    else:
        m = case["minimax"]
        lines.append(
            f"No single choice is within 10 % of the best on every joint; the closest is "
            f"{choice(m)}, worst joint at {fmt(m['worst_ratio'])}× its best."
        )
    diverged = [choice(r) for r in case["rows"] if r["status"] != "ok"]
    lines.append("Diverged or refused: " + (", ".join(diverged) if diverged else "none") + ".")
    lines.append("")
    return lines


def summary(logs: list[Log], results: dict) -> list[str]:
    lines = [
        "## Summary",
        "",
        "Per log and noise level: the minimax single choice (worst/best over the joints) and "
        "how many choices are within 10 % of the best on every joint.",
        "",
        "| log | noise, rad/s | minimax choice | worst/best | within 10 % |",
        "|---|---:|---|---:|---:|",
    ]
    for log in logs:
        for case in results[log.name]["cases"]:
            m = case["minimax"]
            lines.append(
                f"| {log.name} | {case['noise']:g} | {choice(m)} | {fmt(m['worst_ratio'])} | "
                f"{len(case['within_10_percent'])} |"
            )
    lines += [
        "",
        "One choice for every log (chen-cI and momentum, which run on every arm): the three "
        "best by their worst ratio to the per-joint best over all joints of all the logs.",
        "",
        "| noise, rad/s | 1st | 2nd | 3rd |",
        "|---|---|---|---|",
    ]
    for sigma in NOISE:
        ranked = results["across"][str(sigma)][:3]
        cells = [f"{choice(e)} ({fmt(e['worst_ratio'])})" for e in ranked]
        lines.append(f"| {sigma:g} | " + " | ".join(cells) + " |")
    ranked = results["across"]["all"][:3]
    cells = [f"{choice(e)} ({fmt(e['worst_ratio'])})" for e in ranked]
    lines.append("| all levels | " + " | ".join(cells) + " |")
    return lines


def main() -> None:
    start = time.perf_counter()
    logs = [two_link_log(), urdf_log("panda"), urdf_log("ur5")]
    seconds_logs = time.perf_counter() - start
    results: dict = {}
    for i, log in enumerate(logs):
        after = log.t >= T_SETTLE
        rms_d = np.sqrt(np.mean(log.d[after] ** 2, axis=0)).tolist()
        results[log.name] = {
            "description": log.description,
            "joints": log.joints,
            "rms_d": rms_d,
            "info": log.info,
            "cases": evaluate(log, i),
        }
    results["across"] = {str(sigma): across(logs, results, [k]) for k, sigma in enumerate(NOISE)}
    results["across"]["all"] = across(logs, results, list(range(len(NOISE))))
    report = markdown(logs, results, seconds_logs)
    seconds = time.perf_counter() - start
    results["settings"] = {
        "dt": DT,
        "duration": DURATION,
        "t_settle": T_SETTLE,
        "gains": list(GAINS),
        "noise": list(NOISE),
        "noise_seed": NOISE_SEED,
        "trajectory_seed": TRAJECTORY_SEED,
        "near": NEAR,
        "huge": HUGE,
        "filters": list(FILTERS),
        "mujoco": mujoco.__version__,
        "seconds": seconds,
    }
    print(report)
    with open(MD_PATH, "w", encoding="utf-8") as f:
        f.write(report)
    with open(JSON_PATH, "w", encoding="utf-8") as f:
        json.dump(results, f, indent=1)
    print(f"wrote {MD_PATH} and {JSON_PATH} in {seconds:.1f} s", file=sys.stderr)


if __name__ == "__main__":
    main()
