"""How close ndo's automatic choice (ndo.choose_observer, --observer auto) comes to the best
observer at the best gain, on the MuJoCo logs of benches/compare_observers.py.

For every log (planar two-link arm, Panda, UR5) and velocity-noise level (0, 0.01 and
0.05 rad/s RMS), every observer runs at every gain of a grid and is scored against the
truth: Chen's observer (the paper's Y on the two-link arm, and Y = c·I), the momentum
observer, and the Kalman filter with a random-walk and an integrated-random-walk disturbance
and with a random-walk disturbance per configuration (told the measured velocity noise, σ_w
over quarter decades from 0.01 to 1000). Then
choose_observer picks an observer and per-joint gains from the log alone, and its error is
divided by the best error any of those reached on the same joint. The report gives the
ratios per joint (≤ 1.10 is the target) and the figure of the best error per observer
family.

    python benches/auto_choice.py [--figure PATH]

Prints the markdown report (also /tmp/auto_choice.md; raw numbers in /tmp/auto_choice.json).
Deterministic (fixed noise seeds); about a minute.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import compare_observers as co  # noqa: E402

import ndo  # noqa: E402

KALMAN_RATES = tuple(10.0 ** (k / 4) for k in range(-8, 13))
#: The angle noises the filter measuring θ is tried at, rad (the logs' θ is exact).
ANGLE_NOISES = (1e-9, 1e-8, 1e-7, 1e-6, 1e-5)
TARGET = 1.10
MD_PATH = "/tmp/auto_choice.md"
JSON_PATH = "/tmp/auto_choice.json"


def families(log: co.Log, sigma: np.ndarray) -> dict[str, list[tuple[str, ndo.Observer]]]:
    """family: [(setting, observer)] over the grids."""
    out: dict[str, list[tuple[str, ndo.Observer]]] = {}
    for name, make in co.observers(log).items():
        out[name] = [(f"c={c:g}", make(c)) for c in co.GAINS]
    # The Kalman filters: name and the keyword that sets them apart.
    variants = {
        "kalman-per-configuration": {"per_configuration": True},
        "kalman-random_walk": {"disturbance": "random_walk"},
        "kalman-integrated_random_walk": {"disturbance": "integrated_random_walk"},
    }
    for name, variant in variants.items():
        out[name] = [
            (
                f"σ_w={s:.3g}",
                ndo.Observer(
                    log.arm,
                    dt=co.DT,
                    observer="kalman",
                    velocity_noise=sigma,
                    disturbance_rate=s,
                    **variant,
                ),
            )
            for s in KALMAN_RATES
        ]
    out["kalman-position"] = [
        (
            f"σ_q={q:.0e}, σ_w={s:.3g}",
            ndo.Observer(
                log.arm,
                dt=co.DT,
                observer="kalman",
                velocity_noise=sigma,
                disturbance_rate=s,
                position_noise=q,
            ),
        )
        for q in ANGLE_NOISES
        for s in KALMAN_RATES
    ]
    return out


def case(log: co.Log, log_index: int, level: int) -> dict:
    dtheta = co.noisy_velocities(log, log_index, level)
    noise = ndo.noise_level(dtheta)
    sigma = np.maximum(np.asarray(noise.sigma), ndo.auto.NOISE_FLOOR)
    best: dict[str, np.ndarray] = {}
    for family, runs in families(log, sigma).items():
        errors = []
        for _, obs in runs:
            d_hat = obs.run(log.theta, dtheta, log.u)
            if np.all(np.isfinite(d_hat)):
                errors.append(co.relative_rms(log, d_hat))
        best[family] = np.min(errors, axis=0)
    best_any = np.min(list(best.values()), axis=0)
    start = time.perf_counter()
    choice = ndo.choose_observer(log.arm, log.theta, dtheta, log.u, co.DT, noise=noise)
    seconds = time.perf_counter() - start
    auto = co.relative_rms(log, choice.build(log.arm, co.DT).run(log.theta, dtheta, log.u))
    return {
        "log": log.name,
        "noise": co.NOISE[level],
        "best": {f: v.tolist() for f, v in best.items()},
        "best_any": best_any.tolist(),
        "auto": auto.tolist(),
        "ratio": (auto / best_any).tolist(),
        "picked": choice.family,
        "settings": {k: v for k, v in choice.settings.items() if k != "velocity_noise"},
        "seconds": seconds,
        "explain": choice.explain(),
    }


def markdown(cases: list[dict]) -> str:
    lines = [
        "| log | velocity noise (rad/s) | auto picked | auto / best, per joint | worst | "
        "auto's time (s) |",
        "|---|---|---|---|---|---|",
    ]
    for c in cases:
        ratios = " ".join(f"{r:.2f}" for r in c["ratio"])
        worst = max(c["ratio"])
        mark = "" if worst <= TARGET else " **(> 1.10)**"
        lines.append(
            f"| {c['log']} | {c['noise']:g} | {c['picked']} | {ratios} | {worst:.2f}{mark} | "
            f"{c['seconds']:.1f} |"
        )
    lines += [
        "",
        "Best relative RMS error RMS(d − d̂)/RMS(d) per family (the best gain per joint), "
        "mean over joints:",
        "",
    ]
    names = list(dict.fromkeys(n for c in cases for n in c["best"]))
    lines.append("| log | noise | " + " | ".join(names) + " | auto |")
    lines.append("|---|---|" + "---|" * (len(names) + 1))
    for c in cases:
        cells = [f"{np.mean(c['best'][n]):.4f}" if n in c["best"] else "–" for n in names]
        lines.append(
            f"| {c['log']} | {c['noise']:g} | "
            + " | ".join(cells)
            + f" | {np.mean(c['auto']):.4f} |"
        )
    return "\n".join(lines)


def figure(cases: list[dict], path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    logs = list(dict.fromkeys(c["log"] for c in cases))
    # One order and one colour per family on every panel.
    families = list(dict.fromkeys(f for c in cases for f in c["best"]))
    colours = dict(zip(families, plt.rcParams["axes.prop_cycle"].by_key()["color"], strict=False))
    fig, axes = plt.subplots(1, len(logs), figsize=(4.2 * len(logs), 3.6), sharey=True)
    for ax, name in zip(np.atleast_1d(axes), logs, strict=True):
        mine = [c for c in cases if c["log"] == name]
        x = np.arange(len(mine))
        width = 0.8 / (len(families) + 1)
        for i, f in enumerate(families):
            ax.bar(
                x + i * width,
                [np.mean(c["best"].get(f, [np.nan])) for c in mine],
                width,
                label=f,
                color=colours[f],
            )
        ax.bar(
            x + len(families) * width,
            [np.mean(c["auto"]) for c in mine],
            width,
            label="auto",
            color="black",
        )
        ax.set_xticks(x + 0.4 - width / 2, [f"{c['noise']:g} rad/s" for c in mine])
        ax.set_yscale("log")
        ax.set_title(name)
        ax.grid(axis="y", alpha=0.3)
    np.atleast_1d(axes)[0].set_ylabel("RMS(d − d̂) / RMS(d), mean over joints")
    handles, labels = np.atleast_1d(axes)[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="center right", fontsize=8)
    fig.suptitle("Best error of each observer at its best gain, and auto's choice")
    fig.tight_layout(rect=(0, 0, 0.84, 1))
    fig.savefig(path, dpi=120)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--figure", help="write the figure (PNG) here")
    args = parser.parse_args()
    logs = [co.two_link_log(), co.urdf_log("panda"), co.urdf_log("ur5")]
    cases = [case(log, i, level) for i, log in enumerate(logs) for level in range(len(co.NOISE))]
    report = markdown(cases)
    print(report)
    with open(MD_PATH, "w") as f:
        f.write(report + "\n")
    with open(JSON_PATH, "w") as f:
        json.dump(cases, f, indent=1)
    if args.figure:
        figure(cases, args.figure)


if __name__ == "__main__":
    main()
