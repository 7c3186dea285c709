"""`ndo compare`: every observer at the gains auto picks for it (and any gains the user
lists) over one log, in one table; scored against the truth when the log carries it
(ndo simulate's d1, d2, ... columns), and always by the truth-free prediction error that
auto ranks them by (ndo.auto)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

import ndo
from ndo.auto import Choice, choose, describe, one_period_disturbance, prediction_score


@dataclass(frozen=True)
class Run:
    """One observer over the log: its name, settings and estimate, and its scores per
    joint (prediction error always, error against the truth if the log has one)."""

    name: str
    settings: dict[str, Any]
    d_hat: np.ndarray
    prediction: np.ndarray
    error: np.ndarray | None


@dataclass(frozen=True)
class Comparison:
    """Every run, the auto choice, and the truth if known."""

    runs: list[Run]
    choice: Choice
    t: np.ndarray
    truth: np.ndarray | None

    def table(self) -> str:
        """A markdown table: one row per observer, RMS per joint, N·m."""
        n = self.runs[0].d_hat.shape[1]
        joints = " | ".join(f"joint {i + 1}" for i in range(n))
        truth = self.truth is not None
        what = "RMS(d − d̂)" if truth else "prediction error (RMS, no truth in the log)"
        lines = [
            f"{what}, N·m; auto picked {self.choice.family}",
            "",
            f"| observer | settings | {joints} | mean |",
            "|---|---|" + "---|" * (n + 1),
        ]
        for run in self.runs:
            values = run.error if truth and run.error is not None else np.sqrt(run.prediction)
            cells = " | ".join(f"{v:.4g}" for v in values)
            lines.append(
                f"| {run.name} | {describe(run.settings)} | {cells} | "
                f"{float(np.mean(values)):.4g} |"
            )
        return "\n".join(lines)

    def figure(self, path: str) -> None:
        """Each joint's estimates over time (and the truth, if known)."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        n = self.runs[0].d_hat.shape[1]
        fig, axes = plt.subplots(n, 1, figsize=(8, 1.9 * n + 0.6), sharex=True, squeeze=False)
        for i, ax in enumerate(axes[:, 0]):
            if self.truth is not None:
                ax.plot(self.t, self.truth[:, i], color="black", lw=1.4, label="d (truth)")
            for run in self.runs:
                ax.plot(self.t, run.d_hat[:, i], lw=0.8, label=run.name)
            ax.set_ylabel(f"joint {i + 1}\nN·m")
            ax.grid(alpha=0.3)
        axes[0, 0].legend(fontsize=7, ncol=3)
        axes[-1, 0].set_xlabel("t, s")
        fig.suptitle(f"ndo compare: auto picked {self.choice.family}")
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)


def compare(
    arm: ndo.Arm,
    t: np.ndarray,
    theta: np.ndarray,
    dtheta: np.ndarray,
    u: np.ndarray,
    dt: float,
    *,
    periods: np.ndarray | None = None,
    truth: np.ndarray | None = None,
    gains: tuple[float, ...] = (),
) -> Comparison:
    """Every observer family at its tuned gains, then Chen's and the momentum observer
    at each of `gains`; the truth (T, N), if given, is only used to score."""
    choice = choose(arm, theta, dtheta, u, dt, periods=periods)
    raw = one_period_disturbance(arm, theta, dtheta, u, dt, periods)
    skip = theta.shape[0] // 10
    settings = [
        (f"{family} (auto{', picked' if family == choice.family else ''})", s)
        for family, (_, s) in choice.scores.items()
    ]
    for c in gains:
        settings += [("chen", {"observer": "chen", "c": c})]
        settings += [("momentum", {"observer": "momentum", "c": c})]
    runs = []
    for name, s in settings:
        d_hat = ndo.Observer(arm, dt=dt, **s).run(theta, dtheta, u, dt=periods)
        error = None
        if truth is not None:
            error = np.sqrt(np.mean((d_hat[skip:] - truth[skip:]) ** 2, axis=0))
        runs.append(Run(name, s, d_hat, prediction_score(raw, d_hat, skip=skip), error))
    return Comparison(runs, choice, t, truth)
