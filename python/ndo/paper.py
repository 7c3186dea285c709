"""`ndo paper`: the paper's Section IV in simulation, with figures and metrics.

Scenarios, all on the default arm with computed-torque control and the
revised friction (33)–(34) with (31)–(32) and l = 0.001:

* Figs. 3–6: square-wave references on both links, no compensation, the NDO
  at c = 50 (the paper's simulation) with the default method.
* Figs. 8–11: the paper's experiment in simulation: c = 1, tachometer noise
  on the velocity and a low-pass filter in front of the controller and the
  NDO, with and without the NDO's feed-forward (Fig. 7).
* The four discretizations on the Figs. 3–6 run, over a range of gains.
"""

from __future__ import annotations

import json
import math
import os
import sys
from dataclasses import asdict, dataclass, field
from typing import IO

import numpy as np

import ndo
from ndo.progress import stage

SAMPLE_TIME = ndo.DEFAULT_DT
PLANT_STEP = 1e-4
DURATION = 8.0
SETTLE = 0.5  # s excluded from the estimate metrics (start-up transient)
PAPER_C = ndo.DEFAULT_C
EXPERIMENT_C = 1.0
NOISE_STD = 0.01  # rad/s, tachometer noise
FILTER = ("butterworth", 100.0)  # Hz
SEED = 2000
C_SWEEP = tuple(float(c) for c in np.geomspace(0.3, 300.0, 13))
METHODS = tuple(ndo.METHODS)
COMPARE_C = 20.0  # a gain at which all four methods run at 1 kHz


@dataclass
class LinkMetrics:
    rms_error_rel: float
    peak_error_rel: float
    peak_friction: float


@dataclass
class Scenario:
    c: float
    method: str
    compensation: bool
    noise_std: float
    velocity_filter: tuple[str, float] | None
    links: list[LinkMetrics]
    steady_state_error: list[float]


@dataclass
class PaperMetrics:
    arm: dict[str, float]
    sample_time: float
    plant_step: float
    duration: float
    settle: float
    scenarios: dict[str, Scenario] = field(default_factory=dict)
    compensation_ratio: dict[str, list[float]] = field(default_factory=dict)
    discretizations: dict[str, object] = field(default_factory=dict)


def _scenario(
    arm: ndo.TwoLinkArm,
    sim: ndo.SimResult,
    c: float,
    method: str,
    comp: bool,
    noise: float,
    filt: tuple[str, float] | None,
) -> Scenario:
    rms, peak = ndo.estimate_error(sim.t, sim.d, sim.d_hat, t0=SETTLE)
    friction = np.abs(sim.d).max(axis=0)
    links = [
        LinkMetrics(float(rms[i] / friction[i]), float(peak[i] / friction[i]), float(friction[i]))
        for i in range(len(friction))
    ]
    ss = ndo.steady_state_error(sim.theta_ref, sim.theta)
    return Scenario(c, method, comp, noise, filt, links, [float(x) for x in ss])


