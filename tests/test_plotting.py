"""ndo.plotting: where it draws (ax), what it returns, that it leaves the
backend alone, that the number of joints comes from the data and that titles
come from what a run records."""

import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from matplotlib.figure import Figure

import ndo
from ndo import plotting


@dataclass
class FakeRun:
    """What plotting reads of a SimResult, for any number of joints."""

    t: np.ndarray
    theta: np.ndarray
    dtheta: np.ndarray
    dtheta_measured: np.ndarray
    theta_ref: np.ndarray
    u: np.ndarray
    d: np.ndarray
    d_hat: np.ndarray
    c: float = 7.5
    dt: float = 2e-3
    method: str = "zoh"
    compensation: bool = False
    velocity_noise: tuple[float, ...] = (0.0, 0.0, 0.0)
    velocity_filter: tuple[str, float] | None = None


def fake_run(n: int = 3, seed: int = 0, **settings) -> FakeRun:
    """A run of 3 s with a square-wave reference and friction that jumps
    with the velocity's sign: every joint's arrays differ."""
    rng = np.random.default_rng(seed)
    dt = settings.get("dt", 2e-3)
    t = np.arange(0.0, 3.0, dt)
    k = np.arange(1, n + 1)
    theta_ref = 0.1 * k * np.sign(np.sin(2 * np.pi * t[:, None] / (1.0 + 0.3 * k)))
    theta = theta_ref + 0.01 * rng.standard_normal((len(t), n))
    dtheta = np.cos(2 * np.pi * t[:, None] * k)
    d = -0.05 * k * np.sign(dtheta)
    return FakeRun(
        t=t,
        theta=theta,
        dtheta=dtheta,
        dtheta_measured=dtheta + 0.001 * rng.standard_normal((len(t), n)),
        theta_ref=theta_ref,
        u=k * np.sin(t[:, None]),
        d=d,
        d_hat=d + 0.01 * rng.standard_normal((len(t), n)),
        **{"velocity_noise": (0.0,) * n, **settings},
    )


def discretization_args(base: FakeRun) -> tuple[dict, dict]:
    traces = {m: base.d_hat + 1e-3 * i for i, m in enumerate(ndo.METHODS)}
    c = [0.3, 3.0, 30.0]
    results = {
        "c": c,
        "compare_c": 3.0,
        "rms_error_rel": {
            m: [[0.01 * (i + 1)] * 3, None, [0.02] * 3] for i, m in enumerate(traces)
        },
    }
    return traces, results


#: Each public drawing function, its arguments from two runs, and its panels
#: for n joints (the shape its ax must have).
FIGURES = {
    "velocity_and_friction": (lambda off, on: (on,), lambda n: (2, n)),
    "friction_estimate": (lambda off, on: (on,), lambda n: (2, n)),
    "position": (lambda off, on: (off, on), lambda n: (2, n)),
    "compensated_friction": (lambda off, on: (on,), lambda n: (n, 1)),
    "velocity": (lambda off, on: (on,), lambda n: (2, n)),
    "inputs": (lambda off, on: (off, on), lambda n: (2, n)),
    "simulation": (lambda off, on: (on,), lambda n: (4, n)),
    "discretizations": (lambda off, on: (on, *discretization_args(on)), lambda n: (1, 2)),
}


def draw(name: str, n: int = 3, **kwargs) -> tuple[Figure, FakeRun, FakeRun]:
    off, on = fake_run(n, seed=1), fake_run(n, seed=2, compensation=True)
    arguments, _ = FIGURES[name]
    return getattr(plotting, name)(*arguments(off, on), **kwargs), off, on


def suptitle(fig: Figure) -> str:
    """The figure's title with its line wrapping undone."""
    return " ".join(fig._suptitle.get_text().split()) if fig._suptitle else ""


@pytest.mark.parametrize("name", sorted(FIGURES))
def test_a_given_ax_is_drawn_into_and_its_figure_returned(name):
    rows, cols = FIGURES[name][1](3)
    fig = Figure()
    axes = fig.subplots(rows, cols, squeeze=False)
    returned, _, _ = draw(name, ax=axes)
    assert returned is fig
    assert len(fig.axes) == rows * cols  # drew into them, added none
    assert all(ax.get_lines() for ax in axes.flat), name
    assert suptitle(fig)
    fig.savefig(os.devnull, format="png")  # renders without a warning


@pytest.mark.parametrize("name", sorted(FIGURES))
def test_without_ax_each_call_returns_a_new_figure(name):
    first, _, _ = draw(name)
    second, _, _ = draw(name)
    assert isinstance(first, Figure) and isinstance(second, Figure)
    assert first is not second
    rows, cols = FIGURES[name][1](3)
    assert len(first.axes) == rows * cols


def test_ax_may_be_any_nesting_of_the_right_number_of_axes():
    fig = Figure()
    flat = list(fig.subplots(1, 6).flat)
    returned, _, on = draw("velocity_and_friction", ax=flat)
    assert returned is fig
    # Row-major order: velocities of the three joints, then their friction.
    np.testing.assert_array_equal(flat[2].get_lines()[0].get_ydata(), on.dtheta[:, 2])
    np.testing.assert_array_equal(flat[5].get_lines()[0].get_ydata(), on.d[:, 2])


def test_ax_of_the_wrong_size_or_of_two_figures_is_refused():
    with pytest.raises(ValueError, match=r"ax: expected 6 Axes .*2×3.*got 4 \(shape \(2, 2\)\)"):
        draw("velocity_and_friction", ax=Figure().subplots(2, 2))
    mixed = [*Figure().subplots(1, 3), *Figure().subplots(1, 3)]
    with pytest.raises(ValueError, match="ax: the 6 Axes must belong to one figure, not 2"):
        draw("velocity_and_friction", ax=mixed)


