"""Figures (needs matplotlib: ``pip install 'ndo[plot]'``)."""

from __future__ import annotations

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

LINKS = ("link 1", "link 2")
STYLE = {"figure.dpi": 110, "axes.grid": True, "grid.alpha": 0.3, "font.size": 9}


def _save(fig, out_dir: str, name: str) -> str:
    fig.tight_layout()
    path = os.path.join(out_dir, name)
    fig.savefig(path)
    plt.close(fig)
    return name


def velocity_and_friction(sim, out_dir: str, name: str = "fig03_04_velocity_friction.png") -> str:
    """Figs. 3 and 4: velocity and friction time histories, per link."""
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(2, 2, figsize=(9, 5), sharex=True)
        for i in range(2):
            axes[0, i].plot(sim.t, sim.dtheta[:, i], lw=0.8)
            axes[0, i].set(title=f"Fig. {3 + i}: {LINKS[i]}", ylabel="velocity (rad/s)")
            axes[1, i].plot(sim.t, sim.d[:, i], lw=0.8, color="C3")
            axes[1, i].set(xlabel="t (s)", ylabel="friction d (N·m)")
        return _save(fig, out_dir, name)


def friction_estimate(sim, out_dir: str, name: str = "fig05_06_friction_estimate.png") -> str:
    """Figs. 5 and 6: estimated against true friction, with a zoom on a reversal."""
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(2, 2, figsize=(9, 5))
        for i in range(2):
            ax = axes[0, i]
            ax.plot(sim.t, sim.d[:, i], lw=1.6, color="0.7", label="true d")
            ax.plot(sim.t, sim.d_hat[:, i], lw=0.8, color="C0", label="NDO estimate d̂")
            ax.set(title=f"Fig. {5 + i}: {LINKS[i]}, c = 50", xlabel="t (s)", ylabel="N·m")
            ax.legend(loc="upper right", fontsize=7)
            # Zoom on the first reversal after 1 s: where friction jumps.
            v = sim.dtheta[:, i]
            k0 = np.searchsorted(sim.t, 1.0)
            flips = np.nonzero(np.sign(v[k0:-1]) != np.sign(v[k0 + 1 :]))[0]
            k = k0 + (flips[0] if len(flips) else 0)
            window = slice(max(k - 40, 0), k + 80)
            z = axes[1, i]
            z.plot(sim.t[window], sim.d[window, i], lw=1.6, color="0.7", marker=".", ms=3)
            z.plot(sim.t[window], sim.d_hat[window, i], lw=0.8, color="C0", marker=".", ms=2)
            z.set(
                title="zoom on a velocity reversal (each dot a sample)",
                xlabel="t (s)",
                ylabel="N·m",
            )
        return _save(fig, out_dir, name)


def compensation(sim_off, sim_on, out_dir: str) -> list[str]:
    """Figs. 8–11: positions, estimated friction, velocities and inputs."""
    names = []
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
        for i in range(2):
            ax = axes[i]
            ax.plot(sim_on.t, sim_on.theta_ref[:, i], "-.", color="k", lw=0.8, label="reference")
            ax.plot(sim_off.t, sim_off.theta[:, i], "--", color="C3", lw=0.9, label="without NDO")
            ax.plot(sim_on.t, sim_on.theta[:, i], color="C0", lw=0.9, label="with NDO")
            ax.set(ylabel=f"θ{i + 1} (rad)", title=f"Fig. 8: position, {LINKS[i]}")
            ax.legend(loc="upper right", fontsize=7)
        axes[1].set_xlabel("t (s)")
        names.append(_save(fig, out_dir, "fig08_position.png"))

        fig, axes = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
        for i in range(2):
            axes[i].plot(sim_on.t, sim_on.d[:, i], color="0.7", lw=1.4, label="true d")
            axes[i].plot(sim_on.t, sim_on.d_hat[:, i], color="C0", lw=0.8, label="estimate d̂")
            axes[i].set(ylabel="N·m", title=f"Fig. 9: estimated friction, {LINKS[i]} (c = 1)")
            axes[i].legend(loc="upper right", fontsize=7)
        axes[1].set_xlabel("t (s)")
        names.append(_save(fig, out_dir, "fig09_friction_estimate.png"))

        fig, axes = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
        for i in range(2):
            axes[i].plot(
                sim_on.t,
                sim_on.dtheta_measured[:, i],
                color="C1",
                lw=0.6,
                label="filtered tachometer",
            )
            axes[i].plot(sim_on.t, sim_on.dtheta[:, i], color="k", lw=0.6, label="true")
            axes[i].set(ylabel="rad/s", title=f"Fig. 10: velocity with NDO, {LINKS[i]}")
            axes[i].legend(loc="upper right", fontsize=7)
        axes[1].set_xlabel("t (s)")
        names.append(_save(fig, out_dir, "fig10_velocity.png"))

        fig, axes = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
        for i in range(2):
            axes[i].plot(sim_off.t, sim_off.u[:, i], "--", color="C3", lw=0.7, label="without NDO")
            axes[i].plot(sim_on.t, sim_on.u[:, i], color="C0", lw=0.7, label="with NDO")
            axes[i].set(ylabel="N·m", title=f"Fig. 11: input, {LINKS[i]}")
            axes[i].legend(loc="upper right", fontsize=7)
        axes[1].set_xlabel("t (s)")
        names.append(_save(fig, out_dir, "fig11_input.png"))
    return names