def run(out_dir: str, stdout: IO[str] | None = None, stderr: IO[str] | None = None) -> PaperMetrics:
    """Runs every scenario, writes metrics.json and the figures to out_dir."""
    stdout = stdout if stdout is not None else sys.stdout
    stderr = stderr if stderr is not None else sys.stderr
    os.makedirs(out_dir, exist_ok=True)
    arm = ndo.TwoLinkArm.default()
    metrics = PaperMetrics(
        arm={k: getattr(arm, k) for k in ("j1", "j2", "j3", "x", "g1", "g2")},
        sample_time=SAMPLE_TIME,
        plant_step=PLANT_STEP,
        duration=DURATION,
        settle=SETTLE,
    )
    common = dict(dt=SAMPLE_TIME, plant_dt=PLANT_STEP, duration=DURATION)
    sims: dict[str, ndo.SimResult] = {}

    stage("[1/4] Figs. 3-6: square waves, no compensation, NDO at c = 50 (foh)", stderr)
    for comp in (False, True):
        key = "figs_3_6" + ("_compensated" if comp else "")
        sims[key] = ndo.simulate(arm, c=PAPER_C, compensation=comp, **common)
        metrics.scenarios[key] = _scenario(arm, sims[key], PAPER_C, "foh", comp, 0.0, None)

    stage(
        "[2/4] Figs. 8-11: c = 1, noisy tachometer, low-pass filter, with and without feed-forward",
        stderr,
    )
    for comp in (False, True):
        key = "figs_8_11" + ("_compensated" if comp else "_uncompensated")
        sims[key] = ndo.simulate(
            arm,
            c=EXPERIMENT_C,
            compensation=comp,
            velocity_noise=(NOISE_STD, NOISE_STD),
            seed=SEED,
            velocity_filter=FILTER,
            **common,
        )
        metrics.scenarios[key] = _scenario(
            arm, sims[key], EXPERIMENT_C, "foh", comp, NOISE_STD, FILTER
        )
    for label, off, on in (
        ("c=50, noise-free", "figs_3_6", "figs_3_6_compensated"),
        ("c=1, noisy + filter", "figs_8_11_uncompensated", "figs_8_11_compensated"),
    ):
        a, b = metrics.scenarios[off].steady_state_error, metrics.scenarios[on].steady_state_error
        metrics.compensation_ratio[label] = [x / y for x, y in zip(a, b, strict=True)]

    stage("[3/4] the four discretizations over c (same recorded run)", stderr)
    base = sims["figs_3_6"]
    peak = np.abs(base.d).max(axis=0)
    table: dict[str, list[list[float] | None]] = {m: [] for m in METHODS}
    limits: dict[str, dict[str, float | None]] = {m: {} for m in METHODS}
    traces: dict[str, np.ndarray] = {}
    for method in METHODS:
        for c in (*C_SWEEP, COMPARE_C, PAPER_C):
            try:
                obs = ndo.Observer(arm, c, SAMPLE_TIME, method)
            except ndo.UnstableMethodError:
                if c in C_SWEEP:
                    table[method].append(None)
                limits[method][f"{c:g}"] = ndo.stability_limit(arm, c, method)[0]
                continue
            d_hat = obs.run(base.theta, base.dtheta_measured, base.u)
            rms, _ = ndo.estimate_error(base.t, base.d, d_hat, t0=SETTLE)
            if c in C_SWEEP:
                table[method].append([float(r / p) for r, p in zip(rms, peak, strict=True)])
            if c == COMPARE_C:
                traces[method] = d_hat
            limits[method][f"{c:g}"] = obs.max_stable_dt
    metrics.discretizations = {
        "c": list(C_SWEEP),
        "rms_error_rel": table,
        "max_stable_dt": limits,
        "compare_c": COMPARE_C,
    }

    path = os.path.join(out_dir, "metrics.json")
    with open(path, "w", encoding="utf-8") as f:
        json.dump(_jsonable(asdict(metrics)), f, indent=2)
        f.write("\n")

    stage("[4/4] figures", stderr)
    try:
        from ndo import plotting
    except ImportError:
        stderr.write(
            "matplotlib is not installed: wrote metrics.json only. "
            "For the figures: pip install 'ndo[plot]'\n"
        )
    else:
        for name in plotting.paper_figures(out_dir, sims, traces, metrics.discretizations):
            stderr.write(f"  wrote {name}\n")
    print_table(metrics, stdout)
    stdout.write(f"\nmetrics: {path}\n")
    return metrics


def _jsonable(x: object) -> object:
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_jsonable(v) for v in x]
    return x


def print_table(m: PaperMetrics, out: IO[str]) -> None:
    out.write(
        "\nFriction estimate, relative to each link's peak friction (after the first "
        f"{m.settle:g} s), and steady-state position error\n\n"
    )
    head = f"{'scenario':<34}{'link':>5}{'RMS err':>10}{'peak err':>10}{'ss err (rad)':>14}"
    out.write(head + "\n" + "-" * len(head) + "\n")
    names = {
        "figs_3_6": "Figs 3-6: c=50, no comp.",
        "figs_3_6_compensated": "c=50, with comp.",
        "figs_8_11_uncompensated": "Figs 8-11: c=1, noise, no comp.",
        "figs_8_11_compensated": "Figs 8-11: c=1, noise, with comp.",
    }
    for key, label in names.items():
        s = m.scenarios[key]
        for i, link in enumerate(s.links):
            out.write(
                f"{label if i == 0 else '':<34}{i + 1:>5}{100 * link.rms_error_rel:>9.2f}%"
                f"{100 * link.peak_error_rel:>9.1f}%{s.steady_state_error[i]:>14.2e}\n"
            )
    out.write("\nSteady-state error without / with compensation:\n")
    for label, ratio in m.compensation_ratio.items():
        links = "   ".join(f"link {i + 1}: {r:7.1f}x" for i, r in enumerate(ratio))
        out.write(f"  {label:<22} {links}\n")
    d = m.discretizations
    out.write(
        f"\nDiscretizations at 1 kHz, RMS error (link 1) vs c "
        f"(— = refused as unstable):\n{'c':>8}" + "".join(f"{x:>9}" for x in METHODS) + "\n"
    )
    for j, c in enumerate(d["c"]):
        cells = []
        for method in METHODS:
            v = d["rms_error_rel"][method][j]
            cells.append(f"{'—':>9}" if v is None else f"{100 * v[0]:>8.2f}%")
        out.write(f"{c:>8.3g}" + "".join(cells) + "\n")