def test_arrays_of_different_joint_counts_are_refused():
    run = fake_run(3)
    run.d = run.d[:, :2]
    with pytest.raises(ValueError, match=r"\(1500, 3\), \(1500, 2\)"):
        plotting.velocity_and_friction(run)


@pytest.mark.parametrize("n", [1, 3, 5])
def test_the_number_of_joints_comes_from_the_arrays(n):
    fig, _, on = draw("simulation", n=n)
    axes = np.array(fig.axes).reshape(4, n)
    assert [ax.get_title() for ax in axes[0]] == [f"link {i + 1}" for i in range(n)]
    for i in range(n):
        position, dtheta, d, u = (ax.get_lines() for ax in axes[:, i])
        np.testing.assert_array_equal(position[1].get_ydata(), on.theta[:, i])
        np.testing.assert_array_equal(dtheta[1].get_ydata(), on.dtheta_measured[:, i])
        np.testing.assert_array_equal(d[1].get_ydata(), on.d_hat[:, i])
        np.testing.assert_array_equal(u[0].get_ydata(), on.u[:, i])


def test_three_joints_give_three_panels_in_every_per_joint_figure():
    for name in ("velocity_and_friction", "friction_estimate", "position", "velocity", "inputs"):
        fig, _, _ = draw(name)
        assert len(fig.axes) == 6, name
        titles = " ".join(ax.get_title() for ax in fig.axes[:3])
        assert all(f"link {i}" in titles for i in (1, 2, 3)), (name, titles)
        assert "link 4" not in " ".join(ax.get_title() for ax in fig.axes)
    fig, _, on = draw("compensated_friction")
    assert [ax.get_title() for ax in fig.axes] == [
        f"Fig. 9: estimated friction, link {i}" for i in (1, 2, 3)
    ]
    for i, ax in enumerate(fig.axes):
        np.testing.assert_array_equal(ax.get_lines()[1].get_ydata(), on.d_hat[:, i])


def test_the_papers_figure_numbers_are_for_its_two_links_only():
    two, _, _ = draw("velocity_and_friction", n=2)
    assert [ax.get_title() for ax in two.axes[:2]] == ["Fig. 3: link 1", "Fig. 4: link 2"]
    three, _, _ = draw("velocity_and_friction", n=3)
    assert [ax.get_title() for ax in three.axes[:3]] == ["link 1", "link 2", "link 3"]


@pytest.mark.parametrize("name", sorted(FIGURES))
def test_titles_name_c_dt_and_method_from_the_data(name):
    fig, _, _ = draw(name)
    title = suptitle(fig)
    assert "c = 7.5" in title and "zoh" in title and "h = 2 ms" in title, title


def test_the_title_of_a_simulated_run_is_what_the_run_records():
    sim = ndo.simulate(
        c=3.0,
        dt=5e-4,
        method="zoh",
        duration=0.1,
        compensation=True,
        velocity_noise=(0.02, 0.01),
        velocity_filter=("butterworth", 80.0),
    )
    assert suptitle(plotting.simulation(sim)) == (
        "Simulated closed loop c = 3 (zoh), h = 0.5 ms, velocity noise 0.02, 0.01 rad/s RMS, "
        "2nd-order Butterworth velocity filter at 80 Hz, compensation on"
    )


def test_a_comparison_names_each_run_when_they_differ_in_more_than_compensation():
    off, on = fake_run(seed=1), fake_run(seed=2, compensation=True)
    shared = suptitle(plotting.position(off, on))
    assert shared.startswith("Position, without the NDO (compensation off) and with it (on)")
    off.c = 1.0
    both = suptitle(plotting.inputs(off, on))
    assert "without NDO: c = 1 (zoh)" in both and "with NDO: c = 7.5 (zoh)" in both
    assert "compensation off" in both and "compensation on" in both


def test_a_gain_matrix_run_is_named_as_such():
    run = fake_run(c=float("nan"))
    assert plotting.describe(run).startswith("a gain matrix Y (zoh), h = 2 ms")


#: The backend as configured, before get_backend() resolves it: a name, or
#: "auto" (matplotlib's sentinel for "pick one when first needed").
RAW_BACKEND = (
    "raw = dict.__getitem__(matplotlib.rcParams, 'backend')\n"
    "print(raw if isinstance(raw, str) else 'auto')\n"
)


def test_importing_ndo_and_its_plotting_leaves_the_backend_alone():
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}

    def run(code: str) -> list[str]:
        done = subprocess.run(
            [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
        )
        return done.stdout.split()

    plain = run("import matplotlib; print(matplotlib.get_backend())")
    imports = "import sys\nimport ndo, ndo.plotting, ndo.cli, ndo.paper\nimport matplotlib\n"
    checks = "print('matplotlib.pyplot' in sys.modules)\nprint(matplotlib.get_backend())\n"
    code = imports + RAW_BACKEND + checks
    raw, pyplot, backend = run(code)
    fresh = run("import matplotlib\n" + RAW_BACKEND)
    assert (raw, pyplot, backend) == (fresh[0], "False", plain[0])


def test_save_writes_the_figure(tmp_path):
    fig, _, _ = draw("friction_estimate")
    path = plotting.save(fig, str(tmp_path / "f.png"))
    assert Path(path).read_bytes().startswith(b"\x89PNG\r\n\x1a\n")
