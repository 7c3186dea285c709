"""Figures (needs matplotlib: ``pip install 'ndo[plot]'``).

Every public function here draws one figure of several panels and returns
its :class:`matplotlib.figure.Figure`, in the style of python-control, with
one convention for where it draws:

* ``ax=None`` (the default): into a new figure (a plain ``Figure``, not a
  pyplot one: nothing here imports pyplot);
* ``ax=`` an array of Axes (any nesting: a list, the result of
  ``fig.subplots``, ...) with as many Axes as the figure has panels, in the
  order of the shape each function documents: into those Axes, which must
  share one figure (or subfigure); that figure gets the title and legend
  and is returned.

Nothing here selects a backend, so the module works headless and inside an
interactive session alike; :func:`save` writes a figure to a file.

A figure takes what it says from its data: a :class:`ndo.SimResult` (or any
object with its attributes) records the gain ``c``, the sample time ``dt``,
the ``method``, whether it ran with ``compensation``, its ``velocity_noise``
(per joint) and its ``velocity_filter``, and every title is made from
those. Arrays are time-first, ``(T, n)``; the number of joints n comes from
their shape.

Sign convention: d is what acts on the arm (J θ̈ + G = T + d), so friction is
negative while θ̇ > 0.
"""

from __future__ import annotations

import itertools
import math
import os
import textwrap
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from typing import Any, cast

import matplotlib
import numpy as np
from matplotlib.figure import Figure

STYLE: dict[str, Any] = {
    "figure.dpi": 110,
    "savefig.dpi": 110,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "font.size": 9,
    "legend.fontsize": 8,
    "axes.titlesize": 9,
    "figure.titlesize": 10,
}

D = r"$d$"
D_HAT = r"$\hat{d}$"
DTHETA = r"$\dot{\theta}$"
TRUE_COLOR = "0.65"
ON_COLOR = "C0"
OFF_COLOR = "C3"
#: A new figure's width per joint column, inches, up to MAX_WIDTH in all.
MAX_WIDTH = 18.0

_FILTER_NAMES = {
    "lowpass": "first-order low-pass",
    "first-order": "first-order low-pass",
    "butterworth": "2nd-order Butterworth",
}


def _link(i: int) -> str:
    return f"link {i + 1}"


def _paper_figure(first: int, i: int, n: int) -> str:
    """The paper's figure number of link i's panel, as a title prefix: it
    numbers the panels of its two links consecutively (Figs. 3 and 4, 5 and
    6). An arm with another number of joints has no paper figure."""
    return f"Fig. {first + i}: " if n == 2 else ""


def _gain_text(c: float) -> str:
    c = float(c)
    return f"c = {c:g}" if math.isfinite(c) else "a gain matrix Y"


def _dt_text(dt: float) -> str:
    return f"h = {1e3 * float(dt):g} ms"


def _noise_text(noise: float | Sequence[float]) -> str:
    values = [float(v) for v in np.atleast_1d(np.asarray(noise, dtype=float))]
    if all(v == 0.0 for v in values):
        return "noise-free velocity"
    if len(set(values)) == 1:
        return f"velocity noise {values[0]:g} rad/s RMS"
    return "velocity noise " + ", ".join(f"{v:g}" for v in values) + " rad/s RMS"


def _filter_text(spec: tuple[str, float] | None) -> str:
    if spec is None:
        return "no velocity filter"
    kind, hz = spec
    return f"{_FILTER_NAMES.get(kind, kind)} velocity filter at {hz:g} Hz"


def _compensation_text(run: Any) -> str:
    return "compensation " + ("on" if run.compensation else "off")


def describe(run: Any, compensation: bool | None = True) -> str:
    """One line naming a run from what it records: gain, method, sample
    time, velocity noise and filter and (unless compensation is None)
    whether the estimate was fed forward."""
    parts = [
        f"{_gain_text(run.c)} ({run.method})",
        _dt_text(run.dt),
        _noise_text(run.velocity_noise),
        _filter_text(run.velocity_filter),
    ]
    if compensation is not None:
        parts.append(_compensation_text(run))
    return ", ".join(parts)