def discretizations(
    base, traces: dict, metrics, out_dir: str, name: str = "discretizations.png"
) -> str:
    """The four methods at 1 kHz: error traces at one gain, RMS error over c."""
    d = metrics.discretizations
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(1, 2, figsize=(10, 4))
        ax = axes[0]
        window = (base.t >= 1.0) & (base.t <= 3.0)
        for method, d_hat in traces.items():
            ax.plot(base.t[window], (base.d - d_hat)[window, 0], lw=0.8, label=method)
        ax.set(title=f"link 1 error d − d̂ at c = {d['compare_c']:g}", xlabel="t (s)", ylabel="N·m")
        ax.set_yscale("symlog", linthresh=1e-4)
        ax.legend(fontsize=7)
        ax = axes[1]
        c = np.array(d["c"])
        for method, rows in d["rms_error_rel"].items():
            y = np.array([np.nan if r is None else r[0] for r in rows])
            ax.loglog(c, 100 * y, marker="o", ms=3, label=method)
        ax.axvline(50.0, color="k", lw=0.6, ls=":")
        ax.text(52, ax.get_ylim()[0] * 1.5, "paper's c", fontsize=7)
        ax.set(
            title="RMS error, link 1 (% of peak friction); gaps: refused as unstable",
            xlabel="c",
            ylabel="%",
        )
        ax.legend(fontsize=7)
        return _save(fig, out_dir, name)


def paper_figures(out_dir: str, sims: dict, base, traces: dict, metrics) -> list[str]:
    names = [
        velocity_and_friction(sims["figs_3_6"], out_dir),
        friction_estimate(sims["figs_3_6"], out_dir),
    ]
    names += compensation(sims["figs_8_11_uncompensated"], sims["figs_8_11_compensated"], out_dir)
    names.append(discretizations(base, traces, metrics, out_dir))
    return names


def simulation(sim, path: str) -> None:
    """One figure of a simulated run: positions, velocities, d and d̂, inputs."""
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(4, 2, figsize=(10, 8), sharex=True)
        for i in range(2):
            axes[0, i].plot(sim.t, sim.theta_ref[:, i], "-.", color="k", lw=0.7)
            axes[0, i].plot(sim.t, sim.theta[:, i], lw=0.8)
            axes[0, i].set(title=LINKS[i], ylabel="θ (rad)")
            axes[1, i].plot(sim.t, sim.dtheta_measured[:, i], lw=0.6)
            axes[1, i].set(ylabel="θ̇ measured (rad/s)")
            axes[2, i].plot(sim.t, sim.d[:, i], color="0.6", lw=1.4, label="d")
            axes[2, i].plot(sim.t, sim.d_hat[:, i], lw=0.8, label="d̂")
            axes[2, i].set(ylabel="N·m")
            axes[2, i].legend(fontsize=7)
            axes[3, i].plot(sim.t, sim.u[:, i], lw=0.7)
            axes[3, i].set(ylabel="u", xlabel="t (s)")
        fig.tight_layout()
        fig.savefig(path)
        plt.close(fig)