@contextmanager
def _style() -> Iterator[None]:
    with matplotlib.rc_context(cast(Any, STYLE)):
        yield


def _joints(*arrays: np.ndarray) -> int:
    """The number of joints of time-first (T, n) arrays, which must agree."""
    counts = {np.shape(a)[1] if np.ndim(a) == 2 else None for a in arrays}
    if len(counts) != 1 or None in counts:
        shapes = ", ".join(str(np.shape(a)) for a in arrays)
        raise ValueError(f"expected time-first (T, n) arrays with one n, got shapes {shapes}")
    return cast(int, counts.pop())


def _width(per_joint: float, n: int) -> float:
    return min(per_joint * n, MAX_WIDTH)


def _axes(
    ax: Any,
    shape: tuple[int, int],
    figsize: tuple[float, float],
    what: str,
    **subplots: Any,
) -> tuple[Figure, np.ndarray]:
    """The figure and the rows × columns of Axes to draw into: new ones if ax
    is None, else ax's (see the module's documentation). what names the
    panels' layout for an error message."""
    if ax is None:
        fig = Figure(figsize=figsize, layout="constrained")
        return fig, fig.subplots(*shape, squeeze=False, **subplots)
    axes = np.asarray(ax, dtype=object)
    rows, cols = shape
    if axes.size != rows * cols:
        raise ValueError(
            f"ax: expected {rows * cols} Axes ({what}: {rows}×{cols}), "
            f"got {axes.size} (shape {axes.shape})"
        )
    figures = {id(a.figure) for a in axes.flat}
    if len(figures) != 1:
        raise ValueError(f"ax: the {axes.size} Axes must belong to one figure, not {len(figures)}")
    return axes.flat[0].figure, axes.reshape(shape)


def _suptitle(fig: Figure, what: str, *details: str) -> None:
    """A figure title: what the figure shows, then the run's details, each
    wrapped to the figure's width so that nothing is cut off."""
    size = matplotlib.rcParams["figure.titlesize"]
    points = float(size) if isinstance(size, int | float) else 10.0
    # About 0.55 em per character in the default sans-serif font.
    width = max(40, int(fig.get_figwidth() * 72 / (0.55 * points)) - 4)
    lines = [textwrap.fill(what, width)] + [textwrap.fill(d, width) for d in details]
    fig.suptitle("\n".join(lines))


def save(fig: Figure, path: str) -> str:
    """Writes fig to path (the format from its extension); returns path."""
    with _style():
        fig.savefig(path)
    return path


def _reversal_window(sim, i: int, t_from: float = 1.0, before: int = 15, after: int = 60):
    """Samples around the largest jump of d on link i after t_from: where
    friction changes sign and the observer has most to catch up."""
    k0 = int(np.searchsorted(sim.t, t_from))
    jumps = np.abs(np.diff(sim.d[k0:, i]))
    k = k0 + 1 + int(np.argmax(jumps)) if len(jumps) else k0
    return slice(max(k - before, 0), min(k + after, len(sim.t)))


# --- Figs. 3-6 ----------------------------------------------------------------


def velocity_and_friction(sim, *, ax: Any = None) -> Figure:
    """Figs. 3 and 4: velocity and friction time histories, per link.

    ax: None, or 2 × n Axes (rows: velocity, friction; a column per joint).
    """
    n = _joints(sim.dtheta, sim.d)
    with _style():
        fig, axes = _axes(
            ax, (2, n), (_width(4.5, n), 5.2), "velocity and friction × joint", sharex=True
        )
        for i in range(n):
            axes[0, i].plot(sim.t, sim.dtheta[:, i], lw=0.8)
            axes[0, i].set(
                title=f"{_paper_figure(3, i, n)}{_link(i)}", ylabel=f"velocity {DTHETA} (rad/s)"
            )
            axes[1, i].plot(sim.t, sim.d[:, i], lw=0.8, color="C3")
            axes[1, i].set(xlabel="t (s)", ylabel=f"friction {D} (N·m)")
        _suptitle(fig, "Velocity and friction", describe(sim))
    return fig


def friction_estimate(sim, *, ax: Any = None) -> Figure:
    """Figs. 5 and 6: estimated against true friction, with a zoom on the
    largest friction jump of each link (one dot per sample).

    ax: None, or 2 × n Axes (rows: the whole run, the zoom; a column per joint).
    """
    n = _joints(sim.d, sim.d_hat)
    with _style():
        fig, axes = _axes(ax, (2, n), (_width(4.5, n), 5.6), "whole run and zoom × joint")
        for i in range(n):
            a = axes[0, i]
            a.plot(sim.t, sim.d[:, i], lw=1.8, color=TRUE_COLOR, label=f"true {D}")
            a.plot(sim.t, sim.d_hat[:, i], lw=0.8, color=ON_COLOR, label=f"NDO estimate {D_HAT}")
            a.set(title=f"{_paper_figure(5, i, n)}{_link(i)}", xlabel="t (s)", ylabel="N·m")
            w = _reversal_window(sim, i)
            a.axvspan(sim.t[w][0], sim.t[w][-1], color="C1", alpha=0.25, lw=0)
            z = axes[1, i]
            z.plot(sim.t[w], sim.d[w, i], lw=1.8, color=TRUE_COLOR, marker=".", ms=4)
            z.plot(sim.t[w], sim.d_hat[w, i], lw=0.8, color=ON_COLOR, marker=".", ms=2.5)
            z.set(
                title=f"zoom on the shaded window: {_link(i)}'s largest friction jump",
                xlabel="t (s)",
                ylabel="N·m",
            )
        handles, labels = axes[0, 0].get_legend_handles_labels()
        fig.legend(handles, labels, loc="outside lower center", ncols=2)
        _suptitle(fig, "Friction estimate", describe(sim))
    return fig


# --- Figs. 8-11 ---------------------------------------------------------------


def _settled_error(sim, i: int) -> float:
    """Largest |reference − position| of link i over the last quarter of each
    finished interval in which its reference is constant."""
    ref = sim.theta_ref[:, i]
    edges = np.flatnonzero(np.diff(ref) != 0) + 1
    bounds = np.concatenate([[0], edges])
    worst = 0.0
    for a, b in itertools.pairwise(bounds):
        tail = slice(a + 3 * (b - a) // 4, b)
        if b - a >= 4:
            worst = max(worst, float(np.abs(ref[tail] - sim.theta[tail, i]).max()))
    return worst


def _comparison_title(fig: Figure, what: str, sim_off: Any, sim_on: Any) -> None:
    """The title of a with/without figure: the shared settings once, or each
    run's settings if they differ in more than compensation."""
    shared = describe(sim_on, compensation=None)
    if describe(sim_off, compensation=None) == shared:
        _suptitle(fig, f"{what}, without the NDO (compensation off) and with it (on)", shared)
    else:
        _suptitle(
            fig,
            what,
            f"without NDO: {describe(sim_off)}",
            f"with NDO: {describe(sim_on)}",
        )


def position(sim_off, sim_on, *, ax: Any = None) -> Figure:
    """Fig. 8: positions with and without the NDO's feed-forward, and the
    tracking errors, where the steady-state error shows.

    ax: None, or 2 × n Axes (rows: position, tracking error; a column per joint).
    """
    n = _joints(sim_off.theta, sim_on.theta)
    with _style():
        fig, axes = _axes(
            ax, (2, n), (_width(4.5, n), 6), "position and tracking error × joint", sharex=True
        )
        for i in range(n):
            a = axes[0, i]
            a.plot(sim_on.t, sim_on.theta_ref[:, i], "-.", color="k", lw=0.8, label="reference")
            a.plot(
                sim_off.t, sim_off.theta[:, i], "--", color=OFF_COLOR, lw=0.9, label="without NDO"
            )
            a.plot(sim_on.t, sim_on.theta[:, i], color=ON_COLOR, lw=0.9, label="with NDO")
            a.set(title=f"Fig. 8: position, {_link(i)}", ylabel=rf"$\theta_{{{i + 1}}}$ (rad)")
            e = axes[1, i]
            e.plot(
                sim_off.t,
                sim_off.theta_ref[:, i] - sim_off.theta[:, i],
                "--",
                color=OFF_COLOR,
                lw=0.9,
            )
            e.plot(sim_on.t, sim_on.theta_ref[:, i] - sim_on.theta[:, i], color=ON_COLOR, lw=0.9)
            limit = 3.0 * max(_settled_error(s, i) for s in (sim_off, sim_on))
            if limit > 0:
                e.set_ylim(-limit, limit)
            e.set(
                title=f"tracking error (reference − position), {_link(i)}, y zoomed",
                xlabel="t (s)",
                ylabel="rad",
            )
        handles, labels = axes[0, 0].get_legend_handles_labels()
        fig.legend(handles, labels, loc="outside lower center", ncols=3)
        _comparison_title(fig, "Position", sim_off, sim_on)
    return fig


def compensated_friction(sim_on, *, ax: Any = None) -> Figure:
    """Fig. 9: the friction the NDO estimates while its estimate is fed forward.

    ax: None, or n Axes (one row per joint).
    """
    n = _joints(sim_on.d, sim_on.d_hat)
    with _style():
        fig, grid = _axes(ax, (n, 1), (9, 2.5 * n), "one row per joint", sharex=True)
        axes = grid[:, 0]
        for i in range(n):
            axes[i].plot(sim_on.t, sim_on.d[:, i], color=TRUE_COLOR, lw=1.4, label=f"true {D}")
            axes[i].plot(
                sim_on.t, sim_on.d_hat[:, i], color=ON_COLOR, lw=0.8, label=f"estimate {D_HAT}"
            )
            axes[i].set(ylabel="N·m", title=f"Fig. 9: estimated friction, {_link(i)}")
        axes[-1].set_xlabel("t (s)")
        handles, labels = axes[0].get_legend_handles_labels()
        fig.legend(handles, labels, loc="outside lower center", ncols=2)
        _suptitle(fig, "Friction estimate", describe(sim_on))
    return fig


def velocity(sim_on, *, ax: Any = None) -> Figure:
    """Fig. 10: the velocity the controller and the NDO see (noisy and
    filtered) against the true one, and their difference, which the two
    overlapping curves hide: noise plus the filter's lag at every step.

    ax: None, or 2 × n Axes (rows: velocities, their difference; a column
    per joint).
    """
    n = _joints(sim_on.dtheta, sim_on.dtheta_measured)
    with _style():
        fig, axes = _axes(
            ax,
            (2, n),
            (_width(4.5, n), 6),
            "velocity and difference × joint",
            sharex=True,
            height_ratios=[3, 2],
        )
        for i in range(n):
            a = axes[0, i]
            a.plot(sim_on.t, sim_on.dtheta[:, i], color="k", lw=1.2, label="true")
            a.plot(
                sim_on.t,
                sim_on.dtheta_measured[:, i],
                color="C1",
                lw=0.6,
                label="measured (noisy, filtered)",
            )
            a.set(title=f"Fig. 10: velocity, {_link(i)}", ylabel="rad/s")
            diff = sim_on.dtheta_measured[:, i] - sim_on.dtheta[:, i]
            rms = float(np.sqrt(np.mean(diff**2)))
            axes[1, i].plot(sim_on.t, diff, color="C1", lw=0.6)
            axes[1, i].set(
                title=f"measured − true ({rms:.2g} rad/s RMS)", xlabel="t (s)", ylabel="rad/s"
            )
        handles, labels = axes[0, 0].get_legend_handles_labels()
        fig.legend(handles, labels, loc="outside lower center", ncols=2)
        _suptitle(fig, "Velocity seen by the controller and the NDO", describe(sim_on))
    return fig


def inputs(sim_off, sim_on, *, ax: Any = None) -> Figure:
    """Fig. 11: inputs with and without the NDO, which overlap (they are
    a hundred times the friction), and below them their difference next to
    the NDO's feed-forward −d̂. At rest both loops must supply the same
    friction torque, the uncompensated one through its position error and
    the compensated one through −d̂, so the difference stays small while
    −d̂ carries the friction.

    ax: None, or 2 × n Axes (rows: inputs, difference and feed-forward; a
    column per joint).
    """
    n = _joints(sim_off.u, sim_on.u)
    with _style():
        fig, axes = _axes(
            ax,
            (2, n),
            (_width(4.5, n), 6),
            "input and difference × joint",
            sharex=True,
            height_ratios=[3, 2],
        )
        for i in range(n):
            a = axes[0, i]
            a.plot(sim_off.t, sim_off.u[:, i], "--", color=OFF_COLOR, lw=0.9, label="without NDO")
            a.plot(sim_on.t, sim_on.u[:, i], color=ON_COLOR, lw=0.7, label="with NDO")
            a.set(title=f"Fig. 11: input, {_link(i)}", ylabel="N·m")
            b = axes[1, i]
            b.plot(
                sim_on.t,
                sim_on.u[:, i] - sim_off.u[:, i],
                color="C2",
                lw=0.7,
                label="difference, with − without",
            )
            b.plot(
                sim_on.t,
                -sim_on.d_hat[:, i],
                color="k",
                lw=0.6,
                alpha=0.7,
                label=f"feed-forward −{D_HAT}",
            )
            b.set(
                title=f"input difference and feed-forward, {_link(i)}",
                xlabel="t (s)",
                ylabel="N·m",
            )
        handles, labels = axes[0, 0].get_legend_handles_labels()
        more, more_labels = axes[1, 0].get_legend_handles_labels()
        fig.legend(handles + more, labels + more_labels, loc="outside lower center", ncols=4)
        _comparison_title(fig, "Motor input", sim_off, sim_on)
    return fig


# --- discretizations ----------------------------------------------------------


def discretizations(
    base, traces: dict[str, np.ndarray], results: dict[str, Any], *, ax: Any = None
) -> Figure:
    """The four methods over one recorded run, base, at its sample time:
    their error traces on link 1 at one gain (``results["compare_c"]``) and
    the RMS error over the gains ``results["c"]`` (``results["rms_error_rel"]``:
    per method, one row of per-joint errors per gain, None where refused),
    with the run's own c marked.

    ax: None, or 2 Axes (the traces, the RMS error over c).
    """
    with _style():
        fig, grid = _axes(ax, (1, 2), (10, 4.4), "traces, RMS error over c")
        axes = grid[0]
        a = axes[0]
        window = (base.t >= 1.0) & (base.t <= 3.0)
        for method, d_hat in traces.items():
            a.plot(base.t[window], (base.d - d_hat)[window, 0], lw=0.8, label=method)
        a.set(
            title=rf"link 1 error $d - \hat{{d}}$ at c = {results['compare_c']:g}",
            xlabel="t (s)",
            ylabel="N·m (symmetric log scale)",
        )
        a.set_yscale("symlog", linthresh=1e-4)
        a.legend(loc="lower left")
        a = axes[1]
        c = np.array(results["c"])
        for method, rows in results["rms_error_rel"].items():
            y = np.array([np.nan if r is None else r[0] for r in rows])
            a.loglog(c, 100 * y, marker="o", ms=3, label=method)
        a.axvline(base.c, color="k", lw=0.6, ls=":")
        a.annotate(
            f"the run's\nc = {base.c:g}",
            xy=(base.c, 0.02),
            xycoords=("data", "axes fraction"),
            xytext=(4, 0),
            textcoords="offset points",
            fontsize=8,
        )
        a.set(
            title="RMS error, link 1, % of peak friction\n(a missing point: refused as unstable)",
            xlabel="c",
            ylabel="%",
        )
        a.legend(loc="upper left")
        _suptitle(
            fig,
            f"The four discretizations at {_dt_text(base.dt)}, over one recorded run "
            f"(recorded with {_gain_text(base.c)}, {base.method})",
            f"{_noise_text(base.velocity_noise)}, {_filter_text(base.velocity_filter)}, "
            f"{_compensation_text(base)}",
        )
    return fig


# --- the whole set, and one simulated run -------------------------------------


def paper_figures(
    out_dir: str, sims: dict, traces: dict[str, np.ndarray], discretization_results: dict
) -> list[str]:
    """Every figure of ``ndo paper``, written to out_dir; returns the file names."""
    base = sims["figs_3_6"]
    off, on = sims["figs_8_11_uncompensated"], sims["figs_8_11_compensated"]
    figures = {
        "fig03_04_velocity_friction.png": velocity_and_friction(base),
        "fig05_06_friction_estimate.png": friction_estimate(base),
        "fig08_position.png": position(off, on),
        "fig09_friction_estimate.png": compensated_friction(on),
        "fig10_velocity.png": velocity(on),
        "fig11_input.png": inputs(off, on),
        "discretizations.png": discretizations(base, traces, discretization_results),
    }
    for name, fig in figures.items():
        save(fig, os.path.join(out_dir, name))
    return list(figures)


def simulation(sim, *, ax: Any = None) -> Figure:
    """One figure of a simulated run: positions, velocities, d and d̂, inputs.

    ax: None, or 4 × n Axes (rows: position, velocity, d and d̂, input; a
    column per joint).
    """
    n = _joints(sim.theta, sim.dtheta, sim.dtheta_measured, sim.d, sim.d_hat, sim.u)
    with _style():
        fig, axes = _axes(
            ax, (4, n), (_width(5.0, n), 8.5), "position, velocity, d, input × joint", sharex=True
        )
        for i in range(n):
            j = i + 1
            axes[0, i].plot(sim.t, sim.theta_ref[:, i], "-.", color="k", lw=0.7, label="reference")
            axes[0, i].plot(sim.t, sim.theta[:, i], lw=0.8, label="position")
            axes[0, i].set(title=_link(i), ylabel=rf"$\theta_{{{j}}}$ (rad)")
            axes[1, i].plot(sim.t, sim.dtheta[:, i], color="k", lw=1.0, label="true")
            axes[1, i].plot(sim.t, sim.dtheta_measured[:, i], color="C1", lw=0.6, label="measured")
            axes[1, i].set(ylabel=rf"$\dot{{\theta}}_{{{j}}}$ (rad/s)")
            axes[2, i].plot(sim.t, sim.d[:, i], color=TRUE_COLOR, lw=1.6, label=f"true {D}")
            axes[2, i].plot(sim.t, sim.d_hat[:, i], lw=0.8, label=f"estimate {D_HAT}")
            axes[2, i].set(ylabel=f"{D}, {D_HAT} (N·m)")
            axes[3, i].plot(sim.t, sim.u[:, i], lw=0.7)
            axes[3, i].set(ylabel=rf"input $u_{{{j}}}$", xlabel="t (s)")
        for row in range(3):
            axes[row, -1].legend(loc="best")
        _suptitle(fig, "Simulated closed loop", describe(sim))
    return fig
